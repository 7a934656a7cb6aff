//! Stick-figure snapshots of the robot (as the thesis's Figs 5, 9 and 13).

use crate::line::{Error, PALETTE, SIZE};
use plotters::prelude::*;
use sturdy_dynamics::{forward_kinematics, frame_placement, Data};
use sturdy_task::{ResolvedTask, ResultFile};

/// Stick figures: the robot's links (joint to joint, and to its contact points) seen from the
/// side (projected on the x-z plane) at evenly spaced knots, shifted apart when the robot does
/// not move much, with the contact forces as arrows (scaled: body weight = 0.5 m).
pub(crate) fn snapshots(
    task: &ResolvedTask,
    r: &ResultFile,
    count: usize,
) -> Result<String, Error> {
    let model = &task.model;
    let mut data = Data::<f64>::new(model);
    let n = r.trajectory.t.len();
    let knots: Vec<usize> = (0..count)
        .map(|i| i * (n - 1) / (count - 1).max(1))
        .collect();
    let travel = |axis: &str| {
        r.trajectory
            .q
            .get(axis)
            .map(|v| v[n - 1] - v[0])
            .unwrap_or(0.0)
            .abs()
    };
    // The view: from the side (x-z) for planar robots and for motions mostly along x; from the
    // front (y-z) for 3D motions mostly sideways.
    let side = model.is_planar() || travel("base_x") >= travel("base_y");
    let figures: Vec<Figure> = knots
        .iter()
        .map(|&k| figure(task, r, &mut data, k, side))
        .collect();
    draw(&figures, r, side, count)
}

/// A line segment in the view's plane, (horizontal, z) to (horizontal, z).
type Segment = ((f64, f64), (f64, f64));

/// The stick figure of one knot: its links and its contact forces.
struct Figure {
    knot: usize,
    segments: Vec<Segment>,
    arrows: Vec<Segment>,
}

/// The robot at knot `k`: each body's origin to its parent's and to its contact points, the
/// heaviest body to twice its centre of mass, and the contact forces as arrows; from the side
/// (x-z) or from the front (y-z).
fn figure(
    task: &ResolvedTask,
    r: &ResultFile,
    data: &mut Data<f64>,
    k: usize,
    side: bool,
) -> Figure {
    let model = &task.model;
    let horizontal = |v: &sturdy_spatial::Vec3<f64>| if side { v.x() } else { v.y() };
    let q: Vec<f64> = task
        .q_names
        .iter()
        .map(|name| r.trajectory.q.get(name).map(|v| v[k]).unwrap_or(0.0))
        .collect();
    forward_kinematics(model, data, &q);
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
    for point in &task.contacts {
        let p = frame_placement(model, data, point.frame).trans;
        if let Some(b) = model.frames[point.frame].body {
            let o = data.body_placements[b].trans;
            segs.push(((horizontal(&o), o.z()), (horizontal(&p), p.z())));
        }
    }
    // Forces at the contact points.
    let weight = model.total_mass() * 9.81;
    let mut arrows = Vec::new();
    for (c, point) in task.contacts.iter().enumerate() {
        let p = frame_placement(model, data, point.frame).act_point(&sturdy_spatial::Vec3::new(
            point.offset[0],
            point.offset[1],
            point.offset[2],
        ));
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
    Figure {
        knot: k,
        segments: segs,
        arrows,
    }
}

/// The figures side by side, spread out when the motion itself is short (standing).
fn draw(figures: &[Figure], r: &ResultFile, side: bool, count: usize) -> Result<String, Error> {
    let xs: Vec<f64> = figures
        .iter()
        .flat_map(|f| f.segments.iter().flat_map(|(a, b)| [a.0, b.0]))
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
        for (i, f) in figures.iter().enumerate() {
            let (k, segs, arrows) = (f.knot, &f.segments, &f.arrows);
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
                format!("t = {:.2} s", r.trajectory.t[k]),
                (xm - 0.15, top + 0.12),
                ("sans-serif", 14),
            )))?;
        }
        root.present()?;
    }
    Ok(svg)
}
