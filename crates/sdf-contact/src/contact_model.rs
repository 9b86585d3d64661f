//! The [`ContactModel`] trait: contact distances and their Jacobian over a configuration q.

use nalgebra::{DMatrix, DVector};

use crate::error::{check_finite, Result, SdfError};

/// Signed distances of the contact points at one q, and their Jacobian.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactEval {
    /// One signed distance per contact (m, negative in penetration).
    pub distances: DVector<f64>,
    /// d distances / d q: n_contacts x dim q (Eq. 12: dSDF/dp * dp/dq per contact).
    pub jacobian: DMatrix<f64>,
}

/// A configuration space in which contact points move relative to an object's SDF.
///
/// q holds the hand's joints and the object's coordinates ([`ContactModel::object_dofs`]);
/// the projector moves q to put every contact on the surface while penalising object motion.
/// The task crate implements it with the hand's kinematics and the object's SDF.
pub trait ContactModel {
    /// The dimension of q.
    fn dim(&self) -> usize;

    /// The number of contacts.
    fn n_contacts(&self) -> usize;

    /// Indices in q of the object's coordinates (penalised by Eq. 13's lambda term).
    fn object_dofs(&self) -> &[usize];

    /// (lower, upper) limits per entry of q; `f64::INFINITY` bounds for unlimited entries.
    fn limits(&self) -> &[(f64, f64)];

    /// Distances and Jacobian at `q` (of length [`ContactModel::dim`]).
    fn evaluate(&self, q: &DVector<f64>) -> Result<ContactEval>;
}

/// Evaluates `model` and checks the shapes and finiteness of what it returned.
pub(crate) fn checked_evaluate<M: ContactModel + ?Sized>(
    model: &M,
    q: &DVector<f64>,
) -> Result<ContactEval> {
    let eval = model.evaluate(q)?;
    let (n, dim) = (model.n_contacts(), model.dim());
    if eval.distances.len() != n {
        return Err(SdfError::WrongShape {
            what: "contact model distances",
            expected: (n, 1),
            got: (eval.distances.len(), 1),
        });
    }
    if eval.jacobian.shape() != (n, dim) {
        return Err(SdfError::WrongShape {
            what: "contact model jacobian",
            expected: (n, dim),
            got: eval.jacobian.shape(),
        });
    }
    check_finite("contact model distances", eval.distances.as_slice())?;
    check_finite("contact model jacobian", eval.jacobian.as_slice())?;
    Ok(eval)
}

/// Checks a model's own description: limits of length dim, object dofs in range.
pub(crate) fn check_model<M: ContactModel + ?Sized>(model: &M) -> Result<()> {
    let dim = model.dim();
    if model.limits().len() != dim {
        return Err(SdfError::WrongShape {
            what: "contact model limits",
            expected: (dim, 2),
            got: (model.limits().len(), 2),
        });
    }
    if let Some(&bad) = model.object_dofs().iter().find(|&&i| i >= dim) {
        return Err(SdfError::InvalidParameter {
            name: "contact model object dof",
            value: bad as f64,
            reason: "must be < dim q",
        });
    }
    if let Some((i, _)) = model
        .limits()
        .iter()
        .enumerate()
        .find(|(_, (lo, hi))| lo.is_nan() || hi.is_nan() || lo > hi)
    {
        return Err(SdfError::InvalidParameter {
            name: "contact model limits (index in value)",
            value: i as f64,
            reason: "need lower <= upper, not NaN",
        });
    }
    Ok(())
}
