//! Learning the switching scheme of the paper's Section IV (DESIGN.md,
//! "Switching supervisor"): per DOF an undamped start-up system on the clock
//! phase, and the damped system anchored at the peak level, learned only
//! after each demonstration's first hand-over.
//!
//! Start-up system (eqs. 7-10), for demonstration $m$ with median period
//! $T_m$, $\tau_m = T_m / 2\pi$, clock phase $s_j = \varphi_0 + 2\pi (t_j -
//! t_0) / T_m$, median baseline $g_m$ and median amplitude $A_m$:
//!
//! $$\hat f_j = \frac{\tau_m^2 \ddot y_j - (g_m - y_j)}{A_m},$$
//!
//! fitted with Gaussian kernels on the clock-phase span of the starts, from
//! each start to a quarter period past its first hand-over extremum (at
//! least one cycle). Damped system: the targets of eq. 2 with the goal at the
//! demonstration's peak level, from its first hand-over on.

use cyclic_basis::{GaussianBasis, GaussianConfig, VonMisesBasis};
use cyclic_dynamics::{DampedSystem, TransformationSystem};
use cyclic_regression::{Fit, PhaseMoments, RegressionConfig};
use cyclic_signal::Analysis;
use cyclic_supervisor::{DampedPlan, DofPlan, Plan, SwitchingConfig, TransitionPlan, UndampedPlan};
use rayon::prelude::*;

use crate::changes::{DemoChange, in_transition};
use crate::config::LearnerConfig;
use crate::error::Result;
use crate::prepare::{SetAnalysis, median};

/// Settings of the switching scheme's learning.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SwitchingLearnConfig {
    /// Gaussian kernels of the start-up system. Default: 50, width equal to
    /// the spacing (eq. 9).
    pub startup_basis: GaussianConfig,
    /// Schedule parameters of the reproduction.
    pub schedule: SwitchingConfig,
    /// Gaussian kernels of each transition system. Default: 25, width equal
    /// to the spacing.
    pub transition_basis: GaussianConfig,
}

impl Default for SwitchingLearnConfig {
    fn default() -> Self {
        Self {
            startup_basis: GaussianConfig::default(),
            schedule: SwitchingConfig::default(),
            transition_basis: GaussianConfig {
                n_kernels: 25,
                width_factor: 1.0,
            },
        }
    }
}

/// A per-segment quantity (`pick` gives its value before and after a
/// change) at sample `j` of demonstration `m`, when the DOF has
/// baseline/amplitude changes.
fn segment_level(
    changes: &[Vec<DemoChange>],
    m: usize,
    j: usize,
    pick: impl Fn(&DemoChange) -> (f64, f64),
) -> Option<f64> {
    let mut level = pick(&changes.first()?[m]).0;
    for c in changes {
        if j > c[m].after {
            level = pick(&c[m]).1;
        }
    }
    Some(level)
}

/// The transition systems of DOF `d` (Figs. 6-7): for the k-th change, an
/// undamped system on the canonical phase over the half-cycle around it,
/// `tau_j^2 y''_j = (g - y_j) + A_old f`, `g` midway between the old and
/// new baselines, each demonstration's half-cycle stretched onto the mean
/// phase span.
fn transitions(
    set: &SetAnalysis,
    changes: &[Vec<DemoChange>],
    d: usize,
    basis: &GaussianConfig,
    regression: &RegressionConfig,
) -> Vec<TransitionPlan> {
    let mut out = Vec::with_capacity(changes.len());
    for change in changes {
        let phase_at = |m: usize, j: usize| set.demos[m].phase.phase[j];
        let s0 = mean(
            change
                .iter()
                .enumerate()
                .map(|(m, c)| phase_at(m, c.before)),
        );
        let s1 = mean(change.iter().enumerate().map(|(m, c)| phase_at(m, c.after)));
        if s1.partial_cmp(&s0) != Some(std::cmp::Ordering::Greater) {
            continue;
        }
        let mut s_all = Vec::new();
        let mut f_all = Vec::new();
        for (m, c) in change.iter().enumerate() {
            let a = &set.demos[m].coordinates[d];
            let r = set.reference_of(m);
            let (pa, pb) = (phase_at(m, c.before), phase_at(m, c.after));
            let g = 0.5 * (c.old_baseline + c.new_baseline);
            let amplitude = c.old_amplitude.max(f64::MIN_POSITIVE);
            for j in c.before..=c.after {
                let tau = r.period[j] / std::f64::consts::TAU;
                let u = if pb > pa {
                    (phase_at(m, j) - pa) / (pb - pa)
                } else {
                    0.0
                };
                s_all.push(s0 + u * (s1 - s0));
                f_all.push((tau * tau * a.acceleration[j] - (g - a.position[j])) / amplitude);
            }
        }
        // A change whose half-cycles do not support a fit (too short, a
        // degenerate span) gets no transition system: the damped system
        // follows it as in the damped-only scheme.
        let Ok(gaussian) = GaussianBasis::new(basis.clone(), s0, s1) else {
            continue;
        };
        let Ok(weights) =
            cyclic_regression::fit_windowed_weights(&gaussian, &s_all, &f_all, &batch(regression))
        else {
            continue;
        };
        out.push(TransitionPlan {
            at_phase: s0,
            system: UndampedPlan {
                basis: basis.clone(),
                s_start: s0,
                s_end: s1,
                weights,
                goal: mean(
                    change
                        .iter()
                        .map(|c| 0.5 * (c.old_baseline + c.new_baseline)),
                ),
                amplitude: mean(change.iter().map(|c| c.old_amplitude)),
            },
            new_goal: mean(change.iter().map(|c| c.new_baseline + c.new_amplitude)),
            new_amplitude: mean(change.iter().map(|c| c.new_amplitude)),
        });
    }
    out
}

/// What kind of extremum a hand-over happens at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Peak,
    Valley,
}

