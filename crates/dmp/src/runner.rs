//! The real-time runner: one `step(dt)` per control tick, allocation-free.
//!
//! Per step, with the phase oscillator $\tau \dot\varphi = 1$ (eq. 3), the
//! shared normalised features $\bar\psi_i(\varphi)$ (evaluated once for all
//! DOFs) and for each DOF the forcing term
//! $f = K A \sum_i w_i \bar\psi_i(\varphi)$ (eq. 4, $K$ the amplitude
//! scale), the damped system (eq. 2)
//! $\tau^2 \ddot y = \alpha (\beta (g - y) - \tau \dot y) + f$
//! is advanced by the configured integrator. The features are evaluated
//! only over the window of kernels around the phase (the others are below
//! `f64::EPSILON` of the normalised sum; `cyclic_basis::VonMisesBasis::fast_window_into`
//! gives the error bound, $2.2 \cdot 10^{-14} K A \max_i |w_i|$ for the
//! defaults) and weighted for all DOFs in one pass
//! (`cyclic_dynamics::ForcingTable`). Period, amplitude scale and
//! goals requested while running are followed through first-order filters,
//! so position and velocity never jump. Once the filters have settled, both
//! schemes step from cached constants (same bits as the general step).

use cyclic_basis::VonMisesBasis;
use cyclic_dynamics::{
    DampedSystem, DofState, FilterConfig, ForcingTable, Integrator, ParameterFilter,
    PhaseOscillator, TransformationSystem,
};

use cyclic_supervisor::{ActiveSystem, Event, Supervisor, Visit};

use crate::error::{Error, Result, positive_spec};
use crate::model::Model;
use crate::reproduce::{Recorder, ResolvedSpec};

/// One sample of the runner's output, borrowed from the runner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<'a> {
    /// Time since the start (s).
    pub t: f64,
    /// Canonical phase, wrapped to `[0, 2 pi)` (rad).
    pub phase: f64,
    /// Position per DOF.
    pub position: &'a [f64],
    /// Velocity per DOF (units/s).
    pub velocity: &'a [f64],
    /// Acceleration per DOF at this state (units/s^2).
    pub acceleration: &'a [f64],
}

/// Steps a [`Model`] in real time. Built by [`Model::runner`].
///
/// With [`Scheme::Switching`] the switching supervisor of the paper's
/// Section IV drives every DOF: an undamped start-up system, the damped
/// system for the steady cycles, smooth hand-overs, and the ending; with
/// [`Scheme::Damped`] (the library default) the damped system of eq. 2 runs
/// alone from the start (Sections II-III). The `cyclic` command defaults to
/// the switching scheme.
#[derive(Debug, Clone)]
pub struct Runner {
    inner: Inner,
}

#[derive(Debug, Clone)]
enum Inner {
    Damped(Box<DampedRunner>),
    Switching(Box<Supervisor>),
}

/// Which dynamical systems reproduce the model.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scheme {
    /// Undamped start-up, damped steady cycles, smooth hand-over (Section IV).
    Switching,
    /// The damped system of eq. 2 alone, goal at the baseline (Sections II-III).
    #[default]
    Damped,
}

impl Runner {
    pub(crate) fn new(model: &Model, spec: &ResolvedSpec) -> Result<Self> {
        let inner = match spec.scheme {
            Scheme::Damped => Inner::Damped(Box::new(DampedRunner::new(model, spec)?)),
            Scheme::Switching => {
                let mut plan = model.plan().clone();
                for dof in &mut plan.dofs {
                    dof.damped.goal_per_cycle *= spec.per_cycle_scale;
                }
                let start: Vec<DofState> = spec
                    .start
                    .iter()
                    .zip(&spec.start_velocity)
                    .map(|(&y, &v)| DofState::new(y, v))
                    .collect();
                let mut sup = Supervisor::new(&plan, spec.period, &start, spec.end_at)?
                    .with_integrator(spec.integrator);
                sup.set_amplitude_scale(spec.amplitude_scale)?;
                for (d, &shift) in spec.baseline_shift.iter().enumerate() {
                    if shift != 0.0 {
                        sup.set_goal_shift(d, shift)?;
                    }
                }
                Inner::Switching(Box::new(sup))
            }
        };
        Ok(Self { inner })
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        match &self.inner {
            Inner::Damped(r) => r.n_dofs(),
            Inner::Switching(s) => s.n_dofs(),
        }
    }

