//! `cargo xtask regenerate-goldens [--check]`: the golden snapshots of the
//! test binary `golden` of package `cyclic-dmp`.
//!
//! The goldens are insta snapshots written by `crates/dmp/tests/golden/main.rs`
//! into `crates/dmp/tests/golden/snapshots/`. This task runs that one test
//! binary in release mode with
//!
//! - `INSTA_UPDATE=always` (regenerate): every snapshot that differs is
//!   rewritten in place and the assertion passes; or `INSTA_UPDATE=no`
//!   (`--check`): nothing is written and every mismatch or missing snapshot
//!   fails the test;
//! - `INSTA_SNAPSHOT_REFERENCES_FILE=<temp file>`: insta appends the path of
//!   every file snapshot an assertion touched, one per line, whether it
//!   passed or not;
//! - `INSTA_WORKSPACE_ROOT=<workspace root>`, so those paths are absolute and
//!   independent of how insta would find the workspace;
//! - `INSTA_FORCE_PASS`, `INSTA_FORCE_UPDATE`, `INSTA_FORCE_UPDATE_SNAPSHOTS`
//!   and `INSTA_GLOB_FAIL_FAST` removed from the environment, since each would
//!   change the outcome (force-pass hides mismatches, the legacy force flags
//!   override `INSTA_UPDATE`, fail-fast stops a glob before it has referenced
//!   every file).
//!
//! A `.snap` file in the snapshots folder that no assertion referenced is
//! unreferenced (stale): regeneration deletes it, but only after a passing
//! run, since a failed run may not have reached every assertion; `--check`
//! fails on it.

use std::collections::{BTreeMap, BTreeSet};
use std::ffi::OsStr;
use std::fs;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context as _, Result, bail};

const HELP: &str = "\
Regenerate or check the golden snapshots (insta) of the `golden` test of
cyclic-dmp.

Usage: cargo xtask regenerate-goldens [--check]

Without options: run the golden test in release mode with INSTA_UPDATE=always,
rewriting every snapshot that differs, then delete every .snap file in the
snapshots folder that no assertion referenced.

Options:
  --check      run with INSTA_UPDATE=no; fail if any snapshot differs or is
               missing, or if any .snap file is unreferenced (CI)
  -h, --help   print this help
";

/// The golden test binary's source, relative to the workspace root.
const GOLDEN_MAIN: &str = "crates/dmp/tests/golden/main.rs";
/// The folder its snapshots live in, relative to the workspace root.
const SNAPSHOT_DIR: &str = "crates/dmp/tests/golden/snapshots";
/// The package that owns the golden test.
const PACKAGE: &str = "cyclic-dmp";
/// The name of the golden test target.
const TEST_TARGET: &str = "golden";
/// Environment variables that must not reach the test run (see module docs).
const REMOVED_ENV: [&str; 4] = [
    "INSTA_FORCE_PASS",
    "INSTA_FORCE_UPDATE",
    "INSTA_FORCE_UPDATE_SNAPSHOTS",
    "INSTA_GLOB_FAIL_FAST",
];

/// What the task does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Rewrite differing snapshots, delete unreferenced ones.
    Regenerate,
    /// Write nothing; fail on any difference or unreferenced file.
    Check,
}

impl Mode {
    /// The value of `INSTA_UPDATE` for this mode.
    fn insta_update(self) -> &'static str {
        match self {
            Mode::Regenerate => "always",
            Mode::Check => "no",
        }
    }
}

/// Runs the task with the arguments after `regenerate-goldens`.
pub(crate) fn run(root: &Path, args: &[String]) -> Result<()> {
    let Some(mode) = parse_args(args)? else {
        print!("{HELP}");
        return Ok(());
    };
    let main = root.join(GOLDEN_MAIN);
    if !main.is_file() {
        bail!(
            "the golden test binary does not exist: {} is missing \
             (package `{PACKAGE}`, test target `{TEST_TARGET}`)",
            main.display()
        );
    }
    let dir = root.join(SNAPSHOT_DIR);
    let before = read_snapshots(&dir)?;
    let refs_file = std::env::temp_dir().join(format!(
        "cyclic-xtask-golden-references-{}.txt",
        std::process::id()
    ));
    remove_if_present(&refs_file)?;
    let passed = run_golden_test(root, mode, &refs_file);
    let references = read_references(&refs_file, root);
    remove_if_present(&refs_file)?;
    let passed = passed?;
    let references = references?;
    let files = snapshot_files(&dir)?;
    let stale = unreferenced(&files, &references);
    match mode {
        Mode::Check => {
            if !passed {
                bail!(
                    "golden snapshots differ or are missing (see the test output above); \
                     run `cargo xtask regenerate-goldens` and review the diff"
                );
            }
            if !stale.is_empty() {
                bail!(
                    "{} unreferenced golden snapshot(s) in {}; run `cargo xtask \
                     regenerate-goldens` to delete them:\n  {}",
                    stale.len(),
                    dir.display(),
                    display_list(&stale)
                );
            }
            println!(
                "goldens: {} snapshot(s) up to date, none unreferenced",
                files.len()
            );
        }
        Mode::Regenerate => {
            if !passed {
                bail!(
                    "the golden test failed (see its output above); snapshots that \
                     were reached are rewritten, unreferenced ones are kept since \
                     not every assertion may have run"
                );
            }
            let after = read_snapshots(&dir)?;
            let (new, updated) = count_changes(&before, &after);
            remove_files(&stale)?;
            let referenced = files.len() - stale.len();
            println!(
                "goldens: {referenced} snapshot(s) referenced ({new} new, {updated} updated, \
                 {} unchanged), {} unreferenced removed, in {}",
                referenced - new - updated,
                stale.len(),
                dir.display()
            );
            for path in &stale {
                println!("  removed {}", path.display());
            }
        }
    }
    Ok(())
}

