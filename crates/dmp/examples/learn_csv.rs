//! Learning from CSV files and reproducing at another period.
//!
//! ```sh
//! cargo run --release -p cyclic-dmp --example learn_csv -- DEMO.csv... [--period S]
//! ```
//!
//! Without files it uses the bundled painting set. It prints what was
//! learned, saves the model as `learned.msgpack` and writes the reproduction
//! (switching scheme) to `learned.csv`, both in the current directory.

use cyclic_dmp::signal::{CsvOptions, Trajectory};
use cyclic_dmp::{Learner, LearnerConfig, Model, ReproductionSpec, Scheme};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut files = Vec::new();
    let mut period = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--period" {
            period = Some(
                args.next()
                    .ok_or("--period needs a value")?
                    .parse::<f64>()?,
            );
        } else {
            files.push(a);
        }
    }
    if files.is_empty() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/painting");
        files = (1..=7).map(|k| format!("{dir}/demo_{k:02}.csv")).collect();
    }

    // Header `t,<name>,...`, t in seconds; every file the same coordinates.
    let demos = files
        .iter()
        .map(|f| Trajectory::from_csv_path(f, &CsvOptions::default()))
        .collect::<Result<Vec<_>, _>>()?;
    let model = Learner::new(LearnerConfig::default())?.fit(&demos)?;
    let p = model.period();
    println!(
        "{} demos, reference `{}`, period {:.3} s ({:.3} .. {:.3})",
        demos.len(),
        model.reference(),
        p.mean,
        p.min,
        p.max
    );
    for d in model.dofs() {
        println!(
            "  {}: goal {:.4}, amplitude {:.4}, fit R^2 {:.4}",
            d.name, d.goal, d.amplitude, d.fit.r_squared
        );
    }

    model.save("learned.msgpack")?;
    let model = Model::load("learned.msgpack")?; // what a robot-side program does
    let spec = ReproductionSpec {
        period,
        scheme: Scheme::Switching,
        ..ReproductionSpec::default()
    };
    let out = model.reproduce(&spec)?;
    let mut csv = Vec::new();
    out.write_csv(&mut csv)?;
    std::fs::write("learned.csv", csv)?;
    println!(
        "wrote learned.msgpack and learned.csv ({} samples at period {:.3} s, {} switches)",
        out.t.len(),
        out.period,
        out.events.len()
    );
    Ok(())
}
