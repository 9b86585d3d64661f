//! The [`DynamicalSystem`] trait and the linear DS.

use nalgebra::{SMatrix, SVector};

use crate::error::{check_finite, Result};

/// A first-order dynamical system x_dot = f(x) on R^D.
pub trait DynamicalSystem<const D: usize> {
    /// The desired velocity at `x`.
    fn velocity(&self, x: &SVector<f64, D>) -> SVector<f64, D>;
}

impl<const D: usize, F: Fn(&SVector<f64, D>) -> SVector<f64, D>> DynamicalSystem<D> for F {
    fn velocity(&self, x: &SVector<f64, D>) -> SVector<f64, D> {
        self(x)
    }
}

/// x_dot = -A (x - x*): with A symmetric positive definite, x converges to x* exponentially
/// at the rates of A's eigenvalues (1/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearDs<const D: usize> {
    /// The gain A (1/s).
    pub gain: SMatrix<f64, D, D>,
    /// The attractor x*.
    pub target: SVector<f64, D>,
}

impl<const D: usize> LinearDs<D> {
    /// `Err` if the gain or the target is not finite.
    pub fn new(gain: SMatrix<f64, D, D>, target: SVector<f64, D>) -> Result<Self> {
        check_finite("linear DS gain", gain.as_slice())?;
        check_finite("linear DS target", target.as_slice())?;
        Ok(Self { gain, target })
    }

    /// A = rate * I.
    pub fn isotropic(rate: f64, target: SVector<f64, D>) -> Result<Self> {
        crate::error::check_positive("linear DS rate", rate)?;
        Self::new(SMatrix::identity() * rate, target)
    }
}

impl<const D: usize> DynamicalSystem<D> for LinearDs<D> {
    fn velocity(&self, x: &SVector<f64, D>) -> SVector<f64, D> {
        -self.gain * (x - self.target)
    }
}
