//! The equation of motion as rows over `x` (eq. 4 of the paper, ADR 0006), per entity `e`:
//!
//! ```text
//! τ_e(x) = M_e q̈_e + b_e − Σ_c s_{e,c} (J_{e,c}ᵀ G_c) λ_c          (nv_e; N·m or N)
//! ```
//!
//! with `s = +1` when `e` is the contact's first entity and `−1` for the second. The products
//! `J_{e,c}ᵀ G_c` (nv_e × size_c, the generators mapped to joint space) are inputs ([`ContactTerm`]), so
//! this crate does not need to know about contacts; `M` and `b` are inputs too (e.g. `crba` and
//! `nonlinear_effects` of the dynamics crate).
//!
//! * [`DynamicsRows`]: unactuated rows `τ_e(x) = 0` (equalities) and actuated rows
//!   `τ_min ≤ τ_e(x) ≤ τ_max` ([`TorqueLimits`]); with a torque block in the layout, the actuated rows
//!   become `τ_e(x) − τ = 0` and the limits bounds on `τ`. [`DynamicsRows::torques`] recomputes `τ` from a
//!   solution with the same data.
//! * [`HumanTorqueTask`]: the cost `w ‖τ_e(x)‖²_W` on the actuated rows, which makes the robot take load
//!   off the simulated human.

use faer::{Mat, MatMut, MatRef};

use crate::error::{TaskError, finite, shaped, sized};
use crate::layout::{ContactId, EntityId, VariableBlock, VariableLayout};
use crate::rows::{BoundRows, ConstraintRows, TaskRows};
use crate::task::impl_task;

/// One contact's contribution to an entity's equation of motion: `−sign · jt_g · λ_contact`.
#[derive(Clone, Copy, Debug)]
pub struct ContactTerm<'a> {
    /// The contact's force block.
    pub contact: ContactId,
    /// `+1` (first entity of the contact) or `−1` (second).
    pub sign: f64,
    /// `J_{e,c}ᵀ G_c` (nv_e × size_c).
    pub jt_g: MatRef<'a, f64>,
}

/// Torque limits of an entity's actuated coordinates (one value per actuated coordinate, N·m or N).
#[derive(Clone, Debug, PartialEq)]
pub struct TorqueLimits {
    /// Lower limits, `−∞` allowed.
    pub lower: Vec<f64>,
    /// Upper limits, `+∞` allowed.
    pub upper: Vec<f64>,
}

impl TorqueLimits {
    /// Symmetric limits `±effort[k]` for the actuated coordinates `k` of a model's effort limits (nv).
    pub fn symmetric(effort: &[f64], actuated: &[usize]) -> Self {
        TorqueLimits {
            lower: actuated.iter().map(|&k| -effort[k].abs()).collect(),
            upper: actuated.iter().map(|&k| effort[k].abs()).collect(),
        }
    }
}

