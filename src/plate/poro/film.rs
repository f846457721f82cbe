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
//! content is conserved to round-off. The faces are computed row by row
//! inside the update (east faces of the row, north faces of the row and of
//! the row below), so they never make a full grid. Explicit limit: the liquid-fraction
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

/// Per-cell quantities of the current state that the fluxes read.
#[derive(Clone, Debug, Default)]
struct Cells {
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
    cells: Cells,
    /// East faces of the row being updated.
    east: FaceRow,
    /// North faces of the row below it (its south faces).
    south: FaceRow,
    /// North faces of the row being updated.
    north: FaceRow,
    /// North faces of the last row, kept for the first row's south faces.
    wrap: FaceRow,
}

impl PoroFilm {
    /// A film of the given contents (each `n²`, row-major).
    pub fn new(n: usize, dx: f64, law: Law, s: Vec<f64>, w: Vec<f64>, b: Vec<f64>) -> Self {
        let z = vec![0.0; n * n];
        let cells =
            Cells { p: z.clone(), psi: z.clone(), mob_f: z.clone(), mob_q: z.clone(), phi: z.clone(), cb: z.clone() };
        Self {
            n,
            dx,
            law,
            s,
            w,
            b,
            intake: z,
            intake_volume: 0.0,
            grown_volume: 0.0,
            explicit_number: 0.0,
            creep: true,
            cells,
            east: FaceRow::new(n),
            south: FaceRow::new(n),
            north: FaceRow::new(n),
            wrap: FaceRow::new(n),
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

    /// Liquid flux `φF + Q` of the last step at the cell centres (mean of
    /// the two faces in each direction), volume per length per time.
    pub fn liquid_flux(&self) -> (Field2, Field2) {
        let n = self.n;
        let c = &self.cells;
        let inv = 0.5 / self.dx;
        let at = |i: usize, j: usize| (j % n) * n + i % n;
        let fx = Field2::from_fn(n, n, self.dx, |i, j| {
            let k = at(i, j);
            (face_flux(c, k, at(i + 1, j))[1] + face_flux(c, at(i + n - 1, j), k)[1]) * inv
        });
        let fy = Field2::from_fn(n, n, self.dx, |i, j| {
            let k = at(i, j);
            (face_flux(c, k, at(i, j + 1))[1] + face_flux(c, at(i, j + n - 1), k)[1]) * inv
        });
        (fx, fy)
    }

    /// One step of `dt`: potentials and intake, then face fluxes and the
    /// update row by row. A cell that leaves `s > 0`, `w ≥ 0` (φ ∈ [0, 1)),
    /// `b ≥ 0` or a finite state, or a step beyond the explicit limit, is
    /// reported (the state is then the bad one, for inspection).
    pub fn step(&mut self, dt: f64) -> Result<(), BadCell> {
        let c_max = self.potentials(dt);
        self.explicit_number = 4.0 * dt * c_max / (self.dx * self.dx);
        let bad = self.update(dt);
        if !bad && self.explicit_number <= 1.0 {
            return Ok(());
        }
        Err(self.locate(dt))
    }

    /// Stage 1: per-cell potentials, mobilities and the linearised-implicit
    /// intake; returns the largest consolidation coefficient
    /// `c = k(φ) M_s/μ`.
    pub(super) fn potentials(&mut self, dt: f64) -> f64 {
        let law = self.law;
        let inv_phi0 = 1.0 / law.phi0;
        let (a, a_int) = (law.a, as_int(law.a));
        // The laws' branches hoisted out of the loop: one loop per
        // permeability law and osmotic exponent class.
        match (law.perm, a_int) {
            (PermeabilityLaw::Linear, Some(2)) => self.potentials_with(dt, |phi| law.k_mu * phi * inv_phi0, |x| x * x),
            (PermeabilityLaw::Linear, _) => {
                self.potentials_with(dt, |phi| law.k_mu * phi * inv_phi0, |x| pow_of(x, a, a_int))
            }
            (PermeabilityLaw::Constant, _) => self.potentials_with(dt, |_| law.k_mu, |x| pow_of(x, a, a_int)),
            (PermeabilityLaw::KozenyCarman, _) => self.potentials_with(
                dt,
                |phi| {
                    let r = phi * inv_phi0;
                    let q = (1.0 - law.phi0) / (1.0 - phi);
                    law.k_mu * r * r * r * q * q
                },
                |x| pow_of(x, a, a_int),
            ),
        }
    }

    /// [`Self::potentials`] with `k(φ)/μ = kfun(φ)` and `(c/c₀)^a = pfun(c/c₀)`.
    #[inline(always)]
    fn potentials_with(&mut self, dt: f64, kfun: impl Fn(f64) -> f64, pfun: impl Fn(f64) -> f64) -> f64 {
        let law = self.law;
        let inv_c0 = 1.0 / (1.0 - law.phi0);
        let m_c0 = law.m_oed * (1.0 - law.phi0);
        let c = &mut self.cells;
        let n2 = self.s.len();
        let (s, w, b) = (&self.s[..n2], &self.w[..n2], &self.b[..n2]);
        let (p, psi, mf, mq) = (&mut c.p[..n2], &mut c.psi[..n2], &mut c.mob_f[..n2], &mut c.mob_q[..n2]);
        let (phi, cb, jn) = (&mut c.phi[..n2], &mut c.cb[..n2], &mut self.intake[..n2]);
        let lub = if self.creep { law.lub } else { 0.0 };
        let (la, psi_a, aa) = (law.l_agar, law.psi_agar, law.a);
        let mut c_max = [0.0f64; 4];
        for k in 0..n2 {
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
            jn[k] = la * (psi_a - ps) / (1.0 + dt * la * ms * inv_h);
            let lane = &mut c_max[k & 3];
            *lane = lane.max(kc * ms);
        }
        c_max.iter().fold(0.0f64, |m, v| m.max(*v))
    }

    /// Stage 2, row by row: the fluxes through the row's east and north
    /// faces (outwards), then the contents from their divergence and the
    /// intake; true if a cell left the admissible states.
    pub(super) fn update(&mut self, dt: f64) -> bool {
        let n = self.n;
        let r = dt / (self.dx * self.dx);
        let mut bad = false;
        let mut intake = [0.0f64; 4];
        // The last row's north faces are the first row's south faces.
        north_faces(&self.cells, n, n - 1, &mut self.wrap);
        self.south.s.copy_from_slice(&self.wrap.s);
        self.south.w.copy_from_slice(&self.wrap.w);
        self.south.b.copy_from_slice(&self.wrap.b);
        for j in 0..n {
            let row = j * n..(j + 1) * n;
            east_faces(&self.cells, n, j, &mut self.east);
            if j + 1 < n {
                north_faces(&self.cells, n, j, &mut self.north);
            } else {
                // Row n − 1's north faces were the prologue's.
                std::mem::swap(&mut self.north, &mut self.wrap);
            }
            let (e, so, no) = (&self.east, &self.south, &self.north);
            let (s, w, b) = (&mut self.s[row.clone()], &mut self.w[row.clone()], &mut self.b[row.clone()]);
            let jn = &self.intake[row];
            // Cell i's west face is cell i−1's east face (periodic at i = 0).
            let mut cell = |i: usize, west: usize| {
                let ds = e.s[i] - e.s[west] + no.s[i] - so.s[i];
                let dw = e.w[i] - e.w[west] + no.w[i] - so.w[i];
                let db = e.b[i] - e.b[west] + no.b[i] - so.b[i];
                let s1 = s[i] - r * ds;
                let w1 = w[i] - r * dw + dt * jn[i];
                let b1 = b[i] - r * db;
                s[i] = s1;
                w[i] = w1;
                b[i] = b1;
                !(s1 > 0.0 && w1 >= 0.0 && b1 >= 0.0 && (s1 + w1 + b1).is_finite())
            };
            bad |= cell(0, n - 1);
            for i in 1..n {
                bad |= cell(i, i - 1);
            }
            for (i, v) in jn.iter().enumerate() {
                intake[i & 3] += v;
            }
            std::mem::swap(&mut self.south, &mut self.north);
        }
        self.intake_volume += dt * intake.iter().sum::<f64>() * self.dx * self.dx;
        bad
    }

    /// The first cell that is not admissible, or the cell of the largest
    /// consolidation coefficient if the step exceeded the explicit limit.
    fn locate(&self, dt: f64) -> BadCell {
        let n = self.n;
        for k in 0..self.s.len() {
            let (i, j) = (k % n, k / n);
            let (s, w, b) = (self.s[k], self.w[k], self.b[k]);
            if !(s + w).is_finite() || !b.is_finite() {
                return BadCell { quantity: "thickness", i, j, value: s + w };
            }
            if !(s > 0.0) || !(w >= 0.0) {
                return BadCell { quantity: "liquid fraction", i, j, value: w / (s + w) };
            }
            if !(b >= 0.0) {
                return BadCell { quantity: "matrix content", i, j, value: b };
            }
        }
        let c = &self.cells;
        let (mut worst, mut at) = (0.0, 0);
        for k in 0..self.s.len() {
            let phi = c.phi[k];
            let d = self.law.conductivity(phi) * self.law.swelling_modulus(phi, c.cb[k] / (1.0 - phi));
            if d > worst {
                (worst, at) = (d, k);
            }
        }
        BadCell {
            quantity: "explicit number 4 dt c/dx²",
            i: at % n,
            j: at / n,
            value: 4.0 * dt * worst / (self.dx * self.dx),
        }
    }
}

/// The flux `[solid, liquid, matrix]` from cell `k` to cell `m` (times
/// `dx`): `F = m_F,up (p_k − p_m)` carrying the upwind composition, plus
/// Darcy's `Q = m_Q,up (ψ_k − ψ_m)` for the liquid.
#[inline(always)]
fn face_flux(c: &Cells, k: usize, m: usize) -> [f64; 3] {
    let dp = c.p[k] - c.p[m];
    let up = dp > 0.0;
    let f = if up { c.mob_f[k] } else { c.mob_f[m] } * dp;
    let dpsi = c.psi[k] - c.psi[m];
    let q = if dpsi > 0.0 { c.mob_q[k] } else { c.mob_q[m] } * dpsi;
    let (phi, cb) = if up { (c.phi[k], c.cb[k]) } else { (c.phi[m], c.cb[m]) };
    [f * (1.0 - phi), f * phi + q, f * cb]
}

/// [`face_flux`] from the cells at `a..a+len` to those at `b..b+len`,
/// written to `out[..len]`; slices of one length, so the loop vectorises.
fn face_run(c: &Cells, a: usize, b: usize, len: usize, out: &mut FaceRow, at: usize) {
    let (pa, pb) = (&c.p[a..a + len], &c.p[b..b + len]);
    let (sa, sb) = (&c.psi[a..a + len], &c.psi[b..b + len]);
    let (fa, fb) = (&c.mob_f[a..a + len], &c.mob_f[b..b + len]);
    let (qa, qb) = (&c.mob_q[a..a + len], &c.mob_q[b..b + len]);
    let (xa, xb) = (&c.phi[a..a + len], &c.phi[b..b + len]);
    let (ma, mb) = (&c.cb[a..a + len], &c.cb[b..b + len]);
    let (os, ow, ob) = (&mut out.s[at..at + len], &mut out.w[at..at + len], &mut out.b[at..at + len]);
    for t in 0..len {
        let dp = pa[t] - pb[t];
        let up = dp > 0.0;
        let f = if up { fa[t] } else { fb[t] } * dp;
        let dpsi = sa[t] - sb[t];
        let q = if dpsi > 0.0 { qa[t] } else { qb[t] } * dpsi;
        let phi = if up { xa[t] } else { xb[t] };
        let cm = if up { ma[t] } else { mb[t] };
        os[t] = f * (1.0 - phi);
        ow[t] = f * phi + q;
        ob[t] = f * cm;
    }
}

/// Fluxes through the east faces of row `j` (the last one periodic).
fn east_faces(c: &Cells, n: usize, j: usize, out: &mut FaceRow) {
    let k0 = j * n;
    face_run(c, k0, k0 + 1, n - 1, out, 0);
    let [s, w, b] = face_flux(c, k0 + n - 1, k0);
    (out.s[n - 1], out.w[n - 1], out.b[n - 1]) = (s, w, b);
}

/// Fluxes through the north faces of row `j` (to row `j + 1`, periodic).
fn north_faces(c: &Cells, n: usize, j: usize, out: &mut FaceRow) {
    face_run(c, j * n, ((j + 1) % n) * n, n, out, 0);
}
