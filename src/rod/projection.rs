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
//! The factor h² cancels between the two equations; what remains is each
//! node's inverse mass wₖ = 1/mₖ times its movement filter [`Dof`], which
//! is how clamps (zero inverse mass), sliding clamps and contacts enter.
//! An edge whose two nodes are both fixed has no unknown and is skipped.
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
//! the effective maximum radius") and self-contact are enforced inside the
//! same loop ([`PositionConstraint`]): before each iteration, nodes beyond
//! a wall or overlapping another part of the rod are put back and may then
//! only slide along the contact, so that the final positions satisfy every
//! constraint.

use super::dof::Dof;
use crate::math::{DVec3, Tridiagonal};
use serde::{Deserialize, Serialize};

/// Which constraint direction the projection uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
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
    /// A contact was still violated at the iteration cap.
    #[error(
        "contact projection: edges {} and {} still overlap by {overlap:e} after {iterations} iterations",
        edges.0,
        edges.1
    )]
    ContactUnresolved {
        /// Iterations taken.
        iterations: u32,
        /// Overlap left beyond the tolerance \[length\].
        overlap: f64,
        /// The pair of edges (for a wall: the node, twice).
        edges: (usize, usize),
    },
}

/// Method, tolerance and iteration cap of the projection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectionSettings {
    /// Constraint directions.
    pub method: ProjectionMethod,
    /// Tolerance on `maxᵢ |Cᵢ|/|ēⁱ|`.
    pub tol: f64,
    /// Iteration cap.
    pub max_iter: u32,
}

/// The largest contact overlap a constraint left, and where.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Violation {
    /// Overlap beyond the constraint's tolerance \[length\] (0: satisfied).
    pub overlap: f64,
    /// The pair of edges (self-contact) or the node twice (walls).
    pub edges: (usize, usize),
}

impl Violation {
    /// Nothing violated.
    pub const NONE: Violation = Violation { overlap: 0.0, edges: (0, 0) };

    /// The larger of two violations.
    #[inline]
    pub fn max(self, other: Violation) -> Violation {
        if other.overlap > self.overlap { other } else { self }
    }
}

/// A contact that acted during the projection, for the velocity update:
/// the nodes it moved with their weights in the contact's relative
/// position (`n · Σ wₖ xₖ` is the gap), its unit normal, and its friction
/// coefficient.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveContact {
    /// Nodes (the first `count` are used).
    pub nodes: [usize; 4],
    /// Weights of the nodes in the relative position.
    pub weights: [f64; 4],
    /// Number of nodes: 1 (a wall) or 4 (two edges).
    pub count: usize,
    /// Unit normal, along which the gap opens.
    pub normal: DVec3,
    /// Coulomb friction coefficient (0: frictionless).
    pub friction: f64,
}

/// A position constraint enforced inside the projection: walls and
/// self-contact. It moves the nodes that violate it back onto it, records
/// those moves, and restricts their movement filters so that the
/// inextensibility iterations keep them there to first order.
pub trait PositionConstraint {
    /// Called once per projection, before the first `enforce`, with the
    /// positions at the start of the step, the prediction and the rest lengths.
    fn begin(&mut self, _x_start: &[DVec3], _y: &[DVec3], _rest: &[f64]) {}
    /// Moves the violating nodes of `y`, restricts their filters in `dof`
    /// (the working filters: the base ones plus the contacts so far), adds
    /// each move to `push`, and returns what it could not resolve. Moves
    /// respect the boundary conditions `base` only: a contact's own
    /// correction may leave another contact's plane, which the next sweep
    /// restores, while a correction filtered by a nearly parallel plane
    /// would need an unbounded move. `inv_mass` holds 1/mₖ.
    fn enforce(
        &mut self,
        y: &mut [DVec3],
        dof: &mut [Dof],
        base: &[Dof],
        inv_mass: &[f64],
        push: &mut [DVec3],
    ) -> Violation;
    /// The contacts that acted in this projection, appended to `out`.
    fn active(&self, _out: &mut Vec<ActiveContact>) {}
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
    /// Fraction of an edge's free Newton diagonal below which the contacts'
    /// restriction of its nodes is lifted for one Newton iteration (where the
    /// contacts leave an edge almost no direction along it).
    pub const LOCKED_EDGE: f64 = 1e-3;

