//! [`Function`]: a traced function and the tapes compiled from it.

use crate::derivative::{gradient, tangent};
use crate::graph::{apply_unary, BinOp, Graph, Node, NodeId, UnOp};
use crate::tape::Tape;
use crate::var::{tracing, Var};

/// A function `F: Rⁿ x Rᵖ -> Rᵐ` recorded as an expression graph: `n` differentiated inputs
/// `x`, `p` parameters (time steps, weights, disturbance forces: inputs that are not
/// differentiated).
///
/// ```
/// use sturdy_ad::Function;
/// use sturdy_spatial::Real;
/// // F(x, p) = (p0 sin x0 · x1, x1²)
/// let f = Function::trace(2, 1, |x, p| vec![p[0] * x[0].sin() * x[1], x[1] * x[1]]);
/// let (tape, jac) = (f.tape(), f.jacobian());
/// let (mut ws, mut wj) = (tape.workspace(), jac.tape.workspace());
/// let mut y = [0.0; 2];
/// tape.eval(&mut ws, &[0.5, 2.0], &[3.0], &mut y);
/// assert!((y[0] - 3.0 * 0.5f64.sin() * 2.0).abs() < 1e-15 && y[1] == 4.0);
/// // Pattern (row, col): dF0/dx0, dF0/dx1, dF1/dx1; dF1/dx0 is structurally zero.
/// assert_eq!(jac.pattern, vec![(0, 0), (0, 1), (1, 1)]);
/// let mut j = [0.0; 3];
/// jac.tape.eval(&mut wj, &[0.5, 2.0], &[3.0], &mut j);
/// assert!((j[0] - 3.0 * 0.5f64.cos() * 2.0).abs() < 1e-15 && j[2] == 4.0);
/// ```
#[derive(Clone, Debug)]
pub struct Function {
    graph: Graph,
    n_in: usize,
    n_param: usize,
    outputs: Vec<NodeId>,
}

/// A compiled sparse derivative: the values of the entries at `pattern` (row, column), in that
/// order, from `tape`. Entries not in the pattern are identically zero.
#[derive(Clone, Debug)]
pub struct SparseTape {
    /// Number of rows.
    pub nrows: usize,
    /// Number of columns.
    pub ncols: usize,
    /// The structurally non-zero entries, sorted by row then column.
    pub pattern: Vec<(usize, usize)>,
    /// Evaluates the entries' values.
    pub tape: Tape,
}

impl Function {
    /// Records `f` with `n_in` inputs and `n_param` parameters. `f` receives traced scalars and
    /// can be any code generic over [`sturdy_spatial::Real`]; it must not branch on values (the
    /// trait offers no comparisons, so generic code cannot).
    pub fn trace(
        n_in: usize,
        n_param: usize,
        f: impl FnOnce(&[Var], &[Var]) -> Vec<Var>,
    ) -> Function {
        let mut graph = Graph::new();
        let x: Vec<Var> = (0..n_in).map(|i| Var(graph.input(i as u32))).collect();
        let p: Vec<Var> = (0..n_param).map(|i| Var(graph.param(i as u32))).collect();
        let (graph, y) = tracing(graph, || f(&x, &p));
        Function {
            graph,
            n_in,
            n_param,
            outputs: y.iter().map(|v| v.0).collect(),
        }
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_in
    }
    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.n_param
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }
    /// The recorded expression graph.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }
    /// The output nodes.
    pub fn outputs(&self) -> &[NodeId] {
        &self.outputs
    }
    /// Nodes in the recorded graph (all of them, reachable or not).
    pub fn graph_nodes(&self) -> usize {
        self.graph.len()
    }

    /// The value tape `F(x, p)`.
    pub fn tape(&self) -> Tape {
        Tape::compile(&self.graph, &self.outputs, self.n_in, self.n_param)
    }

    /// The sparse Jacobian `∂F/∂x` (parameters `p`). Its pattern is exact up to simplification:
    /// an entry whose expression simplifies to 0 is not in it.
    pub fn jacobian(&self) -> SparseTape {
        let (pattern, tape) = jacobian_of(
            &self.graph,
            &self.outputs,
            self.n_in,
            self.n_param,
            |_, _| true,
            |r| r,
        );
        SparseTape {
            nrows: self.outputs.len(),
            ncols: self.n_in,
            pattern,
            tape,
        }
    }

    /// The gradient of a scalar function (one output) as a sparse row.
    pub fn gradient(&self) -> SparseTape {
        assert_eq!(
            self.outputs.len(),
            1,
            "gradient of a function with {} outputs",
            self.outputs.len()
        );
        self.jacobian()
    }

    /// The lower triangle (row >= column) of the Hessian of the Lagrangian `Σᵢ wᵢ Fᵢ(x, p)`,
    /// with the weights `w` (constraint multipliers, objective factor) appended to the
    /// parameters: the tape takes `p' = [p, w]`. Computed by reverse mode for the gradient, then
    /// forward or reverse mode over it, whichever gives the shorter tape.
    pub fn lagrangian_hessian(&self) -> SparseTape {
        let mut g = self.graph.clone();
        g.reserve(2 * self.graph.len());
        let mut lagrangian = g.constant(0.0);
        for (i, &y) in self.outputs.iter().enumerate() {
            let w = g.param((self.n_param + i) as u32);
            let t = g.mul(w, y);
            lagrangian = g.add(lagrangian, t);
        }
        let grad = gradient(&mut g, lagrangian);
        // The Hessian is the Jacobian of the gradient (forward or reverse over reverse, whichever
        // gives the shorter tape); keep the lower triangle.
        let rows: Vec<usize> = grad.iter().map(|&(i, _)| i as usize).collect();
        let nodes: Vec<NodeId> = grad.iter().map(|&(_, d)| d).collect();
        let n_param = self.n_param + self.outputs.len();
        let (pattern, tape) = jacobian_of(
            &g,
            &nodes,
            self.n_in,
            n_param,
            |r, c| c <= rows[r],
            |r| rows[r],
        );
        SparseTape {
            nrows: self.n_in,
            ncols: self.n_in,
            pattern,
            tape,
        }
    }
}

