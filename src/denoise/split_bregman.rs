//! 2D ROF denoising by split Bregman (Goldstein & Osher 2009, "The split
//! Bregman method for L1-regularized problems", SIAM J. Imaging Sci. 2,
//! 323–343: §4.1 and the algorithm "Split Bregman Anisotropic TV
//! Denoising"; §4.2, "Split Bregman Isotropic TV Denoising"), which is the
//! iteration of paper §3.3 written for a 2D field.
//!
//! With `d ≈ ∇f`, Bregman variable `b`, fidelity μ and split penalty λ, one
//! outer iteration is
//!
//! ```text
//! f^{k+1}  = one Gauss–Seidel sweep of (μ − λΔ) f = μ g + λ ∇ᵀ(d^k − b^k)
//! d^{k+1}  = shrink(∇f^{k+1} + b^k, 1/λ)        (scalar per component, or 2-vector)
//! b^{k+1}  = b^k + ∇f^{k+1} − d^{k+1}
//! ```
//!
//! and the Gauss–Seidel update of pixel `(i, j)` (G–O §4.1, their `G^k_{i,j}`,
//! here with the Neumann stencil) is
//!
//! ```text
//! f_{i,j} = [ μ g_{i,j} + λ ( Σ_{nb} f_nb + e^x_{i−1,j} − e^x_{i,j} + e^y_{i,j−1} − e^y_{i,j} ) ] / (μ + λ n_{i,j})
//! ```
//!
//! with `e = d − b`, the sum over the `n_{i,j}` grid neighbours that exist
//! (4 inside, 3 on an edge, 2 at a corner), and `e^x_{−1,j} = e^y_{i,−1} = 0`.
//! Inside the domain this is G–O's formula with denominator `μ + 4λ`.
//!
//! # Boundary conditions
//! Homogeneous Neumann: `∇_x f = 0` out of the last column and `∇_y f = 0`
//! out of the last row, so `d = b = 0` there and `∇ᵀ` is the exact adjoint
//! of `∇`. The fixed point is then the exact minimiser of the discrete ROF
//! functional of [`crate::denoise::energy`].
//!
//! # Ordering and storage
//! Pixels are swept lexicographically (x fastest), as G–O. Only
//! `t = ∇f^{k} + b^{k−1}` is stored (two numbers per pixel): shrinkage
//! gives `d^k = shrink(t, 1/λ)` and `b^k = t − d^k`, which is the projection
//! of `t` onto the ball `|b| ≤ 1/λ` (a clamp for anisotropic TV). The
//! d- and b-updates of row `j − 1` are done right after the Gauss–Seidel
//! update of row `j` (the last input they need), so the solver streams the
//! grid once per iteration. This is the G–O iteration exactly, not an
//! approximation: the f-sweep sees only `d^k, b^k`.
//!
//! The sweep is single-threaded. A red–black ordering would parallelise it
//! (and change the iteration path, not the fixed point); it is not
//! implemented, as on the shared, saturated 2-core development machine a
//! parallel gain could not be measured reliably.
//!
//! # Convergence and accuracy
//! The fixed point is the ROF minimiser, whatever λ and the number of inner
//! sweeps (tested). Convergence to high accuracy is slow, especially for
//! isotropic TV (64² test image, μ = 8, λ = 16: RMS change 1e-6 after ~110
//! iterations, 1e-8 after ~1100, 1e-10 after ~8000), and the energy need
//! not decrease monotonically (split Bregman is ADMM, not a descent method).
//! Every solve ends with a certified error bound from the duality gap with
//! `p = λ b^k` ([`crate::denoise::energy`]).
//!
//! Section and algorithm names of G–O are cited; their equation numbers
//! could not be checked against the paper here and are not quoted.

use super::energy::{gap_error_bound, rof_dual_energy, rof_energy};
use super::recurrence;
use super::{Iterate, TvMethod, TvParams, TvReport};
use crate::field::Field2;

/// Which TV a 2D solver uses (split Bregman and Chambolle–Pock alike).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tv {
    /// `|∇f| = √((∇_x f)² + (∇_y f)²)`, 2-vector shrinkage.
    Isotropic,
    /// `|∇_x f| + |∇_y f|`, scalar shrinkage per component.
    Anisotropic,
}

