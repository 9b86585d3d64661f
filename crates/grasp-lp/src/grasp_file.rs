//! The JSON grasp file of the `margin` example, so others can script the solver.
//!
//! ```json
//! {"contacts": [{"position": [x, y, z], "normal": [x, y, z]}, ...],
//!  "reference_point": [x, y, z], "mu": 0.3, "facets": 4, "max_normal_force": 10.0,
//!  "formulation": "lp", "planar": true, "cone": "standard",
//!  "environment": [{"position": [x, y, z], "normal": [x, y, z], "mu": 1.0,
//!                   "max_normal_force": 50.0}],
//!  "external_wrench": [fx, fy, fz, tx, ty, tz]}
//! ```
//! Every field but `contacts` is optional: the reference point defaults to the contacts'
//! centroid, the rest to [`MarginConfig::default`]; `environment` (supports, with their own
//! friction coefficient and an optional normal bound) and `external_wrench` (N, N m about the
//! reference point) default to none. `normal` is the direction the finger pushes, into the
//! object; an environment normal is the direction the world pushes the object. Unknown fields
//! are an error, so a typo is not silently ignored.

use nalgebra::{Point3, Vector3, Vector6};
use serde::Deserialize;

use crate::config::{ConeModel, Formulation, MarginConfig, WrenchSpace};
use crate::contact::{Contact, EnvironmentContact, Grasp};
use crate::error::{GraspError, Result};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileContact {
    position: [f64; 3],
    normal: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileEnvironment {
    position: [f64; 3],
    normal: [f64; 3],
    mu: f64,
    max_normal_force: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileGrasp {
    contacts: Vec<FileContact>,
    reference_point: Option<[f64; 3]>,
    mu: Option<f64>,
    facets: Option<usize>,
    max_normal_force: Option<f64>,
    formulation: Option<FileFormulation>,
    planar: Option<bool>,
    cone: Option<FileCone>,
    #[serde(default)]
    environment: Vec<FileEnvironment>,
    external_wrench: Option<[f64; 6]>,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum FileFormulation {
    Lp,
    Socp,
}

#[derive(Debug, Deserialize)]
#[serde(rename_all = "lowercase")]
enum FileCone {
    Standard,
    Paper,
}

/// Parses a grasp file into the grasp and the config it asks for; `Err` naming what is wrong
/// (bad JSON, a missing `contacts`, an unknown field, an invalid value).
pub fn parse_grasp_file(json: &str) -> Result<(Grasp, MarginConfig)> {
    let file: FileGrasp =
        serde_json::from_str(json).map_err(|e| GraspError::InvalidFile(e.to_string()))?;
    if file.contacts.is_empty() {
        return Err(GraspError::NoContacts);
    }
    let contacts: Vec<Contact> = file
        .contacts
        .iter()
        .map(|c| Contact {
            position: Point3::from(c.position),
            normal: Vector3::from(c.normal),
        })
        .collect();
    let centroid = contacts
        .iter()
        .map(|c| c.position.coords)
        .sum::<Vector3<f64>>()
        / contacts.len() as f64;
    let defaults = MarginConfig::default();
    let config = MarginConfig {
        mu: file.mu.unwrap_or(defaults.mu),
        facets: file.facets.unwrap_or(defaults.facets),
        max_normal_force: file.max_normal_force.unwrap_or(defaults.max_normal_force),
        formulation: match file.formulation {
            Some(FileFormulation::Socp) => Formulation::Socp,
            Some(FileFormulation::Lp) => Formulation::Lp,
            None => defaults.formulation,
        },
        wrench_space: match file.planar {
            Some(false) => WrenchSpace::Spatial,
            Some(true) => WrenchSpace::Planar,
            None => defaults.wrench_space,
        },
        cone: match file.cone {
            Some(FileCone::Paper) => ConeModel::Paper,
            Some(FileCone::Standard) => ConeModel::Standard,
            None => defaults.cone,
        },
        ..defaults
    };
    config.validate()?;
    let grasp = Grasp {
        contacts,
        reference_point: file
            .reference_point
            .map(Point3::from)
            .unwrap_or(Point3::from(centroid)),
        environment: file
            .environment
            .iter()
            .map(|e| EnvironmentContact {
                position: Point3::from(e.position),
                normal: Vector3::from(e.normal),
                mu: e.mu,
                max_normal_force: e.max_normal_force,
            })
            .collect(),
        external_wrench: file.external_wrench.map(Vector6::from),
    };
    grasp.validate()?;
    Ok((grasp, config))
}
