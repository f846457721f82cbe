//! The multigrid smoother: red–black z-line Gauss–Seidel (see
//! [`super::multigrid`] for why z-lines), one sweep in one pass over the
//! level, split into blocks of rows for the threads.
//!
//! A column `(i, j)` is red when `i + j` is even. A red column's solve reads
//! only black neighbours and a black one's only red neighbours, so the
//! sweep "all red columns, then all black ones" is fixed by those two rules
//! alone, whatever order the columns of one colour are visited in. That
//! lets the sweep run as a wavefront: red columns of row `j`, then black
//! columns of row `j − 1` (whose red neighbours in rows `j − 2 … j` are then
//! all new), so each coefficient array streams through the cache once per
//! sweep instead of once per colour.
//!
//! # Threads
//! Rows are cut into contiguous blocks, one per thread. A block runs the
//! wavefront on its rows, except the black columns of its first and last
//! rows, which need red columns of the neighbouring blocks; those rows are
//! relaxed after all blocks finish. A block reads the black columns of the
//! rows just outside it, which no block writes before that last phase, from
//! copies taken at the start. Every column solve therefore sees exactly the
//! values the serial sweep gives it, and the result is bit for bit the same
//! for any number of threads.
//!
//! # Air above the columns
//! A column is solved up to its highest unknown ([`Level::top`]): the tiles
//! above are air, their rows the identity with right-hand side 0 and their
//! faces 0, so leaving them out changes no value (the Thomas recurrences
//! start from the same `+0`). Outside the colony 8 of the benchmark's 14
//! tiles per column are air.

use super::multigrid::Level;
use super::rows::use_pool;
use rayon::prelude::*;

/// Scratch of the sweep: the Thomas factors of one column per block and the
/// copies of the rows around each block (kept between sweeps: no allocation
/// once warm).
#[derive(Clone, Debug, Default)]
pub struct SweepScratch {
    factors: Vec<f64>,
    halos: Vec<f64>,
}

/// The read-only part of a level.
struct Coefs<'a> {
    nx: usize,
    nz: usize,
    mask: &'a [bool],
    top: &'a [u32],
    cx: &'a [f64],
    cy: &'a [f64],
    cz: &'a [f64],
    dfaces: &'a [f64],
    sigma: &'a [f64],
    f: &'a [f64],
}

/// The rows of `u` next to the row being relaxed (empty at the box edge).
struct Around<'a> {
    prev: &'a [f64],
    next: &'a [f64],
}

