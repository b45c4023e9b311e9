//! `cargo xtask bench [--json FILE] [--quick] [--filter SUBSTR]`: run the workspace's criterion benches, read
//! the medians this run wrote under `<target>/criterion`, and report them next to the reference timings of
//! [`crate::anchors`] and, when Python can import `pinocchio`, next to Pinocchio timed through its Python
//! binding in the same run (`tools/bench/pinocchio_timing.py`), and next to Pinocchio C++ timed in the same run
//! on the very states the Rust benches time (`tools/bench/pinocchio_cpp/pinocchio_timing.cpp`, built here with
//! g++ against the headers of the `pin` wheel in `target/python-venv`; see [`pinocchio_cpp`]).
//!
//! Bench targets are found with `cargo metadata` (every target of kind `bench` of a workspace member), so new
//! benches are picked up without editing this file. The target directory is the one `cargo metadata`
//! reports, which honours `CARGO_TARGET_DIR`.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::SystemTime;

use anyhow::{Context, Result, bail};
use serde_json::{Value, json};

use crate::{anchors, models};

/// The Pinocchio timing script, relative to the workspace root.
pub const PINOCCHIO_SCRIPT: &str = "tools/bench/pinocchio_timing.py";

/// The algorithms `tools/bench/pinocchio_timing.py` times (as `<algorithm>/jvrc1`).
pub const PINOCCHIO_TIMED: &[&str] = &[
    "rnea",
    "nle",
    "crba",
    "aba",
    "joint_jacobians",
    "com_jacobian",
    "forward_kinematics",
    "frames_forward_kinematics",
    "ccrba",
];

/// The C++ timing program, relative to the workspace root.
pub const PINOCCHIO_CPP_SOURCE: &str = "tools/bench/pinocchio_cpp/pinocchio_timing.cpp";

/// The header-only packages the C++ program needs beside the `pin` wheel (its build extras): Eigen and
/// urdfdom's headers, pinned to the versions the wheel was built against (libpinocchio 4.1.0's `build` extras).
pub const PINOCCHIO_CPP_HEADER_PACKAGES: &[&str] = &["cmeel-eigen==3.4.1", "cmeel-urdfdom-headers==3.0.0"];

/// The compiler flags of the C++ program. `-O3 -DNDEBUG` as Pinocchio's own benchmarks; no `-march=native`
/// because the workspace's Rust is built for the generic x86-64 target (no `target-cpu` in
/// `.cargo/config.toml`), so both sides use the same instruction set. The defines are those the wheel's CMake
/// targets export (`lib/cmake/pinocchio/pinocchioTargets.cmake`), less `PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION`:
/// the algorithms are instantiated from the headers, compiled with these flags.
pub const PINOCCHIO_CPP_FLAGS: &[&str] = &[
    "-std=c++17",
    "-O3",
    "-DNDEBUG",
    "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
    "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
    "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
    "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
    "-DPINOCCHIO_WITH_URDFDOM",
    "-DPINOCCHIO_URDFDOM_HEADERS_MAJOR_VERSION=3",
    "-DPINOCCHIO_URDFDOM_HEADERS_MINOR_VERSION=0",
    "-DPINOCCHIO_URDFDOM_HEADERS_PATCH_VERSION=0",
];

/// The algorithms the C++ program times (as `<algorithm>/<model>`, every model the dynamics bench writes a
/// state for): the ids of `crates/mrqp-urdf/benches/algorithms.rs`.
pub const PINOCCHIO_CPP_TIMED: &[&str] = &[
    "rnea",
    "nle",
    "crba",
    "aba",
    "joint_jacobians",
    "com_jacobian",
    "forward_kinematics",
    "frames_forward_kinematics",
    "ccrba",
    "centroidal_rate",
    "frame_jacobian",
    "integrate",
];

/// One criterion bench target of a workspace package.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BenchTarget {
    /// Package name.
    pub package: String,
    /// Bench target name.
    pub name: String,
}

/// One measured benchmark.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Criterion's benchmark id (`rnea/jvrc1`).
    pub name: String,
    /// Median time per iteration (ns).
    pub median_ns: f64,
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string())
}

