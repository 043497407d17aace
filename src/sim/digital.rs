//! The imperfect loop: actuator limits and sensors (noise and bias).
//!
//! * [`ActuatorLimits`] clamp what the plant receives: T_M to a range (the thrust command
//!   state T_M of the dynamic extension integrates freely; the rotor delivers the clamped
//!   value), |Ṫ_M| by zeroing T_M2 when it would push T_M1 beyond the limit, and T_T, a, b to
//!   ranges. With `told`, the controller's observers integrate with the limited input.
//!   Rate limits on T_T, a, b act per controller sample (sampled data only): each sample's
//!   (T_T, a, b) moves from the previous sample's by at most rate × period, and the moment
//!   they give at that sample's T_M is what is held.
//! * [`SensorModel`] adds a constant bias and, under sampled-data control, seeded Gaussian
//!   white noise drawn at each sample and held until the next, to what the controller reads.

use crate::model::{PlantState, RotorInputs};
use crate::num::{LaneCount, SupportedLaneCount};
use crate::num::{LaneMask, Lanes, Mask, Real};
use crate::streams::standard_normal;
use rand::rngs::ChaCha8Rng;

/// Limits on the inputs the plant receives.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorLimits {
    /// The controller's observers see the limited input.
    pub told: bool,
    /// [min, max] of T_M, N.
    pub thrust_n: Option<[f64; 2]>,
    /// max |Ṫ_M|, N/s.
    pub thrust_rate_n_s: Option<f64>,
    /// [min, max] of T_T, N.
    pub tail_thrust_n: Option<[f64; 2]>,
    /// [min, max] of a, rad.
    pub flap_a_rad: Option<[f64; 2]>,
    /// [min, max] of b, rad.
    pub flap_b_rad: Option<[f64; 2]>,
    /// max |Ṫ_T|, N/s (sampled data: per controller sample).
    pub tail_thrust_rate_n_s: Option<f64>,
    /// max |ȧ| and |ḃ|, rad/s (sampled data: per controller sample).
    pub flap_rate_rad_s: Option<f64>,
}

/// A range's bounds, ±∞ when there is none (`v.clamp(−∞, ∞)` is `v`, NaN included).
fn bounds(range: Option<[f64; 2]>) -> [f64; 2] {
    range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY])
}

fn clamp(v: f64, range: Option<[f64; 2]>) -> f64 {
    let [lo, hi] = bounds(range);
    clamp_to(v, lo, hi)
}

/// `v` limited to [lo, hi]: `f64::clamp`'s steps and bits (NaN stays NaN), without its
/// panic on a range a Rust caller did not validate (lo > hi gives hi), and a select the
/// lanes vectorize.
#[inline(always)]
fn clamp_to(v: f64, lo: f64, hi: f64) -> f64 {
    let v = if v < lo { lo } else { v };
    if v > hi {
        hi
    } else {
        v
    }
}

/// The magnitude limits of `N` runs, lane by lane: [`ActuatorLimits::limit_rotor`] of each
/// run on its lane (the same clamps, the same bits), gathered once for a batch.
#[derive(Debug, Clone, Copy)]
pub struct LaneLimits<const N: usize>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// Lower bounds of T_M, T_T, a, b, per lane.
    lo: [Lanes<N>; 4],
    /// Upper bounds of T_M, T_T, a, b, per lane.
    hi: [Lanes<N>; 4],
    /// max |Ṫ_M| per lane (∞ where `has_thrust_rate` does not hold), N/s.
    thrust_rate_n_s: Lanes<N>,
    /// The lanes whose runs limit Ṫ_M.
    has_thrust_rate: LaneMask<N>,
    /// The lanes whose observers see the limited input.
    pub told: LaneMask<N>,
}

