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

// The coefficients are kept with the digits Hairer publishes.
#![allow(clippy::excessive_precision)]

use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, OVector};

// Nodes c_i (c1 = 0, c12 = 1).
const C2: f64 = 0.526001519587677318785587544488E-01;
const C3: f64 = 0.789002279381515978178381316732E-01;
const C4: f64 = 0.118350341907227396726757197510E+00;
const C5: f64 = 0.281649658092772603273242802490E+00;
const C6: f64 = 0.333333333333333333333333333333E+00;
const C7: f64 = 0.25E+00;
const C8: f64 = 0.307692307692307692307692307692E+00;
const C9: f64 = 0.651282051282051282051282051282E+00;
const C10: f64 = 0.6E+00;
const C11: f64 = 0.857142857142857142857142857142E+00;

const A21: f64 = 5.26001519587677318785587544488E-2;
const A31: f64 = 1.97250569845378994544595329183E-2;
const A32: f64 = 5.91751709536136983633785987549E-2;
const A41: f64 = 2.95875854768068491816892993775E-2;
const A43: f64 = 8.87627564304205475450678981324E-2;
const A51: f64 = 2.41365134159266685502369798665E-1;
const A53: f64 = -8.84549479328286085344864962717E-1;
const A54: f64 = 9.24834003261792003115737966543E-1;
const A61: f64 = 3.7037037037037037037037037037E-2;
const A64: f64 = 1.70828608729473871279604482173E-1;
const A65: f64 = 1.25467687566822425016691814123E-1;
const A71: f64 = 3.7109375E-2;
const A74: f64 = 1.70252211019544039314978060272E-1;
const A75: f64 = 6.02165389804559606850219397283E-2;
const A76: f64 = -1.7578125E-2;
const A81: f64 = 3.70920001185047927108779319836E-2;
const A84: f64 = 1.70383925712239993810214054705E-1;
const A85: f64 = 1.07262030446373284651809199168E-1;
const A86: f64 = -1.53194377486244017527936158236E-2;
const A87: f64 = 8.27378916381402288758473766002E-3;
const A91: f64 = 6.24110958716075717114429577812E-1;
const A94: f64 = -3.36089262944694129406857109825E0;
const A95: f64 = -8.68219346841726006818189891453E-1;
const A96: f64 = 2.75920996994467083049415600797E1;
const A97: f64 = 2.01540675504778934086186788979E1;
const A98: f64 = -4.34898841810699588477366255144E1;
const A101: f64 = 4.77662536438264365890433908527E-1;
const A104: f64 = -2.48811461997166764192642586468E0;
const A105: f64 = -5.90290826836842996371446475743E-1;
const A106: f64 = 2.12300514481811942347288949897E1;
const A107: f64 = 1.52792336328824235832596922938E1;
const A108: f64 = -3.32882109689848629194453265587E1;
const A109: f64 = -2.03312017085086261358222928593E-2;
const A111: f64 = -9.3714243008598732571704021658E-1;
const A114: f64 = 5.18637242884406370830023853209E0;
const A115: f64 = 1.09143734899672957818500254654E0;
const A116: f64 = -8.14978701074692612513997267357E0;
const A117: f64 = -1.85200656599969598641566180701E1;
const A118: f64 = 2.27394870993505042818970056734E1;
const A119: f64 = 2.49360555267965238987089396762E0;
const A1110: f64 = -3.0467644718982195003823669022E0;
const A121: f64 = 2.27331014751653820792359768449E0;
const A124: f64 = -1.05344954667372501984066689879E1;
const A125: f64 = -2.00087205822486249909675718444E0;
const A126: f64 = -1.79589318631187989172765950534E1;
const A127: f64 = 2.79488845294199600508499808837E1;
const A128: f64 = -2.85899827713502369474065508674E0;
const A129: f64 = -8.87285693353062954433549289258E0;
const A1210: f64 = 1.23605671757943030647266201528E1;
const A1211: f64 = 6.43392746015763530355970484046E-1;

const B1: f64 = 5.42937341165687622380535766363E-2;
const B6: f64 = 4.45031289275240888144113950566E0;
const B7: f64 = 1.89151789931450038304281599044E0;
const B8: f64 = -5.8012039600105847814672114227E0;
const B9: f64 = 3.1116436695781989440891606237E-1;
const B10: f64 = -1.52160949662516078556178806805E-1;
const B11: f64 = 2.01365400804030348374776537501E-1;
const B12: f64 = 4.47106157277725905176885569043E-2;

const BHH1: f64 = 0.244094488188976377952755905512E+00;
const BHH2: f64 = 0.733846688281611857341361741547E+00;
const BHH3: f64 = 0.220588235294117647058823529412E-01;

const ER1: f64 = 0.1312004499419488073250102996E-01;
const ER6: f64 = -0.1225156446376204440720569753E+01;
const ER7: f64 = -0.4957589496572501915214079952E+00;
const ER8: f64 = 0.1664377182454986536961530415E+01;
const ER9: f64 = -0.3503288487499736816886487290E+00;
const ER10: f64 = 0.3341791187130174790297318841E+00;
const ER11: f64 = 0.8192320648511571246570742613E-01;
const ER12: f64 = -0.2235530786388629525884427845E-01;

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
mod tests {
    use super::*;
    use nalgebra::{Vector1, Vector2};

    fn settings(tol: f64) -> Dop853Settings {
        Dop853Settings {
            rtol: tol,
            atol: tol,
            max_steps: 1_000_000,
        }
    }

