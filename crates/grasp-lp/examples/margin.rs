//! Solves the grasp-margin problem of a JSON grasp file and prints the result as JSON.
//!
//! `cargo run --release -p grasp-lp --features serde --example margin -- GRASP.json`
//! (the file format: `grasp_lp::parse_grasp_file`). Exit code 0 when the solver's status is
//! solved, 1 when it is not (the JSON, with the status, is printed all the same), 2 on a bad
//! file.

use std::process::ExitCode;

use grasp_lp::{parse_grasp_file, MarginSolver};

fn main() -> ExitCode {
    let Some(path) = std::env::args().nth(1) else {
        eprintln!("usage: margin GRASP.json");
        return ExitCode::from(2);
    };
    match run(&path) {
        Ok((json, solved)) => {
            println!("{json}");
            if solved {
                ExitCode::SUCCESS
            } else {
                eprintln!("margin: {path}: the solver did not reach an optimum (see status)");
                ExitCode::from(1)
            }
        }
        Err(message) => {
            eprintln!("margin: {path}: {message}");
            ExitCode::from(2)
        }
    }
}

/// The solution as JSON, and whether the solver's status is solved.
fn run(path: &str) -> Result<(String, bool), String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let (grasp, config) = parse_grasp_file(&text).map_err(|e| e.to_string())?;
    let mut solver = MarginSolver::new(config).map_err(|e| e.to_string())?;
    let s = solver.solve(&grasp).map_err(|e| e.to_string())?;
    let triple = |v: &nalgebra::Vector3<f64>| vec![v.x, v.y, v.z];
    let out = serde_json::json!({
        "eta": s.eta,
        "forces": s.forces.iter().map(triple).collect::<Vec<_>>(),
        "environment_forces": s.environment_forces.iter().map(triple).collect::<Vec<_>>(),
        "status": s.status.as_str(),
        "iterations": s.iterations,
        "solve_us": s.solve_secs * 1e6,
    });
    let text = serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?;
    Ok((text, s.status.is_solved()))
}