    /// The current sample (the state before the next step).
    pub fn current(&self) -> Sample<'_> {
        match &self.inner {
            Inner::Damped(r) => r.current(),
            Inner::Switching(s) => switching_sample(s),
        }
    }

    /// Advances by `dt` seconds and returns the new sample. Never allocates.
    ///
    /// A state that stops being finite (gains far too stiff for `dt`, a
    /// hand-edited model) is [`Error::Diverged`], not a sample of NaNs.
    pub fn step(&mut self, dt: f64) -> Result<Sample<'_>> {
        match &mut self.inner {
            Inner::Damped(r) => {
                r.step(dt)?;
            }
            Inner::Switching(s) => s.step(dt)?,
        }
        let s = self.current();
        check_finite(&s)?;
        Ok(s)
    }

    /// Steps `steps` times by `dt` (a batch reproduction), handing each new
    /// sample to `out` with the switches so far (as
    /// [`Runner::switch_count`]) and the active systems (as
    /// [`Runner::active`]). The same steps and checks as [`Runner::step`]
    /// (a sample found diverged is recorded before the error), with the
    /// scheme dispatched once for the whole run.
    pub(crate) fn run(&mut self, dt: f64, steps: usize, out: &mut Recorder) -> Result<()> {
        match &mut self.inner {
            Inner::Damped(r) => {
                for _ in 0..steps {
                    let s = r.step(dt)?;
                    if !out.record(&s, 0, None).is_finite() {
                        diverged(&s)?;
                    }
                }
            }
            Inner::Switching(s) => {
                let mut recording = Recording { out };
                s.run(dt, steps, &mut recording)?;
            }
        }
        Ok(())
    }

    /// Switches so far, recorded or dropped (0 for [`Scheme::Damped`]):
    /// the active systems change only when it grows.
    pub(crate) fn switch_count(&self) -> usize {
        match &self.inner {
            Inner::Damped(_) => 0,
            Inner::Switching(s) => switches(s),
        }
    }

    /// The system driving each DOF now (`None` for [`Scheme::Damped`]).
    pub fn active(&self) -> Option<&[ActiveSystem]> {
        match &self.inner {
            Inner::Damped(_) => None,
            Inner::Switching(s) => Some(s.active()),
        }
    }

    /// Every switch so far (empty for [`Scheme::Damped`]).
    pub fn events(&self) -> &[Event] {
        match &self.inner {
            Inner::Damped(_) => &[],
            Inner::Switching(s) => s.events(),
        }
    }

    /// Requests a new period (s); followed smoothly within about a period.
    pub fn set_period(&mut self, period: f64) -> Result<()> {
        match &mut self.inner {
            Inner::Damped(r) => r.set_period(period),
            Inner::Switching(s) => Ok(s.set_period(positive_spec("period", period)?)?),
        }
    }

    /// Requests a new amplitude scale `K` (1 = as demonstrated).
    pub fn set_amplitude_scale(&mut self, scale: f64) -> Result<()> {
        if !scale.is_finite() || scale < 0.0 {
            return Err(Error::InvalidSpec {
                name: "amplitude scale",
                value: scale,
                reason: "must be finite and non-negative",
            });
        }
        match &mut self.inner {
            Inner::Damped(r) => r.set_amplitude_scale(scale),
            Inner::Switching(s) => Ok(s.set_amplitude_scale(scale)?),
        }
    }

    /// Requests a shift of DOF `dof`'s baseline (demo units) relative to
    /// the learned one.
    pub fn set_baseline_shift(&mut self, dof: usize, shift: f64) -> Result<()> {
        if dof >= self.n_dofs() {
            return Err(Error::UnknownDof(format!(
                "{dof} (the model has {})",
                self.n_dofs()
            )));
        }
        if !shift.is_finite() {
            return Err(Error::InvalidSpec {
                name: "baseline shift",
                value: shift,
                reason: "must be finite",
            });
        }
        match &mut self.inner {
            Inner::Damped(r) => r.set_baseline_shift(dof, shift),
            Inner::Switching(s) => Ok(s.set_goal_shift(dof, shift)?),
        }
    }

    /// Displaces DOF `dof`'s state by `dy` and `dv` (a perturbation).
    pub fn perturb(&mut self, dof: usize, dy: f64, dv: f64) -> Result<()> {
        if dof >= self.n_dofs() {
            return Err(Error::UnknownDof(format!(
                "{dof} (the model has {})",
                self.n_dofs()
            )));
        }
        if !dy.is_finite() || !dv.is_finite() {
            return Err(Error::InvalidSpec {
                name: "perturbation",
                value: if dy.is_finite() { dv } else { dy },
                reason: "must be finite",
            });
        }
        match &mut self.inner {
            Inner::Damped(r) => r.perturb(dof, dy, dv),
            Inner::Switching(s) => Ok(s.perturb(dof, dy, dv)?),
        }
    }
}

