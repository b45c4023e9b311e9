//! Property tests of the spatial algebra: group laws, action round trips, power invariance, exp/log.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use mrqp_spatial::*;
use proptest::prelude::*;

fn vec3(r: f64) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}
fn rotation() -> impl Strategy<Value = Mat3> {
    vec3(3.0).prop_map(exp3)
}
fn se3() -> impl Strategy<Value = Se3> {
    (rotation(), vec3(2.0)).prop_map(|(r, p)| Se3::new(r, p))
}
fn motion() -> impl Strategy<Value = Motion> {
    (vec3(3.0), vec3(3.0)).prop_map(|(a, b)| Motion::new(a, b))
}
fn force() -> impl Strategy<Value = Force> {
    (vec3(3.0), vec3(3.0)).prop_map(|(a, b)| Force::new(a, b))
}
fn inertia() -> impl Strategy<Value = Inertia> {
    (0.1..10.0f64, vec3(0.5), rotation(), vec3(1.0)).prop_map(|(m, c, r, d)| {
        let d = Vec3::new(0.01 + d.x.abs(), 0.01 + d.y.abs(), 0.01 + d.z.abs());
        // Principal moments satisfying the triangle inequality.
        let diag = Vec3::new(d.y + d.z, d.x + d.z, d.x + d.y);
        Inertia::from_parts(m, c, r * Mat3::diag(diag) * r.transpose())
    })
}

fn close_m(a: &Motion, b: &Motion, tol: f64) -> bool {
    (a.linear - b.linear).max_abs() < tol && (a.angular - b.angular).max_abs() < tol
}
fn close_f(a: &Force, b: &Force, tol: f64) -> bool {
    (a.linear - b.linear).max_abs() < tol && (a.angular - b.angular).max_abs() < tol
}

