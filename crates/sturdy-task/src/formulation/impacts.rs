//! Plastic impacts at touch-downs ([`crate::schema::TouchDown`], docs/equations.md Eq I). At
//! an impact knot `k` the collocation brings the velocity `v⁻_k` (the intervals into `k` end
//! at it, collocation.rs), the knot's own `v_k` is the velocity after the impact, and
//!
//! - (I1) `M(q_k) (v_k − v⁻_k) = Σ_c J_c(q_k)ᵀ Λ_c` over the points in stance at `k`;
//! - (I2) `J_c(q_k) v_k = 0` for the landing feet: their held components, those the stance
//!   rows pin (already rows under [`ContactRows::Stabilized`], which states every stance
//!   velocity); and `J_c(q_k) v⁻_k = 0` for the points in stance on both sides of the impact,
//!   at rest before it too (without these rows the stabilising correction of the interval
//!   into the impact lets a stance foot move: |Gᵀμ| reached its bound, 1.6e-2, on
//!   walk_step_impact);
//! - (I3) each impulse `Λ_c` (N s) in its friction cone (in 3D `Λ_z >= 0` by bound).
//!
//! The blocks `v_minus` (nv) and `impulse` (nc · dim) exist at every knot, fixed to 0 where
//! there is no impact (and the impulse of a point in swing). I1 is RNEA twice: with `v = 0`,
//! `a = Δv` and the impulses as external forces it gives `M Δv + g − Jᵀ Λ`; `g` alone is
//! subtracted.

use super::contacts::cone_term;
use super::selection::body_components;
use super::{zeros, Build, Component, Solved};
use crate::schema::ContactRows;
use sturdy_ad::Var;
use sturdy_contact::{contact_dynamics_residual, contact_velocities, force_axes};
use sturdy_dynamics::Data;
use sturdy_spatial::Real;
use sturdy_transcription::{Block, Term};

/// The impact rows and their blocks.
pub struct Impacts;

impl Component for Impacts {
    fn name(&self) -> &str {
        "impacts"
    }

    fn declare(&self, b: &mut Build) {
        let (nv, nc, dim) = (b.task.model.nv, b.task.contacts.len(), b.task.force_dim());
        b.tr.add_block("v_minus", nv);
        b.tr.add_block("impulse", nc * dim);
    }

    fn add(&self, b: &mut Build) {
        let (vm, imp) = blocks(b);
        impact_bounds(b, vm, imp);
        impulse_cost(b, imp);
        impact_law(b, vm, imp);
        impulse_cones(b, imp);
        rest_rows(b, vm);
    }

    fn start(&self, b: &mut Build) {
        let (vm, imp) = blocks(b);
        let task = b.task;
        let (nc, dim) = (task.contacts.len(), task.force_dim());
        for impact in &task.impacts {
            let k = impact.knot;
            let from = |prefix: &str, names: &[String]| -> Option<Vec<f64>> {
                names
                    .iter()
                    .map(|name| {
                        let key = format!("{prefix}.{name}");
                        b.guess
                            .columns
                            .iter()
                            .find(|(n, _)| *n == key)
                            .map(|(_, c)| c[k])
                    })
                    .collect()
            };
            let v_minus = from("v_minus", &task.v_names).unwrap_or_else(|| b.guess.v[k].clone());
            let impulse = from("impulse", &impulse_names(task)).unwrap_or(vec![0.0; nc * dim]);
            b.tr.set_guess(vm, k, &v_minus);
            b.tr.set_guess(imp, k, &impulse);
        }
    }

    fn columns(&self, solved: &Solved) -> Vec<(String, Vec<f64>)> {
        let task = solved.task;
        let vm = solved.layout.block("v_minus").expect("the v_minus block");
        let imp = solved.layout.block("impulse").expect("the impulse block");
        let (vm, imp) = (solved.block(vm), solved.block(imp));
        let mut out = Vec::new();
        for (i, name) in task.v_names.iter().enumerate() {
            out.push((format!("v_minus.{name}"), vm.iter().map(|x| x[i]).collect()));
        }
        for (i, name) in impulse_names(task).iter().enumerate() {
            out.push((
                format!("impulse.{name}"),
                imp.iter().map(|x| x[i]).collect(),
            ));
        }
        out
    }
}

