//! Localized helical buckling of a twisted rod against its closed form
//! (van der Heijden & Thompson 2000, "Helical and localised buckling in
//! twisted rods: a unified analysis of the symmetric case", Nonlinear
//! Dynamics 21, 71–99; Neukirch, van der Heijden & Thompson 2002,
//! "Writhing instabilities of twisted rods: from infinite to finite
//! length", JMPS 50, 1175–1191), the case PyElastica ships as its helical
//! buckling example. The derivation is in
//! `docs/validation/localized-buckling.md`.
//!
//! A rod of length L, bending stiffness B and twisting stiffness C, both
//! ends clamped on one axis, is twisted by R (rad) while its ends approach
//! by D = dL. Its symmetric localized equilibrium, in the dimensionless
//! end moment m = ML/B and tension t = TL²/B, satisfies
//! `d = √(16/t · (1 − m²/(4t)))` and `R = m/γ + 4 arccos(m/(2√t))`,
//! γ = C/B, and the angle φ between the tangent and the axis is
//! `1 − cos φ = (2 − m²/(2t)) sech²(λ(s − L/2))`, `λL = √(4t − m²)/2`: the
//! envelope `(cos φ − cos φ_max)/(1 − cos φ_max) = tanh²(λ(s − L/2))` with
//! `cos φ_max = m²/(2t) − 1`. (The infinite-rod solution; at the clamps of
//! the default case φ ≈ 4·10⁻⁵ rad, a finite-length effect far below the
//! errors measured here.) The infinite rod's buckle can sit anywhere; the
//! symmetric solution puts it at s = L/2, and the comparison centres the
//! closed form on the simulated buckle ([`Envelope::center`]), which the
//! default run leaves at the middle (s/L = 0.5000).
//!
//! The study sweeps the node count against the closed form (envelope RMS
//! deviation, second order) and the relaxation tolerance against a tightly
//! relaxed run at the same n (first order). The time step does not enter
//! the static equilibrium (the damped Verlet–SHAKE fixed point is F + F_c
//! = 0 whatever h), so it is not swept.

use super::timing::time_repeats;
use super::{Figure, Sample, Series, StudyError, StudyOptions, StudyReport, Sweep, model_error};
use crate::math::DVec3;
use crate::models::rod::RodModel;
use crate::models::{BuildMode, metric};
use crate::sim::Model;
use std::f64::consts::TAU;

/// Bending stiffness B of the case.
pub const B: f64 = 1.345;
/// Twisting stiffness C of the case.
pub const C: f64 = 0.789;
/// Rod length L between the clamp points.
pub const L: f64 = 100.0;
/// Imposed end rotation R = 27 turns \[rad\].
pub const R: f64 = 27.0 * TAU;
/// End shortening d = D/L.
pub const D_OVER_L: f64 = 0.03;

/// The closed-form symmetric localized solution, dimensionless.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedForm {
    /// End moment m = M L / B.
    pub m: f64,
    /// End tension t = T L² / B.
    pub t: f64,
}

impl ClosedForm {
    /// Solves `d(m, t) = d`, `R(m, t) = r` for the branch that continues
    /// from the onset (t → m²/4 as d → 0): for each m the shortening
    /// relation is a quadratic in t, `(d²/16) t² − t + m²/4 = 0`, whose
    /// smaller root is taken; the rotation relation is then monotone in m
    /// and solved by bisection on `(0, min(γr, 4/d))`. `None` when no
    /// solution exists (d ≤ 0, or a rotation the branch cannot reach).
    pub fn solve(gamma: f64, r: f64, d: f64) -> Option<Self> {
        if !(gamma > 0.0 && r > 0.0 && d > 0.0) {
            return None;
        }
        let t_of = |m: f64| {
            let q = 1.0 - d * d * m * m / 16.0;
            // 8(1 − √q)/d², written without cancellation.
            (q >= 0.0).then(|| m * m / (2.0 * (1.0 + q.sqrt())))
        };
        let residual = |m: f64| t_of(m).map(|t| Self { m, t }.end_rotation(gamma) - r);
        let (mut lo, mut hi) = (1e-12, (gamma * r).min(4.0 / d));
        let (flo, fhi) = (residual(lo)?, residual(hi)?);
        if !(flo < 0.0 && fhi > 0.0) {
            return None;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if residual(mid)? < 0.0 { lo = mid } else { hi = mid }
        }
        let m = 0.5 * (lo + hi);
        Some(Self { m, t: t_of(m)? })
    }

