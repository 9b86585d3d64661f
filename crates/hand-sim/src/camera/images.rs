//! Depth and segmentation images.

/// Depth in metres along the optical axis, row-major, NaN where nothing was hit.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthImage {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height` depths, pixel (u, v) at `v * width + u`.
    pub depth_m: Vec<f64>,
}

impl DepthImage {
    /// Depth at column u, row v.
    pub fn get(&self, u: usize, v: usize) -> Option<f64> {
        (u < self.width)
            .then(|| self.depth_m.get(v * self.width + u).copied())
            .flatten()
    }
}

/// Segmentation ids ([`crate::segment`]), row-major like [`DepthImage`].
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentationImage {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// `width * height` ids.
    pub ids: Vec<u16>,
}

impl SegmentationImage {
    /// Id at column u, row v.
    pub fn get(&self, u: usize, v: usize) -> Option<u16> {
        (u < self.width)
            .then(|| self.ids.get(v * self.width + u).copied())
            .flatten()
    }
}
