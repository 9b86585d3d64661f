//! `run --video` writes a GIF of the episode, a frame per control update, with the overlays;
//! it refuses to record more than one episode.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::process::Command;

/// The palette index of the estimated axis and of the planned targets (video.rs: seven base
/// colours of 32 shades, then the overlays).
const AXIS: u8 = 7 * 32;
const TARGET: u8 = AXIS + 1;

fn temp_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("screwdriver-video-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn run_writes_a_gif_of_every_control_update_with_the_overlays() {
    let dir = temp_dir("ok");
    let path = dir.join("ep.gif");
    let out = Command::new(env!("CARGO_BIN_EXE_screwdriver"))
        .args([
            "run", "--method", "both", "--seed", "5001", "--quiet", "--video",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut decoder = options
        .read_info(std::fs::File::open(&path).unwrap())
        .unwrap();
    let mut frames = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), (320, 320));
        frames.push(frame.buffer.to_vec());
    }
    // The turn task's 12 control updates (seed 5001's "both" does not drop).
    assert_eq!(frames.len(), 12);
    for (i, frame) in frames.iter().enumerate() {
        assert!(frame.contains(&AXIS), "frame {i} has no estimated axis");
        assert!(frame.contains(&TARGET), "frame {i} has no planned target");
    }
    assert_ne!(frames[0], frames[11], "the hand and the screwdriver moved");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_video_of_several_methods_is_refused_and_writes_nothing() {
    let dir = temp_dir("several");
    let path = dir.join("ep.gif");
    let out = Command::new(env!("CARGO_BIN_EXE_screwdriver"))
        .args(["run", "--method", "all", "--video"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--video") && err.contains("single --method"),
        "{err}"
    );
    assert!(!path.exists());
}
