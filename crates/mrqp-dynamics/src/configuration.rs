//! Configuration-space operations on the manifold: neutral, integrate (`q ⊕ v`), difference (`q₁ ⊖ q₀`),
//! normalisation and random configurations.
//!
//! Per joint: vector spaces add; a continuous joint multiplies `(cos, sin)` by the rotation; a spherical joint
//! right-multiplies its quaternion by `exp(ω)`; the free-flyer right-multiplies its placement by the SE(3)
//! exponential `exp6([v; ω])` (velocity in the local frame), as Pinocchio. `difference` is the inverse:
//! `integrate(q₀, difference(q₀, q₁)) = q₁`.

use mrqp_spatial::trig::sin_cos;
use mrqp_spatial::{Quat, Se3, Vec3, log3, log6, so3_left_jacobian};

use crate::check;
use crate::error::DynamicsError;
use crate::joint::JointType;
use crate::model::Model;

use mrqp_spatial::trig::msun::S1;
use mrqp_spatial::trig::{cos_of_square, sin_poly};

/// `|ω|²` up to which `quat_exp` uses the polynomials: the half angle `|ω|/2` at most π/4.
const QUAT_EXP_POLY_T2: f64 = core::f64::consts::FRAC_PI_2 * core::f64::consts::FRAC_PI_2;

/// `exp(ω)` as a unit quaternion `[sin(t/2)/t ω; cos(t/2)]`, `t = |ω|` (rad).
///
/// Up to `t = π/2` (every step of a simulation or a controller tick) from `z = (t/2)² = |ω|²/4` alone:
/// `sin(t/2)/t = (1 + z (S1 + z r_s(z)))/2` and `cos(t/2)` by the msun kernel (`mrqp_spatial::trig`), with no square root, no
/// division and no call into libm (each within about one ulp of the libm values). Above, libm's `sin_cos`.
#[inline(always)]
fn quat_exp(w: Vec3) -> Quat {
    let t2 = w.norm_squared();
    let (k, c) = if t2 <= QUAT_EXP_POLY_T2 {
        let z = 0.25 * t2;
        (0.5 * (1.0 + z * (S1 + z * sin_poly(z))), cos_of_square(z))
    } else {
        let t = t2.sqrt();
        let (s, c) = (0.5 * t).sin_cos();
        (s / t, c)
    };
    Quat::new(w.x * k, w.y * k, w.z * k, c)
}

fn check_out(what: &'static str, out: &[f64], n: usize) -> Result<(), DynamicsError> {
    if out.len() != n {
        return Err(DynamicsError::WrongLength {
            what,
            expected: n,
            got: out.len(),
        });
    }
    Ok(())
}

/// The neutral configuration (zero joint angles, identity rotations, base at the origin) into `out` (nq).
pub fn neutral(model: &Model, out: &mut [f64]) -> Result<(), DynamicsError> {
    check_out("out", out, model.nq)?;
    for j in 1..model.njoints {
        let iq = model.idx_q[j];
        let s = &mut out[iq..iq + model.nqs[j]];
        s.fill(0.0);
        match model.joints[j] {
            JointType::FreeFlyer => s[6] = 1.0,
            JointType::Spherical => s[3] = 1.0,
            JointType::RevoluteUnbounded(_) => s[0] = 1.0,
            _ => {}
        }
    }
    Ok(())
}

