//! What a margin solve returns.

use clarabel::solver::SolverStatus;
use nalgebra::Vector3;

/// How the solver ended. Not an error: an infeasible grasp is an answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum GraspStatus {
    /// Solved to full accuracy.
    Solved,
    /// Solved to reduced accuracy.
    AlmostSolved,
    /// No forces satisfy the constraints (an external wrench the contacts cannot balance).
    Infeasible,
    /// The margin is unbounded (cannot happen with bounded normal forces; reported if it does).
    Unbounded,
    /// Clarabel's iteration or time limit.
    MaxIterations,
    /// A numerical failure or lack of progress.
    NumericalError,
}

impl std::fmt::Display for GraspStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Solved => f.write_str("solved"),
            Self::AlmostSolved => f.write_str("solved to reduced accuracy"),
            Self::Infeasible => f.write_str("infeasible: no forces balance the wrench"),
            Self::Unbounded => f.write_str("unbounded margin"),
            Self::MaxIterations => f.write_str("stopped at the iteration or time limit"),
            Self::NumericalError => f.write_str("numerical error"),
        }
    }
}

impl GraspStatus {
    pub(crate) fn from_clarabel(status: SolverStatus) -> Self {
        match status {
            SolverStatus::Solved => GraspStatus::Solved,
            SolverStatus::AlmostSolved => GraspStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                GraspStatus::Infeasible
            }
            SolverStatus::DualInfeasible | SolverStatus::AlmostDualInfeasible => {
                GraspStatus::Unbounded
            }
            SolverStatus::MaxIterations | SolverStatus::MaxTime => GraspStatus::MaxIterations,
            _ => GraspStatus::NumericalError,
        }
    }

    /// Solved or almost solved: the forces and margin are meaningful.
    pub fn is_solved(self) -> bool {
        matches!(self, GraspStatus::Solved | GraspStatus::AlmostSolved)
    }

    /// A short name, as in the example's JSON.
    pub fn as_str(self) -> &'static str {
        match self {
            GraspStatus::Solved => "solved",
            GraspStatus::AlmostSolved => "almost_solved",
            GraspStatus::Infeasible => "infeasible",
            GraspStatus::Unbounded => "unbounded",
            GraspStatus::MaxIterations => "max_iterations",
            GraspStatus::NumericalError => "numerical_error",
        }
    }
}

/// The optimal contact forces and margin.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspSolution {
    /// The margin eta (N): every cone row exceeds it. Zero (or tiny) when no force closure.
    pub eta: f64,
    /// lambda_i per hand contact, world frame (N): the force the finger applies.
    pub forces: Vec<Vector3<f64>>,
    /// Forces of the environment contacts on the object, world frame (N).
    pub environment_forces: Vec<Vector3<f64>>,
    /// How the solver ended.
    pub status: GraspStatus,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Wall time of the solve, including the data update (s).
    pub solve_secs: f64,
}
