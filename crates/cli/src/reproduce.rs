//! `cyclic reproduce`: model file in, trajectory CSV out.

use std::path::PathBuf;

use anyhow::{Context, Result};

use cyclic_dmp::{Model, ReproductionSpec};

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
}

pub(crate) fn run(args: &Args) -> Result<()> {
    let model = Model::load(&args.model)?;
    let spec = ReproductionSpec {
        period: args.period,
        duration: args.duration,
        dt: args.dt,
        amplitude_scale: args.amplitude_scale,
        baseline_shift: args.baseline_shift,
        start: args.start.clone(),
        ..ReproductionSpec::default()
    };
    let out = model.reproduce(&spec)?;
    let mut csv = Vec::new();
    out.write_csv(&mut csv).context("formatting the CSV")?;
    write_file(&args.output, &csv)?;
    emit(&format!(
        "wrote {} samples ({:.3} s at period {:.3} s) to {}",
        out.t.len(),
        out.t.last().copied().unwrap_or(0.0),
        out.period,
        args.output.display()
    ))?;
    Ok(())
}
