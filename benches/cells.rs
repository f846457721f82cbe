//! Automaton step cost (issue 6; DESIGN.md §8: "quasi-steady diffusion
//! solves cost a bounded number of multigrid cycles, not O(grid) sweeps").
//!
//! - `cells_step/N`: one automaton step (geometry, nutrient and waste
//!   solves warm-started from the previous step, division and death, growth
//!   tensor) of the benchmark colony (`cells::bench::bench_params(N, 8)`:
//!   N² columns, 8 biofilm layers over 6 agar layers, disc of radius N/4),
//!   from the same state each iteration (the scene is cloned outside the
//!   timing), after 5 warm-up steps.
//! - `cells_nutrient_cold/N`: the nutrient solve alone from a cold start to
//!   the default tolerance on that colony: the cycle count it prints stays
//!   bounded as N doubles, so the time grows as N².

use biofilm::cells::bench::bench_params;
use biofilm::cells::{CellsScene, Chemistry};
use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn colony(n: usize) -> CellsScene {
    let mut s = CellsScene::new(&bench_params(n, 8), 1).expect("benchmark colony");
    for _ in 0..5 {
        s.step().expect("warm-up step");
    }
    s
}

fn cells(c: &mut Criterion) {
    let mut g = c.benchmark_group("cells_step");
    g.sample_size(10);
    for n in [64usize, 128] {
        let s = colony(n);
        g.throughput(Throughput::Elements((n * n) as u64));
        g.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter_batched(|| s.clone(), |mut s| s.step().expect("step"), BatchSize::LargeInput)
        });
    }
    g.finish();
    let mut g = c.benchmark_group("cells_nutrient_cold");
    g.sample_size(10);
    for n in [64usize, 128, 256] {
        let s = colony(n);
        let p = s.params().clone();
        let mut chem = Chemistry::new(&p);
        chem.set_geometry(s.colony(), &p);
        let cycles = chem.clone().solve_nutrient(&p).cycles;
        eprintln!("cells_nutrient_cold/{n}: {cycles} V-cycles to tol {:e}", p.tol);
        g.throughput(Throughput::Elements((n * n) as u64));
        g.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter_batched(|| chem.clone(), |mut ch| ch.solve_nutrient(&p), BatchSize::LargeInput)
        });
    }
    g.finish();
}

criterion_group!(benches, cells);
criterion_main!(benches);
