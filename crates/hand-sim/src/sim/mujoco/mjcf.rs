//! The MJCF scene of [`super::MujocoWorld`], written from the same parsed URDFs as rapier's
//! world ([`crate::HandScrewdriverModel`]): same links, inertials, collision primitives,
//! joint axes and limits, mounting, friction and damping.
//!
//! - Hand: one body per URDF link (fixed joints give bodies without a joint; the ring finger
//!   is welded at its parked angles), gravity-compensated (`gravcomp`), a position actuator per
//!   task joint (`kp` = joint stiffness, `kv` = joint damping, force limited to the effort).
//! - Screwdriver: one body with three hinges at the tip (roll about x, pitch about y, yaw about
//!   z, the reference's chain) and the cap on a fourth hinge.
//! - Table: a static box whose top is at the tip.
//! - Collision bits (MuJoCo collides a pair when `contype` of one meets `conaffinity` of the
//!   other): hand links touch the hand, the screwdriver and the table; the distal-link boxes
//!   touch the hand and the table only (as rapier's `distal_links_touch_object = false`); the
//!   screwdriver and the table never touch (the tip's joints hold it). With
//!   `finger_self_collision` on, hand links touch each other except parent and child (MuJoCo's
//!   own filter), so fingers collide with each other and with their own farther links; off,
//!   no hand geom has the hand bit in its `conaffinity` and no two hand links touch.

use std::fmt::Write as _;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use super::config::MujocoConfig;
use crate::model::hand_screwdriver::{Finger, HandScrewdriverModel, TaskLayout};
use crate::model::robot_model::{Geometry, JointKind, RobotModel};
use crate::sim::simulator::segment;

/// `contype` bit of every hand geom.
const BIT_HAND: u32 = 1;
/// `contype` bit of the screwdriver.
const BIT_OBJECT: u32 = 2;
/// `contype` bit of the table.
const BIT_TABLE: u32 = 4;
/// `contype` bit of the hand geoms the screwdriver may touch.
const BIT_TOUCHES_OBJECT: u32 = 8;

/// Half extents of the table box (m), as rapier's.
const TABLE_HALF_EXTENTS: [f64; 3] = [0.4, 0.4, 0.025];

/// One collision geom of the scene, for the camera and the contact report.
#[derive(Debug, Clone)]
pub(crate) struct SceneGeom {
    /// Its MJCF name (unique).
    pub name: String,
    /// The primitive as the URDF gives it (z-aligned cylinders and capsules).
    pub geometry: Geometry,
    /// Segmentation id ([`segment`]).
    pub segment: u16,
}

/// The scene as MJCF text, with its geoms and the names of the task joints and actuators.
#[derive(Debug, Clone)]
pub(crate) struct Scene {
    /// The MJCF document.
    pub xml: String,
    /// Every collision geom, table included.
    pub geoms: Vec<SceneGeom>,
    /// Names of the three fingertip sphere geoms (index, middle, thumb).
    pub fingertip_geoms: [String; 3],
}

/// Writes the scene.
pub(crate) fn scene(model: &HandScrewdriverModel, config: &MujocoConfig) -> Scene {
    let mut w = Writer {
        xml: String::new(),
        geoms: Vec::new(),
        model,
        config,
        distal: Finger::ALL.map(|f| model.hand.moving_link_of(model.fingertip_link(f))),
    };
    w.header();
    w.xml.push_str("  <worldbody>\n");
    w.table();
    let palm = model.mounting.world_from_palm;
    w.robot_body(&model.hand, model.hand.root_link, &palm, 2, Part::Hand);
    let base = model.mounting.world_from_screwdriver_base;
    w.robot_body(
        &model.screwdriver,
        model.screwdriver.root_link,
        &base,
        2,
        Part::Screwdriver,
    );
    w.xml.push_str("  </worldbody>\n");
    w.adjacent_excludes();
    w.actuators();
    w.xml.push_str("</mujoco>\n");
    let fingertip_geoms = Finger::ALL.map(|f| {
        let link = &model.hand.links[model.fingertip_link(f)];
        geom_name(&link.name, 0)
    });
    Scene {
        xml: w.xml,
        geoms: w.geoms,
        fingertip_geoms,
    }
}

