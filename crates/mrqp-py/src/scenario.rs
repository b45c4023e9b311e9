//! `run_scenario`: a scenario file (`mrqp_scenario::spec::ScenarioSpec`, `scenarios/*.toml`) run as the
//! `mrqp scenario` command runs it, with the kinematic integrator (MuJoCo's shared library is not on a
//! Python user's path, so `simulator.engine = "mujoco"` is refused). The run writes `summary.json`, the CSV
//! logs, the plots and `replay.html` into the output folder; the Python wrapper reads them back.

use std::path::{Path, PathBuf};

use mrqp_scenario::run::{ComTarget, Method, RunOptions};
use mrqp_scenario::spec::ScenarioSpec;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::dynamics::cached_urdf;
use crate::errors::{io_err, rust_err};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_scenario_files, m)?)?;
    m.add_function(wrap_pyfunction!(repository_root, m)?)?;
    Ok(())
}

/// The repository the package was built from (`$MRQP_ROOT` if set): the shipped scenario files
/// (`scenarios/`) and takes (`fixtures/mocap/`) are found there.
pub(crate) fn root() -> PathBuf {
    if let Some(p) = std::env::var_os("MRQP_ROOT").filter(|p| !p.is_empty()) {
        return PathBuf::from(p);
    }
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().and_then(Path::parent).unwrap_or(here).to_path_buf()
}

/// The repository root the shipped scenarios and takes are read from (`$MRQP_ROOT`, else the repository
/// the package was built from).
#[pyfunction]
fn repository_root() -> PathBuf {
    root()
}

/// The options of the `mrqp scenario` command for this file (its defaults where the file is silent).
pub(crate) fn options(spec: &ScenarioSpec) -> PyResult<RunOptions> {
    let bad = |key: &str, v: &str| PyValueError::new_err(format!("{key} = \"{v}\" is not accepted here"));
    if spec.simulator.engine.as_deref() == Some("mujoco") {
        return Err(PyValueError::new_err(
            "simulator.engine = \"mujoco\": scenarios from Python run with the kinematic integrator (MuJoCo's \
             library is not on the Python path); use `cargo xtask scenario FILE` for physics, or pass \
             simulator={\"engine\": \"kinematic\"}",
        ));
    }
    let method = match spec.method.as_deref() {
        None | Some("single") => Method::Single,
        Some("cascaded") => Method::Cascaded,
        Some(m) => return Err(bad("method", m)),
    };
    let sex = crate::human::sex(spec.human.sex.as_deref().unwrap_or("male"))?;
    let com_target = match spec.com_target.as_deref() {
        None | Some("moment-rule") => ComTarget::MomentRule,
        Some("fixed") => ComTarget::Fixed,
        Some(c) => return Err(bad("com_target", c)),
    };
    let root = root();
    let robot_urdf = match (&spec.robot.urdf, &spec.robot.model) {
        (Some(u), _) => spec.base_dir.join(u),
        (None, m) => cached_urdf(m.as_deref().unwrap_or("jvrc1"))?,
    };
    let robot = spec
        .robot_profile(&robot_urdf)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let mocap = match &spec.mocap {
        Some(p) => spec.base_dir.join(p),
        None => root
            .join("fixtures")
            .join("mocap")
            .join(format!("{}.mvnx", spec.scenario)),
    };
    // As the command line: the shipped takes are of a 1.75 m subject.
    let height_m = spec
        .human
        .height_m
        .or_else(|| mocap.starts_with(root.join("fixtures")).then_some(1.75));
    Ok(RunOptions {
        method,
        rate_hz: spec.rate_hz.unwrap_or(200.0),
        height_m,
        mass_kg: spec.human.mass_kg.unwrap_or(70.0),
        sex,
        max_motion_s: spec.duration_s,
        tuning: spec.tuning(),
        lean_scale: spec.lean_scale.unwrap_or(1.0),
        com_target,
        robot,
        ..RunOptions::new(spec.scenario.clone(), robot_urdf, mocap)
    })
}

/// Runs the scenario file `path` with the `--set`-style assignments `sets` (`"duration_s=1"`,
/// `"human.mass_kg=80"`) into `out_dir`. Returns whether every run completed and the first stop reason.
/// The GIL is released during the run.
#[pyfunction]
#[pyo3(name = "_run_scenario_files")]
fn run_scenario_files(
    py: Python<'_>,
    path: PathBuf,
    sets: Vec<String>,
    out_dir: PathBuf,
) -> PyResult<(bool, Option<String>, String, String, f64)> {
    if !path.is_file() {
        return Err(io_err(
            std::io::ErrorKind::NotFound,
            format!(
                "scenario file {} does not exist; give a file or a name of {}",
                path.display(),
                root().join("scenarios").display()
            ),
        ));
    }
    let spec = ScenarioSpec::load(&path, &sets).map_err(rust_err)?;
    let opts = options(&spec)?;
    let outcome = py
        .detach(|| mrqp_scenario::run::run_scenario(&opts, &out_dir).map_err(Box::new))
        .map_err(|e| rust_err(*e))?;
    let stopped = outcome
        .runs
        .iter()
        .find_map(|r| r.stopped.as_ref().map(ToString::to_string));
    Ok((
        stopped.is_none(),
        stopped,
        opts.scenario,
        opts.method.name().to_string(),
        opts.rate_hz,
    ))
}
