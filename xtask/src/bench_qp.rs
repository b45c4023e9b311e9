//! `cargo xtask bench qp --from DIR [--peers] [--json FILE] [--table FILE] [--limit N]`: the QPs of a dump
//! (`mrqp scenario ... --dump-qp DIR`, `docs/qp-dump.md`) solved again by the project's backends and, with
//! `--peers`, by the peer solvers of `tools/qp/peers.py` on the same files, in the same run.
//!
//! Forms (per stage of the dump, the QPs in tick order):
//! - `cold`: a fresh backend per QP (its `setup`, which allocates the workspaces, outside the timing);
//! - `warm`: one backend for the whole sequence, each solve starting from the previous one's working set;
//! - Clarabel: one backend, interior point (cold by nature).
//!
//! The time is the wall time around `QpBackend::solve` (validation included), one solve per QP. Every
//! answer is checked: primal residual, stationarity (dual) residual, complementarity, and the contact point
//! forces against the dump's solution (N, through the dump's force maps); the dump's own answer is
//! certified by the same residuals.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::{self, File};
use std::io::BufReader;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Instant, SystemTime};

use anyhow::{Context, Result, bail};
use mrqp_qp::dump::{QpDumpReader, QpRecord};
use mrqp_qp::{
    ActiveSetBackend, ActiveSetSettings, ClarabelBackend, ClarabelSettings, Multipliers, QpBackend, QpDims,
    QpProblem,
};
use serde_json::{Value, json};

/// The peer script, relative to the workspace root.
pub const PEERS_SCRIPT: &str = "tools/qp/peers.py";
/// The peers' pinned requirements, relative to the workspace root.
pub const PEERS_REQUIREMENTS: &str = "tools/qp/requirements.txt";
/// The committed peer tables, relative to the workspace root.
pub const COMMITTED_TABLE: &str = "docs/bench/qp-peers.md";

/// What `cargo xtask bench qp` does.
#[derive(Clone, Debug)]
pub struct QpBenchOptions {
    /// The dump folder (holding `qp.dump`) or the dump file.
    pub from: PathBuf,
    /// Also run the peers (`tools/qp/peers.py`, installed into `target/qp-peers-venv`).
    pub peers: bool,
    /// Write the measurements as JSON (default `DIR/bench-qp.json`).
    pub json: Option<PathBuf>,
    /// Write the Markdown table to this file too.
    pub table: Option<PathBuf>,
    /// Solve only N records (after `skip`).
    pub limit: Option<usize>,
    /// Pass over the first N records (read, not solved).
    pub skip: usize,
}

/// Per-solve figures of one (stage, solver, form).
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Solve times (µs).
    pub times_us: Vec<f64>,
    /// Solves that did not return a solution.
    pub failed: usize,
    /// Worst contact point force error against the dump's solution (N).
    pub force_err_n: f64,
    /// Worst primal residual.
    pub primal: f64,
    /// Worst stationarity residual.
    pub dual: f64,
    /// Worst complementarity `|multiplier| × distance to its side`.
    pub compl: f64,
}

impl Series {
    fn add_accuracy(&mut self, a: &Accuracy) {
        self.force_err_n = self.force_err_n.max(a.force_err_n);
        self.primal = self.primal.max(a.primal);
        self.dual = self.dual.max(a.dual);
        self.compl = self.compl.max(a.compl);
    }
}

/// Accuracy of one answer.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Accuracy {
    /// Worst contact point force difference to the reference (N, Euclidean norm per point).
    pub force_err_n: f64,
    /// Largest constraint violation.
    pub primal: f64,
    /// `‖H x + g + A_eqᵀ y + Cᵀ z + w − Dᵀ λ‖∞`.
    pub dual: f64,
    /// Largest `|z_i| · |side_i − C_i x|` over the rows and bounds whose multiplier is non-zero (the side its
    /// sign selects), and the largest multiplier of the wrong sign.
    pub compl: f64,
}

