//! Twist: energy, the quasistatic solve for the twist angles, and the
//! holonomy force that a clamped twisted rod exerts on its centreline.
//!
//! Twist energy (paper eq. energydiscrete, first sum; Bergou et al. 2008
//! eq. 6 with mᵢ = θⁱ − θⁱ⁻¹):
//! `E_t = Σᵢ₌₁ⁿ β (θⁱ − θⁱ⁻¹)² / ℓ̄ᵢ`, with ℓ̄ᵢ the Voronoi length
//! `|ēⁱ⁻¹| + |ēⁱ|`. Normalisation: for a uniform twist Θ between the end
//! edges this is `β Θ² / (2 L_θ)`, where `L_θ = Σᵢ ℓ̄ᵢ / 2` is the distance
//! along the rod between the *midpoints* of edges 0 and n (θ lives on
//! edges). That is the continuum `½ β ∫ τ² ds` over that length.
//!
//! Quasistatic twist (paper eq. quasistaticdiscrete, Bergou §5):
//! `∂E/∂θⁱ = 0` for every edge not held by a clamp, solved by Newton's
//! method on the tridiagonal Hessian. For the isotropic, naturally straight
//! rod the bending energy does not depend on θ, the system is linear, and
//! Newton converges in one iteration; the loop checks that and reports a
//! miss.
//!
//! Holonomy (Bergou §6–7): θⁿ of a clamped end is measured from the Bishop
//! vector uⁿ, which depends on the whole centreline through parallel
//! transport. With the free angles at equilibrium, the total derivative is
//! `dE/dx = ∂E/∂x + (∂E/∂θⁿ) ∂θⁿ/∂x`, and for space-parallel transport
//! `∂θⁿ/∂eⁱ⁻¹ = (κb)ᵢ/(2|eⁱ⁻¹|)`, `∂θⁿ/∂eⁱ = (κb)ᵢ/(2|eⁱ|)` summed over the
//! vertices, with the geometric curvature binormal (exact for any edge
//! lengths; checked against finite differences in the tests).

use super::geometry::{Geometry, voronoi};
use super::state::Rod;
use crate::math::{DVec3, Tridiagonal, signed_angle, wrap_angle};

/// Outcome of one quasistatic twist solve.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TwistReport {
    /// Newton iterations taken.
    pub iterations: u32,
    /// Final residual `max |∂E/∂θⁱ| ℓ̄ᵢ / (2β)` \[rad\].
    pub residual: f64,
}

/// The twist solve failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum TwistError {
    /// Newton did not reach the tolerance within the iteration cap.
    #[error(
        "quasistatic twist solve: residual {residual:e} rad after {iterations} Newton iterations (tolerance {tol:e})"
    )]
    NotConverged {
        /// Iterations taken.
        iterations: u32,
        /// Residual reached.
        residual: f64,
        /// Tolerance asked for.
        tol: f64,
    },
    /// The Hessian was singular (a reference length of zero).
    #[error("quasistatic twist solve: singular Hessian at edge {edge}")]
    Singular {
        /// Edge at which elimination failed.
        edge: usize,
    },
}

/// Twist energy `Σᵢ β (θⁱ − θⁱ⁻¹)² / ℓ̄ᵢ`.
pub fn energy(theta: &[f64], rest: &[f64], beta: f64) -> f64 {
    (1..theta.len()).map(|i| beta * (theta[i] - theta[i - 1]).powi(2) / voronoi(rest, i)).sum()
}

/// ∂E_t/∂θᵏ.
#[inline]
fn gradient(theta: &[f64], rest: &[f64], beta: f64, k: usize) -> f64 {
    let mut g = 0.0;
    if k >= 1 {
        g += 2.0 * beta * (theta[k] - theta[k - 1]) / voronoi(rest, k);
    }
    if k + 1 < theta.len() {
        g -= 2.0 * beta * (theta[k + 1] - theta[k]) / voronoi(rest, k + 1);
    }
    g
}

/// Updates the unwrapped angle from the Bishop vector uⁿ to the end clamp's
/// `d1`, choosing the branch nearest the previous value.
pub fn update_end_holonomy(rod: &mut Rod, geo: &Geometry) {
    if let Some(c) = rod.clamp_end {
        let n = rod.edges() - 1;
        let a = signed_angle(geo.u[n], c.d1, geo.t[n]);
        rod.end_holonomy += wrap_angle(a - rod.end_holonomy);
    }
}

/// Reusable solver for the quasistatic twist angles.
#[derive(Clone, Debug, Default)]
pub struct TwistSolver {
    system: Tridiagonal,
}