/// `w_Λ (h/T) |Λ/(h m g)|²` at each impact knot, `h` the interval before it
/// ([`crate::schema::Costs::impulse`]).
fn impulse_cost(b: &mut Build, imp: Block) {
    let task = b.task;
    let costs = &task.task.costs;
    let w = costs.impulse.unwrap_or(costs.force);
    if w == 0.0 {
        return;
    }
    let mg = task.body_weight();
    let knots: Vec<usize> = task.impacts.iter().map(|i| i.knot).collect();
    let tr = &mut b.tr;
    let term = tr.add_term(Term::trace(
        "cost.impulse",
        tr.layout(),
        &[(0, imp)],
        0,
        |x, _| {
            let s = x[0].iter().fold(Var::from_f64(0.0), |s, &y| s + y * y);
            vec![s * Var::from_f64(w / (mg * mg))]
        },
    ));
    let duration = task.task.duration;
    b.add_cost(term, &knots, |k| 1.0 / (task.h(k - 1) * duration));
}

/// Rows at knot `k` that hold the world velocity components `comps` (contact, axis) at zero,
/// from the blocks `(q, v)`.
fn velocity_rows(
    tr: &mut sturdy_transcription::Transcription,
    task: &crate::task::ResolvedTask,
    comps: &[(usize, usize)],
    (q, v): (Block, Block),
    k: usize,
    name: &str,
) {
    let model = &task.model;
    let points: Vec<_> = comps
        .iter()
        .map(|&(c, _)| task.contacts[c].clone())
        .collect();
    let axes: Vec<usize> = comps.iter().map(|&(_, axis)| axis).collect();
    if comps.is_empty() {
        return;
    }
    let name = format!("{name}[{k}]");
    let term = tr.add_term(Term::trace(
        &name,
        tr.layout(),
        &[(0, q), (0, v)],
        0,
        |x, _| {
            let mut data = Data::new(model);
            let vel = contact_velocities(model, &mut data, &points, x[0], x[1]);
            vel.iter().zip(&axes).map(|(v, &a)| v[a]).collect()
        },
    ));
    tr.add_constraints(term, &[k], |_| vec![], |_| zeros(comps.len()));
}

/// `v⁻` and Λ fixed to 0 away from the impacts, and the impulse of a point in swing; in 3D
/// `Λ_z >= 0` (planar, the cone rows imply it, as for the forces: bounds.rs).
fn impact_bounds(b: &mut Build, vm: Block, imp: Block) {
    let task = b.task;
    let (nv, nc, dim) = (task.model.nv, task.contacts.len(), task.force_dim());
    for k in 0..task.times.len() {
        if !task.impacts.iter().any(|i| i.knot == k) {
            b.tr.fix(vm, k, &vec![0.0; nv]);
            b.tr.fix(imp, k, &vec![0.0; nc * dim]);
            continue;
        }
        let free = (vec![f64::NEG_INFINITY; nv], vec![f64::INFINITY; nv]);
        b.tr.set_bounds(vm, k, &free.0, &free.1);
        for c in 0..nc {
            for i in 0..dim {
                let (lo, up) = if !task.schedule.in_stance(c, k) {
                    (0.0, 0.0)
                } else if i == dim - 1 && dim == 3 {
                    (0.0, f64::INFINITY)
                } else {
                    (f64::NEG_INFINITY, f64::INFINITY)
                };
                b.tr.set_bound(imp, k, c * dim + i, lo, up);
            }
        }
    }
}

