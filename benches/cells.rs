//! Automaton step cost (`docs/performance.md`: the quasi-steady diffusion
//! solves cost a bounded number of multigrid cycles, not O(grid) sweeps).
//!
//! - `cells_step/N`: one automaton step (geometry, nutrient and waste
//!   solves warm-started from the previous step, division and death, growth
//!   tensor) of the benchmark colony (`cells::bench::bench_params(N, 8)`:
//!   N² columns, 8 biofilm layers over 6 agar layers, disc of radius N/4),
//!   from the same state each iteration (the scene is cloned outside the
//!   timing), after 5 warm-up steps. Before the timing, one step on a clone
//!   is split by stage and printed (`cells_step/N split: ...`): the share of
//!   the diffusion stages (geometry, nutrient, waste) against the rules,
//!   and the V-cycles of that step.
//! - `cells_nutrient_cold/N`: the nutrient solve alone from a cold start to
//!   the default tolerance on that colony: the cycle count it prints stays
//!   bounded as N doubles, so the time grows as N².
//!
//! `CELLS_BENCH_SIZES` (comma-separated, default `64,128,256,512`) limits
//! the step sizes, e.g. for a quick run; `CELLS_BENCH_TOL` and
//! `CELLS_BENCH_SMOOTH` replace the solves' `cells.tol` and `cells.smooth`
//! (the accuracy they buy: `biofilm study cells`).

use biofilm::cells::bench::bench_params;
use biofilm::cells::{CellsPipeline, Chemistry};
use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};

fn colony(n: usize) -> CellsPipeline {
    let mut p = bench_params(n, 8);
    if let Some(tol) = std::env::var("CELLS_BENCH_TOL").ok().and_then(|v| v.parse().ok()) {
        p.tol = tol;
    }
    if let Some(k) = std::env::var("CELLS_BENCH_SMOOTH").ok().and_then(|v| v.parse().ok()) {
        p.smooth = k;
    }
    let mut s = CellsPipeline::new(&p, 1).expect("benchmark colony");
    for _ in 0..5 {
        s.step().expect("warm-up step");
    }
    s
}

fn sizes() -> Vec<usize> {
    match std::env::var("CELLS_BENCH_SIZES") {
        Ok(v) => v.split(',').filter_map(|x| x.trim().parse().ok()).collect(),
        Err(_) => vec![64, 128, 256, 512],
    }
}

/// One step of a clone of `s`, split by stage, printed.
fn split(n: usize, s: &CellsPipeline) {
    let mut t = s.clone();
    let before = t.stage_seconds().to_vec();
    rayon::scope(|_| t.step().expect("split step"));
    let dt: Vec<f64> = t.stage_seconds().iter().zip(&before).map(|(a, b)| a - b).collect();
    let total: f64 = dt.iter().sum();
    let mut diffusion = 0.0;
    let mut parts = String::new();
    for (st, d) in t.stages().iter().zip(&dt) {
        if matches!(st.name(), "geometry" | "nutrient" | "waste") {
            diffusion += d;
        }
        parts.push_str(&format!(" {} {:.1} ms,", st.name(), d * 1e3));
    }
    let ch = t.chemistry();
    let cells = t.colony().pos.len();
    eprintln!(
        "cells_step/{n} split: {:.1} ms, diffusion {:.0}%, V-cycles {} + {}, {} cells, {} divisions, {} blocked, \
         mean push {:.2} tiles;{parts}",
        total * 1e3,
        100.0 * diffusion / total,
        ch.report_n.cycles,
        ch.report_w.cycles,
        cells,
        t.last_counts().divisions,
        t.last_counts().blocked,
        t.last_counts().shifts as f64 / t.last_counts().divisions.max(1) as f64,
    );
}

fn cells(c: &mut Criterion) {
    let mut g = c.benchmark_group("cells_step");
    g.sample_size(10);
    for n in sizes() {
        let s = colony(n);
        split(n, &s);
        g.throughput(Throughput::Elements((n * n) as u64));
        g.bench_function(BenchmarkId::from_parameter(n), |b| {
            // On a pool worker, as `biofilm run` steps a model (src/sim/runner.rs).
            b.iter_batched(|| s.clone(), |mut s| rayon::scope(|_| s.step().expect("step")), BatchSize::LargeInput)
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
