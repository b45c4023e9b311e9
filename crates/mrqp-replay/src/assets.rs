//! The files the page inlines: three.js (its ES modules, imports rewritten to bare names that the page's
//! import map resolves), the robot's URDF, its meshes and their textures.
//!
//! **three.js** comes from the model cache's `web/three/` folder that `cargo xtask models` fills from the
//! npm registry (pinned and checked in `models/registry.json`), with a `manifest.json`:
//! `{"package": "three", "version": "...", "licence": "MIT", "files": {"<path in the package>": "<sha256>"}}`.
//! Each bundled module keeps its text (licence headers included) except its relative imports: `from
//! './x.js'` becomes `from 'three/<path of x.js in the package>'`. Only the top-level import and export
//! lines are rewritten (three.js writes them at the start of a line); a relative import left anywhere else
//! is an error, so a new version that imports differently is refused, not half-bundled.
//!
//! **Meshes** are resolved next to the URDF: `package://<pkg>/.../meshes/<sub/path>` is `<urdf
//! folder>/meshes/<sub/path>`, the path below the first `meshes/` folder kept (how `cargo xtask models`
//! lays out the packages: JVRC-1's meshes directly in `meshes/`, TALOS's in `meshes/v2/`, `meshes/torso/`,
//! ...; two different TALOS files are both named `base_link.STL`, so a mesh is known by that path, never
//! by its base name). The images a COLLADA file names in `<init_from>` are looked up in the mesh's folder.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::ReplayError;

/// The module entry points of the page (`three/<path>` names of the package's files).
pub(crate) const ENTRY_MODULES: [&str; 4] = [
    "build/three.module.js",
    "examples/jsm/controls/OrbitControls.js",
    "examples/jsm/loaders/ColladaLoader.js",
    "examples/jsm/loaders/STLLoader.js",
];

/// three.js's `manifest.json`, written by `cargo xtask models`.
#[derive(Debug, Deserialize)]
pub(crate) struct Manifest {
    /// npm package name.
    pub package: String,
    /// Version.
    pub version: String,
    /// Licence (SPDX).
    pub licence: String,
    /// The unpacked files, path in the package → sha256.
    pub files: BTreeMap<String, String>,
}

/// One bundled ES module.
#[derive(Debug)]
pub(crate) struct Module {
    /// Its import-map name, `three/<path in the package>`.
    pub name: String,
    /// Its text, imports rewritten.
    pub text: String,
}

/// three.js, ready to inline.
#[derive(Debug)]
pub(crate) struct Library {
    pub manifest: Manifest,
    pub licence_text: String,
    pub modules: Vec<Module>,
}

fn read_text(what: &str, path: &Path) -> Result<String, ReplayError> {
    std::fs::read_to_string(path).map_err(|e| ReplayError::asset(what, path, e))
}

/// `from` resolved against the folder of `module` (both package paths); `None` if it leaves the package.
fn resolve(module: &str, spec: &str) -> Option<String> {
    let mut parts: Vec<&str> = module.split('/').collect();
    parts.pop();
    for p in spec.split('/') {
        match p {
            "." => {}
            ".." => {
                parts.pop()?;
            }
            p => parts.push(p),
        }
    }
    Some(parts.join("/"))
}

/// The import specifier of a top-level import/export line, with its byte range in the line.
fn specifier(line: &str) -> Option<(usize, usize)> {
    let t = line.trim_end();
    let starts = t.starts_with("import ") || t.starts_with("import{") || t.starts_with("export ");
    let closes = t.starts_with('}');
    if !(starts || closes) {
        return None;
    }
    let body = t.trim_end_matches(';').trim_end();
    let quote = body.chars().last().filter(|c| *c == '\'' || *c == '"')?;
    let end = body.len() - 1;
    let start = body[..end].rfind(quote)? + 1;
    let before = body[..start - 1].trim_end();
    (before.ends_with("from") || before == "import").then_some((start, end))
}

