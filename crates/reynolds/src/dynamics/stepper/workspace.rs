//! The step's workspace: the buffers a step fills, sized once for the grid and reused from
//! step to step, so that a step of the superposed models allocates nothing after the first,
//! with or without the tangent.

use super::tangent::TangentBuffers;
use super::*;
use crate::solve::PartsBuffers;

/// Every buffer of a superposed step (the stencil and the load weights serve `jfo` too).
#[derive(Debug)]
pub(super) struct Workspace {
    /// The held film's stencil and load weights, rebuilt in place each step.
    pub(super) st: Stencil,
    pub(super) w: LoadWeights,
    /// The cavitation threshold (half-ring node field, Pa).
    pub(super) gas: Vec<f64>,
    /// The pressure's three linear parts and their right-hand sides.
    pub(super) parts: LinearParts,
    pub(super) buffers: PartsBuffers,
    /// The linear field at the new velocities (Pa), and the clamp's scratch in the Newton.
    pub(super) p: Vec<f64>,
    pub(super) scratch: (Vec<f64>, Vec<f64>),
    /// The source at the new velocities (the Swift–Stieber set's update).
    pub(super) f: Vec<f64>,
    /// The load field and its flags, lent to the record; the last film keeps one load
    /// field, so two are kept here for it to come back to (`take_load`, `give_back`).
    p_load: [Vec<f64>; 2],
    pub(super) flags: Vec<bool>,
    /// The tangent's position derivative (`Stepper::film_position_derivative`).
    pub(super) tangent: TangentBuffers,
}

impl Workspace {
    pub(super) fn new(grid: Grid) -> Self {
        let n = grid.half_nodes();
        let st = Stencil::for_grid(grid);
        Self {
            w: LoadWeights::for_grid(grid),
            st,
            gas: vec![0.0; n],
            parts: LinearParts::zeros(grid),
            buffers: PartsBuffers::new(grid),
            p: vec![0.0; n],
            scratch: (vec![0.0; n], vec![0.0; n]),
            f: vec![0.0; n],
            p_load: [vec![0.0; n], vec![0.0; n]],
            flags: vec![false; n],
            tangent: TangentBuffers::new(grid),
        }
    }

    /// A load-field buffer of `n` nodes (allocated only when none has come back).
    pub(super) fn take_load(&mut self, n: usize) -> Vec<f64> {
        let [a, b] = &mut self.p_load;
        let mut v = std::mem::take(if a.capacity() >= n { a } else { b });
        v.resize(n, 0.0);
        v
    }

    /// Keeps a load field the last film no longer holds, for the next step.
    pub(super) fn give_back(&mut self, v: Vec<f64>) {
        let [a, b] = &mut self.p_load;
        let slot = if a.capacity() < b.capacity() { a } else { b };
        *slot = v;
    }
}
