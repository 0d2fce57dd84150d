//! The `cyclic` command end to end: outputs on the bundled data, and one
//! line on stderr with exit code 2 for every bad input.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cyclic"))
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn painting() -> Vec<PathBuf> {
    (1..=7)
        .map(|k| root().join(format!("fixtures/painting/demo_{k:02}.csv")))
        .collect()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cyclic-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("the binary runs")
}

/// Exit code 2, one short line on stderr that contains `want`, no panic.
fn assert_bad(out: &Output, want: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim().lines().count(), 1, "one line expected: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(want), "`{want}` not in: {err}");
}

#[test]
fn analyze_json_has_the_contract_fields() {
    let out = run(bin().arg("analyze").arg(&painting()[0]).arg("--json"));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "file",
        "samples",
        "duration",
        "reference",
        "coordinates",
        "phase",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["reference"], "y");
    assert_eq!(v["samples"], 1870);
    let y = &v["coordinates"]["y"];
    for k in ["peaks", "valleys", "periods", "amplitude", "trend"] {
        assert!(y.get(k).is_some(), "missing coordinates.y.{k}");
    }
    let amplitude = y["amplitude"].as_f64().unwrap();
    assert!((amplitude - 0.1549).abs() < 0.005, "amplitude {amplitude}");
    assert!(v["phase"]["repairs"].is_u64() && v["phase"]["circularity"].is_f64());
    // x translates at about 0.032 m/s in demo 1 (fixtures/painting/README.md).
    let slope = v["coordinates"]["x"]["trend"]["slope"].as_f64().unwrap();
    assert!((slope - 0.0323).abs() < 0.003, "slope {slope}");
}

#[test]
fn analyze_prints_one_object_per_file_and_a_summary_by_default() {
    let out = run(bin().arg("analyze").args(&painting()[..2]).arg("--json"));
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.lines().count(), 2);
    for line in text.lines() {
        serde_json::from_str::<serde_json::Value>(line).unwrap();
    }
    let out = run(bin()
        .arg("analyze")
        .arg(&painting()[0])
        .args(["--columns", "y"]));
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("reference `y`") && text.contains("peaks"),
        "{text}"
    );
}

