//! The figures, as SVG text, after the paper's Figures 1-10.
//!
//! | kind | paper | what |
//! |---|---|---|
//! | `demos` | Fig. 1a | demonstrations overlaid, per coordinate, against time |
//! | `phase-plot` | Fig. 1b | scaled phase plot of the reference coordinate, $(\omega_j (x_j - b_j), \dot x_j)$ (eq. 6) |
//! | `phase-time` | Fig. 1c-d | the phase of every demonstration against time, unwrapped and modulo $2\pi$ |
//! | `aligned` | Fig. 1e | the reference coordinate against the phase: the demonstrations aligned |
//! | `basis` | Fig. 1f | the normalised von Mises kernels $\bar\psi_i(\phi)$ over one period (eq. 5) |
//! | `reproduction` | Figs. 2, 4, 5, 7, 9, 10 | position, velocity and acceleration of the reproduction, demonstrations dashed, switch instants as vertical lines, the active system coloured |
//! | `damped` | Figs. 2, 3 | the same reproduction with the damped system (eq. 2) alone |
//! | `forcing` | Figs. 3d, 4d | the learned forcing term $f(\phi) = A \sum_i w_i \bar\psi_i(\phi)$ (eq. 4) per coordinate |
//! | `stroke` | Fig. 8a | the 2-D stroke path of two coordinates |

use std::f64::consts::TAU;

use cyclic_dmp::Reproduction;
use cyclic_dmp::basis::{BasisConfig, VonMisesBasis};
use cyclic_dmp::dynamics::forcing;
use cyclic_dmp::supervisor::ActiveSystem;

use crate::chart::{Band, DEMO_GREY, PALETTE, Panel, Series, draw_svg, zip_points};
use crate::error::{Error, Result};
use crate::study::Study;

/// Width of every figure (px).
const WIDTH: u32 = 900;
/// Height of one panel (px).
const PANEL_HEIGHT: u32 = 300;
/// Samples per period for curves over the phase.
const PHASE_SAMPLES: usize = 360;

/// The kinds of figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum FigureKind {
    /// Fig. 1a: demonstrations overlaid against time.
    Demos,
    /// Fig. 1b: scaled phase plot of the reference coordinate.
    PhasePlot,
    /// Fig. 1c-d: phase against time per demonstration.
    PhaseTime,
    /// Fig. 1e: the reference coordinate against the phase.
    Aligned,
    /// Fig. 1f: the basis functions over one period.
    Basis,
    /// Figs. 2, 4, 5, 7, 9, 10: the reproduction, position, velocity, acceleration.
    Reproduction,
    /// Figs. 2-3: the reproduction with the damped system alone.
    Damped,
    /// Figs. 3d, 4d: the learned forcing term.
    Forcing,
    /// Fig. 8a: the 2-D stroke path.
    Stroke,
}

impl FigureKind {
    /// Every kind, in the report's order.
    pub const ALL: [FigureKind; 9] = [
        FigureKind::Demos,
        FigureKind::PhasePlot,
        FigureKind::PhaseTime,
        FigureKind::Aligned,
        FigureKind::Basis,
        FigureKind::Reproduction,
        FigureKind::Damped,
        FigureKind::Forcing,
        FigureKind::Stroke,
    ];

    /// The command-line name (`phase-plot`, ...).
    pub fn name(self) -> &'static str {
        match self {
            FigureKind::Demos => "demos",
            FigureKind::PhasePlot => "phase-plot",
            FigureKind::PhaseTime => "phase-time",
            FigureKind::Aligned => "aligned",
            FigureKind::Basis => "basis",
            FigureKind::Reproduction => "reproduction",
            FigureKind::Damped => "damped",
            FigureKind::Forcing => "forcing",
            FigureKind::Stroke => "stroke",
        }
    }

    /// The kind called `name` (see [`FigureKind::name`]).
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| Error::UnknownFigure {
                name: name.to_owned(),
                available: Self::ALL.map(FigureKind::name).join(","),
            })
    }
}

/// One drawn figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Identifier, unique within a report (`fig-reproduction-y`): also the
    /// file stem `cyclic demo` writes it under.
    pub id: String,
    /// The kind.
    pub kind: FigureKind,
    /// Title, with the paper's figure number.
    pub title: String,
    /// What the figure shows and how to read it.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}

