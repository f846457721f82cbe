//! Geometric multigrid for the cell-centred finite-volume operator
//!
//! ```text
//! (A u)_p = Σ_faces c_f (u_p − u_q) + (b_xy,p + b_z,p) u_p + σ_p u_p = f_p
//! ```
//!
//! on a masked `nx × ny × nz` box: the discrete form of `−div(D ∇u) + σ u = f`
//! (paper eq. `cnb`, quasi-steady), integrated over each tile. `c_f` is the
//! face coefficient `D_f · area / distance`, `b` collects Dirichlet faces
//! (coefficient `D · area / (half distance)`), `σ_p` is the linearised
//! reaction integrated over the tile. Tiles outside the mask are not unknowns;
//! faces towards them carry no flux (the no-flux air interface).
//!
//! # Why semi-coarsening with z-line relaxation
//! Biofilm plus agar is a thin slab (`nz` ≪ `nx, ny`). Coarsening x and y only
//! keeps every level `nz` tiles thick; once the in-plane spacing exceeds the
//! vertical one, the vertical couplings dominate and pointwise smoothing
//! stalls. Each column is therefore relaxed as a whole (a tridiagonal solve,
//! Thomas algorithm), the columns visited in red–black (checkerboard) order:
//! red–black Gauss–Seidel with z-lines as the "points". This is the standard
//! robust pairing for thin domains (Trottenberg, Oosterlee & Schüller,
//! *Multigrid*, 2001, §5.1–5.2: line relaxation in the strong direction,
//! coarsening in the others).
//!
//! # Transfers and coarse operators
//! Restriction sums the residuals of the (up to) four children (the
//! finite-volume residual is an integral). Prolongation is cell-centred
//! bilinear (weights 9/16, 3/16, 3/16, 1/16); a neighbour outside the mask or
//! the box is replaced by the parent value (a reflecting, no-flux
//! extrapolation). Orders 1 + 2 > 2 satisfy the usual transfer-order rule for a
//! second-order operator (Trottenberg et al. §2.8.2). Coarse operators are
//! rediscretised from the fine coefficients: an x (or y) face of a coarse tile
//! gets half the sum of the fine faces it covers (two faces of area `h·h_z`
//! at distance `h` become one of area `2h·h_z` at distance `2h`), z faces and
//! σ are summed (areas and volumes add). Masks coarsen by "any child in".
//!
//! # Cycles from the stopping test's residual
//! The solves test convergence on the finest residual before each cycle
//! ([`Multigrid::residual_rms`]); [`Multigrid::vcycle_from_residual`]
//! restricts that stored residual instead of smoothing and recomputing it,
//! and smooths `pre + post` times after the correction. Over a run of
//! cycles the finest level sees the same sweeps between corrections as
//! with V(pre, post), one residual pass per cycle fewer.
//!
//! Storage is column-major with z fastest: `p = (j·nx + i)·nz + k`.

use super::rows::{for_rows, for_rows2, sum_rows};
use super::smoother::{SweepScratch, sweep};

/// One grid level: coefficients, unknowns, right-hand side and residual.
#[derive(Clone, Debug, Default)]
pub struct Level {
    /// Columns in x.
    pub nx: usize,
    /// Columns in y.
    pub ny: usize,
    /// Tiles per column.
    pub nz: usize,
    /// True for tiles that are unknowns.
    pub mask: Vec<bool>,
    /// Coefficient of the face between `p` and its +x neighbour (0 at the box edge).
    pub cx: Vec<f64>,
    /// Coefficient of the face between `p` and its +y neighbour.
    pub cy: Vec<f64>,
    /// Coefficient of the face between `p` and its +z neighbour.
    pub cz: Vec<f64>,
    /// Sum of Dirichlet face coefficients on x/y faces.
    pub bxy: Vec<f64>,
    /// Sum of Dirichlet face coefficients on z faces.
    pub bz: Vec<f64>,
    /// Reaction coefficient integrated over the tile.
    pub sigma: Vec<f64>,
    /// Sum of all face and Dirichlet coefficients (the diagonal without σ).
    pub dfaces: Vec<f64>,
    /// Unknowns.
    pub u: Vec<f64>,
    /// Right-hand side.
    pub f: Vec<f64>,
    /// Residual scratch.
    pub r: Vec<f64>,
    /// Per column `j·nx + i`: one past its highest unknown (0 for a column
    /// with none). The passes stop there: above it a column is air, whose
    /// unknowns stay 0 and whose faces carry nothing, so the results are
    /// the same bits as visiting every tile. Set by
    /// [`Multigrid::build_coarse`] with the other coefficients.
    pub top: Vec<u32>,
}