/// Writes rows `idx` of `[M | −s_1 JᵀG_1 | …]` into `piece` list `(accel piece, force pieces…)`.
fn write_expression(
    rows: &mut crate::rows::BlockRows,
    idx: &[usize],
    m: MatRef<'_, f64>,
    terms: &[ContactTerm<'_>],
) {
    let nv = m.ncols();
    gather_rows(rows.piece_mut(0), idx, m, 1.0, nv);
    for (t, term) in terms.iter().enumerate() {
        gather_rows(
            rows.piece_mut(1 + t),
            idx,
            term.jt_g,
            -term.sign,
            term.jt_g.ncols(),
        );
    }
}

/// `p[i, c] = scale · src[idx[i], c]` for the first `ncols` columns (`scale` is ±1: exact), a column at a
/// time over contiguous storage when both sides have it.
fn gather_rows(mut p: MatMut<'_, f64>, idx: &[usize], src: MatRef<'_, f64>, scale: f64, ncols: usize) {
    // The coordinates are usually consecutive (a free flyer's six, then the joints): a slice copy then.
    let run = match idx.first() {
        Some(&r0) if idx.iter().enumerate().all(|(i, &r)| r == r0 + i) => Some(r0..r0 + idx.len()),
        _ => None,
    };
    for c in 0..ncols {
        let s = src.col(c);
        match (s.try_as_col_major(), p.as_mut().col_mut(c).try_as_col_major_mut()) {
            (Some(s), Some(d)) => {
                let (s, d) = (s.as_slice(), d.as_slice_mut());
                match &run {
                    // `1 · v = v` for the finite values checked before.
                    Some(rows) if scale == 1.0 => {
                        let k = d.len().min(rows.len());
                        d[..k].copy_from_slice(&s[rows.start..rows.start + k]);
                    }
                    Some(rows) => {
                        for (o, &v) in d.iter_mut().zip(&s[rows.clone()]) {
                            *o = scale * v;
                        }
                    }
                    None => {
                        for (o, &r) in d.iter_mut().zip(idx) {
                            *o = scale * s[r];
                        }
                    }
                }
            }
            _ => {
                for (i, &r) in idx.iter().enumerate() {
                    p[(i, c)] = scale * src[(r, c)];
                }
            }
        }
    }
}

#[derive(Clone, Debug)]
struct Expression {
    entity: EntityId,
    nv: usize,
    contacts: Vec<(ContactId, usize)>,
}

impl Expression {
    fn new(layout: &VariableLayout, entity: EntityId, contacts: &[ContactId]) -> Result<Self, TaskError> {
        let nv = layout.entity(entity)?.nv;
        let mut v = Vec::with_capacity(contacts.len());
        for &c in contacts {
            v.push((c, layout.block(VariableBlock::Force(c))?.len()));
        }
        Ok(Expression {
            entity,
            nv,
            contacts: v,
        })
    }
    fn blocks(&self) -> Vec<VariableBlock> {
        let mut b = vec![VariableBlock::Acceleration(self.entity)];
        b.extend(self.contacts.iter().map(|&(c, _)| VariableBlock::Force(c)));
        b
    }
    fn check(&self, m: MatRef<'_, f64>, b: &[f64], terms: &[ContactTerm<'_>]) -> Result<(), TaskError> {
        shaped("mass matrix", m, self.nv, self.nv)?;
        sized("non-linear effects b", b, self.nv)?;
        self.check_terms(terms)
    }
    /// The contact terms alone (their number, blocks, signs, `JᵀG` shapes and values).
    fn check_terms(&self, terms: &[ContactTerm<'_>]) -> Result<(), TaskError> {
        if terms.len() != self.contacts.len() {
            return Err(TaskError::WrongSize {
                what: "contact terms",
                expected: self.contacts.len(),
                got: terms.len(),
            });
        }
        for (t, &(c, size)) in terms.iter().zip(&self.contacts) {
            if t.contact != c {
                return Err(TaskError::UnknownBlock(VariableBlock::Force(t.contact)));
            }
            if !(t.sign == 1.0 || t.sign == -1.0) {
                return Err(TaskError::InvalidParameter {
                    what: "contact sign",
                    reason: "must be +1 or -1",
                });
            }
            shaped("J^T G", t.jt_g, self.nv, size)?;
        }
        Ok(())
    }
}

/// Dynamics rows of one entity (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct DynamicsRows {
    expr: Expression,
    unactuated_idx: Vec<usize>,
    actuated_idx: Vec<usize>,
    limits: TorqueLimits,
    /// Equalities `τ_e(x) = 0` on the unactuated coordinates (rows in increasing coordinate order).
    pub unactuated: ConstraintRows,
    /// Actuated rows: `τ_min − b ≤ M q̈ − Σ s JᵀG λ ≤ τ_max − b`, or with a torque block
    /// `M q̈ − Σ s JᵀG λ − τ = −b`.
    pub actuated: ConstraintRows,
    /// With a torque block: `τ_min ≤ τ ≤ τ_max`.
    pub torque_bounds: Option<BoundRows>,
    m: Mat<f64>,
    b: Vec<f64>,
}

impl DynamicsRows {
    /// Rows for `entity` with force blocks `contacts` (in the order of the [`ContactTerm`]s given to
    /// [`Self::update`]) and limits on its actuated coordinates (one per actuated coordinate).
    pub fn new(
        layout: &VariableLayout,
        entity: EntityId,
        contacts: &[ContactId],
        limits: TorqueLimits,
    ) -> Result<Self, TaskError> {
        let expr = Expression::new(layout, entity, contacts)?;
        let el = layout.entity(entity)?;
        let na = el.actuated_indices.len();
        for (what, v) in [
            ("lower torque limits", &limits.lower),
            ("upper torque limits", &limits.upper),
        ] {
            if v.len() != na {
                return Err(TaskError::WrongSize {
                    what,
                    expected: na,
                    got: v.len(),
                });
            }
            if v.iter().any(|x| x.is_nan()) {
                return Err(TaskError::NonFinite { what });
            }
        }
        if limits.lower.iter().zip(&limits.upper).any(|(l, u)| l > u) {
            return Err(TaskError::InvalidParameter {
                what: "torque limits",
                reason: "lower > upper",
            });
        }
        let blocks = expr.blocks();
        let unactuated = ConstraintRows::new(layout, el.unactuated_indices.len(), &blocks)?;
        let with_torques = layout.has_torques(entity);
        let (actuated, torque_bounds) = if with_torques {
            let mut bl = blocks.clone();
            bl.push(VariableBlock::Torque(entity));
            let mut rows = ConstraintRows::new(layout, na, &bl)?;
            let last = rows.jacobian.blocks().len() - 1;
            let mut p = rows.jacobian.piece_mut(last);
            for i in 0..na {
                p[(i, i)] = -1.0;
            }
            let mut tb = BoundRows::new(layout, VariableBlock::Torque(entity))?;
            tb.lower.copy_from_slice(&limits.lower);
            tb.upper.copy_from_slice(&limits.upper);
            (rows, Some(tb))
        } else {
            (ConstraintRows::new(layout, na, &blocks)?, None)
        };
        let nv = expr.nv;
        Ok(DynamicsRows {
            unactuated_idx: el.unactuated_indices.clone(),
            actuated_idx: el.actuated_indices.clone(),
            expr,
            limits,
            unactuated,
            actuated,
            torque_bounds,
            m: Mat::zeros(nv, nv),
            b: vec![0.0; nv],
        })
    }

