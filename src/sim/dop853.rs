//! The explicit Runge–Kutta method of Dormand and Prince, order 8 with the 5th- and 3rd-order
//! error estimators ("DOP853", Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.10),
//! on vectors of any dimension `D` (fixed-size ones allocation-free).
//!
//! Owned rather than taken from `ode_solvers` 0.6.2, whose Dop853 has c12 = 0 in its tableau
//! (it must be 1: any time-dependent right-hand side gets an O(h) error estimate; helictl had
//! to carry time as a state), allocates per call, extrapolates badly in its dense output near
//! the end of a span, and cost a quarter of a paper run in overhead. The coefficients are
//! Hairer's (as in `dop853.f` and `ode_solvers`' table); the step-size control is Hairer's
//! with β = 0, safety 0.9 and step ratios 1/3..6, and no stiffness test.
//!
//! [`Dop853::advance_to`] integrates to an exact time (the last step is shortened to land on
//! it) and keeps the last derivative (FSAL) and the proposed step for the next call, so a
//! run logged at many times costs no restarts. A right-hand side that fails makes the step be
//! rejected and shrunk; if the step then underflows, the failure is returned.

use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, OVector};

mod tableau;

use tableau::*;

/// Safety factor and bounds of the step ratio h_new / h (Hairer's defaults).
const SAFETY: f64 = 0.9;
const MIN_RATIO: f64 = 0.333;
const MAX_RATIO: f64 = 6.0;
const UROUND: f64 = 2.3e-16;

/// Tolerances and budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dop853Settings {
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Most steps (accepted + rejected) over the solver's life.
    pub max_steps: u64,
}

/// Counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dop853Stats {
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Accepted steps.
    pub accepted_steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
}

/// Why the integration stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum Dop853Error<E> {
    /// The right-hand side failed where it could not be avoided (at the start of a step, or
    /// until the step size underflowed).
    Rhs {
        /// Time of the last accepted state, s.
        t_s: f64,
        /// The right-hand side's error.
        error: E,
    },
    /// The step size fell below the roundoff of t (a singularity or extreme stiffness).
    StepSizeUnderflow {
        /// Time of the last accepted state, s.
        t_s: f64,
    },
    /// The step budget is spent.
    MaxSteps {
        /// Time of the last accepted state, s.
        t_s: f64,
        /// The budget.
        max_steps: u64,
    },
}

/// A DOP853 integrator of ẏ = f(t, y) with its current state.
#[derive(Debug, Clone)]
pub struct Dop853<D: Dim>
where
    DefaultAllocator: Allocator<D>,
{
    t_s: f64,
    y: OVector<f64, D>,
    /// f(t, y), when known (first same as last).
    derivative: Option<OVector<f64, D>>,
    /// The next step to try (0: choose one).
    h_s: f64,
    /// The last step was rejected (the next accepted one may not grow).
    rejected_last: bool,
    settings: Dop853Settings,
    stats: Dop853Stats,
}

