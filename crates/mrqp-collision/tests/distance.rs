//! Distances against analytic values, normals, witness points, penetration, parry cross-checks, bad inputs.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

mod common;

use common::{RngExt, box_sdf, close, sdf, support};
use mrqp_collision::{CollisionError, Geometry, MAX_COORDINATE, Proximity, Shape, distance};
use mrqp_spatial::{Mat3, Se3, Vec3};
use mrqp_test_support::SplitMix64;
use proptest::prelude::*;

const ID: Se3 = Se3::IDENTITY;

fn at(p: Vec3) -> Se3 {
    Se3::from_translation(p)
}

/// The identities every result must satisfy: unit normal, `b − a = d n`.
fn check_consistent(p: &Proximity, tol: f64) {
    assert!(
        (p.normal.norm() - 1.0).abs() < 1e-12,
        "normal not unit: {:?}",
        p.normal
    );
    assert!(
        close(p.point_b - p.point_a, p.normal * p.distance, tol),
        "b − a ≠ d n: {p:?}"
    );
}

#[test]
fn sphere_sphere_matches_the_analytic_distance() {
    let mut rng = SplitMix64::new(1);
    for _ in 0..500 {
        let (ra, rb) = (rng.range(0.01, 0.5), rng.range(0.01, 0.5));
        let (la, lb) = (rng.placement(0.3), rng.placement(0.3));
        let (xa, xb) = (rng.placement(1.0), rng.placement(1.0));
        let a = Geometry::sphere(ra, la).unwrap();
        let b = Geometry::sphere(rb, lb).unwrap();
        let (ca, cb) = ((xa * la).translation, (xb * lb).translation);
        let n = (cb - ca).normalized();
        let p = distance(&a, &xa, &b, &xb).unwrap();
        assert!((p.distance - ((cb - ca).norm() - ra - rb)).abs() < 1e-14);
        assert!(close(p.normal, n, 1e-13));
        assert!(close(p.point_a, ca + n * ra, 1e-14) && close(p.point_b, cb - n * rb, 1e-14));
        check_consistent(&p, 1e-13);
    }
    // Overlapping spheres: negative distance, the same formulas.
    let a = Geometry::sphere(0.3, ID).unwrap();
    let b = Geometry::sphere(0.2, ID).unwrap();
    let p = distance(&a, &ID, &b, &at(Vec3::new(0.0, 0.4, 0.0))).unwrap();
    assert!((p.distance + 0.1).abs() < 1e-15);
    assert!(close(p.normal, Vec3::Y, 0.0));
    assert!(
        close(p.point_a, Vec3::new(0.0, 0.3, 0.0), 1e-15)
            && close(p.point_b, Vec3::new(0.0, 0.2, 0.0), 1e-15)
    );
    // Concentric spheres: any direction is a least-penetration direction; the depth is ra + rb.
    let p = distance(&a, &ID, &b, &ID).unwrap();
    assert!((p.distance + 0.5).abs() < 1e-15);
    check_consistent(&p, 1e-15);
}

#[test]
fn capsule_capsule_parallel() {
    // Axes along x, 0.5 apart along y, overlapping on x ∈ [0.5, 1].
    let a = Geometry::capsule(Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0), 0.1, ID).unwrap();
    let b = Geometry::capsule(Vec3::new(0.5, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0), 0.15, ID).unwrap();
    let xb = at(Vec3::new(0.0, 0.5, 0.0));
    let p = distance(&a, &ID, &b, &xb).unwrap();
    assert!((p.distance - 0.25).abs() < 1e-15);
    assert!(close(p.normal, Vec3::Y, 1e-15));
    assert!(
        (0.5..=1.0).contains(&p.point_a.x),
        "witness outside the overlap: {:?}",
        p.point_a
    );
    assert!(sdf(&a, &ID, p.point_a).abs() < 1e-15 && sdf(&b, &xb, p.point_b).abs() < 1e-15);
    check_consistent(&p, 1e-15);
    // Parallel and penetrating.
    let xb = at(Vec3::new(0.0, 0.2, 0.0));
    let p = distance(&a, &ID, &b, &xb).unwrap();
    assert!((p.distance + 0.05).abs() < 1e-15);
    assert!(close(p.normal, Vec3::Y, 1e-15));
    check_consistent(&p, 1e-15);
    // Collinear, end to end: the gap between the caps.
    let p = distance(&a, &ID, &b, &at(Vec3::new(1.0, 0.0, 0.0))).unwrap();
    assert!((p.distance - (0.5 - 0.25)).abs() < 1e-15);
    assert!(close(p.normal, Vec3::X, 1e-15));
    assert!(close(p.point_a, Vec3::new(1.1, 0.0, 0.0), 1e-15));
}

