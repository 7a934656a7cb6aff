//! The robustness term (Sec II-C): the smallest unrejectable force's radius `ρ` at every knot
//! as a variable, with the rows that make it rejectable (Eq 22, 24, 25 with the slack of Eq
//! 30) and `−w_ρ ρ` in the objective (Eq 31).

use super::{Build, Component, PointBlocks, RobustBlocks};
use crate::task::ResolvedTask;
use sturdy_ad::Var;
use sturdy_dynamics::Data;
use sturdy_spatial::Real;
use sturdy_transcription::{Block, Term, Transcription};

/// The SUF radius as a robustness term (Eq 31), with its variables `K̄_λ`, `ρ` and `s` at
/// every knot.
pub struct SufRobustness {
    spec: crate::schema::Robustness,
}

impl SufRobustness {
    /// The term with the task's robustness settings.
    pub fn new(spec: crate::schema::Robustness) -> SufRobustness {
        SufRobustness { spec }
    }
}

impl Component for SufRobustness {
    fn name(&self) -> &str {
        "robustness"
    }

    fn declare(&self, b: &mut Build) {
        let task = b.task;
        let nk = sturdy_robust::kappa_dim(&task.model);
        let (nc, dim) = (task.contacts.len(), task.force_dim());
        b.blocks.robust = Some(RobustBlocks {
            kbar: b.tr.add_block("kbar", nc * dim * nk),
            rho: b.tr.add_block("rho", 1),
            slack: b.tr.add_block("slack", 1),
        });
    }

    /// Eq 24 and 25 in one term, Eq 22 per contact in stance, `K̄_λ = 0` for contacts off
    /// the ground (Eq 31p), `ρ >= 0`, `s <= 0` (the slack only relaxes), and the cost
    /// `−w_ρ ρ + w_s s² + w_K ‖K̄_λ‖²` with the knots' time weights. At knots where the stance
    /// points cannot balance a push of every direction (one point down; see
    /// [`sturdy_robust::resists_every_direction`], judged at the guess), `ρ = 0` is forced by
    /// Eq 24 anyway: the knot's `ρ`, `K̄_λ` and `s` are fixed to 0 and its rows left out, which
    /// keeps the constraint Jacobian of full rank.
    fn add(&self, b: &mut Build) {
        let Some(rb) = b.blocks.robust else {
            return;
        };
        let active = robust_active_knots(b.task, b.guess);
        let p = b.blocks.knot;
        balance_rows(&mut b.tr, b.task, self.spec.smoothing, p, rb, &active);
        if let Some(lb) = p.lambda {
            friction_rows(&mut b.tr, b.task, self.spec.smoothing, lb, rb, &active);
        }
        self.variables(b, rb, &active);
        self.cost(b, rb, &active);
    }
}

impl SufRobustness {
    /// The bounds and starting values of `K̄_λ`, `ρ` and `s` (the guess's where it has them;
    /// otherwise `K̄_λ = 0`, `ρ = 0` and the slack taking up the smoothing, `−sqrt(ε)`).
    fn variables(&self, b: &mut Build, rb: RobustBlocks, active: &[usize]) {
        let task = b.task;
        let (nc, dim) = (task.contacts.len(), task.force_dim());
        let nk = sturdy_robust::kappa_dim(&task.model);
        let eps = self.spec.smoothing;
        let tr = &mut b.tr;
        for k in 0..task.times.len() {
            let fixed = !active.contains(&k);
            for c in 0..nc {
                let off = !task.loaded(c, k) || fixed;
                let (lo, up) = if off {
                    (0.0, 0.0)
                } else {
                    (f64::NEG_INFINITY, f64::INFINITY)
                };
                for i in 0..dim * nk {
                    tr.set_bound(rb.kbar, k, c * dim * nk + i, lo, up);
                }
            }
            if fixed {
                tr.fix(rb.rho, k, &[0.0]);
                tr.fix(rb.slack, k, &[0.0]);
            } else {
                tr.set_bounds(rb.rho, k, &[0.0], &[f64::INFINITY]);
                // The slack only relaxes (unbounded below, as the thesis's). Bounding it by
                // −sqrt(ε), which would make Eq 22 imply the cone rows and allow dropping them,
                // was measured worse: IPOPT then needs 1040 iterations on the robust standing
                // stage (49 with this form), the w_ρ = 0.5 point of the sweep fails.
                tr.set_bounds(rb.slack, k, &[f64::NEG_INFINITY], &[0.0]);
            }
            let (kbar, rho, slack) = match &b.guess.robust {
                Some(r) if !fixed => (r.kbar[k].clone(), r.rho[k], r.slack[k]),
                _ => (
                    vec![0.0; nc * dim * nk],
                    0.0,
                    if fixed { 0.0 } else { -eps.sqrt() },
                ),
            };
            tr.set_guess(rb.kbar, k, &kbar);
            tr.set_guess(rb.rho, k, &[rho]);
            tr.set_guess(rb.slack, k, &[slack]);
        }
    }