/// The mode, or `None` for help.
fn parse_args(args: &[String]) -> Result<Option<Mode>> {
    let mut mode = Mode::Regenerate;
    for arg in args {
        match arg.as_str() {
            "--check" => mode = Mode::Check,
            "-h" | "--help" => return Ok(None),
            other => bail!("unknown option `{other}` for `regenerate-goldens`\n\n{HELP}"),
        }
    }
    Ok(Some(mode))
}

/// Runs `cargo test --release -p cyclic-dmp --test golden` with the insta
/// environment of `mode`; `Ok(true)` if it passed.
fn run_golden_test(root: &Path, mode: Mode, refs_file: &Path) -> Result<bool> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root)
        .args(["test", "--release", "-p", PACKAGE, "--test", TEST_TARGET])
        .env("INSTA_UPDATE", mode.insta_update())
        .env("INSTA_SNAPSHOT_REFERENCES_FILE", refs_file)
        .env("INSTA_WORKSPACE_ROOT", root);
    for var in REMOVED_ENV {
        cmd.env_remove(var);
    }
    eprintln!(
        "running `cargo test --release -p {PACKAGE} --test {TEST_TARGET}` with INSTA_UPDATE={}",
        mode.insta_update()
    );
    let status = cmd
        .status()
        .with_context(|| format!("running cargo test for `{PACKAGE}`"))?;
    Ok(status.success())
}

/// The snapshot paths listed in insta's references file, each resolved
/// against `root` if relative and canonicalised where it exists. A missing
/// file means no assertion ran.
fn read_references(refs_file: &Path, root: &Path) -> Result<BTreeSet<PathBuf>> {
    let text = match fs::read_to_string(refs_file) {
        Ok(text) => text,
        Err(e) if e.kind() == ErrorKind::NotFound => String::new(),
        Err(e) => {
            return Err(e).with_context(|| format!("reading {}", refs_file.display()));
        }
    };
    Ok(text
        .lines()
        .map(str::trim)
        .filter(|line| !line.is_empty())
        .map(|line| normalize(&root.join(line)))
        .collect())
}

/// `path` canonicalised, or as given if it does not exist.
fn normalize(path: &Path) -> PathBuf {
    fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Every `.snap` file under `dir` (recursively), canonicalised and sorted;
/// empty if `dir` does not exist. Pending `.snap.new` files are not snapshots.
fn snapshot_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    if dir.is_dir() {
        collect_snapshots(&normalize(dir), &mut out)?;
    }
    out.sort();
    Ok(out)
}

fn collect_snapshots(dir: &Path, out: &mut Vec<PathBuf>) -> Result<()> {
    let entries = fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))?;
    for entry in entries {
        let path = entry
            .with_context(|| format!("listing {}", dir.display()))?
            .path();
        if path.is_dir() {
            collect_snapshots(&path, out)?;
        } else if path.extension() == Some(OsStr::new("snap")) {
            out.push(normalize(&path));
        }
    }
    Ok(())
}

/// The snapshot files under `dir` with their contents.
fn read_snapshots(dir: &Path) -> Result<BTreeMap<PathBuf, Vec<u8>>> {
    snapshot_files(dir)?
        .into_iter()
        .map(|path| {
            let bytes = fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
            Ok((path, bytes))
        })
        .collect()
}

/// The files of `files` not in `references`, in the order of `files`.
fn unreferenced(files: &[PathBuf], references: &BTreeSet<PathBuf>) -> Vec<PathBuf> {
    files
        .iter()
        .filter(|path| !references.contains(*path))
        .cloned()
        .collect()
}

/// `(new, updated)`: files in `after` absent from `before`, and files in both
/// whose contents differ.
fn count_changes(
    before: &BTreeMap<PathBuf, Vec<u8>>,
    after: &BTreeMap<PathBuf, Vec<u8>>,
) -> (usize, usize) {
    let mut new = 0;
    let mut updated = 0;
    for (path, bytes) in after {
        match before.get(path) {
            None => new += 1,
            Some(old) if old != bytes => updated += 1,
            Some(_) => {}
        }
    }
    (new, updated)
}

fn remove_files(paths: &[PathBuf]) -> Result<()> {
    for path in paths {
        fs::remove_file(path).with_context(|| format!("removing {}", path.display()))?;
    }
    Ok(())
}

