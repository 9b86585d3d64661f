//! The pipeline's last stage: its distinct hypotheses refined, scored and ranked.

use nalgebra::Isometry3;
use rayon::prelude::*;

use crate::error::Result;
use crate::hypotheses::{distinct, fine_residual, Hypothesis, HypothesisScore};
use crate::icp::{icp, IcpConfig, IcpMetric, IcpResult};
use crate::pipeline::RegistrationPipeline;
use crate::point_cloud::PointCloud;
use crate::voxel::voxel_downsample;

/// Point-to-point iterations that bring an alternative hypothesis in before its fine stage.
const ALTERNATIVE_COARSE: usize = 15;
/// Point-to-plane iterations of an alternative hypothesis (enough to score it; the best keeps
/// the full stage it already ran).
const ALTERNATIVE_FINE: usize = 50;

impl RegistrationPipeline {
    /// `best` (the stages' result) and the distinct `candidates` after it (model_from_scan,
    /// best first) up to the configured count, each refined, scored by the fine residual of
    /// `scan` plus `evidence`, deduplicated and ranked best first. Without
    /// [`crate::RegistrationConfig::hypotheses`], `best` alone, unscored.
    pub(crate) fn ranked_hypotheses(
        &self,
        scan: &PointCloud,
        down: &PointCloud,
        best: IcpResult,
        candidates: &[Isometry3<f64>],
        evidence: &dyn HypothesisScore,
    ) -> Result<Vec<Hypothesis>> {
        let (Some(config), Some(fine_model)) = (&self.config.hypotheses, &self.model.fine) else {
            return Ok(vec![hypothesis(&best, 0.0, 0.0)]);
        };
        let sweep = self.config.axis_sweep.as_ref();
        let mut starts: Vec<Isometry3<f64>> = Vec::new();
        for c in candidates {
            if 1 + starts.len() >= config.count {
                break;
            }
            if std::iter::once(&best.transform)
                .chain(&starts)
                .all(|kept| distinct(config, sweep, kept, c))
            {
                starts.push(*c);
            }
        }
        let refined: Vec<IcpResult> = starts
            .par_iter()
            .map(|start| self.refine_alternative(down, start))
            .collect::<Result<_>>()?;
        let fine_scan = voxel_downsample(scan, config.fine_voxel)?.points;
        let mut ranked: Vec<Hypothesis> = std::iter::once(best)
            .chain(refined)
            .collect::<Vec<_>>()
            .par_iter()
            .map(|run| {
                let residual = fine_residual(
                    fine_model,
                    &fine_scan,
                    &run.transform,
                    config.fine_truncation,
                );
                hypothesis(run, residual, evidence.penalty(&run.transform.inverse()))
            })
            .collect();
        // A stable sort: the stages' own result wins a tie.
        ranked.sort_by(|a, b| a.score.total_cmp(&b.score));
        // Refinement may bring two starts to one pose: the better of them stays.
        let mut kept: Vec<Hypothesis> = Vec::with_capacity(ranked.len());
        for h in ranked {
            if kept
                .iter()
                .all(|k| distinct(config, sweep, &k.model_from_scan, &h.model_from_scan))
            {
                kept.push(h);
            }
        }
        Ok(kept)
    }

    /// A short point-to-point run, then a capped point-to-plane run, from `start`.
    fn refine_alternative(&self, down: &PointCloud, start: &Isometry3<f64>) -> Result<IcpResult> {
        let cfg = &self.config;
        let target = self.target();
        let coarse = IcpConfig {
            max_iterations: ALTERNATIVE_COARSE.min(cfg.coarse.max_iterations),
            ..cfg.coarse
        };
        let fine = IcpConfig {
            max_iterations: ALTERNATIVE_FINE.min(cfg.fine.max_iterations),
            ..cfg.fine
        };
        let c = icp(
            &down.points,
            &target,
            start,
            IcpMetric::PointToPoint,
            &coarse,
        )?;
        icp(
            &down.points,
            &target,
            &c.transform,
            IcpMetric::PointToPlane,
            &fine,
        )
    }
}

/// The hypothesis of an ICP run with its fine residual and penalty.
fn hypothesis(run: &IcpResult, fine_residual: f64, penalty: f64) -> Hypothesis {
    Hypothesis {
        world_from_object: run.transform.inverse(),
        model_from_scan: run.transform,
        fitness: run.fitness,
        inlier_rmse: run.inlier_rmse,
        converged: run.converged,
        fine_residual,
        penalty,
        score: fine_residual + penalty,
    }
}
