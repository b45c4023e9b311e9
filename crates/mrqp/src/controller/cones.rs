//! Exact friction cones with the active-set backend (ADR 0022): each point's Coulomb cone `‖t‖ ≤ μ λ_z`
//! (`t = (λ_x, λ_y)`, the point force in the contact frame) is replaced by an outer polyhedral approximation,
//! cut rows `a · t − μ λ_z ≤ 0` with unit `a`, each of them valid for the cone. A step solves, looks for
//! points whose force leaves the true cone by more than [`ExactConeSettings::tolerance`], adds at each of
//! them the cut tangent to the cone along its tangential force (`a = t / ‖t‖`), which separates that force,
//! and solves again (warm-started by the working set), up to [`ExactConeSettings::max_rounds`] times. The
//! cuts stay from one step to the next, and before each step a cut goes along every last saturated force
//! and its extrapolated direction, so that a cone that stays saturated in a slowly turning direction needs
//! no extra round. A round's solve is bounded ([`ExactConeSettings::max_round_changes`]); a warm first solve
//! with refinement cuts is bounded the same way. Refinement cuts can make the working set degenerate: cuts
//! about 1e-3 rad apart at one point are nearly dependent three by three, and the active set then stops as
//! cycling (`mrqp-qp`'s module docs, *Cycling*). So a failed first solve or a failed round starts the step
//! again from the circumscribed squares, once per step, and the refinement continues from there; if that
//! fails as well, the step keeps the last round's answer.

use mrqp_tasks::{ConstraintRows, VariableBlock, VariableLayout};

use crate::error::ControllerError;

/// Cut rows per contact point: the four facets of the square circumscribed about the cone
/// (`±λ_x ≤ μ λ_z`, `±λ_y ≤ μ λ_z`, never replaced, so that the approximation is always bounded and implies
/// `λ_z ≥ 0`), then [`REFINABLE_CUTS`] slots for the cuts added by the refinement.
pub const CONE_CUTS_PER_POINT: usize = 4 + REFINABLE_CUTS;

/// Slots per contact point for refinement cuts (the least recently active one is replaced when all are
/// used).
pub const REFINABLE_CUTS: usize = 4;

/// A cut closer than this angle (rad) to one of the point's cuts is not added (it would separate nothing
/// the existing one does not, and nearly parallel rows make the working set degenerate). With the default
/// tolerance the cuts that bracket a saturated force are about 2e-3 rad apart (see the module docs).
const SAME_CUT: f64 = 5e-4;

/// The fixed facets' directions `a` (contact-frame tangential axes).
const SQUARE: [[f64; 2]; 4] = [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]];

/// A deliberately wrong cut, so that tests can show that the checks catch it. Never set it otherwise.
#[doc(hidden)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum WrongCut {
    /// The refinement's cut, as designed.
    #[default]
    None,
    /// The cut's direction turned by this angle (rad) from `t / ‖t‖`: still valid for the cone, but it
    /// no longer separates the force it was made for.
    Rotated(f64),
    /// The cut's direction scaled by this factor (> 1: `‖a‖ > 1`, a cut into the true cone).
    Scaled(f64),
}

/// How exact friction cones ([`ContactKind::UnilateralSoc`](mrqp_contact::ContactKind)) are solved with the
/// active-set backend; see [`Controller::set_exact_cone_settings`](crate::Controller::set_exact_cone_settings).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExactConeSettings {
    /// Largest accepted `‖t‖ − μ λ_z` of a point force (N). Default 1e-4 N: about a millionth of a foot
    /// point's normal force standing (50-200 N), i.e. an error on μ of 1e-6, far below what any μ is
    /// known to; a thousand times the cut rows' own solver tolerance (1e-7 N, see `CUT_SCALE`). A smaller
    /// tolerance needs cuts closer together (the answer lies between two cuts `Δ` apart, `‖t‖ − μ λ_z ≈
    /// μ λ_z Δ² / 8`): 1e-4 N at 170 N is `Δ ≈ 2e-3` rad.
    pub tolerance: f64,
    /// Largest number of solves after the first in one step (0: the cuts in place only, no refinement).
    pub max_rounds: u32,
    /// Largest number of working-set changes of one refinement round's solve (the active set's
    /// `max_iterations` for that solve): a round that reaches it restarts the step from the squares once,
    /// then leaves it the last round's answer. Default 300: measured rounds take 3-60 (the cold first tick's
    /// first solve, not a round, about 100); a degenerate one was seen to run into the backend's 10 000
    /// (38 ms) before the backend stopped cycling working sets early.
    pub max_round_changes: u32,
    #[doc(hidden)]
    pub wrong_cut: WrongCut,
}

