//! A step's record from what the loop saw before the step and the world after it.

use hand_sim::{SimState, Simulator, TaskLayout, WorldStatus, HAND_TASK_DOF, TASK_DOF};

use crate::contact_mode::ContactMode;
use crate::pose_tracker::{nearest_branch, Observation};
use crate::record::{StageMs, StepRecord};

/// What the correction reported of itself, for the record.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Diagnostics {
    /// The grasp LP's margin, where the method solves one.
    pub lp_eta: Option<f64>,
    /// The projection's iterations and final max |SDF|, where the method projects.
    pub projection: Option<(usize, f64)>,
}

/// q from the joint encoders and the estimated pose (cap unobservable: 0).
pub fn measured_state(state: &SimState, obs: &Observation) -> [f64; TASK_DOF] {
    let mut q = state.q;
    q[TaskLayout::ROLL] = obs.rpy[0];
    q[TaskLayout::PITCH] = obs.rpy[1];
    q[TaskLayout::YAW] = obs.rpy[2];
    q[TaskLayout::CAP] = 0.0;
    q
}

/// The step's record from the truth and observation before it and the world after it
/// (stage times zero, stage 0 and the turn's mode: the loop fills them in).
pub fn step_record(
    step: usize,
    (before, obs): (&SimState, &Observation),
    world: &dyn Simulator,
    status: WorldStatus,
    diagnostics: Diagnostics,
) -> StepRecord {
    let after = world.state();
    let truth = [
        before.q[TaskLayout::ROLL],
        before.q[TaskLayout::PITCH],
        before.q[TaskLayout::YAW],
    ];
    let half = std::f64::consts::FRAC_PI_2;
    let yaw_error = obs.rpy[2] - nearest_branch(truth[2], obs.rpy[2], 2);
    StepRecord {
        step,
        truth_rpy: truth,
        estimate_rpy: obs.rpy,
        yaw_error: yaw_error.clamp(-half, half),
        yaw_change: after.q[TaskLayout::YAW] - before.q[TaskLayout::YAW],
        contacts_held: world.contacts().map(|c| c.in_contact),
        normal_forces: world.contacts().map(|c| c.normal_force),
        dropped: status.ends_episode(),
        world_status: (status != WorldStatus::Ok).then(|| status.name().to_string()),
        handle_top_offset: world.handle_top_offset(),
        hand_q: after.q[..HAND_TASK_DOF].to_vec(),
        lp_eta: diagnostics.lp_eta,
        projection: diagnostics.projection,
        fitness: obs.estimate.fitness,
        ms: StageMs::default(),
        stage: 0,
        mode: ContactMode::TURN,
        landing_error_m: None,
    }
}
