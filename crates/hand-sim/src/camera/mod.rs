//! A pinhole depth camera with a segmentation image, ray cast against the world's colliders.
//!
//! Conventions (shared with perception-icp's back-projection):
//! - camera frame: x right, y down, z forward along the optical axis (OpenCV);
//! - pixel (u, v): column u in 0..width, row v in 0..height, stored row-major at v * width + u;
//!   pixel centres sit at integer (u, v), and a camera point (x, y, z) projects to
//!   u = fx x / z + cx, v = fy y / z + cy, with cx = (width - 1) / 2, cy = (height - 1) / 2;
//! - depth is z in the camera frame (metres along the optical axis), NaN where no surface is
//!   hit within [near, far].

mod depth_camera;
mod images;
mod intrinsics;

pub use depth_camera::{CameraConfig, DepthCamera, RenderPrimitive};
pub use images::{DepthImage, SegmentationImage};
pub use intrinsics::Intrinsics;
