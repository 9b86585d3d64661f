//! PLY point clouds: read any PLY file's vertices (ASCII, binary little- or big-endian; the
//! `vertex` element anywhere among the others, which are skipped; x, y, z and optional nx, ny,
//! nz of any scalar type), write ASCII or binary little-endian doubles.

use std::io::Write;

use nalgebra::{Point3, Vector3};

use crate::error::{PerceptionError, Result};
use crate::point_cloud::PointCloud;

/// The encoding to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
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

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    /// The type named `name` (both the PLY 1.0 names and the sized ones).
    fn named(name: &str) -> Option<Self> {
        Some(match name {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }

    /// Bytes in binary encodings.
    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }

    /// The value of `b` (exactly `size` bytes) in the given byte order.
    fn decode(self, b: &[u8], big_endian: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                f64::from(if big_endian {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                })
            }};
        }
        match self {
            Self::I8 => num!(i8, 1),
            Self::U8 => num!(u8, 1),
            Self::I16 => num!(i16, 2),
            Self::U16 => num!(u16, 2),
            Self::I32 => num!(i32, 4),
            Self::U32 => num!(u32, 4),
            Self::F32 => num!(f32, 4),
            Self::F64 => num!(f64, 8),
        }
    }
}

/// A property: one scalar, or a list (a count, then that many items).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone, PartialEq)]
struct Element {
    name: String,
    rows: usize,
    properties: Vec<(String, Kind)>,
}

impl Element {
    /// The fewest bytes a row takes in a binary encoding (lists count as empty).
    fn min_row_bytes(&self) -> usize {
        self.properties
            .iter()
            .map(|(_, k)| match k {
                Kind::Scalar(s) => s.size(),
                Kind::List { count, .. } => count.size(),
            })
            .sum()
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

#[derive(Debug)]
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Offset of the first byte after the `end_header` line.
    body: usize,
}

/// Reads a PLY file's vertices into a cloud (normals if nx, ny, nz are all present). `Err`
/// naming the file if it cannot be read, is not PLY, declares more data than it holds, or has
/// no finite x, y, z for every vertex.
pub fn read_ply(path: &str) -> Result<PointCloud> {
    let bytes = std::fs::read(path).map_err(|e| bad(path, e.to_string()))?;
    read_ply_bytes(path, &bytes)
}

/// [`read_ply`] of a file's bytes already in memory; `name` (a path, say) is named in every
/// error. An ASCII row is one line, ended by a line end, holding exactly its element's values,
/// so a file cut short is an error, never other values.
pub fn read_ply_bytes(name: &str, bytes: &[u8]) -> Result<PointCloud> {
    parse_ply(bytes).map_err(|m| bad(name, m))
}

fn parse_ply(bytes: &[u8]) -> std::result::Result<PointCloud, String> {
    let header = parse_header(bytes)?;
    let vertex = header
        .elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or("no vertex element")?;
    let columns = vertex_columns(&header.elements[vertex])?;
    let mut body = Body::new(bytes, &header)?;
    for element in &header.elements[..vertex] {
        body.skip(element)?;
    }
    let rows = body.read_rows(&header.elements[vertex], &columns)?;
    if rows.is_empty() {
        return Err("the vertex element has no rows: an empty cloud".into());
    }
    let point = |r: &[f64]| Point3::new(r[0], r[1], r[2]);
    let points = rows.iter().map(|r| point(r)).collect();
    let cloud = if columns.len() == 6 {
        let normal = |r: &[f64]| Vector3::new(r[3], r[4], r[5]);
        PointCloud::with_normals(points, rows.iter().map(|r| normal(r)).collect())
    } else {
        PointCloud::new(points)
    };
    cloud.map_err(|e| e.to_string())
}

/// The header's lines, up to the exact line `end_header` (a comment that mentions it does not
/// end the header).
fn parse_header(bytes: &[u8]) -> std::result::Result<Header, String> {
    let (mut at, mut encoding, mut elements) = (0usize, None, Vec::<Element>::new());
    let mut first = true;
    loop {
        let end = bytes[at..]
            .iter()
            .position(|&b| b == b'\n')
            .map(|i| at + i)
            .ok_or("no end_header line")?;
        let line = std::str::from_utf8(&bytes[at..end]).map_err(|_| "header is not text")?;
        let line = line.trim_end_matches('\r').trim();
        at = end + 1;
        if first {
            if line != "ply" {
                return Err("not a PLY file (first line is not 'ply')".into());
            }
            first = false;
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["end_header"] => break,
            ["comment" | "obj_info", ..] | [] => {}
            ["format", f, _] => encoding = Some(parse_encoding(f)?),
            ["element", name, n] => elements.push(Element {
                name: name.to_string(),
                rows: n
                    .parse()
                    .map_err(|_| format!("element {name}: bad count {n}"))?,
                properties: Vec::new(),
            }),
            ["property", ..] => {
                let element = elements.last_mut().ok_or("a property before any element")?;
                element.properties.push(parse_property(&words)?);
            }
            _ => return Err(format!("unknown header line {line:?}")),
        }
    }
    Ok(Header {
        encoding: encoding.ok_or("no format line")?,
        elements,
        body: at,
    })
}

fn parse_encoding(name: &str) -> std::result::Result<Encoding, String> {
    match name {
        "ascii" => Ok(Encoding::Ascii),
        "binary_little_endian" => Ok(Encoding::Binary { big_endian: false }),
        "binary_big_endian" => Ok(Encoding::Binary { big_endian: true }),
        other => Err(format!(
            "unknown format {other} (ascii, binary_little_endian or binary_big_endian)"
        )),
    }
}

/// `property TYPE NAME` or `property list COUNT_TYPE ITEM_TYPE NAME`.
fn parse_property(words: &[&str]) -> std::result::Result<(String, Kind), String> {
    let scalar = |t: &str| Scalar::named(t).ok_or(format!("unknown property type {t}"));
    match words {
        ["property", "list", count, item, name] => Ok((
            name.to_string(),
            Kind::List {
                count: scalar(count)?,
                item: scalar(item)?,
            },
        )),
        ["property", ty, name] => Ok((name.to_string(), Kind::Scalar(scalar(ty)?))),
        _ => Err(format!("bad property line {:?}", words.join(" "))),
    }
}

/// Indices of x, y, z (and nx, ny, nz if all three are there) among the vertex properties.
fn vertex_columns(vertex: &Element) -> std::result::Result<Vec<usize>, String> {
    let find = |name: &str| {
        vertex
            .properties
            .iter()
            .position(|(n, _)| n == name)
            .map(|i| match vertex.properties[i].1 {
                Kind::Scalar(_) => Ok(i),
                Kind::List { .. } => Err(format!("vertex property {name} is a list")),
            })
    };
    let mut columns = Vec::with_capacity(6);
    for name in ["x", "y", "z"] {
        columns.push(find(name).ok_or(format!("no {name} property"))??);
    }
    if let (Some(a), Some(b), Some(c)) = (find("nx"), find("ny"), find("nz")) {
        columns.extend([a?, b?, c?]);
    }
    Ok(columns)
}

/// The data after the header, read element by element.
struct Body<'a> {
    bytes: &'a [u8],
    at: usize,
    encoding: Encoding,
    /// The ASCII body's lines (empty for binary), one row each.
    lines: std::str::Lines<'a>,
    /// The file's line number of the ASCII row being read (1-based).
    line: usize,
    /// The words of the ASCII row being read.
    words: std::str::SplitAsciiWhitespace<'a>,
    /// Whether the ASCII body ends with a line end (its last row is whole).
    text_ends_with_newline: bool,
}

