//! The assembled NLP against its definition: the layout's indices, the constraint rows of
//! terms used at several knots, the global Jacobian and Hessian (duplicate pattern entries
//! included, summed as `Problem` defines them) against central differences of f64 copies of
//! the same functions, and the evaluation in two halves against the evaluation whole, to the
//! bit.

use sturdy_nlp::Problem;
use sturdy_spatial::Real;
use sturdy_transcription::{Layout, Term, TrajectoryNlp, Transcription};

/// Knots of the test problem: enough that the evaluation plans split in two halves.
const KNOTS: usize = 400;

/// A problem with three blocks per knot, a two-knot defect, a one-knot nonlinear constraint
/// with a parameter, and two costs on the same variables (their Hessian entries coincide).
fn problem() -> TrajectoryNlp {
    let mut tr = Transcription::new(KNOTS);
    let (q, v, u) = (
        tr.add_block("q", 2),
        tr.add_block("v", 2),
        tr.add_block("u", 1),
    );
    let layout = tr.layout().clone();
    // q_{k+1} − q_k − h (v_k + v_{k+1}) / 2, h a parameter.
    let defect = tr.add_term(Term::trace(
        "defect",
        &layout,
        &[(0, q), (1, q), (0, v), (1, v)],
        1,
        |b, p| {
            (0..2)
                .map(|i| b[1][i] - b[0][i] - p[0] * (b[2][i] + b[3][i]) * Real::from_f64(0.5))
                .collect()
        },
    ));
    // sin(q0) q1 + u² − p.
    let circle = tr.add_term(Term::trace(
        "circle",
        &layout,
        &[(0, q), (0, u)],
        1,
        |b, p| vec![b[0][0].sin() * b[0][1] + b[1][0] * b[1][0] - p[0]],
    ));
    let effort = tr.add_term(Term::trace(
        "effort",
        &layout,
        &[(0, u), (0, q)],
        0,
        |b, _| vec![b[0][0] * b[0][0] * b[1][0].cos()],
    ));
    let spread = tr.add_term(Term::trace(
        "spread",
        &layout,
        &[(0, q), (0, u)],
        0,
        |b, _| vec![(b[0][0] - b[1][0]) * (b[0][1] + b[1][0]) * b[0][0]],
    ));
    let intervals: Vec<usize> = (0..KNOTS - 1).collect();
    let all: Vec<usize> = (0..KNOTS).collect();
    let odd: Vec<usize> = (1..KNOTS).step_by(2).collect();
    tr.add_constraints(
        defect,
        &intervals,
        |k| vec![0.01 + 1e-4 * k as f64],
        |_| (vec![0.0; 2], vec![0.0; 2]),
    );
    tr.add_constraints(
        circle,
        &odd,
        |k| vec![k as f64 / KNOTS as f64],
        |_| (vec![-1.0], vec![1.0]),
    );
    tr.add_cost(effort, &all, |_| vec![], |k| 1.0 + k as f64 * 1e-3);
    tr.add_cost(spread, &all, |_| vec![], |_| 0.5);
    tr.build()
}

/// The same functions in f64: the constraints in row order and the objective.
fn constraints64(x: &[f64], layout: &Layout) -> Vec<f64> {
    let (q, v, u) = (
        layout.block("q").unwrap(),
        layout.block("v").unwrap(),
        layout.block("u").unwrap(),
    );
    let at = |k: usize, b| &x[layout.range(k, b)];
    let mut g = Vec::new();
    for k in 0..KNOTS - 1 {
        let h = 0.01 + 1e-4 * k as f64;
        for i in 0..2 {
            g.push(at(k + 1, q)[i] - at(k, q)[i] - h * (at(k, v)[i] + at(k + 1, v)[i]) * 0.5);
        }
    }
    for k in (1..KNOTS).step_by(2) {
        let (qk, uk) = (at(k, q), at(k, u));
        g.push(qk[0].sin() * qk[1] + uk[0] * uk[0] - k as f64 / KNOTS as f64);
    }
    g
}

