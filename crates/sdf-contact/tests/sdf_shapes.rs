#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha12Rng;
use sdf_contact::{
    sample_surface, Capsule, Composite, Cuboid, Cylinder, GridSdf, MeshSdf, Primitive, Sdf, SdfFn,
    Sphere, Transformed, WorldSdf,
};

fn central_difference<S: Sdf>(sdf: &S, p: &Point3<f64>) -> Vector3<f64> {
    let h = 1e-6;
    Vector3::from_fn(|i, _| {
        let mut e = Vector3::zeros();
        e[i] = h;
        (sdf.distance(&(p + e)) - sdf.distance(&(p - e))) / (2.0 * h)
    })
}

/// Gradient = central differences to 1e-6 and unit norm at random points that are at least
/// `margin` from every crease and medial surface (checked by `smooth_at`).
fn check_gradients<S: Sdf>(name: &str, sdf: &S, smooth_at: impl Fn(&Point3<f64>) -> bool) {
    let mut rng = ChaCha12Rng::seed_from_u64(2);
    let mut checked = 0;
    while checked < 500 {
        let p = Point3::new(
            rng.gen_range(-0.1..0.1),
            rng.gen_range(-0.1..0.1),
            rng.gen_range(-0.1..0.3),
        );
        if !smooth_at(&p) {
            continue;
        }
        let (d, g) = sdf.distance_and_gradient(&p);
        assert!(
            (d - sdf.distance(&p)).abs() < 1e-15,
            "{name}: two distances at {p}"
        );
        let fd = central_difference(sdf, &p);
        assert!(
            (g - fd).norm() < 1e-6,
            "{name} at {p}: gradient {g} vs fd {fd}"
        );
        assert!(
            (g.norm() - 1.0).abs() < 1e-12,
            "{name} at {p}: |g| = {}",
            g.norm()
        );
        checked += 1;
    }
}

#[test]
fn sphere_distance_sign_and_gradient() {
    let s = Sphere::new(0.02).unwrap();
    assert!((s.distance(&Point3::new(0.05, 0.0, 0.0)) - 0.03).abs() < 1e-15);
    assert!((s.distance(&Point3::origin()) + 0.02).abs() < 1e-15);
    assert!(s.distance(&Point3::new(0.0, 0.02, 0.0)).abs() < 1e-15);
    check_gradients("sphere", &s, |p| p.coords.norm() > 1e-3);
}

#[test]
fn capsule_distance_sign_and_gradient() {
    let c = Capsule::new(0.05, 0.01).unwrap();
    assert!((c.distance(&Point3::new(0.03, 0.0, 0.02)) - 0.02).abs() < 1e-15);
    assert!((c.distance(&Point3::new(0.0, 0.0, 0.08)) - 0.02).abs() < 1e-15);
    assert!((c.distance(&Point3::new(0.0, 0.0, 0.0)) + 0.01).abs() < 1e-15);
    check_gradients("capsule", &c, |p| {
        let z = p.z.clamp(-0.05, 0.05);
        (p - Point3::new(0.0, 0.0, z)).norm() > 1e-3
    });
}

#[test]
fn cylinder_distance_sign_and_gradient() {
    let c = Cylinder::new(0.05, 0.02).unwrap();
    assert!((c.distance(&Point3::new(0.05, 0.0, 0.0)) - 0.03).abs() < 1e-15);
    assert!((c.distance(&Point3::new(0.0, 0.01, 0.08)) - 0.03).abs() < 1e-15);
    // Beyond the rim: the distance to the circle edge.
    assert!((c.distance(&Point3::new(0.05, 0.0, 0.09)) - 0.05).abs() < 1e-15);
    assert!((c.distance(&Point3::new(0.0, 0.0, 0.0)) + 0.02).abs() < 1e-15);
    assert!((c.distance(&Point3::new(0.0, 0.0, 0.045)) + 0.005).abs() < 1e-15);
    check_gradients("cylinder", &c, |p| {
        let (rho, z) = ((p.x * p.x + p.y * p.y).sqrt(), p.z.abs());
        let inside = rho < 0.02 && z < 0.05;
        let medial = inside && ((0.02 - rho) - (0.05 - z)).abs() < 1e-3;
        let edge = ((rho - 0.02).abs() < 1e-3) || ((z - 0.05).abs() < 1e-3);
        rho > 1e-3 && !medial && !edge
    });
}

