//! The confusion table of a near-symmetric object: a cylinder handle with a shaft and a
//! 10 x 20 mm nub, registered without a prior at 24 yaws, seen by a depth camera with a
//! finger-like slab in front of it, with and without the free-space evidence. Rows: the pose
//! within 5 deg of the truth or not; columns: the status. An `Ok` more than 5 deg off is a
//! wrong Ok; the example lists them and exits 1 if there are any.
//!
//! `cargo run --release -p perception-icp --example near_symmetric_confusion`
#![allow(clippy::expect_used, clippy::unwrap_used)]

use nalgebra::{Isometry3, Point3, Vector3};
use perception_icp::{
    depth_to_cloud, AxisSweep, DepthImage, DepthMask, EstimateStatus, FreeSpaceScore, Intrinsics,
    PointCloud, PoseEstimator, RegistrationConfig, RegistrationPipeline, SegmentationImage,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, Normal};

/// Surface points every ~1 mm of a handle (radius 20 mm, z 0-100 mm, both caps), a shaft
/// (radius 5 mm, z -80-0 mm) and a nub
/// (a 10 x 20 x 10 mm box on its side at the top: x 20-30 mm, y -10-10 mm, z 85-95 mm),
/// object frame, with outward normals.
fn handle_with_nub(step: f64) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
    let (r, h) = (0.02, 0.1);
    let mut points = Vec::new();
    let mut normals = Vec::new();
    let around = (std::f64::consts::TAU * r / step).ceil() as usize;
    for i in 0..around {
        let phi = std::f64::consts::TAU * i as f64 / around as f64;
        let n = Vector3::new(phi.cos(), phi.sin(), 0.0);
        for k in 0..=(h / step) as usize {
            points.push(Point3::from(n * r + Vector3::z() * (k as f64 * step)));
            normals.push(n);
        }
    }
    let rings = (r / step) as usize;
    for ring in 0..=rings {
        let rr = ring as f64 * step;
        let count = ((std::f64::consts::TAU * rr / step).ceil() as usize).max(1);
        for i in 0..count {
            let phi = std::f64::consts::TAU * i as f64 / count as f64;
            for (z, nz) in [(0.0, -1.0), (h, 1.0)] {
                points.push(Point3::new(rr * phi.cos(), rr * phi.sin(), z));
                normals.push(Vector3::new(0.0, 0.0, nz));
            }
        }
    }
    // The shaft: radius 5 mm, 80 mm below the handle.
    let (rs, around) = (
        0.005,
        (std::f64::consts::TAU * 0.005 / step).ceil() as usize,
    );
    for i in 0..around {
        let phi = std::f64::consts::TAU * i as f64 / around as f64;
        let n = Vector3::new(phi.cos(), phi.sin(), 0.0);
        for k in 0..=(0.08 / step) as usize {
            points.push(Point3::from(n * rs - Vector3::z() * (k as f64 * step)));
            normals.push(n);
        }
    }
    let (lo, hi) = (
        Vector3::new(0.02, -0.01, 0.085),
        Vector3::new(0.03, 0.01, 0.095),
    );
    box_faces(lo, hi, step, &mut points, &mut normals);
    (points, normals)
}

/// Points every `step` on the faces of the box [lo, hi] with outward normals.
fn box_faces(
    lo: Vector3<f64>,
    hi: Vector3<f64>,
    step: f64,
    points: &mut Vec<Point3<f64>>,
    normals: &mut Vec<Vector3<f64>>,
) {
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        let (nu, nv) = (
            ((hi[u] - lo[u]) / step).ceil() as usize,
            ((hi[v] - lo[v]) / step).ceil() as usize,
        );
        for (side, value) in [(-1.0, lo[axis]), (1.0, hi[axis])] {
            for i in 0..=nu {
                for j in 0..=nv {
                    let mut p = Vector3::zeros();
                    p[axis] = value;
                    p[u] = lo[u] + (hi[u] - lo[u]) * i as f64 / nu as f64;
                    p[v] = lo[v] + (hi[v] - lo[v]) * j as f64 / nv as f64;
                    let mut n = Vector3::zeros();
                    n[axis] = side;
                    points.push(Point3::from(p));
                    normals.push(n);
                }
            }
        }
    }
}

/// A 320 x 320 depth camera (60 deg field of view, 1.4 mm pixels at the handle) 0.4 m from the handle, looking at it
/// from the side and above.
struct Camera {
    intrinsics: Intrinsics,
    world_from_camera: Isometry3<f64>,
    size: usize,
}

impl Camera {
    fn new() -> Self {
        let size = 320;
        let eye = Point3::new(0.35, 0.0, 0.25);
        let target = Point3::new(0.0, 0.0, 0.03);
        // Camera z forward, y down in the image.
        let view = Isometry3::look_at_rh(&eye, &target, &Vector3::z());
        let flip = Isometry3::rotation(Vector3::x() * std::f64::consts::PI);
        Self {
            intrinsics: Intrinsics::from_vertical_fov(size, size, 60f64.to_radians()).unwrap(),
            world_from_camera: view.inverse() * flip,
            size,
        }
    }

