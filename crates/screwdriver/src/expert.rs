//! The expert's step, the mechanism behind [`crate::StagedExpert`] (the one entry point):
//! each step turns the object target about its axis, keeps the contacts fixed on the object
//! (sticking contact, with the fingertip spheres rolling on the handle:
//! [`ExpertConfig::rolling_fingertips`]) and roll and pitch at zero, solves the fingers by
//! damped least-squares IK within limits, presses each fingertip along the inward normal, and
//! checks with the grasp LP that the contacts can hold.

use grasp_lp::MarginSolver;
use hand_sim::{HandScrewdriverModel, IkConfig, TaskLayout, HAND_TASK_DOF, TASK_DOF};
use nalgebra::{Point3, Vector3};

use crate::error::Result;
use crate::grasp_contacts::grasp_from_gaps;
use crate::hand_contact_model::HandContactModel;

/// The expert's parameters (its goal is the task's: [`crate::Stage::turn`]).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExpertConfig {
    /// Largest yaw asked for in one step (default pi/12 rad).
    pub max_step_yaw: f64,
    /// Force each fingertip presses with along the inward normal (default 8 N).
    pub grip_force_n: f64,
    /// When the sticking-contact IK cannot reach the step's goal (a finger at its joint
    /// limits), the step's turn is halved, up to this many times; the last try is commanded
    /// as it is (default 3; what it changes: docs/notes/2026-12-22-measurements-moved-from-the-code.md).
    pub max_halvings: u32,
    /// Fingertips within this gap count as contacts for the LP check (default 3 mm).
    pub contact_gap_m: f64,
    /// Carry each fingertip centre round the axis by the turn times R_s / R_c, the surface
    /// point's and the centre's distances from the axis, instead of by the turn itself
    /// (default on). A fingertip sphere that goes round without spinning and does not slip
    /// rolls the handle (R_s + r) / R_s times as far as its centre turns (1.69 for the 20 mm
    /// handle and the 13.7 mm fingertips); without it each step turns about twice what it asks
    /// and the next one little (docs/notes/2026-12-22-measurements-moved-from-the-code.md).
    pub rolling_fingertips: bool,
    /// In a turn, a held fingertip whose measured normal force is below this (N), or that
    /// the contact report has off the handle, has lost contact: the expert puts it back (the
    /// regrasp's lift, move over and place, the others holding the yaw) and then finishes
    /// the turn ([`crate::StagedExpert::step_sensing`]). None: no recovery (default: 0.5 N;
    /// the expert of a task without regrasps, the paper's turn, never recovers).
    #[serde(default)]
    pub recover_below_n: Option<f64>,
    /// Force feedback on each held fingertip's press: the press commanded is the grip plus a
    /// correction that integrates the shortfall of the measured normal force each step
    /// ([`crate::StagedExpert::step_sensing`]), so a fingertip that unloads presses harder and
    /// one that presses too hard backs off. None: the grip alone (default:
    /// [`PressFeedback::default`]; a file without the field: None; the expert of a task
    /// without regrasps, the paper's turn, has none).
    #[serde(default)]
    pub press_feedback: Option<PressFeedback>,
}

/// The integral force feedback of [`ExpertConfig::press_feedback`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PressFeedback {
    /// The correction added per step, per newton the measured normal force falls short of the
    /// grip (N/N; default 1).
    pub gain: f64,
    /// The most a fingertip is commanded to press with, grip and correction (N; default 16).
    pub max_n: f64,
}

impl Default for PressFeedback {
    fn default() -> Self {
        Self {
            gain: 1.0,
            max_n: 16.0,
        }
    }
}

impl Default for ExpertConfig {
    fn default() -> Self {
        Self {
            max_step_yaw: std::f64::consts::PI / 12.0,
            grip_force_n: 8.0,
            max_halvings: 3,
            contact_gap_m: 0.003,
            rolling_fingertips: true,
            recover_below_n: Some(0.5),
            press_feedback: Some(PressFeedback::default()),
        }
    }
}

/// One step of the expert.
#[derive(Debug, Clone, PartialEq)]
pub struct ExpertStep {
    /// The 12 joint targets (task order).
    pub targets: [f64; HAND_TASK_DOF],
    /// The fingertip forces the targets press with (world frame, N).
    pub forces: [Vector3<f64>; 3],
    /// The grasp LP's margin eta at the current contacts (`None` if no contact or not solved).
    pub margin: Option<f64>,
    /// Whether the IK reached every fingertip goal.
    pub ik_converged: bool,
}

/// Where one fingertip goes in an expert step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FingerGoal {
    /// Sticking contact: carried with the object by its share of the turn, pressing with the
    /// grip force (a turn, and the holding fingers of a regrasp).
    Stick,
    /// A lifted fingertip's centre to this world point, pressing with the grip force if
    /// `press` (the landing step of a regrasp) and with none otherwise.
    Move {
        /// The fingertip centre's goal (world frame, m).
        to: Point3<f64>,
        /// Whether it presses along the inward normal there.
        press: bool,
    },
}

