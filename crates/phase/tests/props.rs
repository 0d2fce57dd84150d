//! Invariants under random inputs, and serde round trips.

mod common;

use std::f64::consts::{PI, TAU};

use common::*;
use cyclic_phase::{PhaseConfig, PhaseEstimator, PhaseMap, PhaseMethod, align_starts, protophase};
use proptest::prelude::*;

fn config() -> ProptestConfig {
    ProptestConfig::with_cases(64)
}

proptest! {
    #![proptest_config(config())]

    /// Noise on x and v: the protophase never decreases, steps at most pi,
    /// repairs are counted and the phase stays close to the truth.
    #[test]
    fn noisy_protophase_is_monotone(
        seed in any::<u64>(),
        level in 0.0f64..0.05,
        p in -PI..PI,
        period in 1.0f64..4.0,
    ) {
        let n = 800;
        let mut d = cosine(n, 0.01, 0.1, 0.5, period, p);
        let w = TAU / period;
        let (nx, nv) = (noise(seed, n), noise(seed ^ 0xABCD, n));
        for j in 0..n {
            d.x[j] += level * 0.5 * nx[j];
            d.v[j] += level * w * 0.5 * nv[j];
        }
        let pr = protophase(&d.signal(), &PhaseConfig::default()).unwrap();
        prop_assert_eq!(pr.theta.len(), n);
        prop_assert!(pr.theta.windows(2).all(|s| s[1] >= s[0] && s[1] - s[0] <= PI));
        prop_assert!(pr.repairs < n);
        prop_assert!((0.0..=1.0).contains(&pr.circularity));
        for j in pr.onset..n {
            prop_assert!(wrapped(pr.theta[j], d.truth[j]).abs() < 0.3);
        }
        if level == 0.0 {
            prop_assert_eq!(pr.repairs, 0);
        }
    }

    /// Starts clustered within +-1.4 rad of any centre, each shifted by random
    /// whole turns: alignment brings them within pi of the circular mean, and
    /// the mean initial phase is the cluster's centre plus its mean offset.
    #[test]
    fn start_alignment_is_the_circular_mean(
        centre in -10.0f64..10.0,
        offsets in prop::collection::vec((-1.4f64..1.4, -3i64..4), 1..9),
    ) {
        let starts: Vec<f64> = offsets
            .iter()
            .map(|&(d, k)| centre + d + TAU * k as f64)
            .collect();
        let a = align_starts(&starts).unwrap();
        let aligned: Vec<f64> = starts
            .iter()
            .zip(&a.turns)
            .map(|(s, &k)| s + TAU * k as f64)
            .collect();
        for s in &aligned {
            prop_assert!((s - a.circular_mean).abs() <= PI + 1e-12);
        }
        // One common branch: the aligned starts span less than 2.8 rad.
        let lo = aligned.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = aligned.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        prop_assert!(hi - lo < 2.8 + 1e-9);
        let mean_offset = offsets.iter().map(|o| o.0).sum::<f64>() / offsets.len() as f64;
        prop_assert!(wrapped(a.mean_initial_phase, centre + mean_offset).abs() < 1e-9);
        prop_assert!(a.mean_initial_phase >= lo - 1e-12 && a.mean_initial_phase <= hi + 1e-12);
    }

    /// A strictly increasing table: `unmap` inverts `map`, the map is
    /// monotone and commutes with whole turns, and serde round-trips it.
    #[test]
    fn phase_map_inverts_and_round_trips(
        steps in prop::collection::vec(0.01f64..1.0, 1..40),
        theta in -50.0f64..50.0,
        turns in -5i64..5,
    ) {
        let total: f64 = steps.iter().sum();
        let mut f = vec![0.0];
        let mut acc = 0.0;
        for s in &steps[..steps.len() - 1] {
            acc += s;
            f.push(acc / total);
        }
        f.push(1.0);
        let m = PhaseMap::from_knots(f, 3).unwrap();
        let phi = m.map(theta);
        prop_assert!((m.unmap(phi) - theta).abs() < 1e-9);
        prop_assert!(m.map(theta + 0.01) >= phi);
        let shifted = m.map(theta + TAU * turns as f64) - TAU * turns as f64;
        prop_assert!((shifted - phi).abs() < 1e-9);
        let json = serde_json::to_string(&m).unwrap();
        let back: PhaseMap = serde_json::from_str(&json).unwrap();
        prop_assert_eq!(&back, &m);
        let bytes = rmp_serde::to_vec_named(&m).unwrap();
        let back: PhaseMap = rmp_serde::from_slice(&bytes).unwrap();
        prop_assert_eq!(back, m);
    }

    /// PhaseConfig survives JSON.
    #[test]
    fn config_round_trips(
        method in 0usize..3,
        map in any::<bool>(),
        align in any::<bool>(),
        onset in 0.01f64..0.9,
        knots in 2usize..1000,
        over in 1usize..8,
    ) {
        let cfg = PhaseConfig {
            method: [PhaseMethod::Instantaneous, PhaseMethod::Constant, PhaseMethod::Peaks][method],
            protophase_map: map,
            onset_fraction: onset,
            map_knots: knots,
            align_starts: align,
            spectral_oversampling: over,
        };
        let json = serde_json::to_string(&cfg).unwrap();
        let back: PhaseConfig = serde_json::from_str(&json).unwrap();
        prop_assert_eq!(back, cfg);
    }
}

#[test]
fn serde_defaults_and_rejections() {
    let cfg: PhaseConfig = serde_json::from_str("{}").unwrap();
    assert_eq!(cfg, PhaseConfig::default());
    let cfg: PhaseConfig = serde_json::from_str(r#"{"method": "peaks"}"#).unwrap();
    assert_eq!(cfg.method, PhaseMethod::Peaks);
    assert!(serde_json::from_str::<PhaseConfig>(r#"{"onset": 0.2}"#).is_err());
    let bad = r#"{"knots": [0.0, 0.8, 0.7, 1.0], "cycles": 2}"#;
    assert!(serde_json::from_str::<PhaseMap>(bad).is_err());
    let bad = r#"{"knots": [0.0, 0.5], "cycles": 2}"#;
    assert!(serde_json::from_str::<PhaseMap>(bad).is_err());
}

#[test]
fn fitted_map_round_trips_and_estimates_are_deterministic() {
    let demos: Vec<Demo> = [(1800, 0.2), (2000, -0.9)]
        .iter()
        .map(|&(n, p)| skewed(n, 0.01, 2.1, p))
        .collect();
    let inputs: Vec<_> = demos.iter().map(Demo::input).collect();
    let est = PhaseEstimator::new(PhaseConfig::default()).unwrap();
    let a = est.estimate_set(&inputs).unwrap();
    let b = est.estimate_set(&inputs).unwrap();
    for (x, y) in a.demos.iter().zip(&b.demos) {
        assert!(
            x.phase
                .iter()
                .zip(&y.phase)
                .all(|(p, q)| p.to_bits() == q.to_bits())
        );
    }
    assert!(a.map.cycles() > 10);
    assert_eq!(a.map.knots().len(), 256);
    let json = serde_json::to_string(&a.map).unwrap();
    let back: PhaseMap = serde_json::from_str(&json).unwrap();
    assert_eq!(back, a.map);
    for i in 0..100 {
        let th = -3.0 + 0.17 * i as f64;
        assert_eq!(back.map(th).to_bits(), a.map.map(th).to_bits());
    }
}