impl Coefs<'_> {
    /// Exact solve of column `(i, j)` with its in-plane neighbours frozen
    /// (Thomas algorithm); `row` is row `j` of `u`, `cp` scratch of length `nz`.
    /// Rows outside the mask are the identity with right-hand side 0, and
    /// their couplings are zero, so the column decouples at air gaps.
    #[inline]
    fn solve_column(&self, i: usize, j: usize, row: &mut [f64], around: &Around, cp: &mut [f64]) {
        let nz = self.nz;
        let sy = self.nx * nz;
        let base = (j * self.nx + i) * nz;
        let q = i * nz;
        let (left, right) = (i > 0, i + 1 < self.nx);
        let (down, up) = (!around.prev.is_empty(), !around.next.is_empty());
        let top = self.top[j * self.nx + i] as usize;
        let mut prev_c = 0.0;
        let mut prev_d = 0.0;
        for k in 0..top {
            let p = base + k;
            let (a, b, c, d) = if self.mask[p] {
                // Σ c_f u_q over the in-plane faces, in the order +x, −x, +y, −y.
                let mut s = 0.0;
                if right {
                    s += self.cx[p] * row[q + nz + k];
                }
                if left {
                    s += self.cx[p - nz] * row[q - nz + k];
                }
                if up {
                    s += self.cy[p] * around.next[q + k];
                }
                if down {
                    s += self.cy[p - sy] * around.prev[q + k];
                }
                let a = if k > 0 { -self.cz[p - 1] } else { 0.0 };
                let c = if k + 1 < nz { -self.cz[p] } else { 0.0 };
                (a, self.dfaces[p] + self.sigma[p], c, self.f[p] + s)
            } else {
                (0.0, 1.0, 0.0, 0.0)
            };
            let m = b - a * prev_c;
            let inv = 1.0 / m;
            prev_c = c * inv;
            prev_d = (d - a * prev_d) * inv;
            cp[k] = prev_c;
            // The column's own values are not read by its solve: keep d' there.
            row[q + k] = prev_d;
        }
        let mut next = 0.0;
        for k in (0..top).rev() {
            let v = row[q + k] - cp[k] * next;
            row[q + k] = v;
            next = v;
        }
    }

    /// [`Coefs::solve_column`] for a column with all four in-plane
    /// neighbours, on slices of the column (no bounds checks in the loop).
    #[inline]
    fn solve_inner_column(&self, i: usize, j: usize, row: &mut [f64], around: &Around, cp: &mut [f64]) {
        let nz = self.nz;
        let sy = self.nx * nz;
        let base = (j * self.nx + i) * nz;
        let q = i * nz;
        let top = self.top[j * self.nx + i] as usize;
        let col = base..base + top;
        let (mask, f, dfaces, sigma) =
            (&self.mask[col.clone()], &self.f[col.clone()], &self.dfaces[col.clone()], &self.sigma[col.clone()]);
        let (cz, cx, cy) = (&self.cz[col.clone()], &self.cx[col.clone()], &self.cy[col]);
        let cxl = &self.cx[base - nz..base - nz + top];
        let cyd = &self.cy[base - sy..base - sy + top];
        let (ud, uu) = (&around.prev[q..q + top], &around.next[q..q + top]);
        let (lpart, rest) = row.split_at_mut(q);
        let (me, rpart) = rest.split_at_mut(nz);
        let (me, ul, ur) = (&mut me[..top], &lpart[q - nz..q - nz + top], &rpart[..top]);
        let cp = &mut cp[..top];
        let mut prev_c = 0.0;
        let mut prev_d = 0.0;
        let mut below = 0.0; // −cz of the face below
        for k in 0..top {
            let c = if k + 1 < nz { -cz[k] } else { 0.0 };
            let (a, b, c, d) = if mask[k] {
                let mut s = 0.0;
                s += cx[k] * ur[k];
                s += cxl[k] * ul[k];
                s += cy[k] * uu[k];
                s += cyd[k] * ud[k];
                (below, dfaces[k] + sigma[k], c, f[k] + s)
            } else {
                (0.0, 1.0, 0.0, 0.0)
            };
            below = -cz[k];
            let m = b - a * prev_c;
            let inv = 1.0 / m;
            prev_c = c * inv;
            prev_d = (d - a * prev_d) * inv;
            cp[k] = prev_c;
            me[k] = prev_d;
        }
        let mut next = 0.0;
        for k in (0..top).rev() {
            let v = me[k] - cp[k] * next;
            me[k] = v;
            next = v;
        }
    }

    /// Solves the columns of one colour (0 red, 1 black) in row `j`.
    fn relax_row(&self, j: usize, colour: usize, row: &mut [f64], around: &Around, cp: &mut [f64]) {
        let mut i = (j + colour) % 2;
        if !around.prev.is_empty() && !around.next.is_empty() {
            if i == 0 {
                self.solve_column(i, j, row, around, cp);
                i += 2;
            }
            while i + 1 < self.nx {
                self.solve_inner_column(i, j, row, around, cp);
                i += 2;
            }
        }
        while i < self.nx {
            self.solve_column(i, j, row, around, cp);
            i += 2;
        }
    }
}

/// Row `j` of `u` (rows `lo..` held in `rows`) with its neighbours, taking
/// the rows outside `rows` from `outside = (row lo − 1, row hi)`.
fn split_row<'a>(
    rows: &'a mut [f64],
    lo: usize,
    j: usize,
    sy: usize,
    outside: (&'a [f64], &'a [f64]),
) -> (&'a mut [f64], Around<'a>) {
    let (before, rest) = rows.split_at_mut((j - lo) * sy);
    let (row, after) = rest.split_at_mut(sy);
    let prev = if j > lo { &before[(j - lo - 1) * sy..] } else { outside.0 };
    let next = if after.is_empty() { outside.1 } else { &after[..sy] };
    (row, Around { prev, next })
}

