//! What every fixed-step run shares, on one lane or many: the time grid (steps, log rows,
//! controller samples), the loop over it ([`fly_grid`], the one sampled-data loop, whose
//! parts each kind of run gives as [`Lockstep`]) and the computation delay's line of
//! waiting commands.

use super::SimulationSettings;

/// Longest computation delay, in samples.
pub const MAX_DELAY_SAMPLES: u32 = 16;

/// The grid of a fixed-step run: step k at t = k·h up to the horizon, a log row every
/// `output_interval_s / h` steps (at least every step), a controller sample every `period`
/// steps (none for continuous-time control).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Grid {
    /// h, s.
    pub step_s: f64,
    /// The last step's index: horizon / h, rounded.
    pub steps: u64,
    log_every: u64,
    period: Option<u32>,
}

impl Grid {
    /// The grid of `settings` with step `step_s` and a controller sample every `period`
    /// steps.
    pub fn new(settings: &SimulationSettings, step_s: f64, period: Option<u32>) -> Self {
        Self {
            step_s,
            steps: Self::steps_of(settings, step_s),
            log_every: ((settings.output_interval_s / step_s).round() as u64).max(1),
            period,
        }
    }

    /// The last step's index of a run of `settings` with step `step_s`.
    pub fn steps_of(settings: &SimulationSettings, step_s: f64) -> u64 {
        (settings.horizon_s / step_s).round() as u64
    }

    /// The time of step `k`, s.
    #[inline(always)]
    pub fn t_s(&self, k: u64) -> f64 {
        k as f64 * self.step_s
    }

    /// Whether step `k` is a log row.
    #[inline(always)]
    pub fn is_row(&self, k: u64) -> bool {
        k.is_multiple_of(self.log_every)
    }

    /// Whether step `k` is a controller sample.
    #[inline(always)]
    pub fn is_sample(&self, k: u64) -> bool {
        self.period.is_some_and(|p| k.is_multiple_of(u64::from(p)))
    }

    /// The controller period, s (h × the period in steps).
    pub fn period_s(&self) -> Option<f64> {
        self.period.map(|p| self.step_s * f64::from(p))
    }
}

/// Runs that fly one grid in lockstep — one run on the scalar path (`rk4_loop`), or a batch
/// on the lanes (`sim::lanes`) — given as the parts of a grid point, in the order
/// [`fly_grid`] calls them, each only while [`Lockstep::flying`].
pub(crate) trait Lockstep {
    /// Whether any run still flies.
    fn flying(&self) -> bool;
    /// At a controller sample, before the point: the sensors' draw (and the controller's
    /// sample, where the point's evaluation is not also the sample's).
    fn sample(&mut self, k: u64);
    /// The point at step `k`: the closed loop there as the plant flies it (at a sample if
    /// `sampled`), each run's sample for its sink (a log row if `row`), and the first RK4
    /// stage of the step from there.
    fn point(&mut self, k: u64, sampled: bool, row: bool);
    /// The step from `k` to `k + 1` with the held commands, and what the step passed (the
    /// in-loop turbulence's grid).
    fn step(&mut self, k: u64);
}

/// The sampled-data loop over `grid`: at each step a sample when due, the point, then the
/// step to the next, until the horizon or until no run flies (asked after each part).
#[inline(always)]
pub(crate) fn fly_grid(grid: &Grid, runs: &mut impl Lockstep) {
    for k in 0..=grid.steps {
        if !runs.flying() {
            break;
        }
        let sampled = grid.is_sample(k);
        if sampled {
            runs.sample(k);
            if !runs.flying() {
                break;
            }
        }
        runs.point(k, sampled, grid.is_row(k));
        if k == grid.steps || !runs.flying() {
            break;
        }
        runs.step(k);
    }
}

/// Commands waiting out a computation delay of `delay` samples: the command of sample k is
/// applied from sample k + delay, the first one until then (a ring of `MAX_DELAY_SAMPLES`
/// + 1, no allocation).
#[derive(Debug, Clone, Copy)]
pub(crate) struct DelayLine<C: Copy> {
    delay: usize,
    taken: usize,
    ring: [C; MAX_DELAY_SAMPLES as usize + 1],
}

impl<C: Copy> DelayLine<C> {
    /// An empty line of `delay_samples` (at most [`MAX_DELAY_SAMPLES`]); `fill` is never
    /// given out.
    pub fn new(delay_samples: u32, fill: C) -> Self {
        Self {
            delay: delay_samples.min(MAX_DELAY_SAMPLES) as usize,
            taken: 0,
            ring: [fill; MAX_DELAY_SAMPLES as usize + 1],
        }
    }

