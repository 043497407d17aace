//! Any bytes: a scenario error or a scenario whose feasibility check answers, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(s) = helictl::scenario::Scenario::from_toml(&text) {
        let _ = helictl::scenario::check_feasibility(&s);
    }
});
