use super::*;

impl Worker {
    pub(super) fn new(n: usize, ns: usize) -> Worker {
        Worker {
            fronts: vec![FrontFactor::default(); ns],
            contributions: (0..ns).map(|_| Contribution::default()).collect(),
            local: vec![usize::MAX; n],
            pending_pivots: PENDING_PIVOTS,
            ..Worker::default()
        }
    }

    /// Forgets the last factorisation (keeping the allocations).
    pub(super) fn clear(&mut self) {
        self.rows.clear();
        self.l.clear();
        self.d_diag.clear();
        self.d_off.clear();
        self.delayed_pivots = 0;
    }

    /// Assembles and partially factors the front of supernode `s`, as worker `id`, with the
    /// equilibrated matrix and threshold `u`; the complements of children factored by other
    /// workers are read from `others`. False on a zero pivot.
    #[inline(always)]
    pub(super) fn factor_front(
        &mut self,
        id: usize,
        t: &Tree,
        Scaled { values, scale }: Scaled,
        u: f64,
        others: &[Worker],
        s: usize,
    ) -> bool {
        let own = &self.contributions;
        let contribution_of = |c: usize| match t.owner[c] {
            o if o == id => &own[c],
            o => &others[o].contributions[c],
        };
        let (begin, end) = (t.sn_begin[s], t.sn_begin[s + 1]);
        let pattern = &t.sn_pattern[t.sn_pattern_ptr[s]..t.sn_pattern_ptr[s + 1]];
        // Rows of the front: the children's delayed pivots, own columns, then the pattern. In
        // this order every child's rows (its delayed ones, then its pattern) and every column of
        // the matrix's own entries land at increasing positions, so all assembly writes below
        // the diagonal of the lower-triangle storage without comparing indices.
        self.front_rows.clear();
        for &c in &t.children[t.child_ptr[s]..t.child_ptr[s + 1]] {
            let contribution = contribution_of(c);
            self.front_rows
                .extend_from_slice(&contribution.rows[..contribution.delayed]);
        }
        self.front_rows.extend(begin..end);
        let p = self.front_rows.len();
        self.front_rows.extend_from_slice(pattern);
        let m = self.front_rows.len();
        for (i, &r) in self.front_rows.iter().enumerate() {
            self.local[r] = i;
        }
        debug_assert!(t.children[t.child_ptr[s]..t.child_ptr[s + 1]]
            .iter()
            .all(|&c| contribution_of(c)
                .rows
                .iter()
                .all(|&r| self.front_rows.get(self.local[r]) == Some(&r))
                && contribution_of(c)
                    .rows
                    .windows(2)
                    .all(|w| self.local[w[0]] < self.local[w[1]])));
        // Only the lower triangle is ever read: zero just that.
        if self.front.len() < m * m {
            self.front.resize(m * m, 0.0);
        }
        for j in 0..m {
            self.front[j * m + j..(j + 1) * m].fill(0.0);
        }
        // The matrix's own entries of the columns this supernode owns (rows at or below).
        for col in begin..end {
            let column = &mut self.front[self.local[col] * m..];
            let sc = scale[col];
            for k in t.a_col_ptr[col]..t.a_col_ptr[col + 1] {
                let row = t.a_row[k];
                column[self.local[row]] += values[k] * (scale[row] * sc);
            }
        }
        // Extend-add the children's Schur complements. The previous front, when it is a
        // child, left its complement in its own front (`prev_front`, lower triangle of the
        // trailing block); the others copied theirs out, packed.
        for ci in t.child_ptr[s]..t.child_ptr[s + 1] {
            let c = t.children[ci];
            let contribution = contribution_of(c);
            self.positions.clear();
            self.positions
                .extend(contribution.rows.iter().map(|&r| self.local[r]));
            let len = contribution.rows.len();
            let in_place = t.in_place[c];
            debug_assert!(!in_place || c + 1 == s);
            let (cm, cp) = (self.fronts[c].m, self.fronts[c].npiv);
            let mut start = 0;
            for b in 0..len {
                let column = &mut self.front[self.positions[b] * m..];
                let values = if in_place {
                    let col = (cp + b) * cm;
                    &self.prev_front[col + cp + b..col + cm]
                } else {
                    &contribution.values[start..start + len - b]
                };
                for (&ia, &x) in self.positions[b..].iter().zip(values) {
                    column[ia] += x;
                }
                start += len - b;
            }
        }
        let is_root = t.parent[s].is_none();
        let Some(npiv) = self.partial_factor(m, p, is_root, u) else {
            return false;
        };
        // Store the factor columns and pass the Schur complement up.
        let d_start = self.d_diag.len() - npiv;
        self.fronts[s] = FrontFactor {
            rows_start: self.rows.len(),
            m,
            npiv,
            l_start: self.l.len(),
            d_start,
            worker: id,
        };
        self.rows.extend_from_slice(&self.front_rows);
        for j in 0..npiv {
            self.l
                .extend_from_slice(&self.front[j * m + j + 1..(j + 1) * m]);
        }
        let len = m - npiv;
        let mut contribution = std::mem::take(&mut self.contributions[s]);
        contribution.rows.clear();
        contribution
            .rows
            .extend_from_slice(&self.front_rows[npiv..]);
        contribution.delayed = p - npiv;
        contribution.values.clear();
        // Postorder puts a front's last child right before it: then the complement stays in
        // this front, which becomes `prev_front`.
        let in_place = t.in_place[s];
        if !in_place {
            for b in 0..len {
                let col = (npiv + b) * m;
                contribution
                    .values
                    .extend_from_slice(&self.front[col + npiv + b..col + m]);
            }
        }
        self.contributions[s] = contribution;
        if in_place {
            std::mem::swap(&mut self.front, &mut self.prev_front);
        }
        self.delayed_pivots += p - npiv;
        true
    }

