//! The controller's contacts: their force blocks' bounds, their wrench maps `JᵀG` for the dynamics rows,
//! their kinematic rows, made and broken at run time.

use faer::{Mat, MatMut, MatRef};
use mrqp_contact::{BodyRef, Contact, Side};
use mrqp_dynamics::spatial::{Motion, Se3, Vec3};
use mrqp_tasks::{
    BlockRows, BoundRows, ContactKinematicRows, ContactTerm, FrameState, SurfaceOther, SurfaceSide,
    VariableBlock, VariableLayout,
};

use super::EntityRt;
use super::cones::ConeCuts;
use super::resolve::Resolver;
use crate::error::ControllerError;
use crate::spec::ContactSpec;

/// Largest number of contacts one entity can take part in, as either side (the contact terms of its
/// dynamics rows live in a fixed-size array on the stack, so that a step allocates nothing).
pub const MAX_CONTACTS_PER_ENTITY: usize = 16;

/// Side B of an entity-entity contact: the frame of the other entity and the point rigidly attached to it
/// that coincides with side A's frame at the anchor.
pub(super) struct OtherSide {
    pub(super) entity: usize,
    frame: FrameState,
    /// LOCAL_WORLD_ALIGNED Jacobian (6 × nv_B) of the attached point `world_from_frame_b · anchor`.
    point_jacobian: Mat<f64>,
    /// The wrench map about the attached point (6 × m), forces as side A receives them.
    wrench_map: Mat<f64>,
    /// `J_Pᵀ W` (nv_B × m), entering B's dynamics with sign −1.
    jt_g: Mat<f64>,
}

/// One contact at run time.
pub(super) struct ContactRt {
    pub(super) entity: usize,
    pub(super) contact: Contact,
    pub(super) frame: FrameState,
    pub(super) contact_from_frame: Se3,
    wrench_map: Mat<f64>,
    jt_g: Mat<f64>,
    pub(super) other: Option<OtherSide>,
    pub(super) rows: ContactKinematicRows,
    /// The coefficient bounds of the contact kind (when active).
    kind_bounds: BoundRows,
    /// The bounds given to the QP (the kind's when active, zero when inactive or kinematic-only).
    pub(super) bounds: BoundRows,
    pub(super) active: bool,
    /// Environment contact: `world_from_frame`; entity contact: `frame_b_from_frame_a`.
    pub(super) anchor: Option<Se3>,
    /// Rows only on accelerations imposed by the first stage of a cascade: left out of the QP.
    imposed_only: bool,
    /// Exact friction cone ([`ContactKind::UnilateralSoc`](mrqp_contact::ContactKind)): per point, the rows
    /// `(μ λ_z, λ_x, λ_y)` of its cone (constant, written at build); empty for the other kinds and when the
    /// cone is approximated by [`ConeCuts`] instead (active-set backend).
    pub(super) cones: Vec<BlockRows>,
    /// Exact friction cone solved by the active-set backend: the cut rows of its outer polyhedral
    /// approximation (ADR 0022).
    pub(super) cuts: Option<ConeCuts>,
}

/// A contact resolved against the entities, before the layout exists.
pub(super) struct Resolved {
    pub(super) entity: usize,
    frame: FrameState,
    pub(super) other: Option<(usize, FrameState)>,
    pub(super) contact: Contact,
}

/// Resolves a contact's handles and frames. Errors: foreign handle, unknown frame, both sides one entity.
pub(super) fn resolve(c: &ContactSpec, r: &Resolver<'_>) -> Result<Resolved, ControllerError> {
    let e = r.entity(c.entity)?;
    let frame = r.frame(e, &c.frame)?;
    let a = BodyRef::new(e, frame.frame);
    let (other, contact) = match &c.other {
        None => (
            None,
            Contact::with_environment(a, c.surface.clone(), c.kind.clone()),
        ),
        Some((other, other_frame)) => {
            let eb = r.entity(*other)?;
            if eb == e {
                return Err(ControllerError::InvalidSetting {
                    what: "entity contact",
                    reason: "the two sides must be different entities",
                });
            }
            let fb = r.frame(eb, other_frame)?;
            let b = BodyRef::new(eb, fb.frame);
            let contact = Contact::between(a, b, c.surface.clone(), c.kind.clone())?;
            (Some((eb, fb)), contact)
        }
    };
    Ok(Resolved {
        entity: e,
        frame,
        other,
        contact,
    })
}

