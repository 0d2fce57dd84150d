//! The switching runtime: one [`Supervisor::step`] per control tick,
//! allocation-free.
//!
//! Per step the von Mises features are evaluated once, for all DOFs, over the
//! window of kernels around the phase (`VonMisesBasis::fast_window_into`:
//! the forcing terms are within $(2 (N - L) + 4\sqrt h + 16)\,\varepsilon\, K A \max_i |w_i|$
//! of the full sum), and one pass over a kernel-major [`ForcingTable`] gives every
//! DOF's $\sum_i w_i \bar\psi_i$, in the same dispatched vector code that
//! formed the window (`VonMisesBasis::fast_window_with`). Semi-implicit Euler reuses the
//! acceleration computed at the end of the previous step; settled parameter
//! filters are not stepped. In the steady state (every DOF damped, fades
//! finished, filters settled) the step forms the accelerations from cached
//! constants with the same operations as the general step (same bits).

use std::f64::consts::TAU;

use cyclic_basis::{GaussianBasis, VonMisesBasis};
use cyclic_dynamics::{
    DampedSystem, DofState, FilterConfig, ForcingTable, Integrator, ParameterFilter,
    PhaseOscillator, smoothstep,
};

use crate::{
    error::{Error, Result, amplitude, finite, positive},
    events::{ActiveSystem, Event, EventLog},
    handover::{ExtremumDetector, Kind, handover_target},
    plan::{MAX_TRANSITIONS, Plan, SwitchingConfig, UndampedPlan},
};

/// Spare event slots beyond the schedule's own count (hand-over, two per
/// transition, ending, and one for a fallback per DOF).
const EVENT_SLACK: usize = 8;

/// The ending's fade of forcing and goal is over this many time constants
/// `2 tau / alpha` of the damped system (its double root `-alpha / (2 tau)`)
/// before the requested duration: the remaining lag then decays to
/// `(1 + 8) e^-8 = 0.3 %` of its value at the end of the fade.
const SETTLE_TIME_CONSTANTS: f64 = 8.0;

/// An undamped system (eq. 7) with its Gaussian basis (eq. 9), validated.
#[derive(Debug, Clone)]
struct Undamped {
    basis: GaussianBasis,
    weights: Vec<f64>,
    goal: f64,
    amplitude: f64,
}

impl Undamped {
    fn new(plan: &UndampedPlan, dof: usize, system: ActiveSystem) -> Result<Self> {
        let basis = GaussianBasis::new(plan.basis.clone(), plan.s_start, plan.s_end)?;
        check_weights(&plan.weights, basis.n_kernels(), dof, system)?;
        Ok(Self {
            basis,
            weights: plan.weights.clone(),
            goal: finite(plan.goal, "undamped goal", Some(dof))?,
            amplitude: amplitude(plan.amplitude, "undamped amplitude", Some(dof))?,
        })
    }

    /// `f_hat = K A sum_i w_i psi_i(s) / sum_j psi_j(s)` (eq. 8) over the
    /// basis' feature window (`GaussianBasis::fast_window_into`), using the front
    /// of `scratch` for the features.
    fn forcing(&self, s: f64, scale: f64, scratch: &mut [f64]) -> Result<f64> {
        let n = self.basis.window_len();
        let found = scratch.len();
        let psi = scratch
            .get_mut(..n)
            .ok_or(cyclic_basis::Error::BufferLength { found, expected: n })?;
        let first = self.basis.fast_window_into(s, psi)?;
        let weights = self.weights.get(first..first + n).unwrap_or(&[]);
        let (mut dot, mut sum) = (0.0, 0.0);
        for (w, &p) in weights.iter().zip(psi.iter()) {
            dot += w * p;
            sum += p;
        }
        Ok(scale * self.amplitude * (dot / sum))
    }
}

fn check_weights(weights: &[f64], expected: usize, dof: usize, system: ActiveSystem) -> Result<()> {
    if weights.len() != expected {
        return Err(Error::WeightCount {
            dof,
            system,
            found: weights.len(),
            expected,
        });
    }
    for &w in weights {
        finite(w, "weight", Some(dof))?;
    }
    Ok(())
}

/// A switch decided after a step; `at_extremum` is false for the phase-based
/// fallback, whose state marks no extremum of the stroke.
#[derive(Debug, Clone, Copy)]
struct Pending {
    to: ActiveSystem,
    at_extremum: bool,
}

#[derive(Debug, Clone)]
struct Transition {
    at_phase: f64,
    system: Undamped,
    new_goal: f64,
    new_amplitude: f64,
}

/// The time-dependent inputs shared by every DOF at one instant.
#[derive(Debug, Clone, Copy)]
struct Instant {
    /// Time since the start (s).
    t: f64,
    /// Unwrapped canonical phase (rad).
    phase: f64,
    /// Unwrapped clock phase `phi_0 + int omega dt` (rad).
    clock: f64,
    /// Period `T` (s).
    period: f64,
    /// Time constant `tau = T / (2 pi)` (s).
    tau: f64,
    /// Amplitude scale `K`.
    scale: f64,
}

/// What [`Supervisor::run`] hands each step's result to.
pub trait Visit {
    /// The error that ends a run (a step's error converts into it).
    type Error: From<Error>;

    /// One DOF's new position, velocity and acceleration; after each step,
    /// called once for every DOF in order before [`Visit::step`]. Does
    /// nothing unless implemented: a visitor that reads the state in
    /// [`Visit::step`] (the same values) need not.
    #[inline(always)]
    fn dof(&mut self, y: f64, v: f64, a: f64) {
        let _ = (y, v, a);
    }

    /// After each step, once its DOFs were handed over; an error ends the run.
    ///
    /// # Errors
    /// Whatever ends the run.
    fn step(&mut self, s: &Supervisor) -> Result<(), Self::Error>;
}

/// The ending window: forcing fades out, goal moves to the final position.
#[derive(Debug, Clone, Copy)]
struct Ending {
    start: f64,
    length: f64,
}

impl Ending {
    /// Smoothstep progress `sigma` in `[0, 1]` at time `t`.
    fn progress(ending: Option<Self>, t: f64) -> f64 {
        ending.map_or(0.0, |e| smoothstep((t - e.start) / e.length))
    }
}

/// Goal (without the hand-over offset), goal velocity and forcing term of the
/// active system at one instant.
#[derive(Debug, Clone, Copy)]
struct Drive {
    kind: Kind,
    goal: f64,
    goal_vel: f64,
    f: f64,
}

/// Plan-wide constants the drives need.
#[derive(Debug, Clone, Copy)]
struct Context {
    system: DampedSystem,
    handover_phase: f64,
    blend_periods: f64,
    ending: Option<Ending>,
}

#[derive(Debug, Clone)]
struct Dof {
    startup: Undamped,
    /// Current damped goal, goal advance per stroke and amplitude (after the
    /// transitions passed so far).
    goal: f64,
    goal_per_cycle: f64,
    amplitude: f64,
    transitions: Vec<Transition>,
    next_transition: usize,
    final_position: f64,
    shift: ParameterFilter,
    active: ActiveSystem,
    /// The switch decided at this step, applied once every DOF has decided.
    pending: Option<Pending>,
    /// Hand-over goal offset and the time its fade started.
    offset: f64,
    offset_start: f64,
    /// Hand-over amplitude factor less one, `kappa_0 - 1`, and the time its
    /// fade started.
    handover_excess: f64,
    handover_start: f64,
    detector: ExtremumDetector,
    /// The drive at the current instant (set with the current acceleration;
    /// reused by the next step's first evaluation).
    current: Option<Drive>,
}

impl Dof {
    /// `g(phi) = goal + (K - 1) A + goal_per_cycle (phi - phi_handover) / (2 pi) + D`:
    /// the peak-level goal, moved so that an amplitude scale keeps the stroke's
    /// mid-level, translating with the canonical phase, shifted by `D`.
    fn damped_goal(&self, at: &Instant, ctx: &Context) -> f64 {
        // A goal that does not translate skips the division (the term is 0).
        let translation = if self.goal_per_cycle == 0.0 {
            0.0
        } else {
            self.goal_per_cycle * (at.phase - ctx.handover_phase) / TAU
        };
        self.goal
            + (self.damped_scale(at, ctx) - 1.0) * self.amplitude
            + translation
            + self.shift.value()
    }

    /// The damped system's amplitude factor `K kappa(t)`, with the hand-over
    /// factor `kappa(t) = 1 + (kappa_0 - 1) (1 - smoothstep((t - t_0) / (b T)))`.
    fn damped_scale(&self, at: &Instant, ctx: &Context) -> f64 {
        self.scale_at(at.t, at.scale, ctx.blend_periods * at.period)
    }

