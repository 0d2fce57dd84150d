//! Batch reproduction: the runner stepped over a whole duration.

use std::io::Write;

use serde::{Deserialize, Serialize};

use cyclic_dynamics::Integrator;
use cyclic_supervisor::{ActiveSystem, Event};

use crate::error::{Error, Result, positive_spec};
use crate::model::Model;
use crate::runner::{Runner, Sample, Scheme};

/// Most samples one batch reproduction may hold (about 80 MB for 3 DOFs).
pub const MAX_SAMPLES: usize = 1 << 22;

/// What to reproduce. Every `None` takes the demonstrations' value.
///
/// | field | default |
/// |---|---|
/// | `period` | mean period of the demonstrations (s) |
/// | `duration` | duration of the longest demonstration (s) |
/// | `dt` | median sampling step of the demonstrations (s) |
/// | `amplitude_scale` | `1` (as demonstrated) |
/// | `baseline_shift` | `0` for every DOF (demo units) |
/// | `start` | mean initial state of the demonstrations |
/// | `integrator` | semi-implicit Euler |
/// | `scheme` | the damped system alone ([`Scheme::Damped`]) |
/// | `translation` | per stroke ([`Translation::PerStroke`]) |
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReproductionSpec {
    /// Period `T` (s).
    pub period: Option<f64>,
    /// Duration (s).
    pub duration: Option<f64>,
    /// Time step (s).
    pub dt: Option<f64>,
    /// Amplitude scale `K`: the oscillation about the goal is `K` times the
    /// demonstrated one.
    pub amplitude_scale: f64,
    /// Shift of every DOF's goal (one value for all DOFs, demo units).
    pub baseline_shift: f64,
    /// Start position per DOF (at rest); `None`: the demonstrations' mean
    /// initial position and velocity.
    pub start: Option<Vec<f64>>,
    /// Integrator.
    pub integrator: Integrator,
    /// The damped system alone (default) or the switching supervisor.
    pub scheme: Scheme,
    /// How the moving goal of a translating coordinate advances.
    pub translation: Translation,
}

/// How the moving goal `g(phi) = a + s phi / (2 pi)` of a translating
/// coordinate (DESIGN.md, "Translation") advances when the period differs
/// from the demonstrations' mean `T_d`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Translation {
    /// `s` per stroke: the stroke spacing of the demonstrations is kept, the
    /// goal moves at `s / T` (DESIGN.md's choice).
    #[default]
    PerStroke,
    /// Time-linked: the goal moves at the demonstrations' speed `s / T_d`
    /// whatever the period, i.e. `s T / T_d` per stroke at the period `T` the
    /// reproduction starts with (a period set while running keeps that
    /// advance per stroke).
    PerSecond,
}

impl Default for ReproductionSpec {
    fn default() -> Self {
        Self {
            period: None,
            duration: None,
            dt: None,
            amplitude_scale: 1.0,
            baseline_shift: 0.0,
            start: None,
            integrator: Integrator::default(),
            scheme: Scheme::default(),
            translation: Translation::default(),
        }
    }
}

