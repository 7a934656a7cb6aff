//! # sturdy-plot
//!
//! The figures of a result and of a weight sweep, as SVG rendered in memory (so that they are
//! written atomically with the other result files, `sturdy_task::write_files`): joint angles,
//! torques, contact forces with the stance phases shaded, the robustness measure over time, the
//! stick-figure snapshots (as the thesis's Figs 5, 9 and 13), and Fig 3's sweep plots. The
//! `sturdy` command writes them; a library user gets the same with [`render`] and
//! [`render_sweep`].
#![warn(missing_docs)]

mod line;
mod result;
mod snapshots;
mod sweep;

pub use line::{line_plot, Error};
pub use result::{double_stance, render};
pub use sweep::render_sweep;
