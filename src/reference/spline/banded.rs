//! The two banded solvers of the splines: Gaussian elimination without pivoting for the
//! interpolating fit's collocation matrix (totally positive), and Givens rotations into a
//! banded triangle for the smoothing fit's least-squares problem.

use super::{SplineError, BAND, ORDER};

/// The upper triangle R (half-width p) and rotated right-hand side of a banded least-squares
/// problem, built a row at a time.
pub(super) struct BandedQr<const D: usize> {
    /// Row i holds R[i][i ..= i + p].
    r: Vec<[f64; ORDER]>,
    z: Vec<[f64; D]>,
}

impl<const D: usize> BandedQr<D> {
    pub(super) fn new(n: usize) -> Self {
        Self {
            r: vec![[0.0; ORDER]; n],
            z: vec![[0.0; D]; n],
        }
    }

    /// Rotates the row with `row[j]` in column `first + j` (and right-hand side `rhs`) into
    /// the triangle, column by column: at column c the row (columns c … c + p) and row c
    /// of R turn so that the row's entry at c vanishes; it moves on to c + 1 until a row of
    /// R it meets was empty (it becomes that row) or it runs out. What is left is residual.
    pub(super) fn absorb(&mut self, first: usize, mut row: [f64; ORDER], mut rhs: [f64; D]) {
        let n = self.r.len();
        let mut c = first;
        while c < n {
            if row[0] != 0.0 {
                let pivot = self.r[c][0];
                let radius = crate::math::hypot(pivot, row[0]);
                let (cos, sin) = (pivot / radius, row[0] / radius);
                for (a, b) in self.r[c].iter_mut().zip(row.iter_mut()) {
                    (*a, *b) = (cos * *a + sin * *b, cos * *b - sin * *a);
                }
                for (a, b) in self.z[c].iter_mut().zip(rhs.iter_mut()) {
                    (*a, *b) = (cos * *a + sin * *b, cos * *b - sin * *a);
                }
                if pivot == 0.0 {
                    return;
                }
            }
            if row.iter().all(|v| *v == 0.0) {
                return;
            }
            row.rotate_left(1);
            row[ORDER - 1] = 0.0;
            c += 1;
        }
    }

    /// Back substitution: R c = z.
    pub(super) fn solve(self) -> Result<Vec<[f64; D]>, SplineError> {
        let n = self.r.len();
        let mut c = self.z;
        for i in (0..n).rev() {
            let pivot = self.r[i][0];
            if pivot == 0.0 || !pivot.is_finite() {
                return Err(SplineError::Singular { index: i });
            }
            let mut x = c[i];
            for k in 1..ORDER.min(n - i) {
                for (x, v) in x.iter_mut().zip(c[i + k]) {
                    *x -= self.r[i][k] * v;
                }
            }
            c[i] = x.map(|x| x / pivot);
        }
        Ok(c)
    }
}

/// Solves the banded system (row i, column c at `band[i][c − i + BAND]`) for each of the `D`
/// right-hand sides in `rhs`, by Gaussian elimination without pivoting (the collocation
/// matrix is totally positive).
pub(super) fn solve_band<const D: usize>(
    band: &mut [[f64; 2 * BAND + 1]],
    mut rhs: Vec<[f64; D]>,
) -> Result<Vec<[f64; D]>, SplineError> {
    let n = band.len();
    for k in 0..n {
        let pivot = band[k][BAND];
        if pivot == 0.0 || !pivot.is_finite() {
            return Err(SplineError::Singular { index: k });
        }
        for i in k + 1..n.min(k + BAND + 1) {
            let factor = band[i][k + BAND - i] / pivot;
            if factor == 0.0 {
                continue;
            }
            for c in k..n.min(k + BAND + 1) {
                band[i][c + BAND - i] -= factor * band[k][c + BAND - k];
            }
            let above = rhs[k];
            for (r, a) in rhs[i].iter_mut().zip(above) {
                *r -= factor * a;
            }
        }
    }
    for k in (0..n).rev() {
        let mut x = rhs[k];
        for c in k + 1..n.min(k + BAND + 1) {
            for (x, v) in x.iter_mut().zip(rhs[c]) {
                *x -= band[k][c + BAND - k] * v;
            }
        }
        rhs[k] = x.map(|x| x / band[k][BAND]);
    }
    Ok(rhs)
}
