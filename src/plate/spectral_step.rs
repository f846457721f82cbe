//! Semi-implicit Fourier spectral time step for the FvK film on a thin
//! viscoelastic layer (paper eqs. `plategrowth1bis`, `plategrowth2bis`,
//! `strain`, `stress`; Huang, Hong & Suo 2005, thin-layer limit), periodic
//! `n × n` grid.
//!
//! With `c = C h_v/η_v`, `a = h_v h/η_v`, `m = μ_v/η_v`:
//!
//! ```text
//! ξ_t = c [ ∂_αβ M_αβ(ξ) + Δ(D C_M) + h ∂_β(σ_αβ ∂_α ξ) ] − m ξ
//! u_t = a ∇·σ − m u,   σ = Ē(x)[(1−ν) ε + ν tr ε I],
//! ε   = sym ∇u + ½ ∇ξ⊗∇ξ + ε⁰
//! ```
//!
//! Stabilised split (first-order IMEX): the stiff linear parts with a
//! constant reference modulus `E_ref ≥ max E(x)` — `−c D_ref Δ²ξ`, `−m ξ`,
//! `a ∇·σ_ref(u)`, `−m u` — are implicit (diagonal in Fourier space, a 2×2
//! solve per mode for `u`); the rest — the nonlinear stress coupling
//! `h ∂_β(σ_αβ ∂_α ξ)`, `½∇ξ⊗∇ξ`, `ε⁰`, and the variable-modulus remainders
//! `∂_αβ M(ξ; D(x)) + D_ref Δ²ξ` and `∇·σ(u; E(x)) − ∇·σ_ref(u)` — are
//! explicit. For frozen coefficients the remainder's amplification is
//! `(1 + dt c (D_ref − D) k⁴)/(1 + dt c D_ref k⁴) ∈ (0, 1]`, so the step is
//! unconditionally stable for `E_ref ≥ E/2` and dt stays as large as for a
//! uniform film. Steady states of the split are exact steady states.
//!
//! First derivatives use `i k` with the Nyquist wavenumber set to zero (so
//! real fields stay real); `k⁴` in the implicit bending uses the full `|k|`.
//!
//! Exponential stepper (`plate.stepper = "exponential"`, see
//! [`Stepper`]): the IMEX amplification `(1 + dt A)/(1 + dt B)` (`A` the
//! explicit drive and stabiliser, `B` the implicit damping) is not a
//! function of the growth rate `A − B` alone, and the denominator grows with
//! `k`, so its maximiser lies below `k_m`: 6.2 dx against λ_m = 5.05 dx at
//! 10 N_c and dt = 2 (5.8 dx without the stabiliser). The exponential
//! stepper integrates the linearisation about the grid-mean stress σ̄
//! exactly (ETD1), so under a uniform stress the step is `e^{dt s(k)}` and
//! selects `k_m` at any dt.
//!
//! Dealiasing (`plate.dealias`, off by default): the 2/3 rule on the state,
//! `ξ̂` and `û` projected onto `|k_x|, |k_y| ≤ K = (n−1)/3` after every
//! update, so the quadratic product `½∇ξ⊗∇ξ` wraps only into the removed
//! band and the wrapped third harmonic of `σ·∇ξ` is discarded with it (what
//! is and is not dealiased: `Scheme::project`). The projected scheme is
//! the same gradient flow restricted to the retained modes; it changes
//! nothing in the linear regime for retained modes.
//! The in-plane displacement and the deflection are advanced from the same
//! stress (Jacobi coupling). The real-space deflection, strain and stress
//! are outputs, not inputs, of a step: a step with `store` writes them for
//! the new state, a lean step does not (the step only needs the spectra),
//! and [`SpectralSolver::synthesise`] writes them on demand.
//!
//! The step runs as two fused passes ([`super::passes`]): the *column pass*
//! takes every analysed field (`σ`, `q = σ·∇ξ`, and the bending moments of
//! a variable-`D` film) through its column FFT, applies the implicit updates
//! mode by mode, and forms and column-transforms the spectra of every
//! synthesised field (`ξ`, `∇ξ`, `sym ∇u`, and `∂∂ξ` or `Δξ` when needed);
//! the *row pass* finishes their inverse transforms row by row, computes
//! strain, stress and flux there, and starts the forward transforms of the
//! analysed fields for the next step. The analysed fields of a step are
//! thus those of the state it starts from, exactly as in the unfused
//! scheme (kept as the test reference, `reference.rs`). `∂_x ξ` comes from
//! the column transform of `ξ̂` times `i k_x` in the row pass, and `∇ξ` and
//! `q` exist only one grid row at a time.

use rustfft::num_complex::Complex64;

use super::fft2::Fft2;
use super::params::{PlateParams, Stepper};
use super::passes::{ColumnBlock, GridRow, Passes, REAL_ROWS, RowSplit};
use super::residual::ResidualStrain;
use crate::field::Field2;

/// Named stages of one step, in run order (see [`SpectralSolver::stages`]).
/// The two passes always run; the optional terms are computed inside them
/// when listed and cost nothing when not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Per block of spectrum rows: column FFTs of `σ` and `q`, the implicit
    /// in-plane update (eq. `plategrowth2bis`) and out-of-plane update (eq.
    /// `plategrowth1bis`) from the stress of the current state (Jacobi
    /// coupling), then the spectra of `ξ`, `∇ξ` and `sym ∇u` of the new
    /// state and their inverse column FFTs.
    ColumnPass,
    /// Explicit remainder of the variable-`D` bending operator (only when
    /// `E(x)` is not uniform or `E_ref ≠ E`): the row pass forms the moments
    /// `M(ξ; D(x))` from `∂∂ξ` and starts their transforms, the column pass
    /// adds `∂_αβ M̂ + D_ref |k|⁴ ξ̂` to the out-of-plane update.
    BendingRemainder,
    /// Growth-moment source `Δ(D C_M)` added in the column pass (only when
    /// `C_M` is supplied; `Δξ` is then kept for the energy).
    GrowthMoment,
    /// Per grid row: inverse row FFTs of the synthesised fields, strain and
    /// stress (eqs. `strain`, `stress`), the flux `σ·∇ξ` and the stress
    /// stabiliser, then forward row FFTs of `σ` and `q` for the next step.
    RowPass,
    /// Non-finite detection on `ξ` and `σ`, from the sum of the principal
    /// stress magnitude the row pass gathers, which is non-finite wherever
    /// `∇ξ` or `σ` is (cells are located only on failure).
    FiniteCheck,
}

