//! The contact rows (Eq 7, 8): stance points at height 0 (7a) and held in place (the position
//! form of 7b), swing points above the clearance (7c), the friction cone on every loaded
//! contact (8), the held components' accelerations at each stance phase's first knot, the
//! stance velocities under [`crate::schema::ContactRows::Stabilized`], and their Hermite-Simpson
//! midpoint counterparts.

use super::selection::{axes_label, component_points, ContactSelection};
use super::{zeros, Build, Component, PointBlocks};
use crate::schema::{ContactRows, Scheme};
use crate::task::ResolvedTask;
use sturdy_ad::Var;
use sturdy_contact::{contact_positions, friction_cone};
use sturdy_dynamics::Data;
use sturdy_transcription::{hold_difference, Block, Term, Transcription};

/// The contact rows and friction cones.
pub struct Contacts;

impl Component for Contacts {
    fn name(&self) -> &str {
        "contacts"
    }

    fn add(&self, b: &mut Build) {
        let p = b.blocks.knot;
        contact_terms(&mut b.tr, b.task, p.q, p.lambda, &b.selection);
        if let Some(m) = b.blocks.mid {
            midpoint_contact_terms(&mut b.tr, b.task, p.q, m, &b.selection);
        }
    }
}

/// The contact rows of [`select_contact_rows`]: heights in stance, heights above the swing
/// clearance in swing, holds, friction cones, the held components' accelerations at the first
/// knot of each stance phase, and, [`crate::schema::ContactRows::Stabilized`], zero stance velocities.
fn contact_terms(
    tr: &mut Transcription,
    task: &ResolvedTask,
    q: Block,
    lambda: Option<Block>,
    selection: &ContactSelection,
) {
    let model = &task.model;
    let n = task.times.len();
    let nc = task.contacts.len();
    let planar = task.force_dim() == 2;
    let stance = |c: usize, k: usize| task.schedule.in_stance(c, k);
    let (height_knots, holds) = (&selection.height_knots, &selection.holds);
    for c in 0..task.contacts.len() {
        let height = height_term(tr, task, c, q, "height");
        tr.add_constraints(
            height,
            &height_knots[c],
            |_| vec![],
            |_| (vec![0.0], vec![0.0]),
        );
        let swing: Vec<usize> = (0..n).filter(|&k| !stance(c, k)).collect();
        tr.add_constraints(
            height,
            &swing,
            |_| vec![],
            |k| {
                let least = task.swing_height(c, k).unwrap_or(0.0);
                (vec![least], vec![f64::INFINITY])
            },
        );
        if let Some(lb) = lambda {
            let cone = cone_term(tr, task, c, lb, "friction_cone");
            let on: Vec<usize> = (0..n).filter(|&k| task.loaded(c, k)).collect();
            let rows = if planar { 2 } else { 4 };
            tr.add_constraints(
                cone,
                &on,
                |_| vec![],
                |_| (vec![f64::NEG_INFINITY; rows], vec![0.0; rows]),
            );
        }
    }
    // At the first knot of each stance phase, the held components of the point's acceleration
    // are zero. The trapezoidal rule only sees a_k + a_{k+1}, so without these rows forces and
    // accelerations may alternate from knot to knot along the contact directions at no cost
    // but the small w_λ one (a nearly flat valley of the NLP); one row per held component and
    // phase fixes that mode's amplitude at the phase start without over-determining anything.
    let v = tr.layout().block("v").expect("the v block");
    let a = tr.layout().block("a").expect("the a block");
    let mut accel: std::collections::BTreeMap<(usize, Vec<usize>), Vec<usize>> = Default::default();
    // Constant acceleration has no such mode: there the rows would over-determine.
    let free_mode = task.task.scheme != Scheme::ConstantAcceleration;
    for c in (0..nc).filter(|_| free_mode) {
        for (first, last) in task.schedule.phases(c) {
            // A phase that lasts to a final rest has the mode pinned there already (a = 0).
            if last == first || (last == n - 1 && task.task.final_.at_rest) {
                continue;
            }
            let mut comps: Vec<usize> = holds
                .iter()
                .filter(|((hc, _), ks)| *hc == c && ks.contains(&first))
                .flat_map(|((_, axes), _)| axes.clone())
                .collect();
            if height_knots[c].contains(&first) {
                comps.push(2);
            }
            comps.sort_unstable();
            if !comps.is_empty() {
                accel.entry((c, comps)).or_default().push(first);
            }
        }
    }
    for ((c, comps), knots) in accel {
        let one = [task.contacts[c].clone()];
        let name = format!(
            "{}.stance_acceleration_{}",
            task.contacts[c].name,
            axes_label(&comps)
        );
        let term = tr.add_term(Term::trace(
            &name,
            tr.layout(),
            &[(0, q), (0, v), (0, a)],
            0,
            |b, _| {
                let mut data = Data::<Var>::new(model);
                let acc =
                    sturdy_contact::contact_accelerations(model, &mut data, &one, b[0], b[1], b[2])
                        [0];
                let acc = [acc.x(), acc.y(), acc.z()];
                comps.iter().map(|&i| acc[i]).collect()
            },
        ));
        let rows = comps.len();
        tr.add_constraints(term, &knots, |_| vec![], |_| zeros(rows));
    }
    for ((c, axes), knots) in holds {
        let (c, axes) = (*c, axes.clone());
        let one = [task.contacts[c].clone()];
        let name = format!("{}.hold_{}", task.contacts[c].name, axes_label(&axes));
        let hold = tr.add_term(hold_difference(&name, tr.layout(), q, |qk| {
            let mut data = Data::<Var>::new(model);
            let p = contact_positions(model, &mut data, &one, qk)[0];
            let p = [p.x(), p.y(), p.z()];
            axes.iter().map(|&i| p[i]).collect()
        }));
        let rows = axes.len();
        tr.add_constraints(hold, knots, |_| vec![], |_| zeros(rows));
    }
    if task.contact_rows() == ContactRows::Stabilized {
        stance_velocity_terms(tr, task, q, v, &selection.velocity);
    }
}