/// Which coordinates a figure shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FigureOptions {
    /// One coordinate (`demos`, `reproduction`, `damped`, `forcing`); `None`:
    /// every coordinate for `demos` and `forcing`, the phase reference for
    /// `reproduction` and `damped`.
    pub coordinate: Option<String>,
    /// The two coordinates of `stroke` (horizontal, vertical); `None`: the
    /// first two.
    pub pair: Option<(String, String)>,
}

/// Every figure of the report: one of each kind, the reproduction for every
/// coordinate, the stroke path when there are two coordinates or more.
pub fn all(study: &Study) -> Result<Vec<Figure>> {
    let mut out = vec![
        demos(study, None)?,
        phase_plot(study)?,
        phase_time(study)?,
        aligned(study)?,
        basis(study)?,
    ];
    for d in 0..study.set.names.len() {
        out.push(reproduction(study, d, false)?);
    }
    out.push(reproduction(study, study.set.reference, true)?);
    out.push(forcing_term(study, None)?);
    if study.set.names.len() >= 2 {
        out.push(stroke(study, 0, 1)?);
    }
    Ok(out)
}

/// One figure of `kind` with `options`.
pub fn draw(study: &Study, kind: FigureKind, options: &FigureOptions) -> Result<Figure> {
    let coord = options
        .coordinate
        .as_deref()
        .map(|c| study.coordinate(c))
        .transpose()?;
    match kind {
        FigureKind::Demos => demos(study, coord),
        FigureKind::PhasePlot => phase_plot(study),
        FigureKind::PhaseTime => phase_time(study),
        FigureKind::Aligned => aligned(study),
        FigureKind::Basis => basis(study),
        FigureKind::Reproduction => {
            reproduction(study, coord.unwrap_or(study.set.reference), false)
        }
        FigureKind::Damped => reproduction(study, coord.unwrap_or(study.set.reference), true),
        FigureKind::Forcing => forcing_term(study, coord),
        FigureKind::Stroke => {
            let (a, b) = match &options.pair {
                Some((a, b)) => (study.coordinate(a)?, study.coordinate(b)?),
                None => (0, 1),
            };
            if study.set.names.len() < 2 {
                return Err(Error::TooFewCoordinates {
                    figure: "stroke".into(),
                    required: 2,
                    found: study.set.names.len(),
                });
            }
            stroke(study, a, b)
        }
    }
}

fn finish(
    kind: FigureKind,
    id: String,
    title: String,
    caption: String,
    panels: &[Panel],
) -> Result<Figure> {
    // 2-D plots get a taller panel so equal scales leave room for the data.
    let height = if panels.iter().any(|p| p.equal_axes) {
        2 * PANEL_HEIGHT
    } else {
        PANEL_HEIGHT
    };
    let svg = draw_svg(&id, panels, WIDTH, height)?;
    Ok(Figure {
        id,
        kind,
        title,
        caption,
        svg,
    })
}

fn colour(m: usize) -> plotters::style::RGBColor {
    PALETTE[m % PALETTE.len()]
}

/// Time of demonstration `m` from its first sample (s).
fn demo_time(study: &Study, m: usize) -> Vec<f64> {
    let t = &study.set.demos[m].t;
    let t0 = t.first().copied().unwrap_or(0.0);
    t.iter().map(|x| x - t0).collect()
}

/// The demonstration's file name (its source label without directories).
fn demo_label(study: &Study, m: usize) -> String {
    let source = &study.set.demos[m].source;
    std::path::Path::new(source)
        .file_name()
        .map_or_else(|| source.clone(), |n| n.to_string_lossy().into_owned())
}

fn units(study: &Study) -> [String; 3] {
    let u = &study.unit;
    [u.clone(), format!("{u}/s"), format!("{u}/s²")]
}

