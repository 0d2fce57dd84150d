//! Learning a model from demonstrations (paper Sections II-III).
//!
//! For every sample $j$ of every demonstration, with the instantaneous phase
//! $\varphi_j$, time constant $\tau_j = T_j / 2\pi$, smoothed position,
//! velocity and acceleration $y_j, \dot y_j, \ddot y_j$, baseline $g$ and
//! instantaneous amplitude $A_j$ of the coordinate, the target of the
//! forcing term is the inverse of eq. 2,
//!
//! $$f_j = \frac{\tau_j^2 \ddot y_j - \alpha (\beta (g - y_j) - \tau_j \dot y_j)}{A_j},$$
//!
//! and the weights solve one least-squares problem over the samples of all
//! demonstrations stacked (eq. 4-5):
//! $\min_w \sum_j (f_j - \sum_i w_i \bar\psi_i(\varphi_j))^2$.

use cyclic_dynamics::{DampedSystem, TransformationSystem};
use cyclic_phase::PhaseMethod;
use cyclic_signal::{Analysis, Trajectory, line_fit};
use rayon::prelude::*;

use crate::config::{BaselineMode, LearnerConfig};
use crate::error::{Error, Result};
use crate::model::{DemoSummary, DofModel, GoalChange, Model, ModelParts, PeriodStats};
use crate::prepare::{SetAnalysis, analyze_set};

/// Fewest samples per cycle of the demonstrations' mean period that a model
/// is learned from: below it the cycles are noise, and semi-implicit Euler at
/// the demonstrations' step (`omega dt > 1.5`) would not be stable.
pub const MIN_SAMPLES_PER_CYCLE: f64 = 4.0;

/// Learns [`Model`]s with a validated [`LearnerConfig`].
///
/// ```no_run
/// use cyclic_dmp::{Learner, LearnerConfig, ReproductionSpec};
/// use cyclic_dmp::signal::{CsvOptions, Trajectory};
/// let demos: Vec<Trajectory> = (1..=7)
///     .map(|k| Trajectory::from_csv_path(format!("fixtures/painting/demo_{k:02}.csv"), &CsvOptions::default()))
///     .collect::<Result<_, _>>()?;
/// let model = Learner::new(LearnerConfig::default())?.fit(&demos)?;
/// let out = model.reproduce(&ReproductionSpec { period: Some(3.773), ..Default::default() })?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Learner {
    cfg: LearnerConfig,
    system: DampedSystem,
    /// The bases' tables, built once.
    bases: crate::switching::LearnerBases,
}

/// The learning range and time constants of one demonstration.
struct Window {
    start: usize,
    end: usize,
    tau: Vec<f64>,
}

impl Learner {
    /// Validates the configuration and builds the learner.
    pub fn new(cfg: LearnerConfig) -> Result<Self> {
        cfg.validate()?;
        cfg.regression.validate()?;
        let bases = crate::switching::LearnerBases::new(&cfg)?;
        let system = DampedSystem::new(cfg.alpha, cfg.beta)?;
        // The other sub-configurations are validated by their constructors in `analyze`.
        cyclic_signal::Analyzer::new(cfg.analysis.clone())?;
        cyclic_phase::PhaseEstimator::new(cfg.phase.clone())?;
        Ok(Self { cfg, system, bases })
    }

    /// The configuration.
    pub fn config(&self) -> &LearnerConfig {
        &self.cfg
    }

    /// Analyses the demonstrations (smoothing, extrema, phase) without learning.
    pub fn analyze(&self, demos: &[Trajectory]) -> Result<SetAnalysis> {
        crate::schedule::on_pool(|| {
            analyze_set(
                demos,
                &self.cfg.analysis,
                &self.cfg.phase,
                self.cfg.reference.as_deref(),
            )
        })
    }

    /// Learns a model from demonstrations of different lengths.
    pub fn fit(&self, demos: &[Trajectory]) -> Result<Model> {
        crate::schedule::on_pool(|| {
            let set = self.analyze(demos)?;
            self.fit_analyzed(&set)
        })
    }

    /// Learns one model per demonstration set (several skills at once), in
    /// parallel over the sets on the current rayon pool; the results come
    /// back in input order and are bit-identical to calling [`Learner::fit`]
    /// on each set, whatever the number of threads (every float reduction
    /// stays inside one set's sequential fit).
    pub fn fit_many(&self, sets: &[Vec<Trajectory>]) -> Vec<Result<Model>> {
        sets.par_iter().map(|demos| self.fit(demos)).collect()
    }

