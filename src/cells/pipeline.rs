//! The automaton's pipeline: its state, the ordered stages of a step
//! (built once from the parameters: a stage whose process is switched off,
//! such as waste with `k_w = 0`, is left out), metrics and fields.

use super::CellsError;
use super::automaton::{Automaton, Rules, StepCounts, TileField};
use super::colony::{CellState, Colony};
use super::diffusion::Chemistry;
use super::ensemble::{EnsembleStrain, RuleStages, Start, ensemble_strain};
use super::growth::{GrowthFields, growth_tensor, normalise_w};
use super::params::{CellsParams, GrowthVector};
use crate::field::Field2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::time::Instant;

/// The stages of one automaton step, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Diffusion domain and coefficients from the current colony.
    Geometry,
    /// Quasi-steady nutrient solve.
    Nutrient,
    /// Quasi-steady waste solve (skipped when `k_w = 0`).
    Waste,
    /// Ensemble-averaged `ε⁰` from the current configuration (when `ensemble > 0`).
    Ensemble,
    /// Dead cells reabsorbed or necrotic (skipped when `k_w = 0`: nothing dies).
    Reabsorption,
    /// Death (skipped when `k_w = 0`).
    Death,
    /// Division and pushes.
    Division,
    /// Depleting reservoir update (when `reservoir_depth > 0`).
    Reservoir,
    /// Growth tensor, `ε⁰` and the image fields.
    GrowthTensor,
}

impl Stage {
    /// Stage name for logs.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Geometry => "geometry",
            Stage::Nutrient => "nutrient",
            Stage::Waste => "waste",
            Stage::Ensemble => "ensemble",
            Stage::Reabsorption => "reabsorption",
            Stage::Death => "death",
            Stage::Division => "division",
            Stage::Reservoir => "reservoir",
            Stage::GrowthTensor => "growth_tensor",
        }
    }
}

/// Top-view image fields.
#[derive(Clone, Debug)]
struct Views {
    state_top: Field2,
    height: Field2,
    c_n_top: Field2,
    c_n_column: Field2,
    c_w_top: Field2,
    c_w_column: Field2,
}

/// A biofilm colony on agar, stepped by the automaton.
#[derive(Clone, Debug)]
pub struct CellsPipeline {
    params: CellsParams,
    seed: u64,
    steps: u64,
    colony: Colony,
    chem: Chemistry,
    automaton: Automaton,
    rng: ChaCha8Rng,
    rules: Rules,
    stages: Vec<Stage>,
    w_norm: Vec<[f64; 3]>,
    /// The per-cell growth vector laid out per tile (`growth_vector = per_cell`).
    w_scratch: Vec<[i32; 3]>,
    growth: GrowthFields,
    ensemble: Option<EnsembleStrain>,
    last: StepCounts,
    stage_seconds: Vec<f64>,
    views: Views,
}

impl CellsPipeline {
    /// A validated scene with the inoculum and quasi-steady fields.
    pub fn new(params: &CellsParams, seed: u64) -> Result<Self, CellsError> {
        params.validate()?;
        let p = params.clone();
        let colony = Colony::inoculate(p.nx, p.ny, p.nz, p.a, &p.inoculum);
        let chem = Chemistry::new(&p);
        let automaton = Automaton::new(&colony, p.push_paths);
        let mut stages = vec![Stage::Geometry, Stage::Nutrient];
        let dies = p.k_w > 0.0;
        if dies {
            stages.push(Stage::Waste);
        }
        if p.ensemble > 0 {
            stages.push(Stage::Ensemble);
        }
        if dies {
            stages.extend([Stage::Reabsorption, Stage::Death]);
        }
        stages.push(Stage::Division);
        if p.reservoir_depth > 0.0 {
            stages.push(Stage::Reservoir);
        }
        stages.push(Stage::GrowthTensor);
        let z = Field2::zeros(p.nx, p.ny, p.a);
        let views = Views {
            state_top: z.clone(),
            height: z.clone(),
            c_n_top: z.clone(),
            c_n_column: z.clone(),
            c_w_top: z.clone(),
            c_w_column: z,
        };
        let rules =
            Rules { a_n: p.a_n, a_w: p.a_w, m: p.reabsorb_neighbours, max_push: p.max_push, paths: p.push_paths };
        let n = colony.state.len();
        let mut s = Self {
            rng: ChaCha8Rng::seed_from_u64(seed),
            seed,
            steps: 0,
            growth: GrowthFields::zeros(p.nx, p.ny, p.a),
            w_norm: vec![[0.0; 3]; n],
            w_scratch: vec![[0; 3]; n],
            ensemble: None,
            last: StepCounts::default(),
            stage_seconds: vec![0.0; stages.len()],
            stages,
            rules,
            colony,
            chem,
            automaton,
            views,
            params: p,
        };
        // Quasi-steady fields of the inoculum, so the first frame shows them.
        s.solve_fields()?;
        s.update_views();
        Ok(s)
    }

