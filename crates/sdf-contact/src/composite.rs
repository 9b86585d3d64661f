//! Rigid transforms and unions of SDFs; a [`Composite`] is a union of placed primitives.

use nalgebra::{Isometry3, Matrix3, Point3, Vector3};

use crate::error::{check_finite, Result, SdfError};
use crate::primitives::Primitive;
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

impl<S: Sdf> Sdf for Transformed<S> {
    #[inline]
    fn distance(&self, p: &Point3<f64>) -> f64 {
        let local = self.shape_from_parent_rotation * (p.coords - self.origin_in_parent);
        self.shape.distance(&Point3::from(local))
    }

    #[inline]
    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let local = self.shape_from_parent_rotation * (p.coords - self.origin_in_parent);
        let (d, g) = self.shape.distance_and_gradient(&Point3::from(local));
        (d, self.shape_from_parent_rotation.tr_mul(&g))
    }
}

/// The union of SDFs: the minimum distance, with the gradient of the nearest part.
///
/// Inside an overlap of parts the value is the nearest part's (an upper bound of the true
/// depth): exact outside and on the surface, which is where contacts live.
#[derive(Debug, Clone)]
pub struct Union<S> {
    parts: Vec<S>,
}

impl<S: Sdf> Union<S> {
    /// `Err` if `parts` is empty.
    pub fn new(parts: Vec<S>) -> Result<Self> {
        if parts.is_empty() {
            return Err(SdfError::Empty("union"));
        }
        Ok(Self { parts })
    }

    /// The parts.
    pub fn parts(&self) -> &[S] {
        &self.parts
    }

    /// Signed distance, gradient and the index of the nearest part.
    pub fn nearest_part(&self, p: &Point3<f64>) -> (f64, Vector3<f64>, usize) {
        let mut best = (f64::INFINITY, Vector3::z(), 0);
        for (i, part) in self.parts.iter().enumerate() {
            if part.distance(p) < best.0 {
                let (d, g) = part.distance_and_gradient(p);
                best = (d, g, i);
            }
        }
        best
    }
}

impl<S: Sdf> Sdf for Union<S> {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.parts
            .iter()
            .map(|s| s.distance(p))
            .fold(f64::INFINITY, f64::min)
    }

    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        // One pass of distances, then the gradient of the winner only.
        let mut best = (f64::INFINITY, 0);
        for (i, part) in self.parts.iter().enumerate() {
            let d = part.distance(p);
            if d < best.0 {
                best = (d, i);
            }
        }
        self.parts[best.1].distance_and_gradient(p)
    }
}

/// A union of primitives placed in the object's frame: the shape description shared by
/// projection (its SDF) and perception (its surface samples, see [`crate::sample_surface`]).
pub type Composite = Union<Transformed<Primitive>>;

impl Composite {
    /// A composite from (primitive, object_from_primitive) pairs; `Err` if empty or a pose is
    /// not finite.
    pub fn from_parts(parts: Vec<(Primitive, Isometry3<f64>)>) -> Result<Self> {
        let placed = parts
            .into_iter()
            .map(|(shape, pose)| Transformed::new(shape, pose))
            .collect::<Result<Vec<_>>>()?;
        Union::new(placed)
    }
}
