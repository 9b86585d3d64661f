//! `run --rerun` writes a rerun recording of the episode (feature `rerun`): decoded, it holds
//! every entity of every control update; it refuses several episodes; a build without the
//! feature says how to build with it and writes nothing.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::process::Command;

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("screwdriver-rerun-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run(args: &[&str], path: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_screwdriver"))
        .args(args)
        .arg("--rerun")
        .arg(path)
        .output()
        .unwrap()
}

#[cfg(feature = "rerun")]
#[test]
fn run_writes_a_recording_of_every_control_update() {
    use std::collections::BTreeMap;

    use rerun::external::re_log_encoding::DecoderApp;
    use rerun::log::{Chunk, LogMsg};

    let dir = temp_dir("ok");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("ep.rrd");
    let out = run(
        &["run", "--method", "lp-ds", "--seed", "5001", "--quiet"],
        &path,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut partial = path.as_os_str().to_owned();
    partial.push(".partial");
    assert!(
        !std::path::Path::new(&partial).exists(),
        "the partial file was left"
    );
    // Rows logged per entity, over the whole recording.
    let mut rows: BTreeMap<String, usize> = BTreeMap::new();
    let reader = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
    for msg in DecoderApp::decode_eager(reader).unwrap() {
        if let LogMsg::ArrowMsg(_, arrow) = msg.unwrap() {
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            *rows.entry(chunk.entity_path().to_string()).or_default() += chunk.num_rows();
        }
    }
    // lp-ds from seed 5001 runs the turn task's 12 steps without a drop: each entity once per
    // control update (the static view coordinates aside).
    for entity in [
        "/world/hand/capsules",
        "/world/hand/spheres",
        "/world/screwdriver/cylinders",
        "/world/table/boxes",
        "/world/cloud",
        "/world/pose/estimate",
        "/world/pose/truth",
        "/world/plan/fingertip_paths",
        "/world/plan/next_targets",
        "/world/lp_forces",
        "/scalars/yaw/true_rad",
        "/scalars/yaw_error_deg",
        "/scalars/lp_eta",
        "/scalars/ms/perception",
    ] {
        assert_eq!(rows.get(entity), Some(&12), "{entity} in {rows:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[cfg(feature = "rerun")]
#[test]
fn a_recording_of_several_methods_is_refused_and_writes_nothing() {
    let dir = temp_dir("several");
    let path = dir.join("ep.rrd");
    let out = run(&["run", "--method", "all"], &path);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--rerun records one episode"), "{err}");
    assert!(!dir.exists());
}

#[cfg(feature = "rerun")]
#[test]
fn a_recording_into_a_missing_folder_names_the_file() {
    let dir = temp_dir("missing");
    let path = dir.join("no").join("ep.rrd");
    let out = run(&["run", "--method", "baseline", "--quiet"], &path);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("ep.rrd"), "{err}");
    assert!(!dir.exists());
}

#[cfg(not(feature = "rerun"))]
#[test]
fn a_recording_in_a_build_without_rerun_says_how_to_build_with_it() {
    let dir = temp_dir("no-feature");
    let path = dir.join("ep.rrd");
    let out = run(&["run", "--method", "baseline"], &path);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--features rerun"), "{err}");
    assert!(!dir.exists());
}
