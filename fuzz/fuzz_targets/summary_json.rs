//! Any bytes as a Monte Carlo `summary.json` (what `merge` and `--resume` read): a study or
//! an error naming the file, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("helictl-fuzz-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    if std::fs::write(dir.join("summary.json"), data).is_ok() {
        if let Ok(study) = helictl::montecarlo::read_study(&dir) {
            let _ = study.shard();
            let _ = study.controllers();
        }
    }
});
