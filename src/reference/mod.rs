//! Reference trajectories: the desired position P_d with derivatives to 4th order and the
//! desired yaw ψ_d with derivatives to 2nd order, as the linearization of Eq. (5)–(6) needs.
//!
//! Implement [`Reference`] to add a trajectory; [`Helix`] is the paper's (Section 5) and
//! [`Setpoint`] a hover at a fixed point.

use crate::math::{sin_cos, Vec3};

#[cfg(feature = "std")]
pub mod spline;
#[cfg(feature = "std")]
mod table;
mod waypoints;
#[cfg(feature = "std")]
pub use table::{parse_csv, CsvError, Rows, Table, TableError, COLUMNS, MAX_ROWS};
#[cfg(feature = "std")]
pub use waypoints::WaypointError;
pub use waypoints::{Waypoints, MAX_SEGMENTS};

/// The reference at one instant (one per lane over [`Lanes`](crate::num::Lanes)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReferenceSample<T: crate::num::Real = f64> {
    /// P_d, Ṗ_d, P̈_d, P_d⁽³⁾, P_d⁽⁴⁾ in m, m/s, m/s², m/s³, m/s⁴.
    pub position: [crate::num::V3<T>; 5],
    /// ψ_d, ψ̇_d, ψ̈_d in rad, rad/s, rad/s².
    pub yaw: [T; 3],
}

/// A smooth desired trajectory.
pub trait Reference {
    /// The reference and its derivatives at time `t_s`.
    fn sample(&self, t_s: f64) -> ReferenceSample;
}

/// The paper's helix: P_d = [c_x + r cos ωt, c_y + r sin ωt, z0 + v_z t],
/// ψ_d = ψ_0 + A sin(ω_ψ t) (Section 5 uses r = 10, ω = 0.2, z0 = 5, v_z = 0.1, A = 0.1,
/// ω_ψ = 0.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Helix {
    /// Centre (c_x, c_y) of the circle and z0, the height offset at t = 0, m.
    pub center_m: [f64; 3],
    /// Radius r, m.
    pub radius_m: f64,
    /// Angular rate ω of the circle, rad/s.
    pub angular_rate_rad_s: f64,
    /// Rate v_z of the z coordinate, m/s (z points down in the paper's frame).
    pub climb_rate_m_s: f64,
    /// Constant yaw offset ψ_0, rad.
    pub yaw_offset_rad: f64,
    /// Yaw amplitude A, rad.
    pub yaw_amplitude_rad: f64,
    /// Yaw angular frequency ω_ψ, rad/s.
    pub yaw_angular_rate_rad_s: f64,
}

impl Helix {
    /// The reference of the paper's Section 5.
    pub fn paper() -> Self {
        Self {
            center_m: [0.0, 0.0, 5.0],
            radius_m: 10.0,
            angular_rate_rad_s: 0.2,
            climb_rate_m_s: 0.1,
            yaw_offset_rad: 0.0,
            yaw_amplitude_rad: 0.1,
            yaw_angular_rate_rad_s: 0.1,
        }
    }

    /// ω and ω_ψ: the sample at t needs (sin, cos) of ω t and of ω_ψ t.
    pub fn angular_rates(&self) -> [f64; 2] {
        [self.angular_rate_rad_s, self.yaw_angular_rate_rad_s]
    }

    /// The sample at `t_s` from `trig` = [`sin_cos`] of ω t and of ω_ψ t (the products as
    /// [`Reference::sample`] forms them, for callers that have the trigonometry already).
    #[inline]
    pub fn sample_with(&self, t_s: f64, trig: [(f64, f64); 2]) -> ReferenceSample {
        let (r, w) = (self.radius_m, self.angular_rate_rad_s);
        let [(s, c), (sy, cy)] = trig;
        let c0 = self.center_m;
        let mut position = [Vec3::zeros(); 5];
        position[0] = Vec3::new(
            c0[0] + r * c,
            c0[1] + r * s,
            c0[2] + self.climb_rate_m_s * t_s,
        );
        position[1] = Vec3::new(-r * w * s, r * w * c, self.climb_rate_m_s);
        let w2 = w * w;
        position[2] = Vec3::new(-r * w2 * c, -r * w2 * s, 0.0);
        position[3] = Vec3::new(r * w2 * w * s, -r * w2 * w * c, 0.0);
        position[4] = Vec3::new(r * w2 * w2 * c, r * w2 * w2 * s, 0.0);
        let (a, wy) = (self.yaw_amplitude_rad, self.yaw_angular_rate_rad_s);
        ReferenceSample {
            position,
            yaw: [self.yaw_offset_rad + a * sy, a * wy * cy, -a * wy * wy * sy],
        }
    }
}

impl Reference for Helix {
    fn sample(&self, t_s: f64) -> ReferenceSample {
        let [w, wy] = self.angular_rates();
        self.sample_with(t_s, [sin_cos(w * t_s), sin_cos(wy * t_s)])
    }
}

/// Hold a fixed position and yaw (hover or setpoint regulation).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Setpoint {
    /// Desired position, m.
    pub position_m: [f64; 3],
    /// Desired yaw, rad.
    pub yaw_rad: f64,
}

impl Reference for Setpoint {
    fn sample(&self, _t_s: f64) -> ReferenceSample {
        let mut position = [Vec3::zeros(); 5];
        position[0] = Vec3::from(self.position_m);
        ReferenceSample {
            position,
            yaw: [self.yaw_rad, 0.0, 0.0],
        }
    }
}

