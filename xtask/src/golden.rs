//! `cargo xtask golden`: regenerate the Pinocchio golden fixtures `fixtures/dynamics/*.json` with
//! `tools/golden/pinocchio_golden.py`, after fetching the models and making sure the pinned Pinocchio is
//! importable. The fixtures are moved into place only once the generator has written them all.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

use crate::models;

/// The Pinocchio version the fixtures are generated with (`pin` on the Python package registry).
pub const PINOCCHIO_VERSION: &str = "4.1.0";

/// The fixtures folder, relative to the workspace root.
pub const FIXTURES: &str = "fixtures/dynamics";

/// The generator script, relative to the workspace root.
pub const SCRIPT: &str = "tools/golden/pinocchio_golden.py";

/// Pinocchio's version as seen by `py`, or `None` when it cannot be imported.
fn pinocchio_version(py: &str) -> Option<String> {
    let out = Command::new(py)
        .args(["-c", "import numpy, pinocchio; print(pinocchio.__version__)"])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Makes sure `import pinocchio` gives [`PINOCCHIO_VERSION`], installing `pin` with pip otherwise.
pub fn ensure_pinocchio() -> Result<()> {
    let py = models::python();
    match pinocchio_version(&py) {
        Some(v) if v == PINOCCHIO_VERSION => {
            println!("golden: pinocchio {v} found ({py})");
            return Ok(());
        }
        Some(v) => println!("golden: pinocchio {v} found, {PINOCCHIO_VERSION} needed"),
        None => println!("golden: pinocchio cannot be imported by {py}"),
    }
    let spec = format!("pin=={PINOCCHIO_VERSION}");
    println!("golden: {py} -m pip install {spec}");
    let status = Command::new(&py)
        .args(["-m", "pip", "install", &spec])
        .status()
        .with_context(|| format!("running `{py} -m pip install {spec}`"))?;
    if !status.success() {
        bail!("`{py} -m pip install {spec}` failed ({status})");
    }
    match pinocchio_version(&py) {
        Some(v) if v == PINOCCHIO_VERSION => Ok(()),
        other => {
            bail!("after installing {spec}, `import pinocchio` gives {other:?}; expected {PINOCCHIO_VERSION}")
        }
    }
}

/// Runs the generator into `out`.
fn generate(root: &Path, cache: &Path, out: &Path, cases: &[String]) -> Result<()> {
    let py = models::python();
    fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    println!(
        "golden: {py} {SCRIPT} --models {} --out {}",
        cache.display(),
        out.display()
    );
    let status = Command::new(&py)
        .arg(root.join(SCRIPT))
        .arg("--models")
        .arg(cache)
        .arg("--registry")
        .arg(root.join("models").join("registry.json"))
        .arg("--out")
        .arg(out)
        .args(cases)
        .current_dir(root)
        .status()
        .with_context(|| format!("running {py} {SCRIPT}"))?;
    if !status.success() {
        bail!("{SCRIPT} failed ({status})");
    }
    Ok(())
}

/// The `.json` files of a folder, sorted by name.
fn json_files(dir: &Path) -> Result<Vec<String>> {
    let mut v = Vec::new();
    for e in fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))? {
        let name = e?.file_name().to_string_lossy().into_owned();
        if name.ends_with(".json") {
            v.push(name);
        }
    }
    v.sort();
    Ok(v)
}

/// Compares the freshly generated files in `fresh` with those in `committed`; returns the differences.
pub fn compare(fresh: &Path, committed: &Path) -> Result<Vec<String>> {
    let mut diffs = Vec::new();
    for name in json_files(fresh)? {
        let new = fs::read(fresh.join(&name)).with_context(|| format!("reading {name}"))?;
        match fs::read(committed.join(&name)) {
            Ok(old) if old == new => {}
            Ok(_) => diffs.push(format!("{name}: differs")),
            Err(_) => diffs.push(format!("{name}: not committed")),
        }
    }
    Ok(diffs)
}

/// A folder removed when dropped (the generator's output before it is moved into place).
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// Runs the generator into a hidden folder inside `out`, then moves each fixture into `out` (a rename
/// within one folder): a generator that fails half way leaves `out` as it was.
fn generate_into(root: &Path, cache: &Path, out: &Path, cases: &[String]) -> Result<()> {
    fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let scratch = Scratch(out.join(format!(".golden-{}.tmp", std::process::id())));
    let _ = fs::remove_dir_all(&scratch.0);
    generate(root, cache, &scratch.0, cases)?;
    for name in json_files(&scratch.0)? {
        fs::rename(scratch.0.join(&name), out.join(&name))
            .with_context(|| format!("moving {name} into {}", out.display()))?;
    }
    Ok(())
}

/// `cargo xtask golden`.
pub fn run(
    root: &Path,
    out: Option<PathBuf>,
    check: bool,
    cases: &[String],
    listing: models::Listing,
) -> Result<()> {
    let cache = models::run(root, None, listing)?;
    ensure_pinocchio()?;
    let committed = root.join(FIXTURES);
    if check {
        let tmp = std::env::temp_dir().join(format!("mrqp-golden-check-{}", std::process::id()));
        let _ = fs::remove_dir_all(&tmp);
        let result = generate(root, &cache, &tmp, cases).and_then(|()| compare(&tmp, &committed));
        let _ = fs::remove_dir_all(&tmp);
        let diffs = result?;
        if !diffs.is_empty() {
            bail!(
                "golden fixtures out of date in {FIXTURES} (run `cargo xtask golden`):\n  {}",
                diffs.join("\n  ")
            );
        }
        println!("golden: regenerated fixtures are identical to the committed ones");
        return Ok(());
    }
    let out = out.unwrap_or(committed);
    generate_into(root, &cache, &out, cases)?;
    let total: u64 = json_files(&out)?
        .iter()
        .filter_map(|n| fs::metadata(out.join(n)).ok())
        .map(|m| m.len())
        .sum();
    println!(
        "golden: {} ({:.1} MB of fixtures)",
        out.display(),
        total as f64 / 1e6
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compare_reports_changed_and_new_files_only() {
        let base = std::env::temp_dir().join(format!("mrqp-xtask-cmp-{}", std::process::id()));
        let (fresh, committed) = (base.join("fresh"), base.join("committed"));
        fs::create_dir_all(&fresh).unwrap();
        fs::create_dir_all(&committed).unwrap();
        for (dir, name, text) in [
            (&fresh, "same.json", "1"),
            (&committed, "same.json", "1"),
            (&fresh, "changed.json", "2"),
            (&committed, "changed.json", "3"),
            (&fresh, "new.json", "4"),
            (&committed, "old_only.json", "5"),
            (&fresh, "notes.txt", "6"),
        ] {
            fs::write(dir.join(name), text).unwrap();
        }
        let diffs = compare(&fresh, &committed).unwrap();
        assert_eq!(diffs, ["changed.json: differs", "new.json: not committed"]);
        fs::remove_dir_all(&base).unwrap();
    }
}
