//! A running cost on the CoM height.

use sturdy_ad::Var;
use sturdy_dynamics::{center_of_mass, Data};
use sturdy_spatial::Real;
use sturdy_task::{
    formulation::{Build, Component, Solved},
    ResolvedTask,
};
use sturdy_transcription::Term;

/// `w (c_z(q) − target)²` at every knot, averaged over time with the collocation's weights as
/// sturdy's own running costs are; its result column `com_z` is the CoM height (m).
pub struct ComHeight {
    /// The CoM height aimed at (m).
    pub target: f64,
    /// `w` (per m²).
    pub weight: f64,
}

impl Component for ComHeight {
    fn name(&self) -> &str {
        "cost.com_height"
    }

    fn add(&self, b: &mut Build) {
        let (model, q) = (&b.task.model, b.blocks.knot.q);
        let (target, weight) = (self.target, self.weight);
        let term = b.tr.add_term(Term::trace(
            self.name(),
            b.tr.layout(),
            &[(0, q)],
            0,
            |x, _| {
                let mut data = Data::<Var>::new(model);
                let dz = center_of_mass(model, &mut data, x[0])[2] - Var::from_f64(target);
                vec![dz * dz * Var::from_f64(weight)]
            },
        ));
        let time = b.weight.clone();
        let knots: Vec<usize> = (0..time.len()).collect();
        b.add_cost(term, &knots, |k| time[k]);
    }

    fn columns(&self, solved: &Solved) -> Vec<(String, Vec<f64>)> {
        vec![(
            "com_z".into(),
            com_heights(solved.task, &solved.trajectory.q),
        )]
    }
}

/// The CoM height (m) at each of the coordinates `q`.
pub fn com_heights(task: &ResolvedTask, q: &[Vec<f64>]) -> Vec<f64> {
    let mut data = Data::<f64>::new(&task.model);
    q.iter()
        .map(|q| center_of_mass(&task.model, &mut data, q)[2])
        .collect()
}
