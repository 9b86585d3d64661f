//! The grasp matrix G: contact forces (world frame) to the net wrench on the object.

use nalgebra::{DMatrix, Matrix3, Point3};

use crate::config::WrenchSpace;

/// Rows of the wrench a space balances: 3 (fx, fy, tau_z) or 6.
pub fn wrench_rows(space: WrenchSpace) -> usize {
    match space {
        WrenchSpace::Planar => 3,
        WrenchSpace::Spatial => 6,
    }
}

/// The block of one contact at `position`, torques about `reference_point`.
///
/// Spatial: [I; skew(r)] with r = position - reference_point. Planar (the paper's Section
/// II-C b): [I_{2x3}; skew(r)_{2,:}], i.e. fx, fy and the z row of skew(r).
pub fn contact_block(
    position: &Point3<f64>,
    reference_point: &Point3<f64>,
    space: WrenchSpace,
) -> DMatrix<f64> {
    let r = position - reference_point;
    let skew = Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0);
    match space {
        WrenchSpace::Planar => DMatrix::from_row_slice(
            3,
            3,
            &[
                1.0,
                0.0,
                0.0,
                0.0,
                1.0,
                0.0,
                skew[(2, 0)],
                skew[(2, 1)],
                skew[(2, 2)],
            ],
        ),
        WrenchSpace::Spatial => {
            let mut g = DMatrix::zeros(6, 3);
            g.view_mut((0, 0), (3, 3)).copy_from(&Matrix3::identity());
            g.view_mut((3, 0), (3, 3)).copy_from(&skew);
            g
        }
    }
}

/// G = [G_1 ... G_n] for contacts at `positions`.
pub fn grasp_matrix(
    positions: &[Point3<f64>],
    reference_point: &Point3<f64>,
    space: WrenchSpace,
) -> DMatrix<f64> {
    let rows = wrench_rows(space);
    let mut g = DMatrix::zeros(rows, 3 * positions.len());
    for (i, p) in positions.iter().enumerate() {
        g.view_mut((0, 3 * i), (rows, 3))
            .copy_from(&contact_block(p, reference_point, space));
    }
    g
}