/// Runs the wavefront over rows `lo..hi` (held in `rows`), leaving out the
/// black columns of the rows `deferred` says.
fn sweep_block(
    co: &Coefs,
    rows: &mut [f64],
    lo: usize,
    hi: usize,
    outside: (&[f64], &[f64]),
    cp: &mut [f64],
    deferred: impl Fn(usize) -> bool,
) {
    let sy = co.nx * co.nz;
    for j in lo..hi {
        let (row, around) = split_row(rows, lo, j, sy, outside);
        co.relax_row(j, 0, row, &around, cp);
        if j > lo && !deferred(j - 1) {
            let (row, around) = split_row(rows, lo, j - 1, sy, outside);
            co.relax_row(j - 1, 1, row, &around, cp);
        }
    }
    if hi > lo && !deferred(hi - 1) {
        let (row, around) = split_row(rows, lo, hi - 1, sy, outside);
        co.relax_row(hi - 1, 1, row, &around, cp);
    }
}

/// One red–black z-line Gauss–Seidel sweep of `l`, on the rayon pool when
/// `parallel` and the level is large (the result does not depend on it).
pub fn sweep(l: &mut Level, scratch: &mut SweepScratch, parallel: bool) {
    let Level { nx, ny, nz, mask, top, cx, cy, cz, dfaces, sigma, f, u, .. } = l;
    let (nx, ny, nz) = (*nx, *ny, *nz);
    let co = Coefs { nx, nz, mask, top, cx, cy, cz, dfaces, sigma, f };
    let sy = nx * nz;
    let threads = if use_pool(parallel, u.len()) { rayon::current_num_threads() } else { 1 };
    let per_block = ny.div_ceil(threads.clamp(1, (ny / 4).max(1)));
    let blocks = ny.div_ceil(per_block);
    scratch.factors.resize(blocks * nz, 0.0);
    if blocks == 1 {
        sweep_block(&co, u, 0, ny, (&[], &[]), &mut scratch.factors, |_| false);
        return;
    }
    let span = |b: usize| (b * per_block, ((b + 1) * per_block).min(ny));
    // Copies of the rows just outside each block: (row lo − 1, row hi).
    scratch.halos.resize(blocks * 2 * sy, 0.0);
    for (b, h) in scratch.halos.chunks_exact_mut(2 * sy).enumerate() {
        let (lo, hi) = span(b);
        if lo > 0 {
            h[..sy].copy_from_slice(&u[(lo - 1) * sy..lo * sy]);
        }
        if hi < ny {
            h[sy..].copy_from_slice(&u[hi * sy..(hi + 1) * sy]);
        }
    }
    let deferred_in = |lo: usize, hi: usize, r: usize| (r == lo && lo > 0) || (r + 1 == hi && hi < ny);
    let halos = &scratch.halos;
    u.par_chunks_mut(per_block * sy).zip(scratch.factors.par_chunks_mut(nz)).enumerate().for_each(|(b, (rows, cp))| {
        let (lo, hi) = span(b);
        let h = &halos[b * 2 * sy..(b + 1) * 2 * sy];
        let outside: (&[f64], &[f64]) = (if lo > 0 { &h[..sy] } else { &[] }, if hi < ny { &h[sy..] } else { &[] });
        sweep_block(&co, rows, lo, hi, outside, cp, |r| deferred_in(lo, hi, r));
    });
    // The black columns of the block edges, now that every red column is new.
    let cp = &mut scratch.factors[..nz];
    for b in 0..blocks {
        let (lo, hi) = span(b);
        for r in [lo, hi - 1] {
            if deferred_in(lo, hi, r) {
                let (row, around) = split_row(u, 0, r, sy, (&[], &[]));
                co.relax_row(r, 1, row, &around, cp);
            }
        }
    }
}
