//! Solving a task: transcribe, solve, extract the trajectory.

use crate::error::TaskError;
use crate::guess::{initial_guess, Trajectory};
use crate::resolve::ResolvedTask;
use crate::transcribe::{transcribe, Blocks};
use serde::{Deserialize, Serialize};
use std::time::Instant;
use sturdy_nlp::{solve_with_backend, Backend, Solution, Status};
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
    /// Solver status (`Optimal`, `LocallyInfeasible`, ...).
    pub status: String,
    /// Iterations (restoration included).
    pub iterations: usize,
    /// Restoration phases.
    pub restorations: usize,
    /// Final objective.
    pub objective: f64,
    /// Largest constraint violation.
    pub constraint_violation: f64,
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
        })
    });
    Trajectory {
        t: task.times.clone(),
        q: get(Some(blocks.knot.q), n),
        v: get(Some(blocks.knot.v), n),
        a: get(Some(blocks.knot.a), n),
        u: get(blocks.knot.u, n),
        lambda: get(blocks.knot.lambda, n),
        midpoints,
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

/// Transcribes the task and assembles its NLP, with the time that took.
pub fn build(task: &ResolvedTask) -> Result<(TrajectoryNlp, Blocks, f64), TaskError> {
    let t0 = Instant::now();
    let guess = initial_guess(task)?;
    let (tr, blocks) = transcribe(task, &guess);
    let nlp = tr.build();
    Ok((nlp, blocks, t0.elapsed().as_secs_f64()))
}

/// Solves the task (Eq 9) with the given backend.
pub fn solve_task_with(task: &ResolvedTask, backend: Backend) -> Result<Outcome, TaskError> {
    let (mut nlp, blocks, setup_time) = build(task)?;
    let size = nlp_size(&nlp);
    log::info!(
        "{}: {} knots, {} variables, {} constraints, Jacobian {} non-zeros, Hessian {} (set up in {:.3} s)",
        task.task.name,
        task.times.len(),
        size.variables,
        size.constraints,
        size.jacobian_nnz,
        size.hessian_nnz,
        setup_time
    );
    let sol: Solution = solve_with_backend(&mut nlp, &task.task.solver, backend);
    let trajectory = extract(&nlp, &blocks, &sol.x, task);
    let stage = StageReport {
        name: "trajectory".into(),
        status: format!("{:?}", sol.status),
        iterations: sol.iterations,
        restorations: sol.restorations,
        objective: sol.objective,
        constraint_violation: sol.constraint_violation,
        size,
        setup_time,
        solve_time: sol.stats.total_time,
        eval_time: sol.stats.eval_time,
        linalg_time: sol.stats.linalg_time,
        factorizations: sol.stats.factorizations,
    };
    Ok(Outcome {
        status: sol.status,
        trajectory,
        stages: vec![stage],
    })
}

/// Solves the task (Eq 9) with sturdy's own solver.
pub fn solve_task(task: &ResolvedTask) -> Result<Outcome, TaskError> {
    solve_task_with(task, Backend::default())
}
