//! `MujocoWorld`: the same hand, screwdriver and table as [`crate::HandWorld`], on MuJoCo 3.17
//! through `mujoco-rs` (cargo feature `mujoco`, off by default).
//!
//! The scene is written as MJCF from the parsed URDFs (`sim/mujoco/mjcf.rs`); the fingers
//! are driven by MuJoCo position actuators ([`MujocoConfig`]: rapier's stiffness, the
//! reference's damping); the depth camera is the crate's ray-cast camera on MuJoCo's geom
//! poses ([`Simulator::render_primitives`]), so perception sees the same kind of image on both
//! engines. MuJoCo's warnings (a bad acceleration, which makes MuJoCo reset its state, or a
//! full contact or constraint buffer) become [`WorldStatus::Warned`].
//!
//! The shared library must be MuJoCo 3.17.0: `crates/hand-sim/tools/fetch_mujoco.sh` fetches it.

mod config;
mod mjcf;
mod readout;

use std::sync::Arc;
use std::time::Instant;

use mujoco_rs::prelude::*;
use nalgebra::Isometry3;

pub use config::MujocoConfig;

use super::grasp_closing::{settle_grasp, GraspClosingConfig};
use super::simulator::{
    EngineWarning, FingertipContact, InitialState, SimState, Simulator, StepReport, TargetReport,
    WorldStatus,
};
use super::target_ramp::TargetRamp;
use super::world_checks::{
    body_health, check_duration, hand_targets, handle_top_offset, initial_task_q,
};
use crate::error::{HandSimError, Result};
use crate::model::hand_screwdriver::{HandScrewdriverModel, HAND_TASK_DOF, TASK_DOF};
use readout::{Addresses, WarningCounts};

/// The MuJoCo version the feature is built and checked against.
pub const MUJOCO_VERSION: &str = "3.17.";

/// The hand + screwdriver + table world on MuJoCo. Implements [`Simulator`].
pub struct MujocoWorld {
    model: HandScrewdriverModel,
    config: MujocoConfig,
    grasp: GraspClosingConfig,
    data: MjData<Arc<MjModel>>,
    addresses: Addresses,
    ramp: TargetRamp,
    time_secs: f64,
    status: WorldStatus,
    warnings: WarningCounts,
}

impl std::fmt::Debug for MujocoWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MujocoWorld")
            .field("config", &self.config)
            .field("time_secs", &self.time_secs)
            .field("status", &self.status)
            .finish_non_exhaustive()
    }
}

/// `Err` unless the loaded shared library is MuJoCo 3.17.x.
pub fn check_library_version() -> Result<()> {
    let linked = mujoco_rs::mujoco_version();
    if linked.starts_with(MUJOCO_VERSION) {
        Ok(())
    } else {
        Err(HandSimError::Engine {
            engine: "mujoco",
            message: format!(
                "the shared library is MuJoCo {linked}; hand-sim needs {MUJOCO_VERSION}: run \
                 `eval \"$(crates/hand-sim/tools/fetch_mujoco.sh)\"` and rebuild"
            ),
        })
    }
}

impl MujocoWorld {
    /// A world at the nominal start (fingers at the default pose, not yet closed). `Err` when
    /// a setting is invalid, the library is not MuJoCo 3.17, or MuJoCo rejects the scene.
    pub fn new(
        model: HandScrewdriverModel,
        config: MujocoConfig,
        grasp: GraspClosingConfig,
    ) -> Result<Self> {
        config.validate()?;
        grasp.validate()?;
        check_library_version()?;
        let scene = mjcf::scene(&model, &config);
        let mj = MjModel::from_xml_string(&scene.xml).map_err(|e| HandSimError::Engine {
            engine: "mujoco",
            message: format!("MuJoCo rejected the scene: {e}"),
        })?;
        let mj = Arc::new(mj);
        let addresses = Addresses::resolve(&mj, &scene)?;
        let data = MjData::new(mj);
        let initial = InitialState::nominal();
        let mut world = Self {
            model,
            config,
            grasp,
            data,
            addresses,
            ramp: TargetRamp::steady(initial.hand_q),
            time_secs: 0.0,
            status: WorldStatus::Ok,
            warnings: WarningCounts::default(),
        };
        world.place(&initial.task_q());
        Ok(world)
    }

    /// The kinematic model the world was built from.
    pub fn model(&self) -> &HandScrewdriverModel {
        &self.model
    }

    /// The settings.
    pub fn config(&self) -> &MujocoConfig {
        &self.config
    }

    /// The grasp settings.
    pub fn grasp_config(&self) -> &GraspClosingConfig {
        &self.grasp
    }

    /// Every contact MuJoCo reports now: the two geoms' names and the signed distance (m).
    pub fn engine_contacts(&self) -> Vec<(String, String, f64)> {
        let mj = self.data.model();
        let name = |g: i32| {
            usize::try_from(g)
                .ok()
                .and_then(|g| mj.id_to_name(MjtObjBase::mjOBJ_GEOM, g))
                .unwrap_or("?")
                .to_owned()
        };
        self.data
            .contact()
            .iter()
            .map(|c| (name(c.geom1), name(c.geom2), c.dist))
            .collect()
    }

    /// The MJCF text of the scene (for inspection: it is what MuJoCo compiled).
    pub fn scene_xml(&self) -> String {
        mjcf::scene(&self.model, &self.config).xml
    }

