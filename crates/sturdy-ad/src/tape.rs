//! Compiled tapes: a flat list of instructions over a small array of slots, evaluated without
//! allocation.

use crate::graph::{apply_unary, BinOp, Graph, Node, NodeId, UnOp};

/// One flat opcode per operation, so that evaluation is a single jump table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Code {
    Add,
    Sub,
    Mul,
    Div,
    Atan2,
    Neg,
    Sin,
    Cos,
    Tan,
    Sqrt,
    Exp,
    Ln,
    Tanh,
    Abs,
    Sign,
    /// `b` holds the exponent, not a slot.
    Powi,
    /// `a·b + c` (a product used once, by a sum: one instruction instead of two).
    MulAdd,
    /// `a·b − c`.
    MulSub,
    /// `c − a·b`.
    SubMul,
}

impl Code {
    fn unary(op: UnOp) -> Code {
        match op {
            UnOp::Neg => Code::Neg,
            UnOp::Sin => Code::Sin,
            UnOp::Cos => Code::Cos,
            UnOp::Tan => Code::Tan,
            UnOp::Sqrt => Code::Sqrt,
            UnOp::Exp => Code::Exp,
            UnOp::Ln => Code::Ln,
            UnOp::Tanh => Code::Tanh,
            UnOp::Abs => Code::Abs,
            UnOp::Sign => Code::Sign,
        }
    }
    fn binary(op: BinOp) -> Code {
        match op {
            BinOp::Add => Code::Add,
            BinOp::Sub => Code::Sub,
            BinOp::Mul => Code::Mul,
            BinOp::Div => Code::Div,
            BinOp::Atan2 => Code::Atan2,
        }
    }
}

/// Destination and operand slots; the opcode is the block's.
#[derive(Clone, Copy, Debug)]
struct Instr {
    dst: u32,
    a: u32,
    b: u32,
    c: u32,
}

/// An instruction before slot allocation: the node it computes and its operand nodes.
struct Pending {
    id: usize,
    code: Code,
    args: [NodeId; 3],
    nargs: usize,
    exponent: i32,
}

/// A compiled function `x, p -> y`: instructions over numbered slots, the slots reused as soon
/// as a value is dead (linear-scan allocation). Instructions are scheduled by level (a node's
/// level is one more than its operands'), and within a level by opcode, so that they form runs
/// of one operation: the evaluator dispatches once per run, not once per operation, which keeps
/// the branch predictor out of the way.
#[derive(Clone, Debug)]
pub struct Tape {
    instrs: Vec<Instr>,
    /// Runs of instructions with one opcode: `(code, start, end)`.
    blocks: Vec<(Code, u32, u32)>,
    n_slots: usize,
    consts: Vec<(u32, f64)>,
    inputs: Vec<(u32, u32)>,
    params: Vec<(u32, u32)>,
    outputs: Vec<u32>,
    n_in: usize,
    n_param: usize,
}

/// Points evaluated together by [`Tape::eval_many`]: each slot holds one value per point, and
/// each instruction runs on all of them at once (one vector operation for the arithmetic).
pub const LANES: usize = 8;

/// The slot arrays of a tape, with its constants in place: one value per slot for
/// [`Tape::eval`], [`LANES`] for [`Tape::eval_many`]. Create it once ([`Tape::workspace`]) and
/// reuse it for every evaluation.
#[derive(Clone, Debug)]
pub struct Workspace {
    slots: Vec<[f64; 1]>,
    lanes: Vec<[f64; LANES]>,
}

/// The operands of an operation node.
fn operands(node: Node) -> [Option<NodeId>; 2] {
    match node {
        Node::Un(_, a) | Node::Powi(a, _) => [Some(a), None],
        Node::Bin(_, a, b) => [Some(a), Some(b)],
        _ => [None, None],
    }
}

/// Whether node `id` is an operation (not an input, parameter or constant).
fn is_op(graph: &Graph, id: NodeId) -> bool {
    matches!(
        graph.node(id),
        Node::Un(..) | Node::Bin(..) | Node::Powi(..)
    )
}