    /// Learns a model from an analysis made by [`Learner::analyze`].
    pub fn fit_analyzed(&self, set: &SetAnalysis) -> Result<Model> {
        crate::schedule::on_pool(|| self.fit_analyzed_on_pool(set))
    }

    /// [`Learner::fit_analyzed`] on a thread of the rayon pool.
    fn fit_analyzed_on_pool(&self, set: &SetAnalysis) -> Result<Model> {
        // The period statistics, the time step, the windows and the
        // switching scheme's periods side by side; the errors in the order
        // the checks were written.
        let ((period, dt), (windows, periods)) = rayon::join(
            || rayon::join(|| period_stats(set), || median_dt(set)),
            || {
                (0..set.demos.len())
                    .into_par_iter()
                    .map(|m| (self.window(set, m), crate::switching::median_period(set, m)))
                    .unzip::<_, _, Vec<_>, Vec<_>>()
            },
        );
        if period.mean.is_nan() || period.mean < MIN_SAMPLES_PER_CYCLE * dt {
            return Err(Error::UnresolvedPeriod {
                period: period.mean,
                dt,
                samples_per_cycle: period.mean / dt,
                required: MIN_SAMPLES_PER_CYCLE,
            });
        }
        let n_dofs = set.names.len();
        let windows: Vec<Window> = windows.into_iter().collect::<Result<_>>()?;

        // Each demonstration's phases over its window, in place.
        let phases: Vec<&[f64]> = set
            .demos
            .iter()
            .zip(&windows)
            .map(|(demo, w)| &demo.phase.phase[w.start..w.end])
            .collect();
        // Per DOF: its envelope medians and changes, its baseline choice,
        // its targets per demonstration.
        let dofs = self.dof_work(set, &windows, &periods);
        let mut modes = Vec::with_capacity(n_dofs);
        let mut all_changes = Vec::with_capacity(n_dofs);
        let mut pieces = Vec::with_capacity(n_dofs);
        let mut per_dof_demos = Vec::with_capacity(n_dofs);
        for w in dofs {
            modes.push(w.mode);
            all_changes.push(w.changes);
            pieces.push(w.pieces);
            per_dof_demos.push(w.dof_demos);
        }
        // Baseline/amplitude changes of non-translating coordinates: the goal
        // follows the segment baseline.
        let changes: Vec<&[Vec<crate::changes::DemoChange>]> = (0..n_dofs)
            .map(|d| goal_changes(modes[d], &all_changes[d]))
            .collect();
        let mut per_dof: Vec<DofTargets> = pieces
            .iter()
            .zip(&modes)
            .map(|(pieces, &mode)| DofTargets::of(pieces, mode == BaselineMode::Line))
            .collect();
        let lines: Vec<Vec<Option<(f64, f64)>>> = per_dof
            .iter_mut()
            .map(|t| std::mem::take(&mut t.lines))
            .collect();
        // Each DOF's targets as its demonstrations' pieces (not joined).
        let targets: Vec<Vec<&[f64]>> = pieces
            .iter()
            .map(|pieces| pieces.iter().map(|p| p.targets.as_slice()).collect())
            .collect();
        // The damped model is fitted with the switching plan's damped
        // system, over nearly the same samples.
        let ranges: Vec<(usize, usize)> = windows.iter().map(|w| (w.start, w.end)).collect();
        let plain = crate::switching::DampedSamples {
            samples: crate::switching::SampleSet {
                ranges: &ranges,
                phases: &phases,
            },
            targets: &targets,
        };
        let (plan, fits) = crate::switching::learn_plan(
            set,
            (&self.cfg, &self.bases),
            &lines,
            &all_changes,
            &plain,
            &periods,
            &per_dof_demos,
        )?;

        let m = set.demos.len() as f64;
        let dofs = fits
            .into_iter()
            .enumerate()
            .map(|(d, fit)| DofModel {
                name: set.names[d].clone(),
                weights: fit.weights,
                goal: match changes[d].first() {
                    Some(first) => first.iter().map(|c| c.old_baseline).sum::<f64>() / m,
                    None => per_dof[d].goal_sum / m,
                },
                goal_per_cycle: per_dof[d].per_cycle_sum / m,
                goal_steps: modes[d] == BaselineMode::CycleMedian,
                changes: changes[d]
                    .iter()
                    .map(|c| GoalChange {
                        at_phase: c
                            .iter()
                            .enumerate()
                            .map(|(k, e)| set.demos[k].phase.phase[e.index])
                            .sum::<f64>()
                            / m,
                        goal: c.iter().map(|e| e.new_baseline).sum::<f64>() / m,
                        amplitude: c.iter().map(|e| e.new_amplitude).sum::<f64>() / m,
                    })
                    .collect(),
                amplitude: match changes[d].first() {
                    Some(first) => first.iter().map(|c| c.old_amplitude).sum::<f64>() / m,
                    None => per_dof[d].amplitude_sum / m,
                },
                initial_position: set
                    .demos
                    .iter()
                    .map(|s| s.coordinates[d].position[0])
                    .sum::<f64>()
                    / m,
                initial_velocity: set
                    .demos
                    .iter()
                    .map(|s| s.coordinates[d].velocity[0])
                    .sum::<f64>()
                    / m,
                fit: fit.diagnostics,
            })
            .collect();
        Model::from_parts(ModelParts {
            config: self.cfg.clone(),
            reference: set.names[set.reference].clone(),
            period,
            dt,
            longest_duration: set
                .demos
                .iter()
                .map(|d| d.t[d.t.len() - 1] - d.t[0])
                .fold(0.0, f64::max),
            // Unwrapped, on the demonstrations' branch: moving goals and changes
            // are indexed by it.
            initial_phase: set.mean_initial_phase,
            valley_phase: set.valley_phase,
            phase_map: set.map.clone(),
            dofs,
            plan,
            demos: demo_summaries(set),
        })
    }

