//! The three-stage pipeline, a weight sweep and a re-plan with both terms, each one's result
//! files and plots written.

use crate::{com_heights, CaptureMargin, ComHeight};
use std::path::{Path, PathBuf};
use sturdy_task::{
    disturb::{reject, Push, PushDuration, Replanned, Strategy},
    load_task, solve_task,
    sweep::{sweep_weights, Sweep},
    trajectory::initial_guess,
    write_files, Outcome, ResolvedTask, ResultFile,
};

/// The CoM height aimed at: this far below the starting pose's (m).
pub const COM_DROP: f64 = 0.02;
/// The CoM-height cost's weight (per m²).
pub const COM_WEIGHT: f64 = 300.0;
/// The capture margin's weight in the pipeline and the re-plan (per m).
pub const MARGIN_WEIGHT: f64 = 1.0;
/// The sweep's weights on the margin.
pub const SWEEP_WEIGHTS: [f64; 4] = [0.0, 0.3, 1.0, 3.0];

/// What [`run`] did.
pub struct Summary {
    /// The task with both terms.
    pub task: ResolvedTask,
    /// The three-stage pipeline's outcome.
    pub pipeline: Outcome,
    /// The sweep over [`SWEEP_WEIGHTS`].
    pub sweep: Sweep,
    /// The re-plan after a push.
    pub replan: Replanned,
    /// The push.
    pub push: Push,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// The task in `task_file` with the CoM-height cost and the capture margin as its measure.
pub fn custom_task(task_file: &Path) -> Result<ResolvedTask, String> {
    let mut task = load_task(task_file).map_err(|e| e.to_string())?;
    let start = initial_guess(&task).map_err(|e| e.to_string())?;
    task.add_component(ComHeight {
        target: com_heights(&task, &start.q[..1])[0] - COM_DROP,
        weight: COM_WEIGHT,
    });
    task.set_metric(CaptureMargin);
    match &mut task.task.robustness {
        Some(spec) => spec.weight = MARGIN_WEIGHT,
        None => {
            return Err(format!(
                "{}: the task has no robustness term",
                task_file.display()
            ))
        }
    }
    Ok(task)
}

/// Runs [`custom_task`] through the three-stage pipeline, a sweep of the margin's weight and a
/// robust re-plan after a push, and writes their files into `out`/pipeline, `out`/sweep and
/// `out`/replan.
pub fn run(task_file: &Path, out: &Path) -> Result<Summary, String> {
    let task = custom_task(task_file)?;
    let mut files = Vec::new();
    let pipeline = solve_task(&task).map_err(|e| e.to_string())?;
    files.extend(write_result(&task, &pipeline, &out.join("pipeline"))?);

    let sweep = sweep_weights(&task, &SWEEP_WEIGHTS, &|_| {}).map_err(|e| e.to_string())?;
    let mut sweep_files = vec![(
        "sweep.json".to_string(),
        serde_json::to_vec_pretty(&sweep).map_err(|e| e.to_string())?,
    )];
    sweep_files.extend(sturdy_plot::render_sweep(&task, &sweep)?);
    files.extend(write(&out.join("sweep"), &sweep_files)?);

    let push = Push {
        knot: task.times.len() / 5,
        force: vec![20.0, 0.0],
        duration: PushDuration::Knot,
        reaction: Default::default(),
    };
    let replan =
        reject(&task, &pipeline.trajectory, &push, Strategy::Robust).map_err(|e| e.to_string())?;
    files.extend(write_result(
        &replan.task,
        &replan.outcome,
        &out.join("replan"),
    )?);
    Ok(Summary {
        task,
        pipeline,
        sweep,
        replan,
        push,
        files,
    })
}

/// result.json, trajectory.csv and the plots of one outcome, into `dir`.
fn write_result(
    task: &ResolvedTask,
    outcome: &Outcome,
    dir: &Path,
) -> Result<Vec<PathBuf>, String> {
    let result = ResultFile::new(task, outcome);
    let mut files = vec![
        (
            "result.json".to_string(),
            serde_json::to_vec_pretty(&result).map_err(|e| e.to_string())?,
        ),
        ("trajectory.csv".to_string(), result.csv().into_bytes()),
    ];
    files.extend(sturdy_plot::render(task, &result)?);
    write(dir, &files)
}

fn write(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    write_files(dir, files).map_err(|e| format!("{}: {e}", dir.display()))
}
