//! A queue of independent jobs on the rayon pool, taken in order.
//!
//! One worker per pool thread, each taking the next job as it becomes
//! free: the workers start together from one fork and end within about
//! one job of each other. (A parallel iterator instead hands out halves of
//! the index range; a thread that finishes its half early sleeps until the
//! other is done, and waking a sleeping thread is slow on virtual
//! machines.)

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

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

    #[test]
    fn no_jobs_give_no_results() {
        let out: Vec<usize> = queue(0, |k| k);
        assert!(out.is_empty());
    }
}
