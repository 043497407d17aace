//! The time-only trigonometry of a Monte Carlo's time grid, computed once and read by every
//! batch: sin and cos of ω t for the disturbance frequencies and the helix's ω and ω_ψ, at
//! every time an RK4 run on the grid evaluates (t_k = k h and the step midpoints). The
//! runs of a Monte Carlo share the grid and, unless the file varies them, the frequencies
//! and the reference, so computing these once instead of once per batch changes no result:
//! the table holds the values each batch would compute (the same operations on the same
//! times). A batch whose frequencies the table lacks computes its own.

use crate::disturbance::Wave;
use crate::math::sin_cos;
use crate::reference::{Helix, ReferenceKind, ReferenceSample};
use crate::sim::{Integrator, SimulationSettings};

/// A table larger than this is not built (the batches compute their own): 64 MiB, a 60 s
/// run at 1 kHz with 6 angular rates takes 11.5 MB.
const MAX_BYTES: usize = 64 << 20;

/// sin, cos of ω t on an RK4 time grid, for a set of angular rates ω.
#[derive(Debug, Clone)]
pub struct TimeTable {
    step_s: f64,
    steps: u64,
    rates: Vec<f64>,
    helix: Option<Helix>,
    /// Row 2k is t_k = k h, row 2k + 1 the midpoint of step k; one column per rate.
    trig: Vec<Wave>,
}

impl TimeTable {
    /// The table for RK4 runs of `settings` that follow `reference` and have disturbance
    /// frequencies `frequencies` (rad/s). `None` for another integrator, or a grid too long
    /// for [`MAX_BYTES`].
    pub fn new(
        settings: &SimulationSettings,
        reference: &ReferenceKind,
        frequencies: &[f64],
    ) -> Option<Self> {
        let Integrator::Rk4 { step_s, .. } = settings.integrator else {
            return None;
        };
        let steps = (settings.horizon_s / step_s).round() as u64;
        let helix = match reference {
            ReferenceKind::Helix(h) => Some(*h),
            ReferenceKind::Setpoint(_) => None,
        };
        let mut rates: Vec<f64> = Vec::new();
        let helix_rates = helix.map(|h| h.angular_rates()).unwrap_or_default();
        let helix_rates = &helix_rates[..if helix.is_some() { 2 } else { 0 }];
        for &w in frequencies.iter().chain(helix_rates) {
            if !rates.iter().any(|r| r.to_bits() == w.to_bits()) {
                rates.push(w);
            }
        }
        let rows = usize::try_from(2 * steps + 1).ok()?;
        if rows.checked_mul(rates.len() * core::mem::size_of::<Wave>())? > MAX_BYTES {
            return None;
        }
        let mut trig = Vec::with_capacity(rows * rates.len());
        for k in 0..=steps {
            // The times of the RK4 loop (`simulate_lanes`), computed as it computes them.
            let t = k as f64 * step_s;
            trig.extend(rates.iter().map(|w| sin_cos(w * t)));
            if k < steps {
                let t_next = (k + 1) as f64 * step_s;
                let mid = t + 0.5 * (t_next - t);
                trig.extend(rates.iter().map(|w| sin_cos(w * mid)));
            }
        }
        Some(Self {
            step_s,
            steps,
            rates,
            helix,
            trig,
        })
    }

    /// Whether runs with `settings` step on this table's grid.
    pub fn fits(&self, settings: &SimulationSettings) -> bool {
        matches!(settings.integrator, Integrator::Rk4 { step_s, .. } if step_s.to_bits() == self.step_s.to_bits())
            && (settings.horizon_s / self.step_s).round() as u64 == self.steps
    }

    /// The column of angular rate `w`, if the table has it.
    pub(super) fn column(&self, w: f64) -> Option<usize> {
        self.rates.iter().position(|r| r.to_bits() == w.to_bits())
    }

    /// Row `row` (2k: t_k; 2k + 1: the midpoint of step k).
    #[inline(always)]
    pub(super) fn row(&self, row: usize) -> &[Wave] {
        let n = self.rates.len();
        &self.trig[row * n..(row + 1) * n]
    }

    /// The reference the table was built for, if a helix (whose sample it can give).
    pub(super) fn helix(&self) -> Option<&Helix> {
        self.helix.as_ref()
    }

    /// The helix's sample at `t_s`, from row `row` (which holds `t_s`).
    #[inline(always)]
    pub(super) fn helix_sample(
        &self,
        helix_columns: [usize; 2],
        row: usize,
        t_s: f64,
    ) -> Option<ReferenceSample> {
        let trig = self.row(row);
        self.helix
            .map(|h| h.sample_with(t_s, [trig[helix_columns[0]], trig[helix_columns[1]]]))
    }
}
