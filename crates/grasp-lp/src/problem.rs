//! The margin problem in Clarabel's form: minimise -eta subject to A x + s = b, s in K, with
//! x = [lambda_1 .. lambda_n, lambda_env_1 .. lambda_env_m, eta] (world-frame forces, N).
//!
//! Rows, in cone order: the balance G lambda + w = 0 (zero cone); per hand contact the cone
//! rows F_i lambda_i >= eta 1 (LP), the normal row n_i . lambda_i >= eta and the bound
//! n_i . lambda_i <= n_f; per environment contact its cone rows (>= 0), normal row and optional
//! bound; eta >= 0 (all nonnegative cone); then, for the SOCP, one 3-dim second-order cone per
//! contact. Every 3-vector coefficient is stored with all three entries, zeros included, so the
//! sparsity pattern depends only on the counts and the config: a solver built once is updated
//! in place for the next grasp.

use clarabel::solver::SupportedConeT;
use nalgebra::{Matrix3, Vector3};

use crate::config::{Formulation, MarginConfig};
use crate::contact::{contact_frame, Grasp};
use crate::grasp_matrix::{contact_block, wrench_rows};

/// The problem data as triplets in a fixed order, the right-hand side and the cones.
pub(crate) struct ProblemData {
    pub rows: usize,
    pub vars: usize,
    pub triplets: Vec<(usize, usize, f64)>,
    pub b: Vec<f64>,
    pub cones: Vec<SupportedConeT<f64>>,
}

/// What fixes the sparsity pattern: the counts and which environment contacts are bounded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct PatternKey {
    pub hand: usize,
    pub environment_bounded: Vec<bool>,
}

impl PatternKey {
    pub fn of(grasp: &Grasp) -> Self {
        Self {
            hand: grasp.contacts.len(),
            environment_bounded: grasp
                .environment
                .iter()
                .map(|e| e.max_normal_force.is_some())
                .collect(),
        }
    }
}

struct Builder {
    row: usize,
    triplets: Vec<(usize, usize, f64)>,
    b: Vec<f64>,
}

impl Builder {
    /// One row: `coeff . x[var..var+3]` (+ `eta_coeff * eta`) with right-hand side `rhs`.
    fn row(&mut self, var: usize, coeff: &Vector3<f64>, eta: Option<(usize, f64)>, rhs: f64) {
        for j in 0..3 {
            self.triplets.push((self.row, var + j, coeff[j]));
        }
        if let Some((col, c)) = eta {
            self.triplets.push((self.row, col, c));
        }
        self.b.push(rhs);
        self.row += 1;
    }
}

/// Local cone rows [-b cos t, -b sin t, a] in (t1, t2, n) coordinates, t = 2 pi j / k
/// (Eq. 15-16), as world-frame rows R_i * local (Eq. 17).
fn facet_rows(
    frame: &Matrix3<f64>,
    facets: usize,
    a: f64,
    b: f64,
) -> impl Iterator<Item = Vector3<f64>> + '_ {
    (1..=facets).map(move |j| {
        let t = std::f64::consts::TAU * j as f64 / facets as f64;
        frame * Vector3::new(-b * t.cos(), -b * t.sin(), a)
    })
}

pub(crate) fn build(grasp: &Grasp, config: &MarginConfig) -> ProblemData {
    let n = grasp.contacts.len();
    let eta = 3 * (n + grasp.environment.len());
    let lp = config.formulation == Formulation::Lp;
    let mut bld = Builder {
        row: 0,
        triplets: Vec::new(),
        b: Vec::new(),
    };
    let frames: Vec<Matrix3<f64>> = grasp
        .contacts
        .iter()
        .map(|c| contact_frame(&c.normal))
        .collect();
    let env_frames: Vec<Matrix3<f64>> = grasp
        .environment
        .iter()
        .map(|c| contact_frame(&c.normal))
        .collect();
    balance_rows(&mut bld, grasp, config);
    let eq_rows = bld.row;
    hand_contact_rows(&mut bld, &frames, config, eta, lp);
    environment_rows(&mut bld, &env_frames, grasp, config, lp);
    // eta >= 0 (with an external wrench a negative eta would admit pulling forces); then
    // n . lambda >= 0 follows from n . lambda >= eta.
    bld.triplets.push((bld.row, eta, -1.0));
    bld.b.push(0.0);
    bld.row += 1;
    let nonneg_rows = bld.row - eq_rows;
    let mut cones = vec![
        SupportedConeT::ZeroConeT(eq_rows),
        SupportedConeT::NonnegativeConeT(nonneg_rows),
    ];
    if !lp {
        // (a n . lambda - eta, b t1 . lambda, b t2 . lambda) in the second-order cone.
        let (a, bt) = config.cone_coefficients(config.mu);
        for (i, frame) in frames.iter().enumerate() {
            second_order_rows(&mut bld, 3 * i, frame, a, bt, Some(eta));
            cones.push(SupportedConeT::SecondOrderConeT(3));
        }
        for (e, (frame, contact)) in env_frames.iter().zip(&grasp.environment).enumerate() {
            let (ae, be) = config.cone_coefficients(contact.mu);
            second_order_rows(&mut bld, 3 * (n + e), frame, ae, be, None);
            cones.push(SupportedConeT::SecondOrderConeT(3));
        }
    }
    ProblemData {
        rows: bld.row,
        vars: eta + 1,
        triplets: bld.triplets,
        b: bld.b,
        cones,
    }
}

