//! The expert stage by stage: in a turn, every fingertip sticks and the object's target turns
//! by an even share of the stage's turn per step; in a regrasp, the held fingertips stick with
//! the object's yaw kept, and the lifted ones go back to their start-of-episode contacts
//! ([`FingertipHomes`]).

use grasp_lp::{MarginConfig, MarginSolver};
use hand_sim::{FingertipContact, HandScrewdriverModel, TaskLayout, TASK_DOF};

use crate::contact_mode::ContactMode;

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
    recovery: Option<Recovery>,
    /// Whether the stage in progress has had its recovery (one a turn: a fingertip just put
    /// back presses only from the step after its landing, so a second check would fire again).
    recovered: bool,
    /// Each fingertip's press correction of [`ExpertConfig::press_feedback`] (N; 0 at a
    /// stage's start and for a lifted fingertip).
    press: [f64; 3],
}

/// A fingertip being put back after it lost contact in a turn.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Recovery {
    /// The mode that lifts it (the others hold).
    mode: ContactMode,
    /// The regrasp step it is at (0: lift, 1: move over, 2: place).
    phase: usize,
    /// The yaw the held fingertips keep meanwhile (rad).
    yaw: f64,
}

/// Where a step is in its stage, and what the stage aims at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageStep<'a> {
    /// The stage.
    pub stage: &'a Stage,
    /// The step within it (0-based).
    pub k: usize,
    /// The yaw at the start of the stage (rad).
    pub yaw0: f64,
    /// The turn a turn stage makes from `yaw0` over its steps (rad; [`StageStep::new`]: the
    /// stage's own; [`crate::TurnGoal`] decides it in the loop).
    pub turn: f64,
    /// The yaw a regrasp's held fingers keep (rad; None: the yaw as it is each step).
    pub hold_yaw: Option<f64>,
}

impl<'a> StageStep<'a> {
    /// Step `k` of `stage` from `yaw0`, aiming at the stage's own turn, a regrasp holding the
    /// yaw as it is (the reference's rule).
    pub fn new(stage: &'a Stage, k: usize, yaw0: f64) -> Self {
        Self {
            stage,
            k,
            yaw0,
            turn: stage.turn,
            hold_yaw: None,
        }
    }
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
            recovery: None,
            recovered: false,
            press: [0.0; 3],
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
                let hold = at.hold_yaw.unwrap_or(q[TaskLayout::YAW]);
                return self.step_to(q, hold, &goals, &config);
            }
            _ => {
                let share = at.turn * (at.k + 1) as f64 / stage.steps.max(1) as f64;
                (at.yaw0 + share, [FingerGoal::Stick; 3])
            }
        };
        self.step_to(q, yaw_target, &fingers, &config)
    }

    /// [`StagedExpert::step`] with the fingertips' measured `contacts`: in a turn (after its
    /// first step, and with room left for the turn after it), a held fingertip that has lost
    /// contact ([`ExpertConfig::recover_below_n`]) is put back first, by the regrasp's three
    /// steps in the mode that lifts it alone, the others holding the yaw; then the turn goes
    /// on towards its goal. One recovery a turn. The step and the contact mode it held.
    pub fn step_sensing(
        &mut self,
        q: &[f64; TASK_DOF],
        at: &StageStep<'_>,
        grip_n: Option<f64>,
        contacts: &[FingertipContact; 3],
    ) -> Result<(ExpertStep, ContactMode)> {
        if at.k == 0 || at.stage.mode.lifts_any() {
            self.recovery = None;
            self.recovered = false;
        }
        if at.k == 0 {
            self.press = [0.0; 3];
        }
        let grip = grip_n.unwrap_or(self.config.grip_force_n);
        let (Some(below), Some(homes)) = (self.config.recover_below_n, self.homes) else {
            self.feed_back_press(at.stage.mode, contacts, grip);
            return Ok((self.step(q, at, grip_n)?, at.stage.mode));
        };
        let room = at.k + crate::task::REGRASP_STEPS < at.stage.steps;
        if !self.recovered && at.k > 0 && room && !at.stage.mode.lifts_any() {
            let lost =
                (0..3).find(|&f| !contacts[f].in_contact || contacts[f].normal_force < below);
            self.recovery = lost.map(|f| Recovery {
                mode: ContactMode::lifting(f),
                phase: 0,
                yaw: q[TaskLayout::YAW],
            });
            self.recovered = self.recovery.is_some();
        }
        self.feed_back_press(
            self.recovery.map_or(at.stage.mode, |r| r.mode),
            contacts,
            grip,
        );
        let Some(r) = self.recovery else {
            return Ok((self.step(q, at, grip_n)?, at.stage.mode));
        };
        let config = ExpertConfig {
            grip_force_n: grip,
            ..self.config
        };
        let phase = RegraspPhase::of_step(r.phase);
        let goals = homes.goals(self.model, &self.contacts, q, r.mode, phase)?;
        let step = self.step_to(q, r.yaw, &goals, &config)?;
        self.recovery = (r.phase + 1 < crate::task::REGRASP_STEPS).then_some(Recovery {
            phase: r.phase + 1,
            ..r
        });
        Ok((step, r.mode))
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

    /// Integrates each held fingertip's shortfall of the `grip` (N) in the measured
    /// `contacts` into its press correction ([`ExpertConfig::press_feedback`]); a fingertip
    /// that `mode` lifts has none.
    fn feed_back_press(&mut self, mode: ContactMode, contacts: &[FingertipContact; 3], grip: f64) {
        let Some(feedback) = self.config.press_feedback else {
            return;
        };
        for ((press, held), contact) in self.press.iter_mut().zip(mode.in_contact).zip(contacts) {
            let measured = if contact.in_contact {
                contact.normal_force
            } else {
                0.0
            };
            *press = if held {
                (*press + feedback.gain * (grip - measured)).clamp(-grip, feedback.max_n - grip)
            } else {
                0.0
            };
        }
    }

    fn step_to(
        &mut self,
        q: &[f64; TASK_DOF],
        yaw_target: f64,
        fingers: &[FingerGoal; 3],
        config: &ExpertConfig,
    ) -> Result<ExpertStep> {
        let grips = self.press.map(|p| (config.grip_force_n + p).max(0.0));
        let goal = ExpertGoal {
            yaw_target,
            fingers,
            grips,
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
