#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use common::ThreeFingers;
use nalgebra::{DMatrix, DVector, Isometry3, Point3, Vector3};
use sdf_contact::{
    Composite, ContactEval, ContactModel, ContactProjector, Cuboid, Cylinder, GridSdf, MeshSdf,
    ProjectorConfig, Result, Sdf, SdfError, Sphere, Transformed, Union,
};

#[test]
fn nan_point_is_an_error_naming_the_point() {
    let s = common::screwdriver();
    let err = s
        .try_distance_and_gradient(&Point3::new(0.0, f64::NAN, 0.0))
        .unwrap_err();
    assert!(
        matches!(
            err,
            SdfError::NonFinite {
                what: "point",
                index: 1,
                ..
            }
        ),
        "{err}"
    );
    assert!(s
        .try_distance_and_gradient(&Point3::new(0.0, 0.0, 0.1))
        .is_ok());
}

#[test]
fn bad_shapes_are_errors() {
    assert!(matches!(
        Sphere::new(0.0),
        Err(SdfError::InvalidParameter {
            name: "sphere radius",
            ..
        })
    ));
    assert!(Sphere::new(f64::NAN).is_err());
    assert!(Cylinder::new(-1.0, 0.1).is_err());
    assert!(Cuboid::new(Vector3::new(0.1, 0.0, 0.1)).is_err());
    assert!(matches!(
        Union::<Sphere>::new(vec![]),
        Err(SdfError::Empty("union"))
    ));
    assert!(matches!(
        Composite::from_parts(vec![]),
        Err(SdfError::Empty("composite"))
    ));
    let nan_pose = Isometry3::translation(f64::NAN, 0.0, 0.0);
    assert!(Transformed::new(Sphere::new(0.1).unwrap(), nan_pose).is_err());
    assert!(matches!(
        MeshSdf::new(vec![Point3::origin()], vec![]),
        Err(SdfError::Empty("mesh"))
    ));
    let err = MeshSdf::new(vec![Point3::origin(); 3], vec![[0, 1, 5]]).unwrap_err();
    assert!(err.to_string().contains("out of range"), "{err}");
    let s = Sphere::new(0.1).unwrap();
    assert!(GridSdf::sample(
        &s,
        Point3::new(0.1, 0.0, 0.0),
        Point3::new(0.0, 1.0, 1.0),
        0.01
    )
    .is_err());
    assert!(GridSdf::sample(&s, Point3::origin(), Point3::new(1.0, 1.0, 1.0), 0.0).is_err());
    assert!(GridSdf::sample(&s, Point3::origin(), Point3::new(1.0, 1.0, 1.0), 1e-4).is_err());
}

#[test]
fn bad_projector_configs_are_errors_naming_the_field() {
    let cases: [(ProjectorConfig, &str); 6] = [
        (
            ProjectorConfig {
                epsilon: 0.0,
                ..Default::default()
            },
            "epsilon",
        ),
        (
            ProjectorConfig {
                epsilon: f64::NAN,
                ..Default::default()
            },
            "epsilon",
        ),
        (
            ProjectorConfig {
                rates: vec![0.01, -0.05, 0.01],
                ..Default::default()
            },
            "rates",
        ),
        (
            ProjectorConfig {
                step_size: 0.0,
                ..Default::default()
            },
            "step_size",
        ),
        (
            ProjectorConfig {
                max_iterations: 0,
                ..Default::default()
            },
            "max_iterations",
        ),
        (
            ProjectorConfig {
                object_weight: -1.0,
                ..Default::default()
            },
            "object_weight",
        ),
    ];
    for (config, field) in cases {
        let err = ContactProjector::new(config).unwrap_err();
        assert!(err.to_string().contains(field), "{err} should name {field}");
    }
}

#[test]
fn bad_configurations_are_errors() {
    let model = ThreeFingers::new();
    let projector = ContactProjector::new(ProjectorConfig::default()).unwrap();
    let mut q = ThreeFingers::nominal_q();
    q[3] = f64::NAN;
    let err = projector.project(&model, &q, None).unwrap_err();
    assert!(
        matches!(
            err,
            SdfError::NonFinite {
                what: "q",
                index: 3,
                ..
            }
        ),
        "{err}"
    );
    let short = DVector::zeros(15);
    assert!(matches!(
        projector.project(&model, &short, None),
        Err(SdfError::WrongShape { what: "q", .. })
    ));
    let q = ThreeFingers::nominal_q();
    let prev = DVector::from_element(16, f64::INFINITY);
    assert!(matches!(
        projector.project(&model, &q, Some(&prev)),
        Err(SdfError::NonFinite { what: "q_prev", .. })
    ));
    let two_rates = ContactProjector::new(ProjectorConfig {
        rates: vec![0.01, 0.05],
        ..Default::default()
    })
    .unwrap();
    let err = two_rates.project(&model, &q, None).unwrap_err();
    assert!(err.to_string().contains("rates"), "{err}");
}

/// A model that returns a Jacobian of the wrong shape, or NaN distances.
struct Broken {
    rows: usize,
    nan: bool,
    limits: Vec<(f64, f64)>,
}

impl ContactModel for Broken {
    fn dim(&self) -> usize {
        4
    }
    fn n_contacts(&self) -> usize {
        2
    }
    fn object_dofs(&self) -> &[usize] {
        &[3]
    }
    fn limits(&self) -> &[(f64, f64)] {
        &self.limits
    }
    fn evaluate(&self, _q: &DVector<f64>) -> Result<ContactEval> {
        let d = if self.nan { f64::NAN } else { 0.01 };
        Ok(ContactEval {
            distances: DVector::from_element(2, d),
            jacobian: DMatrix::zeros(self.rows, 4),
        })
    }
}

#[test]
fn a_model_with_a_wrong_jacobian_or_nan_is_an_error() {
    let limits = vec![(-1.0, 1.0); 4];
    let q = DVector::zeros(4);
    for method in [
        ProjectorConfig::default(),
        ProjectorConfig::levenberg_marquardt(),
    ] {
        let projector = ContactProjector::new(ProjectorConfig {
            rates: vec![0.01, 0.01],
            ..method
        })
        .unwrap();
        let wrong = Broken {
            rows: 3,
            nan: false,
            limits: limits.clone(),
        };
        let err = projector.project(&wrong, &q, None).unwrap_err();
        assert_eq!(
            err,
            SdfError::WrongShape {
                what: "contact model jacobian",
                expected: (2, 4),
                got: (3, 4)
            }
        );
        let nan = Broken {
            rows: 2,
            nan: true,
            limits: limits.clone(),
        };
        assert!(matches!(
            projector.project(&nan, &q, None),
            Err(SdfError::NonFinite {
                what: "contact model distances",
                ..
            })
        ));
        let bad_limits = Broken {
            rows: 2,
            nan: false,
            limits: vec![(-1.0, 1.0); 3],
        };
        assert!(matches!(
            projector.project(&bad_limits, &q, None),
            Err(SdfError::WrongShape {
                what: "contact model limits",
                ..
            })
        ));
    }
}

#[test]
fn projection_statuses_read_as_words() {
    assert_eq!(
        sdf_contact::ProjectionStatus::Converged.to_string(),
        "converged"
    );
    assert!(sdf_contact::ProjectionStatus::Stalled
        .to_string()
        .starts_with("stalled"));
}