/// Rewrites the relative imports of `module` (a package path) to `three/<path>` names; returns the text
/// and the package paths it imports.
fn rewrite(module: &str, text: &str) -> Result<(String, Vec<String>), String> {
    let mut out = String::with_capacity(text.len() + 256);
    let mut deps = Vec::new();
    for line in text.split_inclusive('\n') {
        if let Some((a, b)) = specifier(line) {
            let spec = &line[a..b];
            if spec.starts_with("./") || spec.starts_with("../") {
                let path = resolve(module, spec)
                    .ok_or_else(|| format!("{module} imports {spec}, outside the package"))?;
                out.push_str(&line[..a]);
                out.push_str("three/");
                out.push_str(&path);
                out.push_str(&line[b..]);
                deps.push(path);
                continue;
            } else if spec != "three" {
                return Err(format!(
                    "{module} imports {spec:?}, which the page does not bundle"
                ));
            }
        }
        out.push_str(line);
    }
    // A dynamic import of a relative path would escape the import map.
    for bad in ["import('.", "import(\"."] {
        if let Some(i) = out.find(bad) {
            let line = out[..i].matches('\n').count() + 1;
            return Err(format!(
                "{module} line {line}: a dynamic import the page cannot bundle ({bad}...)"
            ));
        }
    }
    Ok((out, deps))
}

impl Library {
    /// Reads three.js from `dir` (the `web/three` folder of the model cache): the entry modules and every
    /// module they import.
    pub fn load(dir: &Path) -> Result<Library, ReplayError> {
        let mpath = dir.join("manifest.json");
        let manifest: Manifest = serde_json::from_str(&read_text("three.js manifest", &mpath)?)
            .map_err(|e| ReplayError::asset("three.js manifest", &mpath, e))?;
        let licence_path = dir.join("LICENSE");
        let licence_text = read_text("three.js licence", &licence_path)?;
        let mut modules = Vec::new();
        let mut todo: Vec<String> = ENTRY_MODULES.iter().map(|s| s.to_string()).collect();
        let mut seen = BTreeSet::new();
        while let Some(path) = todo.pop() {
            if !seen.insert(path.clone()) {
                continue;
            }
            let file = dir.join(&path);
            if !manifest.files.contains_key(&path) {
                return Err(ReplayError::asset(
                    "three.js module",
                    &file,
                    "not listed in the manifest",
                ));
            }
            let text = read_text("three.js module", &file)?;
            if text.contains("</script") {
                return Err(ReplayError::asset(
                    "three.js module",
                    &file,
                    "contains `</script`, which cannot be inlined",
                ));
            }
            let (text, deps) =
                rewrite(&path, &text).map_err(|e| ReplayError::asset("three.js module", &file, e))?;
            todo.extend(deps);
            modules.push(Module {
                name: format!("three/{path}"),
                text,
            });
        }
        modules.sort_by(|a, b| a.name.cmp(&b.name));
        Ok(Library {
            manifest,
            licence_text,
            modules,
        })
    }
}

/// What the page needs of a URDF: the links that carry visuals and the mesh files.
#[derive(Debug, Default, PartialEq)]
pub(crate) struct UrdfVisuals {
    /// Links with at least one `<visual>`, in file order.
    pub links: Vec<String>,
    /// The meshes of the visuals, as paths below `meshes/` ([`mesh_key`] of every `<mesh filename>`),
    /// sorted.
    pub meshes: Vec<String>,
}

fn attr<'t>(tag: &'t str, name: &str) -> Option<&'t str> {
    for q in ['"', '\''] {
        let key = format!("{name}={q}");
        if let Some(i) = tag.find(&key) {
            let rest = &tag[i + key.len()..];
            return rest.find(q).map(|j| &rest[..j]);
        }
    }
    None
}

