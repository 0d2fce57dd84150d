//! `cyclic demo`: the first run. Learns the bundled painting set, reproduces
//! it in the paper's setting and writes everything a newcomer wants to look
//! at into one directory.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};

use cyclic_dmp::Learner;
use cyclic_dmp::evaluate::evaluate;
use cyclic_report::{DEFAULT_PNG_SCALE, Study, StudySpec, figures, report_html};

use crate::common::{emit, read_demos, write_file};
use crate::plot::{Format, encode};

/// Where the bundled painting demonstrations live (fixed at build time).
const PAINTING_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/painting");

/// Arguments of `cyclic demo`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Directory to write into (created if missing).
    #[arg(short, long, default_value = "cyclic-demo")]
    output: PathBuf,
    /// Demonstration CSV files instead of the bundled painting set.
    #[arg(long, num_args = 1..)]
    demos: Vec<PathBuf>,
    /// Also write every figure as PNG (at twice the SVG's pixel size).
    #[arg(long)]
    png: bool,
}

/// The bundled painting demonstrations, `demo_01.csv` ... in order.
fn bundled_demos() -> Result<Vec<PathBuf>> {
    let dir = Path::new(PAINTING_DIR);
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading the bundled demonstrations in {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("demo_") && n.ends_with(".csv"))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        bail!("no demo_*.csv in {}: pass --demos FILES", dir.display());
    }
    Ok(files)
}

/// Runs `f`, printing `what` before and its duration after.
fn step<T>(what: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
    emit(&format!("{what} ..."))?;
    let start = Instant::now();
    let out = f()?;
    emit(&format!("  done in {:.2} s", start.elapsed().as_secs_f64()))?;
    Ok(out)
}

pub(crate) fn run(args: &Args) -> Result<()> {
    let files = if args.demos.is_empty() {
        bundled_demos()?
    } else {
        args.demos.clone()
    };
    let demos = read_demos(&files, &[])?;
    let spec = StudySpec {
        evaluate: false,
        ..StudySpec::paper_painting(&demos)
    };
    let learner = Learner::new(spec.learner.clone())?;
    let (set, model) = step(
        &format!("learning from {} demonstrations", demos.len()),
        || {
            let set = learner.analyze(&demos)?;
            let model = learner.fit_analyzed(&set)?;
            Ok((set, model))
        },
    )?;
    let period = spec.reproduction.period.unwrap_or(model.period().mean);
    let mut study = step(
        &format!(
            "reproducing at period {period:.3} s (switching scheme, and damped for comparison)"
        ),
        || Ok(Study::assemble(demos, set, model, &spec)?),
    )?;
    let evaluation = step("evaluating the experiments E1, E2, E4", || {
        Ok(evaluate(&study.demos, &spec.learner)?)
    })?;
    study.evaluation = Some(evaluation);
    let figs = step("drawing the figures", || Ok(figures::all(&study)?))?;

    let dir = &args.output;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    let mut write = |name: &str, bytes: &[u8]| -> Result<()> {
        let path = dir.join(name);
        write_file(&path, bytes)?;
        written.push(path);
        Ok(())
    };
    write("model.msgpack", &study.model.to_msgpack()?)?;
    let mut csv = Vec::new();
    study
        .reproduction
        .write_csv(&mut csv)
        .context("formatting the CSV")?;
    write("reproduction.csv", &csv)?;
    for f in &figs {
        write(&format!("{}.svg", f.id), f.svg.as_bytes())?;
        if args.png {
            write(
                &format!("{}.png", f.id),
                &encode(&f.svg, Format::Png, DEFAULT_PNG_SCALE)?,
            )?;
        }
    }
    write("report.html", report_html(&study, &figs).as_bytes())?;

    for path in &written {
        emit(&format!("wrote {}", path.display()))?;
    }
    emit(&format!(
        "open {} in a browser to see what was learned",
        dir.join("report.html").display()
    ))
}