    /// [`Dof::damped_scale`] at time `t` for the scale `scale`, the fade
    /// lasting `length`.
    #[inline(always)]
    fn scale_at(&self, t: f64, scale: f64, length: f64) -> f64 {
        if self.handover_excess == 0.0 {
            return scale;
        }
        let fade = 1.0 - smoothstep((t - self.handover_start) / length);
        scale * (1.0 + self.handover_excess * fade)
    }

    /// Starts the hand-over amplitude fade with `kappa_0 = |y - m| / (K A)`
    /// (`m` the stroke's mid-level, clamped to `[0, 2]`): the scaled limit
    /// cycle then passes through the extremum the start-up reached.
    fn start_handover_scale(&mut self, y: f64, at: &Instant, ctx: &Context) {
        self.handover_excess = 0.0;
        self.handover_start = at.t;
        let full = at.scale * self.amplitude;
        if full > 0.0 {
            let mid = self.damped_goal(at, ctx) - full;
            self.handover_excess = ((y - mid).abs() / full).clamp(0.0, 2.0) - 1.0;
        }
    }

    fn goal_velocity(&self, period: f64) -> f64 {
        if self.goal_per_cycle == 0.0 {
            0.0
        } else {
            self.goal_per_cycle / period
        }
    }

    fn drive(&self, at: &Instant, ctx: &Context, dot: f64, scratch: &mut [f64]) -> Result<Drive> {
        let damped = Kind::Damped(ctx.system);
        let shift = self.shift.value();
        let undamped = |system: &Undamped, s: f64, scratch: &mut [f64]| -> Result<Drive> {
            Ok(Drive {
                kind: Kind::Undamped,
                goal: system.goal + shift,
                goal_vel: 0.0,
                f: system.forcing(s, at.scale, scratch)?,
            })
        };
        // `dot` = sum_i w_i psi_i / sum_j psi_j of the damped weights (eq. 4).
        let f_damped = || self.damped_scale(at, ctx) * self.amplitude * dot;
        match self.active {
            ActiveSystem::Startup => undamped(&self.startup, at.clock, scratch),
            ActiveSystem::Transition(i) if usize::from(i) < self.transitions.len() => {
                undamped(&self.transitions[usize::from(i)].system, at.phase, scratch)
            }
            ActiveSystem::Ending => {
                let sigma = Ending::progress(ctx.ending, at.t);
                let keep = 1.0 - sigma;
                Ok(Drive {
                    kind: damped,
                    goal: keep * self.damped_goal(at, ctx) + sigma * (self.final_position + shift),
                    goal_vel: keep * self.goal_velocity(at.period),
                    f: keep * f_damped(),
                })
            }
            ActiveSystem::Damped | ActiveSystem::Transition(_) => Ok(Drive {
                kind: damped,
                goal: self.damped_goal(at, ctx),
                goal_vel: self.goal_velocity(at.period),
                f: f_damped(),
            }),
        }
    }

    /// The hand-over offset at `at`, faded by `1 - smoothstep` over
    /// `blend_periods * T`.
    fn offset_at(&self, at: &Instant, ctx: &Context) -> f64 {
        self.offset_value(at.t, ctx.blend_periods * at.period)
    }

    /// [`Dof::offset_at`] at time `t`, the fade lasting `length`.
    #[inline(always)]
    fn offset_value(&self, t: f64, length: f64) -> f64 {
        if self.offset == 0.0 {
            return 0.0;
        }
        self.offset * (1.0 - smoothstep((t - self.offset_start) / length))
    }

    /// For a step from cached constants (the fade lasting `blend`): clears
    /// an offset whose fade has finished at `t` (a finished fade stays
    /// finished) and returns whether it did.
    #[inline(always)]
    fn finish_offset(&mut self, t: f64, blend: f64) -> bool {
        let finished = self.offset != 0.0 && t - self.offset_start >= blend;
        if finished {
            self.offset = 0.0;
        }
        finished
    }

    /// Acceleration of the active system at `state` at the current instant
    /// `at`; its drive is kept for the next step's first evaluation.
    fn current_acceleration(
        &mut self,
        state: DofState,
        at: &Instant,
        ctx: &Context,
        dot: f64,
        scratch: &mut [f64],
    ) -> Result<f64> {
        let d = self.drive(at, ctx, dot, scratch)?;
        self.current = Some(d);
        let tau = at.tau;
        Ok(d.kind.acceleration(
            state,
            d.goal + self.offset_at(at, ctx),
            d.goal_vel,
            tau,
            d.f,
        ))
    }

    /// Restarts the offset fade with the offset that makes the active
    /// system's acceleration at `state` equal `a`.
    fn match_acceleration(
        &mut self,
        state: DofState,
        a: f64,
        at: &Instant,
        ctx: &Context,
        dot: f64,
        scratch: &mut [f64],
    ) -> Result<()> {
        let d = self.drive(at, ctx, dot, scratch)?;
        let tau = at.tau;
        self.offset = d
            .kind
            .matching_offset(state, a, d.goal, d.goal_vel, tau, d.f);
        self.offset_start = at.t;
        Ok(())
    }

    /// Onset threshold `onset_fraction * omega * K A` of the active system.
    fn onset_threshold(&self, config: &SwitchingConfig, at: &Instant) -> f64 {
        let a = match self.active {
            ActiveSystem::Transition(i) => self
                .transitions
                .get(usize::from(i))
                .map_or(self.amplitude, |tr| tr.system.amplitude),
            _ => self.amplitude,
        };
        config.onset_fraction * (TAU / at.period) * at.scale * a
    }
}

/// Runs the switching scheme of a [`Plan`] (DESIGN.md, "Switching supervisor").
///
/// Per DOF, [`ActiveSystem::Startup`] (the undamped system, eq. 7, at the
/// clock phase `s = phi_0 + int 2 pi / T dt`) until its first extremum after
/// motion onset (a sign change of `v - g'` once `|v - g'|` exceeded
/// `onset_fraction * omega * K A`), or the fallback after
/// `fallback_periods * T` once the clock phase has left the start-up's
/// learned interval (a demonstration that rests first is learned over its
/// rest, and its hand-over comes later than `fallback_periods * T`); then [`ActiveSystem::Damped`] (eq. 2) at the
/// canonical phase, with the moving goal
/// `g(phi) = goal + goal_per_cycle (phi - phi_handover) / (2 pi)` and
/// `g' = goal_per_cycle / T`; [`ActiveSystem::Transition`] from each
/// transition's `at_phase` to the next extremum; [`ActiveSystem::Ending`]
/// for the end of `duration`: the forcing term fades out
/// (`(1 - smoothstep)`) and the goal moves to the final position
/// (smoothstep) over `ending_periods * T`, finishing `16 tau / alpha`
/// (eight time constants of the damped system) before `duration`, so the DOF
/// is at rest at the final position at `duration`.
///
/// At every switch the new system's goal gets the offset that makes its
/// acceleration equal the old one's at that state (for the damped system
/// `delta = (tau^2 a + alpha tau (v - g') - f) / (alpha beta) - (g - y)`),
/// faded to 0 by a smoothstep over `blend_periods * T`; position and velocity
/// are carried over unchanged. A hand-over to the damped system also scales
/// its stroke about the mid-level `m = g - K A` by
/// `kappa_0 = min(|y - m| / (K A), 2)` when the switch is at a detected
/// extremum (not the fallback), faded to 1 the same way (forcing
/// `K kappa A sum w psi`, goal `g + (K kappa - 1) A`): a start whose
/// amplitude ramps in hands over at a shallow extremum, and the scaled limit
/// cycle passes through it, leaving `delta` only the remainder. The reference DOF's first hand-over sets the
/// canonical phase to the demos' hand-over phase (DESIGN.md 2a); the other
/// DOFs driven by the canonical phase then get the same offset treatment.
///
/// An amplitude scale `K` multiplies every forcing term and moves the damped
/// (peak-level) goal by `(K - 1) A`, so the stroke keeps its mid-level.
///
/// Schedule details: a transition starts only from [`ActiveSystem::Damped`]
/// (one whose `at_phase` passes while the DOF is still in start-up starts at
/// its first damped step); after it, `new_goal` replaces the plan's damped
/// `goal` in `g(phi)` (same anchor `phi_handover`) and `new_amplitude` its
/// `A`. The ending overrides whatever runs when it begins. Switches are
/// decided after each step on the new state, so an extremum is found at the
/// first sample past it; the reference DOF's phase is set to the demos'
/// phase plus `omega` times the time since the linearly interpolated zero
/// crossing.
#[derive(Debug, Clone)]
pub struct Supervisor {
    system: DampedSystem,
    integrator: Integrator,
    basis: VonMisesBasis,
    dofs: Vec<Dof>,
    reference: usize,
    valley_phase: f64,
    config: SwitchingConfig,
    ctx: Context,
    duration: Option<f64>,
    oscillator: PhaseOscillator,
    clock: f64,
    period: ParameterFilter,
    scale: ParameterFilter,
    filter: FilterConfig,
    t: f64,
    y: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    active: Vec<ActiveSystem>,
    /// The damped weights of every DOF, laid out for the feature window.
    table: ForcingTable,
    /// Scratch for the feature windows at the step's start, half and end
    /// phase: [`VonMisesBasis::fast_window_with`] forms windows of up to 33
    /// kernels on the stack and only longer ones here.
    psi: [Vec<f64>; 3],
    /// Per instant and DOF, `sum_i w_i psi_i / sum_j psi_j` of the damped weights.
    dots: [Vec<f64>; 3],
    /// Whether `dots[0]` holds the sums at the current phase: while
    /// every DOF is in start-up, whose drives do not read them, they are
    /// evaluated only for a switch.
    current_features: bool,
    /// Gaussian features (longest undamped basis).
    gauss: Vec<f64>,
    events: EventLog,
    /// The constants of the steady state, when it holds.
    steady: Steady,
}

