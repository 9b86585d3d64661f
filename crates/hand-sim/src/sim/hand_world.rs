//! `HandWorld`: the Allegro hand holding the screwdriver on rapier.

use std::time::Instant;

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d_f64::prelude::*;

use super::contact_report::{fingertip_contacts, link_contacts};
use super::grasp_closing::{settle_grasp, GraspClosingConfig};
use super::joint_readout::{
    apply_pd_torques, finger_joints, object_joints, task_vectors, unwrap_angle,
};
use super::physics::Physics;
use super::sim_config::SimConfig;
use super::simulator::{
    FingertipContact, InitialState, SimState, Simulator, StepReport, TargetReport, WorldStatus,
};
use super::target_ramp::TargetRamp;
use super::world_builder::{build_world, WorldHandles};
use super::world_checks::{
    body_health, check_duration, hand_targets, handle_top_offset, initial_task_q, HANDLE_TOP,
};
use crate::error::{check_finite, Result};
use crate::model::hand_screwdriver::{HandScrewdriverModel, HAND_TASK_DOF};

/// The hand + screwdriver + table world. Implements [`Simulator`].
#[derive(Debug)]
pub struct HandWorld {
    model: HandScrewdriverModel,
    config: SimConfig,
    grasp: GraspClosingConfig,
    physics: Physics,
    handles: WorldHandles,
    ramp: TargetRamp,
    time_secs: f64,
    yaw: f64,
    status: WorldStatus,
}

impl HandWorld {
    /// A world at the nominal start (fingers at the default pose, not yet closed).
    pub fn new(
        model: HandScrewdriverModel,
        config: SimConfig,
        grasp: GraspClosingConfig,
    ) -> Result<Self> {
        config.validate()?;
        grasp.validate()?;
        let initial = InitialState::nominal();
        let q = initial.task_q();
        let (physics, handles) = build_world(&model, &config, &q)?;
        Ok(Self {
            model,
            config,
            grasp,
            physics,
            handles,
            ramp: TargetRamp::steady(initial.hand_q),
            time_secs: 0.0,
            yaw: initial.yaw,
            status: WorldStatus::Ok,
        })
    }

    /// The kinematic model the world was built from.
    pub fn model(&self) -> &HandScrewdriverModel {
        &self.model
    }

    /// The grasp settings.
    pub fn grasp_config(&self) -> &GraspClosingConfig {
        &self.grasp
    }

    /// The physics settings.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Every hand link in contact with the screwdriver or the table: (link index in the hand
    /// model, the other body's [`crate::segment`] id, normal force over the last step in N).
    /// [`Simulator::contacts`] reports only the fingertip spheres; this also shows a finger
    /// resting on a body with another of its links.
    pub fn link_contacts(&self) -> Vec<(usize, u16, f64)> {
        link_contacts(&self.physics)
    }

    /// `world_from_link` of hand link `link` as the engine has it (merged links included).
    pub fn hand_link_pose(&self, link: usize) -> Option<Isometry3<f64>> {
        let (body, body_from_link) = self.handles.link_bodies.get(link)?;
        self.physics
            .bodies
            .get(*body)
            .map(|b| b.position() * body_from_link)
    }

    /// Health after the last step.
    pub fn status(&self) -> WorldStatus {
        self.status
    }

    /// Applies an impulse (N s) at the screwdriver's handle top: a disturbance for tests and
    /// robustness experiments.
    pub fn push_object(&mut self, impulse: Vector3<f64>) -> Result<()> {
        check_finite("impulse", impulse.as_slice())?;
        if let Some(body) = self.physics.bodies.get_mut(self.handles.object_body) {
            let top = body.position() * Point3::new(0.0, 0.0, HANDLE_TOP);
            body.apply_impulse_at_point(impulse, top, true);
        }
        Ok(())
    }

    fn apply_targets(&mut self) {
        let targets = self.ramp.current();
        let gains = (
            self.config.joint_stiffness,
            self.config.joint_damping,
            self.config.max_joint_torque,
        );
        apply_pd_torques(
            &mut self.physics,
            &self.handles,
            &self.model,
            &targets,
            gains,
        );
    }

