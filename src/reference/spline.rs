//! Interpolating B-splines of degree 7: C⁶ curves through sampled points, whose derivatives
//! to the 4th give a tabulated reference ([`super::Table`]) what Eq. (5)–(6) need.
//!
//! Degree 7 rather than 5: the 4th derivative of a quintic is piecewise linear, its error
//! O(h²), and on the paper's slow helix no sampling interval brings it within 1e-6 of its
//! peak before rounding (amplified by h⁻⁴) takes over; at degree 7 it is O(h⁴), and the
//! helix sampled at 10 Hz gives its 4th derivative to 3e-7 of the peak (`table::tests`).
//!
//! For n points t_0 < … < t_{n−1} the knots are t_0 eight times, the data sites
//! t_4 … t_{n−5}, and t_{n−1} eight times: n basis functions, one per point (the
//! "not-a-knot" choice for an odd degree, de Boor, *A Practical Guide to Splines*,
//! ch. XIII). Each t_i lies inside the support of its basis function (Schoenberg–Whitney),
//! so the collocation matrix is invertible; it is banded (7 below and above the diagonal)
//! and totally positive, so Gaussian elimination without pivoting solves it stably (de Boor
//! & Pinkus 1977). The basis and its derivatives are Piegl & Tiller's (*The NURBS Book*,
//! Algorithm A2.3); once fitted, each knot interval's polynomial is kept in Taylor form at
//! its left end, so a sample is one Horner evaluation per derivative.

mod banded;

use banded::{solve_band, BandedQr};

/// Degree p of the polynomial pieces.
pub const DEGREE: usize = 7;
const ORDER: usize = DEGREE + 1;
/// Fewest points a spline passes through (one per coefficient of a single piece).
pub const MIN_POINTS: usize = ORDER;
/// Highest derivative evaluated.
pub const DERIVATIVES: usize = 4;
/// Band half-width of the collocation matrix (columns span − p … span of a row).
const BAND: usize = DEGREE;

/// Why points give no spline.
#[derive(Debug, Clone, PartialEq)]
pub enum SplineError {
    /// Fewer than [`MIN_POINTS`] points, or sites and values of different lengths.
    Count {
        /// Sites given.
        sites: usize,
        /// Values given.
        values: usize,
    },
    /// Site `index` is not finite or not after the one before it.
    Sites {
        /// Its index.
        index: usize,
    },
    /// Value `index` is not finite.
    Value {
        /// Its index.
        index: usize,
    },
    /// Elimination met a zero or non-finite pivot at `index` (sites too close together).
    Singular {
        /// The pivot's row.
        index: usize,
    },
}

impl core::fmt::Display for SplineError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SplineError::Count { sites, values } if sites != values => {
                write!(f, "{sites} times but {values} values")
            }
            SplineError::Count { sites, .. } => {
                write!(f, "{sites} points: the spline needs at least {MIN_POINTS}")
            }
            SplineError::Sites { index } => {
                write!(
                    f,
                    "time {index} is not finite or not after the one before it"
                )
            }
            SplineError::Value { index } => write!(f, "value {index} is not finite"),
            SplineError::Singular { index } => write!(
                f,
                "the interpolation is singular at point {index} (times too close together)"
            ),
        }
    }
}

impl std::error::Error for SplineError {}

/// A spline of degree 7 through points of `D` components (see the module's documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Spline<const D: usize> {
    /// The left end of each of the n − 7 polynomial pieces (t_0, t_4, …, t_{n−5}).
    breaks: Vec<f64>,
    /// t_{n−1}.
    end: f64,
    /// Each piece's Taylor coefficients f⁽ʲ⁾(left)/j!, j = 0 … 7, per component.
    pieces: Vec<[[f64; ORDER]; D]>,
}

/// j!/(j − k)! for k ≤ j ≤ 7: the factor of dt^(j−k) in the k-th derivative of dt^j.
const fn falling(j: usize, k: usize) -> f64 {
    let mut f = 1.0;
    let mut i = 0;
    while i < k {
        f *= (j - i) as f64;
        i += 1;
    }
    f
}

impl<const D: usize> Spline<D> {
    /// The spline through `values[i]` at `sites[i]` (strictly increasing, finite).
    pub fn interpolate(sites: &[f64], values: &[[f64; D]]) -> Result<Self, SplineError> {
        Self::smooth(sites, values, 0.0)
    }

