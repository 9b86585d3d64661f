//! The reference screwdriver as analytic surfaces, its model cloud, and simulated partial,
//! noisy scans from a camera about 0.5 m away.
#![allow(dead_code, clippy::expect_used, clippy::unwrap_used)]

use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use perception_icp::PointCloud;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, Normal};

/// A solid cylinder: centre, unit axis, radius, half length.
#[derive(Clone, Copy)]
pub struct Cyl {
    pub centre: Point3<f64>,
    pub axis: Vector3<f64>,
    pub radius: f64,
    pub half: f64,
}

impl Cyl {
    fn area(&self) -> f64 {
        std::f64::consts::TAU * self.radius * 2.0 * self.half
            + 2.0 * std::f64::consts::PI * self.radius.powi(2)
    }
    fn frame(&self) -> Rotation3<f64> {
        Rotation3::rotation_between(&Vector3::z(), &self.axis)
            .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI))
    }
    fn sample(&self, rng: &mut ChaCha12Rng) -> (Point3<f64>, Vector3<f64>) {
        let side = std::f64::consts::TAU * self.radius * 2.0 * self.half;
        let phi: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
        let (local, n) = if rng.gen_range(0.0..self.area()) < side {
            let z = rng.gen_range(-self.half..self.half);
            (
                Vector3::new(self.radius * phi.cos(), self.radius * phi.sin(), z),
                Vector3::new(phi.cos(), phi.sin(), 0.0),
            )
        } else {
            let r = self.radius * rng.gen_range(0.0f64..1.0).sqrt();
            let s = if rng.gen_bool(0.5) { 1.0 } else { -1.0 };
            (
                Vector3::new(r * phi.cos(), r * phi.sin(), s * self.half),
                Vector3::new(0.0, 0.0, s),
            )
        };
        let f = self.frame();
        (self.centre + f * local, f * n)
    }
    fn inside(&self, p: &Point3<f64>) -> bool {
        let d = p - self.centre;
        let z = d.dot(&self.axis);
        let radial = (d - self.axis * z).norm();
        z.abs() < self.half - 1e-9 && radial < self.radius - 1e-9
    }
}

/// Shaft, handle, cap and the two-sided nub along x at the bottom of the handle.
pub fn screwdriver_parts() -> Vec<Cyl> {
    vec![
        Cyl {
            centre: Point3::new(0.0, 0.0, 0.05),
            axis: Vector3::z(),
            radius: 0.005,
            half: 0.05,
        },
        Cyl {
            centre: Point3::new(0.0, 0.0, 0.15),
            axis: Vector3::z(),
            radius: 0.02,
            half: 0.05,
        },
        Cyl {
            centre: Point3::new(0.0, 0.0, 0.2005),
            axis: Vector3::z(),
            radius: 0.02,
            half: 0.0005,
        },
        Cyl {
            centre: Point3::new(0.0, 0.0, 0.10),
            axis: Vector3::x(),
            radius: 0.005,
            half: 0.05,
        },
    ]
}

/// `count` points uniform on the union's outer surface with outward normals (object frame).
pub fn surface(count: usize, seed: u64) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
    let parts = screwdriver_parts();
    let total: f64 = parts.iter().map(|c| c.area()).sum();
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    let (mut pts, mut ns) = (Vec::new(), Vec::new());
    while pts.len() < count {
        let mut u = rng.gen_range(0.0..total);
        let mut k = 0;
        while u > parts[k].area() && k + 1 < parts.len() {
            u -= parts[k].area();
            k += 1;
        }
        let (p, n) = parts[k].sample(&mut rng);
        // Drop points inside another part, or on a face glued to one (cap on handle).
        let probe = p + n * 1e-6;
        if parts
            .iter()
            .enumerate()
            .any(|(j, c)| j != k && (c.inside(&p) || c.inside(&probe)))
        {
            continue;
        }
        pts.push(p);
        ns.push(n);
    }
    (pts, ns)
}

/// The model cloud: 3000 surface points with normals.
pub fn model() -> PointCloud {
    let (p, n) = surface(3000, 1);
    PointCloud::with_normals(p, n).unwrap()
}

/// A random pose: uniform rotation, translation near the reference's tip (0, 0, 1.205).
pub fn random_pose(rng: &mut ChaCha12Rng) -> Isometry3<f64> {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
        rng.gen_range(-1.0..1.0),
    ));
    let t = Translation3::new(
        rng.gen_range(-0.05..0.05),
        rng.gen_range(-0.05..0.05),
        1.205 + rng.gen_range(-0.05..0.05),
    );
    Isometry3::from_parts(t, q)
}

