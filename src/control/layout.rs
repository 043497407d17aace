//! The layout of the 14 constrained error components, in one place: e1x, e1y, e1z, e2x, …,
//! e4z, e5, e6 — the order of `TrackingErrors::to_array`, `BarrierBounds::to_array`, the
//! barrier usage, the metrics and every table column of them — with each component's name
//! and the scenario key of its bound.

/// The constrained errors' names.
pub const ERROR_NAMES: [&str; 6] = ["e1", "e2", "e3", "e4", "e5", "e6"];
/// The scenario keys (under `controller.bounds`) of their bounds kb1 … kb6.
pub const BOUND_KEYS: [&str; 6] = [
    "kb1_m",
    "kb2_m_s",
    "kb3_m_s2",
    "kb4_m_s3",
    "kb5_rad",
    "kb6_rad_s",
];
/// Components in the layout.
pub const COMPONENTS: usize = 14;

/// Name and scenario path of error component `index` (0..14), e.g. (`e2[y]`,
/// `controller.bounds.kb2_m_s[1]`).
#[cfg(feature = "std")]
pub fn error_label(index: usize) -> (String, String) {
    if index < 12 {
        let (j, axis) = (index / 3, index % 3);
        (
            format!("{}[{}]", ERROR_NAMES[j], ["x", "y", "z"][axis]),
            format!("controller.bounds.{}[{axis}]", BOUND_KEYS[j]),
        )
    } else {
        let j = index - 8; // 12 → e5, 13 → e6
        (
            ERROR_NAMES[j].to_string(),
            format!("controller.bounds.{}", BOUND_KEYS[j]),
        )
    }
}

/// The index (0..14, as [`error_label`]) of constrained error `error` ("e1" … "e6") on
/// `axis` (0 for e5, e6).
pub fn barrier_index(error: &str, axis: usize) -> Option<usize> {
    let j = ERROR_NAMES.iter().position(|n| *n == error)?;
    match j {
        0..=3 if axis < 3 => Some(3 * j + axis),
        4 | 5 if axis == 0 => Some(8 + j),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn barrier_indices_follow_the_error_labels() {
        for i in 0..14 {
            let label = super::error_label(i).0;
            let (error, axis) = match label.split_once('[') {
                Some((e, a)) => (
                    e.to_string(),
                    ["x]", "y]", "z]"].iter().position(|x| *x == a).unwrap(),
                ),
                None => (label.clone(), 0),
            };
            assert_eq!(super::barrier_index(&error, axis), Some(i), "{label}");
        }
        assert_eq!(super::barrier_index("e7", 0), None);
        assert_eq!(super::barrier_index("e1", 3), None);
    }
}