/// Workspace of the 2D split-Bregman solver (reused between solves).
#[derive(Clone, Debug, Default)]
pub struct SplitBregman {
    /// `t = ∇f + b` per pixel, x and y components.
    tx: Vec<f64>,
    ty: Vec<f64>,
    /// Row scratch: `e^x = d^x − b^x` of the current row.
    ex: Vec<f64>,
    /// Two-row rings (indexed by row parity) of `e^y`, `b^x`, `b^y`.
    ey: [Vec<f64>; 2],
    bx: [Vec<f64>; 2],
    by: [Vec<f64>; 2],
    /// Row scratch: Gauss–Seidel right-hand side, already divided by the
    /// diagonal, and the recurrence's scratch.
    rhs: Vec<f64>,
    scratch: Vec<f64>,
    /// A row of zeros standing for the missing neighbours of the first/last rows.
    zeros: Vec<f64>,
    /// `f` at the start of an outer iteration (only used when `inner_sweeps > 1`).
    f_prev: Vec<f64>,
    /// The dual field `p = λ b` for intermediate certificates (only sized
    /// when `target_error` is set; the final certificate overwrites `t`).
    dual_x: Vec<f64>,
    dual_y: Vec<f64>,
}

/// Constants of the Gauss–Seidel update.
#[derive(Clone, Copy, Debug)]
struct Coeffs {
    mu: f64,
    lambda: f64,
    /// `1/(μ + λ n)` for `n = 0..=4` neighbours.
    inv_diag: [f64; 5],
    /// Shrinkage threshold `γ = 1/λ`.
    gamma: f64,
}

impl Coeffs {
    fn new(mu: f64, lambda: f64) -> Self {
        let inv_diag = std::array::from_fn(|n| 1.0 / (mu + lambda * n as f64));
        Self { mu, lambda, inv_diag, gamma: 1.0 / lambda }
    }
}

