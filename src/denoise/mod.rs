//! Total-variation (ROF) denoising of 2D scalar fields by split Bregman
//! (paper §3.3 "Residual strains"; Goldstein & Osher 2009) or by the
//! accelerated primal–dual method of Chambolle & Pock (2011).
//!
//! # What is modelled
//! Given an observed field `g = f_obs` on an `nx × ny` grid, find the
//! minimiser of the discrete Rudin–Osher–Fatemi functional
//!
//! ```text
//! E(f) = TV(f) + μ/2 Σ_p (f_p − g_p)²
//! ```
//!
//! with the sum over pixels `p`, `TV` built from forward differences
//! `(∇_x f)_{i,j} = f_{i+1,j} − f_{i,j}` and `(∇_y f)_{i,j} = f_{i,j+1} − f_{i,j}`:
//! - [`TvMethod::Isotropic`]: `TV(f) = Σ_p |∇f|_p = Σ_p √((∇_x f)² + (∇_y f)²)`;
//! - [`TvMethod::Anisotropic`]: `TV(f) = Σ_p |∇_x f| + |∇_y f|`;
//! - [`TvMethod::Paper1d`]: the paper's own algorithm, which relabels the
//!   field into one vector `v` (row-major, x fastest, as [`Field2`] stores
//!   it) and uses `TV(v) = Σ_k |v_{k+1} − v_k|` (see [`rof1d`]).
//!
//! The functional is strictly convex, so its minimiser `f*` is unique;
//! the split-Bregman iterations converge to it (tested against exact
//! minimisers and certified by a duality gap, below), and so do the
//! Chambolle–Pock iterations ([`TvSolver::ChambollePock`], isotropic and
//! anisotropic TV only), which minimise the same functional with the same
//! boundaries (tested against split Bregman to 1e-6 RMS). The default
//! solver, [`TvSolver::Auto`], is split Bregman with the `tol` rule and
//! Chambolle–Pock with a `target_error` (the faster one for each, measured
//! on the 512² benchmark; see [`TvSolver`]).
//!
//! # Units
//! Everything is in **pixel units**: differences are undivided and the sums
//! run over pixels, as in Goldstein & Osher and scikit-image; the field's
//! spacing `dx` is ignored. `μ` therefore has units of 1/(field unit). For
//! the continuum functional `∫|∇f| + μ_c/2 ∫(f − g)²` on a grid of spacing
//! `dx`, use `μ = μ_c · dx`. As a guide, ROF lowers the contrast of a
//! plateau of area `A` and perimeter `P` by about `P/(μA)` (exactly
//! `2/(μR)` for a disc of radius `R` in the continuum) and flattens
//! plateaus whose contrast is below that.
//!
//! # Boundary conditions
//! Homogeneous Neumann (reflective, half-sample symmetric): the forward
//! difference out of the last column (row) is zero, so `∇ᵀ∇` is the
//! Neumann Laplacian and a boundary pixel has 3 (2 at a corner) neighbours
//! in the Gauss–Seidel update. The fixed point is the exact minimiser of `E`
//! above with no boundary terms. ([`skimage`] reproduces scikit-image,
//! whose boundary treatment differs; see there.)
//!
//! # Stopping rule and accuracy
//! After each outer iteration `k`, `change = ‖f^k − f^{k−1}‖₂ / √N`
//! (the RMS over the `N = nx·ny` pixels, in field units) is compared with
//! `tol`; iteration stops when `change < tol` or after `max_iter`
//! iterations. The RMS makes `tol` independent of the grid size (the plain
//! 2-norm grows like √N) and is the rule scikit-image's `eps` uses.
//!
//! With [`TvParams::target_error`] set, iteration also stops as soon as the
//! certified bound below is `≤ target_error` (whichever rule is met first;
//! `tol = 0` stops on the bound alone). The bound costs about two passes
//! over the grid, so it is evaluated on a schedule ([`GapSchedule`]): after
//! iteration 10 and then every `max(10, k/10)` iterations, which costs a few
//! percent and runs at most ~10% (+10) iterations beyond the first one that
//! met the target. Not available for [`TvMethod::Paper1d`].
//!
//! The change per iteration is *not* the distance to `f*`: split Bregman's
//! tail converges slowly (sublinearly for isotropic TV), and on a 64² test
//! image the RMS distance is 10²–10³ times the last change. Every solve
//! therefore also reports [`TvReport::error_bound`], a rigorous bound on
//! `‖f − f*‖₂/√N` from the duality gap with the dual variable `p = λb`
//! that split Bregman carries (see [`energy`]); it costs one extra pass.
//!
//! # Relation to scikit-image
//! `denoise_tv_bregman(image, weight, …)` runs split Bregman with `μ = weight`
//! and `λ = 2·weight`, but with a smoothed isotropic d-update, Dirichlet-like
//! boundaries and a different update order; [`skimage`] reproduces it (to
//! rounding) and documents each difference. [`SkimageParams::tv_params`]
//! gives our parameters with the same μ, λ and stopping rule.
//!
//! # What is not modelled
//! No spatially varying μ, no deblurring operator, no vector-valued (colour)
//! TV, no physical spacing in the functional (see Units).
//!
//! # Files
//! - [`shrink`]: the shrinkage operator.
//! - [`split_bregman`]: 2D split Bregman (isotropic/anisotropic), the default solver.
//! - [`chambolle_pock`]: 2D accelerated primal–dual (isotropic/anisotropic).
//! - [`rof1d`]: the paper's 1D relabelled algorithm.
//! - [`skimage`]: a reproduction of `skimage.restoration.denoise_tv_bregman`.
//! - [`energy`]: the ROF energy and its dual (certified error bounds).
//! - [`recurrence`]: the sequential part of a Gauss–Seidel row, unrolled.

