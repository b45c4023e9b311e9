//! Constraints beyond the dynamics: [`ContactKinematicRows`], [`JointLimitDamper`], [`ComBoundDamper`]
//! (eq. 7 of the paper) and [`CollisionDamper`].
//!
//! # Velocity dampers
//!
//! For a distance `d(q)` that must stay above a security distance `d_s`, with interaction distance
//! `d_i > d_s` and damping `ξ` (m/s or rad/s), the damper of Tasks (`CollisionConstr`, `CoMIncPlaneConstr`)
//! bounds the distance rate after one step `Δt`:
//!
//! ```text
//! ḋ + d̈ Δt ≥ −ξ (d − d_s) / (d_i − d_s)        active only while d < d_i
//! ```
//!
//! With `d̈ = ∇d · (J q̈ + J̇ v)` this is one linear row in `q̈`. The paper's eq. 7 prints the left side as
//! `ḋ + Δ̈_dt`, which is this expression with the `d̈ Δt` term garbled. The automatic damping (`ξ = 0` given)
//! is `ξ = (d_i − d_s)/(d − d_s) · |ḋ| + ξ_off`, computed when the damper activates and held while it
//! stays active (so the bound starts at the current rate and decreases linearly to zero at `d_s`).

use faer::MatRef;
use mrqp_dynamics::spatial::{Motion, Se3, Vec3, log3};
use mrqp_dynamics::{Data, JointType, Model};

use crate::error::{TaskError, non_negative, positive, shaped, sized};
use crate::layout::{EntityId, VariableBlock, VariableLayout};
use crate::rows::{BoundRows, ConstraintRows};

/// Parameters of a velocity damper (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DamperParams {
    /// Interaction distance `d_i` (m), where the damper switches on.
    pub interaction: f64,
    /// Security distance `d_s < d_i` (m).
    pub security: f64,
    /// Damping `ξ` (m/s); `0` for the automatic damping.
    pub damping: f64,
    /// `ξ_off` of the automatic damping (m/s).
    pub damping_offset: f64,
}

impl DamperParams {
    fn check(&self) -> Result<(), TaskError> {
        non_negative("security distance", self.security)?;
        positive("interaction distance", self.interaction)?;
        non_negative("damping", self.damping)?;
        non_negative("damping offset", self.damping_offset)?;
        if self.interaction <= self.security {
            return Err(TaskError::InvalidParameter {
                what: "damper distances",
                reason: "interaction distance must exceed the security distance",
            });
        }
        Ok(())
    }
    /// The damper's velocity bound `−ξ (d − d_s)/(d_i − d_s)` for distance `d`, updating the held automatic
    /// damping `held` (None when inactive). Returns `None` when `d >= d_i`.
    fn bound(&self, d: f64, rate: f64, held: &mut Option<f64>) -> Option<f64> {
        let (di, ds) = (self.interaction, self.security);
        if d >= di {
            *held = None;
            return None;
        }
        let xi = if self.damping > 0.0 {
            self.damping
        } else {
            *held.get_or_insert_with(|| {
                let den = (d - ds).max(1e-9 * (di - ds));
                (di - ds) / den * rate.abs() + self.damping_offset
            })
        };
        Some(-xi * (d - ds) / (di - ds))
    }
}

/// One side of a point contact or collision pair: a point's LOCAL_WORLD_ALIGNED linear Jacobian
/// (3 × nv), drift `J̇ v` (m/s²), velocity (m/s) and position (m), world axes.
#[derive(Clone, Copy, Debug)]
pub struct ContactSide<'a> {
    /// `J_p` (3 × nv of the side's entity).
    pub jacobian: MatRef<'a, f64>,
    /// `(J̇ v)_p` (m/s²).
    pub drift: Vec3,
    /// `v_p` (m/s).
    pub velocity: Vec3,
    /// `x_p` (m).
    pub position: Vec3,
}

/// One side of a surface (6-D) contact: a frame's LOCAL_WORLD_ALIGNED Jacobian (6 × nv), drift, velocity
/// and placement (world axes).
#[derive(Clone, Copy, Debug)]
pub struct SurfaceSide<'a> {
    /// `J` (6 × nv), rows `[linear; angular]`.
    pub jacobian: MatRef<'a, f64>,
    /// `J̇ v` (m/s², rad/s²).
    pub drift: Motion,
    /// `[ṗ; ω]` (m/s, rad/s).
    pub velocity: Motion,
    /// `world_from_frame`.
    pub placement: Se3,
}

