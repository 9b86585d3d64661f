//! The task's combined model: the Allegro hand and the screwdriver, with the task's q in R^16.

use std::path::Path;

use nalgebra::{Isometry3, Point3, SMatrix, Translation3, UnitQuaternion};

use super::forward_kinematics::LinkPoses;
use super::robot_model::RobotModel;
use crate::error::{check_vector, HandSimError, Result};

/// Number of entries of the task configuration q.
pub const TASK_DOF: usize = 16;
/// Number of actuated hand joints in q (index, middle, thumb).
pub const HAND_TASK_DOF: usize = 12;

/// The environment variable that overrides [`HandScrewdriverModel::default_assets_dir`].
pub const ASSETS_ENV: &str = "HAND_SIM_ASSETS";

/// The reference Allegro hand's URDF (right hand, 16 joints), embedded from this package's
/// `assets/allegro_right.urdf` (written by `assets/tools/generate_urdfs.py`).
pub const ALLEGRO_RIGHT_URDF: &str = include_str!("../../assets/allegro_right.urdf");

/// The reference screwdriver's URDF (roll, pitch and yaw about its tip, and the cap),
/// embedded from this package's `assets/screwdriver.urdf`.
pub const SCREWDRIVER_URDF: &str = include_str!("../../assets/screwdriver.urdf");

/// A 3 x 16 Jacobian in the task's q.
pub type TaskJacobian = SMatrix<f64, 3, TASK_DOF>;

/// The three moving fingers, in the order they appear in q.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Finger {
    /// Index finger, q[0..4] (Allegro joints 0-3).
    Index,
    /// Middle finger, q[4..8] (Allegro joints 4-7).
    Middle,
    /// Thumb, q[8..12] (Allegro joints 12-15).
    Thumb,
}

impl Finger {
    /// All fingers in q's order.
    pub const ALL: [Finger; 3] = [Finger::Index, Finger::Middle, Finger::Thumb];

    /// Position in [`Finger::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// Prefix of the finger's links in the URDF (`index_ee`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Finger::Index => "index",
            Finger::Middle => "middle",
            Finger::Thumb => "thumb",
        }
    }
}

/// Where q's entries live. q = [index j0..j3, middle j4..j7, thumb j12..j15, roll, pitch, yaw, cap].
#[derive(Debug, Clone, Copy)]
pub struct TaskLayout;

impl TaskLayout {
    /// q index of the screwdriver's roll (about the world x axis through the tip).
    pub const ROLL: usize = 12;
    /// q index of the pitch (about y after roll).
    pub const PITCH: usize = 13;
    /// q index of the yaw (about the handle axis).
    pub const YAW: usize = 14;
    /// q index of the cap's free rotation.
    pub const CAP: usize = 15;
    /// Allegro joint names in q's first 12 entries.
    pub const HAND_JOINTS: [&'static str; HAND_TASK_DOF] = [
        "joint_0.0",
        "joint_1.0",
        "joint_2.0",
        "joint_3.0",
        "joint_4.0",
        "joint_5.0",
        "joint_6.0",
        "joint_7.0",
        "joint_12.0",
        "joint_13.0",
        "joint_14.0",
        "joint_15.0",
    ];
    /// Screwdriver joint names in q's last 4 entries.
    pub const OBJECT_JOINTS: [&'static str; 4] = [
        "screwdriver_roll",
        "screwdriver_pitch",
        "screwdriver_yaw",
        "screwdriver_cap",
    ];
    /// The ring finger's joints, parked and never moved.
    pub const RING_JOINTS: [&'static str; 4] =
        ["joint_8.0", "joint_9.0", "joint_10.0", "joint_11.0"];

    /// q indices of a finger's four joints.
    pub fn finger_range(finger: Finger) -> std::ops::Range<usize> {
        let start = 4 * finger.index();
        start..start + 4
    }
}

/// Where the hand and the screwdriver stand in the world (z up, metres).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mounting {
    /// Palm pose (default: (0, -0.095, 1.33), roll 40 deg then yaw 90 deg about fixed axes).
    pub world_from_palm: Isometry3<f64>,
    /// Screwdriver tip on the table (default: (0, 0, 1.205), axes aligned with the world).
    pub world_from_screwdriver_base: Isometry3<f64>,
}

