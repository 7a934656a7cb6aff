//! The two terms through sturdy's public API: each reaches every NLP, result file and plot of
//! the pipeline, the sweep and a re-plan, and the numbers they report are checked against
//! independent evaluations.

use custom_terms::{com_heights, run, CaptureMargin, ComHeight};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use sturdy_task::{
    disturb::{Push, PushDuration, Strategy},
    formulation::{Build, Component, Solved},
    Outcome, ResolvedTask, Trajectory,
};

fn task_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tasks/stand_shift_robust.ron")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("custom-terms-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A component counted each time an NLP is built with it.
struct Counted<C>(C, Arc<AtomicUsize>);

impl<C: Component> Component for Counted<C> {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn declare(&self, b: &mut Build) {
        self.0.declare(b)
    }
    fn add(&self, b: &mut Build) {
        self.1.fetch_add(1, Ordering::SeqCst);
        self.0.add(b)
    }
    fn start(&self, b: &mut Build) {
        self.0.start(b)
    }
    fn columns(&self, solved: &Solved) -> Vec<(String, Vec<f64>)> {
        self.0.columns(solved)
    }
}

/// The mean distance of the CoM height from `target`.
fn miss(task: &ResolvedTask, outcome: &Outcome, target: f64) -> f64 {
    let z = com_heights(task, &outcome.trajectory.q);
    z.iter().map(|z| (z - target).abs()).sum::<f64>() / z.len() as f64
}

fn column<'a>(tr: &'a Trajectory, name: &str) -> &'a [f64] {
    &tr.columns.iter().find(|(n, _)| n == name).expect(name).1
}

#[test]
fn the_com_cost_reaches_every_stage_replan_and_result_file() {
    let plain = sturdy_task::load_task(task_file()).unwrap();
    let reference = sturdy_task::solve_task(&plain).unwrap();
    assert!(reference.converged());
    let target = com_heights(&plain, &reference.trajectory.q)[0] - 0.03;
    let built = Arc::new(AtomicUsize::new(0));
    let mut task = plain.clone();
    let cost = ComHeight {
        target,
        weight: 1e3,
    };
    task.add_component(Counted(cost, built.clone()));
    let outcome = sturdy_task::solve_task(&task).unwrap();
    assert!(outcome.converged(), "{:?}", outcome.status);
    // Every solver stage (the metric stage builds no NLP) was built with the cost.
    let solver_stages = outcome.stages.iter().filter(|s| s.name != "metric").count();
    assert_eq!((solver_stages, built.load(Ordering::SeqCst)), (2, 2));
    // It acts: the CoM comes down towards the target, which the plain motion stays 3 cm from.
    let (with, without) = (
        miss(&task, &outcome, target),
        miss(&plain, &reference, target),
    );
    assert!(without > 0.015, "plain task: {without}");
    assert!(
        with < 0.5 * without,
        "with the cost {with}, without {without}"
    );
    assert!(sturdy_task::verify(&task, &outcome.trajectory).holds(1e-6, 1e-6));

    // Its column is in the trajectory, result.json and trajectory.csv, and reads back.
    assert_eq!(outcome.trajectory.columns.len(), 1);
    assert_eq!(
        column(&outcome.trajectory, "com_z"),
        com_heights(&task, &outcome.trajectory.q)
    );
    let file = sturdy_task::ResultFile::new(&task, &outcome);
    let header = file.csv().lines().next().unwrap().to_string();
    assert!(header.split(',').any(|h| h == "com_z"), "{header}");
    let dir = scratch("com");
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("result.json");
    std::fs::write(&json, serde_json::to_string(&file).unwrap()).unwrap();
    let back = sturdy_task::results::read_trajectory(&json, &task).unwrap();
    assert_eq!(back.columns, outcome.trajectory.columns);
    std::fs::remove_dir_all(&dir).unwrap();

    // A re-plan of the task carries the cost too (a re-plan of the plain motion: from the
    // lowered one, the re-plans of most pushes tried do not converge).
    let before = built.load(Ordering::SeqCst);
    let push = Push {
        knot: 10,
        force: vec![20.0, 0.0],
        duration: PushDuration::Knot,
        reaction: Default::default(),
    };
    let replan =
        sturdy_task::disturb::reject(&task, &reference.trajectory, &push, Strategy::Robust)
            .unwrap();
    assert!(
        replan.rejection.rejected(),
        "{:?}",
        replan.rejection.stage.status
    );
    assert!(built.load(Ordering::SeqCst) > before);
    assert_eq!(replan.outcome.trajectory.columns[0].0, "com_z");
}