#[test]
fn capsule_capsule_skew_in_any_frame() {
    // A along x through the origin, B along y at height h: the common perpendicular is the z axis.
    let (ra, rb, h) = (0.05, 0.08, 0.4);
    let a = Geometry::capsule(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), ra, ID).unwrap();
    let b = Geometry::capsule(Vec3::new(0.0, -0.5, 0.0), Vec3::new(0.0, 0.7, 0.0), rb, ID).unwrap();
    let mut rng = SplitMix64::new(2);
    for i in 0..200 {
        // The same rigid motion of both links must not change the distance; the witnesses move with it.
        let x = if i == 0 { ID } else { rng.placement(2.0) };
        let xb = x * at(Vec3::new(0.0, 0.0, h));
        let p = distance(&a, &x, &b, &xb).unwrap();
        assert!((p.distance - (h - ra - rb)).abs() < 1e-14, "{}", p.distance);
        assert!(close(p.normal, x.rotation * Vec3::Z, 1e-14));
        assert!(close(p.point_a, x.act_point(Vec3::new(0.0, 0.0, ra)), 1e-14));
        assert!(close(p.point_b, x.act_point(Vec3::new(0.0, 0.0, h - rb)), 1e-14));
        check_consistent(&p, 1e-14);
    }
    // Skew with the closest point at an end of B: B from (0.3, 2, 0.4) to (0.3, 3, 0.4).
    let b_end = Geometry::capsule(Vec3::new(0.3, 2.0, 0.4), Vec3::new(0.3, 3.0, 0.4), rb, ID).unwrap();
    let p = distance(&a, &ID, &b_end, &ID).unwrap();
    assert!((p.distance - (2.0f64.hypot(0.4) - ra - rb)).abs() < 1e-14);
    // Crossing axes: the depth is ra + rb along the common perpendicular.
    let p = distance(&a, &ID, &b, &ID).unwrap();
    assert!((p.distance + ra + rb).abs() < 1e-15);
    assert!(close(p.normal, Vec3::Z, 1e-15) || close(p.normal, -Vec3::Z, 1e-15));
    check_consistent(&p, 1e-15);
}

#[test]
fn box_sphere_matches_the_analytic_distance_outside_and_inside() {
    let h = Vec3::new(0.3, 0.2, 0.1);
    let mut rng = SplitMix64::new(3);
    for _ in 0..500 {
        let lb = rng.placement(0.2);
        let xbox = rng.placement(1.0);
        let cube = Geometry::cuboid(h, lb).unwrap();
        let r = rng.range(0.01, 0.2);
        let sphere = Geometry::sphere(r, ID).unwrap();
        let world_from_box = xbox * lb;
        // Centres inside and outside the box.
        let c_box = Vec3::new(rng.range(-0.6, 0.6), rng.range(-0.5, 0.5), rng.range(-0.4, 0.4));
        let c = world_from_box.act_point(c_box);
        let expected = box_sdf(c_box, h) - r;
        let p = distance(&cube, &xbox, &sphere, &at(c)).unwrap();
        assert!(
            (p.distance - expected).abs() < 1e-12,
            "{} vs {expected} at {c_box:?}",
            p.distance
        );
        check_consistent(&p, 1e-12);
        // Witness points on the surfaces, the normal from the box to the sphere.
        assert!(sdf(&cube, &xbox, p.point_a).abs() < 1e-12);
        assert!(sdf(&sphere, &at(c), p.point_b).abs() < 1e-12);
        if box_sdf(c_box, h) > 1e-9 {
            let clamp = Vec3::new(
                c_box.x.clamp(-h.x, h.x),
                c_box.y.clamp(-h.y, h.y),
                c_box.z.clamp(-h.z, h.z),
            );
            assert!(close(p.point_a, world_from_box.act_point(clamp), 1e-12));
            assert!(close(
                p.normal,
                (c - world_from_box.act_point(clamp)).normalized(),
                1e-9
            ));
        } else {
            // Centre inside: the normal is the outward normal of the nearest face.
            let n_box = world_from_box.rotation.transpose_mul_vec(p.normal);
            assert!(
                (n_box.max_abs() - 1.0).abs() < 1e-9,
                "not a face normal: {n_box:?}"
            );
        }
    }
}

