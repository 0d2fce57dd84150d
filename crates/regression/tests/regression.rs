//! Known-answer tests of the three regression modes.

use cyclic_basis::{Basis, BasisConfig, GaussianBasis, GaussianConfig, VonMisesBasis};
use cyclic_regression::{
    Error, Fit, Mode, NormalEquations, RegressionConfig, Residuals, Rls, WindowedBasis, fit,
    fit_multi, fit_multi_rows, fit_multi_windowed, fit_windowed,
};
use faer::linalg::solvers::Solve;

/// Drifting phase over about `cycles` turns: irregular spacing, like a demo.
fn phases(samples: usize, cycles: f64) -> Vec<f64> {
    #[allow(clippy::cast_precision_loss)]
    let step = cycles * std::f64::consts::TAU / samples as f64;
    (0..samples)
        .map(|j| {
            #[allow(clippy::cast_precision_loss)]
            let t = j as f64;
            step * t + 0.4 * (0.003 * t).sin()
        })
        .collect()
}

fn w_true(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            #[allow(clippy::cast_precision_loss)]
            let x = i as f64;
            (1.3 * x).sin() + 0.5 * (0.37 * x).cos()
        })
        .collect()
}

fn predict<B: Basis>(basis: &B, w: &[f64], x: f64) -> f64 {
    let mut psi = vec![0.0; basis.n_kernels()];
    basis.normalized_into(x, &mut psi).expect("valid phase");
    w.iter().zip(&psi).map(|(a, b)| a * b).sum()
}

fn targets_from<B: Basis>(basis: &B, w: &[f64], xs: &[f64]) -> Vec<f64> {
    xs.iter().map(|&x| predict(basis, w, x)).collect()
}

fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs())).max(1e-300);
    a.iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn bits(fit: &Fit) -> Vec<u64> {
    fit.weights.iter().map(|w| w.to_bits()).collect()
}

fn with_mode(mode: Mode) -> RegressionConfig {
    RegressionConfig {
        mode,
        ..Default::default()
    }
}

fn no_ridge(mode: Mode) -> RegressionConfig {
    RegressionConfig {
        mode,
        ridge: 0.0,
        ..Default::default()
    }
}

fn von_mises(n_kernels: usize) -> VonMisesBasis {
    VonMisesBasis::new(BasisConfig {
        n_kernels,
        ..Default::default()
    })
    .expect("valid basis")
}

fn default_basis() -> VonMisesBasis {
    von_mises(50)
}

#[test]
fn batch_recovers_known_weights() {
    let basis = default_basis();
    let xs = phases(16_500, 30.0);
    let w = w_true(50);
    let f = targets_from(&basis, &w, &xs);
    let fit = fit(&basis, &xs, &f, &no_ridge(Mode::Batch)).unwrap();
    let err = max_rel_diff(&fit.weights, &w);
    let d = &fit.diagnostics;
    eprintln!(
        "batch recovery: max rel weight error {err:e}, cond {:e}, rms {:e}",
        d.condition_estimate, d.residual_rms
    );
    assert!(err < 1e-9, "{err}");
    assert!(d.residual_rms < 1e-12);
    assert!((d.r_squared - 1.0).abs() < 1e-12);
    assert_eq!(d.samples, 16_500);
    assert!(d.ridge_used.abs() < 1e-300);
    assert!(d.condition_estimate > 1.0 && d.condition_estimate < 1e10);

    // The default relative ridge (1e-12) changes nothing visible.
    let fit_default =
        cyclic_regression::fit(&basis, &xs, &f, &RegressionConfig::default()).unwrap();
    assert!(max_rel_diff(&fit_default.weights, &w) < 1e-7);
    assert!(fit_default.diagnostics.ridge_used > 0.0);
}

#[test]
fn batch_recovers_gaussian_startup_weights() {
    let basis = GaussianBasis::new(GaussianConfig::default(), 1.0, 7.5).unwrap();
    #[allow(clippy::cast_precision_loss)]
    let xs: Vec<f64> = (0..800)
        .map(|j| 1.0 + 6.5 * (j as f64 / 799.0).powf(1.3))
        .collect();
    let w = w_true(50);
    let f = targets_from(&basis, &w, &xs);
    let fit = fit(&basis, &xs, &f, &no_ridge(Mode::Batch)).unwrap();
    let err = max_rel_diff(&fit.weights, &w);
    eprintln!(
        "gaussian recovery: max rel weight error {err:e}, cond {:e}",
        fit.diagnostics.condition_estimate
    );
    assert!(err < 1e-6, "{err}");
    assert!(fit.diagnostics.residual_rms < 1e-12);
}

#[test]
fn multi_rhs_equals_separate_solves() {
    let basis = default_basis();
    let xs = phases(5_000, 12.0);
    let f: Vec<Vec<f64>> = (0..3)
        .map(|k| {
            xs.iter()
                .map(|x| {
                    #[allow(clippy::cast_precision_loss)]
                    let kf = k as f64 + 1.0;
                    (kf * x).cos() + 0.1 * kf
                })
                .collect()
        })
        .collect();
    let views: Vec<&[f64]> = f.iter().map(Vec::as_slice).collect();
    for mode in [Mode::Batch, Mode::Lwr, Mode::Rls] {
        let cfg = with_mode(mode);
        let joint = fit_multi(&basis, &xs, &views, &cfg).unwrap();
        for (k, target) in f.iter().enumerate() {
            let single = fit(&basis, &xs, target, &cfg).unwrap();
            // Bit for bit.
            assert_eq!(bits(&joint[k]), bits(&single), "{mode:?}, rhs {k}");
            assert_eq!(joint[k].diagnostics, single.diagnostics);
        }
    }
}

#[test]
fn rls_without_forgetting_equals_batch() {
    let basis = default_basis();
    let xs = phases(16_500, 30.0);
    let f: Vec<f64> = xs.iter().map(|x| x.cos() + 0.3 * (3.0 * x).sin()).collect();
    let batch = fit(&basis, &xs, &f, &no_ridge(Mode::Batch)).unwrap();
    let rls = fit(&basis, &xs, &f, &no_ridge(Mode::Rls)).unwrap();
    let err = max_rel_diff(&rls.weights, &batch.weights);
    eprintln!(
        "rls(1.0, p0 1e8) vs batch: max rel diff {err:e}; cond(P) {:e}",
        rls.diagnostics.condition_estimate
    );
    assert!(err < 1e-8, "{err}");
    assert!((rls.diagnostics.ridge_used - 1e-8).abs() < 1e-20);
}