fn demos(study: &Study, coord: Option<usize>) -> Result<Figure> {
    let coords: Vec<usize> = match coord {
        Some(c) => vec![c],
        None => (0..study.set.names.len()).collect(),
    };
    let panels: Vec<Panel> = coords
        .iter()
        .map(|&c| Panel {
            title: format!(
                "{}: {} demonstrations",
                study.set.names[c],
                study.demos.len()
            ),
            x_label: "time (s)".into(),
            y_label: format!("{} ({})", study.set.names[c], study.unit),
            series: (0..study.demos.len())
                .map(|m| {
                    let t = demo_time(study, m);
                    let col = study.demos[m].column(c).unwrap_or(&[]);
                    Series::solid(Some(demo_label(study, m)), zip_points(&t, col), colour(m))
                })
                .collect(),
            ..Panel::default()
        })
        .collect();
    let suffix = coord
        .map(|c| format!("-{}", study.set.names[c]))
        .unwrap_or_default();
    finish(
        FigureKind::Demos,
        format!("fig-demos{suffix}"),
        "Fig. 1a: the demonstrations".into(),
        "Raw recordings of every coordinate against time from each demonstration's first sample. \
         Periods drift within and between demonstrations, and the lengths differ."
            .into(),
        &panels,
    )
}

fn phase_plot(study: &Study) -> Result<Figure> {
    let r = study.set.reference;
    let name = &study.set.names[r];
    let u = units(study);
    let series = (0..study.demos.len())
        .map(|m| {
            let a = study.set.reference_of(m);
            let pts = (0..a.position.len())
                .map(|j| {
                    let w = TAU / a.period[j];
                    (w * (a.position[j] - a.midline[j]), a.velocity[j])
                })
                .collect();
            Series::solid(Some(demo_label(study, m)), pts, colour(m))
        })
        .collect();
    let panel = Panel {
        title: format!("scaled phase plot of `{name}`"),
        x_label: format!("ω (x − b) ({})", u[1]),
        y_label: format!("dx/dt ({})", u[1]),
        series,
        equal_axes: true,
        ..Panel::default()
    };
    finish(
        FigureKind::PhasePlot,
        "fig-phase-plot".into(),
        "Fig. 1b: scaled phase plot".into(),
        format!(
            "Velocity against the frequency-scaled, baseline-removed position of the reference \
             coordinate `{name}`, with ω = 2π/T from the instantaneous period. Scaling makes every \
             cycle close to a circle, so the angle θ = atan2(−dx/dt, ω (x − b)) (eq. 6) advances \
             evenly; the rest at the start sits at the centre."
        ),
        &[panel],
    )
}

/// Splits `(t, phase mod 2 pi)` into increasing runs, one series each.
fn wrapped_runs(
    t: &[f64],
    phase: &[f64],
    label: Option<String>,
    c: plotters::style::RGBColor,
) -> Vec<Series> {
    let mut out = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let mut prev = f64::NEG_INFINITY;
    for (&x, &p) in t.iter().zip(phase) {
        let w = p.rem_euclid(TAU);
        if w < prev && !run.is_empty() {
            out.push(Series::solid(None, std::mem::take(&mut run), c));
        }
        run.push((x, w));
        prev = w;
    }
    if !run.is_empty() {
        out.push(Series::solid(None, run, c));
    }
    if let Some(first) = out.first_mut() {
        first.label = label;
    }
    out
}

fn phase_time(study: &Study) -> Result<Figure> {
    let n = study.demos.len();
    let mut unwrapped = Vec::with_capacity(n);
    let mut wrapped = Vec::new();
    for m in 0..n {
        let t = demo_time(study, m);
        let phase = &study.set.demos[m].phase.phase;
        unwrapped.push(Series::solid(
            Some(demo_label(study, m)),
            zip_points(&t, phase),
            colour(m),
        ));
        wrapped.extend(wrapped_runs(
            &t,
            phase,
            Some(demo_label(study, m)),
            colour(m),
        ));
    }
    let panels = [
        Panel {
            title: "phase per demonstration (unwrapped)".into(),
            x_label: "time (s)".into(),
            y_label: "phase φ (rad)".into(),
            series: unwrapped,
            ..Panel::default()
        },
        Panel {
            title: "phase of the set, modulo 2π (peaks at 0)".into(),
            x_label: "time (s)".into(),
            y_label: "φ mod 2π (rad)".into(),
            series: wrapped,
            ..Panel::default()
        },
    ];
    finish(
        FigureKind::PhaseTime,
        "fig-phase-time".into(),
        "Fig. 1c-d: phase against time".into(),
        format!(
            "The instantaneous phase of every demonstration, shared by all coordinates, increasing \
             with time (the paper plots it decreasing). It holds while a demonstration rests, and its \
             slope follows the drifting period. Mean initial phase {:.3} rad; valleys of the \
             reference sit at φ_v = {:.3} rad.",
            study.set.mean_initial_phase, study.set.valley_phase
        ),
        &panels,
    )
}

