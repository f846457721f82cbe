//! A reproduction of scikit-image's `skimage.restoration.denoise_tv_bregman(
//! image, weight, max_num_iter, eps, isotropic)` (scikit-image 0.26,
//! Cython kernel `_denoise_tv_bregman` in `skimage/restoration/_denoise_cy.pyx`),
//! so users can compare with the tool they know. It agrees with scikit-image
//! to rounding (≤ 1e-10, see the test against stored scikit-image output).
//!
//! # The algorithm scikit-image runs
//! With `μ = weight`, `λ = 2·weight`, the image padded by one ghost pixel on
//! each side, one iteration sweeps the pixels row by row (x fastest) and at
//! each pixel, in this order:
//! 1. `ux, uy` = forward differences of `u` *before* this pixel's update;
//! 2. Gauss–Seidel: `u ← [λ(Σ_nb u + dx_{c−1} − dx_c + dy_{r−1} − dy_r − bx_{c−1}
//!    + bx_c − by_{r−1} + by_r) + μ g] / (μ + 4λ)` (Goldstein & Osher's
//!    `G^k_{i,j}` with their interior stencil everywhere);
//! 3. d-update from `t = (ux, uy) + b`: anisotropic, the textbook
//!    `d = shrink(t, 1/λ)` per component; isotropic,
//!    `d = t · sλ/(sλ + 1)`, `s = |t|` (**not** the shrink `t·max(s − 1/λ, 0)/s`);
//! 4. `b ← b + (ux, uy) − d`.
//!
//! It stops when `rmse = √(Σ (u_new − u_old)²/N) ≤ eps` (checked before each
//! sweep, on the previous sweep) or after `max_num_iter` sweeps.
//!
//! # How our μ, λ map onto `weight`, and where the algorithms differ
//! - `weight` is our fidelity **μ** and `λ = 2·weight` (G–O's choice) is our
//!   split penalty; [`SkimageParams::tv_params`] gives the matching
//!   [`TvParams`]. scikit-image's docstring writes the functional as
//!   `Σ |∇u| + λ/2 (f − u)²` with `weight = λ/2`, i.e. fidelity `2·weight`;
//!   the code's fixed point (anisotropic case) satisfies
//!   `weight·(u − f) + ∇ᵀp = 0`, `p ∈ ∂TV`, so the fidelity is `weight` and
//!   the docstring is off by a factor 2.
//! - Isotropic d-update: `d = t·sλ/(sλ+1)` never thresholds to zero. Its
//!   fixed point minimises `Σ φ(|∇u|) + μ/2‖u − g‖²` with
//!   `φ'(r) = (√(λ²r² + 4λr) − λr)/2`, a λ-dependent smoothing of `|∇u|`
//!   (`φ'(r) → 1` as `r → ∞` but `φ'(r) ≈ √(λr)` near 0), not isotropic TV.
//!   So the isotropic result depends on λ, and it differs from the ROF
//!   minimiser that [`super::split_bregman`] computes.
//! - Boundaries: the ghost pixels hold fixed copies of the *noisy* input
//!   (top row: image row 1, left column: image column 1 — a reflection;
//!   bottom row and right column: the last row/column — a replication) and
//!   are never updated, with `d = b = 0` on the top and left ghosts. This is a
//!   Dirichlet-like condition to noisy data: boundary pixels are pulled
//!   towards noisy values (quadratically on the top/left, through TV on the
//!   bottom/right). Ours is homogeneous Neumann.
//! - Order: the d/b-update at a pixel uses `u` before that pixel's update
//!   and is interleaved with the sweep, while G–O (and ours) update d, b
//!   from the finished `u^{k+1}`. Same fixed point, different path.
//! - Images with a single row or column make scikit-image read outside its
//!   input (its ghost copies `image[1, :]` with bounds checks off); we
//!   reject them.
//! - Precision: scikit-image converts the input with `img_as_float` (integer
//!   images are rescaled to [0, 1]) and computes in that dtype, so a float32
//!   image is filtered in float32. A [`Field2`] is float64, which matches
//!   scikit-image on float64 input (what the tests and benchmark use).
//!
//! # Implementation
//! The per-pixel order above is kept exactly. Because step 3–4 at a pixel
//! read only values from before its update, the d/b-updates of a whole row
//! are computed first into row scratch; then the Gauss–Seidel right-hand
//! sides (vectorisable), then the left-to-right recurrence. Sums are
//! regrouped (`e = d − b` is stored instead of `d`, and the division by
//! `μ + 4λ` is a multiplication), which changes results only by rounding.

