//! The sparse KKT solver against dense linear algebra (nalgebra): inertia against the signs of
//! the eigenvalues, solutions against a dense LU solve, on random sparse KKT matrices; and the
//! pivoting factorisation where the others cannot go (zero diagonal, singular matrices).

use nalgebra::DMatrix;
use sturdy_ldl::{Factorization, KktSolver};

struct Rng(u64);
impl Rng {
    fn f(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        2.0 * (((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64) - 1.0
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.f() + 1.0) * 0.5 * n as f64) as usize % n
    }
}

/// A symmetric matrix built entry by entry: lower-triangle triplets (as `KktSolver` takes them)
/// and the dense matrix they stand for, the independent oracle.
struct Triplets {
    pattern: Vec<(usize, usize)>,
    values: Vec<f64>,
    dense: DMatrix<f64>,
}

impl Triplets {
    fn new(n: usize) -> Triplets {
        Triplets {
            pattern: Vec::new(),
            values: Vec::new(),
            dense: DMatrix::zeros(n, n),
        }
    }

    /// Adds `v` at (r, c) and (c, r).
    fn push(&mut self, r: usize, c: usize, v: f64) {
        let (r, c) = if r >= c { (r, c) } else { (c, r) };
        self.pattern.push((r, c));
        self.values.push(v);
        self.dense[(r, c)] += v;
        if r != c {
            self.dense[(c, r)] += v;
        }
    }

    fn into_parts(self) -> (Vec<(usize, usize)>, Vec<f64>, DMatrix<f64>) {
        (self.pattern, self.values, self.dense)
    }
}

/// A random KKT matrix `[[H + δw 1, Jᵀ], [J, −δc 1]]` with `nx` variables and `nc`
/// constraints, as lower-triangle triplets, and its dense form.
fn random_kkt(
    rng: &mut Rng,
    nx: usize,
    nc: usize,
    dw: f64,
    dc: f64,
) -> (Vec<(usize, usize)>, Vec<f64>, DMatrix<f64>) {
    let mut m = Triplets::new(nx + nc);
    for i in 0..nx {
        m.push(i, i, 2.0 * rng.f() + dw);
        for _ in 0..2 {
            let j = rng.below(nx);
            m.push(i, j, 0.5 * rng.f());
        }
    }
    for k in 0..nc {
        // Each constraint touches its own variable (full row rank) and two others.
        m.push(nx + k, k % nx, 1.0 + rng.f().abs());
        for _ in 0..2 {
            let j = rng.below(nx);
            m.push(nx + k, j, rng.f());
        }
        m.push(nx + k, nx + k, -dc);
    }
    m.into_parts()
}

#[test]
fn inertia_and_solutions_match_dense_linear_algebra() {
    for kind in [
        Factorization::Simplicial,
        Factorization::Supernodal,
        Factorization::Pivoting,
    ] {
        inertia_and_solutions(kind);
    }
}

fn inertia_and_solutions(kind: Factorization) {
    let mut rng = Rng(1);
    // The pivoting factorisation's default threshold (1e-8, as IPOPT's MA27) trades a little
    // backward error for fewer delayed pivots: the solver asks of a solve only a residual of
    // 1e-10 of its right-hand side, raising the threshold when refinement does not reach it
    // (done below too), and this is the accuracy to check.
    let tol = if kind == Factorization::Pivoting {
        1e-10
    } else {
        1e-14
    };
    for trial in 0..60 {
        let (nx, nc) = (5 + trial % 20, 1 + trial % 7);
        let dw = if trial % 3 == 0 { 0.0 } else { 3.0 };
        let (pattern, values, dense) = random_kkt(&mut rng, nx, nc, dw, 1e-8);
        let n = nx + nc;
        let mut kkt = KktSolver::analyze_with(n, &pattern, kind).unwrap();
        let eig = dense.clone().symmetric_eigenvalues();
        let (pos, neg) = (
            eig.iter().filter(|&&e| e > 0.0).count(),
            eig.iter().filter(|&&e| e < 0.0).count(),
        );
        // Refactor twice with the same structure: the second must give the same answer.
        for _ in 0..2 {
            let inertia = kkt.factorize(&values, &vec![0.0; n]).unwrap();
            assert_eq!(
                (inertia.positive, inertia.negative, inertia.zero),
                (pos, neg, 0),
                "{kind:?} trial {trial}"
            );
            let b: Vec<f64> = (0..n).map(|_| rng.f()).collect();
            let mut x = b.clone();
            let mut residual = kkt.solve(&mut x, 3);
            // As the interior-point method does: a residual above 1e-10 of the right-hand side
            // raises the pivot threshold, and the matrix is factored and solved again.
            let b_max = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            while residual > 1e-10 * b_max.max(1.0) && kkt.increase_quality(1e-4) {
                kkt.factorize(&values, &vec![0.0; n]).unwrap();
                x.copy_from_slice(&b);
                residual = kkt.solve(&mut x, 3);
            }
            // Backward error with the dense matrix (an independent product), and the forward
            // error against a dense LU solve where the matrix is well conditioned.
            let xv = nalgebra::DVector::from_vec(x.clone());
            let bv = nalgebra::DVector::from_vec(b.clone());
            let back = (&dense * &xv - &bv).amax() / (dense.amax() * xv.amax() + bv.amax());
            assert!(
                back < tol,
                "{kind:?} trial {trial}: backward error {back:e} (residual {residual:e})"
            );
            let cond = eig.amax() / eig.iter().fold(f64::INFINITY, |m, e| m.min(e.abs()));
            if cond < 1e6 {
                let exact = dense.clone().lu().solve(&bv).unwrap();
                let err = (&xv - &exact).amax() / exact.amax().max(1.0);
                assert!(
                    err < 1e-9,
                    "trial {trial}: error {err:e}, condition {cond:e}"
                );
            }
        }
    }
}