impl Default for ExactConeSettings {
    fn default() -> Self {
        ExactConeSettings {
            tolerance: 1e-4,
            max_rounds: 32,
            max_round_changes: 300,
            wrong_cut: WrongCut::None,
        }
    }
}

impl ExactConeSettings {
    pub(super) fn validate(&self) -> Result<(), ControllerError> {
        if self.max_round_changes == 0 {
            return Err(ControllerError::InvalidSetting {
                what: "ExactConeSettings::max_round_changes",
                reason: "must be at least 1",
            });
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(ControllerError::InvalidSetting {
                what: "ExactConeSettings::tolerance",
                reason: "must be finite and > 0 (N)",
            });
        }
        Ok(())
    }
}

/// One contact's cut rows (`n_points × CONE_CUTS_PER_POINT`, over its force block), written by the contact
/// part of the controller only.
pub(super) struct ConeCuts {
    mu: f64,
    n_points: usize,
    /// Row `p · CONE_CUTS_PER_POINT + s`: slot `s` of point `p`; unused slots are zero rows with infinite
    /// sides (inert).
    pub(super) rows: ConstraintRows,
    /// Per refinable slot: used, and the solve counter at which it was last active or written.
    used: Vec<bool>,
    stamp: Vec<u64>,
    /// Index of the first cut row in the QP's inequality rows, at the last assembly.
    pub(super) first_row: usize,
    /// Per point: the direction (rad, contact frame) of the last step's tangential force if it was
    /// saturated, else NaN.
    last_angle: Vec<f64>,
    /// Rows (of `rows`) written by [`refine`](Self::refine) since the last [`take_changed`](Self::take_changed),
    /// each once, in the order written: at most one per refinable slot, so within its capacity.
    changed: Vec<usize>,
}

impl ConeCuts {
    /// The square facets of every point, the refinable slots inert. `index`: the contact's force block.
    pub(super) fn new(
        layout: &VariableLayout,
        index: usize,
        mu: f64,
        n_points: usize,
    ) -> Result<Self, ControllerError> {
        let k = n_points * CONE_CUTS_PER_POINT;
        let mut rows = ConstraintRows::new(layout, k, &[VariableBlock::Force(index)])?;
        for p in 0..n_points {
            for (s, a) in SQUARE.iter().enumerate() {
                let r = p * CONE_CUTS_PER_POINT + s;
                write_cut(&mut rows, r, p, *a, mu);
            }
        }
        Ok(ConeCuts {
            mu,
            n_points,
            rows,
            used: vec![false; n_points * REFINABLE_CUTS],
            stamp: vec![0; n_points * REFINABLE_CUTS],
            first_row: 0,
            last_angle: vec![f64::NAN; n_points],
            changed: Vec::with_capacity(n_points * REFINABLE_CUTS),
        })
    }

    /// `max over points of ‖t‖ − μ λ_z` (N) for the contact's coefficients `lam` (3 per point).
    pub(super) fn residual(&self, lam: &[f64]) -> f64 {
        cone_residual(self.mu, lam)
    }

    /// Marks the refinable cuts whose multiplier (`z`: the QP's inequality multipliers) is nonzero as
    /// active at solve `clock`.
    pub(super) fn note_active(&mut self, z: &[f64], clock: u64) {
        for p in 0..self.n_points {
            for s in 0..REFINABLE_CUTS {
                let r = self.first_row + p * CONE_CUTS_PER_POINT + 4 + s;
                let k = p * REFINABLE_CUTS + s;
                if self.used[k] && z.get(r).is_some_and(|&v| v != 0.0) {
                    self.stamp[k] = clock;
                }
            }
        }
    }