/// A partial scan of the object at `world_from_object` seen from `camera` (world): visible
/// surface points (facing the camera, not occluded in a 1 mrad z-buffer), with Gaussian noise.
pub fn scan(
    world_from_object: &Isometry3<f64>,
    camera: Point3<f64>,
    sigma: f64,
    seed: u64,
) -> PointCloud {
    let (pts, ns) = surface(60_000, seed);
    let mut rng = ChaCha12Rng::seed_from_u64(seed ^ 0xABCD);
    let noise = Normal::new(0.0, sigma).unwrap();
    let centre = world_from_object * Point3::new(0.0, 0.0, 0.12);
    let forward = (centre - camera).normalize();
    let right = forward
        .cross(&Vector3::z())
        .try_normalize(1e-9)
        .unwrap_or_else(Vector3::x);
    let down = forward.cross(&right);
    let pixel = 0.0015; // rad per pixel: about 0.75 mm at 0.5 m
    let key = |p: &Point3<f64>| {
        let d = p - camera;
        let z = d.dot(&forward);
        (
            ((d.dot(&right) / z) / pixel).floor() as i64,
            ((d.dot(&down) / z) / pixel).floor() as i64,
            z,
        )
    };
    let world: Vec<(Point3<f64>, Vector3<f64>)> = pts
        .iter()
        .zip(&ns)
        .map(|(p, n)| (world_from_object * p, world_from_object.rotation * n))
        .filter(|(p, n)| n.dot(&(camera - p)) > 0.0)
        .collect();
    let mut zbuf = std::collections::HashMap::new();
    for (p, _) in &world {
        let (u, v, z) = key(p);
        let e = zbuf.entry((u, v)).or_insert(f64::INFINITY);
        *e = e.min(z);
    }
    let visible: Vec<Point3<f64>> = world
        .iter()
        .filter(|(p, _)| {
            let (u, v, z) = key(p);
            z <= zbuf[&(u, v)] + 0.002
        })
        .map(|(p, _)| {
            p + Vector3::new(
                noise.sample(&mut rng),
                noise.sample(&mut rng),
                noise.sample(&mut rng),
            )
        })
        .collect();
    let mut cloud = PointCloud::new(visible).unwrap();
    cloud.sensor_origin = Some(camera);
    cloud
}

/// The reference camera position relative to the object: 0.5 m away, from the side and above.
pub fn camera_for(world_from_object: &Isometry3<f64>, rng: &mut ChaCha12Rng) -> Point3<f64> {
    let centre = world_from_object * Point3::new(0.0, 0.0, 0.12);
    let az: f64 = rng.gen_range(0.0..std::f64::consts::TAU);
    let el: f64 = rng.gen_range(0.1..0.5);
    centre + Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin()) * 0.5
}

/// Errors of an estimate against the truth: (axis angle error, rotation about the axis modulo
/// the half-turn symmetry, full rotation error modulo the symmetry, translation error), in
/// degrees and metres.
pub fn errors(truth: &Isometry3<f64>, estimate: &Isometry3<f64>) -> (f64, f64, f64, f64) {
    let z_true = truth.rotation * Vector3::z();
    let z_est = estimate.rotation * Vector3::z();
    let axis = z_true.dot(&z_est).clamp(-1.0, 1.0).acos().to_degrees();
    let rel = truth.rotation.inverse() * estimate.rotation;
    let x = rel * Vector3::x();
    let mut about = x.y.atan2(x.x);
    let half = std::f64::consts::PI;
    let flip = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), half);
    while about > half / 2.0 {
        about -= half;
    }
    while about < -half / 2.0 {
        about += half;
    }
    let full = rel
        .angle()
        .min(
            (truth.rotation * flip)
                .inverse()
                .rotation_to(&estimate.rotation)
                .angle(),
        )
        .to_degrees();
    let full = full.min((rel * flip).angle().to_degrees());
    // Translation of a point on the axis mid-object (the tip frame origin is off-centre).
    let mid = Point3::new(0.0, 0.0, 0.12);
    let trans = (truth * mid - estimate * mid).norm();
    (axis, about.abs().to_degrees(), full, trans)
}