impl Default for Mounting {
    fn default() -> Self {
        Self {
            world_from_palm: Isometry3::from_parts(
                Translation3::new(0.0, -0.095, 1.33),
                UnitQuaternion::from_euler_angles(40f64.to_radians(), 0.0, 90f64.to_radians()),
            ),
            world_from_screwdriver_base: Isometry3::translation(0.0, 0.0, 1.205),
        }
    }
}

/// Link poses of both robots at one task configuration.
#[derive(Debug, Clone)]
pub struct SceneKinematics {
    /// World poses of the hand's links.
    pub hand: LinkPoses,
    /// World poses of the screwdriver's links.
    pub screwdriver: LinkPoses,
}

/// The hand and the screwdriver as one model over the task's q.
#[derive(Debug, Clone)]
pub struct HandScrewdriverModel {
    /// The Allegro hand (16 dof in its URDF order).
    pub hand: RobotModel,
    /// The screwdriver (roll, pitch, yaw, cap).
    pub screwdriver: RobotModel,
    /// Where both stand.
    pub mounting: Mounting,
    /// Ring finger joint angles (rad; default [0, 0.5, 0.65, 0.65]).
    pub ring_parked: [f64; 4],
    /// Fingertip sphere radius read from the URDF (m).
    pub fingertip_radius: f64,
    hand_dof_of_task: [usize; HAND_TASK_DOF],
    ring_dofs: [usize; 4],
    object_dof_of_task: [usize; 4],
    fingertip_links: [usize; 3],
    object_link: usize,
}

impl HandScrewdriverModel {
    /// Loads `allegro_right.urdf` and `screwdriver.urdf` from `assets_dir`, reference mounting.
    pub fn load(assets_dir: impl AsRef<Path>) -> Result<Self> {
        let dir = assets_dir.as_ref();
        let hand = RobotModel::from_urdf_file(dir.join("allegro_right.urdf"))?;
        let screwdriver = RobotModel::from_urdf_file(dir.join("screwdriver.urdf"))?;
        Self::new(hand, screwdriver, Mounting::default())
    }

    /// The reference hand and screwdriver from the URDFs embedded in this crate
    /// ([`ALLEGRO_RIGHT_URDF`], [`SCREWDRIVER_URDF`]), reference mounting. Needs no file.
    pub fn reference() -> Result<Self> {
        let hand = RobotModel::from_urdf_str("embedded allegro_right.urdf", ALLEGRO_RIGHT_URDF)?;
        let screwdriver = RobotModel::from_urdf_str("embedded screwdriver.urdf", SCREWDRIVER_URDF)?;
        Self::new(hand, screwdriver, Mounting::default())
    }

    /// Where [`HandScrewdriverModel::load`] finds `allegro_right.urdf` and
    /// `screwdriver.urdf` by default: the directory named by the environment variable
    /// [`ASSETS_ENV`] (`HAND_SIM_ASSETS`) if it is set and not empty, else this package's own
    /// `assets/` (which is packaged with the crate, so a copy from crates.io has it too).
    /// A program's flag, where it has one, comes before both.
    pub fn default_assets_dir() -> std::path::PathBuf {
        match std::env::var_os(ASSETS_ENV) {
            Some(dir) if !dir.is_empty() => std::path::PathBuf::from(dir),
            _ => Path::new(env!("CARGO_MANIFEST_DIR")).join("assets"),
        }
    }