#[test]
fn rls_matches_batch_with_equivalent_ridge() {
    // P0 = p0 I is exactly an absolute ridge 1 / p0: compare with a small p0.
    let basis = von_mises(20);
    let xs = phases(3_000, 8.0);
    let f: Vec<f64> = xs.iter().map(|x| (2.0 * x).sin()).collect();
    let p0 = 10.0;
    let mut rls = Rls::new(
        20,
        &RegressionConfig {
            p0,
            ..Default::default()
        },
    )
    .unwrap();
    let mut ne = NormalEquations::new(20, 1).unwrap();
    let mut psi = vec![0.0; 20];
    for (&x, &t) in xs.iter().zip(&f) {
        basis.normalized_into(x, &mut psi).unwrap();
        rls.update(&psi, t).unwrap();
        ne.add_sample(&psi, &[t]).unwrap();
    }
    // Relative ridge r gives lambda = r * tr(G) / N; choose r so that lambda = 1 / p0.
    let trace_mean: f64 = xs.len() as f64 * {
        // tr(G) = sum_j |psi_j|^2; recompute directly.
        let mut s = 0.0;
        for &x in &xs {
            basis.normalized_into(x, &mut psi).unwrap();
            s += psi.iter().map(|p| p * p).sum::<f64>();
        }
        s / xs.len() as f64
    } / 20.0;
    let cfg = RegressionConfig {
        ridge: 1.0 / p0 / trace_mean,
        ..Default::default()
    };
    let batch = ne.solve(&cfg).unwrap().pop().unwrap();
    assert!((batch.diagnostics.ridge_used - 0.1).abs() < 1e-12);
    let err = max_rel_diff(rls.weights(), &batch.weights);
    eprintln!("rls(p0 = 10) vs batch(ridge 0.1): max rel diff {err:e}");
    assert!(err < 1e-10, "{err}");
}

#[test]
fn the_three_modes_agree_on_a_smooth_problem() {
    let basis = default_basis();
    let xs = phases(16_500, 30.0);
    let smooth = |x: f64| x.cos() + 0.5 * (2.0 * x).sin() - 0.2;
    let f: Vec<f64> = xs.iter().map(|&x| smooth(x)).collect();
    let fits: Vec<Fit> = [Mode::Batch, Mode::Lwr, Mode::Rls]
        .into_iter()
        .map(|mode| fit(&basis, &xs, &f, &with_mode(mode)).unwrap())
        .collect();
    let grid: Vec<f64> = (0..1000).map(|k| 0.00628 * f64::from(k)).collect();
    let curve = |fit: &Fit| -> Vec<f64> {
        grid.iter()
            .map(|&x| predict(&basis, &fit.weights, x))
            .collect()
    };
    let truth: Vec<f64> = grid.iter().map(|&x| smooth(x)).collect();
    let batch_err = max_rel_diff(&curve(&fits[0]), &truth);
    let lwr_err = max_rel_diff(&curve(&fits[1]), &truth);
    let rls_vs_batch = max_rel_diff(&fits[2].weights, &fits[0].weights);
    eprintln!(
        "smooth: batch curve err {batch_err:e}, lwr curve err {lwr_err:e} (r2 {}), rls vs batch weights {rls_vs_batch:e}",
        fits[1].diagnostics.r_squared
    );
    assert!(batch_err < 1e-4, "{batch_err}");
    assert!(lwr_err < 5e-2, "{lwr_err}");
    assert!(
        lwr_err > batch_err,
        "LWR is an approximation of the least-squares fit"
    );
    assert!(rls_vs_batch < 1e-6, "{rls_vs_batch}");
    assert!(fits[1].diagnostics.r_squared > 0.998);
}

#[test]
fn forgetting_tracks_a_changed_target() {
    let basis = von_mises(20);
    let xs = phases(8_000, 20.0);
    let before = |x: f64| x.cos();
    let after = |x: f64| 0.5 * (2.0 * x).sin() + 1.0;
    let f: Vec<f64> = xs
        .iter()
        .enumerate()
        .map(|(j, &x)| if j < 4_000 { before(x) } else { after(x) })
        .collect();
    let err_after = |forgetting: f64| {
        let cfg = RegressionConfig {
            mode: Mode::Rls,
            forgetting,
            ..Default::default()
        };
        let fit = fit(&basis, &xs, &f, &cfg).unwrap();
        (0..200)
            .map(|k| {
                let x = 0.0314 * f64::from(k);
                (predict(&basis, &fit.weights, x) - after(x)).abs()
            })
            .fold(0.0, f64::max)
    };
    let tracked = err_after(0.995);
    let remembered = err_after(1.0);
    eprintln!("forgetting: max error vs new target {tracked:e} (0.995), {remembered:e} (1.0)");
    assert!(tracked < 1e-3, "{tracked}");
    assert!(remembered > 0.1, "{remembered}");
}

