//! The classical fixed-step fourth-order Runge–Kutta method, on fixed-size vectors.
//!
//! Allocation-free; the right-hand side may fail, which ends the step with its error.

use nalgebra::SVector;

/// One RK4 step of size `h_s` from (`t_s`, `y`) for ẏ = f(t, y).
pub fn rk4_step<const N: usize, E>(
    t_s: f64,
    y: &SVector<f64, N>,
    h_s: f64,
    mut f: impl FnMut(f64, &SVector<f64, N>) -> Result<SVector<f64, N>, E>,
) -> Result<SVector<f64, N>, E> {
    let k1 = f(t_s, y)?;
    let k2 = f(t_s + 0.5 * h_s, &(y + k1 * (0.5 * h_s)))?;
    let k3 = f(t_s + 0.5 * h_s, &(y + k2 * (0.5 * h_s)))?;
    let k4 = f(t_s + h_s, &(y + k3 * h_s))?;
    Ok(y + (k1 + (k2 + k3) * 2.0 + k4) * (h_s / 6.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// Harmonic oscillator: RK4's global error falls as h⁴.
    #[test]
    fn fourth_order_convergence_on_the_harmonic_oscillator() {
        let error = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = Vector2::new(1.0, 0.0);
            for k in 0..n {
                y = rk4_step(k as f64 * h, &y, h, |_, y| {
                    Ok::<_, ()>(Vector2::new(y[1], -y[0]))
                })
                .unwrap();
            }
            (y - Vector2::new(1f64.cos(), -1f64.sin())).norm()
        };
        let ratio = error(50) / error(100);
        assert!((ratio - 16.0).abs() < 0.5, "ratio {ratio}");
    }
}