#[test]
fn a_diagonal_shift_changes_the_inertia_as_it_should() {
    // H = diag(-1, 2): one negative eigenvalue; δw = 3 makes H + δw PD.
    let pattern = [(0, 0), (1, 1), (2, 0), (2, 1), (2, 2)];
    let values = [-1.0, 2.0, 1.0, 1.0, 0.0];
    let mut kkt = KktSolver::analyze(3, &pattern).unwrap();
    let i0 = kkt.factorize(&values, &[0.0, 0.0, -1e-8]).unwrap();
    let i1 = kkt.factorize(&values, &[3.0, 3.0, -1e-8]).unwrap();
    // Dense check of the unshifted one.
    let d = DMatrix::from_row_slice(3, 3, &[-1.0, 0.0, 1.0, 0.0, 2.0, 1.0, 1.0, 1.0, -1e-8]);
    let neg = d
        .symmetric_eigenvalues()
        .iter()
        .filter(|&&e| e < 0.0)
        .count();
    assert_eq!(i0.negative, neg);
    assert_eq!((i1.positive, i1.negative), (2, 1));
}

#[test]
fn a_singular_matrix_is_reported_not_solved() {
    // [[1, 1], [1, 1]] is singular.
    let mut kkt = KktSolver::analyze(2, &[(0, 0), (1, 0), (1, 1)]).unwrap();
    let inertia = kkt.factorize(&[1.0, 1.0, 1.0], &[0.0, 0.0]).unwrap();
    assert!(inertia.zero > 0, "{inertia:?}");
}

#[test]
fn bad_patterns_and_values_are_errors() {
    assert!(KktSolver::analyze(2, &[(0, 1)]).is_err());
    assert!(KktSolver::analyze(2, &[(2, 0)]).is_err());
    let mut kkt = KktSolver::analyze(2, &[(0, 0)]).unwrap();
    assert!(kkt.factorize(&[1.0, 2.0], &[0.0, 0.0]).is_err());
}

#[test]
fn a_large_banded_kkt_system() {
    // A trajectory-like structure: 20 000 variables in a chain, 10 000 coupling constraints.
    let mut rng = Rng(7);
    let (nx, nc) = (20_000, 10_000);
    let n = nx + nc;
    let mut pattern = Vec::new();
    let mut values = Vec::new();
    for i in 0..nx {
        pattern.push((i, i));
        values.push(4.0 + rng.f());
        if i > 0 {
            pattern.push((i, i - 1));
            values.push(rng.f());
        }
    }
    for k in 0..nc {
        let j = 2 * k;
        pattern.push((nx + k, j));
        values.push(1.0);
        pattern.push((nx + k, j + 1));
        values.push(-1.0 + 0.1 * rng.f());
        pattern.push((nx + k, nx + k));
        values.push(-1e-8);
    }
    for kind in [
        Factorization::Simplicial,
        Factorization::Supernodal,
        Factorization::Pivoting,
    ] {
        let mut kkt = KktSolver::analyze_with(n, &pattern, kind).unwrap();
        let inertia = kkt.factorize(&values, &vec![0.0; n]).unwrap();
        assert_eq!(
            (inertia.positive, inertia.negative, inertia.zero),
            (nx, nc, 0),
            "{kind:?}"
        );
        let mut x: Vec<f64> = (0..n).map(|_| rng.f()).collect();
        let residual = kkt.solve(&mut x, 2);
        assert!(residual < 1e-9, "{kind:?}: residual {residual:e}");
    }
}

