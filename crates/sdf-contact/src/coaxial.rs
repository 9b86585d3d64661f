//! The cylinders of a [`crate::Composite`] grouped by the line of their axis. Cylinders on one
//! axis (the screwdriver's shaft, handle and cap) share one projection onto the axis and one
//! square root for the radius (no change of frame); each member then costs a few flops of
//! the 2-D (rho, z) distance, and the nearest member is picked by sign(d) d^2. Only the
//! winner's distance and gradient are evaluated, in the parent frame, without branches on
//! the region of the (rho, z) half-plane. `lanes` does the same for four points at once.

mod lanes;

use nalgebra::{Point3, Vector3};

pub(crate) use lanes::LANES;

use crate::primitives::cylinder::{fast_max, rz_distance_and_gradient, signed_square_rz};
use crate::primitives::Cylinder;
use crate::transformed::Transformed;

/// Two axes are one line when their directions and offsets agree to this (m, and unitless).
const SAME_LINE: f64 = 1e-9;

#[derive(Debug, Clone)]
struct Member {
    /// Its group in `CoaxialGroups::groups`.
    group: usize,
    /// The member's centre along its group's axis, from the group's origin.
    z_center: f64,
    half_height: f64,
    radius: f64,
}

#[derive(Debug, Clone)]
struct Group {
    /// The unit axis in the parent frame.
    axis: Vector3<f64>,
    /// A unit vector perpendicular to the axis: the radial direction of points on the axis.
    across: Vector3<f64>,
    /// A point of the axis in the parent frame.
    origin: Vector3<f64>,
    /// This group's members in `CoaxialGroups::members`.
    members: std::ops::Range<usize>,
}

/// The nearest cylinder of a query: its member, sign(d) d^2 and where the point is.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CylinderHit {
    /// sign(d) d^2.
    pub signed_square: f64,
    member: usize,
    /// The distance from the axis and the offset along it from the member's centre.
    rho: f64,
    z: f64,
}

/// Cylinders grouped by axis line.
#[derive(Debug, Clone, Default)]
pub(crate) struct CoaxialGroups {
    groups: Vec<Group>,
    members: Vec<Member>,
}

impl CoaxialGroups {
    pub fn new(cylinders: &[Transformed<Cylinder>]) -> Self {
        // Groups with their members while grouping; `members` ranges are filled in after.
        let mut lines: Vec<(Group, Vec<Member>)> = Vec::new();
        for cyl in cylinders {
            let pose = cyl.parent_from_shape();
            let axis = pose.rotation * Vector3::z();
            let origin = pose.translation.vector;
            let member = |group, z_center| Member {
                group,
                z_center,
                half_height: cyl.shape.half_height(),
                radius: cyl.shape.radius(),
            };
            let joined = lines.iter_mut().enumerate().find_map(|(gi, (g, members))| {
                let offset = origin - g.origin;
                let along = offset.dot(&g.axis);
                let same_line = axis.cross(&g.axis).norm() < SAME_LINE
                    && (offset - g.axis * along).norm() < SAME_LINE;
                same_line.then(|| members.push(member(gi, along)))
            });
            if joined.is_none() {
                let group = Group {
                    axis,
                    across: pose.rotation * Vector3::x(),
                    origin,
                    members: 0..0,
                };
                lines.push((group, vec![member(lines.len(), 0.0)]));
            }
        }
        let mut out = Self::default();
        for (mut group, members) in lines {
            let start = out.members.len();
            out.members.extend(members);
            group.members = start..out.members.len();
            out.groups.push(group);
        }
        out
    }

    /// The nearest cylinder if its sign(d) d^2 is below `bound` (ties keep the earlier).
    #[inline]
    pub fn nearest(&self, p: &Point3<f64>, bound: f64) -> Option<CylinderHit> {
        let mut best: Option<CylinderHit> = None;
        let mut best_s = bound;
        for g in &self.groups {
            let d = p.coords - g.origin;
            let z = d.dot(&g.axis);
            // |d - z a|, not sqrt(|d|^2 - z^2): that loses nanometres near the axis.
            let rho = (d - g.axis * z).norm();
            let members = self.members.get(g.members.clone()).unwrap_or(&[]);
            for (k, m) in members.iter().enumerate() {
                let zm = z - m.z_center;
                let s = signed_square_rz(rho - m.radius, zm.abs() - m.half_height);
                if s < best_s {
                    best_s = s;
                    best = Some(CylinderHit {
                        signed_square: s,
                        member: g.members.start + k,
                        rho,
                        z: zm,
                    });
                }
            }
        }
        best
    }

    /// The hit's distance and gradient at `p` (in the parent frame).
    #[inline]
    pub fn distance_and_gradient(&self, hit: &CylinderHit, p: &Point3<f64>) -> (f64, Vector3<f64>) {
        let Some(w) = self.winner(hit) else {
            return (f64::NAN, Vector3::repeat(f64::NAN));
        };
        let (d, g) = w.distance_and_gradient([p.x, p.y, p.z]);
        (d, Vector3::from(g))
    }

    #[inline(always)]
    fn winner(&self, hit: &CylinderHit) -> Option<Winner> {
        let m = self.members.get(hit.member)?;
        let g = self.groups.get(m.group)?;
        Some(Winner {
            rho: hit.rho,
            z: hit.z,
            radius: m.radius,
            half_height: m.half_height,
            z_center: m.z_center,
            axis: [g.axis.x, g.axis.y, g.axis.z],
            across: [g.across.x, g.across.y, g.across.z],
            origin: [g.origin.x, g.origin.y, g.origin.z],
        })
    }
}

/// The nearest member and where the query is relative to it: all the winner's distance and
/// gradient need, as plain numbers.
#[derive(Debug, Clone, Copy)]
struct Winner {
    rho: f64,
    z: f64,
    radius: f64,
    half_height: f64,
    z_center: f64,
    axis: [f64; 3],
    across: [f64; 3],
    origin: [f64; 3],
}

impl Winner {
    /// Distance and gradient at `p` (parent frame), without branches on the region of the
    /// (rho, z) half-plane the point is in.
    #[inline(always)]
    fn distance_and_gradient(&self, p: [f64; 3]) -> (f64, [f64; 3]) {
        let (rho, z) = (self.rho, self.z);
        let (d, g_rho, g_z) = rz_distance_and_gradient(rho, z, self.radius, self.half_height);
        // The radial unit vector; on the axis any radial direction will do.
        let along = z + self.z_center;
        let inv_rho = 1.0 / fast_max(rho, f64::MIN_POSITIVE);
        let gradient: [f64; 3] = std::array::from_fn(|k| {
            let radial = p[k] - self.origin[k] - self.axis[k] * along;
            let unit = if rho > 0.0 {
                radial * inv_rho
            } else {
                self.across[k]
            };
            unit * g_rho + self.axis[k] * g_z
        });
        (d, gradient)
    }
}
