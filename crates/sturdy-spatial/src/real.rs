//! The scalar trait every algorithm of sturdy is generic over.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real scalar: `f64` for numbers, or a traced scalar (sturdy-ad) that records an expression
/// graph while the very same generic code runs.
///
/// Code written against `Real` must not branch on values: a traced scalar has no value while it
/// is being traced. Only the operations listed here are available, so that every one of them can
/// be differentiated.
///
/// ```
/// use sturdy_spatial::Real;
/// fn pendulum_torque<T: Real>(m: T, l: T, theta: T) -> T {
///     m * T::from_f64(9.81) * l * theta.sin()
/// }
/// assert!((pendulum_torque(2.0, 0.5, 0.3) - 2.0 * 9.81 * 0.5 * 0.3f64.sin()).abs() < 1e-15);
/// ```
pub trait Real:
    Copy
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + 'static
{
    /// A constant.
    fn from_f64(x: f64) -> Self;
    /// The constant 0.
    fn zero() -> Self {
        Self::from_f64(0.0)
    }
    /// The constant 1.
    fn one() -> Self {
        Self::from_f64(1.0)
    }
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Tangent.
    fn tan(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Natural exponential.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Four-quadrant arctangent of `self / x`.
    fn atan2(self, x: Self) -> Self;
    /// Hyperbolic tangent.
    fn tanh(self) -> Self;
    /// Integer power.
    fn powi(self, n: i32) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `self * self`.
    fn sq(self) -> Self {
        self * self
    }
}

impl Real for f64 {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn zero() -> Self {
        0.0
    }
    #[inline(always)]
    fn one() -> Self {
        1.0
    }
    #[inline(always)]
    fn sin(self) -> Self {
        f64::sin(self)
    }
    #[inline(always)]
    fn cos(self) -> Self {
        f64::cos(self)
    }
    #[inline(always)]
    fn tan(self) -> Self {
        f64::tan(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
    #[inline(always)]
    fn tanh(self) -> Self {
        f64::tanh(self)
    }
    #[inline(always)]
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
}

/// `sqrt(xᵀx + ε)`, the Euclidean norm smoothed so that its derivative exists at 0 (the norms
/// of the robustness rows, Eq 22 and 25): at most `sqrt(ε)` above the norm, so rows using it
/// are conservative by that much. `ε` is in the squared units of `x`.
pub fn smooth_norm<T: Real>(x: &[T], eps: f64) -> T {
    x.iter().fold(T::from_f64(eps), |s, &y| s + y * y).sqrt()
}

#[cfg(test)]
mod tests {
    use super::smooth_norm;

    /// The norm at ε = 0 (3-4-5), and within `[|x|, |x| + sqrt(ε)]` otherwise (closed form).
    #[test]
    fn smooth_norm_is_the_norm_raised_by_at_most_the_root_of_eps() {
        assert_eq!(smooth_norm(&[3.0, 4.0], 0.0), 5.0);
        assert_eq!(smooth_norm::<f64>(&[], 9.0), 3.0);
        for (x, eps) in [
            ([0.3f64, -1.2], 10.0f64),
            ([1e3, 2.0], 1e-6),
            ([0.0, 0.0], 2.5),
        ] {
            let norm = (x[0] * x[0] + x[1] * x[1]).sqrt();
            let s = smooth_norm(&x, eps);
            let want = (norm * norm + eps).sqrt();
            assert!((s - want).abs() <= 1e-15 * want, "{s} against {want}");
            assert!(s >= norm && s <= norm + eps.sqrt(), "{s} for {x:?}, {eps}");
        }
    }
}