/// The first extremum after motion onset: the velocity `v - gd` changes
/// sign after its magnitude exceeded `threshold`. Returns the sample index
/// at or after the sign change and its kind.
pub(crate) fn first_handover(v: &[f64], gd: f64, threshold: f64) -> Option<(usize, Kind)> {
    let start = v.iter().position(|&vi| (vi - gd).abs() > threshold)?;
    let sign = (v[start] - gd).signum();
    let j = (start + 1..v.len()).find(|&j| (v[j] - gd) * sign < 0.0)?;
    Some((j, if sign > 0.0 { Kind::Peak } else { Kind::Valley }))
}

fn mean(x: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = x.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

/// One demonstration's DOF, prepared for the switching scheme
/// ([`dof_demo`]).
pub(crate) struct DofDemo<'a> {
    a: &'a Analysis,
    /// Hand-over sample.
    handover: usize,
    /// Median baseline and amplitude.
    baseline: f64,
    amplitude: f64,
    /// Peak level.
    peak_level: f64,
}

/// `fallback` is the learner's amplitude of the DOF in this demonstration,
/// used where the DOF's own envelope does not describe it (below a tenth
/// of it: a coordinate that translates faster than it oscillates); `line`
/// its line through the peaks, whose slope detrends the velocity.
pub(crate) fn dof_demo<'a>(
    a: &'a Analysis,
    period: f64,
    onset_fraction: f64,
    line: Option<(f64, f64)>,
    fallback: f64,
) -> DofDemo<'a> {
    let baseline = median(&a.midline);
    let amplitude = {
        let m = median(&a.amplitude);
        if m.is_finite() && m > 0.1 * fallback {
            m
        } else if fallback > 0.0 {
            fallback
        } else {
            f64::MIN_POSITIVE
        }
    };
    let threshold = onset_fraction * std::f64::consts::TAU / period * amplitude;
    let goal_velocity = line.map_or(0.0, |(_, per_cycle)| per_cycle / period);
    // Search past the smoother's start effect, where the velocity can blip.
    let lo = crate::prepare::trusted_range(a).0;
    let handover =
        first_handover(&a.velocity[lo..], goal_velocity, threshold).map_or(lo, |(j, _)| j + lo);
    // The mean of the peaks from the hand-over on, summed in order.
    let (sum, count) = a
        .peaks
        .iter()
        .filter(|p| p.index >= handover)
        .fold((0.0, 0usize), |(s, n), p| (s + p.value, n + 1));
    let peak_level = if count == 0 {
        baseline + amplitude
    } else {
        sum / count as f64
    };
    DofDemo {
        a,
        handover,
        baseline,
        amplitude,
        peak_level,
    }
}

/// The median moving period of demonstration `m` (the median of its
/// reference's instantaneous period without one), as the switching scheme
/// reads it: its start-up clock and [`dof_demo`]'s `period`.
pub(crate) fn median_period(set: &SetAnalysis, m: usize) -> f64 {
    let p = median(&set.moving_periods(m));
    if p.is_finite() {
        p
    } else {
        median(&set.reference_of(m).period)
    }
}

