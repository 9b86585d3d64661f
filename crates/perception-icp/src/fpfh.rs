//! Fast Point Feature Histograms (Rusu, Blodow and Beetz, ICRA 2009): 33 bins, 11 per angle.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use wide::f32x4;

use crate::error::{check_positive, PerceptionError, Result};
use crate::pair_features::{for_each_pair_bins, PackedCloud};
use crate::point_cloud::PointCloud;
use crate::radius_grid::{radius_neighbourhoods, Neighbourhoods};

/// One 33-bin descriptor.
pub type Fpfh = [f32; 33];

/// FPFH parameters; defaults are the paper's (radius 25 mm = 5 voxels, 100 neighbours).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FpfhConfig {
    /// Support radius (m; default 0.025).
    pub radius: f64,
    /// At most this many neighbours (default 100).
    pub max_neighbours: usize,
}

impl Default for FpfhConfig {
    fn default() -> Self {
        Self {
            radius: 0.025,
            max_neighbours: 100,
        }
    }
}

/// FPFH of every point; `Err` without normals, on an empty cloud or a bad config.
pub fn compute_fpfh(cloud: &PointCloud, config: &FpfhConfig) -> Result<Vec<Fpfh>> {
    check_positive("fpfh radius", config.radius)?;
    let normals = cloud
        .normals
        .as_ref()
        .ok_or(PerceptionError::InvalidInput("FPFH needs normals".into()))?;
    if cloud.is_empty() {
        return Err(PerceptionError::EmptyCloud("FPFH"));
    }
    let points = &cloud.points;
    let neighbourhoods = radius_neighbourhoods(points, config.radius, config.max_neighbours)?;
    let spfh = simplified_histograms(points, normals, &neighbourhoods, config.max_neighbours);
    // The SPFHs padded to 36 bins, nine SSE registers, so the weighted sum below has no
    // scalar remainder.
    let padded: Vec<[f32x4; 9]> = spfh
        .iter()
        .map(|h| {
            std::array::from_fn(|r| {
                f32x4::new(std::array::from_fn(|l| {
                    h.get(4 * r + l).copied().unwrap_or(0.0)
                }))
            })
        })
        .collect();
    // FPFH: own SPFH plus the neighbours' weighted by 1 / squared distance, each third
    // normalised to 100.
    Ok((0..points.len())
        .into_par_iter()
        .map(|i| {
            // Accumulate all 33 bins at once (the same products and sums, bin by bin, as a
            // loop over the bins), then normalise each third.
            let mut acc = [f32x4::splat(0.0); 9];
            for &(j, d2) in neighbourhoods.get(i) {
                if j == i || d2 == 0.0 {
                    continue;
                }
                let w = f32x4::splat(1.0 / d2 as f32);
                if let Some(row) = padded.get(j) {
                    for (a, s) in acc.iter_mut().zip(row) {
                        *a += *s * w;
                    }
                }
            }
            let mut f = [0f32; 33];
            for (k, v) in f.iter_mut().enumerate() {
                *v = acc[k / 4].as_array_ref()[k % 4];
            }
            for third in 0..3 {
                let bins = &mut f[11 * third..11 * third + 11];
                let sum: f32 = bins.iter().sum();
                let scale = if sum > 0.0 { 100.0 / sum } else { 0.0 };
                for (k, b) in bins.iter_mut().enumerate() {
                    *b = *b * scale + spfh[i][11 * third + k];
                }
            }
            f
        })
        .collect())
}

/// Pieces the SPFH pass is cut into (default 2): each holds a zeroed histogram of the whole
/// cloud, summed at the end; the parity split of the pairs already balances the work (the
/// piece counts measured: this crate's README).
const PIECES: usize = 2;

