//! The expression graph: hash-consed nodes with constant folding and algebraic simplification.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

/// Index of a node in a [`Graph`].
pub type NodeId = u32;

/// One-argument operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum UnOp {
    /// `-x`
    Neg,
    /// `sin x`
    Sin,
    /// `cos x`
    Cos,
    /// `tan x`
    Tan,
    /// `√x`
    Sqrt,
    /// `eˣ`
    Exp,
    /// `ln x`
    Ln,
    /// `tanh x`
    Tanh,
    /// `|x|`
    Abs,
    /// sign of x (the derivative of |x|; its own derivative is zero)
    Sign,
}

/// Two-argument operations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinOp {
    /// `a + b`
    Add,
    /// `a - b`
    Sub,
    /// `a · b`
    Mul,
    /// `a / b`
    Div,
    /// `atan2(a, b)`
    Atan2,
}

impl UnOp {
    /// The conventional (C, CasADi) name of the operation, for export.
    pub fn name(self) -> &'static str {
        match self {
            UnOp::Neg => "neg",
            UnOp::Sin => "sin",
            UnOp::Cos => "cos",
            UnOp::Tan => "tan",
            UnOp::Sqrt => "sqrt",
            UnOp::Exp => "exp",
            UnOp::Ln => "log",
            UnOp::Tanh => "tanh",
            UnOp::Abs => "fabs",
            UnOp::Sign => "sign",
        }
    }
}

impl BinOp {
    /// The operation's name, for export.
    pub fn name(self) -> &'static str {
        match self {
            BinOp::Add => "add",
            BinOp::Sub => "sub",
            BinOp::Mul => "mul",
            BinOp::Div => "div",
            BinOp::Atan2 => "atan2",
        }
    }
}

/// A node of the graph. Operands always have smaller ids than the node (the order of creation is
/// a topological order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// Differentiated input `x[i]`.
    Input(u32),
    /// Parameter `p[i]` (not differentiated).
    Param(u32),
    /// Constant, by its bit pattern.
    Const(u64),
    /// Unary operation.
    Un(UnOp, NodeId),
    /// Binary operation.
    Bin(BinOp, NodeId, NodeId),
    /// Integer power.
    Powi(NodeId, i32),
}

/// An expression graph under construction. Every constructor simplifies and looks the node up
/// first, so equal expressions are one node.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    pub(crate) nodes: Vec<Node>,
    lookup: HashMap<Node, NodeId, BuildHasherDefault<NodeHasher>>,
}

/// The hash of the graph's lookup (hash-consing: a lookup per traced operation, so tracing's
/// hot path): the multiply-rotate word hash of rustc's `FxHasher`, where SipHash, the standard
/// one, resists adversarial keys that a trace does not have. The lookup is never iterated, so
/// the graph does not depend on the hash.
#[derive(Default)]
pub(crate) struct NodeHasher(u64);