/// A figure eight at constant yaw: the lemniscate of Gerono,
/// P_d = [c_x + a sin ωt, c_y + (a/2) sin 2ωt, z0 + v_z t], ψ_d = ψ_0. Each sine's k-th
/// derivative is the sine advanced by kπ/2 times the rate to the k-th power, so the
/// derivatives to the 4th are exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FigureEight {
    /// Centre (c_x, c_y) of the eight and z0, the height offset at t = 0, m.
    pub center_m: [f64; 3],
    /// Half-width a along x (the eight spans 2a in x and a in y), m.
    pub amplitude_m: f64,
    /// ω: one eight takes 2π/ω, rad/s.
    pub angular_rate_rad_s: f64,
    /// Rate v_z of the z coordinate, m/s (z points down).
    pub climb_rate_m_s: f64,
    /// Constant yaw ψ_0, rad.
    pub yaw_rad: f64,
}

impl Reference for FigureEight {
    fn sample(&self, t_s: f64) -> ReferenceSample {
        let (a, w) = (self.amplitude_m, self.angular_rate_rad_s);
        let (s1, c1) = sin_cos(w * t_s);
        let (s2, c2) = sin_cos(2.0 * w * t_s);
        // d^k/dt^k sin(ωt) cycles through ω^k (sin, cos, −sin, −cos).
        let cycle = |k: usize, s: f64, c: f64| [s, c, -s, -c][k % 4];
        let c0 = self.center_m;
        let mut position = [Vec3::zeros(); 5];
        let (mut wk, mut w2k) = (1.0, 1.0);
        for (k, p) in position.iter_mut().enumerate() {
            *p = Vec3::new(
                a * wk * cycle(k, s1, c1),
                0.5 * a * w2k * cycle(k, s2, c2),
                0.0,
            );
            wk *= w;
            w2k *= 2.0 * w;
        }
        position[0] += Vec3::new(c0[0], c0[1], c0[2] + self.climb_rate_m_s * t_s);
        position[1][2] = self.climb_rate_m_s;
        ReferenceSample {
            position,
            yaw: [self.yaw_rad, 0.0, 0.0],
        }
    }
}

/// One of the built-in references (what a scenario file can name).
///
/// [`Waypoints`] holds its polynomials inline (a few KiB): the core has no heap, and a
/// reference is built once per run and read by reference, so its size costs nothing per step.
/// A [`Table`] (std only) is shared: every run of a Monte Carlo study reads one spline.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum ReferenceKind {
    /// [`Helix`].
    Helix(Helix),
    /// [`Setpoint`].
    Setpoint(Setpoint),
    /// [`FigureEight`].
    FigureEight(FigureEight),
    /// [`Waypoints`].
    Waypoints(Waypoints),
    /// [`Table`].
    #[cfg(feature = "std")]
    Table(std::sync::Arc<Table>),
}

impl Reference for ReferenceKind {
    fn sample(&self, t_s: f64) -> ReferenceSample {
        match self {
            ReferenceKind::Helix(h) => h.sample(t_s),
            ReferenceKind::Setpoint(s) => s.sample(t_s),
            ReferenceKind::FigureEight(f) => f.sample(t_s),
            ReferenceKind::Waypoints(w) => w.sample(t_s),
            #[cfg(feature = "std")]
            ReferenceKind::Table(table) => table.sample(t_s),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each analytic derivative matches a central difference of the one below it.
    #[test]
    fn helix_derivatives_match_finite_differences() {
        derivatives_match_finite_differences(&Helix::paper());
    }

    fn eight() -> FigureEight {
        FigureEight {
            center_m: [1.0, -2.0, 5.0],
            amplitude_m: 8.0,
            angular_rate_rad_s: 0.3,
            climb_rate_m_s: -0.05,
            yaw_rad: 0.4,
        }
    }

    #[test]
    fn figure_eight_derivatives_match_finite_differences() {
        derivatives_match_finite_differences(&eight());
    }

    /// The curve is the lemniscate of Gerono, a² y² = x² (a² − x²) about its centre
    /// (x = a sin ωt, y = a sin ωt cos ωt), spanning ±a in x and ±a/2 in y.
    #[test]
    fn figure_eight_is_a_lemniscate_of_gerono() {
        let f = eight();
        let period = 2.0 * core::f64::consts::PI / f.angular_rate_rad_s;
        let (mut max_x, mut max_y) = (0.0f64, 0.0f64);
        for i in 0..=1000 {
            let t = period * f64::from(i) / 1000.0;
            let p = f.sample(t).position[0];
            let (x, y) = (p[0] - f.center_m[0], p[1] - f.center_m[1]);
            let a = f.amplitude_m;
            assert!(
                (y * y - x * x * (a * a - x * x) / (a * a)).abs() < 1e-9,
                "t = {t}"
            );
            assert!((p[2] - f.center_m[2] - f.climb_rate_m_s * t).abs() < 1e-12);
            (max_x, max_y) = (max_x.max(x.abs()), max_y.max(y.abs()));
        }
        assert!((max_x - 8.0).abs() < 1e-3 && (max_y - 4.0).abs() < 1e-3);
        assert_eq!(f.sample(3.0).yaw, [0.4, 0.0, 0.0]);
    }

    fn derivatives_match_finite_differences(reference: &impl Reference) {
        let h = 1e-5;
        for &t in &[0.0, 1.3, 17.0, 42.5] {
            let (m, p, n) = (
                reference.sample(t),
                reference.sample(t + h),
                reference.sample(t - h),
            );
            for k in 0..4 {
                let fd = (p.position[k] - n.position[k]) / (2.0 * h);
                assert!((fd - m.position[k + 1]).norm() < 1e-6, "order {k} at t={t}");
            }
            for k in 0..2 {
                let fd = (p.yaw[k] - n.yaw[k]) / (2.0 * h);
                assert!((fd - m.yaw[k + 1]).abs() < 1e-8, "yaw order {k} at t={t}");
            }
        }
    }
}
