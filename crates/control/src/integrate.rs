//! Fixed-step integrators for the plants.
//!
//! The plants of chapters 4 and 5 are integrated with the classical fourth-order Runge–Kutta
//! method at the plant step `dt`, with the control held constant over the step (a zero-order
//! hold, as a sampled controller applies it). States are fixed-size nalgebra vectors.

use nalgebra::SVector;

/// One classical RK4 step of `ẋ = f(t, x)` from `(t, x)` over `h` seconds.
///
/// ```
/// use control::integrate::rk4_step;
/// use nalgebra::Vector1;
/// // ẋ = −x from x(0) = 1: after 1 s, x = e⁻¹ to RK4 accuracy.
/// let mut x = Vector1::new(1.0);
/// for k in 0..100 {
///     x = rk4_step(|_, x| -x, k as f64 * 0.01, &x, 0.01);
/// }
/// assert!((x[0] - (-1.0f64).exp()).abs() < 1e-9);
/// ```
pub fn rk4_step<const N: usize>(
    f: impl Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &(x + k1 * (0.5 * h)));
    let k3 = f(t + 0.5 * h, &(x + k2 * (0.5 * h)));
    let k4 = f(t + h, &(x + k3 * h));
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// One forward-Euler step of `ẋ = f(t, x)`.
///
/// ```
/// use control::integrate::euler_step;
/// use nalgebra::Vector1;
/// let x = euler_step(|_, x| -x, 0.0, &Vector1::new(2.0), 0.5);
/// assert_eq!(x[0], 1.0);
/// ```
pub fn euler_step<const N: usize>(
    f: impl Fn(f64, &SVector<f64, N>) -> SVector<f64, N>,
    t: f64,
    x: &SVector<f64, N>,
    h: f64,
) -> SVector<f64, N> {
    x + f(t, x) * h
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn rk4_is_fourth_order_on_a_harmonic_oscillator() {
        // ẍ = −x, x(0) = 1, ẋ(0) = 0 ⇒ x(t) = cos t. At t = 1 s the phase error dominates,
        // which is O(h⁴): halving h divides the error by ≈ 16. (At t = π the phase error does
        // not show in x, and the O(h⁵) amplitude error would give ≈ 32.)
        let err = |h: f64| {
            let steps = (1.0 / h).round() as usize;
            let mut x = Vector2::new(1.0, 0.0);
            for k in 0..steps {
                x = rk4_step(|_, s| Vector2::new(s[1], -s[0]), k as f64 * h, &x, h);
            }
            (x[0] - 1f64.cos()).abs()
        };
        let ratio = err(0.1) / err(0.05);
        assert!((12.0..20.0).contains(&ratio), "error ratio {ratio}");
    }
}
