//! Analytic and property tests of the two bases.

use std::f64::consts::{PI, TAU};

use cyclic_basis::{Basis, BasisConfig, Error, GaussianBasis, GaussianConfig, VonMisesBasis};
use proptest::prelude::*;

fn von_mises(n: usize) -> VonMisesBasis {
    VonMisesBasis::new(BasisConfig {
        n_kernels: n,
        ..Default::default()
    })
    .expect("valid config")
}

fn eval<B: Basis>(basis: &B, x: f64, normalized: bool) -> Vec<f64> {
    let mut out = vec![0.0; basis.n_kernels()];
    if normalized {
        basis.normalized_into(x, &mut out).expect("valid input");
    } else {
        basis.evaluate_into(x, &mut out).expect("valid input");
    }
    out
}

#[test]
fn defaults_match_the_design() {
    let basis = VonMisesBasis::new(BasisConfig::default()).unwrap();
    assert_eq!(basis.n_kernels(), 50);
    assert!((basis.width() - 50.0).abs() < 1e-15);
    assert!((basis.centers()[1] - TAU / 50.0).abs() < 1e-15);
    assert!((basis.centers()[49] - 49.0 * TAU / 50.0).abs() < 1e-14);
    let gams = VonMisesBasis::new(BasisConfig::gams(40)).unwrap();
    assert!((gams.width() - 100.0).abs() < 1e-13);
}

#[test]
fn raw_kernel_matches_formula_and_peaks_at_its_center() {
    let basis = von_mises(20);
    let h = basis.width();
    for phi in [-3.0, 0.0, 0.7, 2.5, 10.0] {
        let psi = eval(&basis, phi, false);
        for (p, c) in psi.iter().zip(basis.centers()) {
            let expected = (h * ((phi - c).cos() - 1.0)).exp();
            assert!((p - expected).abs() <= 1e-13 * expected.max(1e-300) + 1e-300);
        }
    }
    for (i, &c) in basis.centers().iter().enumerate() {
        let psi = eval(&basis, c, false);
        assert!((psi[i] - 1.0).abs() < 1e-15, "peak {}", psi[i]);
        let argmax = psi
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .unwrap()
            .0;
        assert_eq!(argmax, i);
        // The normalised value also peaks there.
        let bar = eval(&basis, c, true);
        assert!(bar.iter().all(|&v| v <= bar[i]));
    }
}

#[test]
fn kernels_are_symmetric_about_their_center() {
    let basis = von_mises(16);
    for (i, &c) in basis.centers().iter().enumerate() {
        for d in [0.01, 0.2, 1.0, 3.0] {
            let a = eval(&basis, c + d, false);
            let b = eval(&basis, c - d, false);
            assert!((a[i] - b[i]).abs() < 1e-13 * a[i].max(1e-30));
        }
    }
}

#[test]
fn normalised_values_are_a_partition_of_unity() {
    let basis = VonMisesBasis::new(BasisConfig::default()).unwrap();
    for k in 0..1000 {
        let phi = -20.0 + 0.04 * f64::from(k);
        let bar = eval(&basis, phi, true);
        let sum: f64 = bar.iter().sum();
        assert!((sum - 1.0).abs() < 1e-14, "sum {sum} at {phi}");
        assert!(bar.iter().all(|&v| (0.0..=1.0).contains(&v)));
        // Normalised equals raw / sum(raw).
        let raw = eval(&basis, phi, false);
        let total: f64 = raw.iter().sum();
        for (b, r) in bar.iter().zip(&raw) {
            assert!((b - r / total).abs() <= 1e-13 * b.max(1e-16));
        }
    }
}

#[test]
fn skipped_kernels_are_negligible_and_only_far_ones_are_skipped() {
    // Default basis, h = N = 50: kernels further than about 2 rad are not
    // evaluated (set to 0); the output stays within 1e-15 of raw / sum(raw).
    let basis = VonMisesBasis::new(BasisConfig::default()).unwrap();
    let mut worst = 0.0_f64;
    let mut skipped = 0;
    for k in 0..2000 {
        let phi = -7.0 + 0.007 * f64::from(k);
        let bar = eval(&basis, phi, true);
        let raw = eval(&basis, phi, false);
        let total: f64 = raw.iter().sum();
        for ((&b, &r), &c) in bar.iter().zip(&raw).zip(basis.centers()) {
            worst = worst.max((b - r / total).abs());
            // Angular distance to the center, in [0, pi].
            let d = (phi - c).rem_euclid(TAU);
            let d = d.min(TAU - d);
            if d < 1.9 {
                assert!(b > 0.0, "kernel at {c} skipped at {phi}");
            }
            if d > 2.1 {
                assert!(b == 0.0 && r / total < 1e-30, "{b} {r} at {phi}");
            }
            if b == 0.0 {
                skipped += 1;
            }
        }
    }
    eprintln!(
        "skipped {skipped} of {} kernels, worst deviation {worst:e}",
        2000 * 50
    );
    assert!(worst < 1e-15, "{worst}");
    assert!(skipped > 2000 * 50 / 4);
}

