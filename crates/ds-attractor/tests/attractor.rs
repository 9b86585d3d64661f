#![allow(clippy::expect_used, clippy::unwrap_used)]

use ds_attractor::{AttractorBuilder, ContactStiffness, DsError, ForceMap};
use nalgebra::{Point3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

fn builder() -> AttractorBuilder {
    AttractorBuilder::new(ContactStiffness::default(), ForceMap::ContactFrame).unwrap()
}

#[test]
fn displacement_has_units_of_metres_per_axis_stiffness() {
    let b = builder();
    let p = Point3::new(0.02, 0.0, 0.15);
    let n = Vector3::new(-1.0, 0.0, 0.0);
    // k_n * 1 mm along the normal moves the target 1 mm along it; k_t * 1 mm tangentially, 1 mm.
    let along = b.displacement(&p, &n, &(n * 0.6)).unwrap();
    assert!((along - n * 1e-3).norm() < 1e-15, "{along}");
    let t = Vector3::new(0.0, 1.0, 0.0);
    let across = b.displacement(&p, &n, &(t * 0.3)).unwrap();
    assert!((across - t * 1e-3).norm() < 1e-15, "{across}");
    // Doubling both stiffnesses halves the displacement: dx is in N / (N/m).
    let stiff = AttractorBuilder::new(
        ContactStiffness {
            tangential: 600.0,
            normal: 1200.0,
        },
        ForceMap::ContactFrame,
    )
    .unwrap();
    let f = Vector3::new(-2.0, 0.5, 0.3);
    assert!(
        (stiff.displacement(&p, &n, &f).unwrap() * 2.0 - b.displacement(&p, &n, &f).unwrap())
            .norm()
            < 1e-15
    );
}

#[test]
fn the_attractor_reproduces_the_force_through_the_contact_stiffness() {
    // K (x* - x) = lambda with K = R diag(k_t, k_t, k_n) R^T, for any normal and force; and a
    // rotated contact gives the rotated displacement.
    let b = builder();
    let mut rng = ChaCha12Rng::seed_from_u64(1);
    for _ in 0..200 {
        let n = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        if n.norm() < 0.1 {
            continue;
        }
        let f = Vector3::new(
            rng.gen_range(-5.0..5.0),
            rng.gen_range(-5.0..5.0),
            rng.gen_range(-5.0..5.0),
        );
        let p = Point3::new(rng.gen_range(-0.1..0.1), 0.0, 1.3);
        let target = b.attractors(&[(p, n)], &[f]).unwrap()[0];
        let u = n.normalize();
        let stiffness =
            (nalgebra::Matrix3::identity() - u * u.transpose()) * 300.0 + u * u.transpose() * 600.0;
        assert!((stiffness * (target - p) - f).norm() < 1e-12);
        let rot = UnitQuaternion::from_euler_angles(
            rng.gen_range(-3.0..3.0),
            rng.gen_range(-1.5..1.5),
            rng.gen_range(-3.0..3.0),
        );
        let turned = b.displacement(&(rot * p), &(rot * n), &(rot * f)).unwrap();
        assert!((turned - rot * b.displacement(&p, &n, &f).unwrap()).norm() < 1e-13);
    }
}

#[test]
fn the_paper_literal_map_mixes_a_torque_into_z() {
    let b = AttractorBuilder::new(
        ContactStiffness::default(),
        ForceMap::PaperPlanarGrasp {
            reference_point: Point3::origin(),
        },
    )
    .unwrap();
    let p = Point3::new(0.02, 0.0, 0.15);
    let dx = b
        .displacement(&p, &-Vector3::x(), &Vector3::new(-3.0, 1.5, 0.0))
        .unwrap();
    // (fx / k_t, fy / k_t, tau_z / k_n) with tau_z = r_x f_y - r_y f_x = 0.03 N m.
    assert!(
        (dx - Vector3::new(-0.01, 0.005, 0.03 / 600.0)).norm() < 1e-15,
        "{dx}"
    );
}

#[test]
fn bad_input_is_an_error() {
    assert!(matches!(
        AttractorBuilder::new(
            ContactStiffness {
                tangential: 0.0,
                normal: 600.0
            },
            ForceMap::ContactFrame
        ),
        Err(DsError::InvalidParameter {
            name: "tangential stiffness",
            ..
        })
    ));
    assert!(AttractorBuilder::new(
        ContactStiffness {
            tangential: 300.0,
            normal: -1.0
        },
        ForceMap::ContactFrame
    )
    .is_err());
    assert!(AttractorBuilder::new(
        ContactStiffness {
            tangential: 300.0,
            normal: f64::NAN
        },
        ForceMap::ContactFrame
    )
    .is_err());
    let b = builder();
    let p = Point3::origin();
    let err = b
        .attractors(
            &[(p, Vector3::x()), (p, Vector3::zeros())],
            &[Vector3::x(), Vector3::x()],
        )
        .unwrap_err();
    assert!(matches!(err, DsError::BadNormal { index: 1, .. }), "{err}");
    assert!(b
        .attractors(&[(p, Vector3::new(f64::NAN, 0.0, 0.0))], &[Vector3::x()])
        .is_err());
    assert!(matches!(
        b.attractors(&[(p, Vector3::x())], &[]),
        Err(DsError::WrongShape { .. })
    ));
    assert!(b
        .displacement(&p, &Vector3::x(), &Vector3::new(0.0, f64::INFINITY, 0.0))
        .is_err());
}

#[test]
fn pd_compliance_offsets_press_with_the_force_through_the_joint_stiffness() {
    use ds_attractor::{joint_torque, pd_compliance};
    use nalgebra::{DMatrix, DVector};
    // A planar two-link arm (links 0.1 m) at 0.3 and 0.9 rad, as a 3 x 3 Jacobian with a zero
    // z row and a zero third column.
    let (l1, l2, a, b) = (0.1, 0.1, 0.3_f64, 0.9_f64);
    let j = DMatrix::from_row_slice(
        3,
        3,
        &[
            -l1 * a.sin() - l2 * (a + b).sin(),
            -l2 * (a + b).sin(),
            0.0,
            l1 * a.cos() + l2 * (a + b).cos(),
            l2 * (a + b).cos(),
            0.0,
            0.0,
            0.0,
            0.0,
        ],
    );
    let k = 30.0;
    let c = pd_compliance(&j, k).unwrap();
    // A force F held by the joints' PD deflects the joints by K^-1 J^T F, which moves the
    // fingertip by J K^-1 J^T F: the compliance times the force.
    let f = Vector3::new(2.0, -3.0, 0.0);
    let tau = joint_torque(&j, &f).unwrap();
    let dq = tau / k;
    let dx = &j * DVector::from_column_slice(dq.as_slice());
    let cf = c * f;
    for i in 0..3 {
        assert!((dx[i] - cf[i]).abs() < 1e-15, "{dx} vs {cf}");
    }
    assert!((c - c.transpose()).norm() < 1e-15, "symmetric");
    assert!(pd_compliance(&DMatrix::zeros(2, 3), k).is_err(), "two rows");
    assert!(pd_compliance(&j, 0.0).is_err(), "zero stiffness");
    assert!(pd_compliance(&j, f64::NAN).is_err(), "NaN stiffness");
    let mut bad = j.clone();
    bad[(0, 0)] = f64::INFINITY;
    assert!(pd_compliance(&bad, k).is_err(), "infinite jacobian");
}