/// `rows` dense rows as KKT triplets: `[[H, Jᵀ], [J, 0]]` from a dense `h` (lower triangle
/// used) and `j`, with an explicit zero block (no regularisation at all).
fn saddle(h: &DMatrix<f64>, j: &DMatrix<f64>) -> (Vec<(usize, usize)>, Vec<f64>, DMatrix<f64>) {
    let (nx, nc) = (h.nrows(), j.nrows());
    let n = nx + nc;
    let mut dense = DMatrix::zeros(n, n);
    let (mut pattern, mut values) = (Vec::new(), Vec::new());
    for c in 0..nx {
        for r in c..nx {
            if h[(r, c)] != 0.0 {
                pattern.push((r, c));
                values.push(h[(r, c)]);
            }
        }
        for k in 0..nc {
            if j[(k, c)] != 0.0 {
                pattern.push((nx + k, c));
                values.push(j[(k, c)]);
            }
        }
    }
    dense.view_mut((0, 0), (nx, nx)).copy_from(h);
    dense.view_mut((nx, 0), (nc, nx)).copy_from(j);
    dense.view_mut((0, nx), (nx, nc)).copy_from(&j.transpose());
    (pattern, values, dense)
}

#[test]
fn the_pivoting_factorisation_needs_no_regularisation() {
    // H with zeros on its diagonal (variables that enter linearly) and an exact zero block:
    // non-singular, inertia (nx, nc, 0), but every fixed-order LDLᵀ meets a zero pivot.
    let mut rng = Rng(11);
    for trial in 0..40 {
        let nc = 2 + trial % 4;
        let nx = 2 * nc + 2 + trial % 5;
        let mut h = DMatrix::zeros(nx, nx);
        for i in 0..nx {
            // Half the diagonal is zero; the rest positive.
            h[(i, i)] = if i % 2 == 0 { 0.0 } else { 1.0 + rng.f().abs() };
        }
        let mut j = DMatrix::zeros(nc, nx);
        for k in 0..nc {
            // Each constraint on a zero-diagonal variable of its own (so that H is positive
            // definite on the null space of J), plus another variable.
            j[(k, 2 * k)] = 1.0 + rng.f().abs();
            j[(k, rng.below(nx))] += rng.f();
        }
        // H positive definite on null(J) needs every zero-diagonal variable constrained.
        for i in (2 * nc..nx).step_by(2) {
            h[(i, i)] = 1.0;
        }
        let (pattern, values, dense) = saddle(&h, &j);
        let n = nx + nc;
        let eig = dense.clone().symmetric_eigenvalues();
        let smallest = eig.iter().fold(f64::INFINITY, |m, e| m.min(e.abs()));
        if smallest < 1e-6 {
            continue; // a random J that came out (nearly) rank-deficient
        }
        let pos = eig.iter().filter(|&&e| e > 0.0).count();
        let mut kkt = KktSolver::analyze_kkt(n, nx, &pattern, Factorization::Pivoting).unwrap();
        let inertia = kkt.factorize(&values, &vec![0.0; n]).unwrap();
        assert_eq!(
            (inertia.positive, inertia.negative, inertia.zero),
            (pos, n - pos, 0),
            "trial {trial}"
        );
        let b: Vec<f64> = (0..n).map(|_| rng.f()).collect();
        let mut x = b.clone();
        kkt.solve(&mut x, 3);
        let exact = dense
            .clone()
            .lu()
            .solve(&nalgebra::DVector::from_vec(b))
            .unwrap();
        let err = (nalgebra::DVector::from_vec(x) - &exact).amax() / exact.amax().max(1.0);
        assert!(err < 1e-9, "trial {trial}: error {err:e}");
    }
}

