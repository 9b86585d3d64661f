//! Fingertip contacts from rapier's narrow phase.

use nalgebra::{Point3, Vector3};
use rapier3d_f64::prelude::*;

use super::physics::Physics;
use super::simulator::{segment, FingertipContact};
use super::world_builder::WorldHandles;
use crate::model::hand_screwdriver::Finger;

/// What each fingertip sphere touches on the screwdriver, with forces over the last step.
pub(crate) fn fingertip_contacts(
    physics: &Physics,
    handles: &WorldHandles,
) -> [FingertipContact; 3] {
    let inv_dt = physics.params.inv_dt();
    Finger::ALL.map(|finger| {
        let tip = handles.fingertip_colliders[finger.index()];
        let centre = physics.colliders.get(tip).map_or(Point3::origin(), |c| {
            Point3::from(c.position().translation.vector)
        });
        let mut report = FingertipContact::free(finger, centre);
        let mut weighted_point = Vector3::zeros();
        let mut weighted_normal = Vector3::zeros();
        let mut weight_sum = 0.0;
        let mut nearest = f64::INFINITY;
        for pair in physics.narrow_phase.contact_pairs_with(tip) {
            let tip_is_first = pair.collider1 == tip;
            let other = if tip_is_first {
                pair.collider2
            } else {
                pair.collider1
            };
            let Some(other) = physics.colliders.get(other) else {
                continue;
            };
            if other.user_data != u128::from(segment::SCREWDRIVER) {
                continue;
            }
            let Some(tip_collider) = physics.colliders.get(tip) else {
                continue;
            };
            for manifold in &pair.manifolds {
                // The manifold normal points from collider 1 to collider 2.
                let outward = if tip_is_first {
                    -manifold.data.normal
                } else {
                    manifold.data.normal
                };
                for point in &manifold.points {
                    nearest = nearest.min(point.dist);
                    let impulse = point.data.impulse;
                    let local = if tip_is_first {
                        point.local_p1
                    } else {
                        point.local_p2
                    };
                    let world = if tip_is_first {
                        tip_collider.position() * local
                    } else {
                        other.position() * local
                    };
                    let weight = impulse.max(1e-12);
                    weighted_point += world.coords * weight;
                    weighted_normal += outward * weight;
                    weight_sum += weight;
                    report.normal_force += impulse * inv_dt;
                    report.tangential_force += point.data.tangent_impulse.norm() * inv_dt;
                }
            }
        }
        if nearest < 5e-4 || report.normal_force > 1e-6 {
            report.in_contact = true;
            report.body = segment::SCREWDRIVER;
            let norm = weighted_normal.norm();
            if norm > 0.0 && weight_sum > 0.0 {
                report.world_normal = weighted_normal / norm;
                report.world_point = Point3::from(weighted_point / weight_sum);
            }
        }
        report
    })
}

/// Every hand link touching the screwdriver or the table, as (hand link index, the other
/// body's segment id, normal force over the last step in N), fingertips included.
pub(crate) fn link_contacts(physics: &Physics) -> Vec<(usize, u16, f64)> {
    let inv_dt = physics.params.inv_dt();
    let mut out: Vec<(usize, u16, f64)> = Vec::new();
    for pair in physics.narrow_phase.contact_pairs() {
        let (Some(a), Some(b)) = (
            physics.colliders.get(pair.collider1),
            physics.colliders.get(pair.collider2),
        ) else {
            continue;
        };
        let (ida, idb) = (a.user_data as u16, b.user_data as u16);
        let (link, other) = if segment::is_hand(ida) && !segment::is_hand(idb) {
            (ida, idb)
        } else if segment::is_hand(idb) && !segment::is_hand(ida) {
            (idb, ida)
        } else {
            continue;
        };
        let force: f64 = pair
            .manifolds
            .iter()
            .flat_map(|m| m.points.iter())
            .map(|p| p.data.impulse * inv_dt)
            .sum();
        if pair.has_any_active_contact || force > 0.0 {
            let link = usize::from(link - segment::HAND_LINK_BASE);
            match out.iter_mut().find(|e| e.0 == link && e.1 == other) {
                Some(e) => e.2 += force,
                None => out.push((link, other, force)),
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)));
    out
}
