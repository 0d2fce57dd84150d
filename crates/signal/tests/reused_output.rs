//! Analyses into reused outputs (`Analyzer::*_into`) give the bits of fresh
//! ones, whatever the output held before, and are left empty by an error.

use cyclic_signal::{Analysis, AnalysisConfig, Analyzer, Error, Series};

/// A drifting wave of `n` samples at 100 Hz (jittered stamps if `jitter`),
/// held still over a middle third if `rest`.
fn recording(n: usize, period: f64, jitter: bool, rest: bool) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n)
        .map(|i| {
            i as f64 * 0.01
                + if jitter {
                    ((i * 7919) % 13) as f64 * 1e-4
                } else {
                    0.0
                }
        })
        .collect();
    let x = t
        .iter()
        .enumerate()
        .map(|(i, &s)| {
            let held = rest && i > n / 3 && i < n / 2;
            let wave = (std::f64::consts::TAU * s / period).sin();
            0.2 * s + if held { 0.0 } else { wave } + 0.01 * ((i * 31) % 7) as f64
        })
        .collect();
    (t, x)
}

/// A failing call into a reused output, and what it is.
type Failure<'a> = (
    &'static str,
    Box<dyn Fn(&mut Analysis) -> cyclic_signal::Result<()> + 'a>,
);

fn analyzer() -> Analyzer {
    Analyzer::new(AnalysisConfig::default()).expect("the default configuration")
}

/// Long, short, jittered and resting recordings in turn, into one reused
/// output: each equals the fresh analysis, bit for bit (`PartialEq` on the
/// floats would let -0 and 0 pass; the debug text does not).
#[test]
fn an_analysis_into_a_reused_output_is_the_fresh_one() {
    let an = analyzer();
    let cases = [
        recording(3000, 0.8, false, false),
        recording(400, 0.3, true, true),
        recording(2500, 0.5, false, true),
        recording(5000, 1.3, true, false),
        recording(200, 0.2, false, false),
    ];
    let mut out = Analysis::default();
    for (t, x) in cases.iter().chain(cases.iter().rev()) {
        an.analyze_into(t, x, &mut out).unwrap();
        assert_eq!(
            format!("{out:?}"),
            format!("{:?}", an.analyze(t, x).unwrap())
        );
    }
}

/// An error leaves the output empty, not holding the last analysis or a
/// partly written one; the next call fills it again.
#[test]
fn an_error_leaves_the_output_empty() {
    let an = analyzer();
    let (t, x) = recording(2000, 0.7, false, false);
    let mut out = Analysis::default();
    let flat = vec![1.0; t.len()];
    let failures: [Failure<'_>; 3] = [
        ("no period", Box::new(|o| an.analyze_into(&t, &flat, o))),
        (
            "too short",
            Box::new(|o| an.analyze_into(&t[..3], &x[..3], o)),
        ),
        (
            "lengths differ",
            Box::new(|o| an.analyze_into(&t, &x[..10], o)),
        ),
    ];
    for (what, fail) in &failures {
        an.analyze_into(&t, &x, &mut out).unwrap();
        assert!(!out.t.is_empty());
        assert!(fail(&mut out).is_err(), "{what}");
        assert_eq!(out, Analysis::default(), "{what}");
        assert!(out.position.capacity() >= t.len(), "{what}: capacity kept");
    }
    an.analyze_into(&t, &x, &mut out).unwrap();
    assert_eq!(out, an.analyze(&t, &x).unwrap());
}

/// `analyze_all_into` grows or shrinks its outputs to the series, and each
/// entry is `analyze_all`'s result: an analysis or the same error (then
/// empty), on two threads.
#[test]
fn the_set_into_reused_outputs_is_the_fresh_set() {
    let an = analyzer();
    let recs = [
        recording(1500, 0.6, false, false),
        recording(900, 0.4, true, true),
        recording(2400, 1.1, false, false),
    ];
    let flat = vec![2.0; recs[0].0.len()];
    let mut series: Vec<Series<'_>> = recs.iter().map(|(t, x)| Series { t, x }).collect();
    series.insert(
        1,
        Series {
            t: &recs[0].0,
            x: &flat,
        },
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let fresh = pool.install(|| an.analyze_all(&series));
    for start_len in [0, 2, 7] {
        let mut out: Vec<Analysis> = (0..start_len)
            .map(|k| an.analyze(&recs[k % 3].0, &recs[k % 3].1).unwrap())
            .collect();
        for _ in 0..2 {
            let results = pool.install(|| an.analyze_all_into(&series, &mut out));
            assert_eq!(out.len(), series.len());
            assert_eq!(results.len(), series.len());
            for ((r, a), f) in results.iter().zip(&out).zip(&fresh) {
                match (r, f) {
                    (Ok(()), Ok(f)) => assert_eq!(format!("{a:?}"), format!("{f:?}")),
                    (Err(e), Err(g)) => {
                        assert_eq!(e.to_string(), g.to_string());
                        assert_eq!(*a, Analysis::default());
                    }
                    (r, f) => panic!("{r:?} against {f:?}"),
                }
            }
        }
    }
    assert!(matches!(fresh[1], Err(Error::NoPeriod { .. })));
}
