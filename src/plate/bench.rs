//! Timing helpers for benchmarks and `biofilm study` (not timed tests).

use std::time::Instant;

use super::{PlateError, PlateParams, PlatePipeline, ResidualStrainSpec};

/// One timing measurement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepTiming {
    /// Grid size.
    pub n: usize,
    /// Whether the rayon pool was used.
    pub parallel: bool,
    /// Whether the variable-modulus (corona) stages ran.
    pub variable_modulus: bool,
    /// Median wall time per step, milliseconds.
    pub ms_per_step: f64,
}

/// Median milliseconds per step over `reps` batches of `steps` steps
/// ([`PlatePipeline::run`]: lean steps, the last of a batch storing the
/// fields), for a compressed disc on an `n × n` grid (after 5 warm-up
/// steps). With
/// `variable_modulus`, a soft-corona layout adds the bending-remainder stage.
pub fn ms_per_step(
    n: usize,
    parallel: bool,
    variable_modulus: bool,
    steps: usize,
    reps: usize,
) -> Result<StepTiming, PlateError> {
    let r = 0.35 * n as f64;
    let p = PlateParams {
        n,
        parallel: Some(parallel),
        layout: if variable_modulus {
            super::FilmLayout::Corona { core_radius: 0.5 * r, radius: r, edge: 3.0, corona_ratio: 0.2 }
        } else {
            super::FilmLayout::Uniform
        },
        ..PlateParams::default()
    };
    let mut s = PlatePipeline::new(&p, ResidualStrainSpec::Disc { radius: r, edge: 3.0, strain: 0.06 }, 1)?;
    s.run(5)?;
    let mut times = Vec::with_capacity(reps.max(1));
    for _ in 0..reps.max(1) {
        let t0 = Instant::now();
        s.run(steps.max(1))?;
        times.push(t0.elapsed().as_secs_f64() * 1e3 / steps.max(1) as f64);
    }
    times.sort_by(f64::total_cmp);
    Ok(StepTiming { n, parallel, variable_modulus, ms_per_step: times[times.len() / 2] })
}

/// The benchmark table: 256² and 512², serial and parallel, uniform and
/// variable modulus.
pub fn timing_table(steps: usize, reps: usize) -> Result<Vec<StepTiming>, PlateError> {
    let mut out = Vec::new();
    for n in [256, 512] {
        for variable in [false, true] {
            for parallel in [false, true] {
                out.push(ms_per_step(n, parallel, variable, steps, reps)?);
            }
        }
    }
    Ok(out)
}
