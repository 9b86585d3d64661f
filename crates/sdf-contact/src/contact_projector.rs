//! [`ContactProjector`]: puts every contact point on the object's surface by moving q.

use nalgebra::DVector;

use crate::contact_model::{check_model, checked_evaluate, ContactModel};
use crate::error::{check_finite, Result, SdfError};
use crate::projection::{clamp, clip, max_abs, Objective, Projection, ProjectionStatus};
use crate::projector_config::{ProjectionMethod, ProjectorConfig};

/// The contact projection of Section II-B, by the paper's gradient descent or by
/// Levenberg-Marquardt ([`ProjectorConfig::method`]).
#[derive(Debug, Clone)]
pub struct ContactProjector {
    config: ProjectorConfig,
}

impl ContactProjector {
    /// `Err` if the config is invalid.
    pub fn new(config: ProjectorConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The configuration.
    pub fn config(&self) -> &ProjectorConfig {
        &self.config
    }

    /// Projects `q0` so that every contact of `model` is within epsilon of its surface,
    /// penalising object motion (Eq. 13) and, with `q_prev` and a smoothness weight, distance
    /// to the previous configuration. `Err` on bad input (NaN, wrong lengths, a model whose
    /// evaluation has the wrong shape); a projection that does not converge is `Ok` with its
    /// status and residuals.
    pub fn project<M: ContactModel + ?Sized>(
        &self,
        model: &M,
        q0: &DVector<f64>,
        q_prev: Option<&DVector<f64>>,
    ) -> Result<Projection> {
        self.check_inputs(model, q0, q_prev)?;
        let objective = Objective::new(
            model,
            q0,
            q_prev,
            self.config.object_weight,
            self.config.smoothness_weight,
        );
        let mut q = q0.clone();
        clamp(&mut q, model.limits());
        match self.config.method {
            ProjectionMethod::GradientDescent => self.gradient_descent(model, q, &objective),
            ProjectionMethod::LevenbergMarquardt => self.levenberg_marquardt(model, q, &objective),
            ProjectionMethod::BacktrackingGradientDescent => {
                self.backtracking_descent(model, q, &objective)
            }
        }
    }

    fn check_inputs<M: ContactModel + ?Sized>(
        &self,
        model: &M,
        q0: &DVector<f64>,
        q_prev: Option<&DVector<f64>>,
    ) -> Result<()> {
        check_model(model)?;
        let dim = model.dim();
        for (what, q) in [("q", Some(q0)), ("q_prev", q_prev)] {
            let Some(q) = q else { continue };
            if q.len() != dim {
                return Err(SdfError::WrongShape {
                    what,
                    expected: (dim, 1),
                    got: (q.len(), 1),
                });
            }
            check_finite(what, q.as_slice())?;
        }
        if self.config.method != ProjectionMethod::LevenbergMarquardt
            && self.config.rates.len() != model.n_contacts()
            && self.config.rates.len() != 1
        {
            return Err(SdfError::WrongShape {
                what: "rates (one alpha_f per contact, or one for all)",
                expected: (model.n_contacts(), 1),
                got: (self.config.rates.len(), 1),
            });
        }
        Ok(())
    }

    /// Algorithm 1: q <- q - eta * sum_f alpha_f SDF_f grad_q SDF_f, clipped; then the
    /// regularisers' proximal step (object motion, smoothness); then clamped to the limits;
    /// until max_f |SDF_f| < epsilon.
    fn gradient_descent<M: ContactModel + ?Sized>(
        &self,
        model: &M,
        mut q: DVector<f64>,
        objective: &Objective<'_>,
    ) -> Result<Projection> {
        let cfg = &self.config;
        let rates = cfg.rates_for(model.n_contacts());
        let mut iteration = 0;
        loop {
            let eval = checked_evaluate(model, &q)?;
            let converged = max_abs(&eval.distances) < cfg.epsilon;
            if converged || iteration == cfg.max_iterations {
                let status = if converged {
                    ProjectionStatus::Converged
                } else {
                    ProjectionStatus::MaxIterations
                };
                // One evaluation per update, plus this last one.
                return Ok(finish(
                    q,
                    eval.distances,
                    iteration,
                    iteration + 1,
                    objective,
                    status,
                ));
            }
            // Eq. 12 and 14: the rate-weighted sum of SDF_f * grad_q SDF_f (the gradient of
            // 1/2 SDF_f^2), then Eq. 13's object term as a proximal step.
            let weighted = eval.distances.component_mul(&rates);
            let mut step = eval.jacobian.tr_mul(&weighted) * -cfg.step_size; // Eq. (11)
            clip(&mut step, cfg.max_step_norm);
            q += step;
            objective.proximal_step(&mut q, cfg.step_size);
            clamp(&mut q, model.limits());
            iteration += 1;
        }
    }

    /// Damped Gauss-Newton on the residuals of Eq. 13 with an adaptive damping: a step is
    /// taken only if it lowers the objective, else the damping grows and the step shrinks.
    fn levenberg_marquardt<M: ContactModel + ?Sized>(
        &self,
        model: &M,
        mut q: DVector<f64>,
        objective: &Objective<'_>,
    ) -> Result<Projection> {
        let cfg = &self.config;
        let mut eval = checked_evaluate(model, &q)?;
        let mut evaluations = 1;
        let mut cost = objective.cost(&q, &eval);
        let mut damping: Option<f64> = None;
        for iteration in 0..cfg.max_iterations {
            if max_abs(&eval.distances) < cfg.epsilon {
                return Ok(finish(
                    q,
                    eval.distances,
                    iteration,
                    evaluations,
                    objective,
                    ProjectionStatus::Converged,
                ));
            }
            let mut h = eval.jacobian.tr_mul(&eval.jacobian);
            objective.add_regulariser_hessian(&mut h);
            let mut g = eval.jacobian.tr_mul(&eval.distances);
            objective.add_regulariser_gradient(&q, &mut g);
            let scale = h.diagonal().max().max(1e-12);
            let mut nu = damping.unwrap_or(cfg.initial_damping * scale);
            let mut accepted = false;
            while nu < 1e10 * scale {
                let mut damped = h.clone();
                for i in 0..damped.nrows() {
                    damped[(i, i)] += nu;
                }
                let Some(chol) = damped.cholesky() else {
                    nu *= 4.0;
                    continue;
                };
                let mut step = -chol.solve(&g);
                clip(&mut step, cfg.max_step_norm);
                let mut trial = &q + step;
                clamp(&mut trial, model.limits());
                let trial_eval = checked_evaluate(model, &trial)?;
                evaluations += 1;
                let trial_cost = objective.cost(&trial, &trial_eval);
                if trial_cost < cost {
                    (q, eval, cost) = (trial, trial_eval, trial_cost);
                    nu = (nu / 3.0).max(1e-12 * scale);
                    accepted = true;
                    break;
                }
                nu *= 4.0;
            }
            damping = Some(nu);
            if !accepted {
                return Ok(finish(
                    q,
                    eval.distances,
                    iteration,
                    evaluations,
                    objective,
                    ProjectionStatus::Stalled,
                ));
            }
        }
        let status = if max_abs(&eval.distances) < cfg.epsilon {
            ProjectionStatus::Converged
        } else {
            ProjectionStatus::MaxIterations
        };
        Ok(finish(
            q,
            eval.distances,
            cfg.max_iterations,
            evaluations,
            objective,
            status,
        ))
    }
}

pub(crate) fn finish(
    q: DVector<f64>,
    residuals: DVector<f64>,
    iterations: usize,
    evaluations: usize,
    objective: &Objective<'_>,
    status: ProjectionStatus,
) -> Projection {
    if status != ProjectionStatus::Converged {
        log::debug!(
            "contact projection {status} after {iterations} iterations: max |SDF| {:.2e} m",
            max_abs(&residuals)
        );
    }
    Projection {
        object_drift: objective.object_drift(&q),
        max_residual: max_abs(&residuals),
        q,
        residuals,
        iterations,
        evaluations,
        status,
    }
}
