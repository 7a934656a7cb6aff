/// Supernodes are merged into their parent while the merged one has at most this many
/// columns (MA57's `NEMIN` plays the same part).
pub(super) const AMALGAMATE_PIVOTS: usize = 16;

/// The parent of each supernode in the assembly tree: the supernode owning the first row of
/// its pattern.
pub(super) fn supernode_parents(
    n: usize,
    sn_begin: &[usize],
    sn_pattern_ptr: &[usize],
    sn_pattern: &[usize],
) -> Vec<Option<usize>> {
    let ns = sn_begin.len() - 1;
    let mut sn_of_col = vec![0; n];
    for s in 0..ns {
        sn_of_col[sn_begin[s]..sn_begin[s + 1]].fill(s);
    }
    (0..ns)
        .map(|s| {
            sn_pattern[sn_pattern_ptr[s]..sn_pattern_ptr[s + 1]]
                .first()
                .map(|&r| sn_of_col[r])
        })
        .collect()
}

/// Relaxed amalgamation: merges small supernodes into their parents, so that the saddle-point
/// order's many fronts of one variable-constraint pair become fronts of several pivots. A
/// merged front has explicit zeros (the child's columns get the parent's whole pattern), but
/// the assembly, the copies and the pivot search per pivot shrink with the number of fronts,
/// and those dominate on small fronts. A merged child need not be the parent's last child: the
/// columns are renumbered in a postorder of the merged tree (any postorder of the elimination
/// tree gives the same fill).
///
/// Takes the ordering (`forward`: new to old) and the supernodes in it; returns the new
/// ordering (forward, inverse) and the merged supernodes in it.
#[allow(clippy::type_complexity)]
pub(super) fn amalgamate(
    forward: &[usize],
    sn_begin: &[usize],
    sn_pattern_ptr: &[usize],
    sn_pattern: &[usize],
    parent: &[Option<usize>],
    max_pivots: usize,
) -> (Vec<usize>, Vec<usize>, Vec<usize>, Vec<usize>, Vec<usize>) {
    let ns = sn_begin.len() - 1;
    let n = forward.len();
    // group[s]: the supernode whose group s was merged into (the group's top). Children come
    // before parents, so a group is complete when its top's parent is considered.
    let mut top: Vec<usize> = (0..ns).collect();
    let mut pivots: Vec<usize> = (0..ns).map(|s| sn_begin[s + 1] - sn_begin[s]).collect();
    pub(super) fn find(top: &mut [usize], mut s: usize) -> usize {
        while top[s] != s {
            top[s] = top[top[s]];
            s = top[s];
        }
        s
    }
    for s in 0..ns {
        let Some(p) = parent[s] else { continue };
        let (gs, gp) = (find(&mut top, s), find(&mut top, p));
        if pivots[gs] + pivots[gp] <= max_pivots {
            top[gs] = gp;
            pivots[gp] += pivots[gs];
        }
    }
    let group: Vec<usize> = (0..ns).map(|s| find(&mut top, s)).collect();
    // The merged tree, and a postorder of it (roots in their order, children in theirs).
    let mut kids: Vec<Vec<usize>> = vec![Vec::new(); ns];
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); ns];
    let mut roots = Vec::new();
    for s in 0..ns {
        members[group[s]].push(s);
        if group[s] == s {
            match parent[s] {
                Some(p) => kids[group[p]].push(s),
                None => roots.push(s),
            }
        }
    }
    let mut post = Vec::new();
    let mut stack: Vec<(usize, usize)> = Vec::new();
    for &r in &roots {
        stack.push((r, 0));
        while let Some((g, i)) = stack.pop() {
            if i < kids[g].len() {
                stack.push((g, i + 1));
                stack.push((kids[g][i], 0));
            } else {
                post.push(g);
            }
        }
    }
    // Renumber: each group's columns, its members in their old order, groups in postorder.
    let mut new_of_old = vec![0; n];
    let mut new_begin = vec![0];
    let mut next = 0;
    for &g in &post {
        for &s in &members[g] {
            for c in sn_begin[s]..sn_begin[s + 1] {
                new_of_old[c] = next;
                next += 1;
            }
        }
        new_begin.push(next);
    }
    // A group's pattern is its top's: a child's rows lie in its parent's columns and pattern.
    let mut new_ptr = vec![0];
    let mut new_pattern = Vec::new();
    for &g in &post {
        let start = new_pattern.len();
        new_pattern.extend(
            sn_pattern[sn_pattern_ptr[g]..sn_pattern_ptr[g + 1]]
                .iter()
                .map(|&r| new_of_old[r]),
        );
        new_pattern[start..].sort_unstable();
        new_ptr.push(new_pattern.len());
    }
    let mut new_forward = vec![0; n];
    for old in 0..n {
        new_forward[new_of_old[old]] = forward[old];
    }
    let mut new_inverse = vec![0; n];
    for (new, &orig) in new_forward.iter().enumerate() {
        new_inverse[orig] = new;
    }
    (new_forward, new_inverse, new_begin, new_ptr, new_pattern)
}