/// The largest time step at which `integrator` is stable on the damped
/// system (eq. 2), `tau^2 y'' = -alpha beta y - alpha tau y'`, at `period`
/// (`tau = T / 2 pi`); a larger `dt` is [`Error::UnstableStep`].
///
/// Semi-implicit Euler maps `(y, v)` by a matrix with characteristic
/// polynomial `l^2 - (2 - c h - k h^2) l + (1 - c h)`, `k = alpha beta /
/// tau^2`, `c = alpha / tau`; by the Jury conditions it is stable iff
/// `c h < 2` and `k h^2 + 2 c h < 4`, i.e.
/// `h < tau min(2 / alpha, (sqrt(alpha^2 + 4 alpha beta) - alpha) / (alpha beta))`:
/// `0.166 tau` (38 steps per period) for the defaults `alpha = 10`,
/// `beta = 2.5`. RK4 is held to `|lambda| h <= 2.5` on the system's
/// eigenvalues `lambda` (its stability region contains that disc's part in
/// the left half-plane up to the imaginary axis, where it reaches 2.83):
/// `0.5 tau` for the defaults. The undamped start-up system (`k = 1 /
/// tau^2`, `c = 0`, stable for `h < 2 tau`) is never the tighter limit.
#[must_use]
pub fn max_stable_dt(integrator: Integrator, alpha: f64, beta: f64, period: f64) -> f64 {
    let tau = period / std::f64::consts::TAU;
    let ab = alpha * beta;
    match integrator {
        Integrator::Rk4 => {
            // tau |lambda|: the larger real root when overdamped, else sqrt(alpha beta).
            let disc = alpha * alpha - 4.0 * ab;
            let magnitude = if disc >= 0.0 {
                0.5 * (alpha + disc.sqrt())
            } else {
                ab.sqrt()
            };
            2.5 * tau / magnitude
        }
        // Semi-implicit Euler (and the tighter limit for any other).
        _ => tau * (2.0 / alpha).min(((alpha * alpha + 4.0 * ab).sqrt() - alpha) / ab),
    }
}

/// A [`ReproductionSpec`] with every default filled in and checked.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ResolvedSpec {
    pub(crate) period: f64,
    pub(crate) duration: f64,
    pub(crate) dt: f64,
    pub(crate) amplitude_scale: f64,
    pub(crate) baseline_shift: Vec<f64>,
    pub(crate) start: Vec<f64>,
    pub(crate) start_velocity: Vec<f64>,
    pub(crate) integrator: Integrator,
    pub(crate) scheme: Scheme,
    /// Factor on every DOF's goal advance per stroke: 1 per stroke,
    /// `T / T_d` time-linked ([`Translation`]).
    pub(crate) per_cycle_scale: f64,
    /// When the switching scheme brings the motion to rest (s).
    pub(crate) end_at: Option<f64>,
}

impl ReproductionSpec {
    pub(crate) fn resolve(&self, model: &Model) -> Result<ResolvedSpec> {
        let n = model.dofs().len();
        let period = positive_spec("period", self.period.unwrap_or(model.period().mean))?;
        let duration = positive_spec(
            "duration",
            self.duration.unwrap_or(model.longest_duration()),
        )?;
        let dt = positive_spec("dt", self.dt.unwrap_or(model.dt()))?;
        if dt > duration {
            return Err(Error::InvalidSpec {
                name: "dt",
                value: dt,
                reason: "must not exceed the duration",
            });
        }
        let (alpha, beta) = (model.config().alpha, model.config().beta);
        let max_dt = max_stable_dt(self.integrator, alpha, beta, period);
        if dt >= max_dt {
            return Err(Error::UnstableStep {
                dt,
                max_dt,
                period,
                integrator: match self.integrator {
                    Integrator::Rk4 => "rk4",
                    _ => "semi-implicit Euler",
                },
                alpha,
                beta,
            });
        }
        if !(self.amplitude_scale.is_finite() && self.amplitude_scale >= 0.0) {
            return Err(Error::InvalidSpec {
                name: "amplitude scale",
                value: self.amplitude_scale,
                reason: "must be finite and non-negative",
            });
        }
        if !self.baseline_shift.is_finite() {
            return Err(Error::InvalidSpec {
                name: "baseline shift",
                value: self.baseline_shift,
                reason: "must be finite",
            });
        }
        let (start, start_velocity) = match &self.start {
            Some(s) if s.len() != n => {
                return Err(Error::DofCount {
                    what: "start",
                    found: s.len(),
                    expected: n,
                });
            }
            Some(s) => {
                if let Some(&bad) = s.iter().find(|v| !v.is_finite()) {
                    return Err(Error::InvalidSpec {
                        name: "start",
                        value: bad,
                        reason: "must be finite",
                    });
                }
                (s.clone(), vec![0.0; n])
            }
            None => (
                model
                    .dofs()
                    .iter()
                    .map(|d| d.initial_position + self.baseline_shift)
                    .collect(),
                model.dofs().iter().map(|d| d.initial_velocity).collect(),
            ),
        };
        Ok(ResolvedSpec {
            period,
            duration,
            dt,
            amplitude_scale: self.amplitude_scale,
            baseline_shift: vec![self.baseline_shift; n],
            start,
            start_velocity,
            integrator: self.integrator,
            scheme: self.scheme,
            per_cycle_scale: match self.translation {
                Translation::PerStroke => 1.0,
                Translation::PerSecond => period / model.period().mean,
            },
            end_at: self.duration.map(|_| duration),
        })
    }
}