impl Stage {
    /// Stage name, as `biofilm check` lists it.
    pub fn name(self) -> &'static str {
        match self {
            Stage::ColumnPass => "column_pass",
            Stage::BendingRemainder => "bending_remainder",
            Stage::GrowthMoment => "growth_moment",
            Stage::RowPass => "row_pass",
            Stage::FiniteCheck => "finite_check",
        }
    }
}

/// A non-finite value found by [`Stage::FiniteCheck`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NonFinite {
    /// Quantity name.
    pub quantity: &'static str,
    /// Grid cell.
    pub cell: (usize, usize),
}

/// Material fields the step reads (plain data, owned by the scene).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Colony mask in [0, 1].
    pub mask: Field2,
    /// Young's modulus field `E(x)`.
    pub young: Field2,
    /// Residual strain `ε⁰`.
    pub residual: ResidualStrain,
    /// Growth moment `C_M` (1/length), `None` = 0.
    pub moment: Option<Field2>,
}

/// Dynamic state (plain data).
#[derive(Clone, Debug, PartialEq)]
pub struct PlateState {
    /// Steps taken.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Deflection `ξ` (real space).
    pub xi: Field2,
    /// `ξ̂` (transposed half spectrum, see [`Fft2`]).
    pub xi_hat: Vec<Complex64>,
    /// `û_x`.
    pub ux_hat: Vec<Complex64>,
    /// `û_y`.
    pub uy_hat: Vec<Complex64>,
}

/// Fields derived from the current state, recomputed every step. (The
/// gradient `∇ξ` and the flux `q = σ·∇ξ` live only one grid row at a time,
/// inside the row pass.)
#[derive(Clone, Debug)]
pub struct Derived {
    /// Total strain `ε_xx` (eq. `strain`).
    pub exx: Field2,
    /// `ε_yy`.
    pub eyy: Field2,
    /// `ε_xy`.
    pub exy: Field2,
    /// Stress `σ_xx` (eq. `stress`).
    pub sxx: Field2,
    /// `σ_yy`.
    pub syy: Field2,
    /// `σ_xy`.
    pub sxy: Field2,
    /// `Δξ` (kept up to date only for a variable-`D` film or a growth
    /// moment).
    pub lap: Field2,
    /// `ξ_xx ξ_yy − ξ_xy²` (the Hessian's determinant, from the same
    /// spectral derivatives as the bending moments; kept up to date only
    /// for a variable-`D` film, for the Gaussian-curvature term of the
    /// bending energy, see [`super::metrics::energy`]).
    pub gauss: Field2,
}

/// Synthesised fields of the column pass (work-buffer slot).
mod synth {
    /// `ξ`; its row transform times `i k_x` also gives `∂_x ξ`.
    pub const XI: usize = 0;
    /// `∂_y ξ`.
    pub const GY: usize = 1;
    /// `∂_x u_x`.
    pub const UXX: usize = 2;
    /// `∂_y u_y`.
    pub const UYY: usize = 3;
    /// `½(∂_y u_x + ∂_x u_y)`.
    pub const UXY: usize = 4;
    /// `∂_xx ξ` (bending remainder) or `Δξ` (growth moment alone).
    pub const XXX: usize = 5;
    /// `∂_yy ξ` (bending remainder).
    pub const XYY: usize = 6;
    /// `∂_xy ξ` (bending remainder).
    pub const XXY: usize = 7;
}

/// Analysed fields of the row pass (work-buffer slot).
mod analysed {
    /// `σ_xx`.
    pub const SXX: usize = 0;
    /// `σ_yy`.
    pub const SYY: usize = 1;
    /// `σ_xy`.
    pub const SXY: usize = 2;
    /// `q_x`.
    pub const QX: usize = 3;
    /// `q_y`.
    pub const QY: usize = 4;
    /// `M_xx` (bending remainder).
    pub const MXX: usize = 5;
    /// `M_yy` (bending remainder).
    pub const MYY: usize = 6;
    /// `M_xy` (bending remainder).
    pub const MXY: usize = 7;
}

/// The scheme's constants, wavenumbers and implicit factors.
#[derive(Debug)]
struct Scheme {
    n: usize,
    dt: f64,
    c: f64,
    a: f64,
    m: f64,
    nu: f64,
    h: f64,
    e_ref: f64,
    d_ref: f64,
    kx: Vec<f64>,
    ky: Vec<f64>,
    kdx: Vec<f64>,
    kdy: Vec<f64>,
    a11: Vec<f64>,
    a12: Vec<f64>,
    a22: Vec<f64>,
    /// `Δ(D C_M)` in Fourier space, when a growth moment is set.
    moment_hat: Option<Vec<Complex64>>,
    /// Whether the bending remainder runs.
    bending: bool,
    /// Largest retained wavenumber index of the 2/3 rule, `(n − 1)/3`
    /// (`None` without dealiasing; see [`Self::project`]).
    dealias: Option<usize>,
    /// The exponential stepper ([`Stepper::Exponential`]).
    exponential: bool,
}

/// What the row pass gathers for the stress stabiliser and the finite
/// check.
#[derive(Clone, Copy, Debug, Default)]
struct RowStats {
    /// Largest principal stress magnitude.
    s1_max: f64,
    /// Sum of the principal stress magnitudes: non-finite iff `∇ξ` or `σ`
    /// is somewhere (or the sum overflows, which is as alarming).
    check: f64,
    /// Sums of `σ_xx`, `σ_yy`, `σ_xy` (exponential stepper only).
    sum: [f64; 3],
}

impl RowStats {
    fn join(a: Self, b: Self) -> Self {
        let sum = [a.sum[0] + b.sum[0], a.sum[1] + b.sum[1], a.sum[2] + b.sum[2]];
        Self { s1_max: a.s1_max.max(b.s1_max), check: a.check + b.check, sum }
    }
}

