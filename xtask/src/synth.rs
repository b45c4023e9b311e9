//! `cargo xtask mocap synth NAME [--out FILE]`: the synthetic human motions of `mrqp_scenario::synth`,
//! written as MVNX v4 (by default into `fixtures/mocap/NAME.mvnx`), each file complete or not at all.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};
use mrqp_scenario::synth::{MotionKind, SynthLayout, default_human, generate, mvnx_bytes};

use crate::cli::SynthName;

/// The motions `name` stands for.
fn kinds(name: SynthName) -> Result<Vec<MotionKind>> {
    if name == SynthName::All {
        return Ok(MotionKind::ALL.to_vec());
    }
    match MotionKind::parse(name.as_str()) {
        Some(k) => Ok(vec![k]),
        None => bail!("unknown motion `{}`", name.as_str()),
    }
}

/// Generates the motions and writes their MVNX files; returns the paths written.
pub fn run(root: &Path, name: SynthName, out: Option<&Path>) -> Result<Vec<PathBuf>> {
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
        let motion = generate(kind, &human, &layout)?;
        let mvnx = mvnx_bytes(&motion)?;
        crate::write_atomic(&path, &mvnx)?;
        let bytes = mvnx.len();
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
