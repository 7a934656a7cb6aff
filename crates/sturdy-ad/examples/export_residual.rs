//! Writes the traced inverse-dynamics residual of the planar biped as a node list (one node a
//! line: `id kind args...`), so that another tool can rebuild the very same expression, e.g.
//! CasADi for `benches/casadi_compare.py`:
//!
//!     cargo run --release -p sturdy-ad --example export_residual > target/residual.graph

#[path = "../tests/common/mod.rs"]
mod common;

use std::io::Write;
use sturdy_ad::{Function, Node};

fn main() -> std::io::Result<()> {
    let model = common::planar_biped();
    let n = common::residual_inputs(&model);
    let f = Function::trace(n, 0, |x, _| common::inverse_dynamics_residual(&model, x));
    let g = f.graph();
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    writeln!(out, "inputs {n}")?;
    for id in 0..g.len() as u32 {
        let line = match g.node(id) {
            Node::Input(i) => format!("input {i}"),
            Node::Param(i) => format!("param {i}"),
            Node::Const(bits) => format!("const {:e}", f64::from_bits(bits)),
            Node::Un(op, a) => format!("{} {a}", op.name()),
            Node::Bin(op, a, b) => format!("{} {a} {b}", op.name()),
            Node::Powi(a, k) => format!("powi {a} {k}"),
        };
        writeln!(out, "{id} {line}")?;
    }
    let outs: Vec<String> = f.outputs().iter().map(|o| o.to_string()).collect();
    writeln!(out, "outputs {}", outs.join(" "))?;
    Ok(())
}
