//! Support polygons: hulls of feet, signed distances, H-representation, degenerate inputs.

use faer::Mat;
use mrqp_contact::{ContactError, ContactSurface, SupportPolygon};
use mrqp_spatial::{Mat3, Se3, Vec3};
use proptest::prelude::*;

use mrqp_test_support::SplitMix64;

/// Two 0.2 × 0.08 m soles, ankles at (x, ±0.1, 0.1), sole frames 0.1 m below the ankle.
fn feet(right_forward: f64) -> [(ContactSurface, Se3); 2] {
    let sole =
        ContactSurface::rectangle(0.1, 0.04, Se3::from_translation(Vec3::new(0.0, 0.0, -0.1))).unwrap();
    [
        (sole.clone(), Se3::from_translation(Vec3::new(0.0, 0.1, 0.1))),
        (sole, Se3::from_translation(Vec3::new(right_forward, -0.1, 0.1))),
    ]
}

fn polygon_of(feet: &[(ContactSurface, Se3)]) -> Result<SupportPolygon, ContactError> {
    SupportPolygon::from_ground_projection(feet.iter().map(|(s, x)| (s, x)))
}

fn near(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn two_aligned_feet_give_the_enclosing_rectangle() {
    let poly = polygon_of(&feet(0.0)).unwrap();
    // The inner corners and the collinear outer ones at x = ±0.1 between the feet are not vertices.
    assert_eq!(poly.n_vertices(), 4);
    assert!(near(poly.area(), 0.2 * 0.28, 1e-15));
    assert!(near(poly.centroid()[0], 0.0, 1e-15) && near(poly.centroid()[1], 0.0, 1e-15));
    // Inside: the distance to the nearest edge.
    assert!(near(poly.signed_distance([0.0, 0.0]), 0.1, 1e-15));
    assert!(near(poly.signed_distance([0.05, 0.1]), 0.04, 1e-15));
    // On an edge and at a vertex.
    assert!(near(poly.signed_distance([0.1, 0.0]), 0.0, 1e-15));
    assert!(near(poly.signed_distance([-0.1, -0.14]), 0.0, 1e-15));
    // Outside: facing an edge, then beyond a corner (Euclidean, not the half-plane margin).
    assert!(near(poly.signed_distance([0.2, 0.0]), -0.1, 1e-15));
    assert!(near(
        poly.signed_distance([0.2, 0.24]),
        -(0.1f64.hypot(0.1)),
        1e-15
    ));
    assert!(near(poly.margin([0.2, 0.24]), -0.1, 1e-15));
    assert!(poly.contains([0.0, 0.139]) && !poly.contains([0.0, 0.141]));
}

#[test]
fn staggered_feet_give_a_hexagon() {
    let poly = polygon_of(&feet(0.1)).unwrap();
    assert_eq!(poly.n_vertices(), 6);
    // Bounding box 0.3 × 0.28 minus two 0.1 × 0.2 corner triangles.
    assert!(near(poly.area(), 0.084 - 0.02, 1e-15));
    let expected = [
        [0.0, -0.14],
        [0.2, -0.14],
        [0.2, -0.06],
        [0.1, 0.14],
        [-0.1, 0.14],
        [-0.1, 0.06],
    ];
    for v in expected {
        assert!(
            poly.vertices()
                .iter()
                .any(|w| near(w[0], v[0], 1e-15) && near(w[1], v[1], 1e-15)),
            "missing vertex {v:?}"
        );
    }
    // Counter-clockwise and strictly convex.
    let n = poly.n_vertices();
    for i in 0..n {
        let (a, b, c) = (
            poly.vertices()[i],
            poly.vertices()[(i + 1) % n],
            poly.vertices()[(i + 2) % n],
        );
        assert!((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) > 0.0);
    }
    // The centroid of the hexagon (area-weighted) differs from the vertex mean.
    let c = poly.centroid();
    assert!(poly.signed_distance(c) > 0.0);
    // Every sole corner is inside or on the boundary.
    for (s, x) in feet(0.1) {
        for p in s.points() {
            let w = x.act_point(*p);
            assert!(poly.signed_distance([w.x, w.y]) >= -1e-15);
        }
    }
}

#[test]
fn centroid_of_a_triangle_is_the_vertex_mean() {
    let poly = SupportPolygon::from_points(&[[0.0, 0.0], [3.0, 0.0], [0.0, 3.0], [1.0, 1.0]]).unwrap();
    assert_eq!(poly.n_vertices(), 3);
    assert!(near(poly.centroid()[0], 1.0, 1e-15) && near(poly.centroid()[1], 1.0, 1e-15));
    assert!(near(poly.area(), 4.5, 1e-15));
    // Inscribed-circle centre of the right triangle with legs 3: distance r = (3 + 3 − 3√2) / 2.
    let r = (6.0 - 3.0 * 2f64.sqrt()) / 2.0;
    assert!(near(poly.signed_distance([r, r]), r, 1e-14));
}

#[test]
fn h_representation_holds_the_half_planes_and_pads_with_trivial_rows() {
    let poly = polygon_of(&feet(0.1)).unwrap();
    let rows = 10;
    let mut a = Mat::<f64>::from_fn(rows, 2, |_, _| f64::NAN);
    let mut b = vec![f64::NAN; rows];
    assert_eq!(poly.h_representation_into(a.as_mut(), &mut b).unwrap(), 6);
    for i in 0..rows {
        let n = [a[(i, 0)], a[(i, 1)]];
        if i < 6 {
            assert!(near(n[0].hypot(n[1]), 1.0, 1e-15));
            // Vertex i and i + 1 lie on row i; every vertex satisfies every row.
            for (j, v) in poly.vertices().iter().enumerate() {
                let lhs = n[0] * v[0] + n[1] * v[1];
                if j == i || j == (i + 1) % 6 {
                    assert!(near(lhs, b[i], 1e-15));
                } else {
                    assert!(lhs < b[i]);
                }
            }
            // The centroid is strictly inside every half-plane.
            let c = poly.centroid();
            assert!(n[0] * c[0] + n[1] * c[1] < b[i]);
        } else {
            assert_eq!((n, b[i]), ([0.0, 0.0], 0.0));
        }
    }
    let mut small = Mat::<f64>::zeros(5, 2);
    assert!(matches!(
        poly.h_representation_into(small.as_mut(), &mut [0.0; 5]),
        Err(ContactError::WrongSize { .. })
    ));
    let mut a6 = Mat::<f64>::zeros(6, 2);
    assert!(matches!(
        poly.h_representation_into(a6.as_mut(), &mut [0.0; 7]),
        Err(ContactError::WrongSize { .. })
    ));
    let mut a3 = Mat::<f64>::zeros(6, 3);
    assert!(matches!(
        poly.h_representation_into(a3.as_mut(), &mut [0.0; 6]),
        Err(ContactError::WrongSize { .. })
    ));
}

#[test]
fn degenerate_point_sets_are_typed_errors() {
    assert_eq!(
        SupportPolygon::from_points(&[]).unwrap_err(),
        ContactError::EmptyPolygon
    );
    assert_eq!(
        SupportPolygon::from_points(&[[1.0, 2.0]]).unwrap_err(),
        ContactError::DegeneratePolygon { hull_points: 1 }
    );
    assert_eq!(
        SupportPolygon::from_points(&[[1.0, 2.0]; 5]).unwrap_err(),
        ContactError::DegeneratePolygon { hull_points: 1 }
    );
    assert_eq!(
        SupportPolygon::from_points(&[[0.0, 0.0], [1.0, 1.0], [0.5, 0.5], [2.0, 2.0], [1.0, 1.0]])
            .unwrap_err(),
        ContactError::DegeneratePolygon { hull_points: 2 }
    );
    // Collinear up to rounding noise.
    assert_eq!(
        SupportPolygon::from_points(&[[0.0, 0.0], [0.3, 0.1], [0.6, 0.2 + 1e-17], [0.9, 0.3]]).unwrap_err(),
        ContactError::DegeneratePolygon { hull_points: 2 }
    );
    assert!(matches!(
        SupportPolygon::from_points(&[[0.0, 0.0], [1.0, f64::NAN], [0.0, 1.0]]),
        Err(ContactError::NonFinite { .. })
    ));
    assert!(matches!(
        SupportPolygon::from_points(&[[-1e308, 0.0], [1e308, 0.0], [0.0, 1e308]]),
        Err(ContactError::NonFinite { .. })
    ));
    // A single foot on its edge: all corners project onto one line.
    let edge = ContactSurface::rectangle(0.1, 0.04, Se3::IDENTITY).unwrap();
    let on_edge = Se3::new(Mat3::rot_x(core::f64::consts::FRAC_PI_2), Vec3::ZERO);
    assert_eq!(
        SupportPolygon::from_ground_projection([(&edge, &on_edge)]).unwrap_err(),
        ContactError::DegeneratePolygon { hull_points: 2 }
    );
    assert_eq!(
        SupportPolygon::from_ground_projection(std::iter::empty()).unwrap_err(),
        ContactError::EmptyPolygon
    );
}

#[test]
fn failed_updates_leave_the_polygon_unchanged_and_updates_reuse_it() {
    let mut poly = polygon_of(&feet(0.0)).unwrap();
    let before = poly.vertices().to_vec();
    assert!(poly.update_from_points(&[[0.0, 0.0], [1.0, 0.0]]).is_err());
    assert!(poly.update_from_points(&[]).is_err());
    assert_eq!(poly.vertices(), &before[..]);
    assert!(near(poly.area(), 0.056, 1e-15));
    let f = feet(0.1);
    poly.update_from_ground_projection(f.iter().map(|(s, x)| (s, x)))
        .unwrap();
    assert_eq!(poly.n_vertices(), 6);
    poly.update_from_points(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
        .unwrap();
    assert_eq!(poly.n_vertices(), 4);
    assert!(near(poly.area(), 1.0, 1e-15));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The hull of random points contains all of them, its vertices are input points, and the signed distance
    /// is consistent with the margin (equal inside, larger in magnitude outside).
    #[test]
    fn hull_of_random_points_contains_them(seed in any::<u64>(), n in 3usize..60, scale in 0.01f64..10.0) {
        let mut rng = SplitMix64::new(seed);
        let pts: Vec<[f64; 2]> = (0..n).map(|_| [rng.range(-scale, scale), rng.range(-scale, scale)]).collect();
        let poly = match SupportPolygon::from_points(&pts) {
            Ok(p) => p,
            Err(e) => {
                // Only nearly collinear draws may fail, and only as degenerate.
                let degenerate = matches!(e, ContactError::DegeneratePolygon { .. });
                prop_assert!(degenerate, "unexpected error {:?}", e);
                return Ok(());
            }
        };
        let tol = 1e-12 * scale;
        for p in &pts {
            prop_assert!(poly.signed_distance(*p) >= -tol, "point outside its hull: {}", poly.signed_distance(*p));
        }
        for v in poly.vertices() {
            prop_assert!(pts.contains(v));
            prop_assert!(poly.signed_distance(*v).abs() <= tol);
        }
        prop_assert!(poly.area() > 0.0);
        prop_assert!(poly.signed_distance(poly.centroid()) > 0.0);
        for _ in 0..20 {
            let q = [rng.range(-2.0 * scale, 2.0 * scale), rng.range(-2.0 * scale, 2.0 * scale)];
            let (d, m) = (poly.signed_distance(q), poly.margin(q));
            if m >= 0.0 {
                prop_assert!((d - m).abs() <= tol);
            } else {
                prop_assert!(d <= m + tol);
            }
        }
    }
}

#[test]
fn corners_whose_x_differ_by_rounding_still_give_a_convex_polygon() {
    // Two soles whose heel (and toe) corners differ in x by a few ulps, as after forward kinematics.
    let e = 1e-16;
    for (dl, dr) in [(e, 0.0), (0.0, e), (-e, e), (e, -e)] {
        let pts = [
            [-0.1 + dl, 0.05],
            [0.1 - dr, 0.05],
            [0.1 + dr, 0.15],
            [-0.1 - dl, 0.15],
            [-0.1 + dr, -0.15],
            [0.1 + dl, -0.15],
            [0.1 - dl, -0.05],
            [-0.1 - dr, -0.05],
        ];
        let p = SupportPolygon::from_points(&pts).unwrap();
        let v = p.vertices();
        let n = v.len();
        for i in 0..n {
            let (a, b, c) = (v[i], v[(i + 1) % n], v[(i + 2) % n]);
            let turn = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            assert!(turn > 0.0, "not convex at vertex {i}: {v:?}");
        }
        assert!(near(p.area(), 0.2 * 0.3, 1e-12), "area {}", p.area());
        assert!(p.signed_distance([0.0, 0.0]) > 0.09);
    }
}
