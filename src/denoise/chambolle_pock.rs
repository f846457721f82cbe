//! 2D ROF denoising by the accelerated primal–dual method of Chambolle &
//! Pock (A. Chambolle, T. Pock, "A first-order primal-dual algorithm for
//! convex problems with applications to imaging", J. Math. Imaging Vis. 40
//! (2011) 120–145: Algorithm 1 and its accelerated form Algorithm 2, §5.1;
//! the ROF application in §6.2.1).
//!
//! # What is solved
//! The same discrete ROF functional as [`super::split_bregman`] (module docs
//! of [`crate::denoise`]): forward differences, homogeneous Neumann
//! boundaries (no difference out of the last column or row), pixel units,
//! isotropic or anisotropic TV. Written as the saddle-point problem
//!
//! ```text
//! min_f max_{p ∈ P}  ⟨∇f, p⟩ + μ/2 ‖f − g‖²,
//! P = { p : |p_{i,j}| ≤ 1 }   (Euclidean per pixel: isotropic; max-norm: anisotropic)
//! ```
//!
//! i.e. CP's `K = ∇`, `F* = indicator of P` and `G(f) = μ/2 ‖f − g‖²`,
//! which is μ-strongly convex, so `γ = μ` in Algorithm 2.
//!
//! # The iteration (CP Algorithm 2)
//! Starting from `f⁰ = f̄⁰ = g`, `p⁰ = 0`, `τ₀ σ₀ L² ≤ 1`:
//!
//! ```text
//! p^{n+1} = Π_P( p^n + σ_n ∇f̄^n )                          (prox of σF*: projection)
//! f^{n+1} = ( f^n − τ_n ∇ᵀp^{n+1} + τ_n μ g ) / (1 + τ_n μ)   (prox of τG)
//! θ_n = 1/√(1 + 2γτ_n),  τ_{n+1} = θ_n τ_n,  σ_{n+1} = σ_n/θ_n
//! f̄^{n+1} = f^{n+1} + θ_n ( f^{n+1} − f^n )
//! ```
//!
//! with `Π_P(q) = q / max(1, |q|)` per pixel (isotropic) or
//! `clamp(q, −1, 1)` per component (anisotropic), `∇ᵀ` the exact adjoint of
//! `∇` (`(∇ᵀp)_{i,j} = p^x_{i−1,j} − p^x_{i,j} + p^y_{i,j−1} − p^y_{i,j}`,
//! missing terms zero; CP write it `−div`), and `L² = ‖∇‖² ≤ 8` for these
//! forward differences (CP §6.1). `σ_n τ_n` stays constant, so the step
//! condition holds for every `n`. CP Theorem 2 gives
//! `‖f^N − f*‖² = O(1/N²)`; without the acceleration (`θ = 1`, fixed
//! steps, Algorithm 1) only the ergodic gap falls as `O(1/N)`.
//!
//! The initial primal step is `τ₀ = 1/L = 1/√8` (`σ₀ = 1/L` too). The
//! acceleration forgets τ₀ after a few iterations (`τ_n → 1/(γ n)`): on the
//! noisy-square test images (48² and 256², μ = 5, isotropic and
//! anisotropic) the iterations to a certified 1e-3 and 1e-4 were the same
//! for every `τ₀ ∈ [0.2, 3]` (to the granularity of the check schedule),
//! and 1.2–3× more for `τ₀ ∈ [0.02, 0.1]`; so it is not a parameter.
//!
//! Measured on those images (RMS distance to a long reference): the
//! accelerated distance falls like 1/N (2.3e-3, 7.2e-4, 2.1e-4 after 100,
//! 300, 1000 iterations, 48², isotropic), 5–9× below the plain Algorithm 1
//! at the same N = 100–3000 (isotropic and anisotropic); the gap bound is
//! 1.0–3.1× the true distance from N = 10 on.
//! Split Bregman's distance falls faster per iteration on these images,
//! but its certificate (with `p = λb`) is looser (see docs/performance.md
//! for the time to a certified accuracy).
//!
//! # Certificate and stopping
//! The dual iterate is always feasible, so the duality gap
//! `E(f^n) − D(p^n)` ([`crate::denoise::energy`]) bounds the distance to
//! the minimiser without any extra construction: `‖f − f*‖₂/√N ≤
//! √(2 gap/(μN))`. The stopping rules are those of [`TvParams`]: RMS change
//! `‖f^{n+1} − f^n‖₂/√N < tol` (cheap, every iteration) and, when
//! `target_error` is set, the certified bound `≤ target_error`, evaluated on
//! the schedule of [`super::GapSchedule`] (two extra passes per check).
//! Note that the RMS change of this method is not the change of split
//! Bregman: the same `tol` gives a different accuracy; prefer
//! `target_error` when the accuracy matters.
//!
//! # Storage and passes
//! `f`, `f̄`, `p^x`, `p^y` and `g`, five arrays. One iteration is one pass
//! over the rows: the dual update of row `j` needs `f̄` of rows `j` and
//! `j + 1` (not yet overwritten), the primal update of row `j` needs `p` of
//! rows `j` (just updated) and `j − 1` (updated on the previous row), and
//! then `f̄` of row `j` is overwritten. No allocation after the first solve
//! of a given size.
//!
//! # What is not modelled
//! No preconditioning (Pock & Chambolle 2011), no adaptive or
//! line-searched steps, no restarts, no Paper1d (1D relabelled) variant, and
//! no parallel sweep.

