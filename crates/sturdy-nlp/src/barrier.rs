//! The barrier problem's measures (Wächter & Biegler 2006, Eq 3): the bounds of the primal
//! vector that carry barrier terms, the barrier objective φ_μ and its slope along a direction,
//! the complementarity sum, and the vector norms of the violation θ and the optimality errors.

pub(crate) use sturdy_ldl::vector::{dot, norm_inf};

pub(crate) fn norm_1(v: &[f64]) -> f64 {
    v.iter().map(|x| x.abs()).sum()
}

/// The bounds of the primal vector and which of them carry barrier terms.
pub(crate) struct Bounds<'a> {
    pub(crate) lower: &'a [f64],
    pub(crate) upper: &'a [f64],
    pub(crate) has_lower: &'a [bool],
    pub(crate) has_upper: &'a [bool],
}

/// Barrier objective `φ_μ(w) = f(w) - μ Σ ln(w - w_L) - μ Σ ln(w_U - w)` (Eq 3), over the
/// bounds that carry barrier terms (not those of fixed variables).
pub(crate) fn barrier(f: f64, w: &[f64], b: &Bounds, mu: f64) -> f64 {
    let mut phi = f;
    for i in 0..w.len() {
        if b.has_lower[i] {
            phi -= mu * (w[i] - b.lower[i]).ln();
        }
        if b.has_upper[i] {
            phi -= mu * (b.upper[i] - w[i]).ln();
        }
    }
    phi
}

/// `Σ (w − w_L) z_L + Σ (w_U − w) z_U` over the bounds that carry barrier terms.
pub(crate) fn complementarity_sum(w: &[f64], z_l: &[f64], z_u: &[f64], b: &Bounds) -> f64 {
    let mut sum = 0.0;
    for i in 0..w.len() {
        if b.has_lower[i] {
            sum += (w[i] - b.lower[i]) * z_l[i];
        }
        if b.has_upper[i] {
            sum += (b.upper[i] - w[i]) * z_u[i];
        }
    }
    sum
}

/// `∇φ_μ(w)ᵀ d`: the barrier objective's slope along `d`.
pub(crate) fn barrier_slope(grad: &[f64], w: &[f64], d: &[f64], b: &Bounds, mu: f64) -> f64 {
    let mut slope = 0.0;
    for i in 0..w.len() {
        let mut g = grad[i];
        if b.has_lower[i] {
            g -= mu / (w[i] - b.lower[i]);
        }
        if b.has_upper[i] {
            g += mu / (b.upper[i] - w[i]);
        }
        slope += g * d[i];
    }
    slope
}