    /// Sets the state to task configuration `q` at rest and recomputes the kinematics.
    fn place(&mut self, q: &[f64; TASK_DOF]) {
        self.data.reset();
        let a = &self.addresses;
        {
            let qpos = self.data.qpos_mut();
            for (t, &adr) in a.hand_qpos.iter().enumerate() {
                qpos[adr] = q[t];
            }
            for (k, &adr) in a.object_qpos.iter().enumerate() {
                qpos[adr] = q[HAND_TASK_DOF + k];
            }
        }
        let targets: [f64; HAND_TASK_DOF] = std::array::from_fn(|t| q[t]);
        self.write_ctrl(&targets);
        self.data.forward();
        self.time_secs = 0.0;
        self.status = WorldStatus::Ok;
        self.warnings = WarningCounts::read(&self.data);
        self.ramp = TargetRamp::steady(targets);
    }

    fn write_ctrl(&mut self, targets: &[f64; HAND_TASK_DOF]) {
        let actuators = self.addresses.actuators;
        let ctrl = self.data.ctrl_mut();
        for (t, &u) in actuators.iter().enumerate() {
            ctrl[u] = targets[t];
        }
    }

    fn physics_step(&mut self) {
        let targets = self.ramp.current();
        self.write_ctrl(&targets);
        self.data.step();
        self.time_secs += self.config.sim.dt_secs;
        self.ramp.elapsed_secs += self.config.sim.dt_secs;
    }

    /// The most severe warning MuJoCo raised since the last call (its counters are cheap to
    /// read, so this runs after every physics step).
    fn new_warning(&mut self) -> Option<EngineWarning> {
        let now = WarningCounts::read(&self.data);
        let warned = now.new_since(&self.warnings);
        self.warnings = now;
        warned
    }

    /// Diverged, left the workspace, dropped or ok, from the bodies' positions.
    fn body_status(&self) -> WorldStatus {
        // Body 0 is MuJoCo's world body, at the origin.
        let bodies = self
            .data
            .xpos()
            .iter()
            .skip(1)
            .map(|p| (nalgebra::Vector3::from(*p), true));
        body_health(
            &self.model,
            &self.config.sim,
            bodies,
            self.handle_top_offset(),
        )
    }
}

impl Simulator for MujocoWorld {
    fn reset(&mut self, initial: &InitialState) -> Result<SimState> {
        let q = initial_task_q(&self.model, initial)?;
        self.place(&q);
        let model = self.model.clone();
        let (grasp, stiffness) = (self.grasp, self.config.sim.joint_stiffness);
        settle_grasp(self, &model, &grasp, stiffness, &q)?;
        self.time_secs = 0.0;
        Ok(self.state())
    }

    fn set_joint_targets(&mut self, targets: &[f64]) -> Result<TargetReport> {
        let (to, clamped) = hand_targets(&self.model, targets)?;
        self.ramp = self
            .ramp
            .towards(to, self.config.sim.target_ramp_fraction.is_some());
        Ok(TargetReport {
            targets: to,
            clamped,
        })
    }

    fn step(&mut self, duration_secs: f64) -> Result<StepReport> {
        check_duration(duration_secs)?;
        if matches!(
            self.status,
            WorldStatus::Diverged | WorldStatus::Warned(EngineWarning::Unstable)
        ) {
            return Ok(StepReport {
                status: self.status,
                physics_steps: 0,
                handle_top_offset: f64::NAN,
                wall_secs: 0.0,
            });
        }
        let started = Instant::now();
        self.ramp
            .begin_step(self.config.sim.target_ramp_fraction, duration_secs);
        let steps = (duration_secs / self.config.sim.dt_secs).round() as usize;
        // A warning is kept for the step's report; instability ends the step at once.
        let (mut warned, mut taken) = (None, 0);
        while taken < steps {
            self.physics_step();
            taken += 1;
            if let Some(w) = self.new_warning() {
                warned = Some(w);
                if w == EngineWarning::Unstable {
                    break;
                }
            }
        }
        self.status = match (warned, self.body_status()) {
            (Some(EngineWarning::Unstable), _) => WorldStatus::Warned(EngineWarning::Unstable),
            (Some(w), WorldStatus::Ok) => WorldStatus::Warned(w),
            (_, body) => body,
        };
        Ok(StepReport {
            status: self.status,
            physics_steps: taken,
            handle_top_offset: self.handle_top_offset(),
            wall_secs: started.elapsed().as_secs_f64(),
        })
    }

    fn state(&self) -> SimState {
        let (q, q_dot) = readout::task_vectors(&self.data, &self.addresses);
        SimState {
            q,
            q_dot,
            time_secs: self.time_secs,
        }
    }

    fn contacts(&self) -> [FingertipContact; 3] {
        readout::fingertip_contacts(&self.data, &self.addresses)
    }

    fn object_pose(&self) -> Isometry3<f64> {
        readout::body_pose(&self.data, self.addresses.object_body)
    }

    fn commanded_targets(&self) -> [f64; HAND_TASK_DOF] {
        self.ramp.current()
    }

    fn handle_top_offset(&self) -> f64 {
        handle_top_offset(&self.model, &self.object_pose())
    }

    fn render_primitives(&self) -> Vec<crate::camera::RenderPrimitive> {
        readout::render_primitives(&self.data, &self.addresses)
    }

    fn joint_stiffness(&self) -> f64 {
        self.config.sim.joint_stiffness
    }

    fn engine(&self) -> &'static str {
        "mujoco"
    }
}
