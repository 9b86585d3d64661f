//! From a Cartesian DS velocity to joint velocities (damped least squares).

use nalgebra::{DMatrix, DVector};

use crate::error::{check_finite, DsError, Result};

/// q_dot = J^T (J J^T + damping^2 I)^-1 x_dot: the damped least-squares joint velocity for a
/// task velocity (the rows of J; stack several fingertips' rows for a hand). `damping` (m)
/// bounds joint speeds near singularities; 0 gives the minimum-norm solution where J has full
/// row rank. `Err` on mismatched shapes, NaN, a negative damping or a singular J J^T with zero
/// damping.
pub fn dls_joint_velocity(
    jacobian: &DMatrix<f64>,
    x_dot: &DVector<f64>,
    damping: f64,
) -> Result<DVector<f64>> {
    let ones = DVector::from_element(jacobian.ncols(), 1.0);
    weighted_dls_joint_velocity(jacobian, x_dot, damping, &ones)
}

/// q_dot = W^-1 J^T (J W^-1 J^T + damping^2 I)^-1 x_dot with W = diag(`weights`): the damped
/// least-squares joint velocity of least weighted norm q_dot^T W q_dot (the weighted least-norm
/// solution of Chan and Dubey, 1995). A joint of weight w moves about 1/w as much as it would
/// with weight 1; all weights 1 is [`dls_joint_velocity`]. `Err` as that function, and on a
/// weight vector of the wrong length or a weight that is not finite and > 0.
pub fn weighted_dls_joint_velocity(
    jacobian: &DMatrix<f64>,
    x_dot: &DVector<f64>,
    damping: f64,
    weights: &DVector<f64>,
) -> Result<DVector<f64>> {
    if jacobian.nrows() != x_dot.len() {
        return Err(DsError::WrongShape {
            what: "jacobian",
            expected: format!("{} rows, one per task velocity entry", x_dot.len()),
            got: jacobian.shape(),
        });
    }
    if weights.len() != jacobian.ncols() {
        return Err(DsError::WrongShape {
            what: "joint weights",
            expected: format!("{} entries, one per Jacobian column", jacobian.ncols()),
            got: weights.shape(),
        });
    }
    check_finite("jacobian", jacobian.as_slice())?;
    check_finite("task velocity", x_dot.as_slice())?;
    if let Some(&w) = weights.iter().find(|w| !(w.is_finite() && **w > 0.0)) {
        return Err(DsError::InvalidParameter {
            name: "joint weight",
            value: w,
            reason: "must be finite and > 0",
        });
    }
    if !(damping.is_finite() && damping >= 0.0) {
        return Err(DsError::InvalidParameter {
            name: "damping",
            value: damping,
            reason: "must be finite and >= 0",
        });
    }
    // J W^-1: column i of J over w_i.
    let mut j_w = jacobian.clone();
    for (i, mut c) in j_w.column_iter_mut().enumerate() {
        c /= weights[i];
    }
    let mut jjt = &j_w * jacobian.transpose();
    for i in 0..jjt.nrows() {
        jjt[(i, i)] += damping * damping;
    }
    let chol = jjt.cholesky().ok_or(DsError::InvalidParameter {
        name: "damping",
        value: damping,
        reason: "J J^T is singular: give a positive damping",
    })?;
    Ok(j_w.tr_mul(&chol.solve(x_dot)))
}

/// Weights for [`weighted_dls_joint_velocity`] that slow joints near their limits (Chan and
/// Dubey, 1995): w_i = 1 + |dH/dq_i| for the joint-limit cost
/// H(q) = sum_i (hi_i - lo_i)^2 / (4 (hi_i - q_i)(q_i - lo_i)),
/// so dH/dq_i = (hi_i - lo_i)^2 (2 q_i - hi_i - lo_i) / (4 (hi_i - q_i)^2 (q_i - lo_i)^2).
/// A joint at mid-range weighs 1; the weight grows without bound at a limit, and a joint at or
/// outside its limit gets `max_weight`. Only the joints moving towards their nearer limit are
/// slowed when `moving` is given (the previous joint velocity): the others weigh 1, so a joint
/// may always leave its limit. `Err` on mismatched lengths, NaN, a range with lo >= hi, or a
/// `max_weight` that is not finite and >= 1.
pub fn joint_limit_weights(
    q: &[f64],
    limits: &[(f64, f64)],
    moving: Option<&[f64]>,
    max_weight: f64,
) -> Result<DVector<f64>> {
    if limits.len() != q.len() || moving.is_some_and(|m| m.len() != q.len()) {
        return Err(DsError::WrongShape {
            what: "joint limits / velocities",
            expected: format!("{} entries, one per joint of q", q.len()),
            got: (limits.len(), moving.map_or(q.len(), <[f64]>::len)),
        });
    }
    check_finite("joint positions", q)?;
    if let Some(m) = moving {
        check_finite("joint velocities", m)?;
    }
    if !(max_weight.is_finite() && max_weight >= 1.0) {
        return Err(DsError::InvalidParameter {
            name: "max_weight",
            value: max_weight,
            reason: "must be finite and >= 1",
        });
    }
    let mut w = DVector::from_element(q.len(), 1.0);
    for (i, (&qi, &(lo, hi))) in q.iter().zip(limits).enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(DsError::InvalidParameter {
                name: "joint limits",
                value: hi - lo,
                reason: "each range must be finite with lo < hi",
            });
        }
        let toward_upper = 2.0 * qi > hi + lo;
        if let Some(m) = moving {
            let toward = if toward_upper { m[i] > 0.0 } else { m[i] < 0.0 };
            if !toward {
                continue;
            }
        }
        if qi <= lo || qi >= hi {
            w[i] = max_weight;
            continue;
        }
        let range = hi - lo;
        let grad =
            range * range * (2.0 * qi - hi - lo) / (4.0 * (hi - qi).powi(2) * (qi - lo).powi(2));
        w[i] = (1.0 + grad.abs()).min(max_weight);
    }
    Ok(w)
}