/// The samples of each demonstration that a DOF's start-up system learns
/// from (`per_demo[m]` its [`dof_demo`]s): those up to a quarter period
/// past the hand-over, at least one period.
fn startup_ends(per_demo: &[DofDemo<'_>], periods: &[f64]) -> Vec<usize> {
    per_demo
        .iter()
        .zip(periods)
        .map(|(dd, &period)| {
            let t = &dd.a.t;
            let t_end = (t[dd.handover] + 0.25 * period).max(t[0] + period);
            // The count of stamps up to `t_end`: they increase strictly.
            t.partition_point(|&tj| tj <= t_end)
        })
        .collect()
}

/// Learns the [`Plan`] of a demonstration set; `lines[d][m]` are the lines
/// through the peaks of translating DOFs, `periods[m]` the demonstrations'
/// [`median_period`]s, `per_dof[d][m]` the DOFs' [`dof_demo`]s (with the
/// learner's amplitudes), `changes[d]` the DOFs' baseline/amplitude changes
/// ([`crate::changes::consistent_changes`]); `plain`, the samples of the
/// learner's damped model (goal at the baseline), whose fits come back with
/// the plan: both damped fits share one pass over their samples
/// ([`damped_fits`]).
pub(crate) fn learn_plan(
    set: &SetAnalysis,
    (learner, bases): (&LearnerConfig, &LearnerBases),
    lines: &[Vec<Option<(f64, f64)>>],
    changes: &[Vec<Vec<DemoChange>>],
    plain: &DampedSamples<'_>,
    periods: &[f64],
    per_dof: &[Vec<DofDemo<'_>>],
) -> Result<(Plan, Vec<Fit>)> {
    let LearnerConfig {
        alpha,
        beta,
        basis,
        regression,
        switching: cfg,
        ..
    } = learner;
    let (alpha, beta) = (*alpha, *beta);
    let system = DampedSystem::new(alpha, beta)?;
    let phi0 = set.mean_initial_phase;
    let n_demos = set.demos.len();
    let n_dofs = set.names.len();
    let handover_phases: Vec<f64> = (0..n_demos)
        .map(|m| {
            let phase = &set.demos[m].phase.phase;
            phase[per_dof[set.reference][m].handover.min(phase.len() - 1)]
        })
        .collect();

    // Per DOF (start-up fit, transitions) in parallel, beside the damped
    // fits: each is sequential inside and the results are collected in DOF
    // order, the damped fits' error first, then the first in DOF order, so
    // the bits do not depend on the number of threads.
    let startup_plan = |d: usize| -> Result<(UndampedPlan, Vec<TransitionPlan>)> {
        let per_demo = &per_dof[d];
        // Start-up system on the clock phase.
        // Each demonstration's samples up to its end time, counted first so
        // the stacks are allocated once.
        let ends = startup_ends(per_demo, periods);
        let total = ends.iter().sum();
        let mut s_all = Vec::with_capacity(total);
        let mut f_all = Vec::with_capacity(total);
        for ((m, dd), &end) in per_demo.iter().enumerate().zip(&ends) {
            let t = &dd.a.t;
            let tau = periods[m] / std::f64::consts::TAU;
            // Exact-length extensions: no capacity test per sample.
            s_all.extend(
                t[..end]
                    .iter()
                    .map(|&tj| phi0 + std::f64::consts::TAU * (tj - t[0]) / periods[m]),
            );
            let (y, acc) = (&dd.a.position[..end], &dd.a.acceleration[..end]);
            f_all.extend(
                y.iter()
                    .zip(acc)
                    .map(|(&y, &a)| (tau * tau * a - (dd.baseline - y)) / dd.amplitude),
            );
        }
        let s_end = s_all.iter().copied().fold(phi0, f64::max);
        let gaussian = GaussianBasis::new(cfg.startup_basis.clone(), phi0, s_end.max(phi0 + 1e-6))?;
        // Only the weights are kept: no exact residual pass.
        let startup_weights = match bases.startup_quadrature.as_deref() {
            Some(quadrature) => cyclic_regression::fit_moment_weights(
                &gaussian,
                quadrature,
                &s_all,
                &f_all,
                &batch(regression),
            )?,
            None => cyclic_regression::fit_windowed_weights(
                &gaussian,
                &s_all,
                &f_all,
                &batch(regression),
            )?,
        };
        let startup = UndampedPlan {
            basis: cfg.startup_basis.clone(),
            s_start: phi0,
            s_end: gaussian.interval().1,
            weights: startup_weights,
            goal: mean(per_demo.iter().map(|p| p.baseline)),
            amplitude: mean(per_demo.iter().map(|p| p.amplitude)),
        };
        let transitions = transitions(set, &changes[d], d, &cfg.transition_basis, regression);
        Ok((startup, transitions))
    };
    // Damped systems at the peak level, after each demo's hand-over (the
    // latest of its DOFs, so every DOF has handed over) and outside every
    // transition half-cycle: one sample set, so one Gram matrix serves all
    // DOFs. For a translating coordinate the peak level is the line through
    // its peaks, `g(phi) = a + s phi / (2 pi)`, moving at `g' = s / T`.
    let ranges: Vec<(usize, usize)> = (0..n_demos)
        .map(|m| {
            let start = per_dof.iter().map(|p| p[m].handover).max().unwrap_or(0);
            (start, crate::prepare::trusted_range(set.reference_of(m)).1)
        })
        .collect();
    // Without changes (the common case) no sample is in a transition:
    // one test per sample instead of a scan of every DOF's changes.
    let any_changes = changes.iter().any(|c| !c.is_empty());
    let outside =
        |m: usize, j: usize| !any_changes || !changes.iter().any(|c| in_transition(c, m, j));
    let kept = |m: usize| {
        let (start, end) = ranges[m];
        (start..end).filter(move |&j| outside(m, j))
    };
    // The kept samples' phases per demonstration: its own phases over
    // its range where no change leaves samples out, else gathered.
    let gathered: Vec<Vec<f64>> = if any_changes {
        (0..n_demos)
            .map(|m| {
                let phase = &set.demos[m].phase.phase;
                kept(m).map(|j| phase[j]).collect()
            })
            .collect()
    } else {
        Vec::new()
    };
    let phases: Vec<&[f64]> = (0..n_demos)
        .map(|m| match ranges[m] {
            _ if any_changes => gathered[m].as_slice(),
            (start, end) if start < end => &set.demos[m].phase.phase[start..end],
            _ => &[],
        })
        .collect();
    // The at-peak targets of demonstration `m`, one vector per DOF over its
    // kept samples (in stack order).
    let peak_targets = |m: usize| -> Vec<Vec<f64>> {
        let demo = &set.demos[m];
        let r = set.reference_of(m);
        (0..n_dofs)
            .map(|d| {
                let dd = &per_dof[d][m];
                let line = lines[d][m];
                let target = |j: usize| {
                    let tau = r.period[j] / std::f64::consts::TAU;
                    // Around a change the envelopes interpolate across it; the
                    // segment's own amplitude is the right divisor there.
                    let amplitude =
                        segment_level(&changes[d], m, j, |c| (c.old_amplitude, c.new_amplitude))
                            .unwrap_or(dd.a.amplitude[j])
                            .max(0.25 * dd.amplitude);
                    let (g, gd) = match line {
                        Some((a, s)) => (
                            a + s * demo.phase.phase[j] / std::f64::consts::TAU,
                            s / r.period[j],
                        ),
                        None => (
                            segment_level(&changes[d], m, j, |c| {
                                (
                                    c.old_baseline + c.old_amplitude,
                                    c.new_baseline + c.new_amplitude,
                                )
                            })
                            .unwrap_or(dd.peak_level),
                            0.0,
                        ),
                    };
                    let f = system.target(
                        dd.a.position[j],
                        dd.a.velocity[j],
                        dd.a.acceleration[j],
                        g,
                        gd,
                        tau,
                    );
                    f / amplitude
                };
                if any_changes {
                    kept(m).map(target).collect()
                } else {
                    // Every sample of the range: an exact-length
                    // collection, no capacity test per sample.
                    let (start, end) = ranges[m];
                    (start..end).map(target).collect()
                }
            })
            .collect()
    };
    let at_peaks = SampleSet {
        ranges: &ranges,
        phases: &phases,
    };
    // The start-up fits beside the damped fits' passes, on one queue; the
    // damped fits' error first, then the first start-up error in DOF order,
    // whatever the schedule.
    let ((plain_fits, peak_fits), startups) = damped_fits(
        bases,
        regression,
        plain,
        &at_peaks,
        peak_targets,
        outside,
        Beside {
            len: n_dofs,
            job: startup_plan,
        },
    )?;
    let startups = startups.into_iter().collect::<Result<Vec<_>>>()?;
    let mut dofs: Vec<DofPlan> = peak_fits
        .into_iter()
        .zip(startups)
        .enumerate()
        .map(|(d, (damped_fit, (startup, transitions)))| {
            let per_demo = &per_dof[d];
            let dof_lines = &lines[d];
            let changes = &changes[d];
            let translating = dof_lines.iter().all(Option::is_some);
            DofPlan {
                startup,
                damped: DampedPlan {
                    weights: damped_fit.weights,
                    // For a translating coordinate: the intercept at phase 0;
                    // fixed below to the hand-over phase the plan counts from.
                    goal: if translating {
                        mean(dof_lines.iter().flatten().map(|l| l.0))
                    } else if let Some(first) = changes.first() {
                        mean(first.iter().map(|c| c.old_baseline + c.old_amplitude))
                    } else {
                        mean(per_demo.iter().map(|p| p.peak_level))
                    },
                    goal_per_cycle: if translating {
                        mean(dof_lines.iter().flatten().map(|l| l.1))
                    } else {
                        0.0
                    },
                    amplitude: match changes.first() {
                        Some(first) => mean(first.iter().map(|c| c.old_amplitude)),
                        None => mean(
                            per_demo
                                .iter()
                                .map(|p| mean(p.a.amplitude[p.handover..].iter().copied())),
                        ),
                    },
                },
                transitions,
                final_position: mean(
                    per_demo
                        .iter()
                        .map(|p| p.a.position[p.a.position.len() - 1]),
                ),
            }
        })
        .collect();
    let handover_phase = mean(handover_phases.into_iter());
    // The plan's moving goal counts cycles from the hand-over phase.
    for dof in &mut dofs {
        dof.damped.goal += dof.damped.goal_per_cycle * handover_phase / std::f64::consts::TAU;
    }
    let plan = Plan {
        alpha,
        beta,
        basis: basis.clone(),
        reference: set.reference,
        initial_phase: phi0,
        handover_phase,
        valley_phase: set.valley_phase,
        dofs,
        switching: cfg.schedule.clone(),
    };
    Ok((plan, plain_fits))
}

/// The samples of one damped fit: per demonstration `m` the range
/// `ranges[m]` of sample indices (the switching scheme's leaves out the
/// transition half-cycles inside it) and, for the samples in stack order
/// (demonstration by demonstration, index by index), their phases,
/// `phases[m]`.
pub(crate) struct SampleSet<'a> {
    pub(crate) ranges: &'a [(usize, usize)],
    pub(crate) phases: &'a [&'a [f64]],
}

