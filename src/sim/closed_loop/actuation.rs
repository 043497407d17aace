//! `ClosedLoop::actuate`: the controller's command through the rotor maps and the actuator
//! limits to what the plant receives, and the observers' correction when told of the limits.

use super::{ClosedLoop, Point};
use crate::linearization::ExtendedInput;
use crate::model::rotor::{body_torque_n_m, rotor_inputs_for_torque};
use crate::model::RotorInputs;
use crate::sim::StopCause;

impl ClosedLoop<'_> {
    /// The rotor inputs for `commanded` and what the plant receives after the limits.
    #[inline(always)]
    pub(super) fn actuate_extended(
        &self,
        point: &Point,
        commanded: &ExtendedInput,
    ) -> Result<Actuation, StopCause> {
        let thrust = &point.truth.thrust;
        let rotor_cmd =
            rotor_inputs_for_torque(&self.actuator_model, thrust.thrust_n, &commanded.torque_n_m)
                .map_err(StopCause::Model)?;
        Ok(match &self.actuators {
            None => Actuation {
                rotor: rotor_cmd,
                applied: *commanded,
            },
            Some(limits) => {
                let rotor = limits.limit_rotor(&rotor_cmd);
                Actuation {
                    rotor,
                    applied: ExtendedInput {
                        thrust_accel_n_s2: limits.limit_thrust_accel(
                            thrust.thrust_rate_n_s,
                            commanded.thrust_accel_n_s2,
                        ),
                        torque_n_m: body_torque_n_m(&self.actuator_model, &rotor),
                    },
                }
            }
        })
    }

    /// What the plant receives for the actuator command `commanded` (§11): the rotor's
    /// thrust (the state T_M, within its limits) follows the thrust command through the
    /// servo, T_T, a and b (within theirs) act at once; `applied` is the extended input
    /// they amount to.
    pub(super) fn actuate_rotor(&self, point: &Point, commanded: &RotorInputs) -> Actuation {
        let thrust = &point.truth.thrust;
        let demanded = RotorInputs {
            main_thrust_n: thrust.thrust_n,
            ..*commanded
        };
        let accel = self
            .thrust_servo
            .thrust_accel_n_s2(commanded.main_thrust_n, thrust);
        let (rotor, accel) = match &self.actuators {
            None => (demanded, accel),
            Some(limits) => (
                limits.limit_rotor(&demanded),
                limits.limit_thrust_accel(thrust.thrust_rate_n_s, accel),
            ),
        };
        Actuation {
            rotor,
            applied: ExtendedInput {
                thrust_accel_n_s2: accel,
                torque_n_m: body_torque_n_m(&self.actuator_model, &rotor),
            },
        }
    }

    /// The controller's state derivative again, into `ds`, when told limits changed the
    /// input: the observers integrate with the input the plant really receives.
    #[inline(always)]
    pub(super) fn observer_correction(
        &self,
        point: &Point,
        commanded: &ExtendedInput,
        actuation: &Actuation,
        ds: &mut [f64],
    ) -> Result<(), StopCause> {
        let told = self.actuators.is_some_and(|l| l.told);
        if !told || actuation.applied == *commanded {
            return Ok(());
        }
        ds.fill(0.0);
        self.controller
            .stage(
                point.t_s,
                &point.measured,
                &point.time.reference,
                point.controller,
                Some(&actuation.applied),
                ds,
            )
            .map(|_| ())
            .map_err(StopCause::Controller)
    }
}

/// The rotor inputs the plant receives and the extended input they amount to.
pub(super) struct Actuation {
    pub(super) rotor: RotorInputs,
    pub(super) applied: ExtendedInput,
}
