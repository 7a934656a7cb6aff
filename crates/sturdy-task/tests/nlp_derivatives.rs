//! The assembled trajectory NLP's derivatives against central finite differences of its own
//! values, at a perturbed guess of the standing task.

use sturdy_nlp::Problem;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
}

#[test]
fn jacobian_gradient_and_hessian_match_finite_differences() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tasks/stand_shift.ron");
    check(sturdy_task::load_task(path).unwrap());
}

/// A task file of tasks/ cut to 11 knots, with `edit` applied before it is resolved.
fn small_task(file: &str, edit: impl Fn(&mut sturdy_task::Task)) -> sturdy_task::ResolvedTask {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tasks")
        .join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut task = sturdy_task::task::parse_task(&text, &path).unwrap();
    task.knots = 11;
    edit(&mut task);
    sturdy_task::task::resolve(task, &path).unwrap()
}

fn variant(dynamics: sturdy_task::schema::DynamicsForm, scheme: sturdy_task::schema::Scheme) {
    check(small_task("stand_shift.ron", |t| {
        t.dynamics = dynamics;
        t.scheme = scheme;
    }));
}

#[test]
fn forward_dynamics_derivatives_match_finite_differences() {
    variant(
        sturdy_task::schema::DynamicsForm::Forward,
        sturdy_task::schema::Scheme::Trapezoidal,
    );
}

#[test]
fn hermite_simpson_derivatives_match_finite_differences() {
    variant(
        sturdy_task::schema::DynamicsForm::Inverse,
        sturdy_task::schema::Scheme::HermiteSimpson,
    );
}

#[test]
fn second_order_scheme_derivatives_match_finite_differences() {
    variant(
        sturdy_task::schema::DynamicsForm::Inverse,
        sturdy_task::schema::Scheme::SecondOrderTrapezoidal,
    );
}

/// The robustness term (Eq 22, 24, 25 and its cost), on an 11-knot robust standing task.
#[test]
fn robustness_term_derivatives_match_finite_differences() {
    let resolved = small_task("stand_shift_robust.ron", |_| {});
    assert!(resolved.task.robustness.is_some());
    check(resolved);
}

/// The 11-knot standing task as a re-plan with the push `push(k)` per knot.
fn pushed(
    push: impl Fn(usize) -> Vec<f64>,
    maximise: Option<sturdy_task::task::MaximisePush>,
) -> sturdy_task::ResolvedTask {
    let mut resolved = small_task("stand_shift.ron", |_| {});
    let (nu, nv) = (resolved.u_limit.len(), resolved.model.nv);
    resolved.replan = Some(sturdy_task::task::Replan {
        push: (0..11).map(push).collect(),
        first_torques: Some(vec![0.0; nu]),
        first_velocities: vec![0.0; nv],
        maximise,
    });
    resolved
}

/// A re-plan's dynamics with the push `J_comᵀ κ` (Eq 37).
#[test]
fn pushed_dynamics_derivatives_match_finite_differences() {
    check(pushed(|k| vec![-30.0 + k as f64, 5.0], None));
}

/// The same with the push's magnitude a variable (the largest push as one NLP).
#[test]
fn pushed_dynamics_with_a_variable_magnitude_match_finite_differences() {
    let maximise = sturdy_task::task::MaximisePush {
        weight: 10.0,
        start: 30.0,
    };
    check(pushed(
        |k| vec![-0.9 + 0.01 * k as f64, 0.1],
        Some(maximise),
    ));
}

fn check(task: sturdy_task::ResolvedTask) {
    let (mut nlp, _, _) = sturdy_task::pipeline::build(&task).unwrap();
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let mut x = vec![0.0; n];
    nlp.initial_point(&mut x);
    let mut seed = 11u64;
    for xi in x.iter_mut() {
        *xi += 0.05 * lcg(&mut seed) * (1.0 + xi.abs());
    }
    let lambda: Vec<f64> = (0..m).map(|_| lcg(&mut seed)).collect();
    let sigma = 0.7;
    let jp = nlp.jacobian_pattern();
    let hp = nlp.hessian_pattern();
    let mut jv = vec![0.0; jp.len()];
    nlp.jacobian_values(&x, &mut jv).unwrap();
    let mut grad = vec![0.0; n];
    nlp.gradient(&x, &mut grad).unwrap();
    let mut hv = vec![0.0; hp.len()];
    nlp.hessian_values(&x, sigma, &lambda, &mut hv).unwrap();
    // Dense copies.
    let mut jac = vec![0.0; m * n];
    for (&(r, c), &v) in jp.iter().zip(&jv) {
        jac[r * n + c] += v;
    }
    let mut hes = vec![0.0; n * n];
    for (&(r, c), &v) in hp.iter().zip(&hv) {
        assert!(r >= c, "Hessian entry ({r}, {c}) above the diagonal");
        hes[r * n + c] += v;
        if r != c {
            hes[c * n + r] += v;
        }
    }
    // Finite differences, column by column on a sample of variables.
    let eps = 1e-6;
    let lag_grad = |nlp: &mut sturdy_transcription::TrajectoryNlp, x: &[f64]| -> Vec<f64> {
        let mut g = vec![0.0; n];
        nlp.gradient(x, &mut g).unwrap();
        let mut jv = vec![0.0; jp.len()];
        nlp.jacobian_values(x, &mut jv).unwrap();
        let mut out: Vec<f64> = g.iter().map(|v| sigma * v).collect();
        for (&(r, c), &v) in jp.iter().zip(&jv) {
            out[c] += lambda[r] * v;
        }
        out
    };
    let (mut worst_j, mut worst_g, mut worst_h) = (0.0f64, 0.0f64, 0.0f64);
    let mut worst_at = (0, 0, 0.0, 0.0);
    for j in (0..n).step_by(7) {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += eps;
        xm[j] -= eps;
        let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
        nlp.constraints(&xp, &mut cp).unwrap();
        nlp.constraints(&xm, &mut cm).unwrap();
        for r in 0..m {
            let fd = (cp[r] - cm[r]) / (2.0 * eps);
            worst_j = worst_j.max((fd - jac[r * n + j]).abs() / (1.0 + fd.abs()));
        }
        let fd = (nlp.objective(&xp).unwrap() - nlp.objective(&xm).unwrap()) / (2.0 * eps);
        worst_g = worst_g.max((fd - grad[j]).abs() / (1.0 + fd.abs()));
        let (gp, gm) = (lag_grad(&mut nlp, &xp), lag_grad(&mut nlp, &xm));
        for i in 0..n {
            let fd = (gp[i] - gm[i]) / (2.0 * eps);
            let e = (fd - hes[i * n + j]).abs() / (1.0 + fd.abs());
            if e > worst_h {
                worst_h = e;
                worst_at = (i, j, fd, hes[i * n + j]);
            }
        }
    }
    assert!(worst_j < 1e-6, "Jacobian off by {worst_j:e}");
    assert!(worst_g < 1e-6, "gradient off by {worst_g:e}");
    let (i, j, fd, an) = worst_at;
    assert!(
        worst_h < 1e-5,
        "Hessian off by {worst_h:e} at {:?} x {:?}: finite differences {fd:e}, tape {an:e}",
        nlp.describe_variable(i),
        nlp.describe_variable(j)
    );
}