proptest! {
    #[test]
    fn inverse_composes_to_identity(x in se3()) {
        let i = x * x.inverse();
        prop_assert!(i.max_abs_diff(&Se3::IDENTITY) < 1e-12);
        prop_assert!(x.inv_mul(&x).max_abs_diff(&Se3::IDENTITY) < 1e-12);
    }

    #[test]
    fn motion_and_force_actions_round_trip(x in se3(), m in motion(), f in force()) {
        prop_assert!(close_m(&x.act_inv_motion(&x.act_motion(&m)), &m, 1e-12));
        prop_assert!(close_f(&x.act_inv_force(&x.act_force(&f)), &f, 1e-12));
    }

    #[test]
    fn action_matches_the_6x6_matrix(x in se3(), m in motion()) {
        let mat = x.to_motion_matrix();
        let a = m.to_array();
        let mut out = [0.0; 6];
        for i in 0..6 { for j in 0..6 { out[i] += mat[i][j] * a[j]; } }
        prop_assert!(close_m(&Motion::from_slice(&out), &x.act_motion(&m), 1e-12));
    }

    #[test]
    fn power_is_frame_invariant(x in se3(), m in motion(), f in force()) {
        let p0 = m.dot(&f);
        let p1 = x.act_motion(&m).dot(&x.act_force(&f));
        prop_assert!((p0 - p1).abs() < 1e-10 * (1.0 + p0.abs()));
    }

    #[test]
    fn composition_is_associative_with_actions(a in se3(), b in se3(), m in motion()) {
        prop_assert!(close_m(&(a * b).act_motion(&m), &a.act_motion(&b.act_motion(&m)), 1e-11));
    }

    #[test]
    fn inertia_transform_commutes_with_momentum(x in se3(), y in inertia(), m in motion()) {
        // (X·Y)(X·m) = X·(Y m)
        let lhs = x.act_inertia(&y).mul_motion(&x.act_motion(&m));
        let rhs = x.act_force(&y.mul_motion(&m));
        prop_assert!(close_f(&lhs, &rhs, 1e-9));
        let back = x.act_inv_inertia(&x.act_inertia(&y));
        prop_assert!((back.lever - y.lever).max_abs() < 1e-12);
        prop_assert!((back.rotational - y.rotational).max_abs() < 1e-12);
    }

    #[test]
    fn inertia_stays_positive_after_transform(x in se3(), y in inertia()) {
        let e = x.act_inertia(&y).rotational.symmetric_eigenvalues();
        prop_assert!(e[0] > 0.0);
    }

    #[test]
    fn inertia_sum_is_additive_on_momentum(a in inertia(), b in inertia(), m in motion()) {
        let lhs = (a + b).mul_motion(&m);
        let rhs = a.mul_motion(&m) + b.mul_motion(&m);
        prop_assert!(close_f(&lhs, &rhs, 1e-9));
    }

    #[test]
    fn origin_inertia_matches_inertia(x in se3(), a in inertia(), b in inertia(), m in motion()) {
        let oa = OriginInertia::from_placed(&x, &a);
        let ob = OriginInertia::from_placed(&x, &b);
        let want = x.act_inertia(&a).mul_motion(&m);
        prop_assert!(close_f(&oa.mul_motion(&m), &want, 1e-9));
        let sum = (oa + ob).mul_motion(&m);
        let want_sum = (x.act_inertia(&a) + x.act_inertia(&b)).mul_motion(&m);
        prop_assert!(close_f(&sum, &want_sum, 1e-9));
        let back = oa.to_inertia();
        prop_assert!((back.lever - x.act_point(a.lever)).max_abs() < 1e-12);
    }

    #[test]
    fn factored_origin_inertia_matches_the_direct_one(x in se3(), y in inertia()) {
        let l = y.rotational_cholesky().expect("a body inertia is positive definite");
        // L Lᵀ = I_c, entry by entry, to rounding.
        let lm = Mat3::from_rows([[l[0], 0.0, 0.0], [l[1], l[2], 0.0], [l[3], l[4], l[5]]]);
        prop_assert!((lm * lm.transpose() - y.rotational).max_abs() < 1e-14 * y.rotational.max_abs().max(1.0));
        let direct = OriginInertia::from_placed(&x, &y);
        let factored = OriginInertia::from_placed_factored(&x, &y, &l);
        prop_assert_eq!(factored.mass, direct.mass);
        prop_assert_eq!(factored.first_moment, direct.first_moment);
        let scale = direct.rotational.max_abs().max(1.0);
        prop_assert!((factored.rotational - direct.rotational).max_abs() < 1e-14 * scale);
        prop_assert_eq!(factored.rotational, factored.rotational.transpose());
        // Negative control: the factor of another inertia gives another world inertia.
        let mut other = y;
        other.rotational.m[2][2] *= 1.5;
        let lo = other.rotational_cholesky().expect("still positive definite");
        let wrong = OriginInertia::from_placed_factored(&x, &y, &lo);
        prop_assert!((wrong.rotational - direct.rotational).max_abs() > 1e-6 * scale);
    }

    #[test]
    fn mat6_matches_inertia_and_congruence(x in se3(), y in inertia(), m in motion()) {
        let ym = y.to_mat6().mul_motion(&m);
        prop_assert!(close_f(&ym, &y.mul_motion(&m), 1e-10));
        let moved = y.to_mat6().congruence_force_motion(&x);
        prop_assert!(close_f(&moved.mul_motion(&m), &x.act_inertia(&y).mul_motion(&m), 1e-9));
    }

    #[test]
    fn cross_products_are_consistent(a in motion(), b in motion(), f in force()) {
        // (a × b) · f = -b · (a ×* f)
        let lhs = a.cross_motion(&b).dot(&f);
        let rhs = -b.dot(&a.cross_force(&f));
        prop_assert!((lhs - rhs).abs() < 1e-10 * (1.0 + lhs.abs()));
    }

    #[test]
    fn exp_log_round_trip(m in motion()) {
        // Stay inside the injectivity radius of log3.
        let w = if m.angular.norm() > 3.0 { m.angular * (3.0 / m.angular.norm()) } else { m.angular };
        let m = Motion::new(m.linear, w);
        let x = exp6(&m);
        prop_assert!(close_m(&log6(&x), &m, 1e-9));
        prop_assert!((log3(&exp3(w)) - w).max_abs() < 1e-10);
        let r = x.rotation;
        prop_assert!((r * r.transpose() - Mat3::IDENTITY).max_abs() < 1e-12);
        prop_assert!((r.determinant() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn quaternion_and_matrix_agree(w in vec3(3.0), v in vec3(2.0)) {
        let r = exp3(w);
        let q = Quat::from_rotation(&r);
        prop_assert!((q.to_rotation() - r).max_abs() < 1e-12);
        prop_assert!((q.rotate(v) - r * v).max_abs() < 1e-12);
        let q2 = Quat::from_axis_angle(w.normalized(), w.norm());
        prop_assert!((q2.to_rotation() - r).max_abs() < 1e-12);
    }

    #[test]
    fn rpy_round_trip(r in -3.0..3.0f64, p in -1.5..1.5f64, y in -3.0..3.0f64) {
        let m = Mat3::from_rpy(r, p, y);
        let rpy = m.to_rpy();
        prop_assert!((Mat3::from_rpy(rpy.x, rpy.y, rpy.z) - m).max_abs() < 1e-12);
    }
}

#[test]
fn log3_near_pi_is_accurate() {
    let axis = Vec3::new(1.0, 2.0, -0.5).normalized();
    for angle in [std::f64::consts::PI - 1e-9, std::f64::consts::PI, 1e-12, 0.0] {
        let r = exp3(axis * angle);
        let w = log3(&r);
        assert!((exp3(w) - r).max_abs() < 1e-12, "angle {angle}");
    }
}

#[test]
fn exp6_small_angle_series_is_continuous() {
    let v = Vec3::new(0.3, -0.2, 0.1);
    let w = Vec3::new(1.0, 0.5, -0.2).normalized();
    let a = exp6(&Motion::new(v, w * 0.999_99e-4));
    let b = exp6(&Motion::new(v, w * 1.000_01e-4));
    assert!(a.max_abs_diff(&b) < 1e-8);
}

#[test]
fn a_singular_or_indefinite_rotational_inertia_has_no_factor() {
    let point = Inertia::from_parts(1.0, Vec3::new(0.1, 0.0, 0.0), Mat3::ZERO);
    assert_eq!(point.rotational_cholesky(), None);
    let rod = Inertia::from_parts(1.0, Vec3::ZERO, Mat3::diag(Vec3::new(0.0, 1.0, 1.0)));
    assert_eq!(rod.rotational_cholesky(), None);
    let indefinite = Inertia::from_parts(1.0, Vec3::ZERO, Mat3::diag(Vec3::new(1.0, 1.0, -1.0)));
    assert_eq!(indefinite.rotational_cholesky(), None);
    // A zero last pivot still factors (L Lᵀ = I_c with l₂₂ = 0).
    let flat = Inertia::from_parts(1.0, Vec3::ZERO, Mat3::diag(Vec3::new(1.0, 4.0, 0.0)));
    assert_eq!(flat.rotational_cholesky(), Some([1.0, 0.0, 2.0, 0.0, 0.0, 0.0]));
}