impl SplitBregman {
    /// Minimises the ROF functional for `f_obs` (module docs), writing the
    /// result into `f` (length `nx·ny`), starting from `f = f_obs`,
    /// `d = b = 0` (G–O's initialisation). Parameters are assumed valid;
    /// `p.method` is ignored in favour of `tv`.
    pub fn solve(
        &mut self,
        f_obs: &Field2,
        tv: Tv,
        p: &TvParams,
        f: &mut [f64],
        observer: &mut dyn FnMut(&Iterate<'_>),
    ) -> TvReport {
        let (nx, ny) = (f_obs.nx, f_obs.ny);
        let n = nx * ny;
        assert_eq!(f.len(), n, "split Bregman: output length");
        f.copy_from_slice(&f_obs.data);
        if n == 0 {
            return TvReport { iterations: 0, final_change: 0.0, converged: true, error_bound: Some(0.0) };
        }
        self.reset(nx, ny, p.inner_sweeps > 1, p.target_error.is_some());
        let c = Coeffs::new(p.mu, p.lambda);
        let mut stop = super::Stopping::new(p);
        for k in 1..=p.max_iter {
            if p.inner_sweeps > 1 {
                self.f_prev.copy_from_slice(f);
                for _ in 1..p.inner_sweeps {
                    self.sweep(f, &f_obs.data, nx, ny, tv, &c, false);
                }
            }
            let sq = self.sweep(f, &f_obs.data, nx, ny, tv, &c, true);
            let change = if p.inner_sweeps > 1 { super::rms_diff(f, &self.f_prev) } else { (sq / n as f64).sqrt() };
            if let Err(diverged) = stop.record(k, change) {
                return diverged;
            }
            observer(&Iterate { iteration: k, change, f });
            if stop.done(k, || self.intermediate_bound(f, f_obs, tv, &c)) {
                break;
            }
        }
        stop.finish(|| self.certify(f, f_obs, tv, &c))
    }

    /// [`Self::certify`] without touching the iteration state: `p = λ b`
    /// goes to the `dual_*` buffers.
    fn intermediate_bound(&mut self, f: &[f64], f_obs: &Field2, tv: Tv, c: &Coeffs) -> f64 {
        self.dual_x.copy_from_slice(&self.tx);
        self.dual_y.copy_from_slice(&self.ty);
        dual_from_t(&mut self.dual_x, &mut self.dual_y, tv, c);
        let method = tv.method();
        let primal = rof_energy(f, f_obs, c.mu, method);
        let dual = rof_dual_energy(&self.dual_x, &self.dual_y, f_obs, c.mu, method);
        gap_error_bound(primal, dual, c.mu, f.len())
    }

    /// Certified RMS distance of `f` to the exact minimiser from the duality
    /// gap with the dual field `p = λ b` (see [`crate::denoise::energy`]).
    /// Overwrites `t` with `p`; the next solve resets it.
    fn certify(&mut self, f: &[f64], f_obs: &Field2, tv: Tv, c: &Coeffs) -> f64 {
        dual_from_t(&mut self.tx, &mut self.ty, tv, c);
        let method = tv.method();
        let primal = rof_energy(f, f_obs, c.mu, method);
        let dual = rof_dual_energy(&self.tx, &self.ty, f_obs, c.mu, method);
        gap_error_bound(primal, dual, c.mu, f.len())
    }

    /// Sizes the buffers for an `nx × ny` grid and sets `t = 0` (`d = b = 0`).
    fn reset(&mut self, nx: usize, ny: usize, keep_prev: bool, intermediate_bounds: bool) {
        let n = nx * ny;
        for v in [&mut self.tx, &mut self.ty] {
            v.clear();
            v.resize(n, 0.0);
        }
        for v in [&mut self.ex, &mut self.rhs, &mut self.scratch, &mut self.zeros]
            .into_iter()
            .chain(&mut self.ey)
            .chain(&mut self.bx)
            .chain(&mut self.by)
        {
            v.clear();
            v.resize(nx, 0.0);
        }
        self.f_prev.resize(if keep_prev { n } else { 0 }, 0.0);
        for v in [&mut self.dual_x, &mut self.dual_y] {
            v.resize(if intermediate_bounds { n } else { 0 }, 0.0);
        }
    }

    /// One lexicographic Gauss–Seidel sweep of the f-subproblem; with
    /// `update_db` also the d- and b-updates (stored as `t`). Returns
    /// `Σ (f_new − f_old)²` over the sweep.
    #[allow(clippy::too_many_arguments)]
    fn sweep(&mut self, f: &mut [f64], g: &[f64], nx: usize, ny: usize, tv: Tv, c: &Coeffs, update_db: bool) -> f64 {
        let Self { tx, ty, ex, ey, bx, by, rhs, scratch, zeros, .. } = self;
        let mut sq = 0.0;
        for j in 0..ny {
            let (cur, prev) = (j % 2, (j + 1) % 2);
            let row = j * nx..(j + 1) * nx;
            decode_row(&tx[row.clone()], &ty[row.clone()], tv, c.gamma, ex, &mut ey[cur], &mut bx[cur], &mut by[cur]);
            let ey_up: &[f64] = if j > 0 { &ey[prev] } else { zeros };
            let (above, rest) = f.split_at_mut(j * nx);
            let (this, below) = rest.split_at_mut(nx);
            let up: &[f64] = if j > 0 { &above[(j - 1) * nx..] } else { zeros };
            let down: &[f64] = if j + 1 < ny { &below[..nx] } else { zeros };
            let n_vert = usize::from(j > 0) + usize::from(j + 1 < ny);
            let stencil = Stencil { up, down, g: &g[row], ex, ey: &ey[cur], ey_up };
            sq += relax_row(this, &stencil, n_vert, c, rhs, scratch);
            if update_db && j > 0 {
                let r = (j - 1) * nx..j * nx;
                update_t_row(&mut tx[r.clone()], &mut ty[r], &above[(j - 1) * nx..], Some(this), &bx[prev], &by[prev]);
            }
        }
        if update_db {
            let r = (ny - 1) * nx..ny * nx;
            let last = ny - 1;
            update_t_row(&mut tx[r.clone()], &mut ty[r], &f[last * nx..], None, &bx[last % 2], &by[last % 2]);
        }
        sq
    }
}

#[cfg(test)]
impl SplitBregman {
    pub(crate) fn buffer_addresses(&self) -> Vec<usize> {
        let rings = self.ey.iter().chain(&self.bx).chain(&self.by);
        [&self.tx, &self.ty, &self.ex, &self.rhs, &self.scratch, &self.zeros, &self.f_prev, &self.dual_x, &self.dual_y]
            .into_iter()
            .chain(rings)
            .map(|v| v.as_ptr() as usize)
            .collect()
    }
}

impl Tv {
    /// The [`TvMethod`] this TV is.
    pub(crate) fn method(self) -> TvMethod {
        match self {
            Tv::Isotropic => TvMethod::Isotropic,
            Tv::Anisotropic => TvMethod::Anisotropic,
        }
    }
}

/// Turns `t = ∇f + b` into the dual field `p = λ b = λ Π_{|b| ≤ 1/λ}(t)`, in place.
fn dual_from_t(tx: &mut [f64], ty: &mut [f64], tv: Tv, c: &Coeffs) {
    let (gamma, lam) = (c.gamma, c.lambda);
    for (x, y) in tx.iter_mut().zip(ty.iter_mut()) {
        match tv {
            Tv::Isotropic => {
                let scale = (gamma / (*x * *x + *y * *y).sqrt()).min(1.0) * lam;
                *x *= scale;
                *y *= scale;
            }
            Tv::Anisotropic => {
                *x = x.clamp(-gamma, gamma) * lam;
                *y = y.clamp(-gamma, gamma) * lam;
            }
        }
    }
}

/// From `t = ∇f^k + b^{k−1}` of one row: `b^k = t − shrink(t, γ)` (the
/// projection of `t` onto `|b| ≤ γ`) and `e^k = d^k − b^k = t − 2 b^k`
/// (paper §3.3: `d = shrink(b + ∇f, 1/λ)`).
#[allow(clippy::too_many_arguments)]
fn decode_row(
    tx: &[f64],
    ty: &[f64],
    tv: Tv,
    gamma: f64,
    ex: &mut [f64],
    ey: &mut [f64],
    bx: &mut [f64],
    by: &mut [f64],
) {
    let n = tx.len();
    let (ty, ex, ey, bx, by) = (&ty[..n], &mut ex[..n], &mut ey[..n], &mut bx[..n], &mut by[..n]);
    match tv {
        Tv::Isotropic => {
            for i in 0..n {
                let s = (tx[i] * tx[i] + ty[i] * ty[i]).sqrt();
                // min(1, γ/s): γ/0 = +∞ gives 1, i.e. b = t = 0.
                let scale = (gamma / s).min(1.0);
                bx[i] = scale * tx[i];
                by[i] = scale * ty[i];
                ex[i] = tx[i] - 2.0 * bx[i];
                ey[i] = ty[i] - 2.0 * by[i];
            }
        }
        Tv::Anisotropic => {
            for i in 0..n {
                bx[i] = tx[i].clamp(-gamma, gamma);
                by[i] = ty[i].clamp(-gamma, gamma);
                ex[i] = tx[i] - 2.0 * bx[i];
                ey[i] = ty[i] - 2.0 * by[i];
            }
        }
    }
}

/// The inputs of one row's Gauss–Seidel update besides the row itself.
struct Stencil<'a> {
    /// Row `j − 1` (already updated this sweep) or zeros.
    up: &'a [f64],
    /// Row `j + 1` (previous sweep) or zeros.
    down: &'a [f64],
    /// Observed data of row `j`.
    g: &'a [f64],
    /// `e^x` of row `j` (zero in the last column).
    ex: &'a [f64],
    /// `e^y` of row `j` (zero in the last row) and of row `j − 1` (zeros for `j = 0`).
    ey: &'a [f64],
    ey_up: &'a [f64],
}

