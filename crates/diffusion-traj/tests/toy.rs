#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::{assert_rejects_weights_of, dataset, GOALS, H};
use diffusion_traj::*;

/// (on a true line within tol, index of the goal it ends nearest).
fn judge(traj: &[f64], tol: f64) -> (bool, usize) {
    let end = [traj[2 * (H - 1)], traj[2 * (H - 1) + 1]];
    let goal = if (end[1] - 1.0).abs() < (end[1] + 1.0).abs() {
        0
    } else {
        1
    };
    let (s, g) = ([traj[0], traj[1]], GOALS[goal]);
    let worst = (0..H)
        .map(|k| {
            let a = k as f64 / (H - 1) as f64;
            ((traj[2 * k] - (s[0] + (g[0] - s[0]) * a)).powi(2)
                + (traj[2 * k + 1] - (s[1] + (g[1] - s[1]) * a)).powi(2))
            .sqrt()
        })
        .fold(0.0, f64::max);
    (worst < tol, goal)
}

fn trained() -> DiffusionModel {
    let data = dataset(2000, 1);
    let config = ModelConfig {
        steps: 256,
        mlp: MlpConfig {
            hidden: 128,
            layers: 2,
            time_embedding: 32,
            linear_skip: false,
        },
        context_dropout: 0.3,
        clip_denoised: true,
        ..Default::default()
    };
    let mut model = DiffusionModel::new(&data, config).unwrap();
    let summary = model
        .train(
            &data,
            &TrainConfig {
                steps: 9000,
                batch: 256,
                learning_rate: 2e-3,
                ..Default::default()
            },
        )
        .unwrap();
    println!("trained: {summary:?}");
    model
}

fn stats(samples: &[Vec<f64>], tol: f64) -> (f64, f64) {
    let judged: Vec<(bool, usize)> = samples.iter().map(|t| judge(t, tol)).collect();
    let on = judged.iter().filter(|j| j.0).count() as f64 / samples.len() as f64;
    let a = judged.iter().filter(|j| j.1 == 0).count() as f64 / samples.len() as f64;
    (on, a)
}

/// The bar: at least 95% of samples on a true line within `tol` and the two modes
/// at 50% +- 10%, with DDIM over 16 steps and with DDPM over the 256; with context at least
/// 95% on the asked-for mode; DDIM and DDPM within 5 points of each other on both rates. The
/// model is an MLP 128 x 2 trained 9000 steps with x0 clipping (about 90 s). Measured with
/// this test's data and seeds, 400 context-free samples (DDIM noise seed 3):
/// - 9000 steps: DDIM 16 97.0% on a line, goal A 55.0%; DDPM 256 (noise seed 5) 99.8%,
///   52.2%, context 100% and 100% (103 s in the dev profile).
/// - 6000 steps: DDIM 94.0%; 3000 steps: DDIM 89.2% (DDIM 16 with eta 1 91.5%, DDIM 64
///   with eta 1 96.0%), DDPM 98.0%, 53.0%; without clipping DDPM 91.5%, 31.5%.
/// - MLP 256 x 2, 3000 steps: DDIM 95.5%, 54.0%; DDPM 99.3%, 52.0%.
#[test]
fn learns_both_modes_follows_the_context_and_inpaints_the_start() {
    let model = trained();
    let start = [0.1, -0.2];
    let tol = 0.15;
    let ddpm = model
        .sample(&SampleRequest::new(&start, 400, Sampler::Ddpm, 5))
        .unwrap();
    let (on, a) = stats(&ddpm, tol);
    println!("no context, DDPM 256: on a line {on:.3}, goal A {a:.3}");
    assert!(
        ddpm.iter().all(|t| t[0] == start[0] && t[1] == start[1]),
        "inpainting"
    );
    assert!(on >= 0.95, "DDPM: {on} on a line");
    assert!((a - 0.5).abs() <= 0.1, "DDPM: goal A {a}");
    for (ctx, want) in [([1.0, 0.0], 0usize), ([0.0, 1.0], 1)] {
        let s = model
            .sample(&SampleRequest::new(&start, 200, Sampler::Ddpm, 4).with_context(&ctx, 1.0))
            .unwrap();
        let hit = s.iter().filter(|t| judge(t, tol).1 == want).count() as f64 / 200.0;
        println!("context {ctx:?}, DDPM 256: on the asked mode {hit:.3}");
        assert!(hit >= 0.95, "context {ctx:?}: {hit}");
    }
    let ddim = model
        .sample(&SampleRequest::new(
            &start,
            400,
            Sampler::Ddim {
                steps: 16,
                eta: 0.0,
            },
            3,
        ))
        .unwrap();
    let (on_i, a_i) = stats(&ddim, tol);
    println!("no context, DDIM 16: on a line {on_i:.3}, goal A {a_i:.3}");
    assert!(
        ddim.iter().all(|t| t[0] == start[0] && t[1] == start[1]),
        "inpainting"
    );
    assert!(on_i >= 0.95, "DDIM: {on_i} on a line");
    assert!((a_i - 0.5).abs() <= 0.1, "DDIM: goal A {a_i}");
    assert!(
        (on_i - on).abs() <= 0.05 && (a_i - a).abs() <= 0.05,
        "DDIM {on_i} {a_i} vs DDPM {on} {a}"
    );
    warm_starts_keep_the_mode_of_their_trajectory(&model, &ddim, tol);
}

