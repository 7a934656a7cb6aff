//! `sturdy sweep`: the weight sweep of Fig 3, with a progress bar.

use crate::plots::{double_stance, line_plot};
use crate::solve::{backend, check_out_folder, default_out};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use sturdy_nlp::Status;
use sturdy_task::{load_task, sweep_weights, write_files};

pub fn run(
    path: &Path,
    weights: &[f64],
    out: Option<PathBuf>,
    backend_name: &str,
) -> Result<bool, String> {
    let backend = backend(backend_name)?;
    let task = load_task(path).map_err(|e| e.to_string())?;
    if task.contacts.is_empty() {
        return Err(format!("{}: a sweep of w_ρ needs contacts", path.display()));
    }
    if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
        return Err(format!("--weights: {w} is not a non-negative weight"));
    }
    let dir = out.unwrap_or_else(|| default_out(&task).join("sweep"));
    check_out_folder(&dir)?;
    let bar = ProgressBar::new(weights.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} weights, {elapsed}")
            .map_err(|e| e.to_string())?
            .progress_chars("=> "),
    );
    bar.set_message(format!("{}: sweep", task.task.name));
    let t0 = std::time::Instant::now();
    let sweep = sweep_weights(&task, weights, backend, &|p| {
        let line = format!(
            "  w_ρ = {:<5}: {} {}, mean ρ {:.2} N, effort {:.4}{}",
            p.weight,
            p.status,
            p.stage
                .as_ref()
                .map(|s| format!("after {} iterations in {:.2} s", s.iterations, s.solve_time))
                .unwrap_or_else(|| "(the non-robust trajectory)".into()),
            p.mean_rho,
            p.effort,
            if p.passed { "" } else { ", check FAILED" }
        );
        if bar.is_hidden() {
            eprintln!("{line}");
        } else {
            bar.println(line);
        }
        bar.inc(1);
    })
    .map_err(|e| e.to_string())?;
    bar.finish_and_clear();
    let mut table = String::from("weight,status,iterations,solve_time,mean_rho,effort,check\n");
    for p in &sweep.points {
        let (it, time) = p
            .stage
            .as_ref()
            .map(|s| (s.iterations.to_string(), format!("{}", s.solve_time)))
            .unwrap_or_default();
        let check = if p.passed { "passed" } else { "failed" };
        table.push_str(&format!(
            "{},{},{it},{time},{},{},{check}\n",
            p.weight, p.status, p.mean_rho, p.effort
        ));
    }
    let mut per_knot = String::from("t");
    for p in &sweep.points {
        per_knot.push_str(&format!(",rho_w{}", p.weight));
    }
    per_knot.push('\n');
    for k in 0..sweep.t.len() {
        per_knot.push_str(&format!("{}", sweep.t[k]));
        for p in &sweep.points {
            per_knot.push_str(&format!(",{}", p.rho[k]));
        }
        per_knot.push('\n');
    }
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
    let suf = line_plot(
        "SUF magnitude per weight (grey: double stance)",
        "time [s]",
        "force [N]",
        &sweep.t,
        &series,
        &double_stance(&task),
    )
    .map_err(|e| format!("plotting: {e}"))?;
    // Fig 3: mean ρ against the weight, drawn over the weight axis.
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
    .map_err(|e| format!("plotting: {e}"))?;
    // The trade-off a designer chooses from: mean ρ against the effort of each optimum.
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
    .map_err(|e| format!("plotting: {e}"))?;
    let files = vec![
        (
            "sweep.json".to_string(),
            serde_json::to_vec_pretty(&sweep).map_err(|e| e.to_string())?,
        ),
        ("sweep.csv".to_string(), table.clone().into_bytes()),
        ("suf_per_weight.csv".to_string(), per_knot.into_bytes()),
        ("suf_per_weight.svg".to_string(), suf.into_bytes()),
        ("mean_rho.svg".to_string(), fig3.into_bytes()),
        ("pareto.svg".to_string(), pareto.into_bytes()),
    ];
    let written = write_files(&dir, &files).map_err(|e| format!("{}: {e}", dir.display()))?;
    print!("{table}");
    println!(
        "sweep of {} weights in {:.2} s; results in {}:",
        weights.len(),
        t0.elapsed().as_secs_f64(),
        dir.display()
    );
    for w in &written {
        println!("  {}", w.display());
    }
    Ok(sweep
        .points
        .iter()
        .all(|p| p.passed && matches!(p.status, Status::Optimal | Status::Acceptable)))
}