    /// Eliminates pivots from the first `p` (fully summed) columns of the `m x m` front, with
    /// symmetric interchanges among them; returns how many it eliminated (the rest are delayed),
    /// or None on a zero pivot. A root front must eliminate all `p`, taking the best pivot
    /// left when none passes the threshold.
    #[inline(always)]
    pub(super) fn partial_factor(
        &mut self,
        m: usize,
        p: usize,
        is_root: bool,
        u: f64,
    ) -> Option<usize> {
        // Pivots are sought in panels of the fully-summed columns: eliminating one updates only
        // its panel's columns (all their rows), and the columns after the panel get the
        // panel's update at once as a matrix product. Interchanges stay inside the panel; in
        // lower-triangle storage they then touch no column after it. Candidates that fail
        // stay at the front of the next panel, which takes `PANEL` more columns.
        const PANEL: usize = 32;
        let (mut k, mut pe) = (0, 0);
        while k < p {
            let k0 = k;
            pe = (pe + PANEL).min(p);
            // Passes over the panel's candidates: one that fails is tested again only in the
            // next pass (the eliminations may have changed it).
            let (mut next, mut found_in_pass) = (k, false);
            // Pivots `pending..k` are eliminated, but their updates of the columns after
            // them wait to be applied together (see `apply_pending`), except in the column
            // tested next. That is the common case: column k passes as a 1x1 pivot, needing
            // no interchange, so only column k must be up to date for its test. Otherwise the
            // pending updates are applied first, and the general test follows.
            let mut pending = k;
            self.pending_w.resize(PENDING_PIVOTS * m, 0.0);
            while k < pe {
                next = next.max(k);
                if next == pe {
                    if !found_in_pass {
                        break;
                    }
                    (next, found_in_pass) = (k, false);
                    continue;
                }
                if next == k && self.pending_pivots > 0 {
                    self.apply_pending(m, pending, k, k);
                    if self.passes_as_one(m, k, u) {
                        self.eliminate_one_pending(m, pe, k, k - pending);
                        k += 1;
                        found_in_pass = true;
                        if k - pending == self.pending_pivots {
                            self.flush_pending(m, pe, pending, k, k);
                            pending = k;
                        }
                        continue;
                    }
                    self.flush_pending(m, pe, pending, k, k + 1);
                    pending = k;
                }
                match self.test_pivot(m, pe, k, next, u) {
                    Some(pivot) => {
                        k = self.apply_pivot(m, pe, k, pivot);
                        pending = k;
                        found_in_pass = true;
                    }
                    None => next += 1,
                }
            }
            debug_assert!(pending == k || k == pe);
            if k < pe && pe == p {
                // Every candidate failed: delay them, unless this is a root.
                if !is_root {
                    self.trailing_update(m, pe, k0, k);
                    break;
                }
                while k < p {
                    let pivot = self.best_pivot(m, p, k)?;
                    k = self.apply_pivot(m, p, k, pivot);
                }
            }
            self.trailing_update(m, pe, k0, k);
        }
        Some(k)
    }

