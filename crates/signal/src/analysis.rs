//! The analysis pipeline: rough period, smoothing, detrending, cyclic
//! stretches, extrema, instantaneous period, amplitude and midline.
//!
//! Cyclic stretches are where the local periodicity passes the hysteresis
//! and the local amplitude is at least `amplitude_floor` times its median over
//! the clearly periodic samples (so standing still is not cyclic even next to
//! walking).
//!
//! All thresholds are relative to the signal's own rough period and
//! amplitude, so scaling time or values (or adding an offset) gives the same
//! extrema. Time stamps may be irregular.

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use crate::baseline::{self, PeakLine, Segments};
use crate::detrend::{Windows, local_amplitude, trend};
use crate::error::{Error, Result};
use crate::extrema::{ExtremaParams, Extremum, Signals, find_extrema};
use crate::instantaneous::{envelope, intervals, period};
use crate::rough_period::rough_period;
use crate::smoothing::{MAX_ORDER, SmoothingReport, smooth_validated_into};
use crate::stretches::{Stretch, find_stretches, periodicity};
use crate::util::{Grid, median_in_place, remembered_grid, validate, with_buffer};

/// Fewest samples [`Analyzer::analyze`] accepts.
pub const MIN_SAMPLES: usize = 16;

/// Relative parameters of the analysis. Every threshold is a fraction of the
/// rough period or of the signal's own amplitude.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AnalysisConfig {
    /// Rough period: the first autocorrelation maximum at least this fraction
    /// of the highest is taken. Default `0.7`.
    pub acf_threshold: f64,
    /// Rough period: number of window sizes `N, N/2, N/4, ...`. Default `4`.
    pub acf_levels: usize,
    /// Smoothing window length as a fraction of the rough period. Default
    /// `0.2` (a 3-sample window when a cycle has ~11 samples).
    pub smoothing_fraction: f64,
    /// Savitzky-Golay polynomial order, `2 ..= 5`. Default `3`.
    pub smoothing_order: usize,
    /// Local periodicity above which a cyclic stretch starts. Default `0.6`.
    pub periodicity_enter: f64,
    /// Local periodicity down to which a cyclic stretch continues. Default `0.25`.
    pub periodicity_stay: f64,
    /// Minimum swing between a peak and a valley, as a fraction of the local
    /// peak-to-valley span `2 a`. Default `0.3`.
    pub min_prominence: f64,
    /// Floor of the local amplitude as a fraction of its median over the
    /// cyclic stretches. Default `0.25`.
    pub amplitude_floor: f64,
    /// Two peaks (or valleys) without a valley (peak) between are merged only
    /// when closer than this many periods. Default `0.75`.
    pub merge_fraction: f64,
    /// Consecutive extrema closer than this many periods are removed in
    /// pairs (glitches). Default `0.15`.
    pub min_spacing: f64,
    /// Extrema are relocated on the smoothed signal within this many periods.
    /// Default `0.25`.
    pub relocate_fraction: f64,
    /// An extremum at a stretch edge that does not turn back is kept if its
    /// speed is below this fraction of `omega a`. Default `0.25`.
    pub edge_velocity: f64,
    /// Baseline/amplitude change: a jump of more than this fraction of the
    /// amplitude between consecutive extrema of one kind. Default `0.25`.
    pub change_threshold: f64,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        Self {
            acf_threshold: 0.7,
            acf_levels: 4,
            smoothing_fraction: 0.2,
            smoothing_order: 3,
            periodicity_enter: 0.6,
            periodicity_stay: 0.25,
            min_prominence: 0.3,
            amplitude_floor: 0.25,
            merge_fraction: 0.75,
            min_spacing: 0.15,
            relocate_fraction: 0.25,
            edge_velocity: 0.25,
            change_threshold: 0.25,
        }
    }
}

/// Runs the analysis with a validated [`AnalysisConfig`].
#[derive(Debug, Clone)]
pub struct Analyzer {
    cfg: AnalysisConfig,
}

fn check_fraction(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<()> {
    if value.is_finite() && value > lo && value <= hi {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected,
        })
    }
}

fn check_count(
    name: &'static str,
    value: usize,
    lo: usize,
    hi: usize,
    expected: &'static str,
) -> Result<()> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value: value as f64,
            expected,
        })
    }
}

