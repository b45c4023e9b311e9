//! `cargo xtask <command>`: the project's automation (see `cargo xtask help`).
//!
//! Exit codes: 0 done, 1 the command failed while running, 2 a usage error. Errors are printed once, on
//! one line with their causes ([`error_chain`]). Every file a command writes appears complete or not at
//! all ([`mrqp_scenario::report::StagedFile`]).

mod anchors;
mod bench;
mod bench_paired;
mod bench_qp;
mod cli;
mod dynamics;
mod fuzz;
mod golden;
mod human;
mod mocap;
mod models;
mod mujoco;
mod python;
mod replay;
mod synth;
mod web;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};

use anyhow::{Context, Result, bail};
use clap::{CommandFactory, Parser};
use mrqp_scenario::report::error_chain;

use models::Listing;

/// The workspace root (the parent of this crate's folder).
fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

/// Writes `bytes` to `path` (its folder created if needed) through a temporary file in the same folder
/// ([`mrqp_scenario::report::write_atomic`]): the file appears complete or not at all. Every file xtask
/// writes whole goes through here.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    Ok(mrqp_scenario::report::write_atomic(path, bytes)?)
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string())
}

/// Cargo's flags for a build started by xtask whose progress shows and whose steady state prints nothing,
/// as the `cargo xtask` alias does (.cargo/config.toml): `--quiet` with cargo's progress bar forced on
/// (cargo hides it under `--quiet` otherwise). A build with nothing to do prints nothing; on a terminal the
/// bar is erased when the build ends (in a log it stays as one line of `\r`-separated updates).
fn build_progress_args() -> Vec<String> {
    let width = std::env::var("COLUMNS")
        .ok()
        .and_then(|c| c.parse::<u32>().ok())
        .filter(|w| *w >= 40)
        .unwrap_or(80);
    vec![
        "--quiet".to_string(),
        "--config".to_string(),
        "term.progress.when=\"always\"".to_string(),
        "--config".to_string(),
        format!("term.progress.width={width}"),
    ]
}

/// `cargo xtask test`: fetch the models, then `cargo test --workspace --release ARGS`.
///
/// The release profile is the one `cargo xtask scenario` builds `mrqp` and xtask with, and `cargo bench`
/// with: the tests reuse those dependencies instead of building all of them again with another profile.
fn test(root: &Path, cargo_args: &[String], listing: Listing) -> Result<()> {
    models::run(root, None, listing)?;
    let mujoco_dir = mujoco::link_dir(root, &mujoco::library(root)?);
    let cargo = cargo();
    let args = test_args(cargo_args);
    println!("test: cargo {}", args.join(" "));
    let status = Command::new(&cargo)
        .args(&args)
        .envs(mujoco::env(&mujoco_dir))
        .current_dir(root)
        .status()
        .with_context(|| format!("running `{cargo} test`"))?;
    if !status.success() {
        bail!(
            "`cargo {}` failed ({status}); its output above names what failed",
            args.join(" ")
        );
    }
    Ok(())
}

/// `cargo test --release` with `cargo_args`, and `--workspace` unless they choose packages (`-p`,
/// `--package`; cargo would otherwise ignore them and test everything). What follows `--` goes to the test
/// binaries and is not looked at.
fn test_args(cargo_args: &[String]) -> Vec<String> {
    let ours: Vec<&String> = cargo_args.iter().take_while(|a| *a != "--").collect();
    let chooses = ours.iter().any(|a| {
        *a == "--workspace" || *a == "--package" || a.starts_with("--package=") || a.starts_with("-p")
    });
    let mut args = vec!["test".to_string()];
    if !chooses {
        args.push("--workspace".to_string());
    }
    args.push("--release".to_string());
    args.extend(cargo_args.iter().cloned());
    args
}

