//! The classical fixed-step fourth-order Runge–Kutta method, on vectors of any dimension `D`:
//! fixed-size (`Const<N>`, allocation-free) or sized at run time (`Dyn`, a closed loop with a
//! controller of many states). The right-hand side may fail, which ends the step with its
//! error.

use nalgebra::{allocator::Allocator, DefaultAllocator, Dim, OVector};

/// One RK4 step of size `h_s` from (`t_s`, `y`) for ẏ = f(t, y).
pub fn rk4_step<D: Dim, E>(
    t_s: f64,
    y: &OVector<f64, D>,
    h_s: f64,
    f: impl FnMut(f64, &OVector<f64, D>) -> Result<OVector<f64, D>, E>,
) -> Result<OVector<f64, D>, E>
where
    DefaultAllocator: Allocator<D>,
{
    rk4_step_between(t_s, t_s + h_s, y, None, f)
}

/// One RK4 step from `t0_s` to exactly `t1_s` (the last stage is evaluated at `t1_s` itself,
/// so a caller stepping on a grid meets the same time values again), optionally with the
/// first stage `k1 = f(t0, y)` already known.
pub fn rk4_step_between<D: Dim, E>(
    t0_s: f64,
    t1_s: f64,
    y: &OVector<f64, D>,
    k1: Option<&OVector<f64, D>>,
    mut f: impl FnMut(f64, &OVector<f64, D>) -> Result<OVector<f64, D>, E>,
) -> Result<OVector<f64, D>, E>
where
    DefaultAllocator: Allocator<D>,
{
    let h = t1_s - t0_s;
    let k1 = match k1 {
        Some(k) => k.clone(),
        None => f(t0_s, y)?,
    };
    let mid = t0_s + 0.5 * h;
    let k2 = f(mid, &(y + &k1 * (0.5 * h)))?;
    let k3 = f(mid, &(y + &k2 * (0.5 * h)))?;
    let k4 = f(t1_s, &(y + &k3 * h))?;
    Ok(y + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0))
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