impl Analyzer {
    /// Validates `cfg`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a field out of range.
    pub fn new(cfg: AnalysisConfig) -> Result<Self> {
        check_fraction(
            "acf_threshold",
            cfg.acf_threshold,
            0.0,
            1.0,
            "a fraction in (0, 1]",
        )?;
        check_count("acf_levels", cfg.acf_levels, 1, 16, "1 ..= 16 window sizes")?;
        check_fraction(
            "smoothing_fraction",
            cfg.smoothing_fraction,
            0.0,
            1.0,
            "a fraction in (0, 1]",
        )?;
        check_count(
            "smoothing_order",
            cfg.smoothing_order,
            2,
            MAX_ORDER,
            "an order from 2 to 5",
        )?;
        check_fraction(
            "periodicity_enter",
            cfg.periodicity_enter,
            0.0,
            1.0,
            "a correlation in (0, 1]",
        )?;
        check_fraction(
            "periodicity_stay",
            cfg.periodicity_stay,
            -1.0,
            cfg.periodicity_enter,
            "a correlation in (-1, periodicity_enter]",
        )?;
        check_fraction(
            "min_prominence",
            cfg.min_prominence,
            0.0,
            1.0,
            "a fraction in (0, 1]",
        )?;
        check_fraction(
            "amplitude_floor",
            cfg.amplitude_floor,
            -f64::MIN_POSITIVE,
            1.0,
            "a fraction in [0, 1]",
        )?;
        check_fraction(
            "merge_fraction",
            cfg.merge_fraction,
            0.0,
            2.0,
            "a fraction in (0, 2]",
        )?;
        check_fraction(
            "min_spacing",
            cfg.min_spacing,
            -f64::MIN_POSITIVE,
            0.5,
            "a fraction in [0, 0.5]",
        )?;
        check_fraction(
            "relocate_fraction",
            cfg.relocate_fraction,
            -f64::MIN_POSITIVE,
            0.5,
            "a fraction in [0, 0.5]",
        )?;
        check_fraction(
            "edge_velocity",
            cfg.edge_velocity,
            -f64::MIN_POSITIVE,
            1.0,
            "a fraction in [0, 1]",
        )?;
        check_fraction(
            "change_threshold",
            cfg.change_threshold,
            0.0,
            10.0,
            "a fraction in (0, 10]",
        )?;
        Ok(Self { cfg })
    }

    /// The configuration.
    pub fn config(&self) -> &AnalysisConfig {
        &self.cfg
    }

    /// Rough period of `x` sampled at `t`, in the unit of `t`.
    ///
    /// # Errors
    /// Input validation errors, or [`Error::NoPeriod`].
    pub fn rough_period(&self, t: &[f64], x: &[f64]) -> Result<f64> {
        validate(t, x, MIN_SAMPLES)?;
        rough_period(
            t,
            x,
            remembered_grid(t),
            self.cfg.acf_threshold,
            self.cfg.acf_levels,
        )
    }

    /// Full analysis of `x` sampled at `t` (strictly increasing, may be
    /// irregular).
    ///
    /// # Errors
    /// Input validation errors ([`Error::SliceLengthMismatch`],
    /// [`Error::TooFewSamples`], [`Error::NonFiniteSample`],
    /// [`Error::NonIncreasingTime`]), [`Error::NoPeriod`], or
    /// [`Error::TooFewExtrema`] when no full cycle is found.
    pub fn analyze(&self, t: &[f64], x: &[f64]) -> Result<Analysis> {
        fresh(|out| self.analyze_into(t, x, out))
    }

    /// [`Analyzer::analyze`] into `out`, whose vectors are reused (their
    /// capacity kept): the same values, without fresh memory once `out` has
    /// held a recording as long. On an error `out` is left empty (no
    /// samples, no extrema), its capacity kept.
    ///
    /// ```
    /// use cyclic_signal::{Analysis, AnalysisConfig, Analyzer};
    /// let t: Vec<f64> = (0..1000).map(|i| i as f64 * 0.01).collect();
    /// let x: Vec<f64> = t.iter().map(|&s| (std::f64::consts::TAU * s / 0.8).sin()).collect();
    /// let analyzer = Analyzer::new(AnalysisConfig::default())?;
    /// let mut out = Analysis::default();
    /// for _ in 0..3 {
    ///     analyzer.analyze_into(&t, &x, &mut out)?;
    /// }
    /// assert_eq!(out, analyzer.analyze(&t, &x)?);
    /// # Ok::<(), cyclic_signal::Error>(())
    /// ```
    ///
    /// # Errors
    /// As [`Analyzer::analyze`].
    pub fn analyze_into(&self, t: &[f64], x: &[f64], out: &mut Analysis) -> Result<()> {
        emptied_on_error(out, |out| {
            validate(t, x, MIN_SAMPLES)?;
            let g = remembered_grid(t);
            let p = rough_period(t, x, g, self.cfg.acf_threshold, self.cfg.acf_levels)?;
            self.fill(t, x, g, p, false, out)
        })
    }