#[test]
fn degenerate_problems_are_typed_errors() {
    let basis = default_basis();
    let cfg = RegressionConfig::default();
    assert_eq!(fit(&basis, &[], &[], &cfg).unwrap_err(), Error::NoSamples);
    let xs = phases(30, 1.0);
    let f = vec![1.0; 30];
    assert_eq!(
        fit(&basis, &xs, &f, &cfg).unwrap_err(),
        Error::TooFewSamples {
            found: 30,
            required: 50
        }
    );
    // LWR and RLS are well-defined with few samples.
    for mode in [Mode::Lwr, Mode::Rls] {
        let few = fit(&basis, &xs, &f, &with_mode(mode)).unwrap();
        assert!(few.weights.iter().all(|w| w.is_finite()));
    }
    let xs = phases(100, 2.0);
    let mut f = vec![0.5; 100];
    f[37] = f64::NAN;
    for mode in [Mode::Batch, Mode::Lwr, Mode::Rls] {
        assert!(matches!(
            fit(&basis, &xs, &f, &with_mode(mode)),
            Err(Error::NonFiniteTarget {
                sample: 37,
                rhs: 0,
                ..
            })
        ));
    }
    assert_eq!(
        fit(&basis, &xs, &f[..99], &cfg).unwrap_err(),
        Error::TargetLength {
            found: 99,
            expected: 100
        }
    );
    let mut bad_phase = xs.clone();
    bad_phase[3] = f64::INFINITY;
    assert!(matches!(
        fit(&basis, &bad_phase, &[0.0; 100], &cfg),
        Err(Error::Basis(_))
    ));
    assert!(matches!(
        fit_multi(&basis, &xs, &[], &cfg),
        Err(Error::EmptyDimension { .. })
    ));

    let mut ne = NormalEquations::new(3, 2).unwrap();
    assert_eq!(
        ne.add_sample(&[1.0, 0.0], &[0.0, 0.0]),
        Err(Error::FeatureLength {
            found: 2,
            expected: 3
        })
    );
    assert_eq!(
        ne.add_sample(&[1.0, 0.0, 0.0], &[0.0]),
        Err(Error::TargetLength {
            found: 1,
            expected: 2
        })
    );
    assert!(matches!(
        ne.add_sample(&[1.0, f64::NAN, 0.0], &[0.0, 0.0]),
        Err(Error::NonFiniteFeature {
            sample: 0,
            index: 1,
            ..
        })
    ));
    assert_eq!(ne.samples(), 0);
    for _ in 0..5 {
        ne.add_sample(&[0.0; 3], &[1.0, 2.0]).unwrap();
    }
    assert!(matches!(ne.solve(&cfg), Err(Error::Singular { .. })));

    // Targets near the f64 range: an error or finite weights, never NaN.
    let huge = vec![1e308; 100];
    for mode in [Mode::Batch, Mode::Lwr, Mode::Rls] {
        match fit(&basis, &xs, &huge, &with_mode(mode)) {
            Ok(fit) => {
                assert!(fit.weights.iter().all(|w| w.is_finite()), "{mode:?}");
                assert!(!fit.diagnostics.residual_rms.is_nan(), "{mode:?}");
                assert!(!fit.diagnostics.r_squared.is_nan(), "{mode:?}");
            }
            Err(e) => assert!(
                matches!(
                    e,
                    Error::NonFiniteWeights { rhs: 0 } | Error::RlsBreakdown { .. }
                ),
                "{mode:?}: {e:?}"
            ),
        }
    }
    let mut ne = NormalEquations::new(2, 1).unwrap();
    for k in 0..4 {
        let psi = if k % 2 == 0 { [1.0, 0.0] } else { [0.0, 1.0] };
        ne.add_sample(&psi, &[f64::MAX]).unwrap();
    }
    assert_eq!(
        ne.solve(&cfg).unwrap_err(),
        Error::NonFiniteWeights { rhs: 0 }
    );
    let mut ne = NormalEquations::new(2, 1).unwrap();
    for _ in 0..3 {
        ne.add_sample(&[1e200, 1.0], &[1.0]).unwrap();
    }
    assert!(matches!(ne.solve(&cfg), Err(Error::Singular { .. })));
    let mut rls = Rls::new(
        2,
        &RegressionConfig {
            forgetting: 1e-300,
            ..Default::default()
        },
    )
    .unwrap();
    let mut outcome = Ok(0.0);
    for _ in 0..3 {
        outcome = rls.update(&[0.5, 0.5], 1.0);
    }
    assert!(matches!(outcome, Err(Error::RlsBreakdown { .. })));
    assert!(rls.condition_estimate().unwrap().is_infinite());

    let mut rls = Rls::new(3, &cfg).unwrap();
    assert!(rls.update(&[0.0; 2], 0.0).is_err());
    assert!(matches!(
        rls.update(&[0.2; 3], f64::NAN),
        Err(Error::NonFiniteTarget { sample: 0, .. })
    ));

    for bad in [
        RegressionConfig {
            ridge: -1.0,
            ..cfg.clone()
        },
        RegressionConfig {
            forgetting: 0.0,
            ..cfg.clone()
        },
        RegressionConfig {
            forgetting: 1.5,
            ..cfg.clone()
        },
        RegressionConfig {
            p0: f64::NAN,
            ..cfg.clone()
        },
        RegressionConfig {
            max_condition: 1.0,
            ..cfg.clone()
        },
    ] {
        assert!(matches!(bad.validate(), Err(Error::InvalidConfig { .. })));
        assert!(fit(&basis, &xs, &[0.0; 100], &bad).is_err());
    }
}

#[test]
fn unvisited_kernels_trigger_the_documented_ridge_fallback() {
    let basis = default_basis();
    // Phases only in [0, 1] rad: most kernels are never reached.
    #[allow(clippy::cast_precision_loss)]
    let xs: Vec<f64> = (0..2_000).map(|j| j as f64 / 2_000.0).collect();
    let f: Vec<f64> = xs.iter().map(|x| x.sin()).collect();
    let cfg = RegressionConfig::default();
    let fit = fit(&basis, &xs, &f, &cfg).unwrap();
    let d = &fit.diagnostics;
    eprintln!(
        "partial coverage: ridge_used {:e}, cond {:e}, rms {:e}",
        d.ridge_used, d.condition_estimate, d.residual_rms
    );
    assert!(fit.weights.iter().all(|w| w.is_finite()));
    assert!((d.condition_estimate / cfg.max_condition - 1.0).abs() < 1e-6);
    assert!(d.ridge_used > 0.0);
    // The ridge's bias on the visited range: 1.8e-4 for a unit sine at the
    // default cap 3e5 (below 1e-4 at 1e7).
    assert!(d.residual_rms < 3e-4, "{}", d.residual_rms);
    // Kernels on the far side of the circle get weights near 0.
    assert!(fit.weights[25].abs() < 1e-3, "{}", fit.weights[25]);
}