/// The real fields the row pass writes, for a run of grid rows.
struct RowFields<'a> {
    n: usize,
    /// Grid rows of the view.
    rows: usize,
    /// Empty when `ξ` is not synthesised (a refresh keeps the given `ξ`).
    xi: &'a mut [f64],
    exx: &'a mut [f64],
    eyy: &'a mut [f64],
    exy: &'a mut [f64],
    sxx: &'a mut [f64],
    syy: &'a mut [f64],
    sxy: &'a mut [f64],
    /// Empty when `Δξ` is not kept.
    lap: &'a mut [f64],
    /// `ξ_xx ξ_yy − ξ_xy²`; empty when not kept (kept with the bending
    /// remainder on storing steps).
    gauss: &'a mut [f64],
}

/// `s.split_at_mut(at)`, with an empty slice splitting into two empty ones.
fn cut(s: &mut [f64], at: usize) -> (&mut [f64], &mut [f64]) {
    if s.is_empty() { s.split_at_mut(0) } else { s.split_at_mut(at) }
}

impl RowSplit for RowFields<'_> {
    fn rows(&self) -> usize {
        self.rows
    }

    fn split_at(self, at: usize) -> (Self, Self) {
        let k = at * self.n;
        let (xi0, xi1) = cut(self.xi, k);
        let (exx0, exx1) = cut(self.exx, k);
        let (eyy0, eyy1) = cut(self.eyy, k);
        let (exy0, exy1) = cut(self.exy, k);
        let (sxx0, sxx1) = cut(self.sxx, k);
        let (syy0, syy1) = cut(self.syy, k);
        let (sxy0, sxy1) = cut(self.sxy, k);
        let (lap0, lap1) = cut(self.lap, k);
        let (gauss0, gauss1) = cut(self.gauss, k);
        let (n, rows) = (self.n, self.rows);
        #[rustfmt::skip]
        let halves = (
            RowFields { n, rows: at, xi: xi0, exx: exx0, eyy: eyy0, exy: exy0, sxx: sxx0, syy: syy0, sxy: sxy0, lap: lap0, gauss: gauss0 },
            RowFields { n, rows: rows - at, xi: xi1, exx: exx1, eyy: eyy1, exy: exy1, sxx: sxx1, syy: syy1, sxy: sxy1, lap: lap1, gauss: gauss1 },
        );
        halves
    }
}

/// The scheme, its passes and the derived fields of the current state.
#[derive(Debug)]
pub struct SpectralSolver {
    scheme: Scheme,
    stress_stab: f64,
    /// Current stress stabiliser `S = stress_stab · max_x max(|σ_1|, |σ_2|)`
    /// (of `σ − σ̄` with the exponential stepper).
    stab: f64,
    /// Grid-mean stress `σ̄` (xx, yy, xy) of the last row pass (exponential
    /// stepper; zero otherwise).
    sbar: [f64; 3],
    /// Finite-check sum of the last row pass (for [`Stage::FiniteCheck`]).
    check: f64,
    /// Run the bending remainder even for a uniform modulus equal to
    /// `E_ref` (a modulus that will vary, see [`Self::mark_variable_modulus`]).
    variable: bool,
    stages: Vec<Stage>,
    fft: Fft2,
    passes: Passes,
    /// Derived fields of the current state.
    pub derived: Derived,
}

impl SpectralSolver {
    /// Plans the FFTs, precomputes the implicit factors and builds the stage
    /// list for `material`. `params` must be validated.
    pub fn new(params: &PlateParams, material: &Material) -> Self {
        let n = params.n;
        let fft = Fft2::new(n, params.uses_pool());
        let nh = fft.nh();
        let l = n as f64 * params.dx;
        let tau = 2.0 * std::f64::consts::PI / l;
        let kx: Vec<f64> = (0..nh).map(|i| tau * i as f64).collect();
        let ky: Vec<f64> = (0..n).map(|j| tau * if j < n / 2 { j as f64 } else { j as f64 - n as f64 }).collect();
        let kdx: Vec<f64> = kx.iter().enumerate().map(|(i, &k)| if i == n / 2 { 0.0 } else { k }).collect();
        let kdy: Vec<f64> = ky.iter().enumerate().map(|(j, &k)| if j == n / 2 { 0.0 } else { k }).collect();
        let zf = Field2::zeros(n, n, params.dx);
        let derived = Derived {
            exx: zf.clone(),
            eyy: zf.clone(),
            exy: zf.clone(),
            sxx: zf.clone(),
            syy: zf.clone(),
            sxy: zf.clone(),
            lap: zf.clone(),
            gauss: zf,
        };
        let scheme = Scheme {
            n,
            dt: params.dt,
            c: params.mobility_xi(),
            a: params.mobility_u(),
            m: params.relax_rate(),
            nu: params.poisson,
            h: params.thickness,
            e_ref: 0.0,
            d_ref: 0.0,
            kx,
            ky,
            kdx,
            kdy,
            a11: vec![0.0; nh * n],
            a12: vec![0.0; nh * n],
            a22: vec![0.0; nh * n],
            moment_hat: None,
            bending: false,
            dealias: params.dealias.then_some((n - 1) / 3),
            exponential: params.stepper == Stepper::Exponential,
        };
        let mut s = Self {
            scheme,
            stress_stab: params.stress_stab,
            stab: 0.0,
            sbar: [0.0; 3],
            check: 0.0,
            variable: false,
            stages: Vec::new(),
            passes: Passes::new(n, params.uses_pool()),
            fft,
            derived,
        };
        s.set_material(params, material);
        s
    }