    /// The smoothing spline of the points at time scale `tau_s`: the curve of this space that
    /// minimizes Σ_i |s(t_i) − y_i|² + λ ∫ |s⁽⁴⁾(t)|² dt with λ = τ⁸ / h (h the mean spacing
    /// of the sites), which passes a wave of angular rate ω with gain 1 / (1 + (ωτ)⁸): half
    /// at ω = 1/τ, 0.996 at half of it (`docs/derivation.md` §9). τ = 0 interpolates.
    /// Polynomials up to the cubic are kept exactly, whatever τ.
    pub fn smooth(sites: &[f64], values: &[[f64; D]], tau_s: f64) -> Result<Self, SplineError> {
        let n = sites.len();
        if n < MIN_POINTS || values.len() != n {
            return Err(SplineError::Count {
                sites: n,
                values: values.len(),
            });
        }
        for (i, t) in sites.iter().enumerate() {
            if !t.is_finite() || (i > 0 && *t <= sites[i - 1]) {
                return Err(SplineError::Sites { index: i });
            }
        }
        if let Some(i) = values.iter().position(|v| v.iter().any(|x| !x.is_finite())) {
            return Err(SplineError::Value { index: i });
        }
        if tau_s > 0.0 {
            let spacing = (sites[n - 1] - sites[0]) / (n - 1) as f64;
            // τ⁸ (the penalty is on the 4th derivative) by squaring: the same bits everywhere.
            let t2 = tau_s * tau_s;
            let t4 = t2 * t2;
            let lambda = t4 * t4 / spacing;
            let knots = smoothing_knots(sites[0], sites[n - 1], tau_s, spacing);
            let coefficients = smoothing_coefficients(&knots, sites, values, lambda)?;
            let basis = knots.len() - ORDER;
            return Ok(Self::of_coefficients(
                &knots,
                basis,
                sites[n - 1],
                &coefficients,
            ));
        }
        let mut knots = Vec::with_capacity(n + ORDER);
        knots.extend([sites[0]; ORDER]);
        knots.extend_from_slice(&sites[ORDER / 2..n - ORDER / 2]);
        knots.extend([sites[n - 1]; ORDER]);
        let coefficients = {
            // Row i of the collocation matrix: the basis at t_i, columns span − p … span.
            let mut band = vec![[0.0; 2 * BAND + 1]; n];
            for (i, t) in sites.iter().enumerate() {
                let span = span_of(&knots, *t);
                let basis = basis_derivatives(&knots, span, *t)[0];
                for (j, b) in basis.iter().enumerate() {
                    band[i][span - DEGREE + j + BAND - i] = *b;
                }
            }
            solve_band(&mut band, values.to_vec())?
        };
        Ok(Self::of_coefficients(
            &knots,
            n,
            sites[n - 1],
            &coefficients,
        ))
    }

    /// The spline of `coefficients` on `knots` (n basis functions), each knot interval's
    /// polynomial in Taylor form at its left end: a sample is then a Horner evaluation, not
    /// the basis recursion.
    fn of_coefficients(knots: &[f64], n: usize, end: f64, coefficients: &[[f64; D]]) -> Self {
        let pieces = (DEGREE..n)
            .map(|span| {
                let basis = basis_derivatives(knots, span, knots[span]);
                let mut piece = [[0.0; ORDER]; D];
                for (k, row) in basis.iter().enumerate() {
                    for (j, b) in row.iter().enumerate() {
                        let c = &coefficients[span - DEGREE + j];
                        for d in 0..D {
                            piece[d][k] += b * c[d];
                        }
                    }
                    for component in piece.iter_mut() {
                        component[k] /= falling(k, k);
                    }
                }
                piece
            })
            .collect();
        Self {
            breaks: knots[DEGREE..n].to_vec(),
            end,
            pieces,
        }
    }

    /// The first and last site.
    pub fn range(&self) -> (f64, f64) {
        (self.breaks[0], self.end)
    }

    /// The value and derivatives 1 … 4 of each component at `t` (within [`Self::range`]).
    pub fn derivatives(&self, t: f64) -> [[f64; DERIVATIVES + 1]; D] {
        let i = self
            .breaks
            .partition_point(|&b| b <= t)
            .clamp(1, self.breaks.len())
            - 1;
        let (dt, piece) = (t - self.breaks[i], &self.pieces[i]);
        let mut out = [[0.0; DERIVATIVES + 1]; D];
        for (o, p) in out.iter_mut().zip(piece) {
            for (k, v) in o.iter_mut().enumerate() {
                *v = (k..ORDER)
                    .rev()
                    .fold(0.0, |acc, j| acc * dt + p[j] * falling(j, k));
            }
        }
        out
    }
}

/// The knot interval of `t`: the largest j in p … n − 1 with knot j ≤ t.
fn span_of(knots: &[f64], t: f64) -> usize {
    let n = knots.len() - ORDER;
    let j = knots[..n].partition_point(|&u| u <= t);
    j.clamp(DEGREE + 1, n) - 1
}

