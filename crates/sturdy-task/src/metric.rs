//! The robustness measure of the robust pipeline (Section II-C) as a trait: its exact value per
//! knot at a fixed trajectory (the metric stage), the component that maximises it (the robust
//! stage) and that stage's starting values. The SUF radius ([`SufRadius`], Eq 29-31) is the
//! task's measure unless another is set with [`ResolvedTask::set_metric`]; the pipeline, the
//! sweep, the re-plans, the result files and the plots take whichever the task carries.
//!
//! A measure that is a smooth function of the state needs no variables of its own: its
//! robust stage can maximise it directly. (examples/custom_terms has the capture-point margin,
//! a minimum over the stance points, with a margin variable and its rows.)
//!
//! ```
//! use std::sync::Arc;
//! use sturdy_ad::Var;
//! use sturdy_spatial::Real;
//! use sturdy_task::formulation::{Build, Component};
//! use sturdy_task::metric::{Evaluation, RobustnessMetric};
//! use sturdy_task::schema::Robustness;
//! use sturdy_task::ResolvedTask;
//! use sturdy_transcription::Term;
//!
//! /// The base height above 0.9 m.
//! struct Height;
//! /// `−w (q_z − 0.9)` at every knot, time-averaged.
//! struct MaximiseHeight(f64);
//!
//! fn base_z(task: &ResolvedTask) -> usize {
//!     task.q_names.iter().position(|n| n == "base_z").unwrap()
//! }
//!
//! impl RobustnessMetric for Height {
//!     fn name(&self) -> &str {
//!         "height"
//!     }
//!     fn label(&self) -> &str {
//!         "base height above 0.9 m (m)"
//!     }
//!     fn evaluate(
//!         &self,
//!         task: &ResolvedTask,
//!         tr: &sturdy_task::Trajectory,
//!     ) -> Result<Evaluation, sturdy_task::TaskError> {
//!         Ok(Evaluation::new(tr.q.iter().map(|q| q[base_z(task)] - 0.9).collect()))
//!     }
//!     fn component(&self, _task: &ResolvedTask, spec: &Robustness) -> Arc<dyn Component> {
//!         Arc::new(MaximiseHeight(spec.weight))
//!     }
//! }
//!
//! impl Component for MaximiseHeight {
//!     fn name(&self) -> &str {
//!         "robustness.height"
//!     }
//!     fn add(&self, b: &mut Build) {
//!         let iz = base_z(b.task);
//!         let term = b.tr.add_term(Term::trace("height", b.tr.layout(), &[(0, b.blocks.knot.q)], 0, |x, _| {
//!             vec![x[0][iz] - Var::from_f64(0.9)]
//!         }));
//!         let (w, time) = (self.0, b.weight.clone());
//!         let knots: Vec<usize> = (0..time.len()).collect();
//!         b.add_cost(term, &knots, |k| -w * time[k]);
//!     }
//! }
//!
//! let mut task = sturdy_task::load_task("../../tasks/stand_shift_robust.ron").unwrap();
//! task.set_metric(Height);
//! let outcome = sturdy_task::solve_task(&task).unwrap();
//! assert!(outcome.converged());
//! // The metric stage measured the non-robust trajectory (its objective is −mean).
//! let (before, after) = (-outcome.stages[1].objective, outcome.metric.unwrap().mean());
//! assert!(after > before);
//! ```

use crate::error::TaskError;
use crate::formulation::{Component, SufRobustness};
use crate::schema::Robustness;
use crate::task::ResolvedTask;
use crate::trajectory::{RobustKnots, Trajectory};
use std::sync::Arc;
use sturdy_robust::{suf_radius, KnotRobustness, KnotState, SufProblem};

/// A robustness measure along a trajectory.
pub trait RobustnessMetric: Send + Sync {
    /// A short name, the prefix of its result columns (`<name>.<column>`).
    fn name(&self) -> &str;
    /// What its value measures, with the unit (plot labels).
    fn label(&self) -> &str;
    /// The metric stage: the exact value per knot at a fixed trajectory.
    fn evaluate(
        &self,
        task: &ResolvedTask,
        trajectory: &Trajectory,
    ) -> Result<Evaluation, TaskError>;
    /// The robust stage's component for the task's robustness options: the measure's
    /// variables, the rows that make them a lower bound of it, and `−w ·` them in the objective.
    fn component(&self, task: &ResolvedTask, spec: &Robustness) -> Arc<dyn Component>;
    /// Starting values of the component's variables in `guess` (the component reads them in
    /// [`Component::start`]), from the metric stage's evaluation at that trajectory.
    fn warm_start(&self, _guess: &mut Trajectory, _evaluation: &Evaluation, _spec: &Robustness) {}
}

