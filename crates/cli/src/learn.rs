//! `cyclic learn`: demonstrations in, model file out.

use std::path::PathBuf;

use anyhow::{Result, bail};
use clap::ValueEnum;

use cyclic_dmp::phase::PhaseMethod;
use cyclic_dmp::regression::Mode;
use cyclic_dmp::{Learner, LearnerConfig, Model};

use crate::common::{emit, read_demos, split_list};

/// Phase estimator choices.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum PhaseArg {
    /// Instantaneous phase of the scaled phase plot (the paper's method).
    Instantaneous,
    /// One Fourier frequency per demonstration.
    Constant,
    /// Linear between peaks.
    Peaks,
}

/// Regression choices.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub(crate) enum RegressionArg {
    /// Batch least squares over all demonstrations (the paper's method).
    Batch,
    /// Locally weighted regression.
    Lwr,
    /// Recursive least squares (incremental).
    Rls,
}

/// Arguments of `cyclic learn`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    /// Demonstration CSV files (header `t,<name>,...`, t in seconds).
    #[arg(required = true)]
    demos: Vec<PathBuf>,
    /// Model file to write: `.msgpack` (MessagePack) or `.json`.
    #[arg(short, long)]
    output: PathBuf,
    /// Coordinates to learn, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    /// Phase reference coordinate (default: largest detrended cyclic amplitude).
    #[arg(long)]
    reference: Option<String>,
    /// Number of von Mises basis functions.
    #[arg(long, default_value_t = 50)]
    basis: usize,
    /// Damping gain alpha of eq. 2.
    #[arg(long, default_value_t = 10.0, allow_hyphen_values = true)]
    alpha: f64,
    /// Stiffness gain beta of eq. 2 (alpha / 4 is critical damping).
    #[arg(long, default_value_t = 2.5, allow_hyphen_values = true)]
    beta: f64,
    /// Phase estimator.
    #[arg(long, value_enum, default_value_t = PhaseArg::Instantaneous)]
    phase: PhaseArg,
    /// Regression mode.
    #[arg(long, value_enum, default_value_t = RegressionArg::Batch)]
    regression: RegressionArg,
}

pub(crate) fn run(args: &Args) -> Result<()> {
    let ext = args
        .output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if !matches!(ext.as_deref(), Some("msgpack" | "mpk" | "json")) {
        bail!(
            "{}: the model file must end in .msgpack or .json",
            args.output.display()
        );
    }
    let demos = read_demos(&args.demos, &split_list(&args.columns))?;
    let mut cfg = LearnerConfig {
        alpha: args.alpha,
        beta: args.beta,
        reference: args.reference.clone(),
        ..LearnerConfig::default()
    };
    cfg.basis.n_kernels = args.basis;
    cfg.phase.method = match args.phase {
        PhaseArg::Instantaneous => PhaseMethod::Instantaneous,
        PhaseArg::Constant => PhaseMethod::Constant,
        PhaseArg::Peaks => PhaseMethod::Peaks,
    };
    cfg.regression.mode = match args.regression {
        RegressionArg::Batch => Mode::Batch,
        RegressionArg::Lwr => Mode::Lwr,
        RegressionArg::Rls => Mode::Rls,
    };
    let model = Learner::new(cfg)?.fit(&demos)?;
    model.save(&args.output)?;
    print_summary(&model, &args.output)
}

fn print_summary(model: &Model, path: &std::path::Path) -> Result<()> {
    let p = model.period();
    let cycles: usize = model.demos().iter().map(|d| d.cycles).sum();
    emit(&format!(
        "learned from {} demos ({cycles} cycles), reference `{}`, period mean {:.3} s (range {:.3} .. {:.3} s)",
        model.demos().len(),
        model.reference(),
        p.mean,
        p.min,
        p.max
    ))?;
    for d in model.dofs() {
        emit(&format!(
            "  {:>10}: goal {:.4}, amplitude {:.4}, fit R^2 {:.5}, residual RMS {:.3e}, condition {:.2e}, {} samples",
            d.name,
            d.goal,
            d.amplitude,
            d.fit.r_squared,
            d.fit.residual_rms,
            d.fit.condition_estimate,
            d.fit.samples
        ))?;
    }
    // Numerical faults: a poor fit, a noisy phase, a wildly varying period.
    for w in model.warnings() {
        emit(&format!("  warning: {w}"))?;
    }
    emit(&format!("wrote {}", path.display()))
}
