//! Configuration of the phase estimators.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Which phase estimator [`crate::PhaseEstimator`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PhaseMethod {
    /// Instantaneous phase from the frequency-scaled phase plot (paper eq. 6),
    /// optionally re-mapped by a [`crate::PhaseMap`]. The default.
    #[default]
    Instantaneous,
    /// One Fourier frequency per demonstration, `phi = w t + phi_0` (the
    /// constant-rate phase of eq. 3 that the paper argues against).
    Constant,
    /// Linear between consecutive peaks, `2 pi` per peak-to-peak interval.
    Peaks,
}

/// Settings of [`crate::PhaseEstimator`] and [`crate::protophase`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhaseConfig {
    /// Phase estimator. Default: [`PhaseMethod::Instantaneous`].
    pub method: PhaseMethod,
    /// Re-map the instantaneous protophase to a phase that advances uniformly
    /// in time on average ([`crate::PhaseMap`]); `false` keeps the raw
    /// protophase (identity map). Ignored by the other methods. Default: `true`.
    pub protophase_map: bool,
    /// Motion onset threshold: a sample is at rest while
    /// `|v_j| < onset_fraction * w_j * A_j` (dimensionless, in `(0, 1)`).
    /// Default: `0.1`.
    pub onset_fraction: f64,
    /// Knots of the phase map's table on `[0, 2 pi]` (at least 2).
    /// Default: `256`.
    pub map_knots: usize,
    /// Shift each demonstration by `2 pi k` so its start lies within `pi` of
    /// the circular mean of all starts. Default: `true`.
    pub align_starts: bool,
    /// Oversampling of the coarse frequency grid of the constant-frequency
    /// estimate: grid step `1 / (oversampling * duration)` (at least 1).
    /// Default: `2`.
    pub spectral_oversampling: usize,
}

impl Default for PhaseConfig {
    fn default() -> Self {
        Self {
            method: PhaseMethod::Instantaneous,
            protophase_map: true,
            onset_fraction: 0.1,
            map_knots: 256,
            align_starts: true,
            spectral_oversampling: 2,
        }
    }
}

/// Largest accepted `map_knots` and `spectral_oversampling`.
const MAX_TABLE: usize = 1 << 16;

impl PhaseConfig {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<()> {
        let f = self.onset_fraction;
        if !(f > 0.0 && f < 1.0) {
            return Err(Error::InvalidConfig {
                field: "onset_fraction",
                value: f,
                reason: "must lie in (0, 1)",
            });
        }
        if !(2..=MAX_TABLE).contains(&self.map_knots) {
            return Err(Error::InvalidConfig {
                field: "map_knots",
                value: self.map_knots as f64,
                reason: "must lie in [2, 65536]",
            });
        }
        if !(1..=64).contains(&self.spectral_oversampling) {
            return Err(Error::InvalidConfig {
                field: "spectral_oversampling",
                value: self.spectral_oversampling as f64,
                reason: "must lie in [1, 64]",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_ranges_are_checked() {
        assert!(PhaseConfig::default().validate().is_ok());
        for f in [0.0, 1.0, -0.1, f64::NAN] {
            let cfg = PhaseConfig {
                onset_fraction: f,
                ..Default::default()
            };
            assert!(matches!(
                cfg.validate(),
                Err(Error::InvalidConfig {
                    field: "onset_fraction",
                    ..
                })
            ));
        }
        let cfg = PhaseConfig {
            map_knots: 1,
            ..Default::default()
        };
        assert!(cfg.validate().is_err());
        let cfg = PhaseConfig {
            spectral_oversampling: 0,
            ..Default::default()
        };
        assert!(cfg.validate().is_err());
    }
}
