//! `cargo xtask bench --paired N [--filter SUBSTR]`: the dynamics of mrqp and Pinocchio C++ timed alternately,
//! N rounds in one run, on the same model and state, with callgrind's instruction counts beside (the figure
//! the load of a shared machine does not move). Method and reading: `docs/bench/dynamics-paired.md`.
//!
//! 1. The dynamics bench (`crates/mrqp-urdf/benches/algorithms.rs`, run with `--list`, so it times nothing)
//!    writes its state files; this module reads each one back (the model, q, v, a, tau and mrqp's RNEA) and
//!    checks that mrqp's RNEA on the model rebuilt from the file is the file's, so the Rust side times what
//!    the bench and the C++ side time.
//! 2. Per model, one `pinocchio_timing STATE --serve` process (it checks its own RNEA against the file's first).
//! 3. Per round, per algorithm: the Rust timing here and the C++ timing by the server, each `repeat` batches of
//!    `number` calls and the median batch per call, exactly as the C++ program times; the order of the two
//!    alternates from round to round. The ratio of the round is mrqp / C++.
//! 4. Per algorithm: the median of the N ratios and their spread (quartiles, extremes), beside the median
//!    times of each side.
//! 5. With valgrind: per model, the Rust side (`cargo xtask bench-count`, this binary) and the C++ side
//!    (`--count`) each run every algorithm `CALLS` times inside a non-inlined `counted_calls` under
//!    callgrind, which counts only there and writes one dump per algorithm: instructions per call.

use std::fmt::Write as _;
use std::fs;
use std::hint::black_box;
use std::io::{BufRead, BufReader, Write as _};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, ChildStdout, Command, Stdio};
use std::time::Instant;

use anyhow::{Context, Result, bail, ensure};
use faer::Mat;
use mrqp_dynamics::spatial::{Mat3, Se3, Vec3};
use mrqp_dynamics::{
    Data, FrameId, InertialSpec, JointKind, JointLimits, JointSpec, LinkSpec, Model, ModelSpec,
    ReferenceFrame, RootJoint,
};

use crate::bench::PINOCCHIO_CPP_TIMED;

/// Batches per timing and calls per batch of one side's timing in one round.
pub const REPEAT: u32 = 15;
/// Calls per batch (see [`REPEAT`]).
pub const NUMBER: u32 = 200;
/// Calls counted per algorithm under callgrind.
pub const COUNT_CALLS: u32 = 20;
/// The largest relative difference allowed between mrqp's RNEA on the rebuilt model and the state file's.
pub const RNEA_SELF_TOLERANCE: f64 = 1e-12;

/// One state file read back: the model rebuilt and the timed state.
pub struct StateCase {
    /// The model's name in the benchmark ids (`jvrc1`).
    pub name: String,
    /// The model.
    pub model: Model,
    /// The frame of `frame_jacobian`.
    pub frame: FrameId,
    /// Configuration (nq).
    pub q: Vec<f64>,
    /// Velocity (nv).
    pub v: Vec<f64>,
    /// Acceleration (nv).
    pub a: Vec<f64>,
    /// ABA's torques (nv).
    pub tau: Vec<f64>,
}

fn numbers(file: &Path, line: usize, key: &str, words: &[&str], n: usize) -> Result<Vec<f64>> {
    ensure!(
        words.len() == n,
        "{}:{line}: `{key}` needs {n} numbers, got {}",
        file.display(),
        words.len()
    );
    words
        .iter()
        .map(|w| {
            w.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .with_context(|| format!("{}:{line}: `{key}`: `{w}` is not a finite number", file.display()))
        })
        .collect()
}

/// One `joint` line of an inline tree (format: `tools/bench/pinocchio_cpp/pinocchio_timing.cpp`).
struct TreeJoint {
    name: String,
    parent: usize,
    kind: Option<JointKind>,
    placement: Se3,
    inertial: InertialSpec,
    body: String,
}

