//! The superposed step allocates nothing once the stepper's workspace is sized, with the
//! tangent tracked or not: a counting global allocator (this test binary's only) counts
//! the allocations of each step.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// A global allocator is an `unsafe impl`: it forwards to the system allocator only.
#![allow(unsafe_code)]

use reynolds::contact::AsperityModel;
use reynolds::solve::BandLu;
use reynolds::{Asperity, Bore, Cavitation, Grid, Profile, State, Stepper};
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

/// Allocations of each step after the first `warm` of a revolution, the steps' outcomes;
/// `bore`: in a tapered bore (its swept oil integrated by `Bore::integral` every step).
fn count(cav: Cavitation, tracking: bool, asperity: bool, bore: bool, warm: usize) -> Vec<usize> {
    let p = piston();
    let mut st = Stepper::new(p, Grid::new(48, 16).unwrap(), cav).unwrap();
    if bore {
        st.set_profile(Profile {
            bore: Bore::new(vec![(0.0, 0.0), (10e-3, 0.5e-6), (30e-3, 1.5e-6)]),
            ..Profile::default()
        })
        .unwrap();
    }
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
/// vectors, the threshold, the right-hand sides and the linear parts, the load field); 46
/// tracking the tangent, 14 of them the tangent's position derivative before its buffers
/// joined the workspace.
#[test]
fn a_superposed_step_allocates_nothing_after_the_first() {
    for tracking in [false, true] {
        for (cav, asperity, bore) in [
            (Cavitation::Gumbel, false, false),
            (Cavitation::Gumbel, true, false),
            (Cavitation::Gumbel, false, true),
            (Cavitation::None, false, false),
            (Cavitation::Reynolds, false, false),
        ] {
            let counts = count(cav, tracking, asperity, bore, 1);
            assert!(
                counts.iter().all(|&c| c == 0),
                "{} (asperity {asperity}, bore {bore}, tangent tracked {tracking}): \
                 allocations per step {counts:?}",
                cav.name()
            );
        }
    }
}

/// The band LU (the mass-conserving film's) factorises and solves without allocating once
/// built, in the θ-major numbering and in the permuted z-major one (before: its column
/// scales per factorisation, a copy per solve when permuted).
#[test]
fn the_band_lu_allocates_nothing_per_call() {
    for (nt, nz) in [(24, 8), (8, 24)] {
        let g = Grid::new(nt, nz).unwrap();
        let (n, m, nzi) = (g.n_unknowns(), g.n_half(), nz - 2);
        let mut lu = BandLu::new(g).unwrap();
        let mut rhs = vec![1.0; n];
        let mut cols = vec![vec![1.0; n], vec![2.0; n]];
        let before = allocations();
        for _ in 0..2 {
            lu.clear();
            // A diagonally dominant 5-point matrix on the grid's neighbours.
            for u in 0..n {
                let (i, jj) = (u / nzi, u % nzi);
                lu.add(u, u, 5.0);
                if i + 1 < m {
                    lu.add(u, u + nzi, -1.0);
                    lu.add(u + nzi, u, -1.5);
                }
                if jj + 1 < nzi {
                    lu.add(u, u + 1, -1.0);
                    lu.add(u + 1, u, -0.5);
                }
            }
            lu.factorize().unwrap();
            lu.solve_in_place(&mut rhs).unwrap();
            lu.solve_many(&mut cols).unwrap();
        }
        assert_eq!(allocations() - before, 0, "{nt}x{nz}");
        assert!(rhs
            .iter()
            .chain(cols.iter().flatten())
            .all(|v| v.is_finite()));
    }
}

/// `Bore::integral` walks its knots without a list of them.
#[test]
fn the_bores_integral_allocates_nothing() {
    let b = Bore::new(vec![(1e-3, 1e-6), (4e-3, -2e-6), (10e-3, 3e-6)]);
    let before = allocations();
    let x = b.integral(0.5e-3, 8e-3) + b.integral(8e-3, 0.5e-3) + b.integral(2e-3, 3e-3);
    assert_eq!(allocations() - before, 0);
    assert!(x.is_finite());
}
