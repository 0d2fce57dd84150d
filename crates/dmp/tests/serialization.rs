//! Model files: a save-load round trip reproduces bit for bit, and every
//! damaged or foreign file is a typed error, never a panic.

mod common;

use std::path::PathBuf;
use std::sync::OnceLock;

use proptest::prelude::*;
use serde_json::Value;

use cyclic_dmp::{Error, FORMAT_VERSION, Model, Reproduction, ReproductionSpec};

/// The painting model (3 DOFs), learned once per test binary.
fn model() -> &'static Model {
    static MODEL: OnceLock<Model> = OnceLock::new();
    MODEL.get_or_init(|| common::learn(&common::demos("painting")))
}

fn msgpack() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| model().to_msgpack().expect("the model encodes"))
}

/// A fresh directory under the system's temporary directory.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "cyclic-dmp-serialization-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a writable temporary directory");
    dir
}

/// One second at 100 Hz, whatever the (possibly damaged) model says.
fn short_spec() -> ReproductionSpec {
    ReproductionSpec {
        duration: Some(1.0),
        dt: Some(0.01),
        ..Default::default()
    }
}

/// Every number of a reproduction, as bits.
fn bits(r: &Reproduction) -> Vec<u64> {
    let per_dof = r.position.iter().chain(&r.velocity).chain(&r.acceleration);
    r.t.iter()
        .chain(&r.phase)
        .chain(per_dof.flatten())
        .map(|v| v.to_bits())
        .collect()
}

