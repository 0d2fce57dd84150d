//! The set's phase has the bits of its definition composed step by step
//! from the public parts: each protophase, the map fitted on the trusted
//! ranges, every sample mapped, then the starts aligned and every sample
//! shifted by its whole turns.

mod common;

use std::f64::consts::TAU;

use common::*;
use cyclic_phase::{
    DemoPhaseInput, PhaseConfig, PhaseEstimator, PhaseMap, align_starts, protophase,
};

/// The phases of `demos` under `cfg` (instantaneous method), step by step.
fn composed(cfg: &PhaseConfig, demos: &[DemoPhaseInput<'_>]) -> (Vec<Vec<f64>>, Vec<i64>, f64) {
    let mut phases: Vec<Vec<f64>> = demos
        .iter()
        .map(|d| protophase(&d.signal, cfg).expect("protophase").theta)
        .collect();
    if cfg.protophase_map {
        let ranges: Vec<(&[f64], &[f64])> = demos
            .iter()
            .zip(&phases)
            .map(|(d, p)| {
                let (lo, hi) = d.trusted.unwrap_or((0, p.len()));
                (&d.signal.t[lo..hi], &p[lo..hi])
            })
            .collect();
        let map = PhaseMap::fit(&ranges, cfg.map_knots).expect("map");
        for p in &mut phases {
            for v in p.iter_mut() {
                *v = map.map(*v);
            }
        }
    }
    let starts: Vec<f64> = phases.iter().map(|p| p[0]).collect();
    if !cfg.align_starts {
        let mean = starts.iter().sum::<f64>() / starts.len() as f64;
        return (phases, vec![0; starts.len()], mean);
    }
    let a = align_starts(&starts).expect("alignment");
    for (p, &k) in phases.iter_mut().zip(&a.turns) {
        let shift = TAU * k as f64;
        for v in p.iter_mut() {
            *v += shift;
        }
    }
    (phases, a.turns, a.mean_initial_phase)
}

/// Map on and off, alignment on and off, demonstrations whose starts lie
/// on either side of a turn (so that some are shifted): the same bits.
#[test]
fn set_phases_are_the_composed_bits() {
    let demos: Vec<Demo> = (0..5)
        .map(|m| {
            let mut d = drifting(
                1800 + 70 * m,
                0.01,
                1.7,
                0.15,
                7.0 + m as f64,
                -3.0 + 1.4 * m as f64,
            );
            for (x, e) in d.x.iter_mut().zip(noise(m as u64 + 3, d.t.len())) {
                *x += 0.02 * e;
            }
            d
        })
        .collect();
    let inputs: Vec<DemoPhaseInput<'_>> = demos
        .iter()
        .map(|d| DemoPhaseInput {
            trusted: Some((25, d.t.len() - 25)),
            ..d.input()
        })
        .collect();
    let bits = |s: &[f64]| s.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    let mut shifted = 0;
    for protophase_map in [true, false] {
        for align in [true, false] {
            let cfg = PhaseConfig {
                protophase_map,
                align_starts: align,
                ..Default::default()
            };
            let set = PhaseEstimator::new(cfg.clone())
                .unwrap()
                .estimate_set(&inputs)
                .unwrap();
            let (phases, turns, mean) = composed(&cfg, &inputs);
            assert_eq!(set.mean_initial_phase.to_bits(), mean.to_bits());
            for ((d, p), k) in set.demos.iter().zip(&phases).zip(&turns) {
                assert_eq!(bits(&d.phase), bits(p));
                assert_eq!(d.turns, *k);
            }
            shifted += turns.iter().filter(|&&k| k != 0).count();
        }
    }
    assert!(shifted > 0, "some start should be shifted by a turn");
}