impl ContactRt {
    /// The run-time contact `index` of the layout, from its resolved spec. `imposed` says which entities'
    /// accelerations a cascade's first stage imposes.
    pub(super) fn new(
        index: usize,
        p: Resolved,
        spec: &ContactSpec,
        layout: &VariableLayout,
        entities_nv: &[usize],
        gains: (f64, f64),
        kinematic_only: bool,
        imposed: &[usize],
        cones_as_cuts: bool,
    ) -> Result<Self, ControllerError> {
        let m = p.contact.n_coefficients();
        let mut kind_bounds = BoundRows::new(layout, VariableBlock::Force(index))?;
        p.contact
            .coefficient_bounds_into(&mut kind_bounds.lower, &mut kind_bounds.upper)?;
        let mut bounds = kind_bounds.clone();
        if kinematic_only || !spec.active {
            zero_bounds(&mut bounds);
        }
        let other_entity = p.other.as_ref().map(|o| o.0);
        let rows = ContactKinematicRows::surface(layout, p.entity, other_entity, gains.0, gains.1)?;
        let other = p.other.map(|(eb, fb)| OtherSide {
            entity: eb,
            frame: fb,
            point_jacobian: Mat::zeros(6, entities_nv[eb]),
            wrench_map: Mat::zeros(6, m),
            jt_g: Mat::zeros(entities_nv[eb], m),
        });
        let imposed_only = imposed.contains(&p.entity) && other_entity.is_none_or(|o| imposed.contains(&o));
        let mut cones = Vec::new();
        let mut cuts = None;
        if let Some(mu) = p.contact.kind().second_order_cone()
            && cones_as_cuts
        {
            cuts = Some(ConeCuts::new(layout, index, mu, p.contact.n_points())?);
        } else if let Some(mu) = p.contact.kind().second_order_cone() {
            for k in 0..p.contact.n_points() {
                let mut rows = BlockRows::new(layout, 3, &[VariableBlock::Force(index)])?;
                let mut d = rows.piece_mut(0);
                d[(0, 3 * k + 2)] = mu;
                d[(1, 3 * k)] = 1.0;
                d[(2, 3 * k + 1)] = 1.0;
                cones.push(rows);
            }
        }
        Ok(ContactRt {
            entity: p.entity,
            contact_from_frame: p.contact.surface().link_from_contact().inverse(),
            contact: p.contact,
            frame: p.frame,
            wrench_map: Mat::zeros(6, m),
            jt_g: Mat::zeros(entities_nv[p.entity], m),
            other,
            rows,
            kind_bounds,
            bounds,
            active: spec.active,
            anchor: None,
            imposed_only,
            cones,
            cuts,
        })
    }

    /// Makes or breaks the contact (bounds to the kind's or zero; the anchor is taken again at the next
    /// step). Returns whether anything changed.
    pub(super) fn set_active(&mut self, active: bool, kinematic_only: bool) -> bool {
        if self.active == active {
            return false;
        }
        self.active = active;
        self.anchor = None;
        if active && !kinematic_only {
            self.bounds.lower.copy_from_slice(&self.kind_bounds.lower);
            self.bounds.upper.copy_from_slice(&self.kind_bounds.upper);
        } else {
            zero_bounds(&mut self.bounds);
        }
        true
    }

    /// This step's frame placement, Jacobians, wrench maps `JᵀG` and kinematic rows (after the
    /// entities' kinematics). Allocation-free.
    pub(super) fn update(&mut self, entities: &[EntityRt]) -> Result<(), ControllerError> {
        let e = &entities[self.entity];
        self.frame.update(&e.model, &e.data)?;
        let placement = self.frame.placement;
        self.contact.wrench_matrix_into(
            Side::A,
            &placement,
            placement.translation,
            self.wrench_map.as_mut(),
        )?;
        transpose_product(
            self.frame.jacobian.as_ref(),
            self.wrench_map.as_ref(),
            &mut self.jt_g,
        );
        let side_a = SurfaceSide {
            jacobian: self.frame.jacobian.as_ref(),
            drift: self.frame.drift,
            velocity: self.frame.velocity,
            placement,
        };
        let enforced = self.active && !self.imposed_only;
        match &mut self.other {
            None => {
                let anchor = *self.anchor.get_or_insert(placement);
                self.rows
                    .update_surface(&side_a, SurfaceOther::Anchor(anchor), enforced)?;
            }
            Some(o) => {
                let eb = &entities[o.entity];
                o.frame.update(&eb.model, &eb.data)?;
                let world_from_b = o.frame.placement;
                let anchor = *self
                    .anchor
                    .get_or_insert_with(|| world_from_b.inverse() * placement);
                let attached = world_from_b * anchor;
                let r = attached.translation - world_from_b.translation;
                let (vel, drift) = attached_point(&o.frame, r, o.point_jacobian.as_mut());
                self.contact.wrench_matrix_into(
                    Side::A,
                    &placement,
                    attached.translation,
                    o.wrench_map.as_mut(),
                )?;
                transpose_product(o.point_jacobian.as_ref(), o.wrench_map.as_ref(), &mut o.jt_g);
                let side_b = SurfaceSide {
                    jacobian: o.point_jacobian.as_ref(),
                    drift,
                    velocity: vel,
                    placement: attached,
                };
                self.rows
                    .update_surface(&side_a, SurfaceOther::Entity(&side_b), enforced)?;
            }
        }
        Ok(())
    }
}