    /// Analysis with a given rough period (e.g. the reference coordinate's,
    /// so all coordinates of one demonstration share it).
    ///
    /// # Errors
    /// As [`Analyzer::analyze`], and [`Error::InvalidParameter`] for a period
    /// that is not finite or not longer than two time steps.
    pub fn analyze_with_period(&self, t: &[f64], x: &[f64], rough_period: f64) -> Result<Analysis> {
        fresh(|out| self.fill_with_period(t, x, rough_period, false, out))
    }

    /// Analysis of a further coordinate with the reference coordinate's
    /// rough period, for which having no cycles is not an error: a
    /// coordinate that does not oscillate (a depth held constant, a lateral
    /// coordinate) gets no extrema, the rough period as its period, its local
    /// amplitude (half the running range over one period) as its amplitude
    /// and its trend as its midline.
    ///
    /// # Errors
    /// As [`Analyzer::analyze_with_period`], except [`Error::TooFewExtrema`].
    pub fn analyze_secondary(&self, t: &[f64], x: &[f64], rough_period: f64) -> Result<Analysis> {
        fresh(|out| self.fill_with_period(t, x, rough_period, true, out))
    }

    /// The analysis with a given rough period into `out` (emptied on an
    /// error); `lenient` as in [`Analyzer::fill`].
    fn fill_with_period(
        &self,
        t: &[f64],
        x: &[f64],
        rough_period: f64,
        lenient: bool,
        out: &mut Analysis,
    ) -> Result<()> {
        emptied_on_error(out, |out| {
            let g = validate_with_period(t, x, rough_period)?;
            self.fill(t, x, g, rough_period, lenient, out)
        })
    }

