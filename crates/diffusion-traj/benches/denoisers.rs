//! The reference shape (16 candidates, horizon 13, 37 values: 16 state + 21 action dims):
//! DDIM-16 sampling and training steps (batch 256) for the MLP (with and without the linear
//! skip) and the temporal U-Net at its default width (d = 32); DDIM-16 sampling alone for the
//! paper's width (d = 128). For each U-Net, the same 16 noise predictions of 16 rows through
//! candle (`UNetDenoiser::predict`, what sampling ran before the packed U-Net) in the same
//! run.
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
    let paper_width = UNetConfig {
        base_width: 128,
        ..UNetConfig::default()
    };
    for (name, unet, linear_skip) in [
        ("MLP 256x3", None, false),
        ("MLP 256x3 + linear skip", None, true),
        ("U-Net d=32", Some(UNetConfig::default()), false),
        ("U-Net d=128", Some(paper_width), false),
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
        if let Some(unet) = &unet {
            candle_predictions(c, name, unet);
            if unet.base_width > 32 {
                // Five training steps at the paper's width take minutes; not benched.
                continue;
            }
        }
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

/// 16 noise predictions (DDIM-16's) of 16 trajectories through candle's forward.
fn candle_predictions(c: &mut Criterion, name: &str, unet: &UNetConfig) {
    use candle_core::{DType, Device, Tensor};
    let vars = candle_nn::VarMap::new();
    let vb = candle_nn::VarBuilder::from_varmap(&vars, DType::F32, &Device::Cpu);
    let net = UNetDenoiser::new(unet, H, DIM, 1, vb).unwrap();
    let x = Tensor::randn(0f32, 1.0, (16, H * DIM), &Device::Cpu).unwrap();
    let ctx = Tensor::ones((16, 2), DType::F32, &Device::Cpu).unwrap();
    // Candle's matrix products on one thread, as sampling ran them.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    c.bench_function(
        &format!("{name}: 16 candle predictions of 16 x 13 x 37 (DDIM-16's)"),
        |b| {
            b.iter(|| {
                pool.install(|| {
                    for step in 0..16 {
                        let t = Tensor::full((step * 16) as f32, 16, &Device::Cpu).unwrap();
                        net.predict(&x, &t, &ctx).unwrap();
                    }
                })
            })
        },
    );
}

criterion_group! { name = benches; config = Criterion::default().sample_size(10); targets = bench }
criterion_main!(benches);
