//! Point-to-point and point-to-plane ICP onto a fixed target (a model with a k-d tree).

use nalgebra::{Isometry3, Matrix6, Point3, Translation3, UnitQuaternion, Vector3, Vector6};
use rayon::prelude::*;

use crate::error::{check_positive, PerceptionError, Result};
use crate::kabsch::kabsch;
use crate::nearest_grid::NearestPoint;

/// Stopping rule and correspondence gate of one ICP stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpConfig {
    /// Pairs farther apart than this are not correspondences (m).
    pub max_correspondence_distance: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Converged when fitness changes by less than this between iterations.
    pub relative_fitness: f64,
    /// ... and the inlier RMSE by less than this (m).
    pub relative_rmse: f64,
}

impl IcpConfig {
    /// The paper's coarse stage: point-to-point, 10 mm, 200 iterations.
    pub fn coarse() -> Self {
        Self {
            max_correspondence_distance: 0.010,
            max_iterations: 200,
            relative_fitness: 1e-6,
            relative_rmse: 1e-6,
        }
    }

    /// The paper's fine stage: point-to-plane, 2.5 mm, 500 iterations.
    pub fn fine() -> Self {
        Self {
            max_correspondence_distance: 0.0025,
            max_iterations: 500,
            relative_fitness: 1e-6,
            relative_rmse: 1e-6,
        }
    }

    fn validate(&self) -> Result<()> {
        check_positive(
            "max_correspondence_distance",
            self.max_correspondence_distance,
        )?;
        if self.max_iterations == 0 {
            return Err(PerceptionError::InvalidParameter {
                name: "max_iterations",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        Ok(())
    }
}

/// The outcome of an ICP stage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpResult {
    /// target_from_source.
    pub transform: Isometry3<f64>,
    /// Share of source points with a correspondence.
    pub fitness: f64,
    /// RMSE over the correspondences (m).
    pub inlier_rmse: f64,
    /// Iterations run.
    pub iterations: usize,
    /// The fitness and RMSE stopped changing before the cap.
    pub converged: bool,
}

/// A target cloud prepared for ICP: points, optional normals, k-d tree.
pub struct IcpTarget<'a> {
    /// Target points.
    pub points: &'a [Point3<f64>],
    /// Target normals (point-to-plane needs them).
    pub normals: Option<&'a [Vector3<f64>]>,
    /// Nearest-point queries on them (a k-d tree or a [`crate::NearestGrid`]).
    pub tree: &'a dyn NearestPoint,
}

impl std::fmt::Debug for IcpTarget<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IcpTarget")
            .field("points", &self.points.len())
            .field("normals", &self.normals.is_some())
            .finish()
    }
}

/// Which error ICP minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum IcpMetric {
    /// sum |T p - q|^2, solved by Kabsch per iteration.
    PointToPoint,
    /// sum (n_q . (T p - q))^2 (Eq. 10), linearised and solved as a 6 x 6 system.
    PointToPlane,
}

