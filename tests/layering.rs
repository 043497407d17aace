//! The crate's layers, from the code itself: each module uses only the modules below it
//! (ARCHITECTURE.md). A `crate::…` path in code (not in a comment) that reaches up or
//! sideways fails here, naming the file and line, so no module cycle comes back.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The layers from the bottom up: a module uses only modules of the layers below its own
/// (and itself), besides the pairs of [`PEERS`].
const LAYERS: &[&[&str]] = &[
    &["math", "num"],
    &["model", "observer", "reference", "streams", "files"],
    &["linearization"],
    &["control"],
    &["disturbance"],
    &["sim"],
    &["output"],
    &["scenario"],
    &["plot"],
    &["experiment"],
    &["montecarlo"],
    &["cli"],
];

/// Modules of one layer that use each other: the numeric primitives (`math` computes at a
/// `num::Real`, `num` takes its libm functions from `math`).
const PEERS: &[(&str, &str)] = &[("math", "num"), ("num", "math")];

/// The layer of `module`, if the table has it.
fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

/// Whether `module` may use `used`.
fn may_use(module: &str, used: &str) -> bool {
    let below = match (layer_of(module), layer_of(used)) {
        (Some(m), Some(u)) => u < m,
        _ => false,
    };
    used == module || below || PEERS.contains(&(module, used))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level modules `text` names as `crate::<module>` outside comments, with lines.
fn uses(text: &str) -> Vec<(usize, String)> {
    let mut found = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or("");
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            let after = &rest[i + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            found.push((n + 1, name));
            rest = after;
        }
    }
    found
}

/// The top-level module a file under `src/` belongs to.
fn module_of(src: &Path, file: &Path) -> String {
    let relative = file.strip_prefix(src).unwrap();
    let first = relative.components().next().unwrap().as_os_str();
    first.to_string_lossy().trim_end_matches(".rs").to_string()
}

#[test]
fn every_module_uses_only_the_layers_below_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut violations = Vec::new();
    let mut checked = BTreeSet::new();
    for file in &files {
        let module = module_of(&src, file);
        if layer_of(&module).is_none() {
            continue;
        }
        checked.insert(module.clone());
        let text = std::fs::read_to_string(file).unwrap();
        for (line, used) in uses(&text) {
            if !may_use(&module, &used) {
                violations.push(format!(
                    "{}:{line}: {module} uses crate::{used}",
                    file.strip_prefix(&src).unwrap().display()
                ));
            }
        }
    }
    let listed = LAYERS.iter().map(|l| l.len()).sum::<usize>();
    assert_eq!(
        listed,
        checked.len(),
        "a module of the table has no files: {checked:?}"
    );
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

/// The scanner itself: code paths count, comments do not.
#[test]
fn the_scanner_reads_code_not_comments() {
    let text =
        "use crate::sim::Run; // crate::plot\n/// [`crate::cli`]\nlet x = crate::a::b(crate::c);";
    let names: Vec<String> = uses(text).into_iter().map(|(_, n)| n).collect();
    assert_eq!(names, ["sim", "a", "c"]);
}
