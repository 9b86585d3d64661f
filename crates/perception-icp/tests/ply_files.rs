//! PLY files as other tools write them: elements in any order, every scalar type, both byte
//! orders, and headers or counts that lie.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use nalgebra::Point3;
use perception_icp::read_ply;

fn write(name: &str, bytes: &[u8]) -> String {
    let dir = std::env::temp_dir().join(format!("perception-plyfiles-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path.to_str().unwrap().to_string()
}

const POINTS: [[f64; 3]; 2] = [[1.0, 2.0, 3.0], [-4.0, 5.0, 6.0]];

fn expected() -> Vec<Point3<f64>> {
    POINTS
        .iter()
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect()
}

#[test]
fn an_element_before_the_vertices_is_skipped_in_every_encoding() {
    // A one-double `meta` element, then a face list element, then the vertices.
    let header = |format: &str| {
        format!("ply\nformat {format} 1.0\ncomment written by a tool that mentions end_header here\nelement meta 1\nproperty double scale\nelement face 2\nproperty list uchar int vertex_indices\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n")
    };
    let mut ascii = header("ascii");
    ascii.push_str("0.5\n3 0 1 1\n4 0 1 1 0\n");
    for p in POINTS {
        ascii.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    let cloud = read_ply(&write("meta_ascii.ply", ascii.as_bytes())).unwrap();
    assert_eq!(cloud.points, expected());
    for (format, big) in [("binary_little_endian", false), ("binary_big_endian", true)] {
        let mut bytes = header(format).into_bytes();
        let f64b = |v: f64| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        let i32b = |v: i32| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        let f32b = |v: f32| {
            if big {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            }
        };
        bytes.extend_from_slice(&f64b(0.5));
        for face in [&[0, 1, 1][..], &[0, 1, 1, 0]] {
            bytes.push(face.len() as u8);
            face.iter().for_each(|&i| bytes.extend_from_slice(&i32b(i)));
        }
        for p in POINTS {
            p.iter()
                .for_each(|&v| bytes.extend_from_slice(&f32b(v as f32)));
        }
        let cloud = read_ply(&write(&format!("meta_{format}.ply"), &bytes)).unwrap();
        assert_eq!(cloud.points, expected(), "{format}");
    }
}

#[test]
fn every_scalar_type_is_read_as_its_value() {
    for ty in [
        "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8",
        "int16", "uint16", "int32", "uint32", "float32", "float64",
    ] {
        let unsigned = ty.starts_with('u');
        let v: [f64; 3] = if unsigned {
            [1.0, 2.0, 3.0]
        } else {
            [-1.0, 2.0, 3.0]
        };
        let mut bytes = format!("ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty {ty} x\nproperty {ty} y\nproperty {ty} z\nend_header\n").into_bytes();
        for x in v {
            let encoded: Vec<u8> = match ty {
                "char" | "int8" => (x as i8).to_le_bytes().to_vec(),
                "uchar" | "uint8" => (x as u8).to_le_bytes().to_vec(),
                "short" | "int16" => (x as i16).to_le_bytes().to_vec(),
                "ushort" | "uint16" => (x as u16).to_le_bytes().to_vec(),
                "int" | "int32" => (x as i32).to_le_bytes().to_vec(),
                "uint" | "uint32" => (x as u32).to_le_bytes().to_vec(),
                "float" | "float32" => (x as f32).to_le_bytes().to_vec(),
                _ => x.to_le_bytes().to_vec(),
            };
            bytes.extend_from_slice(&encoded);
        }
        let cloud = read_ply(&write(&format!("type_{ty}.ply"), &bytes)).unwrap();
        assert_eq!(cloud.points, vec![Point3::new(v[0], v[1], v[2])], "{ty}");
    }
}

#[test]
fn counts_past_the_file_are_refused_before_allocating() {
    for count in ["1000000000000000", "1000000000000000000"] {
        for format in ["binary_little_endian", "ascii"] {
            let text = format!("ply\nformat {format} 1.0\nelement vertex {count}\nproperty double x\nproperty double y\nproperty double z\nend_header\n0 0 0\n");
            let path = write(
                &format!("huge_{format}_{}.ply", count.len()),
                text.as_bytes(),
            );
            let err = read_ply(&path).unwrap_err().to_string();
            assert!(
                err.contains(&path) && err.contains("declares"),
                "{count} {format}: {err}"
            );
        }
    }
    // A skipped element that lies is refused the same way.
    let text = "ply\nformat binary_little_endian 1.0\nelement meta 99999999999\nproperty double s\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    let err = read_ply(&write("huge_meta.ply", text.as_bytes()))
        .unwrap_err()
        .to_string();
    assert!(err.contains("element meta declares"), "{err}");
}

#[test]
fn lying_or_empty_files_are_errors_naming_the_file() {
    for (name, text) in [
        ("comment_end.ply", "ply\nformat ascii 1.0\nelement vertex 1\ncomment end_header\nproperty float x\nproperty float y\nproperty float z\n1 2 3\n"),
        ("list_x.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty list uchar float x\nproperty float y\nproperty float z\nend_header\n1 1 2 3\n"),
        ("no_format.ply", "ply\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n"),
        ("empty.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n"),
        ("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n"),
    ] {
        let path = write(name, text.as_bytes());
        let err = read_ply(&path).unwrap_err().to_string();
        assert!(err.contains(&path), "{name}: {err}");
    }
}

/// An ASCII row is one line holding exactly its element's values: one more on the first row
/// (which would shift every later row by one value) or one fewer is an error naming the line.
#[test]
fn an_ascii_row_with_more_or_fewer_values_than_declared_names_its_line() {
    let header = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    let extra = format!("{header}1 2 3 9\n4 5 6\n7 8 9\n");
    let err = read_ply(&write("extra.ply", extra.as_bytes()))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("extra.ply") && err.contains("line 8") && err.contains("1 more values"),
        "{err}"
    );
    let fewer = format!("{header}10 20 30\n40 50\n70 80 90\n");
    let err = read_ply(&write("fewer.ply", fewer.as_bytes()))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("line 9") && err.contains("fewer values"),
        "{err}"
    );
    // Blank lines between rows and CRLF line ends are still rows of their own.
    let spaced = format!("{header}1 2 3\r\n\n4 5 6\n7 8 9\n").replace('\n', "\r\n");
    let cloud = read_ply(&write("spaced.ply", spaced.as_bytes())).unwrap();
    assert_eq!(cloud.points.len(), 3);
}