fn zero_bounds(b: &mut BoundRows) {
    b.lower.fill(0.0);
    b.upper.fill(0.0);
}

/// `out = jᵀ w` (j: 6 × nv, w: 6 × m, out: nv × m).
fn transpose_product(j: MatRef<'_, f64>, w: MatRef<'_, f64>, out: &mut Mat<f64>) {
    for col in 0..w.ncols() {
        let wc: [f64; 6] = std::array::from_fn(|i| w[(i, col)]);
        let dst = out.col_as_slice_mut(col);
        for (r, o) in dst.iter_mut().enumerate().take(j.ncols()) {
            let jr = j.col(r);
            let mut s = 0.0;
            match jr.try_as_col_major() {
                Some(jr) => {
                    for (a, b) in jr.as_slice()[..6].iter().zip(&wc) {
                        s += a * b;
                    }
                }
                None => {
                    for (i, b) in wc.iter().enumerate() {
                        s += jr[i] * b;
                    }
                }
            }
            *o = s;
        }
    }
}

/// The point rigidly attached to frame `b` at offset `r` (world axes, m): writes its LOCAL_WORLD_ALIGNED
/// Jacobian (`J_lin + J_ang × r` column-wise, `J_ang`) into `jac` and returns its velocity
/// `[v + ω × r; ω]` and classical drift `[a + α × r + ω × (ω × r); α]`.
pub(super) fn attached_point(b: &FrameState, r: Vec3, mut jac: MatMut<'_, f64>) -> (Motion, Motion) {
    let jb = b.jacobian.as_ref();
    for c in 0..jb.ncols() {
        let w = Vec3::new(jb[(3, c)], jb[(4, c)], jb[(5, c)]);
        let l = Vec3::new(jb[(0, c)], jb[(1, c)], jb[(2, c)]) + w.cross(r);
        jac[(0, c)] = l.x;
        jac[(1, c)] = l.y;
        jac[(2, c)] = l.z;
        jac[(3, c)] = w.x;
        jac[(4, c)] = w.y;
        jac[(5, c)] = w.z;
    }
    let (v, w) = (b.velocity.linear, b.velocity.angular);
    let (a, al) = (b.drift.linear, b.drift.angular);
    (
        Motion::new(v + w.cross(r), w),
        Motion::new(a + al.cross(r) + w.cross(w.cross(r)), al),
    )
}

/// A placeholder term (the arrays of terms are filled from the front).
pub(super) fn empty_term() -> ContactTerm<'static> {
    ContactTerm {
        contact: 0,
        sign: 1.0,
        jt_g: MatRef::from_column_major_slice(&[], 0, 0),
    }
}

/// The contact terms of an entity's dynamics rows: `+JᵀG` of each contact it carries (side A), `−J_PᵀW_P` of
/// each contact it is the other side of.
pub(super) fn fill_terms<'a>(
    ids: &[(usize, Side)],
    contacts: &'a [ContactRt],
    out: &mut [ContactTerm<'a>; MAX_CONTACTS_PER_ENTITY],
) -> usize {
    for (k, &(c, side)) in ids.iter().enumerate() {
        let jt_g = match (side, &contacts[c].other) {
            (Side::B, Some(o)) => o.jt_g.as_ref(),
            _ => contacts[c].jt_g.as_ref(),
        };
        out[k] = ContactTerm {
            contact: c,
            sign: side.sign(),
            jt_g,
        };
    }
    ids.len()
}