    /// Whether column `k` (up to date) passes as a 1x1 pivot at step `k`: the first test of
    /// [`Worker::test_pivot`] for `c = k`, which reads column `k` only, and needs only its
    /// largest entry (not the row where it is).
    #[inline(always)]
    pub(super) fn passes_as_one(&self, m: usize, k: usize, u: f64) -> bool {
        let d = self.at(m, k, k);
        let gamma = norm_inf(&self.front[k * m + k + 1..(k + 1) * m]);
        is_pivot(d) && d.abs() >= u * gamma
    }

    /// [`Worker::eliminate_one`] without the update of the fully-summed columns after `k`:
    /// its multipliers go to slot `slot` of the pending ones instead.
    #[inline(always)]
    pub(super) fn eliminate_one_pending(&mut self, m: usize, p: usize, k: usize, slot: usize) {
        let f = &mut self.front;
        let d = f[k + k * m];
        self.pending_w[slot * m + k + 1..slot * m + p]
            .copy_from_slice(&f[k * m + k + 1..k * m + p]);
        let inv = 1.0 / d;
        for x in &mut f[k * m + k + 1..(k + 1) * m] {
            *x *= inv;
        }
        self.d_diag.push(d);
        self.d_off.push(0.0);
    }

    /// Applies the pending pivots' updates to the columns `start..p`.
    #[inline(always)]
    pub(super) fn flush_pending(
        &mut self,
        m: usize,
        p: usize,
        from: usize,
        to: usize,
        start: usize,
    ) {
        if from < to {
            for j in start..p {
                self.apply_pending(m, from, to, j);
            }
        }
    }

    /// Applies the updates of the pending pivots `from..to` (1x1, in slots `0..to - from`) to
    /// column `j` (rows `j..m`) in one pass: each entry gets the same subtractions, in the
    /// same order, as from one [`Worker::eliminate_one`] after the other, so the factor is
    /// the same to the bit.
    #[inline(always)]
    pub(super) fn apply_pending(&mut self, m: usize, from: usize, to: usize, j: usize) {
        let (head, tail) = self.front.split_at_mut(j * m);
        let x = &mut tail[j..m];
        let mut ls: [&[f64]; PENDING_PIVOTS] = [&[]; PENDING_PIVOTS];
        let mut ws = [0.0; PENDING_PIVOTS];
        let mut n = 0;
        for t in 0..to - from {
            let w = self.pending_w[t * m + j];
            // A zero multiplier is skipped, as `eliminate_one` skips it.
            if w != 0.0 {
                let col = (from + t) * m;
                ls[n] = &head[col + j..col + m];
                ws[n] = w;
                n += 1;
            }
        }
        match n {
            0 => {}
            1 => subtract_products::<1>(x, [ls[0]], [ws[0]]),
            2 => subtract_products::<2>(x, [ls[0], ls[1]], [ws[0], ws[1]]),
            3 => subtract_products::<3>(x, [ls[0], ls[1], ls[2]], [ws[0], ws[1], ws[2]]),
            _ => subtract_products::<4>(x, [ls[0], ls[1], ls[2], ls[3]], ws),
        }
    }

