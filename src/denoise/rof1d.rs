//! The paper's split-Bregman algorithm on a relabelled field (paper §3.3,
//! the bulleted algorithm after "relabeling to transform it into a 1D
//! vector").
//!
//! The field is read as one vector `v` of length `M = nx·ny` in [`Field2`]'s
//! row-major order (x fastest; the paper does not say which order) and the
//! 1D ROF functional
//!
//! ```text
//! E(v) = Σ_{j=1}^{M−1} |v_{j+1} − v_j| + μ/2 Σ_{j=1}^{M} (v_j − g_j)²
//! ```
//!
//! is minimised by the paper's iteration (1-based `j` as in the paper):
//! - `f^(0) = g, d^(0) = 0, b^(0) = 0`;
//! - `f_j ← λ/(μ+2λ) (f_{j+1} + f_{j−1} − (d_j − d_{j−1}) + (b_j − b_{j−1})) + μ/(μ+2λ) g_j`,
//!   `j = 1, …, M`;
//! - `∇f_j = f_{j+1} − f_j`, `d ← shrink(b + ∇f, 1/λ)`, `b ← b + ∇f − d`;
//! - until `‖f^k − f^{k−1}‖ < tol` (RMS, as everywhere in this module).
//!
//! # What the relabelling does
//! The chain `v` joins the last pixel of row `r`, `(nx−1, r)`, to the first
//! pixel of row `r+1`, `(0, r+1)`: the term `|f_{0,r+1} − f_{nx−1,r}|` couples
//! pixels on opposite sides of the domain, and there is no vertical
//! coupling at all (`(i, r)` and `(i, r+1)` are `nx` apart in the chain).
//! The result is therefore a row-wise 1D TV filter with spurious
//! wrap-around terms; use [`super::TvMethod::Isotropic`] or
//! [`super::TvMethod::Anisotropic`] for genuine 2D TV.
//!
//! # Boundary treatment at `j = 1` and `j = M`
//! Reflective ghost values `f_0 = f_1`, `f_{M+1} = f_M` (current values),
//! `d_0 = b_0 = 0`, and no difference out of the end, `∇f_M = 0`, hence
//! `d_M = b_M = 0` for ever. Substituting the ghost, the update at `j = 1`
//! reads `(μ+2λ) f_1 = λ(f_2 + f_1 − d_1 + b_1) + μ g_1`, whose fixed point is
//! the Neumann equation `(μ+λ) f_1 = λ(f_2 − d_1 + b_1) + μ g_1`; likewise at
//! `j = M`. The fixed point is the exact minimiser of `E` above.
//!
//! # Gauss–Seidel or Jacobi?
//! The text says the f-update is "evaluated with a Gauss–Seidel method",
//! but the bullet writes `f^(k+1) = G^(k)` with `f^(k)` on both sides,
//! literally a Jacobi sweep. Both are implemented ([`Sweep`]); the
//! [`super::denoise`] entry uses Gauss–Seidel, as the text says. Both have
//! the same fixed point (the minimiser of `E`), but the Jacobi reading is
//! unstable for λ > μ/2 (so at G–O's λ = 2μ). Where the shrinkage returns
//! `d = 0` (the flat parts of the minimiser), one outer iteration is
//! linear in `(f, β)`, `β_j = b_j − b_{j−1}`. For the mode `e^{iθj}`, with
//! `r = λ/(μ+2λ)`, `c = cos θ` and `s = 2 − 2c`, its matrix is
//! `[[2rc, r], [−2rcs, 1 − rs]]`, with characteristic polynomial
//! `x² − (1 + 2rc − rs) x + 2rc`. Its value at `x = −1`, `2 + 6rc − 2r`, is
//! negative for the checkerboard mode (`c = −1`) when `r > 1/4`, i.e.
//! `λ > μ/2`: there is then an eigenvalue below −1. (Where
//! `|b + ∇f| > 1/λ`, `b` is frozen and `f` contracts by `2r < 1`.) On
//! random vectors the Jacobi reading converges below μ/2 and oscillates
//! for good from 0.55μ–0.7μ on, depending on the vector: a finite flat run
//! has a slightly higher threshold than the infinite chain (test
//! `literal_jacobi_reading_oscillates_above_half_mu`). A hand-picked vector
//! with short flat runs can still converge above it, as the fixture `G`
//! does at λ = μ. Gauss–Seidel converged in every case tried.

