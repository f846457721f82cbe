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
//! # Columns in pairs
//! A column's Thomas forward pass is a chain of one division per tile, so
//! a lone column waits on each division's latency. Interior columns are
//! solved two at a time (`LANES`, columns `i` and `i + 2` of one colour),
//! their recurrences interleaved: each column gets exactly its own
//! operations in its own order, so the bits are those of single solves
//! (tested), while one column's division and loads overlap the other's.
//! Four lanes were slower (register pressure: each lane streams eleven
//! arrays).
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

/// Columns of one colour solved together by [`Coefs::solve_inner_lanes`].
const LANES: usize = 2;

/// Scratch values per tile of a column a block needs: the factors and
/// right-hand sides of the columns [`Coefs::solve_inner_lanes`] solves.
const SCRATCH_PER_NZ: usize = 2 * LANES;

/// One column's coefficients and neighbour values, up to the solve's top.
struct Lane<'a> {
    mask: &'a [bool],
    f: &'a [f64],
    dfaces: &'a [f64],
    sigma: &'a [f64],
    cz: &'a [f64],
    cx: &'a [f64],
    cy: &'a [f64],
    /// `cx` of the face towards −x (the left neighbour's +x face).
    cxl: &'a [f64],
    /// `cy` of the face towards −y.
    cyd: &'a [f64],
    /// `u` of the −y and +y neighbours.
    ud: &'a [f64],
    uu: &'a [f64],
    /// `u` of the −x and +x neighbours.
    ul: &'a [f64],
    ur: &'a [f64],
}

/// The running state of a Thomas forward pass down one column.
#[derive(Default)]
struct Thomas {
    /// −cz of the face below the current tile.
    below: f64,
    prev_c: f64,
    prev_d: f64,
}

impl Thomas {
    /// Row `k` of the forward pass of [`Coefs::solve_inner_column`] (the
    /// same operations in the same order); returns the factor `c'` and
    /// right-hand side `d'`.
    #[inline(always)]
    fn forward(&mut self, l: &Lane, k: usize, nz: usize) -> (f64, f64) {
        let c = if k + 1 < nz { -l.cz[k] } else { 0.0 };
        let (a, b, c, d) = if l.mask[k] {
            let mut s = 0.0;
            s += l.cx[k] * l.ur[k];
            s += l.cxl[k] * l.ul[k];
            s += l.cy[k] * l.uu[k];
            s += l.cyd[k] * l.ud[k];
            (self.below, l.dfaces[k] + l.sigma[k], c, l.f[k] + s)
        } else {
            (0.0, 1.0, 0.0, 0.0)
        };
        self.below = -l.cz[k];
        let m = b - a * self.prev_c;
        let inv = 1.0 / m;
        self.prev_c = c * inv;
        self.prev_d = (d - a * self.prev_d) * inv;
        (self.prev_c, self.prev_d)
    }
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

