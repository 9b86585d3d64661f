//! [`FreeSpaceScore`]: evidence against a pose from what the depth camera saw through.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::camera::{DepthImage, Intrinsics};
use crate::error::{check_positive, PerceptionError, Result};
use crate::hypotheses::HypothesisScore;
use crate::point_cloud::PointCloud;

/// A pose is contradicted where its model surface faces the camera inside the image, but the
/// camera saw farther at that pixel: it looked through where the object would be. Surface
/// hidden behind something nearer (a finger) is no evidence either way, so an occluded
/// feature never counts against the pose that hides it, and a feature placed where the
/// camera sees background does. A point is seen through where the nearest depth of the 3 x 3
/// pixels around its projection lies beyond it (silhouette pixels do not count). The penalty
/// is `weight` times the share of the model's camera-facing points inside the image that
/// are seen through.
#[derive(Debug, Clone)]
pub struct FreeSpaceScore<'a> {
    depth: &'a DepthImage,
    intrinsics: Intrinsics,
    camera_from_world: Isometry3<f64>,
    points: &'a [Point3<f64>],
    normals: &'a [Vector3<f64>],
    tolerance: f64,
    weight: f64,
}

impl<'a> FreeSpaceScore<'a> {
    /// The evidence of `depth` (z along the optical axis, m; NaN for no return), seen through
    /// `intrinsics` from `world_from_camera`, against `model` (object frame, with outward
    /// normals). A model point counts as seen through where the observed depth exceeds its
    /// own by more than `tolerance` (m, > 0; 0.01 suits 1 mm depth noise); `weight` (> 0)
    /// scales the penalty (1 makes it a share of points, as the fine residual is). `Err` on a
    /// model without normals, an image whose size does not match its pixels, or a bad number.
    pub fn new(
        depth: &'a DepthImage,
        intrinsics: Intrinsics,
        world_from_camera: &Isometry3<f64>,
        model: &'a PointCloud,
        tolerance: f64,
        weight: f64,
    ) -> Result<Self> {
        check_positive("free-space tolerance", tolerance)?;
        check_positive("free-space weight", weight)?;
        if depth.width * depth.height != depth.depth.len() || depth.depth.is_empty() {
            return Err(PerceptionError::SizeMismatch(format!(
                "depth image: {} pixels for {}x{}",
                depth.depth.len(),
                depth.width,
                depth.height
            )));
        }
        let normals = model
            .normals
            .as_deref()
            .ok_or(PerceptionError::InvalidInput(
                "free-space score: the model cloud needs normals".into(),
            ))?;
        Ok(Self {
            depth,
            intrinsics,
            camera_from_world: world_from_camera.inverse(),
            points: &model.points,
            normals,
            tolerance,
            weight,
        })
    }

    /// The model's camera-facing points inside the image at `world_from_object`, and how many
    /// of them the camera saw through.
    pub fn seen_through(&self, world_from_object: &Isometry3<f64>) -> (usize, usize) {
        let camera_from_object = self.camera_from_world * world_from_object;
        let (w, h) = (self.depth.width as f64, self.depth.height as f64);
        let (mut facing, mut through) = (0, 0);
        for (p, n) in self.points.iter().zip(self.normals) {
            let pc = camera_from_object * p;
            if pc.z <= 0.0 || (camera_from_object.rotation * n).dot(&pc.coords) >= 0.0 {
                continue;
            }
            let (u, v) = self.intrinsics.project(&pc);
            let (u, v) = (u.round(), v.round());
            if !(0.0..w).contains(&u) || !(0.0..h).contains(&v) {
                continue;
            }
            let Some(observed) = self.nearest_around(u as usize, v as usize) else {
                continue;
            };
            facing += 1;
            through += usize::from(observed > pc.z + self.tolerance);
        }
        (facing, through)
    }

    /// The nearest observed depth in the 3 x 3 pixels around (u, v): a point counts as seen
    /// through only if its neighbours saw past it too, so the rounding of a silhouette's
    /// pixels does not count against a pose. `None` if none of them has a return.
    fn nearest_around(&self, u: usize, v: usize) -> Option<f64> {
        let (w, h) = (self.depth.width, self.depth.height);
        let mut nearest: Option<f64> = None;
        for y in v.saturating_sub(1)..(v + 2).min(h) {
            for x in u.saturating_sub(1)..(u + 2).min(w) {
                let d = self.depth.depth[y * w + x];
                if !d.is_nan() {
                    nearest = Some(nearest.map_or(d, |n| n.min(d)));
                }
            }
        }
        nearest
    }
}

impl HypothesisScore for FreeSpaceScore<'_> {
    fn penalty(&self, world_from_object: &Isometry3<f64>) -> f64 {
        let (facing, through) = self.seen_through(world_from_object);
        self.weight * through as f64 / facing.max(1) as f64
    }
}