/// The bench targets and the target directory, from the output of `cargo metadata --no-deps`.
pub fn parse_metadata(meta: &Value) -> Result<(Vec<BenchTarget>, PathBuf)> {
    let target_dir = meta
        .get("target_directory")
        .and_then(Value::as_str)
        .context("cargo metadata: no `target_directory`")?;
    let members: Vec<&str> = meta
        .get("workspace_members")
        .and_then(Value::as_array)
        .map(|m| m.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let mut targets = Vec::new();
    for p in meta
        .get("packages")
        .and_then(Value::as_array)
        .context("cargo metadata: no `packages`")?
    {
        let id = p.get("id").and_then(Value::as_str).unwrap_or_default();
        if !members.is_empty() && !members.contains(&id) {
            continue;
        }
        let package = p
            .get("name")
            .and_then(Value::as_str)
            .context("cargo metadata: package without a name")?;
        for t in p.get("targets").and_then(Value::as_array).into_iter().flatten() {
            let is_bench = t
                .get("kind")
                .and_then(Value::as_array)
                .is_some_and(|k| k.iter().any(|k| k == "bench"));
            if let (true, Some(name)) = (is_bench, t.get("name").and_then(Value::as_str)) {
                targets.push(BenchTarget {
                    package: package.to_string(),
                    name: name.to_string(),
                });
            }
        }
    }
    targets.sort_by(|a, b| (&a.package, &a.name).cmp(&(&b.package, &b.name)));
    Ok((targets, PathBuf::from(target_dir)))
}

pub(crate) fn discover(root: &Path) -> Result<(Vec<BenchTarget>, PathBuf)> {
    let cargo = cargo();
    let out = Command::new(&cargo)
        .args(["metadata", "--no-deps", "--format-version", "1"])
        .current_dir(root)
        .stderr(Stdio::inherit())
        .output()
        .with_context(|| format!("running `{cargo} metadata`"))?;
    if !out.status.success() {
        bail!(
            "`{cargo} metadata --no-deps --format-version 1` failed ({})",
            out.status
        );
    }
    let meta: Value = serde_json::from_slice(&out.stdout).context("parsing the output of cargo metadata")?;
    parse_metadata(&meta)
}

/// `s` as a regular expression matching itself (criterion's filter is a regex; ours is a substring).
pub fn regex_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if "\\.+*?()|[]{}^$#&-~".contains(c) {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// Reads `<dir>/estimates.json` and `<dir>/benchmark.json` of a criterion `new` folder.
fn read_new_dir(dir: &Path) -> Result<Measurement> {
    let read = |name: &str| -> Result<Value> {
        let p = dir.join(name);
        let text = fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))
    };
    let est = read("estimates.json")?;
    let median_ns = est
        .pointer("/median/point_estimate")
        .and_then(Value::as_f64)
        .with_context(|| {
            format!(
                "{}: no median.point_estimate",
                dir.join("estimates.json").display()
            )
        })?;
    let bench = read("benchmark.json")?;
    let name = bench
        .get("full_id")
        .or_else(|| bench.get("title"))
        .and_then(Value::as_str)
        .with_context(|| format!("{}: no full_id or title", dir.join("benchmark.json").display()))?;
    Ok(Measurement {
        name: name.to_string(),
        median_ns,
    })
}

/// Writes `<dir>/.xtask-bench-start` and returns its modification time: the start of a run on the clock that
/// stamps files (coarser than [`SystemTime::now`], so comparing file times with `now()` could miss results).
pub fn start_marker(dir: &Path) -> Result<SystemTime> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let p = dir.join(".xtask-bench-start");
    fs::write(&p, b"start of the last `cargo xtask bench`\n")
        .with_context(|| format!("writing {}", p.display()))?;
    fs::metadata(&p)
        .and_then(|m| m.modified())
        .with_context(|| format!("reading the modification time of {}", p.display()))
}

/// Every criterion result under `criterion_dir` whose `new/estimates.json` was written at or after `since`,
/// sorted by name.
pub fn collect_results(criterion_dir: &Path, since: SystemTime) -> Result<Vec<Measurement>> {
    let mut out = Vec::new();
    let mut stack = vec![criterion_dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let Ok(entries) = fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let path = e.path();
            if !e.file_type().is_ok_and(|t| t.is_dir()) {
                continue;
            }
            let est = path.join("estimates.json");
            if e.file_name() == "new" && est.is_file() {
                let fresh = fs::metadata(&est)
                    .and_then(|m| m.modified())
                    .is_ok_and(|t| t >= since);
                if fresh {
                    out.push(read_new_dir(&path)?);
                }
            } else {
                stack.push(path);
            }
        }
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out.dedup_by(|a, b| a.name == b.name);
    Ok(out)
}

/// Pinocchio timed through its Python binding: `(version, [(benchmark id, µs)])`, or why not.
pub type PinocchioPy = std::result::Result<(String, Vec<(String, f64)>), String>;