#[test]
fn the_capture_margin_runs_the_pipeline_and_writes_its_results() {
    let mut task = sturdy_task::load_task(task_file()).unwrap();
    task.set_metric(CaptureMargin);
    task.task.robustness.as_mut().unwrap().weight = 1.0;
    let out = sturdy_task::solve_task(&task).unwrap();
    assert!(out.converged(), "{:?}", out.status);
    let names: Vec<&str> = out.stages.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["trajectory", "metric", "robust"]);
    let exact = out.metric.as_ref().unwrap();
    assert!(exact.suf.is_none());
    // The robust stage moved the capture point inwards (the metric stage's objective is −mean).
    let (before, after) = (-out.stages[1].objective, exact.mean());
    assert!(after > before + 0.01, "margin {after} m against {before} m");
    // The NLP's margin is the exact one where it is maximised (a row active at every knot).
    for (m, e) in column(&out.trajectory, "margin").iter().zip(&exact.value) {
        assert!((m - e).abs() < 1e-6, "{m} against {e}");
    }
    assert!(sturdy_task::verify(&task, &out.trajectory).holds(1e-6, 1e-6));

    let file = sturdy_task::ResultFile::new(&task, &out);
    let r = file.robustness.as_ref().unwrap();
    assert_eq!(
        (r.metric.as_str(), r.label.as_str()),
        ("capture", "capture-point margin (m)")
    );
    assert_eq!(r.rho_exact, exact.value);
    assert!(r.suf_direction.0.is_empty() && r.binding.is_empty());
    let csv = file.csv();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    for name in ["margin", "rho_exact"] {
        assert!(header.contains(&name), "{name} not in {header:?}");
    }
    assert!(!header.iter().any(|h| h.starts_with("suf.")));
}

#[test]
fn both_terms_run_the_pipeline_a_sweep_and_a_replan_with_files_and_plots() {
    let out = scratch("run");
    let s = run(&task_file(), &out).unwrap();
    assert!(s.pipeline.converged(), "{:?}", s.pipeline.status);
    assert!(sturdy_task::verify(&s.task, &s.pipeline.trajectory).holds(1e-6, 1e-6));
    // A larger weight on the margin buys a larger margin, at a larger effort.
    assert!(
        s.sweep.points.iter().all(|p| p.passed),
        "{:?}",
        s.sweep.points
    );
    assert_eq!(s.sweep.label, "capture-point margin (m)");
    for pair in s.sweep.points.windows(2) {
        assert!(pair[0].mean_rho < pair[1].mean_rho, "{:?}", s.sweep.points);
        assert!(pair[0].effort < pair[1].effort, "{:?}", s.sweep.points);
    }
    // The re-plan maximised the same margin, with the CoM cost, from the push on.
    assert!(
        s.replan.rejection.rejected(),
        "{:?}",
        s.replan.rejection.stage.status
    );
    let exact = s.replan.outcome.metric.as_ref().unwrap();
    assert_eq!(s.replan.rejection.rho, exact.value);
    let margin = column(&s.replan.outcome.trajectory, "margin");
    assert_eq!(margin.len(), s.task.times.len() - s.push.knot);
    for (m, e) in margin.iter().zip(&exact.value) {
        assert!((m - e).abs() < 1e-6, "{m} against {e}");
    }
    column(&s.replan.outcome.trajectory, "com_z");
    // Each run's files, the measure's own plot among them.
    for name in [
        "pipeline/result.json",
        "pipeline/trajectory.csv",
        "pipeline/capture.svg",
        "pipeline/snapshots.svg",
        "sweep/sweep.json",
        "sweep/pareto.svg",
        "replan/result.json",
        "replan/capture.svg",
    ] {
        let path = out.join(name);
        assert!(s.files.contains(&path), "{name} not written");
        assert!(
            std::fs::metadata(&path).unwrap().len() > 100,
            "{name} is empty"
        );
    }
    assert!(!out.join("pipeline/suf.svg").exists());
    std::fs::remove_dir_all(&out).unwrap();
}
