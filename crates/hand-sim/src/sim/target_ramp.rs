//! The linear ramp of joint targets from one action to the next, shared by both engines.

use crate::model::hand_screwdriver::HAND_TASK_DOF;

/// Linear ramp of the joint targets from one action to the next.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TargetRamp {
    pub(crate) from: [f64; HAND_TASK_DOF],
    pub(crate) to: [f64; HAND_TASK_DOF],
    pub(crate) elapsed_secs: f64,
    /// Set when the next `step` starts: the ramp's length.
    pub(crate) duration_secs: Option<f64>,
}

impl TargetRamp {
    /// Targets held where they are.
    pub(crate) fn steady(targets: [f64; HAND_TASK_DOF]) -> Self {
        Self {
            from: targets,
            to: targets,
            elapsed_secs: 0.0,
            duration_secs: Some(0.0),
        }
    }

    /// A ramp from the targets in force now to `to`; with `ramped` false it jumps.
    pub(crate) fn towards(&self, to: [f64; HAND_TASK_DOF], ramped: bool) -> Self {
        Self {
            from: self.current(),
            to,
            elapsed_secs: 0.0,
            duration_secs: if ramped { None } else { Some(0.0) },
        }
    }

    /// Fixes the ramp's length at the start of a step of `duration_secs`: `fraction` of it.
    pub(crate) fn begin_step(&mut self, fraction: Option<f64>, duration_secs: f64) {
        if self.duration_secs.is_none() {
            self.duration_secs = Some(fraction.unwrap_or(0.0) * duration_secs);
        }
    }

    /// The targets in force at this instant.
    pub(crate) fn current(&self) -> [f64; HAND_TASK_DOF] {
        let s = match self.duration_secs {
            Some(d) if d > 0.0 => (self.elapsed_secs / d).min(1.0),
            Some(_) => 1.0,
            None => 0.0,
        };
        std::array::from_fn(|i| self.from[i] + (self.to[i] - self.from[i]) * s)
    }
}
