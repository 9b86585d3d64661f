//! Analytic point Jacobians: how a point fixed on a link moves with q.

use nalgebra::{DMatrix, Point3, Vector3};

use super::forward_kinematics::LinkPoses;
use super::robot_model::{JointKind, RobotModel};
use crate::error::{HandSimError, Result};

impl RobotModel {
    /// The 3 x dof Jacobian d p / d q of the world point `world_point`, rigidly attached to link
    /// `link`, at the configuration whose link poses are `poses`.
    pub fn point_jacobian(
        &self,
        poses: &LinkPoses,
        link: usize,
        world_point: &Point3<f64>,
    ) -> Result<DMatrix<f64>> {
        let mut jacobian = DMatrix::zeros(3, self.dof());
        for (dof, column) in self.point_jacobian_columns(poses, link, world_point)? {
            jacobian.set_column(dof, &column);
        }
        Ok(jacobian)
    }

    /// The non-zero columns of the point Jacobian as `(dof, column)` pairs, nearest joint first.
    ///
    /// Column of a revolute joint with world axis a through world point o: a x (p - o); of a
    /// prismatic joint: a; joints not between the link and the root have zero columns and are
    /// not listed. Use this to fill a Jacobian of a larger system without allocating.
    pub fn point_jacobian_columns<'a>(
        &'a self,
        poses: &'a LinkPoses,
        link: usize,
        world_point: &'a Point3<f64>,
    ) -> Result<impl Iterator<Item = (usize, Vector3<f64>)> + 'a> {
        let chain = self
            .link_chains
            .get(link)
            .ok_or(HandSimError::UnknownName {
                kind: "link index",
                name: link.to_string(),
            })?;
        if poses.world_from_link.len() != self.links.len() {
            return Err(HandSimError::WrongLength {
                what: "link poses",
                expected: self.links.len(),
                got: poses.world_from_link.len(),
            });
        }
        Ok(chain.iter().filter_map(move |&j| {
            let joint = &self.joints[j];
            let dof = joint.dof?;
            // The child frame shares the joint's axis and (for rotation) a point on it.
            let world_from_child = &poses.world_from_link[joint.child_link];
            let axis = world_from_child.rotation * joint.axis.into_inner();
            let column = match joint.kind {
                JointKind::Prismatic => axis,
                _ => axis.cross(&(world_point - Point3::from(world_from_child.translation.vector))),
            };
            Some((dof, column))
        }))
    }
}
