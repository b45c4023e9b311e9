//! `cargo xtask mocap synth NAME [--out FILE]`: the synthetic human motions of `mrqp_scenario::synth`,
//! written as MVNX v4 (by default into `fixtures/mocap/NAME.mvnx`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use mrqp_scenario::synth::{MotionKind, SynthLayout, default_human, generate, write_motion_mvnx};

use crate::cli::Command;

/// Parses the arguments after `mocap synth`.
pub fn parse(mut args: impl Iterator<Item = String>) -> Result<Command, String> {
    let (mut name, mut out) = (None, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "-h" | "--help" => return Ok(Command::Help),
            "--out" => match args.next() {
                Some(v) if !v.starts_with("--") => out = Some(PathBuf::from(v)),
                _ => return Err("--out needs a value".to_string()),
            },
            other if other.starts_with('-') => {
                return Err(format!(
                    "mocap synth: unexpected argument `{other}` (try `cargo xtask help`)"
                ));
            }
            n if name.is_none() => name = Some(n.to_string()),
            extra => {
                return Err(format!(
                    "mocap synth: unexpected argument `{extra}` (try `cargo xtask help`)"
                ));
            }
        }
    }
    let name = name.ok_or_else(|| {
        "mocap synth: NAME is required (`pole-placement`, `balance-assist` or `all`)".to_string()
    })?;
    if name != "all" && MotionKind::parse(&name).is_none() {
        return Err(format!(
            "mocap synth: unknown motion `{name}` (expected `pole-placement`, `balance-assist` or `all`)"
        ));
    }
    if name == "all" && out.is_some() {
        return Err("mocap synth: --out names one file; it cannot be combined with `all`".to_string());
    }
    Ok(Command::MocapSynth { name, out })
}

/// The motions `name` stands for.
fn kinds(name: &str) -> Result<Vec<MotionKind>> {
    if name == "all" {
        return Ok(MotionKind::ALL.to_vec());
    }
    match MotionKind::parse(name) {
        Some(k) => Ok(vec![k]),
        None => bail!("unknown motion `{name}`"),
    }
}

/// Generates the motions and writes their MVNX files; returns the paths written.
pub fn run(root: &Path, name: &str, out: Option<&Path>) -> Result<Vec<PathBuf>> {
    let human = default_human()?;
    let layout = SynthLayout::default();
    let mut written = Vec::new();
    for kind in kinds(name)? {
        let path = match out {
            Some(p) => p.to_path_buf(),
            None => root
                .join("fixtures")
                .join("mocap")
                .join(format!("{}.mvnx", kind.name())),
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let motion = generate(kind, &human, &layout)?;
        write_motion_mvnx(&motion, &path)?;
        let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        println!(
            "mocap synth: {} -> {} ({} frames, {:.1} s, {bytes} bytes; worst IK residuals {:.1e} m, {:.1e} rad)",
            kind.name(),
            path.display(),
            motion.q.len(),
            motion.times.last().copied().unwrap_or(0.0),
            motion.worst.position_error,
            motion.worst.rotation_error
        );
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(args: &[&str]) -> Result<Command, String> {
        parse(args.iter().map(|s| s.to_string()))
    }

    #[test]
    fn parses_names_and_out() {
        assert_eq!(
            p(&["pole-placement"]),
            Ok(Command::MocapSynth {
                name: "pole-placement".into(),
                out: None
            })
        );
        assert_eq!(
            p(&["balance-assist", "--out", "b.mvnx"]),
            Ok(Command::MocapSynth {
                name: "balance-assist".into(),
                out: Some(PathBuf::from("b.mvnx"))
            })
        );
        assert!(p(&["all"]).is_ok());
        assert!(p(&["all", "--out", "x.mvnx"]).is_err());
        assert!(p(&["walk"]).unwrap_err().contains("unknown motion"));
        assert!(p(&[]).unwrap_err().contains("NAME is required"));
        assert!(p(&["pole-placement", "--out"]).is_err());
        assert!(p(&["pole-placement", "--rate", "5"]).is_err());
        assert_eq!(p(&["--help"]), Ok(Command::Help));
    }
}
