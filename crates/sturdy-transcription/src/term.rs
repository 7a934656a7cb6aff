//! Terms: functions of variable blocks at a few knots, traced once and compiled.

use crate::layout::{Block, Layout};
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
    pub(crate) value: Tape,
    pub(crate) jacobian: SparseTape,
    pub(crate) hessian: SparseTape,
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
        // The Hessian's tape (second derivatives) costs most: it is built beside the others.
        let (mut value_and_jacobian, mut hessian) = (None, None);
        sturdy_nlp::parallel::both(
            sturdy_nlp::parallel::available(),
            || hessian = Some(fun.lagrangian_hessian()),
            || value_and_jacobian = Some((fun.tape(), fun.jacobian())),
        );
        let (value, jacobian) = value_and_jacobian.expect("both closures ran");
        Term {
            name: name.to_string(),
            inputs: inputs.to_vec(),
            n_in,
            n_params,
            n_out: fun.n_outputs(),
            value,
            jacobian,
            hessian: hessian.expect("both closures ran"),
            function: fun,
        }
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
        self.jacobian.pattern.len()
    }
    /// Largest knot offset among its inputs (a defect between k and k+1 has 1).
    pub fn span(&self) -> usize {
        self.inputs.iter().map(|&(o, _)| o).max().unwrap_or(0)
    }
}