    /// The analysis with rough period `rough` written into `out`'s vectors
    /// (each cleared and filled; extrema and stretches replaced).
    /// `lenient`: too few extrema give a non-cyclic analysis instead of an
    /// error. `g`: the grid of `t`.
    fn fill(
        &self,
        t: &[f64],
        x: &[f64],
        g: Grid,
        rough: f64,
        lenient: bool,
        out: &mut Analysis,
    ) -> Result<()> {
        let c = &self.cfg;
        let dt = g.dt;
        let n = t.len();
        out.smoothing = smooth_validated_into(
            t,
            x,
            g,
            c.smoothing_fraction * rough,
            c.smoothing_order,
            [&mut out.position, &mut out.velocity, &mut out.acceleration],
        );
        let windows = Windows::new(t, rough);
        trend(&windows, &out.position, &mut out.trend);
        // The detrended signal and the local amplitude in the buffers of
        // the amplitude and the midline, which they become below (the
        // envelopes are written over them once they are no longer read).
        let (detrended, amp_local) = (&mut out.amplitude, &mut out.midline);
        detrended.clear();
        detrended.reserve(n);
        cyclic_simd::vectorized(
            #[inline(always)]
            || detrended.extend(out.position.iter().zip(&out.trend).map(|(a, b)| a - b)),
        );
        local_amplitude(&windows, detrended, amp_local);
        let rho = &mut out.periodicity;
        periodicity(detrended, rough / dt, rho);
        let min_len = (rough / dt).ceil() as usize;
        // Samples whose local amplitude is below `amplitude_floor` times the
        // median over the clearly periodic samples are not cyclic (rest).
        // Both in this thread's buffer, kept from call to call (filled
        // before it is read).
        thread_local! {
            static GATED: Cell<Vec<f64>> = const { Cell::new(Vec::new()) };
        }
        let (a_ref, stretches) = with_buffer(&GATED, |periodic_amp| {
            periodic_amp.reserve(n);
            for (&a, &r) in amp_local.iter().zip(&*rho) {
                if r > c.periodicity_enter {
                    periodic_amp.push(a);
                }
            }
            let a_ref = median_in_place(periodic_amp);
            let gate = c.amplitude_floor * a_ref;
            // The gated periodicity over the emptied buffer of the amplitudes.
            let gated = periodic_amp;
            gated.clear();
            cyclic_simd::vectorized(
                #[inline(always)]
                || {
                    gated.extend(
                        rho.iter()
                            .zip(&*amp_local)
                            .map(|(&r, &a)| if a >= gate { r } else { -1.0 }),
                    );
                },
            );
            let stretches =
                find_stretches(t, gated, c.periodicity_enter, c.periodicity_stay, min_len);
            (a_ref, stretches)
        });
        let params = ExtremaParams {
            min_prominence: c.min_prominence,
            amplitude_floor: c.amplitude_floor,
            merge_fraction: c.merge_fraction,
            min_spacing: c.min_spacing,
            relocate_fraction: c.relocate_fraction,
            edge_velocity: c.edge_velocity,
        };
        let sig = Signals {
            t,
            position: &out.position,
            velocity: &out.velocity,
            detrended,
            local_amplitude: amp_local,
        };
        let (peaks, valleys) = find_extrema(&sig, rough, &stretches, &params);
        let found = peaks.len() + valleys.len();
        let cyclic = !peaks.is_empty()
            && !valleys.is_empty()
            && period(t, &peaks, &valleys, &stretches, rough, &mut out.period);
        if !cyclic && !lenient {
            return Err(Error::TooFewExtrema { found, required: 3 });
        }
        out.t.clear();
        out.t.extend_from_slice(t);
        out.rough_period = rough;
        out.change_threshold = c.change_threshold;
        if cyclic {
            // The envelopes over the detrended signal and the local
            // amplitude (no longer read), then turned in place into the
            // amplitude and the midline.
            let (upper, lower) = (&mut out.amplitude, &mut out.midline);
            envelope(t, &peaks, upper);
            envelope(t, &valleys, lower);
            // Envelopes extrapolated past the first or last extremum of a
            // translating coordinate can cross; an amplitude is never negative.
            let floor = 1e-9 * a_ref.abs().max(f64::MIN_POSITIVE);
            cyclic_simd::vectorized(
                #[inline(always)]
                || {
                    for (p, v) in upper.iter_mut().zip(lower.iter_mut()) {
                        let half_span = 0.5 * (*p - *v);
                        // `f64::max` for a floor that is never NaN: one
                        // vector instruction.
                        let amplitude = if half_span > floor { half_span } else { floor };
                        (*p, *v) = (amplitude, 0.5 * (*p + *v));
                    }
                },
            );
            (out.peaks, out.valleys, out.stretches) = (peaks, valleys, stretches);
        } else {
            // A lenient analysis without cycles keeps its smoothed signals;
            // its extrema, envelopes and stretches are empty, its period the
            // rough one, its amplitude the local one and its midline the
            // trend (over the detrended signal's buffer).
            std::mem::swap(&mut out.amplitude, &mut out.midline);
            out.midline.clear();
            out.midline.extend_from_slice(&out.trend);
            out.period.clear();
            out.period.resize(n, rough);
            out.peaks.clear();
            out.valleys.clear();
            out.stretches.clear();
        }
        Ok(())
    }
}

/// `fill` run on a fresh, empty analysis, which is returned if it succeeds.
fn fresh(fill: impl FnOnce(&mut Analysis) -> Result<()>) -> Result<Analysis> {
    let mut out = Analysis::default();
    fill(&mut out)?;
    Ok(out)
}

/// `fill(out)`, with `out` emptied (its capacity kept) if it fails, so no
/// partly written analysis is left behind.
fn emptied_on_error(
    out: &mut Analysis,
    fill: impl FnOnce(&mut Analysis) -> Result<()>,
) -> Result<()> {
    let result = fill(out);
    if result.is_err() {
        out.clear();
    }
    result
}

/// Validates the input and a given rough period; returns the grid of `t`.
fn validate_with_period(t: &[f64], x: &[f64], rough_period: f64) -> Result<Grid> {
    validate(t, x, MIN_SAMPLES)?;
    let g = remembered_grid(t);
    if !(rough_period.is_finite() && rough_period > 2.0 * g.dt) {
        return Err(Error::InvalidParameter {
            name: "rough_period",
            value: rough_period,
            expected: "a finite period longer than two time steps",
        });
    }
    Ok(g)
}

