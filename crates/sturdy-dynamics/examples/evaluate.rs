//! Evaluates the rigid-body algorithms at states read from stdin and prints the results
//! exactly (Rust's shortest round-trip form), so that another implementation of the same calls,
//! the Python bindings' (python/tests), can be compared with them bit for bit.
//!
//! ```sh
//! echo "q... v... a... tau..." | cargo run --release -p sturdy-dynamics --example evaluate -- robots/planar_biped.urdf
//! ```
//!
//! Each input line holds nq + 3 nv numbers (q, v, a, tau); each output line `rnea`, `aba`,
//! `crba` (row-major) and `com`, separated by ` | `.
use std::io::BufRead;
use sturdy_dynamics::{aba, center_of_mass, crba, rnea, Data};
use sturdy_model::{load_urdf_file, ModelOptions};

fn main() {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: evaluate URDF < states");
        std::process::exit(2);
    };
    let model = load_urdf_file(&path, ModelOptions::default()).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let (nq, nv) = (model.nq, model.nv);
    let mut data = Data::<f64>::new(&model);
    let show = |x: &[f64]| {
        x.iter()
            .map(|v| format!("{v:?}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for line in std::io::stdin().lock().lines() {
        let Ok(line) = line else {
            eprintln!("stdin could not be read");
            std::process::exit(1)
        };
        let Ok(x) = line
            .split_whitespace()
            .map(str::parse)
            .collect::<Result<Vec<f64>, _>>()
        else {
            eprintln!("not a line of numbers: {line:?}");
            std::process::exit(1)
        };
        if x.len() != nq + 3 * nv {
            eprintln!(
                "a line holds {} numbers, not nq + 3 nv = {}",
                x.len(),
                nq + 3 * nv
            );
            std::process::exit(1);
        }
        let (q, rest) = x.split_at(nq);
        let (v, rest) = rest.split_at(nv);
        let (a, tau) = rest.split_at(nv);
        let r = rnea(&model, &mut data, q, v, a).to_vec();
        let f = aba(&model, &mut data, q, v, tau).to_vec();
        let m = crba(&model, &mut data, q).to_vec();
        let c = center_of_mass(&model, &mut data, q);
        println!(
            "{} | {} | {} | {}",
            show(&r),
            show(&f),
            show(&m),
            show(&[c.x(), c.y(), c.z()])
        );
    }
}
