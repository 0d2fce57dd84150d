//! Analytic cases with known answers.

mod common;

use std::f64::consts::PI;

use common::{Noise, median, uniform_time};
use cyclic_signal::{AnalysisConfig, Analyzer, Error};

fn analyzer() -> Analyzer {
    Analyzer::new(AnalysisConfig::default()).expect("default config is valid")
}

/// Nearest distance from `t` to a multiple of `period` shifted by `offset`.
fn phase_error(t: f64, offset: f64, period: f64) -> f64 {
    let u = (t - offset) / period;
    (u - u.round()).abs() * period
}

#[test]
fn pure_cosine_period_extrema_and_amplitude() {
    // (period, dt, phase): 100 Hz, 30 Hz, and ~11 samples per cycle.
    let cases = [
        (1.9, 0.01, 0.3),
        (3.773, 0.01, 1.1),
        (0.8, 1.0 / 30.0, 2.0),
        (11.3, 1.0, 0.7),
        (5.0, 0.45, 0.2),
    ];
    for &(period, dt, phase) in &cases {
        let n = (20.0 * period / dt) as usize;
        let t = uniform_time(n, dt);
        let (b, amp) = (0.4, 0.15);
        let x: Vec<f64> = t
            .iter()
            .map(|&s| b + amp * (2.0 * PI * s / period + phase).cos())
            .collect();
        let a = analyzer().analyze(&t, &x).unwrap();
        let rough_err = (a.rough_period - period).abs() / period;
        let pp = a.peak_periods();
        let period_err = pp
            .iter()
            .map(|p| (p - period).abs() / period)
            .fold(0.0, f64::max);
        let inst_err = a
            .period
            .iter()
            .map(|p| (p - period).abs() / period)
            .fold(0.0, f64::max);
        // Peaks at 2 pi t / T + phase = 2 pi k, valleys at pi.
        let peak_offset = -phase * period / (2.0 * PI);
        // Interior extrema (beyond half a smoothing window from the ends,
        // where the fit is centred) and end extrema separately.
        let half = a.smoothing.window_samples / 2;
        let errs: Vec<(usize, f64)> = a
            .peaks
            .iter()
            .map(|p| (p.index, phase_error(p.t, peak_offset, period)))
            .chain(a.valleys.iter().map(|v| {
                (
                    v.index,
                    phase_error(v.t, peak_offset + 0.5 * period, period),
                )
            }))
            .collect();
        let inner = |(i, _): &&(usize, f64)| *i >= half && *i + half < n;
        let t_err = errs.iter().filter(inner).map(|e| e.1).fold(0.0, f64::max);
        // An extremum on the first or last sample stays on that sample.
        let t_err_end = errs
            .iter()
            .filter(|e| e.0 > 0 && e.0 + 1 < n)
            .map(|e| e.1)
            .fold(0.0, f64::max);
        let amp_err = (a.mean_amplitude() - amp).abs() / amp;
        let mid_err = a.midline.iter().map(|m| (m - b).abs()).fold(0.0, f64::max) / amp;
        eprintln!(
            "T {period} dt {dt:.4} ({:.1} samples/cycle): window {} samples order {}, {} peaks {} valleys, rough err {rough_err:.2e}, \
             peak-period err {period_err:.2e}, per-sample period err {inst_err:.2e}, extremum time err {:.1e} dt (at the ends {:.3} dt), amplitude err {amp_err:.2e}, midline err {mid_err:.2e} A",
            period / dt,
            a.smoothing.window_samples,
            a.smoothing.order,
            a.peaks.len(),
            a.valleys.len(),
            t_err / dt,
            t_err_end / dt
        );
        let cycles = (n as f64 * dt / period).floor() as usize;
        assert!(a.peaks.len() >= cycles && a.peaks.len() <= cycles + 1);
        assert!(rough_err < 5e-3, "rough period {}", a.rough_period);
        assert!(period_err < 1e-3 && inst_err < 1e-3);
        assert!(t_err < 0.01 * dt, "extremum time error {t_err}");
        assert!(t_err_end < 0.25 * dt, "end extremum time error {t_err_end}");
        let amp_tol = if period / dt < 15.0 { 1e-2 } else { 2e-3 };
        assert!(
            amp_err < amp_tol && mid_err < amp_tol,
            "amplitude {}",
            a.mean_amplitude()
        );
    }
}

