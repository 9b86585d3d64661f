//! From the simulator's depth camera to the screwdriver's roll, pitch and yaw, with the
//! previous estimate as the prior (never ground truth).

use std::sync::Arc;
use std::time::Instant;

use hand_sim::{segment, CameraConfig, DepthCamera, Simulator};
use nalgebra::{Isometry3, Point3, Rotation3};
use perception_icp::{
    depth_to_cloud, AxisSweep, DepthImage, DepthMask, Estimate, EstimateStatus, FreeSpaceScore,
    Hypothesis, HypothesisConfig, HypothesisScore, Intrinsics, PointCloud, PoseEstimator,
    RegistrationConfig, RegistrationPipeline, SegmentationImage, StageTimes,
};
use sdf_contact::Composite;

use crate::error::Result;
use crate::object_geometry::{axis_sweep, model_cloud, MODEL_CLOUD_POINTS};

/// Roll, pitch, yaw of `world_from_object` in the screwdriver URDF's convention
/// R = Rx(roll) Ry(pitch) Rz(yaw) about the tip (the base frame is aligned with the world).
pub fn roll_pitch_yaw(world_from_object: &Isometry3<f64>) -> (f64, f64, f64) {
    let r = world_from_object.rotation.to_rotation_matrix();
    let m = r.matrix();
    let pitch = m[(0, 2)].clamp(-1.0, 1.0).asin();
    let roll = (-m[(1, 2)]).atan2(m[(2, 2)]);
    let yaw = (-m[(0, 1)]).atan2(m[(0, 0)]);
    (roll, pitch, yaw)
}

/// The rotation R = Rx(roll) Ry(pitch) Rz(yaw).
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rotation3<f64> {
    Rotation3::from_axis_angle(&nalgebra::Vector3::x_axis(), roll)
        * Rotation3::from_axis_angle(&nalgebra::Vector3::y_axis(), pitch)
        * Rotation3::from_axis_angle(&nalgebra::Vector3::z_axis(), yaw)
}

/// The angle `a + 2 pi k / order` nearest to `reference`: unwraps an angle known modulo
/// 2 pi / order (order 2 for the screwdriver, whose nub bar is symmetric under a half turn).
pub fn nearest_branch(a: f64, reference: f64, order: u32) -> f64 {
    let period = std::f64::consts::TAU / f64::from(order.max(1));
    a + ((reference - a) / period).round() * period
}

/// What one observation gives.
#[derive(Debug, Clone)]
pub struct Observation {
    /// The registration's estimate (world_from_object and diagnostics).
    pub estimate: Estimate,
    /// Roll, pitch (rad) and yaw unwrapped against the previous estimate (rad; the first yaw
    /// is taken in (-pi/2, pi/2], the object being symmetric under a half turn).
    pub rpy: [f64; 3],
    /// Centroid of the segmented cloud (world frame): the LP's reference point.
    pub cloud_centroid: Point3<f64>,
    /// Points in the segmented cloud.
    pub cloud_points: usize,
    /// The segmented cloud itself (world frame, m): the screwdriver's back-projected pixels.
    pub cloud: PointCloud,
    /// Rendering time (ms).
    pub render_ms: f64,
    /// Back-projection and registration time (ms).
    pub perception_ms: f64,
}

impl Observation {
    /// The true pose as an observation, for a loop that needs no perception (the expert
    /// collecting demonstrations): `world_from_object` and its roll, pitch and yaw `rpy`
    /// (rad), fitness 1, no cloud (its centroid the handle's centre), no time.
    pub fn of_truth(world_from_object: Isometry3<f64>, rpy: [f64; 3]) -> Self {
        Self {
            estimate: Estimate {
                world_from_object,
                model_from_scan: world_from_object.inverse(),
                fitness: 1.0,
                inlier_rmse: 0.0,
                ransac_inliers: 0,
                status: EstimateStatus::Ok,
                hypotheses: vec![Hypothesis {
                    world_from_object,
                    model_from_scan: world_from_object.inverse(),
                    fitness: 1.0,
                    inlier_rmse: 0.0,
                    converged: true,
                    fine_residual: 0.0,
                    penalty: 0.0,
                    score: 0.0,
                }],
                stage_ms: StageTimes::default(),
            },
            rpy,
            cloud_centroid: world_from_object * Point3::new(0.0, 0.0, 0.15),
            cloud_points: 0,
            cloud: PointCloud::default(),
            render_ms: 0.0,
            perception_ms: 0.0,
        }
    }
}

