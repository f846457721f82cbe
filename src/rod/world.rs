//! Everything a rod step reads and writes: the state, its derived geometry,
//! force and scratch buffers, and the per-step reports and counters.
//!
//! Stages (see [`super::stages`]) are functions of this world; the world
//! itself holds no behaviour beyond bookkeeping.

use super::contact::Pair;
use super::dof::Dof;
use super::geometry::Geometry;
use super::params::RodParams;
use super::projection::{ActiveContact, ProjectionReport, Projector};
use super::state::Rod;
use super::twist::{TwistReport, TwistSolver};
use crate::math::DVec3;

/// Per-node forces linear in the node velocity, `F = f₀ − C v` with
/// `C = c⊥ (I − t tᵀ) + c∥ t tᵀ`: fluid drag (`f₀ = C U`) and viscous
/// damping (`c⊥ = c∥ = γ`, `f₀ = 0`). They are integrated implicitly in the
/// Verlet prediction, so strong drag (large η) does not restrict the time
/// step. Reset every step by [`super::stages::ElasticForces`]; each effect
/// adds its part.
#[derive(Clone, Debug, Default)]
pub struct DragField {
    /// Perpendicular coefficient per node [force / velocity].
    pub c_perp: Vec<f64>,
    /// Parallel coefficient per node.
    pub c_par: Vec<f64>,
    /// Unit tangent per node.
    pub t: Vec<DVec3>,
    /// Force on the node at rest, `f₀ = C U`.
    pub f0: Vec<DVec3>,
}

impl DragField {
    /// Resizes to `nodes` entries (reusing capacity).
    pub fn resize(&mut self, nodes: usize) {
        self.c_perp.resize(nodes, 0.0);
        self.c_par.resize(nodes, 0.0);
        self.t.resize(nodes, DVec3::Z);
        self.f0.resize(nodes, DVec3::ZERO);
    }

    /// Zeroes the coefficients and sets the node tangents from the edge
    /// tangents: the bisector at interior nodes, the edge tangent at the ends.
    pub fn reset(&mut self, edge_t: &[DVec3]) {
        let n = edge_t.len() + 1;
        self.resize(n);
        self.c_perp.iter_mut().for_each(|c| *c = 0.0);
        self.c_par.iter_mut().for_each(|c| *c = 0.0);
        self.f0.iter_mut().for_each(|f| *f = DVec3::ZERO);
        self.t[0] = edge_t[0];
        self.t[n - 1] = edge_t[n - 2];
        for i in 1..n - 1 {
            self.t[i] = (edge_t[i - 1] + edge_t[i]).normalize_or(edge_t[i]);
        }
    }

    /// The force on node `i` moving at `v`.
    #[inline]
    pub fn force(&self, i: usize, v: DVec3) -> DVec3 {
        let t = self.t[i];
        let vpar = t * t.dot(v);
        self.f0[i] - self.c_perp[i] * (v - vpar) - self.c_par[i] * vpar
    }
}

/// A wall contact of one node, for logging and metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Node index.
    pub node: usize,
    /// Closest point on the (effective) wall surface.
    pub point: DVec3,
    /// Inward unit normal of the wall at `point`.
    pub normal: DVec3,
    /// Penetration depth past the effective wall (≥ 0) \[length\].
    pub depth: f64,
    /// Force applied by the wall (zero for the projection treatment).
    pub force: DVec3,
}

/// Energies of the rod at the current state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// Bending energy.
    pub bend: f64,
    /// Twist energy.
    pub twist: f64,
    /// Kinetic energy.
    pub kinetic: f64,
    /// Potential energy of conservative external forces (gravity, dead
    /// loads, wall penalty springs).
    pub potential: f64,
}

impl Energies {
    /// Elastic energy (bend + twist).
    pub fn elastic(&self) -> f64 {
        self.bend + self.twist
    }

    /// Total mechanical energy.
    pub fn total(&self) -> f64 {
        self.bend + self.twist + self.kinetic + self.potential
    }
}

