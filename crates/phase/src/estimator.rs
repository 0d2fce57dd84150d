//! The phase of a set of demonstrations.

use rayon::prelude::*;
use std::f64::consts::{PI, TAU};

use crate::{
    DemoPhaseInput, Error, PhaseConfig, PhaseMap, PhaseMethod, Result, align_starts,
    constant_frequency_phase,
    input::{check_times, interp},
    peak_interpolated_phase, protophase,
};

/// Per-demonstration diagnostics of the protophase (computed for every method).
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseDiagnostics {
    /// Backward steps repaired in the protophase.
    pub repairs: usize,
    /// Index of the first moving sample.
    pub onset: usize,
    /// Circularity of the frequency-scaled phase plot, in `[0, 1]`.
    pub circularity: f64,
    /// Fourier angular frequency (rad/s) for [`PhaseMethod::Constant`].
    pub omega: Option<f64>,
}

/// One demonstration's phase.
#[derive(Debug, Clone, PartialEq)]
pub struct DemoPhase {
    /// Phase `phi_j` (rad) per sample, after the map and start alignment.
    pub phase: Vec<f64>,
    /// Whole turns added by the start alignment.
    pub turns: i64,
    /// Diagnostics.
    pub diagnostics: PhaseDiagnostics,
}

/// The phase of a set of demonstrations, shared by all their DOFs.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseSet {
    /// Method used.
    pub method: PhaseMethod,
    /// Per demonstration, in input order.
    pub demos: Vec<DemoPhase>,
    /// Mean of the aligned start phases (rad): the reproduction's initial phase.
    pub mean_initial_phase: f64,
    /// Protophase-to-phase map (identity unless the instantaneous method runs
    /// with the map on).
    pub map: PhaseMap,
    /// Phase of the valleys (rad, in `[0, 2 pi)`): `2 pi F(pi)` for the
    /// instantaneous method, the circular mean of the phase at the valley
    /// times for the others (`pi` without valleys).
    pub valley_phase: f64,
}

/// One demonstration's phase before the set's map and start alignment
/// ([`PhaseEstimator::demo_phase`]), to be joined with the others' by
/// [`PhaseEstimator::finish_set`].
#[derive(Debug)]
pub struct UnalignedPhase {
    phase: Vec<f64>,
    diagnostics: PhaseDiagnostics,
    /// For the instantaneous method with the map on, the time fractions of
    /// the cycles in the trusted range, or why that range cannot be mapped.
    cycles: Option<Result<Vec<Vec<f64>>>>,
}

/// Estimates the phase of demonstration sets with a validated [`PhaseConfig`].
///
/// ```
/// use cyclic_phase::{DemoPhaseInput, PhaseConfig, PhaseEstimator, PhaseInput};
/// let w = std::f64::consts::TAU / 2.0;
/// let t: Vec<f64> = (0..1000).map(|j| 0.01 * j as f64).collect();
/// let x: Vec<f64> = t.iter().map(|t| (w * t + 0.5).cos()).collect();
/// let v: Vec<f64> = t.iter().map(|t| -w * (w * t + 0.5).sin()).collect();
/// let (b, period, amp) = (vec![0.0; 1000], vec![2.0; 1000], vec![1.0; 1000]);
/// let signal = PhaseInput { t: &t, x: &x, v: &v, midline: &b, period: &period, amplitude: &amp };
/// let demo = DemoPhaseInput { signal, peak_times: &[], valley_times: &[], trusted: None };
/// let set = PhaseEstimator::new(PhaseConfig::default())?.estimate_set(&[demo])?;
/// assert!((set.mean_initial_phase - 0.5).abs() < 1e-3);
/// assert!((set.valley_phase - std::f64::consts::PI).abs() < 1e-3);
/// # Ok::<(), cyclic_phase::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct PhaseEstimator {
    cfg: PhaseConfig,
}

impl PhaseEstimator {
    /// Validates the configuration.
    pub fn new(cfg: PhaseConfig) -> Result<Self> {
        cfg.validate()?;
        Ok(Self { cfg })
    }

