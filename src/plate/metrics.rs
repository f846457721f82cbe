//! Pattern metrics of the deflection: amplitude, dominant wavelength from the
//! radial power spectrum, radial wrinkle counts on circles (raw, and above
//! an amplitude threshold normalised by the dominant wavenumber), the
//! orientation order of the wrinkles, regional RMS heights, and the elastic
//! energy whose gradient flow the model is.
//!
//! # Orientation order
//! Per annulus `r_in ≤ r < r_out` around a centre,
//! `R = Σ [(∂_θξ/r)² − (∂_rξ)²] / Σ [(∂_θξ/r)² + (∂_rξ)²]` over the grid
//! points of the annulus, `∂_rξ = ∇ξ·e_r` and `∂_θξ/r = ∇ξ·e_θ` with `∇ξ` by
//! periodic central differences ([`radial_order`]). The ratio of sums is
//! the mean of the per-point ratio weighted by `|∇ξ|²`, so flat parts of
//! the annulus do not count. Radial wrinkles (`ξ` varying with `θ` only)
//! give +1, rings (`ξ` varying with `r` only) −1, an isotropic labyrinth 0.
//!
//! # Normalised wrinkle counts
//! On a circle of radius `r`, `ξ − mean` is followed with hysteresis: the
//! sign flips when the value passes `±a` (a Schmitt trigger), so a crossing
//! of zero counts only if the lobes on both sides reach `|ξ − mean| ≥ a`;
//! the count is the number of flips / 2 ([`wrinkle_count_above`]). The
//! threshold is `a = max(0.25 RMS(ξ − mean ξ) over the plate, 0.01 h)`
//! ([`count_threshold`]). Divided by `r k` (`k` the dominant wavenumber; `r k`
//! is the number of wavelengths around the circle) it is 1 for radial
//! wrinkles at the dominant wavelength, at most `1/√2` for an isotropic
//! labyrinth (the zero-crossing rate of a line through an isotropic field
//! of wavenumber `k` is `k/(π√2)`, Rice 1944; the threshold drops the
//! crossings between low lobes: 0.57–0.62 measured) and 0 for rings
//! ([`normalised_wrinkles`]: the mean over four circles in an annulus).

use rustfft::num_complex::Complex64;

use super::params::PlateParams;
use super::spectral_step::{Derived, Material, PlateState};
use crate::field::Field2;

/// Shell-integrated power spectrum of a transposed half spectrum (see
/// [`super::fft2::Fft2`]): entry `b` (1..=n/2) sums `|ξ̂|²` over modes with
/// `round(|k| L/2π) = b`, counting the implicit conjugate half.
/// Returns `(k_b, P_b)` with `k_b = 2π b/L`.
pub fn radial_power_spectrum(spec: &[Complex64], n: usize, dx: f64) -> Vec<(f64, f64)> {
    let nh = n / 2 + 1;
    let tau = 2.0 * std::f64::consts::PI / (n as f64 * dx);
    let mut p = vec![0.0; n / 2 + 1];
    for i in 0..nh {
        let w = if i == 0 || i == n / 2 { 1.0 } else { 2.0 };
        for j in 0..n {
            let jj = if j < n / 2 { j as f64 } else { j as f64 - n as f64 };
            let b = ((i * i) as f64 + jj * jj).sqrt().round() as usize;
            if (1..=n / 2).contains(&b) {
                p[b] += w * spec[i * n + j].norm_sqr();
            }
        }
    }
    p.iter().enumerate().skip(1).map(|(b, &v)| (tau * b as f64, v)).collect()
}

