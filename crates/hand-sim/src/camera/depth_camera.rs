//! The depth camera: one ray per pixel against every collider, culled by screen tiles.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::Ray;
use parry3d_f64::shape::SharedShape;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;

use super::images::{DepthImage, SegmentationImage};
use super::intrinsics::Intrinsics;
use crate::error::{check_finite, HandSimError, Result};
use crate::sim::simulator::segment;

const TILE: usize = 16;

/// One shape the camera can see.
#[derive(Clone)]
pub struct RenderPrimitive {
    /// The shape.
    pub shape: SharedShape,
    /// Its pose in the world.
    pub world_from_shape: Isometry3<f64>,
    /// Segmentation id written where it is the nearest hit.
    pub segment: u16,
}

impl std::fmt::Debug for RenderPrimitive {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RenderPrimitive")
            .field("shape", &self.shape.shape_type())
            .field("world_from_shape", &self.world_from_shape)
            .field("segment", &self.segment)
            .finish()
    }
}

/// Camera settings (defaults: the reference's 512 x 512 camera at (-0.3, 0.4, 1.48) looking at
/// (0, 0, 1.405)).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct CameraConfig {
    /// Image width (default: 512 pixels).
    pub width: usize,
    /// Image height (default: 512 pixels).
    pub height: usize,
    /// Vertical field of view (default: 90 degrees, the reference simulator's camera default).
    pub fov_y_deg: f64,
    /// Camera centre, world frame (default: (-0.3, 0.4, 1.48)).
    pub eye: Point3<f64>,
    /// Point on the optical axis (default: (0, 0, 1.405), the handle top).
    pub target: Point3<f64>,
    /// World direction that appears up in the image (default: +z).
    pub up: Vector3<f64>,
    /// Nearest depth kept (default: 0.1 m).
    pub near_m: f64,
    /// Farthest depth kept (default: 10 m).
    pub far_m: f64,
    /// Standard deviation of Gaussian noise added to each depth (default: 0.001 m).
    pub depth_noise_std_m: f64,
    /// Seed of the noise (default: 0).
    pub noise_seed: u64,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            width: 512,
            height: 512,
            fov_y_deg: 90.0,
            eye: Point3::new(-0.3, 0.4, 1.48),
            target: Point3::new(0.0, 0.0, 1.405),
            up: Vector3::z(),
            near_m: 0.1,
            far_m: 10.0,
            depth_noise_std_m: 0.001,
            noise_seed: 0,
        }
    }
}

/// A pinhole depth camera with segmentation; see the module docs for its conventions.
#[derive(Debug, Clone)]
pub struct DepthCamera {
    config: CameraConfig,
    intrinsics: Intrinsics,
    world_from_camera: Isometry3<f64>,
    frame: u64,
}

impl DepthCamera {
    /// Validates the config (size, field of view, eye and target, near and far).
    pub fn new(config: CameraConfig) -> Result<Self> {
        let intrinsics =
            Intrinsics::from_vertical_fov(config.width, config.height, config.fov_y_deg)?;
        check_finite("camera eye", config.eye.coords.as_slice())?;
        check_finite("camera target", config.target.coords.as_slice())?;
        check_finite("camera up", config.up.as_slice())?;
        if !(config.near_m > 0.0 && config.far_m > config.near_m && config.far_m.is_finite()) {
            return Err(HandSimError::InvalidParameter {
                what: "camera near_m / far_m",
                value: config.near_m,
                reason: "need 0 < near < far < inf",
            });
        }
        if !(config.depth_noise_std_m >= 0.0 && config.depth_noise_std_m.is_finite()) {
            return Err(HandSimError::InvalidParameter {
                what: "camera depth_noise_std_m",
                value: config.depth_noise_std_m,
                reason: "must be non-negative and finite",
            });
        }
        let world_from_camera = look_at(&config.eye, &config.target, &config.up)?;
        Ok(Self {
            config,
            intrinsics,
            world_from_camera,
            frame: 0,
        })
    }

    /// Pinhole intrinsics.
    pub fn intrinsics(&self) -> &Intrinsics {
        &self.intrinsics
    }

    /// Camera pose: maps camera-frame points (x right, y down, z forward) to the world.
    pub fn world_from_camera(&self) -> &Isometry3<f64> {
        &self.world_from_camera
    }

    /// The settings.
    pub fn config(&self) -> &CameraConfig {
        &self.config
    }