    /// Writes the rows from `M` (nv × nv), `b` (nv) and the contact terms. Allocation-free.
    pub fn update(
        &mut self,
        m: MatRef<'_, f64>,
        b: &[f64],
        terms: &[ContactTerm<'_>],
    ) -> Result<(), TaskError> {
        self.expr.check(m, b, terms)?;
        write_expression(&mut self.unactuated.jacobian, &self.unactuated_idx, m, terms);
        write_expression(&mut self.actuated.jacobian, &self.actuated_idx, m, terms);
        for (i, &r) in self.unactuated_idx.iter().enumerate() {
            self.unactuated.lower[i] = -b[r];
            self.unactuated.upper[i] = -b[r];
        }
        let with_torques = self.torque_bounds.is_some();
        for (i, &r) in self.actuated_idx.iter().enumerate() {
            if with_torques {
                self.actuated.lower[i] = -b[r];
                self.actuated.upper[i] = -b[r];
            } else {
                self.actuated.lower[i] = self.limits.lower[i] - b[r];
                self.actuated.upper[i] = self.limits.upper[i] - b[r];
            }
        }
        self.m.copy_from(m);
        self.b.copy_from_slice(b);
        Ok(())
    }

    /// `τ_e(x) = M q̈ + b − Σ s JᵀG λ` (nv) from a solution `x` (n), with the `M`, `b` of the last update and
    /// the same contact terms. Allocation-free.
    pub fn torques(
        &self,
        layout: &VariableLayout,
        x: &[f64],
        terms: &[ContactTerm<'_>],
        out: &mut [f64],
    ) -> Result<(), TaskError> {
        // `M` and `b` are the last update's, checked there.
        self.expr.check_terms(terms)?;
        sized("x", x, layout.n())?;
        if out.len() != self.expr.nv {
            return Err(TaskError::WrongSize {
                what: "torques out",
                expected: self.expr.nv,
                got: out.len(),
            });
        }
        let acc = layout.block(VariableBlock::Acceleration(self.expr.entity))?;
        let qdd = &x[acc];
        out.copy_from_slice(&self.b);
        for (c, &q) in qdd.iter().enumerate().take(self.expr.nv) {
            for (o, &m) in out.iter_mut().zip(self.m.col_as_slice(c)) {
                *o += m * q;
            }
        }
        for t in terms {
            let lam = &x[layout.block(VariableBlock::Force(t.contact))?];
            for (c, &l) in lam.iter().enumerate().take(t.jt_g.ncols()) {
                let col = t.jt_g.col(c);
                match col.try_as_col_major() {
                    Some(col) => {
                        for (o, &j) in out.iter_mut().zip(col.as_slice()) {
                            *o -= t.sign * j * l;
                        }
                    }
                    None => {
                        for (r, o) in out.iter_mut().enumerate() {
                            *o -= t.sign * t.jt_g[(r, c)] * l;
                        }
                    }
                }
            }
        }
        finite("torques", out)
    }
}

/// Cost `w ‖τ_e(x)‖²_W` on an entity's actuated rows: `J = [M_a | −s JᵀG_a …]`, `r = −b_a`.
#[derive(Clone, Debug)]
pub struct HumanTorqueTask {
    expr: Expression,
    idx: Vec<usize>,
    rows: TaskRows,
}

impl HumanTorqueTask {
    /// A task on `entity`'s actuated torques, with force blocks `contacts` (in the order of the terms given to
    /// [`Self::update`]).
    pub fn new(
        layout: &VariableLayout,
        entity: EntityId,
        contacts: &[ContactId],
        weight: f64,
    ) -> Result<Self, TaskError> {
        let expr = Expression::new(layout, entity, contacts)?;
        let idx = layout.entity(entity)?.actuated_indices.clone();
        let k = idx.len();
        let mut rows = TaskRows::new(layout, k, &expr.blocks())?;
        rows.set_weight(weight)?;
        Ok(HumanTorqueTask { expr, idx, rows })
    }
    /// Writes the rows from `M` (nv × nv), `b` (nv) and the contact terms. Allocation-free.
    pub fn update(
        &mut self,
        m: MatRef<'_, f64>,
        b: &[f64],
        terms: &[ContactTerm<'_>],
    ) -> Result<(), TaskError> {
        self.expr.check(m, b, terms)?;
        write_expression(&mut self.rows.jacobian, &self.idx, m, terms);
        for (i, &r) in self.idx.iter().enumerate() {
            self.rows.rhs[i] = -b[r];
        }
        Ok(())
    }
}

impl_task!(HumanTorqueTask, rows: rows);