impl<const N: usize> LaneLimits<N>
where
    LaneCount<N>: SupportedLaneCount,
{
    /// The limits of each run.
    pub fn new(runs: [ActuatorLimits; N]) -> Self {
        let ranges: [[[f64; 2]; N]; 4] = [
            core::array::from_fn(|i| bounds(runs[i].thrust_n)),
            core::array::from_fn(|i| bounds(runs[i].tail_thrust_n)),
            core::array::from_fn(|i| bounds(runs[i].flap_a_rad)),
            core::array::from_fn(|i| bounds(runs[i].flap_b_rad)),
        ];
        Self {
            lo: ranges.map(|r| Lanes::new(r.map(|[lo, _]| lo))),
            hi: ranges.map(|r| Lanes::new(r.map(|[_, hi]| hi))),
            thrust_rate_n_s: Lanes::from_fn(|i| runs[i].thrust_rate_n_s.unwrap_or(f64::INFINITY)),
            has_thrust_rate: LaneMask::from_fn(|i| runs[i].thrust_rate_n_s.is_some()),
            told: LaneMask::from_fn(|i| runs[i].told),
        }
    }

    /// Each lane's [`ActuatorLimits::limit_thrust_accel`].
    #[inline(always)]
    pub fn limit_thrust_accel(
        &self,
        thrust_rate_n_s: Lanes<N>,
        thrust_accel_n_s2: Lanes<N>,
    ) -> Lanes<N> {
        thrust_accel_within(
            self.has_thrust_rate,
            self.thrust_rate_n_s,
            thrust_rate_n_s,
            thrust_accel_n_s2,
        )
    }

    /// Each lane's [`ActuatorLimits::limit_rotor`].
    #[inline(always)]
    pub fn limit_rotor(&self, r: &RotorInputs<Lanes<N>>) -> RotorInputs<Lanes<N>> {
        let clamp = |v: Lanes<N>, j: usize| {
            let (lo, hi) = (&self.lo[j], &self.hi[j]);
            Lanes::new(core::array::from_fn(|i| clamp_to(v.0[i], lo.0[i], hi.0[i])))
        };
        RotorInputs {
            main_thrust_n: clamp(r.main_thrust_n, 0),
            tail_thrust_n: clamp(r.tail_thrust_n, 1),
            flap_a_rad: clamp(r.flap_a_rad, 2),
            flap_b_rad: clamp(r.flap_b_rad, 3),
        }
    }
}

impl ActuatorLimits {
    /// The rotor inputs after the magnitude limits.
    pub fn limit_rotor(&self, r: &RotorInputs) -> RotorInputs {
        RotorInputs {
            main_thrust_n: clamp(r.main_thrust_n, self.thrust_n),
            tail_thrust_n: clamp(r.tail_thrust_n, self.tail_thrust_n),
            flap_a_rad: clamp(r.flap_a_rad, self.flap_a_rad),
            flap_b_rad: clamp(r.flap_b_rad, self.flap_b_rad),
        }
    }

    /// True when rate limits on T_T, a or b are set.
    pub fn has_rotor_rate_limits(&self) -> bool {
        self.tail_thrust_rate_n_s.is_some() || self.flap_rate_rad_s.is_some()
    }

    /// `command` moved from `previous` by at most rate × `period_s` per input.
    pub fn slew(
        &self,
        previous: &RotorInputs,
        command: &RotorInputs,
        period_s: f64,
    ) -> RotorInputs {
        let step = |from: f64, to: f64, rate: Option<f64>| match rate {
            Some(r) => from + clamp_to(to - from, -r * period_s, r * period_s),
            None => to,
        };
        RotorInputs {
            main_thrust_n: command.main_thrust_n,
            tail_thrust_n: step(
                previous.tail_thrust_n,
                command.tail_thrust_n,
                self.tail_thrust_rate_n_s,
            ),
            flap_a_rad: step(
                previous.flap_a_rad,
                command.flap_a_rad,
                self.flap_rate_rad_s,
            ),
            flap_b_rad: step(
                previous.flap_b_rad,
                command.flap_b_rad,
                self.flap_rate_rad_s,
            ),
        }
    }

