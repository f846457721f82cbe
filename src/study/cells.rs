//! Cells study: the tolerance of the quasi-steady nutrient solve and the
//! ensemble size of the averaged residual strain (paper §3.2–3.3).
//!
//! - `cells.tol`: the nutrient solve (Monod uptake, multigrid V-cycles from
//!   a cold start) on the benchmark colony (64², 8 layers over 6 of agar,
//!   after 8 automaton steps), against the same solve to tol = 1e-13.
//!   The error is proportional to the residual the solve leaves, which is
//!   below the tolerance by up to the factor one V-cycle gains (about 10):
//!   order at least 1, with steps.
//! - `cells.tol (warm, 8 steps)`: what the rules see in a run. The
//!   benchmark colony is grown 8 steps with the solves at that tolerance,
//!   each warm-started from the step before, then the next step's nutrient
//!   and waste solves (from the fields those steps left, at the same
//!   tolerance) are compared with the same solves converged to 1e-13 on
//!   the same colony. The time is the median wall time of the 8 automaton
//!   steps, so it includes the rules and shows what the tolerance saves
//!   in a whole step. (1e-7 is not in the list: on this colony it takes
//!   the same V-cycles as 1e-6, a repeated point.)
//! - `cells.ensemble`: `ε^{0,av}_xx` averaged over N members from the same
//!   configuration, against an independent average over N_ref members.
//!   Monte Carlo: the RMS error falls as N^{-1/2} (order 1/2 in 1/N) until N
//!   nears N_ref.

use super::timing::{Timing, time_repeats};
use super::{Sample, StudyError, StudyOptions, StudyReport, Sweep, model_error};
use crate::cells::bench::bench_params;
use crate::cells::ensemble::ensemble_strain;
use crate::cells::{CellsParams, CellsPipeline, Chemistry};

/// Nutrient error (relative to the reservoir concentration) a recommended tolerance must reach.
pub const TOLERANCE_TOL: f64 = 1e-4;
/// Relative RMS error of `ε^{0,av}` a recommended ensemble must reach.
pub const TOLERANCE_ENSEMBLE: f64 = 0.3;

fn scene(opts: &StudyOptions) -> Result<CellsPipeline, StudyError> {
    let p = bench_params(if opts.quick { 32 } else { 64 }, 8);
    let mut s = CellsPipeline::new(&p, 11).map_err(|e| model_error("cells", "setup", 0.0, e))?;
    for _ in 0..8 {
        s.step().map_err(|e| model_error("cells", "setup", 0.0, e))?;
    }
    Ok(s)
}

/// Nutrient field of a cold-start solve at tolerance `tol` on `s`'s colony.
fn nutrient(s: &CellsPipeline, tol: f64) -> Vec<f64> {
    let p = CellsParams { tol, max_cycles: 10_000, ..s.params().clone() };
    let mut chem = Chemistry::new(&p);
    chem.set_geometry(s.colony(), &p);
    chem.solve_nutrient(&p);
    chem.c_n
}

fn tol_sweep(opts: &StudyOptions, s: &CellsPipeline) -> Result<Sweep, StudyError> {
    let reference = nutrient(s, 1e-13);
    let c0 = s.params().c_reservoir;
    let tols: &[f64] = if opts.quick { &[1e-3, 1e-4, 1e-5, 1e-6] } else { &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] };
    let mut samples = Vec::new();
    for &tol in tols {
        let (time, c) = time_repeats(opts.repeats, || Ok::<_, StudyError>(nutrient(s, tol)))?;
        let err = max_abs_diff(&c, &reference) / c0;
        if !err.is_finite() {
            return Err(model_error("cells", "cells.tol", tol, "non-finite nutrient field"));
        }
        samples.push(Sample { setting: tol, h: tol, error: err, time });
    }
    Ok(Sweep {
        knob: "cells.tol".into(),
        h_label: "tol".into(),
        theory_order: 1.0,
        theory_note: "error ∝ residual left; a V-cycle cuts it ~10×, so the stop overshoots: ≥ 1".into(),
        tolerance: TOLERANCE_TOL,
        floor: 1e-12,
        order_is_lower_bound: true,
        samples,
    })
}

/// Growth steps before the warm-start error is measured.
const WARM_STEPS: usize = 8;

