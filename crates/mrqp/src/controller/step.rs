//! [`Controller::step`]: one control tick.

use std::time::{Duration, Instant};

use mrqp_contact::{ContactError, Side};
use mrqp_dynamics::spatial::Vec3;
use mrqp_dynamics::{crba, nonlinear_effects};
use mrqp_qp::{ActiveSetBackend, QpBackend, SolveStatus};
use mrqp_tasks::{VariableBlock, prepare_entity};

use super::cones::cone_residual;
use super::contacts::{MAX_CONTACTS_PER_ENTITY, empty_term, fill_terms};
use super::tasks::{TaskKind, update_tasks};
use super::{Controller, EntityInput, MAX_STAGE_ENTITIES};
use crate::error::ControllerError;
use crate::output::{StepOutput, StepTimings};

/// The active-set backend's time limit for a solve starting now in a step that started at `t0`: what is left
/// of the tick's `limit`, or the backend's own setting `configured` if that is shorter (or the only one).
fn arm_time_limit(
    backend: &mut dyn QpBackend,
    limit: Option<Duration>,
    configured: Option<Duration>,
    t0: Instant,
) {
    let Some(limit) = limit else {
        return;
    };
    let left = limit.saturating_sub(t0.elapsed());
    let backend: &mut dyn std::any::Any = backend;
    if let Some(b) = backend.downcast_mut::<ActiveSetBackend>() {
        b.set_time_limit(Some(configured.map_or(left, |c| c.min(left))));
    }
}

impl Controller {
    /// Bounds the wall time of every later step's solves: they stop `limit` after the step's start (the
    /// first stage of a cascade and this controller's solve share the budget, the second getting what the
    /// first left), and a solve that reaches it reports [`SolveStatus::MaxTime`] and the step falls back
    /// ([`StepOutput::fallback`]) with the solver's working set kept, so the next tick continues from it.
    /// `None` (the default): no limit. Applies to the active-set backend; a Clarabel backend keeps its own
    /// settings. The dynamics, rows and assembly before the solve are not interrupted: the bound is on the
    /// solver's iterations, the part whose length depends on the problem.
    pub fn set_tick_time_limit(&mut self, limit: Option<Duration>) {
        self.tick_limit = limit;
        if limit.is_none() {
            // Back to the backend's own setting.
            let backend: &mut dyn std::any::Any = self.backend.as_mut();
            if let Some(b) = backend.downcast_mut::<ActiveSetBackend>() {
                b.set_time_limit(self.backend_limit);
            }
        }
        if let Some(c) = &mut self.cascade {
            c.stage.set_tick_time_limit(limit);
        }
    }

    /// The budget of [`set_tick_time_limit`](Self::set_tick_time_limit).
    pub fn tick_time_limit(&self) -> Option<Duration> {
        self.tick_limit
    }

    fn fail(&mut self, status: SolveStatus) {
        let out = &mut self.output;
        out.status = status;
        out.fallback = true;
        out.objective = f64::NAN;
        out.primal_residual = 0.0;
        out.iterations = 0;
        out.x.fill(0.0);
    }

