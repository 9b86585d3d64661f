//! Writes the reference registration cases (partial scans of the screwdriver, sigma 1.5 mm,
//! from 0.5 m, random poses) as PLY with their true poses, for comparing against other tools:
//! `cargo run --release -p perception-icp --example reference_cases -- DIR [COUNT]`.
//! DIR gets model.ply, scan_K.ply and cases.json ([{"scan", "viewpoint", "world_from_object"
//! as [x, y, z, qx, qy, qz, qw]}]). See benches/open3d_compare.py.
#![allow(clippy::expect_used, clippy::unwrap_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use perception_icp::{write_ply, PlyFormat};
use rand::SeedableRng;
use rand_chacha::ChaCha12Rng;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first() else {
        eprintln!("usage: reference_cases DIR [COUNT]");
        std::process::exit(2);
    };
    let count: usize = args.get(1).and_then(|c| c.parse().ok()).unwrap_or(20);
    std::fs::create_dir_all(dir).unwrap();
    write_ply(
        &format!("{dir}/model.ply"),
        &common::model(),
        PlyFormat::BinaryLittleEndian,
    )
    .unwrap();
    let mut rng = ChaCha12Rng::seed_from_u64(77);
    let mut entries = Vec::new();
    for k in 0..count {
        let truth = common::random_pose(&mut rng);
        let camera = common::camera_for(&truth, &mut rng);
        let scan = common::scan(&truth, camera, 0.0015, 500 + k as u64);
        let name = format!("scan_{k}.ply");
        write_ply(
            &format!("{dir}/{name}"),
            &scan,
            PlyFormat::BinaryLittleEndian,
        )
        .unwrap();
        let (t, q) = (truth.translation.vector, truth.rotation.coords);
        entries.push(format!(
            "{{\"scan\": \"{name}\", \"viewpoint\": [{}, {}, {}], \"world_from_object\": [{}, {}, {}, {}, {}, {}, {}]}}",
            camera.x, camera.y, camera.z, t.x, t.y, t.z, q.x, q.y, q.z, q.w
        ));
    }
    std::fs::write(
        format!("{dir}/cases.json"),
        format!("[\n{}\n]\n", entries.join(",\n")),
    )
    .unwrap();
    println!("wrote {count} cases to {dir}");
}