use super::energy::{gap_error_bound, rof_dual_energy, rof_energy};
use super::shrink::shrink;
use super::{Iterate, TvMethod, TvParams, TvReport};
use crate::field::Field2;

/// How the f-update sweeps the vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sweep {
    /// In place, `j` increasing: `f_{j−1}` is already the new value (the text).
    GaussSeidel,
    /// All `f_j` from the previous values (the bullet read literally).
    Jacobi,
}

/// Workspace of the 1D solver.
#[derive(Clone, Debug, Default)]
pub struct Rof1d {
    d: Vec<f64>,
    b: Vec<f64>,
    /// `f` at the start of the outer iteration.
    f_start: Vec<f64>,
    /// `f` at the start of a Jacobi sweep.
    f_src: Vec<f64>,
}

impl Rof1d {
    /// Runs the paper's iteration on `g` (module docs), writing into `f`.
    /// Parameters are assumed valid; `p.method` is ignored.
    pub fn solve(
        &mut self,
        g: &[f64],
        sweep: Sweep,
        p: &TvParams,
        f: &mut [f64],
        observer: &mut dyn FnMut(&Iterate<'_>),
    ) -> TvReport {
        let m = g.len();
        assert_eq!(f.len(), m, "rof1d: output length");
        f.copy_from_slice(g);
        if m == 0 {
            return TvReport { iterations: 0, final_change: 0.0, converged: true, error_bound: Some(0.0) };
        }
        for v in [&mut self.d, &mut self.b, &mut self.f_start, &mut self.f_src] {
            v.clear();
            v.resize(m, 0.0);
        }
        let (mu, lam) = (p.mu, p.lambda);
        let mut report = TvReport { iterations: 0, final_change: f64::INFINITY, converged: false, error_bound: None };
        for k in 1..=p.max_iter {
            self.f_start.copy_from_slice(f);
            for _ in 0..p.inner_sweeps {
                match sweep {
                    Sweep::GaussSeidel => f_sweep_gauss_seidel(f, g, &self.d, &self.b, mu, lam),
                    Sweep::Jacobi => {
                        self.f_src.copy_from_slice(f);
                        f_sweep_jacobi(f, &self.f_src, g, &self.d, &self.b, mu, lam);
                    }
                }
            }
            update_d_b(f, &mut self.d, &mut self.b, 1.0 / lam);
            let change = super::rms_diff(f, &self.f_start);
            report = TvReport { iterations: k, final_change: change, converged: change < p.tol, error_bound: None };
            if !change.is_finite() {
                return report;
            }
            observer(&Iterate { iteration: k, change, f });
            if report.converged {
                break;
            }
        }
        report.error_bound = Some(self.certify(f, g, mu, lam));
        report
    }

    /// Certified RMS distance to the exact minimiser from the duality gap
    /// with `p = λ b` (`|b| ≤ 1/λ` by the shrinkage; see
    /// [`crate::denoise::energy`]). Overwrites `b`.
    fn certify(&mut self, f: &[f64], g: &[f64], mu: f64, lam: f64) -> f64 {
        for b in &mut self.b {
            *b *= lam;
        }
        let obs = Field2 { nx: g.len(), ny: 1, dx: 1.0, data: g.to_vec() };
        let primal = rof_energy(f, &obs, mu, TvMethod::Paper1d);
        let dual = rof_dual_energy(&self.b, &[], &obs, mu, TvMethod::Paper1d);
        gap_error_bound(primal, dual, mu, f.len())
    }
}

#[cfg(test)]
impl Rof1d {
    pub(crate) fn buffer_addresses(&self) -> Vec<usize> {
        [&self.d, &self.b, &self.f_start, &self.f_src].iter().map(|v| v.as_ptr() as usize).collect()
    }
}

/// The paper's `G_j` (§3.3): `λ/(μ+2λ)(f_{j+1} + f_{j−1} − (d_j − d_{j−1}) +
/// (b_j − b_{j−1})) + μ/(μ+2λ) g_j`.
#[inline]
#[allow(clippy::too_many_arguments)]
fn g_update(
    mu: f64,
    lam: f64,
    f_prev: f64,
    f_next: f64,
    d_j: f64,
    d_prev: f64,
    b_j: f64,
    b_prev: f64,
    g_j: f64,
) -> f64 {
    let denom = mu + 2.0 * lam;
    lam / denom * (f_next + f_prev - (d_j - d_prev) + (b_j - b_prev)) + mu / denom * g_j
}

/// One in-place sweep, `j` increasing, reflective ghosts (module docs).
fn f_sweep_gauss_seidel(f: &mut [f64], g: &[f64], d: &[f64], b: &[f64], mu: f64, lam: f64) {
    let m = f.len();
    for j in 0..m {
        let f_prev = if j > 0 { f[j - 1] } else { f[0] };
        let f_next = if j + 1 < m { f[j + 1] } else { f[j] };
        let (d_prev, b_prev) = if j > 0 { (d[j - 1], b[j - 1]) } else { (0.0, 0.0) };
        f[j] = g_update(mu, lam, f_prev, f_next, d[j], d_prev, b[j], b_prev, g[j]);
    }
}

/// One sweep from the previous values `src` (the bullet read literally).
fn f_sweep_jacobi(f: &mut [f64], src: &[f64], g: &[f64], d: &[f64], b: &[f64], mu: f64, lam: f64) {
    let m = f.len();
    for j in 0..m {
        let f_prev = if j > 0 { src[j - 1] } else { src[0] };
        let f_next = if j + 1 < m { src[j + 1] } else { src[j] };
        let (d_prev, b_prev) = if j > 0 { (d[j - 1], b[j - 1]) } else { (0.0, 0.0) };
        f[j] = g_update(mu, lam, f_prev, f_next, d[j], d_prev, b[j], b_prev, g[j]);
    }
}

/// `d = shrink(b + ∇f, 1/λ)`, `b = b + ∇f − d` with `∇f_M = 0` (paper §3.3).
fn update_d_b(f: &[f64], d: &mut [f64], b: &mut [f64], gamma: f64) {
    let m = f.len();
    for j in 0..m - 1 {
        let grad = f[j + 1] - f[j];
        d[j] = shrink(b[j] + grad, gamma);
        b[j] += grad - d[j];
    }
    // No difference out of the end: d_M = shrink(b_M + 0) stays 0 with b_M = 0.
    d[m - 1] = 0.0;
    b[m - 1] = 0.0;
}

#[cfg(test)]
mod tests {
    use super::super::denoise;
    use super::super::energy::total_variation;
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Exact minimiser of the 1D ROF functional `Σ|v_{k+1} − v_k| + μ/2 ‖v − g‖²`
    /// by its dual: `v = g − Dᵀp/μ` where `p ∈ [−1, 1]^{M−1}` minimises the
    /// strictly convex box-constrained quadratic `½ pᵀ(DDᵀ)p − μ pᵀDg`
    /// (`D` the forward difference, `DDᵀ = tridiag(−1, 2, −1)`).
    ///
    /// Why this is the true minimiser: the KKT conditions of a convex QP are
    /// necessary and sufficient, and the dual optimum is unique (`DDᵀ ≻ 0`);
    /// we enumerate every pattern (free, at −1, at +1) of the `M − 1`
    /// constraints, solve the free block densely (nalgebra LU) and keep the
    /// pattern that satisfies all KKT conditions. By minimax duality the
    /// primal minimiser (unique: the fidelity is strictly convex) is
    /// `g − Dᵀp*/μ`. Exact up to the dense solve's rounding (~1e-15 here).
    fn exact_rof1d(g: &[f64], mu: f64) -> Vec<f64> {
        let m = g.len();
        let n = m - 1;
        let q = DMatrix::from_fn(n, n, |a, b| match a.abs_diff(b) {
            0 => 2.0,
            1 => -1.0,
            _ => 0.0,
        });
        let c = DVector::from_fn(n, |k, _| mu * (g[k + 1] - g[k]));
        let mut found: Option<DVector<f64>> = None;
        for code in 0..3usize.pow(n as u32) {
            // Pattern per constraint: 0 free, 1 at −1, 2 at +1.
            let pattern: Vec<usize> = (0..n).map(|k| code / 3usize.pow(k as u32) % 3).collect();
            let free: Vec<usize> = (0..n).filter(|&k| pattern[k] == 0).collect();
            let mut p = DVector::from_fn(n, |k, _| [0.0, -1.0, 1.0][pattern[k]]);
            if !free.is_empty() {
                let qff = DMatrix::from_fn(free.len(), free.len(), |a, b| q[(free[a], free[b])]);
                let rhs = DVector::from_fn(free.len(), |a, _| {
                    let k = free[a];
                    c[k] - (0..n).filter(|l| pattern[*l] != 0).map(|l| q[(k, l)] * p[l]).sum::<f64>()
                });
                let Some(sol) = qff.lu().solve(&rhs) else { continue };
                for (a, &k) in free.iter().enumerate() {
                    p[k] = sol[a];
                }
            }
            let r = &q * &p - &c;
            let tol = 1e-12;
            let ok = (0..n).all(|k| match pattern[k] {
                0 => p[k].abs() <= 1.0 + tol,
                1 => r[k] >= -tol,
                _ => r[k] <= tol,
            });
            if ok {
                found = Some(p);
                break;
            }
        }
        let p = found.expect("a convex QP has a KKT point");
        (0..m)
            .map(|j| {
                let left = if j > 0 { p[j - 1] } else { 0.0 };
                let right = if j < n { p[j] } else { 0.0 };
                g[j] - (left - right) / mu
            })
            .collect()
    }