/// Which nodes the outputs depend on, and how often each value is used by reachable
/// operations and the outputs.
fn reachable_uses(graph: &Graph, outputs: &[NodeId]) -> (Vec<bool>, Vec<u32>) {
    let n = graph.len();
    let mut reachable = vec![false; n];
    for &o in outputs {
        reachable[o as usize] = true;
    }
    for id in (0..n).rev() {
        if reachable[id] {
            for a in operands(graph.node(id as NodeId)).into_iter().flatten() {
                reachable[a as usize] = true;
            }
        }
    }
    // Uses of every value by reachable operations and outputs.
    let mut uses = vec![0u32; n];
    for id in (0..n).filter(|&id| reachable[id]) {
        for a in operands(graph.node(id as NodeId)).into_iter().flatten() {
            uses[a as usize] += 1;
        }
    }
    for &o in outputs {
        uses[o as usize] += 1;
    }
    (reachable, uses)
}

/// The reachable operations, a product used only by one sum or difference fused into it
/// (multiply-add, multiply-subtract).
fn fused_operations(graph: &Graph, reachable: &[bool], uses: &[u32]) -> Vec<Pending> {
    let n = graph.len();
    // A product used only by one sum or difference is fused into it.
    let single_product = |id: NodeId| -> Option<(NodeId, NodeId)> {
        match graph.node(id) {
            Node::Bin(BinOp::Mul, a, b) if uses[id as usize] == 1 => Some((a, b)),
            _ => None,
        }
    };
    let mut absorbed = vec![false; n];
    let mut pending = Vec::new();
    for id in (0..n).filter(|&id| reachable[id]) {
        let one = |code, a| Pending {
            id,
            code,
            args: [a, a, a],
            nargs: 1,
            exponent: 0,
        };
        let two = |code, a, b| Pending {
            id,
            code,
            args: [a, b, b],
            nargs: 2,
            exponent: 0,
        };
        let three = |code, a, b, c| Pending {
            id,
            code,
            args: [a, b, c],
            nargs: 3,
            exponent: 0,
        };
        let p = match graph.node(id as NodeId) {
            Node::Un(op, a) => one(Code::unary(op), a),
            Node::Powi(a, k) => Pending {
                exponent: k,
                ..one(Code::Powi, a)
            },
            Node::Bin(BinOp::Add, x, y) => match (single_product(x), single_product(y)) {
                (Some((a, b)), _) if x != y => {
                    absorbed[x as usize] = true;
                    three(Code::MulAdd, a, b, y)
                }
                (_, Some((a, b))) if x != y => {
                    absorbed[y as usize] = true;
                    three(Code::MulAdd, a, b, x)
                }
                _ => two(Code::Add, x, y),
            },
            Node::Bin(BinOp::Sub, x, y) => match (single_product(x), single_product(y)) {
                (Some((a, b)), _) if x != y => {
                    absorbed[x as usize] = true;
                    three(Code::MulSub, a, b, y)
                }
                (_, Some((a, b))) if x != y => {
                    absorbed[y as usize] = true;
                    three(Code::SubMul, a, b, x)
                }
                _ => two(Code::Sub, x, y),
            },
            Node::Bin(op, a, b) => two(Code::binary(op), a, b),
            _ => continue,
        };
        pending.push(p);
    }
    pending.retain(|p| !absorbed[p.id]);
    pending
}

/// Orders the operations by level, then by opcode.
fn schedule(pending: &mut [Pending], n: usize) {
    // Level schedule: independent operations of one kind become neighbours.
    let mut level = vec![0u32; n];
    for p in pending.iter() {
        level[p.id] = 1 + p.args[..p.nargs]
            .iter()
            .map(|&a| level[a as usize])
            .max()
            .unwrap_or(0);
    }
    // The id makes every key distinct: an unstable sort gives the same order.
    pending.sort_unstable_by_key(|p| (level[p.id], p.code as u8, p.id));
}

/// The instructions over slots (linear-scan allocation) and the slots of every node.
struct Allocation {
    instrs: Vec<Instr>,
    blocks: Vec<(Code, u32, u32)>,
    n_slots: u32,
    consts: Vec<(u32, f64)>,
    inputs: Vec<(u32, u32)>,
    params: Vec<(u32, u32)>,
    slot: Vec<u32>,
}

