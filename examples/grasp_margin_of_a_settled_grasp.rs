//! Force-aware correction on a simulated grasp: settle a grasp in the physics world
//! (hand-sim), take its fingertip contacts and the table's support of the tip as a grasp
//! (grasp-lp), solve the grasp-margin LP for the forces that balance the screwdriver's
//! weight, and turn each force into a fingertip attractor x* = x + K_x^-1 lambda (the paper's
//! Eq. 22-23, ds-attractor).
//!
//! `cargo run --release --example grasp_margin_of_a_settled_grasp -- [SEED]` (default 0).

use dexterous::ds::{AttractorBuilder, ContactStiffness, ForceMap};
use dexterous::grasp::{EnvironmentContact, MarginConfig, MarginSolver};
use dexterous::sim::{InitialState, Simulator};
use dexterous::task::{grasp_from_report, GravityModel, TaskAssets};
use nalgebra::{Point3, Vector3, Vector6};

fn main() -> anyhow::Result<()> {
    let seed: u64 = std::env::args().nth(1).map_or(Ok(0), |s| s.parse())?;
    let assets = TaskAssets::load(&TaskAssets::default_dir())?;
    let mut world = assets.world()?;
    world.reset(&InitialState::random(seed, &assets.grasp))?;
    let report = world.contacts();
    let object = world.object_pose();
    // Torques about the screwdriver's centre of mass, where gravity acts.
    let gravity = GravityModel::default();
    let centre = object * gravity.com;
    let Some(mut grasp) = grasp_from_report(&report, centre) else {
        anyhow::bail!("seed {seed}: no fingertip touches the screwdriver after settling");
    };
    // The tip rests on the table and gravity pulls the screwdriver down.
    grasp.environment.push(EnvironmentContact {
        position: object * Point3::origin(),
        normal: Vector3::z(),
        mu: gravity.tip_mu,
        max_normal_force: None,
    });
    grasp.external_wrench = Some(Vector6::new(0.0, 0.0, -gravity.mass * 9.81, 0.0, 0.0, 0.0));
    let solution = MarginSolver::new(MarginConfig::default())?.solve(&grasp)?;
    println!(
        "{} fingertips in contact; LP status {}, margin eta {:.3} N, {:.0} us",
        grasp.contacts.len(),
        solution.status.as_str(),
        solution.eta,
        solution.solve_secs * 1e6
    );
    let builder = AttractorBuilder::new(ContactStiffness::default(), ForceMap::ContactFrame)?;
    let contacts: Vec<(Point3<f64>, Vector3<f64>)> = grasp
        .contacts
        .iter()
        .map(|c| (c.position, c.normal))
        .collect();
    let attractors = builder.attractors(&contacts, &solution.forces)?;
    for ((c, f), x) in grasp.contacts.iter().zip(&solution.forces).zip(&attractors) {
        println!(
            "contact at ({:.4}, {:.4}, {:.4}) m: force {:.2} N ({:.2} along the normal), attractor {:.2} mm away",
            c.position.x,
            c.position.y,
            c.position.z,
            f.norm(),
            f.dot(&c.normal),
            1e3 * (x - c.position).norm()
        );
    }
    Ok(())
}