fn aligned(study: &Study) -> Result<Figure> {
    let r = study.set.reference;
    let name = &study.set.names[r];
    let series = (0..study.demos.len())
        .map(|m| {
            let a = study.set.reference_of(m);
            Series::solid(
                Some(demo_label(study, m)),
                zip_points(&study.set.demos[m].phase.phase, &a.position),
                colour(m),
            )
        })
        .collect();
    let panel = Panel {
        title: format!("`{name}` against the phase"),
        x_label: "phase φ (rad)".into(),
        y_label: format!("{name} ({})", study.unit),
        series,
        vlines: vec![0.0],
        vline_label: Some("peak phase 0".into()),
        ..Panel::default()
    };
    finish(
        FigureKind::Aligned,
        "fig-aligned".into(),
        "Fig. 1e: demonstrations aligned by phase".into(),
        format!(
            "The smoothed reference coordinate `{name}` of every demonstration against its own \
             phase: although the demonstrations have different lengths and periods, their cycles \
             line up, peaks at multiples of 2π. This is what the regression fits."
        ),
        &[panel],
    )
}

fn basis_curves(cfg: &BasisConfig) -> Result<(VonMisesBasis, Vec<f64>, Vec<Vec<f64>>)> {
    let basis = VonMisesBasis::new(cfg.clone()).map_err(cyclic_dmp::Error::from)?;
    let n = basis.n_kernels();
    let phi: Vec<f64> = (0..=PHASE_SAMPLES)
        .map(|k| TAU * k as f64 / PHASE_SAMPLES as f64)
        .collect();
    let mut psi = vec![0.0; n];
    let mut rows = Vec::with_capacity(phi.len());
    for &p in &phi {
        basis
            .normalized_into(p, &mut psi)
            .map_err(cyclic_dmp::Error::from)?;
        rows.push(psi.clone());
    }
    Ok((basis, phi, rows))
}

fn basis(study: &Study) -> Result<Figure> {
    let cfg = &study.model.config().basis;
    let (basis, phi, rows) = basis_curves(cfg)?;
    let n = basis.n_kernels();
    let series = (0..n)
        .map(|i| {
            let pts = phi.iter().zip(&rows).map(|(&p, r)| (p, r[i])).collect();
            Series {
                width: 1,
                ..Series::solid(None, pts, colour(i))
            }
        })
        .collect();
    let panel = Panel {
        title: format!("{n} normalised von Mises kernels, h = {:.1}", basis.width()),
        x_label: "phase φ (rad)".into(),
        y_label: "ψ̄ᵢ(φ) (1)".into(),
        series,
        ..Panel::default()
    };
    finish(
        FigureKind::Basis,
        "fig-basis".into(),
        "Fig. 1f: basis functions over one period".into(),
        format!(
            "ψᵢ(φ) = exp(h (cos(φ − cᵢ) − 1)), normalised to sum 1 at every phase (eq. 5 with the \
             paper's h equal to twice ours); {n} centres spread uniformly on [0, 2π)."
        ),
        &[panel],
    )
}

/// Runs of equal active system: `(first sample, last sample, system)`.
fn system_runs(systems: &[ActiveSystem]) -> Vec<(usize, usize, ActiveSystem)> {
    let mut out: Vec<(usize, usize, ActiveSystem)> = Vec::new();
    for (j, &s) in systems.iter().enumerate() {
        match out.last_mut() {
            Some(last) if last.2 == s => last.1 = j,
            _ => out.push((j, j, s)),
        }
    }
    out
}

fn system_name(s: ActiveSystem) -> String {
    match s {
        ActiveSystem::Startup => "undamped start-up (eq. 7)".into(),
        ActiveSystem::Damped => "damped (eq. 2)".into(),
        ActiveSystem::Transition(k) => format!("transition {k} (eq. 7)"),
        ActiveSystem::Ending => "damped, ending".into(),
    }
}