fn pinocchio_py(root: &Path, cache: &Path, quick: bool) -> PinocchioPy {
    let py = models::python();
    let probe = Command::new(&py)
        .args(["-c", "import numpy, pinocchio"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
    if !probe.is_ok_and(|s| s.success()) {
        return Err(format!("`{py} -c \"import pinocchio\"` fails"));
    }
    let urdf = cache.join("jvrc1").join("jvrc1.urdf");
    let mut cmd = Command::new(&py);
    cmd.arg(root.join(PINOCCHIO_SCRIPT))
        .arg("--urdf")
        .arg(&urdf)
        .args(["--model-name", "jvrc1"]);
    if quick {
        cmd.arg("--quick");
    }
    eprintln!("bench: {py} {PINOCCHIO_SCRIPT} --urdf {}", urdf.display());
    let out = cmd
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("running {PINOCCHIO_SCRIPT}: {e}"))?;
    if !out.status.success() {
        return Err(format!("{PINOCCHIO_SCRIPT} failed ({})", out.status));
    }
    let v: Value = serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("{PINOCCHIO_SCRIPT} printed invalid JSON: {e}"))?;
    let version = v["pinocchio"].as_str().unwrap_or("?").to_string();
    let results = v["results_us"]
        .as_object()
        .map(|m| {
            m.iter()
                .filter_map(|(k, x)| x.as_f64().map(|x| (k.clone(), x)))
                .collect()
        })
        .unwrap_or_default();
    Ok((version, results))
}

/// Pinocchio C++ timed in this run: the version, the flags, and per model the RNEA check and the timings.
#[derive(Clone, Debug, PartialEq)]
pub struct CppRun {
    /// Pinocchio's version (`4.1.0`).
    pub version: String,
    /// Benchmark id and median time per call (µs), every model.
    pub results_us: Vec<(String, f64)>,
    /// Per model: the largest relative difference of Pinocchio's RNEA from mrqp's on the timed state.
    pub rnea_check: Vec<(String, f64)>,
}

/// Pinocchio C++ in this run, or why not.
pub type PinocchioCpp = std::result::Result<CppRun, String>;

/// One model's output of the C++ program: `(model, version, RNEA error, [(id, µs)])`.
pub type CppOutput = (String, String, f64, Vec<(String, f64)>);

/// Parses and checks one model's output of the C++ program.
pub fn parse_cpp_output(text: &str) -> Result<CppOutput> {
    let v: Value = serde_json::from_str(text.trim()).context("the C++ program printed invalid JSON")?;
    let field = |k: &str| {
        v.get(k)
            .with_context(|| format!("the C++ program's JSON has no `{k}`"))
    };
    let model = field("model")?
        .as_str()
        .context("`model` is not a string")?
        .to_string();
    let version = field("pinocchio")?
        .as_str()
        .context("`pinocchio` is not a string")?
        .to_string();
    let err = field("rnea_check")?
        .get("max_rel_error")
        .and_then(Value::as_f64)
        .context("`rnea_check.max_rel_error` is not a number")?;
    let mut results = Vec::new();
    for (k, x) in field("results_us")?
        .as_object()
        .context("`results_us` is not an object")?
    {
        let us = x
            .as_f64()
            .filter(|us| us.is_finite() && *us > 0.0)
            .with_context(|| format!("`results_us.{k}` is not a positive number"))?;
        if !k.ends_with(&format!("/{model}")) {
            bail!("`results_us.{k}` is not a benchmark of model `{model}`");
        }
        results.push((k.clone(), us));
    }
    Ok((model, version, err, results))
}

/// The folder of the `pin` wheel's C++ prefix (`include/`, `lib/`) in `target/python-venv`, if any.
fn cmeel_prefix(root: &Path) -> Option<PathBuf> {
    let lib = root.join("target").join("python-venv").join("lib");
    fs::read_dir(&lib)
        .ok()?
        .flatten()
        .map(|e| e.path().join("site-packages").join("cmeel.prefix"))
        .find(|p| p.join("include").join("pinocchio").is_dir())
}

