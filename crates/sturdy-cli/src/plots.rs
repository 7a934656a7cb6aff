//! Plots of a result, as SVG rendered in memory (so that they are written atomically with
//! the other result files): joint angles, joint torques, contact forces with the stance phases
//! shaded, and stick-figure snapshots of the robot (as the thesis's Figs 5, 9 and 13).

use plotters::prelude::*;
use sturdy_dynamics::{forward_kinematics, frame_placement, Data};
use sturdy_task::{Named, ResolvedTask, ResultFile};

const SIZE: (u32, u32) = (900, 520);
const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

type Error = Box<dyn std::error::Error>;

/// Line plot of named series over time; `shade` marks time intervals (stance) per series
/// group as a light band under the curves.
pub(crate) fn line_plot(
    title: &str,
    x_label: &str,
    y_label: &str,
    t: &[f64],
    series: &[(String, &Vec<f64>)],
    shade: &[(f64, f64)],
) -> Result<String, Error> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let (mut lo, mut hi) = series
            .iter()
            .flat_map(|(_, v)| v.iter())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        if !lo.is_finite() || !hi.is_finite() {
            (lo, hi) = (-1.0, 1.0);
        }
        let pad = ((hi - lo) * 0.05).max(1e-9);
        let (lo, hi) = (lo - pad, hi + pad);
        let t_end = t.last().copied().unwrap_or(1.0);
        let t_start = t.first().copied().unwrap_or(0.0).min(0.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(t_start..t_end, lo..hi)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        for &(a, b) in shade {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(a, lo), (b, hi)],
                RGBColor(200, 200, 200).mix(0.35).filled(),
            )))?;
        }
        for (i, (name, v)) in series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    t.iter().copied().zip(v.iter().copied()),
                    color.stroke_width(2),
                ))?
                .label(name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
        root.present()?;
    }
    Ok(svg)
}

/// Time intervals in which contact `c` is in stance.
fn stance_intervals(task: &ResolvedTask, c: usize) -> Vec<(f64, f64)> {
    task.schedule
        .phases(c)
        .into_iter()
        .map(|(a, b)| (task.times[a], task.times[b]))
        .collect()
}