/// The balance rows: G lambda + G_env lambda_env = -w_ext (the full LP's G lambda = 0, with
/// environment contacts and an external wrench).
fn balance_rows(bld: &mut Builder, grasp: &Grasp, config: &MarginConfig) {
    let w = wrench_rows(config.wrench_space);
    let blocks: Vec<_> = grasp
        .contacts
        .iter()
        .map(|c| c.position)
        .chain(grasp.environment.iter().map(|c| c.position))
        .map(|p| contact_block(&p, &grasp.reference_point, config.wrench_space))
        .collect();
    let external = grasp
        .external_wrench
        .map(|v| external_rows(&v, w))
        .unwrap_or_else(|| vec![0.0; w]);
    for (r, ext) in external.iter().enumerate() {
        for (i, block) in blocks.iter().enumerate() {
            let coeff = Vector3::new(block[(r, 0)], block[(r, 1)], block[(r, 2)]);
            for j in 0..3 {
                bld.triplets.push((bld.row, 3 * i + j, coeff[j]));
            }
        }
        bld.b.push(-ext);
        bld.row += 1;
    }
}

/// Hand contacts: F_i lambda_i >= eta (Eq. 18), n . lambda >= eta, n . lambda <= n_f (Eq. 20).
fn hand_contact_rows(
    bld: &mut Builder,
    frames: &[Matrix3<f64>],
    config: &MarginConfig,
    eta: usize,
    lp: bool,
) {
    let (a, bt) = config.cone_coefficients(config.mu);
    for (i, frame) in frames.iter().enumerate() {
        let normal = frame.column(2).into_owned();
        if lp {
            for row in facet_rows(frame, config.facets, a, bt) {
                bld.row(3 * i, &-row, Some((eta, 1.0)), 0.0);
            }
        }
        // The normal row of Eq. 15 (n . lambda >= eta). The cone rows sum to
        // k (a f_n - eta) >= 0 (the facet directions sum to zero), so for a <= 1 they already
        // give f_n >= eta / a >= eta; the row is then redundant and left out (same feasible
        // set, a smaller problem). The same holds for the second-order cone.
        if a > 1.0 {
            bld.row(3 * i, &-normal, Some((eta, 1.0)), 0.0);
        }
        bld.row(3 * i, &normal, None, config.max_normal_force);
    }
}

/// Environment contacts: their own cones, no margin, an optional normal-force bound.
fn environment_rows(
    bld: &mut Builder,
    env_frames: &[Matrix3<f64>],
    grasp: &Grasp,
    config: &MarginConfig,
    lp: bool,
) {
    let n = grasp.contacts.len();
    for (e, (frame, contact)) in env_frames.iter().zip(&grasp.environment).enumerate() {
        let var = 3 * (n + e);
        let normal = frame.column(2).into_owned();
        let (ae, be) = config.cone_coefficients(contact.mu);
        if lp {
            for row in facet_rows(frame, config.facets, ae, be) {
                bld.row(var, &-row, None, 0.0);
            }
        }
        bld.row(var, &-normal, None, 0.0);
        if let Some(bound) = contact.max_normal_force {
            bld.row(var, &normal, None, bound);
        }
    }
}

fn second_order_rows(
    bld: &mut Builder,
    var: usize,
    frame: &Matrix3<f64>,
    a: f64,
    b: f64,
    eta: Option<usize>,
) {
    let t1 = frame.column(0).into_owned();
    let t2 = frame.column(1).into_owned();
    let n = frame.column(2).into_owned();
    bld.row(var, &(-a * n), eta.map(|col| (col, 1.0)), 0.0);
    bld.row(var, &(-b * t1), None, 0.0);
    bld.row(var, &(-b * t2), None, 0.0);
}

/// The external wrench's rows for the wrench space: (fx, fy, tau_z) or all six.
fn external_rows(w: &nalgebra::Vector6<f64>, rows: usize) -> Vec<f64> {
    if rows == 3 {
        vec![w[0], w[1], w[5]]
    } else {
        w.iter().copied().collect()
    }
}
