//! Regrasps: the lifted fingertips go back to their start-of-episode contacts in the
//! screwdriver's frame with the yaw taken out, in three steps (lift, move over, place), while
//! the fingertips the contact mode holds stick.

use hand_sim::{HandScrewdriverModel, TaskLayout, TASK_DOF};
use nalgebra::{Isometry3, Point3, Vector3};

use crate::contact_mode::ContactMode;
use crate::error::Result;
use crate::expert::FingerGoal;
use crate::hand_contact_model::HandContactModel;

/// How far the middle's and the thumb's fingertip centres leave the handle along its outward
/// normal in a regrasp (m; 15 mm, about one fingertip radius, 13.6 mm): far enough that
/// moving round the handle by the turn's share (about 0.3 rad at the 33 mm fingertip-centre
/// radius, a 10 mm chord) cannot graze it.
pub const LIFT_M: f64 = 0.015;

/// How far the index's fingertip leaves the cap (m; 3 mm). The index on the cap barely
/// moves round in a turn, and it cannot reach 15 mm above the cap at the end of a turn: the
/// IK stops 4 mm short and the fingertip drags across the cap as it lifts, tipping the
/// handle towards the thumb (docs/RESULTS.md, "Quarter turn").
pub const INDEX_LIFT_M: f64 = 0.003;

/// The lift of fingertip `f` (index, middle, thumb; m).
fn lift_of(f: usize) -> f64 {
    if f == 0 {
        INDEX_LIFT_M
    } else {
        LIFT_M
    }
}

/// The step of a regrasp ([`crate::REGRASP_STEPS`] of them, in this order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RegraspPhase {
    /// Off the surface by its lift ([`LIFT_M`], the index [`INDEX_LIFT_M`]) along the outward
    /// normal where the fingertip is now.
    Lift,
    /// To its lift outside the start-of-episode contact.
    MoveOver,
    /// Onto the start-of-episode contact, pressing with the grip force.
    Place,
}

impl RegraspPhase {
    /// The phase of step `k` of a regrasp (past the last: `Place`).
    pub fn of_step(k: usize) -> Self {
        match k {
            0 => RegraspPhase::Lift,
            1 => RegraspPhase::MoveOver,
            _ => RegraspPhase::Place,
        }
    }
}

/// The fingertips' contacts at the start of the episode, in the screwdriver's frame with its
/// yaw (and the cap) taken out: where a regrasp puts a lifted fingertip back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingertipHomes {
    /// Fingertip centres on the surface (yaw-free object frame, m).
    centres: [Point3<f64>; 3],
    /// Outward normals there (yaw-free object frame).
    normals: [Vector3<f64>; 3],
}

/// world_from_object at `q` with yaw and cap set to zero: the screwdriver's frame without the
/// turn (roll and pitch kept, so a tilted screwdriver carries the homes with it).
fn world_from_yaw_free(
    model: &HandScrewdriverModel,
    q: &[f64; TASK_DOF],
) -> Result<Isometry3<f64>> {
    let mut q0 = *q;
    q0[TaskLayout::YAW] = 0.0;
    q0[TaskLayout::CAP] = 0.0;
    Ok(model.world_from_object(&model.kinematics(&q0)?))
}

impl FingertipHomes {
    /// The contacts at `q` (the start of the episode), each fingertip put onto the surface
    /// along its normal.
    pub fn record(
        model: &HandScrewdriverModel,
        contacts: &HandContactModel<'_>,
        q: &[f64; TASK_DOF],
    ) -> Result<Self> {
        let frame_from_world = world_from_yaw_free(model, q)?.inverse();
        let gaps = contacts.gaps(q)?;
        Ok(Self {
            centres: gaps.map(|g| frame_from_world * (g.centre - g.outward_normal * g.gap)),
            normals: gaps.map(|g| frame_from_world * g.outward_normal),
        })
    }

    /// Each fingertip's goal at step `phase` of a regrasp in `mode` from state `q`: the held
    /// fingertips stick, the lifted ones go to their waypoint.
    pub fn goals(
        &self,
        model: &HandScrewdriverModel,
        contacts: &HandContactModel<'_>,
        q: &[f64; TASK_DOF],
        mode: ContactMode,
        phase: RegraspPhase,
    ) -> Result<[FingerGoal; 3]> {
        let world_from_frame = world_from_yaw_free(model, q)?;
        let now = contacts.gaps(q)?;
        let mut goals = [FingerGoal::Stick; 3];
        for f in 0..3 {
            if mode.in_contact[f] {
                continue;
            }
            let home = world_from_frame * self.centres[f];
            let normal = world_from_frame * self.normals[f];
            let on_surface = now[f].centre - now[f].outward_normal * now[f].gap;
            let lift = lift_of(f);
            goals[f] = match phase {
                RegraspPhase::Lift => FingerGoal::Move {
                    to: on_surface + now[f].outward_normal * lift,
                    press: false,
                },
                RegraspPhase::MoveOver => FingerGoal::Move {
                    to: home + normal * lift,
                    press: false,
                },
                RegraspPhase::Place => FingerGoal::Move {
                    to: home,
                    press: true,
                },
            };
        }
        Ok(goals)
    }

    /// The fingertip centre of `finger` at its home, in the world at state `q` (m).
    pub fn home_in_world(
        &self,
        model: &HandScrewdriverModel,
        q: &[f64; TASK_DOF],
        finger: usize,
    ) -> Result<Point3<f64>> {
        Ok(world_from_yaw_free(model, q)? * self.centres[finger.min(2)])
    }
}