fn objective64(x: &[f64], layout: &Layout) -> f64 {
    let (q, u) = (layout.block("q").unwrap(), layout.block("u").unwrap());
    (0..KNOTS)
        .map(|k| {
            let (qk, uk) = (&x[layout.range(k, q)], x[layout.range(k, u)][0]);
            (1.0 + k as f64 * 1e-3) * uk * uk * qk[0].cos()
                + 0.5 * (qk[0] - uk) * (qk[1] + uk) * qk[0]
        })
        .sum()
}

/// A point with every variable different.
fn point(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| ((i * 7919) % 1000) as f64 / 500.0 - 1.0)
        .collect()
}

#[test]
fn the_layout_is_knot_major_with_the_blocks_in_order() {
    let mut layout = Layout::new(3);
    let q = layout.add_block("q", 2);
    let u = layout.add_block("u", 1);
    assert_eq!((layout.stride(), layout.num_variables()), (3, 9));
    assert_eq!(layout.range(0, q), 0..2);
    assert_eq!(layout.range(0, u), 2..3);
    assert_eq!(layout.range(2, q), 6..8);
    assert_eq!(layout.range(2, u), 8..9);
    assert_eq!(layout.block("u"), Some(u));
    assert_eq!(layout.block("w"), None);
    assert_eq!(layout.name(q), "q");
}

#[test]
fn constraints_are_the_terms_at_their_knots_in_row_order() {
    let mut nlp = problem();
    let layout = nlp.layout().clone();
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    assert_eq!(n, KNOTS * 5);
    assert_eq!(m, 2 * (KNOTS - 1) + KNOTS / 2);
    let x = point(n);
    let mut g = vec![0.0; m];
    nlp.constraints(&x, &mut g).unwrap();
    let expected = constraints64(&x, &layout);
    for (r, (a, b)) in g.iter().zip(&expected).enumerate() {
        assert!(
            (a - b).abs() <= 1e-14 * b.abs().max(1.0),
            "row {r}: {a} vs {b}"
        );
    }
    let f = nlp.objective(&x).unwrap();
    let f64_value = objective64(&x, &layout);
    assert!((f - f64_value).abs() <= 1e-12 * f64_value.abs().max(1.0));
    // The bounds: the defects are equalities, the circle rows in [-1, 1].
    let (gl, gu) = nlp.constraint_bounds();
    assert_eq!((gl[0], gu[0]), (0.0, 0.0));
    assert_eq!((gl[m - 1], gu[m - 1]), (-1.0, 1.0));
    assert_eq!(nlp.describe_row(m - 1).map(|d| d.0), Some("circle"));
}

/// Central differences of `f` at `x` along coordinate `j`.
fn central(f: &mut dyn FnMut(&[f64]) -> Vec<f64>, x: &[f64], j: usize) -> Vec<f64> {
    let h = 1e-6;
    let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
    xp[j] += h;
    xm[j] -= h;
    let (fp, fm) = (f(&xp), f(&xm));
    fp.iter()
        .zip(&fm)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect()
}

