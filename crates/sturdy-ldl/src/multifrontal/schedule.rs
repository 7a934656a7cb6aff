use super::*;

/// Below this many flops a factorisation stays on one thread: forking costs tens of
/// microseconds, a factorisation of 1e6 flops about 0.3 ms.
pub(super) const MIN_PARALLEL_FLOPS: f64 = 1e6;

/// Below this many entries the equilibration's sweeps stay on one thread (a sweep takes about
/// 3 ns an entry).
pub(super) const MIN_PARALLEL_ENTRIES: usize = 20_000;

impl Schedule {
    /// Maps subtrees to `workers` workers (Geist and Ng's layer search, "Task scheduling for
    /// parallel sparse Cholesky factorization", 1989): starting from the roots, the heaviest
    /// subtree of the layer is replaced by its children (its own front joins the top) until
    /// the estimated time, the largest worker's load plus the top's, stops improving; each
    /// layer is spread over the workers heaviest first. A chain-like tree (a trajectory's)
    /// has a heavy path, and the search walks down it to where two large branches split.
    /// With fewer than two workers, or no gain, everything is the top's.
    pub(super) fn new(
        parent: &[Option<usize>],
        child_ptr: &[usize],
        children: &[usize],
        flops: &[f64],
        workers: usize,
    ) -> Schedule {
        let ns = flops.len();
        let sequential = Schedule {
            parallel: Vec::new(),
            top: (0..ns).collect(),
        };
        if workers < 2 {
            return sequential;
        }
        let mut subtree = flops.to_vec();
        let mut first = (0..ns).collect::<Vec<_>>();
        for s in 0..ns {
            if let Some(p) = parent[s] {
                subtree[p] += subtree[s];
                first[p] = first[p].min(first[s]);
            }
        }
        let total: f64 = flops.iter().sum();
        // Heaviest first onto the least loaded worker.
        let spread = |layer: &[usize]| {
            let mut sorted = layer.to_vec();
            sorted.sort_by(|&a, &b| subtree[b].total_cmp(&subtree[a]).then(a.cmp(&b)));
            let mut bins: Vec<(f64, Vec<usize>)> = vec![(0.0, Vec::new()); workers];
            for r in sorted {
                let bin = (0..workers)
                    .min_by(|&a, &b| bins[a].0.total_cmp(&bins[b].0))
                    .unwrap_or(0);
                bins[bin].0 += subtree[r];
                bins[bin].1.push(r);
            }
            bins
        };
        let mut layer: Vec<usize> = (0..ns).filter(|&s| parent[s].is_none()).collect();
        let mut top_flops = 0.0;
        let (mut best_time, mut best_layer) = (total, None);
        for _ in 0..ns {
            let load = spread(&layer).iter().map(|b| b.0).fold(0.0, f64::max);
            if load + top_flops < best_time {
                (best_time, best_layer) = (load + top_flops, Some(layer.clone()));
            }
            let Some(i) =
                (0..layer.len()).max_by(|&a, &b| subtree[layer[a]].total_cmp(&subtree[layer[b]]))
            else {
                break;
            };
            let heaviest = layer[i];
            let kids = &children[child_ptr[heaviest]..child_ptr[heaviest + 1]];
            // Splitting further cannot gain much once the heaviest is a small share.
            if kids.is_empty() || subtree[heaviest] < total / (8 * workers) as f64 {
                break;
            }
            top_flops += flops[heaviest];
            layer.swap_remove(i);
            layer.extend_from_slice(kids);
        }
        // Not worth a fork unless it saves a tenth.
        let Some(layer) = best_layer.filter(|_| best_time < 0.9 * total) else {
            return sequential;
        };
        let mut in_subtree = vec![false; ns];
        let parallel: Vec<Vec<usize>> = spread(&layer)
            .into_iter()
            .map(|(_, mut roots)| {
                roots.sort_unstable();
                let mut fronts = Vec::new();
                for r in roots {
                    // A subtree is a contiguous range of the postorder.
                    fronts.extend(first[r]..=r);
                    in_subtree[first[r]..=r].fill(true);
                }
                fronts
            })
            .collect();
        let top = (0..ns).filter(|&s| !in_subtree[s]).collect();
        Schedule { parallel, top }
    }
}

impl Tree {
    /// Sets each supernode's worker from the schedule, and which complements stay in place.
    pub(super) fn assign_owners(&mut self) {
        let ns = self.parent.len();
        let top_worker = self.schedule.parallel.len();
        self.owner = vec![top_worker; ns];
        for (id, fronts) in self.schedule.parallel.iter().enumerate() {
            for &s in fronts {
                self.owner[s] = id;
            }
        }
        self.in_place = (0..ns)
            .map(|s| self.parent[s] == Some(s + 1) && self.owner[s] == self.owner[s + 1])
            .collect();
    }
}
