//! Voxel-grid downsampling: one point per occupied voxel, the centroid of its points.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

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
    let mut index: HashMap<(i64, i64, i64), usize, BuildHasherDefault<VoxelHasher>> =
        HashMap::with_capacity_and_hasher(cloud.len(), BuildHasherDefault::default());
    let mut sums: Vec<(Vector3<f64>, Vector3<f64>, usize)> = Vec::new();
    for (i, p) in cloud.points.iter().enumerate() {
        let key = (
            floor_i64(p.x / voxel),
            floor_i64(p.y / voxel),
            floor_i64(p.z / voxel),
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

/// floor(x) as an integer without libm's `floor` (a call on baseline x86-64): truncate, then
/// step down where truncation went up (negative non-integers). Saturates like `as i64`.
#[inline]
fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// A multiplicative hash of the voxel keys (FxHash's mixing step): the keys are small
/// integers from one cloud, not adversarial input, and SipHash took a third of the
/// downsampling time. The output order does not depend on it (first occurrence).
#[derive(Default)]
struct VoxelHasher(u64);

impl Hasher for VoxelHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.write_u64(u64::from(*b));
        }
    }

    fn write_u64(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_i64(&mut self, word: i64) {
        self.write_u64(word as u64);
    }
}

#[cfg(test)]
mod tests {
    use super::floor_i64;

    #[test]
    fn floor_without_libm_matches_floor() {
        for x in [
            -2.5,
            -2.0,
            -1.0000001,
            -1e-300,
            -0.0,
            0.0,
            1e-300,
            0.5,
            1.0,
            2.9999999,
            1e15 + 0.5,
            -1e15 - 0.5,
            -1e300,
            f64::MIN,
            1e300,
        ] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
        for i in -1000..1000 {
            let x = i as f64 * 0.37 / 0.005;
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
    }
}
