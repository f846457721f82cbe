//! The unfused step, kept as the reference the fused passes are tested
//! against (and timed against, `fused_vs_reference_timing`): every term a
//! whole 2D FFT of its own, each stage a loop over whole fields. Same
//! scheme as [`super::spectral_step`] (eqs. `plategrowth1bis`,
//! `plategrowth2bis`, `strain`, `stress`); see its docs.

use rustfft::num_complex::Complex64;

use super::fft2::Fft2;
use super::params::PlateParams;
use super::spectral_step::{Material, NonFinite, PlateState};
use crate::field::Field2;

/// Stages of the unfused step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    InPlane,
    BendingRemainder,
    GrowthMoment,
    OutOfPlane,
    Synthesis,
    Gradients,
    Stress,
    FiniteCheck,
}

/// Every field the unfused step derives from the state.
#[derive(Clone, Debug)]
pub struct Derived {
    pub gx: Field2,
    pub gy: Field2,
    pub exx: Field2,
    pub eyy: Field2,
    pub exy: Field2,
    pub sxx: Field2,
    pub syy: Field2,
    pub sxy: Field2,
    pub qx: Field2,
    pub qy: Field2,
    pub lap: Field2,
}

/// The scheme's constants, wavenumbers, implicit factors and workspace.
#[derive(Debug)]
pub struct ReferenceSolver {
    n: usize,
    nh: usize,
    dt: f64,
    c: f64,
    a: f64,
    m: f64,
    nu: f64,
    h: f64,
    e_ref: f64,
    d_ref: f64,
    stress_stab: f64,
    /// Current stress stabiliser `S = stress_stab · max_x max(|σ_1|, |σ_2|)`.
    stab: f64,
    kx: Vec<f64>,
    ky: Vec<f64>,
    kdx: Vec<f64>,
    kdy: Vec<f64>,
    inv_xi: Vec<f64>,
    a11: Vec<f64>,
    a12: Vec<f64>,
    a22: Vec<f64>,
    moment_hat: Vec<Complex64>,
    stages: Vec<Stage>,
    fft: Fft2,
    s1: Vec<Complex64>,
    s2: Vec<Complex64>,
    s3: Vec<Complex64>,
    acc: Vec<Complex64>,
    r1: Vec<f64>,
    r2: Vec<f64>,
    r3: Vec<f64>,
    /// Derived fields of the current state.
    pub derived: Derived,
}

impl ReferenceSolver {
    /// Plans the FFTs, precomputes the implicit factors and builds the stage
    /// list for `material`. `params` must be validated.
    pub fn new(params: &PlateParams, material: &Material) -> Self {
        let n = params.n;
        let fft = Fft2::new(n, params.uses_pool());
        let nh = fft.nh();
        let l = n as f64 * params.dx;
        let tau = 2.0 * std::f64::consts::PI / l;
        let kx: Vec<f64> = (0..nh).map(|i| tau * i as f64).collect();
        let ky: Vec<f64> = (0..n).map(|j| tau * if j < n / 2 { j as f64 } else { j as f64 - n as f64 }).collect();
        let kdx: Vec<f64> = kx.iter().enumerate().map(|(i, &k)| if i == n / 2 { 0.0 } else { k }).collect();
        let kdy: Vec<f64> = ky.iter().enumerate().map(|(j, &k)| if j == n / 2 { 0.0 } else { k }).collect();
        let zf = Field2::zeros(n, n, params.dx);
        let derived = Derived {
            gx: zf.clone(),
            gy: zf.clone(),
            exx: zf.clone(),
            eyy: zf.clone(),
            exy: zf.clone(),
            sxx: zf.clone(),
            syy: zf.clone(),
            sxy: zf.clone(),
            qx: zf.clone(),
            qy: zf.clone(),
            lap: zf,
        };
        let spec = fft.make_spec();
        let mut s = Self {
            n,
            nh,
            dt: params.dt,
            c: params.mobility_xi(),
            a: params.mobility_u(),
            m: params.relax_rate(),
            nu: params.poisson,
            h: params.thickness,
            e_ref: 0.0,
            d_ref: 0.0,
            stress_stab: params.stress_stab,
            stab: 0.0,
            kx,
            ky,
            kdx,
            kdy,
            inv_xi: vec![0.0; nh * n],
            a11: vec![0.0; nh * n],
            a12: vec![0.0; nh * n],
            a22: vec![0.0; nh * n],
            moment_hat: spec.clone(),
            stages: Vec::new(),
            s1: spec.clone(),
            s2: spec.clone(),
            s3: spec.clone(),
            acc: spec,
            r1: vec![0.0; n * n],
            r2: vec![0.0; n * n],
            r3: vec![0.0; n * n],
            fft,
            derived,
        };
        s.set_material(params, material);
        s
    }

