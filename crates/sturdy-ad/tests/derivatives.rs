//! Tapes against the f64 code they were traced from, derivatives against central finite
//! differences, and exact sparsity patterns: for random expression graphs (property tests) and
//! for RNEA, CRBA, frame Jacobians and the inverse-dynamics residual of the planar and 3D bipeds.

mod common;
#[path = "common/dual.rs"]
mod dual;

use common::*;
use proptest::prelude::*;
use sturdy_ad::{Function, SparseTape, Var};
use sturdy_spatial::smooth_norm;
use sturdy_spatial::Real;

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.max(1.0)
}

/// Central difference of every output along input `c` with step `h`.
fn central_difference(
    f: &mut dyn FnMut(&[f64]) -> Vec<f64>,
    x: &[f64],
    c: usize,
    h: f64,
) -> Vec<f64> {
    let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
    xp[c] += h;
    xm[c] -= h;
    let (yp, ym) = (f(&xp), f(&xm));
    yp.iter()
        .zip(&ym)
        .map(|(p, m)| (p - m) / (2.0 * h))
        .collect()
}

/// Whether an exact derivative agrees with central differences at steps h (`d1`) and h/2
/// (`d2`): within 1e-6 relative of Richardson's extrapolation, plus the truncation error that
/// `|d1 - d2|` reveals (a sharply curved function needs it; the exact value still has to lie
/// where the differences converge).
fn fd_agrees(exact: f64, d1: f64, d2: f64, scale: f64) -> bool {
    let richardson = (4.0 * d2 - d1) / 3.0;
    (exact - richardson).abs() <= 1e-6 * scale.max(1.0) + 0.5 * (d1 - d2).abs()
}

fn dense(s: &SparseTape, values: &[f64]) -> Vec<f64> {
    let mut d = vec![0.0; s.nrows * s.ncols];
    for (&(r, c), &v) in s.pattern.iter().zip(values) {
        d[r * s.ncols + c] = v;
    }
    d
}

