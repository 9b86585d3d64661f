//! The regrasps' landing check: how far a lifted fingertip lands from its start-of-episode
//! contact (ground truth, for the record).

use hand_sim::{HandScrewdriverModel, SimState, TASK_DOF};

use crate::error::Result;
use crate::hand_contact_model::HandContactModel;
use crate::regrasp::FingertipHomes;
use crate::task::Stage;
use crate::task_world::TaskAssets;

/// The true start-of-episode contacts the regrasps aim the lifted fingertips at.
#[derive(Debug)]
pub struct Landing<'a> {
    model: &'a HandScrewdriverModel,
    homes: FingertipHomes,
}

impl<'a> Landing<'a> {
    /// The fingertip contacts of `assets`' hand at `q`, the episode's start.
    pub fn at_start(assets: &'a TaskAssets, q: &[f64; TASK_DOF]) -> Result<Self> {
        let contacts = HandContactModel::new(&assets.model, &assets.composite);
        Ok(Self {
            model: &assets.model,
            homes: FingertipHomes::record(&assets.model, &contacts, q)?,
        })
    }

    /// After the last step of a regrasp (step `t` of `stage`), the largest distance of a
    /// lifted fingertip's centre from its home at the state `after` (m); None after any other
    /// step.
    pub fn error(&self, stage: &Stage, t: usize, after: &SimState) -> Result<Option<f64>> {
        if !stage.mode.lifts_any() || t + 1 != stage.steps {
            return Ok(None);
        }
        let tips = self
            .model
            .fingertip_positions(&self.model.kinematics(&after.q)?);
        let mut worst: f64 = 0.0;
        for f in (0..3).filter(|&f| !stage.mode.in_contact[f]) {
            let home = self.homes.home_in_world(self.model, &after.q, f)?;
            worst = worst.max((tips[f] - home).norm());
        }
        Ok(Some(worst))
    }
}
