//! Model files edited by hand or corrupted: every bad field is refused at load, naming the file.
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::dataset;
use diffusion_traj::{DiffusionModel, MlpConfig, ModelConfig};

fn saved_model(name: &str) -> (std::path::PathBuf, DiffusionModel) {
    let data = dataset(64, 3);
    let config = ModelConfig {
        steps: 16,
        mlp: MlpConfig {
            hidden: 16,
            layers: 1,
            time_embedding: 8,
            linear_skip: false,
        },
        ..Default::default()
    };
    let model = DiffusionModel::new(&data, config).unwrap();
    let dir = std::env::temp_dir().join(format!("diffusion-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    model.save(&dir).unwrap();
    (dir, model)
}

/// Loads `dir` after `edit` changed its model.json; the error text.
fn load_edited(dir: &std::path::Path, edit: impl Fn(&mut serde_json::Value)) -> String {
    let path = dir.join("model.json");
    let original = std::fs::read_to_string(&path).unwrap();
    let mut meta: serde_json::Value = serde_json::from_str(&original).unwrap();
    edit(&mut meta);
    std::fs::write(&path, meta.to_string()).unwrap();
    let err = DiffusionModel::load(dir).expect_err("an edited model must be refused");
    std::fs::write(&path, original).unwrap();
    err.to_string()
}

#[test]
fn bad_normalizers_and_schedules_are_refused_naming_the_file() {
    let (dir, _) = saved_model("normalizer");
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(&str, Edit, &str)> = vec![
        (
            "std cut short",
            Box::new(|m| m["normalizer"]["std"] = serde_json::json!([1.0])),
            "normalizer std has length 1, expected 2",
        ),
        (
            "empty mean",
            Box::new(|m| m["normalizer"]["mean"] = serde_json::json!([])),
            "normalizer mean has length 0",
        ),
        (
            "mean cut short",
            Box::new(|m| m["normalizer"]["mean"] = serde_json::json!([0.5])),
            "normalizer mean has length 1",
        ),
        (
            "negative std",
            Box::new(|m| m["normalizer"]["std"][0] = serde_json::json!(-1.0)),
            "normalizer std",
        ),
        (
            "high cut short",
            Box::new(|m| m["normalizer"]["high"] = serde_json::json!([1.0])),
            "normalizer high",
        ),
        (
            "a billion diffusion steps",
            Box::new(|m| m["config"]["steps"] = serde_json::json!(1_000_000_000u64)),
            "diffusion steps",
        ),
        (
            "a condition wider than a step",
            Box::new(|m| m["condition_dim"] = serde_json::json!(5)),
            "condition_dim",
        ),
    ];
    for (what, edit, needle) in cases {
        let err = load_edited(&dir, edit);
        assert!(
            err.contains("model.json") && err.contains(needle),
            "{what}: {err}"
        );
    }
    assert!(DiffusionModel::load(&dir).is_ok());
}

#[test]
fn nan_weights_are_refused_naming_the_file_and_the_weight() {
    let (dir, _) = saved_model("nan");
    let path = dir.join("model.safetensors");
    let mut tensors = candle_core::safetensors::load(&path, &candle_core::Device::Cpu).unwrap();
    let name = tensors.keys().min().unwrap().clone();
    let t = &tensors[&name];
    let mut values = t.flatten_all().unwrap().to_vec1::<f32>().unwrap();
    values[0] = f32::NAN;
    let nan = candle_core::Tensor::from_vec(values, t.shape(), &candle_core::Device::Cpu).unwrap();
    tensors.insert(name.clone(), nan);
    candle_core::safetensors::save(&tensors, &path).unwrap();
    record_digest(&dir);
    let err = DiffusionModel::load(&dir).unwrap_err().to_string();
    assert!(
        err.contains("model.safetensors") && err.contains(&name) && err.contains("not finite"),
        "{err}"
    );
}

/// Writes the digest of `dir`'s model.safetensors into its model.json, as a save would (for
/// tests that edit the weights on purpose).
fn record_digest(dir: &std::path::Path) {
    use sha2::{Digest, Sha256};
    let bytes = std::fs::read(dir.join("model.safetensors")).unwrap();
    let hex: String = Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let path = dir.join("model.json");
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    meta["weights_sha256"] = serde_json::json!(hex);
    std::fs::write(&path, meta.to_string()).unwrap();
}

/// A save killed between its two renames leaves the new weights beside the old metadata:
/// the pair is refused, naming the weights, and so are the files of two models.
#[test]
fn weights_of_another_save_are_refused() {
    let (dir, model) = saved_model("torn");
    let (other_dir, _) = saved_model("torn-other");
    // Another model's weights (the same shapes, other values) beside this one's metadata.
    let data = dataset(64, 3);
    let other = DiffusionModel::new(
        &data,
        ModelConfig {
            init_seed: 7,
            ..model.metadata().config.clone()
        },
    )
    .unwrap();
    other.save(&other_dir).unwrap();
    std::fs::copy(
        other_dir.join("model.safetensors"),
        dir.join("model.safetensors"),
    )
    .unwrap();
    let err = DiffusionModel::load(&dir).unwrap_err().to_string();
    assert!(
        err.contains("model.safetensors")
            && err.contains("not the weights model.json was saved with"),
        "{err}"
    );
    // A model.json of the version before the digest is refused, saying why.
    model.save(&dir).unwrap();
    let err = load_edited(&dir, |m| {
        m["version"] = serde_json::json!(1);
        m.as_object_mut().unwrap().remove("weights_sha256");
    });
    assert!(
        err.contains("format version 1") && err.contains("digest"),
        "{err}"
    );
    assert!(DiffusionModel::load(&dir).is_ok());
}

/// A configuration that does not use every saved weight (fewer layers, no linear skip), or
/// needs one the file lacks (more layers), is refused naming the weight.
#[test]
fn weights_the_configuration_does_not_use_or_lacks_are_refused_naming_them() {
    let data = dataset(64, 3);
    let config = ModelConfig {
        steps: 16,
        mlp: MlpConfig {
            hidden: 16,
            layers: 2,
            time_embedding: 8,
            linear_skip: true,
        },
        ..Default::default()
    };
    let model = DiffusionModel::new(&data, config).unwrap();
    let dir = std::env::temp_dir().join(format!("diffusion-files-unused-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    model.save(&dir).unwrap();
    for (edit, word) in [
        (serde_json::json!({"layers": 1}), "does not use"),
        (serde_json::json!({"layers": 0}), "does not use"),
        (serde_json::json!({"linear_skip": false}), "does not use"),
        (serde_json::json!({"layers": 3}), "lacks"),
    ] {
        let err = load_edited(&dir, |m| {
            for (k, v) in edit.as_object().unwrap() {
                m["config"]["mlp"][k] = v.clone();
            }
        });
        assert!(
            err.contains("model.safetensors") && err.contains(word) && err.contains("weight"),
            "{edit}: {err}"
        );
    }
    assert!(DiffusionModel::load(&dir).is_ok());
}

#[test]
fn metadata_round_trips_bit_for_bit() {
    let (dir, model) = saved_model("roundtrip");
    let back = DiffusionModel::load(&dir).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    let (a, b) = (&model.metadata().normalizer, &back.metadata().normalizer);
    for (x, y) in [
        (&a.mean, &b.mean),
        (&a.std, &b.std),
        (&a.low, &b.low),
        (&a.high, &b.high),
    ] {
        assert_eq!(bits(x), bits(y));
    }
    assert_eq!(back.metadata(), model.metadata());
}

#[test]
fn training_reports_each_step_through_the_callback() {
    let (_, mut model) = saved_model("progress");
    let data = dataset(64, 3);
    let mut seen = Vec::new();
    let config = diffusion_traj::TrainConfig {
        steps: 5,
        batch: 8,
        validate_every: 2,
        ..Default::default()
    };
    let summary = model
        .train_with_progress(&data, &config, &mut |p| seen.push(*p))
        .unwrap();
    assert_eq!(
        seen.iter().map(|p| p.step).collect::<Vec<_>>(),
        [1, 2, 3, 4, 5]
    );
    assert!(seen.iter().all(|p| p.steps == 5 && p.loss.is_finite()));
    assert!(seen[0].best_validation.is_none() && seen[1].best_validation.is_some());
    assert_eq!(seen[4].loss, summary.final_loss);
}
