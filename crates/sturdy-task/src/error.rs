//! Errors of reading and resolving a task file.

use std::path::PathBuf;
use thiserror::Error;

/// A task that cannot be set up. Each names the file and the place.
#[derive(Debug, Error)]
pub enum TaskError {
    /// The file cannot be read.
    #[error("{path}: cannot read the file: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Not valid RON for the schema (syntax error, unknown field, wrong type).
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was found and what was expected.
        message: String,
    },
    /// A joint, frame or contact name that the robot or task does not have.
    #[error("{path}: {place}: no {what} named \"{name}\"{}", suggest(.candidates))]
    UnknownName {
        /// The file.
        path: PathBuf,
        /// Where in the task (e.g. `final.joints`).
        place: String,
        /// "joint", "frame", "contact", "actuated joint".
        what: &'static str,
        /// The name given.
        name: String,
        /// The closest valid names.
        candidates: Vec<String>,
    },
    /// The URDF cannot be loaded.
    #[error("{path}: robot: {source}")]
    Model {
        /// The task file.
        path: PathBuf,
        /// The model error (names the URDF file).
        source: sturdy_model::ModelError,
    },
    /// A value that is out of its domain or inconsistent with others.
    #[error("{path}: {place}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Where in the task.
        place: String,
        /// What is wrong.
        message: String,
    },
    /// The robustness metric's cone program failed.
    #[error("robustness metric at knot {knot}: {source}")]
    Metric {
        /// The knot.
        knot: usize,
        /// What the conic solver said.
        source: sturdy_robust::RobustError,
    },
}

fn suggest(c: &[String]) -> String {
    if c.is_empty() {
        String::new()
    } else {
        format!(" (closest: {})", c.join(", "))
    }
}

/// The valid names closest to `name` (Jaro-Winkler similarity), best first, at most three.
pub fn closest(name: &str, valid: &[String]) -> Vec<String> {
    let mut scored: Vec<(f64, &String)> = valid
        .iter()
        .map(|v| (strsim::jaro_winkler(name, v), v))
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0));
    scored.into_iter().take(3).map(|(_, v)| v.clone()).collect()
}