/// Scans a URDF for its visual links and meshes. The page parses the URDF itself (the browser's XML
/// parser) for the visuals' origins and materials; this only chooses which links to track and which files
/// to inline.
pub(crate) fn urdf_visuals(urdf: &str) -> UrdfVisuals {
    let mut v = UrdfVisuals::default();
    let mut meshes = BTreeSet::new();
    for chunk in urdf.split("<link").skip(1) {
        let tag_end = chunk.find('>').unwrap_or(chunk.len());
        let Some(name) = attr(&chunk[..tag_end], "name") else {
            continue;
        };
        let body = if chunk[..tag_end].ends_with('/') {
            ""
        } else {
            chunk.split("</link>").next().unwrap_or("")
        };
        let mut has_visual = false;
        for visual in body.split("<visual").skip(1) {
            let visual = visual.split("</visual>").next().unwrap_or("");
            has_visual = true;
            for mesh in visual.split("<mesh").skip(1) {
                if let Some(f) = attr(&mesh[..mesh.find('>').unwrap_or(mesh.len())], "filename") {
                    meshes.insert(mesh_key(f).to_string());
                }
            }
        }
        if has_visual {
            v.links.push(name.to_string());
        }
    }
    v.meshes = meshes.into_iter().collect();
    v
}

/// The path of a URDF mesh below its `meshes/` folder: what follows the first `/meshes/` of `filename`
/// (`package://example-robot-data/robots/talos_data/meshes/torso/base_link.STL` → `torso/base_link.STL`,
/// `package://jvrc_description/meshes/WAIST_LINK0.dae` → `WAIST_LINK0.dae`); a name without a `meshes/`
/// folder keeps its last component. The page computes the same key (`meshKey` in `web/replay.js`).
pub(crate) fn mesh_key(filename: &str) -> &str {
    match filename.find("/meshes/") {
        Some(i) => &filename[i + "/meshes/".len()..],
        None => filename
            .strip_prefix("meshes/")
            .unwrap_or_else(|| filename.rsplit('/').next().unwrap_or(filename)),
    }
}

/// The image files a COLLADA document names (`<init_from>` of its `<image>`s).
pub(crate) fn collada_images(dae: &str) -> Vec<String> {
    let mut out = BTreeSet::new();
    for part in dae.split("<init_from>").skip(1) {
        let name = part.split("</init_from>").next().unwrap_or("").trim();
        let lower = name.to_ascii_lowercase();
        if [".jpg", ".jpeg", ".png"].iter().any(|e| lower.ends_with(e)) {
            out.insert(name.rsplit('/').next().unwrap_or(name).to_string());
        }
    }
    out.into_iter().collect()
}

/// The mesh folder of a URDF (see the module documentation).
pub(crate) fn mesh_dir(urdf: &Path) -> PathBuf {
    urdf.parent().unwrap_or(Path::new(".")).join("meshes")
}

