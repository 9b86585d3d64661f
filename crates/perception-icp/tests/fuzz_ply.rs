//! Property-based fuzzing of the PLY reader, with a fixed number of cases: arbitrary bytes
//! and mutated files never panic; a cloud written then read is the same cloud, in both
//! encodings; a file cut at any byte is an error, never other points. Cases proptest finds
//! are kept in `proptest-regressions/fuzz_ply.txt` and replayed first.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use nalgebra::{Point3, Vector3};
use perception_icp::{ply_bytes, read_ply_bytes, PlyFormat, PointCloud};
use proptest::prelude::*;

/// A finite coordinate (m), wide and narrow values alike.
fn coordinate() -> impl Strategy<Value = f64> {
    prop_oneof![-10.0..10.0f64, -1e-6..1e-6f64, Just(0.0), -1e12..1e12f64]
}

/// A cloud of 1-12 points, with unit normals or without.
fn cloud() -> impl Strategy<Value = PointCloud> {
    let point = (coordinate(), coordinate(), coordinate());
    (proptest::collection::vec(point, 1..12), any::<bool>()).prop_map(|(points, normals)| {
        let points: Vec<Point3<f64>> = points
            .into_iter()
            .map(|(x, y, z)| Point3::new(x, y, z))
            .collect();
        if normals {
            let normals = points
                .iter()
                .map(|p| (p.coords + Vector3::new(0.1, 0.2, 0.3)).normalize())
                .collect();
            PointCloud::with_normals(points, normals).unwrap()
        } else {
            PointCloud::new(points).unwrap()
        }
    })
}

fn format() -> impl Strategy<Value = PlyFormat> {
    prop_oneof![Just(PlyFormat::Ascii), Just(PlyFormat::BinaryLittleEndian)]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let _ = read_ply_bytes("fuzz", &bytes);
        let mut headed = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n".to_vec();
        headed.extend_from_slice(&bytes);
        let _ = read_ply_bytes("fuzz", &headed);
    }

    #[test]
    fn a_written_cloud_reads_back_the_same(cloud in cloud(), format in format()) {
        let back = read_ply_bytes("round trip", &ply_bytes(&cloud, format)).unwrap();
        prop_assert_eq!(back, cloud);
    }

    #[test]
    fn a_file_cut_at_any_byte_is_an_error(cloud in cloud(), format in format()) {
        let bytes = ply_bytes(&cloud, format);
        for cut in 0..bytes.len() {
            if let Ok(other) = read_ply_bytes("cut", &bytes[..cut]) {
                prop_assert_eq!(&other, &cloud, "cut at {} of {}", cut, bytes.len());
            }
        }
    }

    #[test]
    fn a_mutated_file_never_panics(
        cloud in cloud(),
        format in format(),
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), 0..3u8), 1..6),
    ) {
        let mut bytes = ply_bytes(&cloud, format);
        for (at, byte, kind) in edits {
            let at = at % (bytes.len() + 1);
            match kind {
                0 if at < bytes.len() => bytes[at] = byte,
                1 => bytes.insert(at, byte),
                _ if at < bytes.len() => { bytes.remove(at); }
                _ => {}
            }
        }
        let _ = read_ply_bytes("mutated", &bytes);
    }
}