    /// The configuration in use.
    pub fn config(&self) -> &PhaseConfig {
        &self.cfg
    }

    /// Phase of every demonstration:
    ///
    /// 1. per demonstration the protophase ([`protophase`], giving the
    ///    diagnostics) and the phase of the chosen method
    ///    ([`PhaseMethod::Instantaneous`]: the protophase;
    ///    [`PhaseMethod::Constant`]: [`constant_frequency_phase`];
    ///    [`PhaseMethod::Peaks`]: [`peak_interpolated_phase`]);
    /// 2. for the instantaneous method with the map on, [`PhaseMap::fit`] over
    ///    all demonstrations and `phi = map(theta)`;
    /// 3. start alignment ([`align_starts`]) of the resulting phases.
    ///
    /// Errors: [`Error::NoDemos`], any per-demonstration error wrapped in
    /// [`Error::Demo`], [`Error::NoSteadyCycle`] when the map has no cycle.
    pub fn estimate_set(&self, demos: &[DemoPhaseInput<'_>]) -> Result<PhaseSet> {
        if demos.is_empty() {
            return Err(Error::NoDemos);
        }
        // Each demonstration's phase on its own, in parallel.
        let per_demo: Vec<Result<UnalignedPhase>> =
            demos.par_iter().map(|d| self.demo_phase(d)).collect();
        self.finish_set(demos, per_demo)
    }

    /// Step 1 of [`PhaseEstimator::estimate_set`] for one demonstration: its
    /// protophase, diagnostics and phase of the chosen method, and for the
    /// instantaneous method with the map on the cycles [`PhaseMap::fit`]
    /// reads from its trusted range. Each demonstration can be estimated as
    /// soon as its input is ready, in any order.
    pub fn demo_phase(&self, d: &DemoPhaseInput<'_>) -> Result<UnalignedPhase> {
        let (phase, diagnostics) = self.method_phase(d)?;
        let cfg = &self.cfg;
        let cycles = (cfg.method == PhaseMethod::Instantaneous && cfg.protophase_map).then(|| {
            let (lo, hi) = d.trusted.unwrap_or((0, phase.len()));
            let hi = hi.min(phase.len());
            let lo = lo.min(hi.saturating_sub(1));
            // The phase is the protophase of a validated input.
            crate::map::protophase_cycles(&d.signal.t[lo..hi], &phase[lo..hi], cfg.map_knots)
        });
        Ok(UnalignedPhase {
            phase,
            diagnostics,
            cycles,
        })
    }

    /// Steps 2 and 3 of [`PhaseEstimator::estimate_set`]: the set of
    /// `demos` from their [`PhaseEstimator::demo_phase`]s `per_demo`, in
    /// the same order; the same result and the same first error in input
    /// order as [`PhaseEstimator::estimate_set`].
    ///
    /// Errors: those of [`PhaseEstimator::estimate_set`], and
    /// [`Error::LengthMismatch`] when `per_demo` does not hold one phase per
    /// demonstration.
    pub fn finish_set(
        &self,
        demos: &[DemoPhaseInput<'_>],
        per_demo: Vec<Result<UnalignedPhase>>,
    ) -> Result<PhaseSet> {
        if demos.is_empty() {
            return Err(Error::NoDemos);
        }
        if per_demo.len() != demos.len() {
            return Err(Error::LengthMismatch {
                name: "per_demo",
                expected: demos.len(),
                found: per_demo.len(),
            });
        }
        let cfg = &self.cfg;
        // The first error in input order is reported, whatever the
        // scheduling.
        let mut phases = Vec::with_capacity(demos.len());
        let mut diagnostics = Vec::with_capacity(demos.len());
        let mut cycles = Vec::with_capacity(demos.len());
        for (m, r) in per_demo.into_iter().enumerate() {
            let u = r.map_err(|e| e.in_demo(m))?;
            phases.push(u.phase);
            diagnostics.push(u.diagnostics);
            cycles.push(u.cycles);
        }
        let mapped = cfg.method == PhaseMethod::Instantaneous && cfg.protophase_map;
        let map = if mapped {
            crate::map::check_knots(cfg.map_knots)?;
            let mut fractions: Vec<Vec<f64>> = Vec::new();
            for (m, c) in cycles.into_iter().enumerate() {
                // Every demonstration's phase was made for this method.
                let c = c.unwrap_or_else(|| Ok(Vec::new()));
                fractions.extend(c.map_err(|e| e.in_demo(m))?);
            }
            PhaseMap::from_cycles(&fractions, cfg.map_knots, demos.len())?
        } else {
            PhaseMap::identity()
        };
        // The starts are the mapped first samples; each phase is then
        // mapped and shifted by its whole turns in one pass, `map(theta)`
        // then `+ 2 pi k` per sample as two passes would.
        let starts: Vec<f64> = phases
            .iter()
            .map(|p| if mapped { map.map(p[0]) } else { p[0] })
            .collect();
        let (turns, mean_initial_phase) = if cfg.align_starts {
            let a = align_starts(&starts)?;
            (a.turns, a.mean_initial_phase)
        } else {
            let mean = starts.iter().sum::<f64>() / starts.len() as f64;
            (vec![0; starts.len()], mean)
        };
        let shift = |k: i64| cfg.align_starts.then_some(TAU * k as f64);
        phases
            .par_iter_mut()
            .zip(&turns)
            .for_each(|(p, &k)| match (mapped, shift(k)) {
                (true, s) => map.map_all(p, s),
                (false, Some(s)) => p.iter_mut().for_each(|v| *v += s),
                (false, None) => {}
            });
        let valley_phase = if cfg.method == PhaseMethod::Instantaneous {
            map.valley_phase()
        } else {
            valley_phase_at_times(demos, &phases)
        };
        let demos = phases
            .into_iter()
            .zip(turns)
            .zip(diagnostics)
            .map(|((phase, turns), diagnostics)| DemoPhase {
                phase,
                turns,
                diagnostics,
            })
            .collect();
        Ok(PhaseSet {
            method: cfg.method,
            demos,
            mean_initial_phase,
            map,
            valley_phase,
        })
    }

    /// The unmapped, unaligned phase of one demonstration and its diagnostics.
    fn method_phase(&self, d: &DemoPhaseInput<'_>) -> Result<(Vec<f64>, PhaseDiagnostics)> {
        let proto = protophase(&d.signal, &self.cfg)?;
        check_times("valley_times", d.valley_times)?;
        let mut diag = PhaseDiagnostics {
            repairs: proto.repairs,
            onset: proto.onset,
            circularity: proto.circularity,
            omega: None,
        };
        let phase = match self.cfg.method {
            PhaseMethod::Instantaneous => proto.theta,
            PhaseMethod::Constant => {
                let s = &d.signal;
                let c =
                    constant_frequency_phase(s.t, s.x, s.midline, self.cfg.spectral_oversampling)?;
                diag.omega = Some(c.omega);
                c.phase
            }
            PhaseMethod::Peaks => peak_interpolated_phase(d.signal.t, d.peak_times)?,
        };
        Ok((phase, diag))
    }
}

/// Circular mean, in `[0, 2 pi)`, of the phase at every valley time inside
/// its recording; `pi` if there is none.
fn valley_phase_at_times(demos: &[DemoPhaseInput<'_>], phases: &[Vec<f64>]) -> f64 {
    let (mut sin, mut cos) = (0.0, 0.0);
    for (d, p) in demos.iter().zip(phases) {
        for &tv in d.valley_times {
            if let Some(phi) = interp(d.signal.t, p, tv) {
                sin += phi.sin();
                cos += phi.cos();
            }
        }
    }
    if sin == 0.0 && cos == 0.0 {
        PI
    } else {
        sin.atan2(cos).rem_euclid(TAU)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PhaseInput;

    /// Two cosines of different periods and starts, their phase by
    /// demonstration then joined, equal the set estimated at once; a
    /// missing or surplus phase is a length mismatch; a demonstration's
    /// error is reported with its index.
    /// `t, x, v, midline, period, amplitude`.
    type Series = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

    fn input(s: &Series) -> DemoPhaseInput<'_> {
        let signal = PhaseInput {
            t: &s.0,
            x: &s.1,
            v: &s.2,
            midline: &s.3,
            period: &s.4,
            amplitude: &s.5,
        };
        DemoPhaseInput {
            signal,
            peak_times: &[],
            valley_times: &[],
            trusted: Some((20, s.0.len() - 20)),
        }
    }

    #[test]
    fn demo_phases_joined_are_the_set() {
        let series = |period: f64, start: f64, n: usize| -> Series {
            let w = TAU / period;
            let t: Vec<f64> = (0..n).map(|j| 0.01 * j as f64).collect();
            let x: Vec<f64> = t.iter().map(|t| (w * t + start).cos()).collect();
            let v: Vec<f64> = t.iter().map(|t| -w * (w * t + start).sin()).collect();
            (t, x, v, vec![0.0; n], vec![period; n], vec![1.0; n])
        };
        let a = series(2.0, 0.5, 1000);
        let b = series(1.5, 2.0, 1300);
        let demos = [input(&a), input(&b)];
        for method in [PhaseMethod::Instantaneous, PhaseMethod::Constant] {
            let est = PhaseEstimator::new(PhaseConfig {
                method,
                ..PhaseConfig::default()
            })
            .unwrap();
            let whole = est.estimate_set(&demos).unwrap();
            assert_eq!(whole.demos.len(), 2);
            // In reverse order, then joined in input order.
            let mut per_demo: Vec<_> = demos.iter().rev().map(|d| est.demo_phase(d)).collect();
            per_demo.reverse();
            assert_eq!(est.finish_set(&demos, per_demo).unwrap(), whole);
            let short = vec![est.demo_phase(&demos[0])];
            assert!(matches!(
                est.finish_set(&demos, short),
                Err(Error::LengthMismatch {
                    name: "per_demo",
                    expected: 2,
                    found: 1
                })
            ));
        }
        let est = PhaseEstimator::new(PhaseConfig::default()).unwrap();
        let still = series(2.0, 0.0, 1000);
        let mut still_input = input(&still);
        let zero = vec![0.0; 1000];
        still_input.signal.v = &zero;
        let per_demo = vec![est.demo_phase(&demos[0]), est.demo_phase(&still_input)];
        let err = est
            .finish_set(&[demos[0], still_input], per_demo)
            .unwrap_err();
        assert_eq!(err, est.estimate_set(&[demos[0], still_input]).unwrap_err());
        assert!(matches!(err, Error::Demo { index: 1, .. }), "{err}");
    }

    /// A validated input whose protophase is NaN from one sample on (a
    /// subnormal period, so `2 pi / T` overflows, at a sample on the
    /// midline) is an error, with the protophase map and without it.
    #[test]
    fn a_nan_protophase_is_an_error() {
        let n = 1000;
        let w = TAU / 2.0;
        let t: Vec<f64> = (0..n).map(|j| 0.01 * j as f64).collect();
        let mut x: Vec<f64> = t.iter().map(|t| (w * t).cos()).collect();
        let v: Vec<f64> = t.iter().map(|t| -w * (w * t).sin()).collect();
        let mut period = vec![2.0; n];
        x[500] = 0.0;
        period[500] = f64::from_bits(1);
        let s: Series = (t, x, v, vec![0.0; n], period, vec![1.0; n]);
        for protophase_map in [true, false] {
            let est = PhaseEstimator::new(PhaseConfig {
                protophase_map,
                ..PhaseConfig::default()
            })
            .unwrap();
            let err = est.estimate_set(&[input(&s)]).unwrap_err();
            assert!(
                format!("{err}").contains("`protophase[500]` is not finite"),
                "{err}"
            );
        }
    }
}
