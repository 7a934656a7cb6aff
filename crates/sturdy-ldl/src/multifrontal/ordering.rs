use super::*;

/// Groups `(key, value)` pairs by key (`key < keys`), stably: returns `ptr` and `values` with
/// the values of key `k` at `values[ptr[k]..ptr[k + 1]]`, in the order they came. A counting
/// sort: the analysis builds its sparse structures with it instead of a vector per key.
pub(crate) fn bucket<T: Copy + Default>(
    keys: usize,
    pairs: impl Iterator<Item = (usize, T)> + Clone,
) -> (Vec<usize>, Vec<T>) {
    let mut ptr = vec![0usize; keys + 1];
    for (k, _) in pairs.clone() {
        ptr[k + 1] += 1;
    }
    for k in 0..keys {
        ptr[k + 1] += ptr[k];
    }
    let mut next = ptr.clone();
    let mut values = vec![T::default(); ptr[keys]];
    for (k, v) in pairs {
        values[next[k]] = v;
        next[k] += 1;
    }
    (ptr, values)
}

/// A fill-reducing order for a KKT matrix that keeps each constraint row next to a variable of
/// it. A constraint row has a zero diagonal: ordered on its own, as AMD does with a row of few
/// entries, it is a zero pivot wherever it lands first and must be delayed. Here each constraint
/// is matched with a distinct variable of its row (greedily, fewest entries first), each pair is
/// one node of the graph that AMD orders, and the pair is put back as variable then constraint:
/// once the variable is eliminated, the constraint's pivot is no longer zero, and when the
/// variable's is, the two make a 2x2 pivot in the same or the parent front.
/// Returns the permutation (forward: new to old; inverse).
pub(super) fn saddle_point_order(
    n: usize,
    n_primal: usize,
    col_ptr: &[usize],
    row_idx: &[usize],
    diagonal_given: &[bool],
) -> Result<(Vec<usize>, Vec<usize>), KktError> {
    // Variables of each constraint row, and the number of entries of each index.
    let mut degree = vec![0usize; n];
    let mut row_vars: Vec<Vec<usize>> = vec![Vec::new(); n - n_primal.min(n)];
    // A variable without a Hessian diagonal entry in the pattern (one that enters only
    // linearly, as accelerations do in inverse dynamics) has a zero pivot unless a bound's
    // barrier term or δ_w fills it: it needs a partner constraint most.
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            if r != c {
                degree[r] += 1;
                degree[c] += 1;
            }
            if r >= n_primal && c < n_primal {
                row_vars[r - n_primal].push(c);
            }
        }
    }
    let mut partner = vec![usize::MAX; n];
    let mut constraints: Vec<usize> = (n_primal..n).collect();
    constraints.sort_by_key(|&r| degree[r]);
    for r in constraints {
        let best = row_vars[r - n_primal]
            .iter()
            .copied()
            .filter(|&v| partner[v] == usize::MAX)
            .min_by_key(|&v| (diagonal_given[v], degree[v]));
        if let Some(v) = best {
            partner[v] = r;
            partner[r] = v;
        }
    }
    // The compressed graph: one node per pair or unpaired index.
    let mut node_of = vec![usize::MAX; n];
    let mut members: Vec<(usize, usize)> = Vec::new();
    for i in 0..n {
        if node_of[i] != usize::MAX {
            continue;
        }
        let node = members.len();
        node_of[i] = node;
        match partner[i] {
            usize::MAX => members.push((i, usize::MAX)),
            j => {
                node_of[j] = node;
                // Variable first.
                members.push((i.min(j), i.max(j)));
            }
        }
    }
    let nn = members.len();
    let mut cols: Vec<Vec<usize>> = vec![Vec::new(); nn];
    for c in 0..n {
        for &r in &row_idx[col_ptr[c]..col_ptr[c + 1]] {
            let (a, b) = (node_of[r], node_of[c]);
            if a != b {
                cols[a.min(b)].push(a.max(b));
            }
        }
    }
    let mut c_ptr = vec![0usize];
    let mut c_row = Vec::new();
    for (j, col) in cols.iter_mut().enumerate() {
        col.push(j);
        col.sort_unstable();
        col.dedup();
        c_row.extend_from_slice(col);
        c_ptr.push(c_row.len());
    }
    let graph = SymbolicSparseColMatRef::new_checked(nn, nn, &c_ptr, None, &c_row);
    let (mut node_fwd, mut node_inv) = (vec![0usize; nn], vec![0usize; nn]);
    let mut mem = MemBuffer::new(amd::order_scratch::<usize>(nn, c_row.len()));
    amd::order(
        &mut node_fwd,
        &mut node_inv,
        graph,
        amd::Control::default(),
        MemStack::new(&mut mem),
    )
    .map_err(|e| KktError::Symbolic(format!("{e:?}")))?;
    let mut forward = Vec::with_capacity(n);
    for &node in &node_fwd {
        let (a, b) = members[node];
        forward.push(a);
        if b != usize::MAX {
            forward.push(b);
        }
    }
    let mut inverse = vec![0; n];
    for (new, &old) in forward.iter().enumerate() {
        inverse[old] = new;
    }
    Ok((forward, inverse))
}