/// The steady state: semi-implicit Euler, every DOF in the damped system
/// with its hand-over fades finished, every filter settled, no ending yet.
/// Then the period, `tau`, every goal (unless it translates), goal velocity
/// and forcing gain are constant, and [`Supervisor::step`] only advances
/// the state, evaluates the features and forms the accelerations from these
/// constants, with the same operations as the general step (same bits),
/// until the ending's start or the next transition. The same holds in the
/// ending (`ending`: every DOF in [`ActiveSystem::Ending`], filters
/// settled), where the step adds the ending's fade and each DOF's offset
/// fade from the switch into it, and in the start-up (every DOF in
/// [`ActiveSystem::Startup`], filters settled, no ending), where each DOF's
/// start-up forcing is evaluated as the general step does and the schedule
/// is checked every step. In a hand-over ([`Mode::Handover`]: some DOFs
/// still in start-up, the others damped, their offset and amplitude fades
/// running) each DOF's drive is its system's from the constants, the fades
/// as the general step has them, and the schedule is checked every step.
/// It does not keep the drives (`Dof::current`) that only RK4 reuses.
#[derive(Debug, Clone)]
struct Steady {
    /// Whether the steady state holds and the constants are current.
    valid: bool,
    /// Which one.
    mode: Mode,
    /// The offset fades' length `blend_periods T` (s).
    blend: f64,
    /// The time (s) from which the ending begins (infinite without a duration).
    ending_at: f64,
    /// The smallest `at_phase` of the DOFs' next transitions (rad, unwrapped).
    next_transition: f64,
    /// Time constant `tau = T / (2 pi)` (s).
    tau: f64,
    /// Per DOF.
    dofs: Vec<SteadyDof>,
}

/// The systems of a [`Steady`] state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Every DOF damped ([`Supervisor::steady_step`]).
    Damped,
    /// Every DOF in the ending ([`Supervisor::ending_step`]).
    Ending,
    /// Every DOF in start-up ([`Supervisor::startup_step`]).
    Startup,
    /// Every DOF in start-up (no offset) or damped (fades running or not),
    /// not all in the same one with their fades finished
    /// ([`Supervisor::handover_step`]).
    Handover,
}

/// The constants of one DOF in the steady state.
#[derive(Debug, Clone, Copy, Default)]
struct SteadyDof {
    /// `goal + (K - 1) A` of [`Dof::damped_goal`].
    base: f64,
    /// The whole goal when it does not translate.
    goal: f64,
    /// Goal advance per stroke (0: the goal does not translate).
    goal_per_cycle: f64,
    /// The goal shift `D`.
    shift: f64,
    /// The goal velocity.
    goal_vel: f64,
    /// The forcing gain `K A`.
    gain: f64,
    /// The ending's goal `final_position + D`.
    final_goal: f64,
    /// The start-up system's goal plus `D`.
    startup_goal: f64,
}

impl SteadyDof {
    /// `UndampedSystem::acceleration` of the start-up at its constant goal
    /// plus the offset 0, for position `y` and forcing `f`.
    #[inline(always)]
    fn startup_acceleration(&self, y: f64, f: f64, tau: f64) -> f64 {
        (((self.startup_goal + 0.0) - y) + f) / (tau * tau)
    }

    /// [`Dof::damped_goal`] at the unwrapped canonical phase `phase`.
    #[inline]
    fn damped_goal(&self, phase: f64, handover_phase: f64) -> f64 {
        if self.goal_per_cycle == 0.0 {
            self.goal
        } else {
            let translation = self.goal_per_cycle * (phase - handover_phase) / TAU;
            (self.base + translation) + self.shift
        }
    }
}

impl Steady {
    fn new(n: usize) -> Self {
        Self {
            valid: false,
            mode: Mode::Damped,
            blend: 0.0,
            ending_at: f64::INFINITY,
            next_transition: f64::INFINITY,
            tau: 1.0,
            dofs: vec![SteadyDof::default(); n],
        }
    }
}

impl Supervisor {
    /// A supervisor for `plan` at period `period` (s) from the states `start`
    /// (one per DOF), every DOF in [`ActiveSystem::Startup`]. With
    /// `duration` (s) the motion comes to rest at each DOF's final position at
    /// that time.
    ///
    /// # Errors
    /// Every inconsistency of the plan or the arguments: [`Error::NoDofs`],
    /// [`Error::StartLength`], [`Error::ReferenceOutOfRange`],
    /// [`Error::WeightCount`], [`Error::NonFinite`], [`Error::NegativeAmplitude`],
    /// [`Error::NotPositive`] (period, duration, schedule fields),
    /// [`Error::InvalidOnsetFraction`], [`Error::TransitionOrder`],
    /// [`Error::Basis`] (kernel counts, widths, intervals) and
    /// [`Error::Dynamics`] (gains).
    pub fn new(
        plan: &Plan,
        period: f64,
        start: &[DofState],
        duration: Option<f64>,
    ) -> Result<Self> {
        let n = plan.dofs.len();
        if n == 0 {
            return Err(Error::NoDofs);
        }
        if start.len() != n {
            return Err(Error::StartLength {
                found: start.len(),
                expected: n,
            });
        }
        if plan.reference >= n {
            return Err(Error::ReferenceOutOfRange {
                reference: plan.reference,
                dofs: n,
            });
        }
        let period = positive(period, "period")?;
        let duration = duration.map(|d| positive(d, "duration")).transpose()?;
        let system = DampedSystem::new(plan.alpha, plan.beta)?;
        let basis = VonMisesBasis::new(plan.basis.clone())?;
        let initial_phase = finite(plan.initial_phase, "initial_phase", None)?;
        let handover_phase = finite(plan.handover_phase, "handover_phase", None)?;
        let valley_phase = finite(plan.valley_phase, "valley_phase", None)?;
        let config = validate_switching(&plan.switching)?;
        let filter = FilterConfig::default();
        let tc = filter.time_constant(period)?;

        let mut dofs = Vec::with_capacity(n);
        for (d, (dp, s)) in plan.dofs.iter().zip(start).enumerate() {
            finite(s.y, "start position", Some(d))?;
            finite(s.v, "start velocity", Some(d))?;
            let startup = Undamped::new(&dp.startup, d, ActiveSystem::Startup)?;
            check_weights(
                &dp.damped.weights,
                basis.n_kernels(),
                d,
                ActiveSystem::Damped,
            )?;
            if dp.transitions.len() > MAX_TRANSITIONS {
                return Err(Error::TooManyTransitions {
                    dof: d,
                    found: dp.transitions.len(),
                    max: MAX_TRANSITIONS,
                });
            }
            let mut transitions = Vec::with_capacity(dp.transitions.len());
            let mut previous = f64::NEG_INFINITY;
            // `index` counts up from 0 like `i`; the check above keeps it in range.
            for ((i, tp), index) in dp.transitions.iter().enumerate().zip(0..=u16::MAX) {
                let at_phase = finite(tp.at_phase, "transition at_phase", Some(d))?;
                if at_phase <= previous {
                    return Err(Error::TransitionOrder {
                        dof: d,
                        index: i,
                        at_phase,
                        previous,
                    });
                }
                previous = at_phase;
                transitions.push(Transition {
                    at_phase,
                    system: Undamped::new(&tp.system, d, ActiveSystem::Transition(index))?,
                    new_goal: finite(tp.new_goal, "transition new_goal", Some(d))?,
                    new_amplitude: amplitude(
                        tp.new_amplitude,
                        "transition new_amplitude",
                        Some(d),
                    )?,
                });
            }
            let goal_per_cycle = finite(dp.damped.goal_per_cycle, "goal_per_cycle", Some(d))?;
            dofs.push(Dof {
                startup,
                goal: finite(dp.damped.goal, "damped goal", Some(d))?,
                goal_per_cycle,
                amplitude: amplitude(dp.damped.amplitude, "damped amplitude", Some(d))?,
                transitions,
                next_transition: 0,
                final_position: finite(dp.final_position, "final_position", Some(d))?,
                shift: ParameterFilter::new(0.0, tc)?,
                active: ActiveSystem::Startup,
                pending: None,
                offset: 0.0,
                offset_start: 0.0,
                handover_excess: 0.0,
                handover_start: 0.0,
                detector: ExtremumDetector::new(s.v - goal_per_cycle / period),
                current: None,
            });
        }
        let capacity = dofs
            .iter()
            .map(|d| 3 + 2 * d.transitions.len())
            .sum::<usize>()
            + EVENT_SLACK;
        let gauss_len = dofs
            .iter()
            .flat_map(|d| {
                std::iter::once(d.startup.weights.len())
                    .chain(d.transitions.iter().map(|t| t.system.weights.len()))
            })
            .max()
            .unwrap_or(0);
        let weights: Vec<&[f64]> = plan
            .dofs
            .iter()
            .map(|d| d.damped.weights.as_slice())
            .collect();
        let table = ForcingTable::new(&weights, basis.n_kernels(), basis.window_len())?;
        let k = basis.window_len();
        let mut supervisor = Self {
            system,
            integrator: Integrator::default(),
            dofs,
            reference: plan.reference,
            valley_phase,
            ctx: Context {
                system,
                handover_phase,
                blend_periods: config.blend_periods,
                ending: None,
            },
            config,
            duration,
            oscillator: PhaseOscillator::new(initial_phase, period)?,
            clock: initial_phase,
            period: ParameterFilter::new(period, tc)?,
            scale: ParameterFilter::new(1.0, tc)?,
            filter,
            t: 0.0,
            y: start.iter().map(|s| s.y).collect(),
            v: start.iter().map(|s| s.v).collect(),
            a: vec![0.0; n],
            active: vec![ActiveSystem::Startup; n],
            table,
            psi: [vec![0.0; k], vec![0.0; k], vec![0.0; k]],
            dots: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            current_features: false,
            gauss: vec![0.0; gauss_len],
            basis,
            events: EventLog::with_capacity(capacity),
            steady: Steady::new(n),
        };
        supervisor.refresh()?;
        supervisor.update_steady();
        Ok(supervisor)
    }

