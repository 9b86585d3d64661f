//! Shared fixtures: the reference screwdriver as a composite, and a spatial three-finger
//! `ContactModel` over a 16-dim q laid out as the task's (3 fingers x 4 joints, then roll,
//! pitch, yaw, cap of the object about its tip at the origin).
#![allow(dead_code, clippy::expect_used, clippy::unwrap_used)]

use nalgebra::{
    DMatrix, DVector, Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use sdf_contact::{
    Composite, ContactEval, ContactModel, Cylinder, Primitive, Result, Sdf, SdfError,
};

/// The screwdriver of REFERENCE.md in its own frame (tip at the origin, axis z): shaft,
/// handle, cap and the nub bar along x at the bottom of the handle.
pub fn screwdriver() -> Composite {
    let along_x = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
    let at = |z: f64| Isometry3::translation(0.0, 0.0, z);
    Composite::from_parts(vec![
        (
            Primitive::from(Cylinder::new(0.05, 0.005).unwrap()),
            at(0.05),
        ),
        (Cylinder::new(0.05, 0.02).unwrap().into(), at(0.15)),
        (Cylinder::new(0.0005, 0.02).unwrap().into(), at(0.2005)),
        (
            Cylinder::new(0.05, 0.005).unwrap().into(),
            Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.10), along_x),
        ),
    ])
    .unwrap()
}

pub const TIP_RADIUS: f64 = 0.0137;
pub const LENGTHS: [f64; 3] = [0.054, 0.0384, 0.0443];
pub const NOMINAL_JOINTS: [f64; 4] = [0.0, 0.6, 0.8, 0.6];

/// A revolute joint's world axis and a point on it.
pub type JointAxis = (Vector3<f64>, Point3<f64>);

/// One finger: j0 about the base's z, j1-j3 about the current y, links along x.
#[derive(Debug, Clone)]
pub struct Finger {
    pub world_from_base: Isometry3<f64>,
}

impl Finger {
    /// Tip position and the joints' (world axis, world origin).
    pub fn forward(&self, q: &[f64]) -> (Point3<f64>, [JointAxis; 4]) {
        let mut frame =
            self.world_from_base * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[0]);
        let mut joints = [(Vector3::z(), Point3::origin()); 4];
        joints[0] = (
            self.world_from_base.rotation * Vector3::z(),
            frame * Point3::origin(),
        );
        for j in 1..4 {
            frame *= UnitQuaternion::from_axis_angle(&Vector3::y_axis(), q[j]);
            joints[j] = (frame.rotation * Vector3::y(), frame * Point3::origin());
            frame *= Translation3::new(LENGTHS[j - 1], 0.0, 0.0);
        }
        (frame * Point3::origin(), joints)
    }

    /// A finger whose tip sphere touches `contact` (object frame at zero pose), pushing along
    /// -normal, at the nominal joints.
    pub fn touching(contact: Point3<f64>, normal: Vector3<f64>) -> Self {
        let local = Finger {
            world_from_base: Isometry3::identity(),
        };
        let (tip, _) = local.forward(&NOMINAL_JOINTS);
        let bend: f64 = NOMINAL_JOINTS[1..].iter().sum();
        let last_link = Rotation3::from_axis_angle(&Vector3::y_axis(), bend) * Vector3::x();
        let rotation =
            UnitQuaternion::rotation_between(&last_link, &(-normal)).unwrap_or_else(|| {
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
            });
        let target = contact + normal * TIP_RADIUS;
        let translation = target - rotation * tip;
        Finger {
            world_from_base: Isometry3::from_parts(translation.into(), rotation),
        }
    }
}

/// Three fingers on the screwdriver: index on the cap, middle and thumb on opposite sides of
/// the handle. q = [index j0-3, middle j0-3, thumb j0-3, roll, pitch, yaw, cap].
#[derive(Debug, Clone)]
pub struct ThreeFingers {
    pub fingers: [Finger; 3],
    pub object: Composite,
    pub limits: Vec<(f64, f64)>,
}

pub const OBJECT_DOFS: [usize; 4] = [12, 13, 14, 15];

impl ThreeFingers {
    pub fn new() -> Self {
        let fingers = [
            Finger::touching(Point3::new(0.0, 0.0, 0.201), Vector3::z()),
            Finger::touching(Point3::new(0.02, 0.0, 0.15), Vector3::x()),
            Finger::touching(Point3::new(-0.02, 0.0, 0.14), -Vector3::x()),
        ];
        let mut limits = Vec::new();
        for _ in 0..3 {
            limits.extend([(-0.47, 0.47), (-0.2, 1.6), (-0.2, 1.7), (-0.2, 1.6)]);
        }
        limits.extend([
            (-1.57, 1.57),
            (-1.57, 1.57),
            (f64::NEG_INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::INFINITY),
        ]);
        Self {
            fingers,
            object: screwdriver(),
            limits,
        }
    }

