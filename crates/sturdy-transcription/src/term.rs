//! Terms: functions of variable blocks at a few knots, traced once and compiled.

use crate::layout::{Block, Layout};
use crate::plan::TapeKind;
use rayon::prelude::*;
use std::sync::OnceLock;
use sturdy_ad::{Function, SparseTape, Tape, Var};

/// A term registered with a [`crate::Transcription`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TermId(pub(crate) usize);

/// A vector function `F(blocks, p)` of variable blocks at knots `k + offset` (for the base
/// knot `k` of each place it is used) and of parameters `p` (a time step, a target, ...),
/// compiled to three tapes: value, sparse Jacobian, lower triangle of `Σ wᵢ ∇²Fᵢ`.
pub struct Term {
    pub(crate) name: String,
    /// (knot offset, block) of each input block, in the order the function receives them.
    pub(crate) inputs: Vec<(usize, Block)>,
    pub(crate) n_in: usize,
    pub(crate) n_params: usize,
    pub(crate) n_out: usize,
    /// The tapes, compiled when first needed: [`compile_terms`] compiles those of all the
    /// terms at once, in parallel.
    value: OnceLock<Tape>,
    jacobian: OnceLock<SparseTape>,
    hessian: OnceLock<SparseTape>,
    /// The traced function (for export).
    pub(crate) function: Function,
}

impl Term {
    /// Traces `f`, which receives the input blocks (one slice per entry of `inputs`) and the
    /// parameters, and returns the term's outputs.
    pub fn trace(
        name: &str,
        layout: &Layout,
        inputs: &[(usize, Block)],
        n_params: usize,
        f: impl FnOnce(&[&[Var]], &[Var]) -> Vec<Var>,
    ) -> Term {
        let sizes: Vec<usize> = inputs.iter().map(|&(_, b)| layout.size(b)).collect();
        let n_in: usize = sizes.iter().sum();
        let fun = Function::trace(n_in, n_params, |x, p| {
            let mut blocks = Vec::with_capacity(sizes.len());
            let mut at = 0;
            for &s in &sizes {
                blocks.push(&x[at..at + s]);
                at += s;
            }
            f(&blocks, p)
        });
        Term {
            name: name.to_string(),
            inputs: inputs.to_vec(),
            n_in,
            n_params,
            n_out: fun.n_outputs(),
            value: OnceLock::new(),
            jacobian: OnceLock::new(),
            hessian: OnceLock::new(),
            function: fun,
        }
    }
    /// The value tape.
    pub(crate) fn value(&self) -> &Tape {
        self.value.get_or_init(|| self.function.tape())
    }
    /// The sparse Jacobian's tape.
    pub(crate) fn jacobian(&self) -> &SparseTape {
        self.jacobian.get_or_init(|| self.function.jacobian())
    }
    /// The tape of the lower triangle of `Σ wᵢ ∇²Fᵢ`.
    pub(crate) fn hessian(&self) -> &SparseTape {
        self.hessian
            .get_or_init(|| self.function.lagrangian_hessian())
    }
    /// The term's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.n_out
    }
    /// Non-zeros of the Jacobian of one instance.
    pub fn jacobian_nnz(&self) -> usize {
        self.jacobian().pattern.len()
    }
    /// Largest knot offset among its inputs (a defect between k and k+1 has 1).
    pub fn span(&self) -> usize {
        self.inputs.iter().map(|&(o, _)| o).max().unwrap_or(0)
    }
}

/// Compiles the tapes of all `terms` not compiled yet, on all of rayon's threads: one job per
/// tape, the Hessians (second derivatives, most of the work) first, the largest graphs first.
/// The tapes do not depend on which thread compiles them.
pub(crate) fn compile_terms(terms: &[Term]) {
    let kinds = [TapeKind::Hessian, TapeKind::Jacobian, TapeKind::Value];
    let mut jobs: Vec<(usize, TapeKind, usize)> = kinds
        .iter()
        .enumerate()
        .flat_map(|(rank, &kind)| (0..terms.len()).map(move |t| (rank, kind, t)))
        .collect();
    jobs.sort_by_key(|&(rank, _, t)| (rank, std::cmp::Reverse(terms[t].function.graph_nodes())));
    jobs.par_iter()
        .with_max_len(1)
        .for_each(|&(_, kind, t)| match kind {
            TapeKind::Hessian => {
                terms[t].hessian();
            }
            TapeKind::Jacobian => {
                terms[t].jacobian();
            }
            TapeKind::Value => {
                terms[t].value();
            }
        });
}
