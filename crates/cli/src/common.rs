//! Pieces shared by the subcommands: reading demonstrations, writing files.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use cyclic_dmp::signal::{CsvOptions, Trajectory, check_same_coordinates};
use rayon::prelude::*;

/// Reads every demonstration, keeping `columns` (all when empty).
pub(crate) fn read_demos(files: &[PathBuf], columns: &[String]) -> Result<Vec<Trajectory>> {
    let options = CsvOptions {
        columns: (!columns.is_empty()).then(|| columns.to_vec()),
        ..CsvOptions::default()
    };
    // Files are read side by side; the first failing file in argument order
    // is the one reported, whatever the thread count.
    let demos: Vec<Trajectory> = files
        .par_iter()
        .map(|f| Trajectory::from_csv_path(f, &options))
        .collect::<Vec<_>>()
        .into_iter()
        .collect::<Result<_, _>>()?;
    check_same_coordinates(&demos)?;
    Ok(demos)
}

/// Writes `bytes` to `path` through a temporary file and a rename, so an
/// interrupted run never leaves a half-written file under the final name.
pub(crate) fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    cyclic_dmp::write_atomically(path, bytes).with_context(|| format!("writing {}", path.display()))
}

/// Splits `a,b,c` lists given once or several times.
pub(crate) fn split_list(items: &[String]) -> Vec<String> {
    items
        .iter()
        .flat_map(|s| s.split(','))
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(str::to_owned)
        .collect()
}

/// Prints one line on stdout, returning write errors (a closed pipe) instead
/// of panicking as `println!` does.
pub(crate) fn emit(line: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}")?;
    Ok(())
}
