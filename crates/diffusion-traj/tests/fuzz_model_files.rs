//! Property-based fuzzing of a saved model's two files, with a fixed number of cases: a
//! mutated `model.json` or `model.safetensors` never panics the load; a model saved then
//! loaded has the same metadata and samples the same trajectories; either file cut at any
//! byte is an error or the same model. Found cases are kept in
//! `proptest-regressions/fuzz_model_files.txt`.
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::dataset;
use diffusion_traj::{DiffusionModel, MlpConfig, ModelConfig, SampleRequest, Sampler};
use proptest::prelude::*;

/// A small saved model in a fresh directory (`name` and the process make it unique).
fn saved(name: &str, seed: u64) -> (std::path::PathBuf, DiffusionModel) {
    let config = ModelConfig {
        steps: 8,
        mlp: MlpConfig {
            hidden: 8,
            layers: 1,
            time_embedding: 4,
            linear_skip: seed.is_multiple_of(2),
        },
        init_seed: seed,
        ..Default::default()
    };
    let model = DiffusionModel::new(&dataset(16, 3), config).unwrap();
    let dir = std::env::temp_dir().join(format!("diffusion-fuzz-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    model.save(&dir).unwrap();
    (dir, model)
}

fn samples(model: &DiffusionModel) -> Vec<Vec<f64>> {
    let start = [0.1, -0.2];
    let request = SampleRequest {
        context: Some(&[1.0, 0.0]),
        ..SampleRequest::new(&start, 2, Sampler::Ddim { steps: 4, eta: 0.0 }, 9)
    };
    model.sample(&request).unwrap()
}

/// `bytes` with `edits` applied: (where, byte, 0 replace / 1 insert / 2 delete).
fn mutate(mut bytes: Vec<u8>, edits: &[(usize, u8, u8)]) -> Vec<u8> {
    for &(at, byte, kind) in edits {
        let at = at % (bytes.len() + 1);
        match kind {
            0 if at < bytes.len() => bytes[at] = byte,
            1 => bytes.insert(at, byte),
            _ if at < bytes.len() => {
                bytes.remove(at);
            }
            _ => {}
        }
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn a_saved_model_loads_the_same(seed in 0u64..1000) {
        let (dir, model) = saved("round", seed);
        let back = DiffusionModel::load(&dir).unwrap();
        prop_assert_eq!(back.metadata(), model.metadata());
        prop_assert_eq!(samples(&back), samples(&model));
    }

    #[test]
    fn mutated_files_never_panic_the_load(
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0..3u8), 1..6),
        weights in any::<bool>(),
    ) {
        let (dir, _) = saved("mutated", 1);
        let file = dir.join(if weights { "model.safetensors" } else { "model.json" });
        let bytes = std::fs::read(&file).unwrap();
        std::fs::write(&file, mutate(bytes, &edits)).unwrap();
        let _ = DiffusionModel::load(&dir);
    }

    #[test]
    fn a_file_cut_at_any_byte_is_an_error_or_the_same_model(
        cuts in proptest::collection::vec(any::<prop::sample::Index>(), 8),
        weights in any::<bool>(),
    ) {
        let (dir, model) = saved("cut", 2);
        let file = dir.join(if weights { "model.safetensors" } else { "model.json" });
        let bytes = std::fs::read(&file).unwrap();
        for cut in cuts.iter().map(|i| i.index(bytes.len())) {
            std::fs::write(&file, &bytes[..cut]).unwrap();
            if let Ok(other) = DiffusionModel::load(&dir) {
                prop_assert_eq!(other.metadata(), model.metadata(), "cut at {}", cut);
                prop_assert_eq!(samples(&other), samples(&model));
            }
        }
    }
}
