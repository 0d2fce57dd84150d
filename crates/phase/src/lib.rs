//! Phase estimation for cyclic demonstrations: instantaneous,
//! constant-frequency and peak-interpolated phase.
//!
//! The instantaneous protophase of one demonstration (paper eq. 6, sign fixed
//! so that the phase increases with time) is
//!
//! $$\theta_j = \operatorname{unwrap}\\,\operatorname{atan2}\big(-v_j,\\; w_j (x_j - b_j)\big),
//!   \quad w_j = \frac{2\pi}{T_j},$$
//!
//! so that `x = b + A cos(w t)` gives `theta = w t`: peaks at `0 mod 2 pi`,
//! valleys at `pi`. It is made monotone, held before the motion onset
//! ([`protophase`]), re-mapped to a phase that advances uniformly in time on
//! average ([`PhaseMap`]) and aligned across demonstrations
//! ([`align_starts`]); [`PhaseEstimator::estimate_set`] runs the whole chain
//! on a set, and its two steps, [`PhaseEstimator::demo_phase`] per
//! demonstration and [`PhaseEstimator::finish_set`] over all of them, let a
//! caller start each demonstration as soon as its input is ready. The constant-frequency phase of the paper's eq. 3
//! ([`constant_frequency_phase`]) and a phase linear between peaks
//! ([`peak_interpolated_phase`]) are the alternatives.
//!
//! Inputs are plain slices; every caller mistake (lengths, NaN, non-positive
//! periods, time order) is an [`Error`]. Results are deterministic: all sums
//! run sequentially in sample order.
//!
//! **Architecture invariant:** the crate sees one reference coordinate per
//! demonstration as slices (position, velocity, baseline, instantaneous period
//! and amplitude, extrema times) and knows nothing of files, DOFs or the
//! signal analysis that produced them.
//!
//! **Architecture invariant:** every returned phase is non-decreasing in time,
//! puts peaks at `0 mod 2 pi`, and commutes with whole turns: shifting a
//! protophase by `2 pi k` shifts its phase by `2 pi k`.
//!
//! **Architecture invariant:** only [`PhaseConfig`] and [`PhaseMap`] are
//! `Serialize`; a [`PhaseMap`] deserializes only if its table is valid.
mod align;
mod config;
mod constant;
mod error;
mod estimator;
mod input;
mod map;
mod peaks;
mod protophase;

// The whole public surface, in one place.
pub use crate::{
    align::{StartAlignment, align_starts},
    config::{PhaseConfig, PhaseMethod},
    constant::{ConstantPhase, constant_frequency_phase},
    error::{Error, Result},
    estimator::{DemoPhase, PhaseDiagnostics, PhaseEstimator, PhaseSet, UnalignedPhase},
    input::{DemoPhaseInput, PhaseInput},
    map::PhaseMap,
    peaks::{peak_interpolated_phase, select_reference},
    protophase::{Protophase, circularity, protophase},
};