/// A learner's bases' tables, built once with the learner: the steady
/// systems' von Mises basis and its window quadrature, and the start-up
/// systems' Gaussian window quadrature (which does not depend on the
/// interval). A quadrature takes about 70 windows and small transforms
/// (the Gaussian's: per node one `exp` per distance, shared by its classes);
/// `None` where a basis has none, and its fits then sum windows.
#[derive(Debug, Clone)]
pub(crate) struct LearnerBases {
    pub(crate) steady: VonMisesBasis,
    pub(crate) steady_quadrature: Option<std::sync::Arc<cyclic_basis::WindowQuadrature>>,
    pub(crate) startup_quadrature: Option<std::sync::Arc<cyclic_basis::WindowQuadrature>>,
}

impl LearnerBases {
    pub(crate) fn new(config: &LearnerConfig) -> Result<Self> {
        let steady = VonMisesBasis::new(config.basis.clone())?;
        let steady_quadrature = steady.window_quadrature().map(std::sync::Arc::new);
        let startup_quadrature =
            GaussianBasis::new(config.switching.startup_basis.clone(), 0.0, 1.0)?
                .window_quadrature()
                .map(std::sync::Arc::new);
        Ok(Self {
            steady,
            steady_quadrature,
            startup_quadrature,
        })
    }
}

/// A [`SampleSet`] with, per DOF `d`, its targets of demonstration `m`,
/// `targets[d][m]` (the pieces of the stacks, not joined). The switching
/// scheme's set has none here: [`damped_fits`] forms each demonstration's
/// targets in its own job.
pub(crate) struct DampedSamples<'a> {
    pub(crate) samples: SampleSet<'a>,
    pub(crate) targets: &'a [Vec<&'a [f64]>],
}

impl DampedSamples<'_> {
    /// Each DOF's targets stacked (the pieces joined in demonstration
    /// order).
    fn stacked(&self) -> Vec<Vec<f64>> {
        self.targets.iter().map(|pieces| pieces.concat()).collect()
    }
}

/// Jobs run beside [`damped_fits`]' passes, on the same queue after them:
/// `job(k)` for each `k < len`.
pub(crate) struct Beside<F> {
    pub(crate) len: usize,
    pub(crate) job: F,
}

/// One demonstration's samples of [`damped_fits`]' two problems, in stack
/// order, with their windows.
struct Pass<'s, 'b, K> {
    basis: &'b VonMisesBasis,
    plain: &'s SampleSet<'s>,
    at_peaks: &'s SampleSet<'s>,
    kept: &'s K,
}

impl<K: Fn(usize, usize) -> bool> Pass<'_, '_, K> {
    /// Calls `visit(phase, row in plain, row in at_peaks)` for each sample
    /// of demonstration `m` (the rows counted from the demonstration's
    /// first, `None` where the sample is not the problem's; at least one is
    /// a row), in order; the first error.
    #[inline(always)]
    fn samples(
        &self,
        m: usize,
        mut visit: impl FnMut(f64, Option<usize>, Option<usize>) -> Result<()>,
    ) -> Result<()> {
        let ((a0, a1), (b0, b1)) = (self.plain.ranges[m], self.at_peaks.ranges[m]);
        // The demonstration's phases looked up once, not per sample.
        let (plain_phases, peak_phases) = (self.plain.phases[m], self.at_peaks.phases[m]);
        let (mut ia, mut ib) = (0, 0);
        for j in a0.min(b0)..a1.max(b1) {
            let in_a = (a0..a1).contains(&j);
            let in_b = (b0..b1).contains(&j) && (self.kept)(m, j);
            let (row_a, row_b) = (in_a.then_some(ia), in_b.then_some(ib));
            let phi = match (row_a, row_b) {
                (Some(i), _) => plain_phases[i],
                (None, Some(i)) => peak_phases[i],
                (None, None) => continue,
            };
            visit(phi, row_a, row_b)?;
            ia += usize::from(in_a);
            ib += usize::from(in_b);
        }
        Ok(())
    }

