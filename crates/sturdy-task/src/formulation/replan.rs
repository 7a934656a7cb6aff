//! A re-plan's own terms (Eq 37): the largest push as one NLP (a push magnitude `α` to
//! maximise), and the first knot's state and torques kept from the reference (Eq 37g).

use super::{intervals, zeros, Build, Component};
use crate::task::MaximisePush;
use sturdy_transcription::{hold_difference, Term};

/// The push magnitude `α >= 0` (N), one value for the whole re-plan (held constant from knot
/// to knot), with `−w α` in the objective: the dynamics rows scale the push of 1 N by it.
pub struct PushMagnitude {
    maximise: MaximisePush,
}

impl PushMagnitude {
    /// The push magnitude of a re-plan that maximises it.
    pub fn new(maximise: MaximisePush) -> PushMagnitude {
        PushMagnitude { maximise }
    }
}

impl Component for PushMagnitude {
    fn name(&self) -> &str {
        "push_magnitude"
    }

    fn declare(&self, b: &mut Build) {
        b.blocks.push_magnitude = Some(b.tr.add_block("push_magnitude", 1));
    }

    fn add(&self, b: &mut Build) {
        let Some(pm) = b.blocks.push_magnitude else {
            return;
        };
        let mp = self.maximise;
        for k in 0..b.task.times.len() {
            b.tr.set_bounds(pm, k, &[0.0], &[f64::INFINITY]);
            b.tr.set_guess(pm, k, &[mp.start]);
        }
        let constant = b.tr.add_term(hold_difference(
            "push_magnitude.constant",
            b.tr.layout(),
            pm,
            |x| x.to_vec(),
        ));
        let intervals = intervals(b.task);
        b.tr.add_constraints(constant, &intervals, |_| vec![], |_| zeros(1));
        let gain = b.tr.add_term(Term::trace(
            "push_magnitude",
            b.tr.layout(),
            &[(0, pm)],
            0,
            |x, _| vec![x[0][0]],
        ));
        b.add_cost(gain, &[0], |_| -mp.weight);
    }
}

/// Eq 37g: a re-plan starts from the reference's state at the instant of disturbance, and
/// cannot change the first knot's torques, unless they react at once
/// ([`crate::disturb::Reaction::AtPush`]: then `first_torques` is `None`).
pub struct FirstKnot;

impl Component for FirstKnot {
    fn name(&self) -> &str {
        "replan.first_knot"
    }

    fn add(&self, b: &mut Build) {
        let Some(r) = &b.task.replan else {
            return;
        };
        let p = b.blocks.knot;
        if let (Some(ub), Some(u0)) = (p.u, &r.first_torques) {
            b.tr.fix(ub, 0, u0);
        }
        b.tr.fix(p.v, 0, &r.first_velocities);
    }
}
