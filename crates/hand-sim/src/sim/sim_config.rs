//! Parameters of the physics world, with the values our engine needs to behave like the
//! reference setup (REFERENCE.md); where they differ from the reference, the field says why.

use crate::error::{HandSimError, Result};

/// Settings of [`crate::HandWorld`]. SI units unless a name says otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct SimConfig {
    /// Physics time step (default: 1/500 s; rapier holds the grasp at 500 Hz with 4 solver
    /// iterations, where the reference's 60 Hz would need far more).
    pub dt_secs: f64,
    /// Solver iterations per step (default: 4).
    pub solver_iterations: usize,
    /// Contact constraint natural frequency (default: 100 Hz).
    pub contact_natural_frequency: f64,
    /// Coulomb friction coefficient of every shape (default: 2.5, the reference simulator's).
    pub friction: f64,
    /// Joint PD stiffness of the fingers (default: 30 N m/rad. The reference's 3.0 in its
    /// engine's units is too soft here: with it a held screwdriver spins about 0.3 rad/s under
    /// the fingers' contact forces; 10 and 30 both hold, 30 turns farther in a scripted turn.)
    pub joint_stiffness: f64,
    /// Joint PD damping of the fingers (default: 0.1 N m s/rad. PD runs as explicit torques;
    /// in contact, 0.3 already makes the grasp unstable (the screwdriver is flung out of the
    /// workspace within 12 s), so the reference's 1.0 cannot be used.)
    pub joint_damping: f64,
    /// Rotor inertia added about each finger joint's axis (default: 0.001 kg m^2, the
    /// reference's armature; it dominates the links' own inertia and keeps the chain stable).
    pub joint_armature: f64,
    /// Inertia added to each finger link about the directions perpendicular to its joint's
    /// axis (default: 0.001 kg m^2, as the armature). It leaves the joint's own dynamics
    /// alone: the joint takes those directions away. It conditions rapier's iterative joint
    /// solve: a light link with the armature only along its axis let the joints give under
    /// grip, which moved a settled grasp's thumb tip off forward kinematics of the measured
    /// joints (docs/ARCHITECTURE.md, "The physics world").
    pub joint_off_axis_inertia: f64,
    /// Largest joint torque (default: 10 N m, the Allegro's effort limit).
    pub max_joint_torque: f64,
    /// Viscous damping of the screwdriver's roll and pitch about the tip (default: 2.5 N m s/rad).
    pub object_tilt_damping: f64,
    /// Viscous damping of the screwdriver's yaw (default: 0.1 N m s/rad).
    pub object_yaw_damping: f64,
    /// Gravity along world z (default: -9.81 m/s^2).
    pub gravity_z: f64,
    /// Whether the hand's links feel gravity (default: false: the hand is gravity-compensated,
    /// as the Allegro's own controller does).
    pub hand_gravity: bool,
    /// Fraction of an action's duration over which targets ramp linearly from the previous
    /// targets (default: Some(0.75), the reference planners' "gradual control"); None jumps.
    pub target_ramp_fraction: Option<f64>,
    /// Handle-top displacement from nominal that marks a dropped or tipped screwdriver
    /// (default: 0.02 m).
    pub drop_threshold: f64,
    /// A body farther than this from the screwdriver's tip has left the workspace (default: 1 m).
    pub workspace_radius: f64,
    /// Whether the box of each finger's distal link collides with the screwdriver (default:
    /// false; it always collides with the table). The fingertip sphere is then each finger's
    /// only contact surface with the object, as in the planners' contact models. With the
    /// box on, in the reference default pose the box's back corner digs into the cap top and
    /// carries the index's load (15.1 N, the tip 0 N), because the sphere that stands in for
    /// the real sensor-covered fingertip leaves the 16 mm between the box's end and the
    /// sphere uncovered.
    pub distal_links_touch_object: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            dt_secs: 1.0 / 500.0,
            solver_iterations: 4,
            contact_natural_frequency: 100.0,
            friction: 2.5,
            joint_stiffness: 30.0,
            joint_damping: 0.1,
            joint_armature: 0.001,
            joint_off_axis_inertia: 0.001,
            max_joint_torque: 10.0,
            object_tilt_damping: 2.5,
            object_yaw_damping: 0.1,
            gravity_z: -9.81,
            hand_gravity: false,
            target_ramp_fraction: Some(0.75),
            drop_threshold: 0.02,
            workspace_radius: 1.0,
            distal_links_touch_object: false,
        }
    }
}

impl SimConfig {
    /// Checks every field once; [`crate::HandWorld::new`] calls it.
    pub fn validate(&self) -> Result<()> {
        let positive = |what: &'static str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(HandSimError::InvalidParameter {
                    what,
                    value: v,
                    reason: "must be positive and finite",
                })
            }
        };
        let non_negative = |what: &'static str, v: f64| {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(HandSimError::InvalidParameter {
                    what,
                    value: v,
                    reason: "must be non-negative and finite",
                })
            }
        };
        positive("dt_secs", self.dt_secs)?;
        if self.dt_secs > 0.05 {
            return Err(HandSimError::InvalidParameter {
                what: "dt_secs",
                value: self.dt_secs,
                reason: "above 0.05 s the hand's joints are unstable",
            });
        }
        if self.solver_iterations == 0 {
            return Err(HandSimError::InvalidParameter {
                what: "solver_iterations",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        positive("contact_natural_frequency", self.contact_natural_frequency)?;
        non_negative("friction", self.friction)?;
        positive("joint_stiffness", self.joint_stiffness)?;
        non_negative("joint_damping", self.joint_damping)?;
        positive("max_joint_torque", self.max_joint_torque)?;
        non_negative("joint_armature", self.joint_armature)?;
        non_negative("joint_off_axis_inertia", self.joint_off_axis_inertia)?;
        non_negative("object_tilt_damping", self.object_tilt_damping)?;
        non_negative("object_yaw_damping", self.object_yaw_damping)?;
        if !self.gravity_z.is_finite() {
            return Err(HandSimError::InvalidParameter {
                what: "gravity_z",
                value: self.gravity_z,
                reason: "must be finite",
            });
        }
        if let Some(r) = self.target_ramp_fraction {
            if !(r > 0.0 && r <= 1.0) {
                return Err(HandSimError::InvalidParameter {
                    what: "target_ramp_fraction",
                    value: r,
                    reason: "must lie in (0, 1]",
                });
            }
        }
        positive("drop_threshold", self.drop_threshold)?;
        positive("workspace_radius", self.workspace_radius)
    }
}