/// I1 at every impact knot: `RNEA(q, 0, v − v⁻, Λ) − RNEA(q, 0, 0) = 0`.
fn impact_law(b: &mut Build, vm: Block, imp: Block) {
    let task = b.task;
    let model = &task.model;
    let (nv, nu, nl) = (
        model.nv,
        task.actuated.len(),
        task.contacts.len() * task.force_dim(),
    );
    let p = b.blocks.knot;
    let knots: Vec<usize> = task.impacts.iter().map(|i| i.knot).collect();
    let contacts = &task.contacts;
    let tr = &mut b.tr;
    let inputs = [(0, p.q), (0, p.v), (0, vm), (0, imp)];
    let jump = tr.add_term(Term::trace("impact", tr.layout(), &inputs, 0, |x, _| {
        let mut data = Data::new(model);
        let zero = |n: usize| vec![Var::from_f64(0.0); n];
        let (zero_v, zero_u, zero_l) = (zero(nv), zero(nu), zero(nl));
        let dv: Vec<_> = (0..nv).map(|i| x[1][i] - x[2][i]).collect();
        let with = contact_dynamics_residual(
            model, &mut data, contacts, x[0], &zero_v, &dv, &zero_u, x[3],
        );
        let gravity = contact_dynamics_residual(
            model, &mut data, contacts, x[0], &zero_v, &zero_v, &zero_u, &zero_l,
        );
        with.iter().zip(&gravity).map(|(a, g)| *a - *g).collect()
    }));
    tr.add_constraints(jump, &knots, |_| vec![], |_| zeros(nv));
}

/// I3: the contacts' cone rows on the impulses of the points in stance at each impact.
fn impulse_cones(b: &mut Build, imp: Block) {
    let task = b.task;
    let rows = if task.force_dim() == 2 { 2 } else { 4 };
    for c in 0..task.contacts.len() {
        let on: Vec<usize> = task
            .impacts
            .iter()
            .map(|i| i.knot)
            .filter(|&k| task.schedule.in_stance(c, k))
            .collect();
        let cone = cone_term(&mut b.tr, task, c, imp, "impact_cone");
        b.tr.add_constraints(
            cone,
            &on,
            |_| vec![],
            |_| (vec![f64::NEG_INFINITY; rows], vec![0.0; rows]),
        );
    }
}

/// I2: the points in stance on both sides of an impact at rest before it (`J v⁻ = 0`, body
/// by body), and the landing feet at rest after it (`J v = 0`, unless the stabilised stance
/// rows state it already).
fn rest_rows(b: &mut Build, vm: Block) {
    let task = b.task;
    let p = b.blocks.knot;
    let nc = task.contacts.len();
    let body = |c: usize| task.contacts[c].on_body(&task.model).0;
    for impact in &task.impacts {
        let k = impact.knot;
        let held: Vec<usize> = (0..nc)
            .filter(|&c| task.schedule.in_stance(c, k - 1) && task.schedule.in_stance(c, k))
            .collect();
        let mut bodies: Vec<Option<usize>> = Vec::new();
        for &c in &held {
            if !bodies.contains(&body(c)) {
                bodies.push(body(c));
            }
        }
        let comps: Vec<(usize, usize)> = bodies
            .iter()
            .flat_map(|&bd| {
                let on: Vec<usize> = held.iter().copied().filter(|&c| body(c) == bd).collect();
                body_components(task, &on)
            })
            .collect();
        velocity_rows(&mut b.tr, task, &comps, (p.q, vm), k, "impact_rest");
        if task.contact_rows() != ContactRows::Stabilized {
            let landing: Vec<(usize, usize)> = b.selection.velocity[k]
                .iter()
                .copied()
                .filter(|&(c, _)| impact.landing.iter().any(|&l| body(l) == body(c)))
                .collect();
            velocity_rows(&mut b.tr, task, &landing, (p.q, p.v), k, "impact_velocity");
        }
    }
}

/// The blocks this component declared.
fn blocks(b: &Build) -> (Block, Block) {
    let layout = b.tr.layout();
    (
        layout.block("v_minus").expect("declared"),
        layout.block("impulse").expect("declared"),
    )
}

/// `<contact>.<axis>` per impulse component, in block order.
pub fn impulse_names(task: &crate::task::ResolvedTask) -> Vec<String> {
    let axes = force_axes(&task.model);
    task.contacts
        .iter()
        .flat_map(|c| axes.iter().map(move |a| format!("{}.{a}", c.name)))
        .collect()
}
