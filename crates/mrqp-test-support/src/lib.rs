//! Helpers for tests: where the robot models fetched by `cargo xtask models` are, how to read the
//! Pinocchio golden fixtures `fixtures/dynamics/<case>.json` (format in `fixtures/dynamics/README.md`), the
//! seeded generator of every test and benchmark ([`SplitMix64`]) and the counting allocator of the
//! allocation and memory tests ([`alloc::Counting`]).
//!
//! This crate depends only on `mrqp-models` (the cache lookup; it knows the files, not the dynamics), so
//! every crate's tests can use it, and the `testing` features of the library crates build their sample
//! generators on its [`SplitMix64`].

pub mod alloc;
pub mod rng;

pub use rng::SplitMix64;

use std::path::{Path, PathBuf};

use serde_json::Value;

/// The command that fills the model cache.
pub use mrqp_models::FETCH_COMMAND;

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    // CARGO_MANIFEST_DIR is <root>/crates/mrqp-test-support.
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().and_then(Path::parent).unwrap_or(here).to_path_buf()
}

/// The folder of the golden dynamics fixtures, `<root>/fixtures/dynamics`.
pub fn golden_dir() -> PathBuf {
    workspace_root().join("fixtures").join("dynamics")
}

/// The model cache: `$MRQP_MODEL_CACHE` if set, else `$HOME/.cache/mrqp/models` (as `cargo xtask models`);
/// [`mrqp_models::cache_dir`].
pub fn model_cache_dir() -> PathBuf {
    mrqp_models::cache_dir()
}

/// The URDF of a cached model (`jvrc1`, `talos`, `talos_full`, `g1`, `icub`, `romeo`, `human`), through
/// [`mrqp_models::urdf_path`].
///
/// The error says which file is missing and to run `cargo xtask models`.
pub fn model_urdf_path(name: &str) -> Result<PathBuf, String> {
    model_urdf_path_in(&model_cache_dir(), name)
}

/// [`model_urdf_path`] in an explicit cache folder.
pub fn model_urdf_path_in(cache: &Path, name: &str) -> Result<PathBuf, String> {
    mrqp_models::urdf_path_in(cache, name).map_err(|e| e.to_string())
}

/// The path of a golden fixture, `fixtures/dynamics/<name>.json`.
pub fn golden_path(name: &str) -> PathBuf {
    golden_dir().join(format!("{name}.json"))
}

/// The names of all golden fixtures (file stems, sorted).
pub fn golden_names() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(golden_dir())
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            e.file_name()
                .to_str()
                .and_then(|n| n.strip_suffix(".json"))
                .map(str::to_string)
        })
        .collect();
    names.sort();
    names
}

/// Reads a golden fixture; the error names the file.
pub fn try_load_golden(name: &str) -> Result<Value, String> {
    let path = golden_path(name);
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "golden fixture {} cannot be read ({e}); see fixtures/dynamics/README.md",
            path.display()
        )
    })?;
    serde_json::from_str(&text)
        .map_err(|e| format!("golden fixture {} is not valid JSON: {e}", path.display()))
}

/// Reads the golden fixture `fixtures/dynamics/<name>.json`; panics with the file name when it cannot.
pub fn load_golden(name: &str) -> Value {
    match try_load_golden(name) {
        Ok(v) => v,
        Err(e) => panic!("{e}"),
    }
}

/// A dense matrix of a fixture, `{"rows", "cols", "data"}` with `data` row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Matrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// Entries, row-major.
    pub data: Vec<f64>,
}

impl Matrix {
    /// Parses `{"rows", "cols", "data"}`; `None` when the shape does not match the data.
    pub fn from_json(v: &Value) -> Option<Matrix> {
        let rows = usize::try_from(v.get("rows")?.as_u64()?).ok()?;
        let cols = usize::try_from(v.get("cols")?.as_u64()?).ok()?;
        let data = f64_vec(v.get("data")?)?;
        (data.len() == rows * cols).then_some(Matrix { rows, cols, data })
    }
    /// Entry `(r, c)`.
    pub fn get(&self, r: usize, c: usize) -> f64 {
        self.data[r * self.cols + c]
    }
}

/// A placement of a fixture, `{"translation": [3], "rotation": [9, row-major]}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Translation.
    pub translation: [f64; 3],
    /// Rotation matrix, row-major.
    pub rotation: [f64; 9],
}

impl Placement {
    /// Parses `{"translation", "rotation"}`.
    pub fn from_json(v: &Value) -> Option<Placement> {
        Some(Placement {
            translation: f64_vec(v.get("translation")?)?.try_into().ok()?,
            rotation: f64_vec(v.get("rotation")?)?.try_into().ok()?,
        })
    }
}

/// A JSON array of numbers as `Vec<f64>`; `None` if any element is not a number.
pub fn f64_vec(v: &Value) -> Option<Vec<f64>> {
    v.as_array()?.iter().map(Value::as_f64).collect()
}