impl TwistSolver {
    /// Sets the clamped angles from the clamps at time `rod.time` and solves
    /// `∂E/∂θⁱ = 0` for the free edges. Call after [`update_end_holonomy`].
    ///
    /// With no clamp there is nothing to hold the twist and θ ≡ 0; with one
    /// clamp the free rod untwists and θ ≡ θ_clamp.
    pub fn solve(&mut self, rod: &mut Rod, beta: f64, tol: f64, max_iter: u32) -> Result<TwistReport, TwistError> {
        let ne = rod.edges();
        let t = rod.time;
        let start = rod.clamp_start.map(|c| c.angle(t));
        let end = rod.clamp_end.map(|c| c.angle(t) + rod.end_holonomy);
        match (start, end) {
            (None, None) => {
                rod.theta.iter_mut().for_each(|th| *th = 0.0);
                return Ok(TwistReport::default());
            }
            (Some(a), None) | (None, Some(a)) => {
                rod.theta.iter_mut().for_each(|th| *th = a);
                return Ok(TwistReport::default());
            }
            (Some(a), Some(b)) => {
                rod.theta[0] = a;
                rod.theta[ne - 1] = b;
            }
        }
        // Unknowns: edges 1 … ne−2.
        let m = ne.saturating_sub(2);
        if m == 0 {
            return Ok(TwistReport::default());
        }
        let scale = |rest: &[f64], k: usize| voronoi(rest, k).min(voronoi(rest, k + 1)) / (2.0 * beta);
        let mut residual = (1..ne - 1)
            .map(|k| (gradient(&rod.theta, &rod.rest, beta, k) * scale(&rod.rest, k)).abs())
            .fold(0.0, f64::max);
        let mut iterations = 0;
        while residual > tol {
            if iterations >= max_iter {
                return Err(TwistError::NotConverged { iterations, residual, tol });
            }
            let s = &mut self.system;
            s.reset(m);
            for r in 0..m {
                let k = r + 1;
                let (il, ir) = (1.0 / voronoi(&rod.rest, k), 1.0 / voronoi(&rod.rest, k + 1));
                s.diag[r] = 2.0 * beta * (il + ir);
                s.set_symmetric_off(r, -2.0 * beta * ir);
                s.rhs[r] = -gradient(&rod.theta, &rod.rest, beta, k);
            }
            s.solve().map_err(|e| TwistError::Singular { edge: e.row + 1 })?;
            for r in 0..m {
                rod.theta[r + 1] += s.rhs[r];
            }
            iterations += 1;
            residual = (1..ne - 1)
                .map(|k| (gradient(&rod.theta, &rod.rest, beta, k) * scale(&rod.rest, k)).abs())
                .fold(0.0, f64::max);
        }
        Ok(TwistReport { iterations, residual })
    }
}

/// `[∂E/∂θ⁰, ∂E/∂θⁿ]`: the twisting moments about the end tangents that
/// the two clamps exert on the rod (both zero unless both ends are
/// clamped; a lone clamp lets the twist out).
pub fn clamp_torques(rod: &Rod, beta: f64) -> [f64; 2] {
    if rod.clamp_start.is_none() || rod.clamp_end.is_none() {
        return [0.0, 0.0];
    }
    let start = -2.0 * beta * (rod.theta[1] - rod.theta[0]) / voronoi(&rod.rest, 1);
    [start, end_torque(rod, beta)]
}

/// The torque `∂E/∂θⁿ` at a clamped end edge n (zero unless both ends are clamped).
pub fn end_torque(rod: &Rod, beta: f64) -> f64 {
    if rod.clamp_start.is_none() || rod.clamp_end.is_none() {
        return 0.0;
    }
    let n = rod.edges() - 1;
    2.0 * beta * (rod.theta[n] - rod.theta[n - 1]) / voronoi(&rod.rest, n)
}

/// Adds the holonomy force `−(∂E/∂θⁿ) ∂θⁿ/∂x` of a rod clamped (and twisted)
/// at both ends. Zero unless both ends are clamped.
pub fn add_holonomy_forces(rod: &Rod, geo: &Geometry, beta: f64, force: &mut [DVec3]) {
    let torque = end_torque(rod, beta);
    if torque == 0.0 {
        return;
    }
    for i in 1..rod.edges() {
        let kb = geo.kb_unit[i];
        let ga = kb / (2.0 * geo.len[i - 1]);
        let gb = kb / (2.0 * geo.len[i]);
        // ∂θⁿ/∂xⁱ⁻¹ = −ga, ∂θⁿ/∂xⁱ = ga − gb, ∂θⁿ/∂xⁱ⁺¹ = gb; force = −torque × that.
        force[i - 1] += torque * ga;
        force[i] -= torque * (ga - gb);
        force[i + 1] -= torque * gb;
    }
}