    /// Uses `integrator` from now on (default [`Integrator::SemiImplicitEuler`];
    /// [`Integrator::Rk4`] evaluates the forcing terms at the sub-step phases).
    #[must_use]
    pub fn with_integrator(mut self, integrator: Integrator) -> Self {
        // The steady step does not keep the drives RK4 reuses; the same
        // integrator keeps the constants.
        if integrator != self.integrator {
            self.steady.valid = false;
        }
        self.integrator = integrator;
        for dof in &mut self.dofs {
            dof.current = None;
        }
        self
    }

    /// The inputs shared by every DOF `offset` seconds after the current time.
    fn instant(&self, offset: f64) -> Instant {
        let advance = self.oscillator.omega() * offset;
        Instant {
            t: self.t + offset,
            phase: self.oscillator.unwrapped_phase() + advance,
            clock: self.clock + advance,
            period: self.oscillator.period(),
            tau: self.oscillator.period() / TAU,
            scale: self.scale.value(),
        }
    }

    /// Advances every DOF by `dt` seconds, then applies the switches due at
    /// the new state. Never allocates.
    ///
    /// # Errors
    /// [`Error::NotPositive`] if `dt` is not positive and finite (nothing changes then).
    pub fn step(&mut self, dt: f64) -> Result<()> {
        let dt = positive(dt, "dt")?;
        if self.steady.valid {
            // The steady cycles first: one test, no jump table.
            if self.steady.mode == Mode::Damped {
                return self.steady_step(dt);
            }
            return self.cached_step(dt);
        }
        let rk4 = self.integrator == Integrator::Rk4;
        let half = 0.5 * dt;
        if rk4 {
            let phi = self.oscillator.phase();
            let omega = self.oscillator.omega();
            self.features(1, phi + omega * half)?;
            self.features(2, phi + omega * dt)?;
        }
        if !rk4 {
            // Semi-implicit Euler needs only the acceleration at the current
            // state and instant, which `refresh` (or a switch) already left in
            // `a`: `v += a dt; y += v dt`, as `Integrator::SemiImplicitEuler`.
            for ((y, v), &a) in self.y.iter_mut().zip(&mut self.v).zip(&self.a) {
                *v += a * dt;
                *y += *v * dt;
            }
        }
        let tau = self.oscillator.tau();
        let instants = if rk4 {
            [self.instant(0.0), self.instant(half), self.instant(dt)]
        } else {
            [self.instant(0.0); 3]
        };
        for (d, dof) in self.dofs.iter().enumerate().filter(|_| rk4) {
            let mut drives = [None; 3];
            for (k, slot) in drives.iter_mut().enumerate() {
                let at = &instants[k];
                let drive = match (k, dof.current) {
                    (0, Some(drive)) => drive,
                    _ => dof.drive(at, &self.ctx, self.dots[k][d], &mut self.gauss)?,
                };
                *slot = Some((drive, dof.offset_at(at, &self.ctx)));
            }
            let mut state = DofState::new(self.y[d], self.v[d]);
            self.integrator.step(&mut state, dt, |offset, y, v| {
                let k = if offset <= 0.0 {
                    0
                } else if offset <= half {
                    1
                } else {
                    2
                };
                drives[k].or(drives[0]).map_or(0.0, |(dr, off)| {
                    dr.kind
                        .acceleration(DofState::new(y, v), dr.goal + off, dr.goal_vel, tau, dr.f)
                })
            })?;
            self.y[d] = state.y;
            self.v[d] = state.v;
        }
        let omega = self.oscillator.omega();
        self.oscillator.step(dt)?;
        self.clock += omega * dt;
        self.t += dt;
        let period = step_unless_settled(&mut self.period, dt)?;
        if period.to_bits() != self.oscillator.period().to_bits() {
            self.oscillator.set_period(period)?;
        }
        step_unless_settled(&mut self.scale, dt)?;
        for dof in &mut self.dofs {
            step_unless_settled(&mut dof.shift, dt)?;
            // A finished fade stays finished (also if the period grows later).
            if dof.offset != 0.0 && self.t - dof.offset_start >= self.ctx.blend_periods * period {
                dof.offset = 0.0;
            }
            if dof.handover_excess != 0.0
                && self.t - dof.handover_start >= self.ctx.blend_periods * period
            {
                dof.handover_excess = 0.0;
            }
        }
        self.refresh()?;
        self.supervise(dt)?;
        self.update_steady();
        Ok(())
    }

    /// [`Supervisor::step`] from the constants of a [`Steady`] state other
    /// than the steady cycles.
    #[inline(never)]
    fn cached_step(&mut self, dt: f64) -> Result<()> {
        match self.steady.mode {
            Mode::Ending => self.ending_step(dt),
            Mode::Startup => self.startup_step(dt),
            // (Not called for the steady cycles, which it would step as well.)
            Mode::Handover | Mode::Damped => self.handover_step(dt),
        }
    }

    /// Steps `steps` times by `dt`, exactly as as many calls of
    /// [`Supervisor::step`], handing each step's result to `visit` (a batch
    /// reproduction records its samples there): every DOF's position,
    /// velocity and acceleration in DOF order ([`Visit::dof`]), then the
    /// supervisor ([`Visit::step`]); stops at the first error of a step or
    /// of `visit`. The steady cycles' step is inlined into the loop and `dt`
    /// is checked once. Never allocates.
    ///
    /// # Errors
    /// [`Error::NotPositive`] if `dt` is not positive and finite (no step is
    /// taken then), or the first error of a step or of `visit`.
    pub fn run<V: Visit>(&mut self, dt: f64, steps: usize, visit: &mut V) -> Result<(), V::Error> {
        let dt = positive(dt, "dt")?;
        for _ in 0..steps {
            if self.steady.valid && self.steady.mode == Mode::Damped {
                self.steady_cycle(dt)?;
            } else {
                self.step(dt)?;
            }
            for ((&y, &v), &a) in self.y.iter().zip(&self.v).zip(&self.a) {
                visit.dof(y, v, a);
            }
            visit.step(self)?;
        }
        Ok(())
    }

    /// Advances the phases and time by `dt` as the general step does.
    #[inline(always)]
    fn advance(&mut self, dt: f64) -> Result<()> {
        let omega = self.oscillator.omega();
        self.oscillator.step(dt)?;
        self.clock += omega * dt;
        self.t += dt;
        Ok(())
    }

    /// [`Supervisor::advance`], then the features at the new phase.
    #[inline(always)]
    fn advance_with_features(&mut self, dt: f64) -> Result<()> {
        self.advance(dt)?;
        self.features(0, self.oscillator.phase())
    }

    /// [`Supervisor::step`] in the steady state ([`Steady`]): the same
    /// operations on the same values as the general step, without the
    /// filters, fades and schedule checks that cannot change anything.
    fn steady_step(&mut self, dt: f64) -> Result<()> {
        self.steady_cycle(dt)
    }