fn system_colour(s: ActiveSystem) -> plotters::style::RGBColor {
    match s {
        ActiveSystem::Startup => PALETTE[1],
        ActiveSystem::Damped => PALETTE[0],
        ActiveSystem::Transition(_) => PALETTE[4],
        _ => PALETTE[2],
    }
}

/// The reproduction's curve `values`, one series per run of one active
/// system (each run joined to the next), labelled once per system.
fn coloured_by_system(r: &Reproduction, d: usize, values: &[f64]) -> (Vec<Series>, Vec<Band>) {
    let Some(systems) = r.system.as_ref().and_then(|s| s.get(d)) else {
        return (
            vec![Series::solid(
                Some("reproduction (damped)".into()),
                zip_points(&r.t, values),
                PALETTE[0],
            )],
            Vec::new(),
        );
    };
    let mut seen: Vec<ActiveSystem> = Vec::new();
    let mut series = Vec::new();
    let mut bands = Vec::new();
    for (a, b, s) in system_runs(systems) {
        let end = (b + 1).min(r.t.len() - 1);
        let pts = zip_points(&r.t[a..=end], &values[a..=end]);
        let label = (!seen.contains(&s)).then(|| system_name(s));
        seen.push(s);
        series.push(Series {
            width: 2,
            ..Series::solid(label, pts, system_colour(s))
        });
        if !matches!(s, ActiveSystem::Damped) {
            bands.push(Band {
                x0: r.t[a],
                x1: r.t[end],
                color: system_colour(s),
            });
        }
    }
    (series, bands)
}

fn reproduction(study: &Study, d: usize, damped_only: bool) -> Result<Figure> {
    let r = if damped_only {
        &study.damped
    } else {
        &study.reproduction
    };
    let name = &study.set.names[d];
    let u = units(study);
    let quantities = ["position", "velocity", "acceleration"];
    let mut panels = Vec::with_capacity(3);
    for (q, quantity) in quantities.iter().enumerate() {
        let repro_values = match q {
            0 => &r.position[d],
            1 => &r.velocity[d],
            _ => &r.acceleration[d],
        };
        let mut series: Vec<Series> = (0..study.demos.len())
            .map(|m| {
                let a = &study.set.demos[m].coordinates[d];
                let values = match q {
                    0 => &a.position,
                    1 => &a.velocity,
                    _ => &a.acceleration,
                };
                let label = (m == 0).then(|| "demonstrations (smoothed)".to_owned());
                Series::dashed(label, zip_points(&demo_time(study, m), values), DEMO_GREY)
            })
            .collect();
        let (repro, bands) = coloured_by_system(r, d, repro_values);
        series.extend(repro);
        let vlines: Vec<f64> = r
            .events
            .iter()
            .filter(|e| e.dof == d)
            .map(|e| e.t)
            .collect();
        panels.push(Panel {
            title: format!("{name}: {quantity}"),
            x_label: "time (s)".into(),
            y_label: format!("{quantity} ({})", u[q]),
            series,
            vline_label: (!vlines.is_empty()).then(|| "switch".to_owned()),
            vlines,
            bands,
            ..Panel::default()
        });
    }
    let switches = r
        .events
        .iter()
        .filter(|e| e.dof == d)
        .map(|e| {
            format!(
                "{:.2} s ({} → {})",
                e.t,
                system_name(e.from),
                system_name(e.to)
            )
        })
        .collect::<Vec<_>>();
    let kind = if damped_only {
        FigureKind::Damped
    } else {
        FigureKind::Reproduction
    };
    let (id, title, scheme_text) = if r.system.is_none() {
        (
            format!("fig-{}-{name}", kind.name()),
            format!("Figs. 2-3: `{name}` reproduced by the damped system alone"),
            "The damped system (eq. 2) drives the whole motion from the mean initial state; \
             without a start-up system it overshoots in the first period."
                .to_owned(),
        )
    } else {
        (
            format!("fig-reproduction-{name}"),
            format!("Figs. 4-5, 7, 9-10: `{name}` reproduced with switching"),
            format!(
                "The undamped start-up system (eq. 7, shaded) starts from the mean initial state and \
                 hands over to the damped system (eq. 2) at the first extremum; the dotted vertical \
                 lines are the switches: {}.",
                if switches.is_empty() {
                    "none".to_owned()
                } else {
                    switches.join(", ")
                }
            ),
        )
    };
    finish(
        kind,
        id,
        title,
        format!(
            "Position, velocity and acceleration of the reproduction (solid, coloured by the \
             system driving it) over the smoothed demonstrations (grey, dashed), at period {:.3} s. \
             {scheme_text}",
            r.period
        ),
        &panels,
    )
}