    /// Adds a cut at every point whose force `lam` (3 per point) leaves its cone by more than `tolerance`
    /// (the cut tangent along the force, `a = t / ‖t‖`, which separates it); returns how many were added.
    pub(super) fn refine(&mut self, lam: &[f64], tolerance: f64, clock: u64, wrong: WrongCut) -> usize {
        let mut added = 0;
        for p in 0..self.n_points {
            let (tx, ty, tz) = (lam[3 * p], lam[3 * p + 1], lam[3 * p + 2]);
            if tx.hypot(ty) - self.mu * tz > tolerance
                && let Some(r) = self.add_cut(p, [tx, ty], clock, wrong)
            {
                if !self.changed.contains(&r) {
                    self.changed.push(r);
                }
                added += 1;
            }
        }
        added
    }

    /// The rows written by [`refine`](Self::refine) since the last call, as the QP's inequality rows
    /// (`first_row` on), appended to `out` (at most [`slots`](Self::slots) of them); forgets them.
    pub(super) fn take_changed(&mut self, out: &mut Vec<usize>) {
        out.extend(self.changed.iter().map(|&r| self.first_row + r));
        self.changed.clear();
    }

    /// Refinable cut slots (all points).
    pub(super) fn slots(&self) -> usize {
        self.used.len()
    }

    /// Before a step: at every point where the last step's force was within `band` (N) of the cone's
    /// surface, a cut along that force and one along its direction extrapolated from the step before
    /// (`θ + (θ − θ_prev)`), so that a force that stays saturated in a slowly turning direction finds the
    /// cone's tangent nearly in place.
    pub(super) fn anticipate(&mut self, lam: &[f64], band: f64, clock: u64, wrong: WrongCut) {
        for p in 0..self.n_points {
            let (tx, ty, tz) = (lam[3 * p], lam[3 * p + 1], lam[3 * p + 2]);
            let norm = tx.hypot(ty);
            let saturated = norm - self.mu * tz >= -band && norm > 0.0;
            let theta = ty.atan2(tx);
            let previous = self.last_angle[p];
            self.last_angle[p] = if saturated { theta } else { f64::NAN };
            if !saturated {
                continue;
            }
            self.add_cut(p, [tx, ty], clock, wrong);
            if previous.is_finite() {
                let mut turn = theta - previous;
                if turn > std::f64::consts::PI {
                    turn -= std::f64::consts::TAU;
                } else if turn < -std::f64::consts::PI {
                    turn += std::f64::consts::TAU;
                }
                let (s, c) = (theta + turn).sin_cos();
                self.add_cut(p, [c, s], clock, wrong);
            }
        }
    }

    /// Writes the cut along the tangential force `t` of point `p` into an unused slot, else into the least
    /// recently active one; nothing if `t` is zero or a cut of the point already has its direction (to
    /// [`SAME_CUT`]). Returns the row written, if one was.
    fn add_cut(&mut self, p: usize, t: [f64; 2], clock: u64, wrong: WrongCut) -> Option<usize> {
        let norm = t[0].hypot(t[1]);
        if norm == 0.0 || !norm.is_finite() {
            return None;
        }
        let mut a = [t[0] / norm, t[1] / norm];
        match wrong {
            WrongCut::None => {}
            WrongCut::Rotated(angle) => {
                let (s, c) = angle.sin_cos();
                a = [c * a[0] - s * a[1], s * a[0] + c * a[1]];
            }
            WrongCut::Scaled(f) => a = [f * a[0], f * a[1]],
        }
        let base = p * REFINABLE_CUTS;
        let piece = self.rows.jacobian.piece(0);
        let same = (0..CONE_CUTS_PER_POINT).any(|s| {
            let r = p * CONE_CUTS_PER_POINT + s;
            self.rows.upper[r] == 0.0
                && (piece[(r, 3 * p)] * a[0] + piece[(r, 3 * p + 1)] * a[1]) / CUT_SCALE >= SAME_CUT.cos()
        });
        if same {
            return None;
        }
        let slot = (0..REFINABLE_CUTS)
            .find(|&s| !self.used[base + s])
            .unwrap_or_else(|| {
                (0..REFINABLE_CUTS)
                    .min_by_key(|&s| self.stamp[base + s])
                    .unwrap_or(0)
            });
        self.used[base + slot] = true;
        self.stamp[base + slot] = clock;
        let r = p * CONE_CUTS_PER_POINT + 4 + slot;
        write_cut(&mut self.rows, r, p, a, self.mu);
        Some(r)
    }

