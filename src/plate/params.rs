//! Parameters of the Föppl–von Kármán film on a thin viscoelastic layer
//! (paper eqs. `plategrowth1bis`, `plategrowth2bis`, `stress`; Huang, Hong &
//! Suo 2005) and the derived groups that `biofilm check` prints.
//!
//! Default units are dimensionless: lengths in grid spacings (`dx = 1`, film
//! thickness `h = 1`), stresses in units of the film's Young's modulus
//! (`E = 1`), times in units of `η_v / E`. With the defaults the critical
//! wavelength `2π/k_c` is ≈ 16 dx, the threshold load `N_c = 2√(DK)` ≈ 0.0284
//! E·h, and `dt = 2` is ≈ 33× the explicit biharmonic limit.

use serde::{Deserialize, Serialize};

use crate::check::{Invalid, count_in, in_open_range, in_range, non_negative, positive};

/// Where the film is and how stiff it is (spatially varying Young's modulus).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum FilmLayout {
    /// Film everywhere with modulus `E` (periodic sheet).
    Uniform,
    /// A disc of film of radius `radius` (dx units, centred on the grid)
    /// with a smooth `tanh` edge of width `edge`; outside, the modulus is
    /// `outside_ratio · E`.
    Disc {
        /// Colony radius, in length units.
        radius: f64,
        /// Edge width of the `tanh` profile, in length units.
        edge: f64,
    },
    /// Soft swollen corona around a hard core (paper §3.3, "wrinkled
    /// coronas"): modulus `E` for `r < core_radius`, `corona_ratio · E` for
    /// `core_radius < r < radius`, `outside_ratio · E` beyond.
    Corona {
        /// Radius of the hard core, in length units.
        core_radius: f64,
        /// Colony radius, in length units.
        radius: f64,
        /// Edge width of both `tanh` steps, in length units.
        edge: f64,
        /// Corona modulus over core modulus, in (0, 1].
        corona_ratio: f64,
    },
}

/// How the out-of-plane step treats its linear part (see
/// `src/plate/spectral_step.rs`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Stepper {
    /// First-order IMEX: `D_ref Δ²`, `μ_v/η_v` and the stress stabiliser
    /// implicit, the stress coupling explicit. Unconditionally stable, but
    /// its amplification `(1 + dt A)/(1 + dt B)` is not a function of the
    /// growth rate `A − B` alone, so it selects a longer wavelength than
    /// `λ_m` (6.2 dx against 5.05 dx at 10 N_c and dt = 2).
    #[default]
    Imex,
    /// First-order exponential time differencing (ETD1) about the grid-mean
    /// stress `σ̄`: the mode-wise linear operator `−c (D_ref k⁴ + h σ̄:k k +
    /// h S k²) − μ_v/η_v` is integrated exactly and the rest (`σ − σ̄`, the
    /// stabiliser, the modulus remainder) enters through `φ₁`; the
    /// stabiliser `S` is taken from `σ − σ̄`. Exact for the linearised
    /// problem under a uniform stress, so the onset selects `λ_m` at any
    /// dt; the growth per step is `e^{dt s}`, so keep `dt · s_max ≲ 1`
    /// (`s_max = C h_v N²/(4 D η_v) − μ_v/η_v`, [`PlateGroups::s_max`]; 0.2
    /// at 10 N_c with the defaults, so dt = 2 gives 0.4).
    Exponential,
}