    /// The case's solution (γ = C/B, R = 27 turns, d = 0.03).
    pub fn case() -> Self {
        Self::solve(C / B, R, D_OVER_L).expect("the case has a localized solution")
    }

    /// End shortening `d = √(16/t · (1 − m²/(4t)))`.
    pub fn shortening(&self) -> f64 {
        (16.0 / self.t * (1.0 - self.m * self.m / (4.0 * self.t))).sqrt()
    }

    /// End rotation `R = m/γ + 4 arccos(m/(2√t))` \[rad\]: twist plus writhe.
    pub fn end_rotation(&self, gamma: f64) -> f64 {
        self.m / gamma + 4.0 * (self.m / (2.0 * self.t.sqrt())).acos()
    }

    /// Largest angle between the tangent and the axis, `arccos(m²/(2t) − 1)` \[rad\].
    pub fn phi_max(&self) -> f64 {
        (self.m * self.m / (2.0 * self.t) - 1.0).acos()
    }

    /// Localization rate λL = √(4t − m²)/2.
    pub fn lambda_l(&self) -> f64 {
        0.5 * (4.0 * self.t - self.m * self.m).sqrt()
    }

    /// The envelope `tanh²(λL (σ − ½))` at σ = s/L.
    pub fn envelope(&self, sigma: f64) -> f64 {
        (self.lambda_l() * (sigma - 0.5)).tanh().powi(2)
    }
}

/// The envelope of a rod's shape, per edge.
#[derive(Clone, Debug, PartialEq)]
pub struct Envelope {
    /// Arc length of each edge's midpoint from the start clamp point (the
    /// midpoint of edge 0), over the arc length between the clamp points.
    pub sigma: Vec<f64>,
    /// `(cos φ − cos φ_max)/(1 − cos φ_max)` per edge, φ the angle of the
    /// edge to the axis between the clamp points.
    pub value: Vec<f64>,
    /// The largest φ over the edges \[rad\].
    pub phi_max: f64,
}

impl Envelope {
    /// Centre of the buckle: the centroid in σ of the deficit `1 − envelope`
    /// (`sech²` in the closed form, symmetric about its centre).
    pub fn center(&self) -> f64 {
        let w = self.value.iter().map(|v| 1.0 - v);
        let (sw, sws) = w.zip(&self.sigma).fold((0.0, 0.0), |(a, b), (w, s)| (a + w, b + w * s));
        sws / sw
    }

    /// Largest deficit `1 − envelope` at the two clamped edges: how much of
    /// the buckle reaches the clamps (the closed form is that of an
    /// infinitely long rod).
    pub fn deficit_at_clamps(&self) -> f64 {
        let (a, b) = (self.value.first().copied().unwrap_or(0.0), self.value.last().copied().unwrap_or(0.0));
        (1.0 - a).max(1.0 - b)
    }
}

/// The envelope of node positions `x` of a rod clamped at both ends (the
/// clamp points are the midpoints of the end edges), as PyElastica's
/// post-processing defines it.
pub fn envelope(x: &[DVec3]) -> Envelope {
    let ne = x.len() - 1;
    let (cs, ce) = (0.5 * (x[0] + x[1]), 0.5 * (x[ne - 1] + x[ne]));
    let axis = (ce - cs).normalize();
    let len: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    let cos: Vec<f64> = x.windows(2).zip(&len).map(|(w, l)| ((w[1] - w[0]).dot(axis) / l).clamp(-1.0, 1.0)).collect();
    let mut s = vec![0.0; ne];
    for i in 1..ne {
        s[i] = s[i - 1] + 0.5 * (len[i - 1] + len[i]);
    }
    let total = s[ne - 1];
    let cmin = cos.iter().copied().fold(1.0, f64::min);
    Envelope {
        sigma: s.iter().map(|v| v / total).collect(),
        value: cos.iter().map(|c| (c - cmin) / (1.0 - cmin)).collect(),
        phi_max: cmin.acos(),
    }
}

