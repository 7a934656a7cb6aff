//! The collocation defects (Eq 5 and its variants) between consecutive knots: constant
//! acceleration (the default), trapezoidal, second-order trapezoidal, or Hermite-Simpson with
//! its interval midpoints; under [`crate::schema::ContactRows::Stabilized`] the q defect of a stance
//! interval carries the stabilising correction `μ`. An interval into a plastic impact ends at
//! the velocity before it, `v⁻` (impacts.rs).

use super::selection::component_points;
use super::{intervals, zeros, Build, Component, PointBlocks};
use crate::schema::Scheme;
use crate::task::ResolvedTask;
use sturdy_ad::Var;
use sturdy_dynamics::Data;
use sturdy_spatial::Real;
use sturdy_transcription::{
    hermite_simpson_defects, second_order_trapezoidal_defect, trapezoidal_defect, Block, Term,
};

/// The scheme's defects, its midpoint blocks (Hermite-Simpson) and the stabilising correction.
pub struct Collocation;

impl Component for Collocation {
    fn name(&self) -> &str {
        "collocation"
    }

    fn declare(&self, b: &mut Build) {
        let task = b.task;
        if task.task.scheme == Scheme::HermiteSimpson {
            let (nq, nv) = (task.model.nq, task.model.nv);
            let (nu, nc) = (task.actuated.len(), task.contacts.len());
            let tr = &mut b.tr;
            b.blocks.mid = Some(PointBlocks {
                q: tr.add_block("q_mid", nq),
                v: tr.add_block("v_mid", nv),
                a: tr.add_block("a_mid", nv),
                u: (nu > 0).then(|| tr.add_block("u_mid", nu)),
                lambda: (nc > 0).then(|| tr.add_block("lambda_mid", nc * task.force_dim())),
            });
        }
        let corrections = super::selection::stance_corrections(task, &b.selection);
        let n_correction = corrections.iter().map(Vec::len).max().unwrap_or(0);
        b.blocks.correction = (n_correction > 0).then(|| b.tr.add_block("mu", n_correction));
    }

    fn add(&self, b: &mut Build) {
        let task = b.task;
        let nv = task.model.nv;
        let intervals = intervals(task);
        let h: Vec<f64> = intervals.iter().map(|&k| task.h(k)).collect();
        let (p, correction) = (b.blocks.knot, b.blocks.correction);
        // Per interval, the (contact, axis) components the correction acts on.
        let corrections = super::selection::stance_corrections(task, &b.selection);
        let tr = &mut b.tr;
        if let Some(m) = b.blocks.mid {
            for (y, ydot, ym, ydotm, name) in [(p.q, p.v, m.q, m.v, "q"), (p.v, p.a, m.v, m.a, "v")]
            {
                let (simpson, hermite) =
                    hermite_simpson_defects(name, tr.layout(), y, ydot, ym, ydotm);
                for term in [simpson, hermite] {
                    let t = tr.add_term(term);
                    tr.add_constraints(t, &intervals, |k| vec![h[k]], |_| zeros(nv));
                }
            }
        } else {
            // The velocity each interval ends at: v⁻ of the next knot where it is an impact.
            let v_minus = tr.layout().block("v_minus");
            let v_end = |k: usize| match v_minus {
                Some(vm) if task.impacts.iter().any(|i| i.knot == k + 1) => vm,
                _ => p.v,
            };
            // Plain intervals first (the rows' order as without impacts), then by correction.
            let mut groups: std::collections::BTreeMap<IntervalKind, Vec<usize>> =
                Default::default();
            for &k in &intervals {
                let key = (
                    !corrections[k].is_empty(),
                    &corrections[k][..],
                    v_end(k) != p.v,
                );
                groups.entry(key).or_default().push(k);
            }
            for knots in groups.values() {
                let (comps, end) = (&corrections[knots[0]], v_end(knots[0]));
                let dq = tr.add_term(q_defect(task, tr.layout(), p, end, correction, comps));
                tr.add_constraints(dq, knots, |k| vec![h[k]], |_| zeros(nv));
            }
            for end in [p.v].into_iter().chain(v_minus) {
                let knots: Vec<usize> = intervals
                    .iter()
                    .copied()
                    .filter(|&k| v_end(k) == end)
                    .collect();
                let dv = tr.add_term(v_defect(task, tr.layout(), p, end));
                tr.add_constraints(dv, &knots, |k| vec![h[k]], |_| zeros(nv));
            }
        }
        if let Some(mu) = correction {
            Collocation::correction_bounds(b, mu, &corrections);
        }
        quaternion_norms(b);
    }

