//! The Ferrari-Canny epsilon quality: the radius of the largest wrench-space ball about the
//! origin inside the convex hull of the contacts' primitive wrenches (beyond the paper).

use nalgebra::{DMatrix, DVector, Vector3};

use crate::config::{MarginConfig, WrenchSpace};
use crate::contact::{contact_frame, Grasp};
use crate::error::{GraspError, Result};
use crate::grasp_matrix::{contact_block, wrench_rows};
use crate::quality::{GraspQuality, Quality};
use crate::solution::GraspStatus;

/// Facet subsets beyond which [`FerrariCanny`] refuses (C(n k, d) hyperplanes are tested).
pub const MAX_SUBSETS: u64 = 2_000_000;

/// Ferrari-Canny epsilon with unit total normal force (the L1 variant): primitive wrenches are
/// the k edges of each hand contact's polyhedral cone, the same cone the LP's facet rows
/// describe (facet normals at t_j = 2 pi j / k, so edges at t_j + pi / k, of tangential length
/// mu / cos(pi / k) per unit normal force; mu as the [`crate::ConeModel`] makes it), so the two
/// metrics agree on which grasps are force-closed. Torques are scaled by
/// 1 / rho, rho the largest contact distance from the reference point, so that epsilon is in
/// units of force. Exact, by enumerating the hull's facets: C(n k, d) subsets, fine for a few
/// contacts (3 contacts, k = 4, spatial: 924 subsets).
#[derive(Debug, Clone)]
pub struct FerrariCanny {
    /// mu, facets (edges) and the wrench space are read from here.
    pub config: MarginConfig,
}

impl FerrariCanny {
    /// `Err` if the config is invalid.
    pub fn new(config: MarginConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self { config })
    }

    /// The primitive wrenches, one column each.
    pub fn primitive_wrenches(&self, grasp: &Grasp) -> Result<DMatrix<f64>> {
        grasp.validate()?;
        let space = self.config.wrench_space;
        let d = wrench_rows(space);
        let k = self.config.facets;
        let rho = grasp
            .contacts
            .iter()
            .map(|c| (c.position - grasp.reference_point).norm())
            .fold(0.0, f64::max)
            .max(1e-9);
        let mut w = DMatrix::zeros(d, grasp.contacts.len() * k);
        for (i, c) in grasp.contacts.iter().enumerate() {
            let frame = contact_frame(&c.normal);
            let block = contact_block(&c.position, &grasp.reference_point, space);
            let (a, b) = self.config.cone_coefficients(self.config.mu);
            let half = std::f64::consts::PI / k as f64;
            let reach = a / b / half.cos();
            for j in 0..k {
                let t = std::f64::consts::TAU * (j + 1) as f64 / k as f64 + half;
                let f = frame * Vector3::new(reach * t.cos(), reach * t.sin(), 1.0);
                let mut wrench = &block * DVector::from_column_slice(f.as_slice());
                let torque_rows = match space {
                    WrenchSpace::Planar => 2..3,
                    WrenchSpace::Spatial => 3..6,
                };
                for r in torque_rows {
                    wrench[r] /= rho;
                }
                w.set_column(i * k + j, &wrench);
            }
        }
        Ok(w)
    }

    /// Epsilon: the smallest distance from the origin to a facet of the hull, or 0 if the
    /// origin is not strictly inside.
    pub fn epsilon(&self, grasp: &Grasp) -> Result<f64> {
        let w = self.primitive_wrenches(grasp)?;
        let (d, count) = w.shape();
        if count < d + 1 {
            return Ok(0.0);
        }
        let subsets = binomial(count as u64, d as u64);
        if subsets > MAX_SUBSETS {
            return Err(GraspError::TooLarge(format!(
                "Ferrari-Canny: C({count}, {d}) = {subsets} facet candidates, more than {MAX_SUBSETS}"
            )));
        }
        let scale = w.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
        let tol = 1e-9 * scale.max(1e-12);
        let mut best = f64::INFINITY;
        let mut any = false;
        let mut subset: Vec<usize> = (0..d).collect();
        loop {
            if let Some(distance) = facet_distance(&w, &subset, tol) {
                any = true;
                if distance <= tol {
                    return Ok(0.0);
                }
                best = best.min(distance);
            }
            if !next_subset(&mut subset, count) {
                break;
            }
        }
        Ok(if any { best } else { 0.0 })
    }
}

/// If the hyperplane through the subset's points supports the whole set, the signed distance
/// of the origin from it (positive when the origin is on the inner side).
fn facet_distance(w: &DMatrix<f64>, subset: &[usize], tol: f64) -> Option<f64> {
    let d = w.nrows();
    let base = w.column(subset[0]);
    let mut m = DMatrix::zeros(d - 1, d);
    for (r, &s) in subset[1..].iter().enumerate() {
        m.set_row(r, &(w.column(s) - base).transpose());
    }
    // The normal: the generalised cross product (signed minors of m).
    let mut u = DVector::zeros(d);
    for k in 0..d {
        let minor = m.clone().remove_column(k);
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        u[k] = sign * minor.determinant();
    }
    let norm = u.norm();
    if norm <= 1e-12 * (1.0 + m.norm().powi(d as i32 - 1)) {
        return None; // degenerate subset
    }
    u /= norm;
    let c = u.dot(&base);
    let (mut above, mut below) = (false, false);
    for col in w.column_iter() {
        let s = u.dot(&col) - c;
        above |= s > tol;
        below |= s < -tol;
        if above && below {
            return None;
        }
    }
    // Outward normal: the points lie on its non-positive side; the origin's distance is c.
    Some(if above { -c } else { c })
}

fn next_subset(subset: &mut [usize], n: usize) -> bool {
    let k = subset.len();
    let mut i = k;
    while i > 0 {
        i -= 1;
        if subset[i] < n - k + i {
            subset[i] += 1;
            for j in i + 1..k {
                subset[j] = subset[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

fn binomial(n: u64, k: u64) -> u64 {
    (0..k).fold(1u64, |acc, i| acc.saturating_mul(n - i) / (i + 1))
}

impl GraspQuality for FerrariCanny {
    fn name(&self) -> &'static str {
        "Ferrari-Canny epsilon (L1)"
    }

    fn quality(&mut self, grasp: &Grasp) -> Result<Quality> {
        Ok(Quality {
            value: self.epsilon(grasp)?,
            status: GraspStatus::Solved,
        })
    }
}