    /// T_M2 after the rate limit on T_M1.
    pub fn limit_thrust_accel(&self, thrust_rate_n_s: f64, thrust_accel_n_s2: f64) -> f64 {
        match self.thrust_rate_n_s {
            Some(max) => thrust_accel_within(true, max, thrust_rate_n_s, thrust_accel_n_s2),
            None => thrust_accel_n_s2,
        }
    }
}

/// T_M2 where |T_M1| may not pass `max` (where `limited` holds): zero when T_M1 is at the
/// limit (|T_M1| ≥ max) and T_M2 would push it further (T_M1·T_M2 > 0), T_M2 elsewhere.
#[inline(always)]
fn thrust_accel_within<T: Real>(limited: T::Mask, max: T, rate: T, accel: T) -> T {
    let zero = T::zero();
    let at_limit = rate.abs().ge(max).and(zero.lt(rate * accel));
    T::select(limited.and(at_limit), zero, accel)
}

/// Bias and noise of the measurements the controller reads.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorModel {
    /// Constant bias on (P, V, Ω, ω).
    pub bias: PlantState,
    /// Standard deviation of the white noise on (P, V, Ω, ω), per component.
    pub noise_sd: PlantState,
    /// Seed of the noise.
    pub seed: u64,
}

/// Offsets a [`SensorNoise`] draws at a time.
const DRAWN_AHEAD: usize = 32;

/// Draws the sensor noise sample by sample, from the model's seed: `DRAWN_AHEAD` samples
/// at a time, in order (the same draws as one at a time; the generator's and the normal
/// draws' code then runs in one go instead of between every step's).
pub struct SensorNoise {
    rng: ChaCha8Rng,
    /// Bias and standard deviation per state, in `PlantState::write_to`'s order.
    bias: [f64; PlantState::DIM],
    sd: [f64; PlantState::DIM],
    ahead: [PlantState; DRAWN_AHEAD],
    /// How many of `ahead` were handed out.
    used: usize,
}

impl SensorNoise {
    /// A fresh generator.
    pub fn new(model: &SensorModel) -> Self {
        let (mut bias, mut sd) = ([0.0; PlantState::DIM], [0.0; PlantState::DIM]);
        model.bias.write_to(&mut bias);
        model.noise_sd.write_to(&mut sd);
        Self {
            rng: crate::streams::stream(model.seed, crate::streams::Source::SensorNoise),
            bias,
            sd,
            ahead: [PlantState::default(); DRAWN_AHEAD],
            used: DRAWN_AHEAD,
        }
    }

    /// The next offset (bias + noise) to add to the true state.
    #[inline]
    pub fn next_offset(&mut self) -> PlantState {
        if self.used == DRAWN_AHEAD {
            self.draw_ahead();
        }
        self.used += 1;
        self.ahead[self.used - 1]
    }

    /// Fills `ahead` with the next `DRAWN_AHEAD` samples' offsets, in order: per sample a
    /// normal draw per state (position, velocity, attitude, body rate; x, y, z), times the
    /// state's sd, plus its bias.
    #[inline(never)]
    fn draw_ahead(&mut self) {
        for sample in &mut self.ahead {
            let mut offset = [0.0; PlantState::DIM];
            for (j, o) in offset.iter_mut().enumerate() {
                *o = self.bias[j] + self.sd[j] * standard_normal(&mut self.rng);
            }
            *sample = PlantState::from_slice(&offset);
        }
        self.used = 0;
    }
}