/// Max error of the next step's solves at `s`'s tolerance, warm-started
/// from its fields, against converged ones on the same colony:
/// `max(|Δc_n|/c_reservoir, |Δc_w|/max c_w)`.
fn warm_error(s: &CellsPipeline) -> f64 {
    let p = s.params();
    let tight = CellsParams { tol: 1e-13, max_cycles: 10_000, ..p.clone() };
    let mut warm = s.chemistry().clone();
    warm.set_geometry(s.colony(), p);
    let mut exact = warm.clone();
    warm.solve_nutrient(p);
    exact.solve_nutrient(&tight);
    let mut err = max_abs_diff(&warm.c_n, &exact.c_n) / p.c_reservoir;
    if p.k_w > 0.0 {
        warm.solve_waste(p);
        exact.solve_waste(&tight);
        let scale = exact.c_w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if scale > 0.0 {
            err = err.max(max_abs_diff(&warm.c_w, &exact.c_w) / scale);
        }
    }
    err
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

const WARM_KNOB: &str = "cells.tol (warm, 8 steps)";

fn warm_sweep(opts: &StudyOptions) -> Result<Sweep, StudyError> {
    let n = if opts.quick { 32 } else { 64 };
    let tols: &[f64] = if opts.quick { &[1e-3, 1e-4, 1e-6] } else { &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6] };
    let mut samples = Vec::new();
    for &tol in tols {
        let p = CellsParams { tol, ..bench_params(n, 8) };
        let fail = |what: &'static str| move |e| model_error("cells", WARM_KNOB, tol, format!("{what}: {e}"));
        let mut s = CellsPipeline::new(&p, 11).map_err(fail("setup"))?;
        let mut per_step = Vec::with_capacity(WARM_STEPS);
        for _ in 0..WARM_STEPS {
            let t0 = std::time::Instant::now();
            s.step().map_err(fail("step"))?;
            per_step.push(t0.elapsed().as_secs_f64());
        }
        let time = Timing::of(per_step).ok_or_else(|| model_error("cells", WARM_KNOB, tol, "no steps"))?;
        let err = warm_error(&s);
        if !err.is_finite() {
            return Err(model_error("cells", WARM_KNOB, tol, "non-finite field"));
        }
        samples.push(Sample { setting: tol, h: tol, error: err, time });
    }
    Ok(Sweep {
        knob: WARM_KNOB.into(),
        h_label: "tol".into(),
        theory_order: 1.0,
        theory_note: "as cells.tol, from warm starts: ≥ 1".into(),
        tolerance: TOLERANCE_TOL,
        floor: 1e-12,
        order_is_lower_bound: true,
        samples,
    })
}

fn ensemble_sweep(opts: &StudyOptions, s: &CellsPipeline) -> Result<Sweep, StudyError> {
    let start = s.ensemble_start();
    let n_ref = if opts.quick { 128 } else { 1024 };
    let reference = ensemble_strain(&start, n_ref, 1_000_003, 0).eps_xx;
    let ref_rms = reference.data.iter().map(|v| v * v).sum::<f64>().sqrt() / (reference.data.len() as f64).sqrt();
    if !(ref_rms > 0.0) {
        return Err(model_error("cells", "cells.ensemble", n_ref as f64, "the reference strain is zero"));
    }
    let ns: &[usize] = if opts.quick { &[2, 8, 32] } else { &[1, 2, 4, 8, 16, 32, 64] };
    let mut samples = Vec::new();
    for &n in ns {
        let (time, e) = time_repeats(opts.repeats, || Ok::<_, StudyError>(ensemble_strain(&start, n, 5, 0)))?;
        let err = e.eps_xx.rms_diff(&reference) / ref_rms;
        samples.push(Sample { setting: n as f64, h: 1.0 / n as f64, error: err, time });
    }
    Ok(Sweep {
        knob: "cells.ensemble".into(),
        h_label: "1/N".into(),
        theory_order: 0.5,
        theory_note: format!("Monte Carlo, N^-1/2 (reference: an independent {n_ref}-member average)"),
        tolerance: TOLERANCE_ENSEMBLE,
        floor: 0.0,
        order_is_lower_bound: false,
        samples,
    })
}

/// Runs the cells study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let s = scene(opts)?;
    let sweeps = vec![tol_sweep(opts, &s)?, warm_sweep(opts)?, ensemble_sweep(opts, &s)?];
    let d = CellsParams::default();
    Ok(StudyReport {
        name: "cells".into(),
        case: format!(
            "benchmark colony ({}², 8 layers over 6 of agar, disc inoculum), after 8 automaton steps",
            s.params().nx
        ),
        error: "cells.tol: max |c_n − c_n,ref|/c_reservoir; cells.tol (warm): the same, and max |c_w − c_w,ref|/max c_w,ref, \
                after 8 steps at that tolerance; cells.ensemble: RMS(ε_xx − ε_xx,ref)/RMS(ε_xx,ref)".into(),
        sweeps,
        preset_defaults: vec![
            ("cells.tol".into(), format!("{:e}", d.tol)),
            (WARM_KNOB.into(), format!("{:e}", d.tol)),
            ("cells.ensemble".into(), "16 (cells_fig8)".into()),
        ],
        wall_s: 0.0,
        figures: Vec::new(),
    })
}
