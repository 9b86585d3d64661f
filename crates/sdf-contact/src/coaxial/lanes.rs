//! [`CoaxialGroups`] for four query points at once, in SIMD lanes (`wide::f64x4`: two SSE2
//! registers on baseline x86-64, one AVX register where the build enables it). The same
//! arithmetic as the one-point path (nearest member by sign(d) d^2, then the branch-free
//! distance and gradient of the winner), with lane masks in place of its branches, so the
//! square roots and divisions of the four points overlap.

use nalgebra::{Point3, Vector3};
use wide::{f64x4, CmpGe, CmpGt, CmpLt};

use super::CoaxialGroups;

/// Points per batch of [`CoaxialGroups::distance_and_gradient_lanes`].
pub(crate) const LANES: usize = 4;

impl CoaxialGroups {
    /// Distance and gradient (parent frame) at each of four points; NaN where a point is NaN
    /// or there are no cylinders.
    ///
    /// One function on purpose: a single four-lane SIMD pass over every coaxial group, in
    /// which each group's distance, its gradient and the running minimum share the same lane
    /// registers; split, those intermediates would go through memory per group.
    pub fn distance_and_gradient_lanes(
        &self,
        p: &[Point3<f64>; LANES],
    ) -> [(f64, Vector3<f64>); LANES] {
        let nan = (f64::NAN, Vector3::repeat(f64::NAN));
        let px = f64x4::new(std::array::from_fn(|l| p[l].x));
        let py = f64x4::new(std::array::from_fn(|l| p[l].y));
        let pz = f64x4::new(std::array::from_fn(|l| p[l].z));
        let zero = f64x4::splat(0.0);

        // The nearest member by sign(d) d^2, lane by lane (ties keep the earlier member).
        let mut best_s = f64x4::splat(f64::INFINITY);
        let mut best_member = f64x4::splat(-1.0);
        let (mut best_rho, mut best_z) = (zero, zero);
        for g in &self.groups {
            let dx = px - f64x4::splat(g.origin.x);
            let dy = py - f64x4::splat(g.origin.y);
            let dz = pz - f64x4::splat(g.origin.z);
            let z = dx * f64x4::splat(g.axis.x)
                + dy * f64x4::splat(g.axis.y)
                + dz * f64x4::splat(g.axis.z);
            let rx = dx - z * f64x4::splat(g.axis.x);
            let ry = dy - z * f64x4::splat(g.axis.y);
            let rz = dz - z * f64x4::splat(g.axis.z);
            let rho = (rx * rx + ry * ry + rz * rz).sqrt();
            let members = self.members.get(g.members.clone()).unwrap_or(&[]);
            for (k, m) in members.iter().enumerate() {
                let zm = z - f64x4::splat(m.z_center);
                let dr = rho - f64x4::splat(m.radius);
                let dzm = zm.abs() - f64x4::splat(m.half_height);
                let (er, ez) = (dr.fast_max(zero), dzm.fast_max(zero));
                let inside = dr.fast_max(dzm).fast_min(zero);
                let s = er * er + ez * ez - inside * inside;
                let better = s.cmp_lt(best_s);
                best_s = better.blend(s, best_s);
                best_member = better.blend(f64x4::splat((g.members.start + k) as f64), best_member);
                best_rho = better.blend(rho, best_rho);
                best_z = better.blend(zm, best_z);
            }
        }

        // The winners' parameters, gathered into lanes.
        let found = best_member.to_array();
        let coords = [p[0].coords, p[1].coords, p[2].coords, p[3].coords];
        let usable: [bool; LANES] =
            std::array::from_fn(|l| found[l] >= 0.0 && coords[l].iter().all(|c| c.is_finite()));
        let member: [usize; LANES] =
            std::array::from_fn(|l| if usable[l] { found[l] as usize } else { 0 });
        // Plain loops: closures here were not inlined and cost more than the arithmetic.
        let mut lane = [[0.0; LANES]; 12];
        for l in 0..LANES {
            let Some(m) = self.members.get(member[l]) else {
                return [nan; LANES];
            };
            let Some(g) = self.groups.get(m.group) else {
                return [nan; LANES];
            };
            let values = [
                m.radius,
                m.half_height,
                m.z_center,
                g.axis.x,
                g.axis.y,
                g.axis.z,
                g.across.x,
                g.across.y,
                g.across.z,
                g.origin.x,
                g.origin.y,
                g.origin.z,
            ];
            for (row, v) in lane.iter_mut().zip(values) {
                row[l] = v;
            }
        }
        let [radius, half_height, z_center, ax, ay, az, cx, cy, cz, ox, oy, oz] =
            lane.map(f64x4::new);
        let axis = [ax, ay, az];
        let across = [cx, cy, cz];
        let origin = [ox, oy, oz];

        // The winner's distance and gradient: the lanes form of `rz_distance_and_gradient`
        // and `Winner::distance_and_gradient`.
        let (rho, z) = (best_rho, best_z);
        let (dr, dz) = (rho - radius, z.abs() - half_height);
        let one = f64x4::splat(1.0);
        let sz = z.cmp_ge(zero).blend(one, -one);
        let (er, ez) = (dr.fast_max(zero), dz.fast_max(zero));
        let outside = (er * er + ez * ez).sqrt();
        let inside = dr.fast_max(dz).fast_min(zero);
        let tiny = f64x4::splat(f64::MIN_POSITIVE);
        let inv = one / outside.fast_max(tiny);
        let is_outside = outside.cmp_gt(zero);
        let side_wins = dr.cmp_gt(dz);
        let g_rho = is_outside.blend(er * inv, side_wins.blend(one, zero));
        let g_z = is_outside.blend(sz * ez * inv, side_wins.blend(zero, sz));
        let along = z + z_center;
        let inv_rho = one / rho.fast_max(tiny);
        let off_axis = rho.cmp_gt(zero);
        let point = [px, py, pz];
        let mut gradient = [[0.0; LANES]; 3];
        for k in 0..3 {
            let radial = point[k] - origin[k] - axis[k] * along;
            let unit = off_axis.blend(radial * inv_rho, across[k]);
            gradient[k] = (unit * g_rho + axis[k] * g_z).to_array();
        }
        let distance = (outside + inside).to_array();
        std::array::from_fn(|l| {
            if usable[l] {
                (
                    distance[l],
                    Vector3::new(gradient[0][l], gradient[1][l], gradient[2][l]),
                )
            } else {
                nan
            }
        })
    }
}