use super::recurrence;
use super::shrink::shrink;
use super::{DenoiseError, TvMethod, TvParams, TvReport, check_input, check_output};
use crate::check::{Invalid, count_in, non_negative, positive};
use crate::field::Field2;

/// Parameters of `skimage.restoration.denoise_tv_bregman`, same names and
/// defaults.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SkimageParams {
    /// `weight`: fidelity μ (see module docs; 1/(field unit)). Default 5.
    pub weight: f64,
    /// `max_num_iter`: cap on sweeps. Default 100.
    pub max_num_iter: usize,
    /// `eps`: stop when the RMS change of a sweep is ≤ eps (field units).
    /// Default 1e-3.
    pub eps: f64,
    /// `isotropic`: isotropic (default) or anisotropic d-update.
    pub isotropic: bool,
}

impl Default for SkimageParams {
    fn default() -> Self {
        Self { weight: 5.0, max_num_iter: 100, eps: 1e-3, isotropic: true }
    }
}

impl SkimageParams {
    /// Range-checks every value.
    pub fn validate(&self) -> Result<(), Invalid> {
        positive("weight", self.weight)?;
        count_in("max_num_iter", self.max_num_iter, 0, 100_000_000)?;
        non_negative("eps", self.eps)?;
        Ok(())
    }

    /// Split penalty λ = 2·weight used by scikit-image.
    pub fn lambda(&self) -> f64 {
        2.0 * self.weight
    }

    /// The [`TvParams`] of our split-Bregman solver with the same μ, λ,
    /// tolerance and iteration cap (`max_iter` at least 1).
    pub fn tv_params(&self) -> TvParams {
        TvParams {
            method: if self.isotropic { TvMethod::Isotropic } else { TvMethod::Anisotropic },
            mu: self.weight,
            lambda: self.lambda(),
            tol: self.eps,
            max_iter: self.max_num_iter.max(1),
            inner_sweeps: 1,
            solver: super::TvSolver::SplitBregman,
            ..TvParams::default()
        }
    }
}

/// Padded state and row scratch of the scikit-image iteration.
#[derive(Clone, Debug, Default)]
pub struct SkimageWorkspace {
    /// `u` on the `(ny+2) × (nx+2)` padded grid.
    u: Vec<f64>,
    /// `e = d − b` and `b`, padded like `u` (ghost entries stay 0).
    ex: Vec<f64>,
    ey: Vec<f64>,
    bx: Vec<f64>,
    by: Vec<f64>,
    /// New `e`, `b` of the current row, indexed like a padded row.
    ex_new: Vec<f64>,
    ey_new: Vec<f64>,
    bx_new: Vec<f64>,
    by_new: Vec<f64>,
    rhs: Vec<f64>,
    scratch: Vec<f64>,
}

/// `skimage.restoration.denoise_tv_bregman(image, weight, max_num_iter, eps,
/// isotropic)` for a 2D field (`image[j, i]` = `Field2::get(i, j)`).
pub fn denoise_tv_bregman(image: &Field2, p: &SkimageParams) -> Result<(Field2, TvReport), DenoiseError> {
    let mut out = Field2::zeros(0, 0, image.dx);
    let report = denoise_tv_bregman_into(image, p, &mut SkimageWorkspace::default(), &mut out)?;
    Ok((out, report))
}

/// [`denoise_tv_bregman`] into `out` with a reusable workspace.
pub fn denoise_tv_bregman_into(
    image: &Field2,
    p: &SkimageParams,
    ws: &mut SkimageWorkspace,
    out: &mut Field2,
) -> Result<TvReport, DenoiseError> {
    p.validate()?;
    check_input(image)?;
    if image.nx < 2 || image.ny < 2 {
        return Err(DenoiseError::TooSmall {
            nx: image.nx,
            ny: image.ny,
            what: "scikit-image mode needs at least 2 rows and 2 columns",
        });
    }
    let report = ws.solve(image, p);
    super::reshape_like(out, image);
    ws.copy_interior(&mut out.data, image.nx, image.ny);
    check_output(report, out)
}

