//! The robust pipeline end to end (Section II-C): the three stages solve, the trajectory passes
//! the independent checker, and its ρ passes an independent check: at every knot, every CoM
//! push of magnitude 0.99 ρ in 360 directions is absorbed by *some* change of torques and
//! contact forces within the limits with the motion unchanged (one LP per direction, Clarabel,
//! contact Jacobians from the inverse dynamics), and the largest such radius is at least ρ.

#![allow(clippy::needless_range_loop)]

use std::path::PathBuf;
use sturdy_task::{load_task, metric::suf_problem, solve_task, verify, Outcome, ResolvedTask};

fn task(name: &str) -> ResolvedTask {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../tasks/{name}.ron"));
    load_task(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The LP check of a radius `rho` at knot `k` of the outcome's trajectory.
fn check_knot(
    task: &ResolvedTask,
    out: &Outcome,
    k: usize,
    rho: f64,
    directions: usize,
) -> sturdy_robust::RadiusCheck {
    let tr = &out.trajectory;
    let stance: Vec<bool> = (0..task.contacts.len())
        .map(|c| task.loaded(c, k))
        .collect();
    let knot = sturdy_robust::KnotState {
        q: &tr.q[k],
        u: &tr.u[k],
        lambda: &tr.lambda[k],
        stance: &stance,
    };
    sturdy_robust::check_radius(&suf_problem(task), &knot, rho, directions).unwrap()
}

/// Solves the robust task, checks the trajectory and its ρ at every knot; returns the outcome.
fn solve_and_check_rho(name: &str) -> (ResolvedTask, Outcome) {
    let task = task(name);
    let out = solve_task(&task).unwrap();
    for s in &out.stages {
        println!(
            "{name} [{}]: {} after {} iterations",
            s.name, s.status, s.iterations
        );
    }
    assert_eq!(out.stages.len(), 3, "{name}: three stages");
    for s in &out.stages {
        assert_eq!(s.status, sturdy_nlp::Status::Optimal, "{name} [{}]", s.name);
    }
    // Every check of `sturdy solve`: dynamics, defects, stance points still and in place,
    // swing clearance, limits, final equilibrium, roughness.
    let v = verify(&task, &out.trajectory);
    assert_eq!(
        v.failures(&sturdy_task::verify::LIMITS),
        vec![],
        "{name}: {v:?}"
    );
    let robust = out
        .trajectory
        .robust
        .as_ref()
        .expect("the robust variables");
    let metric = out
        .metric
        .as_ref()
        .and_then(|m| m.suf.as_ref())
        .expect("the exact metric");
    let tr = &out.trajectory;
    let mut worst_ratio = f64::INFINITY;
    for k in 0..tr.t.len() {
        let rho = robust.rho[k];
        let check = check_knot(&task, &out, k, rho, 360);
        // A ρ within the solvers' accuracy of 0 (the bound ρ >= 0 met from inside) is 0.
        assert!(
            check.absorbed || rho < 1e-5,
            "{name} knot {k}: a push of 0.99 ρ = {:.3} N is not absorbed in every direction: {check:?}",
            0.99 * rho
        );
        // The exact (unsmoothed) ρ never exceeds the true radius; the NLP's rows are relaxed
        // by the slack where it is negative, so its ρ may exceed the radius by that much.
        // Relative 1e-6, and 1e-5 N absolute: the cone program's and the LPs' accuracy where
        // both are zero (a knot on one contact).
        let tol = 1e-6 * check.radius + 1e-5;
        assert!(
            rho <= check.radius + robust.slack[k].abs() + tol,
            "{name} knot {k}: ρ {rho} > radius {} (slack {})",
            check.radius,
            robust.slack[k]
        );
        assert!(
            metric[k].rho <= check.radius + tol,
            "{name} knot {k}: exact ρ {} > radius {}",
            metric[k].rho,
            check.radius
        );
        if check.radius > 0.0 {
            worst_ratio = worst_ratio.min(rho / check.radius);
        }
    }
    println!(
        "{name}: mean ρ {:.2} N (NLP), {:.2} N (exact); smallest ρ / radius {:.3}",
        mean(&robust.rho),
        mean(&metric.iter().map(|m| m.rho).collect::<Vec<_>>()),
        worst_ratio
    );
    (task, out)
}

/// The robust task's trajectory passes the LP check of ρ at every knot, and its mean exact ρ
/// is at least `factor` times the non-robust trajectory's (with the task file's weights).
fn robust_beats_non_robust(name: &str, factor: f64) {
    let (_task, out) = solve_and_check_rho(name);
    // Stage 2 measured the non-robust trajectory (its objective is −mean ρ).
    let non_robust = -out.stages[1].objective;
    let robust = mean(&out.metric.unwrap().value);
    println!("{name}: mean exact ρ {robust:.2} N against {non_robust:.2} N non-robust");
    assert!(
        robust >= factor * non_robust,
        "{name}: robust mean ρ {robust} vs non-robust {non_robust}: less than {factor} times"
    );
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn robust_standing_has_a_checked_rho_above_the_non_robust_one() {
    robust_beats_non_robust("stand_shift_robust", 3.0);
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn a_replan_after_a_push_keeps_the_first_knot_and_balances_the_push() {
    use sturdy_task::disturb::{reject, Push, PushDuration, Strategy};
    let task = task("stand_shift");
    let reference = solve_task(&task).unwrap().trajectory;
    let k0 = 25;
    let kappa = [-40.0, 10.0];
    let push = Push {
        knot: k0,
        force: kappa.to_vec(),
        duration: PushDuration::Knot,
        reaction: Default::default(),
    };
    let replanned = reject(&task, &reference, &push, Strategy::NonRobust).unwrap();
    assert!(
        replanned.rejection.rejected(),
        "{:?}",
        replanned.outcome.status
    );
    let tr = &replanned.outcome.trajectory;
    // Eq 37c, 37g: the state and torques at the instance of disturbance are the planned ones.
    for (a, b) in [
        (&tr.q[0], &reference.q[k0]),
        (&tr.v[0], &reference.v[k0]),
        (&tr.u[0], &reference.u[k0]),
    ] {
        for (x, y) in a.iter().zip(b.iter()) {
            assert!((x - y).abs() < 1e-9, "{x} vs {y}");
        }
    }
    // The push is in the dynamics of the first knot and nowhere else: there the contact
    // dynamics residual (f64 RNEA, without the push) equals J_comᵀ κ, later it vanishes.
    let model = &task.model;
    let mut data = sturdy_dynamics::Data::<f64>::new(model);
    let residual = |k: usize, data: &mut sturdy_dynamics::Data<f64>| {
        sturdy_contact::contact_dynamics_residual(
            model,
            data,
            &task.contacts,
            &tr.q[k],
            &tr.v[k],
            &tr.a[k],
            &tr.u[k],
            &tr.lambda[k],
        )
    };
    let r0 = residual(0, &mut data);
    let mut j = vec![0.0; 3 * model.nv];
    sturdy_dynamics::com_jacobian(model, &mut data, &tr.q[0], &mut j);
    for c in 0..model.nv {
        let expected = j[c] * kappa[0] + j[2 * model.nv + c] * kappa[1];
        assert!(
            (r0[c] - expected).abs() < 1e-6,
            "dof {c}: {} vs {expected}",
            r0[c]
        );
    }
    let r1 = residual(1, &mut data);
    assert!(r1.iter().all(|x| x.abs() < 1e-6), "{r1:?}");
}

/// A re-plan stopped by its iteration limit is not taken for a failure to handle the push when
/// a verified motion exists: the feasibility re-solve from its last iterate (Table I's second
/// chance) converges, and its re-plan passes the f64 verifier with the push included.
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn a_failed_replan_gets_a_feasibility_resolve_that_finds_the_verified_motion() {
    use sturdy_task::disturb::{feasibility_replan, reject, Push, PushDuration, Strategy};
    let task = task("stand_shift");
    let reference = solve_task(&task).unwrap().trajectory;
    let push = Push {
        knot: 25,
        force: vec![-300.0, 25.0],
        duration: PushDuration::Knot,
        reaction: Default::default(),
    };
    // The same re-plan with an iteration limit of 3: it stops far from converged.
    let mut capped = task.clone();
    capped.task.solver.max_iter = 3;
    let failed = reject(&capped, &reference, &push, Strategy::NonRobust).unwrap();
    assert_eq!(
        failed.rejection.stage.status,
        sturdy_nlp::Status::MaxIterations
    );
    let v = verify(&failed.task, &failed.outcome.trajectory);
    assert!(
        v.dynamics > 1e-6,
        "the capped re-plan is already feasible: {v:?}"
    );
    let (check, trajectory) =
        feasibility_replan(&task, &reference, &push, &failed.outcome.trajectory).unwrap();
    println!("feasibility re-solve: {check:?}");
    assert!(check.verified, "{check:?}");
    // Independently of the flag: the re-solve's motion, checked here with the push.
    let sub =
        sturdy_task::disturb::replan_task(&task, &reference, &push, Strategy::NonRobust).unwrap();
    let v = verify(&sub, &trajectory);
    assert!(
        v.holds(
            sturdy_task::disturb::VERIFIED_TOLERANCE,
            sturdy_task::disturb::VERIFIED_TOLERANCE
        ),
        "{v:?}"
    );
}

/// A bisection step whose feasibility re-solve, started from another push's motion, ends
/// undecided (neither verified nor `LocallyInfeasible`: here the iteration limit, capped at
/// 25 for every solve of the bisection) gets a second re-solve from the failed re-plan's own
/// last iterate; and only a `LocallyInfeasible` last re-solve makes a boundary a verdict.
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn an_undecided_feasibility_resolve_is_retried_from_the_failed_replan() {
    use sturdy_task::disturb::{largest_push, Push, PushDuration, Strategy};
    let task = task("stand_shift");
    let reference = solve_task(&task).unwrap().trajectory;
    let mut capped = task.clone();
    capped.task.solver.max_iter = 12;
    let found = largest_push(
        &capped,
        &reference,
        &Push {
            knot: 25,
            force: vec![-0.997, 0.081],
            duration: PushDuration::Knot,
            reaction: Default::default(),
        },
        Strategy::NonRobust,
        1000.0,
        0.1,
    )
    .unwrap();
    for s in &found.steps {
        println!(
            "{:.1} N: {} {}, re-solve {:?}, retry {:?}",
            s.magnitude, s.status, s.iterations, s.feasibility, s.retry
        );
    }
    let mut retried = 0;
    for (i, s) in found.steps.iter().enumerate() {
        let handled_before = found.steps[..i].iter().any(|e| e.handled);
        match (&s.feasibility, &s.retry) {
            (Some(first), Some(retry)) => {
                retried += 1;
                assert!(!first.verified && first.status != sturdy_nlp::Status::LocallyInfeasible);
                assert!(handled_before, "a retry needs another push's motion first");
                assert_eq!(s.handled, retry.verified);
            }
            (Some(first), None) => assert!(
                first.verified
                    || first.status == sturdy_nlp::Status::LocallyInfeasible
                    || !handled_before,
                "an undecided re-solve at {} N was not retried",
                s.magnitude
            ),
            (None, Some(_)) => panic!("a retry without a first re-solve"),
            (None, None) => {}
        }
    }
    assert!(retried > 0, "no step was retried: the test tests nothing");
    let boundary = found
        .steps
        .iter()
        .rev()
        .find(|s| !s.handled)
        .expect("a push that fails");
    let last = boundary.retry.as_ref().or(boundary.feasibility.as_ref());
    assert_eq!(
        found.failure_is_infeasibility,
        last.is_some_and(|f| f.status == sturdy_nlp::Status::LocallyInfeasible)
    );
}

/// The largest push as one NLP (its magnitude a variable, maximised; Table I's cross-check),
/// on the walk, held from knot 16 (single stance) on: from a handled push it ends `Optimal`
/// above its start, its re-plan passes the f64 verifier with the push included, and twice that
/// push is not handled.
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn the_largest_push_as_one_nlp_is_handled_and_bounds_the_handled_pushes() {
    use sturdy_task::disturb::{largest_push_nlp, reject, Push, PushDuration, Strategy};
    let task = task("walk_2m_5steps");
    let reference = solve_task(&task).unwrap().trajectory;
    let k0 = 16;
    // The reference's SUF direction there (docs/results.md, Table I).
    let norm = (0.97f64.powi(2) + 0.26f64.powi(2)).sqrt();
    let direction = [-0.97 / norm, 0.26 / norm];
    let push = |magnitude: f64| Push {
        knot: k0,
        force: direction.iter().map(|d| d * magnitude).collect(),
        duration: PushDuration::Held,
        reaction: Default::default(),
    };
    let start = 300.0;
    let handled = reject(&task, &reference, &push(start), Strategy::NonRobust).unwrap();
    assert!(handled.rejection.rejected(), "{:?}", handled.outcome.status);
    let nlp = largest_push_nlp(&task, &reference, &handled).unwrap();
    println!(
        "largest push as one NLP: {} after {} iterations, {} N",
        nlp.status, nlp.iterations, nlp.magnitude
    );
    assert_eq!(nlp.status, sturdy_nlp::Status::Optimal);
    assert!(nlp.magnitude > start, "{} N", nlp.magnitude);
    let (sub, trajectory) = nlp.replan.as_ref().unwrap();
    let v = verify(sub, trajectory);
    assert!(
        v.dynamics < 1e-6
            && v.defect < 1e-6
            && v.stance_height < 1e-6
            && v.stance_drift < 1e-6
            && v.friction < 1e-6
            && v.torque < 1e-6
            && v.conditions < 1e-6,
        "{v:?}"
    );
    let beyond = reject(
        &task,
        &reference,
        &push(2.0 * nlp.magnitude),
        Strategy::NonRobust,
    )
    .unwrap();
    assert!(!beyond.rejection.rejected(), "{:?}", beyond.outcome.status);
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn robust_walking_has_a_checked_rho_above_the_non_robust_one() {
    robust_beats_non_robust("walk_2m_5steps_robust", 2.0);
}

/// In the double-stance phases of the walk with 30 % double stance the robust trajectory's
/// mean exact ρ is at least twice the non-robust one's (the task file without the robustness
/// term, measured with the same metric).
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn robust_double_stance_has_twice_the_non_robust_rho() {
    let (task, out) = solve_and_check_rho("walk_1p5m_ds30_robust");
    let plain = solve_task(&self::task("walk_1p5m_ds30")).unwrap();
    assert_eq!(plain.status, sturdy_nlp::Status::Optimal);
    let before = sturdy_task::metric::suf_radii(&task, &plain.trajectory).unwrap();
    let after = out.metric.as_ref().and_then(|m| m.suf.as_ref()).unwrap();
    let foot = |k: usize, side: &str| {
        (0..task.contacts.len())
            .any(|c| task.contacts[c].name.starts_with(side) && task.schedule.in_stance(c, k))
    };
    let double: Vec<usize> = (0..task.times.len())
        .filter(|&k| foot(k, "l_") && foot(k, "r_"))
        .collect();
    assert!(double.len() > 20, "{} double-stance knots", double.len());
    let mean_over = |m: &[sturdy_robust::KnotRobustness]| {
        double.iter().map(|&k| m[k].rho).sum::<f64>() / double.len() as f64
    };
    let (robust, non_robust) = (mean_over(after), mean_over(&before));
    println!("double stance: mean exact ρ {robust:.2} N against {non_robust:.2} N non-robust");
    assert!(robust >= 2.0 * non_robust, "{robust} vs {non_robust}");
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn the_3d_biped_solves_with_the_robustness_term() {
    let task = task("biped3d_weight_shift_robust");
    let out = solve_task(&task).unwrap();
    for s in &out.stages {
        println!(
            "[{}]: {} after {} iterations",
            s.name, s.status, s.iterations
        );
    }
    assert_eq!(out.stages.len(), 3);
    // Every stage to `Optimal` (the robust stage ended `Acceptable` before the final knot's
    // near-redundant rows went: docs/tasks.md, contact rows).
    for s in &out.stages {
        assert!(
            s.status == sturdy_nlp::Status::Optimal,
            "[{}]: {}",
            s.name,
            s.status
        );
    }
    let v = verify(&task, &out.trajectory);
    assert!(
        v.dynamics < 1e-6
            && v.defect < 1e-6
            && v.friction < 1e-6
            && v.stance_height < 1e-6
            && v.stance_drift < 1e-6,
        "{v:?}"
    );
    // κ has three components; the exact metric is checked by LPs over a Fibonacci sphere of
    // directions at every fifth knot.
    let metric = out.metric.as_ref().and_then(|m| m.suf.as_ref()).unwrap();
    let tr = &out.trajectory;
    for k in (0..tr.t.len()).step_by(5) {
        assert_eq!(metric[k].kbar.len(), task.contacts.len() * 3 * 3);
        let check = check_knot(&task, &out, k, metric[k].rho, 200);
        assert!(check.absorbed, "knot {k}: {check:?}");
        assert!(
            metric[k].rho > 10.0,
            "knot {k}: double stance absorbs some push"
        );
    }
}

/// The sweep's trade-off: more ρ costs more effort, each point is checked, and the w_ρ = 0
/// point is the non-robust trajectory (the same mean ρ as the pipeline's stage 2).
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn the_sweep_trades_effort_for_rho() {
    let task = task("stand_shift_robust");
    let sweep = sturdy_task::sweep::sweep_weights(&task, &[0.0, 20.0], &|_| {}).unwrap();
    let (plain, robust) = (&sweep.points[0], &sweep.points[1]);
    assert!(plain.passed && robust.passed);
    assert!((plain.mean_rho + sweep.shared[1].objective).abs() < 1e-9 * plain.mean_rho);
    assert!(
        robust.mean_rho >= 3.0 * plain.mean_rho,
        "{} vs {}",
        robust.mean_rho,
        plain.mean_rho
    );
    assert!(
        robust.effort > plain.effort,
        "{} vs {}",
        robust.effort,
        plain.effort
    );
}

/// What ρ promises, tested by re-plans: a push held from knot 25 to the end, in the SUF
/// direction there and just inside the smallest exact ρ of the knots it acts on, leaves the
/// robust standing reference's own motion feasible when the torques react at the push (the
/// SUF's premise), so that re-plan converges and passes the f64 verifier with the push in its
/// dynamics. With the push knot's torques as planned (Eq 37g) it fails: the robust optimum
/// rests the right knee on its limit, and the push's acceleration drives it in.
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn a_held_push_within_rho_is_handled_when_the_torques_react_at_the_push() {
    use sturdy_task::{
        disturb::{reject, Push, PushDuration, Reaction, Strategy},
        metric::suf_radii,
    };
    let task = task("stand_shift_robust");
    let reference = solve_task(&task).unwrap().trajectory;
    let metric = suf_radii(&task, &reference).unwrap();
    let k0 = 25;
    let direction = metric[k0].direction.clone().expect("a SUF direction");
    let smallest = metric[k0..]
        .iter()
        .map(|m| m.rho)
        .fold(f64::INFINITY, f64::min);
    assert!(smallest > 200.0, "smallest ρ from knot {k0}: {smallest} N");
    let push = |reaction| Push {
        knot: k0,
        force: direction.iter().map(|d| 0.95 * smallest * d).collect(),
        duration: PushDuration::Held,
        reaction,
    };
    let at_push = push(Reaction::AtPush);
    let handled = reject(&task, &reference, &at_push, Strategy::NonRobust).unwrap();
    println!(
        "{:.1} N held, torques react at the push: {} after {} iterations",
        0.95 * smallest,
        handled.rejection.stage.status,
        handled.rejection.stage.iterations
    );
    assert!(handled.rejection.rejected(), "{:?}", handled.outcome.status);
    let sub = sturdy_task::disturb::replan_task(&task, &reference, &at_push, Strategy::NonRobust)
        .unwrap();
    let v = verify(&sub, &handled.outcome.trajectory);
    assert!(v.failures(&sturdy_task::verify::LIMITS).is_empty(), "{v:?}");
    let next_knot = push(Reaction::NextKnot);
    let failed = reject(&task, &reference, &next_knot, Strategy::NonRobust).unwrap();
    println!(
        "torques as planned at the push: {} after {} iterations",
        failed.rejection.stage.status, failed.rejection.stage.iterations
    );
    assert!(!failed.rejection.rejected());
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn robust_solo12_holds_pushes_its_plain_stance_cannot() {
    // The plain stance puts its feet at the friction cones' edge; the robust one holds a push
    // of a fifth of Solo12's weight at every knot (the LP check of ρ included).
    let (task, out) = solve_and_check_rho("solo12_stand_shift_robust");
    let weight = task.model.total_mass() * 9.81;
    let non_robust = -out.stages[1].objective;
    let rho = out.metric.unwrap().value;
    let least = rho.iter().cloned().fold(f64::INFINITY, f64::min);
    println!("solo12: least exact ρ {least:.2} N, mean non-robust {non_robust:.3} N, weight {weight:.1} N");
    assert!(
        non_robust < 0.1 * weight && least > 0.2 * weight,
        "{least} vs {non_robust}"
    );
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn robust_trotting_holds_pushes_with_four_feet_down() {
    // ρ is 0 where only a diagonal pair stands (two points on a line cannot resist every
    // direction) and positive where all four do; the robust trot's mean is 6 times the plain
    // one's (5.8 against 0.9 N).
    robust_beats_non_robust("solo12_trot_robust", 5.0);
}
