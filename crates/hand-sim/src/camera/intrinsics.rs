//! Pinhole intrinsics.

use nalgebra::{Point3, Vector3};

use crate::error::{HandSimError, Result};

/// Pinhole intrinsics in pixels; see the module docs for the conventions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Intrinsics {
    /// Image width (pixels).
    pub width: usize,
    /// Image height (pixels).
    pub height: usize,
    /// Focal length along u (pixels).
    pub fx: f64,
    /// Focal length along v (pixels).
    pub fy: f64,
    /// Principal point, column.
    pub cx: f64,
    /// Principal point, row.
    pub cy: f64,
}

impl Intrinsics {
    /// Square pixels from the vertical field of view (degrees, in (0, 180)).
    pub fn from_vertical_fov(width: usize, height: usize, fov_y_deg: f64) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(HandSimError::InvalidParameter {
                what: "camera width x height",
                value: (width * height) as f64,
                reason: "both must be at least 1 pixel",
            });
        }
        if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) {
            return Err(HandSimError::InvalidParameter {
                what: "camera fov_y_deg",
                value: fov_y_deg,
                reason: "must lie in (0, 180) degrees",
            });
        }
        let fy = height as f64 / 2.0 / (fov_y_deg.to_radians() / 2.0).tan();
        Ok(Self {
            width,
            height,
            fx: fy,
            fy,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
        })
    }

    /// Direction (z = 1) of the ray through pixel (u, v), camera frame.
    pub fn ray_direction(&self, u: f64, v: f64) -> Vector3<f64> {
        Vector3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0)
    }

    /// Camera-frame point of pixel (u, v) at depth z.
    pub fn back_project(&self, u: f64, v: f64, z: f64) -> Point3<f64> {
        Point3::from(self.ray_direction(u, v) * z)
    }

    /// Pixel (u, v) of a camera-frame point in front of the camera.
    pub fn project(&self, p: &Point3<f64>) -> Option<(f64, f64)> {
        (p.z > 0.0).then(|| (self.fx * p.x / p.z + self.cx, self.fy * p.y / p.z + self.cy))
    }
}