/// Builds the C++ program into `<target>/pinocchio-cpp/` when its source or flags changed; returns its path.
pub(crate) fn build_pinocchio_cpp(root: &Path, target_dir: &Path) -> std::result::Result<PathBuf, String> {
    let Some(prefix) = cmeel_prefix(root) else {
        return Err(
            "no Pinocchio C++ headers in target/python-venv (`cargo xtask python` installs the `pin` \
                    wheel there)"
                .to_string(),
        );
    };
    let include = prefix.join("include");
    if !include.join("eigen3").is_dir() || !include.join("urdfdom_headers").is_dir() {
        let py = root.join("target").join("python-venv").join("bin").join("python");
        eprintln!(
            "bench: {} -m pip install {}",
            py.display(),
            PINOCCHIO_CPP_HEADER_PACKAGES.join(" ")
        );
        let status = Command::new(&py)
            .args(["-m", "pip", "install", "--quiet"])
            .args(PINOCCHIO_CPP_HEADER_PACKAGES)
            .status()
            .map_err(|e| format!("running {} -m pip: {e}", py.display()))?;
        if !status.success() {
            return Err(format!(
                "installing {} into target/python-venv failed ({status})",
                PINOCCHIO_CPP_HEADER_PACKAGES.join(" ")
            ));
        }
    }
    let source = root.join(PINOCCHIO_CPP_SOURCE);
    let out_dir = target_dir.join("pinocchio-cpp");
    fs::create_dir_all(&out_dir).map_err(|e| format!("creating {}: {e}", out_dir.display()))?;
    let exe = out_dir.join("pinocchio_timing");
    let lib = prefix.join("lib");
    let mut args: Vec<String> = PINOCCHIO_CPP_FLAGS.iter().map(|s| s.to_string()).collect();
    for sub in ["", "eigen3", "urdfdom_headers", "urdfdom"] {
        args.push(format!("-I{}", include.join(sub).display()));
    }
    args.push(source.display().to_string());
    args.extend(["-o".to_string(), exe.display().to_string()]);
    args.push(format!("-L{}", lib.display()));
    args.extend(["-lpinocchio_parsers", "-lpinocchio_default", "-lurdfdom_model"].map(String::from));
    args.push(format!("-Wl,-rpath,{}", lib.display()));
    let stamp = out_dir.join("build-command.txt");
    let source_text =
        fs::read_to_string(&source).map_err(|e| format!("reading {}: {e}", source.display()))?;
    let want = format!("g++ {}\n{}", args.join(" "), source_text.len());
    let fresh = exe.is_file()
        && fs::read_to_string(&stamp).is_ok_and(|s| s == want)
        && match (
            fs::metadata(&exe).and_then(|m| m.modified()),
            fs::metadata(&source).and_then(|m| m.modified()),
        ) {
            (Ok(e), Ok(s)) => e >= s,
            _ => false,
        };
    if fresh {
        return Ok(exe);
    }
    eprintln!(
        "bench: g++ {PINOCCHIO_CPP_SOURCE} -> {} (about 2 min on two cores)",
        exe.display()
    );
    let began = std::time::Instant::now();
    let out = Command::new("g++")
        .args(&args)
        .output()
        .map_err(|e| format!("running g++: {e}"))?;
    if !out.status.success() {
        let text = String::from_utf8_lossy(&out.stderr);
        let first = text
            .lines()
            .find(|l| l.contains("error"))
            .unwrap_or("")
            .to_string();
        return Err(format!(
            "g++ failed to build {PINOCCHIO_CPP_SOURCE} ({}): {first}",
            out.status
        ));
    }
    eprintln!("bench: built in {:.0} s", began.elapsed().as_secs_f64());
    fs::write(&stamp, want).map_err(|e| format!("writing {}: {e}", stamp.display()))?;
    Ok(exe)
}

/// Builds and runs the C++ program on every state file the Rust bench wrote into `state_dir`.
///
/// Returns `Err(reason)` when it cannot run (no headers, no compiler, no state); fails the command when it ran
/// and Pinocchio's RNEA differs from mrqp's (the two sides would not time the same computation).
pub fn pinocchio_cpp(root: &Path, target_dir: &Path, state_dir: &Path, quick: bool) -> Result<PinocchioCpp> {
    let mut states: Vec<PathBuf> = match fs::read_dir(state_dir) {
        Ok(d) => d
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "state"))
            .collect(),
        Err(_) => Vec::new(),
    };
    states.sort();
    if states.is_empty() {
        return Ok(Err(format!(
            "the dynamics bench wrote no state into {}",
            state_dir.display()
        )));
    }
    let exe = match build_pinocchio_cpp(root, target_dir) {
        Ok(exe) => exe,
        Err(why) => return Ok(Err(why)),
    };
    let mut run = CppRun {
        version: String::new(),
        results_us: Vec::new(),
        rnea_check: Vec::new(),
    };
    for state in &states {
        let mut cmd = Command::new(&exe);
        cmd.arg(state);
        if quick {
            cmd.arg("--quick");
        }
        eprintln!("bench: {} {}", exe.display(), state.display());
        let out = cmd
            .stderr(Stdio::inherit())
            .output()
            .with_context(|| format!("running {}", exe.display()))?;
        if !out.status.success() {
            bail!(
                "{} {} failed ({}): see its message above",
                exe.display(),
                state.display(),
                out.status
            );
        }
        let (model, version, err, results) = parse_cpp_output(&String::from_utf8_lossy(&out.stdout))
            .with_context(|| format!("{} {}", exe.display(), state.display()))?;
        run.version = version;
        run.rnea_check.push((model, err));
        run.results_us.extend(results);
    }
    Ok(Ok(run))
}

/// The CPU model from `/proc/cpuinfo`, if readable.
pub(crate) fn cpu_model() -> Option<String> {
    let text = fs::read_to_string("/proc/cpuinfo").ok()?;
    text.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_string())
}

