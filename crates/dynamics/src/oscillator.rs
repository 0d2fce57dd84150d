//! The canonical system: a uniform phase oscillator (eq. 3).

use std::f64::consts::TAU;

use crate::error::{self, Result};

/// Phase oscillator `tau phi' = 1` (the paper's eq. 3, `phi' = omega`), with
/// `tau = T / (2 pi)` and `omega = 2 pi / T`.
///
/// The phase is kept wrapped to `[0, 2 pi)` together with an integer cycle
/// counter, so that a run of any length keeps the full resolution of `phi`.
/// The increment `omega dt` is added with compensated (Kahan) summation and
/// the wrap subtracts `2 pi` exactly (Sterbenz), so after `n` equal steps the
/// phase equals `n omega dt` to within a few units in the last place of the
/// wrapped phase, independent of `n` (no drift).
///
/// The cycle counter is signed so that a start at a negative phase (a demo
/// that starts near `-pi`) is represented exactly; the unwrapped phase is
/// `cycles * 2 pi + phi`.
///
/// ```
/// use cyclic_dynamics::PhaseOscillator;
/// let mut osc = PhaseOscillator::new(0.0, 2.0)?;
/// for _ in 0..300 {
///     osc.step(0.01)?;
/// }
/// assert_eq!(osc.cycles(), 1);
/// assert!((osc.phase() - std::f64::consts::PI).abs() < 1e-12);
/// # Ok::<(), cyclic_dynamics::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseOscillator {
    /// Wrapped phase in `[0, 2 pi)`.
    phi: f64,
    /// Kahan compensation of `phi` (the low-order part lost so far).
    carry: f64,
    /// Completed cycles: unwrapped phase = `cycles * 2 pi + phi`.
    cycles: i64,
    /// Period `T` in seconds.
    period: f64,
    /// `omega = 2 pi / T` in rad/s.
    omega: f64,
}

impl PhaseOscillator {
    /// An oscillator at unwrapped phase `phase` (radians, any finite value)
    /// with period `period` (seconds, positive).
    pub fn new(phase: f64, period: f64) -> Result<Self> {
        let period = error::period(period)?;
        let mut osc = Self {
            phi: 0.0,
            carry: 0.0,
            cycles: 0,
            period,
            omega: TAU / period,
        };
        osc.set_unwrapped_phase(phase)?;
        Ok(osc)
    }

    /// Advances the phase by `omega dt` (eq. 3 integrated exactly).
    ///
    /// Allocation-free. `Err` if `dt` is not positive and finite; the state is
    /// then unchanged.
    #[inline]
    pub fn step(&mut self, dt: f64) -> Result<()> {
        let dt = error::time_step(dt)?;
        let mut increment = self.omega * dt;
        if increment >= TAU {
            // A step longer than a period: count the whole cycles directly.
            let whole = (increment / TAU).floor();
            increment -= whole * TAU;
            // `whole` is finite and positive; saturate instead of wrapping.
            self.cycles = self.cycles.saturating_add(whole as i64);
        }
        // Kahan summation of the increment into `phi`.
        let corrected = increment - self.carry;
        let sum = self.phi + corrected;
        self.carry = (sum - self.phi) - corrected;
        self.phi = sum;
        if self.phi >= TAU {
            // `phi` is in [2 pi, 4 pi): the subtraction is exact.
            self.phi -= TAU;
            self.cycles = self.cycles.saturating_add(1);
        }
        if self.phi < 0.0 {
            // Only reachable through the compensation of a tiny negative rounding.
            self.phi += TAU;
            self.cycles = self.cycles.saturating_sub(1);
        }
        Ok(())
    }

    /// Changes the period `T` (seconds) from now on; the phase is continuous.
    ///
    /// `Err` if `period` is not positive and finite; the state is then unchanged.
    pub fn set_period(&mut self, period: f64) -> Result<()> {
        let period = error::period(period)?;
        self.period = period;
        self.omega = TAU / period;
        Ok(())
    }

    /// Sets the unwrapped phase (radians); `cycles` and `phi` follow from
    /// `phase = cycles * 2 pi + phi`, `phi` in `[0, 2 pi)`.
    ///
    /// `Err` if `phase` is not finite; the state is then unchanged.
    pub fn set_unwrapped_phase(&mut self, phase: f64) -> Result<()> {
        let phase = error::finite(phase, "phase")?;
        let cycles = (phase / TAU).floor();
        let mut phi = phase - cycles * TAU;
        let mut cycles = cycles as i64;
        if phi >= TAU {
            phi -= TAU;
            cycles = cycles.saturating_add(1);
        }
        if phi < 0.0 {
            phi += TAU;
            cycles = cycles.saturating_sub(1);
        }
        // `phi + TAU` can round up to exactly TAU for a tiny negative `phi`.
        if phi >= TAU {
            phi = 0.0;
            cycles = cycles.saturating_add(1);
        }
        self.phi = phi;
        self.carry = 0.0;
        self.cycles = cycles;
        Ok(())
    }

    /// Wrapped phase `phi` in `[0, 2 pi)` (radians).
    pub fn phase(&self) -> f64 {
        self.phi
    }

    /// Completed cycles since phase 0 (negative before phase 0 is reached).
    pub fn cycles(&self) -> i64 {
        self.cycles
    }

    /// Unwrapped phase `cycles * 2 pi + phi` (radians). Its resolution drops
    /// with the number of cycles; [`PhaseOscillator::phase`] and
    /// [`PhaseOscillator::cycles`] keep it exact.
    pub fn unwrapped_phase(&self) -> f64 {
        self.cycles as f64 * TAU + self.phi
    }

    /// Period `T` (seconds).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// Time constant `tau = T / (2 pi)` (seconds).
    pub fn tau(&self) -> f64 {
        self.period / TAU
    }

    /// Angular frequency `omega = 2 pi / T` (rad/s).
    pub fn omega(&self) -> f64 {
        self.omega
    }
}