#[test]
fn box_distance_sign_and_gradient() {
    let b = Cuboid::new(Vector3::new(0.01, 0.02, 0.03)).unwrap();
    assert!((b.distance(&Point3::new(0.05, 0.0, 0.0)) - 0.04).abs() < 1e-15);
    assert!((b.distance(&Point3::new(0.04, 0.06, 0.0)) - 0.05).abs() < 1e-15);
    assert!((b.distance(&Point3::origin()) + 0.01).abs() < 1e-15);
    check_gradients("box", &b, |p| {
        let q = p.coords.abs() - Vector3::new(0.01, 0.02, 0.03);
        let near_plane = q.iter().any(|v| v.abs() < 1e-3);
        let inside = q.max() < 0.0;
        let mut sorted = [q.x, q.y, q.z];
        sorted.sort_by(|a, b| b.total_cmp(a));
        let medial = inside && sorted[0] - sorted[1] < 1e-3;
        !(near_plane || medial)
    });
}

#[test]
fn transformed_and_world_sdf_move_the_shape_rigidly() {
    let pose = Isometry3::from_parts(
        Translation3::new(0.1, -0.2, 0.3),
        UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1),
    );
    let box_ = Cuboid::new(Vector3::new(0.01, 0.02, 0.03)).unwrap();
    let placed = Transformed::new(box_, pose).unwrap();
    let world = WorldSdf::new(box_, pose);
    let mut rng = ChaCha12Rng::seed_from_u64(9);
    for _ in 0..200 {
        let local = Point3::new(
            rng.gen_range(-0.1..0.1),
            rng.gen_range(-0.1..0.1),
            rng.gen_range(-0.1..0.1),
        );
        let p = pose * local;
        let (d0, g0) = box_.distance_and_gradient(&local);
        for (d, g) in [
            placed.distance_and_gradient(&p),
            world.distance_and_gradient(&p),
        ] {
            assert!((d - d0).abs() < 1e-12);
            assert!((g - pose.rotation * g0).norm() < 1e-12);
        }
    }
}

#[test]
fn screwdriver_composite_is_the_reference_shape() {
    let s = common::screwdriver();
    // Handle side, shaft side, cap top, nub end, and inside the handle.
    assert!((s.distance(&Point3::new(0.03, 0.0, 0.15)) - 0.01).abs() < 1e-12);
    assert!((s.distance(&Point3::new(0.0, 0.01, 0.05)) - 0.005).abs() < 1e-12);
    assert!((s.distance(&Point3::new(0.0, 0.0, 0.211)) - 0.01).abs() < 1e-12);
    assert!((s.distance(&Point3::new(0.06, 0.0, 0.10)) - 0.01).abs() < 1e-12);
    assert!((s.distance(&Point3::new(0.0, 0.045, 0.10)) - 0.025).abs() < 1e-12);
    assert!((s.distance(&Point3::new(0.0, 0.0, 0.15)) + 0.02).abs() < 1e-12);
    let (_, g) = s.distance_and_gradient(&Point3::new(0.03, 0.0, 0.15));
    assert!((g - Vector3::x()).norm() < 1e-12);
}

/// The composite's value and gradient against the nearest of its parts taken one by one.
fn nearest_part(c: &Composite, p: &Point3<f64>) -> (f64, Vector3<f64>) {
    c.parts()
        .iter()
        .map(|part| part.distance_and_gradient(p))
        .fold((f64::INFINITY, Vector3::zeros()), |a, b| {
            if b.0 < a.0 {
                b
            } else {
                a
            }
        })
}

/// The screwdriver tilted and moved, so its coaxial parts share an axis that is not z.
fn tilted_screwdriver() -> Composite {
    let pose = Isometry3::from_parts(
        Translation3::new(0.01, -0.02, 0.03),
        UnitQuaternion::from_euler_angles(0.3, -0.5, 1.1),
    );
    let parts = common::screwdriver()
        .parts()
        .iter()
        .map(|t| (t.shape, pose * t.parent_from_shape()))
        .collect();
    Composite::from_parts(parts).unwrap()
}

fn random_points(rng: &mut ChaCha12Rng, n: usize, centre: Point3<f64>) -> Vec<Point3<f64>> {
    (0..n)
        .map(|_| {
            centre
                + Vector3::new(
                    rng.gen_range(-0.06..0.06),
                    rng.gen_range(-0.06..0.06),
                    rng.gen_range(-0.13..0.13),
                )
        })
        .collect()
}

