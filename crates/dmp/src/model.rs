//! The learned model: per-DOF weights, goals, amplitudes and period
//! statistics, with the configuration it was learned with. Saved as
//! MessagePack (`rmp_serde::to_vec_named`) or JSON.

use std::path::Path;

use serde::{Deserialize, Serialize};

use cyclic_phase::PhaseMap;
use cyclic_regression::FitDiagnostics;
use cyclic_supervisor::Plan;

use crate::config::LearnerConfig;
use crate::error::{Error, Result};

/// The model file format this library writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// Period statistics of the demonstrations (reference coordinate, s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodStats {
    /// Mean over demonstrations of each one's mean peak-to-peak period:
    /// the default reproduction period.
    pub mean: f64,
    /// Shortest peak-to-peak period seen.
    pub min: f64,
    /// Longest peak-to-peak period seen.
    pub max: f64,
    /// Mean peak-to-peak period of each demonstration.
    pub per_demo: Vec<f64>,
}

/// What the model learned for one coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DofModel {
    /// Coordinate name.
    pub name: String,
    /// Forcing-term weights `w_i`, one per kernel (eq. 4, per unit amplitude).
    pub weights: Vec<f64>,
    /// Goal `g` at phase 0: the baseline, mean over demonstrations (demo
    /// units). The goal moves as `goal + goal_per_cycle * phi / (2 pi)`.
    pub goal: f64,
    /// Advance of the goal per cycle (demo units; 0 for a constant goal).
    pub goal_per_cycle: f64,
    /// The goal steps once per cycle (the per-cycle median baseline) instead
    /// of moving continuously.
    pub goal_steps: bool,
    /// Baseline/amplitude changes of the demonstrations, in phase order: the
    /// damped system's goal and amplitude jump there (the damped-only
    /// reproduction of the paper's Fig. 6).
    pub changes: Vec<GoalChange>,
    /// Amplitude `A`: half peak-to-valley, mean over demonstrations.
    pub amplitude: f64,
    /// Mean initial position of the demonstrations.
    pub initial_position: f64,
    /// Mean initial velocity of the demonstrations (units/s).
    pub initial_velocity: f64,
    /// How well the weights fit the targets.
    pub fit: FitDiagnostics,
}

/// A baseline/amplitude change of a coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalChange {
    /// Unwrapped canonical phase of the change (rad).
    pub at_phase: f64,
    /// Goal (baseline) after the change.
    pub goal: f64,
    /// Amplitude after the change.
    pub amplitude: f64,
}

/// A summary of one demonstration the model was learned from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemoSummary {
    /// Source label (file name).
    pub source: String,
    /// Samples.
    pub samples: usize,
    /// Duration (s).
    pub duration: f64,
    /// Complete reference cycles (peak to peak).
    pub cycles: usize,
    /// Backward phase steps repaired.
    pub repairs: usize,
    /// Circularity of the scaled phase plot, in `[0, 1]`.
    pub circularity: f64,
    /// Shortest peak-to-peak period of the reference after motion onset (s;
    /// 0 in files written before it was recorded).
    #[serde(default)]
    pub min_period: f64,
    /// Longest peak-to-peak period of the reference after motion onset (s;
    /// 0 in files written before it was recorded).
    #[serde(default)]
    pub max_period: f64,
}

/// Fit quality below which [`Model::warnings`] reports a coordinate: the
/// coefficient of determination `R^2` of its forcing-term regression.
pub const POOR_FIT_R_SQUARED: f64 = 0.9;
/// Phase repairs per sample above which [`Model::warnings`] reports a
/// demonstration (1 %: the phase plot of its reference is noisy).
pub const MANY_REPAIRS_PER_SAMPLE: f64 = 0.01;
/// Ratio of a demonstration's longest to shortest period above which
/// [`Model::warnings`] reports it (the period varies wildly).
pub const PERIOD_SPREAD: f64 = 1.5;

