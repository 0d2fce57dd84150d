//! The library part of the bad-input catalogue: signals that hold no usable
//! cycles, configurations out of range, hand-edited model files, and a
//! day-long run of the runner. Every bad input is a typed [`Error`] naming
//! what and where (demo index, coordinate, setting); every good result is
//! kept; nothing panics.
//!
//! | group | cases |
//! |---|---|
//! | signals | constant, almost constant, fewer than two cycles, pure ramp, white noise, the bad demo among good ones (demo index), one outlier spike, clipping, one cyclic and one non-cyclic coordinate, micrometres to kilometres |
//! | learner settings | alpha, beta, kernel count, kernel width, min cycles, more kernels than samples per cycle, unknown reference |
//! | reproduction settings | period, dt, duration, amplitude scale, baseline shift, start; runner step and live changes |
//! | model files | every field removed, an unknown field in every object, every number made huge |
//! | long run | 10^7 runner steps: amplitude and period drift, phase wrapped, no new events (no growth) |

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::f64::consts::TAU;

use cyclic_dmp::signal::Trajectory;
use cyclic_dmp::{Error, Learner, LearnerConfig, Model, ReproductionSpec, Scheme, Warning};
use proptest::prelude::*;
use serde_json::Value;

mod common;

/// Sampling step of the synthetic demonstrations (s).
const DT: f64 = 0.01;
/// Their period (s).
const T: f64 = 2.0;

/// A deterministic uniform generator on `[-1, 1)` (xorshift64*).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        bits as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A demonstration of `seconds` at 100 Hz with coordinates `names`,
/// `f(t, k)` giving coordinate `k` at time `t`.
fn demo(source: &str, seconds: f64, names: &[&str], f: impl Fn(f64, usize) -> f64) -> Trajectory {
    let n = (seconds / DT).round() as usize;
    let t: Vec<f64> = (0..n).map(|j| j as f64 * DT).collect();
    let columns = (0..names.len())
        .map(|k| t.iter().map(|&t| f(t, k)).collect())
        .collect();
    Trajectory::new(
        source,
        t,
        names.iter().map(|n| (*n).to_owned()).collect(),
        columns,
    )
    .expect("a valid synthetic demonstration")
}

/// A cosine of amplitude `a` about `b` with a slight period drift, so the
/// demonstrations are cyclic, not periodic.
fn wave(a: f64, b: f64, drift: f64) -> impl Fn(f64) -> f64 {
    move |t| b + a * (TAU * t / T + drift * t * t / 40.0).cos()
}

fn good(source: &str) -> Trajectory {
    let w = wave(0.1, 0.5, 0.2);
    demo(source, 12.0, &["x"], move |t, _| w(t))
}

fn learn(demos: &[Trajectory]) -> cyclic_dmp::Result<Model> {
    Learner::new(LearnerConfig::default())?.fit(demos)
}

fn learn_with(cfg: LearnerConfig, demos: &[Trajectory]) -> cyclic_dmp::Result<Model> {
    Learner::new(cfg)?.fit(demos)
}

/// Fails unless `e` is an error about demo `demo`'s reference coordinate
/// `reference`: no usable cycles.
#[track_caller]
fn assert_no_cycles(result: cyclic_dmp::Result<Model>, demo: usize, reference: &str, what: &str) {
    match result {
        Err(
            ref e @ Error::Reference {
                demo: d,
                reference: ref r,
                ..
            },
        )
        | Err(
            ref e @ Error::TooFewCycles {
                demo: d,
                reference: ref r,
                ..
            },
        ) => {
            assert_eq!((d, r.as_str()), (demo, reference), "{what}: {e}");
            assert!(
                e.to_string().contains(&format!("demo {demo} (")),
                "{what}: {e}"
            );
        }
        Err(e) => panic!("{what}: expected a reference error, got {e:?}"),
        Ok(m) => panic!(
            "{what}: learned a model ({} cycles) from a signal without cycles",
            m.demos()[demo].cycles
        ),
    }
}

