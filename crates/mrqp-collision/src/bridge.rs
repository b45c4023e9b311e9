//! The only module that names parry types: conversions from and to `mrqp-spatial`, polytope cores, and the
//! GJK/EPA query between two cores.

use mrqp_spatial::{Quat, Se3, Vec3};
use parry3d_f64::math::{Pose, Rotation, Vector};
use parry3d_f64::query::epa::EPA;
use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
use parry3d_f64::shape::{ConvexPolyhedron, Cuboid, SupportMap};

use crate::CollisionError;

#[inline]
fn to_vector(v: Vec3) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

#[inline]
fn from_vector(v: Vector) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

fn to_pose(x: &Se3) -> Pose {
    let q = Quat::from_rotation(&x.rotation).normalized();
    Pose::from_parts(to_vector(x.translation), Rotation::from_xyzw(q.x, q.y, q.z, q.w))
}

/// The convex core of a geometry, seen by GJK: a geometry is its core inflated by its radius.
#[derive(Clone, Debug)]
pub(crate) enum Core {
    /// A point at the geometry origin (sphere).
    Point,
    /// The segment `a b` (capsule).
    Segment(Vector, Vector),
    /// A box centred at the geometry origin.
    Cuboid(Cuboid),
    /// A convex polyhedron.
    Hull(ConvexPolyhedron),
}

impl SupportMap for Core {
    fn local_support_point(&self, dir: Vector) -> Vector {
        match self {
            Core::Point => Vector::ZERO,
            Core::Segment(a, b) => {
                if a.dot(dir) >= b.dot(dir) {
                    *a
                } else {
                    *b
                }
            }
            Core::Cuboid(c) => c.local_support_point(dir),
            Core::Hull(h) => h.local_support_point(dir),
        }
    }
}

/// Edge pairs of two cores above which the separating-axis search leaves out the edge–edge axes (two large
/// hulls: `E_a · E_b` cross products, each with two support queries over every vertex).
pub(crate) const MAX_EDGE_PAIRS: usize = 4096;

impl Core {
    /// Calls `f` with the outward face normals (unit, up to sign) of the core, in its own frame: the three axes
    /// of a box, each face of a hull, none for a point or a segment.
    fn for_each_face_axis(&self, mut f: impl FnMut(Vec3)) {
        match self {
            Core::Point | Core::Segment(..) => {}
            Core::Cuboid(_) => [Vec3::X, Vec3::Y, Vec3::Z].into_iter().for_each(f),
            Core::Hull(h) => h.faces().iter().for_each(|face| f(from_vector(face.normal))),
        }
    }

    /// Calls `f` with the edge directions of the core (not normalised, up to sign), in its own frame: one for a
    /// segment, three for a box, each edge of a hull.
    fn for_each_edge_axis(&self, mut f: impl FnMut(Vec3)) {
        match self {
            Core::Point => {}
            Core::Segment(a, b) => f(from_vector(*b - *a)),
            Core::Cuboid(_) => [Vec3::X, Vec3::Y, Vec3::Z].into_iter().for_each(f),
            Core::Hull(h) => h.edges().iter().for_each(|edge| f(from_vector(edge.dir))),
        }
    }

    /// The number of edge directions [`Core::for_each_edge_axis`] yields.
    fn edge_count(&self) -> usize {
        match self {
            Core::Point => 0,
            Core::Segment(..) => 1,
            Core::Cuboid(_) => 3,
            Core::Hull(h) => h.edges().len(),
        }
    }

    /// `h(u) = max_{x ∈ core} u·x`, the support function along `u` (core frame).
    fn support_value(&self, u: Vec3) -> f64 {
        u.dot(from_vector(self.local_support_point(to_vector(u))))
    }

    pub(crate) fn point() -> Core {
        Core::Point
    }

    pub(crate) fn segment(a: Vec3, b: Vec3) -> Core {
        Core::Segment(to_vector(a), to_vector(b))
    }

    pub(crate) fn cuboid(half_extents: Vec3) -> Core {
        Core::Cuboid(Cuboid::new(to_vector(half_extents)))
    }

    /// The convex hull of `points` (already checked: at least 4, finite, not coplanar).
    pub(crate) fn hull(points: &[Vec3]) -> Result<Core, CollisionError> {
        let pts: Vec<Vector> = points.iter().map(|p| to_vector(*p)).collect();
        let hull =
            guarded(|| ConvexPolyhedron::from_convex_hull(&pts)).ok_or(CollisionError::DegenerateHull {
                reason: "the convex hull computation failed",
            })?;
        Ok(Core::Hull(hull))
    }

    /// The hull's vertices (for a hull core), in the geometry frame.
    pub(crate) fn hull_vertices(&self) -> Vec<Vec3> {
        match self {
            Core::Hull(h) => h.points().iter().map(|p| from_vector(*p)).collect(),
            _ => Vec::new(),
        }
    }
}

/// Preallocated state of the GJK/EPA queries.
pub(crate) struct Solver {
    simplex: VoronoiSimplex,
    epa: EPA,
}

impl core::fmt::Debug for Solver {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Solver").finish_non_exhaustive()
    }
}

impl Solver {
    pub(crate) fn new() -> Self {
        Solver {
            simplex: VoronoiSimplex::new(),
            epa: EPA::new(),
        }
    }

