//! Pose hypotheses: the distinct poses an estimate could not rule out, each refined by ICP
//! and ranked by a fine-scale residual plus any caller's evidence (beyond the paper: a
//! near-symmetric object's pose about its axis rests on a few points of a small feature).

use nalgebra::{Isometry3, Point3, UnitQuaternion};

use crate::axis_sweep::{about, AxisSweep};
use crate::error::{PerceptionError, Result};
use crate::nearest_grid::NearestPoint;

/// How many hypotheses an estimate keeps and how it ranks them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HypothesisConfig {
    /// Distinct hypotheses kept, the estimate's own included (default 4; at least 1).
    pub count: usize,
    /// Two poses whose rotations differ by less than this (rad), and whose translations by
    /// less than `distinct_distance`, are one hypothesis (default 5 deg).
    pub distinct_angle: f64,
    /// The translation below which two poses are one hypothesis (m; default 0.01).
    pub distinct_distance: f64,
    /// The best two distinct hypotheses scoring within this of each other make the estimate
    /// [`crate::EstimateStatus::Ambiguous`] (score units: a share of the scan's points;
    /// default 0.01; finite and >= 0).
    pub margin: f64,
    /// Voxel of the model the fine residual measures the scan against (m; default 0.002; at
    /// most the pipeline's voxel, at which the scan is downsampled).
    pub fine_voxel: f64,
    /// Truncation of the fine residual: a scan point farther than this from the model costs
    /// as much as a missing one (m; default 0.002).
    pub fine_truncation: f64,
    /// Point-to-point iterations that bring an alternative hypothesis in (default 15; the
    /// estimate's own pose keeps the full stages it ran).
    pub refine_coarse_iterations: usize,
    /// Point-to-plane iterations of an alternative hypothesis after them (default 50; at
    /// least 1 runs).
    pub refine_fine_iterations: usize,
}

impl Default for HypothesisConfig {
    fn default() -> Self {
        Self {
            count: 4,
            distinct_angle: 5f64.to_radians(),
            distinct_distance: 0.01,
            margin: 0.01,
            fine_voxel: 0.002,
            fine_truncation: 0.002,
            refine_coarse_iterations: 15,
            refine_fine_iterations: 50,
        }
    }
}

impl HypothesisConfig {
    /// `Err` naming the setting: a count of 0, a margin that is negative or not finite, a
    /// fine voxel that is not positive or is coarser than `coarse_voxel`, a bad truncation or
    /// distinctness threshold.
    pub fn validate(&self, coarse_voxel: f64) -> Result<()> {
        let bad = |name, value, reason| {
            Err(PerceptionError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if self.count == 0 {
            return bad("hypotheses.count", 0.0, "must be at least 1");
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return bad("hypotheses.margin", self.margin, "must be finite and >= 0");
        }
        if !(self.fine_voxel.is_finite() && self.fine_voxel > 0.0) {
            return bad(
                "hypotheses.fine_voxel",
                self.fine_voxel,
                "must be finite and > 0",
            );
        }
        if self.fine_voxel > coarse_voxel {
            return bad(
                "hypotheses.fine_voxel",
                self.fine_voxel,
                "must not be larger than the pipeline's voxel",
            );
        }
        if !(self.fine_truncation.is_finite() && self.fine_truncation > 0.0) {
            return bad(
                "hypotheses.fine_truncation",
                self.fine_truncation,
                "must be finite and > 0",
            );
        }
        for (name, value) in [
            ("hypotheses.distinct_angle", self.distinct_angle),
            ("hypotheses.distinct_distance", self.distinct_distance),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(name, value, "must be finite and >= 0");
            }
        }
        Ok(())
    }
}

/// One pose hypothesis, refined by the pipeline's ICP stages and scored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hypothesis {
    /// The object's pose.
    pub world_from_object: Isometry3<f64>,
    /// Its inverse: scan points into the model frame.
    pub model_from_scan: Isometry3<f64>,
    /// Fine ICP fitness (share of scan points within its distance of the model).
    pub fitness: f64,
    /// Fine ICP inlier RMSE (m).
    pub inlier_rmse: f64,
    /// Whether its fine ICP converged.
    pub converged: bool,
    /// The fine residual: the mean over the downsampled scan of min(d, tau)^2 / tau^2, d the
    /// distance to the model at the fine voxel (0 a perfect fit, 1 nothing near).
    pub fine_residual: f64,
    /// The caller's evidence against it ([`HypothesisScore::penalty`]; 0 without one).
    pub penalty: f64,
    /// What ranks it: `fine_residual + penalty` (lower is better).
    pub score: f64,
}

