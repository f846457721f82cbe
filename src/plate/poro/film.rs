//! In-plane (depth-averaged) transport of the poroelastic film on the
//! plate's periodic grid (`docs/poroelastic.md`, eqs. P7–P10):
//!
//! ```text
//! ∂s/∂t + ∇·((1−φ) F)     = 0                 (P7, solid)
//! ∂w/∂t + ∇·(φ F + Q)     = J                 (P8, liquid)
//! ∂b/∂t + ∇·((b/h) F)     = 0                 (P9, matrix, carried by the solid)
//! F = −(h³/(3η_b)) ∇p,  Q = −h (k(φ)/μ) ∇ψ,  J = L_a (ψ_a − ψ)    (P10)
//! ```
//!
//! so that the biofilm/air surface `h = s + w` obeys the thin-film equation
//! `∂h/∂t + ∇·(F + Q) = J`. `F` is the mixture's lubrication flux (slow
//! creep, no slip on the agar, free top), `Q` Darcy's flux of liquid
//! through the network, `J` the intake through the agar.
//!
//! Discretisation: cell-centred finite volumes on the plate's cells (same
//! `n`, `dx`, periodic), two-point face fluxes with donor-cell (upwind)
//! mobilities and compositions — so the cell a flux leaves pays for it, and
//! an empty precursor cell cannot be drained — and forward Euler; the
//! local, stiff intake is backward Euler linearised about the old state,
//! `J = L_a (ψ_a − ψ)/(1 + dt L_a M_s/h)` (`∂ψ/∂w = M_s/h`), which is
//! unconditionally stable and exact for a linear `ψ`. Each face flux is
//! computed once and enters its two cells with opposite signs, so every
//! content is conserved to round-off. A step is one pass over the rows:
//! the potentials of the row ahead (from the old state), the east and
//! north faces of the row, its update, and an optional per-row hook (the
//! stage's hand-over to the FvK film), so that nothing but the contents
//! and the intake is a full grid. Explicit limit: the liquid-fraction
//! modes diffuse with `c = k M_s/μ` (the creep moves mixture at fixed
//! composition and adds no diffusion of its own), so forward Euler is
//! stable for `4 dt c/dx² ≤ 1`, checked every step; validation also keeps
//! `4 dt h²|p|/(3η_b dx²)`, the creep's bound for a donor cell not to
//! empty, within the same limit. No allocation per step.

use super::law::{Law, as_int, pow_of};
use super::params::PermeabilityLaw;
use crate::field::Field2;

/// A cell of the film that left the admissible states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BadCell {
    /// What went wrong.
    pub quantity: &'static str,
    /// Column.
    pub i: usize,
    /// Row.
    pub j: usize,
    /// The offending value.
    pub value: f64,
}

/// Per-cell quantities of one grid row of the old state that the fluxes read.
#[derive(Clone, Debug, Default)]
struct RowCells {
    /// Pore pressure `p`.
    p: Vec<f64>,
    /// Water potential `ψ`.
    psi: Vec<f64>,
    /// Lubrication mobility `h³/(3η_b)`.
    mob_f: Vec<f64>,
    /// Darcy mobility `h k(φ)/μ`.
    mob_q: Vec<f64>,
    /// Liquid fraction `φ = w/h` (the solid fraction is `1 − φ`).
    phi: Vec<f64>,
    /// Matrix fraction `b/h`.
    cb: Vec<f64>,
    /// Consolidation coefficient `c = k M_s/μ` (for the explicit limit).
    c: Vec<f64>,
}

impl RowCells {
    fn new(n: usize) -> Self {
        let z = vec![0.0; n];
        Self { p: z.clone(), psi: z.clone(), mob_f: z.clone(), mob_q: z.clone(), phi: z.clone(), cb: z.clone(), c: z }
    }
}

/// Fluxes (solid, liquid, matrix) through one grid row of faces.
#[derive(Clone, Debug, Default)]
struct FaceRow {
    s: Vec<f64>,
    w: Vec<f64>,
    b: Vec<f64>,
}

