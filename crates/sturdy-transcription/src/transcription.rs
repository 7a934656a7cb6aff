//! The builder: variable blocks, terms used as constraints or costs at lists of knots, bounds
//! and guesses; [`Transcription::build`] assembles them into a [`TrajectoryNlp`].

use crate::layout::{Block, Layout};
use crate::nlp::{SetEval, TermStats, TrajectoryNlp};
use crate::plan::{Plan, Scratch, TapeKind};
use crate::term::{compile_terms, Term, TermId};

/// A term used at a list of base knots.
#[derive(Clone, Debug)]
pub(crate) struct Set {
    pub(crate) term: usize,
    pub(crate) knots: Vec<usize>,
    /// `n_params` values per knot.
    pub(crate) params: Vec<f64>,
    /// Constraint bounds, `n_out` per knot (constraints only).
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    /// Cost factor per knot (costs only).
    pub(crate) scale: Vec<f64>,
}

/// Variable bounds and starting values of one block, `knots × size`.
#[derive(Clone, Debug)]
pub(crate) struct BlockValues {
    pub(crate) lower: Vec<f64>,
    pub(crate) upper: Vec<f64>,
    pub(crate) guess: Vec<f64>,
}

/// The multi-stage NLP under construction: blocks, terms, and where each term applies.
pub struct Transcription {
    pub(crate) layout: Layout,
    pub(crate) values: Vec<BlockValues>,
    pub(crate) terms: Vec<Term>,
    pub(crate) constraints: Vec<Set>,
    pub(crate) costs: Vec<Set>,
}

impl Transcription {
    /// An empty transcription over `knots` knots.
    pub fn new(knots: usize) -> Transcription {
        Transcription {
            layout: Layout::new(knots),
            values: Vec::new(),
            terms: Vec::new(),
            constraints: Vec::new(),
            costs: Vec::new(),
        }
    }
    /// The variable layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }
    /// Adds a block of `size` variables per knot, unbounded, starting at 0.
    pub fn add_block(&mut self, name: &str, size: usize) -> Block {
        let b = self.layout.add_block(name, size);
        let len = size * self.layout.knots();
        self.values.push(BlockValues {
            lower: vec![f64::NEG_INFINITY; len],
            upper: vec![f64::INFINITY; len],
            guess: vec![0.0; len],
        });
        b
    }
    /// Registers a term.
    pub fn add_term(&mut self, term: Term) -> TermId {
        self.terms.push(term);
        TermId(self.terms.len() - 1)
    }
    /// The term registered as `id`.
    pub fn term(&self, id: TermId) -> &Term {
        &self.terms[id.0]
    }
    /// A set of `term` at the base knots `knots` with parameters `params(k)`, checked against
    /// the term's span and parameter count.
    pub(crate) fn new_set(
        &self,
        term: TermId,
        knots: &[usize],
        params: impl Fn(usize) -> Vec<f64>,
    ) -> Set {
        let t = &self.terms[term.0];
        let mut set = Set {
            term: term.0,
            knots: knots.to_vec(),
            params: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
            scale: Vec::new(),
        };
        for &k in knots {
            assert!(k + t.span() < self.layout.knots(), "{}: knot {k}", t.name);
            let p = params(k);
            assert_eq!(p.len(), t.n_params, "{}: parameters", t.name);
            set.params.extend(p);
        }
        set
    }