#[test]
fn composite_is_the_nearest_part_and_its_batch_matches_one_point_calls() {
    let mut rng = ChaCha12Rng::seed_from_u64(17);
    let with_sphere = Composite::from_parts(vec![
        (
            Cylinder::new(0.05, 0.02).unwrap().into(),
            Isometry3::identity(),
        ),
        (
            Sphere::new(0.03).unwrap().into(),
            Isometry3::translation(0.0, 0.0, 0.06),
        ),
    ])
    .unwrap();
    for (name, shape) in [
        ("screwdriver", common::screwdriver()),
        ("tilted screwdriver", tilted_screwdriver()),
        ("cylinder and sphere", with_sphere),
    ] {
        let centre = shape.parts()[1]
            .parent_from_shape()
            .translation
            .vector
            .into();
        // 1021 points: not a multiple of the batch's lanes; plus points on the shaft's axis,
        // on the nub's axis, and a NaN.
        let mut points = random_points(&mut rng, 1021, centre);
        let axis_pose = shape.parts()[0].parent_from_shape();
        points.push(axis_pose * Point3::new(0.0, 0.0, 0.01));
        points.push(axis_pose * Point3::new(0.0, 0.0, 0.2));
        points.push(
            shape.parts()[3.min(shape.parts().len() - 1)].parent_from_shape() * Point3::origin(),
        );
        points.push(Point3::new(f64::NAN, 0.0, 0.0));
        let mut batch = Vec::new();
        shape.distance_and_gradient_batch(&points, &mut batch);
        assert_eq!(batch.len(), points.len(), "{name}");
        for (p, (bd, bg)) in points.iter().zip(&batch) {
            let (d, g) = shape.distance_and_gradient(p);
            if p.x.is_nan() {
                assert!(
                    d.is_nan() && bd.is_nan() && bg.x.is_nan(),
                    "{name}: NaN point"
                );
                continue;
            }
            let (nd, _) = nearest_part(&shape, p);
            assert!((d - nd).abs() < 1e-12, "{name} at {p:?}: {d} vs parts {nd}");
            assert!((bd - d).abs() < 1e-12, "{name} at {p:?}: batch {bd} vs {d}");
            assert!(
                (bg - g).norm() < 1e-9,
                "{name} at {p:?}: batch {bg:?} vs {g:?}"
            );
            assert!(
                (g.norm() - 1.0).abs() < 1e-9,
                "{name} at {p:?}: |g| = {}",
                g.norm()
            );
        }
    }
}

#[test]
fn closure_sdf() {
    let plane = SdfFn(|p: &Point3<f64>| (p.z, Vector3::z()));
    assert_eq!(plane.distance(&Point3::new(1.0, 2.0, 0.5)), 0.5);
}

/// A closed, outward-oriented cylinder mesh (z in [-h, h]) with `n` sides.
fn cylinder_mesh(radius: f64, half_height: f64, n: u32) -> (Vec<Point3<f64>>, Vec<[u32; 3]>) {
    let mut v = vec![
        Point3::new(0.0, 0.0, -half_height),
        Point3::new(0.0, 0.0, half_height),
    ];
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        v.push(Point3::new(
            radius * a.cos(),
            radius * a.sin(),
            -half_height,
        ));
        v.push(Point3::new(radius * a.cos(), radius * a.sin(), half_height));
    }
    let mut t = Vec::new();
    for i in 0..n {
        let (b0, t0) = (2 + 2 * i, 3 + 2 * i);
        let (b1, t1) = (2 + 2 * ((i + 1) % n), 3 + 2 * ((i + 1) % n));
        t.push([0, b1, b0]);
        t.push([1, t0, t1]);
        t.push([b0, b1, t1]);
        t.push([b0, t1, t0]);
    }
    (v, t)
}

#[test]
fn mesh_sdf_agrees_with_the_analytic_cylinder_within_the_mesh_resolution() {
    let (radius, half, n) = (0.02, 0.05, 128);
    let (v, t) = cylinder_mesh(radius, half, n);
    let mesh = MeshSdf::new(v, t).unwrap();
    let exact = Cylinder::new(half, radius).unwrap();
    // The polygon's largest gap to the circle: r (1 - cos(pi / n)).
    let resolution = radius * (1.0 - (std::f64::consts::PI / n as f64).cos());
    let mut rng = ChaCha12Rng::seed_from_u64(4);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let p = Point3::new(
            rng.gen_range(-0.05..0.05),
            rng.gen_range(-0.05..0.05),
            rng.gen_range(-0.09..0.09),
        );
        let (dm, gm) = mesh.distance_and_gradient(&p);
        let (de, ge) = exact.distance_and_gradient(&p);
        worst = worst.max((dm - de).abs());
        assert!(
            (dm - de).abs() <= resolution + 1e-12,
            "at {p}: mesh {dm} exact {de}"
        );
        assert_eq!(dm < 0.0, de < 0.0, "sign at {p}");
        assert!((gm.norm() - 1.0).abs() < 1e-9);
        if de.abs() > 0.005 && p.z.abs() < half - 0.01 {
            assert!(gm.dot(&ge) > 0.99, "gradient at {p}: {gm} vs {ge}");
        }
    }
    println!("mesh vs analytic: worst {worst:.2e} m, resolution {resolution:.2e} m");
}

