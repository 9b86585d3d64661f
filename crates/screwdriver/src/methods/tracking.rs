//! Beyond the paper: the plan's yaw reference and grip, executed from the estimated pose by
//! the expert's sticking-contact IK to an upright target.

use grasp_lp::MarginSolver;
use hand_sim::HandScrewdriverModel;

use super::{Command, Corrected, Correction, StepContext};
use crate::error::Result;
use crate::expert::{expert_step, ExpertConfig};
use crate::hand_contact_model::HandContactModel;

/// Follows the plan's turn (relative to its start) and fingertip force, on perception.
pub(crate) struct Tracking<'a> {
    /// Kinematics.
    pub(crate) model: &'a HandScrewdriverModel,
    /// The two-sided contact model.
    pub(crate) contacts: HandContactModel<'a>,
    /// The expert's settings; the grip is replaced by the plan's.
    pub(crate) expert: ExpertConfig,
    /// The simulator's joint PD stiffness (N m / rad).
    pub(crate) joint_stiffness: f64,
    /// The margin LP the IK's check solves.
    pub(crate) lp: MarginSolver,
}

impl Correction for Tracking<'_> {
    fn correct(&mut self, ctx: &StepContext<'_>) -> Result<Corrected> {
        let (turn, grip) = ctx
            .plan
            .and_then(|p| p.reference(ctx.t))
            .unwrap_or((0.0, self.expert.grip_force_n));
        let config = ExpertConfig {
            grip_force_n: grip,
            ..self.expert
        };
        let step = expert_step(
            self.model,
            &self.contacts,
            ctx.q,
            ctx.estimated_yaw0 + turn,
            &config,
            self.joint_stiffness,
            &mut self.lp,
        )?;
        Ok(Corrected {
            lp_eta: step.margin,
            ..Corrected::plain(Command::Hold(step.targets))
        })
    }
}
