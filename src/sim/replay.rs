//! The open-loop plant driven by logged inputs: `helictl replay`.
//!
//! Input CSV: `#` lines are comments; a header row; columns `t_s, T_M_N, T_T_N, a_rad,
//! b_rad` and optionally `d1x_m_s2, d1y_m_s2, d1z_m_s2, d2x_N_m, d2y_N_m, d2z_N_m` (missing
//! ones are zero), in any order; strictly increasing times. Between rows the inputs are held
//! (`zoh`: row k on [t_k, t_{k+1})) or interpolated linearly. Each interval is integrated
//! from the state at its start, by Dop853 (its derivative re-evaluated at every row) or by N
//! RK4 substeps.

use super::dop853::{Dop853, Dop853Error, Dop853Settings};
use super::rk4::rk4_step;
use crate::math::{Short, Vec3};
use crate::model::dynamics::plant_derivative;
use crate::model::{Attitude, HelicopterParams, PlantState, RotorInputs};

mod inputs;
pub use inputs::{parse_inputs, InputError, InputRow};

/// How inputs behave between rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Row k holds on [t_k, t_{k+1}).
    Zoh,
    /// Linear interpolation between rows.
    Linear,
}

/// The integrator of a replay.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReplayIntegrator {
    /// Dop853, its stored derivative dropped at every row (the input changes there).
    Dop853 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// RK4 with this many substeps per row interval.
    Rk4 {
        /// Substeps per interval.
        substeps: u32,
    },
}

/// States at every input time, and where the replay stopped if it did.
#[derive(Debug, Clone)]
pub struct Replay {
    /// (t, state), the first being x0.
    pub states: Vec<(f64, PlantState)>,
    /// `Some((t, reason))` if the replay stopped early: t where it failed (the substep, the
    /// integrator's time or the row), the reason naming the rows around it.
    pub stopped: Option<(f64, String)>,
}

fn input_at(a: &InputRow, b: &InputRow, hold: Hold, t: f64) -> (RotorInputs, Vec3, Vec3) {
    match hold {
        Hold::Zoh => (a.rotor, a.d1_m_s2, a.d2_n_m),
        Hold::Linear => {
            let s = ((t - a.t_s) / (b.t_s - a.t_s)).clamp(0.0, 1.0);
            let lerp = |x: f64, y: f64| x + (y - x) * s;
            (
                RotorInputs {
                    main_thrust_n: lerp(a.rotor.main_thrust_n, b.rotor.main_thrust_n),
                    tail_thrust_n: lerp(a.rotor.tail_thrust_n, b.rotor.tail_thrust_n),
                    flap_a_rad: lerp(a.rotor.flap_a_rad, b.rotor.flap_a_rad),
                    flap_b_rad: lerp(a.rotor.flap_b_rad, b.rotor.flap_b_rad),
                },
                a.d1_m_s2 + (b.d1_m_s2 - a.d1_m_s2) * s,
                a.d2_n_m + (b.d2_n_m - a.d2_n_m) * s,
            )
        }
    }
}

type State = nalgebra::SVector<f64, 12>;

struct Interval<'a> {
    params: &'a HelicopterParams,
    a: &'a InputRow,
    b: &'a InputRow,
    hold: Hold,
}

impl Interval<'_> {
    fn derivative(&self, t: f64, s: &PlantState) -> PlantState {
        let (rotor, d1, d2) = input_at(self.a, self.b, self.hold, t);
        plant_derivative(self.params, s, &rotor, &d1, &d2)
    }
}

impl Interval<'_> {
    fn state_derivative(&self, t: f64, y: &State) -> State {
        let mut d = State::zeros();
        self.derivative(t, &PlantState::from_slice(y.as_slice()))
            .write_to(d.as_mut_slice());
        d
    }
}