    /// [`Supervisor::steady_step`]'s body, inlined into
    /// [`Supervisor::run`]'s loop.
    #[inline(always)]
    fn steady_cycle(&mut self, dt: f64) -> Result<()> {
        // The features depend only on the phase, so each DOF's semi-implicit
        // Euler update (`v += a dt; y += v dt`) is done in the same pass as its
        // new acceleration (same operations, same bits).
        self.advance_with_features(dt)?;
        let phase = self.oscillator.unwrapped_phase();
        let steady = &self.steady;
        // The ending or a transition is due: the general schedule after the
        // step.
        let due = |t: f64| t >= steady.ending_at || phase >= steady.next_transition;
        let (alpha, beta) = (self.system.alpha(), self.system.beta());
        let tau = steady.tau;
        let handover_phase = self.ctx.handover_phase;
        let state = self.y.iter_mut().zip(&mut self.v);
        let per_dof = steady.dofs.iter().zip(&self.dots[0]).zip(state);
        for (a, ((c, &dot), (y, v))) in self.a.iter_mut().zip(per_dof) {
            *v += *a * dt;
            *y += *v * dt;
            let (y, v) = (*y, *v);
            // `Dof::damped_goal` and `Dof::drive` with the constants.
            let goal = c.damped_goal(phase, handover_phase);
            let f = c.gain * dot;
            // `DampedSystem::acceleration` at the goal plus the (finished) offset 0.
            let spring = alpha * (beta * ((goal + 0.0) - y) - tau * (v - c.goal_vel));
            *a = (spring + f) / (tau * tau);
        }
        if due(self.t) {
            self.steady.valid = false;
            self.supervise(dt)?;
            self.update_steady();
        }
        Ok(())
    }

    /// [`Supervisor::step`] in the ending with settled parameters
    /// ([`Steady`] with `ending`): the general step's operations on the same
    /// values, the ending's drive (`Dof::drive`) from the constants, each
    /// DOF's offset fade (`Dof::offset_at`) as the general step has it; the
    /// schedule has nothing left to decide.
    fn ending_step(&mut self, dt: f64) -> Result<()> {
        self.advance_with_features(dt)?;
        let (t, phase) = (self.t, self.oscillator.unwrapped_phase());
        let steady = &self.steady;
        let (alpha, beta) = (self.system.alpha(), self.system.beta());
        let (tau, blend) = (steady.tau, steady.blend);
        let handover_phase = self.ctx.handover_phase;
        let sigma = Ending::progress(self.ctx.ending, t);
        let keep = 1.0 - sigma;
        let state = self.y.iter_mut().zip(&mut self.v);
        let constants = steady.dofs.iter().zip(&mut self.dofs);
        let per_dof = constants.zip(&self.dots[0]).zip(state);
        for (a, (((c, dof), &dot), (y, v))) in self.a.iter_mut().zip(per_dof) {
            *v += *a * dt;
            *y += *v * dt;
            let (y, v) = (*y, *v);
            dof.finish_offset(t, blend);
            let offset = dof.offset_value(t, blend);
            let goal = keep * c.damped_goal(phase, handover_phase) + sigma * c.final_goal;
            let goal_vel = keep * c.goal_vel;
            let f = keep * (c.gain * dot);
            // `DampedSystem::acceleration` at the goal plus the offset.
            let spring = alpha * (beta * ((goal + offset) - y) - tau * (v - goal_vel));
            *a = (spring + f) / (tau * tau);
        }
        Ok(())
    }

    /// [`Supervisor::step`] in the start-up with settled parameters
    /// ([`Steady`] in [`Mode::Startup`]): the general step's operations on
    /// the same values, each DOF's start-up drive (`Dof::drive`) with its
    /// constant goal (no offset before a switch; the damped features are not
    /// needed, as in `Supervisor::refresh`), then the schedule's checks.
    fn startup_step(&mut self, dt: f64) -> Result<()> {
        self.advance(dt)?;
        self.current_features = false;
        let (clock, scale, tau) = (self.clock, self.scale.value(), self.steady.tau);
        let state = self.y.iter_mut().zip(&mut self.v);
        let constants = self.steady.dofs.iter().zip(&self.dofs);
        for (a, ((c, dof), (y, v))) in self.a.iter_mut().zip(constants.zip(state)) {
            *v += *a * dt;
            *y += *v * dt;
            let f = dof.startup.forcing(clock, scale, &mut self.gauss)?;
            *a = c.startup_acceleration(*y, f, tau);
        }
        let switches = self.events.switches();
        self.supervise(dt)?;
        if self.ctx.ending.is_some() || self.events.switches() != switches {
            self.update_steady();
        }
        Ok(())
    }

    /// [`Supervisor::step`] in a hand-over with settled parameters
    /// ([`Steady`] in [`Mode::Handover`]): the general step's operations on
    /// the same values, each DOF's drive (`Dof::drive`) from the constants,
    /// a start-up DOF's forcing as the general step evaluates it, a damped
    /// DOF's amplitude fade (`Dof::damped_scale`) and offset fade
    /// (`Dof::offset_at`) as the general step has them; then the schedule's
    /// checks. The constants are renewed when a fade finishes, a DOF
    /// switches or the ending begins.
    fn handover_step(&mut self, dt: f64) -> Result<()> {
        self.advance_with_features(dt)?;
        let (t, phase, clock) = (self.t, self.oscillator.unwrapped_phase(), self.clock);
        let scale = self.scale.value();
        let steady = &self.steady;
        let (alpha, beta) = (self.system.alpha(), self.system.beta());
        let (tau, blend) = (steady.tau, steady.blend);
        let handover_phase = self.ctx.handover_phase;
        let mut finished = false;
        let state = self.y.iter_mut().zip(&mut self.v);
        let constants = steady.dofs.iter().zip(&mut self.dofs);
        let per_dof = constants.zip(&self.dots[0]).zip(state);
        for (a, (((c, dof), &dot), (y, v))) in self.a.iter_mut().zip(per_dof) {
            *v += *a * dt;
            *y += *v * dt;
            let (y, v) = (*y, *v);
            if dof.active == ActiveSystem::Startup {
                let f = dof.startup.forcing(clock, scale, &mut self.gauss)?;
                *a = c.startup_acceleration(y, f, tau);
                continue;
            }
            // The constants hold the amplitude fade only when it had finished.
            let fading = dof.handover_excess != 0.0;
            finished |= dof.finish_offset(t, blend);
            if fading && t - dof.handover_start >= blend {
                dof.handover_excess = 0.0;
                finished = true;
            }
            let offset = dof.offset_value(t, blend);
            let (goal, gain) = if fading {
                // `Dof::damped_scale` with its fade, `Dof::damped_goal` with it.
                let k = dof.scale_at(t, scale, blend);
                let base = dof.goal + (k - 1.0) * dof.amplitude;
                let faded = SteadyDof {
                    base,
                    goal: (base + 0.0) + c.shift,
                    ..*c
                };
                (faded.damped_goal(phase, handover_phase), k * dof.amplitude)
            } else {
                (c.damped_goal(phase, handover_phase), c.gain)
            };
            let f = gain * dot;
            // `DampedSystem::acceleration` at the goal plus the offset.
            let spring = alpha * (beta * ((goal + offset) - y) - tau * (v - c.goal_vel));
            *a = (spring + f) / (tau * tau);
        }
        let switches = self.events.switches();
        self.supervise(dt)?;
        if finished || self.ctx.ending.is_some() || self.events.switches() != switches {
            self.update_steady();
        }
        Ok(())
    }