/// A measure's exact evaluation along a trajectory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Evaluation {
    /// The value per knot (N for the SUF radius).
    pub value: Vec<f64>,
    /// Further per-knot results (name, one value per knot), written as `<name>.<column>`.
    pub columns: Vec<(String, Vec<f64>)>,
    /// The SUF radius's own detail per knot (its direction, the limit it meets, `K̄_λ`), where
    /// the measure is the SUF radius.
    pub suf: Option<Vec<KnotRobustness>>,
}

impl Evaluation {
    /// An evaluation with a value per knot and nothing else.
    pub fn new(value: Vec<f64>) -> Evaluation {
        Evaluation {
            value,
            ..Evaluation::default()
        }
    }

    /// The mean value over the knots.
    pub fn mean(&self) -> f64 {
        self.value.iter().sum::<f64>() / self.value.len().max(1) as f64
    }
}

/// The task's robustness measure (the SUF radius by default).
#[derive(Clone)]
pub struct Metric(pub Arc<dyn RobustnessMetric>);

impl Default for Metric {
    fn default() -> Metric {
        Metric(Arc::new(SufRadius))
    }
}

impl std::fmt::Debug for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.0.name())
    }
}

/// The radius `ρ` of the smallest unrejectable force on the CoM (Eq 29): exactly, a cone
/// program per knot (Eq 30 unsmoothed); in the robust stage [`SufRobustness`] (Eq 31).
pub struct SufRadius;

impl RobustnessMetric for SufRadius {
    fn name(&self) -> &str {
        "suf"
    }

    fn label(&self) -> &str {
        "SUF magnitude ρ (N)"
    }

    fn evaluate(&self, task: &ResolvedTask, tr: &Trajectory) -> Result<Evaluation, TaskError> {
        let suf = suf_radii(task, tr)?;
        Ok(Evaluation {
            value: suf.iter().map(|m| m.rho).collect(),
            columns: Vec::new(),
            suf: Some(suf),
        })
    }

    fn component(&self, _task: &ResolvedTask, spec: &Robustness) -> Arc<dyn Component> {
        Arc::new(SufRobustness::new(spec.clone()))
    }

    /// `K̄_λ` and `ρ` the exact ones; the slack `−sqrt(ε)`, which the smoothed rows need to
    /// meet them.
    fn warm_start(&self, guess: &mut Trajectory, evaluation: &Evaluation, spec: &Robustness) {
        let Some(suf) = &evaluation.suf else {
            return;
        };
        guess.robust = Some(RobustKnots {
            kbar: suf.iter().map(|m| m.kbar.clone()).collect(),
            rho: suf.iter().map(|m| m.rho).collect(),
            slack: vec![-spec.smoothing.sqrt(); suf.len()],
        });
    }
}

/// The exact SUF radius (Eq 29, a cone program per knot) along a trajectory, with the SUF
/// direction and the limit it meets per knot.
pub fn suf_radii(
    task: &ResolvedTask,
    trajectory: &Trajectory,
) -> Result<Vec<KnotRobustness>, TaskError> {
    use rayon::prelude::*;
    let problem = suf_problem(task);
    // One conic problem per knot, independent of the others: in parallel, then the first
    // error by knot, as one after the other.
    let per_knot: Vec<Result<KnotRobustness, TaskError>> = (0..task.times.len())
        .into_par_iter()
        .map(|k| {
            // The contacts that can carry a force at the knot (its stance points, less those
            // that lift off next under constant acceleration).
            let stance: Vec<bool> = (0..task.contacts.len())
                .map(|c| task.loaded(c, k))
                .collect();
            let knot = KnotState {
                q: &trajectory.q[k],
                u: &trajectory.u[k],
                lambda: &trajectory.lambda[k],
                stance: &stance,
            };
            suf_radius(&problem, &knot).map_err(|source| TaskError::Metric { knot: k, source })
        })
        .collect();
    per_knot.into_iter().collect()
}

/// The robot, contacts and limits of the task, as the robustness code needs them.
pub fn suf_problem(task: &ResolvedTask) -> SufProblem<'_> {
    SufProblem {
        model: &task.model,
        contacts: &task.contacts,
        friction: task.task.friction,
        torque_limit: &task.u_limit,
    }
}