#[test]
fn drifting_period_is_tracked_per_sample() {
    // phi(t) = 2 pi t / T0 + eps T_m / T0 sin(2 pi t / T_m): frequency
    // (1 + eps cos(2 pi t / T_m)) / T0, period drifting by +-10 %.
    let (t0, eps, tm, dt) = (2.0, 0.1, 16.0, 0.01);
    let n = (40.0 * t0 / dt) as usize;
    let t = uniform_time(n, dt);
    let phi = |s: f64| 2.0 * PI * s / t0 + eps * tm / t0 * (2.0 * PI * s / tm).sin();
    let truth = |s: f64| t0 / (1.0 + eps * (2.0 * PI * s / tm).cos());
    let x: Vec<f64> = t.iter().map(|&s| 0.1 * phi(s).cos()).collect();
    let a = analyzer().analyze(&t, &x).unwrap();
    let mut worst: f64 = 0.0;
    for (i, &s) in t.iter().enumerate() {
        if s > 1.5 * t0 && s < t[n - 1] - 1.5 * t0 {
            worst = worst.max((a.period[i] - truth(s)).abs() / truth(s));
        }
    }
    eprintln!(
        "chirp +-10 %: worst per-sample period error {:.4} (rough period {:.3})",
        worst, a.rough_period
    );
    assert!(worst < 0.015, "{worst}");
}

#[test]
fn tracker_noise_gives_no_spurious_or_missed_extrema() {
    let (period, amp, sigma, dt) = (3.8, 0.15, 0.0003, 0.01);
    let n = (12.3 * period / dt) as usize;
    let t = uniform_time(n, dt);
    for seed in 1..=5u64 {
        let mut noise = Noise::new(seed);
        let x: Vec<f64> = t
            .iter()
            .map(|&s| 0.5 + amp * (2.0 * PI * s / period).cos() + sigma * noise.normal())
            .collect();
        let a = analyzer().analyze(&t, &x).unwrap();
        // Peaks at k T (k = 0 ..= 12), valleys at (k + 1/2) T (k = 0 ..= 11).
        assert_eq!(a.peaks.len(), 13, "seed {seed}");
        assert_eq!(a.valleys.len(), 12, "seed {seed}");
        let t_err = a
            .peaks
            .iter()
            .map(|p| phase_error(p.t, 0.0, period))
            .chain(
                a.valleys
                    .iter()
                    .map(|v| phase_error(v.t, 0.5 * period, period)),
            )
            .fold(0.0, f64::max);
        let max_acc = a.acceleration[100..n - 100]
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        let true_acc = amp * (2.0 * PI / period).powi(2);
        eprintln!(
            "noise seed {seed}: window {} samples, worst extremum time error {:.4} s, max |acc| {max_acc:.4} vs true {true_acc:.4} m/s^2",
            a.smoothing.window_samples, t_err
        );
        assert!(t_err < 0.02 * period);
        assert!(max_acc < 2.0 * true_acc, "acceleration noise {max_acc}");
    }
}

#[test]
fn line_through_peaks_follows_translation() {
    let (period, amp, v, dt) = (3.0, 0.1, 0.03, 0.01);
    let n = (10.0 * period / dt) as usize;
    let t = uniform_time(n, dt);
    let mut noise = Noise::new(7);
    let x: Vec<f64> = t
        .iter()
        .map(|&s| 0.2 + v * s + amp * (2.0 * PI * s / period).cos() + 0.0003 * noise.normal())
        .collect();
    let a = analyzer().analyze(&t, &x).unwrap();
    let line = a.peak_line().unwrap();
    let rel = (line.slope - v).abs() / v;
    let rel_cycle = (line.slope_per_cycle - v * period).abs() / (v * period);
    eprintln!(
        "translation: slope {:.5} vs {v} (rel {rel:.4}), per cycle {:.5} vs {:.5} (rel {rel_cycle:.4}), amplitude {:.4}",
        line.slope,
        line.slope_per_cycle,
        v * period,
        a.mean_amplitude()
    );
    assert!(rel < 0.02 && rel_cycle < 0.02);
    assert!((a.mean_amplitude() - amp).abs() < 0.03 * amp);
    // The per-cycle median steps by about v T at every peak.
    let pc = a.per_cycle_median();
    let (i, j) = (a.peaks[3].index, a.peaks[4].index);
    assert!(((pc[j] - pc[i]) - v * period).abs() < 0.1 * v * period);
}

