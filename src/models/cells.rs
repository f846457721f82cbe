//! The biofilm-on-agar automaton as a runnable scene (paper §3.2–3.3,
//! Fig. 8): cell states, nutrient and waste, and the residual strain ε⁰ —
//! raw, ensemble-averaged, and (with the `denoise` effect) TV-filtered —
//! shown side by side with one colour range.

use super::{BuildError, metric};
use crate::cells::{CellsError, CellsPipeline};
use crate::denoise::{TvParams, TvReport, denoise};
use crate::field::Field2;
use crate::preset::{Effect, SceneSpec};
use crate::sim::{Model, SimError};
use crate::viz::frame::Colormap;
use crate::viz::{ImagePanel, Item, Layout};
use serde_json::{Map, Value, json};

/// A runnable automaton scene.
pub struct CellsModel {
    /// The automaton (public for tests and studies).
    pub cells: CellsPipeline,
    tv: Option<TvParams>,
    /// The factor the strain is multiplied by before anyone uses it (the
    /// plate's `coupling.strain_scale`; 1 alone). The TV filter's μ, λ and
    /// tol refer to the scaled strain (see [`Self::set_strain_scale`]).
    strain_scale: f64,
    /// The TV-filtered ε⁰ components (xx, xy, yy), each with its report.
    filtered: Option<([Field2; 3], [TvReport; 3])>,
    cycles: (f64, u64),
    /// The ε⁰ colour range, fixed at the first frame with a strain.
    range: Option<f64>,
}

fn sim_error(e: CellsError) -> SimError {
    let hint = match &e {
        CellsError::NotConverged { .. } => Some("raise cells.max_cycles or loosen cells.tol".to_string()),
        CellsError::NonFinite { .. } => Some("check the rates k_n, k_w against the diffusion coefficients".into()),
        CellsError::Invalid(_) => None,
    };
    let place = match &e {
        CellsError::NonFinite { i, j, k, .. } => format!("tile ({i}, {j}, {k})"),
        _ => "automaton".into(),
    };
    SimError { message: e.to_string(), place, hint }
}

impl CellsModel {
    /// Builds the colony and solves the initial fields.
    pub fn build(scene: &SceneSpec) -> Result<Self, BuildError> {
        let p = &scene.preset;
        let mut params = p.cells.clone().ok_or_else(|| BuildError::Setup("no [cells] table".into()))?;
        // The preset's `dt` is the automaton step.
        params.step_time = p.dt;
        let cells = CellsPipeline::new(&params, p.seed).map_err(|e| BuildError::Setup(e.to_string()))?;
        let tv = scene.has(Effect::Denoise).then(|| p.denoise.unwrap_or_default());
        let mut m = Self { cells, tv, strain_scale: 1.0, filtered: None, cycles: (0.0, 0), range: None };
        m.filter().map_err(|e| BuildError::Setup(e.message))?;
        Ok(m)
    }

    /// Sets the factor `s` the strain's user multiplies it by (the coupled
    /// plate's `coupling.strain_scale`) and filters again. ROF is not scale
    /// invariant: minimising `TV(f) + μ/2 ‖f − s g‖²` gives `s · f*` where
    /// `f*` minimises `TV(f) + sμ/2 ‖f − g‖²`. The filter's `μ`, `λ`,
    /// `tol` and `target_error` are therefore taken to refer to the scaled
    /// strain `s g` (the strain the film sees), and the unscaled field is
    /// filtered with `sμ`, `sλ`, `tol/s` and `target_error/s` (the
    /// certified bound scales like the field): [`Self::strain`] stays in
    /// the automaton's units, and `s ·` [`Self::strain`] is the filter of
    /// `s g` with the given parameters (iterate by iterate for split
    /// Bregman; for Chambolle–Pock, whose step sizes depend on μ, only to
    /// the accuracy of the solve).
    pub fn set_strain_scale(&mut self, s: f64) -> Result<(), SimError> {
        self.strain_scale = s;
        self.filter()
    }

    /// The strain the plate would see: the ensemble average when enabled,
    /// else the last step's raw ε⁰ (xx, xy, yy).
    pub fn strain_source(&self) -> [&Field2; 3] {
        match self.cells.ensemble() {
            Some(e) => [&e.eps_xx, &e.eps_xy, &e.eps_yy],
            None => {
                let g = self.cells.growth();
                [&g.eps_xx, &g.eps_xy, &g.eps_yy]
            }
        }
    }