    fn energy_1d(v: &[f64], g: &[f64], mu: f64) -> f64 {
        let fid: f64 = v.iter().zip(g).map(|(a, b)| (a - b) * (a - b)).sum();
        total_variation(v, v.len(), 1, TvMethod::Paper1d) + 0.5 * mu * fid
    }

    /// Noisy plateaus 0, 2, 0.5 with a small dip: at μ = 2 some differences are
    /// flattened (free dual variables) and some jumps survive (bound ones).
    const G: [f64; 9] = [0.1, -0.2, 0.05, 2.1, 1.8, 2.3, 0.4, 0.7, 0.45];
    const MU: f64 = 2.0;

    #[test]
    fn reference_is_the_minimiser() {
        let v = exact_rof1d(&G, MU);
        let e = energy_1d(&v, &G, MU);
        // Sanity of the reference itself: no coordinate or random move lowers E.
        for k in 0..G.len() {
            for h in [1e-6, -1e-6, 1e-3, -1e-3] {
                let mut w = v.clone();
                w[k] += h;
                assert!(energy_1d(&w, &G, MU) >= e - 1e-13, "coordinate {k}, step {h}");
            }
        }
        // It is not trivial: some jumps are removed and some kept.
        let jumps: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        assert!(jumps.iter().any(|&j| j < 1e-12) && jumps.iter().any(|&j| j > 0.5), "{jumps:?}");
    }