#[test]
fn baseline_and_amplitude_steps_are_detected() {
    let (period, amp, dt) = (2.0, 0.1, 0.01);
    let n = (8.0 * period / dt) as usize;
    let t = uniform_time(n, dt);
    // (baseline jump, amplitude factor): a step at t = 2.25 T (mid-stroke).
    for &(jump, factor) in &[(0.06, 1.0), (-0.05, 1.0), (0.0, 1.6)] {
        let tc = 2.25 * period;
        let x: Vec<f64> = t
            .iter()
            .map(|&s| {
                let (b, a) = if s < tc {
                    (1.0, amp)
                } else {
                    (1.0 + jump, amp * factor)
                };
                b + a * (2.0 * PI * s / period).cos()
            })
            .collect();
        let an = analyzer().analyze(&t, &x).unwrap();
        let seg = an.segments().unwrap();
        eprintln!(
            "step jump {jump} factor {factor}: changes {:?}",
            seg.changes
        );
        assert_eq!(seg.changes.len(), 1, "{:?}", seg.changes);
        let c = seg.changes[0];
        assert!((c.t - tc).abs() < 0.5 * period, "change at {}", c.t);
        assert!((c.old_baseline - 1.0).abs() < 0.05 * amp);
        assert!((c.new_baseline - 1.0 - jump).abs() < 0.05 * amp);
        assert!((c.old_amplitude - amp).abs() < 0.05 * amp);
        assert!((c.new_amplitude - amp * factor).abs() < 0.05 * amp);
        assert!((seg.baseline[n - 1] - 1.0 - jump).abs() < 0.05 * amp);
        assert!((seg.baseline[0] - 1.0).abs() < 0.05 * amp);
    }
}

#[test]
fn constant_signal_has_no_change() {
    let t = uniform_time(2000, 0.01);
    let x: Vec<f64> = t.iter().map(|&s| (2.0 * PI * s / 1.5).cos()).collect();
    let a = analyzer().analyze(&t, &x).unwrap();
    assert!(a.segments().unwrap().changes.is_empty());
    assert!(a.constant_baseline().abs() < 0.05);
}

#[test]
fn rest_and_pause_are_not_cyclic() {
    // Rest 3 T, bout of 8 T, pause 3 T, bout of 8 T, rest 3 T; smooth
    // one-period ramps of the amplitude at each bout's ends.
    let (period, amp, dt) = (1.2, 0.05, 0.01);
    let smooth = |u: f64| {
        let u = u.clamp(0.0, 1.0);
        u * u * (3.0 - 2.0 * u)
    };
    let bouts = [
        (3.0 * period, 11.0 * period),
        (14.0 * period, 22.0 * period),
    ];
    let envelope = |s: f64| {
        bouts
            .iter()
            .map(|&(a, b)| smooth((s - a) / period) * smooth((b - s) / period))
            .fold(0.0, f64::max)
    };
    let n = (25.0 * period / dt) as usize;
    let t = uniform_time(n, dt);
    let mut noise = Noise::new(3);
    let x: Vec<f64> = t
        .iter()
        .map(|&s| 0.3 + amp * envelope(s) * (2.0 * PI * s / period).cos() + 0.0003 * noise.normal())
        .collect();
    let a = analyzer().analyze(&t, &x).unwrap();
    eprintln!(
        "rest/pause: stretches {:?}, {} peaks",
        a.stretches
            .iter()
            .map(|s| (s.t_start / period, s.t_end / period))
            .collect::<Vec<_>>(),
        a.peaks.len()
    );
    assert_eq!(a.stretches.len(), 2);
    for (s, &(b0, b1)) in a.stretches.iter().zip(&bouts) {
        assert!(
            s.t_start > b0 - period && s.t_start < b0 + 1.5 * period,
            "{s:?}"
        );
        assert!(
            s.t_end < b1 + period && s.t_end > b1 - 1.5 * period,
            "{s:?}"
        );
    }
    // No extrema in the rests or the pause.
    for e in a.peaks.iter().chain(&a.valleys) {
        assert!(
            envelope(e.t) > 0.0,
            "extremum at {} in a rest",
            e.t / period
        );
    }
    // Each bout's cycles are found: 8 T long with one-period ramps.
    for &(b0, b1) in &bouts {
        let k = a.peaks.iter().filter(|p| p.t > b0 && p.t < b1).count();
        assert!((6..=9).contains(&k), "{k} peaks in bout {b0}..{b1}");
    }
}