use super::energy::{gap_error_bound, rof_dual_energy, rof_energy};
use super::{Iterate, TvParams, TvReport};
use crate::field::Field2;

/// `L² = ‖∇‖²` bound for 2D forward differences with Neumann boundaries (CP §6.1).
pub const L_SQUARED: f64 = 8.0;

/// Which TV the solver uses: the projection onto the dual ball per pixel,
/// `|p| ≤ 1` (isotropic) or `|p^x|, |p^y| ≤ 1` (anisotropic).
pub use super::split_bregman::Tv;

/// Step-size policy (crate-internal: the tests compare against the plain
/// Algorithm 1).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Steps {
    /// Initial primal step τ₀; σ₀ = 1/(τ₀ L²).
    pub tau0: f64,
    /// Algorithm 2 (θ_n, τ_n, σ_n updated with γ = μ) or Algorithm 1 (θ = 1).
    pub accelerate: bool,
}

impl Default for Steps {
    fn default() -> Self {
        Self { tau0: 1.0 / L_SQUARED.sqrt(), accelerate: true }
    }
}

/// Workspace of the Chambolle–Pock solver (reused between solves).
#[derive(Clone, Debug, Default)]
pub struct ChambollePock {
    /// Extrapolated primal iterate `f̄`.
    fbar: Vec<f64>,
    /// Dual field `p = (p^x, p^y)`; `p^x = 0` in the last column and
    /// `p^y = 0` in the last row (no difference there).
    px: Vec<f64>,
    py: Vec<f64>,
    /// A row of zeros (the `p^y` above the first row).
    zeros: Vec<f64>,
}

