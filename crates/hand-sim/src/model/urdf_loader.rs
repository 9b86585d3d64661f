//! Reading a [`RobotModel`] from URDF through urdf-rs, with the tree checked.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3,
};

use super::robot_model::{
    Collision, Geometry, Inertial, Joint, JointKind, JointLimits, Link, RobotModel,
};
use super::urdf_numbers::check_urdf_numbers;
use crate::error::{HandSimError, Result};

impl RobotModel {
    /// Reads a URDF file. Errors name the file and, for a bad tree, the element.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| HandSimError::Urdf {
            source_name: path.display().to_string(),
            message: format!("cannot read: {e}"),
        })?;
        Self::from_urdf_str(&path.display().to_string(), &text)
    }

    /// Parses URDF text; `source_name` appears in every error. Every number must be finite
    /// (masses, damping, efforts and velocities also >= 0), every vector three numbers, every
    /// revolute or prismatic joint must have a `<limit>`, and names must be unique.
    pub fn from_urdf_str(source_name: &str, text: &str) -> Result<Self> {
        check_urdf_numbers(source_name, text)?;
        let robot = urdf_rs::read_from_string(text).map_err(|e| HandSimError::Urdf {
            source_name: source_name.to_owned(),
            message: format!("malformed: {e}"),
        })?;
        Builder { source_name }.build(&robot)
    }
}

struct Builder<'a> {
    source_name: &'a str,
}