    /// Each DOF's part of learning before the damped fits, on two queues of
    /// one job per DOF and demonstration ([`crate::schedule::queue`]):
    /// first its envelope median over the demonstration's window and, for
    /// the automatic choice, its line through the peaks (and the first
    /// demonstration's baseline/amplitude changes); then per DOF the changes
    /// every demonstration shares (the first demonstration's decide whether
    /// the others' are needed) and the baseline choice; then its targets and
    /// switching data per demonstration. Every value comes from the same
    /// inputs as one DOF at a time would, collected in DOF and demonstration
    /// order. (The jobs take 10-20 us each: nested parallel loops over the
    /// DOFs and demonstrations left a thread asleep at each DOF's choice.)
    fn dof_work<'s>(
        &self,
        set: &'s SetAnalysis,
        windows: &[Window],
        periods: &[f64],
    ) -> Vec<DofWork<'s>> {
        let (n_dofs, n_demos) = (set.names.len(), set.demos.len());
        let first_pass = crate::schedule::queue(n_dofs * n_demos, |k| {
            let (d, m) = (k / n_demos, k % n_demos);
            let median = envelope_median(&set.demos[m].coordinates[d], &windows[m]);
            let line = (self.cfg.baseline == BaselineMode::Auto)
                .then(|| drifting_line(set, &windows[m], d, m, median));
            let first = (m == 0).then(|| crate::changes::changes_of(set, d, 0));
            (first, median, line)
        });
        let mut first_pass = first_pass.into_iter();
        let choices: Vec<DofChoice> = (0..n_dofs)
            .map(|d| {
                let mut first = Vec::new();
                let mut medians = Vec::with_capacity(n_demos);
                let mut lines = Vec::with_capacity(n_demos);
                for (changes, median, line) in first_pass.by_ref().take(n_demos) {
                    // Only the first demonstration's job finds its changes.
                    if let Some(changes) = changes {
                        first = changes;
                    }
                    medians.push(median);
                    lines.extend(line);
                }
                let changes = crate::changes::consistent_after_first(set, d, first);
                let (mode, chosen) = self.baseline_mode(!changes.is_empty(), lines);
                // The chosen lines, one per demonstration where the choice
                // took them.
                let mut chosen = chosen.into_iter();
                DofChoice {
                    mode,
                    changes,
                    medians,
                    chosen: (0..n_demos).map(|_| chosen.next()).collect(),
                }
            })
            .collect();
        let onset = self.cfg.switching.schedule.onset_fraction;
        let second_pass = crate::schedule::queue(n_dofs * n_demos, |k| {
            let (d, m) = (k / n_demos, k % n_demos);
            let c = &choices[d];
            let job = DofJob {
                d,
                mode: c.mode,
                changes: goal_changes(c.mode, &c.changes),
                median: c.medians[m],
            };
            let p = self.demo_targets(set, m, &windows[m], &job, c.chosen[m].as_ref());
            let line = (c.mode == BaselineMode::Line).then_some((p.intercept, p.per_cycle));
            let a = &set.demos[m].coordinates[d];
            let dd = crate::switching::dof_demo(a, periods[m], onset, line, p.amplitude);
            (p, dd)
        });
        let mut second_pass = second_pass.into_iter();
        choices
            .into_iter()
            .map(|c| {
                let (pieces, dof_demos) = second_pass.by_ref().take(n_demos).unzip();
                DofWork {
                    mode: c.mode,
                    changes: c.changes,
                    pieces,
                    dof_demos,
                }
            })
            .collect()
    }

    /// The damped targets of one DOF over demonstration `m`'s window `w`,
    /// with the values its model keeps. `chosen`: the automatic choice's
    /// line for it, if it chose lines.
    fn demo_targets(
        &self,
        set: &SetAnalysis,
        m: usize,
        w: &Window,
        job: &DofJob<'_>,
        chosen: Option<&LinePath>,
    ) -> DemoTargets {
        let d = job.d;
        let demo = &set.demos[m];
        let phase = &demo.phase.phase;
        let a = &demo.coordinates[d];
        let own: LinePath;
        let (path, amplitude) = match chosen {
            Some((path, amplitude)) => (path, amplitude.as_slice()),
            None => {
                let path = goal_path(set, m, d, w, job.mode);
                let amplitude = amplitude_of(a, phase, w, &path, job.median);
                own = (path, amplitude);
                (&own.0, own.1.as_slice())
            }
        };
        let r = set.reference_of(m);
        // An exact-length collection: no capacity test per sample.
        let targets = (w.start..w.end)
            .enumerate()
            .map(|(k, j)| {
                let tau = w.tau[k];
                let (g, gd) = match job.mode {
                    BaselineMode::CycleMedian if k < path.median.len() => (path.median[k], 0.0),
                    _ if !job.changes.is_empty() => (segment_baseline(job.changes, m, j), 0.0),
                    _ => (path.at(phase[j]), path.per_cycle / r.period[j]),
                };
                let f =
                    self.system
                        .target(a.position[j], a.velocity[j], a.acceleration[j], g, gd, tau);
                f / amplitude[k]
            })
            .collect();
        DemoTargets {
            targets,
            intercept: path.intercept,
            per_cycle: path.per_cycle,
            amplitude: mean(amplitude),
        }
    }

    /// The baseline mode of a DOF: the configured one, or for
    /// [`BaselineMode::Auto`]: constant with segment steps where every
    /// demonstration shows the same baseline/amplitude changes (`changes`),
    /// a line through the peaks where the peaks drift by more than a quarter
    /// amplitude in every demonstration, else constant. `lines`: for
    /// [`BaselineMode::Auto`], each demonstration's line through the peaks,
    /// its amplitudes and whether it drifts ([`drifting_line`]). When it
    /// chooses the lines, they come back, one per demonstration (else none).
    fn baseline_mode(
        &self,
        changes: bool,
        lines: Vec<(LinePath, bool)>,
    ) -> (BaselineMode, Vec<LinePath>) {
        match self.cfg.baseline {
            // A baseline/amplitude change is not a translation.
            BaselineMode::Auto if changes => (BaselineMode::Constant, Vec::new()),
            BaselineMode::Auto if lines.iter().all(|(_, drifts)| *drifts) => (
                BaselineMode::Line,
                lines.into_iter().map(|(line, _)| line).collect(),
            ),
            BaselineMode::Auto => (BaselineMode::Constant, Vec::new()),
            mode => (mode, Vec::new()),
        }
    }

    /// Samples of demonstration `m` that learning uses: from the reference's
    /// first extremum after motion onset (the start-up half-cycle from rest
    /// bunches samples at one phase and is the start-up system's job) to the
    /// last sample not touched by the smoother's end effects.
    fn window(&self, set: &SetAnalysis, m: usize) -> Result<Window> {
        let demo = &set.demos[m];
        let r = set.reference_of(m);
        let cycles = set.moving_periods(m).len();
        if cycles < self.cfg.min_cycles {
            return Err(Error::TooFewCycles {
                demo: m,
                source_name: demo.source.clone(),
                reference: set.names[set.reference].clone(),
                found: cycles,
                required: self.cfg.min_cycles,
            });
        }
        let onset = demo.phase.diagnostics.onset;
        let first = r
            .peaks
            .iter()
            .chain(&r.valleys)
            .map(|e| e.index)
            .filter(|&i| i >= onset)
            .min()
            .unwrap_or(onset);
        let n = demo.t.len();
        let end = n
            .saturating_sub(r.smoothing.window_samples.div_ceil(2))
            .max(first + 1)
            .min(n);
        let tau = match (set.method, demo.phase.diagnostics.omega) {
            (PhaseMethod::Constant, Some(omega)) => vec![1.0 / omega; end - first],
            _ => r.period[first..end]
                .iter()
                .map(|p| p / std::f64::consts::TAU)
                .collect(),
        };
        Ok(Window {
            start: first,
            end,
            tau,
        })
    }
}

