//! Quasi-steady nutrient and waste fields in biofilm + agar (paper eq. `cnb`
//! for `c_n` and its twin for `c_w`, with the time derivative dropped: "the
//! concentrations relax fast to stationary values").
//!
//! ```text
//! −div(D_n ∇c_n) + k̃_n c_n/(c_n + K_n) = 0,      −div(D_w ∇c_w) = k̃_w,
//! ```
//!
//! with `k̃ = k` at live tiles and 0 elsewhere. The domain is every agar tile
//! plus every occupied biofilm tile; empty tiles (air) are not in it, so the
//! biofilm–air and agar–air interfaces are no-flux, as are the plate's side
//! walls. The agar bottom touches a reservoir: `c_n = c_reservoir` and
//! `c_w = 0` there (waste is diluted into the reservoir; with no-flux
//! everywhere else it is the only sink, without which `c_w` has no steady
//! state). `D` is `D_biofilm` in the biofilm and `D_agar` in the agar; faces
//! between the two use the harmonic mean (flux continuity).
//!
//! Discretisation: cell-centred finite volumes on the tile grid (tile size
//! `a`), second order; a Dirichlet face sits half a tile from the tile centre.
//! Monod uptake is linearised by Newton's method, one multigrid V-cycle per
//! linearisation (inexact Newton–multigrid), iterates clamped at `c ≥ 0`
//! (the exact solution is non-negative; Monod is not defined below −K).
//!
//! Not modelled: transient diffusion, oxygen, autoinducers, reservoir-side
//! boundary layers, diffusion through air.

use super::colony::{CellState, Colony};
use super::multigrid::{Level, Multigrid};
use super::params::CellsParams;
use super::rows::{for_rows, for_rows2, for_rows3};
use rayon::prelude::*;

/// Outcome of one quasi-steady solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    /// V-cycles used.
    pub cycles: usize,
    /// Final RMS of the pointwise residual (concentration/time).
    pub residual: f64,
    /// True when the residual met the tolerance.
    pub converged: bool,
}

/// Monod rate `k c/(c+K)` and its derivative, for `c ≥ 0` (0 for `c ≤ 0`).
#[inline]
pub fn monod(c: f64, k: f64, kh: f64) -> (f64, f64) {
    if c <= 0.0 {
        // Below zero the uptake switches off; the one-sided derivative at 0 is k/K.
        return (0.0, if kh > 0.0 { k / kh } else { 0.0 });
    }
    let d = c + kh;
    (k * c / d, k * kh / (d * d))
}

/// Monod kinetics `k c/(c + K)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Monod {
    /// Maximal rate `k` (concentration/time).
    pub k: f64,
    /// Half-saturation `K` (concentration); 0 gives zeroth-order uptake.
    pub half_saturation: f64,
}

/// When a solve stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stop {
    /// Tile volume (the residual is divided by it: a pointwise rate).
    pub volume: f64,
    /// Absolute tolerance on the RMS pointwise residual (concentration/time).
    pub tol_abs: f64,
    /// Maximum V-cycles.
    pub max_cycles: usize,
}

/// Solves `A u + q_p · r(u_p) = g` with `r` the Monod rate, where `A` is the
/// operator set on `mg`'s fine level (mask, faces, Dirichlet sums; σ is
/// overwritten) and `q_p` the tile volume where uptake happens (0 elsewhere).
/// Starts from the fine level's `u`. Stops when the RMS of
/// `residual / volume` is below `tol_abs`, or after `max_cycles`.
pub fn solve_monod(mg: &mut Multigrid, g: &[f64], q: &[f64], kin: Monod, stop: Stop) -> SolveReport {
    let (k, kh) = (kin.k, kin.half_saturation);
    let Stop { volume, tol_abs, max_cycles } = stop;
    let mut cycles = 0;
    let parallel = mg.parallel;
    loop {
        {
            let Level { nx, nz, mask, u, sigma, f, .. } = mg.fine();
            let (sy, mask) = (*nx * *nz, &*mask);
            // Newton: q r(u) ≈ q r(c) + q r'(c)(u − c), at c = max(u, 0).
            for_rows3(u, sigma, f, sy, parallel, |j, u, sigma, f| {
                for t in 0..sy {
                    let p = j * sy + t;
                    if mask[p] {
                        let c = u[t].max(0.0);
                        u[t] = c;
                        let (r, dr) = monod(c, k, kh);
                        sigma[t] = q[p] * dr;
                        f[t] = g[p] + q[p] * (dr * c - r);
                    } else {
                        sigma[t] = 0.0;
                    }
                }
            });
        }
        mg.update_coarse_sigma();
        let res = mg.residual_rms(volume);
        if res <= tol_abs || cycles >= max_cycles || !res.is_finite() {
            return SolveReport { cycles, residual: res, converged: res <= tol_abs };
        }
        mg.vcycle_from_residual();
        cycles += 1;
    }
}