/// Dominant wavenumber: the peak shell of [`radial_power_spectrum`], refined
/// by the power-weighted mean `|k|` over the peak shell and its two
/// neighbours (sub-shell resolution). `None` for a flat field.
pub fn dominant_wavenumber(spec: &[Complex64], n: usize, dx: f64) -> Option<f64> {
    let ps = radial_power_spectrum(spec, n, dx);
    let (bpk, &(_, ppk)) = ps.iter().enumerate().max_by(|a, b| a.1.1.total_cmp(&b.1.1))?;
    if ppk <= 0.0 {
        return None;
    }
    let bpk = bpk + 1;
    let nh = n / 2 + 1;
    let tau = 2.0 * std::f64::consts::PI / (n as f64 * dx);
    let (mut sw, mut sk) = (0.0, 0.0);
    for i in 0..nh {
        let w = if i == 0 || i == n / 2 { 1.0 } else { 2.0 };
        for j in 0..n {
            let jj = if j < n / 2 { j as f64 } else { j as f64 - n as f64 };
            let kk = ((i * i) as f64 + jj * jj).sqrt();
            let b = kk.round() as usize;
            if b >= 1 && b + 1 >= bpk && b <= bpk + 1 {
                let pw = w * spec[i * n + j].norm_sqr();
                sw += pw;
                sk += pw * kk * tau;
            }
        }
    }
    Some(sk / sw)
}

/// RMS of a real `n × n` field from its unnormalised half spectrum
/// (transposed layout, see [`super::fft2`]), by Parseval:
/// `Σ_x ξ² = (1/n²) Σ_k |ξ̂_k|²`, the half spectrum's interior columns
/// counted twice. O(N), no transform.
pub fn rms_from_spectrum(spec: &[Complex64], n: usize) -> f64 {
    let nh = n / 2 + 1;
    let mut s = 0.0;
    for i in 0..nh {
        let w = if i == 0 || i == n / 2 { 1.0 } else { 2.0 };
        s += w * spec[i * n..(i + 1) * n].iter().map(|c| c.norm_sqr()).sum::<f64>();
    }
    s.sqrt() / (n * n) as f64
}

/// Bilinear periodic sample of `f` at `(x, y)` in grid units.
#[inline]
fn sample(f: &Field2, x: f64, y: f64) -> f64 {
    let (nx, ny) = (f.nx as f64, f.ny as f64);
    // Inside the box `rem_euclid` is the identity and `floor` a truncation:
    // the same values without the division.
    let x = if (0.0..nx).contains(&x) { x } else { x.rem_euclid(nx) };
    let y = if (0.0..ny).contains(&y) { y } else { y.rem_euclid(ny) };
    let (i0, j0) = (x as usize, y as usize);
    let (tx, ty) = (x - i0 as f64, y - j0 as f64);
    let (i0, j0) = (i0 % f.nx, j0 % f.ny);
    let i1 = if i0 + 1 == f.nx { 0 } else { i0 + 1 };
    let j1 = if j0 + 1 == f.ny { 0 } else { j0 + 1 };
    let a = f.get(i0, j0) * (1.0 - tx) + f.get(i1, j0) * tx;
    let b = f.get(i0, j1) * (1.0 - tx) + f.get(i1, j1) * tx;
    a * (1.0 - ty) + b * ty
}

/// `(cos θ_t, sin θ_t)`, `θ_t = 2π t/m`, `t = 0 … m−1`.
type Angles = std::rc::Rc<[(f64, f64)]>;

thread_local! {
    /// [`Angles`] per `m`: the frames of a run sample the same circles, so
    /// the angles are computed once.
    static ANGLES: std::cell::RefCell<std::collections::HashMap<usize, Angles>> = Default::default();
}

/// The [`ANGLES`] table of `m` points (kept for at most 64 sizes: a growing
/// colony changes its circles every frame).
fn angles(m: usize) -> Angles {
    ANGLES.with(|a| {
        let mut a = a.borrow_mut();
        if a.len() >= 64 && !a.contains_key(&m) {
            a.clear();
        }
        a.entry(m)
            .or_insert_with(|| {
                (0..m)
                    .map(|t| {
                        let (sin, cos) = (2.0 * std::f64::consts::PI * t as f64 / m as f64).sin_cos();
                        (cos, sin)
                    })
                    .collect()
            })
            .clone()
    })
}