impl FaceRow {
    fn new(n: usize) -> Self {
        Self { s: vec![0.0; n], w: vec![0.0; n], b: vec![0.0; n] }
    }
}

/// Row buffers of a step: the old state's potentials of the last row, the
/// first row and two rotating rows, and the faces.
#[derive(Clone, Debug)]
struct Work {
    /// Rows `n − 1`, `0`, then the rotating two.
    rows: [RowCells; 4],
    east: FaceRow,
    south: FaceRow,
    north: FaceRow,
}

/// The film's contents and the transport step.
#[derive(Clone, Debug)]
pub struct PoroFilm {
    /// Grid points per side.
    pub n: usize,
    /// Grid spacing.
    pub dx: f64,
    /// Constitutive laws.
    pub law: Law,
    /// Solid volume per area `s`.
    pub s: Vec<f64>,
    /// Liquid volume per area `w`.
    pub w: Vec<f64>,
    /// Matrix volume per area `b`.
    pub b: Vec<f64>,
    /// Intake `J` of the last step (volume per area per time).
    pub intake: Vec<f64>,
    /// Liquid volume that entered through the agar so far, `Σ J dt dx²`.
    pub intake_volume: f64,
    /// Volume (solid + liquid) added by colony growth so far.
    pub grown_volume: f64,
    /// Largest `4 dt c/dx²` of the last step (≤ 1 is stable).
    pub explicit_number: f64,
    /// Whether the mixture flux `F` runs (off for a film that does not creep).
    pub creep: bool,
    work: Work,
}

impl PoroFilm {
    /// A film of the given contents (each `n²`, row-major).
    pub fn new(n: usize, dx: f64, law: Law, s: Vec<f64>, w: Vec<f64>, b: Vec<f64>) -> Self {
        let r = RowCells::new(n);
        let work = Work {
            rows: [r.clone(), r.clone(), r.clone(), r],
            east: FaceRow::new(n),
            south: FaceRow::new(n),
            north: FaceRow::new(n),
        };
        Self {
            n,
            dx,
            law,
            s,
            w,
            b,
            intake: vec![0.0; n * n],
            intake_volume: 0.0,
            grown_volume: 0.0,
            explicit_number: 0.0,
            creep: true,
            work,
        }
    }

    /// Thickness `h = s + w` of cell `k`.
    pub fn height(&self, k: usize) -> f64 {
        self.s[k] + self.w[k]
    }

    /// Liquid fraction `φ = w/h` of cell `k`.
    pub fn phi(&self, k: usize) -> f64 {
        self.w[k] / (self.s[k] + self.w[k])
    }

    /// Water potential `ψ` of cell `k`.
    pub fn potential(&self, k: usize) -> f64 {
        let h = self.height(k);
        self.law.pore_pressure(self.w[k] / h) - self.law.osmotic(self.b[k] / h)
    }

    /// Totals `(Σ s, Σ w, Σ b) dx²`.
    pub fn totals(&self) -> (f64, f64, f64) {
        let a = self.dx * self.dx;
        (self.s.iter().sum::<f64>() * a, self.w.iter().sum::<f64>() * a, self.b.iter().sum::<f64>() * a)
    }

    /// Liquid flux `φF + Q` of the current state at the cell centres (mean
    /// of the two faces in each direction), volume per length per time.
    /// Allocates: for frames, not steps.
    pub fn liquid_flux(&self) -> (Field2, Field2) {
        let n = self.n;
        let rows: Vec<RowCells> = (0..n)
            .map(|j| {
                let mut r = RowCells::new(n);
                let mut jn = vec![0.0; n];
                self.row_potentials(j, 0.0, &mut r, &mut jn);
                r
            })
            .collect();
        let inv = 0.5 / self.dx;
        let fx = Field2::from_fn(n, n, self.dx, |i, j| {
            let r = &rows[j];
            (face_flux(r, i, r, (i + 1) % n)[1] + face_flux(r, (i + n - 1) % n, r, i)[1]) * inv
        });
        let fy = Field2::from_fn(n, n, self.dx, |i, j| {
            let (up, down) = (&rows[(j + 1) % n], &rows[(j + n - 1) % n]);
            (face_flux(&rows[j], i, up, i)[1] + face_flux(down, i, &rows[j], i)[1]) * inv
        });
        (fx, fy)
    }

