//! An actuator-level, discrete-time cascade (`kind = "cascade-pid"`) in the structure of
//! production helicopter autopilots: position → velocity → attitude → body rate, with the
//! reference's velocity, acceleration and yaw rate fed forward, integrators with anti-windup
//! in the velocity and rate loops, the collective from the vertical loop and the tail rotor
//! from the yaw-rate loop. At each controller sample it commands the actuators
//! [T_M, T_T, a, b] themselves (`docs/derivation.md` §11); no observer, no linearization.

use super::{
    set_vec, vec_at, BarrierBounds, Command, ControlError, Controller, Evaluation, Measurement,
    Telemetry, Timing,
};
use crate::linearization::{outputs, ExtendedInput};
use crate::math::{atan2, sin_cos, sqrt, Vec3};
use crate::model::rotor::rotor_inputs_for_torque;
use crate::model::{Attitude, HelicopterParams, RotorInputs};
use crate::reference::ReferenceSample;

/// Where the velocity loop's integral (m) is in the controller state.
const VELOCITY_INTEGRAL: usize = 0;
/// Where the rate loop's integral (rad) is.
const RATE_INTEGRAL: usize = 3;
/// Where the held command [T_M, T_T, a, b] is.
const HELD: usize = 6;
/// Where the last acceleration command (m/s²) is.
const ACCEL_COMMAND: usize = 10;
/// How many states the cascade keeps.
const STATES: usize = ACCEL_COMMAND + 3;

/// The loops' gains, each 1/s or 1/s² as its loop's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadeGains {
    /// K_p: velocity command Ṗ_d + K_p (P_d − P), 1/s.
    pub position_per_s: f64,
    /// K_v: acceleration command P̈_d + K_v e_v + K_vi ∫e_v, 1/s.
    pub velocity_per_s: f64,
    /// K_vi, 1/s².
    pub velocity_integral_per_s2: f64,
    /// K_a: roll and pitch rates K_a (φ_c − φ), K_a (θ_c − θ), 1/s.
    pub attitude_per_s: f64,
    /// K_ψ: yaw rate ψ̇_d + K_ψ (ψ_d − ψ), 1/s.
    pub yaw_per_s: f64,
    /// K_ω: angular acceleration K_ω e_ω + K_ωi ∫e_ω, 1/s.
    pub rate_per_s: f64,
    /// K_ωi, 1/s².
    pub rate_integral_per_s2: f64,
}

impl Default for CascadeGains {
    /// Loops a factor of 2.5–3 apart in bandwidth, the rate loop well inside a 100 Hz
    /// controller rate: they fly the paper's helix with every constrained error inside its
    /// barrier (largest usage 0.94, `scenarios/four-controllers.toml`; `docs/derivation.md`
    /// §11).
    fn default() -> Self {
        Self {
            position_per_s: 1.2,
            velocity_per_s: 4.0,
            velocity_integral_per_s2: 3.0,
            attitude_per_s: 10.0,
            yaw_per_s: 2.0,
            rate_per_s: 25.0,
            rate_integral_per_s2: 60.0,
        }
    }
}

/// The cascade's saturations (its anti-windup acts at them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadeLimits {
    /// Largest velocity correction K_p (P_d − P) per axis, m/s.
    pub speed_m_s: f64,
    /// Largest acceleration correction per axis, m/s².
    pub accel_m_s2: f64,
    /// Largest change of the acceleration command per second and axis (its slew rate),
    /// m/s³.
    pub jerk_m_s3: f64,
    /// Largest roll and pitch command, rad.
    pub tilt_rad: f64,
    /// Largest body-rate command per axis, rad/s.
    pub rate_rad_s: f64,
    /// Thrust command range, as multiples of the hover thrust m g.
    pub thrust_per_hover: [f64; 2],
}

impl Default for CascadeLimits {
    fn default() -> Self {
        Self {
            speed_m_s: 1.6,
            accel_m_s2: 3.0,
            jerk_m_s3: 6.0,
            tilt_rad: 0.5,
            rate_rad_s: 2.0,
            thrust_per_hover: [0.3, 2.0],
        }
    }
}

/// The cascade at its model of the helicopter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CascadePid {
    /// The controller's model: mass and inertia of the loops, the rotor maps of its mixer.
    pub params: HelicopterParams,
    /// The bounds barrier usage is measured against (the scenario's; not acted on).
    pub bounds: BarrierBounds,
    /// Gains.
    pub gains: CascadeGains,
    /// Saturations.
    pub limits: CascadeLimits,
}

/// `v` with each component within ±`limit`.
fn clamp_each(v: &Vec3, limit: f64) -> Vec3 {
    v.map(|x| symmetric(x, limit))
}

