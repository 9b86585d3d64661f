//! The depth camera against analytic depths, known segmentation, and its own back-projection.
#![allow(clippy::expect_used, clippy::unwrap_used)] // tests fail by panicking

use hand_sim::{
    nearest_object_point, segment, CameraConfig, DepthCamera, GraspClosingConfig,
    HandScrewdriverModel, HandWorld, InitialState, RenderPrimitive, SimConfig, Simulator,
};
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::shape::SharedShape;

fn camera(eye: Point3<f64>, target: Point3<f64>, up: Vector3<f64>, size: usize) -> DepthCamera {
    DepthCamera::new(CameraConfig {
        width: size,
        height: size,
        fov_y_deg: 60.0,
        eye,
        target,
        up,
        depth_noise_std_m: 0.0,
        ..CameraConfig::default()
    })
    .expect("camera")
}

#[test]
fn depth_of_a_plane_is_its_distance_along_the_axis() {
    // Looking straight down from 0.5 m above a table top at z = 0.
    let mut cam = camera(
        Point3::new(0.0, 0.0, 0.5),
        Point3::origin(),
        Vector3::y(),
        64,
    );
    let table = RenderPrimitive {
        shape: SharedShape::cuboid(2.0, 2.0, 0.05),
        world_from_shape: Isometry3::translation(0.0, 0.0, -0.05),
        segment: segment::TABLE,
    };
    let (depth, ids) = cam.render(&[table]);
    for (i, d) in depth.depth_m.iter().enumerate() {
        assert!((d - 0.5).abs() < 1e-9, "pixel {i}: {d}");
    }
    assert!(ids.ids.iter().all(|&id| id == segment::TABLE));
}

#[test]
fn depth_of_the_upright_handle_matches_the_cylinder() {
    // Camera 0.3 m from the handle axis, level with the handle's middle.
    let eye = Point3::new(0.3, 0.0, 0.15);
    let mut cam = camera(eye, Point3::new(0.0, 0.0, 0.15), Vector3::z(), 65);
    let handle = RenderPrimitive {
        // parry cylinders run along y: turn it upright.
        shape: SharedShape::cylinder(0.05, 0.02),
        world_from_shape: Isometry3::new(
            Vector3::new(0.0, 0.0, 0.15),
            Vector3::x() * std::f64::consts::FRAC_PI_2,
        ),
        segment: segment::SCREWDRIVER,
    };
    let (depth, ids) = cam.render(&[handle]);
    let k = cam.intrinsics();
    let centre_row = 32;
    for u in 0..65 {
        // Ray through (u, centre row) in the horizontal plane: x_cam = (u - cx) / fx per unit depth.
        let s = (u as f64 - k.cx) / k.fx;
        // World ray: eye + t (-1, -s, 0) (camera x points to world -y here); hits x^2 + y^2 = r^2.
        let (a, b, c) = (1.0 + s * s, -2.0 * 0.3, 0.3 * 0.3 - 0.02 * 0.02);
        let disc = b * b - 4.0 * a * c;
        let expected = (disc >= 0.0).then(|| (-b - disc.sqrt()) / (2.0 * a));
        let got = depth.get(u, centre_row).expect("pixel");
        match expected {
            Some(z) => {
                assert!((got - z).abs() < 1e-9, "u {u}: depth {got}, expected {z}");
                assert_eq!(ids.get(u, centre_row), Some(segment::SCREWDRIVER));
            }
            None => {
                assert!(got.is_nan(), "u {u}: {got} where the ray misses");
                assert_eq!(ids.get(u, centre_row), Some(segment::BACKGROUND));
            }
        }
    }
}

#[test]
fn rendered_screwdriver_pixels_back_project_onto_its_surface() {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let mut world = HandWorld::new(
        model.clone(),
        SimConfig::default(),
        GraspClosingConfig::default(),
    )
    .expect("world");
    let state = world
        .reset(&InitialState::random(4, &GraspClosingConfig::default()))
        .expect("reset");
    let mut cam = DepthCamera::new(CameraConfig {
        depth_noise_std_m: 0.0,
        ..CameraConfig::default()
    })
    .expect("camera");
    let primitives = world.render_primitives();
    let (depth, ids) = cam.render(&primitives);
    let screwdriver: Vec<&RenderPrimitive> = primitives
        .iter()
        .filter(|p| p.segment == segment::SCREWDRIVER)
        .collect();
    let mut checked = 0;
    for v in 0..depth.height {
        for u in 0..depth.width {
            if ids.get(u, v) != Some(segment::SCREWDRIVER) {
                continue;
            }
            let z = depth.get(u, v).expect("pixel");
            let p_world =
                cam.world_from_camera() * cam.intrinsics().back_project(u as f64, v as f64, z);
            // The camera sees the engine's bodies; FK of the measured q places the surface.
            let (_, signed) = nearest_object_point(&model, &state.q, &p_world).expect("sdf");
            assert!(
                signed.abs() < 2e-3,
                "pixel ({u}, {v}) is {signed} m off the surface"
            );
            let exact = screwdriver
                .iter()
                .map(|p| {
                    p.shape
                        .distance_to_point(&p.world_from_shape, &p_world, false)
                })
                .fold(f64::INFINITY, f64::min);
            // parry casts rays on cylinders by support-map iteration (GJK), converged to a
            // few micrometres (measured 1.9e-6 m at worst).
            assert!(
                exact < 1e-5,
                "pixel ({u}, {v}) is {exact} m off the engine's surface"
            );
            checked += 1;
        }
    }
    assert!(checked > 500, "only {checked} screwdriver pixels");
}

#[test]
fn hand_pixels_carry_hand_link_ids() {
    let model =
        HandScrewdriverModel::load(HandScrewdriverModel::default_assets_dir()).expect("assets");
    let mut world =
        HandWorld::new(model, SimConfig::default(), GraspClosingConfig::default()).expect("world");
    world.reset(&InitialState::nominal()).expect("reset");
    let mut cam = DepthCamera::new(CameraConfig::default()).expect("camera");
    let (_, ids) = cam.render(&world.render_primitives());
    assert!(ids.ids.iter().any(|&id| segment::is_hand(id)));
    assert!(ids.ids.contains(&segment::TABLE));
    // The optical axis points at the handle top.
    assert_eq!(
        ids.get(256, 256).or(ids.get(255, 255)),
        Some(segment::SCREWDRIVER)
    );
}
