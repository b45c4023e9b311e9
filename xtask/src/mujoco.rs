//! The MuJoCo library: fetched from the Python package registry (the `mujoco` wheel pinned under
//! `libraries` in `models/registry.json`), checked by sha256, cached beside the model wheels, and copied to
//! `<workspace>/target/mujoco-<version>/lib/libmujoco.so`, the folder `.cargo/config.toml` gives mujoco-rs's
//! build script as `MUJOCO_DYNAMIC_LINK_DIR`.
//!
//! Why inside `target/`: Cargo adds a build script's link-search folders to the dynamic-library path of
//! `cargo run` and `cargo test` only when they are inside the target folder, so tests and the command line
//! find the library without `LD_LIBRARY_PATH` set by hand. Commands that xtask starts get both variables
//! explicitly as well ([`env`]).

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};
use serde::Deserialize;

use crate::models::{Cached, Listing, cached, python, sha256_hex};
use crate::write_atomic;

/// One native library shipped in a wheel (`libraries` in `models/registry.json`).
#[derive(Debug, Deserialize)]
pub struct Library {
    /// Package name on the registry.
    pub package: String,
    /// Pinned version.
    pub version: String,
    /// Wheel file name.
    pub wheel: String,
    /// sha256 of the wheel.
    pub sha256: String,
    /// Extra `pip download` arguments that pin the wheel's platform tags.
    #[serde(default)]
    pub pip_args: Vec<String>,
    /// Licence.
    pub licence: String,
    /// Path of the library inside the wheel.
    pub file: String,
    /// sha256 of the library file.
    pub file_sha256: String,
}

#[derive(Debug, Deserialize)]
struct Libraries {
    #[serde(default)]
    libraries: Vec<Library>,
}

/// The MuJoCo entry of the registry.
pub fn library(root: &Path) -> Result<Library> {
    let path = root.join("models").join("registry.json");
    let text = fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let libs: Libraries =
        serde_json::from_str(&text).with_context(|| format!("{}: the `libraries` list", path.display()))?;
    libs.libraries
        .into_iter()
        .find(|l| l.package == "mujoco")
        .with_context(|| format!("{} lists no `mujoco` library", path.display()))
}

/// The folder holding `libmujoco.so` for the linker and the loader.
pub fn link_dir(root: &Path, lib: &Library) -> PathBuf {
    root.join("target")
        .join(format!("mujoco-{}", lib.version))
        .join("lib")
}

/// Fetches (if needed), checks and installs the MuJoCo library; returns the link folder.
///
/// Each failing step says which one it is: the download, the wheel's checksum, the library inside the
/// wheel, the copy.
pub fn run(root: &Path, cache: &Path, listing: Listing) -> Result<PathBuf> {
    let lib = library(root)?;
    let dir = link_dir(root, &lib);
    install(&lib, cache, &dir, listing)?;
    Ok(dir)
}

/// Fetches (if needed) the wheel of `lib` into `<cache>/wheels`, checks it and installs the library in `dir`.
pub fn install(lib: &Library, cache: &Path, dir: &Path, listing: Listing) -> Result<()> {
    let wheels = cache.join("wheels");
    fs::create_dir_all(&wheels).with_context(|| format!("creating {}", wheels.display()))?;
    let wheel = wheels.join(&lib.wheel);
    let state = cached(&wheel, &lib.sha256)?;
    if state == Cached::Good {
        listing.detail(format!(
            "  wheel {} {}: cached, sha256 ok",
            lib.package, lib.version
        ));
    } else {
        if let Cached::Bad(_) = state {
            fs::remove_file(&wheel).with_context(|| format!("removing the damaged {}", wheel.display()))?;
        }
        let py = python();
        let spec = format!("{}=={}", lib.package, lib.version);
        println!(
            "  {py} -m pip download --no-deps --only-binary=:all: {} -d {} {spec}",
            lib.pip_args.join(" "),
            wheels.display()
        );
        let status = Command::new(&py)
            .args(["-m", "pip", "download", "--no-deps", "--only-binary=:all:"])
            .args(&lib.pip_args)
            .arg("-d")
            .arg(&wheels)
            .arg(&spec)
            .status()
            .with_context(|| {
                format!("MuJoCo download: running `{py} -m pip` (is Python 3 with pip installed?)")
            })?;
        if !status.success() {
            bail!(
                "MuJoCo download: `{py} -m pip download {spec}` failed ({status}); the physics simulation \
                 needs the {} wheel from the Python package registry",
                lib.wheel
            );
        }
        match cached(&wheel, &lib.sha256)? {
            Cached::Good => {}
            Cached::Missing => bail!(
                "MuJoCo download: pip finished but {} is not in {}; check `wheel` in models/registry.json",
                lib.wheel,
                wheels.display()
            ),
            Cached::Bad(got) => {
                let _ = fs::remove_file(&wheel);
                bail!(
                    "MuJoCo download: the wheel {} has sha256 {got}, expected {}; it was removed",
                    lib.wheel,
                    lib.sha256
                );
            }
        }
        println!("  wheel {} {}: downloaded, sha256 ok", lib.package, lib.version);
    }

    let soname = lib.file.rsplit('/').next().unwrap_or("libmujoco.so");
    let target = dir.join(soname);
    let link = dir.join("libmujoco.so");
    if cached(&target, &lib.file_sha256)? == Cached::Good && link.exists() {
        listing.detail(format!(
            "  mujoco {} ({}): {} ready",
            lib.version,
            lib.licence,
            dir.display()
        ));
        return Ok(());
    }
    let f = fs::File::open(&wheel).with_context(|| format!("MuJoCo unpack: opening {}", wheel.display()))?;
    let mut za = zip::ZipArchive::new(f)
        .with_context(|| format!("MuJoCo unpack: {} is not a valid zip file", wheel.display()))?;
    let mut entry = za
        .by_name(&lib.file)
        .with_context(|| format!("MuJoCo unpack: {} has no file {}", lib.wheel, lib.file))?;
    let mut bytes = Vec::new();
    entry
        .read_to_end(&mut bytes)
        .with_context(|| format!("MuJoCo unpack: reading {} from {}", lib.file, lib.wheel))?;
    let got = sha256_hex(&bytes);
    if got != lib.file_sha256 {
        bail!(
            "MuJoCo unpack: {} in {} has sha256 {got}, expected {}",
            lib.file,
            lib.wheel,
            lib.file_sha256
        );
    }
    write_atomic(&target, &bytes).with_context(|| format!("MuJoCo install: {}", target.display()))?;
    // mujoco-rs's build script wants the exact name `libmujoco.so`; the library's SONAME carries the version.
    if link.symlink_metadata().is_ok() {
        fs::remove_file(&link).with_context(|| format!("MuJoCo install: replacing {}", link.display()))?;
    }
    std::os::unix::fs::symlink(soname, &link)
        .with_context(|| format!("MuJoCo install: linking {} to {soname}", link.display()))?;
    println!(
        "  mujoco {} ({}): installed in {}",
        lib.version,
        lib.licence,
        dir.display()
    );
    Ok(())
}

