//! [`RegistrationPipeline`]: the paper's Section II-A 2 as one [`PoseEstimator`].

use std::time::Instant;

use nalgebra::{Isometry3, Point3, Vector3};
use rayon::prelude::*;

pub use crate::axis_sweep::AxisSweep;

use crate::error::{check_positive, PerceptionError, Result};
use crate::feature_matching::match_features;
use crate::fpfh::{compute_fpfh, Fpfh, FpfhConfig};
use crate::hypotheses::{is_ambiguous, Hypothesis, HypothesisConfig, HypothesisScore, NoEvidence};
use crate::icp::{icp, IcpConfig, IcpMetric, IcpResult, IcpTarget};
use crate::nearest_grid::{NearestGrid, NearestPoint};
use crate::normals::{estimate_normals, NormalConfig, NormalOrientation};
use crate::point_cloud::PointCloud;
use crate::pose_blend::blend_poses;
use crate::ransac::{ransac, RansacConfig, RansacStatus};
use crate::voxel::voxel_downsample;

/// The pipeline's parameters. `Default` is the paper's (Section II-A 2 d and the reference code).
#[derive(Debug, Clone, PartialEq)]
pub struct RegistrationConfig {
    /// Voxel size for both clouds (m; default 0.005).
    pub voxel: f64,
    /// Normal estimation (default radius 10 mm, 30 neighbours).
    pub normals: NormalConfig,
    /// FPFH (default radius 25 mm, 100 neighbours).
    pub fpfh: FpfhConfig,
    /// Global registration (default 15 mm, 3 points, 0.9, 50,000, 0.999).
    pub ransac: RansacConfig,
    /// Point-to-point stage (default 10 mm, 200 iterations).
    pub coarse: IcpConfig,
    /// Point-to-plane stage (default 2.5 mm, 500 iterations).
    pub fine: IcpConfig,
    /// Trust alpha in the RANSAC pose against a prior (Eq. 8-9; default 0.01). With a prior
    /// and alpha = 0, RANSAC is skipped.
    pub alpha: f64,
    /// Rotations about a symmetry axis to try after ICP (default none, as the paper).
    pub axis_sweep: Option<AxisSweep>,
    /// The fine ICP fitness below which an estimate's status is [`EstimateStatus::PoorFit`]
    /// (default 0.2). Fitness cannot tell a pose turned about a symmetry axis from the true
    /// one: give `axis_sweep` for a symmetric object.
    pub min_fitness: f64,
    /// The distinct hypotheses an estimate keeps and ranks (default
    /// [`HypothesisConfig::default`]); `None` keeps only the pose the stages above arrive
    /// at, never [`EstimateStatus::Ambiguous`].
    pub hypotheses: Option<HypothesisConfig>,
}

impl RegistrationConfig {
    /// The paper's values with a symmetry-axis sweep and the point-to-point stage capped at 30
    /// iterations (the point-to-plane stage that follows converges from there, as accurate on
    /// the reference case and faster: `cargo bench -p perception-icp`).
    pub fn tuned(axis_sweep: AxisSweep) -> Self {
        Self {
            coarse: IcpConfig {
                max_iterations: 30,
                ..IcpConfig::coarse()
            },
            axis_sweep: Some(axis_sweep),
            ..Self::default()
        }
    }
}

impl Default for RegistrationConfig {
    fn default() -> Self {
        Self {
            voxel: 0.005,
            normals: NormalConfig::default(),
            fpfh: FpfhConfig::default(),
            ransac: RansacConfig::default(),
            coarse: IcpConfig::coarse(),
            fine: IcpConfig::fine(),
            alpha: 0.01,
            axis_sweep: None,
            min_fitness: 0.2,
            hypotheses: Some(HypothesisConfig::default()),
        }
    }
}