/// True for the values Pinocchio uses for "no limit" (`±f64::MAX`, written as `±1.7976931348623157e308`).
pub fn is_unbounded(x: f64) -> bool {
    x.abs() >= f64::MAX
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workspace_root_holds_the_manifest_and_the_fixtures() {
        assert!(workspace_root().join("Cargo.toml").is_file());
        assert!(workspace_root().join("models").join("registry.json").is_file());
        assert!(golden_dir().is_dir());
    }

    #[test]
    fn every_golden_loads_and_has_the_documented_sections() {
        let names = golden_names();
        for expected in [
            "jvrc1",
            "random_tree_0",
            "random_tree_1",
            "random_spherical_human",
        ] {
            assert!(
                names.iter().any(|n| n == expected),
                "missing golden {expected}: {names:?}"
            );
        }
        for name in &names {
            let g = load_golden(name);
            let model = &g["model"];
            let nv = model["nv"].as_u64().unwrap() as usize;
            let njoints = model["njoints"].as_u64().unwrap() as usize;
            assert_eq!(model["joint_names"].as_array().unwrap().len(), njoints, "{name}");
            assert_eq!(model["joint_names"][0], "universe", "{name}");
            assert_eq!(g["provenance"]["pinocchio"], "4.1.0", "{name}");
            let states = g["states"].as_array().unwrap();
            assert_eq!(states.len(), 4, "{name}");
            for s in states {
                let r = &s["results"];
                let m = Matrix::from_json(&r["crba"]).unwrap();
                assert_eq!((m.rows, m.cols), (nv, nv), "{name}");
                assert_eq!(m.get(0, nv - 1), m.get(nv - 1, 0), "{name}: crba is symmetric");
                assert!(
                    r.get("aba").is_some() != r.get("aba_skipped").is_some(),
                    "{name}: aba xor aba_skipped"
                );
                let j = Matrix::from_json(&r["joint_jacobians"]).unwrap();
                assert_eq!((j.rows, j.cols), (6, nv), "{name}");
                assert_eq!(
                    r["joint_placements"].as_array().unwrap().len(),
                    njoints - 1,
                    "{name}"
                );
                for f in g["jacobian_frames"].as_array().unwrap() {
                    let f = f.as_str().unwrap();
                    assert!(
                        Placement::from_json(&r["frame_placements"][f]).is_some(),
                        "{name}: {f}"
                    );
                    assert_eq!(f64_vec(&r["frame_drift_lwa"][f]).unwrap().len(), 6, "{name}: {f}");
                }
            }
        }
    }

    #[test]
    fn the_random_trees_carry_their_spec() {
        let g = load_golden("random_tree_1");
        assert_eq!(g["tree"]["root_joint"], "fixed");
        assert_eq!(g["provenance"]["source"]["tree"], "random");
        let human = load_golden("random_spherical_human");
        let joints = human["tree"]["joints"].as_array().unwrap();
        assert_eq!(joints.len(), 22);
        assert!(joints.iter().all(|j| j["type"] == "spherical"));
        assert_eq!(human["model"]["nv"], 6 + 3 * 22);
    }

    #[test]
    fn a_missing_golden_names_the_file() {
        let e = try_load_golden("no_such_case").unwrap_err();
        assert!(e.contains("no_such_case.json"), "{e}");
    }

    #[test]
    fn model_lookup_errors_say_how_to_fetch() {
        let dir = std::env::temp_dir().join(format!("mrqp-test-support-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("jvrc1")).unwrap();
        let e = model_urdf_path_in(&dir, "jvrc1").unwrap_err();
        assert!(
            e.contains("cargo xtask models") && e.contains("index.json"),
            "{e}"
        );

        let index = r#"{"models": {"jvrc1": {"file": "jvrc1/jvrc1.urdf"}}}"#;
        std::fs::write(dir.join("index.json"), index).unwrap();
        let e = model_urdf_path_in(&dir, "jvrc1").unwrap_err();
        assert!(
            e.contains("jvrc1.urdf is missing") && e.contains("cargo xtask models"),
            "{e}"
        );
        let e = model_urdf_path_in(&dir, "talos").unwrap_err();
        assert!(
            e.contains("`talos` is not in") && e.contains("known: jvrc1"),
            "{e}"
        );

        std::fs::write(dir.join("jvrc1").join("jvrc1.urdf"), "<robot/>").unwrap();
        assert_eq!(
            model_urdf_path_in(&dir, "jvrc1").unwrap(),
            dir.join("jvrc1").join("jvrc1.urdf")
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn matrices_and_placements_parse_and_check_shapes() {
        let m: Value = serde_json::from_str(r#"{"rows": 2, "cols": 3, "data": [1, 2, 3, 4, 5, 6]}"#).unwrap();
        let m = Matrix::from_json(&m).unwrap();
        assert_eq!(m.get(1, 0), 4.0);
        let bad: Value = serde_json::from_str(r#"{"rows": 2, "cols": 2, "data": [1, 2, 3]}"#).unwrap();
        assert!(Matrix::from_json(&bad).is_none());
        let p: Value =
            serde_json::from_str(r#"{"translation": [1, 2, 3], "rotation": [1, 0, 0, 0, 1, 0, 0, 0, 1]}"#)
                .unwrap();
        assert_eq!(Placement::from_json(&p).unwrap().translation, [1.0, 2.0, 3.0]);
        let lim: Value =
            serde_json::from_str("[1.7976931348623157e308, -1.7976931348623157e308, 3.0]").unwrap();
        let lim = f64_vec(&lim).unwrap();
        assert!(is_unbounded(lim[0]) && is_unbounded(lim[1]) && !is_unbounded(lim[2]));
    }
}
