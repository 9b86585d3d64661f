//! An SDF placed in a parent frame by a rigid transform.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

use crate::error::{check_finite, Result};
use crate::sdf::Sdf;

/// An SDF placed in a parent frame by `parent_from_shape` (a rigid transform keeps distances).
#[derive(Debug, Clone)]
pub struct Transformed<S> {
    /// The shape in its own frame.
    pub shape: S,
    parent_from_shape: Isometry3<f64>,
    // shape_from_parent as a matrix and the shape's origin in the parent: a matrix-vector
    // product is cheaper than a quaternion rotation in the inner loop.
    shape_from_parent_rotation: Matrix3<f64>,
    origin_in_parent: Vector3<f64>,
}

impl<S: Sdf> Transformed<S> {
    /// Places `shape` at `parent_from_shape`; `Err` if the pose is not finite.
    pub fn new(shape: S, parent_from_shape: Isometry3<f64>) -> Result<Self> {
        check_finite(
            "parent_from_shape translation",
            parent_from_shape.translation.vector.as_slice(),
        )?;
        check_finite(
            "parent_from_shape rotation",
            parent_from_shape.rotation.coords.as_slice(),
        )?;
        Ok(Self {
            shape,
            parent_from_shape,
            shape_from_parent_rotation: parent_from_shape
                .rotation
                .to_rotation_matrix()
                .matrix()
                .transpose(),
            origin_in_parent: parent_from_shape.translation.vector,
        })
    }

    /// Where the shape sits in the parent frame.
    pub fn parent_from_shape(&self) -> &Isometry3<f64> {
        &self.parent_from_shape
    }
}

impl<S: Sdf> Transformed<S> {
    #[inline(always)]
    fn local(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.shape_from_parent_rotation * (p.coords - self.origin_in_parent))
    }
}

impl<S: crate::primitives::SignedSquare> Transformed<S> {
    #[inline(always)]
    pub(crate) fn signed_square(&self, p: &Point3<f64>) -> f64 {
        let local =
            Point3::from(self.shape_from_parent_rotation * (p.coords - self.origin_in_parent));
        self.shape.signed_square(&local)
    }
}

impl<S: Sdf> Sdf for Transformed<S> {
    #[inline]
    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.shape.distance(&self.local(p))
    }

    #[inline(always)]
    fn lower_bound(&self, p: &Point3<f64>) -> f64 {
        self.shape.lower_bound(&self.local(p))
    }

    #[inline(always)]
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let (d, g) = self.shape.distance_and_gradient(&self.local(p));
        (d, self.shape_from_parent_rotation.tr_mul(&g))
    }
}
