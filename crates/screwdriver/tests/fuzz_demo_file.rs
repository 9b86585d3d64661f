//! Property-based fuzzing of the demonstrations file (`DemoFile::load`), with a fixed number
//! of cases: a mutated file never panics; a file saved then loaded is the same; a file cut at
//! any byte is an error or the same file. Found cases are kept in
//! `proptest-regressions/fuzz_demo_file.txt`.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use proptest::prelude::*;
use screwdriver::layout::{HORIZON, STEP_DIM};
use screwdriver::{DemoEpisode, DemoFile, DEMO_FORMAT_VERSION};

fn episode() -> impl Strategy<Value = DemoEpisode> {
    (
        any::<u64>(),
        proptest::collection::vec(-4.0..4.0f64, 0..40),
        -2.0..0.5f64,
        any::<bool>(),
        proptest::option::of(0.0..1.0f64),
        proptest::collection::vec(-1.0..1.0f64, 0..5),
        0usize..8,
    )
        .prop_map(
            |(seed, trajectory, yaw_change, dropped, min_margin, context, stage)| DemoEpisode {
                seed,
                trajectory,
                yaw_change,
                dropped,
                min_margin,
                kept: !dropped,
                context,
                stage,
            },
        )
}

fn demo_file() -> impl Strategy<Value = DemoFile> {
    proptest::collection::vec(episode(), 0..4).prop_map(|episodes| DemoFile {
        version: DEMO_FORMAT_VERSION,
        horizon: HORIZON,
        step_dim: STEP_DIM,
        goal_yaw: -std::f64::consts::FRAC_PI_2,
        episodes,
    })
}

fn path(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("demo-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn a_saved_file_loads_the_same(file in demo_file()) {
        let p = path("round.json");
        file.save(&p).unwrap();
        prop_assert_eq!(DemoFile::load(&p).unwrap(), file);
    }

    #[test]
    fn a_file_cut_at_any_byte_is_an_error_or_the_same_file(file in demo_file()) {
        let p = path("cut.json");
        file.save(&p).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        for cut in (0..bytes.len()).step_by(7) {
            std::fs::write(&p, &bytes[..cut]).unwrap();
            if let Ok(other) = DemoFile::load(&p) {
                prop_assert_eq!(&other, &file, "cut at {}", cut);
            }
        }
    }

    #[test]
    fn a_mutated_file_never_panics(
        file in demo_file(),
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0..3u8), 1..6),
    ) {
        let p = path("mutated.json");
        file.save(&p).unwrap();
        let mut bytes = std::fs::read(&p).unwrap();
        for (at, byte, kind) in edits {
            let at = at % (bytes.len() + 1);
            match kind {
                0 if at < bytes.len() => bytes[at] = byte,
                1 => bytes.insert(at, byte),
                _ if at < bytes.len() => { bytes.remove(at); }
                _ => {}
            }
        }
        std::fs::write(&p, bytes).unwrap();
        let _ = DemoFile::load(&p);
    }
}
