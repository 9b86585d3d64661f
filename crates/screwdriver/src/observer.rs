//! The loop's hook: what it shows an observer at each control update ([`ControlUpdate`]), the
//! observer trait ([`StepObserver`]; the demo collector, and the harness's video and rerun
//! recording implement it), the observer that does nothing and a list of observers.

use hand_sim::Simulator;
use nalgebra::{Isometry3, Point3};
use perception_icp::PointCloud;

use crate::error::Result;
use crate::methods::Corrected;
use crate::plan::Plan;
use crate::record::StepRecord;
use crate::task::Stage;

/// What the loop shows an observer at each control update, before the command is executed.
pub struct ControlUpdate<'a> {
    /// The update's index in the episode (0-based).
    pub step: usize,
    /// The stage's index in the episode's schedule.
    pub stage_index: usize,
    /// The stage.
    pub stage: &'a Stage,
    /// The step's index within its stage (0-based).
    pub t: usize,
    /// The world, as the camera saw it for this update.
    pub world: &'a dyn Simulator,
    /// The estimated pose of the screwdriver (world from object; its axis is the object's z).
    pub estimate: Isometry3<f64>,
    /// The fingertip positions of the plan's next state (world frame, m), for methods that
    /// follow a plan.
    pub planned_tips: Option<[Point3<f64>; 3]>,
    /// The segmented cloud the estimate was registered from (world frame, m).
    pub cloud: &'a PointCloud,
    /// The stage's plan, for methods that follow one.
    pub plan: Option<&'a Plan>,
    /// What the method commands for the step, and what it reported (the LP's forces for
    /// LP + DS among it).
    pub corrected: &'a Corrected,
}

impl std::fmt::Debug for ControlUpdate<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControlUpdate")
            .field("step", &self.step)
            .field("stage_index", &self.stage_index)
            .field("t", &self.t)
            .field("engine", &self.world.engine())
            .field("estimate", &self.estimate)
            .field("planned_tips", &self.planned_tips)
            .field("cloud_points", &self.cloud.len())
            .field("plan", &self.plan.map(|p| p.candidate))
            .field("lp_forces", &self.corrected.lp_forces)
            .finish()
    }
}

/// Called by the loop at each control update.
pub trait StepObserver {
    /// Sees one update; an `Err` ends the episode with it.
    fn on_control_update(&mut self, update: &ControlUpdate<'_>) -> Result<()>;

    /// Sees the step's record once the command was executed, and the world after the step
    /// (default: nothing); an `Err` ends the episode with it.
    fn on_step_recorded(&mut self, _record: &StepRecord, _world: &dyn Simulator) -> Result<()> {
        Ok(())
    }

    /// Whether the loop should build updates for it at all (default true; [`NoObserver`]
    /// says false, so a plain episode computes no planned fingertips).
    fn observes(&self) -> bool {
        true
    }
}

/// The observer that does nothing (the loop's default).
#[derive(Debug, Default, Clone, Copy)]
pub struct NoObserver;

impl StepObserver for NoObserver {
    fn on_control_update(&mut self, _update: &ControlUpdate<'_>) -> Result<()> {
        Ok(())
    }

    fn observes(&self) -> bool {
        false
    }
}

/// Several observers, each shown every update in turn (`run --video` with `--rerun`).
#[derive(Default)]
pub struct ObserverList<'a>(pub Vec<&'a mut dyn StepObserver>);

impl std::fmt::Debug for ObserverList<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ObserverList")
            .field("observers", &self.0.len())
            .finish()
    }
}

impl StepObserver for ObserverList<'_> {
    fn on_control_update(&mut self, update: &ControlUpdate<'_>) -> Result<()> {
        self.0
            .iter_mut()
            .try_for_each(|o| o.on_control_update(update))
    }

    fn on_step_recorded(&mut self, record: &StepRecord, world: &dyn Simulator) -> Result<()> {
        self.0
            .iter_mut()
            .try_for_each(|o| o.on_step_recorded(record, world))
    }

    fn observes(&self) -> bool {
        self.0.iter().any(|o| o.observes())
    }
}
