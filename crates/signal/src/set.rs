//! Several recordings analysed side by side.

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
    /// rayon pool; results in input order, each with the bits of analysing
    /// that series alone (the analyses share nothing), whatever the number
    /// of threads.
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
        series.par_iter().map(|s| self.analyze(s.t, s.x)).collect()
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
        series
            .par_iter()
            .zip(out.par_iter_mut())
            .map(|(s, a)| self.analyze_into(s.t, s.x, a))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{AnalysisConfig, Error};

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