/// The damped system of eq. 2 alone.
#[derive(Debug, Clone)]
struct DampedRunner {
    features: Features,
    amplitude: Vec<f64>,
    system: DampedSystem,
    integrator: Integrator,
    oscillator: PhaseOscillator,
    period: ParameterFilter,
    scale: ParameterFilter,
    goal: Vec<ParameterFilter>,
    /// The learned goals at phase 0, before any baseline shift.
    base_goal: Vec<f64>,
    /// Baseline shifts requested.
    shift: Vec<f64>,
    /// Goal advance per cycle, and whether it steps once per cycle.
    per_cycle: Vec<f64>,
    steps: Vec<bool>,
    /// Baseline/amplitude changes per DOF and the next one to apply.
    changes: Vec<Vec<crate::model::GoalChange>>,
    next_change: Vec<usize>,
    filter: FilterConfig,
    y: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    /// Forcing term per DOF at the current phase.
    forcing: Vec<f64>,
    /// RK4 forcing at the half and full step.
    forcing_half: Vec<f64>,
    forcing_end: Vec<f64>,
    t: f64,
    /// The constants of the steady state, when it holds.
    steady: SteadyDamped,
}

/// The steady state of the damped runner: semi-implicit Euler, period,
/// amplitude scale and goals settled, no goal that steps per cycle. Then
/// `tau`, every goal (but for its translation), goal velocity and forcing
/// gain are constant, and a step only advances the state and forms the
/// accelerations from them, with the same operations as the general step
/// (same bits), until the next demonstrated change.
#[derive(Debug, Clone)]
struct SteadyDamped {
    /// Whether the steady state holds and the constants are current.
    valid: bool,
    /// Time constant `tau = T / (2 pi)` (s).
    tau: f64,
    /// The smallest `at_phase` of the DOFs' next changes (rad, unwrapped).
    next_change: f64,
    /// Per DOF.
    dofs: Vec<SteadyDampedDof>,
}

/// The constants of one DOF in the steady state.
#[derive(Debug, Clone, Copy, Default)]
struct SteadyDampedDof {
    /// The filtered goal.
    goal: f64,
    /// Goal advance per cycle (0: the goal does not translate).
    per_cycle: f64,
    /// Goal velocity `per_cycle / T`.
    goal_vel: f64,
    /// Forcing gain `K A`.
    gain: f64,
}

/// The forcing terms of every DOF from one feature window (eq. 4).
#[derive(Debug, Clone)]
struct Features {
    basis: VonMisesBasis,
    /// The weights of every DOF, laid out for the feature window.
    table: ForcingTable,
    /// Scratch for the feature window (relative kernel values,
    /// [`VonMisesBasis::fast_window_with`]).
    psi: Vec<f64>,
    /// Per DOF, `sum_i w_i psi_i / sum_j psi_j`.
    dots: Vec<f64>,
}