/// Side B of a surface contact's rows ([`ContactKinematicRows::update_surface`]).
#[derive(Clone, Copy, Debug)]
pub enum SurfaceOther<'a> {
    /// The fixed world: side A's frame is held at this placement (`world_from_anchor`).
    Anchor(Se3),
    /// A point of another entity (its Jacobian, drift, velocity and placement).
    Entity(&'a SurfaceSide<'a>),
}

fn blocks_ab(a: EntityId, b: Option<EntityId>) -> Result<Vec<VariableBlock>, TaskError> {
    let mut v = vec![VariableBlock::Acceleration(a)];
    if let Some(b) = b {
        if b == a {
            return Err(TaskError::InvalidParameter {
                what: "entities",
                reason: "the two sides must be different entities",
            });
        }
        v.push(VariableBlock::Acceleration(b));
    }
    Ok(v)
}

/// Kinematic contact rows (equalities), ADR 0006:
///
/// ```text
/// J_A q̈_A − J_B q̈_B = −(J̇v)_A + (J̇v)_B − K_d (v_A − v_B) − K_p (x_A − x_B)
/// ```
///
/// for a point (3 rows, `x` positions) or a surface (6 rows, `x_A − x_B := [p_A − p_B; log3(R_A R_Bᵀ)]`,
/// world axes). Without side B (an environment contact), its terms are zero (a fixed world point).
#[derive(Clone, Debug)]
pub struct ContactKinematicRows {
    dim: usize,
    has_b: bool,
    stiffness: f64,
    damping: f64,
    /// The rows (`lower = upper`).
    pub rows: ConstraintRows,
}