impl SkimageWorkspace {
    fn solve(&mut self, image: &Field2, p: &SkimageParams) -> TvReport {
        let (nx, ny) = (image.nx, image.ny);
        self.reset(image);
        let (mu, lam) = (p.weight, p.lambda());
        let mut report = TvReport { iterations: 0, final_change: f64::INFINITY, converged: false, error_bound: None };
        let mut rmse = f64::MAX;
        let mut i = 0;
        while i < p.max_num_iter && rmse > p.eps {
            rmse = (self.sweep(&image.data, nx, ny, mu, lam, p.isotropic) / (nx * ny) as f64).sqrt();
            i += 1;
            report = TvReport { iterations: i, final_change: rmse, converged: rmse <= p.eps, error_bound: None };
        }
        report
    }

    /// Padded copy of the image with scikit-image's ghost values, zero d, b.
    fn reset(&mut self, image: &Field2) {
        let (nx, ny) = (image.nx, image.ny);
        let w = nx + 2;
        let len = w * (ny + 2);
        for v in [&mut self.u, &mut self.ex, &mut self.ey, &mut self.bx, &mut self.by] {
            v.clear();
            v.resize(len, 0.0);
        }
        for v in
            [&mut self.ex_new, &mut self.ey_new, &mut self.bx_new, &mut self.by_new, &mut self.rhs, &mut self.scratch]
        {
            v.clear();
            v.resize(w, 0.0);
        }
        let g = |i: usize, j: usize| image.data[j * nx + i];
        let u = &mut self.u;
        for j in 0..ny {
            for i in 0..nx {
                u[(j + 1) * w + i + 1] = g(i, j);
            }
            u[(j + 1) * w] = g(1, j); // left ghost: column 1 (reflect)
            u[(j + 1) * w + nx + 1] = g(nx - 1, j); // right ghost: last column (replicate)
        }
        for i in 0..nx {
            u[i + 1] = g(i, 1); // top ghost: row 1 (reflect)
            u[(ny + 1) * w + i + 1] = g(i, ny - 1); // bottom ghost: last row (replicate)
        }
    }

    fn copy_interior(&self, out: &mut [f64], nx: usize, ny: usize) {
        let w = nx + 2;
        for j in 0..ny {
            out[j * nx..(j + 1) * nx].copy_from_slice(&self.u[(j + 1) * w + 1..(j + 1) * w + 1 + nx]);
        }
    }

    /// One scikit-image sweep; returns `Σ (u_new − u_old)²`.
    fn sweep(&mut self, g: &[f64], nx: usize, ny: usize, mu: f64, lam: f64, isotropic: bool) -> f64 {
        let w = nx + 2;
        let inv_norm = 1.0 / (mu + 4.0 * lam);
        let a = lam * inv_norm;
        let gamma = 1.0 / lam;
        let mut sq = 0.0;
        for r in 1..=ny {
            let (o, up, dn) = (r * w, (r - 1) * w, (r + 1) * w);
            // Steps 3–4 for the whole row: they read u, b before the row's update.
            {
                let (u, u_right, u_dn) =
                    (&self.u[o + 1..o + 1 + nx], &self.u[o + 2..o + 2 + nx], &self.u[dn + 1..dn + 1 + nx]);
                let (bx, by) = (&self.bx[o + 1..o + 1 + nx], &self.by[o + 1..o + 1 + nx]);
                let out = RowOut {
                    ex: &mut self.ex_new[1..=nx],
                    ey: &mut self.ey_new[1..=nx],
                    bx: &mut self.bx_new[1..=nx],
                    by: &mut self.by_new[1..=nx],
                };
                if isotropic {
                    d_update_row(u, u_right, u_dn, bx, by, out, |tx, ty| {
                        let sl = (tx * tx + ty * ty).sqrt() * lam;
                        let q = sl / (sl + 1.0);
                        (q * tx, q * ty)
                    });
                } else {
                    d_update_row(u, u_right, u_dn, bx, by, out, |tx, ty| (shrink(tx, gamma), shrink(ty, gamma)));
                }
            }
            // Step 2, all but the left neighbour: e^x_{c−1} is new (this row), e^y_{r−1} new (row above).
            {
                let (u_right, u_up, u_dn) =
                    (&self.u[o + 2..o + 2 + nx], &self.u[up + 1..up + 1 + nx], &self.u[dn + 1..dn + 1 + nx]);
                let (ex, ey, ey_up) =
                    (&self.ex[o + 1..o + 1 + nx], &self.ey[o + 1..o + 1 + nx], &self.ey[up + 1..up + 1 + nx]);
                let (ex_left, gr, rhs) = (&self.ex_new[..nx], &g[(r - 1) * nx..r * nx], &mut self.rhs[1..=nx]);
                for c in 0..nx {
                    let sum = u_dn[c] + u_up[c] + u_right[c] + ex_left[c] - ex[c] + ey_up[c] - ey[c];
                    rhs[c] = (lam * sum + mu * gr[c]) * inv_norm;
                }
            }
            // Step 2, the recurrence along the row (u[o] is the fixed left ghost).
            {
                let row = &mut self.u[o..o + w];
                let left = row[0];
                sq += recurrence::solve(&mut row[1..=nx], &self.rhs[1..=nx], a, left, &mut self.scratch);
            }
            for (dst, src) in [
                (&mut self.ex, &self.ex_new),
                (&mut self.ey, &self.ey_new),
                (&mut self.bx, &self.bx_new),
                (&mut self.by, &self.by_new),
            ] {
                dst[o + 1..o + 1 + nx].copy_from_slice(&src[1..=nx]);
            }
        }
        sq
    }
}

