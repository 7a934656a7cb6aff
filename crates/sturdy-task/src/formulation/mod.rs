//! The trajectory optimisation of Eq 9 (Eq 31 with a robustness term, Eq 37 for a re-plan) as
//! a [`Formulation`]: a list of [`Component`]s, each one equation group in its own file,
//! composed into one [`Transcription`] in the manner of TOWR/ifopt's variable sets,
//! constraint sets and cost terms.
//!
//! Building runs three passes over the list: every component declares its variable blocks
//! ([`Component::declare`]), then adds its rows, costs and bounds ([`Component::add`]), then,
//! after the knots' starting values, sets the starting values it owns ([`Component::start`]).
//! The knot points' blocks (`q, v, a, u, λ`) exist before the first pass: every formulation
//! has them. The order of the list is the order of the rows in the NLP. A component holds
//! settings only, so one value is shared by every NLP built from a task: a task's own
//! components ([`ResolvedTask::add_component`]) thereby reach every stage, sweep point and
//! re-plan, and their [`Component::columns`] every result file.
//!
//! ```
//! use sturdy_task::formulation::{Build, Component, Formulation};
//! use sturdy_ad::Var;
//! use sturdy_spatial::Real;
//! use sturdy_transcription::Term;
//!
//! /// `w (q_z − 0.9)²` on the base height at every knot, as a running cost.
//! struct BaseHeight(f64);
//!
//! impl Component for BaseHeight {
//!     fn name(&self) -> &str {
//!         "cost.base_height"
//!     }
//!     fn add(&self, b: &mut Build) {
//!         let (q, w) = (b.blocks.knot.q, self.0);
//!         let iz = b.task.q_names.iter().position(|n| n == "base_z").unwrap();
//!         let term = b.tr.add_term(Term::trace(self.name(), b.tr.layout(), &[(0, q)], 0, |x, _| {
//!             let e = x[0][iz] - Var::from_f64(0.9);
//!             vec![e * e * Var::from_f64(w)]
//!         }));
//!         let weight = b.weight.clone();
//!         let knots: Vec<usize> = (0..weight.len()).collect();
//!         b.add_cost(term, &knots, |k| weight[k]);
//!     }
//! }
//!
//! let mut task = sturdy_task::load_task("../../tasks/stand_shift.ron").unwrap();
//! // Part of every NLP made from the task from here on (solve, pipeline stages, re-plans).
//! task.add_component(BaseHeight(1.0));
//! let guess = sturdy_task::trajectory::initial_guess(&task).unwrap();
//! let (tr, _blocks) = Formulation::standard(&task).build(&task, &guess);
//! let nlp = tr.build();
//! let term = nlp.term_stats().iter().find(|t| t.name == "cost.base_height").unwrap();
//! assert_eq!(term.instances, task.times.len());
//! ```

mod boundary;
mod bounds;
mod collocation;
mod contacts;
mod costs;
mod dynamics;
mod impacts;
mod points;
mod replan;
mod robustness;
mod selection;

pub use boundary::BoundaryConditions;
pub use bounds::PointBounds;
pub use collocation::Collocation;
pub use contacts::Contacts;
pub use costs::{Effort, Quantity, Rate, Tracking};
pub use dynamics::Dynamics;
pub use impacts::{impulse_names, Impacts};
pub use points::PointTerms;
pub use replan::{FirstKnot, PushMagnitude};
pub use robustness::SufRobustness;
pub use selection::correction_components;

use crate::schema::Scheme;
use crate::task::ResolvedTask;
use crate::trajectory::Trajectory;
use selection::ContactSelection;
use std::sync::Arc;
use sturdy_transcription::{Block, Layout, TermId, Transcription};

/// The variable blocks of the transcription.
#[derive(Clone, Copy, Debug)]
pub struct Blocks {
    /// The knots' blocks.
    pub knot: PointBlocks,
    /// Hermite-Simpson: the interval midpoints' blocks, stored at the interval's first knot
    /// (fixed to 0 at the last knot, which starts no interval).
    pub mid: Option<PointBlocks>,
    /// The robustness term's blocks (Eq 28), where the task has one.
    pub robust: Option<RobustBlocks>,
    /// A re-plan's push magnitude `α` (N), where it is maximised ([`crate::task::MaximisePush`]).
    pub push_magnitude: Option<Block>,
    /// [`crate::schema::ContactRows::Stabilized`]: the correction `μ` of each stance interval's q defect,
    /// stored at the interval's first knot (unused entries fixed to 0).
    pub correction: Option<Block>,
}
/// The robustness term's blocks at each knot.
#[derive(Clone, Copy, Debug)]
pub struct RobustBlocks {
    /// `K̄_λ`, row-major: `nc · dim` rows, `nκ` columns (Eq 27).
    pub kbar: Block,
    /// `ρ` (N).
    pub rho: Block,
    /// The slack `s` of Eq 30 (N).
    pub slack: Block,
}
/// The blocks of one collocation point (a knot or a midpoint).
#[derive(Clone, Copy, Debug)]
pub struct PointBlocks {
    /// Generalised coordinates.
    pub q: Block,
    /// Generalised velocities.
    pub v: Block,
    /// Generalised accelerations.
    pub a: Block,
    /// Actuated torques (absent without actuated joints).
    pub u: Option<Block>,
    /// Contact forces (absent without contacts).
    pub lambda: Option<Block>,
}