/// Milliseconds per stage of one estimate.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StageTimes {
    /// Voxel downsampling of the scan.
    pub downsample_ms: f64,
    /// Scan normals.
    pub normals_ms: f64,
    /// Scan FPFH.
    pub fpfh_ms: f64,
    /// Descriptor matching and RANSAC.
    pub ransac_ms: f64,
    /// Point-to-point ICP.
    pub icp_coarse_ms: f64,
    /// Point-to-plane ICP.
    pub icp_fine_ms: f64,
    /// Symmetry-axis hypotheses.
    pub axis_sweep_ms: f64,
    /// Refining and ranking the distinct hypotheses.
    pub hypotheses_ms: f64,
    /// Everything.
    pub total_ms: f64,
}

/// How an estimate ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum EstimateStatus {
    /// ICP converged from a trusted start.
    Ok,
    /// RANSAC had too few inliers and there was no prior: the pose is a best guess.
    GlobalRegistrationFailed,
    /// The fine ICP did not converge within its iterations.
    NotConverged,
    /// ICP converged, but fewer scan points than [`RegistrationConfig::min_fitness`] lie near
    /// the model: the pose is likely wrong (a wrong model, flipped normals, a bad start).
    PoorFit,
    /// ICP converged on the best hypothesis, but another pose, distinct from it (more than
    /// [`HypothesisConfig::distinct_angle`] apart, no symmetry turn relating them), scores
    /// within [`HypothesisConfig::margin`]: the scan cannot tell them apart (a near-symmetric
    /// object whose distinguishing feature is hidden). [`Estimate::hypotheses`] holds them,
    /// so a caller with other knowledge can choose.
    Ambiguous,
}

impl std::fmt::Display for EstimateStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Ok => "ok",
            Self::GlobalRegistrationFailed => "global registration failed",
            Self::NotConverged => "not converged",
            Self::PoorFit => "poor fit",
            Self::Ambiguous => "ambiguous",
        })
    }
}

impl EstimateStatus {
    /// Whether the estimate can be trusted ([`EstimateStatus::Ok`]).
    pub fn is_ok(self) -> bool {
        self == EstimateStatus::Ok
    }
}

/// A pose estimate with its diagnostics.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// The object's pose.
    pub world_from_object: Isometry3<f64>,
    /// The transform taking scan points into the model frame (its inverse).
    pub model_from_scan: Isometry3<f64>,
    /// Fine ICP fitness (share of scan points within its distance of the model).
    pub fitness: f64,
    /// Fine ICP inlier RMSE (m).
    pub inlier_rmse: f64,
    /// RANSAC's correspondence inliers (0 when skipped).
    pub ransac_inliers: usize,
    /// How it ended.
    pub status: EstimateStatus,
    /// The distinct hypotheses, ranked best first (the estimate's pose is the first); one
    /// without [`RegistrationConfig::hypotheses`].
    pub hypotheses: Vec<Hypothesis>,
    /// Timings.
    pub stage_ms: StageTimes,
}

/// Estimates an object's pose from a scan of it in the world frame.
pub trait PoseEstimator {
    /// The pose of the object seen in `scan` (world frame, with its sensor origin), from
    /// `prior` if given (the previous estimate when tracking; never ground truth).
    fn estimate(&self, scan: &PointCloud, prior: Option<Isometry3<f64>>) -> Result<Estimate>;

    /// As [`PoseEstimator::estimate`], with the caller's `evidence` among the scores that
    /// rank the hypotheses (by default it is ignored: an estimator without hypotheses).
    fn estimate_with(
        &self,
        scan: &PointCloud,
        prior: Option<Isometry3<f64>>,
        evidence: &dyn HypothesisScore,
    ) -> Result<Estimate> {
        let _ = evidence;
        self.estimate(scan, prior)
    }
}

/// A model cloud prepared once: downsampled, outward normals, FPFH, k-d tree.
#[derive(Debug)]
pub(crate) struct PreparedModel {
    pub(crate) points: Vec<Point3<f64>>,
    pub(crate) normals: Vec<Vector3<f64>>,
    pub(crate) features: Vec<Fpfh>,
    pub(crate) tree: NearestGrid,
    /// The model at the fine voxel of [`RegistrationConfig::hypotheses`], for their residual.
    pub(crate) fine: Option<NearestGrid>,
}

