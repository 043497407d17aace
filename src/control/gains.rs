//! Gains and barrier bounds of the backstepping controllers.

/// Barrier bounds kb_j of Steps 1–6 (per axis for the vector errors).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(deny_unknown_fields, default))]
pub struct BarrierBounds {
    /// kb1: position error bound, m.
    pub kb1_m: [f64; 3],
    /// kb2: velocity surface error bound, m/s.
    pub kb2_m_s: [f64; 3],
    /// kb3: acceleration surface error bound, m/s².
    pub kb3_m_s2: [f64; 3],
    /// kb4: jerk surface error bound, m/s³.
    pub kb4_m_s3: [f64; 3],
    /// kb5: yaw error bound, rad.
    pub kb5_rad: f64,
    /// kb6: yaw-rate surface error bound, rad/s.
    pub kb6_rad_s: f64,
}

impl Default for BarrierBounds {
    fn default() -> Self {
        BacksteppingGains::paper_scenario().bounds
    }
}

impl BarrierBounds {
    /// Bounds in the order of [`super::TrackingErrors::to_array`].
    pub fn to_array(&self) -> [f64; 14] {
        let mut a = [0.0; 14];
        for (j, v) in [self.kb1_m, self.kb2_m_s, self.kb3_m_s2, self.kb4_m_s3]
            .iter()
            .enumerate()
        {
            a[3 * j..3 * j + 3].copy_from_slice(v);
        }
        a[12] = self.kb5_rad;
        a[13] = self.kb6_rad_s;
        a
    }
}

/// Gains of Eq. (13)–(36) and of the observers (7), (9).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "std", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "std", serde(deny_unknown_fields))]
pub struct BacksteppingGains {
    /// k1..k6 (units make each law's terms consistent; see `docs/derivation.md`).
    pub k: [f64; 6],
    /// ε1..ε7.
    pub epsilon: [f64; 7],
    /// Filter time constants λ1..λ4 of Eq. (14), (19), (24), (32), s.
    pub lambda_s: [f64; 4],
    /// Force observer gain l1 of Eq. (7), 1/s.
    pub l1_per_s: f64,
    /// Moment observer gain l2 of Eq. (9), 1/s.
    pub l2_per_s: f64,
    /// Barrier bounds.
    pub bounds: BarrierBounds,
}

impl BacksteppingGains {
    /// The gains of helictl's paper scenario (the paper gives none; see the README).
    pub fn paper_scenario() -> Self {
        Self {
            k: [0.0056, 0.42, 0.22, 0.059, 3.5, 3.3],
            epsilon: [1.0, 1.0, 1.0, 1.0, 0.5, 0.08, 0.02],
            lambda_s: [0.06, 0.004, 0.025, 0.04],
            l1_per_s: 200.0,
            l2_per_s: 200.0,
            bounds: BarrierBounds {
                kb1_m: [10.0; 3],
                kb2_m_s: [2.4; 3],
                kb3_m_s2: [3.8; 3],
                kb4_m_s3: [13.0; 3],
                kb5_rad: 0.25,
                kb6_rad_s: 0.24,
            },
        }
    }
}

impl Default for BacksteppingGains {
    fn default() -> Self {
        Self::paper_scenario()
    }
}
