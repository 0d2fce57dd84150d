//! Learning cyclic skills from demonstrations with rhythmic dynamical
//! systems, after "Transferring Skills to Robots for Tasks with Cyclic
//! Motions via Dynamical Systems Approach".
//!
//! [`Learner`] turns demonstrations of different lengths into a [`Model`]
//! using the instantaneous phase of each sample; [`Model::reproduce`] gives
//! a batch [`Reproduction`] at any period, amplitude and baseline, and
//! [`Model::runner`] a real-time [`Runner`] whose `step` never allocates.
//! The pipeline crates are re-exported as modules.

pub use cyclic_basis as basis;
pub use cyclic_dynamics as dynamics;
pub use cyclic_phase as phase;
pub use cyclic_regression as regression;
pub use cyclic_signal as signal;
pub use cyclic_supervisor as supervisor;

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeDoctests;

mod changes;
mod config;
mod error;
pub mod evaluate;
mod learner;
pub mod metrics;
mod model;
mod prepare;
mod reproduce;
mod runner;
mod schedule;
mod switching;

pub use crate::{
    config::{BaselineMode, LearnerConfig},
    error::{Error, Result},
    learner::{Learner, MIN_SAMPLES_PER_CYCLE},
    model::{
        DemoSummary, DofModel, FORMAT_VERSION, MANY_REPAIRS_PER_SAMPLE, Model, PERIOD_SPREAD,
        POOR_FIT_R_SQUARED, PeriodStats, Warning, write_atomically,
    },
    prepare::{DemoAnalysis, SetAnalysis, analyze_set},
    reproduce::{
        MAX_SAMPLES, Reproduction, ReproductionSpec, Translation, max_stable_dt, system_label,
    },
    runner::{Runner, Sample, Scheme},
    switching::SwitchingLearnConfig,
};