/// FPFH + RANSAC, then point-to-point and point-to-plane ICP; the scan is registered onto the
/// model (more accurate for a partial scan than the other way round).
#[derive(Debug)]
pub struct RegistrationPipeline {
    pub(crate) config: RegistrationConfig,
    pub(crate) model: PreparedModel,
}

impl RegistrationPipeline {
    /// Prepares `model` (object frame; its normals are kept if given, else estimated and
    /// oriented away from its centroid). `Err` on a bad config or an unusable model.
    pub fn new(model: &PointCloud, config: RegistrationConfig) -> Result<Self> {
        check_positive("voxel size", config.voxel)?;
        check_positive("alpha + 1", config.alpha + 1.0)?;
        if !(0.0..=1.0).contains(&config.min_fitness) {
            return Err(PerceptionError::InvalidParameter {
                name: "min_fitness",
                value: config.min_fitness,
                reason: "must be in [0, 1]",
            });
        }
        if let Some(h) = &config.hypotheses {
            h.validate(config.voxel)?;
        }
        if model.len() < config.ransac.ransac_n.max(3) {
            return Err(PerceptionError::TooFewPoints {
                what: "model",
                got: model.len(),
                needed: config.ransac.ransac_n.max(3),
            });
        }
        let fine = match &config.hypotheses {
            Some(h) => {
                let points = voxel_downsample(model, h.fine_voxel)?.points;
                Some(NearestGrid::new(
                    &points,
                    h.fine_voxel,
                    h.fine_truncation.max(h.fine_voxel),
                )?)
            }
            None => None,
        };
        let mut down = voxel_downsample(model, config.voxel)?;
        if down.normals.is_none() {
            let c = down.centroid()?;
            estimate_normals(&mut down, &config.normals, NormalOrientation::AwayFrom(c))?;
        }
        let features = compute_fpfh(&down, &config.fpfh)?;
        // Cells of 2 mm, margin past the widest gate (RANSAC's).
        let margin = config
            .ransac
            .max_correspondence_distance
            .max(config.coarse.max_correspondence_distance);
        let tree = NearestGrid::new(&down.points, 0.002, margin)?;
        let normals = down.normals.take().unwrap_or_default();
        Ok(Self {
            config,
            model: PreparedModel {
                points: down.points,
                normals,
                features,
                tree,
                fine,
            },
        })
    }

    /// The configuration.
    pub fn config(&self) -> &RegistrationConfig {
        &self.config
    }

    /// The downsampled model points (object frame).
    pub fn model_points(&self) -> &[Point3<f64>] {
        &self.model.points
    }

    pub(crate) fn target(&self) -> IcpTarget<'_> {
        IcpTarget {
            points: &self.model.points,
            normals: Some(&self.model.normals),
            tree: &self.model.tree,
        }
    }
}

/// sum over source points of min(d^2, tau^2), d the distance to the nearest model point.
pub(crate) fn truncated_score(
    tree: &dyn NearestPoint,
    source: &[Point3<f64>],
    t: &Isometry3<f64>,
    tau: f64,
) -> f64 {
    // Only distances up to tau matter, so a point whose cell has nothing that close (or that
    // is outside the grid) costs no search; and a matrix product is cheaper than rotating
    // each point by the quaternion.
    let (r, shift) = (t.rotation.to_rotation_matrix(), t.translation.vector);
    let tau2 = tau * tau;
    source
        .iter()
        .map(|p| {
            tree.nearest_within(&(r * p + shift), tau)
                .map_or(tau2, |(_, d2)| d2.min(tau2))
        })
        .sum()
}

/// Iterations of the point-to-point runs that only position a hypothesis for a later stage.
const SHORT_COARSE: usize = 15;

fn ms(since: Instant) -> f64 {
    since.elapsed().as_secs_f64() * 1e3
}

/// Where local refinement starts: the global estimate (or the prior) and RANSAC's runners-up.
struct GlobalStart {
    init: Isometry3<f64>,
    alternatives: Vec<Isometry3<f64>>,
    ransac_inliers: usize,
    failed: bool,
}

