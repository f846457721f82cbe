//! Reaction force and moment at the held ends: what the clamp (or pin, or
//! sliding support) exerts on the rod to hold its nodes where they are
//! prescribed to be.
//!
//! A held node i obeys Verlet's momentum balance over the step like any
//! other, `m aᵢ = Fᵢ + F_dragᵢ + F_cᵢ + Rᵢ`, with `aᵢ` the prescribed
//! acceleration (zero for a still end), `Fᵢ` the elastic and explicit
//! external forces at xₖ (bending, the twist holonomy term, gravity,
//! loads), `F_dragᵢ` the velocity-linear forces at its velocity, and `F_cᵢ`
//! the inextensibility constraint forces of its edges, from the
//! projection's multipliers ([`super::projection::Projector::edge_corrections`]:
//! `(c_i − c_{i−1}) / h²`, the corrections being mass-weighted). The edge between two held nodes carries no
//! multiplier (it is not solved for), which is right: its pair force would
//! cancel in the sum and has no moment. The reaction is what closes the
//! balance, restricted to the directions the node is held in:
//! `Rᵢ = P⊥ᵢ (m aᵢ − Fᵢ − F_dragᵢ − F_cᵢ)`.
//!
//! The end's force is `Σ Rᵢ` over its held nodes; its moment about the
//! clamp point c (the midpoint of a clamped edge, where the rod's length is
//! measured from; a pinned node itself) is `Σ (xᵢ − c) × Rᵢ + τ t`, with
//! `τ = ∂E/∂θ` at the clamped edge ([`super::twist::clamp_torques`]) the
//! twisting moment the clamp applies about the end tangent t.
//!
//! Everything is taken at the start of the last step (xₖ, the forces it
//! used), so it is exact for that step's momentum balance; at rest it is
//! the static reaction. The first step kicks by h/2 (see
//! [`super::stages::VerletPredict`]), which halves its constraint forces'
//! weight: the value after the first step is not meaningful.

use super::dof::Dof;
use super::ends::{EndDrive, held_node};
use super::world::RodWorld;
use crate::math::DVec3;

/// The support's action on the rod at one held end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EndReaction {
    /// Force on the rod \[force\].
    pub force: DVec3,
    /// Moment on the rod about `point` \[force · length\].
    pub moment: DVec3,
    /// Clamp point: midpoint of a clamped end edge, or the held node.
    pub point: DVec3,
    /// Unit tangent of the end edge pointing out of the rod (−t⁰ at the
    /// start, tⁿ at the far end).
    pub outward: DVec3,
}

impl EndReaction {
    /// Axial force, positive when the support pulls the rod outwards (tension).
    pub fn axial_force(&self) -> f64 {
        self.force.dot(self.outward)
    }

    /// Axial (twisting) moment about the outward tangent; the same sign at
    /// both ends of a rod twisted one way.
    pub fn axial_moment(&self) -> f64 {
        self.moment.dot(self.outward)
    }
}

/// The constraint force of the last projection on held node `i`: the sum
/// over its edges of `±c / h²` ([`super::projection::Projector::edge_corrections`]:
/// a correction c moves a node of mass m by c/m, so its force is c/h²).
///
/// With drag or damping, the Verlet prediction takes the velocity-linear
/// force implicitly at the predicted velocity ṽ, before the projection; the
/// multipliers then carry part of that drag: at rest ṽ = hF/(m(1 + hγ)) ≠ 0
/// and the constraint force comes out as −F/(1 + hγ) instead of −F. Read as
/// drag taken at the end-of-step velocity (v_{k+½}, zero at rest), the same
/// step has the constraint force `(I + (h/mⱼ) Cⱼ) c / h²`, with Cⱼ the drag
/// matrix of the edge's other (free) node j; that is the force used here,
/// and the held node's own drag is evaluated at its v_{k+½} to match.
pub fn constraint_force(w: &RodWorld, i: usize) -> DVec3 {
    let c = w.projector.edge_corrections();
    let n = w.rod.nodes();
    if c.len() + 1 != n {
        return DVec3::ZERO;
    }
    let k = 1.0 / (w.dt * w.dt);
    let mut f = DVec3::ZERO;
    // Edge i−1 pulls node i by −c/h², edge i by +c/h².
    for (edge, other, sign) in [(i.wrapping_sub(1), i.wrapping_sub(1), -1.0), (i, i + 1, 1.0)] {
        if edge >= c.len() {
            continue;
        }
        let fe = sign * k * c[edge];
        f += match &w.drag {
            Some(d) => {
                let t = d.t[other];
                let par = t * t.dot(fe);
                let hm = w.dt / w.rod.mass[other];
                fe + hm * (d.c_perp[other] * (fe - par) + d.c_par[other] * par)
            }
            None => fe,
        };
    }
    f
}

