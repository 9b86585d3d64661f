//! From a contact force to joint targets, the way LP + DS corrects a finger (the paper's
//! Section II-C 2): the force a grasp LP asks for becomes an attractor offset (Eq. 22-23), a
//! fingertip DS flows towards the attractor, and a damped least-squares step turns each DS
//! velocity into joint motion, plain or weighted away from the joints' limits.
//!
//!     cargo run --release -p ds-attractor --example press_a_wall
//!
//! The finger is planar: three joints about y, links of 50, 40 and 30 mm in the x-z plane.
//! Its tip touches a wall (the plane x = the tip's start) and should press it with 3 N, then
//! also slide 30 mm up it. The middle joint starts 0.05 rad below its upper limit: for the
//! slide, plain DLS drives it onto the limit, and the limit-weighted step lets the other two
//! joints take the motion.

use ds_attractor::{
    dls_joint_velocity, joint_limit_weights, weighted_dls_joint_velocity, AttractorBuilder,
    ContactStiffness, DynamicalSystem, FingertipDs, ForceMap, PassiveDsConfig, Result,
};
use nalgebra::{DMatrix, DVector, Point3, Vector3};

const LINKS: [f64; 3] = [0.05, 0.04, 0.03];
const LIMITS: [(f64, f64); 3] = [(-0.5, 0.5), (0.0, 0.9), (0.0, 1.6)];

/// Tip position and the 3 x 3 Jacobian (rows x, y, z; the y row is zero).
fn tip(q: &[f64; 3]) -> (Point3<f64>, DMatrix<f64>) {
    let mut angle = 0.0;
    let mut p = Vector3::zeros();
    let mut j = DMatrix::zeros(3, 3);
    for (i, (&qi, &l)) in q.iter().zip(&LINKS).enumerate() {
        angle += qi;
        let (s, c) = angle.sin_cos();
        p += Vector3::new(c, 0.0, -s) * l;
        // Link i moves with joints 0..=i.
        for col in 0..=i {
            j[(0, col)] -= s * l;
            j[(2, col)] -= c * l;
        }
    }
    (Point3::from(p), j)
}

/// Drives the fingertip to `target` for 1 s at 200 Hz; returns the final tip error (m) and the
/// largest value the middle joint reached.
fn drive(target: Point3<f64>, q0: [f64; 3], weighted: bool) -> Result<(f64, f64)> {
    let ds = FingertipDs::new(PassiveDsConfig::default(), target.coords)?;
    let (dt, damping) = (1.0 / 200.0, 0.01);
    let (mut q, mut last, mut highest) = (q0, [0.0; 3], q0[1]);
    for _ in 0..200 {
        let (x, j) = tip(&q);
        let dx = DVector::from_column_slice((ds.velocity(&x.coords) * dt).as_slice());
        let dq = if weighted {
            let w = joint_limit_weights(&q, &LIMITS, Some(&last), 1e6)?;
            weighted_dls_joint_velocity(&j, &dx, damping, &w)?
        } else {
            dls_joint_velocity(&j, &dx, damping)?
        };
        for i in 0..3 {
            q[i] = (q[i] + dq[i]).clamp(LIMITS[i].0, LIMITS[i].1);
            last[i] = dq[i];
        }
        highest = highest.max(q[1]);
    }
    Ok(((tip(&q).0 - target).norm(), highest))
}

fn main() -> Result<()> {
    let q0 = [0.0, 0.85, 0.3];
    let (start, _) = tip(&q0);
    // The contact: the wall x = start.x, its outward normal towards the finger (-x).
    let normal = -Vector3::x();
    let force = Vector3::new(3.0, 0.0, 0.0); // what the LP asks the fingertip to push with
                                             // Eq. 21-23: x* = x + K_x^-1 G lambda, K_x = diag(300, 300, 600) N/m in the contact frame.
    let builder = AttractorBuilder::new(ContactStiffness::default(), ForceMap::ContactFrame)?;
    let attractor = builder.attractors(&[(start, normal)], &[force])?[0];
    println!(
        "fingertip at ({:.1}, {:.1}) mm; attractor {:.1} mm into the wall",
        start.x * 1e3,
        start.z * 1e3,
        (attractor.x - start.x) * 1e3
    );
    // A second target along the wall, 30 mm higher: the press and a slide together.
    let slid = attractor + Vector3::new(0.0, 0.0, 0.03);
    for (what, target) in [("press", attractor), ("press and slide", slid)] {
        for weighted in [false, true] {
            let (error, highest) = drive(target, q0, weighted)?;
            println!(
                "{what:>15}, {}: error after 1 s {:.2} mm, middle joint up to {highest:.3} rad (limit {})",
                if weighted { "limit-weighted DLS" } else { "plain DLS        " },
                error * 1e3,
                LIMITS[1].1
            );
        }
    }
    Ok(())
}