#[test]
fn penetrating_boxes_and_capsules() {
    let a = Geometry::cuboid(Vec3::new(0.5, 0.5, 0.5), ID).unwrap();
    let b = Geometry::cuboid(Vec3::new(0.2, 0.3, 0.4), ID).unwrap();
    // B overlaps A's +x face by 0.05.
    let p = distance(&a, &ID, &b, &at(Vec3::new(0.65, 0.05, -0.02))).unwrap();
    assert!((p.distance + 0.05).abs() < 1e-10, "{}", p.distance);
    assert!(close(p.normal, Vec3::X, 1e-9));
    check_consistent(&p, 1e-10);
    // Apart by 0.1 along −y, with rotations about y (faces stay parallel).
    let xb = Se3::new(Mat3::rot_y(0.7), Vec3::new(0.1, -0.9, 0.0));
    let p = distance(&a, &Se3::new(Mat3::rot_y(-0.3), Vec3::ZERO), &b, &xb).unwrap();
    assert!((p.distance - 0.1).abs() < 1e-10);
    assert!(close(p.normal, -Vec3::Y, 1e-9));
    // A capsule lying across the box top, sunk by 0.03.
    let c = Geometry::capsule(Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0), 0.1, ID).unwrap();
    let p = distance(&a, &ID, &c, &at(Vec3::new(0.0, 0.2, 0.57))).unwrap();
    assert!((p.distance + 0.03).abs() < 1e-10, "{}", p.distance);
    assert!(close(p.normal, Vec3::Z, 1e-9));
    check_consistent(&p, 1e-10);
    // The same capsule's axis inside the box: depth = distance of the axis to the top face + radius.
    let p = distance(&a, &ID, &c, &at(Vec3::new(0.0, 0.0, 0.3))).unwrap();
    assert!((p.distance + 0.3).abs() < 1e-10, "{}", p.distance);
    assert!(close(p.normal, Vec3::Z, 1e-9));
    // A capsule crossing another one (penetration through the axes).
    let d = Geometry::capsule(Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0), 0.05, ID).unwrap();
    let p = distance(&c, &at(Vec3::new(0.0, 0.0, 0.02)), &d, &ID).unwrap();
    assert!((p.distance + 0.13).abs() < 1e-14, "{}", p.distance);
    assert!(close(p.normal, -Vec3::Z, 1e-14));
    check_consistent(&p, 1e-14);
}

#[test]
fn swapping_a_and_b_flips_the_normal_and_the_witnesses() {
    let mut rng = SplitMix64::new(4);
    for _ in 0..300 {
        let (a, b) = (rng.geometry(), rng.geometry());
        let (xa, xb) = (rng.placement(0.6), rng.placement(0.6));
        let ab = distance(&a, &xa, &b, &xb).unwrap();
        let ba = distance(&b, &xb, &a, &xa).unwrap();
        assert!(
            (ab.distance - ba.distance).abs() < 1e-9,
            "{} vs {}",
            ab.distance,
            ba.distance
        );
        // Apart, the closest-point direction is unique (the witness points need not be).
        if ab.distance > 1e-6 {
            assert!(close(ab.normal, -ba.normal, 1e-6));
        }
        check_consistent(&ab, 1e-9);
        check_consistent(&ba, 1e-9);
        // Witness points lie on the surfaces (apart or penetrating).
        assert!(
            sdf(&a, &xa, ab.point_a).abs() < 1e-9,
            "{}",
            sdf(&a, &xa, ab.point_a)
        );
        assert!(
            sdf(&b, &xb, ab.point_b).abs() < 1e-9,
            "{}",
            sdf(&b, &xb, ab.point_b)
        );
    }
}

