//! PLY point clouds: read ASCII and binary little-endian (x, y, z and optional nx, ny, nz as
//! float or double vertex properties; other properties are skipped), write either.

use std::io::Write;

use nalgebra::{Point3, Vector3};

use crate::error::{PerceptionError, Result};
use crate::point_cloud::PointCloud;

/// The encoding to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyFormat {
    /// Text.
    Ascii,
    /// binary_little_endian 1.0, doubles.
    BinaryLittleEndian,
}

fn bad(path: &str, message: impl Into<String>) -> PerceptionError {
    PerceptionError::Io {
        path: path.to_string(),
        message: message.into(),
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Scalar {
    F32,
    F64,
    Other(usize),
}

fn scalar(name: &str) -> Option<Scalar> {
    Some(match name {
        "float" | "float32" => Scalar::F32,
        "double" | "float64" => Scalar::F64,
        "char" | "uchar" | "int8" | "uint8" => Scalar::Other(1),
        "short" | "ushort" | "int16" | "uint16" => Scalar::Other(2),
        "int" | "uint" | "int32" | "uint32" => Scalar::Other(4),
        _ => return None,
    })
}

/// Reads a PLY file's vertices into a cloud (normals if nx, ny, nz are all present).
pub fn read_ply(path: &str) -> Result<PointCloud> {
    let bytes = std::fs::read(path).map_err(|e| bad(path, e.to_string()))?;
    parse_ply(&bytes).map_err(|m| bad(path, m))
}

fn parse_ply(bytes: &[u8]) -> std::result::Result<PointCloud, String> {
    let end = bytes
        .windows(10)
        .position(|w| w == b"end_header")
        .ok_or("no end_header")?;
    let header = std::str::from_utf8(&bytes[..end]).map_err(|_| "header is not UTF-8")?;
    let mut body = end + 10;
    while body < bytes.len() && (bytes[body] == b'\r' || bytes[body] == b'\n') {
        body += 1;
        if bytes[body - 1] == b'\n' {
            break;
        }
    }
    let mut lines = header.lines();
    if lines.next().map(str::trim) != Some("ply") {
        return Err("not a PLY file (first line is not 'ply')".into());
    }
    let (mut format, mut vertices, mut props, mut in_vertex) = (None, None, Vec::new(), false);
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["format", f, _] => format = Some(f.to_string()),
            ["element", "vertex", n] => {
                vertices = Some(
                    n.parse::<usize>()
                        .map_err(|_| format!("bad vertex count {n}"))?,
                );
                in_vertex = true;
            }
            ["element", ..] => in_vertex = false,
            ["property", "list", ..] if in_vertex => {
                return Err("list properties on vertices are not supported".into())
            }
            ["property", ty, name] if in_vertex => props.push((
                scalar(ty).ok_or(format!("unknown property type {ty}"))?,
                name.to_string(),
            )),
            _ => {}
        }
    }
    let n = vertices.ok_or("no vertex element")?;
    let find = |name: &str| props.iter().position(|(_, p)| p == name);
    let (x, y, z) = (
        find("x").ok_or("no x property")?,
        find("y").ok_or("no y property")?,
        find("z").ok_or("no z property")?,
    );
    let normal_idx = match (find("nx"), find("ny"), find("nz")) {
        (Some(a), Some(b), Some(c)) => Some((a, b, c)),
        _ => None,
    };
    let mut rows: Vec<Vec<f64>> = Vec::with_capacity(n);
    match format.as_deref() {
        Some("ascii") => {
            let text = std::str::from_utf8(&bytes[body..]).map_err(|_| "body is not text")?;
            let mut values = text.split_whitespace();
            for v in 0..n {
                let mut row = Vec::with_capacity(props.len());
                for _ in &props {
                    let word = values
                        .next()
                        .ok_or(format!("vertex {v}: file ends early"))?;
                    row.push(
                        word.parse::<f64>()
                            .map_err(|_| format!("vertex {v}: bad number {word}"))?,
                    );
                }
                rows.push(row);
            }
        }
        Some("binary_little_endian") => {
            let mut at = body;
            for v in 0..n {
                let mut row = Vec::with_capacity(props.len());
                for (ty, _) in &props {
                    let size = match ty {
                        Scalar::F32 => 4,
                        Scalar::F64 => 8,
                        Scalar::Other(s) => *s,
                    };
                    let chunk = bytes
                        .get(at..at + size)
                        .ok_or(format!("vertex {v}: file ends early"))?;
                    row.push(match ty {
                        Scalar::F32 => {
                            f32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]) as f64
                        }
                        Scalar::F64 => {
                            f64::from_le_bytes(chunk.try_into().map_err(|_| "bad double")?)
                        }
                        Scalar::Other(_) => 0.0,
                    });
                    at += size;
                }
                rows.push(row);
            }
        }
        other => {
            return Err(format!(
                "unsupported format {other:?} (ascii or binary_little_endian)"
            ))
        }
    }
    let points: Vec<Point3<f64>> = rows.iter().map(|r| Point3::new(r[x], r[y], r[z])).collect();
    let cloud = match normal_idx {
        Some((a, b, c)) => PointCloud::with_normals(
            points,
            rows.iter()
                .map(|r| Vector3::new(r[a], r[b], r[c]))
                .collect(),
        ),
        None => PointCloud::new(points),
    };
    cloud.map_err(|e| e.to_string())
}

/// Writes a cloud (and its normals) as PLY.
pub fn write_ply(path: &str, cloud: &PointCloud, format: PlyFormat) -> Result<()> {
    let mut out = Vec::new();
    let name = match format {
        PlyFormat::Ascii => "ascii",
        PlyFormat::BinaryLittleEndian => "binary_little_endian",
    };
    let mut header = format!("ply\nformat {name} 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\n", cloud.len());
    if cloud.normals.is_some() {
        header.push_str("property double nx\nproperty double ny\nproperty double nz\n");
    }
    header.push_str("end_header\n");
    out.extend_from_slice(header.as_bytes());
    for (i, p) in cloud.points.iter().enumerate() {
        let mut row = vec![p.x, p.y, p.z];
        if let Some(ns) = &cloud.normals {
            row.extend_from_slice(ns[i].as_slice());
        }
        match format {
            PlyFormat::Ascii => {
                let text: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
                out.extend_from_slice(text.join(" ").as_bytes());
                out.push(b'\n');
            }
            PlyFormat::BinaryLittleEndian => row
                .iter()
                .for_each(|v| out.extend_from_slice(&v.to_le_bytes())),
        }
    }
    let mut file = std::fs::File::create(path).map_err(|e| bad(path, e.to_string()))?;
    file.write_all(&out).map_err(|e| bad(path, e.to_string()))
}
