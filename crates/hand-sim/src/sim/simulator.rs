//! The `Simulator` seam and the data it exchanges.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::error::Result;
use crate::model::hand_screwdriver::{Finger, HAND_TASK_DOF, TASK_DOF};

/// Segmentation ids of the bodies in the world (collider `user_data` and camera pixels).
pub mod segment {
    /// No body hit.
    pub const BACKGROUND: u16 = 0;
    /// The table.
    pub const TABLE: u16 = 1;
    /// The screwdriver (shaft, handle, nub and cap).
    pub const SCREWDRIVER: u16 = 2;
    /// Hand link i has id `HAND_LINK_BASE + i` (index into the hand model's links).
    pub const HAND_LINK_BASE: u16 = 16;

    /// Whether `id` is one of the hand's links.
    pub fn is_hand(id: u16) -> bool {
        id >= HAND_LINK_BASE
    }
}

/// Where an episode starts: the screwdriver's orientation and the hand's 12 joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    /// Roll about the world x axis through the tip (rad).
    pub roll: f64,
    /// Pitch about y after roll (rad).
    pub pitch: f64,
    /// Yaw about the handle axis (rad).
    pub yaw: f64,
    /// Hand joints in task order (index, middle, thumb) before the grasp closes (rad).
    pub hand_q: [f64; HAND_TASK_DOF],
}

/// The world's configuration and velocities in the task layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimState {
    /// q = [index j0..j3, middle j4..j7, thumb j12..j15, roll, pitch, yaw, cap] (rad); yaw is
    /// unwrapped (continuous across turns).
    pub q: [f64; TASK_DOF],
    /// dq/dt (rad/s); the object's entries are body rates about the world x, y and z axes.
    pub q_dot: [f64; TASK_DOF],
    /// Simulated time since the last reset (s).
    pub time_secs: f64,
}

/// What one fingertip touches.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingertipContact {
    /// Which finger.
    pub finger: Finger,
    /// Whether the fingertip sphere touches the screwdriver.
    pub in_contact: bool,
    /// Contact point on the fingertip, world frame (the sphere centre when not in contact).
    pub world_point: Point3<f64>,
    /// Outward normal of the screwdriver at the contact, world frame (zero when not in contact).
    pub world_normal: Vector3<f64>,
    /// Normal force on the screwdriver over the last physics step (N).
    pub normal_force: f64,
    /// Magnitude of the tangential (friction) force over the last physics step (N).
    pub tangential_force: f64,
    /// Segmentation id of the body touched ([`segment::SCREWDRIVER`]), or
    /// [`segment::BACKGROUND`] when none.
    pub body: u16,
}

impl FingertipContact {
    /// The report of a fingertip touching nothing, its sphere centred at `centre`.
    pub fn free(finger: Finger, centre: Point3<f64>) -> Self {
        Self {
            finger,
            in_contact: false,
            world_point: centre,
            world_normal: Vector3::zeros(),
            normal_force: 0.0,
            tangential_force: 0.0,
            body: segment::BACKGROUND,
        }
    }
}

/// Health of the world after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum WorldStatus {
    /// Nothing is wrong.
    Ok,
    /// The handle top is more than `drop_threshold` from its nominal position.
    Dropped,
    /// A body left the workspace sphere; the state is kept but should not be trusted.
    LeftWorkspace,
    /// The engine produced a non-finite value; the world must be reset.
    Diverged,
    /// The engine warned during the step (MuJoCo's warnings; rapier raises none).
    Warned(EngineWarning),
}

impl std::fmt::Display for WorldStatus {
    /// [`WorldStatus::name`].
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A warning raised by the physics engine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum EngineWarning {
    /// A non-finite or huge position, velocity or acceleration: MuJoCo resets its state when
    /// it sees one, so the episode cannot go on.
    Unstable,
    /// The contact buffer was full: contacts were dropped in that step.
    ContactBufferFull,
    /// The constraint buffer was full: constraints were dropped in that step.
    ConstraintBufferFull,
    /// Any other engine warning (bad inertia, bad control).
    Other,
}

impl std::fmt::Display for EngineWarning {
    /// The warning's [`WorldStatus::name`].
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(WorldStatus::Warned(*self).name())
    }
}

