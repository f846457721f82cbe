//! Loops over the rows of a column-major grid (`p = (j·nx + i)·nz + k`), on
//! the rayon pool for large grids. Each row is computed by the same code
//! whichever thread runs it, and sums over rows are added in row order, so
//! results do not depend on the number of threads.

use rayon::prelude::*;

/// Grids with fewer tiles than this run on one thread (a rayon split costs
/// microseconds; a pass over this many tiles, tens of them).
pub const PARALLEL_MIN_TILES: usize = 1 << 16;

/// True when a pass over `tiles` tiles should use the pool.
#[inline]
pub fn use_pool(parallel: bool, tiles: usize) -> bool {
    parallel && tiles >= PARALLEL_MIN_TILES && rayon::current_num_threads() > 1
}

/// Calls `f(j, row)` for each row `j` of `v` (rows of `row_len` items).
pub fn for_rows<T: Send>(v: &mut [T], row_len: usize, parallel: bool, f: impl Fn(usize, &mut [T]) + Sync + Send) {
    if use_pool(parallel, v.len()) {
        v.par_chunks_mut(row_len).enumerate().for_each(|(j, r)| f(j, r));
    } else {
        v.chunks_mut(row_len).enumerate().for_each(|(j, r)| f(j, r));
    }
}

/// Calls `f(j, row_a, row_b)` for each row `j` of two arrays of the same shape.
pub fn for_rows2<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    row_len: usize,
    parallel: bool,
    f: impl Fn(usize, &mut [A], &mut [B]) + Sync + Send,
) {
    if use_pool(parallel, a.len()) {
        a.par_chunks_mut(row_len).zip(b.par_chunks_mut(row_len)).enumerate().for_each(|(j, (x, y))| f(j, x, y));
    } else {
        a.chunks_mut(row_len).zip(b.chunks_mut(row_len)).enumerate().for_each(|(j, (x, y))| f(j, x, y));
    }
}

/// Calls `f(j, row_a, row_b, row_c)` for each row `j` of three arrays of the same shape.
pub fn for_rows3<A: Send, B: Send, C: Send>(
    a: &mut [A],
    b: &mut [B],
    c: &mut [C],
    row_len: usize,
    parallel: bool,
    f: impl Fn(usize, &mut [A], &mut [B], &mut [C]) + Sync + Send,
) {
    if use_pool(parallel, a.len()) {
        let rows = a.par_chunks_mut(row_len).zip(b.par_chunks_mut(row_len)).zip(c.par_chunks_mut(row_len));
        rows.enumerate().for_each(|(j, ((x, y), z))| f(j, x, y, z));
    } else {
        let rows = a.chunks_mut(row_len).zip(b.chunks_mut(row_len)).zip(c.chunks_mut(row_len));
        rows.enumerate().for_each(|(j, ((x, y), z))| f(j, x, y, z));
    }
}

/// `Σ_j f(j)` over `rows` rows, each term computed on its own and the terms
/// added in row order.
pub fn sum_rows<const N: usize>(
    rows: usize,
    tiles: usize,
    parallel: bool,
    partial: &mut Vec<[f64; N]>,
    f: impl Fn(usize) -> [f64; N] + Sync + Send,
) -> [f64; N] {
    partial.clear();
    partial.resize(rows, [0.0; N]);
    if use_pool(parallel, tiles) {
        partial.par_iter_mut().enumerate().for_each(|(j, s)| *s = f(j));
    } else {
        partial.iter_mut().enumerate().for_each(|(j, s)| *s = f(j));
    }
    let mut total = [0.0; N];
    for s in partial.iter() {
        for (t, v) in total.iter_mut().zip(s) {
            *t += v;
        }
    }
    total
}