/// The environment a cargo command started by xtask needs to build and run against MuJoCo.
pub fn env(dir: &Path) -> Vec<(&'static str, String)> {
    let mut ld = dir.display().to_string();
    if let Ok(old) = std::env::var("LD_LIBRARY_PATH")
        && !old.is_empty()
    {
        ld = format!("{ld}:{old}");
    }
    vec![
        ("MUJOCO_DYNAMIC_LINK_DIR", dir.display().to_string()),
        ("LD_LIBRARY_PATH", ld),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::sha256_file;

    #[test]
    fn the_registry_pins_mujoco_with_hashes_and_platform_tags() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .map(Path::to_path_buf);
        let root = root.unwrap_or_default();
        let lib = library(&root).unwrap();
        assert_eq!(lib.version, "3.17.0");
        assert_eq!(lib.sha256.len(), 64);
        assert_eq!(lib.file_sha256.len(), 64);
        assert!(lib.wheel.contains("3.17.0") && lib.wheel.ends_with(".whl"));
        assert!(lib.pip_args.iter().any(|a| a == "--platform"));
        assert!(link_dir(&root, &lib).ends_with("target/mujoco-3.17.0/lib"));
    }

    /// A cached wheel (sha256 right) made of `files`; returns the library entry for it.
    fn fake_wheel(cache: &Path, files: &[(&str, &[u8])], file_sha: &str) -> Library {
        let wheels = cache.join("wheels");
        fs::create_dir_all(&wheels).unwrap();
        let path = wheels.join("mujoco-0-fake.whl");
        let mut z = zip::ZipWriter::new(fs::File::create(&path).unwrap());
        for (name, bytes) in files {
            z.start_file(*name, zip::write::SimpleFileOptions::default())
                .unwrap();
            std::io::Write::write_all(&mut z, bytes).unwrap();
        }
        z.finish().unwrap();
        Library {
            package: "mujoco".into(),
            version: "0".into(),
            wheel: "mujoco-0-fake.whl".into(),
            sha256: sha256_file(&path).unwrap(),
            pip_args: Vec::new(),
            licence: "test".into(),
            file: "mujoco/libmujoco.so.0".into(),
            file_sha256: file_sha.into(),
        }
    }

    #[test]
    fn install_errors_say_which_step_failed() {
        let tmp = std::env::temp_dir().join(format!("mrqp-mujoco-install-{}", std::process::id()));
        let _ = fs::remove_dir_all(&tmp);
        // The wheel lacks the library.
        let lib = fake_wheel(&tmp.join("a"), &[("mujoco/other.txt", b"x")], &sha256_hex(b"lib"));
        let e = install(&lib, &tmp.join("a"), &tmp.join("a/lib"), Listing::Quiet)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("MuJoCo unpack:") && e.contains("has no file mujoco/libmujoco.so.0"),
            "{e}"
        );
        // The library inside has the wrong checksum.
        let lib = fake_wheel(
            &tmp.join("b"),
            &[("mujoco/libmujoco.so.0", b"tampered")],
            &sha256_hex(b"lib"),
        );
        let e = install(&lib, &tmp.join("b"), &tmp.join("b/lib"), Listing::Quiet)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("MuJoCo unpack:") && e.contains("expected"), "{e}");
        // The right one installs, with the `libmujoco.so` link mujoco-rs's build script looks for.
        let lib = fake_wheel(
            &tmp.join("c"),
            &[("mujoco/libmujoco.so.0", b"lib")],
            &sha256_hex(b"lib"),
        );
        install(&lib, &tmp.join("c"), &tmp.join("c/lib"), Listing::Quiet).unwrap();
        assert_eq!(fs::read(tmp.join("c/lib/libmujoco.so")).unwrap(), b"lib");
        let _ = fs::remove_dir_all(&tmp);
    }
}