    /// Uses `term` as constraints at the base knots `knots`, with parameters `params(k)` and
    /// bounds `bounds(k) = (lower, upper)` per output.
    pub fn add_constraints(
        &mut self,
        term: TermId,
        knots: &[usize],
        params: impl Fn(usize) -> Vec<f64>,
        bounds: impl Fn(usize) -> (Vec<f64>, Vec<f64>),
    ) {
        let mut set = self.new_set(term, knots, params);
        let t = &self.terms[term.0];
        for &k in knots {
            let (l, u) = bounds(k);
            assert!(
                l.len() == t.n_out && u.len() == t.n_out,
                "{}: bounds",
                t.name
            );
            set.lower.extend(l);
            set.upper.extend(u);
        }
        if !knots.is_empty() {
            self.constraints.push(set);
        }
    }
    /// Adds `Σ_k scale(k) · term(k, params(k))` to the objective; `term` must have one output.
    pub fn add_cost(
        &mut self,
        term: TermId,
        knots: &[usize],
        params: impl Fn(usize) -> Vec<f64>,
        scale: impl Fn(usize) -> f64,
    ) {
        let t = &self.terms[term.0];
        assert_eq!(t.n_out, 1, "{}: a cost has one output", t.name);
        let mut set = self.new_set(term, knots, params);
        set.scale = knots.iter().map(|&k| scale(k)).collect();
        if !knots.is_empty() {
            self.costs.push(set);
        }
    }
    /// Bounds of block `b` at knot `k`.
    pub fn set_bounds(&mut self, b: Block, k: usize, lower: &[f64], upper: &[f64]) {
        let s = self.layout.size(b);
        let v = &mut self.values[b.0];
        v.lower[k * s..(k + 1) * s].copy_from_slice(lower);
        v.upper[k * s..(k + 1) * s].copy_from_slice(upper);
    }
    /// Bounds of one component of block `b` at knot `k`.
    pub fn set_bound(&mut self, b: Block, k: usize, i: usize, lower: f64, upper: f64) {
        let s = self.layout.size(b);
        let v = &mut self.values[b.0];
        v.lower[k * s + i] = lower;
        v.upper[k * s + i] = upper;
    }
    /// The bounds of block `b` at knot `k`.
    pub fn bounds(&self, b: Block, k: usize) -> (&[f64], &[f64]) {
        let s = self.layout.size(b);
        let v = &self.values[b.0];
        (&v.lower[k * s..(k + 1) * s], &v.upper[k * s..(k + 1) * s])
    }
    /// Fixes block `b` at knot `k` to `values` (both bounds; the solver treats it as a
    /// parameter).
    pub fn fix(&mut self, b: Block, k: usize, values: &[f64]) {
        self.set_bounds(b, k, values, values);
        self.set_guess(b, k, values);
    }
    /// Starting values of block `b` at knot `k`.
    pub fn set_guess(&mut self, b: Block, k: usize, values: &[f64]) {
        let s = self.layout.size(b);
        self.values[b.0].guess[k * s..(k + 1) * s].copy_from_slice(values);
    }
    /// The starting values of block `b` at knot `k`.
    pub fn guess(&self, b: Block, k: usize) -> &[f64] {
        let s = self.layout.size(b);
        &self.values[b.0].guess[k * s..(k + 1) * s]
    }
    /// Number of constraint rows.
    pub fn num_constraints(&self) -> usize {
        self.constraints
            .iter()
            .map(|s| s.knots.len() * self.terms[s.term].n_out)
            .sum()
    }

    /// Lays the terms out as one sparse NLP: global indices, patterns and buffers, once.
    pub fn build(self) -> TrajectoryNlp {
        compile_terms(&self.terms);
        let (x_l, x_u, x0) = self.variable_bounds();
        let (mut jac_pattern, mut hess_pattern) = (Vec::new(), Vec::new());
        let (evals, g_l, g_u, m) = self.constraint_sets(&mut jac_pattern, &mut hess_pattern);
        let (cost_evals, grad_pattern) = self.cost_sets(&mut hess_pattern);
        let plans = [TapeKind::Value, TapeKind::Jacobian, TapeKind::Hessian]
            .map(|kind| Plan::new(&self, &evals, &cost_evals, kind));
        let scratch = self.scratch(&evals, &cost_evals);
        let max_out = self.max_outputs();
        let stats = self
            .terms
            .iter()
            .map(|t| TermStats {
                name: t.name.clone(),
                rows: 0,
                instances: 0,
            })
            .collect();
        let mut nlp = TrajectoryNlp {
            m,
            n: x0.len(),
            x_l,
            x_u,
            g_l,
            g_u,
            x0,
            jac_pattern,
            hess_pattern,
            grad_pattern,
            evals,
            cost_evals,
            plans,
            scratch: [scratch.clone(), scratch],
            out: vec![0.0; max_out],
            eval_time: 0.0,
            stats,
            tr: self,
        };
        for e in &nlp.evals {
            let set = &nlp.tr.constraints[e.set];
            let s = &mut nlp.stats[e.term];
            s.instances += set.knots.len();
            s.rows += set.knots.len() * nlp.tr.terms[e.term].n_out;
        }
        for e in &nlp.cost_evals {
            nlp.stats[e.term].instances += nlp.tr.costs[e.set].knots.len();
        }
        nlp
    }

    /// The variables' bounds and starting point, knot by knot; a start outside fixed or
    /// finite bounds is moved into them.
    pub(crate) fn variable_bounds(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = self.layout.num_variables();
        let mut x_l = vec![0.0; n];
        let mut x_u = vec![0.0; n];
        let mut x0 = vec![0.0; n];
        for b in self.layout.blocks() {
            let s = self.layout.size(b);
            let v = &self.values[b.0];
            for k in 0..self.layout.knots() {
                let r = self.layout.range(k, b);
                x_l[r.clone()].copy_from_slice(&v.lower[k * s..(k + 1) * s]);
                x_u[r.clone()].copy_from_slice(&v.upper[k * s..(k + 1) * s]);
                x0[r].copy_from_slice(&v.guess[k * s..(k + 1) * s]);
            }
        }
        for i in 0..n {
            x0[i] = x0[i].clamp(x_l[i].min(x_u[i]), x_u[i].max(x_l[i]));
        }
        (x_l, x_u, x0)
    }

