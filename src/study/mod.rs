//! Accuracy against cost: `biofilm study`.
//!
//! Each study fixes a reference case, sweeps one knob at a time (a time
//! step, a node count, a solver tolerance, an ensemble size), and measures
//! for every setting the error — against an analytic solution where one
//! exists, otherwise against a converged reference run whose construction
//! the study states — and the wall time (median of repeats in one process,
//! with min/max as the machine's noise). From the sweep it reports
//!
//! - the observed convergence order: the least-squares slope of
//!   `log error` against `log h`, where `h` is the knob's resolution
//!   variable (Δt, 1/n, the tolerance, 1/N), beside the theoretical order;
//! - the Pareto front of (time, error) over all the study's runs;
//! - the recommended setting: the cheapest setting whose error is within
//!   the sweep's stated tolerance.
//!
//! What it does not do: it does not tune presets by itself. `docs/accuracy.md`
//! states which preset values follow from it.

pub mod cells;
pub mod corner;
pub mod flow;
pub mod helix;
pub mod localized;
pub mod output;
pub mod plate;
pub mod poro;
pub mod rod;
pub mod timing;
pub mod tv;

use std::time::Instant;

pub use timing::Timing;

/// Which study to run (the command's `<WHAT>`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Which {
    /// Rod engine: node count (cantilever), time step (free rod), projection tolerance.
    Rod,
    /// Helix in a tube (Fig. 4): time step through the instability.
    Helix,
    /// Localized helical buckling of a twisted rod: node count against the
    /// closed form, relaxation tolerance.
    Localized,
    /// Corner-flow thread: time step of the thread in the embedded flow.
    Corner,
    /// Channel flow solve: grid resolution against the duct series.
    Flow,
    /// Plate: time step against the linear growth rate.
    Plate,
    /// Poroelastic film: column resolution (Terzaghi), intake time step (free swelling).
    Poro,
    /// Cells: diffusion tolerance, ensemble size.
    Cells,
    /// TV denoising: stopping tolerance.
    Tv,
    /// Every study above.
    All,
}

impl Which {
    /// The individual studies this selection stands for.
    pub fn expand(self) -> Vec<Which> {
        use Which::*;
        match self {
            All => vec![Rod, Helix, Localized, Corner, Flow, Plate, Poro, Cells, Tv],
            w => vec![w],
        }
    }

    /// Lower-case name (file names, entity paths).
    pub fn name(self) -> &'static str {
        match self {
            Which::Rod => "rod",
            Which::Helix => "helix",
            Which::Localized => "localized",
            Which::Corner => "corner",
            Which::Flow => "flow",
            Which::Plate => "plate",
            Which::Poro => "poro",
            Which::Cells => "cells",
            Which::Tv => "tv",
            Which::All => "all",
        }
    }
}

/// Number of finest samples (above the floor) the observed order is fitted on.
pub const FIT_POINTS: usize = 3;

/// How a study runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StudyOptions {
    /// Fewer, cheaper settings: every study in a few minutes in all (CI).
    pub quick: bool,
    /// Timed repeats per setting (the median is reported).
    pub repeats: usize,
}

impl StudyOptions {
    /// The defaults for `--quick` or a full study.
    pub fn new(quick: bool) -> Self {
        Self { quick, repeats: if quick { 1 } else { 3 } }
    }
}

/// One setting of a knob.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sample {
    /// The knob's value as a user sets it (n, Δt, tol, N).
    pub setting: f64,
    /// The resolution variable the order is measured in (Δt, 1/n, tol, 1/N).
    pub h: f64,
    /// Error of this setting (see the study's `error` description).
    pub error: f64,
    /// Wall time of one solve at this setting.
    pub time: Timing,
}

/// A sweep of one knob (one curve on the plot).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Sweep {
    /// Knob name as in the preset (`rod.n`, `dt`, `cells.tol`, ...).
    pub knob: String,
    /// What `h` is, for the table header (`1/n`, `Δt`, ...).
    pub h_label: String,
    /// Expected slope of `log error` against `log h`, with its reason.
    pub theory_order: f64,
    /// Why that order (the scheme and what limits it).
    pub theory_note: String,
    /// The error a setting must reach to be recommended (units of the study's `error`).
    pub tolerance: f64,
    /// Errors at or below this are at the reference's own accuracy and are
    /// left out of the order fit (0: none).
    pub floor: f64,
    /// The theoretical order is a lower bound (a solver that converges
    /// faster than linearly overshoots its tolerance), not an expected value.
    pub order_is_lower_bound: bool,
    /// Runs, coarsest (or loosest) first.
    pub samples: Vec<Sample>,
}

