//! An episode you can watch: one frame per control update from a ray-cast camera, shaded by
//! surface normal, the screwdriver, the table and the hand's links in distinct colours, with
//! the estimated pose's axis and the planned fingertip targets drawn over it; written as a GIF.
//!
//! [`EpisodeVideo`] is the [`crate::StepObserver`] that records frames
//! ([`crate::ClosedLoop::run_observed`]).

use std::path::Path;

use hand_sim::{segment, CameraConfig, DepthCamera, DepthImage, Intrinsics, SegmentationImage};
use nalgebra::Point3;
use screwdriver::{write_atomically, ControlUpdate, Result, StepObserver, TaskError};

/// Shade levels per base colour in the palette.
const LEVELS: usize = 32;
/// Base colours (RGB): background, table, screwdriver, then four for the hand's links.
const BASE: [[u8; 3]; 7] = [
    [28, 32, 40],
    [150, 150, 150],
    [235, 140, 40],
    [70, 130, 220],
    [90, 190, 110],
    [170, 110, 210],
    [210, 200, 90],
];
/// Palette indices of the overlay colours, after the shaded ones.
const AXIS: u8 = (BASE.len() * LEVELS) as u8;
const TARGET: u8 = AXIS + 1;
/// Overlay colours: the estimated axis (cyan), the planned fingertip targets (red).
const OVERLAY: [[u8; 3]; 2] = [[60, 230, 230], [240, 40, 40]];
/// Length of the drawn axis from the tip (m; the handle top is at 0.2).
const AXIS_LENGTH_M: f64 = 0.25;
/// Delay between frames (hundredths of a second: a control update every 0.3 s of video).
const FRAME_DELAY_CS: u16 = 30;

/// Records a frame per control update and writes them as a GIF.
#[derive(Debug)]
pub struct EpisodeVideo {
    camera: DepthCamera,
    /// Palette indices, one image per update, row-major.
    frames: Vec<Vec<u8>>,
}

impl EpisodeVideo {
    /// A recorder whose camera is `camera` without its depth noise. `Err` if the camera's
    /// configuration is invalid or its image is wider or taller than a GIF allows (65,535).
    pub fn new(camera: CameraConfig) -> Result<Self> {
        if camera.width > usize::from(u16::MAX) || camera.height > usize::from(u16::MAX) {
            return Err(TaskError::Invalid {
                name: "video size",
                reason: format!(
                    "{} x {} is larger than a GIF allows",
                    camera.width, camera.height
                ),
            });
        }
        let camera = DepthCamera::new(CameraConfig {
            depth_noise_std_m: 0.0,
            ..camera
        })?;
        Ok(Self {
            camera,
            frames: Vec::new(),
        })
    }

    /// Frames recorded so far.
    pub fn frames(&self) -> usize {
        self.frames.len()
    }

    /// Writes the frames to `path` as a looping GIF, atomically (a kill leaves the old file
    /// or the whole new one). `Err` if no frame was recorded or the file cannot be written.
    pub fn write_gif(&self, path: &Path) -> Result<()> {
        if self.frames.is_empty() {
            return Err(TaskError::Invalid {
                name: "video",
                reason: "no frame was recorded".into(),
            });
        }
        let intrinsics = self.camera.intrinsics();
        let (w, h) = (intrinsics.width as u16, intrinsics.height as u16);
        let palette = palette();
        let mut bytes = Vec::new();
        {
            let gif_error = |e: gif::EncodingError| TaskError::File {
                path: path.display().to_string(),
                message: format!("GIF encoding: {e}"),
            };
            let mut encoder = gif::Encoder::new(&mut bytes, w, h, &palette).map_err(gif_error)?;
            encoder
                .set_repeat(gif::Repeat::Infinite)
                .map_err(gif_error)?;
            for indices in &self.frames {
                let frame = gif::Frame {
                    width: w,
                    height: h,
                    delay: FRAME_DELAY_CS,
                    buffer: std::borrow::Cow::Borrowed(indices),
                    ..gif::Frame::default()
                };
                encoder.write_frame(&frame).map_err(gif_error)?;
            }
        }
        write_atomically(path, &bytes)
    }

    fn overlay(&self, image: &mut [u8], update: &ControlUpdate<'_>) {
        let tip = update.estimate * Point3::origin();
        let top = update.estimate * Point3::new(0.0, 0.0, AXIS_LENGTH_M);
        if let (Some(a), Some(b)) = (self.project(&tip), self.project(&top)) {
            self.line(image, a, b, AXIS);
        }
        for target in update.planned_tips.iter().flatten() {
            if let Some(p) = self.project(target) {
                self.dot(image, p, 4, TARGET);
            }
        }
    }

    /// Pixel coordinates of a world point in front of the camera.
    fn project(&self, world: &Point3<f64>) -> Option<(f64, f64)> {
        let c = self
            .camera
            .world_from_camera()
            .inverse_transform_point(world);
        let k = self.camera.intrinsics();
        (c.z > 1e-6).then(|| (k.fx * c.x / c.z + k.cx, k.fy * c.y / c.z + k.cy))
    }

