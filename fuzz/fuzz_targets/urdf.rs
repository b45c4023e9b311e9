//! AFL++ entry point of the `urdf` target: every input through [`mrqp_fuzz::urdf`] (its checks are there).
//! Built by `cargo afl build --release` (`cargo xtask fuzz`); a panic aborts, which AFL++ records
//! as a crash.

fn main() {
    afl::fuzz!(|data: &[u8]| {
        mrqp_fuzz::urdf(data);
    });
}