impl Builder<'_> {
    fn error(&self, element: String, message: impl Into<String>) -> HandSimError {
        HandSimError::UrdfElement {
            source_name: self.source_name.to_owned(),
            element,
            message: message.into(),
        }
    }

    fn build(&self, robot: &urdf_rs::Robot) -> Result<RobotModel> {
        if robot.links.is_empty() {
            return Err(self.error(format!("robot \"{}\"", robot.name), "has no links"));
        }
        let mut links = robot
            .links
            .iter()
            .map(|l| self.link(l))
            .collect::<Result<Vec<_>>>()?;
        let mut by_name = HashMap::new();
        for (i, l) in links.iter().enumerate() {
            if by_name.insert(l.name.clone(), i).is_some() {
                return Err(self.error(format!("link \"{}\"", l.name), "is defined twice"));
            }
        }
        let mut joint_names = std::collections::HashSet::new();
        if let Some(j) = robot.joints.iter().find(|j| !joint_names.insert(&j.name)) {
            return Err(self.error(format!("joint \"{}\"", j.name), "is defined twice"));
        }
        let mut joints = Vec::with_capacity(robot.joints.len());
        for (i, j) in robot.joints.iter().enumerate() {
            let joint = self.joint(j, &by_name)?;
            let child = &mut links[joint.child_link];
            if child.parent_joint.is_some() {
                return Err(self.error(
                    format!("joint \"{}\"", j.name),
                    format!("link \"{}\" already has a parent joint", child.name),
                ));
            }
            child.parent_joint = Some(i);
            joints.push(joint);
        }
        let root_link = self.root(&links)?;
        let joint_order = self.topological_order(&links, &joints, root_link)?;
        let mut dof_joints = Vec::new();
        for (i, j) in joints.iter_mut().enumerate() {
            if j.kind != JointKind::Fixed {
                j.dof = Some(dof_joints.len());
                dof_joints.push(i);
            }
        }
        let link_chains = link_chains(&links, &joints);
        Ok(RobotModel {
            name: robot.name.clone(),
            links,
            joints,
            root_link,
            joint_order,
            dof_joints,
            link_chains,
        })
    }

    fn root(&self, links: &[Link]) -> Result<usize> {
        let roots: Vec<usize> = (0..links.len())
            .filter(|&i| links[i].parent_joint.is_none())
            .collect();
        match roots.as_slice() {
            [root] => Ok(*root),
            [] => Err(self.error(
                "kinematic tree".into(),
                "every link is some joint's child: the joints form a cycle",
            )),
            many => Err(self.error(
                "kinematic tree".into(),
                format!(
                    "{} root links ({}), expected one",
                    many.len(),
                    many.iter()
                        .map(|&i| links[i].name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }

    /// Breadth-first from the root; a link never reached sits on a cycle.
    fn topological_order(
        &self,
        links: &[Link],
        joints: &[Joint],
        root: usize,
    ) -> Result<Vec<usize>> {
        let mut order = Vec::with_capacity(joints.len());
        let mut frontier = vec![root];
        let mut reached = vec![false; links.len()];
        reached[root] = true;
        while let Some(link) = frontier.pop() {
            for (j, joint) in joints.iter().enumerate() {
                if joint.parent_link == link {
                    order.push(j);
                    reached[joint.child_link] = true;
                    frontier.push(joint.child_link);
                }
            }
        }
        match reached.iter().position(|r| !r) {
            Some(i) => Err(self.error(
                format!("link \"{}\"", links[i].name),
                "is not reachable from the root: the joints form a cycle",
            )),
            None => Ok(order),
        }
    }

    fn joint(&self, j: &urdf_rs::Joint, by_name: &HashMap<String, usize>) -> Result<Joint> {
        let element = format!("joint \"{}\"", j.name);
        let find = |name: &str, role: &str| {
            by_name.get(name).copied().ok_or_else(|| {
                self.error(
                    element.clone(),
                    format!("{role} link \"{name}\" does not exist"),
                )
            })
        };
        let parent_link = find(&j.parent.link, "parent")?;
        let child_link = find(&j.child.link, "child")?;
        let kind = match &j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            other => {
                return Err(self.error(element, format!("unsupported joint type {other:?}")));
            }
        };
        let axis = Vector3::from(j.axis.xyz.0);
        let axis = Unit::try_new(axis, 1e-12)
            .ok_or_else(|| self.error(element.clone(), "axis has zero length"))?;
        let limits = match kind {
            JointKind::Continuous | JointKind::Fixed => JointLimits {
                lower: f64::NEG_INFINITY,
                upper: f64::INFINITY,
                effort: j.limit.effort,
                velocity: j.limit.velocity,
            },
            _ => {
                if j.limit.lower > j.limit.upper {
                    return Err(self.error(element, "lower limit above upper limit"));
                }
                JointLimits {
                    lower: j.limit.lower,
                    upper: j.limit.upper,
                    effort: j.limit.effort,
                    velocity: j.limit.velocity,
                }
            }
        };
        Ok(Joint {
            name: j.name.clone(),
            kind,
            parent_link,
            child_link,
            parent_from_joint: pose(&j.origin),
            axis,
            limits,
            damping: j.dynamics.as_ref().map_or(0.0, |d| d.damping),
            dof: None,
        })
    }

    fn link(&self, l: &urdf_rs::Link) -> Result<Link> {
        let collisions = l
            .collision
            .iter()
            .enumerate()
            .map(|(i, c)| {
                let name = c.name.clone().unwrap_or_else(|| format!("{}/{i}", l.name));
                let geometry = self.geometry(&l.name, &c.geometry)?;
                Ok(Collision {
                    name,
                    link_from_shape: pose(&c.origin),
                    geometry,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let inertial = (l.inertial.mass.value > 0.0).then(|| inertial(&l.inertial));
        Ok(Link {
            name: l.name.clone(),
            parent_joint: None,
            inertial,
            collisions,
        })
    }

    fn geometry(&self, link: &str, g: &urdf_rs::Geometry) -> Result<Geometry> {
        let positive = |v: f64, what: &str| {
            if v > 0.0 && v.is_finite() {
                Ok(v)
            } else {
                Err(self.error(
                    format!("link \"{link}\""),
                    format!("{what} must be positive, got {v}"),
                ))
            }
        };
        Ok(match g {
            urdf_rs::Geometry::Box { size } => Geometry::Cuboid {
                half_extents: Vector3::new(
                    positive(size[0], "box size x")?,
                    positive(size[1], "box size y")?,
                    positive(size[2], "box size z")?,
                ) / 2.0,
            },
            urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere {
                radius: positive(*radius, "sphere radius")?,
            },
            urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
                radius: positive(*radius, "cylinder radius")?,
                length: positive(*length, "cylinder length")?,
            },
            urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule {
                radius: positive(*radius, "capsule radius")?,
                length: positive(*length, "capsule length")?,
            },
            urdf_rs::Geometry::Mesh { filename, .. } => {
                return Err(self.error(
                    format!("link \"{link}\""),
                    format!("mesh collision \"{filename}\" is not supported; use primitives"),
                ));
            }
        })
    }
}

/// URDF `<origin xyz rpy>`: rpy is roll about x, then pitch about y, then yaw about z, all
/// about the fixed parent axes, i.e. R = Rz(yaw) Ry(pitch) Rx(roll).
fn pose(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [roll, pitch, yaw] = p.rpy.0;
    Isometry3::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_euler_angles(roll, pitch, yaw),
    )
}

fn inertial(i: &urdf_rs::Inertial) -> Inertial {
    let frame = pose(&i.origin);
    let t = &i.inertia;
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    let r: Rotation3<f64> = frame.rotation.to_rotation_matrix();
    Inertial {
        mass: i.mass.value,
        center_of_mass: Point3::from(frame.translation.vector),
        inertia: r.matrix() * local * r.matrix().transpose(),
    }
}

fn link_chains(links: &[Link], joints: &[Joint]) -> Vec<Vec<usize>> {
    (0..links.len())
        .map(|mut link| {
            let mut chain = Vec::new();
            while let Some(j) = links[link].parent_joint {
                if joints[j].kind != JointKind::Fixed {
                    chain.push(j);
                }
                link = joints[j].parent_link;
            }
            chain
        })
        .collect()
}