impl<D: Dim> Dop853<D>
where
    DefaultAllocator: Allocator<D>,
{
    /// Starts at (`t0_s`, `y0`). `initial_step_s` 0 lets the solver choose (Hairer's
    /// `hinit`, one extra evaluation).
    pub fn new(
        t0_s: f64,
        y0: OVector<f64, D>,
        settings: Dop853Settings,
        initial_step_s: f64,
    ) -> Self {
        Self {
            t_s: t0_s,
            y: y0,
            derivative: None,
            h_s: initial_step_s.abs(),
            rejected_last: false,
            settings,
            stats: Dop853Stats::default(),
        }
    }

    /// Current time, s.
    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// Current state.
    pub fn state(&self) -> &OVector<f64, D> {
        &self.y
    }

    /// Counters so far.
    pub fn stats(&self) -> Dop853Stats {
        self.stats
    }

    /// Forget the stored derivative: call it when the right-hand side changes (e.g. a new
    /// input row in a replay).
    pub fn right_hand_side_changed(&mut self) {
        self.derivative = None;
    }

    /// Integrates forward to exactly `t_end_s` (≥ the current time).
    pub fn advance_to<E>(
        &mut self,
        t_end_s: f64,
        f: impl FnMut(f64, &OVector<f64, D>) -> Result<OVector<f64, D>, E>,
    ) -> Result<(), Dop853Error<E>> {
        self.advance_observing(t_end_s, f, |_, _| Ok(()))
    }

    /// [`Dop853::advance_to`], handing every accepted point before `t_end_s` to `accepted`
    /// (the point at `t_end_s` is the caller's own); its error stops the integration there,
    /// as a failure of the right-hand side at that time.
    pub fn advance_observing<E>(
        &mut self,
        t_end_s: f64,
        mut f: impl FnMut(f64, &OVector<f64, D>) -> Result<OVector<f64, D>, E>,
        mut accepted: impl FnMut(f64, &OVector<f64, D>) -> Result<(), E>,
    ) -> Result<(), Dop853Error<E>> {
        let mut eval = |t: f64, y: &OVector<f64, D>, stats: &mut Dop853Stats| {
            stats.evaluations += 1;
            f(t, y)
        };
        let mut k1 = match self.derivative.take() {
            Some(k) => k,
            None => match eval(self.t_s, &self.y, &mut self.stats) {
                Ok(k) => k,
                Err(error) => {
                    return Err(Dop853Error::Rhs {
                        t_s: self.t_s,
                        error,
                    })
                }
            },
        };
        self.derivative = Some(k1.clone());
        let span = t_end_s - self.t_s;
        if span <= 0.0 {
            return Ok(());
        }
        if self.h_s <= 0.0 {
            self.h_s = self.initial_step(span, &k1, &mut eval);
        }
        let mut last_failure: Option<E> = None;
        loop {
            if self.stats.accepted_steps + self.stats.rejected_steps >= self.settings.max_steps {
                return Err(Dop853Error::MaxSteps {
                    t_s: self.t_s,
                    max_steps: self.settings.max_steps,
                });
            }
            let proposed = self.h_s;
            let mut h = proposed.min(t_end_s - self.t_s);
            let last = self.t_s + 1.01 * h >= t_end_s;
            if last {
                h = t_end_s - self.t_s;
            }
            if 0.1 * h.abs() <= UROUND * self.t_s.abs() || h <= 0.0 {
                return Err(match last_failure {
                    Some(error) => Dop853Error::Rhs {
                        t_s: self.t_s,
                        error,
                    },
                    None => Dop853Error::StepSizeUnderflow { t_s: self.t_s },
                });
            }
            match self.step(h, &k1, &mut eval) {
                Err(error) => {
                    // A failing stage: reject and shrink like an infinite error estimate.
                    last_failure = Some(error);
                    self.stats.rejected_steps += 1;
                    self.h_s = h * MIN_RATIO;
                    self.rejected_last = true;
                }
                Ok((y_new, error_norm, k_new)) => {
                    let fac11 = libm::pow(error_norm, 0.125);
                    let ratio = (fac11 / SAFETY).clamp(1.0 / MAX_RATIO, 1.0 / MIN_RATIO);
                    if error_norm <= 1.0 {
                        self.stats.accepted_steps += 1;
                        self.t_s = if last { t_end_s } else { self.t_s + h };
                        self.y = y_new;
                        self.derivative = Some(k_new.clone());
                        k1 = k_new;
                        let mut h_new = h / ratio;
                        if self.rejected_last {
                            h_new = h_new.min(h);
                        }
                        self.rejected_last = false;
                        last_failure = None;
                        // A step shortened to land on t_end does not shrink the next one.
                        self.h_s = if last { h_new.max(proposed) } else { h_new };
                        if last {
                            return Ok(());
                        }
                        if let Err(error) = accepted(self.t_s, &self.y) {
                            return Err(Dop853Error::Rhs {
                                t_s: self.t_s,
                                error,
                            });
                        }
                    } else {
                        self.stats.rejected_steps += 1;
                        self.h_s = h / (1.0 / MIN_RATIO).min(fac11 / SAFETY);
                        self.rejected_last = true;
                    }
                }
            }
        }
    }

    /// Hairer's initial step for order 8.
    fn initial_step<E>(
        &mut self,
        span: f64,
        f0: &OVector<f64, D>,
        eval: &mut impl FnMut(f64, &OVector<f64, D>, &mut Dop853Stats) -> Result<OVector<f64, D>, E>,
    ) -> f64 {
        let s = &self.settings;
        let scale = self.y.map(|v| s.atol + s.rtol * v.abs());
        let dnf = f0.component_div(&scale).norm_squared();
        let dny = self.y.component_div(&scale).norm_squared();
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(span);
        let y1 = &self.y + f0 * h;
        let der2 = match eval(self.t_s + h, &y1, &mut self.stats) {
            Ok(f1) => (f1 - f0).component_div(&scale).norm() / h,
            Err(_) => return h * 1e-3,
        };
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            libm::pow(0.01 / der12, 1.0 / 8.0)
        };
        (100.0 * h).min(h1).min(span)
    }

    /// One step of size `h` from the current state: the new state, the error norm and
    /// f(t + h, y_new).
    #[allow(clippy::type_complexity)]
    fn step<E>(
        &mut self,
        h: f64,
        k1: &OVector<f64, D>,
        eval: &mut impl FnMut(f64, &OVector<f64, D>, &mut Dop853Stats) -> Result<OVector<f64, D>, E>,
    ) -> Result<(OVector<f64, D>, f64, OVector<f64, D>), E> {
        let (t, y) = (self.t_s, &self.y);
        let st = &mut self.stats;
        let k2 = eval(t + C2 * h, &(y + k1 * (h * A21)), st)?;
        let k3 = eval(t + C3 * h, &(y + (k1 * A31 + &k2 * A32) * h), st)?;
        let k4 = eval(t + C4 * h, &(y + (k1 * A41 + &k3 * A43) * h), st)?;
        let k5 = eval(
            t + C5 * h,
            &(y + (k1 * A51 + &k3 * A53 + &k4 * A54) * h),
            st,
        )?;
        let k6 = eval(
            t + C6 * h,
            &(y + (k1 * A61 + &k4 * A64 + &k5 * A65) * h),
            st,
        )?;
        let k7 = eval(
            t + C7 * h,
            &(y + (k1 * A71 + &k4 * A74 + &k5 * A75 + &k6 * A76) * h),
            st,
        )?;
        let k8 = eval(
            t + C8 * h,
            &(y + (k1 * A81 + &k4 * A84 + &k5 * A85 + &k6 * A86 + &k7 * A87) * h),
            st,
        )?;
        let k9 = eval(
            t + C9 * h,
            &(y + (k1 * A91 + &k4 * A94 + &k5 * A95 + &k6 * A96 + &k7 * A97 + &k8 * A98) * h),
            st,
        )?;
        let k10 = eval(
            t + C10 * h,
            &(y + (k1 * A101
                + &k4 * A104
                + &k5 * A105
                + &k6 * A106
                + &k7 * A107
                + &k8 * A108
                + &k9 * A109)
                * h),
            st,
        )?;
        let k11 = eval(
            t + C11 * h,
            &(y + (k1 * A111
                + &k4 * A114
                + &k5 * A115
                + &k6 * A116
                + &k7 * A117
                + &k8 * A118
                + &k9 * A119
                + &k10 * A1110)
                * h),
            st,
        )?;
        let k12 = eval(
            t + h,
            &(y + (k1 * A121
                + &k4 * A124
                + &k5 * A125
                + &k6 * A126
                + &k7 * A127
                + &k8 * A128
                + &k9 * A129
                + &k10 * A1210
                + &k11 * A1211)
                * h),
            st,
        )?;
        let increment = k1 * B1
            + &k6 * B6
            + &k7 * B7
            + &k8 * B8
            + &k9 * B9
            + &k10 * B10
            + &k11 * B11
            + &k12 * B12;
        let y_new = y + &increment * h;
        // Hairer's combined 5th/3rd-order error estimate.
        let e5 = k1 * ER1
            + &k6 * ER6
            + &k7 * ER7
            + &k8 * ER8
            + &k9 * ER9
            + &k10 * ER10
            + &k11 * ER11
            + &k12 * ER12;
        let e3 = increment - k1 * BHH1 - &k9 * BHH2 - &k12 * BHH3;
        let s = &self.settings;
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..y.len() {
            let scale = s.atol + s.rtol * y[i].abs().max(y_new[i].abs());
            err5 += (e5[i] / scale) * (e5[i] / scale);
            err3 += (e3[i] / scale) * (e3[i] / scale);
        }
        let mut denominator = err5 + 0.01 * err3;
        if denominator <= 0.0 {
            denominator = 1.0;
        }
        let error_norm = h.abs() * err5 * (1.0 / (denominator * y.len() as f64)).sqrt();
        let k_new = eval(t + h, &y_new, st)?;
        Ok((y_new, error_norm, k_new))
    }
}

#[cfg(test)]
mod tests;