    /// One step of `dt`.
    pub fn step(&mut self, dt: f64) -> Result<(), BadCell> {
        self.step_with(dt, |_, _, _| {})
    }

    /// One step of `dt`, calling `hook(j, s_row, w_row)` with each grid
    /// row's new contents as soon as it is updated. A cell that leaves
    /// `s > 0`, `w ≥ 0` (φ ∈ [0, 1)), `b ≥ 0` or a finite state, or a row
    /// beyond the explicit limit `4 dt c/dx² ≤ 1`, is reported (the state is
    /// then partly advanced, for inspection).
    pub fn step_with(&mut self, dt: f64, hook: impl FnMut(usize, &[f64], &[f64])) -> Result<(), BadCell> {
        let law = self.law;
        let inv_phi0 = 1.0 / law.phi0;
        let (a, a_int) = (law.a, as_int(law.a));
        // The laws' branches hoisted out of the loops: one instance per
        // permeability law and osmotic exponent class.
        match (law.perm, a_int) {
            (PermeabilityLaw::Linear, Some(2)) => self.step_impl(dt, |phi| law.k_mu * phi * inv_phi0, |x| x * x, hook),
            (PermeabilityLaw::Linear, _) => {
                self.step_impl(dt, |phi| law.k_mu * phi * inv_phi0, |x| pow_of(x, a, a_int), hook)
            }
            (PermeabilityLaw::Constant, _) => self.step_impl(dt, |_| law.k_mu, |x| pow_of(x, a, a_int), hook),
            (PermeabilityLaw::KozenyCarman, _) => self.step_impl(
                dt,
                |phi| {
                    let r = phi * inv_phi0;
                    let q = (1.0 - law.phi0) / (1.0 - phi);
                    law.k_mu * r * r * r * q * q
                },
                |x| pow_of(x, a, a_int),
                hook,
            ),
        }
    }

    /// The potentials of row `j` of the current contents (for frames).
    fn row_potentials(&self, j: usize, dt: f64, out: &mut RowCells, jn: &mut [f64]) -> (f64, usize) {
        let law = self.law;
        let inv_phi0 = 1.0 / law.phi0;
        let a_int = as_int(law.a);
        let k = |phi: f64| law.conductivity(phi);
        let lub = if self.creep { law.lub } else { 0.0 };
        let _ = inv_phi0;
        potentials_row(&law, lub, self.n, j, dt, (&self.s, &self.w, &self.b), out, jn, k, |x| pow_of(x, law.a, a_int))
    }

