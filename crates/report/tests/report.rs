//! Figures and the report on the bundled painting set: every figure, every
//! section, the E1-E4 table with its numbers, the events.

#![allow(clippy::unwrap_used)] // shared fixture outside #[test] functions

use std::path::{Path, PathBuf};
use std::sync::LazyLock;

use cyclic_dmp::signal::{CsvOptions, Trajectory};
use cyclic_report::figures::{self, FigureOptions};
use cyclic_report::{
    Error, FigureKind, METRIC_NOTES, REPORT_SECTIONS, Study, StudySpec, report_html,
};

fn painting() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/painting");
    (1..=7)
        .map(|k| root.join(format!("demo_{k:02}.csv")))
        .collect()
}

fn read(columns: Option<Vec<String>>) -> Vec<Trajectory> {
    let options = CsvOptions {
        columns,
        ..CsvOptions::default()
    };
    painting()
        .iter()
        .map(|f| Trajectory::from_csv_path(f, &options).unwrap())
        .collect()
}

/// The paper's setting, learned and evaluated once for all tests.
static STUDY: LazyLock<Study> = LazyLock::new(|| {
    let demos = read(None);
    let spec = StudySpec::paper_painting(&demos);
    Study::run(demos, &spec).unwrap()
});

static FIGURES: LazyLock<Vec<figures::Figure>> = LazyLock::new(|| figures::all(&STUDY).unwrap());

#[test]
fn the_study_uses_the_papers_setting() {
    let s = &*STUDY;
    assert!((s.reproduction.period - 3.773).abs() < 1e-12);
    let d4 = &s.demos[3];
    let want = d4.t().last().unwrap() - d4.t()[0];
    let got = *s.reproduction.t.last().unwrap();
    assert!(
        (got - want).abs() <= 0.01 + 1e-9,
        "duration {got} vs demo 4 {want}"
    );
    assert!((s.reproduction.t[1] - 0.01).abs() < 1e-12);
    assert!(s.reproduction.system.is_some(), "switching scheme");
    assert!(s.damped.system.is_none(), "damped comparison");
    assert!(!s.reproduction.events.is_empty());
    assert!(s.evaluation.is_some());
}

#[test]
fn every_figure_is_drawn_once_with_labels_and_legends() {
    let ids: Vec<&str> = FIGURES.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "fig-demos",
            "fig-phase-plot",
            "fig-phase-time",
            "fig-aligned",
            "fig-basis",
            "fig-reproduction-x",
            "fig-reproduction-y",
            "fig-reproduction-z",
            "fig-damped-y",
            "fig-forcing",
            "fig-stroke-x-y",
        ]
    );
    for kind in FigureKind::ALL {
        assert!(FIGURES.iter().any(|f| f.kind == kind), "{kind:?} missing");
    }
    for f in FIGURES.iter() {
        assert!(f.svg.starts_with("<svg"), "{}", f.id);
        assert!(f.svg.trim_end().ends_with("</svg>"), "{}", f.id);
        assert!(f.title.starts_with("Fig"), "{}", f.title);
        assert!(f.caption.len() > 80, "{}: caption too short", f.id);
        // An axis label with a unit on each figure.
        assert!(
            ["(s)", "(m)", "(rad)", "(m/s)"]
                .iter()
                .any(|u| f.svg.contains(u)),
            "{}: no unit in the axis labels",
            f.id
        );
        // A legend everywhere except the 50 kernels of the basis figure.
        if f.kind != FigureKind::Basis {
            assert!(
                f.svg.contains("demo_01.csv")
                    || f.svg.contains("demonstrations")
                    || f.svg.contains("scheme"),
                "{}: no legend",
                f.id
            );
        }
    }
}