    fn physics_step(&mut self) {
        self.apply_targets();
        self.physics.step();
        self.time_secs += self.config.dt_secs;
        self.ramp.elapsed_secs += self.config.dt_secs;
        let (angles, _) = object_joints(&self.physics, &self.handles);
        self.yaw = unwrap_angle(self.yaw, angles[2]);
    }

    fn health(&self) -> WorldStatus {
        let bodies = self.physics.bodies.iter().map(|(_, body)| {
            let finite = body.linvel().iter().all(|v| v.is_finite());
            (body.position().translation.vector, finite)
        });
        body_health(&self.model, &self.config, bodies, self.handle_top_offset())
    }
}

impl Simulator for HandWorld {
    /// The joint targets the motors track at this instant (task order).
    fn commanded_targets(&self) -> [f64; HAND_TASK_DOF] {
        self.ramp.current()
    }

    /// Distance of the handle top from its upright position (m).
    fn handle_top_offset(&self) -> f64 {
        handle_top_offset(&self.model, &self.object_pose())
    }

    /// Every collider with its world pose and segmentation id, for the camera.
    fn render_primitives(&self) -> Vec<crate::camera::RenderPrimitive> {
        self.physics
            .colliders
            .iter()
            .map(|(_, c)| crate::camera::RenderPrimitive {
                shape: c.shared_shape().clone(),
                world_from_shape: *c.position(),
                segment: u16::try_from(c.user_data).unwrap_or(u16::MAX),
            })
            .collect()
    }

    fn joint_stiffness(&self) -> f64 {
        self.config.joint_stiffness
    }

    fn engine(&self) -> &'static str {
        "rapier"
    }

    fn reset(&mut self, initial: &InitialState) -> Result<SimState> {
        let q = initial_task_q(&self.model, initial)?;
        let (physics, handles) = build_world(&self.model, &self.config, &q)?;
        self.physics = physics;
        self.handles = handles;
        self.time_secs = 0.0;
        self.yaw = initial.yaw;
        self.status = WorldStatus::Ok;
        let mut start = [0.0; HAND_TASK_DOF];
        start.copy_from_slice(&q[..HAND_TASK_DOF]);
        self.ramp = TargetRamp::steady(start);
        let model = self.model.clone();
        let (grasp, stiffness) = (self.grasp, self.config.joint_stiffness);
        settle_grasp(self, &model, &grasp, stiffness, &q)?;
        self.time_secs = 0.0;
        Ok(self.state())
    }

    fn set_joint_targets(&mut self, targets: &[f64]) -> Result<TargetReport> {
        let (to, clamped) = hand_targets(&self.model, targets)?;
        self.ramp = self
            .ramp
            .towards(to, self.config.target_ramp_fraction.is_some());
        Ok(TargetReport {
            targets: to,
            clamped,
        })
    }

    fn step(&mut self, duration_secs: f64) -> Result<StepReport> {
        check_duration(duration_secs)?;
        if self.status == WorldStatus::Diverged {
            return Ok(StepReport {
                status: WorldStatus::Diverged,
                physics_steps: 0,
                handle_top_offset: f64::NAN,
                wall_secs: 0.0,
            });
        }
        let started = Instant::now();
        self.ramp
            .begin_step(self.config.target_ramp_fraction, duration_secs);
        let steps = (duration_secs / self.config.dt_secs).round() as usize;
        for _ in 0..steps {
            self.physics_step();
        }
        self.status = self.health();
        if self.status != WorldStatus::Ok {
            log::debug!(
                "rapier world after a {duration_secs} s step: {}",
                self.status
            );
        }
        Ok(StepReport {
            status: self.status,
            physics_steps: steps,
            handle_top_offset: self.handle_top_offset(),
            wall_secs: started.elapsed().as_secs_f64(),
        })
    }

    fn state(&self) -> SimState {
        let (q, q_dot) = task_vectors(
            finger_joints(&self.physics, &self.handles, &self.model),
            object_joints(&self.physics, &self.handles),
            self.yaw,
        );
        SimState {
            q,
            q_dot,
            time_secs: self.time_secs,
        }
    }

    fn contacts(&self) -> [FingertipContact; 3] {
        fingertip_contacts(&self.physics, &self.handles)
    }

    fn object_pose(&self) -> Isometry3<f64> {
        self.physics
            .bodies
            .get(self.handles.object_body)
            .map_or_else(Isometry3::identity, |b| *b.position())
    }
}