impl ContactKinematicRows {
    fn new(
        dim: usize,
        layout: &VariableLayout,
        a: EntityId,
        b: Option<EntityId>,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, TaskError> {
        non_negative("contact stiffness", stiffness)?;
        non_negative("contact damping", damping)?;
        let rows = ConstraintRows::new(layout, dim, &blocks_ab(a, b)?)?;
        Ok(ContactKinematicRows {
            dim,
            has_b: b.is_some(),
            stiffness,
            damping,
            rows,
        })
    }
    /// 3 rows of a point contact between entities `a` and `b` (or the world), gains `K_p` (1/s²), `K_d` (1/s).
    pub fn point(
        layout: &VariableLayout,
        a: EntityId,
        b: Option<EntityId>,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, TaskError> {
        Self::new(3, layout, a, b, stiffness, damping)
    }
    /// 6 rows of a surface contact.
    pub fn surface(
        layout: &VariableLayout,
        a: EntityId,
        b: Option<EntityId>,
        stiffness: f64,
        damping: f64,
    ) -> Result<Self, TaskError> {
        Self::new(6, layout, a, b, stiffness, damping)
    }

    fn check_b<T>(&self, b: &Option<T>) -> Result<(), TaskError> {
        if b.is_some() != self.has_b {
            return Err(TaskError::InvalidParameter {
                what: "contact side B",
                reason: "given for a contact built without it, or missing",
            });
        }
        Ok(())
    }

    fn write_jac(&mut self, piece: usize, j: MatRef<'_, f64>, sign: f64) -> Result<(), TaskError> {
        let mut p = self.rows.jacobian.piece_mut(piece);
        shaped("contact jacobian", j, self.dim, p.ncols())?;
        for c in 0..j.ncols() {
            for r in 0..self.dim {
                p[(r, c)] = sign * j[(r, c)];
            }
        }
        Ok(())
    }

    /// Writes the point rows. Allocation-free.
    pub fn update_point(
        &mut self,
        a: &ContactSide<'_>,
        b: Option<&ContactSide<'_>>,
    ) -> Result<(), TaskError> {
        if self.dim != 3 {
            return Err(TaskError::InvalidParameter {
                what: "contact rows",
                reason: "update_point on a surface contact",
            });
        }
        self.check_b(&b)?;
        self.write_jac(0, a.jacobian, 1.0)?;
        let (mut d, mut v, mut x) = (a.drift, a.velocity, a.position);
        if let Some(b) = b {
            self.write_jac(1, b.jacobian, -1.0)?;
            d -= b.drift;
            v -= b.velocity;
            x -= b.position;
        }
        let rhs = -d - v * self.damping - x * self.stiffness;
        if !rhs.is_finite() {
            return Err(TaskError::NonFinite {
                what: "contact state",
            });
        }
        for i in 0..3 {
            self.rows.lower[i] = rhs[i];
            self.rows.upper[i] = rhs[i];
        }
        Ok(())
    }

    /// Writes the surface rows, the only writer of them. Side B is the world, the frame held at
    /// `SurfaceOther::Anchor(world_from_anchor)` (then `x_A − x_B` is A's pose error to the anchor), or
    /// another entity's point. With `enforced = false` (a contact not made, or rows left to another stage)
    /// the rows are written with infinite sides, so they constrain nothing while the QP keeps its
    /// structure. Errors: side B of the wrong kind, non-finite state. Allocation-free.
    pub fn update_surface(
        &mut self,
        a: &SurfaceSide<'_>,
        b: SurfaceOther<'_>,
        enforced: bool,
    ) -> Result<(), TaskError> {
        if self.dim != 6 {
            return Err(TaskError::InvalidParameter {
                what: "contact rows",
                reason: "update_surface on a point contact",
            });
        }
        self.check_b(&matches!(b, SurfaceOther::Entity(_)).then_some(()))?;
        self.write_jac(0, a.jacobian, 1.0)?;
        let (mut d, mut v) = (a.drift, a.velocity);
        let other = match b {
            SurfaceOther::Entity(b) => {
                self.write_jac(1, b.jacobian, -1.0)?;
                d -= b.drift;
                v -= b.velocity;
                b.placement
            }
            SurfaceOther::Anchor(anchor) => anchor,
        };
        let ex = a.placement.translation - other.translation;
        let er = log3(&(a.placement.rotation * other.rotation.transpose()));
        if !(a.placement.is_finite() && other.is_finite() && d.is_finite() && v.is_finite()) {
            return Err(TaskError::NonFinite {
                what: "contact state",
            });
        }
        if !enforced {
            self.rows.lower.fill(f64::NEG_INFINITY);
            self.rows.upper.fill(f64::INFINITY);
            return Ok(());
        }
        let lin = -d.linear - v.linear * self.damping - ex * self.stiffness;
        let ang = -d.angular - v.angular * self.damping - er * self.stiffness;
        for i in 0..3 {
            self.rows.lower[i] = lin[i];
            self.rows.upper[i] = lin[i];
            self.rows.lower[3 + i] = ang[i];
            self.rows.upper[3 + i] = ang[i];
        }
        Ok(())
    }
}

/// Joint position limits as velocity dampers plus velocity limits, as bounds on an entity's acceleration
/// block (Tasks' `DamperJointLimitsConstr`), for 1-DoF joints (revolute, prismatic; continuous joints get
/// only their velocity limits). Free-flyer and spherical coordinates are left unbounded.
///
/// For a coordinate with limits `[q_min, q_max]` (range `ρ`), `d_i = p_i ρ`, `d_s = p_s ρ`
/// (defaults 0.1, 0.01), distances `d_low = q − q_min`, `d_up = q_max − q`, velocity limit `v_max`:
///
/// ```text
/// v_low = max(−ξ_low (d_low − d_s)/(d_i − d_s), −v_max)   (first term only while d_low < d_i)
/// v_up  = min( ξ_up  (d_up  − d_s)/(d_i − d_s),  v_max)
/// (v_low − v)/Δt ≤ q̈ ≤ (v_up − v)/Δt
/// ξ = (d_i − d_s)/(d − d_s) · |v| + ξ_off   (computed on activation, held while active; ξ_off = 0.5)
/// ```
///
/// If the two bounds cross (only possible with inconsistent limits), the lower is lowered to the upper.
#[derive(Clone, Debug)]
pub struct JointLimitDamper {
    coords: Vec<(usize, usize, f64, f64, f64, bool)>, // (iq, iv, lower, upper, vmax, has_position_limits)
    held: Vec<(Option<f64>, Option<f64>)>,
    interaction: f64,
    security: f64,
    offset: f64,
    dt: f64,
    nq: usize,
    nv: usize,
    /// The bounds on the acceleration block (rad/s² or m/s²).
    pub bounds: BoundRows,
}

impl JointLimitDamper {
    /// Dampers for `entity` (model `model`) with time step `dt` (s) and Tasks' recommended values
    /// (`p_i = 0.1`, `p_s = 0.01`, `ξ_off = 0.5`).
    pub fn new(layout: &VariableLayout, entity: EntityId, model: &Model, dt: f64) -> Result<Self, TaskError> {
        Self::with_params(layout, entity, model, dt, 0.1, 0.01, 0.5)
    }
    /// Dampers with explicit fractions of the range `p_i > p_s >= 0` and `ξ_off >= 0` (rad/s or m/s).
    pub fn with_params(
        layout: &VariableLayout,
        entity: EntityId,
        model: &Model,
        dt: f64,
        interaction_fraction: f64,
        security_fraction: f64,
        damping_offset: f64,
    ) -> Result<Self, TaskError> {
        positive("dt", dt)?;
        non_negative("security fraction", security_fraction)?;
        positive("interaction fraction", interaction_fraction)?;
        non_negative("damping offset", damping_offset)?;
        if interaction_fraction <= security_fraction {
            return Err(TaskError::InvalidParameter {
                what: "damper fractions",
                reason: "interaction fraction must exceed the security fraction",
            });
        }
        let nv = layout.entity(entity)?.nv;
        if nv != model.nv {
            return Err(TaskError::WrongSize {
                what: "model nv (entity block)",
                expected: nv,
                got: model.nv,
            });
        }
        let mut coords = Vec::new();
        for j in 1..model.njoints {
            let (iq, iv) = (model.idx_q[j], model.idx_v[j]);
            let vmax = model.velocity_limit[iv].abs();
            match model.joints[j] {
                JointType::Revolute(_) | JointType::Prismatic(_) => {
                    let (lo, up) = (model.lower_position_limit[iq], model.upper_position_limit[iq]);
                    let has = lo.is_finite() && up.is_finite() && up > lo;
                    coords.push((iq, iv, lo, up, vmax, has));
                }
                JointType::RevoluteUnbounded(_) => coords.push((iq, iv, 0.0, 0.0, vmax, false)),
                JointType::FreeFlyer | JointType::Spherical => {}
            }
        }
        Ok(JointLimitDamper {
            held: vec![(None, None); coords.len()],
            coords,
            interaction: interaction_fraction,
            security: security_fraction,
            offset: damping_offset,
            dt,
            nq: model.nq,
            nv,
            bounds: BoundRows::new(layout, VariableBlock::Acceleration(entity))?,
        })
    }

    /// Writes the bounds at state `(q, v)` (nq, nv). Allocation-free.
    pub fn update(&mut self, q: &[f64], v: &[f64]) -> Result<(), TaskError> {
        sized("q", q, self.nq)?;
        sized("v", v, self.nv)?;
        for (k, &(iq, iv, lo, up, vmax, has)) in self.coords.iter().enumerate() {
            let mut v_low = -vmax;
            let mut v_up = vmax;
            if has {
                let range = up - lo;
                let p = DamperParams {
                    interaction: self.interaction * range,
                    security: self.security * range,
                    damping: 0.0,
                    damping_offset: self.offset,
                };
                let (hl, hu) = &mut self.held[k];
                if let Some(b) = p.bound(q[iq] - lo, v[iv], hl) {
                    v_low = v_low.max(b);
                }
                if let Some(b) = p.bound(up - q[iq], v[iv], hu) {
                    v_up = v_up.min(-b);
                }
            }
            let upper = (v_up - v[iv]) / self.dt;
            let lower = ((v_low - v[iv]) / self.dt).min(upper);
            self.bounds.lower[iv] = lower;
            self.bounds.upper[iv] = upper;
        }
        Ok(())
    }
}

/// The CoM bound damper of eq. 7: for each half-plane `a · c_xy ≥ b` of the support polygon (H-form in the
/// ground plane, `a` normalised internally, world axes, m), with `d = a · c_xy − b`:
///
/// ```text
/// ḋ + d̈ Δt ≥ −ξ (d − d_s)/(d_i − d_s)    ⇔    a₃ᵀ J_com q̈ ≥ (−ξ (d − d_s)/(d_i − d_s) − ḋ)/Δt − a₃ᵀ J̇_com v
/// ```
///
/// (`a₃ = (a_x, a_y, 0)`, `ḋ = a₃ · ċ`), one inequality row per half-plane, active while `d < d_i`. Rows
/// are preallocated for `capacity` half-planes; unused rows are inactive.
#[derive(Clone, Debug)]
pub struct ComBoundDamper {
    params: DamperParams,
    dt: f64,
    planes: Vec<(f64, f64, f64)>,
    count: usize,
    held: Vec<Option<f64>>,
    distances: Vec<f64>,
    nv: usize,
    /// The rows (lower bounds only).
    pub rows: ConstraintRows,
}

impl ComBoundDamper {
    /// A damper for `entity` with room for `capacity` half-planes, time step `dt` (s).
    pub fn new(
        layout: &VariableLayout,
        entity: EntityId,
        capacity: usize,
        params: DamperParams,
        dt: f64,
    ) -> Result<Self, TaskError> {
        params.check()?;
        positive("dt", dt)?;
        let nv = layout.entity(entity)?.nv;
        Ok(ComBoundDamper {
            params,
            dt,
            planes: vec![(0.0, 0.0, 0.0); capacity],
            count: 0,
            held: vec![None; capacity],
            distances: vec![f64::INFINITY; capacity],
            nv,
            rows: ConstraintRows::new(layout, capacity, &[VariableBlock::Acceleration(entity)])?,
        })
    }
    /// Sets the polygon: `normals[i] = (a_x, a_y)` (non-zero) and `offsets[i] = b`, `a · c ≥ b` inside.
    /// At most `capacity` half-planes. Allocation-free.
    pub fn set_polygon(&mut self, normals: &[[f64; 2]], offsets: &[f64]) -> Result<(), TaskError> {
        if normals.len() != offsets.len() {
            return Err(TaskError::WrongSize {
                what: "polygon offsets",
                expected: normals.len(),
                got: offsets.len(),
            });
        }
        if normals.len() > self.planes.len() {
            return Err(TaskError::WrongSize {
                what: "polygon half-planes (capacity)",
                expected: self.planes.len(),
                got: normals.len(),
            });
        }
        for (n, &b) in normals.iter().zip(offsets) {
            let len = (n[0] * n[0] + n[1] * n[1]).sqrt();
            if !(len.is_finite() && b.is_finite()) {
                return Err(TaskError::NonFinite { what: "polygon" });
            }
            if len < 1e-12 {
                return Err(TaskError::InvalidParameter {
                    what: "polygon normal",
                    reason: "zero normal",
                });
            }
        }
        for (i, (n, &b)) in normals.iter().zip(offsets).enumerate() {
            let len = (n[0] * n[0] + n[1] * n[1]).sqrt();
            self.planes[i] = (n[0] / len, n[1] / len, b / len);
        }
        self.count = normals.len();
        self.held.fill(None);
        Ok(())
    }
    /// Signed distances `d` of the CoM to each half-plane at the last update (m; `+∞` for unused rows).
    pub fn distances(&self) -> &[f64] {
        &self.distances
    }
    /// Writes the rows from the entity's `Data` (prepared by [`crate::prepare_entity`]). Allocation-free.
    pub fn update(&mut self, data: &Data) -> Result<(), TaskError> {
        let j = data.com_jacobian();
        if j.ncols() != self.nv {
            return Err(TaskError::WrongSize {
                what: "CoM jacobian columns",
                expected: self.nv,
                got: j.ncols(),
            });
        }
        let (c, dc, drift) = (data.com(), data.com_velocity, data.com_acceleration);
        if !(c.is_finite() && dc.is_finite() && drift.is_finite()) {
            return Err(TaskError::NonFinite { what: "CoM state" });
        }
        let mut p = self.rows.jacobian.piece_mut(0);
        for i in 0..self.planes.len() {
            if i >= self.count {
                self.rows.lower[i] = f64::NEG_INFINITY;
                self.distances[i] = f64::INFINITY;
                for col in 0..self.nv {
                    p[(i, col)] = 0.0;
                }
                continue;
            }
            let (ax, ay, b) = self.planes[i];
            let d = ax * c.x + ay * c.y - b;
            let dd = ax * dc.x + ay * dc.y;
            self.distances[i] = d;
            for col in 0..self.nv {
                p[(i, col)] = ax * j[(0, col)] + ay * j[(1, col)];
            }
            self.rows.lower[i] = match self.params.bound(d, dd, &mut self.held[i]) {
                Some(vb) => (vb - dd) / self.dt - (ax * drift.x + ay * drift.y),
                None => f64::NEG_INFINITY,
            };
        }
        Ok(())
    }
}

/// Collision avoidance damper between witness points on entities A and B (or a fixed world point): with
/// distance `d` (m) and unit normal `n` from A's witness point to B's, `ḋ = nᵀ (v_B − v_A)`,
/// `d̈ ≈ nᵀ (J_B q̈_B + (J̇v)_B − J_A q̈_A − (J̇v)_A)` (the normal's rotation neglected, as Tasks):
///
/// ```text
/// nᵀ J_B q̈_B − nᵀ J_A q̈_A ≥ (−ξ (d − d_s)/(d_i − d_s) − ḋ)/Δt − nᵀ ((J̇v)_B − (J̇v)_A)
/// ```
///
/// one row, active while `d < d_i`.
#[derive(Clone, Debug)]
pub struct CollisionDamper {
    params: DamperParams,
    dt: f64,
    has_b: bool,
    held: Option<f64>,
    /// The row (lower bound only).
    pub rows: ConstraintRows,
}

impl CollisionDamper {
    /// A damper between `a` and `b` (or the world), time step `dt` (s).
    pub fn new(
        layout: &VariableLayout,
        a: EntityId,
        b: Option<EntityId>,
        params: DamperParams,
        dt: f64,
    ) -> Result<Self, TaskError> {
        params.check()?;
        positive("dt", dt)?;
        Ok(CollisionDamper {
            params,
            dt,
            has_b: b.is_some(),
            held: None,
            rows: ConstraintRows::new(layout, 1, &blocks_ab(a, b)?)?,
        })
    }
    /// Writes the row for distance `d`, normal `n` (unit, A → B), witness point kinematics on A and B (the
    /// positions are not used). Allocation-free.
    pub fn update(
        &mut self,
        d: f64,
        n: Vec3,
        a: &ContactSide<'_>,
        b: Option<&ContactSide<'_>>,
    ) -> Result<(), TaskError> {
        if !(d.is_finite() && n.is_finite()) {
            return Err(TaskError::NonFinite {
                what: "collision distance or normal",
            });
        }
        if (n.norm() - 1.0).abs() > 1e-6 {
            return Err(TaskError::InvalidParameter {
                what: "collision normal",
                reason: "must be a unit vector",
            });
        }
        if b.is_some() != self.has_b {
            return Err(TaskError::InvalidParameter {
                what: "collision side B",
                reason: "given for a damper built without it, or missing",
            });
        }
        let mut rate = -n.dot(a.velocity);
        let mut drift = -n.dot(a.drift);
        {
            let mut p = self.rows.jacobian.piece_mut(0);
            shaped("witness jacobian A", a.jacobian, 3, p.ncols())?;
            for c in 0..p.ncols() {
                p[(0, c)] = -(n.x * a.jacobian[(0, c)] + n.y * a.jacobian[(1, c)] + n.z * a.jacobian[(2, c)]);
            }
        }
        if let Some(b) = b {
            let mut p = self.rows.jacobian.piece_mut(1);
            shaped("witness jacobian B", b.jacobian, 3, p.ncols())?;
            for c in 0..p.ncols() {
                p[(0, c)] = n.x * b.jacobian[(0, c)] + n.y * b.jacobian[(1, c)] + n.z * b.jacobian[(2, c)];
            }
            rate += n.dot(b.velocity);
            drift += n.dot(b.drift);
        }
        if !(rate.is_finite() && drift.is_finite()) {
            return Err(TaskError::NonFinite {
                what: "witness point state",
            });
        }
        self.rows.lower[0] = match self.params.bound(d, rate, &mut self.held) {
            Some(vb) => (vb - rate) / self.dt - drift,
            None => f64::NEG_INFINITY,
        };
        Ok(())
    }
}
