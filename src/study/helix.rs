//! Helix study: the time step of the Fig. 4 scene (bundled `helix_tube`:
//! a twisted, growing filament clamped in a tube), through the helical
//! instability.
//!
//! The case is `helix_tube` with n = 60 (so the sweep stays cheap) run to
//! t = 12 (L_f from 20.15 to 20.75, just past the onset at L_f ≈ 20.55,
//! while the helix grows from the noise). The error is the largest node
//! distance at t = 12 from a reference run at the smallest Δt / 8, over the
//! tube radius. Damping is implicit (backward Euler) and node insertion
//! happens at the first step an edge passes the split length, so the scheme
//! is formally first order; both terms have small constants here (slow,
//! lightly damped motion), and the measured order rises from about 0.6 at
//! Δt = 2e-3 to about 1.9 at 1.25e-4 as the second-order Verlet error
//! takes over (`biofilm study helix`: errors 1.15e-3, 7.3e-4, 4.8e-4,
//! 1.5e-4, 3.9e-5). The theory is therefore stated as a lower bound.

use super::timing::time_repeats;
use super::{Sample, StudyError, StudyOptions, StudyReport, Sweep, max_distance, model_error, rod_preset_at};
use crate::math::DVec3;

/// Relative accuracy (of the tube radius) a recommended step must reach.
pub const TOLERANCE: f64 = 0.01;

/// Simulated time at which runs are compared.
const T: f64 = 12.0;

/// Node positions of the n = 60 `helix_tube` filament at `T` with step `dt`.
pub fn helix_at_t(dt: f64) -> Result<Vec<DVec3>, String> {
    rod_preset_at("helix_tube", &["rod.n=60".to_string()], dt, T).map(|(x, _)| x)
}

/// Runs the helix study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let dts: &[f64] = if opts.quick { &[1e-3, 5e-4, 2.5e-4] } else { &[2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4] };
    let dt_ref = dts[dts.len() - 1] / 8.0;
    let reference = helix_at_t(dt_ref).map_err(|e| model_error("helix", "dt (reference)", dt_ref, e))?;
    let mut samples = Vec::new();
    for &dt in dts {
        let (time, x) = time_repeats(opts.repeats, || helix_at_t(dt)).map_err(|e| model_error("helix", "dt", dt, e))?;
        if x.len() != reference.len() {
            return Err(model_error("helix", "dt", dt, "a different number of nodes than the reference (insertion)"));
        }
        // Tube radius 1: the distance is relative to it.
        let err = max_distance(&x, &reference);
        samples.push(Sample { setting: dt, h: dt, error: err, time });
    }
    Ok(StudyReport {
        name: "helix".into(),
        case: format!("bundled helix_tube (Fig. 4) with n = 60, to t = {T} (L_f 20.15 → 20.75, through the onset)"),
        error: format!("max node distance at t = {T} to a reference run at Δt = {dt_ref:e}, over the tube radius"),
        sweeps: vec![Sweep {
            knob: "dt".into(),
            h_label: "Δt".into(),
            theory_order: 1.0,
            theory_note: "implicit damping, step-wise node insertion: ≥ 1, Verlet's 2 once those are small".into(),
            tolerance: TOLERANCE,
            floor: 0.0,
            order_is_lower_bound: true,
            samples,
        }],
        preset_defaults: vec![("dt".into(), "1e-3 (helix_tube)".into())],
        wall_s: 0.0,
        figures: Vec::new(),
    })
}