/// Number of held nodes at an end: the leading (or trailing) nodes that
/// are not free, at most the two of an end edge.
fn held_count(dof: &[Dof], start: bool) -> usize {
    let n = dof.len();
    (0..2.min(n)).take_while(|&k| dof[held_node(start, k, n)] != Dof::Free).count()
}

/// The reaction at the start (`start = true`) or far end, or `None` when
/// that end is free or no step has been taken yet.
pub fn end_reaction(w: &RodWorld, start: bool) -> Option<EndReaction> {
    let rod = &w.rod;
    let n = rod.nodes();
    let held = held_count(&rod.dof, start);
    if held == 0 || w.counters.steps == 0 || n < 3 {
        return None;
    }
    if w.params.inertia == super::params::Inertia::Overdamped {
        return overdamped_reaction(w, start, held);
    }
    let drive: Option<EndDrive> = if start { rod.drive_start } else { rod.drive_end };
    let t_k = rod.time - w.dt;
    let x = &w.x_prev;
    let mut r = [DVec3::ZERO; 2];
    for (k, rk) in r.iter_mut().enumerate().take(held) {
        let i = held_node(start, k, n);
        let a = drive.map_or(DVec3::ZERO, |d| d.acceleration(t_k, w.dt));
        let drag = w.drag.as_ref().map_or(DVec3::ZERO, |d| d.force(i, rod.v[i]));
        let need = rod.mass[i] * a - w.force[i] - drag - constraint_force(w, i);
        *rk = need - rod.dof[i].project(need);
    }
    let (point, outward, mut moment) = end_frame(w, x, start, held);
    let mut force = DVec3::ZERO;
    for (k, rk) in r.iter().enumerate().take(held) {
        force += *rk;
        moment += (x[held_node(start, k, n)] - point).cross(*rk);
    }
    Some(EndReaction { force, moment, point, outward })
}

/// The reaction point of a held end at positions `x` (the clamp point, or
/// the held node), its end edge pointing out of the rod, and the clamp's
/// twisting moment about the edge's tangent (start → end, so −outward at
/// the start; ∂E/∂θ).
fn end_frame(w: &RodWorld, x: &[DVec3], start: bool, held: usize) -> (DVec3, DVec3, DVec3) {
    let rod = &w.rod;
    let n = rod.nodes();
    let (i0, i1) = (held_node(start, 0, n), held_node(start, 1, n));
    let point = if held == 2 { 0.5 * (x[i0] + x[i1]) } else { x[i0] };
    let outward = (x[i0] - x[i1]).normalize_or_zero();
    let torque = match (start, rod.clamp_start, rod.clamp_end) {
        (true, Some(_), _) => w.clamp_torques[0],
        (false, _, Some(_)) => w.clamp_torques[1],
        _ => 0.0,
    };
    let tangent = if start { -outward } else { outward };
    (point, outward, torque * tangent)
}

/// Without inertia the rod's forces balance at every instant, so the one
/// held end takes minus the total external force and moment: the drag at
/// the step's velocities and the explicit forces (the elastic and
/// constraint forces are internal and sum to zero). `None` when both ends
/// are held (the balance does not split between them).
fn overdamped_reaction(w: &RodWorld, start: bool, held: usize) -> Option<EndReaction> {
    let rod = &w.rod;
    if held_count(&rod.dof, !start) > 0 {
        return None;
    }
    let x = &rod.x;
    let (point, outward, mut moment) = end_frame(w, x, start, held);
    let mut force = DVec3::ZERO;
    for (j, ((xj, vj), fj)) in x.iter().zip(&rod.v).zip(&w.force).enumerate() {
        let drag = w.drag.as_ref().map_or(DVec3::ZERO, |d| d.force(j, *vj));
        let f = -(*fj + drag);
        force += f;
        moment += (*xj - point).cross(f);
    }
    Some(EndReaction { force, moment, point, outward })
}