impl ChambollePock {
    /// Minimises the ROF functional for `f_obs`, writing the result into `f`
    /// (length `nx·ny`). Parameters are assumed valid; `p.method`,
    /// `p.lambda` and `p.inner_sweeps` are not used (`tv` gives the TV).
    pub fn solve(
        &mut self,
        f_obs: &Field2,
        tv: Tv,
        p: &TvParams,
        f: &mut [f64],
        observer: &mut dyn FnMut(&Iterate<'_>),
    ) -> TvReport {
        self.solve_with(f_obs, tv, p, Steps::default(), f, observer)
    }

    pub(crate) fn solve_with(
        &mut self,
        f_obs: &Field2,
        tv: Tv,
        p: &TvParams,
        steps: Steps,
        f: &mut [f64],
        observer: &mut dyn FnMut(&Iterate<'_>),
    ) -> TvReport {
        let (nx, ny) = (f_obs.nx, f_obs.ny);
        let n = nx * ny;
        assert_eq!(f.len(), n, "Chambolle–Pock: output length");
        f.copy_from_slice(&f_obs.data);
        if n == 0 {
            return TvReport { iterations: 0, final_change: 0.0, converged: true, error_bound: Some(0.0) };
        }
        self.reset(f_obs);
        let (mu, gamma) = (p.mu, p.mu);
        let (mut tau, mut sigma) = (steps.tau0, 1.0 / (steps.tau0 * L_SQUARED));
        let mut stop = super::Stopping::new(p);
        for k in 1..=p.max_iter {
            let theta = if steps.accelerate { 1.0 / (1.0 + 2.0 * gamma * tau).sqrt() } else { 1.0 };
            let sq = self.iterate(f, &f_obs.data, nx, ny, tv, Step { tau, sigma, mu, theta });
            tau *= theta;
            sigma /= theta;
            let change = (sq / n as f64).sqrt();
            if let Err(diverged) = stop.record(k, change) {
                return diverged;
            }
            observer(&Iterate { iteration: k, change, f });
            if stop.done(k, || self.error_bound(f, f_obs, tv, mu)) {
                break;
            }
        }
        stop.finish(|| self.error_bound(f, f_obs, tv, mu))
    }

    /// Certified RMS distance of `f` to the minimiser from the duality gap
    /// `E(f) − D(p)` with the current (feasible) dual iterate.
    fn error_bound(&self, f: &[f64], f_obs: &Field2, tv: Tv, mu: f64) -> f64 {
        let method = tv.method();
        let primal = rof_energy(f, f_obs, mu, method);
        let dual = rof_dual_energy(&self.px, &self.py, f_obs, mu, method);
        gap_error_bound(primal, dual, mu, f.len())
    }

    /// Sizes the buffers and sets `f̄ = g`, `p = 0`.
    fn reset(&mut self, f_obs: &Field2) {
        let n = f_obs.data.len();
        self.fbar.clear();
        self.fbar.extend_from_slice(&f_obs.data);
        for v in [&mut self.px, &mut self.py] {
            v.clear();
            v.resize(n, 0.0);
        }
        self.zeros.clear();
        self.zeros.resize(f_obs.nx, 0.0);
    }

    /// One iteration (module docs), row by row. Returns `Σ (f^{n+1} − f^n)²`.
    fn iterate(&mut self, f: &mut [f64], g: &[f64], nx: usize, ny: usize, tv: Tv, s: Step) -> f64 {
        let Self { fbar, px, py, zeros } = self;
        let mut sq = 0.0;
        for j in 0..ny {
            let row = j * nx..(j + 1) * nx;
            {
                let (fb, below) = fbar[j * nx..].split_at(nx);
                let below = (j + 1 < ny).then(|| &below[..nx]);
                let (pxr, pyr) = (&mut px[row.clone()], &mut py[row.clone()]);
                match tv {
                    Tv::Isotropic => dual_row::<true>(pxr, pyr, fb, below, s.sigma),
                    Tv::Anisotropic => dual_row::<false>(pxr, pyr, fb, below, s.sigma),
                }
            }
            let (above, rest) = py.split_at(j * nx);
            let py_up: &[f64] = if j > 0 { &above[(j - 1) * nx..] } else { zeros };
            sq += primal_row(
                &mut f[row.clone()],
                &mut fbar[row.clone()],
                &g[row.clone()],
                &px[row],
                &rest[..nx],
                py_up,
                &s,
            );
        }
        sq
    }
}

#[cfg(test)]
impl ChambollePock {
    pub(crate) fn buffer_addresses(&self) -> Vec<usize> {
        [&self.fbar, &self.px, &self.py, &self.zeros].into_iter().map(|v| v.as_ptr() as usize).collect()
    }
}

/// Step sizes and extrapolation of one iteration.
#[derive(Clone, Copy, Debug)]
struct Step {
    tau: f64,
    sigma: f64,
    mu: f64,
    theta: f64,
}

/// `Π_P(q)` for one pixel (module docs).
#[inline(always)]
fn project<const ISO: bool>(qx: f64, qy: f64) -> (f64, f64) {
    if ISO {
        let scale = 1.0 / (qx * qx + qy * qy).sqrt().max(1.0);
        (qx * scale, qy * scale)
    } else {
        (qx.clamp(-1.0, 1.0), qy.clamp(-1.0, 1.0))
    }
}

/// Dual step of one row: `p ← Π_P(p + σ ∇f̄)`, with `∇_x f̄ = 0` in the last
/// column and `∇_y f̄ = 0` on the last row (`below = None`).
fn dual_row<const ISO: bool>(px: &mut [f64], py: &mut [f64], fb: &[f64], below: Option<&[f64]>, sigma: f64) {
    let nx = px.len();
    let (py, fb) = (&mut py[..nx], &fb[..nx]);
    let last = nx - 1;
    match below {
        Some(below) => {
            let below = &below[..nx];
            for i in 0..last {
                let (gx, gy) = (fb[i + 1] - fb[i], below[i] - fb[i]);
                (px[i], py[i]) = project::<ISO>(px[i] + sigma * gx, py[i] + sigma * gy);
            }
            let gy = below[last] - fb[last];
            (px[last], py[last]) = project::<ISO>(0.0, py[last] + sigma * gy);
        }
        None => {
            for i in 0..last {
                let gx = fb[i + 1] - fb[i];
                (px[i], py[i]) = project::<ISO>(px[i] + sigma * gx, 0.0);
            }
            (px[last], py[last]) = (0.0, 0.0);
        }
    }
}

/// Primal step and extrapolation of one row:
/// `f ← (f − τ∇ᵀp + τμ g)/(1 + τμ)`, `f̄ ← f_new + θ (f_new − f_old)`.
/// `py_up` is `p^y` of the row above (zeros on the first row).
/// Returns `Σ (f_new − f_old)²` over the row.
fn primal_row(f: &mut [f64], fbar: &mut [f64], g: &[f64], px: &[f64], py: &[f64], py_up: &[f64], s: &Step) -> f64 {
    let nx = f.len();
    let (fbar, g, px, py, py_up) = (&mut fbar[..nx], &g[..nx], &px[..nx], &py[..nx], &py_up[..nx]);
    let (tau, tau_mu, theta) = (s.tau, s.tau * s.mu, s.theta);
    let inv = 1.0 / (1.0 + tau_mu);
    let mut sq = 0.0;
    let mut update = |i: usize, px_left: f64| {
        let adjoint = px_left - px[i] + py_up[i] - py[i];
        let new = (f[i] - tau * adjoint + tau_mu * g[i]) * inv;
        let d = new - f[i];
        f[i] = new;
        fbar[i] = new + theta * d;
        sq += d * d;
    };
    update(0, 0.0);
    for i in 1..nx {
        update(i, px[i - 1]);
    }
    sq
}

#[cfg(test)]
mod tests {
    use super::super::test_images::Synthetic;
    use super::super::{TvMethod, TvSolver, TvWorkspace, denoise, denoise_into};
    use super::*;

    fn params(method: TvMethod, mu: f64) -> TvParams {
        TvParams { method, mu, solver: TvSolver::ChambollePock, tol: 0.0, max_iter: 20_000, ..TvParams::default() }
    }

    /// Runs `iterations` of the solver with the given steps, returns the result and its bound.
    fn run(g: &Field2, tv: Tv, mu: f64, iterations: usize, steps: Steps) -> (Vec<f64>, f64) {
        let p = TvParams { max_iter: iterations, ..params(tv.method(), mu) };
        let mut f = vec![0.0; g.data.len()];
        let r = ChambollePock::default().solve_with(g, tv, &p, steps, &mut f, &mut |_| {});
        assert_eq!(r.iterations, iterations);
        (f, r.error_bound.unwrap())
    }

    /// One iteration by hand. 3×1 grid g = (0, 3, 0), μ = 1, τ = σ = 1/√8,
    /// f̄⁰ = g, p⁰ = 0:
    /// - p¹ = Π(σ ∇g) = Π(σ·(3, −3), 0) = (3σ, −3σ, 0) (|3σ| = 1.06 > 1: clamped to ±1);
    /// - ∇ᵀp¹ = (0 − 1, 1 − (−1), −1 − 0) = (−1, 2, −1);
    /// - f¹ = (g − τ∇ᵀp¹ + τμg)/(1 + τμ) = ((1 + τ)g − τ(−1, 2, −1))/(1 + τ).
    #[test]
    fn one_iteration_by_hand() {
        let g = Field2 { nx: 3, ny: 1, dx: 1.0, data: vec![0.0, 3.0, 0.0] };
        let tau = 1.0 / 8f64.sqrt();
        for tv in [Tv::Isotropic, Tv::Anisotropic] {
            let mut ws = ChambollePock::default();
            let mut f = vec![0.0; 3];
            let p = TvParams { max_iter: 1, ..params(tv.method(), 1.0) };
            ws.solve_with(&g, tv, &p, Steps { tau0: tau, accelerate: true }, &mut f, &mut |_| {});
            assert_eq!((ws.px[0], ws.px[1], ws.px[2]), (1.0, -1.0, 0.0), "{tv:?}");
            assert!(ws.py.iter().all(|&v| v == 0.0));
            let expect = [tau / (1.0 + tau), (3.0 * (1.0 + tau) - 2.0 * tau) / (1.0 + tau), tau / (1.0 + tau)];
            for (k, (got, want)) in f.iter().zip(expect).enumerate() {
                assert!((got - want).abs() < 1e-14, "{tv:?} {k}: {got} vs {want}");
            }
            // f̄¹ = f¹ + θ₀ (f¹ − f⁰), θ₀ = 1/√(1 + 2μτ₀).
            let theta = 1.0 / (1.0 + 2.0 * tau).sqrt();
            for (k, ((fb, f1), f0)) in ws.fbar.iter().zip(&f).zip(&g.data).enumerate() {
                assert!((fb - (f1 + theta * (f1 - f0))).abs() < 1e-14, "{tv:?} f̄ {k}");
            }
        }
    }

    /// Chambolle–Pock and split Bregman minimise the same functional: CP
    /// certified to 1e-6 RMS and split Bregman stopped at an RMS change of
    /// 1e-13 agree to within the sum of their certified bounds, and to
    /// 3e-6 RMS (a boundary or adjoint mismatch would leave O(1e-2)).
    #[test]
    fn same_minimiser_as_split_bregman() {
        let img = Synthetic::square(24, 12, 0.2, 5);
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
            let target = 1e-6;
            let cp = TvParams { target_error: Some(target), max_iter: 1_000_000, ..params(method, 6.0) };
            let sb = TvParams { solver: TvSolver::SplitBregman, lambda: 12.0, tol: 1e-13, target_error: None, ..cp };
            let (a, ra) = denoise(&img.noisy, &cp).unwrap();
            let (b, rb) = denoise(&img.noisy, &sb).unwrap();
            let (ba, bb) = (ra.error_bound.unwrap(), rb.error_bound.unwrap());
            let d = a.rms_diff(&b);
            eprintln!(
                "{method:?}: CP {} iterations (bound {ba:.1e}), SB {} iterations (bound {bb:.1e}), RMS distance {d:.1e}",
                ra.iterations, rb.iterations
            );
            assert!(ra.converged && rb.converged, "{ra:?} {rb:?}");
            assert!(ba <= target);
            assert!(d <= ba + bb, "{method:?}: {d:e} > {ba:e} + {bb:e}");
            assert!(d <= 3e-6, "{method:?}: {d:e}");
            // The answer is not the input: the comparison is not vacuous.
            assert!(a.rms_diff(&img.noisy) > 0.05);
        }
    }

    /// The certified bound is never below the true distance to the
    /// minimiser (reference: a CP run certified to 1e-6, whose own bound is
    /// added).
    #[test]
    fn error_bound_is_an_upper_bound() {
        let img = Synthetic::square(32, 16, 0.2, 9);
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
            let p = params(method, 8.0);
            let (exact, re) =
                denoise(&img.noisy, &TvParams { target_error: Some(1e-6), max_iter: 1_000_000, ..p }).unwrap();
            assert!(re.converged);
            for iterations in [1, 3, 10, 30, 100, 300] {
                let (u, r) = denoise(&img.noisy, &TvParams { max_iter: iterations, ..p }).unwrap();
                let err = u.rms_diff(&exact);
                let bound = r.error_bound.unwrap();
                assert!(err <= bound + re.error_bound.unwrap(), "{method:?} {iterations}: {err:e} > {bound:e}");
                assert!(err > 0.0);
                // And not uselessly loose once the iteration has started.
                if iterations >= 30 {
                    assert!(bound < 100.0 * err, "{method:?} {iterations}: bound {bound:e}, distance {err:e}");
                }
            }
        }
    }

