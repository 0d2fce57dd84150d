//! The pieces of a smooth hand-over: extremum detection on the detrended
//! velocity, the canonical phase the reference DOF jumps to, and the goal
//! offset that makes the acceleration continuous.

use std::f64::consts::TAU;

use cyclic_dynamics::{DampedSystem, DofState, TransformationSystem, UndampedSystem};

/// Kind of a velocity zero crossing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Extremum {
    /// `v - g'` goes from positive to non-positive.
    Peak,
    /// `v - g'` goes from negative to non-negative.
    Valley,
}

/// Motion-onset gated extremum detector (DESIGN.md, "Switching supervisor", 2):
/// a sign change of the detrended velocity `v - g'` counts only after
/// `|v - g'|` has exceeded the onset threshold at least once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ExtremumDetector {
    /// Whether the onset threshold has been exceeded.
    onset: bool,
    /// Detrended velocity at the previous sample.
    previous: f64,
}

impl ExtremumDetector {
    /// A detector whose previous sample had detrended velocity `detrended`.
    pub(crate) fn new(detrended: f64) -> Self {
        Self {
            onset: false,
            previous: detrended,
        }
    }

    /// Feeds the detrended velocity of the next sample. Returns the extremum
    /// kind and the fraction `r` in `[0, 1]` of the last step at which the
    /// linearly interpolated velocity crossed zero, when this sample ends a
    /// sign change after motion onset.
    pub(crate) fn update(&mut self, detrended: f64, threshold: f64) -> Option<(Extremum, f64)> {
        let previous = self.previous;
        let kind = if previous > 0.0 && detrended <= 0.0 {
            Some(Extremum::Peak)
        } else if previous < 0.0 && detrended >= 0.0 {
            Some(Extremum::Valley)
        } else {
            None
        };
        let found = if self.onset {
            // previous != detrended here (opposite signs or one zero).
            kind.map(|k| (k, (previous / (previous - detrended)).clamp(0.0, 1.0)))
        } else {
            None
        };
        self.onset |= previous.abs() > threshold || detrended.abs() > threshold;
        self.previous = detrended;
        found
    }
}

/// The unwrapped canonical phase the reference DOF's hand-over sets
/// (DESIGN.md, "Switching supervisor", 2a).
///
/// The demos' own hand-over was at `handover_phase` (a peak when it lies
/// nearer to `0 mod 2 pi` than to `valley_phase`, a valley otherwise). An
/// extremum of the same kind maps to `handover_phase`; one of the other kind
/// to the phase of that kind (`0` or `valley_phase`, `mod 2 pi`) on the
/// branch nearest to `handover_phase`. Not the branch nearest to the clock:
/// a demonstration that rests first holds its phase while the clock runs,
/// and a moving goal counts strokes from the demos' branch, so a clock
/// branch would put a translating coordinate a whole stroke off.
pub(crate) fn handover_target(kind: Extremum, handover_phase: f64, valley_phase: f64) -> f64 {
    let demo_kind = if circular_distance(handover_phase, 0.0)
        <= circular_distance(handover_phase, valley_phase)
    {
        Extremum::Peak
    } else {
        Extremum::Valley
    };
    if kind == demo_kind {
        return handover_phase;
    }
    let anchor = match kind {
        Extremum::Peak => 0.0,
        Extremum::Valley => valley_phase.rem_euclid(TAU),
    };
    anchor + ((handover_phase - anchor) / TAU).round() * TAU
}

/// Distance of two angles on the circle, in `[0, pi]`.
fn circular_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(TAU);
    d.min(TAU - d)
}

/// Which transformation system a drive belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Kind {
    /// The damped system (eq. 2).
    Damped(DampedSystem),
    /// The undamped system (eq. 7).
    Undamped,
}

impl Kind {
    /// Acceleration of this system.
    pub(crate) fn acceleration(self, state: DofState, goal: f64, gd: f64, tau: f64, f: f64) -> f64 {
        match self {
            Self::Damped(system) => system.acceleration(state, goal, gd, tau, f),
            Self::Undamped => UndampedSystem.acceleration(state, goal, gd, tau, f),
        }
    }

    /// The goal offset `delta` that makes this system's acceleration at
    /// `state` equal `a` (goal `goal + delta`, goal velocity `gd`, forcing `f`).
    ///
    /// Damped (eq. 2): `alpha beta delta = tau^2 a - alpha (beta (g - y) -
    /// tau (v - g')) - f`, i.e.
    /// `delta = (tau^2 a + alpha tau (v - g') - f) / (alpha beta) - (g - y)`.
    /// Undamped (eq. 7): `delta = tau^2 a - (g - y) - f_hat`.
    pub(crate) fn matching_offset(
        self,
        state: DofState,
        a: f64,
        goal: f64,
        gd: f64,
        tau: f64,
        f: f64,
    ) -> f64 {
        match self {
            Self::Damped(system) => {
                (system.target(state.y, state.v, a, goal, gd, tau) - f)
                    / (system.alpha() * system.beta())
            }
            Self::Undamped => UndampedSystem.target(state.y, state.v, a, goal, gd, tau) - f,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::*;

    #[test]
    fn same_kind_maps_to_the_demos_phase_other_kind_to_the_nearest_branch() {
        // Demos hand over at a valley at 3 pi (valleys at pi).
        assert!((handover_target(Extremum::Valley, 3.0 * PI, PI) - 3.0 * PI).abs() < 1e-15);
        // A peak maps to the peak phase nearest 3 pi: 2 pi (4 pi is as near;
        // rounding half away from zero takes 4 pi).
        let p = handover_target(Extremum::Peak, 2.9 * PI, PI);
        assert!((p - TAU).abs() < 1e-12, "{p}");
        let p = handover_target(Extremum::Peak, 3.1 * PI, PI);
        assert!((p - 2.0 * TAU).abs() < 1e-12, "{p}");
        // Demos hand over at a peak (4 pi); a valley (at 2.5 mod 2 pi) maps
        // to the valley nearest 4 pi, 2.5 + 4 pi, wherever the clock is.
        let v = handover_target(Extremum::Valley, 4.0 * PI, 2.5);
        assert!((v - (2.5 + 2.0 * TAU)).abs() < 1e-12, "{v}");
        let v = handover_target(Extremum::Valley, 4.0 * PI, 4.0);
        assert!((v - (4.0 + TAU)).abs() < 1e-12, "{v}");
        assert!((handover_target(Extremum::Peak, 4.0 * PI, 2.5) - 4.0 * PI).abs() < 1e-15);
    }

    #[test]
    fn detector_needs_onset_before_a_sign_change_counts() {
        let mut d = ExtremumDetector::new(0.0);
        // Small wiggles below the threshold of 1 never count.
        for v in [0.5, -0.5, 0.5, -0.5] {
            assert_eq!(d.update(v, 1.0), None);
        }
        assert_eq!(d.update(2.0, 1.0), None); // onset, no sign change counted yet
        let (kind, r) = d.update(-2.0, 1.0).unwrap();
        assert_eq!(kind, Extremum::Peak);
        assert!((r - 0.5).abs() < 1e-15);
        let (kind, r) = d.update(1.0, 1.0).unwrap();
        assert_eq!(kind, Extremum::Valley);
        assert!((r - 2.0 / 3.0).abs() < 1e-15);
    }
}
