//! Two terms a researcher adds to sturdy without changing a line of it, through its public API:
//!
//! - [`ComHeight`], a running cost `w (c_z(q) − target)²` on the CoM height, with the CoM
//!   height as a result column: [`sturdy_task::ResolvedTask::add_component`] puts it into
//!   every NLP made from the task (each stage of the robust pipeline, each sweep point, each
//!   re-plan);
//! - [`CaptureMargin`], the capture-point margin as the robustness measure in place of the SUF
//!   radius ([`sturdy_task::ResolvedTask::set_metric`]): its exact value per knot for the metric
//!   stage, and [`CaptureMarginTerm`], its margin variable with the rows that bound it and
//!   `−w m` in the objective, for the robust stage.
//!
//! [`run`] takes a task through the three-stage pipeline, a weight sweep and a re-plan with both,
//! and writes each one's result files and plots (`cargo run --release -p custom-terms`).

mod capture;
mod com_height;
mod run;

pub use capture::{CaptureMargin, CaptureMarginTerm};
pub use com_height::{com_heights, ComHeight};
pub use run::{custom_task, run, Summary, COM_DROP, COM_WEIGHT, MARGIN_WEIGHT, SWEEP_WEIGHTS};