#[test]
fn learn_then_reproduce_writes_the_documented_columns() {
    let dir = scratch("learn");
    for ext in ["msgpack", "json"] {
        let model = dir.join(format!("m.{ext}"));
        let out = run(bin().arg("learn").args(painting()).arg("-o").arg(&model));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let summary = String::from_utf8_lossy(&out.stdout);
        assert!(
            summary.contains("learned from 7 demos") && summary.contains("R^2"),
            "{summary}"
        );
        let csv = dir.join(format!("r_{ext}.csv"));
        let out = run(bin()
            .arg("reproduce")
            .arg(&model)
            .arg("-o")
            .arg(&csv)
            .args(["--period", "3.773", "--duration", "20", "--dt", "0.01"]));
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next(),
            Some("t,phase,x,x_vel,x_acc,y,y_vel,y_acc,z,z_vel,z_acc,x_system,y_system,z_system")
        );
        assert_eq!(lines.count(), 2001);
    }
    // The damped scheme has no system columns; the switching scheme's events go to JSON.
    let model = dir.join("m.msgpack");
    let csv = dir.join("damped.csv");
    let events = dir.join("events.json");
    let out = run(bin()
        .arg("reproduce")
        .arg(&model)
        .arg("-o")
        .arg(&csv)
        .args(["--scheme", "damped"]));
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text.lines().next(),
        Some("t,phase,x,x_vel,x_acc,y,y_vel,y_acc,z,z_vel,z_acc")
    );
    let out = run(bin()
        .arg("reproduce")
        .arg(&model)
        .arg("-o")
        .arg(&csv)
        .arg("--events")
        .arg(&events));
    assert!(out.status.success());
    let ev: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&events).unwrap()).unwrap();
    let ev = ev.as_array().unwrap();
    assert!(
        ev.iter()
            .any(|e| e["dof"] == "y" && e["from"] == "startup" && e["to"] == "damped"),
        "{ev:?}"
    );
    // Both formats reproduce the same numbers.
    let a = std::fs::read_to_string(dir.join("r_msgpack.csv")).unwrap();
    let b = std::fs::read_to_string(dir.join("r_json.csv")).unwrap();
    assert!(a == b, "JSON and MessagePack models reproduce differently");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_input_exits_2_with_one_line() {
    let dir = scratch("bad");
    let empty = dir.join("empty.csv");
    std::fs::write(&empty, "").unwrap();
    let ragged = dir.join("ragged.csv");
    std::fs::write(&ragged, "t,y\n0,1\n0.01,2,3\n").unwrap();
    let backwards = dir.join("back.csv");
    std::fs::write(&backwards, "t,y\n0,1\n0.02,1\n0.01,1\n0.03,1\n").unwrap();
    assert_bad(&run(bin().arg("analyze").arg(&empty)), "the file is empty");
    assert_bad(&run(bin().arg("analyze").arg(&ragged)), "row 3: 3 cells");
    assert_bad(
        &run(bin().arg("analyze").arg(&backwards)),
        "row 4: time 0.01 s is before",
    );
    assert_bad(
        &run(bin().arg("analyze").arg(dir.join("missing.csv"))),
        "missing.csv",
    );
    assert_bad(
        &run(bin()
            .arg("analyze")
            .arg(&painting()[0])
            .args(["--columns", "q"])),
        "no column `q`",
    );
    assert_bad(
        &run(bin()
            .arg("analyze")
            .arg(&painting()[0])
            .args(["--reference", "q"])),
        "`q`",
    );
    let model = dir.join("m.msgpack");
    assert_bad(
        &run(bin().arg("learn").arg(&empty).arg("-o").arg(&model)),
        "the file is empty",
    );
    assert_bad(
        &run(bin()
            .arg("learn")
            .args(painting())
            .arg("-o")
            .arg(dir.join("m.txt"))),
        ".msgpack or .json",
    );
    assert_bad(
        &run(bin()
            .arg("learn")
            .args(painting())
            .args(["--basis", "0"])
            .arg("-o")
            .arg(&model)),
        "",
    );
    assert_bad(
        &run(bin()
            .arg("learn")
            .args(painting())
            .args(["--alpha", "-1"])
            .arg("-o")
            .arg(&model)),
        "alpha",
    );

    let out = run(bin().arg("learn").args(painting()).arg("-o").arg(&model));
    assert!(out.status.success());
    let csv = dir.join("r.csv");
    for (flag, value, want) in [
        ("--period", "0", "invalid period 0"),
        ("--period", "-2", "invalid period -2"),
        ("--dt", "0", "invalid dt 0"),
        ("--duration", "-1", "invalid duration -1"),
        ("--start", "1,2", "start has 2 values"),
    ] {
        assert_bad(
            &run(bin()
                .arg("reproduce")
                .arg(&model)
                .arg("-o")
                .arg(&csv)
                .args([flag, value])),
            want,
        );
    }
    // A truncated model, corrupted bytes, a wrong format version.
    let bytes = std::fs::read(&model).unwrap();
    let truncated = dir.join("truncated.msgpack");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    assert_bad(
        &run(bin().arg("reproduce").arg(&truncated).arg("-o").arg(&csv)),
        "not a valid model file",
    );
    let json = dir.join("m.json");
    assert!(
        run(bin().arg("learn").args(painting()).arg("-o").arg(&json))
            .status
            .success()
    );
    let text = std::fs::read_to_string(&json).unwrap();
    let old = dir.join("old.json");
    std::fs::write(
        &old,
        text.replacen("\"format_version\": 1", "\"format_version\": 99", 1),
    )
    .unwrap();
    assert_bad(
        &run(bin().arg("reproduce").arg(&old).arg("-o").arg(&csv)),
        "format version 99 is not supported",
    );
    assert!(!csv.exists(), "no output is written on failure");
    std::fs::remove_dir_all(&dir).unwrap();
}
