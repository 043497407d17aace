//! Any bytes as a Monte Carlo `runs.csv`: rows or a line-numbered error, never a panic; rows
//! that parse write back under the study's header.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(rows) = helictl::montecarlo::from_csv(&text) {
        let _ = helictl::montecarlo::to_csv(&rows);
    }
});
