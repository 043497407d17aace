//! Scenario errors that name the TOML path, the line and the rule.

use std::fmt;

/// A scenario that cannot be used, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    /// Dotted TOML path of the offending key, e.g. `controller.bounds.kb2_m_s[1]`.
    pub path: String,
    /// 1-based line of the key in the file, when known.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.path.is_empty(), self.line) {
            (false, Some(line)) => write!(f, "`{}` (line {line}): {}", self.path, self.message),
            (false, None) => write!(f, "`{}`: {}", self.path, self.message),
            (true, Some(line)) => write!(f, "line {line}: {}", self.message),
            (true, None) => write!(f, "{}", self.message),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// The 1-based line of a dotted `path` (e.g. `controller.bounds.kb2_m_s[1]`, or
/// `controllers[1].gains.k[0]` in the second `[[controllers]]` block) in `text`: the line of
/// its key inside its `[table]` section, best effort.
pub(crate) fn locate(text: &str, path: &str) -> Option<usize> {
    let lines = text.lines().enumerate();
    // `array[i].rest`: the key inside the i-th `[[array]]` block.
    if let Some((array, after)) = path.split_once('[') {
        if let Some((index, rest)) = after.split_once("].") {
            if !array.contains('.') {
                let index: usize = index.parse().ok()?;
                let header = format!("[[{array}]]");
                let is_header = |l: &str| l.split('#').next().unwrap_or("").trim() == header;
                let start = text
                    .lines()
                    .enumerate()
                    .filter(|(_, l)| is_header(l))
                    .nth(index)?
                    .0;
                let block = text
                    .lines()
                    .enumerate()
                    .skip(start)
                    .take_while(|(i, l)| *i == start || !is_header(l));
                return find_key(block, &format!("{array}.{rest}"));
            }
        }
    }
    find_key(lines, path)
}

fn find_key<'a>(lines: impl Iterator<Item = (usize, &'a str)>, path: &str) -> Option<usize> {
    let path = path.split('[').next()?;
    let (table, key) = match path.rsplit_once('.') {
        Some((t, k)) => (t, k),
        None => ("", path),
    };
    let mut in_table = table.is_empty();
    for (i, raw_line) in lines {
        let line = raw_line.split('#').next().unwrap_or("").trim();
        if line.starts_with('[') {
            let name = line.trim_matches(|c| c == '[' || c == ']').trim();
            if name == path {
                // The path names a table: its header.
                return Some(i + 1);
            }
            in_table = name == table;
            // Inline keys of a parent table (`force_m_s2 = {...}`) are not searched.
            continue;
        }
        if in_table {
            if let Some((k, _)) = line.split_once('=') {
                if k.trim() == key {
                    return Some(i + 1);
                }
            }
        }
    }
    None
}