impl Sweep {
    /// The samples the order is fitted on: the finest [`FIT_POINTS`] whose
    /// error is above the floor (the asymptotic range; coarse settings near
    /// a stability limit are not in it).
    pub fn fitted(&self) -> Vec<&Sample> {
        let above: Vec<&Sample> = self.samples.iter().filter(|s| s.error > self.floor).collect();
        above[above.len().saturating_sub(FIT_POINTS)..].to_vec()
    }

    /// Least-squares slope of `log error` against `log h` over [`Sweep::fitted`].
    pub fn observed_order(&self) -> Option<f64> {
        let fit = self.fitted();
        let h: Vec<f64> = fit.iter().map(|s| s.h).collect();
        let e: Vec<f64> = fit.iter().map(|s| s.error).collect();
        crate::math::log_log_slope(&h, &e)
    }

    /// Whether the observed order agrees with the theory within a relative `slack`
    /// (at least `(1 − slack)` × theory when the theory is a lower bound).
    pub fn order_agrees(&self, slack: f64) -> bool {
        self.observed_order().is_some_and(|p| {
            let lo = (1.0 - slack) * self.theory_order;
            if self.order_is_lower_bound { p >= lo } else { (p - self.theory_order).abs() <= slack * self.theory_order }
        })
    }

    /// The cheapest sample with `error ≤ tol`: the first such sample in
    /// sweep order. Sweeps run from the cheapest setting to the dearest
    /// (fewer nodes, larger steps, looser tolerances first), so this is the
    /// cheapest by construction; comparing measured times instead would let
    /// the machine's noise pick between settings that cost about the same.
    pub fn cheapest_within(&self, tol: f64) -> Option<&Sample> {
        self.recommended_index(tol).map(|j| &self.samples[j])
    }

    /// Index of [`Sweep::cheapest_within`] in `samples`.
    pub fn recommended_index(&self, tol: f64) -> Option<usize> {
        self.samples.iter().position(|s| s.error <= tol)
    }
}

/// The result of one study.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StudyReport {
    /// Study name (`rod`, `plate`, ...).
    pub name: String,
    /// The fixed reference case.
    pub case: String,
    /// How the error is measured and against what.
    pub error: String,
    /// One sweep per knob.
    pub sweeps: Vec<Sweep>,
    /// The knob values the bundled presets use, for comparison.
    pub preset_defaults: Vec<(String, String)>,
    /// Wall time of the whole study (s).
    pub wall_s: f64,
    /// Extra line figures of the study's case, written as `<name>_<figure>.png`.
    #[serde(skip)]
    pub figures: Vec<Figure>,
}

/// A line figure of a study's case (a shape, a history), beside the
/// error-against-cost plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// File name part (`<study>_<name>.png`).
    pub name: String,
    /// Caption.
    pub title: String,
    /// Axis labels.
    pub x_label: String,
    /// Axis labels.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Axis ranges shown (`None`: the data's extent).
    pub x_range: Option<(f64, f64)>,
    /// Axis ranges shown (`None`: the data's extent, padded).
    pub y_range: Option<(f64, f64)>,
}

/// One curve of a [`Figure`].
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// (x, y) points, in order.
    pub points: Vec<(f64, f64)>,
    /// Dashed line.
    pub dashed: bool,
    /// Points marked (a sampled solution) rather than a plain line.
    pub markers: bool,
}

/// A point on the study's Pareto front: no other run is both faster and more accurate.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontPoint {
    /// Index of the sweep.
    pub sweep: usize,
    /// Index of the sample in it.
    pub sample: usize,
}

impl StudyReport {
    /// Pareto front of (median time, error) over all samples, fastest first.
    pub fn pareto_front(&self) -> Vec<FrontPoint> {
        let mut all: Vec<(usize, usize, f64, f64)> = Vec::new();
        for (i, sw) in self.sweeps.iter().enumerate() {
            for (j, s) in sw.samples.iter().enumerate() {
                all.push((i, j, s.time.median, s.error));
            }
        }
        all.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.3.total_cmp(&b.3)));
        let mut best = f64::INFINITY;
        let mut front = Vec::new();
        for (i, j, _, e) in all {
            if e < best {
                best = e;
                front.push(FrontPoint { sweep: i, sample: j });
            }
        }
        front
    }

    /// Per sweep: the recommended setting (cheapest within its tolerance).
    pub fn recommended(&self) -> Vec<(&Sweep, Option<&Sample>)> {
        self.sweeps.iter().map(|sw| (sw, sw.cheapest_within(sw.tolerance))).collect()
    }
}

