//! [`MarginSolver`]: the paper's LP (and its SOCP variant) on Clarabel, with the solver's
//! structure kept across calls.

use std::time::Instant;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver};
use nalgebra::Vector3;

use crate::config::MarginConfig;
use crate::contact::Grasp;
use crate::error::{GraspError, Result};
use crate::problem::{build, PatternKey, ProblemData};
use crate::quality::{GraspQuality, Quality};
use crate::solution::{GraspSolution, GraspStatus};

/// A CSC pattern built from triplets, and the order that maps triplets to its entries.
struct Pattern {
    key: PatternKey,
    order: Vec<usize>,
    solver: DefaultSolver<f64>,
    nzval: Vec<f64>,
}

/// Maximises the grasp margin eta (Section II-C, the LP of Eq. 15-20).
///
/// The first call for a given number of contacts builds Clarabel's solver; later calls with the
/// same counts update its A and b in place (same sparsity) and solve again.
pub struct MarginSolver {
    config: MarginConfig,
    pattern: Option<Pattern>,
}

impl std::fmt::Debug for MarginSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MarginSolver")
            .field("config", &self.config)
            .field("built", &self.pattern.as_ref().map(|p| p.key.clone()))
            .finish()
    }
}

impl MarginSolver {
    /// `Err` if the config is invalid.
    pub fn new(config: MarginConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            pattern: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &MarginConfig {
        &self.config
    }

    /// Sets n_f, the normal-force limit of Eq. 18 (N), keeping the solver's structure: the
    /// limit is a right-hand side only, so the next solve updates b in place instead of
    /// rebuilding (a caller whose limit follows the measured grip changes it every step).
    /// `Err`, the limit unchanged, unless it is in (0, [`crate::MAX_NORMAL_FORCE`]] N.
    pub fn set_max_normal_force(&mut self, max_normal_force: f64) -> Result<()> {
        crate::config::check_force_bound("max_normal_force", max_normal_force)?;
        self.config.max_normal_force = max_normal_force;
        Ok(())
    }

    /// Solves the margin problem for `grasp`. `Err` only on bad input.
    pub fn solve(&mut self, grasp: &Grasp) -> Result<GraspSolution> {
        grasp.validate()?;
        let start = Instant::now();
        let data = build(grasp, &self.config);
        let key = PatternKey::of(grasp);
        let reuse = self.pattern.as_ref().is_some_and(|p| p.key == key);
        if reuse {
            self.update(&data)?;
        } else {
            self.pattern = Some(self.create(key, &data)?);
        }
        let pattern = self
            .pattern
            .as_mut()
            .ok_or_else(|| GraspError::Solver("no solver".into()))?;
        pattern.solver.solve();
        let solution = extract(&pattern.solver, grasp, start.elapsed().as_secs_f64());
        if !solution.status.is_solved() {
            log::debug!(
                "grasp-margin LP over {} contacts: {}",
                grasp.contacts.len(),
                solution.status
            );
        }
        Ok(solution)
    }

    fn settings(&self) -> Result<DefaultSettings<f64>> {
        DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .max_iter(self.config.max_iterations)
            // Measured on 3 contacts: refinement of the tiny KKT solves costs a third of the
            // time and changes no result at the tests' 1e-7 tolerance.
            .iterative_refinement_enable(false)
            .tol_gap_abs(self.config.gap_tolerance)
            .tol_gap_rel(self.config.gap_tolerance)
            .build()
            .map_err(|e| GraspError::Solver(e.to_string()))
    }

    fn create(&self, key: PatternKey, data: &ProblemData) -> Result<Pattern> {
        let (order, a) = to_csc(data);
        let p = CscMatrix::zeros((data.vars, data.vars));
        let mut q = vec![0.0; data.vars];
        q[data.vars - 1] = -1.0; // maximise eta
        let solver = DefaultSolver::new(&p, &q, &a, &data.b, &data.cones, self.settings()?)
            .map_err(|e| GraspError::Solver(format!("{e:?}")))?;
        Ok(Pattern {
            key,
            order,
            solver,
            nzval: a.nzval,
        })
    }

    fn update(&mut self, data: &ProblemData) -> Result<()> {
        let pattern = self
            .pattern
            .as_mut()
            .ok_or_else(|| GraspError::Solver("no solver".into()))?;
        for (slot, &t) in pattern.nzval.iter_mut().zip(&pattern.order) {
            *slot = data.triplets[t].2;
        }
        pattern
            .solver
            .update_A(&pattern.nzval)
            .map_err(|e| GraspError::Solver(e.to_string()))?;
        pattern
            .solver
            .update_b(&data.b)
            .map_err(|e| GraspError::Solver(e.to_string()))
    }
}

/// Sorts triplets by (column, row) into CSC; returns the triplet index of every entry.
fn to_csc(data: &ProblemData) -> (Vec<usize>, CscMatrix<f64>) {
    let mut order: Vec<usize> = (0..data.triplets.len()).collect();
    order.sort_by_key(|&t| (data.triplets[t].1, data.triplets[t].0));
    let mut colptr = vec![0usize; data.vars + 1];
    for &(_, col, _) in &data.triplets {
        colptr[col + 1] += 1;
    }
    for c in 0..data.vars {
        colptr[c + 1] += colptr[c];
    }
    let rowval = order.iter().map(|&t| data.triplets[t].0).collect();
    let nzval = order.iter().map(|&t| data.triplets[t].2).collect();
    (
        order,
        CscMatrix::new(data.rows, data.vars, colptr, rowval, nzval),
    )
}

fn extract(solver: &DefaultSolver<f64>, grasp: &Grasp, solve_secs: f64) -> GraspSolution {
    let x = &solver.solution.x;
    let force = |i: usize| Vector3::new(x[3 * i], x[3 * i + 1], x[3 * i + 2]);
    let n = grasp.contacts.len();
    let m = grasp.environment.len();
    GraspSolution {
        eta: x[3 * (n + m)],
        forces: (0..n).map(force).collect(),
        environment_forces: (n..n + m).map(force).collect(),
        status: GraspStatus::from_clarabel(solver.solution.status),
        iterations: solver.info.iterations,
        solve_secs,
    }
}

impl GraspQuality for MarginSolver {
    fn name(&self) -> &'static str {
        "force-closure margin (eta)"
    }

    fn quality(&mut self, grasp: &Grasp) -> Result<Quality> {
        let s = self.solve(grasp)?;
        Ok(Quality {
            value: if s.status.is_solved() { s.eta } else { 0.0 },
            status: s.status,
        })
    }
}
