//! Normals by PCA over nearest neighbours, oriented towards a viewpoint or outward.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use rayon::prelude::*;

use crate::error::{check_positive, PerceptionError, Result};
use crate::kd_tree::KdTree;
use crate::point_cloud::PointCloud;

/// How to choose each normal's sign.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum NormalOrientation {
    /// Towards the cloud's sensor origin (a scan); falls back to outward without one.
    TowardsSensor,
    /// Away from this point inside the object (a model: its centroid, say).
    AwayFrom(Point3<f64>),
}

/// Normal estimation parameters; defaults are the paper's (radius 10 mm, 30 neighbours).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalConfig {
    /// Neighbourhood radius (m; default 0.010).
    pub radius: f64,
    /// At most this many neighbours (default 30).
    pub max_neighbours: usize,
}

impl Default for NormalConfig {
    fn default() -> Self {
        Self {
            radius: 0.010,
            max_neighbours: 30,
        }
    }
}

/// Sets `cloud.normals`: the eigenvector of the smallest eigenvalue of each neighbourhood's
/// covariance (at least 3 neighbours, else the nearest 3), signed by `orientation`.
/// `Err` on fewer than 3 points, a bad config, or all points coincident or collinear.
pub fn estimate_normals(
    cloud: &mut PointCloud,
    config: &NormalConfig,
    orientation: NormalOrientation,
) -> Result<()> {
    check_positive("normal radius", config.radius)?;
    if config.max_neighbours < 3 {
        return Err(PerceptionError::InvalidParameter {
            name: "max_neighbours",
            value: config.max_neighbours as f64,
            reason: "must be >= 3",
        });
    }
    if cloud.len() < 3 {
        return Err(PerceptionError::TooFewPoints {
            what: "normal estimation",
            got: cloud.len(),
            needed: 3,
        });
    }
    check_not_degenerate(&cloud.points)?;
    let tree = KdTree::new(&cloud.points)?;
    let inside = match orientation {
        NormalOrientation::AwayFrom(p) => p,
        NormalOrientation::TowardsSensor => cloud.centroid()?,
    };
    let sensor = match orientation {
        NormalOrientation::TowardsSensor => cloud.sensor_origin,
        NormalOrientation::AwayFrom(_) => None,
    };
    let points = &cloud.points;
    let normals: Vec<Vector3<f64>> = points
        .par_iter()
        .map_init(Vec::new, |buf, p| {
            tree.nearest_within(p, config.max_neighbours, config.radius, buf);
            if buf.len() < 3 {
                tree.nearest_within(p, 3, f64::INFINITY, buf);
            }
            let n = pca_normal(points, buf);
            let flip = match sensor {
                Some(s) => n.dot(&(s - p)) < 0.0,
                None => n.dot(&(p - inside)) < 0.0,
            };
            if flip {
                -n
            } else {
                n
            }
        })
        .collect();
    cloud.normals = Some(normals);
    Ok(())
}

fn pca_normal(points: &[Point3<f64>], neighbours: &[(usize, f64)]) -> Vector3<f64> {
    let n = neighbours.len() as f64;
    let mean: Vector3<f64> = neighbours
        .iter()
        .map(|(i, _)| points[*i].coords)
        .sum::<Vector3<f64>>()
        / n;
    let mut cov = Matrix3::zeros();
    for (i, _) in neighbours {
        let d = points[*i].coords - mean;
        cov += d * d.transpose();
    }
    let eig = SymmetricEigen::new(cov);
    let k = eig.eigenvalues.imin();
    eig.eigenvectors.column(k).into_owned()
}

/// `Err` if all points coincide or lie on one line.
pub(crate) fn check_not_degenerate(points: &[Point3<f64>]) -> Result<()> {
    let Some(first) = points.first() else {
        return Err(PerceptionError::EmptyCloud("degeneracy check"));
    };
    let far = points
        .iter()
        .map(|p| (p - first).norm())
        .fold(0.0, f64::max);
    if far < 1e-9 {
        return Err(PerceptionError::Degenerate("all points coincide".into()));
    }
    let Some(a) = points
        .iter()
        .max_by(|x, y| (*x - first).norm().total_cmp(&(*y - first).norm()))
    else {
        return Err(PerceptionError::EmptyCloud("degeneracy check"));
    };
    let dir = (a - first).normalize();
    let off_line = points
        .iter()
        .map(|p| (p - first - dir * dir.dot(&(p - first))).norm())
        .fold(0.0, f64::max);
    if off_line < 1e-9 * far.max(1.0) {
        return Err(PerceptionError::Degenerate(
            "all points are collinear".into(),
        ));
    }
    Ok(())
}
