//! The superposed step allocates nothing once the stepper's workspace is sized: a counting
//! global allocator (this test binary's only) counts the allocations of each step.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// A global allocator is an `unsafe impl`: it forwards to the system allocator only.
#![allow(unsafe_code)]

use reynolds::contact::AsperityModel;
use reynolds::{Asperity, Cavitation, Grid, State, Stepper};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod common;
use common::{cycle, piston};

struct Counting;

thread_local! {
    // Per thread: the test harness runs tests on threads of its own.
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: every call is forwarded to the system allocator unchanged; the counter is a
// const-initialised thread-local `Cell` (no allocation, no reentrancy).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: as `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        // SAFETY: as `alloc`; `ptr` was allocated here with `layout`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated here with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static COUNTING: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

/// Allocations of each step after the first `warm` of a revolution, the steps' outcomes.
fn count(cav: Cavitation, tracking: bool, asperity: bool, warm: usize) -> Vec<usize> {
    let p = piston();
    let mut st = Stepper::new(p, Grid::new(48, 16).unwrap(), cav).unwrap();
    if asperity {
        st.set_asperity(Some(Asperity {
            roughness: 0.4e-6,
            density: 0.05,
            ratio: 1e-4,
            modulus: 2.2e11,
            friction: 0.1,
            model: AsperityModel::Gaussian,
        }))
        .unwrap();
    }
    st.set_state(State {
        e_top: 0.2 * p.clearance,
        e_bottom: -0.1 * p.clearance,
        v_top: 0.0,
        v_bottom: 0.0,
    })
    .unwrap();
    st.track_tangent(tracking);
    let inputs = cycle(72);
    let mut counts = Vec::new();
    for (k, s) in inputs.iter().enumerate() {
        let before = allocations();
        st.step(s).unwrap();
        if k >= warm {
            counts.push(allocations() - before);
        }
    }
    counts
}

/// 32 allocations a Gümbel step before the workspace (the stencil's and the load weights'
/// vectors, the threshold, the right-hand sides and the linear parts, the load field).
#[test]
fn a_superposed_step_allocates_nothing_after_the_first() {
    for (cav, asperity) in [
        (Cavitation::Gumbel, false),
        (Cavitation::Gumbel, true),
        (Cavitation::None, false),
        (Cavitation::Reynolds, false),
    ] {
        let counts = count(cav, false, asperity, 1);
        assert!(
            counts.iter().all(|&c| c == 0),
            "{} (asperity {asperity}): allocations per step {counts:?}",
            cav.name()
        );
    }
    // Tracking the tangent still allocates in `film_position_derivative` (reported, not
    // held here).
    let counts = count(Cavitation::Gumbel, true, false, 1);
    println!("gumbel, tracking: allocations per step {counts:?}");
}