/// The MJCF name of collision `k` of link `link`.
fn geom_name(link: &str, k: usize) -> String {
    format!("{link}/collision{k}")
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Part {
    Hand,
    Screwdriver,
}

struct Writer<'a> {
    xml: String,
    geoms: Vec<SceneGeom>,
    model: &'a HandScrewdriverModel,
    config: &'a MujocoConfig,
    distal: [usize; 3],
}

/// `pos` and `quat` attributes of a pose (MuJoCo's quaternions are w x y z).
fn pose_attributes(pose: &Isometry3<f64>) -> String {
    let t = pose.translation.vector;
    let q = pose.rotation.quaternion();
    format!(
        "pos=\"{:.17e} {:.17e} {:.17e}\" quat=\"{:.17e} {:.17e} {:.17e} {:.17e}\"",
        t.x, t.y, t.z, q.w, q.i, q.j, q.k
    )
}

impl Writer<'_> {
    fn header(&mut self) {
        let sim = &self.config.sim;
        let _ = write!(
            self.xml,
            "<mujoco model=\"allegro_screwdriver\">\n  \
             <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"false\" \
             boundmass=\"1e-6\" boundinertia=\"1e-12\"/>\n  \
             <option timestep=\"{dt:e}\" gravity=\"0 0 {g:e}\" integrator=\"implicitfast\" \
             cone=\"{cone}\" iterations=\"{it}\" impratio=\"{impratio:e}\" \
             noslip_iterations=\"{noslip}\"/>\n  \
             <size memory=\"{mem}M\"/>\n  \
             <default>\n    <geom friction=\"{mu:e} 0.005 0.0001\" condim=\"{condim}\" \
             solref=\"{tc:e} 1\"/>\n  </default>\n",
            dt = sim.dt_secs,
            g = sim.gravity_z,
            cone = if self.config.elliptic_cones {
                "elliptic"
            } else {
                "pyramidal"
            },
            it = self.config.solver_iterations,
            impratio = self.config.impratio,
            mem = self.config.arena_megabytes,
            mu = sim.friction,
            condim = self.config.condim,
            noslip = self.config.noslip_iterations,
            tc = self.config.contact_time_constant,
        );
    }

    fn table(&mut self) {
        let tip = crate::sim::world_checks::tip(self.model);
        let [hx, hy, hz] = TABLE_HALF_EXTENTS;
        let _ = writeln!(
            self.xml,
            "    <geom name=\"table\" type=\"box\" size=\"{hx:e} {hy:e} {hz:e}\" \
             pos=\"{:.17e} {:.17e} {:.17e}\" contype=\"{BIT_TABLE}\" conaffinity=\"{BIT_HAND}\"/>",
            tip.x,
            tip.y,
            tip.z - hz
        );
        self.geoms.push(SceneGeom {
            name: "table".into(),
            geometry: Geometry::Cuboid {
                half_extents: Vector3::new(hx, hy, hz),
            },
            segment: segment::TABLE,
        });
    }

    /// Writes link `link` of `robot` as a body at `parent_from_body`, then its children.
    fn robot_body(
        &mut self,
        robot: &RobotModel,
        link: usize,
        parent_from_body: &Isometry3<f64>,
        indent: usize,
        part: Part,
    ) {
        let pad = " ".repeat(indent * 2);
        let name = &robot.links[link].name;
        let gravcomp = if part == Part::Hand && !self.config.sim.hand_gravity {
            " gravcomp=\"1\""
        } else {
            ""
        };
        let _ = writeln!(
            self.xml,
            "{pad}<body name=\"{name}\" {}{gravcomp}>",
            pose_attributes(parent_from_body)
        );
        self.joints_of(robot, link, &pad, part);
        self.inertial(robot, link, &pad);
        self.link_geoms(robot, link, &pad, part);
        let children: Vec<usize> = robot
            .joints
            .iter()
            .enumerate()
            .filter(|(_, j)| j.parent_link == link)
            .map(|(i, _)| i)
            .collect();
        for j in children {
            let joint = &robot.joints[j];
            let pose = self.child_pose(robot, j, part);
            if part == Part::Screwdriver && is_tilt_chain(&joint.name) {
                // The three tip hinges sit on one body: descend through the chain's links.
                self.robot_body_flat(robot, joint.child_link, &pose, indent + 1, part);
            } else {
                self.robot_body(robot, joint.child_link, &pose, indent + 1, part);
            }
        }
        let _ = writeln!(self.xml, "{pad}</body>");
    }

    /// The roll and pitch links are massless stand-ins for joints: their hinges go on the
    /// screwdriver body, so this skips to the first link past the chain.
    fn robot_body_flat(
        &mut self,
        robot: &RobotModel,
        link: usize,
        pose: &Isometry3<f64>,
        indent: usize,
        part: Part,
    ) {
        let next = robot
            .joints
            .iter()
            .find(|j| j.parent_link == link && is_tilt_chain(&j.name));
        match next {
            Some(j) => {
                let pose = pose * j.parent_from_joint;
                self.robot_body_flat(robot, j.child_link, &pose, indent, part);
            }
            None => self.robot_body(robot, link, pose, indent, part),
        }
    }

    /// The body's pose in its parent: the joint's origin, or for a welded ring joint the
    /// origin turned to the parked angle.
    fn child_pose(&self, robot: &RobotModel, j: usize, part: Part) -> Isometry3<f64> {
        let joint = &robot.joints[j];
        if part == Part::Hand {
            if let Some(k) = TaskLayout::RING_JOINTS
                .iter()
                .position(|n| *n == joint.name)
            {
                let turn = UnitQuaternion::from_axis_angle(&joint.axis, self.model.ring_parked[k]);
                return joint.parent_from_joint * Isometry3::from_parts(Default::default(), turn);
            }
        }
        joint.parent_from_joint
    }

    fn joints_of(&mut self, robot: &RobotModel, link: usize, pad: &str, part: Part) {
        let sim = &self.config.sim;
        match part {
            Part::Hand => {
                let Some(j) = robot.links[link].parent_joint else {
                    return;
                };
                let joint = &robot.joints[j];
                if !TaskLayout::HAND_JOINTS.contains(&joint.name.as_str()) {
                    return;
                }
                let a = joint.axis;
                let _ = writeln!(
                    self.xml,
                    "{pad}  <joint name=\"{}\" type=\"hinge\" axis=\"{:e} {:e} {:e}\" \
                     range=\"{:e} {:e}\" armature=\"{:e}\" limited=\"true\"/>",
                    joint.name,
                    a.x,
                    a.y,
                    a.z,
                    joint.limits.lower,
                    joint.limits.upper,
                    sim.joint_armature
                );
            }
            Part::Screwdriver if link == self.model.object_link() => {
                let tilt = |name: &str, axis: &str| {
                    format!(
                        "{pad}  <joint name=\"{name}\" type=\"hinge\" axis=\"{axis}\" \
                         range=\"-1.57 1.57\" damping=\"{:e}\"/>\n",
                        sim.object_tilt_damping
                    )
                };
                let [roll, pitch, yaw, _] = TaskLayout::OBJECT_JOINTS;
                self.xml.push_str(&tilt(roll, "1 0 0"));
                self.xml.push_str(&tilt(pitch, "0 1 0"));
                let _ = writeln!(
                    self.xml,
                    "{pad}  <joint name=\"{yaw}\" type=\"hinge\" axis=\"0 0 1\" limited=\"false\" \
                     damping=\"{:e}\"/>",
                    sim.object_yaw_damping
                );
            }
            Part::Screwdriver => {
                let Some(j) = robot.links[link].parent_joint else {
                    return;
                };
                let joint = &robot.joints[j];
                if joint.kind == JointKind::Continuous || joint.kind == JointKind::Revolute {
                    let a = joint.axis;
                    let _ = writeln!(
                        self.xml,
                        "{pad}  <joint name=\"{}\" type=\"hinge\" axis=\"{:e} {:e} {:e}\" \
                         limited=\"false\"/>",
                        joint.name, a.x, a.y, a.z
                    );
                }
            }
        }
    }

    fn inertial(&mut self, robot: &RobotModel, link: usize, pad: &str) {
        let Some(inertial) = robot.links[link].inertial else {
            return;
        };
        let c = inertial.center_of_mass;
        let i = inertial.inertia;
        let _ = writeln!(
            self.xml,
            "{pad}  <inertial pos=\"{:e} {:e} {:e}\" mass=\"{:e}\" \
             fullinertia=\"{:e} {:e} {:e} {:e} {:e} {:e}\"/>",
            c.x,
            c.y,
            c.z,
            inertial.mass,
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(0, 2)],
            i[(1, 2)]
        );
    }

    fn link_geoms(&mut self, robot: &RobotModel, link: usize, pad: &str, part: Part) {
        let (contype, conaffinity, seg) = match part {
            Part::Screwdriver => (BIT_OBJECT, BIT_TOUCHES_OBJECT, segment::SCREWDRIVER),
            Part::Hand => {
                let seg = segment::HAND_LINK_BASE + link as u16;
                let hand_bits = if self.config.finger_self_collision {
                    BIT_HAND
                } else {
                    0
                };
                if self.distal.contains(&link) && !self.config.sim.distal_links_touch_object {
                    (BIT_HAND, hand_bits | BIT_TABLE, seg)
                } else {
                    (
                        BIT_HAND | BIT_TOUCHES_OBJECT,
                        hand_bits | BIT_TABLE | BIT_OBJECT,
                        seg,
                    )
                }
            }
        };
        for (k, c) in robot.links[link].collisions.iter().enumerate() {
            let name = geom_name(&robot.links[link].name, k);
            let (kind, size) = match c.geometry {
                Geometry::Cuboid { half_extents: h } => {
                    ("box", format!("{:e} {:e} {:e}", h.x, h.y, h.z))
                }
                Geometry::Sphere { radius } => ("sphere", format!("{radius:e}")),
                Geometry::Cylinder { radius, length } => {
                    ("cylinder", format!("{radius:e} {:e}", length / 2.0))
                }
                Geometry::Capsule { radius, length } => {
                    ("capsule", format!("{radius:e} {:e}", length / 2.0))
                }
            };
            let _ = writeln!(
                self.xml,
                "{pad}  <geom name=\"{name}\" type=\"{kind}\" size=\"{size}\" {} \
                 contype=\"{contype}\" conaffinity=\"{conaffinity}\" mass=\"0\"/>",
                pose_attributes(&c.link_from_shape)
            );
            self.geoms.push(SceneGeom {
                name,
                geometry: c.geometry,
                segment: seg,
            });
        }
    }

    /// Excludes every parent-child pair of hand links that both carry geoms. MuJoCo's own
    /// parent filter skips bodies welded to the world, such as the palm, whose children
    /// (the fingers' first links, the thumb's base inside the palm) would otherwise collide
    /// with it; fixed joints are walked through, so a tip body excludes its finger's next
    /// moving link too.
    fn adjacent_excludes(&mut self) {
        if !self.config.finger_self_collision {
            return;
        }
        let hand = &self.model.hand;
        self.xml.push_str("  <contact>\n");
        for joint in &hand.joints {
            if joint.kind == JointKind::Fixed {
                continue;
            }
            let parent = hand.moving_link_of(joint.parent_link);
            let _ = writeln!(
                self.xml,
                "    <exclude body1=\"{}\" body2=\"{}\"/>",
                hand.links[parent].name, hand.links[joint.child_link].name
            );
        }
        self.xml.push_str("  </contact>\n");
    }

    fn actuators(&mut self) {
        let sim = &self.config.sim;
        self.xml.push_str("  <actuator>\n");
        for name in TaskLayout::HAND_JOINTS {
            let limits = self
                .model
                .hand
                .joints
                .iter()
                .find(|j| j.name == name)
                .map(|j| j.limits);
            let (lo, hi) = limits.map_or((-3.2, 3.2), |l| (l.lower, l.upper));
            let _ = writeln!(
                self.xml,
                "    <position name=\"{name}\" joint=\"{name}\" kp=\"{:e}\" kv=\"{:e}\" \
                 ctrlrange=\"{lo:e} {hi:e}\" forcerange=\"{:e} {:e}\"/>",
                sim.joint_stiffness, sim.joint_damping, -sim.max_joint_torque, sim.max_joint_torque
            );
        }
        self.xml.push_str("  </actuator>\n");
    }
}

/// Whether `name` is one of the tip's roll, pitch and yaw hinges.
fn is_tilt_chain(name: &str) -> bool {
    TaskLayout::OBJECT_JOINTS[..3].contains(&name)
}
