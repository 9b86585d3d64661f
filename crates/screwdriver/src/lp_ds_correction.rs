//! The paper's Section II-C in the loop: the grasp LP on the current contacts (Eq. 15-20),
//! its forces turned into fingertip attractors (Eq. 21-23), and the fingertips driven to them
//! by the dynamical system through the hand's Jacobian at a high rate inside the step.

use ds_attractor::{
    dls_joint_velocity, joint_limit_weights, pd_compliance, weighted_dls_joint_velocity,
    AttractorBuilder, ContactStiffness, DynamicalSystem, FingertipDs, ForceMap, PassiveDsConfig,
};
use grasp_lp::{MarginConfig, MarginSolver};
use hand_sim::{FingertipContact, HandScrewdriverModel, HAND_TASK_DOF, TASK_DOF};
use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::error::Result;
use crate::grasp_contacts::grasp_from_gaps;
use crate::hand_contact_model::HandContactModel;

/// Settings of [`LpDsCorrector`].
#[derive(Debug, Clone, PartialEq)]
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
#[derive(Debug, Clone, Copy, PartialEq)]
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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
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
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// The joint targets of one step, one per update, and what the LP said.
#[derive(Debug, Clone, PartialEq)]
pub struct LpDsCommand {
    /// Targets at `rate_hz` over the step (task order, 12 joints).
    pub targets: Vec<[f64; HAND_TASK_DOF]>,
    /// LP margin eta (None: no contact, or not solved).
    pub eta: Option<f64>,
    /// The LP forces per fingertip (zero for a fingertip out of contact; N, world frame).
    pub forces: [Vector3<f64>; 3],
    /// The attractors x* (world frame).
    pub attractors: [Point3<f64>; 3],
}

/// What the correction of one step starts from.
#[derive(Debug, Clone, Copy)]
pub struct LpDsInput<'a> {
    /// The measured-and-estimated state (encoders, estimated pose).
    pub q: &'a [f64; TASK_DOF],
    /// The 12 joint targets the plan asks for, q + a_t ([`crate::Execution`] decides whose
    /// joints q holds).
    pub planned: &'a [f64; HAND_TASK_DOF],
    /// The joint targets in force now (the DS starts from their fingertips, so the grip they
    /// hold is not released at the start of the step).
    pub commanded: &'a [f64; HAND_TASK_DOF],
    /// The contact report; its largest normal force bounds the LP's n_f.
    pub report: &'a [FingertipContact; 3],
    /// Where torques are taken (the observed cloud's centroid, as the paper).
    pub reference_point: Point3<f64>,
    /// The step's length (s).
    pub duration_secs: f64,
    /// The fingertips the stage's contact mode holds (index, middle, thumb; all in a turn).
    /// The LP covers these alone; with any lifted, the tip's table contact and the weight are
    /// added ([`GravityModel`], the default's if [`LpDsConfig::gravity`] is None), because one
    /// or two fingertips cannot balance the screwdriver alone. A lifted fingertip's attractor
    /// is its planned position.
    pub held: [bool; 3],
}

/// LP + DS correction of a planned action.
#[derive(Debug)]
pub struct LpDsCorrector {
    config: LpDsConfig,
    lp: MarginSolver,
    builder: AttractorBuilder,
}

impl LpDsCorrector {
    /// `Err` on an invalid LP, stiffness or rate.
    pub fn new(config: LpDsConfig) -> Result<Self> {
        let lp = MarginSolver::new(config.lp.clone())?;
        let builder = AttractorBuilder::new(config.stiffness, ForceMap::ContactFrame)?;
        FingertipDs::new(config.ds, Vector3::zeros())?;
        if let Compliance::Hand { joint_stiffness } = config.compliance {
            if !(joint_stiffness.is_finite() && joint_stiffness > 0.0) {
                return Err(crate::error::TaskError::Invalid {
                    name: "LpDsConfig.compliance",
                    reason: format!(
                        "joint stiffness must be finite and > 0, got {joint_stiffness}"
                    ),
                });
            }
        }
        if !(config.rate_hz.is_finite() && config.rate_hz >= 1.0 && config.ds_substeps >= 1) {
            return Err(crate::error::TaskError::Invalid {
                name: "LpDsConfig.rate_hz / ds_substeps",
                reason: "need rate >= 1 Hz and at least one DS sub-step".into(),
            });
        }
        Ok(Self {
            config,
            lp,
            builder,
        })
    }

