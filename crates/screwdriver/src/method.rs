//! The methods compared: the paper's baseline and two corrections, both together, our
//! upright projection and pose tracking, the expert.

use serde::{Deserialize, Serialize};

use crate::error::TaskError;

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
    PoseTracking,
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
        Method::PoseTracking,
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
            Method::PoseTracking => "tracking",
            Method::Expert => "expert",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = TaskError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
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

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
