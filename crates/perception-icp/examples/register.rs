//! Registers a scan onto a model and prints the result as JSON.
//!
//! `cargo run --release -p perception-icp --example register -- SCAN.ply MODEL.ply
//!  [--prior x,y,z,qx,qy,qz,qw] [--voxel M] [--viewpoint x,y,z] [--axis px,py,pz,ax,ay,az]
//!  [--repeat N]`
//!
//! `--prior` is world_from_object (translation, unit quaternion); `--viewpoint` the sensor
//! position for orienting scan normals (default: outward from the scan's centre); `--axis` a
//! symmetry axis of the model (point and direction) to search rotations about; `--repeat`
//! runs the estimate N times (default 1) and reports the run of median total time (the
//! first run of a process also pays for starting the thread pool and first-touch page
//! faults; the estimates are identical). Prints
//! `model_from_scan` (row-major 4 x 4), `fitness`, `inlier_rmse`, `status`, `stage_ms`.
//! Exit code 2 on bad arguments or files.

use std::process::ExitCode;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, Unit, UnitQuaternion, Vector3};
use perception_icp::{
    read_ply, AxisSweep, PoseEstimator, RegistrationConfig, RegistrationPipeline,
};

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
    Ok(v)
}

fn run(args: &[String]) -> Result<String, String> {
    let mut positional = Vec::new();
    let mut config = RegistrationConfig::default();
    let (mut prior, mut viewpoint) = (None, None);
    let mut repeat = 1usize;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| it.next().cloned().ok_or(format!("{name} needs a value"));
        match a.as_str() {
            "--prior" => {
                let v = numbers(&value("--prior")?, 7, "--prior")?;
                let q = Unit::new_normalize(Quaternion::new(v[6], v[3], v[4], v[5]));
                prior = Some(Isometry3::from_parts(
                    Translation3::new(v[0], v[1], v[2]),
                    UnitQuaternion::from(q),
                ));
            }
            "--voxel" => {
                config.voxel = value("--voxel")?
                    .parse()
                    .map_err(|_| "--voxel: not a number".to_string())?
            }
            "--viewpoint" => {
                let v = numbers(&value("--viewpoint")?, 3, "--viewpoint")?;
                viewpoint = Some(Point3::new(v[0], v[1], v[2]));
            }
            "--axis" => {
                let v = numbers(&value("--axis")?, 6, "--axis")?;
                let axis = Unit::try_new(Vector3::new(v[3], v[4], v[5]), 1e-12)
                    .ok_or("--axis: zero direction")?;
                config.axis_sweep = Some(AxisSweep::new(Point3::new(v[0], v[1], v[2]), axis));
            }
            "--repeat" => {
                repeat = value("--repeat")?
                    .parse()
                    .ok()
                    .filter(|n| *n >= 1)
                    .ok_or_else(|| "--repeat: not a whole number >= 1".to_string())?
            }
            flag if flag.starts_with("--") => return Err(format!("unknown option {flag}")),
            file => positional.push(file.to_string()),
        }
    }
    let [scan_path, model_path] = positional.as_slice() else {
        return Err("usage: register SCAN.ply MODEL.ply [--prior x,y,z,qx,qy,qz,qw] [--voxel M] [--viewpoint x,y,z] [--axis px,py,pz,ax,ay,az] [--repeat N]".into());
    };
    let mut scan = read_ply(scan_path).map_err(|e| e.to_string())?;
    scan.sensor_origin = viewpoint;
    let model = read_ply(model_path).map_err(|e| e.to_string())?;
    let pipeline = RegistrationPipeline::new(&model, config).map_err(|e| e.to_string())?;
    let mut runs = (0..repeat)
        .map(|_| pipeline.estimate(&scan, prior))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| e.to_string())?;
    runs.sort_by(|a, b| a.stage_ms.total_ms.total_cmp(&b.stage_ms.total_ms));
    let e = runs[runs.len() / 2];
    let m = e.model_from_scan.to_homogeneous();
    let rows: Vec<String> = (0..4)
        .map(|r| {
            format!(
                "[{}]",
                (0..4)
                    .map(|c| format!("{:e}", m[(r, c)]))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    let s = e.stage_ms;
    Ok(format!(
        "{{\n  \"model_from_scan\": [{}],\n  \"fitness\": {},\n  \"inlier_rmse\": {:e},\n  \"status\": \"{:?}\",\n  \"stage_ms\": {{\"downsample\": {:.3}, \"normals\": {:.3}, \"fpfh\": {:.3}, \"ransac\": {:.3}, \"icp_coarse\": {:.3}, \"icp_fine\": {:.3}, \"axis_sweep\": {:.3}, \"total\": {:.3}}}\n}}",
        rows.join(", "), e.fitness, e.inlier_rmse, e.status,
        s.downsample_ms, s.normals_ms, s.fpfh_ms, s.ransac_ms, s.icp_coarse_ms, s.icp_fine_ms, s.axis_sweep_ms, s.total_ms
    ))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(message) => {
            eprintln!("register: {message}");
            ExitCode::from(2)
        }
    }
}