/// Gauss–Seidel update of one row (G–O §4.1, `G^k_{i,j}`, Neumann stencil;
/// module docs). `n_vert` counts the existing vertical neighbours.
/// Returns `Σ (f_new − f_old)²` over the row.
///
/// Everything not involving the left neighbour is gathered first (a loop
/// that vectorises); the remaining recurrence `f_i = r_i + a_i f_{i−1}` is
/// the only sequential part ([`recurrence`]).
fn relax_row(f: &mut [f64], s: &Stencil<'_>, n_vert: usize, c: &Coeffs, rhs: &mut [f64], scratch: &mut [f64]) -> f64 {
    let nx = f.len();
    let (mu, lam) = (c.mu, c.lambda);
    if nx == 1 {
        let sum = s.up[0] + s.down[0] + s.ey_up[0] - s.ey[0];
        let new = (mu * s.g[0] + lam * sum) * c.inv_diag[n_vert];
        let d = new - f[0];
        f[0] = new;
        return d * d;
    }
    let (inv_edge, inv_int) = (c.inv_diag[n_vert + 1], c.inv_diag[n_vert + 2]);
    let vertical = |i: usize| s.up[i] + s.down[i] + s.ey_up[i] - s.ey[i];
    rhs[0] = (mu * s.g[0] + lam * (vertical(0) + f[1] - s.ex[0])) * inv_edge;
    let last = nx - 1;
    rhs[last] = (mu * s.g[last] + lam * (vertical(last) + s.ex[last - 1] - s.ex[last])) * inv_edge;
    {
        let m = nx - 2;
        let (r, g, right) = (&mut rhs[1..=m], &s.g[1..=m], &f[2..=m + 1]);
        let (up, down, eyu, ey) = (&s.up[1..=m], &s.down[1..=m], &s.ey_up[1..=m], &s.ey[1..=m]);
        let (exl, exc) = (&s.ex[..m], &s.ex[1..=m]);
        for i in 0..m {
            let sum = up[i] + down[i] + right[i] + exl[i] - exc[i] + eyu[i] - ey[i];
            r[i] = (mu * g[i] + lam * sum) * inv_int;
        }
    }
    // The recurrence f_i = rhs_i + a f_{i−1}: interior weight for i < last
    // (no left neighbour at i = 0), edge weight at the last pixel.
    let (a_int, a_last) = (lam * inv_int, lam * inv_edge);
    let sq = recurrence::solve(&mut f[..last], &rhs[..last], a_int, 0.0, scratch);
    let new = rhs[last] + a_last * f[last - 1];
    let d = new - f[last];
    f[last] = new;
    sq + d * d
}

