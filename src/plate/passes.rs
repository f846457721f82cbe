//! Mechanics of the fused step: one pass over blocks of spectrum rows and
//! one pass over grid rows, each streaming every field once (see
//! [`super::spectral_step`] for what the passes compute).
//!
//! A 2D real FFT is a row transform (real ↔ half-complex, realfft) and a
//! column transform (complex, rustfft) with a transpose between them; the
//! spectrum is stored transposed, `spec[i * n + j]` for the x-wavenumber
//! index `i ∈ 0..=n/2` and the y-wavenumber index `j` (as in [`super::fft2`]).
//! Instead of running whole 2D transforms field by field, the step keeps
//! every field half-transformed between the passes, in one *work* buffer
//! of `slots` fields: *analysed* fields (transformed forward) wait there as
//! row transforms, written by the row pass; *synthesised* fields
//! (transformed back) wait there as column transforms, written by the
//! column pass. Each pass reads a piece of the buffer and then writes the
//! same piece, so the data it writes is already in cache.
//!
//! The column pass, for each block of `TB` spectrum rows, gathers the block
//! of every analysed field into per-field slabs (`TB × n`, together small
//! enough for L2), runs their column FFTs, lets the caller turn the analysed
//! spectra into synthesised ones in place, runs the inverse column FFTs and
//! scatters the slabs back to the block. The row pass, for each grid row,
//! lets the caller gather and inverse-transform the synthesised rows
//! (normalised by `1/n²`), compute the row's real fields, and
//! forward-transform the analysed rows into the same places. A row's
//! synthesised slots must be read before the analysed slot of the same
//! index is written.
//!
//! Layout of the work buffer: the grid rows are split into runs, one per
//! lane of the row pass; run `(first, rows)` starts at `first · slots · nh`
//! and is block-major inside: block `b` (spectrum rows `i0 = b · TB ..`,
//! `w` of them) at `i0 · rows · slots`, then `(y_local · slots + slot) · w +
//! di`. With `parallel` set, the row pass gives each lane its run (a
//! contiguous slice) and the column pass gives each lane a range of blocks
//! (one contiguous slice per run); the lanes (two per rayon thread) are
//! split between the threads by work stealing, each with its own
//! preallocated scratch. Nothing is allocated per pass.

use std::ops::Range;
use std::sync::Arc;

use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};

/// Spectrum rows per block of the column pass; the slabs of a block take
/// `fields · TB · n · 16` bytes (≤ 1.2 MB at n = 512 for 9 fields).
pub const TB: usize = 16;

/// Padding of a slab row (elements): a row stride of `n + PAD` keeps the
/// rows of a slab out of one another's L1 sets (`n` is usually a power of
/// two).
const PAD: usize = 4;

/// The most fields a pass carries.
pub const MAX_FIELDS: usize = 9;

/// The most lanes the passes use.
const MAX_LANES: usize = 8;

/// Lanes per pool thread. With two lanes per thread a worker that starts a
/// pass late (woken after the other has begun) still finds lanes to take:
/// on two cores the 128² plate scenes run 24% faster than with one
/// (`wrinkles_corona` 0.50 → 0.38 s, `wrinkles_uniform` 0.33 → 0.25 s,
/// seven alternating runs each); at 256² and 512² the difference is within
/// the noise, and four per thread were slower at 128².
const LANES_PER_THREAD: usize = 2;

/// Number of real grid rows of caller scratch per lane.
pub const REAL_ROWS: usize = 11;

/// Per-thread scratch.
#[derive(Debug)]
struct Lane {
    /// `MAX_FIELDS` slabs of `TB` spectrum rows.
    slabs: Vec<Complex64>,
    scratch_fft: Vec<Complex64>,
    /// One half-complex grid row.
    row: Vec<Complex64>,
    /// Real grid rows: the realfft input copy and caller scratch.
    real: Vec<f64>,
    scratch_r2c: Vec<Complex64>,
    scratch_c2r: Vec<Complex64>,
}