#[test]
fn irregular_time_stamps_are_handled() {
    let (period, dt) = (1.1, 0.01);
    let mut noise = Noise::new(11);
    let mut t = Vec::new();
    let mut s = 0.0;
    while s < 30.0 {
        t.push(s);
        // Jitter of +-30 % and occasional drop-outs of 2-3 steps.
        let gap = if noise.uniform() < 0.05 { 2.5 } else { 1.0 };
        s += dt * gap * (0.7 + 0.6 * noise.uniform());
    }
    let x: Vec<f64> = t.iter().map(|&s| (2.0 * PI * s / period).cos()).collect();
    let a = analyzer().analyze(&t, &x).unwrap();
    let m = median(&a.peak_periods());
    let t_err = a
        .peaks
        .iter()
        .map(|p| phase_error(p.t, 0.0, period))
        .fold(0.0, f64::max);
    eprintln!(
        "irregular: {} peaks, median period {m:.5}, worst peak time error {t_err:.5} s",
        a.peaks.len()
    );
    assert!((m - period).abs() < 1e-3 * period);
    assert!(t_err < 0.2 * dt);
    assert_eq!(a.peaks.len(), 28);
}

#[test]
fn invalid_input_is_an_error() {
    let an = analyzer();
    let t = uniform_time(100, 0.01);
    let x = vec![0.0; 99];
    assert!(matches!(
        an.analyze(&t, &x),
        Err(Error::SliceLengthMismatch { .. })
    ));
    assert!(matches!(
        an.analyze(&t[..5], &t[..5]),
        Err(Error::TooFewSamples { .. })
    ));
    let mut bad = t.clone();
    bad[50] = bad[49];
    assert!(matches!(
        an.analyze(&bad, &t),
        Err(Error::NonIncreasingTime { index: 50, .. })
    ));
    let mut nan = t.clone();
    nan[3] = f64::NAN;
    assert!(matches!(
        an.analyze(&t, &nan),
        Err(Error::NonFiniteSample { index: 3, .. })
    ));
    let flat = vec![1.0; 100];
    assert!(matches!(an.analyze(&t, &flat), Err(Error::NoPeriod { .. })));
    assert!(matches!(
        an.analyze_with_period(&t, &t, -1.0),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        Analyzer::new(AnalysisConfig {
            periodicity_stay: 0.9,
            ..Default::default()
        }),
        Err(Error::InvalidParameter {
            name: "periodicity_stay",
            ..
        })
    ));
    assert!(matches!(
        Analyzer::new(AnalysisConfig {
            smoothing_order: 9,
            ..Default::default()
        }),
        Err(Error::InvalidParameter {
            name: "smoothing_order",
            ..
        })
    ));
}

