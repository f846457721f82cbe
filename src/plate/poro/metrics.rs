//! What the poroelastic film reports: the colony's spread radius and
//! height, the contents and the intake, and the fields shown as images.

use super::stage::PoroStage;
use crate::field::Field2;

/// Scalar metrics of the film's water.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoroMetrics {
    /// `√(2 Σ r² (h − h_p)₊ / Σ (h − h_p)₊)` (length units, from the grid
    /// centre): the radius of a uniform disc with the same second moment of
    /// its thickness above the precursor.
    pub spread_radius: f64,
    /// Thickness `h` at the grid centre.
    pub height_center: f64,
    /// Largest thickness.
    pub height_max: f64,
    /// Mean liquid fraction weighted by `(h − h_p)₊`.
    pub mean_phi: f64,
    /// Largest liquid fraction.
    pub max_phi: f64,
    /// Liquid volume `Σ w dx²`.
    pub liquid_volume: f64,
    /// Solid volume `Σ s dx²`.
    pub solid_volume: f64,
    /// Liquid volume that entered through the agar so far.
    pub intake_volume: f64,
    /// Total intake rate of the last step, `Σ J dx²`.
    pub intake_rate: f64,
}

/// The metrics of `stage`.
pub fn metrics(stage: &PoroStage) -> PoroMetrics {
    let f = &stage.film;
    let (n, dx) = (f.n, f.dx);
    let hp = stage.precursor_thickness();
    let c = 0.5 * n as f64;
    let (mut m0, mut m2, mut mphi, mut hmax, mut pmax, mut rate) = (0.0, 0.0, 0.0, 0.0f64, 0.0f64, 0.0);
    for k in 0..n * n {
        let (i, j) = ((k % n) as f64, (k / n) as f64);
        let h = f.height(k);
        let phi = f.phi(k);
        let wgt = (h - hp).max(0.0);
        let r2 = ((i - c).powi(2) + (j - c).powi(2)) * dx * dx;
        m0 += wgt;
        m2 += wgt * r2;
        mphi += wgt * phi;
        hmax = hmax.max(h);
        pmax = pmax.max(phi);
        rate += f.intake[k];
    }
    let (solid, liquid, _) = f.totals();
    let centre = (n / 2) * n + n / 2;
    PoroMetrics {
        spread_radius: if m0 > 0.0 { (2.0 * m2 / m0).sqrt() } else { 0.0 },
        height_center: f.height(centre),
        height_max: hmax,
        mean_phi: if m0 > 0.0 { mphi / m0 } else { f.law.phi0 },
        max_phi: pmax,
        liquid_volume: liquid,
        solid_volume: solid,
        intake_volume: f.intake_volume,
        intake_rate: rate * dx * dx,
    }
}

/// Fields for images: liquid fraction `φ`, thickness `h`, intake `J`, and
/// the liquid flux `φF + Q` of the last step (components and magnitude, at
/// cell centres: the mean of the two faces).
pub fn fields(stage: &PoroStage) -> Vec<(&'static str, Field2)> {
    let f = &stage.film;
    let (n, dx) = (f.n, f.dx);
    let phi = Field2::from_fn(n, n, dx, |i, j| f.phi(j * n + i));
    let h = Field2::from_fn(n, n, dx, |i, j| f.height(j * n + i));
    let intake = Field2 { data: f.intake.clone(), nx: n, ny: n, dx };
    let (qx, qy) = f.liquid_flux();
    let q = Field2 { data: qx.data.iter().zip(&qy.data).map(|(a, b)| a.hypot(*b)).collect(), ..qx.clone() };
    vec![("liquid_fraction", phi), ("thickness", h), ("intake", intake), ("flux_x", qx), ("flux_y", qy), ("flux", q)]
}

/// RMS of the deflection `xi` over the core `r < r_in − edge` and over the
/// ring `r_in + edge < r < r_out − edge` of a ring matrix profile (length
/// units from the grid centre); `None` for a uniform matrix.
pub fn core_ring_rms(stage: &PoroStage, xi: &Field2) -> Option<(f64, f64)> {
    let super::params::MatrixProfile::Ring { r_in, r_out, edge, .. } = stage.params.matrix else { return None };
    let (n, dx) = (xi.nx, xi.dx);
    let c = 0.5 * n as f64;
    let (mut core, mut nc, mut ring, mut nr) = (0.0, 0usize, 0.0, 0usize);
    for j in 0..n {
        for i in 0..n {
            let r = ((i as f64 - c).powi(2) + (j as f64 - c).powi(2)).sqrt() * dx;
            let v = xi.get(i, j);
            if r < r_in - edge {
                (core, nc) = (core + v * v, nc + 1);
            } else if r > r_in + edge && r < r_out - edge {
                (ring, nr) = (ring + v * v, nr + 1);
            }
        }
    }
    let rms = |s: f64, k: usize| if k > 0 { (s / k as f64).sqrt() } else { 0.0 };
    Some((rms(core, nc), rms(ring, nr)))
}
