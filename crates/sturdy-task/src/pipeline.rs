//! Solving a task: transcribe, solve, extract the trajectory.

use crate::error::TaskError;
use crate::formulation::{Blocks, Formulation, Solved};
use crate::metric::Evaluation;
use crate::schema::Pipeline;
use crate::task::ResolvedTask;
use crate::trajectory::{initial_guess, Trajectory};
use serde::{Deserialize, Serialize};
use std::time::Instant;
use sturdy_nlp::{solve_with_backend, Solution, Status};
use sturdy_transcription::TrajectoryNlp;

/// Size of an NLP.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct NlpSize {
    /// Variables.
    pub variables: usize,
    /// Constraints.
    pub constraints: usize,
    /// Non-zeros of the constraint Jacobian.
    pub jacobian_nnz: usize,
    /// Non-zeros of the Hessian's lower triangle.
    pub hessian_nnz: usize,
}

/// What one solver stage did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StageReport {
    /// Stage name ("trajectory" for the non-robust solve of Eq 9).
    pub name: String,
    /// Solver status.
    pub status: Status,
    /// Iterations (restoration included).
    pub iterations: usize,
    /// Restoration phases.
    pub restorations: usize,
    /// Final objective.
    pub objective: f64,
    /// Largest constraint violation.
    pub constraint_violation: f64,
    /// Dual infeasibility of the original (unscaled) problem at the last iterate, where the
    /// solver measured it: the figure to compare with IPOPT's "unscaled" summary line.
    #[serde(default)]
    pub dual_infeasibility: Option<f64>,
    /// Size of the NLP.
    pub size: NlpSize,
    /// Seconds: tracing, compiling and assembling the NLP.
    pub setup_time: f64,
    /// Seconds in the solver, in total.
    pub solve_time: f64,
    /// Seconds of the solve in function evaluations.
    pub eval_time: f64,
    /// Seconds of the solve in linear algebra.
    pub linalg_time: f64,
    /// KKT factorisations (inertia corrections included).
    pub factorizations: usize,
    /// Seconds of the linear algebra in factorisations (the rest is in solves).
    #[serde(default)]
    pub factor_time: f64,
    /// Triangular solves with the KKT factors (iterative refinement included).
    #[serde(default)]
    pub solves: usize,
}

/// The result of a solve: the trajectory (the last iterate whatever the status) and the stages.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Final status.
    pub status: Status,
    /// The trajectory at the last iterate.
    pub trajectory: Trajectory,
    /// Per stage.
    pub stages: Vec<StageReport>,
    /// The exact robustness measure per knot of the trajectory (tasks with a robustness term).
    pub metric: Option<Evaluation>,
}

impl Outcome {
    /// Whether the solve ended at a (locally) optimal point.
    pub fn converged(&self) -> bool {
        matches!(self.status, Status::Optimal | Status::Acceptable)
    }
}

/// Reads the trajectory out of a solution vector.
pub fn extract(nlp: &TrajectoryNlp, blocks: &Blocks, x: &[f64], task: &ResolvedTask) -> Trajectory {
    let layout = nlp.layout();
    let n = layout.knots();
    let get = |b: Option<sturdy_transcription::Block>, knots: usize| -> Vec<Vec<f64>> {
        (0..knots)
            .map(|k| match b {
                Some(b) => x[layout.range(k, b)].to_vec(),
                None => Vec::new(),
            })
            .collect()
    };
    let midpoints = blocks.mid.map(|m| {
        Box::new(Trajectory {
            t: (0..n - 1)
                .map(|k| 0.5 * (task.times[k] + task.times[k + 1]))
                .collect(),
            q: get(Some(m.q), n - 1),
            v: get(Some(m.v), n - 1),
            a: get(Some(m.a), n - 1),
            u: get(m.u, n - 1),
            lambda: get(m.lambda, n - 1),
            midpoints: None,
            robust: None,
            correction: None,
            columns: Vec::new(),
        })
    });
    let robust = blocks.robust.map(|rb| crate::trajectory::RobustKnots {
        kbar: get(Some(rb.kbar), n),
        rho: get(Some(rb.rho), n).iter().map(|r| r[0]).collect(),
        slack: get(Some(rb.slack), n).iter().map(|r| r[0]).collect(),
    });
    let trajectory = Trajectory {
        robust,
        t: task.times.clone(),
        q: get(Some(blocks.knot.q), n),
        v: get(Some(blocks.knot.v), n),
        a: get(Some(blocks.knot.a), n),
        u: get(blocks.knot.u, n),
        lambda: get(blocks.knot.lambda, n),
        midpoints,
        correction: blocks.correction.map(|b| get(Some(b), n)),
        columns: Vec::new(),
    };
    let solved = Solved {
        task,
        layout,
        x,
        trajectory: &trajectory,
    };
    let columns = Formulation::standard(task)
        .components()
        .iter()
        .flat_map(|c| c.columns(&solved))
        .collect();
    Trajectory {
        columns,
        ..trajectory
    }
}