/// A relaxed run compared with the closed form.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// The closed form.
    pub exact: ClosedForm,
    /// Arc-length position of the simulated buckle over L ([`Envelope::center`]).
    pub center: f64,
    /// Simulated φ_max \[rad\].
    pub phi_max: f64,
    /// RMS over the edges of the envelope minus the closed form's (centred
    /// on the simulated buckle).
    pub envelope_rms: f64,
    /// Largest |envelope − closed form| over the edges.
    pub envelope_max: f64,
    /// Simulated end tension T L²/B (mean of the two clamps' axial forces).
    pub t: f64,
    /// Simulated end moment M L/B (mean of the two clamps' axial moments).
    pub m: f64,
    /// The simulated envelope.
    pub envelope: Envelope,
}

impl Comparison {
    /// Compares node positions and the end reactions (axial force and
    /// moment of each clamp, tension positive) with `exact`, for a rod of
    /// length `l` and bending stiffness `b`.
    pub fn new(exact: ClosedForm, x: &[DVec3], axial: [(f64, f64); 2], l: f64, b: f64) -> Self {
        let env = envelope(x);
        let center = env.center();
        let dev: Vec<f64> =
            env.sigma.iter().zip(&env.value).map(|(s, v)| v - exact.envelope(s - center + 0.5)).collect();
        let rms = (dev.iter().map(|d| d * d).sum::<f64>() / dev.len() as f64).sqrt();
        let max = dev.iter().fold(0.0_f64, |a, d| a.max(d.abs()));
        let (force, moment) = (0.5 * (axial[0].0 + axial[1].0), 0.5 * (axial[0].1 + axial[1].1));
        Self {
            exact,
            center,
            phi_max: env.phi_max,
            envelope_rms: rms,
            envelope_max: max,
            t: force * l * l / b,
            m: moment * l / b,
            envelope: env,
        }
    }

    /// Relative error of φ_max.
    pub fn phi_max_error(&self) -> f64 {
        (self.phi_max - self.exact.phi_max()).abs() / self.exact.phi_max()
    }

    /// Relative error of the end tension.
    pub fn tension_error(&self) -> f64 {
        (self.t - self.exact.t).abs() / self.exact.t
    }

    /// Relative error of the end moment.
    pub fn moment_error(&self) -> f64 {
        (self.m - self.exact.m).abs() / self.exact.m
    }
}

/// Default node count of the case (see the docs for how it was chosen).
pub const DEFAULT_N: usize = 400;

/// How a run of the case is set up and stopped.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSettings {
    /// Node count n.
    pub n: usize,
    /// Time step as a fraction of the scene's stable-step estimate.
    pub dt_factor: f64,
    /// Relaxed when the fastest node moves slower than this (after the
    /// ramp) \[length/time\].
    pub speed_tol: f64,
    /// Give up after this simulated time.
    pub max_time: f64,
    /// Extra `--set` overrides (for the negative control).
    pub sets: Vec<String>,
    /// Sample the end loads every this many time units (0: never).
    pub history_every: f64,
}

impl Default for RunSettings {
    fn default() -> Self {
        Self { n: DEFAULT_N, dt_factor: 0.95, speed_tol: 1e-6, max_time: 5_000.0, sets: Vec::new(), history_every: 0.0 }
    }
}