fn check(state: &PlantState) -> Result<(), String> {
    if !state.is_finite() {
        return Err("the state became NaN or infinite".into());
    }
    // Only pitch is singular for the plant (H has sec θ); |φ| > 90° is inverted flight.
    Attitude::checked(&state.attitude_rad)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// RK4 over one input interval, checking the attitude after every substep; a failure
/// gives the substep's time and why.
fn rk4_interval(
    interval: &Interval,
    start: &PlantState,
    substeps: u32,
) -> Result<PlantState, (f64, String)> {
    let n = substeps.max(1);
    let h = (interval.b.t_s - interval.a.t_s) / f64::from(n);
    let mut y = State::zeros();
    start.write_to(y.as_mut_slice());
    for k in 0..n {
        let t = interval.a.t_s + f64::from(k) * h;
        let step = rk4_step(t, &y, h, |t, y| {
            Ok::<_, std::convert::Infallible>(interval.state_derivative(t, y))
        });
        y = match step {
            Ok(v) => v,
            Err(never) => match never {},
        };
        check(&PlantState::from_slice(y.as_slice())).map_err(|reason| (t + h, reason))?;
    }
    Ok(PlantState::from_slice(y.as_slice()))
}

/// Replays `inputs` on the plant from `x0` at the first input time.
pub fn replay(
    params: &HelicopterParams,
    x0: &PlantState,
    inputs: &[InputRow],
    hold: Hold,
    integrator: ReplayIntegrator,
) -> Replay {
    let mut out = Replay {
        states: Vec::with_capacity(inputs.len()),
        stopped: None,
    };
    let Some(first) = inputs.first() else {
        return out;
    };
    if let Err(reason) = check(x0) {
        out.stopped = Some((first.t_s, format!("initial state: {reason}")));
        return out;
    }
    out.states.push((first.t_s, *x0));
    let mut state = *x0;
    let mut y0 = State::zeros();
    x0.write_to(y0.as_mut_slice());
    let mut dop853 = match integrator {
        ReplayIntegrator::Dop853 { rtol, atol } => Some(Dop853::new(
            first.t_s,
            y0,
            Dop853Settings {
                rtol,
                atol,
                max_steps: 1_000_000 * inputs.len() as u64,
            },
            0.0,
        )),
        ReplayIntegrator::Rk4 { .. } => None,
    };
    for pair in inputs.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        let interval = Interval { params, a, b, hold };
        let next = match integrator {
            ReplayIntegrator::Rk4 { substeps } => rk4_interval(&interval, &state, substeps),
            ReplayIntegrator::Dop853 { .. } => match dop853.as_mut() {
                Some(solver) => {
                    // The input changes at every row: the stored derivative is stale.
                    solver.right_hand_side_changed();
                    // Each accepted step's state is checked, as RK4's substeps are: an
                    // adaptive step can otherwise cross θ = 90° between two rows.
                    solver
                        .advance_observing(
                            b.t_s,
                            |t, y| Ok(interval.state_derivative(t, y)),
                            |_, y| check(&PlantState::from_slice(y.as_slice())),
                        )
                        .map(|_| PlantState::from_slice(solver.state().as_slice()))
                        .map_err(|e| match e {
                            Dop853Error::Rhs { t_s, error } => (t_s, error),
                            Dop853Error::StepSizeUnderflow { t_s } => {
                                (t_s, "integrator failure: step size underflow".to_string())
                            }
                            Dop853Error::MaxSteps { t_s, max_steps } => (
                                t_s,
                                format!("integrator failure: more than {max_steps} steps"),
                            ),
                        })
                }
                None => Err((a.t_s, "no integrator".to_string())),
            },
        };
        match next.and_then(|s| check(&s).map(|_| s).map_err(|reason| (b.t_s, reason))) {
            Ok(s) => {
                state = s;
                out.states.push((b.t_s, s));
            }
            Err((t_s, reason)) => {
                out.stopped = Some((
                    t_s,
                    format!(
                        "between the rows at t = {} s and {} s: {reason}",
                        Short(a.t_s),
                        Short(b.t_s)
                    ),
                ));
                break;
            }
        }
    }
    out
}

/// Header of STATES.csv.
pub const STATE_HEADER: [&str; 13] = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "vx_m_s",
    "vy_m_s",
    "vz_m_s",
    "phi_rad",
    "theta_rad",
    "psi_rad",
    "p_rad_s",
    "q_rad_s",
    "r_rad_s",
];

/// STATES.csv text.
pub fn states_to_csv(states: &[(f64, PlantState)]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(STATE_HEADER)?;
    for (t, s) in states {
        let mut v = [0.0; 12];
        s.write_to(&mut v);
        w.write_record(std::iter::once(*t).chain(v).map(|x| x.to_string()))?;
    }
    w.into_inner().map_err(|e| csv::Error::from(e.into_error()))
}