/// [`crate::schema::ContactRows::Stabilized`]: the stance points' velocity components of
/// [`select_contact_rows`] are zero at every stance knot whose velocities are free (not at a
/// knot at rest, where `v = 0` implies them: kept, the rows would be empty).
fn stance_velocity_terms(
    tr: &mut Transcription,
    task: &ResolvedTask,
    q: Block,
    v: Block,
    velocity: &[Vec<(usize, usize)>],
) {
    let model = &task.model;
    let n = task.times.len();
    let fixed = |k: usize| {
        (k == 0 && (task.task.initial.at_rest || task.replan.is_some()))
            || (k == n - 1 && task.task.final_.at_rest)
    };
    let mut groups: std::collections::BTreeMap<&[(usize, usize)], Vec<usize>> = Default::default();
    for (k, comps) in velocity.iter().enumerate() {
        if !comps.is_empty() && !fixed(k) {
            groups.entry(comps).or_default().push(k);
        }
    }
    for (comps, knots) in groups {
        let (points, label) = component_points(task, comps);
        let name = format!("stance_velocity[{label}]");
        let term = tr.add_term(Term::trace(
            &name,
            tr.layout(),
            &[(0, q), (0, v)],
            0,
            |b, _| {
                let mut data = Data::<Var>::new(model);
                let vel = sturdy_contact::contact_velocities(model, &mut data, &points, b[0], b[1]);
                comps
                    .iter()
                    .zip(&vel)
                    .map(|(&(_, axis), p)| [p.x(), p.y(), p.z()][axis])
                    .collect()
            },
        ));
        let rows = comps.len();
        tr.add_constraints(term, &knots, |_| vec![], |_| zeros(rows));
    }
}

