//! The expert stage by stage: in a turn, every fingertip sticks and the object's target turns
//! by an even share of the stage's turn per step; in a regrasp, the held fingertips stick with
//! the object's yaw kept, and the lifted ones go back to their start-of-episode contacts
//! ([`FingertipHomes`]).

use grasp_lp::{MarginConfig, MarginSolver};
use hand_sim::{HandScrewdriverModel, TaskLayout, TASK_DOF};

use crate::error::Result;
use crate::expert::{expert_step_to, ExpertConfig, ExpertGoal, ExpertStep, FingerGoal};
use crate::hand_contact_model::HandContactModel;
use crate::regrasp::{FingertipHomes, RegraspPhase};
use crate::task::Stage;

/// The expert's mechanism over a schedule of stages, on whatever state it is given (the
/// truth for the expert, the estimate for tracking).
#[derive(Debug)]
pub struct StagedExpert<'a> {
    model: &'a HandScrewdriverModel,
    contacts: HandContactModel<'a>,
    homes: Option<FingertipHomes>,
    config: ExpertConfig,
    joint_stiffness: f64,
    lp: MarginSolver,
}

/// Where a step is in its stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageStep<'a> {
    /// The stage.
    pub stage: &'a Stage,
    /// The step within it (0-based).
    pub k: usize,
    /// The yaw at the start of the stage (rad).
    pub yaw0: f64,
}

impl<'a> StagedExpert<'a> {
    /// The expert over `contacts`' hand and screwdriver, `config`'s grip and limits, the
    /// simulator's joint PD stiffness (N m/rad).
    pub fn new(
        model: &'a HandScrewdriverModel,
        contacts: HandContactModel<'a>,
        config: ExpertConfig,
        joint_stiffness: f64,
    ) -> Result<Self> {
        Ok(Self {
            model,
            contacts,
            homes: None,
            config,
            joint_stiffness,
            lp: MarginSolver::new(MarginConfig::default())?,
        })
    }

    /// Notes the fingertip contacts at `q`, the start of the episode, as the regrasps' homes.
    pub fn record_homes(&mut self, q: &[f64; TASK_DOF]) -> Result<()> {
        self.homes = Some(FingertipHomes::record(self.model, &self.contacts, q)?);
        Ok(())
    }

    /// The homes noted by [`StagedExpert::record_homes`].
    pub fn homes(&self) -> Option<&FingertipHomes> {
        self.homes.as_ref()
    }

    /// The expert's step from `q` at `at`, with the grip `grip_n` (N; None: the config's).
    pub fn step(
        &mut self,
        q: &[f64; TASK_DOF],
        at: &StageStep<'_>,
        grip_n: Option<f64>,
    ) -> Result<ExpertStep> {
        let config = ExpertConfig {
            grip_force_n: grip_n.unwrap_or(self.config.grip_force_n),
            ..self.config
        };
        let stage = at.stage;
        let (yaw_target, fingers) = match (&self.homes, stage.mode.lifts_any()) {
            (Some(homes), true) => {
                let phase = RegraspPhase::of_step(at.k);
                let goals = homes.goals(self.model, &self.contacts, q, stage.mode, phase)?;
                return self.step_to(q, q[TaskLayout::YAW], &goals, &config);
            }
            _ => {
                let share = stage.turn * (at.k + 1) as f64 / stage.steps.max(1) as f64;
                (at.yaw0 + share, [FingerGoal::Stick; 3])
            }
        };
        self.step_to(q, yaw_target, &fingers, &config)
    }

    /// Every fingertip sticking, the object towards `yaw_target` (rad), with the grip `grip_n`
    /// (N; None: the config's).
    pub fn step_towards(
        &mut self,
        q: &[f64; TASK_DOF],
        yaw_target: f64,
        grip_n: Option<f64>,
    ) -> Result<ExpertStep> {
        let config = ExpertConfig {
            grip_force_n: grip_n.unwrap_or(self.config.grip_force_n),
            ..self.config
        };
        self.step_to(q, yaw_target, &[FingerGoal::Stick; 3], &config)
    }

    fn step_to(
        &mut self,
        q: &[f64; TASK_DOF],
        yaw_target: f64,
        fingers: &[FingerGoal; 3],
        config: &ExpertConfig,
    ) -> Result<ExpertStep> {
        let goal = ExpertGoal {
            yaw_target,
            fingers,
        };
        expert_step_to(
            self.model,
            &self.contacts,
            q,
            &goal,
            config,
            self.joint_stiffness,
            &mut self.lp,
        )
    }
}
