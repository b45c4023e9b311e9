//! The cache lookup on cache folders written here: each error case, and a good entry.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::path::PathBuf;

use mrqp_models::{ModelCacheError, urdf_path_in};

/// A fresh cache folder with `index` as its `index.json` (none when `None`).
fn cache(tag: &str, index: Option<&str>) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("mrqp-models-test-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("jvrc1")).unwrap();
    if let Some(text) = index {
        std::fs::write(dir.join("index.json"), text).unwrap();
    }
    dir
}

const INDEX: &str = r#"{"models": {"jvrc1": {"file": "jvrc1/jvrc1.urdf"}, "g1": {"file": "g1/g1.urdf"}}}"#;

#[test]
fn a_listed_model_with_its_file_is_found() {
    let dir = cache("ok", Some(INDEX));
    std::fs::write(dir.join("jvrc1/jvrc1.urdf"), "<robot/>").unwrap();
    assert_eq!(urdf_path_in(&dir, "jvrc1").unwrap(), dir.join("jvrc1/jvrc1.urdf"));
}

#[test]
fn each_failure_is_its_own_error_and_says_how_to_fix_it() {
    let none = cache("none", None);
    let e = urdf_path_in(&none, "jvrc1").unwrap_err();
    assert!(matches!(e, ModelCacheError::IndexUnreadable { .. }), "{e}");
    assert!(e.to_string().contains("cargo xtask models") && e.to_string().contains("MRQP_MODEL_CACHE"));

    let bad = cache("bad", Some("{not json"));
    assert!(matches!(
        urdf_path_in(&bad, "jvrc1"),
        Err(ModelCacheError::IndexInvalid { .. })
    ));
    let no_models = cache("nomodels", Some("{}"));
    assert!(matches!(
        urdf_path_in(&no_models, "jvrc1"),
        Err(ModelCacheError::IndexInvalid { .. })
    ));
    let no_file = cache("nofile", Some(r#"{"models": {"jvrc1": {}}}"#));
    let e = urdf_path_in(&no_file, "jvrc1").unwrap_err();
    assert!(e.to_string().contains("entry `jvrc1` has no `file`"), "{e}");

    let dir = cache("unknown", Some(INDEX));
    match urdf_path_in(&dir, "talos").unwrap_err() {
        ModelCacheError::UnknownModel { name, known, .. } => {
            assert_eq!(name, "talos");
            assert_eq!(known, ["g1", "jvrc1"]);
        }
        e => panic!("{e}"),
    }
    // Listed, but its URDF was never written.
    let e = urdf_path_in(&dir, "g1").unwrap_err();
    assert!(matches!(e, ModelCacheError::FileMissing { .. }), "{e}");
    assert!(e.to_string().contains("g1.urdf"), "{e}");
}