impl Features {
    /// `out[d] = K A_d sum_i w_{d,i} psi_i(phi) / sum_j psi_j(phi)` over the
    /// feature window, `K = scale`, `A_d = amplitude[d]`.
    fn forcing_into(
        &mut self,
        phi: f64,
        scale: f64,
        amplitude: &[f64],
        out: &mut [f64],
    ) -> Result<()> {
        self.weighted_sums(phi)?;
        for ((f, &dot), &a) in out.iter_mut().zip(&self.dots).zip(amplitude) {
            *f = scale * a * dot;
        }
        Ok(())
    }

    /// Every DOF's `sum_i w_i psi_i(phi) / sum_j psi_j(phi)` into `dots`,
    /// the sums formed in the feature window's own dispatched code. A call
    /// of its own: inlined, the window's dispatch crowds the damped step's
    /// registers (1,041 instead of 1,029 instructions per 3-DOF step).
    #[inline(never)]
    fn weighted_sums(&mut self, phi: f64) -> Result<()> {
        let (table, dots) = (&mut self.table, &mut self.dots);
        // `psi` (scratch for the window) and `dots` have the table's lengths
        // (from `new`), and `first` is below N.
        self.basis.fast_window_with(
            phi,
            &mut self.psi,
            #[inline(always)]
            |first, psi| table.weighted_into_undispatched(first, psi, dots),
        )?;
        Ok(())
    }
}

impl DampedRunner {
    fn new(model: &Model, spec: &ResolvedSpec) -> Result<Self> {
        let n_dofs = model.dofs().len();
        let basis = VonMisesBasis::new(model.config().basis.clone())?;
        let weights: Vec<&[f64]> = model.dofs().iter().map(|d| d.weights.as_slice()).collect();
        let table = ForcingTable::new(&weights, basis.n_kernels(), basis.window_len())?;
        let filter = FilterConfig::default();
        let tc = filter.time_constant(spec.period)?;
        let goal = model
            .dofs()
            .iter()
            .zip(&spec.baseline_shift)
            .map(|(d, shift)| ParameterFilter::new(d.goal + shift, tc))
            .collect::<std::result::Result<_, _>>()?;
        let mut runner = Self {
            features: Features {
                psi: vec![0.0; basis.window_len()],
                dots: vec![0.0; n_dofs],
                table,
                basis,
            },
            amplitude: model.dofs().iter().map(|d| d.amplitude).collect(),
            system: DampedSystem::new(model.config().alpha, model.config().beta)?,
            integrator: spec.integrator,
            oscillator: PhaseOscillator::new(model.initial_phase(), spec.period)?,
            period: ParameterFilter::new(spec.period, tc)?,
            scale: ParameterFilter::new(spec.amplitude_scale, tc)?,
            goal,
            base_goal: model.dofs().iter().map(|d| d.goal).collect(),
            shift: spec.baseline_shift.clone(),
            per_cycle: model
                .dofs()
                .iter()
                .map(|d| d.goal_per_cycle * spec.per_cycle_scale)
                .collect(),
            steps: model.dofs().iter().map(|d| d.goal_steps).collect(),
            changes: model.dofs().iter().map(|d| d.changes.clone()).collect(),
            next_change: vec![0; n_dofs],
            filter,
            y: spec.start.clone(),
            v: spec.start_velocity.clone(),
            a: vec![0.0; n_dofs],
            forcing: vec![0.0; n_dofs],
            forcing_half: vec![0.0; n_dofs],
            forcing_end: vec![0.0; n_dofs],
            t: 0.0,
            steady: SteadyDamped {
                valid: false,
                tau: 1.0,
                next_change: f64::INFINITY,
                dofs: vec![SteadyDampedDof::default(); n_dofs],
            },
        };
        runner.refresh()?;
        Ok(runner)
    }

    /// Number of DOFs.
    fn n_dofs(&self) -> usize {
        self.y.len()
    }