    /// The tableau is consistent: each row of A sums to its node (c12 = 1), the weights b and
    /// the 3rd-order weights sum to 1, the error weights to 0.
    #[test]
    fn tableau_rows_sum_to_their_nodes() {
        let rows: [(f64, f64); 11] = [
            (A21, C2),
            (A31 + A32, C3),
            (A41 + A43, C4),
            (A51 + A53 + A54, C5),
            (A61 + A64 + A65, C6),
            (A71 + A74 + A75 + A76, C7),
            (A81 + A84 + A85 + A86 + A87, C8),
            (A91 + A94 + A95 + A96 + A97 + A98, C9),
            (A101 + A104 + A105 + A106 + A107 + A108 + A109, C10),
            (A111 + A114 + A115 + A116 + A117 + A118 + A119 + A1110, C11),
            (
                A121 + A124 + A125 + A126 + A127 + A128 + A129 + A1210 + A1211,
                1.0,
            ),
        ];
        for (i, (sum, c)) in rows.iter().enumerate() {
            assert!((sum - c).abs() < 1e-14, "row {}: {sum} vs {c}", i + 2);
        }
        let b = B1 + B6 + B7 + B8 + B9 + B10 + B11 + B12;
        assert!((b - 1.0).abs() < 1e-14);
        assert!((BHH1 + BHH2 + BHH3 - 1.0).abs() < 1e-14);
        let e = ER1 + ER6 + ER7 + ER8 + ER9 + ER10 + ER11 + ER12;
        assert!(e.abs() < 1e-14, "{e}");
    }

    /// A time-dependent right-hand side (what c12 = 0 broke): ∫ cos 10t dt on [0, 1].
    #[test]
    fn integrates_a_time_dependent_right_hand_side_in_few_steps() {
        let mut s = Dop853::new(0.0, Vector1::new(0.0), settings(1e-9), 0.0);
        s.advance_to(1.0, |t, _| Ok::<_, ()>(Vector1::new((10.0 * t).cos())))
            .unwrap();
        let exact = (10.0f64).sin() / 10.0;
        assert!(
            (s.state()[0] - exact).abs() < 1e-11,
            "{}",
            s.state()[0] - exact
        );
        assert!(s.stats().accepted_steps < 40, "{:?}", s.stats());
    }

    /// Harmonic oscillator over many periods, logged at 20 output times: the error follows
    /// the tolerance (tighter tolerance, smaller error), and landing on the output times
    /// costs few extra steps.
    #[test]
    fn error_follows_the_tolerance_on_the_harmonic_oscillator() {
        let run = |tol: f64| {
            let mut s = Dop853::new(0.0, Vector2::new(1.0, 0.0), settings(tol), 0.0);
            for k in 1..=20 {
                s.advance_to(f64::from(k) * 2.0, |_, y| {
                    Ok::<_, ()>(Vector2::new(y[1], -y[0]))
                })
                .unwrap();
            }
            let t = s.t_s();
            assert_eq!(t, 40.0);
            (
                (s.state() - Vector2::new(t.cos(), -t.sin())).norm(),
                s.stats(),
            )
        };
        let (e5, _) = run(1e-5);
        let (e10, stats) = run(1e-10);
        assert!(e10 < 1e-8 && e10 < e5 / 1000.0, "{e5} {e10}");
        assert!(stats.accepted_steps < 400, "{stats:?}");
    }

    /// Order 8: halving a fixed step (tolerance loose, steps forced by the output times)
    /// divides the error by about 2⁸.
    #[test]
    fn eighth_order_convergence() {
        let error = |n: u32| {
            let mut s = Dop853::new(0.0, Vector2::new(1.0, 0.0), settings(1.0), 0.0);
            for k in 1..=n {
                s.advance_to(40.0 * f64::from(k) / f64::from(n), |_, y| {
                    Ok::<_, ()>(Vector2::new(y[1], -y[0]))
                })
                .unwrap();
            }
            (s.state() - Vector2::new(40f64.cos(), -40f64.sin())).norm()
        };
        let ratio = error(40) / error(80);
        assert!(ratio > 200.0 && ratio < 320.0, "ratio {ratio}");
    }

    /// A failure that persists ahead makes the step underflow and is reported with the time
    /// of the last good state; a failure the step can avoid is not.
    #[test]
    fn a_persistent_failure_is_reported_an_avoidable_one_is_not() {
        let mut s = Dop853::new(0.0, Vector1::new(0.0), settings(1e-9), 0.0);
        let result = s.advance_to(2.0, |t, _| {
            if t > 1.0 {
                Err("wall at t = 1")
            } else {
                Ok(Vector1::new(1.0))
            }
        });
        match result {
            Err(Dop853Error::Rhs { t_s, error }) => {
                assert_eq!(error, "wall at t = 1");
                assert!((t_s - 1.0).abs() < 1e-9, "{t_s}");
            }
            other => panic!("{other:?}"),
        }
        // A tiny step ahead fails once: shrinking avoids it, the run completes.
        let mut s = Dop853::new(0.0, Vector1::new(0.0), settings(1e-9), 0.5);
        let mut failed = false;
        s.advance_to(1.0, |t, _| {
            if t > 0.45 && !failed {
                failed = true;
                Err(())
            } else {
                Ok(Vector1::new(1.0))
            }
        })
        .unwrap();
        assert!((s.state()[0] - 1.0).abs() < 1e-12);
        assert!(s.stats().rejected_steps >= 1);
    }
}
