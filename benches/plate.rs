//! Plate spectral step cost (`docs/performance.md`: 256² and 512², O(N log N),
//! ms per step, against a straightforward numpy implementation).
//!
//! A compressed disc (residual strain 0.06, radius 0.35 N) on an N² grid,
//! default film and substrate, after 5 warm-up steps; uniform modulus and a
//! soft corona (which adds the stabilised bending-remainder stage), serial
//! and on the rayon pool. Criterion reports time per step: `…/lean` steps
//! advance the spectra only (what a run does between observations, see
//! `PlatePipeline::step_spectra`), the others also write the real-space
//! fields. `tools/plate_bench.sh` runs the numpy reference of the same
//! scheme first, for a ratio measured on the same machine.

use biofilm::plate::poro::PoroParams;
use biofilm::plate::{FilmLayout, PlateParams, PlatePipeline, ResidualStrainSpec, Stepper};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use std::time::{Duration, Instant};

fn scene(n: usize, corona: bool, parallel: bool) -> PlatePipeline {
    scene_with(n, corona, PlateParams { parallel: Some(parallel), ..PlateParams::default() })
}

fn scene_with(n: usize, corona: bool, base: PlateParams) -> PlatePipeline {
    let r = 0.35 * n as f64;
    let layout = if corona {
        FilmLayout::Corona { core_radius: 0.5 * r, radius: r, edge: 3.0, corona_ratio: 0.2 }
    } else {
        FilmLayout::Uniform
    };
    let p = PlateParams { n, layout, ..base };
    let mut s = PlatePipeline::new(&p, ResidualStrainSpec::Disc { radius: r, edge: 3.0, strain: 0.06 }, 1)
        .expect("benchmark plate");
    s.run(5).expect("warm-up steps");
    s
}

/// Wall time of `iters` calls of `f` on a rayon worker, as `biofilm run`
/// steps a model (src/sim/runner.rs): the parallel passes then split work
/// inside the pool instead of being injected into it one by one.
fn on_pool(iters: u64, f: &mut (impl FnMut() + Send)) -> Duration {
    rayon::scope(|_| {
        let t0 = Instant::now();
        for _ in 0..iters {
            f();
        }
        t0.elapsed()
    })
}

fn plate(c: &mut Criterion) {
    let mut g = c.benchmark_group("plate_step");
    g.sample_size(20);
    for n in [256usize, 512] {
        for (corona, parallel) in [(false, false), (false, true), (true, true)] {
            let mut s = scene(n, corona, parallel);
            let id = format!(
                "{n}/{}/{}",
                if corona { "corona" } else { "uniform" },
                if parallel { "parallel" } else { "serial" }
            );
            g.bench_function(BenchmarkId::from_parameter(&id), |b| {
                b.iter_custom(|iters| on_pool(iters, &mut || s.step().expect("step")))
            });
            g.bench_function(BenchmarkId::from_parameter(format!("{id}/lean")), |b| {
                b.iter_custom(|iters| on_pool(iters, &mut || s.step_spectra().expect("step")))
            });
        }
    }
    g.finish();
}

/// The cost of the numerics options (`plate.dealias`, `plate.stepper`):
/// 256², serial lean steps, uniform film and soft corona.
fn options(c: &mut Criterion) {
    let mut g = c.benchmark_group("plate_options");
    g.sample_size(20);
    let n = 256;
    for corona in [false, true] {
        for (stepper, dealias) in
            [(Stepper::Imex, false), (Stepper::Imex, true), (Stepper::Exponential, false), (Stepper::Exponential, true)]
        {
            let mut s = scene_with(n, corona, PlateParams { stepper, dealias, ..PlateParams::default() });
            let id = format!(
                "{n}/{}/{}{}/lean",
                if corona { "corona" } else { "uniform" },
                if stepper == Stepper::Imex { "imex" } else { "exponential" },
                if dealias { "/dealias" } else { "" }
            );
            g.bench_function(BenchmarkId::from_parameter(&id), |b| b.iter(|| s.step_spectra().expect("step")));
        }
    }
    g.finish();
}

/// The `poroelastic` effect's cost: a swelling disc (radius 0.35 N, the
/// `swelling_disc` film and water parameters) with and without the effect,
/// serial lean steps.
fn poro(c: &mut Criterion) {
    let mut g = c.benchmark_group("plate_poro_step");
    g.sample_size(20);
    for n in [256usize] {
        let r = 0.35 * n as f64;
        let p = PlateParams {
            n,
            sub_poisson: 0.25,
            layout: FilmLayout::Disc { radius: r, edge: 3.0 },
            ..PlateParams::default()
        };
        // The `swelling_disc` water parameters (one transport step per plate step).
        let po = PoroParams::default();
        for on in [false, true] {
            let mut s = PlatePipeline::new(&p, ResidualStrainSpec::None, 1).expect("benchmark plate");
            if on {
                s.enable_poro(&po).expect("poroelastic effect");
            }
            s.run(5).expect("warm-up steps");
            let id = format!("{n}/disc/{}/lean", if on { "poroelastic" } else { "off" });
            g.bench_function(BenchmarkId::from_parameter(&id), |b| b.iter(|| s.step_spectra().expect("step")));
        }
    }
    g.finish();
}

criterion_group!(benches, plate, options, poro);
criterion_main!(benches);