/// Simplified point feature histograms: each point with its neighbours, every bin worth
/// 100 / (number of neighbours). Each pair's features are computed once for both of its
/// points when each is in the other's neighbourhood (the features are symmetric, see
/// [`for_each_pair_bins`]); a neighbourhood cut at `max_neighbours` can hold a point that
/// does not hold it back, and such pairs are computed for the one side only.
///
/// One function on purpose: it is FPFH's hot loop, one rayon fold whose per-piece state (the
/// piece's histograms and the compaction buffers reused from point to point) is threaded
/// through every point; the setup above the fold and the fold's body share that state.
fn simplified_histograms(
    points: &[Point3<f64>],
    normals: &[Vector3<f64>],
    neighbourhoods: &Neighbourhoods,
    max_neighbours: usize,
) -> Vec<Fpfh> {
    let n = points.len();
    let others: Vec<usize> = (0..n)
        .map(|i| {
            neighbourhoods
                .get(i)
                .iter()
                .filter(|(j, _)| *j != i)
                .count()
        })
        .collect();
    let incr: Vec<f32> = others
        .iter()
        .map(|&c| if c == 0 { 0.0 } else { 100.0 / c as f32 })
        .collect();
    // A neighbourhood that reached the cap holds exactly the points up to its farthest; one
    // below the cap holds every point within the radius (infinity here).
    let farthest: Vec<f64> = (0..n)
        .map(|i| neighbourhoods.get(i))
        .map(|nb| {
            if nb.len() >= max_neighbours {
                nb.iter().map(|x| x.1).fold(0.0, f64::max)
            } else {
                f64::INFINITY
            }
        })
        .collect();
    // Whether i is in j's neighbourhood, given that j is in i's (so within the radius). The
    // common outcomes take no branch; only an exact tie with j's farthest scans j's list.
    let holds = |j: usize, i: usize, d2: f64| {
        let far = farthest.get(j).copied().unwrap_or(f64::INFINITY);
        (d2 < far) | (d2 == far && neighbourhoods.get(j).iter().any(|x| x.0 == i))
    };
    let packed = PackedCloud::new(points, normals);
    let empty = || vec![[0f32; 33]; n];
    (0..n)
        .into_par_iter()
        .with_min_len(n.div_ceil(PIECES).max(1))
        .fold(
            || (empty(), Vec::new(), Vec::new()),
            |(mut h, mut js, mut both), i| {
                let neighbours = neighbourhoods.get(i);
                js.resize(neighbours.len(), 0);
                both.resize(neighbours.len(), false);
                // A branch-free compaction: which pairs this point computes is a coin toss per
                // neighbour, and a branch on it mispredicted half the time.
                let mut len = 0;
                for &(j, d2) in neighbours {
                    let mutual = holds(j, i, d2);
                    // One of the two computes a mutual pair for both: the smaller index when
                    // i + j is even, the larger when odd, so every point owns about half of
                    // its pairs and equal index ranges hold equal work (with "the smaller
                    // index" the first half of the cloud held three quarters of it).
                    let owns = (i < j) == ((i + j) % 2 == 0);
                    if let (Some(js), Some(both)) = (js.get_mut(len), both.get_mut(len)) {
                        (*js, *both) = (j, owns & mutual);
                    }
                    len += usize::from((owns | !mutual) & (j != i));
                }
                js.truncate(len);
                both.truncate(len);
                // Point i's own histogram is counted locally; a pair it computes for both
                // also adds to j's, with weight 0 when not (no branch to mispredict).
                let mut own = [0u32; 33];
                for_each_pair_bins(&packed, i, &js, |k, bins| {
                    for b in bins {
                        if let Some(c) = own.get_mut(b) {
                            *c += 1;
                        }
                    }
                    let j = js.get(k).copied().unwrap_or(i);
                    let w = if both.get(k).copied().unwrap_or(false) {
                        incr[j]
                    } else {
                        0.0
                    };
                    if let Some(hj) = h.get_mut(j) {
                        for b in bins {
                            if let Some(x) = hj.get_mut(b) {
                                *x += w;
                            }
                        }
                    }
                });
                for (x, c) in h[i].iter_mut().zip(own) {
                    *x += c as f32 * incr[i];
                }
                (h, js, both)
            },
        )
        .map(|(h, _, _)| h)
        .reduce(empty, |mut a, b| {
            for (x, y) in a.iter_mut().zip(&b) {
                for (xk, yk) in x.iter_mut().zip(y) {
                    *xk += yk;
                }
            }
            a
        })
}