/// Solves the linear system already set on `mg`'s fine level (σ and `f`
/// included) by V-cycles from the current `u`, to `RMS(residual/volume) ≤ tol_abs`.
pub fn solve_linear(mg: &mut Multigrid, stop: Stop) -> SolveReport {
    let Stop { volume, tol_abs, max_cycles } = stop;
    let mut cycles = 0;
    loop {
        let res = mg.residual_rms(volume);
        if res <= tol_abs || cycles >= max_cycles || !res.is_finite() {
            return SolveReport { cycles, residual: res, converged: res <= tol_abs };
        }
        mg.vcycle_from_residual();
        cycles += 1;
    }
}

/// Flux balance of a quasi-steady field: what enters (or leaves) through the
/// reservoir against what the cells take up (or produce).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Balance {
    /// Flux through the agar bottom into the domain (amount/time).
    pub inflow: f64,
    /// Uptake by live cells (amount/time); for waste, minus the production.
    pub consumption: f64,
}

impl Balance {
    /// `(inflow − consumption)/|consumption|` (0 when nothing is consumed).
    pub fn relative_error(&self) -> f64 {
        if self.consumption == 0.0 { 0.0 } else { (self.inflow - self.consumption) / self.consumption.abs() }
    }
}

/// Nutrient and waste fields on the biofilm + agar grid, with their solvers.
#[derive(Clone, Debug)]
pub struct Chemistry {
    /// Columns in x.
    pub nx: usize,
    /// Columns in y.
    pub ny: usize,
    /// Agar layers.
    pub nz_agar: usize,
    /// Biofilm layers.
    pub nz: usize,
    /// Tile size.
    pub a: f64,
    /// Current reservoir concentration (changes when the reservoir depletes).
    pub c0: f64,
    /// Nutrient per domain tile, `p = (j·nx + i)·(nz_agar + nz) + kk`
    /// (`kk < nz_agar` agar). Outside the domain: the value of the topmost
    /// domain tile below (a warm start for tiles that become occupied).
    pub c_n: Vec<f64>,
    /// Waste, same layout.
    pub c_w: Vec<f64>,
    /// Tile volume where uptake/production happens (live tiles), else 0.
    pub q: Vec<f64>,
    /// Dirichlet right-hand side of the nutrient problem.
    g_n: Vec<f64>,
    mg_n: Multigrid,
    mg_w: Multigrid,
    /// Last nutrient solve.
    pub report_n: SolveReport,
    /// Last waste solve.
    pub report_w: SolveReport,
}

impl Chemistry {
    /// Fields for `p`'s grid, filled with the reservoir values.
    pub fn new(p: &CellsParams) -> Self {
        let nzt = p.nz_agar + p.nz;
        let n = p.nx * p.ny * nzt;
        let mut mg_n = Multigrid::new(p.nx, p.ny, nzt, p.smooth, p.smooth);
        let mut mg_w = Multigrid::new(p.nx, p.ny, nzt, p.smooth, p.smooth);
        // The reservoir face, half a tile below each bottom tile centre.
        for (mg, d_agar) in [(&mut mg_n, p.d_n_agar), (&mut mg_w, p.d_w_agar)] {
            for col in mg.fine().bz.chunks_exact_mut(nzt) {
                col[0] = 2.0 * d_agar * p.a;
            }
        }
        Self {
            nx: p.nx,
            ny: p.ny,
            nz_agar: p.nz_agar,
            nz: p.nz,
            a: p.a,
            c0: p.c_reservoir,
            c_n: vec![p.c_reservoir; n],
            c_w: vec![0.0; n],
            q: vec![0.0; n],
            g_n: vec![0.0; n],
            mg_n,
            mg_w,
            report_n: SolveReport::default(),
            report_w: SolveReport::default(),
        }
    }

