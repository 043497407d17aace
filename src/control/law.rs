//! Steps 1–6 of the paper's controller (Eq. (11)–(36)) with the observers of Eq. (7), (9),
//! written once over [`Real`]: the [`Backstepping`] controller computes them at `f64`, the
//! Monte Carlo lanes at [`Lanes<N>`](crate::num::Lanes), with the same operations in the
//! same order, so every lane is bit for bit its run alone.
//!
//! State layout (16): δ1 [0..3], δ2 [3..6], x2c [6..9], x3c [9..12], x4c [12..15], x6c [15].

use super::observers::Observers;
use super::{set_vec, vec_at};
use super::{Backstepping, BarrierKind, ControlError, Eq28Form};
use super::{Measurement, TrackingErrors};
use crate::linearization::{ExtendedInput, Linearization, LinearizedOutputs};
use crate::model::{Attitude, ModelError, Prepared};
use crate::num::{tr_mul, Checks, FirstCause, Real, M3, V3};
use crate::observer::{ForceObserver, MomentObserver};
use crate::reference::ReferenceSample;

const X2C: usize = 6;
const X3C: usize = 9;
const X4C: usize = 12;
const X6C: usize = 15;

/// One [`Backstepping`] controller per lane, as Steps 1–6 compute with it: its model, gains
/// and bounds over `T`, with the squares and halves the equations use taken once.
#[derive(Debug, Clone, Copy)]
pub struct BacksteppingLaw<T: Real> {
    /// The controller's model of the plant.
    pub model: Prepared<T>,
    /// BLF or quadratic terms (one for all lanes).
    pub barrier: BarrierKind,
    /// Eq. (28) corrected or as printed (one for all lanes).
    pub eq28: Eq28Form,
    k: [T; 6],
    epsilon: [T; 7],
    lambda_s: [T; 4],
    l1_per_s: T,
    l2_per_s: T,
    /// kb1..kb4 per axis, kb5, kb6.
    kb: [V3<T>; 4],
    kb5: T,
    kb6: T,
    /// Their squares: the barriers enter the law only squared.
    kb_sq: [V3<T>; 4],
    kb5_sq: T,
    kb6_sq: T,
    /// ε1/2, (ε2 + ε3)/2, ε4/2, ε5/2, ε7/2: the factors of Eq. (13)–(36).
    half_epsilon: [T; 5],
}

/// Everything one pass of Steps 1–6 produces.
#[derive(Debug, Clone, Copy)]
pub struct Cascade<T: Real> {
    /// u1 of Eq. (28) (zero for a held stage).
    pub u1: V3<T>,
    /// u2 of Eq. (36) (zero for a held stage).
    pub u2: T,
    /// e1..e6.
    pub errors: TrackingErrors<T>,
    /// γ2, γ3, γ4.
    pub gamma: [V3<T>; 3],
    /// γ6.
    pub gamma6: T,
    /// ẋ2c, ẋ3c, ẋ4c = −γ/λ and ẋ6c, Eq. (14), (19), (24), (32): each divided once.
    pub filter_rates: [V3<T>; 3],
    /// ẋ6c.
    pub filter_rate_yaw: T,
    /// d̂1, m/s².
    pub d1_hat: V3<T>,
    /// d̂2, N·m.
    pub d2_hat: V3<T>,
    /// The virtual controls α1, α2, α3 and α5 (Eq. (13), (18), (23), (31)).
    pub alpha: ([V3<T>; 3], T),
}

/// What the law computes at one point: x1..x6, the attitude's trigonometry, Steps 1–6 and
/// the command in force.
#[derive(Debug, Clone, Copy)]
pub struct LawPoint<T: Real> {
    /// x1..x6 of Eq. (5).
    pub outputs: LinearizedOutputs<T>,
    /// The measured attitude's trigonometry.
    pub attitude: Attitude<T>,
    /// Steps 1–6.
    pub cascade: Cascade<T>,
    /// The command: computed (Eq. (6) inverted) or the held one.
    pub command: ExtendedInput<T>,
}

/// The checks of the law: the model's (singular points) and the controller's (barriers).
pub trait LawChecks<T: Real>: Checks<T, ModelError> + Checks<T, ControlError> {}
impl<T: Real, C: Checks<T, ModelError> + Checks<T, ControlError>> LawChecks<T> for C {}

