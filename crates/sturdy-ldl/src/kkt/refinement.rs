//! Iterative refinement of a solve with the factor: classic refinement against the
//! factored matrix, and GMRES towards the matrix without its δ_c (the interior-point
//! method's tail), for one right-hand side or two sharing each pass over the factor.

use super::*;

/// Iterative refinement of one right-hand side: the right-hand side, the residual, the last
/// solution before a correction, the residual's last max norm and the norm to reach (1e-10 of
/// the right-hand side's, IPOPT's `residual_ratio_max`: each further step costs a solve).
#[derive(Default)]
pub(super) struct Refinement {
    b: Vec<f64>,
    residual: Vec<f64>,
    previous: Vec<f64>,
    norm: f64,
    target: f64,
}

impl Refinement {
    pub(super) fn start(&mut self, rhs: &[f64]) {
        let n = rhs.len();
        for v in [&mut self.b, &mut self.residual, &mut self.previous] {
            v.resize(n, 0.0);
        }
        self.b.copy_from_slice(rhs);
        self.norm = f64::INFINITY;
        self.target = 1e-10 * norm_inf(rhs);
    }

    /// `x += correction`, the correction being the residual's solve.
    pub(super) fn correct(&self, x: &mut [f64]) {
        for (xi, d) in x.iter_mut().zip(&self.residual) {
            *xi += d;
        }
    }
}

/// Scratch of [`KktSolver::solve_unregularised`], grown on first use: the Krylov basis `V`
/// (`steps + 1` vectors), the preconditioned directions `Z` (`steps`), the Hessenberg matrix
/// `H` (column by column, `steps + 1` rows) with its Givens rotations, and work vectors.
#[derive(Default)]
pub(super) struct Gmres {
    v: Vec<f64>,
    z: Vec<f64>,
    h: Vec<f64>,
    cs: Vec<f64>,
    sn: Vec<f64>,
    g: Vec<f64>,
    y: Vec<f64>,
    w: Vec<f64>,
    r: Vec<f64>,
    /// The starting residual's max norm, the norm to stop at, and the steps done.
    start: f64,
    stop: f64,
    done: usize,
}

impl Gmres {
    /// Sets up the run from `x`: false if there is nothing to do.
    pub(super) fn begin(
        &mut self,
        kkt: &KktSolver,
        x: &[f64],
        b: &[f64],
        removed: &[f64],
        steps: usize,
    ) -> bool {
        let n = kkt.n;
        for (buf, len) in [
            (&mut self.v, (steps + 1) * n),
            (&mut self.z, steps * n),
            (&mut self.h, (steps + 1) * steps),
            (&mut self.cs, steps),
            (&mut self.sn, steps),
            (&mut self.g, steps + 1),
            (&mut self.y, steps),
            (&mut self.w, n),
            (&mut self.r, n),
        ] {
            buf.resize(len, 0.0);
        }
        self.done = 0;
        kkt.residual_without(x, b, &mut self.r, removed);
        self.start = norm_inf(&self.r);
        // Nothing to do below the target of iterative refinement (1e-10 of the right-hand
        // side). Once started, the steps go on to 1e-13: the directions they are for hardly
        // show in the residual (σ small), so stopping at the target leaves them (measured on
        // the 3D task: 279 iterations against 51).
        let target = 1e-10 * norm_inf(b);
        self.stop = 1e-3 * target;
        let beta = dot(&self.r, &self.r).sqrt();
        if self.start <= target || beta == 0.0 || !beta.is_finite() {
            return false;
        }
        for (vi, ri) in self.v[..n].iter_mut().zip(&self.r) {
            *vi = ri / beta;
        }
        self.g.fill(0.0);
        self.g[0] = beta;
        true
    }

    /// `z_j = v_j`, for the preconditioner's solve in place.
    pub(super) fn load_z(&mut self, j: usize) {
        let n = self.w.len();
        let (v, z) = (&self.v[j * n..(j + 1) * n], &mut self.z[j * n..(j + 1) * n]);
        z.copy_from_slice(v);
    }

