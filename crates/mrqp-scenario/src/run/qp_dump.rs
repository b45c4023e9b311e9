//! `--dump-qp DIR`: the runner writes the QP of every K-th tick (both stages of a cascade) into
//! `DIR/qp.dump` (format: `mrqp_qp::dump`, `docs/qp-dump.md`), outside the controller's step: the step is
//! timed and run exactly as without the dump; only the writing, after it, allocates.

use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mrqp::Controller;
use mrqp_contact::Side;
use mrqp_dynamics::spatial::Vec3;
use mrqp_qp::dump::{DumpContact, DumpSolution, QpDumpWriter, Stage};
use mrqp_tasks::VariableBlock;

use super::{Method, ScenarioError};

/// The dump's file name inside the dump folder.
pub const QP_DUMP_FILE: &str = "qp.dump";

/// What to dump ([`RunOptions::dump_qp`](super::RunOptions::dump_qp)).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct QpDumpOptions {
    /// The folder (created when missing); the dump is `DIR/qp.dump`.
    pub dir: PathBuf,
    /// Dump every `every`-th tick (1: every tick), counting from tick 0. At least 1.
    pub every: usize,
}

impl QpDumpOptions {
    /// Every `every`-th tick into `dir`.
    pub fn new(dir: impl Into<PathBuf>, every: usize) -> Self {
        Self {
            dir: dir.into(),
            every,
        }
    }
    /// `DIR/qp.dump`.
    pub fn path(&self) -> PathBuf {
        self.dir.join(QP_DUMP_FILE)
    }
}

/// The open dump of one run, written under a temporary name and renamed by [`finish`](Self::finish).
pub(crate) struct QpDumpSink {
    every: usize,
    tmp: PathBuf,
    path: PathBuf,
    writer: QpDumpWriter<BufWriter<File>>,
    scratch: Vec<f64>,
}

fn err(path: &Path, what: impl std::fmt::Display) -> ScenarioError {
    ScenarioError::Setup(format!(
        "QP dump {}: {what}; choose another --dump-qp folder",
        path.display()
    ))
}

impl QpDumpSink {
    /// Creates `DIR` and the temporary `DIR/qp.dump.partial`, with the run's metadata.
    pub(crate) fn create(
        o: &QpDumpOptions,
        scenario: &str,
        method: Method,
        rate_hz: f64,
        ticks: usize,
        c: &Controller,
    ) -> Result<Self, ScenarioError> {
        if o.every == 0 {
            return Err(ScenarioError::Setup(
                "--dump-every must be at least 1 (1: every tick)".into(),
            ));
        }
        let path = o.path();
        fs::create_dir_all(&o.dir).map_err(|e| err(&o.dir, e))?;
        let tmp = o.dir.join(format!("{QP_DUMP_FILE}.partial"));
        let file = File::create(&tmp).map_err(|e| err(&tmp, e))?;
        let mut stages = vec![serde_json::json!({"stage": "main", "variables": variables(c)})];
        if let Some(f) = c.first_stage() {
            stages.push(serde_json::json!({"stage": "first", "variables": variables(f)}));
        }
        let meta = serde_json::json!({
            "format": "mrqp QP dump, docs/qp-dump.md",
            "scenario": scenario,
            "method": method.name(),
            "rate_hz": rate_hz,
            "dump_every": o.every,
            "ticks": ticks,
            "stages": stages,
        })
        .to_string();
        let writer = QpDumpWriter::create(&path, BufWriter::new(file), &meta).map_err(|e| err(&path, e))?;
        Ok(Self {
            every: o.every,
            tmp,
            path,
            writer,
            scratch: Vec::new(),
        })
    }

