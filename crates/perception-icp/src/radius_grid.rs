//! Fixed-radius neighbourhoods of every point of a cloud at once, on a grid of cells of the
//! radius' size: each point scans the 27 cells around its own, and the three cells of a row
//! are contiguous in memory (points are sorted by cell), so a query is 9 linear scans of
//! packed coordinates. For the all-points queries of normals and FPFH this is several times
//! cheaper than one k-d tree query per point; other queries use [`crate::KdTree`]
//! (kiddo), which is also the fallback when the cloud spans too many cells.

use nalgebra::Point3;
use rayon::prelude::*;

use crate::error::{check_positive, Result};
use crate::kd_tree::{keep_nearest, KdTree};

/// Cells per radius: a query scans (2 REACH + 1)^3 cells, (2 + 1 / REACH)^3 radius-cubes
/// in all. REACH 2 scans 58% of the candidates of REACH 1, in 25 rows of 5 cells, and was
/// slower on the reference scan (`cargo bench -p perception-icp`).
const REACH: usize = 1;

/// Above this many cells the grid falls back to the k-d tree.
const MAX_CELLS: usize = 1 << 21;

/// Every point's neighbours: up to `max_neighbours` nearest within `radius`, the point itself
/// included, as (index, squared distance) in no particular order; see [`Neighbourhoods`].
///
/// `Err` on an empty cloud or a non-positive radius.
pub fn radius_neighbourhoods(
    points: &[Point3<f64>],
    radius: f64,
    max_neighbours: usize,
) -> Result<Neighbourhoods> {
    Neighbourhoods::new(points, radius, max_neighbours)
}

/// Points per run of [`Neighbourhoods`].
const RUN: usize = 32;

/// The neighbourhoods of every point of a cloud ([`radius_neighbourhoods`]), stored in runs of
/// 32 points (one buffer per run, filled by one task) rather than one list per point: an
/// allocation and a copy per point were 9% of FPFH.
#[derive(Debug)]
pub struct Neighbourhoods {
    runs: Vec<Run>,
}

/// A run's neighbours, its points' lists one after the other, and where each point's ends.
type Run = (Vec<(usize, f64)>, Vec<usize>);

impl Neighbourhoods {
    /// See [`radius_neighbourhoods`].
    fn new(points: &[Point3<f64>], radius: f64, max_neighbours: usize) -> Result<Self> {
        check_positive("neighbourhood radius", radius)?;
        let Some(grid) = CellGrid::new(points, radius / REACH as f64) else {
            let tree = KdTree::new(points)?;
            return Ok(Self::by_runs(points, |_: &mut Scratch, p, found| {
                tree.nearest_within(p, max_neighbours, radius, found);
            }));
        };
        let r2 = radius * radius;
        Ok(Self::by_runs(points, |scratch, p, found| {
            found.clear();
            grid.within(p, r2, scratch, found);
            keep_nearest(found, max_neighbours);
        }))
    }

    /// Fills the runs in parallel, one task per run: `find(scratch, p, found)` leaves point
    /// `p`'s neighbours in `found`, which is appended to the run.
    fn by_runs(
        points: &[Point3<f64>],
        find: impl Fn(&mut Scratch, &Point3<f64>, &mut Vec<(usize, f64)>) + Sync,
    ) -> Self {
        let runs = (0..points.len().div_ceil(RUN))
            .into_par_iter()
            .map_init(Scratch::default, |scratch, r| {
                let (mut items, mut ends) = (Vec::new(), Vec::with_capacity(RUN));
                let mut found = std::mem::take(&mut scratch.found);
                for p in &points[r * RUN..((r + 1) * RUN).min(points.len())] {
                    find(scratch, p, &mut found);
                    items.extend_from_slice(&found);
                    ends.push(items.len());
                }
                scratch.found = found;
                (items, ends)
            })
            .collect();
        Self { runs }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.runs.iter().map(|r| r.1.len()).sum()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// Each point's neighbours in turn.
    pub fn iter(&self) -> impl Iterator<Item = &[(usize, f64)]> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }

    /// Point `i`'s neighbours (empty for an index out of range).
    pub fn get(&self, i: usize) -> &[(usize, f64)] {
        let Some((items, ends)) = self.runs.get(i / RUN) else {
            return &[];
        };
        let k = i % RUN;
        let start = k
            .checked_sub(1)
            .and_then(|k| ends.get(k))
            .copied()
            .unwrap_or(0);
        let end = ends.get(k).copied().unwrap_or(start);
        items.get(start..end).unwrap_or(&[])
    }
}

/// Per-thread buffers of [`CellGrid::within`].
#[derive(Default)]
struct Scratch {
    d2s: Vec<f64>,
    slots: Vec<(u32, f64)>,
    found: Vec<(usize, f64)>,
}

struct CellGrid {
    lo: [f64; 3],
    inv_cell: f64,
    dims: [usize; 3],
    /// Points sorted by cell: where each cell's run starts (one more entry at the end).
    starts: Vec<u32>,
    /// Sorted coordinates and the original index of each.
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    index: Vec<u32>,
}

impl CellGrid {
    /// `None` if the cloud is empty, not finite or spans more than [`MAX_CELLS`] cells.
    fn new(points: &[Point3<f64>], cell: f64) -> Option<Self> {
        let first = points.first()?;
        let (mut lo, mut hi) = (first.coords, first.coords);
        for p in points {
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        }
        if !(lo.iter().chain(hi.iter()).all(|c| c.is_finite())) || points.len() >= u32::MAX as usize
        {
            return None;
        }
        let inv_cell = 1.0 / cell;
        let mut dims = [0usize; 3];
        for a in 0..3 {
            let span = ((hi[a] - lo[a]) * inv_cell).floor();
            if span > MAX_CELLS as f64 {
                return None;
            }
            dims[a] = span as usize + 1;
        }
        if dims[0].checked_mul(dims[1])?.checked_mul(dims[2])? > MAX_CELLS {
            return None;
        }
        let lo = [lo.x, lo.y, lo.z];
        let mut grid = Self {
            lo,
            inv_cell,
            dims,
            starts: vec![0; dims[0] * dims[1] * dims[2] + 1],
            xs: Vec::with_capacity(points.len()),
            ys: Vec::with_capacity(points.len()),
            zs: Vec::with_capacity(points.len()),
            index: vec![0; points.len()],
        };
        // Counting sort by cell.
        let cells: Vec<usize> = points
            .iter()
            .map(|p| grid.cell_index(grid.cell_of(p)))
            .collect();
        for &c in &cells {
            grid.starts[c + 1] += 1;
        }
        for c in 0..grid.starts.len() - 1 {
            grid.starts[c + 1] += grid.starts[c];
        }
        let mut next = grid.starts.clone();
        for (i, &c) in cells.iter().enumerate() {
            grid.index[next[c] as usize] = i as u32;
            next[c] += 1;
        }
        for &i in &grid.index {
            let p = &points[i as usize];
            grid.xs.push(p.x);
            grid.ys.push(p.y);
            grid.zs.push(p.z);
        }
        Some(grid)
    }

    fn cell_of(&self, p: &Point3<f64>) -> [usize; 3] {
        let c = |a: usize, v: f64| {
            let k = ((v - self.lo[a]) * self.inv_cell).floor();
            if k <= 0.0 {
                0
            } else {
                (k as usize).min(self.dims[a] - 1)
            }
        };
        [c(0, p.x), c(1, p.y), c(2, p.z)]
    }

