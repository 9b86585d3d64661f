//! Everything one episode needs, loaded once from hand-sim's assets: the hand + screwdriver model, its
//! SDF composite (from the same URDF), and the simulator's configuration.

use std::path::{Path, PathBuf};
use std::sync::{Arc, OnceLock};

use hand_sim::{
    GraspClosingConfig, HandScrewdriverModel, HandWorld, SimConfig, Simulator, TaskLayout, TASK_DOF,
};
use sdf_contact::Composite;

use crate::engine::Engine;
use crate::error::{file_error, Result};
use crate::object_geometry::screwdriver_composite;
use crate::pose_tracker::TrackerRegistration;

/// The loaded task description, shared (read-only) by every episode.
#[derive(Debug, Clone)]
pub struct TaskAssets {
    /// Hand and screwdriver kinematics.
    pub model: HandScrewdriverModel,
    /// The screwdriver's SDF in its object frame.
    pub composite: Composite,
    /// The physics engine of [`TaskAssets::simulator`] (default: rapier).
    pub engine: Engine,
    /// rapier's physics settings.
    pub sim: SimConfig,
    /// MuJoCo's physics settings.
    #[cfg(feature = "mujoco")]
    pub mujoco: hand_sim::MujocoConfig,
    /// Initial-state and grasp-closing settings.
    pub grasp: GraspClosingConfig,
    /// Where the URDFs were read from.
    pub dir: PathBuf,
    /// The pose tracker's registration pipelines, prepared at first use and shared.
    registration: OnceLock<Arc<TrackerRegistration>>,
}

impl TaskAssets {
    /// Where the URDFs are read from by default: hand-sim's
    /// [`HandScrewdriverModel::default_assets_dir`] (the directory in `HAND_SIM_ASSETS`, else
    /// hand-sim's packaged `assets/`).
    pub fn default_dir() -> PathBuf {
        HandScrewdriverModel::default_assets_dir()
    }

    /// Loads the URDFs from `dir`; `Err` naming the file that is missing or wrong.
    pub fn load(dir: &Path) -> Result<Self> {
        for file in ["allegro_right.urdf", "screwdriver.urdf"] {
            let path = dir.join(file);
            if !path.is_file() {
                return Err(file_error(&path, "missing asset"));
            }
        }
        let model = HandScrewdriverModel::load(dir)?;
        let composite = screwdriver_composite(&model.screwdriver)?;
        Ok(Self {
            model,
            composite,
            engine: Engine::default(),
            sim: SimConfig::default(),
            #[cfg(feature = "mujoco")]
            mujoco: hand_sim::MujocoConfig::default(),
            grasp: GraspClosingConfig::default(),
            dir: dir.to_path_buf(),
            registration: OnceLock::new(),
        })
    }

    /// The pose tracker's registration pipelines over the screwdriver's model cloud, built
    /// at the first call (about 0.6 s) and shared by every episode after.
    pub fn registration(&self) -> Result<Arc<TrackerRegistration>> {
        if let Some(r) = self.registration.get() {
            return Ok(r.clone());
        }
        let built = Arc::new(TrackerRegistration::new(&self.composite)?);
        // Two threads may race to build it: the copies are equal, either is kept.
        Ok(self.registration.get_or_init(|| built).clone())
    }

    /// The same assets with worlds on `engine`; `Err` saying how to build with it when this
    /// build lacks it.
    pub fn with_engine(mut self, engine: Engine) -> Result<Self> {
        engine.check_built()?;
        self.engine = engine;
        Ok(self)
    }

    /// A fresh world on [`TaskAssets::engine`].
    pub fn simulator(&self) -> Result<Box<dyn Simulator>> {
        match self.engine {
            Engine::Rapier => Ok(Box::new(self.world()?)),
            #[cfg(feature = "mujoco")]
            Engine::Mujoco => Ok(Box::new(hand_sim::MujocoWorld::new(
                self.model.clone(),
                self.mujoco.clone(),
                self.grasp,
            )?)),
            #[cfg(not(feature = "mujoco"))]
            Engine::Mujoco => Err(Engine::Mujoco.not_built()),
        }
    }

    /// The fingers' PD stiffness of [`TaskAssets::engine`]'s world (N m/rad): the planners
    /// and the experts turn fingertip forces into joint targets through it.
    pub fn joint_stiffness(&self) -> f64 {
        match self.engine {
            #[cfg(feature = "mujoco")]
            Engine::Mujoco => self.mujoco.sim.joint_stiffness,
            _ => self.sim.joint_stiffness,
        }
    }

    /// A fresh rapier world (whatever [`TaskAssets::engine`] is).
    pub fn world(&self) -> Result<HandWorld> {
        Ok(HandWorld::new(
            self.model.clone(),
            self.sim.clone(),
            self.grasp,
        )?)
    }
}

/// The planner's view of a state: yaw shifted by a multiple of pi (the screwdriver is
/// symmetric under a half turn) by `yaw_shift`, and the unobservable cap angle set to 0.
pub fn canonical_state(q: &[f64; TASK_DOF], yaw_shift: f64) -> [f64; TASK_DOF] {
    let mut out = *q;
    out[TaskLayout::YAW] += yaw_shift;
    out[TaskLayout::CAP] = 0.0;
    out
}

/// The multiple of pi that brings `yaw` into (-pi/2, pi/2].
pub fn half_turn_shift(yaw: f64) -> f64 {
    let pi = std::f64::consts::PI;
    -(yaw / pi).round() * pi
}