/// A numerical fault found while learning: the model is usable, but part
/// of it may be poor. [`Model::warnings`] lists them; the `cyclic` command
/// prints them in its `learn` summary.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// A coordinate's forcing term fits its targets poorly.
    PoorFit {
        /// Coordinate name.
        dof: String,
        /// Its `R^2` (below [`POOR_FIT_R_SQUARED`]).
        r_squared: f64,
    },
    /// The phase of a demonstration needed many repairs.
    ManyRepairs {
        /// 0-based demonstration index.
        demo: usize,
        /// Its source label.
        source: String,
        /// Backward phase steps repaired.
        repairs: usize,
        /// Samples of the demonstration.
        samples: usize,
    },
    /// A demonstration's period varies by more than [`PERIOD_SPREAD`].
    PeriodSpread {
        /// 0-based demonstration index.
        demo: usize,
        /// Its source label.
        source: String,
        /// Shortest peak-to-peak period (s).
        min: f64,
        /// Longest peak-to-peak period (s).
        max: f64,
    },
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::PoorFit { dof, r_squared } => write!(
                f,
                "`{dof}`: poor fit, R^2 {r_squared:.3} (below {POOR_FIT_R_SQUARED})"
            ),
            Self::ManyRepairs {
                demo,
                source,
                repairs,
                samples,
            } => write!(
                f,
                "demo {demo} ({source}): {repairs} phase repairs in {samples} samples (noisy phase)"
            ),
            Self::PeriodSpread {
                demo,
                source,
                min,
                max,
            } => write!(
                f,
                "demo {demo} ({source}): period varies from {min:.3} to {max:.3} s (ratio {:.2}, over {PERIOD_SPREAD})",
                max / min
            ),
        }
    }
}

/// The serialized form; [`Model`] is this, validated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelData {
    format_version: u32,
    config: LearnerConfig,
    reference: String,
    period: PeriodStats,
    dt: f64,
    longest_duration: f64,
    initial_phase: f64,
    valley_phase: f64,
    phase_map: PhaseMap,
    dofs: Vec<DofModel>,
    plan: Plan,
    demos: Vec<DemoSummary>,
}

/// A learned cyclic skill. Build one with [`crate::Learner::fit`]; reproduce
/// it with [`Model::reproduce`] or step it with [`Model::runner`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "ModelData", into = "ModelData")]
pub struct Model {
    data: ModelData,
}

/// The parts [`crate::Learner`] assembles a model from.
pub(crate) struct ModelParts {
    pub(crate) config: LearnerConfig,
    pub(crate) reference: String,
    pub(crate) period: PeriodStats,
    pub(crate) dt: f64,
    pub(crate) longest_duration: f64,
    pub(crate) initial_phase: f64,
    pub(crate) valley_phase: f64,
    pub(crate) phase_map: PhaseMap,
    pub(crate) dofs: Vec<DofModel>,
    pub(crate) plan: Plan,
    pub(crate) demos: Vec<DemoSummary>,
}

impl Model {
    pub(crate) fn from_parts(p: ModelParts) -> Result<Self> {
        Self::try_from(ModelData {
            format_version: FORMAT_VERSION,
            config: p.config,
            reference: p.reference,
            period: p.period,
            dt: p.dt,
            longest_duration: p.longest_duration,
            initial_phase: p.initial_phase,
            valley_phase: p.valley_phase,
            phase_map: p.phase_map,
            dofs: p.dofs,
            plan: p.plan,
            demos: p.demos,
        })
    }