    /// Re-derives `E_ref`, the implicit factors, the growth-moment source and
    /// the stage list after the modulus field or `C_M` changed.
    pub fn set_material(&mut self, params: &PlateParams, material: &Material) {
        let (emin, emax) = material.young.min_max();
        self.e_ref = params.ref_factor * emax;
        self.d_ref = params.d_of(self.e_ref);
        let uniform = emin == emax && params.ref_factor == 1.0;
        let (n, nh, dt) = (self.n, self.nh, self.dt);
        let eb_ref = self.e_ref / (1.0 - self.nu * self.nu);
        for i in 0..nh {
            for j in 0..n {
                let idx = i * n + j;
                let k2 = self.kx[i] * self.kx[i] + self.ky[j] * self.ky[j];
                self.inv_xi[idx] = 1.0 / (1.0 + dt * (self.c * self.d_ref * k2 * k2 + self.m));
                // A = (1 + dt m) I + dt a Ē_ref [(1−ν)/2 |kd|² I + (1+ν)/2 kd kdᵀ]
                let (p, q) = (self.kdx[i], self.kdy[j]);
                let kd2 = p * p + q * q;
                let g = dt * self.a * eb_ref;
                let d0 = 1.0 + dt * self.m + g * 0.5 * (1.0 - self.nu) * kd2;
                let b = g * 0.5 * (1.0 + self.nu);
                let (m11, m12, m22) = (d0 + b * p * p, b * p * q, d0 + b * q * q);
                let det = m11 * m22 - m12 * m12;
                self.a11[idx] = m22 / det;
                self.a12[idx] = -m12 / det;
                self.a22[idx] = m11 / det;
            }
        }
        self.stages.clear();
        self.stages.push(Stage::InPlane);
        if !uniform {
            self.stages.push(Stage::BendingRemainder);
        }
        if let Some(cm) = &material.moment {
            // Source Δ(D C_M): FFT of D(x) C_M(x), times −|k|².
            for (o, (e, c)) in self.r1.iter_mut().zip(material.young.data.iter().zip(&cm.data)) {
                *o = params.d_of(*e) * c;
            }
            self.fft.forward(&self.r1, &mut self.moment_hat);
            for i in 0..nh {
                for j in 0..n {
                    let k2 = self.kx[i] * self.kx[i] + self.ky[j] * self.ky[j];
                    self.moment_hat[i * n + j] *= -k2;
                }
            }
            self.stages.push(Stage::GrowthMoment);
        }
        self.stages.extend([Stage::OutOfPlane, Stage::Synthesis, Stage::Gradients, Stage::Stress, Stage::FiniteCheck]);
    }

    /// True when `Δξ` is kept in real space (variable `D` or a growth
    /// moment), i.e. when the bending remainder or moment stage runs.
    pub fn needs_lap(&self) -> bool {
        self.stages.iter().any(|s| matches!(s, Stage::BendingRemainder | Stage::GrowthMoment))
    }

    /// Recomputes the derived fields (gradients, strain, stress) of `state`.
    pub fn refresh(&mut self, params: &PlateParams, state: &PlateState, material: &Material) {
        let lap = self.needs_lap();
        self.gradients(state, lap);
        self.stress(params, material);
    }

