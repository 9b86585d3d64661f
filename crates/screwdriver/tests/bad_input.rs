#![allow(clippy::expect_used, clippy::unwrap_used)]

use screwdriver::{DemoFile, DiffusionPlanner, PlannerConfig, Task, TaskAssets};

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("screwdriver-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_missing_asset_is_named() {
    let dir = temp_dir("assets");
    let err = TaskAssets::load(&dir).unwrap_err().to_string();
    assert!(
        err.contains("allegro_right.urdf") && err.contains("missing"),
        "{err}"
    );
    std::fs::copy(
        TaskAssets::default_dir().join("allegro_right.urdf"),
        dir.join("allegro_right.urdf"),
    )
    .unwrap();
    let err = TaskAssets::load(&dir).unwrap_err().to_string();
    assert!(err.contains("screwdriver.urdf"), "{err}");
    std::fs::write(dir.join("screwdriver.urdf"), "<robot name='x'><link").unwrap();
    let err = TaskAssets::load(&dir).unwrap_err().to_string();
    assert!(err.contains("screwdriver.urdf"), "{err}");
}

#[test]
fn missing_or_corrupt_model_files_are_named() {
    let dir = temp_dir("model");
    let err = DiffusionPlanner::load(&dir, PlannerConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("model.json"), "{err}");
    let shipped = screwdriver::task_model_dir(Task::Turn);
    std::fs::copy(shipped.join("model.json"), dir.join("model.json")).unwrap();
    let err = DiffusionPlanner::load(&dir, PlannerConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("model.safetensors"), "{err}");
    // Truncated weights.
    let bytes = std::fs::read(shipped.join("model.safetensors")).unwrap();
    std::fs::write(dir.join("model.safetensors"), &bytes[..bytes.len() / 2]).unwrap();
    let err = DiffusionPlanner::load(&dir, PlannerConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("model.safetensors"), "{err}");
    // Corrupt metadata.
    std::fs::write(dir.join("model.safetensors"), &bytes).unwrap();
    std::fs::write(dir.join("model.json"), "{\"version\": 1").unwrap();
    let err = DiffusionPlanner::load(&dir, PlannerConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("model.json"), "{err}");
    // Zero candidates.
    std::fs::copy(shipped.join("model.json"), dir.join("model.json")).unwrap();
    let config = PlannerConfig {
        candidates: 0,
        ..PlannerConfig::default()
    };
    let err = DiffusionPlanner::load(&dir, config)
        .unwrap_err()
        .to_string();
    assert!(err.contains("candidates"), "{err}");
    // Metadata that stores no data range (older model files) is refused at load, naming it.
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(shipped.join("model.json")).unwrap())
            .unwrap();
    let normalizer = meta["normalizer"].as_object_mut().unwrap();
    normalizer.remove("low");
    normalizer.remove("high");
    std::fs::write(dir.join("model.json"), meta.to_string()).unwrap();
    let err = DiffusionPlanner::load(&dir, PlannerConfig::default())
        .unwrap_err()
        .to_string();
    assert!(err.contains("model.json") && err.contains("low"), "{err}");
    std::fs::copy(shipped.join("model.json"), dir.join("model.json")).unwrap();
    assert!(DiffusionPlanner::load(&dir, PlannerConfig::default()).is_ok());
}

#[test]
fn bad_demo_files_and_method_names_are_named() {
    let dir = temp_dir("demos");
    let path = dir.join("demos.json");
    let err = DemoFile::load(&path).unwrap_err().to_string();
    assert!(err.contains("demos.json"), "{err}");
    std::fs::write(&path, "not json").unwrap();
    let err = DemoFile::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("demos.json") && err.contains("not a demonstration file"),
        "{err}"
    );
    std::fs::write(
        &path,
        r#"{"version":99,"horizon":13,"step_dim":37,"goal_yaw":-1.5,"episodes":[]}"#,
    )
    .unwrap();
    let err = DemoFile::load(&path).unwrap_err().to_string();
    assert!(err.contains("version 99"), "{err}");
    std::fs::write(
        &path,
        r#"{"version":1,"horizon":5,"step_dim":37,"goal_yaw":-1.5,"episodes":[]}"#,
    )
    .unwrap();
    let err = DemoFile::load(&path).unwrap_err().to_string();
    assert!(err.contains("layout 5x37"), "{err}");
    let file = DemoFile::load(&path);
    assert!(file.is_err());
    let empty = DemoFile {
        version: 1,
        horizon: 13,
        step_dim: 37,
        goal_yaw: -1.5,
        episodes: vec![],
    };
    let err = screwdriver::dataset(&empty).unwrap_err().to_string();
    assert!(err.contains("no kept episode"), "{err}");
    let err = screwdriver::methods::built_in_named("spin")
        .unwrap_err()
        .to_string();
    assert!(err.contains("`spin`") && err.contains("lp-ds"), "{err}");
    let lp_ds = screwdriver::methods::built_in_named("lp-ds").unwrap();
    assert_eq!(lp_ds.name(), "lp-ds");
}