/// `ξ` at `m ≥ 64` points (≥ 8 per grid spacing of arc) of the circle of
/// radius `rg` (grid units) around `centre`, starting on the +x axis and
/// going counter-clockwise.
fn circle_samples(xi: &Field2, centre: (f64, f64), rg: f64) -> Vec<f64> {
    let m = ((16.0 * std::f64::consts::PI * rg).ceil() as usize).max(64);
    angles(m).iter().map(|&(cos, sin)| sample(xi, centre.0 + rg * cos, centre.1 + rg * sin)).collect()
}

/// Radial wrinkle count on the circle of radius `r` (length units) around
/// `centre` (grid units): sign changes of `ξ − mean` along the circle, / 2.
/// Samples at ≥ 8 points per grid spacing of arc (≥ 64 points).
pub fn wrinkle_count(xi: &Field2, centre: (f64, f64), r: f64) -> f64 {
    let v = circle_samples(xi, centre, r / xi.dx);
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let above = |x: f64| x - mean > 0.0;
    // Going round once: the last sample's neighbour is the first.
    let changes = (0..v.len()).filter(|&t| above(v[t]) != above(v[(t + 1) % v.len()])).count();
    changes as f64 / 2.0
}

/// Orientation order `R` of `ξ` over the annulus `r_in ≤ r < r_out`
/// (length units) around `centre` (grid units): module docs. 0 when `ξ` is
/// flat there or the annulus holds no grid point.
pub fn radial_order(xi: &Field2, centre: (f64, f64), r_in: f64, r_out: f64) -> f64 {
    let (nx, ny) = (xi.nx, xi.ny);
    let (lo, hi) = (r_in / xi.dx, r_out / xi.dx);
    let (mut num, mut den) = (0.0, 0.0);
    // Only the rows and columns that can meet the annulus.
    let j0 = (centre.1 - hi).floor().max(0.0) as usize;
    let j1 = ((centre.1 + hi).ceil().max(0.0) as usize).min(ny.saturating_sub(1));
    let i0 = (centre.0 - hi).floor().max(0.0) as usize;
    let i1 = ((centre.0 + hi).ceil().max(0.0) as usize).min(nx.saturating_sub(1));
    for j in j0..=j1 {
        let y = j as f64 - centre.1;
        let (jm, jp) = ((j + ny - 1) % ny, (j + 1) % ny);
        for i in i0..=i1 {
            let x = i as f64 - centre.0;
            let r = (x * x + y * y).sqrt();
            if r < lo || r >= hi || r == 0.0 {
                continue;
            }
            let (im, ip) = ((i + nx - 1) % nx, (i + 1) % nx);
            // Central differences (the common factor 1/2dx cancels in R).
            let gx = xi.get(ip, j) - xi.get(im, j);
            let gy = xi.get(i, jp) - xi.get(i, jm);
            let (er, et) = ((x * gx + y * gy) / r, (x * gy - y * gx) / r);
            num += et * et - er * er;
            den += et * et + er * er;
        }
    }
    if den > 0.0 { num / den } else { 0.0 }
}

/// Amplitude threshold of the normalised counts: `max(0.25 RMS(ξ − mean ξ),
/// 0.01 h)` over the whole plate, `h` the film thickness (module docs).
pub fn count_threshold(xi: &Field2, h: f64) -> f64 {
    let n = xi.data.len().max(1) as f64;
    let mean = xi.data.iter().sum::<f64>() / n;
    let var = xi.data.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (0.25 * var.sqrt()).max(0.01 * h)
}