fn tree_joint(file: &Path, line: usize, w: &[&str], njoints: usize) -> Result<TreeJoint> {
    let at = || format!("{}:{line}", file.display());
    ensure!(w.len() >= 3, "{}: `joint` needs NAME PARENT TYPE", at());
    let parent: usize = w[1].parse().ok().filter(|p| *p < njoints).with_context(|| {
        format!(
            "{}: joint `{}`: parent `{}` is not an earlier joint",
            at(),
            w[0],
            w[1]
        )
    })?;
    let (kind, rest) = match w[2] {
        "freeflyer" => (None, &w[3..]),
        "spherical" => (Some(JointKind::Spherical), &w[3..]),
        t @ ("revolute" | "continuous" | "prismatic") => {
            ensure!(w.len() >= 6, "{}: joint `{}`: axis needed", at(), w[0]);
            let x = numbers(file, line, "axis", &w[3..6], 3)?;
            let axis = Vec3::new(x[0], x[1], x[2]);
            let kind = match t {
                "revolute" => JointKind::Revolute { axis },
                "continuous" => JointKind::Continuous { axis },
                _ => JointKind::Prismatic { axis },
            };
            (Some(kind), &w[6..])
        }
        t => bail!(
            "{}: joint `{}`: unknown type `{t}` (freeflyer, spherical, revolute, continuous, prismatic)",
            at(),
            w[0]
        ),
    };
    ensure!(
        rest.len() == 23,
        "{}: joint `{}`: placement, inertia and body need 23 fields, got {}",
        at(),
        w[0],
        rest.len()
    );
    let n = numbers(file, line, "joint", &rest[..22], 22)?;
    let rotation = Mat3::from_rows([[n[0], n[1], n[2]], [n[3], n[4], n[5]], [n[6], n[7], n[8]]]);
    Ok(TreeJoint {
        name: w[0].to_string(),
        parent,
        kind,
        placement: Se3::new(rotation, Vec3::new(n[9], n[10], n[11])),
        inertial: InertialSpec {
            mass: n[12],
            com: Vec3::new(n[13], n[14], n[15]),
            inertia: Mat3::symmetric(n[16], n[17], n[18], n[19], n[20], n[21]),
        },
        body: rest[22].to_string(),
    })
}

/// The spec of an inline tree: joint 1 the free-flyer root at the world's origin, the others in model order.
fn tree_spec(file: &Path, name: &str, joints: &[TreeJoint]) -> Result<ModelSpec> {
    let Some(root) = joints.first() else {
        bail!("{}: `tree` has no `joint` line", file.display());
    };
    ensure!(
        root.kind.is_none() && root.parent == 0 && root.placement == Se3::IDENTITY,
        "{}: the first joint must be a free flyer on the world at the identity (got `{}`)",
        file.display(),
        root.name
    );
    let mut spec = ModelSpec::new(name);
    spec.root_joint = RootJoint::FreeFlyer;
    for (k, j) in joints.iter().enumerate() {
        spec.links.push(LinkSpec {
            name: j.body.clone(),
            inertial: Some(j.inertial),
        });
        if k == 0 {
            continue;
        }
        let Some(kind) = j.kind else {
            bail!(
                "{}: joint `{}`: only the root may be a free flyer",
                file.display(),
                j.name
            );
        };
        ensure!(
            j.parent >= 1,
            "{}: joint `{}`: only the root hangs on the world",
            file.display(),
            j.name
        );
        spec.joints.push(JointSpec {
            name: j.name.clone(),
            kind,
            parent: joints[j.parent - 1].body.clone(),
            child: j.body.clone(),
            parent_from_joint: j.placement,
            limits: JointLimits::default(),
        });
    }
    Ok(spec)
}

