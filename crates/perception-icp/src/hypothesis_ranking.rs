//! The pipeline's last stage: its distinct hypotheses refined, scored and ranked.

use nalgebra::Isometry3;
use rayon::prelude::*;

use crate::error::Result;
use crate::hypotheses::{distinct, fine_residual, Hypothesis, HypothesisConfig, HypothesisScore};
use crate::icp::{icp, IcpConfig, IcpMetric, IcpResult};
use crate::pipeline::RegistrationPipeline;
use crate::point_cloud::PointCloud;

impl RegistrationPipeline {
    /// `best` (the stages' result) and the distinct `candidates` after it (model_from_scan,
    /// best first) up to the configured count, each refined, scored by the fine residual of
    /// the downsampled scan `down` plus `evidence`, deduplicated and ranked best first. Without
    /// [`crate::RegistrationConfig::hypotheses`], `best` alone, unscored.
    pub(crate) fn ranked_hypotheses(
        &self,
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
            .map(|start| self.refine_alternative(config, down, start))
            .collect::<Result<_>>()?;
        let mut ranked: Vec<Hypothesis> = std::iter::once(best)
            .chain(refined)
            .collect::<Vec<_>>()
            .par_iter()
            .map(|run| {
                let residual = fine_residual(
                    fine_model,
                    &down.points,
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

    /// `config`'s point-to-point iterations, then its point-to-plane iterations, from
    /// `start` (the point-to-point run skipped at 0 iterations; at least 1 point-to-plane).
    fn refine_alternative(
        &self,
        config: &HypothesisConfig,
        down: &PointCloud,
        start: &Isometry3<f64>,
    ) -> Result<IcpResult> {
        let cfg = &self.config;
        let target = self.target();
        let mut pose = *start;
        if config.refine_coarse_iterations > 0 {
            let coarse = IcpConfig {
                max_iterations: config.refine_coarse_iterations,
                ..cfg.coarse
            };
            pose = icp(
                &down.points,
                &target,
                &pose,
                IcpMetric::PointToPoint,
                &coarse,
            )?
            .transform;
        }
        let fine = IcpConfig {
            max_iterations: config.refine_fine_iterations.max(1),
            ..cfg.fine
        };
        icp(&down.points, &target, &pose, IcpMetric::PointToPlane, &fine)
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