    fn start(&self, b: &mut Build) {
        let Some(m) = b.blocks.mid else {
            return;
        };
        let guess = b.guess;
        let avg = |x: &[Vec<f64>], k: usize| -> Vec<f64> {
            x[k].iter()
                .zip(&x[k + 1])
                .map(|(a, b)| 0.5 * (a + b))
                .collect()
        };
        for k in intervals(b.task) {
            b.tr.set_guess(m.q, k, &avg(&guess.q, k));
            b.tr.set_guess(m.v, k, &avg(&guess.v, k));
            b.tr.set_guess(m.a, k, &avg(&guess.a, k));
            if let Some(ub) = m.u {
                b.tr.set_guess(ub, k, &avg(&guess.u, k));
            }
            if let Some(lb) = m.lambda {
                b.tr.set_guess(lb, k, &avg(&guess.lambda, k));
            }
        }
    }
}

impl Collocation {
    /// The correction's bounds ([`CORRECTION_BOUND`] on the components in use, 0 on the
    /// others) and starting values (the guess's, where it has them).
    fn correction_bounds(b: &mut Build, mu: Block, corrections: &[Vec<(usize, usize)>]) {
        let n_correction = b.tr.layout().size(mu);
        for (k, comps) in corrections.iter().enumerate() {
            for i in 0..n_correction {
                let free = if i < comps.len() {
                    CORRECTION_BOUND
                } else {
                    0.0
                };
                b.tr.set_bound(mu, k, i, -free, free);
            }
            let start = b
                .guess
                .correction
                .as_ref()
                .map(|c| c[k].clone())
                .filter(|c| c.len() == n_correction);
            b.tr.set_guess(mu, k, &start.unwrap_or_else(|| vec![0.0; n_correction]));
        }
    }
}

/// Intervals that share their q defect's form: (corrected, the corrected components, ending
/// at an impact's `v⁻`); plain intervals sort first, so the rows keep their order without impacts.
type IntervalKind<'a> = (bool, &'a [(usize, usize)], bool);

/// The bound on each component of the stabilising correction `μ`. At the solution `μ` is of
/// the order of the scheme's error: up to 1e-3 where a foot turns about a stance point within
/// one interval (the trapezoid's straight line in q moves the point by O(Δq²)). Unbounded, the
/// early iterates use it to move the stance legs freely, and walk_2m_5steps ends
/// `RestorationFailed`; at 1e-3 the bound binds (238 iterations); at 1e-2 it does not (32).
const CORRECTION_BOUND: f64 = 1e-2;

/// The q defect of one interval: trapezoidal (Eq 5) or second-order, with the stabilising
/// correction `− Σ_j G_j(q_{k+1})ᵀ μ_j` where `comps` are the held components ([`ContactRows`]:
/// `G_j` is the Jacobian row of component j's point position); `v_end` the velocity block the
/// interval ends at (`v`, or `v_minus` into an impact).
fn q_defect(
    task: &ResolvedTask,
    layout: &sturdy_transcription::Layout,
    p: PointBlocks,
    v_end: Block,
    correction: Option<Block>,
    comps: &[(usize, usize)],
) -> Term {
    let scheme = task.task.scheme;
    let mu = correction.filter(|_| !comps.is_empty());
    let euclidean = task.model.nq == task.model.nv;
    match (scheme, mu) {
        _ if !euclidean || v_end != p.v => {}
        (Scheme::Trapezoidal, None) => return trapezoidal_defect("q_defect", layout, p.q, p.v),
        (Scheme::SecondOrderTrapezoidal, None) => {
            return second_order_trapezoidal_defect("q_defect", layout, p.q, p.v, p.a)
        }
        _ => {}
    }
    let model = &task.model;
    let (points, label) = component_points(task, comps);
    let name = if comps.is_empty() {
        "q_defect".to_string()
    } else {
        format!("q_defect[{label}]")
    };
    let mut inputs = vec![(0, p.q), (0, p.v), (0, p.a), (1, p.q), (1, v_end), (1, p.a)];
    inputs.extend(mu.map(|b| (0, b)));
    Term::trace(&name, layout, &inputs, 1, |b, prm| {
        let mut rows = if euclidean {
            scheme_q_defect(scheme, prm[0], [b[0], b[1], b[2]], [b[3], b[4], b[5]])
        } else {
            let xi = scheme_displacement(scheme, prm[0], [b[1], b[2]], [b[4], b[5]]);
            sturdy_model::configuration_defect(model, b[0], b[3], &xi)
        };
        if mu.is_some() {
            let mut data = Data::<Var>::new(model);
            for (j, &(_, axis)) in comps.iter().enumerate() {
                let g = sturdy_contact::contact_jacobians(
                    model,
                    &mut data,
                    &points[j..=j],
                    b[3],
                    &[axis],
                );
                for (r, &gi) in rows.iter_mut().zip(&g) {
                    *r -= gi * b[6][j];
                }
            }
        }
        rows
    })
}