/// Reads a state file written by the dynamics bench and rebuilds its model; checks that mrqp's RNEA on it
/// equals the file's `rnea` line (relative [`RNEA_SELF_TOLERANCE`]).
pub fn read_state(file: &Path) -> Result<StateCase> {
    let text = fs::read_to_string(file).with_context(|| format!("reading {}", file.display()))?;
    let (mut name, mut frame) = (String::new(), String::new());
    let mut urdf: Option<PathBuf> = None;
    let mut tree: Option<Vec<TreeJoint>> = None;
    let (mut nq, mut nv) = (0usize, 0usize);
    let mut vectors: [(&str, Vec<f64>); 5] = [
        ("q", vec![]),
        ("v", vec![]),
        ("a", vec![]),
        ("tau", vec![]),
        ("rnea", vec![]),
    ];
    for (k, l) in text.lines().enumerate() {
        let line = k + 1;
        let w: Vec<&str> = l.split_whitespace().collect();
        let Some((&key, rest)) = w.split_first() else {
            continue;
        };
        if line == 1 {
            ensure!(
                w == ["mrqp-bench-state", "1"],
                "{}:1: not an mrqp bench state (expected `mrqp-bench-state 1`)",
                file.display()
            );
            continue;
        }
        match key {
            "name" => name = rest.join(" "),
            "urdf" => urdf = Some(PathBuf::from(l.trim_start()["urdf".len()..].trim())),
            "tree" => tree = Some(Vec::new()),
            "joint" => {
                let Some(t) = tree.as_mut() else {
                    bail!(
                        "{}:{line}: `joint` lines need a `tree` line before them",
                        file.display()
                    );
                };
                let j = tree_joint(file, line, rest, t.len() + 1)?;
                t.push(j);
            }
            "frame" => frame = rest.join(" "),
            "nq" | "nv" => {
                let n = rest
                    .first()
                    .and_then(|x| x.parse().ok())
                    .with_context(|| format!("{}:{line}: `{key}` needs a count", file.display()))?;
                *(if key == "nq" { &mut nq } else { &mut nv }) = n;
            }
            _ => {
                let Some(slot) = vectors.iter_mut().find(|(k, _)| *k == key) else {
                    bail!("{}:{line}: unknown key `{key}`", file.display());
                };
                let n = if key == "q" { nq } else { nv };
                ensure!(
                    n > 0,
                    "{}:{line}: `nq` and `nv` must come before `{key}`",
                    file.display()
                );
                slot.1 = numbers(file, line, key, rest, n)?;
            }
        }
    }
    ensure!(!name.is_empty(), "{}: no `name` line", file.display());
    for (key, x) in &vectors {
        ensure!(!x.is_empty(), "{}: no `{key}` line", file.display());
    }
    let spec = match (&urdf, &tree) {
        (Some(path), None) => {
            mrqp_urdf::load_file(path, RootJoint::FreeFlyer)
                .with_context(|| format!("{}: the model's URDF", file.display()))?
                .spec
        }
        (None, Some(joints)) => tree_spec(file, &name, joints)?,
        _ => bail!("{}: needs exactly one of `urdf` and `tree`", file.display()),
    };
    let model = Model::compile(&spec).with_context(|| format!("{}: compiling the model", file.display()))?;
    ensure!(
        model.nq == nq && model.nv == nv,
        "{}: the model has nq {}, nv {} but the state has nq {nq}, nv {nv}",
        file.display(),
        model.nq,
        model.nv
    );
    let frame_id = model
        .frame_id(&frame)
        .with_context(|| format!("{}: frame `{frame}` is not in the model", file.display()))?;
    let [(_, q), (_, v), (_, a), (_, tau), (_, rnea)] = vectors;
    let mut d = Data::new(&model);
    mrqp_dynamics::rnea(&model, &mut d, &q, &v, &a).with_context(|| format!("{}: RNEA", file.display()))?;
    let err = rnea_error(&d.tau, &rnea);
    ensure!(
        err <= RNEA_SELF_TOLERANCE,
        "{}: mrqp's RNEA on the model read back differs from the file's by {err:.1e} (relative; tolerance \
         {RNEA_SELF_TOLERANCE:.0e}): the file does not describe the state the bench timed",
        file.display()
    );
    Ok(StateCase {
        name,
        model,
        frame: frame_id,
        q,
        v,
        a,
        tau,
    })
}

/// `max_k |x_k - ref_k| / max(1, |ref_k|)` (the C++ program's check).
pub fn rnea_error(x: &[f64], reference: &[f64]) -> f64 {
    x.iter()
        .zip(reference)
        .map(|(x, r)| (x - r).abs() / r.abs().max(1.0))
        .fold(0.0, f64::max)
}

/// The Rust side of one algorithm id (without the model): its workspace and the call the bench times.
pub struct RustCalls<'a> {
    case: &'a StateCase,
    data: Data,
    jac: Mat<f64>,
    qo: Vec<f64>,
}

impl<'a> RustCalls<'a> {
    /// Workspaces for `case`.
    pub fn new(case: &'a StateCase) -> Self {
        RustCalls {
            case,
            data: Data::new(&case.model),
            jac: Mat::zeros(6, case.model.nv),
            qo: vec![0.0; case.model.nq],
        }
    }

    /// Prepares `id` (the joint Jacobians that `frame_jacobian` reads) and checks that it runs on the state.
    pub fn prepare(&mut self, id: &str) -> Result<()> {
        let c = self.case;
        mrqp_dynamics::compute_joint_jacobians(&c.model, &mut self.data, &c.q)?;
        ensure!(
            self.call(id)?,
            "{}/{}: the Rust call failed on the state",
            id,
            c.name
        );
        Ok(())
    }

    /// One call of `id`, as `crates/mrqp-urdf/benches/algorithms.rs` times it; `Ok(false)` when the call
    /// returned an error, `Err` for an id that is not an algorithm of the bench.
    pub fn call(&mut self, id: &str) -> Result<bool> {
        Ok(self.call_alg(Alg::of(id)?))
    }

    /// `repeat` batches of `number` calls of `id`: the median and the fastest batch per call (µs).
    pub fn time_us(&mut self, id: &str, repeat: u32, number: u32) -> Result<(f64, f64)> {
        let alg = Alg::of(id)?;
        black_box(self.call_alg(alg)); // warm up
        let mut batches = Vec::with_capacity(repeat as usize);
        for _ in 0..repeat {
            let t0 = Instant::now();
            for _ in 0..number {
                black_box(self.call_alg(alg));
            }
            batches.push(t0.elapsed().as_secs_f64() * 1e6 / f64::from(number));
        }
        let min = batches.iter().copied().fold(f64::INFINITY, f64::min);
        Ok((quantile(&mut batches, 0.5), min))
    }

