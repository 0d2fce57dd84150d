//! Several recordings analysed side by side.
//!
//! The analyses are independent jobs of a queue taken longest first: one
//! worker per thread of the rayon pool, all started by one fork, each
//! taking the longest recording not yet taken as it becomes free. An
//! analysis costs about the same per sample, so the workers end within
//! about one of the shortest analyses of each other. (A parallel iterator
//! hands out halves of the index range instead, and the half with the
//! longer recordings decides when the call returns.)

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

use rayon::prelude::*;

use crate::analysis::{Analysis, Analyzer};
use crate::error::Result;

/// One recording for [`Analyzer::analyze_all`]: time stamps and values, as
/// [`Analyzer::analyze`] takes them.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Time stamps, strictly increasing.
    pub t: &'a [f64],
    /// Values, one per time stamp.
    pub x: &'a [f64],
}

impl Analyzer {
    /// [`Analyzer::analyze`] of every series, in parallel on the current
    /// rayon pool (longest recording first, see the module docs); results
    /// in input order, each with the bits of analysing that series alone
    /// (the analyses share nothing), whatever the number of threads.
    ///
    /// ```
    /// use cyclic_signal::{AnalysisConfig, Analyzer, Series};
    /// let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
    /// let slow: Vec<f64> = t.iter().map(|&s| (std::f64::consts::TAU * s / 1.6).cos()).collect();
    /// let fast: Vec<f64> = t.iter().map(|&s| (std::f64::consts::TAU * s / 0.8).sin()).collect();
    /// let analyzer = Analyzer::new(AnalysisConfig::default())?;
    /// let all = analyzer.analyze_all(&[Series { t: &t, x: &slow }, Series { t: &t, x: &fast }]);
    /// assert!((all[0].as_ref().unwrap().rough_period - 1.6).abs() < 0.01);
    /// assert_eq!(all[1].as_ref().ok(), analyzer.analyze(&t, &fast).as_ref().ok());
    /// # Ok::<(), cyclic_signal::Error>(())
    /// ```
    pub fn analyze_all(&self, series: &[Series<'_>]) -> Vec<Result<Analysis>> {
        longest_first(series, |k| self.analyze(series[k].t, series[k].x))
    }

    /// [`Analyzer::analyze_all`] into reused analyses: `out` is resized to
    /// one [`Analysis`] per series (new ones empty, surplus ones dropped)
    /// and each is filled by [`Analyzer::analyze_into`], in parallel on the
    /// current rayon pool; the results in input order, with the same bits
    /// as [`Analyzer::analyze_all`]. Called again on recordings of the same
    /// lengths, it needs no fresh memory for the per-sample signals.
    ///
    /// # Errors
    /// Each series' own, in its place; its `out` entry is then empty.
    pub fn analyze_all_into(
        &self,
        series: &[Series<'_>],
        out: &mut Vec<Analysis>,
    ) -> Vec<Result<()>> {
        out.resize_with(series.len(), Analysis::default);
        // Each job fills its own analysis; the locks are never contended.
        let slots: Vec<Mutex<Analysis>> = out.drain(..).map(Mutex::new).collect();
        let results = longest_first(series, |k| {
            let mut a = slots[k].lock().unwrap_or_else(PoisonError::into_inner);
            self.analyze_into(series[k].t, series[k].x, &mut a)
        });
        out.extend(
            slots
                .into_iter()
                .map(|a| a.into_inner().unwrap_or_else(PoisonError::into_inner)),
        );
        results
    }
}

/// The order in which [`longest_first`] takes the series: by decreasing
/// number of samples, equal lengths in input order.
fn queue_order(series: &[Series<'_>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..series.len()).collect();
    order.sort_by_key(|&k| std::cmp::Reverse(series[k].t.len()));
    order
}

/// `job(k)` for every series `k`, taken longest first ([`queue_order`])
/// by one worker per thread of the current rayon pool (at most one per
/// series), started by one fork; the results in input order.
fn longest_first<T: Send>(series: &[Series<'_>], job: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let order = queue_order(series);
    let next = AtomicUsize::new(0);
    // Each position of the queue is handed out exactly once.
    let worker = || {
        std::iter::from_fn(|| order.get(next.fetch_add(1, Ordering::Relaxed)))
            .map(|&k| (k, job(k)))
            .collect::<Vec<_>>()
    };
    let workers = rayon::current_num_threads().clamp(1, series.len().max(1));
    let mut done: Vec<(usize, T)> = (0..workers)
        .into_par_iter()
        .flat_map_iter(|_| worker())
        .collect();
    done.sort_unstable_by_key(|&(k, _)| k);
    done.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AnalysisConfig, Error};

    /// Sine waves of the given lengths, on time stamps 0.01 apart.
    fn waves(lengths: &[usize]) -> (Vec<f64>, Vec<Vec<f64>>) {
        let longest = lengths.iter().copied().max().unwrap_or(0);
        let t: Vec<f64> = (0..longest).map(|i| i as f64 * 0.01).collect();
        let x = lengths
            .iter()
            .zip(0..)
            .map(|(&n, k)| {
                let period = 0.6 + 0.1 * f64::from(k);
                t[..n]
                    .iter()
                    .map(|&s| (std::f64::consts::TAU * s / period).sin())
                    .collect()
            })
            .collect();
        (t, x)
    }

    /// Each of `x` on the first of the time stamps `t`.
    fn series_of<'a>(t: &'a [f64], x: &'a [Vec<f64>]) -> Vec<Series<'a>> {
        x.iter()
            .map(|x| Series {
                t: &t[..x.len()],
                x,
            })
            .collect()
    }

    #[test]
    fn the_queue_takes_the_longest_first_and_equal_lengths_in_order() {
        let lengths = [300, 900, 300, 1200, 900, 50];
        let (t, x) = waves(&lengths);
        let series = series_of(&t, &x);
        assert_eq!(queue_order(&series), vec![3, 1, 4, 0, 2, 5]);
        assert!(queue_order(&[]).is_empty());
    }

    /// On 1, 2, 3 and 8 threads (more threads than series too), every
    /// series is analysed once, into its own place, with its lone bits.
    #[test]
    fn any_pool_gives_the_lone_analyses_in_input_order() {
        let lengths = [400, 1500, 700, 1500, 1000];
        let (t, x) = waves(&lengths);
        let series = series_of(&t, &x);
        let analyzer = Analyzer::new(AnalysisConfig::default()).unwrap();
        let lone: Vec<Analysis> = series
            .iter()
            .map(|s| analyzer.analyze(s.t, s.x).unwrap())
            .collect();
        for threads in [1, 2, 3, 8] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let all = pool.install(|| analyzer.analyze_all(&series));
            let all: Vec<Analysis> = all.into_iter().map(Result::unwrap).collect();
            assert_eq!(all, lone, "{threads} threads");
            // Into reused analyses, some there already (of other lengths),
            // one more than needed.
            let mut reused = vec![lone[1].clone(), Analysis::default()];
            reused.extend(lone.iter().cloned());
            let results = pool.install(|| analyzer.analyze_all_into(&series, &mut reused));
            assert!(results.iter().all(Result::is_ok), "{threads} threads");
            assert_eq!(reused, lone, "{threads} threads, reused");
        }
        // No series: no results, no analyses left.
        let mut reused = vec![Analysis::default()];
        assert!(analyzer.analyze_all_into(&[], &mut reused).is_empty());
        assert!(reused.is_empty());
        assert!(analyzer.analyze_all(&[]).is_empty());
    }

    #[test]
    fn each_result_is_the_lone_analysis_in_input_order() {
        let t: Vec<f64> = (0..1500).map(|i| i as f64 * 0.01).collect();
        let waves: Vec<Vec<f64>> = (0..5)
            .map(|k| {
                let period = 0.7 + 0.3 * k as f64;
                t.iter()
                    .map(|&s| (std::f64::consts::TAU * s / period).cos() + 0.01 * s)
                    .collect()
            })
            .collect();
        let flat = vec![1.0; t.len()];
        let mut series: Vec<Series<'_>> = waves.iter().map(|x| Series { t: &t, x }).collect();
        series.insert(2, Series { t: &t, x: &flat });
        series.push(Series {
            t: &t[..5],
            x: &flat[..5],
        });
        let analyzer = Analyzer::new(AnalysisConfig::default()).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let all = pool.install(|| analyzer.analyze_all(&series));
        assert_eq!(all.len(), series.len());
        for (result, s) in all.iter().zip(&series) {
            match (result, analyzer.analyze(s.t, s.x)) {
                (Ok(a), Ok(b)) => assert_eq!(*a, b),
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
                (a, b) => panic!("{a:?} against {b:?}"),
            }
        }
        // The errors stay where their series are.
        assert!(matches!(all[2], Err(Error::NoPeriod { .. })));
        assert!(matches!(all[6], Err(Error::TooFewSamples { .. })));
        let periods: Vec<f64> = [0, 1, 3, 4, 5]
            .iter()
            .map(|&i| all[i].as_ref().unwrap().rough_period)
            .collect();
        for (p, k) in periods.iter().zip(0..) {
            let period = 0.7 + 0.3 * f64::from(k);
            assert!((p - period).abs() < 0.01 * period, "{p} vs {period}");
        }
    }
}
