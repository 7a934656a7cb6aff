//! A component a user adds without editing sturdy: a CoM-height cost with its own result
//! column, carried by the task into every NLP of the robust pipeline and of a re-plan, and into
//! the result files.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use sturdy_ad::Var;
use sturdy_dynamics::{center_of_mass, Data};
use sturdy_nlp::Backend;
use sturdy_spatial::Real;
use sturdy_task::{Build, Component, Outcome, Push, PushDuration, ResolvedTask, Solved, Strategy};
use sturdy_transcription::Term;

/// `w (c_z(q) − target)²` of the CoM height at every knot, a running cost; its column is `c_z`.
struct ComHeight {
    target: f64,
    weight: f64,
    /// How many NLPs were built with this cost.
    built: Arc<AtomicUsize>,
}

impl Component for ComHeight {
    fn name(&self) -> &str {
        "cost.com_height"
    }

    fn add(&self, b: &mut Build) {
        self.built.fetch_add(1, Ordering::SeqCst);
        let (model, q) = (&b.task.model, b.blocks.knot.q);
        let (target, weight) = (self.target, self.weight);
        let term = b.tr.add_term(Term::trace(
            self.name(),
            b.tr.layout(),
            &[(0, q)],
            0,
            |x, _| {
                let mut data = Data::<Var>::new(model);
                let z = center_of_mass(model, &mut data, x[0])[2] - Var::from_f64(target);
                vec![z * z * Var::from_f64(weight)]
            },
        ));
        let time = b.weight.clone();
        let knots: Vec<usize> = (0..time.len()).collect();
        b.add_cost(term, &knots, |k| time[k]);
    }

    fn columns(&self, solved: &Solved) -> Vec<(String, Vec<f64>)> {
        vec![(
            "com_z".into(),
            com_heights(solved.task, &solved.trajectory.q),
        )]
    }
}

fn com_heights(task: &ResolvedTask, q: &[Vec<f64>]) -> Vec<f64> {
    let mut data = Data::<f64>::new(&task.model);
    q.iter()
        .map(|q| center_of_mass(&task.model, &mut data, q)[2])
        .collect()
}

/// The mean distance of the CoM height from `target`.
fn miss(task: &ResolvedTask, outcome: &Outcome, target: f64) -> f64 {
    let z = com_heights(task, &outcome.trajectory.q);
    z.iter().map(|z| (z - target).abs()).sum::<f64>() / z.len() as f64
}

#[test]
fn a_custom_cost_reaches_every_stage_replan_and_result_file() {
    let plain = sturdy_task::load_task("../../tasks/stand_shift_robust.ron").unwrap();
    let reference = sturdy_task::solve_task(&plain).unwrap();
    assert!(reference.converged());
    let z0 = com_heights(&plain, &reference.trajectory.q)[0];
    let target = z0 - 0.03;

    let built = Arc::new(AtomicUsize::new(0));
    let mut task = plain.clone();
    task.add_component(ComHeight {
        target,
        weight: 1e3,
        built: built.clone(),
    });
    let outcome = sturdy_task::solve_task(&task).unwrap();
    assert!(outcome.converged(), "{:?}", outcome.status);
    // Every solver stage (the metric stage builds no NLP) was built with the cost.
    let solver_stages = outcome.stages.iter().filter(|s| s.name != "metric").count();
    assert_eq!(solver_stages, 2);
    assert_eq!(built.load(Ordering::SeqCst), solver_stages);
    // It acts: the CoM comes down to the target, which the plain task's motion stays 3 cm from.
    let (with, without) = (
        miss(&task, &outcome, target),
        miss(&plain, &reference, target),
    );
    assert!(without > 0.015, "plain task: {without}");
    assert!(
        with < 0.3 * without,
        "with the cost {with}, without {without}"
    );
    assert!(sturdy_task::verify(&task, &outcome.trajectory).holds(1e-6, 1e-6));

    // Its column is in the trajectory, result.json and trajectory.csv, and reads back.
    let column = &outcome.trajectory.columns;
    assert_eq!(column.len(), 1);
    assert_eq!(column[0].0, "com_z");
    assert_eq!(column[0].1, com_heights(&task, &outcome.trajectory.q));
    let file = sturdy_task::ResultFile::new(&task, &outcome);
    let csv = file.csv();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert!(header.contains(&"com_z"), "{header:?}");
    let dir = std::env::temp_dir().join(format!("sturdy-custom-component-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join("result.json");
    std::fs::write(&json, serde_json::to_string(&file).unwrap()).unwrap();
    let back = sturdy_task::read_trajectory(&json, &task).unwrap();
    assert_eq!(back.columns, *column);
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
    let replan = sturdy_task::reject(
        &task,
        &reference.trajectory,
        &push,
        Strategy::Robust,
        Backend::default(),
    )
    .unwrap();
    assert!(
        replan.rejection.rejected(),
        "{:?}",
        replan.rejection.stage.status
    );
    assert!(built.load(Ordering::SeqCst) > before);
    assert_eq!(replan.outcome.trajectory.columns[0].0, "com_z");
}
