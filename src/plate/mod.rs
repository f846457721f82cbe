//! Föppl–von Kármán film on a thin viscoelastic substrate (paper §3.1 and
//! §3.3, eqs. `plategrowth1bis`, `plategrowth2bis`, `strain`, `stress`,
//! `residualstress`; Huang, Hong & Suo 2005).
//!
//! What is modelled: a thin elastic film (modulus `E(x)`, Poisson ratio `ν`,
//! thickness `h`) bonded to a thin viscoelastic layer (rubbery modulus
//! `μ_v`, Poisson ratio `ν_v`, viscosity `η_v`, thickness `h_v`); the
//! out-of-plane deflection `ξ` and in-plane displacement `u` relax by the
//! substrate's Kelvin-type response, driven by a residual (growth) strain
//! `ε⁰` supplied by a generator or by the cells automaton
//! ([`PlatePipeline::set_residual_strain`]). The film may exist only where the
//! colony is (a mask with a small stated outside stiffness) and may have a
//! soft corona around a hard core. The growth moment `C_M` of eq.
//! `plategrowth1bis` is supported and zero by default (see [`residual`]).
//!
//! Water migration and swelling are the optional `poroelastic` stage
//! ([`poro`], `docs/poroelastic.md`); without it the corona is a prescribed
//! modulus field.
//!
//! What is not: finite rotations beyond FvK, thick substrates (the
//! thin-layer limit `k h_v ≪ 1` is assumed, as in the paper), contact or adhesion failure, non-periodic boundaries (the grid is a
//! periodic cell; keep the colony away from the edges).
//!
//! Numerics: semi-implicit Fourier spectral step with a stabilised split
//! for the variable modulus ([`spectral_step`]), run as two fused passes
//! over half-transformed fields ([`passes`]); transforms planned once
//! ([`fft2`], [`passes`]), no allocation per step.

pub mod bench;
pub mod coupling;
pub mod fft2;
pub mod film;
pub mod mesh;
pub mod metrics;
pub mod params;
pub mod passes;
pub mod poro;
pub mod residual;
pub mod spectral_step;

#[cfg(test)]
mod order_tests;
#[cfg(test)]
mod reference;
#[cfg(test)]
mod tests;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

pub use coupling::CouplingParams;
pub use mesh::SurfaceMesh;
pub use metrics::Energy;
pub use params::{FilmLayout, PlateGroups, PlateParams, Stepper};
pub use residual::{ResidualSource, ResidualStrain, ResidualStrainSpec};
pub use spectral_step::{Material, PlateState, SpectralSolver, Stage};

use crate::check::Invalid;
use crate::field::Field2;