/// `x` within ±|`limit`| (NaN stays NaN; a negative or NaN limit cannot panic, as
/// `f64::clamp` would: the limits of a controller built in Rust are not validated).
fn symmetric(x: f64, limit: f64) -> f64 {
    let l = limit.abs();
    if x > l {
        l
    } else if x < -l {
        -l
    } else {
        x
    }
}

/// `angle` in (−π, π].
fn wrapped(angle: f64) -> f64 {
    let (s, c) = sin_cos(angle);
    atan2(s, c)
}

/// The integrals after one sample of `error`: conditional integration (a component grows
/// only while its loop's output is inside its limit, or when the error winds it down).
fn integrate(integral: &Vec3, error: &Vec3, unlimited_output: &Vec3, limit: f64, h: f64) -> Vec3 {
    Vec3::from_fn(|i, _| {
        let saturated = unlimited_output[i].abs() >= limit;
        if !saturated || unlimited_output[i] * error[i] < 0.0 {
            integral[i] + h * error[i]
        } else {
            integral[i]
        }
    })
}

impl CascadePid {
    /// The position and velocity loops: the acceleration command (slewed from the last
    /// sample's, `previous`) and the velocity integral after this sample, §11 (c).
    fn velocity_loop(
        &self,
        m: &Measurement,
        r: &ReferenceSample,
        integral: &Vec3,
        previous: &Vec3,
        h: f64,
    ) -> (Vec3, Vec3) {
        let (g, l) = (&self.gains, &self.limits);
        let p = &m.plant;
        let correction = (r.position[0] - p.position_m) * g.position_per_s;
        let v_c = r.position[1] + clamp_each(&correction, l.speed_m_s);
        let e_v = v_c - p.velocity_m_s;
        let unlimited = e_v * g.velocity_per_s + integral * g.velocity_integral_per_s2;
        let wanted = r.position[2] + clamp_each(&unlimited, l.accel_m_s2);
        let a_c = previous + clamp_each(&(wanted - previous), l.jerk_m_s3 * h);
        (a_c, integrate(integral, &e_v, &unlimited, l.accel_m_s2, h))
    }

    /// The thrust command and the roll and pitch commands for the acceleration `a_c`, §11 (d).
    fn thrust_and_tilt(&self, m: &Measurement, att: &Attitude, a_c: &Vec3) -> (f64, f64, f64) {
        let (prm, l) = (&self.params, &self.limits);
        let g = prm.gravity_m_s2;
        // The specific force the rotor must give along −R e3: (T/m) R e3 = g e3 − a_c.
        let f_z = (g - a_c[2]).max(0.1 * g);
        let (s_psi, c_psi) = sin_cos(m.plant.attitude_rad[2]);
        let f_fwd = c_psi * -a_c[0] + s_psi * -a_c[1];
        let f_right = -s_psi * -a_c[0] + c_psi * -a_c[1];
        // R e3 in the heading frame is [sθ cφ, −sφ, cθ cφ].
        let pitch = symmetric(atan2(f_fwd, f_z), l.tilt_rad);
        let roll = symmetric(atan2(-f_right, sqrt(f_fwd * f_fwd + f_z * f_z)), l.tilt_rad);
        let tilt = (att.c_phi * att.c_theta).max(0.5);
        let hover = prm.mass_kg * g;
        let [lo, hi] = l.thrust_per_hover;
        let thrust = (prm.mass_kg * f_z / tilt).max(lo * hover).min(hi * hover);
        (thrust, roll, pitch)
    }

    /// The body-rate command for the attitude commands, §11 (e): Euler-angle rates through
    /// the inverse of H (Eq. (1)).
    fn rate_command(
        &self,
        m: &Measurement,
        r: &ReferenceSample,
        att: &Attitude,
        roll_c: f64,
        pitch_c: f64,
    ) -> Vec3 {
        let (g, a) = (&self.gains, &m.plant.attitude_rad);
        let roll_rate = g.attitude_per_s * (roll_c - a[0]);
        let pitch_rate = g.attitude_per_s * (pitch_c - a[1]);
        let yaw_rate = r.yaw[1] + g.yaw_per_s * wrapped(r.yaw[0] - a[2]);
        let omega = Vec3::new(
            roll_rate - att.s_theta * yaw_rate,
            att.c_phi * pitch_rate + att.s_phi * att.c_theta * yaw_rate,
            -att.s_phi * pitch_rate + att.c_phi * att.c_theta * yaw_rate,
        );
        clamp_each(&omega, self.limits.rate_rad_s)
    }