    /// [`Pass::samples`] with each sample's normalised window:
    /// `visit(first, psi, row in plain, row in at_peaks)`.
    #[inline(always)]
    fn run(
        &self,
        m: usize,
        mut visit: impl FnMut(usize, &[f64], Option<usize>, Option<usize>) -> Result<()>,
    ) -> Result<()> {
        let mut psi = vec![0.0; self.basis.window_len()];
        self.samples(m, |phi, row_a, row_b| {
            let first = fast_normalized_window(self.basis, phi, &mut psi)?;
            visit(first, &psi, row_a, row_b)
        })
    }
}

/// The learner's damped fits (`plain`, goal at the baseline; every sample
/// of its ranges) and the switching scheme's (`at_peaks`, goal at the peak
/// level; the samples of its ranges for which `kept(m, j)`, with the
/// targets `peak_targets(m)` per DOF), together, and the `beside` jobs;
/// the two problems' fits and the `beside` results in index order.
///
/// Their samples are nearly the same, so the normal equations are built
/// once, from each phase's Chebyshev moments where the basis has a window
/// quadrature ([`PhaseMoments`], turned into normal equations once all
/// demonstrations are merged), else from the window of kernels around it
/// ([`cyclic_regression::NormalEquations::add_window`]): one Gram matrix
/// over the common samples (with both problems' right-hand sides), one over
/// the samples of only one of them, merged into each problem's. Each
/// demonstration (its at-peak targets, then its sums) is one job of a
/// queue ([`crate::schedule::queue`]) in input order, the `beside` jobs
/// after them, one worker per pool thread taking the next: one fork, and
/// the workers end within about one job of each other. The
/// demonstrations' sums are merged in input order as soon as they and
/// those before them are done (a late first demonstration would hold every
/// merge to the end), so the sums are grouped the same way whatever the
/// number of threads.
/// An exact residual pass ([`cyclic_regression::Residuals`], each window
/// evaluated once for both problems) runs only where the normal equations'
/// own residuals would lose digits
/// ([`cyclic_regression::NormalEquations::gram_residuals_accurate`]). LWR
/// and RLS fit each problem on its own
/// ([`cyclic_regression::fit_multi_windowed`]), the `beside` jobs in
/// parallel with them.
fn damped_fits<'a, R: Send>(
    bases: &LearnerBases,
    regression: &RegressionConfig,
    plain: &DampedSamples<'a>,
    at_peaks: &SampleSet<'a>,
    peak_targets: impl Fn(usize) -> Vec<Vec<f64>> + Sync,
    kept: impl Fn(usize, usize) -> bool + Sync,
    beside: Beside<impl Fn(usize) -> R + Sync>,
) -> Result<(BothFits, Vec<R>)> {
    use cyclic_regression::{NormalEquations, Residuals};
    let (basis, quadrature) = (&bases.steady, bases.steady_quadrature.as_deref());
    let n_demos = plain.samples.ranges.len();
    if regression.mode != cyclic_regression::Mode::Batch {
        let fit = |phases: &[&[f64]], stacked: Vec<Vec<f64>>| {
            let targets: Vec<&[f64]> = stacked.iter().map(Vec::as_slice).collect();
            cyclic_regression::fit_multi_windowed(basis, &phases.concat(), &targets, regression)
        };
        // Each problem on its own, the `beside` jobs beside them.
        let (fits, others) = rayon::join(
            || -> Result<_> {
                let per_demo: Vec<Vec<Vec<f64>>> =
                    (0..n_demos).into_par_iter().map(&peak_targets).collect();
                let peaks_stacked = (0..plain.targets.len())
                    .map(|d| per_demo.iter().flat_map(|t| t[d].iter().copied()).collect())
                    .collect();
                let plain_fits = fit(plain.samples.phases, plain.stacked())?;
                Ok((plain_fits, fit(at_peaks.phases, peaks_stacked)?))
            },
            || (0..beside.len).into_par_iter().map(&beside.job).collect(),
        );
        return Ok((fits?, others));
    }
    let n = basis.n_kernels();
    // One right-hand side per DOF in each problem.
    let (ma, mb) = (plain.targets.len(), plain.targets.len());
    // Each DOF's targets of demonstration `m`, and their row `i`.
    let pieces = |m: usize| -> Vec<&'a [f64]> { plain.targets.iter().map(|t| t[m]).collect() };
    let pass = Pass {
        basis,
        plain: &plain.samples,
        at_peaks,
        kept: &kept,
    };
    // First pass: per demonstration, the common, plain-only and
    // at-peaks-only sums: the phases' moments where the basis has a window
    // quadrature, else the windows' normal equations.
    let (sums, peak_targets, others) = match quadrature {
        Some(quadrature) => {
            let new = || -> Result<[PhaseMoments; 3]> {
                Ok([
                    PhaseMoments::new(quadrature, ma + mb)?,
                    PhaseMoments::new(quadrature, ma)?,
                    PhaseMoments::new(quadrature, mb)?,
                ])
            };
            let accumulate = |m: usize, peaks_m: &[&[f64]]| -> Result<[PhaseMoments; 3]> {
                let (mut f, plain_m, mut sums) = (vec![0.0; ma + mb], pieces(m), new()?);
                // The pass compiled for the widest vectors (the moments'
                // sums are per-lane operations: the same bits).
                cyclic_simd::vectorized(
                    #[inline(always)]
                    || {
                        pass.samples(
                            m,
                            #[inline(always)]
                            |phi, row_a, row_b| {
                                let (center, x) = basis
                                    .window_offset(phi)
                                    .map_err(cyclic_regression::Error::from)?;
                                let rows = (row_a, row_b);
                                add_to_kind(
                                    &mut sums,
                                    rows,
                                    (&plain_m, peaks_m),
                                    &mut f,
                                    #[inline(always)]
                                    |s, f| Ok(s.add(center, x, f)?),
                                )
                            },
                        )
                    },
                )?;
                Ok(sums)
            };
            let (moments, peak_targets, others) =
                demonstrations_in_order(n_demos, &beside, &peak_targets, accumulate, new()?)?;
            let [mut common, mut plain_only, mut peaks_only] = moments;
            let (common, (plain_only, peaks_only)) = rayon::join(
                || common.equations(quadrature),
                || {
                    (
                        plain_only.equations(quadrature),
                        peaks_only.equations(quadrature),
                    )
                },
            );
            ([common?, plain_only?, peaks_only?], peak_targets, others)
        }
        None => {
            let new = || -> Result<[NormalEquations; 3]> {
                Ok([
                    NormalEquations::new(n, ma + mb)?,
                    NormalEquations::new(n, ma)?,
                    NormalEquations::new(n, mb)?,
                ])
            };
            let accumulate = |m: usize, peaks_m: &[&[f64]]| -> Result<[NormalEquations; 3]> {
                let (mut f, plain_m, mut sums) = (vec![0.0; ma + mb], pieces(m), new()?);
                // The pass compiled for the widest vectors (the window's
                // division by its sum and the row copies are per-lane
                // operations: the same bits).
                cyclic_simd::vectorized(
                    #[inline(always)]
                    || {
                        pass.run(
                            m,
                            #[inline(always)]
                            |first, psi, row_a, row_b| {
                                add_to_kind(
                                    &mut sums,
                                    (row_a, row_b),
                                    (&plain_m, peaks_m),
                                    &mut f,
                                    #[inline(always)]
                                    |s, f| Ok(s.add_window(first, psi, f)?),
                                )
                            },
                        )
                    },
                )?;
                Ok(sums)
            };
            demonstrations_in_order(n_demos, &beside, &peak_targets, accumulate, new()?)?
        }
    };
    let [common, plain_only, peaks_only] = sums;
    let solve =
        |range: std::ops::Range<usize>, own: &NormalEquations| -> Result<(Vec<Fit>, bool)> {
            let mut ne = common.select_rhs(range)?;
            ne.merge(own)?;
            let fits = ne.solve(regression)?;
            let accurate = ne.gram_residuals_accurate(&fits);
            Ok((fits, accurate))
        };
    let (plain_solved, peaks_solved) = rayon::join(
        || solve(0..ma, &plain_only),
        || solve(ma..ma + mb, &peaks_only),
    );
    let ((plain_fits, plain_accurate), (peak_fits, peaks_accurate)) =
        (plain_solved?, peaks_solved?);
    if plain_accurate && peaks_accurate {
        return Ok(((plain_fits, peak_fits), others));
    }
    // Second pass, where a fit is so close that the normal equations' own
    // residuals lose digits: per demonstration, the exact residuals of both.
    let residuals = |m: usize| -> Result<[Residuals; 2]> {
        let mut f = vec![0.0; ma + mb];
        let plain_m = pieces(m);
        let peaks_m: Vec<&[f64]> = peak_targets[m].iter().map(Vec::as_slice).collect();
        let mut plain_res = Residuals::new(plain_fits.clone())?;
        let mut peaks_res = Residuals::new(peak_fits.clone())?;
        pass.run(m, |first, psi, row_a, row_b| {
            if let Some(i) = row_a {
                copy_row(&plain_m, i, &mut f[..ma]);
                plain_res.add_window(first, psi, &f[..ma])?;
            }
            if let Some(k) = row_b {
                copy_row(&peaks_m, k, &mut f[ma..]);
                peaks_res.add_window(first, psi, &f[ma..])?;
            }
            Ok(())
        })?;
        Ok([plain_res, peaks_res])
    };
    let per_demo: Vec<[Residuals; 2]> = (0..n_demos)
        .into_par_iter()
        .map(residuals)
        .collect::<Result<_>>()?;
    let mut plain_res = Residuals::new(plain_fits)?;
    let mut peaks_res = Residuals::new(peak_fits)?;
    for [a, b] in per_demo {
        plain_res.merge(a)?;
        peaks_res.merge(b)?;
    }
    Ok(((plain_res.finish(), peaks_res.finish()), others))
}