/// A goal path and the per-sample amplitudes about it ([`amplitude_of`]).
type LinePath = (GoalPath, Vec<f64>);

/// The line through the peaks of DOF `d` in demonstration `m` (window
/// `w`, envelope median `median`: [`envelope_median`]), its amplitudes,
/// and whether it drifts: its rise over the demonstration's cycles
/// exceeds a quarter of its mean amplitude.
fn drifting_line(
    set: &SetAnalysis,
    w: &Window,
    d: usize,
    m: usize,
    median: f64,
) -> (LinePath, bool) {
    let line = goal_path(set, m, d, w, BaselineMode::Line);
    let a = &set.demos[m].coordinates[d];
    let phase = &set.demos[m].phase.phase;
    let amplitudes = amplitude_of(a, phase, w, &line, median);
    let amplitude = mean(&amplitudes);
    let cycles = set.moving_periods(m).len().max(1) as f64;
    let drifts = (line.per_cycle * cycles).abs() > 0.25 * amplitude;
    ((line, amplitudes), drifts)
}

/// What one DOF's target pass over a demonstration needs besides the set
/// and the window.
struct DofJob<'a> {
    d: usize,
    mode: BaselineMode,
    /// The changes its goal follows (empty unless the mode is constant).
    changes: &'a [Vec<crate::changes::DemoChange>],
    /// Its envelope median in the demonstration.
    median: f64,
}