    /// One call of `alg` (the timed loop's form of [`RustCalls::call`]: no string comparison per call).
    #[inline(always)]
    fn call_alg(&mut self, alg: Alg) -> bool {
        let c = self.case;
        let (m, d, q, v, a) = (&c.model, &mut self.data, black_box(&c.q[..]), &c.v[..], &c.a[..]);
        use mrqp_dynamics as md;
        match alg {
            Alg::Rnea => md::rnea(m, d, q, v, a).is_ok(),
            Alg::Nle => md::nonlinear_effects(m, d, q, v).is_ok(),
            Alg::Crba => md::crba(m, d, q).is_ok(),
            Alg::Aba => md::aba(m, d, q, v, &c.tau).is_ok(),
            Alg::JointJacobians => md::compute_joint_jacobians(m, d, q).is_ok(),
            Alg::ComJacobian => md::jacobian_center_of_mass(m, d, q).is_ok(),
            Alg::ForwardKinematics => md::forward_kinematics_acceleration(m, d, q, v, a).is_ok(),
            Alg::FramesForwardKinematics => {
                let ok = md::forward_kinematics(m, d, q).is_ok();
                md::update_frame_placements(m, d);
                ok
            }
            Alg::Ccrba => md::ccrba(m, d, q, v).is_ok(),
            Alg::CentroidalRate => md::centroidal_momentum_time_variation(m, d, q, v, a).is_ok(),
            Alg::FrameJacobian => md::frame_jacobian(
                m,
                d,
                black_box(c.frame),
                ReferenceFrame::LocalWorldAligned,
                self.jac.as_mut(),
            )
            .is_ok(),
            Alg::Integrate => md::integrate(m, q, v, &mut self.qo).is_ok(),
        }
    }
}

/// The algorithms of [`PINOCCHIO_CPP_TIMED`], in that order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Alg {
    Rnea,
    Nle,
    Crba,
    Aba,
    JointJacobians,
    ComJacobian,
    ForwardKinematics,
    FramesForwardKinematics,
    Ccrba,
    CentroidalRate,
    FrameJacobian,
    Integrate,
}

impl Alg {
    const ALL: [Alg; 12] = [
        Alg::Rnea,
        Alg::Nle,
        Alg::Crba,
        Alg::Aba,
        Alg::JointJacobians,
        Alg::ComJacobian,
        Alg::ForwardKinematics,
        Alg::FramesForwardKinematics,
        Alg::Ccrba,
        Alg::CentroidalRate,
        Alg::FrameJacobian,
        Alg::Integrate,
    ];

    fn of(id: &str) -> Result<Alg> {
        PINOCCHIO_CPP_TIMED
            .iter()
            .position(|a| *a == id)
            .map(|k| Alg::ALL[k])
            .with_context(|| format!("`{id}` is not an algorithm of the dynamics bench"))
    }
}

/// The `p` quantile of `x` (linear between order statistics; sorts `x`); NaN when empty.
pub fn quantile(x: &mut [f64], p: f64) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    x.sort_by(f64::total_cmp);
    let h = p.clamp(0.0, 1.0) * (x.len() - 1) as f64;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    x[lo] + (h - lo as f64) * (x[hi] - x[lo])
}

/// The region callgrind counts: `calls` calls of `f`, never inlined (its name is the toggle pattern).
#[inline(never)]
pub fn counted_calls(f: &mut dyn FnMut(), calls: u32) {
    for _ in 0..calls {
        f();
    }
}

/// `cargo xtask bench-count STATE --calls K`: the Rust half of the instruction counts. After one warm-up call
/// of each, every algorithm of [`PINOCCHIO_CPP_TIMED`] runs `calls` times inside [`counted_calls`]; prints the
/// ids in that order.
pub fn count(state: &Path, calls: u32) -> Result<()> {
    let case = read_state(state)?;
    let mut r = RustCalls::new(&case);
    for id in PINOCCHIO_CPP_TIMED {
        r.prepare(id)?;
    }
    mrqp_dynamics::compute_joint_jacobians(&case.model, &mut r.data, &case.q)?;
    let mut out = String::new();
    for id in PINOCCHIO_CPP_TIMED {
        let alg = Alg::of(id)?;
        counted_calls(
            &mut || {
                black_box(r.call_alg(alg));
            },
            calls,
        );
        let _ = writeln!(out, "{id}/{}", case.name);
    }
    print!("{out}");
    Ok(())
}

/// The total instruction count of a callgrind output file (its `totals:` or `summary:` line).
pub fn callgrind_total(text: &str) -> Option<u64> {
    text.lines()
        .find_map(|l| l.strip_prefix("totals:").or_else(|| l.strip_prefix("summary:")))
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
}