impl<'a> Body<'a> {
    fn new(bytes: &'a [u8], header: &Header) -> std::result::Result<Self, String> {
        let body = header.body.min(bytes.len());
        let rest = &bytes[body..];
        let text = match header.encoding {
            Encoding::Ascii => std::str::from_utf8(rest).map_err(|_| "body is not text")?,
            Encoding::Binary { .. } => "",
        };
        Ok(Self {
            bytes,
            at: header.body,
            encoding: header.encoding,
            lines: text.lines(),
            line: bytes[..body].iter().filter(|&&b| b == b'\n').count(),
            words: "".split_ascii_whitespace(),
            text_ends_with_newline: text.ends_with('\n'),
        })
    }

    /// ASCII: moves to the next non-blank line, the row's; `Err` if the file ends first.
    fn start_row(&mut self, element: &Element, row: usize) -> std::result::Result<(), String> {
        if self.encoding != Encoding::Ascii {
            return Ok(());
        }
        loop {
            self.line += 1;
            let Some(line) = self.lines.next() else {
                return Err(format!(
                    "element {} row {row}: the file ends before it",
                    element.name
                ));
            };
            if !line.trim().is_empty() {
                if self.lines.clone().next().is_none() && !self.text_ends_with_newline {
                    return Err(format!(
                        "line {}: element {} row {row} has no line end: the file is cut short",
                        self.line, element.name
                    ));
                }
                self.words = line.split_ascii_whitespace();
                return Ok(());
            }
        }
    }

