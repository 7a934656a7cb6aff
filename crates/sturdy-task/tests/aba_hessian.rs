//! The traced ABA's Lagrangian Hessian against finite differences of its Jacobian tape.
use sturdy_ad::{Function, Var};
use sturdy_dynamics::{aba, Data};
use sturdy_model::{load_urdf_file, ModelOptions};

#[test]
fn aba_lagrangian_hessian_matches_finite_differences_of_its_jacobian() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/planar_biped.urdf"
    );
    let model = load_urdf_file(path, ModelOptions::default()).unwrap();
    let nv = model.nv;
    let f = Function::trace(3 * nv, 0, |x, _| {
        let mut data = Data::<Var>::new(&model);
        aba(&model, &mut data, &x[..nv], &x[nv..2 * nv], &x[2 * nv..]).to_vec()
    });
    let (jac, hes) = (f.jacobian(), f.lagrangian_hessian());
    let (mut wj, mut wh) = (jac.tape.workspace(), hes.tape.workspace());
    let n = 3 * nv;
    let mut seed = 3u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let x: Vec<f64> = (0..n)
        .map(|i| if i == 1 { 0.9 } else { 0.3 * rnd() })
        .collect();
    let w: Vec<f64> = (0..nv).map(|_| rnd()).collect();
    let mut hv = vec![0.0; hes.pattern.len()];
    hes.tape.eval(&mut wh, &x, &w, &mut hv);
    let mut h = vec![0.0; n * n];
    for (&(r, c), &v) in hes.pattern.iter().zip(&hv) {
        h[r * n + c] = v;
        h[c * n + r] = v;
    }
    let grad = |x: &[f64], wj: &mut sturdy_ad::Workspace| -> Vec<f64> {
        let mut jv = vec![0.0; jac.pattern.len()];
        jac.tape.eval(wj, x, &[], &mut jv);
        let mut g = vec![0.0; n];
        for (&(r, c), &v) in jac.pattern.iter().zip(&jv) {
            g[c] += w[r] * v;
        }
        g
    };
    let eps = 1e-6;
    let mut worst = (0.0, 0, 0, 0.0, 0.0);
    for j in 0..n {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += eps;
        xm[j] -= eps;
        let (gp, gm) = (grad(&xp, &mut wj), grad(&xm, &mut wj));
        for i in 0..n {
            let fd = (gp[i] - gm[i]) / (2.0 * eps);
            let e = (fd - h[i * n + j]).abs() / (1.0 + fd.abs());
            if e > worst.0 {
                worst = (e, i, j, fd, h[i * n + j]);
            }
        }
    }
    assert!(worst.0 < 1e-5, "{worst:?}");
}
