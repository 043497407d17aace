//! Which runs fly together: each run's [`BatchClass`], the one rule that splits a set of
//! runs into homogeneous batches (`batchable`, `held_batchable` and the Monte Carlo's
//! grouping, `experiment::batches_of`, all ask it).

use crate::control::{LawConfiguration, RealLaw};
use crate::disturbance::{Wind, WindShape};
use crate::model::ForceModel;
use crate::sim::closed_loop::CLOSED_LOOP_STATES;
use crate::sim::{ClosedLoop, SimulationSettings};

/// What the lanes hold once for all the runs of a batch (the configuration branches):
/// runs of equal classes, and equal simulation settings, fly as one batch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BatchClass {
    /// On the lane kernel ([`super::simulate_lanes`]).
    Lanes {
        /// The law and its branches (the barrier kind, the form of Eq. (28)).
        law: LawConfiguration,
        /// The plant's force model.
        force_model: ForceModel,
        /// The wind's shape (its shear's kind, a gust or none), or no wind.
        wind: Option<WindShape>,
        /// Sensors or none.
        sensors: bool,
        /// Actuator limits or none.
        actuators: bool,
    },
    /// A discrete-time controller's held steps on the lanes ([`super::simulate_held`]).
    Held {
        /// The plant's force model.
        force_model: ForceModel,
        /// The wind's shape, or no wind.
        wind: Option<WindShape>,
        /// Actuator limits or none.
        actuators: bool,
    },
    /// On the scalar path alone (an integrator other than sampled-data RK4, a controller
    /// whose law is not written over `Real`, one whose states do not fit the lanes).
    Alone,
}

impl BatchClass {
    /// The class of the closed loop `cl` whose controller's law is `law` (if written over
    /// `Real`), flown with `settings`.
    pub fn of(cl: &ClosedLoop, law: Option<RealLaw>, settings: &SimulationSettings) -> Self {
        let force_model = cl.plant.force_model;
        let wind = cl.disturbance().wind.as_ref().map(Wind::shape);
        let actuators = cl.actuators.is_some();
        if !settings.integrator.is_sampled() {
            return Self::Alone;
        }
        if cl.is_discrete() {
            return match cl.dimension() {
                Ok(d) if d <= CLOSED_LOOP_STATES => Self::Held {
                    force_model,
                    wind,
                    actuators,
                },
                _ => Self::Alone,
            };
        }
        match law {
            Some(law) => Self::Lanes {
                law: law.configuration(),
                force_model,
                wind,
                sensors: cl.sensors.is_some(),
                actuators,
            },
            None => Self::Alone,
        }
    }

    /// Whether runs of this class fly in batches at all.
    pub fn batches(&self) -> bool {
        *self != Self::Alone
    }
}
