//! The paper's experiments E1-E4 (DESIGN.md, "The paper's experiments") on
//! a set of demonstrations, with the shared metrics of [`crate::metrics`].
//!
//! | id | compares | alignment of `rmse` | window of `max_acc` |
//! |---|---|---|---|
//! | E1 | instantaneous vs constant-frequency phase (damped scheme) | neutral phase | whole motion |
//! | E2 | switching vs damped-only (instantaneous phase) | start time | first period |
//! | E3 | switching vs damped-only at baseline/amplitude changes | neutral phase | half-cycles around the change |
//! | E4 | line through the peaks vs per-cycle median (translating coordinates; damped scheme, plus the line with the switching scheme as `line_switching`) | neutral phase | whole motion |
//!
//! E3 runs only when every demonstration shows the same baseline/amplitude
//! changes; E4 only when some coordinate translates.

use std::collections::BTreeMap;

use serde::Serialize;

use cyclic_phase::PhaseMethod;
use cyclic_signal::Trajectory;

use crate::config::{BaselineMode, LearnerConfig};
use crate::error::Result;
use crate::learner::Learner;
use crate::metrics::{Aligned, Metrics, max_abs_in, rmse_neutral_phase, rmse_start_aligned};
use crate::model::Model;
use crate::prepare::SetAnalysis;
use crate::reproduce::{Reproduction, ReproductionSpec};
use crate::runner::Scheme;

/// Metrics per coordinate name, for one arm of an experiment.
pub type Arm = BTreeMap<String, Metrics>;

/// The experiments that apply to a demonstration set.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// E1: `instantaneous` and `constant` arms.
    #[serde(rename = "E1")]
    pub e1: BTreeMap<&'static str, Arm>,
    /// E2: `switching` and `damped` arms.
    #[serde(rename = "E2")]
    pub e2: BTreeMap<&'static str, Arm>,
    /// E3: `switching` and `damped` arms, coordinates with baseline/amplitude
    /// changes only (absent when there are none).
    #[serde(rename = "E3", skip_serializing_if = "Option::is_none")]
    pub e3: Option<BTreeMap<&'static str, Arm>>,
    /// E4: `line` and `median` arms (damped scheme, so that only the goal
    /// differs) and `line_switching` (the line with the switching scheme,
    /// without the damped start's transient), translating coordinates only
    /// (absent when none translates).
    #[serde(rename = "E4", skip_serializing_if = "Option::is_none")]
    pub e4: Option<BTreeMap<&'static str, Arm>>,
    /// Reproduction period used by every arm (s): the demonstrations' mean.
    pub period: f64,
}