    #[inline(always)]
    fn step_impl(
        &mut self,
        dt: f64,
        kfun: impl Fn(f64) -> f64 + Copy,
        pfun: impl Fn(f64) -> f64 + Copy,
        mut hook: impl FnMut(usize, &[f64], &[f64]),
    ) -> Result<(), BadCell> {
        let (n, law) = (self.n, self.law);
        let lub = if self.creep { law.lub } else { 0.0 };
        let r = dt / (self.dx * self.dx);
        let limit = 0.25 * self.dx * self.dx / dt;
        let mut c_max = 0.0f64;
        let mut bad = false;
        let mut intake = [0.0f64; 4];
        // Row buffers: 0 = row n − 1, 1 = row 0, then 2 and 3 in turn.
        let slot = |j: usize| {
            if j == n - 1 {
                0
            } else if j == 0 {
                1
            } else {
                2 + (j & 1)
            }
        };
        let w = &mut self.work;
        let mut pot = |j: usize, rows: &mut [RowCells; 4], s: &[f64], ww: &[f64], b: &[f64], jn: &mut [f64]| {
            let out = &mut rows[slot(j)];
            let row_jn = &mut jn[j * n..(j + 1) * n];
            let (c, i) = potentials_row(&law, lub, n, j, dt, (s, ww, b), out, row_jn, kfun, pfun);
            c_max = c_max.max(c);
            (c, i)
        };
        // A non-finite row is reported by its first bad cell, a stiff one
        // by its largest c.
        let check =
            |c: f64, i: usize, j: usize, s: &[f64], ww: &[f64], b: &[f64]| -> Result<(), BadCell> {
                if c.is_nan() {
                    let row = j * n..(j + 1) * n;
                    return Err(first_bad(n, row.start, &s[row.clone()], &ww[row.clone()], &b[row])
                        .unwrap_or(BadCell { quantity: "explicit number 4 dt c/dx²", i, j, value: c }));
                }
                if c > limit {
                    return Err(BadCell { quantity: "explicit number 4 dt c/dx²", i, j, value: c / limit });
                }
                Ok(())
            };
        // The old state of the last and the first row (the periodic faces).
        let (c, i) = pot(n - 1, &mut w.rows, &self.s, &self.w, &self.b, &mut self.intake);
        check(c, i, n - 1, &self.s, &self.w, &self.b)?;
        let (c, i) = pot(0, &mut w.rows, &self.s, &self.w, &self.b, &mut self.intake);
        check(c, i, 0, &self.s, &self.w, &self.b)?;
        face_run(&w.rows[0], &w.rows[1], 0, n, &mut w.south);
        for j in 0..n {
            if j + 1 < n - 1 {
                let (c, i) = pot(j + 1, &mut w.rows, &self.s, &self.w, &self.b, &mut self.intake);
                check(c, i, j + 1, &self.s, &self.w, &self.b)?;
            }
            let (cur, next) = (&w.rows[slot(j)], &w.rows[slot((j + 1) % n)]);
            face_run(cur, cur, 1, n - 1, &mut w.east);
            let [fs, fw, fb] = face_flux(cur, n - 1, cur, 0);
            (w.east.s[n - 1], w.east.w[n - 1], w.east.b[n - 1]) = (fs, fw, fb);
            face_run(cur, next, 0, n, &mut w.north);
            let row = j * n..(j + 1) * n;
            let (e, so, no) = (&w.east, &w.south, &w.north);
            let (s, ww, b) = (&mut self.s[row.clone()], &mut self.w[row.clone()], &mut self.b[row.clone()]);
            let jn = &self.intake[row];
            bad |= update_row(r, dt, e, so, no, s, ww, b, jn);
            for (i, v) in jn.iter().enumerate() {
                intake[i & 3] += v;
            }
            hook(j, s, ww);
            std::mem::swap(&mut w.south, &mut w.north);
        }
        self.intake_volume += dt * intake.iter().sum::<f64>() * self.dx * self.dx;
        self.explicit_number = c_max / limit;
        if bad {
            return Err(self.locate());
        }
        Ok(())
    }

    /// The first cell that is not admissible.
    fn locate(&self) -> BadCell {
        first_bad(self.n, 0, &self.s, &self.w, &self.b).unwrap_or(BadCell {
            quantity: "state",
            i: 0,
            j: 0,
            value: f64::NAN,
        })
    }
}

/// The first cell of the contents `s`, `w`, `b` (starting at grid index
/// `k0`) with a non-finite thickness, `s ≤ 0` or `w < 0`, or `b < 0`.
fn first_bad(n: usize, k0: usize, s: &[f64], w: &[f64], b: &[f64]) -> Option<BadCell> {
    (0..s.len()).find_map(|k| {
        let (i, j) = ((k0 + k) % n, (k0 + k) / n);
        let (s, w, b) = (s[k], w[k], b[k]);
        if !(s + w).is_finite() || !b.is_finite() {
            Some(BadCell { quantity: "thickness", i, j, value: s + w })
        } else if !(s > 0.0) || !(w >= 0.0) {
            Some(BadCell { quantity: "liquid fraction", i, j, value: w / (s + w) })
        } else if !(b >= 0.0) {
            Some(BadCell { quantity: "matrix content", i, j, value: b })
        } else {
            None
        }
    })
}