    /// Targets for one step (see [`LpDsInput`]).
    pub fn correct(
        &mut self,
        model: &HandScrewdriverModel,
        contact_model: &HandContactModel<'_>,
        input: &LpDsInput<'_>,
    ) -> Result<LpDsCommand> {
        let LpDsInput {
            q,
            planned,
            commanded,
            report,
            reference_point,
            duration_secs,
            held,
        } = *input;
        // Eq. 15-20: forces of the largest margin on the contacts as they are now.
        let mut gaps = contact_model.gaps(q)?;
        for (g, &h) in gaps.iter_mut().zip(&held) {
            if !h {
                g.gap = f64::INFINITY; // lifted: not one of the LP's contacts
            }
        }
        let gravity = match (self.config.gravity, held.contains(&false)) {
            (None, true) => Some(GravityModel::default()),
            (g, _) => g,
        };
        let (lo, hi) = self.config.normal_force_range;
        let measured = report.iter().map(|c| c.normal_force).fold(0.0, f64::max);
        let mut lp_config = self.config.lp.clone();
        lp_config.max_normal_force = measured.clamp(lo, hi);
        if gravity.is_some() {
            lp_config.wrench_space = grasp_lp::WrenchSpace::Spatial;
        }
        // A new wrench space is a new problem; a new force limit only moves the bound of the
        // LP's normal-force constraint (paper Eq. 18), updated in place.
        if lp_config.wrench_space != self.lp.config().wrench_space {
            self.lp = MarginSolver::new(lp_config)?;
        } else if lp_config.max_normal_force != self.lp.config().max_normal_force {
            self.lp.set_max_normal_force(lp_config.max_normal_force)?;
        }
        let touching: Vec<usize> = (0..3)
            .filter(|&f| gaps[f].gap < self.config.contact_gap_m)
            .collect();
        let mut forces = [Vector3::zeros(); 3];
        let mut eta = None;
        let grasp = grasp_from_gaps(&gaps, self.config.contact_gap_m, reference_point);
        let grasp = match (grasp, gravity) {
            (Some(g), Some(gravity)) => Some(with_gravity(g, model, q, &gravity)?),
            (g, _) => g,
        };
        if let Some(grasp) = grasp {
            let solution = self.lp.solve(&grasp)?;
            if solution.status.is_solved() {
                eta = Some(solution.eta);
                for (slot, &f) in touching.iter().enumerate() {
                    forces[f] = solution.forces[slot];
                }
            }
        }
        // Eq. 22-23: x^(1) from the plan's configuration, shifted by the compliance times the
        // force.
        let mut q_plan = *q;
        q_plan[..HAND_TASK_DOF].copy_from_slice(planned);
        let planned_gaps = contact_model.gaps(&q_plan)?;
        let mut attractors = planned_gaps.map(|g| g.centre);
        if self.config.base == AttractorBase::PlannedContact {
            for &f in &touching {
                let g = &planned_gaps[f];
                if g.gap > 0.0 {
                    attractors[f] = g.centre - g.outward_normal * g.gap;
                }
            }
        }
        let jacobians = model.fingertip_jacobians(&model.kinematics(q)?)?;
        for f in 0..3 {
            attractors[f] += match self.config.compliance {
                Compliance::Hand { joint_stiffness } => {
                    let hand = jacobians[f].columns(0, HAND_TASK_DOF);
                    let j = DMatrix::from_iterator(3, HAND_TASK_DOF, hand.iter().copied());
                    pd_compliance(&j, joint_stiffness)? * forces[f]
                }
                Compliance::Constant => self.builder.displacement(
                    &gaps[f].contact_point,
                    &gaps[f].outward_normal,
                    &forces[f],
                )?,
            };
        }
        let mut q_commanded = *q;
        q_commanded[..HAND_TASK_DOF].copy_from_slice(commanded);
        let targets = self.drive(model, &q_commanded, &attractors, duration_secs)?;
        Ok(LpDsCommand {
            targets,
            eta,
            forces,
            attractors,
        })
    }