    pub fn nominal_q() -> DVector<f64> {
        let mut q = DVector::zeros(16);
        for f in 0..3 {
            for j in 0..4 {
                q[4 * f + j] = NOMINAL_JOINTS[j];
            }
        }
        q
    }

    /// world_from_object = Rx(roll) Ry(pitch) Rz(yaw) about the tip, and the world axes of the
    /// three rotations.
    pub fn object_pose(q: &DVector<f64>) -> (UnitQuaternion<f64>, [Vector3<f64>; 3]) {
        let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), q[12]);
        let ry = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), q[13]);
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[14]);
        (
            rx * ry * rz,
            [Vector3::x(), rx * Vector3::y(), rx * ry * Vector3::z()],
        )
    }

    /// Random starts: joints within +-0.25 rad of nominal, roll and pitch within +-0.05, yaw
    /// anywhere, kept when every contact is between 1 cm inside and 2 cm outside the surface.
    pub fn random_starts(&self, count: usize, seed: u64) -> Vec<DVector<f64>> {
        let mut rng = ChaCha12Rng::seed_from_u64(seed);
        let mut out = Vec::new();
        while out.len() < count {
            let mut q = Self::nominal_q();
            for i in 0..12 {
                q[i] += rng.gen_range(-0.25..0.25);
            }
            q[12] = rng.gen_range(-0.05..0.05);
            q[13] = rng.gen_range(-0.05..0.05);
            q[14] = rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI);
            let eval = self.evaluate(&q).unwrap();
            if eval.distances.iter().all(|d| (-0.01..=0.02).contains(d)) {
                out.push(q);
            }
        }
        out
    }
}

impl ThreeFingers {
    /// Starts with every contact `offset` (m) off the surface: random starts put on the surface
    /// by `on_surface`, then each finger moved along a random joint direction (that increases
    /// its distance) until its distance is `offset` to 1e-6 m (bisection).
    pub fn starts_off_surface(
        &self,
        offset: f64,
        count: usize,
        seed: u64,
        on_surface: impl Fn(&DVector<f64>) -> DVector<f64>,
    ) -> Vec<DVector<f64>> {
        let mut rng = ChaCha12Rng::seed_from_u64(seed);
        let mut out = Vec::new();
        for start in self.random_starts(count, seed) {
            let mut q = on_surface(&start);
            for f in 0..3 {
                let grad = self.evaluate(&q).unwrap().jacobian;
                let mut v = DVector::zeros(16);
                for j in 0..4 {
                    v[4 * f + j] = rng.gen_range(-1.0..1.0);
                }
                let slope: f64 = (0..16).map(|i| grad[(f, i)] * v[i]).sum();
                v *= slope.signum() / v.norm();
                let d_at = |t: f64| self.evaluate(&(&q + &v * t)).unwrap().distances[f];
                let (mut lo, mut hi) = (0.0, 0.5);
                if d_at(hi) < offset {
                    continue;
                }
                while (d_at(0.5 * (lo + hi)) - offset).abs() > 1e-6 {
                    let mid = 0.5 * (lo + hi);
                    if d_at(mid) < offset {
                        lo = mid
                    } else {
                        hi = mid
                    }
                }
                q += &v * (0.5 * (lo + hi));
            }
            if self
                .evaluate(&q)
                .unwrap()
                .distances
                .iter()
                .all(|d| (d - offset).abs() < 1e-5)
            {
                out.push(q);
            }
        }
        out
    }
}

impl ContactModel for ThreeFingers {
    fn dim(&self) -> usize {
        16
    }
    fn n_contacts(&self) -> usize {
        3
    }
    fn object_dofs(&self) -> &[usize] {
        &OBJECT_DOFS
    }
    fn limits(&self) -> &[(f64, f64)] {
        &self.limits
    }
    fn evaluate(&self, q: &DVector<f64>) -> Result<ContactEval> {
        if q.len() != 16 {
            return Err(SdfError::WrongShape {
                what: "q",
                expected: (16, 1),
                got: (q.len(), 1),
            });
        }
        let (world_from_object, axes) = Self::object_pose(q);
        let mut distances = DVector::zeros(3);
        let mut jacobian = DMatrix::zeros(3, 16);
        for (f, finger) in self.fingers.iter().enumerate() {
            let (tip, joints) = finger.forward(&q.as_slice()[4 * f..4 * f + 4]);
            let local = world_from_object.inverse() * tip;
            let (d, g) = self.object.distance_and_gradient(&local);
            let n = world_from_object * g;
            distances[f] = d - TIP_RADIUS;
            for (j, (axis, origin)) in joints.iter().enumerate() {
                jacobian[(f, 4 * f + j)] = n.dot(&axis.cross(&(tip - origin)));
            }
            // Turning the object by w about the tip moves its surface by w x p.
            for (k, axis) in axes.iter().enumerate() {
                jacobian[(f, 12 + k)] = -n.dot(&axis.cross(&tip.coords));
            }
        }
        Ok(ContactEval {
            distances,
            jacobian,
        })
    }
}
