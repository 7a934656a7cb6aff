use super::*;

impl Multifrontal {
    /// Analyses the lower-triangular CSC pattern (`col_ptr`, `row_idx`, sorted rows, diagonal
    /// present) of an `n x n` symmetric matrix.
    ///
    /// With `n_primal`, indices from `n_primal` on are the constraint rows of a KKT matrix (zero
    /// on the diagonal), and `diagonal_given[i]` says whether the caller's pattern has a
    /// diagonal entry for index `i`: see [`saddle_point_order`].
    pub(crate) fn analyze(
        n: usize,
        col_ptr: &[usize],
        row_idx: &[usize],
        n_primal: Option<usize>,
        diagonal_given: &[bool],
        pivot_tol: f64,
    ) -> Result<Multifrontal, KktError> {
        let sym = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
            ..Default::default()
        };
        let order = match n_primal {
            Some(nw) => Some(saddle_point_order(n, nw, col_ptr, row_idx, diagonal_given)?),
            None => None,
        };
        let ordering = match &order {
            Some((fwd, inv)) => SymmetricOrdering::Custom(PermRef::new_checked(fwd, inv, n)),
            None => SymmetricOrdering::Amd,
        };
        let symbolic = factorize_symbolic_cholesky(sym, Side::Lower, ordering, params)
            .map_err(|e| KktError::Symbolic(format!("{e:?}")))?;
        let (forward, _) = match symbolic.perm() {
            Some(p) => {
                let (f, i) = p.arrays();
                (f.to_vec(), i.to_vec())
            }
            None => ((0..n).collect(), (0..n).collect()),
        };
        // faer may still choose a simplicial structure (a diagonal matrix, say): then every
        // column is a supernode of its own, with its column of L below the diagonal as pattern.
        let (sn_begin, sn_pattern_ptr, sn_pattern) = match symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(sn) => {
                let mut begin: Vec<usize> = sn.supernode_begin().to_vec();
                begin.push(n);
                (
                    begin,
                    sn.col_ptr_for_row_idx().to_vec(),
                    sn.row_idx().to_vec(),
                )
            }
            SymbolicCholeskyRaw::Simplicial(sim) => {
                let (cp, ri) = (sim.col_ptr(), sim.row_idx());
                let mut ptr = vec![0];
                let mut pattern = Vec::new();
                for j in 0..n {
                    pattern.extend(ri[cp[j]..cp[j + 1]].iter().filter(|&&r| r != j));
                    ptr.push(pattern.len());
                }
                ((0..=n).collect(), ptr, pattern)
            }
        };
        let parent = supernode_parents(n, &sn_begin, &sn_pattern_ptr, &sn_pattern);
        let (forward, inverse, sn_begin, sn_pattern_ptr, sn_pattern) = amalgamate(
            &forward,
            &sn_begin,
            &sn_pattern_ptr,
            &sn_pattern,
            &parent,
            AMALGAMATE_PIVOTS,
        );
        let ns = sn_begin.len() - 1;
        let parent = supernode_parents(n, &sn_begin, &sn_pattern_ptr, &sn_pattern);
        let mut child_count = vec![0; ns + 1];
        for p in parent.iter().flatten() {
            child_count[p + 1] += 1;
        }
        for s in 0..ns {
            child_count[s + 1] += child_count[s];
        }
        let child_ptr = child_count.clone();
        let mut children = vec![0; child_ptr[ns]];
        let mut next = child_count;
        for (s, p) in parent.iter().enumerate() {
            if let Some(p) = *p {
                children[next[p]] = s;
                next[p] += 1;
            }
        }
        // The permuted lower triangle, by column (each column's entries in the caller's order).
        let (a_col_ptr, permuted) = bucket(
            n,
            (0..n)
                .flat_map(|c| (col_ptr[c]..col_ptr[c + 1]).map(move |slot| (c, slot)))
                .map(|(c, slot)| {
                    let (pr, pc) = (inverse[row_idx[slot]], inverse[c]);
                    (pr.min(pc), (pr.max(pc), slot))
                }),
        );
        let (a_row, a_src): (Vec<usize>, Vec<usize>) = permuted.into_iter().unzip();
        let tree = Tree {
            n,
            a_col_ptr,
            a_row,
            sn_begin,
            sn_pattern_ptr,
            sn_pattern,
            child_ptr,
            children,
            parent,
            owner: Vec::new(),
            in_place: Vec::new(),
            schedule: Schedule::default(),
        };
        let mut mf = Multifrontal {
            tree,
            forward,
            a_src,
            pivot_tol,
            fronts: vec![FrontFactor::default(); ns],
            workers: Vec::new(),
            x: vec![0.0; n],
            local_rhs: Vec::new(),
            solve_scratch: Vec::new(),
            max_front: 0,
            delayed_pivots: 0,
            tiny_pivots: 0,
            row_scale: vec![1.0; n],
            row_max: vec![0.0; n],
            row_max2: vec![0.0; n],
            equilibrate_split: 0,
            permuted: Vec::new(),
            spare: None,
        };
        mf.set_workers(
            rayon::current_num_threads(),
            MIN_PARALLEL_FLOPS,
            MIN_PARALLEL_ENTRIES,
        );
        Ok(mf)
    }

    /// Multiply-adds of each front's partial factorisation (`Σ_j (m − j)²` over its pivots
    /// `j`, for a front of `m` rows), from the symbolic structure (delayed pivots aside).
    pub(super) fn front_flops(&self) -> Vec<f64> {
        let t = &self.tree;
        (0..t.parent.len())
            .map(|s| {
                let nc = t.sn_begin[s + 1] - t.sn_begin[s];
                let m = nc + t.sn_pattern_ptr[s + 1] - t.sn_pattern_ptr[s];
                (0..nc).map(|j| ((m - j) * (m - j)) as f64).sum()
            })
            .collect()
    }

    /// Plans the factorisation for `workers` parallel workers, or for one thread when there
    /// are fewer than two or the factorisation has fewer than `min_flops` (the equilibration:
    /// fewer than `min_entries`). The factor does not depend on it.
    pub(super) fn set_workers(&mut self, workers: usize, min_flops: f64, min_entries: usize) {
        let flops = self.front_flops();
        let workers = if flops.iter().sum::<f64>() < min_flops {
            0
        } else {
            workers
        };
        let t = &mut self.tree;
        let entries = t.a_row.len();
        self.equilibrate_split = if workers >= 2 && entries >= min_entries {
            t.a_col_ptr.partition_point(|&e| e < entries / 2)
        } else {
            0
        };
        t.schedule = Schedule::new(&t.parent, &t.child_ptr, &t.children, &flops, workers);
        t.assign_owners();
        let (n, ns) = (t.n, t.parent.len());
        self.workers = (0..=t.schedule.parallel.len())
            .map(|_| Worker::new(n, ns))
            .collect();
    }

    /// Sets how many eliminated pivots may wait to update the panel together (0: none; the
    /// factor is the same to the bit whatever the number).
    #[cfg(test)]
    pub(super) fn set_pending_pivots(&mut self, pending: usize) {
        assert!(pending <= front::PENDING_PIVOTS);
        for w in &mut self.workers {
            w.pending_pivots = pending;
        }
    }
}