    /// The smoothed strain: TV-filtered when `denoise` is on, else the source.
    pub fn strain(&self) -> [&Field2; 3] {
        match &self.filtered {
            Some((f, _)) => [&f[0], &f[1], &f[2]],
            None => self.strain_source(),
        }
    }

    fn filter(&mut self) -> Result<(), SimError> {
        let Some(tv) = self.tv else { return Ok(()) };
        // μ, λ, tol given for the scaled strain (see `set_strain_scale`);
        // a zero scale leaves nothing to filter but is filtered as 1.
        let s = if self.strain_scale != 0.0 { self.strain_scale.abs() } else { 1.0 };
        let tv = TvParams {
            mu: tv.mu * s,
            lambda: tv.lambda * s,
            tol: tv.tol / s,
            target_error: tv.target_error.map(|e| e / s),
            ..tv
        };
        if let Err(e) = tv.validate() {
            return Err(SimError {
                message: format!("denoise.{} scaled by coupling.strain_scale = {}: {e}", e.key, self.strain_scale),
                place: "denoise stage".into(),
                hint: Some("μ and λ are multiplied, tol and target_error divided by |strain_scale|".into()),
            });
        }
        let src = self.strain_source();
        let mut out = Vec::with_capacity(3);
        let mut reports = Vec::with_capacity(3);
        for f in src {
            let (g, r) = denoise(f, &tv).map_err(|e| SimError {
                message: e.to_string(),
                place: "denoise stage".into(),
                hint: Some("check the [denoise] parameters".into()),
            })?;
            out.push(g);
            reports.push(r);
        }
        if let (Ok(f), Ok(r)) = (<[Field2; 3]>::try_from(out), <[TvReport; 3]>::try_from(reports)) {
            self.filtered = Some((f, r));
        }
        Ok(())
    }

    /// The TV reports of the last filter, one per component (xx, xy, yy).
    pub fn tv_reports(&self) -> Option<&[TvReport; 3]> {
        self.filtered.as_ref().map(|(_, r)| r)
    }

    /// A symmetric colour range for ε⁰, fixed for the run at the first frame
    /// that has a strain: the largest |value| of the smoothed strain, so the
    /// averaged and filtered fields use the full map and the raw field
    /// saturates where it is noisier.
    fn strain_range(&mut self) -> f64 {
        if let Some(r) = self.range {
            return r;
        }
        let m = self.strain().iter().flat_map(|f| f.data.iter()).fold(0.0_f64, |a, v| a.max(v.abs()));
        if m > 0.0 {
            self.range = Some(m);
            m
        } else {
            1.0
        }
    }
}

const STRAIN_NAMES: [&str; 3] = ["xx", "xy", "yy"];

impl Model for CellsModel {
    fn step(&mut self) -> Result<(), SimError> {
        self.cells.step().map_err(sim_error)?;
        let chem = self.cells.chemistry();
        self.cycles.0 += (chem.report_n.cycles + chem.report_w.cycles) as f64;
        self.cycles.1 += 1;
        self.filter()
    }

    fn time(&self) -> f64 {
        self.cells.time()
    }

    fn stages(&self) -> Vec<String> {
        let mut s: Vec<String> = self.cells.stage_names().into_iter().map(String::from).collect();
        if self.tv.is_some() {
            s.push("denoise".into());
        }
        s
    }

    fn frame(&mut self) -> Vec<Item> {
        let p = self.cells.params();
        let img = |path: &str, field: &Field2, range: [f64; 2], colormap| Item::Image {
            path: path.into(),
            field: field.clone(),
            range,
            colormap,
        };
        let mut items = Vec::new();
        for (name, f) in self.cells.fields() {
            let item = match name {
                "state_top" => img("cells/state", f, [0.0, 3.0], Colormap::Turbo),
                "height" => img("cells/height", f, [0.0, p.nz as f64 * p.a], Colormap::Viridis),
                "c_n_top" => img("cells/nutrient", f, [0.0, p.c_reservoir], Colormap::Viridis),
                "c_w_top" => img("cells/waste", f, [0.0, f.min_max().1.max(1e-12)], Colormap::Viridis),
                _ => continue,
            };
            items.push(item);
        }
        let r = self.strain_range();
        let g = self.cells.growth();
        for (c, f) in STRAIN_NAMES.iter().zip([&g.eps_xx, &g.eps_xy, &g.eps_yy]) {
            items.push(img(&format!("strain/raw/eps0_{c}"), f, [-r, r], Colormap::Turbo));
        }
        if let Some(e) = self.cells.ensemble() {
            for (c, f) in STRAIN_NAMES.iter().zip([&e.eps_xx, &e.eps_xy, &e.eps_yy]) {
                items.push(img(&format!("strain/averaged/eps0_{c}"), f, [-r, r], Colormap::Turbo));
            }
        }
        if let Some((fs, _)) = &self.filtered {
            for (c, f) in STRAIN_NAMES.iter().zip(fs) {
                items.push(img(&format!("strain/filtered/eps0_{c}"), f, [-r, r], Colormap::Turbo));
            }
        }
        items
    }