pub mod chambolle_pock;
pub mod energy;
pub mod recurrence;
pub mod rof1d;
pub mod shrink;
pub mod skimage;
pub mod split_bregman;

pub use energy::{gap_error_bound, rof_dual_energy, rof_energy, total_variation};
pub use skimage::{SkimageParams, SkimageWorkspace, denoise_tv_bregman, denoise_tv_bregman_into};

use crate::check::{Invalid, count_in, non_negative, positive};
use crate::field::Field2;

/// Which total variation the ROF functional uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub enum TvMethod {
    /// Isotropic TV `Σ √((∇_x f)² + (∇_y f)²)`, by 2D split Bregman
    /// (Goldstein & Osher 2009, §4.2) or Chambolle–Pock (see `solver`).
    #[serde(rename = "isotropic")]
    Isotropic,
    /// Anisotropic TV `Σ |∇_x f| + |∇_y f|`, by 2D split Bregman
    /// (Goldstein & Osher 2009, §4.1) or Chambolle–Pock (see `solver`).
    #[serde(rename = "anisotropic")]
    Anisotropic,
    /// The paper's algorithm (§3.3): the field relabelled into one
    /// row-major vector and denoised with 1D TV (see [`rof1d`]).
    #[serde(rename = "paper_1d")]
    Paper1d,
}

/// The algorithm that minimises the ROF functional (both reach the same
/// minimiser; they differ in speed and in what `tol` means).
///
/// Measured on the 512² benchmark (docs/performance.md): to a *certified*
/// RMS distance (`target_error`) Chambolle–Pock is 1.1–12× faster, because
/// split Bregman's certificate is loose; at the same wall time split
/// Bregman's result is about 2× *closer* to the minimiser (tol rule). Hence
/// the default `auto`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub enum TvSolver {
    /// Chambolle–Pock when `target_error` is set and the TV is 2D
    /// (isotropic or anisotropic), split Bregman otherwise: the faster one
    /// for each stopping rule (measured, see docs/performance.md).
    #[default]
    #[serde(rename = "auto")]
    Auto,
    /// Split Bregman (Goldstein & Osher 2009) with one Gauss–Seidel sweep
    /// per iteration; uses `lambda` and `inner_sweeps`.
    #[serde(rename = "split_bregman")]
    SplitBregman,
    /// Chambolle & Pock (2011) primal–dual with the strong-convexity
    /// acceleration (their Algorithm 2, γ = μ); isotropic and anisotropic
    /// TV only; ignores `lambda` and `inner_sweeps`.
    #[serde(rename = "chambolle_pock")]
    ChambollePock,
}

