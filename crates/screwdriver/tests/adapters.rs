#![allow(clippy::expect_used, clippy::unwrap_used)]

use hand_sim::{HandScrewdriverModel, TaskLayout, TASK_DOF};
use nalgebra::{DVector, Isometry3, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use screwdriver::{
    model_cloud, nearest_branch, roll_pitch_yaw, rotation_from_rpy, screwdriver_composite,
    HandContactModel, TaskAssets,
};
use sdf_contact::{ContactModel, Sdf};

fn assets() -> TaskAssets {
    TaskAssets::load(&TaskAssets::default_dir()).unwrap()
}

#[test]
fn composite_matches_the_urdf_geometry() {
    let a = assets();
    let c = screwdriver_composite(&a.model.screwdriver).unwrap();
    // Handle surface (radius 0.02 from z 0.10 to 0.20), shaft (radius 0.005), cap top at
    // 0.201, nub end at x = 0.05, z = 0.10, and the tip.
    let cases = [
        (Point3::new(0.02, 0.0, 0.15), 0.0),
        (Point3::new(0.03, 0.0, 0.15), 0.01),
        (Point3::new(0.0, 0.0, 0.15), -0.02),
        (Point3::new(0.0, 0.005, 0.05), 0.0),
        (Point3::new(0.0, 0.0, 0.211), 0.01),
        (Point3::new(0.06, 0.0, 0.10), 0.01),
        (Point3::new(0.0, 0.0, -0.01), 0.01),
    ];
    for (p, d) in cases {
        assert!(
            (c.distance(&p) - d).abs() < 1e-9,
            "at {p}: {} vs {d}",
            c.distance(&p)
        );
    }
}

#[test]
fn model_cloud_lies_on_the_sdf_zero_set() {
    let a = assets();
    let cloud = model_cloud(&a.composite, 2000, 3).unwrap();
    assert_eq!(cloud.len(), 2000);
    let normals = cloud.normals.as_ref().unwrap();
    for (p, n) in cloud.points.iter().zip(normals) {
        let (d, g) = a.composite.distance_and_gradient(p);
        assert!(d.abs() < 1e-9, "{p}: {d}");
        assert!((n.norm() - 1.0).abs() < 1e-9);
        assert!(n.dot(&g) > 0.99, "normal {n} vs gradient {g} at {p}");
    }
}

fn random_q(rng: &mut ChaCha12Rng) -> [f64; TASK_DOF] {
    let mut q = HandScrewdriverModel::default_task_q();
    for v in q.iter_mut().take(12) {
        *v += rng.gen_range(-0.15..0.15);
    }
    q[TaskLayout::ROLL] = rng.gen_range(-0.1..0.1);
    q[TaskLayout::PITCH] = rng.gen_range(-0.1..0.1);
    q[TaskLayout::YAW] = rng.gen_range(-3.0..3.0);
    q[TaskLayout::CAP] = rng.gen_range(-3.0..3.0);
    q
}

#[test]
fn contact_model_jacobian_matches_finite_differences() {
    let a = assets();
    let cm = HandContactModel::new(&a.model, &a.composite);
    assert_eq!((cm.dim(), cm.n_contacts()), (16, 3));
    assert_eq!(cm.object_dofs(), &[12, 13, 14, 15]);
    let mut rng = ChaCha12Rng::seed_from_u64(11);
    let h = 1e-6;
    let mut checked = 0;
    for _ in 0..50 {
        let q = DVector::from_column_slice(&random_q(&mut rng));
        let eval = cm.evaluate(&q).unwrap();
        for i in 0..TASK_DOF {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            let (dp, dm) = (cm.evaluate(&qp).unwrap(), cm.evaluate(&qm).unwrap());
            for f in 0..3 {
                let fd = (dp.distances[f] - dm.distances[f]) / (2.0 * h);
                // Skip the SDF's creases (cap rim, nub ends), where the gradient jumps.
                if (fd - eval.jacobian[(f, i)]).abs() > 1e-5 {
                    let (dpp, dmm) = (
                        dp.distances[f] - eval.distances[f],
                        eval.distances[f] - dm.distances[f],
                    );
                    assert!(
                        (dpp - dmm).abs() > 1e-9,
                        "q {q}, f {f}, dof {i}: fd {fd} vs {}",
                        eval.jacobian[(f, i)]
                    );
                } else {
                    checked += 1;
                }
            }
        }
        // The cap does not move any contact.
        assert!(eval.jacobian.column(TaskLayout::CAP).norm() < 1e-12);
    }
    assert!(checked > 50 * 48 * 9 / 10, "{checked}");
}

#[test]
fn gaps_agree_with_evaluate_and_put_contact_points_on_the_surface() {
    let a = assets();
    let cm = HandContactModel::new(&a.model, &a.composite);
    let mut rng = ChaCha12Rng::seed_from_u64(5);
    for _ in 0..20 {
        let q = random_q(&mut rng);
        let gaps = cm.gaps(&q).unwrap();
        let eval = cm.evaluate(&DVector::from_column_slice(&q)).unwrap();
        let kin = a.model.kinematics(&q).unwrap();
        let object_from_world = a.model.world_from_object(&kin).inverse();
        for (gap, distance) in gaps.iter().zip(eval.distances.iter()) {
            assert!((gap.gap - distance).abs() < 1e-12);
            // The nearest sphere point is `gap` from the surface.
            let d = a
                .composite
                .distance(&(object_from_world * gap.contact_point));
            assert!(
                (d - gap.gap).abs() < 1e-6 || gap.gap < -0.005,
                "{d} vs {}",
                gap.gap
            );
        }
    }
}

#[test]
fn roll_pitch_yaw_round_trip_and_half_turn_unwrapping() {
    let mut rng = ChaCha12Rng::seed_from_u64(2);
    for _ in 0..100 {
        let (r, p, y) = (
            rng.gen_range(-0.5..0.5),
            rng.gen_range(-0.5..0.5),
            rng.gen_range(-3.1..3.1),
        );
        let pose = Isometry3::from_parts(Default::default(), rotation_from_rpy(r, p, y).into());
        let (r2, p2, y2) = roll_pitch_yaw(&pose);
        assert!((r - r2).abs() < 1e-9 && (p - p2).abs() < 1e-9 && (y - y2).abs() < 1e-9);
    }
    // The URDF's own convention: the model's object pose at (roll, pitch, yaw).
    let a = assets();
    let mut q = HandScrewdriverModel::default_task_q();
    q[TaskLayout::ROLL] = 0.03;
    q[TaskLayout::PITCH] = -0.04;
    q[TaskLayout::YAW] = 2.0;
    let pose = a.model.world_from_object(&a.model.kinematics(&q).unwrap());
    let (r, p, y) = roll_pitch_yaw(&pose);
    assert!((r - 0.03).abs() < 1e-9 && (p + 0.04).abs() < 1e-9 && (y - 2.0).abs() < 1e-9);
    let pi = std::f64::consts::PI;
    assert!((nearest_branch(0.1, 3.0, 2) - (0.1 + pi)).abs() < 1e-12);
    assert!((nearest_branch(0.1, -6.0, 2) - (0.1 - 2.0 * pi)).abs() < 1e-12);
    assert_eq!(nearest_branch(0.1, 0.2, 2), 0.1);
}

#[test]
fn one_sided_model_counts_penetrating_fingertips_as_in_contact() {
    let a = assets();
    let two = HandContactModel::new(&a.model, &a.composite);
    let one = HandContactModel::new(&a.model, &a.composite).one_sided();
    let mut rng = ChaCha12Rng::seed_from_u64(9);
    let (mut inside, mut outside) = (0, 0);
    for _ in 0..40 {
        let q = DVector::from_column_slice(&random_q(&mut rng));
        let (e2, e1) = (two.evaluate(&q).unwrap(), one.evaluate(&q).unwrap());
        for f in 0..3 {
            if e2.distances[f] <= 0.0 {
                inside += 1;
                assert_eq!(e1.distances[f], 0.0);
                assert_eq!(e1.jacobian.row(f).norm(), 0.0);
            } else {
                outside += 1;
                assert_eq!(e1.distances[f], e2.distances[f]);
                assert_eq!(e1.jacobian.row(f), e2.jacobian.row(f));
            }
        }
    }
    assert!(
        inside > 0 && outside > 0,
        "{inside} inside, {outside} outside"
    );
}

#[test]
fn grasp_contacts_from_the_report_agree_with_kinematics_and_the_sdf() {
    use hand_sim::{InitialState, Simulator};
    use screwdriver::{grasp_from_gaps, grasp_from_report};
    let a = assets();
    let mut world = a.world().unwrap();
    let q = world.reset(&InitialState::nominal()).unwrap().q;
    let mut report = world.contacts();
    let centre = Point3::new(0.0, 0.0, 1.355);
    let touching: Vec<usize> = (0..3).filter(|&f| report[f].in_contact).collect();
    assert!(touching.len() >= 2, "{report:?}");
    let from_report = grasp_from_report(&report, centre).unwrap();
    assert_eq!(from_report.contacts.len(), touching.len());
    assert_eq!(from_report.reference_point, centre);
    let gaps = HandContactModel::new(&a.model, &a.composite)
        .gaps(&q)
        .unwrap();
    let from_gaps = grasp_from_gaps(&gaps, 0.005, centre).unwrap();
    for (c, &f) in from_report.contacts.iter().zip(&touching) {
        // The report's normal is the screwdriver's outward one: the LP's points inward.
        assert_eq!(c.normal, -report[f].world_normal);
        let g = &gaps[f];
        let same = from_gaps
            .contacts
            .iter()
            .find(|k| (k.position - g.contact_point).norm() < 1e-12);
        let same = same.expect("a touching fingertip is within 5 mm by the SDF");
        let (apart, dot) = (
            (c.position - same.position).norm(),
            c.normal.normalize().dot(&same.normal),
        );
        println!("finger {f}: {apart:.4} m apart, normals dot {dot:.4}");
        if f == 0 {
            // The index rests on the cap's rim, where the engine's contact point and normal
            // and the SDF's nearest point part most (measured: 6.7 mm and 10 deg apart).
            assert!(dot > 0.96, "index normals {dot}");
        } else {
            // On the handle's side: measured 0.4 mm (middle) and 2.2 mm (thumb).
            assert!(apart < 0.003, "finger {f}: {apart} m apart");
            assert!(dot > 0.999, "finger {f}: normals {dot}");
        }
    }
    // No fingertip in contact: no grasp.
    for c in &mut report {
        c.in_contact = false;
    }
    assert!(grasp_from_report(&report, centre).is_none());
}

#[test]
fn canonical_state_takes_yaw_to_the_half_turn_branch_nearest_zero() {
    use screwdriver::{canonical_state, half_turn_shift};
    let pi = std::f64::consts::PI;
    for yaw in [-3.0, -1.6, -0.2, 0.0, 1.4, 2.0, 7.5] {
        let shift = half_turn_shift(yaw);
        assert!((yaw + shift).abs() <= pi / 2.0 + 1e-12, "{yaw}");
        assert!(((shift / pi).round() * pi - shift).abs() < 1e-12);
        let mut q = HandScrewdriverModel::default_task_q();
        q[TaskLayout::YAW] = yaw;
        q[TaskLayout::CAP] = 1.0;
        let c = canonical_state(&q, shift);
        assert_eq!(c[TaskLayout::YAW], yaw + shift);
        assert_eq!(c[TaskLayout::CAP], 0.0);
        assert_eq!(c[..TaskLayout::YAW], q[..TaskLayout::YAW]);
    }
}