/// The baseline/amplitude changes a DOF's goal follows: all of them for a
/// constant baseline (segment steps), none for a moving one.
fn goal_changes(
    mode: BaselineMode,
    changes: &[Vec<crate::changes::DemoChange>],
) -> &[Vec<crate::changes::DemoChange>] {
    match mode {
        BaselineMode::Constant => changes,
        _ => &[],
    }
}

/// One DOF's part of learning before the damped fits ([`Learner::dof_work`]).
struct DofWork<'s> {
    mode: BaselineMode,
    /// The baseline/amplitude changes every demonstration shows.
    changes: Vec<Vec<crate::changes::DemoChange>>,
    /// Its targets per demonstration.
    pieces: Vec<DemoTargets>,
    /// Its switching data per demonstration.
    dof_demos: Vec<crate::switching::DofDemo<'s>>,
}

/// One DOF's baseline choice in [`Learner::dof_work`], with what its
/// second pass reads.
struct DofChoice {
    mode: BaselineMode,
    changes: Vec<Vec<crate::changes::DemoChange>>,
    /// Its envelope median per demonstration.
    medians: Vec<f64>,
    /// The automatic choice's line per demonstration, where it chose lines.
    chosen: Vec<Option<LinePath>>,
}

/// One DOF's damped targets over one demonstration's window, and the values
/// its model keeps.
struct DemoTargets {
    targets: Vec<f64>,
    intercept: f64,
    per_cycle: f64,
    /// Mean amplitude over the window.
    amplitude: f64,
}

