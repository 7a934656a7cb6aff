//! `cargo run --release -p custom-terms [TASK.ron] [OUT]`: [`custom_terms::run`] on
//! tasks/stand_shift_robust.ron (default), results in results/custom_terms (default).

use std::path::PathBuf;

fn main() {
    let mut args = std::env::args().skip(1);
    let task = PathBuf::from(args.next().unwrap_or("tasks/stand_shift_robust.ron".into()));
    let out = PathBuf::from(args.next().unwrap_or("results/custom_terms".into()));
    match custom_terms::run(&task, &out) {
        Ok(s) => {
            let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
            let margin =
                |o: &sturdy_task::Outcome| o.metric.as_ref().map_or(f64::NAN, |m| m.mean());
            println!(
                "pipeline: {} ({} stages), mean capture margin {:.4} m, mean CoM height {:.4} m",
                s.pipeline.status,
                s.pipeline.stages.len(),
                margin(&s.pipeline),
                mean(&custom_terms::com_heights(
                    &s.task,
                    &s.pipeline.trajectory.q
                ))
            );
            for p in &s.sweep.points {
                println!(
                    "sweep: w = {:<4} {} mean margin {:.4} m, effort {:.4}",
                    p.weight, p.status, p.mean_rho, p.effort
                );
            }
            println!(
                "re-plan after {:?} N at knot {}: {}, mean margin {:.4} m",
                s.push.force,
                s.push.knot,
                s.replan.outcome.status,
                margin(&s.replan.outcome)
            );
            for f in &s.files {
                println!("  {}", f.display());
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
