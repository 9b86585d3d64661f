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
    if jacobian.nrows() != x_dot.len() {
        return Err(DsError::WrongShape {
            what: "jacobian",
            expected: format!("{} rows, one per task velocity entry", x_dot.len()),
            got: jacobian.shape(),
        });
    }
    check_finite("jacobian", jacobian.as_slice())?;
    check_finite("task velocity", x_dot.as_slice())?;
    if !(damping.is_finite() && damping >= 0.0) {
        return Err(DsError::InvalidParameter {
            name: "damping",
            value: damping,
            reason: "must be finite and >= 0",
        });
    }
    let mut jjt = jacobian * jacobian.transpose();
    for i in 0..jjt.nrows() {
        jjt[(i, i)] += damping * damping;
    }
    let chol = jjt.cholesky().ok_or(DsError::InvalidParameter {
        name: "damping",
        value: damping,
        reason: "J J^T is singular: give a positive damping",
    })?;
    Ok(jacobian.tr_mul(&chol.solve(x_dot)))
}