    /// Combines two loaded models; fails if a joint or link the task needs is missing.
    pub fn new(hand: RobotModel, screwdriver: RobotModel, mounting: Mounting) -> Result<Self> {
        let mut hand_dof_of_task = [0; HAND_TASK_DOF];
        for (slot, name) in hand_dof_of_task.iter_mut().zip(TaskLayout::HAND_JOINTS) {
            *slot = hand.dof_index(name)?;
        }
        let mut ring_dofs = [0; 4];
        for (slot, name) in ring_dofs.iter_mut().zip(TaskLayout::RING_JOINTS) {
            *slot = hand.dof_index(name)?;
        }
        let mut object_dof_of_task = [0; 4];
        for (slot, name) in object_dof_of_task.iter_mut().zip(TaskLayout::OBJECT_JOINTS) {
            *slot = screwdriver.dof_index(name)?;
        }
        let mut fingertip_links = [0; 3];
        for (slot, finger) in fingertip_links.iter_mut().zip(Finger::ALL) {
            *slot = hand.link_index(&format!("{}_ee", finger.name()))?;
        }
        let fingertip_radius = fingertip_sphere_radius(&hand, fingertip_links[0])?;
        let object_link = screwdriver.link_index("screwdriver_body")?;
        Ok(Self {
            hand,
            screwdriver,
            mounting,
            ring_parked: [0.0, 0.5, 0.65, 0.65],
            fingertip_radius,
            hand_dof_of_task,
            ring_dofs,
            object_dof_of_task,
            fingertip_links,
            object_link,
        })
    }

    /// The reference default pose: index [0.1, 0.6, 0.6, 0.6], middle [-0.1, 0.5, 0.9, 0.9],
    /// thumb [1.2, 0.3, 0.3, 1.2], screwdriver upright at yaw 0.
    pub fn default_task_q() -> [f64; TASK_DOF] {
        [
            0.1, 0.6, 0.6, 0.6, -0.1, 0.5, 0.9, 0.9, 1.2, 0.3, 0.3, 1.2, 0.0, 0.0, 0.0, 0.0,
        ]
    }

    /// The hand's full 16-joint configuration (URDF order) for task q, ring finger parked.
    pub fn hand_q(&self, task_q: &[f64]) -> Result<Vec<f64>> {
        check_vector("task q", task_q, TASK_DOF)?;
        let mut q = vec![0.0; self.hand.dof()];
        for (t, &d) in self.hand_dof_of_task.iter().enumerate() {
            q[d] = task_q[t];
        }
        for (k, &d) in self.ring_dofs.iter().enumerate() {
            q[d] = self.ring_parked[k];
        }
        Ok(q)
    }

    /// The screwdriver's configuration (URDF order) for task q.
    pub fn screwdriver_q(&self, task_q: &[f64]) -> Result<Vec<f64>> {
        check_vector("task q", task_q, TASK_DOF)?;
        let mut q = vec![0.0; self.screwdriver.dof()];
        for (k, &d) in self.object_dof_of_task.iter().enumerate() {
            q[d] = task_q[HAND_TASK_DOF + k];
        }
        Ok(q)
    }

    /// Task q from the hand's 16 joints (URDF order) and the screwdriver's 4.
    pub fn task_q(&self, hand_q: &[f64], screwdriver_q: &[f64]) -> Result<[f64; TASK_DOF]> {
        check_vector("hand q", hand_q, self.hand.dof())?;
        check_vector("screwdriver q", screwdriver_q, self.screwdriver.dof())?;
        let mut q = [0.0; TASK_DOF];
        for (t, &d) in self.hand_dof_of_task.iter().enumerate() {
            q[t] = hand_q[d];
        }
        for (k, &d) in self.object_dof_of_task.iter().enumerate() {
            q[HAND_TASK_DOF + k] = screwdriver_q[d];
        }
        Ok(q)
    }

    /// Hand dof index (URDF order) of each of the 12 actuated task joints.
    pub fn hand_dofs_of_task(&self) -> &[usize; HAND_TASK_DOF] {
        &self.hand_dof_of_task
    }

    /// Link poses of both robots at task q.
    pub fn kinematics(&self, task_q: &[f64]) -> Result<SceneKinematics> {
        let hand = self
            .hand
            .forward_kinematics(&self.mounting.world_from_palm, &self.hand_q(task_q)?)?;
        let screwdriver = self.screwdriver.forward_kinematics(
            &self.mounting.world_from_screwdriver_base,
            &self.screwdriver_q(task_q)?,
        )?;
        Ok(SceneKinematics { hand, screwdriver })
    }