    /// The variables each instance of `set` reads, instance after instance.
    pub(crate) fn indices(&self, set: &Set) -> Vec<usize> {
        let t = &self.terms[set.term];
        let mut idx = Vec::with_capacity(set.knots.len() * t.n_in);
        for &k in &set.knots {
            for &(off, b) in &t.inputs {
                idx.extend(self.layout.range(k + off, b));
            }
        }
        idx
    }

    /// The constraint sets' evaluations, their rows' bounds and the number of rows; their
    /// Jacobian and Hessian entries appended to the patterns.
    pub(crate) fn constraint_sets(
        &self,
        jac_pattern: &mut Vec<(usize, usize)>,
        hess_pattern: &mut Vec<(usize, usize)>,
    ) -> (Vec<SetEval>, Vec<f64>, Vec<f64>, usize) {
        let (mut g_l, mut g_u) = (Vec::new(), Vec::new());
        let mut evals = Vec::new();
        let mut row = 0;
        for (si, set) in self.constraints.iter().enumerate() {
            let t = &self.terms[set.term];
            let idx = self.indices(set);
            let (jac0, hess0) = (jac_pattern.len(), hess_pattern.len());
            for (i, _) in set.knots.iter().enumerate() {
                let local = &idx[i * t.n_in..(i + 1) * t.n_in];
                for &(r, c) in &t.jacobian().pattern {
                    jac_pattern.push((row + i * t.n_out + r, local[c]));
                }
                for &(r, c) in &t.hessian().pattern {
                    let (a, b) = (local[r], local[c]);
                    hess_pattern.push((a.max(b), a.min(b)));
                }
            }
            g_l.extend(&set.lower);
            g_u.extend(&set.upper);
            evals.push(SetEval {
                set: si,
                term: set.term,
                idx,
                row0: row,
                jac0,
                hess0,
            });
            row += set.knots.len() * t.n_out;
        }
        (evals, g_l, g_u, row)
    }

    /// The cost sets' evaluations and the gradient's pattern; their Hessian entries appended.
    pub(crate) fn cost_sets(
        &self,
        hess_pattern: &mut Vec<(usize, usize)>,
    ) -> (Vec<SetEval>, Vec<usize>) {
        let mut cost_evals = Vec::new();
        let mut grad_pattern = Vec::new();
        for (si, set) in self.costs.iter().enumerate() {
            let t = &self.terms[set.term];
            let idx = self.indices(set);
            let (jac0, hess0) = (grad_pattern.len(), hess_pattern.len());
            for (i, _) in set.knots.iter().enumerate() {
                let local = &idx[i * t.n_in..(i + 1) * t.n_in];
                for &(_, c) in &t.jacobian().pattern {
                    grad_pattern.push(local[c]);
                }
                for &(r, c) in &t.hessian().pattern {
                    let (a, b) = (local[r], local[c]);
                    hess_pattern.push((a.max(b), a.min(b)));
                }
            }
            cost_evals.push(SetEval {
                set: si,
                term: set.term,
                idx,
                row0: 0,
                jac0,
                hess0,
            });
        }
        (cost_evals, grad_pattern)
    }

    /// One evaluation thread's workspaces, sized for the largest set.
    pub(crate) fn scratch(&self, evals: &[SetEval], cost_evals: &[SetEval]) -> Scratch {
        let max_in = evals
            .iter()
            .chain(cost_evals)
            .map(|e| e.idx.len())
            .max()
            .unwrap_or(0);
        let max_p = self
            .constraints
            .iter()
            .chain(&self.costs)
            .map(|s| {
                let t = &self.terms[s.term];
                s.knots.len() * (t.n_params + t.n_out)
            })
            .max()
            .unwrap_or(0);
        let workspaces = self
            .terms
            .iter()
            .map(|t| {
                (
                    t.value().workspace(),
                    t.jacobian().tape.workspace(),
                    t.hessian().tape.workspace(),
                )
            })
            .collect();
        Scratch {
            workspaces,
            xs: vec![0.0; max_in],
            ps: vec![0.0; max_p],
        }
    }

    /// The most outputs (values, Jacobian or Hessian entries) of one set's evaluation.
    pub(crate) fn max_outputs(&self) -> usize {
        self.constraints
            .iter()
            .chain(&self.costs)
            .map(|s| {
                let t = &self.terms[s.term];
                s.knots.len()
                    * t.value()
                        .n_outputs()
                        .max(t.hessian().pattern.len())
                        .max(t.jacobian().pattern.len())
            })
            .max()
            .unwrap_or(0)
    }
}
