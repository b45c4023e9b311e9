//! `cargo xtask <command>`: the project's automation (see `cargo xtask help`).

mod anchors;
mod bench;
mod cli;
mod dynamics;
mod golden;
mod human;
mod mocap;
mod models;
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
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    println!("test: cargo test --workspace {}", cargo_args.join(" "));
    let status = Command::new(&cargo)
        .args(["test", "--workspace"])
        .args(cargo_args)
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

/// `cargo xtask scenario NAME`: the paper's experiments are not implemented yet; say so, and what exists.
fn scenario(name: &str, args: &[String]) -> Result<ExitCode> {
    if !["pole-placement", "balance-assist"].contains(&name) {
        anyhow::bail!("unknown scenario `{name}` (expected `pole-placement` or `balance-assist`)");
    }
    println!(
        "scenario {name} {}: not implemented yet. What exists today:\n\
         - rigid-body dynamics verified against Pinocchio: `cargo xtask dynamics --urdf F --states S --out O`\n\
         - the human model: `cargo xtask human --height 1.75 --mass 70 --sex male --out human.urdf`\n\
         - motion capture: `cargo xtask mocap info|angles|retarget FILE ...`\n\
         - solvers, contacts, tasks and the first controller pieces: `cargo xtask bench --quick`\n\
         The closed-loop scenario (robot + human + pole) is the next milestone.",
        args.join(" ")
    );
    Ok(ExitCode::SUCCESS)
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
