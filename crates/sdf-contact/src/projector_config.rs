//! Configuration of the [`crate::ContactProjector`], with the paper's values as defaults.

use crate::error::{check_non_negative, check_positive, Result, SdfError};

/// Which algorithm [`crate::ContactProjector::project`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum ProjectionMethod {
    /// The paper's Algorithm 1: fixed-rate gradient steps with per-contact rates (Eq. 11-14).
    #[default]
    GradientDescent,
    /// Damped Gauss-Newton on the same residuals (beyond the paper).
    LevenbergMarquardt,
    /// Algorithm 1's direction with a backtracking step (beyond the paper): the step
    /// halves until the rate-weighted objective decreases, so a `step_size` too large for
    /// the problem does not oscillate. Uses `rates`, `step_size` and the regularisers as
    /// gradient descent does.
    BacktrackingGradientDescent,
}

/// Parameters of the contact projection. `Default` is the paper's setting (Section II-B).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ProjectorConfig {
    /// The algorithm (default: gradient descent, as in the paper).
    pub method: ProjectionMethod,
    /// Stop when max_f |SDF_f| < epsilon (m; default 1.5e-3, the paper's).
    pub epsilon: f64,
    /// Iteration cap (default 200).
    pub max_iterations: usize,
    /// Rate scales alpha_f of Eq. 14: one per contact, or a single one for every contact
    /// (default [0.01, 0.05, 0.01]: index, middle, thumb, the paper's three fingers; for
    /// another contact count give one per contact, or use [`ProjectorConfig::uniform_rate`]).
    /// Gradient descent (both kinds) only.
    pub rates: Vec<f64>,
    /// Base step eta of Eq. 11 (rad^2 / m^2; default 1000): the step is
    /// -eta * sum_f alpha_f SDF_f grad_q SDF_f, followed by the proximal step of the object
    /// and smoothness terms with the same eta (the backtracking descent's first try; it
    /// halves from there). Gradient descent (both kinds) only.
    pub step_size: f64,
    /// lambda of Eq. 13: weight of the object's displacement |q_object - q_object,0|^2
    /// (m^2 of squared distance per rad^2; default 0.01, so 1 mm of residual weighs as much as
    /// 10 mrad of object motion).
    pub object_weight: f64,
    /// Weight mu of |q - q_prev|^2 (beyond the paper; default 0, off). With a `q_prev` given
    /// to [`crate::ContactProjector::project`], it keeps the fingertips from jumping across
    /// the surface between steps.
    pub smoothness_weight: f64,
    /// l2 bound on one update of q (rad; default 0.05).
    pub max_step_norm: f64,
    /// Initial Levenberg-Marquardt damping, relative to the largest diagonal entry of J^T J
    /// (default 1e-3). LM only.
    pub initial_damping: f64,
}

impl Default for ProjectorConfig {
    fn default() -> Self {
        Self {
            method: ProjectionMethod::GradientDescent,
            epsilon: 1.5e-3,
            max_iterations: 200,
            rates: vec![0.01, 0.05, 0.01],
            step_size: 1000.0,
            object_weight: 0.01,
            smoothness_weight: 0.0,
            max_step_norm: 0.05,
            initial_damping: 1e-3,
        }
    }
}

impl ProjectorConfig {
    /// The default with one rate scale alpha for every contact, whatever their count.
    pub fn uniform_rate(alpha: f64) -> Self {
        Self {
            rates: vec![alpha],
            ..Self::default()
        }
    }

    /// The rate scales of `n` contacts: each its own, or the single one shared by all.
    pub(crate) fn rates_for(&self, n: usize) -> nalgebra::DVector<f64> {
        nalgebra::DVector::from_fn(n, |f, _| match self.rates.as_slice() {
            [alpha] => *alpha,
            rates => rates.get(f).copied().unwrap_or(f64::NAN),
        })
    }

    /// The default with the backtracking gradient descent.
    pub fn backtracking() -> Self {
        Self {
            method: ProjectionMethod::BacktrackingGradientDescent,
            ..Self::default()
        }
    }

    /// The default with Levenberg-Marquardt.
    pub fn levenberg_marquardt() -> Self {
        Self {
            method: ProjectionMethod::LevenbergMarquardt,
            ..Self::default()
        }
    }

    /// `Err` naming the first invalid field.
    pub fn validate(&self) -> Result<()> {
        check_positive("epsilon", self.epsilon)?;
        if self.max_iterations == 0 {
            return Err(SdfError::InvalidParameter {
                name: "max_iterations",
                value: 0.0,
                reason: "must be >= 1",
            });
        }
        for rate in &self.rates {
            check_positive("rates (alpha_f)", *rate)?;
        }
        check_positive("step_size", self.step_size)?;
        check_non_negative("object_weight", self.object_weight)?;
        check_non_negative("smoothness_weight", self.smoothness_weight)?;
        check_positive("max_step_norm", self.max_step_norm)?;
        check_positive("initial_damping", self.initial_damping)?;
        Ok(())
    }
}
