//! Channel-flow study: grid resolution of the embedded corner-flow Stokes
//! solve against the fully developed rectangular-duct series (Bruus,
//! Theoretical Microfluidics, eq. 3.48) far from the bend.
//!
//! The MAC (staggered) discretisation with second-order wall closures is
//! order 2 in the cell size. The error measure is
//! [`crate::flow::corner::study`]'s far-field error: the worse of the inlet
//! and outlet sections, relative to the series for the same discrete
//! pressure gradient.

use super::timing::time_repeats;
use super::{Sample, StudyError, StudyOptions, StudyReport, Sweep, model_error};
use crate::flow::corner::CornerChannel;
use crate::flow::corner::StokesParams;
use crate::flow::corner::study::convergence_study;

/// Relative far-field error a recommended resolution must reach.
pub const TOLERANCE: f64 = 0.02;

/// The reference channel: W = 1, H = 1/2, arms 3W.
pub fn channel() -> CornerChannel {
    CornerChannel { width: 1.0, depth: 0.5, inlet_length: 3.0, outlet_length: 3.0 }
}

/// Runs the flow study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let c = channel();
    let base = StokesParams::default();
    let ns: &[usize] = if opts.quick { &[8, 12, 16] } else { &[8, 12, 16, 24, 32] };
    let mut samples = Vec::new();
    for &n in ns {
        let (time, rows) = time_repeats(opts.repeats, || convergence_study(&c, &[n], &base))
            .map_err(|e| model_error("flow", "flow.cells_across_width", n as f64, e))?;
        let r = &rows[0];
        samples.push(Sample { setting: n as f64, h: r.h, error: r.inlet_error.max(r.outlet_error), time });
    }
    Ok(StudyReport {
        name: "flow".into(),
        case: "Stokes flow in a 90° bend of a rectangular channel, W = 1, H = 1/2, arms 3W".into(),
        error: "max over the two far-field sections of |u_h − u_series|/u_series,max (same pressure gradient)".into(),
        sweeps: vec![Sweep {
            knob: "flow.cells_across_width".into(),
            h_label: "Δx/W".into(),
            theory_order: 2.0,
            theory_note: "staggered (MAC) finite volumes with second-order wall closures".into(),
            tolerance: TOLERANCE,
            floor: 0.0,
            order_is_lower_bound: false,
            samples,
        }],
        preset_defaults: vec![(
            "StokesParams::cells_across_width".into(),
            format!("{} (1.06% far-field error)", base.cells_across_width),
        )],
        wall_s: 0.0,
        figures: Vec::new(),
    })
}