    /// Re-derives `E_ref`, the implicit factors, the growth-moment source,
    /// the stage list and the pass buffers after the modulus field or `C_M`
    /// changed (call [`Self::refresh`] next).
    pub fn set_material(&mut self, params: &PlateParams, material: &Material) {
        let (emin, emax) = material.young.min_max();
        let k = &mut self.scheme;
        k.e_ref = params.ref_factor * emax;
        k.d_ref = params.d_of(k.e_ref);
        let uniform = !self.variable && emin == emax && params.ref_factor == 1.0;
        let (n, nh, dt) = (k.n, k.kx.len(), k.dt);
        let eb_ref = k.e_ref / (1.0 - k.nu * k.nu);
        for i in 0..nh {
            for j in 0..n {
                let idx = i * n + j;
                // A = (1 + dt m) I + dt a Ē_ref [(1−ν)/2 |kd|² I + (1+ν)/2 kd kdᵀ]
                let (p, q) = (k.kdx[i], k.kdy[j]);
                let kd2 = p * p + q * q;
                let g = dt * k.a * eb_ref;
                let d0 = 1.0 + dt * k.m + g * 0.5 * (1.0 - k.nu) * kd2;
                let b = g * 0.5 * (1.0 + k.nu);
                let (m11, m12, m22) = (d0 + b * p * p, b * p * q, d0 + b * q * q);
                let det = m11 * m22 - m12 * m12;
                k.a11[idx] = m22 / det;
                k.a12[idx] = -m12 / det;
                k.a22[idx] = m11 / det;
            }
        }
        k.bending = !uniform;
        k.moment_hat = material.moment.as_ref().map(|cm| {
            // Source Δ(D C_M): FFT of D(x) C_M(x), times −|k|².
            let dcm: Vec<f64> = material.young.data.iter().zip(&cm.data).map(|(e, c)| params.d_of(*e) * c).collect();
            let mut hat = self.fft.make_spec();
            self.fft.forward(&dcm, &mut hat);
            for i in 0..nh {
                for j in 0..n {
                    let k2 = k.kx[i] * k.kx[i] + k.ky[j] * k.ky[j];
                    hat[i * n + j] *= -k2;
                }
            }
            hat
        });
        self.stages.clear();
        self.stages.push(Stage::ColumnPass);
        if k.bending {
            self.stages.push(Stage::BendingRemainder);
        }
        if k.moment_hat.is_some() {
            self.stages.push(Stage::GrowthMoment);
        }
        self.stages.extend([Stage::RowPass, Stage::FiniteCheck]);
        let (n_in, n_out) = match (k.bending, k.moment_hat.is_some()) {
            (true, _) => (analysed::MXY + 1, synth::XXY + 1),
            (false, true) => (analysed::QY + 1, synth::XXX + 1),
            (false, false) => (analysed::QY + 1, synth::UXY + 1),
        };
        self.passes.set_fields(n_in, n_out);
    }

    /// From now on the modulus field may vary between steps without
    /// [`Self::set_material`]: the bending remainder runs even while it is
    /// uniform (call [`Self::set_material`] next).
    pub fn mark_variable_modulus(&mut self) {
        self.variable = true;
    }

    /// The stage list, in run order.
    pub fn stages(&self) -> &[Stage] {
        &self.stages
    }

    /// True when `Δξ` is kept in real space (variable `D` or a growth
    /// moment), i.e. when the bending remainder or moment stage runs.
    pub fn needs_lap(&self) -> bool {
        self.scheme.bending || self.scheme.moment_hat.is_some()
    }

    /// True when the bending remainder runs (the operator is `−∂_αβ M` with
    /// a variable `D`, and [`Derived::gauss`] is kept).
    pub fn bending(&self) -> bool {
        self.scheme.bending
    }

    /// Reference modulus `E_ref` of the stabilised split.
    pub fn e_ref(&self) -> f64 {
        self.scheme.e_ref
    }

    /// True when the FFTs use the rayon pool.
    pub fn parallel(&self) -> bool {
        self.passes.parallel()
    }

    /// Planned transforms (for metrics that need a spectrum).
    pub fn fft_mut(&mut self) -> &mut Fft2 {
        &mut self.fft
    }

    /// Forward transform of `state.xi` into `state.xi_hat` (after the
    /// deflection was set in real space).
    pub fn analyse_xi(&mut self, state: &mut PlateState) {
        self.fft.forward(&state.xi.data, &mut state.xi_hat);
        if self.scheme.dealias.is_some() {
            // The state lives in the retained modes (see `Scheme::project`):
            // project `ξ̂`, and `ξ` with it.
            let n = self.scheme.n;
            for i in 0..self.scheme.kx.len() {
                self.scheme.project(i, &mut state.xi_hat[i * n..(i + 1) * n]);
            }
            self.fft.inverse(&state.xi_hat, &mut state.xi.data);
        }
    }

    /// Recomputes the derived fields (gradients, strain, stress) of `state`
    /// and the analysed fields the next step starts from. The state is
    /// left as it is (`&mut` only because the column pass hands the
    /// spectra out mutably; without advancing it only reads them).
    pub fn refresh(&mut self, params: &PlateParams, state: &mut PlateState, material: &Material) {
        self.column_pass(false, [&mut state.xi_hat, &mut state.ux_hat, &mut state.uy_hat]);
        let stats = self.row_pass(params, None, material, true);
        self.take_stats(stats);
        if self.scheme.exponential {
            // Again, with the stabiliser measured from this state's σ̄ (the
            // row pass consumed the synthesised fields: both passes).
            self.column_pass(false, [&mut state.xi_hat, &mut state.ux_hat, &mut state.uy_hat]);
            let stats = self.row_pass(params, None, material, true);
            self.take_stats(stats);
        }
    }

    /// The stabiliser, the finite check and (exponential stepper) the mean
    /// stress from a row pass.
    fn take_stats(&mut self, stats: RowStats) {
        self.stab = self.stress_stab * stats.s1_max;
        self.check = stats.check;
        if self.scheme.exponential {
            let nn = (self.scheme.n * self.scheme.n) as f64;
            self.sbar = stats.sum.map(|v| v / nn);
        }
    }