#[test]
fn a_rank_deficient_jacobian_never_passes_for_a_kkt_inertia() {
    // Two identical constraint rows: the matrix is singular however H looks. The second row's
    // pivot is zero or rounding noise; either way the inertia must not read (4, 2, 0), the one
    // the interior-point method accepts, so that it regularises with δ_c.
    let h = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![2.0, 3.0, 1.0, 5.0]));
    let row = [0.3, -1.7, 0.0, 2.9];
    let j = DMatrix::from_fn(2, 4, |_, c| row[c]);
    let (pattern, values, _) = saddle(&h, &j);
    let mut kkt = KktSolver::analyze_kkt(6, 4, &pattern, Factorization::Pivoting).unwrap();
    let inertia = kkt.factorize(&values, &[0.0; 6]).unwrap();
    assert!(
        inertia.zero > 0 || inertia.negative < 2,
        "{inertia:?} passes for a KKT inertia"
    );
    // δ_c on the constraint rows makes it non-singular: (4, 2, 0).
    let inertia = kkt
        .factorize(&values, &[0.0, 0.0, 0.0, 0.0, -1e-8, -1e-8])
        .unwrap();
    assert_eq!(
        (inertia.positive, inertia.negative, inertia.zero),
        (4, 2, 0)
    );
}

#[test]
fn a_jacobian_dependent_up_to_rounding_shows_as_tiny_pivots() {
    // The third constraint row is a combination of the first two, computed in floating point:
    // its pivot is rounding noise, of either sign. Where the sign comes out negative, the
    // inertia reads (nx, nc, 0), the one the interior-point method accepts; the tiny pivot
    // must tell it that the matrix is singular to working precision.
    let mut rng = Rng(23);
    let mut lucky = 0;
    for trial in 0..60 {
        let (nx, nc) = (6 + trial % 3, 3);
        let h = DMatrix::from_fn(
            nx,
            nx,
            |r, c| if r == c { 0.5 + rng.f().abs() } else { 0.0 },
        );
        let mut j = DMatrix::from_fn(nc, nx, |_, _| rng.f());
        let (a, b) = (rng.f(), rng.f());
        for c in 0..nx {
            j[(2, c)] = a * j[(0, c)] + b * j[(1, c)];
        }
        let (pattern, values, _) = saddle(&h, &j);
        let n = nx + nc;
        let mut kkt = KktSolver::analyze_kkt(n, nx, &pattern, Factorization::Pivoting).unwrap();
        let inertia = kkt.factorize(&values, &vec![0.0; n]).unwrap();
        let wanted = (inertia.positive, inertia.negative, inertia.zero) == (nx, nc, 0);
        lucky += usize::from(wanted);
        assert!(
            inertia.zero > 0 || kkt.tiny_pivots() > 0,
            "trial {trial}: {inertia:?} and no tiny pivot"
        );
    }
    // Some trials have the wanted inertia by chance: the test exercises that case.
    assert!(lucky >= 10, "{lucky} of 60");
}

#[test]
fn the_pivoting_factorisation_on_random_indefinite_matrices_with_zero_diagonals() {
    // Half the variables without a diagonal entry, constraint rows of mixed scale: the
    // factorisation must pivot and delay, and still be backward stable without refinement.
    let mut rng = Rng(5);
    let mut worst = 0.0f64;
    for trial in 0..400 {
        let nx = 20 + rng.below(150);
        let nc = 1 + rng.below(nx / 2);
        let n = nx + nc;
        let mut m = Triplets::new(n);
        for i in 0..nx {
            let zero = rng.f() < 0.0; // half the variables: no diagonal at all
            if !zero {
                m.push(i, i, 3.0 * rng.f());
            }
            for _ in 0..2 {
                let j = rng.below(nx);
                if j != i {
                    m.push(i, j, rng.f());
                }
            }
        }
        for k in 0..nc {
            for _ in 0..(1 + rng.below(4)) {
                let j = rng.below(nx);
                m.push(nx + k, j, rng.f() * 10f64.powf(2.0 * rng.f()));
            }
        }
        let (pattern, values, dense) = m.into_parts();
        let eig = dense.clone().symmetric_eigenvalues();
        let smallest = eig.iter().fold(f64::INFINITY, |m, e| m.min(e.abs()));
        let largest = eig.amax();
        if smallest < 1e-6 * largest {
            continue;
        }
        let pos = eig.iter().filter(|&&e| e > 0.0).count();
        let mut kkt = KktSolver::analyze_kkt(n, nx, &pattern, Factorization::Pivoting).unwrap();
        let inertia = kkt.factorize(&values, &vec![0.0; n]).unwrap();
        assert_eq!(
            (inertia.positive, inertia.negative, inertia.zero),
            (pos, n - pos, 0),
            "trial {trial} n {n} delayed {}",
            kkt.delayed_pivots()
        );
        let b: Vec<f64> = (0..n).map(|_| rng.f()).collect();
        let mut x = b.clone();
        kkt.solve(&mut x, 0);
        let xv = nalgebra::DVector::from_vec(x);
        let bv = nalgebra::DVector::from_vec(b);
        let back = (&dense * &xv - &bv).amax() / (dense.amax() * xv.amax() + bv.amax());
        worst = worst.max(back);
        assert!(back < 1e-8, "trial {trial} n {n}: backward error {back:e} without refinement, delayed {}, cond {:e}", kkt.delayed_pivots(), largest / smallest);
    }
    println!("worst backward error {worst:e}");
}