    /// The configuration the model was learned with.
    pub fn config(&self) -> &LearnerConfig {
        &self.data.config
    }
    /// Coordinate models, in column order.
    pub fn dofs(&self) -> &[DofModel] {
        &self.data.dofs
    }
    /// Coordinate names, in column order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.data.dofs.iter().map(|d| d.name.as_str())
    }
    /// Name of the phase reference coordinate.
    pub fn reference(&self) -> &str {
        &self.data.reference
    }
    /// Period statistics of the demonstrations.
    pub fn period(&self) -> &PeriodStats {
        &self.data.period
    }
    /// Median sampling step of the demonstrations (s).
    pub fn dt(&self) -> f64 {
        self.data.dt
    }
    /// Duration of the longest demonstration (s).
    pub fn longest_duration(&self) -> f64 {
        self.data.longest_duration
    }
    /// Mean initial phase of the demonstrations (rad).
    pub fn initial_phase(&self) -> f64 {
        self.data.initial_phase
    }
    /// Phase of the reference coordinate's valleys (rad).
    pub fn valley_phase(&self) -> f64 {
        self.data.valley_phase
    }
    /// Protophase-to-phase map of the demonstrations.
    pub fn phase_map(&self) -> &PhaseMap {
        &self.data.phase_map
    }
    /// The switching scheme: start-up and damped systems of every DOF.
    pub fn plan(&self) -> &Plan {
        &self.data.plan
    }
    /// Summaries of the demonstrations.
    pub fn demos(&self) -> &[DemoSummary] {
        &self.data.demos
    }
    /// The file format version.
    pub fn format_version(&self) -> u32 {
        self.data.format_version
    }

    /// Numerical faults of the fit, in order: coordinates whose `R^2` is
    /// below [`POOR_FIT_R_SQUARED`], demonstrations whose phase needed more
    /// than [`MANY_REPAIRS_PER_SAMPLE`] repairs per sample, and
    /// demonstrations whose longest period exceeds [`PERIOD_SPREAD`] times
    /// their shortest. Empty for a clean fit.
    pub fn warnings(&self) -> Vec<Warning> {
        let fits = self
            .data
            .dofs
            .iter()
            .filter(|d| d.fit.r_squared < POOR_FIT_R_SQUARED)
            .map(|d| Warning::PoorFit {
                dof: d.name.clone(),
                r_squared: d.fit.r_squared,
            });
        let demos = || self.data.demos.iter().enumerate();
        let repairs = demos()
            .filter(|(_, d)| d.repairs as f64 > MANY_REPAIRS_PER_SAMPLE * d.samples as f64)
            .map(|(m, d)| Warning::ManyRepairs {
                demo: m,
                source: d.source.clone(),
                repairs: d.repairs,
                samples: d.samples,
            });
        let spread = demos()
            .filter(|(_, d)| d.min_period > 0.0 && d.max_period > PERIOD_SPREAD * d.min_period)
            .map(|(m, d)| Warning::PeriodSpread {
                demo: m,
                source: d.source.clone(),
                min: d.min_period,
                max: d.max_period,
            });
        fits.chain(repairs).chain(spread).collect()
    }

    /// MessagePack bytes (named fields).
    pub fn to_msgpack(&self) -> Result<Vec<u8>> {
        rmp_serde::to_vec_named(self).map_err(|e| Error::Decode {
            source_name: "model".into(),
            message: e.to_string(),
        })
    }

    /// Pretty JSON text.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::Decode {
            source_name: "model".into(),
            message: e.to_string(),
        })
    }

    /// Decodes MessagePack bytes; `source_name` labels errors.
    pub fn from_msgpack(bytes: &[u8], source_name: &str) -> Result<Self> {
        let decode = |e: rmp_serde::decode::Error| Error::Decode {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        };
        check_version(rmp_serde::from_slice::<VersionProbe>(bytes).map_err(decode)?)?;
        rmp_serde::from_slice(bytes).map_err(decode_or_invalid(source_name, decode))
    }

    /// Decodes JSON text; `source_name` labels errors.
    pub fn from_json(text: &str, source_name: &str) -> Result<Self> {
        let decode = |e: serde_json::Error| Error::Decode {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        };
        check_version(serde_json::from_str::<VersionProbe>(text).map_err(decode)?)?;
        serde_json::from_str(text).map_err(decode_or_invalid(source_name, decode))
    }

    /// Saves to `path`: `.json` as JSON, anything else as MessagePack. The
    /// file is written beside the target and renamed, so an interrupted save
    /// never leaves a half-written model under the final name.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let bytes = if is_json(path) {
            self.to_json()?.into_bytes()
        } else {
            self.to_msgpack()?
        };
        write_atomically(path, &bytes)
    }

    /// Loads from `path`, by extension: `.json` or `.msgpack` (`.mpk`).
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| Error::Io {
            path: name.clone(),
            message: e.to_string(),
        })?;
        if is_json(path) {
            let text = std::str::from_utf8(&bytes).map_err(|e| Error::Decode {
                source_name: name.clone(),
                message: e.to_string(),
            })?;
            Self::from_json(text, &name)
        } else if matches!(extension(path).as_deref(), Some("msgpack" | "mpk")) {
            Self::from_msgpack(&bytes, &name)
        } else {
            Err(Error::UnknownFormat(name))
        }
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}

