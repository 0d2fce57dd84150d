//! Smooth live changes: first-order low-pass filters and the smoothstep blend.

use serde::{Deserialize, Serialize};

use crate::error::{self, Error, Result, positive};

/// How fast live parameter changes are followed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterConfig {
    /// Filter time constant as a fraction of the period `T` (dimensionless).
    /// Default `0.25`: a step is followed to `1 - e^-4 = 98 %` within one
    /// period, and the goal moves slowly compared to the damped system's own
    /// time constant `2 tau / alpha = T / (pi alpha)` (`0.03 T` for `alpha = 10`).
    pub time_constant_periods: f64,
}

impl Default for FilterConfig {
    fn default() -> Self {
        Self {
            time_constant_periods: 0.25,
        }
    }
}

impl FilterConfig {
    /// The time constant in seconds for period `period` (seconds).
    pub fn time_constant(&self, period: f64) -> Result<f64> {
        let period = error::period(period)?;
        let fraction = positive(self.time_constant_periods, |value| {
            Error::InvalidTimeConstant { value }
        })?;
        positive(fraction * period, |value| Error::InvalidTimeConstant {
            value,
        })
    }
}

/// First-order low-pass `x' = (x_target - x) / T_f` for a goal, amplitude or
/// period requested while running.
///
/// It is stepped with its exact discretisation
/// `x += (1 - e^(-dt / T_f)) (x_target - x)`, so it never overshoots for any
/// `dt`, and takes the target once a step no longer changes the value (the
/// gap is then below `ulp(x) / (2 (1 - e^(-dt / T_f)))`), so it settles in
/// finite time and [`ParameterFilter::is_settled`] becomes true. The filtered value is continuous, so a transformation system driven by
/// it sees no jump in its goal, amplitude or period; its position and velocity
/// stay continuous and the acceleration does not jump by
/// `alpha beta Delta g / tau^2` as it would for a raw goal step.
/// Allocation-free; the gain is recomputed only when `dt` changes.
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterFilter {
    value: f64,
    target: f64,
    time_constant: f64,
    /// Bits of the `dt` that `gain` was computed for.
    cached_dt: u64,
    /// `1 - exp(-dt / time_constant)` for `cached_dt`.
    gain: f64,
}

/// A [`ParameterFilter`] on the goal `g`.
///
/// Pass its value as the goal and keep the commanded goal velocity as
/// `goal_vel`: the acceleration then stays continuous. Adding the filter's
/// [`ParameterFilter::rate`] to `goal_vel` shortens the lag but makes the
/// acceleration jump by `alpha Delta g / (tau T_f)` when a new goal is set.
pub type GoalFilter = ParameterFilter;

impl ParameterFilter {
    /// A filter at rest at `initial` (target = value) with time constant
    /// `time_constant` (seconds, positive).
    pub fn new(initial: f64, time_constant: f64) -> Result<Self> {
        let initial = error::finite(initial, "initial")?;
        let time_constant = Self::check_time_constant(time_constant)?;
        Ok(Self {
            value: initial,
            target: initial,
            time_constant,
            cached_dt: 0.0_f64.to_bits(),
            gain: 0.0,
        })
    }

    fn check_time_constant(time_constant: f64) -> Result<f64> {
        positive(time_constant, |value| Error::InvalidTimeConstant { value })
    }

    /// Requests a new value; it is approached from the next step on.
    pub fn set_target(&mut self, target: f64) -> Result<()> {
        self.target = error::finite(target, "target")?;
        Ok(())
    }

    /// Jumps to `value` at once (value and target); for initialisation only.
    pub fn reset(&mut self, value: f64) -> Result<()> {
        let value = error::finite(value, "value")?;
        self.value = value;
        self.target = value;
        Ok(())
    }

    /// Changes the time constant (seconds, positive).
    pub fn set_time_constant(&mut self, time_constant: f64) -> Result<()> {
        self.time_constant = Self::check_time_constant(time_constant)?;
        self.cached_dt = 0.0_f64.to_bits();
        Ok(())
    }

    /// Advances the filter by `dt` seconds and returns the new value.
    pub fn step(&mut self, dt: f64) -> Result<f64> {
        let dt = error::time_step(dt)?;
        if self.is_settled() {
            // The update below would add `gain * 0`.
            return Ok(self.value);
        }
        if dt.to_bits() != self.cached_dt {
            self.gain = -(-dt / self.time_constant).exp_m1();
            self.cached_dt = dt.to_bits();
        }
        let next = self.value + self.gain * (self.target - self.value);
        // Once the gap is below the rounding of a step (`gain` times it is
        // under half an ulp of the value), the value would stay just short
        // of the target for ever: take the target, so the filter settles.
        self.value = if next.to_bits() == self.value.to_bits() {
            self.target
        } else {
            next
        };
        Ok(self.value)
    }

    /// Whether the value has reached the target (same bits): a step then
    /// leaves it unchanged.
    pub fn is_settled(&self) -> bool {
        self.value.to_bits() == self.target.to_bits()
    }

    /// The filtered value.
    pub fn value(&self) -> f64 {
        self.value
    }

    /// The requested value.
    pub fn target(&self) -> f64 {
        self.target
    }

    /// Rate of change `(x_target - x) / T_f` of the filtered value (per second).
    pub fn rate(&self) -> f64 {
        (self.target - self.value) / self.time_constant
    }

    /// The time constant `T_f` (seconds).
    pub fn time_constant(&self) -> f64 {
        self.time_constant
    }
}

/// Smoothstep blend `3 s^2 - 2 s^3` of `s` clamped to `[0, 1]`: 0 at 0, 1 at 1,
/// zero slope at both ends (the hand-over fade).
#[inline]
pub fn smoothstep(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

/// Derivative `6 s (1 - s)` of [`smoothstep`] with respect to `s` (zero outside `[0, 1]`).
pub fn smoothstep_derivative(s: f64) -> f64 {
    if (0.0..=1.0).contains(&s) {
        6.0 * s * (1.0 - s)
    } else {
        0.0
    }
}