    /// Moves the pivot to position `k` (and `k + 1`) and eliminates it; returns the next `k`.
    #[inline(always)]
    pub(super) fn apply_pivot(&mut self, m: usize, p: usize, k: usize, pivot: Pivot) -> usize {
        match pivot {
            Pivot::One(c) => {
                self.swap(m, k, c);
                self.eliminate_one(m, p, k);
                k + 1
            }
            Pivot::Two(c, r) => {
                self.swap(m, k, c);
                // `r` may have been the row swapped out of position k.
                let r = if r == k { c } else { r };
                self.swap(m, k + 1, r);
                self.eliminate_two(m, p, k);
                k + 2
            }
        }
    }

    /// The update of the columns after a panel (`pe..m`) by its pivots `k0..k1`: `A₂₂ -= L₂ D
    /// L₂ᵀ`, as one matrix product (the bulk of the flops, so faer's kernel).
    #[inline(always)]
    pub(super) fn trailing_update(&mut self, m: usize, pe: usize, k0: usize, k1: usize) {
        let (p, rest, npiv) = (pe, m - pe, k1 - k0);
        if npiv == 0 || rest == 0 {
            return;
        }
        let d_start = self.d_diag.len() - npiv;
        // W = L₂ D, column by column (a 2x2 block mixes its two columns).
        // Every entry is written below: no zeroing.
        if self.work.len() < rest * npiv {
            self.work.resize(rest * npiv, 0.0);
        }
        let work = &mut self.work[..rest * npiv];
        let mut t = 0;
        while t < npiv {
            let (a, b) = (self.d_diag[d_start + t], self.d_off[d_start + t]);
            let k = k0 + t;
            if b == 0.0 {
                for i in 0..rest {
                    work[i + t * rest] = a * self.front[p + i + k * m];
                }
                t += 1;
            } else {
                let c = self.d_diag[d_start + t + 1];
                for i in 0..rest {
                    let (l1, l2) = (self.front[p + i + k * m], self.front[p + i + (k + 1) * m]);
                    work[i + t * rest] = a * l1 + b * l2;
                    work[i + (t + 1) * rest] = b * l1 + c * l2;
                }
                t += 2;
            }
        }
        let (left, right) = self.front[..m * m].split_at_mut(p * m);
        let l2 = MatRef::from_column_major_slice(&left[k0 * m..k1 * m], m, npiv).subrows(p, rest);
        let w = MatRef::from_column_major_slice(&self.work[..rest * npiv], rest, npiv);
        let c = MatMut::from_column_major_slice_mut(right, m, rest).subrows_mut(p, rest);
        matmul(
            c,
            BlockStructure::TriangularLower,
            Accum::Add,
            l2,
            BlockStructure::Rectangular,
            w.transpose(),
            BlockStructure::Rectangular,
            -1.0,
            Par::Seq,
        );
    }

    #[inline(always)]
    pub(super) fn at(&self, m: usize, i: usize, j: usize) -> f64 {
        self.front[i.max(j) + i.min(j) * m]
    }

    /// Largest |entry| of active column `c` (rows `k..m`, `c < p`) off the diagonal, excluding
    /// row `skip`, and the fully-summed row (in `k..p`) where it is largest.
    #[inline(always)]
    pub(super) fn column_max(
        &self,
        m: usize,
        p: usize,
        k: usize,
        c: usize,
        skip: usize,
    ) -> (f64, usize) {
        let (gamma, arg, _) = self.column_max_parts(m, p, k, c, skip);
        (gamma, arg)
    }

