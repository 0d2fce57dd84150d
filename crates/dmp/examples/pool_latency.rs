//! How long an idle thread of the rayon pool takes to pick up work.
//!
//! Learning forks about a dozen times (analyses, windows, targets, fits),
//! and between forks there are short serial stretches (the reference
//! choice, the phase map, the per-DOF choices). A worker with nothing to do
//! spins briefly and then sleeps; waking it is up to the operating system
//! and, on a virtual machine, the hypervisor. This prints, for idle
//! stretches of several lengths, how long after a fork the other thread
//! starts the half it takes. That delay, paid at each fork after a serial
//! stretch, is why the two-core speed-up of `Learner::fit` stays below 2
//! (docs/performance.md). It then prints what a call from a thread outside
//! the pool (as `Learner::fit` from `main`) pays to start on the idle pool
//! and to be back once the pool is done.
//!
//! ```sh
//! cargo run --release -p cyclic-dmp --example pool_latency
//! ```

use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Forks measured per idle length.
const FORKS: usize = 300;

/// Work of the forking thread's own half: if the other thread has not
/// started the second half by then, the forking thread runs it itself.
const FORK_WORK: Duration = Duration::from_micros(400);

/// Busy-waits for `d` (a stand-in for work that keeps the thread awake).
fn busy(d: Duration) {
    let start = Instant::now();
    while start.elapsed() < d {
        std::hint::spin_loop();
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build()?;
    println!(
        "idle before the fork | forks the other thread started within {} us | median delay of those",
        FORK_WORK.as_micros()
    );
    for idle_us in [0u64, 10, 100, 1000] {
        let (delays, taken) = pool.install(|| {
            let mut delays = Vec::with_capacity(FORKS);
            for _ in 0..FORKS {
                // Both threads busy, then this one alone for `idle_us`.
                rayon::join(
                    || busy(Duration::from_micros(300)),
                    || busy(Duration::from_micros(300)),
                );
                busy(Duration::from_micros(idle_us));
                let fork = Instant::now();
                let started = Mutex::new(None);
                rayon::join(
                    || busy(FORK_WORK),
                    || {
                        let at = (fork.elapsed(), rayon::current_thread_index());
                        *started.lock().unwrap_or_else(|e| e.into_inner()) = Some(at);
                    },
                );
                let here = rayon::current_thread_index();
                if let Some((delay, thread)) =
                    started.into_inner().unwrap_or_else(|e| e.into_inner())
                    && thread != here
                {
                    delays.push(delay.as_secs_f64() * 1e6);
                }
            }
            let taken = delays.len();
            (delays, taken)
        });
        println!(
            "{idle_us:>17} us | {taken:>37} of {FORKS} | {:>20.1} us",
            median(delays)
        );
    }
    println!(
        "call from outside the idle pool | median delay until it starts | until the caller is back"
    );
    let (mut starts, mut backs) = (Vec::new(), Vec::new());
    for _ in 0..FORKS / 3 {
        std::thread::sleep(Duration::from_millis(2));
        let call = Instant::now();
        let (start, end) = pool.install(|| {
            let start = call.elapsed();
            busy(FORK_WORK);
            (start, call.elapsed())
        });
        starts.push(start.as_secs_f64() * 1e6);
        backs.push((call.elapsed() - end).as_secs_f64() * 1e6);
    }
    println!(
        "{:>31} | {:>27.1} us | {:>20.1} us",
        "",
        median(starts),
        median(backs)
    );
    Ok(())
}
