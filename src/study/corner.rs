//! Corner-flow thread study: the time step of the Fig. 7 thread (bundled
//! `corner_flow` preset, paper η = 3000) moved by Cox drag in the embedded
//! Stokes flow.
//!
//! The error is the largest node distance at t = 10, when the free end
//! passes the opposite corner, from a reference run at the smallest Δt / 8,
//! relative to the thread length. Cox drag is applied implicitly (backward
//! Euler on the velocity, so the step stays stable at any η), which makes
//! the scheme first order in Δt.

use super::timing::time_repeats;
use super::{Sample, StudyError, StudyOptions, StudyReport, Sweep, max_distance, model_error, rod_preset_at};
use crate::math::DVec3;

/// Relative accuracy a recommended step must reach.
pub const TOLERANCE: f64 = 0.01;

/// Simulated time at which runs are compared: the free end is at the
/// opposite corner (closest approach at t ≈ 10–11).
const T: f64 = 10.0;

/// Node positions of the `corner_flow` thread at time `T` with step `dt`, and its length.
pub fn thread_at_t(dt: f64) -> Result<(Vec<DVec3>, f64), String> {
    rod_preset_at("corner_flow", &[], dt, T)
}

/// Runs the corner study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let dts: &[f64] = if opts.quick { &[4e-3, 2e-3, 1e-3] } else { &[1.6e-2, 8e-3, 4e-3, 2e-3, 1e-3, 5e-4] };
    let dt_ref = dts[dts.len() - 1] / 8.0;
    let (reference, length) = thread_at_t(dt_ref).map_err(|e| model_error("corner", "dt (reference)", dt_ref, e))?;
    let mut samples = Vec::new();
    for &dt in dts {
        let (time, (x, _)) =
            time_repeats(opts.repeats, || thread_at_t(dt)).map_err(|e| model_error("corner", "dt", dt, e))?;
        let err = max_distance(&x, &reference) / length;
        samples.push(Sample { setting: dt, h: dt, error: err, time });
    }
    Ok(StudyReport {
        name: "corner".into(),
        case: format!(
            "bundled corner_flow preset (Fig. 7: α' = 1, β' = 0.358, n = 100, η = 3000, κ = 0.05; eta_scale = 1/2000), t = {T}"
        ),
        error: format!("max node distance at t = {T} to a reference run at Δt = {dt_ref:e}, over the thread length"),
        sweeps: vec![Sweep {
            knob: "dt".into(),
            h_label: "Δt".into(),
            theory_order: 1.0,
            theory_note: "implicit (backward Euler) Cox drag".into(),
            tolerance: TOLERANCE,
            floor: 0.0,
            order_is_lower_bound: false,
            samples,
        }],
        preset_defaults: vec![("dt".into(), "1e-3 (corner_flow, the paper's Δt')".into())],
        wall_s: 0.0,
        figures: Vec::new(),
    })
}