    /// Checks whether the steady state ([`Steady`]) holds and, if so,
    /// computes its constants as the general step would.
    fn update_steady(&mut self) {
        let settled = self.period.is_settled()
            && self.scale.is_settled()
            && self.oscillator.period().to_bits() == self.period.value().to_bits();
        // Before the ending every DOF is damped with its fades finished (or
        // in start-up, before any switch); in the ending, every DOF has
        // switched to it (the offset fades run on).
        let mode = match (self.ctx.ending, self.dofs.first().map(|d| d.active)) {
            (Some(_), _) => Mode::Ending,
            (None, Some(ActiveSystem::Startup)) => Mode::Startup,
            _ => Mode::Damped,
        };
        let dofs = self.dofs.iter().all(|d| {
            let fades = d.handover_excess == 0.0 && d.shift.is_settled();
            match mode {
                Mode::Ending => d.active == ActiveSystem::Ending && fades,
                Mode::Startup => d.active == ActiveSystem::Startup && d.offset == 0.0 && fades,
                Mode::Damped => d.active == ActiveSystem::Damped && d.offset == 0.0 && fades,
                Mode::Handover => false,
            }
        });
        // Otherwise a hand-over: each DOF in start-up or damped, whatever its fades.
        let handover = !dofs
            && mode != Mode::Ending
            && self.dofs.iter().all(|d| {
                d.shift.is_settled()
                    && match d.active {
                        ActiveSystem::Startup => d.offset == 0.0 && d.handover_excess == 0.0,
                        ActiveSystem::Damped => true,
                        _ => false,
                    }
            });
        let valid =
            self.integrator == Integrator::SemiImplicitEuler && settled && (dofs || handover);
        self.steady.valid = valid;
        if !valid {
            return;
        }
        let mode = if handover { Mode::Handover } else { mode };
        let at = self.instant(0.0);
        self.steady.mode = mode;
        self.steady.blend = self.ctx.blend_periods * at.period;
        self.steady.tau = at.tau;
        self.steady.ending_at = self.duration.map_or(f64::INFINITY, |duration| {
            let length = self.config.ending_periods * at.period;
            let settle = SETTLE_TIME_CONSTANTS * 2.0 * (at.period / TAU) / self.system.alpha();
            duration - length - settle
        });
        self.steady.next_transition = self
            .dofs
            .iter()
            .filter_map(|d| d.transitions.get(d.next_transition))
            .map(|tr| tr.at_phase)
            .fold(f64::INFINITY, f64::min);
        for (c, dof) in self.steady.dofs.iter_mut().zip(&self.dofs) {
            let base = dof.goal + (dof.damped_scale(&at, &self.ctx) - 1.0) * dof.amplitude;
            *c = SteadyDof {
                base,
                goal: (base + 0.0) + dof.shift.value(),
                goal_per_cycle: dof.goal_per_cycle,
                shift: dof.shift.value(),
                goal_vel: dof.goal_velocity(at.period),
                gain: dof.damped_scale(&at, &self.ctx) * dof.amplitude,
                final_goal: dof.final_position + dof.shift.value(),
                startup_goal: dof.startup.goal + dof.shift.value(),
            };
        }
    }

    /// Every DOF's normalised weighted sum at phase `phi` into `dots[k]`,
    /// from the feature window (formed on the stack, or in `psi[k]` when it
    /// is longer than 33 kernels).
    #[inline(always)]
    fn features(&mut self, k: usize, phi: f64) -> Result<()> {
        let (table, dots) = (&mut self.table, &mut self.dots[k]);
        // `psi[k]` (scratch for the window) and `dots[k]` have the table's
        // lengths (from `new`), and `first` is below N; the sums are formed
        // in the window's own dispatched code.
        self.basis.fast_window_with(
            phi,
            &mut self.psi[k],
            #[inline(always)]
            |first, psi| table.weighted_into_undispatched(first, psi, dots),
        )?;
        if k == 0 {
            self.current_features = true;
        }
        Ok(())
    }

    /// Recomputes the features at the current phase (unless every DOF is in
    /// start-up) and every acceleration.
    fn refresh(&mut self) -> Result<()> {
        self.current_features = false;
        if self.dofs.iter().any(|d| d.active != ActiveSystem::Startup) {
            self.features(0, self.oscillator.phase())?;
        }
        let at = self.instant(0.0);
        for (d, dof) in self.dofs.iter_mut().enumerate() {
            let state = DofState::new(self.y[d], self.v[d]);
            self.a[d] =
                dof.current_acceleration(state, &at, &self.ctx, self.dots[0][d], &mut self.gauss)?;
        }
        Ok(())
    }

    /// Decides and applies the switches due at the current state (`dt`: the
    /// step just taken, for the extremum's sub-step instant).
    fn supervise(&mut self, dt: f64) -> Result<()> {
        let at = self.instant(0.0);
        let omega = self.oscillator.omega();
        if let (Some(duration), None) = (self.duration, self.ctx.ending) {
            let length = self.config.ending_periods * at.period;
            // The fade ends `SETTLE_TIME_CONSTANTS` damped time constants
            // `2 tau / alpha` before `duration`, so the DOFs are at rest then.
            let settle = SETTLE_TIME_CONSTANTS * 2.0 * (at.period / TAU) / self.system.alpha();
            if at.t >= duration - length - settle {
                self.ctx.ending = Some(Ending {
                    start: at.t,
                    length,
                });
            }
        }
        let ending = self.ctx.ending.is_some();
        let mut phase_jump = None;
        for (d, dof) in self.dofs.iter_mut().enumerate() {
            let extremum = match dof.active {
                ActiveSystem::Startup | ActiveSystem::Transition(_) => {
                    let detrended = self.v[d] - dof.goal_velocity(at.period);
                    let threshold = dof.onset_threshold(&self.config, &at);
                    dof.detector.update(detrended, threshold)
                }
                _ => None,
            };
            let at_extremum = extremum.is_some();
            let to = match dof.active {
                ActiveSystem::Ending => None,
                _ if ending => Some(ActiveSystem::Ending),
                ActiveSystem::Startup => {
                    if let Some((kind, r)) = extremum {
                        if d == self.reference {
                            let target =
                                handover_target(kind, self.ctx.handover_phase, self.valley_phase);
                            // The extremum was a fraction r into the last step.
                            phase_jump = Some(target + omega * dt * (1.0 - r));
                        }
                        Some(ActiveSystem::Damped)
                    } else if at.t >= self.config.fallback_periods * at.period
                        // Past the start-up's learned interval of `s`.
                        && at.clock >= dof.startup.basis.interval().1
                    {
                        Some(ActiveSystem::Damped)
                    } else {
                        None
                    }
                }
                ActiveSystem::Damped => dof
                    .transitions
                    .get(dof.next_transition)
                    .filter(|tr| at.phase >= tr.at_phase)
                    .and_then(|_| u16::try_from(dof.next_transition).ok())
                    .map(ActiveSystem::Transition),
                ActiveSystem::Transition(_) => extremum.map(|_| ActiveSystem::Damped),
            };
            dof.pending = to.map(|to| Pending { to, at_extremum });
        }
        if let Some(target) = phase_jump {
            self.jump_phase(target)?;
        }
        for d in 0..self.dofs.len() {
            if let Some(p) = self.dofs[d].pending.take() {
                self.switch(d, p.to, p.at_extremum)?;
            }
        }
        Ok(())
    }

    /// Sets the canonical phase to `target` and re-matches the accelerations
    /// of the DOFs that run on it and do not switch now.
    fn jump_phase(&mut self, target: f64) -> Result<()> {
        self.oscillator.set_unwrapped_phase(target)?;
        self.features(0, self.oscillator.phase())?;
        let at = self.instant(0.0);
        for (d, dof) in self.dofs.iter_mut().enumerate() {
            if dof.active != ActiveSystem::Startup && dof.pending.is_none() {
                let state = DofState::new(self.y[d], self.v[d]);
                dof.match_acceleration(
                    state,
                    self.a[d],
                    &at,
                    &self.ctx,
                    self.dots[0][d],
                    &mut self.gauss,
                )?;
            }
            let state = DofState::new(self.y[d], self.v[d]);
            self.a[d] =
                dof.current_acceleration(state, &at, &self.ctx, self.dots[0][d], &mut self.gauss)?;
        }
        Ok(())
    }

    /// Switches DOF `d` to `to` with acceleration continuity and records the event.
    fn switch(&mut self, d: usize, to: ActiveSystem, at_extremum: bool) -> Result<()> {
        if !self.current_features {
            self.features(0, self.oscillator.phase())?;
        }
        let at = self.instant(0.0);
        let state = DofState::new(self.y[d], self.v[d]);
        let a_before = self.a[d];
        let dof = &mut self.dofs[d];
        let from = dof.active;
        if let ActiveSystem::Transition(i) = from
            && let Some(tr) = dof.transitions.get(usize::from(i))
        {
            dof.goal = tr.new_goal;
            dof.amplitude = tr.new_amplitude;
        }
        if let ActiveSystem::Transition(i) = to {
            dof.next_transition = usize::from(i) + 1;
        }
        dof.active = to;
        dof.detector = ExtremumDetector::new(state.v - dof.goal_velocity(at.period));
        if to == ActiveSystem::Damped && at_extremum {
            dof.start_handover_scale(state.y, &at, &self.ctx);
        } else {
            dof.handover_excess = 0.0;
        }
        dof.match_acceleration(
            state,
            a_before,
            &at,
            &self.ctx,
            self.dots[0][d],
            &mut self.gauss,
        )?;
        let a_after =
            dof.current_acceleration(state, &at, &self.ctx, self.dots[0][d], &mut self.gauss)?;
        self.a[d] = a_after;
        self.active[d] = to;
        self.events.push(Event {
            t: at.t,
            phase: self.oscillator.phase(),
            dof: d,
            from,
            to,
            y: state.y,
            v: state.v,
            a_before,
            a_after,
        });
        Ok(())
    }

