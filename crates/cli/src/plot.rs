//! `cyclic plot KIND`: one figure as SVG.

use std::path::PathBuf;

use anyhow::{Result, bail};

use cyclic_report::figures::{self, FigureKind, FigureOptions};

use crate::common::{emit, split_list, write_file};
use crate::report::StudyArgs;

/// Arguments of `cyclic plot`.
#[derive(Debug, clap::Args)]
#[command(after_help = KINDS)]
pub(crate) struct Args {
    /// Figure kind (see below).
    kind: String,
    #[command(flatten)]
    study: StudyArgs,
    /// SVG file to write.
    #[arg(short, long)]
    output: PathBuf,
    /// Coordinate to draw (demos, reproduction, damped, forcing).
    #[arg(long)]
    coordinate: Option<String>,
    /// Two coordinates for `stroke`, horizontal then vertical: `x,y`.
    #[arg(long, value_delimiter = ',')]
    pair: Vec<String>,
}

const KINDS: &str = "\
Figure kinds:
  demos         Fig. 1a     demonstrations overlaid against time
  phase-plot    Fig. 1b     scaled phase plot of the reference coordinate
  phase-time    Fig. 1c-d   phase against time per demonstration
  aligned       Fig. 1e     reference coordinate against the phase
  basis         Fig. 1f     normalised von Mises kernels over one period
  reproduction  Figs. 4-10  position, velocity, acceleration with switches (demos dashed)
  damped        Figs. 2-3   the same with the damped system alone
  forcing       Figs. 3d-4d learned forcing term against the phase
  stroke        Fig. 8a     2-D stroke path of two coordinates (--pair x,y)";

pub(crate) fn run(args: &Args) -> Result<()> {
    let kind = FigureKind::parse(&args.kind)?;
    let ext = args
        .output
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    if ext.as_deref() != Some("svg") {
        bail!(
            "{}: figures are written as SVG; name the file .svg (a browser converts it to PNG)",
            args.output.display()
        );
    }
    let pair = split_list(&args.pair);
    let pair = match pair.as_slice() {
        [] => None,
        [a, b] => Some((a.clone(), b.clone())),
        _ => bail!("--pair takes two coordinates, got {}", pair.len()),
    };
    let study = args.study.study(false)?;
    let options = FigureOptions {
        coordinate: args.coordinate.clone(),
        pair,
    };
    let fig = figures::draw(&study, kind, &options)?;
    write_file(&args.output, fig.svg.as_bytes())?;
    emit(&format!("wrote {} ({})", args.output.display(), fig.title))
}
