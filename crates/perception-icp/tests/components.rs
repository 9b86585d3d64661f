#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use perception_icp::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;

#[test]
fn pinhole_round_trip_and_the_papers_form_agree() {
    let k = Intrinsics::from_vertical_fov(512, 512, 90f64.to_radians()).unwrap();
    assert!((k.fx - 256.0).abs() < 1e-9 && (k.cx - 255.5).abs() < 1e-12);
    for (u, v, z) in [
        (0.0, 0.0, 0.5),
        (511.0, 100.0, 1.0),
        (255.5, 255.5, 2.0),
        (37.2, 400.9, 0.7),
    ] {
        let p = k.back_project(u, v, z);
        let (pu, pv) = k.project(&p);
        assert!((pu - u).abs() < 1e-9 && (pv - v).abs() < 1e-9);
        // Eq. 2-3: OpenGL axes (y up, z back: Z = -depth), normalised focal lengths 2 f / size.
        let paper = PaperIntrinsics::from_pinhole(&k, 512, 512).back_project(u, v, -z);
        assert!(
            (paper - Point3::new(p.x, -p.y, -p.z)).norm() < 1e-12,
            "{paper} vs {p}"
        );
    }
}

#[test]
fn depth_image_of_a_plane_back_projects_onto_it_with_the_mask() {
    let (w, h) = (64, 48);
    let k = Intrinsics::from_vertical_fov(w, h, 60f64.to_radians()).unwrap();
    let mut depth = DepthImage {
        width: w,
        height: h,
        depth: vec![0.8; w * h],
    };
    let mut seg = SegmentationImage {
        width: w,
        height: h,
        ids: vec![1; w * h],
    };
    for v in 10..20 {
        for u in 30..40 {
            seg.ids[v * w + u] = 2;
        }
    }
    depth.depth[0] = f64::NAN;
    depth.depth[1] = 0.0;
    depth.depth[2] = 5.0;
    let pose = Isometry3::from_parts(
        Translation3::new(0.1, 0.2, 1.5),
        UnitQuaternion::from_euler_angles(0.3, 0.1, -0.2),
    );
    let all = depth_to_cloud(&depth, Some(&seg), &k, &pose, &DepthMask::default()).unwrap();
    assert_eq!(all.len(), w * h - 3, "NaN, 0 and beyond 1.1 m are dropped");
    for p in &all.points {
        assert!(((pose.inverse() * p).z - 0.8).abs() < 1e-12);
    }
    assert_eq!(all.sensor_origin, Some(pose * Point3::origin()));
    let only = depth_to_cloud(
        &depth,
        Some(&seg),
        &k,
        &pose,
        &DepthMask {
            id: Some(2),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(only.len(), 100);
}

#[test]
fn voxel_centroids_and_plane_normals() {
    let mut rng = ChaCha12Rng::seed_from_u64(1);
    let pts: Vec<Point3<f64>> = (0..5000)
        .map(|_| Point3::new(rng.gen_range(0.0..0.1), rng.gen_range(0.0..0.1), 0.0))
        .collect();
    let mut cloud = PointCloud::new(pts).unwrap();
    cloud.sensor_origin = Some(Point3::new(0.05, 0.05, -1.0));
    let down = voxel_downsample(&cloud, 0.01).unwrap();
    assert!(down.len() <= 121 && down.len() >= 100, "{}", down.len());
    for p in &down.points {
        assert!(p.z.abs() < 1e-15);
    }
    let mut down = down;
    estimate_normals(
        &mut down,
        &NormalConfig {
            radius: 0.025,
            max_neighbours: 30,
        },
        NormalOrientation::TowardsSensor,
    )
    .unwrap();
    for n in down.normals.as_ref().unwrap() {
        assert!((n - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-9, "{n}");
    }
}

#[test]
fn model_normals_point_outward() {
    // PCA over 10 mm is meaningless on the 5 mm shaft and nub, so check the handle's wall,
    // where the sign convention matters.
    let model = common::model();
    let mut cloud = PointCloud::new(model.points.clone()).unwrap();
    let c = cloud.centroid().unwrap();
    estimate_normals(
        &mut cloud,
        &NormalConfig::default(),
        NormalOrientation::AwayFrom(c),
    )
    .unwrap();
    let normals = cloud.normals.unwrap();
    let wall: Vec<usize> = (0..model.len())
        .filter(|&i| {
            let p = model.points[i];
            (p.z - 0.15).abs() < 0.04 && ((p.x * p.x + p.y * p.y).sqrt() - 0.02).abs() < 1e-9
        })
        .collect();
    let agree = wall
        .iter()
        .filter(|&&i| normals[i].dot(&model.normals.as_ref().unwrap()[i]) > 0.95)
        .count();
    assert!(
        agree as f64 > 0.98 * wall.len() as f64,
        "{agree} of {}",
        wall.len()
    );
}

#[test]
fn fpfh_is_invariant_to_rigid_motion() {
    let model = voxel_downsample(&common::model(), 0.005).unwrap();
    let pose = Isometry3::from_parts(
        Translation3::new(0.3, -0.2, 1.0),
        UnitQuaternion::from_euler_angles(1.0, -0.5, 2.0),
    );
    let moved = model.transformed(&pose);
    let a = compute_fpfh(&model, &FpfhConfig::default()).unwrap();
    let b = compute_fpfh(&moved, &FpfhConfig::default()).unwrap();
    for (fa, fb) in a.iter().zip(&b) {
        for k in 0..33 {
            assert!((fa[k] - fb[k]).abs() < 1e-2, "{k}: {} vs {}", fa[k], fb[k]);
        }
        let sum: f32 = fa[..11].iter().sum();
        assert!(
            sum == 0.0 || (sum - 200.0).abs() < 1e-2,
            "bins 0-10 sum {sum}"
        );
    }
}

#[test]
fn kabsch_and_icp_recover_a_known_transform() {
    let model = voxel_downsample(&common::model(), 0.005).unwrap();
    let truth = Isometry3::from_parts(
        Translation3::new(0.004, -0.003, 0.002),
        UnitQuaternion::from_euler_angles(0.05, -0.04, 0.08),
    );
    let source: Vec<Point3<f64>> = model.points.iter().map(|p| truth.inverse() * p).collect();
    let k = kabsch(source.iter().zip(&model.points)).unwrap();
    assert!((k.to_homogeneous() - truth.to_homogeneous()).abs().max() < 1e-12);
    let grid = NearestGrid::new(&model.points, 0.002, 0.015).unwrap();
    let target = IcpTarget {
        points: &model.points,
        normals: model.normals.as_deref(),
        tree: &grid,
    };
    for metric in [IcpMetric::PointToPoint, IcpMetric::PointToPlane] {
        let r = icp(
            &source,
            &target,
            &Isometry3::identity(),
            metric,
            &IcpConfig {
                max_correspondence_distance: 0.02,
                ..IcpConfig::fine()
            },
        )
        .unwrap();
        assert!(r.converged && r.fitness > 0.99, "{metric:?}: {r:?}");
        let err = r.transform.inverse() * truth;
        assert!(
            err.rotation.angle() < 1e-6 && err.translation.vector.norm() < 1e-6,
            "{metric:?}: {err}"
        );
    }
}

#[test]
fn ransac_recovers_a_large_transform_and_is_reproducible() {
    let mut model = voxel_downsample(&common::model(), 0.005).unwrap();
    let truth = Isometry3::from_parts(
        Translation3::new(0.2, -0.1, 1.2),
        UnitQuaternion::from_euler_angles(2.0, -1.0, 0.5),
    );
    let mut scan = model.transformed(&truth.inverse());
    let mf = compute_fpfh(&model, &FpfhConfig::default()).unwrap();
    let sf = compute_fpfh(&scan, &FpfhConfig::default()).unwrap();
    let grid = NearestGrid::new(&model.points, 0.002, 0.015).unwrap();
    let normals = model.normals.take();
    let target = IcpTarget {
        points: &model.points,
        normals: normals.as_deref(),
        tree: &grid,
    };
    let matches = match_features(&sf, &mf, false);
    let a = ransac(&scan.points, &target, &matches, &RansacConfig::default()).unwrap();
    let b = ransac(&scan.points, &target, &matches, &RansacConfig::default()).unwrap();
    assert_eq!(a, b, "same seed, same result");
    assert_eq!(a.status, RansacStatus::Success);
    assert!(a.fitness > 0.9, "{a:?}");
    // Up to the half-turn symmetry of the nub.
    let err = a.transform * truth.inverse();
    let flip = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI);
    assert!(
        err.rotation.angle().min((flip * err.rotation).angle()) < 0.1,
        "{}",
        err.rotation.angle()
    );
    scan.points.truncate(2);
    assert!(ransac(
        &scan.points,
        &target,
        &matches[..2],
        &RansacConfig::default()
    )
    .is_err());
}

#[test]
fn ransac_with_nothing_to_find_says_so() {
    let model = voxel_downsample(&common::model(), 0.005).unwrap();
    let grid = NearestGrid::new(&model.points, 0.002, 0.015).unwrap();
    let target = IcpTarget {
        points: &model.points,
        normals: None,
        tree: &grid,
    };
    // Random points far away, random matches: no hypothesis explains them.
    let mut rng = ChaCha12Rng::seed_from_u64(3);
    let source: Vec<Point3<f64>> = (0..200)
        .map(|_| {
            Point3::new(
                rng.gen_range(5.0..6.0),
                rng.gen_range(5.0..6.0),
                rng.gen_range(5.0..6.0),
            )
        })
        .collect();
    let matches: Vec<(usize, usize)> = (0..200)
        .map(|i| (i, rng.gen_range(0..model.len())))
        .collect();
    let r = ransac(
        &source,
        &target,
        &matches,
        &RansacConfig {
            max_iterations: 5000,
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(r.status, RansacStatus::TooFewInliers, "{r:?}");
}

#[test]
fn nearest_grid_agrees_with_the_kd_tree() {
    let model = voxel_downsample(&common::model(), 0.005).unwrap();
    let grid = NearestGrid::new(&model.points, 0.002, 0.015).unwrap();
    let tree = KdTree::new(&model.points).unwrap();
    let mut rng = ChaCha12Rng::seed_from_u64(4);
    for _ in 0..20_000 {
        let q = Point3::new(
            rng.gen_range(-0.1..0.1),
            rng.gen_range(-0.1..0.1),
            rng.gen_range(-0.05..0.3),
        );
        let (a, da) = NearestPoint::nearest(&grid, &q);
        let (b, db) = tree.nearest(&q);
        assert!((da - db).abs() < 1e-15, "{q}: {a} {da} vs {b} {db}");
    }
}

#[test]
fn pose_blend_is_eq_8_and_9() {
    let a = Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.0), UnitQuaternion::identity());
    let b = Isometry3::from_parts(
        Translation3::new(1.0, 0.0, 1.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 1.0),
    );
    assert!(
        (blend_poses(&a, &b, 0.0).to_homogeneous() - a.to_homogeneous())
            .abs()
            .max()
            < 1e-12
    );
    assert!(
        (blend_poses(&a, &b, 1.0).to_homogeneous() - b.to_homogeneous())
            .abs()
            .max()
            < 1e-12
    );
    let mid = blend_poses(&a, &b, 0.25);
    assert!(
        (mid.rotation.angle() - 0.25).abs() < 1e-12 && (mid.translation.x - 0.25).abs() < 1e-12
    );
}

#[test]
fn ply_round_trips_in_both_encodings_and_mesh_sampling() {
    let dir = std::env::temp_dir().join(format!("perception-ply-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cloud = common::model();
    for (name, format) in [
        ("a.ply", PlyFormat::Ascii),
        ("b.ply", PlyFormat::BinaryLittleEndian),
    ] {
        let path = dir.join(name);
        write_ply(path.to_str().unwrap(), &cloud, format).unwrap();
        let back = read_ply(path.to_str().unwrap()).unwrap();
        assert_eq!(back.len(), cloud.len());
        for (p, q) in back.points.iter().zip(&cloud.points) {
            assert!((p - q).norm() < 1e-12);
        }
        assert!(back.normals.is_some());
    }
    // A float32 binary file with an extra property, written by hand.
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nend_header\n".to_vec();
    for v in [[1.0f32, 2.0, 3.0], [4.0, 5.0, 6.0]] {
        v.iter()
            .for_each(|x| bytes.extend_from_slice(&x.to_le_bytes()));
        bytes.push(7);
    }
    let path = dir.join("c.ply");
    std::fs::write(&path, bytes).unwrap();
    let c = read_ply(path.to_str().unwrap()).unwrap();
    assert_eq!(
        c.points,
        vec![Point3::new(1.0, 2.0, 3.0), Point3::new(4.0, 5.0, 6.0)]
    );
    // A unit square of two triangles: samples on it, normal +z.
    let v = [
        Point3::origin(),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(1.0, 1.0, 0.0),
        Point3::new(0.0, 1.0, 0.0),
    ];
    let s = sample_mesh_surface(&v, &[[0, 1, 2], [0, 2, 3]], 1000, 5).unwrap();
    assert_eq!(
        s,
        sample_mesh_surface(&v, &[[0, 1, 2], [0, 2, 3]], 1000, 5).unwrap()
    );
    let left = s.points.iter().filter(|p| p.x < 0.5).count();
    assert!(
        (400..600).contains(&left)
            && s.points
                .iter()
                .all(|p| p.z == 0.0 && (0.0..=1.0).contains(&p.x))
    );
    assert!(s
        .normals
        .unwrap()
        .iter()
        .all(|n| (n - Vector3::z()).norm() < 1e-12));
}

#[test]
fn nearest_grid_answers_exactly_as_brute_force() {
    let model = voxel_downsample(&common::model(), 0.005).unwrap();
    let grid = NearestGrid::new(&model.points, 0.002, 0.015).unwrap();
    let mut rng = ChaCha12Rng::seed_from_u64(11);
    let (mut lo, mut hi) = (model.points[0], model.points[0]);
    for p in &model.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    for _ in 0..20_000 {
        // Queries over the box grown by 25 mm: inside the grid, in its margin and beyond.
        let q = Point3::new(
            rng.gen_range(lo.x - 0.025..hi.x + 0.025),
            rng.gen_range(lo.y - 0.025..hi.y + 0.025),
            rng.gen_range(lo.z - 0.025..hi.z + 0.025),
        );
        let truth = model
            .points
            .iter()
            .map(|p| (p - q).norm_squared())
            .fold(f64::INFINITY, f64::min);
        let (i, d2) = grid.nearest(&q);
        assert_eq!(d2, truth, "nearest to {q}");
        assert_eq!((model.points[i] - q).norm_squared(), d2);
        for gate in [0.0025, 0.004, 0.010, 0.015, 0.03] {
            let within = grid.nearest_within(&q, gate).map(|(_, d2)| d2);
            let expected = (truth <= gate * gate).then_some(truth);
            assert_eq!(within, expected, "nearest to {q} within {gate}");
        }
    }
}
