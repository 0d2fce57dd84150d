//! The `cyclic` command: learn cyclic skills from demonstrations and
//! reproduce them.
//!
//! Every failure prints one line, `error: ...`, on stderr and exits with
//! code 2; success exits with 0.

mod analyze;
mod common;
mod demo;
mod evaluate;
mod learn;
mod plot;
mod report;
mod reproduce;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Learn robot skills with cyclic motions (painting, polishing, wiping)
/// from a few demonstrations, and reproduce them at any period, amplitude
/// and baseline.
#[derive(Debug, Parser)]
#[command(name = "cyclic", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Peaks, valleys, periods, amplitude, trend and phase of demonstrations.
    Analyze(analyze::Args),
    /// Learn a model from demonstrations (CSV: header `t,<name>,...`).
    Learn(learn::Args),
    /// Reproduce a learned model as CSV.
    Reproduce(reproduce::Args),
    /// Run the paper's experiments E1-E4 on demonstrations and print the metrics.
    Evaluate(evaluate::Args),
    /// Draw one figure (SVG, or PNG for `-o FILE.png`) of demonstrations and what is learned from them.
    Plot(plot::Args),
    /// Write one self-contained HTML report: data, figures, E1-E4, model, events.
    Report(report::Args),
    /// Learn the bundled painting set, reproduce it in the paper's setting and
    /// write the model, the reproduction, the figures and the report.
    Demo(demo::Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // `--help` and `--version` are not errors.
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            eprintln!("{}", clap_one_line(&e.to_string()));
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Analyze(args) => analyze::run(&args),
        Command::Learn(args) => learn::run(&args),
        Command::Reproduce(args) => reproduce::run(&args),
        Command::Evaluate(args) => evaluate::run(&args),
        Command::Plot(args) => plot::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Demo(args) => demo::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`cyclic analyze ... | head`) is the reader's choice, not a failure.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(2)
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The error and its causes on one line.
fn one_line(e: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in e.chain() {
        let text = cause.to_string().replace('\n', " ");
        if !parts.iter().any(|p| p.contains(&text)) {
            parts.push(text);
        }
    }
    parts.join(": ")
}

/// A usage error on one line: clap's message without its usage and help
/// hints (`error: invalid value 'x' for '--period <PERIOD>': ...`).
fn clap_one_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}