    /// Renders depth and segmentation of `scene`; noise differs from frame to frame but is
    /// reproducible from `noise_seed`.
    pub fn render(&mut self, scene: &[RenderPrimitive]) -> (DepthImage, SegmentationImage) {
        let (w, h) = (self.config.width, self.config.height);
        let tiles = self.tile_lists(scene);
        let tiles_x = w.div_ceil(TILE);
        let mut depth = vec![f64::NAN; w * h];
        let mut ids = vec![segment::BACKGROUND; w * h];
        let noise = Normal::new(0.0, self.config.depth_noise_std_m).ok();
        let seed = self.config.noise_seed ^ self.frame.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        self.frame += 1;
        depth
            .par_chunks_mut(w)
            .zip(ids.par_chunks_mut(w))
            .enumerate()
            .for_each(|(v, (depth_row, id_row))| {
                let mut rng = ChaCha12Rng::seed_from_u64(
                    seed ^ (v as u64).wrapping_mul(0xD1B5_4A32_D192_ED03),
                );
                for u in 0..w {
                    let candidates = &tiles[(v / TILE) * tiles_x + u / TILE];
                    if let Some((z, id)) = self.cast(scene, candidates, u, v) {
                        let n = match noise {
                            Some(n) if self.config.depth_noise_std_m > 0.0 => n.sample(&mut rng),
                            _ => 0.0,
                        };
                        depth_row[u] = z + n;
                        id_row[u] = id;
                    }
                }
            });
        (
            DepthImage {
                width: w,
                height: h,
                depth_m: depth,
            },
            SegmentationImage {
                width: w,
                height: h,
                ids,
            },
        )
    }

    fn cast(
        &self,
        scene: &[RenderPrimitive],
        candidates: &[u32],
        u: usize,
        v: usize,
    ) -> Option<(f64, u16)> {
        let direction =
            self.world_from_camera.rotation * self.intrinsics.ray_direction(u as f64, v as f64);
        let ray = Ray::new(
            Point3::from(self.world_from_camera.translation.vector),
            direction,
        );
        let mut best: Option<(f64, u16)> = None;
        for &i in candidates {
            let p = &scene[i as usize];
            let limit = best.map_or(self.config.far_m, |b| b.0);
            // With the ray direction's camera z equal to 1, time of impact is depth.
            if let Some(toi) = p.shape.cast_ray(&p.world_from_shape, &ray, limit, true) {
                if toi >= self.config.near_m && best.is_none_or(|b| toi < b.0) {
                    best = Some((toi, p.segment));
                }
            }
        }
        best
    }

    /// For each 16 x 16 tile, the primitives whose projected bounding box overlaps it.
    fn tile_lists(&self, scene: &[RenderPrimitive]) -> Vec<Vec<u32>> {
        let (w, h) = (self.config.width, self.config.height);
        let (tiles_x, tiles_y) = (w.div_ceil(TILE), h.div_ceil(TILE));
        let mut tiles = vec![Vec::new(); tiles_x * tiles_y];
        let camera_from_world = self.world_from_camera.inverse();
        for (i, p) in scene.iter().enumerate() {
            let aabb = p.shape.compute_aabb(&p.world_from_shape);
            let (mut u0, mut v0, mut u1, mut v1) = (
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            );
            let mut whole_image = false;
            for corner in aabb.vertices() {
                let c = camera_from_world * corner;
                match (c.z > 1e-6).then(|| self.intrinsics.project(&c)).flatten() {
                    Some((u, v)) => {
                        u0 = u0.min(u);
                        v0 = v0.min(v);
                        u1 = u1.max(u);
                        v1 = v1.max(v);
                    }
                    None => whole_image = true,
                }
            }
            if whole_image {
                (u0, v0, u1, v1) = (0.0, 0.0, w as f64, h as f64);
            }
            let clamp_tile = |x: f64, n: usize| ((x.max(0.0) as usize) / TILE).min(n - 1);
            if u1 < 0.0 || v1 < 0.0 || u0 > w as f64 || v0 > h as f64 {
                continue;
            }
            for ty in clamp_tile(v0 - 1.0, tiles_y)..=clamp_tile(v1 + 1.0, tiles_y) {
                for tx in clamp_tile(u0 - 1.0, tiles_x)..=clamp_tile(u1 + 1.0, tiles_x) {
                    tiles[ty * tiles_x + tx].push(i as u32);
                }
            }
        }
        tiles
    }
}

/// `world_from_camera` for a camera at `eye` looking at `target` with `up` appearing up.
pub fn look_at(
    eye: &Point3<f64>,
    target: &Point3<f64>,
    up: &Vector3<f64>,
) -> Result<Isometry3<f64>> {
    let forward = target - eye;
    let z = forward
        .try_normalize(1e-12)
        .ok_or(HandSimError::InvalidParameter {
            what: "camera target",
            value: forward.norm(),
            reason: "must differ from the eye",
        })?;
    let x = z
        .cross(up)
        .try_normalize(1e-12)
        .ok_or(HandSimError::InvalidParameter {
            what: "camera up",
            value: up.norm(),
            reason: "must not be parallel to the viewing direction",
        })?;
    let y = z.cross(&x);
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Ok(Isometry3::from_parts(
        Translation3::from(eye.coords),
        UnitQuaternion::from_rotation_matrix(&rotation),
    ))
}
