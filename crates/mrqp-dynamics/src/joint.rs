//! Joint models: configuration and velocity sizes, the joint transform `M(q)` and the motion subspace `S`.
//!
//! For a joint `i` with parent `λ(i)`, `λ(i)_from_i = placement_i · M_i(q_i)` and the joint velocity
//! `v_J = S_i q̇_i` is expressed in the child (joint `i`) frame. `S` is constant in that frame for every joint
//! type here, so there is no bias term `c_J` (Pinocchio's `c` is zero for them too).

use mrqp_spatial::trig::sin_cos;
use mrqp_spatial::{Force, Mat3, Motion, Quat, Se3, Vec3};

/// A joint axis, specialised when aligned with a coordinate axis (faster transforms, as Pinocchio's RX/RY/RZ).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axis {
    /// +x.
    X,
    /// +y.
    Y,
    /// +z.
    Z,
    /// Any other unit axis.
    Unaligned(Vec3),
}

impl Axis {
    /// Classifies a unit axis (exact match only, so that results equal Pinocchio's to the bit pattern used).
    pub fn from_unit(a: Vec3) -> Axis {
        if a == Vec3::X {
            Axis::X
        } else if a == Vec3::Y {
            Axis::Y
        } else if a == Vec3::Z {
            Axis::Z
        } else {
            Axis::Unaligned(a)
        }
    }
    /// The unit vector.
    #[inline(always)]
    pub fn vector(&self) -> Vec3 {
        match self {
            Axis::X => Vec3::X,
            Axis::Y => Vec3::Y,
            Axis::Z => Vec3::Z,
            Axis::Unaligned(a) => *a,
        }
    }
    /// Rotation by `angle` about this axis, from `(sin, cos)`.
    #[inline(always)]
    fn rotation(&self, s: f64, c: f64) -> Mat3 {
        match self {
            Axis::X => Mat3::from_rows([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]),
            Axis::Y => Mat3::from_rows([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]),
            Axis::Z => Mat3::from_rows([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]),
            Axis::Unaligned(a) => {
                let t = 1.0 - c;
                let (x, y, z) = (a.x, a.y, a.z);
                Mat3::from_rows([
                    [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
                    [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
                    [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
                ])
            }
        }
    }
}

/// `R · rot(θ)` for a rotation mixing columns i and j: `col_i' = c col_i + s col_j`,
/// `col_j' = -s col_i + c col_j`.
#[inline(always)]
fn rotate_cols(r: &Mat3, i: usize, j: usize, s: f64, c: f64) -> Mat3 {
    let mut out = *r;
    for row in 0..3 {
        let (a, b) = (r.m[row][i], r.m[row][j]);
        out.m[row][i] = c * a + s * b;
        out.m[row][j] = -s * a + c * b;
    }
    out
}

/// `x · (rot(θ), 0)` from `(sin θ, cos θ)`: for an axis-aligned axis two columns of `x`'s rotation mixed (12
/// products instead of a 3 x 3 product), inlined at the call so that nothing moves through memory.
#[inline(always)]
fn rotated(x: &Se3, ax: &Axis, s: f64, c: f64) -> Se3 {
    let r = &x.rotation;
    let rot = match ax {
        Axis::X => rotate_cols(r, 1, 2, s, c),
        Axis::Y => rotate_cols(r, 2, 0, s, c),
        Axis::Z => rotate_cols(r, 0, 1, s, c),
        Axis::Unaligned(_) => *r * ax.rotation(s, c),
    };
    Se3::new(rot, x.translation)
}

/// The type of a moving joint of a compiled [`crate::Model`] (fixed joints are merged away).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum JointType {
    /// 6-DoF free-flyer: q `[x, y, z, qx, qy, qz, qw]`, v `[v; ω]` local.
    FreeFlyer,
    /// Ball joint: q `[qx, qy, qz, qw]`, v = ω local.
    Spherical,
    /// Revolute about an axis, bounded: q = θ.
    Revolute(Axis),
    /// Revolute about an axis, unbounded: q = `[cos θ, sin θ]`.
    RevoluteUnbounded(Axis),
    /// Prismatic along an axis: q = d.
    Prismatic(Axis),
}

impl JointType {
    /// Configuration size.
    #[inline(always)]
    pub fn nq(&self) -> usize {
        match self {
            JointType::FreeFlyer => 7,
            JointType::Spherical => 4,
            JointType::Revolute(_) | JointType::Prismatic(_) => 1,
            JointType::RevoluteUnbounded(_) => 2,
        }
    }
    /// Velocity size.
    #[inline(always)]
    pub fn nv(&self) -> usize {
        match self {
            JointType::FreeFlyer => 6,
            JointType::Spherical => 3,
            _ => 1,
        }
    }
    /// `M(q)`: placement of the child frame in the joint frame, for the joint's slice of q.
    #[inline(always)]
    pub fn transform(&self, q: &[f64]) -> Se3 {
        match self {
            JointType::FreeFlyer => Se3::new(
                Quat::from_xyzw(&q[3..7]).to_rotation(),
                Vec3::new(q[0], q[1], q[2]),
            ),
            JointType::Spherical => Se3::new(Quat::from_xyzw(&q[0..4]).to_rotation(), Vec3::ZERO),
            JointType::Revolute(ax) => {
                let (s, c) = sin_cos(q[0]);
                Se3::new(ax.rotation(s, c), Vec3::ZERO)
            }
            JointType::RevoluteUnbounded(ax) => Se3::new(ax.rotation(q[1], q[0]), Vec3::ZERO),
            JointType::Prismatic(ax) => Se3::new(Mat3::IDENTITY, ax.vector() * q[0]),
        }
    }
    /// `placement · M(q)` without forming `M(q)` when the joint type allows a cheaper product (axis-aligned
    /// revolute joints touch two columns of the rotation; prismatic joints only the translation).
    #[inline(always)]
    pub fn placed_transform(&self, placement: &Se3, q: &[f64]) -> Se3 {
        match self {
            JointType::Revolute(ax) => {
                let (s, c) = sin_cos(q[0]);
                rotated(placement, ax, s, c)
            }
            JointType::RevoluteUnbounded(ax) => rotated(placement, ax, q[1], q[0]),
            JointType::Prismatic(ax) => Se3::new(
                placement.rotation,
                placement.translation + placement.rotation * (ax.vector() * q[0]),
            ),
            // A ball joint does not move the joint origin: `P · (R(q), 0) = (P_R R(q), P_t)`.
            JointType::Spherical => Se3::new(
                placement.rotation * Quat::from_xyzw(&q[0..4]).to_rotation(),
                placement.translation,
            ),
            JointType::FreeFlyer => *placement * self.transform(q),
        }
    }
    /// `(placement · M(q), parent · placement · M(q))`: the joint's placement in its parent and, for `parent`
    /// the parent's placement in some frame, the joint's in that frame.
    ///
    /// `unrotated` must be `placement.rotation == Mat3::IDENTITY` (`Model::placement_unrotated`: a URDF joint
    /// origin without `rpy`, as every moving joint of JVRC-1). Then an axis-aligned revolute joint's rotation
    /// mixes two columns of the parent's rotation directly: 12 products instead of 12 for `P · rot(θ)` and
    /// 27 for the chain. The result is that of the two products (the terms they add are exact zeros).
    #[inline(always)]
    pub(crate) fn placed_and_chained(
        &self,
        placement: &Se3,
        unrotated: bool,
        parent: &Se3,
        q: &[f64],
    ) -> (Se3, Se3) {
        debug_assert_eq!(unrotated, placement.rotation == Mat3::IDENTITY);
        if unrotated
            && let JointType::Revolute(ax) = self
            && !matches!(ax, Axis::Unaligned(_))
        {
            let t = placement.translation;
            let (s, c) = sin_cos(q[0]);
            let o = rotated(parent, ax, s, c);
            return (
                Se3::new(ax.rotation(s, c), t),
                Se3::new(o.rotation, parent.act_point(t)),
            );
        }
        let li = self.placed_transform(placement, q);
        (li, *parent * li)
    }
    /// Column `k` of `S` mapped to the world by `world_from_joint` (`world_from_joint · S_k`), without the
    /// general motion transform.
    #[inline(always)]
    pub fn world_subspace_column(&self, o: &Se3, k: usize) -> Motion {
        self.world_subspace_column_on(self.unit_axis(), o, k)
    }

    /// The unit axis of a revolute or prismatic joint; zero for a free-flyer or ball joint.
    #[inline(always)]
    pub(crate) fn unit_axis(&self) -> Vec3 {
        match self {
            JointType::Revolute(ax) | JointType::RevoluteUnbounded(ax) | JointType::Prismatic(ax) => {
                ax.vector()
            }
            JointType::FreeFlyer | JointType::Spherical => Vec3::ZERO,
        }
    }

    /// [`JointType::world_subspace_column`] with the joint's unit axis given apart (`Model::joint_axes`), so
    /// that no float of the enum's payload is read. The payload of a variant without an axis (and the vector
    /// of `Axis::X`) is not initialised memory: measured, it held the allocator's free-list pointers, which
    /// read as f64 are subnormal, and the compiler computes `R a` before branching on the variant. On the
    /// Intel machine every such multiplication took a microcode assist: the CoM Jacobian of the 22-ball-joint
    /// human took 4.7 µs instead of 0.75 µs (ADR 0021).
    #[inline(always)]
    pub(crate) fn world_subspace_column_on(&self, axis: Vec3, o: &Se3, k: usize) -> Motion {
        let r = &o.rotation;
        let angular = |w: Vec3| Motion::new(o.translation.cross(w), w);
        let axis_col = |ax: &Axis| match ax {
            Axis::X => r.col(0),
            Axis::Y => r.col(1),
            Axis::Z => r.col(2),
            Axis::Unaligned(_) => *r * axis,
        };
        match self {
            JointType::FreeFlyer => {
                if k < 3 {
                    Motion::new(r.col(k), Vec3::ZERO)
                } else {
                    angular(r.col(k - 3))
                }
            }
            JointType::Spherical => angular(r.col(k)),
            JointType::Revolute(ax) | JointType::RevoluteUnbounded(ax) => angular(axis_col(ax)),
            JointType::Prismatic(ax) => Motion::new(axis_col(ax), Vec3::ZERO),
        }
    }
    /// `S q̇` for the joint's slice of a velocity-sized vector.
    #[inline(always)]
    pub fn motion(&self, qd: &[f64]) -> Motion {
        match self {
            JointType::FreeFlyer => Motion::from_slice(&qd[0..6]),
            JointType::Spherical => Motion::new(Vec3::ZERO, Vec3::new(qd[0], qd[1], qd[2])),
            JointType::Revolute(ax) | JointType::RevoluteUnbounded(ax) => {
                Motion::new(Vec3::ZERO, ax.vector() * qd[0])
            }
            JointType::Prismatic(ax) => Motion::new(ax.vector() * qd[0], Vec3::ZERO),
        }
    }
    /// Column `k` of `S` (`k < nv`), a motion in the child frame.
    #[inline(always)]
    pub fn subspace_column(&self, k: usize) -> Motion {
        match self {
            JointType::FreeFlyer => {
                let mut a = [0.0; 6];
                a[k] = 1.0;
                Motion::from_slice(&a)
            }
            JointType::Spherical => {
                let mut w = Vec3::ZERO;
                w[k] = 1.0;
                Motion::new(Vec3::ZERO, w)
            }
            JointType::Revolute(ax) | JointType::RevoluteUnbounded(ax) => {
                Motion::new(Vec3::ZERO, ax.vector())
            }
            JointType::Prismatic(ax) => Motion::new(ax.vector(), Vec3::ZERO),
        }
    }
    /// When the columns of `S` are consecutive unit coordinate vectors `e_k, e_{k+1}, ...` of `[v; ω]`, the
    /// first index `k` (free-flyer 0, spherical 3, axis-aligned revolute `3 + axis`, prismatic `axis`).
    #[inline(always)]
    pub fn subspace_start(&self) -> Option<usize> {
        let axis_index = |ax: &Axis| match ax {
            Axis::X => Some(0),
            Axis::Y => Some(1),
            Axis::Z => Some(2),
            Axis::Unaligned(_) => None,
        };
        match self {
            JointType::FreeFlyer => Some(0),
            JointType::Spherical => Some(3),
            JointType::Revolute(ax) | JointType::RevoluteUnbounded(ax) => axis_index(ax).map(|i| i + 3),
            JointType::Prismatic(ax) => axis_index(ax),
        }
    }
    /// `Sᵀ f`, written into `out[..nv]`.
    #[inline(always)]
    pub fn project_force(&self, f: &Force, out: &mut [f64]) {
        match self {
            JointType::FreeFlyer => f.write_to(out),
            JointType::Spherical => f.angular.write_to(out),
            JointType::Revolute(ax) | JointType::RevoluteUnbounded(ax) => out[0] = ax.vector().dot(f.angular),
            JointType::Prismatic(ax) => out[0] = ax.vector().dot(f.linear),
        }
    }
}