    /// Closest points of two cores and the unit normal from core 1 to core 2, all in core 1's frame, and the
    /// signed distance of the cores (negative when they overlap: minus the penetration depth).
    ///
    /// `one_from_two`: the placement of core 2's frame in core 1's frame.
    pub(crate) fn closest_points(
        &mut self,
        core1: &Core,
        one_from_two: &Se3,
        core2: &Core,
    ) -> Result<(Vec3, Vec3, Vec3, f64), CollisionError> {
        let pos12 = to_pose(one_from_two);
        let Solver { simplex, epa } = self;
        let failed = || CollisionError::QueryFailed {
            reason: "GJK did not converge",
        };
        let apart = guarded(|| {
            let dir = pos12.translation.try_normalize().unwrap_or(Vector::X);
            simplex.reset(CsoPoint::from_shapes(&pos12, core1, core2, dir));
            match gjk::closest_points(&pos12, core1, core2, f64::MAX, true, simplex) {
                GJKResult::ClosestPoints(p1, p2, _) => Some(Some((p1, p2))),
                GJKResult::Intersection => Some(None),
                GJKResult::Proximity(_) | GJKResult::NoIntersection(_) => None,
            }
        })
        .ok_or_else(failed)?;
        if let Some((p1, p2)) = apart {
            let (p1, p2) = (from_vector(p1), from_vector(p2));
            let gap = p2 - p1;
            let d = gap.norm();
            if d > 0.0 {
                return Ok((p1, p2, gap * (1.0 / d), d));
            }
        }
        // Overlapping cores. EPA is kept only as a candidate for hull pairs whose edge–edge axes are too many.
        let exhaustive = core1.edge_count() * core2.edge_count() <= MAX_EDGE_PAIRS;
        let epa_normal = if exhaustive {
            None
        } else {
            guarded(|| {
                epa.closest_points(&pos12, core1, core2, simplex)
                    .map(|(_, _, n)| from_vector(n))
            })
        };
        let (n, depth) = least_penetration(core1, one_from_two, core2, exhaustive, epa_normal).ok_or(
            CollisionError::QueryFailed {
                reason: "no separating-axis candidate",
            },
        )?;
        // Witness points: move core 2 along n until the cores are `margin` apart; the closest points of that
        // configuration, with core 2's moved back, lie on the deepest features, `p2 − p1 = −depth n`.
        let margin = depth.max(1e-3);
        let mut moved = *one_from_two;
        moved.translation += n * (depth + margin);
        let pos_moved = to_pose(&moved);
        let witness = guarded(|| {
            simplex.reset(CsoPoint::from_shapes(&pos_moved, core1, core2, to_vector(n)));
            match gjk::closest_points(&pos_moved, core1, core2, f64::MAX, true, simplex) {
                GJKResult::ClosestPoints(p1, p2, _) => Some((p1, p2)),
                _ => None,
            }
        })
        .ok_or_else(failed)?;
        let p1 = from_vector(witness.0);
        let p2 = from_vector(witness.1) - n * (depth + margin);
        Ok((p1, p2, n, -depth))
    }
}

/// The penetration depth of two overlapping convex cores and its direction, by the separating-axis theorem:
///
/// ```text
/// depth = min_u  h₁(u) + h₂(−u)     over unit candidate axes u (both signs), in core 1's frame,
/// ```
///
/// the shortest translation of core 2 along `u` that separates them (`h` the support functions). For polytopes
/// the faces of the Minkowski difference are normal to a face of either core or to the cross product of an edge
/// of each, so with `exhaustive` the minimum over those candidates is the exact depth (to rounding). Without it
/// (two hulls with more than [`MAX_EDGE_PAIRS`] edge pairs) the edge–edge axes are left out and `epa_normal`, if
/// any, is one more candidate: the result is then an upper bound on the depth, exact whenever EPA converged.
///
/// Returns the unit axis `n` (from core 1 towards core 2) and `depth ≥ 0`, or `None` without any candidate.
fn least_penetration(
    core1: &Core,
    one_from_two: &Se3,
    core2: &Core,
    exhaustive: bool,
    epa_normal: Option<Vec3>,
) -> Option<(Vec3, f64)> {
    let rotation = one_from_two.rotation;
    let offset = one_from_two.translation;
    let mut best: Option<(Vec3, f64)> = None;
    // h₂(−u) in frame 1: core 2's support along Rᵀ(−u), moved by the placement.
    let mut consider = |axis: Vec3| {
        let length = axis.norm();
        if !(length > 1e-12 && length.is_finite()) {
            return;
        }
        let u = axis * (1.0 / length);
        for u in [u, -u] {
            let depth =
                core1.support_value(u) + core2.support_value(rotation.transpose_mul_vec(-u)) - u.dot(offset);
            if best.is_none_or(|(_, d)| depth < d) {
                best = Some((u, depth));
            }
        }
    };
    core1.for_each_face_axis(&mut consider);
    core2.for_each_face_axis(|u| consider(rotation * u));
    if exhaustive {
        core1.for_each_edge_axis(|e1| {
            let scale1 = e1.norm();
            core2.for_each_edge_axis(|e2| {
                let e2 = rotation * e2;
                let cross = e1.cross(e2);
                // Parallel edges give no new face of the difference.
                if cross.norm() > 1e-9 * scale1 * e2.norm() {
                    consider(cross);
                }
            });
        });
    }
    if let Some(n) = epa_normal {
        consider(n);
    }
    best.map(|(n, depth)| (n, depth.max(0.0)))
}

/// Runs a parry computation, turning a panic inside the library into `None`, so that no input can abort the
/// controller through a third-party assertion.
fn guarded<T>(f: impl FnOnce() -> Option<T>) -> Option<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .ok()
        .flatten()
}
