use super::front::PENDING_PIVOTS;
use super::*;

/// A random saddle-point pattern (lower triangle, CSC, diagonal present).
fn random_pattern(seed: u64, nx: usize, nc: usize) -> (Vec<usize>, Vec<usize>, Vec<bool>) {
    let mut state = seed;
    let mut next = |k: usize| {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 33) as usize) % k
    };
    let n = nx + nc;
    let mut cols: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
    for i in 0..nx {
        let j = next(nx);
        cols[i.min(j)].push(i.max(j));
    }
    for k in 0..nc {
        for _ in 0..3 {
            cols[next(nx)].push(nx + k);
        }
    }
    let (mut ptr, mut rows) = (vec![0], Vec::new());
    for c in &mut cols {
        c.sort_unstable();
        c.dedup();
        rows.extend_from_slice(c);
        ptr.push(rows.len());
    }
    let given = (0..n).map(|i| i < nx).collect();
    (ptr, rows, given)
}

/// The factor and the solves are the same, to the bit, whatever the number of parallel
/// workers: each front's arithmetic does not depend on who factors it or solves with it
/// (200 patterns and up to 6 workers: with 20 and up to 3, a parallel forward solve
/// that replayed the subtrees' updates of the top's rows in the wrong order
/// went unnoticed). The values make the
/// primal block indefinite, so that pivots are delayed, also across workers' subtrees.
/// Nor does the factor depend on how many eliminated pivots wait to update their panel
/// together (0, each at once, is the reference).
#[test]
fn parallel_subtrees_and_pending_updates_give_the_sequential_factor_bit_for_bit() {
    let mut parallel_runs = 0;
    for seed in 0..200u64 {
        let (nx, nc) = (
            300 + (seed as usize * 37) % 200,
            80 + (seed as usize * 11) % 60,
        );
        let n = nx + nc;
        let (ptr, rows, given) = random_pattern(seed, nx, nc);
        let mut state = seed + 17;
        let mut uniform = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let values: Vec<f64> = (0..n)
            .flat_map(|c| rows[ptr[c]..ptr[c + 1]].iter().map(move |&r| (r, c)))
            .map(|(r, c)| match (r == c, c < nx) {
                (true, true) => 2.5 * uniform() - 0.5,
                (true, false) => 0.0,
                _ => 2.0 * uniform() - 1.0,
            })
            .collect();
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut mf = Multifrontal::analyze(n, &ptr, &rows, Some(nx), &given, 0.1).unwrap();
        let mut run = |workers: usize, pending: usize| {
            mf.set_workers(workers, 0.0, 0);
            mf.set_pending_pivots(pending);
            let parallel = !mf.tree.schedule.parallel.is_empty();
            let inertia = mf.factorize(&values);
            let mut x = rhs.clone();
            // And two right-hand sides in one pass, the second the first's reverse.
            let (mut x1, mut x2) = (rhs.clone(), rhs.iter().rev().copied().collect::<Vec<_>>());
            if inertia.zero == 0 {
                mf.solve(&mut x);
                mf.solve_two(&mut x1, &mut x2);
            }
            let bits: Vec<u64> = [x, x1, x2].concat().iter().map(|v| v.to_bits()).collect();
            (parallel, inertia, mf.delayed_pivots(), bits)
        };
        // One thread, each pivot updating its panel at once: the reference.
        let (_, inertia, delayed, x) = run(0, 0);
        for (workers, pending) in [
            (0, 1),
            (0, 2),
            (0, PENDING_PIVOTS),
            (2, 0),
            (3, 3),
            (4, PENDING_PIVOTS),
            (6, PENDING_PIVOTS),
        ] {
            let (parallel, p_inertia, p_delayed, p_x) = run(workers, pending);
            parallel_runs += usize::from(parallel);
            assert_eq!(p_inertia.zero == 0, inertia.zero == 0, "seed {seed}");
            if inertia.zero == 0 {
                assert_eq!(p_inertia, inertia, "seed {seed}, {workers} workers");
                assert_eq!(p_delayed, delayed, "seed {seed}, {workers} workers");
                assert!(p_x == x, "seed {seed}, {workers} workers: solutions differ");
            }
        }
    }
    // The patterns have independent subtrees: most runs were parallel ones.
    assert!(
        parallel_runs >= 600,
        "only {parallel_runs} of 800 parallel runs were parallel"
    );
}

#[test]
fn amalgamation_keeps_a_valid_assembly_tree() {
    for seed in 0..50 {
        let (nx, nc) = (30 + (seed as usize * 7) % 90, 10 + (seed as usize * 3) % 30);
        let (ptr, rows, given) = random_pattern(seed, nx, nc);
        let mf = Multifrontal::analyze(nx + nc, &ptr, &rows, Some(nx), &given, 1e-8).unwrap();
        let ns = mf.tree.sn_begin.len() - 1;
        assert_eq!(mf.tree.sn_begin[ns], nx + nc);
        for s in 0..ns {
            let pattern =
                &mf.tree.sn_pattern[mf.tree.sn_pattern_ptr[s]..mf.tree.sn_pattern_ptr[s + 1]];
            // Sorted, below the supernode's columns.
            assert!(pattern.windows(2).all(|w| w[0] < w[1]), "seed {seed}");
            assert!(pattern.iter().all(|&r| r >= mf.tree.sn_begin[s + 1]));
            // A parent after its child (a postorder), and the child's rows in the
            // parent's columns and pattern: what the extend-add relies on.
            if let Some(p) = mf.tree.parent[s] {
                assert!(p > s);
                let (pb, pe) = (mf.tree.sn_begin[p], mf.tree.sn_begin[p + 1]);
                let pp =
                    &mf.tree.sn_pattern[mf.tree.sn_pattern_ptr[p]..mf.tree.sn_pattern_ptr[p + 1]];
                assert!(
                    pattern
                        .iter()
                        .all(|r| (pb..pe).contains(r) || pp.contains(r)),
                    "seed {seed}: supernode {s}'s rows outside its parent {p}"
                );
            }
        }
        // Every original entry lies in some front: its column's supernode holds its row.
        let mut sn_of = vec![0; nx + nc];
        for s in 0..ns {
            sn_of[mf.tree.sn_begin[s]..mf.tree.sn_begin[s + 1]].fill(s);
        }
        for col in 0..nx + nc {
            let s = sn_of[col];
            let pattern =
                &mf.tree.sn_pattern[mf.tree.sn_pattern_ptr[s]..mf.tree.sn_pattern_ptr[s + 1]];
            for &r in &mf.tree.a_row[mf.tree.a_col_ptr[col]..mf.tree.a_col_ptr[col + 1]] {
                assert!(
                    r < mf.tree.sn_begin[s + 1] || pattern.contains(&r),
                    "seed {seed}"
                );
            }
        }
        // Supernodes were merged: these sparse random patterns have fundamental supernodes
        // of one or two columns, and the merged fronts average more than four.
        assert!(
            4 * ns < nx + nc,
            "seed {seed}: {ns} fronts for order {}",
            nx + nc
        );
    }
}
