//! Tidy: the workspace invariants of docs/ARCHITECTURE.md, checked on the source tree.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::fs;
use std::path::{Path, PathBuf};

use mrqp_test_support::workspace_root;

/// Third-party crates that may enter the workspace only through the crates listed with them.
const OWNED: &[(&str, &[&str])] = &[
    ("parry3d-f64", &["mrqp-collision"]),
    ("clarabel", &["mrqp-qp"]),
    // The workspace's one XML parser, inside its two IO crates (ADR 0014).
    ("quick-xml", &["mrqp-mocap", "mrqp-urdf"]),
    ("plotters", &["mrqp-scenario"]),
    ("png", &["mrqp-scenario"]),
    ("dejavu", &["mrqp-scenario"]),
    ("indicatif", &["mrqp-scenario"]),
    ("zmij", &["mrqp-scenario"]),
    ("itoa", &["mrqp-scenario"]),
    ("mujoco-rs", &["mrqp-mujoco"]),
    ("clap", &["mrqp-cli"]),
];

/// The command-line crates (binaries): they may use anyhow and write files (xtask is outside `crates/`).
const COMMANDS: &[&str] = &["mrqp-cli"];

/// Crates allowed to touch the file system in library code.
const IO_ALLOWED: &[&str] = &[
    "mrqp-urdf",
    "mrqp-mocap",
    "mrqp-scenario",
    "mrqp-test-support",
    "mrqp-cli",
];

fn crates() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = fs::read_dir(workspace_root().join("crates"))
        .expect("crates/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("Cargo.toml").is_file())
        .collect();
    out.sort();
    out
}

fn name(dir: &Path) -> String {
    dir.file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default()
        .to_string()
}

/// Dependency names of the non-dev `[dependencies]` section.
fn dependencies(manifest: &str) -> Vec<String> {
    let mut deps = Vec::new();
    let mut in_deps = false;
    for line in manifest.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            in_deps = t == "[dependencies]";
            continue;
        }
        if in_deps
            && !t.is_empty()
            && !t.starts_with('#')
            && let Some(key) = t.split(['=', '.', ' ']).next()
        {
            deps.push(key.trim().to_string());
        }
    }
    deps
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = fs::read_dir(dir) else { return };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn third_party_crates_enter_through_their_owner() {
    let mut bad = Vec::new();
    for dir in crates() {
        let manifest = fs::read_to_string(dir.join("Cargo.toml")).expect("manifest");
        let deps = dependencies(&manifest);
        for (dep, owners) in OWNED {
            if deps.iter().any(|d| d == dep) && !owners.contains(&name(&dir).as_str()) {
                bad.push(format!(
                    "{} depends on {dep}, which only {} may use",
                    name(&dir),
                    owners.join(" and ")
                ));
            }
        }
        if deps.iter().any(|d| d == "anyhow") && !COMMANDS.contains(&name(&dir).as_str()) {
            bad.push(format!("{} is a library crate and depends on anyhow", name(&dir)));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn owned_types_do_not_appear_in_public_signatures() {
    let mut bad = Vec::new();
    for dir in crates() {
        let mut files = Vec::new();
        rust_files(&dir.join("src"), &mut files);
        for f in files {
            let text = fs::read_to_string(&f).expect("source");
            for (line_no, line) in text.lines().enumerate() {
                let t = line.trim_start();
                if !(t.starts_with("pub fn")
                    || t.starts_with("pub struct")
                    || t.starts_with("pub enum")
                    || t.starts_with("pub type"))
                {
                    continue;
                }
                for krate in [
                    "parry3d_f64::",
                    "clarabel::",
                    "quick_xml::",
                    "plotters::",
                    "png::",
                    "indicatif::",
                ] {
                    if t.contains(krate) {
                        bad.push(format!(
                            "{}:{}: public item names {krate}",
                            f.display(),
                            line_no + 1
                        ));
                    }
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn library_crates_do_no_file_io_except_the_loaders() {
    let mut bad = Vec::new();
    for dir in crates() {
        if IO_ALLOWED.contains(&name(&dir).as_str()) {
            continue;
        }
        let mut files = Vec::new();
        rust_files(&dir.join("src"), &mut files);
        for f in files {
            let text = fs::read_to_string(&f).expect("source");
            for (line_no, line) in text.lines().enumerate() {
                if line.contains("std::fs") || line.contains("File::open") || line.contains("File::create") {
                    bad.push(format!(
                        "{}:{}: file IO in a library crate",
                        f.display(),
                        line_no + 1
                    ));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn every_crate_has_docs_and_workspace_metadata() {
    let mut bad = Vec::new();
    for dir in crates() {
        let manifest = fs::read_to_string(dir.join("Cargo.toml")).expect("manifest");
        if !manifest.contains("version.workspace = true") {
            bad.push(format!("{}: version must come from the workspace", name(&dir)));
        }
        if !manifest.contains("[lints]") || !manifest.contains("workspace = true") {
            bad.push(format!("{}: must inherit the workspace lints", name(&dir)));
        }
        let lib = dir.join("src").join("lib.rs");
        if lib.is_file() {
            let text = fs::read_to_string(&lib).expect("lib.rs");
            if !text.trim_start().starts_with("//!") {
                bad.push(format!(
                    "{}: src/lib.rs must open with a //! crate doc",
                    name(&dir)
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn architecture_doc_names_every_crate() {
    let doc =
        fs::read_to_string(workspace_root().join("docs").join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let missing: Vec<String> = crates()
        .iter()
        .map(|d| name(d))
        .filter(|n| !doc.contains(&format!("`{n}`")))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/ARCHITECTURE.md does not describe: {missing:?}"
    );
}