#[cfg(test)]
impl SkimageWorkspace {
    pub(crate) fn buffer_addresses(&self) -> Vec<usize> {
        [
            &self.u,
            &self.ex,
            &self.ey,
            &self.bx,
            &self.by,
            &self.ex_new,
            &self.ey_new,
            &self.bx_new,
            &self.by_new,
            &self.rhs,
            &self.scratch,
        ]
        .iter()
        .map(|v| v.as_ptr() as usize)
        .collect()
    }
}

/// The new `e`, `b` of one row.
struct RowOut<'a> {
    ex: &'a mut [f64],
    ey: &'a mut [f64],
    bx: &'a mut [f64],
    by: &'a mut [f64],
}

/// scikit-image's steps 3–4 (module docs) for one row, from `u` before the
/// row's update (`u_right`, `u_dn`: the right and lower neighbours) and the
/// old `b`; `d_of` maps `t = ∇u + b` to `d`.
#[inline(always)]
fn d_update_row(
    u: &[f64],
    u_right: &[f64],
    u_dn: &[f64],
    bx: &[f64],
    by: &[f64],
    out: RowOut<'_>,
    d_of: impl Fn(f64, f64) -> (f64, f64),
) {
    let n = u.len();
    let (u_right, u_dn, bx, by) = (&u_right[..n], &u_dn[..n], &bx[..n], &by[..n]);
    let (exn, eyn, bxn, byn) = (&mut out.ex[..n], &mut out.ey[..n], &mut out.bx[..n], &mut out.by[..n]);
    for c in 0..n {
        let ux = u_right[c] - u[c];
        let uy = u_dn[c] - u[c];
        let (dxx, dyy) = d_of(ux + bx[c], uy + by[c]);
        bxn[c] = bx[c] + (ux - dxx);
        byn[c] = by[c] + (uy - dyy);
        exn[c] = dxx - bxn[c];
        eyn[c] = dyy - byn[c];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field_io::parse_npy;

    #[derive(serde::Deserialize)]
    struct Case {
        name: String,
        input: String,
        output: String,
        weight: f64,
        max_num_iter: usize,
        eps: f64,
        isotropic: bool,
        iterations: usize,
    }

    fn testdata(name: &str) -> &'static [u8] {
        match name {
            "input.npy" => include_bytes!("testdata/input.npy"),
            "iso.npy" => include_bytes!("testdata/iso.npy"),
            "aniso.npy" => include_bytes!("testdata/aniso.npy"),
            "iso_capped.npy" => include_bytes!("testdata/iso_capped.npy"),
            "aniso_w1.npy" => include_bytes!("testdata/aniso_w1.npy"),
            "aniso_converged.npy" => include_bytes!("testdata/aniso_converged.npy"),
            other => panic!("no test data {other}"),
        }
    }

    /// Output of scikit-image 0.26 itself (tools/skimage_ref.py), not of our code.
    #[test]
    fn reproduces_scikit_image() {
        let cases: Vec<Case> = serde_json::from_str(include_str!("testdata/skimage_ref.json")).unwrap();
        assert!(cases.len() >= 4);
        for case in cases {
            let input = parse_npy(testdata(&case.input)).unwrap();
            let expect = parse_npy(testdata(&case.output)).unwrap();
            assert!(input.nx != input.ny, "use a non-square image to catch transpositions");
            let p = SkimageParams {
                weight: case.weight,
                max_num_iter: case.max_num_iter,
                eps: case.eps,
                isotropic: case.isotropic,
            };
            let (out, report) = denoise_tv_bregman(&input, &p).unwrap();
            let max = out.data.iter().zip(&expect.data).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            eprintln!(
                "{}: {} sweeps (scikit-image {}), max |ours - skimage| = {max:.1e}",
                case.name, report.iterations, case.iterations
            );
            assert_eq!(report.iterations, case.iterations, "{}", case.name);
            assert!(max <= 1e-10, "{}: {max}", case.name);
            // Changing the result visibly (it is not a near-identity) rules
            // out a trivially passing comparison.
            assert!(out.rms_diff(&input) > 1e-2, "{}", case.name);
        }
    }

    /// `weight` is the fidelity μ of `TV + μ/2‖u − g‖²`, not 2·weight as
    /// scikit-image's docstring implies: scikit-image's converged
    /// anisotropic result (its iteration's fixed point, stored) is matched
    /// far better by our exact anisotropic ROF minimiser with μ = weight than
    /// with μ = 2·weight or weight/2. Only pixels ≥ 4 from the border are
    /// compared, as the boundary conditions differ (module docs); there the
    /// RMS difference is measured at 1e-2 for μ = weight and 9e-2 / 1.9e-1 for
    /// the others, so a factor 4 separates them safely.
    #[test]
    fn weight_is_the_fidelity_mu() {
        let g = parse_npy(testdata("input.npy")).unwrap();
        let sk = parse_npy(testdata("aniso_converged.npy")).unwrap();
        let weight = 2.0; // as in skimage_ref.json's "aniso_converged"
        let interior_rms = |mu: f64| {
            let p = TvParams {
                method: TvMethod::Anisotropic,
                mu,
                lambda: 2.0 * weight,
                tol: 1e-12,
                max_iter: 1_000_000,
                inner_sweeps: 1,
                solver: super::super::TvSolver::SplitBregman,
                ..TvParams::default()
            };
            let (u, _) = super::super::denoise(&g, &p).unwrap();
            let m = 4;
            let mut sum = 0.0;
            let mut count = 0;
            for j in m..g.ny - m {
                for i in m..g.nx - m {
                    sum += (u.get(i, j) - sk.get(i, j)).powi(2);
                    count += 1;
                }
            }
            (sum / count as f64).sqrt()
        };
        let (at_weight, at_double, at_half) =
            (interior_rms(weight), interior_rms(2.0 * weight), interior_rms(0.5 * weight));
        eprintln!(
            "interior RMS vs scikit-image: mu = weight {at_weight:.2e}, 2 weight {at_double:.2e}, weight/2 {at_half:.2e}"
        );
        assert!(4.0 * at_weight < at_double && 4.0 * at_weight < at_half);
    }

    #[test]
    fn rejects_bad_input() {
        let f = Field2::zeros(1, 5, 1.0);
        assert!(matches!(denoise_tv_bregman(&f, &SkimageParams::default()), Err(DenoiseError::TooSmall { .. })));
        let f = Field2::zeros(3, 3, 1.0);
        let p = SkimageParams { weight: 0.0, ..Default::default() };
        assert!(matches!(denoise_tv_bregman(&f, &p), Err(DenoiseError::Invalid(e)) if e.key == "weight"));
        assert!(toml::from_str::<SkimageParams>("lambda = 1.0").is_err());
        let p = SkimageParams { max_num_iter: 0, ..Default::default() };
        let (u, r) = denoise_tv_bregman(&Field2::from_fn(3, 3, 1.0, |i, j| (i * j) as f64), &p).unwrap();
        assert_eq!((r.iterations, r.converged), (0, false));
        assert_eq!(u.data, vec![0.0, 0.0, 0.0, 0.0, 1.0, 2.0, 0.0, 2.0, 4.0]);
    }
}