    /// After the step of tick `tick` at `time_s`: the first stage's QP (if any) and the main QP.
    pub(crate) fn after_step(
        &mut self,
        tick: usize,
        time_s: f64,
        c: &Controller,
    ) -> Result<(), ScenarioError> {
        if !tick.is_multiple_of(self.every) {
            return Ok(());
        }
        if let Some(f) = c.first_stage() {
            self.write(tick, time_s, Stage::First, f)?;
        }
        self.write(tick, time_s, Stage::Main, c)
    }

    fn write(&mut self, tick: usize, time_s: f64, stage: Stage, c: &Controller) -> Result<(), ScenarioError> {
        let p = c.problem();
        let out = c.output();
        let m = c.multipliers().clone();
        self.scratch.resize(p.dims().n, 0.0);
        let dual = p.dual_residual_soc(&out.x, m.eq(), m.ineq(), m.bounds(), m.soc(), &mut self.scratch);
        let solution = DumpSolution {
            status: out.status,
            iterations: out.iterations,
            solve_time_ns: out.timings.solve.as_nanos() as u64,
            objective: out.objective,
            primal_residual: out.primal_residual,
            dual_residual: dual,
            x: out.x.clone(),
            multipliers: m,
            working_set: c.working_set().map(<[_]>::to_vec).unwrap_or_default(),
        };
        let mut contacts = Vec::with_capacity(out.contacts.len());
        for (i, (contact, o)) in c.contacts().zip(&out.contacts).enumerate() {
            let range = c.layout().block(VariableBlock::Force(i))?;
            let size = contact.n_coefficients();
            let n_points = contact.n_points();
            let k = contact.coefficients_per_point().max(1);
            let mut unit = vec![0.0; size];
            let mut points = vec![Vec3::ZERO; n_points];
            let mut force_map = Vec::with_capacity(3 * size);
            for j in 0..size {
                unit[j] = 1.0;
                contact.point_forces_into(Side::A, &unit, &o.frame_placement, &mut points)?;
                unit[j] = 0.0;
                let f = points[j / k];
                force_map.extend_from_slice(&[f.x, f.y, f.z]);
            }
            contacts.push(DumpContact {
                name: o.name.clone(),
                offset: range.start,
                size,
                n_points,
                active: o.active,
                force_map,
            });
        }
        self.writer
            .write_parts(tick as u64, time_s, stage, p, &solution, &contacts)
            .map_err(|e| err(&self.path, e))
    }

    /// Flushes and renames the dump to `DIR/qp.dump`; the number of records and bytes.
    pub(crate) fn finish(self) -> Result<(usize, u64), ScenarioError> {
        let (records, bytes) = (self.writer.records(), self.writer.bytes());
        let w = self.writer.finish().map_err(|e| err(&self.path, e))?;
        w.into_inner()
            .map_err(|e| err(&self.path, e.error()))?
            .sync_all()
            .map_err(|e| err(&self.path, e))?;
        fs::rename(&self.tmp, &self.path).map_err(|e| err(&self.path, e))?;
        Ok((records, bytes))
    }
}

/// The layout's blocks, for the metadata: `{"name", "kind", "offset", "size"}` each.
fn variables(c: &Controller) -> Vec<serde_json::Value> {
    let l = c.layout();
    let mut v = Vec::new();
    for (i, e) in l.entities().iter().enumerate() {
        if let Ok(r) = l.block(VariableBlock::Acceleration(i)) {
            v.push(serde_json::json!({"name": e.name, "kind": "acceleration", "offset": r.start, "size": r.len()}));
        }
    }
    for (i, e) in l.entities().iter().enumerate() {
        if l.has_torques(i)
            && let Ok(r) = l.block(VariableBlock::Torque(i))
        {
            v.push(serde_json::json!({"name": e.name, "kind": "torque", "offset": r.start, "size": r.len()}));
        }
    }
    for (i, ct) in l.contacts().iter().enumerate() {
        if let Ok(r) = l.block(VariableBlock::Force(i)) {
            v.push(serde_json::json!({"name": ct.name, "kind": "force", "offset": r.start, "size": r.len()}));
        }
    }
    v
}
