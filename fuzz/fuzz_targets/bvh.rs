//! AFL++ entry point of the `bvh` target: every input through [`mrqp_fuzz::bvh`] (its checks are there).
//! Built by `cargo afl build --release` (`cargo xtask fuzz`); a panic aborts, which AFL++ records
//! as a crash.

fn main() {
    afl::fuzz!(|data: &[u8]| {
        mrqp_fuzz::bvh(data);
    });
}