/// Runs ICP of `source` onto `target` from `init` (target_from_source). `Err` on an empty
/// source, a bad config, or point-to-plane without target normals.
pub fn icp(
    source: &[Point3<f64>],
    target: &IcpTarget<'_>,
    init: &Isometry3<f64>,
    metric: IcpMetric,
    config: &IcpConfig,
) -> Result<IcpResult> {
    config.validate()?;
    if source.is_empty() {
        return Err(PerceptionError::EmptyCloud("ICP source"));
    }
    if metric == IcpMetric::PointToPlane && target.normals.is_none() {
        return Err(PerceptionError::InvalidInput(
            "point-to-plane ICP needs target normals".into(),
        ));
    }
    let mut t = *init;
    let (mut fitness, mut rmse) = (0.0, 0.0);
    let mut pairs = Vec::with_capacity(source.len());
    // One correspondence pass per pose: the last pass scores the returned transform.
    let mut iteration = 0;
    loop {
        correspondences(
            source,
            target,
            &t,
            config.max_correspondence_distance,
            &mut pairs,
        );
        let (f, r) = score(&pairs, source.len());
        let converged = iteration > 0
            && (f - fitness).abs() < config.relative_fitness
            && (r - rmse).abs() < config.relative_rmse;
        let step = if converged || iteration == config.max_iterations || pairs.len() < 3 {
            None
        } else {
            match metric {
                IcpMetric::PointToPoint => {
                    let moved: Vec<Point3<f64>> =
                        pairs.iter().map(|(i, _, _)| t * source[*i]).collect();
                    kabsch(
                        moved
                            .iter()
                            .zip(pairs.iter().map(|(_, j, _)| &target.points[*j])),
                    )
                }
                IcpMetric::PointToPlane => point_to_plane_step(source, target, &t, &pairs),
            }
        };
        match step {
            Some(delta) => {
                (fitness, rmse) = (f, r);
                t = delta * t;
                iteration += 1;
            }
            None => {
                return Ok(IcpResult {
                    transform: t,
                    fitness: f,
                    inlier_rmse: r,
                    iterations: iteration,
                    converged,
                });
            }
        }
    }
}

/// (source index, target index, squared distance) of every source point whose nearest target
/// point is within `max_distance`.
pub(crate) fn correspondences(
    source: &[Point3<f64>],
    target: &IcpTarget<'_>,
    t: &Isometry3<f64>,
    max_distance: f64,
    out: &mut Vec<(usize, usize, f64)>,
) {
    // A matrix product is cheaper than rotating by the quaternion point after point.
    let (r, shift) = (t.rotation.to_rotation_matrix(), t.translation.vector);
    let one = |(i, p): (usize, &Point3<f64>)| {
        target
            .tree
            .nearest_within(&(r * p + shift), max_distance)
            .map(|(j, d2)| (i, j, d2))
    };
    out.clear();
    // Measured on 2 cores with the reference scan's 1054 points, after the matrix transform
    // and the floor-free cell lookup: one thread 131 us per ICP iteration, two 146-196 us
    // (waking the pool costs more than the pass), so only large clouds go parallel.
    if source.len() < 4096 {
        out.extend(source.iter().enumerate().filter_map(one));
    } else {
        let found: Vec<_> = source
            .par_iter()
            .enumerate()
            .with_min_len(256)
            .map(one)
            .collect();
        out.extend(found.into_iter().flatten());
    }
}

fn score(pairs: &[(usize, usize, f64)], n: usize) -> (f64, f64) {
    if pairs.is_empty() {
        return (0.0, 0.0);
    }
    let sum: f64 = pairs.iter().map(|(_, _, d2)| d2).sum();
    (
        pairs.len() as f64 / n as f64,
        (sum / pairs.len() as f64).sqrt(),
    )
}

/// One Gauss-Newton step of Eq. 10: r_i = n_i . (p_i - q_i), J_i = [(p_i x n_i)^T, n_i^T].
fn point_to_plane_step(
    source: &[Point3<f64>],
    target: &IcpTarget<'_>,
    t: &Isometry3<f64>,
    pairs: &[(usize, usize, f64)],
) -> Option<Isometry3<f64>> {
    let normals = target.normals?;
    let mut jtj = Matrix6::zeros();
    let mut jtr = Vector6::zeros();
    let (rot, shift) = (t.rotation.to_rotation_matrix(), t.translation.vector);
    for &(i, j, _) in pairs {
        let p = rot * source[i] + shift;
        let n = normals[j];
        let r = n.dot(&(p - target.points[j]));
        let c = p.coords.cross(&n);
        let row = Vector6::new(c.x, c.y, c.z, n.x, n.y, n.z);
        jtj += row * row.transpose();
        jtr += row * r;
    }
    let xi = jtj.cholesky()?.solve(&(-jtr));
    let omega = Vector3::new(xi[0], xi[1], xi[2]);
    Some(Isometry3::from_parts(
        Translation3::new(xi[3], xi[4], xi[5]),
        UnitQuaternion::from_scaled_axis(omega),
    ))
}