    /// Advances `state` by one step of `dt`. With `store`, the step also
    /// writes the real-space deflection `state.xi` and the [`Derived`]
    /// fields of the new state; without, it only advances the spectra (the
    /// step itself needs no real-space field), and `state.xi` and
    /// [`Self::derived`] keep describing the last stored state. A driver
    /// stores on the steps whose fields someone reads.
    pub fn step(
        &mut self,
        params: &PlateParams,
        state: &mut PlateState,
        material: &Material,
        store: bool,
    ) -> Result<(), NonFinite> {
        for si in 0..self.stages.len() {
            match self.stages[si] {
                Stage::ColumnPass => {
                    self.column_pass(true, [&mut state.xi_hat, &mut state.ux_hat, &mut state.uy_hat]);
                }
                // Terms of the passes (see their docs).
                Stage::BendingRemainder | Stage::GrowthMoment => {}
                Stage::RowPass => {
                    let stats = self.row_pass(params, store.then_some(&mut state.xi), material, store);
                    self.take_stats(stats);
                }
                Stage::FiniteCheck => {
                    if !self.check.is_finite() && !store {
                        // Locate the cell in the stored fields of this state.
                        self.synthesise(params, state, material);
                    }
                    self.finite_check(state)?
                }
            }
        }
        state.step += 1;
        state.time += self.scheme.dt;
        Ok(())
    }

    /// Writes `state.xi` and the derived fields of `state` from its spectra
    /// (what a step with `store` writes), without advancing it.
    pub fn synthesise(&mut self, params: &PlateParams, state: &mut PlateState, material: &Material) {
        self.column_pass(false, [&mut state.xi_hat, &mut state.ux_hat, &mut state.uy_hat]);
        let stats = self.row_pass(params, Some(&mut state.xi), material, true);
        self.take_stats(stats);
    }

    /// [`Stage::ColumnPass`]: with `advance`, the implicit updates of
    /// `[ξ̂, û_x, û_y]` mode by mode, then the synthesised spectra of the
    /// (new) state for the row pass.
    fn column_pass(&mut self, advance: bool, spectra: [&mut [Complex64]; 3]) {
        let (k, stab, sbar) = (&self.scheme, self.stab, self.sbar);
        self.passes.column_pass(advance, spectra, &|blk, sp| k.modes(blk, sp, advance, stab, sbar));
    }

    /// [`Stage::RowPass`]: synthesised rows, strain, stress, flux and the
    /// analysed rows of the next step. `xi` is `None` in a refresh (which
    /// keeps the given `ξ`) and in a step that does not store; with
    /// `store`, the derived fields are written.
    fn row_pass(
        &mut self,
        params: &PlateParams,
        xi: Option<&mut Field2>,
        material: &Material,
        store: bool,
    ) -> RowStats {
        let k = &self.scheme;
        let lap = store && (self.scheme.bending || self.scheme.moment_hat.is_some());
        let with_xi = xi.is_some();
        let d = &mut self.derived;
        fn field(f: &mut Field2, store: bool) -> &mut [f64] {
            if store { &mut f.data[..] } else { &mut [][..] }
        }
        let view = RowFields {
            n: k.n,
            rows: k.n,
            xi: xi.map_or(&mut [][..], |f| &mut f.data[..]),
            exx: field(&mut d.exx, store),
            eyy: field(&mut d.eyy, store),
            exy: field(&mut d.exy, store),
            sxx: field(&mut d.sxx, store),
            syy: field(&mut d.syy, store),
            sxy: field(&mut d.sxy, store),
            lap: if lap { &mut d.lap.data } else { &mut [][..] },
            gauss: if store && self.scheme.bending { &mut d.gauss.data } else { &mut [][..] },
        };
        let consts = RowConsts {
            n: k.n,
            kdx: &k.kdx,
            nu: k.nu,
            ebf: params.e_bar_of(1.0),
            dfac: params.d_of(1.0),
            bending: k.bending,
            shift: k.exponential.then_some(self.sbar),
            lap_only: !k.bending && lap,
            with_xi,
            store,
        };
        self.passes.row_pass(view, &|v, g, scratch| consts.row(v, g, scratch, material), &RowStats::join)
    }

    fn finite_check(&self, state: &PlateState) -> Result<(), NonFinite> {
        let fields: [(&'static str, &Field2); 4] = [
            ("xi", &state.xi),
            ("stress_xx", &self.derived.sxx),
            ("stress_yy", &self.derived.syy),
            ("stress_xy", &self.derived.sxy),
        ];
        // Locate the cell only on failure (the fields are current then).
        if self.check.is_finite() {
            return Ok(());
        }
        let found = fields.iter().find_map(|(quantity, f)| f.first_non_finite().map(|cell| (*quantity, cell)));
        // Without a non-finite cell, the sum overflowed: stresses beyond 1e300.
        let (quantity, cell) = found.unwrap_or(("stress", (0, 0)));
        Err(NonFinite { quantity, cell })
    }
}

impl Scheme {
    /// The 2/3 rule (Orszag 1971) on spectrum row `i` (x-wavenumber index
    /// `i`, all `n` y-wavenumbers): zeroes the modes with `i > K` or
    /// `|j| > K`, `K = (n − 1)/3`. The state (`ξ̂`, `û`) is projected after
    /// every update: for fields in the retained box, a quadratic product's
    /// modes reach `2K`, and those beyond `n/2` wrap to `|j| ≥ n − 2K > K`,
    /// into the removed band only. So the retained modes of `½∇ξ⊗∇ξ`, of
    /// the strain and (for a uniform modulus) of the stress are exact, and
    /// the wrapped third harmonic of `σ·∇ξ` (a single mode `m`: `3m → 3m −
    /// n`) is discarded with the band. Not dealiased: the removed band of
    /// `σ` (where the wrapped part of `½∇ξ⊗∇ξ` lands) still enters the
    /// cubic product `σ·∇ξ` at full resolution; the products with the
    /// material fields `E(x)`, `D(x)`, `ε⁰` are linear in the state and not
    /// treated. A no-op without dealiasing.
    #[inline]
    fn project(&self, i: usize, row: &mut [Complex64]) {
        let Some(cut) = self.dealias else { return };
        let zero = Complex64::new(0.0, 0.0);
        if i > cut {
            row.fill(zero);
        } else {
            row[cut + 1..self.n - cut].fill(zero);
        }
    }

