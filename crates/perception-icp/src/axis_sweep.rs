//! [`AxisSweep`]: rotations about an object's symmetry axis (and flips end for end) tried
//! after ICP, for objects whose shape nearly hides their pose about that axis.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use rayon::prelude::*;

use crate::error::Result;
use crate::icp::{icp, IcpConfig, IcpMetric};
use crate::pipeline::{truncated_score, RegistrationPipeline};

/// An object's axis of near-symmetry in its own frame, and how finely to search rotations
/// about it (beyond the paper: the handle is symmetric, only the nub fixes the rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisSweep {
    /// A point on the axis (object frame).
    pub point: Point3<f64>,
    /// The axis direction (object frame).
    pub axis: Unit<Vector3<f64>>,
    /// Hypotheses over a full turn (default 12: every 30 deg).
    pub steps: usize,
    /// Point-to-point iterations (coarse gate) to refine each hypothesis before scoring
    /// (default 6).
    pub refine_iterations: usize,
    /// Truncation of the hypothesis score sum min(d^2, tau^2) (m; default 0.004).
    pub score_truncation: f64,
    /// Also try each rotation upside down (a half turn about an axis across the symmetry
    /// axis, through the scan's centre and shifted along the axis by each of `flip_shifts`):
    /// for objects whose two ends look alike from some views (default true).
    pub flips: bool,
    /// Axial offsets (m) of the flip's pivot from the scan's centre (default -30, 0, 30 mm).
    pub flip_shifts: [f64; 3],
    /// Candidates (by their unrefined score) that are refined and rescored (default 6).
    pub refine_best: usize,
    /// A candidate replaces the sweep's start only if its score is below (1 - keep_margin)
    /// times the start's (default 0: the lowest score wins). For tracking, where the start
    /// is ICP from the previous pose, a margin keeps that pose when the view hides what
    /// breaks the symmetry and the scores are near ties. With
    /// [`crate::RegistrationConfig::hypotheses`], this chooses only the pose the stages refine
    /// in full; the ranking of the hypotheses (the start among them) chooses the estimate.
    pub keep_margin: f64,
    /// The object's exact symmetry about the axis: poses that differ by a multiple of
    /// 2 pi / `symmetry_order` about it are the same pose, never two hypotheses (default 1: no
    /// exact symmetry; 2 for a bar through the axis, symmetric under a half turn).
    pub symmetry_order: u32,
}

impl AxisSweep {
    /// A sweep about `axis` through `point` with the default resolution.
    pub fn new(point: Point3<f64>, axis: Unit<Vector3<f64>>) -> Self {
        Self {
            point,
            axis,
            steps: 12,
            refine_iterations: 6,
            score_truncation: 0.004,
            flips: true,
            flip_shifts: [-0.03, 0.0, 0.03],
            refine_best: 6,
            keep_margin: 0.0,
            symmetry_order: 1,
        }
    }
}

/// `rotation` about `pivot` (both in the frame the result acts in).
pub(crate) fn about(pivot: Vector3<f64>, rotation: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(pivot), UnitQuaternion::identity())
        * Isometry3::from_parts(Translation3::identity(), rotation)
        * Isometry3::from_parts(Translation3::from(-pivot), UnitQuaternion::identity())
}

impl RegistrationPipeline {
    /// Tries rotations of the scan about the model's symmetry axis (and, with `flips`, upside
    /// down), refines each briefly and scores it by the truncated fit. The chosen pose first
    /// (the lowest score, the start kept within `keep_margin`), then the other refined
    /// candidates and the start, best first: the hypotheses a caller may keep.
    pub(crate) fn sweep(
        &self,
        sweep: &AxisSweep,
        source: &[Point3<f64>],
        start: &Isometry3<f64>,
    ) -> Result<Vec<Isometry3<f64>>> {
        let target = self.target();
        let refine = IcpConfig {
            max_iterations: sweep.refine_iterations.max(1),
            ..self.config.coarse
        };
        let score = |t: &Isometry3<f64>| {
            truncated_score(&self.model.tree, source, t, sweep.score_truncation)
        };
        // Rotate about the axis point nearest to the scan's centre, so the overlap stays.
        let centre = source
            .iter()
            .map(|p| (start * p).coords)
            .sum::<Vector3<f64>>()
            / source.len().max(1) as f64;
        let along = sweep.axis.dot(&(centre - sweep.point.coords));
        let pivot_at = |shift: f64| sweep.point.coords + sweep.axis.into_inner() * (along + shift);
        let across = Unit::new_normalize(
            sweep
                .axis
                .cross(&Vector3::x())
                .try_normalize(1e-6)
                .unwrap_or_else(|| sweep.axis.cross(&Vector3::y())),
        );
        let start_score = score(start);
        let mut best = (
            start_score * (1.0 - sweep.keep_margin.clamp(0.0, 1.0)),
            *start,
        );
        let mut candidates: Vec<(Vector3<f64>, UnitQuaternion<f64>)> = Vec::new();
        for k in 0..sweep.steps.max(1) {
            let turn = UnitQuaternion::from_axis_angle(
                &sweep.axis,
                std::f64::consts::TAU * k as f64 / sweep.steps as f64,
            );
            if k > 0 {
                candidates.push((pivot_at(0.0), turn));
            }
            if sweep.flips {
                let flip = UnitQuaternion::from_axis_angle(&across, std::f64::consts::PI) * turn;
                candidates.extend(sweep.flip_shifts.iter().map(|s| (pivot_at(*s), flip)));
            }
        }
        // Score every candidate as it is (cheap), then refine the most promising few.
        // Candidates are independent, so both passes run across the cores; the order of
        // the results, and so the choice, is the sequential one.
        let mut scored: Vec<(f64, Isometry3<f64>)> = candidates
            .into_par_iter()
            .map(|(pivot, rotation)| {
                let t = about(pivot, rotation) * start;
                (score(&t), t)
            })
            .collect();
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        scored.truncate(sweep.refine_best.max(1));
        let refined: Vec<(f64, Isometry3<f64>)> = scored
            .into_par_iter()
            .map(|(_, t)| {
                let candidate =
                    icp(source, &target, &t, IcpMetric::PointToPoint, &refine)?.transform;
                Ok((score(&candidate), candidate))
            })
            .collect::<Result<_>>()?;
        let mut chosen = None;
        for (i, (s, candidate)) in refined.iter().enumerate() {
            if *s < best.0 {
                (best, chosen) = ((*s, *candidate), Some(i));
            }
        }
        let mut others: Vec<(f64, Isometry3<f64>)> = refined
            .iter()
            .enumerate()
            .filter(|(i, _)| Some(*i) != chosen)
            .map(|(_, c)| *c)
            .collect();
        if chosen.is_some() {
            others.push((start_score, *start));
        }
        others.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(std::iter::once(best.1)
            .chain(others.into_iter().map(|(_, t)| t))
            .collect())
    }
}