/// Adds a sample of [`damped_fits`]' pass to the sums of its kind: with
/// `rows` its row in the plain and the at-peaks problem (`None` where it
/// is not that problem's), its targets copied from `targets` (each DOF's
/// pieces of this demonstration, plain then at-peaks) into `f` (plain's
/// first), then `add(sums[kind], its targets)`: the common sums with both
/// problems' targets, or the plain-only or at-peaks-only ones.
#[inline(always)]
fn add_to_kind<T>(
    sums: &mut [T; 3],
    rows: (Option<usize>, Option<usize>),
    (plain, peaks): (&[&[f64]], &[&[f64]]),
    f: &mut [f64],
    mut add: impl FnMut(&mut T, &[f64]) -> Result<()>,
) -> Result<()> {
    let ma = plain.len();
    let [common, plain_only, peaks_only] = sums;
    match rows {
        (Some(i), Some(k)) => {
            copy_row(plain, i, &mut f[..ma]);
            copy_row(peaks, k, &mut f[ma..]);
            add(common, f)
        }
        (Some(i), None) => {
            copy_row(plain, i, &mut f[..ma]);
            add(plain_only, &f[..ma])
        }
        (None, Some(k)) => {
            copy_row(peaks, k, &mut f[ma..]);
            add(peaks_only, &f[ma..])
        }
        (None, None) => Ok(()),
    }
}

/// Row `i` of each DOF's `pieces` (a demonstration's targets) into `out`.
#[inline(always)]
fn copy_row(pieces: &[&[f64]], i: usize, out: &mut [f64]) {
    for (o, t) in out.iter_mut().zip(pieces) {
        *o = t[i];
    }
}

/// The learner's damped fits and the switching scheme's, one per DOF each.
type BothFits = (Vec<Fit>, Vec<Fit>);

