//! Registers a scan onto a model and prints the result as JSON.
//!
//! `cargo run --release -p perception-icp --example register -- SCAN.ply MODEL.ply
//!  [--prior x,y,z,qx,qy,qz,qw] [--voxel M] [--viewpoint x,y,z] [--axis px,py,pz,ax,ay,az]
//!  [--symmetry-order N] [--repeat N]`
//!
//! `--prior` is world_from_object (translation, unit quaternion); `--viewpoint` the sensor
//! position for orienting scan normals (default: outward from the scan's centre); `--axis` a
//! symmetry axis of the model (point and direction) to search rotations about (without it,
//! a pose turned about a symmetry axis fits as well as the true one, and no status can tell);
//! `--repeat` runs the estimate N times (default 1) and reports the run of median total time
//! (the first run of a process also pays for starting the thread pool and first-touch page
//! faults; the estimates are identical). Prints `model_from_scan` (row-major 4 x 4),
//! `fitness`, `inlier_rmse`, `status`, the ranked `hypotheses`, `stage_ms`. Exits 1 when the
//! status is not Ok (Ambiguous: the scan cannot tell the hypotheses apart).
//!
//! Exit code 0 when the status is `Ok`; 1 when the estimate ran but its status is not `Ok`
//! (the JSON is printed all the same); 2 on bad arguments or files.

use std::process::ExitCode;

use clap::Parser;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use perception_icp::{
    read_ply, AxisSweep, Estimate, PoseEstimator, RegistrationConfig, RegistrationPipeline,
};

#[derive(Parser, Debug)]
#[command(name = "register", about = "Register a scan onto a model (PLY files)")]
struct Args {
    /// The scan (PLY).
    scan: String,
    /// The model (PLY).
    model: String,
    /// world_from_object prior: x,y,z,qx,qy,qz,qw (m; a quaternion of any non-zero length).
    #[arg(long, allow_hyphen_values = true)]
    prior: Option<String>,
    /// Voxel size for both clouds (m; default 0.005).
    #[arg(long, allow_hyphen_values = true)]
    voxel: Option<f64>,
    /// Sensor position x,y,z for orienting the scan's normals (m).
    #[arg(long, allow_hyphen_values = true)]
    viewpoint: Option<String>,
    /// Symmetry axis of the model: px,py,pz,ax,ay,az (a point and a direction).
    #[arg(long, allow_hyphen_values = true)]
    axis: Option<String>,
    /// The model's exact symmetry about `--axis`: poses a multiple of 360 / N deg apart about
    /// it are one pose (2 for a bar through the axis; default 1, none).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    symmetry_order: u32,
    /// Runs of the estimate; the one of median total time is reported.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
    repeat: u32,
}

/// `n` finite comma-separated numbers from `text`, or an error naming `what`.
fn numbers(text: &str, n: usize, what: &str) -> Result<Vec<f64>, String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{what}: not numbers: {text}"))?;
    if v.len() != n {
        return Err(format!(
            "{what}: expected {n} comma-separated numbers, got {}",
            v.len()
        ));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(format!("{what}: every number must be finite: {text}"));
    }
    Ok(v)
}

/// The prior pose from `x,y,z,qx,qy,qz,qw`; `Err` for a zero quaternion.
fn prior(text: &str) -> Result<Isometry3<f64>, String> {
    let v = numbers(text, 7, "--prior")?;
    let q = Unit::try_new(Quaternion::new(v[6], v[3], v[4], v[5]), 1e-12)
        .ok_or("--prior: the quaternion qx,qy,qz,qw is zero")?;
    Ok(Isometry3::from_parts(
        Translation3::new(v[0], v[1], v[2]),
        UnitQuaternion::from(q),
    ))
}

fn config(args: &Args) -> Result<RegistrationConfig, String> {
    let mut config = RegistrationConfig::default();
    if let Some(voxel) = args.voxel {
        config.voxel = voxel;
    }
    if let Some(axis) = &args.axis {
        let v = numbers(axis, 6, "--axis")?;
        let dir =
            Unit::try_new(Vector3::new(v[3], v[4], v[5]), 1e-12).ok_or("--axis: zero direction")?;
        config.axis_sweep = Some(AxisSweep {
            symmetry_order: args.symmetry_order,
            ..AxisSweep::new(Point3::new(v[0], v[1], v[2]), dir)
        });
    }
    Ok(config)
}

/// The estimate of median total time over `args.repeat` runs; errors name the file at fault.
fn estimate(args: &Args) -> Result<Estimate, String> {
    let prior = args.prior.as_deref().map(prior).transpose()?;
    let mut scan = read_ply(&args.scan).map_err(|e| e.to_string())?;
    if let Some(v) = &args.viewpoint {
        let v = numbers(v, 3, "--viewpoint")?;
        scan.sensor_origin = Some(Point3::new(v[0], v[1], v[2]));
    }
    let model = read_ply(&args.model).map_err(|e| e.to_string())?;
    let pipeline = RegistrationPipeline::new(&model, config(args)?)
        .map_err(|e| format!("{}: {e}", args.model))?;
    let mut runs = (0..args.repeat)
        .map(|_| pipeline.estimate(&scan, prior))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| format!("{}: {e}", args.scan))?;
    runs.sort_by(|a, b| a.stage_ms.total_ms.total_cmp(&b.stage_ms.total_ms));
    let middle = runs.len() / 2;
    Ok(runs.swap_remove(middle))
}

fn to_json(e: &Estimate) -> serde_json::Value {
    let m = e.model_from_scan.to_homogeneous();
    let rows: Vec<Vec<f64>> = (0..4)
        .map(|r| (0..4).map(|c| m[(r, c)]).collect())
        .collect();
    let s = e.stage_ms;
    serde_json::json!({
        "model_from_scan": rows,
        "fitness": e.fitness,
        "inlier_rmse": e.inlier_rmse,
        "status": format!("{:?}", e.status),
        "hypotheses": e.hypotheses.iter().map(|h| {
            let m = h.model_from_scan.to_homogeneous();
            serde_json::json!({
                "model_from_scan": (0..4).map(|r| (0..4).map(|c| m[(r, c)]).collect::<Vec<f64>>()).collect::<Vec<_>>(),
                "fitness": h.fitness,
                "inlier_rmse": h.inlier_rmse,
                "fine_residual": h.fine_residual,
                "score": h.score,
            })
        }).collect::<Vec<_>>(),
        "stage_ms": {
            "downsample": s.downsample_ms, "normals": s.normals_ms, "fpfh": s.fpfh_ms,
            "ransac": s.ransac_ms, "icp_coarse": s.icp_coarse_ms, "icp_fine": s.icp_fine_ms,
            "axis_sweep": s.axis_sweep_ms, "hypotheses": s.hypotheses_ms, "total": s.total_ms,
        },
    })
}

fn main() -> ExitCode {
    let args = Args::parse();
    match estimate(&args) {
        Ok(e) => {
            match serde_json::to_string_pretty(&to_json(&e)) {
                Ok(text) => println!("{text}"),
                Err(err) => {
                    eprintln!("register: {err}");
                    return ExitCode::from(2);
                }
            }
            if e.status.is_ok() {
                ExitCode::SUCCESS
            } else {
                eprintln!(
                    "register: status {:?} (fitness {:.3}): the pose is not to be trusted",
                    e.status, e.fitness
                );
                ExitCode::from(1)
            }
        }
        Err(message) => {
            eprintln!("register: {message}");
            ExitCode::from(2)
        }
    }
}