fn remove_if_present(path: &Path) -> Result<()> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != ErrorKind::NotFound => {
            Err(e).with_context(|| format!("removing {}", path.display()))
        }
        _ => Ok(()),
    }
}

fn display_list(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join("\n  ")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh, empty folder under the system temp dir, unique per test.
    fn temp_root(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "cyclic-xtask-goldens-{name}-{}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A fresh temp root and its (not yet created) snapshots folder.
    fn temp_snapshots(name: &str) -> (PathBuf, PathBuf) {
        let root = temp_root(name);
        let dir = root.join(SNAPSHOT_DIR);
        (root, dir)
    }

    fn touch(path: &Path, text: &str) {
        fs::create_dir_all(path.parent().unwrap()).unwrap();
        fs::write(path, text).unwrap();
    }

    #[test]
    fn unreferenced_files_are_found_and_only_they_are_removed() {
        let (root, dir) = temp_snapshots("unreferenced");
        for name in ["golden__a.snap", "golden__b.snap", "nested/golden__c.snap"] {
            touch(&dir.join(name), "---\nsource: x\n---\n1\n");
        }
        touch(&dir.join("golden__d.snap.new"), "pending");
        touch(&dir.join("notes.txt"), "not a snapshot");
        // insta writes absolute paths; a relative line resolves against the
        // root, a path elsewhere and a blank line are ignored.
        let refs = root.join("refs.txt");
        let abs_a = dir.join("golden__a.snap");
        touch(
            &refs,
            &format!(
                "{}\n{SNAPSHOT_DIR}/nested/golden__c.snap\n\n{}\n",
                abs_a.display(),
                root.join("elsewhere/x.snap").display()
            ),
        );
        let references = read_references(&refs, &root).unwrap();
        assert_eq!(references.len(), 3);
        let files = snapshot_files(&dir).unwrap();
        assert_eq!(files.len(), 3, "only .snap files count: {files:?}");
        let stale = unreferenced(&files, &references);
        assert_eq!(stale, vec![normalize(&dir.join("golden__b.snap"))]);

        remove_files(&stale).unwrap();
        let left = snapshot_files(&dir).unwrap();
        assert_eq!(
            left,
            vec![
                normalize(&dir.join("golden__a.snap")),
                normalize(&dir.join("nested/golden__c.snap")),
            ]
        );
        assert!(dir.join("golden__d.snap.new").is_file());
        assert!(dir.join("notes.txt").is_file());
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_path_through_dot_dot_matches_its_file() {
        let (root, dir) = temp_snapshots("dotdot");
        touch(&dir.join("golden__a.snap"), "a");
        let refs = root.join("refs.txt");
        touch(
            &refs,
            &format!("{}\n", dir.join("../snapshots/golden__a.snap").display()),
        );
        let references = read_references(&refs, &root).unwrap();
        let files = snapshot_files(&dir).unwrap();
        assert!(unreferenced(&files, &references).is_empty());
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn without_references_every_snapshot_is_unreferenced() {
        let (root, dir) = temp_snapshots("norefs");
        touch(&dir.join("golden__a.snap"), "a");
        touch(&dir.join("golden__b.snap"), "b");
        let references = read_references(&root.join("absent.txt"), &root).unwrap();
        assert!(references.is_empty());
        let files = snapshot_files(&dir).unwrap();
        assert_eq!(unreferenced(&files, &references), files);
        assert!(
            snapshot_files(&root.join("no-such-dir"))
                .unwrap()
                .is_empty()
        );
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn changes_are_counted_by_content() {
        let map = |entries: &[(&str, &str)]| -> BTreeMap<PathBuf, Vec<u8>> {
            entries
                .iter()
                .map(|(p, t)| (PathBuf::from(p), t.as_bytes().to_vec()))
                .collect()
        };
        let before = map(&[("a", "1"), ("b", "2"), ("c", "3")]);
        let after = map(&[("a", "1"), ("b", "20"), ("d", "4"), ("e", "5")]);
        assert_eq!(count_changes(&before, &after), (2, 1));
    }

    #[test]
    fn options_are_parsed() {
        let args = |a: &[&str]| a.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        assert_eq!(parse_args(&[]).unwrap(), Some(Mode::Regenerate));
        assert_eq!(parse_args(&args(&["--check"])).unwrap(), Some(Mode::Check));
        assert_eq!(parse_args(&args(&["--help"])).unwrap(), None);
        let err = parse_args(&args(&["--bless"])).unwrap_err().to_string();
        assert!(err.contains("--bless"), "{err}");
        assert_eq!(Mode::Regenerate.insta_update(), "always");
        assert_eq!(Mode::Check.insta_update(), "no");
    }

    #[test]
    fn a_missing_golden_binary_is_named() {
        let root = temp_root("missing");
        for args in [vec![], vec!["--check".to_owned()]] {
            let err = run(&root, &args).unwrap_err().to_string();
            assert!(err.contains(GOLDEN_MAIN), "{err}");
        }
        fs::remove_dir_all(&root).unwrap();
    }
}