impl Level {
    fn new(nx: usize, ny: usize, nz: usize) -> Self {
        let n = nx * ny * nz;
        Self {
            nx,
            ny,
            nz,
            mask: vec![false; n],
            cx: vec![0.0; n],
            cy: vec![0.0; n],
            cz: vec![0.0; n],
            bxy: vec![0.0; n],
            bz: vec![0.0; n],
            sigma: vec![0.0; n],
            dfaces: vec![0.0; n],
            u: vec![0.0; n],
            f: vec![0.0; n],
            r: vec![0.0; n],
            top: vec![0; nx * ny],
        }
    }

    /// Recomputes [`Level::top`] from the mask.
    pub fn update_tops(&mut self) {
        let nz = self.nz;
        for (t, col) in self.top.iter_mut().zip(self.mask.chunks_exact(nz)) {
            *t = col.iter().rposition(|&m| m).map_or(0, |k| k as u32 + 1);
        }
    }

    /// Number of tiles in the box.
    pub fn len(&self) -> usize {
        self.mask.len()
    }

    /// True for an empty box.
    pub fn is_empty(&self) -> bool {
        self.mask.is_empty()
    }

    /// Linear index of `(i, j, k)`.
    #[inline]
    pub fn idx(&self, i: usize, j: usize, k: usize) -> usize {
        (j * self.nx + i) * self.nz + k
    }

    /// Tiles per row of columns (`nx · nz`).
    #[inline]
    fn row_len(&self) -> usize {
        self.nx * self.nz
    }

    /// Recomputes `dfaces` from the face and Dirichlet coefficients.
    pub fn update_dfaces(&mut self, parallel: bool) {
        let Level { nx, nz, cx, cy, cz, bxy, bz, dfaces, .. } = self;
        let (nx, nz) = (*nx, *nz);
        let sy = nx * nz;
        for_rows(dfaces, sy, parallel, |j, row| {
            for i in 0..nx {
                for k in 0..nz {
                    let p = j * sy + i * nz + k;
                    let mut s = cx[p] + cy[p] + cz[p] + bxy[p] + bz[p];
                    if i > 0 {
                        s += cx[p - nz];
                    }
                    if j > 0 {
                        s += cy[p - sy];
                    }
                    if k > 0 {
                        s += cz[p - 1];
                    }
                    row[i * nz + k] = s;
                }
            }
        });
    }

    /// `(f − A u)_p` at a tile of column `(i, j)` inside the mask.
    #[inline(always)]
    fn residual_at(&self, i: usize, j: usize, p: usize, k: usize) -> f64 {
        let nz = self.nz;
        let sy = self.row_len();
        let u = &self.u;
        // Σ c_f u_q over the in-plane faces, in the order +x, −x, +y, −y.
        let mut lateral = 0.0;
        if i + 1 < self.nx {
            lateral += self.cx[p] * u[p + nz];
        }
        if i > 0 {
            lateral += self.cx[p - nz] * u[p - nz];
        }
        if j + 1 < self.ny {
            lateral += self.cy[p] * u[p + sy];
        }
        if j > 0 {
            lateral += self.cy[p - sy] * u[p - sy];
        }
        let mut s = self.f[p] + lateral - (self.dfaces[p] + self.sigma[p]) * u[p];
        if k > 0 {
            s += self.cz[p - 1] * u[p - 1];
        }
        if k + 1 < nz {
            s += self.cz[p] * u[p + 1];
        }
        s
    }

    /// Writes the residual of row `j` into `out` (zero outside the mask).
    fn residual_row(&self, j: usize, out: &mut [f64]) {
        let nz = self.nz;
        for i in 0..self.nx {
            let top = self.top[j * self.nx + i] as usize;
            for k in 0..top {
                let p = (j * self.nx + i) * nz + k;
                out[i * nz + k] = if self.mask[p] { self.residual_at(i, j, p, k) } else { 0.0 };
            }
            out[i * nz + top..(i + 1) * nz].fill(0.0);
        }
    }