/// The `web` folder of the model cache: `explicit`, else `$MRQP_MODEL_CACHE/web`, else the `web` folder
/// beside the robot URDF's model folder (`<cache>/jvrc1/jvrc1.urdf` → `<cache>/web`), else
/// `$HOME/.cache/mrqp/models/web`. The first that holds `three/manifest.json` wins; if none does, the
/// first candidate is returned (and the error names it).
pub fn web_dir(explicit: Option<&Path>, robot_urdf: &Path) -> PathBuf {
    if let Some(p) = explicit {
        return p.to_path_buf();
    }
    let mut candidates = Vec::new();
    if let Some(c) = std::env::var_os("MRQP_MODEL_CACHE").filter(|p| !p.is_empty()) {
        candidates.push(PathBuf::from(c).join("web"));
    }
    if let Some(cache) = robot_urdf.parent().and_then(Path::parent) {
        candidates.push(cache.join("web"));
    }
    if let Some(h) = std::env::var_os("HOME").filter(|p| !p.is_empty()) {
        candidates.push(PathBuf::from(h).join(".cache/mrqp/models/web"));
    }
    candidates
        .iter()
        .find(|c| c.join("three").join("manifest.json").is_file())
        .or(candidates.first())
        .cloned()
        .unwrap_or_else(|| PathBuf::from("web"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_imports_become_package_names() {
        let text = "/**\n * @three_import import { X } from 'three/addons/X.js';\n */\nimport {\n\tA\n} from 'three';\n\nimport { T } from '../loaders/TGALoader.js';\nimport { P } from './collada/ColladaParser.js';\nexport { Q } from \"./q.js\";\nconst s = 'from';\n";
        let (out, deps) = rewrite("examples/jsm/loaders/ColladaLoader.js", text).unwrap();
        assert!(out.contains("import { T } from 'three/examples/jsm/loaders/TGALoader.js';"));
        assert!(out.contains("import { P } from 'three/examples/jsm/loaders/collada/ColladaParser.js';"));
        assert!(out.contains("export { Q } from \"three/examples/jsm/loaders/q.js\";"));
        assert!(out.contains("} from 'three';"));
        assert!(
            out.contains("@three_import import { X } from 'three/addons/X.js';"),
            "comments stay"
        );
        assert_eq!(
            deps,
            [
                "examples/jsm/loaders/TGALoader.js",
                "examples/jsm/loaders/collada/ColladaParser.js",
                "examples/jsm/loaders/q.js"
            ]
        );
        assert_eq!(
            rewrite("build/three.module.js", "import { a } from './three.core.js';\n")
                .unwrap()
                .1,
            ["build/three.core.js"]
        );
    }

    #[test]
    fn imports_the_page_cannot_bundle_are_refused() {
        let e = rewrite("a/b.js", "import { x } from 'lodash';\n").unwrap_err();
        assert!(e.contains("lodash"), "{e}");
        let e = rewrite("a/b.js", "  const m = await import('./lazy.js');\n").unwrap_err();
        assert!(e.contains("line 1"), "{e}");
        let e = rewrite("a.js", "import { x } from '../../up.js';\n").unwrap_err();
        assert!(e.contains("outside the package"), "{e}");
    }

    #[test]
    fn urdf_scan_finds_visual_links_and_meshes() {
        let urdf = r#"<robot name="r"><link name="base_link"/>
  <link name="A"><visual><origin xyz="0 0 0"/><geometry><mesh filename="package://p/meshes/A.dae"/></geometry></visual>
  <collision><geometry><mesh filename="package://p/meshes/A_col.stl"/></geometry></collision></link>
  <link name='B'><inertial/></link>
  <link name="C"><visual><geometry><box size="1 1 1"/></geometry></visual></link></robot>"#;
        let v = urdf_visuals(urdf);
        assert_eq!(v.links, ["A", "C"]);
        assert_eq!(v.meshes, ["A.dae"]);
    }

    #[test]
    fn meshes_are_known_by_their_path_below_meshes() {
        let urdf = r#"<robot name="t">
  <link name="torso"><visual><geometry><mesh filename="package://example-robot-data/robots/talos_data/meshes/torso/base_link.STL"/></geometry></visual></link>
  <link name="gripper"><visual><geometry><mesh filename="package://example-robot-data/robots/talos_data/meshes/gripper/base_link.STL" scale="1 1 1"/></geometry></visual></link>
  <link name="j"><visual><geometry><mesh filename="package://jvrc_description/meshes/WAIST_LINK0.dae"/></geometry></visual></link></robot>"#;
        let v = urdf_visuals(urdf);
        assert_eq!(
            v.meshes,
            ["WAIST_LINK0.dae", "gripper/base_link.STL", "torso/base_link.STL"]
        );
        assert_eq!(mesh_key("meshes/a/b.stl"), "a/b.stl");
        assert_eq!(mesh_key("file:///x/y/z.stl"), "z.stl");
    }

    #[test]
    fn collada_images_are_the_named_pictures() {
        let dae = "<image id='a'><init_from>Map30.jpg</init_from></image><surface><init_from>Map30_jpg</init_from></surface><image><init_from>../t/x.PNG</init_from></image>";
        assert_eq!(collada_images(dae), ["Map30.jpg", "x.PNG"]);
    }
}