    /// The column pass's work on one block of spectrum rows.
    ///
    /// With `advance` (slabs hold the analysed spectra of the current state):
    ///
    /// - `û ← A⁻¹ [û + dt a (i kd·σ̂ + L_ref û)]` (eq. `plategrowth2bis`),
    ///   evaluated as `û + A⁻¹ (dt a i kd·σ̂ − dt m û)` (the same, since
    ///   `A = (1 + dt m) I + dt a L_ref`, in fewer operations);
    /// - with the bending remainder, `acc = ∂_αβ M̂ + D_ref |k|⁴ ξ̂` with
    ///   `M_xx = −D(ξ_xx + ν ξ_yy)`, `M_yy = −D(ξ_yy + ν ξ_xx)`,
    ///   `M_xy = −D(1−ν) ξ_xy` (Kirchhoff plate with variable rigidity); with
    ///   a growth moment, `acc += Δ(D C_M)^`;
    /// - `ξ̂ ← [ξ̂ + dt c (h i kd·q̂ + acc + h S |k|² ξ̂)] / (1 + dt (c D_ref k⁴ + c h S |k|² + m))`
    ///   (eq. `plategrowth1bis` with the stress stabiliser `S ≥ 0`, see the
    ///   module docs).
    ///
    /// Then the slabs receive the spectra of `ξ`, `i kd ξ̂`, the symmetric
    /// gradient `i sym(kd ⊗ û)` and, when kept, `−k_α k_β ξ̂` or `−|k|² ξ̂`.
    #[allow(clippy::too_many_arguments)]
    fn modes(
        &self,
        blk: &mut ColumnBlock<'_>,
        spectra: [&mut [Complex64]; 3],
        advance: bool,
        stab: f64,
        [bxx, byy, bxy]: [f64; 3],
    ) {
        let n = self.n;
        let h = self.h;
        let (fa, fm) = (self.dt * self.a, self.dt * self.m);
        let f = self.dt * self.c;
        let gsf = f * h * stab;
        let (kdy, ky) = (&self.kdy[..n], &self.ky[..n]);
        let lap_only = !self.bending && self.moment_hat.is_some();
        let [xi_b, ux_b, uy_b] = spectra;
        let [s0, s1, s2, s3, s4, s5, s6, s7, _] = &mut blk.slabs;
        let inv = &mut blk.real[..n];
        for (di, i) in blk.rows.clone().enumerate() {
            let (p, kx) = (self.kdx[i], self.kx[i]);
            let r = di * blk.stride..di * blk.stride + n;
            let sr = di * n..(di + 1) * n;
            let g = i * n..(i + 1) * n;
            // Row `di` of every block array and row `i` of every table as a
            // slice of length n, so the inner loops run without bounds checks.
            let (xi, ux, uy) = (&mut xi_b[sr.clone()][..n], &mut ux_b[sr.clone()][..n], &mut uy_b[sr][..n]);
            let (a11, a12, a22) = (&self.a11[g.clone()][..n], &self.a12[g.clone()][..n], &self.a22[g.clone()][..n]);
            let mom = self.moment_hat.as_ref().map(|m| &m[g][..n]);
            let (t0, t1, t2) = (&mut s0[r.clone()][..n], &mut s1[r.clone()][..n], &mut s2[r.clone()][..n]);
            let (t3, t4) = (&mut s3[r.clone()][..n], &mut s4[r.clone()][..n]);
            let (t5, t6, t7) = (&mut s5[r.clone()], &mut s6[r.clone()], &mut s7[r]);
            if advance && self.exponential {
                // ETD1 about σ̄ (see `Stepper::Exponential`): with
                // `z = dt L`, `L = −c (D_ref k⁴ + h (S k² + σ̄:kd kd)) − m`,
                // ξ' = e^z ξ + dt φ₁(z) c [rhs + h (S k² + σ̄:kd kd) ξ],
                // φ₁(z) = (e^z − 1)/z.
                let (dt, cd, m) = (self.dt, self.c * self.d_ref, self.m);
                for j in 0..n {
                    let (sxx, syy, sxy, qx, qy) = (t0[j], t1[j], t2[j], t3[j], t4[j]);
                    let q = kdy[j];
                    let wx = times_i(sxx * p + sxy * q) * fa - ux[j] * fm;
                    let wy = times_i(sxy * p + syy * q) * fa - uy[j] * fm;
                    ux[j] += wx * a11[j] + wy * a12[j];
                    uy[j] += wx * a12[j] + wy * a22[j];
                    let mut rhs = times_i(qx * p + qy * q) * h;
                    let k2 = kx * kx + ky[j] * ky[j];
                    if self.bending {
                        let (mxx, myy, mxy) = (t5[j], t6[j], t7[j]);
                        let b = mxx * (-kx * kx) + mxy * (-2.0 * p * q) + myy * (-ky[j] * ky[j]);
                        rhs += b + xi[j] * (self.d_ref * k2 * k2);
                    }
                    if let Some(m) = mom {
                        rhs += m[j];
                    }
                    let drive = h * (stab * k2 + bxx * p * p + 2.0 * bxy * p * q + byy * q * q);
                    let z = -(dt * (cd * k2 * k2 + m)) - f * drive;
                    let e = z.exp_m1();
                    let phi = if z.abs() > 1e-5 { e / z } else { 1.0 + z * (0.5 + z / 6.0) };
                    xi[j] += xi[j] * e + (rhs + xi[j] * drive) * (f * phi);
                }
                if self.dealias.is_some() {
                    self.project(i, xi);
                    self.project(i, ux);
                    self.project(i, uy);
                }
            } else if advance {
                // The implicit out-of-plane factor with the stabiliser,
                // `1 + dt (c D_ref |k|⁴ + m) + dt c h S |k|²`, inverted in a
                // loop of its own so that the divisions vectorise.
                let (dt, cd, m) = (self.dt, self.c * self.d_ref, self.m);
                for j in 0..n {
                    let k2 = kx * kx + ky[j] * ky[j];
                    inv[j] = 1.0 / ((1.0 + dt * (cd * k2 * k2 + m)) + gsf * k2);
                }
                for j in 0..n {
                    // Analysed spectra (slot = `analysed` index).
                    let (sxx, syy, sxy, qx, qy) = (t0[j], t1[j], t2[j], t3[j], t4[j]);
                    let q = kdy[j];
                    // A (u' − u) = dt a ∇·σ − dt m u, with ∇·σ = i kd·σ̂.
                    let wx = times_i(sxx * p + sxy * q) * fa - ux[j] * fm;
                    let wy = times_i(sxy * p + syy * q) * fa - uy[j] * fm;
                    ux[j] += wx * a11[j] + wy * a12[j];
                    uy[j] += wx * a12[j] + wy * a22[j];
                    let mut rhs = times_i(qx * p + qy * q) * h;
                    let k2 = kx * kx + ky[j] * ky[j];
                    if self.bending {
                        let (mxx, myy, mxy) = (t5[j], t6[j], t7[j]);
                        let b = mxx * (-kx * kx) + mxy * (-2.0 * p * q) + myy * (-ky[j] * ky[j]);
                        rhs += b + xi[j] * (self.d_ref * k2 * k2);
                    }
                    if let Some(m) = mom {
                        rhs += m[j];
                    }
                    xi[j] = (xi[j] * (1.0 + gsf * k2) + rhs * f) * inv[j];
                }
                if self.dealias.is_some() {
                    self.project(i, xi);
                    self.project(i, ux);
                    self.project(i, uy);
                }
            }
            // Synthesised spectra (slot = `synth` index) of the new state.
            for j in 0..n {
                let x = xi[j];
                let xi_i = times_i(x);
                let (uxi, uyi) = (times_i(ux[j]), times_i(uy[j]));
                let q = kdy[j];
                t0[j] = x;
                t1[j] = xi_i * q;
                t2[j] = uxi * p;
                t3[j] = uyi * q;
                t4[j] = (uxi * q + uyi * p) * 0.5;
                if self.bending {
                    t5[j] = x * (-kx * kx);
                    t6[j] = x * (-ky[j] * ky[j]);
                    t7[j] = x * (-p * q);
                } else if lap_only {
                    t5[j] = x * -(kx * kx + ky[j] * ky[j]);
                }
            }
        }
    }
}

/// `i z`, exactly (a complex product with `i` would also form `0 · z`).
#[inline]
fn times_i(z: Complex64) -> Complex64 {
    Complex64::new(-z.im, z.re)
}

/// Constants of the row pass.
struct RowConsts<'a> {
    n: usize,
    kdx: &'a [f64],
    nu: f64,
    ebf: f64,
    dfac: f64,
    bending: bool,
    /// Exponential stepper: the mean stress `σ̄` of the last row pass, taken
    /// off `σ` for the stabiliser's principal stress; the row's stress sums
    /// are gathered.
    shift: Option<[f64; 3]>,
    lap_only: bool,
    with_xi: bool,
    /// Write the strain, stress and `Δξ` rows to the derived fields (else
    /// they live in scratch rows only).
    store: bool,
}