/// `YYYY-MM-DDTHH:MM:SSZ` of a Unix time (UTC, proleptic Gregorian calendar).
pub fn iso8601_utc(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    // Howard Hinnant's civil_from_days.
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

fn format_us(us: f64) -> String {
    if us < 10.0 {
        format!("{us:.2}")
    } else if us < 1000.0 {
        format!("{us:.1}")
    } else {
        format!("{us:.0}")
    }
}

/// The table printed without `--json`.
pub fn table(results: &[Measurement], pin: &PinocchioPy, cpp: &PinocchioCpp) -> String {
    let pin_col = pin.as_ref().ok();
    let cpp_col = cpp.as_ref().ok();
    let mut header = vec![
        "name".to_string(),
        "median (µs)".to_string(),
        "anchor (µs)".to_string(),
        "ratio".to_string(),
    ];
    if cpp_col.is_some() {
        header.push("pinocchio C++ (µs)".to_string());
        header.push("mrqp / C++".to_string());
    }
    if pin_col.is_some() {
        header.push("pinocchio-py (same run)".to_string());
    }
    header.push("anchor source".to_string());
    let mut rows = vec![header];
    for r in results {
        let us = r.median_ns / 1e3;
        let anchor = anchors::lookup(&r.name);
        let mut row = vec![
            r.name.clone(),
            format_us(us),
            anchor.map_or("-".to_string(), |a| format_us(a.us)),
            anchor.map_or("-".to_string(), |a| format!("{:.2}", us / a.us)),
        ];
        if let Some(c) = cpp_col {
            let v = c.results_us.iter().find(|(n, _)| *n == r.name).map(|(_, x)| *x);
            row.push(v.map_or("-".to_string(), format_us));
            row.push(v.map_or("-".to_string(), |c| format!("{:.2}", us / c)));
        }
        if let Some((_, py)) = pin_col {
            let v = py.iter().find(|(n, _)| *n == r.name).map(|(_, x)| *x);
            row.push(v.map_or("-".to_string(), format_us));
        }
        row.push(anchor.map_or(String::new(), |a| a.source.to_string()));
        rows.push(row);
    }
    let ncols = rows[0].len();
    let widths: Vec<usize> = (0..ncols)
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut out = String::new();
    for (i, row) in rows.iter().enumerate() {
        let mut line = String::new();
        for (c, cell) in row.iter().enumerate() {
            let pad = widths[c] - cell.chars().count();
            if c > 0 {
                line.push_str(" | ");
            }
            // Numbers right-aligned, text left-aligned.
            if c == 0 || c == ncols - 1 {
                line.push_str(cell);
                line.extend(std::iter::repeat_n(' ', pad));
            } else {
                line.extend(std::iter::repeat_n(' ', pad));
                line.push_str(cell);
            }
        }
        let _ = writeln!(out, "{}", line.trim_end());
        if i == 0 {
            let total: usize = widths.iter().sum::<usize>() + 3 * (ncols - 1);
            let _ = writeln!(out, "{}", "-".repeat(total));
        }
    }
    let _ = writeln!(
        out,
        "\nratio = median / anchor. Anchors: xtask/src/anchors.rs (medians measured on a 2-core machine of the \
         project's kind; the machines drift by up to 1.6x, so compare ratios within one run)."
    );
    match cpp {
        Ok(c) => {
            let checks: Vec<String> = c.rnea_check.iter().map(|(m, e)| format!("{m} {e:.1e}")).collect();
            let _ = writeln!(
                out,
                "pinocchio C++: Pinocchio {} timed in this run on the same models and states \
                 ({PINOCCHIO_CPP_SOURCE}, g++ {}); mrqp / C++ = median / that time. Its RNEA equals mrqp's on \
                 the timed states (largest relative difference: {}).",
                c.version,
                PINOCCHIO_CPP_FLAGS[1..3].join(" "),
                checks.join(", ")
            );
        }
        Err(why) => {
            let _ = writeln!(out, "pinocchio C++ column skipped: {why}.");
        }
    }
    match pin {
        Ok((version, _)) => {
            let _ = writeln!(
                out,
                "pinocchio-py: Pinocchio {version} through its Python binding, timed in this run on JVRC-1 \
                 ({PINOCCHIO_SCRIPT}); the binding adds ~0.1-1 µs per call over the C++ anchors."
            );
        }
        Err(why) => {
            let _ = writeln!(
                out,
                "pinocchio-py column skipped: {why} (the benches themselves need no Python)."
            );
        }
    }
    out
}

/// `cargo xtask bench`.
pub fn run(
    root: &Path,
    json_out: Option<&Path>,
    quick: bool,
    filter: Option<&str>,
    listing: models::Listing,
) -> Result<()> {
    let cache = models::run(root, None, listing)?;
    let (targets, target_dir) = discover(root)?;
    if targets.is_empty() {
        bail!("no bench targets in the workspace (cargo metadata lists none)");
    }
    let criterion_dir = target_dir.join("criterion");
    let names: Vec<String> = targets
        .iter()
        .map(|t| format!("{}/{}", t.package, t.name))
        .collect();
    eprintln!(
        "bench: {} targets ({}), results in {}{}",
        targets.len(),
        names.join(", "),
        criterion_dir.display(),
        if quick { ", MRQP_BENCH_QUICK=1" } else { "" }
    );
    let start = start_marker(&criterion_dir)?;
    // The dynamics bench writes the states it times here, for the C++ timing program.
    let state_dir = target_dir.join("pinocchio-cpp").join("states");
    let _ = fs::remove_dir_all(&state_dir);
    let began = std::time::Instant::now();
    let cargo = cargo();
    let mut failed = Vec::new();
    for t in &targets {
        let mut cmd = Command::new(&cargo);
        cmd.args(["bench", "-p", &t.package, "--bench", &t.name])
            .current_dir(root)
            .env("MRQP_MODEL_CACHE", &cache)
            .env("MRQP_BENCH_STATE_DIR", &state_dir)
            // criterion's report goes to stderr, so that stdout holds only the table.
            .stdout(Stdio::from(std::io::stderr()));
        if quick {
            cmd.env("MRQP_BENCH_QUICK", "1");
        } else {
            cmd.env_remove("MRQP_BENCH_QUICK");
        }
        if let Some(f) = filter {
            cmd.args(["--", &regex_escape(f)]);
        }
        eprintln!("bench: cargo bench -p {} --bench {}", t.package, t.name);
        let status = cmd
            .status()
            .with_context(|| format!("running `{cargo} bench -p {} --bench {}`", t.package, t.name))?;
        if !status.success() {
            failed.push(format!("{}/{} ({status})", t.package, t.name));
        }
    }
    let mut results = collect_results(&criterion_dir, start)?;
    if let Some(f) = filter {
        results.retain(|r| r.name.contains(f));
    }
    // The script times these algorithms on JVRC-1 only: skip it when none of them ran.
    let pin = if results
        .iter()
        .any(|r| PINOCCHIO_TIMED.iter().any(|a| r.name == format!("{a}/jvrc1")))
    {
        pinocchio_py(root, &cache, quick)
    } else {
        Err("no JVRC-1 dynamics benchmark in this run".to_string())
    };
    if let Err(why) = &pin {
        eprintln!("bench: pinocchio-py skipped: {why}");
    }
    let dynamics_ran = results.iter().any(|r| {
        PINOCCHIO_CPP_TIMED
            .iter()
            .any(|a| r.name.strip_prefix(a).is_some_and(|m| m.starts_with('/')))
    });
    let cpp = if dynamics_ran {
        pinocchio_cpp(root, &target_dir, &state_dir, quick)?
    } else {
        Err("no dynamics benchmark in this run".to_string())
    };
    if let Err(why) = &cpp {
        eprintln!("bench: pinocchio C++ skipped: {why}");
    }
    eprintln!(
        "bench: {} benchmarks in {:.0} s",
        results.len(),
        began.elapsed().as_secs_f64()
    );
    match json_out {
        Some(path) => {
            let unix = start
                .duration_since(SystemTime::UNIX_EPOCH)
                .map(|d| d.as_secs())
                .unwrap_or(0);
            let nproc = std::thread::available_parallelism().map(|n| n.get()).ok();
            let doc = json!({
                "benchmarks": results.iter().map(|r| json!({"name": r.name, "median_ns": r.median_ns})).collect::<Vec<_>>(),
                "machine": {
                    "nproc": nproc,
                    "cpu_model": cpu_model(),
                    "os": std::env::consts::OS,
                    "arch": std::env::consts::ARCH,
                },
                "date": iso8601_utc(unix),
                "quick": quick,
                "filter": filter,
                "pinocchio_py": match &pin {
                    Ok((version, r)) => json!({
                        "version": version,
                        "model": "jvrc1",
                        "benchmarks": r.iter().map(|(n, us)| json!({"name": n, "median_ns": us * 1e3})).collect::<Vec<_>>(),
                    }),
                    Err(_) => Value::Null,
                },
                "pinocchio_cpp": match &cpp {
                    Ok(c) => json!({
                        "version": c.version,
                        "source": PINOCCHIO_CPP_SOURCE,
                        "flags": PINOCCHIO_CPP_FLAGS,
                        "rnea_check": c.rnea_check.iter().map(|(m, e)| json!({"model": m, "max_rel_error": e})).collect::<Vec<_>>(),
                        "benchmarks": c.results_us.iter().map(|(n, us)| json!({"name": n, "median_ns": us * 1e3})).collect::<Vec<_>>(),
                    }),
                    Err(why) => json!({"skipped": why}),
                },
            });
            let mut text = serde_json::to_string_pretty(&doc).context("serialising the results")?;
            text.push('\n');
            crate::write_atomic(path, text.as_bytes())?;
            println!("bench: {} benchmarks -> {}", results.len(), path.display());
        }
        None => print!("{}", table(&results, &pin, &cpp)),
    }
    // The QP solvers against their peers on the scenarios' dumped QPs (`cargo xtask bench qp`), as committed.
    crate::bench_qp::show_committed(root, json_out)?;
    if !failed.is_empty() {
        bail!("bench targets failed: {}", failed.join(", "));
    }
    if results.is_empty() {
        bail!(
            "no criterion results written under {} by this run{}",
            criterion_dir.display(),
            filter.map(|f| format!(" matching `{f}`")).unwrap_or_default()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn metadata_gives_the_bench_targets_of_members_only() {
        let meta = json!({
            "target_directory": "/t",
            "workspace_members": ["a 0.0.0", "b 0.0.0"],
            "packages": [
                {"id": "b 0.0.0", "name": "b", "targets": [
                    {"name": "b", "kind": ["lib"]},
                    {"name": "solvers", "kind": ["bench"]}]},
                {"id": "a 0.0.0", "name": "a", "targets": [
                    {"name": "algorithms", "kind": ["bench"]},
                    {"name": "t", "kind": ["test"]}]},
                {"id": "c 0.0.0", "name": "c", "targets": [{"name": "x", "kind": ["bench"]}]}
            ]
        });
        let (targets, dir) = parse_metadata(&meta).unwrap();
        assert_eq!(dir, PathBuf::from("/t"));
        let got: Vec<(&str, &str)> = targets
            .iter()
            .map(|t| (t.package.as_str(), t.name.as_str()))
            .collect();
        assert_eq!(got, [("a", "algorithms"), ("b", "solvers")]);
        assert!(parse_metadata(&json!({"packages": []})).is_err());
    }

    #[test]
    fn the_timing_script_times_what_the_table_expects() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let script = fs::read_to_string(root.join(PINOCCHIO_SCRIPT)).unwrap();
        for a in PINOCCHIO_TIMED {
            assert!(script.contains(&format!("\"{a}\": lambda")), "{a}");
            assert!(anchors::lookup(&format!("{a}/jvrc1")).is_some(), "{a}");
        }
        assert_eq!(script.matches("\": lambda").count(), PINOCCHIO_TIMED.len());
    }

    #[test]
    fn regex_escape_keeps_names_literal() {
        assert_eq!(regex_escape("rnea/jvrc1"), "rnea/jvrc1");
        assert_eq!(regex_escape("qp/active_set/cold/62"), "qp/active_set/cold/62");
        assert_eq!(regex_escape("a.b(c)*"), r"a\.b\(c\)\*");
    }

    #[test]
    fn dates_are_utc_iso8601() {
        assert_eq!(iso8601_utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601_utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(iso8601_utc(1_735_689_599), "2024-12-31T23:59:59Z");
    }

    fn write_result(dir: &Path, id: &str, median: f64) {
        let new = dir.join(id.replace('/', "_")).join("new");
        fs::create_dir_all(&new).unwrap();
        fs::write(
            new.join("benchmark.json"),
            json!({"group_id": id, "full_id": id, "title": id}).to_string(),
        )
        .unwrap();
        fs::write(
            new.join("estimates.json"),
            json!({"mean": {"point_estimate": median * 2.0}, "median": {"point_estimate": median}})
                .to_string(),
        )
        .unwrap();
    }

    #[test]
    fn only_results_written_since_the_start_are_collected() {
        let dir = std::env::temp_dir().join(format!("mrqp-xtask-crit-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        write_result(&dir, "old/jvrc1", 1.0);
        // The old result's folder also holds criterion's `base` copy, which is never read.
        fs::create_dir_all(dir.join("old_jvrc1").join("base")).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        let start = start_marker(&dir).unwrap();
        write_result(&dir, "rnea/jvrc1", 8000.0);
        write_result(&dir.join("group"), "crba/jvrc1", 5000.0);
        let got = collect_results(&dir, start).unwrap();
        assert_eq!(
            got,
            [
                Measurement {
                    name: "crba/jvrc1".into(),
                    median_ns: 5000.0
                },
                Measurement {
                    name: "rnea/jvrc1".into(),
                    median_ns: 8000.0
                }
            ]
        );
        assert!(collect_results(&dir.join("none"), start).unwrap().is_empty());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_table_shows_anchors_ratios_and_the_pinocchio_column() {
        let results = [
            Measurement {
                name: "aba/jvrc1".into(),
                median_ns: 29_800.0,
            },
            Measurement {
                name: "integrate/jvrc1".into(),
                median_ns: 500.0,
            },
        ];
        let pin = Ok(("4.1.0".to_string(), vec![("aba/jvrc1".to_string(), 16.0)]));
        let no_cpp: PinocchioCpp = Err("no headers".to_string());
        let t = table(&results, &pin, &no_cpp);
        let aba = t.lines().find(|l| l.starts_with("aba/jvrc1")).unwrap();
        let cells: Vec<&str> = aba.split('|').map(str::trim).collect();
        assert_eq!(&cells[..5], ["aba/jvrc1", "29.8", "14.9", "2.00", "16.0"]);
        let integrate = t.lines().find(|l| l.starts_with("integrate/jvrc1")).unwrap();
        let cells: Vec<&str> = integrate.split('|').map(str::trim).collect();
        assert_eq!(&cells[..5], ["integrate/jvrc1", "0.50", "-", "-", "-"]);
        assert!(t.contains("pinocchio-py (same run)") && t.contains("~0.1-1 µs per call"));

        let t = table(
            &results,
            &Err("`python3 -c \"import pinocchio\"` fails".to_string()),
            &no_cpp,
        );
        assert!(!t.contains("pinocchio-py (same run)"));
        assert!(t.contains("pinocchio-py column skipped"));
        assert!(!t.contains("pinocchio C++ (µs)") && t.contains("pinocchio C++ column skipped: no headers"));
    }

    const CPP_OUTPUT: &str = r#"{"pinocchio": "4.1.0", "model": "jvrc1", "nq": 51, "nv": 50, "repeat": 11, "number": 200,
 "rnea_check": {"max_rel_error": 2.100e-15, "tolerance": 1e-09},
 "results_us": {"rnea/jvrc1": 8.0000, "aba/jvrc1": 14.9000}}"#;

    #[test]
    fn the_cpp_output_is_parsed_and_checked() {
        let (model, version, err, results) = parse_cpp_output(CPP_OUTPUT).unwrap();
        assert_eq!(
            (model.as_str(), version.as_str(), err),
            ("jvrc1", "4.1.0", 2.1e-15)
        );
        assert_eq!(
            results,
            [("aba/jvrc1".to_string(), 14.9), ("rnea/jvrc1".to_string(), 8.0)]
        );
        // Negative controls: a truncated output, a time of another model, a zero or missing time, no check.
        assert!(parse_cpp_output(&CPP_OUTPUT[..60]).is_err());
        let other = CPP_OUTPUT.replace("\"aba/jvrc1\"", "\"aba/human22sph\"");
        assert!(format!("{:#}", parse_cpp_output(&other).unwrap_err()).contains("aba/human22sph"));
        assert!(parse_cpp_output(&CPP_OUTPUT.replace("14.9000", "0")).is_err());
        assert!(parse_cpp_output(&CPP_OUTPUT.replace("14.9000", "null")).is_err());
        assert!(parse_cpp_output(&CPP_OUTPUT.replace("rnea_check", "check")).is_err());
    }

    #[test]
    fn the_table_shows_the_cpp_column_and_the_ratio() {
        let results = [
            Measurement {
                name: "aba/jvrc1".into(),
                median_ns: 11_920.0,
            },
            Measurement {
                name: "aba/human22sph".into(),
                median_ns: 9_000.0,
            },
            Measurement {
                name: "integrate/jvrc1".into(),
                median_ns: 500.0,
            },
        ];
        let cpp: PinocchioCpp = Ok(CppRun {
            version: "4.1.0".into(),
            results_us: vec![("aba/jvrc1".into(), 14.9), ("aba/human22sph".into(), 7.5)],
            rnea_check: vec![("jvrc1".into(), 2.1e-15), ("human22sph".into(), 4e-16)],
        });
        let t = table(&results, &Err("none".into()), &cpp);
        let cells = |name: &str| -> Vec<String> {
            let line = t.lines().find(|l| l.starts_with(&format!("{name} "))).unwrap();
            line.split('|').map(|c| c.trim().to_string()).collect()
        };
        assert!(t.contains("pinocchio C++ (µs)") && t.contains("mrqp / C++"));
        assert_eq!(
            cells("aba/jvrc1")[..6],
            ["aba/jvrc1", "11.9", "14.9", "0.80", "14.9", "0.80"]
        );
        assert_eq!(cells("aba/human22sph")[4..6], ["7.50", "1.20"]);
        assert_eq!(cells("integrate/jvrc1")[4..6], ["-", "-"]);
        assert!(t.contains("jvrc1 2.1e-15, human22sph 4.0e-16"));
    }
}
