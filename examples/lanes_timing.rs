use helictl::experiment::{closed_loop, proposed_controller};
use helictl::montecarlo::MonteCarloSpec;
use helictl::scenario::Scenario;
use helictl::sim::lanes::{simulate_lanes, LaneRun, LANES};
use helictl::sim::{simulate_with, LogSample};
fn main() {
    let text = std::fs::read_to_string("scenarios/montecarlo-paper.toml").unwrap();
    let base = Scenario::from_toml(&text).unwrap();
    let spec = MonteCarloSpec::from_toml(&text).unwrap();
    let s: Vec<Scenario> = (0..LANES as u64)
        .map(|i| spec.sample(&base, 1, i).unwrap().0)
        .collect();
    let c: Vec<_> = s.iter().map(proposed_controller).collect();
    let l: Vec<_> = s.iter().zip(&c).map(|(s, c)| closed_loop(s, c)).collect();
    for _ in 0..3 {
        let t0 = std::time::Instant::now();
        if std::env::var("LANES_ONLY").is_err() {
            for i in 0..LANES {
                simulate_with(
                    &l[i],
                    &s[i].initial,
                    &s[i].simulation,
                    &mut |_: &LogSample| {},
                );
            }
        }
        let scalar = t0.elapsed();
        let runs: [LaneRun; LANES] = std::array::from_fn(|i| LaneRun {
            closed_loop: &l[i],
            controller: &c[i],
            initial: &s[i].initial,
        });
        let t0 = std::time::Instant::now();
        let mut n0 = |_: &LogSample| {};
        let mut n1 = |_: &LogSample| {};
        let mut n2 = |_: &LogSample| {};
        let mut n3 = |_: &LogSample| {};
        let r = simulate_lanes(
            &runs,
            &s[0].simulation,
            Some(&s[0].reference),
            &mut [&mut n0, &mut n1, &mut n2, &mut n3],
        );
        let lanes = t0.elapsed();
        println!(
            "4 scalar runs {scalar:?}, 4 lanes {lanes:?}: {:.2}x  ({:?})",
            scalar.as_secs_f64() / lanes.as_secs_f64(),
            r.iter().map(|x| x.status.to_string()).collect::<Vec<_>>()
        );
    }
}