impl RegistrationPipeline {
    /// The scan downsampled, with normals towards the sensor; `Err` if too few points remain.
    fn prepare_scan(&self, scan: &PointCloud, times: &mut StageTimes) -> Result<PointCloud> {
        let cfg = &self.config;
        let t = Instant::now();
        let mut down = voxel_downsample(scan, cfg.voxel)?;
        times.downsample_ms = ms(t);
        if down.len() < cfg.ransac.ransac_n.max(3) {
            return Err(PerceptionError::TooFewPoints {
                what: "scan after downsampling",
                got: down.len(),
                needed: cfg.ransac.ransac_n.max(3),
            });
        }
        let t = Instant::now();
        estimate_normals(&mut down, &cfg.normals, NormalOrientation::TowardsSensor)?;
        times.normals_ms = ms(t);
        Ok(down)
    }

    /// Global registration (Eq. 7), blended with a prior (Eq. 8-9); with a prior and alpha 0,
    /// the prior alone.
    fn global_start(
        &self,
        down: &PointCloud,
        prior: Option<Isometry3<f64>>,
        times: &mut StageTimes,
    ) -> Result<GlobalStart> {
        let cfg = &self.config;
        if let (Some(p), true) = (prior, cfg.alpha == 0.0) {
            return Ok(GlobalStart {
                init: p,
                alternatives: Vec::new(),
                ransac_inliers: 0,
                failed: false,
            });
        }
        let t = Instant::now();
        let features = compute_fpfh(down, &cfg.fpfh)?;
        times.fpfh_ms = ms(t);
        let t = Instant::now();
        let matches = match_features(&features, &self.model.features, cfg.ransac.mutual);
        let global = ransac(&down.points, &self.target(), &matches, &cfg.ransac)?;
        times.ransac_ms = ms(t);
        let (init, failed) = match prior {
            Some(p) => (blend_poses(&p, &global.transform, cfg.alpha), false),
            None => (
                global.transform,
                global.status == RansacStatus::TooFewInliers,
            ),
        };
        Ok(GlobalStart {
            init,
            alternatives: global.alternatives.clone(),
            ransac_inliers: global.inliers,
            failed,
        })
    }

    /// Without a prior: a short point-to-point run from RANSAC's best and from each
    /// runner-up, one per core, scored by the truncated fit; the first lowest wins.
    fn best_hypothesis(&self, down: &PointCloud, start: &GlobalStart) -> Result<Isometry3<f64>> {
        let cfg = &self.config;
        let short = IcpConfig {
            max_iterations: SHORT_COARSE.min(cfg.coarse.max_iterations),
            ..cfg.coarse
        };
        let target = self.target();
        let hypotheses: Vec<&Isometry3<f64>> = std::iter::once(&start.init)
            .chain(&start.alternatives)
            .collect();
        let runs: Vec<(f64, Isometry3<f64>)> = hypotheses
            .par_iter()
            .map(|hypothesis| {
                let run = icp(
                    &down.points,
                    &target,
                    hypothesis,
                    IcpMetric::PointToPoint,
                    &short,
                )?;
                let s = truncated_score(&self.model.tree, &down.points, &run.transform, 0.004);
                Ok((s, run.transform))
            })
            .collect::<Result<_>>()?;
        let (mut best, mut pose) = (f64::INFINITY, start.init);
        for (s, t) in runs {
            if s < best {
                (best, pose) = (s, t);
            }
        }
        Ok(pose)
    }