/// Errors of the plate model.
#[derive(Debug, thiserror::Error)]
pub enum PlateError {
    /// A parameter is out of range.
    #[error("plate parameter {0}")]
    Invalid(#[from] Invalid),
    /// An input field does not match the `n × n` grid.
    #[error("plate input `{what}` is {nx}×{ny}, the grid is {n}×{n}")]
    Shape {
        /// Which input.
        what: &'static str,
        /// Its columns.
        nx: usize,
        /// Its rows.
        ny: usize,
        /// Grid size.
        n: usize,
    },
    /// An input field holds a non-finite value.
    #[error("plate input `{what}` is not finite at cell ({i}, {j})")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// Column.
        i: usize,
        /// Row.
        j: usize,
    },
    /// The state became non-finite (diverged).
    #[error("plate diverged at step {step}: {quantity} is not finite at cell ({i}, {j})")]
    NonFinite {
        /// Step at which it was detected.
        step: u64,
        /// Quantity name.
        quantity: &'static str,
        /// Column.
        i: usize,
        /// Row.
        j: usize,
    },
    /// The poroelastic stage failed (see [`poro::PoroError`]).
    #[error(transparent)]
    Poro(#[from] poro::PoroError),
}

/// Driver: parameters, material, state and solver of one plate simulation.
#[derive(Debug)]
pub struct PlatePipeline {
    params: PlateParams,
    state: PlateState,
    material: Material,
    solver: SpectralSolver,
    core: Vec<bool>,
    corona: Vec<bool>,
    pattern_radius: f64,
    /// The real-space fields (`state.xi`, the solver's derived fields)
    /// describe an earlier state than the spectra (after lean steps).
    stale: bool,
    /// The `poroelastic` stage, when the effect is on.
    poro: Option<Box<poro::PoroStage>>,
}

fn check_field(what: &'static str, f: &Field2, n: usize) -> Result<(), PlateError> {
    if f.nx != n || f.ny != n {
        return Err(PlateError::Shape { what, nx: f.nx, ny: f.ny, n });
    }
    if let Some((i, j)) = f.first_non_finite() {
        return Err(PlateError::NonFiniteInput { what, i, j });
    }
    Ok(())
}

impl PlatePipeline {
    /// A scene with white-noise initial deflection (RMS `params.noise`,
    /// seeded), zero in-plane displacement, and the given residual strain.
    pub fn new(params: &PlateParams, residual: impl Into<ResidualSource>, seed: u64) -> Result<Self, PlateError> {
        params.validate()?;
        let n = params.n;
        let residual = match residual.into() {
            ResidualSource::Spec(s) => {
                s.validate().map_err(|e| e.within("residual"))?;
                s.build(n, params.dx, params.young, params.poisson)
            }
            ResidualSource::Fields(f) => f,
        };
        check_residual(&residual, n)?;
        let (mask, young) = film::build_film(params);
        let material = Material { mask, young, residual, moment: None };
        let mut solver = SpectralSolver::new(params, &material);
        let mut xi = Field2::zeros(n, n, params.dx);
        if params.noise > 0.0 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            // noise > 0 and finite (validated), so the distribution exists.
            if let Ok(dist) = Normal::new(0.0, params.noise) {
                for v in xi.data.iter_mut() {
                    *v = dist.sample(&mut rng);
                }
            }
        }
        let mut state = PlateState {
            step: 0,
            time: 0.0,
            xi,
            xi_hat: solver.fft_mut().make_spec(),
            ux_hat: solver.fft_mut().make_spec(),
            uy_hat: solver.fft_mut().make_spec(),
        };
        solver.analyse_xi(&mut state);
        solver.refresh(params, &mut state, &material);
        let (core, corona) = metrics::core_corona(&material);
        let mut s = Self {
            params: params.clone(),
            state,
            material,
            solver,
            core,
            corona,
            pattern_radius: 0.0,
            stale: false,
            poro: None,
        };
        s.pattern_radius = s.estimate_pattern_radius();
        Ok(s)
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), PlateError> {
        self.advance(true)
    }

    /// Advances `steps` time steps. Only the last one writes the real-space
    /// fields (deflection, strain, stress), which no step reads: the others
    /// advance the spectra alone.
    pub fn run(&mut self, steps: usize) -> Result<(), PlateError> {
        for k in 0..steps {
            self.advance(k + 1 == steps)?;
        }
        Ok(())
    }

    /// Advances one time step without writing the real-space fields: until
    /// [`Self::sync_fields`], [`Self::state`]'s `xi`, the metrics and the
    /// images describe the last state that stored them (see
    /// [`Self::fields_current`]). For drivers that read the fields less
    /// often than they step (about 10% faster at 256²).
    pub fn step_spectra(&mut self) -> Result<(), PlateError> {
        self.advance(false)
    }

    /// Writes the real-space fields of the current state if lean steps
    /// left them behind (costs about one step).
    pub fn sync_fields(&mut self) {
        if self.stale {
            self.solver.synthesise(&self.params, &mut self.state, &self.material);
            self.stale = false;
        }
    }

    /// True when the real-space fields describe the current state.
    pub fn fields_current(&self) -> bool {
        !self.stale
    }

    fn advance(&mut self, store: bool) -> Result<(), PlateError> {
        self.poro_stage()?;
        let r = self.solver.step(&self.params, &mut self.state, &self.material, store);
        // A failed step located the bad cell in freshly written fields.
        self.stale = !store && r.is_ok();
        r.map_err(|e| PlateError::NonFinite {
            step: self.state.step + 1,
            quantity: e.quantity,
            i: e.cell.0,
            j: e.cell.1,
        })
    }

    /// Simulated time.
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Steps taken.
    pub fn step_count(&self) -> u64 {
        self.state.step
    }

    /// Parameters.
    pub fn params(&self) -> &PlateParams {
        &self.params
    }

    /// State (plain data; its real-space `xi` lags the spectra after
    /// [`Self::step_spectra`] until [`Self::sync_fields`]).
    pub fn state(&self) -> &PlateState {
        &self.state
    }

    /// Material fields.
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// Stage list of the step, in run order (for `biofilm check`).
    pub fn stages(&self) -> &[Stage] {
        self.solver.stages()
    }

