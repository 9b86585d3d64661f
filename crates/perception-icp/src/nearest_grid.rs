//! Exact nearest-neighbour queries on a fixed model by a precomputed grid of candidate lists:
//! O(1) cell lookup and a handful of distance checks, for the inner loops of ICP and RANSAC.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use crate::error::{check_positive, PerceptionError, Result};
use crate::kd_tree::KdTree;

/// Nearest point queries on a fixed point set.
pub trait NearestPoint: Sync {
    /// (index, squared distance) of the nearest point to `p`.
    fn nearest(&self, p: &Point3<f64>) -> (usize, f64);

    /// The nearest point if it is within `max_distance` (m), else `None`; a structure may
    /// answer `None` without searching when it knows nothing is that close.
    fn nearest_within(&self, p: &Point3<f64>, max_distance: f64) -> Option<(usize, f64)> {
        let (i, d2) = self.nearest(p);
        (d2 <= max_distance * max_distance).then_some((i, d2))
    }
}

impl NearestPoint for KdTree {
    fn nearest(&self, p: &Point3<f64>) -> (usize, f64) {
        KdTree::nearest(self, p)
    }
}

/// For every cell of side `cell` over the points' bounding box grown by `margin`, the points
/// that can be nearest to some point of the cell: those within d0 + 2 delta of the cell centre,
/// d0 the centre's nearest distance and delta the cell's half diagonal (any query q in the
/// cell has its nearest point within d(q) <= d0 + delta of q, so within d0 + 2 delta of the
/// centre). Queries outside the grown box go to the k-d tree.
#[derive(Debug)]
pub struct NearestGrid {
    points: Vec<Point3<f64>>,
    tree: KdTree,
    origin: Point3<f64>,
    inv_cell: f64,
    counts: [usize; 3],
    offsets: Vec<u32>,
    candidates: Vec<u32>,
    margin: f64,
}

impl NearestGrid {
    /// Builds the grid; `Err` on an empty set, a non-positive cell or margin, or more than
    /// 4 M cells.
    pub fn new(points: &[Point3<f64>], cell: f64, margin: f64) -> Result<Self> {
        check_positive("grid cell", cell)?;
        check_positive("grid margin", margin)?;
        let tree = KdTree::new(points)?;
        let mut lo = points[0];
        let mut hi = points[0];
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let origin = lo - Vector3::repeat(margin);
        let extent = hi - lo + Vector3::repeat(2.0 * margin);
        let counts = [0, 1, 2].map(|a| (extent[a] / cell).ceil() as usize + 1);
        let total = counts[0] * counts[1] * counts[2];
        if total > 4 << 20 {
            return Err(PerceptionError::InvalidParameter {
                name: "grid cell",
                value: cell,
                reason: "too fine for the cloud: more than 4 M cells",
            });
        }
        let half_diagonal = cell * 3f64.sqrt() / 2.0;
        let half = cell / 2.0;
        // One z-layer of cells per task, across the cores (about 0.3 s on one for the
        // reference model): each layer's lists and their lengths, joined in layer order.
        let layers: Vec<(Vec<u32>, Vec<u32>)> = (0..counts[2])
            .into_par_iter()
            .map_init(Vec::new, |found, k| {
                let (mut list, mut lengths) =
                    (Vec::new(), Vec::with_capacity(counts[0] * counts[1]));
                for j in 0..counts[1] {
                    for i in 0..counts[0] {
                        let centre = origin
                            + Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * cell;
                        let (_, d0) = tree.nearest(&centre);
                        tree.nearest_within(
                            &centre,
                            points.len(),
                            d0.sqrt() + 2.0 * half_diagonal,
                            found,
                        );
                        found.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
                        let references = &found[..found.len().min(REFERENCES)];
                        let before = list.len();
                        list.extend(
                            found
                                .iter()
                                .filter(|(idx, d2)| {
                                    can_be_nearest(points, half, *idx, *d2, references)
                                })
                                .map(|(idx, _)| *idx as u32),
                        );
                        lengths.push((list.len() - before) as u32);
                    }
                }
                (list, lengths)
            })
            .collect();
        let mut offsets = Vec::with_capacity(total + 1);
        let mut candidates = Vec::with_capacity(layers.iter().map(|l| l.0.len()).sum());
        offsets.push(0);
        for (list, lengths) in layers {
            for n in lengths {
                let last = offsets.last().copied().unwrap_or(0);
                offsets.push(last + n);
            }
            candidates.extend(list);
        }
        Ok(Self {
            points: points.to_vec(),
            tree,
            origin,
            inv_cell: 1.0 / cell,
            counts,
            offsets,
            candidates,
            margin,
        })
    }
}

