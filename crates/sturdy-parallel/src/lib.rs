//! Fork-join on rayon's pool for the solver's short parallel sections (a factorisation's
//! subtrees and a backward solve's, and the evaluations of a problem that splits them, such
//! as sturdy's transcription): the calling thread takes a share itself and then spins, briefly,
//! for the pool's; a pool thread is kept awake between sections. These sections come every
//! few hundred microseconds, and a sleeping thread is slow to start or to wake.
//!
//! Beside the threads, the vector lanes: [`vectorized`] runs a [`Kernel`] with the widest vector
//! instructions the CPU has (simd.rs).

mod simd;
pub use simd::{vectorized, Kernel};

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Counts parallel sections that started: a change ends the waits of
/// [`keep_a_pool_thread_awake`].
static WAKE: AtomicU64 = AtomicU64::new(0);

/// How long a pool thread stays awake after a parallel section, waiting for the next one.
const STAY_AWAKE: Duration = Duration::from_millis(10);

/// Whether parallel sections can gain: rayon has at least two threads.
pub fn available() -> bool {
    rayon::current_num_threads() >= 2
}

/// Runs `a` on this thread and `b` on rayon's pool at the same time, and returns when both
/// are done; with `parallel` false, runs them one after the other here. Either way each
/// closure does the same work, so the results do not depend on it.
pub fn both(parallel: bool, a: impl FnOnce() + Send, b: impl FnOnce() + Send) {
    if !parallel {
        a();
        b();
        return;
    }
    stop_waiting();
    let left = AtomicUsize::new(1);
    rayon::in_place_scope(|scope| {
        scope.spawn(|_| {
            b();
            left.fetch_sub(1, Ordering::Release);
        });
        a();
        spin_until_done(&left);
    });
    keep_a_pool_thread_awake();
}

/// Runs `task(i, &mut items[i])` for every item at the same time: this thread takes the
/// first, rayon's pool the others. Returns when all are done.
pub fn for_each<T: Send>(items: &mut [T], task: impl Fn(usize, &mut T) + Sync) {
    let Some((first, rest)) = items.split_first_mut() else {
        return;
    };
    stop_waiting();
    let (task, left) = (&task, &AtomicUsize::new(rest.len()));
    rayon::in_place_scope(|scope| {
        for (i, item) in rest.iter_mut().enumerate() {
            scope.spawn(move |_| {
                task(i + 1, item);
                left.fetch_sub(1, Ordering::Release);
            });
        }
        task(0, first);
        spin_until_done(left);
    });
    keep_a_pool_thread_awake();
}

/// Waits, spinning, for the pool's share of a parallel section (`left` of its jobs still
/// running), for up to [`SPIN`]; the scope's own wait follows. That wait blocks the thread,
/// and waking it took about 8-10 µs on this project's VM, against 2 µs for the whole section
/// when the pool's share ends first (measured with empty and 30 µs shares). Not from inside
/// the pool, where the scope's wait runs the section's jobs itself if no other thread takes
/// them (a parallel sweep keeps every thread busy).
fn spin_until_done(left: &AtomicUsize) {
    if rayon::current_thread_index().is_some() {
        return;
    }
    let since = Instant::now();
    while left.load(Ordering::Acquire) > 0 && since.elapsed() < SPIN {
        std::hint::spin_loop();
    }
}

/// How long [`spin_until_done`] spins at most: several times a section's usual imbalance,
/// short against a sleeping thread's start (about a millisecond).
const SPIN: Duration = Duration::from_micros(200);

/// Ends the wait of the pool thread kept awake (call right before handing the pool work).
fn stop_waiting() {
    WAKE.fetch_add(1, Ordering::Release);
}

/// Keeps one of rayon's threads awake until the next parallel section starts (or for
/// [`STAY_AWAKE`]). A thread that has gone to sleep takes about a millisecond to wake on a
/// virtual machine (measured on the walking task's factorisations: 0.9 ms on average, against
/// 4 ms of work per worker), so between sections one waits, yielding its core to any thread
/// that wants it, as OpenMP runtimes do (`OMP_WAIT_POLICY`). Not from inside the pool: there,
/// the other threads have work of their own (a parallel sweep).
fn keep_a_pool_thread_awake() {
    if rayon::current_thread_index().is_some() {
        return;
    }
    let started = WAKE.load(Ordering::Acquire);
    rayon::spawn(move || {
        let since = Instant::now();
        while WAKE.load(Ordering::Acquire) == started && since.elapsed() < STAY_AWAKE {
            std::thread::yield_now();
        }
    });
}