    /// Parameters.
    pub fn params(&self) -> &CellsParams {
        &self.params
    }

    /// Stages a step runs, in order.
    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    /// The stage names in the order they run.
    pub fn stage_names(&self) -> Vec<&'static str> {
        self.stages.iter().map(|s| s.name()).collect()
    }

    /// Cumulative wall time per stage (seconds), in [`CellsPipeline::stages`] order.
    pub fn stage_seconds(&self) -> &[f64] {
        &self.stage_seconds
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time (`steps · step_time`).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.params.step_time
    }

    /// The tiles.
    pub fn colony(&self) -> &Colony {
        &self.colony
    }

    /// The concentration fields and their solvers.
    pub fn chemistry(&self) -> &Chemistry {
        &self.chem
    }

    /// Growth tensor and `ε⁰` of the last step.
    pub fn growth(&self) -> &GrowthFields {
        &self.growth
    }

    /// Ensemble-averaged `ε⁰` of the last step (when enabled).
    pub fn ensemble(&self) -> Option<&EnsembleStrain> {
        self.ensemble.as_ref()
    }

    /// What the last step did.
    pub fn last_counts(&self) -> StepCounts {
        self.last
    }

    /// Nutrient flux balance of the last solve.
    pub fn nutrient_balance(&self) -> super::diffusion::Balance {
        self.chem.nutrient_balance(&self.params)
    }

    /// The current configuration as the start of an ensemble (§3.3): tiles,
    /// quasi-steady fields, rules and the rule stages the scene runs.
    pub fn ensemble_start(&self) -> Start<'_> {
        let (c_n, c_w) = self.fields_of();
        let dies = self.params.k_w > 0.0;
        Start {
            colony: &self.colony,
            c_n,
            c_w,
            rules: self.rules,
            stages: RuleStages { reabsorb: dies, death: dies, division: true },
            edge: self.params.edge_gradient,
            frame: self.params.growth_vector,
        }
    }

    fn fields_of(&self) -> (TileField<'_>, TileField<'_>) {
        let (nza, nz) = (self.params.nz_agar, self.params.nz);
        (TileField { data: &self.chem.c_n, nz_agar: nza, nz }, TileField { data: &self.chem.c_w, nz_agar: nza, nz })
    }

    fn solve_fields(&mut self) -> Result<(), CellsError> {
        self.chem.set_geometry(&self.colony, &self.params);
        self.solve_nutrient()?;
        if self.params.k_w > 0.0 {
            self.solve_waste()?;
        }
        Ok(())
    }

    fn check_report(&self, rep: super::SolveReport, quantity: &'static str, scale: f64) -> Result<(), CellsError> {
        if let Some((q, i, j, k)) = self.chem.first_non_finite() {
            return Err(CellsError::NonFinite { step: self.steps + 1, quantity: q, i, j, k });
        }
        if !rep.converged {
            return Err(CellsError::NotConverged {
                step: self.steps + 1,
                quantity,
                residual: rep.residual,
                tol: self.params.tol * scale,
                cycles: rep.cycles,
            });
        }
        Ok(())
    }

    fn solve_nutrient(&mut self) -> Result<(), CellsError> {
        let rep = self.chem.solve_nutrient(&self.params);
        let scale = if self.params.k_n > 0.0 { self.params.k_n } else { 1.0 };
        self.check_report(rep, "nutrient", scale)
    }

    fn solve_waste(&mut self) -> Result<(), CellsError> {
        let rep = self.chem.solve_waste(&self.params);
        let scale = if self.params.k_w > 0.0 { self.params.k_w } else { 1.0 };
        self.check_report(rep, "waste", scale)
    }

    /// Advances one automaton step (the stages in order).
    pub fn step(&mut self) -> Result<(), CellsError> {
        self.last = StepCounts::default();
        if !self.params.cumulative_w {
            self.colony.reset_w();
        }
        for q in 0..self.stages.len() {
            let t0 = Instant::now();
            self.run_stage(self.stages[q])?;
            self.stage_seconds[q] += t0.elapsed().as_secs_f64();
        }
        self.steps += 1;
        Ok(())
    }

    fn run_stage(&mut self, stage: Stage) -> Result<(), CellsError> {
        let rules = self.rules;
        match stage {
            Stage::Geometry => self.chem.set_geometry(&self.colony, &self.params),
            Stage::Nutrient => self.solve_nutrient()?,
            Stage::Waste => self.solve_waste()?,
            Stage::Ensemble => {
                let e = ensemble_strain(&self.ensemble_start(), self.params.ensemble, self.seed, self.steps);
                self.ensemble = Some(e);
            }
            Stage::Reabsorption => {
                let mut counts = self.last;
                self.automaton.reabsorb(&mut self.colony, &rules, &mut counts);
                self.last = counts;
            }
            Stage::Death => {
                let mut counts = self.last;
                let c_w = TileField { data: &self.chem.c_w, nz_agar: self.params.nz_agar, nz: self.params.nz };
                self.automaton.death(&mut self.colony, c_w, &rules, &mut self.rng, &mut counts);
                self.last = counts;
            }
            Stage::Division => {
                let mut counts = self.last;
                let c_n = TileField { data: &self.chem.c_n, nz_agar: self.params.nz_agar, nz: self.params.nz };
                self.automaton.division(&mut self.colony, c_n, &rules, &mut self.rng, &mut counts);
                self.last = counts;
            }
            Stage::Reservoir => {
                // The reservoir (area nx·ny·a², depth d) loses what it delivered this step.
                let inflow = self.chem.nutrient_balance(&self.params).inflow;
                let p = &self.params;
                let volume = p.nx as f64 * p.ny as f64 * p.a * p.a * p.reservoir_depth;
                self.chem.c0 = (self.chem.c0 - inflow * p.step_time / volume).max(0.0);
            }
            Stage::GrowthTensor => {
                match self.params.growth_vector {
                    GrowthVector::PerTile => normalise_w(&self.colony.w, self.colony.a, &mut self.w_norm),
                    GrowthVector::PerCell => {
                        self.colony.cell_w_by_tile(&mut self.w_scratch);
                        normalise_w(&self.w_scratch, self.colony.a, &mut self.w_norm);
                    }
                }
                growth_tensor(&self.colony, &self.w_norm, self.params.edge_gradient, &mut self.growth);
                if let Some((i, j)) = self.growth.eps_xx.first_non_finite() {
                    return Err(CellsError::NonFinite { step: self.steps + 1, quantity: "eps0_xx", i, j, k: 0 });
                }
                self.update_views();
            }
        }
        Ok(())
    }

    fn update_views(&mut self) {
        let (nx, ny, nz, nza) = (self.params.nx, self.params.ny, self.params.nz, self.params.nz_agar);
        let nzt = nz + nza;
        let c = &self.colony;
        let v = &mut self.views;
        for j in 0..ny {
            for i in 0..nx {
                let q = j * nx + i;
                let base = (j * nx + i) * nzt;
                let (mut top, mut h) = (CellState::Empty, 0usize);
                let (mut sn, mut sw) = (0.0, 0.0);
                for k in 0..nz {
                    let s = c.state[c.idx(i, j, k)];
                    if s.occupied() {
                        top = s;
                        h = k + 1;
                        sn += self.chem.c_n[base + nza + k];
                        sw += self.chem.c_w[base + nza + k];
                    }
                }
                let n = c.column_height(i, j);
                // Topmost domain tile: the top cell, or the agar surface for a bare column.
                let kt = if h > 0 { nza + h - 1 } else { nza - 1 };
                v.state_top.data[q] = top.code();
                v.height.data[q] = n as f64 * c.a;
                v.c_n_top.data[q] = self.chem.c_n[base + kt];
                v.c_w_top.data[q] = self.chem.c_w[base + kt];
                v.c_n_column.data[q] = if n > 0 { sn / n as f64 } else { self.chem.c_n[base + kt] };
                v.c_w_column.data[q] = if n > 0 { sw / n as f64 } else { self.chem.c_w[base + kt] };
            }
        }
    }

    /// Scalar metrics: cell counts by state, colony radius (area-equivalent
    /// `√(A/π)` of the footprint, and the largest centre distance), mean
    /// thickness over occupied columns, solver residuals and cycles, the
    /// `ε⁰_xx` range and what the last step did.
    pub fn metrics(&self) -> Vec<(&'static str, f64)> {
        let [_, alive, dead, necrotic] = self.colony.counts();
        let p = &self.params;
        let (cx, cy) = ((p.nx as f64 - 1.0) / 2.0, (p.ny as f64 - 1.0) / 2.0);
        let (mut cols, mut tiles, mut rmax) = (0usize, 0usize, 0.0f64);
        for j in 0..p.ny {
            for i in 0..p.nx {
                let h = self.colony.column_height(i, j);
                if h > 0 {
                    cols += 1;
                    tiles += h;
                    rmax = rmax.max(((i as f64 - cx).powi(2) + (j as f64 - cy).powi(2)).sqrt() * p.a);
                }
            }
        }
        let radius = (cols as f64 / std::f64::consts::PI).sqrt() * p.a;
        let thickness = if cols > 0 { tiles as f64 / cols as f64 * p.a } else { 0.0 };
        let (emin, emax) = self.growth.eps_xx.min_max();
        let l = self.last;
        let mut m = vec![
            ("alive", alive as f64),
            ("dead", dead as f64),
            ("necrotic", necrotic as f64),
            ("cells", (alive + dead + necrotic) as f64),
            ("radius", radius),
            ("radius_max", rmax),
            ("colony_anisotropy", self.colony.anisotropy()),
            ("thickness_mean", thickness),
            ("nutrient_residual", self.chem.report_n.residual),
            ("nutrient_cycles", self.chem.report_n.cycles as f64),
            ("waste_residual", self.chem.report_w.residual),
            ("waste_cycles", self.chem.report_w.cycles as f64),
            ("nutrient_balance_error", self.nutrient_balance().relative_error()),
            ("c_reservoir", self.chem.c0),
            ("eps0_xx_min", emin),
            ("eps0_xx_max", emax),
            ("divisions", l.divisions as f64),
            ("blocked", l.blocked as f64),
            ("deaths", l.deaths as f64),
            ("reabsorbed", l.reabsorbed as f64),
            ("necrotized", l.necrotized as f64),
        ];
        if let Some(e) = &self.ensemble {
            let (a, b) = e.eps_xx.min_max();
            m.push(("eps0_xx_av_min", a));
            m.push(("eps0_xx_av_max", b));
        }
        m
    }

    /// Summary: the metrics.
    pub fn summary(&self) -> Vec<(&'static str, f64)> {
        self.metrics()
    }

    /// 2D fields to show: top-view state code (0 empty, 1 alive, 2 dead,
    /// 3 necrotic; the topmost cell), height, nutrient and waste at the top
    /// cell and averaged over the column's cells (the agar surface value for
    /// bare columns), `ε⁰` of the last step and, when enabled, its ensemble
    /// average.
    pub fn fields(&self) -> Vec<(&'static str, &Field2)> {
        let v = &self.views;
        let mut f = vec![
            ("state_top", &v.state_top),
            ("height", &v.height),
            ("c_n_top", &v.c_n_top),
            ("c_n_column", &v.c_n_column),
            ("c_w_top", &v.c_w_top),
            ("c_w_column", &v.c_w_column),
            ("eps0_xx", &self.growth.eps_xx),
            ("eps0_xy", &self.growth.eps_xy),
            ("eps0_yy", &self.growth.eps_yy),
        ];
        if let Some(e) = &self.ensemble {
            f.extend([("eps0_xx_av", &e.eps_xx), ("eps0_xy_av", &e.eps_xy), ("eps0_yy_av", &e.eps_yy)]);
        }
        f
    }
}
