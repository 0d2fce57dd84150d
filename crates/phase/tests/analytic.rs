//! Analytic cases with known phase.

mod common;

use std::f64::consts::{PI, TAU};

use common::*;
use cyclic_phase::{
    PhaseConfig, PhaseEstimator, PhaseMap, PhaseMethod, constant_frequency_phase,
    peak_interpolated_phase, protophase,
};

/// The phase set of `demos` under `cfg`.
fn run(cfg: PhaseConfig, demos: &[cyclic_phase::DemoPhaseInput<'_>]) -> cyclic_phase::PhaseSet {
    let est = PhaseEstimator::new(cfg).expect("valid config");
    est.estimate_set(demos).expect("phase set")
}

/// The default configuration with another method.
fn method(method: PhaseMethod) -> PhaseConfig {
    PhaseConfig {
        method,
        ..Default::default()
    }
}

fn raw() -> PhaseConfig {
    PhaseConfig {
        protophase_map: false,
        ..Default::default()
    }
}

/// Largest |wrap(theta - truth)| over the samples `from..to`.
fn max_error(theta: &[f64], truth: &[f64], from: usize, to: usize) -> f64 {
    (from..to)
        .map(|j| wrapped(theta[j], truth[j]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn cosine_protophase_is_exact_with_analytic_velocity() {
    for &p in &[0.0, 0.7, -2.9, 3.1] {
        let d = cosine(2000, 0.01, 0.4, 0.15, 1.9, p);
        let pr = protophase(&d.signal(), &PhaseConfig::default()).unwrap();
        let err = max_error(&pr.theta, &d.truth, pr.onset, d.t.len());
        println!(
            "cosine p = {p}: max error {err:.2e}, onset {}, circularity {}",
            pr.onset, pr.circularity
        );
        assert!(err < 1e-9, "p = {p}: {err}");
        assert_eq!(pr.repairs, 0);
        assert!((pr.circularity - 1.0).abs() < 1e-9);
        // Unwrapped and increasing by w dt per sample.
        let w = TAU / 1.9;
        let total = pr.theta[1999] - pr.theta[pr.onset];
        assert!((total - w * (d.t[1999] - d.t[pr.onset])).abs() < 1e-8);
        // The onset: a start at a peak (p = 0) waits until |sin| reaches 0.1.
        let expect = (0..2000)
            .find(|&j| (w * d.t[j] + p).sin().abs() >= 0.1)
            .unwrap();
        assert_eq!(pr.onset, expect);
    }
}

#[test]
fn cosine_protophase_with_finite_difference_velocity() {
    let mut d = cosine(2300, 0.01, -0.2, 0.3, 3.773, 0.7);
    d.v = finite_difference(&d.t, &d.x);
    let pr = protophase(&d.signal(), &PhaseConfig::default()).unwrap();
    let n = d.t.len();
    let err = max_error(&pr.theta, &d.truth, 5, n - 5);
    println!(
        "finite-difference velocity: max error {err:.2e}, circularity {}",
        pr.circularity
    );
    assert!(err < 0.01, "{err}");
    assert_eq!(pr.repairs, 0);
    assert!(pr.circularity > 0.999);
}

#[test]
fn drifting_period_instantaneous_beats_constant_frequency() {
    let d = drifting(2300, 0.01, 2.0, 0.1, 7.3, 0.4);
    let n = d.t.len();
    let inst = run(raw(), &[d.input()]);
    let mapped = run(PhaseConfig::default(), &[d.input()]);
    let cons = run(method(PhaseMethod::Constant), &[d.input()]);
    let peaks = run(method(PhaseMethod::Peaks), &[d.input()]);
    let e_peaks = rms(&peaks.demos[0].phase, &d.truth, 0..n, 0.0);
    let e_inst = rms(&inst.demos[0].phase, &d.truth, 0..n, 0.0);
    let e_map = rms(&mapped.demos[0].phase, &d.truth, 0..n, 0.0);
    let e_cons = rms(&cons.demos[0].phase, &d.truth, 0..n, 0.0);
    let e_cons_best = rms_up_to_offset(&cons.demos[0].phase, &d.truth, 0..n);
    println!(
        "drifting period: RMS instantaneous {e_inst:.2e}, mapped {e_map:.3}, peaks {e_peaks:.3}, constant {e_cons:.3} (best offset {e_cons_best:.3}) rad, omega {:?}",
        cons.demos[0].diagnostics.omega
    );
    assert!(e_inst < 1e-9);
    assert!(e_cons_best > 0.1);
    assert!(e_map < 0.5 * e_cons_best);
    assert!(e_inst < 0.01 * e_cons_best);
    assert!(e_peaks < 0.5 * e_cons_best);
}

#[test]
fn skewed_wave_map_recovers_the_generator_phase() {
    let period = 1.9;
    // Several demos with different lengths and start phases.
    let demos: Vec<Demo> = [(2300, 0.3), (2100, -1.2), (1900, 2.5)]
        .iter()
        .map(|&(n, p)| skewed(n, 0.01, period, p))
        .collect();
    let inputs: Vec<_> = demos.iter().map(Demo::input).collect();
    let mapped = run(PhaseConfig::default(), &inputs);
    let proto = run(raw(), &inputs);
    // The generator phase of the wave's peak: the map puts it at 0.
    let extreme = |better: fn(f64, f64) -> bool| {
        (0..100_000)
            .map(|i| TAU * i as f64 / 100_000.0)
            .fold((0.0, skewed_shape(0.0).0), |best, phi| {
                let y = skewed_shape(phi).0;
                if better(y, best.1) { (phi, y) } else { best }
            })
            .0
    };
    let phi_peak = extreme(|y, best| y > best);
    let mut worst_map: f64 = 0.0;
    let mut worst_proto: f64 = 0.0;
    for (m, d) in demos.iter().enumerate() {
        let n = d.t.len();
        let e_map = rms(&mapped.demos[m].phase, &d.truth, 0..n, -phi_peak);
        let e_proto = rms(&proto.demos[m].phase, &d.truth, 0..n, -phi_peak);
        let e_proto_best = rms_up_to_offset(&proto.demos[m].phase, &d.truth, 0..n);
        let max_map = (0..n)
            .map(|j| wrapped(mapped.demos[m].phase[j] + phi_peak, d.truth[j]).abs())
            .fold(0.0, f64::max);
        println!(
            "skewed demo {m}: RMS mapped {e_map:.2e} (max {max_map:.2e}), protophase {e_proto:.3} (best offset {e_proto_best:.3}) rad, repairs {}",
            mapped.demos[m].diagnostics.repairs
        );
        assert_eq!(mapped.demos[m].diagnostics.repairs, 0);
        worst_map = worst_map.max(max_map);
        worst_proto = worst_proto.max(e_proto_best);
    }
    assert!(worst_map < 5e-3, "{worst_map}");
    assert!(worst_proto > 10.0 * worst_map);
    // The protophase advances unevenly: its rate varies within a cycle.
    let th = &proto.demos[0].phase;
    let rates: Vec<f64> = th.windows(2).map(|w| w[1] - w[0]).collect();
    let (lo, hi) = rates
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), r| (l.min(*r), h.max(*r)));
    println!(
        "protophase step per sample: min {lo:.4}, max {hi:.4} rad (uniform {:.4})",
        TAU * 0.01 / period
    );
    assert!(hi > 1.3 * lo);
    // Valleys: the map's valley phase is the generator phase of the wave's
    // minimum, counted from its peak.
    let phi_valley = extreme(|y, best| y < best);
    let valley = mapped.valley_phase;
    let want = phi_valley - phi_peak;
    println!("valley phase {valley:.4}, generator {want:.4}, protophase pi");
    assert!(wrapped(valley, want).abs() < 5e-3, "{valley} vs {want}");
    assert!((mapped.map.unmap(valley) - PI).abs() < 1e-9);
}

#[test]
fn rest_is_held_and_mid_stroke_starts_align_near_pi() {
    let starts = [PI - 0.8, -PI + 0.3, PI - 0.05, -PI + 0.5];
    let demos: Vec<Demo> = starts
        .iter()
        .enumerate()
        .map(|(m, &p)| rest_then_ramp(2300 - 100 * m, 0.01, 3.773, p, 0.8 + 0.1 * m as f64, 1.5))
        .collect();
    let inputs: Vec<_> = demos.iter().map(Demo::input).collect();
    let set = run(PhaseConfig::default(), &inputs);
    let t_start: Vec<f64> = (0..4).map(|m| 0.8 + 0.1 * m as f64).collect();
    for (m, d) in demos.iter().enumerate() {
        let ph = &set.demos[m].phase;
        let onset = set.demos[m].diagnostics.onset;
        assert!(d.t[onset] > t_start[m], "onset {onset} before the ramp");
        assert!(onset > 0);
        for j in 0..onset {
            assert_eq!(ph[j].to_bits(), ph[onset].to_bits(), "demo {m} sample {j}");
        }
        println!(
            "rest demo {m}: onset {onset} at {:.2} s, start phase {:.3}, +1 s {:.3}, repairs {}",
            d.t[onset],
            ph[0],
            ph[onset + 100],
            set.demos[m].diagnostics.repairs
        );
        // While the speed ramps, eq. 6 (scaled by the steady w) lags and may
        // step back (repairs); once steady it advances at w.
        let n = ph.len();
        let rate = (ph[n - 1] - ph[n - 101]) / (d.t[n - 1] - d.t[n - 101]);
        assert!((rate - TAU / 3.773).abs() < 0.02 * TAU / 3.773, "{rate}");
    }
    let p = set.mean_initial_phase;
    println!("mean initial phase {p:.3}");
    assert!(wrapped(p, PI).abs() < 0.3, "{p}");
    let s0 = set.demos[0].phase[0];
    for d in &set.demos {
        assert!((d.phase[0] - s0).abs() < 0.5);
    }
}

#[test]
fn noise_is_repaired_and_counted() {
    let mut d = cosine(2300, 0.01, 0.0, 0.2, 2.0, 0.3);
    let w = TAU / 2.0;
    let (nx, nv) = (noise(1, 2300), noise(2, 2300));
    for j in 0..2300 {
        d.x[j] += 0.03 * 0.2 * nx[j];
        d.v[j] += 0.03 * w * 0.2 * nv[j];
    }
    let pr = protophase(&d.signal(), &PhaseConfig::default()).unwrap();
    let err = max_error(&pr.theta, &d.truth, pr.onset, 2300);
    println!(
        "noise 3 %: repairs {}, max error {err:.3}, circularity {:.4}",
        pr.repairs, pr.circularity
    );
    assert!(pr.repairs > 0);
    assert!(pr.theta.windows(2).all(|w| w[1] >= w[0]));
    assert!(err < 0.15);
    assert!(pr.circularity > 0.95 && pr.circularity < 1.0);
}

#[test]
fn peak_interpolated_phase_is_exact_on_a_cosine() {
    let (period, p) = (1.7, 1.1);
    let d = cosine(1500, 0.01, 0.0, 1.0, period, p);
    assert!(d.peaks.len() >= 8);
    let at_peaks = peak_interpolated_phase(&d.peaks, &d.peaks).unwrap();
    for (i, ph) in at_peaks.iter().enumerate() {
        assert!((ph - TAU * i as f64).abs() < 1e-12);
    }
    let phase = peak_interpolated_phase(&d.t, &d.peaks).unwrap();
    // Linear in time with the cosine's rate, extrapolation included.
    let err = max_error(&phase, &d.truth, 0, d.t.len());
    let jump = (phase[0] - d.truth[0]) / TAU;
    println!("peak-interpolated phase: max error {err:.2e}");
    assert!(err < 1e-9);
    assert!((jump - jump.round()).abs() < 1e-9);
    let set = run(method(PhaseMethod::Peaks), &[d.input()]);
    assert!(set.map.is_identity());
    assert!((set.valley_phase - PI).abs() < 1e-9);
    assert!(wrapped(set.mean_initial_phase, p).abs() < 1e-9);
}

#[test]
fn constant_frequency_phase_matches_a_cosine() {
    let d = cosine(2300, 0.01, 0.5, 0.1, 3.773, -2.0);
    let c = constant_frequency_phase(&d.t, &d.x, &d.b, 2).unwrap();
    let w = TAU / 3.773;
    println!(
        "constant-frequency: omega rel. error {:.2e}, phi0 error {:.2e}",
        (c.omega - w).abs() / w,
        (c.phi0 + 2.0).abs()
    );
    assert!((c.omega - w).abs() < 1e-7 * w);
    assert!((c.phi0 + 2.0).abs() < 1e-5);
}

#[test]
fn map_fit_needs_a_steady_cycle() {
    let d = cosine(150, 0.01, 0.0, 1.0, 2.0, 0.3);
    let e = PhaseEstimator::new(PhaseConfig::default())
        .unwrap()
        .estimate_set(&[d.input()]);
    assert!(matches!(
        e,
        Err(cyclic_phase::Error::NoSteadyCycle { demos: 1 })
    ));
    assert!(matches!(
        PhaseEstimator::new(PhaseConfig::default())
            .unwrap()
            .estimate_set(&[]),
        Err(cyclic_phase::Error::NoDemos)
    ));
    let mut bad = cosine(500, 0.01, 0.0, 1.0, 2.0, 0.3);
    bad.period[7] = 0.0;
    let good = cosine(500, 0.01, 0.0, 1.0, 2.0, 0.3);
    let e = PhaseEstimator::new(PhaseConfig::default())
        .unwrap()
        .estimate_set(&[good.input(), bad.input()]);
    assert!(
        matches!(e, Err(cyclic_phase::Error::Demo { index: 1, .. })),
        "{e:?}"
    );
    let _ = PhaseMap::identity();
}