/// A whole reproduction: time, phase, and per DOF position, velocity and
/// acceleration. [`Default`] is an empty one, for
/// [`Model::reproduce_into`] to fill.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Reproduction {
    /// Coordinate names.
    pub names: Vec<String>,
    /// Time stamps (s), from 0.
    pub t: Vec<f64>,
    /// Canonical phase (rad, wrapped).
    pub phase: Vec<f64>,
    /// Position per DOF: `position[d][j]`.
    pub position: Vec<Vec<f64>>,
    /// Velocity per DOF.
    pub velocity: Vec<Vec<f64>>,
    /// Acceleration per DOF.
    pub acceleration: Vec<Vec<f64>>,
    /// The period used (s).
    pub period: f64,
    /// Per DOF and sample, the system that drove it (switching scheme only).
    pub system: Option<Vec<Vec<ActiveSystem>>>,
    /// Every switch (switching scheme only).
    pub events: Vec<Event>,
}

impl Reproduction {
    /// Writes CSV: `t,phase`, then `NAME,NAME_vel,NAME_acc` per coordinate,
    /// and for the switching scheme `NAME_system` (`undamped` or `damped`)
    /// per coordinate after those.
    pub fn write_csv<W: Write>(&self, mut out: W) -> std::io::Result<()> {
        write!(out, "t,phase")?;
        for n in &self.names {
            write!(out, ",{n},{n}_vel,{n}_acc")?;
        }
        if self.system.is_some() {
            for n in &self.names {
                write!(out, ",{n}_system")?;
            }
        }
        writeln!(out)?;
        for j in 0..self.t.len() {
            write!(out, "{},{}", self.t[j], self.phase[j])?;
            for d in 0..self.names.len() {
                write!(
                    out,
                    ",{},{},{}",
                    self.position[d][j], self.velocity[d][j], self.acceleration[d][j]
                )?;
            }
            if let Some(system) = &self.system {
                for column in system {
                    write!(out, ",{}", system_label(column[j]))?;
                }
            }
            writeln!(out)?;
        }
        Ok(())
    }
}

impl Model {
    /// A real-time runner for `spec` (its `duration` and `dt` are not used
    /// except for validation; the caller passes `dt` to every step).
    pub fn runner(&self, spec: &ReproductionSpec) -> Result<Runner> {
        Runner::new(self, &spec.resolve(self)?)
    }

    /// Reproduces the skill over `spec`'s duration.
    pub fn reproduce(&self, spec: &ReproductionSpec) -> Result<Reproduction> {
        let mut out = Reproduction::default();
        self.reproduce_into(spec, &mut out)?;
        Ok(out)
    }

