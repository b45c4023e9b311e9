//! Helpers shared by the test files: random draws and analytic signed distance functions.
#![allow(dead_code)] // Each test file uses a subset.

use mrqp_collision::{Geometry, Shape};
use mrqp_spatial::{Mat3, Se3, Vec3};
use mrqp_test_support::SplitMix64;

/// Draws of the distance tests from the workspace's seeded generator, so failures reproduce.
pub trait RngExt {
    fn vec3(&mut self, scale: f64) -> Vec3;
    fn unit(&mut self) -> Vec3;
    fn rotation(&mut self) -> Mat3;
    fn placement(&mut self, scale: f64) -> Se3;
    /// A random sphere, capsule or box of link-scale size with a random placement in its link.
    fn geometry(&mut self) -> Geometry;
}

impl RngExt for SplitMix64 {
    fn vec3(&mut self, scale: f64) -> Vec3 {
        Vec3::from_array(self.symmetric(scale))
    }
    fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec3(1.0);
            let n = v.norm();
            if n > 0.1 && n <= 1.0 {
                return v * (1.0 / n);
            }
        }
    }
    fn rotation(&mut self) -> Mat3 {
        let axis = self.unit();
        Mat3::from_axis_angle(axis, self.range(-3.1, 3.1))
    }
    fn placement(&mut self, scale: f64) -> Se3 {
        Se3::new(self.rotation(), self.vec3(scale))
    }
    fn geometry(&mut self) -> Geometry {
        let link_from_geometry = self.placement(0.2);
        match self.next_u64() % 3 {
            0 => Geometry::sphere(self.range(0.02, 0.2), link_from_geometry).unwrap(),
            1 => Geometry::capsule(
                self.vec3(0.3),
                self.vec3(0.3),
                self.range(0.02, 0.15),
                link_from_geometry,
            )
            .unwrap(),
            _ => Geometry::cuboid(
                Vec3::new(
                    self.range(0.02, 0.3),
                    self.range(0.02, 0.3),
                    self.range(0.02, 0.3),
                ),
                link_from_geometry,
            )
            .unwrap(),
        }
    }
}

/// Closest point of the segment `[a, b]` to `p`.
pub fn closest_on_segment(p: Vec3, a: Vec3, b: Vec3) -> Vec3 {
    let d = b - a;
    let l2 = d.norm_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(d) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    a + d * t
}

/// Signed distance of the world point `p` to the geometry (negative inside). Hulls use their vertex set's
/// support planes only approximately, so they are not supported here.
pub fn sdf(g: &Geometry, world_from_link: &Se3, p: Vec3) -> f64 {
    let x = *world_from_link * *g.link_from_geometry();
    let q = x.act_inv_point(p);
    match g.shape() {
        Shape::Sphere { radius } => q.norm() - radius,
        Shape::Capsule { a, b, radius } => (q - closest_on_segment(q, *a, *b)).norm() - radius,
        Shape::Cuboid { half_extents: h } => box_sdf(q, *h),
        _ => f64::NAN,
    }
}

/// Signed distance of `q` to the box `[−h, h]` (box frame).
pub fn box_sdf(q: Vec3, h: Vec3) -> f64 {
    let d = Vec3::new(q.x.abs() - h.x, q.y.abs() - h.y, q.z.abs() - h.z);
    let outside = Vec3::new(d.x.max(0.0), d.y.max(0.0), d.z.max(0.0)).norm();
    let inside = d.x.max(d.y).max(d.z).min(0.0);
    outside + inside
}

pub fn close(a: Vec3, b: Vec3, tol: f64) -> bool {
    (a - b).max_abs() <= tol
}

/// The support function `h(u) = max_{x ∈ G} u·x` of a geometry placed at `world_from_link`, for a
/// world direction `u` (m when `u` is unit): the analytic oracle of the penetration depth.
pub fn support(g: &Geometry, world_from_link: &Se3, u: Vec3) -> f64 {
    let x = *world_from_link * *g.link_from_geometry();
    let local = x.rotation.transpose_mul_vec(u);
    let offset = u.dot(x.translation);
    offset
        + match g.shape() {
            Shape::Sphere { radius } => radius * u.norm(),
            Shape::Capsule { a, b, radius } => local.dot(*a).max(local.dot(*b)) + radius * u.norm(),
            Shape::Cuboid { half_extents: h } => {
                local.x.abs() * h.x + local.y.abs() * h.y + local.z.abs() * h.z
            }
            Shape::ConvexHull { vertices } => vertices
                .iter()
                .map(|v| local.dot(*v))
                .fold(f64::NEG_INFINITY, f64::max),
        }
}