    /// Eq 31a's robustness part, `−w_ρ ρ / (m g) + w_s s² + w_K ‖K̄_λ‖²` at the active knots.
    fn cost(&self, b: &mut Build, rb: RobustBlocks, active: &[usize]) {
        let task = b.task;
        let spec = &self.spec;
        let (w_rho, w_s, w_k) = (spec.weight, spec.slack_weight, spec.regularization);
        let cost = b.tr.add_term(Term::trace(
            "cost.robustness",
            b.tr.layout(),
            &[(0, rb.kbar), (0, rb.rho), (0, rb.slack)],
            0,
            |x, _| {
                let kk = x[0].iter().fold(Var::from_f64(0.0), |s, &y| s + y * y);
                let s = x[2][0];
                vec![
                    Var::from_f64(-w_rho / task.body_weight()) * x[1][0]
                        + Var::from_f64(w_s) * s * s
                        + Var::from_f64(w_k) * kk,
                ]
            },
        ));
        let weight = b.weight.clone();
        b.add_cost(cost, active, |k| weight[k]);
    }
}

/// Eq 24 (the unactuated rows balance the disturbance map) and Eq 25 (each limited actuator's
/// torque plus its share of the worst push within its limit), as one term at the active knots.
fn balance_rows(
    tr: &mut Transcription,
    task: &ResolvedTask,
    eps: f64,
    p: PointBlocks,
    rb: RobustBlocks,
    active: &[usize],
) {
    let model = &task.model;
    let nk = sturdy_robust::kappa_dim(model);
    let problem = crate::metric::suf_problem(task);
    let unactuated = problem.unactuated();
    let limited = problem.limited_actuators();
    let (act_index, act_dof): (Vec<usize>, Vec<usize>) = limited.iter().copied().unzip();
    let contacts = &task.contacts;
    let mut inputs = vec![(0, p.q), (0, rb.kbar), (0, rb.rho), (0, rb.slack)];
    inputs.extend(p.u.map(|b| (0, b)));
    let has_u = p.u.is_some();
    let balance = tr.add_term(Term::trace(
        "robust.balance_torque",
        tr.layout(),
        &inputs,
        0,
        |b, _| {
            let mut data = Data::<Var>::new(model);
            let jac = sturdy_robust::force_jacobians(model, &mut data, contacts, b[0]);
            let g = sturdy_robust::disturbance_map(&jac, b[1], b[2][0]);
            let mut rows = sturdy_robust::unactuated_balance(&g, nk, &unactuated);
            if has_u {
                let u: Vec<Var> = act_index.iter().map(|&i| b[4][i]).collect();
                rows.extend(sturdy_robust::torque_margins(
                    &g, nk, &act_dof, &u, b[3][0], eps,
                ));
            }
            rows
        },
    ));
    let n_balance = unactuated.len() * nk;
    let mut upper = vec![0.0; n_balance];
    let mut lower = vec![0.0; n_balance];
    if has_u {
        for &i in &act_index {
            upper.extend([task.u_limit[i], task.u_limit[i]]);
            lower.extend([f64::NEG_INFINITY, f64::NEG_INFINITY]);
        }
    }
    tr.add_constraints(
        balance,
        active,
        |_| vec![],
        |_| (lower.clone(), upper.clone()),
    );
}

/// Eq 22: each stance contact's force stays in its friction cone under the worst push, at the
/// active knots where it is loaded.
fn friction_rows(
    tr: &mut Transcription,
    task: &ResolvedTask,
    eps: f64,
    lb: Block,
    rb: RobustBlocks,
    active: &[usize],
) {
    let (nc, dim) = (task.contacts.len(), task.force_dim());
    let nk = sturdy_robust::kappa_dim(&task.model);
    let mu = task.task.friction;
    let contacts = &task.contacts;
    for c in 0..nc {
        let name = format!("{}.robust_friction", contacts[c].name);
        let term = tr.add_term(Term::trace(
            &name,
            tr.layout(),
            &[(0, lb), (0, rb.kbar), (0, rb.slack)],
            0,
            |b, _| {
                let rows = c * dim * nk..(c + 1) * dim * nk;
                sturdy_robust::friction_margins(
                    &b[0][c * dim..(c + 1) * dim],
                    &b[1][rows],
                    nk,
                    mu,
                    b[2][0],
                    eps,
                )
            },
        ));
        let on: Vec<usize> = active
            .iter()
            .copied()
            .filter(|&k| task.loaded(c, k))
            .collect();
        let m = if dim == 2 { 2 } else { 4 };
        tr.add_constraints(
            term,
            &on,
            |_| vec![],
            |_| (vec![f64::NEG_INFINITY; m], vec![0.0; m]),
        );
    }
}

/// The knots that get the robustness rows: those where the stance points can balance a push of
/// every direction ([`sturdy_robust::resists_every_direction`], judged at the guess).
fn robust_active_knots(task: &ResolvedTask, guess: &crate::trajectory::Trajectory) -> Vec<usize> {
    let nc = task.contacts.len();
    let problem = crate::metric::suf_problem(task);
    (0..task.times.len())
        .filter(|&k| {
            let stance: Vec<bool> = (0..nc).map(|c| task.loaded(c, k)).collect();
            sturdy_robust::resists_every_direction(&problem, &guess.q[k], &stance)
        })
        .collect()
}