/// Slots for the inputs, parameters and constants for the whole evaluation, and for each
/// operation's result from its instruction to its value's last use.
fn allocate(
    graph: &Graph,
    reachable: &[bool],
    pending: &[Pending],
    outputs: &[NodeId],
) -> Allocation {
    let n = graph.len();
    // Last use of every value, as a position in that order; outputs live to the end.
    let mut last_use = vec![0usize; n];
    for (pos, p) in pending.iter().enumerate() {
        for &a in &p.args[..p.nargs] {
            last_use[a as usize] = pos;
        }
    }
    for &o in outputs {
        last_use[o as usize] = usize::MAX;
    }
    let mut slot = vec![u32::MAX; n];
    let mut n_slots = 0u32;
    let (mut consts, mut inputs, mut params) = (Vec::new(), Vec::new(), Vec::new());
    let new_slot = |n_slots: &mut u32| {
        *n_slots += 1;
        *n_slots - 1
    };
    // Inputs, parameters and constants keep their slots for the whole evaluation.
    for id in (0..n).filter(|&id| reachable[id]) {
        match graph.node(id as NodeId) {
            Node::Input(i) => {
                slot[id] = new_slot(&mut n_slots);
                inputs.push((slot[id], i));
            }
            Node::Param(i) => {
                slot[id] = new_slot(&mut n_slots);
                params.push((slot[id], i));
            }
            Node::Const(bits) => {
                slot[id] = new_slot(&mut n_slots);
                consts.push((slot[id], f64::from_bits(bits)));
            }
            _ => {}
        }
    }
    let mut free: Vec<u32> = Vec::new();
    let mut instrs = Vec::with_capacity(pending.len());
    let mut blocks: Vec<(Code, u32, u32)> = Vec::new();
    for (pos, p) in pending.iter().enumerate() {
        let [a, b, c] = p.args.map(|x| slot[x as usize]);
        // Operands that die here give their slots back before the result takes one: the
        // instruction reads all of them before it writes.
        let mut dying = p.args;
        let dying = &mut dying[..p.nargs];
        dying.sort_unstable();
        for (k, &x) in dying.iter().enumerate() {
            let repeated = k > 0 && dying[k - 1] == x;
            if !repeated && is_op(graph, x) && last_use[x as usize] == pos {
                free.push(slot[x as usize]);
            }
        }
        let dst = free.pop().unwrap_or_else(|| new_slot(&mut n_slots));
        slot[p.id] = dst;
        // Powi keeps its exponent where a binary operation has its second slot.
        let b = if p.code == Code::Powi {
            p.exponent as u32
        } else {
            b
        };
        match blocks.last_mut() {
            Some((code, _, end)) if *code == p.code => *end += 1,
            _ => blocks.push((p.code, pos as u32, pos as u32 + 1)),
        }
        instrs.push(Instr { dst, a, b, c });
    }
    Allocation {
        instrs,
        blocks,
        n_slots,
        consts,
        inputs,
        params,
        slot,
    }
}

impl Tape {
    /// Compiles the nodes `outputs` of `graph` (inputs `x[0..n_in]`, parameters `p[0..n_param]`).
    pub(crate) fn compile(graph: &Graph, outputs: &[NodeId], n_in: usize, n_param: usize) -> Tape {
        let (reachable, uses) = reachable_uses(graph, outputs);
        let mut pending = fused_operations(graph, &reachable, &uses);
        schedule(&mut pending, graph.len());
        let Allocation {
            instrs,
            blocks,
            n_slots,
            consts,
            inputs,
            params,
            slot,
        } = allocate(graph, &reachable, &pending, outputs);
        let outputs = outputs.iter().map(|&o| slot[o as usize]).collect();
        Tape {
            instrs,
            blocks,
            n_slots: n_slots as usize,
            consts,
            inputs,
            params,
            outputs,
            n_in,
            n_param,
        }
    }

    /// Number of runs of one operation (dispatches per evaluation).
    pub fn runs(&self) -> usize {
        self.blocks.len()
    }

