//! The environment: the disturbances d1 (force per unit mass, m/s², earth frame) and d2
//! (moment, N·m, body frame) of Eq. (1).
//!
//! An [`Environment`] sums, each optional:
//!
//! * direct disturbances: sums of sinusoids per axis ([`SinusoidalDisturbance`], the
//!   paper's) and constants or steps ([`StepDisturbance`]);
//! * wind ([`Wind`]): a mean wind with shear, the MIL-F-8785C discrete 1 − cos gust and
//!   Dryden turbulence (MIL-F-8785C, low altitude), acting through an aerodynamic drag model
//!   ([`Drag`]) on the velocity relative to the air (force → d1, optionally moment → d2).
//!
//! d1 and d2 are what the plant feels; the run logs them so the observers can be judged.

mod drag;
pub mod dryden;
mod dryden_field;
mod gust;
mod sinusoid;
mod wind;

pub use drag::{Drag, DragOf};
pub use dryden::{DrydenTurbulence, Severity, TurbulenceSeries};
pub use dryden_field::{DrydenField, DrydenFieldSpec, Segment};
pub use gust::DiscreteGust;
pub use sinusoid::{
    SharedFrequencies, Sinusoid, SinusoidBank, SinusoidalDisturbance, TermView, Wave,
    STACK_FREQUENCIES,
};
pub use wind::{AirSample, MeanWind, Shear, ShearOf, Turbulence, Wind, WindOf, WindShape};

use crate::math::Vec3;
use crate::model::{Attitude, PlantState};

/// A constant (from `time_s = 0`) or step disturbance.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StepDisturbance {
    /// Onset time, s (0 for a constant).
    pub time_s: f64,
    /// Force per unit mass added to d1 from the onset, m/s² (earth frame).
    pub force_m_s2: [f64; 3],
    /// Moment added to d2 from the onset, N·m (body frame).
    pub moment_n_m: [f64; 3],
}

/// The most sinusoid terms one axis of d1 or d2 may sum, and the most steps a scenario may
/// add: every evaluation of the closed loop sums them all, so this bounds a run's cost per
/// step (a 4 MiB scenario could otherwise list ~10⁵ terms and fly for hours).
pub const MAX_TERMS: usize = 256;

/// Everything that disturbs the plant.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Environment {
    /// Sums of sinusoids.
    pub sinusoids: SinusoidalDisturbance,
    /// Constants and steps.
    pub steps: Vec<StepDisturbance>,
    /// Wind acting through drag.
    pub wind: Option<Wind>,
}

impl Environment {
    /// The paper's Section 5 disturbances.
    pub fn paper() -> Self {
        Self {
            sinusoids: SinusoidalDisturbance::paper(),
            ..Self::default()
        }
    }

    /// (d1, d2) at `t_s` for the plant in `state` (the wind force depends on its velocity
    /// and attitude), with the turbulence that needs no flight ([`Wind::series_turbulence`]).
    pub fn evaluate(&self, t_s: f64, state: &PlantState) -> (Vec3, Vec3) {
        let uvw = self.series_turbulence(t_s);
        self.add_state_dependent(t_s, state, self.time_dependent(t_s), &uvw)
    }

    /// [`Wind::series_turbulence`], or none without a wind.
    pub fn series_turbulence(&self, t_s: f64) -> Vec3 {
        self.wind
            .as_ref()
            .map_or_else(Vec3::zeros, |w| w.series_turbulence(t_s))
    }

    /// The air at `t_s` around the plant in `state` with the turbulence `uvw` (still air
    /// without a wind).
    pub fn air_at(&self, t_s: f64, state: &PlantState, uvw: &Vec3) -> AirSample {
        match &self.wind {
            Some(w) => w.air_at(t_s, &state.position_m, &state.velocity_m_s, uvw),
            None => AirSample::still(&state.position_m, &state.velocity_m_s),
        }
    }