    fn put(&self, image: &mut [u8], u: i64, v: i64, colour: u8) {
        let k = self.camera.intrinsics();
        if u >= 0 && v >= 0 && (u as usize) < k.width && (v as usize) < k.height {
            image[v as usize * k.width + u as usize] = colour;
        }
    }

    fn line(&self, image: &mut [u8], a: (f64, f64), b: (f64, f64), colour: u8) {
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).clamp(1, 4096);
        for i in 0..=n {
            let s = i as f64 / n as f64;
            let (u, v) = (a.0 + (b.0 - a.0) * s, a.1 + (b.1 - a.1) * s);
            for (du, dv) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                self.put(image, u.round() as i64 + du, v.round() as i64 + dv, colour);
            }
        }
    }

    fn dot(&self, image: &mut [u8], (u, v): (f64, f64), radius: i64, colour: u8) {
        let (u, v) = (u.round() as i64, v.round() as i64);
        for dv in -radius..=radius {
            for du in -radius..=radius {
                if du * du + dv * dv <= radius * radius {
                    self.put(image, u + du, v + dv, colour);
                }
            }
        }
    }
}

impl StepObserver for EpisodeVideo {
    fn on_control_update(&mut self, update: &ControlUpdate<'_>) -> Result<()> {
        let (depth, segmentation) = self.camera.render(&update.world.render_primitives());
        let mut image = shade(&depth, &segmentation, self.camera.intrinsics());
        self.overlay(&mut image, update);
        self.frames.push(image);
        Ok(())
    }
}

/// The palette: each base colour at [`LEVELS`] shades, then the overlay colours (RGB bytes).
fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(3 * 256);
    for base in BASE {
        for level in 0..LEVELS {
            let s = 0.25 + 0.75 * level as f64 / (LEVELS - 1) as f64;
            p.extend(base.iter().map(|&c| (f64::from(c) * s).round() as u8));
        }
    }
    for c in OVERLAY {
        p.extend(c);
    }
    p
}

/// The base colour of a segment: table, screwdriver, or one of four for the hand's links.
fn base_colour(id: u16) -> usize {
    match id {
        segment::BACKGROUND => 0,
        segment::TABLE => 1,
        segment::SCREWDRIVER => 2,
        id if segment::is_hand(id) => 3 + usize::from(id - segment::HAND_LINK_BASE) % 4,
        _ => 1,
    }
}

/// Palette indices of a rendered image: each pixel its segment's colour, lit by the cosine
/// between its surface normal (from the depth image's neighbours) and the view ray.
fn shade(depth: &DepthImage, segmentation: &SegmentationImage, k: &Intrinsics) -> Vec<u8> {
    let (w, h) = (depth.width, depth.height);
    let point = |u: usize, v: usize| -> Option<nalgebra::Vector3<f64>> {
        let z = depth.get(u, v).filter(|z| z.is_finite())?;
        Some(nalgebra::Vector3::new(
            (u as f64 - k.cx) * z / k.fx,
            (v as f64 - k.cy) * z / k.fy,
            z,
        ))
    };
    let mut out = vec![0u8; w * h];
    for v in 0..h {
        for u in 0..w {
            let id = segmentation.get(u, v).unwrap_or(segment::BACKGROUND);
            let base = base_colour(id);
            let level = match point(u, v) {
                None => LEVELS / 2,
                Some(p) => {
                    let same = |uu: usize, vv: usize| {
                        (segmentation.get(uu, vv) == Some(id))
                            .then(|| point(uu, vv))
                            .flatten()
                    };
                    let du = same(u + 1, v).or_else(|| u.checked_sub(1).and_then(|u| same(u, v)));
                    let dv = same(u, v + 1).or_else(|| v.checked_sub(1).and_then(|v| same(u, v)));
                    match (du, dv) {
                        (Some(a), Some(b)) => {
                            let n = (a - p).cross(&(b - p));
                            let cos = (n.dot(&p) / (n.norm() * p.norm()).max(1e-12)).abs();
                            (cos * (LEVELS - 1) as f64).round() as usize
                        }
                        _ => LEVELS / 2,
                    }
                }
            };
            out[v * w + u] = (base * LEVELS + level.min(LEVELS - 1)) as u8;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::expect_used, clippy::unwrap_used)]
    use super::*;

    #[test]
    fn an_empty_video_and_an_oversized_camera_are_errors() {
        let video = EpisodeVideo::new(CameraConfig::default()).unwrap();
        let path = std::env::temp_dir().join(format!("empty-video-{}.gif", std::process::id()));
        assert!(video.write_gif(&path).is_err());
        assert!(!path.exists());
        let wide = CameraConfig {
            width: 70_000,
            ..CameraConfig::default()
        };
        assert!(EpisodeVideo::new(wide).is_err());
    }

    #[test]
    fn the_palette_holds_every_shade_and_the_overlays() {
        assert_eq!(palette().len(), 3 * (usize::from(TARGET) + 1));
        assert!(usize::from(TARGET) < 256);
    }
}