    /// [`Model::reproduce`] into `out`, reusing its columns' memory: the
    /// same samples, bit for bit, whatever `out` held before. Repeated
    /// reproductions into one `Reproduction` neither allocate the columns
    /// again nor touch fresh pages (a new 10^4-sample, 3-DOF reproduction
    /// is about 0.9 MB of columns, which the allocator may hand back to the
    /// system when they are dropped and fault in again for the next one).
    ///
    /// # Errors
    /// As [`Model::reproduce`]; `out` is then empty (no names, no samples,
    /// no events).
    pub fn reproduce_into(&self, spec: &ReproductionSpec, out: &mut Reproduction) -> Result<()> {
        let buffers = Buffers::take(out);
        let resolved = spec.resolve(self)?;
        // Checked as a float: a huge ratio saturates the cast to usize and
        // the sample count would wrap around.
        let ratio = (resolved.duration / resolved.dt).round();
        if ratio.is_nan() || ratio >= MAX_SAMPLES as f64 {
            return Err(Error::InvalidSpec {
                name: "duration / dt",
                value: ratio,
                reason: "too many samples for one batch reproduction (use the runner)",
            });
        }
        let steps = ratio as usize;
        // A batch reproduction always has an end: the switching scheme
        // brings the motion to rest there.
        let resolved = ResolvedSpec {
            end_at: Some(resolved.duration),
            ..resolved
        };
        let mut runner = Runner::new(self, &resolved)?;
        let n = self.dofs().len();
        let len = steps + 1;
        let Buffers {
            mut t,
            columns,
            system,
        } = buffers;
        // Through i32 (len <= 2^22): the same exact conversion of each
        // index, which the compiler forms several lanes at a time.
        let indices = 0..i32::try_from(len).unwrap_or(i32::MAX);
        t.extend(indices.map(|j| f64::from(j) * resolved.dt));
        let mut recorder = Recorder::new(
            Columns::refill(columns, n, len),
            len,
            runner.active().map(|active| (system, active)),
            runner.switch_count(),
        );
        // The start is finite (validated).
        recorder.record(&runner.current(), runner.switch_count(), runner.active());
        runner.run(resolved.dt, steps, &mut recorder)?;
        let Recorder {
            columns, system, ..
        } = recorder;
        (out.phase, out.position, out.velocity, out.acceleration) = columns.into_parts();
        out.t = t;
        out.names.extend(self.names().map(str::to_owned));
        out.period = resolved.period;
        out.system = system.map(|(mut columns, last)| {
            for (column, &last) in columns.iter_mut().zip(&last) {
                column.resize(len, last);
            }
            columns
        });
        out.events.extend_from_slice(runner.events());
        Ok(())
    }
}

/// The columns of a [`Reproduction`] taken out to be filled again, each
/// emptied with its memory kept.
struct Buffers {
    t: Vec<f64>,
    columns: Columns,
    system: Vec<Vec<ActiveSystem>>,
}

impl Buffers {
    /// Takes `out`'s columns, leaving it empty (no names, no samples, no
    /// events, period NaN).
    fn take(out: &mut Reproduction) -> Self {
        let empty = |v: &mut Vec<f64>| {
            let mut v = std::mem::take(v);
            v.clear();
            v
        };
        let t = empty(&mut out.t);
        let phase = empty(&mut out.phase);
        let mut dofs = Vec::with_capacity(out.position.len());
        let columns = out
            .position
            .iter_mut()
            .zip(out.velocity.iter_mut())
            .zip(out.acceleration.iter_mut());
        for ((y, v), a) in columns {
            dofs.push([empty(y), empty(v), empty(a)]);
        }
        out.position.clear();
        out.velocity.clear();
        out.acceleration.clear();
        let mut system = out.system.take().unwrap_or_default();
        for column in &mut system {
            column.clear();
        }
        out.names.clear();
        out.events.clear();
        out.period = f64::NAN;
        Self {
            t,
            columns: Columns { phase, dofs },
            system,
        }
    }
}

/// A batch reproduction's output while it runs: the sample columns and,
/// for the switching scheme, each DOF's driving system. [`Runner::run`]
/// hands it every sample.
pub(crate) struct Recorder {
    columns: Columns,
    /// Index of the next sample.
    next: usize,
    /// The driving systems change a few times per run, always with a
    /// recorded (or dropped) switch: each column is filled run by run when
    /// its system changes (the columns and each one's current system).
    system: Option<(Vec<Vec<ActiveSystem>>, Vec<ActiveSystem>)>,
    /// The switch count at the last sample.
    switches: usize,
}

