//! Collocation schemes written as terms.

use crate::layout::{Block, Layout};
use crate::term::Term;
use sturdy_spatial::Real;

/// First-order trapezoidal defect between knots k and k+1 for `ẏ = ẏ_block` (Eq 5 of the
/// thesis, Appendix A): `y_{k+1} − y_k − h/2 (ẏ_k + ẏ_{k+1}) = 0`, with the time step `h` as the
/// term's one parameter. With `(q, v)` and `(v, a)` it is the implicit-dynamics transcription;
/// `y` and `ẏ` must have the same size.
pub fn trapezoidal_defect(name: &str, layout: &Layout, y: Block, ydot: Block) -> Term {
    assert_eq!(layout.size(y), layout.size(ydot), "{name}: sizes differ");
    Term::trace(
        name,
        layout,
        &[(0, y), (0, ydot), (1, y), (1, ydot)],
        1,
        |b, p| {
            let half = p[0] * Real::from_f64(0.5);
            (0..b[0].len())
                .map(|i| b[2][i] - b[0][i] - half * (b[1][i] + b[3][i]))
                .collect()
        },
    )
}

/// `g(y_{k+1}) − g(y_k)` for a function `g` of one block: holds `g` constant between
/// consecutive knots (a stance point that must not move: the position-level
/// replacement of the velocity rows of Eq 7b, which let a point creep under trapezoidal
/// collocation).
pub fn hold_difference<F>(name: &str, layout: &Layout, y: Block, g: F) -> Term
where
    F: Fn(&[sturdy_ad::Var]) -> Vec<sturdy_ad::Var>,
{
    Term::trace(name, layout, &[(0, y), (1, y)], 0, |b, _| {
        let (a, c) = (g(b[0]), g(b[1]));
        c.iter().zip(&a).map(|(&c, &a)| c - a).collect()
    })
}

/// Second-order trapezoidal defect of the positions (thesis Appendix B): with the
/// accelerations linear over the interval, `q_{k+1} − q_k − h v_k − h²/6 (2 a_k + a_{k+1}) = 0`
/// (the velocities keep the first-order rule `v_{k+1} − v_k − h/2 (a_k + a_{k+1}) = 0`, which
/// is the same polynomial's derivative). `h` is the parameter.
pub fn second_order_trapezoidal_defect(
    name: &str,
    layout: &Layout,
    q: Block,
    v: Block,
    a: Block,
) -> Term {
    assert!(layout.size(q) == layout.size(v) && layout.size(v) == layout.size(a));
    Term::trace(
        name,
        layout,
        &[(0, q), (0, v), (0, a), (1, q), (1, a)],
        1,
        |b, p| {
            let h = p[0];
            let c = h * h * Real::from_f64(1.0 / 6.0);
            let two: sturdy_ad::Var = Real::from_f64(2.0);
            (0..b[0].len())
                .map(|i| b[3][i] - b[0][i] - h * b[1][i] - c * (two * b[2][i] + b[4][i]))
                .collect()
        },
    )
}

/// Hermite-Simpson collocation in separated form (M. Kelly, SIAM Review 59(4), 2017, Sec 4):
/// with `ym`, `ẏm` the values at the interval's midpoint (blocks stored at knot k for the
/// interval [k, k+1]), the Simpson quadrature `y_{k+1} − y_k − h/6 (ẏ_k + 4 ẏm_k + ẏ_{k+1}) = 0`
/// and the Hermite interpolation `ym_k − (y_k + y_{k+1})/2 − h/8 (ẏ_k − ẏ_{k+1}) = 0`. Returns
/// the two terms, each with the time step `h` as its parameter.
pub fn hermite_simpson_defects(
    name: &str,
    layout: &Layout,
    y: Block,
    ydot: Block,
    ym: Block,
    ydotm: Block,
) -> (Term, Term) {
    let simpson = Term::trace(
        &format!("{name}_simpson"),
        layout,
        &[(0, y), (0, ydot), (0, ydotm), (1, y), (1, ydot)],
        1,
        |b, p| {
            let c = p[0] * Real::from_f64(1.0 / 6.0);
            let four: sturdy_ad::Var = Real::from_f64(4.0);
            (0..b[0].len())
                .map(|i| b[3][i] - b[0][i] - c * (b[1][i] + four * b[2][i] + b[4][i]))
                .collect()
        },
    );
    let hermite = Term::trace(
        &format!("{name}_hermite"),
        layout,
        &[(0, y), (0, ydot), (0, ym), (1, y), (1, ydot)],
        1,
        |b, p| {
            let half: sturdy_ad::Var = Real::from_f64(0.5);
            let c = p[0] * Real::from_f64(0.125);
            (0..b[0].len())
                .map(|i| b[2][i] - half * (b[0][i] + b[3][i]) - c * (b[1][i] - b[4][i]))
                .collect()
        },
    );
    (simpson, hermite)
}
