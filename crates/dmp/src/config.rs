//! The learner's configuration: one serde struct, documented defaults.

use serde::{Deserialize, Serialize};

use cyclic_basis::BasisConfig;
use cyclic_phase::PhaseConfig;
use cyclic_regression::RegressionConfig;
use cyclic_signal::AnalysisConfig;

use crate::error::{Error, Result};
use crate::switching::SwitchingLearnConfig;

/// Everything [`crate::Learner`] needs to know.
///
/// | field | default | meaning |
/// |---|---|---|
/// | `alpha` | 10 | damping gain of eq. 2 (dimensionless) |
/// | `beta` | 2.5 | stiffness gain of eq. 2; `alpha / 4` is critical damping |
/// | `basis` | 50 von Mises kernels, `h = N` | forcing-term features (eq. 5) |
/// | `phase` | instantaneous, protophase map on | phase estimator (eq. 6) |
/// | `regression` | batch least squares | weight fit (eq. 4) |
/// | `analysis` | see [`AnalysisConfig`] | smoothing and extrema |
/// | `reference` | `None`: largest detrended cyclic amplitude | phase reference coordinate |
/// | `min_cycles` | 2 | fewest complete reference cycles per demonstration |
/// | `switching` | 50 Gaussians, DESIGN.md schedule | start-up system and supervisor |
/// | `baseline` | auto: line through the peaks where they drift | goal of the damped scheme |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnerConfig {
    /// Damping gain `alpha` of the damped system (eq. 2). Default `10`.
    pub alpha: f64,
    /// Stiffness gain `beta` of the damped system (eq. 2). Default `2.5`.
    pub beta: f64,
    /// Von Mises basis of the forcing term. Default: 50 kernels, `h = N`.
    pub basis: BasisConfig,
    /// Phase estimator. Default: instantaneous phase with the protophase map.
    pub phase: PhaseConfig,
    /// Regression mode and regularisation. Default: batch least squares.
    pub regression: RegressionConfig,
    /// Signal analysis (smoothing, extrema). Default: [`AnalysisConfig::default`].
    pub analysis: AnalysisConfig,
    /// Name of the phase reference coordinate; `None` picks the coordinate
    /// with the largest detrended cyclic amplitude. Default `None`.
    pub reference: Option<String>,
    /// Fewest complete cycles (peak to peak) of the reference coordinate a
    /// demonstration must hold. Default `2`.
    pub min_cycles: usize,
    /// The switching scheme (Section IV): start-up kernels and schedule.
    pub switching: SwitchingLearnConfig,
    /// Baseline (goal) of each coordinate for the damped scheme. Default
    /// [`BaselineMode::Auto`].
    pub baseline: BaselineMode,
}

/// The goal of a coordinate's damped system (DESIGN.md, "Translation").
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BaselineMode {
    /// A line through the peaks for a coordinate whose peaks drift by more
    /// than a quarter of its amplitude over a demonstration, else constant.
    #[default]
    Auto,
    /// The mean midline, constant.
    Constant,
    /// A line through the peaks against the cycle count, `g(phi) = a + s phi
    /// / (2 pi)`: stroke spacing is kept when the period changes.
    Line,
    /// The median of each cycle (the paper's rejected alternative, kept for
    /// comparison): the goal steps once per cycle.
    CycleMedian,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        Self {
            alpha: 10.0,
            beta: 2.5,
            basis: BasisConfig::default(),
            phase: PhaseConfig::default(),
            regression: RegressionConfig::default(),
            analysis: AnalysisConfig::default(),
            reference: None,
            min_cycles: 2,
            switching: SwitchingLearnConfig::default(),
            baseline: BaselineMode::default(),
        }
    }
}

impl LearnerConfig {
    /// Checks the facade's own fields; the sub-configurations are checked by
    /// the constructors they feed.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in [("alpha", self.alpha), ("beta", self.beta)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidConfig {
                    name,
                    value,
                    reason: "must be positive and finite",
                });
            }
        }
        if self.min_cycles == 0 {
            return Err(Error::InvalidConfig {
                name: "min_cycles",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}