    /// The stage names in the order they run.
    pub fn stage_names(&self) -> Vec<&'static str> {
        let poro = self.poro.as_deref().map_or(&[][..], |p| p.steps());
        poro.iter().map(|s| s.name()).chain(self.stages().iter().map(|s| s.name())).collect()
    }

    /// Reference modulus of the stabilised split.
    pub fn e_ref(&self) -> f64 {
        self.solver.e_ref()
    }

    /// Derived groups for the largest compressive load the residual strain
    /// produces (see [`ResidualStrain::max_compressive_load`]).
    pub fn groups(&self) -> PlateGroups {
        let p = &self.params;
        self.params.groups(self.material.residual.max_compressive_load(p.young, p.poisson, p.thickness))
    }

    /// Replaces the residual strain (coupling with the cells automaton).
    pub fn set_residual_strain(&mut self, residual: ResidualStrain) -> Result<(), PlateError> {
        check_residual(&residual, self.params.n)?;
        self.material.residual = residual;
        if let Some(p) = self.poro.as_deref_mut() {
            p.rebase_residual(&mut self.material);
        }
        self.solver.refresh(&self.params, &mut self.state, &self.material);
        if !matches!(self.params.layout, FilmLayout::Disc { .. } | FilmLayout::Corona { .. }) {
            self.pattern_radius = self.estimate_pattern_radius();
        }
        Ok(())
    }

    /// Replaces the colony mask (values clamped to [0, 1]); the modulus
    /// becomes `E (r + (1 − r) mask)` with `r = outside_ratio`.
    pub fn set_mask(&mut self, mask: &Field2) -> Result<(), PlateError> {
        check_field("mask", mask, self.params.n)?;
        let young = film::modulus_from_mask(mask, self.params.young, self.params.outside_ratio);
        let mut m = mask.clone();
        m.data.iter_mut().for_each(|v| *v = v.clamp(0.0, 1.0));
        if let Some(p) = self.poro.as_deref_mut() {
            p.follow_mask(&m);
        }
        self.material.mask = m;
        self.set_modulus(&young)
    }

    /// Replaces the Young's modulus field (all values must be > 0).
    pub fn set_modulus(&mut self, young: &Field2) -> Result<(), PlateError> {
        check_field("young", young, self.params.n)?;
        if let Some(k) = young.data.iter().position(|&e| e <= 0.0) {
            return Err(PlateError::Invalid(Invalid::new("young(x)", young.data[k], "> 0 everywhere")));
        }
        self.material.young = young.clone();
        if let Some(p) = self.poro.as_deref_mut() {
            p.rebase_young(&mut self.material);
        }
        self.solver.set_material(&self.params, &self.material);
        self.solver.refresh(&self.params, &mut self.state, &self.material);
        let (core, corona) = metrics::core_corona(&self.material);
        self.core = core;
        self.corona = corona;
        Ok(())
    }

    /// Sets the growth moment `C_M` (1/length) of eq. `plategrowth1bis`;
    /// `None` removes it (the default, see [`residual`]).
    pub fn set_growth_moment(&mut self, moment: Option<Field2>) -> Result<(), PlateError> {
        if let Some(m) = &moment {
            check_field("growth_moment", m, self.params.n)?;
        }
        self.material.moment = moment;
        self.solver.set_material(&self.params, &self.material);
        self.solver.refresh(&self.params, &mut self.state, &self.material);
        Ok(())
    }

    /// Replaces the deflection `ξ` (e.g. to seed a mode); `u` is kept.
    pub fn set_deflection(&mut self, xi: &Field2) -> Result<(), PlateError> {
        check_field("xi", xi, self.params.n)?;
        self.state.xi.data.copy_from_slice(&xi.data);
        self.solver.analyse_xi(&mut self.state);
        self.solver.refresh(&self.params, &mut self.state, &self.material);
        self.stale = false;
        Ok(())
    }

    /// Radius of the circles on which wrinkles are counted: the layout's
    /// colony radius, else the equivalent radius of the region where the
    /// residual strain's trace exceeds half its extreme, else 0.45 L.
    fn estimate_pattern_radius(&self) -> f64 {
        let p = &self.params;
        match p.layout {
            FilmLayout::Disc { radius, .. } | FilmLayout::Corona { radius, .. } => radius,
            FilmLayout::Uniform => {
                let r = &self.material.residual;
                let tr: Vec<f64> = r.xx.data.iter().zip(&r.yy.data).map(|(a, b)| a + b).collect();
                let peak = tr.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let l = p.n as f64 * p.dx;
                if peak == 0.0 {
                    return 0.45 * l;
                }
                let cnt = tr.iter().filter(|v| v.abs() > 0.5 * peak).count();
                if cnt == tr.len() { 0.45 * l } else { (cnt as f64 * p.dx * p.dx / std::f64::consts::PI).sqrt() }
            }
        }
    }

    /// Radius used for the `wrinkles_r*` metrics.
    pub fn pattern_radius(&self) -> f64 {
        self.pattern_radius
    }

    /// Sets the radius (length units) of the circles and annuli of the
    /// wrinkle metrics: the coupled scene follows its growing colony
    /// instead of the layout's fixed disc. Ignored unless finite and > 0.
    pub fn set_pattern_radius(&mut self, radius: f64) {
        if radius.is_finite() && radius > 0.0 {
            self.pattern_radius = radius;
        }
    }

    /// Orientation order and normalised wrinkle count on `bins` annuli of
    /// equal width from the centre to the pattern radius `R_p`: one
    /// `[r_mid, R, normalised count]` per annulus (length units;
    /// [`metrics::radial_order`], [`metrics::normalised_wrinkles`]). Shows
    /// where rings give way to radial wrinkles and where they branch.
    pub fn orientation_profile(&self, bins: usize) -> Vec<[f64; 3]> {
        let c = 0.5 * self.params.n as f64;
        let xi = &self.state.xi;
        let k = metrics::dominant_wavenumber(&self.state.xi_hat, self.params.n, self.params.dx).unwrap_or(f64::NAN);
        let a = metrics::count_threshold(xi, self.params.thickness);
        let w = self.pattern_radius / bins.max(1) as f64;
        (0..bins)
            .map(|b| {
                let (r0, r1) = (b as f64 * w, (b + 1) as f64 * w);
                [
                    0.5 * (r0 + r1),
                    metrics::radial_order(xi, (c, c), r0, r1),
                    metrics::normalised_wrinkles(xi, (c, c), r0, r1, k, a),
                ]
            })
            .collect()
    }

    /// Radial wrinkle counts on circles of the given radii (length units)
    /// around the grid centre.
    pub fn radial_wrinkle_counts(&self, radii: &[f64]) -> Vec<f64> {
        let c = 0.5 * self.params.n as f64;
        radii.iter().map(|&r| metrics::wrinkle_count(&self.state.xi, (c, c), r)).collect()
    }

    /// Orientation order and normalised wrinkle counts over the inner
    /// (`0 … R/2`) and outer (`R/2 … R`) annuli around the grid centre, `R`
    /// the pattern radius of the `wrinkles_r*` counts
    /// ([`metrics::radial_order`], [`metrics::normalised_wrinkles`]).
    pub fn orientation_order(&self) -> OrientationOrder {
        let k = metrics::dominant_wavenumber(&self.state.xi_hat, self.params.n, self.params.dx);
        self.orientation_order_at(k.unwrap_or(f64::NAN))
    }

    /// [`Self::orientation_order`] with the dominant wavenumber `k` given.
    fn orientation_order_at(&self, k: f64) -> OrientationOrder {
        let c = 0.5 * self.params.n as f64;
        let (xi, r) = (&self.state.xi, self.pattern_radius);
        let a = metrics::count_threshold(xi, self.params.thickness);
        OrientationOrder {
            inner: metrics::radial_order(xi, (c, c), 0.0, 0.5 * r),
            outer: metrics::radial_order(xi, (c, c), 0.5 * r, r),
            wrinkles_inner: metrics::normalised_wrinkles(xi, (c, c), 0.0, 0.5 * r, k, a),
            wrinkles_outer: metrics::normalised_wrinkles(xi, (c, c), 0.5 * r, r, k, a),
        }
    }

    /// RMS deflection of the current state, from the spectrum (current
    /// even after lean steps; no transform).
    pub fn rms_deflection(&self) -> f64 {
        metrics::rms_from_spectrum(&self.state.xi_hat, self.params.n)
    }

    /// Dominant wavelength (length units) from the radial power spectrum.
    pub fn dominant_wavelength(&self) -> Option<f64> {
        metrics::dominant_wavenumber(&self.state.xi_hat, self.params.n, self.params.dx)
            .map(|k| 2.0 * std::f64::consts::PI / k)
    }

    /// Elastic energy of the current state.
    pub fn energy(&self) -> Energy {
        let s = &self.solver;
        metrics::energy(&self.params, &self.state, &self.material, &s.derived, s.needs_lap(), s.bending())
    }

    /// RMS deflection over the hard core and over the soft corona (0 when a
    /// region is empty).
    pub fn core_corona_rms(&self) -> (f64, f64) {
        (metrics::region_rms(&self.state.xi, |k| self.core[k]), metrics::region_rms(&self.state.xi, |k| self.corona[k]))
    }

    /// Scalar metrics to plot.
    pub fn metrics(&self) -> Vec<(&'static str, f64)> {
        let (lo, hi) = self.state.xi.min_max();
        let max_abs = lo.abs().max(hi.abs());
        let k = metrics::dominant_wavenumber(&self.state.xi_hat, self.params.n, self.params.dx);
        let lambda = k.map_or(f64::NAN, |k| 2.0 * std::f64::consts::PI / k);
        let r = self.pattern_radius;
        let counts = self.radial_wrinkle_counts(&[0.25 * r, 0.5 * r, 0.75 * r, 0.95 * r]);
        let order = self.orientation_order_at(k.unwrap_or(f64::NAN));
        let e = self.energy();
        let (core, corona) = self.core_corona_rms();
        let d = &self.solver.derived;
        let mean_p = d.sxx.data.iter().zip(&d.syy.data).map(|(a, b)| 0.5 * (a + b)).sum::<f64>() / d.sxx.len() as f64;
        vec![
            ("time", self.state.time),
            ("step", self.state.step as f64),
            ("max_abs_xi", max_abs),
            ("height_range_dx", (hi - lo) / self.params.dx),
            ("rms_xi", self.state.xi.rms()),
            ("dominant_wavelength", lambda),
            ("dominant_wavelength_dx", lambda / self.params.dx),
            ("wrinkles_r25", counts[0]),
            ("wrinkles_r50", counts[1]),
            ("wrinkles_r75", counts[2]),
            ("wrinkles_r95", counts[3]),
            ("radial_order_inner", order.inner),
            ("radial_order_outer", order.outer),
            ("wrinkles_norm_inner", order.wrinkles_inner),
            ("wrinkles_norm_outer", order.wrinkles_outer),
            ("energy", e.total()),
            ("energy_stretch", e.stretch),
            ("energy_bend", e.bend),
            ("energy_substrate", e.substrate),
            ("rms_core", core),
            ("rms_corona", corona),
            ("mean_stress", mean_p),
        ]
    }

    /// Same as [`Self::metrics`].
    pub fn summary(&self) -> Vec<(&'static str, f64)> {
        self.metrics()
    }

    /// 2D fields to show as images.
    pub fn fields(&self) -> Vec<(&'static str, &Field2)> {
        let d = &self.solver.derived;
        let r = &self.material.residual;
        vec![
            ("xi", &self.state.xi),
            ("strain_xx", &d.exx),
            ("strain_yy", &d.eyy),
            ("strain_xy", &d.exy),
            ("stress_xx", &d.sxx),
            ("stress_yy", &d.syy),
            ("stress_xy", &d.sxy),
            ("residual_xx", &r.xx),
            ("residual_yy", &r.yy),
            ("residual_xy", &r.xy),
            ("young", &self.material.young),
            ("mask", &self.material.mask),
        ]
    }

    /// Triangle mesh of the deflected film (every `stride` points, heights
    /// scaled by `z_scale`).
    pub fn surface_mesh(&self, stride: usize, z_scale: f64) -> SurfaceMesh {
        mesh::surface_mesh(&self.state.xi, stride, z_scale)
    }
}

/// Orientation order of the wrinkles per annulus ([`PlatePipeline::orientation_order`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrientationOrder {
    /// `R` over `0 … R_p/2` (+1 radial, −1 rings, 0 isotropic).
    pub inner: f64,
    /// `R` over `R_p/2 … R_p`.
    pub outer: f64,
    /// Normalised wrinkle count over `0 … R_p/2` (1 radial, 1/√2 isotropic, 0 rings).
    pub wrinkles_inner: f64,
    /// Normalised wrinkle count over `R_p/2 … R_p`.
    pub wrinkles_outer: f64,
}

fn check_residual(r: &ResidualStrain, n: usize) -> Result<(), PlateError> {
    check_field("residual_xx", &r.xx, n)?;
    check_field("residual_yy", &r.yy, n)?;
    check_field("residual_xy", &r.xy, n)
}