/// `out = q ⊕ v`: the configuration reached from `q` (nq) after moving with velocity `v` (nv) for unit time.
pub fn integrate(model: &Model, q: &[f64], v: &[f64], out: &mut [f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q)?;
    check::vector("v", v, model.nv)?;
    check_out("out", out, model.nq)?;
    // Each joint's slices as fixed-size chunks (one length check per slice instead of one per entry; the
    // sizes are the joint type's, which the model's indices follow). The arithmetic is unchanged.
    let joints = model.joints.iter().zip(model.idx_q.iter().zip(&model.idx_v));
    for (jt, (&iq, &iv)) in joints.skip(1) {
        match jt {
            JointType::Revolute(_) | JointType::Prismatic(_) => {
                if let (Some(o), Some(qj), Some(vj)) = (out.get_mut(iq), q.get(iq), v.get(iv)) {
                    *o = qj + vj;
                }
            }
            JointType::RevoluteUnbounded(_) => {
                let (Some(o), Some(qj), Some(&vj)) = (chunk_mut::<2>(out, iq), chunk::<2>(q, iq), v.get(iv))
                else {
                    continue;
                };
                let (s, c) = sin_cos(vj);
                let (c0, s0) = (qj[0], qj[1]);
                let (c1, s1) = (c0 * c - s0 * s, s0 * c + c0 * s);
                let n = (c1 * c1 + s1 * s1).sqrt();
                o[0] = c1 / n;
                o[1] = s1 / n;
            }
            JointType::Spherical => {
                let (Some(o), Some(qj), Some(vj)) =
                    (chunk_mut::<4>(out, iq), chunk::<4>(q, iq), chunk::<3>(v, iv))
                else {
                    continue;
                };
                let q1 = (Quat::from_xyzw(qj) * quat_exp(Vec3::from_slice(vj))).normalized();
                q1.write_xyzw(o);
            }
            JointType::FreeFlyer => {
                let (Some(o), Some(qj), Some(vj)) =
                    (chunk_mut::<7>(out, iq), chunk::<7>(q, iq), chunk::<6>(v, iv))
                else {
                    continue;
                };
                let q0 = Quat::from_xyzw(&qj[3..7]);
                let m0 = Se3::new(q0.to_rotation(), Vec3::from_slice(&qj[0..3]));
                let w = Vec3::from_slice(&vj[3..6]);
                let dt = so3_left_jacobian(w) * Vec3::from_slice(&vj[0..3]);
                let p1 = m0.act_point(dt);
                let q1 = (q0 * quat_exp(w)).normalized();
                p1.write_to(&mut o[0..3]);
                q1.write_xyzw(&mut o[3..7]);
            }
        }
    }
    Ok(())
}

/// `x[i..i + N]` as an array (`None` past the end).
#[inline(always)]
fn chunk<const N: usize>(x: &[f64], i: usize) -> Option<&[f64; N]> {
    x.get(i..).and_then(|s| s.first_chunk::<N>())
}

/// `x[i..i + N]` as a mutable array (`None` past the end).
#[inline(always)]
fn chunk_mut<const N: usize>(x: &mut [f64], i: usize) -> Option<&mut [f64; N]> {
    x.get_mut(i..).and_then(|s| s.first_chunk_mut::<N>())
}

/// `out = q1 ⊖ q0` (nv): the velocity that takes `q0` to `q1` in unit time. `q0`, `q1`: nq.
pub fn difference(model: &Model, q0: &[f64], q1: &[f64], out: &mut [f64]) -> Result<(), DynamicsError> {
    check::configuration(model, q0)?;
    check::configuration(model, q1)?;
    check_out("out", out, model.nv)?;
    for j in 1..model.njoints {
        let (iq, iv) = (model.idx_q[j], model.idx_v[j]);
        let (a, b) = (&q0[iq..iq + model.nqs[j]], &q1[iq..iq + model.nqs[j]]);
        let o = &mut out[iv..iv + model.nvs[j]];
        match model.joints[j] {
            JointType::Revolute(_) | JointType::Prismatic(_) => o[0] = b[0] - a[0],
            JointType::RevoluteUnbounded(_) => {
                o[0] = (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1])
            }
            JointType::Spherical => {
                let r0 = Quat::from_xyzw(a).to_rotation();
                let r1 = Quat::from_xyzw(b).to_rotation();
                log3(&r0.transpose_mul(&r1)).write_to(o);
            }
            JointType::FreeFlyer => {
                let m0 = Se3::new(
                    Quat::from_xyzw(&a[3..7]).to_rotation(),
                    Vec3::from_slice(&a[0..3]),
                );
                let m1 = Se3::new(
                    Quat::from_xyzw(&b[3..7]).to_rotation(),
                    Vec3::from_slice(&b[0..3]),
                );
                log6(&m0.inv_mul(&m1)).write_to(o);
            }
        }
    }
    Ok(())
}

