//! The assembled problem ([`TrajectoryNlp`]), a [`sturdy_nlp::Problem`].

use crate::layout::Layout;
use crate::plan::{EvalContext, Plan, Scratch, TapeKind, Weights};
use crate::transcription::Transcription;
use std::time::Instant;
use sturdy_nlp::{EvalError, Problem};

/// How a term is used in the assembled problem.
#[derive(Clone, Debug)]
pub struct TermStats {
    /// The term's name.
    pub name: String,
    /// Constraint rows it contributes.
    pub rows: usize,
    /// Knots it is evaluated at.
    pub instances: usize,
}

/// Where one set's values go in the global vectors.
pub(crate) struct SetEval {
    pub(crate) set: usize,
    pub(crate) term: usize,
    /// Global variable index of each local input, instance after instance.
    pub(crate) idx: Vec<usize>,
    pub(crate) row0: usize,
    /// First entry in the Jacobian (or gradient) and Hessian value arrays.
    pub(crate) jac0: usize,
    pub(crate) hess0: usize,
}

/// The transcribed NLP: a [`sturdy_nlp::Problem`] evaluating every term at every knot where it
/// applies, from tapes, without allocation.
pub struct TrajectoryNlp {
    pub(crate) tr: Transcription,
    pub(crate) n: usize,
    pub(crate) m: usize,
    pub(crate) x_l: Vec<f64>,
    pub(crate) x_u: Vec<f64>,
    pub(crate) g_l: Vec<f64>,
    pub(crate) g_u: Vec<f64>,
    pub(crate) x0: Vec<f64>,
    pub(crate) jac_pattern: Vec<(usize, usize)>,
    pub(crate) hess_pattern: Vec<(usize, usize)>,
    /// Global variable of each gradient entry of the cost sets.
    pub(crate) grad_pattern: Vec<usize>,
    pub(crate) evals: Vec<SetEval>,
    pub(crate) cost_evals: Vec<SetEval>,
    /// The constraint values', the Jacobian's and the Hessian's evaluations, each split in two.
    pub(crate) plans: [Plan; 3],
    /// Scratch of the two halves (the first also the objective's and the gradient's).
    pub(crate) scratch: [Scratch; 2],
    pub(crate) out: Vec<f64>,
    pub(crate) eval_time: f64,
    pub(crate) stats: Vec<TermStats>,
}

pub(crate) fn finite(v: &[f64], what: &str) -> Result<(), EvalError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(EvalError(format!("{what} is not finite")))
    }
}

impl TrajectoryNlp {
    /// The transcription it was built from (layout, terms).
    pub fn transcription(&self) -> &Transcription {
        &self.tr
    }
    /// The variable layout.
    pub fn layout(&self) -> &Layout {
        &self.tr.layout
    }
    /// Per term: rows and knots.
    pub fn term_stats(&self) -> &[TermStats] {
        &self.stats
    }
    /// Seconds spent evaluating tapes so far.
    pub fn eval_time(&self) -> f64 {
        self.eval_time
    }
    /// Replaces the starting point (e.g. with an earlier solution).
    pub fn set_initial_point(&mut self, x: &[f64]) {
        self.x0.copy_from_slice(x);
    }
    /// Constraint bounds `(g_L, g_U)`.
    pub fn constraint_bounds(&self) -> (&[f64], &[f64]) {
        (&self.g_l, &self.g_u)
    }
    /// Variable bounds `(x_L, x_U)`.
    pub fn variable_bounds(&self) -> (&[f64], &[f64]) {
        (&self.x_l, &self.x_u)
    }
    /// Non-zeros of the constraint Jacobian and of the Hessian's lower triangle (duplicates
    /// included; the KKT assembly sums them).
    pub fn nnz(&self) -> (usize, usize) {
        (self.jac_pattern.len(), self.hess_pattern.len())
    }

    /// What constraint row `r` is: (term name, base knot, output of the term).
    pub fn describe_row(&self, r: usize) -> Option<(&str, usize, usize)> {
        let e = self.evals.iter().rev().find(|e| e.row0 <= r)?;
        let set = &self.tr.constraints[e.set];
        let term = &self.tr.terms[e.term];
        let i = (r - e.row0) / term.n_out;
        let knot = *set.knots.get(i)?;
        Some((&term.name, knot, (r - e.row0) % term.n_out))
    }

    /// What variable `i` is: (block name, knot, component).
    pub fn describe_variable(&self, i: usize) -> (&str, usize, usize) {
        let layout = &self.tr.layout;
        let k = i / layout.stride();
        let b = layout
            .blocks()
            .find(|&b| layout.range(k, b).contains(&i))
            .expect("every variable is in a block");
        (layout.name(b), k, i - layout.range(k, b).start)
    }

