//! Scale-free behaviour: scaling time or values, an offset, dropping samples
//! or decimating do not change what is found.

mod common;

use std::f64::consts::PI;

use common::Noise;
use cyclic_signal::{Analysis, AnalysisConfig, Analyzer};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

struct Case {
    t: Vec<f64>,
    x: Vec<f64>,
}

/// A two-harmonic wave with mild noise, starting and ending mid-stroke.
fn case(period: f64, spc: f64, cycles: usize, a2: f64, seed: u64) -> Case {
    let dt = period / spc;
    let n = ((cycles as f64 + 0.5) * spc) as usize;
    let mut noise = Noise::new(seed);
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let x = t
        .iter()
        .map(|&s| {
            let w = 2.0 * PI * s / period + 0.5 * PI;
            2.0 + w.cos() + a2 * (2.0 * w + 0.7).cos() + 1e-3 * noise.normal()
        })
        .collect();
    Case { t, x }
}

fn run(t: &[f64], x: &[f64]) -> Analysis {
    Analyzer::new(AnalysisConfig::default())
        .expect("default config is valid")
        .analyze(t, x)
        .expect("analysis succeeds")
}

fn indices(a: &Analysis) -> (Vec<usize>, Vec<usize>) {
    (
        a.peaks.iter().map(|p| p.index).collect(),
        a.valleys.iter().map(|p| p.index).collect(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn scaling_and_resampling_keep_the_extrema(
        period in 0.5f64..5.0,
        spc in 48.0f64..150.0,
        cycles in 6usize..14,
        a2 in 0.0f64..0.3,
        seed in 1u64..1000,
        x_offset in -50.0f64..50.0,
    ) {
        let c = case(period, spc, cycles, a2, seed);
        let base = run(&c.t, &c.x);
        let (bp, bv) = indices(&base);
        prop_assert_eq!(bp.len(), cycles);

        // Time in other units.
        let ts: Vec<f64> = c.t.iter().map(|s| s * 1e7).collect();
        let scaled = run(&ts, &c.x);
        prop_assert_eq!(indices(&scaled), (bp.clone(), bv.clone()));
        for (p, q) in base.peaks.iter().zip(&scaled.peaks) {
            prop_assert!((q.t - p.t * 1e7).abs() <= 1e-9 * q.t.abs().max(1e7 * period));
        }
        prop_assert!((scaled.rough_period - 1e7 * base.rough_period).abs() < 1e-9 * scaled.rough_period);

        // Values in other units with an offset.
        let xs: Vec<f64> = c.x.iter().map(|v| v * 1e-3 + x_offset).collect();
        let shifted = run(&c.t, &xs);
        prop_assert_eq!(indices(&shifted), (bp.clone(), bv.clone()));
        prop_assert!((shifted.mean_amplitude() - 1e-3 * base.mean_amplitude()).abs() < 1e-6 * 1e-3);

        // Dropping 20 % of the samples at random (first and last kept).
        let mut noise = Noise::new(seed + 17);
        let keep: Vec<usize> = (0..c.t.len())
            .filter(|&i| i == 0 || i + 1 == c.t.len() || noise.uniform() >= 0.2)
            .collect();
        let td: Vec<f64> = keep.iter().map(|&i| c.t[i]).collect();
        let xd: Vec<f64> = keep.iter().map(|&i| c.x[i]).collect();
        let dropped = run(&td, &xd);
        prop_assert_eq!(dropped.peaks.len(), bp.len());
        prop_assert_eq!(dropped.valleys.len(), bv.len());

        // Every 4th sample.
        let t4: Vec<f64> = c.t.iter().step_by(4).copied().collect();
        let x4: Vec<f64> = c.x.iter().step_by(4).copied().collect();
        let fourth = run(&t4, &x4);
        prop_assert_eq!(fourth.peaks.len(), bp.len());
        prop_assert_eq!(fourth.valleys.len(), bv.len());
    }
}