    /// The paper's iteration converges to the exact minimiser: Gauss–Seidel
    /// (the text) for λ = 2μ and λ = μ/2, Jacobi (the bullet read literally)
    /// for λ = μ/2 and, on this hand-picked vector, λ = μ (on random vectors
    /// it fails above μ/2, see `literal_jacobi_reading_oscillates_above_half_mu`).
    /// Tolerance 1e-9: the iteration is stopped at an RMS change of 1e-13.
    #[test]
    fn paper_iteration_reaches_the_exact_minimiser() {
        let exact = exact_rof1d(&G, MU);
        for (sweep, lambdas) in [(Sweep::GaussSeidel, [2.0 * MU, 0.5 * MU]), (Sweep::Jacobi, [MU, 0.5 * MU])] {
            for lambda in lambdas {
                let p = TvParams {
                    method: TvMethod::Paper1d,
                    mu: MU,
                    lambda,
                    tol: 1e-13,
                    max_iter: 1_000_000,
                    inner_sweeps: 1,
                    ..TvParams::default()
                };
                let mut f = vec![0.0; G.len()];
                let report = Rof1d::default().solve(&G, sweep, &p, &mut f, &mut |_| {});
                assert!(report.converged, "{sweep:?}, λ = {lambda}: {report:?}");
                let err = f.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                eprintln!("{sweep:?}, λ = {lambda}: {} iterations, max error {err:.1e}", report.iterations);
                assert!(err < 1e-9, "{sweep:?}, λ = {lambda}: max error {err}");
                let bound = report.error_bound.unwrap();
                assert!(bound < 1e-6 && bound >= rms_of(&f, &exact), "{sweep:?}, λ = {lambda}: bound {bound}");
            }
        }
    }