/// A relaxed run of the case.
#[derive(Clone, Debug)]
pub struct Relaxed {
    /// Node positions at rest.
    pub x: Vec<DVec3>,
    /// Axial (force, moment) of the start and end clamps.
    pub axial: [(f64, f64); 2],
    /// Simulated time to rest.
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Time step used.
    pub dt: f64,
    /// Samples (t, T L²/B, M L/B) of the far end's loads.
    pub history: Vec<(f64, f64, f64)>,
}

/// Runs the bundled `localized_buckling` preset with `s` until the rod is
/// at rest.
pub fn relax(s: &RunSettings) -> Result<Relaxed, String> {
    let mut sets = vec![format!("rod.n={}", s.n), format!("rod.mass={:e}", L / s.n as f64)];
    sets.extend(s.sets.iter().cloned());
    let scene = crate::preset::load("localized_buckling", &sets).map_err(|e| e.to_string())?;
    let (h, _) = crate::models::rod::stable_step(&scene).ok_or("no stable step")?;
    let dt = s.dt_factor * h;
    sets.push(format!("dt={dt:e}"));
    let scene = crate::preset::load("localized_buckling", &sets).map_err(|e| e.to_string())?;
    let ramp = scene.preset.rod.map_or(0.0, |r| r.end.ramp().time.max(r.start.ramp().time));
    let mut model = RodModel::build(&scene, BuildMode::Run).map_err(|e| e.to_string())?;
    let window = (1.0 / dt).ceil() as u64;
    let mut history = Vec::new();
    let mut next_sample = 0.0;
    loop {
        for _ in 0..window {
            model.step().map_err(|e| e.to_string())?;
        }
        let w = &model.pipe.world;
        let t = w.rod.time;
        if s.history_every > 0.0 && t >= next_sample {
            let m = model.metrics();
            history.push((t, metric(&m, "end_force_axial") * L * L / B, metric(&m, "end_moment_axial") * L / B));
            next_sample += s.history_every;
        }
        let vmax = w.rod.v.iter().map(|v| v.length()).fold(0.0, f64::max);
        if t > ramp && vmax < s.speed_tol {
            break;
        }
        if t > s.max_time {
            return Err(format!("not at rest after t = {t}: fastest node at {vmax:e}"));
        }
    }
    let m = model.metrics();
    let axial = [
        (metric(&m, "start_force_axial"), metric(&m, "start_moment_axial")),
        (metric(&m, "end_force_axial"), metric(&m, "end_moment_axial")),
    ];
    let w = &model.pipe.world;
    Ok(Relaxed { x: w.rod.x.clone(), axial, time: w.rod.time, steps: w.counters.steps, dt, history })
}

/// Relaxes the case with `s` and compares it with the closed form.
pub fn compare(s: &RunSettings) -> Result<(Comparison, Relaxed), String> {
    let r = relax(s)?;
    Ok((Comparison::new(ClosedForm::case(), &r.x, r.axial, L, B), r))
}

/// Accuracy (largest envelope difference) a recommended relaxation tolerance must reach.
pub const TOLERANCE: f64 = 0.01;

/// Two sweeps over the same runs: φ_max and the envelope's RMS deviation
/// against the closed form.
fn n_sweeps(opts: &StudyOptions, figures: &mut Vec<Figure>) -> Result<[Sweep; 2], StudyError> {
    let ns: &[usize] = if opts.quick { &[100, 200, 400] } else { &[100, 141, 200, 283, 400] };
    let (mut phi, mut rms) = (Vec::new(), Vec::new());
    for &n in ns {
        let set = RunSettings { n, history_every: if n == DEFAULT_N { 2.0 } else { 0.0 }, ..Default::default() };
        let (time, (c, r)) =
            time_repeats(opts.repeats, || compare(&set)).map_err(|e| model_error("localized", "rod.n", n as f64, e))?;
        if n == DEFAULT_N {
            figures.extend(figures_of(&c, &r));
        }
        phi.push(Sample { setting: n as f64, h: 1.0 / n as f64, error: c.phi_max_error(), time });
        rms.push(Sample { setting: n as f64, h: 1.0 / n as f64, error: c.envelope_rms, time });
    }
    let sweep = |knob: &str, tolerance: f64, samples| Sweep {
        knob: knob.into(),
        h_label: "1/n".into(),
        theory_order: 2.0,
        theory_note: "Voronoi curvature and twist are centred differences".into(),
        tolerance,
        floor: 0.0,
        order_is_lower_bound: false,
        samples,
    };
    Ok([sweep("rod.n (φ_max vs closed form)", 0.02, phi), sweep("rod.n (envelope RMS vs closed form)", 0.01, rms)])
}

