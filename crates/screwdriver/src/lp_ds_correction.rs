//! The paper's Section II-C in the loop: the grasp LP on the current contacts (Eq. 15-20),
//! its forces turned into fingertip attractors (Eq. 21-23), and the fingertips driven to them
//! by the dynamical system through the hand's Jacobian at a high rate inside the step.

use ds_attractor::{
    dls_joint_velocity, joint_limit_weights, pd_compliance, weighted_dls_joint_velocity,
    AttractorBuilder, DynamicalSystem, FingertipDs, ForceMap,
};
use grasp_lp::MarginSolver;
use hand_sim::{FingertipContact, HandScrewdriverModel, HAND_TASK_DOF, TASK_DOF};
use nalgebra::{DMatrix, DVector, Point3, Vector3};

use crate::error::Result;
use crate::grasp_contacts::grasp_from_gaps;
use crate::hand_contact_model::HandContactModel;
use crate::lp_ds_config::{AttractorBase, Compliance, GravityModel, LpDsConfig};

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