/// The distance computed by parry's public queries on its own shapes, placed as ours: an independent path.
///
/// With `cores = true`, capsules are parry segments and the radius is subtracted afterwards (parry's
/// segment–segment, ball and box queries are exact when apart); otherwise capsules are parry capsules, on which
/// its GJK and EPA run on the curved surface and stop at a tolerance.
fn parry_distance(g: &Geometry, x: &Se3, h: &Geometry, y: &Se3, cores: bool) -> f64 {
    use parry3d_f64::math::{Pose, Rotation, Vector};
    use parry3d_f64::shape::{Ball, Capsule, Cuboid, Segment, SharedShape};
    let pose = |x: Se3| {
        let q = mrqp_spatial::Quat::from_rotation(&x.rotation);
        let t = x.translation;
        Pose::from_parts(
            Vector::new(t.x, t.y, t.z),
            Rotation::from_xyzw(q.x, q.y, q.z, q.w),
        )
    };
    let v = |p: Vec3| Vector::new(p.x, p.y, p.z);
    let shape = |g: &Geometry| -> (SharedShape, f64) {
        match g.shape() {
            Shape::Sphere { radius } => (SharedShape::new(Ball::new(*radius)), 0.0),
            Shape::Capsule { a, b, radius } if cores => {
                (SharedShape::new(Segment::new(v(*a), v(*b))), *radius)
            }
            Shape::Capsule { a, b, radius } => (SharedShape::new(Capsule::new(v(*a), v(*b), *radius)), 0.0),
            Shape::Cuboid { half_extents } => (SharedShape::new(Cuboid::new(v(*half_extents))), 0.0),
            Shape::ConvexHull { .. } => unreachable!(),
        }
    };
    let ((sa, ra), (sb, rb)) = (shape(g), shape(h));
    let (pa, pb) = (
        pose(*x * *g.link_from_geometry()),
        pose(*y * *h.link_from_geometry()),
    );
    let d = match parry3d_f64::query::contact(&pa, &*sa.0, &pb, &*sb.0, 1e3).unwrap() {
        Some(c) => c.dist,
        None => f64::INFINITY,
    };
    d - ra - rb
}

#[test]
fn agrees_with_parry_when_apart() {
    let mut rng = SplitMix64::new(5);
    let mut compared = 0;
    let mut worst_curved = 0.0f64;
    while compared < 500 {
        let (a, b) = (rng.geometry(), rng.geometry());
        let (xa, xb) = (rng.placement(0.8), rng.placement(0.8));
        let ours = distance(&a, &xa, &b, &xb).unwrap().distance;
        let cores = parry_distance(&a, &xa, &b, &xb, true);
        if ours <= 1e-3 || cores <= 1e-3 {
            continue;
        }
        assert!(
            (ours - cores).abs() < 1e-9,
            "ours {ours} vs parry {cores}: {:?} {:?}",
            a.shape(),
            b.shape()
        );
        // parry's GJK on the curved capsule surface converges from above, to a relative tolerance.
        let curved = parry_distance(&a, &xa, &b, &xb, false);
        assert!(
            curved >= ours - 1e-9 && curved - ours < 1e-4 * ours,
            "ours {ours} vs curved parry {curved}"
        );
        worst_curved = worst_curved.max((curved - ours) / ours);
        compared += 1;
    }
    assert!(
        worst_curved > 0.0,
        "the curved comparison should see GJK's tolerance at least once"
    );
}

#[test]
fn agrees_with_parry_when_penetrating() {
    let mut rng = SplitMix64::new(6);
    let mut compared = 0;
    while compared < 300 {
        let (a, b) = (rng.geometry(), rng.geometry());
        let (xa, xb) = (rng.placement(0.3), rng.placement(0.3));
        let ours = distance(&a, &xa, &b, &xb).unwrap().distance;
        if ours >= -1e-3 {
            continue;
        }
        // EPA on parry's curved capsules stops at a tolerance (seen up to ~4e-8 m here); ours is exact for
        // rounded segments and the separating axes of polytope cores.
        let curved = parry_distance(&a, &xa, &b, &xb, false);
        assert!(
            (ours - curved).abs() < 1e-6,
            "ours {ours} vs parry {curved}: {:?} {:?}",
            a.shape(),
            b.shape()
        );
        compared += 1;
    }
}