    /// Advances `state` by one step of `dt`.
    pub fn step(&mut self, params: &PlateParams, state: &mut PlateState, material: &Material) -> Result<(), NonFinite> {
        let lap = self.needs_lap();
        let use_acc = lap;
        if use_acc {
            self.acc.iter_mut().for_each(|v| *v = Complex64::default());
        }
        for si in 0..self.stages.len() {
            match self.stages[si] {
                Stage::InPlane => self.in_plane(state),
                Stage::BendingRemainder => self.bending_remainder(params, state, material),
                Stage::GrowthMoment => {
                    for (a, s) in self.acc.iter_mut().zip(&self.moment_hat) {
                        *a += s;
                    }
                }
                Stage::OutOfPlane => self.out_of_plane(state, use_acc),
                Stage::Synthesis => self.fft.inverse(&state.xi_hat, &mut state.xi.data),
                Stage::Gradients => self.gradients(state, lap),
                Stage::Stress => self.stress(params, material),
                Stage::FiniteCheck => self.finite_check(state)?,
            }
        }
        state.step += 1;
        state.time += self.dt;
        Ok(())
    }

    /// `û ← A⁻¹ [û + dt a (∇·σ + L_ref û)]` (eq. `plategrowth2bis`).
    fn in_plane(&mut self, state: &mut PlateState) {
        let d = &self.derived;
        self.fft.forward(&d.sxx.data, &mut self.s1);
        self.fft.forward(&d.syy.data, &mut self.s2);
        self.fft.forward(&d.sxy.data, &mut self.s3);
        let (n, nh, dt, a, nu) = (self.n, self.nh, self.dt, self.a, self.nu);
        let eb_ref = self.e_ref / (1.0 - nu * nu);
        let i_unit = Complex64::new(0.0, 1.0);
        let (ca, cb) = (0.5 * (1.0 - nu), 0.5 * (1.0 + nu));
        let kdy = &self.kdy[..n];
        // Row `i` of every spectral array as a slice of length n, so the
        // inner loop runs without bounds checks.
        for i in 0..nh {
            let p = self.kdx[i];
            let row = i * n..(i + 1) * n;
            let (s1, s2, s3) = (&self.s1[row.clone()], &self.s2[row.clone()], &self.s3[row.clone()]);
            let (a11, a12, a22) = (&self.a11[row.clone()], &self.a12[row.clone()], &self.a22[row.clone()]);
            let (uxr, uyr) = (&mut state.ux_hat[row.clone()], &mut state.uy_hat[row]);
            for j in 0..n {
                let q = kdy[j];
                let (ux, uy) = (uxr[j], uyr[j]);
                let divx = i_unit * (s1[j] * p + s3[j] * q);
                let divy = i_unit * (s3[j] * p + s2[j] * q);
                let kd2 = p * p + q * q;
                let div_u = ux * p + uy * q;
                let lx = (ux * (ca * kd2) + div_u * (cb * p)) * eb_ref;
                let ly = (uy * (ca * kd2) + div_u * (cb * q)) * eb_ref;
                let rx = ux + (divx + lx) * (dt * a);
                let ry = uy + (divy + ly) * (dt * a);
                uxr[j] = rx * a11[j] + ry * a12[j];
                uyr[j] = rx * a12[j] + ry * a22[j];
            }
        }
    }