#[test]
fn saved_and_loaded_models_reproduce_bit_identically() {
    let dir = temp_dir("roundtrip");
    let original = bits(&model().reproduce(&ReproductionSpec::default()).unwrap());
    for name in ["model.msgpack", "model.json", "model.mpk"] {
        let path = dir.join(name);
        model().save(&path).unwrap();
        let loaded = Model::load(&path).unwrap();
        assert!(&loaded == model(), "{name}: the loaded model differs");
        let again = bits(&loaded.reproduce(&ReproductionSpec::default()).unwrap());
        assert_eq!(original.len(), again.len());
        let differing = original.iter().zip(&again).filter(|(a, b)| a != b).count();
        assert_eq!(
            differing,
            0,
            "{name}: {differing} of {} numbers differ",
            original.len()
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn in_memory_round_trips_are_exact() {
    let from_msgpack = Model::from_msgpack(msgpack(), "m").unwrap();
    assert!(&from_msgpack == model(), "MessagePack round trip differs");
    assert_eq!(from_msgpack.to_msgpack().unwrap(), msgpack());
    let json = model().to_json().unwrap();
    let from_json = Model::from_json(&json, "j").unwrap();
    assert!(&from_json == model(), "JSON round trip differs");
    assert_eq!(from_json.to_json().unwrap(), json);
}

fn json_value() -> Value {
    serde_json::from_str(&model().to_json().expect("valid JSON")).expect("valid JSON")
}

fn from_value(v: &Value) -> cyclic_dmp::Result<Model> {
    Model::from_json(
        &serde_json::to_string(v).expect("encodable JSON"),
        "edited.json",
    )
}

#[test]
fn a_changed_format_version_is_unsupported() {
    for version in [0, FORMAT_VERSION + 1, 99] {
        let mut v = json_value();
        v["format_version"] = Value::from(version);
        match from_value(&v) {
            Err(Error::UnsupportedVersion { found, supported }) => {
                assert_eq!((found, supported), (version, FORMAT_VERSION));
            }
            other => panic!("version {version}: {other:?}"),
        }
        // The same through MessagePack.
        let bytes = rmp_serde::to_vec_named(&v).unwrap();
        assert!(matches!(
            Model::from_msgpack(&bytes, "m"),
            Err(Error::UnsupportedVersion { .. })
        ));
    }
}

#[track_caller]
fn assert_decode(result: cyclic_dmp::Result<Model>, what: &str) {
    match result {
        Err(Error::Decode { .. }) => {}
        other => panic!("{what}: expected Error::Decode, got {other:?}"),
    }
}

#[track_caller]
fn assert_invalid(result: cyclic_dmp::Result<Model>, what: &str) {
    match result {
        Err(Error::InvalidModel(_)) => {}
        other => panic!("{what}: expected Error::InvalidModel, got {other:?}"),
    }
}

#[test]
fn edited_json_gives_typed_errors() {
    let mut missing = json_value();
    missing.as_object_mut().unwrap().remove("dt");
    assert_decode(from_value(&missing), "missing dt");
    let mut missing_version = json_value();
    missing_version
        .as_object_mut()
        .unwrap()
        .remove("format_version");
    assert_decode(from_value(&missing_version), "missing format_version");

    let mut unknown = json_value();
    unknown["colour"] = Value::from("blue");
    assert_decode(from_value(&unknown), "unknown top-level field");
    let mut unknown_dof = json_value();
    unknown_dof["dofs"][1]["stiffness"] = Value::from(3.0);
    assert_decode(from_value(&unknown_dof), "unknown DOF field");

    let mut short = json_value();
    short["dofs"][0]["weights"].as_array_mut().unwrap().pop();
    assert_invalid(from_value(&short), "one weight too few");
    let mut long = json_value();
    long["dofs"][2]["weights"]
        .as_array_mut()
        .unwrap()
        .push(Value::from(0.5));
    assert_invalid(from_value(&long), "one weight too many");

    let mut no_dofs = json_value();
    no_dofs["dofs"] = Value::Array(Vec::new());
    assert_invalid(from_value(&no_dofs), "no coordinates");
    let mut reference = json_value();
    reference["reference"] = Value::from("w");
    assert_invalid(from_value(&reference), "unknown reference");
    for (field, value) in [("dt", -0.01), ("dt", 0.0), ("longest_duration", -1.0)] {
        let mut v = json_value();
        v[field] = Value::from(value);
        assert_invalid(from_value(&v), field);
    }
    let mut period = json_value();
    period["period"]["mean"] = Value::from(0.0);
    assert_invalid(from_value(&period), "zero period");
    let mut alpha = json_value();
    alpha["config"]["alpha"] = Value::from(-10.0);
    assert_invalid(from_value(&alpha), "negative alpha");

    // JSON has no NaN: serde_json writes null, and a null or an
    // out-of-range literal where a number belongs does not decode.
    let mut null = json_value();
    null["dofs"][0]["weights"][3] = Value::Null;
    assert_decode(from_value(&null), "null weight");
    let text = model().to_json().unwrap();
    let dt = format!("\"dt\": {}", serde_json::to_string(&model().dt()).unwrap());
    assert!(text.contains(&dt), "{dt}");
    assert_decode(
        Model::from_json(&text.replacen(&dt, "\"dt\": 1e999", 1), "j"),
        "dt = 1e999",
    );
    assert_decode(
        Model::from_json(&text.replacen(&dt, "\"dt\": NaN", 1), "j"),
        "dt = NaN",
    );

    assert_decode(Model::from_json("", "j"), "empty");
    assert_decode(Model::from_json("[1, 2, 3]", "j"), "an array");
    assert_decode(
        Model::from_json(&text[..text.len() / 2], "j"),
        "half a file",
    );
}

/// Replaces the MessagePack float64 encoding of `old` (marker `0xcb`, big
/// endian) by `new`; panics unless it occurs.
fn replace_f64(bytes: &[u8], old: f64, new: f64) -> Vec<u8> {
    let mut pattern = vec![0xcb];
    pattern.extend_from_slice(&old.to_be_bytes());
    let at = bytes
        .windows(9)
        .position(|w| w == pattern.as_slice())
        .expect("value not found");
    let mut out = bytes.to_vec();
    out[at + 1..at + 9].copy_from_slice(&new.to_be_bytes());
    out
}

#[test]
fn non_finite_msgpack_values_are_invalid_models() {
    let dof = &model().dofs()[1];
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_invalid(
            Model::from_msgpack(&replace_f64(msgpack(), model().dt(), bad), "m"),
            "dt",
        );
        assert_invalid(
            Model::from_msgpack(&replace_f64(msgpack(), dof.weights[7], bad), "m"),
            "weight",
        );
        assert_invalid(
            Model::from_msgpack(&replace_f64(msgpack(), dof.goal, bad), "m"),
            "goal",
        );
    }
    // The edit itself is sound: a finite replacement decodes.
    let moved =
        Model::from_msgpack(&replace_f64(msgpack(), dof.goal, dof.goal + 0.25), "m").unwrap();
    assert!((moved.dofs()[1].goal - dof.goal - 0.25).abs() < 1e-12);
}

#[test]
fn every_truncation_of_a_msgpack_model_is_a_decode_error() {
    let bytes = msgpack();
    for len in 0..bytes.len() {
        assert_decode(
            Model::from_msgpack(&bytes[..len], "m"),
            &format!("truncated to {len} bytes"),
        );
    }
}

#[test]
fn foreign_files_give_typed_errors() {
    let dir = temp_dir("foreign");
    let missing = dir.join("absent.msgpack");
    assert!(matches!(Model::load(&missing), Err(Error::Io { .. })));
    let text = dir.join("model.txt");
    std::fs::write(&text, msgpack()).unwrap();
    assert!(matches!(Model::load(&text), Err(Error::UnknownFormat(_))));
    let swapped = dir.join("model.json");
    std::fs::write(&swapped, msgpack()).unwrap();
    assert_decode(Model::load(&swapped), "msgpack bytes named .json");
    let swapped = dir.join("model.msgpack");
    std::fs::write(&swapped, model().to_json().unwrap()).unwrap();
    assert_decode(Model::load(&swapped), "JSON named .msgpack");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A decoded model either reproduces or reports an error; nothing panics.
fn decode_never_panics(bytes: &[u8]) -> Result<(), TestCaseError> {
    match Model::from_msgpack(bytes, "fuzzed") {
        Ok(m) => {
            // A flip inside a number can leave a valid model; using it must not panic either.
            let _ = m.reproduce(&short_spec());
        }
        Err(Error::Decode { .. } | Error::InvalidModel(_) | Error::UnsupportedVersion { .. }) => {}
        Err(other) => prop_assert!(false, "unexpected error kind: {other:?}"),
    }
    Ok(())
}

proptest! {
    #![proptest_config(common::proptest_config("serialization"))]

    #[test]
    fn random_byte_flips_never_panic(flips in proptest::collection::vec((any::<proptest::sample::Index>(), 1u8..=255), 1..8)) {
        let mut bytes = msgpack().to_vec();
        for (at, mask) in &flips {
            let i = at.index(bytes.len());
            bytes[i] ^= mask;
        }
        decode_never_panics(&bytes)?;
    }

    #[test]
    fn random_truncations_with_flips_never_panic(cut in any::<proptest::sample::Index>(), at in any::<proptest::sample::Index>(), mask in 1u8..=255) {
        let mut bytes = msgpack()[..cut.index(msgpack().len())].to_vec();
        if !bytes.is_empty() {
            let i = at.index(bytes.len());
            bytes[i] ^= mask;
        }
        decode_never_panics(&bytes)?;
    }
}