    /// The current sample (the state before the next step).
    fn current(&self) -> Sample<'_> {
        Sample {
            t: self.t,
            phase: self.oscillator.phase(),
            position: &self.y,
            velocity: &self.v,
            acceleration: &self.a,
        }
    }

    /// Advances by `dt` seconds and returns the new sample. Never allocates.
    fn step(&mut self, dt: f64) -> Result<Sample<'_>> {
        let dt = positive_spec("dt", dt)?;
        if self.steady.valid {
            self.steady_step(dt)?;
            return Ok(self.current());
        }
        let tau = self.oscillator.tau();
        if self.integrator == Integrator::Rk4 {
            let phi = self.oscillator.phase();
            let scale = self.scale.value();
            self.features.forcing_into(
                phi + 0.5 * dt / tau,
                scale,
                &self.amplitude,
                &mut self.forcing_half,
            )?;
            self.features.forcing_into(
                phi + dt / tau,
                scale,
                &self.amplitude,
                &mut self.forcing_end,
            )?;
        }
        if self.integrator == Integrator::SemiImplicitEuler {
            // Semi-implicit Euler needs only the acceleration at the current
            // state, which `refresh` left in `a`: `v += a dt; y += v dt`.
            for ((y, v), &a) in self.y.iter_mut().zip(&mut self.v).zip(&self.a) {
                *v += a * dt;
                *y += *v * dt;
            }
        }
        for d in (0..self.y.len()).filter(|_| self.integrator == Integrator::Rk4) {
            let (g, gd) = self.goal_at(d);
            let (f0, fh, f1) = (self.forcing[d], self.forcing_half[d], self.forcing_end[d]);
            let system = self.system;
            let half = 0.5 * dt;
            let mut state = DofState::new(self.y[d], self.v[d]);
            self.integrator.step(&mut state, dt, |offset, y, v| {
                let f = if offset <= 0.0 {
                    f0
                } else if offset <= half {
                    fh
                } else {
                    f1
                };
                // The goal moves on during the step: in error coordinates
                // only `y - g(t)` matters, and g advances linearly.
                system.acceleration(DofState::new(y, v), g + gd * offset, gd, tau, f)
            })?;
            self.y[d] = state.y;
            self.v[d] = state.v;
        }
        self.oscillator.step(dt)?;
        let unwrapped = self.oscillator.unwrapped_phase();
        self.finish_step(dt, unwrapped)?;
        self.update_steady();
        Ok(self.current())
    }

    /// The general step after the oscillator's: filters, demonstrated
    /// changes, goals, time, forcing and accelerations (`unwrapped`: the
    /// oscillator's unwrapped phase).
    fn finish_step(&mut self, dt: f64, unwrapped: f64) -> Result<()> {
        let period = step_unless_settled(&mut self.period, dt)?;
        if period.to_bits() != self.oscillator.period().to_bits() {
            self.oscillator.set_period(period)?;
        }
        step_unless_settled(&mut self.scale, dt)?;
        let cycles = (unwrapped / std::f64::consts::TAU).floor();
        for d in 0..self.goal.len() {
            // A demonstrated baseline/amplitude change: the goal and the
            // amplitude jump (the goal through its filter).
            while let Some(c) = self.changes[d].get(self.next_change[d]) {
                if unwrapped < c.at_phase {
                    break;
                }
                self.base_goal[d] = c.goal;
                self.amplitude[d] = c.amplitude;
                self.goal[d].set_target(c.goal + self.shift[d])?;
                self.next_change[d] += 1;
            }
            if self.steps[d] {
                let target = self.base_goal[d] + self.shift[d] + self.per_cycle[d] * cycles;
                self.goal[d].set_target(target)?;
            }
            step_unless_settled(&mut self.goal[d], dt)?;
        }
        self.t += dt;
        self.refresh()?;
        Ok(())
    }

    /// [`DampedRunner::step`] in the steady state ([`SteadyDamped`]): the
    /// same operations on the same values as the general step, without the
    /// filters and schedule checks that cannot change anything.
    fn steady_step(&mut self, dt: f64) -> Result<()> {
        for ((y, v), &a) in self.y.iter_mut().zip(&mut self.v).zip(&self.a) {
            *v += a * dt;
            *y += *v * dt;
        }
        self.oscillator.step(dt)?;
        let unwrapped = self.oscillator.unwrapped_phase();
        if unwrapped >= self.steady.next_change {
            // A demonstrated change is due: the general schedule (the
            // oscillator has stepped; the rest of the general step follows).
            self.steady.valid = false;
            return self.finish_step(dt, unwrapped);
        }
        self.t += dt;
        let features = &mut self.features;
        features.weighted_sums(self.oscillator.phase())?;
        let tau = self.steady.tau;
        let (alpha, beta) = (self.system.alpha(), self.system.beta());
        let state = self.y.iter().zip(&self.v);
        let per_dof = self.steady.dofs.iter().zip(&features.dots).zip(state);
        let out = self.a.iter_mut().zip(&mut self.forcing);
        for ((a, forcing), ((c, &dot), (&y, &v))) in out.zip(per_dof) {
            // `Features::forcing_into` and `goal_at` with the constants.
            let f = c.gain * dot;
            *forcing = f;
            let goal = if c.per_cycle == 0.0 {
                c.goal
            } else {
                c.goal + c.per_cycle * (unwrapped / std::f64::consts::TAU)
            };
            // `DampedSystem::acceleration`.
            let spring = alpha * (beta * (goal - y) - tau * (v - c.goal_vel));
            *a = (spring + f) / (tau * tau);
        }
        Ok(())
    }

    /// Checks whether the steady state ([`SteadyDamped`]) holds and, if so,
    /// computes its constants as the general step would.
    fn update_steady(&mut self) {
        let valid = self.integrator == Integrator::SemiImplicitEuler
            && self.period.is_settled()
            && self.scale.is_settled()
            && self.oscillator.period().to_bits() == self.period.value().to_bits()
            && self.goal.iter().all(ParameterFilter::is_settled)
            && !self.steps.iter().any(|&s| s);
        self.steady.valid = valid;
        if !valid {
            return;
        }
        self.steady.tau = self.oscillator.tau();
        self.steady.next_change = self
            .changes
            .iter()
            .zip(&self.next_change)
            .filter_map(|(c, &next)| c.get(next))
            .map(|c| c.at_phase)
            .fold(f64::INFINITY, f64::min);
        let scale = self.scale.value();
        let period = self.oscillator.period();
        let per_dof = self.goal.iter().zip(&self.per_cycle).zip(&self.amplitude);
        for (c, ((goal, &per_cycle), &amplitude)) in self.steady.dofs.iter_mut().zip(per_dof) {
            *c = SteadyDampedDof {
                goal: goal.value(),
                per_cycle,
                goal_vel: if per_cycle == 0.0 {
                    0.0
                } else {
                    per_cycle / period
                },
                gain: scale * amplitude,
            };
        }
    }

    /// Requests a new period (s); followed smoothly within about a period.
    fn set_period(&mut self, period: f64) -> Result<()> {
        let period = positive_spec("period", period)?;
        self.steady.valid = false;
        self.period.set_target(period)?;
        let tc = self.filter.time_constant(period)?;
        self.period.set_time_constant(tc)?;
        self.scale.set_time_constant(tc)?;
        for g in &mut self.goal {
            g.set_time_constant(tc)?;
        }
        Ok(())
    }

    fn set_amplitude_scale(&mut self, scale: f64) -> Result<()> {
        self.steady.valid = false;
        Ok(self.scale.set_target(scale)?)
    }

    fn set_baseline_shift(&mut self, dof: usize, shift: f64) -> Result<()> {
        self.steady.valid = false;
        self.shift[dof] = shift;
        Ok(self.goal[dof].set_target(self.base_goal[dof] + shift)?)
    }

    /// Goal and goal velocity of DOF `d` now: the filtered goal plus, for a
    /// line through the peaks, its advance with the unwrapped phase
    /// (`g' = s / T`, so the stroke spacing is kept at any period).
    fn goal_at(&self, d: usize) -> (f64, f64) {
        let g = self.goal[d].value();
        if self.steps[d] || self.per_cycle[d] == 0.0 {
            return (g, 0.0);
        }
        let cycles = self.oscillator.unwrapped_phase() / std::f64::consts::TAU;
        (
            g + self.per_cycle[d] * cycles,
            self.per_cycle[d] / self.oscillator.period(),
        )
    }

    fn perturb(&mut self, dof: usize, dy: f64, dv: f64) -> Result<()> {
        self.y[dof] += dy;
        self.v[dof] += dv;
        self.refresh()
    }

    /// Recomputes the forcing term and accelerations at the current state.
    fn refresh(&mut self) -> Result<()> {
        self.features.forcing_into(
            self.oscillator.phase(),
            self.scale.value(),
            &self.amplitude,
            &mut self.forcing,
        )?;
        let tau = self.oscillator.tau();
        for d in 0..self.y.len() {
            let (g, gd) = self.goal_at(d);
            self.a[d] = self.system.acceleration(
                DofState::new(self.y[d], self.v[d]),
                g,
                gd,
                tau,
                self.forcing[d],
            );
        }
        Ok(())
    }
}

