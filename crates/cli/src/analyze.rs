//! `cyclic analyze`: what the preprocessing finds in each file.

use std::path::PathBuf;

use anyhow::Result;
use serde_json::{Value, json};

use cyclic_dmp::phase::PhaseConfig;
use cyclic_dmp::signal::{AnalysisConfig, Trajectory};
use cyclic_dmp::{SetAnalysis, analyze_set};

use crate::common::{emit, read_demos, split_list};

/// Arguments of `cyclic analyze`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Demonstration CSV files (header `t,<name>,...`, t in seconds).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Phase reference coordinate (default: largest detrended cyclic amplitude).
    #[arg(long)]
    reference: Option<String>,
    /// Coordinates to analyse, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    /// Print one JSON object per file (one per line) instead of a summary.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: &Args) -> Result<()> {
    let columns = split_list(&args.columns);
    for file in &args.files {
        let demos = read_demos(std::slice::from_ref(file), &columns)?;
        let set = analyze_set(
            &demos,
            &AnalysisConfig::default(),
            &PhaseConfig::default(),
            args.reference.as_deref(),
        )?;
        let report = report(&demos[0], &set);
        if args.json {
            emit(&serde_json::to_string(&report)?)?;
        } else {
            print_summary(&report)?;
        }
    }
    Ok(())
}

/// The JSON report of one file.
fn report(demo: &Trajectory, set: &SetAnalysis) -> Value {
    let analysed = &set.demos[0];
    let mut coordinates = serde_json::Map::new();
    for (name, a) in set.names.iter().zip(&analysed.coordinates) {
        let trend = a.peak_line().ok();
        coordinates.insert(
            name.clone(),
            json!({
                "peaks": a.peaks.iter().map(|e| e.t).collect::<Vec<_>>(),
                "valleys": a.valleys.iter().map(|e| e.t).collect::<Vec<_>>(),
                "periods": a.peak_periods(),
                "amplitude": finite_or_null(a.mean_amplitude()),
                "trend": {
                    "intercept": trend.map(|l| l.intercept),
                    "slope": trend.map(|l| l.slope),
                    "slope_per_cycle": trend.map(|l| l.slope_per_cycle),
                },
                "rough_period": a.rough_period,
                "smoothing_window": {"samples": a.smoothing.window_samples, "seconds": a.smoothing.window_seconds, "order": a.smoothing.order},
                "cyclic_stretches": a.stretches.iter().map(|s| [s.t_start, s.t_end]).collect::<Vec<_>>(),
            }),
        );
    }
    let d = &analysed.phase.diagnostics;
    let sampling = demo.sampling();
    json!({
        "file": demo.source(),
        "samples": demo.len(),
        "duration": demo.duration(),
        "sampling": {"median_dt": sampling.median_dt, "min_dt": sampling.min_dt, "max_dt": sampling.max_dt, "irregular_steps": sampling.irregular_steps},
        "reference": set.names[set.reference],
        "coordinates": coordinates,
        "phase": {
            "repairs": d.repairs,
            "circularity": d.circularity,
            "onset": analysed.t[d.onset.min(analysed.t.len() - 1)],
            "initial": set.mean_initial_phase,
            "valley_phase": set.valley_phase,
        },
    })
}

fn finite_or_null(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn print_summary(r: &Value) -> Result<()> {
    emit(&format!(
        "{}: {} samples, {:.3} s, reference `{}`",
        r["file"].as_str().unwrap_or("?"),
        r["samples"],
        r["duration"].as_f64().unwrap_or(f64::NAN),
        r["reference"].as_str().unwrap_or("?")
    ))?;
    if let Some(coords) = r["coordinates"].as_object() {
        for (name, c) in coords {
            let periods: Vec<f64> = c["periods"]
                .as_array()
                .map(|a| a.iter().filter_map(Value::as_f64).collect())
                .unwrap_or_default();
            let (lo, hi) = periods
                .iter()
                .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &p| {
                    (lo.min(p), hi.max(p))
                });
            let range = if periods.is_empty() {
                "no complete cycle".to_owned()
            } else {
                format!("period {lo:.3} .. {hi:.3} s")
            };
            emit(&format!(
                "  {name:>10}: {} peaks, {} valleys, {range}, amplitude {:.4}, trend slope {:+.4}/s, smoothing {} samples",
                c["peaks"].as_array().map_or(0, Vec::len),
                c["valleys"].as_array().map_or(0, Vec::len),
                c["amplitude"].as_f64().unwrap_or(f64::NAN),
                c["trend"]["slope"].as_f64().unwrap_or(f64::NAN),
                c["smoothing_window"]["samples"],
            ))?;
        }
    }
    emit(&format!(
        "  phase: {} repairs, circularity {:.3}",
        r["phase"]["repairs"],
        r["phase"]["circularity"].as_f64().unwrap_or(f64::NAN)
    ))
}