/// Evidence about a pose from outside the scan: what the caller knows (free space seen by the
/// camera, where a gripper's fingers touch the object). Lower is better; 0 is no objection.
pub trait HypothesisScore: Sync {
    /// The penalty of the object at `world_from_object` (in the score's units, a share of
    /// points: comparable to [`Hypothesis::fine_residual`]).
    fn penalty(&self, world_from_object: &Isometry3<f64>) -> f64;
}

/// No evidence beyond the scan.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoEvidence;

impl HypothesisScore for NoEvidence {
    fn penalty(&self, _: &Isometry3<f64>) -> f64 {
        0.0
    }
}

/// Several kinds of evidence, their penalties summed.
pub struct Evidence<'a>(pub Vec<&'a dyn HypothesisScore>);

impl std::fmt::Debug for Evidence<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Evidence({} scores)", self.0.len())
    }
}

impl HypothesisScore for Evidence<'_> {
    fn penalty(&self, world_from_object: &Isometry3<f64>) -> f64 {
        self.0.iter().map(|e| e.penalty(world_from_object)).sum()
    }
}

/// Whether `a` and `b` (model_from_scan) are distinct hypotheses: no turn of the object's
/// exact symmetry (`sweep.symmetry_order`) takes one to within the thresholds of the other.
pub(crate) fn distinct(
    config: &HypothesisConfig,
    sweep: Option<&AxisSweep>,
    a: &Isometry3<f64>,
    b: &Isometry3<f64>,
) -> bool {
    let order = sweep.map_or(1, |s| s.symmetry_order.max(1));
    (0..order).all(|k| {
        let turned = match sweep {
            Some(s) if k > 0 => symmetry_turn(s, k) * a,
            _ => *a,
        };
        let d = turned.inverse() * b;
        d.rotation.angle() > config.distinct_angle
            || d.translation.vector.norm() > config.distinct_distance
    })
}

/// The k-th turn of the sweep's exact symmetry about its axis (model frame).
fn symmetry_turn(sweep: &AxisSweep, k: u32) -> Isometry3<f64> {
    let angle = std::f64::consts::TAU * f64::from(k) / f64::from(sweep.symmetry_order.max(1));
    about(
        sweep.point.coords,
        UnitQuaternion::from_axis_angle(&sweep.axis, angle),
    )
}

/// The fine residual of `source` (scan frame) under `model_from_scan`: the mean of
/// min(d, tau)^2 / tau^2 over the points, against the fine model `tree`.
pub(crate) fn fine_residual(
    tree: &dyn NearestPoint,
    source: &[Point3<f64>],
    model_from_scan: &Isometry3<f64>,
    tau: f64,
) -> f64 {
    if source.is_empty() {
        return 1.0;
    }
    crate::pipeline::truncated_score(tree, source, model_from_scan, tau)
        / (tau * tau * source.len() as f64)
}

/// The status rule: the best two distinct hypotheses (ranked best first) within `margin`.
pub(crate) fn is_ambiguous(ranked: &[Hypothesis], margin: f64) -> bool {
    ranked
        .get(1)
        .is_some_and(|second| second.score - ranked[0].score < margin)
}