    /// [`Coefs::solve_inner_column`] for the `N` columns `i, i + 2, …,
    /// i + 2(N − 1)` of row `j` (one colour, all in-plane neighbours
    /// present) at once: each column gets exactly the operations of its own
    /// solve in the same order, so the same bits, but the `N` Thomas
    /// recurrences are interleaved, so that one column's divisions and loads
    /// overlap the others' (a single column's forward pass is a chain of one
    /// division per tile). The forward passes only read `row` (a column's
    /// solve reads the other colour only); `scratch` holds at least
    /// `2 N nz` values.
    #[inline]
    fn solve_inner_lanes<const N: usize>(
        &self,
        i: usize,
        j: usize,
        row: &mut [f64],
        around: &Around,
        scratch: &mut [f64],
    ) {
        let nz = self.nz;
        let sy = self.nx * nz;
        let c0 = j * self.nx + i;
        let tops: [usize; N] = std::array::from_fn(|l| self.top[c0 + 2 * l] as usize);
        let t = tops.iter().copied().max().unwrap_or(0);
        let lanes: [Lane; N] = std::array::from_fn(|l| {
            let b = (c0 + 2 * l) * nz;
            let q = (i + 2 * l) * nz;
            Lane {
                mask: &self.mask[b..b + t],
                f: &self.f[b..b + t],
                dfaces: &self.dfaces[b..b + t],
                sigma: &self.sigma[b..b + t],
                cz: &self.cz[b..b + t],
                cx: &self.cx[b..b + t],
                cy: &self.cy[b..b + t],
                cxl: &self.cx[b - nz..b - nz + t],
                cyd: &self.cy[b - sy..b - sy + t],
                ud: &around.prev[q..q + t],
                uu: &around.next[q..q + t],
                ul: &row[q - nz..q - nz + t],
                ur: &row[q + nz..q + nz + t],
            }
        });
        let (cp, dd) = scratch[..2 * N * nz].split_at_mut(N * nz);
        let mut state: [Thomas; N] = std::array::from_fn(|_| Thomas::default());
        for k in 0..t {
            for l in 0..N {
                (cp[l * nz + k], dd[l * nz + k]) = state[l].forward(&lanes[l], k, nz);
            }
        }
        let mut next = [0.0; N];
        for k in (0..t).rev() {
            for l in 0..N {
                next[l] = dd[l * nz + k] - cp[l * nz + k] * next[l];
                // Above its own top a column's rows are the identity (values +0, as stored).
                if k < tops[l] {
                    row[(i + 2 * l) * nz + k] = next[l];
                }
            }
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
            while i + 2 * LANES - 1 < self.nx {
                self.solve_inner_lanes::<LANES>(i, j, row, around, cp);
                i += 2 * LANES;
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
    scratch.factors.resize(blocks * SCRATCH_PER_NZ * nz, 0.0);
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
    u.par_chunks_mut(per_block * sy).zip(scratch.factors.par_chunks_mut(SCRATCH_PER_NZ * nz)).enumerate().for_each(
        |(b, (rows, cp))| {
            let (lo, hi) = span(b);
            let h = &halos[b * 2 * sy..(b + 1) * 2 * sy];
            let outside: (&[f64], &[f64]) = (if lo > 0 { &h[..sy] } else { &[] }, if hi < ny { &h[sy..] } else { &[] });
            sweep_block(&co, rows, lo, hi, outside, cp, |r| deferred_in(lo, hi, r));
        },
    );
    // The black columns of the block edges, now that every red column is new.
    let cp = &mut scratch.factors[..SCRATCH_PER_NZ * nz];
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn interleaved_columns_give_the_bits_of_one_column_solves() {
        // Random coefficients and neighbour values, columns of different
        // heights with air gaps (masked-out rows below the top), and values
        // of both signs: the lanes must reproduce each column's own solve
        // bit for bit, including above the shorter column's top.
        let (nx, ny, nz) = (2 * LANES + 3, 3, 9);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let n = nx * ny * nz;
        let mut r = |lo: f64, hi: f64| (0..n).map(|_| rng.random_range(lo..hi)).collect::<Vec<f64>>();
        let (cx, cy, cz, dfaces, sigma, f) =
            (r(0.0, 1.0), r(0.0, 1.0), r(0.0, 1.0), r(4.0, 6.0), r(0.0, 0.5), r(-1.0, 1.0));
        let u = r(-1.0, 1.0);
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let top: Vec<u32> = (0..nx * ny).map(|_| rng.random_range(0..=nz as u32)).collect();
        let mask: Vec<bool> = (0..n).map(|p| (p % nz) < top[p / nz] as usize && rng.random_bool(0.85)).collect();
        let co =
            Coefs { nx, nz, mask: &mask, top: &top, cx: &cx, cy: &cy, cz: &cz, dfaces: &dfaces, sigma: &sigma, f: &f };
        let sy = nx * nz;
        let j = 1;
        let (prev, next) = (&u[0..sy], &u[2 * sy..3 * sy]);
        let around = Around { prev, next };
        let mut scratch = vec![0.0; SCRATCH_PER_NZ * nz];
        let mut lanes = u[sy..2 * sy].to_vec();
        // Air rows above a column's top hold +0, as in a level.
        for (c, col) in lanes.chunks_exact_mut(nz).enumerate() {
            col[top[nx + c] as usize..].fill(0.0);
        }
        let mut single = lanes.clone();
        for i in [1, 2] {
            co.solve_inner_lanes::<LANES>(i, j, &mut lanes, &around, &mut scratch);
            for l in 0..LANES {
                co.solve_inner_column(i + 2 * l, j, &mut single, &around, &mut scratch);
            }
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&lanes), bits(&single));
        assert!(lanes != u[sy..2 * sy], "the solves changed nothing");
    }
}
