//! Sums of sinusoids per axis: the paper's Section 5 disturbance.

use crate::math::Vec3;

/// One term `amplitude · sin(ω t + phase)`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sinusoid {
    /// Amplitude, in the unit of the signal (m/s² for d1, N·m for d2).
    pub amplitude: f64,
    /// Angular frequency ω, rad/s.
    pub angular_rate_rad_s: f64,
    /// Phase, rad.
    #[serde(default)]
    pub phase_rad: f64,
}

impl Sinusoid {
    /// `amplitude · sin(ω t + phase)`, evaluated as `amplitude · sin(ω t)` when the phase is
    /// zero and as `amplitude · (sin(ω t) cos(phase) + cos(ω t) sin(phase))` otherwise: one
    /// sine and cosine of ω t then serve every phase at that frequency (the runs of a Monte
    /// Carlo batch draw phases, not frequencies), and each term is computed the same way
    /// wherever it is evaluated.
    pub fn value(&self, t_s: f64) -> f64 {
        let wt = self.angular_rate_rad_s * t_s;
        let phase = Phase::of(self.phase_rad);
        self.amplitude * phase.shift(crate::math::sin(wt), || crate::math::cos(wt))
    }
    fn rate(&self, t_s: f64) -> f64 {
        self.amplitude
            * self.angular_rate_rad_s
            * crate::math::cos(self.angular_rate_rad_s * t_s + self.phase_rad)
    }
}

/// A sum of sinusoids on each axis of d1 and d2.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SinusoidalDisturbance {
    /// Terms of d1 per axis (x, y, z), m/s².
    pub force_m_s2: [Vec<Sinusoid>; 3],
    /// Terms of d2 per axis (x, y, z), N·m.
    pub moment_n_m: [Vec<Sinusoid>; 3],
}

fn sum(terms: &[Vec<Sinusoid>; 3], t_s: f64, f: fn(&Sinusoid, f64) -> f64) -> Vec3 {
    Vec3::from_fn(|i, _| terms[i].iter().map(|s| f(s, t_s)).sum())
}

impl SinusoidalDisturbance {
    /// Section 5: d1 = [1.5 sin 0.5t, 0.8 sin 0.4t, 1.3 sin 0.6t],
    /// d2 = [0.5 sin 0.45t, 0.6 sin 0.5t, 0.6 sin 0.4t].
    pub fn paper() -> Self {
        let s = |amplitude, angular_rate_rad_s| {
            vec![Sinusoid {
                amplitude,
                angular_rate_rad_s,
                phase_rad: 0.0,
            }]
        };
        Self {
            force_m_s2: [s(1.5, 0.5), s(0.8, 0.4), s(1.3, 0.6)],
            moment_n_m: [s(0.5, 0.45), s(0.6, 0.5), s(0.6, 0.4)],
        }
    }

    /// d1(t), m/s².
    pub fn force_m_s2(&self, t_s: f64) -> Vec3 {
        sum(&self.force_m_s2, t_s, Sinusoid::value)
    }

    /// d2(t), N·m.
    pub fn moment_n_m(&self, t_s: f64) -> Vec3 {
        sum(&self.moment_n_m, t_s, Sinusoid::value)
    }

    /// Bounds on ‖ḋ1‖ and ‖ḋ2‖ (Assumption 1's D1, D2) at `t_s`.
    pub fn rates(&self, t_s: f64) -> (Vec3, Vec3) {
        (
            sum(&self.force_m_s2, t_s, Sinusoid::rate),
            sum(&self.moment_n_m, t_s, Sinusoid::rate),
        )
    }
}

/// A term's phase, as its sine and cosine (`None`: zero).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Phase(Option<(f64, f64)>);

impl Phase {
    fn of(phase_rad: f64) -> Self {
        Self((phase_rad != 0.0).then(|| (crate::math::sin(phase_rad), crate::math::cos(phase_rad))))
    }

    /// sin(ω t + phase) from sin(ω t) and, when the phase is not zero, cos(ω t).
    #[inline(always)]
    fn shift(self, sin_wt: f64, cos_wt: impl FnOnce() -> f64) -> f64 {
        match self.0 {
            None => sin_wt,
            Some((sin_phase, cos_phase)) => sin_wt * cos_phase + cos_wt() * sin_phase,
        }
    }
}

/// The largest number of distinct frequencies evaluated on the stack, per call.
pub const STACK_FREQUENCIES: usize = 16;

/// sin(ω t) and cos(ω t) of one frequency at one time (cos only where a phase needs it).
pub type Wave = (f64, f64);

/// One term of a [`SinusoidBank`].
/// One term of a [`SinusoidBank`] as [`SinusoidBank::terms`] shows it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TermView {
    /// 0, 1, 2: d1 x, y, z; 3, 4, 5: d2 x, y, z.
    pub axis: usize,
    /// Amplitude (m/s² or N·m).
    pub amplitude: f64,
    /// Index of its frequency in [`SinusoidBank::frequencies`].
    pub frequency: usize,
    /// (sin φ, cos φ) of a nonzero phase φ; `None`: a·sin(ωt) alone.
    pub phase: Option<(f64, f64)>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Term {
    amplitude: f64,
    frequency: usize,
    phase: Phase,
}

/// [`SinusoidalDisturbance`] laid out for evaluation at many times: flat, allocation-free per
/// call, and one sine (and cosine, if a phase needs it) per distinct frequency for all the
/// terms at it (the paper's six terms have four). The sums are `force_m_s2`'s and
/// `moment_n_m`'s bit for bit: the same [`Sinusoid::value`] per term, added in the same order.
#[derive(Debug, Clone, PartialEq)]
pub struct SinusoidBank {
    /// The distinct ω, rad/s.
    frequencies: Vec<f64>,
    /// Whether a term at that frequency has a phase (and so needs cos ω t).
    needs_cos: Vec<bool>,
    /// Per axis of d1 then d2, the terms in order.
    terms: [Vec<Term>; 6],
}