impl NodeHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for NodeHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(word));
        }
    }
    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(i.into());
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(i.into());
    }
    #[inline]
    fn write_i32(&mut self, i: i32) {
        self.add(i as u32 as u64);
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    #[inline]
    fn write_isize(&mut self, i: isize) {
        self.add(i as u64);
    }
    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Makes room for `additional` more nodes (a derivative graph grows its function's
    /// several times: reserving at once spares the lookup's rehashes on the way).
    pub(crate) fn reserve(&mut self, additional: usize) {
        self.nodes.reserve(additional);
        self.lookup.reserve(additional);
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph has no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The node with this id.
    pub fn node(&self, id: NodeId) -> Node {
        self.nodes[id as usize]
    }

    fn intern(&mut self, n: Node) -> NodeId {
        if let Some(&id) = self.lookup.get(&n) {
            return id;
        }
        let id = self.nodes.len() as NodeId;
        self.nodes.push(n);
        self.lookup.insert(n, id);
        id
    }

    /// The value of a constant node.
    pub fn constant_value(&self, id: NodeId) -> Option<f64> {
        match self.nodes[id as usize] {
            Node::Const(bits) => Some(f64::from_bits(bits)),
            _ => None,
        }
    }

    fn is(&self, id: NodeId, v: f64) -> bool {
        self.constant_value(id) == Some(v)
    }

    /// Input `x[i]`.
    pub fn input(&mut self, i: u32) -> NodeId {
        self.intern(Node::Input(i))
    }

    /// Parameter `p[i]`.
    pub fn param(&mut self, i: u32) -> NodeId {
        self.intern(Node::Param(i))
    }

    /// A constant (-0.0 is kept as 0.0 so that zeros are one node).
    pub fn constant(&mut self, v: f64) -> NodeId {
        let v = if v == 0.0 { 0.0 } else { v };
        self.intern(Node::Const(v.to_bits()))
    }

    fn negated(&self, id: NodeId) -> Option<NodeId> {
        match self.nodes[id as usize] {
            Node::Un(UnOp::Neg, x) => Some(x),
            _ => None,
        }
    }

    /// `a + b`.
    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.constant_value(a), self.constant_value(b)) {
            return self.constant(x + y);
        }
        if self.is(a, 0.0) {
            return b;
        }
        if self.is(b, 0.0) {
            return a;
        }
        if let Some(nb) = self.negated(b) {
            return self.sub(a, nb);
        }
        if let Some(na) = self.negated(a) {
            return self.sub(b, na);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Bin(BinOp::Add, a, b))
    }

    /// `a - b`.
    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.constant_value(a), self.constant_value(b)) {
            return self.constant(x - y);
        }
        if self.is(b, 0.0) {
            return a;
        }
        if self.is(a, 0.0) {
            return self.neg(b);
        }
        if a == b {
            return self.constant(0.0);
        }
        if let Some(nb) = self.negated(b) {
            return self.add(a, nb);
        }
        self.intern(Node::Bin(BinOp::Sub, a, b))
    }

    /// `a · b`; negations are moved outside so that `(-a) b` and `a (-b)` are one node.
    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.constant_value(a), self.constant_value(b)) {
            return self.constant(x * y);
        }
        if self.is(a, 0.0) || self.is(b, 0.0) {
            return self.constant(0.0);
        }
        if self.is(a, 1.0) {
            return b;
        }
        if self.is(b, 1.0) {
            return a;
        }
        if self.is(a, -1.0) {
            return self.neg(b);
        }
        if self.is(b, -1.0) {
            return self.neg(a);
        }
        if let Some(na) = self.negated(a) {
            let m = self.mul(na, b);
            return self.neg(m);
        }
        if let Some(nb) = self.negated(b) {
            let m = self.mul(a, nb);
            return self.neg(m);
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.intern(Node::Bin(BinOp::Mul, a, b))
    }

    /// `a / b`.
    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.constant_value(a), self.constant_value(b)) {
            return self.constant(x / y);
        }
        if self.is(b, 1.0) {
            return a;
        }
        if self.is(b, -1.0) {
            return self.neg(a);
        }
        if self.is(a, 0.0) && self.constant_value(b).is_none() {
            return self.constant(0.0);
        }
        self.intern(Node::Bin(BinOp::Div, a, b))
    }

    /// `atan2(a, b)`.
    pub fn atan2(&mut self, a: NodeId, b: NodeId) -> NodeId {
        if let (Some(x), Some(y)) = (self.constant_value(a), self.constant_value(b)) {
            return self.constant(x.atan2(y));
        }
        self.intern(Node::Bin(BinOp::Atan2, a, b))
    }

    /// `-a`.
    pub fn neg(&mut self, a: NodeId) -> NodeId {
        if let Some(x) = self.constant_value(a) {
            return self.constant(-x);
        }
        if let Some(x) = self.negated(a) {
            return x;
        }
        if let Node::Bin(BinOp::Sub, x, y) = self.nodes[a as usize] {
            return self.sub(y, x);
        }
        self.intern(Node::Un(UnOp::Neg, a))
    }

    /// A unary operation.
    pub fn unary(&mut self, op: UnOp, a: NodeId) -> NodeId {
        if op == UnOp::Neg {
            return self.neg(a);
        }
        if let Some(x) = self.constant_value(a) {
            return self.constant(apply_unary(op, x));
        }
        self.intern(Node::Un(op, a))
    }

    /// `a^n`.
    pub fn powi(&mut self, a: NodeId, n: i32) -> NodeId {
        if let Some(x) = self.constant_value(a) {
            return self.constant(x.powi(n));
        }
        match n {
            0 => self.constant(1.0),
            1 => a,
            2 => self.mul(a, a),
            _ => self.intern(Node::Powi(a, n)),
        }
    }
}

/// The f64 semantics of a unary operation.
pub(crate) fn apply_unary(op: UnOp, x: f64) -> f64 {
    match op {
        UnOp::Neg => -x,
        UnOp::Sin => x.sin(),
        UnOp::Cos => x.cos(),
        UnOp::Tan => x.tan(),
        UnOp::Sqrt => x.sqrt(),
        UnOp::Exp => x.exp(),
        UnOp::Ln => x.ln(),
        UnOp::Tanh => x.tanh(),
        UnOp::Abs => x.abs(),
        UnOp::Sign => {
            if x.is_nan() {
                f64::NAN
            } else if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }
    }
}
