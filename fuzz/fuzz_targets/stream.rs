//! AFL++ entry point of the `stream` target: every input through [`mrqp_fuzz::stream`] (its checks are
//! there). Built by `cargo afl build --release` (`cargo xtask fuzz`); a panic aborts, which AFL++ records
//! as a crash.

fn main() {
    afl::fuzz!(|data: &[u8]| {
        mrqp_fuzz::stream(data);
    });
}