/// Checks one traced function against its f64 version at `points`, with parameters `p`.
/// `require_nonzero`: every pattern entry must be non-zero (beyond rounding) at some point; off
/// for random programs, whose derivatives can underflow at every test point (a saturated tanh)
/// without being identically zero.
fn check(
    name: &str,
    f: &Function,
    f64_fn: &dyn Fn(&[f64]) -> Vec<f64>,
    points: &[Vec<f64>],
    with_hessian: bool,
    require_nonzero: bool,
) {
    let (n, m) = (f.n_inputs(), f.n_outputs());
    let tape = f.tape();
    let jac = f.jacobian();
    let hes = with_hessian.then(|| f.lagrangian_hessian());
    let mut ws = tape.workspace();
    let mut wj = jac.tape.workspace();
    let mut seen_nonzero = vec![false; jac.pattern.len()];
    let mut hes_seen = vec![false; hes.as_ref().map_or(0, |h| h.pattern.len())];
    let mut jv = vec![0.0; jac.pattern.len()];
    let jac_at = |x: &[f64], wj: &mut sturdy_ad::Workspace, jv: &mut Vec<f64>| {
        jac.tape.eval(wj, x, &[], jv);
        dense(&jac, jv)
    };
    for x in points {
        // Value: to 1e-12 relative.
        let mut y = vec![0.0; m];
        tape.eval(&mut ws, x, &[], &mut y);
        let y64 = f64_fn(x);
        let scale = y64.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        for i in 0..m {
            assert!(
                rel(y[i], y64[i], scale) < 1e-12,
                "{name}: value {i}: tape {} vs f64 {}",
                y[i],
                y64[i]
            );
        }
        // Jacobian against central differences of the f64 code; entries outside the pattern must
        // be zero.
        let j = jac_at(x, &mut wj, &mut jv);
        let jscale = j.iter().fold(1.0f64, |s, v| s.max(v.abs()));
        // Non-zero beyond rounding noise (an identically zero entry computed along different
        // paths can come out at 1e-16).
        for (k, v) in jv.iter().enumerate() {
            seen_nonzero[k] |= v.abs() > 1e-13 * jscale;
        }
        for c in 0..n {
            let h = 1e-5 * x[c].abs().max(1.0);
            let d1 = central_difference(&mut |x: &[f64]| f64_fn(x), x, c, h);
            let d2 = central_difference(&mut |x: &[f64]| f64_fn(x), x, c, h / 2.0);
            for r in 0..m {
                assert!(
                    fd_agrees(j[r * n + c], d1[r], d2[r], jscale),
                    "{name}: dF{r}/dx{c}: tape {} vs FD {} / {}",
                    j[r * n + c],
                    d1[r],
                    d2[r]
                );
            }
        }
        // Hessian of Σ wᵢ Fᵢ against central differences of the (checked) Jacobian tape.
        if let Some(hes) = &hes {
            let mut rng = Rng(x.len() as u64 + 7);
            let w = rng.vec(m, 1.0);
            let mut hv = vec![0.0; hes.pattern.len()];
            let mut wh = hes.tape.workspace();
            hes.tape.eval(&mut wh, x, &w, &mut hv);
            let hd = dense(hes, &hv);
            let hs = hd.iter().fold(1.0f64, |s, v| s.max(v.abs()));
            for (k, v) in hv.iter().enumerate() {
                hes_seen[k] |= v.abs() > 1e-13 * hs;
            }
            let grad_l =
                |x: &[f64], wj: &mut sturdy_ad::Workspace, jv: &mut Vec<f64>| -> Vec<f64> {
                    let j = jac_at(x, wj, jv);
                    (0..n)
                        .map(|c| (0..m).map(|r| w[r] * j[r * n + c]).sum())
                        .collect()
                };
            let hscale = hd.iter().fold(1.0f64, |s, v| s.max(v.abs()));
            let mut gl = |x: &[f64]| grad_l(x, &mut wj, &mut jv);
            for c in 0..n {
                let h = 1e-5 * x[c].abs().max(1.0);
                let d1 = central_difference(&mut gl, x, c, h);
                let d2 = central_difference(&mut gl, x, c, h / 2.0);
                for r in c..n {
                    assert!(
                        fd_agrees(hd[r * n + c], d1[r], d2[r], hscale),
                        "{name}: d²L/dx{r}dx{c}: tape {} vs FD {} / {}",
                        hd[r * n + c],
                        d1[r],
                        d2[r]
                    );
                }
            }
        }
    }
    if !require_nonzero {
        return;
    }
    let never: Vec<_> = jac
        .pattern
        .iter()
        .zip(&seen_nonzero)
        .filter(|(_, s)| !**s)
        .map(|(p, _)| *p)
        .collect();
    assert!(
        never.is_empty(),
        "{name}: Jacobian pattern entries zero at every point: {never:?}"
    );
    let never: Vec<_> = hes
        .iter()
        .flat_map(|h| h.pattern.iter())
        .zip(&hes_seen)
        .filter(|(_, s)| !**s)
        .map(|(p, _)| *p)
        .collect();
    assert!(
        never.is_empty(),
        "{name}: Hessian pattern entries zero at every point: {never:?}"
    );
}

fn points(n: usize, count: usize, seed: u64, scale: f64) -> Vec<Vec<f64>> {
    let mut rng = Rng(seed);
    (0..count).map(|_| rng.vec(n, scale)).collect()
}

#[test]
fn inverse_dynamics_residual_of_the_planar_biped() {
    let model = planar_biped();
    let n = residual_inputs(&model);
    let f = Function::trace(n, 0, |x, _| inverse_dynamics_residual(&model, x));
    check(
        "residual",
        &f,
        &|x| inverse_dynamics_residual(&model, x),
        &points(n, 5, 1, 1.5),
        true,
        true,
    );
}

