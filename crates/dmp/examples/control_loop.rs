//! Embedding a `Runner` in a fixed-rate control loop.
//!
//! Learns the bundled painting set, then runs the switching scheme at
//! 500 Hz for 30 s of simulated time: the period is changed on the fly at
//! 10 s, the amplitude at 15 s, and the `y` coordinate is pushed 3 cm off
//! its path at 20 s. Each tick costs one allocation-free `step`; the loop
//! prints a line per second and the switching events at the end.
//!
//! ```sh
//! cargo run --release -p cyclic-dmp --example control_loop
//! ```

use std::time::{Duration, Instant};

use cyclic_dmp::{Learner, LearnerConfig, ReproductionSpec, Scheme};

mod common;

/// Control rate (Hz).
const RATE: f64 = 500.0;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let demos = common::painting()?;
    let model = Learner::new(LearnerConfig::default())?.fit(&demos)?;
    let y = model
        .names()
        .position(|n| n == "y")
        .ok_or("no coordinate y")?;

    let spec = ReproductionSpec {
        period: Some(3.773),
        scheme: Scheme::Switching,
        ..ReproductionSpec::default()
    };
    let mut runner = model.runner(&spec)?;
    let dt = 1.0 / RATE;
    let ticks = (30.0 * RATE) as usize;
    let mut worst = Duration::ZERO;
    println!("   t (s)   phase      x (m)      y (m)      z (m)");
    for tick in 1..=ticks {
        let t = tick as f64 * dt;
        // Commands from the operator arrive between ticks.
        if tick == (10.0 * RATE) as usize {
            runner.set_period(2.5)?;
            println!("-- period 3.773 s -> 2.5 s");
        }
        if tick == (15.0 * RATE) as usize {
            runner.set_amplitude_scale(0.6)?;
            println!("-- amplitude x 0.6");
        }
        if tick == (20.0 * RATE) as usize {
            runner.perturb(y, 0.03, 0.0)?;
            println!("-- y pushed by 3 cm");
        }
        let started = Instant::now();
        let sample = runner.step(dt)?;
        worst = worst.max(started.elapsed());
        // A real controller would send `sample.position` (and velocity,
        // acceleration as feed-forward) to the robot here, then sleep
        // until the next tick.
        if tick % RATE as usize == 0 {
            let p = sample.position;
            println!(
                "{t:8.2} {:7.3} {:10.4} {:10.4} {:10.4}",
                sample.phase, p[0], p[1], p[2]
            );
        }
    }
    println!("worst step: {:.1} us", worst.as_secs_f64() * 1e6);
    for e in runner.events() {
        println!(
            "event at {:.3} s: {} {:?} -> {:?} (acceleration {:.4} -> {:.4})",
            e.t,
            model.dofs()[e.dof].name,
            e.from,
            e.to,
            e.a_before,
            e.a_after
        );
    }
    Ok(())
}