/// Potentials, mobilities and the linearised-implicit intake of row `j`
/// of the contents `(s, w, b)` into `out` and `jn` (the row's intake);
/// `kfun(φ) = k(φ)/μ`, `pfun(c/c₀) = (c/c₀)^a`. Returns the row's largest
/// consolidation coefficient `c = k M_s/μ` and its column.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn potentials_row(
    law: &Law,
    lub: f64,
    n: usize,
    j: usize,
    dt: f64,
    (s, w, b): (&[f64], &[f64], &[f64]),
    out: &mut RowCells,
    jn: &mut [f64],
    kfun: impl Fn(f64) -> f64,
    pfun: impl Fn(f64) -> f64,
) -> (f64, usize) {
    let row = j * n..(j + 1) * n;
    let (s, w, b) = (&s[row.clone()][..n], &w[row.clone()][..n], &b[row][..n]);
    let (p, psi, mf, mq) = (&mut out.p[..n], &mut out.psi[..n], &mut out.mob_f[..n], &mut out.mob_q[..n]);
    let (phi, cb, cc, jn) = (&mut out.phi[..n], &mut out.cb[..n], &mut out.c[..n], &mut jn[..n]);
    let inv_c0 = 1.0 / (1.0 - law.phi0);
    let m_c0 = law.m_oed * (1.0 - law.phi0);
    let (la, psi_a, aa) = (law.l_agar, law.psi_agar, law.a);
    // No reduction inside the loop, so that it vectorises.
    for k in 0..n {
        let h = s[k] + w[k];
        let (inv_h, inv_s) = (1.0 / h, 1.0 / s[k]);
        let f = w[k] * inv_h;
        // p = M (φ − φ₀)/(1 − φ) = M (w − φ₀ h)/s; M_s = M (1−φ₀) h/s + aΠ.
        let pk = law.m_oed * (w[k] - law.phi0 * h) * inv_s;
        let conc = b[k] * inv_h;
        let pi = law.pi0 * pfun(conc * inv_c0);
        let ps = pk - pi;
        let ms = m_c0 * h * inv_s + aa * pi;
        let kc = kfun(f);
        p[k] = pk;
        psi[k] = ps;
        mf[k] = lub * h * h * h;
        mq[k] = h * kc;
        phi[k] = f;
        cb[k] = conc;
        cc[k] = kc * ms;
        jn[k] = la * (psi_a - ps) / (1.0 + dt * la * ms * inv_h);
    }
    // The largest c, NaN first (a NaN anywhere fails the explicit check).
    let (mut m, mut at) = (0.0f64, 0);
    for (k, &c) in cc.iter().enumerate() {
        if c > m || c.is_nan() {
            (m, at) = (c, k);
            if c.is_nan() {
                break;
            }
        }
    }
    (m, at)
}

