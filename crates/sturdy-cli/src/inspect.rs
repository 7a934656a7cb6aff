//! `sturdy inspect ROBOT.urdf`: what was loaded, in a form a new user can check.

use std::fmt::Write;
use std::path::Path;
use sturdy_model::{load_urdf_file, FrameKind, JointKind, Model, ModelOptions};
use sturdy_spatial::Axis;

pub fn run(path: &Path, options: ModelOptions) -> Result<(), String> {
    let model = load_urdf_file(path, options).map_err(|e| e.to_string())?;
    say!("{}", report(&model, path).trim_end());
    Ok(())
}

fn axis_text(a: &Axis) -> String {
    let u = a.unit();
    format!("({:+.3}, {:+.3}, {:+.3})", u.0[0], u.0[1], u.0[2])
}

fn range(lo: f64, up: f64) -> String {
    if lo.is_finite() || up.is_finite() {
        format!("[{lo:.4}, {up:.4}]")
    } else {
        "unlimited".into()
    }
}

/// The kinematic tree, one joint a line, indented by depth (bodies are in depth-first order, so
/// index order is the tree's); beyond 32 levels the depth is written as a number.
fn tree(model: &Model, out: &mut String) {
    let mut depth = vec![0usize; model.nbodies()];
    for (i, j) in model.joints.iter().enumerate() {
        depth[i] = j.parent.map_or(0, |p| depth[p] + 1);
        let indent = match depth[i] {
            d if d < 32 => "  ".repeat(d + 1),
            d => format!("{}[depth {d}] ", "  ".repeat(33)),
        };
        let _ = writeln!(
            out,
            "{indent}{} --[{} {}]--> {}",
            j.parent.map_or("world", |p| model.bodies[p].name.as_str()),
            j.kind.name(),
            j.name,
            model.bodies[i].name
        );
    }
}

/// The whole report as text.
pub fn report(model: &Model, path: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "robot \"{}\" from {}", model.name, path.display());
    let _ = writeln!(
        s,
        "  nq = {}, nv = {}, bodies = {}, actuated dofs = {}, planar = {}",
        model.nq,
        model.nv,
        model.nbodies(),
        model.actuated_dofs().len(),
        if model.is_planar() {
            "yes (x-z plane, planar fast path)"
        } else {
            "no"
        }
    );
    let _ = writeln!(
        s,
        "  total mass = {:.4} kg (moving bodies){}",
        model.total_mass(),
        if model.world_mass > 0.0 {
            format!(
                ", plus {:.4} kg fixed to the world (root link \"{}\")",
                model.world_mass, model.root_link
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(s, "\nkinematic tree (root link \"{}\"):", model.root_link);
    tree(model, &mut s);
    let _ = writeln!(s, "\njoints (q index, v index):");
    let _ = writeln!(
        s,
        "  {:<18} {:<11} {:>3} {:>3}  {:<26} {:<20} {:>9} {:>9}  actuation",
        "name", "kind", "q", "v", "axis", "position range", "velocity", "effort"
    );
    for j in &model.joints {
        let axis = j.kind.axis().map_or("-".into(), |a| axis_text(&a));
        let pos = if j.kind == JointKind::FreeFlyer {
            "unlimited".into()
        } else {
            range(j.lower[0], j.upper[0])
        };
        let vel = if j.velocity_limit[0].is_finite() {
            format!("{:.3}", j.velocity_limit[0])
        } else {
            "-".into()
        };
        let eff = if j.actuated {
            format!("{:.3}", j.effort_limit[0])
        } else {
            "-".into()
        };
        let act = match j.follows {
            Some(f) => format!(
                "follows {} (x {} + {})",
                model.joints[f.joint].name, f.multiplier, f.offset
            ),
            None if j.actuated => "actuated".into(),
            None => "passive".into(),
        };
        let _ = writeln!(
            s,
            "  {:<18} {:<11} {:>3} {:>3}  {:<26} {:<20} {:>9} {:>9}  {}",
            j.name,
            j.kind.name(),
            j.idx_q,
            j.idx_v,
            axis,
            pos,
            vel,
            eff,
            act
        );
    }
    let _ = writeln!(
        s,
        "\nbodies (inertia about the body frame; fixed children lumped in):"
    );
    let _ = writeln!(
        s,
        "  {:<18} {:>9}  {:<30} inertia at CoM [kg m^2] (xx yy zz)",
        "name", "mass [kg]", "centre of mass [m]"
    );
    for b in &model.bodies {
        let c = b.inertia.com();
        let i = b.inertia.inertia_at_com();
        let _ = writeln!(
            s,
            "  {:<18} {:>9.4}  ({:+.4}, {:+.4}, {:+.4})    {:.5} {:.5} {:.5}",
            b.name, b.inertia.mass, c.0[0], c.0[1], c.0[2], i.0[0][0], i.0[1][1], i.0[2][2]
        );
    }
    let _ = writeln!(s, "\nframes:");
    for f in &model.frames {
        let kind = match f.kind {
            FrameKind::Body => "body",
            FrameKind::Fixed => "fixed",
            FrameKind::Root => "root",
        };
        let on = f.body.map_or("world", |b| model.bodies[b].name.as_str());
        let p = f.placement.trans;
        let _ = writeln!(
            s,
            "  {:<18} {:<6} on {:<16} at ({:+.4}, {:+.4}, {:+.4})",
            f.name, kind, on, p.0[0], p.0[1], p.0[2]
        );
    }
    s
}
