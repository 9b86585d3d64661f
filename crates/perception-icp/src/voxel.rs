//! Voxel-grid downsampling: one point per occupied voxel, the centroid of its points.

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};

use crate::error::{check_positive, PerceptionError, Result};
use crate::point_cloud::PointCloud;

/// Replaces the points of each voxel of side `voxel` (m) by their centroid (and normals by
/// their normalised mean). Output order follows first occurrence, so it is deterministic.
/// `Err` on an empty cloud or a non-positive voxel.
pub fn voxel_downsample(cloud: &PointCloud, voxel: f64) -> Result<PointCloud> {
    check_positive("voxel size", voxel)?;
    if cloud.is_empty() {
        return Err(PerceptionError::EmptyCloud("voxel downsample"));
    }
    let mut index: HashMap<(i64, i64, i64), usize> = HashMap::with_capacity(cloud.len());
    let mut sums: Vec<(Vector3<f64>, Vector3<f64>, usize)> = Vec::new();
    for (i, p) in cloud.points.iter().enumerate() {
        let key = (
            (p.x / voxel).floor() as i64,
            (p.y / voxel).floor() as i64,
            (p.z / voxel).floor() as i64,
        );
        let slot = *index.entry(key).or_insert_with(|| {
            sums.push((Vector3::zeros(), Vector3::zeros(), 0));
            sums.len() - 1
        });
        let s = &mut sums[slot];
        s.0 += p.coords;
        if let Some(ns) = &cloud.normals {
            s.1 += ns[i];
        }
        s.2 += 1;
    }
    let points = sums
        .iter()
        .map(|(p, _, n)| Point3::from(p / *n as f64))
        .collect();
    let normals = cloud.normals.as_ref().map(|_| {
        sums.iter()
            .map(|(_, n, _)| n.try_normalize(1e-12).unwrap_or_else(Vector3::z))
            .collect()
    });
    Ok(PointCloud {
        points,
        normals,
        sensor_origin: cloud.sensor_origin,
    })
}