/// Checks that the proximity of a penetrating pair is the least translation that separates, against the
/// geometries' support functions: the overlap `h_A(u) + h_B(−u)` along the returned normal is the depth, moving
/// B by it (plus 1 µm) leaves a 1 µm gap (so the true depth is not larger), and no direction of a dense sphere,
/// refined by descent, overlaps less (so it is not smaller). Returns false for a pair that is not penetrating.
fn check_least_penetration(a: &Geometry, xa: &Se3, b: &Geometry, xb: &Se3, label: &str) -> bool {
    let overlap = |u: Vec3| {
        let u = u.normalized();
        support(a, xa, u) + support(b, xb, -u)
    };
    let p = distance(a, xa, b, xb).unwrap();
    if p.distance >= -1e-4 {
        return false;
    }
    let depth = -p.distance;
    let along = overlap(p.normal);
    assert!(
        (along - depth).abs() < 1e-9,
        "{label}: overlap {along} along n, depth {depth}"
    );
    let mut moved = *xb;
    moved.translation += p.normal * (depth + 1e-6);
    let gap = distance(a, xa, b, &moved).unwrap().distance;
    assert!(
        (gap - 1e-6).abs() < 1e-9,
        "{label}: moved by the depth, the gap is {gap}"
    );
    // Least over directions: a Fibonacci sphere, then coordinate descent from its best direction.
    let count = 20_000;
    let mut best = (f64::INFINITY, Vec3::Z);
    for i in 0..count {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / count as f64;
        let phi = i as f64 * core::f64::consts::PI * (3.0 - 5.0_f64.sqrt());
        let r = (1.0 - z * z).sqrt();
        let u = Vec3::new(r * phi.cos(), r * phi.sin(), z);
        let o = overlap(u);
        if o < best.0 {
            best = (o, u);
        }
    }
    let mut step = 0.02;
    while step > 1e-9 {
        let mut improved = false;
        for e in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
            let u = (best.1 + e * step).normalized();
            let o = overlap(u);
            if o < best.0 {
                best = (o, u);
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    // (The descent may stop above the least overlap at a kink; along n the overlap is the depth already.)
    assert!(
        best.0 >= depth - 1e-9,
        "{label}: a direction overlaps by {}, less than the depth {depth}",
        best.0
    );
    true
}

/// The penetration depth of spheres, capsules and boxes is the least separating translation
/// ([`check_least_penetration`]). The first pair is the capsule in a box on which EPA reported 0.096 m for a
/// depth of 0.148 m, in some placements only.
#[test]
fn penetration_depth_is_the_least_separating_translation() {
    let mut seeds = vec![17_202_986_483_489_723_049_u64];
    let mut rng = SplitMix64::new(11);
    seeds.extend((0..3000).map(|_| rng.next_u64()));
    let mut compared = 0;
    for seed in seeds {
        let mut rng = SplitMix64::new(seed);
        let (a, b) = (rng.geometry(), rng.geometry());
        let (xa, xb) = (rng.placement(0.5), rng.placement(0.5));
        compared += usize::from(check_least_penetration(&a, &xa, &b, &xb, &format!("seed {seed}")));
    }
    assert!(compared > 100, "only {compared} penetrating pairs drawn");
}

/// The same for convex hulls, against each other and against boxes and capsules: small hulls (every edge pair
/// an axis) and large ones (over `MAX_EDGE_PAIRS` edge pairs between two of them).
#[test]
fn penetration_depth_of_hulls_is_the_least_separating_translation() {
    let mut rng = SplitMix64::new(12);
    let hull = |rng: &mut SplitMix64, points: usize| {
        let scale = Vec3::new(
            rng.range(0.05, 0.25),
            rng.range(0.05, 0.25),
            rng.range(0.05, 0.25),
        );
        let pts: Vec<Vec3> = (0..points)
            .map(|_| {
                let u = rng.unit();
                Vec3::new(u.x * scale.x, u.y * scale.y, u.z * scale.z)
            })
            .collect();
        Geometry::convex_hull(&pts, rng.placement(0.1)).unwrap()
    };
    for points in [12, 150] {
        let mut compared = 0;
        for trial in 0..500 {
            let a = hull(&mut rng, points);
            let b = if trial % 2 == 0 {
                hull(&mut rng, points)
            } else {
                rng.geometry()
            };
            let (xa, xb) = (rng.placement(0.2), rng.placement(0.2));
            let label = format!("{points}-point hulls, trial {trial}");
            compared += usize::from(check_least_penetration(&a, &xa, &b, &xb, &label));
        }
        assert!(
            compared > 100,
            "{points}-point hulls: only {compared} penetrating pairs drawn"
        );
    }
}

#[test]
fn convex_hulls() {
    // The hull of a box's corners (plus interior points) behaves as the box.
    let h = Vec3::new(0.3, 0.2, 0.1);
    let mut pts = Vec::new();
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                pts.push(Vec3::new(sx * h.x, sy * h.y, sz * h.z));
            }
        }
    }
    pts.push(Vec3::new(0.1, 0.0, 0.05));
    pts.push(Vec3::ZERO);
    let hull = Geometry::convex_hull(&pts, ID).unwrap();
    match hull.shape() {
        Shape::ConvexHull { vertices } => assert_eq!(vertices.len(), 8),
        other => panic!("{other:?}"),
    }
    let cube = Geometry::cuboid(h, ID).unwrap();
    let mut rng = SplitMix64::new(6);
    for _ in 0..200 {
        let s = Geometry::sphere(rng.range(0.01, 0.1), ID).unwrap();
        let x = at(rng.vec3(0.6));
        let (dh, dc) = (
            distance(&hull, &ID, &s, &x).unwrap(),
            distance(&cube, &ID, &s, &x).unwrap(),
        );
        assert!(
            (dh.distance - dc.distance).abs() < 1e-10,
            "{} vs {}",
            dh.distance,
            dc.distance
        );
        check_consistent(&dh, 1e-10);
    }
    // A tetrahedron and a point-like sphere above its slanted face x + y + z = 1.
    let tet = [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    let t = Geometry::convex_hull(&tet, ID).unwrap();
    let s = Geometry::sphere(0.01, ID).unwrap();
    let c = Vec3::new(1.0, 1.0, 1.0) * (1.0 / 3.0) + Vec3::new(1.0, 1.0, 1.0).normalized() * 0.5;
    let p = distance(&t, &ID, &s, &at(c)).unwrap();
    assert!((p.distance - 0.49).abs() < 1e-10);
    assert!(close(p.normal, Vec3::new(1.0, 1.0, 1.0).normalized(), 1e-9));
}