/// `t^{k+1} = ∇f^{k+1} + b^k` for one row (G–O's d- and b-updates, stored
/// as their common argument). `below` is row `j + 1`, `None` on the last row;
/// the last column has no x-difference.
fn update_t_row(tx: &mut [f64], ty: &mut [f64], f: &[f64], below: Option<&[f64]>, bx: &[f64], by: &[f64]) {
    let nx = tx.len();
    let (f, ty, bx, by) = (&f[..nx], &mut ty[..nx], &bx[..nx], &by[..nx]);
    for i in 0..nx - 1 {
        tx[i] = (f[i + 1] - f[i]) + bx[i];
    }
    tx[nx - 1] = 0.0;
    match below {
        Some(below) => {
            let below = &below[..nx];
            for i in 0..nx {
                ty[i] = (below[i] - f[i]) + by[i];
            }
        }
        None => ty.fill(0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_images::{Synthetic, rms};
    use super::super::{TvWorkspace, denoise, denoise_observed};
    use super::*;

    fn params(method: TvMethod, mu: f64, tol: f64) -> TvParams {
        TvParams {
            method,
            mu,
            lambda: 2.0 * mu,
            tol,
            max_iter: 20_000,
            solver: super::super::TvSolver::SplitBregman,
            ..TvParams::default()
        }
    }

    /// Runs one outer iteration on `g` from `f = g`, `d = b = 0`.
    fn one_iteration(g: &Field2, tv: Tv, mu: f64, lambda: f64) -> (SplitBregman, Vec<f64>) {
        let mut ws = SplitBregman::default();
        ws.reset(g.nx, g.ny, false, false);
        let mut f = g.data.clone();
        ws.sweep(&mut f, &g.data, g.nx, g.ny, tv, &Coeffs::new(mu, lambda), true);
        (ws, f)
    }

    /// One Gauss–Seidel update by hand. 3×3 grid, d = b = 0 (first
    /// iteration), μ = 1, λ = 2, f = g = [[0,0,0],[0,9,0],[0,0,0]] (rows).
    /// Lexicographic order, Neumann stencil:
    /// - (0,0): 2 neighbours (0, 0): f = (μ·0 + λ·0)/(1 + 2·2) = 0; likewise
    ///   (1,0) has neighbours 0, 0, 9 (below): f = (0 + 2·9)/(1 + 2·3) = 18/7.
    /// - (2,0): neighbours left 18/7, below 0: f = 2·(18/7)/(1 + 2·2) = 36/35.
    /// - (0,1): neighbours up 0, right 9, below 0: f = 2·9/7 = 18/7.
    /// - (1,1): neighbours up 18/7, left 18/7, right 0, below 0, g = 9:
    ///   f = (9 + 2·36/7)/(1 + 8) = (63 + 72)/63 = 15/7.
    #[test]
    fn one_gauss_seidel_sweep_by_hand() {
        let g = Field2::from_fn(3, 3, 1.0, |i, j| if (i, j) == (1, 1) { 9.0 } else { 0.0 });
        for tv in [Tv::Isotropic, Tv::Anisotropic] {
            let (_, f) = one_iteration(&g, tv, 1.0, 2.0);
            let expect = [(0, 0.0), (1, 18.0 / 7.0), (2, 36.0 / 35.0), (3, 18.0 / 7.0), (4, 15.0 / 7.0)];
            for (k, v) in expect {
                assert!((f[k] - v).abs() < 1e-14, "{tv:?} pixel {k}: {} vs {v}", f[k]);
            }
        }
    }

    /// The d- and b-updates by hand after that sweep. At (0,0): ∇_x f =
    /// 18/7 − 0, ∇_y f = 18/7 − 0 (pixel (0,1) is 18/7 too), b^0 = 0, so
    /// t = (18/7, 18/7). With λ = 2 (γ = 1/2):
    /// - anisotropic: b = clamp(t, ±1/2) = (1/2, 1/2), d = t − b = (29/14, 29/14);
    /// - isotropic: |t| = 18√2/7, b = t/|t|·1/2 = (1/(2√2), 1/(2√2)),
    ///   d = t − b (the 2-vector shrink of t by 1/2).
    ///
    /// In both cases e = d − b is what the next sweep uses.
    #[test]
    fn shrink_and_bregman_update_by_hand() {
        let g = Field2::from_fn(3, 3, 1.0, |i, j| if (i, j) == (1, 1) { 9.0 } else { 0.0 });
        let t = 18.0 / 7.0;
        for (tv, b) in [(Tv::Anisotropic, 0.5), (Tv::Isotropic, 0.5 / 2f64.sqrt())] {
            let (ws, _) = one_iteration(&g, tv, 1.0, 2.0);
            assert!((ws.tx[0] - t).abs() < 1e-14 && (ws.ty[0] - t).abs() < 1e-14);
            assert_eq!(ws.tx[2], 0.0, "no x-difference out of the last column");
            assert_eq!(ws.ty[6], 0.0, "no y-difference out of the last row");
            let mut s = [vec![0.0; 3], vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]];
            let [ex, ey, bx, by] = &mut s;
            decode_row(&ws.tx[..3], &ws.ty[..3], tv, 0.5, ex, ey, bx, by);
            let d = t - b;
            assert!((bx[0] - b).abs() < 1e-15 && (by[0] - b).abs() < 1e-15, "{tv:?}: b = ({}, {})", bx[0], by[0]);
            assert!((ex[0] - (d - b)).abs() < 1e-14 && (ey[0] - (d - b)).abs() < 1e-14, "{tv:?}");
            // The decoded d is the shrink operator applied to t.
            let (sx, sy) = match tv {
                Tv::Isotropic => super::super::shrink::shrink2(t, t, 0.5),
                Tv::Anisotropic => (super::super::shrink::shrink(t, 0.5), super::super::shrink::shrink(t, 0.5)),
            };
            assert!((t - bx[0] - sx).abs() < 1e-14 && (t - by[0] - sy).abs() < 1e-14);
        }
    }

    /// Issue 7: on a 128² image of a 0/1 square with σ = 0.2 noise, TV
    /// lowers the RMS error to the clean image ≥ 3×, keeps the edge jump
    /// within 20 %, and the ROF energy decreases at every iteration.
    #[test]
    fn denoises_a_noisy_square() {
        let img = Synthetic::square(128, 64, 0.2, 7);
        let noisy_err = rms(&img.noisy, &img.clean);
        assert!((noisy_err - 0.2).abs() < 0.01, "noise RMS {noisy_err}");
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
            let p = params(method, 8.0, 1e-4);
            let mut energies = vec![rof_energy(&img.noisy.data, &img.noisy, p.mu, method)];
            let mut out = Field2::zeros(0, 0, 1.0);
            let report = denoise_observed(&img.noisy, &p, &mut TvWorkspace::default(), &mut out, &mut |it| {
                energies.push(rof_energy(it.f, &img.noisy, p.mu, method));
            })
            .unwrap();
            assert!(report.converged, "{method:?}: {report:?}");
            let err = rms(&out, &img.clean);
            let jump = img.edge_jump(&out);
            eprintln!(
                "{method:?}: {} iterations, RMS error {noisy_err:.4} -> {err:.4} ({:.1}x), edge jump {jump:.3}",
                report.iterations,
                noisy_err / err
            );
            assert!(noisy_err / err >= 3.0, "{method:?}: error only fell {noisy_err} -> {err}");
            assert!((jump - 1.0).abs() <= 0.2, "{method:?}: jump {jump}");
            // Monotone up to rounding of the energy sum (~1e-12 relative).
            for (k, w) in energies.windows(2).enumerate() {
                assert!(
                    w[1] <= w[0] * (1.0 + 1e-12),
                    "{method:?}: energy rose at iteration {}: {} -> {}",
                    k + 1,
                    w[0],
                    w[1]
                );
            }
        }
    }

    /// Larger μ keeps the (converged) result closer to the input.
    #[test]
    fn larger_mu_stays_closer_to_input() {
        let img = Synthetic::square(48, 24, 0.2, 3);
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
            let dist: Vec<f64> = [1.0, 3.0, 10.0, 30.0]
                .iter()
                .map(|&mu| rms(&denoise(&img.noisy, &params(method, mu, 1e-9)).unwrap().0, &img.noisy))
                .collect();
            eprintln!("{method:?}: RMS distance to input for mu = 1, 3, 10, 30: {dist:?}");
            assert!(dist.windows(2).all(|w| w[1] < w[0]), "{method:?}: {dist:?}");
        }
    }

    /// tol → 0 converges to a fixed point, and that fixed point is the ROF
    /// minimiser: results for tol = 1e-6, 1e-8, 1e-10 (RMS change) approach
    /// each other, every difference is within the sum of the two certified
    /// error bounds (duality gap), and the tol = 1e-10 result is certified
    /// within 2e-5 RMS of the exact minimiser.
    ///
    /// The issue's figure, "1e-6 vs 1e-8 differ by < 1e-5", is not asserted:
    /// split Bregman's change per iteration underestimates the distance to
    /// the limit by a factor 10²–10³ here (the tail converges slowly,
    /// especially for isotropic TV), so with an RMS rule the two results
    /// differ by ~7e-5 RMS (printed below; see the report).
    #[test]
    fn converges_to_a_fixed_point() {
        let img = Synthetic::square(64, 32, 0.2, 11);
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
            let runs: Vec<(Field2, TvReport)> = [1e-6, 1e-8, 1e-10]
                .iter()
                .map(|&tol| denoise(&img.noisy, &params(method, 8.0, tol)).unwrap())
                .collect();
            let bound = |k: usize| runs[k].1.error_bound.unwrap();
            let d01 = runs[0].0.rms_diff(&runs[1].0);
            let d12 = runs[1].0.rms_diff(&runs[2].0);
            eprintln!(
                "{method:?}: iterations {:?}; RMS |f(1e-6) - f(1e-8)| = {d01:.2e}, |f(1e-8) - f(1e-10)| = {d12:.2e}; bounds {:.2e} {:.2e} {:.2e}",
                runs.iter().map(|r| r.1.iterations).collect::<Vec<_>>(),
                bound(0),
                bound(1),
                bound(2)
            );
            assert!(runs.iter().all(|r| r.1.converged));
            assert!(d12 < d01 / 5.0, "{method:?}: {d01:e} {d12:e}");
            assert!(d01 <= bound(0) + bound(1) && d12 <= bound(1) + bound(2), "{method:?}: certificate violated");
            assert!(bound(0) > bound(1) && bound(1) > bound(2));
            assert!(bound(2) < 2e-5, "{method:?}: {}", bound(2));
        }
    }

    /// λ and the number of inner sweeps change the path, not the minimiser:
    /// runs with λ = 2μ, λ = μ and 3 inner sweeps all end within their
    /// certified bounds of each other, and the bounds are small.
    #[test]
    fn minimiser_is_independent_of_lambda_and_sweeps() {
        let img = Synthetic::square(40, 20, 0.2, 5);
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
            let base = params(method, 6.0, 1e-10);
            let (a, ra) = denoise(&img.noisy, &base).unwrap();
            let (b, rb) = denoise(&img.noisy, &TvParams { lambda: 6.0, ..base }).unwrap();
            let (c, rc) = denoise(&img.noisy, &TvParams { inner_sweeps: 3, ..base }).unwrap();
            let (ba, bb, bc) = (ra.error_bound.unwrap(), rb.error_bound.unwrap(), rc.error_bound.unwrap());
            assert!(ra.converged && rb.converged && rc.converged);
            assert!(ba.max(bb).max(bc) < 1e-4, "{method:?}: {ba:e} {bb:e} {bc:e}");
            assert!(a.rms_diff(&b) <= ba + bb && a.rms_diff(&c) <= ba + bc, "{method:?}");
        }
    }

    /// `target_error` stops the solve once the certificate meets it, and
    /// the intermediate certificates leave the iteration untouched: the
    /// result is bit-identical to a run capped at the same iteration count
    /// without a target.
    #[test]
    fn target_error_stops_without_disturbing_the_iteration() {
        let img = Synthetic::square(40, 20, 0.2, 4);
        for method in [TvMethod::Isotropic, TvMethod::Anisotropic] {
            for target in [1e-2, 1e-3, 1e-4] {
                let p = TvParams { target_error: Some(target), ..params(method, 6.0, 0.0) };
                let (u, r) = denoise(&img.noisy, &p).unwrap();
                assert!(r.converged && r.error_bound.unwrap() <= target, "{method:?} {target}: {r:?}");
                let capped = TvParams { target_error: None, max_iter: r.iterations, ..p };
                let (v, rv) = denoise(&img.noisy, &capped).unwrap();
                assert_eq!(u.data, v.data, "{method:?} {target}");
                assert_eq!(r.error_bound, rv.error_bound);
                assert!(!rv.converged);
            }
        }
    }

    /// The certified bound is never below the true distance to the
    /// minimiser (computed with a tightly converged anisotropic run, whose
    /// own bound is subtracted).
    #[test]
    fn error_bound_is_an_upper_bound() {
        let img = Synthetic::square(32, 16, 0.2, 9);
        let p = params(TvMethod::Anisotropic, 8.0, 1e-14);
        let (exact, re) = denoise(&img.noisy, &p).unwrap();
        for tol in [1e-2, 1e-3, 1e-4, 1e-6] {
            let (u, r) = denoise(&img.noisy, &TvParams { tol, ..p }).unwrap();
            let err = u.rms_diff(&exact);
            assert!(
                err <= r.error_bound.unwrap() + re.error_bound.unwrap(),
                "tol {tol}: {err:e} > {:?}",
                r.error_bound
            );
            assert!(err > 0.0);
        }
    }
}
