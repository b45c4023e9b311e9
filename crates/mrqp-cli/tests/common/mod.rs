//! What the command-line tests share: the `mrqp` binary, its standard error, a summary's values.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions
#![allow(dead_code)] // each test file uses a part

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace's root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `mrqp <args>`, its output.
pub fn mrqp<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mrqp"))
        .args(args)
        .output()
        .unwrap()
}

/// The standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `DIR/summary.json`'s values as (key path, JSON text), without the wall-clock ones (step times in µs,
/// real-time factors), the file lists, the output paths, and the top-level keys `skip` (e.g. `.notes`).
pub fn summary_values(dir: &Path, skip: &[&str]) -> Vec<(String, String)> {
    fn walk(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, x) in m {
                    walk(&format!("{prefix}.{k}"), x, out);
                }
            }
            x => out.push((prefix.to_string(), x.to_string())),
        }
    }
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let mut out = Vec::new();
    walk("", &serde_json::from_str(&text).unwrap(), &mut out);
    out.retain(|(k, _)| {
        !(k.contains("_us")
            || k.contains("real_time")
            || k.contains("files")
            || k.contains("out")
            || skip.contains(&k.as_str()))
    });
    out
}