/// Planned line transforms (shared by the lanes).
struct Plans {
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
}

/// The work buffer, the plans and the lanes.
pub struct Passes {
    n: usize,
    nh: usize,
    plans: Plans,
    /// Half-transformed fields (see the module docs for the layout).
    work: Vec<Complex64>,
    /// Fields per grid row and block piece, `max(n_analysed, n_synth)`.
    slots: usize,
    n_analysed: usize,
    n_synth: usize,
    /// The runs of grid rows `(first, count)` the row pass gives the lanes.
    runs: Vec<(usize, usize)>,
    lanes: Vec<Lane>,
    parallel: bool,
}

impl std::fmt::Debug for Passes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Passes")
            .field("n", &self.n)
            .field("n_analysed", &self.n_analysed)
            .field("n_synth", &self.n_synth)
            .field("parallel", &self.parallel)
            .finish()
    }
}

/// One block of the column pass, handed to the caller between the forward
/// and the inverse column transforms.
pub struct ColumnBlock<'a> {
    /// Spectrum rows `i` of the block.
    pub rows: Range<usize>,
    /// Slab `f` holds field `f`'s spectrum rows of the block, `w` rows of
    /// `n` at a stride of [`Self::stride`] (`w = rows.len()`); analysed
    /// fields on entry, synthesised on exit. Slabs beyond the pass's field
    /// count are scratch.
    pub slabs: [&'a mut [Complex64]; MAX_FIELDS],
    /// Row stride of the slabs.
    pub stride: usize,
    /// One real row of scratch (length `n`).
    pub real: &'a mut [f64],
}

/// One grid row of the row pass: the caller moves the row's fields between
/// the work buffer and real rows with [`Self::synthesise`] and
/// [`Self::analyse`].
pub struct GridRow<'a> {
    /// Grid row index `y`.
    pub y: usize,
    /// Row index within the caller's view.
    pub local: usize,
    io: RowIo<'a>,
}

/// The row pass's access to the work buffer and the transforms.
struct RowIo<'a> {
    n: usize,
    nh: usize,
    slots: usize,
    plans: &'a Plans,
    row: &'a mut [Complex64],
    input: &'a mut [f64],
    scratch_c2r: &'a mut [Complex64],
    scratch_r2c: &'a mut [Complex64],
    /// The lane's run of the work buffer.
    run: &'a mut [Complex64],
    run_rows: usize,
}

impl GridRow<'_> {
    /// Inverse transform of synthesised field `field`'s row into `out`
    /// (length `n`), normalised so that synthesis inverts analysis. With
    /// `dx`, the row is first multiplied by `i k_x` (`dx[i]` for the
    /// x-wavenumber index `i`): the x-derivative of the field.
    pub fn synthesise(&mut self, field: usize, dx: Option<&[f64]>, out: &mut [f64]) {
        let io = &mut self.io;
        let (n, nh, slots, rows, y) = (io.n, io.nh, io.slots, io.run_rows, self.local);
        // Gather the row from the blocks of the run.
        for i0 in (0..nh).step_by(TB) {
            let w = TB.min(nh - i0);
            let at = i0 * rows * slots + (y * slots + field) * w;
            copy_piece(&mut io.row[i0..i0 + w], &io.run[at..at + w]);
        }
        if let Some(k) = dx {
            for (c, &k) in io.row.iter_mut().zip(k) {
                *c = Complex64::new(-c.im * k, c.re * k);
            }
        }
        // A Hermitian field has real DC and Nyquist coefficients; drop
        // round-off so realfft accepts the row.
        io.row[0].im = 0.0;
        io.row[nh - 1].im = 0.0;
        // Lengths are fixed at planning time, so this cannot fail.
        let _ = io.plans.c2r.process_with_scratch(io.row, out, io.scratch_c2r);
        let scale = 1.0 / (n * n) as f64;
        for v in out.iter_mut() {
            *v *= scale;
        }
    }

    /// Forward row transform of `row` (length `n`, left untouched) as
    /// analysed field `field` of this grid row.
    pub fn analyse(&mut self, field: usize, row: &[f64]) {
        self.io.input.copy_from_slice(row);
        let _ = self.io.plans.r2c.process_with_scratch(self.io.input, self.io.row, self.io.scratch_r2c);
        self.store(field);
    }

    /// As [`Self::analyse`], but `row` is used as the transform's input and
    /// left destroyed (realfft's forward transform overwrites its input).
    pub fn analyse_in_place(&mut self, field: usize, row: &mut [f64]) {
        let _ = self.io.plans.r2c.process_with_scratch(row, self.io.row, self.io.scratch_r2c);
        self.store(field);
    }

    /// Stores the transformed row as analysed field `field`.
    fn store(&mut self, field: usize) {
        let io = &mut self.io;
        let (nh, slots, rows, y) = (io.nh, io.slots, io.run_rows, self.local);
        // Scatter to the blocks of the run.
        for i0 in (0..nh).step_by(TB) {
            let w = TB.min(nh - i0);
            let at = i0 * rows * slots + (y * slots + field) * w;
            copy_piece(&mut io.run[at..at + w], &io.row[i0..i0 + w]);
        }
    }
}