/// Runs `cmd` under callgrind counting only inside `counted_calls`; returns per printed id the instructions
/// per call.
///
/// `dump_pattern` names the function for `--dump-after`: a pattern other than the toggle's own string (callgrind
/// keeps one setting per pattern string, so the same string for both drops one of them).
fn callgrind(
    mut cmd: Vec<String>,
    dump_pattern: &str,
    out_dir: &Path,
    tag: &str,
    calls: u32,
) -> Result<Vec<(String, f64)>> {
    fs::create_dir_all(out_dir).with_context(|| format!("creating {}", out_dir.display()))?;
    for e in fs::read_dir(out_dir).into_iter().flatten().flatten() {
        if e.file_name().to_string_lossy().starts_with(tag) {
            let _ = fs::remove_file(e.path());
        }
    }
    let base = out_dir.join(format!("{tag}.out"));
    let mut args = vec![
        "--tool=callgrind".to_string(),
        format!("--callgrind-out-file={}", base.display()),
        "--collect-atstart=no".to_string(),
        "--toggle-collect=*counted_calls*".to_string(),
        format!("--dump-after={dump_pattern}"),
    ];
    args.append(&mut cmd);
    let out = Command::new("valgrind")
        .args(&args)
        .stderr(Stdio::piped())
        .output()
        .context("running valgrind")?;
    if !out.status.success() {
        bail!(
            "valgrind {} failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or("")
        );
    }
    let ids: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    // Dumps are `<base>.<n>`, n = 1, 2, ... in the order of the calls of `counted_calls`.
    let mut totals = Vec::new();
    for n in 1..=ids.len() {
        let p = PathBuf::from(format!("{}.{n}", base.display()));
        let text =
            fs::read_to_string(&p).with_context(|| format!("reading callgrind's dump {}", p.display()))?;
        let total = callgrind_total(&text).with_context(|| format!("{}: no totals line", p.display()))?;
        totals.push(total as f64 / f64::from(calls));
    }
    Ok(ids.into_iter().zip(totals).collect())
}

/// One model's C++ server (`pinocchio_timing STATE --serve`).
struct Server {
    child: Child,
    stdin: ChildStdin,
    stdout: BufReader<ChildStdout>,
}

impl Server {
    fn start(exe: &Path, state: &Path) -> Result<(Server, String, f64)> {
        let mut child = Command::new(exe)
            .arg(state)
            .arg("--serve")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .with_context(|| format!("starting {} {} --serve", exe.display(), state.display()))?;
        let (Some(stdin), Some(stdout)) = (child.stdin.take(), child.stdout.take()) else {
            bail!("{}: no pipes", exe.display());
        };
        let mut s = Server {
            child,
            stdin,
            stdout: BufReader::new(stdout),
        };
        let hello = s.line()?;
        let v: serde_json::Value = serde_json::from_str(&hello).with_context(|| {
            format!(
                "{} {} --serve: its first line is not JSON (`{hello}`); the RNEA check failed: see its message above",
                exe.display(),
                state.display()
            )
        })?;
        let version = v["pinocchio"].as_str().unwrap_or("?").to_string();
        let err = v
            .pointer("/rnea_check/max_rel_error")
            .and_then(serde_json::Value::as_f64)
            .context("the C++ server's first line has no rnea_check.max_rel_error")?;
        Ok((s, version, err))
    }

    fn line(&mut self) -> Result<String> {
        let mut l = String::new();
        let n = self.stdout.read_line(&mut l).context("reading the C++ server")?;
        ensure!(n > 0, "the C++ server ended early (see its message above)");
        Ok(l.trim().to_string())
    }

