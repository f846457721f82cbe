//! TV denoising study: the stopping tolerance of split-Bregman ROF
//! (isotropic, μ = 5, λ = 10; paper §3.3, Goldstein & Osher 2009).
//!
//! The case is the module's synthetic image: a unit square on 0 with
//! Gaussian noise σ = 0.1. The reference is the same solve stopped at an
//! RMS change of 1e-10 between iterations. Split Bregman is ADMM on the ROF
//! problem, whose iterates approach the minimiser at O(1/k) while the
//! change per iteration falls as O(1/k²): stopping when the change is
//! below `tol` leaves an error ∝ √tol, order 1/2. The stopping rule (the
//! one scikit-image uses) therefore says little about accuracy: at the
//! default 1e-4 the result is still 3.5e-3 RMS from the minimiser.

use super::timing::time_repeats;
use super::{Sample, StudyError, StudyOptions, StudyReport, Sweep, model_error};
use crate::denoise::test_images::{Synthetic, rms};
use crate::denoise::{TvParams, denoise};

/// RMS distance to the converged minimiser a recommended tolerance must reach
/// (field units; the image's jump is 1): the agreement with scikit-image
/// asked for in `docs/performance.md`.
pub const TOLERANCE: f64 = 1e-3;

/// Runs the TV study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let n = if opts.quick { 128 } else { 256 };
    let img = Synthetic::square(n, n / 2, 0.1, 3);
    let base = TvParams { max_iter: 100_000, ..TvParams::default() };
    let (reference, _) = denoise(&img.noisy, &TvParams { tol: 1e-10, ..base })
        .map_err(|e| model_error("tv", "tol (reference)", 1e-10, e))?;
    let tols: &[f64] = if opts.quick { &[1e-4, 1e-5, 1e-6, 1e-7] } else { &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] };
    let mut samples = Vec::new();
    for &tol in tols {
        let (time, (u, _)) = time_repeats(opts.repeats, || denoise(&img.noisy, &TvParams { tol, ..base }))
            .map_err(|e| model_error("tv", "denoise.tol", tol, e))?;
        samples.push(Sample { setting: tol, h: tol, error: rms(&u, &reference), time });
    }
    Ok(StudyReport {
        name: "tv".into(),
        case: format!(
            "{n}² unit square (side {}) on 0 with Gaussian noise σ = 0.1; isotropic TV, μ = 5, λ = 10",
            n / 2
        ),
        error: "RMS distance to the solve stopped at an RMS change of 1e-10".into(),
        sweeps: vec![Sweep {
            knob: "denoise.tol".into(),
            h_label: "tol".into(),
            theory_order: 0.5,
            theory_note: "ADMM: error O(1/k), change per iteration O(1/k²)".into(),
            tolerance: TOLERANCE,
            floor: 0.0,
            order_is_lower_bound: false,
            samples,
        }],
        preset_defaults: vec![("denoise.tol".into(), format!("{:e}", TvParams::default().tol))],
        wall_s: 0.0,
        figures: Vec::new(),
    })
}