#[test]
fn grid_sdf_interpolates_and_its_gradient_is_that_of_the_interpolant() {
    let shape = common::screwdriver();
    let cell = 0.001;
    let grid = GridSdf::sample(
        &shape,
        Point3::new(-0.06, -0.06, -0.02),
        Point3::new(0.06, 0.06, 0.24),
        cell,
    )
    .unwrap();
    let mut rng = ChaCha12Rng::seed_from_u64(5);
    let mut worst: f64 = 0.0;
    for _ in 0..2000 {
        let p = Point3::new(
            rng.gen_range(-0.05..0.05),
            rng.gen_range(-0.05..0.05),
            rng.gen_range(-0.01..0.23),
        );
        let (d, g) = grid.distance_and_gradient(&p);
        worst = worst.max((d - shape.distance(&p)).abs());
        // A 1 mm grid of a 1-Lipschitz field errs by at most half a cell diagonal.
        assert!((d - shape.distance(&p)).abs() < cell * 3f64.sqrt() / 2.0);
        let fd = central_difference(&grid, &p);
        assert!(
            (g - fd).norm() < 1e-6 || near_cell_face(&p, cell),
            "at {p}: {g} vs {fd}"
        );
    }
    println!("grid vs analytic: worst {worst:.2e} m");
    // Outside the grid: an upper bound (triangle inequality), exact when the nearest surface
    // point lies straight back, and pointing back.
    let outside = Point3::new(0.0, 0.2, 0.15);
    let (d, g) = grid.distance_and_gradient(&outside);
    assert!(
        (d - 0.18).abs() < 1e-9 && (g - Vector3::y()).norm() < 1e-12,
        "{d} {g}"
    );
    let oblique = Point3::new(0.2, 0.0, 0.15);
    assert!(grid.distance(&oblique) >= shape.distance(&oblique) - 1e-9);
}

/// Central differences straddle a cell face where the trilinear gradient jumps.
fn near_cell_face(p: &Point3<f64>, cell: f64) -> bool {
    let origin = [-0.06, -0.06, -0.02];
    (0..3).any(|a| {
        let t = (p[a] - origin[a]) / cell;
        (t - t.round()).abs() < 1e-3
    })
}

#[test]
fn surface_samples_lie_on_the_surface_with_its_normal_and_are_seeded() {
    let shape = common::screwdriver();
    let a = sample_surface(&shape, 20_000, 42).unwrap();
    let b = sample_surface(&shape, 20_000, 42).unwrap();
    assert_eq!(a, b, "same seed, same samples");
    for s in &a {
        let (d, g) = shape.distance_and_gradient(&s.point);
        assert!(d.abs() < 1e-12, "{s:?}: {d}");
        assert!((s.normal.norm() - 1.0).abs() < 1e-12);
        // Away from creases the normal is the SDF's gradient.
        if (s.point.z - 0.10).abs() > 0.006 && (s.point.z - 0.20).abs() > 0.002 && s.point.z > 0.001
        {
            assert!(s.normal.dot(&g) > 0.999, "{s:?} vs {g}");
        }
    }
}