    /// `acc ← ∂_αβ M_αβ(ξ; D(x)) + D_ref |k|⁴ ξ̂` with
    /// `M_xx = −D(ξ_xx + ν ξ_yy)`, `M_yy = −D(ξ_yy + ν ξ_xx)`,
    /// `M_xy = −D(1−ν) ξ_xy` (Kirchhoff plate with variable rigidity).
    fn bending_remainder(&mut self, params: &PlateParams, state: &PlateState, material: &Material) {
        let (n, nh, nu) = (self.n, self.nh, self.nu);
        for i in 0..nh {
            for j in 0..n {
                let idx = i * n + j;
                let x = state.xi_hat[idx];
                self.s1[idx] = x * (-self.kx[i] * self.kx[i]);
                self.s2[idx] = x * (-self.ky[j] * self.ky[j]);
                self.s3[idx] = x * (-self.kdx[i] * self.kdy[j]);
            }
        }
        self.fft.inverse_in_place(&mut self.s1, &mut self.r1);
        self.fft.inverse_in_place(&mut self.s2, &mut self.r2);
        self.fft.inverse_in_place(&mut self.s3, &mut self.r3);
        let dfac = params.d_of(1.0);
        for k in 0..n * n {
            let d = dfac * material.young.data[k];
            let (xx, yy, xy) = (self.r1[k], self.r2[k], self.r3[k]);
            self.r1[k] = -d * (xx + nu * yy);
            self.r2[k] = -d * (yy + nu * xx);
            self.r3[k] = -d * (1.0 - nu) * xy;
        }
        self.fft.forward(&self.r1, &mut self.s1);
        self.fft.forward(&self.r2, &mut self.s2);
        self.fft.forward(&self.r3, &mut self.s3);
        for i in 0..nh {
            for j in 0..n {
                let idx = i * n + j;
                let k2 = self.kx[i] * self.kx[i] + self.ky[j] * self.ky[j];
                let b = self.s1[idx] * (-self.kx[i] * self.kx[i])
                    + self.s3[idx] * (-2.0 * self.kdx[i] * self.kdy[j])
                    + self.s2[idx] * (-self.ky[j] * self.ky[j]);
                self.acc[idx] = b + state.xi_hat[idx] * (self.d_ref * k2 * k2);
            }
        }
    }

    /// `ξ̂ ← [ξ̂ + dt c (h i kd·q̂ + acc + h S |k|² ξ̂)] / (1 + dt (c D_ref k⁴ + c h S |k|² + m))`
    /// (eq. `plategrowth1bis` with the stress stabiliser `S ≥ 0`, see the
    /// module docs).
    fn out_of_plane(&mut self, state: &mut PlateState, use_acc: bool) {
        self.fft.forward(&self.derived.qx.data, &mut self.s1);
        self.fft.forward(&self.derived.qy.data, &mut self.s2);
        let (n, nh) = (self.n, self.nh);
        let f = self.dt * self.c;
        let i_unit = Complex64::new(0.0, 1.0);
        let hs = self.h * self.stab;
        let (kdy, ky) = (&self.kdy[..n], &self.ky[..n]);
        for i in 0..nh {
            let (p, kx) = (self.kdx[i], self.kx[i]);
            let row = i * n..(i + 1) * n;
            let (s1, s2, acc) = (&self.s1[row.clone()], &self.s2[row.clone()], &self.acc[row.clone()]);
            let (inv_xi, xi) = (&self.inv_xi[row.clone()], &mut state.xi_hat[row]);
            for j in 0..n {
                let mut rhs = i_unit * (s1[j] * p + s2[j] * kdy[j]) * self.h;
                if use_acc {
                    rhs += acc[j];
                }
                if hs > 0.0 {
                    let k2 = kx * kx + ky[j] * ky[j];
                    let g = f * hs * k2;
                    xi[j] = (xi[j] * (1.0 + g) + rhs * f) / (1.0 / inv_xi[j] + g);
                } else {
                    xi[j] = (xi[j] + rhs * f) * inv_xi[j];
                }
            }
        }
    }

