//! Articulated-body algorithm: forward dynamics `q̈ = M⁻¹ (τ - h + Σ Jᵀ f)` in O(n).

use crate::data::{with_ws, Buffers, Data};
use crate::kinematics::{joint_motion, project_force, update_joint, JointSpace};
use sturdy_model::Model;
use sturdy_spatial::{Force, Real};

/// Forward dynamics (Featherstone's articulated-body algorithm): the accelerations `q̈` that
/// the generalised forces `τ` produce at `(q, v)` under gravity (Eq 2 of the thesis without
/// contact forces; give those as `fext` with [`aba_with_external_forces`]), into [`Data::ddq`].
///
/// ABA is used rather than CRBA + Cholesky: it is O(n) instead of O(n³), needs no mass matrix,
/// and when traced by the AD crate it gives a graph without the dense factorisation.
///
/// ```
/// use sturdy_dynamics::{aba, rnea, Data};
/// use sturdy_model::{load_urdf_file, neutral, ModelOptions};
/// let model = load_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots/cart_pole.urdf"),
///                            ModelOptions::default()).unwrap();
/// let mut data = Data::<f64>::new(&model);
/// let (q, v, tau) = (vec![0.0, 0.3], vec![0.1, -0.2], vec![5.0, 0.0]);
/// let ddq = aba(&model, &mut data, &q, &v, &tau).to_vec();
/// let back = rnea(&model, &mut data, &q, &v, &ddq);
/// assert!((back[0] - 5.0).abs() < 1e-12 && back[1].abs() < 1e-12);
/// ```
pub fn aba<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
) -> &'d [T] {
    if model.has_followers() {
        return dense_forward_dynamics(model, data, q, v, tau, None);
    }
    let ddq = &mut data.ddq;
    with_ws!(data, ws => aba_impl(model, ws, ddq, q, v, tau, None));
    &data.ddq
}

/// [`aba`] with external forces `fext[i]` on body `i` (body frame, as in
/// [`crate::rnea_with_external_forces`]).
pub fn aba_with_external_forces<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    fext: &[Force<T>],
) -> &'d [T] {
    if model.has_followers() {
        return dense_forward_dynamics(model, data, q, v, tau, Some(fext));
    }
    let ddq = &mut data.ddq;
    with_ws!(data, ws => aba_impl(model, ws, ddq, q, v, tau, Some(fext)));
    &data.ddq
}

/// `M(q)⁻¹ (τ − h(q, v))` from CRBA, RNEA and an `LDLᵀ` of M: the forward dynamics of a model
/// with joints that follow others, where the articulated-body recursion does not hold (a
/// dependent coordinate moves two bodies; Pinocchio's ABA refuses such models too).
fn dense_forward_dynamics<'d, T: Real>(
    model: &Model,
    data: &'d mut Data<T>,
    q: &[T],
    v: &[T],
    tau: &[T],
    fext: Option<&[Force<T>]>,
) -> &'d [T] {
    let nv = model.nv;
    let zero = vec![T::zero(); nv];
    let h = match fext {
        Some(f) => crate::rnea_with_external_forces(model, data, q, v, &zero, f).to_vec(),
        None => crate::rnea(model, data, q, v, &zero).to_vec(),
    };
    let mut m = crate::crba(model, data, q).to_vec();
    let mut x: Vec<T> = tau.iter().zip(&h).map(|(&t, &b)| t - b).collect();
    ldlt_solve(&mut m, &mut x, nv);
    data.ddq.copy_from_slice(&x);
    &data.ddq
}

/// Solves `A x = b` in place for a symmetric positive definite `A` (row-major, overwritten by
/// its `LDLᵀ` factors).
fn ldlt_solve<T: Real>(a: &mut [T], b: &mut [T], n: usize) {
    for j in 0..n {
        for k in 0..j {
            let l = a[j * n + k];
            let d = a[k * n + k];
            a[j * n + j] -= l * l * d;
            for i in j + 1..n {
                let lik = a[i * n + k];
                a[i * n + j] -= lik * l * d;
            }
        }
        let d = a[j * n + j];
        for i in j + 1..n {
            a[i * n + j] /= d;
        }
    }
    for i in 0..n {
        for k in 0..i {
            let l = a[i * n + k];
            b[i] -= l * b[k];
        }
    }
    for i in 0..n {
        b[i] /= a[i * n + i];
    }
    for i in (0..n).rev() {
        for k in i + 1..n {
            let l = a[k * n + i];
            b[i] -= l * b[k];
        }
    }
}

