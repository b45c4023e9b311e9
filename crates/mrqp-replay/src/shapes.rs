//! Shapes drawn for the bodies that have no meshes: each segment of the generated human and the pole, as
//! the solid of uniform density with the body's own mass, centre of mass and rotational inertia.
//!
//! - A human segment is its **inertia-equivalent ellipsoid**: centred on the segment's CoM, semi-axes along
//!   the principal axes of its inertia, `a_i² = 5 (I_j + I_k − I_i) / (2 m)` for principal moments
//!   `I_i, I_j, I_k` (a solid ellipsoid has `I_i = m (a_j² + a_k²) / 5`), **reaching both ends of its
//!   bone**: the segment's CoM lies on its bone, from its origin (the joint to its parent) to its distal
//!   point `length` away, so the principal axis closest to the bone gets a semi-axis of at least half the
//!   length (plus 10 %) and the ellipsoid is centred on the bone's middle. Long segments (limbs) are long
//!   enough already (a rod's equivalent semi-axis is `√(5/12) L ≈ 0.65 L`); the short trunk and neck
//!   segments, flat discs otherwise, join into a trunk.
//! - An object (the pole) is its **inertia-equivalent solid cylinder** about the principal axis of smallest
//!   moment `I_a = m r² / 2`, the other two (averaged) `I_⊥ = m (3 r² + L²) / 12`.
//!
//! Sizes are in metres, in the link frame; the rotation maps the shape's own axes (three.js conventions: a
//! sphere of radius 1 scaled by the semi-axes; a cylinder along its y axis) to the link frame.

use mrqp_dynamics::spatial::{Mat3, Quat, Vec3};
use serde::Serialize;

/// The smallest semi-axis or radius drawn (m): a degenerate inertia still gives a visible shape.
const MIN_SIZE_M: f64 = 0.005;

/// A shape on a link.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Shape {
    /// `"ellipsoid"` or `"cylinder"`.
    pub kind: &'static str,
    /// The link (body frame name) carrying the shape.
    pub link: String,
    /// Centre in the link frame (m).
    pub centre: [f64; 3],
    /// Rotation from the shape's axes to the link frame, quaternion `[x, y, z, w]`.
    pub rotation: [f64; 4],
    /// Ellipsoid: the semi-axes along the shape's x, y, z (m). Cylinder: `[radius, length, radius]` (m), the
    /// axis along the shape's y.
    pub size: [f64; 3],
}

/// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations: the eigenvalues and the
/// rotation whose columns are the eigenvectors (right-handed).
pub(crate) fn symmetric_eigen(a: &Mat3) -> ([f64; 3], Mat3) {
    let mut m = a.m;
    let mut v = Mat3::IDENTITY.m;
    for _ in 0..50 {
        let off = m[0][1].abs() + m[0][2].abs() + m[1][2].abs();
        let scale = m[0][0].abs() + m[1][1].abs() + m[2][2].abs();
        if off <= 1e-15 * scale.max(1e-300) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if m[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            // m ← Jᵀ m J, v ← v J with J the rotation in the (p, q) plane.
            for k in 0..3 {
                let (mkp, mkq) = (m[k][p], m[k][q]);
                m[k][p] = c * mkp - s * mkq;
                m[k][q] = s * mkp + c * mkq;
            }
            for k in 0..3 {
                let (mpk, mqk) = (m[p][k], m[q][k]);
                m[p][k] = c * mpk - s * mqk;
                m[q][k] = s * mpk + c * mqk;
            }
            for k in 0..3 {
                let (vkp, vkq) = (v[k][p], v[k][q]);
                v[k][p] = c * vkp - s * vkq;
                v[k][q] = s * vkp + c * vkq;
            }
        }
    }
    let mut r = Mat3::from_rows(v);
    if r.determinant() < 0.0 {
        for row in &mut r.m {
            row[2] = -row[2];
        }
    }
    ([m[0][0], m[1][1], m[2][2]], r)
}

fn quat(r: &Mat3) -> [f64; 4] {
    let q = Quat::from_rotation(r);
    [q.x, q.y, q.z, q.w]
}