#[test]
fn the_jacobian_and_the_hessian_are_the_derivatives_with_duplicates_summed() {
    let mut nlp = problem();
    let layout = nlp.layout().clone();
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let x = point(n);
    let lambda: Vec<f64> = (0..m).map(|r| 0.5 + (r % 5) as f64 * 0.25).collect();
    let sigma = 0.7;
    // Dense Jacobian and Hessian from the patterns, duplicates summed.
    let jp = nlp.jacobian_pattern();
    let mut jv = vec![0.0; jp.len()];
    nlp.jacobian_values(&x, &mut jv).unwrap();
    let mut jac = vec![vec![0.0; n]; m];
    for (&(r, c), v) in jp.iter().zip(&jv) {
        jac[r][c] += v;
    }
    let hp = nlp.hessian_pattern();
    assert!(hp.iter().all(|&(r, c)| r >= c), "lower triangle");
    let mut hv = vec![0.0; hp.len()];
    nlp.hessian_values(&x, sigma, &lambda, &mut hv).unwrap();
    let mut hess = std::collections::HashMap::new();
    for (&rc, v) in hp.iter().zip(&hv) {
        *hess.entry(rc).or_insert(0.0) += v;
    }
    // Only the columns of a few knots (each difference evaluates the whole problem).
    let columns: Vec<usize> = [0, 1, 2, 3, 4, 5, 9, 1000, 1003, n - 5, n - 1].to_vec();
    let mut g64 = |x: &[f64]| constraints64(x, &layout);
    let mut f64_objective = |x: &[f64]| vec![objective64(x, &layout)];
    let mut gradient = vec![0.0; n];
    nlp.gradient(&x, &mut gradient).unwrap();
    for &j in &columns {
        let d = central(&mut g64, &x, j);
        for r in 0..m {
            let (a, b) = (jac[r][j], d[r]);
            assert!((a - b).abs() < 1e-7, "J[{r}][{j}] {a} vs {b}");
        }
        let d = central(&mut f64_objective, &x, j)[0];
        assert!((gradient[j] - d).abs() < 1e-7 * d.abs().max(1.0), "∇f[{j}]");
    }
    // The gradient of the Lagrangian σ ∇f + Jᵀλ from the NLP's first derivatives (checked
    // above), differenced for the Hessian.
    let mut grad_lagrangian = |x: &[f64]| -> Vec<f64> {
        let mut out = vec![0.0; n];
        nlp.gradient(x, &mut out).unwrap();
        out.iter_mut().for_each(|v| *v *= sigma);
        let mut jv = vec![0.0; jp.len()];
        nlp.jacobian_values(x, &mut jv).unwrap();
        for (&(r, c), v) in jp.iter().zip(&jv) {
            out[c] += lambda[r] * v;
        }
        out
    };
    for &j in &columns {
        let d = central(&mut grad_lagrangian, &x, j);
        for (i, di) in d.iter().enumerate() {
            let (r, c) = if i >= j { (i, j) } else { (j, i) };
            let h = hess.get(&(r, c)).copied().unwrap_or(0.0);
            assert!(
                (h - di).abs() < 1e-7 * di.abs().max(1.0),
                "H[{r}][{c}] {h} vs {di}"
            );
        }
    }
    // The objective's two costs touch the same (q0, q0), (u, q0) and (u, u) entries at
    // every knot: the pattern holds them (at least once) and the sums above matched.
    let q0 = layout.range(7, layout.block("q").unwrap()).start;
    let u = layout.range(7, layout.block("u").unwrap()).start;
    assert!(
        hess.contains_key(&(q0, q0)) && hess.contains_key(&(u, q0)) && hess.contains_key(&(u, u))
    );
}

#[test]
fn evaluation_in_two_halves_gives_the_whole_evaluation_bit_for_bit() {
    let mut nlp = problem();
    nlp.set_parallel_evaluation(true);
    assert!(
        nlp.parallel_evaluation(),
        "the test problem must split in halves"
    );
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let x = point(n);
    let lambda: Vec<f64> = (0..m).map(|r| (r % 3) as f64 - 1.0).collect();
    let evaluate = |nlp: &mut TrajectoryNlp| {
        let mut g = vec![0.0; m];
        nlp.constraints(&x, &mut g).unwrap();
        let mut jv = vec![0.0; nlp.jacobian_pattern().len()];
        nlp.jacobian_values(&x, &mut jv).unwrap();
        let mut hv = vec![0.0; nlp.hessian_pattern().len()];
        nlp.hessian_values(&x, 1.3, &lambda, &mut hv).unwrap();
        let mut grad = vec![0.0; n];
        nlp.gradient(&x, &mut grad).unwrap();
        (g, jv, hv, grad, nlp.objective(&x).unwrap())
    };
    let halves = evaluate(&mut nlp);
    nlp.set_parallel_evaluation(false);
    assert!(!nlp.parallel_evaluation());
    let whole = evaluate(&mut nlp);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&halves.0), bits(&whole.0), "constraints");
    assert_eq!(bits(&halves.1), bits(&whole.1), "Jacobian");
    assert_eq!(bits(&halves.2), bits(&whole.2), "Hessian");
    assert_eq!(bits(&halves.3), bits(&whole.3), "gradient");
    assert_eq!(halves.4.to_bits(), whole.4.to_bits(), "objective");
}
