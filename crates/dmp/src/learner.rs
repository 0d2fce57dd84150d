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

use cyclic_basis::VonMisesBasis;
use cyclic_dynamics::{DampedSystem, TransformationSystem};
use cyclic_phase::PhaseMethod;
use cyclic_signal::{Analysis, Trajectory};

use crate::config::LearnerConfig;
use crate::error::{Error, Result};
use crate::model::{DemoSummary, DofModel, Model, ModelParts, PeriodStats};
use crate::prepare::{SetAnalysis, analyze_set};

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
    basis: VonMisesBasis,
    system: DampedSystem,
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
        let basis = VonMisesBasis::new(cfg.basis.clone())?;
        let system = DampedSystem::new(cfg.alpha, cfg.beta)?;
        // The other sub-configurations are validated by their constructors in `analyze`.
        cyclic_signal::Analyzer::new(cfg.analysis.clone())?;
        cyclic_phase::PhaseEstimator::new(cfg.phase.clone())?;
        Ok(Self { cfg, basis, system })
    }

    /// The configuration.
    pub fn config(&self) -> &LearnerConfig {
        &self.cfg
    }

    /// Analyses the demonstrations (smoothing, extrema, phase) without learning.
    pub fn analyze(&self, demos: &[Trajectory]) -> Result<SetAnalysis> {
        analyze_set(
            demos,
            &self.cfg.analysis,
            &self.cfg.phase,
            self.cfg.reference.as_deref(),
        )
    }

    /// Learns a model from demonstrations of different lengths.
    pub fn fit(&self, demos: &[Trajectory]) -> Result<Model> {
        let set = self.analyze(demos)?;
        self.fit_analyzed(&set)
    }

    /// Learns a model from an analysis made by [`Learner::analyze`].
    pub fn fit_analyzed(&self, set: &SetAnalysis) -> Result<Model> {
        let n_dofs = set.names.len();
        let windows: Vec<Window> = (0..set.demos.len())
            .map(|m| self.window(set, m))
            .collect::<Result<_>>()?;

        let total: usize = windows.iter().map(|w| w.end - w.start).sum();
        let mut phases = Vec::with_capacity(total);
        let mut targets = vec![Vec::with_capacity(total); n_dofs];
        let mut goal_sum = vec![0.0; n_dofs];
        let mut amplitude_sum = vec![0.0; n_dofs];
        for (demo, w) in set.demos.iter().zip(&windows) {
            phases.extend_from_slice(&demo.phase.phase[w.start..w.end]);
            for (d, a) in demo.coordinates.iter().enumerate() {
                let g = baseline(a, w);
                let amplitude = amplitude_of(a, w);
                goal_sum[d] += g;
                amplitude_sum[d] += mean(&amplitude);
                for (k, j) in (w.start..w.end).enumerate() {
                    let tau = w.tau[k];
                    let f = self.system.target(
                        a.position[j],
                        a.velocity[j],
                        a.acceleration[j],
                        g,
                        0.0,
                        tau,
                    );
                    targets[d].push(f / amplitude[k]);
                }
            }
        }
        let target_refs: Vec<&[f64]> = targets.iter().map(Vec::as_slice).collect();
        let fits =
            cyclic_regression::fit_multi(&self.basis, &phases, &target_refs, &self.cfg.regression)?;

        let m = set.demos.len() as f64;
        let dofs = fits
            .into_iter()
            .enumerate()
            .map(|(d, fit)| DofModel {
                name: set.names[d].clone(),
                weights: fit.weights,
                goal: goal_sum[d] / m,
                amplitude: amplitude_sum[d] / m,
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
            period: period_stats(set),
            dt: median_dt(set),
            longest_duration: set
                .demos
                .iter()
                .map(|d| d.t[d.t.len() - 1] - d.t[0])
                .fold(0.0, f64::max),
            initial_phase: set.mean_initial_phase.rem_euclid(std::f64::consts::TAU),
            valley_phase: set.valley_phase,
            phase_map: set.map.clone(),
            dofs,
            plan: crate::switching::learn_plan(
                set,
                self.cfg.alpha,
                self.cfg.beta,
                &self.cfg.basis,
                &self.cfg.regression,
                &self.cfg.switching,
            )?,
            demos: demo_summaries(set),
        })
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

/// The coordinate's baseline over the window: the mean of its midline (the
/// centre between its peak and valley envelopes).
fn baseline(a: &Analysis, w: &Window) -> f64 {
    mean(&a.midline[w.start..w.end])
}

/// Per-sample amplitude over the window: the coordinate's own instantaneous
/// amplitude, floored at a quarter of its median so that the envelope's
/// extrapolation at the ends of a translating coordinate cannot blow the
/// targets up; a coordinate without cycles uses its RMS deviation from the
/// baseline, so targets stay finite.
fn amplitude_of(a: &Analysis, w: &Window) -> Vec<f64> {
    let own = &a.amplitude[w.start..w.end];
    let mut sorted = own.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    if a.peaks.len() >= 2 && median.is_finite() && median > 0.0 {
        return own.iter().map(|v| v.max(0.25 * median)).collect();
    }
    let g = baseline(a, w);
    let rms = (a.position[w.start..w.end].iter().map(|y| (y - g) * (y - g)).sum::<f64>()
        / (w.end - w.start) as f64)
        .sqrt();
    let floor = 1e-9 * g.abs().max(1.0);
    vec![rms.max(floor); w.end - w.start]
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
    let mut dt: Vec<f64> = set
        .demos
        .iter()
        .flat_map(|d| d.t.windows(2).map(|w| w[1] - w[0]))
        .collect();
    dt.sort_by(f64::total_cmp);
    // Time stamps written with a few decimals give steps like
    // 0.009999999999999787; keep 12 significant digits.
    let raw = dt[dt.len() / 2];
    let scale = 10f64.powi(11 - raw.log10().floor() as i32);
    (raw * scale).round() / scale
}

fn demo_summaries(set: &SetAnalysis) -> Vec<DemoSummary> {
    set.demos
        .iter()
        .enumerate()
        .map(|(m, d)| DemoSummary {
            source: d.source.clone(),
            samples: d.t.len(),
            duration: d.t[d.t.len() - 1] - d.t[0],
            cycles: set.moving_periods(m).len(),
            repairs: d.phase.diagnostics.repairs,
            circularity: d.phase.diagnostics.circularity,
        })
        .collect()
}