    /// Point-to-point then point-to-plane ICP from `start_pose` (Eq. 10), then the axis sweep
    /// if configured; with the sweep's other candidates, best first.
    fn refine(
        &self,
        down: &PointCloud,
        start_pose: &Isometry3<f64>,
        times: &mut StageTimes,
    ) -> Result<(IcpResult, Vec<Isometry3<f64>>)> {
        let cfg = &self.config;
        let target = self.target();
        // With a sweep to follow (it reruns the full coarse stage) a short run is enough here.
        let first = match cfg.axis_sweep {
            Some(_) => IcpConfig {
                max_iterations: SHORT_COARSE.min(cfg.coarse.max_iterations),
                ..cfg.coarse
            },
            None => cfg.coarse,
        };
        let t = Instant::now();
        let coarse = icp(
            &down.points,
            &target,
            start_pose,
            IcpMetric::PointToPoint,
            &first,
        )?;
        times.icp_coarse_ms += ms(t);
        let t = Instant::now();
        let mut fine = icp(
            &down.points,
            &target,
            &coarse.transform,
            IcpMetric::PointToPlane,
            &cfg.fine,
        )?;
        times.icp_fine_ms = ms(t);
        let mut others = Vec::new();
        if let Some(sweep) = &cfg.axis_sweep {
            let t = Instant::now();
            let candidates = self.sweep(sweep, &down.points, &fine.transform)?;
            let best = match candidates.split_first() {
                Some((best, rest)) => {
                    others = rest.to_vec();
                    *best
                }
                None => fine.transform,
            };
            // The coarse gate again, so the few points that fix the rotation about the axis
            // (the nub) pull it in, then the fine stage.
            let again = icp(
                &down.points,
                &target,
                &best,
                IcpMetric::PointToPoint,
                &cfg.coarse,
            )?;
            fine = icp(
                &down.points,
                &target,
                &again.transform,
                IcpMetric::PointToPlane,
                &cfg.fine,
            )?;
            times.axis_sweep_ms = ms(t);
        }
        Ok((fine, others))
    }
}

impl PoseEstimator for RegistrationPipeline {
    fn estimate(&self, scan: &PointCloud, prior: Option<Isometry3<f64>>) -> Result<Estimate> {
        self.estimate_with(scan, prior, &NoEvidence)
    }

    fn estimate_with(
        &self,
        scan: &PointCloud,
        prior: Option<Isometry3<f64>>,
        evidence: &dyn HypothesisScore,
    ) -> Result<Estimate> {
        let start = Instant::now();
        let mut times = StageTimes::default();
        let down = self.prepare_scan(scan, &mut times)?;
        let prior_model_from_scan = prior.map(|p| p.inverse());
        let global = self.global_start(&down, prior_model_from_scan, &mut times)?;
        let t = Instant::now();
        let start_pose = if prior_model_from_scan.is_none() && !global.alternatives.is_empty() {
            self.best_hypothesis(&down, &global)?
        } else {
            global.init
        };
        times.icp_coarse_ms = ms(t);
        let (fine, swept) = self.refine(&down, &start_pose, &mut times)?;
        // The sweep's candidates, then the prior. Global registration's runners-up already lost
        // to the start on the truncated fit of their short runs, and ranking them again found
        // no first frame more on validation (docs/notes/2026-12-22-never-the-wrong-branch.md).
        let candidates: Vec<Isometry3<f64>> =
            swept.into_iter().chain(prior_model_from_scan).collect();
        let t = Instant::now();
        let hypotheses = self.ranked_hypotheses(&down, fine, &candidates, evidence)?;
        times.hypotheses_ms = ms(t);
        times.total_ms = ms(start);
        let best = hypotheses
            .first()
            .copied()
            .ok_or(PerceptionError::InvalidInput(
                "registration kept no hypothesis".into(),
            ))?;
        let margin = self
            .config
            .hypotheses
            .map_or(f64::NEG_INFINITY, |h| h.margin);
        let status = if global.failed {
            EstimateStatus::GlobalRegistrationFailed
        } else if best.fitness.is_nan() || best.fitness < self.config.min_fitness {
            EstimateStatus::PoorFit
        } else if is_ambiguous(&hypotheses, margin) {
            EstimateStatus::Ambiguous
        } else if !best.converged {
            EstimateStatus::NotConverged
        } else {
            EstimateStatus::Ok
        };
        if status != EstimateStatus::Ok {
            log::debug!(
                "registration {status}: fitness {:.3}, {} hypotheses, {:.1} ms",
                best.fitness,
                hypotheses.len(),
                times.total_ms
            );
        }
        Ok(Estimate {
            world_from_object: best.world_from_object,
            model_from_scan: best.model_from_scan,
            fitness: best.fitness,
            inlier_rmse: best.inlier_rmse,
            ransac_inliers: global.ransac_inliers,
            status,
            hypotheses,
            stage_ms: times,
        })
    }
}