/// `state + offset`, component by component ([`PlantState::offset_by`]).
pub fn offset_state(state: &PlantState, offset: &PlantState) -> PlantState {
    state.offset_by(offset)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// Drawn ahead, the offsets are the stream's normals one sample at a time, in order
    /// (position, velocity, attitude, body rate; x, y, z), times each sd, plus the bias —
    /// across several refills.
    #[test]
    fn noise_drawn_ahead_is_the_stream_in_order() {
        let v = |a: f64, b: f64, c: f64| Vec3::new(a, b, c);
        let model = SensorModel {
            bias: PlantState {
                position_m: v(0.1, -0.2, 0.3),
                velocity_m_s: v(0.0, 0.01, 0.0),
                attitude_rad: v(0.001, 0.0, -0.002),
                body_rate_rad_s: v(0.0, 0.0, 0.5),
            },
            noise_sd: PlantState {
                position_m: v(0.002, 0.003, 0.004),
                velocity_m_s: v(0.1, 0.2, 0.3),
                attitude_rad: v(1e-4, 2e-4, 3e-4),
                body_rate_rad_s: v(5.0, 6.0, 7.0),
            },
            seed: 11,
        };
        let mut noise = SensorNoise::new(&model);
        let mut rng = crate::streams::stream(11, crate::streams::Source::SensorNoise);
        let (mut bias, mut sd) = ([0.0; 12], [0.0; 12]);
        model.bias.write_to(&mut bias);
        model.noise_sd.write_to(&mut sd);
        for sample in 0..3 * DRAWN_AHEAD + 5 {
            let mut got = [0.0; 12];
            noise.next_offset().write_to(&mut got);
            for j in 0..12 {
                let n = standard_normal(&mut rng);
                let want = bias[j] + sd[j] * n;
                assert_eq!(
                    got[j].to_bits(),
                    want.to_bits(),
                    "sample {sample}, state {j}"
                );
            }
        }
    }

    /// The clamp gives `f64::clamp`'s bits wherever that is defined (NaN, ±0, ±∞ included),
    /// on one run and on lanes, and does not panic where it is not (lo > hi, NaN bounds).
    #[test]
    fn clamp_is_f64_clamp_without_its_panics() {
        let values = [
            -2.5,
            -0.0,
            0.0,
            1.0,
            3.5,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        let ranges = [
            [-1.0, 2.0],
            [0.0, 0.0],
            [-0.0, 0.0],
            [f64::NEG_INFINITY, 1.0],
        ];
        for v in values {
            for [lo, hi] in ranges {
                assert_eq!(clamp_to(v, lo, hi).to_bits(), v.clamp(lo, hi).to_bits());
            }
        }
        assert_eq!(clamp_to(0.0, 5.0, 1.0), 1.0);
        assert_eq!(clamp_to(0.0, f64::NAN, f64::NAN), 0.0);
        let limits = ActuatorLimits {
            thrust_n: Some([80.0, 20.0]),
            flap_a_rad: Some([-0.1, 0.1]),
            tail_thrust_rate_n_s: Some(-1.0),
            ..Default::default()
        };
        let command = RotorInputs {
            main_thrust_n: 50.0,
            tail_thrust_n: 3.0,
            flap_a_rad: f64::NAN,
            flap_b_rad: 0.2,
        };
        let one = limits.limit_rotor(&command);
        assert_eq!(one.main_thrust_n, 20.0);
        assert!(one.flap_a_rad.is_nan());
        assert_eq!(one.flap_b_rad, 0.2);
        let lanes = LaneLimits::<2>::new([limits, ActuatorLimits::default()]);
        let wide = |x: f64| Lanes::new([x, x]);
        let both = lanes.limit_rotor(&RotorInputs {
            main_thrust_n: wide(50.0),
            tail_thrust_n: wide(3.0),
            flap_a_rad: wide(f64::NAN),
            flap_b_rad: wide(0.2),
        });
        assert_eq!(both.main_thrust_n.0, [20.0, 50.0]);
        assert!(both.flap_a_rad.0.iter().all(|a| a.is_nan()));
        // A negative rate limit slews to the nearest bound instead of panicking.
        let moved = limits.slew(
            &command,
            &RotorInputs {
                tail_thrust_n: 9.0,
                ..command
            },
            0.01,
        );
        assert!(moved.tail_thrust_n.is_finite());
    }
}