/// Time intervals in which contact points on two or more bodies are in stance (double stance).
pub(crate) fn double_stance(task: &ResolvedTask) -> Vec<(f64, f64)> {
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

/// Stick figures: the robot's links (joint to joint, and to its contact points) seen from the
/// side (projected on the x-z plane) at evenly spaced knots, shifted apart when the robot does not move much, with the
/// contact forces as arrows (scaled: body weight = 0.5 m).
fn snapshots(task: &ResolvedTask, r: &ResultFile, count: usize) -> Result<String, Error> {
    let model = &task.model;
    let mut data = Data::<f64>::new(model);
    let n = r.trajectory.t.len();
    let knots: Vec<usize> = (0..count)
        .map(|i| i * (n - 1) / (count - 1).max(1))
        .collect();
    let q_at = |k: usize| -> Vec<f64> {
        task.q_names
            .iter()
            .map(|name| r.trajectory.q.get(name).map(|v| v[k]).unwrap_or(0.0))
            .collect()
    };
    let travel = |axis: &str| {
        r.trajectory
            .q
            .get(axis)
            .map(|v| v[n - 1] - v[0])
            .unwrap_or(0.0)
            .abs()
    };
    let side = model.is_planar() || travel("base_x") >= travel("base_y");
    // The view: from the side (x-z) for planar robots and for motions mostly along x; from the
    // front (y-z) for 3D motions mostly sideways.
    let horizontal = |v: &sturdy_spatial::Vec3<f64>| if side { v.x() } else { v.y() };
    // Segments per knot: each body's origin to its parent's, and to its contact points.
    let mut figures = Vec::new();
    for &k in &knots {
        let q = q_at(k);
        forward_kinematics(model, &mut data, &q);
        let mut segs = Vec::new();
        for (b, j) in model.joints.iter().enumerate() {
            let p = data.body_placements[b].trans;
            if let Some(parent) = j.parent {
                let pp = data.body_placements[parent].trans;
                segs.push(((horizontal(&pp), pp.z()), (horizontal(&p), p.z())));
            }
        }
        // The heaviest body (the trunk in a humanoid) from its origin to twice its centre of
        // mass, so that the upper body shows.
        if let Some((b, body)) = model
            .bodies
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.inertia.mass.total_cmp(&b.1.inertia.mass))
        {
            let c = body.inertia.com();
            let x = &data.body_placements[b];
            let tip = x.act_point(&sturdy_spatial::Vec3::new(
                2.0 * c.x(),
                2.0 * c.y(),
                2.0 * c.z(),
            ));
            segs.push((
                (horizontal(&x.trans), x.trans.z()),
                (horizontal(&tip), tip.z()),
            ));
        }
        for (c, point) in task.contacts.iter().enumerate() {
            let x = frame_placement(model, &data, point.frame);
            let p = x.trans;
            if let Some(b) = model.frames[point.frame].body {
                let o = data.body_placements[b].trans;
                segs.push(((horizontal(&o), o.z()), (horizontal(&p), p.z())));
            }
            let _ = c;
        }
        // Forces at the contact points.
        let weight = model.total_mass() * 9.81;
        let mut arrows = Vec::new();
        for (c, point) in task.contacts.iter().enumerate() {
            let p = frame_placement(model, &data, point.frame).act_point(
                &sturdy_spatial::Vec3::new(point.offset[0], point.offset[1], point.offset[2]),
            );
            let get = |a: &str| {
                r.trajectory
                    .lambda
                    .get(&format!("{}.{a}", point.name))
                    .map(|v| v[k])
                    .unwrap_or(0.0)
            };
            let (fx, fz) = (get(if side { "x" } else { "y" }), get("z"));
            if task.schedule.in_stance(c, k) && (fx.abs() + fz.abs()) > 1e-6 {
                arrows.push((
                    (horizontal(&p), p.z()),
                    (
                        horizontal(&p) + 0.5 * fx / weight,
                        p.z() + 0.5 * fz / weight,
                    ),
                ));
            }
        }
        figures.push((k, segs, arrows));
    }
    // Spread the figures out when the motion itself is short (standing).
    let xs: Vec<f64> = figures
        .iter()
        .flat_map(|(_, s, _)| s.iter().flat_map(|(a, b)| [a.0, b.0]))
        .collect();
    let (x_min, x_max) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let spread = if x_max - x_min < 0.5 * count as f64 {
        0.8
    } else {
        0.0
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (SIZE.0, 420)).into_drawing_area();
        root.fill(&WHITE)?;
        let width = (x_max - x_min) + spread * (count as f64 - 1.0) + 0.6;
        let height = 2.1;
        let x0 = x_min - 0.3;
        let scale = (width / SIZE.0 as f64).max(height / 380.0);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                if side {
                    "snapshots, side view (contact forces: body weight = 0.5 m)"
                } else {
                    "snapshots, front view (contact forces: body weight = 0.5 m)"
                },
                ("sans-serif", 20),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x0 + scale * SIZE.0 as f64, -0.1..-0.1 + scale * 380.0)?;
        chart
            .configure_mesh()
            .x_desc(if side { "x [m]" } else { "y [m]" })
            .y_desc("z [m]")
            .light_line_style(WHITE.mix(0.0))
            .draw()?;
        chart.draw_series(std::iter::once(PathElement::new(
            vec![(x0, 0.0), (x0 + scale * SIZE.0 as f64, 0.0)],
            BLACK.stroke_width(1),
        )))?;
        for (i, (k, segs, arrows)) in figures.iter().enumerate() {
            let dx = spread * i as f64;
            let color = PALETTE[i % PALETTE.len()];
            for (a, b) in segs {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(a.0 + dx, a.1), (b.0 + dx, b.1)],
                    color.stroke_width(3),
                )))?;
            }
            for (a, b) in arrows {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(a.0 + dx, a.1), (b.0 + dx, b.1)],
                    RED.stroke_width(1),
                )))?;
            }
            let top = segs.iter().map(|(a, b)| a.1.max(b.1)).fold(0.0, f64::max);
            let xm = segs.first().map(|(a, _)| a.0).unwrap_or(0.0) + dx;
            chart.draw_series(std::iter::once(Text::new(
                format!("t = {:.2} s", r.trajectory.t[*k]),
                (xm - 0.15, top + 0.12),
                ("sans-serif", 14),
            )))?;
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