#[test]
fn normal_equation_diagnostics_agree_with_the_exact_pass() {
    let basis = default_basis();
    let xs = phases(4_000, 10.0);
    // Not representable exactly by 50 kernels: a residual remains.
    let f: Vec<f64> = xs.iter().map(|x| (40.0 * x).sin() + x.cos()).collect();
    let exact = fit(&basis, &xs, &f, &RegressionConfig::default()).unwrap();
    let mut ne = NormalEquations::new(50, 1).unwrap();
    let mut psi = vec![0.0; 50];
    for (&x, &t) in xs.iter().zip(&f) {
        basis.normalized_into(x, &mut psi).unwrap();
        ne.add_sample(&psi, &[t]).unwrap();
    }
    let summed = ne
        .solve(&RegressionConfig::default())
        .unwrap()
        .pop()
        .unwrap();
    assert_eq!(summed.weights, exact.weights);
    let (a, b) = (&summed.diagnostics, &exact.diagnostics);
    eprintln!(
        "diagnostics: rms {:e} vs {:e}, r2 {} vs {}",
        a.residual_rms, b.residual_rms, a.r_squared, b.r_squared
    );
    assert!(b.residual_rms > 0.1);
    assert!((a.residual_rms - b.residual_rms).abs() < 1e-6 * b.residual_rms.max(1.0));
    assert!((a.r_squared - b.r_squared).abs() < 1e-6);
}