    fn cell_index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// All points within sqrt(r2) of `p` (whose cell must be the one it was sorted into,
    /// as for the cloud's own points), appended to `out`; `d2s` is scratch.
    fn within(&self, p: &Point3<f64>, r2: f64, scratch: &mut Scratch, out: &mut Vec<(usize, f64)>) {
        let [cx, cy, cz] = self.cell_of(p);
        let x0 = cx.saturating_sub(REACH);
        let x1 = (cx + REACH).min(self.dims[0] - 1);
        let mut len = 0;
        for z in cz.saturating_sub(REACH)..=(cz + REACH).min(self.dims[2] - 1) {
            for y in cy.saturating_sub(REACH)..=(cy + REACH).min(self.dims[1] - 1) {
                let from = self.starts[self.cell_index([x0, y, z])] as usize;
                let to = self.starts[self.cell_index([x1, y, z]) + 1] as usize;
                let n = to.saturating_sub(from);
                let (xs, ys, zs) = (&self.xs[from..to], &self.ys[from..to], &self.zs[from..to]);
                let index = &self.index[from..to];
                // Two passes: the distances (independent, vectorised: every slice has length
                // n, so the bounds checks go), then a branch-free compaction whose only
                // carried dependency is the count. One fused loop carried the whole distance
                // computation into the next store's address.
                if scratch.d2s.len() < n {
                    scratch.d2s.resize(n, 0.0);
                }
                let d2s = &mut scratch.d2s[..n];
                for k in 0..n {
                    let (dx, dy, dz) = (xs[k] - p.x, ys[k] - p.y, zs[k] - p.z);
                    d2s[k] = dx * dx + dy * dy + dz * dz;
                }
                // The slots only grow, so they are not cleared point after point.
                let slots = &mut scratch.slots;
                if slots.len() < len + n {
                    slots.resize(len + n, (0, 0.0));
                }
                for (&i, &d2) in index.iter().zip(d2s.iter()) {
                    if let Some(slot) = slots.get_mut(len) {
                        *slot = (i, d2);
                    }
                    len += usize::from(d2 <= r2);
                }
            }
        }
        out.extend(scratch.slots[..len].iter().map(|&(i, d2)| (i as usize, d2)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn grid_neighbourhoods_equal_the_k_d_tree_s() {
        let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(3);
        let points: Vec<Point3<f64>> = (0..2000)
            .map(|_| {
                Point3::new(
                    rng.gen_range(-0.1..0.1),
                    rng.gen_range(-0.05..0.05),
                    rng.gen_range(0.0..0.2),
                )
            })
            .collect();
        let tree = KdTree::new(&points).unwrap_or_else(|e| panic!("{e}"));
        for (radius, k) in [(0.025, 100), (0.01, 30), (0.02, 5)] {
            let grid = radius_neighbourhoods(&points, radius, k).unwrap_or_else(|e| panic!("{e}"));
            let mut truncated = 0;
            for (i, found) in grid.iter().enumerate() {
                let mut expected = Vec::new();
                tree.nearest_within(&points[i], k, radius, &mut expected);
                let mut a: Vec<usize> = found.iter().map(|x| x.0).collect();
                let mut b: Vec<usize> = expected.iter().map(|x| x.0).collect();
                a.sort_unstable();
                b.sort_unstable();
                assert_eq!(a, b, "point {i}, radius {radius}, k {k}");
                truncated += usize::from(found.len() == k);
            }
            if k == 5 {
                assert!(
                    truncated > 100,
                    "radius {radius}, k {k}: the cap bit {truncated} times"
                );
            }
        }
    }

    /// A cloud spanning more cells than the grid takes goes through the k-d tree, with the
    /// same neighbourhoods, runs and indexing.
    #[test]
    fn a_cloud_too_wide_for_the_grid_falls_back_to_the_k_d_tree() {
        let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(4);
        let points: Vec<Point3<f64>> = (0..300)
            .map(|k| {
                // Clusters 100 m apart along a diagonal: far more than 2^21 cells of 25 mm.
                let c = f64::from(k % 3) * 100.0;
                Point3::new(
                    c + rng.gen_range(-0.05..0.05),
                    c + rng.gen_range(-0.05..0.05),
                    rng.gen_range(-0.05..0.05),
                )
            })
            .collect();
        assert!(CellGrid::new(&points, 0.025).is_none());
        let tree = KdTree::new(&points).unwrap_or_else(|e| panic!("{e}"));
        let found = radius_neighbourhoods(&points, 0.025, 10).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(found.len(), points.len());
        for (i, p) in points.iter().enumerate() {
            let mut expected = Vec::new();
            tree.nearest_within(p, 10, 0.025, &mut expected);
            assert_eq!(found.get(i), expected.as_slice(), "point {i}");
        }
        assert!(found.get(points.len()).is_empty());
    }
}
