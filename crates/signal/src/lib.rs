//! Cyclic demonstrations as signals: trajectories, CSV validation, smoothing,
//! extrema, instantaneous period and amplitude, and baselines.
//!
//! A [`Trajectory`] holds one validated demonstration:
//!
//! ```
//! use cyclic_signal::{CsvOptions, Trajectory};
//! let text = "t,y\n0.00,0.65\n0.01,0.64\n0.02,0.62\n0.03,0.59\n";
//! let demo = Trajectory::from_csv_reader(text.as_bytes(), "demo.csv", &CsvOptions::default())?;
//! assert_eq!(demo.names(), ["y"]);
//! # Ok::<(), cyclic_signal::Error>(())
//! ```
//!
//! The analysis works on slices `t: &[f64], x: &[f64]` (time stamps
//! strictly increasing, possibly irregular). [`Analyzer::analyze`] runs, with
//! every threshold relative to the signal's own rough period $T$ and
//! amplitude (so units of time and value do not matter):
//!
//! 1. rough period: normalised, clipped autocorrelations averaged over
//!    windows of $N, N/2, N/4, \dots$ samples, median over window sizes, the
//!    first maximum $\ge 0.7\times$ the highest;
//! 2. zero-phase Savitzky-Golay smoothing with derivatives on the real time
//!    stamps, window `smoothing_fraction` $\cdot T$ ([`smooth_with_derivatives`]
//!    applies a chosen window to further coordinates);
//! 3. detrending by a running mean over $T$ applied twice (a triangle over
//!    $2T$), and the local amplitude (half the running range over $T$);
//! 4. cyclic [`Stretch`]es: local periodicity (correlation at a lag near $T$)
//!    with hysteresis, gated by the local amplitude;
//! 5. alternating peaks and valleys ([`Extremum`]) by a hysteresis search with
//!    prominence relative to the local amplitude, relocated on the smoothed
//!    signal and placed between samples by a parabola;
//! 6. instantaneous period (peak-to-peak and valley-to-valley intervals at
//!    their midpoints, interpolated), amplitude $A = \tfrac12(P - V)$ and
//!    midline $m = \tfrac12(P + V)$ from the peak and valley envelopes;
//! 7. baselines on demand: [`constant_baseline`], [`per_cycle_median`],
//!    [`PeakLine`] (through the peaks, against time and against cycle count)
//!    and [`segments`] (piecewise constant, split at jumps of more than
//!    $0.25 A$ between consecutive extrema of one kind).
//!
//! Deterministic: the same input gives the same bits. [`Analyzer::analyze_all`]
//! analyses several recordings in parallel (longest first, on one queue),
//! each with the bits of its own analysis.
//! [`Analyzer::analyze_into`] and [`Analyzer::analyze_all_into`] refill
//! analyses used before, with the same bits and without fresh memory for
//! the per-sample signals (for a caller that analyses in a loop).
//!
//! ```
//! use cyclic_signal::{AnalysisConfig, Analyzer};
//! let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
//! let x: Vec<f64> = t.iter().map(|&s| 0.5 + 0.1 * (2.0 * std::f64::consts::PI * s / 1.6).cos()).collect();
//! let a = Analyzer::new(AnalysisConfig::default())?.analyze(&t, &x)?;
//! assert!((a.rough_period - 1.6).abs() < 0.01);
//! assert!((a.mean_amplitude() - 0.1).abs() < 1e-3);
//! let peak_times: Vec<f64> = a.peaks.iter().map(|p| p.t).collect();
//! assert!((peak_times[1] - 1.6).abs() < 1e-6);
//! # Ok::<(), cyclic_signal::Error>(())
//! ```

mod analysis;
mod baseline;
mod csv;
mod detrend;
mod error;
mod extrema;
mod fft;
mod instantaneous;
mod rough_period;
mod set;
mod smoothing;
mod stretches;
mod trajectory;
mod util;

pub use crate::{
    analysis::{Analysis, AnalysisConfig, Analyzer, MIN_SAMPLES},
    baseline::{
        BaselineChange, PeakLine, Segments, constant_baseline, line_fit, per_cycle_median, segments,
    },
    csv::CsvOptions,
    error::{Error, Result},
    extrema::Extremum,
    set::Series,
    smoothing::{MAX_ORDER, Smoothed, SmoothingReport, smooth_with_derivatives},
    stretches::Stretch,
    trajectory::{MIN_TRAJECTORY_SAMPLES, SamplingReport, Trajectory, check_same_coordinates},
    util::{from_total_order_key, ranked_keys, total_order_key},
};
