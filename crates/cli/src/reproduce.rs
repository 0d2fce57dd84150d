//! `cyclic reproduce`: model file in, trajectory CSV out.

use std::path::PathBuf;

use anyhow::{Context, Result};

use clap::ValueEnum;

use cyclic_dmp::{Model, ReproductionSpec, Scheme, Translation};

use crate::common::{emit, write_file};

/// Arguments of `cyclic reproduce`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Model file (`.msgpack` or `.json`) written by `cyclic learn`.
    model: PathBuf,
    /// CSV to write: `t,phase`, then `NAME,NAME_vel,NAME_acc` per coordinate.
    #[arg(short, long)]
    output: PathBuf,
    /// Period in seconds (default: mean period of the demonstrations).
    #[arg(long, allow_hyphen_values = true)]
    period: Option<f64>,
    /// Duration in seconds (default: the longest demonstration).
    #[arg(long, allow_hyphen_values = true)]
    duration: Option<f64>,
    /// Time step in seconds (default: the demonstrations').
    #[arg(long, allow_hyphen_values = true)]
    dt: Option<f64>,
    /// Scale of the oscillation about the baseline.
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    amplitude_scale: f64,
    /// Shift of every coordinate's baseline (demo units).
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    baseline_shift: f64,
    /// Start position per coordinate, comma separated (default: mean initial state).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    start: Option<Vec<f64>>,
    /// `switching`: undamped start-up, damped cycles, smooth hand-over (adds
    /// a `NAME_system` column per coordinate); `damped`: eq. 2 alone.
    #[arg(long, value_enum, default_value_t = SchemeArg::Switching)]
    scheme: SchemeArg,
    /// How a translating coordinate's moving goal advances at another period:
    /// `stroke` keeps the demonstrations' advance per stroke (their stroke
    /// spacing); `time` keeps their speed (time-linked).
    #[arg(long, value_enum, default_value_t = TranslationArg::Stroke)]
    translation: TranslationArg,
    /// Write every switch (time, phase, DOF, from, to, state) as JSON here.
    #[arg(long)]
    events: Option<PathBuf>,
}

/// Reproduction schemes.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum SchemeArg {
    /// Switching supervisor (the paper's Section IV).
    Switching,
    /// The damped system alone (Sections II-III).
    Damped,
}

/// How the moving goal advances.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum TranslationArg {
    /// The demonstrations' advance per stroke.
    Stroke,
    /// The demonstrations' speed.
    Time,
}

pub(crate) fn run(args: &Args) -> Result<()> {
    let model = Model::load(&args.model).map_err(|e| {
        // Every load error names the file except a foreign format version.
        let name = args.model.display().to_string();
        let named = e.to_string().contains(&name);
        let e = anyhow::Error::from(e);
        if named { e } else { e.context(name) }
    })?;
    let spec = ReproductionSpec {
        period: args.period,
        duration: args.duration,
        dt: args.dt,
        amplitude_scale: args.amplitude_scale,
        baseline_shift: args.baseline_shift,
        start: args.start.clone(),
        scheme: match args.scheme {
            SchemeArg::Switching => Scheme::Switching,
            SchemeArg::Damped => Scheme::Damped,
        },
        translation: match args.translation {
            TranslationArg::Stroke => Translation::PerStroke,
            TranslationArg::Time => Translation::PerSecond,
        },
        ..ReproductionSpec::default()
    };
    let out = model.reproduce(&spec)?;
    let mut csv = Vec::new();
    out.write_csv(&mut csv).context("formatting the CSV")?;
    write_file(&args.output, &csv)?;
    if let Some(path) = &args.events {
        let events: Vec<serde_json::Value> = out
            .events
            .iter()
            .map(|e| {
                serde_json::json!({
                    "t": e.t,
                    "phase": e.phase,
                    "dof": out.names[e.dof],
                    "from": e.from,
                    "to": e.to,
                    "state": {"y": e.y, "v": e.v, "a_before": e.a_before, "a_after": e.a_after},
                })
            })
            .collect();
        write_file(path, serde_json::to_string_pretty(&events)?.as_bytes())?;
    }
    emit(&format!(
        "wrote {} samples ({:.3} s at period {:.3} s) to {}",
        out.t.len(),
        out.t.last().copied().unwrap_or(0.0),
        out.period,
        args.output.display()
    ))?;
    Ok(())
}