/// The inertia-equivalent ellipsoid of a body of `mass` (kg), CoM `com` and rotational inertia `inertia`
/// about it (kg·m², link axes), on `link`. `None` for a massless body.
pub fn ellipsoid(link: &str, mass: f64, com: Vec3, inertia: &Mat3) -> Option<Shape> {
    if !(mass > 0.0 && inertia.is_finite() && com.x.is_finite() && com.y.is_finite() && com.z.is_finite()) {
        return None;
    }
    let (d, r) = symmetric_eigen(&inertia.symmetric_part());
    let axis = |i: usize| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        (2.5 * (d[j] + d[k] - d[i]) / mass)
            .max(0.0)
            .sqrt()
            .max(MIN_SIZE_M)
    };
    Some(Shape {
        kind: "ellipsoid",
        link: link.to_string(),
        centre: [com.x, com.y, com.z],
        rotation: quat(&r),
        size: [axis(0), axis(1), axis(2)],
    })
}

/// The inertia-equivalent solid cylinder of a body (see [`ellipsoid`] for the arguments), its axis the
/// principal axis of smallest moment. `None` for a massless body.
pub fn cylinder(link: &str, mass: f64, com: Vec3, inertia: &Mat3) -> Option<Shape> {
    if !(mass > 0.0 && inertia.is_finite()) {
        return None;
    }
    let (d, r) = symmetric_eigen(&inertia.symmetric_part());
    let a = (0..3).min_by(|&i, &j| d[i].total_cmp(&d[j])).unwrap_or(1);
    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
    let radius = (2.0 * d[a] / mass).max(0.0).sqrt().max(MIN_SIZE_M);
    let perp = 0.5 * (d[b] + d[c]);
    let length = (12.0 * perp / mass - 3.0 * radius * radius)
        .max(0.0)
        .sqrt()
        .max(MIN_SIZE_M);
    // Shape axes (x, y, z) = (principal b, principal a, principal c), right-handed: y = a, z = x × y.
    let (ea, eb) = (r.col(a), r.col(b));
    let ez = eb.cross(ea);
    let rot = Mat3::from_cols(eb, ea, ez);
    Some(Shape {
        kind: "cylinder",
        link: link.to_string(),
        centre: [com.x, com.y, com.z],
        rotation: quat(&rot),
        size: [radius, length, radius],
    })
}

/// `e` stretched along the bone from the link origin through `com` (m), `length` long (see the module
/// documentation); unchanged when the CoM is at the origin.
pub fn along_bone(mut e: Shape, com: Vec3, length: f64) -> Shape {
    let d = com.norm();
    if !(d > 1e-3 && length.is_finite() && length > d) {
        return e;
    }
    let u = com * (1.0 / d);
    let r = Quat::from_xyzw(&e.rotation).to_rotation();
    let k = (0..3)
        .max_by(|&i, &j| r.col(i).dot(u).abs().total_cmp(&r.col(j).dot(u).abs()))
        .unwrap_or(2);
    let half = 0.55 * length;
    if e.size[k] < half {
        e.size[k] = half;
        let c = u * (0.5 * length);
        e.centre = [c.x, c.y, c.z];
    }
    e
}

