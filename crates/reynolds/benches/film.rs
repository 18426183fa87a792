//! One film solve at 72×24 and 144×48 for each method and cavitation model, and the split
//! of the direct solve into numeric factorisation and triangular solves.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use reynolds::assemble::Stencil;
use reynolds::solve::BandSolver;
use reynolds::solve::{rhs, DirectSolver, SupernodalThreshold};
use reynolds::{Cavitation, FilmInput, FilmSolver, Grid, Method, SorOptions};
use std::hint::black_box;
use std::time::Duration;

fn input() -> FilmInput {
    let c = 4e-6;
    FilmInput {
        radius: 11.5e-3,
        clearance: c,
        viscosity: 5e-3,
        piston_length: 22e-3,
        band_end: 20.8e-3,
        pin_z: 11e-3,
        e_top: 0.3 * c,
        e_bottom: -0.2 * c,
        de_top: 1e-5,
        de_bottom: -1e-5,
        sliding_speed: -2.83,
        p_top: 600e3,
        p_bottom: 114.8e3,
        profile: Default::default(),
    }
}

const GRIDS: [(usize, usize); 2] = [(72, 24), (144, 48)];

fn solves(c: &mut Criterion) {
    let inp = input();
    let mut g = c.benchmark_group("solve");
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
    for (nt, nz) in GRIDS {
        for cav in [Cavitation::None, Cavitation::Gumbel, Cavitation::Reynolds] {
            for (name, method) in [
                ("direct", Method::Direct),
                ("banded", Method::Banded),
                ("sor", Method::Sor(SorOptions::default())),
            ] {
                if name == "sor" {
                    g.sample_size(10);
                } else {
                    g.sample_size(50);
                }
                let mut s = FilmSolver::new(Grid::new(nt, nz).unwrap(), cav, method).unwrap();
                let id = BenchmarkId::new(format!("{name}/{}", cav.name()), format!("{nt}x{nz}"));
                g.bench_function(id, |b| b.iter(|| s.solve(black_box(&inp)).unwrap()));
            }
        }
    }
    g.finish();
}

fn direct_split(c: &mut Criterion) {
    let inp = input();
    let mut g = c.benchmark_group("direct");
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
    for (nt, nz) in GRIDS {
        let grid = Grid::new(nt, nz).unwrap();
        let label = format!("{nt}x{nz}");
        g.bench_function(BenchmarkId::new("symbolic", &label), |b| {
            b.iter(|| DirectSolver::new(black_box(grid)).unwrap())
        });
        let st = Stencil::new(grid, &inp);
        g.bench_function(BenchmarkId::new("stencil", &label), |b| {
            b.iter(|| Stencil::new(grid, black_box(&inp)))
        });
        let mut d = DirectSolver::new(grid).unwrap();
        g.bench_function(BenchmarkId::new("factorize", &label), |b| {
            b.iter(|| d.factorize(black_box(&st), None).unwrap())
        });
        d.factorize(&st, None).unwrap();
        let b0 = rhs(&st, &st.src_top, 0.0, 0.0, None);
        g.bench_function(BenchmarkId::new("extra_rhs", &label), |b| {
            b.iter(|| {
                let mut x = b0.clone();
                d.solve_in_place(&mut x).unwrap();
                x
            })
        });
        let mut s = FilmSolver::new(grid, Cavitation::None, Method::Direct).unwrap();
        g.bench_function(BenchmarkId::new("linear_parts_3rhs", &label), |b| {
            b.iter(|| s.linear_parts(black_box(&inp)).unwrap())
        });
        for (tname, th) in [
            ("simplicial", SupernodalThreshold::FORCE_SIMPLICIAL),
            ("supernodal", SupernodalThreshold::FORCE_SUPERNODAL),
        ] {
            let mut d2 = DirectSolver::with_threshold(grid, th).unwrap();
            g.bench_function(
                BenchmarkId::new(format!("factorize_{tname}"), &label),
                |b| b.iter(|| d2.factorize(black_box(&st), None).unwrap()),
            );
            d2.factorize(&st, None).unwrap();
            g.bench_function(
                BenchmarkId::new(format!("extra_rhs_{tname}"), &label),
                |b| {
                    b.iter(|| {
                        let mut x = b0.clone();
                        d2.solve_in_place(&mut x).unwrap();
                        x
                    })
                },
            );
        }
        let mut band = BandSolver::new(grid).unwrap();
        g.bench_function(BenchmarkId::new("factorize_banded", &label), |b| {
            b.iter(|| band.factorize(black_box(&st), None).unwrap())
        });
        band.factorize(&st, None).unwrap();
        g.bench_function(BenchmarkId::new("extra_rhs_banded", &label), |b| {
            b.iter(|| {
                let mut x = b0.clone();
                band.solve_in_place(&mut x).unwrap();
                x
            })
        });
        let mut s = FilmSolver::new(grid, Cavitation::None, Method::Banded).unwrap();
        g.bench_function(BenchmarkId::new("linear_parts_3rhs_banded", &label), |b| {
            b.iter(|| s.linear_parts(black_box(&inp)).unwrap())
        });
        let (a_nnz, l_nnz) = d.nnz();
        println!(
            "{label}: unknowns {}, nnz(K upper) {a_nnz}, nnz(L) {l_nnz}",
            grid.n_unknowns()
        );
    }
    g.finish();
}

/// The mass-conserving film: a steady solve from a flooded band, the aim of under
/// 1 ms at 72×24: `steady` starts from the grid halved (the default), `steady_flooded` from
/// the flooded film.
fn jfo(c: &mut Criterion) {
    let mut inp = input();
    inp.de_top = 0.0;
    inp.de_bottom = 0.0;
    let mut g = c.benchmark_group("jfo");
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(2));
    for (nt, nz) in GRIDS {
        for (name, coarse) in [("steady", true), ("steady_flooded", false)] {
            let mut s =
                FilmSolver::new(Grid::new(nt, nz).unwrap(), Cavitation::Jfo, Method::Auto).unwrap();
            s.coarse_start = coarse;
            let model = reynolds::cavitation::jfo::Jfo::default();
            let sol = s
                .solve_jfo(&inp, &model, None, None, &reynolds::solve::never)
                .unwrap();
            println!(
                "jfo {name} {nt}x{nz}: cavitated {:.3}, {} factorisations",
                sol.cavitated_fraction, sol.iterations
            );
            g.bench_function(BenchmarkId::new(name, format!("{nt}x{nz}")), |b| {
                b.iter(|| {
                    s.solve_jfo(black_box(&inp), &model, None, None, &reynolds::solve::never)
                        .unwrap()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, solves, direct_split, jfo);
criterion_main!(benches);
