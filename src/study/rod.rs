//! Rod engine study: node count, time step and projection tolerance.
//!
//! - `rod.n`: static tip deflection of a cantilever under a small tip load
//!   against `δ = PL³/(3α)` (reached by damped dynamics). The Voronoi
//!   curvature of Bergou et al. is a centred difference: order 2 in 1/n.
//! - `dt`: a free–free rod released from a bent shape, node positions at
//!   `T` against a reference run at `Δt_min/8` (SHAKE). Verlet with the
//!   SHAKE projection (`symplectic`) is order 2; the paper's fast projection
//!   (`fast`, Goldenthal's constraint directions at the predicted state) is
//!   order 1.
//! - `rod.projection_tol`: the same free rod at a fixed Δt, against a
//!   reference with tolerance 1e-13: order 1 (the position error is bounded
//!   by the constraint residual the solve leaves).

use super::timing::time_repeats;
use super::{Sample, StudyError, StudyOptions, StudyReport, Sweep, max_distance, model_error};
use crate::math::DVec3;
use crate::rod::forces::{Damping, EndLoad};
use crate::rod::projection::ProjectionMethod;
use crate::rod::stages::Stage;
use crate::rod::{EndParams, InitialShape, RodEffects, RodParams, RodPipeline, StageError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Relative accuracy a recommended rod setting must reach.
pub const TOLERANCE: f64 = 1e-2;

fn rng() -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(7)
}

fn effects(forces: Vec<Box<dyn Stage>>, damping: Option<f64>) -> RodEffects {
    RodEffects {
        forces,
        implicit: damping.map(|rate| Box::new(Damping { rate }) as Box<dyn Stage>).into_iter().collect(),
        ..Default::default()
    }
}

/// Static tip deflection of a clamped–free rod of length 1, α = 1, unit
/// line density, under a transverse tip load `load`, reached by critically
/// damped dynamics (dynamic relaxation) at 0.4 × the bending step limit.
/// `Ok(None)` if it has not come to rest (relative change < 1e-9 per 0.2
/// time units) within 80 time units.
pub fn cantilever_deflection(n: usize, load: f64) -> Result<Option<f64>, StageError> {
    let p = RodParams { n, length: 1.0, alpha: 1.0, mass: 1.0 / (n as f64 + 2.0), ..RodParams::default() };
    let h = 0.4 * p.bending_step_limit();
    // Critical damping of the first mode, ω₁ = 3.516 √(α/(μL⁴)), μ ≈ 1.
    let rate = 2.0 * 3.516;
    let f = EndLoad { force: DVec3::new(load, 0.0, 0.0), node: -1 };
    let mut pipe = RodPipeline::new(p, h, effects(vec![Box::new(f)], Some(rate)), &mut rng())?;
    let mut last = 0.0;
    let window = (0.2 / h) as usize;
    for _ in 0..400 {
        for _ in 0..window {
            pipe.step()?;
        }
        let tip = pipe.world.rod.x.last().map_or(0.0, |x| x.x);
        if (tip - last).abs() < 1e-9 * tip.abs() {
            return Ok(Some(tip));
        }
        last = tip;
    }
    Ok(None)
}

/// Node positions at `t_end` of a free–free rod (n = 20, length 1, α = 1,
/// unit line density) released at rest from a bow of 0.1, undamped, with
/// step `dt`.
pub fn free_rod_positions(method: ProjectionMethod, dt: f64, tol: f64, t_end: f64) -> Result<Vec<DVec3>, StageError> {
    let p = free_rod_params(method, tol);
    let mut pipe = RodPipeline::new(p, dt, effects(vec![], None), &mut rng())?;
    let steps = (t_end / dt).round() as usize;
    for _ in 0..steps {
        pipe.step()?;
    }
    Ok(pipe.world.rod.x.clone())
}

fn free_rod_params(method: ProjectionMethod, tol: f64) -> RodParams {
    let n = 20;
    RodParams {
        n,
        mass: 1.0 / (n as f64 + 2.0),
        projection: method,
        projection_tol: tol,
        projection_max_iter: 200,
        start: EndParams::default(),
        initial: InitialShape { bow: 0.1, ..Default::default() },
        ..RodParams::default()
    }
}

fn n_sweep(opts: &StudyOptions) -> Result<Sweep, StudyError> {
    // δ/L = 1e-4: geometric nonlinearity ~1e-8, far below the errors.
    let load = 3e-4;
    let exact = load / 3.0;
    let ns: &[usize] = if opts.quick { &[12, 25, 50] } else { &[12, 25, 50, 100, 200] };
    let mut samples = Vec::new();
    for &n in ns {
        let (time, tip) = time_repeats(opts.repeats, || cantilever_deflection(n, load))
            .map_err(|e| model_error("rod", "rod.n", n as f64, e))?;
        let tip = tip.ok_or_else(|| model_error("rod", "rod.n", n as f64, "the cantilever did not come to rest"))?;
        samples.push(Sample { setting: n as f64, h: 1.0 / n as f64, error: (tip - exact).abs() / exact, time });
    }
    Ok(Sweep {
        tolerance: TOLERANCE,
        floor: 0.0,
        order_is_lower_bound: false,
        knob: "rod.n (cantilever)".into(),
        h_label: "1/n".into(),
        theory_order: 2.0,
        theory_note: "Voronoi curvature is a centred difference".into(),
        samples,
    })
}

