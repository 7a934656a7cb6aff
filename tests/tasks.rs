//! End to end, per task file: it solves, and the independent checker (f64 RNEA, frame
//! placements and Jacobians, not the traced residual the NLP used) confirms the trajectory:
//! dynamics, collocation defects, stance points on the ground without slip, friction cones,
//! torque, joint and velocity limits, and the task's goal.

use std::path::PathBuf;
use sturdy_nlp::Status;
use sturdy_task::{load_task, solve_task, verify, ResolvedTask, Trajectory};

fn task(name: &str) -> ResolvedTask {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../tasks/{name}.ron"));
    load_task(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn q(task: &ResolvedTask, tr: &Trajectory, joint: &str, k: usize) -> f64 {
    let i = task.q_names.iter().position(|n| n == joint).unwrap();
    tr.q[k][i]
}

/// Solves to `Optimal` and checks everything the verifier measures; returns the trajectory.
fn solve_and_check(name: &str) -> (ResolvedTask, Trajectory) {
    let task = task(name);
    let out = solve_task(&task).unwrap();
    let stage = &out.stages[0];
    println!(
        "{name}: {} after {} iterations, objective {:.6e}",
        stage.status, stage.iterations, stage.objective
    );
    assert_eq!(out.status, Status::Optimal, "{name}");
    let v = verify(&task, &out.trajectory);
    println!("{name}: {v:?}");
    assert!(
        v.dynamics < 1e-6,
        "{name}: dynamics residual {:e}",
        v.dynamics
    );
    assert!(v.defect < 1e-6, "{name}: defect {:e}", v.defect);
    assert!(
        v.stance_height < 1e-6,
        "{name}: stance height {:e}",
        v.stance_height
    );
    assert!(
        v.stance_drift < 1e-6,
        "{name}: drift {:e} m",
        v.stance_drift
    );
    assert!(
        v.penetration < 1e-6,
        "{name}: penetration {:e}",
        v.penetration
    );
    assert!(v.friction < 1e-6, "{name}: friction {:e}", v.friction);
    assert!(v.force_sign < 1e-6, "{name}: force sign {:e}", v.force_sign);
    assert!(
        v.torque < 1e-6 && v.position < 1e-6 && v.velocity < 1e-6,
        "{name}: limits {v:?}"
    );
    assert!(v.conditions < 1e-6, "{name}: conditions {:e}", v.conditions);
    // What a robot needs beyond the thesis's rows: stance points that stand still, swing
    // points above the clearance away from lift-off and touch-down, a final rest that holds.
    assert!(
        v.stance_velocity < 1e-4,
        "{name}: stance speed {:e} m/s",
        v.stance_velocity
    );
    assert!(
        v.clearance < 1e-6,
        "{name}: clearance shortfall {:e}",
        v.clearance
    );
    assert!(
        v.equilibrium < 1e-6,
        "{name}: final |a| {:e}",
        v.equilibrium
    );
    assert!(
        v.roughness <= sturdy_task::verify::ROUGHNESS_LIMIT,
        "{name}: roughness {:.3} ({})",
        v.roughness,
        v.roughest
    );
    // And every check of `sturdy solve`, with its limits.
    assert_eq!(v.failures(&sturdy_task::verify::LIMITS), vec![], "{name}");
    (task, out.trajectory)
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn cartpole_swingup_reaches_upright() {
    let (task, tr) = solve_and_check("cartpole_swingup");
    let n = tr.t.len() - 1;
    assert!((q(&task, &tr, "cart", n) - 1.0).abs() < 1e-8);
    assert!(q(&task, &tr, "pole", n).abs() < 1e-8);
    // Force limit 20 N respected (the verifier checks it; the swing-up needs most of it).
    let peak = tr.u.iter().map(|u| u[0].abs()).fold(0.0, f64::max);
    assert!(peak <= 20.0 + 1e-6 && peak > 5.0, "peak force {peak}");
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn stand_shift_moves_the_upper_body_six_centimetres() {
    let (task, tr) = solve_and_check("stand_shift");
    let n = tr.t.len() - 1;
    let dx = q(&task, &tr, "base_x", n) - q(&task, &tr, "base_x", 0);
    assert!((dx - 0.06).abs() < 1e-6, "upper body moved {dx}");
    // Momentum balance over the whole motion, from rest to rest: the contact forces carry the
    // weight on average (the time mean of Σ λ_z equals m g).
    let weight = task.model.total_mass() * 9.81;
    let vertical: Vec<f64> = tr
        .lambda
        .iter()
        .map(|l| l.iter().skip(1).step_by(2).sum())
        .collect();
    let t = &tr.t;
    // The scheme's quadrature: each knot's force acts over the interval after it.
    let mean: f64 = (0..n).map(|k| (t[k + 1] - t[k]) * vertical[k]).sum::<f64>() / t[n];
    assert!((mean - weight).abs() < 1e-3 * weight, "{mean} vs {weight}");
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn walk_2m_5steps_covers_two_metres_in_five_steps() {
    let (task, tr) = solve_and_check("walk_2m_5steps");
    let n = tr.t.len() - 1;
    let dx = q(&task, &tr, "base_x", n) - q(&task, &tr, "base_x", 0);
    assert!((dx - 2.0).abs() < 1e-6, "covered {dx} m");
    // Five swings: count the stance phases of the heels beyond the first.
    let swings: usize = (0..task.contacts.len())
        .filter(|&c| task.contacts[c].name.ends_with("heel"))
        .map(|c| task.schedule.phases(c).len() - 1)
        .sum();
    assert_eq!(swings, 5);
    // The feet really moved: each foot's heel ends far ahead of where it started.
    let mut data = sturdy_dynamics::Data::<f64>::new(&task.model);
    for c in 0..task.contacts.len() {
        let p0 = sturdy_contact::contact_positions(
            &task.model,
            &mut data,
            &task.contacts[c..c + 1],
            &tr.q[0],
        )[0];
        let p1 = sturdy_contact::contact_positions(
            &task.model,
            &mut data,
            &task.contacts[c..c + 1],
            &tr.q[n],
        )[0];
        assert!(
            p1.x() - p0.x() > 1.0,
            "{} moved {}",
            task.contacts[c].name,
            p1.x() - p0.x()
        );
    }
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn sturdy_solve_writes_results_and_plots() {
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("solve_stand");
    let _ = std::fs::remove_dir_all(&out);
    let task = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/stand_shift.ron");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_sturdy"))
        .args([
            "solve",
            task.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        stdout.contains("results in") && stdout.contains("snapshots.svg"),
        "{stdout}"
    );
    for file in [
        "joint_angles.svg",
        "torques.svg",
        "contact_forces.svg",
        "snapshots.svg",
    ] {
        let svg = std::fs::read_to_string(out.join(file)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{file}"
        );
        assert!(
            svg.contains("<polyline") || svg.contains("<path"),
            "{file} draws nothing"
        );
    }
    // The CSV has one row a knot and the named columns.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t,q.base_x,q.base_z") && header.contains("lambda.r_toe.z"));
    assert_eq!(csv.lines().count(), 52);
    // result.json names the robot, its hash, and per-knot stance flags.
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("result.json")).unwrap()).unwrap();
    assert_eq!(r["robot"]["hash"].as_str().unwrap().len(), 16);
    assert_eq!(r["stance"]["l_heel"].as_array().unwrap().len(), 51);
    assert_eq!(r["task"]["solver"]["tol"], 1e-8);
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn walk_1p5m_ds30_walks_with_long_double_stance() {
    let (task, tr) = solve_and_check("walk_1p5m_ds30");
    let n = tr.t.len() - 1;
    let dx = q(&task, &tr, "base_x", n) - q(&task, &tr, "base_x", 0);
    assert!((dx - 1.5).abs() < 1e-6, "covered {dx} m");
    // Between the first toe-off and the last heel strike, the time with both feet down is
    // 30 % of the walking time (to the knot spacing).
    let foot = |c: usize, k: usize| task.schedule.in_stance(c, k);
    let names: Vec<&str> = task.contacts.iter().map(|c| c.name.as_str()).collect();
    let idx = |s: &str| names.iter().position(|&n| n == s).unwrap();
    let (lh, lt, rh, rt) = (idx("l_heel"), idx("l_toe"), idx("r_heel"), idx("r_toe"));
    let left = |k| foot(lh, k) || foot(lt, k);
    let right = |k| foot(rh, k) || foot(rt, k);
    let first = (0..=n).find(|&k| !right(k)).unwrap();
    let last = (0..=n).rev().find(|&k| !(left(k) && right(k))).unwrap();
    let both = (first..=last).filter(|&k| left(k) && right(k)).count() as f64;
    let fraction = both / (last - first + 1) as f64;
    assert!(
        (fraction - 0.3).abs() < 0.06,
        "double stance {fraction:.3} of the walk"
    );
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn biped3d_shifts_its_weight_sideways() {
    let (task, tr) = solve_and_check("biped3d_weight_shift");
    assert_eq!(task.force_dim(), 3);
    assert_eq!(task.model.nq, task.model.nv + 1, "a free-flyer base");
    unit_quaternions(&task, &tr);
    let n = tr.t.len() - 1;
    let dy = q(&task, &tr, "root_joint_y", n) - q(&task, &tr, "root_joint_y", 0);
    assert!((dy - 0.05).abs() < 1e-6, "torso moved {dy} sideways");
    // The left foot ends up carrying more of the weight than the right.
    let load = |prefix: &str, k: usize| -> f64 {
        task.contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| c.name.starts_with(prefix))
            .map(|(c, _)| tr.lambda[k][3 * c + 2])
            .sum()
    };
    assert!(
        load("l_", n) > load("r_", n),
        "left {} right {}",
        load("l_", n),
        load("r_", n)
    );
}

/// The free-flyer bases (position and unit quaternion, the q defect on SE(3)): each quaternion
/// of unit norm at every knot, and the base's motion as Pinocchio integrates it (the defect's
/// own oracle is in sturdy-model).
fn unit_quaternions(task: &ResolvedTask, tr: &Trajectory) {
    let i = task
        .q_names
        .iter()
        .position(|n| n == "root_joint_qx")
        .unwrap();
    for (k, q) in tr.q.iter().enumerate() {
        let norm: f64 = q[i..i + 4].iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm - 1.0).abs() < 1e-9, "knot {k}: |quat| = {norm}");
    }
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn solo12_shifts_its_level_trunk_sideways_on_a_quaternion_base() {
    let (task, tr) = solve_and_check("solo12_stand_shift");
    unit_quaternions(&task, &tr);
    let n = tr.t.len() - 1;
    let dy = q(&task, &tr, "root_joint_y", n) - q(&task, &tr, "root_joint_y", 0);
    assert!((dy - 0.03).abs() < 1e-6, "trunk moved {dy} sideways");
    for k in [0, n] {
        assert!(
            (q(&task, &tr, "root_joint_qw", k) - 1.0).abs() < 1e-9,
            "level at knot {k}"
        );
    }
    // Within Solo12's 2.7 N m, and every foot carries weight.
    assert!(tr.u.iter().flatten().all(|u| u.abs() <= 2.7 + 1e-6));
    for c in 0..4 {
        assert!(
            tr.lambda.iter().all(|l| l[3 * c + 2] > 0.5),
            "foot {c} lifts"
        );
    }
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn solo12_trots_ten_centimetres_on_diagonal_pairs() {
    let (task, tr) = solve_and_check("solo12_trot");
    unit_quaternions(&task, &tr);
    let n = tr.t.len() - 1;
    let dx = q(&task, &tr, "root_joint_x", n) - q(&task, &tr, "root_joint_x", 0);
    assert!((dx - 0.1).abs() < 1e-6, "trunk moved {dx}");
    let mut data = sturdy_dynamics::Data::<f64>::new(&task.model);
    let mut feet = |k: usize| {
        sturdy_contact::contact_positions(&task.model, &mut data, &task.contacts, &tr.q[k])
    };
    let index = |name: &str| task.contacts.iter().position(|c| c.name == name).unwrap();
    // Mid-swing of each pair (knots 16 and 33): its feet in the air by the clearance, the
    // other pair's on the ground carrying the robot.
    for (k, up, down) in [
        (16, ["fr", "hl"], ["fl", "hr"]),
        (33, ["fl", "hr"], ["fr", "hl"]),
    ] {
        let p = feet(k);
        for c in up.map(index) {
            assert!(
                p[c].z() >= 0.02 - 1e-6,
                "knot {k}: foot {c} at {}",
                p[c].z()
            );
            assert!(tr.lambda[k][3 * c..3 * c + 3].iter().all(|&x| x == 0.0));
        }
        for c in down.map(index) {
            assert!(tr.lambda[k][3 * c + 2] > 1.0, "knot {k}: foot {c} unloaded");
        }
    }
    // Every foot stepped forward.
    let (first, last) = (feet(0), feet(n));
    for c in 0..4 {
        let step = last[c].x() - first[c].x();
        assert!(step > 0.05, "foot {c} stepped {step}");
    }
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn cartpole_swingup_with_forward_dynamics_and_the_second_order_scheme() {
    // The same task in the thesis's formulation (a = ABA(q, v, u)) and with Appendix B's
    // second-order trapezoidal positions; the verifier checks each scheme's own defect.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/cartpole_swingup.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    for (dynamics, scheme) in [
        (
            sturdy_task::schema::DynamicsForm::Forward,
            sturdy_task::schema::Scheme::Trapezoidal,
        ),
        (
            sturdy_task::schema::DynamicsForm::Inverse,
            sturdy_task::schema::Scheme::SecondOrderTrapezoidal,
        ),
        (
            sturdy_task::schema::DynamicsForm::Forward,
            sturdy_task::schema::Scheme::SecondOrderTrapezoidal,
        ),
    ] {
        let mut t = sturdy_task::task::parse_task(&text, &path).unwrap();
        t.dynamics = dynamics;
        t.scheme = scheme;
        let task = sturdy_task::task::resolve(t, &path).unwrap();
        let out = solve_task(&task).unwrap();
        assert_eq!(out.status, Status::Optimal, "{dynamics:?} {scheme:?}");
        assert_eq!(
            out.trajectory.midpoints.is_some(),
            scheme == sturdy_task::schema::Scheme::HermiteSimpson
        );
        let v = verify(&task, &out.trajectory);
        assert!(
            v.dynamics < 1e-6 && v.defect < 1e-6 && v.torque < 1e-6 && v.conditions < 1e-6,
            "{dynamics:?} {scheme:?}: {v:?}"
        );
    }
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn per_phase_time_steps() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/cartpole_swingup.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut t = sturdy_task::task::parse_task(&text, &path).unwrap();
    // Coarse for the first second, fine for the second: 40 + 60 intervals = 101 knots.
    t.time_steps = Some(vec![
        sturdy_task::schema::TimePhase {
            duration: 1.0,
            intervals: 40,
        },
        sturdy_task::schema::TimePhase {
            duration: 1.0,
            intervals: 60,
        },
    ]);
    let task = sturdy_task::task::resolve(t.clone(), &path).unwrap();
    assert!((task.h(0) - 0.025).abs() < 1e-12 && (task.h(99) - 1.0 / 60.0).abs() < 1e-12);
    let out = solve_task(&task).unwrap();
    assert_eq!(out.status, Status::Optimal);
    let v = verify(&task, &out.trajectory);
    assert!(
        v.dynamics < 1e-6 && v.defect < 1e-6 && v.conditions < 1e-6,
        "{v:?}"
    );
    // Phases that do not add up are an error naming the field.
    t.time_steps = Some(vec![sturdy_task::schema::TimePhase {
        duration: 2.0,
        intervals: 99,
    }]);
    let err = sturdy_task::task::resolve(t, &path)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("time_steps") && err.contains("100 knots"),
        "{err}"
    );
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn stand_shift_with_hermite_simpson_holds_the_feet_at_the_midpoints_too() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/stand_shift.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut t = sturdy_task::task::parse_task(&text, &path).unwrap();
    t.scheme = sturdy_task::schema::Scheme::HermiteSimpson;
    let task = sturdy_task::task::resolve(t, &path).unwrap();
    let out = solve_task(&task).unwrap();
    assert!(out.converged(), "{:?}", out.status);
    // The verifier checks the midpoints as well: dynamics, Simpson and Hermite defects, and
    // the stance points against their place at the interval's first knot.
    let v = verify(&task, &out.trajectory);
    assert!(
        v.dynamics < 1e-6 && v.defect < 1e-6 && v.stance_drift < 1e-6 && v.stance_height < 1e-6,
        "{v:?}"
    );
    assert!(
        v.friction < 1e-6 && v.force_sign < 1e-6 && v.torque < 1e-6 && v.conditions < 1e-6,
        "{v:?}"
    );
    let m = out.trajectory.midpoints.as_ref().unwrap();
    assert_eq!(m.q.len(), 50);
    let n = out.trajectory.t.len() - 1;
    let dx = q(&task, &out.trajectory, "base_x", n) - q(&task, &out.trajectory, "base_x", 0);
    assert!((dx - 0.06).abs() < 1e-6);
}

/// The transcription's evaluations split in two halves on two threads (the middle set split
/// between its knots) give the one-thread values, to the bit: constraints, Jacobian and
/// Hessian, at a point off the initial guess, with multipliers, on the walk and the 3D task.
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn parallel_evaluation_gives_the_sequential_values_bit_for_bit() {
    use sturdy_nlp::Problem;
    for name in ["walk_2m_5steps", "biped3d_weight_shift"] {
        let (mut nlp, _, _) = sturdy_task::pipeline::build(&task(name)).unwrap();
        let (n, m) = (nlp.num_variables(), nlp.num_constraints());
        let mut x = vec![0.0; n];
        nlp.initial_point(&mut x);
        for (i, v) in x.iter_mut().enumerate() {
            *v += 0.01 * (i as f64 * 0.37).sin();
        }
        let lambda: Vec<f64> = (0..m).map(|i| (i as f64 * 0.71).cos()).collect();
        let (jac_nnz, hess_nnz) = (nlp.jacobian_pattern().len(), nlp.hessian_pattern().len());
        let mut evaluate = |parallel: bool| {
            nlp.set_parallel_evaluation(parallel);
            let (mut g, mut j, mut h) = (vec![0.0; m], vec![0.0; jac_nnz], vec![0.0; hess_nnz]);
            nlp.constraints(&x, &mut g).unwrap();
            nlp.jacobian_values(&x, &mut j).unwrap();
            nlp.hessian_values(&x, 0.8, &lambda, &mut h).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            (nlp.parallel_evaluation(), bits(&g), bits(&j), bits(&h))
        };
        let (split, g, j, h) = evaluate(true);
        let (whole, g1, j1, h1) = evaluate(false);
        assert!(split && !whole, "{name}: the evaluations did not split");
        assert!(g == g1, "{name}: constraint values differ");
        assert!(j == j1, "{name}: Jacobian values differ");
        assert!(h == h1, "{name}: Hessian values differ");
    }
}

/// The inertia correction's δ_w = 0 trial, left out where a curvature search proves it fails
/// (`delta_w_second_trial_first`, docs/solver.md), changes how many matrices are factored,
/// not the steps: the cart-pole swing-up (negative curvature in its first iterations) gives
/// the same trajectory to the bit with and without it, with fewer factorisations.
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn leaving_out_the_failing_delta_w_zero_trial_keeps_every_step() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/cartpole_swingup.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let solve = |second_trial_first: bool| {
        let mut t = sturdy_task::task::parse_task(&text, &path).unwrap();
        t.solver.delta_w_second_trial_first = second_trial_first;
        let task = sturdy_task::task::resolve(t, &path).unwrap();
        solve_task(&task).unwrap()
    };
    let (with, without) = (solve(true), solve(false));
    assert_eq!(with.status, Status::Optimal);
    assert_eq!(with.stages[0].iterations, without.stages[0].iterations);
    let bits = |tr: &Trajectory| -> Vec<u64> {
        [&tr.q, &tr.v, &tr.a, &tr.u, &tr.lambda]
            .iter()
            .flat_map(|rows| rows.iter().flatten().map(|x| x.to_bits()))
            .collect()
    };
    assert_eq!(bits(&with.trajectory), bits(&without.trajectory));
    let (fewer, more) = (
        with.stages[0].factorizations,
        without.stages[0].factorizations,
    );
    println!("factorisations: {fewer} with the second trial first, {more} without");
    assert!(fewer < more, "{fewer} factorisations against {more}");
}

/// A converged solve whose trajectory fails the independent check is not a success: the
/// result's status says `CheckFailed` and names the failed items (the CLI then exits with 2).
#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn a_trajectory_that_fails_the_check_is_reported_as_failed() {
    let task = task("stand_shift");
    let mut out = solve_task(&task).unwrap();
    assert_eq!(out.status, Status::Optimal);
    let good = sturdy_task::ResultFile::new(&task, &out);
    assert_eq!(good.status, "Optimal");
    assert!(good.check.passed(), "{}", good.check.failed_summary());
    // Lift the whole robot 1 mm at one knot: the feet leave the ground, the defects break.
    let z = task.q_names.iter().position(|n| n == "base_z").unwrap();
    out.trajectory.q[20][z] += 1e-3;
    let bad = sturdy_task::ResultFile::new(&task, &out);
    assert_eq!(bad.status, "CheckFailed");
    let failed: Vec<&str> = bad.check.failed.iter().map(|f| f.check.as_str()).collect();
    for item in ["defect", "stance_height"] {
        assert!(failed.contains(&item), "{item} not in {failed:?}");
    }
    let height = bad
        .check
        .failed
        .iter()
        .find(|f| f.check == "stance_height")
        .unwrap();
    assert!(
        (height.value - 1e-3).abs() < 1e-4 && height.limit == 1e-6,
        "{height:?}"
    );
}

/// A shipped task with `points` added (the text before `guess:`), resolved beside the shipped
/// files.
fn with_points(name: &str, points: &str) -> ResolvedTask {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../../tasks/{name}.ron"));
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = text.replacen(
        "    guess:",
        &format!("    points: [{points}],\n    guess:"),
        1,
    );
    assert_ne!(edited, text);
    let task = sturdy_task::task::parse_task(&edited, &path).unwrap_or_else(|e| panic!("{e}"));
    sturdy_task::task::resolve(task, &path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn task_space_conditions_hold_where_the_task_puts_them() {
    // Standing: the CoM 5 cm forward at the end, the upper body within 0.05 rad of upright.
    let task = with_points(
        "stand_shift",
        r#"(point: Com, quantity: Position, axis: X, at: End, condition: Relative(0.05)),
           (point: Frame("upper_body"), quantity: Tilt, at: All, condition: Range(0.0, 0.05))"#,
    );
    let out = solve_task(&task).unwrap();
    assert_eq!(out.status, Status::Optimal);
    let tr = &out.trajectory;
    let v = verify(&task, tr);
    assert!(v.conditions < 1e-6 && v.dynamics < 1e-6, "{v:?}");
    // The figures anew, from the dynamics crate.
    let model = &task.model;
    let mut data = sturdy_dynamics::Data::<f64>::new(model);
    let n = tr.t.len() - 1;
    let com = |k: usize, data: &mut sturdy_dynamics::Data<f64>| {
        sturdy_dynamics::center_of_mass(model, data, &tr.q[k]).0[0]
    };
    let shift = com(n, &mut data) - com(0, &mut data);
    assert!((shift - 0.05).abs() < 1e-6, "CoM moved {shift}");
    let body = model.frame_index("upper_body").unwrap();
    for q in &tr.q {
        sturdy_dynamics::frames_forward_kinematics(model, &mut data, q);
        let up = sturdy_dynamics::frame_placement(model, &data, body).rot.0[2][2];
        assert!(up >= 0.05f64.cos() - 1e-6, "tilt {}", up.acos());
    }
    // Walking: the swinging toe 5 cm up at mid-swing, which the plain walk does not reach.
    let task = with_points(
        "walk_2m_5steps",
        r#"(point: Frame("r_toe"), quantity: Position, axis: Z, at: Time(0.47), condition: Range(0.05, inf))"#,
    );
    let k = task.points[0].knots[0];
    let out = solve_task(&task).unwrap();
    assert_eq!(out.status, Status::Optimal);
    let v = verify(&task, &out.trajectory);
    assert!(v.conditions < 1e-6 && v.stance_drift < 1e-6, "{v:?}");
    let toe = model_point_height(&task, &out.trajectory.q[k], "r_toe");
    assert!(toe >= 0.05 - 1e-6, "toe {toe} m up at knot {k}");
    let (_, plain) = solve_and_check("walk_2m_5steps");
    assert!(model_point_height(&task, &plain.q[k], "r_toe") < 0.05);
}

/// The height of a frame's origin at `q`.
fn model_point_height(task: &ResolvedTask, q: &[f64], frame: &str) -> f64 {
    let model = &task.model;
    let mut data = sturdy_dynamics::Data::<f64>::new(model);
    sturdy_dynamics::frames_forward_kinematics(model, &mut data, q);
    let f = model.frame_index(frame).unwrap();
    sturdy_dynamics::frame_placement(model, &data, f).trans.0[2]
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn a_periodic_sway_ends_as_it_started_with_the_legs_swapped() {
    // Standing, not at rest at either end, the CoM 3 cm forward at mid-cycle: the last state
    // is the first with left and right swapped. With both feet held, that puts them side by
    // side (each leg ends where the other began).
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/stand_shift.ron");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("initial: (at_rest: true,", "initial: (at_rest: false,")
        .replace(
            r#"final: (at_rest: true, joints: {"base_x": Relative(0.06)}),"#,
            "points: [(point: Com, quantity: Position, axis: X, at: Time(0.5), condition: Relative(0.03))],",
        )
        .replacen(
            "    guess:",
            "    periodic: (swap: LeftRight),\n    guess:",
            1,
        );
    let task = sturdy_task::task::parse_task(&text, &path).unwrap();
    let task = sturdy_task::task::resolve(task, &path).unwrap_or_else(|e| panic!("{e}"));
    let out = solve_task(&task).unwrap();
    assert_eq!(out.status, Status::Optimal);
    let tr = &out.trajectory;
    let v = verify(&task, tr);
    assert!(
        v.conditions < 1e-6 && v.dynamics < 1e-6 && v.stance_drift < 1e-6,
        "{v:?}"
    );
    let n = tr.t.len() - 1;
    let vi = |name: &str| task.v_names.iter().position(|m| m == name).unwrap();
    for (a, b) in [
        ("l_hip", "r_hip"),
        ("l_knee", "r_knee"),
        ("l_ankle", "r_ankle"),
    ] {
        for (x, y) in [(a, b), (b, a)] {
            let (end, start) = (q(&task, tr, x, n), q(&task, tr, y, 0));
            assert!(
                (end - start).abs() < 1e-6,
                "{x} at the end {end}, {y} at the start {start}"
            );
            assert!((tr.v[n][vi(x)] - tr.v[0][vi(y)]).abs() < 1e-6);
        }
    }
    for name in ["base_x", "base_z", "base_pitch"] {
        assert!(
            (q(&task, tr, name, n) - q(&task, tr, name, 0)).abs() < 1e-6,
            "{name}"
        );
    }
    let x = |name: &str| frame_x(&task, &tr.q[0], name);
    assert!(
        (x("l_heel") - x("r_heel")).abs() < 1e-6,
        "the heels side by side"
    );
    // It does sway: not a standstill.
    assert!(tr.v.iter().any(|v| v[vi("base_x")].abs() > 0.01));
}

/// The x of a frame's origin at `q`.
fn frame_x(task: &ResolvedTask, q: &[f64], frame: &str) -> f64 {
    let model = &task.model;
    let mut data = sturdy_dynamics::Data::<f64>::new(model);
    sturdy_dynamics::frames_forward_kinematics(model, &mut data, q);
    let f = model.frame_index(frame).unwrap();
    sturdy_dynamics::frame_placement(model, &data, f).trans.0[0]
}

/// Left/right: the index in `names` of each name's partner (itself without one).
fn swapped(names: &[String]) -> Vec<usize> {
    names
        .iter()
        .map(|n| {
            let other = if let Some(rest) = n.strip_prefix("l_") {
                format!("r_{rest}")
            } else if let Some(rest) = n.strip_prefix("r_") {
                format!("l_{rest}")
            } else {
                n.clone()
            };
            names
                .iter()
                .position(|m| *m == other)
                .unwrap_or_else(|| panic!("{other}"))
        })
        .collect()
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn the_periodic_step_repeated_is_a_walk_that_passes_the_checker() {
    let (step, tr) = solve_and_check("walk_step_periodic");
    let n = tr.t.len() - 1;
    // The first state again at the last, swapped and 0.4 m on, to the solver's tolerance.
    let (pq, pv) = (swapped(&step.q_names), swapped(&step.v_names));
    let x = step.q_names.iter().position(|m| m == "base_x").unwrap();
    for i in 0..step.model.nq {
        let shift = if i == x { 0.4 } else { 0.0 };
        assert!(
            (tr.q[n][i] - tr.q[0][pq[i]] - shift).abs() < 1e-8,
            "{}",
            step.q_names[i]
        );
        assert!(
            (tr.v[n][i] - tr.v[0][pv[i]]).abs() < 1e-8,
            "{}",
            step.v_names[i]
        );
    }
    // Two steps: the second the first relabelled and moved on (its first knot replaces the
    // first step's last), checked as one walk with the two steps' contact schedule.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/walk_step_periodic.ron");
    let text = std::fs::read_to_string(&path).unwrap();
    let schedule = r#"Explicit({
        "r_toe": [(start: 0.0, end: 0.0), (start: 0.399, end: 0.84)],
        "r_heel": [(start: 0.336, end: 0.63)],
        "l_heel": [(start: 0.0, end: 0.21), (start: 0.756, end: 0.84)],
        "l_toe": [(start: 0.0, end: 0.42), (start: 0.819, end: 0.84)],
    }),"#;
    let start = text.find("    schedule: Explicit").unwrap();
    let end = start + text[start..].find("    }),\n").unwrap() + "    }),\n".len();
    let two = format!(
        "{}    schedule: {schedule}\n{}",
        &text[..start],
        &text[end..]
    )
    .replace("duration: 0.42,", "duration: 0.84,")
    .replace("knots: 22,", "knots: 43,")
    .replace(
        "    periodic: (swap: LeftRight, shift: {\"base_x\": 0.4}),\n",
        "",
    );
    let walk = sturdy_task::task::parse_task(&two, &path).unwrap();
    let walk = sturdy_task::task::resolve(walk, &path).unwrap_or_else(|e| panic!("{e}"));
    let pu = swapped(&step.u_names);
    let dim = step.force_dim();
    let pc: Vec<usize> = swapped(
        &step
            .contacts
            .iter()
            .map(|c| c.name.clone())
            .collect::<Vec<_>>(),
    );
    let relabel = |x: &[f64], p: &[usize]| p.iter().map(|&j| x[j]).collect::<Vec<f64>>();
    let forces = |l: &[f64]| {
        (0..l.len())
            .map(|i| l[pc[i / dim] * dim + i % dim])
            .collect::<Vec<f64>>()
    };
    let mut both = tr.clone();
    both.t = walk.times.clone();
    for rows in [
        &mut both.q,
        &mut both.v,
        &mut both.a,
        &mut both.u,
        &mut both.lambda,
    ] {
        rows.truncate(n);
    }
    for k in 0..=n {
        let mut q = relabel(&tr.q[k], &pq);
        q[x] += 0.4;
        both.q.push(q);
        both.v.push(relabel(&tr.v[k], &pv));
        both.a.push(relabel(&tr.a[k], &pv));
        both.u.push(relabel(&tr.u[k], &pu));
        both.lambda.push(forces(&tr.lambda[k]));
    }
    // The stabilising correction μ of each interval of the second step: the first step's, its
    // components relabelled into the walk's order.
    let (mine, theirs) = (
        sturdy_task::formulation::correction_components(&step),
        sturdy_task::formulation::correction_components(&walk),
    );
    let mu = tr.correction.as_ref().expect("stabilised rows");
    let width = mu[0]
        .len()
        .max(theirs.iter().map(Vec::len).max().unwrap_or(0));
    let mut correction = vec![vec![0.0; width]; walk.times.len()];
    for k in 0..n {
        for (j, &(c, axis)) in mine[k].iter().enumerate() {
            correction[k][theirs[k].iter().position(|&p| p == (c, axis)).unwrap()] = mu[k][j];
            let at = theirs[n + k]
                .iter()
                .position(|&p| p == (pc[c], axis))
                .unwrap();
            correction[n + k][at] = mu[k][j];
        }
    }
    both.correction = Some(correction);
    both.columns.clear();
    let v = verify(&walk, &both);
    println!("two steps: {v:?}");
    assert!(v.failures(&sturdy_task::verify::LIMITS).is_empty(), "{v:?}");
    assert!((both.q[2 * n][x] - 0.8).abs() < 1e-8);
}

#[test]
#[ignore = "end to end: in the full suite (cargo test -- --include-ignored)"]
fn boundary_velocities_other_than_rest_are_met() {
    // Standing, from rest to a forward sway at 0.1 m/s at the end.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tasks/stand_shift.ron");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        r#"final: (at_rest: true, joints: {"base_x": Relative(0.06)}),"#,
        r#"final: (joints: {"base_x": Relative(0.06)}, velocities: {"base_x": Value(0.1)}),"#,
    );
    let task = sturdy_task::task::parse_task(&text, &path).unwrap();
    let task = sturdy_task::task::resolve(task, &path).unwrap_or_else(|e| panic!("{e}"));
    let out = solve_task(&task).unwrap();
    assert_eq!(out.status, Status::Optimal);
    let v = verify(&task, &out.trajectory);
    assert!(v.conditions < 1e-6 && v.dynamics < 1e-6, "{v:?}");
    let n = out.trajectory.t.len() - 1;
    let i = task.v_names.iter().position(|m| m == "base_x").unwrap();
    assert!((out.trajectory.v[n][i] - 0.1).abs() < 1e-9);
}
