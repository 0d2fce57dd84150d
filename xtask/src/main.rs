//! Project tasks, run from anywhere in the workspace as `cargo xtask <task>`.
//!
//! Every task lives in its own module; this file only dispatches on the task
//! name. `cargo xtask --help` lists them.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};

mod fixtures;
mod fuzz;
mod goldens;
mod screenshot;

const HELP: &str = "\
Project tasks.

Usage: cargo xtask <task> [options]

Tasks:
  fixtures [--check]   write the synthetic fixtures under fixtures/synthetic/;
                       with --check, regenerate in memory and fail if any
                       committed file differs, is missing or is not generated
  regenerate-goldens [--check]
                       rewrite the golden snapshots of cyclic-dmp's `golden`
                       test and delete unreferenced ones; with --check, fail
                       on any difference or unreferenced snapshot
  fuzz [--seconds N] [--seed S]
                       feed mutated CSV text and model files to the decoders
                       for N seconds (default 30) and fail on any panic
  screenshot [--report FILE] [-o DIR]
                       render the demo's report (or FILE) with headless
                       Chromium and write DIR/report.png (not run by CI)
  help, --help, -h     print this help

Run `cargo xtask <task> --help` for a task's options.
";

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((task, rest)) = args.split_first() else {
        print!("{HELP}");
        return Ok(());
    };
    match task.as_str() {
        "fixtures" => fixtures::run(&workspace_root()?, rest),
        "regenerate-goldens" => goldens::run(&workspace_root()?, rest),
        "fuzz" => fuzz::run(&workspace_root()?, rest),
        "screenshot" => screenshot::run(&workspace_root()?, rest),
        "help" | "--help" | "-h" => {
            print!("{HELP}");
            Ok(())
        }
        other => bail!("unknown task `{other}`\n\n{HELP}"),
    }
}

/// The workspace root: the parent of this crate's manifest directory, so the
/// tasks work from any current directory.
fn workspace_root() -> Result<PathBuf> {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .context("xtask's manifest directory has no parent")
}
