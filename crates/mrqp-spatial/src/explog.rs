use crate::{Mat3, Motion, Quat, Se3, Vec3};

/// Exponential map of SO(3): the rotation by angle `|ω|` about `ω/|ω|` (Rodrigues' formula).
pub fn exp3(w: Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let (a, b) = if t < 1e-4 {
        // Taylor series of sin(t)/t and (1 - cos t)/t² to machine precision for t < 1e-4.
        (
            1.0 - t2 / 6.0 + t2 * t2 / 120.0,
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
        )
    } else {
        (t.sin() / t, (1.0 - t.cos()) / t2)
    };
    let s = Mat3::skew(w);
    Mat3::IDENTITY + s * a + (s * s) * b
}

/// Logarithm of SO(3): the rotation vector `ω` (angle in `[0, π]` times the axis) with `exp3(ω) = R`.
pub fn log3(r: &Mat3) -> Vec3 {
    let q = Quat::from_rotation(r);
    let v = q.vector();
    let n = v.norm();
    // angle = 2 atan2(n, w) with w >= 0, so angle is in [0, π].
    let factor = if n < 1e-8 {
        2.0 / q.w * (1.0 - n * n / (3.0 * q.w * q.w))
    } else {
        2.0 * n.atan2(q.w) / n
    };
    v * factor
}

/// The left Jacobian of SO(3), `V(ω) = I + (1 − cos t)/t² [ω]× + (t − sin t)/t³ [ω]×²` (`t = |ω|`, rad;
/// Taylor terms below `t = 1e-4`), with `exp6([v; ω]).translation = V(ω) v`: the translation of the SE(3)
/// exponential without its rotation.
pub fn so3_left_jacobian(w: Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let (b, c) = if t < 1e-4 {
        (
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
        )
    } else {
        ((1.0 - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    };
    let s = Mat3::skew(w);
    Mat3::IDENTITY + s * b + (s * s) * c
}

/// Exponential map of SE(3) for a motion `[v; ω]` integrated over unit time in the body frame.
pub fn exp6(m: &Motion) -> Se3 {
    Se3::new(exp3(m.angular), so3_left_jacobian(m.angular) * m.linear)
}

/// Logarithm of SE(3): the motion `[v; ω]` with `exp6([v; ω]) = M`.
pub fn log6(x: &Se3) -> Motion {
    let w = log3(&x.rotation);
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    // V⁻¹ = I - ½[ω]× + d [ω]×², d = (1 - t sin t / (2 (1 - cos t))) / t².
    let d = if t < 1e-4 {
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    } else {
        (1.0 - t * t.sin() / (2.0 * (1.0 - t.cos()))) / t2
    };
    let s = Mat3::skew(w);
    let vinv = Mat3::IDENTITY - s * 0.5 + (s * s) * d;
    Motion::new(vinv * x.translation, w)
}