/// What a component works with while the NLP is built.
pub struct Build<'a> {
    /// The task.
    pub task: &'a ResolvedTask,
    /// The starting trajectory (one row of `q, v, a, u, λ` per knot).
    pub guess: &'a Trajectory,
    /// The NLP being composed.
    pub tr: Transcription,
    /// The variable blocks: the knot points' from the start, the others once declared.
    pub blocks: Blocks,
    /// Each knot's weight in the time average of a running cost ([`time_weights`]).
    pub weight: Vec<f64>,
    /// Which contact rows are stated (shared by the contact rows and the collocation's
    /// stabilising correction).
    pub(crate) selection: ContactSelection,
}

impl Build<'_> {
    /// Adds term `term` at `knots` to the objective with the factor `scale(k)` at knot `k`,
    /// times the task's [`ResolvedTask::objective_scale`]: every cost goes through here, so a
    /// stage that scales the objective (the feasibility re-plan) scales every term alike.
    pub fn add_cost(&mut self, term: TermId, knots: &[usize], scale: impl Fn(usize) -> f64) {
        let s = self.task.objective_scale;
        self.tr.add_cost(term, knots, |_| vec![], |k| s * scale(k));
    }
}

/// One equation group of the NLP: its variables, rows, costs, bounds and starting values.
/// [`Formulation::build`] calls [`declare`](Component::declare) on every component, then
/// [`add`](Component::add) on every component, then [`start`](Component::start).
///
/// A component holds its settings only: it finds the blocks it declared by name
/// (`b.tr.layout().block(..)`), so one value serves every NLP built from it, across the stages
/// of a pipeline and the threads of a sweep.
pub trait Component: Send + Sync {
    /// The name in logs and docs (a term's name is its own).
    fn name(&self) -> &str;
    /// Adds the component's variable blocks with `b.tr.add_block` (and notes them in
    /// `b.blocks` where they are standard ones), before any component adds rows.
    fn declare(&self, _b: &mut Build) {}
    /// Adds the component's rows and costs, and the bounds of the variables it constrains.
    fn add(&self, b: &mut Build);
    /// Sets starting values, after the knot points' (which overwrite values that
    /// [`Transcription::fix`] set during `add`).
    fn start(&self, _b: &mut Build) {}
    /// Per-knot result columns (name, one value per knot), read from a solution: they go to
    /// [`Trajectory::columns`], result.json and trajectory.csv.
    fn columns(&self, _solved: &Solved) -> Vec<(String, Vec<f64>)> {
        Vec::new()
    }
}

/// A solved NLP as a component reads its results back ([`Component::columns`]).
pub struct Solved<'a> {
    /// The task.
    pub task: &'a ResolvedTask,
    /// The NLP's variable layout.
    pub layout: &'a Layout,
    /// The solution.
    pub x: &'a [f64],
    /// The knot points' values and the standard blocks' (the trajectory without columns).
    pub trajectory: &'a Trajectory,
}

impl Solved<'_> {
    /// The values of block `b` at every knot.
    pub fn block(&self, b: Block) -> Vec<Vec<f64>> {
        (0..self.layout.knots())
            .map(|k| self.x[self.layout.range(k, b)].to_vec())
            .collect()
    }
}

/// Components a task carries beyond those its file asks for ([`ResolvedTask::add_component`]):
/// [`Formulation::standard`] appends them, so they are part of every NLP made from the task:
/// every stage of the robust pipeline, every point of a sweep, every re-plan.
#[derive(Clone, Default)]
pub struct Components(pub Vec<Arc<dyn Component>>);

impl std::fmt::Debug for Components {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.debug_list()
            .entries(self.0.iter().map(|c| c.name()))
            .finish()
    }
}

/// An NLP as a list of components, in the order of their rows.
#[derive(Clone, Default)]
pub struct Formulation {
    components: Vec<Arc<dyn Component>>,
}

impl Formulation {
    /// No components: the knot points' blocks only.
    pub fn new() -> Formulation {
        Formulation::default()
    }

