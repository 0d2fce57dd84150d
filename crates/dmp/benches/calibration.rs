//! `calibration/naive_step_3dof`: a plain scalar DMP step, "one sin_cos and
//! 50 exp per step", the yardstick `docs/performance.md` reads the peers
//! and our step against on the same machine in the same sitting.
//!
//! Per step: one `sin_cos` of the phase, all 50 von Mises kernels
//! `exp(h (cos(phi - c_i) - 1))` with `cos(phi - c_i)` from precomputed
//! `cos c_i`, `sin c_i`, the normalised forcing term of 3 DOFs and a
//! semi-implicit Euler update of the damped system (eq. 2). No kernel
//! window, no supervisor, no checks.

use std::f64::consts::TAU;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

const KERNELS: usize = 50;
const DOFS: usize = 3;

struct Naive {
    cos_c: [f64; KERNELS],
    sin_c: [f64; KERNELS],
    weights: [[f64; KERNELS]; DOFS],
    y: [f64; DOFS],
    v: [f64; DOFS],
    phi: f64,
}

impl Naive {
    fn new() -> Self {
        let centre = |i: usize| TAU * i as f64 / KERNELS as f64;
        Self {
            cos_c: std::array::from_fn(|i| centre(i).cos()),
            sin_c: std::array::from_fn(|i| centre(i).sin()),
            weights: std::array::from_fn(|d| {
                std::array::from_fn(|i| ((d + 1) as f64 * centre(i)).sin())
            }),
            y: [0.0; DOFS],
            v: [0.0; DOFS],
            phi: 0.0,
        }
    }

    fn step(&mut self, dt: f64) -> f64 {
        let (period, alpha, beta, h, goal, amplitude) = (3.773, 10.0, 2.5, 50.0, 0.5, 0.15);
        let tau = period / TAU;
        let (s, c) = self.phi.sin_cos();
        let mut psi = [0.0; KERNELS];
        let mut sum = 0.0;
        for ((p, &cos_c), &sin_c) in psi.iter_mut().zip(&self.cos_c).zip(&self.sin_c) {
            *p = (h * (c * cos_c + s * sin_c - 1.0)).exp();
            sum += *p;
        }
        for d in 0..DOFS {
            let dot: f64 = psi.iter().zip(&self.weights[d]).map(|(p, w)| p * w).sum();
            let f = amplitude * dot / sum;
            let a = (alpha * (beta * (goal - self.y[d]) - tau * self.v[d]) + f) / (tau * tau);
            self.v[d] += a * dt;
            self.y[d] += self.v[d] * dt;
        }
        self.phi = (self.phi + dt / tau).rem_euclid(TAU);
        self.y[0]
    }
}

fn calibration(c: &mut Criterion) {
    let mut naive = Naive::new();
    c.bench_function("calibration/naive_step_3dof", |b| {
        b.iter(|| black_box(naive.step(black_box(0.01))));
    });
}

criterion_group!(benches, calibration);
criterion_main!(benches);