// --- signals -----------------------------------------------------------

#[test]
fn signals_without_cycles_are_refused_naming_the_demo() {
    let mut noise = Noise(7);
    let white: Vec<f64> = (0..1200).map(|_| noise.next()).collect();
    let mut tiny = Noise(11);
    let almost: Vec<f64> = (0..1200).map(|_| 0.5 + 1e-12 * tiny.next()).collect();
    let cases: Vec<(&str, Trajectory)> = vec![
        ("constant", demo("c", 12.0, &["x"], |_, _| 0.5)),
        (
            "almost constant",
            demo("a", 12.0, &["x"], |t, _| almost[(t / DT).round() as usize]),
        ),
        ("pure ramp", demo("r", 12.0, &["x"], |t, _| 0.1 * t)),
        (
            "white noise",
            demo("n", 12.0, &["x"], |t, _| white[(t / DT).round() as usize]),
        ),
        (
            "one and a half cycles",
            demo("h", 1.5 * T, &["x"], |t, _| 0.1 * (TAU * t / T).cos()),
        ),
        (
            "a step",
            demo("s", 12.0, &["x"], |t, _| f64::from(u8::from(t > 6.0))),
        ),
    ];
    for (what, bad) in cases {
        // Alone, and as the third demonstration after two good ones.
        assert_no_cycles(learn(std::slice::from_ref(&bad)), 0, "x", what);
        assert_no_cycles(learn(&[good("g0"), good("g1"), bad]), 2, "x", what);
    }
}

/// With several demonstrations without cycles, the first of them is named,
/// whatever the number of threads the analyses are spread over.
#[test]
fn the_first_demonstration_without_cycles_is_named_on_any_pool() {
    let ramp = demo("r", 12.0, &["x"], |t, _| 0.1 * t);
    let flat = demo("c", 12.0, &["x"], |_, _| 0.5);
    let demos = [good("g0"), ramp, good("g2"), flat, good("g4")];
    for threads in [1, 2, 4] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("pool");
        let what = format!("{threads} threads");
        assert_no_cycles(pool.install(|| learn(&demos)), 1, "x", &what);
    }
}

/// Period of the model's reproduction, from the upward crossings of its
/// second half's midrange (a clipped wave has many maxima on its flat top).
fn reproduced_period(model: &Model) -> f64 {
    let r = model.reproduce(&ReproductionSpec::default()).unwrap();
    let y = &r.position[0][r.t.len() / 2..];
    let (lo, hi) = min_max(y);
    let mid = (lo + hi) / 2.0;
    let up: Vec<f64> = y
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] < mid && w[1] >= mid)
        .map(|(j, w)| (j as f64 + (mid - w[0]) / (w[1] - w[0])) * model.dt())
        .collect();
    let n = up.len();
    assert!(n >= 3, "{n} crossings");
    (up[n - 1] - up[0]) / (n - 1) as f64
}