    /// Requests a new period `T` (s), followed smoothly (first-order filter,
    /// time constant `0.25 T`); the damped and undamped `tau = T / (2 pi)`, the
    /// canonical and clock phases follow it.
    ///
    /// # Errors
    /// [`Error::NotPositive`] unless `period` is positive and finite.
    pub fn set_period(&mut self, period: f64) -> Result<()> {
        let period = positive(period, "period")?;
        let tc = self.filter.time_constant(period)?;
        self.steady.valid = false;
        self.period.set_target(period)?;
        self.period.set_time_constant(tc)?;
        self.scale.set_time_constant(tc)?;
        for dof in &mut self.dofs {
            dof.shift.set_time_constant(tc)?;
        }
        Ok(())
    }

    /// Requests an amplitude scale `K` (1 = as planned), followed smoothly.
    /// The scale requested already (the same bits) changes nothing, and
    /// keeps the steady state's constants.
    ///
    /// # Errors
    /// [`Error::NonFinite`] or [`Error::NegativeAmplitude`].
    pub fn set_amplitude_scale(&mut self, scale: f64) -> Result<()> {
        let scale = amplitude(scale, "amplitude scale", None)?;
        if scale.to_bits() != self.scale.target().to_bits() {
            self.steady.valid = false;
        }
        Ok(self.scale.set_target(scale)?)
    }

    /// Requests a shift `D` of every goal of DOF `dof` (start-up, damped,
    /// transition and final), followed smoothly. The shift requested
    /// already (the same bits) changes nothing, and keeps the steady state's
    /// constants.
    ///
    /// # Errors
    /// [`Error::UnknownDof`] or [`Error::NonFinite`].
    pub fn set_goal_shift(&mut self, dof: usize, shift: f64) -> Result<()> {
        let dofs = self.dofs.len();
        let shift = finite(shift, "goal shift", Some(dof))?;
        let d = self
            .dofs
            .get_mut(dof)
            .ok_or(Error::UnknownDof { dof, dofs })?;
        if shift.to_bits() != d.shift.target().to_bits() {
            self.steady.valid = false;
        }
        Ok(d.shift.set_target(shift)?)
    }

    /// Displaces DOF `dof` by `dy` and `dv` (a perturbation); the active
    /// system pulls it back.
    ///
    /// # Errors
    /// [`Error::UnknownDof`] or [`Error::NonFinite`].
    pub fn perturb(&mut self, dof: usize, dy: f64, dv: f64) -> Result<()> {
        if dof >= self.dofs.len() {
            return Err(Error::UnknownDof {
                dof,
                dofs: self.dofs.len(),
            });
        }
        let dy = finite(dy, "perturbation dy", Some(dof))?;
        let dv = finite(dv, "perturbation dv", Some(dof))?;
        self.y[dof] += dy;
        self.v[dof] += dv;
        self.refresh()
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.y.len()
    }

    /// Time since the start (s).
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Canonical phase, wrapped to `[0, 2 pi)` (rad).
    pub fn phase(&self) -> f64 {
        self.oscillator.phase()
    }

    /// Unwrapped canonical phase (rad).
    pub fn unwrapped_phase(&self) -> f64 {
        self.oscillator.unwrapped_phase()
    }

    /// Unwrapped clock phase `phi_0 + int 2 pi / T dt` of the start-up systems (rad).
    pub fn clock_phase(&self) -> f64 {
        self.clock
    }

    /// Current (filtered) period `T` (s).
    pub fn period(&self) -> f64 {
        self.oscillator.period()
    }

    /// Current (filtered) amplitude scale `K`.
    pub fn amplitude_scale(&self) -> f64 {
        self.scale.value()
    }

    /// Position per DOF.
    pub fn position(&self) -> &[f64] {
        &self.y
    }

    /// Velocity per DOF (units/s).
    pub fn velocity(&self) -> &[f64] {
        &self.v
    }

    /// Acceleration per DOF, of the active system at the current state (units/s^2).
    pub fn acceleration(&self) -> &[f64] {
        &self.a
    }

    /// Active system per DOF.
    pub fn active(&self) -> &[ActiveSystem] {
        &self.active
    }

    /// Every switch so far, in order.
    pub fn events(&self) -> &[Event] {
        self.events.events()
    }

    /// Switches not recorded because the event buffer was full.
    pub fn dropped_events(&self) -> usize {
        self.events.dropped()
    }

    /// The integrator in use.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// The damped system (gains `alpha`, `beta`).
    pub fn system(&self) -> DampedSystem {
        self.system
    }
}

/// Steps `filter` by `dt` (validated by the caller) unless it is settled;
/// returns its value.
fn step_unless_settled(filter: &mut ParameterFilter, dt: f64) -> Result<f64> {
    if filter.is_settled() {
        Ok(filter.value())
    } else {
        Ok(filter.step(dt)?)
    }
}