    /// After `z_j = M⁻¹ v_j`: `w = A z_j` orthogonalised against `v_0..v_j` (modified
    /// Gram-Schmidt), the Givens rotations, and `v_{j+1}`. False once the run is over.
    pub(super) fn arnoldi_step(
        &mut self,
        kkt: &KktSolver,
        j: usize,
        removed: &[f64],
        steps: usize,
    ) -> bool {
        let n = kkt.n;
        let rows = steps + 1;
        kkt.multiply_without(&self.z[j * n..(j + 1) * n], &mut self.w, removed);
        for i in 0..=j {
            let hij = dot(&self.w, &self.v[i * n..(i + 1) * n]);
            self.h[j * rows + i] = hij;
            for (wk, vk) in self.w.iter_mut().zip(&self.v[i * n..(i + 1) * n]) {
                *wk -= hij * vk;
            }
        }
        let next = dot(&self.w, &self.w).sqrt();
        self.h[j * rows + j + 1] = next;
        // Apply the earlier rotations to the new column, then one that zeroes h_{j+1,j}.
        for i in 0..j {
            let (a, c) = (self.h[j * rows + i], self.h[j * rows + i + 1]);
            self.h[j * rows + i] = self.cs[i] * a + self.sn[i] * c;
            self.h[j * rows + i + 1] = -self.sn[i] * a + self.cs[i] * c;
        }
        let (a, c) = (self.h[j * rows + j], next);
        let d = a.hypot(c);
        if d == 0.0 || !d.is_finite() {
            return false;
        }
        self.cs[j] = a / d;
        self.sn[j] = c / d;
        self.h[j * rows + j] = d;
        self.h[j * rows + j + 1] = 0.0;
        self.g[j + 1] = -self.sn[j] * self.g[j];
        self.g[j] *= self.cs[j];
        self.done = j + 1;
        if self.g[j + 1].abs() <= self.stop || next == 0.0 || j + 1 == steps {
            return false;
        }
        for (vk, wk) in self.v[(j + 1) * n..(j + 2) * n].iter_mut().zip(&self.w) {
            *vk = wk / next;
        }
        true
    }

    /// `y = R⁻¹ g`, then the trial `x + Z y`, taken if its residual is smaller.
    pub(super) fn finish(&mut self, kkt: &KktSolver, x: &mut [f64], b: &[f64], removed: &[f64]) {
        let (n, done) = (kkt.n, self.done);
        if done == 0 {
            return;
        }
        let rows = self.g.len();
        for i in (0..done).rev() {
            let mut t = self.g[i];
            for l in i + 1..done {
                t -= self.h[l * rows + i] * self.y[l];
            }
            self.y[i] = t / self.h[i * rows + i];
        }
        self.w.copy_from_slice(x);
        for l in 0..done {
            let yl = self.y[l];
            for (wi, zi) in self.w.iter_mut().zip(&self.z[l * n..(l + 1) * n]) {
                *wi += yl * zi;
            }
        }
        kkt.residual_without(&self.w, b, &mut self.r, removed);
        let end = norm_inf(&self.r);
        let start = self.start;
        if end < start {
            x.copy_from_slice(&self.w);
        }
        log::trace!(
            "GMRES towards the unregularised matrix: {done} steps, residual {start:.2e} -> {end:.2e}{}",
            if end < start { "" } else { " (not taken)" }
        );
    }
}

impl KktSolver {
    /// Solves `K x = rhs` in place with the last factorisation, without refinement or a
    /// residual (a pass over the factor, for callers that need no accuracy guarantee: the
    /// curvature search). Must follow a successful [`KktSolver::factorize`].
    pub fn solve_unrefined(&mut self, x: &mut [f64]) {
        assert!(
            self.factored,
            "KktSolver::solve_unrefined without a successful factorisation"
        );
        self.solve_once(x);
    }

    pub(super) fn solve_once(&mut self, x: &mut [f64]) {
        self.solves += 1;
        match &mut self.engine {
            Engine::Multifrontal(mf) => mf.solve(x),
            Engine::Faer {
                symbolic,
                l_values,
                solve_mem,
                ..
            } => {
                let ldlt = faer::sparse::linalg::cholesky::LdltRef::new(symbolic, l_values);
                let rhs = MatMut::from_column_major_slice_mut(x, self.n, 1);
                ldlt.solve_in_place_with_conj(Conj::No, rhs, Par::Seq, MemStack::new(solve_mem));
            }
        }
    }

