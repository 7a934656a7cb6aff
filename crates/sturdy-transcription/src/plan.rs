//! The evaluation plans: the constraint, Jacobian and Hessian evaluations as segments in
//! output order, split in two halves of about equal work that run on two threads, and the
//! context that runs a segment (gather the knots' inputs, run the tape, scatter).

use crate::nlp::SetEval;
use crate::transcription::Transcription;
use sturdy_ad::Workspace;

/// Which of a term's tapes an evaluation runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum TapeKind {
    Value = 0,
    Jacobian = 1,
    Hessian = 2,
}

/// What weighs the Hessian's terms: the objective factor σ and the constraint multipliers.
#[derive(Clone, Copy)]
pub(crate) struct Weights<'a> {
    pub(crate) sigma: f64,
    pub(crate) lambda: &'a [f64],
}

impl Weights<'_> {
    pub(crate) const NONE: Weights<'static> = Weights {
        sigma: 0.0,
        lambda: &[],
    };
}

/// Knots `knots` of one set (a constraint set, or a cost set for the Hessian), whose outputs
/// start at `out` in the evaluation's output.
#[derive(Clone, Debug)]
pub(crate) struct Segment {
    pub(crate) constraint: bool,
    pub(crate) e: usize,
    pub(crate) knots: std::ops::Range<usize>,
    pub(crate) out: usize,
}

/// One evaluation's sets in output order (`whole`), and the same split into two halves of
/// about equal work (none when the sets' outputs are not contiguous). Each knot's evaluation
/// is independent of the others, so the output does not depend on the split. Small problems,
/// or a single core, run `whole` on one thread.
pub(crate) struct Plan {
    pub(crate) whole: Vec<Segment>,
    pub(crate) halves: Option<Halves>,
    /// Whether the halves run, on two threads.
    pub(crate) parallel: bool,
}

/// Two halves of about equal work (by the tapes' lengths plus a knot's overhead), the set at
/// the middle split between its knots: `first` writes the output before `split`, `second`
/// the rest.
pub(crate) struct Halves {
    pub(crate) first: Vec<Segment>,
    pub(crate) second: Vec<Segment>,
    pub(crate) split: usize,
}

/// Below this much work, in tape instructions (each knot's [`KNOT_OVERHEAD`] included), an
/// evaluation stays on one thread (a fork costs some microseconds; an instruction about a
/// nanosecond).
pub(crate) const MIN_PARALLEL_INSTRUCTIONS: usize = 50_000;

/// A knot's evaluation beyond its tape, in tape instructions: gathering its inputs and
/// parameters and scattering its outputs took about 0.1 µs a knot on the walking task (a
/// knot of a two-instruction Jacobian tape took 0.097 µs, of a 50-instruction one 0.12-0.23
/// µs, of the 1941-instruction dynamics tape 1.09 µs). Split by instructions alone, the
/// halves put the many small contact tapes in the second half, which took 2.2-3.5 times the
/// first (walk and stand, run one after the other on one thread); with this, the first half
/// takes 1.0-1.4 times the second (the pool's half starts a little later).
pub(crate) const KNOT_OVERHEAD: usize = 300;

impl Plan {
    pub(crate) fn new(
        tr: &Transcription,
        evals: &[SetEval],
        cost_evals: &[SetEval],
        kind: TapeKind,
    ) -> Plan {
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
pub(crate) struct Scratch {
    pub(crate) workspaces: Vec<(Workspace, Workspace, Workspace)>,
    pub(crate) xs: Vec<f64>,
    pub(crate) ps: Vec<f64>,
}

/// What the halves of a plan share (read only).
pub(crate) struct EvalContext<'a> {
    pub(crate) tr: &'a Transcription,
    pub(crate) evals: &'a [SetEval],
    pub(crate) cost_evals: &'a [SetEval],
    pub(crate) x: &'a [f64],
    pub(crate) weights: Weights<'a>,
    pub(crate) kind: TapeKind,
}

impl EvalContext<'_> {
    /// Evaluates `segments` into `out`, which starts at `offset` of the evaluation's output.
    pub(crate) fn run(
        &self,
        segments: &[Segment],
        scratch: &mut Scratch,
        out: &mut [f64],
        offset: usize,
    ) {
        for seg in segments {
            self.segment(seg, scratch, out, offset);
        }
    }

    pub(crate) fn segment(
        &self,
        seg: &Segment,
        scratch: &mut Scratch,
        out: &mut [f64],
        offset: usize,
    ) {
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
