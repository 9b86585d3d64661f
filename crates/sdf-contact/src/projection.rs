//! The result of a contact projection and the objective both projectors share (Eq. 13).

use nalgebra::{DMatrix, DVector};

use crate::contact_model::{ContactEval, ContactModel};

/// How a projection ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ProjectionStatus {
    /// Every |SDF_f| < epsilon.
    Converged,
    /// The iteration cap came first.
    MaxIterations,
    /// No step decreased the objective any more (Levenberg-Marquardt only).
    Stalled,
}

impl std::fmt::Display for ProjectionStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Converged => f.write_str("converged"),
            Self::MaxIterations => f.write_str("stopped at the iteration cap"),
            Self::Stalled => f.write_str("stalled: no step decreased the objective"),
        }
    }
}

/// The outcome of [`crate::ContactProjector::project`]: not converging is data, not an error.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The projected configuration q*.
    pub q: DVector<f64>,
    /// Updates of q taken.
    pub iterations: usize,
    /// Evaluations of the contact model.
    pub evaluations: usize,
    /// Signed distance per contact at q* (m).
    pub residuals: DVector<f64>,
    /// max_f |SDF_f| at q* (m).
    pub max_residual: f64,
    /// |q*_object - q_object,0| over the object's coordinates (l2, q's units).
    pub object_drift: f64,
    /// How it ended.
    pub status: ProjectionStatus,
}

impl Projection {
    /// True when every contact is within epsilon of the surface.
    pub fn converged(&self) -> bool {
        self.status == ProjectionStatus::Converged
    }
}

/// Eq. 13 with the optional smoothness term: 1/2 (sum_f SDF_f^2 + lambda |dq_object|^2
/// + mu |q - q_prev|^2), relative to the object's start and the previous q.
pub(crate) struct Objective<'a> {
    pub object_dofs: &'a [usize],
    pub object_start: Vec<f64>,
    pub q_prev: Option<&'a DVector<f64>>,
    pub lambda: f64,
    pub mu: f64,
}

impl<'a> Objective<'a> {
    pub fn new<M: ContactModel + ?Sized>(
        model: &'a M,
        q0: &DVector<f64>,
        q_prev: Option<&'a DVector<f64>>,
        lambda: f64,
        mu: f64,
    ) -> Self {
        let object_dofs = model.object_dofs();
        Self {
            object_dofs,
            object_start: object_dofs.iter().map(|&i| q0[i]).collect(),
            q_prev,
            lambda,
            mu: if q_prev.is_some() { mu } else { 0.0 },
        }
    }

    pub fn object_drift(&self, q: &DVector<f64>) -> f64 {
        self.object_dofs
            .iter()
            .zip(&self.object_start)
            .map(|(&i, s)| (q[i] - s).powi(2))
            .sum::<f64>()
            .sqrt()
    }

    pub fn cost(&self, q: &DVector<f64>, eval: &ContactEval) -> f64 {
        0.5 * eval.distances.norm_squared() + self.regulariser_cost(q)
    }

    /// The regularisers' part of the cost: lambda/2 drift^2 + mu/2 |q - q_prev|^2.
    pub fn regulariser_cost(&self, q: &DVector<f64>) -> f64 {
        let mut c = self.lambda * self.object_drift(q).powi(2);
        if let Some(prev) = self.q_prev {
            c += self.mu * (q - prev).norm_squared();
        }
        0.5 * c
    }

    /// Adds the gradient of the regularisers to `g`.
    pub fn add_regulariser_gradient(&self, q: &DVector<f64>, g: &mut DVector<f64>) {
        for (&i, s) in self.object_dofs.iter().zip(&self.object_start) {
            g[i] += self.lambda * (q[i] - s);
        }
        if let Some(prev) = self.q_prev {
            g.axpy(self.mu, &(q - prev), 1.0);
        }
    }

    /// The proximal step of the regularisers with step `eta` (Algorithm 1, line 3: "apply
    /// regularization to penalize object motion"): q <- argmin_x of |x - q|^2 / (2 eta) plus
    /// lambda/2 |x_object - q_object,0|^2 plus mu/2 |x - q_prev|^2, solved entry by entry.
    /// Unlike a gradient step on the same terms it is stable for any eta * lambda.
    pub fn proximal_step(&self, q: &mut DVector<f64>, eta: f64) {
        let mut weight = DVector::from_element(q.len(), 1.0);
        let mut pulled = q.clone();
        if let Some(prev) = self.q_prev {
            pulled.axpy(eta * self.mu, prev, 1.0);
            weight.add_scalar_mut(eta * self.mu);
        }
        for (&i, s) in self.object_dofs.iter().zip(&self.object_start) {
            pulled[i] += eta * self.lambda * s;
            weight[i] += eta * self.lambda;
        }
        *q = pulled.component_div(&weight);
    }

    /// Adds the Gauss-Newton Hessian of the regularisers to `h`.
    pub fn add_regulariser_hessian(&self, h: &mut DMatrix<f64>) {
        for &i in self.object_dofs {
            h[(i, i)] += self.lambda;
        }
        if self.q_prev.is_some() {
            for i in 0..h.nrows() {
                h[(i, i)] += self.mu;
            }
        }
    }
}

pub(crate) fn max_abs(v: &DVector<f64>) -> f64 {
    v.iter().fold(0.0, |m, d| m.max(d.abs()))
}

/// Scales `step` down to l2 norm `max_norm` if it is longer.
pub(crate) fn clip(step: &mut DVector<f64>, max_norm: f64) {
    let n = step.norm();
    if n > max_norm {
        *step *= max_norm / n;
    }
}

pub(crate) fn clamp(q: &mut DVector<f64>, limits: &[(f64, f64)]) {
    for (v, (lo, hi)) in q.iter_mut().zip(limits) {
        *v = v.clamp(*lo, *hi);
    }
}