/// Builds the `mrqp` command (release) and returns its executable.
///
/// Built together with xtask (`-p xtask -p mrqp-cli`), so that cargo resolves the features of their shared
/// dependencies once, the way it does for xtask itself and for `cargo xtask test`: the dependencies the
/// `cargo xtask` alias compiled are reused, not compiled again with other features (xtask/Cargo.toml,
/// "Feature unification").
fn build_mrqp(root: &Path, env: &[(&'static str, String)]) -> Result<PathBuf> {
    let cargo = cargo();
    let out = Command::new(&cargo)
        .arg("build")
        .args(build_progress_args())
        .args(["--release", "-p", "xtask", "-p", "mrqp-cli", "--bin", "mrqp"])
        .arg("--message-format=json-render-diagnostics")
        .envs(env.iter().cloned())
        .current_dir(root)
        .stderr(Stdio::inherit())
        .output()
        .with_context(|| format!("running `{cargo} build -p mrqp-cli`"))?;
    if !out.status.success() {
        bail!(
            "building the mrqp command failed ({}); cargo's messages above say why",
            out.status
        );
    }
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<serde_json::Value>(l).ok())
        .filter(|m| m["reason"] == "compiler-artifact" && m["target"]["name"] == "mrqp")
        .find_map(|m| m["executable"].as_str().map(PathBuf::from))
        .context("cargo built mrqp-cli but named no `mrqp` executable")
}

/// `cargo xtask scenario|sweep ARGS`: fetch the robot models and MuJoCo, build the `mrqp` command
/// (crates/mrqp-cli) and run it with `ARGS` as given, `--model-cache` (where `--robot NAME` finds its URDF)
/// and MuJoCo's library folder in its environment. Returns the command's exit code (0, 1 or 2; see `mrqp --help`).
fn mrqp(command: &str, args: &[String], listing: Listing) -> Result<ExitCode> {
    let root = workspace_root();
    // The models come first even for `--help`: building `mrqp` needs MuJoCo's library. With everything
    // cached this step prints nothing, so that `mrqp` is the first to speak (and to refuse bad arguments).
    let cache = models::run(&root, None, listing)?;
    let mut forwarded = vec![command.to_string()];
    forwarded.extend(args.iter().cloned());
    if !args.iter().any(|a| a == "--help" || a == "-h") {
        forwarded.push("--model-cache".to_string());
        forwarded.push(cache.display().to_string());
    }
    let env = mujoco::env(&mujoco::link_dir(&root, &mujoco::library(&root)?));
    let exe = build_mrqp(&root, &env)?;
    if listing == Listing::Verbose {
        println!("{command}: {} {}", exe.display(), forwarded.join(" "));
    }
    let status = Command::new(&exe)
        .args(&forwarded)
        .envs(env)
        .current_dir(&root)
        .status()
        .with_context(|| format!("running {}", exe.display()))?;
    Ok(match status.code() {
        Some(0) => ExitCode::SUCCESS,
        Some(2) => ExitCode::from(2),
        Some(127) => {
            eprintln!(
                "error: the mrqp command could not start: the MuJoCo library (libmujoco.so.3.17.0) was not \
                 found; run `cargo xtask models` (it installs it in target/mujoco-3.17.0/lib)"
            );
            ExitCode::FAILURE
        }
        _ => ExitCode::FAILURE,
    })
}

fn run(cmd: cli::Command, verbose: bool) -> Result<ExitCode> {
    use cli::{Command as C, Mocap};
    let root = workspace_root();
    let listing = if verbose {
        Listing::Verbose
    } else {
        Listing::Summary
    };
    match cmd {
        C::Models { cache } => {
            models::run(&root, cache.as_deref(), listing)?;
        }
        C::Test { cargo_args } => test(&root, &cargo_args, listing)?,
        C::Golden { out, check, cases } => golden::run(&root, out, check, &cases, listing)?,
        C::Bench {
            what:
                Some(cli::BenchWhat::Qp {
                    from,
                    peers,
                    json,
                    table,
                    limit,
                    skip,
                }),
            ..
        } => bench_qp::run(
            &root,
            &bench_qp::QpBenchOptions {
                from,
                peers,
                json,
                table,
                limit: limit.map(|l| l as usize),
                skip: skip as usize,
            },
        )?,
        C::Bench {
            paired: Some(rounds),
            filter,
            ..
        } => {
            let cache = models::run(&root, None, listing)?;
            bench_paired::run(&root, &cache, rounds, filter.as_deref())?;
        }
        C::BenchCount { state, calls } => bench_paired::count(&state, calls)?,
        C::Bench {
            json, quick, filter, ..
        } => bench::run(&root, json.as_deref(), quick, filter.as_deref(), listing)?,
        C::Dynamics { urdf, states, out } => dynamics::run(&urdf, &states, &out)?,
        C::Mocap { command } => match command {
            Mocap::Info { file } => mocap::info(&file)?,
            Mocap::Stream {
                file,
                to,
                rate,
                lead_in,
                loops,
                loss,
                burst_ms,
                garbage,
                seed,
            } => {
                let faults = mrqp_mocap::stream::Faults {
                    loss,
                    burst_every_s: if burst_ms > 0.0 { 1.0 } else { 0.0 },
                    burst_s: burst_ms / 1000.0,
                    garbage,
                    seed,
                    ..Default::default()
                };
                let play = mrqp_mocap::stream::PlayOptions {
                    rate_hz: rate,
                    lead_in_s: lead_in,
                    loops,
                    faults,
                    ..Default::default()
                };
                mocap::stream(&file, to, &play)?;
            }
            Mocap::Check { file, height } => {
                if !mocap::check(&file, height)? {
                    return Ok(ExitCode::FAILURE);
                }
            }
            Mocap::Angles { file, out } => {
                mocap::angles(&file, &out)?;
            }
            Mocap::Retarget {
                file,
                height,
                mass,
                sex,
                rate,
                out,
            } => {
                mocap::retarget(&file, height, mass, sex.into(), rate, &out)?;
            }
            Mocap::Synth { name, out } => {
                synth::run(&root, name, out.as_deref())?;
            }
        },
        C::Scenario { args } => return mrqp("scenario", &args, quiet_unless(verbose)),
        C::Sweep { args } => return mrqp("sweep", &args, quiet_unless(verbose)),
        C::Human {
            height,
            mass,
            sex,
            from_mvnx,
            out,
        } => {
            human::run(height, mass, sex.into(), from_mvnx.as_deref(), &out)?;
        }
        C::ReplayCheck {
            dir,
            out,
            chromium,
            timeout,
        } => replay::run(&replay::Options {
            out,
            chromium,
            timeout_s: timeout,
            ..replay::Options::new(dir)
        })?,
        C::Fuzz { target, seconds } => fuzz::run(&root, target.as_deref(), seconds)?,
        C::Python { pytest_args } => python::run_all(&root, &pytest_args)?,
        C::Completions { shell } => {
            clap_complete::generate(shell, &mut cli::Cli::command(), "xtask", &mut std::io::stdout());
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The model step of `scenario` and `sweep`: silent when everything is cached, the full listing with
/// `--verbose`.
fn quiet_unless(verbose: bool) -> Listing {
    if verbose { Listing::Verbose } else { Listing::Quiet }
}

/// Prints a command-line parsing error and returns its exit code: a value out of its range on one line,
/// other mistakes with clap's usage and hints; `--help` on stdout with 0.
fn parse_error(e: &clap::Error) -> ExitCode {
    if e.kind() == clap::error::ErrorKind::ValueValidation {
        let text = e.render().to_string();
        eprintln!("{}", text.lines().next().unwrap_or("error: invalid value"));
        return ExitCode::from(2);
    }
    let _ = e.print();
    ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2))
}

fn main() -> ExitCode {
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return parse_error(&e),
    };
    if let Err(msg) = cli.command.check() {
        eprintln!("error: {msg}");
        return ExitCode::from(2);
    }
    match run(cli.command, cli.verbose) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", error_chain(e.as_ref()));
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::test_args;

    fn args(a: &[&str]) -> Vec<String> {
        test_args(&a.iter().map(|s| s.to_string()).collect::<Vec<_>>())
    }

    #[test]
    fn the_test_command_tests_the_workspace_unless_packages_are_chosen() {
        assert_eq!(args(&[]), ["test", "--workspace", "--release"]);
        assert_eq!(
            args(&["--", "-p"]),
            ["test", "--workspace", "--release", "--", "-p"],
            "after `--`: the test binaries' arguments"
        );
        assert_eq!(
            args(&["-p", "mrqp-spatial"]),
            ["test", "--release", "-p", "mrqp-spatial"]
        );
        assert_eq!(args(&["-pmrqp-spatial"]), ["test", "--release", "-pmrqp-spatial"]);
        assert_eq!(args(&["--package=xtask", "--", "--nocapture"])[1], "--release");
        assert_eq!(args(&["--workspace"]), ["test", "--release", "--workspace"]);
    }
}