    /// Number of instructions (operations) per evaluation.
    pub fn len(&self) -> usize {
        self.instrs.len()
    }

    /// Whether the tape has no operation (its outputs are inputs or constants).
    pub fn is_empty(&self) -> bool {
        self.instrs.is_empty()
    }

    /// Number of slots of the workspace.
    pub fn slots(&self) -> usize {
        self.n_slots
    }

    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.n_in
    }

    /// Number of parameters.
    pub fn n_params(&self) -> usize {
        self.n_param
    }

    /// A workspace for this tape.
    pub fn workspace(&self) -> Workspace {
        let mut slots = vec![[0.0]; self.n_slots];
        let mut lanes = vec![[0.0; LANES]; self.n_slots];
        for &(s, v) in &self.consts {
            slots[s as usize] = [v];
            lanes[s as usize] = [v; LANES];
        }
        Workspace { slots, lanes }
    }

    /// Evaluates at `(x, p)` into `out` (length [`Tape::n_outputs`]).
    pub fn eval(&self, ws: &mut Workspace, x: &[f64], p: &[f64], out: &mut [f64]) {
        assert!(
            x.len() == self.n_in && p.len() == self.n_param && out.len() == self.outputs.len(),
            "tape called with wrong sizes"
        );
        let w = &mut ws.slots[..];
        for &(s, i) in &self.inputs {
            w[s as usize] = [x[i as usize]];
        }
        for &(s, i) in &self.params {
            w[s as usize] = [p[i as usize]];
        }
        self.run(w);
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = w[s as usize][0];
        }
    }

    /// Evaluates at many points: `xs` holds the points one after another (`count · n_inputs`
    /// values), `ps` either one parameter vector for all or one per point, `out` receives
    /// `count · n_outputs` values. The points go [`LANES`] at a time through the tape; each gets
    /// the operations [`Tape::eval`] gives it, in the same order, so its outputs are `eval`'s to
    /// the bit.
    ///
    /// ```
    /// use sturdy_ad::Function;
    /// use sturdy_spatial::Real;
    /// let f = Function::trace(1, 0, |x, _| vec![x[0] * x[0] + x[0].sin()]);
    /// let tape = f.tape();
    /// let mut ws = tape.workspace();
    /// let xs: Vec<f64> = (0..11).map(|k| 0.1 * k as f64).collect();
    /// let mut many = vec![0.0; 11];
    /// tape.eval_many(&mut ws, &xs, &[], &mut many);
    /// for (x, y) in xs.iter().zip(&many) {
    ///     let mut one = [0.0];
    ///     tape.eval(&mut ws, &[*x], &[], &mut one);
    ///     assert_eq!(one[0].to_bits(), y.to_bits());
    /// }
    /// ```
    pub fn eval_many(&self, ws: &mut Workspace, xs: &[f64], ps: &[f64], out: &mut [f64]) {
        let (ni, np, no) = (self.n_in.max(1), self.n_param, self.outputs.len());
        let count = if self.n_in == 0 {
            out.len() / no.max(1)
        } else {
            xs.len() / ni
        };
        let shared = ps.len() == np;
        let point = |k: usize| {
            let x = if self.n_in == 0 {
                &xs[0..0]
            } else {
                &xs[k * ni..(k + 1) * ni]
            };
            let p = if shared {
                ps
            } else {
                &ps[k * np..(k + 1) * np]
            };
            (x, p)
        };
        let mut k = 0;
        while count - k >= 2 {
            let lanes = (count - k).min(LANES);
            self.eval_lanes(ws, |l| point(k + l.min(lanes - 1)));
            for (o, &s) in self.outputs.iter().enumerate() {
                let v = &ws.lanes[s as usize];
                for (l, &vl) in v.iter().enumerate().take(lanes) {
                    out[(k + l) * no + o] = vl;
                }
            }
            k += lanes;
        }
        if k < count {
            let (x, p) = point(k);
            self.eval(ws, x, p, &mut out[k * no..(k + 1) * no]);
        }
    }

    /// [`Tape::eval`] at [`LANES`] points at once, the inputs and parameters of lane `l` from
    /// `point(l)`, into the lanes of the workspace.
    fn eval_lanes<'a>(&self, ws: &mut Workspace, point: impl Fn(usize) -> (&'a [f64], &'a [f64])) {
        let w = &mut ws.lanes[..];
        for l in 0..LANES {
            let (x, p) = point(l);
            for &(s, i) in &self.inputs {
                w[s as usize][l] = x[i as usize];
            }
            for &(s, i) in &self.params {
                w[s as usize][l] = p[i as usize];
            }
        }
        // The lanes' arithmetic in the CPU's vector instructions (eight lanes: one AVX-512
        // register, two AVX2 ones).
        sturdy_parallel::vectorized(Run { tape: self, w });
    }

    /// The instructions, each on the `L` values of its slots (one point per lane: `eval` runs
    /// one, `eval_many` [`LANES`]). Each instruction reads its operands' lanes before it writes
    /// the destination's, which may be one of them.
    #[inline(always)]
    fn run<const L: usize>(&self, w: &mut [[f64; L]]) {
        macro_rules! unary {
            ($block:expr, |$a:ident| $e:expr) => {
                for ins in $block {
                    let a = w[ins.a as usize];
                    w[ins.dst as usize] = std::array::from_fn(|l| {
                        let $a = a[l];
                        $e
                    });
                }
            };
        }
        macro_rules! binary {
            ($block:expr, |$a:ident, $b:ident| $e:expr) => {
                for ins in $block {
                    let (a, b) = (w[ins.a as usize], w[ins.b as usize]);
                    w[ins.dst as usize] = std::array::from_fn(|l| {
                        let ($a, $b) = (a[l], b[l]);
                        $e
                    });
                }
            };
        }
        macro_rules! ternary {
            ($block:expr, |$a:ident, $b:ident, $c:ident| $e:expr) => {
                for ins in $block {
                    let (a, b, c) = (w[ins.a as usize], w[ins.b as usize], w[ins.c as usize]);
                    w[ins.dst as usize] = std::array::from_fn(|l| {
                        let ($a, $b, $c) = (a[l], b[l], c[l]);
                        $e
                    });
                }
            };
        }
        for &(code, start, end) in &self.blocks {
            let block = &self.instrs[start as usize..end as usize];
            match code {
                Code::Add => binary!(block, |a, b| a + b),
                Code::Sub => binary!(block, |a, b| a - b),
                Code::Mul => binary!(block, |a, b| a * b),
                Code::Div => binary!(block, |a, b| a / b),
                Code::Atan2 => binary!(block, |a, b| a.atan2(b)),
                Code::Neg => unary!(block, |a| -a),
                Code::Sin => unary!(block, |a| a.sin()),
                Code::Cos => unary!(block, |a| a.cos()),
                Code::Tan => unary!(block, |a| a.tan()),
                Code::Sqrt => unary!(block, |a| a.sqrt()),
                Code::Exp => unary!(block, |a| a.exp()),
                Code::Ln => unary!(block, |a| a.ln()),
                Code::Tanh => unary!(block, |a| a.tanh()),
                Code::Abs => unary!(block, |a| a.abs()),
                Code::Sign => unary!(block, |a| apply_unary(UnOp::Sign, a)),
                Code::Powi => {
                    for ins in block {
                        let a = w[ins.a as usize];
                        w[ins.dst as usize] = a.map(|a| a.powi(ins.b as i32));
                    }
                }
                // Two roundings, as the unfused f64 code (no hardware FMA).
                Code::MulAdd => ternary!(block, |a, b, c| a * b + c),
                Code::MulSub => ternary!(block, |a, b, c| a * b - c),
                Code::SubMul => ternary!(block, |a, b, c| c - a * b),
            }
        }
    }
}

/// [`Tape::run`] on the eight lanes as a [`sturdy_parallel::Kernel`].
struct Run<'a> {
    tape: &'a Tape,
    w: &'a mut [[f64; LANES]],
}

impl sturdy_parallel::Kernel for Run<'_> {
    type Output = ();
    #[inline(always)]
    fn run(self) {
        self.tape.run(self.w);
    }
}