    /// ASCII: `Err` naming the line if the row has values left over.
    fn end_row(&mut self, element: &Element, row: usize) -> std::result::Result<(), String> {
        let extra = self.words.clone().count();
        if self.encoding == Encoding::Ascii && extra > 0 {
            return Err(format!(
                "line {}: element {} row {row} has {extra} more values than its {} properties",
                self.line,
                element.name,
                element.properties.len()
            ));
        }
        Ok(())
    }

    /// `Err` if `element`'s rows cannot fit in what is left of the file (so a huge declared
    /// count is refused before anything is allocated for it).
    fn check_fits(&self, element: &Element) -> std::result::Result<(), String> {
        let left = self.bytes.len().saturating_sub(self.at);
        // An ASCII value takes at least one character and one separator.
        let min_row = match self.encoding {
            Encoding::Ascii => 2 * element.properties.len(),
            Encoding::Binary { .. } => element.min_row_bytes(),
        };
        let fits = match (element.rows.checked_mul(min_row), self.encoding) {
            (Some(need), Encoding::Ascii) => need <= left + 1,
            (Some(need), Encoding::Binary { .. }) => need <= left,
            (None, _) => false,
        };
        if fits {
            Ok(())
        } else {
            Err(format!(
                "element {} declares {} rows, more than the file's remaining {left} bytes can hold",
                element.name, element.rows
            ))
        }
    }

    /// The next value of type `ty`.
    fn value(&mut self, ty: Scalar) -> Option<f64> {
        match self.encoding {
            Encoding::Ascii => self.words.next()?.parse().ok(),
            Encoding::Binary { big_endian } => {
                let chunk = self.bytes.get(self.at..self.at + ty.size())?;
                self.at += ty.size();
                Some(ty.decode(chunk, big_endian))
            }
        }
    }

    /// One row of `element`: every scalar property's value (lists are read past and give
    /// NaN). An ASCII row is one line holding exactly its values.
    fn row(&mut self, element: &Element, row: usize) -> std::result::Result<Vec<f64>, String> {
        self.start_row(element, row)?;
        let line = self.line;
        let ascii = self.encoding == Encoding::Ascii;
        let ends = || {
            match ascii {
            true => format!(
                "line {line}: element {} row {row} has fewer values than its properties, or a bad number",
                element.name
            ),
            false => format!(
                "element {} row {row}: file ends early or bad number",
                element.name
            ),
        }
        };
        let mut out = Vec::with_capacity(element.properties.len());
        for (_, kind) in &element.properties {
            match *kind {
                Kind::Scalar(ty) => out.push(self.value(ty).ok_or_else(ends)?),
                Kind::List { count, item } => {
                    let n = self.value(count).ok_or_else(ends)?;
                    if !(n >= 0.0 && n.fract() == 0.0) {
                        return Err(format!(
                            "element {} row {row}: bad list length {n}",
                            element.name
                        ));
                    }
                    for _ in 0..n as usize {
                        self.value(item).ok_or_else(ends)?;
                    }
                    out.push(f64::NAN);
                }
            }
        }
        self.end_row(element, row)?;
        Ok(out)
    }

    /// Reads past every row of `element`.
    fn skip(&mut self, element: &Element) -> std::result::Result<(), String> {
        self.check_fits(element)?;
        if element.properties.is_empty() {
            return Ok(());
        }
        for r in 0..element.rows {
            self.row(element, r)?;
        }
        Ok(())
    }

    /// Every row of `element`, keeping the values of `columns`.
    fn read_rows(
        &mut self,
        element: &Element,
        columns: &[usize],
    ) -> std::result::Result<Vec<Vec<f64>>, String> {
        self.check_fits(element)?;
        let mut rows = Vec::with_capacity(element.rows);
        for r in 0..element.rows {
            let row = self.row(element, r)?;
            rows.push(columns.iter().map(|&c| row[c]).collect());
        }
        Ok(rows)
    }
}

/// Writes a cloud (and its normals) as PLY.
pub fn write_ply(path: &str, cloud: &PointCloud, format: PlyFormat) -> Result<()> {
    let out = ply_bytes(cloud, format);
    let mut file = std::fs::File::create(path).map_err(|e| bad(path, e.to_string()))?;
    file.write_all(&out).map_err(|e| bad(path, e.to_string()))
}

/// The bytes [`write_ply`] writes: doubles, ASCII in Rust's shortest round-trip form, so
/// [`read_ply_bytes`] gives the cloud back exactly.
pub fn ply_bytes(cloud: &PointCloud, format: PlyFormat) -> Vec<u8> {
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
    out
}
