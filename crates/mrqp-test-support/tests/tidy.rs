//! Tidy: the workspace invariants of docs/ARCHITECTURE.md, checked on the source tree: the layering of the
//! code map (every dependency, normal, dev or build, points to a crate listed earlier; no circle), third-party
//! crates through their owners only, no file IO outside the loaders, crate metadata and docs.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::collections::{BTreeMap, BTreeSet};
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
    ("flate2", &["mrqp-replay"]),
    ("clap", &["mrqp-cli"]),
    ("clap_complete", &["mrqp-cli"]),
];

/// The command-line crates (binaries): they may use anyhow and write files (xtask is outside `crates/`).
const COMMANDS: &[&str] = &["mrqp-cli"];

/// Crates allowed to touch the file system in library code.
const IO_ALLOWED: &[&str] = &[
    "mrqp-models",
    "mrqp-urdf",
    "mrqp-mocap",
    "mrqp-replay",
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

/// The kind of a dependency: `[dependencies]`, `[dev-dependencies]` or `[build-dependencies]` (also under
/// `[target.'cfg(..)'.*]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Normal,
    Dev,
    Build,
}

/// One dependency of a manifest: the package it names (after a `package = "..."` rename) and its kind.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
struct Dep {
    name: String,
    kind: Kind,
}

/// What a manifest says about dependencies: its package name and every dependency.
#[derive(Clone, Debug, Default, PartialEq)]
struct Manifest {
    package: Option<String>,
    deps: Vec<Dep>,
}

/// The dependency kind of a table header (`dependencies`, `target.'cfg(unix)'.dev-dependencies`, ...), and the
/// dependency it names when the header is `[dependencies.NAME]`.
fn dep_table(header: &str) -> Option<(Kind, Option<String>)> {
    let mut h = header.trim();
    if let Some(rest) = h.strip_prefix("target.") {
        // `target.<quoted cfg or triple>.<table>`: skip the quoted or bare platform key.
        let rest = rest.trim_start();
        let after = match rest.chars().next() {
            Some(q @ ('\'' | '"')) => rest[1..].find(q).map(|k| &rest[k + 2..])?,
            _ => rest.find('.').map(|k| &rest[k..])?,
        };
        h = after.strip_prefix('.')?;
    }
    let (table, named) = match h.split_once('.') {
        Some((t, n)) => (t.trim(), Some(unquote(n.trim()).to_string())),
        None => (h, None),
    };
    let kind = match table {
        "dependencies" => Kind::Normal,
        "dev-dependencies" => Kind::Dev,
        "build-dependencies" => Kind::Build,
        _ => return None,
    };
    Some((kind, named))
}

fn unquote(s: &str) -> &str {
    s.trim_matches(|c| c == '"' || c == '\'')
}

/// The string value of `key = "value"` inside an inline table or a dependency table line.
fn string_value<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    let mut rest = text;
    while let Some(k) = rest.find(key) {
        let before = rest[..k].chars().next_back();
        let after = rest[k + key.len()..].trim_start();
        if before.is_none_or(|c| c == '{' || c == ',' || c.is_whitespace())
            && let Some(v) = after.strip_prefix('=')
        {
            let v = v.trim_start();
            let q = v.chars().next()?;
            if q == '"' || q == '\'' {
                return v[1..].find(q).map(|e| &v[1..e + 1]);
            }
        }
        rest = &rest[k + key.len()..];
    }
    None
}

