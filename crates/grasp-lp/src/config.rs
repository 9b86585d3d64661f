//! The margin problem's configuration; `Default` is the paper's LP (Section II-C).

use crate::error::{check_positive, GraspError, Result};

/// Which wrench components must balance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum WrenchSpace {
    /// The paper's 3 x 3n grasp matrix: fx, fy and the torque about z.
    #[default]
    Planar,
    /// The full 6 x 3n grasp matrix: force and torque.
    Spatial,
}

/// How the friction cone is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Formulation {
    /// Polyhedral cone of `facets` facets plus the normal row (Eq. 15-18): a linear program.
    #[default]
    Lp,
    /// The exact circular cone: a second-order cone program (beyond the paper).
    Socp,
}

/// Which friction coefficient the cone rows carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum ConeModel {
    /// |f_t| <= mu f_n: facet rows mu f_n - d_j . f_t >= eta. The default, and what the
    /// experiments use.
    #[default]
    Standard,
    /// Eq. 15 as printed: rows [mu cos t, mu sin t, 1], which bound |f_t| by f_n / mu (a cone
    /// of coefficient 1 / mu). For reproducing the paper.
    Paper,
}

/// Parameters of the margin problem.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MarginConfig {
    /// Friction coefficient of the hand's contacts (default 0.3, the paper's LP).
    pub mu: f64,
    /// Facets k of the polyhedral cone, at angles 2 pi j / k (Eq. 16; default 4, the
    /// reference code's). LP only.
    pub facets: usize,
    /// Upper bound n_f of each hand contact's normal force (N; default 10).
    pub max_normal_force: f64,
    /// LP or SOCP (default LP).
    pub formulation: Formulation,
    /// Planar (the paper's) or spatial balance (default planar).
    pub wrench_space: WrenchSpace,
    /// Standard or the paper's literal cone rows (default standard).
    pub cone: ConeModel,
    /// Clarabel's iteration cap (default 50).
    pub max_iterations: u32,
    /// Clarabel's absolute and relative duality-gap tolerance (default 1e-7, Clarabel's own
    /// is 1e-8: one or two interior-point iterations sooner, with the constraints and eta
    /// still as tight as the tests of `tests/margin.rs` ask).
    pub gap_tolerance: f64,
}

impl Default for MarginConfig {
    fn default() -> Self {
        Self {
            mu: 0.3,
            facets: 4,
            max_normal_force: 10.0,
            formulation: Formulation::Lp,
            wrench_space: WrenchSpace::Planar,
            cone: ConeModel::Standard,
            max_iterations: 50,
            gap_tolerance: 1e-7,
        }
    }
}

/// The most facets a friction pyramid may have (the LP has a row per facet per contact).
pub const MAX_FACETS: usize = 64;

/// The largest friction coefficient accepted (rubber on rubber is about 1-2).
pub const MAX_MU: f64 = 10.0;

/// The largest normal-force bound accepted (N).
pub const MAX_NORMAL_FORCE: f64 = 1e6;

/// `Err` unless `value` is in (0, `max`], saying `reason` when it is above.
fn check_at_most(name: &'static str, value: f64, max: f64, reason: &'static str) -> Result<()> {
    check_positive(name, value)?;
    if value > max {
        return Err(GraspError::InvalidParameter {
            name,
            value,
            reason,
        });
    }
    Ok(())
}

/// `Err` unless `mu` is in (0, [`MAX_MU`]].
pub(crate) fn check_mu(name: &'static str, mu: f64) -> Result<()> {
    check_at_most(
        name,
        mu,
        MAX_MU,
        "a friction coefficient must be at most 10",
    )
}

/// `Err` unless `force` is in (0, [`MAX_NORMAL_FORCE`]] N.
pub(crate) fn check_force_bound(name: &'static str, force: f64) -> Result<()> {
    check_at_most(
        name,
        force,
        MAX_NORMAL_FORCE,
        "a normal-force bound must be at most 1e6 N",
    )
}

impl MarginConfig {
    /// `Err` naming the first invalid field: `mu` in (0, [`MAX_MU`]], `facets` in
    /// 3..=[`MAX_FACETS`], `max_normal_force` in (0, [`MAX_NORMAL_FORCE`]] N.
    pub fn validate(&self) -> Result<()> {
        check_mu("mu", self.mu)?;
        if !(3..=MAX_FACETS).contains(&self.facets) {
            return Err(GraspError::InvalidParameter {
                name: "facets",
                value: self.facets as f64,
                reason: "a friction pyramid needs 3 to 64 facets",
            });
        }
        check_force_bound("max_normal_force", self.max_normal_force)?;
        if !(self.gap_tolerance.is_finite() && self.gap_tolerance > 0.0 && self.gap_tolerance < 1.0)
        {
            return Err(GraspError::InvalidParameter {
                name: "gap_tolerance",
                value: self.gap_tolerance,
                reason: "must be in (0, 1)",
            });
        }
        if self.max_iterations == 0 {
            return Err(GraspError::InvalidParameter {
                name: "max_iterations",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        Ok(())
    }

    /// (normal coefficient a, tangential coefficient b) of the cone b |f_t| <= a f_n.
    pub(crate) fn cone_coefficients(&self, mu: f64) -> (f64, f64) {
        match self.cone {
            ConeModel::Standard => (mu, 1.0),
            ConeModel::Paper => (1.0, mu),
        }
    }
}