/// Parameters of the plate model (`[plate]` preset table).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PlateParams {
    /// Film Young's modulus `E` (stress unit). Default 1.
    pub young: f64,
    /// Film Poisson ratio `ν`. Default 0.3.
    pub poisson: f64,
    /// Film thickness `h` (length unit). Default 1.
    pub thickness: f64,
    /// Substrate rubbery modulus `μ_v` (stress unit). Default 2e-3.
    pub sub_modulus: f64,
    /// Substrate Poisson ratio `ν_v`, in [0, 0.5). Default 0.45.
    pub sub_poisson: f64,
    /// Substrate viscosity `η_v` (stress × time). Default 1.
    pub sub_viscosity: f64,
    /// Substrate thickness `h_v` (length unit). Default 10.
    pub sub_thickness: f64,
    /// Grid points per side `n` (even, 8..=4096). Default 128.
    pub n: usize,
    /// Grid spacing `dx` (length unit). Default 1.
    pub dx: f64,
    /// Time step `dt` (time unit). Default 2.
    pub dt: f64,
    /// Film geometry and modulus field. Default `Uniform`.
    pub layout: FilmLayout,
    /// Modulus outside the colony as a fraction of `E` (the film "exists
    /// only where the colony is"; a small stiffness keeps the bending
    /// operator well posed). Default 1e-2.
    pub outside_ratio: f64,
    /// Implicit reference modulus `E_ref = ref_factor · max E(x)` of the
    /// stabilised split; must be ≥ 1 (≥ ½ is the linear stability bound).
    /// Default 1.
    pub ref_factor: f64,
    /// Stress stabiliser factor: `h S Δξ` with `S = stress_stab · max |σ|`
    /// (largest principal stress magnitude over the grid) is added
    /// implicitly and subtracted explicitly in the out-of-plane step, which
    /// keeps large dt stable in tension and in the nonlinear regime; 0
    /// disables it. With the exponential stepper `S` is measured from
    /// `σ − σ̄` (σ̄ the grid mean). Default 1.
    pub stress_stab: f64,
    /// Amplitude (RMS, length unit) of the white-noise initial deflection.
    /// Default 1e-3.
    pub noise: f64,
    /// Use the rayon pool for the step's two passes (blocks of spectrum
    /// rows, runs of grid rows; two lanes per thread, at most 8) and the
    /// set-up FFTs.
    /// Unset (the default): the pool when `n` ≥ 128 and it has more than
    /// one thread ([`PlateParams::uses_pool`]; on the 2-core machines it is
    /// 1.1–1.5× faster from 128² up, slower at 32² and 64²: see
    /// docs/performance.md, "Plate step"). The results are the same either
    /// way.
    pub parallel: Option<bool>,
    /// 2/3-rule dealiasing (Orszag): after every step the deflection and
    /// the in-plane displacement keep only the modes with `|k_x|, |k_y| ≤
    /// n/3 · 2π/L` (two thirds of the grid's largest wavenumber), so the
    /// quadratic product `½∇ξ⊗∇ξ` wraps only into the removed band and the
    /// product `σ·∇ξ`'s wrapped third harmonic is discarded
    /// (`src/plate/spectral_step.rs`, "Dealiasing"). Costs nothing
    /// measurable. Default false.
    pub dealias: bool,
    /// Out-of-plane time stepper: `"imex"` or `"exponential"` (see
    /// [`Stepper`]). Default `"imex"`.
    pub stepper: Stepper,
}

impl Default for PlateParams {
    fn default() -> Self {
        Self {
            young: 1.0,
            poisson: 0.3,
            thickness: 1.0,
            sub_modulus: 2e-3,
            sub_poisson: 0.45,
            sub_viscosity: 1.0,
            sub_thickness: 10.0,
            n: 128,
            dx: 1.0,
            dt: 2.0,
            layout: FilmLayout::Uniform,
            outside_ratio: 1e-2,
            ref_factor: 1.0,
            stress_stab: 1.0,
            noise: 1e-3,
            parallel: None,
            dealias: false,
            stepper: Stepper::Imex,
        }
    }
}