/// The sparse Jacobian of `outputs`, keeping the entries `(r, c)` with `keep(r, c)` and naming
/// row `r` as `row_name(r)`: built both by symbolic reverse mode (one sweep per output) and by
/// forward mode (one per input), and the shorter tape kept.
fn jacobian_of(
    graph: &Graph,
    outputs: &[NodeId],
    n_in: usize,
    n_param: usize,
    keep: impl Fn(usize, usize) -> bool,
    row_name: impl Fn(usize) -> usize,
) -> (Vec<(usize, usize)>, Tape) {
    let build = |entries: Vec<((usize, usize), NodeId)>, g: &Graph| {
        let mut entries: Vec<((usize, usize), NodeId)> = entries
            .into_iter()
            .filter(|&((r, c), _)| keep(r, c))
            .map(|((r, c), d)| ((row_name(r), c), d))
            .collect();
        // Distinct (row, column) keys: an unstable sort gives the same order.
        entries.sort_unstable_by_key(|&(rc, _)| rc);
        let (pattern, nodes): (Vec<_>, Vec<_>) = entries.into_iter().unzip();
        let (pattern, nodes) = drop_identically_zero(g, pattern, nodes, n_in, n_param);
        let tape = Tape::compile(g, &nodes, n_in, n_param);
        (pattern, tape)
    };
    // Derivative graphs grow to several times the function's (up to about eight for a
    // Hessian's second derivatives).
    let grown = 4 * graph.len();
    let mut gr = graph.clone();
    gr.reserve(grown);
    let mut rev = Vec::new();
    for (r, &y) in outputs.iter().enumerate() {
        for (c, d) in gradient(&mut gr, y) {
            rev.push(((r, c as usize), d));
        }
    }
    let reverse = build(rev, &gr);
    let mut gf = graph.clone();
    gf.reserve(grown);
    let mut fwd = Vec::new();
    for c in 0..n_in {
        for (r, d) in tangent(&mut gf, outputs, c as u32) {
            fwd.push(((r, c), d));
        }
    }
    let forward = build(fwd, &gf);
    log_choice(forward.1.len(), reverse.1.len());
    if forward.1.len() < reverse.1.len() {
        forward
    } else {
        reverse
    }
}

fn log_choice(forward: usize, reverse: usize) {
    log::trace!(
        "sturdy-ad: derivative tape {forward} ops by forward mode, {reverse} by reverse mode"
    );
}