    fn rms_of(a: &[f64], b: &[f64]) -> f64 {
        (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
    }

    /// A finding, not a wish: read literally as a Jacobi sweep, the bullet
    /// algorithm has the threshold λ = μ/2 of the linearised iteration
    /// (module docs). On random vectors (64 entries uniform in [−1, 1], μ =
    /// 2, six seeds) it converges to the minimiser at λ = 0.3μ, 0.45μ and
    /// 0.48μ and settles into a cycle with an RMS change that does not
    /// decay at λ = 0.7μ, μ and 2μ (G–O's λ = 2μ), while Gauss–Seidel
    /// converges at every λ. Between μ/2 and 0.7μ the outcome depends on the
    /// vector (a scan: the first failure at 0.55μ to 0.7μ by seed), since
    /// the flat runs of the minimiser are finite and a finite run's
    /// threshold lies a little above the infinite chain's μ/2. The
    /// reference is the Gauss–Seidel solution, certified by its duality-gap
    /// bound.
    #[test]
    fn literal_jacobi_reading_oscillates_above_half_mu() {
        use rand::{Rng, SeedableRng};
        let run = |g: &[f64], sweep: Sweep, lambda: f64, max_iter: usize| {
            let p = TvParams {
                method: TvMethod::Paper1d,
                mu: MU,
                lambda,
                tol: 1e-13,
                max_iter,
                inner_sweeps: 1,
                ..TvParams::default()
            };
            let mut changes = Vec::new();
            let mut f = vec![0.0; g.len()];
            let report = Rof1d::default().solve(g, sweep, &p, &mut f, &mut |it| changes.push(it.change));
            (f, report, changes)
        };
        for seed in 0..6 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let g: Vec<f64> = (0..64).map(|_| rng.random_range(-1.0..1.0)).collect();
            let (exact, rep, _) = run(&g, Sweep::GaussSeidel, 2.0 * MU, 1_000_000);
            let bound = rep.error_bound.unwrap();
            assert!(rep.converged && bound < 1e-6, "seed {seed}: reference {rep:?}");
            for factor in [0.3, 0.45, 0.48, 0.7, 1.0, 2.0] {
                let lambda = factor * MU;
                let (gs, rep_gs, _) = run(&g, Sweep::GaussSeidel, lambda, 1_000_000);
                assert!(rep_gs.converged && rms_of(&gs, &exact) < 1e-6, "seed {seed}, λ = {factor}μ, Gauss–Seidel");
                let (f, rep, changes) = run(&g, Sweep::Jacobi, lambda, 100_000);
                let err = rms_of(&f, &exact);
                eprintln!(
                    "seed {seed}, λ = {factor}μ: Jacobi {} iterations, converged {}, RMS error {err:.1e}, last change {:.1e}",
                    rep.iterations, rep.converged, rep.final_change
                );
                if factor < 0.5 {
                    assert!(rep.converged && err < 1e-6, "seed {seed}, λ = {factor}μ: {rep:?}, error {err:e}");
                } else {
                    assert!(!rep.converged, "seed {seed}, λ = {factor}μ: {rep:?}");
                    let tail = &changes[changes.len() - 100..];
                    assert!(
                        tail.iter().all(|&c| c > 1e-6),
                        "seed {seed}, λ = {factor}μ: the change decays {:?}",
                        &tail[..4]
                    );
                    assert!(err > 1e-4, "seed {seed}, λ = {factor}μ: error {err:e}");
                }
            }
        }
    }