fn tol_sweep(opts: &StudyOptions) -> Result<Sweep, StudyError> {
    let n = 100;
    let base = RunSettings { n, ..Default::default() };
    let reference = relax(&RunSettings { speed_tol: 1e-11, ..base.clone() })
        .map_err(|e| model_error("localized", "speed_tol (reference)", 1e-11, e))?;
    let reference = envelope(&reference.x);
    let tols: &[f64] = if opts.quick { &[1e-4, 1e-5, 1e-6] } else { &[1e-3, 1e-4, 1e-5, 1e-6, 1e-7] };
    let mut samples = Vec::new();
    for &tol in tols {
        let (time, r) = time_repeats(opts.repeats, || relax(&RunSettings { speed_tol: tol, ..base.clone() }))
            .map_err(|e| model_error("localized", "speed_tol", tol, e))?;
        let e = envelope(&r.x);
        let err = e.value.iter().zip(&reference.value).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        samples.push(Sample { setting: tol, h: tol, error: err, time });
    }
    Ok(Sweep {
        knob: "relaxation speed tolerance (n = 100)".into(),
        h_label: "tol".into(),
        theory_order: 1.0,
        theory_note: "damped approach: the distance to rest is proportional to the speed".into(),
        tolerance: TOLERANCE,
        floor: 1e-9,
        order_is_lower_bound: true,
        samples,
    })
}

/// The docs' figures: the envelope against the closed form (centred on the
/// simulated buckle) along the arc length, and the far end's tension and
/// moment over time against t and m.
pub fn figures_of(c: &Comparison, r: &Relaxed) -> Vec<Figure> {
    let ex = c.exact;
    let exact: Vec<(f64, f64)> =
        (0..=2000).map(|k| k as f64 / 2000.0).map(|s| (s, ex.envelope(s - c.center + 0.5))).collect();
    let sim: Vec<(f64, f64)> = c.envelope.sigma.iter().copied().zip(c.envelope.value.iter().copied()).collect();
    let n = r.x.len() - 2;
    let env = Figure {
        name: "envelope".into(),
        title: format!(
            "Localized helix, n = {n}: φ_max {:.3}° (closed form {:.3}°), RMS deviation {:.1e}",
            c.phi_max.to_degrees(),
            ex.phi_max().to_degrees(),
            c.envelope_rms
        ),
        x_label: "s / L".into(),
        y_label: "(cos φ − cos φ_max) / (1 − cos φ_max)".into(),
        series: vec![
            Series { label: "closed form tanh²(λ(s − s_c))".into(), points: exact, dashed: false, markers: false },
            Series { label: format!("simulated, n = {n}"), points: sim, dashed: false, markers: true },
        ],
        x_range: Some((c.center - 0.2, c.center + 0.2)),
        y_range: Some((-0.02, 1.02)),
    };
    let tension: Vec<(f64, f64)> = r.history.iter().map(|(t, tt, _)| (*t, tt / ex.t)).collect();
    let moment: Vec<(f64, f64)> = r.history.iter().map(|(t, _, mm)| (*t, mm / ex.m)).collect();
    let t_end = r.history.last().map_or(1.0, |h| h.0);
    let loads = Figure {
        name: "loads".into(),
        title: format!(
            "End loads at the far clamp, n = {n}: t = {:.1} (closed form {:.1}), m = {:.2} (closed form {:.2})",
            c.t, ex.t, c.m, ex.m
        ),
        x_label: "time".into(),
        y_label: "T L²/(B t), M L/(B m)".into(),
        series: vec![
            Series { label: "tension T L²/B over t".into(), points: tension, dashed: false, markers: false },
            Series { label: "moment M L/B over m".into(), points: moment, dashed: false, markers: false },
            Series {
                label: "closed form".into(),
                points: vec![(0.0, 1.0), (t_end, 1.0)],
                dashed: true,
                markers: false,
            },
        ],
        // The straight rod's compression before it buckles (down to −17 t) is cut off.
        x_range: None,
        y_range: Some((-1.0, 1.2)),
    };
    vec![env, loads]
}

