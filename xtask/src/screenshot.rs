//! `cargo xtask screenshot`: the report as a real browser shows it.
//!
//! Renders an HTML report (by default the one `cyclic demo` writes) with
//! headless Chromium and saves a PNG screenshot. CI does not run it: it
//! needs Chromium, which the distribution packages (`apt-get install -y
//! chromium`).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result, bail};

const HELP: &str = "\
Render an HTML report with headless Chromium and save a PNG screenshot.

Usage: cargo xtask screenshot [--report FILE] [-o DIR] [--height PX]

Options:
  --report FILE   the HTML to render; default: run `cyclic demo -o DIR/demo`
                  and render its report.html
  -o DIR          where to write report.png (default target/screenshot)
  --height PX     window height in pixels (default 4000; width is 1280)

Chromium is taken from $CHROMIUM, else /usr/bin/chromium, else `chromium`,
`chromium-browser` or `google-chrome` on PATH.
";

/// Longest a browser run may take.
const TIMEOUT: Duration = Duration::from_secs(120);

/// Window width, pixels.
const WIDTH: u32 = 1280;

struct Args {
    report: Option<PathBuf>,
    out: Option<PathBuf>,
    height: u32,
}

fn parse_args(args: &[String]) -> Result<Option<Args>> {
    let mut parsed = Args {
        report: None,
        out: None,
        height: 4000,
    };
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        let mut value = || {
            it.next()
                .with_context(|| format!("{arg} needs a value"))
                .cloned()
        };
        match arg.as_str() {
            "--report" => parsed.report = Some(PathBuf::from(value()?)),
            "-o" | "--output" => parsed.out = Some(PathBuf::from(value()?)),
            "--height" => {
                let v = value()?;
                parsed.height = v
                    .parse()
                    .ok()
                    .filter(|h| (100..=50_000).contains(h))
                    .with_context(|| format!("--height {v}: expected pixels, 100 to 50000"))?;
            }
            "--help" | "-h" => return Ok(None),
            other => bail!("screenshot: unknown option `{other}`\n\n{HELP}"),
        }
    }
    Ok(Some(parsed))
}

/// The Chromium binary, or a message saying how to get one.
fn chromium() -> Result<PathBuf> {
    if let Some(path) = std::env::var_os("CHROMIUM") {
        let path = PathBuf::from(path);
        if path.is_file() {
            return Ok(path);
        }
        bail!("CHROMIUM={} is not a file", path.display());
    }
    let fixed = Path::new("/usr/bin/chromium");
    if fixed.is_file() {
        return Ok(fixed.to_path_buf());
    }
    let path = std::env::var_os("PATH").unwrap_or_default();
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser", "google-chrome"] {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Ok(candidate);
            }
        }
    }
    bail!(
        "chromium not found: install it (`apt-get install -y chromium`) or set CHROMIUM=/path/to/chromium"
    )
}

/// Runs `command`, killing it after [`TIMEOUT`]; fails on a non-zero exit.
fn run_with_timeout(mut command: Command, what: &str) -> Result<()> {
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .with_context(|| format!("starting {what}"))?;
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().context("waiting for the browser")? {
            if status.success() {
                return Ok(());
            }
            let mut err = String::new();
            if let Some(mut stderr) = child.stderr.take() {
                let _ = std::io::Read::read_to_string(&mut stderr, &mut err);
            }
            let last = err.lines().last().unwrap_or("").to_owned();
            bail!("{what} failed ({status}): {last}");
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            bail!("{what} took longer than {} s", TIMEOUT.as_secs());
        }
        std::thread::sleep(Duration::from_millis(100));
    }
}

pub(crate) fn run(root: &Path, args: &[String]) -> Result<()> {
    let Some(args) = parse_args(args)? else {
        print!("{HELP}");
        return Ok(());
    };
    let browser = chromium()?;
    let out = args
        .out
        .unwrap_or_else(|| root.join("target").join("screenshot"));
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let report = match args.report {
        Some(r) => r,
        None => {
            let demo = out.join("demo");
            let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
            let status = Command::new(cargo)
                .current_dir(root)
                .args([
                    "run",
                    "--release",
                    "-q",
                    "-p",
                    "cyclic-cli",
                    "--",
                    "demo",
                    "-o",
                ])
                .arg(&demo)
                .status()
                .context("running `cyclic demo`")?;
            if !status.success() {
                bail!("`cyclic demo` failed ({status})");
            }
            demo.join("report.html")
        }
    };
    let report = report
        .canonicalize()
        .with_context(|| format!("no report at {}", report.display()))?;
    let png = out.join("report.png");
    let _ = std::fs::remove_file(&png);
    let profile = std::env::temp_dir().join(format!("cyclic-screenshot-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&profile);
    let mut command = Command::new(&browser);
    command
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--screenshot={}", png.display()))
        .arg(format!("--window-size={WIDTH},{}", args.height))
        .arg(format!("file://{}", report.display()));
    let result = run_with_timeout(command, &format!("{}", browser.display()));
    let _ = std::fs::remove_dir_all(&profile);
    result?;
    let bytes = std::fs::read(&png)
        .with_context(|| format!("the browser wrote no screenshot at {}", png.display()))?;
    if !bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        bail!("{} is not a PNG", png.display());
    }
    println!(
        "wrote {} ({} KB, {WIDTH} x {} px) of {}",
        png.display(),
        bytes.len() / 1024,
        args.height,
        report.display()
    );
    Ok(())
}
