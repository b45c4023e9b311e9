//! Puts the MuJoCo library folder (`MUJOCO_DYNAMIC_LINK_DIR`, from `.cargo/config.toml`) into the rpath of
//! the `mrqp` binary and of this package's tests, so they run without `LD_LIBRARY_PATH`.
fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Ok(dir) = std::env::var("MUJOCO_DYNAMIC_LINK_DIR") {
        println!("cargo::rustc-link-arg-bins=-Wl,-rpath,{dir}");
        println!("cargo::rustc-link-arg-tests=-Wl,-rpath,{dir}");
    }
}
