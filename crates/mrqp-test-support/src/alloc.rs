//! The counting global allocator of every crate's allocation and memory tests.
//!
//! Install it once per test binary, then count what a piece of code allocates, or how far its live heap
//! grows:
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;
//!
//! let (result, allocations) = mrqp_test_support::alloc::count(|| step());
//! assert_eq!(allocations, 0);
//!
//! mrqp_test_support::alloc::start();
//! stream_a_file();
//! let usage = mrqp_test_support::alloc::stop_usage();
//! assert!(usage.peak_bytes < 64 * 1024);
//! ```
//!
//! Counting is off until [`start`] (or [`count`]) turns it on, and it counts only the allocations of the
//! thread that called [`start`]: the test harness and the other tests of the binary, which run on other
//! threads, are not counted. (The code under test must then not hand work to other threads; mrqp's hot paths
//! run sequentially.)

// A global allocator is an `unsafe impl`; this one only forwards to `System` and counts.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    // `const` thread-locals never allocate, so the allocator may read them.
    static COUNT: Cell<usize> = const { Cell::new(0) };
    static ENABLED: Cell<bool> = const { Cell::new(false) };
    // Bytes allocated minus bytes freed by this thread since `start` (negative when it frees older blocks).
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn bytes(n: usize) -> isize {
    isize::try_from(n).unwrap_or(isize::MAX)
}

/// Records `allocated` new bytes, `freed` released bytes and, when `counted`, one allocation.
fn note(counted: bool, allocated: usize, freed: usize) {
    // `try_with`: during thread teardown the thread-locals may be gone; nothing is counted then.
    let on = ENABLED.try_with(Cell::get).unwrap_or(false);
    if !on {
        return;
    }
    if counted {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
    }
    let _ = LIVE.try_with(|l| {
        let now = l
            .get()
            .saturating_add(bytes(allocated))
            .saturating_sub(bytes(freed));
        l.set(now);
        let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
    });
}

/// The system allocator, counting allocations and reallocations, and the live bytes, while enabled.
pub struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: same contract as the caller's.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            note(true, layout.size(), 0);
        }
        p
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: same contract as the caller's.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            note(true, layout.size(), 0);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) };
        note(false, 0, layout.size());
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: same contract as the caller's.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            note(true, new_size, layout.size());
        }
        p
    }
}

/// What this thread allocated between [`start`] and [`stop_usage`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Usage {
    /// Allocations and reallocations.
    pub allocations: usize,
    /// The largest growth of this thread's live heap above its level at [`start`], in bytes (0 when it
    /// never grew).
    pub peak_bytes: usize,
}

/// Resets this thread's counters and starts counting its allocations.
pub fn start() {
    COUNT.with(|c| c.set(0));
    LIVE.with(|l| l.set(0));
    PEAK.with(|p| p.set(0));
    ENABLED.with(|e| e.set(true));
}

/// Stops counting; returns this thread's allocations since [`start`].
pub fn stop() -> usize {
    stop_usage().allocations
}

/// Stops counting; returns this thread's allocations and peak live-heap growth since [`start`].
pub fn stop_usage() -> Usage {
    ENABLED.with(|e| e.set(false));
    Usage {
        allocations: COUNT.with(Cell::get),
        peak_bytes: usize::try_from(PEAK.with(Cell::get)).unwrap_or(0),
    }
}

/// Runs `f` and returns its result with the number of allocations it made.
pub fn count<R>(f: impl FnOnce() -> R) -> (R, usize) {
    start();
    let r = f();
    (r, stop())
}
