//! FPFH against its definition (Rusu, Blodow and Beetz 2009), written out plainly in f64: the
//! optimised descriptor (shared pairs, SIMD f32 features, a polynomial atan2, padded sums)
//! must give the same histograms.
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use nalgebra::{Point3, Vector3};
use perception_icp::*;
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

const BINS: usize = 11;

/// Up to `k` nearest within `radius` (the point itself included), by (distance, index).
fn neighbourhood(points: &[Point3<f64>], i: usize, radius: f64, k: usize) -> Vec<(usize, f64)> {
    let mut all: Vec<(usize, f64)> = points
        .iter()
        .enumerate()
        .map(|(j, p)| (j, (p - points[i]).norm_squared()))
        .filter(|x| x.1 <= radius * radius)
        .collect();
    all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    all.truncate(k);
    all
}

/// The three bins of the pair (i, j), or None when the pair has no Darboux frame.
fn pair_bins(p: &[Point3<f64>], n: &[Vector3<f64>], i: usize, j: usize) -> Option<[usize; 3]> {
    let d = p[j] - p[i];
    let dist = d.norm();
    if dist == 0.0 {
        return None;
    }
    let line = d / dist;
    // The source is the point whose normal makes the smaller angle with the line.
    let (u, n_t, line) = if n[i].dot(&line).abs() >= n[j].dot(&line).abs() {
        (n[i], n[j], line)
    } else {
        (n[j], n[i], -line)
    };
    let v = line.cross(&u);
    if v.norm() == 0.0 {
        return None;
    }
    let v = v / v.norm();
    let w = u.cross(&v);
    let theta = w.dot(&n_t).atan2(u.dot(&n_t));
    let phi_v = v.dot(&n_t);
    let phi = u.dot(&line);
    let bin = |x: f64, lo: f64, hi: f64| {
        (((x - lo) / (hi - lo) * BINS as f64).floor() as i64).clamp(0, BINS as i64 - 1) as usize
    };
    let pi = std::f64::consts::PI;
    Some([
        bin(theta, -pi, pi),
        BINS + bin(phi_v, -1.0, 1.0),
        2 * BINS + bin(phi, -1.0, 1.0),
    ])
}

fn fpfh_by_definition(cloud: &PointCloud, radius: f64, k: usize) -> Vec<[f64; 33]> {
    let (p, n) = (&cloud.points, cloud.normals.as_ref().unwrap());
    let hoods: Vec<Vec<(usize, f64)>> = (0..p.len())
        .map(|i| neighbourhood(p, i, radius, k))
        .collect();
    let spfh: Vec<[f64; 33]> = (0..p.len())
        .map(|i| {
            let others: Vec<usize> = hoods[i].iter().map(|x| x.0).filter(|&j| j != i).collect();
            let mut h = [0.0; 33];
            for &j in &others {
                if let Some(bins) = pair_bins(p, n, i, j) {
                    for b in bins {
                        h[b] += 100.0 / others.len() as f64;
                    }
                }
            }
            h
        })
        .collect();
    (0..p.len())
        .map(|i| {
            let mut f = [0.0; 33];
            for &(j, d2) in &hoods[i] {
                if j != i && d2 > 0.0 {
                    for b in 0..33 {
                        f[b] += spfh[j][b] / d2;
                    }
                }
            }
            for third in 0..3 {
                let sum: f64 = f[11 * third..11 * third + 11].iter().sum();
                for b in 11 * third..11 * third + 11 {
                    f[b] = if sum > 0.0 { f[b] * 100.0 / sum } else { 0.0 } + spfh[i][b];
                }
            }
            f
        })
        .collect()
}

#[test]
fn fpfh_matches_its_definition_on_a_scan() {
    let mut rng = ChaCha12Rng::seed_from_u64(5);
    let truth = common::random_pose(&mut rng);
    let camera = common::camera_for(&truth, &mut rng);
    let mut cloud = voxel_downsample(&common::scan(&truth, camera, 0.0015, 41), 0.005).unwrap();
    estimate_normals(
        &mut cloud,
        &NormalConfig::default(),
        NormalOrientation::TowardsSensor,
    )
    .unwrap();
    let config = FpfhConfig::default();
    let fast = compute_fpfh(&cloud, &config).unwrap();
    let slow = fpfh_by_definition(&cloud, config.radius, config.max_neighbours);
    // A pair whose feature lies within f32 rounding of a bin edge (or whose two normals make
    // angles with the line within rounding of each other) may land in another bin: that
    // moves 100 / (neighbours) of its points' SPFHs, and a little of every FPFH that sums
    // them. Such moves are rare; anything wrong in the sums or weights moves far more.
    let (mut moved, mut mass) = (0.0, 0.0);
    let mut off = 0;
    for (a, b) in fast.iter().zip(&slow) {
        let diff: f64 = (0..33).map(|k| (f64::from(a[k]) - b[k]).abs()).sum();
        moved += diff;
        mass += b.iter().sum::<f64>();
        off += usize::from(diff > 1e-3);
    }
    let share = moved / mass;
    println!(
        "{} points: {off} differ by more than 1e-3 in total; moved share {share:.2e}",
        cloud.len()
    );
    assert!(share < 1e-4, "moved share {share}");
    assert!(off * 4 <= cloud.len(), "{off} of {} points", cloud.len());
}
