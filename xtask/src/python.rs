//! `cargo xtask python`: the Python package `mrqp` (crates/mrqp-py) built and tested. Creates a venv under
//! `target/python-venv` (once), installs the pinned build and test tools, builds the abi3 wheel with
//! `maturin build --release` into `target/wheels`, installs it and runs pytest on `crates/mrqp-py/tests_py`.
//! The models are fetched first (the tests compare against Pinocchio on JVRC-1 of the model cache). The full
//! run (no pytest arguments) then installs the package with `pip install crates/mrqp-py` into a fresh venv
//! and runs a smoke test in it; `--bench` runs the overhead benchmark instead of the tests.

use std::path::Path;
use std::process::Command;

use anyhow::{Context, Result, bail};

/// The pinned Python tools: maturin builds, Pinocchio (`pin`, the oracle of `tools/golden`) and pandas
/// are what the tests import.
pub const REQUIREMENTS: &[&str] = &[
    "maturin==1.9.4",
    "numpy==2.4.6",
    "pytest==9.2.0",
    "pin==4.1.0",
    "pandas==3.1.2",
];

fn run(cmd: &mut Command, what: &str) -> Result<()> {
    let status = cmd
        .status()
        .with_context(|| format!("{what}: cannot start {cmd:?}"))?;
    if !status.success() {
        bail!("{what} failed ({status}): {cmd:?}");
    }
    Ok(())
}

/// Builds the wheel, installs it into the venv and runs pytest (extra arguments passed to pytest);
/// `--bench` (alone, or with `--quick`) runs the overhead benchmark instead ([`bench`]).
pub fn run_all(root: &Path, pytest_args: &[String]) -> Result<()> {
    if pytest_args.first().is_some_and(|a| a == "--bench") {
        let quick = match &pytest_args[1..] {
            [] => false,
            [q] if q == "--quick" => true,
            other => bail!("cargo xtask python --bench takes only --quick, got {other:?}"),
        };
        return bench(root, quick);
    }
    let py = build_and_install(root)?;
    run(
        Command::new(&py)
            .args(["-m", "pytest", "-q"])
            .args(pytest_args)
            .current_dir(root.join("crates/mrqp-py")),
        "pytest",
    )?;
    if pytest_args.is_empty() {
        pip_install_check(root)?;
    }
    Ok(())
}

/// `pip install crates/mrqp-py` into a fresh venv (`target/python-pip-check`, made anew each time; maturin
/// is the build backend of `pyproject.toml`), then `crates/mrqp-py/tools/pip_smoke.py` in it: the package
/// installed from the repository imports, finds the models, the takes and the scenarios, and ships its
/// stubs. Run after the full pytest run (no pytest arguments).
fn pip_install_check(root: &Path) -> Result<()> {
    let venv = root.join("target").join("python-pip-check");
    if venv.exists() {
        std::fs::remove_dir_all(&venv).with_context(|| format!("removing {}", venv.display()))?;
    }
    run(
        Command::new(crate::models::python())
            .args(["-m", "venv"])
            .arg(&venv),
        "creating the pip-install venv",
    )?;
    let py = venv.join("bin").join("python");
    eprintln!("python: pip install crates/mrqp-py into {}", venv.display());
    run(
        Command::new(&py)
            .args(["-m", "pip", "install", "--quiet"])
            .arg(root.join("crates/mrqp-py")),
        "pip install crates/mrqp-py",
    )?;
    run(
        Command::new(&py)
            .arg(root.join("crates/mrqp-py/tools/pip_smoke.py"))
            .current_dir(&venv),
        "the installed package's smoke test",
    )
}

/// `cargo xtask python --bench [--quick]`: the per-call overhead of the binding over Rust (RNEA on JVRC-1,
/// `Controller.step` on the three entities) beside Pinocchio's binding overhead: Pinocchio's C++ RNEA on the
/// same model and state is timed by `tools/bench/pinocchio_cpp` (built as `cargo xtask bench` builds it),
/// then `crates/mrqp-py/tools/bench_overhead.py` prints the table. Without the C++ program (no compiler or
/// headers) the script says so and estimates Pinocchio's overhead on a one-joint model.
pub fn bench(root: &Path, quick: bool) -> Result<()> {
    let py = build_and_install(root)?;
    let script = root.join("crates/mrqp-py/tools/bench_overhead.py");
    let dir = root.join("target").join("python-bench");
    run(
        Command::new(&py).arg(&script).arg("--write-state").arg(&dir),
        "writing the JVRC-1 state",
    )?;
    let mut cmd = Command::new(&py);
    cmd.arg(&script);
    if quick {
        cmd.arg("--quick");
    }
    match crate::bench::pinocchio_cpp(root, &root.join("target"), &dir, quick)? {
        Ok(cpp) => {
            let rnea = cpp
                .results_us
                .iter()
                .find(|(id, _)| id == "rnea/jvrc1")
                .map(|(_, us)| *us)
                .context("the C++ program gave no rnea/jvrc1 time")?;
            let json = dir.join("cpp.json");
            std::fs::write(
                &json,
                format!("{{\"results_us\": {{\"rnea/jvrc1\": {rnea:?}}}}}\n"),
            )
            .with_context(|| format!("writing {}", json.display()))?;
            cmd.arg("--cpp-json").arg(&json);
            // The same program (built above; this only finds it) in its serving mode, timed within each
            // paired round.
            if let Ok(exe) = crate::bench::build_pinocchio_cpp(root, &root.join("target")) {
                cmd.arg("--cpp-serve").arg(exe).arg(dir.join("jvrc1.state"));
            }
        }
        Err(why) => eprintln!("python --bench: no Pinocchio C++ figure ({why})"),
    }
    run(&mut cmd, "the overhead benchmark")
}

/// Creates the venv (once), installs the pinned tools, builds the wheel and installs it; returns the venv's
/// Python.
fn build_and_install(root: &Path) -> Result<std::path::PathBuf> {
    crate::models::run(root, None, crate::models::Listing::Quiet)?;
    let venv = root.join("target").join("python-venv");
    let py = venv.join("bin").join("python");
    if !py.is_file() {
        run(
            Command::new(crate::models::python())
                .args(["-m", "venv"])
                .arg(&venv),
            "creating the venv",
        )?;
    }
    run(
        Command::new(&py)
            .args(["-m", "pip", "install", "--quiet"])
            .args(REQUIREMENTS),
        "installing maturin, numpy, pytest, pin and pandas",
    )?;
    let wheels = root.join("target").join("wheels");
    run(
        Command::new(venv.join("bin").join("maturin"))
            .args(["build", "--release", "--manifest-path"])
            .arg(root.join("crates/mrqp-py/Cargo.toml"))
            .arg("--out")
            .arg(&wheels)
            .arg("--interpreter")
            .arg(&py),
        "maturin build",
    )?;
    let wheel = std::fs::read_dir(&wheels)
        .with_context(|| format!("reading {}", wheels.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("mrqp-") && n.ends_with(".whl"))
        })
        .max_by_key(|p| p.metadata().and_then(|m| m.modified()).ok())
        .with_context(|| format!("no mrqp wheel in {}", wheels.display()))?;
    run(
        Command::new(&py)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--force-reinstall",
                "--no-deps",
            ])
            .arg(&wheel),
        "installing the wheel",
    )?;
    Ok(py)
}
