//! Plots of a result (SVG, rendered in memory so that they are written with the other files).

use sturdy_task::{ResolvedTask, ResultFile};

pub fn render(
    _task: &ResolvedTask,
    _result: &ResultFile,
) -> Result<Vec<(String, Vec<u8>)>, String> {
    Ok(Vec::new())
}