/// `[[H, Jᵀ], [J, 0]]` with two constraint rows `ε` apart (the second is the first plus `ε`
/// times a random row), and the same rows' factor with −δ_c on the constraint diagonal.
fn nearly_dependent(
    rng: &mut Rng,
    eps: f64,
    delta_c: f64,
) -> (KktSolver, DMatrix<f64>, Vec<f64>, usize) {
    let (nx, nc) = (8, 3);
    let h = DMatrix::from_fn(
        nx,
        nx,
        |r, c| {
            if r == c {
                1.0 + rng.f().abs()
            } else {
                0.0
            }
        },
    );
    let mut j = DMatrix::from_fn(nc, nx, |_, _| rng.f());
    for c in 0..nx {
        j[(1, c)] = j[(0, c)] + eps * rng.f();
    }
    let (pattern, values, dense) = saddle(&h, &j);
    let n = nx + nc;
    let mut kkt = KktSolver::analyze_kkt(n, nx, &pattern, Factorization::Pivoting).unwrap();
    let removed: Vec<f64> = (0..n)
        .map(|i| if i < nx { 0.0 } else { -delta_c })
        .collect();
    let inertia = kkt.factorize(&values, &removed).unwrap();
    assert_eq!((inertia.positive, inertia.negative), (nx, nc));
    (kkt, dense, removed, n)
}

#[test]
fn gmres_recovers_the_step_that_the_regularisation_shortens() {
    // σ_min(J) about 1e-4, δ_c = 1e-6: along the nearly dependent direction the regularised
    // solve gives σ² / (σ² + δ_c h), about 1e-2, of the exact solution. GMRES on the matrix
    // without δ_c, preconditioned by the regularised factor, must recover it: the oracle is a
    // dense LU solve of the unregularised matrix (condition number about 1e8, so agreement to
    // 1e-6 is what double precision allows).
    let mut rng = Rng(5);
    for trial in 0..10 {
        let (mut kkt, dense, removed, n) = nearly_dependent(&mut rng, 1e-4, 1e-6);
        let b: Vec<f64> = (0..n).map(|_| rng.f()).collect();
        let exact = dense
            .clone()
            .lu()
            .solve(&nalgebra::DVector::from_vec(b.clone()))
            .unwrap();
        let error =
            |x: &[f64]| (nalgebra::DVector::from_vec(x.to_vec()) - &exact).amax() / exact.amax();
        let mut regularised = b.clone();
        kkt.solve(&mut regularised, 3);
        let mut refined = b.clone();
        kkt.solve_unregularised(&mut refined, 3, &removed, 10);
        assert!(
            error(&regularised) > 0.5,
            "trial {trial}: the test is too easy"
        );
        assert!(
            error(&refined) < 1e-6,
            "trial {trial}: error {:e}",
            error(&refined)
        );
        // Without steps it is the plain solve.
        let mut none = b.clone();
        kkt.solve_unregularised(&mut none, 3, &removed, 0);
        assert_eq!(none, regularised);
    }
}

#[test]
fn gmres_does_not_blow_up_on_an_exactly_singular_matrix() {
    // Two identical constraint rows: without δ_c the matrix is singular, and a right-hand side
    // with a component along its null space has no solution. The refinement may not make the
    // step explode trying: it keeps the regularised solution unless the residual falls.
    let mut rng = Rng(9);
    for trial in 0..10 {
        let (mut kkt, dense, removed, n) = nearly_dependent(&mut rng, 0.0, 1e-8);
        let b: Vec<f64> = (0..n).map(|_| rng.f()).collect();
        let residual = |x: &[f64]| {
            (&dense * nalgebra::DVector::from_vec(x.to_vec())
                - nalgebra::DVector::from_vec(b.clone()))
            .amax()
        };
        let mut regularised = b.clone();
        kkt.solve(&mut regularised, 3);
        let mut refined = b.clone();
        kkt.solve_unregularised(&mut refined, 3, &removed, 10);
        let size = |x: &[f64]| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            residual(&refined) <= residual(&regularised),
            "trial {trial}: residual {:e} against {:e}",
            residual(&refined),
            residual(&regularised)
        );
        assert!(
            size(&refined) <= 10.0 * size(&regularised),
            "trial {trial}: |x| {:e} against {:e}",
            size(&refined),
            size(&regularised)
        );
    }
}

