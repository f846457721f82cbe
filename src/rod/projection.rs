//! Fast manifold projection onto the inextensibility constraints
//! (Goldenthal, Harmon, Fattal, Bercovier, Grinspun 2007, "Efficient
//! simulation of inextensible cloth", §4 and Algorithm 1; paper eqs.
//! multipliers, multipliers2).
//!
//! Constraints, one per edge (paper §2.2.3): `Cᵢ(y) = |eⁱ|²/|ēⁱ| − |ēⁱ|`.
//! Starting from the unconstrained Verlet prediction `y₀ = x̃`, each
//! iteration solves
//! `h² ∇C(yⱼ) M⁻¹ ∇C(yⱼ)ᵀ δλ = C(yⱼ)` and sets
//! `yⱼ₊₁ = yⱼ − h² M⁻¹ ∇C(yⱼ)ᵀ δλ`, until `maxᵢ |Cᵢ|/|ēⁱ| ≤ tol` (and at
//! least [`Projector::min_iterations`] iterations).
//!
//! For an open chain each constraint involves two neighbouring nodes, so
//! the matrix is tridiagonal and is solved in O(n) by the Thomas algorithm.
//! The factor h² cancels between the two equations, and so does a uniform
//! node mass; what remains is the per-node movement filter [`Dof`], which
//! is how clamps (zero inverse mass), sliding clamps and wall contacts
//! enter. An edge whose two nodes are both fixed has no unknown and is
//! skipped.
//!
//! Two choices of constraint direction are offered ([`ProjectionMethod`]):
//! - `fast`: the gradient at the current iterate, `∇C(yⱼ)`, as printed in
//!   the paper and in Goldenthal's Algorithm 1. It approximates the
//!   implicit-constraint-direction projection, which is robust but
//!   dissipates energy at first order in h (measured: about 12% of the
//!   mechanical energy over 10⁵ steps of a free rod at a fifth of the
//!   stability limit, halving with h);
//! - `symplectic`: the gradient at the start of the step, `∇C(xₖ)`, held
//!   fixed while Newton's method solves `C(x̃ − M⁻¹∇C(xₖ)ᵀλ) = 0` (SHAKE,
//!   Ryckaert, Ciccotti & Berendsen 1977). With the Verlet prediction this
//!   is the symplectic, time-reversible SHAKE integrator: energy oscillates
//!   but does not drift. Its Jacobian `∇C(yⱼ) M⁻¹ ∇C(xₖ)ᵀ` is tridiagonal
//!   but not symmetric, still solved in O(n). Should Newton fail to
//!   converge in half the iteration cap (very large steps), the remaining
//!   iterations fall back to `fast`, and the fallback is counted.
//!
//! The multipliers are kept: [`Projector::edge_corrections`] is, per edge,
//! the sum over the iterations of its correction `2 dⁱ δλᵢ / |ēⁱ|`, from
//! which the constraint forces (edge tensions, the reactions at held ends,
//! [`super::reaction`]) follow.
//!
//! Walls handled by projection (paper §2.2.4, "set the position equal to
//! the effective maximum radius") are enforced inside the same loop: before
//! each iteration, nodes beyond the wall are put back on it and may then
//! only slide along it, so that the final positions satisfy both sets of
//! constraints.

use super::dof::Dof;
use crate::math::{DVec3, Tridiagonal};
use serde::{Deserialize, Serialize};

/// Which constraint direction the projection uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ProjectionMethod {
    /// SHAKE directions ∇C(xₖ): symplectic, no energy drift.
    #[default]
    Symplectic,
    /// Goldenthal's fast projection, directions ∇C(yⱼ): first-order dissipative.
    Fast,
}

/// Outcome of one projection.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProjectionReport {
    /// Newton iterations taken.
    pub iterations: u32,
    /// Final residual `maxᵢ |Cᵢ|/|ēⁱ|` (≈ twice the largest edge strain).
    pub residual: f64,
    /// Edge at which the residual is largest.
    pub worst_edge: usize,
    /// True when the symplectic iteration fell back to fast projection.
    pub fell_back: bool,
}