/// `f(phi)` over one period for `weights` on `cfg`'s kernels.
fn forcing_curve(cfg: &BasisConfig, weights: &[f64], amplitude: f64) -> Result<Vec<(f64, f64)>> {
    let (_, phi, rows) = basis_curves(cfg)?;
    phi.iter()
        .zip(&rows)
        .map(|(&p, psi)| {
            let f = forcing(weights, psi, amplitude).map_err(cyclic_dmp::Error::from)?;
            Ok((p, f))
        })
        .collect()
}

fn forcing_term(study: &Study, coord: Option<usize>) -> Result<Figure> {
    let coords: Vec<usize> = match coord {
        Some(c) => vec![c],
        None => (0..study.set.names.len()).collect(),
    };
    let plan = study.model.plan();
    let mut panels = Vec::with_capacity(coords.len());
    for &d in &coords {
        let dof = &study.model.dofs()[d];
        let mut series = vec![Series::solid(
            Some("damped scheme, g = baseline".into()),
            forcing_curve(&study.model.config().basis, &dof.weights, dof.amplitude)?,
            PALETTE[0],
        )];
        if let Some(p) = plan.dofs.get(d) {
            series.push(Series::dashed(
                Some("switching scheme, g = peak level".into()),
                forcing_curve(&plan.basis, &p.damped.weights, p.damped.amplitude)?,
                PALETTE[3],
            ));
            if let Some(last) = series.last_mut() {
                last.width = 2;
            }
        }
        panels.push(Panel {
            title: format!(
                "{}: forcing term (A = {:.4} {})",
                dof.name, dof.amplitude, study.unit
            ),
            x_label: "phase φ (rad)".into(),
            y_label: format!("f ({})", study.unit),
            series,
            vlines: vec![study.model.valley_phase()],
            vline_label: Some("valley phase φ_v".into()),
            ..Panel::default()
        });
    }
    let suffix = coord
        .map(|c| format!("-{}", study.set.names[c]))
        .unwrap_or_default();
    finish(
        FigureKind::Forcing,
        format!("fig-forcing{suffix}"),
        "Figs. 3d, 4d: the learned forcing term".into(),
        "f(φ) = A Σ wᵢ ψ̄ᵢ(φ) / Σ ψ̄ᵢ(φ) (eq. 4) over one period, in position units (τ² times an \
         acceleration). Solid: the damped scheme, goal at the baseline; dashed: the damped system \
         of the switching scheme, goal at the peak level, learned after the first hand-over."
            .into(),
        &panels,
    )
}

fn stroke(study: &Study, a: usize, b: usize) -> Result<Figure> {
    let (na, nb) = (&study.set.names[a], &study.set.names[b]);
    let mut series: Vec<Series> = (0..study.demos.len())
        .map(|m| {
            let c = &study.set.demos[m].coordinates;
            let label = (m == 0).then(|| "demonstrations (smoothed)".to_owned());
            Series::dashed(label, zip_points(&c[a].position, &c[b].position), DEMO_GREY)
        })
        .collect();
    let r = &study.reproduction;
    series.push(Series::solid(
        Some("reproduction".into()),
        zip_points(&r.position[a], &r.position[b]),
        PALETTE[0],
    ));
    let panel = Panel {
        title: format!("stroke path in the {na}-{nb} plane"),
        x_label: format!("{na} ({})", study.unit),
        y_label: format!("{nb} ({})", study.unit),
        series,
        equal_axes: true,
        ..Panel::default()
    };
    finish(
        FigureKind::Stroke,
        format!("fig-stroke-{na}-{nb}"),
        "Fig. 8a: stroke path".into(),
        format!(
            "The tool path in the {na}-{nb} plane, equal scales: the demonstrations dashed, the \
             reproduction solid. A coordinate that translates while the other waves draws the \
             zig-zag of a painter sweeping across a panel."
        ),
        &[panel],
    )
}
