#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use nalgebra::{Isometry3, Point3, Vector3};
use perception_icp::*;

#[test]
fn bad_clouds_are_errors_naming_the_problem() {
    assert!(matches!(
        PointCloud::new(vec![Point3::new(0.0, f64::NAN, 0.0)]),
        Err(PerceptionError::NonFinite {
            what: "point",
            index: 0
        })
    ));
    assert!(matches!(
        PointCloud::new(vec![Point3::origin(), Point3::new(f64::INFINITY, 0.0, 0.0)]),
        Err(PerceptionError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        PointCloud::with_normals(vec![Point3::origin()], vec![]),
        Err(PerceptionError::SizeMismatch(_))
    ));
    let empty = PointCloud::default();
    assert!(matches!(
        voxel_downsample(&empty, 0.005),
        Err(PerceptionError::EmptyCloud(_))
    ));
    let one = PointCloud::new(vec![Point3::origin()]).unwrap();
    for voxel in [0.0, -1.0, f64::NAN] {
        let err = voxel_downsample(&one, voxel).unwrap_err();
        assert!(err.to_string().contains("voxel size"), "{err}");
    }
    let mut two = PointCloud::new(vec![Point3::origin(), Point3::new(0.001, 0.0, 0.0)]).unwrap();
    assert!(matches!(
        estimate_normals(
            &mut two,
            &NormalConfig::default(),
            NormalOrientation::TowardsSensor
        ),
        Err(PerceptionError::TooFewPoints { .. })
    ));
    let mut same = PointCloud::new(vec![Point3::new(0.1, 0.2, 0.3); 10]).unwrap();
    let err = estimate_normals(
        &mut same,
        &NormalConfig::default(),
        NormalOrientation::TowardsSensor,
    )
    .unwrap_err();
    assert!(err.to_string().contains("coincide"), "{err}");
    let mut line = PointCloud::new(
        (0..10)
            .map(|i| Point3::new(i as f64 * 0.001, 0.0, 0.0))
            .collect(),
    )
    .unwrap();
    let err = estimate_normals(
        &mut line,
        &NormalConfig::default(),
        NormalOrientation::TowardsSensor,
    )
    .unwrap_err();
    assert!(err.to_string().contains("collinear"), "{err}");
    let mut ok = PointCloud::new(vec![
        Point3::origin(),
        Point3::new(0.01, 0.0, 0.0),
        Point3::new(0.0, 0.01, 0.0),
    ])
    .unwrap();
    assert!(estimate_normals(
        &mut ok,
        &NormalConfig {
            radius: 0.0,
            max_neighbours: 30
        },
        NormalOrientation::TowardsSensor
    )
    .is_err());
    assert!(compute_fpfh(&ok, &FpfhConfig::default())
        .unwrap_err()
        .to_string()
        .contains("normals"));
    let ok_with = {
        let mut c = ok.clone();
        estimate_normals(
            &mut c,
            &NormalConfig::default(),
            NormalOrientation::TowardsSensor,
        )
        .unwrap();
        c
    };
    assert!(compute_fpfh(
        &ok_with,
        &FpfhConfig {
            radius: -0.1,
            max_neighbours: 100
        }
    )
    .is_err());
}

#[test]
fn bad_images_are_errors() {
    let k = Intrinsics::from_vertical_fov(4, 4, 1.0).unwrap();
    assert!(Intrinsics::from_vertical_fov(0, 4, 1.0).is_err());
    assert!(Intrinsics::from_vertical_fov(4, 4, 4.0).is_err());
    assert!(Intrinsics::new(-1.0, 1.0, 0.0, 0.0).is_err());
    let id = Isometry3::identity();
    let mask = DepthMask::default();
    let zero = DepthImage {
        width: 0,
        height: 0,
        depth: vec![],
    };
    assert!(depth_to_cloud(&zero, None, &k, &id, &mask)
        .unwrap_err()
        .to_string()
        .contains("zero size"));
    let short = DepthImage {
        width: 4,
        height: 4,
        depth: vec![0.5; 15],
    };
    assert!(matches!(
        depth_to_cloud(&short, None, &k, &id, &mask),
        Err(PerceptionError::SizeMismatch(_))
    ));
    let depth = DepthImage {
        width: 4,
        height: 4,
        depth: vec![0.5; 16],
    };
    let seg = SegmentationImage {
        width: 4,
        height: 3,
        ids: vec![0; 12],
    };
    assert!(depth_to_cloud(&depth, Some(&seg), &k, &id, &mask)
        .unwrap_err()
        .to_string()
        .contains("segmentation 4x3"));
    let mut inf = depth.clone();
    inf.depth[5] = f64::INFINITY;
    assert!(matches!(
        depth_to_cloud(&inf, None, &k, &id, &mask),
        Err(PerceptionError::NonFinite {
            what: "depth",
            index: 5
        })
    ));
    assert!(depth_to_cloud(
        &depth,
        None,
        &k,
        &id,
        &DepthMask {
            min_depth: 1.0,
            max_depth: 0.5,
            id: None
        }
    )
    .is_err());
}

#[test]
fn bad_registration_input_is_an_error_and_failure_is_a_status() {
    assert!(
        RegistrationPipeline::new(&PointCloud::default(), RegistrationConfig::default()).is_err()
    );
    assert!(RegistrationPipeline::new(
        &common::model(),
        RegistrationConfig {
            voxel: 0.0,
            ..Default::default()
        }
    )
    .is_err());
    let pipeline =
        RegistrationPipeline::new(&common::model(), RegistrationConfig::default()).unwrap();
    let tiny = PointCloud::new(vec![Point3::origin(), Point3::new(0.001, 0.0, 0.0)]).unwrap();
    assert!(matches!(
        pipeline.estimate(&tiny, None),
        Err(PerceptionError::TooFewPoints { .. })
    ));
    let model = voxel_downsample(&common::model(), 0.005).unwrap();
    let grid = NearestGrid::new(&model.points, 0.002, 0.015).unwrap();
    let target = IcpTarget {
        points: &model.points,
        normals: None,
        tree: &grid,
    };
    assert!(icp(
        &[],
        &target,
        &Isometry3::identity(),
        IcpMetric::PointToPoint,
        &IcpConfig::fine()
    )
    .is_err());
    let err = icp(
        &model.points,
        &target,
        &Isometry3::identity(),
        IcpMetric::PointToPlane,
        &IcpConfig::fine(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("normals"), "{err}");
    let bad = IcpConfig {
        max_correspondence_distance: 0.0,
        ..IcpConfig::fine()
    };
    assert!(icp(
        &model.points,
        &target,
        &Isometry3::identity(),
        IcpMetric::PointToPoint,
        &bad
    )
    .is_err());
    let matches = vec![(0, 0), (1, 1), (2, 2), (3, 3)];
    for config in [
        RansacConfig {
            ransac_n: 2,
            ..Default::default()
        },
        RansacConfig {
            confidence: 1.0,
            ..Default::default()
        },
    ] {
        assert!(ransac(&model.points, &target, &matches, &config).is_err());
    }
    assert!(NearestGrid::new(&[], 0.002, 0.01).is_err());
    assert!(NearestGrid::new(&model.points, 1e-6, 0.01).is_err());
    assert!(sample_mesh_surface(&[Point3::origin()], &[], 10, 0).is_err());
    assert!(sample_mesh_surface(&[Point3::origin()], &[[0, 1, 2]], 10, 0).is_err());
    let flat = [
        Point3::origin(),
        Point3::new(1.0, 0.0, 0.0),
        Point3::new(2.0, 0.0, 0.0),
    ];
    assert!(sample_mesh_surface(&flat, &[[0, 1, 2]], 10, 0).is_err());
    let _ = Vector3::<f64>::zeros();
}

#[test]
fn bad_ply_files_are_errors_naming_the_file() {
    let dir = std::env::temp_dir().join(format!("perception-badply-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text) in [
        ("notply.ply", "hello\n"),
        ("nox.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float y\nproperty float z\nend_header\n1 2\n"),
        ("short.ply", "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n"),
        ("nan.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\nnan 2 3\n"),
        ("big.ply", "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n"),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let err = read_ply(path.to_str().unwrap()).unwrap_err().to_string();
        assert!(err.contains(name), "{err}");
    }
    assert!(read_ply("/nonexistent/x.ply").is_err());
}

#[test]
fn bad_hypothesis_settings_are_errors_naming_the_setting() {
    use perception_icp::{DepthImage, FreeSpaceScore, HypothesisConfig, Intrinsics};
    let cases = [
        (
            HypothesisConfig {
                count: 0,
                ..Default::default()
            },
            "hypotheses.count",
        ),
        (
            HypothesisConfig {
                margin: f64::NAN,
                ..Default::default()
            },
            "hypotheses.margin",
        ),
        (
            HypothesisConfig {
                margin: -0.1,
                ..Default::default()
            },
            "hypotheses.margin",
        ),
        (
            HypothesisConfig {
                fine_voxel: 0.01,
                ..Default::default()
            },
            "hypotheses.fine_voxel",
        ),
        (
            HypothesisConfig {
                fine_truncation: 0.0,
                ..Default::default()
            },
            "hypotheses.fine_truncation",
        ),
    ];
    for (hypotheses, name) in cases {
        let err = RegistrationPipeline::new(
            &common::model(),
            RegistrationConfig {
                hypotheses: Some(hypotheses),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(err.to_string().contains(name), "{name}: {err}");
    }
    let depth = DepthImage {
        width: 2,
        height: 2,
        depth: vec![1.0; 3],
    };
    let k = Intrinsics::new(100.0, 100.0, 1.0, 1.0).unwrap();
    let model = common::model();
    let err =
        FreeSpaceScore::new(&depth, k, &Isometry3::identity(), &model, 0.01, 1.0).unwrap_err();
    assert!(err.to_string().contains("3 pixels for 2x2"), "{err}");
    let depth = DepthImage {
        depth: vec![1.0; 4],
        ..depth
    };
    let bare = PointCloud::new(model.points.clone()).unwrap();
    let err = FreeSpaceScore::new(&depth, k, &Isometry3::identity(), &bare, 0.01, 1.0).unwrap_err();
    assert!(err.to_string().contains("normals"), "{err}");
    let err = FreeSpaceScore::new(&depth, k, &Isometry3::identity(), &model, 0.0, 1.0).unwrap_err();
    assert!(err.to_string().contains("tolerance"), "{err}");
}