/// The contents of one grid row from its faces' fluxes (east `e`, south
/// `so`, north `no`; cell i's west face is cell i−1's east face, periodic at
/// i = 0) and its intake `jn`; true if a cell left the admissible states.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn update_row(
    r: f64,
    dt: f64,
    e: &FaceRow,
    so: &FaceRow,
    no: &FaceRow,
    s: &mut [f64],
    w: &mut [f64],
    b: &mut [f64],
    jn: &[f64],
) -> bool {
    let n = s.len();
    let one = |k: usize, west: usize, s: &mut [f64], w: &mut [f64], b: &mut [f64]| {
        let ds = e.s[k] - e.s[west] + no.s[k] - so.s[k];
        let dw = e.w[k] - e.w[west] + no.w[k] - so.w[k];
        let db = e.b[k] - e.b[west] + no.b[k] - so.b[k];
        s[k] -= r * ds;
        w[k] += dt * jn[k] - r * dw;
        b[k] -= r * db;
        !(s[k] > 0.0 && w[k] >= 0.0 && b[k] >= 0.0 && (s[k] + w[k] + b[k]).is_finite())
    };
    let mut bad = one(0, n - 1, s, w, b);
    // Cells 1..n: slices offset by one, so that the loop vectorises.
    let (es, ew, eb) = (&e.s[..n], &e.w[..n], &e.b[..n]);
    let (ns, nw, nb) = (&no.s[..n], &no.w[..n], &no.b[..n]);
    let (ss, sw, sb) = (&so.s[..n], &so.w[..n], &so.b[..n]);
    let (s, w, b, jn) = (&mut s[..n], &mut w[..n], &mut b[..n], &jn[..n]);
    for k in 1..n {
        let s1 = s[k] - r * (es[k] - es[k - 1] + ns[k] - ss[k]);
        let w1 = w[k] + dt * jn[k] - r * (ew[k] - ew[k - 1] + nw[k] - sw[k]);
        let b1 = b[k] - r * (eb[k] - eb[k - 1] + nb[k] - sb[k]);
        s[k] = s1;
        w[k] = w1;
        b[k] = b1;
        bad |= !(s1 > 0.0 && w1 >= 0.0 && b1 >= 0.0 && (s1 + w1 + b1).is_finite());
    }
    bad
}

/// The flux `[solid, liquid, matrix]` from cell `k` of row `a` to cell `m`
/// of row `b` (times `dx`): `F = m_F,up (p_k − p_m)` carrying the upwind
/// composition, plus Darcy's `Q = m_Q,up (ψ_k − ψ_m)` for the liquid.
#[inline(always)]
fn face_flux(a: &RowCells, k: usize, b: &RowCells, m: usize) -> [f64; 3] {
    let dp = a.p[k] - b.p[m];
    let up = dp > 0.0;
    let f = if up { a.mob_f[k] } else { b.mob_f[m] } * dp;
    let dpsi = a.psi[k] - b.psi[m];
    let q = if dpsi > 0.0 { a.mob_q[k] } else { b.mob_q[m] } * dpsi;
    let (phi, cb) = if up { (a.phi[k], a.cb[k]) } else { (b.phi[m], b.cb[m]) };
    [f * (1.0 - phi), f * phi + q, f * cb]
}

/// [`face_flux`] from cells `0..len` of row `a` to cells `off..off+len` of
/// row `b`, written to `out[..len]`; slices of one length, so the loop
/// vectorises.
fn face_run(a: &RowCells, b: &RowCells, off: usize, len: usize, out: &mut FaceRow) {
    let (pa, pb) = (&a.p[..len], &b.p[off..off + len]);
    let (sa, sb) = (&a.psi[..len], &b.psi[off..off + len]);
    let (fa, fb) = (&a.mob_f[..len], &b.mob_f[off..off + len]);
    let (qa, qb) = (&a.mob_q[..len], &b.mob_q[off..off + len]);
    let (xa, xb) = (&a.phi[..len], &b.phi[off..off + len]);
    let (ma, mb) = (&a.cb[..len], &b.cb[off..off + len]);
    let (os, ow, ob) = (&mut out.s[..len], &mut out.w[..len], &mut out.b[..len]);
    for t in 0..len {
        let dp = pa[t] - pb[t];
        let up = dp > 0.0;
        let f = select(up, fa[t], fb[t]) * dp;
        let dpsi = sa[t] - sb[t];
        let q = select(dpsi > 0.0, qa[t], qb[t]) * dpsi;
        let phi = select(up, xa[t], xb[t]);
        let cm = select(up, ma[t], mb[t]);
        os[t] = f * (1.0 - phi);
        ow[t] = f * phi + q;
        ob[t] = f * cm;
    }
}

/// `if c { a } else { b }` through bit masks, exactly, so that loops of it
/// vectorise without a blend instruction.
#[inline(always)]
fn select(c: bool, a: f64, b: f64) -> f64 {
    let mask = (c as u64).wrapping_neg();
    f64::from_bits((a.to_bits() & mask) | (b.to_bits() & !mask))
}
