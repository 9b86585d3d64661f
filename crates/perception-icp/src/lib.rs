//! # perception-icp
//!
//! Pose estimation of a known rigid object from a depth camera's point cloud, the paper's
//! Section II-A (Eq. 1-10): back-projection, FPFH features with RANSAC for the global pose,
//! then point-to-point and point-to-plane ICP.
//!
//! - Camera: [`depth_to_cloud`] back-projects a [`DepthImage`] through [`Intrinsics`] into the
//!   world (Eq. 1-4), keeping the pixels a [`DepthMask`] selects, such as one body of a
//!   [`SegmentationImage`] (Eq. 5).
//! - Clouds: [`PointCloud`] (points, optional normals and sensor origin), [`voxel_downsample`],
//!   [`estimate_normals`] (PCA, oriented towards the sensor), [`radius_neighbourhoods`],
//!   [`NearestGrid`] (exact nearest neighbours, the [`NearestPoint`] trait), PLY files
//!   ([`read_ply`], [`write_ply`]) and [`sample_mesh_surface`] for model clouds.
//! - Features and registration: [`compute_fpfh`], [`match_features`], [`ransac`] (Eq. 7;
//!   seeded, parallel, with runner-up hypotheses), [`kabsch`], [`icp`] ([`IcpMetric`]:
//!   point-to-point, or point-to-plane of Eq. 10) and [`blend_poses`] (Eq. 8-9).
//! - [`RegistrationPipeline`], a [`PoseEstimator`]: all of the above on a model prepared once,
//!   from a prior (tracking: the previous estimate, never ground truth) or without one
//!   (global), with an optional [`AxisSweep`] for objects symmetric about an axis. Each
//!   [`Estimate`] carries its fitness, RMSE, status and stage times.
//! - Hypotheses ([`HypothesisConfig`], on by default): the distinct poses the sweep and the
//!   prior leave, refined, ranked by a fine residual plus a caller's [`HypothesisScore`]
//!   (such as [`FreeSpaceScore`], the surface a depth camera saw through) and kept in
//!   [`Estimate::hypotheses`]. When the best two tie within a margin, the status is
//!   [`EstimateStatus::Ambiguous`], never Ok: a near-symmetric object whose feature is hidden.
//!
//! First use: register two clouds without a prior. The model is an L-shaped block (a
//! 60 x 40 x 20 mm box with a 20 x 20 x 30 mm block on one corner), the scan the same block
//! turned by 0.8 rad and moved by 3 cm; FPFH features and RANSAC find the pose, ICP refines it.
//!
//! ```
//! use nalgebra::{Isometry3, Point3, Vector3};
//! use perception_icp::{PointCloud, PoseEstimator, RegistrationConfig, RegistrationPipeline};
//! # fn main() -> perception_icp::Result<()> {
//! // Points every 2 mm on the faces of an axis-aligned box (centre and half sizes in m).
//! fn box_faces(centre: Vector3<f64>, half: Vector3<f64>, points: &mut Vec<Point3<f64>>) {
//!     for axis in 0..3 {
//!         let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
//!         let (nu, nv) = ((half[u] / 0.001).round() as i32, (half[v] / 0.001).round() as i32);
//!         for side in [-1.0, 1.0] {
//!             for i in (-nu..=nu).step_by(2) {
//!                 for j in (-nv..=nv).step_by(2) {
//!                     let mut p = centre;
//!                     p[axis] += side * half[axis];
//!                     p[u] += f64::from(i) * 0.001;
//!                     p[v] += f64::from(j) * 0.001;
//!                     points.push(Point3::from(p));
//!                 }
//!             }
//!         }
//!     }
//! }
//! let mut points = Vec::new();
//! box_faces(Vector3::zeros(), Vector3::new(0.03, 0.02, 0.01), &mut points);
//! box_faces(Vector3::new(0.02, 0.01, 0.025), Vector3::new(0.01, 0.01, 0.015), &mut points);
//! let model = PointCloud::new(points)?;
//! let pipeline = RegistrationPipeline::new(&model, RegistrationConfig::default())?;
//! let truth = Isometry3::new(Vector3::new(0.03, -0.01, 0.02), Vector3::new(0.2, -0.1, 0.8));
//! let mut scan = model.transformed(&truth);
//! scan.sensor_origin = Some(Point3::new(0.0, 0.0, 0.5));
//! let estimate = pipeline.estimate(&scan, None)?;
//! let error = estimate.world_from_object.inverse() * truth;
//! assert!(error.translation.vector.norm() < 1e-3 && error.rotation.angle() < 0.02);
//! # Ok(()) }
//! ```
//!
//! Tracking a box that moved by 4 mm and 0.05 rad since the last estimate (with `alpha` 0
//! and a prior, RANSAC is skipped):
//!
//! ```
//! use nalgebra::{Isometry3, Point3, Vector3};
//! use perception_icp::{PointCloud, PoseEstimator, RegistrationConfig, RegistrationPipeline};
//! # fn main() -> perception_icp::Result<()> {
//! // Points on the surface of a 60 x 40 x 20 mm box, every 2 mm.
//! let half = Vector3::new(0.03, 0.02, 0.01);
//! let mut points = Vec::new();
//! for axis in 0..3 {
//!     let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
//!     let (nu, nv) = ((half[u] / 0.001) as i32, (half[v] / 0.001) as i32);
//!     for side in [-1.0, 1.0] {
//!         for i in (-nu..=nu).step_by(2) {
//!             for j in (-nv..=nv).step_by(2) {
//!                 let mut p = Vector3::zeros();
//!                 p[axis] = side * half[axis];
//!                 p[u] = f64::from(i) * 0.001;
//!                 p[v] = f64::from(j) * 0.001;
//!                 points.push(Point3::from(p));
//!             }
//!         }
//!     }
//! }
//! let model = PointCloud::new(points)?;
//! let pipeline = RegistrationPipeline::new(&model, RegistrationConfig { alpha: 0.0, ..Default::default() })?;
//! // The scan: the box seen at its new pose (a whole-surface scan, for brevity).
//! let truth = Isometry3::new(Vector3::new(0.004, -0.002, 0.0), Vector3::new(0.0, 0.0, 0.05));
//! let mut scan = model.transformed(&truth);
//! scan.sensor_origin = Some(Point3::new(0.0, 0.0, 0.5));
//! let estimate = pipeline.estimate(&scan, Some(Isometry3::identity()))?;
//! let error = estimate.world_from_object.inverse() * truth;
//! assert!(error.translation.vector.norm() < 1e-3 && error.rotation.angle() < 0.01);
//! # Ok(()) }
//! ```
mod axis_sweep;
mod camera;
mod error;
mod feature_matching;
mod fpfh;
mod free_space;
mod hypotheses;
mod hypothesis_ranking;
mod icp;
mod kabsch;
mod kd_tree;
mod mesh_sampling;
mod nearest_grid;
mod normals;
mod pair_features;
mod pipeline;
mod ply;
mod point_cloud;
mod pose_blend;
mod radius_grid;
mod ransac;
mod voxel;
pub use camera::{
    depth_to_cloud, DepthImage, DepthMask, Intrinsics, PaperIntrinsics, SegmentationImage,
};
pub use error::{PerceptionError, Result};
pub use feature_matching::match_features;
pub use fpfh::{compute_fpfh, Fpfh, FpfhConfig};
pub use free_space::FreeSpaceScore;
pub use hypotheses::{Evidence, Hypothesis, HypothesisConfig, HypothesisScore, NoEvidence};
pub use icp::{icp, IcpConfig, IcpMetric, IcpResult, IcpTarget};
pub use kabsch::kabsch;
pub use kd_tree::KdTree;
pub use mesh_sampling::sample_mesh_surface;
pub use nearest_grid::{NearestGrid, NearestPoint};
pub use normals::{estimate_normals, NormalConfig, NormalOrientation};
pub use pipeline::{
    AxisSweep, Estimate, EstimateStatus, PoseEstimator, RegistrationConfig, RegistrationPipeline,
    StageTimes,
};
pub use ply::{ply_bytes, read_ply, read_ply_bytes, write_ply, PlyFormat};
pub use point_cloud::PointCloud;
pub use pose_blend::blend_poses;
pub use radius_grid::{radius_neighbourhoods, Neighbourhoods};
pub use ransac::{ransac, RansacConfig, RansacResult, RansacStatus};
pub use voxel::voxel_downsample;

/// The nalgebra this crate's API is written in (points, poses).
pub use nalgebra;

/// The README's examples, compiled and run as doc-tests.
#[doc = include_str!("../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