/// Validates the schedule parameters.
fn validate_switching(config: &SwitchingConfig) -> Result<SwitchingConfig> {
    let onset = config.onset_fraction;
    if !(onset.is_finite() && (0.0..1.0).contains(&onset)) {
        return Err(Error::InvalidOnsetFraction { value: onset });
    }
    positive(config.fallback_periods, "fallback_periods")?;
    positive(config.blend_periods, "blend_periods")?;
    positive(config.ending_periods, "ending_periods")?;
    Ok(config.clone())
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use cyclic_basis::{BasisConfig, GaussianConfig};

    use super::*;
    use crate::plan::{DampedPlan, DofPlan, TransitionPlan};

    fn undamped(goal: f64) -> UndampedPlan {
        UndampedPlan {
            basis: GaussianConfig {
                n_kernels: 10,
                width_factor: 1.0,
            },
            s_start: 0.0,
            s_end: 2.0 * PI,
            weights: vec![0.0; 10],
            goal,
            amplitude: 0.1,
        }
    }

    /// Two DOFs: one with a transition at 5 turns, one translating.
    fn plan() -> Plan {
        let weights = |k: f64| -> Vec<f64> {
            (0..50)
                .map(|i| (k * TAU * f64::from(i) / 50.0).cos())
                .collect()
        };
        let dof = |goal_per_cycle: f64, transitions: Vec<TransitionPlan>| DofPlan {
            startup: undamped(0.0),
            damped: DampedPlan {
                weights: weights(1.0 + goal_per_cycle),
                goal: 0.1,
                goal_per_cycle,
                amplitude: 0.1,
            },
            transitions,
            final_position: 0.02,
        };
        let transition = TransitionPlan {
            at_phase: 5.0 * TAU,
            system: UndampedPlan {
                s_start: 5.0 * TAU,
                s_end: 5.0 * TAU + PI,
                ..undamped(0.05)
            },
            new_goal: 0.2,
            new_amplitude: 0.15,
        };
        Plan {
            alpha: 10.0,
            beta: 2.5,
            basis: BasisConfig::default(),
            reference: 0,
            initial_phase: 0.0,
            handover_phase: PI,
            valley_phase: PI,
            dofs: vec![dof(0.0, vec![transition]), dof(0.03, Vec::new())],
            switching: SwitchingConfig::default(),
        }
    }

    #[test]
    fn features_left_out_in_start_up_give_the_bits_of_features_always_evaluated() {
        let start = [DofState::at_rest(0.1), DofState::new(0.05, 0.1)];
        let mut lazy = Supervisor::new(&plan(), 2.0, &start, Some(20.0)).unwrap();
        let mut eager = lazy.clone();
        let mut skipped = 0;
        for i in 0..10_000 {
            skipped += usize::from(!lazy.current_features);
            // The features at the current phase, as if `refresh` had not left them out.
            eager.features(0, eager.oscillator.phase()).unwrap();
            lazy.step(0.002).unwrap();
            eager.step(0.002).unwrap();
            let bits = |s: &Supervisor, dots: bool| {
                let all = s.y.iter().chain(&s.v).chain(&s.a);
                let dots = s.dots[0].iter().filter(|_| dots);
                all.chain(dots).map(|x| x.to_bits()).collect::<Vec<_>>()
            };
            // The sums themselves agree whenever they are current.
            let dots = lazy.current_features;
            assert_eq!(bits(&lazy, dots), bits(&eager, dots), "step {i}");
            assert_eq!(lazy.events(), eager.events(), "step {i}");
        }
        // Start-up ran for a while, then both DOFs handed over.
        assert!(skipped > 50, "{skipped}");
        let damped = lazy
            .events()
            .iter()
            .filter(|e| e.to == ActiveSystem::Damped);
        assert!(damped.count() >= 2);
    }

    /// The bits of the state, time and phases.
    fn state_bits(s: &Supervisor) -> Vec<u64> {
        let all = s.y.iter().chain(&s.v).chain(&s.a);
        all.chain([s.t, s.clock, s.unwrapped_phase()].iter())
            .map(|x| x.to_bits())
            .collect()
    }

    /// Steps `fast` and, by the general step, `general`; asserts the same
    /// state bits and events after step `i`.
    fn step_against_the_general_step(
        fast: &mut Supervisor,
        general: &mut Supervisor,
        dt: f64,
        i: usize,
    ) {
        general.steady.valid = false;
        fast.step(dt).unwrap();
        general.step(dt).unwrap();
        assert_eq!(state_bits(fast), state_bits(general), "step {i}");
        assert_eq!(fast.events(), general.events(), "step {i}");
    }

    /// A [`Visit`] that keeps each step's state bits, checks that the DOFs
    /// handed over are the supervisor's own after the step, and stops the
    /// run at step `stop`.
    struct Collect {
        handed: Vec<f64>,
        samples: Vec<Vec<u64>>,
        stop: usize,
    }

    impl Visit for Collect {
        type Error = Error;

        fn dof(&mut self, y: f64, v: f64, a: f64) {
            self.handed.extend([y, v, a]);
        }

        fn step(&mut self, s: &Supervisor) -> Result<()> {
            let own = (0..s.n_dofs()).flat_map(|d| [s.y[d], s.v[d], s.a[d]]);
            let own: Vec<u64> = own.map(f64::to_bits).collect();
            let handed: Vec<u64> = self.handed.drain(..).map(f64::to_bits).collect();
            assert_eq!(handed, own, "step {}", self.samples.len());
            self.samples.push(state_bits(s));
            if self.samples.len() == self.stop {
                Err(Error::NoDofs)
            } else {
                Ok(())
            }
        }
    }

    #[test]
    fn a_run_has_the_bits_of_single_steps_and_stops_at_the_first_error() {
        let start = [DofState::at_rest(0.1), DofState::new(0.05, 0.1)];
        let mut batch = Supervisor::new(&plan(), 2.0, &start, Some(20.0)).unwrap();
        let mut single = batch.clone();
        let collect = |stop| Collect {
            handed: Vec::new(),
            samples: Vec::new(),
            stop,
        };
        let mut all = collect(0);
        batch.run(0.002, 10_000, &mut all).unwrap();
        assert_eq!(all.samples.len(), 10_000);
        let mut steady = 0;
        for (i, sample) in all.samples.iter().enumerate() {
            steady += usize::from(single.steady.valid && single.steady.mode == Mode::Damped);
            single.step(0.002).unwrap();
            assert_eq!(sample, &state_bits(&single), "step {i}");
        }
        assert_eq!(batch.events(), single.events());
        // Through start-up, hand-overs, a transition and the ending, most
        // steps in the steady cycles.
        assert!(batch.events().len() >= 6, "{:?}", batch.events());
        assert!(steady > 5_000, "{steady}");
        // A bad step leaves the state alone; `visit`'s error ends the run there.
        let before = state_bits(&batch);
        assert!(matches!(
            batch.run(0.0, 5, &mut collect(0)),
            Err(Error::NotPositive { .. })
        ));
        assert_eq!(state_bits(&batch), before);
        let mut three = collect(3);
        assert!(matches!(
            batch.run(0.002, 10, &mut three),
            Err(Error::NoDofs)
        ));
        assert_eq!(three.samples.len(), 3);
        for _ in 0..3 {
            single.step(0.002).unwrap();
        }
        assert_eq!(state_bits(&batch), state_bits(&single));
    }

    #[test]
    fn the_handover_step_gives_the_bits_of_the_general_step() {
        // The DOFs hand over at different extrema: for a while one is in
        // start-up while the other is damped with its fades running.
        let start = [DofState::at_rest(0.1), DofState::new(0.05, 0.1)];
        let mut fast = Supervisor::new(&plan(), 2.0, &start, Some(20.0)).unwrap();
        let mut general = fast.clone();
        let (mut handover, mut mixed, mut scaled, mut offset) = (0, 0, 0, 0);
        for i in 0..10_000 {
            if fast.steady.valid && fast.steady.mode == Mode::Handover {
                handover += 1;
                let startup = |d: &Dof| d.active == ActiveSystem::Startup;
                mixed +=
                    usize::from(fast.dofs.iter().any(startup) && !fast.dofs.iter().all(startup));
                scaled += usize::from(fast.dofs.iter().any(|d| d.handover_excess != 0.0));
                offset += usize::from(fast.dofs.iter().any(|d| d.offset != 0.0));
            }
            step_against_the_general_step(&mut fast, &mut general, 0.002, i);
        }
        // measured: 1,422 hand-over steps, 422 of them with a DOF in start-up,
        // every one with an amplitude fade and an offset fade.
        assert!(handover > 1_000, "{handover}");
        assert!(mixed > 100 && mixed < handover, "{mixed} {handover}");
        assert!(scaled > 100 && offset > 100, "{scaled} {offset}");
        let damped = fast
            .events()
            .iter()
            .filter(|e| e.to == ActiveSystem::Damped);
        assert!(damped.count() >= 2);
    }

    #[test]
    fn requests_that_change_nothing_keep_the_cached_constants() {
        let start = [DofState::at_rest(0.1), DofState::new(0.05, 0.1)];
        let mut fast = Supervisor::new(&plan(), 2.0, &start, Some(20.0))
            .unwrap()
            .with_integrator(Integrator::SemiImplicitEuler);
        fast.set_amplitude_scale(1.0).unwrap();
        fast.set_goal_shift(1, 0.0).unwrap();
        // The first step is already one from the constants.
        assert!(fast.steady.valid && fast.steady.mode == Mode::Startup);
        let mut general = fast.clone();
        for i in 0..200 {
            step_against_the_general_step(&mut fast, &mut general, 0.002, i);
        }
        assert!(fast.steady.valid);
        // A target that moves a filter, or another integrator, drops them.
        let mut scaled = fast.clone();
        scaled.set_amplitude_scale(1.2).unwrap();
        assert!(!scaled.steady.valid);
        let mut shifted = fast.clone();
        shifted.set_goal_shift(0, 0.01).unwrap();
        assert!(!shifted.steady.valid);
        // A signed zero is another request (its filter steps to -0).
        let mut signed = fast.clone();
        signed.set_goal_shift(0, -0.0).unwrap();
        assert!(!signed.steady.valid);
        assert!(!fast.with_integrator(Integrator::Rk4).steady.valid);
    }

    #[test]
    fn the_steady_step_gives_the_bits_of_the_general_step() {
        let start = [DofState::at_rest(0.1), DofState::at_rest(0.1)];
        let mut fast = Supervisor::new(&plan(), 2.0, &start, Some(60.0)).unwrap();
        let mut general = fast.clone();
        let (mut steady_steps, mut ending_steps, mut fading) = (0, 0, 0);
        let mut startup_steps = 0;
        let dt = 0.002;
        for i in 0..30_000 {
            match i {
                // In start-up: its goal moves (the general step until the
                // filter settles).
                300 => {
                    fast.set_goal_shift(1, 0.005).unwrap();
                    general.set_goal_shift(1, 0.005).unwrap();
                }
                2_000 => {
                    fast.set_period(1.8).unwrap();
                    general.set_period(1.8).unwrap();
                }
                // The period filter has settled (to its target's bits): steady again.
                13_000 => assert!(fast.steady.valid),
                14_000 => {
                    fast.perturb(1, 0.01, -0.02).unwrap();
                    general.perturb(1, 0.01, -0.02).unwrap();
                }
                16_000 => {
                    fast.set_goal_shift(0, 0.01).unwrap();
                    general.set_goal_shift(0, 0.01).unwrap();
                    fast.set_amplitude_scale(1.2).unwrap();
                    general.set_amplitude_scale(1.2).unwrap();
                }
                _ => {}
            }
            let ending = fast.steady.valid && fast.steady.mode == Mode::Ending;
            steady_steps += usize::from(fast.steady.valid);
            ending_steps += usize::from(ending);
            startup_steps += usize::from(fast.steady.valid && fast.steady.mode == Mode::Startup);
            if ending_steps == 20 && fading == 0 {
                // The switches into the ending matched with offset 0 here:
                // an offset fade as a switch may leave one.
                for s in [&mut fast, &mut general] {
                    s.dofs[1].offset = 0.002;
                    s.dofs[1].offset_start = s.t;
                }
            }
            fading += usize::from(ending && fast.dofs.iter().any(|d| d.offset != 0.0));
            step_against_the_general_step(&mut fast, &mut general, dt, i);
        }
        // Most steps were steady; the schedule still ran: hand-overs, the
        // transition in and out, and the ending.
        assert!(steady_steps > 12_000, "{steady_steps}"); // measured 14,574
        // The start-up ran from the constants until the goal shift.
        assert_eq!(startup_steps, 300);
        // The ending ran from the constants, its offset fades included.
        assert!(fast.steady.valid && fast.steady.mode == Mode::Ending);
        assert!(ending_steps > 500, "{ending_steps}");
        assert!(
            fading > 50 && fading < ending_steps,
            "{fading} {ending_steps}"
        );
        let to = |a: ActiveSystem| fast.events().iter().filter(|e| e.to == a).count();
        assert_eq!(to(ActiveSystem::Transition(0)), 1);
        assert_eq!(to(ActiveSystem::Ending), 2);
        assert!(to(ActiveSystem::Damped) >= 3);
    }
}