/// What one job of [`damped_fits`]' queue leaves: a demonstration's at-peak
/// targets per DOF (its sums are merged as it ends), or a `beside` job's
/// result.
enum Done<R> {
    Demo(Vec<Vec<f64>>),
    Beside(R),
}

/// Sums that [`damped_fits`]' demonstrations are accumulated into and
/// merged in input order.
trait Merge: Sized {
    fn merge_in(&mut self, other: Self) -> Result<()>;
}

impl Merge for cyclic_regression::NormalEquations {
    fn merge_in(&mut self, other: Self) -> Result<()> {
        Ok(self.merge(&other)?)
    }
}

impl Merge for PhaseMoments {
    fn merge_in(&mut self, other: Self) -> Result<()> {
        Ok(self.merge(other)?)
    }
}

/// What [`demonstrations_in_order`] gives back: the three kinds' totals,
/// each demonstration's at-peak targets per DOF, the `beside` results.
type Queued<T, R> = ([T; 3], Vec<Vec<Vec<f64>>>, Vec<R>);

/// [`damped_fits`]' queue: each demonstration (its at-peak targets, then
/// `accumulate`'s sums of its three kinds, merged into `totals` in input
/// order) is one job, taken in input order, the `beside` jobs after them,
/// one worker per pool thread taking the next. Returns the totals (or the
/// first error in input order), the demonstrations' at-peak targets and the
/// `beside` results, in index order.
fn demonstrations_in_order<T: Merge + Send, R: Send>(
    n_demos: usize,
    beside: &Beside<impl Fn(usize) -> R + Sync>,
    peak_targets: &(impl Fn(usize) -> Vec<Vec<f64>> + Sync),
    accumulate: impl Fn(usize, &[&[f64]]) -> Result<[T; 3]> + Sync,
    totals: [T; 3],
) -> Result<Queued<T, R>> {
    // The three kinds' totals: each demonstration's sums merged in input
    // order as soon as it and those before it are done, beside the later
    // demonstrations' jobs (the same merges in the same order, whatever the
    // schedule).
    let in_order = std::sync::Mutex::new(InOrder {
        next: 0,
        done: (0..n_demos).map(|_| None).collect(),
        totals: Ok(totals),
    });
    // Jobs `0..n_demos` are the demonstrations, taken in input order (the
    // merges follow as their prefix completes, instead of all waiting for a
    // late first one), the rest the `beside` jobs.
    let done = crate::schedule::queue(n_demos + beside.len, |k| {
        if k >= n_demos {
            return Done::Beside((beside.job)(k - n_demos));
        }
        let targets = peak_targets(k);
        let peaks_k: Vec<&[f64]> = targets.iter().map(Vec::as_slice).collect();
        let sums = accumulate(k, &peaks_k);
        let mut state = in_order
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        state.done[k] = Some(sums);
        state.merge_ready();
        Done::Demo(targets)
    });
    // In job order: the demonstrations' targets, then the `beside` results.
    let mut targets = Vec::with_capacity(n_demos);
    let mut others = Vec::with_capacity(beside.len);
    for d in done {
        match d {
            Done::Demo(t) => targets.push(t),
            Done::Beside(r) => others.push(r),
        }
    }
    let totals = in_order
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .totals?;
    Ok((totals, targets, others))
}

/// Per-demonstration sums of [`damped_fits`] merged into their totals in
/// demonstration order as they are done.
struct InOrder<T> {
    /// The next demonstration to merge.
    next: usize,
    /// Done and not yet merged, per demonstration.
    done: Vec<Option<Result<[T; 3]>>>,
    /// The totals so far, or the first error in demonstration order.
    totals: Result<[T; 3]>,
}

impl<T: Merge> InOrder<T> {
    /// Merges every done demonstration from `next` on, up to the first
    /// not done.
    fn merge_ready(&mut self) {
        while let Some(sums) = self.done.get_mut(self.next).and_then(Option::take) {
            self.next += 1;
            let Ok(totals) = &mut self.totals else {
                continue;
            };
            let merged = sums.and_then(|sums| {
                for (total, s) in totals.iter_mut().zip(sums) {
                    total.merge_in(s)?;
                }
                Ok(())
            });
            if let Err(e) = merged {
                self.totals = Err(e);
            }
        }
    }
}

/// The window of `basis` at `phi` normalised by its sum, from the fast
/// evaluation ([`VonMisesBasis::fast_window_into`]: each feature within a few
/// ulp of the exact window's, bound in its docs); returns the first kernel.
#[inline(always)]
fn fast_normalized_window(basis: &VonMisesBasis, phi: f64, psi: &mut [f64]) -> Result<usize> {
    let first = basis
        .fast_window_into(phi, psi)
        .map_err(cyclic_regression::Error::from)?;
    // Summed in order, four at a time: `(((s + v0) + v1) + v2) + v3`.
    let mut sum = 0.0;
    let chunks = psi.chunks_exact(4);
    let rest = chunks.remainder();
    for c in chunks {
        sum = sum + c[0] + c[1] + c[2] + c[3];
    }
    for v in rest {
        sum += v;
    }
    for v in psi.iter_mut() {
        *v /= sum;
    }
    Ok(first)
}