/// Time steps of the `dt` sweeps, as fractions of the bending limit. Near
/// the limit the stiffest modes have O(1) phase errors and the error is not
/// yet asymptotic; the order is fitted on the finest three.
const DT_FACTORS: [f64; 6] = [0.8, 0.4, 0.2, 0.1, 0.05, 0.025];

/// Time at which the free-rod runs are compared: about two periods of the
/// first free–free bending mode (ω₁ = 22.4 √(α/(μL⁴))).
const T_FREE: f64 = 0.5;

fn dt_sweep(opts: &StudyOptions, method: ProjectionMethod, reference: &[DVec3]) -> Result<Sweep, StudyError> {
    let h_lim = free_rod_params(method, 1e-12).bending_step_limit();
    let factors: &[f64] = if opts.quick { &DT_FACTORS[3..] } else { &DT_FACTORS };
    let name = match method {
        ProjectionMethod::Symplectic => "dt (symplectic)",
        ProjectionMethod::Fast => "dt (fast projection)",
    };
    let mut samples = Vec::new();
    for &f in factors {
        // A whole number of steps to T.
        let dt = T_FREE / (T_FREE / (f * h_lim)).round();
        let (time, x) = time_repeats(opts.repeats, || free_rod_positions(method, dt, 1e-12, T_FREE))
            .map_err(|e| model_error("rod", name, dt, e))?;
        samples.push(Sample { setting: dt, h: dt, error: max_distance(&x, reference), time });
    }
    let (order, note) = match method {
        ProjectionMethod::Symplectic => (2.0, "Verlet + SHAKE is a second-order symmetric method"),
        ProjectionMethod::Fast => (1.0, "constraint directions at the predicted state: first order"),
    };
    Ok(Sweep {
        tolerance: TOLERANCE,
        floor: 0.0,
        order_is_lower_bound: false,
        knob: name.into(),
        h_label: "Δt".into(),
        theory_order: order,
        theory_note: note.into(),
        samples,
    })
}

fn tol_sweep(opts: &StudyOptions) -> Result<Sweep, StudyError> {
    let method = ProjectionMethod::Symplectic;
    let h_lim = free_rod_params(method, 1e-12).bending_step_limit();
    let dt = T_FREE / (T_FREE / (0.2 * h_lim)).round();
    let reference = free_rod_positions(method, dt, 1e-13, T_FREE).map_err(|e| model_error("rod", "tol", 1e-13, e))?;
    let tols: &[f64] = if opts.quick { &[1e-3, 1e-4, 1e-5, 1e-6] } else { &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8] };
    let mut samples = Vec::new();
    for &tol in tols {
        let (time, x) = time_repeats(opts.repeats, || free_rod_positions(method, dt, tol, T_FREE))
            .map_err(|e| model_error("rod", "rod.projection_tol", tol, e))?;
        samples.push(Sample { setting: tol, h: tol, error: max_distance(&x, &reference), time });
    }
    Ok(Sweep {
        tolerance: TOLERANCE,
        floor: 1e-10,
        order_is_lower_bound: true,
        knob: "rod.projection_tol".into(),
        h_label: "tol".into(),
        theory_order: 1.0,
        theory_note: "error bounded by the residual left; Newton-like SHAKE overshoots, so ≥ 1".into(),
        samples,
    })
}

/// Runs the rod study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let h_ref = free_rod_params(ProjectionMethod::Symplectic, 1e-12).bending_step_limit() * DT_FACTORS[5] / 8.0;
    let dt_ref = T_FREE / (T_FREE / h_ref).round();
    let reference = free_rod_positions(ProjectionMethod::Symplectic, dt_ref, 1e-13, T_FREE)
        .map_err(|e| model_error("rod", "dt (reference)", dt_ref, e))?;
    let sweeps = vec![
        n_sweep(opts)?,
        dt_sweep(opts, ProjectionMethod::Symplectic, &reference)?,
        dt_sweep(opts, ProjectionMethod::Fast, &reference)?,
        tol_sweep(opts)?,
    ];
    let d = RodParams::default();
    Ok(StudyReport {
        name: "rod".into(),
        case: "cantilever (L = 1, α = 1, tip load 3e-4) for rod.n; free–free rod (n = 20, bow 0.1, \
               released at rest, undamped, T = 0.5 ≈ two first-mode periods) for dt and the tolerance"
            .into(),
        error: "rod.n: |δ − PL³/3α|/δ; dt and tolerance: max node distance at T to a reference run \
                (SHAKE, Δt = smallest/8, tolerance 1e-13), in units of L"
            .into(),
        sweeps,
        preset_defaults: vec![
            ("rod.projection_tol".into(), format!("{:e}", d.projection_tol)),
            ("rod.projection".into(), "symplectic".into()),
            ("dt".into(), "0.2–0.5 × the bending limit printed by `biofilm check`".into()),
        ],
        wall_s: 0.0,
        figures: Vec::new(),
    })
}
