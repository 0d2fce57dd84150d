//! What a call pays for the fresh memory of its result.
//!
//! An analysis returns its per-sample signals and a reproduction its
//! columns in new vectors. When the caller drops them, the system allocator
//! may hand that memory back to the operating system (glibc trims the top
//! of its heap once more than 128 KB there is free), and the next call's
//! result is faulted in again page by page. On a virtual machine a page
//! fault is slow, so a call that returns a few hundred KB can spend a
//! sizeable part of its time there. This prints, for the painting set's 21
//! coordinate analyses, a batch reproduction of 10^4 steps and the same
//! reproduction into one reused output (`Model::reproduce_into`), the
//! median wall time per call and the minor page faults per call (read from
//! `/proc/self/stat`; Linux only, elsewhere they show as `n/a`). The 21
//! analyses are also run on the rayon pool, through `Analyzer::analyze_all`
//! and into reused analyses through `Analyzer::analyze_all_into`: the
//! pool's threads keep heaps of their own, which the results, dropped on
//! the calling thread, leave empty.
//!
//! Run it as it is, then with `MALLOC_TRIM_THRESHOLD_=1000000000` (glibc
//! keeps freed memory) to see the faults' share of the time:
//!
//! ```sh
//! cargo run --release -p cyclic-dmp --example fresh_memory
//! MALLOC_TRIM_THRESHOLD_=1000000000 cargo run --release -p cyclic-dmp --example fresh_memory
//! ```

use std::hint::black_box;
use std::time::Instant;

mod common;

use cyclic_dmp::signal::{Analysis, AnalysisConfig, Analyzer, Series};
use cyclic_dmp::{Learner, LearnerConfig, Reproduction, ReproductionSpec, Scheme};

/// Calls timed per case (after as many untimed ones).
const CALLS: usize = 300;

/// Minor page faults of this process so far, where the system reports them.
fn minor_faults() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name (which is in parentheses and may
    // hold spaces): state is the first, minflt the eighth.
    let rest = stat.get(stat.rfind(')')? + 2..)?;
    rest.split(' ').nth(7)?.parse().ok()
}

/// Median wall time (us) and minor faults per call of `call`, run
/// `CALLS` times after as many warm-up calls.
fn measure(mut call: impl FnMut()) -> (f64, Option<f64>) {
    for _ in 0..CALLS {
        call();
    }
    let mut times = Vec::with_capacity(CALLS);
    let before = minor_faults();
    for _ in 0..CALLS {
        let start = Instant::now();
        call();
        times.push(start.elapsed().as_secs_f64() * 1e6);
    }
    let after = minor_faults();
    times.sort_by(f64::total_cmp);
    #[allow(clippy::cast_precision_loss)] // small counts
    let faults = before
        .zip(after)
        .map(|(b, a)| a.saturating_sub(b) as f64 / CALLS as f64);
    (times[CALLS / 2], faults)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let demos = common::painting()?;
    let analyzer = Analyzer::new(AnalysisConfig::default())?;
    // Every call is checked once before it is timed, so the timed ones can
    // ignore their results. The analyses run first, on a heap that has not
    // yet held a fit's working memory (as in `analyze/painting`): how much a
    // call faults in depends on what the heap held before.
    for demo in &demos {
        for i in 0..demo.n_coordinates() {
            analyzer.analyze(demo.t(), demo.column(i).ok_or("column")?)?;
        }
    }
    let analyses = measure(|| {
        for demo in &demos {
            for x in (0..demo.n_coordinates()).filter_map(|i| demo.column(i)) {
                black_box(analyzer.analyze(demo.t(), x).ok());
            }
        }
    });
    let series: Vec<Series<'_>> = demos
        .iter()
        .flat_map(|d| {
            (0..d.n_coordinates()).filter_map(|i| d.column(i).map(|x| Series { t: d.t(), x }))
        })
        .collect();
    let mut outputs: Vec<Analysis> = Vec::new();
    for r in analyzer.analyze_all_into(&series, &mut outputs) {
        r?;
    }
    let on_pool = measure(|| {
        black_box(analyzer.analyze_all(&series));
    });
    let on_pool_reused = measure(|| {
        black_box(analyzer.analyze_all_into(&series, &mut outputs));
    });

    let model = Learner::new(LearnerConfig::default())?.fit(&demos)?;
    let spec = ReproductionSpec {
        duration: Some(1e4 * model.dt()),
        scheme: Scheme::Switching,
        ..Default::default()
    };
    model.reproduce(&spec)?;
    let fresh = measure(|| {
        black_box(model.reproduce(&spec).ok());
    });
    let mut out = Reproduction::default();
    let reused = measure(|| {
        black_box(model.reproduce_into(&spec, &mut out).ok());
    });

    println!("case | median per call | minor page faults per call");
    for (name, (us, faults)) in [
        ("21 analyses of the painting set", analyses),
        ("the 21 on the pool (analyze_all)", on_pool),
        ("the 21 on the pool into reused analyses", on_pool_reused),
        ("reproduce, 10^4 steps, 3 DOF", fresh),
        ("reproduce_into a reused output", reused),
    ] {
        let faults = faults.map_or_else(|| "n/a".to_owned(), |f| format!("{f:.1}"));
        println!("{name} | {us:.0} us | {faults}");
    }
    Ok(())
}
