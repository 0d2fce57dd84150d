//! The synthetic painting set: per-sample period against the generator's truth.

mod common;

use common::{Table, median};
use cyclic_signal::{AnalysisConfig, Analyzer};

#[test]
fn painting_period_follows_ground_truth() {
    let an = Analyzer::new(AnalysisConfig::default()).unwrap();
    let mut worst_median: f64 = 0.0;
    for d in 1..=7 {
        let demo = Table::read(&format!("painting/demo_0{d}.csv"));
        let truth = Table::read(&format!("painting/truth/truth_0{d}.csv"));
        let t = demo.col("t");
        let reference = an.analyze(t, demo.col("y")).unwrap();
        // The other coordinates share the reference coordinate's rough period.
        for c in ["x", "z"] {
            let other = an
                .analyze_with_period(t, demo.col(c), reference.rough_period)
                .unwrap();
            assert_eq!(other.smoothing, reference.smoothing);
        }
        let true_period = truth.col("period");
        let end = t[t.len() - 1];
        // The first cycle holds still and ramps up (the motion then lags the
        // generator's oscillator), so compare from the second peak on.
        let t_start = reference.peaks[1].t;
        let errs: Vec<f64> = t
            .iter()
            .zip(&reference.period)
            .zip(true_period)
            .filter(|((s, _), _)| **s > t_start && **s < end - 2.0)
            .map(|((_, p), q)| (p - q).abs() / q)
            .collect();
        let (med, max) = (median(&errs), errs.iter().copied().fold(0.0, f64::max));
        worst_median = worst_median.max(med);
        eprintln!(
            "demo_0{d}: rough {:.3} s, {} peaks, median per-sample period error {med:.4}, max {max:.4}",
            reference.rough_period,
            reference.peaks.len()
        );
        assert!(med < 0.03 && max < 0.08, "demo_0{d}: {med} {max}");
    }
    eprintln!("painting: worst median period error {worst_median:.4}");
}
