//! The plots of a result: joint angles, joint torques, contact forces with the stance phases
//! shaded, the robustness measure, and the stick-figure snapshots.

use crate::line::{line_plot, Error, PALETTE, SIZE};
use crate::snapshots::snapshots;
use plotters::prelude::*;
use sturdy_task::{results::Named, ResolvedTask, ResultFile};

/// Time intervals in which contact `c` is in stance.
fn stance_intervals(task: &ResolvedTask, c: usize) -> Vec<(f64, f64)> {
    task.schedule
        .phases(c)
        .into_iter()
        .map(|(a, b)| (task.times[a], task.times[b]))
        .collect()
}

/// Time intervals in which contact points on two or more bodies are in stance (double stance).
pub fn double_stance(task: &ResolvedTask) -> Vec<(f64, f64)> {
    let n = task.times.len();
    let double: Vec<bool> = (0..n)
        .map(|k| {
            let mut bodies: Vec<Option<usize>> = Vec::new();
            for (c, p) in task.contacts.iter().enumerate() {
                let b = p.on_body(&task.model).0;
                if task.schedule.in_stance(c, k) && !bodies.contains(&b) {
                    bodies.push(b);
                }
            }
            bodies.len() >= 2
        })
        .collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < n {
        if double[k] {
            let start = k;
            while k + 1 < n && double[k + 1] {
                k += 1;
            }
            out.push((task.times[start], task.times[k]));
        }
        k += 1;
    }
    out
}

/// Contact forces: one panel per contact point, its stance phases shaded.
fn contact_forces(task: &ResolvedTask, r: &ResultFile) -> Result<String, Error> {
    let mut svg = String::new();
    let nc = task.contacts.len();
    {
        let root =
            SVGBackend::with_string(&mut svg, (SIZE.0, 220 * nc as u32 + 40)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled("contact forces (stance shaded)", ("sans-serif", 22))?;
        let panels = root.split_evenly((nc, 1));
        let t = &r.trajectory.t;
        let t_end = t.last().copied().unwrap_or(1.0);
        let axes = sturdy_contact::force_axes(&task.model);
        for (c, panel) in panels.iter().enumerate() {
            let name = &task.contacts[c].name;
            let cols: Vec<(&str, &Vec<f64>)> = axes
                .iter()
                .filter_map(|a| {
                    r.trajectory
                        .lambda
                        .get(&format!("{name}.{a}"))
                        .map(|v| (*a, v))
                })
                .collect();
            let hi = cols
                .iter()
                .flat_map(|(_, v)| v.iter())
                .fold(1.0f64, |m, &x| m.max(x))
                * 1.05;
            let lo = cols
                .iter()
                .flat_map(|(_, v)| v.iter())
                .fold(0.0f64, |m, &x| m.min(x))
                * 1.05;
            let mut chart = ChartBuilder::on(panel)
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(70)
                .caption(name.as_str(), ("sans-serif", 16))
                .build_cartesian_2d(0.0..t_end, lo..hi)?;
            chart
                .configure_mesh()
                .y_desc("force [N]")
                .light_line_style(WHITE.mix(0.0))
                .draw()?;
            for (a, b) in stance_intervals(task, c) {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(a, lo), (b, hi)],
                    RGBColor(200, 200, 200).mix(0.35).filled(),
                )))?;
            }
            for (i, (axis, v)) in cols.iter().enumerate() {
                let color = PALETTE[i];
                chart
                    .draw_series(LineSeries::new(
                        t.iter().copied().zip(v.iter().copied()),
                        color.stroke_width(2),
                    ))?
                    .label(format!("λ_{axis}"))
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
        root.present()?;
    }
    Ok(svg)
}

fn named_series(named: &Named<Vec<f64>>, skip_base: bool) -> Vec<(String, &Vec<f64>)> {
    named
        .0
        .iter()
        .filter(|(n, _)| !(skip_base && n.starts_with("base_")))
        .map(|(n, v)| (n.clone(), v))
        .collect()
}

/// Renders every plot of a result: `(file name, SVG bytes)`.
pub fn render(task: &ResolvedTask, r: &ResultFile) -> Result<Vec<(String, Vec<u8>)>, String> {
    let t = &r.trajectory.t;
    let any_stance: Vec<(f64, f64)> = Vec::new();
    let mut out = Vec::new();
    let mut add = |name: &str, svg: Result<String, Error>| -> Result<(), String> {
        out.push((
            name.to_string(),
            svg.map_err(|e| format!("{name}: {e}"))?.into_bytes(),
        ));
        Ok(())
    };
    add(
        "joint_angles.svg",
        line_plot(
            "joint angles",
            "time [s]",
            "angle [rad] / position [m]",
            t,
            &named_series(&r.trajectory.q, false),
            &any_stance,
        ),
    )?;
    if !r.trajectory.u.0.is_empty() {
        add(
            "torques.svg",
            line_plot(
                "joint torques",
                "time [s]",
                "torque [N m]",
                t,
                &named_series(&r.trajectory.u, false),
                &any_stance,
            ),
        )?;
    }
    if !task.contacts.is_empty() {
        add("contact_forces.svg", contact_forces(task, r))?;
    }
    if let Some(rob) = &r.robustness.as_ref().filter(|rob| rob.metric == "suf") {
        let mut series = vec![("SUF magnitude (exact ρ)".to_string(), &rob.rho_exact)];
        if let Some(rho) = &rob.rho {
            series.push(("ρ of the robust NLP".to_string(), rho));
        }
        add(
            "suf.svg",
            line_plot(
                "smallest unrejectable force (grey: double stance)",
                "time [s]",
                "force [N]",
                t,
                &series,
                &double_stance(task),
            ),
        )?;
    } else if let Some(rob) = &r.robustness {
        // Another measure: its exact value and its own columns, on its label's axis.
        let mut series = vec![(format!("{} (exact)", rob.metric), &rob.rho_exact)];
        series.extend(rob.columns.0.iter().map(|(n, c)| (n.clone(), c)));
        add(
            &format!("{}.svg", rob.metric),
            line_plot(
                &format!("robustness: {} (grey: double stance)", rob.metric),
                "time [s]",
                &rob.label,
                t,
                &series,
                &double_stance(task),
            ),
        )?;
    }
    // Side view (x-z plane): exact for planar robots, a projection for 3D ones.
    add("snapshots.svg", snapshots(task, r, 5))?;
    Ok(out)
}