#[test]
fn fits_are_deterministic_and_configs_round_trip() {
    let basis = default_basis();
    let xs = phases(3_000, 7.0);
    let f: Vec<f64> = xs.iter().map(|x| x.cos()).collect();
    for mode in [Mode::Batch, Mode::Lwr, Mode::Rls] {
        let cfg = with_mode(mode);
        let a = fit(&basis, &xs, &f, &cfg).unwrap();
        let b = fit(&basis, &xs, &f, &cfg).unwrap();
        assert_eq!(bits(&a), bits(&b));
        let json = serde_json::to_string(&cfg).unwrap();
        assert_eq!(
            serde_json::from_str::<RegressionConfig>(&json).unwrap(),
            cfg
        );
    }
    let cfg: RegressionConfig = serde_json::from_str(r#"{"mode":"lwr"}"#).unwrap();
    assert_eq!(cfg.mode, Mode::Lwr);
    assert!(serde_json::from_str::<RegressionConfig>(r#"{"ridg":1}"#).is_err());
}

#[test]
fn demos_added_one_by_one_equal_their_concatenation() {
    let basis = default_basis();
    let all = phases(6_000, 15.0);
    let f: Vec<f64> = all
        .iter()
        .map(|x| (2.0 * x).cos() - 0.3 * x.sin())
        .collect();
    let g: Vec<f64> = all.iter().map(|x| x.sin()).collect();
    let cuts = [0, 1_700, 4_100, 6_000];
    let mut ne = NormalEquations::new(50, 2).unwrap();
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        ne.add_demo(&basis, &all[a..b], &[&f[a..b], &g[a..b]])
            .unwrap();
    }
    assert_eq!(ne.samples(), 6_000);
    let split = ne.solve(&RegressionConfig::default()).unwrap();
    let joint = fit_multi(&basis, &all, &[&f, &g], &RegressionConfig::default()).unwrap();
    for (s, j) in split.iter().zip(&joint) {
        assert_eq!(bits(s), bits(j));
    }

    // A bad second demo is rejected whole, naming its sample's stack index.
    let mut bad = g[100..200].to_vec();
    bad[5] = f64::INFINITY;
    let before = ne.clone();
    assert!(matches!(
        ne.add_demo(&basis, &all[100..200], &[&f[100..200], &bad]),
        Err(Error::NonFiniteTarget {
            sample: 6_005,
            rhs: 1,
            ..
        })
    ));
    assert_eq!(ne, before);
    assert!(matches!(
        ne.add_demo(&basis, &all[..10], &[&f[..10]]),
        Err(Error::TargetLength {
            found: 1,
            expected: 2
        })
    ));
    assert!(matches!(
        ne.add_demo(&von_mises(20), &all[..10], &[&f[..10], &g[..10]]),
        Err(Error::FeatureLength {
            found: 20,
            expected: 50
        })
    ));
}

/// The straightforward normal equations, accumulated sample by sample
/// (upper triangle, in stack order) and solved without ridge by Cholesky:
/// the oracle for the blocked accumulation.
fn oracle_weights<B: Basis>(basis: &B, xs: &[f64], targets: &[&[f64]]) -> Vec<Vec<f64>> {
    let n = basis.n_kernels();
    let m = targets.len();
    let mut g = faer::Mat::<f64>::zeros(n, n);
    let mut r = faer::Mat::<f64>::zeros(n, m);
    let mut psi = vec![0.0; n];
    for (j, &x) in xs.iter().enumerate() {
        basis.normalized_into(x, &mut psi).expect("valid phase");
        for a in 0..n {
            for b in a..n {
                g[(a, b)] += psi[a] * psi[b];
            }
            for (k, t) in targets.iter().enumerate() {
                r[(a, k)] += psi[a] * t[j];
            }
        }
    }
    let g = faer::Mat::from_fn(n, n, |a, b| if a <= b { g[(a, b)] } else { g[(b, a)] });
    let w = g
        .llt(faer::Side::Lower)
        .expect("positive definite")
        .solve(&r);
    (0..m)
        .map(|k| (0..n).map(|i| w[(i, k)]).collect())
        .collect()
}

/// Exact residual rms of `w` on the samples, summed in stack order.
fn oracle_rms<B: Basis>(basis: &B, xs: &[f64], f: &[f64], w: &[f64]) -> f64 {
    let sse: f64 = xs
        .iter()
        .zip(f)
        .map(|(&x, &t)| (t - predict(basis, w, x)).powi(2))
        .sum();
    #[allow(clippy::cast_precision_loss)]
    let n = xs.len() as f64;
    (sse / n).sqrt()
}

/// Three right-hand sides with structure finer than the kernels (so the
/// residuals are not zero).
fn three_targets(xs: &[f64]) -> Vec<Vec<f64>> {
    (1..=3)
        .map(|k| {
            xs.iter()
                .map(|&x| (f64::from(k) * x).cos() + 0.3 * (37.0 * x).sin() + 0.1)
                .collect()
        })
        .collect()
}

#[test]
fn blocked_accumulation_equals_sample_by_sample() {
    let basis = default_basis();
    // Fewer samples than one block, a few blocks with a remainder, the painting size.
    for (samples, cycles) in [(120, 1.0), (1_000, 2.0), (16_500, 30.0)] {
        let xs = phases(samples, cycles);
        let f = three_targets(&xs);
        let views: Vec<&[f64]> = f.iter().map(Vec::as_slice).collect();
        let fits = fit_multi(&basis, &xs, &views, &no_ridge(Mode::Batch)).unwrap();
        let oracle = oracle_weights(&basis, &xs, &views);
        for (k, (fit, w)) in fits.iter().zip(&oracle).enumerate() {
            let err = max_rel_diff(&fit.weights, w);
            let rms = oracle_rms(&basis, &xs, &f[k], w);
            let rms_err = (fit.diagnostics.residual_rms - rms).abs() / rms;
            eprintln!(
                "blocked vs sample-by-sample, {samples} samples, rhs {k}: weights {err:e}, \
                 rms {rms_err:e} (rms {rms:e}, cond {:e})",
                fit.diagnostics.condition_estimate
            );
            assert!(rms > 0.05);
            // Both are solutions to rounding; they may differ by about cond * eps.
            let cond = fit.diagnostics.condition_estimate;
            assert!(err < 1e-12_f64.max(10.0 * cond * f64::EPSILON), "{err}");
            assert!(rms_err < 1e-12, "{rms_err}");
        }
    }
}

/// A smooth target with a fast component: `sin 3x + 0.2 cos 29x`.
fn two_tone(xs: &[f64]) -> Vec<f64> {
    xs.iter()
        .map(|x| (3.0 * x).sin() + 0.2 * (29.0 * x).cos())
        .collect()
}

#[test]
fn feature_cache_limit_changes_no_bits() {
    let basis = default_basis();
    let n = basis.n_kernels();
    let limit = cyclic_regression::FEATURE_CACHE_BYTES / (8 * n);
    // Just below the limit (features kept) and just above (evaluated twice).
    for samples in [limit - 10, limit + 10] {
        let xs = phases(samples, 60.0);
        let f = two_tone(&xs);
        let cfg = RegressionConfig::default();
        let fitted = fit(&basis, &xs, &f, &cfg).unwrap();
        let mut ne = NormalEquations::new(n, 1).unwrap();
        ne.add_demo(&basis, &xs, &[&f]).unwrap();
        let direct = ne.solve(&cfg).unwrap().pop().unwrap();
        assert_eq!(bits(&fitted), bits(&direct), "{samples} samples");
        // The exact residual, summed in stack order like the second pass.
        let mut sse = 0.0;
        for (&x, &t) in xs.iter().zip(&f) {
            let r = t - predict(&basis, &fitted.weights, x);
            sse += r * r;
        }
        #[allow(clippy::cast_precision_loss)]
        let rms = (sse / samples as f64).sqrt();
        assert_eq!(
            fitted.diagnostics.residual_rms.to_bits(),
            rms.to_bits(),
            "{samples} samples"
        );
    }
}

#[test]
fn windowed_fit_agrees_with_the_dense_fit() {
    // von Mises (windows wrap past the last kernel) at the default and the
    // narrow preset, and Gaussian start-up kernels (windows clipped at the ends).
    let vm = default_basis();
    let narrow = VonMisesBasis::new(BasisConfig {
        n_kernels: 50,
        width_factor: 2.5,
        ..Default::default()
    })
    .unwrap();
    assert_eq!(vm.window_len(), 21);
    assert!(narrow.window_len() < 21);
    let xs = phases(16_500, 30.0);
    let f = three_targets(&xs);
    let views: Vec<&[f64]> = f.iter().map(Vec::as_slice).collect();
    let cfg = no_ridge(Mode::Batch);
    for basis in [&vm, &narrow] {
        let dense = fit_multi(basis, &xs, &views, &cfg).unwrap();
        let windowed = fit_multi_windowed(basis, &xs, &views, &cfg).unwrap();
        for (k, (a, b)) in windowed.iter().zip(&dense).enumerate() {
            let err = max_rel_diff(&a.weights, &b.weights);
            let cond = b.diagnostics.condition_estimate;
            let rms_err = (a.diagnostics.residual_rms - b.diagnostics.residual_rms).abs()
                / b.diagnostics.residual_rms;
            eprintln!(
                "windowed vs dense, rhs {k}: weights {err:e}, rms {rms_err:e}, cond {cond:e}"
            );
            assert!(err < 1e-12_f64.max(10.0 * cond * f64::EPSILON), "{err}");
            assert!(rms_err < 1e-12, "{rms_err}");
            assert!(b.diagnostics.residual_rms > 0.05);
            assert_eq!(a.diagnostics.samples, b.diagnostics.samples);
            let cond_err = (a.diagnostics.condition_estimate - cond).abs() / cond;
            assert!(cond_err < 1e-9, "{cond_err}");
        }
    }
    // The start-up system's Gaussians on a stretch of clock phase, with
    // samples beyond both ends of the interval.
    let gaussian = GaussianBasis::new(GaussianConfig::default(), 0.5, 7.0).unwrap();
    assert!(gaussian.window_len() < 50);
    let s: Vec<f64> = (0..900).map(|j| 0.2 + 0.0075 * f64::from(j)).collect();
    let g: Vec<f64> = s.iter().map(|x| (1.7 * x).sin() * x).collect();
    let dense = fit(&gaussian, &s, &g, &RegressionConfig::default()).unwrap();
    let windowed = fit_windowed(&gaussian, &s, &g, &RegressionConfig::default()).unwrap();
    let err = max_rel_diff(&windowed.weights, &dense.weights);
    let cond = dense.diagnostics.condition_estimate;
    assert!(err < 1e-12_f64.max(10.0 * cond * f64::EPSILON), "{err}");
    assert!(windowed.diagnostics.r_squared > 0.999);
    // Same input, same bits.
    let again = fit_windowed(&gaussian, &s, &g, &RegressionConfig::default()).unwrap();
    assert_eq!(bits(&windowed), bits(&again));
    assert_eq!(windowed.diagnostics, again.diagnostics);
}

#[test]
fn windowed_fit_recovers_known_weights() {
    let basis = default_basis();
    let w = w_true(50);
    let xs = phases(5_000, 12.0);
    let f = targets_from(&basis, &w, &xs);
    let fitted = fit_windowed(&basis, &xs, &f, &no_ridge(Mode::Batch)).unwrap();
    let err = max_rel_diff(&fitted.weights, &w);
    assert!(err < 1e-8, "{err}");
    assert!(fitted.diagnostics.residual_rms < 1e-10);
    // LWR and RLS go through the dense features: same bits as `fit`.
    for mode in [Mode::Lwr, Mode::Rls] {
        let a = fit_windowed(&basis, &xs, &f, &with_mode(mode)).unwrap();
        let b = fit(&basis, &xs, &f, &with_mode(mode)).unwrap();
        assert_eq!(bits(&a), bits(&b), "{mode:?}");
    }
}

#[test]
fn windows_equal_zero_padded_dense_samples() {
    // A window that wraps past the last kernel, one inside, and the full set.
    let n = 8;
    let windows: [(usize, &[f64]); 4] = [
        (6, &[0.1, 0.5, 0.3, 0.1]),
        (1, &[0.25, 0.5, 0.25]),
        (0, &[0.1, 0.1, 0.1, 0.1, 0.2, 0.2, 0.1, 0.1]),
        (7, &[0.6, 0.4]),
    ];
    let mut windowed = NormalEquations::new(n, 2).unwrap();
    let mut dense = NormalEquations::new(n, 2).unwrap();
    for rep in 0..6 {
        for (k, (first, psi)) in windows.iter().enumerate() {
            #[allow(clippy::cast_precision_loss)]
            let t = [(rep * 4 + k) as f64 * 0.37 - 1.0, 2.0 - 0.1 * k as f64];
            windowed.add_window(*first, psi, &t).unwrap();
            let mut full = vec![0.0; n];
            for (a, &p) in psi.iter().enumerate() {
                full[(first + a) % n] = p;
            }
            dense.add_sample(&full, &t).unwrap();
        }
    }
    assert_eq!(windowed.samples(), dense.samples());
    let cfg = RegressionConfig::default();
    let (a, b) = (windowed.solve(&cfg).unwrap(), dense.solve(&cfg).unwrap());
    for (x, y) in a.iter().zip(&b) {
        // Four distinct feature vectors for eight kernels: rank-deficient,
        // so the ridge is raised to the condition cap and the two solutions
        // may differ by about cond * eps.
        let err = max_rel_diff(&x.weights, &y.weights);
        let cond = y.diagnostics.condition_estimate;
        assert!(err < 10.0 * cond * f64::EPSILON, "{err} (cond {cond:e})");
        assert!((x.diagnostics.residual_rms - y.diagnostics.residual_rms).abs() < 1e-7);
    }
    // Windows and dense samples mix.
    let mut mixed = NormalEquations::new(n, 2).unwrap();
    mixed.add_window(3, &[0.5, 0.5], &[1.0, 1.0]).unwrap();
    mixed.add_sample(&[0.125; 8], &[1.0, 1.0]).unwrap();
    assert_eq!(mixed.samples(), 2);
    // Caller mistakes are errors and add nothing.
    let mut ne = NormalEquations::new(n, 1).unwrap();
    assert!(matches!(
        ne.add_window(8, &[1.0], &[0.0]),
        Err(Error::WindowStart {
            first: 8,
            n_kernels: 8
        })
    ));
    assert!(matches!(
        ne.add_window(0, &[], &[0.0]),
        Err(Error::FeatureLength { found: 0, .. })
    ));
    assert!(matches!(
        ne.add_window(0, &[0.1; 9], &[0.0]),
        Err(Error::FeatureLength { found: 9, .. })
    ));
    assert!(matches!(
        ne.add_window(0, &[1.0], &[0.0, 1.0]),
        Err(Error::TargetLength { found: 2, .. })
    ));
    assert!(matches!(
        ne.add_window(2, &[0.5, f64::NAN], &[0.0]),
        Err(Error::NonFiniteFeature { index: 1, .. })
    ));
    assert!(matches!(
        ne.add_window(2, &[1.0], &[f64::INFINITY]),
        Err(Error::NonFiniteTarget { rhs: 0, .. })
    ));
    assert_eq!(ne.samples(), 0);
    // And the windowed fit checks what `fit_multi` checks.
    let basis = default_basis();
    assert!(matches!(
        fit_windowed(&basis, &[0.1, f64::NAN], &[0.0, 1.0], &cfg),
        Err(Error::Basis(_))
    ));
    assert!(matches!(
        fit_windowed(&basis, &[0.1, 0.2], &[0.0], &cfg),
        Err(Error::TargetLength { .. })
    ));
    assert!(matches!(
        fit_windowed(&basis, &[], &[], &cfg),
        Err(Error::NoSamples)
    ));
    assert!(matches!(
        fit_windowed(&basis, &[0.1; 10], &[0.0; 10], &cfg),
        Err(Error::TooFewSamples { .. })
    ));
}

#[test]
fn a_shared_gram_serves_two_problems() {
    // Problem A on samples 0..9000, problem B on 3000..12000: the common
    // samples accumulated once with both targets, each problem completed by
    // its own samples, equal each problem accumulated on its own.
    let basis = default_basis();
    let n = basis.n_kernels();
    let l = basis.window_len();
    let xs = phases(12_000, 25.0);
    let fa: Vec<f64> = xs
        .iter()
        .map(|x| (2.0 * x).sin() + 0.2 * (31.0 * x).cos())
        .collect();
    let fb: Vec<f64> = xs
        .iter()
        .map(|x| 0.5 - (3.0 * x).cos() + 0.2 * (29.0 * x).sin())
        .collect();
    let (a_range, b_range) = (0..9_000, 3_000..12_000);
    let mut common = NormalEquations::new(n, 2).unwrap();
    let mut a_only = NormalEquations::new(n, 1).unwrap();
    let mut b_only = NormalEquations::new(n, 1).unwrap();
    let mut psi = vec![0.0; l];
    for (j, &x) in xs.iter().enumerate() {
        let first = basis.normalized_window_into(x, &mut psi).unwrap();
        match (a_range.contains(&j), b_range.contains(&j)) {
            (true, true) => common.add_window(first, &psi, &[fa[j], fb[j]]).unwrap(),
            (true, false) => a_only.add_window(first, &psi, &[fa[j]]).unwrap(),
            _ => b_only.add_window(first, &psi, &[fb[j]]).unwrap(),
        }
    }
    let mut a = common.select_rhs(0..1).unwrap();
    a.merge(&a_only).unwrap();
    let mut b = common.select_rhs(1..2).unwrap();
    b.merge(&b_only).unwrap();
    assert_eq!((a.samples(), b.samples()), (9_000, 9_000));
    let cfg = RegressionConfig::default();
    for (ne, range, f) in [(&a, &a_range, &fa), (&b, &b_range, &fb)] {
        let shared = ne.solve(&cfg).unwrap().pop().unwrap();
        let own = fit_windowed(&basis, &xs[range.clone()], &f[range.clone()], &cfg).unwrap();
        let err = max_rel_diff(&shared.weights, &own.weights);
        let cond = own.diagnostics.condition_estimate;
        assert!(err < 10.0 * cond * f64::EPSILON, "{err}");
        assert_eq!(shared.diagnostics.samples, own.diagnostics.samples);
        // The exact residual pass over the problem's own samples.
        let mut residuals = Residuals::new(vec![shared.clone()]).unwrap();
        // The same pass in three parts, merged in order.
        let mut parts: Vec<Residuals> = (0..3)
            .map(|_| Residuals::new(vec![shared.clone()]).unwrap())
            .collect();
        for j in range.clone() {
            let first = basis.normalized_window_into(xs[j], &mut psi).unwrap();
            residuals.add_window(first, &psi, &[f[j]]).unwrap();
            parts[(j - range.start) * 3 / range.len()]
                .add_window(first, &psi, &[f[j]])
                .unwrap();
        }
        let mut merged = parts.remove(0);
        for part in parts {
            merged.merge(part).unwrap();
        }
        let merged = merged.finish().pop().unwrap();
        let shared = residuals.finish().pop().unwrap();
        let split_err = (merged.diagnostics.residual_rms - shared.diagnostics.residual_rms).abs()
            / shared.diagnostics.residual_rms;
        assert!(split_err < 1e-12, "{split_err}");
        assert!((merged.diagnostics.r_squared - shared.diagnostics.r_squared).abs() < 1e-13);
        let rms_err = (shared.diagnostics.residual_rms - own.diagnostics.residual_rms).abs()
            / own.diagnostics.residual_rms;
        assert!(rms_err < 1e-9, "{rms_err}");
        assert!((shared.diagnostics.r_squared - own.diagnostics.r_squared).abs() < 1e-12);
        assert!(own.diagnostics.residual_rms > 1e-3);
    }
    // Mismatched dimensions and bad selections are errors.
    assert!(matches!(
        a.merge(&common),
        Err(Error::TargetLength {
            found: 2,
            expected: 1
        })
    ));
    assert!(matches!(
        a.merge(&NormalEquations::new(10, 1).unwrap()),
        Err(Error::FeatureLength { .. })
    ));
    assert!(matches!(
        common.select_rhs(1..3),
        Err(Error::TargetLength { found: 3, .. })
    ));
    assert!(matches!(
        common.select_rhs(1..1),
        Err(Error::EmptyDimension { .. })
    ));
    assert!(matches!(
        Residuals::new(Vec::new()),
        Err(Error::EmptyDimension { .. })
    ));
    let bad = Fit {
        weights: vec![f64::NAN; n],
        diagnostics: a.solve(&cfg).unwrap()[0].diagnostics.clone(),
    };
    assert!(matches!(
        Residuals::new(vec![bad]),
        Err(Error::NonFiniteWeights { rhs: 0 })
    ));
    let mut residuals = Residuals::new(a.solve(&cfg).unwrap()).unwrap();
    // Passes of different fits, or of another number of them, do not merge.
    let other = Residuals::new(b.solve(&cfg).unwrap()).unwrap();
    assert!(matches!(
        residuals.merge(other),
        Err(Error::DifferentFits { rhs: 0 })
    ));
    let two = Residuals::new(common.solve(&cfg).unwrap()).unwrap();
    assert!(matches!(
        residuals.merge(two),
        Err(Error::TargetLength {
            found: 2,
            expected: 1
        })
    ));
    assert!(matches!(
        residuals.add_window(n, &psi, &[0.0]),
        Err(Error::WindowStart { .. })
    ));
    assert!(matches!(
        residuals.add_window(0, &psi, &[0.0, 1.0]),
        Err(Error::TargetLength { .. })
    ));
}

#[test]
fn window_cache_limit_changes_no_bits() {
    let basis = default_basis();
    let n = basis.n_kernels();
    let l = basis.window_len();
    let limit = cyclic_regression::FEATURE_CACHE_BYTES / (8 * l);
    // Just below the limit (windows kept) and just above (evaluated twice),
    // against the same steps by hand.
    for samples in [limit - 10, limit + 10] {
        let xs = phases(samples, 120.0);
        let f = two_tone(&xs);
        let cfg = RegressionConfig::default();
        let fitted = fit_windowed(&basis, &xs, &f, &cfg).unwrap();
        let mut ne = NormalEquations::new(n, 1).unwrap();
        let mut psi = vec![0.0; l];
        for (&x, &t) in xs.iter().zip(&f) {
            let first = basis.normalized_window_into(x, &mut psi).unwrap();
            ne.add_window(first, &psi, &[t]).unwrap();
        }
        let mut residuals = Residuals::new(ne.solve(&cfg).unwrap()).unwrap();
        for (&x, &t) in xs.iter().zip(&f) {
            let first = basis.normalized_window_into(x, &mut psi).unwrap();
            residuals.add_window(first, &psi, &[t]).unwrap();
        }
        let direct = residuals.finish().pop().unwrap();
        assert_eq!(bits(&fitted), bits(&direct), "{samples} samples");
        assert_eq!(fitted.diagnostics, direct.diagnostics, "{samples} samples");
        assert!(fitted.diagnostics.residual_rms > 0.01);
    }
}

#[test]
fn precomputed_rows_give_the_bits_of_the_basis_fit() {
    let basis = default_basis();
    let n = basis.n_kernels();
    let xs = phases(3_000, 8.0);
    let f1: Vec<f64> = xs.iter().map(|x| (2.0 * x).sin() + 0.3 * x.cos()).collect();
    let f2: Vec<f64> = xs.iter().map(|x| 0.5 - (3.0 * x).cos()).collect();
    let mut rows = vec![0.0; xs.len() * n];
    for (row, &x) in rows.chunks_exact_mut(n).zip(&xs) {
        basis.normalized_into(x, row).unwrap();
    }
    for mode in [Mode::Batch, Mode::Rls] {
        let cfg = with_mode(mode);
        let from_basis = fit_multi(&basis, &xs, &[&f1, &f2], &cfg).unwrap();
        let from_rows = fit_multi_rows(n, &rows, &[&f1, &f2], &cfg).unwrap();
        for (a, b) in from_basis.iter().zip(&from_rows) {
            assert_eq!(bits(a), bits(b), "{mode:?}");
            assert_eq!(a.diagnostics, b.diagnostics, "{mode:?}");
        }
        // And the fit is a real one: the smooth targets are well explained.
        assert!(from_rows[0].diagnostics.r_squared > 0.999, "{mode:?}");
    }
    // Caller mistakes are errors.
    let cfg = RegressionConfig::default();
    assert!(matches!(
        fit_multi_rows(n, &rows, &[&f1], &with_mode(Mode::Lwr)),
        Err(Error::RowsWithoutActivations)
    ));
    assert!(matches!(
        fit_multi_rows(n, &rows[..rows.len() - 1], &[&f1], &cfg),
        Err(Error::FeatureLength { .. })
    ));
    assert!(matches!(
        fit_multi_rows(n, &rows, &[&f1[1..]], &cfg),
        Err(Error::TargetLength { .. })
    ));
    assert!(matches!(
        fit_multi_rows(n, &[], &[&[]], &cfg),
        Err(Error::NoSamples)
    ));
    assert!(matches!(
        fit_multi_rows(0, &rows, &[&f1], &cfg),
        Err(Error::EmptyDimension { .. })
    ));
    let mut bad = rows.clone();
    bad[7 * n + 3] = f64::NAN;
    assert!(matches!(
        fit_multi_rows(n, &bad, &[&f1], &cfg),
        Err(Error::NonFiniteFeature {
            sample: 7,
            index: 3,
            ..
        })
    ));
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]

    #[test]
    fn batch_recovers_random_weights(
        w in proptest::collection::vec(-5.0f64..5.0, 12),
        offset in -10.0f64..10.0,
        samples in 200usize..2_000,
    ) {
        let basis = von_mises(12);
        let xs: Vec<f64> = phases(samples, 3.0).iter().map(|x| x + offset).collect();
        let f = targets_from(&basis, &w, &xs);
        let fit = fit(&basis, &xs, &f, &no_ridge(Mode::Batch)).unwrap();
        let scale = w.iter().fold(1.0_f64, |m, v| m.max(v.abs()));
        let err = fit.weights.iter().zip(&w).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        proptest::prop_assert!(err < 1e-9 * scale, "{}", err);
    }
}

/// The normal equations' own residual diagnostics are trusted only where
/// they keep their digits: on a noisy fit they agree with the exact pass to
/// 1e-8, and an exact fit (residuals at rounding level) is left to it.
#[test]
fn gram_residuals_are_trusted_only_above_the_floor() {
    let basis = default_basis();
    let l = basis.window_len();
    let xs: Vec<f64> = (0..5_000).map(|j| f64::from(j) * 0.0131).collect();
    let noisy: Vec<f64> = xs
        .iter()
        .map(|x| 1.0 + x.sin() + 0.3 * (37.0 * x).sin())
        .collect();
    // A target the basis represents exactly: one kernel's normalised feature.
    let mut psi_full = vec![0.0; basis.n_kernels()];
    let exact: Vec<f64> = xs
        .iter()
        .map(|&x| {
            basis.normalized_into(x, &mut psi_full).unwrap();
            psi_full[7]
        })
        .collect();
    let cfg = RegressionConfig::default();
    let mut ne = NormalEquations::new(basis.n_kernels(), 2).unwrap();
    let mut psi = vec![0.0; l];
    for (j, &x) in xs.iter().enumerate() {
        let first = basis.normalized_window_into(x, &mut psi).unwrap();
        ne.add_window(first, &psi, &[noisy[j], exact[j]]).unwrap();
    }
    let fits = ne.solve(&cfg).unwrap();
    let mut residuals = Residuals::new(fits.clone()).unwrap();
    for (j, &x) in xs.iter().enumerate() {
        let first = basis.normalized_window_into(x, &mut psi).unwrap();
        residuals
            .add_window(first, &psi, &[noisy[j], exact[j]])
            .unwrap();
    }
    let exact_pass = residuals.finish();
    let (gram, pass) = (&fits[0].diagnostics, &exact_pass[0].diagnostics);
    let rel = (gram.residual_rms - pass.residual_rms).abs() / pass.residual_rms;
    assert!(rel < 1e-8, "{rel}");
    assert!((gram.r_squared - pass.r_squared).abs() < 1e-8);
    // The noisy target alone passes the floor; with the exact one it fails.
    let mut noisy_only = NormalEquations::new(basis.n_kernels(), 1).unwrap();
    for (j, &x) in xs.iter().enumerate() {
        let first = basis.normalized_window_into(x, &mut psi).unwrap();
        noisy_only.add_window(first, &psi, &[noisy[j]]).unwrap();
    }
    let noisy_fit = noisy_only.solve(&cfg).unwrap();
    assert!(noisy_only.gram_residuals_accurate(&noisy_fit));
    assert!(!ne.gram_residuals_accurate(&fits));
    assert!(exact_pass[1].diagnostics.residual_rms < 1e-9);
    // Fits of another number of right-hand sides are never trusted.
    assert!(!ne.gram_residuals_accurate(&noisy_fit));
}
