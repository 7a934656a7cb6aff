//! The weight sweep of Fig 3: the robust pipeline for several `w_ρ`, from one shared
//! non-robust solve and its metric, the robust solves in parallel.

use crate::error::TaskError;
use crate::pipeline::{
    metric_stage, robustness_metric, solve_nominal, solve_robust_from, StageReport,
};
use crate::schema::Robustness;
use crate::task::ResolvedTask;
use crate::trajectory::Trajectory;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// One point of a sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepPoint {
    /// `w_ρ`.
    pub weight: f64,
    /// Status of the point's last stage.
    pub status: sturdy_nlp::Status,
    /// The robust stage (absent for `w_ρ = 0`, which is the non-robust trajectory).
    pub stage: Option<StageReport>,
    /// Mean over the knots of the exact `ρ` of the point's trajectory (N; for another measure
    /// than the SUF radius, its value).
    pub mean_rho: f64,
    /// The effort of the point's trajectory ([`effort`]): the other axis of the trade-off.
    pub effort: f64,
    /// Whether the point's trajectory passes the independent check ([`crate::verify::LIMITS`]).
    pub passed: bool,
    /// The exact `ρ` per knot (N).
    pub rho: Vec<f64>,
}

/// The sweep: the shared stages 1 and 2, and one point per weight.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sweep {
    /// Stages 1 and 2.
    pub shared: Vec<StageReport>,
    /// Knot times (s).
    pub t: Vec<f64>,
    /// What the task's robustness measure measures, with the unit
    /// ([`crate::metric::RobustnessMetric::label`]): `ρ` below is its value.
    pub label: String,
    /// Per weight, in the order given.
    pub points: Vec<SweepPoint>,
}

/// Runs the pipeline for each weight in `weights` (the task's robustness options otherwise,
/// defaults where it has none); `done` is called after each point (progress bars).
pub fn sweep_weights(
    task: &ResolvedTask,
    weights: &[f64],
    done: &(dyn Fn(&SweepPoint) + Sync),
) -> Result<Sweep, TaskError> {
    let base: Robustness = task.task.robustness.clone().unwrap_or_default();
    let (status, first, stage1) = solve_nominal(task)?;
    let mut shared = vec![stage1];
    if !matches!(
        status,
        sturdy_nlp::Status::Optimal | sturdy_nlp::Status::Acceptable
    ) {
        return Err(TaskError::Invalid {
            path: task.path.clone(),
            place: "sweep".into(),
            message: format!("the non-robust solve ended {status:?}; nothing to sweep from"),
        });
    }
    let (metric, stage2) = metric_stage(task, &first)?;
    shared.push(stage2);
    let mean = |r: &[f64]| r.iter().sum::<f64>() / r.len().max(1) as f64;
    let points: Vec<Result<SweepPoint, TaskError>> = weights
        .par_iter()
        .map(|&w| {
            let point = if w == 0.0 {
                let rho = metric.value.clone();
                SweepPoint {
                    weight: w,
                    status,
                    stage: None,
                    mean_rho: mean(&rho),
                    effort: effort(task, &first),
                    passed: passes(task, &first),
                    rho,
                }
            } else {
                let spec = Robustness {
                    weight: w,
                    ..base.clone()
                };
                let mut t = task.clone();
                t.task.robustness = Some(spec.clone());
                let (s, traj, stage): (_, Trajectory, _) =
                    solve_robust_from(&t, &spec, &first, &metric);
                let rho = robustness_metric(&t, &traj)?.value;
                SweepPoint {
                    weight: w,
                    status: s,
                    stage: Some(stage),
                    mean_rho: mean(&rho),
                    effort: effort(&t, &traj),
                    passed: passes(&t, &traj),
                    rho,
                }
            };
            done(&point);
            Ok(point)
        })
        .collect();
    Ok(Sweep {
        shared,
        t: task.times.clone(),
        label: task.metric.0.label().into(),
        points: points.into_iter().collect::<Result<_, _>>()?,
    })
}

/// The effort of a trajectory: the time average of `Σ_j (u_j / ū_j)²` with the torques relative
/// to their limits and the collocation's knot weights, the torque cost term of Eq 9a without its
/// weight (docs/tasks.md, costs).
pub fn effort(task: &ResolvedTask, trajectory: &Trajectory) -> f64 {
    let n = trajectory.t.len();
    let scale = task.torque_scales();
    (0..n)
        .map(|k| {
            let before = if k > 0 { task.h(k - 1) } else { 0.0 };
            let after = if k + 1 < n { task.h(k) } else { 0.0 };
            let square: f64 = trajectory.u[k]
                .iter()
                .zip(&scale)
                .map(|(u, s)| (u / s) * (u / s))
                .sum();
            0.5 * (before + after) / task.task.duration * square
        })
        .sum()
}

/// Whether the trajectory passes the check of `sturdy solve`.
fn passes(task: &ResolvedTask, trajectory: &Trajectory) -> bool {
    crate::verify(task, trajectory)
        .failures(&crate::verify::LIMITS)
        .is_empty()
}

#[cfg(test)]
mod tests {
    /// The effort of constant torques equal to their limits is the number of torques, whatever
    /// the knots' spacing (the weights sum to one).
    #[test]
    fn effort_of_torques_at_their_limits_counts_the_joints() {
        let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../tasks/walk_2m_5steps.ron");
        let task = crate::load_task(&path).unwrap();
        let mut tr = crate::trajectory::initial_guess(&task).unwrap();
        for u in &mut tr.u {
            for (x, l) in u.iter_mut().zip(&task.u_limit) {
                *x = -l;
            }
        }
        let e = super::effort(&task, &tr);
        assert!((e - task.u_limit.len() as f64).abs() < 1e-12, "{e}");
    }
}