/// Renders, segments and registers the screwdriver each step; the prior of every estimate
/// after the first is the previous estimate.
#[derive(Debug)]
pub struct PoseTracker {
    camera: DepthCamera,
    intrinsics: Intrinsics,
    registration: Arc<TrackerRegistration>,
    upright: Isometry3<f64>,
    previous: Option<(Isometry3<f64>, f64)>,
    /// The fingertips (world) at the previous estimate, if the caller gave them.
    previous_tips: Option<[Point3<f64>; 3]>,
}

/// [`AxisSweep::keep_margin`] of the tracking estimates (a share of the score; default 0.1): a
/// sweep candidate must score 10% below ICP from the previous estimate to replace it, so a
/// hand hiding the nub does not flip the yaw to a near-tie (the margins tried:
/// docs/notes/2026-12-17-earlier-models.md).
pub const TRACKING_KEEP_MARGIN: f64 = 0.1;

/// The tracker's two registration pipelines, prepared once from the screwdriver's model
/// cloud (each builds its model's nearest-point grid, about 0.3 s) and shared by every
/// episode: the estimates depend only on the model, which is sampled with a fixed seed.
#[derive(Debug)]
pub struct TrackerRegistration {
    /// Global registration with the symmetry sweep (the first estimate).
    initial: RegistrationPipeline,
    /// ICP from the previous estimate (alpha = 0) with the sweep (later estimates).
    tracking: RegistrationPipeline,
    /// The model cloud both were prepared from (object frame, outward normals): the
    /// free-space evidence projects it into the depth image.
    model: PointCloud,
}

impl TrackerRegistration {
    /// Both pipelines over a model cloud sampled from `composite`.
    pub fn new(composite: &Composite) -> Result<Self> {
        let model = model_cloud(composite, MODEL_CLOUD_POINTS, 7)?;
        let initial = RegistrationPipeline::new(
            &model,
            RegistrationConfig {
                hypotheses: Some(HypothesisConfig {
                    count: FIRST_FRAME_HYPOTHESES,
                    ..HypothesisConfig::default()
                }),
                ..RegistrationConfig::tuned(axis_sweep())
            },
        )?;
        let tracking = RegistrationPipeline::new(
            &model,
            RegistrationConfig {
                alpha: 0.0,
                axis_sweep: Some(AxisSweep {
                    keep_margin: TRACKING_KEEP_MARGIN,
                    ..axis_sweep()
                }),
                ..RegistrationConfig::tuned(axis_sweep())
            },
        )?;
        Ok(Self {
            initial,
            tracking,
            model,
        })
    }
}

/// Largest tilt of the axis from vertical (rad) a first estimate may have: the screwdriver
/// stands on its tip and drops beyond about 0.1 rad, so a global registration tilted more
/// than this is a wrong (upside-down) hypothesis.
pub const MAX_TILT: f64 = 0.5;

/// The angle between the object's axis and the world's vertical (rad).
pub fn tilt(world_from_object: &Isometry3<f64>) -> f64 {
    (world_from_object.rotation * nalgebra::Vector3::z())
        .z
        .clamp(-1.0, 1.0)
        .acos()
}

impl PoseTracker {
    /// A tracker with the reference camera (`camera`) and a model cloud sampled from
    /// `composite`. The first estimate runs global registration with the symmetry sweep; later
    /// ones start ICP from the previous estimate (alpha = 0) and sweep again. `upright` is the
    /// screwdriver standing on its tip at yaw 0 (the task's fixed setup, not the state): the
    /// prior of the first estimate's second registration (see [`PoseTracker::register`]).
    pub fn new(
        composite: &Composite,
        camera: CameraConfig,
        upright: Isometry3<f64>,
    ) -> Result<Self> {
        Self::sharing(
            Arc::new(TrackerRegistration::new(composite)?),
            camera,
            upright,
        )
    }