/// The size of an assembled NLP.
pub fn nlp_size(nlp: &TrajectoryNlp) -> NlpSize {
    use sturdy_nlp::Problem;
    let (jacobian_nnz, hessian_nnz) = nlp.nnz();
    NlpSize {
        variables: nlp.num_variables(),
        constraints: nlp.num_constraints(),
        jacobian_nnz,
        hessian_nnz,
    }
}

/// Transcribes the task and assembles its NLP from its initial guess, with the time that took.
pub fn build(task: &ResolvedTask) -> Result<(TrajectoryNlp, Blocks, f64), TaskError> {
    let t0 = Instant::now();
    let guess = initial_guess(task)?;
    let (tr, blocks) = Formulation::standard(task).build(task, &guess);
    let nlp = tr.build();
    Ok((nlp, blocks, t0.elapsed().as_secs_f64()))
}

/// One solver stage: transcribe from `guess`, solve with `options`, extract.
pub(crate) fn solve_stage(
    task: &ResolvedTask,
    guess: &Trajectory,
    name: &str,
    options: &sturdy_nlp::Options,
) -> (Status, Trajectory, StageReport) {
    let (nlp, blocks, sol, stage) = solve_nlp(task, guess, name, options);
    let trajectory = extract(&nlp, &blocks, &sol.x, task);
    (sol.status, trajectory, stage)
}

/// [`solve_stage`] without the extraction: the NLP, its blocks, the solution and the report.
pub(crate) fn solve_nlp(
    task: &ResolvedTask,
    guess: &Trajectory,
    name: &str,
    options: &sturdy_nlp::Options,
) -> (TrajectoryNlp, Blocks, Solution, StageReport) {
    let t0 = Instant::now();
    let (tr, blocks) = Formulation::standard(task).build(task, guess);
    let mut nlp = tr.build();
    let setup_time = t0.elapsed().as_secs_f64();
    let size = nlp_size(&nlp);
    log::info!(
        "{} ({name}): {} knots, {} variables, {} constraints, Jacobian {} non-zeros, Hessian {} (set up in {:.3} s)",
        task.task.name,
        task.times.len(),
        size.variables,
        size.constraints,
        size.jacobian_nnz,
        size.hessian_nnz,
        setup_time
    );
    if let Some(dir) = &task.export_nlp {
        let file = dir.join(format!("{}_{name}.nlp.json", task.task.name));
        if let Err(e) = std::fs::write(&file, nlp.export_json()) {
            log::warn!("{}: {e}", file.display());
        }
    }
    let sol: Solution = solve_with_backend(&mut nlp, options, task.backend);
    let stage = StageReport {
        name: name.into(),
        status: sol.status,
        iterations: sol.iterations,
        restorations: sol.restorations,
        objective: sol.objective,
        constraint_violation: sol.constraint_violation,
        dual_infeasibility: Some(sol.dual_infeasibility).filter(|d| d.is_finite()),
        size,
        setup_time,
        solve_time: sol.stats.total_time,
        eval_time: sol.stats.eval_time,
        linalg_time: sol.stats.linalg_time,
        factorizations: sol.stats.factorizations,
        factor_time: sol.stats.factor_time,
        solves: sol.stats.solves,
    };
    (nlp, blocks, sol, stage)
}

/// The task's robustness measure ([`ResolvedTask::set_metric`]; the SUF radius of Eq 29 by
/// default) along a trajectory, exactly, per knot.
pub fn robustness_metric(
    task: &ResolvedTask,
    trajectory: &Trajectory,
) -> Result<Evaluation, TaskError> {
    task.metric.0.evaluate(task, trajectory)
}

/// Stage 1 of the robust pipeline: the task without its robustness term (Eq 9).
pub fn solve_nominal(task: &ResolvedTask) -> Result<(Status, Trajectory, StageReport), TaskError> {
    let mut plain = task.clone();
    plain.task.robustness = None;
    let guess = initial_guess(&plain)?;
    Ok(solve_stage(&plain, &guess, "trajectory", &task.task.solver))
}

