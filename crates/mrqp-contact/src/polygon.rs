//! [`SupportPolygon`]: the convex hull of ground-projected contact points, in H-representation.

use faer::MatMut;
use mrqp_spatial::Se3;

use crate::{ContactError, ContactSurface};

/// Relative tolerance (times the squared extent of the points) below which three points count as collinear
/// and a hull counts as having no area.
const COLLINEAR_TOLERANCE: f64 = 1e-12;

/// One edge of a [`SupportPolygon`] as the half-plane `{p | normal · p ≤ offset}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HalfPlane {
    /// Outward unit normal of the edge.
    pub normal: [f64; 2],
    /// Offset `normal · v` for any point `v` of the edge (m).
    pub offset: f64,
}

impl HalfPlane {
    /// `offset − normal · p` (m): the distance from `p` to the edge's line, positive on the inner side.
    #[inline]
    pub fn margin(&self, p: [f64; 2]) -> f64 {
        self.offset - (self.normal[0] * p[0] + self.normal[1] * p[1])
    }
}

/// A convex support polygon in the ground plane (world x-y), as vertices and as half-planes:
///
/// ```text
/// S = { p ∈ R² | A p ≤ b },   row i of [A | b] = [n_iᵀ | n_i · v_i],
/// ```
///
/// with `v_i` the vertices counter-clockwise (seen from +z) and `n_i` the outward unit normal of the edge
/// `v_i → v_{i+1}`. The polygon is always valid: it has at least 3 vertices, no three of them collinear, and a
/// positive area. Point sets that enclose no area are rejected with [`ContactError::DegeneratePolygon`] (a
/// single point, coincident or collinear points: a robot on one point foot or a knife edge has no support
/// polygon to speak of) and [`ContactError::EmptyPolygon`].
///
/// Building one allocates; the `update_*` functions rebuild it in place and do not allocate while the number
/// of input points stays within the capacity reached so far (see [`SupportPolygon::reserve`]). On error they
/// leave the polygon unchanged.
#[derive(Clone, Debug)]
pub struct SupportPolygon {
    vertices: Vec<[f64; 2]>,
    half_planes: Vec<HalfPlane>,
    area: f64,
    centroid: [f64; 2],
    input: Vec<[f64; 2]>,
    hull: Vec<[f64; 2]>,
}

impl SupportPolygon {
    /// The convex hull of `points` (Andrew's monotone chain), `O(n log n)`.
    ///
    /// Errors: [`ContactError::EmptyPolygon`], [`ContactError::NonFinite`], [`ContactError::DegeneratePolygon`].
    pub fn from_points(points: &[[f64; 2]]) -> Result<Self, ContactError> {
        let mut polygon = SupportPolygon::unset(points.len());
        polygon.input.extend_from_slice(points);
        polygon.rebuild()?;
        Ok(polygon)
    }

