//! One pass of the pipeline over a demonstration set, kept for drawing.

use std::path::Path;

use cyclic_dmp::evaluate::{Evaluation, evaluate};
use cyclic_dmp::signal::{CsvOptions, Trajectory, check_same_coordinates};
use cyclic_dmp::{
    Learner, LearnerConfig, Model, Reproduction, ReproductionSpec, Scheme, SetAnalysis,
};

use crate::error::{Error, Result};

/// What a [`Study`] runs.
///
/// | field | default |
/// |---|---|
/// | `learner` | [`LearnerConfig::default`] (alpha 10, beta 2.5, 50 kernels) |
/// | `reproduction` | the switching scheme, other fields the model's defaults |
/// | `evaluate` | `true`: run E1, E2 and E4 (about a second on the painting set) |
/// | `unit` | `"m"`: the unit of the positions, for axis labels |
#[derive(Debug, Clone, PartialEq)]
pub struct StudySpec {
    /// Learning settings.
    pub learner: LearnerConfig,
    /// The reproduction to draw.
    pub reproduction: ReproductionSpec,
    /// Run the experiments (E1, E2, E4) for the report's table.
    pub evaluate: bool,
    /// Unit of the positions (axis labels only).
    pub unit: String,
}

impl Default for StudySpec {
    fn default() -> Self {
        Self {
            learner: LearnerConfig::default(),
            reproduction: ReproductionSpec {
                scheme: Scheme::Switching,
                ..ReproductionSpec::default()
            },
            evaluate: true,
            unit: "m".to_owned(),
        }
    }
}

impl StudySpec {
    /// The paper's painting setting (Section IV): period 3.773 s, the
    /// duration of the 4th demonstration (the longest one when there are
    /// fewer), time step 0.01 s, the switching scheme.
    pub fn paper_painting(demos: &[Trajectory]) -> Self {
        let duration = demos.get(3).map(duration_of);
        Self {
            reproduction: ReproductionSpec {
                period: Some(3.773),
                duration,
                dt: Some(0.01),
                scheme: Scheme::Switching,
                ..ReproductionSpec::default()
            },
            ..Self::default()
        }
    }
}

/// Duration of a demonstration (s): last time stamp minus the first.
pub(crate) fn duration_of(d: &Trajectory) -> f64 {
    match (d.t().first(), d.t().last()) {
        (Some(a), Some(b)) => b - a,
        _ => 0.0,
    }
}

/// Demonstrations with their analysis, the model learned from them, one
/// reproduction, its damped-only counterpart (same spec, [`Scheme::Damped`])
/// and, when asked for, the experiments.
#[derive(Debug, Clone)]
pub struct Study {
    /// The demonstrations, in input order.
    pub demos: Vec<Trajectory>,
    /// Their joint analysis (smoothed signals, extrema, phase).
    pub set: SetAnalysis,
    /// The learned model.
    pub model: Model,
    /// The spec of [`Study::reproduction`].
    pub spec: ReproductionSpec,
    /// The reproduction drawn in the figures.
    pub reproduction: Reproduction,
    /// The same reproduction with the damped system alone (for comparison
    /// when `spec` uses the switching scheme).
    pub damped: Reproduction,
    /// E1, E2 and E4, when [`StudySpec::evaluate`] was set.
    pub evaluation: Option<Evaluation>,
    /// Unit of the positions.
    pub unit: String,
}

impl Study {
    /// Analyses, learns, reproduces and (optionally) evaluates.
    pub fn run(demos: Vec<Trajectory>, spec: &StudySpec) -> Result<Self> {
        if demos.is_empty() {
            return Err(Error::NoDemonstrations);
        }
        check_same_coordinates(&demos)?;
        let learner = Learner::new(spec.learner.clone())?;
        let set = learner.analyze(&demos)?;
        let model = learner.fit_analyzed(&set)?;
        Self::assemble(demos, set, model, spec)
    }

    /// Reads CSV demonstrations (header `t,<name>,...`) and runs the study.
    pub fn from_csv_files<P: AsRef<Path>>(files: &[P], spec: &StudySpec) -> Result<Self> {
        let demos = files
            .iter()
            .map(|f| Trajectory::from_csv_path(f, &CsvOptions::default()))
            .collect::<Result<Vec<_>, _>>()?;
        Self::run(demos, spec)
    }

    /// Builds a study from an analysis and a model learned from it
    /// (the caller has timed or reported the learning step).
    pub fn assemble(
        demos: Vec<Trajectory>,
        set: SetAnalysis,
        model: Model,
        spec: &StudySpec,
    ) -> Result<Self> {
        let reproduction = model.reproduce(&spec.reproduction)?;
        let damped = model.reproduce(&ReproductionSpec {
            scheme: Scheme::Damped,
            ..spec.reproduction.clone()
        })?;
        let evaluation = if spec.evaluate {
            Some(evaluate(&demos, &spec.learner)?)
        } else {
            None
        };
        Ok(Self {
            demos,
            set,
            model,
            spec: spec.reproduction.clone(),
            reproduction,
            damped,
            evaluation,
            unit: spec.unit.clone(),
        })
    }

    /// Index of the coordinate called `name`.
    pub fn coordinate(&self, name: &str) -> Result<usize> {
        self.set
            .names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| Error::UnknownCoordinate {
                name: name.to_owned(),
                available: self.set.names.join(","),
            })
    }
}