#[test]
fn invalid_geometries_are_typed_errors() {
    for r in [-0.1, 0.0, f64::NAN, f64::INFINITY, -f64::INFINITY] {
        assert!(
            matches!(Geometry::sphere(r, ID), Err(CollisionError::InvalidRadius { .. })),
            "sphere {r}"
        );
        assert!(
            matches!(
                Geometry::capsule(Vec3::ZERO, Vec3::X, r, ID),
                Err(CollisionError::InvalidRadius { .. })
            ),
            "capsule {r}"
        );
    }
    assert!(matches!(
        Geometry::sphere(2.0 * MAX_COORDINATE, ID),
        Err(CollisionError::OutOfRange { .. })
    ));
    assert!(matches!(
        Geometry::capsule(Vec3::new(f64::NAN, 0.0, 0.0), Vec3::X, 0.1, ID),
        Err(CollisionError::NonFinite { .. })
    ));
    assert!(matches!(
        Geometry::capsule(Vec3::ZERO, Vec3::new(0.0, 1e7, 0.0), 0.1, ID),
        Err(CollisionError::OutOfRange { .. })
    ));
    for h in [
        Vec3::new(-0.1, 0.1, 0.1),
        Vec3::new(0.1, 0.0, 0.1),
        Vec3::new(0.1, 0.1, f64::NAN),
    ] {
        assert!(matches!(
            Geometry::cuboid(h, ID),
            Err(CollisionError::InvalidHalfExtents { .. })
        ));
    }
    assert!(matches!(
        Geometry::convex_hull(&[Vec3::ZERO, Vec3::X, Vec3::Y], ID),
        Err(CollisionError::DegenerateHull { .. })
    ));
    let coplanar = [
        Vec3::ZERO,
        Vec3::X,
        Vec3::Y,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(0.5, 0.2, 1e-13),
    ];
    assert!(matches!(
        Geometry::convex_hull(&coplanar, ID),
        Err(CollisionError::DegenerateHull { .. })
    ));
    let collinear = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0, Vec3::X * 3.0];
    assert!(matches!(
        Geometry::convex_hull(&collinear, ID),
        Err(CollisionError::DegenerateHull { .. })
    ));
    assert!(matches!(
        Geometry::convex_hull(&[Vec3::ZERO; 6], ID),
        Err(CollisionError::DegenerateHull { .. })
    ));
    assert!(matches!(
        Geometry::convex_hull(
            &[Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(0.0, 0.0, f64::INFINITY)],
            ID
        ),
        Err(CollisionError::NonFinite { .. })
    ));
    let sheared = Se3::new(
        Mat3::from_rows([[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        Vec3::ZERO,
    );
    assert!(matches!(
        Geometry::sphere(0.1, sheared),
        Err(CollisionError::InvalidPlacement { .. })
    ));
}

#[test]
fn invalid_placements_are_typed_errors() {
    let s = Geometry::sphere(0.1, ID).unwrap();
    let b = Geometry::cuboid(Vec3::new(0.1, 0.1, 0.1), ID).unwrap();
    let mut nan = ID;
    nan.translation.y = f64::NAN;
    let mut nan_rot = ID;
    nan_rot.rotation.m[0][2] = f64::NAN;
    let scaled = Se3::new(Mat3::IDENTITY * 1.1, Vec3::ZERO);
    let mirrored = Se3::new(Mat3::diag(Vec3::new(-1.0, 1.0, 1.0)), Vec3::ZERO);
    let far = at(Vec3::new(0.0, 0.0, 1e7));
    for (g, h) in [(&s, &s), (&s, &b), (&b, &b)] {
        assert!(matches!(
            distance(g, &nan, h, &ID),
            Err(CollisionError::NonFinite { .. })
        ));
        assert!(matches!(
            distance(g, &ID, h, &nan_rot),
            Err(CollisionError::NonFinite { .. })
        ));
        assert!(matches!(
            distance(g, &scaled, h, &ID),
            Err(CollisionError::InvalidPlacement { .. })
        ));
        assert!(matches!(
            distance(g, &ID, h, &mirrored),
            Err(CollisionError::InvalidPlacement { .. })
        ));
        assert!(matches!(
            distance(g, &far, h, &ID),
            Err(CollisionError::OutOfRange { .. })
        ));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Random pairs of spheres, capsules and boxes: finite results, unit normals, `b − a = d n`, witnesses on
    /// the surfaces, and the distance invariant under a common rigid motion.
    #[test]
    fn results_are_consistent_for_random_pairs(seed in any::<u64>()) {
        let mut rng = SplitMix64::new(seed);
        let (a, b) = (rng.geometry(), rng.geometry());
        let (xa, xb) = (rng.placement(0.5), rng.placement(0.5));
        let p = distance(&a, &xa, &b, &xb).unwrap();
        prop_assert!(p.distance.is_finite());
        prop_assert!((p.normal.norm() - 1.0).abs() < 1e-12);
        prop_assert!(close(p.point_b - p.point_a, p.normal * p.distance, 1e-9));
        prop_assert!(sdf(&a, &xa, p.point_a).abs() < 1e-9);
        prop_assert!(sdf(&b, &xb, p.point_b).abs() < 1e-9);
        let m = rng.placement(3.0);
        let q = distance(&a, &(m * xa), &b, &(m * xb)).unwrap();
        prop_assert!((q.distance - p.distance).abs() < 1e-9, "{} vs {}", q.distance, p.distance);
    }
}
