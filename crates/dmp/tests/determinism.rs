//! Same input, same bits: learning does not depend on the number of rayon
//! threads or on the run.

mod common;

use cyclic_dmp::signal::Trajectory;
use cyclic_dmp::{Model, ReproductionSpec};

fn learn_in_pool(demos: &[Trajectory], threads: usize) -> Model {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    pool.install(|| common::learn(demos))
}

/// Every number of the model and of its default reproduction, as bits.
fn fingerprint(model: &Model) -> (Vec<u8>, Vec<u64>) {
    let r = model
        .reproduce(&ReproductionSpec::default())
        .expect("the model reproduces and encodes");
    let per_dof = r.position.iter().chain(&r.velocity).chain(&r.acceleration);
    let numbers = r.t.iter().chain(&r.phase).chain(per_dof.flatten());
    (
        model
            .to_msgpack()
            .expect("the model reproduces and encodes"),
        numbers.map(|v| v.to_bits()).collect(),
    )
}

fn weight_bits(model: &Model) -> Vec<u64> {
    model
        .dofs()
        .iter()
        .flat_map(|d| d.weights.iter().map(|w| w.to_bits()))
        .collect()
}

#[test]
fn one_and_four_threads_give_the_same_bits() {
    for folder in ["painting", "synthetic/drifting"] {
        let demos = common::demos(folder);
        let one = learn_in_pool(&demos, 1);
        let four = learn_in_pool(&demos, 4);
        assert_eq!(weight_bits(&one), weight_bits(&four), "{folder}: weights");
        assert_eq!(one, four, "{folder}: models");
        let (f1, f4) = (fingerprint(&one), fingerprint(&four));
        assert_eq!(f1.0, f4.0, "{folder}: model bytes");
        assert_eq!(f1.1, f4.1, "{folder}: reproduction");
        eprintln!(
            "{folder}: {} weights, {} reproduction numbers, identical",
            weight_bits(&one).len(),
            f1.1.len()
        );
    }
}

#[test]
fn learning_twice_gives_the_same_bits() {
    let demos = common::demos("painting");
    let first = common::learn(&demos);
    let second = common::learn(&demos);
    assert_eq!(weight_bits(&first), weight_bits(&second));
    assert_eq!(fingerprint(&first), fingerprint(&second));
    // Reproducing twice from one model, and stepping a runner, agree too.
    let spec = ReproductionSpec {
        duration: Some(5.0),
        ..Default::default()
    };
    let batch = first.reproduce(&spec).unwrap();
    let mut runner = first.runner(&spec).unwrap();
    let dt = first.dt();
    for j in 1..batch.t.len() {
        let s = runner.step(dt).unwrap();
        for d in 0..first.dofs().len() {
            assert_eq!(
                s.position[d].to_bits(),
                batch.position[d][j].to_bits(),
                "sample {j}, dof {d}"
            );
            assert_eq!(s.velocity[d].to_bits(), batch.velocity[d][j].to_bits());
        }
    }
}
