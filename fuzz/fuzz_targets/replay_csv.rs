//! Any bytes: a line-numbered input error or input rows, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let _ = helictl::sim::replay::parse_inputs(&text);
});
