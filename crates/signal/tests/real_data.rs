//! Recorded walking data: gait marker trajectories and IMU joint angles.

mod common;

use common::{Table, median};
use cyclic_signal::{AnalysisConfig, Analyzer};

fn analyzer() -> Analyzer {
    Analyzer::new(AnalysisConfig::default()).expect("default config is valid")
}

#[test]
fn gaitmap_heel_stride_periods_match_reference() {
    let markers = Table::read("real/gaitmap_walk_mocap/mocap_markers.csv");
    let refs = Table::read("real/gaitmap_walk_mocap/stride_events_reference.csv");
    let feet = Table::strings(
        "real/gaitmap_walk_mocap/stride_events_reference.csv",
        "foot",
    );
    let t = markers.col("t");
    for (foot, col) in [("left", "L_FCC_z"), ("right", "R_FCC_z")] {
        let durations: Vec<f64> = feet
            .iter()
            .zip(refs.col("t_start").iter().zip(refs.col("t_end")))
            .filter(|(f, _)| f.as_str() == foot)
            .map(|(_, (a, b))| b - a)
            .collect();
        let a = analyzer().analyze(t, markers.col(col)).unwrap();
        let ours = a.peak_periods();
        let (m_ref, m_ours) = (median(&durations), median(&ours));
        let rel = (m_ours - m_ref).abs() / m_ref;
        eprintln!(
            "{col}: rough {:.4} s, window {} samples, {} peaks, {} stretches, median stride {m_ours:.4} s vs reference {m_ref:.4} s ({} strides), rel {rel:.4}; longest {:.3}",
            a.rough_period,
            a.smoothing.window_samples,
            a.peaks.len(),
            a.stretches.len(),
            durations.len(),
            ours.iter().copied().fold(0.0, f64::max)
        );
        assert!(rel < 0.02, "{col}: {m_ours} vs {m_ref}");
        // Every stride of the walk is found (the turn and the standing at
        // both ends are not cyclic), none is doubled.
        assert!(
            ours.len() + 3 >= durations.len(),
            "{col}: {} strides",
            ours.len()
        );
        assert!(ours.iter().all(|&s| s > 0.8 * m_ref && s < 1.25 * m_ref));
    }
}

#[test]
fn tum_knee_stride_counts_and_periods() {
    let expected = [
        ("walk_4", Some(1.17)),
        ("walk_5", Some(1.06)),
        ("walk_6", Some(0.99)),
        ("walk_mix", None),
    ];
    for (name, period) in expected {
        let tab = Table::read(&format!("real/tum_walk_joint_angles/{name}.csv"));
        let a = analyzer()
            .analyze(tab.col("t"), tab.col("left_knee_x"))
            .unwrap();
        let strides = a.peak_periods();
        let m = median(&strides);
        eprintln!(
            "{name}: rough {:.4} s, {} peaks, {} valleys, {} strides, median {m:.4} s, stretches {:?}",
            a.rough_period,
            a.peaks.len(),
            a.valleys.len(),
            strides.len(),
            a.stretches
                .iter()
                .map(|s| (s.t_start, s.t_end))
                .collect::<Vec<_>>()
        );
        assert!(
            (55..=61).contains(&strides.len()),
            "{name}: {} strides",
            strides.len()
        );
        // Glitches must not create (or swallow) cycles.
        for &s in &strides {
            assert!(
                s > 0.8 * m && s < 1.25 * m,
                "{name}: stride {s} vs median {m}"
            );
        }
        match period {
            Some(p) => assert!((m - p).abs() / p < 0.02, "{name}: median {m} vs {p}"),
            None => assert!((0.99..=1.13).contains(&m), "{name}: median {m}"),
        }
    }
}