    /// Forgets the refinement's cuts (the square facets stay).
    pub(super) fn reset(&mut self) {
        for p in 0..self.n_points {
            for s in 0..REFINABLE_CUTS {
                let r = p * CONE_CUTS_PER_POINT + 4 + s;
                let mut piece = self.rows.jacobian.piece_mut(0);
                for c in 0..3 {
                    piece[(r, 3 * p + c)] = 0.0;
                }
                self.rows.upper[r] = f64::INFINITY;
                self.used[p * REFINABLE_CUTS + s] = false;
                self.stamp[p * REFINABLE_CUTS + s] = 0;
            }
            self.last_angle[p] = f64::NAN;
        }
        self.changed.clear();
    }

    /// Refinement cuts in use (all points).
    pub(super) fn n_refined(&self) -> usize {
        self.used.iter().filter(|&&u| u).count()
    }
}

/// `max over points of ‖(λ_x, λ_y)‖ − μ λ_z` (N), `−∞` without points.
pub(super) fn cone_residual(mu: f64, lam: &[f64]) -> f64 {
    lam.chunks_exact(3)
        .map(|f| f[0].hypot(f[1]) - mu * f[2])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Scale of the cut rows: the active set counts a row as violated beyond `primal_tolerance · (1 + |side|)`
/// (1e-9 for a zero side), which on rows in N would be finer than the solution's own noise on unloaded
/// points (~1e-8 N, measured), so that the facets meeting at an unloaded point's apex were added and
/// removed without end (10 000 working-set changes, measured); scaled, the rows' tolerance is
/// 1e-9 / CUT_SCALE N = 1e-7 N (a scale of 1e-3 made the working set's equality rows less accurate:
/// the equation-of-motion residual 2.8e-7 instead of 1.8e-7, measured).
const CUT_SCALE: f64 = 1e-2;

/// Row `r` (of point `p`): `(a_x λ_x + a_y λ_y − μ λ_z) · CUT_SCALE ≤ 0`.
fn write_cut(rows: &mut ConstraintRows, r: usize, p: usize, a: [f64; 2], mu: f64) {
    let mut piece = rows.jacobian.piece_mut(0);
    piece[(r, 3 * p)] = CUT_SCALE * a[0];
    piece[(r, 3 * p + 1)] = CUT_SCALE * a[1];
    piece[(r, 3 * p + 2)] = -CUT_SCALE * mu;
    rows.upper[r] = 0.0;
}

impl super::Controller {
    /// Sets how exact friction cones are solved with the active-set backend (tolerance, rounds; from the
    /// next step on). Without exact-cone contacts, or with Clarabel (which solves the cones themselves),
    /// the settings are kept but unused. Error: a tolerance that is not finite and positive.
    pub fn set_exact_cone_settings(&mut self, settings: ExactConeSettings) -> Result<(), ControllerError> {
        settings.validate()?;
        self.cone_settings = settings;
        if let Some(c) = &mut self.cascade {
            c.stage.set_exact_cone_settings(settings)?;
        }
        Ok(())
    }

    /// The settings of [`set_exact_cone_settings`](Self::set_exact_cone_settings).
    pub fn exact_cone_settings(&self) -> ExactConeSettings {
        self.cone_settings
    }

    /// Refinement cuts in use over every exact-cone contact solved by the active set (at most
    /// [`REFINABLE_CUTS`] per contact point).
    pub fn exact_cone_cuts(&self) -> usize {
        self.contacts
            .iter()
            .filter_map(|c| c.cuts.as_ref())
            .map(ConeCuts::n_refined)
            .sum()
    }

    /// Forgets the refinement cuts of every exact-cone contact (the square facets stay): the next step
    /// starts from the circumscribed squares.
    pub fn reset_exact_cone_cuts(&mut self) {
        for c in &mut self.contacts {
            if let Some(cuts) = &mut c.cuts {
                cuts.reset();
            }
        }
    }
}