/// The per-demonstration values one DOF's model keeps, over every
/// demonstration.
struct DofTargets {
    /// Lines through the peaks (for [`BaselineMode::Line`]), per demonstration.
    lines: Vec<Option<(f64, f64)>>,
    goal_sum: f64,
    per_cycle_sum: f64,
    amplitude_sum: f64,
}

impl DofTargets {
    /// From the pieces of one DOF, in demonstration order; `line`: whether
    /// its goal is the line through the peaks ([`BaselineMode::Line`]).
    fn of(pieces: &[DemoTargets], line: bool) -> Self {
        let mut out = Self {
            lines: Vec::with_capacity(pieces.len()),
            goal_sum: 0.0,
            per_cycle_sum: 0.0,
            amplitude_sum: 0.0,
        };
        for p in pieces {
            out.lines.push(line.then_some((p.intercept, p.per_cycle)));
            out.goal_sum += p.intercept;
            out.per_cycle_sum += p.per_cycle;
            out.amplitude_sum += p.amplitude;
        }
        out
    }
}

/// How a coordinate's goal moves with the phase: `g(phi) = intercept +
/// per_cycle * phi / (2 pi)`; for the per-cycle median, also the per-sample
/// medians over the window.
#[derive(Default)]
struct GoalPath {
    intercept: f64,
    per_cycle: f64,
    median: Vec<f64>,
    /// `g - m`: how far the goal lies above the coordinate's mid-level (the
    /// amplitude for a line through the peaks found from the trend, else 0).
    above_mid: f64,
}

impl GoalPath {
    fn at(&self, phi: f64) -> f64 {
        self.intercept + self.per_cycle * phi / std::f64::consts::TAU
    }
}

/// The baseline of the segment sample `j` of demonstration `m` lies in.
fn segment_baseline(changes: &[Vec<crate::changes::DemoChange>], m: usize, j: usize) -> f64 {
    let mut level = changes[0][m].old_baseline;
    for c in changes {
        if j >= c[m].index {
            level = c[m].new_baseline;
        }
    }
    level
}

/// The goal path of DOF `d` in demonstration `m` (DESIGN.md, "Translation"):
/// constant at the mean midline; a line through the DOF's peaks against the
/// cycle count `phi / 2 pi` of the shared phase; or the per-cycle median
/// (the paper's rejected alternative), with a staircase line through it.
///
/// A coordinate that translates faster than it oscillates
/// (`|y'_trend| > omega A`) has no peaks of its own: its line through the
/// peaks is then the least-squares line of the position against the cycle
/// count, raised by the amplitude `sqrt(2)` x the residual RMS (a sinusoid's
/// peaks lie `A` above its mid-line).
fn goal_path(set: &SetAnalysis, m: usize, d: usize, w: &Window, mode: BaselineMode) -> GoalPath {
    let a = &set.demos[m].coordinates[d];
    let phase = &set.demos[m].phase.phase;
    let constant = GoalPath {
        intercept: baseline(a, w),
        per_cycle: 0.0,
        median: Vec::new(),
        above_mid: 0.0,
    };
    match mode {
        BaselineMode::Constant | BaselineMode::Auto => constant,
        BaselineMode::Line => {
            let onset = set.demos[m].phase.diagnostics.onset;
            let peaks: Vec<(f64, f64)> = a
                .peaks
                .iter()
                .filter(|p| p.index > onset && p.index < phase.len())
                .map(|p| (phase[p.index] / std::f64::consts::TAU, p.value))
                .collect();
            // Fewer peaks than half the strokes: the coordinate's own
            // extrema do not mark its cycles.
            if peaks.len() < 2 || 2 * peaks.len() < set.moving_peaks_iter(m).count() {
                return trend_line(a, phase, w);
            }
            let (intercept, per_cycle) = line_fit(peaks.iter().copied());
            GoalPath {
                intercept,
                per_cycle,
                median: Vec::new(),
                above_mid: 0.0,
            }
        }
        BaselineMode::CycleMedian => {
            if a.peaks.len() < 2 {
                return constant;
            }
            let median = a.per_cycle_median()[w.start..w.end].to_vec();
            let (intercept, per_cycle) = line_fit((w.start..w.end).map(|j| {
                (
                    (phase[j] / std::f64::consts::TAU).floor(),
                    median[j - w.start],
                )
            }));
            GoalPath {
                intercept,
                per_cycle,
                median,
                above_mid: 0.0,
            }
        }
    }
}

