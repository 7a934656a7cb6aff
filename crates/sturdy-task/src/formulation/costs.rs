//! The running costs of Eq 9a, each dimensionless and averaged over time with the
//! [`super::time_weights`] (docs/tasks.md, costs): effort (`w (x/scale)²` of the torques,
//! contact forces or accelerations), joint tracking (`w (q_j − target)²`), and the change of
//! the torques and forces from knot to knot.

use super::{intervals, Build, Component, PointBlocks};
use crate::task::ResolvedTask;
use sturdy_ad::Var;
use sturdy_spatial::Real;
use sturdy_transcription::{Block, Layout, Term};

/// Standard gravity (m/s²): the scale of the acceleration cost.
const GRAVITY: f64 = 9.81;

/// What an [`Effort`] or a [`Rate`] cost measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// The actuated torques, each over its scale ([`ResolvedTask::torque_scales`]).
    Torque,
    /// The contact forces, over the body weight.
    Force,
    /// The generalised accelerations, over g.
    Acceleration,
}

/// `w Σ (x_i / scale_i)²` of one quantity at every knot (and Hermite-Simpson midpoint).
pub struct Effort {
    quantity: Quantity,
    weight: f64,
}

impl Effort {
    /// The effort cost of `quantity` with weight `weight`.
    pub fn new(quantity: Quantity, weight: f64) -> Effort {
        Effort { quantity, weight }
    }

    /// The task's effort costs with a non-zero weight, on blocks the task has.
    pub fn standard(task: &ResolvedTask) -> Vec<Effort> {
        let c = &task.task.costs;
        [
            (Quantity::Torque, c.torque, !task.actuated.is_empty()),
            (Quantity::Force, c.force, !task.contacts.is_empty()),
            (Quantity::Acceleration, c.acceleration, true),
        ]
        .into_iter()
        .filter(|&(_, w, present)| w != 0.0 && present)
        .map(|(q, w, _)| Effort::new(q, w))
        .collect()
    }

    /// The block and the scales of each component.
    fn of(&self, task: &ResolvedTask, p: PointBlocks) -> Option<(Block, Vec<f64>)> {
        let nv = task.model.nv;
        match self.quantity {
            Quantity::Torque => p.u.map(|b| (b, task.torque_scales())),
            Quantity::Force => {
                let n = task.contacts.len() * task.force_dim();
                p.lambda.map(|b| (b, vec![task.body_weight(); n]))
            }
            Quantity::Acceleration => Some((p.a, vec![GRAVITY; nv])),
        }
    }

    fn base_name(&self) -> &'static str {
        match self.quantity {
            Quantity::Torque => "cost.torque",
            Quantity::Force => "cost.force",
            Quantity::Acceleration => "cost.acceleration",
        }
    }
}

impl Component for Effort {
    fn name(&self) -> &str {
        self.base_name()
    }

    fn add(&self, b: &mut Build) {
        for (p, suffix, knots, weight) in running_points(b) {
            let Some((block, scale)) = self.of(b.task, p) else {
                continue;
            };
            let w = self.weight;
            let t = b.tr.add_term(Term::trace(
                &format!("{}{suffix}", self.base_name()),
                b.tr.layout(),
                &[(0, block)],
                0,
                |x, _| vec![squares(x[0], &scale) * Var::from_f64(w)],
            ));
            b.add_cost(t, &knots, |k| weight[k]);
        }
    }
}

/// The task's tracking costs `w (q_j − target)²` ([`crate::schema::Costs::track`]).
pub struct Tracking;

impl Component for Tracking {
    fn name(&self) -> &str {
        "cost.track"
    }

    fn add(&self, b: &mut Build) {
        let task = b.task;
        for (p, suffix, knots, weight) in running_points(b) {
            for &(i, target, w) in &task.track {
                let name = format!("cost.track.{}{suffix}", task.q_names[i]);
                let t =
                    b.tr.add_term(Term::trace(&name, b.tr.layout(), &[(0, p.q)], 0, |x, _| {
                        let e = x[0][i] - Var::from_f64(target);
                        vec![e * e * Var::from_f64(w)]
                    }));
                b.add_cost(t, &knots, |k| weight[k]);
            }
        }
    }
}

/// `Σ (x_i / scale_i)²`.
fn squares(x: &[Var], scale: &[f64]) -> Var {
    x.iter().zip(scale).fold(Var::from_f64(0.0), |s, (&y, &c)| {
        s + y * y * Var::from_f64(1.0 / (c * c))
    })
}

