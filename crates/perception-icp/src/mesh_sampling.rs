//! Model clouds from triangle meshes: points uniform by area, with face normals, seeded.

use nalgebra::{Point3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

use crate::error::{PerceptionError, Result};
use crate::point_cloud::{check_points, PointCloud};

/// `count` points uniform by area on a triangle mesh (outward counter-clockwise triangles
/// give outward normals), reproducible for `seed`. `Err` on no triangles, an index out of
/// range, a non-finite vertex or zero total area.
pub fn sample_mesh_surface(
    vertices: &[Point3<f64>],
    triangles: &[[usize; 3]],
    count: usize,
    seed: u64,
) -> Result<PointCloud> {
    if triangles.is_empty() {
        return Err(PerceptionError::EmptyCloud("mesh without triangles"));
    }
    check_points("mesh vertex", vertices)?;
    if let Some(t) = triangles
        .iter()
        .find(|t| t.iter().any(|&i| i >= vertices.len()))
    {
        return Err(PerceptionError::InvalidInput(format!(
            "triangle {t:?} indexes past {} vertices",
            vertices.len()
        )));
    }
    let mut cumulative = Vec::with_capacity(triangles.len());
    let mut total = 0.0;
    for t in triangles {
        let [a, b, c] = t.map(|i| vertices[i]);
        total += 0.5 * (b - a).cross(&(c - a)).norm();
        cumulative.push(total);
    }
    if total <= 0.0 {
        return Err(PerceptionError::Degenerate("mesh has zero area".into()));
    }
    let mut rng = ChaCha12Rng::seed_from_u64(seed);
    let (mut points, mut normals) = (Vec::with_capacity(count), Vec::with_capacity(count));
    for _ in 0..count {
        let u = rng.gen_range(0.0..total);
        let k = cumulative
            .partition_point(|c| *c < u)
            .min(triangles.len() - 1);
        let [a, b, c] = triangles[k].map(|i| vertices[i]);
        let (mut r1, mut r2): (f64, f64) = (rng.gen(), rng.gen());
        if r1 + r2 > 1.0 {
            (r1, r2) = (1.0 - r1, 1.0 - r2);
        }
        points.push(a + (b - a) * r1 + (c - a) * r2);
        normals.push(
            (b - a)
                .cross(&(c - a))
                .try_normalize(0.0)
                .unwrap_or_else(Vector3::z),
        );
    }
    PointCloud::with_normals(points, normals)
}