/// A receding-horizon planner's warm start: from a sample that ends at one goal, DDIM-16 at
/// strength 0.25 (its last 4 steps) keeps that goal and the line; at strength 1 the samples
/// split between the goals again, the trajectory nearly forgotten.
fn warm_starts_keep_the_mode_of_their_trajectory(
    model: &DiffusionModel,
    ddim: &[Vec<f64>],
    tol: f64,
) {
    let sampler = Sampler::Ddim {
        steps: 16,
        eta: 0.0,
    };
    for goal in [0usize, 1] {
        let warm = ddim
            .iter()
            .find(|t| judge(t, tol) == (true, goal))
            .expect("a sample on a line to this goal");
        // A shifted start, as a replanning step samples from where the system now is.
        let start = [warm[2], warm[3]];
        let request = |strength| {
            SampleRequest::new(&start, 200, sampler, 11).with_warm_start(WarmStart {
                trajectory: warm,
                strength,
            })
        };
        let near = model.sample(&request(0.25)).unwrap();
        let kept = near.iter().filter(|t| judge(t, tol).1 == goal).count() as f64 / 200.0;
        let (on, _) = stats(&near, tol);
        println!("warm start to goal {goal}, strength 0.25: kept {kept:.3}, on a line {on:.3}");
        assert!(kept >= 0.95, "strength 0.25 kept goal {goal} in {kept}");
        assert!(on >= 0.9, "strength 0.25: {on} on a line");
        assert!(near.iter().all(|t| t[..2] == start), "inpainting");
        // The first three steps known (a receding horizon's executed steps) are reproduced
        // exactly. Written in alone (replacement inpainting, DDIM-16), they do not carry the
        // goal into the rest (the test prints how often it is kept; docs/RESULTS.md,
        // "Replanning", has the figure); with the warm start at 0.5, as the task's replanning
        // uses them, the goal is kept.
        let prefix = &warm[..6];
        let known = model
            .sample(&SampleRequest::new(&warm[..2], 200, sampler, 12).with_prefix(prefix))
            .unwrap();
        assert!(known.iter().all(|t| t[..6] == *prefix), "prefix inpainting");
        let alone = known.iter().filter(|t| judge(t, tol).1 == goal).count() as f64 / 200.0;
        let both = model
            .sample(
                &SampleRequest::new(&warm[..2], 200, sampler, 12)
                    .with_prefix(prefix)
                    .with_warm_start(WarmStart {
                        trajectory: warm,
                        strength: 0.5,
                    }),
            )
            .unwrap();
        let kept = both.iter().filter(|t| judge(t, tol).1 == goal).count() as f64 / 200.0;
        println!(
            "first three steps known, to goal {goal}: kept {alone:.3} alone, {kept:.3} warm-started at 0.5"
        );
        assert!(
            kept >= 0.95,
            "prefix and warm start kept goal {goal} in {kept}"
        );
        assert!(both.iter().all(|t| t[..6] == *prefix), "prefix inpainting");
        let far = model.sample(&request(1.0)).unwrap();
        let kept = far.iter().filter(|t| judge(t, tol).1 == goal).count() as f64 / 200.0;
        println!("warm start to goal {goal}, strength 1: kept {kept:.3}");
        assert!(kept <= 0.8, "strength 1 kept goal {goal} in {kept}");
    }
}