    /// The acceleration: with θ_n, τ_n, σ_n of Algorithm 2 the distance to
    /// the minimiser falls at least like 1/N (CP Theorem 2: ‖f^N − f*‖ =
    /// O(1/N)), so quadrupling N divides it by about 4 (asserted: ≥ 3.5 from
    /// N = 50 to 200 and from 200 to 800); the plain Algorithm 1 with the
    /// same τ₀ is behind at N = 200 and 800 (measured 6–9×; asserted ≥ 4×).
    #[test]
    fn acceleration_gives_the_fast_rate() {
        let img = Synthetic::square(48, 24, 0.2, 3);
        let mu = 5.0;
        for tv in [Tv::Isotropic, Tv::Anisotropic] {
            let reference = TvParams { target_error: Some(1e-6), max_iter: 1_000_000, ..params(tv.method(), mu) };
            let (exact, re) = denoise(&img.noisy, &reference).unwrap();
            assert!(re.converged);
            let dist =
                |steps: Steps, n: usize| super::super::rms_diff(&run(&img.noisy, tv, mu, n, steps).0, &exact.data);
            let fast: Vec<f64> = [50, 200, 800].iter().map(|&n| dist(Steps::default(), n)).collect();
            let plain: Vec<f64> =
                [200, 800].iter().map(|&n| dist(Steps { accelerate: false, ..Steps::default() }, n)).collect();
            eprintln!("{tv:?}: accelerated distance at N = 50, 200, 800: {fast:?}; plain at 200, 800: {plain:?}");
            assert!(fast[0] / fast[1] >= 3.5 && fast[1] / fast[2] >= 3.5, "{tv:?}: {fast:?}");
            assert!(plain[0] >= 4.0 * fast[1] && plain[1] >= 4.0 * fast[2], "{tv:?}: plain {plain:?} vs {fast:?}");
        }
    }