    /// Solves `K x = rhs` in place with the last factorisation, then up to `refinements` steps
    /// of iterative refinement (stopping once the residual no longer shrinks). Returns the
    /// final residual's max norm. Must follow a successful [`KktSolver::factorize`].
    pub fn solve(&mut self, rhs: &mut [f64], refinements: usize) -> f64 {
        assert!(
            self.factored,
            "KktSolver::solve without a successful factorisation"
        );
        // The scratch is moved out while `solve_once` borrows `self`, and put back.
        let mut st = std::mem::take(&mut self.refinement[0]);
        st.start(rhs);
        self.solve_once(rhs);
        let mut step = 0;
        while self.refinement_check(&mut st, rhs, step, refinements) {
            self.solve_once(&mut st.residual);
            st.correct(rhs);
            step += 1;
        }
        let norm = st.norm;
        self.refinement[0] = st;
        norm
    }

    /// [`KktSolver::solve`] for two right-hand sides, with one pass over the factor for both
    /// where both need one (the first solve, and refinement steps that both take). Each
    /// result, residual included, is the one `solve` gives it alone.
    pub fn solve_pair(
        &mut self,
        rhs1: &mut [f64],
        rhs2: &mut [f64],
        refinements: usize,
    ) -> (f64, f64) {
        assert!(
            self.factored,
            "KktSolver::solve_pair without a successful factorisation"
        );
        let [mut s1, mut s2] = std::mem::take(&mut self.refinement);
        s1.start(rhs1);
        s2.start(rhs2);
        self.solve_twice(rhs1, rhs2);
        let (mut step1, mut step2) = (0, 0);
        let mut more1 = self.refinement_check(&mut s1, rhs1, step1, refinements);
        let mut more2 = self.refinement_check(&mut s2, rhs2, step2, refinements);
        while more1 || more2 {
            match (more1, more2) {
                (true, true) => self.solve_twice(&mut s1.residual, &mut s2.residual),
                (true, false) => self.solve_once(&mut s1.residual),
                _ => self.solve_once(&mut s2.residual),
            }
            if more1 {
                s1.correct(rhs1);
                step1 += 1;
                more1 = self.refinement_check(&mut s1, rhs1, step1, refinements);
            }
            if more2 {
                s2.correct(rhs2);
                step2 += 1;
                more2 = self.refinement_check(&mut s2, rhs2, step2, refinements);
            }
        }
        let norms = (s1.norm, s2.norm);
        self.refinement = [s1, s2];
        norms
    }

    /// One refinement test after a solve or a correction of `x`: the residual `b − K x` into
    /// `st.residual`, the last correction undone if it made the residual larger. True if
    /// another correction is due (the residual's solve is then the caller's), with `x` saved.
    pub(super) fn refinement_check(
        &self,
        st: &mut Refinement,
        x: &mut [f64],
        step: usize,
        refinements: usize,
    ) -> bool {
        self.multiply(x, &mut st.residual);
        for (r, bi) in st.residual.iter_mut().zip(&st.b) {
            *r = bi - *r;
        }
        let new_norm = norm_inf(&st.residual);
        if step > 0 && new_norm >= st.norm {
            // The last correction made it worse (a nearly singular matrix): undo it.
            x.copy_from_slice(&st.previous);
            return false;
        }
        st.norm = new_norm;
        if new_norm <= st.target || step == refinements {
            return false;
        }
        st.previous.copy_from_slice(x);
        true
    }

    /// Two solves, in one pass over the factor where the engine allows it.
    pub(super) fn solve_twice(&mut self, x1: &mut [f64], x2: &mut [f64]) {
        match &mut self.engine {
            Engine::Multifrontal(mf) => {
                self.solves += 1;
                mf.solve_two(x1, x2);
            }
            Engine::Faer { .. } => {
                self.solve_once(x1);
                self.solve_once(x2);
            }
        }
    }

