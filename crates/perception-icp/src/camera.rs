//! Depth images to point clouds (the paper's Eq. 1-5).
//!
//! Conventions: pixel (u, v) with u to the right and v down, integer coordinates at pixel
//! centres, row-major storage (index v * width + u). Camera axes as in OpenCV: x right, y down,
//! z forward along the optical axis; a depth is the camera z of the surface point (not the ray
//! length). The pinhole model is u = fx x / z + cx, v = fy y / z + cy, so back-projection is
//! (x, y, z) = ((u - cx) z / fx, (v - cy) z / fy, z).
//!
//! The paper's Eq. 2-3 use another frame (OpenGL's: x right, y up, z backward, so Z = -depth)
//! and normalised focal lengths f_u = 2 fx / W, f_v = 2 fy / H: X = -(u - c_u) / W * Z * 2 / f_u,
//! Y = (v - c_v) / H * Z * 2 / f_v. [`PaperIntrinsics::back_project`] implements it; it equals the
//! OpenCV point with y and z negated.

use nalgebra::{Isometry3, Point3};

use crate::error::{check_positive, PerceptionError, Result};
use crate::point_cloud::PointCloud;

/// Pinhole intrinsics in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Focal length along u (px).
    pub fx: f64,
    /// Focal length along v (px).
    pub fy: f64,
    /// Principal point u (px).
    pub cx: f64,
    /// Principal point v (px).
    pub cy: f64,
}

impl Intrinsics {
    /// `Err` unless the focal lengths are positive and the principal point finite.
    pub fn new(fx: f64, fy: f64, cx: f64, cy: f64) -> Result<Self> {
        check_positive("fx", fx)?;
        check_positive("fy", fy)?;
        if !(cx.is_finite() && cy.is_finite()) {
            return Err(PerceptionError::InvalidParameter {
                name: "principal point",
                value: cx + cy,
                reason: "must be finite",
            });
        }
        Ok(Self { fx, fy, cx, cy })
    }

    /// Square pixels from a vertical field of view (rad), principal point at the image centre
    /// ((w - 1) / 2, (h - 1) / 2). `Err` on a zero size or a field of view outside (0, pi).
    pub fn from_vertical_fov(width: usize, height: usize, fov_y: f64) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(PerceptionError::InvalidParameter {
                name: "image size",
                value: 0.0,
                reason: "width and height must be > 0",
            });
        }
        if !(fov_y.is_finite() && fov_y > 0.0 && fov_y < std::f64::consts::PI) {
            return Err(PerceptionError::InvalidParameter {
                name: "fov_y",
                value: fov_y,
                reason: "must be in (0, pi) rad",
            });
        }
        let f = 0.5 * height as f64 / (0.5 * fov_y).tan();
        Self::new(
            f,
            f,
            0.5 * (width as f64 - 1.0),
            0.5 * (height as f64 - 1.0),
        )
    }

    /// The camera-frame point at pixel (u, v) and depth z (Eq. 1 and the standard pinhole).
    pub fn back_project(&self, u: f64, v: f64, depth: f64) -> Point3<f64> {
        Point3::new(
            (u - self.cx) * depth / self.fx,
            (v - self.cy) * depth / self.fy,
            depth,
        )
    }

    /// Pixel (u, v) of a camera-frame point in front of the camera.
    pub fn project(&self, p: &Point3<f64>) -> (f64, f64) {
        (self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy)
    }
}

/// The paper's intrinsics (Eq. 2-3): normalised focal lengths f_u = 2 fx / W, f_v = 2 fy / H,
/// principal point (c_u, c_v) in pixels, image size W x H.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperIntrinsics {
    /// Normalised focal length along u.
    pub f_u: f64,
    /// Normalised focal length along v.
    pub f_v: f64,
    /// Principal point u (px).
    pub c_u: f64,
    /// Principal point v (px).
    pub c_v: f64,
    /// Image width W (px).
    pub width: usize,
    /// Image height H (px).
    pub height: usize,
}