#[test]
fn reproduction_panels_show_demos_systems_and_switches() {
    let f = FIGURES
        .iter()
        .find(|f| f.id == "fig-reproduction-y")
        .unwrap();
    for text in [
        "y: position",
        "y: velocity",
        "y: acceleration",
        "position (m)",
        "velocity (m/s)",
        "acceleration (m/s²)",
        "time (s)",
        "demonstrations (smoothed)",
        "undamped start-up (eq. 7)",
        "damped (eq. 2)",
        "switch",
    ] {
        assert!(f.svg.contains(text), "`{text}` missing");
    }
    // Every switch of `y` is listed in the caption at its time.
    let y = STUDY.set.names.iter().position(|n| n == "y").unwrap();
    let events: Vec<_> = STUDY
        .reproduction
        .events
        .iter()
        .filter(|e| e.dof == y)
        .collect();
    assert!(!events.is_empty());
    for e in events {
        assert!(
            f.caption.contains(&format!("{:.2} s", e.t)),
            "{}",
            f.caption
        );
    }
    // The damped-only figure has no switches and one system.
    let d = FIGURES.iter().find(|f| f.id == "fig-damped-y").unwrap();
    assert!(d.svg.contains("reproduction (damped)"));
    assert!(!d.svg.contains("undamped start-up"));
}

#[test]
fn draw_selects_coordinates_and_rejects_unknown_ones() {
    let s = &*STUDY;
    let one = FigureOptions {
        coordinate: Some("x".into()),
        pair: None,
    };
    let f = figures::draw(s, FigureKind::Demos, &one).unwrap();
    assert_eq!(f.id, "fig-demos-x");
    assert!(f.svg.contains("x: 7 demonstrations") && !f.svg.contains("y: 7 demonstrations"));
    let f = figures::draw(s, FigureKind::Forcing, &one).unwrap();
    assert_eq!(f.id, "fig-forcing-x");
    let pair = FigureOptions {
        coordinate: None,
        pair: Some(("z".into(), "y".into())),
    };
    let f = figures::draw(s, FigureKind::Stroke, &pair).unwrap();
    assert_eq!(f.id, "fig-stroke-z-y");
    let bad = FigureOptions {
        coordinate: Some("w".into()),
        pair: None,
    };
    let err = figures::draw(s, FigureKind::Reproduction, &bad).unwrap_err();
    assert!(
        matches!(err, Error::UnknownCoordinate { ref name, .. } if name == "w"),
        "{err}"
    );
    for kind in FigureKind::ALL {
        assert_eq!(FigureKind::parse(kind.name()).unwrap(), kind);
    }
    assert!(matches!(
        FigureKind::parse("histogram"),
        Err(Error::UnknownFigure { .. })
    ));
}

