//! The robot description: links, joints and collision primitives in a kinematic tree.

use nalgebra::{Isometry3, Matrix3, Point3, Unit, Vector3};

use crate::error::{HandSimError, Result};

/// How a joint moves its child link relative to its parent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation about `axis`, within limits.
    Revolute,
    /// Rotation about `axis`, unlimited.
    Continuous,
    /// Translation along `axis`, within limits.
    Prismatic,
    /// Rigid attachment; carries no degree of freedom.
    Fixed,
}

/// Position, effort and velocity limits of a joint (radians or metres; N m or N; per second).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lowest position (`-inf` for a continuous joint).
    pub lower: f64,
    /// Highest position (`+inf` for a continuous joint).
    pub upper: f64,
    /// Largest effort.
    pub effort: f64,
    /// Largest speed.
    pub velocity: f64,
}

/// One joint of the tree.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Name in the URDF.
    pub name: String,
    /// Kind of motion.
    pub kind: JointKind,
    /// Index of the parent link in [`RobotModel::links`].
    pub parent_link: usize,
    /// Index of the child link in [`RobotModel::links`].
    pub child_link: usize,
    /// Pose of the joint frame in the parent link frame (the URDF `<origin>`).
    pub parent_from_joint: Isometry3<f64>,
    /// Motion axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Limits (continuous joints have infinite position limits).
    pub limits: JointLimits,
    /// Viscous damping from `<dynamics>` (N m s / rad), 0 when absent.
    pub damping: f64,
    /// Index of this joint's coordinate in q, `None` for a fixed joint.
    pub dof: Option<usize>,
}

/// Mass properties of a link, in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub center_of_mass: Point3<f64>,
    /// Inertia tensor about the centre of mass, in the link frame's axes (kg m^2).
    pub inertia: Matrix3<f64>,
}

/// A collision primitive. Cylinders and capsules run along the z axis of their frame, as in URDF.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Geometry {
    /// A box of the given half extents (m).
    Cuboid {
        /// Half the box's size along x, y, z.
        half_extents: Vector3<f64>,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along z, centred on its frame.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// A capsule along z whose cylindrical part has `length`.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
}

/// A named collision primitive attached to a link.
#[derive(Debug, Clone)]
pub struct Collision {
    /// Name in the URDF (or `link_name/index` when unnamed).
    pub name: String,
    /// Pose of the primitive in its link frame.
    pub link_from_shape: Isometry3<f64>,
    /// The primitive.
    pub geometry: Geometry,
}

/// One link of the tree.
#[derive(Debug, Clone)]
pub struct Link {
    /// Name in the URDF.
    pub name: String,
    /// The joint whose child this link is; `None` for the root.
    pub parent_joint: Option<usize>,
    /// Mass properties, if the URDF gives any.
    pub inertial: Option<Inertial>,
    /// Collision primitives.
    pub collisions: Vec<Collision>,
}

/// A kinematic tree read from a URDF.
///
/// Coordinates: q holds one value per non-fixed joint, in the order the joints appear in the
/// URDF file ([`RobotModel::dof_names`] lists it). Link poses are given relative to the
/// root link's frame, placed in the world by a `world_from_root` the caller passes.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// Robot name from the URDF.
    pub name: String,
    /// All links, in file order.
    pub links: Vec<Link>,
    /// All joints, in file order.
    pub joints: Vec<Joint>,
    /// Index of the root link (the one link that is no joint's child).
    pub root_link: usize,
    /// Joints ordered so that every joint comes after the joint of its parent link.
    pub(crate) joint_order: Vec<usize>,
    /// For each dof, the joint that carries it.
    pub(crate) dof_joints: Vec<usize>,
    /// For each link, the dof joints between it and the root (nearest first).
    pub(crate) link_chains: Vec<Vec<usize>>,
}

impl RobotModel {
    /// The link whose body carries `link`: up from `link` through fixed joints to the first
    /// link that a movable joint moves (or the root). A fingertip's contact frame gives its
    /// distal link.
    pub fn moving_link_of(&self, mut link: usize) -> usize {
        while let Some(j) = self.links[link].parent_joint {
            if self.joints[j].kind != JointKind::Fixed {
                break;
            }
            link = self.joints[j].parent_link;
        }
        link
    }

    /// Number of coordinates in q.
    pub fn dof(&self) -> usize {
        self.dof_joints.len()
    }

    /// Names of the joints that carry q's coordinates, in q's order.
    pub fn dof_names(&self) -> Vec<&str> {
        self.dof_joints
            .iter()
            .map(|&j| self.joints[j].name.as_str())
            .collect()
    }

    /// The joint that carries coordinate `dof`.
    pub fn dof_joint(&self, dof: usize) -> Option<&Joint> {
        self.dof_joints.get(dof).map(|&j| &self.joints[j])
    }

    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Result<usize> {
        self.links
            .iter()
            .position(|l| l.name == name)
            .ok_or_else(|| HandSimError::UnknownName {
                kind: "link",
                name: name.to_owned(),
            })
    }

    /// Coordinate index in q of the joint called `name`.
    pub fn dof_index(&self, name: &str) -> Result<usize> {
        self.joints
            .iter()
            .find(|j| j.name == name)
            .and_then(|j| j.dof)
            .ok_or_else(|| HandSimError::UnknownName {
                kind: "movable joint",
                name: name.to_owned(),
            })
    }

    /// Lower and upper position limits of every coordinate, in q's order.
    pub fn position_limits(&self) -> Vec<(f64, f64)> {
        self.dof_joints
            .iter()
            .map(|&j| (self.joints[j].limits.lower, self.joints[j].limits.upper))
            .collect()
    }

    /// Clamps q into the position limits in place; returns the indices that were clamped.
    pub fn clamp_to_limits(&self, q: &mut [f64]) -> Result<Vec<usize>> {
        crate::error::check_vector("q", q, self.dof())?;
        Ok(clamp_into_limits(q, &self.position_limits()))
    }
}

/// Clamps each `values[i]` into `limits[i]` (pairs beyond `values` are ignored); returns the
/// indices that changed.
pub(crate) fn clamp_into_limits(values: &mut [f64], limits: &[(f64, f64)]) -> Vec<usize> {
    let mut clamped = Vec::new();
    for (i, (v, &(lo, hi))) in values.iter_mut().zip(limits).enumerate() {
        let c = v.clamp(lo, hi);
        if c != *v {
            *v = c;
            clamped.push(i);
        }
    }
    clamped
}
