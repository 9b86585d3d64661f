//! The reference shape (16 candidates, horizon 13, 37 values: 16 state + 21 action dims):
//! DDIM-16 sampling and training steps (batch 256) for the MLP (with and without the linear
//! skip) and the temporal U-Net at their default sizes.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use criterion::{criterion_group, criterion_main, Criterion};
use diffusion_traj::*;

const H: usize = 13;
const DIM: usize = 37;
const STATE: usize = 16;

fn data() -> TrajectoryDataset {
    let samples = (0..512)
        .map(|i| TrajectorySample {
            trajectory: (0..H * DIM)
                .map(|k| ((k * 7 + i * 13) as f64 * 0.01).sin())
                .collect(),
            context: vec![(i % 3) as f64],
        })
        .collect();
    TrajectoryDataset::new(H, DIM, STATE, 1, samples).unwrap()
}

fn bench(c: &mut Criterion) {
    let data = data();
    let start: Vec<f64> = data.samples[0].trajectory[..STATE].to_vec();
    for (name, unet, linear_skip) in [
        ("MLP 256x3", None, false),
        ("MLP 256x3 + linear skip", None, true),
        ("U-Net d=32", Some(UNetConfig::default()), false),
    ] {
        let config = ModelConfig {
            unet,
            mlp: MlpConfig {
                linear_skip,
                ..MlpConfig::default()
            },
            ..Default::default()
        };
        let mut model = DiffusionModel::new(&data, config.clone()).unwrap();
        let params: usize = {
            let dir = std::env::temp_dir().join(format!("denoiser-bench-{}", std::process::id()));
            model.save(&dir).unwrap();
            let bytes = std::fs::metadata(dir.join("model.safetensors"))
                .unwrap()
                .len();
            std::fs::remove_dir_all(&dir).unwrap();
            (bytes / 4) as usize
        };
        println!("{name}: about {params} parameters (safetensors bytes / 4)");
        let mut seed = 0;
        c.bench_function(&format!("{name}: DDIM-16, 16 candidates of 13 x 37"), |b| {
            b.iter(|| {
                seed += 1;
                model
                    .sample(
                        &SampleRequest::new(
                            &start,
                            16,
                            Sampler::Ddim {
                                steps: 16,
                                eta: 0.0,
                            },
                            seed,
                        )
                        .with_context(&[1.0], 1.0),
                    )
                    .unwrap()
            })
        });
        let train = TrainConfig {
            steps: 5,
            batch: 256,
            validation_fraction: 0.0,
            ..Default::default()
        };
        c.bench_function(&format!("{name}: 5 training steps, batch 256"), |b| {
            b.iter(|| model.train(&data, &train).unwrap())
        });
    }
}

criterion_group! { name = benches; config = Criterion::default().sample_size(10); targets = bench }
criterion_main!(benches);
