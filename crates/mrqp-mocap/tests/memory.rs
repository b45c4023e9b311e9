//! The streaming reader's memory does not grow with the file: the counting allocator of mrqp-test-support
//! measures the peak of live heap bytes while streaming documents of very different lengths.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use mrqp_mocap::mvnx::{MvnxReader, MvnxWriteOptions};
use mrqp_mocap::testing::{RepeatedMvnx, SyntheticOptions, synthetic_clip};
use mrqp_mocap::{Frame, FrameKind};
use mrqp_test_support::alloc;
use std::io::BufReader;

#[global_allocator]
static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;

/// Streams `copies` frames; returns (frames read, bytes, peak live heap growth during streaming).
fn stream(copies: u64) -> (u64, u64, usize) {
    // The allocator counts this thread's allocations only: streams of parallel tests do not mix.
    let clip = synthetic_clip(&SyntheticOptions {
        frames: 1,
        ..Default::default()
    })
    .unwrap();
    let src = RepeatedMvnx::new(
        &clip,
        &MvnxWriteOptions {
            decimals: Some(6),
            ..Default::default()
        },
        copies,
    )
    .unwrap();
    let bytes = src.len();
    let mut reader = MvnxReader::new(BufReader::with_capacity(1 << 16, src), "big.mvnx").unwrap();
    let mut frame = Frame::new(FrameKind::Normal, 0);
    // Warm up: the first frames size the reusable buffers.
    let mut n = 0;
    for _ in 0..3 {
        assert!(reader.read_frame_into(&mut frame).unwrap());
        n += 1;
    }
    alloc::start();
    while reader.read_frame_into(&mut frame).unwrap() {
        n += 1;
    }
    (n, bytes, alloc::stop_usage().peak_bytes)
}

#[test]
fn streaming_memory_is_bounded() {
    let (n_small, _, peak_small) = stream(100);
    let (n_big, bytes_big, peak_big) = stream(10_000);
    assert_eq!((n_small, n_big), (100, 10_000));
    assert!(bytes_big > 50_000_000, "{bytes_big}");
    // Reusing the frame, the steady state allocates only small per-frame strings.
    assert!(peak_small < 64 * 1024, "peak growth {peak_small} B");
    assert!(
        peak_big <= peak_small + 1024,
        "peak growth {peak_big} B for 10000 frames vs {peak_small} B for 100"
    );
}

#[test]
#[ignore = "streams 1 GB; run with `cargo test --release -p mrqp-mocap --test memory -- --ignored --nocapture`"]
fn one_gigabyte_in_bounded_memory() {
    let t = std::time::Instant::now();
    let (n, bytes, peak) = stream(170_000);
    let s = t.elapsed().as_secs_f64();
    assert!(bytes > 1_000_000_000, "{bytes}");
    println!(
        "{n} frames, {:.2} GB in {s:.1} s ({:.0} MB/s), peak heap growth {peak} B",
        bytes as f64 / 1e9,
        bytes as f64 / 1e6 / s
    );
    assert!(peak < 64 * 1024, "peak growth {peak} B");
}
