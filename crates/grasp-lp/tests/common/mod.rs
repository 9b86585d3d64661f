//! Grasp fixtures and an independent check of the LP's constraints.
#![allow(dead_code, clippy::expect_used, clippy::unwrap_used)]

use grasp_lp::{
    contact_frame, grasp_matrix, ConeModel, Contact, Formulation, Grasp, GraspSolution,
    MarginConfig,
};
use nalgebra::{DVector, Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

/// Contacts at the given angles (rad) around a z-axis cylinder of radius r, pushing inwards.
pub fn around_cylinder(angles: &[f64], r: f64) -> Vec<Contact> {
    angles
        .iter()
        .map(|a| {
            let out = Vector3::new(a.cos(), a.sin(), 0.0);
            Contact {
                position: Point3::from(out * r),
                normal: -out,
            }
        })
        .collect()
}

/// Random grasps: 3 contacts around a 2 cm handle at random heights and angles, normals tilted
/// from inwards by up to ~0.3 rad, reference point near the axis.
pub fn random_grasps(count: usize, seed: u64) -> Vec<Grasp> {
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let contacts = (0..3)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / 3.0 + rng.gen_range(-0.8..0.8);
                    let radial = Vector3::new(a.cos(), a.sin(), 0.0);
                    let tilt = Vector3::new(
                        rng.gen_range(-0.3..0.3),
                        rng.gen_range(-0.3..0.3),
                        rng.gen_range(-0.3..0.3),
                    );
                    Contact {
                        position: Point3::from(
                            radial * 0.02 + Vector3::new(0.0, 0.0, rng.gen_range(0.1..0.2)),
                        ),
                        normal: (-radial + tilt).normalize(),
                    }
                })
                .collect();
            Grasp::new(
                contacts,
                Point3::new(
                    rng.gen_range(-0.003..0.003),
                    rng.gen_range(-0.003..0.003),
                    0.15,
                ),
            )
        })
        .collect()
}

/// The largest violation of G lambda = 0, F lambda >= eta 1, 0 <= n . lambda <= n_f and eta >= 0,
/// with F built here from the documented rows (not from the crate's problem builder).
pub fn worst_violation(grasp: &Grasp, config: &MarginConfig, s: &GraspSolution) -> f64 {
    let positions: Vec<_> = grasp.contacts.iter().map(|c| c.position).collect();
    let g = grasp_matrix(&positions, &grasp.reference_point, config.wrench_space);
    let lambda = DVector::from_iterator(
        3 * positions.len(),
        s.forces.iter().flat_map(|f| [f.x, f.y, f.z]),
    );
    let mut worst = (g * lambda).amax();
    let (a, b) = match config.cone {
        ConeModel::Standard => (config.mu, 1.0),
        ConeModel::Paper => (1.0, config.mu),
        other => panic!("the residual check has no reference for the cone model {other:?}"),
    };
    for (c, f) in grasp.contacts.iter().zip(&s.forces) {
        let local = contact_frame(&c.normal).transpose() * f; // (t1, t2, n) components
        let fn_ = local.z;
        worst = worst
            .max(s.eta - fn_)
            .max(-fn_)
            .max(fn_ - config.max_normal_force);
        match config.formulation {
            Formulation::Lp => {
                for j in 1..=config.facets {
                    let t = std::f64::consts::TAU * j as f64 / config.facets as f64;
                    let row = Vector3::new(-b * t.cos(), -b * t.sin(), a);
                    worst = worst.max(s.eta - row.dot(&local));
                }
            }
            Formulation::Socp => {
                let tangential = (local.x * local.x + local.y * local.y).sqrt();
                worst = worst.max(b * tangential - (a * fn_ - s.eta));
            }
            other => panic!("the residual check has no reference for {other:?}"),
        }
    }
    worst.max(-s.eta)
}