/// The height of contact `c`'s point at the configuration block `q` (Eq 7a, 7c).
fn height_term(
    tr: &mut Transcription,
    task: &ResolvedTask,
    c: usize,
    q: Block,
    kind: &str,
) -> sturdy_transcription::TermId {
    let model = &task.model;
    let one = [task.contacts[c].clone()];
    let name = format!("{}.{kind}", task.contacts[c].name);
    tr.add_term(Term::trace(&name, tr.layout(), &[(0, q)], 0, |b, _| {
        let mut data = Data::<Var>::new(model);
        vec![contact_positions(model, &mut data, &one, b[0])[0].z()]
    }))
}

/// The friction-cone rows (Eq 8) of contact `c`'s force in the force block `lambda`.
pub(super) fn cone_term(
    tr: &mut Transcription,
    task: &ResolvedTask,
    c: usize,
    lambda: Block,
    kind: &str,
) -> sturdy_transcription::TermId {
    let (dim, mu) = (task.force_dim(), task.task.friction);
    let name = format!("{}.{kind}", task.contacts[c].name);
    tr.add_term(Term::trace(
        &name,
        tr.layout(),
        &[(0, lambda)],
        0,
        |b, _| friction_cone(&b[0][c * dim..(c + 1) * dim], mu),
    ))
}

/// Hermite-Simpson: the contact rows at the interval midpoints. A midpoint is in stance when
/// both its knots are: the heights pinned at its first knot are pinned at it too, and the held
/// components of the point stay where they are at that knot (`p(qm_k) − p(q_k) = 0`); its
/// forces lie in the friction cone. Otherwise its height is `>= 0` (its force is 0 by bound).
fn midpoint_contact_terms(
    tr: &mut Transcription,
    task: &ResolvedTask,
    q: Block,
    mid: PointBlocks,
    selection: &ContactSelection,
) {
    let model = &task.model;
    let dim = task.force_dim();
    let n = task.times.len();
    let both =
        |c: usize, k: usize| task.schedule.in_stance(c, k) && task.schedule.in_stance(c, k + 1);
    for c in 0..task.contacts.len() {
        let height = height_term(tr, task, c, mid.q, "height_mid");
        let pinned: Vec<usize> = (0..n - 1)
            .filter(|&k| both(c, k) && selection.height_knots[c].contains(&k))
            .collect();
        let swing: Vec<usize> = (0..n - 1).filter(|&k| !both(c, k)).collect();
        tr.add_constraints(height, &pinned, |_| vec![], |_| (vec![0.0], vec![0.0]));
        tr.add_constraints(
            height,
            &swing,
            |_| vec![],
            |_| (vec![0.0], vec![f64::INFINITY]),
        );
        if let Some(lb) = mid.lambda {
            let cone = cone_term(tr, task, c, lb, "friction_cone_mid");
            let on: Vec<usize> = (0..n - 1).filter(|&k| both(c, k)).collect();
            let rows = if dim == 2 { 2 } else { 4 };
            tr.add_constraints(
                cone,
                &on,
                |_| vec![],
                |_| (vec![f64::NEG_INFINITY; rows], vec![0.0; rows]),
            );
        }
    }
    for ((c, axes), knots) in &selection.holds {
        let (c, axes) = (*c, axes.clone());
        let one = [task.contacts[c].clone()];
        let name = format!("{}.hold_mid_{}", task.contacts[c].name, axes_label(&axes));
        let hold = tr.add_term(Term::trace(
            &name,
            tr.layout(),
            &[(0, q), (0, mid.q)],
            0,
            |b, _| {
                let mut data = Data::<Var>::new(model);
                let p0 = contact_positions(model, &mut data, &one, b[0])[0];
                let pm = contact_positions(model, &mut data, &one, b[1])[0];
                let (p0, pm) = ([p0.x(), p0.y(), p0.z()], [pm.x(), pm.y(), pm.z()]);
                axes.iter().map(|&i| pm[i] - p0[i]).collect()
            },
        ));
        let rows = axes.len();
        tr.add_constraints(hold, knots, |_| vec![], |_| zeros(rows));
    }
}
