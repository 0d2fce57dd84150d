//! `cyclic evaluate`: the paper's experiments on the given demonstrations.

use std::path::PathBuf;

use anyhow::Result;

use cyclic_dmp::LearnerConfig;
use cyclic_dmp::evaluate::{Arm, evaluate};

use crate::common::{emit, read_demos, split_list};

/// Arguments of `cyclic evaluate`.
#[derive(Debug, clap::Args)]
#[command(after_help = METRICS)]
pub(crate) struct Args {
    /// Demonstration CSV files (header `t,<name>,...`, t in seconds).
    #[arg(required = true)]
    demos: Vec<PathBuf>,
    /// Coordinates to use, comma separated (default: all).
    #[arg(long, value_delimiter = ',')]
    columns: Vec<String>,
    /// Phase reference coordinate (default: largest detrended cyclic amplitude).
    #[arg(long)]
    reference: Option<String>,
    /// Print one JSON object `{"E1": {"instantaneous": {COORD: M}, ...}, ...}`
    /// with `M = {"rmse", "max_acc", "demo_max_acc"}`.
    #[arg(long)]
    json: bool,
}

const METRICS: &str = "\
Experiments (each one that applies to the demos):
  E1  instantaneous vs constant-frequency phase, damped system (paper Figs. 1-2)
  E2  switching (undamped start-up) vs damped only, first period (Figs. 3-5)
  E3  switching (undamped transition) vs damped only at baseline/amplitude changes (Figs. 6-7)
  E4  line through the peaks vs per-cycle median baseline, translating coordinates, damped
      system (Figs. 8-10); `line_switching`: the line with the switching scheme (Fig. 10)
Metrics, per coordinate:
  rmse          position error against the mean of the demonstrations, aligned sample by
                sample where at least half the demos are defined; E1/E4 align by a neutral
                phase (linear between the reference coordinate's peaks after motion onset),
                E2 by start time (demo time scaled by T / T_demo)
  max_acc       largest |acceleration| of the reproduction in the window (E2: first period;
                E3: half a period before to a period after each change; E1, E4: whole motion)
  demo_max_acc  the same over the demonstrations, leaving out the last half smoothing window
See docs/metrics.md.";

pub(crate) fn run(args: &Args) -> Result<()> {
    let demos = read_demos(&args.demos, &split_list(&args.columns))?;
    let cfg = LearnerConfig {
        reference: args.reference.clone(),
        ..LearnerConfig::default()
    };
    let e = evaluate(&demos, &cfg)?;
    if args.json {
        return emit(&serde_json::to_string(&e)?);
    }
    emit(&format!("reproduction period {:.3} s", e.period))?;
    let experiments = [
        ("E1", Some(&e.e1), ""),
        ("E2", Some(&e.e2), ""),
        (
            "E3",
            e.e3.as_ref(),
            "no baseline/amplitude change shared by every demonstration",
        ),
        ("E4", e.e4.as_ref(), "no coordinate translates"),
    ];
    for (id, arms, why) in experiments {
        let Some(arms) = arms else {
            emit(&format!("{id}: does not apply ({why})"))?;
            continue;
        };
        for (arm, metrics) in arms {
            print_arm(id, arm, metrics)?;
        }
    }
    Ok(())
}

fn print_arm(id: &str, arm: &str, metrics: &Arm) -> Result<()> {
    for (coord, m) in metrics {
        emit(&format!(
            "{id} {arm:>13} {coord:>10}: rmse {:.4e}  max_acc {:.4e}  demo_max_acc {:.4e}",
            m.rmse, m.max_acc, m.demo_max_acc
        ))?;
    }
    Ok(())
}
