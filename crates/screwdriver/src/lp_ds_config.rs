//! Settings of the LP + DS correction ([`crate::LpDsCorrector`]): the LP, the force-to-offset
//! map, the DS and its rate, all plain data with the paper's values as defaults.

use ds_attractor::{ContactStiffness, PassiveDsConfig};
use grasp_lp::MarginConfig;
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// Settings of [`crate::LpDsCorrector`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LpDsConfig {
    /// The LP (default: the paper's, mu 0.3, 4 facets, planar balance).
    pub lp: MarginConfig,
    /// How the LP's forces become offsets, K_x^-1 of Eq. 22 (default [`Compliance::Hand`]
    /// with hand-sim's joint stiffness, 30 N m/rad).
    pub compliance: Compliance,
    /// K_x of Eq. 21 for [`Compliance::Constant`] (N/m, tangential and normal; default 3000,
    /// 6000: the paper's 300, 600 times 10, the ratio of our joint PD stiffness, 30 N m/rad,
    /// to the reference's 3.0). K_x is the fingertip stiffness the attractor offset is divided
    /// by, so it has to be the stiffness the hand's PD gives the fingertip for the offset to
    /// press with the LP's force (docs/RESULTS.md, "LP + DS"; the trials behind the factor in
    /// docs/notes/2026-12-17-earlier-models.md).
    pub stiffness: ContactStiffness,
    /// The DS (default: the reference's k 1, d_max 0.05 m, k_rbf 15).
    pub ds: PassiveDsConfig,
    /// Joint-target updates per 1 s step (default 50).
    pub rate_hz: f64,
    /// DS integration sub-steps per update (default 4).
    pub ds_substeps: usize,
    /// Damping of the least-squares joint step (default 0.01 m).
    pub dls_damping: f64,
    /// Beyond the paper: weight the least-squares joint step by Chan and Dubey's joint-limit
    /// weights ([`ds_attractor::joint_limit_weights`], capped at 1e6), so a joint moving
    /// towards its limit gives way to the others (default on).
    pub limit_weights: bool,
    /// Fingertips within this SDF gap count as contacts (default 5 mm).
    pub contact_gap_m: f64,
    /// Bounds of n_f, the LP's normal-force limit, which is the largest measured normal force
    /// clamped into this range (default 0.5 to 10 N).
    pub normal_force_range: (f64, f64),
    /// Where the attractors start before the LP's offset (default
    /// [`AttractorBase::PlannedContact`]).
    pub base: AttractorBase,
    /// Beyond the paper (default none): balance gravity too. The LP becomes spatial, the tip
    /// on the table an environment contact (friction 2.5, unbounded), and the screwdriver's
    /// weight at its centre of mass the external wrench.
    pub gravity: Option<GravityModel>,
}

/// K_x^-1 of Eq. 22.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Compliance {
    /// Eq. 21's constant diagonal K_x in each contact's frame ([`LpDsConfig::stiffness`]).
    Constant,
    /// The compliance the hand's joint PD gives each fingertip, J K_q^-1 J^T with K_q =
    /// `joint_stiffness` I ([`ds_attractor::pd_compliance`]): at settled grasps its normal
    /// stiffness is 1,500-2,400 N/m, against the 6,000 of `Constant`'s default.
    Hand {
        /// The joints' PD stiffness (N m/rad).
        joint_stiffness: f64,
    },
}

/// x^(1) of Eq. 23, the point the LP's offset K_x^-1 G_i lambda_i is added to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AttractorBase {
    /// The fingertip of the plan's configuration as it is.
    PlannedTip,
    /// The contact position of the plan's configuration (the paper's "current contact
    /// position" along the plan): for a finger in contact now whose planned fingertip would
    /// leave the surface, the planned fingertip moved along the normal onto it; a planned
    /// fingertip inside the surface, or of a finger out of contact, is kept.
    PlannedContact,
}

/// The screwdriver's weight and support for [`LpDsConfig::gravity`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GravityModel {
    /// Mass (kg; the URDF's body 0.36).
    pub mass: f64,
    /// Centre of mass in the object frame (m; the URDF's (0, 0, 0.135)).
    pub com: Point3<f64>,
    /// Friction coefficient at the tip (the reference's 2.5).
    pub tip_mu: f64,
}

impl Default for GravityModel {
    fn default() -> Self {
        Self {
            mass: 0.36,
            com: Point3::new(0.0, 0.0, 0.1347),
            tip_mu: 2.5,
        }
    }
}

impl Default for LpDsConfig {
    fn default() -> Self {
        Self {
            lp: MarginConfig::default(),
            stiffness: ContactStiffness {
                tangential: 3000.0,
                normal: 6000.0,
            },
            ds: PassiveDsConfig::default(),
            rate_hz: 50.0,
            ds_substeps: 4,
            dls_damping: 0.01,
            limit_weights: true,
            contact_gap_m: 0.005,
            normal_force_range: (0.5, 10.0),
            base: AttractorBase::PlannedContact,
            compliance: Compliance::Hand {
                joint_stiffness: hand_sim::SimConfig::default().joint_stiffness,
            },
            gravity: None,
        }
    }
}

/// The least rate the DS is integrated at (Hz): the default 50 targets a second take 4
/// sub-steps each.
pub const DS_INTEGRATION_HZ: f64 = 200.0;

impl LpDsConfig {
    /// The same settings with `rate_hz` joint-target updates per second, each integrated in
    /// as many DS sub-steps as keep the integration at [`DS_INTEGRATION_HZ`] or above (500 Hz,
    /// the physics rate: one sub-step per update).
    pub fn at_rate(self, rate_hz: f64) -> Self {
        Self {
            rate_hz,
            ds_substeps: (DS_INTEGRATION_HZ / rate_hz).ceil().max(1.0) as usize,
            ..self
        }
    }
}
