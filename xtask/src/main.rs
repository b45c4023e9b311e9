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
        cli::Command::Scenario { name, args } => return mrqp("scenario", &name, &args),
        cli::Command::Sweep { name, args } => return mrqp("sweep", &name, &args),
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

/// `cargo xtask scenario|sweep NAME [OPTIONS]`: fetch JVRC-1 and MuJoCo, then run the `mrqp` command
/// (crates/mrqp-cli) with `--robot-urdf` from the model cache and MuJoCo's library folder in its
/// environment. Returns the command's exit code.
fn mrqp(command: &str, name: &str, args: &[String]) -> Result<ExitCode> {
    let root = workspace_root();
    let mut forwarded = vec![command.to_string(), name.to_string()];
    forwarded.extend(args.iter().cloned());
    let wants_help = forwarded.iter().any(|a| a == "--help" || a == "-h");
    let mut env = Vec::new();
    if !wants_help {
        let cache = models::run(&root, None)?;
        let robot_urdf = cache.join("jvrc1").join("jvrc1.urdf");
        if !robot_urdf.is_file() {
            anyhow::bail!(
                "JVRC-1 not found at {}; run `cargo xtask models`",
                robot_urdf.display()
            );
        }
        forwarded.push("--robot-urdf".to_string());
        forwarded.push(robot_urdf.display().to_string());
        env = mujoco::env(&mujoco::link_dir(&root, &mujoco::library(&root)?));
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    println!(
        "{command}: cargo run --release -p mrqp-cli --bin mrqp -- {}",
        forwarded.join(" ")
    );
    let status = Command::new(&cargo)
        .args(["run", "--release", "-p", "mrqp-cli", "--bin", "mrqp", "--"])
        .args(&forwarded)
        .envs(env)
        .current_dir(&root)
        .status()
        .with_context(|| format!("running `{cargo} run -p mrqp-cli`"))?;
    Ok(match status.code() {
        Some(0) => ExitCode::SUCCESS,
        Some(127) => {
            eprintln!(
                "error: the mrqp command could not start: the MuJoCo library (libmujoco.so.3.17.0) was not \
                 found; run `cargo xtask models` (it installs it in target/mujoco-3.17.0/lib)"
            );
            ExitCode::FAILURE
        }
        Some(c) => ExitCode::from(u8::try_from(c).unwrap_or(1)),
        None => ExitCode::FAILURE,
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