/// The start-up fit is always a batch solve (LWR and RLS are options of the
/// steady system).
fn batch(regression: &RegressionConfig) -> RegressionConfig {
    RegressionConfig {
        mode: cyclic_regression::Mode::Batch,
        ..regression.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The normalised window sums its features in order (the bits of a
    /// value-by-value sum and division), at phases across the circle, in
    /// the baseline build and compiled for the widest vectors (as in the
    /// damped fits' pass).
    #[test]
    fn normalized_window_has_the_in_order_sum_bits() {
        for n_kernels in [5, 20, 50] {
            let basis = VonMisesBasis::new(cyclic_basis::BasisConfig {
                n_kernels,
                ..cyclic_basis::BasisConfig::default()
            })
            .unwrap();
            let l = basis.window_len();
            let (mut psi, mut wide, mut raw) = (vec![0.0; l], vec![0.0; l], vec![0.0; l]);
            for step in 0..400 {
                let phi = f64::from(step) * 0.0173 - 1.0;
                let first = cyclic_simd::Dispatch::baseline()
                    .run(|| fast_normalized_window(&basis, phi, &mut psi))
                    .unwrap();
                let wide_first = cyclic_simd::vectorized(
                    #[inline(always)]
                    || fast_normalized_window(&basis, phi, &mut wide),
                )
                .unwrap();
                assert_eq!(basis.fast_window_into(phi, &mut raw).unwrap(), first);
                assert_eq!(wide_first, first);
                let mut sum = 0.0;
                for v in &raw {
                    sum += v;
                }
                for ((p, w), r) in psi.iter().zip(&wide).zip(&raw) {
                    assert_eq!(p.to_bits(), (r / sum).to_bits(), "phi {phi}");
                    assert_eq!(w.to_bits(), (r / sum).to_bits(), "phi {phi}");
                }
            }
        }
    }

    /// The damped fits from the phases' moments agree with those from the
    /// windows (the path of bases without a quadrature) to rounding, for
    /// two demonstrations whose two problems share most samples.
    #[test]
    fn damped_fits_from_moments_match_the_windows() {
        let with = LearnerBases::new(&LearnerConfig::default()).unwrap();
        assert!(with.steady_quadrature.is_some());
        let without = LearnerBases {
            steady_quadrature: None,
            ..with.clone()
        };
        let lengths = [2300_usize, 1900];
        let phases: Vec<Vec<f64>> = lengths
            .iter()
            .map(|&n| (0..n).map(|j| 0.4 + 0.0163 * j as f64).collect())
            .collect();
        // Low harmonics plus components 50 kernels cannot follow (so the
        // normal equations' own residuals are used, with the moments'
        // target statistics, not recomputed from windows).
        let target = |d: usize, phi: f64| {
            (phi + d as f64).sin()
                + 0.3 * (3.0 * phi).cos()
                + 0.05 * (61.0 * phi).sin()
                + 0.02 * (173.0 * phi + d as f64).cos()
        };
        let stacks: Vec<Vec<Vec<f64>>> = (0..2)
            .map(|d| {
                phases
                    .iter()
                    .zip(&lengths)
                    .map(|(p, &n)| p[..n - 200].iter().map(|&phi| target(d, phi)).collect())
                    .collect()
            })
            .collect();
        let pieces: Vec<Vec<&[f64]>> = stacks
            .iter()
            .map(|demos| demos.iter().map(Vec::as_slice).collect())
            .collect();
        let phase_slices: Vec<&[f64]> = phases
            .iter()
            .zip(&lengths)
            .map(|(p, &n)| &p[..n - 200])
            .collect();
        // The plain problem ends earlier, the switching one starts later and
        // leaves out a stretch: all three kinds of sums have samples.
        let ranges: Vec<(usize, usize)> = lengths.iter().map(|&n| (0, n - 200)).collect();
        let peak_ranges: Vec<(usize, usize)> = lengths.iter().map(|&n| (150, n)).collect();
        let kept = |_m: usize, j: usize| !(700..760).contains(&j);
        let peak_phases: Vec<Vec<f64>> = phases
            .iter()
            .zip(&peak_ranges)
            .map(|(p, &(a, b))| (a..b).filter(|&j| kept(0, j)).map(|j| p[j]).collect())
            .collect();
        let peak_slices: Vec<&[f64]> = peak_phases.iter().map(Vec::as_slice).collect();
        let plain = DampedSamples {
            samples: SampleSet {
                ranges: &ranges,
                phases: &phase_slices,
            },
            targets: &pieces,
        };
        let at_peaks = SampleSet {
            ranges: &peak_ranges,
            phases: &peak_slices,
        };
        let peak_targets = |m: usize| -> Vec<Vec<f64>> {
            (0..2)
                .map(|d| {
                    peak_phases[m]
                        .iter()
                        .map(|&phi| 2.0 * target(d, phi) - 0.5)
                        .collect()
                })
                .collect()
        };
        let fits = |bases: &LearnerBases| {
            damped_fits(
                bases,
                &RegressionConfig::default(),
                &plain,
                &at_peaks,
                peak_targets,
                kept,
                Beside {
                    len: 0,
                    job: |_| (),
                },
            )
            .unwrap()
            .0
        };
        let ((plain_a, peaks_a), (plain_b, peaks_b)) = (fits(&with), fits(&without));
        for (a, b) in plain_a
            .iter()
            .chain(&peaks_a)
            .zip(plain_b.iter().chain(&peaks_b))
        {
            let scale = b.weights.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
            for (wa, wb) in a.weights.iter().zip(&b.weights) {
                assert!((wa - wb).abs() <= 1e-10 * scale, "{wa} vs {wb}");
            }
            let (da, db) = (&a.diagnostics, &b.diagnostics);
            assert_eq!(da.samples, db.samples);
            assert!(
                da.r_squared < 0.9999,
                "a fit the basis cannot make exact: {da:?}"
            );
            assert!(
                (da.r_squared - db.r_squared).abs() < 1e-10,
                "{da:?} vs {db:?}"
            );
            let rms = (da.residual_rms - db.residual_rms).abs();
            assert!(rms < 1e-8 * db.residual_rms, "{da:?} vs {db:?}");
        }
    }

    #[test]
    fn first_handover_waits_for_onset() {
        // At rest (noise below threshold), then moving down, then back up.
        let v = [0.001, -0.001, 0.002, -0.5, -1.0, -0.4, 0.3, 1.0];
        assert_eq!(first_handover(&v, 0.0, 0.1), Some((6, Kind::Valley)));
        let v = [0.0, 0.5, 1.0, -0.2];
        assert_eq!(first_handover(&v, 0.0, 0.1), Some((3, Kind::Peak)));
        assert_eq!(first_handover(&[0.0, 0.01], 0.0, 0.1), None);
        // A moving goal: the detrended velocity counts.
        let v = [0.3, 0.8, 0.31, 0.29];
        assert_eq!(first_handover(&v, 0.3, 0.1), Some((3, Kind::Peak)));
    }
}
