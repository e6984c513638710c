//! "A filter step allocates nothing": every variant's `Filter::step`, and the streaming
//! `Navigator::push` (detector, alignment and filter), counted by a global allocator that
//! delegates to the system one and counts the calls made on this thread.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use zupt_core::config::Config;
use zupt_core::filter::Filter;
use zupt_core::{ImuSample, NavState, Navigator};

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

struct Counting;

// SAFETY: every method forwards its arguments unchanged to `System`, which upholds the
// `GlobalAlloc` contract; the only addition is a counter in a const-initialised thread-local
// (no allocation, no re-entrance).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's guarantees for `alloc` are passed on as they are.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` through this allocator with this `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        // SAFETY: as for `dealloc`, and `new_size` is the caller's valid size.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(|c| c.get())
}

/// A walking-like sample: gravity plus a swinging specific force and rate (body frame).
fn sample(k: usize, ts: f64) -> ImuSample {
    let t = k as f64 * ts;
    let s = (t * 6.0).sin();
    ImuSample::new(
        t,
        [0.8 * s, -0.3 * s, -9.8 + 2.0 * s],
        [0.2 * s, -1.5 * s, 0.1 * s],
    )
}

#[test]
fn filter_step_and_navigator_push_do_not_allocate() {
    for v in 1..=7 {
        let cfg = Config::variant(v).unwrap();
        let ts = cfg.sample_period_s;
        let mut f = Filter::new(&cfg, NavState::default(), sample(0, ts));
        let before = allocations();
        for k in 1..600 {
            // Every third sample a stance update, so both halves of the step run.
            f.step(&sample(k, ts), k % 3 == 0).unwrap();
        }
        assert_eq!(
            allocations() - before,
            0,
            "variant {v}: Filter::step allocated"
        );

        let mut nav = Navigator::new(&cfg).unwrap();
        // Alignment and the detector window fill first (their buffers are sized at creation).
        for k in 0..100 {
            nav.push(sample(k, ts), None, |_| {}).unwrap();
        }
        let before = allocations();
        for k in 100..700 {
            nav.push(sample(k, ts), None, |_| {}).unwrap();
        }
        assert_eq!(
            allocations() - before,
            0,
            "variant {v}: Navigator::push allocated"
        );
    }
}
