//! Poroelastic study: the column's resolution against Terzaghi's series,
//! and the in-plane film's time step against the free-swelling time
//! constant (`docs/poroelastic.md`).
//!
//! - `poro column nz`: a layer drained at the top, sealed at the bottom,
//!   under a step load (c = 1, H = 1), forward Euler at `c dt/dz² = 0.4`;
//!   error: the largest relative error of the degree of consolidation
//!   `U(T)` at `T = 0.05, 0.2, 0.5`. Finite volumes with a fixed `c dt/dz²`
//!   are second order in `dz` (the time error is `O(dt) = O(dz²)`).
//! - `dt (poro intake)`: a uniform layer swelling through the agar with
//!   the `swelling_disc` parameters at a small osmotic pressure (linear
//!   regime); error: `|τ_measured − τ|/τ` with `τ = h/(L_a M_s)`, measured
//!   from the deficit at `t = 2τ`. The intake is backward Euler: first
//!   order, `τ_dt = dt/ln(1 + dt/τ)`.

use super::timing::time_repeats;
use super::{Sample, StudyError, StudyOptions, StudyReport, Sweep};
use crate::plate::PlateParams;
use crate::plate::poro::column::{Column, End, terzaghi_degree};
use crate::plate::poro::{Law, PoroFilm, PoroParams};

/// Relative accuracy a recommended setting must reach.
pub const TOLERANCE: f64 = 0.01;

/// Largest relative error of `U(T)` of a column of `nz` cells.
pub fn terzaghi_error(nz: usize) -> f64 {
    let mut col = Column::new(nz, 1.0, 1.0, 1.0, 1.0, End::Sealed, End::Drained { potential: 0.0 });
    let mut worst = 0.0f64;
    for tf in [0.05, 0.2, 0.5] {
        col.run_to(tf, 0.8 * col.stable_dt());
        let u = terzaghi_degree(tf);
        worst = worst.max((-col.total() - u).abs() / u);
    }
    worst
}

/// Relative error of the free-swelling time constant at the step `dt`.
pub fn intake_error(dt: f64) -> Result<f64, String> {
    let p = PoroParams { osmotic_pressure: 1e-3, ..PoroParams::default() };
    let plate = PlateParams { n: 8, ..PlateParams::default() };
    let law = Law::new(&p, &plate);
    let n2 = 64;
    let s = vec![1.0 - p.phi0; n2];
    let mut f = PoroFilm::new(8, 1.0, law, s.clone(), vec![p.phi0; n2], s);
    let m_s = law.swelling_modulus(p.phi0, 1.0);
    let tau = 1.0 / (p.agar_conductance * m_s);
    // Thickness at equilibrium: h = s/(1 − φ_eq).
    let h_inf = (1.0 - p.phi0) / (1.0 - law.equilibrium_phi(1.0));
    let steps = (2.0 * tau / dt).round() as usize;
    for _ in 0..steps {
        f.step(dt).map_err(|c| format!("{} = {} at ({}, {})", c.quantity, c.value, c.i, c.j))?;
    }
    let t = steps as f64 * dt;
    let d0 = h_inf - 1.0;
    let d = h_inf - f.height(0);
    let measured = t / (d0 / d).ln();
    Ok((measured - tau).abs() / tau)
}

fn column_sweep(opts: &StudyOptions) -> Result<Sweep, StudyError> {
    let nzs: &[usize] = if opts.quick { &[10, 20, 40, 80] } else { &[5, 10, 20, 40, 80, 160, 320] };
    let mut samples = Vec::new();
    for &nz in nzs {
        let (time, e) = time_repeats(opts.repeats, || Ok::<_, StudyError>(terzaghi_error(nz)))?;
        samples.push(Sample { setting: nz as f64, h: 1.0 / nz as f64, error: e, time });
    }
    Ok(Sweep {
        knob: "poro column nz (Terzaghi)".into(),
        h_label: "1/nz".into(),
        theory_order: 2.0,
        theory_note: "finite volumes, two-point fluxes, forward Euler at fixed c dt/dz²".into(),
        tolerance: TOLERANCE,
        floor: 0.0,
        order_is_lower_bound: false,
        samples,
    })
}

fn intake_sweep(opts: &StudyOptions) -> Result<Sweep, StudyError> {
    // The in-plane transport is explicit: 4 dt c/dx² ≤ 1 allows dt ≤ 7.4 on
    // the default film (dt = 8 gives 1.08).
    let dts: &[f64] = if opts.quick { &[4.0, 2.0, 1.0, 0.5] } else { &[4.0, 2.0, 1.0, 0.5, 0.25, 0.125] };
    let knob = "dt (poro intake)";
    let mut samples = Vec::new();
    for &dt in dts {
        let (time, e) =
            time_repeats(opts.repeats, || intake_error(dt)).map_err(|e| super::model_error("poro", knob, dt, e))?;
        samples.push(Sample { setting: dt, h: dt, error: e, time });
    }
    Ok(Sweep {
        knob: knob.into(),
        h_label: "Δt".into(),
        theory_order: 1.0,
        theory_note: "backward Euler on the intake, linearised about the old state".into(),
        tolerance: TOLERANCE,
        floor: 0.0,
        order_is_lower_bound: false,
        samples,
    })
}

/// Runs the poroelastic study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let sweeps = vec![column_sweep(opts)?, intake_sweep(opts)?];
    let d = PoroParams::default();
    let g = d.groups(&PlateParams::default(), 2.0);
    Ok(StudyReport {
        name: "poro".into(),
        case: format!(
            "Terzaghi's consolidation of a layer drained at the top (c = 1, H = 1, c dt/dz² = 0.4); free swelling \
             of a uniform film through the agar with the default [poro] (τ = h/(L_a M_s) = {:.1})",
            g.t_intake
        ),
        error: "relative error against the closed form: U(T) at T = 0.05, 0.2, 0.5 (column); τ (intake)".into(),
        sweeps,
        preset_defaults: vec![("dt".into(), "2 (swelling_disc, swelling_corona)".into())],
        wall_s: 0.0,
        figures: Vec::new(),
    })
}