    /// Computes `r = f − A u` (zero outside the mask).
    pub fn residual(&mut self, parallel: bool) {
        let mut r = std::mem::take(&mut self.r);
        let this = &*self;
        for_rows(&mut r, this.row_len(), parallel, |j, row| this.residual_row(j, row));
        self.r = r;
    }

    /// One red–black z-line Gauss–Seidel sweep ([`super::smoother`]).
    pub fn relax(&mut self, scratch: &mut SweepScratch, parallel: bool) {
        sweep(self, scratch, parallel);
    }
}

/// A multigrid hierarchy with its scratch.
#[derive(Clone, Debug)]
pub struct Multigrid {
    /// Levels, finest first.
    pub levels: Vec<Level>,
    /// Pre-smoothing sweeps.
    pub pre: usize,
    /// Post-smoothing sweeps.
    pub post: usize,
    /// Sweeps on the coarsest level.
    pub coarse_sweeps: usize,
    /// Use the rayon pool on the large levels (results do not depend on it).
    pub parallel: bool,
    scratch: SweepScratch,
    partial: Vec<[f64; 2]>,
}

impl Multigrid {
    /// A hierarchy for an `nx × ny × nz` box, coarsening x and y until either
    /// would drop below 3 columns.
    pub fn new(nx: usize, ny: usize, nz: usize, pre: usize, post: usize) -> Self {
        let mut levels = vec![Level::new(nx, ny, nz)];
        let (mut cx, mut cy) = (nx, ny);
        while cx >= 6 && cy >= 6 {
            cx = cx.div_ceil(2);
            cy = cy.div_ceil(2);
            levels.push(Level::new(cx, cy, nz));
        }
        Self {
            levels,
            pre,
            post,
            coarse_sweeps: 40,
            parallel: true,
            scratch: SweepScratch::default(),
            partial: Vec::new(),
        }
    }

    /// The finest level (set its mask, coefficients, `f`, `u`, then call
    /// [`Multigrid::build_coarse`]).
    pub fn fine(&mut self) -> &mut Level {
        &mut self.levels[0]
    }

    /// Rebuilds every coarse level's mask and coefficients from the finest
    /// (call after the fine mask or coefficients changed).
    pub fn build_coarse(&mut self) {
        let parallel = self.parallel;
        self.levels[0].update_tops();
        self.levels[0].update_dfaces(parallel);
        for l in 1..self.levels.len() {
            let (fine_part, coarse_part) = self.levels.split_at_mut(l);
            coarsen(&fine_part[l - 1], &mut coarse_part[0], parallel);
        }
    }

    /// Re-sums σ onto the coarse levels (call when only σ changed).
    pub fn update_coarse_sigma(&mut self) {
        let parallel = self.parallel;
        for l in 1..self.levels.len() {
            let (fine_part, coarse_part) = self.levels.split_at_mut(l);
            let (fl, cl) = (&fine_part[l - 1], &mut coarse_part[0]);
            let csy = cl.row_len();
            for_rows(&mut cl.sigma, csy, parallel, |jc, row| {
                row.fill(0.0);
                for_children_of_row(fl, jc, |pf, q, _| row[q] += fl.sigma[pf]);
            });
        }
    }

    /// Root-mean-square of `r_p / volume` over the fine mask, after
    /// recomputing the fine residual (summed by rows, in row order).
    pub fn residual_rms(&mut self, volume: f64) -> f64 {
        let parallel = self.parallel;
        let l = &mut self.levels[0];
        l.residual(parallel);
        let l = &*l;
        let sy = l.row_len();
        let [s, n] = sum_rows(l.ny, l.len(), parallel, &mut self.partial, |j| {
            let (mut s, mut n) = (0.0, 0.0);
            for (r, m) in l.r[j * sy..(j + 1) * sy].iter().zip(&l.mask[j * sy..(j + 1) * sy]) {
                if *m {
                    s += (r / volume) * (r / volume);
                    n += 1.0;
                }
            }
            [s, n]
        });
        if n == 0.0 { 0.0 } else { (s / n).sqrt() }
    }