    /// One control tick from the entities' states (builder order). See the [type docs](Self).
    ///
    /// Errors (typed, nothing changed in the output): wrong number of states, wrong lengths, NaN or
    /// infinite values, a state the dynamics reject (non-unit quaternion). A failed solve (of either stage
    /// of a cascade) is not an error: the output then has `fallback = true` and the failing status.
    pub fn step(&mut self, states: &[EntityInput<'_>]) -> Result<&StepOutput, ControllerError> {
        let t0 = Instant::now();
        self.check_states(states)?;

        // 0. First stage of the cascade.
        let mut stage_failed = None;
        if let Some(c) = &mut self.cascade {
            let mut inputs = [states[c.entity]; MAX_STAGE_ENTITIES];
            let n = c.stage_map.len().min(MAX_STAGE_ENTITIES);
            for (k, &e) in c.stage_map.iter().take(n).enumerate() {
                inputs[k] = states[e];
            }
            let out = c.stage.step(&inputs[..n])?;
            if out.fallback {
                stage_failed = Some(out.status);
            } else {
                for (b, o) in c.imposed.iter_mut().zip(&out.entities) {
                    b.lower.copy_from_slice(&o.acceleration);
                    b.upper.copy_from_slice(&o.acceleration);
                }
            }
        }
        let t_stage = Instant::now();

        // 1. Dynamics and kinematics per entity.
        for (i, (e, s)) in self.entities.iter_mut().zip(states).enumerate() {
            let err = |source| ControllerError::Dynamics { entity: i, source };
            crba(&e.model, &mut e.data, s.q).map_err(err)?;
            e.m.copy_from(e.data.mass_matrix());
            nonlinear_effects(&e.model, &mut e.data, s.q, s.v).map_err(err)?;
            e.b.copy_from_slice(&e.data.tau);
            prepare_entity(&e.model, &mut e.data, &e.scratch, s.q, s.v, e.centroidal)?;
        }
        let t1 = Instant::now();

        // 2. Contacts: Jacobians, JᵀG, kinematic rows.
        for c in &mut self.contacts {
            c.update(&self.entities)?;
        }

        // 3. Dynamics rows, dampers, tasks.
        let empty = empty_term();
        for (e, s) in self.entities.iter_mut().zip(states) {
            let mut terms = [empty; MAX_CONTACTS_PER_ENTITY];
            let k = fill_terms(&e.contacts, &self.contacts, &mut terms);
            e.dynamics.update(e.m.as_ref(), &e.b, &terms[..k])?;
            if let Some(d) = &mut e.damper {
                d.update(s.q, s.v)?;
            }
        }
        for d in &mut self.com_dampers {
            if d.dirty {
                d.points.clear();
                for &c in &d.support {
                    let rt = &self.contacts[c];
                    if !rt.active {
                        continue;
                    }
                    for p in rt.contact.surface().points() {
                        let w = rt.frame.placement.act_point(*p);
                        d.points.push([w.x, w.y]);
                    }
                }
                d.normals.clear();
                d.offsets.clear();
                match d.polygon.update_from_points(&d.points) {
                    Ok(()) => {
                        for h in d.polygon.half_planes() {
                            // SupportPolygon: n · p ≤ o inside; the damper: a · c ≥ b inside.
                            d.normals.push([-h.normal[0], -h.normal[1]]);
                            d.offsets.push(-h.offset);
                        }
                    }
                    Err(ContactError::DegeneratePolygon { .. } | ContactError::EmptyPolygon) => {}
                    Err(err) => return Err(err.into()),
                }
                d.damper.set_polygon(&d.normals, &d.offsets)?;
                d.dirty = false;
            }
            d.damper.update(&self.entities[d.entity].data)?;
        }
        self.collisions.update(&self.entities)?;
        update_tasks(&mut self.tasks, &self.entities, &self.contacts, states)?;
        let t2 = Instant::now();

        // 4. Assembly (exact cones on the active set: a cut along each last saturated force first).
        if self.has_cuts && !self.output.fallback {
            self.anticipate_cones()?;
        }
        self.assemble()?;
        let t3 = Instant::now();

        // 5. Solve (not when the first stage failed: its status is the step's); with exact cones on the
        // active set, cuts added where a force leaves its cone and solved again (ADR 0022).
        self.output.cone_rounds = 0;
        match stage_failed {
            Some(status) => {
                self.fail(status);
                // A first stage out of time leaves this stage's working set as good as it was.
                if status != SolveStatus::MaxTime {
                    self.backend.reset_warm_start();
                }
            }
            None => {
                let mut iterations = 0;
                // With refinement cuts in place a warm solve needs few working-set changes: bounded like a
                // round, so that a degenerate working set costs little before the squares are tried.
                let refined = self.has_cuts && self.exact_cone_cuts() > 0;
                let limit = if refined {
                    self.round_iteration_limit(Some(self.cone_settings.max_round_changes))
                } else {
                    None
                };
                let mut solved = self.solve_once(t0, false)?;
                if refined {
                    self.round_iteration_limit(limit);
                }
                iterations += self.output.iterations;
                if !solved && refined && self.output.status != SolveStatus::MaxTime {
                    // Refinement cuts can make the working set degenerate (many rows through one point):
                    // once more from the circumscribed squares, the refinement starting again.
                    solved = self.restart_from_squares(t0, &mut iterations)?;
                }
                // At most one restart from the squares per step (the first solve's counts as one round).
                let mut restarted = self.output.cone_rounds > 0;
                while solved && self.has_cuts && self.refine_cones()? {
                    // The last answer, feasible for the cuts in place, stays the step's if this round fails.
                    self.cone_x.copy_from_slice(&self.output.x);
                    let kept = (
                        self.output.status,
                        self.output.objective,
                        self.output.primal_residual,
                    );
                    self.output.cone_rounds += 1;
                    self.rewrite_cuts()?;
                    let limit = self.round_iteration_limit(Some(self.cone_settings.max_round_changes));
                    solved = self.solve_once(t0, true)?;
                    self.round_iteration_limit(limit);
                    iterations += self.output.iterations;
                    if !solved && !restarted && self.output.status != SolveStatus::MaxTime {
                        // Cuts a few 1e-3 rad apart at one point are nearly dependent three by three
                        // and can make a round's working set cycle: once per step, the squares again
                        // and the refinement from them, as for a failed first solve.
                        restarted = true;
                        solved = self.restart_from_squares(t0, &mut iterations)?;
                    }
                    if !solved {
                        self.output.x.copy_from_slice(&self.cone_x);
                        (
                            self.output.status,
                            self.output.objective,
                            self.output.primal_residual,
                        ) = kept;
                        self.output.fallback = false;
                        break;
                    }
                }
                self.output.iterations = iterations;
            }
        }
        let t4 = Instant::now();

        // 6. Output; the force-rate regularisations remember this step's forces.
        self.write_outputs()?;
        if !self.output.fallback {
            for t in &mut self.tasks {
                if let TaskKind::ForceRate(r) = &mut t.kind {
                    let mut k = 0;
                    for &c in &r.contacts {
                        let cols = self.layout.block(VariableBlock::Force(c))?;
                        let n = cols.len();
                        r.previous[k..k + n].copy_from_slice(&self.output.x[cols]);
                        k += n;
                    }
                    r.primed = true;
                }
            }
        }
        let t5 = Instant::now();
        self.output.timings = StepTimings {
            first_stage: t_stage - t0,
            dynamics: t1 - t_stage,
            rows: t2 - t1,
            assembly: t3 - t2,
            solve: t4 - t3,
            output: t5 - t4,
            total: t5 - t0,
        };
        Ok(&self.output)
    }

    /// Fills the assembler with this step's rows (every row from its one writer); exact-cone contacts on
    /// the active set give their cut rows, whose first index is kept for reading their multipliers.
    fn assemble(&mut self) -> Result<(), ControllerError> {
        let asm = &mut self.assembler;
        asm.clear();
        for t in &self.tasks {
            if t.kind.in_qp() {
                asm.add_task(t.kind.rows())?;
            }
        }
        for e in &self.entities {
            if !self.kinematic_only {
                asm.add_equality(&e.dynamics.unactuated)?;
                asm.add_inequality(&e.dynamics.actuated)?;
                if let Some(tb) = &e.dynamics.torque_bounds {
                    asm.add_bounds(tb)?;
                }
            }
            if let Some(d) = &e.damper {
                asm.add_bounds(&d.bounds)?;
            }
        }
        for d in &self.com_dampers {
            asm.add_inequality(&d.damper.rows)?;
        }
        for rows in self.collisions.rows() {
            asm.add_inequality(rows)?;
        }
        for c in &mut self.contacts {
            asm.add_inequality(&c.rows.rows)?;
            asm.add_bounds(&c.bounds)?;
            for cone in &c.cones {
                asm.add_cone(cone, &[0.0; 3])?;
            }
            if let Some(cuts) = &mut c.cuts {
                cuts.first_row = asm.inequality_rows_used();
                asm.add_inequality(&cuts.rows)?;
            }
        }
        if let Some(c) = &self.cascade {
            for b in &c.imposed {
                asm.add_bounds(b)?;
            }
        }
        asm.add_diagonal_regularisation(self.diagonal_regularisation)?;
        asm.finish()?;
        Ok(())
    }

    /// Before the assembly: every exact-cone point whose last force was within 10 tolerances of its cone's
    /// surface gets a cut along that force.
    fn anticipate_cones(&mut self) -> Result<(), ControllerError> {
        let settings = self.cone_settings;
        for (i, c) in self.contacts.iter_mut().enumerate() {
            if let (Some(cuts), true) = (&mut c.cuts, c.active) {
                let lam = &self.output.x[self.layout.block(VariableBlock::Force(i))?];
                cuts.anticipate(
                    lam,
                    10.0 * settings.tolerance,
                    self.cone_clock,
                    settings.wrong_cut,
                );
            }
        }
        Ok(())
    }

    /// After a solve: dates the active cuts, and when a point force leaves its exact cone by more than the
    /// tolerance (and rounds are left) adds the cuts that separate it. Returns whether any was added.
    fn refine_cones(&mut self) -> Result<bool, ControllerError> {
        self.cone_clock += 1;
        let settings = self.cone_settings;
        let z = self.backend.multipliers().ineq();
        let mut worst = 0.0f64;
        for (i, c) in self.contacts.iter_mut().enumerate() {
            if let Some(cuts) = &mut c.cuts {
                cuts.note_active(z, self.cone_clock);
                if c.active {
                    let lam = &self.output.x[self.layout.block(VariableBlock::Force(i))?];
                    worst = worst.max(cuts.residual(lam));
                }
            }
        }
        if worst <= settings.tolerance || self.output.cone_rounds >= settings.max_rounds {
            return Ok(false);
        }
        let mut added = 0;
        for (i, c) in self.contacts.iter_mut().enumerate() {
            if let (Some(cuts), true) = (&mut c.cuts, c.active) {
                let lam = &self.output.x[self.layout.block(VariableBlock::Force(i))?];
                added += cuts.refine(lam, settings.tolerance, self.cone_clock, settings.wrong_cut);
            }
        }
        Ok(added > 0)
    }

    /// Sets the active-set backend's `max_iterations` to `limit` (when given) and returns the one it had:
    /// a refinement round is bounded, so that a degenerate working set (nearly parallel cuts, many rows
    /// through an unloaded point's apex) costs a bounded time and the step keeps the last round's answer.
    fn round_iteration_limit(&mut self, limit: Option<u32>) -> Option<u32> {
        let backend: &mut dyn std::any::Any = self.backend.as_mut();
        let b = backend.downcast_mut::<ActiveSetBackend>()?;
        let before = b.settings().max_iterations;
        if let Some(limit) = limit {
            let mut s = b.settings().clone();
            s.max_iterations = limit;
            b.set_settings(s).ok()?;
        }
        Some(before)
    }

    /// The step solved again with its exact cones' refinement cuts dropped (the circumscribed squares only),
    /// counted as one round; its changes are added to `iterations`. Returns whether it solved.
    fn restart_from_squares(&mut self, t0: Instant, iterations: &mut u32) -> Result<bool, ControllerError> {
        self.reset_exact_cone_cuts();
        self.output.cone_rounds += 1;
        self.assemble()?;
        let solved = self.solve_once(t0, false)?;
        *iterations += self.output.iterations;
        Ok(solved)
    }

    /// A refinement round's new cuts written over their rows of the assembled problem (the rest of it is
    /// this tick's, unchanged), their row indices in `cone_rows`.
    fn rewrite_cuts(&mut self) -> Result<(), ControllerError> {
        self.cone_rows.clear();
        for c in &mut self.contacts {
            if let Some(cuts) = &mut c.cuts {
                let before = self.cone_rows.len();
                cuts.take_changed(&mut self.cone_rows);
                if self.cone_rows.len() > before {
                    self.assembler.rewrite_inequality(cuts.first_row, &cuts.rows)?;
                }
            }
        }
        Ok(())
    }

    /// One solve of the assembled problem into the output (status, iterations, objective, residual; the
    /// fallback when it fails). Returns whether it solved. `round`: a refinement round, whose problem is
    /// the last solve's but for the rows in `cone_rows` (the backend may continue from its last solve).
    fn solve_once(&mut self, t0: Instant, round: bool) -> Result<bool, ControllerError> {
        arm_time_limit(self.backend.as_mut(), self.tick_limit, self.backend_limit, t0);
        let problem = self.assembler.finish()?;
        let out = &mut self.output;
        let report = if round {
            self.backend.resolve(problem, &self.cone_rows, &mut out.x)
        } else {
            self.backend.solve(problem, &mut out.x)
        };
        if report.status.is_solved() && out.x.iter().all(|v| v.is_finite()) {
            out.status = report.status;
            out.iterations = report.iterations;
            out.fallback = false;
            out.objective = report.objective;
            out.primal_residual = report.primal_residual;
            return Ok(true);
        }
        self.fail(report.status);
        self.output.iterations = report.iterations;
        // A certified infeasible solve leaves a working set that is still dual feasible and makes a repeat of
        // the infeasibility cheap (measured on the squat QP: 154 working-set changes cold, 1 warm); other
        // failures may leave a bad one. A solve stopped at its time limit keeps its working set as well (dual
        // feasible): the next tick continues from it.
        if !matches!(
            report.status,
            SolveStatus::PrimalInfeasible | SolveStatus::MaxTime
        ) {
            self.backend.reset_warm_start();
        }
        Ok(false)
    }

    /// Accelerations, torques, wrenches and task costs from `output.x` (zeros on fallback).
    fn write_outputs(&mut self) -> Result<(), ControllerError> {
        let empty = empty_term();
        let out = &mut self.output;
        let mut cone = 0.0f64;
        for (i, (e, o)) in self.entities.iter().zip(&mut out.entities).enumerate() {
            let acc = self.layout.block(VariableBlock::Acceleration(i))?;
            o.acceleration.copy_from_slice(&out.x[acc]);
            let mut terms = [empty; MAX_CONTACTS_PER_ENTITY];
            let k = fill_terms(&e.contacts, &self.contacts, &mut terms);
            e.dynamics
                .torques(&self.layout, &out.x, &terms[..k], &mut o.torques)?;
        }
        for (i, (c, o)) in self.contacts.iter().zip(&mut out.contacts).enumerate() {
            let lam = &out.x[self.layout.block(VariableBlock::Force(i))?];
            o.active = c.active;
            o.coefficients.copy_from_slice(lam);
            let placement = c.frame.placement;
            o.frame_placement = placement;
            c.contact.points_into(&placement, &mut o.points_world)?;
            c.contact
                .point_forces_into(Side::A, lam, &placement, &mut o.point_forces_world)?;
            o.wrench_world = c.contact.wrench(Side::A, lam, &placement, Vec3::ZERO)?;
            o.reaction_world = c.contact.wrench(Side::B, lam, &placement, Vec3::ZERO)?;
            o.wrench_contact = c
                .contact
                .wrench(Side::A, lam, &c.contact_from_frame, Vec3::ZERO)?;
            if let (Some(mu), true) = (c.contact.kind().second_order_cone(), c.active) {
                cone = cone.max(cone_residual(mu, lam));
            }
        }
        out.cone_residual = cone;
        self.collisions.write_outputs(&mut out.collisions);
        for (t, o) in self.tasks.iter().zip(&mut out.task_costs) {
            o.value = match &t.kind {
                _ if out.fallback => f64::NAN,
                // Not in the QP before a first successful step.
                k if !k.in_qp() => 0.0,
                k => 0.5 * k.rows().cost_with(&out.x, &mut self.cost_scratch)?,
            };
        }
        Ok(())
    }

    fn check_states(&self, states: &[EntityInput<'_>]) -> Result<(), ControllerError> {
        if states.len() != self.entities.len() {
            return Err(ControllerError::StateCount {
                expected: self.entities.len(),
                got: states.len(),
            });
        }
        for (i, (e, s)) in self.entities.iter().zip(states).enumerate() {
            for (what, x, n) in [("q", s.q, e.model.nq), ("v", s.v, e.model.nv)] {
                if x.len() != n {
                    return Err(ControllerError::StateLength {
                        entity: i,
                        what,
                        expected: n,
                        got: x.len(),
                    });
                }
                if !x.iter().all(|v| v.is_finite()) {
                    return Err(ControllerError::NonFiniteState { entity: i, what });
                }
            }
        }
        Ok(())
    }
}