    /// Solves `(K − diag(removed)) x = rhs`, `K` the factored matrix: first with `K` itself
    /// ([`KktSolver::solve`], whose residual it returns), then with up to `steps` steps of
    /// GMRES on `K − diag(removed)`, preconditioned on the right by the factor of `K`, kept if
    /// they reduce that system's residual (max norm). The interior-point method removes δ_c
    /// this way in its tail: where the constraint Jacobian is nearly rank-deficient, the
    /// regularised step leaves `σ² / (σ² + δ_c h)` of the Newton step along a direction of
    /// singular value σ, and GMRES recovers the few such directions that matter in a few
    /// steps, while an exactly singular direction (an eigenvalue near 0 of the preconditioned
    /// matrix) cannot make its polynomial blow up.
    pub fn solve_unregularised(
        &mut self,
        rhs: &mut [f64],
        refinements: usize,
        removed: &[f64],
        steps: usize,
    ) -> f64 {
        let residual = self.solve(rhs, refinements);
        if steps > 0 {
            // `solve` left the right-hand side in its refinement scratch.
            let b = std::mem::take(&mut self.refinement[0].b);
            self.gmres_refine([Some((rhs, &b[..])), None], removed, steps);
            self.refinement[0].b = b;
        }
        residual
    }

    /// [`KktSolver::solve_unregularised`] for two right-hand sides: the solves and the GMRES
    /// steps of both share their passes over the factor. Each result is the one
    /// `solve_unregularised` gives it alone.
    pub fn solve_unregularised_pair(
        &mut self,
        rhs1: &mut [f64],
        rhs2: &mut [f64],
        refinements: usize,
        removed: &[f64],
        steps: usize,
    ) -> (f64, f64) {
        let residuals = self.solve_pair(rhs1, rhs2, refinements);
        if steps > 0 {
            let b1 = std::mem::take(&mut self.refinement[0].b);
            let b2 = std::mem::take(&mut self.refinement[1].b);
            self.gmres_refine(
                [Some((rhs1, &b1[..])), Some((rhs2, &b2[..]))],
                removed,
                steps,
            );
            self.refinement[0].b = b1;
            self.refinement[1].b = b2;
        }
        residuals
    }

    /// `r = b − (K − diag(removed)) x`.
    pub(super) fn residual_without(&self, x: &[f64], b: &[f64], r: &mut [f64], removed: &[f64]) {
        self.multiply_without(x, r, removed);
        for (ri, bi) in r.iter_mut().zip(b) {
            *ri = bi - *ri;
        }
    }

    /// `y = (K − diag(removed)) x`.
    pub(super) fn multiply_without(&self, x: &[f64], y: &mut [f64], removed: &[f64]) {
        self.multiply(x, y);
        for ((yi, &xi), &d) in y.iter_mut().zip(x).zip(removed) {
            *yi -= d * xi;
        }
    }

    /// GMRES(`steps`) from `x` on `(K − diag(removed)) x = b`, right-preconditioned by the
    /// factor; `x` is replaced only if the residual's max norm falls. Up to two systems run in
    /// lockstep, their preconditioner solves in one pass over the factor; each runs as it
    /// would alone.
    pub(super) fn gmres_refine(
        &mut self,
        mut systems: [Option<(&mut [f64], &[f64])>; 2],
        removed: &[f64],
        steps: usize,
    ) {
        let mut g = std::mem::take(&mut self.gmres);
        let mut active = [false; 2];
        for (s, (system, run)) in systems.iter().zip(g.iter_mut()).enumerate() {
            if let Some((x, b)) = system {
                active[s] = run.begin(self, x, b, removed, steps);
            }
        }
        for j in 0..steps {
            // z_j = M⁻¹ v_j, for the systems still running.
            match active {
                [true, true] => {
                    let [g0, g1] = &mut g;
                    g0.load_z(j);
                    g1.load_z(j);
                    let n = self.n;
                    self.solve_twice(&mut g0.z[j * n..(j + 1) * n], &mut g1.z[j * n..(j + 1) * n]);
                }
                [true, false] | [false, true] => {
                    let run = &mut g[if active[0] { 0 } else { 1 }];
                    run.load_z(j);
                    let n = self.n;
                    self.solve_once(&mut run.z[j * n..(j + 1) * n]);
                }
                [false, false] => break,
            }
            for (s, run) in g.iter_mut().enumerate() {
                if active[s] {
                    active[s] = run.arnoldi_step(self, j, removed, steps);
                }
            }
        }
        for (system, run) in systems.iter_mut().zip(g.iter_mut()) {
            if let Some((x, b)) = system {
                run.finish(self, x, b, removed);
            }
        }
        self.gmres = g;
    }
}