    /// A tracker on registration pipelines prepared before (see [`TrackerRegistration`]).
    pub fn sharing(
        registration: Arc<TrackerRegistration>,
        camera: CameraConfig,
        upright: Isometry3<f64>,
    ) -> Result<Self> {
        let camera = DepthCamera::new(camera)?;
        let k = camera.intrinsics();
        let intrinsics = Intrinsics::new(k.fx, k.fy, k.cx, k.cy)?;
        Ok(Self {
            camera,
            intrinsics,
            registration,
            upright,
            previous: None,
            previous_tips: None,
        })
    }

    /// Forgets the previous estimate (a new episode).
    pub fn reset(&mut self) {
        self.previous = None;
        self.previous_tips = None;
    }

    /// Renders `world` and estimates the screwdriver's pose.
    pub fn observe(&mut self, world: &dyn Simulator) -> Result<Observation> {
        self.observe_touching(world, None)
    }

    /// [`PoseTracker::observe`], told where the fingertips are (world, m; from the joint
    /// encoders, never the object's state). Between two frames, the fingertips that hold
    /// the handle turn with it, so the prior of the tracking estimate is the previous one
    /// turned about its axis by their turn ([`fingertip_turn`]): the yaw follows the hand
    /// while the nub is hidden, and the scan corrects it when the nub shows.
    pub fn observe_touching(
        &mut self,
        world: &dyn Simulator,
        fingertips: Option<[Point3<f64>; 3]>,
    ) -> Result<Observation> {
        if let (Some((pose, yaw)), Some(before), Some(now)) =
            (self.previous, self.previous_tips, fingertips)
        {
            let turn = fingertip_turn(&pose, &before, &now);
            self.previous = Some((turned_about_axis(&pose, turn), yaw + turn));
        }
        self.previous_tips = fingertips;
        let t = Instant::now();
        let (depth, seg) = self.camera.render(&world.render_primitives());
        let render_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let depth = perception_depth(&depth);
        let cloud = self.screwdriver_cloud(&depth, &seg)?;
        let cloud_centroid = cloud.centroid()?;
        // The model is borrowed through the shared registration, not copied each frame.
        let registration = Arc::clone(&self.registration);
        let free_space = FreeSpaceScore::new(
            &depth,
            self.intrinsics,
            self.camera.world_from_camera(),
            &registration.model,
            FREE_SPACE_TOLERANCE,
            FREE_SPACE_WEIGHT,
        )?;
        let (estimate, rpy) = self.register_with(&cloud, &free_space)?;
        Ok(Observation {
            estimate,
            rpy,
            cloud_centroid,
            cloud_points: cloud.len(),
            render_ms,
            perception_ms: t.elapsed().as_secs_f64() * 1e3,
            cloud,
        })
    }

    /// The screwdriver's pixels back-projected into the world (Eq. 1-5).
    pub fn segmented_cloud(
        &self,
        depth: &hand_sim::DepthImage,
        seg: &hand_sim::SegmentationImage,
    ) -> Result<PointCloud> {
        self.screwdriver_cloud(&perception_depth(depth), seg)
    }

    /// [`PoseTracker::segmented_cloud`] from a depth image already in perception's form.
    fn screwdriver_cloud(
        &self,
        depth: &DepthImage,
        seg: &hand_sim::SegmentationImage,
    ) -> Result<PointCloud> {
        let seg = SegmentationImage {
            width: seg.width,
            height: seg.height,
            ids: seg.ids.iter().map(|&i| u32::from(i)).collect(),
        };
        let mask = DepthMask {
            id: Some(u32::from(segment::SCREWDRIVER)),
            ..DepthMask::default()
        };
        Ok(depth_to_cloud(
            depth,
            Some(&seg),
            &self.intrinsics,
            self.camera.world_from_camera(),
            &mask,
        )?)
    }

    /// Registers a segmented cloud with the previous estimate as the prior. The first: global
    /// registration and ICP from the upright prior, the better-scoring of the two kept (the
    /// upright one if global registration came out tilted beyond [`MAX_TILT`]). Every
    /// estimate's pose is its best-ranked hypothesis.
    pub fn register(&mut self, cloud: &PointCloud) -> Result<(Estimate, [f64; 3])> {
        self.register_with(cloud, &perception_icp::NoEvidence)
    }

