//! Analytic point Jacobians against central finite differences.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use hand_sim::{Finger, HandScrewdriverModel, TaskJacobian, TASK_DOF};
use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

fn random_q(m: &HandScrewdriverModel, rng: &mut ChaCha12Rng) -> [f64; TASK_DOF] {
    let mut q = [0.0; TASK_DOF];
    for (v, (lo, hi)) in q.iter_mut().zip(m.task_limits()) {
        let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
        *v = rng.gen_range(lo..hi);
    }
    q
}

fn finite_difference(
    f: impl Fn(&[f64; TASK_DOF]) -> Point3<f64>,
    q: &[f64; TASK_DOF],
) -> TaskJacobian {
    let h = 1e-6;
    let mut jac = TaskJacobian::zeros();
    for i in 0..TASK_DOF {
        let (mut plus, mut minus) = (*q, *q);
        plus[i] += h;
        minus[i] -= h;
        jac.set_column(i, &((f(&plus) - f(&minus)) / (2.0 * h)));
    }
    jac
}

#[test]
fn fingertip_jacobians_match_finite_differences() {
    let m = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let mut rng = ChaCha12Rng::seed_from_u64(7);
    for _ in 0..100 {
        let q = random_q(&m, &mut rng);
        let kin = m.kinematics(&q).expect("fk");
        let analytic = m.fingertip_jacobians(&kin).expect("jacobians");
        for finger in Finger::ALL {
            let tip = |q: &[f64; TASK_DOF]| {
                let kin = m.kinematics(q).expect("fk");
                m.fingertip_positions(&kin)[finger.index()]
            };
            let numeric = finite_difference(tip, &q);
            let err = (analytic[finger.index()] - numeric).amax();
            assert!(err < 1e-6, "{finger:?} at {q:?}: max error {err}");
        }
    }
}

#[test]
fn link_and_object_point_jacobians_match_finite_differences() {
    let m = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let mut rng = ChaCha12Rng::seed_from_u64(11);
    let link = m.hand.link_index("link_14.0").expect("link");
    let local = Point3::new(0.01, -0.005, 0.02);
    let object_local = Point3::new(0.02, 0.0, 0.17);
    for _ in 0..100 {
        let q = random_q(&m, &mut rng);
        let kin = m.kinematics(&q).expect("fk");
        let mut analytic = TaskJacobian::zeros();
        let world = kin.hand.world_from_link[link] * local;
        m.hand_point_jacobian_into(&kin, link, &world, &mut analytic)
            .expect("jacobian");
        let on_link =
            |q: &[f64; TASK_DOF]| m.kinematics(q).expect("fk").hand.world_from_link[link] * local;
        let err = (analytic - finite_difference(on_link, &q)).amax();
        assert!(err < 1e-6, "hand link point: max error {err}");

        let world = m.world_from_object(&kin) * object_local;
        let analytic = m.object_point_jacobian(&kin, &world).expect("jacobian");
        let on_object =
            |q: &[f64; TASK_DOF]| m.world_from_object(&m.kinematics(q).expect("fk")) * object_local;
        let err = (analytic - finite_difference(on_object, &q)).amax();
        assert!(err < 1e-6, "object point: max error {err}");
    }
}

#[test]
fn robot_point_jacobian_matches_task_columns() {
    let m = HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let q = HandScrewdriverModel::default_task_q();
    let kin = m.kinematics(&q).expect("fk");
    let link = m.fingertip_link(Finger::Thumb);
    let tip = m.fingertip_positions(&kin)[Finger::Thumb.index()];
    let full = m
        .hand
        .point_jacobian(&kin.hand, link, &tip)
        .expect("jacobian");
    let task = m.fingertip_jacobians(&kin).expect("jacobians")[Finger::Thumb.index()];
    for (t, &d) in m.hand_dofs_of_task().iter().enumerate() {
        assert_eq!(full.column(d), task.column(t));
    }
    assert!(task.columns(12, 4).iter().all(|&v| v == 0.0));
}
