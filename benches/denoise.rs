//! TV denoising on a 512² noisy field, against scikit-image's
//! `denoise_tv_bregman` with the same input and stopping rule
//! (weight 5, eps 1e-3, max_num_iter 100).
//!
//! Run `python3 tools/skimage_bench.py` first: it times scikit-image and
//! stores the input and scikit-image's outputs in `target/tv-bench/`; this
//! benchmark then runs on exactly that input, prints medians, ns per pixel
//! per sweep, the RMS difference to scikit-image and the speed ratio, and
//! finally runs the criterion measurements. Without the files it generates
//! the same input itself (splitmix64 + Box–Muller, as the Python script)
//! and skips the comparisons. `tools/tv_bench.sh` runs both.
//!
//! First of all it prints the time-to-accuracy table: wall time until the
//! certified RMS distance to the ROF minimiser (duality-gap bound,
//! `TvParams::target_error`, `tol = 0`) is ≤ 1e-3 and ≤ 1e-4, for split
//! Bregman and for Chambolle–Pock, μ = 5 (λ = 10), median of
//! `TV_TTA_REPEATS` runs (default 3; 1 for a case whose first run takes
//! over 20 s), capped at 20000 iterations. `TV_BENCH=tta` stops after it.

use biofilm::denoise::{
    SkimageParams, SkimageWorkspace, TvMethod, TvParams, TvSolver, TvWorkspace, denoise_into, denoise_tv_bregman_into,
};
use biofilm::field::Field2;
use biofilm::field_io::read_npy;
use criterion::{Criterion, criterion_group};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

const N: usize = 512;
const SIGMA: f64 = 0.2;
const SEED: u64 = 2024;
const REPEATS: usize = 9;

fn params(isotropic: bool) -> SkimageParams {
    SkimageParams { weight: 5.0, max_num_iter: 100, eps: 1e-3, isotropic }
}

/// splitmix64 stream `k = 1..=count` of `seed`, mapped to (0, 1).
fn uniform(count: usize, seed: u64) -> Vec<f64> {
    (1..=count as u64)
        .map(|k| {
            let mut z = seed.wrapping_add(k.wrapping_mul(0x9E37_79B9_7F4A_7C15));
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            ((z >> 11) as f64 + 0.5) * 2f64.powi(-53)
        })
        .collect()
}

/// A disc of 1 (radius N/4) on 0 plus Gaussian noise, as tools/skimage_bench.py.
fn generated_input() -> Field2 {
    let (u1, u2) = (uniform(N * N, SEED), uniform(N * N, SEED + 1));
    let c = (N / 2) as i64;
    let r2 = ((N / 4) * (N / 4)) as i64;
    Field2::from_fn(N, N, 1.0, |i, j| {
        let (di, dj) = (i as i64 - c, j as i64 - c);
        let clean = if di * di + dj * dj < r2 { 1.0 } else { 0.0 };
        let k = j * N + i;
        clean + SIGMA * (-2.0 * u1[k].ln()).sqrt() * (2.0 * std::f64::consts::PI * u2[k]).cos()
    })
}

fn bench_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target").join("tv-bench")
}

