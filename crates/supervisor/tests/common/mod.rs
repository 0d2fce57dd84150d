//! Hand-built plans for analytic motions.
#![allow(dead_code, unreachable_pub, missing_docs, clippy::unwrap_used)]

use std::f64::consts::{PI, TAU};

use cyclic_basis::{BasisConfig, GaussianBasis, GaussianConfig, VonMisesBasis};
use cyclic_regression::{RegressionConfig, fit};
use cyclic_supervisor::{DampedPlan, DofPlan, Plan, Supervisor, SwitchingConfig, UndampedPlan};

pub const ALPHA: f64 = 10.0;
pub const BETA: f64 = 2.5;

/// Damped weights (per unit amplitude) of `y = g_p - A + A cos(phi)` with
/// the peak-level goal `g_p`: in phase units (`tau^2 y'' = d^2 y / d phi^2`)
/// `f / A = -cos(phi) - alpha beta (1 - cos(phi)) - alpha sin(phi)`.
pub fn cosine_weights(basis: &BasisConfig) -> Vec<f64> {
    let basis = VonMisesBasis::new(basis.clone()).unwrap();
    let n = 4000;
    let phases: Vec<f64> = (0..n).map(|j| TAU * j as f64 / n as f64).collect();
    let targets: Vec<f64> = phases
        .iter()
        .map(|&p| -p.cos() - ALPHA * BETA * (1.0 - p.cos()) - ALPHA * p.sin())
        .collect();
    fit(&basis, &phases, &targets, &RegressionConfig::default())
        .unwrap()
        .weights
}

/// Gaussian weights (per unit amplitude `amplitude`) of an undamped system
/// with goal `goal` that produces `y(phi)` on `[s0, s1]`:
/// `f_hat = y'' - (g - y)` in phase units.
pub fn undamped_weights(
    config: &GaussianConfig,
    s0: f64,
    s1: f64,
    goal: f64,
    amplitude: f64,
    y: impl Fn(f64) -> (f64, f64),
) -> Vec<f64> {
    let basis = GaussianBasis::new(config.clone(), s0, s1).unwrap();
    let n = 2000;
    let phases: Vec<f64> = (0..=n)
        .map(|j| s0 + (s1 - s0) * j as f64 / n as f64)
        .collect();
    let targets: Vec<f64> = phases
        .iter()
        .map(|&p| {
            let (pos, acc) = y(p);
            (acc - (goal - pos)) / amplitude
        })
        .collect();
    fit(&basis, &phases, &targets, &RegressionConfig::default())
        .unwrap()
        .weights
}

/// A start-up system with constant weights `c`: an undamped spring about
/// `goal + c * amplitude`.
pub fn constant_startup(goal: f64, amplitude: f64, c: f64) -> UndampedPlan {
    let basis = GaussianConfig {
        n_kernels: 20,
        width_factor: 1.0,
    };
    UndampedPlan {
        weights: vec![c; basis.n_kernels],
        basis,
        s_start: 0.0,
        s_end: TAU,
        goal,
        amplitude,
    }
}

/// One DOF moving as `b + A cos(phi)` in its steady cycles; start-up about
/// the baseline `b` with constant weights `c`.
pub fn cosine_dof(basis: &BasisConfig, b: f64, a: f64, c: f64) -> DofPlan {
    DofPlan {
        startup: constant_startup(b, a, c),
        damped: DampedPlan {
            weights: cosine_weights(basis),
            goal: b + a,
            goal_per_cycle: 0.0,
            amplitude: a,
        },
        transitions: Vec::new(),
        final_position: b,
    }
}

/// A plan of the given DOFs: initial phase 0, demos hand over at the first
/// valley (`pi`), valleys at `pi`, reference DOF 0.
pub fn plan(dofs: Vec<DofPlan>) -> Plan {
    Plan {
        alpha: ALPHA,
        beta: BETA,
        basis: basis(),
        reference: 0,
        initial_phase: 0.0,
        handover_phase: PI,
        valley_phase: PI,
        dofs,
        switching: SwitchingConfig::default(),
    }
}

pub fn basis() -> BasisConfig {
    BasisConfig::default()
}

/// One sample of a run.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub t: f64,
    pub phase: f64,
    pub y: f64,
    pub v: f64,
    pub a: f64,
}

/// Steps `sup` `n` times by `dt`, recording DOF `dof` (the initial sample included).
pub fn run(sup: &mut Supervisor, dof: usize, dt: f64, n: usize) -> Vec<Sample> {
    let mut out = Vec::with_capacity(n + 1);
    let record = |s: &Supervisor| Sample {
        t: s.t(),
        phase: s.unwrapped_phase(),
        y: s.position()[dof],
        v: s.velocity()[dof],
        a: s.acceleration()[dof],
    };
    out.push(record(sup));
    for _ in 0..n {
        sup.step(dt).unwrap();
        out.push(record(sup));
    }
    out
}

/// Largest `|a[k+1] - a[k]|` over samples whose time lies in `[t0, t1]`.
pub fn max_acc_jump(samples: &[Sample], t0: f64, t1: f64) -> f64 {
    samples
        .windows(2)
        .filter(|w| w[0].t >= t0 && w[1].t <= t1)
        .map(|w| (w[1].a - w[0].a).abs())
        .fold(0.0, f64::max)
}
