//! An SDF sampled on a regular grid, read back by trilinear interpolation.

use nalgebra::{Point3, Vector3};

use crate::error::{check_finite, check_positive, Result, SdfError};
use crate::sdf::Sdf;

/// A signed distance field sampled at the nodes of an axis-aligned grid.
///
/// Inside the grid the value is the trilinear interpolation of the nodes and the gradient is
/// the interpolant's exact gradient (so it matches finite differences of the value; its norm is
/// close to, not exactly, 1). Outside the grid, the value at the nearest grid point plus the
/// distance to it, which keeps the field conservative and its gradient pointing back.
#[derive(Debug, Clone)]
pub struct GridSdf {
    min: Point3<f64>,
    cell: f64,
    counts: [usize; 3],
    values: Vec<f64>,
}

impl GridSdf {
    /// Samples `sdf` on the box `[min, max]` with cubic cells of side `cell` (m).
    /// `Err` on a non-finite or empty box, a non-positive cell, or more than 64 M nodes.
    pub fn sample<S: Sdf>(sdf: &S, min: Point3<f64>, max: Point3<f64>, cell: f64) -> Result<Self> {
        check_finite("grid min", min.coords.as_slice())?;
        check_finite("grid max", max.coords.as_slice())?;
        check_positive("grid cell", cell)?;
        let extent = max - min;
        if extent.iter().any(|e| *e <= 0.0) {
            return Err(SdfError::InvalidParameter {
                name: "grid max - min",
                value: extent.min(),
                reason: "every side of the box must be > 0",
            });
        }
        let counts = [0, 1, 2].map(|i| (extent[i] / cell).ceil() as usize + 1);
        let total = counts[0]
            .saturating_mul(counts[1])
            .saturating_mul(counts[2]);
        if total > 64 << 20 {
            return Err(SdfError::InvalidParameter {
                name: "grid cell",
                value: cell,
                reason: "too fine: more than 64 M nodes",
            });
        }
        let mut values = Vec::with_capacity(total);
        for k in 0..counts[2] {
            for j in 0..counts[1] {
                for i in 0..counts[0] {
                    let p = min + Vector3::new(i as f64, j as f64, k as f64) * cell;
                    values.push(sdf.distance(&p));
                }
            }
        }
        Ok(Self {
            min,
            cell,
            counts,
            values,
        })
    }

    /// Node counts along x, y, z.
    pub fn counts(&self) -> [usize; 3] {
        self.counts
    }

    /// Cell side (m).
    pub fn cell(&self) -> f64 {
        self.cell
    }

    fn node(&self, i: usize, j: usize, k: usize) -> f64 {
        self.values[i + self.counts[0] * (j + self.counts[1] * k)]
    }

    /// Trilinear value and gradient at a point inside the grid's box.
    fn interpolate(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let g = (p - self.min) / self.cell;
        let mut base = [0usize; 3];
        let mut t = [0.0; 3];
        for a in 0..3 {
            let last = self.counts[a] - 2;
            let cell = (g[a].floor().max(0.0) as usize).min(last);
            base[a] = cell;
            t[a] = (g[a] - cell as f64).clamp(0.0, 1.0);
        }
        let [i, j, k] = base;
        let c = |di, dj, dk| self.node(i + di, j + dj, k + dk);
        let (tx, ty, tz) = (t[0], t[1], t[2]);
        // Interpolate along x, then y, then z; the gradient follows by the product rule.
        let x00 = c(0, 0, 0) + tx * (c(1, 0, 0) - c(0, 0, 0));
        let x10 = c(0, 1, 0) + tx * (c(1, 1, 0) - c(0, 1, 0));
        let x01 = c(0, 0, 1) + tx * (c(1, 0, 1) - c(0, 0, 1));
        let x11 = c(0, 1, 1) + tx * (c(1, 1, 1) - c(0, 1, 1));
        let y0 = x00 + ty * (x10 - x00);
        let y1 = x01 + ty * (x11 - x01);
        let value = y0 + tz * (y1 - y0);
        let dx00 = c(1, 0, 0) - c(0, 0, 0);
        let dx10 = c(1, 1, 0) - c(0, 1, 0);
        let dx01 = c(1, 0, 1) - c(0, 0, 1);
        let dx11 = c(1, 1, 1) - c(0, 1, 1);
        let dx0 = dx00 + ty * (dx10 - dx00);
        let dx1 = dx01 + ty * (dx11 - dx01);
        let dx = dx0 + tz * (dx1 - dx0);
        let dy = (x10 - x00) + tz * ((x11 - x01) - (x10 - x00));
        let dz = y1 - y0;
        (value, Vector3::new(dx, dy, dz) / self.cell)
    }

    fn max_corner(&self) -> Point3<f64> {
        self.min
            + Vector3::new(
                (self.counts[0] - 1) as f64,
                (self.counts[1] - 1) as f64,
                (self.counts[2] - 1) as f64,
            ) * self.cell
    }
}

impl Sdf for GridSdf {
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let max = self.max_corner();
        let clamped = Point3::from(p.coords.zip_zip_map(
            &self.min.coords,
            &max.coords,
            |v, lo, hi| v.clamp(lo, hi),
        ));
        let outside = p - clamped;
        let gap = outside.norm();
        if gap == 0.0 {
            return self.interpolate(p);
        }
        let (d, _) = self.interpolate(&clamped);
        (d + gap, outside / gap)
    }
}