/// Wrinkles on the circle of radius `r` (length units) around `centre`
/// (grid units) whose lobes reach `threshold`: flips of a Schmitt trigger
/// on `ξ − mean` at `±threshold` along the circle, / 2 (module docs). The
/// circle is sampled as in [`wrinkle_count`]; 0 when no sample reaches the
/// threshold.
pub fn wrinkle_count_above(xi: &Field2, centre: (f64, f64), r: f64, threshold: f64) -> f64 {
    let v = circle_samples(xi, centre, r / xi.dx);
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let state_of = |v: f64| {
        if v - mean >= threshold {
            1
        } else if v - mean <= -threshold {
            -1
        } else {
            0
        }
    };
    // The state at the start is the last one the trigger held going round.
    let Some(mut state) = v.iter().rev().map(|&x| state_of(x)).find(|&s| s != 0) else { return 0.0 };
    let mut flips = 0usize;
    for &x in &v {
        let s = state_of(x);
        if s != 0 && s != state {
            flips += 1;
            state = s;
        }
    }
    flips as f64 / 2.0
}

/// Normalised wrinkle count of the annulus `r_in ≤ r ≤ r_out`: the mean of
/// [`wrinkle_count_above`]` / (r k)` on four circles at the annulus's
/// quarter midpoints, `k` the dominant wavenumber (module docs). NaN
/// without a wavenumber or for an empty annulus.
pub fn normalised_wrinkles(xi: &Field2, centre: (f64, f64), r_in: f64, r_out: f64, k: f64, threshold: f64) -> f64 {
    if !(k > 0.0) || !(r_out > r_in) {
        return f64::NAN;
    }
    let mut s = 0.0;
    for q in 0..4 {
        let r = r_in + (q as f64 + 0.5) * (r_out - r_in) / 4.0;
        s += wrinkle_count_above(xi, centre, r, threshold) / (r * k);
    }
    s / 4.0
}

/// RMS of `ξ` over the cells where `weight > 0.5`; 0 for an empty region.
pub fn region_rms(xi: &Field2, weight: impl Fn(usize) -> bool) -> f64 {
    let (mut s, mut c) = (0.0, 0usize);
    for (k, v) in xi.data.iter().enumerate() {
        if weight(k) {
            s += v * v;
            c += 1;
        }
    }
    if c == 0 { 0.0 } else { (s / c as f64).sqrt() }
}

/// Core and corona of a film: colony cells (`mask > ½`) whose modulus is
/// within 10 % of the colony's largest (core) or smallest (corona) value;
/// the transition band between them belongs to neither. When the colony's
/// modulus varies by less than 1.5×, the whole colony is core.
pub fn core_corona(material: &Material) -> (Vec<bool>, Vec<bool>) {
    let inside: Vec<bool> = material.mask.data.iter().map(|&m| m > 0.5).collect();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for (k, &e) in material.young.data.iter().enumerate() {
        if inside[k] {
            lo = lo.min(e);
            hi = hi.max(e);
        }
    }
    if !(hi > 1.5 * lo) {
        let none = vec![false; inside.len()];
        return (inside, none);
    }
    let core = inside.iter().zip(&material.young.data).map(|(&i, &e)| i && e >= hi / 1.1).collect();
    let corona = inside.iter().zip(&material.young.data).map(|(&i, &e)| i && e <= 1.1 * lo).collect();
    (core, corona)
}

/// Energy components (per the whole periodic cell).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Energy {
    /// Film stretching, `h/2 ∫ σ:ε`.
    pub stretch: f64,
    /// Bending, the Kirchhoff energy `½ ∫ D [(Δξ − C_M)² − 2(1−ν)(ξ_xx ξ_yy −
    /// ξ_xy²)]` (= `−½ ∫ M:∇∇ξ` without `C_M`), whose variation is the
    /// scheme's bending operator `−∂_αβ M_αβ` (eq. `plategrowth1bis`). Its
    /// Gaussian-curvature part is [`Self::bend_gauss`]; it integrates to zero
    /// for a uniform `D` on a periodic cell (there the spectral operator is
    /// `D|k|⁴` and the term is not formed).
    pub bend: f64,
    /// The Gaussian-curvature part of [`Self::bend`], `−(1−ν) ∫ D (ξ_xx ξ_yy
    /// − ξ_xy²)` (0 for a uniform `D`).
    pub bend_gauss: f64,
    /// Thin-layer substrate, `½ ∫ K ξ² + (μ_v/h_v) |u|²`.
    pub substrate: f64,
}

