//! A counting global allocator for the zero-allocation tests of every crate.
//!
//! Install it once per test binary and count what a piece of code allocates:
//!
//! ```ignore
//! #[global_allocator]
//! static GLOBAL: mrqp_test_support::alloc::Counting = mrqp_test_support::alloc::Counting;
//!
//! let (result, allocations) = mrqp_test_support::alloc::count(|| step());
//! assert_eq!(allocations, 0);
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
}

fn note() {
    // `try_with`: during thread teardown the thread-locals may be gone; nothing is counted then.
    let on = ENABLED.try_with(Cell::get).unwrap_or(false);
    if on {
        let _ = COUNT.try_with(|c| c.set(c.get() + 1));
    }
}

/// The system allocator, counting allocations and reallocations while enabled.
pub struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Resets this thread's counter and starts counting its allocations.
pub fn start() {
    COUNT.with(|c| c.set(0));
    ENABLED.with(|e| e.set(true));
}

/// Stops counting; returns this thread's allocations since [`start`].
pub fn stop() -> usize {
    ENABLED.with(|e| e.set(false));
    COUNT.with(Cell::get)
}

/// Runs `f` and returns its result with the number of allocations it made.
pub fn count<R>(f: impl FnOnce() -> R) -> (R, usize) {
    start();
    let r = f();
    (r, stop())
}
