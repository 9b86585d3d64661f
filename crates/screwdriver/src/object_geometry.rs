//! The screwdriver's one geometric description, read from its URDF: the SDF composite used by
//! the projection and the LP normals, and the model cloud of perception sampled from it.

use hand_sim::{Geometry, RobotModel};
use nalgebra::{Isometry3, Point3, Unit, Vector3};
use perception_icp::{AxisSweep, PointCloud};
use sdf_contact::{sample_surface, Capsule, Composite, Cuboid, Cylinder, Primitive, Sphere};

use crate::error::{Result, TaskError};

/// The link that carries the shaft, handle and nub.
pub const BODY_LINK: &str = "screwdriver_body";
/// The free-spinning cap's link (axisymmetric, so its SDF does not depend on its angle).
pub const CAP_LINK: &str = "cap_link";

/// The screwdriver as SDF primitives in the object frame (origin at the tip, z along the axis):
/// every collision primitive of the body link, and the cap's at the cap joint's rest pose.
/// `Err` if a link is missing or a primitive is degenerate.
pub fn screwdriver_composite(screwdriver: &RobotModel) -> Result<Composite> {
    let body = screwdriver.link_index(BODY_LINK)?;
    let cap = screwdriver.link_index(CAP_LINK)?;
    let cap_joint = screwdriver
        .joints
        .iter()
        .find(|j| j.child_link == cap && j.parent_link == body)
        .ok_or(TaskError::Invalid {
            name: "screwdriver URDF",
            reason: format!("no joint from {BODY_LINK} to {CAP_LINK}"),
        })?;
    let mut parts = Vec::new();
    for (link, body_from_link) in [
        (body, Isometry3::identity()),
        (cap, cap_joint.parent_from_joint),
    ] {
        for c in &screwdriver.links[link].collisions {
            parts.push((primitive(&c.geometry)?, body_from_link * c.link_from_shape));
        }
    }
    Ok(Composite::from_parts(parts)?)
}

/// URDF primitive to SDF primitive (both run cylinders and capsules along their z).
fn primitive(g: &Geometry) -> Result<Primitive> {
    Ok(match *g {
        Geometry::Cuboid { half_extents } => Cuboid::new(half_extents)?.into(),
        Geometry::Sphere { radius } => Sphere::new(radius)?.into(),
        Geometry::Cylinder { radius, length } => Cylinder::new(0.5 * length, radius)?.into(),
        Geometry::Capsule { radius, length } => Capsule::new(0.5 * length, radius)?.into(),
        ref other => {
            return Err(TaskError::Invalid {
                name: "screwdriver collision geometry",
                reason: format!("{other:?} has no SDF primitive"),
            })
        }
    })
}

/// Points per model cloud (the reference code uses about 300: 100 each on shaft, handle, nub;
/// a denser uniform cloud is downsampled to the 5 mm voxel by the pipeline anyway).
pub const MODEL_CLOUD_POINTS: usize = 3000;

/// The model cloud of perception: `count` points uniform by area on the composite's outer
/// surface with outward normals (object frame), seeded.
pub fn model_cloud(composite: &Composite, count: usize, seed: u64) -> Result<PointCloud> {
    let samples = sample_surface(composite, count, seed)?;
    let (points, normals) = samples.iter().map(|s| (s.point, s.normal)).unzip();
    Ok(PointCloud::with_normals(points, normals)?)
}

/// The symmetry sweep about the screwdriver's axis (object z through the tip), without the
/// upside-down hypotheses: the screwdriver stands on its tip, so a flipped pose is physically
/// impossible (with them, 6 of 120 first frames of the campaign came out upside down). The
/// nub bar runs through the axis, so a half turn leaves the screwdriver as it was
/// (symmetry order 2).
pub fn axis_sweep() -> AxisSweep {
    AxisSweep {
        flips: false,
        symmetry_order: 2,
        ..AxisSweep::new(Point3::origin(), Unit::new_unchecked(Vector3::z()))
    }
}
