//! [`PointCloud`]: points with optional normals and an optional sensor origin.

use nalgebra::{Isometry3, Point3, Vector3};

use crate::error::{PerceptionError, Result};

/// A cloud of points (m) with optional unit normals, in one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointCloud {
    /// The points.
    pub points: Vec<Point3<f64>>,
    /// One unit normal per point, if estimated or given.
    pub normals: Option<Vec<Vector3<f64>>>,
    /// Where the sensor was (same frame), to orient scan normals towards it.
    pub sensor_origin: Option<Point3<f64>>,
}

impl PointCloud {
    /// A cloud of points; `Err` on a non-finite coordinate.
    pub fn new(points: Vec<Point3<f64>>) -> Result<Self> {
        check_points("point", &points)?;
        Ok(Self {
            points,
            normals: None,
            sensor_origin: None,
        })
    }

    /// A cloud with normals; `Err` on mismatched lengths or non-finite values.
    pub fn with_normals(points: Vec<Point3<f64>>, normals: Vec<Vector3<f64>>) -> Result<Self> {
        check_points("point", &points)?;
        if normals.len() != points.len() {
            return Err(PerceptionError::SizeMismatch(format!(
                "{} normals for {} points",
                normals.len(),
                points.len()
            )));
        }
        if let Some(index) = normals
            .iter()
            .position(|n| !n.iter().all(|v| v.is_finite()))
        {
            return Err(PerceptionError::NonFinite {
                what: "normal",
                index,
            });
        }
        Ok(Self {
            points,
            normals: Some(normals),
            sensor_origin: None,
        })
    }

    /// The number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The mean of the points; `Err` if empty.
    pub fn centroid(&self) -> Result<Point3<f64>> {
        if self.points.is_empty() {
            return Err(PerceptionError::EmptyCloud("centroid"));
        }
        let sum: Vector3<f64> = self.points.iter().map(|p| p.coords).sum();
        Ok(Point3::from(sum / self.points.len() as f64))
    }

    /// The cloud moved by `target_from_source` (normals rotated, sensor origin moved).
    pub fn transformed(&self, target_from_source: &Isometry3<f64>) -> Self {
        Self {
            points: self.points.iter().map(|p| target_from_source * p).collect(),
            normals: self
                .normals
                .as_ref()
                .map(|ns| ns.iter().map(|n| target_from_source.rotation * n).collect()),
            sensor_origin: self.sensor_origin.map(|o| target_from_source * o),
        }
    }
}

pub(crate) fn check_points(what: &'static str, points: &[Point3<f64>]) -> Result<()> {
    match points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        Some(index) => Err(PerceptionError::NonFinite { what, index }),
        None => Ok(()),
    }
}
