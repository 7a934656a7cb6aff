//! Symbolic differentiation on the graph: the local partial derivatives of each operation, and
//! reverse mode (adjoints) and forward mode (tangents) built from them. Derivatives are new
//! nodes of the same graph, simplified and hash-consed like any other.

use crate::graph::{BinOp, Graph, Node, NodeId, UnOp};

/// The partial derivatives `∂y/∂operand` of node `y`, as `(operand, partial)` pairs (one per
/// operand; a node like `x·x` lists `x` twice). Empty for inputs, parameters, constants and
/// `sign` (whose derivative is zero where it exists).
fn partials(g: &mut Graph, y: NodeId) -> [Option<(NodeId, NodeId)>; 2] {
    let one = |g: &mut Graph| g.constant(1.0);
    match g.node(y) {
        Node::Input(_) | Node::Param(_) | Node::Const(_) => [None, None],
        Node::Un(op, a) => {
            let d = match op {
                UnOp::Neg => g.constant(-1.0),
                UnOp::Sin => g.unary(UnOp::Cos, a),
                UnOp::Cos => {
                    let s = g.unary(UnOp::Sin, a);
                    g.neg(s)
                }
                // 1 + tan²
                UnOp::Tan => {
                    let yy = g.mul(y, y);
                    let o = one(g);
                    g.add(o, yy)
                }
                // 1 / (2 √a)
                UnOp::Sqrt => {
                    let two_y = {
                        let two = g.constant(2.0);
                        g.mul(two, y)
                    };
                    let o = one(g);
                    g.div(o, two_y)
                }
                UnOp::Exp => y,
                UnOp::Ln => {
                    let o = one(g);
                    g.div(o, a)
                }
                // 1 − tanh²
                UnOp::Tanh => {
                    let yy = g.mul(y, y);
                    let o = one(g);
                    g.sub(o, yy)
                }
                UnOp::Abs => g.unary(UnOp::Sign, a),
                UnOp::Sign => return [None, None],
            };
            [Some((a, d)), None]
        }
        Node::Bin(op, a, b) => match op {
            BinOp::Add => {
                let o = one(g);
                [Some((a, o)), Some((b, o))]
            }
            BinOp::Sub => {
                let (o, m) = (one(g), g.constant(-1.0));
                [Some((a, o)), Some((b, m))]
            }
            BinOp::Mul => [Some((a, b)), Some((b, a))],
            // ∂(a/b)/∂a = 1/b, ∂(a/b)/∂b = −y/b
            BinOp::Div => {
                let o = one(g);
                let inv = g.div(o, b);
                let t = g.div(y, b);
                let m = g.neg(t);
                [Some((a, inv)), Some((b, m))]
            }
            // ∂atan2(a, b) = (b da − a db) / (a² + b²)
            BinOp::Atan2 => {
                let aa = g.mul(a, a);
                let bb = g.mul(b, b);
                let r = g.add(aa, bb);
                let da = g.div(b, r);
                let t = g.div(a, r);
                let db = g.neg(t);
                [Some((a, da)), Some((b, db))]
            }
        },
        // k a^(k−1)
        Node::Powi(a, k) => {
            let p = g.powi(a, k - 1);
            let kk = g.constant(k as f64);
            let d = g.mul(kk, p);
            [Some((a, d)), None]
        }
    }
}

/// The derivatives of node `output` with respect to every input it depends on (symbolic reverse
/// mode), as `(input index, derivative node)` pairs sorted by input index.
pub(crate) fn gradient(g: &mut Graph, output: NodeId) -> Vec<(u32, NodeId)> {
    let n = output as usize + 1;
    let mut adj: Vec<Option<NodeId>> = vec![None; n];
    adj[output as usize] = Some(g.constant(1.0));
    let mut grad = Vec::new();
    for id in (0..n).rev() {
        let Some(gbar) = adj[id] else { continue };
        if g.constant_value(gbar) == Some(0.0) {
            continue;
        }
        if let Node::Input(i) = g.node(id as NodeId) {
            grad.push((i, gbar));
            continue;
        }
        for (operand, d) in partials(g, id as NodeId).into_iter().flatten() {
            let c = g.mul(gbar, d);
            let t = operand as usize;
            adj[t] = Some(match adj[t] {
                Some(prev) => g.add(prev, c),
                None => c,
            });
        }
    }
    // Each input is one node, so the keys are distinct and any sort gives this order.
    grad.sort_unstable_by_key(|&(i, _)| i);
    grad.retain(|&(_, d)| g.constant_value(d) != Some(0.0));
    grad
}

/// The derivatives of the nodes `outputs` along input `input` (symbolic forward mode), as
/// `(output position, derivative node)` pairs for the outputs that depend on it.
pub(crate) fn tangent(g: &mut Graph, outputs: &[NodeId], input: u32) -> Vec<(usize, NodeId)> {
    let Some(&last) = outputs.iter().max() else {
        return Vec::new();
    };
    let n = last as usize + 1;
    let mut dot: Vec<Option<NodeId>> = vec![None; n];
    for id in 0..n {
        let node = g.node(id as NodeId);
        if node == Node::Input(input) {
            dot[id] = Some(g.constant(1.0));
            continue;
        }
        let depends = match node {
            Node::Un(_, a) | Node::Powi(a, _) => dot[a as usize].is_some(),
            Node::Bin(_, a, b) => dot[a as usize].is_some() || dot[b as usize].is_some(),
            _ => false,
        };
        if !depends {
            continue;
        }
        let mut sum: Option<NodeId> = None;
        for (operand, d) in partials(g, id as NodeId).into_iter().flatten() {
            if let Some(da) = dot[operand as usize] {
                let c = g.mul(d, da);
                sum = Some(match sum {
                    Some(s) => g.add(s, c),
                    None => c,
                });
            }
        }
        dot[id] = sum.filter(|&d| g.constant_value(d) != Some(0.0));
    }
    outputs
        .iter()
        .enumerate()
        .filter_map(|(i, &o)| dot[o as usize].map(|d| (i, d)))
        .collect()
}
