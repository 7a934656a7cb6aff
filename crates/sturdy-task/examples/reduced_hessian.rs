//! Debugging aid: solves a task, then prints the spectrum of the reduced Hessian of the
//! Lagrangian at the solution (dense, so for small tasks) and the variables of its smallest
//! eigenvectors: flat or negatively curved directions of a formulation show up here.
//!
//!     cargo run --release -p sturdy-task --example reduced_hessian -- tasks/stand_shift.ron
use sturdy_nlp::Problem;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let task = sturdy_task::load_task(&path).unwrap();
    let (mut nlp, _, _) = sturdy_task::pipeline::build(&task).unwrap();
    let mut opts = task.task.solver.clone();
    opts.print_level = 0;
    let sol = sturdy_nlp::solve(&mut nlp, &opts);
    println!("{:?} {}", sol.status, sol.iterations);
    let x = sol.x.clone();
    let (n, m) = (nlp.num_variables(), nlp.num_constraints());
    let (mut xl, mut xu, mut gl, mut gu) = (vec![0.0; n], vec![0.0; n], vec![0.0; m], vec![0.0; m]);
    nlp.bounds(&mut xl, &mut xu, &mut gl, &mut gu);
    let mut g = vec![0.0; m];
    nlp.constraints(&x, &mut g).unwrap();
    let free: Vec<usize> = (0..n)
        .filter(|&i| xl[i] != xu[i] && x[i] - xl[i] > 1e-6 && xu[i] - x[i] > 1e-6)
        .collect();
    let act: Vec<usize> = (0..m)
        .filter(|&r| gl[r] == gu[r] || (g[r] - gl[r]).abs() < 1e-6 || (gu[r] - g[r]).abs() < 1e-6)
        .collect();
    let col: std::collections::HashMap<usize, usize> =
        free.iter().enumerate().map(|(i, &c)| (c, i)).collect();
    let row: std::collections::HashMap<usize, usize> =
        act.iter().enumerate().map(|(i, &r)| (r, i)).collect();
    let jp = nlp.jacobian_pattern();
    let mut jv = vec![0.0; jp.len()];
    nlp.jacobian_values(&x, &mut jv).unwrap();
    let nf = free.len();
    let mut a = nalgebra::DMatrix::<f64>::zeros(act.len(), nf);
    for (&(r, c), &v) in jp.iter().zip(&jv) {
        if let (Some(&i), Some(&j)) = (row.get(&r), col.get(&c)) {
            a[(i, j)] += v;
        }
    }
    let hp = nlp.hessian_pattern();
    let mut hv = vec![0.0; hp.len()];
    nlp.hessian_values(&x, 1.0, &sol.lambda, &mut hv).unwrap();
    let mut h = nalgebra::DMatrix::<f64>::zeros(nf, nf);
    for (&(r, c), &v) in hp.iter().zip(&hv) {
        if let (Some(&i), Some(&j)) = (col.get(&r), col.get(&c)) {
            h[(i, j)] += v;
            if i != j {
                h[(j, i)] += v;
            }
        }
    }
    println!("{} active rows, {} free variables", act.len(), nf);
    // Null space of A from the SVD of Aᵀ A (dense).
    let ata = a.transpose() * &a;
    let eig = ata.symmetric_eigen();
    let smax = eig.eigenvalues.max();
    let null: Vec<usize> = (0..nf)
        .filter(|&i| eig.eigenvalues[i] < 1e-18 * smax.max(1.0) * 1e6)
        .collect();
    println!("null space dimension {}", null.len());
    let z = nalgebra::DMatrix::from_columns(
        &null
            .iter()
            .map(|&i| eig.eigenvectors.column(i).into_owned())
            .collect::<Vec<_>>(),
    );
    let hr = z.transpose() * &h * &z;
    let e = hr.symmetric_eigen();
    let mut ev: Vec<(f64, usize)> = e
        .eigenvalues
        .iter()
        .copied()
        .enumerate()
        .map(|(i, v)| (v, i))
        .collect();
    ev.sort_by(|a, b| a.0.total_cmp(&b.0));
    println!(
        "smallest reduced-Hessian eigenvalues: {:?}",
        ev[..8].iter().map(|x| x.0).collect::<Vec<_>>()
    );
    println!(
        "largest: {:?}",
        ev[ev.len() - 3..].iter().map(|x| x.0).collect::<Vec<_>>()
    );
    for &(val, i) in ev.iter().take(3) {
        let d = &z * e.eigenvectors.column(i);
        let mut idx: Vec<usize> = (0..nf).collect();
        idx.sort_by(|&p, &q| d[q].abs().total_cmp(&d[p].abs()));
        println!("eigenvalue {val:.3e}:");
        for &j in idx.iter().take(10) {
            println!("   {:+.3} {:?}", d[j], nlp.describe_variable(free[j]));
        }
    }
}