    /// Paper_1d on one row equals the 2D solvers on a 1×M field (same functional).
    #[test]
    fn one_row_matches_the_2d_solver() {
        let f = Field2 { nx: G.len(), ny: 1, dx: 1.0, data: G.to_vec() };
        let base = TvParams { mu: MU, lambda: 2.0 * MU, tol: 1e-12, max_iter: 1_000_000, ..Default::default() };
        let (a, _) = denoise(&f, &TvParams { method: TvMethod::Paper1d, ..base }).unwrap();
        let (b, _) = denoise(&f, &TvParams { method: TvMethod::Anisotropic, ..base }).unwrap();
        let (c, _) = denoise(&f, &TvParams { method: TvMethod::Isotropic, ..base }).unwrap();
        assert!(a.rms_diff(&b) < 1e-9 && a.rms_diff(&c) < 1e-9);
    }

    /// The relabelling couples the end of a row with the start of the next:
    /// rows 0 and 5 (each constant, so each row alone is already optimal)
    /// become one chain with a step of 5 between two plateaus of length 4;
    /// the exact 1D minimiser moves each plateau by 1/(μ·4) towards the other.
    #[test]
    fn relabelling_couples_row_ends() {
        let f = Field2::from_fn(4, 2, 1.0, |_, j| 5.0 * j as f64);
        let p = TvParams {
            method: TvMethod::Paper1d,
            mu: 1.0,
            lambda: 2.0,
            tol: 1e-13,
            max_iter: 1_000_000,
            inner_sweeps: 1,
            ..TvParams::default()
        };
        let (u, _) = denoise(&f, &p).unwrap();
        for i in 0..4 {
            assert!((u.get(i, 0) - 0.25).abs() < 1e-10 && (u.get(i, 1) - 4.75).abs() < 1e-10, "{:?}", u.data);
        }
    }

    /// Split Bregman is not a descent method (it is ADMM): the ROF energy
    /// of its iterates converges to the minimum but need not decrease at
    /// every step. On this vector (Gauss–Seidel, λ = 2μ) it rises at
    /// iteration 11 (3.4325 → 3.4493); the 2D test image of
    /// `split_bregman::tests::denoises_a_noisy_square` happens to decrease
    /// monotonically. Asserted so that nobody relies on monotonicity.
    #[test]
    fn energy_converges_but_is_not_monotone() {
        let p = TvParams {
            method: TvMethod::Paper1d,
            mu: MU,
            lambda: 2.0 * MU,
            tol: 1e-12,
            max_iter: 10_000,
            inner_sweeps: 1,
            ..TvParams::default()
        };
        let mut e = vec![energy_1d(&G, &G, MU)];
        let mut f = vec![0.0; G.len()];
        Rof1d::default().solve(&G, Sweep::GaussSeidel, &p, &mut f, &mut |it| e.push(energy_1d(it.f, &G, MU)));
        let e_min = energy_1d(&exact_rof1d(&G, MU), &G, MU);
        assert!((e[e.len() - 1] - e_min).abs() < 1e-10, "{} vs {e_min}", e[e.len() - 1]);
        assert!(e.iter().all(|&v| v >= e_min - 1e-12), "no iterate is below the minimum");
        assert!(e.windows(2).any(|w| w[1] > w[0] + 1e-3), "{e:?}");
    }

    /// More inner sweeps do not change the fixed point.
    #[test]
    fn inner_sweeps_keep_the_fixed_point() {
        let exact = exact_rof1d(&G, MU);
        let p = TvParams {
            method: TvMethod::Paper1d,
            mu: MU,
            lambda: 2.0 * MU,
            tol: 1e-13,
            max_iter: 1_000_000,
            inner_sweeps: 4,
            ..TvParams::default()
        };
        for sweep in [Sweep::GaussSeidel, Sweep::Jacobi] {
            let mut f = vec![0.0; G.len()];
            Rof1d::default().solve(&G, sweep, &p, &mut f, &mut |_| {});
            let err = f.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(err < 1e-9, "{sweep:?}: {err}");
        }
    }
}