    /// The components the task asks for: Eq 9 (dynamics, the scheme's defects, contact rows
    /// and friction cones, bounds, boundary conditions, the running costs), the robustness
    /// term of its measure where the task has one (Eq 31 for the SUF radius), a re-plan's Eq 37 terms, and then the task's
    /// own [`Components`].
    pub fn standard(task: &ResolvedTask) -> Formulation {
        let mut f = Formulation::new();
        let replan = task.replan.as_ref();
        f.push(Dynamics);
        if let Some(m) = replan.and_then(|r| r.maximise) {
            f.push(PushMagnitude::new(m));
        }
        f.push(Collocation);
        if !task.impacts.is_empty() {
            f.push(Impacts);
        }
        f.push(Contacts);
        f.push(PointBounds);
        if replan.is_some() {
            f.push(FirstKnot);
        }
        f.push(BoundaryConditions);
        for effort in Effort::standard(task) {
            f.push(effort);
        }
        if !task.track.is_empty() {
            f.push(Tracking);
        }
        if !task.points.is_empty() {
            f.push(PointTerms);
        }
        for rate in Rate::standard(task) {
            f.push(rate);
        }
        if let Some(spec) = &task.task.robustness {
            if !task.contacts.is_empty() {
                f.components.push(task.metric.0.component(task, spec));
            }
        }
        f.components.extend(task.components.0.iter().cloned());
        f
    }

    /// Appends a component (its rows after every other's).
    pub fn push(&mut self, component: impl Component + 'static) {
        self.components.push(Arc::new(component));
    }

    /// The components, in order.
    pub fn components(&self) -> &[Arc<dyn Component>] {
        &self.components
    }

    /// The components' names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.components.iter().map(|c| c.name()).collect()
    }

    /// Composes the NLP for `task` from the starting trajectory `guess`.
    pub fn build(&self, task: &ResolvedTask, guess: &Trajectory) -> (Transcription, Blocks) {
        let mut tr = Transcription::new(task.times.len());
        let knot = knot_points(task, &mut tr);
        let mut b = Build {
            task,
            guess,
            tr,
            blocks: Blocks {
                knot,
                mid: None,
                robust: None,
                push_magnitude: None,
                correction: None,
            },
            weight: time_weights(task),
            selection: selection::select_contact_rows(task),
        };
        for c in &self.components {
            c.declare(&mut b);
        }
        for c in &self.components {
            c.add(&mut b);
        }
        knot_start(&mut b);
        for c in &self.components {
            c.start(&mut b);
        }
        (b.tr, b.blocks)
    }
}

/// The knot points' blocks: `q, v, a`, and `u` and `λ` where the robot has actuators and the
/// task contacts.
fn knot_points(task: &ResolvedTask, tr: &mut Transcription) -> PointBlocks {
    let model = &task.model;
    let (nu, nc) = (task.actuated.len(), task.contacts.len());
    PointBlocks {
        q: tr.add_block("q", model.nq),
        v: tr.add_block("v", model.nv),
        a: tr.add_block("a", model.nv),
        u: (nu > 0).then(|| tr.add_block("u", nu)),
        lambda: (nc > 0).then(|| tr.add_block("lambda", nc * task.force_dim())),
    }
}

/// The knot points' starting values, from the guess.
fn knot_start(b: &mut Build) {
    let (p, guess) = (b.blocks.knot, b.guess);
    for k in 0..b.task.times.len() {
        b.tr.set_guess(p.q, k, &guess.q[k]);
        b.tr.set_guess(p.v, k, &guess.v[k]);
        b.tr.set_guess(p.a, k, &guess.a[k]);
        if let Some(ub) = p.u {
            b.tr.set_guess(ub, k, &guess.u[k]);
        }
        if let Some(lb) = p.lambda {
            b.tr.set_guess(lb, k, &guess.lambda[k]);
        }
    }
}

/// The running costs' time weights (Eq 9a as a time average): the trapezoidal weights
/// `ω_k = (h_{k−1} + h_k) / 2T` of the collocation itself (Simpson's `h/6` of each adjacent
/// interval under Hermite-Simpson, whose midpoints get `4h/6`). The thesis's uniform `1/N`
/// weighs the end knots twice as much as the dynamics do (the defects integrate them with
/// `h/2`): the optimum then exploits the mismatch with forces and accelerations alternating
/// from knot to knot (the trapezoidal rule cannot see such a zig-zag), a nearly flat valley in
/// which IPOPT, and sturdy, crawl for thousands of iterations. With consistent weights the
/// zig-zag only costs, and the solve converges.
pub fn time_weights(task: &ResolvedTask) -> Vec<f64> {
    let n = task.times.len();
    let share = if task.task.scheme == Scheme::HermiteSimpson {
        1.0 / 6.0
    } else {
        0.5
    };
    (0..n)
        .map(|k| {
            let before = if k > 0 { task.h(k - 1) } else { 0.0 };
            let after = if k + 1 < n { task.h(k) } else { 0.0 };
            share * (before + after) / task.task.duration
        })
        .collect()
}

/// `(0..n − 1)`: the knots that start an interval.
fn intervals(task: &ResolvedTask) -> Vec<usize> {
    (0..task.times.len() - 1).collect()
}

/// `m` equality rows `= 0`.
fn zeros(m: usize) -> (Vec<f64>, Vec<f64>) {
    (vec![0.0; m], vec![0.0; m])
}