    /// Hand link index of a finger's contact frame (`*_ee`, the fingertip sphere's centre).
    pub fn fingertip_link(&self, finger: Finger) -> usize {
        self.fingertip_links[finger.index()]
    }

    /// Screwdriver link index of the body (shaft, handle, nub).
    pub fn object_link(&self) -> usize {
        self.object_link
    }

    /// World positions of the three fingertip sphere centres.
    pub fn fingertip_positions(&self, kin: &SceneKinematics) -> [Point3<f64>; 3] {
        Finger::ALL.map(|f| {
            Point3::from(
                kin.hand.world_from_link[self.fingertip_link(f)]
                    .translation
                    .vector,
            )
        })
    }

    /// The 3 x 16 task Jacobians of the three fingertip centres (object columns are zero).
    pub fn fingertip_jacobians(&self, kin: &SceneKinematics) -> Result<[TaskJacobian; 3]> {
        let tips = self.fingertip_positions(kin);
        let mut out = [TaskJacobian::zeros(); 3];
        for (k, finger) in Finger::ALL.into_iter().enumerate() {
            self.hand_point_jacobian_into(kin, self.fingertip_link(finger), &tips[k], &mut out[k])?;
        }
        Ok(out)
    }

    /// Task Jacobian of a world point fixed to hand link `link`.
    pub fn hand_point_jacobian_into(
        &self,
        kin: &SceneKinematics,
        link: usize,
        world_point: &Point3<f64>,
        out: &mut TaskJacobian,
    ) -> Result<()> {
        for (dof, column) in self
            .hand
            .point_jacobian_columns(&kin.hand, link, world_point)?
        {
            if let Some(t) = self.hand_dof_of_task.iter().position(|&d| d == dof) {
                out.set_column(t, &column);
            }
        }
        Ok(())
    }

    /// Task Jacobian of a world point fixed to the screwdriver body (hand columns are zero).
    pub fn object_point_jacobian(
        &self,
        kin: &SceneKinematics,
        world_point: &Point3<f64>,
    ) -> Result<TaskJacobian> {
        let mut out = TaskJacobian::zeros();
        let columns = self.screwdriver.point_jacobian_columns(
            &kin.screwdriver,
            self.object_link,
            world_point,
        )?;
        for (dof, column) in columns {
            if let Some(k) = self.object_dof_of_task.iter().position(|&d| d == dof) {
                out.set_column(HAND_TASK_DOF + k, &column);
            }
        }
        Ok(out)
    }

    /// `world_from_object`: the pose of the screwdriver body (origin at the tip, z along the axis).
    pub fn world_from_object(&self, kin: &SceneKinematics) -> Isometry3<f64> {
        kin.screwdriver.world_from_link[self.object_link]
    }

    /// Position limits of q's 16 entries (continuous joints unbounded).
    pub fn task_limits(&self) -> [(f64, f64); TASK_DOF] {
        let hand = self.hand.position_limits();
        let object = self.screwdriver.position_limits();
        let mut out = [(0.0, 0.0); TASK_DOF];
        for (t, &d) in self.hand_dof_of_task.iter().enumerate() {
            out[t] = hand[d];
        }
        for (k, &d) in self.object_dof_of_task.iter().enumerate() {
            out[HAND_TASK_DOF + k] = object[d];
        }
        out
    }

    /// Clamps task q into its limits in place; returns the clamped indices.
    pub fn clamp_task_q(&self, task_q: &mut [f64]) -> Result<Vec<usize>> {
        check_vector("task q", task_q, TASK_DOF)?;
        Ok(super::robot_model::clamp_into_limits(
            task_q,
            &self.task_limits(),
        ))
    }
}

fn fingertip_sphere_radius(hand: &RobotModel, link: usize) -> Result<f64> {
    hand.links[link]
        .collisions
        .iter()
        .find_map(|c| match c.geometry {
            super::robot_model::Geometry::Sphere { radius } => Some(radius),
            _ => None,
        })
        .ok_or_else(|| HandSimError::UnknownName {
            kind: "fingertip sphere on link",
            name: hand.links[link].name.clone(),
        })
}