    /// [`Multifrontal::column_max`], and also the column's largest |entry| without the row
    /// it returns (what the 2x2 test needs next).
    #[inline(always)]
    pub(super) fn column_max_parts(
        &self,
        m: usize,
        p: usize,
        k: usize,
        c: usize,
        skip: usize,
    ) -> (f64, usize, f64) {
        debug_assert!(c < p);
        // The largest and second largest fully-summed entries (the largest's row is `arg`).
        let (mut arg, mut arg_val, mut second) = (usize::MAX, 0.0f64, 0.0f64);
        let mut visit = |i: usize, v: f64| {
            if i != skip {
                if v > arg_val {
                    second = arg_val;
                    arg_val = v;
                    arg = i;
                } else {
                    second = second.max(v);
                }
            }
        };
        // Above the diagonal, column c is row c of the lower storage (strided); below, it is
        // contiguous. Rows from p on are no 2x2 partners: their maximum alone is wanted, in a
        // loop that vectorises (the pivot tests are a large part of the factorisation).
        for i in k..c {
            visit(i, self.front[c + i * m].abs());
        }
        let column = &self.front[c * m..(c + 1) * m];
        for (i, v) in column[c + 1..p].iter().enumerate() {
            visit(c + 1 + i, v.abs());
        }
        let rest = &column[p..];
        let rest_max = if (p..m).contains(&skip) {
            norm_inf(&rest[..skip - p]).max(norm_inf(&rest[skip - p + 1..]))
        } else {
            norm_inf(rest)
        };
        (arg_val.max(rest_max), arg, second.max(rest_max))
    }

    /// Whether fully-summed column `c` gives an acceptable pivot at step `k`: a 1x1 pivot with
    /// `|a_cc| >= u γ_c`, or else a 2x2 pivot with the column's largest fully-summed entry
    /// that passes Duff and Reid's test `|P⁻¹| (γ_c, γ_r)ᵀ <= (1/u, 1/u)ᵀ`.
    #[inline(always)]
    pub(super) fn test_pivot(
        &self,
        m: usize,
        p: usize,
        k: usize,
        c: usize,
        u: f64,
    ) -> Option<Pivot> {
        let d = self.at(m, c, c);
        let (gamma, r, gc) = self.column_max_parts(m, p, k, c, usize::MAX);
        if is_pivot(d) && d.abs() >= u * gamma {
            return Some(Pivot::One(c));
        }
        if r == usize::MAX {
            return None;
        }
        let (a, b, e) = (d, self.at(m, r, c), self.at(m, r, r));
        let det = a * e - b * b;
        if !is_pivot(det) {
            return None;
        }
        let gr = self.column_max(m, p, k, r, c).0;
        ((e.abs() * gc + b.abs() * gr) * u <= det.abs()
            && (b.abs() * gc + a.abs() * gr) * u <= det.abs())
        .then_some(Pivot::Two(c, r))
    }

    /// At a root, where nothing passes the threshold: the largest non-zero diagonal entry, or
    /// failing that the largest 2x2 block; None if the remaining block is zero (singular).
    #[inline(always)]
    pub(super) fn best_pivot(&self, m: usize, p: usize, k: usize) -> Option<Pivot> {
        let best = (k..p).max_by(|&a, &b| {
            let (x, y) = (self.at(m, a, a).abs(), self.at(m, b, b).abs());
            x.total_cmp(&y)
        })?;
        let d = self.at(m, best, best);
        if is_pivot(d) {
            return Some(Pivot::One(best));
        }
        for c in k..p {
            let (_, r) = self.column_max(m, p, k, c, usize::MAX);
            if r != usize::MAX {
                let (a, b, e) = (self.at(m, c, c), self.at(m, r, c), self.at(m, r, r));
                if is_pivot(a * e - b * b) {
                    return Some(Pivot::Two(c, r));
                }
            }
        }
        None
    }