#[test]
fn an_outlier_spike_and_clipping_keep_period_and_amplitude_and_a_spike_warns() {
    let w = wave(0.1, 0.5, 0.0);
    let clean = learn(&[demo("c", 12.0, &["x"], |t, _| w(t))]).unwrap();
    // One sample 100 amplitudes off.
    let spiked = demo("s", 12.0, &["x"], |t, _| {
        if (t - 5.03).abs() < 1e-9 { 10.5 } else { w(t) }
    });
    // Clipped at 80 % of the amplitude on both sides.
    let clipped = demo("k", 12.0, &["x"], |t, _| w(t).clamp(0.42, 0.58));
    for (what, trajectory, amplitude) in [("spike", spiked, 0.1), ("clipping", clipped, 0.08)] {
        let model = learn(&[trajectory]).unwrap();
        let p = model.period();
        assert!((p.mean - T).abs() < 0.02 * T, "{what}: period {}", p.mean);
        assert!(
            p.max / p.min < 1.3, // a flat top moves the peak by a tenth of a period
            "{what}: periods {} .. {}",
            p.min,
            p.max
        );
        let a = model.dofs()[0].amplitude;
        assert!(
            (a - amplitude).abs() < 0.15 * amplitude,
            "{what}: amplitude {a}"
        );
        let period = reproduced_period(&model);
        eprintln!(
            "{what}: period {:.4} s, reproduced {period:.4} s, amplitude {a:.4}, fit R^2 {:.4} (clean {:.4}), warnings {:?}",
            p.mean,
            model.dofs()[0].fit.r_squared,
            clean.dofs()[0].fit.r_squared,
            model.warnings()
        );
        assert!(
            (period - T).abs() < 0.02 * T,
            "{what}: reproduced period {period}"
        );
        if what == "spike" {
            // The spike survives smoothing as a burst of acceleration that
            // distorts the forcing term (open: no despiking before
            // smoothing); the fault is reported, not hidden.
            assert!(
                model
                    .warnings()
                    .iter()
                    .any(|w| matches!(w, Warning::PoorFit { dof, .. } if dof == "x")),
                "{what}: no poor-fit warning"
            );
        } else {
            // The flat tops stall the phase: reported as phase repairs.
            assert!(
                model
                    .warnings()
                    .iter()
                    .all(|w| matches!(w, Warning::ManyRepairs { demo: 0, .. })),
                "{what}: {:?}",
                model.warnings()
            );
        }
    }
}

#[test]
fn a_non_cyclic_coordinate_beside_a_cyclic_one_is_learned_as_it_is() {
    let w = wave(0.1, 0.5, 0.1);
    for (what, other) in [
        (
            "constant",
            Box::new(|_: f64| 0.2) as Box<dyn Fn(f64) -> f64>,
        ),
        ("ramp", Box::new(|t: f64| 0.01 * t)),
    ] {
        let d = demo(
            "m",
            12.0,
            &["x", "z"],
            |t, k| if k == 0 { w(t) } else { other(t) },
        );
        let model = learn(&[d.clone(), d]).unwrap();
        assert_eq!(model.reference(), "x", "{what}");
        let r = model.reproduce(&ReproductionSpec::default()).unwrap();
        assert!(r.position.iter().flatten().all(|v| v.is_finite()), "{what}");
        // The reference still reproduces its own wave.
        let (lo, hi) = min_max(&r.position[0][r.t.len() / 2..]);
        assert!(
            ((hi - lo) / 2.0 - 0.1).abs() < 0.01,
            "{what}: x range {lo} .. {hi}"
        );
        // The non-cyclic coordinate stays within its demonstrated range
        // (with a margin of its own span, or 1 mm for a constant).
        let (zlo, zhi) = min_max(&r.position[1]);
        let (dlo, dhi) = (other(0.0).min(other(12.0)), other(0.0).max(other(12.0)));
        let margin = (dhi - dlo).max(1e-3);
        assert!(
            zlo > dlo - margin && zhi < dhi + margin,
            "{what}: z {zlo} .. {zhi}, demo {dlo} .. {dhi}"
        );
    }
    // Asked to take the flat coordinate as the reference: refused, named.
    let d = demo(
        "m",
        12.0,
        &["x", "z"],
        |t, k| if k == 0 { w(t) } else { 0.2 },
    );
    let cfg = LearnerConfig {
        reference: Some("z".into()),
        ..Default::default()
    };
    assert_no_cycles(learn_with(cfg, &[d]), 0, "z", "flat reference");
}

