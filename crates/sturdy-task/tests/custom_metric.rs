//! A robustness measure a user plugs in without editing sturdy: the capture-point margin, through the three-stage pipeline, a weight sweep, a re-plan and
//! the result files.

use std::sync::Arc;
use sturdy_contact::contact_positions;
use sturdy_dynamics::{center_of_mass, center_of_mass_velocity, Data};
use sturdy_nlp::Backend;
use sturdy_spatial::Real;
use sturdy_task::{
    Build, Component, Evaluation, Push, PushDuration, ResolvedTask, Robustness, RobustnessMetric,
    Solved, Strategy, Trajectory,
};
use sturdy_transcription::Term;

/// The capture-point margin (m): how far the instantaneous capture point
/// `x_cp = c_x + ċ_x / ω`, `ω = sqrt(g / c_z)`, lies inside the stance points, behind the front
/// ones (toes) and ahead of the back ones (heels): `min(x_cp − x_heel, x_toe − x_cp)`.
struct CaptureMargin;

/// The robust stage's part: a margin `m` per knot, `m ≤ ±(x_cp − x_c)` for every stance point,
/// and `−w m` in the objective.
struct CaptureMarginTerm {
    weight: f64,
}

/// `+1` for a back point (heel), `−1` for a front one (toe).
fn side(task: &ResolvedTask, c: usize) -> f64 {
    if task.contacts[c].name.contains("heel") {
        1.0
    } else {
        -1.0
    }
}

/// `±(x_cp − x_c)` for every contact.
fn edge_distances<T: Real>(task: &ResolvedTask, q: &[T], v: &[T]) -> Vec<T> {
    let model = &task.model;
    let mut data = Data::<T>::new(model);
    let c = center_of_mass(model, &mut data, q);
    let cdot = center_of_mass_velocity(model, &mut data, q, v);
    let omega = (T::from_f64(9.81) / c[2]).sqrt();
    let x_cp = c[0] + cdot[0] / omega;
    let points = contact_positions(model, &mut data, &task.contacts, q);
    (0..task.contacts.len())
        .map(|i| (x_cp - points[i][0]) * T::from_f64(side(task, i)))
        .collect()
}

impl RobustnessMetric for CaptureMargin {
    fn name(&self) -> &str {
        "capture"
    }
    fn label(&self) -> &str {
        "capture-point margin (m)"
    }
    fn evaluate(
        &self,
        task: &ResolvedTask,
        tr: &Trajectory,
    ) -> Result<Evaluation, sturdy_task::TaskError> {
        let n = tr.q.len();
        let first = task.times.len() - n;
        let value = (0..n)
            .map(|k| {
                let d = edge_distances(task, &tr.q[k], &tr.v[k]);
                (0..d.len())
                    .filter(|&c| task.schedule.in_stance(c, first + k))
                    .map(|c| d[c])
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        Ok(Evaluation::new(value))
    }
    fn component(&self, _task: &ResolvedTask, spec: &Robustness) -> Arc<dyn Component> {
        Arc::new(CaptureMarginTerm {
            weight: spec.weight,
        })
    }
    fn warm_start(&self, guess: &mut Trajectory, evaluation: &Evaluation, _spec: &Robustness) {
        guess.columns.retain(|(n, _)| n != "margin");
        guess
            .columns
            .push(("margin".into(), evaluation.value.clone()));
    }
}

impl Component for CaptureMarginTerm {
    fn name(&self) -> &str {
        "robustness.capture"
    }
    fn declare(&self, b: &mut Build) {
        b.tr.add_block("margin", 1);
    }
    fn add(&self, b: &mut Build) {
        let m = b.tr.layout().block("margin").unwrap();
        let (task, p) = (b.task, b.blocks.knot);
        let n = task.times.len();
        for c in 0..task.contacts.len() {
            let row = b.tr.add_term(Term::trace(
                &format!("capture[{}]", task.contacts[c].name),
                b.tr.layout(),
                &[(0, p.q), (0, p.v), (0, m)],
                0,
                |x, _| vec![edge_distances(task, x[0], x[1])[c] - x[2][0]],
            ));
            let stance: Vec<usize> = (0..n).filter(|&k| task.schedule.in_stance(c, k)).collect();
            b.tr.add_constraints(
                row,
                &stance,
                |_| vec![],
                |_| (vec![0.0], vec![f64::INFINITY]),
            );
        }
        let gain = b.tr.add_term(Term::trace(
            "margin",
            b.tr.layout(),
            &[(0, m)],
            0,
            |x, _| vec![x[0][0]],
        ));
        let (w, time) = (self.weight, b.weight.clone());
        let knots: Vec<usize> = (0..n).collect();
        b.add_cost(gain, &knots, |k| -w * time[k]);
    }
    fn start(&self, b: &mut Build) {
        let m = b.tr.layout().block("margin").unwrap();
        if let Some((_, start)) = b.guess.columns.iter().find(|(n, _)| n == "margin") {
            for (k, &x) in start.iter().enumerate() {
                b.tr.set_guess(m, k, &[x]);
            }
        }
    }
    fn columns(&self, solved: &Solved) -> Vec<(String, Vec<f64>)> {
        let m = solved.layout.block("margin").unwrap();
        let margin = solved.block(m).iter().map(|x| x[0]).collect();
        vec![("margin".into(), margin)]
    }
}

fn task() -> ResolvedTask {
    let mut task = sturdy_task::load_task("../../tasks/stand_shift_robust.ron").unwrap();
    task.set_metric(CaptureMargin);
    if let Some(spec) = &mut task.task.robustness {
        spec.weight = 1.0;
    }
    task
}

fn column<'a>(tr: &'a Trajectory, name: &str) -> &'a [f64] {
    &tr.columns.iter().find(|(n, _)| n == name).expect(name).1
}

#[test]
fn a_custom_metric_runs_the_pipeline_and_writes_its_results() {
    let task = task();
    let out = sturdy_task::solve_task(&task).unwrap();
    assert!(out.converged(), "{:?}", out.status);
    let names: Vec<&str> = out.stages.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["trajectory", "metric", "robust"]);
    let exact = out.metric.as_ref().unwrap();
    assert!(exact.suf.is_none());
    // The robust stage moved the capture point inwards: its exact margin is above the
    // non-robust one's (the metric stage's objective is −mean).
    let (before, after) = (-out.stages[1].objective, exact.mean());
    assert!(after > before + 0.01, "margin {after} m against {before} m");
    // The NLP's margin is the exact one where it is maximised (its row active).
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
fn a_custom_metric_sweeps_and_replans() {
    let task = task();
    let sweep =
        sturdy_task::sweep_weights(&task, &[0.0, 0.3, 3.0], Backend::default(), &|_| {}).unwrap();
    assert_eq!(sweep.label, "capture-point margin (m)");
    let means: Vec<f64> = sweep.points.iter().map(|p| p.mean_rho).collect();
    assert!(sweep.points.iter().all(|p| p.passed), "{:?}", sweep.points);
    // A larger weight on the margin buys a larger margin.
    assert!(means[0] < means[1] && means[1] < means[2], "{means:?}");

    let reference = sturdy_task::solve_task(&task).unwrap();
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
    // The re-plan maximised the same margin, started from the reference's.
    let exact = replan.outcome.metric.as_ref().unwrap();
    assert_eq!(replan.rejection.rho, exact.value);
    let margin = column(&replan.outcome.trajectory, "margin");
    assert_eq!(margin.len(), task.times.len() - push.knot);
    for (m, e) in margin.iter().zip(&exact.value) {
        assert!((m - e).abs() < 1e-6, "{m} against {e}");
    }
}