/// Runs the localized-buckling study.
pub fn study(opts: &StudyOptions) -> Result<StudyReport, StudyError> {
    let mut figures = Vec::new();
    let [phi, rms] = n_sweeps(opts, &mut figures)?;
    let sweeps = vec![phi, rms, tol_sweep(opts)?];
    let ex = ClosedForm::case();
    Ok(StudyReport {
        name: "localized".into(),
        case: format!(
            "bundled localized_buckling: L = 100, B = 1.345, C = 0.789, 27 turns, ends 3% closer over a smooth \
             250-unit ramp, damping 0.04, relaxed until the fastest node is slower than the tolerance (1e-6 for \
             rod.n); closed form m = {:.4}, t = {:.2}, φ_max = {:.3}°",
            ex.m,
            ex.t,
            ex.phi_max().to_degrees()
        ),
        error: "rod.n: relative error of φ_max, and RMS over the edges of the envelope minus tanh²(λ(s − s_c)), s_c the buckle's centre; \
                tolerance: largest envelope difference to a run relaxed to 1e-11"
            .into(),
        sweeps,
        preset_defaults: vec![
            ("rod.n".into(), format!("{DEFAULT_N}")),
            ("dt".into(), "0.016 (0.96 × the stable-step estimate at n = 400)".into()),
        ],
        wall_s: 0.0,
        figures,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_roots_satisfy_both_relations_and_match_pyelastica() {
        let c = ClosedForm::case();
        let gamma = C / B;
        assert!((c.shortening() - D_OVER_L).abs() < 1e-13, "{}", c.shortening());
        assert!((c.end_rotation(gamma) - R).abs() < 1e-10, "{}", c.end_rotation(gamma));
        // PyElastica's hard-coded roots (examples/HelicalBucklingCase).
        assert!((c.m - 98.541_496_171_190_74).abs() < 1e-9, "m = {}", c.m);
        assert!((c.t - 2_900.993_205_792_131).abs() < 1e-7, "t = {}", c.t);
        assert!((c.phi_max().to_degrees() - 47.6515).abs() < 1e-4, "{}", c.phi_max().to_degrees());
        // The other root of the shortening relation is a tight loop under
        // large tension: not the branch continued from the onset.
        assert!(ClosedForm::solve(gamma, R, 0.0).is_none());
    }

    #[test]
    fn closed_form_envelope_is_the_sech_squared_solution() {
        // 1 − cos φ = (2 − m²/2t) sech²(λ(s − L/2)) integrates to D and gives
        // cos φ_max at the middle.
        let c = ClosedForm::case();
        let a = 2.0 - c.m * c.m / (2.0 * c.t);
        let k = 200_000;
        let d: f64 = (0..k)
            .map(|j| {
                let sigma = (j as f64 + 0.5) / k as f64;
                a / (c.lambda_l() * (sigma - 0.5)).cosh().powi(2) / k as f64
            })
            .sum();
        assert!((d - D_OVER_L).abs() < 1e-6, "∫(1 − cos φ) ds/L = {d}");
        assert!(c.envelope(0.5) == 0.0 && (c.envelope(0.0) - 1.0).abs() < 1e-8);
        assert!(((1.0 - a) - c.phi_max().cos()).abs() < 1e-14);
    }

    #[test]
    fn envelope_of_a_sampled_closed_form_shape_is_the_closed_form() {
        // The analytic centreline (Neukirch et al., as in PyElastica's
        // post-processing), sampled at 2001 points.
        let c = ClosedForm::case();
        let (tt, mz) = (c.t / (4.0 * std::f64::consts::PI.powi(2)), c.m / TAU);
        let root = (4.0 * tt - mz * mz).sqrt();
        let pi = std::f64::consts::PI;
        let x: Vec<DVec3> = (0..=2000)
            .map(|k| {
                let s = k as f64 / 2000.0 - 0.5;
                let amp = root / (2.0 * pi * tt);
                let x = amp * (mz * pi * s).sin() / (pi * s * root).cosh();
                let y = -amp * (mz * pi * s).cos() / (pi * s * root).cosh();
                let z = s - amp * (pi * s * root).tanh();
                L * DVec3::new(x, y, z)
            })
            .collect();
        let e = envelope(&x);
        let dev = e.sigma.iter().zip(&e.value).map(|(s, v)| (v - c.envelope(*s)).abs()).fold(0.0, f64::max);
        assert!(dev < 2e-3, "largest deviation {dev:e}");
        assert!((e.phi_max - c.phi_max()).abs() / c.phi_max() < 1e-3, "{} vs {}", e.phi_max, c.phi_max());
    }

    /// The bars at the default resolution (n = 400): φ_max within
    /// 2%, tension within 3%; the envelope's RMS deviation within 1% and the
    /// end moment within 1%. Measured: 1.52%, 1.04%, 0.59% and 0.013%.
    fn passes(c: &Comparison) -> bool {
        c.phi_max_error() < 0.02 && c.tension_error() < 0.03 && c.envelope_rms < 0.01 && c.moment_error() < 0.01
    }

    #[test]
    fn localized_buckling_matches_the_closed_form_at_the_default_resolution() {
        let (c, r) = compare(&RunSettings::default()).unwrap();
        println!(
            "n = {DEFAULT_N}: φ_max {:.3}° vs {:.3}° ({:.2e}), RMS {:.2e}, max {:.2e}, t {:.1} vs {:.1} ({:.2e}), \
             m {:.3} vs {:.3} ({:.2e}); buckle at s/L = {:.4}; {} steps to t = {:.0}",
            c.phi_max.to_degrees(),
            c.exact.phi_max().to_degrees(),
            c.phi_max_error(),
            c.envelope_rms,
            c.envelope_max,
            c.t,
            c.exact.t,
            c.tension_error(),
            c.m,
            c.exact.m,
            c.moment_error(),
            c.center,
            r.steps,
            r.time
        );
        assert!(passes(&c), "{c:?}");
        // The two clamps hold the rod in balance: equal tension and twisting moment.
        let [(ts, ms), (te, me)] = r.axial;
        assert!((ts - te).abs() < 1e-6 * te && (ms - me).abs() < 1e-6 * me, "{:?}", r.axial);
        // The closed form is that of an infinite rod: the buckle must stay
        // clear of the clamps. Where it settles is not a prediction (the
        // localized solution can sit anywhere many widths from the clamps).
        assert!(c.envelope.deficit_at_clamps() < 1e-3, "{}", c.envelope.deficit_at_clamps());
    }

    #[test]
    fn a_wrong_twist_stiffness_fails_the_comparison() {
        // The twist enters the centreline only through the holonomy and the
        // clamp torque; with C 10% low the rod finds another equilibrium
        // (closed form for 0.9 C: φ_max 41.7°, t 2252) and the bars catch it.
        let wrong =
            RunSettings { sets: vec![format!("rod.beta={:e}", 0.9 * C)], speed_tol: 1e-4, ..Default::default() };
        let (c, _) = compare(&wrong).unwrap();
        println!("β = 0.9 C: φ_max error {:.2e}, tension error {:.2e}", c.phi_max_error(), c.tension_error());
        assert!(!passes(&c));
        assert!(c.phi_max_error() > 0.1 && c.tension_error() > 0.15, "{c:?}");
    }
}