impl Passes {
    /// Plans the transforms for an `n × n` grid and allocates the lanes
    /// (`LANES_PER_THREAD` per rayon thread when `parallel`, at most 8); the work buffer
    /// is sized by [`Self::set_fields`].
    pub fn new(n: usize, parallel: bool) -> Self {
        let nh = n / 2 + 1;
        let mut rp = RealFftPlanner::<f64>::new();
        let mut cp = FftPlanner::<f64>::new();
        let plans = Plans {
            r2c: rp.plan_fft_forward(n),
            c2r: rp.plan_fft_inverse(n),
            fwd: cp.plan_fft_forward(n),
            inv: cp.plan_fft_inverse(n),
        };
        let nlanes = if parallel {
            (LANES_PER_THREAD * rayon::current_num_threads()).clamp(1, MAX_LANES.min(nh.div_ceil(TB)))
        } else {
            1
        };
        let fft_len = plans.fwd.get_inplace_scratch_len().max(plans.inv.get_inplace_scratch_len());
        let lanes = (0..nlanes)
            .map(|_| Lane {
                slabs: vec![Complex64::default(); MAX_FIELDS * TB * (n + PAD)],
                scratch_fft: vec![Complex64::default(); fft_len],
                row: vec![Complex64::default(); nh],
                real: vec![0.0; (REAL_ROWS + 1) * n],
                scratch_r2c: vec![Complex64::default(); plans.r2c.get_scratch_len()],
                scratch_c2r: vec![Complex64::default(); plans.c2r.get_scratch_len()],
            })
            .collect();
        let mut runs = Vec::new();
        split_rows(0, n, nlanes, parallel, &mut runs);
        Self { n, nh, plans, work: Vec::new(), slots: 0, n_analysed: 0, n_synth: 0, runs, lanes, parallel }
    }

    /// Sizes the work buffer for `analysed` and `synth` fields (each at
    /// most [`MAX_FIELDS`]; allocation: call at set-up only).
    pub fn set_fields(&mut self, analysed: usize, synth: usize) {
        let (analysed, synth) = (analysed.min(MAX_FIELDS), synth.min(MAX_FIELDS));
        self.n_analysed = analysed;
        self.n_synth = synth;
        self.slots = analysed.max(synth);
        self.work.clear();
        self.work.resize(self.n * self.slots * self.nh, Complex64::default());
    }

    /// True when the passes use the rayon pool.
    pub fn parallel(&self) -> bool {
        self.parallel
    }

