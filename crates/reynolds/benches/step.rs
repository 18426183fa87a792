//! One crank step of the stepper at 48×16 (the default grid), Gümbel: a revolution of 360
//! steps from the same state, with and without the tangent tracked.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use reynolds::{Cavitation, Grid, State, Stepper};
use std::hint::black_box;
use std::time::Duration;

#[path = "../tests/common/mod.rs"]
mod common;

fn step(c: &mut Criterion) {
    let p = common::piston();
    let inputs = common::cycle(360);
    let start = State {
        e_top: 0.2 * p.clearance,
        e_bottom: -0.1 * p.clearance,
        v_top: 0.0,
        v_bottom: 0.0,
    };
    let mut g = c.benchmark_group("step");
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(5));
    g.sample_size(20);
    g.throughput(Throughput::Elements(inputs.len() as u64));
    for (nt, nz) in [(48, 16), (72, 24)] {
        for tracking in [false, true] {
            let mut st = Stepper::new(p, Grid::new(nt, nz).unwrap(), Cavitation::Gumbel).unwrap();
            st.track_tangent(tracking);
            let name = if tracking { "gumbel_tangent" } else { "gumbel" };
            g.bench_function(BenchmarkId::new(name, format!("{nt}x{nz}")), |b| {
                b.iter(|| {
                    st.set_state(start).unwrap();
                    for s in &inputs {
                        black_box(st.step(black_box(s)).unwrap());
                    }
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
