//! Export of an assembled NLP as JSON: every term as its expression graph, every set as the
//! global indices, parameters and bounds of its instances. Another tool can rebuild the very
//! same problem from it (`crates/sturdy-transcription/benches/casadi_ipopt.py` solves it
//! with CasADi + IPOPT), which makes
//! IPOPT an oracle for the transcription and the benchmark anchor for the solver.

use crate::nlp::TrajectoryNlp;
use std::fmt::Write;
use sturdy_ad::Node;

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        "null".into()
    }
}

fn list(v: impl IntoIterator<Item = String>) -> String {
    let items: Vec<String> = v.into_iter().collect();
    format!("[{}]", items.join(","))
}

impl TrajectoryNlp {
    /// The problem as JSON (see the module docs): `x0`, `x_lower`, `x_upper` (`null` for
    /// infinite), `terms` (`name`, `n_in`, `n_params`, `nodes`, `outputs`), `constraints` and
    /// `costs` (`term`, `idx` per instance, `params` per instance, and `g_lower`/`g_upper` or
    /// `scale`). Constraint rows are numbered in the order of the sets and their instances, as
    /// in this problem.
    pub fn export_json(&self) -> String {
        let tr = self.transcription();
        let mut s = String::new();
        let (xl, xu) = self.variable_bounds();
        let mut x0 = vec![0.0; xl.len()];
        sturdy_nlp::Problem::initial_point(self, &mut x0);
        write!(s, "{{\"n\":{},", xl.len()).unwrap();
        write!(s, "\"x0\":{},", list(x0.iter().map(|&x| num(x)))).unwrap();
        write!(s, "\"x_lower\":{},", list(xl.iter().map(|&x| num(x)))).unwrap();
        write!(s, "\"x_upper\":{},", list(xu.iter().map(|&x| num(x)))).unwrap();
        let terms = tr.terms.iter().map(|t| {
            let g = t.function.graph();
            let nodes = (0..g.len() as u32).map(|id| match g.node(id) {
                Node::Input(i) => format!("[\"input\",{i}]"),
                Node::Param(i) => format!("[\"param\",{i}]"),
                Node::Const(bits) => format!("[\"const\",{}]", num(f64::from_bits(bits))),
                Node::Un(op, a) => format!("[\"{}\",{a}]", op.name()),
                Node::Bin(op, a, b) => format!("[\"{}\",{a},{b}]", op.name()),
                Node::Powi(a, k) => format!("[\"powi\",{a},{k}]"),
            });
            format!(
                "{{\"name\":\"{}\",\"n_in\":{},\"n_params\":{},\"nodes\":{},\"outputs\":{}}}",
                t.name,
                t.n_in,
                t.n_params,
                list(nodes),
                list(t.function.outputs().iter().map(|o| o.to_string()))
            )
        });
        write!(s, "\"terms\":{},", list(terms)).unwrap();
        let sets = |constraint: bool| {
            let sets = if constraint {
                &tr.constraints
            } else {
                &tr.costs
            };
            let evals = if constraint {
                &self.evals
            } else {
                &self.cost_evals
            };
            let out: Vec<String> = sets
                .iter()
                .zip(evals)
                .map(|(set, e)| {
                    let t = &tr.terms[set.term];
                    let idx = (0..set.knots.len()).map(|i| {
                        list(
                            e.idx[i * t.n_in..(i + 1) * t.n_in]
                                .iter()
                                .map(|j| j.to_string()),
                        )
                    });
                    let params = (0..set.knots.len()).map(|i| {
                        list(
                            set.params[i * t.n_params..(i + 1) * t.n_params]
                                .iter()
                                .map(|&x| num(x)),
                        )
                    });
                    let tail = if constraint {
                        format!(
                            "\"g_lower\":{},\"g_upper\":{}",
                            list(set.lower.iter().map(|&x| num(x))),
                            list(set.upper.iter().map(|&x| num(x)))
                        )
                    } else {
                        format!("\"scale\":{}", list(set.scale.iter().map(|&x| num(x))))
                    };
                    format!(
                        "{{\"term\":{},\"idx\":{},\"params\":{},{tail}}}",
                        set.term,
                        list(idx),
                        list(params)
                    )
                })
                .collect();
            list(out)
        };
        write!(
            s,
            "\"constraints\":{},\"costs\":{}}}",
            sets(true),
            sets(false)
        )
        .unwrap();
        s
    }
}
