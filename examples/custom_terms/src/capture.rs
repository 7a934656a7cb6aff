//! The capture-point margin as a robustness measure.

use std::sync::Arc;
use sturdy_contact::contact_positions;
use sturdy_dynamics::{center_of_mass, center_of_mass_velocity, Data};
use sturdy_spatial::Real;
use sturdy_task::{
    formulation::{Build, Component, Solved},
    metric::{Evaluation, RobustnessMetric},
    schema::Robustness,
    ResolvedTask, TaskError, Trajectory,
};
use sturdy_transcription::Term;

const GRAVITY: f64 = 9.81;

/// The capture-point margin (m) of a planar robot: how far the instantaneous capture point
/// `x_cp = c_x + ċ_x / ω`, `ω = sqrt(g / c_z)` (the linear inverted pendulum's), lies inside
/// the support, the interval between its stance points furthest back and furthest forward:
/// `min(x_cp − min_c x_c, max_c x_c − x_cp)`; 0 in flight. A push on the CoM moves the capture
/// point; the margin is how far it can move before the robot has to step.
pub struct CaptureMargin;

/// The robust stage's part of [`CaptureMargin`]: a margin variable `m` per knot with
/// `m ≤ x_cp − x_back` and `m ≤ x_front − x_cp` (`m = 0` in flight), and `−w m` in the
/// objective with the collocation's time weights. The back and front points are those of the
/// starting trajectory; were they to change places, `m` stays a lower bound of the margin.
pub struct CaptureMarginTerm {
    /// `w` (per m).
    pub weight: f64,
}

/// The capture point's `x` and the contact points' `x` at `q, v`.
fn capture_point<T: Real>(task: &ResolvedTask, q: &[T], v: &[T]) -> (T, Vec<T>) {
    let model = &task.model;
    let mut data = Data::<T>::new(model);
    let c = center_of_mass(model, &mut data, q);
    let cdot = center_of_mass_velocity(model, &mut data, q, v);
    let omega = (T::from_f64(GRAVITY) / c[2]).sqrt();
    let points = contact_positions(model, &mut data, &task.contacts, q);
    (
        c[0] + cdot[0] / omega,
        points.iter().map(|p| p[0]).collect(),
    )
}

/// The stance points furthest back and furthest forward at knot `k` of `tr`.
fn edges(task: &ResolvedTask, tr: &Trajectory, k: usize) -> Option<(usize, usize)> {
    let (_, x) = capture_point(task, &tr.q[k], &tr.v[k]);
    let on = (0..task.contacts.len()).filter(|&c| task.schedule.in_stance(c, k));
    let back = on.clone().min_by(|&a, &b| x[a].total_cmp(&x[b]))?;
    let front = on.max_by(|&a, &b| x[a].total_cmp(&x[b]))?;
    Some((back, front))
}

impl RobustnessMetric for CaptureMargin {
    fn name(&self) -> &str {
        "capture"
    }

    fn label(&self) -> &str {
        "capture-point margin (m)"
    }

    fn evaluate(&self, task: &ResolvedTask, tr: &Trajectory) -> Result<Evaluation, TaskError> {
        let value = (0..tr.q.len())
            .map(|k| match edges(task, tr, k) {
                Some((back, front)) => {
                    let (cp, x) = capture_point(task, &tr.q[k], &tr.v[k]);
                    (cp - x[back]).min(x[front] - cp)
                }
                None => 0.0,
            })
            .collect();
        Ok(Evaluation::new(value))
    }

    fn component(&self, _task: &ResolvedTask, spec: &Robustness) -> Arc<dyn Component> {
        Arc::new(CaptureMarginTerm {
            weight: spec.weight,
        })
    }

    /// The margin variable starts at the exact margin (its rows then hold with equality at the
    /// nearest edge).
    fn warm_start(&self, guess: &mut Trajectory, evaluation: &Evaluation, _spec: &Robustness) {
        guess.columns.retain(|(n, _)| n != "margin");
        guess
            .columns
            .push(("margin".into(), evaluation.value.clone()));
    }
}

impl Component for CaptureMarginTerm {
    fn name(&self) -> &str {
        "robustness.capture"
    }

    fn declare(&self, b: &mut Build) {
        b.tr.add_block("margin", 1);
    }

    fn add(&self, b: &mut Build) {
        let Some(m) = b.tr.layout().block("margin") else {
            return;
        };
        let (task, p) = (b.task, b.blocks.knot);
        let n = task.times.len();
        let mut by_edges: std::collections::BTreeMap<(usize, usize), Vec<usize>> =
            Default::default();
        for k in 0..n {
            match edges(task, b.guess, k) {
                Some(e) => by_edges.entry(e).or_default().push(k),
                None => b.tr.set_bounds(m, k, &[0.0], &[0.0]),
            }
        }
        for ((back, front), knots) in by_edges {
            let rows = b.tr.add_term(Term::trace(
                &format!(
                    "capture[{}, {}]",
                    task.contacts[back].name, task.contacts[front].name
                ),
                b.tr.layout(),
                &[(0, p.q), (0, p.v), (0, m)],
                0,
                |x, _| {
                    let (cp, xc) = capture_point(task, x[0], x[1]);
                    vec![cp - xc[back] - x[2][0], xc[front] - cp - x[2][0]]
                },
            ));
            let bounds = (vec![0.0; 2], vec![f64::INFINITY; 2]);
            b.tr.add_constraints(rows, &knots, |_| vec![], |_| bounds.clone());
        }
        let gain = b.tr.add_term(Term::trace(
            "margin",
            b.tr.layout(),
            &[(0, m)],
            0,
            |x, _| vec![x[0][0]],
        ));
        let (w, time) = (self.weight, b.weight.clone());
        let knots: Vec<usize> = (0..n).collect();
        b.add_cost(gain, &knots, |k| -w * time[k]);
    }

    fn start(&self, b: &mut Build) {
        let Some(m) = b.tr.layout().block("margin") else {
            return;
        };
        if let Some((_, start)) = b.guess.columns.iter().find(|(n, _)| n == "margin") {
            for (k, &x) in start.iter().enumerate() {
                b.tr.set_guess(m, k, &[x]);
            }
        }
    }

    fn columns(&self, solved: &Solved) -> Vec<(String, Vec<f64>)> {
        let Some(m) = solved.layout.block("margin") else {
            return Vec::new();
        };
        let margin = solved.block(m).iter().map(|x| x[0]).collect();
        vec![("margin".into(), margin)]
    }
}
