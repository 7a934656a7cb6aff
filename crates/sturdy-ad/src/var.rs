//! [`Var`]: the traced scalar. Arithmetic on it records nodes in the graph of the trace that is
//! running on this thread.

use crate::graph::{Graph, NodeId, UnOp};
use std::cell::RefCell;
use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};
use sturdy_spatial::Real;

thread_local! {
    static TRACE: RefCell<Option<Graph>> = const { RefCell::new(None) };
}

/// A traced scalar: a handle to a node of the expression graph being recorded. It implements
/// [`Real`], so generic code (the whole dynamics crate) runs on it unchanged and records what it
/// computes. A `Var` only means something inside [`crate::Function::trace`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Var(pub(crate) NodeId);

impl Var {
    /// The node this variable stands for.
    pub fn node(&self) -> NodeId {
        self.0
    }
}

/// Runs `f` with the graph of the running trace.
fn with_graph<R>(f: impl FnOnce(&mut Graph) -> R) -> R {
    TRACE.with(|t| {
        let mut t = t.borrow_mut();
        let g = t
            .as_mut()
            .expect("a sturdy_ad::Var was used outside Function::trace");
        f(g)
    })
}

/// Installs `graph` as this thread's trace while `body` runs, and returns it with what `body`
/// returned. Traces do not nest.
pub(crate) fn tracing<R>(graph: Graph, body: impl FnOnce() -> R) -> (Graph, R) {
    TRACE.with(|t| {
        let mut t = t.borrow_mut();
        assert!(
            t.is_none(),
            "sturdy_ad: Function::trace called inside another trace"
        );
        *t = Some(graph);
    });
    struct Reset;
    impl Drop for Reset {
        fn drop(&mut self) {
            TRACE.with(|t| t.borrow_mut().take());
        }
    }
    let guard = Reset;
    let r = body();
    let g = TRACE
        .with(|t| t.borrow_mut().take())
        .expect("trace graph present");
    std::mem::forget(guard);
    (g, r)
}

macro_rules! binary {
    ($tr:ident, $method:ident, $assign_tr:ident, $assign:ident, $graph_fn:ident) => {
        impl $tr for Var {
            type Output = Var;
            #[inline]
            fn $method(self, o: Var) -> Var {
                Var(with_graph(|g| g.$graph_fn(self.0, o.0)))
            }
        }
        impl $assign_tr for Var {
            #[inline]
            fn $assign(&mut self, o: Var) {
                *self = $tr::$method(*self, o);
            }
        }
    };
}
binary!(Add, add, AddAssign, add_assign, add);
binary!(Sub, sub, SubAssign, sub_assign, sub);
binary!(Mul, mul, MulAssign, mul_assign, mul);
binary!(Div, div, DivAssign, div_assign, div);

impl Neg for Var {
    type Output = Var;
    #[inline]
    fn neg(self) -> Var {
        Var(with_graph(|g| g.neg(self.0)))
    }
}

impl Real for Var {
    fn from_f64(x: f64) -> Self {
        Var(with_graph(|g| g.constant(x)))
    }
    fn sin(self) -> Self {
        Var(with_graph(|g| g.unary(UnOp::Sin, self.0)))
    }
    fn cos(self) -> Self {
        Var(with_graph(|g| g.unary(UnOp::Cos, self.0)))
    }
    fn tan(self) -> Self {
        Var(with_graph(|g| g.unary(UnOp::Tan, self.0)))
    }
    fn sqrt(self) -> Self {
        Var(with_graph(|g| g.unary(UnOp::Sqrt, self.0)))
    }
    fn exp(self) -> Self {
        Var(with_graph(|g| g.unary(UnOp::Exp, self.0)))
    }
    fn ln(self) -> Self {
        Var(with_graph(|g| g.unary(UnOp::Ln, self.0)))
    }
    fn atan2(self, x: Self) -> Self {
        Var(with_graph(|g| g.atan2(self.0, x.0)))
    }
    fn tanh(self) -> Self {
        Var(with_graph(|g| g.unary(UnOp::Tanh, self.0)))
    }
    fn powi(self, n: i32) -> Self {
        Var(with_graph(|g| g.powi(self.0, n)))
    }
    fn abs(self) -> Self {
        Var(with_graph(|g| g.unary(UnOp::Abs, self.0)))
    }
}
