//! `cargo xtask human --height H --mass M --sex male|female [--from-mvnx FILE] --out FILE.urdf`: the
//! MVN-compatible human model of `mrqp-human`, written as URDF by `mrqp-urdf`.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result};
use mrqp_dynamics::Model;
use mrqp_human::{HumanParams, SegmentOverrides, Sex, build_human};
use mrqp_mocap::MvnxReader;

/// What was generated, for the summary line and the tests.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// Total mass of the compiled model (kg).
    pub total_mass: f64,
    /// Configuration size.
    pub nq: usize,
    /// Velocity size.
    pub nv: usize,
    /// Number of MVN segments.
    pub segments: usize,
    /// Number of segment points taken from the MVNX file (0 without `--from-mvnx`).
    pub overridden_points: usize,
}

/// Segment points as `mrqp-human` takes them: `segment label -> [(point label, [x, y, z])]`.
pub type SegmentPoints = BTreeMap<String, Vec<(String, [f64; 3])>>;

/// The segment points of an MVNX subject (only the file's header is read).
pub fn mvnx_segment_points(path: &Path) -> Result<SegmentPoints> {
    let reader = MvnxReader::open(path)?;
    let mut out = BTreeMap::new();
    for s in &reader.header().subject.segments {
        let points = s
            .points
            .iter()
            .map(|p| (p.label.clone(), [p.position.x, p.position.y, p.position.z]))
            .collect();
        out.insert(s.label.clone(), points);
    }
    Ok(out)
}

/// `cargo xtask human`: builds the model, writes the URDF, prints and returns the summary.
pub fn run(height: f64, mass: f64, sex: Sex, from_mvnx: Option<&Path>, out: &Path) -> Result<Summary> {
    let mut params = HumanParams::new(height, mass, sex);
    if let Some(path) = from_mvnx {
        let points = mvnx_segment_points(path)?;
        let overrides = SegmentOverrides::from_segment_points(&points)
            .with_context(|| format!("segment points of {}", path.display()))?;
        params = params.with_overrides(overrides);
    }
    let human = build_human(&params).with_context(|| {
        let from = from_mvnx.map(|p| format!(", points from {}", p.display()));
        format!(
            "building the human model (height {height} m, mass {mass} kg, {}{})",
            sex.as_str(),
            from.unwrap_or_default()
        )
    })?;
    let model = Model::compile(&human.spec).context("compiling the human model")?;
    let urdf = mrqp_urdf::write_urdf(&human.spec).context("writing the human model as URDF")?;
    crate::write_atomic(out, urdf.as_bytes())?;
    let summary = Summary {
        total_mass: model.total_mass(),
        nq: model.nq,
        nv: model.nv,
        segments: human.segments.len(),
        overridden_points: params.overrides.points.len(),
    };
    println!(
        "human: {} {height} m {mass} kg: total mass {:.6} kg, nq {}, nv {}, {} segments{} -> {}",
        sex.as_str(),
        summary.total_mass,
        summary.nq,
        summary.nv,
        summary.segments,
        match from_mvnx {
            Some(p) => format!(
                ", {} segment points from {}",
                summary.overridden_points,
                p.display()
            ),
            None => String::new(),
        },
        out.display()
    );
    Ok(summary)
}