    /// The part of (d1, d2) that depends on time alone (sinusoids, steps).
    pub fn time_dependent(&self, t_s: f64) -> (Vec3, Vec3) {
        let sinusoids = (
            self.sinusoids.force_m_s2(t_s),
            self.sinusoids.moment_n_m(t_s),
        );
        with_steps(&self.steps, t_s, sinusoids)
    }

    /// `time_part` plus the state-dependent part (wind through drag, with the turbulence
    /// `uvw`).
    pub fn add_state_dependent(
        &self,
        t_s: f64,
        state: &PlantState,
        time_part: (Vec3, Vec3),
        uvw: &Vec3,
    ) -> (Vec3, Vec3) {
        let rotation = || Attitude::new(&state.attitude_rad).rotation();
        self.add_state_dependent_with(t_s, state, rotation, time_part, uvw)
    }

    /// [`Environment::add_state_dependent`] with the rotation R of `state`'s attitude from
    /// `rotation` (asked for only with a wind).
    pub fn add_state_dependent_with(
        &self,
        t_s: f64,
        state: &PlantState,
        rotation: impl FnOnce() -> crate::math::Mat3,
        time_part: (Vec3, Vec3),
        uvw: &Vec3,
    ) -> (Vec3, Vec3) {
        let (mut d1, mut d2) = time_part;
        if let Some(w) = &self.wind {
            let air = w.velocity_m_s(t_s, &state.position_m, uvw);
            let (f, m) = w
                .drag
                .force_and_moment(&(state.velocity_m_s - air), &rotation());
            d1 += f;
            d2 += m;
        }
        (d1, d2)
    }
}

/// The time-dependent part of an [`Environment`] (sinusoids and steps), prepared for
/// evaluation at many times: [`Environment::time_dependent`] bit for bit, with one sine (and
/// cosine) per distinct frequency ([`SinusoidBank`]) and no allocation per call.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDisturbance {
    sinusoids: SinusoidBank,
    steps: Vec<StepDisturbance>,
}

impl TimeDisturbance {
    /// The time-dependent part of `environment`.
    pub fn new(environment: &Environment) -> Self {
        Self {
            sinusoids: SinusoidBank::new(&environment.sinusoids),
            steps: environment.steps.clone(),
        }
    }

    /// Its sinusoids.
    pub fn sinusoids(&self) -> &SinusoidBank {
        &self.sinusoids
    }

    /// Its steps (and constants), in the order they are added.
    pub fn steps(&self) -> &[StepDisturbance] {
        &self.steps
    }

    /// (d1 m/s², d2 N·m) at `t_s`.
    pub fn evaluate(&self, t_s: f64) -> (Vec3, Vec3) {
        with_steps(&self.steps, t_s, self.sinusoids.evaluate(t_s))
    }

    /// (d1 m/s², d2 N·m) at `t_s` from the waves of its sinusoids' frequencies there
    /// ([`SinusoidBank::sum_with`]), as [`Self::evaluate`] gives them.
    #[inline(always)]
    pub fn evaluate_with(&self, t_s: f64, wave: impl Fn(usize) -> Wave) -> (Vec3, Vec3) {
        with_steps(&self.steps, t_s, self.sinusoids.sum_with(wave))
    }
}