/// Parameters of TV denoising (TOML table `[denoise]` or similar).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TvParams {
    /// TV flavour and algorithm: `"isotropic"` (default), `"anisotropic"`
    /// or `"paper_1d"`.
    pub method: TvMethod,
    /// Fidelity weight μ of `TV(f) + μ/2 ‖f − f_obs‖²`, in 1/(field unit),
    /// pixel units (see module docs). Larger μ keeps the result closer to
    /// the input. Default 5 (scikit-image's default `weight`).
    pub mu: f64,
    /// Split penalty λ of `λ/2 ‖d − ∇f − b‖²`, same units as μ. It does not
    /// change the minimiser, only the convergence speed; Goldstein & Osher
    /// (and scikit-image) use λ = 2μ. Default 10.
    pub lambda: f64,
    /// Stopping tolerance on the RMS change `‖f^k − f^{k−1}‖₂/√N` between
    /// outer iterations, in field units. `0` runs `max_iter` iterations.
    /// Default 1e-4.
    pub tol: f64,
    /// Cap on outer iterations. Default 1000.
    pub max_iter: usize,
    /// Gauss–Seidel sweeps of the f-subproblem per outer iteration.
    /// Default 1 (Goldstein & Osher's choice).
    pub inner_sweeps: usize,
    /// Minimisation algorithm: `"auto"` (default: `"chambolle_pock"` when
    /// `target_error` is set, `"split_bregman"` otherwise), `"split_bregman"`
    /// or `"chambolle_pock"` (isotropic/anisotropic only). Both converge to
    /// the same minimiser; the same `tol` gives different accuracies.
    pub solver: TvSolver,
    /// Optional second stopping rule: stop once the certified RMS distance
    /// to the exact ROF minimiser (duality-gap bound) is `≤ target_error`,
    /// in field units, checked every ~10% of the iterations. Whichever of
    /// `tol` and this is met first stops the solve (set `tol = 0` to stop
    /// on this alone). Unset by default; not available for `"paper_1d"`.
    pub target_error: Option<f64>,
}

impl Default for TvParams {
    fn default() -> Self {
        Self {
            method: TvMethod::Isotropic,
            mu: 5.0,
            lambda: 10.0,
            tol: 1e-4,
            max_iter: 1000,
            inner_sweeps: 1,
            solver: TvSolver::Auto,
            target_error: None,
        }
    }
}

impl TvParams {
    /// Range-checks every value.
    pub fn validate(&self) -> Result<(), Invalid> {
        positive("mu", self.mu)?;
        positive("lambda", self.lambda)?;
        non_negative("tol", self.tol)?;
        count_in("max_iter", self.max_iter, 1, 100_000_000)?;
        count_in("inner_sweeps", self.inner_sweeps, 1, 1000)?;
        if let Some(e) = self.target_error {
            positive("target_error", e)?;
            if self.method == TvMethod::Paper1d {
                return Err(Invalid::new(
                    "target_error",
                    e,
                    "no target_error with method = \"paper_1d\" (its certificate is only computed at the end)",
                ));
            }
        }
        if self.solver == TvSolver::ChambollePock && self.method == TvMethod::Paper1d {
            return Err(Invalid::new(
                "solver",
                "\"chambolle_pock\" with method = \"paper_1d\"",
                "\"split_bregman\" for \"paper_1d\" (Chambolle–Pock is implemented for isotropic and anisotropic TV)",
            ));
        }
        Ok(())
    }

