//! Gradient descent with backtracking (beyond the paper): Algorithm 1's direction, with a
//! step that halves until the objective decreases instead of a fixed one that can oscillate.

use nalgebra::DVector;

use crate::contact_model::{checked_evaluate, ContactEval, ContactModel};
use crate::contact_projector::{finish, ContactProjector};
use crate::error::Result;
use crate::projection::{clamp, clip, max_abs, Objective, Projection, ProjectionStatus};

/// Halvings of the step tried before the descent is called stalled: 40 (a step 1e-12 of
/// `step_size`).
pub const MAX_HALVINGS: usize = 40;

impl ContactProjector {
    /// Eq. 11-14's step q - t eta sum_f alpha_f SDF_f grad_q SDF_f, clipped, the proximal
    /// step of the regularisers with t eta, clamped; t starts at 1 and halves until the
    /// rate-weighted objective (1/2 sum_f alpha_f SDF_f^2 + the regularisers) decreases, and
    /// doubles (up to 1) after each accepted step. `Stalled` if [`MAX_HALVINGS`] halvings do
    /// not decrease it.
    pub(crate) fn backtracking_descent<M: ContactModel + ?Sized>(
        &self,
        model: &M,
        mut q: DVector<f64>,
        objective: &Objective<'_>,
    ) -> Result<Projection> {
        let cfg = self.config();
        let rates = cfg.rates_for(model.n_contacts());
        let weighted_cost = |q: &DVector<f64>, eval: &ContactEval| {
            let contact = eval.distances.component_mul(&eval.distances).dot(&rates);
            0.5 * contact + objective.regulariser_cost(q)
        };
        let mut eval = checked_evaluate(model, &q)?;
        let (mut evaluations, mut scale) = (1, 1.0_f64);
        let mut cost = weighted_cost(&q, &eval);
        for iteration in 0..cfg.max_iterations {
            if max_abs(&eval.distances) < cfg.epsilon {
                let status = ProjectionStatus::Converged;
                return Ok(finish(
                    q,
                    eval.distances,
                    iteration,
                    evaluations,
                    objective,
                    status,
                ));
            }
            let direction = eval.jacobian.tr_mul(&eval.distances.component_mul(&rates));
            let mut accepted = false;
            for _ in 0..=MAX_HALVINGS {
                let eta = scale * cfg.step_size;
                let mut step = &direction * -eta; // Eq. (11), scaled
                clip(&mut step, cfg.max_step_norm);
                let mut trial = &q + step;
                objective.proximal_step(&mut trial, eta);
                clamp(&mut trial, model.limits());
                let trial_eval = checked_evaluate(model, &trial)?;
                evaluations += 1;
                let trial_cost = weighted_cost(&trial, &trial_eval);
                if trial_cost < cost {
                    (q, eval, cost) = (trial, trial_eval, trial_cost);
                    scale = (scale * 2.0).min(1.0);
                    accepted = true;
                    break;
                }
                scale *= 0.5;
            }
            if !accepted {
                let status = ProjectionStatus::Stalled;
                return Ok(finish(
                    q,
                    eval.distances,
                    iteration,
                    evaluations,
                    objective,
                    status,
                ));
            }
        }
        let status = if max_abs(&eval.distances) < cfg.epsilon {
            ProjectionStatus::Converged
        } else {
            ProjectionStatus::MaxIterations
        };
        let iterations = cfg.max_iterations;
        Ok(finish(
            q,
            eval.distances,
            iterations,
            evaluations,
            objective,
            status,
        ))
    }
}
