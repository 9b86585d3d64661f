//! Reading the task's state, the fingertip contacts, the camera's primitives and MuJoCo's
//! warnings off `mjData`.

use std::sync::Arc;

use mujoco_rs::mujoco_c::mjtWarning;
use mujoco_rs::prelude::*;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;

use super::mjcf::Scene;
use crate::camera::RenderPrimitive;
use crate::error::{HandSimError, Result};
use crate::model::hand_screwdriver::{Finger, TaskLayout, HAND_TASK_DOF, TASK_DOF};
use crate::sim::simulator::{segment, EngineWarning, FingertipContact};
use crate::sim::world_builder::shared_shape;

/// A geom the camera draws: its id, its shape with the shape-from-geom fix, its segment.
#[derive(Clone)]
pub(crate) struct DrawnGeom {
    id: usize,
    shape: SharedShape,
    geom_from_shape: Isometry3<f64>,
    segment: u16,
}

/// Indices into MuJoCo's arrays, resolved by name once.
#[derive(Clone)]
pub(crate) struct Addresses {
    /// qpos address of each task hand joint (task order).
    pub hand_qpos: [usize; HAND_TASK_DOF],
    /// qvel address of each task hand joint.
    pub hand_dof: [usize; HAND_TASK_DOF],
    /// Actuator of each task hand joint.
    pub actuators: [usize; HAND_TASK_DOF],
    /// qpos address of roll, pitch, yaw and cap.
    pub object_qpos: [usize; 4],
    /// qvel address of the cap hinge.
    pub cap_dof: usize,
    /// The screwdriver's body.
    pub object_body: usize,
    /// Fingertip sphere geoms (index, middle, thumb).
    pub tip_geoms: [usize; 3],
    /// Per geom id: whether it is part of the screwdriver.
    pub screwdriver_geom: Vec<bool>,
    /// Every collision geom, for the camera.
    pub drawn: Vec<DrawnGeom>,
}

fn unknown(kind: &'static str, name: &str) -> HandSimError {
    HandSimError::Engine {
        engine: "mujoco",
        message: format!("the compiled scene has no {kind} named \"{name}\""),
    }
}

impl Addresses {
    pub(crate) fn resolve(mj: &Arc<MjModel>, scene: &Scene) -> Result<Self> {
        let joint = |name: &str| {
            mj.name_to_id(MjtObjBase::mjOBJ_JOINT, name)
                .ok_or_else(|| unknown("joint", name))
        };
        let qposadr = mj.jnt_qposadr();
        let dofadr = mj.jnt_dofadr();
        let mut hand_qpos = [0; HAND_TASK_DOF];
        let mut hand_dof = [0; HAND_TASK_DOF];
        let mut actuators = [0; HAND_TASK_DOF];
        for (t, name) in TaskLayout::HAND_JOINTS.iter().enumerate() {
            let j = joint(name)?;
            hand_qpos[t] = qposadr[j] as usize;
            hand_dof[t] = dofadr[j] as usize;
            actuators[t] = mj
                .name_to_id(MjtObjBase::mjOBJ_ACTUATOR, name)
                .ok_or_else(|| unknown("actuator", name))?;
        }
        let mut object_qpos = [0; 4];
        for (k, name) in TaskLayout::OBJECT_JOINTS.iter().enumerate() {
            object_qpos[k] = qposadr[joint(name)?] as usize;
        }
        let cap_dof = dofadr[joint(TaskLayout::OBJECT_JOINTS[3])?] as usize;
        let object_body = mj
            .name_to_id(MjtObjBase::mjOBJ_BODY, "screwdriver_body")
            .ok_or_else(|| unknown("body", "screwdriver_body"))?;
        let geom = |name: &str| {
            mj.name_to_id(MjtObjBase::mjOBJ_GEOM, name)
                .ok_or_else(|| unknown("geom", name))
        };
        let mut tip_geoms = [0; 3];
        for (slot, name) in tip_geoms.iter_mut().zip(&scene.fingertip_geoms) {
            *slot = geom(name)?;
        }
        let mut screwdriver_geom = vec![false; mj.ffi().ngeom as usize];
        let mut drawn = Vec::with_capacity(scene.geoms.len());
        for g in &scene.geoms {
            let id = geom(&g.name)?;
            if g.segment == segment::SCREWDRIVER {
                screwdriver_geom[id] = true;
            }
            let (shape, geom_from_shape) = shared_shape(&g.geometry);
            drawn.push(DrawnGeom {
                id,
                shape,
                geom_from_shape,
                segment: g.segment,
            });
        }
        Ok(Self {
            hand_qpos,
            hand_dof,
            actuators,
            object_qpos,
            cap_dof,
            object_body,
            tip_geoms,
            screwdriver_geom,
            drawn,
        })
    }
}

