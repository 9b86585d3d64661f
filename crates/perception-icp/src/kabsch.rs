//! Least-squares rigid transforms between paired points (Kabsch / Umeyama without scale).

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The rotation and translation minimising sum |T a_i - b_i|^2 over pairs, or `None` when the
/// pairs do not fix a rotation (fewer than 3 non-collinear points).
pub fn kabsch<'a>(
    pairs: impl Iterator<Item = (&'a Point3<f64>, &'a Point3<f64>)> + Clone,
) -> Option<Isometry3<f64>> {
    let mut n = 0.0;
    let (mut ca, mut cb) = (Vector3::zeros(), Vector3::zeros());
    for (a, b) in pairs.clone() {
        ca += a.coords;
        cb += b.coords;
        n += 1.0;
    }
    if n < 3.0 {
        return None;
    }
    ca /= n;
    cb /= n;
    let mut h = Matrix3::zeros();
    for (a, b) in pairs {
        h += (a.coords - ca) * (b.coords - cb).transpose();
    }
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let mut sorted = svd.singular_values;
    sorted.as_mut_slice().sort_by(|x, y| y.total_cmp(x));
    if sorted[1] <= 1e-12 * sorted[0].max(1e-300) {
        return None;
    }
    let mut d = Matrix3::identity();
    if (v_t.transpose() * u.transpose()).determinant() < 0.0 {
        d[(2, 2)] = -1.0;
    }
    let r = v_t.transpose() * d * u.transpose();
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    let t = cb - rotation * ca;
    Some(Isometry3::from_parts(Translation3::from(t), rotation))
}