    /// One V-cycle on the finest level's equations, in place.
    pub fn vcycle(&mut self) {
        self.cycle(0);
    }

    /// A V-cycle that restricts the finest level's stored residual `r`
    /// (the one [`Multigrid::residual_rms`] just computed for the stopping
    /// test) instead of smoothing first and recomputing it, and smooths
    /// `pre + post` times after the correction: a V(0, pre + post) cycle
    /// on the finest level (the coarse ones as [`Multigrid::vcycle`]). In a
    /// run of cycles the fine level sees the same sweeps between
    /// corrections as with V(pre, post), and the convergence test costs no
    /// residual pass of its own. `r` must be current.
    pub fn vcycle_from_residual(&mut self) {
        self.cycle_with(0, 0, self.pre + self.post, Residual::Stored);
    }

    fn cycle(&mut self, l: usize) {
        self.cycle_with(l, self.pre, self.post, Residual::Recomputed);
    }

    /// A V-cycle from level `l`: `pre` sweeps, the residual restricted, the
    /// coarse levels' V(pre, post) cycle, its correction prolonged, `post`
    /// sweeps; on the coarsest level `coarse_sweeps` sweeps instead.
    fn cycle_with(&mut self, l: usize, pre: usize, post: usize, residual: Residual) {
        let last = self.levels.len() - 1;
        let (scratch, parallel) = (&mut self.scratch, self.parallel);
        if l == last {
            for _ in 0..self.coarse_sweeps {
                self.levels[l].relax(scratch, parallel);
            }
            return;
        }
        for _ in 0..pre {
            self.levels[l].relax(scratch, parallel);
        }
        {
            let (fine_part, coarse_part) = self.levels.split_at_mut(l + 1);
            restrict_residual(&fine_part[l], &mut coarse_part[0], residual, parallel);
        }
        self.cycle(l + 1);
        {
            let (fine_part, coarse_part) = self.levels.split_at_mut(l + 1);
            prolong_add(&coarse_part[0], &mut fine_part[l], parallel);
        }
        let (scratch, parallel) = (&mut self.scratch, self.parallel);
        for _ in 0..post {
            self.levels[l].relax(scratch, parallel);
        }
    }
}

/// Where a restriction takes the fine residual from.
#[derive(Clone, Copy)]
enum Residual {
    /// Computed tile by tile as it is summed (not stored).
    Recomputed,
    /// The fine level's `r`, as the stopping test left it.
    Stored,
}

/// Calls `add(fine index, index in the coarse row, [i, j, k])` for every
/// fine tile inside the mask whose parent lies in coarse row `jc`, fine rows
/// in order and within a row `i`, then `k`, ascending (the order fixes the
/// sums).
#[inline]
fn for_children_of_row(fl: &Level, jc: usize, mut add: impl FnMut(usize, usize, [usize; 3])) {
    let nz = fl.nz;
    for j in (2 * jc)..(2 * jc + 2).min(fl.ny) {
        for i in 0..fl.nx {
            let bf = (j * fl.nx + i) * nz;
            let q = (i / 2) * nz;
            for k in 0..fl.top[j * fl.nx + i] as usize {
                if fl.mask[bf + k] {
                    add(bf + k, q + k, [i, j, k]);
                }
            }
        }
    }
}

/// The coarse right-hand side: the sum of the fine residuals of the (up to
/// four) children, computed row by row without storing them or read from
/// `fl.r` (the same values, summed in the same order); the coarse unknowns
/// start from zero.
fn restrict_residual(fl: &Level, cl: &mut Level, residual: Residual, parallel: bool) {
    let csy = cl.row_len();
    for_rows2(&mut cl.f, &mut cl.u, csy, parallel, |jc, f, u| {
        f.fill(0.0);
        u.fill(0.0);
        match residual {
            Residual::Recomputed => {
                for_children_of_row(fl, jc, |p, q, [i, j, k]| f[q] += fl.residual_at(i, j, p, k));
            }
            Residual::Stored => for_children_of_row(fl, jc, |p, q, _| f[q] += fl.r[p]),
        }
    });
}