impl Energy {
    /// Sum of the components.
    pub fn total(&self) -> f64 {
        self.stretch + self.bend + self.substrate
    }
}

/// The Lyapunov functional of eqs. `plategrowth1bis`–`plategrowth2bis`:
/// `ξ_t = −(C h_v/η_v) δU/δξ`, `u_t = −(h_v/η_v) δU/δu`.
/// `has_lap` selects the real-space bending integral over `derived.lap`
/// (needed for a variable `D` or a growth moment); otherwise Parseval on `ξ̂`.
/// With the bending remainder (`gauss`: a variable `D`) the Gaussian term
/// is summed over `derived.gauss`, formed from the same spectral second
/// derivatives as the moments, so that the discrete energy's gradient is
/// exactly the discrete operator: `½ Σ D [ν (tr κ)² + (1−ν) κ:κ]` with
/// `κ = ∇∇ξ` spectral, which is `½ Σ D [(tr κ)² − 2(1−ν) det κ]`.
pub fn energy(p: &PlateParams, st: &PlateState, mat: &Material, d: &Derived, has_lap: bool, gauss: bool) -> Energy {
    let n = p.n;
    let area = p.dx * p.dx;
    let mut stretch = 0.0;
    for k in 0..n * n {
        stretch += d.sxx.data[k] * d.exx.data[k] + d.syy.data[k] * d.eyy.data[k] + 2.0 * d.sxy.data[k] * d.exy.data[k];
    }
    stretch *= 0.5 * p.thickness * area;
    let kf = p.k_foundation();
    let mut xi2 = 0.0;
    for v in &st.xi.data {
        xi2 += v * v;
    }
    // Parseval on the half spectrum: Σ|u|² = (1/n²) Σ_full |û|².
    let nh = n / 2 + 1;
    let tau = 2.0 * std::f64::consts::PI / (n as f64 * p.dx);
    let (mut u2, mut lap2) = (0.0, 0.0);
    for i in 0..nh {
        let w = if i == 0 || i == n / 2 { 1.0 } else { 2.0 };
        for j in 0..n {
            let idx = i * n + j;
            u2 += w * (st.ux_hat[idx].norm_sqr() + st.uy_hat[idx].norm_sqr());
            let jj = if j < n / 2 { j as f64 } else { j as f64 - n as f64 };
            let k2 = tau * tau * ((i * i) as f64 + jj * jj);
            lap2 += w * k2 * k2 * st.xi_hat[idx].norm_sqr();
        }
    }
    let nn = (n * n) as f64;
    u2 /= nn;
    lap2 /= nn;
    let mut bend_gauss = 0.0;
    if gauss {
        for k in 0..n * n {
            bend_gauss += p.d_of(mat.young.data[k]) * d.gauss.data[k];
        }
        bend_gauss *= -(1.0 - p.poisson) * area;
    }
    let bend = if has_lap {
        let mut b = 0.0;
        for k in 0..n * n {
            let cm = mat.moment.as_ref().map_or(0.0, |m| m.data[k]);
            b += p.d_of(mat.young.data[k]) * (d.lap.data[k] - cm).powi(2);
        }
        0.5 * b * area + bend_gauss
    } else {
        0.5 * p.d_of(mat.young.data[0]) * lap2 * area
    };
    let substrate = 0.5 * (kf * xi2 + p.sub_modulus / p.sub_thickness * u2) * area;
    Energy { stretch, bend, bend_gauss, substrate }
}