    /// Projects `y` (modified in place) onto `|eⁱ| = |ēⁱ|` for all edges and
    /// onto every position constraint (walls, self-contact); `x_start` holds
    /// the positions at the start of the step (xₖ), `inv_mass` 1/mₖ, and
    /// `push` collects the constraints' moves of each node.
    #[allow(clippy::too_many_arguments)]
    pub fn project(
        &mut self,
        y: &mut [DVec3],
        x_start: &[DVec3],
        rest: &[f64],
        dof: &[Dof],
        inv_mass: &[f64],
        settings: ProjectionSettings,
        constraints: &mut [Option<&mut dyn PositionConstraint>],
        push: &mut [DVec3],
    ) -> Result<ProjectionReport, ProjectionError> {
        let ne = rest.len();
        self.e.resize(ne, DVec3::ZERO);
        self.c.resize(ne, 0.0);
        self.corrections.clear();
        self.corrections.resize(ne, DVec3::ZERO);
        self.dof.clear();
        self.dof.extend_from_slice(dof);
        let ProjectionSettings { method, tol, max_iter } = settings;
        let mut symplectic = method == ProjectionMethod::Symplectic;
        if symplectic {
            self.e_start.clear();
            self.e_start.extend(x_start.windows(2).map(|w| w[1] - w[0]));
        }
        for c in constraints.iter_mut().flatten() {
            c.begin(x_start, y, rest);
        }
        let mut iterations = 0;
        let mut fell_back = false;
        loop {
            let mut left = Violation::NONE;
            for c in constraints.iter_mut().flatten() {
                left = left.max(c.enforce(y, &mut self.dof, dof, inv_mass, push));
            }
            let (residual, worst_edge) = self.residual(y, rest);
            if residual <= tol && left.overlap <= 0.0 && iterations >= self.min_iterations {
                return Ok(ProjectionReport { iterations, residual, worst_edge, fell_back });
            }
            if iterations >= max_iter {
                if left.overlap > 0.0 {
                    return Err(ProjectionError::ContactUnresolved {
                        iterations,
                        overlap: left.overlap,
                        edges: left.edges,
                    });
                }
                return Err(ProjectionError::NotConverged { iterations, residual, edge: worst_edge, tol });
            }
            if symplectic && 2 * iterations >= max_iter {
                symplectic = false;
                fell_back = true;
            }
            self.newton_step(y, rest, dof, inv_mass, symplectic)?;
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
    ///
    /// Contacts restrict the working filters (`base` are the boundary
    /// conditions alone). Where that leaves an edge (almost) no direction in
    /// which to change its length, `Jᵢᵢ` below [`Self::LOCKED_EDGE`] times
    /// its value under `base` (a node held on a line by two contacts, next
    /// to a clamped node), the restriction is lifted at that edge's nodes
    /// for this iteration: the contacts are enforced again on positions in
    /// the next one, whereas a near-zero pivot would throw the node far off.
    fn newton_step(
        &mut self,
        y: &mut [DVec3],
        rest: &[f64],
        base: &[Dof],
        inv_mass: &[f64],
        symplectic: bool,
    ) -> Result<(), ProjectionError> {
        let ne = rest.len();
        {
            let d = if symplectic { &self.e_start } else { &self.e };
            for i in 0..ne {
                if self.dof[i] == base[i] && self.dof[i + 1] == base[i + 1] {
                    continue;
                }
                let diag = |f: &[Dof]| {
                    let w = |k: usize| inv_mass[k] * self.e[i].dot(f[k].project(d[i]));
                    w(i) + w(i + 1)
                };
                if diag(&self.dof) < Self::LOCKED_EDGE * diag(base) {
                    self.dof[i] = base[i];
                    self.dof[i + 1] = base[i + 1];
                }
            }
        }
        let (e, dof) = (&self.e, &self.dof);
        let d = if symplectic { &self.e_start } else { &self.e };
        // Node k's filter scaled by its inverse mass: Wₖ = wₖ Pₖ.
        let wp = |k: usize, v: DVec3| inv_mass[k] * dof[k].project(v);
        let s = &mut self.system;
        s.reset(ne);
        for i in 0..ne {
            if dof[i].is_fixed() && dof[i + 1].is_fixed() {
                s.diag[i] = 1.0;
                continue;
            }
            let (ei, di) = (e[i], d[i]);
            s.diag[i] = 4.0 / (rest[i] * rest[i]) * (ei.dot(wp(i + 1, di)) + ei.dot(wp(i, di)));
            if i + 1 < ne {
                let k = -4.0 / (rest[i] * rest[i + 1]);
                s.upper[i] = k * ei.dot(wp(i + 1, d[i + 1]));
                s.lower[i] = k * e[i + 1].dot(wp(i + 1, di));
            }
            s.rhs[i] = self.c[i];
        }
        s.solve().map_err(|err| ProjectionError::Singular { edge: err.row })?;
        let dl = &s.rhs;
        // Edge k's correction q_k (a multiplier times h², mass × length)
        // moves node k by +wₖq_k and node k+1 by −wₖ₊₁q_k.
        let mut q_prev = DVec3::ZERO;
        for k in 0..y.len() {
            let q = if k < ne { 2.0 * d[k] / rest[k] * dl[k] } else { DVec3::ZERO };
            if k < ne {
                self.corrections[k] += q;
            }
            y[k] -= wp(k, q_prev - q);
            q_prev = q;
        }
        Ok(())
    }
}