#[test]
fn rnea_crba_and_frame_jacobians_of_both_bipeds() {
    for (name, model, frame) in [
        ("planar", planar_biped(), "r_toe"),
        ("3d", biped3d(), "r_toe_outer"),
    ] {
        let n = model.nq + 2 * model.nv;
        let f = Function::trace(n, 0, |x, _| rnea_fn(&model, x));
        check(
            &format!("{name} rnea"),
            &f,
            &|x| rnea_fn(&model, x),
            &points(n, 4, 2, 1.0),
            true,
            true,
        );
        let f = Function::trace(model.nq, 0, |q, _| crba_fn(&model, q));
        check(
            &format!("{name} crba"),
            &f,
            &|q| crba_fn(&model, q),
            &points(model.nq, 4, 3, 1.0),
            true,
            true,
        );
        let f = Function::trace(model.nq, 0, |q, _| frame_jacobian_fn(&model, frame, q));
        check(
            &format!("{name} frame jacobian"),
            &f,
            &|q| frame_jacobian_fn(&model, frame, q),
            &points(model.nq, 4, 4, 1.0),
            true,
            true,
        );
    }
}

#[test]
fn tracing_simplifies() {
    // x·0, x·1, x+0, x−x, −(−x), constants: the graph keeps only what matters.
    let f = Function::trace(2, 0, |x, _| {
        let zero = Var::from_f64(0.0);
        let one = Var::from_f64(1.0);
        let a = x[0] * zero + x[1] * one + zero; // = x1
        let b = -(-(x[0])) - x[0]; // = 0
        let c = (x[0] + x[1]) * (x[1] + x[0]); // one product of one sum
        vec![a, b, c, Var::from_f64(2.0) * Var::from_f64(3.0)]
    });
    let tape = f.tape();
    assert_eq!(tape.len(), 2, "one add and one mul");
    let jac = f.jacobian();
    assert_eq!(jac.pattern, vec![(0, 1), (2, 0), (2, 1)]);
    let mut ws = tape.workspace();
    let mut y = [0.0; 4];
    tape.eval(&mut ws, &[2.0, 3.0], &[], &mut y);
    assert_eq!(y, [3.0, 0.0, 25.0, 6.0]);
}

#[test]
fn identically_zero_entries_are_not_in_the_patterns() {
    // sin² + cos² and a rotation's RᵀR do not simplify structurally, yet are constant: their
    // derivatives are identically zero and must not be in the patterns.
    let f = Function::trace(3, 0, |x, _| {
        let (s, c) = (x[0].sin(), x[0].cos());
        let r = sturdy_spatial::Mat3::from_rpy(x[0], x[1], x[2]);
        let rtr = r.transpose().mul(&r);
        vec![s * s + c * c + x[1], rtr.0[0][1], rtr.0[2][2] * x[2]]
    });
    let jac = f.jacobian();
    assert_eq!(jac.pattern, vec![(0, 1), (2, 2)]);
    let hes = f.lagrangian_hessian();
    assert!(hes.pattern.is_empty(), "{:?}", hes.pattern);
    // |x| is piecewise: its entries stay even where they vanish on a half-line.
    let g = Function::trace(1, 0, |x, _| vec![x[0].abs() - x[0]]);
    assert_eq!(g.jacobian().pattern, vec![(0, 0)]);
}

#[test]
fn nan_and_infinity_propagate_as_in_f64() {
    let f = Function::trace(2, 0, |x, _| {
        vec![x[0] * x[1], x[0].sqrt(), x[1] / x[0], x[0].ln()]
    });
    let tape = f.tape();
    let mut ws = tape.workspace();
    let mut y = [0.0; 4];
    tape.eval(&mut ws, &[f64::NAN, 1.0], &[], &mut y);
    assert!(y[0].is_nan() && y[1].is_nan() && y[2].is_nan() && y[3].is_nan());
    tape.eval(&mut ws, &[0.0, 1.0], &[], &mut y);
    assert_eq!((y[2], y[3]), (f64::INFINITY, f64::NEG_INFINITY));
    tape.eval(&mut ws, &[-1.0, 1.0], &[], &mut y);
    assert!(y[1].is_nan() && y[3].is_nan());
}