impl RowConsts<'_> {
    /// One grid row: synthesis of `ξ`, `∇ξ`, `sym ∇u` (and `∂∂ξ` or `Δξ`);
    /// the strain (eq. `strain`), the stress (eq. `stress`) with the local
    /// modulus and the flux `q_β = σ_αβ ∂_α ξ`; the bending moments; the
    /// forward row transforms of the analysed fields.
    fn row(
        &self,
        v: &mut RowFields<'_>,
        g: &mut GridRow<'_>,
        scratch: &mut [&mut [f64]; REAL_ROWS],
        material: &Material,
    ) -> RowStats {
        let (n, nu) = (self.n, self.nu);
        let r = g.local * n..(g.local + 1) * n;
        let gr = g.y * n..(g.y + 1) * n;
        let mut stats = RowStats::default();
        if self.with_xi {
            g.synthesise(synth::XI, None, &mut v.xi[r.clone()]);
        }
        let [gx, gy, qx, qy, s1, ax, ay, axy, bx, by, bxy] = scratch;
        let (gx, gy, qx, qy, s1) = (&mut gx[..n], &mut gy[..n], &mut qx[..n], &mut qy[..n], &mut s1[..n]);
        // Strain and stress rows: the derived fields' or scratch.
        let at = if self.store { Some(r.clone()) } else { None };
        let (exx, eyy, exy) = (row_of(v.exx, ax, &at, n), row_of(v.eyy, ay, &at, n), row_of(v.exy, axy, &at, n));
        let (sxx, syy, sxy) = (row_of(v.sxx, bx, &at, n), row_of(v.syy, by, &at, n), row_of(v.sxy, bxy, &at, n));
        g.synthesise(synth::XI, Some(self.kdx), gx);
        g.synthesise(synth::GY, None, gy);
        g.synthesise(synth::UXX, None, exx);
        g.synthesise(synth::UYY, None, eyy);
        g.synthesise(synth::UXY, None, exy);
        let res = &material.residual;
        let (rxx, ryy, rxy) =
            (&res.xx.data[gr.clone()][..n], &res.yy.data[gr.clone()][..n], &res.xy.data[gr.clone()][..n]);
        let young = &material.young.data[gr][..n];
        let strain = [exx, eyy, exy];
        let stress = [&mut *sxx, &mut *syy, &mut *sxy];
        let (grad, residual) = ([&gx[..], &gy[..]], [rxx, ryy, rxy]);
        let q = [&mut *qx, &mut *qy];
        if self.store {
            stress_rows::<true>(nu, self.ebf, grad, strain, residual, young, stress, q, s1);
        } else {
            stress_rows::<false>(nu, self.ebf, grad, strain, residual, young, stress, q, s1);
        }
        // σ₁ is non-finite where ∇ξ or σ is, and a NaN anywhere in ξ̂
        // reaches every entry of ∇ξ: its sum is the finite check.
        if let Some([bxx, byy, bxy]) = self.shift {
            let (sxx, syy, sxy) = (&sxx[..n], &syy[..n], &sxy[..n]);
            let mut check = 0.0;
            for k in 0..n {
                // σ₁ of σ − σ̄; `check` keeps that of σ (non-finite where it is).
                check += s1[k];
                let (a, b, c) = (sxx[k] - bxx, syy[k] - byy, sxy[k] - bxy);
                s1[k] = 0.5 * (a + b).abs() + (0.25 * (a - b) * (a - b) + c * c).sqrt();
            }
            stats.s1_max = max_and_sum(s1).0;
            stats.check = check;
            stats.sum = [sxx.iter().sum(), syy.iter().sum(), sxy.iter().sum()];
        } else {
            (stats.s1_max, stats.check) = max_and_sum(s1);
        }
        if self.store {
            g.analyse(analysed::SXX, sxx);
            g.analyse(analysed::SYY, syy);
            g.analyse(analysed::SXY, sxy);
        } else {
            // Scratch rows: the transforms may consume them.
            g.analyse_in_place(analysed::SXX, sxx);
            g.analyse_in_place(analysed::SYY, syy);
            g.analyse_in_place(analysed::SXY, sxy);
        }
        g.analyse_in_place(analysed::QX, qx);
        g.analyse_in_place(analysed::QY, qy);
        if self.lap_only {
            g.synthesise(synth::XXX, None, &mut v.lap[r]);
        } else if self.bending {
            // ∇ξ and q are used up: their rows hold ∂∂ξ, then M.
            let (xx, yy, xy) = (gx, gy, qx);
            g.synthesise(synth::XXX, None, xx);
            g.synthesise(synth::XYY, None, yy);
            g.synthesise(synth::XXY, None, xy);
            let lap = row_of(v.lap, ax, &at, n);
            let gauss = row_of(v.gauss, ay, &at, n);
            let young = &material.young.data[g.y * n..(g.y + 1) * n][..n];
            for k in 0..n {
                let d = self.dfac * young[k];
                let (a, b, c) = (xx[k], yy[k], xy[k]);
                lap[k] = a + b;
                gauss[k] = a * b - c * c;
                xx[k] = -d * (a + nu * b);
                yy[k] = -d * (b + nu * a);
                xy[k] = -d * (1.0 - nu) * c;
            }
            g.analyse_in_place(analysed::MXX, xx);
            g.analyse_in_place(analysed::MYY, yy);
            g.analyse_in_place(analysed::MXY, xy);
        }
        stats
    }
}