/// Reads the parts of a Cargo manifest the tidy checks need (the TOML forms Cargo documents for
/// dependencies: `name = "1"`, `name.workspace = true`, `name = { ..., package = "real" }`,
/// `[dependencies.name]` tables, `[target.*.dependencies]`, comments and multi-line arrays).
fn parse_manifest(text: &str) -> Manifest {
    let mut m = Manifest::default();
    let mut section = String::new();
    // A `[dependencies.NAME]` table being read: its index in `m.deps`.
    let mut table_dep: Option<usize> = None;
    let mut table: Option<(Kind, Option<String>)> = None;
    // Depth of `[`...`]` of a multi-line array value: its lines hold no keys.
    let mut depth = 0i32;
    for raw in text.lines() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if depth > 0 {
            depth += line.matches('[').count() as i32 - line.matches(']').count() as i32;
            continue;
        }
        if line.starts_with('[') && !line.starts_with("[[") {
            section = line
                .trim_start_matches('[')
                .trim_end_matches(']')
                .trim()
                .to_string();
            table = dep_table(&section);
            table_dep = None;
            if let Some((kind, Some(name))) = &table {
                m.deps.push(Dep {
                    name: name.clone(),
                    kind: *kind,
                });
                table_dep = Some(m.deps.len() - 1);
            }
            continue;
        }
        if line.starts_with("[[") {
            section = line.to_string();
            table = None;
            table_dep = None;
            continue;
        }
        let Some((key, value)) = line.split_once('=') else {
            continue;
        };
        let (key, value) = (key.trim(), value.trim());
        if value.starts_with('[') {
            depth = value.matches('[').count() as i32 - value.matches(']').count() as i32;
        }
        if section == "package" && key == "name" {
            m.package = Some(unquote(value).to_string());
            continue;
        }
        match &table {
            Some((_, Some(_))) => {
                if key == "package"
                    && let Some(i) = table_dep
                {
                    m.deps[i].name = unquote(value).to_string();
                }
            }
            Some((kind, None)) => {
                // `name = ...` or `name.workspace = true` (a dotted key).
                let name = unquote(key.split('.').next().unwrap_or(key).trim()).to_string();
                let name = string_value(value, "package").map_or(name, str::to_string);
                m.deps.push(Dep { name, kind: *kind });
            }
            None => {}
        }
    }
    m.deps.sort();
    m.deps.dedup();
    m
}

/// Third-party and workspace dependency names of the normal `[dependencies]` (also platform-specific ones).
fn dependencies(manifest: &str) -> Vec<String> {
    parse_manifest(manifest)
        .deps
        .into_iter()
        .filter(|d| d.kind == Kind::Normal)
        .map(|d| d.name)
        .collect()
}

/// The crates of the code map of docs/ARCHITECTURE.md, in its order: the ``- `name`...`` bullets of the
/// `## Code map` section.
fn code_map(architecture: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in architecture.lines() {
        if line.starts_with("## ") {
            inside = line.trim() == "## Code map";
            continue;
        }
        if inside
            && let Some(rest) = line.strip_prefix("- `")
            && let Some(end) = rest.find('`')
        {
            out.push(rest[..end].to_string());
        }
    }
    out
}

/// Violations of the layering: a dependency between workspace crates that does not point to a crate listed
/// earlier in `order`, and workspace crates missing from `order`. A crate's dev-dependency on itself (which
/// turns on its own features for its tests) is allowed.
fn layering_violations(order: &[String], manifests: &[Manifest]) -> Vec<String> {
    let members: BTreeSet<&str> = manifests.iter().filter_map(|m| m.package.as_deref()).collect();
    let rank: BTreeMap<&str, usize> = order.iter().enumerate().map(|(i, n)| (n.as_str(), i)).collect();
    let mut bad = Vec::new();
    for m in manifests {
        let Some(me) = m.package.as_deref() else { continue };
        let Some(&mine) = rank.get(me) else {
            bad.push(format!("{me} is not in the code map of docs/ARCHITECTURE.md"));
            continue;
        };
        for d in m.deps.iter().filter(|d| members.contains(d.name.as_str())) {
            if d.name == me {
                if d.kind != Kind::Dev {
                    bad.push(format!("{me} depends on itself ({:?})", d.kind));
                }
                continue;
            }
            match rank.get(d.name.as_str()) {
                Some(&theirs) if theirs < mine => {}
                Some(_) => bad.push(format!(
                    "{me} depends on {} ({:?}), which the code map lists after it",
                    d.name, d.kind
                )),
                None => {} // reported as missing from the code map on its own manifest
            }
        }
    }
    bad
}

/// The circles of the dependency graph between workspace crates (normal, dev and build edges; a crate's
/// dev-dependency on itself is not a circle), each as `a -> b -> ... -> a`, found by depth-first search.
fn circles(manifests: &[Manifest]) -> Vec<String> {
    let members: BTreeSet<&str> = manifests.iter().filter_map(|m| m.package.as_deref()).collect();
    let mut edges: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for m in manifests {
        let Some(me) = m.package.as_deref() else { continue };
        let out = edges.entry(me).or_default();
        for d in &m.deps {
            if members.contains(d.name.as_str()) && !(d.name == me && d.kind == Kind::Dev) {
                out.push(d.name.as_str());
            }
        }
    }
    // Colours: absent = unvisited, false = on the current path, true = done.
    let mut state: BTreeMap<&str, bool> = BTreeMap::new();
    let mut found = BTreeSet::new();
    for &start in edges.keys() {
        if state.contains_key(start) {
            continue;
        }
        // Iterative DFS: (node, next edge index); `path` is the current chain.
        let mut stack: Vec<(&str, usize)> = vec![(start, 0)];
        let mut path: Vec<&str> = vec![start];
        state.insert(start, false);
        while let Some((node, k)) = stack.pop() {
            let next = edges.get(node).and_then(|e| e.get(k)).copied();
            match next {
                Some(n) => {
                    stack.push((node, k + 1));
                    match state.get(n) {
                        None => {
                            state.insert(n, false);
                            stack.push((n, 0));
                            path.push(n);
                        }
                        Some(false) => {
                            let from = path.iter().position(|&p| p == n).unwrap_or(0);
                            let mut cycle: Vec<&str> = path[from..].to_vec();
                            // Report each circle once, from its smallest name.
                            let min = (0..cycle.len()).min_by_key(|&i| cycle[i]).unwrap_or(0);
                            cycle.rotate_left(min);
                            let first = cycle[0];
                            cycle.push(first);
                            found.insert(cycle.join(" -> "));
                        }
                        Some(true) => {}
                    }
                }
                None => {
                    state.insert(node, true);
                    path.pop();
                }
            }
        }
    }
    found.into_iter().collect()
}

