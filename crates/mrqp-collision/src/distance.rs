//! [`distance`]: signed distance, witness points and normal between two placed geometries.

use mrqp_spatial::{Se3, Vec3};

use crate::bridge::Solver;
use crate::geometry::check_placement;
use crate::{CollisionError, Geometry};

/// The proximity of two geometries A and B, in the world frame.
///
/// * `distance` (m): the signed distance, positive when apart, negative when penetrating (minus the
///   penetration depth: the length of the shortest translation of B along `normal` that separates them).
/// * `point_a`, `point_b` (m): witness points on the surfaces of A and B. Apart, they are the closest points,
///   and `point_b − point_a = distance · normal`; penetrating, `point_a` is the point of A deepest inside B
///   and `point_b` the point of B deepest inside A, and the same identity holds with a negative distance.
/// * `normal`: unit vector from A towards B (the direction in which B should move away from A).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Proximity {
    /// Signed distance (m).
    pub distance: f64,
    /// Witness point on A's surface, world frame (m).
    pub point_a: Vec3,
    /// Witness point on B's surface, world frame (m).
    pub point_b: Vec3,
    /// Unit normal from A to B, world frame.
    pub normal: Vec3,
}

impl Default for Proximity {
    /// Infinitely far apart, witness points at the origin, normal +z: the value of a pair not yet computed.
    fn default() -> Self {
        Proximity {
            distance: f64::INFINITY,
            point_a: Vec3::ZERO,
            point_b: Vec3::ZERO,
            normal: Vec3::Z,
        }
    }
}

/// Preallocated state of the distance queries (the GJK simplex, and the EPA polytope used only for two large
/// hulls). [`distance_with`] reuses it: after the first penetrating query of a given complexity, queries do not
/// allocate.
#[derive(Debug)]
pub struct DistanceWorkspace {
    solver: Solver,
}

impl DistanceWorkspace {
    /// A fresh workspace (allocates nothing until a penetrating box or hull query needs it).
    pub fn new() -> Self {
        DistanceWorkspace {
            solver: Solver::new(),
        }
    }
}

impl Default for DistanceWorkspace {
    fn default() -> Self {
        DistanceWorkspace::new()
    }
}

/// The proximity of `geom_a` on a link placed at `world_from_a` and `geom_b` on a link placed at
/// `world_from_b` (link placements in the world; each geometry's own `link_from_geometry` is applied here).
///
/// Sphere and capsule pairs have closed forms (exact to rounding); pairs involving a box or a convex hull use
/// GJK (apart) and the separating-axis theorem (penetrating) on the convex cores, then inflate by the radii.
/// This convenience creates a workspace per call; the per-tick path should use [`distance_with`].
///
/// Errors: [`CollisionError::NonFinite`], [`CollisionError::OutOfRange`] and [`CollisionError::InvalidPlacement`]
/// for bad placements; [`CollisionError::QueryFailed`] if the penetration depth cannot be computed.
pub fn distance(
    geom_a: &Geometry,
    world_from_a: &Se3,
    geom_b: &Geometry,
    world_from_b: &Se3,
) -> Result<Proximity, CollisionError> {
    distance_with(
        &mut DistanceWorkspace::new(),
        geom_a,
        world_from_a,
        geom_b,
        world_from_b,
    )
}