    /// The column pass over the transposed spectra `spectra` (each
    /// `(n/2 + 1) · n`, handed to `f` block by block as rows `i0·n..i1·n`).
    /// With `analyse`, slabs `0..n_analysed` arrive holding the column
    /// transforms of the analysed fields; `f` leaves slabs `0..n_synth`
    /// holding synthesised spectra, which are transformed back along the
    /// columns and stored for the row pass. `f` must not depend on the
    /// block order.
    pub fn column_pass<F>(&mut self, analyse: bool, spectra: [&mut [Complex64]; 3], f: &F)
    where
        F: Fn(&mut ColumnBlock<'_>, [&mut [Complex64]; 3]) + Sync,
    {
        let (n, nh, slots) = (self.n, self.nh, self.slots);
        let job = ColumnJob {
            n,
            nh,
            slots,
            plans: &self.plans,
            n_in: if analyse { self.n_analysed } else { 0 },
            n_out: self.n_synth,
            f,
        };
        // One slice per run, each to be split at block boundaries.
        let mut rest = &mut self.work[..];
        let mut runs: [(&mut [Complex64], usize); MAX_LANES] = std::array::from_fn(|_| (&mut [][..], 0));
        for (slot, &(_, rows)) in runs.iter_mut().zip(&self.runs) {
            let (head, tail) = rest.split_at_mut(rows * slots * nh);
            *slot = (head, rows);
            rest = tail;
        }
        let [a, b, c] = spectra;
        let view = ColumnView { i0: 0, spectra: [a, b, c], runs, n, slots };
        over_lanes(view, &mut self.lanes, self.parallel, &|v, lane| job.run(v, lane), &|(), ()| ());
    }

    /// The row pass: `f` is called for each grid row with the caller's
    /// `view` (split between the lanes at the runs' boundaries), the row's
    /// [`GridRow`] and real scratch rows of length `n`; the per-row results
    /// are combined with `join`.
    pub fn row_pass<V, R, F, J>(&mut self, view: V, f: &F, join: &J) -> R
    where
        V: RowSplit,
        R: Send + Default,
        F: Fn(&mut V, &mut GridRow<'_>, &mut [&mut [f64]; REAL_ROWS]) -> R + Sync,
        J: Fn(R, R) -> R + Sync,
    {
        let (n, nh, slots) = (self.n, self.nh, self.slots);
        let view = RowView { y0: 0, user: view, work: &mut self.work[..], width: slots * nh };
        let plans = &self.plans;
        let run = |mut v: RowView<'_, V>, lane: &mut Lane| -> R {
            let Lane { row, real, scratch_r2c, scratch_c2r, .. } = lane;
            let (input, rest) = real.split_at_mut(n);
            let mut rest = rest.chunks_exact_mut(n);
            let mut scratch: [&mut [f64]; REAL_ROWS] = std::array::from_fn(|_| rest.next().unwrap_or_default());
            let run_rows = v.user.rows();
            let io = RowIo { n, nh, slots, plans, row, input, scratch_c2r, scratch_r2c, run: v.work, run_rows };
            let mut g = GridRow { y: v.y0, local: 0, io };
            let mut acc = R::default();
            for dy in 0..run_rows {
                g.y = v.y0 + dy;
                g.local = dy;
                acc = join(acc, f(&mut v.user, &mut g, &mut scratch));
            }
            acc
        };
        over_lanes(view, &mut self.lanes, self.parallel, &run, join)
    }
}

/// `dst.copy_from_slice(src)` for one block's piece of a row: a full piece
/// is copied as a fixed-size array and the one-element Nyquist piece (for
/// `n` a multiple of `2 TB`) directly, with inline moves rather than a
/// `memcpy` call per piece.
#[inline]
fn copy_piece(dst: &mut [Complex64], src: &[Complex64]) {
    if let ([d], [s]) = (&mut *dst, src) {
        *d = *s;
        return;
    }
    match (<&mut [Complex64; TB]>::try_from(&mut *dst), <&[Complex64; TB]>::try_from(src)) {
        (Ok(d), Ok(s)) => *d = *s,
        _ => dst.copy_from_slice(src),
    }
}

/// A caller's view of output rows that can be split between lanes.
pub trait RowSplit: Sized + Send {
    /// Number of grid rows in the view.
    fn rows(&self) -> usize;
    /// Splits into rows `..at` and `at..`.
    fn split_at(self, at: usize) -> (Self, Self);
}

/// A contiguous piece of work splittable at unit boundaries.
trait Split: Sized + Send {
    /// Number of units (blocks or rows).
    fn units(&self) -> usize;
    /// Splits into units `..at` and `at..`.
    fn split(self, at: usize) -> (Self, Self);
}

/// Runs `f` over `view` with one lane, or splits the view in proportion to
/// the lanes and runs the halves on the rayon pool (for rows, the split
/// points are those of [`split_rows`]).
fn over_lanes<V: Split, R: Send>(
    view: V,
    lanes: &mut [Lane],
    parallel: bool,
    f: &(impl Fn(V, &mut Lane) -> R + Sync),
    join: &(impl Fn(R, R) -> R + Sync),
) -> R {
    let units = view.units();
    if !parallel || lanes.len() < 2 || units < 2 {
        // At least one lane exists (Passes::new makes ≥ 1).
        return f(view, &mut lanes[0]);
    }
    let (la, lb) = lanes.split_at_mut(lanes.len() / 2);
    let at = (units * la.len()).div_ceil(la.len() + lb.len());
    let (va, vb) = view.split(at);
    let (ra, rb) = rayon::join(|| over_lanes(va, la, parallel, f, join), || over_lanes(vb, lb, parallel, f, join));
    join(ra, rb)
}

/// The runs of rows [`over_lanes`] gives the lanes, in order.
fn split_rows(first: usize, units: usize, lanes: usize, parallel: bool, out: &mut Vec<(usize, usize)>) {
    if !parallel || lanes < 2 || units < 2 {
        out.push((first, units));
        return;
    }
    let (la, lb) = (lanes / 2, lanes - lanes / 2);
    let at = (units * la).div_ceil(la + lb);
    split_rows(first, at, la, parallel, out);
    split_rows(first + at, units - at, lb, parallel, out);
}

/// Blocks `i0/TB ..` of the spectra and of every run of the work buffer.
struct ColumnView<'a> {
    i0: usize,
    spectra: [&'a mut [Complex64]; 3],
    /// Each run's slice for these blocks, with the run's row count.
    runs: [(&'a mut [Complex64], usize); MAX_LANES],
    n: usize,
    slots: usize,
}

impl Split for ColumnView<'_> {
    fn units(&self) -> usize {
        (self.spectra[0].len() / self.n).div_ceil(TB)
    }

    fn split(self, at: usize) -> (Self, Self) {
        let (n, slots) = (self.n, self.slots);
        let [a, b, c] = self.spectra;
        let (a0, a1) = a.split_at_mut(at * TB * n);
        let (b0, b1) = b.split_at_mut(at * TB * n);
        let (c0, c1) = c.split_at_mut(at * TB * n);
        let mut lo: [(&mut [Complex64], usize); MAX_LANES] = std::array::from_fn(|_| (&mut [][..], 0));
        let mut hi: [(&mut [Complex64], usize); MAX_LANES] = std::array::from_fn(|_| (&mut [][..], 0));
        for ((run, rows), (l, h)) in self.runs.into_iter().zip(lo.iter_mut().zip(hi.iter_mut())) {
            let (r0, r1) = run.split_at_mut((at * TB * rows * slots).min(run.len()));
            *l = (r0, rows);
            *h = (r1, rows);
        }
        (
            ColumnView { i0: self.i0, spectra: [a0, b0, c0], runs: lo, n, slots },
            ColumnView { i0: self.i0 + at * TB, spectra: [a1, b1, c1], runs: hi, n, slots },
        )
    }
}

/// The caller's row view together with its runs of the work buffer.
struct RowView<'a, V> {
    y0: usize,
    user: V,
    work: &'a mut [Complex64],
    /// Work-buffer elements per grid row.
    width: usize,
}

impl<V: RowSplit> Split for RowView<'_, V> {
    fn units(&self) -> usize {
        self.user.rows()
    }

