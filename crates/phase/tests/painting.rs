//! The painting fixture (synthetic, with generator phase): the vertical
//! coordinate `y` with its ground-truth period, a simple smoother standing in
//! for the signal analysis.

mod common;

use std::path::{Path, PathBuf};

use common::rms_up_to_offset;
use cyclic_phase::{DemoPhaseInput, PhaseConfig, PhaseEstimator, PhaseInput, PhaseMethod};

struct Recording {
    t: Vec<f64>,
    y: Vec<f64>,
    v: Vec<f64>,
    b: Vec<f64>,
    period: Vec<f64>,
    amp: Vec<f64>,
    truth: Vec<f64>,
}

/// Column `col` of a CSV with a header line.
fn column(path: &Path, col: usize) -> Vec<f64> {
    let text = std::fs::read_to_string(path).expect("fixture file");
    text.lines()
        .skip(1)
        .map(|l| {
            let field = l.split(',').nth(col).expect("column");
            field.parse().expect("number")
        })
        .collect()
}

/// Half window of the smoother (samples): 0.1 s at 100 Hz.
const HALF: usize = 10;

/// Local least-squares line over `2 HALF + 1` samples (shifted inwards at
/// the ends): its value and slope at each sample.
fn smooth(t: &[f64], y: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = y.len();
    (0..n)
        .map(|j| {
            let lo = j.saturating_sub(HALF).min(n - 1 - 2 * HALF);
            let (tw, yw) = (&t[lo..=lo + 2 * HALF], &y[lo..=lo + 2 * HALF]);
            let k = tw.len() as f64;
            let (tm, ym) = (tw.iter().sum::<f64>() / k, yw.iter().sum::<f64>() / k);
            let (mut num, mut den) = (0.0, 0.0);
            for (ti, yi) in tw.iter().zip(yw) {
                num += (ti - tm) * (yi - ym);
                den += (ti - tm) * (ti - tm);
            }
            let slope = num / den;
            (ym + slope * (t[j] - tm), slope)
        })
        .unzip()
}

fn load(m: usize) -> Recording {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/painting");
    let demo = dir.join(format!("demo_{m:02}.csv"));
    let truth = dir.join(format!("truth/truth_{m:02}.csv"));
    let t = column(&demo, 0);
    let raw = column(&demo, 2);
    let (y, v) = smooth(&t, &raw);
    let lo = y.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let n = t.len();
    Recording {
        b: vec![0.5 * (hi + lo); n],
        amp: vec![0.5 * (hi - lo); n],
        period: column(&truth, 2),
        truth: column(&truth, 1),
        t,
        y,
        v,
    }
}

#[test]
fn painting_phase_follows_the_generator() {
    let recs: Vec<Recording> = (1..=7).map(load).collect();
    let inputs: Vec<DemoPhaseInput<'_>> = recs
        .iter()
        .map(|r| DemoPhaseInput {
            signal: PhaseInput {
                t: &r.t,
                x: &r.y,
                v: &r.v,
                midline: &r.b,
                period: &r.period,
                amplitude: &r.amp,
            },
            peak_times: &[],
            valley_times: &[],
            trusted: None,
        })
        .collect();
    let run = |cfg: PhaseConfig| {
        PhaseEstimator::new(cfg)
            .unwrap()
            .estimate_set(&inputs)
            .unwrap()
    };
    let mapped = run(PhaseConfig::default());
    let raw = run(PhaseConfig {
        protophase_map: false,
        ..Default::default()
    });
    let constant = run(PhaseConfig {
        method: PhaseMethod::Constant,
        ..Default::default()
    });
    // Each demo has its own wave shape, so the generator phase at its peak
    // (phase 0) differs: errors are taken up to one constant per demo.
    let (mut sum_map, mut sum_raw, mut sum_const) = (0.0, 0.0, 0.0);
    for (m, r) in recs.iter().enumerate() {
        // From a steady cycle on (past the start ramp), to the smoother's end.
        let range = mapped.demos[m].diagnostics.onset + 400..r.t.len() - HALF;
        let e_map = rms_up_to_offset(&mapped.demos[m].phase, &r.truth, range.clone());
        let e_raw = rms_up_to_offset(&raw.demos[m].phase, &r.truth, range.clone());
        let e_const = rms_up_to_offset(&constant.demos[m].phase, &r.truth, range.clone());
        let dg = &mapped.demos[m].diagnostics;
        println!(
            "painting demo {}: RMS mapped {e_map:.4}, raw protophase {e_raw:.4}, constant {e_const:.4} rad; repairs {}, circularity {:.3}, onset {}",
            m + 1,
            dg.repairs,
            dg.circularity,
            dg.onset
        );
        assert!(e_map < 0.1, "demo {}: {e_map}", m + 1);
        assert!(e_map < 0.5 * e_raw, "demo {}: {e_map} vs {e_raw}", m + 1);
        assert!(dg.onset > 20, "demo {} starts at rest", m + 1);
        sum_map += e_map;
        sum_raw += e_raw;
        sum_const += e_const;
    }
    println!(
        "mean RMS: mapped {:.4}, raw protophase {:.4}, constant {:.4} rad",
        sum_map / 7.0,
        sum_raw / 7.0,
        sum_const / 7.0
    );
    assert!(sum_map < 0.5 * sum_const);
    println!(
        "valley phase {:.3}, mean initial phase {:.3}",
        mapped.valley_phase, mapped.mean_initial_phase
    );
    // Every demo starts near the top of a stroke, phi0 in [-0.3, 0.3].
    assert!(mapped.mean_initial_phase.abs() < 0.6);
}