    /// The solver [`TvSolver::Auto`] stands for: Chambolle–Pock for a 2D TV
    /// with `target_error`, split Bregman otherwise (`paper_1d` is always
    /// its own 1D split Bregman).
    pub fn resolved_solver(&self) -> TvSolver {
        match self.solver {
            TvSolver::Auto if self.target_error.is_some() && self.method != TvMethod::Paper1d => {
                TvSolver::ChambollePock
            }
            TvSolver::Auto => TvSolver::SplitBregman,
            s => s,
        }
    }

    /// Shrinkage threshold `γ = 1/λ` of the d-update (paper §3.3).
    pub fn shrink_threshold(&self) -> f64 {
        1.0 / self.lambda
    }
}

/// What a solve did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TvReport {
    /// Outer iterations performed.
    pub iterations: usize,
    /// RMS change `‖f^k − f^{k−1}‖₂/√N` of the last iteration (field
    /// units); `+∞` when no iteration ran.
    pub final_change: f64,
    /// True when the stopping tolerance was met before the iteration cap.
    pub converged: bool,
    /// Certified bound on the RMS distance `‖f − f*‖₂/√N` of the result to
    /// the exact ROF minimiser `f*`, from the duality gap (see
    /// [`energy::gap_error_bound`]); `None` where the method does not
    /// minimise our ROF functional (the scikit-image mode).
    pub error_bound: Option<f64>,
}

/// The state after one outer iteration, handed to an observer.
#[derive(Clone, Copy, Debug)]
pub struct Iterate<'a> {
    /// 1-based index of the iteration just completed.
    pub iteration: usize,
    /// Its RMS change (field units).
    pub change: f64,
    /// The current iterate `f^k`, row-major like [`Field2::data`].
    pub f: &'a [f64],
}

