//! Plate study: the time step against the linear growth rate.
//!
//! A single Fourier mode (k = 0.59 on a 64² grid, dx = 1) under uniform
//! uniaxial compression N = 2 N_c grows at the Huang–Hong–Suo rate
//! `s(k) = C(h_v/η_v)(σ₀ h k² − D k⁴) − μ_v/η_v` (Huang, Hong & Suo 2005; `docs/paper-notes.md`). The
//! semi-implicit (IMEX Euler) step is first order in Δt; the stress
//! stabiliser (`plate.stress_stab`), which keeps large steps stable in the
//! nonlinear regime, adds a first-order term of its own, so both curves are
//! shown. The exponential stepper (`plate.stepper = "exponential"`, ETD1
//! about the mean stress) integrates this linear problem exactly: its
//! curve sits at round-off at every Δt (the stabiliser acts on `σ − σ̄`,
//! which is zero here), which is what "its onset selects λ_m at any Δt"
//! rests on. The grid is not swept: a single mode is represented exactly by
//! the spectral method (the error is round-off at any N); the cost per step
//! against N is the `plate` criterion benchmark.

use super::timing::time_repeats;
use super::{Sample, StudyError, StudyOptions, StudyReport, Sweep, model_error};
use crate::field::Field2;
use crate::plate::{PlateParams, PlatePipeline, ResidualStrain, Stepper};
use std::f64::consts::PI;

/// Relative accuracy of the growth rate a recommended setting must reach.
pub const TOLERANCE: f64 = 0.02;

const N: usize = 64;
const MODE: usize = 6;
/// Simulated time over which the rate is measured.
const T: f64 = 25.6;

/// Measured growth rate of mode (MODE, 0) and the theoretical rate.
pub fn growth_rate(dt: f64, stress_stab: f64, stepper: Stepper) -> Result<(f64, f64), crate::plate::PlateError> {
    let p = PlateParams { n: N, dt, noise: 0.0, parallel: Some(false), stress_stab, stepper, ..PlateParams::default() };
    let sigma0 = 2.0 * p.groups(0.0).n_c / p.thickness;
    let res = ResidualStrain::uniaxial_stress(N, p.dx, sigma0, p.young, p.poisson);
    let mut s = PlatePipeline::new(&p, res, 0)?;
    let xi = Field2::from_fn(N, N, p.dx, |i, _| 1e-7 * (2.0 * PI * (MODE * i) as f64 / N as f64).cos());
    s.set_deflection(&xi)?;
    let amp = |s: &PlatePipeline| s.state().xi_hat[MODE * N].norm();
    let a0 = amp(&s);
    let steps = (T / dt).round() as usize;
    s.run(steps)?;
    let measured = (amp(&s) / a0).ln() / (steps as f64 * dt);
    let k = 2.0 * PI * MODE as f64 / (N as f64 * p.dx);
    Ok((measured, p.growth_rate(sigma0 * p.thickness, k)))
}

/// Errors of the exponential stepper at or below this are round-off.
const EXACT_FLOOR: f64 = 1e-9;

fn dt_sweep(opts: &StudyOptions, stress_stab: f64, stepper: Stepper) -> Result<Sweep, StudyError> {
    let dts: &[f64] = if opts.quick { &[3.2, 1.6, 0.8, 0.4] } else { &[6.4, 3.2, 1.6, 0.8, 0.4, 0.2, 0.1, 0.05] };
    let exponential = stepper == Stepper::Exponential;
    let knob = match (exponential, stress_stab > 0.0) {
        (true, _) => "dt (exponential stepper)",
        (false, true) => "dt (stress_stab = 1)",
        (false, false) => "dt (stress_stab = 0)",
    };
    let mut samples = Vec::new();
    for &dt in dts {
        let (time, (meas, theory)) = time_repeats(opts.repeats, || growth_rate(dt, stress_stab, stepper))
            .map_err(|e| model_error("plate", knob, dt, e))?;
        samples.push(Sample { setting: dt, h: dt, error: ((meas - theory) / theory).abs(), time });
    }
    let (theory_order, theory_note, floor) = if exponential {
        (0.0, "ETD1: exact for the linear problem under a uniform stress (round-off at any Δt)", EXACT_FLOOR)
    } else {
        (1.0, "IMEX Euler: stiff linear terms implicit, stresses explicit", 0.0)
    };
    Ok(Sweep {
        tolerance: TOLERANCE,
        floor,
        order_is_lower_bound: false,
        knob: knob.into(),
        h_label: "Δt".into(),
        theory_order,
        theory_note: theory_note.into(),
        samples,
    })
}

/// Runs the plate study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let sweeps = vec![
        dt_sweep(opts, 1.0, Stepper::Imex)?,
        dt_sweep(opts, 0.0, Stepper::Imex)?,
        dt_sweep(opts, 1.0, Stepper::Exponential)?,
    ];
    let d = PlateParams::default();
    Ok(StudyReport {
        name: "plate".into(),
        case: format!(
            "one Fourier mode k = 2π·{MODE}/{N} (64², dx = 1, default film and substrate) under uniform \
             uniaxial compression N = 2N_c, growth measured over t = {T}"
        ),
        error: "|s_measured − s(k)|/|s(k)|, s(k) the Huang–Hong–Suo linear rate".into(),
        sweeps,
        preset_defaults: vec![
            ("plate.dt".into(), format!("{} (default); the wrinkle presets set their own", d.dt)),
            ("plate.stress_stab".into(), format!("{}", d.stress_stab)),
            ("plate.stepper".into(), format!("{:?} (default)", d.stepper).to_lowercase()),
        ],
        wall_s: 0.0,
        figures: Vec::new(),
    })
}