impl BacksteppingLaw<f64> {
    /// The law of one controller.
    #[inline(always)]
    pub fn of(c: &Backstepping) -> Self {
        Self::gather(|_| c)
    }
}

impl<T: Real> BacksteppingLaw<T> {
    /// Lane i from `controllers(i)` (one barrier kind and Eq. (28) form for all lanes:
    /// `sim::lanes::batchable` splits runs so).
    #[inline(always)]
    pub fn gather<'a>(controllers: impl Fn(usize) -> &'a Backstepping) -> Self {
        let c = &controllers;
        let first = c(0);
        debug_assert!(
            (0..T::LANES).all(|i| c(i).barrier == first.barrier && c(i).eq28 == first.eq28)
        );
        let g = |f: &dyn Fn(&Backstepping) -> f64| T::from_fn(|i| f(c(i)));
        let v = |f: &dyn Fn(&Backstepping) -> [f64; 3]| -> V3<T> {
            V3::new(
                T::from_fn(|i| f(c(i))[0]),
                T::from_fn(|i| f(c(i))[1]),
                T::from_fn(|i| f(c(i))[2]),
            )
        };
        let kb = [
            v(&|x| x.gains.bounds.kb1_m),
            v(&|x| x.gains.bounds.kb2_m_s),
            v(&|x| x.gains.bounds.kb3_m_s2),
            v(&|x| x.gains.bounds.kb4_m_s3),
        ];
        let (kb5, kb6) = (
            g(&|x| x.gains.bounds.kb5_rad),
            g(&|x| x.gains.bounds.kb6_rad_s),
        );
        Self {
            model: Prepared::gather(|i| &c(i).params),
            barrier: first.barrier,
            eq28: first.eq28,
            k: core::array::from_fn(|j| g(&|x| x.gains.k[j])),
            epsilon: core::array::from_fn(|j| g(&|x| x.gains.epsilon[j])),
            lambda_s: core::array::from_fn(|j| g(&|x| x.gains.lambda_s[j])),
            l1_per_s: g(&|x| x.gains.l1_per_s),
            l2_per_s: g(&|x| x.gains.l2_per_s),
            kb_sq: kb.map(|b| b.component_mul(&b)),
            kb5_sq: kb5 * kb5,
            kb6_sq: kb6 * kb6,
            kb,
            kb5,
            kb6,
            half_epsilon: [
                g(&|x| x.gains.epsilon[0] / 2.0),
                g(&|x| (x.gains.epsilon[1] + x.gains.epsilon[2]) / 2.0),
                g(&|x| x.gains.epsilon[3] / 2.0),
                g(&|x| x.gains.epsilon[4] / 2.0),
                g(&|x| x.gains.epsilon[6] / 2.0),
            ],
        }
    }

    #[inline(always)]
    fn observers(&self) -> Observers<T> {
        Observers {
            force: ForceObserver {
                gain_per_s: self.l1_per_s,
            },
            moment: MomentObserver {
                gain_per_s: self.l2_per_s,
                inertia_kg_m2: self.model.inertia_kg_m2,
            },
        }
    }

    /// Diagonal weights C_j (and A_j = C_j⁻¹) of one vector error of level `j` (0 for e1).
    #[inline(always)]
    fn weights(
        &self,
        e: &V3<T>,
        j: usize,
        name: &'static str,
        checks: &mut impl Checks<T, ControlError>,
    ) -> (V3<T>, V3<T>) {
        let mut c = V3::zeros();
        let mut a = V3::zeros();
        for i in 0..3 {
            (c[i], a[i]) =
                self.barrier
                    .flagged(e[i], self.kb[j][i], self.kb_sq[j][i], name, i, checks);
        }
        (c, a)
    }

    /// δ1(0), δ2(0): d̂1(0) = d̂2(0) = 0.
    #[inline(always)]
    pub fn initial_observers(
        &self,
        x: &LinearizedOutputs<T>,
        measurement: &Measurement<T>,
        state: &mut [T],
    ) {
        self.observers()
            .initialize(&x.x2, &measurement.plant.body_rate_rad_s, state);
    }

    /// Steps 1–6 on the outputs x1..x6 and the controller's `state` (16 values). With
    /// `init`, each filter state is taken to be its virtual control (x_c(0) = α(0), Eq. (14),
    /// (19), (24), (32)); [`Cascade::alpha`] holds them. The control law u1, u2 needs the
    /// whole linearization `law`; without it they are left at zero (a held stage needs only
    /// the filters and observers; every barrier is still checked).
    #[inline(always)]
    pub fn cascade(
        &self,
        measurement: &Measurement<T>,
        x: &LinearizedOutputs<T>,
        law: Option<&Linearization<T>>,
        state: &[T],
        init: bool,
        checks: &mut impl Checks<T, ControlError>,
    ) -> Cascade<T> {
        let (k, eps, lam) = (&self.k, &self.epsilon, &self.lambda_s);
        let half = &self.half_epsilon;
        let plant = &measurement.plant;

        let (d1_hat, d2_hat) = self
            .observers()
            .estimates(&x.x2, &plant.body_rate_rad_s, state);

        // Step 1, Eq. (13).
        let e1 = x.x1;
        let (c1, a1) = self.weights(&e1, 0, "e1", checks);
        let alpha1 = -a1.component_mul(&e1) * k[0] - c1.component_mul(&e1) * half[0];
        let x2c = if init { alpha1 } else { vec_at(state, X2C) };
        let gamma2 = x2c - alpha1;
        let x2c_rate = -gamma2 / lam[0];

        // Step 2, Eq. (18).
        let e2 = x.x2 - x2c;
        let (c2, a2) = self.weights(&e2, 1, "e2", checks);
        let alpha2 = -a2.component_mul(&e2) * k[1]
            - a2.component_mul(&c1.component_mul(&e1))
            - c2.component_mul(&e2) * half[1]
            - d1_hat
            + x2c_rate;
        let x3c = if init { alpha2 } else { vec_at(state, X3C) };
        let gamma3 = x3c - alpha2;
        let x3c_rate = -gamma3 / lam[1];

        // Step 3, Eq. (23).
        let e3 = x.x3 - x3c;
        let (c3, a3) = self.weights(&e3, 2, "e3", checks);
        let alpha3 = -a3.component_mul(&e3) * k[2]
            - a3.component_mul(&c2.component_mul(&e2))
            - c3.component_mul(&e3) * half[2]
            + x3c_rate;
        let x4c = if init { alpha3 } else { vec_at(state, X4C) };
        let gamma4 = x4c - alpha3;
        let x4c_rate = -gamma4 / lam[2];

        // Step 4, Eq. (28): M = (T_M/m) R β1 J⁻¹ (corrected) or (T_M/m) R J⁻¹ (as printed).
        let e4 = x.x4 - x4c;
        let u1 = match law {
            Some(lin) => {
                let (c4, a4) = self.weights(&e4, 3, "e4", checks);
                let gain_d2 = match self.eq28 {
                    Eq28Form::Corrected => lin.torque_to_x4,
                    Eq28Form::AsPrinted => {
                        lin.rotation
                            * M3::from_diagonal(&self.model.inv_inertia)
                            * (measurement.thrust.thrust_n / self.model.mass_kg)
                    }
                };
                -a4.component_mul(&e4) * k[3]
                    - a4.component_mul(&c3.component_mul(&e3))
                    - gain_d2 * tr_mul(&gain_d2, &c4.component_mul(&e4)) * half[3]
                    + gain_d2 * d2_hat
                    + x4c_rate
            }
            None => {
                for i in 0..3 {
                    self.barrier
                        .check(e4[i], self.kb[3][i], self.kb_sq[3][i], "e4", i, checks);
                }
                V3::zeros()
            }
        };

        // Step 5, Eq. (31).
        let e5 = x.x5;
        let (c5, a5) = self
            .barrier
            .flagged(e5, self.kb5, self.kb5_sq, "e5", 0, checks);
        let alpha5 = -k[4] * e5 * a5 - eps[5] * c5 * e5;
        let x6c = if init { alpha5 } else { state[X6C] };
        let gamma6 = x6c - alpha5;
        let x6c_rate = -gamma6 / lam[3];

        // Step 6, Eq. (36), with n = h3 J⁻¹.
        let e6 = x.x6 - x6c;
        let u2 = match law {
            Some(lin) => {
                let (c6, a6) = self
                    .barrier
                    .flagged(e6, self.kb6, self.kb6_sq, "e6", 0, checks);
                let n = lin.torque_to_x6;
                -k[5] * e6 * a6 - c5 * a6 * e5 - half[4] * c6 * n.dot(&n) * e6 - n.dot(&d2_hat)
                    + x6c_rate
            }
            None => {
                self.barrier
                    .check(e6, self.kb6, self.kb6_sq, "e6", 0, checks);
                T::zero()
            }
        };

        Cascade {
            u1,
            u2,
            errors: TrackingErrors {
                e1,
                e2,
                e3,
                e4,
                e5,
                e6,
            },
            gamma: [gamma2, gamma3, gamma4],
            gamma6,
            filter_rates: [x2c_rate, x3c_rate, x4c_rate],
            filter_rate_yaw: x6c_rate,
            d1_hat,
            d2_hat,
            alpha: ([alpha1, alpha2, alpha3], alpha5),
        }
    }

    /// The filter states of an initialisation pass ([`Self::cascade`] with `init`) into
    /// `state`.
    #[inline(always)]
    pub fn initial_filters(c: &Cascade<T>, state: &mut [T]) {
        let ([a1, a2, a3], a5) = c.alpha;
        set_vec(state, X2C, &a1);
        set_vec(state, X3C, &a2);
        set_vec(state, X4C, &a3);
        state[X6C] = a5;
    }

    /// Observer dynamics Eq. (7), (9) with the `applied` input, and the filters
    /// λ ẋc + xc = α  ⇒  ẋc = −γ/λ, Eq. (14), (19), (24), (32), into `ds` (16 values).
    #[inline(always)]
    pub fn state_derivative_into(
        &self,
        x: &LinearizedOutputs<T>,
        c: &Cascade<T>,
        measurement: &Measurement<T>,
        applied: &ExtendedInput<T>,
        ds: &mut [T],
    ) {
        self.observers().derivatives_into(
            &x.x3,
            &measurement.plant.body_rate_rad_s,
            &applied.torque_n_m,
            (&c.d1_hat, &c.d2_hat),
            ds,
        );
        set_vec(ds, X2C, &c.filter_rates[0]);
        set_vec(ds, X3C, &c.filter_rates[1]);
        set_vec(ds, X4C, &c.filter_rates[2]);
        ds[X6C] = c.filter_rate_yaw;
    }

    /// x1..x6, the attitude, Steps 1–6 and the command in force: with `applied` (a held
    /// stage) x1..x6 suffice (no F, G, no law, no inverse) and the command is `applied`.
    #[inline(always)]
    pub fn at(
        &self,
        measurement: &Measurement<T>,
        reference: &ReferenceSample<T>,
        state: &[T],
        applied: Option<&ExtendedInput<T>>,
        checks: &mut impl LawChecks<T>,
    ) -> LawPoint<T> {
        let (attitude, lin, outputs) = linearized(
            &self.model,
            measurement,
            reference,
            applied.is_none(),
            checks,
        );
        let cascade = self.cascade(measurement, &outputs, lin.as_ref(), state, false, checks);
        let command = match &lin {
            Some(lin) => lin.inverse_flagged(&cascade.u1, cascade.u2, checks),
            None => applied.copied().unwrap_or_default(),
        };
        LawPoint {
            outputs,
            attitude,
            cascade,
            command,
        }
    }
}