impl Recorder {
    /// A recorder for `len` samples into `columns` ([`Columns::refill`]);
    /// for the switching scheme, the emptied system columns to reuse and the
    /// systems the runner has now; `switches` as it has them now.
    fn new(
        columns: Columns,
        len: usize,
        system: Option<(Vec<Vec<ActiveSystem>>, &[ActiveSystem])>,
        switches: usize,
    ) -> Self {
        Self {
            system: system.map(|(mut reused, active)| {
                reused.resize_with(active.len(), Vec::new);
                for column in &mut reused {
                    column.reserve(len);
                }
                (reused, active.to_vec())
            }),
            columns,
            next: 0,
            switches,
        }
    }

    /// Writes the next sample; `switches` and `active` as
    /// [`Runner::switch_count`] and [`Runner::active`] have them after it.
    /// Returns the sum of the sample's positions, velocities and
    /// accelerations (not finite if one of them is not: the runner's
    /// finiteness test).
    #[inline(always)]
    pub(crate) fn record(
        &mut self,
        s: &Sample<'_>,
        switches: usize,
        active: Option<&[ActiveSystem]>,
    ) -> f64 {
        let j = self.next;
        let sum = self.columns.write_dofs(j, s);
        if let Some(slot) = self.columns.phase.get_mut(j) {
            *slot = s.phase;
        }
        self.next = j + 1;
        if switches != self.switches {
            self.switched(switches, active);
        }
        sum
    }

    /// A switch before the last sample: the columns of the DOFs whose
    /// system changed are filled with the old one up to that sample.
    #[cold]
    #[inline(never)]
    fn switched(&mut self, switches: usize, active: Option<&[ActiveSystem]>) {
        self.switches = switches;
        let j = self.next - 1;
        if let (Some((columns, last)), Some(active)) = (self.system.as_mut(), active) {
            for ((column, last), &a) in columns.iter_mut().zip(last.iter_mut()).zip(active) {
                if a != *last {
                    column.resize(j, *last);
                    *last = a;
                }
            }
        }
    }
}

/// The output columns of a batch reproduction, allocated once at their full
/// length and written sample by sample by index; per DOF its position,
/// velocity and acceleration columns side by side.
#[derive(Default)]
struct Columns {
    phase: Vec<f64>,
    dofs: Vec<[Vec<f64>; 3]>,
}

impl Columns {
    /// `n` DOFs' columns of `len` samples from the emptied `reused` ones
    /// (their memory kept; new columns for DOFs it lacks).
    fn refill(reused: Self, n: usize, len: usize) -> Self {
        // NaN until written: a fill loop (a zero fill is a `memset`, whose
        // string store costs an instruction per byte), and a sample left
        // out would show.
        let fill = |mut column: Vec<f64>| {
            column.resize(len, f64::NAN);
            column
        };
        let Self { phase, mut dofs } = reused;
        dofs.resize_with(n, Default::default);
        Self {
            phase: fill(phase),
            dofs: dofs
                .into_iter()
                .map(|[y, v, a]| [fill(y), fill(v), fill(a)])
                .collect(),
        }
    }

    /// Writes every DOF's position, velocity and acceleration of sample `j`;
    /// returns the sum of those values.
    #[inline(always)]
    fn write_dofs(&mut self, j: usize, s: &Sample<'_>) -> f64 {
        let state = s.position.iter().zip(s.velocity).zip(s.acceleration);
        let mut sum = 0.0;
        for (columns, ((&y, &v), &a)) in self.dofs.iter_mut().zip(state) {
            put_sample(columns, j, [y, v, a]);
            sum = sum + y + v + a;
        }
        sum
    }

    /// Phase, position, velocity and acceleration columns.
    #[allow(clippy::type_complexity)]
    fn into_parts(self) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let n = self.dofs.len();
        let (mut position, mut velocity, mut acceleration) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for [y, v, a] in self.dofs {
            position.push(y);
            velocity.push(v);
            acceleration.push(a);
        }
        (self.phase, position, velocity, acceleration)
    }
}