/// Result of [`Analyzer::analyze`]: per-sample signals (one value per input
/// sample) and the extrema and stretches. [`Analysis::default`] is an empty
/// one (no samples) for [`Analyzer::analyze_into`] to fill.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Analysis {
    /// The input time stamps.
    pub t: Vec<f64>,
    /// Rough period, in the unit of `t`.
    pub rough_period: f64,
    /// The smoothing window used.
    pub smoothing: SmoothingReport,
    /// Smoothed position.
    pub position: Vec<f64>,
    /// Smoothed velocity.
    pub velocity: Vec<f64>,
    /// Smoothed acceleration.
    pub acceleration: Vec<f64>,
    /// Detrending baseline: running mean over one rough period, applied twice.
    pub trend: Vec<f64>,
    /// Local periodicity (correlation at about one period lag), in `[-1, 1]`.
    pub periodicity: Vec<f64>,
    /// Peaks, in time order (alternating with `valleys` within a stretch).
    pub peaks: Vec<Extremum>,
    /// Valleys, in time order.
    pub valleys: Vec<Extremum>,
    /// Instantaneous period.
    pub period: Vec<f64>,
    /// Instantaneous amplitude (half peak-to-valley).
    pub amplitude: Vec<f64>,
    /// Instantaneous centre between the peak and valley envelopes.
    pub midline: Vec<f64>,
    /// Cyclic stretches; no extrema lie outside them.
    pub stretches: Vec<Stretch>,
    change_threshold: f64,
}

impl Analysis {
    /// Empties every vector (their capacity kept) and zeroes the scalars:
    /// [`Analysis::default`] without giving up the memory.
    pub fn clear(&mut self) {
        let Self {
            t,
            rough_period,
            smoothing,
            position,
            velocity,
            acceleration,
            trend,
            periodicity,
            peaks,
            valleys,
            period,
            amplitude,
            midline,
            stretches,
            change_threshold,
        } = self;
        for v in [
            t,
            position,
            velocity,
            acceleration,
            trend,
            periodicity,
            period,
            amplitude,
            midline,
        ] {
            v.clear();
        }
        peaks.clear();
        valleys.clear();
        stretches.clear();
        *rough_period = 0.0;
        *smoothing = SmoothingReport::default();
        *change_threshold = 0.0;
    }

    /// Intervals between consecutive peaks of one stretch, in time order
    /// (peaks on the first or last sample left out).
    pub fn peak_periods(&self) -> Vec<f64> {
        intervals(&self.peaks, &self.stretches, self.t.len())
            .into_iter()
            .map(|p| p.1)
            .collect()
    }

    /// Intervals between consecutive valleys of one stretch, in time order.
    pub fn valley_periods(&self) -> Vec<f64> {
        intervals(&self.valleys, &self.stretches, self.t.len())
            .into_iter()
            .map(|p| p.1)
            .collect()
    }

    /// Mean of the instantaneous amplitude over the samples of the cyclic
    /// stretches.
    pub fn mean_amplitude(&self) -> f64 {
        let (mut s, mut n) = (0.0, 0usize);
        for st in &self.stretches {
            for a in &self.amplitude[st.start..=st.end] {
                s += a;
                n += 1;
            }
        }
        if n == 0 { f64::NAN } else { s / n as f64 }
    }

    /// Smoothed position minus the trend.
    pub fn detrended(&self) -> Vec<f64> {
        self.position
            .iter()
            .zip(&self.trend)
            .map(|(a, b)| a - b)
            .collect()
    }

    /// Median of the smoothed position.
    pub fn constant_baseline(&self) -> f64 {
        baseline::constant_baseline(&self.position)
    }

    /// Per-sample median of the smoothed position over each peak-to-peak cycle.
    pub fn per_cycle_median(&self) -> Vec<f64> {
        baseline::per_cycle_median(&self.position, &self.peaks)
    }

    /// Lines through the peaks.
    ///
    /// # Errors
    /// [`Error::TooFewExtrema`] with fewer than two peaks.
    pub fn peak_line(&self) -> Result<PeakLine> {
        PeakLine::fit(&self.peaks)
    }

