//! `cyclic demo`, `cyclic report` and `cyclic plot` end to end.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cyclic"))
}

fn painting() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/painting");
    (1..=7)
        .map(|k| root.join(format!("demo_{k:02}.csv")))
        .collect()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cyclic-demo-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn ok(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "stderr: {err}");
    String::from_utf8(out.stdout.clone()).unwrap()
}

const FILES: [&str; 14] = [
    "model.msgpack",
    "reproduction.csv",
    "fig-demos.svg",
    "fig-phase-plot.svg",
    "fig-phase-time.svg",
    "fig-aligned.svg",
    "fig-basis.svg",
    "fig-reproduction-x.svg",
    "fig-reproduction-y.svg",
    "fig-reproduction-z.svg",
    "fig-damped-y.svg",
    "fig-forcing.svg",
    "fig-stroke-x-y.svg",
    "report.html",
];

#[test]
fn demo_writes_every_file_and_says_so() {
    let dir = scratch("bundled").join("out");
    let stdout = ok(&bin().arg("demo").arg("-o").arg(&dir).output().unwrap());
    for name in FILES {
        let path = dir.join(name);
        let len = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{name} missing or empty");
        assert!(
            stdout.contains(&format!("wrote {}", path.display())),
            "{name} not printed"
        );
    }
    for step in [
        "learning from 7 demonstrations",
        "evaluating",
        "drawing the figures",
        "done in",
    ] {
        assert!(stdout.contains(step), "`{step}` not in the progress lines");
    }
    // The model loads, the CSV has the switching columns and demo 4's length.
    let model = cyclic_dmp_model(&dir.join("model.msgpack"));
    assert_eq!(model, "x,y,z");
    let csv = std::fs::read_to_string(dir.join("reproduction.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,phase,x,x_vel,x_acc") && header.ends_with("z_system"),
        "{header}"
    );
    let demo4 = std::fs::read_to_string(&painting()[3]).unwrap();
    let last_t = |text: &str| -> f64 {
        text.lines()
            .last()
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!((last_t(&csv) - last_t(&demo4)).abs() <= 0.01 + 1e-9);
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    assert_eq!(html.matches("<svg").count(), 11);
    assert!(html.contains("period 3.773 s"));
}

/// The coordinate names of a saved model, read back through `reproduce`.
fn cyclic_dmp_model(path: &Path) -> String {
    let out_csv = path.with_extension("check.csv");
    ok(&bin()
        .arg("reproduce")
        .arg(path)
        .arg("-o")
        .arg(&out_csv)
        .args(["--duration", "1", "--scheme", "damped"])
        .output()
        .unwrap());
    let text = std::fs::read_to_string(&out_csv).unwrap();
    let header = text.lines().next().unwrap();
    header
        .split(',')
        .skip(2)
        .filter(|c| !c.contains('_'))
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn demo_accepts_other_demonstrations() {
    let dir = scratch("subset");
    let demos = &painting()[..3];
    let stdout = ok(&bin()
        .arg("demo")
        .arg("-o")
        .arg(&dir)
        .arg("--png")
        .arg("--demos")
        .args(demos)
        .output()
        .unwrap());
    assert!(stdout.contains("learning from 3 demonstrations"));
    assert!(dir.join("report.html").exists() && dir.join("reproduction.csv").exists());
    // --png: a PNG beside every SVG.
    let svgs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
        .collect();
    assert!(svgs.len() >= 9, "{} figures", svgs.len());
    for svg in &svgs {
        let png = std::fs::read(svg.with_extension("png")).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{}", svg.display());
    }
}

#[test]
fn report_and_plot_write_their_files() {
    let dir = scratch("report");
    let html = dir.join("r.html");
    ok(&bin()
        .arg("report")
        .args(painting())
        .arg("-o")
        .arg(&html)
        .output()
        .unwrap());
    let text = std::fs::read_to_string(&html).unwrap();
    for id in [
        "data",
        "figures",
        "evaluation",
        "model",
        "reproduction",
        "events",
    ] {
        assert!(text.contains(&format!("<section id=\"{id}\">")), "{id}");
    }
    let svg = dir.join("stroke.svg");
    let stdout = ok(&bin()
        .args(["plot", "stroke"])
        .args(painting())
        .args(["--pair", "x,z", "-o"])
        .arg(&svg)
        .output()
        .unwrap());
    assert!(stdout.contains("Fig. 8a"));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.contains("x-z plane"));

    // PNG by extension (2 pixels per SVG pixel), or by --format whatever the name.
    let png = dir.join("basis.png");
    ok(&bin()
        .args(["plot", "basis"])
        .args(painting())
        .arg("-o")
        .arg(&png)
        .output()
        .unwrap());
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let be32 = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    let (w, h) = (be32(16), be32(20));
    assert_eq!(w, 1800, "PNG width {w}");
    assert!(h >= 200 && h % 2 == 0, "PNG height {h}");
    let forced = dir.join("basis.img");
    ok(&bin()
        .args(["plot", "basis", "--format", "png", "--scale", "1"])
        .args(painting())
        .arg("-o")
        .arg(&forced)
        .output()
        .unwrap());
    let small = std::fs::read(&forced).unwrap();
    assert_eq!(&small[..8], &bytes[..8]);
    let small_w = u32::from_be_bytes(small[16..20].try_into().unwrap());
    assert_eq!(small_w, 900);
}

#[test]
fn plot_errors_are_one_line_with_exit_code_2() {
    let dir = scratch("bad");
    for (args, want) in [
        (vec!["plot", "histogram"], "no figure kind `histogram`"),
        (vec!["plot", "demos"], "figures are written as .svg or .png"),
        (
            vec!["plot", "basis", "--scale", "0"],
            "--scale must be a positive number",
        ),
        (
            vec!["plot", "reproduction", "--coordinate", "w"],
            "no coordinate `w`",
        ),
    ] {
        let ext = if want.contains(".svg") { "jpg" } else { "png" };
        let out = bin()
            .args(&args)
            .args(painting())
            .arg("-o")
            .arg(dir.join(format!("f.{ext}")))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(want), "`{want}` not in {err}");
    }
}
