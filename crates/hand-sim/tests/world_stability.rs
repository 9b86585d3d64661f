//! Random bounded commands never produce NaN or a runaway body; absurd disturbances are flagged.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use hand_sim::{
    GraspClosingConfig, HandScrewdriverModel, HandWorld, InitialState, SimConfig, Simulator,
    WorldStatus,
};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rayon::prelude::*;

/// 1,000 seeded episodes: a settled random grasp (0.1 s of closing), then four 0.1 s actions
/// whose targets move each joint by up to 0.3 rad from the current targets.
#[test]
fn thousand_random_episodes_stay_finite_and_in_the_workspace() {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let grasp = GraspClosingConfig {
        settle_secs: 0.1,
        closing_passes: 1,
        ..GraspClosingConfig::default()
    };
    let failures: Vec<String> = (0..1000u64)
        .into_par_iter()
        .filter_map(|seed| {
            let mut w = HandWorld::new(model.clone(), SimConfig::default(), grasp).expect("world");
            let mut rng = ChaCha12Rng::seed_from_u64(seed);
            w.reset(&InitialState::random(seed, &grasp)).expect("reset");
            for action in 0..4 {
                let mut targets = w.commanded_targets();
                for t in &mut targets {
                    *t += rng.gen_range(-0.3..0.3);
                }
                w.set_joint_targets(&targets).expect("targets");
                let report = w.step(0.1).expect("step");
                let state = w.state();
                let finite = state
                    .q
                    .iter()
                    .chain(state.q_dot.iter())
                    .all(|v| v.is_finite());
                if !finite
                    || matches!(
                        report.status,
                        WorldStatus::Diverged | WorldStatus::LeftWorkspace
                    )
                {
                    return Some(format!(
                        "seed {seed} action {action}: {:?}, finite {finite}",
                        report.status
                    ));
                }
            }
            None
        })
        .collect();
    assert!(
        failures.is_empty(),
        "{} failures: {:?}",
        failures.len(),
        &failures[..failures.len().min(5)]
    );
}

#[test]
fn absurd_push_is_flagged_not_garbage() {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let mut w =
        HandWorld::new(model, SimConfig::default(), GraspClosingConfig::default()).expect("world");
    w.reset(&InitialState::nominal()).expect("reset");
    w.push_object(Vector3::new(50.0, 0.0, 0.0)).expect("push");
    let report = w.step(0.5).expect("step");
    assert_ne!(
        report.status,
        WorldStatus::Ok,
        "a 50 N s shove must tip the screwdriver"
    );
    let again = w.step(0.5).expect("step after a flagged state");
    assert_ne!(again.status, WorldStatus::Ok);
    assert!(w.push_object(Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
}