/// Stage 2: the measure at a fixed trajectory (for the SUF radius Eq 30 unsmoothed), exactly,
/// per knot.
pub fn metric_stage(
    task: &ResolvedTask,
    trajectory: &Trajectory,
) -> Result<(Evaluation, StageReport), TaskError> {
    let t0 = Instant::now();
    let metric = robustness_metric(task, trajectory)?;
    let elapsed = t0.elapsed().as_secs_f64();
    let mean = metric.mean();
    log::info!(
        "{} (metric): mean {} {:.2} over {} knots in {:.3} s",
        task.task.name,
        task.metric.0.label(),
        mean,
        metric.value.len(),
        elapsed
    );
    let stage = StageReport {
        name: "metric".into(),
        status: Status::Optimal,
        iterations: 0,
        restorations: 0,
        objective: -mean,
        constraint_violation: 0.0,
        dual_infeasibility: None,
        size: NlpSize {
            variables: 0,
            constraints: 0,
            jacobian_nnz: 0,
            hessian_nnz: 0,
        },
        setup_time: 0.0,
        solve_time: elapsed,
        eval_time: 0.0,
        linalg_time: 0.0,
        factorizations: 0,
        factor_time: 0.0,
        solves: 0,
    };
    Ok((metric, stage))
}

/// Stage 3: the robust solve (Eq 31 for the SUF radius) from a trajectory and its measure,
/// which start the measure's variables ([`RobustnessMetric::warm_start`]).
///
/// [`RobustnessMetric::warm_start`]: crate::metric::RobustnessMetric::warm_start
pub fn solve_robust_from(
    task: &ResolvedTask,
    spec: &crate::schema::Robustness,
    first: &Trajectory,
    metric: &Evaluation,
) -> (Status, Trajectory, StageReport) {
    let mut guess = first.clone();
    task.metric.0.warm_start(&mut guess, metric, spec);
    solve_stage(task, &guess, "robust", &warm_options(task, Some(spec)))
}

/// Solver options of a warm-started stage (the robust stage, a re-plan): the robustness
/// options' own, or the task's with a warm start's bound push (IPOPT's 1e-2 pushes every
/// variable on a bound, straight knees and active slacks, far into the interior).
pub(crate) fn warm_options(
    task: &ResolvedTask,
    spec: Option<&crate::schema::Robustness>,
) -> sturdy_nlp::Options {
    if let Some(o) = spec.and_then(|s| s.solver.clone()) {
        return o;
    }
    sturdy_nlp::Options {
        bound_push: 1e-6,
        bound_frac: 1e-6,
        ..task.task.solver.clone()
    }
}

/// Solves the task (with its [`ResolvedTask::backend`]): Eq 9, or with a robustness term the pipeline it
/// asks for (Section II-C): the three stages (non-robust solve, exact metric at that
/// trajectory, robust solve started from both) or the robust solve alone.
pub fn solve_task(task: &ResolvedTask) -> Result<Outcome, TaskError> {
    let spec = task
        .task
        .robustness
        .clone()
        .filter(|_| !task.contacts.is_empty());
    let Some(spec) = spec else {
        let guess = initial_guess(task)?;
        let (status, trajectory, stage) =
            solve_stage(task, &guess, "trajectory", &task.task.solver);
        return Ok(Outcome {
            status,
            trajectory,
            stages: vec![stage],
            metric: None,
        });
    };
    let mut stages = Vec::new();
    let (status, trajectory) = match spec.pipeline {
        Pipeline::ThreeStage => {
            let (status, first, stage) = solve_nominal(task)?;
            stages.push(stage);
            if !matches!(status, Status::Optimal | Status::Acceptable) {
                return Ok(Outcome {
                    status,
                    trajectory: first,
                    stages,
                    metric: None,
                });
            }
            let (metric, stage) = metric_stage(task, &first)?;
            stages.push(stage);
            if spec.weight == 0.0 {
                // No weight on ρ: the non-robust trajectory is the answer (with its metric).
                return Ok(Outcome {
                    status,
                    trajectory: first,
                    stages,
                    metric: Some(metric),
                });
            }
            let (status, robust, stage) = solve_robust_from(task, &spec, &first, &metric);
            stages.push(stage);
            (status, robust)
        }
        Pipeline::Direct => {
            let guess = initial_guess(task)?;
            let options = spec
                .solver
                .clone()
                .unwrap_or_else(|| task.task.solver.clone());
            let (status, robust, stage) = solve_stage(task, &guess, "robust", &options);
            stages.push(stage);
            (status, robust)
        }
    };
    let metric = Some(robustness_metric(task, &trajectory)?);
    Ok(Outcome {
        status,
        trajectory,
        stages,
        metric,
    })
}