#[test]
fn save_load_sample_is_identical_and_bad_files_are_errors() {
    let data = dataset(200, 2);
    let config = ModelConfig {
        steps: 32,
        mlp: MlpConfig {
            hidden: 32,
            layers: 1,
            time_embedding: 16,
            linear_skip: true,
        },
        ..Default::default()
    };
    let mut model = DiffusionModel::new(&data, config).unwrap();
    model
        .train(
            &data,
            &TrainConfig {
                steps: 20,
                batch: 32,
                ..Default::default()
            },
        )
        .unwrap();
    let dir = std::env::temp_dir().join(format!("diffusion-save-{}", std::process::id()));
    model.save(&dir).unwrap();
    let back = DiffusionModel::load(&dir).unwrap();
    let a = model
        .sample(
            &SampleRequest::new(&[0.0, 0.0], 8, Sampler::Ddim { steps: 8, eta: 0.5 }, 9)
                .with_context(&[1.0, 0.0], 1.5),
        )
        .unwrap();
    let b = back
        .sample(
            &SampleRequest::new(&[0.0, 0.0], 8, Sampler::Ddim { steps: 8, eta: 0.5 }, 9)
                .with_context(&[1.0, 0.0], 1.5),
        )
        .unwrap();
    assert_eq!(a, b);
    assert_eq!(back.metadata(), model.metadata());
    // Another version.
    let text = std::fs::read_to_string(dir.join("model.json")).unwrap();
    std::fs::write(
        dir.join("model.json"),
        text.replace(
            &format!("\"version\": {}", model.metadata().version),
            "\"version\": 99",
        ),
    )
    .unwrap();
    assert!(DiffusionModel::load(&dir)
        .unwrap_err()
        .to_string()
        .contains("version 99"));
    std::fs::write(dir.join("model.json"), &text).unwrap();
    // Truncated weights.
    let w = std::fs::read(dir.join("model.safetensors")).unwrap();
    std::fs::write(dir.join("model.safetensors"), &w[..w.len() / 2]).unwrap();
    assert!(DiffusionModel::load(&dir)
        .unwrap_err()
        .to_string()
        .contains("model.safetensors"));
    // Weights of another shape.
    let other = DiffusionModel::new(
        &data,
        ModelConfig {
            steps: 32,
            mlp: MlpConfig {
                hidden: 16,
                layers: 1,
                time_embedding: 16,
                linear_skip: false,
            },
            ..Default::default()
        },
    )
    .unwrap();
    assert_rejects_weights_of(&dir, &other);
    std::fs::remove_file(dir.join("model.safetensors")).unwrap();
    assert!(DiffusionModel::load(&dir)
        .unwrap_err()
        .to_string()
        .contains("missing"));
    assert!(DiffusionModel::load(&dir.join("nowhere")).is_err());
}