    fn time_us(&mut self, id: &str, repeat: u32, number: u32) -> Result<(f64, f64)> {
        writeln!(self.stdin, "{id} {repeat} {number}").context("writing to the C++ server")?;
        self.stdin.flush().context("writing to the C++ server")?;
        let l = self.line()?;
        let mut w = l.split_whitespace().map(str::parse::<f64>);
        match (w.next(), w.next()) {
            (Some(Ok(med)), Some(Ok(min))) if med > 0.0 && min > 0.0 => Ok((med, min)),
            _ => bail!("the C++ server answered `{l}` to `{id} {repeat} {number}`"),
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The measurements of one benchmark id over the rounds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Paired {
    /// Benchmark id (`crba/jvrc1`).
    pub id: String,
    /// Per round: mrqp's median per call (µs).
    pub rust_us: Vec<f64>,
    /// Per round: Pinocchio C++'s median per call (µs).
    pub cpp_us: Vec<f64>,
    /// Instructions per call: mrqp, Pinocchio C++ (callgrind), when counted.
    pub instructions: Option<(f64, f64)>,
}

impl Paired {
    /// The per-round ratios mrqp / C++.
    pub fn ratios(&self) -> Vec<f64> {
        self.rust_us
            .iter()
            .zip(&self.cpp_us)
            .map(|(r, c)| r / c)
            .collect()
    }
}

fn loadavg() -> String {
    fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".to_string())
}

/// The goal of issue 11: mrqp at most this fraction of Pinocchio C++'s time.
pub const GOAL_RATIO: f64 = 0.8;

/// The table of a paired run (Markdown).
pub fn table(rows: &[Paired], header: &str) -> String {
    let mut out = String::from(header);
    out.push_str(
        "\n| id | mrqp (µs) | C++ (µs) | mrqp / C++ median | p25-p75 | min-max | ≤ 0.8 | mrqp instr | C++ instr | instr ratio |\n\
         |---|---:|---:|---:|---:|---:|:---:|---:|---:|---:|\n",
    );
    for r in rows {
        let mut ratios = r.ratios();
        let (med, p25, p75) = (
            quantile(&mut ratios, 0.5),
            quantile(&mut ratios, 0.25),
            quantile(&mut ratios, 0.75),
        );
        let (lo, hi) = (
            ratios.first().copied().unwrap_or(f64::NAN),
            ratios.last().copied().unwrap_or(f64::NAN),
        );
        let rust = quantile(&mut r.rust_us.clone(), 0.5);
        let cpp = quantile(&mut r.cpp_us.clone(), 0.5);
        let verdict = if p75 <= GOAL_RATIO {
            "yes"
        } else if med <= GOAL_RATIO {
            "median"
        } else {
            "no"
        };
        let (ri, ci, ir) = match r.instructions {
            Some((a, b)) => (format!("{a:.0}"), format!("{b:.0}"), format!("{:.2}", a / b)),
            None => ("-".into(), "-".into(), "-".into()),
        };
        let _ = writeln!(
            out,
            "| {} | {rust:.2} | {cpp:.2} | {med:.2} | {p25:.2}-{p75:.2} | {lo:.2}-{hi:.2} | {verdict} | {ri} | {ci} | {ir} |",
            r.id
        );
    }
    out.push_str(
        "\nmrqp / C++: per round, each side's median batch per call, the two timed one after the other on the same \
         model and state (the order alternating by round); the median of the rounds' ratios and their spread. \
         ≤ 0.8: `yes` when the upper quartile of the ratios is at most 0.8, `median` when only the median is. \
         instr: instructions per call under callgrind (independent of the load).\n",
    );
    out
}

/// `cargo xtask bench --paired ROUNDS [--filter SUBSTR]`.
pub fn run(root: &Path, cache: &Path, rounds: u32, filter: Option<&str>) -> Result<()> {
    let (_, target_dir) = crate::bench::discover(root)?;
    let state_dir = target_dir.join("pinocchio-cpp").join("paired-states");
    let _ = fs::remove_dir_all(&state_dir);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    eprintln!("bench: cargo bench -p mrqp-urdf --bench algorithms -- --list (writes the timed states)");
    let status = Command::new(&cargo)
        .args([
            "bench",
            "-p",
            "mrqp-urdf",
            "--bench",
            "algorithms",
            "--",
            "--list",
        ])
        .current_dir(root)
        .env("MRQP_MODEL_CACHE", cache)
        .env("MRQP_BENCH_STATE_DIR", &state_dir)
        .stdout(Stdio::null())
        .status()
        .with_context(|| format!("running `{cargo} bench -p mrqp-urdf --bench algorithms`"))?;
    ensure!(
        status.success(),
        "the dynamics bench failed to write its states ({status})"
    );
    let mut states: Vec<PathBuf> = fs::read_dir(&state_dir)
        .with_context(|| format!("reading {}", state_dir.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "state"))
        .collect();
    states.sort();
    ensure!(
        !states.is_empty(),
        "the dynamics bench wrote no state into {}",
        state_dir.display()
    );
    let exe = crate::bench::build_pinocchio_cpp(root, &target_dir)
        .map_err(|why| anyhow::anyhow!("the paired run needs Pinocchio C++: {why}"))?;

    let cases: Vec<StateCase> = states.iter().map(|s| read_state(s)).collect::<Result<_>>()?;
    let ids = |case: &StateCase| -> Vec<&'static str> {
        PINOCCHIO_CPP_TIMED
            .iter()
            .copied()
            .filter(|a| filter.is_none_or(|f| format!("{a}/{}", case.name).contains(f)))
            .collect()
    };
    ensure!(
        cases.iter().any(|c| !ids(c).is_empty()),
        "no dynamics benchmark id contains `{}`",
        filter.unwrap_or("")
    );
    let load_start = loadavg();
    let began = Instant::now();
    let mut rows: Vec<Paired> = Vec::new();
    let mut version = String::new();
    let mut checks = Vec::new();
    for (case, state) in cases.iter().zip(&states) {
        let ids = ids(case);
        if ids.is_empty() {
            continue;
        }
        let (mut server, v, err) = Server::start(&exe, state)?;
        version = v;
        checks.push(format!("{} {err:.1e}", case.name));
        let mut rust = RustCalls::new(case);
        for id in &ids {
            rust.prepare(id)?;
        }
        let first = rows.len();
        rows.extend(ids.iter().map(|id| Paired {
            id: format!("{id}/{}", case.name),
            ..Paired::default()
        }));
        for round in 0..rounds {
            for (k, id) in ids.iter().enumerate() {
                if *id == "frame_jacobian" {
                    mrqp_dynamics::compute_joint_jacobians(&case.model, &mut rust.data, &case.q)?;
                }
                let (r, c) = if round % 2 == 0 {
                    let r = rust.time_us(id, REPEAT, NUMBER)?;
                    (r, server.time_us(id, REPEAT, NUMBER)?)
                } else {
                    let c = server.time_us(id, REPEAT, NUMBER)?;
                    (rust.time_us(id, REPEAT, NUMBER)?, c)
                };
                rows[first + k].rust_us.push(r.0);
                rows[first + k].cpp_us.push(c.0);
            }
            eprintln!("bench: paired {} round {}/{rounds}", case.name, round + 1);
        }
    }
    let timed_s = began.elapsed().as_secs_f64();
    let load_end = loadavg();

    // Instruction counts, both sides, when valgrind is there.
    let counted = Command::new("valgrind")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    let mut count_note = String::new();
    if counted {
        let me = std::env::current_exe().context("the path of this program")?;
        let out_dir = target_dir.join("pinocchio-cpp").join("callgrind");
        for (case, state) in cases.iter().zip(&states) {
            if ids(case).is_empty() {
                continue;
            }
            eprintln!("bench: callgrind on {} (mrqp, then Pinocchio C++)", case.name);
            let rust = callgrind(
                vec![
                    me.display().to_string(),
                    "bench-count".into(),
                    state.display().to_string(),
                    "--calls".into(),
                    COUNT_CALLS.to_string(),
                ],
                "*bench_paired::counted_calls*",
                &out_dir,
                &format!("mrqp-{}", case.name),
                COUNT_CALLS,
            )?;
            let cpp = callgrind(
                vec![
                    exe.display().to_string(),
                    state.display().to_string(),
                    "--count".into(),
                    COUNT_CALLS.to_string(),
                ],
                "*counted_calls(*",
                &out_dir,
                &format!("cpp-{}", case.name),
                COUNT_CALLS,
            )?;
            for row in rows.iter_mut() {
                let r = rust.iter().find(|(id, _)| *id == row.id).map(|(_, n)| *n);
                let c = cpp.iter().find(|(id, _)| *id == row.id).map(|(_, n)| *n);
                if let (Some(r), Some(c)) = (r, c) {
                    row.instructions = Some((r, c));
                }
            }
        }
    } else {
        count_note = " Instruction counts skipped: no `valgrind` on PATH.".to_string();
    }
    let unix = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let header = format!(
        "Paired run {}: `cargo xtask bench --paired {rounds}{}`, {rounds} rounds of {REPEAT} x {NUMBER} calls \
         per side and algorithm, {timed_s:.0} s; load average {load_start} at the start, {load_end} at the end; \
         {} ({} cores). Pinocchio {version} C++ ({}, g++ {}), its RNEA against mrqp's: {}. Callgrind: {COUNT_CALLS} \
         calls per algorithm.{count_note}\n",
        crate::bench::iso8601_utc(unix),
        filter.map(|f| format!(" --filter {f}")).unwrap_or_default(),
        crate::bench::cpu_model().unwrap_or_else(|| "?".into()),
        std::thread::available_parallelism().map(|n| n.get()).unwrap_or(0),
        crate::bench::PINOCCHIO_CPP_SOURCE,
        crate::bench::PINOCCHIO_CPP_FLAGS[1..3].join(" "),
        checks.join(", "),
    );
    let text = table(&rows, &header);
    let md = target_dir.join("pinocchio-cpp").join("paired.md");
    crate::write_atomic(&md, text.as_bytes())?;
    print!("{text}");
    eprintln!("bench: the table is also in {}", md.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A two-body tree: the free-flyer root and one revolute joint, as the bench writes it.
    fn tree_state(mass: &str, rnea: &[f64]) -> String {
        let mut s = String::from("mrqp-bench-state 1\nname toy\ntree\n");
        s.push_str("joint root_joint 0 freeflyer 1 0 0 0 1 0 0 0 1 0 0 0 2 0 0 0.1 0.1 0 0 0.2 0 0.3 base\n");
        s.push_str(&format!(
            "joint j1 1 revolute 0 1 0 1 0 0 0 1 0 0 0 1 0 0 -0.3 {mass} 0 0 -0.2 0.05 0 0 0.05 0 0.01 leg\n"
        ));
        s.push_str("frame leg\nnq 8\nnv 7\n");
        s.push_str(
            "q 0.1 0.2 0.3 0 0 0.6 0.8 0.4\nv 0.1 -0.2 0.3 0.4 0.5 -0.6 0.7\na 1 2 3 -1 -2 0.5 0.25\n",
        );
        s.push_str("tau 0 0 0 0 0 0 0\n");
        s.push_str("rnea");
        for x in rnea {
            s.push_str(&format!(" {x}"));
        }
        s.push('\n');
        s
    }

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn a_tree_state_reads_back_and_a_wrong_one_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        // First read with a placeholder RNEA: refused, and the message gives the file.
        let p = write(dir.path(), "toy.state", &tree_state("1.5", &[0.0; 7]));
        let e = format!("{:#}", read_state(&p).err().unwrap());
        assert!(e.contains("toy.state") && e.contains("RNEA"), "{e}");
        // mrqp's torques on the same spec, then the file with them reads back.
        let case = {
            let spec_text = tree_state("1.5", &[0.0; 7]);
            let joints: Vec<TreeJoint> = spec_text
                .lines()
                .filter(|l| l.starts_with("joint "))
                .enumerate()
                .map(|(k, l)| {
                    let w: Vec<&str> = l.split_whitespace().skip(1).collect();
                    tree_joint(&p, k + 4, &w, k + 1).unwrap()
                })
                .collect();
            let model = Model::compile(&tree_spec(&p, "toy", &joints).unwrap()).unwrap();
            let mut d = Data::new(&model);
            let q = [0.1, 0.2, 0.3, 0.0, 0.0, 0.6, 0.8, 0.4];
            let v = [0.1, -0.2, 0.3, 0.4, 0.5, -0.6, 0.7];
            let a = [1.0, 2.0, 3.0, -1.0, -2.0, 0.5, 0.25];
            mrqp_dynamics::rnea(&model, &mut d, &q, &v, &a).unwrap();
            d.tau.clone()
        };
        let p = write(dir.path(), "toy.state", &tree_state("1.5", &case));
        let got = read_state(&p).unwrap();
        assert_eq!((got.name.as_str(), got.model.nq, got.model.nv), ("toy", 8, 7));
        // Negative control: one body's mass changed by 1 % no longer gives the file's torques.
        let p = write(dir.path(), "toy.state", &tree_state("1.515", &case));
        assert!(format!("{:#}", read_state(&p).err().unwrap()).contains("differs from the file's"));
        // A malformed line names the file and the line.
        let bad = tree_state("1.5", &case).replace("nv 7\n", "nv 7\nq 1 2\n");
        let p = write(dir.path(), "bad.state", &bad);
        let e = format!("{:#}", read_state(&p).err().unwrap());
        assert!(
            e.contains("bad.state:9") && e.contains("`q` needs 8 numbers"),
            "{e}"
        );
    }

    #[test]
    fn every_algorithm_of_the_cpp_list_has_a_rust_call() {
        for (k, id) in PINOCCHIO_CPP_TIMED.iter().enumerate() {
            assert_eq!(Alg::of(id).unwrap(), Alg::ALL[k]);
        }
        assert!(Alg::of("crba2").is_err());
    }

    #[test]
    fn quantiles_and_the_verdict() {
        let mut x = vec![4.0, 1.0, 3.0, 2.0];
        assert_eq!(quantile(&mut x, 0.5), 2.5);
        assert_eq!(quantile(&mut x, 0.25), 1.75);
        assert_eq!(quantile(&mut x, 1.0), 4.0);
        assert!(quantile(&mut [], 0.5).is_nan());
        let row = |id: &str, rust: &[f64]| Paired {
            id: id.into(),
            rust_us: rust.to_vec(),
            cpp_us: vec![10.0; rust.len()],
            instructions: Some((700.0, 1000.0)),
        };
        let t = table(
            &[
                row("crba/jvrc1", &[7.0, 7.5, 7.9]),
                row("aba/jvrc1", &[7.0, 8.0, 9.0]),
                row("rnea/jvrc1", &[8.5, 9.0, 9.9]),
            ],
            "h\n",
        );
        let cells = |id: &str| -> Vec<String> {
            let l = t.lines().find(|l| l.starts_with(&format!("| {id} "))).unwrap();
            l.split('|').map(|c| c.trim().to_string()).collect()
        };
        assert_eq!(
            cells("crba/jvrc1")[4..8],
            ["0.75", "0.72-0.77", "0.70-0.79", "yes"]
        );
        assert_eq!(cells("aba/jvrc1")[7], "median");
        assert_eq!(cells("rnea/jvrc1")[7], "no");
        assert_eq!(cells("rnea/jvrc1")[8..11], ["700", "1000", "0.70"]);
    }

    #[test]
    fn callgrind_totals_are_read() {
        assert_eq!(callgrind_total("events: Ir\nsummary: 1234\n"), Some(1234));
        assert_eq!(callgrind_total("events: Ir\ntotals: 99\n"), Some(99));
        assert_eq!(callgrind_total("events: Ir\n"), None);
    }
}