/// Derived constants and dimensionless groups of the model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlateGroups {
    /// `C = (1 − 2ν_v) / (2(1 − ν_v))` (eq. `plategrowth1bis` prefactor).
    pub c: f64,
    /// Plane-strain modulus `Ē = E / (1 − ν²)`.
    pub e_bar: f64,
    /// Bending stiffness `D = Ē h³ / 12`.
    pub d: f64,
    /// Thin-layer foundation stiffness `K = μ_v / (C h_v)`.
    pub k: f64,
    /// Critical wavenumber `k_c = (K/D)^{1/4}`.
    pub k_c: f64,
    /// Critical wavelength `2π/k_c` in grid spacings.
    pub lambda_c_dx: f64,
    /// Critical load `N_c = 2√(DK)` (force per length).
    pub n_c: f64,
    /// Uniaxial critical residual strain `N_c / (E h)` (`σ_yy = 0`).
    pub strain_c_uniaxial: f64,
    /// Equibiaxial critical residual strain `N_c / (Ē (1+ν) h)`.
    pub strain_c_equibiaxial: f64,
    /// The load `N = σ₀ h` the fastest mode refers to.
    pub load: f64,
    /// `N / N_c`.
    pub load_ratio: f64,
    /// Fastest-growing wavenumber `k_m = √(N / 2D)` (0 if `N ≤ 0`).
    pub k_m: f64,
    /// Its wavelength in grid spacings (∞ if `N ≤ 0`).
    pub lambda_m_dx: f64,
    /// Largest linear growth rate `s(k_m) = C h_v/η_v · N²/(4D) − μ_v/η_v`.
    pub s_max: f64,
    /// Forward-Euler limit of the biharmonic + substrate term at the grid's
    /// largest wavenumber, `2 / (C h_v D k_max⁴/η_v + μ_v/η_v)`,
    /// `k_max² = 2π²/dx²`.
    pub dt_explicit_biharmonic: f64,
    /// `dt / dt_explicit_biharmonic`.
    pub dt_ratio: f64,
    /// Relaxation time of the substrate, `η_v/μ_v`.
    pub t_relax: f64,
}

/// Smallest grid for which an unset `plate.parallel` uses the pool (on two
/// cores: 1.1–1.5× faster at 128² and up, 10–50% slower at 32² and 64²).
pub const POOL_MIN_N: usize = 128;

impl PlateParams {
    /// Whether the step runs on the rayon pool: `parallel` when set, else
    /// when `n ≥` [`POOL_MIN_N`] and the pool has more than one thread.
    pub fn uses_pool(&self) -> bool {
        self.parallel.unwrap_or(self.n >= POOL_MIN_N && rayon::current_num_threads() > 1)
    }

    /// Checks ranges; the key names the offending field.
    pub fn validate(&self) -> Result<(), Invalid> {
        positive("young", self.young)?;
        in_open_range("poisson", self.poisson, -1.0, 0.5)?;
        positive("thickness", self.thickness)?;
        positive("sub_modulus", self.sub_modulus)?;
        if !(self.sub_poisson.is_finite() && (0.0..0.5).contains(&self.sub_poisson)) {
            return Err(Invalid::new("sub_poisson", self.sub_poisson, "a number in [0, 0.5)"));
        }
        positive("sub_viscosity", self.sub_viscosity)?;
        positive("sub_thickness", self.sub_thickness)?;
        count_in("n", self.n, 8, 4096)?;
        if !self.n.is_multiple_of(2) {
            return Err(Invalid::new("n", self.n, "an even integer"));
        }
        positive("dx", self.dx)?;
        positive("dt", self.dt)?;
        in_range("outside_ratio", self.outside_ratio, 1e-9, 1.0)?;
        if !(self.ref_factor.is_finite() && self.ref_factor >= 1.0) {
            return Err(Invalid::new("ref_factor", self.ref_factor, "a finite number >= 1"));
        }
        non_negative("stress_stab", self.stress_stab)?;
        non_negative("noise", self.noise)?;
        let half = 0.5 * self.n as f64 * self.dx;
        match &self.layout {
            FilmLayout::Uniform => {}
            FilmLayout::Disc { radius, edge } => {
                in_range("layout.radius", *radius, 0.0, half).and_then(|_| positive("layout.radius", *radius))?;
                positive("layout.edge", *edge)?;
            }
            FilmLayout::Corona { core_radius, radius, edge, corona_ratio } => {
                in_range("layout.radius", *radius, 0.0, half).and_then(|_| positive("layout.radius", *radius))?;
                in_range("layout.core_radius", *core_radius, 0.0, *radius)?;
                positive("layout.edge", *edge)?;
                in_range("layout.corona_ratio", *corona_ratio, 1e-6, 1.0)?;
            }
        }
        Ok(())
    }