/// In-place inverse of a small symmetric positive-definite matrix (n <= 6, row-major in a
/// 36-array) by Gauss-Jordan elimination without pivoting (it is positive definite).
fn invert_spd<T: Real>(a: &mut [T; 36], n: usize) {
    let mut inv = [T::zero(); 36];
    for k in 0..n {
        inv[k * 6 + k] = T::one();
    }
    for c in 0..n {
        let p = T::one() / a[c * 6 + c];
        for k in 0..n {
            a[c * 6 + k] *= p;
            inv[c * 6 + k] *= p;
        }
        for r in 0..n {
            if r != c {
                let f = a[r * 6 + c];
                for k in 0..n {
                    a[r * 6 + k] -= f * a[c * 6 + k];
                    inv[r * 6 + k] -= f * inv[c * 6 + k];
                }
            }
        }
    }
    *a = inv;
}

fn aba_impl<T: Real, S: JointSpace<T>>(
    model: &Model,
    ws: &mut Buffers<T, S>,
    ddq: &mut [T],
    q: &[T],
    v: &[T],
    tau: &[T],
    fext: Option<&[Force<T>]>,
) {
    let n = model.nbodies();
    // Pass 1: velocities, velocity-product accelerations c_i (kept in ws.a), rigid inertias and
    // bias forces.
    for i in 0..n {
        let j = &model.joints[i];
        update_joint(model, ws, i, q);
        let vj = joint_motion(ws, j, v);
        let vi = match j.parent {
            Some(p) => S::link_inv_act_motion(&ws.li_m_i[i], &ws.v[p]) + vj,
            None => vj,
        };
        ws.v[i] = vi;
        ws.a[i] = S::cross_motion(&vi, &vj);
        let inertia = ws.inertia[i];
        ws.ia[i] = S::matrix_from_inertia(&inertia);
        let mut pa = S::cross_force(&vi, &S::inertia_mul(&inertia, &vi));
        if let Some(fe) = fext {
            pa = pa - S::force_from_spatial(&fe[i]);
        }
        ws.f[i] = pa;
    }
    // Pass 2: articulated inertias and bias forces, leaves to root.
    for i in (0..n).rev() {
        let j = &model.joints[i];
        let (iv, nvj) = (j.idx_v, j.nv());
        let ia = ws.ia[i];
        let pa = ws.f[i];
        let mut d = [T::zero(); 36];
        project_force::<T, S>(&ws.subspace, j, &pa, |l, x| ws.u_tau[l] = tau[l] - x);
        for k in 0..nvj {
            let u = S::matrix_mul(&ia, &ws.subspace[iv + k]);
            ws.u[iv + k] = u;
            project_force::<T, S>(&ws.subspace, j, &u, |l, x| d[(l - iv) * 6 + k] = x);
        }
        if nvj == 1 {
            d[0] = T::one() / d[0];
        } else {
            invert_spd(&mut d, nvj);
        }
        ws.d_inv[i] = d;
        let Some(p) = j.parent else { continue };
        // Ia = IA - U D⁻¹ Uᵀ ; pa' = pA + Ia c + U D⁻¹ u.
        let mut ia_a = ia;
        let mut pa_a = pa;
        for k in 0..nvj {
            let mut dinv_u = T::zero();
            for l in 0..nvj {
                ia_a = S::matrix_sub_outer(&ia_a, &ws.u[iv + k], &ws.u[iv + l], d[k * 6 + l]);
                dinv_u += d[k * 6 + l] * ws.u_tau[iv + l];
            }
            pa_a = pa_a + S::scale_force(&ws.u[iv + k], dinv_u);
        }
        pa_a = pa_a + S::matrix_mul(&ia_a, &ws.a[i]);
        let x = ws.li_m_i[i];
        ws.ia[p] = S::matrix_add(&ws.ia[p], &S::link_matrix_transformed(&ia_a, &x));
        ws.f[p] = ws.f[p] + S::link_act_force(&x, &pa_a);
    }
    // Pass 3: accelerations, root to leaves.
    for i in 0..n {
        let j = &model.joints[i];
        let (iv, nvj) = (j.idx_v, j.nv());
        let x = ws.li_m_i[i];
        let a_parent = match j.parent {
            Some(p) => S::link_inv_act_motion(&x, &ws.a[p]),
            None => S::link_inv_act_motion(&x, &ws.minus_gravity),
        };
        let ai = a_parent + ws.a[i];
        let d = ws.d_inv[i];
        let mut acc = ai;
        for k in 0..nvj {
            let mut s = T::zero();
            for l in 0..nvj {
                s += d[k * 6 + l] * (ws.u_tau[iv + l] - S::dot(&ai, &ws.u[iv + l]));
            }
            ddq[iv + k] = s;
            acc = acc + S::scale_motion(&ws.subspace[iv + k], s);
        }
        ws.a[i] = acc;
    }
}