    /// Tiles per column (agar + biofilm).
    pub fn nzt(&self) -> usize {
        self.nz_agar + self.nz
    }

    /// Domain index of biofilm tile `b` of the colony.
    #[inline]
    pub fn domain_index(&self, b: usize) -> usize {
        (b / self.nz) * self.nzt() + self.nz_agar + b % self.nz
    }

    /// Sets masks and coefficients of both problems from the colony (the
    /// reservoir faces `bz` and the zero side sums `bxy` are set once, in
    /// [`Chemistry::new`]; σ by the solves).
    pub fn set_geometry(&mut self, colony: &Colony, p: &CellsParams) {
        let a = self.a;
        let nzt = self.nzt();
        let (nx, nza) = (self.nx, self.nz_agar);
        let sy = nx * nzt;
        let parallel = self.mg_n.parallel;
        // The domain (agar and occupied tiles) and the uptake volume (where a cell lives).
        let v = a * a * a;
        for_rows2(&mut self.mg_n.levels[0].mask, &mut self.q, sy, parallel, |j, mask, q| {
            for i in 0..nx {
                let column = &colony.state[colony.idx(i, j, 0)..][..nzt - nza];
                let (m, q) = (&mut mask[i * nzt..(i + 1) * nzt], &mut q[i * nzt..(i + 1) * nzt]);
                m[..nza].fill(true);
                q[..nza].fill(0.0);
                for (k, s) in column.iter().enumerate() {
                    m[nza + k] = s.occupied();
                    q[nza + k] = if *s == CellState::Alive { v } else { 0.0 };
                }
            }
        });
        let (mask_n, mask_w) = (&self.mg_n.levels[0].mask, &mut self.mg_w.levels[0].mask);
        mask_w.copy_from_slice(mask_n);
        for (mg, d_bio, d_agar) in
            [(&mut self.mg_n, p.d_n_biofilm, p.d_n_agar), (&mut self.mg_w, p.d_w_biofilm, p.d_w_agar)]
        {
            let Level { ny, mask, cx, cy, cz, .. } = mg.fine();
            let (ny, mask) = (*ny, &*mask);
            let dcoef = |kk: usize| if kk < nza { d_agar } else { d_bio };
            // Face between tiles with D1, D2 a tile apart: harmonic mean · area/distance = · a.
            let face = |d1: f64, d2: f64| 2.0 * d1 * d2 / (d1 + d2) * a;
            for_rows3(cx, cy, cz, sy, parallel, |j, cx, cy, cz| {
                for i in 0..nx {
                    for kk in 0..nzt {
                        let (q, pp) = (i * nzt + kk, j * sy + i * nzt + kk);
                        let m = mask[pp];
                        let d = dcoef(kk);
                        cx[q] = if m && i + 1 < nx && mask[pp + nzt] { face(d, d) } else { 0.0 };
                        cy[q] = if m && j + 1 < ny && mask[pp + sy] { face(d, d) } else { 0.0 };
                        cz[q] = if m && kk + 1 < nzt && mask[pp + 1] { face(d, dcoef(kk + 1)) } else { 0.0 };
                    }
                }
            });
            mg.build_coarse();
        }
    }

    /// Quasi-steady nutrient solve, warm-started from the stored field.
    pub fn solve_nutrient(&mut self, p: &CellsParams) -> SolveReport {
        let v = self.a.powi(3);
        {
            let (c0, parallel) = (self.c0, self.mg_n.parallel);
            let Level { nx, nz, mask, bz, u, .. } = self.mg_n.fine();
            let (sy, c_n) = (*nx * *nz, &self.c_n);
            for_rows2(&mut self.g_n, u, sy, parallel, |j, g, u| {
                for t in 0..sy {
                    let p = j * sy + t;
                    g[t] = bz[p] * c0;
                    u[t] = if mask[p] { c_n[p] } else { 0.0 };
                }
            });
        }
        let scale = if p.k_n > 0.0 { p.k_n } else { 1.0 };
        let kin = Monod { k: p.k_n, half_saturation: p.half_saturation };
        let stop = Stop { volume: v, tol_abs: p.tol * scale, max_cycles: p.max_cycles };
        let rep = solve_monod(&mut self.mg_n, &self.g_n, &self.q, kin, stop);
        let l = &self.mg_n.levels[0];
        store_extrapolated(&l.u, &l.mask, self.nzt(), &mut self.c_n, self.mg_n.parallel);
        self.report_n = rep;
        rep
    }