/// The points a running cost sums over: the knots with their time weights and, under
/// Hermite-Simpson, the interval midpoints (stored at their first knot) with `4h/6T`; with
/// each, the suffix of its terms' names. The weights are indexed by knot.
fn running_points(b: &Build) -> Vec<(PointBlocks, &'static str, Vec<usize>, Vec<f64>)> {
    let task = b.task;
    let n = task.times.len();
    let mut out = vec![(b.blocks.knot, "", (0..n).collect(), b.weight.clone())];
    if let Some(m) = b.blocks.mid {
        let mid_weight = (0..n)
            .map(|k| {
                if k + 1 < n {
                    4.0 / 6.0 * task.h(k) / task.task.duration
                } else {
                    0.0
                }
            })
            .collect();
        out.push((m, "_mid", intervals(task), mid_weight));
    }
    out
}

/// The change of the torques or the contact forces from knot to knot
/// ([`crate::schema::Costs::torque_rate`], [`crate::schema::Costs::force_rate`]), `w Σ ((x_{k+1} − x_k) /
/// scale)²` weighted by `h_k / T`; a force counts over the intervals its contact is in stance
/// at both knots.
pub struct Rate {
    quantity: Quantity,
    weight: f64,
}

impl Rate {
    /// The rate cost of `quantity` (torques or forces) with weight `weight`.
    pub fn new(quantity: Quantity, weight: f64) -> Rate {
        Rate { quantity, weight }
    }

    /// The task's rate costs with a non-zero weight, on blocks the task has.
    pub fn standard(task: &ResolvedTask) -> Vec<Rate> {
        let c = &task.task.costs;
        [
            (Quantity::Torque, c.torque_rate, !task.actuated.is_empty()),
            (Quantity::Force, c.force_rate, !task.contacts.is_empty()),
        ]
        .into_iter()
        .filter(|&(_, w, present)| w != 0.0 && present)
        .map(|(q, w, _)| Rate::new(q, w))
        .collect()
    }
}

impl Component for Rate {
    fn name(&self) -> &str {
        match self.quantity {
            Quantity::Force => "cost.force_rate",
            _ => "cost.torque_rate",
        }
    }

    fn add(&self, b: &mut Build) {
        let task = b.task;
        let n = task.times.len();
        let weight = |k: usize| task.h(k) / task.task.duration;
        let p = b.blocks.knot;
        let (name, w) = (self.name().to_string(), self.weight);
        match (self.quantity, p.u, p.lambda) {
            (Quantity::Torque, Some(ub), _) => {
                let rows = task.torque_scales().into_iter().enumerate().collect();
                let t = b.tr.add_term(change(b.tr.layout(), &name, ub, w, rows));
                b.add_cost(t, &intervals(task), weight);
            }
            (Quantity::Force, _, Some(lb)) => {
                let dim = task.force_dim();
                let stance = |c: usize, k: usize| task.schedule.in_stance(c, k);
                let mut groups: std::collections::BTreeMap<Vec<usize>, Vec<usize>> =
                    Default::default();
                for k in 0..n - 1 {
                    let on: Vec<usize> = (0..task.contacts.len())
                        .filter(|&c| stance(c, k) && stance(c, k + 1))
                        .collect();
                    if !on.is_empty() {
                        groups.entry(on).or_default().push(k);
                    }
                }
                for (on, knots) in groups {
                    let rows = on
                        .iter()
                        .flat_map(|&c| c * dim..(c + 1) * dim)
                        .map(|i| (i, task.body_weight()))
                        .collect();
                    let t = b.tr.add_term(change(b.tr.layout(), &name, lb, w, rows));
                    b.add_cost(t, &knots, weight);
                }
            }
            _ => {}
        }
    }
}

/// `w Σ_i ((x_{k+1,i} − x_{k,i}) / scale_i)²` over the rows `(i, scale_i)` of `block`.
fn change(layout: &Layout, name: &str, block: Block, w: f64, rows: Vec<(usize, f64)>) -> Term {
    Term::trace(name, layout, &[(0, block), (1, block)], 0, |x, _| {
        let s = rows.iter().fold(Var::from_f64(0.0), |s, &(i, c)| {
            let d = (x[1][i] - x[0][i]) * Var::from_f64(1.0 / c);
            s + d * d
        });
        vec![s * Var::from_f64(w)]
    })
}