/// Errors of a study.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A model failed during a sweep (it should not at these settings).
    #[error("study {study}, {knob} = {setting}: {message}")]
    Model {
        /// Study name.
        study: &'static str,
        /// Knob.
        knob: String,
        /// Setting.
        setting: f64,
        /// The model's error.
        message: String,
    },
    /// Writing the outputs failed.
    #[error("writing {path}: {message}")]
    Output {
        /// File.
        path: String,
        /// Cause.
        message: String,
    },
}

/// `maxᵢ |aᵢ − bᵢ|`: the error of a run's node positions against a reference run's.
pub fn max_distance(a: &[crate::math::DVec3], b: &[crate::math::DVec3]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (*p - *q).length()).fold(0.0, f64::max)
}

/// Node positions of a bundled rod preset at time `t_end`, stepped at `dt`
/// with the overrides `sets`, and the preset's rod length.
pub fn rod_preset_at(
    preset: &str,
    sets: &[String],
    dt: f64,
    t_end: f64,
) -> Result<(Vec<crate::math::DVec3>, f64), String> {
    use crate::models::{BuildMode, rod::RodModel};
    use crate::sim::Model;
    let steps = (t_end / dt).round() as u64;
    let mut all = sets.to_vec();
    all.extend([format!("dt={dt:e}"), format!("steps={steps}")]);
    let s = crate::preset::load(preset, &all).map_err(|e| e.to_string())?;
    let length = s.preset.rod.map_or(1.0, |r| r.length);
    let mut m = RodModel::build(&s, BuildMode::Run).map_err(|e| e.to_string())?;
    for _ in 0..steps {
        m.step().map_err(|e| e.to_string())?;
    }
    Ok((m.pipe.world.rod.x.clone(), length))
}

/// Shorthand for a model failure inside a sweep.
pub(crate) fn model_error(study: &'static str, knob: &str, setting: f64, e: impl std::fmt::Display) -> StudyError {
    StudyError::Model { study, knob: knob.to_string(), setting, message: e.to_string() }
}

/// Runs one study.
pub fn run(which: Which, opts: &StudyOptions) -> Result<Vec<StudyReport>, StudyError> {
    which
        .expand()
        .into_iter()
        .map(|w| {
            let t0 = Instant::now();
            let mut r = match w {
                Which::Rod => rod::study(opts),
                Which::Helix => helix::study(opts),
                Which::Localized => localized::study(opts),
                Which::Corner => corner::study(opts),
                Which::Flow => flow::study(opts),
                Which::Plate => plate::study(opts),
                Which::Poro => poro::study(opts),
                Which::Cells => cells::study(opts),
                Which::Tv => tv::study(opts),
                Which::All => unreachable!("expanded above"),
            }?;
            r.wall_s = t0.elapsed().as_secs_f64();
            Ok(r)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(h: f64, e: f64, t: f64) -> Sample {
        Sample { setting: h, h, error: e, time: Timing { median: t, min: t, max: t, repeats: 1 } }
    }

    fn report(samples: Vec<Sample>) -> StudyReport {
        StudyReport {
            name: "t".into(),
            case: String::new(),
            error: String::new(),
            sweeps: vec![Sweep {
                tolerance: 1e-2,
                floor: 0.0,
                order_is_lower_bound: false,
                knob: "k".into(),
                h_label: "h".into(),
                theory_order: 2.0,
                theory_note: String::new(),
                samples,
            }],
            preset_defaults: vec![],
            wall_s: 0.0,
            figures: vec![],
        }
    }

    #[test]
    fn observed_order_is_the_log_log_slope() {
        let r = report((1..5).map(|k| sample(0.5f64.powi(k), 3.0 * 0.5f64.powi(2 * k), 1.0)).collect());
        let p = r.sweeps[0].observed_order().unwrap();
        assert!((p - 2.0).abs() < 1e-12, "{p}");
    }

    #[test]
    fn front_keeps_only_undominated_runs_and_recommendation_is_cheapest_within_tol() {
        // (time, error): (1, 0.1), (2, 0.2) dominated, (3, 0.005), (4, 0.001).
        let r = report(vec![
            sample(1.0, 0.1, 1.0),
            sample(2.0, 0.2, 2.0),
            sample(3.0, 0.005, 3.0),
            sample(4.0, 0.001, 4.0),
        ]);
        let front: Vec<usize> = r.pareto_front().iter().map(|f| f.sample).collect();
        assert_eq!(front, vec![0, 2, 3]);
        let rec = r.recommended();
        assert_eq!(rec[0].1.map(|s| s.setting), Some(3.0));
    }
}
