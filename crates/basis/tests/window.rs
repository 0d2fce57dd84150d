//! The windowed evaluation of the von Mises basis against the full one.

use std::f64::consts::TAU;

use cyclic_basis::{BasisConfig, Error, VonMisesBasis, WINDOW_EXPONENT};

fn basis(n: usize, width_factor: f64) -> VonMisesBasis {
    VonMisesBasis::new(BasisConfig {
        n_kernels: n,
        width_factor,
        centers: None,
    })
    .expect("valid config")
}

/// A windowed evaluation: [`VonMisesBasis::window_into`] or
/// [`VonMisesBasis::fast_window_into`].
type Window = fn(&VonMisesBasis, f64, &mut [f64]) -> Result<usize, Error>;

/// Both windowed evaluations.
const WINDOWS: [Window; 2] = [VonMisesBasis::window_into, VonMisesBasis::fast_window_into];

/// Normalised features from the window, scattered into all N entries.
fn scattered(b: &VonMisesBasis, phi: f64) -> Vec<f64> {
    scattered_by(VonMisesBasis::window_into, b, phi)
}

/// As [`scattered`], from the window `window`.
fn scattered_by(window: Window, b: &VonMisesBasis, phi: f64) -> Vec<f64> {
    let n = b.n_kernels();
    let mut w = vec![0.0; b.window_len()];
    let first = window(b, phi, &mut w).expect("valid input");
    assert!(first < n);
    let sum: f64 = w.iter().sum();
    assert!(sum >= 1.0);
    let mut full = vec![0.0; n];
    for (j, &v) in w.iter().enumerate() {
        full[(first + j) % n] = v / sum;
    }
    full
}

/// Raw kernel values relative to the largest, from the formula with `std` exp.
fn relative(b: &VonMisesBasis, phi: f64) -> Vec<f64> {
    let h = b.width();
    let e: Vec<f64> = b
        .centers()
        .iter()
        .map(|c| h * ((phi - c).cos() - 1.0))
        .collect();
    let max = e.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    e.iter().map(|x| (x - max).exp()).collect()
}

#[test]
fn window_lengths_for_the_presets() {
    assert_eq!(basis(50, 1.0).window_len(), 21);
    assert_eq!(basis(50, 2.5).window_len(), 13);
    // Wide kernels or few of them: all kernels.
    assert_eq!(basis(1, 1.0).window_len(), 1);
    assert_eq!(basis(5, 1.0).window_len(), 5);
    assert_eq!(basis(50, 0.1).window_len(), 50);
    // Explicit centers: all kernels.
    let explicit = VonMisesBasis::new(BasisConfig {
        n_kernels: 3,
        width_factor: 20.0,
        centers: Some(vec![0.0, 2.0, 4.0]),
    })
    .unwrap();
    assert_eq!(explicit.window_len(), 3);
}

#[test]
fn left_out_kernels_are_below_epsilon_and_the_rest_match_the_full_evaluation() {
    for (n, wf) in [
        (50, 1.0),
        (50, 2.5),
        (20, 1.0),
        (200, 1.0),
        (7, 3.0),
        (50, 0.1),
    ] {
        let b = basis(n, wf);
        let mut full = vec![0.0; n];
        for i in 0..2000 {
            // Phases on and off the circle's first turn, also negative.
            let phi = -TAU + 3.0 * TAU * f64::from(i) / 2000.0 + 1e-3;
            let win = scattered(&b, phi);
            let rel = relative(&b, phi);
            b.normalized_into(phi, &mut full).unwrap();
            let mut left_out = 0.0;
            for k in 0..n {
                if win[k] == 0.0 {
                    assert!(
                        rel[k] < (-WINDOW_EXPONENT).exp() * (1.0 + 1e-6),
                        "n {n} h {wf} phi {phi}: kernel {k} left out at {:e}",
                        rel[k]
                    );
                    left_out += rel[k];
                }
            }
            // Kept values agree with the full evaluation to the bound plus
            // a few ulp of the polynomial exp.
            #[allow(clippy::cast_precision_loss)]
            let bound = 2.0 * (n - b.window_len()) as f64 * f64::EPSILON + 16.0 * f64::EPSILON;
            let worst = win
                .iter()
                .zip(&full)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                worst <= bound,
                "n {n} h {wf} phi {phi}: {worst:e} > {bound:e}"
            );
            assert!(left_out <= n as f64 * f64::EPSILON);
        }
    }
}