/// The index of `value` in `list` (bit for bit), appended if new.
fn index_of(list: &mut Vec<f64>, value: f64) -> usize {
    match list.iter().position(|v| v.to_bits() == value.to_bits()) {
        Some(i) => i,
        None => {
            list.push(value);
            list.len() - 1
        }
    }
}

impl SinusoidBank {
    /// The bank of `d`.
    pub fn new(d: &SinusoidalDisturbance) -> Self {
        let mut frequencies = Vec::new();
        let mut terms: [Vec<Term>; 6] = Default::default();
        let axes = d.force_m_s2.iter().chain(d.moment_n_m.iter());
        for (axis, list) in terms.iter_mut().zip(axes) {
            for s in list {
                axis.push(Term {
                    amplitude: s.amplitude,
                    frequency: index_of(&mut frequencies, s.angular_rate_rad_s),
                    phase: Phase::of(s.phase_rad),
                });
            }
        }
        let mut needs_cos = vec![false; frequencies.len()];
        for term in terms.iter().flatten() {
            needs_cos[term.frequency] |= term.phase.0.is_some();
        }
        Self {
            frequencies,
            needs_cos,
            terms,
        }
    }

    /// The distinct frequencies ω of its terms, rad/s.
    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    /// Its terms in summation order: axis by axis (d1 x, y, z, then d2 x, y, z), each axis's
    /// terms in their order.
    pub fn terms(&self) -> impl Iterator<Item = TermView> + '_ {
        self.terms.iter().enumerate().flat_map(|(axis, list)| {
            list.iter().map(move |t| TermView {
                axis,
                amplitude: t.amplitude,
                frequency: t.frequency,
                phase: t.phase.0,
            })
        })
    }

    /// (d1 m/s², d2 N·m) at `t_s`.
    pub fn evaluate(&self, t_s: f64) -> (Vec3, Vec3) {
        let wave = |f: usize| wave(self.frequencies[f], self.needs_cos[f], t_s);
        if self.frequencies.len() > STACK_FREQUENCIES {
            return self.sum_with(wave);
        }
        let mut waves = [(0.0, 0.0); STACK_FREQUENCIES];
        for (f, w) in waves.iter_mut().enumerate().take(self.frequencies.len()) {
            *w = wave(f);
        }
        self.sum_with(|f| waves[f])
    }

    /// (d1 m/s², d2 N·m) from the waves of its frequencies at one time: `wave(f)` for the
    /// f-th of [`Self::frequencies`] (its cosine read only where a phase needs it).
    #[inline(always)]
    pub fn sum_with(&self, wave: impl Fn(usize) -> Wave) -> (Vec3, Vec3) {
        let axis = |k: usize| -> f64 {
            self.terms[k]
                .iter()
                .map(|term| {
                    let (sin_wt, cos_wt) = wave(term.frequency);
                    term.amplitude * term.phase.shift(sin_wt, || cos_wt)
                })
                .sum()
        };
        (
            Vec3::new(axis(0), axis(1), axis(2)),
            Vec3::new(axis(3), axis(4), axis(5)),
        )
    }
}

/// sin and (if `with_cos`) cos of `angular_rate_rad_s · t_s`, as [`Sinusoid::value`] takes them.
#[inline(always)]
fn wave(angular_rate_rad_s: f64, with_cos: bool, t_s: f64) -> Wave {
    let wt = angular_rate_rad_s * t_s;
    if with_cos {
        // One argument reduction for both: the bits of `sin` and `cos` (tested).
        crate::math::sin_cos(wt)
    } else {
        (crate::math::sin(wt), 0.0)
    }
}

/// The distinct frequencies of several banks (the runs of a lane batch): their waves at one
/// time, computed once, serve every bank.
#[derive(Debug, Clone, PartialEq)]
pub struct SharedFrequencies {
    frequencies: Vec<f64>,
    needs_cos: Vec<bool>,
    /// Per bank, its frequency indices into `frequencies`.
    maps: Vec<Vec<usize>>,
}

impl SharedFrequencies {
    /// The union of the frequencies of `banks`.
    pub fn new(banks: &[&SinusoidBank]) -> Self {
        let mut frequencies = Vec::new();
        let maps: Vec<Vec<usize>> = banks
            .iter()
            .map(|b| {
                b.frequencies
                    .iter()
                    .map(|&w| index_of(&mut frequencies, w))
                    .collect()
            })
            .collect();
        let mut needs_cos = vec![false; frequencies.len()];
        for (bank, map) in banks.iter().zip(&maps) {
            for (f, &needed) in bank.needs_cos.iter().enumerate() {
                needs_cos[map[f]] |= needed;
            }
        }
        Self {
            frequencies,
            needs_cos,
            maps,
        }
    }

    /// The distinct frequencies, rad/s.
    pub fn frequencies(&self) -> &[f64] {
        &self.frequencies
    }

    /// How many distinct frequencies.
    pub fn len(&self) -> usize {
        self.frequencies.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.frequencies.is_empty()
    }

    /// The waves of every frequency at `t_s` into `out` (at least [`Self::len`] long).
    pub fn waves(&self, t_s: f64, out: &mut [Wave]) {
        for (f, w) in out.iter_mut().enumerate().take(self.frequencies.len()) {
            *w = wave(self.frequencies[f], self.needs_cos[f], t_s);
        }
    }

    /// The frequency index map of bank `bank` (its position in [`Self::new`]'s list).
    pub fn map(&self, bank: usize) -> &[usize] {
        &self.maps[bank]
    }
}
