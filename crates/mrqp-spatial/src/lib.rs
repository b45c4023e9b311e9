//! Spatial algebra for rigid-body dynamics, in Pinocchio's conventions.
//!
//! * [`Vec3`], [`Mat3`], [`Quat`]: small fixed-size math (row-major `Mat3`, quaternions stored `[x, y, z, w]`).
//! * [`Se3`]: a placement `a_from_b = (R, p)` maps coordinates in frame `b` to frame `a`: `x_a = R x_b + p`.
//! * [`Motion`] `[v; ω]` (linear first, then angular) and [`Force`] `[f; n]`, both 6-vectors expressed in some
//!   frame at that frame's origin.
//! * [`Inertia`]: spatial inertia `(m, c, I_c)` of a body in some frame (`c` the centre of mass, `I_c` the
//!   rotational inertia about `c`, in that frame's orientation).
//! * [`Mat6`]: a dense 6×6 matrix (articulated inertias).
//!
//! Actions of a placement `X = a_from_b = (R, p)`:
//!
//! ```text
//! motion:  X·[v; ω] = [R v + p × (R ω); R ω]
//! force:   X·[f; n] = [R f; R n + p × (R f)]
//! inertia: X·(m, c, I_c) = (m, R c + p, R I_c Rᵀ)
//! ```
//!
//! Cross products: `m₁ × m₂ = [ω₁ × v₂ + v₁ × ω₂; ω₁ × ω₂]`, `m ×* f = [ω × f; ω × n + v × f]`.
//! Exponential maps: [`exp3`], [`log3`] on SO(3) and [`exp6`], [`log6`] on SE(3), with the motion ordered
//! `[v; ω]` as in Pinocchio.
//!
//! [`trig::sin_cos`]: the joint angles' sine and cosine without a call into libm.
//!
//! This crate has no dependencies, performs no IO and no heap allocation. See `docs/adr/0001-small-math.md`.
//!
//! ```
//! use mrqp_spatial::{Se3, Vec3, Mat3, Motion};
//! let world_from_body = Se3::new(Mat3::rot_z(0.3), Vec3::new(1.0, 0.0, 0.5));
//! let v_body = Motion::new(Vec3::new(0.1, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0));
//! let v_world = world_from_body.act_motion(&v_body);
//! let back = world_from_body.act_inv_motion(&v_world);
//! assert!((back.linear - v_body.linear).norm() < 1e-14);
//! ```

mod explog;
mod force;
mod inertia;
mod mat3;
mod mat6;
mod motion;
mod quat;
mod se3;
pub mod trig;
mod vec3;

pub use explog::{exp3, exp6, log3, log6, so3_left_jacobian};
pub use force::Force;
pub use inertia::{Inertia, OriginInertia};
pub use mat3::Mat3;
pub use mat6::Mat6;
pub use motion::Motion;
pub use quat::Quat;
pub use se3::Se3;
pub use vec3::Vec3;
