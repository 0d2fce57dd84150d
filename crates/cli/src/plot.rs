//! `cyclic plot KIND`: one figure as SVG, or PNG on request.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

use cyclic_report::figures::{self, FigureKind, FigureOptions};
use cyclic_report::{DEFAULT_PNG_SCALE, svg_to_png};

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
    /// File to write: `.svg`, or `.png` for a PNG rasterised from the SVG.
    #[arg(short, long)]
    output: PathBuf,
    /// Image format; by default the output file's extension decides.
    #[arg(long, value_enum)]
    format: Option<Format>,
    /// PNG pixels per SVG pixel (2: a 900 px wide figure becomes 1800 px).
    #[arg(long, default_value_t = DEFAULT_PNG_SCALE)]
    scale: f32,
    /// Coordinate to draw (demos, reproduction, damped, forcing).
    #[arg(long)]
    coordinate: Option<String>,
    /// Two coordinates for `stroke`, horizontal then vertical: `x,y`.
    #[arg(long, value_delimiter = ',')]
    pair: Vec<String>,
}

/// What `cyclic plot` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Format {
    /// Scalable vector graphics, as the report inlines them.
    Svg,
    /// A raster image, rendered from the SVG with an embedded font.
    Png,
}

impl Format {
    /// The format named by `path`'s extension.
    fn of_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("svg") => Ok(Self::Svg),
            Some("png") => Ok(Self::Png),
            _ => bail!(
                "{}: figures are written as .svg or .png (or pass --format svg|png)",
                path.display()
            ),
        }
    }
}

/// `svg` in `format`: the text itself, or a PNG at `scale`.
pub(crate) fn encode(svg: &str, format: Format, scale: f32) -> Result<Vec<u8>> {
    Ok(match format {
        Format::Svg => svg.as_bytes().to_vec(),
        Format::Png => svg_to_png(svg, scale)?,
    })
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
    let format = match args.format {
        Some(f) => f,
        None => Format::of_path(&args.output)?,
    };
    if !(args.scale.is_finite() && args.scale > 0.0) {
        bail!("--scale must be a positive number, got {}", args.scale);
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
    write_file(&args.output, &encode(&fig.svg, format, args.scale)?)?;
    emit(&format!("wrote {} ({})", args.output.display(), fig.title))
}
