//! Criterion benchmarks of the URDF reader: `parse_str` (no IO) on the robots of the model cache (written by
//! `cargo xtask models`): JVRC-1 (46 kB) and Talos (111 kB), and `write_urdf` on JVRC-1.
//!
//! Names: `urdf_parse/<model>`, `urdf_write/<model>`. `MRQP_BENCH_QUICK=1` shortens measurement.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // a benchmark fails loudly on a broken fixture

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mrqp_dynamics::RootJoint;
use mrqp_urdf::{parse_str, write_urdf};

fn bench(c: &mut Criterion) {
    for name in ["jvrc1", "talos"] {
        let path = mrqp_test_support::model_urdf_path(name).unwrap_or_else(|e| panic!("{e}"));
        let text = std::fs::read_to_string(&path).expect("cached URDF is readable");
        let mut g = c.benchmark_group("urdf_parse");
        g.throughput(Throughput::Bytes(text.len() as u64));
        g.bench_function(name, |b| {
            b.iter(|| parse_str(black_box(&text), RootJoint::FreeFlyer).expect("cached URDF parses"))
        });
        g.finish();
        if name == "jvrc1" {
            let spec = parse_str(&text, RootJoint::FreeFlyer).expect("parses").spec;
            c.bench_function("urdf_write/jvrc1", |b| {
                b.iter(|| write_urdf(black_box(&spec)).expect("writes"))
            });
        }
    }
}

fn config() -> Criterion {
    let c = Criterion::default();
    if std::env::var_os("MRQP_BENCH_QUICK").is_some() {
        c.warm_up_time(Duration::from_millis(50))
            .measurement_time(Duration::from_millis(200))
            .sample_size(10)
    } else {
        c.warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2))
    }
}

criterion_group! { name = benches; config = config(); targets = bench }
criterion_main!(benches);