fn min_max(x: &[f64]) -> (f64, f64) {
    x.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

#[test]
fn micrometres_to_kilometres_give_the_same_model_scaled() {
    let mut noise = Noise(3);
    let jitter: Vec<f64> = (0..1200).map(|_| 1e-3 * noise.next()).collect();
    let unit = |scale: f64| {
        let w = wave(1.0, 3.0, 0.3);
        let j = jitter.clone();
        let d = demo("s", 12.0, &["x"], move |t, _| {
            scale * (w(t) + j[(t / DT).round() as usize])
        });
        learn(&[d]).unwrap()
    };
    let reference = unit(1.0);
    let r0 = reference.reproduce(&ReproductionSpec::default()).unwrap();
    for scale in [1e-6, 1e-3, 1e3] {
        let m = unit(scale);
        assert_eq!(m.demos()[0].cycles, reference.demos()[0].cycles, "{scale}");
        assert!(
            ((m.period().mean - reference.period().mean) / T).abs() < 1e-9,
            "{scale}"
        );
        let (a, a0) = (m.dofs()[0].amplitude, reference.dofs()[0].amplitude);
        assert!((a / scale - a0).abs() < 1e-9 * a0, "{scale}: amplitude {a}");
        for (w, w0) in m.dofs()[0].weights.iter().zip(&reference.dofs()[0].weights) {
            assert!(
                (w - w0).abs() < 1e-6 * (1.0 + w0.abs()),
                "{scale}: weight {w} vs {w0}"
            );
        }
        let r = m.reproduce(&ReproductionSpec::default()).unwrap();
        let worst = r.position[0]
            .iter()
            .zip(&r0.position[0])
            .map(|(y, y0)| (y / scale - y0).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-6,
            "{scale}: reproduction differs by {worst} (unit scale)"
        );
    }
}

// --- learner settings --------------------------------------------------

#[track_caller]
fn assert_setting(result: cyclic_dmp::Result<Learner>, name: &str) {
    match result {
        Ok(_) => panic!("{name}: accepted"),
        Err(e) => assert!(e.to_string().contains(name), "{name}: `{e}`"),
    }
}

#[test]
fn out_of_range_learner_settings_name_the_setting() {
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let cfg = LearnerConfig {
            alpha: bad,
            ..Default::default()
        };
        assert_setting(Learner::new(cfg), "alpha");
        let cfg = LearnerConfig {
            beta: bad,
            ..Default::default()
        };
        assert_setting(Learner::new(cfg), "beta");
        let mut cfg = LearnerConfig::default();
        cfg.basis.width_factor = bad;
        assert_setting(Learner::new(cfg), "width");
    }
    let mut cfg = LearnerConfig::default();
    cfg.basis.n_kernels = 0;
    assert_setting(Learner::new(cfg), "kernel");
    let cfg = LearnerConfig {
        min_cycles: 0,
        ..Default::default()
    };
    assert_setting(Learner::new(cfg), "min_cycles");
    let cfg = LearnerConfig {
        reference: Some("w".into()),
        ..Default::default()
    };
    match learn_with(cfg, &[good("g")]) {
        Err(Error::UnknownReference { name, available }) => {
            assert_eq!((name.as_str(), available.as_str()), ("w", "x"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn more_kernels_than_samples_per_cycle_give_finite_weights_or_an_error() {
    // 200 samples per cycle; 400 and 1000 kernels leave some without data
    // between samples: the fit must stay finite (ridge) or say why not.
    for n in [400, 1000] {
        let mut cfg = LearnerConfig::default();
        cfg.basis.n_kernels = n;
        match learn_with(cfg, &[good("g")]) {
            Ok(m) => {
                let d = &m.dofs()[0];
                assert!(d.weights.iter().all(|w| w.is_finite()), "{n}");
                let r = m.reproduce(&ReproductionSpec::default()).unwrap();
                assert!(r.position[0].iter().all(|v| v.is_finite()), "{n}");
                eprintln!(
                    "{n} kernels: R^2 {:.4}, condition {:.2e}, ridge {:.2e}",
                    d.fit.r_squared, d.fit.condition_estimate, d.fit.ridge_used
                );
            }
            Err(e) => assert!(!e.to_string().is_empty(), "{n}"),
        }
    }
}

// --- reproduction settings ---------------------------------------------

fn model() -> &'static Model {
    static MODEL: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    MODEL.get_or_init(|| learn(&[good("g0"), good("g1")]).unwrap())
}

#[track_caller]
fn assert_spec(spec: &ReproductionSpec, name: &str) {
    for scheme in [Scheme::Damped, Scheme::Switching] {
        let spec = ReproductionSpec {
            scheme,
            ..spec.clone()
        };
        for result in [
            model().reproduce(&spec).map(|_| ()),
            model().runner(&spec).map(|_| ()),
        ] {
            match result {
                Err(e) => assert!(e.to_string().contains(name), "{name}: `{e}`"),
                Ok(()) => panic!("{name}: accepted {spec:?}"),
            }
        }
    }
}

#[test]
fn out_of_range_reproduction_settings_name_the_setting() {
    let base = ReproductionSpec::default();
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for (name, spec) in [
            (
                "period",
                ReproductionSpec {
                    period: Some(bad),
                    ..base.clone()
                },
            ),
            (
                "dt",
                ReproductionSpec {
                    dt: Some(bad),
                    ..base.clone()
                },
            ),
            (
                "duration",
                ReproductionSpec {
                    duration: Some(bad),
                    ..base.clone()
                },
            ),
        ] {
            assert_spec(&spec, name);
        }
    }
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert_spec(
            &ReproductionSpec {
                amplitude_scale: bad,
                ..base.clone()
            },
            "amplitude scale",
        );
    }
    assert_spec(
        &ReproductionSpec {
            baseline_shift: f64::NAN,
            ..base.clone()
        },
        "baseline shift",
    );
    assert_spec(
        &ReproductionSpec {
            start: Some(vec![0.0, 1.0]),
            ..base.clone()
        },
        "start",
    );
    assert_spec(
        &ReproductionSpec {
            start: Some(vec![f64::NAN]),
            ..base.clone()
        },
        "start",
    );
    assert_spec(
        &ReproductionSpec {
            dt: Some(2.0),
            duration: Some(1.0),
            ..base.clone()
        },
        "dt",
    );
}

#[test]
fn too_many_samples_are_refused_not_attempted() {
    for (duration, dt) in [(1e6, 1e-3), (1e30, 1e-3), (1e300, 1e-300), (f64::MAX, 1e-9)] {
        let spec = ReproductionSpec {
            duration: Some(duration),
            dt: Some(dt),
            ..Default::default()
        };
        match model().reproduce(&spec) {
            Err(Error::InvalidSpec { name, .. }) => assert_eq!(name, "duration / dt"),
            other => panic!("{duration} / {dt}: {:?}", other.map(|r| r.t.len())),
        }
        // The runner has no length: it is fine with any duration.
        assert!(model().runner(&spec).is_ok());
    }
}

#[test]
fn runner_calls_with_bad_values_are_errors_and_leave_the_state() {
    for scheme in [Scheme::Damped, Scheme::Switching] {
        let spec = ReproductionSpec {
            scheme,
            ..Default::default()
        };
        let mut r = model().runner(&spec).unwrap();
        for _ in 0..50 {
            r.step(DT).unwrap();
        }
        let before = (r.current().t, r.current().position.to_vec());
        for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
            assert!(r.step(dt).unwrap_err().to_string().contains("dt"), "{dt}");
        }
        for p in [0.0, -1.0, f64::NAN] {
            assert!(r.set_period(p).unwrap_err().to_string().contains("period"));
        }
        assert!(r.set_amplitude_scale(f64::NAN).is_err());
        assert!(r.set_amplitude_scale(-0.5).is_err());
        assert!(matches!(
            r.set_baseline_shift(1, 0.1),
            Err(Error::UnknownDof(_))
        ));
        assert!(r.set_baseline_shift(0, f64::INFINITY).is_err());
        assert!(matches!(r.perturb(3, 0.1, 0.0), Err(Error::UnknownDof(_))));
        assert!(r.perturb(0, f64::NAN, 0.0).is_err());
        assert!(r.perturb(0, 0.0, f64::INFINITY).is_err());
        assert_eq!(
            (r.current().t, r.current().position.to_vec()),
            before,
            "{scheme:?}"
        );
        assert!(r.step(DT).is_ok());
    }
}

#[test]
fn a_wildly_varying_period_is_a_warning_naming_the_demo() {
    // 1.5 s cycles for 9 s, then 3 s cycles: max / min = 2.
    let spread = {
        let n = 2400;
        let mut phase = 0.0;
        let mut x = Vec::with_capacity(n);
        for j in 0..n {
            x.push(0.5 + 0.1 * f64::cos(phase));
            phase += TAU * DT / if (j as f64) * DT < 9.0 { 1.5 } else { 3.0 };
        }
        demo("spread.csv", n as f64 * DT, &["x"], move |t, _| {
            x[(t / DT).round() as usize]
        })
    };
    let model = learn(&[good("g0"), spread]).unwrap();
    let warnings = model.warnings();
    let found = warnings.iter().find_map(|w| match w {
        Warning::PeriodSpread {
            demo,
            source,
            min,
            max,
        } => Some((*demo, source.clone(), *min, *max)),
        _ => None,
    });
    let (demo, source, min, max) = found.unwrap_or_else(|| panic!("{warnings:?}"));
    assert_eq!((demo, source.as_str()), (1, "spread.csv"));
    assert!(
        (min - 1.5).abs() < 0.2 && (max - 3.0).abs() < 0.3,
        "{min} {max}"
    );
    let line = warnings
        .iter()
        .map(ToString::to_string)
        .find(|l| l.contains("period varies"))
        .unwrap();
    assert!(
        line.starts_with("demo 1 (spread.csv): period varies"),
        "{line}"
    );
    // The steady demonstrations of the other tests do not warn.
    assert!(
        self::model().warnings().is_empty(),
        "{:?}",
        self::model().warnings()
    );
}

// --- model files -------------------------------------------------------

fn model_json() -> Value {
    serde_json::from_str(&model().to_json().unwrap()).unwrap()
}

/// Every object of `v` with its JSON pointer.
fn objects(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Object(map) => {
            out.push(at.clone());
            for (k, child) in map {
                objects(child, format!("{at}/{k}"), out);
            }
        }
        Value::Array(items) => {
            for (i, child) in items.iter().enumerate() {
                objects(child, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

fn pointers() -> Vec<String> {
    let mut out = Vec::new();
    objects(&model_json(), String::new(), &mut out);
    out
}

/// Decodes an edited model; a model that decodes must reproduce a finite
/// second or report an error.
fn decode_edited(v: &Value, what: &str) -> cyclic_dmp::Result<Model> {
    let result = Model::from_json(&serde_json::to_string(v).unwrap(), "edited.json");
    if let Ok(m) = &result {
        let spec = ReproductionSpec {
            duration: Some(1.0),
            dt: Some(DT),
            ..Default::default()
        };
        for scheme in [Scheme::Damped, Scheme::Switching] {
            if let Ok(r) = m.reproduce(&ReproductionSpec {
                scheme,
                ..spec.clone()
            }) {
                assert!(
                    r.position
                        .iter()
                        .chain(&r.velocity)
                        .flatten()
                        .all(|v| v.is_finite()),
                    "{what}: decoded, and reproduces non-finite values"
                );
            }
        }
    }
    result
}

#[test]
fn every_field_removed_is_an_error_naming_it_or_takes_its_default() {
    let (mut errors, mut defaults) = (0, 0);
    for at in pointers() {
        let keys: Vec<String> = model_json()
            .pointer(&at)
            .unwrap()
            .as_object()
            .unwrap()
            .keys()
            .cloned()
            .collect();
        for key in keys {
            let mut v = model_json();
            v.pointer_mut(&at)
                .unwrap()
                .as_object_mut()
                .unwrap()
                .remove(&key);
            match decode_edited(&v, &format!("{at}/{key} removed")) {
                Err(e) => {
                    errors += 1;
                    assert!(
                        e.to_string().contains(&format!("`{key}`"))
                            && e.to_string().contains("edited.json"),
                        "{at}/{key} removed: `{e}`"
                    );
                }
                Ok(_) => defaults += 1,
            }
        }
    }
    eprintln!("fields removed: {errors} errors, {defaults} defaults");
    assert!(errors > 20 && defaults > 10, "{errors} {defaults}");
}

#[test]
fn an_unknown_field_in_any_object_is_an_error_naming_it() {
    let mut ignored = Vec::new();
    for at in pointers() {
        let mut v = model_json();
        v.pointer_mut(&at)
            .unwrap()
            .as_object_mut()
            .unwrap()
            .insert("colour".into(), Value::from(1));
        match decode_edited(&v, &format!("{at}/colour")) {
            Err(e) => assert!(e.to_string().contains("colour"), "{at}: `{e}`"),
            Ok(_) => ignored.push(at),
        }
    }
    // Open: `FitDiagnostics` (regression crate) does not deny unknown
    // fields, so an unknown key inside a coordinate's `fit` is ignored.
    // Every other object refuses one.
    assert!(
        ignored.iter().all(|at| at.ends_with("/fit")),
        "unknown fields ignored in {ignored:?}"
    );
}

/// Every numeric leaf of `v` with its JSON pointer.
fn numbers(v: &Value, at: String, out: &mut Vec<String>) {
    match v {
        Value::Number(_) => out.push(at),
        Value::Object(map) => map
            .iter()
            .for_each(|(k, c)| numbers(c, format!("{at}/{k}"), out)),
        Value::Array(items) => {
            items
                .iter()
                .enumerate()
                .for_each(|(i, c)| numbers(c, format!("{at}/{i}"), out));
        }
        _ => {}
    }
}

#[test]
fn every_number_made_huge_or_negative_is_refused_or_reproduces_finitely() {
    let mut leaves = Vec::new();
    numbers(&model_json(), String::new(), &mut leaves);
    let (mut refused, mut accepted) = (0, 0);
    for at in &leaves {
        for value in [1e300, -1e300, -1.0] {
            let mut v = model_json();
            *v.pointer_mut(at).unwrap() = Value::from(value);
            match decode_edited(&v, &format!("{at} = {value}")) {
                Ok(_) => accepted += 1,
                Err(_) => refused += 1,
            }
        }
    }
    eprintln!(
        "{} numbers x 3 edits: {refused} refused, {accepted} accepted",
        leaves.len()
    );
}

// --- long run ----------------------------------------------------------

/// Half the mean peak-to-valley (sub-sample extrema) and the mean peak
/// spacing of `y` sampled every `dt`.
fn amplitude_and_period(y: &[f64], dt: f64) -> (f64, f64) {
    let peaks = common::maxima(y, dt);
    let valleys = common::minima(y, dt);
    let mean = |e: &[(f64, f64)]| e.iter().map(|p| p.1).sum::<f64>() / e.len() as f64;
    let n = peaks.len();
    (
        (mean(&peaks) - mean(&valleys)) / 2.0,
        (peaks[n - 1].0 - peaks[0].0) / (n - 1) as f64,
    )
}

#[test]
#[cfg_attr(debug_assertions, ignore = "10^7 steps: run with --release")]
fn ten_million_steps_keep_amplitude_period_and_memory() {
    const STEPS: usize = 10_000_000;
    const WINDOW: usize = 2000; // 20 s, ten cycles
    for scheme in [Scheme::Damped, Scheme::Switching] {
        let spec = ReproductionSpec {
            scheme,
            ..Default::default()
        };
        let mut r = model().runner(&spec).unwrap();
        let record = |r: &mut cyclic_dmp::Runner| -> Vec<f64> {
            (0..WINDOW)
                .map(|_| r.step(DT).unwrap().position[0])
                .collect()
        };
        for _ in 0..WINDOW {
            r.step(DT).unwrap(); // start transient
        }
        let early = record(&mut r);
        let events = r.events().len();
        let mut wrapped = true;
        for _ in 0..STEPS - 3 * WINDOW {
            let s = r.step(DT).unwrap();
            wrapped &= (0.0..TAU).contains(&s.phase);
        }
        let late = record(&mut r);
        let (a0, t0) = amplitude_and_period(&early, DT);
        let (a1, t1) = amplitude_and_period(&late, DT);
        eprintln!(
            "{scheme:?}, 10^7 steps ({:.1} h): amplitude {a0:.9} -> {a1:.9} (rel {:.1e}), period {t0:.9} -> {t1:.9} s (rel {:.1e}), t = {:.3} s",
            r.current().t / 3600.0,
            (a1 - a0) / a0,
            (t1 - t0) / t0,
            r.current().t
        );
        assert!(wrapped, "{scheme:?}: phase left [0, 2 pi)");
        assert!(((a1 - a0) / a0).abs() < 1e-6, "{scheme:?}");
        assert!(((t1 - t0) / t0).abs() < 1e-6, "{scheme:?}");
        assert!(
            ((t0 - model().period().mean) / t0).abs() < 1e-3,
            "{scheme:?}: {t0}"
        );
        // Time is kept to the step: 10^7 x 0.01 s.
        assert!((r.current().t - STEPS as f64 * DT).abs() < 1e-6 * STEPS as f64 * DT);
        // No growth: `step` never allocates (tests/alloc.rs), and the event
        // log, the runner's one growing buffer, gains nothing after the start.
        assert_eq!(r.events().len(), events, "{scheme:?}");
    }
}

// --- random signals ----------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Random sums of waves, ramps, steps and noise: learning gives a
    /// finite model that reproduces finitely, or a typed error.
    #[test]
    fn random_signals_learn_or_fail_cleanly(
        a in 0.0f64..2.0,
        period in 0.3f64..5.0,
        ramp in -1.0f64..1.0,
        step in -1.0f64..1.0,
        noise in 0.0f64..1.0,
        scale in -9i32..6,
        seconds in 0.5f64..20.0,
        seed in 1u64..u64::MAX,
    ) {
        let scale = 10f64.powi(scale);
        let mut rng = Noise(seed);
        let n = (seconds / DT).round() as usize;
        let e: Vec<f64> = (0..n.max(4)).map(|_| noise * rng.next()).collect();
        let d = demo("p", (n.max(4)) as f64 * DT, &["x"], |t, _| {
            let j = ((t / DT).round() as usize).min(e.len() - 1);
            scale * (a * (TAU * t / period).cos() + ramp * t / seconds + step * f64::from(u8::from(t > seconds / 2.0)) + e[j])
        });
        match learn(&[d]) {
            Ok(m) => {
                prop_assert!(m.dofs()[0].weights.iter().all(|w| w.is_finite()));
                prop_assert!(m.period().mean.is_finite() && m.period().mean > 0.0);
                let spec = ReproductionSpec { duration: Some(5.0), dt: Some(DT), ..Default::default() };
                match m.reproduce(&spec) {
                    Ok(r) => prop_assert!(r.position[0].iter().all(|v| v.is_finite())),
                    // Noise taken for a short period: refused up front, not diverged.
                    Err(Error::UnstableStep { dt, max_dt, .. }) => prop_assert!(dt >= max_dt),
                    Err(e) => prop_assert!(false, "{e}"),
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
