//! How one learning pass uses the rayon pool: a queue of independent jobs
//! taken in order ([`queue`]), and the pass run with another pool thread
//! kept awake ([`on_pool`]).
//!
//! The queue has one worker per pool thread, each taking the next job as it
//! becomes free: the workers start together from one fork and end within
//! about one job of each other. (A parallel iterator instead hands out
//! halves of the index range; a thread that finishes its half early sleeps
//! until the other is done, and waking a sleeping thread is slow on virtual
//! machines: 50-130 us where a pass forks a dozen times.)

use std::cell::Cell;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

/// How long the thread [`on_pool`] keeps awake may find nothing to run
/// before it goes back to the pool, where it sleeps as usual: longer than
/// the serial steps between a pass's forks (up to about 100 us), short
/// enough to bound the time it spends waiting when the pool has other work
/// for it elsewhere.
const AWAKE_IDLE: Duration = Duration::from_micros(200);

thread_local! {
    /// Whether this thread is running an [`on_pool`] pass (a nested one
    /// keeps no second thread awake).
    static IN_PASS: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` on a thread of the current rayon pool (on this thread if it is
/// one): a learning pass forks a dozen times, and from a thread outside the
/// pool each fork would be handed to the pool and waited for (a wake-up and
/// a sleep every time), from inside it is a local job the other threads
/// steal. One other pool thread is kept awake until `f` returns: that
/// thread runs whatever the pool has ([`rayon::yield_now`]) and, between
/// the pass's forks, waits for the next one by yielding to the operating
/// system instead of sleeping, so the pass's forks are taken up at once
/// rather than after a wake-up. It goes back to sleeping as usual once it
/// has found nothing to run for [`AWAKE_IDLE`], so it holds a core only
/// briefly where the pass waits on work elsewhere in the pool or is
/// descheduled; it borrows nothing from the pass, so the pass never waits
/// for it to end. A pool of one thread keeps nobody awake. The schedule
/// only: every result is the same.
pub(crate) fn on_pool<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    rayon::scope(|_| {
        let _pass = Pass::start();
        f()
    })
}

/// An [`on_pool`] pass on this thread: marks it, keeps another pool thread
/// awake if none is yet, and lets it go when dropped (also on a panic).
struct Pass {
    /// Whether this thread was in a pass before.
    nested: bool,
    /// Set when the pass ends, for the thread kept awake.
    done: Option<Arc<AtomicBool>>,
}

impl Pass {
    fn start() -> Self {
        let nested = IN_PASS.with(|p| p.replace(true));
        let done = (!nested && rayon::current_num_threads() > 1).then(|| {
            let done = Arc::new(AtomicBool::new(false));
            let flag = Arc::clone(&done);
            rayon::spawn(move || stay_awake(&flag, AWAKE_IDLE));
            done
        });
        Self { nested, done }
    }
}

impl Drop for Pass {
    fn drop(&mut self) {
        if let Some(done) = &self.done {
            done.store(true, Ordering::Release);
        }
        IN_PASS.with(|p| p.set(self.nested));
    }
}

/// Runs the pool's pending work until `done` is set, or until nothing was
/// found to run for `idle`; yields to the operating system between tries.
fn stay_awake(done: &AtomicBool, idle: Duration) {
    let mut idle_since = Instant::now();
    while !done.load(Ordering::Acquire) {
        if let Some(rayon::Yield::Executed) = rayon::yield_now() {
            idle_since = Instant::now();
        } else if idle_since.elapsed() > idle {
            return;
        } else {
            std::thread::yield_now();
        }
    }
}

/// Runs `job(k)` once for every `k < n`, taken in index order by up to one
/// worker per thread of the current rayon pool, and returns the results in
/// index order. The results do not depend on the schedule as long as the
/// jobs are independent.
pub(crate) fn queue<T: Send>(n: usize, job: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let next = AtomicUsize::new(0);
    let worker = || {
        let mut done = Vec::new();
        // Each index is handed out exactly once.
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= n {
                return done;
            }
            done.push((k, job(k)));
        }
    };
    let workers = rayon::current_num_threads().clamp(1, n.max(1));
    let mut results: Vec<(usize, T)> = (0..workers)
        .into_par_iter()
        .flat_map_iter(|_| worker())
        .collect();
    results.sort_by_key(|&(k, _)| k);
    results.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_job_runs_once_and_results_come_in_index_order() {
        let runs: Vec<AtomicUsize> = (0..6).map(|_| AtomicUsize::new(0)).collect();
        for threads in [1, 2, 3, 8] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let out = pool.install(|| {
                queue(6, |k| {
                    runs[k].fetch_add(1, Ordering::Relaxed);
                    10 * k
                })
            });
            assert_eq!(out, vec![0, 10, 20, 30, 40, 50], "{threads} threads");
        }
        assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == 4));
    }

    #[test]
    fn one_worker_takes_the_jobs_in_order() {
        let order = std::sync::Mutex::new(Vec::new());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("pool");
        pool.install(|| queue(4, |k| order.lock().expect("lock").push(k)));
        assert_eq!(order.into_inner().expect("lock"), vec![0, 1, 2, 3]);
    }

    /// `f` on a pool of `threads` threads, failing instead of hanging if
    /// it does not return within a minute.
    fn within_a_minute<R: Send + 'static>(
        threads: usize,
        f: impl FnOnce() -> R + Send + 'static,
    ) -> R {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let _ = tx.send(pool.install(f));
        });
        rx.recv_timeout(Duration::from_secs(60))
            .expect("returned within a minute")
    }

    /// The thread kept awake goes back to the pool by itself once it has
    /// found nothing to run for its idle time, even if the pass never ends,
    /// and at once when it has.
    #[test]
    fn a_kept_awake_thread_lets_go_when_idle_or_done() {
        let never = AtomicBool::new(false);
        let waited = within_a_minute(2, move || {
            let start = Instant::now();
            stay_awake(&never, Duration::from_millis(5));
            start.elapsed()
        });
        assert!(waited >= Duration::from_millis(5), "{waited:?}");
        let done = AtomicBool::new(true);
        within_a_minute(2, move || stay_awake(&done, Duration::from_secs(3600)));
    }

    /// A pass marks its thread, so a nested pass finds it marked (and keeps
    /// no second thread awake), and unmarks it when it ends, also when it
    /// panics; the jobs inside run as without it, on 1, 2 and 4 threads.
    #[test]
    fn passes_nest_and_end_also_on_a_panic() {
        for threads in [1, 2, 4] {
            let (outer, inner, after, out) = within_a_minute(threads, || {
                let (outer, inner, out) = on_pool(|| {
                    let outer = IN_PASS.with(Cell::get);
                    let (inner, out) = on_pool(|| (IN_PASS.with(Cell::get), queue(5, |k| k * k)));
                    (outer, inner, out)
                });
                (outer, inner, IN_PASS.with(Cell::get), out)
            });
            assert!(outer && inner && !after, "{threads} threads");
            assert_eq!(out, vec![0, 1, 4, 9, 16]);
            let after_panic = within_a_minute(threads, || {
                let caught = std::panic::catch_unwind(|| on_pool(|| panic!("inside a pass")));
                (caught.is_err(), IN_PASS.with(Cell::get))
            });
            assert_eq!(after_panic, (true, false), "{threads} threads");
        }
    }

    #[test]
    fn no_jobs_give_no_results() {
        let out: Vec<usize> = queue(0, |k| k);
        assert!(out.is_empty());
    }
}