    /// [`PoseTracker::register`] with `evidence` among the scores that rank the
    /// registration's hypotheses (the free space the camera saw, say).
    pub fn register_with(
        &mut self,
        cloud: &PointCloud,
        evidence: &dyn HypothesisScore,
    ) -> Result<(Estimate, [f64; 3])> {
        let estimate = match self.previous {
            None => {
                let global = self
                    .registration
                    .initial
                    .estimate_with(cloud, None, evidence)?;
                let tilted = tilt(&global.world_from_object) > MAX_TILT;
                let upright = self.registration.tracking.estimate_with(
                    cloud,
                    Some(self.upright),
                    evidence,
                )?;
                let score = |e: &Estimate| e.hypotheses.first().map_or(f64::INFINITY, |h| h.score);
                if tilted || score(&upright) < score(&global) {
                    upright
                } else {
                    global
                }
            }
            Some((prior, _)) => {
                self.registration
                    .tracking
                    .estimate_with(cloud, Some(prior), evidence)?
            }
        };
        let (roll, pitch, yaw) = roll_pitch_yaw(&estimate.world_from_object);
        let reference = self.previous.map_or(0.0, |(_, y)| y);
        let yaw = nearest_branch(yaw, reference, 2);
        self.previous = Some((estimate.world_from_object, yaw));
        Ok((estimate, [roll, pitch, yaw]))
    }
}

/// The simulator's depth image as perception's.
fn perception_depth(depth: &hand_sim::DepthImage) -> DepthImage {
    DepthImage {
        width: depth.width,
        height: depth.height,
        depth: depth.depth_m.clone(),
    }
}

/// How much farther than a model point the camera must see at its pixel for the point to
/// count as seen through (m; default 0.01: ten times the depth noise).
pub const FREE_SPACE_TOLERANCE: f64 = 0.01;

/// The weight of the free-space evidence in the ranking of pose hypotheses (a share of the
/// model's visible points, as the fine residual is a share of the scan's; default 3, chosen
/// on the first frames of validation seeds: docs/notes/2026-12-22-never-the-wrong-branch.md).
pub const FREE_SPACE_WEIGHT: f64 = 3.0;

/// Hypotheses the first frame keeps, its own and the sweep's candidates (default 6, chosen on
/// the first frames of validation seeds: docs/notes/2026-12-22-never-the-wrong-branch.md).
pub const FIRST_FRAME_HYPOTHESES: usize = 6;

/// How far the handle turned about its axis between two frames, as the fingertips tell it
/// (rad): each fingertip's angle about the axis of `pose` (object z through its origin), from
/// `before` to `now`. If all three turned the same way, the smallest turn (a held finger
/// turns with the handle; a lifted one moves freely, and in a regrasp the held ones stay);
/// otherwise 0. Bounded by [`MAX_FINGERTIP_TURN`].
pub fn fingertip_turn(
    pose: &Isometry3<f64>,
    before: &[Point3<f64>; 3],
    now: &[Point3<f64>; 3],
) -> f64 {
    let axis = pose.rotation * nalgebra::Vector3::z();
    let origin = pose.translation.vector;
    let across = |p: &Point3<f64>| {
        let v = p.coords - origin;
        v - axis * axis.dot(&v)
    };
    let turns: Vec<f64> = before
        .iter()
        .zip(now)
        .map(|(a, b)| {
            let (a, b) = (across(a), across(b));
            axis.dot(&a.cross(&b)).atan2(a.dot(&b))
        })
        .collect();
    let same_way = turns.iter().all(|t| *t > 0.0) || turns.iter().all(|t| *t < 0.0);
    if !same_way {
        return 0.0;
    }
    let smallest = turns
        .iter()
        .copied()
        .min_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(0.0);
    smallest.clamp(-MAX_FINGERTIP_TURN, MAX_FINGERTIP_TURN)
}

/// The largest turn between frames that [`fingertip_turn`] reports (rad; 0.2, more than a
/// turn step's pi/24 twice over).
pub const MAX_FINGERTIP_TURN: f64 = 0.2;

/// `pose` turned by `angle` (rad) about its own axis (object z through its origin).
fn turned_about_axis(pose: &Isometry3<f64>, angle: f64) -> Isometry3<f64> {
    pose * Isometry3::rotation(nalgebra::Vector3::z() * angle)
}