#[test]
fn bad_input_is_an_error() {
    assert!(TrajectoryDataset::new(8, 2, 2, 0, vec![]).is_err());
    let mixed = vec![
        TrajectorySample {
            trajectory: vec![0.0; 16],
            context: vec![],
        },
        TrajectorySample {
            trajectory: vec![0.0; 14],
            context: vec![],
        },
    ];
    assert!(TrajectoryDataset::new(8, 2, 2, 0, mixed)
        .unwrap_err()
        .to_string()
        .contains("sample 1"));
    let mut nan = vec![0.0; 16];
    nan[3] = f64::NAN;
    assert!(matches!(
        TrajectoryDataset::new(
            8,
            2,
            2,
            0,
            vec![TrajectorySample {
                trajectory: nan,
                context: vec![]
            }]
        ),
        Err(DiffusionError::NonFinite {
            what: "trajectory",
            index: 3
        })
    ));
    assert!(NoiseSchedule::new(ScheduleKind::Cosine, 1).is_err());
    let data = dataset(20, 3);
    let model = DiffusionModel::new(
        &data,
        ModelConfig {
            steps: 8,
            mlp: MlpConfig {
                hidden: 8,
                layers: 1,
                time_embedding: 8,
                linear_skip: false,
            },
            ..Default::default()
        },
    )
    .unwrap();
    assert!(matches!(
        model.sample(&SampleRequest::new(&[0.0], 4, Sampler::Ddpm, 0)),
        Err(DiffusionError::WrongLength {
            what: "start state",
            ..
        })
    ));
    assert!(matches!(
        model.sample(
            &SampleRequest::new(&[0.0, 0.0], 4, Sampler::Ddpm, 0).with_context(&[1.0], 1.0)
        ),
        Err(DiffusionError::WrongLength {
            what: "context",
            ..
        })
    ));
    assert!(model
        .sample(&SampleRequest::new(&[0.0, 0.0], 0, Sampler::Ddpm, 0))
        .is_err());
    assert!(model
        .sample(&SampleRequest::new(&[f64::NAN, 0.0], 1, Sampler::Ddpm, 0))
        .is_err());
    let warm = |trajectory, strength| {
        model.sample(
            &SampleRequest::new(&[0.0, 0.0], 1, Sampler::Ddpm, 0).with_warm_start(WarmStart {
                trajectory,
                strength,
            }),
        )
    };
    // The MLP's predictions split over threads give the same samples, to the bit, for any
    // count, even and uneven shares, DDPM's noise included.
    for sampler in [Sampler::Ddim { steps: 4, eta: 0.0 }, Sampler::Ddpm] {
        let on = |threads| {
            model
                .sample(&SampleRequest {
                    threads,
                    ..SampleRequest::new(&[0.1, -0.2], 16, sampler, 7)
                })
                .unwrap()
        };
        let one = on(1);
        for threads in [2, 3, 5, 16, 40] {
            assert_eq!(on(threads), one, "{threads} threads, {sampler:?}");
        }
    }
    let err = model
        .sample(&SampleRequest {
            threads: 0,
            ..SampleRequest::new(&[0.0, 0.0], 1, Sampler::Ddpm, 0)
        })
        .unwrap_err()
        .to_string();
    assert!(err.contains("threads"), "{err}");
    let good = vec![0.0; 16];
    assert!(warm(&good, 0.5).is_ok());
    assert!(matches!(
        warm(&good[..14], 0.5),
        Err(DiffusionError::WrongLength {
            what: "warm-start trajectory",
            expected: 16,
            got: 14
        })
    ));
    let mut bad = good.clone();
    bad[5] = f64::INFINITY;
    assert!(matches!(
        warm(&bad, 0.5),
        Err(DiffusionError::NonFinite {
            what: "warm-start trajectory",
            index: 5
        })
    ));
    let with_prefix = |prefix| {
        model.sample(&SampleRequest::new(&[0.0, 0.0], 1, Sampler::Ddpm, 0).with_prefix(prefix))
    };
    assert!(with_prefix(&good[..6]).is_ok());
    for (prefix, what) in [
        (&good[..1], "known prefix length"),
        (&[0.0; 17][..], "known prefix length"),
        (&[1.0, 0.0, 0.0][..], "begin with the start"),
        (&[0.0, 0.0, f64::NAN][..], "known prefix"),
    ] {
        let err = with_prefix(prefix).unwrap_err().to_string();
        assert!(err.contains(what), "{prefix:?}: {err}");
    }
    for strength in [0.0, -0.1, 1.5, f64::NAN] {
        let err = warm(&good, strength).unwrap_err().to_string();
        assert!(err.contains("warm-start strength"), "{strength}: {err}");
    }
}

#[test]
fn schedules_decrease_alpha_bar_to_near_zero() {
    for kind in [ScheduleKind::Cosine, ScheduleKind::Linear] {
        let s = NoiseSchedule::new(kind, 256).unwrap();
        assert!(s.alpha_bars.windows(2).all(|w| w[1] < w[0]));
        assert!(
            s.alpha_bars[0] > 0.99 && s.alpha_bars[255] < 0.01,
            "{kind:?}: {} {}",
            s.alpha_bars[0],
            s.alpha_bars[255]
        );
    }
}

/// An untrained 8-step model 8 units wide, enough to exercise clipping.
fn tiny_config(clip_denoised: bool) -> ModelConfig {
    ModelConfig {
        steps: 8,
        mlp: MlpConfig {
            hidden: 8,
            layers: 1,
            time_embedding: 8,
            linear_skip: false,
        },
        clip_denoised,
        ..Default::default()
    }
}