/// [`distance`] with a reusable workspace.
pub fn distance_with(
    workspace: &mut DistanceWorkspace,
    geom_a: &Geometry,
    world_from_a: &Se3,
    geom_b: &Geometry,
    world_from_b: &Se3,
) -> Result<Proximity, CollisionError> {
    check_placement(world_from_a, "world_from_a")?;
    check_placement(world_from_b, "world_from_b")?;
    let world_from_ga = *world_from_a * *geom_a.link_from_geometry();
    let world_from_gb = *world_from_b * *geom_b.link_from_geometry();

    let (core_a, core_b, normal, core_distance) =
        if geom_a.is_rounded_segment() && geom_b.is_rounded_segment() {
            let (a0, a1) = geom_a.segment();
            let (b0, b1) = geom_b.segment();
            rounded_segments(
                world_from_ga.act_point(a0),
                world_from_ga.act_point(a1),
                world_from_gb.act_point(b0),
                world_from_gb.act_point(b1),
            )
        } else {
            let ga_from_gb = world_from_ga.inv_mul(&world_from_gb);
            let (p1, p2, n, d) = workspace
                .solver
                .closest_points(&geom_a.core, &ga_from_gb, &geom_b.core)?;
            (
                world_from_ga.act_point(p1),
                world_from_ga.act_point(p2),
                world_from_ga.rotation * n,
                d,
            )
        };
    let (ra, rb) = (geom_a.radius, geom_b.radius);
    Ok(Proximity {
        distance: core_distance - ra - rb,
        point_a: core_a + normal * ra,
        point_b: core_b - normal * rb,
        normal,
    })
}

/// Closest points `(c_a, c_b)` of the segments `[a0, a1]`, `[b0, b1]` (either may be a point), the unit normal
/// from A to B, and their distance.
///
/// When the segments touch or cross (distance below `1e-12` m) the direction `c_b − c_a` is undefined; the
/// normal is then, in this order: the common perpendicular of two non-parallel segments, oriented from A's
/// midpoint towards B's; the component of the midpoint offset perpendicular to the segment(s); any
/// perpendicular to the segment; `+z` for two coincident points. Each is a direction of least penetration.
fn rounded_segments(a0: Vec3, a1: Vec3, b0: Vec3, b1: Vec3) -> (Vec3, Vec3, Vec3, f64) {
    let (ca, cb) = closest_points_segments(a0, a1, b0, b1);
    let gap = cb - ca;
    let d = gap.norm();
    if d > 1e-12 {
        return (ca, cb, gap * (1.0 / d), d);
    }
    let (da, db) = (a1 - a0, b1 - b0);
    let offset = (b0 + b1) * 0.5 - (a0 + a1) * 0.5;
    let oriented = |n: Vec3| if n.dot(offset) < 0.0 { -n } else { n };
    let perp = da.cross(db);
    if perp.norm() > 1e-12 * (1.0 + da.norm() * db.norm()) {
        return (ca, cb, oriented(perp.normalized()), d);
    }
    // Parallel segments, or a point and a segment, or two points: use the longer direction.
    let axis = if da.norm_squared() >= db.norm_squared() {
        da
    } else {
        db
    };
    let axis = axis.normalized();
    let across = offset - axis * offset.dot(axis);
    if across.norm() > 1e-12 {
        return (ca, cb, across.normalized(), d);
    }
    if axis.norm() == 0.0 {
        return (ca, cb, Vec3::Z, d);
    }
    // Any unit vector perpendicular to the axis: cross with the coordinate axis it is least aligned with.
    let pick = if axis.x.abs() <= axis.y.abs() && axis.x.abs() <= axis.z.abs() {
        Vec3::X
    } else if axis.y.abs() <= axis.z.abs() {
        Vec3::Y
    } else {
        Vec3::Z
    };
    (ca, cb, axis.cross(pick).normalized(), d)
}

/// Closest points of the segments `[p1, q1]` and `[p2, q2]` (Ericson, Real-Time Collision Detection, §5.1.9),
/// with degenerate (point) segments and parallel segments handled.
fn closest_points_segments(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> (Vec3, Vec3) {
    const EPS: f64 = 1e-24; // Squared length (m²) below which a segment is a point.
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let (s, t) = if a <= EPS && e <= EPS {
        (0.0, 0.0)
    } else if a <= EPS {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            // Parallel segments (denominator ~ 0): any s works, start from s = 0.
            let s = if denom > 1e-14 * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t = (b * s + f) / e;
            if t < 0.0 {
                ((-c / a).clamp(0.0, 1.0), 0.0)
            } else if t > 1.0 {
                (((b - c) / a).clamp(0.0, 1.0), 1.0)
            } else {
                (s, t)
            }
        }
    };
    (p1 + d1 * s, p2 + d2 * t)
}