/// The q defect of one interval under `scheme` from the knots' `(q, v, a)`: trapezoidal
/// `q₁ − q₀ − h/2 (v₀ + v₁)`, second-order `q₁ − q₀ − h v₀ − h²/6 (2 a₀ + a₁)`, or constant
/// acceleration `q₁ − q₀ − h v₀ − h²/2 a₀`.
fn scheme_q_defect(scheme: Scheme, h: Var, k0: [&[Var]; 3], k1: [&[Var]; 3]) -> Vec<Var> {
    let ([q0, v0, a0], [q1, v1, a1]) = (k0, k1);
    let c = |x: f64| Var::from_f64(x);
    (0..q0.len())
        .map(|i| match scheme {
            Scheme::SecondOrderTrapezoidal => {
                q1[i] - q0[i] - h * v0[i] - h * h * c(1.0 / 6.0) * (c(2.0) * a0[i] + a1[i])
            }
            Scheme::ConstantAcceleration => q1[i] - q0[i] - h * v0[i] - h * h * c(0.5) * a0[i],
            _ => q1[i] - q0[i] - h * c(0.5) * (v0[i] + v1[i]),
        })
        .collect()
}

/// The tangent-space displacement `ξ` of one interval under `scheme` (the q defect on the
/// manifold is `q₁ ⊖ (q₀ ⊕ ξ)`, `sturdy_model::configuration_defect`): trapezoidal
/// `h/2 (v₀ + v₁)`, second-order `h v₀ + h²/6 (2 a₀ + a₁)`, constant acceleration
/// `h v₀ + h²/2 a₀`.
fn scheme_displacement(scheme: Scheme, h: Var, k0: [&[Var]; 2], k1: [&[Var]; 2]) -> Vec<Var> {
    let ([v0, a0], [v1, a1]) = (k0, k1);
    let c = |x: f64| Var::from_f64(x);
    (0..v0.len())
        .map(|i| match scheme {
            Scheme::SecondOrderTrapezoidal => {
                h * v0[i] + h * h * c(1.0 / 6.0) * (c(2.0) * a0[i] + a1[i])
            }
            Scheme::ConstantAcceleration => h * v0[i] + h * h * c(0.5) * a0[i],
            _ => h * c(0.5) * (v0[i] + v1[i]),
        })
        .collect()
}

/// The quaternion of every free-flyer at unit norm, at every knot (the q defect on the
/// manifold leaves the norm free).
fn quaternion_norms(b: &mut Build) {
    let task = b.task;
    let model = &task.model;
    let count = sturdy_model::quaternion_norms(model, &sturdy_model::neutral(model)).len();
    if count == 0 {
        return;
    }
    let p = b.blocks.knot;
    let knots: Vec<usize> = (0..task.times.len()).collect();
    let tr = &mut b.tr;
    let norm = tr.add_term(Term::trace(
        "quaternion_norm",
        tr.layout(),
        &[(0, p.q)],
        0,
        |x, _| sturdy_model::quaternion_norms(model, x[0]),
    ));
    tr.add_constraints(norm, &knots, |_| vec![], |_| zeros(count));
}

/// The v defect of one interval: trapezoidal `v₁ − v₀ − h/2 (a₀ + a₁)` (both trapezoidal
/// schemes) or constant acceleration `v₁ − v₀ − h a₀`, `v₁` from block `v_end`.
fn v_defect(
    task: &ResolvedTask,
    layout: &sturdy_transcription::Layout,
    p: PointBlocks,
    v_end: Block,
) -> Term {
    let trapezoidal = task.task.scheme != Scheme::ConstantAcceleration;
    if trapezoidal && v_end == p.v {
        return trapezoidal_defect("v_defect", layout, p.v, p.a);
    }
    let (name, inputs) = if v_end == p.v {
        ("v_defect", vec![(0, p.v), (0, p.a), (1, p.v)])
    } else {
        (
            "v_defect_impact",
            vec![(0, p.v), (0, p.a), (1, v_end), (1, p.a)],
        )
    };
    Term::trace(name, layout, &inputs, 1, |b, prm| {
        (0..b[0].len())
            .map(|i| {
                let step = if trapezoidal {
                    prm[0] * Var::from_f64(0.5) * (b[1][i] + b[3][i])
                } else {
                    prm[0] * b[1][i]
                };
                b[2][i] - b[0][i] - step
            })
            .collect()
    })
}