    /// The rate loop: the moment command and the rate integral after this sample, §11 (f).
    fn rate_loop(&self, m: &Measurement, omega_c: &Vec3, integral: &Vec3, h: f64) -> (Vec3, Vec3) {
        let g = &self.gains;
        let w = &m.plant.body_rate_rad_s;
        let j = Vec3::from(self.params.inertia_kg_m2);
        let e_w = omega_c - w;
        // The integral's share of the angular acceleration is held within what the
        // proportional term asks at a full-rate error (its anti-windup).
        let limit = g.rate_per_s * self.limits.rate_rad_s;
        let unlimited = integral * g.rate_integral_per_s2;
        let next = integrate(integral, &e_w, &unlimited, limit, h);
        let accel = e_w * g.rate_per_s + clamp_each(&unlimited, limit);
        let jw = j.component_mul(w);
        (j.component_mul(&accel) + w.cross(&jw), next)
    }
}

impl Controller for CascadePid {
    fn name(&self) -> &str {
        "cascade-pid"
    }

    fn timing(&self) -> Timing {
        Timing::Discrete
    }

    /// The two integrals, the held command and the last acceleration command.
    fn states(&self) -> usize {
        STATES
    }

    /// Integrals zero; the last acceleration command the acceleration the rotor gives now,
    /// g e3 − (T_M/m) R e3 (a bumpless start); the held command the measured thrust with no
    /// moment, until the first sample (at t = 0) replaces it.
    fn initial_state(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        _reference: &ReferenceSample,
        state: &mut [f64],
    ) -> Result<(), ControlError> {
        let thrust = measurement.thrust.thrust_n;
        let rotor = rotor_inputs_for_torque(&self.params, thrust, &Vec3::zeros())?;
        let att = Attitude::checked(&measurement.plant.attitude_rad)?;
        let r_e3 = att.rotation().column(2).into_owned();
        let accel =
            Vec3::new(0.0, 0.0, self.params.gravity_m_s2) - r_e3 * (thrust / self.params.mass_kg);
        write_held(state, &rotor);
        set_vec(state, ACCEL_COMMAND, &accel);
        Ok(())
    }

    /// §11 (c)–(g): velocity, thrust and tilt, rates, moments, and the mixer (the inverse
    /// of Eq. (3) at the measured T_M).
    fn update(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        s: &[f64],
        period_s: f64,
        next: &mut [f64],
    ) -> Result<(), ControlError> {
        let att = Attitude::checked(&measurement.plant.attitude_rad)?;
        let (a_c, velocity_integral) = self.velocity_loop(
            measurement,
            reference,
            &vec_at(s, VELOCITY_INTEGRAL),
            &vec_at(s, ACCEL_COMMAND),
            period_s,
        );
        let (thrust_c, roll_c, pitch_c) = self.thrust_and_tilt(measurement, &att, &a_c);
        let omega_c = self.rate_command(measurement, reference, &att, roll_c, pitch_c);
        let (torque, rate_integral) =
            self.rate_loop(measurement, &omega_c, &vec_at(s, RATE_INTEGRAL), period_s);
        let mixed = rotor_inputs_for_torque(&self.params, measurement.thrust.thrust_n, &torque)?;
        set_vec(next, VELOCITY_INTEGRAL, &velocity_integral);
        set_vec(next, RATE_INTEGRAL, &rate_integral);
        set_vec(next, ACCEL_COMMAND, &a_c);
        write_held(
            next,
            &RotorInputs {
                main_thrust_n: thrust_c,
                ..mixed
            },
        );
        Ok(())
    }

    fn held_command(&self, state: &[f64]) -> Option<Command> {
        Some(Command::Rotor(RotorInputs {
            main_thrust_n: state[HELD],
            tail_thrust_n: state[HELD + 1],
            flap_a_rad: state[HELD + 2],
            flap_b_rad: state[HELD + 3],
        }))
    }

    /// The telemetry at a point: x1..x6 of Eq. (5) as its constrained errors, their usage
    /// against the scenario's bounds. The command is the applied input; the states do not
    /// move between samples.
    fn evaluate(
        &self,
        _t_s: f64,
        measurement: &Measurement,
        reference: &ReferenceSample,
        _state: &[f64],
        applied: Option<&ExtendedInput>,
        _derivative: &mut [f64],
    ) -> Result<Evaluation, ControlError> {
        let x = outputs(
            &self.params,
            &measurement.plant,
            &measurement.thrust,
            reference,
        )?;
        Ok(Evaluation {
            command: applied.copied().unwrap_or_default(),
            telemetry: Telemetry::of_outputs(x, &self.bounds),
        })
    }
}

fn write_held(state: &mut [f64], rotor: &RotorInputs) {
    state[HELD] = rotor.main_thrust_n;
    state[HELD + 1] = rotor.tail_thrust_n;
    state[HELD + 2] = rotor.flap_a_rad;
    state[HELD + 3] = rotor.flap_b_rad;
}