    /// Quasi-steady waste solve, warm-started from the stored field.
    pub fn solve_waste(&mut self, p: &CellsParams) -> SolveReport {
        let v = self.a.powi(3);
        {
            let (k_w, parallel) = (p.k_w, self.mg_w.parallel);
            let Level { nx, nz, mask, f, sigma, u, .. } = self.mg_w.fine();
            let (sy, q, c_w) = (*nx * *nz, &self.q, &self.c_w);
            for_rows3(f, sigma, u, sy, parallel, |j, f, sigma, u| {
                for t in 0..sy {
                    let p = j * sy + t;
                    f[t] = q[p] * k_w;
                    sigma[t] = 0.0;
                    u[t] = if mask[p] { c_w[p] } else { 0.0 };
                }
            });
        }
        self.mg_w.update_coarse_sigma();
        let scale = if p.k_w > 0.0 { p.k_w } else { 1.0 };
        let rep = solve_linear(&mut self.mg_w, Stop { volume: v, tol_abs: p.tol * scale, max_cycles: p.max_cycles });
        let l = &self.mg_w.levels[0];
        store_extrapolated(&l.u, &l.mask, self.nzt(), &mut self.c_w, self.mg_w.parallel);
        self.report_w = rep;
        rep
    }

    /// Nutrient flux balance (the "flux in = uptake" conservation check).
    pub fn nutrient_balance(&self, p: &CellsParams) -> Balance {
        let l = &self.mg_n.levels[0];
        let mut b = Balance::default();
        for pp in 0..l.len() {
            if l.mask[pp] {
                b.inflow += l.bz[pp] * (self.c0 - self.c_n[pp]);
                b.consumption += self.q[pp] * monod(self.c_n[pp], p.k_n, p.half_saturation).0;
            }
        }
        b
    }

    /// Waste flux balance: outflow to the reservoir against production
    /// (reported as `inflow = −outflow`, `consumption = −production`).
    pub fn waste_balance(&self, p: &CellsParams) -> Balance {
        let l = &self.mg_w.levels[0];
        let mut b = Balance::default();
        for pp in 0..l.len() {
            if l.mask[pp] {
                b.inflow -= l.bz[pp] * self.c_w[pp];
                b.consumption -= self.q[pp] * p.k_w;
            }
        }
        b
    }

    /// First non-finite value of either field inside the domain, as
    /// `(quantity, i, j, kk)`.
    pub fn first_non_finite(&self) -> Option<(&'static str, usize, usize, usize)> {
        let nzt = self.nzt();
        let sy = self.nx * nzt;
        let bad = |x: &f64| !x.is_finite();
        for (name, v) in [("c_n", &self.c_n), ("c_w", &self.c_w)] {
            // Rows in parallel (the first bad row wins), then the tile within it.
            let row = v.par_chunks(sy).position_first(|r| r.iter().any(bad));
            if let Some(pp) = row.and_then(|j| v[j * sy..].iter().position(bad).map(|t| j * sy + t)) {
                let col = pp / nzt;
                return Some((name, col % self.nx, col / self.nx, pp % nzt));
            }
        }
        None
    }

    /// The nutrient multigrid (for tests and studies).
    pub fn nutrient_solver(&mut self) -> &mut Multigrid {
        &mut self.mg_n
    }

    /// The waste multigrid (for tests and studies).
    pub fn waste_solver(&mut self) -> &mut Multigrid {
        &mut self.mg_w
    }
}

/// Copies `u` into `out` inside the mask and fills each column above its
/// domain with the last domain value below (constant extrapolation upwards).
fn store_extrapolated(u: &[f64], mask: &[bool], nzt: usize, out: &mut [f64], parallel: bool) {
    for_rows(out, nzt, parallel, |col, oc| {
        let (uc, mc) = (&u[col * nzt..(col + 1) * nzt], &mask[col * nzt..(col + 1) * nzt]);
        let mut last = uc[0];
        for k in 0..nzt {
            if mc[k] {
                last = uc[k];
            }
            oc[k] = last;
        }
    });
}