/// Points of a cell's candidate list that each other candidate is tested against.
const REFERENCES: usize = 4;

/// Whether point `idx` (squared distance `d2` from the cell centre c) can be the nearest
/// point to some q of the cell (half side `h`): for each reference point r it must be at
/// least as close as r somewhere in the cell. |q - p|^2 - |q - r|^2 is linear in q, so its
/// minimum over the cell, at q = c + u with |u_a| <= h, is
/// |c - p|^2 - |c - r|^2 - 2 h sum_a |r_a - p_a|. Failing one reference means never nearest
/// in the cell, so the lists stay exact; they shrink to the points whose Voronoi regions
/// can meet the cell. A slack of 1e-12 m^2 keeps ties and rounding on the safe side.
fn can_be_nearest(
    points: &[Point3<f64>],
    h: f64,
    idx: usize,
    d2: f64,
    references: &[(usize, f64)],
) -> bool {
    let p = points[idx];
    references.iter().all(|&(r, r2)| {
        if r == idx {
            return true;
        }
        let spread = (points[r] - p).abs().sum();
        d2 - r2 - 2.0 * h * spread <= 1e-12
    })
}

impl NearestGrid {
    /// The cell holding `p`, if inside the grid.
    #[inline]
    fn cell_of(&self, p: &Point3<f64>) -> Option<usize> {
        let g = (p - self.origin) * self.inv_cell;
        // Truncation is the floor for the non-negative coordinates inside the grid (and
        // f64::floor is a libm call on baseline x86-64: it was 9% of an ICP iteration).
        let inside = g.x >= 0.0 && g.y >= 0.0 && g.z >= 0.0;
        let (i, j, k) = (g.x as usize, g.y as usize, g.z as usize);
        let inside = inside && i < self.counts[0] && j < self.counts[1] && k < self.counts[2];
        inside.then(|| i + self.counts[0] * (j + self.counts[1] * k))
    }

    #[inline]
    fn scan_cell(&self, c: usize, p: &Point3<f64>) -> (usize, f64) {
        let (a, b) = (self.offsets[c] as usize, self.offsets[c + 1] as usize);
        let mut best = (0usize, f64::INFINITY);
        for &idx in &self.candidates[a..b] {
            let d = (self.points[idx as usize] - p).norm_squared();
            if d < best.1 {
                best = (idx as usize, d);
            }
        }
        best
    }
}

impl NearestPoint for NearestGrid {
    #[inline]
    fn nearest_within(&self, p: &Point3<f64>, max_distance: f64) -> Option<(usize, f64)> {
        match self.cell_of(p) {
            Some(c) => {
                let (i, d2) = self.scan_cell(c, p);
                (d2 <= max_distance * max_distance).then_some((i, d2))
            }
            // Outside the grown box nothing is within the margin.
            None if max_distance <= self.margin => None,
            None => {
                let (i, d2) = self.tree.nearest(p);
                (d2 <= max_distance * max_distance).then_some((i, d2))
            }
        }
    }

    #[inline]
    fn nearest(&self, p: &Point3<f64>) -> (usize, f64) {
        match self.cell_of(p).map(|c| self.scan_cell(c, p)) {
            Some(best) if best.1.is_finite() => best,
            _ => self.tree.nearest(p),
        }
    }
}
