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
use crate::sim::run::Grid;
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
    /// for 64 MiB of table (a 60 s run at 1 kHz with six rates takes 11.5 MB).
    pub fn new(
        settings: &SimulationSettings,
        reference: &ReferenceKind,
        frequencies: &[f64],
    ) -> Option<Self> {
        let Integrator::Rk4 { step_s, .. } = settings.integrator else {
            return None;
        };
        if settings.refusal().is_some() {
            return None;
        }
        let grid = Grid::new(settings, step_s, None);
        let steps = grid.steps;
        let helix = match reference {
            ReferenceKind::Helix(h) => Some(*h),
            ReferenceKind::Setpoint(_)
            | ReferenceKind::FigureEight(_)
            | ReferenceKind::Waypoints(_)
            | ReferenceKind::Table(_) => None,
        };
        let mut rates: Vec<f64> = Vec::new();
        let helix_rates = helix.map(|h| h.angular_rates()).unwrap_or_default();
        let helix_rates = &helix_rates[..if helix.is_some() { 2 } else { 0 }];
        for &w in frequencies.iter().chain(helix_rates) {
            if !rates.iter().any(|r| r.to_bits() == w.to_bits()) {
                rates.push(w);
            }
        }
        let rows = usize::try_from(steps.checked_mul(2)?.checked_add(1)?).ok()?;
        if rows.checked_mul(rates.len() * core::mem::size_of::<Wave>())? > MAX_BYTES {
            return None;
        }
        let mut trig = Vec::with_capacity(rows * rates.len());
        for k in 0..=steps {
            // The times of the RK4 loop (`simulate_lanes`), computed as it computes them.
            let t = grid.t_s(k);
            trig.extend(rates.iter().map(|w| sin_cos(w * t)));
            if k < steps {
                let t_next = grid.t_s(k + 1);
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
            && Grid::steps_of(settings, self.step_s) == self.steps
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{Reference, Setpoint};

    fn rk4(horizon_s: f64, step_s: f64) -> SimulationSettings {
        SimulationSettings {
            horizon_s,
            output_interval_s: 0.01,
            integrator: Integrator::Rk4 {
                step_s,
                controller_period_steps: Some(1),
                delay_samples: 0,
            },
        }
    }

    /// Rows 2k and 2k + 1 hold sin_cos at the RK4 loop's t_k and midpoint, for every rate
    /// (frequencies first, then the helix's two, each once), and the helix sample from them
    /// is the helix's own.
    #[test]
    fn rows_hold_the_loops_times() {
        let helix = Helix::paper();
        let frequencies = [0.5, 0.4, 0.5, 0.1];
        let table =
            TimeTable::new(&rk4(2.0, 1e-3), &ReferenceKind::Helix(helix), &frequencies).unwrap();
        assert_eq!(table.rates, vec![0.5, 0.4, 0.1, 0.2]);
        let columns = [table.column(0.2).unwrap(), table.column(0.1).unwrap()];
        for k in [0u64, 1, 777, 1999, 2000] {
            let t = k as f64 * 1e-3;
            let mut times = vec![(2 * k as usize, t)];
            if k < 2000 {
                let t_next = (k + 1) as f64 * 1e-3;
                times.push((2 * k as usize + 1, t + 0.5 * (t_next - t)));
            }
            for (row, t_s) in times {
                for (c, w) in table.rates.iter().enumerate() {
                    let (s, co) = table.row(row)[c];
                    let (s0, c0) = sin_cos(w * t_s);
                    assert_eq!((s.to_bits(), co.to_bits()), (s0.to_bits(), c0.to_bits()));
                }
                let sample = table.helix_sample(columns, row, t_s).unwrap();
                assert_eq!(format!("{sample:?}"), format!("{:?}", helix.sample(t_s)));
            }
        }
        assert!(table.fits(&rk4(2.0, 1e-3)));
        assert!(!table.fits(&rk4(3.0, 1e-3)));
        assert!(!table.fits(&rk4(2.0, 2e-3)));
    }

    #[test]
    fn no_table_for_dop853_or_a_grid_too_long() {
        let setpoint = ReferenceKind::Setpoint(Setpoint::default());
        let mut dop = rk4(60.0, 1e-3);
        dop.integrator = Integrator::Dop853 {
            rtol: 1e-9,
            atol: 1e-9,
            max_steps: 1000,
        };
        assert!(TimeTable::new(&dop, &setpoint, &[0.5]).is_none());
        assert!(TimeTable::new(&rk4(60.0, 1e-3), &setpoint, &[0.5]).is_some());
        let many: Vec<f64> = (1..=40).map(f64::from).collect();
        assert!(TimeTable::new(&rk4(3600.0, 1e-3), &setpoint, &many).is_none());
        let table = TimeTable::new(&rk4(1.0, 1e-3), &setpoint, &[0.5]).unwrap();
        assert!(table.helix().is_none());
    }
}
