//! [`ContactKind`]: how the coefficients of one contact point map to its force, and their bounds.

use faer::MatMut;
use mrqp_spatial::{Mat3, Vec3};

use crate::{ContactError, FrictionCone, check};

/// The bound of a bilateral (grasp) contact: every force component in the contact frame lies in
/// `[−max_force, max_force]` (N). `+∞` is allowed (an unbounded grasp).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BilateralBounds {
    max_force: f64,
}

impl BilateralBounds {
    /// Bounds `|f_i| ≤ max_force` on each of the three force components.
    ///
    /// Error: [`ContactError::InvalidForceBound`] unless `max_force > 0` (NaN is rejected, `+∞` accepted).
    pub fn new(max_force: f64) -> Result<Self, ContactError> {
        if max_force > 0.0 {
            Ok(BilateralBounds { max_force })
        } else {
            Err(ContactError::InvalidForceBound { max_force })
        }
    }

    /// The bound (N).
    #[inline]
    pub fn max_force(&self) -> f64 {
        self.max_force
    }
}

/// How a contact point's coefficients `λ_p` give its force `f_p = G_p λ_p`, and the bounds on `λ_p`.
///
/// See `docs/adr/0005-contact-model.md` for the choice of the bilateral model.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactKind {
    /// A contact that can only push (feet on the ground): `G_p` holds the `n` generators of a
    /// [`FrictionCone`] and `λ_p ≥ 0` (n coefficients per point).
    Unilateral(FrictionCone),
    /// A contact that can push and pull (a hand grasping the pole): `G_p` is the contact frame's rotation
    /// `[t₁ t₂ n]`, so `λ_p` is the point force in the contact frame, each component in
    /// `[−max_force, max_force]` (3 coefficients per point).
    Bilateral(BilateralBounds),
    /// A contact that can only push, with the exact Coulomb cone: `G_p = [t₁ t₂ n]` as for a bilateral
    /// contact (λ_p is the point force in the contact frame, 3 coefficients per point, unbounded boxes), and
    /// the second-order cone `(μ λ_z, λ_x, λ_y) ∈ K₃`, i.e. `‖(λ_x, λ_y)‖ ≤ μ λ_z` (which implies `λ_z ≥ 0`),
    /// is imposed by the QP (it needs a conic solver; see [`crate::SocFrictionRows`]).
    UnilateralSoc {
        /// Friction coefficient `μ > 0`.
        mu: f64,
    },
}

impl ContactKind {
    /// A unilateral contact with the inscribed pyramid of `n_generators` edges (see [`FrictionCone::new`]).
    pub fn unilateral(mu: f64, n_generators: usize) -> Result<Self, ContactError> {
        Ok(ContactKind::Unilateral(FrictionCone::new(mu, n_generators)?))
    }

    /// A bilateral contact with `|f_i| ≤ max_force` (see [`BilateralBounds::new`]).
    pub fn bilateral(max_force: f64) -> Result<Self, ContactError> {
        Ok(ContactKind::Bilateral(BilateralBounds::new(max_force)?))
    }

    /// A unilateral contact with the exact (second-order) friction cone of coefficient `mu`.
    ///
    /// Error: [`ContactError::InvalidFriction`] unless `mu` is finite and `> 0`.
    pub fn unilateral_soc(mu: f64) -> Result<Self, ContactError> {
        if !(mu.is_finite() && mu > 0.0) {
            return Err(ContactError::InvalidFriction { mu });
        }
        Ok(ContactKind::UnilateralSoc { mu })
    }

    /// True for a contact that can only push ([`ContactKind::Unilateral`], [`ContactKind::UnilateralSoc`]).
    #[inline]
    pub fn is_unilateral(&self) -> bool {
        matches!(
            self,
            ContactKind::Unilateral(_) | ContactKind::UnilateralSoc { .. }
        )
    }

    /// The friction coefficient of a [`ContactKind::UnilateralSoc`] contact, whose coefficients must be kept
    /// in the cone `(μ λ_z, λ_x, λ_y) ∈ K₃` at each point; `None` for the other kinds.
    #[inline]
    pub fn second_order_cone(&self) -> Option<f64> {
        match self {
            ContactKind::UnilateralSoc { mu } => Some(*mu),
            _ => None,
        }
    }

    /// `‖(f_x, f_y)‖ − μ f_z` (N) of the point force `f` in the contact frame: `≤ 0` inside the exact cone.
    /// For a pyramid it is the exact cone of the pyramid's `μ` (the inscribed pyramid lies inside it); `−∞`
    /// for a bilateral contact (no friction limit).
    pub fn cone_violation(&self, f_contact: Vec3) -> f64 {
        let mu = match self {
            ContactKind::Unilateral(cone) => cone.mu(),
            ContactKind::UnilateralSoc { mu } => *mu,
            ContactKind::Bilateral(_) => return f64::NEG_INFINITY,
        };
        f_contact.x.hypot(f_contact.y) - mu * f_contact.z
    }

    /// Number of coefficients per contact point (`n` generators, or 3 for a bilateral contact).
    #[inline]
    pub fn coefficients_per_point(&self) -> usize {
        match self {
            ContactKind::Unilateral(cone) => cone.n_generators(),
            ContactKind::Bilateral(_) | ContactKind::UnilateralSoc { .. } => 3,
        }
    }

    /// Bounds `(lower, upper)` of every coefficient: `(0, +∞)` for a unilateral (pyramid) contact,
    /// `(−max_force, max_force)` for a bilateral one, `(−∞, +∞)` for the exact cone (the cone bounds them).
    #[inline]
    pub fn coefficient_bounds(&self) -> (f64, f64) {
        match self {
            ContactKind::Unilateral(_) => (0.0, f64::INFINITY),
            ContactKind::Bilateral(b) => (-b.max_force, b.max_force),
            ContactKind::UnilateralSoc { .. } => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }

    /// Writes `sign · G_p` (3 × coefficients_per_point) seen from a frame with `frame_from_contact = R`.
    ///
    /// Error: [`ContactError::WrongSize`].
    pub fn point_generators_into(
        &self,
        frame_from_contact: &Mat3,
        sign: f64,
        mut out: MatMut<'_, f64>,
    ) -> Result<(), ContactError> {
        check::shape(
            "point generators (3 x coefficients_per_point)",
            &out,
            3,
            self.coefficients_per_point(),
        )?;
        self.write_point_generators(frame_from_contact, sign, &mut out, 0);
        Ok(())
    }

    /// Writes `sign · R G_p^contact` into columns `col0 ..` of `out` (shape checked by the caller).
    pub(crate) fn write_point_generators(&self, r: &Mat3, sign: f64, out: &mut MatMut<'_, f64>, col0: usize) {
        match self {
            ContactKind::Unilateral(cone) => cone.write_generators(r, sign, out, col0),
            ContactKind::Bilateral(_) | ContactKind::UnilateralSoc { .. } => {
                for c in 0..3 {
                    for i in 0..3 {
                        out[(i, col0 + c)] = sign * r.m[i][c];
                    }
                }
            }
        }
    }

    /// `G_p^contact λ_p`: the point force in the contact frame (length checked by the caller).
    pub(crate) fn point_force_in_contact(&self, lambda_p: &[f64]) -> Vec3 {
        match self {
            ContactKind::Unilateral(cone) => cone.force_in_contact(lambda_p),
            ContactKind::Bilateral(_) | ContactKind::UnilateralSoc { .. } => {
                Vec3::new(lambda_p[0], lambda_p[1], lambda_p[2])
            }
        }
    }
}