/// Normalises the quaternions and `(cos, sin)` pairs of `q` (nq) in place. Fails on wrong length or NaN.
pub fn normalize(model: &Model, q: &mut [f64]) -> Result<(), DynamicsError> {
    check::vector("q", q, model.nq)?;
    for j in 1..model.njoints {
        let iq = model.idx_q[j];
        let r = match model.joints[j] {
            JointType::FreeFlyer => iq + 3..iq + 7,
            JointType::Spherical => iq..iq + 4,
            JointType::RevoluteUnbounded(_) => iq..iq + 2,
            _ => continue,
        };
        let n = q[r.clone()].iter().map(|x| x * x).sum::<f64>().sqrt();
        if n < 1e-12 {
            return Err(DynamicsError::UnnormalizedQuaternion {
                joint: model.names[j].clone(),
                index: r.start,
                norm: n,
            });
        }
        q[r].iter_mut().for_each(|x| *x /= n);
    }
    Ok(())
}

/// A random configuration into `out` (nq), drawing from `uniform` (values in `[0, 1)`): joints uniformly
/// within their position limits (`[-π, π]` where unbounded; free-flyer translation in `[-1, 1]` m), rotations
/// uniformly on SO(3).
pub fn random_configuration(
    model: &Model,
    uniform: &mut dyn FnMut() -> f64,
    out: &mut [f64],
) -> Result<(), DynamicsError> {
    check_out("out", out, model.nq)?;
    let range = |lo: f64, hi: f64, fallback: f64, u: &mut dyn FnMut() -> f64| {
        let (lo, hi) = (
            if lo.is_finite() { lo } else { -fallback },
            if hi.is_finite() { hi } else { fallback },
        );
        lo + (hi - lo) * u()
    };
    let rand_quat = |u: &mut dyn FnMut() -> f64| {
        // Shoemake's uniform unit quaternion.
        let (u1, u2, u3) = (u(), u(), u());
        let tau = 2.0 * core::f64::consts::PI;
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        Quat::new(
            a * (tau * u2).sin(),
            a * (tau * u2).cos(),
            b * (tau * u3).sin(),
            b * (tau * u3).cos(),
        )
    };
    for j in 1..model.njoints {
        let iq = model.idx_q[j];
        let lo = &model.lower_position_limit;
        let hi = &model.upper_position_limit;
        match model.joints[j] {
            JointType::Revolute(_) => out[iq] = range(lo[iq], hi[iq], core::f64::consts::PI, uniform),
            JointType::Prismatic(_) => out[iq] = range(lo[iq], hi[iq], 1.0, uniform),
            JointType::RevoluteUnbounded(_) => {
                let t = range(-core::f64::consts::PI, core::f64::consts::PI, 0.0, uniform);
                out[iq] = t.cos();
                out[iq + 1] = t.sin();
            }
            JointType::Spherical => rand_quat(uniform).write_xyzw(&mut out[iq..iq + 4]),
            JointType::FreeFlyer => {
                for k in 0..3 {
                    out[iq + k] = range(lo[iq + k], hi[iq + k], 1.0, uniform);
                }
                rand_quat(uniform).write_xyzw(&mut out[iq + 3..iq + 7]);
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The libm form `quat_exp` had: `sin_cos(t/2)`, `sin(t/2)/t` (its Taylor series below t = 1e-6).
    fn quat_exp_libm(w: Vec3) -> Quat {
        let t = w.norm();
        let (s, c) = (0.5 * t).sin_cos();
        let k = if t < 1e-6 { 0.5 - t * t / 48.0 } else { s / t };
        Quat::new(w.x * k, w.y * k, w.z * k, c)
    }

    #[test]
    fn quat_exp_polynomials_match_libm_within_an_ulp_or_two() {
        // 20000 rotation vectors of norms 1e-9 to π/2 (the polynomial range), and the boundary itself:
        // every component within 2.3e-16 (one ulp of 1) of libm's form; measured worst 1.1e-16. Negative
        // control: C1 changed by 1e-14 (4.1666666666666e-2 -> 4.1666666666676e-2) gives 3.8e-15 and fails.
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut worst = 0.0f64;
        for i in 0..20_001 {
            let dir = Vec3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
            let norm = if i == 20_000 {
                core::f64::consts::FRAC_PI_2
            } else {
                10f64
                    .powf(-9.0 + 9.196 * uniform())
                    .min(core::f64::consts::FRAC_PI_2)
            };
            let w = dir * (norm / dir.norm());
            let (a, b) = (quat_exp(w), quat_exp_libm(w));
            for (x, y) in [(a.x, b.x), (a.y, b.y), (a.z, b.z), (a.w, b.w)] {
                worst = worst.max((x - y).abs());
            }
        }
        assert!(worst <= 2.3e-16, "worst difference {worst:e}");
    }
}