/// Which fine faces a coarse coefficient collects.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Faces {
    /// Every fine tile (z faces, Dirichlet sums, σ).
    All,
    /// Fine x faces that cross to the next parent.
    CrossX,
    /// Fine y faces that cross to the next parent.
    CrossY,
}

/// `coarse = Σ weight · fine` over the children selected by `faces`, row by
/// row (fine rows, then `i`, then `k` ascending: the order fixes the sums).
fn coarsen_sum(fl: &Level, fine: &[f64], coarse: &mut [f64], csy: usize, weight: f64, faces: Faces, parallel: bool) {
    let nz = fl.nz;
    for_rows(coarse, csy, parallel, |jc, row| {
        row.fill(0.0);
        for j in (2 * jc)..(2 * jc + 2).min(fl.ny) {
            let y_cross = j + 1 < fl.ny && j % 2 == 1;
            for i in 0..fl.nx {
                // A fine face crosses a coarse face when its far tile lies in the next parent.
                let take = match faces {
                    Faces::All => true,
                    Faces::CrossX => i + 1 < fl.nx && i % 2 == 1,
                    Faces::CrossY => y_cross,
                };
                if take {
                    let bf = (j * fl.nx + i) * nz;
                    let q = (i / 2) * nz;
                    for k in 0..nz {
                        row[q + k] += weight * fine[bf + k];
                    }
                }
            }
        }
    });
}

/// Coarse mask and coefficients from a fine level (see the module docs).
fn coarsen(fl: &Level, cl: &mut Level, parallel: bool) {
    let csy = cl.row_len();
    for_rows(&mut cl.mask, csy, parallel, |jc, row| {
        row.fill(false);
        for_children_of_row(fl, jc, |_, q, _| row[q] = true);
    });
    cl.update_tops();
    coarsen_sum(fl, &fl.cx, &mut cl.cx, csy, 0.5, Faces::CrossX, parallel);
    coarsen_sum(fl, &fl.cy, &mut cl.cy, csy, 0.5, Faces::CrossY, parallel);
    coarsen_sum(fl, &fl.cz, &mut cl.cz, csy, 1.0, Faces::All, parallel);
    coarsen_sum(fl, &fl.bxy, &mut cl.bxy, csy, 0.5, Faces::All, parallel);
    coarsen_sum(fl, &fl.bz, &mut cl.bz, csy, 1.0, Faces::All, parallel);
    coarsen_sum(fl, &fl.sigma, &mut cl.sigma, csy, 1.0, Faces::All, parallel);
    cl.update_dfaces(parallel);
}

/// `fine.u += P coarse.u` (cell-centred bilinear in x, y; identity in z).
fn prolong_add(cl: &Level, fl: &mut Level, parallel: bool) {
    let nz = fl.nz;
    let (fnx, sy) = (fl.nx, fl.row_len());
    let Level { mask, u, top, .. } = fl;
    let (mask, top) = (&*mask, &*top);
    for_rows(u, sy, parallel, |j, row| {
        let jc = j / 2;
        let jn = if j % 2 == 0 { jc.checked_sub(1) } else { Some(jc + 1).filter(|&v| v < cl.ny) };
        for i in 0..fnx {
            let ic = i / 2;
            let inb = if i % 2 == 0 { ic.checked_sub(1) } else { Some(ic + 1).filter(|&v| v < cl.nx) };
            let bf = (j * fnx + i) * nz;
            let bp = (jc * cl.nx + ic) * nz;
            let bx = inb.map(|iv| (jc * cl.nx + iv) * nz);
            let by = jn.map(|jv| (jv * cl.nx + ic) * nz);
            let bxy = match (inb, jn) {
                (Some(iv), Some(jv)) => Some((jv * cl.nx + iv) * nz),
                _ => None,
            };
            for k in 0..top[j * fnx + i] as usize {
                if !mask[bf + k] {
                    continue;
                }
                let ep = cl.u[bp + k];
                let pick = |b: Option<usize>| match b {
                    Some(b) if cl.mask[b + k] => cl.u[b + k],
                    _ => ep,
                };
                let (ex, ey, exy) = (pick(bx), pick(by), pick(bxy));
                row[i * nz + k] += 0.5625 * ep + 0.1875 * (ex + ey) + 0.0625 * exy;
            }
        }
    });
}