    fn split(self, at: usize) -> (Self, Self) {
        let (u0, u1) = self.user.split_at(at);
        let (w0, w1) = self.work.split_at_mut(at * self.width);
        let width = self.width;
        (RowView { y0: self.y0, user: u0, work: w0, width }, RowView { y0: self.y0 + at, user: u1, work: w1, width })
    }
}

/// Shared inputs of the column pass.
struct ColumnJob<'a, F> {
    n: usize,
    nh: usize,
    slots: usize,
    plans: &'a Plans,
    n_in: usize,
    n_out: usize,
    f: &'a F,
}

impl<F> ColumnJob<'_, F>
where
    F: Fn(&mut ColumnBlock<'_>, [&mut [Complex64]; 3]) + Sync,
{
    fn run(&self, v: ColumnView<'_>, lane: &mut Lane) {
        let (n, nh, n_in, n_out) = (self.n, self.nh, self.n_in, self.n_out);
        let ColumnView { i0: first, spectra, mut runs, .. } = v;
        let [sa, sb, sc] = spectra;
        let blocks = sa.chunks_mut(TB * n).zip(sb.chunks_mut(TB * n)).zip(sc.chunks_mut(TB * n));
        for (bi, ((a, b), c)) in blocks.enumerate() {
            let i0 = first + bi * TB;
            let w = TB.min(nh - i0);
            let sp = n + PAD;
            let mut it = lane.slabs.chunks_exact_mut(w * sp);
            let mut slabs: [&mut [Complex64]; MAX_FIELDS] = std::array::from_fn(|_| it.next().unwrap_or_default());
            self.transpose(&mut runs, bi, w, &mut slabs, n_in, true);
            for slab in slabs.iter_mut().take(n_in) {
                for line in slab.chunks_exact_mut(sp) {
                    self.plans.fwd.process_with_scratch(&mut line[..n], &mut lane.scratch_fft);
                }
            }
            let mut blk = ColumnBlock { rows: i0..i0 + w, slabs, stride: sp, real: &mut lane.real[..n] };
            (self.f)(&mut blk, [a, b, c]);
            for slab in blk.slabs.iter_mut().take(n_out) {
                for line in slab.chunks_exact_mut(sp) {
                    self.plans.inv.process_with_scratch(&mut line[..n], &mut lane.scratch_fft);
                }
            }
            self.transpose(&mut runs, bi, w, &mut blk.slabs, n_out, false);
        }
    }

    /// Moves fields `0..count` of block `bi` (of this view) between the
    /// runs and the slabs: `slab_f[di · stride + y]` is element
    /// `(y_local · slots + f) · w + di` of the run's block. The block is
    /// walked in memory order (a stream the prefetcher follows); the slab
    /// side stays in L1 thanks to the padded stride.
    fn transpose(
        &self,
        runs: &mut [(&mut [Complex64], usize); MAX_LANES],
        bi: usize,
        w: usize,
        slabs: &mut [&mut [Complex64]; MAX_FIELDS],
        count: usize,
        into_slabs: bool,
    ) {
        let (sp, slots) = (self.n + PAD, self.slots);
        let mut first = 0;
        for (run, rows) in runs.iter_mut() {
            let rows = *rows;
            if rows == 0 {
                continue;
            }
            let chunk = &mut run[bi * TB * rows * slots..][..w * rows * slots];
            for y in 0..rows {
                for (f, slab) in slabs.iter_mut().enumerate().take(count) {
                    let piece = &mut chunk[(y * slots + f) * w..][..w];
                    let col = first + y;
                    if into_slabs {
                        for (di, c) in piece.iter().enumerate() {
                            slab[di * sp + col] = *c;
                        }
                    } else {
                        for (di, c) in piece.iter_mut().enumerate() {
                            *c = slab[di * sp + col];
                        }
                    }
                }
            }
            first += rows;
        }
    }
}
