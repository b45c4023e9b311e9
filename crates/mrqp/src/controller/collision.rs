//! Collision avoidance: convex geometries on entity frames and one velocity damper per pair of geometries
//! (robot vs human, or two links of one entity).
//!
//! Each step, for every pair `(A, B)` with signed distance `d`, witness points `p_A`, `p_B` and unit normal `n`
//! from A to B (world frame, [`mrqp_collision::distance`]), the witness points are treated as attached to
//! their frames, `J_p = J_lin + [ω-column] × r` with `r = p − o_frame` (LOCAL_WORLD_ALIGNED, 3 × nv), and the
//! damper of [`CollisionDamper`] adds one inequality row
//!
//! ```text
//! nᵀ J_B q̈_B − nᵀ J_A q̈_A ≥ (−ξ (d − d_s)/(d_i − d_s) − ḋ)/Δt − nᵀ((J̇v)_B − (J̇v)_A),   while d < d_i,
//! ```
//!
//! with `ḋ = nᵀ(v_B − v_A)`; the row is inactive (`−∞`) beyond the interaction distance `d_i`. Within one
//! entity the two sides share its acceleration block: the row is written on `J_A − J_B`.

use faer::Mat;
use mrqp_collision::{CollisionData, CollisionModel, CollisionPair, GeometryRef};
use mrqp_dynamics::spatial::{Se3, Vec3};
use mrqp_tasks::{CollisionDamper, ContactSide, FrameState, VariableLayout};

use super::EntityRt;
use super::contacts::attached_point;
use super::resolve::Resolver;
use crate::builder::ControllerBuilder;
use crate::error::ControllerError;
use crate::handle::GeometryId;
use crate::output::CollisionOutput;

/// A frame carrying geometries, updated once per step.
struct Slot {
    entity: usize,
    frame: FrameState,
}

struct PairRt {
    slot_a: usize,
    slot_b: usize,
    /// Both geometries on one entity: the row is written on `J_A − J_B`.
    same_entity: bool,
    damper: CollisionDamper,
    /// Witness-point Jacobians (6 × nv of each side's entity).
    jac_a: Mat<f64>,
    jac_b: Mat<f64>,
    /// `J_A − J_B` (3 × nv) for a pair within one entity.
    difference: Mat<f64>,
}

/// Every collision pair of a controller and its preallocated storage.
pub(super) struct Collisions {
    /// All geometries of all entities in one model; a geometry's `link` is its [`Slot`] index.
    model: CollisionModel,
    slots: Vec<Slot>,
    placements: Vec<Se3>,
    data: CollisionData,
    pairs: Vec<PairRt>,
}

impl Collisions {
    /// Resolves the builder's geometries and pairs against the entities. Errors: unknown entity, frame or
    /// geometry name, duplicate names, invalid damper parameters.
    pub(super) fn new(
        b: &ControllerBuilder,
        r: &Resolver<'_>,
        geometry_index: impl Fn(GeometryId) -> Result<usize, ControllerError>,
        layout: &VariableLayout,
        entities: &[EntityRt],
    ) -> Result<Self, ControllerError> {
        let mut model = CollisionModel::new();
        let mut slots: Vec<Slot> = Vec::new();
        // (entity, geometry name) of every geometry, in model order (the builder's).
        let mut owners: Vec<(usize, &str)> = Vec::with_capacity(b.geometries.len());
        for g in &b.geometries {
            let e = r.entity(g.entity)?;
            let entity = &b.entities[e].name;
            if owners.iter().any(|&(oe, name)| oe == e && name == g.name) {
                return Err(ControllerError::DuplicateName {
                    what: "collision geometry",
                    name: format!("{entity}/{}", g.name),
                });
            }
            let frame = r.frame(e, &g.frame)?;
            let slot = match slots
                .iter()
                .position(|s| s.entity == e && s.frame.frame == frame.frame)
            {
                Some(s) => s,
                None => {
                    slots.push(Slot { entity: e, frame });
                    slots.len() - 1
                }
            };
            model.add(format!("{entity}/{}", g.name), slot, g.geometry.clone())?;
            owners.push((e, &g.name));
        }
        let find = |g: GeometryId| -> Result<(usize, usize), ControllerError> {
            let k = geometry_index(g)?;
            Ok((owners[k].0, k))
        };
        let mut pairs = Vec::with_capacity(b.avoidances.len());
        let mut refs = Vec::with_capacity(b.avoidances.len());
        for p in &b.avoidances {
            let (ea, ga) = find(p.a)?;
            let (eb, gb) = find(p.b)?;
            if ga == gb {
                return Err(ControllerError::InvalidSetting {
                    what: "collision pair",
                    reason: "a geometry cannot be paired with itself",
                });
            }
            let same_entity = ea == eb;
            let damper = CollisionDamper::new(layout, ea, (!same_entity).then_some(eb), p.params, b.dt)?;
            let (nv_a, nv_b) = (entities[ea].model.nv, entities[eb].model.nv);
            pairs.push(PairRt {
                slot_a: model.geometries()[ga].link,
                slot_b: model.geometries()[gb].link,
                same_entity,
                damper,
                jac_a: Mat::zeros(6, nv_a),
                jac_b: Mat::zeros(6, nv_b),
                difference: Mat::zeros(if same_entity { 3 } else { 0 }, nv_a),
            });
            refs.push(CollisionPair {
                a: GeometryRef {
                    entity: 0,
                    geometry: ga,
                },
                b: GeometryRef {
                    entity: 0,
                    geometry: gb,
                },
            });
        }
        let data = CollisionData::new(&[&model], refs)?;
        Ok(Collisions {
            placements: vec![Se3::IDENTITY; slots.len()],
            model,
            slots,
            data,
            pairs,
        })
    }

