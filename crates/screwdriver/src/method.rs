//! The methods compared: the paper's baseline and two corrections, both together, our
//! upright projection and pose tracking, the expert.

use serde::{Deserialize, Serialize};

use crate::closed_loop::LoopConfig;
use crate::error::{Result, TaskError};
use crate::hand_contact_model::HandContactModel;
use crate::lp_ds_correction::LpDsCorrector;
use crate::methods::baseline::Baseline;
use crate::methods::expert::Expert;
use crate::methods::lp_ds::LpDs;
use crate::methods::projection::Projection;
use crate::methods::tracking::Tracking;
use crate::methods::Correction;
use crate::projection_correction::ProjectionCorrector;
use crate::staged_expert::StagedExpert;
use crate::task_world::TaskAssets;

/// A closed-loop method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Method {
    /// One diffusion trajectory sampled at the start and executed open loop (the paper's).
    Baseline,
    /// Each step's planned configuration projected onto contact at the estimated pose (II-B).
    Projection,
    /// The plan's actions corrected by the grasp LP and driven by the DS (II-C).
    LpDs,
    /// The projected planned configuration, then LP + DS on it.
    Both,
    /// Beyond the paper: projection with the object held upright (roll and pitch 0, the
    /// estimated yaw) instead of at its estimate, so the pressing fingertips push a tilted
    /// screwdriver back up.
    Upright,
    /// Beyond the paper: each step, the plan's yaw increment and grip executed from the
    /// estimated pose by sticking-contact IK to an upright target (the expert's mechanism, on
    /// perception instead of ground truth).
    Tracking,
    /// The demonstrator with ground truth (the upper reference, not a perception method).
    Expert,
}

impl Method {
    /// Every method, in report order.
    pub const ALL: [Method; 7] = [
        Method::Baseline,
        Method::Projection,
        Method::LpDs,
        Method::Both,
        Method::Upright,
        Method::Tracking,
        Method::Expert,
    ];

    /// Its command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Method::Baseline => "baseline",
            Method::Projection => "projection",
            Method::LpDs => "lp-ds",
            Method::Both => "both",
            Method::Upright => "upright",
            Method::Tracking => "tracking",
            Method::Expert => "expert",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = TaskError;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| TaskError::Invalid {
                name: "method",
                reason: format!(
                    "`{s}` is not one of baseline, projection, lp-ds, both, upright, tracking, expert"
                ),
            })
    }
}

impl Method {
    /// The method's code for one episode over `assets` with the loop's `config`: the one
    /// place where a `Method` becomes a [`Correction`].
    pub fn correction<'a>(
        self,
        assets: &'a TaskAssets,
        config: &LoopConfig,
    ) -> Result<Box<dyn Correction + 'a>> {
        let projection = |depth: f64, upright: bool| -> Result<Projection<'a>> {
            Ok(Projection {
                projector: ProjectionCorrector::new(config.projector.clone())?,
                model: HandContactModel::new(&assets.model, &assets.composite)
                    .one_sided()
                    .pressing(depth)?,
                upright,
            })
        };
        let lp_ds = |project_first: Option<Projection<'a>>| -> Result<LpDs<'a>> {
            Ok(LpDs {
                corrector: LpDsCorrector::new(config.lp_ds.clone())?,
                model: &assets.model,
                contacts: HandContactModel::new(&assets.model, &assets.composite),
                project_first,
            })
        };
        let staged = || {
            StagedExpert::new(
                &assets.model,
                HandContactModel::new(&assets.model, &assets.composite),
                config.expert,
                assets.joint_stiffness(),
            )
        };
        Ok(match self {
            Method::Baseline => Box::new(Baseline),
            Method::Projection => Box::new(projection(config.press_depth_m, false)?),
            Method::Upright => Box::new(projection(config.upright_depth(), true)?),
            Method::LpDs => Box::new(lp_ds(None)?),
            Method::Both => Box::new(lp_ds(Some(projection(config.press_depth_m, false)?))?),
            Method::Tracking => Box::new(Tracking(staged()?)),
            Method::Expert => Box::new(Expert(staged()?)),
        })
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
