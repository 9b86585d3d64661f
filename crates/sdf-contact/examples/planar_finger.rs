//! A `ContactModel` of your own, projected onto an SDF: a planar two-link finger whose
//! fingertip sphere should touch a cylindrical handle that may slide along x (an object
//! coordinate, held by Eq. 13's penalty).
//!
//!     cargo run --release -p sdf-contact --example planar_finger
//!
//! q = [shoulder, elbow, handle x]. The finger's base is at the origin, its links lie in the
//! x-y plane, and the handle (radius 20 mm, axis z) starts 120 mm along x. The example runs the
//! paper's gradient descent (Algorithm 1) and Levenberg-Marquardt from the same start and
//! prints what each did.

use nalgebra::{DMatrix, DVector, Isometry3, Point3, Vector3};
use sdf_contact::{
    ContactEval, ContactModel, ContactProjector, Cylinder, ProjectorConfig, Result, Sdf,
};

const LINKS: [f64; 2] = [0.05, 0.04];
const TIP_RADIUS: f64 = 0.01;

struct PlanarFinger {
    handle: Cylinder,
    limits: Vec<(f64, f64)>,
}

impl PlanarFinger {
    /// Fingertip centre and its derivatives with respect to the two joints.
    fn tip(&self, q: &DVector<f64>) -> (Point3<f64>, [Vector3<f64>; 2]) {
        let (a, b) = (q[0], q[0] + q[1]);
        let elbow = Vector3::new(a.cos(), a.sin(), 0.0) * LINKS[0];
        let forearm = Vector3::new(b.cos(), b.sin(), 0.0) * LINKS[1];
        let d_forearm = Vector3::new(-b.sin(), b.cos(), 0.0) * LINKS[1];
        let d_elbow = Vector3::new(-a.sin(), a.cos(), 0.0) * LINKS[0];
        (
            Point3::from(elbow + forearm),
            [d_elbow + d_forearm, d_forearm],
        )
    }
}

impl ContactModel for PlanarFinger {
    fn dim(&self) -> usize {
        3
    }

    fn n_contacts(&self) -> usize {
        1
    }

    fn object_dofs(&self) -> &[usize] {
        &[2]
    }

    fn limits(&self) -> &[(f64, f64)] {
        &self.limits
    }

    fn evaluate(&self, q: &DVector<f64>) -> Result<ContactEval> {
        let (tip, d_tip) = self.tip(q);
        // The handle's frame: moved by q[2] along x. Distance of the sphere's surface.
        let world_from_handle = Isometry3::translation(q[2], 0.0, 0.0);
        let local = world_from_handle.inverse_transform_point(&tip);
        let (d, grad_local) = self.handle.distance_and_gradient(&local);
        let grad = world_from_handle.rotation * grad_local;
        // Eq. 12: dSDF/dq = dSDF/dp . dp/dq; moving the handle by +x moves the point by -x in
        // its frame.
        let jacobian =
            DMatrix::from_row_slice(1, 3, &[grad.dot(&d_tip[0]), grad.dot(&d_tip[1]), -grad.x]);
        Ok(ContactEval {
            distances: DVector::from_element(1, d - TIP_RADIUS),
            jacobian,
        })
    }
}

fn main() -> Result<()> {
    let finger = PlanarFinger {
        handle: Cylinder::new(0.05, 0.02)?,
        limits: vec![(-1.0, 1.0), (0.0, 2.0), (f64::NEG_INFINITY, f64::INFINITY)],
    };
    let q0 = DVector::from_column_slice(&[0.1, 0.4, 0.12]);
    let start = finger.evaluate(&q0)?.distances[0];
    println!(
        "start: q = {:.4?}, fingertip {:.1} mm off the handle",
        q0.as_slice(),
        start * 1e3
    );

    let gradient_descent = ProjectorConfig {
        rates: vec![0.05], // one alpha_f per contact (Eq. 14)
        ..ProjectorConfig::default()
    };
    // lambda of Eq. 13 is in m^2 of squared distance per squared unit of the object's
    // coordinates; here the coordinate is a length, so lambda = 1 weighs a millimetre of
    // handle motion as much as a millimetre of residual, and lambda = 100 a tenth of one.
    let held = ProjectorConfig {
        object_weight: 100.0,
        ..ProjectorConfig::levenberg_marquardt()
    };
    for (name, config) in [
        (
            "gradient descent (Algorithm 1), lambda 0.01",
            gradient_descent,
        ),
        (
            "Levenberg-Marquardt, lambda 0.01",
            ProjectorConfig::levenberg_marquardt(),
        ),
        ("Levenberg-Marquardt, lambda 100", held),
    ] {
        let projection = ContactProjector::new(config)?.project(&finger, &q0, None)?;
        println!(
            "{name}: {:?} after {} iterations, residual {:.2} mm, handle moved {:.2} mm, q* = {:.4?}",
            projection.status,
            projection.iterations,
            projection.max_residual * 1e3,
            projection.object_drift * 1e3,
            projection.q.as_slice()
        );
    }
    Ok(())
}
