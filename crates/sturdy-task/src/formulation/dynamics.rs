//! The dynamics rows at every knot (and Hermite-Simpson midpoint): the implicit inverse form
//! `RNEA(q, v, a) − Sᵀu − Σ J_cᵀ λ_c = 0` (Eq 1 with the contact forces, 9h), or the forward
//! form `a = ABA(q, v, u, λ)`; a re-plan's push on the CoM enters as `J_comᵀ κ` (Eq 37h).

use super::{intervals, zeros, Build, Component, PointBlocks};
use crate::schema::DynamicsForm;
use crate::task::ResolvedTask;
use sturdy_ad::Var;
use sturdy_contact::{contact_dynamics_residual, contact_forward_dynamics};
use sturdy_dynamics::Data;
use sturdy_spatial::Real;
use sturdy_transcription::{Block, Term, Transcription};

/// The dynamics rows.
pub struct Dynamics;

impl Component for Dynamics {
    fn name(&self) -> &str {
        "dynamics"
    }

    fn add(&self, b: &mut Build) {
        let task = b.task;
        let (n, nv) = (task.times.len(), task.model.nv);
        let all: Vec<usize> = (0..n).collect();
        let pm = b.blocks.push_magnitude;
        let dynamics = dynamics_term(&mut b.tr, task, b.blocks.knot, pm, "dynamics");
        let push = |k: usize| {
            task.replan
                .as_ref()
                .map(|r| r.push[k].clone())
                .unwrap_or_default()
        };
        b.tr.add_constraints(dynamics, &all, push, |_| zeros(nv));
        if let Some(m) = b.blocks.mid {
            let dynamics = dynamics_term(&mut b.tr, task, m, pm, "dynamics_mid");
            // A push held over an interval acts at its midpoint too.
            let mid_push = |k: usize| {
                task.replan
                    .as_ref()
                    .map(|r| {
                        r.push[k]
                            .iter()
                            .zip(&r.push[k + 1])
                            .map(|(a, b)| 0.5 * (a + b))
                            .collect()
                    })
                    .unwrap_or_default()
            };
            b.tr.add_constraints(dynamics, &intervals(task), mid_push, |_| zeros(nv));
        }
    }
}

/// The dynamics term of one collocation point: `RNEA(q, v, a) − Sᵀu − Σ J_cᵀ λ_c` (inverse)
/// or `a − ABA(q, v, u, λ)` (forward).
fn dynamics_term(
    tr: &mut Transcription,
    task: &ResolvedTask,
    p: PointBlocks,
    push_magnitude: Option<Block>,
    name: &str,
) -> sturdy_transcription::TermId {
    let model = &task.model;
    let mut inputs = vec![(0, p.q), (0, p.v), (0, p.a)];
    inputs.extend(p.u.map(|b| (0, b)));
    inputs.extend(p.lambda.map(|b| (0, b)));
    // With a variable push magnitude, the parameter is the push of 1 N, scaled by α.
    let magnitude_input = push_magnitude.map(|b| {
        inputs.push((0, b));
        inputs.len() - 1
    });
    let contacts = &task.contacts;
    let form = task.task.dynamics;
    let (has_u, has_l) = (p.u.is_some(), p.lambda.is_some());
    // A re-plan after a push: the push κ on the CoM is a parameter per knot, in the dynamics
    // row `M a + h = Sᵀu + Σ J_cᵀλ_c + J_comᵀ κ` (Eq 1 with κ; it reaches Eq 37h through f).
    let nk = if task.replan.is_some() {
        sturdy_robust::kappa_dim(model)
    } else {
        0
    };
    tr.add_term(Term::trace(name, tr.layout(), &inputs, nk, |b, kappa| {
        let mut data = Data::<Var>::new(model);
        let empty: [Var; 0] = [];
        let ub = if has_u { b[3] } else { &empty };
        let lb = match (has_u, has_l) {
            (true, true) => b[4],
            (false, true) => b[3],
            _ => &empty,
        };
        let scaled: Vec<Var>;
        let kappa = match magnitude_input {
            Some(i) => {
                scaled = kappa.iter().map(|&x| x * b[i][0]).collect();
                &scaled[..]
            }
            None => kappa,
        };
        let push = (nk > 0).then(|| com_push(model, &mut data, b[0], kappa));
        match form {
            DynamicsForm::Inverse => {
                let mut r =
                    contact_dynamics_residual(model, &mut data, contacts, b[0], b[1], b[2], ub, lb);
                if let Some(f) = &push {
                    r.iter_mut().zip(f).for_each(|(x, &y)| *x -= y);
                }
                r
            }
            DynamicsForm::Forward => {
                // ABA has no input for a CoM force: a re-plan with a push states the
                // inverse form's residual instead (the same solution set).
                let mut r =
                    contact_dynamics_residual(model, &mut data, contacts, b[0], b[1], b[2], ub, lb);
                if let Some(f) = &push {
                    r.iter_mut().zip(f).for_each(|(x, &y)| *x -= y);
                    return r;
                }
                let a = contact_forward_dynamics(model, &mut data, contacts, b[0], b[1], ub, lb);
                b[2].iter().zip(&a).map(|(&x, &y)| x - y).collect()
            }
        }
    }))
}

/// `J_comᵀ κ`: the generalised force of a push `κ` (x, z planar; x, y, z in 3D) on the CoM.
fn com_push(
    model: &sturdy_model::Model,
    data: &mut Data<Var>,
    q: &[Var],
    kappa: &[Var],
) -> Vec<Var> {
    let nv = model.nv;
    let mut j = vec![Var::from_f64(0.0); 3 * nv];
    sturdy_dynamics::com_jacobian(model, data, q, &mut j);
    let rows: &[usize] = if kappa.len() == 2 {
        &[0, 2]
    } else {
        &[0, 1, 2]
    };
    (0..nv)
        .map(|c| {
            rows.iter()
                .zip(kappa)
                .fold(Var::from_f64(0.0), |s, (&r, &k)| s + j[r * nv + c] * k)
        })
        .collect()
}