/// The projection failed to converge.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum ProjectionError {
    /// Iteration cap reached.
    #[error(
        "inextensibility projection: residual {residual:e} at edge {edge} after {iterations} iterations (tolerance {tol:e})"
    )]
    NotConverged {
        /// Iterations taken.
        iterations: u32,
        /// Residual reached.
        residual: f64,
        /// Worst edge.
        edge: usize,
        /// Tolerance asked for.
        tol: f64,
    },
    /// The constraint system was singular.
    #[error("inextensibility projection: singular system at edge {edge}")]
    Singular {
        /// Edge at which elimination failed.
        edge: usize,
    },
}

/// Something that keeps nodes on the allowed side of a wall by moving them.
pub trait PositionConstraint {
    /// Called once per projection, before the first `enforce`.
    fn begin(&mut self, _nodes: usize) {}
    /// Moves every node of `y` that violates the constraint back onto it and
    /// restricts its filter in `dof` (a copy of the base filters) to motion
    /// along the wall. Returns the number of nodes moved.
    fn enforce(&mut self, y: &mut [DVec3], dof: &mut [Dof]) -> usize;
}

/// Reusable buffers for the projection.
#[derive(Clone, Debug, Default)]
pub struct Projector {
    /// Newton iterations taken even when the prediction is already within
    /// the tolerance (default 0). With 0, such a step lets the edges drift
    /// within the tolerance and leaves its multipliers at zero; with 1 the
    /// multipliers ([`Self::edge_corrections`]) are every step's constraint
    /// forces, which the reactions at held ends need.
    pub min_iterations: u32,
    e: Vec<DVec3>,
    e_start: Vec<DVec3>,
    corrections: Vec<DVec3>,
    c: Vec<f64>,
    dof: Vec<Dof>,
    system: Tridiagonal,
}

impl Projector {
    /// Projects `y` (modified in place) onto `|eⁱ| = |ēⁱ|` for all edges;
    /// `x_start` holds the positions at the start of the step (xₖ).
    #[allow(clippy::too_many_arguments)]
    pub fn project(
        &mut self,
        y: &mut [DVec3],
        x_start: &[DVec3],
        rest: &[f64],
        dof: &[Dof],
        method: ProjectionMethod,
        tol: f64,
        max_iter: u32,
        mut walls: Option<&mut dyn PositionConstraint>,
    ) -> Result<ProjectionReport, ProjectionError> {
        let ne = rest.len();
        self.e.resize(ne, DVec3::ZERO);
        self.c.resize(ne, 0.0);
        self.corrections.clear();
        self.corrections.resize(ne, DVec3::ZERO);
        self.dof.clear();
        self.dof.extend_from_slice(dof);
        let mut symplectic = method == ProjectionMethod::Symplectic;
        if symplectic {
            self.e_start.clear();
            self.e_start.extend(x_start.windows(2).map(|w| w[1] - w[0]));
        }
        if let Some(w) = walls.as_deref_mut() {
            w.begin(y.len());
        }
        let mut iterations = 0;
        let mut fell_back = false;
        loop {
            if let Some(w) = walls.as_deref_mut() {
                w.enforce(y, &mut self.dof);
            }
            let (residual, worst_edge) = self.residual(y, rest);
            if residual <= tol && iterations >= self.min_iterations {
                return Ok(ProjectionReport { iterations, residual, worst_edge, fell_back });
            }
            if iterations >= max_iter {
                return Err(ProjectionError::NotConverged { iterations, residual, edge: worst_edge, tol });
            }
            if symplectic && 2 * iterations >= max_iter {
                symplectic = false;
                fell_back = true;
            }
            self.newton_step(y, rest, symplectic)?;
            iterations += 1;
        }
    }