#[test]
fn forcing_from_the_window_is_within_the_documented_bound() {
    let b = basis(50, 1.0);
    let weights: Vec<f64> = (0..50).map(|i| (0.37 * f64::from(i)).sin() * 3.0).collect();
    let max_w = weights.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
    let mut full = vec![0.0; 50];
    let mut worst: f64 = 0.0;
    for i in 0..5000 {
        let phi = TAU * f64::from(i) / 5000.0;
        b.normalized_into(phi, &mut full).unwrap();
        let exact: f64 = weights.iter().zip(&full).map(|(w, p)| w * p).sum();
        let win: f64 = weights
            .iter()
            .zip(scattered(&b, phi))
            .map(|(w, p)| w * p)
            .sum();
        worst = worst.max((win - exact).abs());
    }
    let bound = 2.0 * 29.0 * f64::EPSILON * max_w + 16.0 * f64::EPSILON * max_w;
    assert!(worst <= bound, "{worst:e} > {bound:e}");
}

#[test]
fn the_peak_kernel_is_one_and_the_window_is_centered() {
    let b = basis(50, 1.0);
    let mut w = vec![0.0; 21];
    // At center 3 exactly: the window is kernels 43..=49, 0..=13, mod 50.
    let phi = b.centers()[3];
    let first = b.window_into(phi, &mut w).unwrap();
    assert_eq!(first, 43);
    assert_eq!(w[10].to_bits(), 1.0_f64.to_bits());
    // Symmetric about the center to rounding: the exponent (up to
    // 2h = 100) carries a relative error of a few epsilon.
    for j in 0..10 {
        let d = (w[j] - w[20 - j]).abs() / w[j];
        assert!(d <= 100.0 * 8.0 * f64::EPSILON, "{j}: {d:e}");
    }
    // Same bits for the same input.
    let mut again = vec![0.0; 21];
    assert_eq!(b.window_into(phi, &mut again).unwrap(), first);
    assert!(
        w.iter()
            .zip(&again)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

#[test]
fn window_bad_input_is_an_error() {
    let b = basis(50, 1.0);
    for window in WINDOWS {
        let mut short = vec![0.0; 20];
        assert!(matches!(
            window(&b, 0.3, &mut short),
            Err(Error::BufferLength {
                found: 20,
                expected: 21
            })
        ));
        let mut w = vec![0.0; 21];
        assert!(matches!(
            window(&b, f64::NAN, &mut w),
            Err(Error::NonFinitePhase { .. })
        ));
        assert!(window(&b, f64::INFINITY, &mut w).is_err());
        assert!(window(&b, f64::NEG_INFINITY, &mut w).is_err());
    }
}

#[test]
fn far_phases_and_every_center_give_the_nearest_window() {
    let b = basis(50, 1.0);
    let mut full = vec![0.0; 50];
    for phi in [1e12 + 0.25, -1e12, 3e9, -7.5e8 - 0.1, 1e-300, -1e-300] {
        let win = scattered(&b, phi);
        b.normalized_into(phi, &mut full).unwrap();
        let worst = win
            .iter()
            .zip(&full)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-13, "{phi}: {worst:e}");
    }
    // At every center (also one turn back) the window starts 10 before it.
    let mut w = vec![0.0; 21];
    for k in 0..50 {
        for turn in [0.0, -TAU, TAU] {
            let first = b.window_into(b.centers()[k] + turn, &mut w).unwrap();
            assert_eq!(first, (k + 40) % 50, "{k} {turn}");
            assert!((w[10] - 1.0).abs() < 1e-13);
        }
    }
}

#[test]
fn gaussian_window_matches_the_full_evaluation_inside_and_outside() {
    use cyclic_basis::{GaussianBasis, GaussianConfig};
    for (n, wf) in [
        (50, 1.0),
        (25, 1.0),
        (50, 0.5),
        (50, 2.0),
        (5, 1.0),
        (1, 1.0),
    ] {
        let b = GaussianBasis::new(
            GaussianConfig {
                n_kernels: n,
                width_factor: wf,
            },
            -1.0,
            6.0,
        )
        .unwrap();
        let len = b.window_len();
        assert!(len <= n && len % 2 == 1 || len == n);
        let mut w = vec![0.0; len];
        let mut full = vec![0.0; n];
        for i in 0..3000 {
            // From well before the interval to well after it.
            let s = -4.0 + 13.0 * f64::from(i) / 3000.0;
            let first = b.window_into(s, &mut w).unwrap();
            assert!(first + len <= n);
            let sum: f64 = w.iter().sum();
            assert!(sum >= 1.0);
            b.normalized_into(s, &mut full).unwrap();
            let mut worst: f64 = 0.0;
            for (k, &f) in full.iter().enumerate() {
                let win = if (first..first + len).contains(&k) {
                    w[k - first] / sum
                } else {
                    assert!(
                        f < f64::EPSILON,
                        "n {n} wf {wf} s {s}: kernel {k} left out at {f:e}"
                    );
                    0.0
                };
                worst = worst.max((win - f).abs());
            }
            #[allow(clippy::cast_precision_loss)]
            let bound = 2.0 * (n - len) as f64 * f64::EPSILON + 16.0 * f64::EPSILON;
            assert!(worst <= bound, "n {n} wf {wf} s {s}: {worst:e}");
        }
    }
    let b = GaussianBasis::new(GaussianConfig::default(), 0.0, 6.0).unwrap();
    assert_eq!(b.window_len(), 19);
    let mut short = vec![0.0; 18];
    assert!(b.window_into(1.0, &mut short).is_err());
    let mut w = vec![0.0; 19];
    assert!(b.window_into(f64::NAN, &mut w).is_err());
}

#[test]
fn fast_window_matches_the_window_to_a_few_ulp() {
    for (n, wf) in [
        (50, 1.0),
        (50, 2.5),
        (20, 1.0),
        (200, 1.0),
        (200, 10.0),
        (8, 4.0),
        (7, 3.0),
        (50, 0.1),
        (50, 100.0),
    ] {
        let b = basis(n, wf);
        let l = b.window_len();
        let (mut slow, mut fast) = (vec![0.0; l], vec![0.0; l]);
        let mut worst: f64 = 0.0;
        for i in 0..4000 {
            let phi = -TAU + 3.0 * TAU * f64::from(i) / 4000.0 + 1e-3;
            let first = b.window_into(phi, &mut slow).unwrap();
            assert_eq!(
                b.fast_window_into(phi, &mut fast).unwrap(),
                first,
                "n {n} h {wf} phi {phi}"
            );
            // The middle kernel is exactly 1 (all kernels: the largest is near 1).
            assert!(l == n || fast[l / 2].to_bits() == 1.0_f64.to_bits());
            let (s_sum, f_sum): (f64, f64) = (slow.iter().sum(), fast.iter().sum());
            for (a, b) in slow.iter().zip(&fast) {
                worst = worst.max((a / s_sum - b / f_sum).abs());
            }
        }
        // The documented bound on each normalised feature, (4 sqrt(h) + 8) eps.
        let bound = (4.0 * b.width().sqrt() + 8.0) * f64::EPSILON;
        assert!(worst <= bound, "n {n} h {wf}: {worst:e} > {bound:e}");
        if (n, wf) == (50, 1.0) {
            // Measured 2.05e-15 = 9.3 eps.
            assert!(worst < 10.0 * f64::EPSILON, "{worst:e}");
        }
    }
}

#[test]
fn both_windows_are_within_the_documented_bounds_of_the_full_sum() {
    for window in WINDOWS {
        for (n, wf) in [(50, 1.0), (50, 2.5), (20, 1.0), (200, 1.0)] {
            let b = basis(n, wf);
            let l = b.window_len();
            let weights: Vec<f64> = (0..n)
                .map(|i| (0.37 * i as f64).sin() * 3.0 + 0.5)
                .collect();
            let max_w = weights.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
            let mut worst: f64 = 0.0;
            for i in 0..3000 {
                let phi = TAU * f64::from(i) / 3000.0 + 1e-4;
                // Exact: every kernel, std exp, relative to the largest.
                let rel = relative(&b, phi);
                let sum: f64 = rel.iter().sum();
                let exact: f64 = weights.iter().zip(&rel).map(|(w, p)| w * p).sum::<f64>() / sum;
                let win: f64 = weights
                    .iter()
                    .zip(scattered_by(window, &b, phi))
                    .map(|(w, p)| w * p)
                    .sum();
                worst = worst.max((win - exact).abs());
            }
            #[allow(clippy::cast_precision_loss)]
            let bound =
                (2.0 * (n - l) as f64 + 4.0 * b.width().sqrt() + 16.0) * f64::EPSILON * max_w;
            assert!(worst <= bound, "n {n} h {wf}: {worst:e} > {bound:e}");
        }
    }
}

#[test]
fn fast_window_with_explicit_centers_is_the_window() {
    let explicit = VonMisesBasis::new(BasisConfig {
        n_kernels: 3,
        width_factor: 20.0,
        centers: Some(vec![0.0, 2.0, 4.0]),
    })
    .unwrap();
    let (mut a, mut b) = (vec![0.0; 3], vec![0.0; 3]);
    assert_eq!(
        explicit.fast_window_into(1.1, &mut a).unwrap(),
        explicit.window_into(1.1, &mut b).unwrap()
    );
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
}

/// The fast Gaussian window has the exact window's start and values within
/// the documented relative bound, over the interval (including its ends and
/// the edge windows) and for several widths; outside it is the exact window.
#[test]
fn fast_gaussian_window_matches_exact_window() {
    use cyclic_basis::{GaussianBasis, GaussianConfig};
    let mut worst: f64 = 0.0;
    for (n, width_factor, s0, s1) in [
        (50, 1.0, 0.0, 1.0),
        (50, 1.1, -2.0, 3.0),
        (30, 0.5, 0.0, 10.0),
        (80, 2.0, 1.0, 2.0),
        (7, 1.0, 0.0, 1.0),
    ] {
        let b = GaussianBasis::new(
            GaussianConfig {
                n_kernels: n,
                width_factor,
            },
            s0,
            s1,
        )
        .expect("valid basis");
        let l = b.window_len();
        let (mut exact, mut fast) = (vec![0.0; l], vec![0.0; l]);
        for i in 0..=4001 {
            let s = s0 + (s1 - s0) * (f64::from(i) / 4000.0 - 0.0001);
            let first = b.window_into(s, &mut exact).expect("exact");
            let first_fast = b.fast_window_into(s, &mut fast).expect("fast");
            assert_eq!(first, first_fast, "s = {s}");
            for (e, f) in exact.iter().zip(&fast) {
                // exp turns an argument's rounding into that much relative
                // error: the two evaluations round theirs differently.
                let rel = (f - e).abs() / e / (f64::EPSILON * (1.0 - e.ln()));
                worst = worst.max(rel);
                assert!(rel <= 48.0, "s = {s}: {f} vs {e} (rel {rel:e})");
            }
        }
        assert!(matches!(
            b.fast_window_into(0.5, &mut vec![0.0; l + 1]),
            Err(Error::BufferLength { .. })
        ));
        assert!(matches!(
            b.fast_window_into(f64::NAN, &mut fast),
            Err(Error::NonFinitePhase { .. })
        ));
    }
    eprintln!("fast Gaussian window: worst difference {worst:.2} eps (1 + |ln psi|)");
}