#[test]
fn periodic_in_two_pi() {
    let basis = VonMisesBasis::new(BasisConfig::gams(50)).unwrap();
    let mut worst: f64 = 0.0;
    for k in 0..500 {
        let phi = -7.0 + 0.03 * f64::from(k);
        for normalized in [false, true] {
            let a = eval(&basis, phi, normalized);
            let b = eval(&basis, phi + TAU, normalized);
            for (x, y) in a.iter().zip(&b) {
                worst = worst.max((x - y).abs());
            }
        }
    }
    eprintln!("worst periodicity error {worst:e}");
    assert!(worst < 1e-14, "worst periodicity error {worst}");
}

#[test]
fn narrow_kernels_never_give_nan() {
    // Clustered explicit centers and a huge width: all raw values underflow at pi.
    let basis = VonMisesBasis::new(BasisConfig {
        n_kernels: 3,
        width_factor: 1e4,
        centers: Some(vec![0.0, 0.01, -0.01]),
    })
    .unwrap();
    let raw = eval(&basis, PI, false);
    assert!(raw.iter().all(|&v| v == 0.0));
    let bar = eval(&basis, PI, true);
    assert!(bar.iter().all(|v| v.is_finite()));
    assert!((bar.iter().sum::<f64>() - 1.0).abs() < 1e-15);
}

#[test]
fn bad_configs_and_buffers_are_errors() {
    let bad = |cfg: BasisConfig| VonMisesBasis::new(cfg).unwrap_err();
    assert_eq!(
        bad(BasisConfig {
            n_kernels: 0,
            ..Default::default()
        }),
        Error::TooFewKernels {
            found: 0,
            required: 1
        }
    );
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            bad(BasisConfig {
                width_factor: w,
                ..Default::default()
            }),
            Error::InvalidWidth { .. }
        ));
    }
    assert_eq!(
        bad(BasisConfig {
            n_kernels: 3,
            centers: Some(vec![0.0, 1.0]),
            ..Default::default()
        }),
        Error::CenterCount {
            found: 2,
            expected: 3
        }
    );
    assert!(matches!(
        bad(BasisConfig {
            n_kernels: 2,
            centers: Some(vec![0.0, f64::NAN]),
            ..Default::default()
        }),
        Error::NonFiniteCenter { index: 1, .. }
    ));
    let basis = von_mises(5);
    let mut short = vec![0.0; 4];
    assert_eq!(
        basis.normalized_into(0.0, &mut short),
        Err(Error::BufferLength {
            found: 4,
            expected: 5
        })
    );
    assert!(basis.evaluate_into(0.0, &mut [0.0; 6]).is_err());
    assert!(matches!(
        basis.normalized_into(f64::NAN, &mut [0.0; 5]),
        Err(Error::NonFinitePhase { .. })
    ));

    let g = |n, w, s0, s1| {
        GaussianBasis::new(
            GaussianConfig {
                n_kernels: n,
                width_factor: w,
            },
            s0,
            s1,
        )
    };
    assert!(matches!(
        g(0, 1.0, 0.0, 1.0),
        Err(Error::TooFewKernels { .. })
    ));
    assert!(matches!(
        g(5, 1.0, 1.0, 1.0),
        Err(Error::InvalidInterval { .. })
    ));
    assert!(matches!(
        g(5, 1.0, 2.0, 1.0),
        Err(Error::InvalidInterval { .. })
    ));
    assert!(matches!(
        g(5, 1.0, 0.0, f64::INFINITY),
        Err(Error::InvalidInterval { .. })
    ));
    assert!(matches!(
        g(5, -1.0, 0.0, 1.0),
        Err(Error::InvalidWidth { .. })
    ));
    let gb = g(5, 1.0, 0.0, 1.0).unwrap();
    assert!(gb.normalized_into(0.5, &mut [0.0; 3]).is_err());
    assert!(gb.evaluate_into(f64::INFINITY, &mut [0.0; 5]).is_err());
}