#[test]
fn clipping_needs_the_stored_data_range() {
    let data = dataset(50, 4);
    let model = DiffusionModel::new(&data, tiny_config(true)).unwrap();
    let n = &model.metadata().normalizer;
    // The range is the normalised data's per-dimension extremes.
    for d in 0..2 {
        let z: Vec<f64> = data
            .samples
            .iter()
            .flat_map(|s| s.trajectory.iter().skip(d).step_by(2))
            .map(|v| (v - n.mean[d]) / n.std[d])
            .collect();
        assert_eq!(n.low[d], z.iter().cloned().fold(f64::INFINITY, f64::min));
        assert_eq!(
            n.high[d],
            z.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        );
    }
    let sampled = model
        .sample(&SampleRequest::new(&[0.0, 0.0], 3, Sampler::Ddpm, 0))
        .unwrap();
    assert_eq!(sampled.len(), 3);
    // Metadata without the range (written before it was stored) is refused at load.
    let dir = std::env::temp_dir().join(format!("diffusion-clip-{}", std::process::id()));
    model.save(&dir).unwrap();
    let path = dir.join("model.json");
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let normalizer = meta["normalizer"].as_object_mut().unwrap();
    normalizer.remove("low");
    normalizer.remove("high");
    std::fs::write(&path, meta.to_string()).unwrap();
    let err = DiffusionModel::load(&dir).unwrap_err().to_string();
    assert!(err.contains("model.json") && err.contains("low"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn clipping_switched_on_at_sampling_keeps_samples_in_the_data_range() {
    let data = dataset(50, 4);
    // Untrained, so its unclipped samples stray far outside the data.
    let mut model = DiffusionModel::new(&data, tiny_config(false)).unwrap();
    model.set_clip_denoised(true).unwrap();
    assert!(model.metadata().config.clip_denoised);
    let n = model.metadata().normalizer.clone();
    let sampled = model
        .sample(&SampleRequest::new(&[0.0, 0.0], 16, Sampler::Ddpm, 0))
        .unwrap();
    for s in &sampled {
        // The conditioned first values are replaced; the rest come from the last clipped x0.
        for (i, v) in s.iter().enumerate().skip(2) {
            let d = i % 2;
            let (lo, hi) = (
                n.low[d] * n.std[d] + n.mean[d],
                n.high[d] * n.std[d] + n.mean[d],
            );
            assert!(
                *v >= lo - 1e-4 && *v <= hi + 1e-4,
                "value {i} = {v} outside [{lo}, {hi}]"
            );
        }
    }
}

/// Trajectories of 12 planar points on a 2-dimensional linear subspace of their 24 values:
/// point k is (z1 cos 0.3k, z2 sin 0.3k) with z standard normal.
fn subspace_data(n: usize, seed: u64) -> TrajectoryDataset {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha12Rng;
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    let mut normal = move || {
        let (u, v): (f64, f64) = (rng.gen_range(1e-9..1.0), rng.gen_range(0.0..1.0));
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    };
    let samples = (0..n)
        .map(|_| {
            let (z1, z2) = (normal(), normal());
            TrajectorySample {
                trajectory: (0..12)
                    .flat_map(|k| {
                        let a = 0.3 * k as f64;
                        [z1 * a.cos(), z2 * a.sin()]
                    })
                    .collect(),
                context: Vec::new(),
            }
        })
        .collect();
    TrajectoryDataset::new(12, 2, 0, 0, samples).unwrap()
}

/// 24 values through 6 hidden units. At low noise the noise is the trajectory's part off the
/// data's 2-dimensional span, a linear map of all 24 values that 6 units cannot pass through
/// and the skip can (though with one coefficient for every noise level, where the best one
/// grows as the noise falls). Measured: validation loss 0.402 without the skip, 0.322 with;
/// the weights other than the skip start equal (init seed 0) and the skip starts at zero, so a
/// skip that did not train would give the same loss.
#[test]
fn the_linear_skip_lets_a_network_narrower_than_the_trajectory_denoise() {
    let data = subspace_data(2000, 4);
    let loss = |linear_skip: bool| {
        let config = ModelConfig {
            steps: 64,
            mlp: MlpConfig {
                hidden: 6,
                layers: 1,
                time_embedding: 8,
                linear_skip,
            },
            gaussian_skip: true,
            ..Default::default()
        };
        let mut model = DiffusionModel::new(&data, config).unwrap();
        let train = TrainConfig {
            steps: 1500,
            batch: 128,
            learning_rate: 3e-3,
            ..Default::default()
        };
        model
            .train(&data, &train)
            .unwrap()
            .best_validation_loss
            .unwrap()
    };
    let (without, with) = (loss(false), loss(true));
    println!("validation loss without the skip {without:.4}, with {with:.4}");
    assert!(with < 0.9 * without, "without {without:.4}, with {with:.4}");
}