    /// The DS x_dot = f(x) of each fingertip towards its attractor, integrated from the
    /// fingertips of the commanded configuration `q`; joint targets follow by damped least squares (J of the commanded
    /// configuration), one target per update.
    fn drive(
        &self,
        model: &HandScrewdriverModel,
        q: &[f64; TASK_DOF],
        attractors: &[Point3<f64>; 3],
        duration_secs: f64,
    ) -> Result<Vec<[f64; HAND_TASK_DOF]>> {
        let updates = (duration_secs * self.config.rate_hz).round().max(1.0) as usize;
        let dt = duration_secs / (updates * self.config.ds_substeps) as f64;
        let systems = attractors
            .iter()
            .map(|a| FingertipDs::new(self.config.ds, a.coords))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let limits = model.task_limits();
        let mut q_cmd = *q;
        let mut last = [0.0; HAND_TASK_DOF];
        let mut out = Vec::with_capacity(updates);
        for _ in 0..updates {
            for _ in 0..self.config.ds_substeps {
                let kin = model.kinematics(&q_cmd)?;
                let tips = model.fingertip_positions(&kin);
                let jacobians = model.fingertip_jacobians(&kin)?;
                let mut j = DMatrix::zeros(9, HAND_TASK_DOF);
                let mut dx = DVector::zeros(9);
                for f in 0..3 {
                    let v = systems[f].velocity(&tips[f].coords);
                    dx.rows_mut(3 * f, 3).copy_from(&(v * dt));
                    j.view_mut((3 * f, 0), (3, HAND_TASK_DOF))
                        .copy_from(&jacobians[f].columns(0, HAND_TASK_DOF));
                }
                let dq = if self.config.limit_weights {
                    let w = joint_limit_weights(
                        &q_cmd[..HAND_TASK_DOF],
                        &limits[..HAND_TASK_DOF],
                        Some(&last),
                        1e6,
                    )?;
                    weighted_dls_joint_velocity(&j, &dx, self.config.dls_damping, &w)?
                } else {
                    dls_joint_velocity(&j, &dx, self.config.dls_damping)?
                };
                for i in 0..HAND_TASK_DOF {
                    q_cmd[i] = (q_cmd[i] + dq[i]).clamp(limits[i].0, limits[i].1);
                    last[i] = dq[i];
                }
            }
            let mut t = [0.0; HAND_TASK_DOF];
            t.copy_from_slice(&q_cmd[..HAND_TASK_DOF]);
            out.push(t);
        }
        Ok(out)
    }
}

/// The grasp with the tip's support and the weight (see [`LpDsConfig::gravity`]).
fn with_gravity(
    mut grasp: grasp_lp::Grasp,
    model: &HandScrewdriverModel,
    q: &[f64; TASK_DOF],
    gravity: &GravityModel,
) -> Result<grasp_lp::Grasp> {
    let world_from_object = model.world_from_object(&model.kinematics(q)?);
    let tip = world_from_object * Point3::origin();
    let com = world_from_object * gravity.com;
    grasp.environment.push(grasp_lp::EnvironmentContact {
        position: tip,
        normal: Vector3::z(),
        mu: gravity.tip_mu,
        max_normal_force: None,
    });
    let weight = Vector3::new(0.0, 0.0, -9.81 * gravity.mass);
    let torque = (com - grasp.reference_point).cross(&weight);
    grasp.external_wrench = Some(nalgebra::Vector6::new(
        weight.x, weight.y, weight.z, torque.x, torque.y, torque.z,
    ));
    Ok(grasp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rate_keeps_the_integration_at_200_hz_or_above() {
        let default = LpDsConfig::default();
        assert_eq!(default.clone().at_rate(50.0), default);
        let fast = LpDsConfig::default().at_rate(500.0);
        assert_eq!((fast.rate_hz, fast.ds_substeps), (500.0, 1));
        let slow = LpDsConfig::default().at_rate(30.0);
        assert_eq!((slow.rate_hz, slow.ds_substeps), (30.0, 7));
    }
}
