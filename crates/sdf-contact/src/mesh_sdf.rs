//! The SDF of a closed triangle mesh on parry: distance by point projection, sign by parry's
//! pseudo-normal inside test.

use nalgebra::{Point3, Vector3};
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{TriMesh, TriMeshFlags};

use crate::error::{check_finite, Result, SdfError};
use crate::sdf::Sdf;

/// A signed distance field of a closed, consistently oriented (outward) triangle mesh.
///
/// Each query projects the point on the mesh (a BVH descent): exact but slow, around a
/// microsecond; sample it into a [`crate::GridSdf`] for inner loops.
pub struct MeshSdf {
    mesh: TriMesh,
}

impl std::fmt::Debug for MeshSdf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MeshSdf")
            .field("vertices", &self.mesh.vertices().len())
            .field("triangles", &self.mesh.indices().len())
            .finish()
    }
}

impl MeshSdf {
    /// A mesh SDF from vertices (m) and triangles (outward counter-clockwise); `Err` if there
    /// are no triangles, a vertex is not finite or an index is out of range.
    pub fn new(vertices: Vec<Point3<f64>>, triangles: Vec<[u32; 3]>) -> Result<Self> {
        if triangles.is_empty() {
            return Err(SdfError::Empty("mesh"));
        }
        for v in &vertices {
            check_finite("mesh vertex", v.coords.as_slice())?;
        }
        if let Some(bad) = triangles
            .iter()
            .flatten()
            .find(|&&i| i as usize >= vertices.len())
        {
            return Err(SdfError::Mesh(format!(
                "triangle index {bad} out of range for {} vertices",
                vertices.len()
            )));
        }
        let mesh = TriMesh::with_flags(vertices, triangles, TriMeshFlags::ORIENTED)
            .map_err(|e| SdfError::Mesh(format!("{e:?}")))?;
        Ok(Self { mesh })
    }

    /// The underlying parry mesh.
    pub fn mesh(&self) -> &TriMesh {
        &self.mesh
    }

    fn signed(&self, p: &Point3<f64>) -> (f64, Point3<f64>) {
        let projection = self.mesh.project_local_point(p, false);
        let d = (p - projection.point).norm();
        let inside = self.mesh.contains_local_point(p);
        (if inside { -d } else { d }, projection.point)
    }
}

impl Sdf for MeshSdf {
    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.signed(p).0
    }

    fn distance_and_gradient(&self, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let (d, nearest) = self.signed(p);
        let offset = p - nearest;
        let len = offset.norm();
        if len > 1e-9 {
            return (d, offset * (d.signum() / len));
        }
        // On the surface: central differences of the distance.
        let h = 1e-6;
        let g = Vector3::from_fn(|i, _| {
            let mut e = Vector3::zeros();
            e[i] = h;
            (self.signed(&(p + e)).0 - self.signed(&(p - e)).0) / (2.0 * h)
        });
        (d, g.try_normalize(0.0).unwrap_or_else(Vector3::z))
    }
}
