//! `mrqp`: the paper's scenarios in closed loop (kinematic or under MuJoCo) and the lean sweep.
//!
//! Usually started by `cargo xtask scenario ...` / `cargo xtask sweep ...`, which fetch JVRC-1 and MuJoCo
//! first and pass `--robot-urdf`. Exit codes: 0 done, 1 the run failed or stopped early (outputs are still
//! written), 2 a usage error.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use mrqp_scenario::run::{ComTarget, ControlMode, HumanDrive, Method, RunOptions, Tuning, run_scenario};

#[derive(Parser)]
#[command(
    name = "mrqp",
    about = "Multi-robot QP whole-body control: the paper's scenarios",
    version
)]
struct Cli {
    #[command(subcommand)]
    command: Cmd,
}

#[derive(Clone, Copy, ValueEnum)]
enum Scenario {
    /// The symmetric pole placement (paper, section IV-A).
    PolePlacement,
    /// The balance assistance (paper, section IV-B).
    BalanceAssist,
}

impl Scenario {
    fn name(self) -> &'static str {
        match self {
            Scenario::PolePlacement => "pole-placement",
            Scenario::BalanceAssist => "balance-assist",
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum MethodArg {
    /// One MRQP with the human's tracking tasks weighted far above the robot's.
    Single,
    /// A kinematic QP reconstructs the human, then the MRQP.
    Cascaded,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum SimArg {
    /// Integrate the QP's own accelerations.
    Kinematic,
    /// MuJoCo 3.17.0 physics.
    Mujoco,
}

#[derive(Clone, Copy, ValueEnum)]
enum ControlArg {
    /// Joint PD toward the integrated accelerations (the paper's).
    Position,
    /// The QP's torques plus a weaker PD.
    Torque,
}

#[derive(Clone, Copy, ValueEnum)]
enum HumanArg {
    /// Driven by the reconstructed human torques.
    Torque,
    /// The recording imposed.
    Kinematic,
}

#[derive(Clone, Copy, ValueEnum)]
enum ComTargetArg {
    /// Moved with the hands' moment.
    MomentRule,
    /// Held at the standing CoM (ablation).
    Fixed,
}

#[derive(clap::Args, Clone)]
struct RunArgs {
    /// Which scenario.
    #[arg(value_enum)]
    scenario: Scenario,
    /// Human reconstruction method.
    #[arg(long, value_enum, default_value = "single")]
    method: MethodArg,
    /// Control rate (Hz), 10 to 10000.
    #[arg(long, default_value_t = 200.0)]
    rate: f64,
    /// The MVNX take (default: the scenario's shipped take).
    #[arg(long)]
    mocap: Option<PathBuf>,
    /// Output folder (default: target/scenarios/<scenario>-<method>-<rate>hz[-mujoco-<control>]).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Human stature (m; default: the subject's own, 1.75 m for the shipped takes).
    #[arg(long)]
    height: Option<f64>,
    /// Human mass (kg).
    #[arg(long, default_value_t = 70.0)]
    mass: f64,
    /// Human sex (mass distribution): male or female.
    #[arg(long, default_value = "male")]
    sex: String,
    /// Stop after this much of the take (s).
    #[arg(long)]
    duration: Option<f64>,
    /// JVRC-1's URDF (passed by `cargo xtask`, from the model cache).
    #[arg(long)]
    robot_urdf: PathBuf,
    /// The simulator closing the loop.
    #[arg(long, value_enum, default_value = "kinematic")]
    sim: SimArg,
    /// Robot control mode under physics.
    #[arg(long, value_enum, default_value = "position")]
    control: ControlArg,
    /// How the human is simulated under physics.
    #[arg(long, value_enum, default_value = "torque")]
    human: HumanArg,
    /// Physics step (s); the control period must be a whole multiple.
    #[arg(long, default_value_t = 0.001)]
    physics_step: f64,
    /// Scale of the take's motion about its first frame (the human's lean); 1: as recorded.
    #[arg(long, default_value_t = 1.0)]
    lean_scale: f64,
    /// How the robot's CoM target is set.
    #[arg(long, value_enum, default_value = "moment-rule")]
    com_target: ComTargetArg,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run one scenario: log.csv, plots and summary.json in the output folder.
    Scenario(RunArgs),
    /// Sweep the human's lean (under physics): the largest lean each controller survives.
    Sweep {
        #[command(flatten)]
        run: RunArgs,
        /// Lean scales to try, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "1,1.5,2,2.5,3")]
        scales: Vec<f64>,
    },
}

fn workspace_root() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    here.parent()
        .and_then(|p| p.parent())
        .map_or(here.clone(), |p| p.to_path_buf())
}

fn options(a: &RunArgs) -> Result<(RunOptions, PathBuf)> {
    let name = a.scenario.name();
    let root = workspace_root();
    let method = match a.method {
        MethodArg::Single => Method::Single,
        MethodArg::Cascaded => Method::Cascaded,
    };
    if !(a.rate.is_finite() && (10.0..=10_000.0).contains(&a.rate)) {
        bail!(
            "--rate {} is outside [10, 10000] Hz; try --rate 200 or --rate 1000",
            a.rate
        );
    }
    if let Some(d) = a.duration
        && !(d.is_finite() && d > 0.0)
    {
        bail!("--duration {d} must be a positive number of seconds");
    }
    if !(a.mass.is_finite() && a.mass > 0.0) {
        bail!("--mass {} must be a positive number of kilograms", a.mass);
    }
    let sex = mrqp_human::Sex::parse(&a.sex)
        .ok_or_else(|| anyhow::anyhow!("--sex takes male or female, not `{}`", a.sex))?;
    let mocap = a
        .mocap
        .clone()
        .unwrap_or_else(|| root.join("fixtures").join("mocap").join(format!("{name}.mvnx")));
    let mut height = a.height;
    if height.is_none() && mocap.starts_with(root.join("fixtures")) {
        height = Some(1.75);
    }
    let control = match a.control {
        ControlArg::Position => ControlMode::Position,
        ControlArg::Torque => ControlMode::Torque,
    };
    let human = match a.human {
        HumanArg::Torque => HumanDrive::Torque,
        HumanArg::Kinematic => HumanDrive::Kinematic,
    };
    if a.sim == SimArg::Mujoco {
        let n = (1.0 / a.rate) / a.physics_step;
        if !(a.physics_step > 0.0 && a.physics_step <= 0.002) || (n - n.round()).abs() > 1e-6 {
            bail!(
                "--physics-step {} s must be at most 0.002 s and divide the control period 1/{} s",
                a.physics_step,
                a.rate
            );
        }
    }
    let physics = (a.sim == SimArg::Mujoco).then(|| mrqp_cli::mujoco_physics(control, human, a.physics_step));
    let mut dir = format!("{name}-{}-{}hz", method.name(), a.rate);
    if a.sim == SimArg::Mujoco {
        dir.push_str(&format!("-mujoco-{}", control.name()));
    }
    if a.lean_scale != 1.0 {
        dir.push_str(&format!("-lean{}", a.lean_scale));
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| root.join("target").join("scenarios").join(dir));
    Ok((
        RunOptions {
            scenario: name.to_string(),
            method,
            rate_hz: a.rate,
            robot_urdf: a.robot_urdf.clone(),
            mocap,
            height_m: height,
            mass_kg: a.mass,
            sex,
            max_motion_s: a.duration,
            progress: true,
            tuning: Tuning::default(),
            physics,
            lean_scale: a.lean_scale,
            com_target: match a.com_target {
                ComTargetArg::MomentRule => ComTarget::MomentRule,
                ComTargetArg::Fixed => ComTarget::Fixed,
            },
        },
        out,
    ))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Cmd::Scenario(a) => options(&a).and_then(|(opts, out)| {
            let outcome = run_scenario(&opts, &out)?;
            mrqp_cli::print_summary(&outcome.summary, &opts.scenario, opts.method, opts.rate_hz, &out);
            Ok(outcome.runs.iter().all(|r| r.stopped.is_none()))
        }),
        Cmd::Sweep { run, scales } => options(&run).and_then(|(mut opts, out)| {
            if opts.physics.is_none() {
                bail!("the sweep needs physics: add --sim mujoco");
            }
            if scales.is_empty() || scales.iter().any(|s| !(s.is_finite() && *s >= 0.0 && *s <= 10.0)) {
                bail!("--scales takes numbers in [0, 10], e.g. --scales 1,1.5,2");
            }
            opts.progress = false;
            let out = if run.out.is_none() {
                out.with_file_name(format!(
                    "sweep-{}-{}-{}",
                    opts.scenario,
                    opts.method.name(),
                    opts.physics.as_ref().map_or("kinematic", |p| p.control.name())
                ))
            } else {
                out
            };
            let rows = mrqp_cli::sweep(&opts, &scales, &out)?;
            if let Some(physics) = &opts.physics {
                print!("{}", mrqp_cli::sweep_table(&rows, &opts, physics));
            }
            println!("wrote {}/sweep.json and sweep.md", out.display());
            Ok(true)
        }),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