    /// Piecewise-constant baseline and amplitude segments, split at jumps of
    /// more than `change_threshold` amplitudes.
    ///
    /// # Errors
    /// As [`baseline::segments`].
    pub fn segments(&self) -> Result<Segments> {
        baseline::segments(&self.t, &self.peaks, &self.valleys, self.change_threshold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-thread buffers of the analysis (gated periodicity, extrema
    /// thresholds, trend, local amplitude, medians' keys, rough period)
    /// give a fresh thread's bits after longer and shorter recordings, on
    /// uniform and jittered grids, with and without rests.
    #[test]
    fn reused_buffers_give_a_fresh_threads_bits() {
        let recording = |n: usize, period: f64, jitter: f64, rest: bool| {
            let t: Vec<f64> = (0..n)
                .map(|i| i as f64 * 0.01 + jitter * ((i * 7919) % 13) as f64 * 1e-4)
                .collect();
            let x: Vec<f64> = t
                .iter()
                .enumerate()
                .map(|(i, &s)| {
                    let held = rest && i > n / 3 && i < n / 2;
                    let wave = (2.0 * std::f64::consts::PI * s / period).sin();
                    0.2 * s + if held { 0.0 } else { wave } + 0.01 * ((i * 31) % 7) as f64
                })
                .collect();
            (t, x)
        };
        let cases = [
            (3000, 0.8, 0.0, false),
            (400, 0.3, 1.0, true),
            (2500, 0.5, 0.0, true),
            (5000, 1.3, 1.0, false),
            (200, 0.2, 0.0, false),
        ];
        let an = Analyzer::new(AnalysisConfig::default()).unwrap();
        let run = |&(n, period, jitter, rest): &(usize, f64, f64, bool)| {
            let (t, x) = recording(n, period, jitter, rest);
            format!(
                "{:?} {:?}",
                an.analyze(&t, &x),
                an.analyze_secondary(&t, &x, 0.9 * period)
            )
        };
        let reused: Vec<String> = cases.iter().map(run).collect();
        for (case, got) in cases.iter().zip(&reused) {
            let fresh = std::thread::scope(|s| s.spawn(|| run(case)).join().unwrap());
            assert_eq!(got, &fresh, "{case:?}");
            assert!(got.starts_with("Ok("), "{case:?}");
        }
    }

    /// A fill that fails after writing the signals (no cycles where they
    /// are required) leaves the output empty, its capacity kept; the next
    /// fill is the fresh analysis.
    #[test]
    fn a_late_error_leaves_the_output_empty() {
        let t: Vec<f64> = (0..2000).map(|i| f64::from(i) * 0.01).collect();
        let x: Vec<f64> = t
            .iter()
            .map(|&s| (std::f64::consts::TAU * s / 0.7).sin())
            .collect();
        let flat = vec![1.0; t.len()];
        let an = Analyzer::new(AnalysisConfig::default()).unwrap();
        let mut out = Analysis::default();
        an.analyze_into(&t, &x, &mut out).unwrap();
        let late = an.fill_with_period(&t, &flat, 0.7, false, &mut out);
        assert!(matches!(late, Err(Error::TooFewExtrema { .. })), "{late:?}");
        assert_eq!(out, Analysis::default());
        assert!(out.position.capacity() >= t.len());
        // Lenient, the same signal is a non-cyclic analysis, written over
        // a cyclic one as on a fresh output.
        an.analyze_into(&t, &x, &mut out).unwrap();
        an.fill_with_period(&t, &flat, 0.7, true, &mut out).unwrap();
        let fresh = an.analyze_secondary(&t, &flat, 0.7).unwrap();
        assert!(fresh.peaks.is_empty() && fresh.stretches.is_empty());
        assert_eq!(format!("{out:?}"), format!("{fresh:?}"));
        an.analyze_into(&t, &x, &mut out).unwrap();
        assert_eq!(out, an.analyze(&t, &x).unwrap());
    }

    /// A recording after another of the same length but a coarser grid is
    /// judged on its own time step: the period check that passes on the
    /// fine grid fails on the coarse one, whichever came first.
    #[test]
    fn the_period_check_reads_this_recordings_grid() {
        let fine: Vec<f64> = (0..600).map(|i| f64::from(i) * 0.01).collect();
        let coarse: Vec<f64> = (0..600).map(|i| f64::from(i) * 0.2).collect();
        let x: Vec<f64> = fine
            .iter()
            .map(|&s| (2.0 * std::f64::consts::PI * s / 0.3).sin())
            .collect();
        let an = Analyzer::new(AnalysisConfig::default()).unwrap();
        let too_short = |r: &Result<Analysis>| matches!(r, Err(Error::InvalidParameter { .. }));
        for _ in 0..2 {
            assert!(an.analyze_with_period(&fine, &x, 0.3).is_ok());
            assert!(too_short(&an.analyze_with_period(&coarse, &x, 0.3)));
            assert!(too_short(&an.analyze_secondary(&coarse, &x, 0.3)));
            assert!(an.analyze_secondary(&fine, &x, 0.3).is_ok());
        }
    }
}
