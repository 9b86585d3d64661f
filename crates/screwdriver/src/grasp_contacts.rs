//! Grasp contacts for the LP, from the simulator's contact report or from kinematics + SDF.

use grasp_lp::{Contact, Grasp};
use hand_sim::FingertipContact;
use nalgebra::Point3;

use crate::hand_contact_model::FingertipGap;

/// The LP's contacts from a contact report: the fingertips touching the screwdriver, with the
/// inward normal (the direction a finger pushes). `None` if no fingertip touches.
pub fn grasp_from_report(
    report: &[FingertipContact; 3],
    reference_point: Point3<f64>,
) -> Option<Grasp> {
    let contacts: Vec<Contact> = report
        .iter()
        .filter(|c| c.in_contact && c.world_normal.norm() > 0.5)
        .map(|c| Contact {
            position: c.world_point,
            normal: -c.world_normal,
        })
        .collect();
    (!contacts.is_empty()).then(|| Grasp::new(contacts, reference_point))
}

/// The LP's contacts from forward kinematics and the SDF: every fingertip within `max_gap` of
/// the surface, at its nearest point with the SDF's inward normal. `None` if none is that close.
pub fn grasp_from_gaps(
    gaps: &[FingertipGap; 3],
    max_gap: f64,
    reference_point: Point3<f64>,
) -> Option<Grasp> {
    let contacts: Vec<Contact> = gaps
        .iter()
        .filter(|g| g.gap < max_gap)
        .map(|g| Contact {
            position: g.contact_point,
            normal: -g.outward_normal,
        })
        .collect();
    (!contacts.is_empty()).then(|| Grasp::new(contacts, reference_point))
}