/// Runs E1, E2 and (where a coordinate translates) E4 with `base` settings.
pub fn evaluate(demos: &[Trajectory], base: &LearnerConfig) -> Result<Evaluation> {
    let learner = Learner::new(base.clone())?;
    let set = learner.analyze(demos)?;
    let model = learner.fit_analyzed(&set)?;
    let period = model.period().mean;

    let damped = ReproductionSpec {
        scheme: Scheme::Damped,
        ..Default::default()
    };
    let switching = ReproductionSpec {
        scheme: Scheme::Switching,
        ..Default::default()
    };

    let mut e1 = BTreeMap::new();
    e1.insert(
        "instantaneous",
        neutral_arm(&set, &model, &model.reproduce(&damped)?, None)?,
    );
    let constant = with(base, |c| c.phase.method = PhaseMethod::Constant);
    let (cset, cmodel) = fit(demos, &constant)?;
    e1.insert(
        "constant",
        neutral_arm(&cset, &cmodel, &cmodel.reproduce(&damped)?, None)?,
    );

    let mut e2 = BTreeMap::new();
    e2.insert(
        "switching",
        start_arm(&set, &model, &model.reproduce(&switching)?),
    );
    e2.insert(
        "damped",
        start_arm(&set, &model, &model.reproduce(&damped)?),
    );

    let changing: Vec<usize> = (0..set.names.len())
        .filter(|&d| {
            !model.dofs()[d].changes.is_empty()
                && !crate::changes::consistent_changes(&set, d).is_empty()
        })
        .collect();
    let e3 = if changing.is_empty() {
        None
    } else {
        let mut e3 = BTreeMap::new();
        e3.insert(
            "switching",
            change_arm(&set, &model, &model.reproduce(&switching)?, &changing)?,
        );
        e3.insert(
            "damped",
            change_arm(&set, &model, &model.reproduce(&damped)?, &changing)?,
        );
        Some(e3)
    };

    let line = with(base, |c| c.baseline = BaselineMode::Line);
    let median = with(base, |c| c.baseline = BaselineMode::CycleMedian);
    let translating: Vec<usize> = model
        .dofs()
        .iter()
        .enumerate()
        .filter(|(_, d)| d.goal_per_cycle != 0.0 && !d.goal_steps)
        .map(|(i, _)| i)
        .collect();
    let e4 = if translating.is_empty() {
        None
    } else {
        let mut e4 = BTreeMap::new();
        let (lset, lmodel) = fit(demos, &line)?;
        e4.insert(
            "line",
            neutral_arm(
                &lset,
                &lmodel,
                &lmodel.reproduce(&damped)?,
                Some(&translating),
            )?,
        );
        e4.insert(
            "line_switching",
            neutral_arm(
                &lset,
                &lmodel,
                &lmodel.reproduce(&switching)?,
                Some(&translating),
            )?,
        );
        let (mset, mmodel) = fit(demos, &median)?;
        e4.insert(
            "median",
            neutral_arm(
                &mset,
                &mmodel,
                &mmodel.reproduce(&damped)?,
                Some(&translating),
            )?,
        );
        Some(e4)
    };
    Ok(Evaluation {
        e1,
        e2,
        e3,
        e4,
        period,
    })
}

fn with(base: &LearnerConfig, change: impl FnOnce(&mut LearnerConfig)) -> LearnerConfig {
    let mut c = base.clone();
    change(&mut c);
    c
}

fn fit(demos: &[Trajectory], cfg: &LearnerConfig) -> Result<(SetAnalysis, Model)> {
    let learner = Learner::new(cfg.clone())?;
    let set = learner.analyze(demos)?;
    let model = learner.fit_analyzed(&set)?;
    Ok((set, model))
}

/// Largest |acceleration| of coordinate `d` over the demonstrations, each
/// from `t0 + from(m)` to `t0 + to(m)` and never within the last half
/// smoothing window of its recording (the smoother's end effect).
fn demo_max_acc(set: &SetAnalysis, d: usize, window: impl Fn(usize) -> (f64, f64)) -> f64 {
    set.demos
        .iter()
        .enumerate()
        .map(|(m, demo)| {
            let a = &demo.coordinates[d];
            let end = crate::prepare::trusted_range(a).1.min(a.t.len()) - 1;
            let (lo, hi) = window(m);
            let t0 = a.t[0];
            max_abs_in(&a.t[..=end], &a.acceleration[..=end], t0 + lo, t0 + hi)
        })
        .fold(0.0, f64::max)
}

/// The reference coordinate's peaks after motion onset of a reproduction.
fn reproduction_peaks(model: &Model, out: &Reproduction) -> Result<Vec<f64>> {
    let r = model
        .dofs()
        .iter()
        .position(|d| d.name == model.reference())
        .unwrap_or(0);
    let repro = Trajectory::from_slices(
        "reproduction",
        &out.t,
        &[(model.reference(), &out.position[r])],
    )?;
    let learner = Learner::new(model.config().clone())?;
    // A reproduction without cycles of its own (a failed arm) has no
    // neutral phase: its rmse is NaN rather than an error for the whole run.
    Ok(learner
        .analyze(&[repro])
        .map(|set| set.moving_peaks(0).iter().map(|e| e.t).collect())
        .unwrap_or_default())
}

/// Coordinate `d` of every demonstration, with `peaks[m]` (none when
/// `peaks` is shorter) as demonstration `m`'s neutral-phase anchors.
fn demo_curves<'a>(set: &'a SetAnalysis, d: usize, peaks: &'a [Vec<f64>]) -> Vec<Aligned<'a>> {
    set.demos
        .iter()
        .enumerate()
        .map(|(m, demo)| Aligned {
            t: &demo.t,
            y: &demo.coordinates[d].position,
            peaks: peaks.get(m).map_or(&[], Vec::as_slice),
        })
        .collect()
}

