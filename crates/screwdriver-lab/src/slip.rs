//! How far each fingertip slid on the screwdriver between two configurations.

use hand_sim::{Finger, HandScrewdriverModel, TASK_DOF};
use screwdriver::{HandContactModel, Result};

/// One fingertip's motion against the surface it touches, between two configurations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingertipSlip {
    /// How far the fingertip's material point at the first configuration's contact ended up
    /// from the screwdriver's material point there, along the surface (m). Rolling alone
    /// moves the two apart by a third-order amount (under 0.03 mm for a 13.7 mm sphere rolled
    /// 3 mm); sliding moves them by the distance slid.
    pub slip: f64,
    /// How far the screwdriver's material point at the contact moved (m).
    pub travel: f64,
}

/// The slip of each fingertip (index, middle, thumb) from `before` to `after`, both task
/// configurations (hand joints and object pose). The contact point is the one of `before`
/// (the fingertip sphere's point nearest the surface), carried once with the fingertip's link
/// and once with the screwdriver; the slip is their difference without its part along the
/// surface normal at `after`. Whether the fingertip touched is the caller's to check.
pub fn fingertip_slip(
    model: &HandScrewdriverModel,
    contacts: &HandContactModel<'_>,
    before: &[f64; TASK_DOF],
    after: &[f64; TASK_DOF],
) -> Result<[FingertipSlip; 3]> {
    let kin0 = model.kinematics(before)?;
    let kin1 = model.kinematics(after)?;
    let (object0, object1) = (
        model.world_from_object(&kin0),
        model.world_from_object(&kin1),
    );
    let gaps0 = contacts.gaps(before)?;
    let gaps1 = contacts.gaps(after)?;
    Ok(Finger::ALL.map(|f| {
        let i = f.index();
        let link = model.fingertip_link(f);
        let c = gaps0[i].contact_point;
        let with_tip =
            kin1.hand.world_from_link[link] * (kin0.hand.world_from_link[link].inverse() * c);
        let with_object = object1 * (object0.inverse() * c);
        let n = gaps1[i].outward_normal;
        let d = with_tip - with_object;
        FingertipSlip {
            slip: (d - n * n.dot(&d)).norm(),
            travel: (with_object - c).norm(),
        }
    }))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use hand_sim::TaskLayout;
    use screwdriver::TaskAssets;

    #[test]
    fn a_still_hand_on_a_turning_handle_slides_as_far_as_the_surface_moves() {
        let assets = TaskAssets::load(&TaskAssets::default_dir()).unwrap();
        let contacts = HandContactModel::new(&assets.model, &assets.composite);
        // The default posture closed onto the handle: every fingertip touches it.
        let q = HandScrewdriverModel::default_task_q();
        let grasp = hand_sim::closed_grasp(&assets.model, &q, [8.0; 3], 30.0).unwrap();
        let mut before = [0.0; TASK_DOF];
        before.copy_from_slice(&grasp.touch.q[..TASK_DOF]);
        for g in contacts.gaps(&before).unwrap() {
            assert!(g.gap.abs() < 1e-3, "{g:?}");
        }
        // Nothing moves: no slip, no travel.
        for s in fingertip_slip(&assets.model, &contacts, &before, &before).unwrap() {
            assert!(s.slip < 1e-12 && s.travel < 1e-12, "{s:?}");
        }
        // The screwdriver turns 0.1 rad under fingertips that stay put: each slides by the
        // arc its contact point's radius sweeps (about 20 mm x 0.1 on the handle).
        let mut after = before;
        after[TaskLayout::YAW] += 0.1;
        for s in fingertip_slip(&assets.model, &contacts, &before, &after).unwrap() {
            assert!(s.travel > 1.5e-3 && s.travel < 2.5e-3, "{s:?}");
            assert!((s.slip - s.travel).abs() < 0.05 * s.travel, "{s:?}");
        }
    }
}