    /// Number of pairs (one inequality row each).
    pub(super) fn len(&self) -> usize {
        self.pairs.len()
    }

    /// The damper rows, one per pair, in builder order.
    pub(super) fn rows(&self) -> impl Iterator<Item = &mrqp_tasks::ConstraintRows> {
        self.pairs.iter().map(|p| &p.damper.rows)
    }

    /// Distances, witness points and damper rows from the entities' kinematics of this step (their `Data`
    /// after `prepare_entity`). Allocation-free.
    pub(super) fn update(&mut self, entities: &[EntityRt]) -> Result<(), ControllerError> {
        if self.pairs.is_empty() {
            return Ok(());
        }
        for (s, x) in self.slots.iter_mut().zip(&mut self.placements) {
            let e = &entities[s.entity];
            s.frame.update(&e.model, &e.data)?;
            *x = s.frame.placement;
        }
        self.data.compute(&[&self.model], &[&self.placements])?;
        for (p, r) in self.pairs.iter_mut().zip(self.data.results()) {
            let fa = &self.slots[p.slot_a].frame;
            let fb = &self.slots[p.slot_b].frame;
            let (va, da) = attached_point(fa, r.point_a - fa.placement.translation, p.jac_a.as_mut());
            let (vb, db) = attached_point(fb, r.point_b - fb.placement.translation, p.jac_b.as_mut());
            if p.same_entity {
                let (ja, jb) = (p.jac_a.as_ref(), p.jac_b.as_ref());
                for c in 0..ja.ncols() {
                    for i in 0..3 {
                        p.difference[(i, c)] = ja[(i, c)] - jb[(i, c)];
                    }
                }
                let side = ContactSide {
                    jacobian: p.difference.as_ref(),
                    drift: da.linear - db.linear,
                    velocity: va.linear - vb.linear,
                    position: r.point_a,
                };
                p.damper.update(r.distance, r.normal, &side, None)?;
            } else {
                let side_a = ContactSide {
                    jacobian: p.jac_a.as_ref().subrows(0, 3),
                    drift: da.linear,
                    velocity: va.linear,
                    position: r.point_a,
                };
                let side_b = ContactSide {
                    jacobian: p.jac_b.as_ref().subrows(0, 3),
                    drift: db.linear,
                    velocity: vb.linear,
                    position: r.point_b,
                };
                p.damper.update(r.distance, r.normal, &side_a, Some(&side_b))?;
            }
        }
        Ok(())
    }

    /// Writes each pair's distance, witness points, normal and whether its row was active.
    pub(super) fn write_outputs(&self, out: &mut [CollisionOutput]) {
        for ((p, r), o) in self.pairs.iter().zip(self.data.results()).zip(out) {
            o.distance = r.distance;
            o.point_a = r.point_a;
            o.point_b = r.point_b;
            o.normal = r.normal;
            o.active = p.damper.rows.lower[0] > f64::NEG_INFINITY;
        }
    }
}

/// The output entry of a pair before any step.
pub(super) fn initial_output(name: &str) -> CollisionOutput {
    CollisionOutput {
        name: name.to_string(),
        distance: f64::INFINITY,
        point_a: Vec3::ZERO,
        point_b: Vec3::ZERO,
        normal: Vec3::Z,
        active: false,
    }
}