/// A batch run of the switching scheme writing into a [`Recorder`]: after
/// each step, the sample as the supervisor holds it (every DOF's values
/// from its state, then the phase and systems), with [`Runner::step`]'s
/// finiteness test on the sum of the values. It leaves [`Visit::dof`] at
/// its default: the step's own columns are read once per sample, with no
/// cursor or running sum kept in memory between DOFs.
struct Recording<'a> {
    out: &'a mut Recorder,
}

impl Visit for Recording<'_> {
    type Error = Error;

    #[inline(always)]
    fn step(&mut self, s: &Supervisor) -> Result<()> {
        let sample = switching_sample(s);
        if self
            .out
            .record(&sample, switches(s), Some(s.active()))
            .is_finite()
        {
            Ok(())
        } else {
            diverged(&sample)
        }
    }
}

/// Switches so far, recorded or dropped.
#[inline]
fn switches(s: &Supervisor) -> usize {
    s.events().len() + s.dropped_events()
}

/// The supervisor's current sample.
#[inline]
fn switching_sample(s: &Supervisor) -> Sample<'_> {
    Sample {
        t: s.t(),
        phase: s.phase(),
        position: s.position(),
        velocity: s.velocity(),
        acceleration: s.acceleration(),
    }
}

/// [`Error::Diverged`] unless every value of `s` is finite.
#[inline(always)]
fn check_finite(s: &Sample<'_>) -> Result<()> {
    let state = s.position.iter().zip(s.velocity).zip(s.acceleration);
    let sum = state.fold(0.0, |sum, ((y, v), a)| sum + y + v + a);
    if sum.is_finite() { Ok(()) } else { diverged(s) }
}