/// The manifests of the workspace: every `crates/*/Cargo.toml` and `xtask/Cargo.toml`.
fn workspace_manifests() -> Vec<Manifest> {
    let mut paths: Vec<PathBuf> = crates().iter().map(|d| d.join("Cargo.toml")).collect();
    paths.push(workspace_root().join("xtask").join("Cargo.toml"));
    paths
        .iter()
        .map(|p| {
            let m = parse_manifest(&fs::read_to_string(p).expect("manifest"));
            assert!(m.package.is_some(), "{}: no [package] name", p.display());
            m
        })
        .collect()
}

fn architecture() -> String {
    fs::read_to_string(workspace_root().join("docs").join("ARCHITECTURE.md")).expect("ARCHITECTURE.md")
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
    let doc = architecture();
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

#[test]
fn crates_depend_only_on_crates_listed_before_them_and_on_no_circle() {
    let order = code_map(&architecture());
    let manifests = workspace_manifests();
    // The reading itself is checked: the code map and the manifests are not empty, and a known edge is seen.
    assert!(order.len() >= 10, "code map: {order:?}");
    let urdf = manifests
        .iter()
        .find(|m| m.package.as_deref() == Some("mrqp-urdf"))
        .expect("mrqp-urdf");
    assert!(
        urdf.deps.contains(&Dep {
            name: "mrqp-dynamics".into(),
            kind: Kind::Normal
        }),
        "{urdf:?}"
    );
    let mut bad = layering_violations(&order, &manifests);
    bad.extend(circles(&manifests).into_iter().map(|c| format!("circle: {c}")));
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn xtask_builds_without_mujoco() {
    // ARCHITECTURE: xtask must build before MuJoCo is fetched, so no normal or build path reaches mrqp-mujoco.
    let manifests = workspace_manifests();
    let deps: BTreeMap<&str, Vec<&str>> = manifests
        .iter()
        .filter_map(|m| {
            let me = m.package.as_deref()?;
            let out = m
                .deps
                .iter()
                .filter(|d| d.kind != Kind::Dev)
                .map(|d| d.name.as_str())
                .collect();
            Some((me, out))
        })
        .collect();
    let mut seen = BTreeSet::new();
    let mut todo = vec!["xtask"];
    while let Some(c) = todo.pop() {
        if seen.insert(c) {
            todo.extend(deps.get(c).into_iter().flatten().copied());
        }
    }
    assert!(seen.contains("mrqp-scenario"), "{seen:?}");
    assert!(
        !seen.contains("mrqp-mujoco"),
        "xtask reaches mrqp-mujoco: {seen:?}"
    );
}

/// Negative controls of the layering check: made-up manifests.
mod layering_check {
    use super::*;

    fn manifest(name: &str, body: &str) -> Manifest {
        parse_manifest(&format!(
            "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\n\n{body}"
        ))
    }

    fn order(names: &[&str]) -> Vec<String> {
        names.iter().map(|n| n.to_string()).collect()
    }

    #[test]
    fn reads_every_dependency_form() {
        let m = manifest(
            "top",
            r#"[features]
testing = ["dep:optional"]

[dependencies]
plain = "1"
dotted.workspace = true # a comment
inline = { workspace = true, features = ["a"] }
alias = { package = "real-name", version = "1" }
optional = { workspace = true, optional = true }
"quoted" = "2"

[dependencies.table-form]
version = "1"
features = [
    "multi",
    "line",
]

[target.'cfg(unix)'.dev-dependencies]
unix-only = "1"

[target."x86_64-unknown-linux-gnu".build-dependencies]
builder = "1"

[dev-dependencies]
top = { path = ".", features = ["testing"] }

[[bench]]
name = "not-a-dependency"
harness = false
"#,
        );
        assert_eq!(m.package.as_deref(), Some("top"));
        let got: Vec<(&str, Kind)> = m.deps.iter().map(|d| (d.name.as_str(), d.kind)).collect();
        let mut want = vec![
            ("plain", Kind::Normal),
            ("dotted", Kind::Normal),
            ("inline", Kind::Normal),
            ("real-name", Kind::Normal),
            ("optional", Kind::Normal),
            ("quoted", Kind::Normal),
            ("table-form", Kind::Normal),
            ("unix-only", Kind::Dev),
            ("builder", Kind::Build),
            ("top", Kind::Dev),
        ];
        want.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
        let mut got_sorted = got.clone();
        got_sorted.sort_by(|a, b| (a.0, a.1).cmp(&(b.0, b.1)));
        assert_eq!(got_sorted, want);
    }

    #[test]
    fn a_layered_workspace_passes() {
        let ms = [
            manifest("low", ""),
            manifest("mid", "[dependencies]\nlow.workspace = true\n"),
            manifest(
                "high",
                "[dependencies]\nmid.workspace = true\n[dev-dependencies]\nlow = \"1\"\nhigh = { path = \".\", features = [\"testing\"] }\n",
            ),
        ];
        let o = order(&["low", "mid", "high"]);
        assert_eq!(layering_violations(&o, &ms), Vec::<String>::new());
        assert_eq!(circles(&ms), Vec::<String>::new());
    }

    #[test]
    fn an_upward_edge_fails() {
        // `low` uses `high` in its tests: a dev-dependency that points up the list.
        let ms = [
            manifest("low", "[dev-dependencies]\nhigh.workspace = true\n"),
            manifest("high", "[dependencies]\nserde = \"1\"\n"),
        ];
        let bad = layering_violations(&order(&["low", "high"]), &ms);
        assert_eq!(
            bad,
            ["low depends on high (Dev), which the code map lists after it"]
        );
        // A normal dependency too, through a `[dependencies.NAME]` table and a rename.
        let ms = [
            manifest("low", "[dependencies.h]\npackage = \"high\"\nversion = \"1\"\n"),
            manifest("high", ""),
        ];
        let bad = layering_violations(&order(&["low", "high"]), &ms);
        assert_eq!(
            bad,
            ["low depends on high (Normal), which the code map lists after it"]
        );
    }

    #[test]
    fn a_circle_fails() {
        // The old mrqp-dynamics <-> mrqp-urdf shape: a normal edge one way, a dev edge back.
        let ms = [
            manifest("dynamics", "[dev-dependencies]\nurdf.workspace = true\n"),
            manifest("urdf", "[dependencies]\ndynamics.workspace = true\n"),
            manifest("other", "[dependencies]\nurdf.workspace = true\n"),
        ];
        assert_eq!(circles(&ms), ["dynamics -> urdf -> dynamics"]);
        assert!(!layering_violations(&order(&["dynamics", "urdf", "other"]), &ms).is_empty());
        // A longer circle, reported once.
        let ms = [
            manifest("a", "[dependencies]\nb = \"1\"\n"),
            manifest("b", "[build-dependencies]\nc = \"1\"\n"),
            manifest("c", "[dev-dependencies]\na = \"1\"\n"),
        ];
        assert_eq!(circles(&ms), ["a -> b -> c -> a"]);
    }

    #[test]
    fn a_crate_missing_from_the_code_map_or_depending_on_itself_fails() {
        let ms = [
            manifest("listed", ""),
            manifest("unlisted", "[dependencies]\nlisted = \"1\"\n"),
        ];
        assert_eq!(
            layering_violations(&order(&["listed"]), &ms),
            ["unlisted is not in the code map of docs/ARCHITECTURE.md"]
        );
        let ms = [manifest("selfish", "[build-dependencies]\nselfish = \"1\"\n")];
        assert_eq!(
            layering_violations(&order(&["selfish"]), &ms),
            ["selfish depends on itself (Build)"]
        );
        assert_eq!(circles(&ms), ["selfish -> selfish"]);
    }

    #[test]
    fn the_code_map_is_read_in_order_from_its_section_only() {
        let doc = "# A\n- `not-this`: before\n## Code map\nText.\n\n- `first`: x\n  more `text`\n- `second` (note): y\n\n## Invariants\n- `nor-this`\n";
        assert_eq!(code_map(doc), order(&["first", "second"]));
    }
}
