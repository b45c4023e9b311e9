//! `cargo xtask <command>`: the project's automation (see `cargo xtask help`).

mod anchors;
mod bench;
mod cli;
mod dynamics;
mod golden;
mod human;
mod mocap;
mod models;
mod mujoco;
mod synth;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{Context, Result};

/// The workspace root (the parent of this crate's folder).
fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

/// `cargo xtask test`: fetch the models, then run the workspace tests; returns cargo's exit code.
fn test(root: &Path, cargo_args: &[String]) -> Result<ExitCode> {
    models::run(root, None)?;
    let mujoco_dir = mujoco::link_dir(root, &mujoco::library(root)?);
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    println!("test: cargo test --workspace {}", cargo_args.join(" "));
    let status = Command::new(&cargo)
        .args(["test", "--workspace"])
        .args(cargo_args)
        .envs(mujoco::env(&mujoco_dir))
        .current_dir(root)
        .status()
        .with_context(|| format!("running `{cargo} test`"))?;
    Ok(match status.code() {
        Some(0) => ExitCode::SUCCESS,
        Some(c) => ExitCode::from(u8::try_from(c).unwrap_or(1)),
        None => ExitCode::FAILURE,
    })
}

fn run(cmd: cli::Command) -> Result<ExitCode> {
    let root = workspace_root();
    match cmd {
        cli::Command::Help => print!("{}", cli::USAGE),
        cli::Command::Models { cache } => {
            models::run(&root, cache.as_deref())?;
        }
        cli::Command::Test { cargo_args } => return test(&root, &cargo_args),
        cli::Command::Golden { out, check, cases } => golden::run(&root, out, check, &cases)?,
        cli::Command::Bench { json, quick, filter } => {
            bench::run(&root, json.as_deref(), quick, filter.as_deref())?
        }
        cli::Command::Dynamics { urdf, states, out } => dynamics::run(&urdf, &states, &out)?,
        cli::Command::MocapInfo { file } => mocap::info(&file)?,
        cli::Command::MocapAngles { file, out } => {
            mocap::angles(&file, &out)?;
        }
        cli::Command::MocapRetarget {
            file,
            height,
            mass,
            sex,
            rate,
            out,
        } => {
            mocap::retarget(&file, height, mass, sex, rate, &out)?;
        }
        cli::Command::MocapSynth { name, out } => {
            synth::run(&root, &name, out.as_deref())?;
        }
        cli::Command::Scenario { name, args } => return scenario(&name, &args),
        cli::Command::Human {
            height,
            mass,
            sex,
            from_mvnx,
            out,
        } => {
            human::run(height, mass, sex, from_mvnx.as_deref(), &out)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `cargo xtask scenario NAME [--method single|cascaded] [--rate HZ] [--mocap FILE] [--out DIR]
/// [--height M] [--mass KG] [--sex male|female] [--duration S]`: the paper's experiments in closed loop.
fn scenario(name: &str, args: &[String]) -> Result<ExitCode> {
    use mrqp_scenario::run::{ComTarget, Method, RunOptions, Tuning, run_scenario};
    if !["pole-placement", "balance-assist"].contains(&name) {
        anyhow::bail!("unknown scenario `{name}` (expected `pole-placement` or `balance-assist`)");
    }
    let root = workspace_root();
    let mut method = Method::Single;
    let mut rate = 200.0;
    let mut mocap = root.join("fixtures").join("mocap").join(format!("{name}.mvnx"));
    let mut out = None;
    let mut height = None;
    let mut mass = 70.0;
    let mut sex = mrqp_human::Sex::Male;
    let mut duration = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |what: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| anyhow::anyhow!("scenario: {a} needs a value ({what})"))
        };
        match a.as_str() {
            "--method" => {
                method = match value("single or cascaded")?.as_str() {
                    "single" => Method::Single,
                    "cascaded" => Method::Cascaded,
                    m => anyhow::bail!("scenario: unknown method `{m}` (expected single or cascaded)"),
                }
            }
            "--rate" => {
                rate = value("Hz")?
                    .parse()
                    .context("scenario: --rate takes a number of Hz")?
            }
            "--mocap" => mocap = PathBuf::from(value("an MVNX file")?),
            "--out" => out = Some(PathBuf::from(value("a folder")?)),
            "--height" => height = Some(value("m")?.parse().context("scenario: --height takes metres")?),
            "--mass" => mass = value("kg")?.parse().context("scenario: --mass takes kilograms")?,
            "--sex" => {
                let v = value("male or female")?;
                sex = mrqp_human::Sex::parse(&v)
                    .ok_or_else(|| anyhow::anyhow!("scenario: --sex takes male or female, not `{v}`"))?
            }
            "--duration" => {
                duration = Some(
                    value("s")?
                        .parse()
                        .context("scenario: --duration takes seconds")?,
                )
            }
            other => anyhow::bail!("scenario: unknown option `{other}` (see `cargo xtask help`)"),
        }
    }
    let cache = models::run(&root, None)?;
    let robot_urdf = cache.join("jvrc1").join("jvrc1.urdf");
    if !robot_urdf.is_file() {
        anyhow::bail!(
            "JVRC-1 not found at {}; run `cargo xtask models`",
            robot_urdf.display()
        );
    }
    if height.is_none() && mocap.starts_with(root.join("fixtures")) {
        height = Some(1.75);
    }
    let out = out.unwrap_or_else(|| {
        root.join("target")
            .join("scenarios")
            .join(format!("{name}-{}-{}hz", method.name(), rate))
    });
    let opts = RunOptions {
        scenario: name.to_string(),
        method,
        rate_hz: rate,
        robot_urdf,
        mocap,
        height_m: height,
        mass_kg: mass,
        sex,
        max_motion_s: duration,
        progress: true,
        tuning: Tuning::default(),
        physics: None,
        lean_scale: 1.0,
        com_target: ComTarget::MomentRule,
    };
    let outcome = run_scenario(&opts, &out)?;
    let s = &outcome.summary;
    println!(
        "scenario {name} ({}, {rate} Hz): {} ticks, {} QP failures",
        method.name(),
        s.ticks,
        s.qp_failures
    );
    println!(
        "  step time median {:.0} us, p99 {:.0} us, max {:.0} us",
        s.step_time_us.median, s.step_time_us.p99, s.step_time_us.max
    );
    println!(
        "  human CoM margin min {:.3} m; robot CoM margin min {:.3} m; robot pull max {:.1} N; robot CoM back {:.3} m",
        s.human_com_margin_m.min,
        s.robot_com_margin_m.min,
        s.robot_pull_force_n.max,
        s.robot_com_backward_shift_m
    );
    println!(
        "  human hand tracking max: single/asked {:.4} m, cascaded {:.4} m; pole travel {:.3} m; mirror max {:.3} m",
        s.human_tracking_error_m.hands_max,
        s.cascaded.as_ref().map_or(f64::NAN, |c| c.hands_max),
        s.pole_lateral_travel_m,
        s.robot_mirror_error_m.max
    );
    for n in &s.notes {
        println!("  note: {n}");
    }
    println!(
        "  wrote {}/summary.json, log.csv, {}",
        out.display(),
        s.plots.join(", ")
    );
    let stopped = outcome.runs.iter().any(|r| r.stopped.is_some());
    Ok(if stopped {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    })
}

fn main() -> ExitCode {
    let cmd = match cli::parse(std::env::args().skip(1)) {
        Ok(cmd) => cmd,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    match run(cmd) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