    /// Depth and segmentation (1 the object, 2 the occluder) by a z-buffer of dense surface
    /// points, with 1 mm of depth noise; background at 10 m.
    fn render(
        &self,
        bodies: &[(u32, &[Point3<f64>])],
        rng: &mut ChaCha12Rng,
    ) -> (DepthImage, SegmentationImage) {
        let n = self.size * self.size;
        let (mut depth, mut ids) = (vec![10.0; n], vec![0u32; n]);
        let camera_from_world = self.world_from_camera.inverse();
        for (id, points) in bodies {
            for p in *points {
                let c = camera_from_world * p;
                if c.z <= 0.0 {
                    continue;
                }
                let (u, v) = self.intrinsics.project(&c);
                let (u, v) = (u.round(), v.round());
                if u < 0.0 || v < 0.0 || u >= self.size as f64 || v >= self.size as f64 {
                    continue;
                }
                let i = v as usize * self.size + u as usize;
                if c.z < depth[i] {
                    depth[i] = c.z;
                    ids[i] = *id;
                }
            }
        }
        let noise = Normal::new(0.0, 0.001).unwrap();
        for d in depth.iter_mut().filter(|d| **d < 10.0) {
            *d += noise.sample(rng);
        }
        (
            DepthImage {
                width: self.size,
                height: self.size,
                depth,
            },
            SegmentationImage {
                width: self.size,
                height: self.size,
                ids,
            },
        )
    }
}

fn main() -> std::process::ExitCode {
    let (dense, _) = handle_with_nub(0.001);
    let (model_points, model_normals) = handle_with_nub(0.002);
    let model = PointCloud::with_normals(model_points, model_normals).unwrap();
    let sweep = AxisSweep {
        steps: 24,
        flip_shifts: [-0.1, 0.0, 0.1],
        ..AxisSweep::new(Point3::origin(), Vector3::z_axis())
    };
    let pipeline = RegistrationPipeline::new(&model, RegistrationConfig::tuned(sweep)).unwrap();
    let camera = Camera::new();
    // A finger: a 10 mm slab standing between the camera and the handle's upper side.
    let (mut slab, mut slab_normals) = (Vec::new(), Vec::new());
    box_faces(
        Vector3::new(0.045, -0.035, 0.07),
        Vector3::new(0.055, -0.003, 0.13),
        0.001,
        &mut slab,
        &mut slab_normals,
    );
    let mut rng = ChaCha12Rng::seed_from_u64(11);
    let mut table: std::collections::BTreeMap<(String, bool, String), usize> = Default::default();
    let mut wrong_ok = Vec::new();
    for k in 0..24 {
        let yaw = std::f64::consts::TAU * k as f64 / 24.0 + rng.gen_range(-0.05..0.05);
        let truth = Isometry3::rotation(Vector3::z() * yaw);
        let object: Vec<Point3<f64>> = dense.iter().map(|p| truth * p).collect();
        let (depth, seg) = camera.render(&[(1, &object), (2, &slab)], &mut rng);
        let mask = DepthMask {
            id: Some(1),
            max_depth: 5.0,
            ..DepthMask::default()
        };
        let scan = depth_to_cloud(
            &depth,
            Some(&seg),
            &camera.intrinsics,
            &camera.world_from_camera,
            &mask,
        )
        .unwrap();
        let free_space = FreeSpaceScore::new(
            &depth,
            camera.intrinsics,
            &camera.world_from_camera,
            &model,
            0.01,
            3.0,
        )
        .unwrap();
        for (with, estimate) in [
            ("scan only", pipeline.estimate(&scan, None).unwrap()),
            (
                "with free space",
                pipeline.estimate_with(&scan, None, &free_space).unwrap(),
            ),
        ] {
            let error = (estimate.world_from_object.inverse() * truth)
                .rotation
                .angle()
                .to_degrees();
            let close = error < 5.0;
            *table
                .entry((with.to_string(), close, estimate.status.to_string()))
                .or_default() += 1;
            if estimate.status == EstimateStatus::Ok && !close {
                wrong_ok.push(format!(
                    "yaw {:.0} deg, {with}: {error:.1} deg off",
                    yaw.to_degrees()
                ));
            }
        }
    }
    println!("| evidence | within 5 deg | status | estimates |");
    println!("| --- | --- | --- | --- |");
    for ((with, close, status), n) in &table {
        println!("| {with} | {close} | {status} | {n} |");
    }
    if wrong_ok.is_empty() {
        std::process::ExitCode::SUCCESS
    } else {
        println!("wrong Ok: {}", wrong_ok.join("; "));
        std::process::ExitCode::FAILURE
    }
}
