//! A large sparse problem written directly against the `Problem` trait: the cart-pole swing-up
//! (M. Kelly, "An introduction to trajectory optimization", SIAM Review 59(4), 2017, Sec. 6 and
//! Appendix E: cart 1 kg, pole 0.3 kg and 0.5 m, 2 s, 1 m, |u| <= 20 N) by trapezoidal
//! collocation, 4 001 knots: 20 005 variables, 16 000 defect constraints. The dynamics'
//! derivatives come from sturdy-ad (dev-dependency).

use sturdy_ad::{Function, SparseTape, Tape, Workspace};
use sturdy_nlp::{solve, EvalError, MuStrategy, Options, Problem, Status};
use sturdy_spatial::Real;

const MC: f64 = 1.0;
const MP: f64 = 0.3;
const L: f64 = 0.5;
const G: f64 = 9.81;
const T: f64 = 2.0;
const D: f64 = 1.0;
const UMAX: f64 = 20.0;
const KNOTS: usize = 4001;
const NZ: usize = 5; // x, θ, ẋ, θ̇, u per knot

/// ż = f(z) for z = (x, θ, ẋ, θ̇, u), θ = 0 hanging down (Kelly, Eq 6.1-6.2).
fn dynamics<T: Real>(z: &[T]) -> Vec<T> {
    let (th, dx, dth, u) = (z[1], z[2], z[3], z[4]);
    let (s, c) = (th.sin(), th.cos());
    let (mc, mp, l, g) = (
        T::from_f64(MC),
        T::from_f64(MP),
        T::from_f64(L),
        T::from_f64(G),
    );
    let den = mc + mp * s * s;
    let ddx = (u + mp * s * (l * dth * dth + g * c)) / den;
    let ddth = -(u * c + mp * l * dth * dth * c * s + (mc + mp) * g * s) / (l * den);
    vec![dx, dth, ddx, ddth]
}

struct SwingUp {
    h: f64,
    f: Tape,
    wf: Workspace,
    jac: SparseTape,
    wj: Workspace,
    hes: SparseTape,
    wh: Workspace,
    fz: Vec<f64>,
    jz: Vec<f64>,
}

impl SwingUp {
    fn new() -> SwingUp {
        let fun = Function::trace(NZ, 0, |z, _| dynamics(z));
        let (f, jac, hes) = (fun.tape(), fun.jacobian(), fun.lagrangian_hessian());
        SwingUp {
            h: T / (KNOTS - 1) as f64,
            wf: f.workspace(),
            wj: jac.tape.workspace(),
            wh: hes.tape.workspace(),
            fz: vec![0.0; 4 * KNOTS],
            jz: vec![0.0; jac.pattern.len() * KNOTS],
            f,
            jac,
            hes,
        }
    }
    /// Quadrature weight of knot k (trapezoid).
    fn weight(&self, k: usize) -> f64 {
        if k == 0 || k == KNOTS - 1 {
            self.h / 2.0
        } else {
            self.h
        }
    }
}