/// Complementarity of `x` and the multipliers (see [`Accuracy::compl`]).
pub fn complementarity(p: &QpProblem, x: &[f64], m: &Multipliers) -> f64 {
    let QpDims { n, n_in, .. } = p.dims();
    let c = p.ineq_matrix();
    let mut worst: f64 = 0.0;
    let mut side = |z: f64, v: f64, lo: f64, hi: f64| {
        if lo == hi {
            return;
        }
        let s = if z > 0.0 {
            if hi.is_finite() { z * (hi - v).abs() } else { z }
        } else if z < 0.0 {
            if lo.is_finite() { -z * (v - lo).abs() } else { -z }
        } else {
            0.0
        };
        worst = worst.max(s);
    };
    for i in 0..n_in {
        let v: f64 = (0..n).map(|j| c[(i, j)] * x[j]).sum();
        side(m.ineq()[i], v, p.ineq_lower()[i], p.ineq_upper()[i]);
    }
    for j in 0..n {
        side(m.bounds()[j], x[j], p.lower_bounds()[j], p.upper_bounds()[j]);
    }
    worst
}

/// The accuracy of `x` (with multipliers `m`) on record `r`, forces against the record's own solution.
pub fn accuracy(r: &QpRecord, x: &[f64], m: &Multipliers) -> Accuracy {
    let p = &r.problem;
    let mut scratch = vec![0.0; p.dims().n];
    let dual = if m.eq().len() == p.dims().n_eq && m.bounds().len() == p.dims().n {
        p.dual_residual_soc(x, m.eq(), m.ineq(), m.bounds(), m.soc(), &mut scratch)
    } else {
        f64::NAN
    };
    let mut force: f64 = 0.0;
    for c in &r.contacts {
        let a = c.point_forces(&x[c.offset..c.offset + c.size]);
        let b = c.point_forces(&r.solution.x[c.offset..c.offset + c.size]);
        for (fa, fb) in a.iter().zip(&b) {
            let d = ((fa[0] - fb[0]).powi(2) + (fa[1] - fb[1]).powi(2) + (fa[2] - fb[2]).powi(2)).sqrt();
            force = force.max(d);
        }
    }
    Accuracy {
        force_err_n: force,
        primal: p.primal_residual(x),
        dual,
        compl: complementarity(p, x, m),
    }
}