/// A pose from MuJoCo's position and row-major rotation matrix.
fn pose(pos: &[f64; 3], mat: &[f64; 9]) -> Isometry3<f64> {
    let m = Matrix3::from_row_slice(mat);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m));
    Isometry3::from_parts(Translation3::new(pos[0], pos[1], pos[2]), rotation)
}

/// `world_from_body` of body `body`.
pub(crate) fn body_pose(data: &MjData<Arc<MjModel>>, body: usize) -> Isometry3<f64> {
    match (data.xpos().get(body), data.xmat().get(body)) {
        (Some(p), Some(m)) => pose(p, m),
        _ => Isometry3::identity(),
    }
}

/// The task's q and dq/dt: hand joints in task order, then roll, pitch, yaw (unwrapped: the
/// yaw hinge is unlimited) and the cap wrapped into (-pi, pi]; the object's rates are its
/// world angular velocity, as rapier's world reports them, and the cap's hinge rate.
pub(crate) fn task_vectors(
    data: &MjData<Arc<MjModel>>,
    a: &Addresses,
) -> ([f64; TASK_DOF], [f64; TASK_DOF]) {
    let (qpos, qvel) = (data.qpos(), data.qvel());
    let mut q = [0.0; TASK_DOF];
    let mut q_dot = [0.0; TASK_DOF];
    for t in 0..HAND_TASK_DOF {
        q[t] = qpos[a.hand_qpos[t]];
        q_dot[t] = qvel[a.hand_dof[t]];
    }
    for k in 0..4 {
        q[HAND_TASK_DOF + k] = qpos[a.object_qpos[k]];
    }
    let cap = q[TaskLayout::CAP];
    q[TaskLayout::CAP] = cap.sin().atan2(cap.cos());
    let velocity = data.object_velocity(MjtObjBase::mjOBJ_BODY, a.object_body, false);
    q_dot[TaskLayout::ROLL] = velocity[0];
    q_dot[TaskLayout::PITCH] = velocity[1];
    q_dot[TaskLayout::YAW] = velocity[2];
    q_dot[TaskLayout::CAP] = qvel[a.cap_dof];
    (q, q_dot)
}

/// What each fingertip sphere touches on the screwdriver, with the contact forces of the last
/// step (`mj_contactForce`): points and normals weighted by normal force, as rapier's report.
pub(crate) fn fingertip_contacts(
    data: &MjData<Arc<MjModel>>,
    a: &Addresses,
) -> [FingertipContact; 3] {
    let mut reports = Finger::ALL.map(|finger| {
        let tip = a.tip_geoms[finger.index()];
        let centre = data
            .geom_xpos()
            .get(tip)
            .map_or(Point3::origin(), |p| Point3::from(*p));
        FingertipContact::free(finger, centre)
    });
    let mut sums = [(Vector3::zeros(), Vector3::zeros(), 0.0, f64::INFINITY); 3];
    for (i, c) in data.contact().iter().enumerate() {
        let (g1, g2) = (c.geom1 as usize, c.geom2 as usize);
        let is_object = |g: usize| a.screwdriver_geom.get(g).copied().unwrap_or(false);
        let (f, tip_is_first) = match (
            a.tip_geoms.iter().position(|&t| t == g1),
            a.tip_geoms.iter().position(|&t| t == g2),
        ) {
            (Some(f), None) if is_object(g2) => (f, true),
            (None, Some(f)) if is_object(g1) => (f, false),
            _ => continue,
        };
        let Ok(force) = data.try_contact_force(i) else {
            continue;
        };
        // The frame's first row is the normal from geom1 to geom2.
        let n = Vector3::new(c.frame[0], c.frame[1], c.frame[2]);
        let outward = if tip_is_first { -n } else { n };
        let mid = Vector3::new(c.pos[0], c.pos[1], c.pos[2]);
        let on_tip = mid + outward * (c.dist / 2.0);
        let weight = force[0].max(1e-12);
        let s = &mut sums[f];
        s.0 += on_tip * weight;
        s.1 += outward * weight;
        s.2 += weight;
        s.3 = s.3.min(c.dist);
        reports[f].normal_force += force[0];
        reports[f].tangential_force += force[1].hypot(force[2]);
    }
    for (report, (point, normal, weight, nearest)) in reports.iter_mut().zip(sums) {
        if nearest < 5e-4 || report.normal_force > 1e-6 {
            report.in_contact = true;
            report.world_point = Point3::from(point / weight);
            report.world_normal = normal.try_normalize(1e-12).unwrap_or_else(Vector3::zeros);
            report.body = segment::SCREWDRIVER;
        }
    }
    reports
}

