//! Global registration: RANSAC on feature correspondences (the paper's Eq. 7).

use nalgebra::{Isometry3, Point3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use rayon::prelude::*;

use crate::error::{check_positive, PerceptionError, Result};
use crate::icp::{correspondences, IcpTarget};
use crate::kabsch::kabsch;

/// RANSAC parameters; defaults are the reference's (15 mm, 3 points, 0.9, 50,000, 0.999).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacConfig {
    /// Inlier distance after the transform (m; default 0.015).
    pub max_correspondence_distance: f64,
    /// Correspondences per hypothesis (default 3, the minimum).
    pub ransac_n: usize,
    /// Edge-length checker: every pair of sampled points must keep its length to this ratio
    /// between source and target (default 0.9).
    pub edge_length_similarity: f64,
    /// Iteration cap (default 50,000).
    pub max_iterations: usize,
    /// Stop when the best hypothesis is found with this probability (default 0.999).
    pub confidence: f64,
    /// Keep only mutual nearest-descriptor matches (default false: one-way, scan to model).
    pub mutual: bool,
    /// Fewer correspondence inliers than this is a failure (default 6).
    pub min_inliers: usize,
    /// Seed of the hypothesis sampler (results do not depend on the thread count).
    pub seed: u64,
    /// Also return up to this many runner-up hypotheses, distinct from the best and from each
    /// other by 15 deg or 1 cm (default 4), for a caller that can check them another way.
    pub alternatives: usize,
}

impl Default for RansacConfig {
    fn default() -> Self {
        Self {
            max_correspondence_distance: 0.015,
            ransac_n: 3,
            edge_length_similarity: 0.9,
            max_iterations: 50_000,
            confidence: 0.999,
            mutual: false,
            min_inliers: 6,
            seed: 0,
            alternatives: 4,
        }
    }
}

/// How RANSAC ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RansacStatus {
    /// A hypothesis with at least `min_inliers` inliers.
    Success,
    /// The best hypothesis has too few inliers: returned, but not to be trusted.
    TooFewInliers,
}

impl std::fmt::Display for RansacStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Success => f.write_str("success"),
            Self::TooFewInliers => f.write_str("too few inliers"),
        }
    }
}

/// The best hypothesis, refined on its inliers.
#[derive(Debug, Clone, PartialEq)]
pub struct RansacResult {
    /// target_from_source.
    pub transform: Isometry3<f64>,
    /// Correspondences within the inlier distance.
    pub inliers: usize,
    /// Share of source points with a target point within the inlier distance.
    pub fitness: f64,
    /// RMSE of those (m).
    pub inlier_rmse: f64,
    /// Hypotheses drawn.
    pub iterations: usize,
    /// Success or not.
    pub status: RansacStatus,
    /// Runner-up hypotheses (target_from_source), best first, unrefined.
    pub alternatives: Vec<Isometry3<f64>>,
}

/// Hypotheses per generator per round, and generators per round (fixed, so the result does
/// not depend on the number of threads).
const BATCH: usize = 256;
const GENERATORS: u64 = 8;

/// Draws hypotheses from `matches` (source index, target index) and keeps the one with the
/// most correspondence inliers, stopping early at the configured confidence. Batches of
/// hypotheses run in parallel, each with its own seeded generator, so the result is
/// reproducible for a seed. `Err` on a bad config or fewer matches than a hypothesis needs.
pub fn ransac(
    source: &[Point3<f64>],
    target: &IcpTarget<'_>,
    matches: &[(usize, usize)],
    config: &RansacConfig,
) -> Result<RansacResult> {
    check_config(config, matches.len())?;
    let d2 = config.max_correspondence_distance.powi(2);
    let count = |t: &Isometry3<f64>| {
        matches
            .iter()
            .filter(|(i, j)| (t * source[*i] - target.points[*j]).norm_squared() <= d2)
            .count()
    };
    let (top, done) = search(source, target.points, matches, config, &count);
    let best = top.first().copied();
    let alternatives: Vec<Isometry3<f64>> = top.iter().skip(1).map(|(_, t)| *t).collect();
    let (inliers, t) = best.unwrap_or((0, Isometry3::identity()));
    // Refine on all inlier correspondences.
    let inlier_pairs: Vec<(&Point3<f64>, &Point3<f64>)> = matches
        .iter()
        .filter(|(i, j)| (t * source[*i] - target.points[*j]).norm_squared() <= d2)
        .map(|(i, j)| (&source[*i], &target.points[*j]))
        .collect();
    let refined = kabsch(inlier_pairs.iter().copied())
        .filter(|r| count(r) >= inliers)
        .unwrap_or(t);
    let (fitness, inlier_rmse) = fit(source, target, &refined, config);
    let status = if inliers.max(count(&refined)) >= config.min_inliers.max(3) {
        RansacStatus::Success
    } else {
        RansacStatus::TooFewInliers
    };
    Ok(RansacResult {
        transform: refined,
        inliers: count(&refined),
        fitness,
        inlier_rmse,
        iterations: done,
        status,
        alternatives,
    })
}

/// `Err` naming the first setting out of range, or too few correspondences (`matches`).
fn check_config(config: &RansacConfig, matches: usize) -> Result<()> {
    check_positive(
        "max_correspondence_distance",
        config.max_correspondence_distance,
    )?;
    if config.ransac_n < 3 {
        return Err(PerceptionError::InvalidParameter {
            name: "ransac_n",
            value: config.ransac_n as f64,
            reason: "a rigid transform needs >= 3",
        });
    }
    if !(config.confidence > 0.0 && config.confidence < 1.0) {
        return Err(PerceptionError::InvalidParameter {
            name: "confidence",
            value: config.confidence,
            reason: "must be in (0, 1)",
        });
    }
    if matches < config.ransac_n {
        return Err(PerceptionError::TooFewPoints {
            what: "RANSAC correspondences",
            got: matches,
            needed: config.ransac_n,
        });
    }
    Ok(())
}