/// Row `at` of the derived field `f`, or the scratch row `tmp` when the
/// step does not store (`at` is `None`); `n` long, so that loops over it
/// drop bounds checks.
fn row_of<'a>(f: &'a mut [f64], tmp: &'a mut [f64], at: &Option<std::ops::Range<usize>>, n: usize) -> &'a mut [f64] {
    match at {
        Some(r) => &mut f[r.clone()][..n],
        None => &mut tmp[..n],
    }
}

/// The strain (eq. `strain`: `ε = sym ∇u + ½ ∇ξ⊗∇ξ + ε⁰`, with `strain`
/// holding `sym ∇u` on entry and, with `STORE`, `ε` on exit), the stress
/// (eq. `stress`: `σ = Ē(x)[(1−ν) ε + ν tr ε I]`, `Ē = ebf · E(x)`), the
/// flux `q_β = σ_αβ ∂_α ξ` and the largest principal stress magnitude
/// `σ₁ = ½|tr σ| + √(¼(σ_xx − σ_yy)² + σ_xy²)` along one grid row (or,
/// in the unfused test reference, the whole grid).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub(super) fn stress_rows<const STORE: bool>(
    nu: f64,
    ebf: f64,
    [gx, gy]: [&[f64]; 2],
    [exx, eyy, exy]: [&mut [f64]; 3],
    [rxx, ryy, rxy]: [&[f64]; 3],
    young: &[f64],
    [sxx, syy, sxy]: [&mut [f64]; 3],
    [qx, qy]: [&mut [f64]; 2],
    s1: &mut [f64],
) {
    let n = s1.len();
    let (gx, gy, young) = (&gx[..n], &gy[..n], &young[..n]);
    let (exx, eyy, exy) = (&mut exx[..n], &mut eyy[..n], &mut exy[..n]);
    let (rxx, ryy, rxy) = (&rxx[..n], &ryy[..n], &rxy[..n]);
    let (sxx, syy, sxy) = (&mut sxx[..n], &mut syy[..n], &mut sxy[..n]);
    let (qx, qy) = (&mut qx[..n], &mut qy[..n]);
    // No reduction inside the loop, so that it vectorises.
    for k in 0..n {
        let (gx, gy) = (gx[k], gy[k]);
        let e_xx = exx[k] + 0.5 * gx * gx + rxx[k];
        let e_yy = eyy[k] + 0.5 * gy * gy + ryy[k];
        let e_xy = exy[k] + 0.5 * gx * gy + rxy[k];
        if STORE {
            exx[k] = e_xx;
            eyy[k] = e_yy;
            exy[k] = e_xy;
        }
        let eb = ebf * young[k];
        let s_xx = eb * (e_xx + nu * e_yy);
        let s_yy = eb * (e_yy + nu * e_xx);
        let s_xy = eb * (1.0 - nu) * e_xy;
        sxx[k] = s_xx;
        syy[k] = s_yy;
        sxy[k] = s_xy;
        qx[k] = s_xx * gx + s_xy * gy;
        qy[k] = s_xy * gx + s_yy * gy;
        s1[k] = 0.5 * (s_xx + s_yy).abs() + (0.25 * (s_xx - s_yy) * (s_xx - s_yy) + s_xy * s_xy).sqrt();
    }
}

/// Largest value (NaN entries skipped, as by `f64::max`; 0 for an empty
/// row) and sum of a non-negative row, in one pass with eight independent
/// partial results each (a single running one is a long dependency chain).
pub(super) fn max_and_sum(row: &[f64]) -> (f64, f64) {
    let (mut m, mut s) = ([0.0f64; 8], [0.0f64; 8]);
    for c in row.chunks(8) {
        for ((m, s), &v) in m.iter_mut().zip(s.iter_mut()).zip(c) {
            *m = if v > *m { v } else { *m };
            *s += v;
        }
    }
    (m.iter().fold(0.0f64, |a, &v| a.max(v)), s.iter().sum())
}