    /// The delay, in samples.
    pub fn delay(&self) -> usize {
        self.delay
    }

    /// This sample's command in, the command due now out.
    pub fn push(&mut self, command: C) -> C {
        let len = self.ring.len();
        self.ring[self.taken % len] = command;
        let due = self.ring[self.taken.saturating_sub(self.delay) % len];
        self.taken += 1;
        due
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sample k's command comes out at sample k + delay, the first before then, for every
    /// delay up to the longest and past it (clamped), over many turns of the ring.
    #[test]
    fn a_command_comes_out_delay_samples_later() {
        for delay in [0, 1, 2, 7, MAX_DELAY_SAMPLES, MAX_DELAY_SAMPLES + 5] {
            let d = u64::from(delay.min(MAX_DELAY_SAMPLES));
            let mut line = DelayLine::new(delay, u64::MAX);
            for k in 0..200u64 {
                assert_eq!(
                    line.push(k),
                    k.saturating_sub(d),
                    "delay {delay}, sample {k}"
                );
            }
        }
    }

    /// A horizon and a log interval (the grid reads no more of the settings).
    fn settings(horizon_s: f64, output_interval_s: f64) -> SimulationSettings {
        SimulationSettings {
            horizon_s,
            output_interval_s,
            integrator: super::super::Integrator::Dop853 {
                rtol: 1e-9,
                atol: 1e-9,
                max_steps: 1,
            },
        }
    }

    /// What a [`Lockstep`] is asked, in order: one call per part of each point.
    struct Recorder {
        calls: Vec<(char, u64)>,
        stop_at: Option<(char, u64)>,
        flying: bool,
    }

    impl Recorder {
        fn record(&mut self, part: char, k: u64) {
            self.calls.push((part, k));
            if self.stop_at == Some((part, k)) {
                self.flying = false;
            }
        }
    }

    impl Lockstep for Recorder {
        fn flying(&self) -> bool {
            self.flying
        }
        fn sample(&mut self, k: u64) {
            self.record('s', k);
        }
        fn point(&mut self, k: u64, sampled: bool, row: bool) {
            assert_eq!(sampled, self.calls.last() == Some(&('s', k)), "step {k}");
            self.record(if row { 'R' } else { 'p' }, k);
        }
        fn step(&mut self, k: u64) {
            self.record('h', k);
        }
    }

    fn flown(stop_at: Option<(char, u64)>) -> Vec<(char, u64)> {
        let settings = settings(0.006, 0.003);
        let mut runs = Recorder {
            calls: Vec::new(),
            stop_at,
            flying: true,
        };
        fly_grid(&Grid::new(&settings, 0.001, Some(2)), &mut runs);
        runs.calls
    }

    /// The loop: a sample when due before its point, the point (a row every third step),
    /// then the step to the next, none after the last point; a run that stops at a sample,
    /// a point or a step is asked nothing more.
    #[test]
    fn the_loop_calls_sample_point_step_in_order_and_stops_with_the_runs() {
        let s = |k| ('s', k);
        let (p, r, h) = (|k| ('p', k), |k| ('R', k), |k| ('h', k));
        #[rustfmt::skip]
        let whole = [
            s(0), r(0), h(0), p(1), h(1), s(2), p(2), h(2), r(3), h(3),
            s(4), p(4), h(4), p(5), h(5), s(6), r(6),
        ];
        assert_eq!(flown(None), whole);
        assert_eq!(flown(Some(s(2))), whole[..6]);
        assert_eq!(flown(Some(p(1))), whole[..4]);
        assert_eq!(flown(Some(h(3))), whole[..10]);
    }

    /// The grid's rows, samples and last step as the settings say.
    #[test]
    fn the_grid_counts_rows_and_samples() {
        let settings = settings(1.0, 0.01);
        let g = Grid::new(&settings, 0.001, Some(4));
        assert_eq!(g.steps, 1000);
        assert!(g.is_row(0) && g.is_row(10) && !g.is_row(5));
        assert!(g.is_sample(8) && !g.is_sample(6));
        assert_eq!(g.period_s(), Some(0.004));
        assert!(!Grid::new(&settings, 0.001, None).is_sample(0));
        // An output interval below the step logs every step.
        let every = SimulationSettings {
            output_interval_s: 1e-6,
            ..settings
        };
        assert!(Grid::new(&every, 0.001, None).is_row(3));
    }
}
