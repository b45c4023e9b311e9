//! `cargo xtask python`: the Python package `mrqp` (crates/mrqp-py) built and tested. Creates a venv under
//! `target/python-venv` (once), installs the pinned build and test tools, builds the abi3 wheel with
//! `maturin build --release` into `target/wheels`, installs it and runs pytest on `crates/mrqp-py/tests_py`.
//! The models are fetched first (the tests compare against Pinocchio on JVRC-1 of the model cache).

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

/// Builds the wheel, installs it into the venv and runs pytest (extra arguments passed to pytest).
pub fn run_all(root: &Path, pytest_args: &[String]) -> Result<()> {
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
    run(
        Command::new(&py)
            .args(["-m", "pytest", "-q"])
            .args(pytest_args)
            .current_dir(root.join("crates/mrqp-py")),
        "pytest",
    )
}