/// The measured attitude's trigonometry (checked), and x1..x6 of Eq. (5) with F, G of Eq. (6)
/// when the law is computed (`with_law`); a held stage needs x1..x6 alone. What every law
/// written over [`Real`] starts from.
#[inline(always)]
pub(crate) fn linearized<T: Real>(
    model: &Prepared<T>,
    measurement: &Measurement<T>,
    reference: &ReferenceSample<T>,
    with_law: bool,
    checks: &mut impl Checks<T, ModelError>,
) -> (Attitude<T>, Option<Linearization<T>>, LinearizedOutputs<T>) {
    let (plant, thrust) = (&measurement.plant, &measurement.thrust);
    let attitude = Attitude::flagged(&plant.attitude_rad, checks);
    let lin = with_law.then(|| Linearization::at(model, plant, thrust, reference, attitude));
    let outputs = match &lin {
        Some(lin) => lin.outputs,
        None => LinearizedOutputs::of(model, plant, thrust, reference, &attitude),
    };
    (attitude, lin, outputs)
}

/// A law's point at `f64` with its first failed check as the error.
#[inline(always)]
pub(crate) fn with_first_cause<V>(
    at: impl FnOnce(&mut FirstCause<ControlError>) -> V,
) -> Result<V, ControlError> {
    let mut checks = FirstCause::new();
    let value = at(&mut checks);
    checks.result(value)
}