    /// Gradients of `ξ` into `gx, gy`; `sym ∇u` into `exx, eyy, exy`
    /// (displacement part only; [`Self::stress`] completes the strain).
    fn gradients(&mut self, state: &PlateState, lap: bool) {
        let (n, nh) = (self.n, self.nh);
        let i_unit = Complex64::new(0.0, 1.0);
        let kdy = &self.kdy[..n];
        for i in 0..nh {
            let p = self.kdx[i];
            let row = i * n..(i + 1) * n;
            let (xi, s1, s2) = (&state.xi_hat[row.clone()], &mut self.s1[row.clone()], &mut self.s2[row]);
            for j in 0..n {
                let x = xi[j] * i_unit;
                s1[j] = x * p;
                s2[j] = x * kdy[j];
            }
        }
        self.fft.inverse_in_place(&mut self.s1, &mut self.derived.gx.data);
        self.fft.inverse_in_place(&mut self.s2, &mut self.derived.gy.data);
        for i in 0..nh {
            let p = self.kdx[i];
            let row = i * n..(i + 1) * n;
            let (uxr, uyr) = (&state.ux_hat[row.clone()], &state.uy_hat[row.clone()]);
            let (s1, s2, s3) = (&mut self.s1[row.clone()], &mut self.s2[row.clone()], &mut self.s3[row]);
            for j in 0..n {
                let (ux, uy) = (uxr[j] * i_unit, uyr[j] * i_unit);
                s1[j] = ux * p;
                s2[j] = uy * kdy[j];
                s3[j] = (ux * kdy[j] + uy * p) * 0.5;
            }
        }
        self.fft.inverse_in_place(&mut self.s1, &mut self.derived.exx.data);
        self.fft.inverse_in_place(&mut self.s2, &mut self.derived.eyy.data);
        self.fft.inverse_in_place(&mut self.s3, &mut self.derived.exy.data);
        if lap {
            for i in 0..nh {
                for j in 0..n {
                    let idx = i * n + j;
                    self.s1[idx] = state.xi_hat[idx] * -(self.kx[i] * self.kx[i] + self.ky[j] * self.ky[j]);
                }
            }
            self.fft.inverse_in_place(&mut self.s1, &mut self.derived.lap.data);
        }
    }

    /// Completes the strain (eq. `strain`), the stress (eq. `stress`) with
    /// the local modulus, and the flux `q_β = σ_αβ ∂_α ξ`.
    fn stress(&mut self, params: &PlateParams, material: &Material) {
        let nu = self.nu;
        let ebf = params.e_bar_of(1.0);
        let n2 = self.n * self.n;
        let Derived { gx, gy, exx, eyy, exy, sxx, syy, sxy, qx, qy, .. } = &mut self.derived;
        let r = &material.residual;
        // The fused step's kernel over the whole grid (this reference checks
        // the passes, not the formulas); σ₁ goes to scratch.
        let sigma1 = &mut self.r1[..n2];
        super::spectral_step::stress_rows::<true>(
            nu,
            ebf,
            [&gx.data, &gy.data],
            [&mut exx.data, &mut eyy.data, &mut exy.data],
            [&r.xx.data, &r.yy.data, &r.xy.data],
            &material.young.data,
            [&mut sxx.data, &mut syy.data, &mut sxy.data],
            [&mut qx.data, &mut qy.data],
            sigma1,
        );
        let (s1_max, _) = super::spectral_step::max_and_sum(sigma1);
        self.stab = self.stress_stab * s1_max;
    }

    fn finite_check(&self, state: &PlateState) -> Result<(), NonFinite> {
        let fields: [(&'static str, &Field2); 4] = [
            ("xi", &state.xi),
            ("stress_xx", &self.derived.sxx),
            ("stress_yy", &self.derived.syy),
            ("stress_xy", &self.derived.sxy),
        ];
        for (quantity, f) in fields {
            // A sum is non-finite iff some term is (or it overflows, which
            // is as alarming); locate the cell only on failure.
            // Eight independent partial sums: a single running sum is one
            // long dependency chain (about 4 cycles per cell).
            let part = f.data.chunks(8).fold([0.0f64; 8], |mut acc, c| {
                for (a, v) in acc.iter_mut().zip(c) {
                    *a += v;
                }
                acc
            });
            let s: f64 = part.iter().sum();
            if !s.is_finite() {
                let cell = f.first_non_finite().unwrap_or((0, 0));
                return Err(NonFinite { quantity, cell });
            }
        }
        Ok(())
    }
}