/// The peak line of a coordinate from its trend: the least-squares line of
/// the position against the cycle count over the window, raised by the
/// amplitude `sqrt(2) RMS(residual)`.
fn trend_line(a: &Analysis, phase: &[f64], w: &Window) -> GoalPath {
    let cycles = |j: usize| phase[j] / std::f64::consts::TAU;
    let (mid, per_cycle) = line_fit((w.start..w.end).map(|j| (cycles(j), a.position[j])));
    let residual = rms((w.start..w.end).map(|j| a.position[j] - (mid + per_cycle * cycles(j))));
    let amplitude = std::f64::consts::SQRT_2 * residual;
    GoalPath {
        intercept: mid + amplitude,
        per_cycle,
        median: Vec::new(),
        above_mid: amplitude,
    }
}

/// The coordinate's baseline over the window: the mean of its midline (the
/// centre between its peak and valley envelopes).
fn baseline(a: &Analysis, w: &Window) -> f64 {
    mean(&a.midline[w.start..w.end])
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v * v, n + 1));
    if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
}

/// Per-sample amplitude over the window: the coordinate's own instantaneous
/// amplitude, floored at a quarter of its median so that the envelope's
/// extrapolation at the ends of a translating coordinate cannot blow the
/// targets up. Where the coordinate's own envelope does not describe it
/// (fewer than two peaks, or a median envelope below a tenth of the
/// amplitude `sqrt(2) RMS(y - m)` about the goal path's mid-line `m`),
/// that RMS amplitude is used instead, so targets stay finite and scaled.
/// `median` is the envelope's [`envelope_median`].
fn amplitude_of(a: &Analysis, phase: &[f64], w: &Window, path: &GoalPath, median: f64) -> Vec<f64> {
    let own = &a.amplitude[w.start..w.end];
    let position = &a.position[w.start..w.end];
    let phase = &phase[w.start..w.end];
    let about_mid = position
        .iter()
        .zip(phase)
        .map(|(&y, &phi)| y - (path.at(phi) - path.above_mid));
    let spread = std::f64::consts::SQRT_2 * rms(about_mid);
    if a.peaks.len() >= 2 && median.is_finite() && median > 0.1 * spread {
        // Each value on its own: the same maxima in wide vectors.
        return cyclic_simd::vectorized(
            #[inline(always)]
            || own.iter().map(|v| v.max(0.25 * median)).collect(),
        );
    }
    let floor = 1e-9 * path.intercept.abs().max(1.0);
    vec![spread.max(floor); w.end - w.start]
}

/// The upper median of the coordinate's envelope over the window, as a
/// total-order sort would place it (0 for an empty window).
fn envelope_median(a: &Analysis, w: &Window) -> f64 {
    crate::prepare::upper_median(&a.amplitude[w.start..w.end]).unwrap_or(0.0)
}

fn mean(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        x.iter().sum::<f64>() / x.len() as f64
    }
}

fn period_stats(set: &SetAnalysis) -> PeriodStats {
    let per_demo: Vec<Vec<f64>> = (0..set.demos.len())
        .map(|m| set.reference_of(m).peak_periods())
        .collect();
    let all = per_demo.iter().flatten().copied();
    let min = all.clone().fold(f64::INFINITY, f64::min);
    let max = all.fold(0.0, f64::max);
    let per_demo: Vec<f64> = per_demo.iter().map(|p| mean(p)).collect();
    PeriodStats {
        mean: mean(&per_demo),
        min,
        max,
        per_demo,
    }
}

fn median_dt(set: &SetAnalysis) -> f64 {
    let steps: usize = set.demos.iter().map(|d| d.t.len().saturating_sub(1)).sum();
    let mut dt = Vec::with_capacity(steps);
    for d in &set.demos {
        dt.extend(d.t.windows(2).map(|w| w[1] - w[0]));
    }
    // Time stamps written with a few decimals give steps like
    // 0.009999999999999787; keep 12 significant digits.
    let raw = crate::prepare::upper_median(&dt).unwrap_or(f64::NAN);
    let scale = 10f64.powi(11 - raw.log10().floor() as i32);
    (raw * scale).round() / scale
}