/// Writes one DOF's position, velocity and acceleration at sample `j` of
/// its columns (`j` is below their length: the recorder writes exactly that
/// many samples).
#[inline(always)]
fn put_sample(columns: &mut [Vec<f64>; 3], j: usize, values: [f64; 3]) {
    for (column, x) in columns.iter_mut().zip(values) {
        if let Some(slot) = column.get_mut(j) {
            *slot = x;
        }
    }
}

/// The CSV label of a driving system: the undamped start-up and transition
/// systems are `undamped`; the damped system and its ending are `damped`.
pub fn system_label(a: ActiveSystem) -> &'static str {
    match a {
        ActiveSystem::Startup | ActiveSystem::Transition(_) => "undamped",
        _ => "damped",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prepare::tests::fixture_demos;
    use crate::runner::tests::painting;
    use cyclic_dynamics::{DampedSystem, DofState, TransformationSystem};

    /// Every value of `r` as bits, its systems, events and names.
    fn reproduction_bits(r: &Reproduction) -> (Vec<u64>, String) {
        let columns = r.position.iter().chain(&r.velocity).chain(&r.acceleration);
        let values = r.t.iter().chain(&r.phase).chain(columns.flatten());
        let bits = values.chain([&r.period]).map(|x| x.to_bits()).collect();
        (bits, format!("{:?} {:?} {:?}", r.system, r.events, r.names))
    }

    #[test]
    fn a_reproduction_into_a_used_one_has_the_bits_of_a_new_one() {
        let three = painting();
        let demos: Vec<cyclic_signal::Trajectory> = fixture_demos("painting")
            .iter()
            .map(|d| d.select(&["y"]).unwrap())
            .collect();
        let one = crate::Learner::new(crate::LearnerConfig::default())
            .unwrap()
            .fit(&demos)
            .unwrap();
        let spec = |scheme, steps: f64| ReproductionSpec {
            scheme,
            duration: Some(steps * three.dt()),
            ..Default::default()
        };
        let mut out = Reproduction::default();
        // Longer and shorter, more and fewer DOFs, either scheme, in turn.
        let cases = [
            (&three, spec(Scheme::Switching, 3_000.0)),
            (&one, spec(Scheme::Damped, 5_000.0)),
            (&three, spec(Scheme::Damped, 1_000.0)),
            (&one, spec(Scheme::Switching, 2_000.0)),
            (&three, spec(Scheme::Switching, 4_000.0)),
        ];
        for (i, (model, spec)) in cases.iter().enumerate() {
            model.reproduce_into(spec, &mut out).unwrap();
            let fresh = model.reproduce(spec).unwrap();
            assert_eq!(
                reproduction_bits(&out),
                reproduction_bits(&fresh),
                "case {i}"
            );
        }
        // An error leaves it empty.
        let bad = ReproductionSpec {
            duration: Some(-1.0),
            ..Default::default()
        };
        assert!(three.reproduce_into(&bad, &mut out).is_err());
        assert!(out.t.is_empty() && out.phase.is_empty() && out.position.is_empty());
        assert!(out.names.is_empty() && out.events.is_empty() && out.system.is_none());
        assert!(out.period.is_nan());
    }

    #[test]
    fn a_batch_reproduction_has_the_bits_of_single_steps_and_reports_divergence() {
        let model = painting();
        let dt = model.dt();
        for scheme in [Scheme::Damped, Scheme::Switching] {
            let spec = ReproductionSpec {
                scheme,
                duration: Some(3_000.0 * dt),
                ..Default::default()
            };
            let batch = model.reproduce(&spec).unwrap();
            let resolved = ResolvedSpec {
                end_at: Some(3_000.0 * dt),
                ..spec.resolve(&model).unwrap()
            };
            let mut runner = Runner::new(&model, &resolved).unwrap();
            let mut systems = Vec::new();
            for j in 0..=3_000 {
                let s = if j == 0 {
                    runner.current()
                } else {
                    runner.step(dt).unwrap()
                };
                let bits = |column: &[Vec<f64>], x: &[f64]| {
                    column
                        .iter()
                        .zip(x)
                        .all(|(c, x)| c[j].to_bits() == x.to_bits())
                };
                assert_eq!(batch.phase[j].to_bits(), s.phase.to_bits(), "{j}");
                assert!(bits(&batch.position, s.position), "{scheme:?} {j}");
                assert!(bits(&batch.velocity, s.velocity), "{scheme:?} {j}");
                assert!(bits(&batch.acceleration, s.acceleration), "{scheme:?} {j}");
                systems.push(runner.active().map(<[ActiveSystem]>::to_vec));
            }
            // The driving systems, sample by sample, through the hand-overs
            // and into the ending.
            if let Some(columns) = &batch.system {
                for (j, active) in systems.iter().enumerate() {
                    let found: Vec<_> = columns.iter().map(|c| c[j]).collect();
                    assert_eq!(Some(found), active.clone(), "{j}");
                }
                assert!(batch.events.len() >= 6, "{:?}", batch.events);
            } else {
                assert_eq!(scheme, Scheme::Damped);
            }
            assert_eq!(batch.events, runner.events());
            // A state that overflows within a run is diverged, naming its DOF.
            for dof in 0..model.dofs().len() {
                let mut diverging = runner.clone();
                diverging.perturb(dof, 1e308, 0.0).unwrap();
                let n = model.dofs().len();
                let columns = Columns::refill(Columns::default(), n, 10);
                let system = diverging.active().map(|active| (Vec::new(), active));
                let mut out = Recorder::new(columns, 10, system, diverging.switch_count());
                let err = diverging.run(dt, 10, &mut out).unwrap_err();
                assert!(
                    matches!(err, Error::Diverged { dof: d, .. } if d == dof),
                    "{scheme:?} {dof}: {err:?}"
                );
                // The diverged sample is the first one recorded.
                assert_eq!(out.next, 1);
            }
        }
    }

    /// Largest |y| after `steps` steps of the unforced damped system from y = 1.
    fn excursion(integrator: Integrator, alpha: f64, beta: f64, period: f64, dt: f64) -> f64 {
        let system = DampedSystem::new(alpha, beta).expect("gains");
        let tau = period / std::f64::consts::TAU;
        let mut state = DofState::new(1.0, 0.0);
        for _ in 0..2_000 {
            integrator
                .step(&mut state, dt, |_, y, v| {
                    system.acceleration(DofState::new(y, v), 0.0, 0.0, tau, 0.0)
                })
                .expect("positive dt");
        }
        state.y.abs()
    }

    #[test]
    fn the_stability_limit_separates_decay_from_blow_up() {
        for (alpha, beta) in [(10.0, 2.5), (25.0, 6.25), (10.0, 1.0), (4.0, 5.0)] {
            let period = 2.0;
            let limit = max_stable_dt(Integrator::SemiImplicitEuler, alpha, beta, period);
            let below = excursion(
                Integrator::SemiImplicitEuler,
                alpha,
                beta,
                period,
                0.98 * limit,
            );
            let above = excursion(
                Integrator::SemiImplicitEuler,
                alpha,
                beta,
                period,
                1.02 * limit,
            );
            assert!(
                below < 1.0 && above > 1e3,
                "alpha {alpha} beta {beta}: {below} {above}"
            );
            // The bound for RK4 is inside its region: decay there.
            let rk4 = max_stable_dt(Integrator::Rk4, alpha, beta, period);
            assert!(excursion(Integrator::Rk4, alpha, beta, period, rk4) < 1.0);
        }
        // The defaults: 38 semi-implicit Euler steps per period at the least.
        let limit = max_stable_dt(Integrator::SemiImplicitEuler, 10.0, 2.5, 1.0);
        assert!((1.0 / limit - 37.9).abs() < 0.1, "{}", 1.0 / limit);
    }
}