    /// The support polygon of contact surfaces: the convex hull of their points mapped to the world
    /// (`world_from_link · p`) and projected on the ground plane (z dropped).
    ///
    /// `surfaces`: pairs `(surface, world_from_link)` of the active foot contacts.
    /// Errors as [`SupportPolygon::from_points`].
    pub fn from_ground_projection<'a>(
        surfaces: impl IntoIterator<Item = (&'a ContactSurface, &'a Se3)>,
    ) -> Result<Self, ContactError> {
        let mut polygon = SupportPolygon::unset(0);
        push_projected(&mut polygon.input, surfaces);
        polygon.rebuild()?;
        Ok(polygon)
    }

    /// Replaces the polygon by the convex hull of `points`; unchanged on error.
    ///
    /// Errors as [`SupportPolygon::from_points`].
    pub fn update_from_points(&mut self, points: &[[f64; 2]]) -> Result<(), ContactError> {
        self.input.clear();
        self.input.extend_from_slice(points);
        self.rebuild()
    }

    /// Replaces the polygon by the support polygon of `surfaces` (see
    /// [`SupportPolygon::from_ground_projection`]); unchanged on error.
    pub fn update_from_ground_projection<'a>(
        &mut self,
        surfaces: impl IntoIterator<Item = (&'a ContactSurface, &'a Se3)>,
    ) -> Result<(), ContactError> {
        self.input.clear();
        push_projected(&mut self.input, surfaces);
        self.rebuild()
    }

    /// Makes room for updates from up to `n_points` input points without allocating.
    pub fn reserve(&mut self, n_points: usize) {
        for v in [&mut self.input, &mut self.hull, &mut self.vertices] {
            v.reserve(n_points.saturating_sub(v.len()) + 1);
        }
        self.half_planes
            .reserve(n_points.saturating_sub(self.half_planes.len()) + 1);
    }

    /// Number of vertices (= number of half-planes), at least 3.
    #[inline]
    pub fn n_vertices(&self) -> usize {
        self.vertices.len()
    }

    /// The vertices, counter-clockwise seen from +z (m).
    #[inline]
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// The half-planes `n_i · p ≤ b_i`, edge `i` going from vertex `i` to vertex `i + 1`.
    #[inline]
    pub fn half_planes(&self) -> &[HalfPlane] {
        &self.half_planes
    }

    /// Area (m², > 0).
    #[inline]
    pub fn area(&self) -> f64 {
        self.area
    }

    /// Centroid of the enclosed area (m).
    #[inline]
    pub fn centroid(&self) -> [f64; 2] {
        self.centroid
    }

    /// `min_i (b_i − n_i · p)` (m): the linear margin used by a CoM constraint. Inside, it equals the distance
    /// to the boundary; outside it is negative, and its magnitude is at most the distance to the polygon.
    pub fn margin(&self, p: [f64; 2]) -> f64 {
        self.half_planes
            .iter()
            .map(|h| h.margin(p))
            .fold(f64::INFINITY, f64::min)
    }

    /// True when `p` is inside or on the boundary (`margin(p) ≥ 0`).
    #[inline]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        self.margin(p) >= 0.0
    }

    /// Euclidean signed distance (m) from `p` to the polygon boundary: positive inside, zero on an edge,
    /// negative outside (minus the distance to the nearest point of the polygon). NaN when `p` is not finite.
    pub fn signed_distance(&self, p: [f64; 2]) -> f64 {
        let margin = self.margin(p);
        if margin.is_nan() || margin >= 0.0 {
            return margin;
        }
        let n = self.vertices.len();
        let d2 = (0..n)
            .map(|i| segment_distance_squared(p, self.vertices[i], self.vertices[(i + 1) % n]))
            .fold(f64::INFINITY, f64::min);
        -d2.sqrt()
    }

    /// Writes the H-representation into `a` (rows × 2) and `b` (rows): the first `n_vertices` rows are the
    /// half-planes, any further row is the trivially satisfied `0 · p ≤ 0`, so a QP with a fixed number of
    /// rows can hold polygons of varying size. Returns `n_vertices`.
    ///
    /// Error: [`ContactError::WrongSize`] when `a` is not rows × 2, `b` has not `rows` entries, or
    /// `rows < n_vertices`.
    pub fn h_representation_into(
        &self,
        mut a: MatMut<'_, f64>,
        b: &mut [f64],
    ) -> Result<usize, ContactError> {
        let rows = a.nrows();
        if a.ncols() != 2 || rows < self.vertices.len() {
            return Err(ContactError::WrongSize {
                what: "half-plane matrix (rows >= n_vertices, 2 columns)",
                expected: 2 * self.vertices.len(),
                got: rows * a.ncols(),
            });
        }
        if b.len() != rows {
            return Err(ContactError::WrongSize {
                what: "half-plane offsets (rows)",
                expected: rows,
                got: b.len(),
            });
        }
        for i in 0..rows {
            let (n, o) = match self.half_planes.get(i) {
                Some(h) => (h.normal, h.offset),
                None => ([0.0, 0.0], 0.0),
            };
            a[(i, 0)] = n[0];
            a[(i, 1)] = n[1];
            b[i] = o;
        }
        Ok(self.vertices.len())
    }

    fn unset(capacity: usize) -> Self {
        SupportPolygon {
            vertices: Vec::with_capacity(capacity),
            half_planes: Vec::with_capacity(capacity),
            area: 0.0,
            centroid: [0.0, 0.0],
            input: Vec::with_capacity(capacity),
            hull: Vec::with_capacity(capacity + 1),
        }
    }

    /// Hull of `self.input` into `self.hull`; on success, commits it to the vertices and half-planes.
    fn rebuild(&mut self) -> Result<(), ContactError> {
        if self.input.is_empty() {
            return Err(ContactError::EmptyPolygon);
        }
        if !self.input.iter().all(|p| p[0].is_finite() && p[1].is_finite()) {
            return Err(ContactError::NonFinite {
                what: "support polygon point",
            });
        }
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &self.input {
            for c in 0..2 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        if !extent.is_finite() {
            // Finite points so far apart that their differences overflow.
            return Err(ContactError::NonFinite {
                what: "support polygon extent",
            });
        }
        if extent <= 0.0 {
            return Err(ContactError::DegeneratePolygon { hull_points: 1 });
        }
        let tol = COLLINEAR_TOLERANCE * extent * extent;

        // Andrew's monotone chain: sort lexicographically, then build the lower and upper chains, popping
        // every point that does not make a strict left turn. The sort key's x is quantised to 1e-12 of the
        // extent, so points whose x differ only by rounding (two soles' heel corners, 1e-16 apart) are
        // ordered by y, as if their x were equal; otherwise such a pair can come out in the wrong order and
        // the chains fold into a non-convex polygon.
        let quantum = 1e-12 * extent;
        let x0 = lo[0];
        let key = |p: &[f64; 2]| ((p[0] - x0) / quantum).round();
        self.input
            .sort_unstable_by(|p, q| key(p).total_cmp(&key(q)).then(p[1].total_cmp(&q[1])));
        let hull = &mut self.hull;
        hull.clear();
        for &p in self.input.iter() {
            while hull.len() >= 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= tol {
                hull.pop();
            }
            hull.push(p);
        }
        let lower_len = hull.len() + 1;
        for &p in self.input.iter().rev().skip(1) {
            while hull.len() >= lower_len && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= tol {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop(); // The last point is the first one again.

        let n = hull.len();
        if n < 3 {
            return Err(ContactError::DegeneratePolygon {
                hull_points: n.max(1),
            });
        }
        // Shoelace area and centroid, relative to the first vertex for accuracy.
        let o = hull[0];
        let (mut twice_area, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 1..n - 1 {
            let (p, q) = (
                [hull[i][0] - o[0], hull[i][1] - o[1]],
                [hull[i + 1][0] - o[0], hull[i + 1][1] - o[1]],
            );
            let w = p[0] * q[1] - p[1] * q[0];
            twice_area += w;
            cx += w * (p[0] + q[0]);
            cy += w * (p[1] + q[1]);
        }
        if twice_area.is_nan() || twice_area <= 2.0 * tol {
            return Err(ContactError::DegeneratePolygon { hull_points: n });
        }

        self.area = 0.5 * twice_area;
        self.centroid = [o[0] + cx / (3.0 * twice_area), o[1] + cy / (3.0 * twice_area)];
        self.vertices.clear();
        self.vertices.extend_from_slice(hull);
        self.half_planes.clear();
        for i in 0..n {
            let (v, w) = (self.vertices[i], self.vertices[(i + 1) % n]);
            let (dx, dy) = (w[0] - v[0], w[1] - v[1]);
            let len = dx.hypot(dy);
            let normal = [dy / len, -dx / len];
            self.half_planes.push(HalfPlane {
                normal,
                offset: normal[0] * v[0] + normal[1] * v[1],
            });
        }
        Ok(())
    }
}

fn push_projected<'a>(
    out: &mut Vec<[f64; 2]>,
    surfaces: impl IntoIterator<Item = (&'a ContactSurface, &'a Se3)>,
) {
    for (surface, world_from_link) in surfaces {
        for p in surface.points() {
            let w = world_from_link.act_point(*p);
            out.push([w.x, w.y]);
        }
    }
}

/// `(a − o) × (b − o)`: positive for a left (counter-clockwise) turn `o → a → b`.
#[inline]
fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn segment_distance_squared(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let (px, py) = (p[0] - a[0], p[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        ((px * dx + py * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ex, ey) = (px - t * dx, py - t * dy);
    ex * ex + ey * ey
}
