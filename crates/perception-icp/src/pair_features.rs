//! The Darboux-frame pair features of Rusu et al. (FPFH's inner loop, about 100 pairs per
//! point), four pairs at a time in one SSE register of f32 lanes (`wide::f32x4`), computed
//! straight to their histogram bins. The features are only binned (11 bins each), so f32
//! loses nothing that shows: the line between the points is formed in f64 first.

use nalgebra::{Point3, Vector3};
use wide::{f32x4, CmpEq, CmpGt, CmpLt};

const LANES: usize = 4;

/// Bins per feature.
pub(crate) const BINS: usize = 11;

/// A cloud with normals in f32, two SSE registers per point, [x, y, z, nx] and
/// [ny, nz, 0, 0], positions relative to its first point (so f32 keeps micrometres however
/// far the cloud is from the origin). Four points load as eight registers and two 4 x 4
/// transposes give their coordinates lane by lane (scalar gathers were most of a pair's cost).
#[derive(Debug)]
pub(crate) struct PackedCloud {
    points: Vec<[f32x4; 2]>,
}

impl PackedCloud {
    pub fn new(points: &[Point3<f64>], normals: &[Vector3<f64>]) -> Self {
        let origin = points.first().map_or_else(Vector3::zeros, |p| p.coords);
        let points = points
            .iter()
            .zip(normals)
            .map(|(p, n)| {
                let q = p.coords - origin;
                [
                    f32x4::new([q.x as f32, q.y as f32, q.z as f32, n.x as f32]),
                    f32x4::new([n.y as f32, n.z as f32, 0.0, 0.0]),
                ]
            })
            .collect();
        Self { points }
    }

    /// Point j's position and normal.
    #[inline(always)]
    fn get(&self, j: usize) -> Option<[f32; 6]> {
        let [a, b] = self.points.get(j)?;
        let (a, b) = (a.to_array(), b.to_array());
        Some([a[0], a[1], a[2], a[3], b[0], b[1]])
    }
}

/// Calls `f(k, [theta, 11 + phi_v, 22 + phi] bins)` (a 33-bin histogram's slots) for every
/// pair i -> j = others[k] of `cloud`. A pair of coincident points, or with the source
/// normal along the line, is skipped, as is an index out of range.
///
/// The source is the point whose normal makes the smaller angle with the line, as in PCL and
/// Open3D; the features are theta = atan2(w . n_t, u . n_t), phi_v = v . n_t and
/// phi = u . d / |d| for the Darboux frame u = n_s, v = d x u / |d x u|, w = u x v. The
/// choice of source makes the features of (p, q) and (q, p) the same (but at exact ties).
pub(crate) fn for_each_pair_bins(
    cloud: &PackedCloud,
    i: usize,
    others: &[usize],
    mut f: impl FnMut(usize, [usize; 3]),
) {
    let Some(own) = cloud.get(i) else {
        return;
    };
    let pi: V3 = std::array::from_fn(|k| f32x4::splat(own[k]));
    let ni: V3 = std::array::from_fn(|k| f32x4::splat(own[3 + k]));
    for (c, chunk) in others.chunks(LANES).enumerate() {
        // Padding lanes repeat the chunk's first pair and are not reported.
        let mut first = [f32x4::splat(0.0); LANES];
        let mut second = [f32x4::splat(0.0); LANES];
        for l in 0..LANES {
            let j = chunk
                .get(l)
                .or(chunk.first())
                .copied()
                .unwrap_or(usize::MAX);
            let Some([a, b]) = cloud.points.get(j) else {
                return;
            };
            (first[l], second[l]) = (*a, *b);
        }
        let [x, y, z, nx] = f32x4::transpose(first);
        let [ny, nz, _, _] = f32x4::transpose(second);
        let d = [x - pi[0], y - pi[1], z - pi[2]];
        let (bins, skip) = lanes_bins(&ni, &d, &[nx, ny, nz]);
        for l in 0..chunk.len().min(LANES) {
            if !skip[l] {
                f(c * LANES + l, [bins[0][l], bins[1][l], bins[2][l]]);
            }
        }
    }
}

type V3 = [f32x4; 3];

#[inline(always)]
fn dot(a: &V3, b: &V3) -> f32x4 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn select(mask: f32x4, t: &V3, f: &V3) -> V3 {
    [
        mask.blend(t[0], f[0]),
        mask.blend(t[1], f[1]),
        mask.blend(t[2], f[2]),
    ]
}