/// The sinusoids' (d1, d2) plus every step that has begun by `t_s`, in order.
#[inline(always)]
pub(crate) fn with_steps(
    steps: &[StepDisturbance],
    t_s: f64,
    sinusoids: (Vec3, Vec3),
) -> (Vec3, Vec3) {
    let (mut d1, mut d2) = sinusoids;
    for s in steps.iter().filter(|s| t_s >= s.time_s) {
        d1 += Vec3::from(s.force_m_s2);
        d2 += Vec3::from(s.moment_n_m);
    }
    (d1, d2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn term(amplitude: f64, angular_rate_rad_s: f64, phase_rad: f64) -> Sinusoid {
        Sinusoid {
            amplitude,
            angular_rate_rad_s,
            phase_rad,
        }
    }

    fn assert_same(environment: &Environment) {
        let prepared = TimeDisturbance::new(environment);
        for k in 0..2_000 {
            let t_s = k as f64 * 0.0137;
            let (a1, a2) = environment.time_dependent(t_s);
            let (b1, b2) = prepared.evaluate(t_s);
            for i in 0..3 {
                assert_eq!(a1[i].to_bits(), b1[i].to_bits(), "d1[{i}] at {t_s} s");
                assert_eq!(a2[i].to_bits(), b2[i].to_bits(), "d2[{i}] at {t_s} s");
            }
        }
    }

    /// The prepared layout is `time_dependent` bit for bit: the paper's terms (shared
    /// arguments), phases, several terms per axis, steps, an empty axis, and more distinct
    /// arguments than are shared.
    #[test]
    fn time_disturbance_is_time_dependent_bit_for_bit() {
        assert_same(&Environment::paper());
        let mut e = Environment::paper();
        e.sinusoids.force_m_s2[0].push(term(0.3, 0.5, 0.25));
        e.sinusoids.force_m_s2[1].push(term(-0.7, 0.5, 0.0));
        e.sinusoids.moment_n_m[2].clear();
        e.steps = vec![
            StepDisturbance {
                time_s: 5.0,
                force_m_s2: [0.5, 0.0, -0.25],
                moment_n_m: [0.0, 0.1, 0.0],
            },
            StepDisturbance::default(),
        ];
        assert_same(&e);
        let mut many = Environment::default();
        for j in 0..40 {
            many.sinusoids.force_m_s2[j % 3].push(term(0.1 * j as f64, 0.05 * j as f64, 0.1));
            many.sinusoids.moment_n_m[j % 3].push(term(0.2, 0.05 * (j % 7) as f64, 0.0));
        }
        assert_same(&many);
        assert_same(&Environment::default());
    }

    /// Shared frequencies are found: the paper's six terms take four sines.
    #[test]
    fn paper_terms_share_four_frequencies() {
        let bank = SinusoidBank::new(&SinusoidalDisturbance::paper());
        assert_eq!(bank.frequencies(), &[0.5, 0.4, 0.6, 0.45]);
    }

    /// The waves of a union of frequencies serve each bank bit for bit.
    #[test]
    fn shared_frequencies_serve_each_bank() {
        let mut a = Environment::paper();
        a.sinusoids.force_m_s2[0][0].phase_rad = 1.25;
        let mut b = Environment::paper();
        b.sinusoids.moment_n_m[1].push(term(0.4, 0.9, -2.0));
        b.sinusoids.force_m_s2[2][0].phase_rad = 0.5;
        let prepared = [TimeDisturbance::new(&a), TimeDisturbance::new(&b)];
        let shared = SharedFrequencies::new(&prepared.each_ref().map(|p| p.sinusoids()));
        assert_eq!(shared.len(), 5);
        let mut waves = [(0.0, 0.0); STACK_FREQUENCIES];
        for k in 0..1_000 {
            let t_s = k as f64 * 0.031;
            shared.waves(t_s, &mut waves);
            for (i, p) in prepared.iter().enumerate() {
                let map = shared.map(i);
                let (s1, s2) = p.evaluate_with(t_s, |f| waves[map[f]]);
                let (e1, e2) = [&a, &b][i].time_dependent(t_s);
                for j in 0..3 {
                    assert_eq!(
                        s1[j].to_bits(),
                        e1[j].to_bits(),
                        "bank {i} d1[{j}] at {t_s}"
                    );
                    assert_eq!(
                        s2[j].to_bits(),
                        e2[j].to_bits(),
                        "bank {i} d2[{j}] at {t_s}"
                    );
                }
            }
        }
    }
}