#[test]
fn a_pair_of_right_hand_sides_gives_each_its_own_solution() {
    // solve_pair and solve_unregularised_pair share their passes over the factor; each result
    // must be the one-at-a-time result to the bit, residual included, whether the two need
    // the same number of refinement or GMRES steps or not (the second right-hand side is
    // scaled by 1e6, so their relative targets differ).
    let mut rng = Rng(11);
    for trial in 0..40 {
        let (nx, nc) = (20 + trial % 30, 5 + trial % 11);
        let (pattern, values, _) = random_kkt(&mut rng, nx, nc, 0.5, 1e-8);
        let n = nx + nc;
        let mut kkt = KktSolver::analyze_kkt(n, nx, &pattern, Factorization::Pivoting).unwrap();
        kkt.factorize(&values, &vec![0.0; n]).unwrap();
        let b1: Vec<f64> = (0..n).map(|_| rng.f()).collect();
        let b2: Vec<f64> = (0..n).map(|_| 1e6 * rng.f()).collect();
        let (mut x1, mut x2) = (b1.clone(), b2.clone());
        let r1 = kkt.solve(&mut x1, 3);
        let r2 = kkt.solve(&mut x2, 3);
        let (mut p1, mut p2) = (b1.clone(), b2.clone());
        let (q1, q2) = kkt.solve_pair(&mut p1, &mut p2, 3);
        assert_eq!((p1.as_slice(), q1), (x1.as_slice(), r1), "trial {trial}");
        assert_eq!((p2.as_slice(), q2), (x2.as_slice(), r2), "trial {trial}");
        // With GMRES towards the matrix with 1e-4 less on the constraint rows' diagonal (far
        // enough from the factored one that GMRES has work to do on both).
        let removed: Vec<f64> = (0..n).map(|i| if i >= nx { 1e-4 } else { 0.0 }).collect();
        let (mut x1, mut x2) = (b1.clone(), b2.clone());
        kkt.solve_unregularised(&mut x1, 3, &removed, 5);
        kkt.solve_unregularised(&mut x2, 3, &removed, 5);
        let mut plain = b1.clone();
        kkt.solve(&mut plain, 3);
        assert_ne!(plain, x1, "trial {trial}: GMRES did nothing");
        let (mut p1, mut p2) = (b1.clone(), b2.clone());
        kkt.solve_unregularised_pair(&mut p1, &mut p2, 3, &removed, 5);
        assert_eq!(p1, x1, "trial {trial}");
        assert_eq!(p2, x2, "trial {trial}");
    }
}

/// The curvature of the inertia-free test, `dᵀ(H + shift)d` over the primal block, against
/// the dense matrix.
#[test]
fn the_primal_curvature_is_that_of_the_dense_primal_block() {
    let mut rng = Rng(11);
    let (nx, nc, dw) = (30, 12, 0.25);
    let (pattern, values, dense) = random_kkt(&mut rng, nx, nc, 0.0, 0.0);
    let mut kkt = KktSolver::analyze_kkt(nx + nc, nx, &pattern, Factorization::Pivoting).unwrap();
    let mut shift = vec![dw; nx];
    shift.extend(std::iter::repeat_n(-1e-8, nc));
    kkt.factorize(&values, &shift).unwrap();
    let d: Vec<f64> = (0..nx).map(|_| rng.f()).collect();
    let (curvature, length) = kkt.primal_curvature(&d);
    let dv = nalgebra::DVector::from_column_slice(&d);
    let block = dense.view((0, 0), (nx, nx)).into_owned() + DMatrix::identity(nx, nx) * dw;
    let expected = dv.dot(&(&block * &dv));
    assert!(
        (curvature - expected).abs() <= 1e-12 * expected.abs().max(1.0),
        "{curvature} against {expected}"
    );
    assert!((length - dv.dot(&dv)).abs() <= 1e-12 * length);
}