/// The bins of four pairs: the source candidate's normal `ni`, the lines `d` from it to the
/// target candidates and their normals `nj`.
///
/// With d' the line from the source (d or -d) and u the source's unit normal:
/// v = d' x u, w . n_t = (u x v) . n_t / |v| = (d' . n_t - (u . d')(u . n_t)) / |v|, so w is
/// never formed and the two square roots are independent.
#[inline(always)]
fn lanes_bins(ni: &V3, d: &V3, nj: &V3) -> ([[usize; LANES]; 3], [bool; LANES]) {
    let zero = f32x4::splat(0.0);
    let one = f32x4::splat(1.0);
    let dist2 = dot(d, d);
    let (ni_d, nj_d) = (dot(ni, d), dot(nj, d));
    // acos is decreasing: acos|a1| > acos|a2| exactly when |ni . d| < |nj . d|, and then j
    // is the source and the line is -d.
    let swap = ni_d.abs().cmp_lt(nj_d.abs());
    let u = select(swap, nj, ni);
    let n_t = select(swap, ni, nj);
    let sign = swap.blend(-one, one);
    let line = d.map(|c| c * sign);
    let u_d = swap.blend(-nj_d, ni_d);
    let v = cross(&line, &u);
    let v2 = dot(&v, &v);
    let inv_dist = one / dist2.sqrt();
    let inv_v = one / v2.sqrt();
    let u_nt = dot(&u, &n_t);
    let w_nt = (dot(&line, &n_t) - u_d * u_nt) * inv_v;
    let v_nt = dot(&v, &n_t) * inv_v;
    let phi = u_d * inv_dist;
    let theta = atan2_lanes(w_nt, u_nt);
    // Coincident points, or a source normal along the line (no frame).
    let skip = (dist2.cmp_eq(zero) | v2.cmp_eq(zero))
        .to_array()
        .map(|m| m != 0.0);
    let half = f32x4::splat(BINS as f32 / 2.0);
    let scaled = [
        (theta + f32x4::splat(std::f32::consts::PI))
            * f32x4::splat(BINS as f32 / std::f32::consts::TAU),
        (v_nt + one) * half,
        (phi + one) * half,
    ];
    // Clamped to [0, 10] then truncated (the floor there), offset to the feature's slots.
    let last = f32x4::splat((BINS - 1) as f32);
    let bins: [[usize; LANES]; 3] = std::array::from_fn(|k| {
        let slot = scaled[k].fast_max(zero).fast_min(last) + f32x4::splat((k * BINS) as f32);
        slot.fast_trunc_int().to_array().map(|b| b.max(0) as usize)
    });
    (bins, skip)
}

/// atan2 to within 2e-6 rad plus f32 rounding (a degree-11 odd polynomial of atan on [0, 1]
/// after range reduction): the features are only binned, 0.57 rad to a bin, so this moves a
/// pair to the next bin with probability about 1e-5, and it costs a fraction of libm's.
#[inline(always)]
fn atan2_lanes(y: f32x4, x: f32x4) -> f32x4 {
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay.cmp_gt(ax);
    let lo = steep.blend(ax, ay);
    let hi = steep.blend(ay, ax);
    let zero = f32x4::splat(0.0);
    let a = lo / hi.fast_max(f32x4::splat(f32::MIN_POSITIVE));
    let s = a * a;
    let c = |v: f32| f32x4::splat(v);
    let poly = (((((c(-0.011_721_2) * s + c(0.052_653_32)) * s - c(0.116_432_87)) * s
        + c(0.193_543_46))
        * s
        - c(0.332_623_47))
        * s
        + c(0.999_977_26))
        * a;
    let r = steep.blend(c(std::f32::consts::FRAC_PI_2) - poly, poly);
    let r = x.cmp_lt(zero).blend(c(std::f32::consts::PI) - r, r);
    y.cmp_lt(zero).blend(-r, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan2_lanes_is_within_3e_6_rad_everywhere() {
        let mut worst = 0.0f64;
        for i in 0..20_000 {
            let angle = -std::f64::consts::PI + std::f64::consts::TAU * (i as f64 + 0.5) / 20_000.0;
            let r = [1e-3, 1.0, 7.0, 0.2];
            let y: [f32; 4] = std::array::from_fn(|k| (r[k] * angle.sin()) as f32);
            let x: [f32; 4] = std::array::from_fn(|k| (r[k] * angle.cos()) as f32);
            let got = atan2_lanes(f32x4::new(y), f32x4::new(x)).to_array();
            for k in 0..4 {
                let exact = (y[k] as f64).atan2(x[k] as f64);
                worst = worst.max((got[k] as f64 - exact).abs());
            }
        }
        assert!(worst < 3e-6, "worst error {worst}");
        let edge = atan2_lanes(
            f32x4::new([0.0, 0.0, 1.0, -1.0]),
            f32x4::new([0.0, -1.0, 0.0, 0.0]),
        )
        .to_array();
        assert_eq!(edge[0], 0.0);
        assert!((edge[1] - std::f32::consts::PI).abs() < 3e-6);
        assert!((edge[2] - std::f32::consts::FRAC_PI_2).abs() < 3e-6);
        assert!((edge[3] + std::f32::consts::FRAC_PI_2).abs() < 3e-6);
    }
}
