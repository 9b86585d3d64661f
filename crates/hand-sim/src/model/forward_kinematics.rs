//! Forward kinematics: the world pose of every link for a configuration q.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};

use super::robot_model::{Joint, JointKind, RobotModel};
use crate::error::{check_vector, Result};

/// World poses of all links of one robot at one configuration, indexed like
/// [`RobotModel::links`]. Made by [`RobotModel::forward_kinematics`].
#[derive(Debug, Clone)]
pub struct LinkPoses {
    /// `world_from_link[i]` maps points in link i's frame to the world frame.
    pub world_from_link: Vec<Isometry3<f64>>,
}

impl LinkPoses {
    /// World pose of link `link`.
    pub fn get(&self, link: usize) -> Option<&Isometry3<f64>> {
        self.world_from_link.get(link)
    }
}

impl Joint {
    /// Pose of the child link in the joint frame after moving by `position`.
    pub fn motion(&self, position: f64) -> Isometry3<f64> {
        match self.kind {
            JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                Translation3::identity(),
                UnitQuaternion::from_axis_angle(&self.axis, position),
            ),
            JointKind::Prismatic => Isometry3::from_parts(
                Translation3::from(self.axis.into_inner() * position),
                UnitQuaternion::identity(),
            ),
            JointKind::Fixed => Isometry3::identity(),
        }
    }
}

impl RobotModel {
    /// World pose of every link for configuration `q` (length [`RobotModel::dof`], finite),
    /// with the root link at `world_from_root`.
    pub fn forward_kinematics(
        &self,
        world_from_root: &Isometry3<f64>,
        q: &[f64],
    ) -> Result<LinkPoses> {
        check_vector("q", q, self.dof())?;
        let mut world_from_link = vec![Isometry3::identity(); self.links.len()];
        world_from_link[self.root_link] = *world_from_root;
        for &j in &self.joint_order {
            let joint = &self.joints[j];
            let position = joint.dof.map_or(0.0, |d| q[d]);
            world_from_link[joint.child_link] = world_from_link[joint.parent_link]
                * joint.parent_from_joint
                * joint.motion(position);
        }
        Ok(LinkPoses { world_from_link })
    }

    /// World position of a point given in link `link`'s frame.
    pub fn point_in_world(
        &self,
        poses: &LinkPoses,
        link: usize,
        point_in_link: &Point3<f64>,
    ) -> Option<Point3<f64>> {
        poses.get(link).map(|p| p * point_in_link)
    }
}
