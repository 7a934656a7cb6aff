//! # sturdy-task
//!
//! Task files (RON) in, verified trajectories out. [`load_task`] reads and validates a task
//! (every name checked against the robot, with the closest valid names on a typo) into a
//! [`ResolvedTask`]; [`solve_task`] transcribes it (Eq 9 of the thesis: implicit inverse
//! dynamics, constant acceleration over each interval by default, stabilised contact rows) and
//! solves it; [`ResultFile`] holds what is
//! written to result.json and trajectory.csv; [`verify`] checks a trajectory with the f64
//! dynamics, independently of the traced path.
//!
//! ```no_run
//! let task = sturdy_task::load_task("tasks/stand_shift.ron").unwrap();
//! let outcome = sturdy_task::solve_task(&task).unwrap();
//! assert!(outcome.converged());
//! let report = sturdy_task::verify(&task, &outcome.trajectory);
//! println!("worst dynamics residual {:.1e}", report.dynamics);
//! ```
#![warn(missing_docs)]
// `!(x > 0.0)` rejects NaN as well: the task validation wants exactly that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops over knots and contacts read like the formulas.
#![allow(clippy::needless_range_loop)]

mod builder;
mod disturb;
mod error;
mod formulation;
mod guess;
mod metric;
mod resolve;
mod results;
mod schema;
mod solve;
mod sweep;

mod verify;

pub use builder::TaskBuilder;
pub use disturb::{
    feasibility_replan, largest_push, largest_push_nlp, reject, replan_task, BisectionStep,
    FeasibilityCheck, LargestPush, Push, PushDuration, PushNlp, Reaction, Rejection, Replanned,
    Strategy, VERIFIED_TOLERANCE,
};
pub use error::{closest, TaskError};
pub use formulation::{
    time_weights, Blocks, BoundaryConditions, Build, Collocation, Component, Components, Contacts,
    Dynamics, Effort, FirstKnot, Formulation, PointBlocks, PointBounds, PushMagnitude, Quantity,
    Rate, RobustBlocks, Solved, SufRobustness, Tracking,
};
pub use guess::{initial_guess, RobustKnots, Trajectory};
pub use metric::{suf_problem, suf_radii, Evaluation, Metric, RobustnessMetric, SufRadius};
pub use resolve::{
    load_task, parse_task, resolve, resolve_model, MaximisePush, Replan, ResolvedCondition,
    ResolvedTask,
};
pub use results::{
    read_trajectory, write_files, CheckReport, Columns, Named, ResolvedBounds, ResultFile,
    RobotInfo, RobustnessColumns,
};
pub use schema::*;
pub use solve::{
    build, extract, metric_stage, nlp_size, robustness_metric, solve_nominal, solve_robust_from,
    solve_task, NlpSize, Outcome, StageReport,
};
pub use sweep::{effort, sweep_weights, Sweep, SweepPoint};
pub use verify::{roughness, verify, CheckFailure, Limits, Verification, LIMITS, ROUGHNESS_LIMIT};
