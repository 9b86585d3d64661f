//! Rolling a DS forward at a fixed rate.

use nalgebra::SVector;

use crate::dynamical_system::DynamicalSystem;
use crate::error::{check_finite, check_positive, Result};

/// The integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Scheme {
    /// x += dt f(x): what a controller running at the rate does.
    Euler,
    /// Classical fourth-order Runge-Kutta.
    #[default]
    RungeKutta4,
}

/// The path of `ds` from `x0` for `duration_secs` at `rate_hz`: x0 then one state per step
/// (round(duration * rate) steps). `Err` on a non-finite start or a non-positive rate or
/// duration.
pub fn integrate<const D: usize, S: DynamicalSystem<D> + ?Sized>(
    ds: &S,
    x0: &SVector<f64, D>,
    rate_hz: f64,
    duration_secs: f64,
    scheme: Scheme,
) -> Result<Vec<SVector<f64, D>>> {
    check_finite("DS start", x0.as_slice())?;
    check_positive("rate_hz", rate_hz)?;
    check_positive("duration_secs", duration_secs)?;
    let dt = 1.0 / rate_hz;
    let steps = (duration_secs * rate_hz).round() as usize;
    let mut path = Vec::with_capacity(steps + 1);
    let mut x = *x0;
    path.push(x);
    for _ in 0..steps {
        x = step(ds, &x, dt, scheme);
        path.push(x);
    }
    Ok(path)
}

/// One step of length `dt`.
pub fn step<const D: usize, S: DynamicalSystem<D> + ?Sized>(
    ds: &S,
    x: &SVector<f64, D>,
    dt: f64,
    scheme: Scheme,
) -> SVector<f64, D> {
    match scheme {
        Scheme::Euler => x + ds.velocity(x) * dt,
        Scheme::RungeKutta4 => {
            let k1 = ds.velocity(x);
            let k2 = ds.velocity(&(x + k1 * (0.5 * dt)));
            let k3 = ds.velocity(&(x + k2 * (0.5 * dt)));
            let k4 = ds.velocity(&(x + k3 * dt));
            x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0)
        }
    }
}