    /// Per edge i, the position correction its constraint made in the last
    /// projection, summed over the iterations: `cᵢ = Σⱼ 2 dⁱ δλᵢ / |ēⁱ|`
    /// (δλ the Newton updates of the system above, dⁱ the constraint
    /// direction of the iteration). The projection moved node i by `Pᵢ cᵢ`
    /// and node i+1 by `−Pᵢ₊₁ cᵢ` (plus the other edges' terms), the filters
    /// `P` zeroing it at held nodes. With the uniform node mass m and
    /// Verlet's `Δx = h² F / m`, the edge's constraint force over the step is
    /// `m cᵢ / h²` on node i and its opposite on node i+1: a tension
    /// `T = m cᵢ·tⁱ / h²` (positive when the edge pulls its nodes together),
    /// that is `2 m λ̂ᵢ |eⁱ| / (h² |ēⁱ|)` with λ̂ = Σ δλ.
    pub fn edge_corrections(&self) -> &[DVec3] {
        &self.corrections
    }

    /// Evaluates edges and constraints at `y`; returns the largest
    /// `|Cᵢ|/|ēⁱ|` over edges that can move, and where it is.
    fn residual(&mut self, y: &[DVec3], rest: &[f64]) -> (f64, usize) {
        let mut worst = (0.0, 0);
        for i in 0..rest.len() {
            let e = y[i + 1] - y[i];
            self.e[i] = e;
            self.c[i] = e.length_squared() / rest[i] - rest[i];
            if self.dof[i].is_fixed() && self.dof[i + 1].is_fixed() {
                continue;
            }
            let r = (self.c[i] / rest[i]).abs();
            // `!(r <= worst)` also catches NaN, which must never pass as converged.
            if !(r <= worst.0) {
                worst = (r, i);
            }
        }
        worst
    }

    /// One Newton iteration at the current `y`: correction along the
    /// constraint gradients at xₖ (symplectic) or at `y` (fast).
    ///
    /// With `e` the edges at `y` and `d` those of the direction,
    /// `Jᵢᵢ = 4/|ēⁱ|² (eⁱ·Pᵢ₊₁dⁱ + eⁱ·Pᵢdⁱ)`,
    /// `Jᵢ,ᵢ₊₁ = −4 eⁱ·Pᵢ₊₁dⁱ⁺¹/(|ēⁱ||ēⁱ⁺¹|)`,
    /// `Jᵢ₊₁,ᵢ = −4 eⁱ⁺¹·Pᵢ₊₁dⁱ/(|ēⁱ||ēⁱ⁺¹|)`, with `Pₖ` node k's filter,
    /// since `∂Cᵢ/∂xⁱ⁺¹ = 2eⁱ/|ēⁱ| = −∂Cᵢ/∂xⁱ`.
    fn newton_step(&mut self, y: &mut [DVec3], rest: &[f64], symplectic: bool) -> Result<(), ProjectionError> {
        let ne = rest.len();
        let (e, dof) = (&self.e, &self.dof);
        let d = if symplectic { &self.e_start } else { &self.e };
        let s = &mut self.system;
        s.reset(ne);
        for i in 0..ne {
            let (p0, p1) = (dof[i], dof[i + 1]);
            if p0.is_fixed() && p1.is_fixed() {
                s.diag[i] = 1.0;
                continue;
            }
            let (ei, di) = (e[i], d[i]);
            s.diag[i] = 4.0 / (rest[i] * rest[i]) * (ei.dot(p1.project(di)) + ei.dot(p0.project(di)));
            if i + 1 < ne {
                let k = -4.0 / (rest[i] * rest[i + 1]);
                s.upper[i] = k * ei.dot(p1.project(d[i + 1]));
                s.lower[i] = k * e[i + 1].dot(p1.project(di));
            }
            s.rhs[i] = self.c[i];
        }
        s.solve().map_err(|err| ProjectionError::Singular { edge: err.row })?;
        let dl = &s.rhs;
        // Edge k's correction q_k moves node k by +q_k and node k+1 by −q_k.
        let mut q_prev = DVec3::ZERO;
        for k in 0..y.len() {
            let q = if k < ne { 2.0 * d[k] / rest[k] * dl[k] } else { DVec3::ZERO };
            if k < ne {
                self.corrections[k] += q;
            }
            y[k] -= dof[k].project(q_prev - q);
            q_prev = q;
        }
        Ok(())
    }
}