/// What an expert step aims for: the object's yaw and each fingertip's goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ExpertGoal<'a> {
    /// The yaw to turn towards (rad; the current yaw in a regrasp).
    pub yaw_target: f64,
    /// Each fingertip's goal (index, middle, thumb).
    pub fingers: &'a [FingerGoal; 3],
    /// The force each fingertip presses with along the inward normal (N).
    pub grips: [f64; 3],
}

/// The expert's action from the measured `q` towards `goal` (Eq. 15-20 for the check): the
/// sticking fingertips carried with the object's turn, the lifted fingers of a regrasp to
/// their waypoints. The LP check covers the contacts as they are now; `lp` is reused across
/// steps. [`crate::StagedExpert`] is the entry point.
pub(crate) fn expert_step_to(
    model: &HandScrewdriverModel,
    contact_model: &HandContactModel<'_>,
    q: &[f64; TASK_DOF],
    goal: &ExpertGoal<'_>,
    config: &ExpertConfig,
    joint_stiffness: f64,
    lp: &mut MarginSolver,
) -> Result<ExpertStep> {
    let (yaw_target, fingers) = (goal.yaw_target, goal.fingers);
    let kin = model.kinematics(q)?;
    let world_from_object = model.world_from_object(&kin);
    let now = contact_model.gaps(q)?;
    let full_turn =
        (yaw_target - q[TaskLayout::YAW]).clamp(-config.max_step_yaw, config.max_step_yaw);
    // Each fingertip put back onto the surface along the normal (a finger that slipped off
    // re-touches), and the share of the object's turn its centre goes round by.
    let object_from_world = world_from_object.inverse();
    let radial = |p: Point3<f64>| {
        let local = object_from_world * p;
        local.x.hypot(local.y)
    };
    let on_surface = now.map(|g| {
        let centre = g.centre - g.outward_normal * g.gap;
        let surface = g.contact_point - g.outward_normal * g.gap;
        let (r_c, r_s) = (radial(centre), radial(surface));
        let share = if config.rolling_fingertips && r_c > 1e-6 {
            r_s / r_c
        } else {
            1.0
        };
        (centre, share)
    });
    // The object upright and turned by `turn`.
    let goal_pose = |turn: f64| {
        let mut q_goal = *q;
        q_goal[TaskLayout::ROLL] = 0.0;
        q_goal[TaskLayout::PITCH] = 0.0;
        q_goal[TaskLayout::YAW] += turn;
        q_goal
    };
    let mut k: u32 = 0;
    let (mut q_goal, moved) = loop {
        let turn = full_turn / f64::from(1u32 << k.min(30));
        let q_goal = goal_pose(turn);
        // Sticking contact: each fingertip is carried with the object to the goal pose, by its
        // share of the turn.
        let mut goals = [None; 3];
        for ((goal, &(centre, share)), finger) in goals.iter_mut().zip(&on_surface).zip(fingers) {
            *goal = Some(match *finger {
                FingerGoal::Stick => {
                    let world_from_goal =
                        model.world_from_object(&model.kinematics(&goal_pose(turn * share))?);
                    world_from_goal * (object_from_world * centre)
                }
                FingerGoal::Move { to, .. } => to,
            });
        }
        let moved = model.fingertip_ik(q, &goals, &IkConfig::default())?;
        if moved.converged || k >= config.max_halvings {
            break (q_goal, moved);
        }
        k += 1;
    };
    q_goal[..HAND_TASK_DOF].copy_from_slice(&moved.q[..HAND_TASK_DOF]);
    let gaps = contact_model.gaps(&q_goal)?;
    let mut forces = [Vector3::zeros(); 3];
    for (((force, finger), g), grip) in forces.iter_mut().zip(fingers).zip(&gaps).zip(goal.grips) {
        if !matches!(finger, FingerGoal::Move { press: false, .. }) {
            *force = -g.outward_normal * grip;
        }
    }
    let pressed = model.targets_for_fingertip_forces(&q_goal, &forces, joint_stiffness)?;
    let mut targets = [0.0; HAND_TASK_DOF];
    targets.copy_from_slice(&pressed[..HAND_TASK_DOF]);
    // The LP check on the contacts as they are now, torques about the handle's centre.
    let centre = world_from_object * Point3::new(0.0, 0.0, 0.15);
    let margin = match grasp_from_gaps(&now, config.contact_gap_m, centre) {
        Some(grasp) => {
            let solution = lp.solve(&grasp)?;
            solution.status.is_solved().then_some(solution.eta)
        }
        None => None,
    };
    Ok(ExpertStep {
        targets,
        forces,
        margin,
        ik_converged: moved.converged,
    })
}