/// Counts of the work done, for the "effects are free when off" promise and
/// for performance reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Steps taken.
    pub steps: u64,
    /// Velocity-field evaluations (fluid drag).
    pub velocity_evals: u64,
    /// Wall geometry queries.
    pub wall_queries: u64,
    /// Projection iterations, summed.
    pub projection_iterations: u64,
    /// Steps at which the symplectic projection fell back to fast projection.
    pub projection_fallbacks: u64,
    /// Twist Newton iterations, summed.
    pub twist_iterations: u64,
    /// Nodes inserted by growth.
    pub nodes_inserted: u64,
    /// Self-contact queries: segment pairs tested by the narrow phase (plus
    /// one per broad phase), zero without the `self_contact` effect.
    pub self_contact_queries: u64,
}

/// The rod world a pipeline steps.
#[derive(Clone, Debug)]
pub struct RodWorld {
    /// The state.
    pub rod: Rod,
    /// Parameters (material, tolerances).
    pub params: RodParams,
    /// Time step h.
    pub dt: f64,
    /// Derived geometry at the current positions.
    pub geo: Geometry,
    /// Total explicit force per node for the current step.
    pub force: Vec<DVec3>,
    /// Implicit drag, when fluid drag is on.
    pub drag: Option<DragField>,
    /// Positions before the step (xₖ).
    pub x_prev: Vec<DVec3>,
    /// Projection scratch.
    pub projector: Projector,
    /// Twist solve scratch.
    pub twist_solver: TwistSolver,
    /// Report of the last projection.
    pub projection: ProjectionReport,
    /// Report of the last twist solve.
    pub twist: TwistReport,
    /// Wall contacts of the last step.
    pub contacts: Vec<Contact>,
    /// Self-contact pairs that acted in the last step (at the step's start
    /// positions: edges, closest-point parameters, normal).
    pub self_contacts: Vec<Pair>,
    /// The smallest gap `d − 2r` between two edges that may touch, after the
    /// last step (+∞ when no pair is near; only with self-contact).
    pub self_gap: f64,
    /// Contacts that acted in the last projection, for the velocity update.
    pub active: Vec<ActiveContact>,
    /// Per node, the sum of the contacts' position corrections of the last
    /// projection (removed from the velocity: a push corrects a position).
    pub push: Vec<DVec3>,
    /// Inverse node masses, 1/mₖ (scratch of the projection).
    pub inv_mass: Vec<f64>,
    /// Work counters.
    pub counters: Counters,
    /// Whether twist is simulated (the `twist` effect).
    pub twist_on: bool,
    /// Scratch copy of the movement filters (wall contacts modify it).
    pub dof_scratch: Vec<Dof>,
    /// Twisting moments `[∂E/∂θ⁰, ∂E/∂θⁿ]` the clamps exerted in the last
    /// force evaluation (at xₖ), for the reactions.
    pub clamp_torques: [f64; 2],
}

impl RodWorld {
    /// Number of nodes.
    pub fn nodes(&self) -> usize {
        self.rod.nodes()
    }

    /// Reserves room for `nodes` nodes in the state and every per-node buffer.
    pub fn reserve(&mut self, nodes: usize) {
        self.rod.reserve(nodes);
        let extra = nodes.saturating_sub(self.rod.nodes());
        self.force.reserve(extra);
        self.x_prev.reserve(extra);
        self.push.reserve(extra);
        self.inv_mass.reserve(extra);
        self.dof_scratch.reserve(nodes);
        if let Some(d) = &mut self.drag {
            d.c_perp.reserve(extra);
            d.c_par.reserve(extra);
            d.t.reserve(extra);
            d.f0.reserve(extra);
        }
    }

    /// Resizes the per-node buffers after nodes were inserted.
    pub fn resize_buffers(&mut self) {
        let n = self.rod.nodes();
        self.force.resize(n, DVec3::ZERO);
        self.x_prev.resize(n, DVec3::ZERO);
        self.push.resize(n, DVec3::ZERO);
        self.inv_mass.resize(n, 0.0);
        if let Some(d) = &mut self.drag {
            d.resize(n);
        }
    }
}
