//! The in-hand manipulation DS of Khadivar and Billard (2023) with a passive-DS controller.

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::dynamical_system::DynamicalSystem;
use crate::error::{check_finite, check_positive, DsError, Result};

/// Parameters of the fingertip DS. `Default` is the reference's (k 1, d_max 0.05 m,
/// k_rbf 15, l0 5, l1 2.5).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PassiveDsConfig {
    /// Base gain k (1/s).
    pub k: f64,
    /// Error clipping radius d_max (m).
    pub d_max: f64,
    /// Gain of the RBF term k_rbf (1/s), largest near the attractor.
    pub k_rbf: f64,
    /// Damping eigenvalue l0 along the desired velocity (N s/m), also the force gain.
    pub l0: f64,
    /// Damping eigenvalue l1 across the desired velocity (N s/m).
    pub l1: f64,
}

impl Default for PassiveDsConfig {
    fn default() -> Self {
        Self {
            k: 1.0,
            d_max: 0.05,
            k_rbf: 15.0,
            l0: 5.0,
            l1: 2.5,
        }
    }
}

/// f(x) = (k + k_rbf exp(-0.5 dx^T S dx)) dx with dx = x* - x clipped to |dx| <= d_max and
/// S = I / (4 d_max^2). A radial field about x*, so it is the negative gradient of a potential
/// ([`FingertipDs::potential`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingertipDs {
    config: PassiveDsConfig,
    /// The attractor x* (m).
    pub target: Vector3<f64>,
}

impl FingertipDs {
    /// `Err` on a non-positive parameter or a non-finite target.
    pub fn new(config: PassiveDsConfig, target: Vector3<f64>) -> Result<Self> {
        check_positive("k", config.k)?;
        check_positive("d_max", config.d_max)?;
        if !(config.k_rbf.is_finite() && config.k_rbf >= 0.0) {
            return Err(DsError::InvalidParameter {
                name: "k_rbf",
                value: config.k_rbf,
                reason: "must be finite and >= 0",
            });
        }
        check_positive("l0", config.l0)?;
        check_positive("l1", config.l1)?;
        check_finite("DS target", target.as_slice())?;
        Ok(Self { config, target })
    }

    /// The configuration.
    pub fn config(&self) -> &PassiveDsConfig {
        &self.config
    }

    fn gain(&self, r: f64) -> f64 {
        let d = self.config.d_max;
        self.config.k + self.config.k_rbf * (-r * r / (8.0 * d * d)).exp()
    }

    /// V(x) with f = -grad V: the integral of gain(s) s ds to r = |x* - x| (m^2/s), linear
    /// beyond d_max where the clipped field has constant magnitude.
    pub fn potential(&self, x: &Vector3<f64>) -> f64 {
        let (k, k_rbf, d) = (self.config.k, self.config.k_rbf, self.config.d_max);
        let inner =
            |r: f64| 0.5 * k * r * r + 4.0 * k_rbf * d * d * (1.0 - (-r * r / (8.0 * d * d)).exp());
        let r = (self.target - x).norm();
        if r <= d {
            inner(r)
        } else {
            inner(d) + self.gain(d) * d * (r - d)
        }
    }

    /// The passive-DS force F = l0 f(x) - D x_dot, D = l0 e e^T + l1 (I - e e^T) with
    /// e = f / |f| (isotropic l0 at the attractor). Energy 1/2 x_dot^T M x_dot + l0 V(x) then
    /// decreases at the rate x_dot^T D x_dot.
    pub fn force(&self, x: &Vector3<f64>, x_dot: &Vector3<f64>) -> Vector3<f64> {
        let f = self.velocity(x);
        self.config.l0 * f - self.damping(&f) * x_dot
    }

    /// The damping matrix D for desired velocity `f`.
    pub fn damping(&self, f: &Vector3<f64>) -> Matrix3<f64> {
        let (l0, l1) = (self.config.l0, self.config.l1);
        match f.try_normalize(1e-12) {
            Some(e) => {
                let ee = e * e.transpose();
                ee * l0 + (Matrix3::identity() - ee) * l1
            }
            None => Matrix3::identity() * l0,
        }
    }
}

impl DynamicalSystem<3> for FingertipDs {
    fn velocity(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let mut dx = self.target - x;
        let r = dx.norm();
        if r > self.config.d_max {
            dx *= self.config.d_max / r;
        }
        dx * self.gain(dx.norm())
    }
}

/// C = J K_q^-1 J^T with K_q = `joint_stiffness` I: the fingertip's Cartesian compliance
/// (m/N) under a joint-position PD of that stiffness (N m/rad). A target offset C F presses
/// a held fingertip with F at steady state, so C stands for K_x^-1 of Eq. 22 for a hand whose
/// fingertip stiffness is set by its joints. `Err` unless J has 3 rows and is finite and the
/// stiffness is finite and positive.
pub fn pd_compliance(jacobian: &DMatrix<f64>, joint_stiffness: f64) -> Result<Matrix3<f64>> {
    check_fingertip_jacobian(jacobian)?;
    check_positive("joint stiffness", joint_stiffness)?;
    let jjt = jacobian * jacobian.transpose();
    Ok(Matrix3::from_fn(|r, c| jjt[(r, c)] / joint_stiffness))
}

/// `Err` unless a fingertip Jacobian has 3 rows and is finite.
fn check_fingertip_jacobian(jacobian: &DMatrix<f64>) -> Result<()> {
    if jacobian.nrows() != 3 {
        return Err(DsError::WrongShape {
            what: "fingertip jacobian",
            expected: "3 x n".into(),
            got: jacobian.shape(),
        });
    }
    check_finite("fingertip jacobian", jacobian.as_slice())
}

/// tau = J^T F for a fingertip force (the caller adds null-space and gravity terms).
/// `Err` unless J has 3 rows.
pub fn joint_torque(jacobian: &DMatrix<f64>, force: &Vector3<f64>) -> Result<DVector<f64>> {
    check_fingertip_jacobian(jacobian)?;
    check_finite("fingertip force", force.as_slice())?;
    Ok(jacobian.tr_mul(&DVector::from_column_slice(force.as_slice())))
}