fn is_json(path: &Path) -> bool {
    extension(path).as_deref() == Some("json")
}

/// Writes `bytes` to `path` through a temporary file in the same directory
/// and a rename: readers see the old file or the new one, never a part.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{file_name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Reads only the version, ignoring every other field.
#[derive(Deserialize)]
struct VersionProbe {
    format_version: u32,
}

fn check_version(probe: VersionProbe) -> Result<()> {
    if probe.format_version == FORMAT_VERSION {
        Ok(())
    } else {
        Err(Error::UnsupportedVersion {
            found: probe.format_version,
            supported: FORMAT_VERSION,
        })
    }
}

/// Validation failures come back through serde as custom errors; keep them
/// recognisable as [`Error::InvalidModel`].
fn decode_or_invalid<E: std::fmt::Display>(
    source_name: &str,
    decode: impl Fn(E) -> Error,
) -> impl Fn(E) -> Error {
    let source_name = source_name.to_owned();
    move |e: E| {
        let message = e.to_string();
        match message.strip_prefix(INVALID_PREFIX) {
            Some(rest) => Error::InvalidModel(format!("{source_name}: {rest}")),
            None => decode(e),
        }
    }
}

const INVALID_PREFIX: &str = "invalid model: ";

impl TryFrom<ModelData> for Model {
    type Error = Error;

    fn try_from(data: ModelData) -> Result<Self> {
        validate(&data).map_err(Error::InvalidModel)?;
        Ok(Self { data })
    }
}

impl From<Model> for ModelData {
    fn from(m: Model) -> Self {
        m.data
    }
}

fn validate(d: &ModelData) -> std::result::Result<(), String> {
    if d.format_version != FORMAT_VERSION {
        return Err(format!(
            "format version {} (expected {FORMAT_VERSION})",
            d.format_version
        ));
    }
    if d.dofs.is_empty() {
        return Err("no coordinates".into());
    }
    let n = d.config.basis.n_kernels;
    let positive = |name: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(format!("{name} = {v} must be positive and finite"))
        }
    };
    positive("period.mean", d.period.mean)?;
    positive("dt", d.dt)?;
    positive("longest_duration", d.longest_duration)?;
    positive("config.alpha", d.config.alpha)?;
    positive("config.beta", d.config.beta)?;
    if !d.initial_phase.is_finite() || !d.valley_phase.is_finite() {
        return Err("initial or valley phase is not finite".into());
    }
    if !d.dofs.iter().any(|dof| dof.name == d.reference) {
        return Err(format!(
            "reference `{}` is not one of the coordinates",
            d.reference
        ));
    }
    if d.plan.dofs.len() != d.dofs.len() {
        return Err(format!(
            "the switching plan has {} coordinates, the model {}",
            d.plan.dofs.len(),
            d.dofs.len()
        ));
    }
    for (dof, plan) in d.dofs.iter().zip(&d.plan.dofs) {
        if plan.damped.weights.len() != n
            || plan.startup.weights.len() != plan.startup.basis.n_kernels
        {
            return Err(format!(
                "`{}`: the switching plan's weight counts do not match its bases",
                dof.name
            ));
        }
        if dof.weights.len() != n {
            return Err(format!(
                "`{}` has {} weights, the basis has {n} kernels",
                dof.name,
                dof.weights.len()
            ));
        }
        let finite = dof.weights.iter().all(|w| w.is_finite())
            && [
                dof.goal,
                dof.amplitude,
                dof.initial_position,
                dof.initial_velocity,
            ]
            .iter()
            .all(|v| v.is_finite());
        if !finite {
            return Err(format!("`{}` has non-finite parameters", dof.name));
        }
    }
    Ok(())
}
