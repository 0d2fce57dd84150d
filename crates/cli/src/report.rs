//! `cyclic report`: demonstrations in, one self-contained HTML page out.

use std::path::PathBuf;

use anyhow::Result;

use cyclic_dmp::{LearnerConfig, ReproductionSpec, Scheme};
use cyclic_report::{Study, StudySpec, figures, report_html};

use crate::common::{emit, read_demos, split_list, write_file};

/// What the study of `plot` and `report` learns and reproduces.
#[derive(Debug, clap::Args)]
pub(crate) struct StudyArgs {
    /// Demonstration CSV files (header `t,<name>,...`, t in seconds).
    #[arg(required = true)]
    pub(crate) demos: Vec<PathBuf>,
    /// Coordinates to use, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    pub(crate) columns: Vec<String>,
    /// Phase reference coordinate (default: largest detrended cyclic amplitude).
    #[arg(long)]
    pub(crate) reference: Option<String>,
    /// Reproduction period in seconds (default: mean period of the demonstrations).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) period: Option<f64>,
    /// Reproduction duration in seconds (default: the longest demonstration).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) duration: Option<f64>,
    /// Reproduction time step in seconds (default: the demonstrations').
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) dt: Option<f64>,
    /// Reproduce with the damped system alone instead of the switching scheme.
    #[arg(long)]
    pub(crate) damped: bool,
    /// Unit of the positions, for axis labels.
    #[arg(long, default_value = "m")]
    pub(crate) unit: String,
}

impl StudyArgs {
    /// Reads the demonstrations and runs the study (`evaluate`: E1, E2, E4 too).
    pub(crate) fn study(&self, evaluate: bool) -> Result<Study> {
        let demos = read_demos(&self.demos, &split_list(&self.columns))?;
        let spec = StudySpec {
            learner: LearnerConfig {
                reference: self.reference.clone(),
                ..LearnerConfig::default()
            },
            reproduction: ReproductionSpec {
                period: self.period,
                duration: self.duration,
                dt: self.dt,
                scheme: if self.damped {
                    Scheme::Damped
                } else {
                    Scheme::Switching
                },
                ..ReproductionSpec::default()
            },
            evaluate,
            unit: self.unit.clone(),
        };
        Ok(Study::run(demos, &spec)?)
    }
}

/// Arguments of `cyclic report`.
#[derive(Debug, clap::Args)]
pub(crate) struct Args {
    #[command(flatten)]
    study: StudyArgs,
    /// HTML file to write.
    #[arg(short, long)]
    output: PathBuf,
}

pub(crate) fn run(args: &Args) -> Result<()> {
    let study = args.study.study(true)?;
    let figs = figures::all(&study)?;
    write_file(&args.output, report_html(&study, &figs).as_bytes())?;
    emit(&format!(
        "wrote {} ({} figures, {} events)",
        args.output.display(),
        figs.len(),
        study.reproduction.events.len()
    ))
}