    /// The RMS-change rule and the certified target both stop the solve; a
    /// target is met to the letter.
    #[test]
    fn stopping_rules() {
        let img = Synthetic::square(32, 16, 0.2, 2);
        let p = params(TvMethod::Isotropic, 5.0);
        let (_, r) = denoise(&img.noisy, &TvParams { tol: 1e-5, ..p }).unwrap();
        assert!(r.converged && r.final_change < 1e-5 && r.iterations < 20_000, "{r:?}");
        for target in [1e-2, 1e-3, 1e-4] {
            let (_, r) = denoise(&img.noisy, &TvParams { target_error: Some(target), ..p }).unwrap();
            assert!(r.converged && r.error_bound.unwrap() <= target, "{target}: {r:?}");
        }
        let (_, r) = denoise(&img.noisy, &TvParams { target_error: Some(1e-12), max_iter: 7, ..p }).unwrap();
        assert!(!r.converged && r.iterations == 7 && r.error_bound.unwrap() > 1e-12);
    }

    /// Repeated solves reuse every buffer.
    #[test]
    fn workspace_reuse_does_not_allocate() {
        let img = Synthetic::square(24, 12, 0.2, 1);
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
            let p = TvParams { max_iter: 50, target_error: Some(1e-6), ..params(method, 5.0) };
            let mut ws = TvWorkspace::default();
            let mut out = Field2::zeros(0, 0, 1.0);
            denoise_into(&img.noisy, &p, &mut ws, &mut out).unwrap();
            let before = (out.data.as_ptr(), ws.cp.buffer_addresses());
            for _ in 0..3 {
                denoise_into(&img.noisy, &p, &mut ws, &mut out).unwrap();
            }
            assert_eq!(before, (out.data.as_ptr(), ws.cp.buffer_addresses()), "{method:?}");
        }
    }
}