#[test]
fn gaussian_centers_width_and_values() {
    let basis = GaussianBasis::new(GaussianConfig::default(), 1.0, 50.0).unwrap();
    assert_eq!(basis.n_kernels(), 50);
    assert!((basis.spacing() - 1.0).abs() < 1e-15);
    assert!((basis.sigma() - 1.0).abs() < 1e-15);
    assert!((basis.centers()[0] - 1.0).abs() < 1e-15);
    assert!((basis.centers()[49] - 50.0).abs() < 1e-15);
    let raw = eval(&basis, 10.5, false);
    for (p, c) in raw.iter().zip(basis.centers()) {
        let d: f64 = 10.5 - c;
        let expected = (-(d * d) / 2.0).exp();
        assert!((p - expected).abs() <= 1e-14 * expected.max(1e-300));
    }
    // Symmetric about the midpoint between kernels 9 and 10 (centers 10, 11).
    assert!((raw[9] - raw[10]).abs() < 1e-15);
    let one = GaussianBasis::new(
        GaussianConfig {
            n_kernels: 1,
            width_factor: 1.0,
        },
        0.0,
        2.0,
    )
    .unwrap();
    assert!((one.centers()[0] - 1.0).abs() < 1e-15);
    assert!((eval(&one, 17.0, true)[0] - 1.0).abs() < 1e-15);
}

#[test]
fn gaussian_normalised_is_finite_far_outside() {
    let basis = GaussianBasis::new(GaussianConfig::default(), -PI, 2.0 * PI).unwrap();
    for s in [
        -1e300,
        -1e6,
        -100.0,
        -PI,
        0.0,
        5.0,
        2.0 * PI,
        1e3,
        1e200,
        f64::MAX,
    ] {
        let bar = eval(&basis, s, true);
        assert!(bar.iter().all(|v| v.is_finite() && *v >= 0.0), "at {s}");
        assert!((bar.iter().sum::<f64>() - 1.0).abs() < 1e-14, "at {s}");
    }
    let far = eval(&basis, 1e3, true);
    assert!((far[49] - 1.0).abs() < 1e-15);
    let far = eval(&basis, -1e3, true);
    assert!((far[0] - 1.0).abs() < 1e-15);
}

#[test]
fn serde_goes_through_the_constructor() {
    let basis = VonMisesBasis::new(BasisConfig::gams(7)).unwrap();
    let json = serde_json::to_string(&basis).unwrap();
    let back: VonMisesBasis = serde_json::from_str(&json).unwrap();
    assert_eq!(back, basis);
    assert!(serde_json::from_str::<VonMisesBasis>(r#"{"n_kernels":0}"#).is_err());
    assert!(serde_json::from_str::<BasisConfig>(r#"{"n_kernel":3}"#).is_err());
    let cfg: BasisConfig = serde_json::from_str(r#"{"n_kernels":3}"#).unwrap();
    assert!((cfg.width_factor - 1.0).abs() < 1e-15);

    let g = GaussianBasis::new(GaussianConfig::default(), 0.5, 3.0).unwrap();
    let json = serde_json::to_string(&g).unwrap();
    let back: GaussianBasis = serde_json::from_str(&json).unwrap();
    assert_eq!(back, g);
    let reversed = r#"{"config":{"n_kernels":3,"width_factor":1.0},"s0":3.0,"s1":1.0}"#;
    assert!(serde_json::from_str::<GaussianBasis>(reversed).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn von_mises_invariants(phi in -1e4f64..1e4, n in 1usize..80, w in 0.2f64..4.0) {
        let basis = VonMisesBasis::new(BasisConfig { n_kernels: n, width_factor: w, centers: None }).unwrap();
        let bar = eval(&basis, phi, true);
        prop_assert!(bar.iter().all(|v| v.is_finite() && *v >= 0.0 && *v <= 1.0));
        prop_assert!((bar.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        let raw = eval(&basis, phi, false);
        prop_assert!(raw.iter().all(|v| *v > 0.0 && *v <= 1.0));
    }

    #[test]
    fn gaussian_invariants(s in -1e3f64..1e3, n in 1usize..80, w in 0.2f64..4.0) {
        let basis = GaussianBasis::new(GaussianConfig { n_kernels: n, width_factor: w }, -2.0, 5.0).unwrap();
        let bar = eval(&basis, s, true);
        prop_assert!(bar.iter().all(|v| v.is_finite() && *v >= 0.0 && *v <= 1.0));
        prop_assert!((bar.iter().sum::<f64>() - 1.0).abs() < 1e-13);
    }
}