/// Neutral-phase rmse and whole-motion accelerations of the reproduction
/// `out` of `model` (learned from `set`), for the coordinates `only` (all
/// when `None`): the E1 and E4 arms.
///
/// # Errors
/// [`crate::Error`] if the reproduction's reference coordinate cannot be
/// put into a trajectory, or `model`'s config is invalid.
pub fn neutral_arm(
    set: &SetAnalysis,
    model: &Model,
    out: &Reproduction,
    only: Option<&[usize]>,
) -> Result<Arm> {
    let repro_peaks = reproduction_peaks(model, out)?;
    let demo_peaks: Vec<Vec<f64>> = (0..set.demos.len())
        .map(|m| set.moving_peaks(m).iter().map(|e| e.t).collect())
        .collect();
    let mut arm = Arm::new();
    for (d, name) in set.names.iter().enumerate() {
        if only.is_some_and(|o| !o.contains(&d)) {
            continue;
        }
        let aligned = demo_curves(set, d, &demo_peaks);
        let rmse = rmse_neutral_phase(
            Aligned {
                t: &out.t,
                y: &out.position[d],
                peaks: &repro_peaks,
            },
            &aligned,
        );
        let max_acc = max_abs_in(
            &out.t,
            &out.acceleration[d],
            f64::NEG_INFINITY,
            f64::INFINITY,
        );
        let demo = demo_max_acc(set, d, |_| (f64::NEG_INFINITY, f64::INFINITY));
        arm.insert(
            name.clone(),
            Metrics {
                rmse,
                max_acc,
                demo_max_acc: demo,
            },
        );
    }
    Ok(arm)
}

/// Start-aligned rmse and accelerations over the first period.
fn start_arm(set: &SetAnalysis, model: &Model, out: &Reproduction) -> Arm {
    let period = out.period;
    let demo_periods = &model.period().per_demo;
    let mut arm = Arm::new();
    for (d, name) in set.names.iter().enumerate() {
        let aligned = demo_curves(set, d, &[]);
        let rmse = rmse_start_aligned(
            Aligned {
                t: &out.t,
                y: &out.position[d],
                peaks: &[],
            },
            period,
            &aligned,
            demo_periods,
            period,
        );
        let max_acc = max_abs_in(&out.t, &out.acceleration[d], 0.0, period);
        let demo = demo_max_acc(set, d, |m| (0.0, demo_periods[m]));
        arm.insert(
            name.clone(),
            Metrics {
                rmse,
                max_acc,
                demo_max_acc: demo,
            },
        );
    }
    arm
}

/// Neutral-phase rmse, and accelerations in the half-cycles around each
/// change: from half a period before it to a period after it, in the
/// reproduction (change at its learned phase) and in each demonstration.
fn change_arm(set: &SetAnalysis, model: &Model, out: &Reproduction, only: &[usize]) -> Result<Arm> {
    let mut arm = neutral_arm(set, model, out, Some(only))?;
    let period = out.period;
    for &d in only {
        let changes = crate::changes::consistent_changes(set, d);
        let mut max_acc: f64 = 0.0;
        for c in &model.dofs()[d].changes {
            let t = (c.at_phase - model.initial_phase()) * period / std::f64::consts::TAU;
            max_acc = max_acc.max(max_abs_in(
                &out.t,
                &out.acceleration[d],
                t - 0.5 * period,
                t + period,
            ));
        }
        let mut demo: f64 = 0.0;
        for change in &changes {
            demo = demo.max(demo_max_acc(set, d, |m| {
                let a = &set.demos[m].coordinates[d];
                let tc = a.t[change[m].index] - a.t[0];
                let tm = model.period().per_demo[m];
                (tc - 0.5 * tm, tc + tm)
            }));
        }
        if let Some(metrics) = arm.get_mut(&set.names[d]) {
            metrics.max_acc = max_acc;
            metrics.demo_max_acc = demo;
        }
    }
    Ok(arm)
}
