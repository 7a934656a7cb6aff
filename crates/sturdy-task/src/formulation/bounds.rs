//! The bounds of every collocation point: joint ranges (9b), velocity limits, torque limits
//! (9c), and no contact force off the ground (9l); Hermite-Simpson midpoints are in stance
//! when both their knots are.

use super::{Build, Component, PointBlocks};
use crate::task::ResolvedTask;
use sturdy_transcription::Transcription;

/// The point bounds.
pub struct PointBounds;

impl Component for PointBounds {
    fn name(&self) -> &str {
        "bounds"
    }

    fn add(&self, b: &mut Build) {
        let task = b.task;
        let n = task.times.len();
        for k in 0..n {
            point_bounds(&mut b.tr, task, b.blocks.knot, k, |c| task.loaded(c, k));
        }
        let Some(m) = b.blocks.mid else {
            return;
        };
        for k in 0..n - 1 {
            point_bounds(&mut b.tr, task, m, k, |c| {
                task.schedule.in_stance(c, k) && task.schedule.in_stance(c, k + 1)
            });
        }
        // The last knot starts no interval: its midpoint blocks are unused.
        for block in [Some(m.q), Some(m.v), Some(m.a), m.u, m.lambda]
            .into_iter()
            .flatten()
        {
            let zero = vec![0.0; b.tr.layout().size(block)];
            b.tr.fix(block, n - 1, &zero);
        }
    }
}

/// Bounds of one collocation point at knot `k`: joint ranges (9b), velocity limits, torque
/// limits (9c), and λ = 0 off contact (9l). In stance λ_z >= 0 (Eq 9d) follows from the cone
/// rows in a planar model (their sum is −2μλ_z <= 0); stating it as a bound too would make
/// three constraints active on two variables wherever a contact unloads (the cone's apex),
/// which breaks the constraint qualification the solver relies on.
fn point_bounds(
    tr: &mut Transcription,
    task: &ResolvedTask,
    p: PointBlocks,
    k: usize,
    in_stance: impl Fn(usize) -> bool,
) {
    let dim = task.force_dim();
    tr.set_bounds(p.q, k, &task.q_lower, &task.q_upper);
    let vl: Vec<f64> = task.v_limit.iter().map(|&l| -l).collect();
    tr.set_bounds(p.v, k, &vl, &task.v_limit);
    if let Some(ub) = p.u {
        let ul: Vec<f64> = task.u_limit.iter().map(|&l| -l).collect();
        tr.set_bounds(ub, k, &ul, &task.u_limit);
    }
    if let Some(lb) = p.lambda {
        for c in 0..task.contacts.len() {
            for i in 0..dim {
                let (lo, up) = if !in_stance(c) {
                    (0.0, 0.0)
                } else if i == dim - 1 && dim == 3 {
                    (0.0, f64::INFINITY)
                } else {
                    (f64::NEG_INFINITY, f64::INFINITY)
                };
                tr.set_bound(lb, k, c * dim + i, lo, up);
            }
        }
    }
}