impl PaperIntrinsics {
    /// The same camera as `k` for an image of `width` x `height`.
    pub fn from_pinhole(k: &Intrinsics, width: usize, height: usize) -> Self {
        Self {
            f_u: 2.0 * k.fx / width as f64,
            f_v: 2.0 * k.fy / height as f64,
            c_u: k.cx,
            c_v: k.cy,
            width,
            height,
        }
    }

    /// Eq. 1-3 literally: Z = D(u, v) in the paper's (negative, OpenGL) convention.
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> Point3<f64> {
        let (w, h) = (self.width as f64, self.height as f64);
        Point3::new(
            -(u - self.c_u) / w * z * 2.0 / self.f_u,
            (v - self.c_v) / h * z * 2.0 / self.f_v,
            z,
        )
    }
}

/// A depth image: metres per pixel, NaN or 0 where there is no return.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    /// Width (px).
    pub width: usize,
    /// Height (px).
    pub height: usize,
    /// Row-major depths (m).
    pub depth: Vec<f64>,
}

/// A segmentation image: one body id per pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentationImage {
    /// Width (px).
    pub width: usize,
    /// Height (px).
    pub height: usize,
    /// Row-major ids.
    pub ids: Vec<u32>,
}

/// The mask of Eq. 5: keep pixels of one id with a depth in (min, max).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthMask {
    /// The body id to keep (`None`: every id).
    pub id: Option<u32>,
    /// Depths at or below this are dropped (m; default 0).
    pub min_depth: f64,
    /// Depths at or beyond this are dropped (m; default 1.1, the reference's cut).
    pub max_depth: f64,
}

impl Default for DepthMask {
    fn default() -> Self {
        Self {
            id: None,
            min_depth: 0.0,
            max_depth: 1.1,
        }
    }
}

/// Back-projects the masked pixels into the world (Eq. 1-5): p_world = world_from_camera * p.
/// The cloud's sensor origin is the camera centre. `Err` on zero-size or mismatched images, an
/// infinite depth, or a bad mask; NaN and 0 depths are missing returns and are skipped.
pub fn depth_to_cloud(
    depth: &DepthImage,
    segmentation: Option<&SegmentationImage>,
    intrinsics: &Intrinsics,
    world_from_camera: &Isometry3<f64>,
    mask: &DepthMask,
) -> Result<PointCloud> {
    check_image(depth.width, depth.height, depth.depth.len(), "depth image")?;
    if let Some(seg) = segmentation {
        check_image(seg.width, seg.height, seg.ids.len(), "segmentation image")?;
        if (seg.width, seg.height) != (depth.width, depth.height) {
            return Err(PerceptionError::SizeMismatch(format!(
                "segmentation {}x{} vs depth {}x{}",
                seg.width, seg.height, depth.width, depth.height
            )));
        }
    }
    if !(mask.min_depth.is_finite() && mask.max_depth > mask.min_depth) {
        return Err(PerceptionError::InvalidParameter {
            name: "mask depth range",
            value: mask.max_depth,
            reason: "need finite min < max",
        });
    }
    if let Some(index) = depth.depth.iter().position(|d| d.is_infinite()) {
        return Err(PerceptionError::NonFinite {
            what: "depth",
            index,
        });
    }
    let mut points = Vec::new();
    for (i, &z) in depth.depth.iter().enumerate() {
        if z.is_nan() || z <= mask.min_depth || z >= mask.max_depth {
            continue;
        }
        if let (Some(id), Some(seg)) = (mask.id, segmentation) {
            if seg.ids[i] != id {
                continue;
            }
        }
        let (u, v) = ((i % depth.width) as f64, (i / depth.width) as f64);
        points.push(world_from_camera * intrinsics.back_project(u, v, z));
    }
    let mut cloud = PointCloud::new(points)?;
    cloud.sensor_origin = Some(world_from_camera * Point3::origin());
    Ok(cloud)
}

fn check_image(width: usize, height: usize, len: usize, what: &str) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(PerceptionError::SizeMismatch(format!(
            "{what} has zero size {width}x{height}"
        )));
    }
    if len != width * height {
        return Err(PerceptionError::SizeMismatch(format!(
            "{what}: {len} pixels for {width}x{height}"
        )));
    }
    Ok(())
}