/// `(median, p99, max)` of `v` (nearest rank; NaN when empty).
pub fn stats(v: &[f64]) -> (f64, f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let rank = |q: f64| s[((q * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1];
    (rank(0.5), rank(0.99), s[s.len() - 1])
}

/// The series of one (stage, solver, form) each.
pub type SeriesMap = BTreeMap<(String, String, String), Series>;

/// What [`solve_all`] returns: the run's metadata, the records solved, the bytes they take, the series.
pub type Solved = (String, usize, u64, SeriesMap);

/// The project's backends on every record; keyed by (stage, solver, form). Returns the run's metadata, the
/// records solved, the bytes they take in the dump and the series.
pub fn solve_all(path: &Path, skip: usize, limit: Option<usize>) -> Result<Solved> {
    let file = File::open(path).with_context(|| format!("{}: cannot open the QP dump", path.display()))?;
    let mut reader = QpDumpReader::new(path, BufReader::new(file))?;
    let meta = reader.meta().to_string();
    let mut out: SeriesMap = BTreeMap::new();
    let mut warm: BTreeMap<&'static str, (ActiveSetBackend, ClarabelBackend, Option<QpDims>)> =
        BTreeMap::new();
    let mut count = 0;
    let mut seen = 0;
    let mut start_bytes = reader.position();
    while let Some(r) = reader.next_record()? {
        seen += 1;
        if seen <= skip {
            start_bytes = reader.position();
            continue;
        }
        if limit.is_some_and(|l| count >= l) {
            break;
        }
        count += 1;
        let stage = r.stage.name();
        let dims = r.problem.dims();
        let certified = r.solution.status.is_solved();
        // The dump's answer, certified by the same residuals.
        {
            let s = out
                .entry((stage.into(), "dump (run)".into(), "as run".into()))
                .or_default();
            s.times_us.push(r.solution.solve_time_ns as f64 / 1e3);
            if certified {
                s.add_accuracy(&accuracy(&r, &r.solution.x, &r.solution.multipliers));
            } else {
                s.failed += 1;
            }
        }
        let entry = match warm.entry(stage) {
            std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::btree_map::Entry::Vacant(e) => e.insert((
                ActiveSetBackend::new(ActiveSetSettings::default())?,
                ClarabelBackend::new(ClarabelSettings::default())?,
                None,
            )),
        };
        if entry.2 != Some(dims) {
            if !r.problem.has_soc() {
                entry.0.setup(dims)?;
            }
            entry.1.setup(dims)?;
            entry.2 = Some(dims);
        }
        let mut cold = ActiveSetBackend::new(ActiveSetSettings::default())?;
        let mut x = vec![0.0; dims.n];
        let mut runs: Vec<(&str, &str, &mut dyn QpBackend)> = Vec::new();
        if !r.problem.has_soc() {
            cold.setup(dims)?;
            runs.push(("active_set", "cold", &mut cold));
            runs.push(("active_set", "warm", &mut entry.0));
        }
        runs.push(("clarabel", "cold", &mut entry.1));
        for (solver, form, b) in runs {
            let t = Instant::now();
            let rep = b.solve(&r.problem, &mut x);
            let us = t.elapsed().as_secs_f64() * 1e6;
            let s = out.entry((stage.into(), solver.into(), form.into())).or_default();
            // Times of the solved QPs only; the failures are counted.
            if !rep.status.is_solved() {
                s.failed += 1;
                continue;
            }
            s.times_us.push(us);
            if certified {
                s.add_accuracy(&accuracy(&r, &x, b.multipliers()));
            }
        }
    }
    if count == 0 {
        bail!(
            "{}: the dump has no record; run the scenario with --dump-qp again",
            path.display()
        );
    }
    Ok((meta, count, reader.position() - start_bytes, out))
}

fn venv_python(root: &Path) -> Result<PathBuf> {
    let venv = root.join("target").join("qp-peers-venv");
    let py = venv.join("bin").join("python");
    let stamp = venv.join("requirements.installed");
    let req = fs::read_to_string(root.join(PEERS_REQUIREMENTS)).context(PEERS_REQUIREMENTS)?;
    if fs::read_to_string(&stamp).ok().as_deref() == Some(req.as_str()) && py.is_file() {
        return Ok(py);
    }
    if !py.is_file() {
        let ok = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .context("python3 -m venv (the peers need Python 3 with venv and pip)")?
            .success();
        if !ok {
            bail!("python3 -m venv {} failed", venv.display());
        }
    }
    eprintln!(
        "installing the peer QP solvers ({PEERS_REQUIREMENTS}) into {}",
        venv.display()
    );
    let ok = Command::new(&py)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--only-binary",
            ":all:",
            "-r",
        ])
        .arg(root.join(PEERS_REQUIREMENTS))
        .status()
        .context("pip install of the peers")?
        .success();
    if !ok {
        bail!("pip install -r {PEERS_REQUIREMENTS} failed");
    }
    fs::write(&stamp, req)?;
    Ok(py)
}

/// Runs `tools/qp/peers.py` on the dump; its JSON.
fn run_peers(root: &Path, dump: &Path, skip: usize, limit: Option<usize>, json_out: &Path) -> Result<Value> {
    let py = venv_python(root)?;
    let mut cmd = Command::new(py);
    cmd.arg(root.join(PEERS_SCRIPT))
        .arg("--from")
        .arg(dump)
        .arg("--json")
        .arg(json_out);
    cmd.arg("--skip").arg(skip.to_string());
    if let Some(l) = limit {
        cmd.arg("--limit").arg(l.to_string());
    }
    let ok = cmd.status().context(PEERS_SCRIPT)?.success();
    if !ok {
        bail!("{PEERS_SCRIPT} failed on {}", dump.display());
    }
    let text = fs::read_to_string(json_out).with_context(|| json_out.display().to_string())?;
    Ok(serde_json::from_str(&text)?)
}