    fn metrics(&mut self) -> Vec<(&'static str, f64)> {
        let mut m = self.cells.metrics();
        if let Some((_, reps)) = &self.filtered {
            // The worst component: most iterations, largest last change.
            let it = reps.iter().map(|r| r.iterations).max().unwrap_or(0);
            // In the units of `tol`: the scaled strain's.
            let change = reps.iter().fold(0.0f64, |a, r| a.max(r.final_change)) * self.strain_scale.abs();
            m.push(("tv_iterations", it as f64));
            m.push(("tv_final_change", change));
        }
        m
    }

    fn static_items(&self) -> Vec<Item> {
        Vec::new()
    }

    fn layout(&self) -> Layout {
        let mut images = vec![
            ImagePanel { name: "cells (top view)".into(), path: "cells/state".into() },
            ImagePanel { name: "nutrient".into(), path: "cells/nutrient".into() },
            ImagePanel { name: "ε⁰ₓₓ raw".into(), path: "strain/raw/eps0_xx".into() },
        ];
        if self.cells.params().ensemble > 0 {
            images.push(ImagePanel { name: "ε⁰ₓₓ averaged".into(), path: "strain/averaged/eps0_xx".into() });
        }
        if self.filtered.is_some() {
            images.push(ImagePanel { name: "ε⁰ₓₓ filtered".into(), path: "strain/filtered/eps0_xx".into() });
        }
        Layout {
            views3d: vec![],
            plots: vec![
                Layout::plot("cells", &["alive", "dead", "necrotic"]),
                Layout::plot("colony", &["radius", "thickness_mean"]),
                Layout::plot("multigrid cycles", &["nutrient_cycles", "waste_cycles"]),
                Layout::plot("ε⁰ₓₓ range", &["eps0_xx_min", "eps0_xx_max", "eps0_xx_av_min", "eps0_xx_av_max"]),
            ],
            images,
        }
    }

    fn summary(&mut self) -> Map<String, Value> {
        let mut m = Map::new();
        let cells = self.cells.summary();
        for (k, v) in &cells {
            m.insert((*k).into(), json!(v));
        }
        m.insert("cells_alive".into(), json!(metric(&cells, "alive")));
        m.insert("cells_dead".into(), json!(metric(&cells, "dead")));
        m.insert("cells_necrotic".into(), json!(metric(&cells, "necrotic")));
        m.insert("colony_radius".into(), json!(metric(&cells, "radius")));
        m.insert("mean_thickness".into(), json!(metric(&cells, "thickness_mean")));
        let per_step = if self.cycles.1 > 0 { self.cycles.0 / self.cycles.1 as f64 } else { 0.0 };
        m.insert("diffusion_cycles_per_step".into(), json!(per_step));
        let (a, b) = self.strain()[0].min_max();
        m.insert("eps0_xx_range".into(), json!([a, b]));
        if let Some((_, reps)) = &self.filtered {
            // `tv_converged`: every component; `tv_iterations`: the most;
            // then each component's report.
            m.insert("tv_iterations".into(), json!(reps.iter().map(|r| r.iterations).max().unwrap_or(0)));
            m.insert("tv_converged".into(), json!(reps.iter().all(|r| r.converged)));
            for (c, r) in STRAIN_NAMES.iter().zip(reps) {
                m.insert(format!("tv_iterations_{c}"), json!(r.iterations));
                m.insert(format!("tv_converged_{c}"), json!(r.converged));
                m.insert(format!("tv_final_change_{c}"), json!(r.final_change * self.strain_scale.abs()));
            }
        }
        m
    }

    fn status(&self) -> Vec<(&'static str, f64)> {
        let m = self.cells.metrics();
        vec![("alive", metric(&m, "alive")), ("radius", metric(&m, "radius"))]
    }
}
