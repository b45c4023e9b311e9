//! The counting allocator counts this thread's allocations and the growth of its live heap, and nothing else.
#![allow(clippy::unwrap_used, clippy::expect_used)] // test helpers outside #[test] functions

use std::hint::black_box;

use mrqp_test_support::alloc::{self, Counting, Usage};

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn counts_allocations_and_reallocations() {
    let (v, n) = alloc::count(|| {
        let mut v: Vec<u8> = Vec::with_capacity(16);
        v.extend_from_slice(&[1; 16]);
        v.reserve_exact(4096); // a reallocation
        black_box(v)
    });
    assert_eq!(n, 2);
    drop(v);
    let (_, none) = alloc::count(|| black_box(3 + 4));
    assert_eq!(none, 0);
}

#[test]
fn peak_is_the_largest_growth_of_the_live_heap() {
    alloc::start();
    let a = black_box(vec![0u8; 10_000]);
    drop(a);
    let b = black_box(vec![0u8; 3_000]);
    let usage = alloc::stop_usage();
    drop(b);
    assert_eq!(usage.allocations, 2);
    // 10 000 bytes were live at once; afterwards only 3 000.
    assert_eq!(usage.peak_bytes, 10_000);

    // Freeing what was allocated before `start` does not make the peak negative.
    let old = black_box(vec![0u8; 5_000]);
    alloc::start();
    drop(old);
    assert_eq!(
        alloc::stop_usage(),
        Usage {
            allocations: 0,
            peak_bytes: 0
        }
    );
}

#[test]
fn other_threads_are_not_counted() {
    alloc::start();
    std::thread::scope(|s| {
        s.spawn(|| black_box(vec![0u8; 1 << 20]));
    });
    let usage = alloc::stop_usage();
    // Spawning a thread allocates on this thread (its handle), but the megabyte is the other thread's.
    assert!(usage.peak_bytes < 1 << 20, "{usage:?}");
}

#[test]
fn nothing_is_counted_when_stopped() {
    alloc::start();
    let _ = alloc::stop();
    let v = black_box(vec![1u8; 100]);
    assert_eq!(alloc::stop(), 0);
    drop(v);
}