/// The Python script's input when present (checked against ours), else ours.
fn input() -> Field2 {
    let ours = generated_input();
    match read_npy(bench_dir().join("input.npy")) {
        Ok(theirs) if theirs.same_shape(&ours) => {
            let max = theirs.data.iter().zip(&ours.data).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            println!("input: target/tv-bench/input.npy (max |python - rust generator| = {max:.1e})");
            theirs
        }
        _ => {
            println!("input: generated (run tools/skimage_bench.py for the scikit-image comparison)");
            ours
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median wall time of `REPEATS` runs and the iteration count.
fn time(mut run: impl FnMut() -> usize) -> (f64, usize) {
    let mut iterations = 0;
    let t: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let t0 = Instant::now();
            iterations = run();
            t0.elapsed().as_secs_f64()
        })
        .collect();
    (median(t), iterations)
}

fn summary(g: &Field2) {
    let sk: Option<serde_json::Value> =
        std::fs::read_to_string(bench_dir().join("skimage.json")).ok().and_then(|s| serde_json::from_str(&s).ok());
    println!(
        "{:<34} {:>6} {:>10} {:>14} {:>12} {:>16}",
        "method", "sweeps", "median ms", "ns/px/sweep", "vs skimage", "RMS vs skimage"
    );
    let px = (g.nx * g.ny) as f64;
    for (name, iso) in [("isotropic", true), ("anisotropic", false)] {
        let p = params(iso);
        let reference = read_npy(bench_dir().join(format!("skimage_{name}.npy"))).ok();
        let sk_case = sk.as_ref().and_then(|v| v["cases"][name].as_object().cloned());
        if let Some(c) = &sk_case {
            let (w, k) = (c["wall_median_s"].as_f64().unwrap_or(f64::NAN), c["sweeps"].as_u64().unwrap_or(0));
            println!(
                "{:<34} {:>6} {:>10.2} {:>14.2} {:>12} {:>16}",
                format!("scikit-image {name}"),
                k,
                w * 1e3,
                w * 1e9 / (px * k as f64),
                "1.00x",
                "0"
            );
        }
        let mut out = Field2::zeros(0, 0, 1.0);
        let mut ws_sk = SkimageWorkspace::default();
        let (t_sk, k_sk) =
            time(|| denoise_tv_bregman_into(g, &p, &mut ws_sk, &mut out).map(|r| r.iterations).unwrap_or(0));
        let res_sk = out.clone();
        let mut ws = TvWorkspace::default();
        let tv = p.tv_params();
        let (t_sb, k_sb) = time(|| denoise_into(g, &tv, &mut ws, &mut out).map(|r| r.iterations).unwrap_or(0));
        for (label, t, k, res) in
            [("ours, scikit-image mode", t_sk, k_sk, &res_sk), ("ours, split Bregman (ROF)", t_sb, k_sb, &out)]
        {
            let ratio = sk_case.as_ref().and_then(|c| c["wall_median_s"].as_f64()).map(|w| format!("{:.2}x", w / t));
            let rms = reference.as_ref().filter(|r| r.same_shape(res)).map(|r| format!("{:.2e}", r.rms_diff(res)));
            println!(
                "{:<34} {:>6} {:>10.2} {:>14.2} {:>12} {:>16}",
                format!("{label} {name}"),
                k,
                t * 1e3,
                t * 1e9 / (px * k as f64),
                ratio.unwrap_or_else(|| "-".into()),
                rms.unwrap_or_else(|| "-".into())
            );
        }
    }
}

/// Wall time to a certified RMS distance `target` (module docs).
fn time_to_accuracy(g: &Field2) {
    let repeats: usize = std::env::var("TV_TTA_REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(3).max(1);
    let cap = 20_000;
    println!("time to a certified RMS distance to the ROF minimiser (mu = 5, lambda = 10, tol = 0, cap {cap}):");
    println!(
        "{:<12} {:<15} {:>8} {:>11} {:>11} {:>14} {:>6}",
        "TV", "solver", "target", "iterations", "median s", "final bound", "runs"
    );
    for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
        for target in [1e-3, 1e-4] {
            for solver in [TvSolver::SplitBregman, TvSolver::ChambollePock] {
                let p = TvParams {
                    method,
                    solver,
                    tol: 0.0,
                    max_iter: cap,
                    target_error: Some(target),
                    ..TvParams::default()
                };
                let mut ws = TvWorkspace::default();
                let mut out = Field2::zeros(0, 0, 1.0);
                let mut times = Vec::new();
                let mut last = None;
                while times.len() < repeats {
                    let t0 = Instant::now();
                    let r = denoise_into(g, &p, &mut ws, &mut out).expect("valid bench parameters");
                    times.push(t0.elapsed().as_secs_f64());
                    last = Some(r);
                    if times[0] > 20.0 {
                        break;
                    }
                }
                let r = last.expect("one run");
                let runs = times.len();
                println!(
                    "{:<12} {:<15} {:>8.0e} {:>11} {:>11.3} {:>14.2e} {:>6}{}",
                    format!("{method:?}"),
                    format!("{solver:?}"),
                    target,
                    r.iterations,
                    median(times),
                    r.error_bound.unwrap_or(f64::NAN),
                    runs,
                    if r.converged { "" } else { "  (cap reached: target not met)" }
                );
            }
        }
    }
}

fn criterion_benches(c: &mut Criterion) {
    let g = input();
    time_to_accuracy(&g);
    if std::env::var("TV_BENCH").is_ok_and(|v| v == "tta") {
        return;
    }
    summary(&g);
    let mut group = c.benchmark_group("tv512");
    group.sample_size(10);
    let mut out = Field2::zeros(0, 0, 1.0);
    for (name, iso) in [("isotropic", true), ("anisotropic", false)] {
        let p = params(iso);
        let mut ws_sk = SkimageWorkspace::default();
        group.bench_function(format!("skimage_mode_{name}"), |b| {
            b.iter(|| denoise_tv_bregman_into(black_box(&g), &p, &mut ws_sk, &mut out).map(|r| r.iterations))
        });
        let tv = p.tv_params();
        let mut ws = TvWorkspace::default();
        group.bench_function(format!("split_bregman_{name}"), |b| {
            b.iter(|| denoise_into(black_box(&g), &tv, &mut ws, &mut out).map(|r| r.iterations))
        });
    }
    group.finish();
}

criterion_group!(benches, criterion_benches);

fn main() {
    benches();
    Criterion::default().configure_from_args().final_summary();
}