#[test]
fn the_report_is_self_contained_and_complete() {
    let s = &*STUDY;
    let html = report_html(s, &FIGURES);
    assert!(html.starts_with("<!DOCTYPE html>"));
    for (id, title) in REPORT_SECTIONS {
        assert!(
            html.contains(&format!("<section id=\"{id}\">")),
            "section {id}"
        );
        assert!(
            html.contains(&format!("<h2>{title}</h2>")),
            "heading {title}"
        );
    }
    for f in FIGURES.iter() {
        assert!(
            html.contains(&format!("<figure id=\"{}\">", f.id)),
            "{}",
            f.id
        );
        assert!(html.contains(&f.svg), "{} not inline", f.id);
    }
    assert_eq!(html.matches("<svg").count(), FIGURES.len());
    // No external assets: the only URL is the SVG namespace.
    for bad in ["<script", "<link", "<img", "src=", "url("] {
        assert!(!html.contains(bad), "`{bad}` in the report");
    }
    let without_ns = html.replace("http://www.w3.org/2000/svg", "");
    assert!(!without_ns.contains("http://") && !without_ns.contains("https://"));
    // Data summary: every demonstration by name.
    for k in 1..=7 {
        assert!(html.contains(&format!("demo_{k:02}.csv")));
    }
    // E1-E4 table: every number of every arm and coordinate, E3 marked.
    let e = s.evaluation.as_ref().unwrap();
    let mut experiments = vec![("E1", &e.e1), ("E2", &e.e2)];
    experiments.extend(e.e4.as_ref().map(|e4| ("E4", e4)));
    assert_eq!(
        experiments.len(),
        3,
        "x translates in the painting set: E4 applies"
    );
    for (id, arms) in experiments {
        for (arm, metrics) in arms {
            for (coord, m) in metrics {
                let row = format!(
                    "<td class=\"l\">{id}</td><td class=\"l\">{arm}</td><td class=\"l\">{coord}</td>\
                     <td>{:.4e}</td><td>{:.4e}</td><td>{:.4e}</td>",
                    m.rmse, m.max_acc, m.demo_max_acc
                );
                assert!(html.contains(&row), "missing row {row}");
            }
        }
    }
    assert!(html.contains("<td class=\"l\">E3</td>") && html.contains("E3</td><td class=\"l na\""));
    assert!(html.contains("does not apply: the demonstrations share no baseline"));
    for (name, _) in METRIC_NOTES {
        assert!(
            html.contains(&format!("<dt><code>{name}</code></dt>")),
            "{name}"
        );
    }
    // Model parameters and every event.
    let c = s.model.config();
    assert!(html.contains(&format!(
        "<td class=\"l\">alpha (eq. 2)</td><td>{}</td>",
        c.alpha
    )));
    assert!(html.contains(&format!(
        "<td class=\"l\">von Mises kernels N</td><td>{}</td>",
        c.basis.n_kernels
    )));
    for d in s.model.dofs() {
        assert!(html.contains(&format!(
            "<td class=\"l\">{}</td><td>{:.5}</td>",
            d.name, d.goal
        )));
    }
    for ev in &s.reproduction.events {
        assert!(html.contains(&format!("<tr><td>{:.3}</td><td>{:.4}</td>", ev.t, ev.phase)));
    }
}

/// The baseline-step fixture has a baseline/amplitude change: E3 has rows.
#[test]
fn the_report_shows_e3_where_it_applies() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/synthetic/baseline_step");
    let files: Vec<PathBuf> = (1..=3)
        .map(|k| dir.join(format!("demo_{k:02}.csv")))
        .collect();
    let s = Study::from_csv_files(&files, &StudySpec::default()).unwrap();
    let e3 = s
        .evaluation
        .as_ref()
        .unwrap()
        .e3
        .as_ref()
        .expect("E3 applies");
    let html = report_html(&s, &figures::all(&s).unwrap());
    for (arm, metrics) in e3 {
        for (coord, m) in metrics {
            let row = format!(
                "<td class=\"l\">E3</td><td class=\"l\">{arm}</td><td class=\"l\">{coord}</td>\
                 <td>{:.4e}</td>",
                m.rmse
            );
            assert!(html.contains(&row), "missing row {row}");
        }
    }
    assert!(!html.contains("does not apply: the demonstrations share no baseline"));
}

#[test]
fn a_report_without_evaluation_or_switches_says_so() {
    let demos = read(Some(vec!["y".into()]));
    let spec = StudySpec {
        evaluate: false,
        reproduction: cyclic_dmp::ReproductionSpec::default(), // damped scheme
        ..StudySpec::default()
    };
    let s = Study::run(demos, &spec).unwrap();
    let figs = figures::all(&s).unwrap();
    assert!(
        figs.iter().all(|f| f.kind != FigureKind::Stroke),
        "one coordinate: no stroke path"
    );
    let err = figures::draw(&s, FigureKind::Stroke, &FigureOptions::default()).unwrap_err();
    assert!(
        matches!(
            err,
            Error::TooFewCoordinates {
                required: 2,
                found: 1,
                ..
            }
        ),
        "{err}"
    );
    let html = report_html(&s, &figs);
    assert!(html.contains("The experiments were not run"));
    assert!(html.contains("No switching events"));
    assert!(matches!(
        Study::run(Vec::new(), &spec),
        Err(Error::NoDemonstrations)
    ));
}