    /// Runs one of the evaluation plans into `out` (the constraint values, the Jacobian's or the
    /// Hessian's entries, in the order of their patterns): its two halves at once when it has
    /// two, on this thread and on rayon's pool.
    pub(crate) fn run_plan(
        &mut self,
        kind: TapeKind,
        x: &[f64],
        weights: Weights,
        out: &mut [f64],
    ) {
        let t0 = Instant::now();
        let plan = &self.plans[kind as usize];
        let ctx = EvalContext {
            tr: &self.tr,
            evals: &self.evals,
            cost_evals: &self.cost_evals,
            x,
            weights,
            kind,
        };
        let [s1, s2] = &mut self.scratch;
        match &plan.halves {
            Some(h) if plan.parallel => {
                let (first, second) = out.split_at_mut(h.split);
                sturdy_parallel::both(
                    true,
                    || ctx.run(&h.first, s1, first, 0),
                    || ctx.run(&h.second, s2, second, h.split),
                );
            }
            _ => ctx.run(&plan.whole, s1, out, 0),
        }
        self.eval_time += t0.elapsed().as_secs_f64();
    }

    /// Whether the constraint, Jacobian and Hessian evaluations run in two halves on two
    /// threads (the default where rayon has two threads and the problem is large enough), or
    /// on this thread alone. The values are the same either way, to the bit.
    pub fn set_parallel_evaluation(&mut self, parallel: bool) {
        for plan in &mut self.plans {
            // A plan without halves (outputs not contiguous) stays whole.
            plan.parallel = parallel && plan.halves.is_some();
        }
    }

    /// Whether any of those evaluations runs in two halves.
    pub fn parallel_evaluation(&self) -> bool {
        self.plans.iter().any(|p| p.parallel)
    }

    /// Gathers the inputs of one cost set into the first scratch's `xs`.
    pub(crate) fn gather_cost(&mut self, e: usize, x: &[f64]) -> (usize, usize) {
        let (ev, set) = (&self.cost_evals[e], &self.tr.costs[e]);
        for (dst, &i) in self.scratch[0].xs.iter_mut().zip(&ev.idx) {
            *dst = x[i];
        }
        (ev.idx.len(), set.knots.len())
    }
}

impl Problem for TrajectoryNlp {
    fn num_variables(&self) -> usize {
        self.n
    }
    fn num_constraints(&self) -> usize {
        self.m
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        x_l.copy_from_slice(&self.x_l);
        x_u.copy_from_slice(&self.x_u);
        g_l.copy_from_slice(&self.g_l);
        g_u.copy_from_slice(&self.g_u);
    }
    fn initial_point(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.x0);
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let t0 = Instant::now();
        let mut f = 0.0;
        for e in 0..self.cost_evals.len() {
            let (ni, count) = self.gather_cost(e, x);
            let ev = &self.cost_evals[e];
            let set = &self.tr.costs[e];
            let term = &self.tr.terms[ev.term];
            let scratch = &mut self.scratch[0];
            let ws = &mut scratch.workspaces[ev.term].0;
            term.value()
                .eval_many(ws, &scratch.xs[..ni], &set.params, &mut self.out[..count]);
            f += self.out[..count]
                .iter()
                .zip(&set.scale)
                .map(|(v, s)| v * s)
                .sum::<f64>();
        }
        self.eval_time += t0.elapsed().as_secs_f64();
        if f.is_finite() {
            Ok(f)
        } else {
            Err(EvalError("objective is not finite".into()))
        }
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let t0 = Instant::now();
        grad.iter_mut().for_each(|g| *g = 0.0);
        for e in 0..self.cost_evals.len() {
            let (ni, count) = self.gather_cost(e, x);
            let ev = &self.cost_evals[e];
            let set = &self.tr.costs[e];
            let term = &self.tr.terms[ev.term];
            let nnz = term.jacobian().pattern.len();
            let scratch = &mut self.scratch[0];
            let ws = &mut scratch.workspaces[ev.term].1;
            term.jacobian().tape.eval_many(
                ws,
                &scratch.xs[..ni],
                &set.params,
                &mut self.out[..count * nnz],
            );
            for i in 0..count {
                for j in 0..nnz {
                    let g = self.grad_pattern[ev.jac0 + i * nnz + j];
                    grad[g] += set.scale[i] * self.out[i * nnz + j];
                }
            }
        }
        self.eval_time += t0.elapsed().as_secs_f64();
        finite(grad, "objective gradient")
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.run_plan(TapeKind::Value, x, Weights::NONE, g);
        finite(g, "constraints")
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        self.jac_pattern.clone()
    }
    fn jacobian_values(&mut self, x: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        self.run_plan(TapeKind::Jacobian, x, Weights::NONE, values);
        finite(values, "constraint Jacobian")
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        self.hess_pattern.clone()
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        self.run_plan(TapeKind::Hessian, x, Weights { sigma, lambda }, values);
        finite(values, "Lagrangian Hessian")
    }
}