/// Removes the entries that are identically zero although simplification did not reduce them to
/// the constant 0 (sums like `a·b·c − c·(a·b)` reached along different paths, or rotation
/// identities such as `RᵀR = 1`): probabilistic identity testing. An entry whose expression is
/// analytic in the inputs (no `abs`/`sign` below it) and vanishes at five random points is zero
/// everywhere with probability 1 (the zero set of a non-zero analytic function has measure
/// zero). "Vanishes" allows for rounding: |value| <= 1e-14 · bound (about 45 units of rounding),
/// where the bound is the value computed with every sum replaced by the sum of magnitudes (a
/// running error bound), at five random points in [-2, 2]. Kept are: entries with `abs` or
/// `sign` below them (piecewise, so they may vanish on a whole region), with `tanh` or `exp`
/// (their f64 values saturate, `1 - tanh²(x)` rounds to exactly 0 for |x| > 19), entries that
/// are not finite at a test point, and identically zero entries whose rounding noise exceeds
/// the threshold (harmless: a zero in the pattern).
fn drop_identically_zero(
    g: &Graph,
    pattern: Vec<(usize, usize)>,
    nodes: Vec<NodeId>,
    n_in: usize,
    n_param: usize,
) -> (Vec<(usize, usize)>, Vec<NodeId>) {
    let Some(&last) = nodes.iter().max() else {
        return (pattern, nodes);
    };
    let n = last as usize + 1;
    let mut kept = vec![false; n];
    for id in 0..n {
        kept[id] = match g.node(id as NodeId) {
            Node::Un(UnOp::Abs | UnOp::Sign | UnOp::Tanh | UnOp::Exp, _) => true,
            Node::Un(_, a) | Node::Powi(a, _) => kept[a as usize],
            Node::Bin(_, a, b) => kept[a as usize] || kept[b as usize],
            _ => false,
        };
    }
    let mut zero_everywhere = vec![true; nodes.len()];
    let mut state = 0x5EED_u64;
    let mut uniform = move || {
        // SplitMix64, in [-1, 1).
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        2.0 * (((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    };
    // The five test points, drawn in the order of one point after the other, then evaluated
    // together: one pass over the graph, five lanes per node.
    const POINTS: usize = 5;
    let mut xs = vec![[0.0f64; POINTS]; n_in];
    let mut ps = vec![[0.0f64; POINTS]; n_param];
    for t in 0..POINTS {
        for x in xs.iter_mut() {
            x[t] = 2.0 * uniform();
        }
        for p in ps.iter_mut() {
            p[t] = uniform();
        }
    }
    #[inline(always)]
    fn lanes(f: impl Fn(usize) -> (f64, f64)) -> ([f64; POINTS], [f64; POINTS]) {
        let (mut v, mut b) = ([0.0; POINTS], [0.0; POINTS]);
        for t in 0..POINTS {
            (v[t], b[t]) = f(t);
        }
        (v, b)
    }
    let (mut val, mut bound) = (vec![[0.0f64; POINTS]; n], vec![[0.0f64; POINTS]; n]);
    for id in 0..n {
        let (v, b) = match g.node(id as NodeId) {
            Node::Input(i) => lanes(|t| (xs[i as usize][t], xs[i as usize][t].abs())),
            Node::Param(i) => lanes(|t| (ps[i as usize][t], ps[i as usize][t].abs())),
            Node::Const(bits) => {
                let c = f64::from_bits(bits);
                ([c; POINTS], [c.abs(); POINTS])
            }
            Node::Bin(op, a, c) => {
                let (va, vc, ba, bc) = (
                    val[a as usize],
                    val[c as usize],
                    bound[a as usize],
                    bound[c as usize],
                );
                match op {
                    BinOp::Add => lanes(|t| (va[t] + vc[t], ba[t] + bc[t])),
                    BinOp::Sub => lanes(|t| (va[t] - vc[t], ba[t] + bc[t])),
                    BinOp::Mul => lanes(|t| (va[t] * vc[t], ba[t] * bc[t])),
                    BinOp::Div => lanes(|t| (va[t] / vc[t], ba[t] / vc[t].abs())),
                    BinOp::Atan2 => lanes(|t| {
                        let v = va[t].atan2(vc[t]);
                        (v, v.abs())
                    }),
                }
            }
            Node::Un(UnOp::Neg, a) => {
                let (va, ba) = (val[a as usize], bound[a as usize]);
                lanes(|t| (-va[t], ba[t]))
            }
            Node::Un(op, a) => {
                let va = val[a as usize];
                lanes(|t| {
                    let v = apply_unary(op, va[t]);
                    (v, v.abs())
                })
            }
            Node::Powi(a, k) => {
                let va = val[a as usize];
                lanes(|t| {
                    let v = va[t].powi(k);
                    (v, v.abs())
                })
            }
        };
        val[id] = v;
        bound[id] = b;
    }
    for (z, &node) in zero_everywhere.iter_mut().zip(&nodes) {
        for t in 0..POINTS {
            let (v, b) = (val[node as usize][t], bound[node as usize][t]);
            // Zero up to rounding relative to the bound, and small in absolute terms too: in
            // deep graphs with divisions (ABA's articulated inertias) the bound can exceed the
            // values by many orders of magnitude, and a real entry of size 1 must not pass for
            // rounding noise.
            *z &= v.is_finite() && b.is_finite() && v.abs() <= 1e-14 * b && v.abs() <= 1e-9;
        }
    }
    pattern
        .into_iter()
        .zip(nodes)
        .zip(zero_everywhere)
        .filter(|((_, n), z)| !*z || kept[*n as usize])
        .map(|(e, _)| e)
        .unzip()
}