/// Every collision geom at its pose, for the ray-cast camera.
pub(crate) fn render_primitives(
    data: &MjData<Arc<MjModel>>,
    a: &Addresses,
) -> Vec<RenderPrimitive> {
    let (xpos, xmat) = (data.geom_xpos(), data.geom_xmat());
    a.drawn
        .iter()
        .filter_map(|g| {
            let world_from_geom = pose(xpos.get(g.id)?, xmat.get(g.id)?);
            Some(RenderPrimitive {
                shape: g.shape.clone(),
                world_from_shape: world_from_geom * g.geom_from_shape,
                segment: g.segment,
            })
        })
        .collect()
}

/// MuJoCo's per-kind warning counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct WarningCounts([i32; 8]);

impl WarningCounts {
    pub(crate) fn read(data: &MjData<Arc<MjModel>>) -> Self {
        let mut counts = [0; 8];
        for (slot, w) in counts.iter_mut().zip(data.warning().iter()) {
            *slot = w.number;
        }
        Self(counts)
    }

    /// The most severe warning raised since `before`. MuJoCo resets its data (and the
    /// counters) after a bad acceleration, so a counter that went down is instability too.
    pub(crate) fn new_since(&self, before: &Self) -> Option<EngineWarning> {
        let raised = |w: mjtWarning| {
            let k = w as usize;
            self.0[k] > before.0[k]
        };
        let reset = self.0.iter().zip(before.0).any(|(now, was)| *now < was);
        if reset
            || raised(mjtWarning::mjWARN_BADQACC)
            || raised(mjtWarning::mjWARN_BADQVEL)
            || raised(mjtWarning::mjWARN_BADQPOS)
        {
            Some(EngineWarning::Unstable)
        } else if raised(mjtWarning::mjWARN_CONTACTFULL) {
            Some(EngineWarning::ContactBufferFull)
        } else if raised(mjtWarning::mjWARN_CNSTRFULL) {
            Some(EngineWarning::ConstraintBufferFull)
        } else if self.0.iter().zip(before.0).any(|(now, was)| *now > was) {
            Some(EngineWarning::Other)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn counts(pairs: &[(mjtWarning, i32)]) -> WarningCounts {
        let mut c = [0; 8];
        for &(w, n) in pairs {
            c[w as usize] = n;
        }
        WarningCounts(c)
    }

    #[test]
    fn warnings_map_to_the_most_severe_new_one() {
        let none = counts(&[]);
        assert_eq!(none.new_since(&none), None);
        let full = counts(&[(mjtWarning::mjWARN_CONTACTFULL, 1)]);
        assert_eq!(
            full.new_since(&none),
            Some(EngineWarning::ContactBufferFull)
        );
        assert_eq!(
            full.new_since(&full),
            None,
            "an old warning is not raised again"
        );
        let both = counts(&[
            (mjtWarning::mjWARN_CONTACTFULL, 2),
            (mjtWarning::mjWARN_BADQACC, 1),
        ]);
        assert_eq!(both.new_since(&full), Some(EngineWarning::Unstable));
        let constraints = counts(&[(mjtWarning::mjWARN_CNSTRFULL, 3)]);
        assert_eq!(
            constraints.new_since(&none),
            Some(EngineWarning::ConstraintBufferFull)
        );
        let inertia = counts(&[(mjtWarning::mjWARN_INERTIA, 1)]);
        assert_eq!(inertia.new_since(&none), Some(EngineWarning::Other));
        // MuJoCo's reset after a bad acceleration zeroes the other counters.
        assert_eq!(none.new_since(&full), Some(EngineWarning::Unstable));
    }
}