/// The hypothesis loop: batches of `BATCH` hypotheses on each of `GENERATORS` seeded
/// generators in parallel, until the iteration count that [`RansacConfig::confidence`] asks or
/// the cap; the best distinct hypotheses by `count` (most inliers first) and the iterations.
fn search(
    source: &[Point3<f64>],
    target: &[Point3<f64>],
    matches: &[(usize, usize)],
    config: &RansacConfig,
    count: &(dyn Fn(&Isometry3<f64>) -> usize + Sync),
) -> (Vec<(usize, Isometry3<f64>)>, usize) {
    let keep = config.alternatives + 1;
    let mut top: Vec<(usize, Isometry3<f64>)> = Vec::new();
    let mut needed = config.max_iterations;
    let mut done = 0;
    let mut batch = 0u64;
    while done < needed.min(config.max_iterations) {
        let found: Vec<Vec<(usize, Isometry3<f64>)>> = (0..GENERATORS)
            .into_par_iter()
            .map(|k| {
                let mut rng = ChaCha12Rng::seed_from_u64(
                    config.seed ^ (batch * 1024 + k).wrapping_mul(0x9E37_79B9_7F4A_7C15),
                );
                let mut local: Vec<(usize, Isometry3<f64>)> = Vec::new();
                for _ in 0..BATCH {
                    if let Some(t) = hypothesis(source, target, matches, config, &mut rng) {
                        insert_distinct(&mut local, (count(&t), t), keep);
                    }
                }
                local
            })
            .collect();
        // Merged in generator order: independent of scheduling.
        for local in found {
            for entry in local {
                insert_distinct(&mut top, entry, keep);
            }
        }
        done += BATCH * GENERATORS as usize;
        batch += 1;
        if let Some((n, _)) = top.first() {
            needed = iterations_needed(*n as f64 / matches.len() as f64, config);
        }
    }
    (top, done)
}

/// Fitness (share of source points with a target point within the gate) and inlier RMSE of
/// `transform`.
fn fit(
    source: &[Point3<f64>],
    target: &IcpTarget<'_>,
    transform: &Isometry3<f64>,
    config: &RansacConfig,
) -> (f64, f64) {
    let mut pairs = Vec::new();
    correspondences(
        source,
        target,
        transform,
        config.max_correspondence_distance,
        &mut pairs,
    );
    let fitness = pairs.len() as f64 / source.len() as f64;
    let inlier_rmse = if pairs.is_empty() {
        0.0
    } else {
        (pairs.iter().map(|p| p.2).sum::<f64>() / pairs.len() as f64).sqrt()
    };
    (fitness, inlier_rmse)
}

/// Inserts a hypothesis into a list sorted by inliers (most first), replacing a similar one
/// (within 15 deg and 1 cm) if better, keeping at most `keep`.
fn insert_distinct(
    list: &mut Vec<(usize, Isometry3<f64>)>,
    entry: (usize, Isometry3<f64>),
    keep: usize,
) {
    let similar = |a: &Isometry3<f64>, b: &Isometry3<f64>| {
        a.rotation.angle_to(&b.rotation) < 15f64.to_radians()
            && (a.translation.vector - b.translation.vector).norm() < 0.01
    };
    if let Some(pos) = list.iter().position(|(_, t)| similar(t, &entry.1)) {
        if list[pos].0 >= entry.0 {
            return;
        }
        list.remove(pos);
    }
    let at = list
        .iter()
        .position(|(n, _)| *n < entry.0)
        .unwrap_or(list.len());
    list.insert(at, entry);
    list.truncate(keep.max(1));
}

/// log(1 - confidence) / log(1 - w^n): hypotheses needed for an inlier ratio w.
fn iterations_needed(w: f64, config: &RansacConfig) -> usize {
    let p = w.powi(config.ransac_n as i32);
    if p <= 0.0 {
        return config.max_iterations;
    }
    if p >= 1.0 {
        return 1;
    }
    let n = (1.0 - config.confidence).ln() / (1.0 - p).ln();
    if n.is_finite() {
        (n.ceil() as usize).min(config.max_iterations)
    } else {
        config.max_iterations
    }
}

/// One hypothesis: `ransac_n` distinct matches passing the edge-length check, Kabsch, then the
/// distance check on the sample.
fn hypothesis<R: Rng>(
    source: &[Point3<f64>],
    target: &[Point3<f64>],
    matches: &[(usize, usize)],
    config: &RansacConfig,
    rng: &mut R,
) -> Option<Isometry3<f64>> {
    let mut sample = [0usize; 8];
    let n = config.ransac_n.min(8);
    for s in 0..n {
        loop {
            let pick = rng.gen_range(0..matches.len());
            if !sample[..s].contains(&pick) {
                sample[s] = pick;
                break;
            }
        }
    }
    let pairs = &sample[..n];
    for a in 0..n {
        for b in a + 1..n {
            let (sa, ta) = matches[pairs[a]];
            let (sb, tb) = matches[pairs[b]];
            let ls = (source[sa] - source[sb]).norm();
            let lt = (target[ta] - target[tb]).norm();
            if ls < config.edge_length_similarity * lt || lt < config.edge_length_similarity * ls {
                return None;
            }
        }
    }
    let t = kabsch(
        pairs
            .iter()
            .map(|&k| (&source[matches[k].0], &target[matches[k].1])),
    )?;
    let d2 = config.max_correspondence_distance.powi(2);
    pairs
        .iter()
        .all(|&k| (t * source[matches[k].0] - target[matches[k].1]).norm_squared() <= d2)
        .then_some(t)
}