#[test]
fn config_round_trips_and_rejects_unknown_fields() {
    let cfg = AnalysisConfig {
        min_prominence: 0.4,
        ..Default::default()
    };
    let s = serde_json::to_string(&cfg).unwrap();
    let back: AnalysisConfig = serde_json::from_str(&s).unwrap();
    assert_eq!(back, cfg);
    let partial: AnalysisConfig = serde_json::from_str(r#"{"smoothing_fraction": 0.1}"#).unwrap();
    assert_eq!(
        partial,
        AnalysisConfig {
            smoothing_fraction: 0.1,
            ..Default::default()
        }
    );
    assert!(serde_json::from_str::<AnalysisConfig>(r#"{"bogus": 1}"#).is_err());
}

#[test]
fn step_like_glitches_do_not_create_cycles() {
    let (period, amp, dt) = (1.1, 0.8, 0.01);
    let n = (30.0 * period / dt) as usize;
    let t = uniform_time(n, dt);
    let clean: Vec<f64> = t
        .iter()
        .map(|&s| 0.5 + amp * (2.0 * PI * s / period).cos())
        .collect();
    let reference = analyzer().analyze(&t, &clean).unwrap();
    let mut noise = Noise::new(5);
    let mut x = clean.clone();
    // Abrupt jumps of 0.3-0.45 of the peak-to-valley span lasting 1-4
    // samples, about one per three cycles, anywhere in the cycle.
    let mut i = 50;
    while i + 5 < n {
        let len = 1 + (noise.uniform() * 4.0) as usize;
        let jump =
            (0.6 + 0.3 * noise.uniform()) * amp * if noise.uniform() < 0.5 { 1.0 } else { -1.0 };
        for v in &mut x[i..i + len] {
            *v += jump;
        }
        i += (3.0 * period / dt * (0.7 + 0.6 * noise.uniform())) as usize;
    }
    let a = analyzer().analyze(&t, &x).unwrap();
    let pp = a.peak_periods();
    let worst = pp
        .iter()
        .map(|p| (p - period).abs() / period)
        .fold(0.0, f64::max);
    eprintln!(
        "glitches: {} peaks {} valleys (clean {} / {}), worst peak-period error {worst:.4}",
        a.peaks.len(),
        a.valleys.len(),
        reference.peaks.len(),
        reference.valleys.len()
    );
    assert_eq!(a.peaks.len(), reference.peaks.len());
    assert_eq!(a.valleys.len(), reference.valleys.len());
    // A glitch on a peak pulls that peak (it is not removed, only smoothed).
    assert!(worst < 0.1);
}

#[test]
fn noise_and_lines_are_not_cyclic() {
    let t = uniform_time(3000, 0.01);
    let mut noise = Noise::new(9);
    let white: Vec<f64> = t.iter().map(|_| noise.normal()).collect();
    let line: Vec<f64> = t.iter().map(|&s| 1.0 + 2.0 * s).collect();
    for (name, x) in [("white noise", &white), ("line", &line)] {
        let r = analyzer().analyze(&t, x);
        assert!(
            matches!(r, Err(Error::NoPeriod { .. } | Error::TooFewExtrema { .. })),
            "{name}: {:?}",
            r.map(|a| (a.rough_period, a.peaks.len(), a.stretches))
        );
    }
}

#[test]
fn same_input_same_bits() {
    let mut noise = Noise::new(21);
    let mut t = Vec::new();
    let mut s = 0.0;
    while s < 20.0 {
        t.push(s);
        s += 0.01 * (0.8 + 0.4 * noise.uniform());
    }
    let x: Vec<f64> = t
        .iter()
        .map(|&s| (2.0 * PI * s / 1.3).cos() + 0.01 * noise.normal())
        .collect();
    let (a, b) = (
        analyzer().analyze(&t, &x).unwrap(),
        analyzer().analyze(&t, &x).unwrap(),
    );
    assert_eq!(a, b);
    let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.acceleration), bits(&b.acceleration));
    assert_eq!(bits(&a.period), bits(&b.period));
}

#[test]
fn baseline_helpers_tolerate_odd_peaks() {
    let x: Vec<f64> = (0..50).map(|i| i as f64).collect();
    let p = |index: usize| cyclic_signal::Extremum {
        index,
        t: index as f64,
        value: x[index],
    };
    // Out of order peaks do not panic.
    let pc = cyclic_signal::per_cycle_median(&x, &[p(30), p(10), p(40)]);
    assert_eq!(pc.len(), 50);
    assert!(cyclic_signal::PeakLine::fit(&[p(3)]).is_err());
    let line = cyclic_signal::PeakLine::fit(&[p(3), p(13), p(23)]).unwrap();
    assert!((line.slope - 1.0).abs() < 1e-12 && (line.slope_per_cycle - 10.0).abs() < 1e-12);
    assert!((line.at_time(5.0) - 5.0).abs() < 1e-12 && (line.at_cycle(1.0) - 13.0).abs() < 1e-12);
    assert!(cyclic_signal::segments(&x, &[p(3)], &[], 0.25).is_err());
}

/// Savitzky-Golay smoothing of order 3 reproduces a cubic, and its
/// derivatives, at every sample, whatever the length: every length from 5
/// to 700 samples with windows of 5, 11 and 41 samples, which includes each
/// length where the last block of samples ends exactly on the window's last
/// sample.
#[test]
fn smoothing_reproduces_a_cubic_at_every_length() {
    let cubic = |s: f64| 0.5 + s * (0.3 + s * (-0.2 + 0.05 * s));
    let slope = |s: f64| 0.3 + s * (-0.4 + 0.15 * s);
    for n in 5..=700 {
        let t = uniform_time(n, 0.01);
        let x: Vec<f64> = t.iter().map(|&s| cubic(s)).collect();
        for half in [2usize, 5, 20] {
            let window = (2 * half + 1) as f64 * 0.01;
            let sm =
                cyclic_signal::smooth_with_derivatives(&t, &x, window, 3).expect("a valid cubic");
            assert_eq!(sm.position.len(), n);
            for (i, &s) in t.iter().enumerate() {
                assert!(
                    (sm.position[i] - cubic(s)).abs() < 1e-9,
                    "n {n} half {half} i {i}"
                );
                assert!(
                    (sm.velocity[i] - slope(s)).abs() < 1e-6,
                    "n {n} half {half} i {i}"
                );
            }
        }
    }
}