/// For a sample whose sum of position, velocity and acceleration values
/// (in any order) is not finite: [`Error::Diverged`] naming the first DOF
/// with a value that is not finite. A sum with such a value is not finite
/// (an infinity stays one or meets its opposite: NaN), so one test of the
/// sum per step finds every divergence; a sum of finite values can
/// overflow, and then the values themselves decide (`Ok`).
#[inline(always)]
fn diverged(s: &Sample<'_>) -> Result<()> {
    let state = s.position.iter().zip(s.velocity).zip(s.acceleration);
    let finite =
        |((y, v), a): ((&f64, &f64), &f64)| y.is_finite() && v.is_finite() && a.is_finite();
    let dof = state.take_while(|&x| finite(x)).count();
    if dof < s.position.len() {
        return Err(Error::Diverged { t: s.t, dof });
    }
    Ok(())
}

/// Steps `filter` by `dt` (validated by the caller) unless it is settled
/// (a step would not change it); returns its value.
fn step_unless_settled(filter: &mut ParameterFilter, dt: f64) -> Result<f64> {
    if filter.is_settled() {
        Ok(filter.value())
    } else {
        Ok(filter.step(dt)?)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::{Learner, LearnerConfig, ReproductionSpec};

    /// The model of the painting demonstrations (default configuration).
    pub(crate) fn painting() -> Model {
        Learner::new(LearnerConfig::default())
            .unwrap()
            .fit(&crate::prepare::tests::fixture_demos("painting"))
            .unwrap()
    }

    #[test]
    fn finite_values_whose_sum_overflows_are_not_diverged() {
        let sample = |position: &'static [f64], velocity: &'static [f64]| Sample {
            t: 1.5,
            phase: 0.0,
            position,
            velocity,
            acceleration: &[1.0, 2.0, 3.0],
        };
        assert!(check_finite(&sample(&[1e308, 0.0, 1e308], &[1e308, 1.0, 0.0])).is_ok());
        assert!(check_finite(&sample(&[f64::MAX, -f64::MAX, 0.0], &[0.0; 3])).is_ok());
        let cases: [(&[f64], &[f64], usize); 4] = [
            (&[1e308, 0.0, 1e308], &[1e308, f64::NAN, 0.0], 1),
            (&[0.0, 0.0, f64::INFINITY], &[0.0; 3], 2),
            (&[f64::INFINITY, f64::NEG_INFINITY, 0.0], &[0.0; 3], 0),
            (&[0.0; 3], &[0.0, f64::NEG_INFINITY, f64::NAN], 1),
        ];
        for (position, velocity, dof) in cases {
            let err = check_finite(&sample(position, velocity)).unwrap_err();
            assert!(
                matches!(err, Error::Diverged { t, dof: d } if d == dof && t.to_bits() == 1.5_f64.to_bits()),
                "{err:?}"
            );
        }
    }

    #[test]
    fn a_state_that_overflows_is_diverged_naming_its_dof() {
        let model = painting();
        for scheme in [Scheme::Damped, Scheme::Switching] {
            let spec = ReproductionSpec {
                scheme,
                ..Default::default()
            };
            for dof in 0..model.dofs().len() {
                let mut runner = model.runner(&spec).unwrap();
                runner.step(model.dt()).unwrap();
                // The spring term alpha beta (g - y) overflows.
                runner.perturb(dof, 1e308, 0.0).unwrap();
                let err = runner.step(model.dt()).unwrap_err();
                assert!(
                    matches!(err, Error::Diverged { dof: d, .. } if d == dof),
                    "{scheme:?} {dof}: {err:?}"
                );
            }
        }
    }

    #[test]
    fn the_steady_damped_step_gives_the_bits_of_the_general_step() {
        let model = painting();
        let spec = ReproductionSpec {
            scheme: Scheme::Damped,
            ..ReproductionSpec::default()
        };
        let mut fast = model.runner(&spec).unwrap();
        let mut general = fast.clone();
        let dt = model.dt();
        let mut steady_steps = 0;
        for i in 0..20_000 {
            for r in [&mut fast, &mut general] {
                match i {
                    2_000 => r.set_period(1.1 * model.period().mean).unwrap(),
                    9_000 => r.perturb(1, 0.01, -0.02).unwrap(),
                    11_000 => {
                        r.set_baseline_shift(0, 0.01).unwrap();
                        r.set_amplitude_scale(1.2).unwrap();
                    }
                    _ => {}
                }
            }
            let Inner::Damped(g) = &mut general.inner else {
                panic!("damped scheme")
            };
            g.steady.valid = false;
            let Inner::Damped(f) = &fast.inner else {
                panic!("damped scheme")
            };
            steady_steps += usize::from(f.steady.valid);
            let bits = |s: Sample<'_>| {
                let all = s.position.iter().chain(s.velocity).chain(s.acceleration);
                all.chain([s.t, s.phase].iter())
                    .map(|x| x.to_bits())
                    .collect::<Vec<_>>()
            };
            let a = bits(fast.step(dt).unwrap());
            let b = bits(general.step(dt).unwrap());
            assert_eq!(a, b, "step {i}");
        }
        // Steady from the start, and again once the filters settled.
        assert!(steady_steps > 10_000, "{steady_steps}");
    }
}
