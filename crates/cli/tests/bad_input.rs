//! The command-line part of the bad-input catalogue: every bad file,
//! argument and model is exit code 2 with one line on stderr naming the
//! file (and row, column or demo), nothing panics, and a failed run leaves
//! existing outputs untouched. Numerical faults are warnings in the `learn`
//! summary.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::f64::consts::TAU;
use std::path::{Path, PathBuf};
use std::process::Output;

/// A scratch directory of this test binary, removed by [`Scratch::drop`].
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("cyclic-bad-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    /// Writes `bytes` to `name` and returns its path.
    fn file(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, bytes).unwrap();
        path
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `cyclic` with `args`.
fn cyclic<I, S>(args: I) -> Output
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    std::process::Command::new(env!("CARGO_BIN_EXE_cyclic"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Exit code 2 and exactly one line on stderr holding every one of `want`.
#[track_caller]
fn refused(out: &Output, want: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(err.lines().count(), 1, "one line expected: {err:?}");
    assert!(err.starts_with("error: "), "{err}");
    for w in want {
        assert!(err.contains(w), "`{w}` not in: {err}");
    }
}

#[track_caller]
fn succeeded(out: &Output) -> String {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// A cyclic demonstration at 100 Hz: `x` a drifting cosine, `y` its sine.
fn wave_csv(seconds: f64, period: impl Fn(f64) -> f64) -> String {
    let mut text = String::from("t,x,y\n");
    let mut phase = 0.0_f64;
    let n = (seconds / 0.01) as usize;
    for j in 0..n {
        let t = j as f64 * 0.01;
        text.push_str(&format!(
            "{t:.2},{:.6},{:.6}\n",
            0.5 + 0.1 * phase.cos(),
            0.2 + 0.05 * phase.sin()
        ));
        phase += TAU * 0.01 / period(t);
    }
    text
}

fn good_csv() -> String {
    wave_csv(12.0, |t| 2.0 + 0.02 * t)
}

fn name(path: &Path) -> String {
    path.file_name().unwrap().to_string_lossy().into_owned()
}

#[test]
fn every_csv_defect_names_file_and_place_in_analyze_and_learn() {
    let dir = Scratch::new("csv");
    let cases: &[(&str, &[u8], &[&str])] = &[
        ("empty.csv", b"", &["the file is empty"]),
        ("header.csv", b"t,x\n", &["only a header"]),
        ("no_t.csv", b"time,x\n0,1\n", &["row 1", "must be `t`"]),
        (
            "dup.csv",
            b"t,x,x\n0,1,1\n",
            &["row 1, column 3", "duplicate column name `x`"],
        ),
        (
            "text.csv",
            b"t,x\n0,1\n0.01,abc\n",
            &["row 3, column `x`", "`abc` is not a number"],
        ),
        (
            "nan.csv",
            b"t,x\n0,1\n0.01,NaN\n",
            &["row 3, column `x`", "not finite"],
        ),
        (
            "inf.csv",
            b"t,x\n0,1\n0.01,-inf\n",
            &["row 3, column `x`", "not finite"],
        ),
        (
            "back.csv",
            b"t,x\n0,1\n0.02,1\n0.01,1\n0.03,1\n",
            &["row 4", "is before"],
        ),
        (
            "repeat.csv",
            b"t,x\n0,1\n0.01,1\n0.01,1\n0.03,1\n",
            &["row 4", "duplicate time stamp"],
        ),
        ("single.csv", b"t,x\n0,1\n", &["1 samples, need at least 4"]),
        (
            "ragged.csv",
            b"t,x,y\n0,1,2\n0.01,1\n",
            &["row 3", "2 cells, the header has 3"],
        ),
        ("binary.csv", b"t,x\n0,\xff\xfe\n", &["binary.csv"]),
    ];
    let model = dir.path("m.msgpack");
    for (file, bytes, want) in cases {
        let path = dir.file(file, bytes);
        let mut want = want.to_vec();
        want.push(file);
        refused(&cyclic([Path::new("analyze"), &path]), &want);
        refused(
            &cyclic([Path::new("learn"), &path, Path::new("-o"), &model]),
            &want,
        );
        // Named after a good file, the bad one is still found.
        let good = dir.file("good.csv", good_csv());
        refused(
            &cyclic([Path::new("learn"), &good, &path, Path::new("-o"), &model]),
            &want,
        );
    }
    assert!(!model.exists());
}

#[test]
fn a_1_gb_file_is_refused_at_once() {
    let dir = Scratch::new("huge");
    let path = dir.path("huge.csv");
    std::fs::File::create(&path)
        .unwrap()
        .set_len(1 << 30)
        .unwrap();
    let started = std::time::Instant::now();
    refused(
        &cyclic([Path::new("analyze"), &path]),
        &["huge.csv", "1073741824 bytes is over the limit"],
    );
    assert!(started.elapsed().as_secs_f64() < 5.0, "the file was read");
}

#[test]
fn tracker_oddities_and_gaps_are_accepted() {
    let dir = Scratch::new("odd");
    let plain = dir.file("plain.csv", good_csv());
    let odd = dir.file(
        "odd.csv",
        format!("\u{feff}{}", good_csv().replace('\n', "\r\n")),
    );
    let a = succeeded(&cyclic([Path::new("analyze"), &plain, Path::new("--json")]));
    let b = succeeded(&cyclic([Path::new("analyze"), &odd, Path::new("--json")]));
    assert_eq!(a.replace("plain.csv", "odd.csv"), b);
    // A ten-minute gap in the middle of the recording is not an error.
    let mut gap = String::from("t,x,y\n");
    for (k, line) in good_csv().lines().skip(1).enumerate() {
        let (t, rest) = line.split_once(',').unwrap();
        let t: f64 = t.parse().unwrap();
        let t = if k >= 600 { t + 600.0 } else { t };
        gap.push_str(&format!("{t:.2},{rest}\n"));
    }
    let gap = dir.file("gap.csv", gap);
    succeeded(&cyclic([Path::new("analyze"), &gap]));
}

#[test]
fn signals_without_cycles_name_the_demo() {
    let dir = Scratch::new("signals");
    let good = dir.file("good.csv", good_csv());
    let flat = dir.file(
        "flat.csv",
        (0..1200).fold(String::from("t,x,y\n"), |s, j| {
            s + &format!("{:.2},0.5,0.2\n", j as f64 * 0.01)
        }),
    );
    let model = dir.path("m.json");
    refused(
        &cyclic([Path::new("learn"), &flat, Path::new("-o"), &model]),
        &["demo 0 (", "flat.csv"],
    );
    refused(
        &cyclic([
            Path::new("learn"),
            &good,
            &good,
            &flat,
            Path::new("-o"),
            &model,
        ]),
        &["demo 2 (", "flat.csv"],
    );
    let other = dir.file("other.csv", good_csv().replacen("t,x,y", "t,x,z", 1));
    refused(
        &cyclic([Path::new("learn"), &good, &other, Path::new("-o"), &model]),
        &["demo 1 (", "other.csv", "[x,z]"],
    );
    assert!(!model.exists());
}

#[test]
fn bad_arguments_are_one_line() {
    let dir = Scratch::new("args");
    let good = dir.file("good.csv", good_csv());
    let model = dir.path("m.msgpack");
    let learn = |extra: &[&str]| {
        let mut args: Vec<std::ffi::OsString> = vec![
            "learn".into(),
            good.clone().into(),
            "-o".into(),
            model.clone().into(),
        ];
        args.extend(extra.iter().map(Into::into));
        cyclic(args)
    };
    refused(&learn(&["--basis", "0"]), &["kernel"]);
    refused(&learn(&["--basis", "-3"]), &["-3"]);
    refused(&learn(&["--alpha", "nan"]), &["alpha"]);
    refused(&learn(&["--alpha", "abc"]), &["--alpha", "abc"]);
    refused(&learn(&["--beta", "0"]), &["beta"]);
    refused(&learn(&["--reference", "q"]), &["`q`", "x,y"]);
    refused(
        &learn(&["--columns", "x,q"]),
        &["no column `q`", "good.csv"],
    );
    refused(
        &learn(&["--columns", "x,x"]),
        &["duplicate column name `x`"],
    );
    refused(&learn(&["--phase", "magic"]), &["magic"]);
    refused(&learn(&["--colour", "blue"]), &["--colour"]);
    refused(&cyclic(["learn"]), &["required"]);
    refused(&cyclic(["frobnicate"]), &["frobnicate"]);
    assert!(!model.exists());

    succeeded(&learn(&[]));
    let out = dir.path("r.csv");
    let reproduce = |flag: &str, value: &str| {
        cyclic([
            OsArg::from("reproduce"),
            model.clone().into(),
            "-o".into(),
            out.clone().into(),
            flag.into(),
            value.into(),
        ])
    };
    for (flag, value, want) in [
        ("--period", "nan", "invalid period NaN"),
        ("--period", "inf", "invalid period inf"),
        ("--period", "-1", "invalid period -1"),
        ("--period", "fast", "--period"),
        ("--dt", "-0.01", "invalid dt -0.01"),
        ("--dt", "100", "must not exceed the duration"),
        ("--dt", "0.2", "is stable only for dt below"),
        ("--duration", "nan", "invalid duration NaN"),
        ("--duration", "1e30", "too many samples"),
        ("--amplitude-scale", "-1", "amplitude scale"),
        ("--baseline-shift", "nan", "baseline shift"),
        ("--start", "1,2,3", "start has 3 values"),
        ("--start", "1,abc", "--start"),
        ("--scheme", "magic", "magic"),
    ] {
        refused(&reproduce(flag, value), &[want]);
    }
    assert!(!out.exists(), "no output is written on failure");
    // The help is not an error.
    assert!(cyclic(["--help"]).status.success());
    assert!(cyclic(["learn", "--help"]).status.success());
}

type OsArg = std::ffi::OsString;

#[test]
fn bad_model_files_name_the_file() {
    let dir = Scratch::new("models");
    let good = dir.file("good.csv", good_csv());
    let json = dir.path("m.json");
    succeeded(&cyclic([Path::new("learn"), &good, Path::new("-o"), &json]));
    let text = std::fs::read_to_string(&json).unwrap();
    let msgpack = dir.path("m.msgpack");
    succeeded(&cyclic([
        Path::new("learn"),
        &good,
        Path::new("-o"),
        &msgpack,
    ]));
    let bytes = std::fs::read(&msgpack).unwrap();
    let mut flipped = bytes.clone();
    for i in (0..flipped.len()).step_by(7) {
        flipped[i] ^= 0x5a;
    }
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value.as_object_mut().unwrap().remove("dt");
    let missing = serde_json::to_string(&value).unwrap();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["dofs"][0]["colour"] = serde_json::Value::from("blue");
    let unknown = serde_json::to_string(&value).unwrap();
    let cases: Vec<(&str, Vec<u8>, &[&str])> = vec![
        ("empty.msgpack", Vec::new(), &["not a valid model file"]),
        ("empty.json", Vec::new(), &["not a valid model file"]),
        (
            "half.msgpack",
            bytes[..bytes.len() / 2].to_vec(),
            &["not a valid model file"],
        ),
        (
            "half.json",
            text.as_bytes()[..text.len() / 2].to_vec(),
            &["not a valid model file"],
        ),
        ("flipped.msgpack", flipped, &[]),
        (
            "v7.json",
            text.replacen("\"format_version\": 1", "\"format_version\": 7", 1)
                .into_bytes(),
            &["format version 7"],
        ),
        (
            "missing.json",
            missing.into_bytes(),
            &["missing field `dt`"],
        ),
        (
            "unknown.json",
            unknown.into_bytes(),
            &["unknown field `colour`"],
        ),
        ("swapped.json", bytes.clone(), &["not a valid model file"]),
        ("model.txt", bytes.clone(), &["unknown model format"]),
    ];
    let out = dir.path("r.csv");
    for (file, content, want) in cases {
        let path = dir.file(file, content);
        let mut want = want.to_vec();
        want.push(file);
        refused(
            &cyclic([Path::new("reproduce"), &path, Path::new("-o"), &out]),
            &want,
        );
    }
    refused(
        &cyclic([
            Path::new("reproduce"),
            &dir.path("absent.json"),
            Path::new("-o"),
            &out,
        ]),
        &["absent.json"],
    );
    assert!(!out.exists());
}

#[test]
fn a_failed_run_leaves_existing_outputs_whole() {
    let dir = Scratch::new("faults");
    let good = dir.file("good.csv", good_csv());
    let empty = dir.file("empty.csv", "");
    let model = dir.path("m.msgpack");
    succeeded(&cyclic([
        Path::new("learn"),
        &good,
        Path::new("-o"),
        &model,
    ]));
    let before = std::fs::read(&model).unwrap();
    refused(
        &cyclic([Path::new("learn"), &empty, Path::new("-o"), &model]),
        &["empty.csv"],
    );
    assert_eq!(
        std::fs::read(&model).unwrap(),
        before,
        "the model was touched"
    );
    let out = dir.file("r.csv", "precious\n");
    refused(
        &cyclic([
            Path::new("reproduce"),
            &model,
            Path::new("-o"),
            &out,
            Path::new("--period"),
            Path::new("0"),
        ]),
        &["period"],
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "precious\n");
    // An output directory that does not exist: one line, nothing left behind.
    let nowhere = dir.path("no/such/dir/m.msgpack");
    refused(
        &cyclic([Path::new("learn"), &good, Path::new("-o"), &nowhere]),
        &["no/such/dir"],
    );
    // A directory where the file should go.
    let taken = dir.path("taken.csv");
    std::fs::create_dir_all(&taken).unwrap();
    refused(
        &cyclic([Path::new("reproduce"), &model, Path::new("-o"), &taken]),
        &["taken.csv"],
    );
    let mut left: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| name(&e.unwrap().path()))
        .collect();
    left.sort();
    assert_eq!(
        left,
        ["empty.csv", "good.csv", "m.msgpack", "r.csv", "taken.csv"],
        "temporary files left"
    );
}

#[test]
fn numerical_faults_are_warnings_in_the_learn_summary() {
    let dir = Scratch::new("warn");
    let model = dir.path("m.msgpack");
    let clean = dir.file("clean.csv", good_csv());
    let summary = succeeded(&cyclic([
        Path::new("learn"),
        &clean,
        Path::new("-o"),
        &model,
    ]));
    assert!(!summary.contains("warning"), "{summary}");
    // The period doubles half-way: 1.5 s cycles, then 3 s cycles.
    let spread = dir.file(
        "spread.csv",
        wave_csv(24.0, |t| if t < 9.0 { 1.5 } else { 3.0 }),
    );
    let summary = succeeded(&cyclic([
        Path::new("learn"),
        &clean,
        &spread,
        Path::new("-o"),
        &model,
    ]));
    let line = summary
        .lines()
        .find(|l| l.contains("warning: demo 1 (") && l.contains("spread.csv"))
        .unwrap_or_else(|| panic!("no period warning in:\n{summary}"));
    assert!(line.contains("period varies"), "{line}");
    // Heavy noise on the reference: a poor fit or a noisy phase is reported.
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut noisy = String::from("t,x,y\n");
    for (k, line) in good_csv().lines().skip(1).enumerate() {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let e = ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.08;
        let cells: Vec<&str> = line.split(',').collect();
        let x: f64 = cells[1].parse().unwrap();
        noisy.push_str(&format!(
            "{:.2},{:.6},{}\n",
            k as f64 * 0.01,
            x + e,
            cells[2]
        ));
    }
    let noisy = dir.file("noisy.csv", noisy);
    let out = cyclic([Path::new("learn"), &noisy, Path::new("-o"), &model]);
    if out.status.success() {
        let summary = String::from_utf8_lossy(&out.stdout);
        assert!(summary.contains("warning: "), "{summary}");
    } else {
        refused(&out, &["noisy.csv"]);
    }
}