impl WorldStatus {
    /// Whether the episode must end: the screwdriver dropped, a body left the workspace, the
    /// engine diverged or became unstable. A full buffer is recorded but does not end it.
    pub fn ends_episode(&self) -> bool {
        !matches!(
            self,
            WorldStatus::Ok
                | WorldStatus::Warned(EngineWarning::ContactBufferFull)
                | WorldStatus::Warned(EngineWarning::ConstraintBufferFull)
                | WorldStatus::Warned(EngineWarning::Other)
        )
    }

    /// A short name: `ok`, `dropped`, `left workspace`, `diverged`, `unstable`,
    /// `contact buffer full`, `constraint buffer full`, `engine warning`.
    pub fn name(&self) -> &'static str {
        match self {
            WorldStatus::Ok => "ok",
            WorldStatus::Dropped => "dropped",
            WorldStatus::LeftWorkspace => "left workspace",
            WorldStatus::Diverged => "diverged",
            WorldStatus::Warned(EngineWarning::Unstable) => "unstable",
            WorldStatus::Warned(EngineWarning::ContactBufferFull) => "contact buffer full",
            WorldStatus::Warned(EngineWarning::ConstraintBufferFull) => "constraint buffer full",
            WorldStatus::Warned(EngineWarning::Other) => "engine warning",
        }
    }
}

/// The outcome of [`Simulator::step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// Health after the step.
    pub status: WorldStatus,
    /// Physics steps taken.
    pub physics_steps: usize,
    /// Distance of the handle top from its nominal position (m).
    pub handle_top_offset: f64,
    /// Wall-clock time of the step (s).
    pub wall_secs: f64,
}

/// The outcome of [`Simulator::set_joint_targets`].
#[derive(Debug, Clone, PartialEq)]
pub struct TargetReport {
    /// The 12 targets in force after clamping (rad).
    pub targets: [f64; HAND_TASK_DOF],
    /// Indices (task order) whose requested target was outside the joint limits.
    pub clamped: Vec<usize>,
}

/// A world that holds a hand and an object and advances in time.
pub trait Simulator {
    /// Puts the world into `initial` and settles a grasp; returns the settled state.
    fn reset(&mut self, initial: &InitialState) -> Result<SimState>;
    /// Sets joint position targets: 12 values (task order) or a full 16-value task q whose
    /// object entries are ignored. Out-of-limit values are clamped and reported.
    fn set_joint_targets(&mut self, targets: &[f64]) -> Result<TargetReport>;
    /// Advances by `duration_secs` of simulated time (many physics steps).
    fn step(&mut self, duration_secs: f64) -> Result<StepReport>;
    /// Current configuration and velocities.
    fn state(&self) -> SimState;
    /// What each fingertip touches, from the last physics step.
    fn contacts(&self) -> [FingertipContact; 3];
    /// Ground-truth `world_from_object` (for evaluation only: perception must not use it).
    fn object_pose(&self) -> Isometry3<f64>;
    /// The joint targets the motors track at this instant (task order, rad).
    fn commanded_targets(&self) -> [f64; HAND_TASK_DOF];
    /// Distance of the handle top from its upright position (m): the drop test.
    fn handle_top_offset(&self) -> f64;
    /// Every shape in the world at its current pose with its segmentation id, for the
    /// ray-cast camera ([`crate::DepthCamera::render`]).
    fn render_primitives(&self) -> Vec<crate::camera::RenderPrimitive>;
    /// The fingers' joint PD stiffness (N m/rad): fingertip forces become joint targets
    /// through it ([`crate::HandScrewdriverModel::targets_for_fingertip_forces`]).
    fn joint_stiffness(&self) -> f64;
    /// The engine's name: `rapier` or `mujoco`.
    fn engine(&self) -> &'static str;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_instability_ends_an_episode() {
        assert!(WorldStatus::Warned(EngineWarning::Unstable).ends_episode());
        assert!(!WorldStatus::Warned(EngineWarning::ContactBufferFull).ends_episode());
        assert!(!WorldStatus::Warned(EngineWarning::ConstraintBufferFull).ends_episode());
        assert!(!WorldStatus::Ok.ends_episode());
        assert!(WorldStatus::Dropped.ends_episode());
        assert_eq!(
            WorldStatus::Warned(EngineWarning::ContactBufferFull).name(),
            "contact buffer full"
        );
    }
}
