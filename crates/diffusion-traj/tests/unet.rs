#![allow(clippy::expect_used, clippy::unwrap_used)]
//! The temporal U-Net denoiser: builds, trains, samples with inpainting, saves and loads.

mod common;

use common::{assert_rejects_weights_of, dataset, H};
use diffusion_traj::*;

fn small_unet() -> ModelConfig {
    ModelConfig {
        steps: 64,
        unet: Some(UNetConfig {
            base_width: 8,
            groups: 4,
            time_embedding: 16,
        }),
        ..Default::default()
    }
}

fn train(model: &mut DiffusionModel, data: &TrajectoryDataset, steps: usize) -> TrainSummary {
    model
        .train(
            data,
            &TrainConfig {
                steps,
                batch: 64,
                learning_rate: 3e-3,
                warmup: 20,
                validate_every: steps,
                // A short run: an EMA of 0.995 would still hold a fifth of the initial weights.
                ema_decay: 0.95,
                ..Default::default()
            },
        )
        .unwrap()
}

#[test]
fn unet_learns_the_noise_samples_with_inpainting_and_round_trips() {
    let data = dataset(512, 1);
    let mut model = DiffusionModel::new(&data, small_unet()).unwrap();
    let short = {
        let mut m = DiffusionModel::new(&data, small_unet()).unwrap();
        train(&mut m, &data, 5).best_validation_loss.unwrap()
    };
    let summary = train(&mut model, &data, 300);
    let long = summary.best_validation_loss.unwrap();
    println!(
        "U-Net validation loss after 5 steps {short:.3}, after 300 {long:.3} (train {:.3}, {:.1} s)",
        summary.final_loss, summary.secs
    );
    // Predicting no noise scores about 1; the U-Net must learn most of it.
    assert!(long < 0.5 * short && long < 0.4, "{short} -> {long}");

    let start = [0.1, -0.2];
    let ddim = Sampler::Ddim {
        steps: 16,
        eta: 0.0,
    };
    let samples = model
        .sample(&SampleRequest::new(&start, 16, ddim, 3).with_context(&[1.0, 0.0], 1.0))
        .unwrap();
    assert_eq!(samples.len(), 16);
    for s in &samples {
        assert_eq!(s.len(), H * 2);
        assert_eq!((s[0], s[1]), (start[0], start[1]), "inpainting");
        assert!(s.iter().all(|v| v.is_finite()));
    }

    let dir = std::env::temp_dir().join(format!("diffusion-unet-{}", std::process::id()));
    model.save(&dir).unwrap();
    let text = std::fs::read_to_string(dir.join("model.json")).unwrap();
    assert!(
        text.contains("\"unet\""),
        "the architecture is in the metadata"
    );
    let back = DiffusionModel::load(&dir).unwrap();
    assert_eq!(back.metadata(), model.metadata());
    let again = back
        .sample(&SampleRequest::new(&start, 16, ddim, 3).with_context(&[1.0, 0.0], 1.0))
        .unwrap();
    assert_eq!(again, samples);
    // An MLP's weights do not load as this U-Net.
    let mlp = DiffusionModel::new(
        &data,
        ModelConfig {
            steps: 64,
            ..Default::default()
        },
    )
    .unwrap();
    assert_rejects_weights_of(&dir, &mlp);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unet_of_the_reference_shape_and_bad_configs() {
    // The task's trajectories: 13 steps (not a multiple of 4: padded inside) of 37 values.
    let samples = (0..4)
        .map(|i| TrajectorySample {
            trajectory: (0..13 * 37)
                .map(|k| ((k + i) as f64 * 0.01).sin())
                .collect(),
            context: vec![],
        })
        .collect();
    let data = TrajectoryDataset::new(13, 37, 16, 0, samples).unwrap();
    let model = DiffusionModel::new(
        &data,
        ModelConfig {
            unet: Some(UNetConfig::default()),
            ..Default::default()
        },
    )
    .unwrap();
    let start: Vec<f64> = (0..16).map(|k| k as f64 * 0.01).collect();
    let out = model
        .sample(&SampleRequest::new(
            &start,
            2,
            Sampler::Ddim { steps: 2, eta: 0.0 },
            0,
        ))
        .unwrap();
    assert_eq!(out.len(), 2);
    assert!(out
        .iter()
        .all(|t| t.len() == 13 * 37 && t[..16] == start[..]));
    let bad = DiffusionModel::new(
        &data,
        ModelConfig {
            unet: Some(UNetConfig {
                base_width: 30,
                groups: 8,
                time_embedding: 16,
            }),
            ..Default::default()
        },
    );
    assert!(
        matches!(&bad, Err(DiffusionError::Config(m)) if m.contains("groups")),
        "{bad:?}"
    );
}