/// `eval_many` runs the points in lanes of `LANES`; each point's outputs must be `eval`'s to
/// the bit, for every number of points (whole batches and a tail), for the value, Jacobian and
/// Hessian tapes, with parameters shared by all points or one vector per point.
fn assert_many_is_one_at_a_time(tape: &sturdy_ad::Tape, pts: &[Vec<f64>], per_point: &[Vec<f64>]) {
    let no = tape.n_outputs();
    let mut ws = tape.workspace();
    for count in 0..=pts.len() {
        let xs: Vec<f64> = pts[..count].concat();
        let shared = per_point.len() == 1;
        let ps: Vec<f64> = if shared {
            per_point[0].clone()
        } else {
            per_point[..count].concat()
        };
        let mut many = vec![0.0; count * no];
        tape.eval_many(&mut ws, &xs, &ps, &mut many);
        for (k, x) in pts[..count].iter().enumerate() {
            let p = if shared { &per_point[0] } else { &per_point[k] };
            let mut one = vec![0.0; no];
            tape.eval(&mut ws, x, p, &mut one);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&many[k * no..(k + 1) * no]),
                bits(&one),
                "{count} points, point {k}"
            );
        }
    }
}

#[test]
fn evaluation_at_many_points_equals_one_at_a_time() {
    let model = planar_biped();
    let n = residual_inputs(&model);
    let f = Function::trace(n, 0, |x, _| inverse_dynamics_residual(&model, x));
    let pts = points(n, 2 * sturdy_ad::LANES + 3, 9, 1.0);
    assert_many_is_one_at_a_time(&f.tape(), &pts, &[vec![]]);
    assert_many_is_one_at_a_time(&f.jacobian().tape, &pts, &[vec![]]);
    // The Hessian's parameters are the multipliers: one vector per point, as at the knots.
    let weights = points(f.n_outputs(), pts.len(), 10, 1.0);
    assert_many_is_one_at_a_time(&f.lagrangian_hessian().tape, &pts, &weights);
}

#[test]
fn parameters_are_not_differentiated() {
    // F(x; h) = x1 - x0 - h x0 (an explicit Euler defect with time step h as parameter).
    let f = Function::trace(2, 1, |x, p| vec![x[1] - x[0] - p[0] * x[0]]);
    let g = f.gradient();
    assert_eq!(g.pattern, vec![(0, 0), (0, 1)]);
    let mut ws = g.tape.workspace();
    let mut d = [0.0; 2];
    g.tape.eval(&mut ws, &[0.3, 0.4], &[0.1], &mut d);
    assert!((d[0] + 1.1).abs() < 1e-15 && d[1] == 1.0);
}