/// The non-zero basis functions N_{span−p} … N_span at `t` and all their derivatives, to
/// the 7th (Piegl & Tiller, Algorithm A2.3).
fn basis_derivatives(knots: &[f64], span: usize, t: f64) -> [[f64; ORDER]; ORDER] {
    const P: usize = DEGREE;
    // ndu: basis functions (upper triangle) and knot differences (lower triangle).
    let mut ndu = [[0.0; ORDER]; ORDER];
    let (mut left, mut right) = ([0.0; ORDER], [0.0; ORDER]);
    ndu[0][0] = 1.0;
    for j in 1..=P {
        left[j] = t - knots[span + 1 - j];
        right[j] = knots[span + j] - t;
        let mut saved = 0.0;
        for r in 0..j {
            ndu[j][r] = right[r + 1] + left[j - r];
            let temp = ndu[r][j - 1] / ndu[j][r];
            ndu[r][j] = saved + right[r + 1] * temp;
            saved = left[j - r] * temp;
        }
        ndu[j][j] = saved;
    }
    let mut ders = [[0.0; ORDER]; ORDER];
    for j in 0..=P {
        ders[0][j] = ndu[j][P];
    }
    for r in 0..=P {
        let (mut s1, mut s2) = (0, 1);
        let mut a = [[0.0; ORDER]; 2];
        a[0][0] = 1.0;
        for k in 1..=P {
            let mut d = 0.0;
            let rk = r as isize - k as isize;
            let pk = P - k;
            if r >= k {
                a[s2][0] = a[s1][0] / ndu[pk + 1][r - k];
                d = a[s2][0] * ndu[r - k][pk];
            }
            let j1 = if rk >= -1 { 1 } else { (-rk) as usize };
            let j2 = if r <= pk + 1 { k - 1 } else { P - r };
            for j in j1..=j2 {
                let row = (rk + j as isize) as usize;
                a[s2][j] = (a[s1][j] - a[s1][j - 1]) / ndu[pk + 1][row];
                d += a[s2][j] * ndu[row][pk];
            }
            if r <= pk {
                a[s2][k] = -a[s1][k - 1] / ndu[pk + 1][r];
                d += a[s2][k] * ndu[r][pk];
            }
            ders[k][r] = d;
            core::mem::swap(&mut s1, &mut s2);
        }
    }
    let mut factor = P as f64;
    for (k, row) in ders.iter_mut().enumerate().skip(1) {
        for v in row.iter_mut() {
            *v *= factor;
        }
        factor *= (P - k) as f64;
    }
    ders
}

/// The knots of a smoothing spline of time scale `tau_s` on [`first`, `last`]: the ends
/// eight times, inside them evenly every τ/4 (but no closer than the sites' `spacing`).
/// With τ/4 the penalty's weight on a coefficient is about 4⁸ times the data's — the
/// problem stays well conditioned — while the space still resolves waves far above the
/// cut-off 1/τ; knots at every site would make it (τ/h)⁸ (4e13 for τ = 0.5 s at 100 Hz).
fn smoothing_knots(first: f64, last: f64, tau_s: f64, spacing: f64) -> Vec<f64> {
    let step = (0.25 * tau_s).max(spacing);
    let intervals = ((last - first) / step).floor().max(1.0) as usize;
    let mut knots = Vec::with_capacity(intervals + 2 * ORDER);
    knots.extend([first; ORDER]);
    let width = (last - first) / intervals as f64;
    knots.extend((1..intervals).map(|k| first + k as f64 * width));
    knots.extend([last; ORDER]);
    knots
}

/// The smoothing spline's coefficients: the least-squares solution of the stacked system
/// [B; P] c ≈ [y; 0], B the collocation rows of the sites and P the rows √(λ w_g) N⁽⁴⁾(x_g)
/// of 4-point Gauss–Legendre on each knot interval (PᵀP is the Gram matrix ∫ N_a⁽⁴⁾ N_b⁽⁴⁾,
/// exactly: the integrand is of degree 6). Solved by Givens rotations into a banded upper
/// triangle, row by row (Lawson & Hanson, ch. 27): the normal equations BᵀB + λ PᵀP would
/// square the condition number.
fn smoothing_coefficients<const D: usize>(
    knots: &[f64],
    sites: &[f64],
    values: &[[f64; D]],
    lambda: f64,
) -> Result<Vec<[f64; D]>, SplineError> {
    let n = knots.len() - ORDER;
    let mut triangle = BandedQr::<D>::new(n);
    // Gauss–Legendre, 4 points on [−1, 1].
    const NODES: [f64; 4] = [
        -0.861_136_311_594_052_6,
        -0.339_981_043_584_856_3,
        0.339_981_043_584_856_3,
        0.861_136_311_594_052_6,
    ];
    const WEIGHTS: [f64; 4] = [
        0.347_854_845_137_453_9,
        0.652_145_154_862_546_1,
        0.652_145_154_862_546_1,
        0.347_854_845_137_453_9,
    ];
    // Rows in the order of their first column, interval by interval: a rotated row then
    // meets only triangle rows it can end in (no fill-in runs ahead of it).
    let mut next_site = 0;
    for span in DEGREE..n {
        while next_site < sites.len() && span_of(knots, sites[next_site]) == span {
            let t = sites[next_site];
            let basis = basis_derivatives(knots, span, t)[0];
            triangle.absorb(span - DEGREE, basis, values[next_site]);
            next_site += 1;
        }
        let (a, b) = (knots[span], knots[span + 1]);
        let half = 0.5 * (b - a);
        for (x, w) in NODES.iter().zip(WEIGHTS) {
            let t = a + half * (1.0 + x);
            let scale = (lambda * w * half).sqrt();
            let fourth = basis_derivatives(knots, span, t)[DERIVATIVES].map(|v| v * scale);
            triangle.absorb(span - DEGREE, fourth, [0.0; D]);
        }
    }
    triangle.solve()
}

#[cfg(test)]
mod tests;