    /// `C = (1 − 2ν_v)/(2(1 − ν_v))`.
    pub fn c(&self) -> f64 {
        (1.0 - 2.0 * self.sub_poisson) / (2.0 * (1.0 - self.sub_poisson))
    }

    /// `Ē = E/(1 − ν²)` for modulus `e`.
    pub fn e_bar_of(&self, e: f64) -> f64 {
        e / (1.0 - self.poisson * self.poisson)
    }

    /// `D = Ē h³/12` for modulus `e`.
    pub fn d_of(&self, e: f64) -> f64 {
        self.e_bar_of(e) * self.thickness.powi(3) / 12.0
    }

    /// `K = μ_v/(C h_v)`.
    pub fn k_foundation(&self) -> f64 {
        self.sub_modulus / (self.c() * self.sub_thickness)
    }

    /// Out-of-plane mobility `C h_v/η_v` (eq. `plategrowth1bis`).
    pub fn mobility_xi(&self) -> f64 {
        self.c() * self.sub_thickness / self.sub_viscosity
    }

    /// In-plane prefactor `h_v h/η_v` (eq. `plategrowth2bis`).
    pub fn mobility_u(&self) -> f64 {
        self.sub_thickness * self.thickness / self.sub_viscosity
    }

    /// Substrate relaxation rate `μ_v/η_v`.
    pub fn relax_rate(&self) -> f64 {
        self.sub_modulus / self.sub_viscosity
    }

    /// Linear growth rate of a mode `e^{ikx + st}` under uniform uniaxial
    /// compressive load `N = σ₀ h` with modulus `E` (Huang, Hong & Suo 2005,
    /// thin-layer limit): `s(k) = C h_v/η_v (N k² − D k⁴) − μ_v/η_v`.
    pub fn growth_rate(&self, load: f64, k: f64) -> f64 {
        self.mobility_xi() * (load * k * k - self.d_of(self.young) * k.powi(4)) - self.relax_rate()
    }

    /// Derived groups for compressive load `load = σ₀ h` (force per length).
    pub fn groups(&self, load: f64) -> PlateGroups {
        let c = self.c();
        let e_bar = self.e_bar_of(self.young);
        let d = self.d_of(self.young);
        let k = self.k_foundation();
        let k_c = (k / d).powf(0.25);
        let n_c = 2.0 * (d * k).sqrt();
        let k_m = if load > 0.0 { (load / (2.0 * d)).sqrt() } else { 0.0 };
        let kmax4 = (2.0 * (std::f64::consts::PI / self.dx).powi(2)).powi(2);
        let dt_explicit = 2.0 / (self.mobility_xi() * d * kmax4 + self.relax_rate());
        PlateGroups {
            c,
            e_bar,
            d,
            k,
            k_c,
            lambda_c_dx: 2.0 * std::f64::consts::PI / k_c / self.dx,
            n_c,
            strain_c_uniaxial: n_c / (self.young * self.thickness),
            strain_c_equibiaxial: n_c / (e_bar * (1.0 + self.poisson) * self.thickness),
            load,
            load_ratio: load / n_c,
            k_m,
            lambda_m_dx: if k_m > 0.0 { 2.0 * std::f64::consts::PI / k_m / self.dx } else { f64::INFINITY },
            s_max: if load > 0.0 {
                self.mobility_xi() * load * load / (4.0 * d) - self.relax_rate()
            } else {
                -self.relax_rate()
            },
            dt_explicit_biharmonic: dt_explicit,
            dt_ratio: self.dt / dt_explicit,
            t_relax: self.sub_viscosity / self.sub_modulus,
        }
    }
}