impl Problem for SwingUp {
    fn num_variables(&self) -> usize {
        NZ * KNOTS
    }
    fn num_constraints(&self) -> usize {
        4 * (KNOTS - 1)
    }
    fn bounds(&self, x_l: &mut [f64], x_u: &mut [f64], g_l: &mut [f64], g_u: &mut [f64]) {
        for k in 0..KNOTS {
            let (lo, up) = (
                &mut x_l[NZ * k..NZ * (k + 1)],
                &mut x_u[NZ * k..NZ * (k + 1)],
            );
            lo.copy_from_slice(&[
                -2.0 * D,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
                -UMAX,
            ]);
            up.copy_from_slice(&[2.0 * D, f64::INFINITY, f64::INFINITY, f64::INFINITY, UMAX]);
            let fixed = if k == 0 {
                Some([0.0, 0.0, 0.0, 0.0])
            } else if k == KNOTS - 1 {
                Some([D, std::f64::consts::PI, 0.0, 0.0])
            } else {
                None
            };
            if let Some(s) = fixed {
                lo[..4].copy_from_slice(&s);
                up[..4].copy_from_slice(&s);
            }
        }
        g_l.fill(0.0);
        g_u.fill(0.0);
    }
    fn initial_point(&self, x: &mut [f64]) {
        for k in 0..KNOTS {
            let t = k as f64 / (KNOTS - 1) as f64;
            x[NZ * k..NZ * (k + 1)].copy_from_slice(&[
                t * D,
                t * std::f64::consts::PI,
                0.0,
                0.0,
                0.0,
            ]);
        }
    }
    fn objective(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((0..KNOTS)
            .map(|k| self.weight(k) * x[NZ * k + 4].powi(2))
            .sum())
    }
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        grad.fill(0.0);
        for k in 0..KNOTS {
            grad[NZ * k + 4] = 2.0 * self.weight(k) * x[NZ * k + 4];
        }
        Ok(())
    }
    fn constraints(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.f.eval_many(&mut self.wf, x, &[], &mut self.fz);
        for k in 0..KNOTS - 1 {
            for i in 0..4 {
                let (a, b) = (NZ * k + i, NZ * (k + 1) + i);
                g[4 * k + i] =
                    x[b] - x[a] - self.h / 2.0 * (self.fz[4 * k + i] + self.fz[4 * (k + 1) + i]);
            }
        }
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        // Row 4k+i: ±1 on x_{k,i}, x_{k+1,i}, and the dynamics Jacobian of both knots.
        let mut p = Vec::new();
        for k in 0..KNOTS - 1 {
            for i in 0..4 {
                p.push((4 * k + i, NZ * k + i));
                p.push((4 * k + i, NZ * (k + 1) + i));
            }
            for knot in [k, k + 1] {
                for &(r, c) in &self.jac.pattern {
                    p.push((4 * k + r, NZ * knot + c));
                }
            }
        }
        p
    }
    fn jacobian_values(&mut self, x: &[f64], v: &mut [f64]) -> Result<(), EvalError> {
        self.jac.tape.eval_many(&mut self.wj, x, &[], &mut self.jz);
        let nnz = self.jac.pattern.len();
        let mut at = 0;
        for k in 0..KNOTS - 1 {
            for _ in 0..4 {
                v[at] = -1.0;
                v[at + 1] = 1.0;
                at += 2;
            }
            for knot in [k, k + 1] {
                for e in 0..nnz {
                    v[at] = -self.h / 2.0 * self.jz[nnz * knot + e];
                    at += 1;
                }
            }
        }
        Ok(())
    }
    fn hessian_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for k in 0..KNOTS {
            p.push((NZ * k + 4, NZ * k + 4));
            for &(r, c) in &self.hes.pattern {
                p.push((NZ * k + r, NZ * k + c));
            }
        }
        p
    }
    fn hessian_values(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        v: &mut [f64],
    ) -> Result<(), EvalError> {
        let nnz = self.hes.pattern.len();
        let mut w = [0.0; 4];
        let mut at = 0;
        for k in 0..KNOTS {
            v[at] = 2.0 * sigma * self.weight(k);
            at += 1;
            // Knot k enters the defects k-1 and k, each with -h/2 f(z_k).
            for i in 0..4 {
                let before = if k > 0 { lambda[4 * (k - 1) + i] } else { 0.0 };
                let after = if k < KNOTS - 1 {
                    lambda[4 * k + i]
                } else {
                    0.0
                };
                w[i] = -self.h / 2.0 * (before + after);
            }
            self.hes.tape.eval(
                &mut self.wh,
                &x[NZ * k..NZ * (k + 1)],
                &w,
                &mut v[at..at + nnz],
            );
            at += nnz;
        }
        Ok(())
    }
}

#[test]
fn cart_pole_swing_up_with_twenty_thousand_variables() {
    let _ = env_logger::builder()
        .is_test(true)
        .filter_level(log::LevelFilter::Info)
        .try_init();
    for mu_strategy in [MuStrategy::Monotone, MuStrategy::Adaptive] {
        let mut p = SwingUp::new();
        assert!(p.num_variables() >= 20_000);
        let sol = solve(
            &mut p,
            &Options {
                print_level: 0,
                mu_strategy,
                ..Options::default()
            },
        );
        assert_eq!(sol.status, Status::Optimal, "{} iterations", sol.iterations);
        assert!(sol.constraint_violation < 1e-8);
        // Independent check of the dynamics: the defects recomputed with the f64 code.
        let h = T / (KNOTS - 1) as f64;
        let mut worst = 0.0f64;
        for k in 0..KNOTS - 1 {
            let (a, b) = (
                &sol.x[NZ * k..NZ * (k + 1)],
                &sol.x[NZ * (k + 1)..NZ * (k + 2)],
            );
            let (fa, fb) = (dynamics(a), dynamics(b));
            for i in 0..4 {
                worst = worst.max((b[i] - a[i] - h / 2.0 * (fa[i] + fb[i])).abs());
            }
        }
        assert!(worst < 1e-8, "defect {worst:e}");
        let st = sol.stats;
        println!(
            "swing-up ({mu_strategy:?} barrier update): {} variables, {} iterations, {} factorisations, ∫u² dt = {:.4}; total {:.1} ms, \
             {:.2} ms per iteration, {:.2} ms per factorisation (with its solves), evaluations {:.1} ms",
            p.num_variables(),
            sol.iterations,
            st.factorizations,
            sol.objective,
            st.total_time * 1e3,
            st.total_time * 1e3 / sol.iterations as f64,
            st.linalg_time * 1e3 / st.factorizations as f64,
            st.eval_time * 1e3
        );
    }
}