    /// Symmetric interchange of rows and columns `a` and `b` of the front (lower storage),
    /// including the `L` columns already computed, and of the front's row indices.
    #[inline(always)]
    pub(super) fn swap(&mut self, m: usize, a: usize, b: usize) {
        if a == b {
            return;
        }
        let (p, q) = (a.min(b), a.max(b));
        let f = &mut self.front;
        for j in 0..p {
            f.swap(p + j * m, q + j * m);
        }
        for j in p + 1..q {
            f.swap(j + p * m, q + j * m);
        }
        for i in q + 1..m {
            f.swap(i + p * m, i + q * m);
        }
        f.swap(p + p * m, q + q * m);
        self.front_rows.swap(p, q);
    }

    /// Eliminates the 1x1 pivot at `k`: column `k` becomes `L`'s, and the other fully-summed
    /// columns (`..p`) are updated; the rest waits for [`Multifrontal::trailing_update`].
    #[inline(always)]
    pub(super) fn eliminate_one(&mut self, m: usize, p: usize, k: usize) {
        let f = &mut self.front;
        let d = f[k + k * m];
        self.work.clear();
        self.work.extend_from_slice(&f[k + k * m..(k + 1) * m]);
        let inv = 1.0 / d;
        for x in &mut f[k * m + k + 1..(k + 1) * m] {
            *x *= inv;
        }
        for j in k + 1..p {
            let wj = self.work[j - k];
            if wj == 0.0 {
                continue;
            }
            let (head, tail) = f.split_at_mut(j * m);
            let lk = &head[k * m + j..(k + 1) * m];
            for (x, &l) in tail[j..m].iter_mut().zip(lk) {
                *x -= l * wj;
            }
        }
        self.d_diag.push(d);
        self.d_off.push(0.0);
    }

    /// Eliminates the 2x2 pivot at `k, k + 1`, updating the fully-summed columns as
    /// [`Multifrontal::eliminate_one`].
    #[inline(always)]
    pub(super) fn eliminate_two(&mut self, m: usize, p: usize, k: usize) {
        let f = &mut self.front;
        let (a, b, c) = (f[k + k * m], f[k + 1 + k * m], f[k + 1 + (k + 1) * m]);
        let det = a * c - b * b;
        self.work.clear();
        self.work.extend_from_slice(&f[k * m..(k + 1) * m]);
        self.work2.clear();
        self.work2.extend_from_slice(&f[(k + 1) * m..(k + 2) * m]);
        for i in k + 2..m {
            let (w1, w2) = (self.work[i], self.work2[i]);
            f[i + k * m] = (w1 * c - w2 * b) / det;
            f[i + (k + 1) * m] = (w2 * a - w1 * b) / det;
        }
        // The 2x2 block lives in D; L's diagonal block is the identity.
        f[k + 1 + k * m] = 0.0;
        for j in k + 2..p {
            let (w1, w2) = (self.work[j], self.work2[j]);
            if w1 == 0.0 && w2 == 0.0 {
                continue;
            }
            let (head, tail) = f.split_at_mut(j * m);
            let l1 = &head[k * m + j..(k + 1) * m];
            let l2 = &head[(k + 1) * m + j..(k + 2) * m];
            for ((x, &a), &b) in tail[j..m].iter_mut().zip(l1).zip(l2) {
                *x -= a * w1 + b * w2;
            }
        }
        self.d_diag.push(a);
        self.d_off.push(b);
        self.d_diag.push(c);
        self.d_off.push(0.0);
    }
}

/// At most this many eliminated pivots wait to update the panel together.
pub(super) const PENDING_PIVOTS: usize = 4;

/// `x_i ← (…((x_i − l₀ᵢ w₀) − l₁ᵢ w₁) …) − l_{N−1,i} w_{N−1}` for every `i`.
#[inline(always)]
pub(super) fn subtract_products<const N: usize>(x: &mut [f64], ls: [&[f64]; N], ws: [f64; N]) {
    let len = x.len();
    let ls = ls.map(|l| &l[..len]);
    for i in 0..len {
        let mut v = x[i];
        for t in 0..N {
            v -= ls[t][i] * ws[t];
        }
        x[i] = v;
    }
}
