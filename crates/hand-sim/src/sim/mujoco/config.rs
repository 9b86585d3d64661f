//! Settings of [`super::MujocoWorld`].

use crate::error::{HandSimError, Result};
use crate::sim::sim_config::SimConfig;

/// Settings of the MuJoCo world. SI units unless a name says otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct MujocoConfig {
    /// The settings both engines share (time step, friction, PD gains, damping of the tip's
    /// hinges, gravity, ramp, drop test), as position actuators. Default: [`SimConfig::default`]
    /// (stiffness 30 N m/rad, as rapier's world) with the reference's damping, 1.0 N m s/rad,
    /// which MuJoCo's implicit integration of the actuator's damping holds stably. The
    /// reference's stiffness 3.0 lets the held screwdriver creep (see docs/RESULTS.md, "Two
    /// engines"). `solver_iterations` is unused (see [`MujocoConfig::solver_iterations`]).
    pub sim: SimConfig,
    /// Whether the hand's links collide with each other, parent and child excepted (default:
    /// true).
    pub finger_self_collision: bool,
    /// Iterations of MuJoCo's Newton solver (default: 50, MuJoCo's own).
    pub solver_iterations: usize,
    /// Elliptic friction cones instead of pyramidal ones (default: true; MuJoCo recommends
    /// them for grasping).
    pub elliptic_cones: bool,
    /// Contact dimensionality: 3 is sliding friction, 4 adds torsional friction (default: 3,
    /// as rapier's point contacts).
    pub condim: u32,
    /// Ratio of frictional to normal constraint impedance (default: 10; MuJoCo's own 1 lets
    /// sticking fingertips creep, and MuJoCo's documentation suggests raising it for grasps).
    pub impratio: f64,
    /// Time constant of the contacts' spring-damper (`solref`, s; default: 0.02, MuJoCo's
    /// own; at least twice the time step).
    pub contact_time_constant: f64,
    /// Iterations of MuJoCo's no-slip post-pass, which removes the soft model's creep at
    /// sticking contacts (default: 5; MuJoCo's own is 0, off).
    pub noslip_iterations: usize,
    /// Size of MuJoCo's arena, which holds contacts and constraints (default: 16 MB).
    pub arena_megabytes: usize,
}

impl Default for MujocoConfig {
    fn default() -> Self {
        Self {
            sim: SimConfig {
                joint_damping: 1.0,
                ..SimConfig::default()
            },
            finger_self_collision: true,
            solver_iterations: 50,
            elliptic_cones: true,
            condim: 3,
            impratio: 10.0,
            contact_time_constant: 0.02,
            noslip_iterations: 5,
            arena_megabytes: 16,
        }
    }
}

impl MujocoConfig {
    /// Checks every field once; [`super::MujocoWorld::new`] calls it.
    pub fn validate(&self) -> Result<()> {
        self.sim.validate()?;
        if self.solver_iterations == 0 {
            return Err(HandSimError::InvalidParameter {
                what: "solver_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if ![1, 3, 4, 6].contains(&self.condim) {
            return Err(HandSimError::InvalidParameter {
                what: "condim",
                value: f64::from(self.condim),
                reason: "must be 1, 3, 4 or 6",
            });
        }
        if !(self.impratio >= 1.0 && self.impratio.is_finite()) {
            return Err(HandSimError::InvalidParameter {
                what: "impratio",
                value: self.impratio,
                reason: "must be finite and at least 1",
            });
        }
        if !(self.contact_time_constant >= 2.0 * self.sim.dt_secs
            && self.contact_time_constant.is_finite())
        {
            return Err(HandSimError::InvalidParameter {
                what: "contact_time_constant",
                value: self.contact_time_constant,
                reason: "must be finite and at least twice dt_secs",
            });
        }
        if self.arena_megabytes == 0 {
            return Err(HandSimError::InvalidParameter {
                what: "arena_megabytes",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        Ok(())
    }
}