fn demo_summaries(set: &SetAnalysis) -> Vec<DemoSummary> {
    set.demos
        .iter()
        .enumerate()
        .map(|(m, d)| {
            let periods = set.moving_periods(m);
            // Learning needs at least one cycle, so both are set; 0 marks none.
            let min_period = periods.iter().copied().reduce(f64::min).unwrap_or(0.0);
            let max_period = periods.iter().copied().reduce(f64::max).unwrap_or(0.0);
            DemoSummary {
                source: d.source.clone(),
                samples: d.t.len(),
                duration: d.t[d.t.len() - 1] - d.t[0],
                cycles: periods.len(),
                repairs: d.phase.diagnostics.repairs,
                circularity: d.phase.diagnostics.circularity,
                min_period,
                max_period,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn painting() -> Vec<Trajectory> {
        crate::prepare::tests::fixture_demos("painting")
    }

    fn bytes(models: Vec<Result<Model>>) -> Vec<Vec<u8>> {
        models
            .into_iter()
            .map(|m| rmp_serde::to_vec_named(&m.unwrap()).unwrap())
            .collect()
    }

    /// The amplitudes about a goal path and the median time step are the
    /// sample-by-sample index forms' values, to the bit, on every DOF and
    /// demonstration of the painting set, for the constant and the line
    /// goal.
    #[test]
    fn slice_passes_give_the_index_forms_bits() {
        let learner = Learner::new(LearnerConfig::default()).unwrap();
        let set = learner.analyze(&painting()).unwrap();
        for m in 0..set.demos.len() {
            let w = learner.window(&set, m).unwrap();
            let phase = &set.demos[m].phase.phase;
            for d in 0..set.names.len() {
                let a = &set.demos[m].coordinates[d];
                let median = envelope_median(a, &w);
                for mode in [BaselineMode::Constant, BaselineMode::Line] {
                    let path = goal_path(&set, m, d, &w, mode);
                    let about_mid = |j: usize| a.position[j] - (path.at(phase[j]) - path.above_mid);
                    let spread = std::f64::consts::SQRT_2 * rms((w.start..w.end).map(about_mid));
                    let expected: Vec<u64> =
                        if a.peaks.len() >= 2 && median.is_finite() && median > 0.1 * spread {
                            (w.start..w.end)
                                .map(|j| a.amplitude[j].max(0.25 * median).to_bits())
                                .collect()
                        } else {
                            let floor = 1e-9 * path.intercept.abs().max(1.0);
                            vec![spread.max(floor).to_bits(); w.end - w.start]
                        };
                    let got: Vec<u64> = amplitude_of(a, phase, &w, &path, median)
                        .iter()
                        .map(|v| v.to_bits())
                        .collect();
                    assert_eq!(got, expected, "demo {m} dof {d} {mode:?}");
                }
            }
        }
        let dt: Vec<f64> = set
            .demos
            .iter()
            .flat_map(|d| d.t.windows(2).map(|w| w[1] - w[0]))
            .collect();
        let raw = crate::prepare::upper_median(&dt).unwrap();
        let scale = 10f64.powi(11 - raw.log10().floor() as i32);
        assert_eq!(
            median_dt(&set).to_bits(),
            ((raw * scale).round() / scale).to_bits()
        );
    }

    #[test]
    fn fit_many_has_the_same_bits_on_one_and_two_threads() {
        let demos = painting();
        // Three skills: subsets of the demonstrations, so each differs.
        let sets: Vec<Vec<Trajectory>> = vec![
            demos[..5].to_vec(),
            demos[2..].to_vec(),
            demos.iter().step_by(2).cloned().collect(),
        ];
        let learner = Learner::new(LearnerConfig::default()).unwrap();
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| bytes(learner.fit_many(&sets)))
        };
        let one = run(1);
        let two = run(2);
        assert_eq!(one.len(), 3);
        assert_eq!(one, two);
        // In input order, and equal to fitting each set on its own.
        let each = bytes(sets.iter().map(|s| learner.fit(s)).collect());
        assert_eq!(one, each);
        assert_ne!(one[0], one[1]);
        // A failing set is its own error; the others still learn.
        let out = learner.fit_many(&[Vec::new(), demos[..3].to_vec()]);
        assert_eq!(out.len(), 2);
        assert!(out[0].is_err());
        assert!(out[1].is_ok());
    }
}
