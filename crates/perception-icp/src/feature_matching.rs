//! Nearest-descriptor matching, the correspondences RANSAC draws from (the paper's Eq. 7):
//! exact brute force, with the searched set transposed into blocks of eight descriptors so one
//! SIMD pass over the 33 bins gives eight squared distances.
//!
//! Summing 33 squared differences one after the other is a chain of dependent adds; the
//! scalar loop this replaces was 29% of a whole pipeline estimate.

use rayon::prelude::*;
use wide::{f32x8, CmpLt};

use crate::fpfh::Fpfh;

const LANES: usize = 8;
const BINS: usize = 33;

/// Descriptors transposed in blocks of [`LANES`]: `blocks[b * BINS + k]` holds bin k of
/// descriptors 8b .. 8b + 7. Lanes past the end hold +inf, so they are never nearest.
struct Blocks {
    blocks: Vec<f32x8>,
}

impl Blocks {
    fn new(set: &[Fpfh]) -> Self {
        let count = set.len().div_ceil(LANES);
        let mut blocks = Vec::with_capacity(count * BINS);
        for b in 0..count {
            for k in 0..BINS {
                let lanes: [f32; LANES] =
                    std::array::from_fn(|l| set.get(b * LANES + l).map_or(f32::INFINITY, |d| d[k]));
                blocks.push(f32x8::from(lanes));
            }
        }
        Self { blocks }
    }

    /// The index of the descriptor nearest to `a` in squared L2 (the lowest index on a tie);
    /// the set must not be empty.
    fn nearest(&self, a: &Fpfh) -> usize {
        let query: [f32x8; BINS] = std::array::from_fn(|k| f32x8::splat(a[k]));
        let mut best = f32x8::splat(f32::INFINITY);
        let mut best_block = f32x8::splat(0.0);
        for (b, block) in self.blocks.chunks_exact(BINS).enumerate() {
            // Two partial sums halve the add chain.
            let (mut even, mut odd) = (f32x8::splat(0.0), f32x8::splat(0.0));
            for (pair, q) in block.chunks(2).zip(query.chunks(2)) {
                let e = q[0] - pair[0];
                even = e.mul_add(e, even);
                if let (Some(t), Some(q)) = (pair.get(1), q.get(1)) {
                    let o = *q - *t;
                    odd = o.mul_add(o, odd);
                }
            }
            let d = even + odd;
            let closer = d.cmp_lt(best);
            best = closer.blend(d, best);
            best_block = closer.blend(f32x8::splat(b as f32), best_block);
        }
        let (d, block) = (best.to_array(), best_block.to_array());
        let mut winner = (f32::INFINITY, usize::MAX);
        for l in 0..LANES {
            let index = block[l] as usize * LANES + l;
            if d[l] < winner.0 || (d[l] == winner.0 && index < winner.1) {
                winner = (d[l], index);
            }
        }
        winner.1
    }
}

/// For each source descriptor its nearest target descriptor (exact, squared L2), as
/// (source, target) pairs; with `mutual`, only pairs that are each other's nearest. Empty
/// if either set is.
pub fn match_features(source: &[Fpfh], target: &[Fpfh], mutual: bool) -> Vec<(usize, usize)> {
    if target.is_empty() || source.is_empty() {
        return Vec::new();
    }
    let targets = Blocks::new(target);
    let forward: Vec<usize> = source.par_iter().map(|a| targets.nearest(a)).collect();
    if !mutual {
        return forward.into_iter().enumerate().collect();
    }
    let sources = Blocks::new(source);
    let backward: Vec<usize> = target.par_iter().map(|b| sources.nearest(b)).collect();
    forward
        .into_iter()
        .enumerate()
        .filter(|&(i, j)| backward[j] == i)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain definition: first index of the smallest squared distance, summed in f64.
    fn nearest_by_definition(a: &Fpfh, set: &[Fpfh]) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (j, b) in set.iter().enumerate() {
            let d: f64 = a.iter().zip(b).map(|(x, y)| f64::from(x - y).powi(2)).sum();
            if d < best.0 {
                best = (d, j);
            }
        }
        best.1
    }

    fn descriptor(seed: usize) -> Fpfh {
        std::array::from_fn(|k| {
            let x = ((seed * 7919 + k * 104_729) % 1_000_003) as f32 / 1_000_003.0;
            (x * 60.0).floor() + x
        })
    }

    #[test]
    fn blocked_search_finds_the_nearest_descriptor() {
        // Set sizes that fill whole blocks and that leave padded lanes.
        for n in [1, 7, 8, 9, 100] {
            let set: Vec<Fpfh> = (0..n).map(descriptor).collect();
            let queries: Vec<Fpfh> = (1000..1060).map(descriptor).collect();
            let blocks = Blocks::new(&set);
            for q in &queries {
                assert_eq!(blocks.nearest(q), nearest_by_definition(q, &set), "n = {n}");
            }
            // A descriptor of the set is its own nearest; of two equal ones, the first.
            for (i, d) in set.iter().enumerate() {
                assert_eq!(blocks.nearest(d), i);
            }
            let mut doubled = set.clone();
            doubled.extend(set.iter().copied());
            let blocks = Blocks::new(&doubled);
            for (i, d) in set.iter().enumerate() {
                assert_eq!(blocks.nearest(d), i, "the first of two equal descriptors");
            }
        }
        assert!(match_features(&[], &[descriptor(0)], false).is_empty());
        assert!(match_features(&[descriptor(0)], &[], true).is_empty());
    }
}