#[test]
fn surface_samples_skip_internal_faces_and_are_uniform_by_area() {
    // Two 2 cm cubes stacked face to face: 10 visible faces of equal area, 2 internal ones.
    let cube = Primitive::from(Cuboid::new(Vector3::new(0.01, 0.01, 0.01)).unwrap());
    let shape = Composite::from_parts(vec![
        (cube, Isometry3::identity()),
        (cube, Isometry3::translation(0.0, 0.0, 0.02)),
    ])
    .unwrap();
    let samples = sample_surface(&shape, 50_000, 3).unwrap();
    let at_seam = samples
        .iter()
        .filter(|s| (s.point.z - 0.01).abs() < 1e-9 && s.normal.z.abs() > 0.5)
        .count();
    assert_eq!(at_seam, 0, "internal faces sampled");
    let top = samples.iter().filter(|s| s.normal.z > 0.5).count() as f64 / samples.len() as f64;
    let side = samples.iter().filter(|s| s.normal.x > 0.5).count() as f64 / samples.len() as f64;
    println!("top face {top:.4}, +x sides {side:.4} (expected 0.1 and 0.2)");
    assert!((top - 0.1).abs() < 0.006 && (side - 0.2).abs() < 0.008);
    // Two flush coincident faces (the same cube twice) are counted once.
    let twice = Composite::from_parts(vec![
        (cube, Isometry3::identity()),
        (cube, Isometry3::identity()),
    ])
    .unwrap();
    let samples = sample_surface(&twice, 6000, 4).unwrap();
    let per_face = samples.iter().filter(|s| s.normal.z > 0.5).count() as f64 / 6000.0;
    assert!((per_face - 1.0 / 6.0).abs() < 0.02, "{per_face}");
}

#[test]
fn primitive_areas() {
    let pi = std::f64::consts::PI;
    let cases: [(Primitive, f64); 4] = [
        (Sphere::new(0.1).unwrap().into(), 4.0 * pi * 0.01),
        (
            Capsule::new(0.1, 0.1).unwrap().into(),
            2.0 * pi * 0.1 * 0.2 + 4.0 * pi * 0.01,
        ),
        (
            Cylinder::new(0.1, 0.1).unwrap().into(),
            2.0 * pi * 0.1 * 0.2 + 2.0 * pi * 0.01,
        ),
        (
            Cuboid::new(Vector3::new(0.1, 0.2, 0.3)).unwrap().into(),
            2.0 * (0.08 + 0.12 + 0.24),
        ),
    ];
    for (p, area) in cases {
        assert!((p.area() - area).abs() < 1e-12, "{p:?}");
        let c = Composite::from_parts(vec![(p, Isometry3::identity())]).unwrap();
        for s in sample_surface(&c, 500, 1).unwrap() {
            assert!(p.distance(&s.point).abs() < 1e-12);
        }
    }
}

#[test]
fn primitives_give_back_their_dimensions() {
    let capsule = sdf_contact::Capsule::new(0.03, 0.01).unwrap();
    assert_eq!((capsule.half_length(), capsule.radius()), (0.03, 0.01));
    let cylinder = sdf_contact::Cylinder::new(0.05, 0.02).unwrap();
    assert_eq!((cylinder.half_height(), cylinder.radius()), (0.05, 0.02));
    let half = nalgebra::Vector3::new(0.01, 0.02, 0.03);
    assert_eq!(sdf_contact::Cuboid::new(half).unwrap().half_extents(), half);
    assert_eq!(sdf_contact::Sphere::new(0.04).unwrap().radius(), 0.04);
}

#[test]
fn project_point_lands_on_the_surface_and_refuses_the_medial_axis() {
    let cylinder = Cylinder::new(0.05, 0.02).unwrap();
    let on = cylinder
        .project_point(&Point3::new(0.03, 0.0, 0.01))
        .unwrap();
    approx::assert_relative_eq!(on, Point3::new(0.02, 0.0, 0.01), epsilon = 1e-12);
    let inside = cylinder
        .project_point(&Point3::new(0.0, 0.015, -0.01))
        .unwrap();
    approx::assert_relative_eq!(inside, Point3::new(0.0, 0.02, -0.01), epsilon = 1e-12);
    // A turned cuboid in the world: the projection is on its surface there.
    let placed = WorldSdf::new(
        Cuboid::new(Vector3::new(0.03, 0.02, 0.01)).unwrap(),
        Isometry3::new(Vector3::new(0.1, 0.0, 0.05), Vector3::new(0.0, 0.0, 0.7)),
    );
    for p in [Point3::new(0.16, 0.02, 0.05), Point3::new(0.1, 0.0, 0.09)] {
        let q = placed.project_point(&p).unwrap();
        assert!(
            placed.distance(&q).abs() <= sdf_contact::PROJECT_POINT_TOLERANCE,
            "{p} -> {q}"
        );
    }
    // A field whose gradient vanishes has no nearest surface point there; NaN is refused.
    let flat = SdfFn(|_: &Point3<f64>| (0.01, Vector3::zeros()));
    let err = flat
        .project_point(&Point3::origin())
        .unwrap_err()
        .to_string();
    assert!(err.contains("gradient vanishes"), "{err}");
    let sphere = Sphere::new(0.02).unwrap();
    assert!(sphere
        .project_point(&Point3::new(f64::NAN, 0.0, 0.0))
        .is_err());
}