fn load() -> String {
    fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn cpu() -> String {
    fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}

fn num(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v == 0.0 {
        "0".into()
    } else if v.abs() >= 0.01 && v.abs() < 1e4 {
        format!("{v:.3}")
    } else {
        format!("{v:.1e}")
    }
}

fn us(v: f64) -> String {
    if v.is_nan() {
        "–".into()
    } else if v >= 100.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

/// One row of the table.
#[derive(Clone, Debug)]
pub struct Row {
    /// `main` or `first`.
    pub stage: String,
    /// Solver name (with its version for peers).
    pub solver: String,
    /// `cold`, `warm` or `as run`.
    pub form: String,
    /// QPs solved / QPs.
    pub solved: (usize, usize),
    /// Median, p99, max (µs).
    pub time: (f64, f64, f64),
    /// The solver's own reported time, median (µs), when it has one.
    pub internal_us: f64,
    /// Worst force error (N), primal, dual, complementarity.
    pub acc: (f64, f64, f64, f64),
}

fn row_from_series(stage: &str, solver: &str, form: &str, s: &Series) -> Row {
    let n = s.times_us.len();
    Row {
        stage: stage.into(),
        solver: solver.into(),
        form: form.into(),
        solved: (n, n + s.failed),
        time: stats(&s.times_us),
        internal_us: f64::NAN,
        acc: (s.force_err_n, s.primal, s.dual, s.compl),
    }
}

fn f(v: &Value, k: &str) -> f64 {
    v.get(k).and_then(Value::as_f64).unwrap_or(f64::NAN)
}

/// The Markdown table: per stage, the project's rows then the peers', each with its median's ratio to the
/// project's active set of the same form (cold for cold, warm for warm).
pub fn table(rows: &[Row]) -> String {
    let mut t = String::new();
    let _ = writeln!(
        t,
        "| stage | solver | form | solved | median µs | p99 µs | max µs | median / project's | internal median µs | worst force err N | primal | dual | compl. |"
    );
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let base_form = if r.form == "warm" { "warm" } else { "cold" };
        let base = rows
            .iter()
            .find(|b| b.stage == r.stage && b.solver == "active_set" && b.form == base_form)
            .map_or(f64::NAN, |b| b.time.0);
        let ratio = if r.form == "as run" {
            f64::NAN
        } else {
            r.time.0 / base
        };
        let _ = writeln!(
            t,
            "| {} | {} | {} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.stage,
            r.solver,
            r.form,
            r.solved.0,
            r.solved.1,
            us(r.time.0),
            us(r.time.1),
            us(r.time.2),
            if ratio.is_nan() {
                "–".into()
            } else {
                format!("{ratio:.2}")
            },
            us(r.internal_us),
            num(r.acc.0),
            num(r.acc.1),
            num(r.acc.2),
            num(r.acc.3),
        );
    }
    t
}

/// The command.
pub fn run(root: &Path, o: &QpBenchOptions) -> Result<()> {
    let dump = if o.from.is_dir() {
        o.from.join("qp.dump")
    } else {
        o.from.clone()
    };
    if !dump.is_file() {
        bail!(
            "{}: no QP dump; write one with `cargo xtask scenario NAME --dump-qp DIR` and pass DIR",
            dump.display()
        );
    }
    let dir = dump
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let load_before = load();
    let unix = SystemTime::now()
        .duration_since(SystemTime::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (meta, count, read_bytes, series) = solve_all(&dump, o.skip, o.limit)?;
    let mut rows: Vec<Row> = series
        .iter()
        .map(|((stage, solver, form), s)| row_from_series(stage, solver, form, s))
        .collect();
    // The project's rows first: active set cold, warm, Clarabel, then the run's own answer.
    let order = |r: &Row| match (r.solver.as_str(), r.form.as_str()) {
        ("active_set", "cold") => 0,
        ("active_set", "warm") => 1,
        ("clarabel", _) => 2,
        _ => 3,
    };
    rows.sort_by_key(|r| (r.stage != "main", order(r)));
    let mut versions = String::new();
    let mut peer_json = Value::Null;
    if o.peers {
        let pj = run_peers(root, &dump, o.skip, o.limit, &dir.join("peers.json"))?;
        for (name, v) in pj
            .get("versions")
            .and_then(Value::as_object)
            .into_iter()
            .flatten()
        {
            let _ = write!(versions, "{name} {}, ", v.as_str().unwrap_or("?"));
        }
        let mut peer_rows = Vec::new();
        for r in pj.get("rows").and_then(Value::as_array).into_iter().flatten() {
            let s = |k: &str| r.get(k).and_then(Value::as_str).unwrap_or("?").to_string();
            let n = r.get("n").and_then(Value::as_u64).unwrap_or(0) as usize;
            let solved = r.get("solved").and_then(Value::as_u64).unwrap_or(0) as usize;
            peer_rows.push(Row {
                stage: s("stage"),
                solver: s("solver"),
                form: s("form"),
                solved: (solved, n),
                time: (f(r, "median_us"), f(r, "p99_us"), f(r, "max_us")),
                internal_us: f(r, "internal_median_us"),
                acc: (f(r, "force_err_n"), f(r, "primal"), f(r, "dual"), f(r, "compl")),
            });
        }
        // Peers after the project's rows of their stage.
        for p in peer_rows {
            let at = rows
                .iter()
                .rposition(|r| r.stage == p.stage)
                .map_or(rows.len(), |i| i + 1);
            rows.insert(at, p);
        }
        peer_json = pj;
    }
    let load_after = load();
    let bytes = fs::metadata(&dump).map_or(0, |m| m.len());
    let meta_v: Value = serde_json::from_str(&meta).unwrap_or(Value::Null);
    let mut text = String::new();
    let window = match o.limit {
        Some(l) => format!("records {}..{}", o.skip, o.skip + l),
        None => format!("records {}..", o.skip),
    };
    let _ = writeln!(
        text,
        "{} ({} method, {} Hz): {count} QPs ({window}) from {} ({:.1} MB, {:.1} kB per QP)",
        meta_v.get("scenario").and_then(Value::as_str).unwrap_or("?"),
        meta_v.get("method").and_then(Value::as_str).unwrap_or("?"),
        meta_v.get("rate_hz").and_then(Value::as_f64).unwrap_or(f64::NAN),
        dump.display(),
        bytes as f64 / 1e6,
        read_bytes as f64 / 1e3 / count.max(1) as f64,
    );
    let _ = writeln!(
        text,
        "{}; {}; load average {load_before} before, {load_after} after",
        crate::bench::iso8601_utc(unix),
        cpu(),
    );
    if !versions.is_empty() {
        let _ = writeln!(text, "peers: {}", versions.trim_end_matches(", "));
    }
    let _ = writeln!(text);
    text.push_str(&table(&rows));
    print!("{text}");
    if let Some(t) = &o.table {
        crate::write_atomic(t, text.as_bytes())?;
    }
    let json_path = o.json.clone().unwrap_or_else(|| dir.join("bench-qp.json"));
    let rows_json: Vec<Value> = rows
        .iter()
        .map(|r| {
            json!({
                "stage": r.stage, "solver": r.solver, "form": r.form, "solved": r.solved.0, "n": r.solved.1,
                "median_us": r.time.0, "p99_us": r.time.1, "max_us": r.time.2, "internal_median_us": r.internal_us,
                "force_err_n": r.acc.0, "primal": r.acc.1, "dual": r.acc.2, "compl": r.acc.3,
            })
        })
        .collect();
    let j = json!({
        "dump": dump.display().to_string(),
        "meta": meta_v,
        "qps": count,
        "dump_bytes": bytes,
        "date": crate::bench::iso8601_utc(unix),
        "cpu": cpu(),
        "load_before": load_before,
        "load_after": load_after,
        "rows": rows_json,
        "peers": peer_json,
    });
    crate::write_atomic(&json_path, serde_json::to_string_pretty(&j)?.as_bytes())?;
    eprintln!("wrote {}", json_path.display());
    Ok(())
}

/// The committed peer table (`docs/bench/qp-peers.md`), for `cargo xtask bench` to print beside the others.
pub fn committed_table(root: &Path) -> Option<String> {
    fs::read_to_string(root.join(COMMITTED_TABLE)).ok()
}

/// The committed peer measurements (`docs/bench/qp-peers-*.json`, one per scenario).
pub fn committed_json(root: &Path) -> Vec<Value> {
    let mut files: Vec<PathBuf> = fs::read_dir(root.join("docs").join("bench"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("qp-peers-") && n.ends_with(".json"))
        })
        .collect();
    files.sort();
    files
        .iter()
        .filter_map(|p| fs::read_to_string(p).ok())
        .filter_map(|t| serde_json::from_str(&t).ok())
        .collect()
}

/// For `cargo xtask bench`: prints the committed peer table after the others, or, with `--json FILE`, adds
/// the committed measurements to FILE as `"qp_peers"` (`{"table", "runs"}`).
pub fn show_committed(root: &Path, json_out: Option<&Path>) -> Result<()> {
    match json_out {
        None => match committed_table(root) {
            Some(t) => println!(
                "\nQP solvers against their peers on the scenarios' dumped QPs ({COMMITTED_TABLE}):\n{t}"
            ),
            None => println!(
                "\nno committed QP peer table ({COMMITTED_TABLE}): cargo xtask bench qp --from DIR --peers"
            ),
        },
        Some(path) => {
            let text = fs::read_to_string(path).with_context(|| path.display().to_string())?;
            let mut doc: Value = serde_json::from_str(&text)?;
            if let Some(o) = doc.as_object_mut() {
                o.insert(
                    "qp_peers".into(),
                    json!({"table": COMMITTED_TABLE, "runs": committed_json(root)}),
                );
            }
            let mut text = serde_json::to_string_pretty(&doc)?;
            text.push('\n');
            crate::write_atomic(path, text.as_bytes())?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `min ½‖x‖² − x₀ − 3 x₁` with `x₁ ≤ 1`: `x = (1, 1)`, the bound's multiplier `w₁ = 2`; `x` is one
    /// contact's two coefficients, pushing along z.
    fn record() -> QpRecord {
        use mrqp_qp::dump::{DumpContact, DumpSolution, Stage};
        let dims = QpDims::new(2, 0, 0);
        let mut p = QpProblem::new(dims);
        p.hessian_mut()[(0, 0)] = 1.0;
        p.hessian_mut()[(1, 1)] = 1.0;
        p.gradient_mut().copy_from_slice(&[-1.0, -3.0]);
        p.upper_bounds_mut()[1] = 1.0;
        let mut m = Multipliers::new(dims);
        m.all_parts_mut().2[1] = 2.0;
        QpRecord {
            tick: 0,
            time_s: 0.0,
            stage: Stage::Main,
            problem: p,
            solution: DumpSolution {
                status: mrqp_qp::SolveStatus::Solved,
                iterations: 1,
                solve_time_ns: 1,
                objective: -3.0,
                primal_residual: 0.0,
                dual_residual: 0.0,
                x: vec![1.0, 1.0],
                multipliers: m,
                working_set: vec![],
            },
            contacts: vec![DumpContact {
                name: "c".into(),
                offset: 0,
                size: 2,
                n_points: 1,
                active: true,
                force_map: vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0],
            }],
        }
    }

    #[test]
    fn the_right_answer_is_accurate_and_a_wrong_one_is_not() {
        let r = record();
        let a = accuracy(&r, &r.solution.x, &r.solution.multipliers);
        assert_eq!(a, Accuracy::default(), "{a:?}");
        // Negative controls: a point off by 0.5 N on x₀ and infeasible on x₁, and a wrong multiplier.
        let a = accuracy(&r, &[1.5, 1.2], &r.solution.multipliers);
        assert!((a.force_err_n - 0.7).abs() < 1e-12, "{a:?}");
        assert!((a.primal - 0.2).abs() < 1e-12 && a.dual > 0.4, "{a:?}");
        let mut m = r.solution.multipliers.clone();
        m.all_parts_mut().2[1] = -2.0;
        let a = accuracy(&r, &r.solution.x, &m);
        assert!(a.dual > 3.9 && a.compl > 1.9, "{a:?}");
    }

    #[test]
    fn stats_are_nearest_rank() {
        let v: Vec<f64> = (1..=200).map(f64::from).collect();
        assert_eq!(stats(&v), (100.0, 198.0, 200.0));
        assert!(stats(&[]).0.is_nan());
    }

    #[test]
    fn ratios_are_against_the_same_form() {
        let row = |solver: &str, form: &str, median: f64| Row {
            stage: "main".into(),
            solver: solver.into(),
            form: form.into(),
            solved: (10, 10),
            time: (median, median, median),
            internal_us: f64::NAN,
            acc: (0.0, 0.0, 0.0, 0.0),
        };
        let t = table(&[
            row("active_set", "cold", 100.0),
            row("active_set", "warm", 50.0),
            row("daqp", "cold", 300.0),
            row("daqp", "warm", 25.0),
        ]);
        assert!(
            t.contains("| daqp | cold | 10/10 | 300 | 300 | 300 | 3.00 |"),
            "{t}"
        );
        assert!(
            t.contains("| daqp | warm | 10/10 | 25.0 | 25.0 | 25.0 | 0.50 |"),
            "{t}"
        );
    }
}
