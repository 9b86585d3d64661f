//! Nearest-neighbour and radius queries on kiddo's immutable k-d tree.

use std::num::NonZero;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::Point3;

use crate::error::{PerceptionError, Result};

/// A k-d tree over a fixed set of points; items are indices into that set.
pub struct KdTree {
    tree: ImmutableKdTree<f64, 3>,
    len: usize,
}

impl std::fmt::Debug for KdTree {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("KdTree").field("points", &self.len).finish()
    }
}

impl KdTree {
    /// Builds the tree; `Err` on an empty set.
    pub fn new(points: &[Point3<f64>]) -> Result<Self> {
        if points.is_empty() {
            return Err(PerceptionError::EmptyCloud("k-d tree"));
        }
        let coords: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let tree = ImmutableKdTree::new_from_slice(&coords)
            .map_err(|e| PerceptionError::InvalidInput(format!("k-d tree: {e:?}")))?;
        Ok(Self {
            tree,
            len: points.len(),
        })
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: the tree is never empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// (index, squared distance) of the nearest point.
    pub fn nearest(&self, p: &Point3<f64>) -> (usize, f64) {
        let r = self
            .tree
            .query(&[p.x, p.y, p.z])
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute();
        (r.item as usize, r.distance)
    }

    /// Up to `k` nearest points within `radius`, as (index, squared distance), unsorted.
    ///
    /// An unsorted radius query, then a selection of the `k` nearest only when more were
    /// found: cheaper than a bounded k-nearest heap when the radius usually holds fewer than
    /// `k` points (FPFH and normals).
    pub fn nearest_within(
        &self,
        p: &Point3<f64>,
        k: usize,
        radius: f64,
        out: &mut Vec<(usize, f64)>,
    ) {
        out.clear();
        if k == 0 {
            return;
        }
        if radius.is_infinite() {
            let Some(k) = NonZero::new(k) else { return };
            let found = self
                .tree
                .query(&[p.x, p.y, p.z])
                .nearest_n::<SquaredEuclidean<f64>>(k)
                .unsorted()
                .execute();
            out.extend(found.into_iter().map(|r| (r.item as usize, r.distance)));
            return;
        }
        self.tree
            .query(&[p.x, p.y, p.z])
            .within::<SquaredEuclidean<f64>>(radius * radius)
            .unsorted()
            .visit(|r| out.push((r.item as usize, r.distance)));
        keep_nearest(out, k);
    }
}

/// Keeps the `k` nearest of `found` (index, squared distance), unordered; ties by index.
pub(crate) fn keep_nearest(found: &mut Vec<(usize, f64)>, k: usize) {
    if found.len() > k {
        if k == 0 {
            found.clear();
            return;
        }
        found.select_nth_unstable_by(k - 1, |a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        found.truncate(k);
    }
}

#[cfg(test)]
mod tests {
    use super::keep_nearest;
    use rand::{Rng, SeedableRng};

    /// The k smallest by (squared distance, index), as a sorted list of indices.
    fn by_sorting(found: &[(usize, f64)], k: usize) -> Vec<usize> {
        let mut all = found.to_vec();
        all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        let mut kept: Vec<usize> = all.iter().take(k).map(|x| x.0).collect();
        kept.sort_unstable();
        kept
    }

    #[test]
    fn keep_nearest_keeps_the_k_smallest_with_ties_by_index() {
        let mut rng = rand_chacha::ChaCha12Rng::seed_from_u64(11);
        for case in 0..400 {
            let n = rng.gen_range(0..300);
            let k = rng.gen_range(0..120);
            // Coarse values make ties, and some cases are all equal or all zero.
            let levels = [1, 3, 50, 100_000][case % 4];
            let found: Vec<(usize, f64)> = (0..n)
                .map(|i| {
                    let d2 = match case % 7 {
                        5 => 0.0,
                        6 => 4e-4,
                        _ => f64::from(rng.gen_range(0..levels)) * 6.25e-4 / f64::from(levels),
                    };
                    (i * 7 % 1009, d2)
                })
                .collect();
            let mut kept = found.clone();
            keep_nearest(&mut kept, k);
            let mut got: Vec<usize> = kept.iter().map(|x| x.0).collect();
            got.sort_unstable();
            assert_eq!(got, by_sorting(&found, k), "case {case}: n {n}, k {k}");
            // Each kept entry keeps its own distance.
            for x in &kept {
                assert!(found.contains(x), "case {case}: {x:?} is not an input");
            }
        }
    }
}
