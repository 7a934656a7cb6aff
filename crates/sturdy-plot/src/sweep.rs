//! The plots of a weight sweep (Fig 3): the measure per knot for each weight, its mean against
//! the weight, and its mean against the effort of each optimum (the trade-off curve).

use crate::line::line_plot;
use crate::result::double_stance;
use sturdy_task::{sweep::Sweep, ResolvedTask};

/// Renders the sweep's plots: `(file name, SVG bytes)`: suf_per_weight.svg, mean_rho.svg and
/// pareto.svg.
pub fn render_sweep(task: &ResolvedTask, sweep: &Sweep) -> Result<Vec<(String, Vec<u8>)>, String> {
    let plotting = |e: crate::line::Error| format!("plotting: {e}");
    let names: Vec<String> = sweep
        .points
        .iter()
        .map(|p| format!("w_ρ = {}", p.weight))
        .collect();
    let series: Vec<(String, &Vec<f64>)> = names
        .iter()
        .cloned()
        .zip(sweep.points.iter().map(|p| &p.rho))
        .collect();
    let per_knot = line_plot(
        &format!("{} per weight (grey: double stance)", sweep.label),
        "time [s]",
        &sweep.label,
        &sweep.t,
        &series,
        &double_stance(task),
    )
    .map_err(plotting)?;
    // Fig 3: the mean against the weight, drawn over the weight axis.
    let w: Vec<f64> = sweep.points.iter().map(|p| p.weight).collect();
    let mean: Vec<f64> = sweep.points.iter().map(|p| p.mean_rho).collect();
    let fig3 = line_plot(
        "mean ρ per weight (Fig 3)",
        "w_ρ",
        &format!("mean {}", sweep.label),
        &w,
        &[("mean ρ".to_string(), &mean)],
        &[],
    )
    .map_err(plotting)?;
    // The trade-off a designer chooses from: the mean against the effort of each optimum.
    let mut front: Vec<(f64, f64)> = sweep
        .points
        .iter()
        .map(|p| (p.effort, p.mean_rho))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (effort, rho): (Vec<f64>, Vec<f64>) = front.into_iter().unzip();
    let pareto = line_plot(
        "mean ρ against effort, one point per w_ρ (Fig 3 as a trade-off)",
        "effort: time mean of Σ (u / u_limit)²",
        &format!("mean {}", sweep.label),
        &effort,
        &[("optima".to_string(), &rho)],
        &[],
    )
    .map_err(plotting)?;
    Ok(vec![
        ("suf_per_weight.svg".to_string(), per_knot.into_bytes()),
        ("mean_rho.svg".to_string(), fig3.into_bytes()),
        ("pareto.svg".to_string(), pareto.into_bytes()),
    ])
}