/// One ellipsoid per segment of a generated human (its MVN segment links), reaching along its bone.
pub fn human_shapes(human: &mrqp_human::HumanModel) -> Vec<Shape> {
    human
        .segments
        .iter()
        .filter_map(|s| {
            ellipsoid(s.segment.label(), s.mass, s.com, &s.inertia).map(|e| along_bone(e, s.com, s.length))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn eigen_decomposition_reconstructs_the_matrix() {
        let a = Mat3::symmetric(2.0, 0.3, -0.1, 1.0, 0.25, 0.5);
        let (d, r) = symmetric_eigen(&a);
        let back = r * Mat3::diag(Vec3::new(d[0], d[1], d[2])) * r.transpose();
        assert!((back - a).max_abs() < 1e-12, "{back:?}");
        assert!(close(r.determinant(), 1.0, 1e-12));
        let mut e = d;
        e.sort_by(f64::total_cmp);
        let want = a.symmetric_eigenvalues();
        for i in 0..3 {
            assert!(close(e[i], want[i], 1e-12));
        }
    }

    #[test]
    fn a_solid_ellipsoid_gives_back_its_semi_axes() {
        let (m, a, b, c) = (3.0, 0.1, 0.2, 0.3);
        let i = Mat3::diag(Vec3::new(
            m * (b * b + c * c) / 5.0,
            m * (a * a + c * c) / 5.0,
            m * (a * a + b * b) / 5.0,
        ));
        // Rotated by 30° about z: the shape turns with the inertia.
        let rz = Mat3::rot_z(0.5235987755982988);
        let s = ellipsoid("L", m, Vec3::new(0.0, 0.0, 0.1), &(rz * i * rz.transpose())).unwrap();
        let q = Quat::from_xyzw(&s.rotation).to_rotation();
        let mut got: Vec<(f64, Vec3)> = (0..3).map(|k| (s.size[k], q.col(k))).collect();
        got.sort_by(|x, y| x.0.total_cmp(&y.0));
        assert!(close(got[0].0, a, 1e-9) && close(got[1].0, b, 1e-9) && close(got[2].0, c, 1e-9));
        // The 0.1 m semi-axis is the rotated x axis.
        assert!(close(got[0].1.dot(rz.col(0)).abs(), 1.0, 1e-9));
        assert_eq!(s.centre, [0.0, 0.0, 0.1]);
    }

    #[test]
    fn a_solid_cylinder_along_y_gives_back_radius_length_and_axis() {
        let (m, r, l) = (5.0, 0.015, 1.0);
        let perp = m * (3.0 * r * r + l * l) / 12.0;
        let s = cylinder(
            "pole",
            m,
            Vec3::ZERO,
            &Mat3::diag(Vec3::new(perp, m * r * r / 2.0, perp)),
        )
        .unwrap();
        assert!(close(s.size[0], r, 1e-12) && close(s.size[1], l, 1e-9));
        let q = Quat::from_xyzw(&s.rotation).to_rotation();
        assert!(
            close(q.col(1).y.abs(), 1.0, 1e-12),
            "the cylinder's axis is the link's y"
        );
        assert!(close(q.determinant(), 1.0, 1e-12));
    }

    #[test]
    fn massless_or_broken_bodies_have_no_shape() {
        assert!(ellipsoid("a", 0.0, Vec3::ZERO, &Mat3::IDENTITY).is_none());
        assert!(ellipsoid("a", 1.0, Vec3::new(f64::NAN, 0.0, 0.0), &Mat3::IDENTITY).is_none());
        assert!(cylinder("a", 1.0, Vec3::ZERO, &(Mat3::IDENTITY * f64::NAN)).is_none());
    }

    #[test]
    fn every_human_segment_has_a_plausible_ellipsoid() {
        let h = mrqp_human::build_human(&mrqp_human::HumanParams::new(1.75, 72.0, mrqp_human::Sex::Male))
            .unwrap();
        let shapes = human_shapes(&h);
        assert_eq!(shapes.len(), 23);
        for s in &shapes {
            assert!(s.size.iter().all(|x| (0.004..0.35).contains(x)), "{s:?}");
        }
        // Consecutive trunk segments touch: each reaches half its length (plus 10 %) from its bone's middle.
        for name in ["Pelvis", "L5", "L3", "T12", "T8"] {
            let s = shapes.iter().find(|s| s.link == name).unwrap();
            let seg = h.segments.iter().find(|x| x.segment.label() == name).unwrap();
            let q = Quat::from_xyzw(&s.rotation).to_rotation();
            let k = (0..3)
                .max_by(|&i, &j| q.col(i).z.abs().total_cmp(&q.col(j).z.abs()))
                .unwrap();
            assert!(s.size[k] >= 0.55 * seg.length - 1e-12, "{s:?} {}", seg.length);
        }
        // The thigh is long and thin: its longest semi-axis is vertical in the identity pose.
        let thigh = shapes.iter().find(|s| s.link == "RightUpperLeg").unwrap();
        let q = Quat::from_xyzw(&thigh.rotation).to_rotation();
        let k = (0..3)
            .max_by(|&i, &j| thigh.size[i].total_cmp(&thigh.size[j]))
            .unwrap();
        assert!(q.col(k).z.abs() > 0.95, "{thigh:?}");
        assert!(thigh.size[k] > 0.15, "{thigh:?}");
    }
}
