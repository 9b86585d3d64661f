//! Fast Point Feature Histograms (Rusu, Blodow and Beetz, ICRA 2009): 33 bins, 11 per angle.

use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

use crate::error::{check_positive, PerceptionError, Result};
use crate::neighbours::Neighbours;
use crate::point_cloud::PointCloud;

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

/// The Darboux-frame pair features (alpha, phi, theta, distance) of Rusu et al., with the
/// source chosen as the point whose normal makes the smaller angle with the line (as in PCL
/// and Open3D).
fn pair_features(
    p1: &Point3<f64>,
    n1: &Vector3<f64>,
    p2: &Point3<f64>,
    n2: &Vector3<f64>,
) -> Option<[f64; 3]> {
    let mut d = p2 - p1;
    let dist = d.norm();
    if dist == 0.0 {
        return None;
    }
    let a1 = n1.dot(&d) / dist;
    let a2 = n2.dot(&d) / dist;
    // acos is decreasing: acos|a1| > acos|a2| exactly when |a1| < |a2|.
    let (u, n_t, phi) = if a1.abs() < a2.abs() {
        d = -d;
        (n2, n1, -a2)
    } else {
        (n1, n2, a1)
    };
    let v = d.cross(u);
    let vn = v.norm();
    if vn == 0.0 {
        return None;
    }
    let v = v / vn;
    let w = u.cross(&v);
    let theta = w.dot(n_t).atan2(u.dot(n_t));
    Some([theta, v.dot(n_t), phi])
}

fn bin(value: f64, lo: f64, hi: f64) -> usize {
    (((value - lo) / (hi - lo) * 11.0).floor().max(0.0) as usize).min(10)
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
    let tree = Neighbours::new(&cloud.points)?;
    let points = &cloud.points;
    let neighbourhoods: Vec<Vec<(usize, f64)>> = points
        .par_iter()
        .map(|p| {
            let mut buf = Vec::new();
            tree.nearest_within(p, config.max_neighbours, config.radius, &mut buf);
            buf
        })
        .collect();
    // Simplified point feature histograms: each point with its neighbours.
    let spfh: Vec<Fpfh> = (0..points.len())
        .into_par_iter()
        .map(|i| {
            let mut h = [0f32; 33];
            let others = neighbourhoods[i].iter().filter(|(j, _)| *j != i).count();
            if others == 0 {
                return h;
            }
            let incr = 100.0 / others as f32;
            for &(j, _) in &neighbourhoods[i] {
                if j == i {
                    continue;
                }
                if let Some([t, phi_v, phi]) =
                    pair_features(&points[i], &normals[i], &points[j], &normals[j])
                {
                    h[bin(t, -std::f64::consts::PI, std::f64::consts::PI)] += incr;
                    h[11 + bin(phi_v, -1.0, 1.0)] += incr;
                    h[22 + bin(phi, -1.0, 1.0)] += incr;
                }
            }
            h
        })
        .collect();
    // FPFH: own SPFH plus the neighbours' weighted by 1 / squared distance, each third
    // normalised to 100.
    Ok((0..points.len())
        .into_par_iter()
        .map(|i| {
            let mut f = [0f32; 33];
            let mut sums = [0f32; 3];
            for &(j, d2) in &neighbourhoods[i] {
                if j == i || d2 == 0.0 {
                    continue;
                }
                let w = 1.0 / d2 as f32;
                for k in 0..33 {
                    let v = spfh[j][k] * w;
                    f[k] += v;
                    sums[k / 11] += v;
                }
            }
            for k in 0..33 {
                if sums[k / 11] > 0.0 {
                    f[k] *= 100.0 / sums[k / 11];
                }
                f[k] += spfh[i][k];
            }
            f
        })
        .collect())
}