/// Errors of the denoising filters.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DenoiseError {
    /// A parameter is out of range.
    #[error("invalid denoise parameter {0}")]
    Invalid(#[from] Invalid),
    /// The field's data length does not match its shape.
    #[error("field has {len} values but its shape {nx}×{ny} needs {expected}")]
    BadShape { nx: usize, ny: usize, len: usize, expected: usize },
    /// The field is too small for the method.
    #[error("field shape {nx}×{ny} is too small: {what}")]
    TooSmall { nx: usize, ny: usize, what: &'static str },
    /// The input contains NaN or ±∞.
    #[error("input field is not finite at cell ({i}, {j}): {value}")]
    NonFiniteInput { i: usize, j: usize, value: f64 },
    /// The iteration produced NaN or ±∞ (e.g. overflow from huge inputs).
    #[error("TV iteration {iteration} produced a non-finite value at cell ({i}, {j})")]
    NonFinite { iteration: usize, i: usize, j: usize },
}

/// Reusable scratch for [`denoise_into`] and [`denoise_observed`]: repeated
/// calls on fields of the same size allocate nothing.
#[derive(Clone, Debug, Default)]
pub struct TvWorkspace {
    sb: split_bregman::SplitBregman,
    cp: chambolle_pock::ChambollePock,
    chain: rof1d::Rof1d,
}

#[cfg(test)]
impl TvWorkspace {
    fn buffer_addresses(&self) -> Vec<usize> {
        let mut v = self.sb.buffer_addresses();
        v.extend(self.cp.buffer_addresses());
        v.extend(self.chain.buffer_addresses());
        v
    }
}

/// When the optional certified-bound stopping rule
/// ([`TvParams::target_error`]) evaluates the duality gap: after iteration
/// 10, then every `max(10, k/10)` iterations (module docs).
#[derive(Clone, Copy, Debug)]
pub struct GapSchedule {
    next: usize,
}

impl Default for GapSchedule {
    fn default() -> Self {
        Self { next: Self::MIN_INTERVAL }
    }
}

impl GapSchedule {
    /// Fewest iterations between two evaluations.
    pub const MIN_INTERVAL: usize = 10;

    /// True if the bound is to be evaluated after iteration `k` (called
    /// with increasing `k`).
    pub fn due(&mut self, k: usize) -> bool {
        if k < self.next {
            return false;
        }
        self.next = k + Self::MIN_INTERVAL.max(k / 10);
        true
    }
}

/// The stopping rules of the 2D solvers, applied after each iteration: the
/// RMS change below `tol`, or (with [`TvParams::target_error`]) the
/// certified bound at most the target, evaluated on a [`GapSchedule`]. The
/// last bound is kept, so a solve that stops on it reports it without a
/// second evaluation.
pub(crate) struct Stopping {
    tol: f64,
    target: Option<f64>,
    schedule: GapSchedule,
    bound_at: Option<(usize, f64)>,
    report: TvReport,
}

impl Stopping {
    /// The rules of `p`, before the first iteration.
    pub(crate) fn new(p: &TvParams) -> Self {
        Self {
            tol: p.tol,
            target: p.target_error,
            schedule: GapSchedule::default(),
            bound_at: None,
            report: TvReport { iterations: 0, final_change: f64::INFINITY, converged: false, error_bound: None },
        }
    }

    /// Records iteration `k` and its RMS change; `Err` with the report (no
    /// bound) when the change is not finite: the solve has diverged.
    pub(crate) fn record(&mut self, k: usize, change: f64) -> Result<(), TvReport> {
        self.report = TvReport { iterations: k, final_change: change, converged: change < self.tol, error_bound: None };
        if change.is_finite() { Ok(()) } else { Err(self.report) }
    }

    /// True when the solve stops after iteration `k`: the change met `tol`,
    /// or the target is set, due, and `bound()` meets it.
    pub(crate) fn done(&mut self, k: usize, bound: impl FnOnce() -> f64) -> bool {
        if self.report.converged {
            return true;
        }
        let Some(target) = self.target else { return false };
        if !self.schedule.due(k) {
            return false;
        }
        let b = bound();
        self.bound_at = Some((k, b));
        self.report.converged = b <= target;
        self.report.converged
    }

    /// The report, with the certified bound of the last iterate (the one
    /// just evaluated, else `certify()`).
    pub(crate) fn finish(mut self, certify: impl FnOnce() -> f64) -> TvReport {
        self.report.error_bound = Some(match self.bound_at {
            Some((k, b)) if k == self.report.iterations => b,
            _ => certify(),
        });
        self.report
    }
}

/// Denoises `f_obs` with the ROF model (see module docs).
///
/// Returns the filtered field (same shape and spacing) and a report.
pub fn denoise(f_obs: &Field2, p: &TvParams) -> Result<(Field2, TvReport), DenoiseError> {
    let mut ws = TvWorkspace::default();
    let mut out = Field2::zeros(0, 0, f_obs.dx);
    let report = denoise_into(f_obs, p, &mut ws, &mut out)?;
    Ok((out, report))
}

/// [`denoise`] into `out` (reshaped to `f_obs`'s shape, its buffer reused)
/// with a reusable workspace.
pub fn denoise_into(
    f_obs: &Field2,
    p: &TvParams,
    ws: &mut TvWorkspace,
    out: &mut Field2,
) -> Result<TvReport, DenoiseError> {
    denoise_observed(f_obs, p, ws, out, &mut |_| {})
}

/// [`denoise_into`] calling `observer` after every outer iteration (for
/// energy histories and convergence plots).
pub fn denoise_observed(
    f_obs: &Field2,
    p: &TvParams,
    ws: &mut TvWorkspace,
    out: &mut Field2,
    observer: &mut dyn FnMut(&Iterate<'_>),
) -> Result<TvReport, DenoiseError> {
    p.validate()?;
    check_input(f_obs)?;
    reshape_like(out, f_obs);
    use split_bregman::Tv;
    let f = &mut out.data;
    let report = match (p.resolved_solver(), p.method) {
        (_, TvMethod::Paper1d) => ws.chain.solve(&f_obs.data, rof1d::Sweep::GaussSeidel, p, f, observer),
        (TvSolver::SplitBregman, TvMethod::Isotropic) => ws.sb.solve(f_obs, Tv::Isotropic, p, f, observer),
        (TvSolver::SplitBregman, TvMethod::Anisotropic) => ws.sb.solve(f_obs, Tv::Anisotropic, p, f, observer),
        (TvSolver::ChambollePock, TvMethod::Isotropic) => ws.cp.solve(f_obs, Tv::Isotropic, p, f, observer),
        (TvSolver::ChambollePock, TvMethod::Anisotropic) => ws.cp.solve(f_obs, Tv::Anisotropic, p, f, observer),
        (TvSolver::Auto, _) => unreachable!("resolved_solver never returns Auto"),
    };
    check_output(report, out)
}

/// Shape and finiteness checks shared by all entry points.
pub(crate) fn check_input(f: &Field2) -> Result<(), DenoiseError> {
    let expected = f.nx.saturating_mul(f.ny);
    if f.data.len() != expected {
        return Err(DenoiseError::BadShape { nx: f.nx, ny: f.ny, len: f.data.len(), expected });
    }
    if let Some((i, j)) = f.first_non_finite() {
        return Err(DenoiseError::NonFiniteInput { i, j, value: f.get(i, j) });
    }
    Ok(())
}

/// Makes `out` a field of `like`'s shape and spacing, reusing its buffer.
pub(crate) fn reshape_like(out: &mut Field2, like: &Field2) {
    out.nx = like.nx;
    out.ny = like.ny;
    out.dx = like.dx;
    out.data.clear();
    out.data.extend_from_slice(&like.data);
}

/// Turns a non-finite final change into an error naming the first bad cell.
pub(crate) fn check_output(report: TvReport, out: &Field2) -> Result<TvReport, DenoiseError> {
    if report.iterations > 0 && !report.final_change.is_finite() {
        let (i, j) = out.first_non_finite().unwrap_or((0, 0));
        return Err(DenoiseError::NonFinite { iteration: report.iterations, i, j });
    }
    Ok(report)
}

/// Root mean square of `a − b` over equal-length slices.
pub(crate) fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
}

pub mod test_images;

#[cfg(test)]
mod tests {
    use super::*;

    /// Every valid (method, solver) pair, as parameters with the defaults otherwise.
    fn all_methods(p: TvParams) -> Vec<TvParams> {
        let mut v = Vec::new();
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic, TvMethod::Paper1d] {
            for solver in [TvSolver::Auto, TvSolver::SplitBregman, TvSolver::ChambollePock] {
                if !(method == TvMethod::Paper1d && solver == TvSolver::ChambollePock) {
                    v.push(TvParams { method, solver, ..p });
                }
            }
        }
        v
    }

    #[test]
    fn params_default_is_valid_and_roundtrips_toml() {
        let p = TvParams::default();
        assert_eq!(p.validate(), Ok(()));
        let text = toml::to_string(&p).unwrap();
        let back: TvParams = toml::from_str(&text).unwrap();
        assert_eq!(back, p);
        let partial: TvParams = toml::from_str("method = \"paper_1d\"\nmu = 2.5").unwrap();
        assert_eq!(partial.method, TvMethod::Paper1d);
        assert_eq!(partial.mu, 2.5);
        assert_eq!(partial.lambda, p.lambda);
        assert_eq!((partial.solver, partial.target_error), (TvSolver::Auto, None));
        assert_eq!(toml::from_str::<TvParams>("solver = \"auto\"").unwrap().solver, TvSolver::Auto);
        let cp: TvParams = toml::from_str("solver = \"chambolle_pock\"\ntarget_error = 1e-3").unwrap();
        assert_eq!((cp.solver, cp.target_error), (TvSolver::ChambollePock, Some(1e-3)));
        assert_eq!(toml::from_str::<TvParams>(&toml::to_string(&cp).unwrap()).unwrap(), cp);
        assert!(toml::from_str::<TvParams>("solver = \"pdhg\"").is_err());
    }

    /// `auto` is split Bregman with the tol rule (the unchanged default)
    /// and Chambolle–Pock with a target, for 2D TV.
    #[test]
    fn auto_solver_resolution() {
        use TvSolver::*;
        let p = TvParams::default();
        assert_eq!(p.resolved_solver(), SplitBregman);
        let t = TvParams { target_error: Some(1e-3), ..p };
        assert_eq!(t.resolved_solver(), ChambollePock);
        assert_eq!(TvParams { method: TvMethod::Anisotropic, ..t }.resolved_solver(), ChambollePock);
        assert_eq!(TvParams { method: TvMethod::Paper1d, ..p }.resolved_solver(), SplitBregman);
        assert_eq!(TvParams { solver: SplitBregman, ..t }.resolved_solver(), SplitBregman);
        assert_eq!(TvParams { solver: ChambollePock, ..p }.resolved_solver(), ChambollePock);
        // The same results as the explicit solver.
        let img = test_images::Synthetic::square(20, 10, 0.2, 1);
        for (auto, explicit) in [(p, SplitBregman), (t, ChambollePock)] {
            let a = denoise(&img.noisy, &auto).unwrap();
            assert_eq!(a, denoise(&img.noisy, &TvParams { solver: explicit, ..auto }).unwrap());
        }
    }

    #[test]
    fn solver_and_target_error_are_validated() {
        let cases: [(TvParams, &str, &str); 5] = [
            (TvParams { target_error: Some(0.0), ..Default::default() }, "target_error", "> 0"),
            (TvParams { target_error: Some(f64::NAN), ..Default::default() }, "target_error", "> 0"),
            (TvParams { target_error: Some(-1e-3), ..Default::default() }, "target_error", "> 0"),
            (
                TvParams { target_error: Some(1e-3), method: TvMethod::Paper1d, ..Default::default() },
                "target_error",
                "paper_1d",
            ),
            (
                TvParams { solver: TvSolver::ChambollePock, method: TvMethod::Paper1d, ..Default::default() },
                "solver",
                "split_bregman",
            ),
        ];
        for (p, key, expected) in cases {
            let e = p.validate().unwrap_err();
            assert_eq!(e.key, key);
            assert!(e.expected.contains(expected), "{e}");
            assert!(matches!(denoise(&Field2::zeros(4, 4, 1.0), &p), Err(DenoiseError::Invalid(e)) if e.key == key));
        }
        for solver in [TvSolver::SplitBregman, TvSolver::ChambollePock] {
            for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
                assert_eq!(
                    TvParams { solver, method, target_error: Some(1e-3), ..Default::default() }.validate(),
                    Ok(())
                );
            }
        }
    }

    #[test]
    fn params_reject_unknown_keys_and_bad_values() {
        assert!(toml::from_str::<TvParams>("weight = 3.0").is_err());
        assert!(toml::from_str::<TvParams>("method = \"tv\"").is_err());
        let cases: [(TvParams, &str); 6] = [
            (TvParams { mu: 0.0, ..Default::default() }, "mu"),
            (TvParams { mu: f64::NAN, ..Default::default() }, "mu"),
            (TvParams { lambda: -1.0, ..Default::default() }, "lambda"),
            (TvParams { tol: -1e-3, ..Default::default() }, "tol"),
            (TvParams { max_iter: 0, ..Default::default() }, "max_iter"),
            (TvParams { inner_sweeps: 0, ..Default::default() }, "inner_sweeps"),
        ];
        for (p, key) in cases {
            assert_eq!(p.validate().unwrap_err().key, key);
            let f = Field2::zeros(4, 4, 1.0);
            assert!(matches!(denoise(&f, &p), Err(DenoiseError::Invalid(e)) if e.key == key));
        }
    }

    #[test]
    fn bad_inputs_are_reported_not_panicked() {
        let p = TvParams::default();
        let mut f = Field2::zeros(5, 3, 1.0);
        f.data[7] = f64::NAN;
        assert!(matches!(denoise(&f, &p), Err(DenoiseError::NonFiniteInput { i: 2, j: 1, .. })));
        let bad = Field2 { nx: 5, ny: 3, dx: 1.0, data: vec![0.0; 14] };
        assert!(matches!(denoise(&bad, &p), Err(DenoiseError::BadShape { len: 14, expected: 15, .. })));
        // Overflow of the energy: values near f64::MAX overflow the gradient.
        let huge = Field2::from_fn(4, 4, 1.0, |i, _| if i % 2 == 0 { f64::MAX } else { -f64::MAX });
        for q in all_methods(p) {
            let r = denoise(&huge, &q);
            assert!(matches!(r, Err(DenoiseError::NonFinite { iteration: 1, .. })), "{q:?}: {r:?}");
        }
    }

    #[test]
    fn degenerate_shapes() {
        let p = TvParams::default();
        for (nx, ny) in [(0, 0), (0, 3), (1, 1), (1, 7), (7, 1)] {
            let f = Field2::from_fn(nx, ny, 0.5, |i, j| (i + 2 * j) as f64);
            for q in all_methods(p) {
                let (u, r) = denoise(&f, &q).unwrap();
                assert!(u.same_shape(&f) && u.dx == 0.5);
                assert!(u.data.iter().all(|v| v.is_finite()));
                if nx * ny == 1 {
                    // One pixel: TV = 0, the minimiser is the input.
                    assert_eq!(u.data, f.data);
                    assert!(r.converged);
                }
            }
        }
    }

    /// Repeated solves on the same workspace and output reuse every buffer.
    #[test]
    fn workspace_reuse_does_not_allocate() {
        let img = test_images::Synthetic::square(24, 12, 0.2, 1);
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic, TvMethod::Paper1d] {
            for (inner_sweeps, target_error) in [(1, None), (2, None), (1, Some(1e-6))] {
                if method == TvMethod::Paper1d && target_error.is_some() {
                    continue;
                }
                let p = TvParams { method, inner_sweeps, target_error, max_iter: 60, ..Default::default() };
                let mut ws = TvWorkspace::default();
                let mut out = Field2::zeros(0, 0, 1.0);
                denoise_into(&img.noisy, &p, &mut ws, &mut out).unwrap();
                let before = (out.data.as_ptr(), ws.buffer_addresses());
                for _ in 0..3 {
                    denoise_into(&img.noisy, &p, &mut ws, &mut out).unwrap();
                }
                assert_eq!(before, (out.data.as_ptr(), ws.buffer_addresses()), "{method:?}");
            }
        }
        let mut ws = SkimageWorkspace::default();
        let mut out = Field2::zeros(0, 0, 1.0);
        denoise_tv_bregman_into(&img.noisy, &SkimageParams::default(), &mut ws, &mut out).unwrap();
        let before = (out.data.as_ptr(), ws.buffer_addresses());
        denoise_tv_bregman_into(&img.noisy, &SkimageParams::default(), &mut ws, &mut out).unwrap();
        assert_eq!(before, (out.data.as_ptr(), ws.buffer_addresses()));
    }

    /// A constant field is the exact minimiser (TV = 0, fidelity = 0): every
    /// method must return it unchanged after one iteration.
    #[test]
    fn constant_field_is_a_fixed_point() {
        let f = Field2::from_fn(9, 6, 1.0, |_, _| 0.375);
        for q in all_methods(TvParams::default()) {
            let (u, r) = denoise(&f, &q).unwrap();
            // Exact up to the rounding of λ/(μ+2λ)·2c + μ/(μ+2λ)·c (paper_1d)
            // or of (c + τμc)/(1 + τμ) (Chambolle–Pock).
            assert!(u.data.iter().all(|v| (v - 0.375).abs() < 1e-15), "{q:?}: {:?}", u.data);
            assert_eq!((r.iterations, r.converged), (1, true));
            assert!(r.final_change < 1e-15);
        }
    }
}