/// Tape values, Jacobian and Lagrangian Hessian of a random program against forward-mode dual
/// numbers (first derivatives) and nested duals (second derivatives) of the same generic code:
/// exact oracles, unlike finite differences on sharply curved random functions.
fn check_against_duals(steps: &[(u8, u8, u8, i8)], x: &[f64]) {
    use dual::Dual;
    let f = Function::trace(3, 0, |v, _| program(steps, v));
    let (tape, jac, hes) = (f.tape(), f.jacobian(), f.lagrangian_hessian());
    let n = 3;
    let m = f.n_outputs();
    let mut y = vec![0.0; m];
    tape.eval(&mut tape.workspace(), x, &[], &mut y);
    let y64 = program(steps, x);
    let tol = |a: f64, b: f64| {
        (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1.0) || (a.is_nan() && b.is_nan())
    };
    for i in 0..m {
        assert!(tol(y[i], y64[i]), "value {i}: {} vs {}", y[i], y64[i]);
    }
    let mut jv = vec![0.0; jac.pattern.len()];
    jac.tape.eval(&mut jac.tape.workspace(), x, &[], &mut jv);
    let j = dense(&jac, &jv);
    let w: Vec<f64> = (0..m).map(|i| 0.3 + 0.2 * i as f64).collect();
    let mut hv = vec![0.0; hes.pattern.len()];
    hes.tape.eval(&mut hes.tape.workspace(), x, &w, &mut hv);
    let h = dense(&hes, &hv);
    for c in 0..n {
        let xd: Vec<Dual<f64>> = (0..n)
            .map(|k| Dual::new(x[k], if k == c { 1.0 } else { 0.0 }))
            .collect();
        let yd = program(steps, &xd);
        for r in 0..m {
            assert!(
                tol(j[r * n + c], yd[r].d),
                "dF{r}/dx{c}: tape {} vs dual {}",
                j[r * n + c],
                yd[r].d
            );
        }
        for r in c..n {
            let xdd: Vec<Dual<Dual<f64>>> = (0..n)
                .map(|k| {
                    let inner = Dual::new(x[k], if k == r { 1.0 } else { 0.0 });
                    Dual::new(inner, Dual::new(if k == c { 1.0 } else { 0.0 }, 0.0))
                })
                .collect();
            let ydd = program(steps, &xdd);
            let exact: f64 = (0..m).map(|i| w[i] * ydd[i].d.d).sum();
            assert!(
                tol(h[r * n + c], exact),
                "d²L/dx{r}dx{c}: tape {} vs dual {exact}",
                h[r * n + c]
            );
        }
    }
}

/// A random program over three inputs: each step combines two earlier values with one of the
/// operations, in a form whose derivatives exist everywhere (so that finite differences apply).
fn program<T: Real>(steps: &[(u8, u8, u8, i8)], x: &[T]) -> Vec<T> {
    let mut vals: Vec<T> = x.to_vec();
    let one = T::from_f64(1.0);
    for &(op, i, j, k) in steps {
        let a = vals[i as usize % vals.len()];
        let b = vals[j as usize % vals.len()];
        let v = match op % 16 {
            0 => a + b,
            1 => a - b,
            2 => a * b,
            3 => a / (b * b + one),
            4 => -a,
            5 => (a * T::from_f64(0.5)).sin(),
            6 => (a * T::from_f64(0.5)).cos(),
            7 => (a.tanh() * T::from_f64(0.5)).tan(),
            8 => (a * a + T::from_f64(0.5)).sqrt(),
            9 => a.tanh().exp(),
            10 => (a * a + one).ln(),
            11 => a.atan2(b * b + one),
            12 => a.tanh(),
            13 => (a * a + one).powi(k as i32 % 4),
            14 => smooth_norm(&[a, b], 0.01),
            _ => a * T::from_f64(k as f64 / 8.0) + b,
        };
        vals.push(v);
    }
    vals[vals.len().saturating_sub(3)..].to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(20261212), .. ProptestConfig::default() })]
    #[test]
    fn random_expression_graphs(steps in prop::collection::vec((any::<u8>(), any::<u8>(), any::<u8>(), any::<i8>()), 1..40),
                                seed in 0u64..1000) {
        let f = Function::trace(3, 0, |x, _| program(&steps, x));
        check("random graph", &f, &|x| program(&steps, x), &points(3, 1, seed, 1.0), true, false);
        for x in points(3, 3, seed + 1, 1.5) {
            check_against_duals(&steps, &x);
        }
        let pts = points(3, sturdy_ad::LANES + 2, seed + 2, 1.5);
        assert_many_is_one_at_a_time(&f.tape(), &pts, &[vec![]]);
        assert_many_is_one_at_a_time(&f.jacobian().tape, &pts, &[vec![]]);
    }
}
