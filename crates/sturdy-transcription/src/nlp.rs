//! The builder ([`Transcription`]) and the assembled problem ([`TrajectoryNlp`]).

use crate::layout::{Block, Layout};
use crate::term::{compile_terms, Term, TermId};
use std::time::Instant;
use sturdy_ad::Workspace;
use sturdy_nlp::{EvalError, Problem};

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
struct BlockValues {
    lower: Vec<f64>,
    upper: Vec<f64>,
    guess: Vec<f64>,
}

/// The multi-stage NLP under construction: blocks, terms, and where each term applies.
pub struct Transcription {
    layout: Layout,
    values: Vec<BlockValues>,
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
    fn new_set(&self, term: TermId, knots: &[usize], params: impl Fn(usize) -> Vec<f64>) -> Set {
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
    fn variable_bounds(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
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
    fn indices(&self, set: &Set) -> Vec<usize> {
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
    fn constraint_sets(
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
    fn cost_sets(&self, hess_pattern: &mut Vec<(usize, usize)>) -> (Vec<SetEval>, Vec<usize>) {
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
    fn scratch(&self, evals: &[SetEval], cost_evals: &[SetEval]) -> Scratch {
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
    fn max_outputs(&self) -> usize {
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
    set: usize,
    term: usize,
    /// Global variable index of each local input, instance after instance.
    pub(crate) idx: Vec<usize>,
    row0: usize,
    /// First entry in the Jacobian (or gradient) and Hessian value arrays.
    jac0: usize,
    hess0: usize,
}

/// The transcribed NLP: a [`sturdy_nlp::Problem`] evaluating every term at every knot where it
/// applies, from tapes, without allocation.
pub struct TrajectoryNlp {
    tr: Transcription,
    n: usize,
    m: usize,
    x_l: Vec<f64>,
    x_u: Vec<f64>,
    g_l: Vec<f64>,
    g_u: Vec<f64>,
    x0: Vec<f64>,
    jac_pattern: Vec<(usize, usize)>,
    hess_pattern: Vec<(usize, usize)>,
    /// Global variable of each gradient entry of the cost sets.
    grad_pattern: Vec<usize>,
    pub(crate) evals: Vec<SetEval>,
    pub(crate) cost_evals: Vec<SetEval>,
    /// The constraint values', the Jacobian's and the Hessian's evaluations, each split in two.
    plans: [Plan; 3],
    /// Scratch of the two halves (the first also the objective's and the gradient's).
    scratch: [Scratch; 2],
    out: Vec<f64>,
    eval_time: f64,
    stats: Vec<TermStats>,
}

fn finite(v: &[f64], what: &str) -> Result<(), EvalError> {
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
    fn run_plan(&mut self, kind: TapeKind, x: &[f64], weights: Weights, out: &mut [f64]) {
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
    fn gather_cost(&mut self, e: usize, x: &[f64]) -> (usize, usize) {
        let (ev, set) = (&self.cost_evals[e], &self.tr.costs[e]);
        for (dst, &i) in self.scratch[0].xs.iter_mut().zip(&ev.idx) {
            *dst = x[i];
        }
        (ev.idx.len(), set.knots.len())
    }
}

/// Which of a term's tapes an evaluation runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum TapeKind {
    Value = 0,
    Jacobian = 1,
    Hessian = 2,
}

/// What weighs the Hessian's terms: the objective factor σ and the constraint multipliers.
#[derive(Clone, Copy)]
struct Weights<'a> {
    sigma: f64,
    lambda: &'a [f64],
}

impl Weights<'_> {
    const NONE: Weights<'static> = Weights {
        sigma: 0.0,
        lambda: &[],
    };
}

/// Knots `knots` of one set (a constraint set, or a cost set for the Hessian), whose outputs
/// start at `out` in the evaluation's output.
#[derive(Clone, Debug)]
struct Segment {
    constraint: bool,
    e: usize,
    knots: std::ops::Range<usize>,
    out: usize,
}

/// One evaluation's sets in output order (`whole`), and the same split into two halves of
/// about equal work (none when the sets' outputs are not contiguous). Each knot's evaluation
/// is independent of the others, so the output does not depend on the split. Small problems,
/// or a single core, run `whole` on one thread.
struct Plan {
    whole: Vec<Segment>,
    halves: Option<Halves>,
    /// Whether the halves run, on two threads.
    parallel: bool,
}

/// Two halves of about equal work (by the tapes' lengths plus a knot's overhead), the set at
/// the middle split between its knots: `first` writes the output before `split`, `second`
/// the rest.
struct Halves {
    first: Vec<Segment>,
    second: Vec<Segment>,
    split: usize,
}

/// Below this much work, in tape instructions (each knot's [`KNOT_OVERHEAD`] included), an
/// evaluation stays on one thread (a fork costs some microseconds; an instruction about a
/// nanosecond).
const MIN_PARALLEL_INSTRUCTIONS: usize = 50_000;

/// A knot's evaluation beyond its tape, in tape instructions: gathering its inputs and
/// parameters and scattering its outputs took about 0.1 µs a knot on the walking task (a
/// knot of a two-instruction Jacobian tape took 0.097 µs, of a 50-instruction one 0.12-0.23
/// µs, of the 1941-instruction dynamics tape 1.09 µs). Split by instructions alone, the
/// halves put the many small contact tapes in the second half, which took 2.2-3.5 times the
/// first (walk and stand, run one after the other on one thread); with this, the first half
/// takes 1.0-1.4 times the second (the pool's half starts a little later).
const KNOT_OVERHEAD: usize = 300;

impl Plan {
    fn new(tr: &Transcription, evals: &[SetEval], cost_evals: &[SetEval], kind: TapeKind) -> Plan {
        // (segment of all the set's knots, per-knot output width, per-knot instructions)
        let mut sets: Vec<(Segment, usize, usize)> = Vec::new();
        let constraint_sets = evals.iter().enumerate().map(|(e, ev)| (true, e, ev));
        let cost_sets = cost_evals.iter().enumerate().map(|(e, ev)| (false, e, ev));
        let all: Vec<_> = match kind {
            TapeKind::Hessian => constraint_sets.chain(cost_sets).collect(),
            _ => constraint_sets.collect(),
        };
        for (constraint, e, ev) in all {
            let set = if constraint {
                &tr.constraints[ev.set]
            } else {
                &tr.costs[ev.set]
            };
            let term = &tr.terms[ev.term];
            let (out, width, cost) = match kind {
                TapeKind::Value => (ev.row0, term.n_out, term.value().len()),
                TapeKind::Jacobian => (
                    ev.jac0,
                    term.jacobian().pattern.len(),
                    term.jacobian().tape.len(),
                ),
                TapeKind::Hessian => (
                    ev.hess0,
                    term.hessian().pattern.len(),
                    term.hessian().tape.len(),
                ),
            };
            let knots = 0..set.knots.len();
            sets.push((
                Segment {
                    constraint,
                    e,
                    knots,
                    out,
                },
                width,
                cost + KNOT_OVERHEAD,
            ));
        }
        sets.sort_by_key(|(seg, _, _)| seg.out);
        let total: usize = sets.iter().map(|(s, _, c)| s.knots.len() * c).sum();
        let whole: Vec<Segment> = sets.iter().map(|s| s.0.clone()).collect();
        // The halves must write disjoint, contiguous parts of the output.
        let contiguous = sets
            .windows(2)
            .all(|w| w[0].0.out + w[0].0.knots.len() * w[0].1 <= w[1].0.out);
        if !contiguous {
            return Plan {
                whole,
                halves: None,
                parallel: false,
            };
        }
        let (mut first, mut second) = (Vec::new(), Vec::new());
        let (mut done, mut split) = (
            0,
            sets.last().map_or(0, |(s, w, _)| s.out + s.knots.len() * w),
        );
        for (seg, width, cost) in sets {
            let work = seg.knots.len() * cost;
            if !second.is_empty() || done >= total / 2 {
                if second.is_empty() {
                    split = seg.out;
                }
                second.push(seg);
            } else if done + work <= total / 2 {
                first.push(seg);
            } else {
                // The middle set: its first knots here, the rest in the second half.
                let k = (total / 2 - done).div_ceil(cost).min(seg.knots.len());
                let (a, b) = (seg.knots.start..k, k..seg.knots.end);
                split = seg.out + k * width;
                if !a.is_empty() {
                    first.push(Segment {
                        knots: a,
                        ..seg.clone()
                    });
                }
                second.push(Segment {
                    knots: b,
                    out: split,
                    ..seg
                });
            }
            done += work;
        }
        Plan {
            whole,
            halves: Some(Halves {
                first,
                second,
                split,
            }),
            parallel: sturdy_parallel::available() && total >= MIN_PARALLEL_INSTRUCTIONS,
        }
    }
}

/// One half's scratch: tape workspaces per term, gathered inputs and parameters.
#[derive(Clone)]
struct Scratch {
    workspaces: Vec<(Workspace, Workspace, Workspace)>,
    xs: Vec<f64>,
    ps: Vec<f64>,
}

/// What the halves of a plan share (read only).
struct EvalContext<'a> {
    tr: &'a Transcription,
    evals: &'a [SetEval],
    cost_evals: &'a [SetEval],
    x: &'a [f64],
    weights: Weights<'a>,
    kind: TapeKind,
}

impl EvalContext<'_> {
    /// Evaluates `segments` into `out`, which starts at `offset` of the evaluation's output.
    fn run(&self, segments: &[Segment], scratch: &mut Scratch, out: &mut [f64], offset: usize) {
        for seg in segments {
            self.segment(seg, scratch, out, offset);
        }
    }

    fn segment(&self, seg: &Segment, scratch: &mut Scratch, out: &mut [f64], offset: usize) {
        let ev = if seg.constraint {
            &self.evals[seg.e]
        } else {
            &self.cost_evals[seg.e]
        };
        let set = if seg.constraint {
            &self.tr.constraints[ev.set]
        } else {
            &self.tr.costs[ev.set]
        };
        let term = &self.tr.terms[ev.term];
        let (k0, k1) = (seg.knots.start, seg.knots.end);
        let (ni, np, no) = (term.n_in, term.n_params, term.n_out);
        let idx = &ev.idx[k0 * ni..k1 * ni];
        for (dst, &i) in scratch.xs.iter_mut().zip(idx) {
            *dst = self.x[i];
        }
        let xs = &scratch.xs[..idx.len()];
        let params = &set.params[k0 * np..k1 * np];
        let ws = &mut scratch.workspaces[ev.term];
        let start = seg.out - offset;
        let count = k1 - k0;
        match self.kind {
            TapeKind::Value => {
                term.value()
                    .eval_many(&mut ws.0, xs, params, &mut out[start..start + count * no]);
            }
            TapeKind::Jacobian => {
                let nnz = count * term.jacobian().pattern.len();
                term.jacobian()
                    .tape
                    .eval_many(&mut ws.1, xs, params, &mut out[start..start + nnz]);
            }
            TapeKind::Hessian => {
                let stride = np + no;
                for (i, k) in (k0..k1).enumerate() {
                    let p = &mut scratch.ps[i * stride..(i + 1) * stride];
                    p[..np].copy_from_slice(&set.params[k * np..(k + 1) * np]);
                    if seg.constraint {
                        let r = ev.row0 + k * no;
                        p[np..].copy_from_slice(&self.weights.lambda[r..r + no]);
                    } else {
                        p[np] = self.weights.sigma * set.scale[k];
                    }
                }
                let nnz = count * term.hessian().pattern.len();
                term.hessian().tape.eval_many(
                    &mut ws.2,
                    xs,
                    &scratch.ps[..count * stride],
                    &mut out[start..start + nnz],
                );
            }
        }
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
