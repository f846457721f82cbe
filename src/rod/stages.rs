//! The stages of a rod time step (paper §2.2.7, "Iteration for each new
//! time step"), each a small object with a name, run in order by
//! [`super::pipeline::RodPipeline`]. Effects the scene does not ask for
//! contribute no stage, so they cost nothing per step.
//!
//! One step from `(xₖ, vₖ)`:
//! 1. forces: elastic `−dE/dx` (bending, plus the twist holonomy term when
//!    both ends are clamped) and each active external force;
//! 2. Verlet prediction `ṽ = vₖ + h M⁻¹ F(xₖ)`, `x̃ = xₖ + h ṽ` (the sign
//!    printed in the paper's eq. verlet is a slip: F already contains
//!    `−dE/dx`), with any fluid drag taken implicitly; driven ends' held
//!    nodes then go to their prescribed positions at t_{k+1} ([`super::ends`]);
//! 3. fast projection of x̃ onto the inextensibility constraints (and the
//!    walls, if they are handled by projection), giving `y`;
//! 4. `xₖ₊₁ = y`, `vₖ₊₁ = (y − xₖ)/h` (Goldenthal et al. 2007, Alg. 1; the
//!    paper's eq. enforcing as printed does not return y);
//! 5. growth, then the Bishop frame update and the quasistatic twist solve
//!    at the new positions.

use super::bending;
use super::contact::projection::SelfContactProjector;
use super::dof::Dof;
use super::error::RodError;
use super::frames;
use super::projection::{ActiveContact, PositionConstraint, ProjectionSettings};
use super::twist;
use super::world::{Contact, RodWorld};
use crate::math::DVec3;

/// One stage of the rod step.
pub trait Stage: Send {
    /// Stage name, as listed by `biofilm check`.
    fn name(&self) -> &'static str;
    /// Runs the stage.
    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError>;
    /// Potential energy of this stage's conservative force at the current
    /// state (zero for stages without one).
    fn potential(&self, _w: &RodWorld) -> f64 {
        0.0
    }
}

/// Zeroes the force buffer and adds the elastic force `−dE/dx`.
#[derive(Debug, Default)]
pub struct ElasticForces;

impl Stage for ElasticForces {
    fn name(&self) -> &'static str {
        "elastic_forces"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        w.force.iter_mut().for_each(|f| *f = DVec3::ZERO);
        if let Some(d) = &mut w.drag {
            d.reset(&w.geo.t);
        }
        bending::add_forces(&w.geo, &w.rod.rest, w.params.alpha, &mut w.force);
        if w.twist_on {
            twist::add_holonomy_forces(&w.rod, &w.geo, w.params.beta, &mut w.force);
            w.clamp_torques = twist::clamp_torques(&w.rod, w.params.beta);
        }
        Ok(())
    }
}

/// Symplectic Verlet prediction (paper eq. verlet with the sign corrected),
/// with the implicit linear drag when fluid drag is on: per node,
/// `(I + h/m C) ṽ = vₖ + h/m (F + C U)` restricted to the allowed directions.
///
/// This is Störmer–Verlet (leapfrog): the stored velocities are
/// `v_{k+1/2} = (x_{k+1} − x_k)/h`. The first step therefore kicks by
/// `h/2` (`v_{1/2} = v₀ + (h/2) M⁻¹F(x₀)`), so that the initial velocity is
/// taken at t = 0; a full first kick would make the positions only first
/// order accurate in h (measured by `biofilm study rod`).
#[derive(Debug, Default)]
pub struct VerletPredict {
    started: bool,
}

impl Stage for VerletPredict {
    fn name(&self) -> &'static str {
        "verlet_predict"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let h = w.dt;
        let kick = if self.started { h } else { 0.5 * h };
        self.started = true;
        w.x_prev.copy_from_slice(&w.rod.x);
        let rod = &mut w.rod;
        match &w.drag {
            None => {
                for i in 0..rod.x.len() {
                    let hm = kick / rod.mass[i];
                    let dof = rod.dof[i];
                    let v = dof.project(rod.v[i] + hm * w.force[i]);
                    rod.v[i] = v;
                    rod.x[i] += h * v;
                }
            }
            Some(d) => {
                for i in 0..rod.x.len() {
                    let hm = kick / rod.mass[i];
                    let (t, cp, cl) = (d.t[i], d.c_perp[i], d.c_par[i]);
                    let rhs = rod.v[i] + hm * (w.force[i] + d.f0[i]);
                    let v = match rod.dof[i] {
                        Dof::Fixed => DVec3::ZERO,
                        Dof::Line(a) => {
                            let ct = a.dot(t);
                            let caa = cp * (1.0 - ct * ct) + cl * ct * ct;
                            a * (a.dot(rhs) / (1.0 + hm * caa))
                        }
                        dof => {
                            let rpar = t * t.dot(rhs);
                            dof.project((rhs - rpar) / (1.0 + hm * cp) + rpar / (1.0 + hm * cl))
                        }
                    };
                    rod.v[i] = v;
                    rod.x[i] += h * v;
                }
            }
        }
        Ok(())
    }
}

/// A wall handled by projection: a position constraint that also reports
/// its contacts.
pub trait WallProjection: PositionConstraint + Send {
    /// Name of the wall treatment, for the stage list.
    fn label(&self) -> &'static str;
    /// Contacts found in the last `enforce`, appended to `out`.
    fn contacts(&self, y: &[DVec3], out: &mut Vec<Contact>);
    /// Geometry queries made so far.
    fn queries(&self) -> u64;
}

/// Fast projection onto the inextensibility constraints, and onto the
/// walls and the rod's own surface when the scene has them.
pub struct Project {
    /// Walls enforced by projection, if the scene has them.
    pub walls: Option<Box<dyn WallProjection>>,
    /// Self-contact enforced by projection, if the scene has it.
    pub self_contact: Option<Box<SelfContactProjector>>,
}

impl Stage for Project {
    fn name(&self) -> &'static str {
        match (&self.walls, &self.self_contact) {
            (None, None) => "inextensibility_projection",
            (Some(_), None) => "inextensibility_and_wall_projection",
            (None, Some(_)) => "inextensibility_and_contact_projection",
            (Some(_), Some(_)) => "inextensibility_wall_and_contact_projection",
        }
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let wall_queries = self.walls.as_ref().map_or(0, |b| b.queries());
        let contact_queries = self.self_contact.as_ref().map_or(0, |c| c.queries());
        let mut constraints: [Option<&mut dyn PositionConstraint>; 2] = [
            self.walls.as_deref_mut().map(|b| b as &mut dyn PositionConstraint),
            self.self_contact.as_deref_mut().map(|c| c as &mut dyn PositionConstraint),
        ];
        let contacts_on = constraints.iter().any(Option::is_some);
        let n = w.rod.nodes();
        w.inv_mass.clear();
        match (&w.drag, w.params.inertia) {
            // Overdamped: the drag is the metric of the correction (the
            // masses before the first step, when no drag is evaluated yet:
            // the initial placement against the walls).
            (Some(d), super::params::Inertia::Overdamped) if d.c_perp.iter().any(|c| *c > 0.0) => w
                .inv_mass
                .extend(d.c_perp.iter().zip(&w.rod.dof).map(|(c, d)| if d.is_fixed() { 0.0 } else { 1.0 / c })),
            _ => w
                .inv_mass
                .extend(w.rod.mass.iter().zip(&w.rod.dof).map(|(m, d)| if d.is_fixed() { 0.0 } else { 1.0 / m })),
        }
        if contacts_on {
            w.push.clear();
            w.push.resize(n, DVec3::ZERO);
        }
        let p = &w.params;
        // Without inertia SHAKE's directions ∇C(xₖ) leave the tension's
        // transverse stiffness explicit (Δt ∝ Δ²): the fast projection's
        // directions at the iterate take it implicitly ([`super::overdamped`]).
        let method = match p.inertia {
            super::params::Inertia::Overdamped => super::projection::ProjectionMethod::Fast,
            super::params::Inertia::Inertial => p.projection,
        };
        let settings = ProjectionSettings { method, tol: p.projection_tol, max_iter: p.projection_max_iter };
        w.projection = w.projector.project(
            &mut w.rod.x,
            &w.x_prev,
            &w.rod.rest,
            &w.rod.dof,
            &w.inv_mass,
            settings,
            &mut constraints,
            &mut w.push,
        )?;
        w.counters.projection_fallbacks += u64::from(w.projection.fell_back);
        w.counters.projection_iterations += u64::from(w.projection.iterations);
        if contacts_on {
            w.active.clear();
            for c in constraints.iter().flatten() {
                c.active(&mut w.active);
            }
        }
        if let Some(b) = &self.walls {
            w.counters.wall_queries += b.queries() - wall_queries;
            w.contacts.clear();
            b.contacts(&w.rod.x, &mut w.contacts);
        }
        if let Some(c) = &self.self_contact {
            w.self_gap = c.min_gap(&w.rod.x);
            w.counters.self_contact_queries += c.queries() - contact_queries;
            w.self_contacts.clear();
            w.self_contacts.extend(c.contacts().copied());
        }
        Ok(())
    }
}

/// `vₖ₊₁ = (xₖ₊₁ − xₖ)/h` (Goldenthal Alg. 1), then, with contacts that act
/// inside the projection (walls, self-contact), inelastic contact:
/// 1. the contacts' own position corrections are removed, `vₖ₊₁ −= pushₖ/h`:
///    a push corrects a position (a node that started the step inside a
///    wall's clearance, or a pair that started overlapping), it must not
///    launch the node, however many times it was pushed in the step;
/// 2. for each contact whose relative normal velocity `n·Σ bₖ vₖ` is
///    negative (approaching), the smallest mass-weighted velocity change
///    that makes it zero, `Δvₖ = −wₖ Pₖ(bₖ n) (n·Σ bₖ vₖ)/Σ wₖ bₖ² n·Pₖ n`
///    (paper §2.2.4: the wall stops the node); with friction μ, the
///    relative tangential velocity is then reduced by at most μ times that
///    normal change (Coulomb). Two Gauss–Seidel passes over the contacts.
///
/// Every change only removes relative velocity along a contact or against
/// sliding, so contacts never add kinetic energy.
#[derive(Debug, Default)]
pub struct VelocityUpdate {
    /// Whether contacts act inside the projection.
    pub contacts: bool,
}

/// Passes of the inelastic velocity projection over the contacts.
const VELOCITY_PASSES: usize = 2;

impl Stage for VelocityUpdate {
    fn name(&self) -> &'static str {
        "velocity_update"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let inv_h = 1.0 / w.dt;
        let rod = &mut w.rod;
        if self.contacts {
            for (((v, x), x0), p) in rod.v.iter_mut().zip(&rod.x).zip(&w.x_prev).zip(&w.push) {
                *v = (*x - *x0 - *p) * inv_h;
            }
            for _ in 0..VELOCITY_PASSES {
                for c in &w.active {
                    inelastic_impulse(c, &mut rod.v, &w.inv_mass, &rod.dof);
                }
            }
        } else {
            for ((v, x), x0) in rod.v.iter_mut().zip(&rod.x).zip(&w.x_prev) {
                *v = (*x - *x0) * inv_h;
            }
        }
        rod.time += w.dt;
        w.counters.steps += 1;
        Ok(())
    }
}

/// Removes the approaching relative normal velocity of one contact (and,
/// with friction, up to μ times as much tangential velocity).
#[inline]
fn inelastic_impulse(c: &ActiveContact, v: &mut [DVec3], inv_mass: &[f64], dof: &[Dof]) {
    let (nodes, b, n) = (&c.nodes[..c.count], &c.weights[..c.count], c.normal);
    let rel: DVec3 = nodes.iter().zip(b).map(|(k, bk)| *bk * v[*k]).sum();
    let vn = n.dot(rel);
    if vn >= 0.0 {
        return;
    }
    let denom: f64 = nodes.iter().zip(b).map(|(k, bk)| inv_mass[*k] * bk * bk * n.dot(dof[*k].project(n))).sum();
    if !(denom > 0.0) {
        return;
    }
    let jn = -vn / denom;
    for (k, bk) in nodes.iter().zip(b) {
        v[*k] += jn * inv_mass[*k] * *bk * dof[*k].project(n);
    }
    if c.friction > 0.0 {
        let rel: DVec3 = nodes.iter().zip(b).map(|(k, bk)| *bk * v[*k]).sum();
        let vt = rel - n * n.dot(rel);
        let speed = vt.length();
        if speed > 0.0 {
            let t = vt / speed;
            let dt: f64 = nodes.iter().zip(b).map(|(k, bk)| inv_mass[*k] * bk * bk * t.dot(dof[*k].project(t))).sum();
            if dt > 0.0 {
                // Coulomb: the tangential impulse is at most μ times the normal one.
                let jt = (speed / dt).min(c.friction * jn);
                for (k, bk) in nodes.iter().zip(b) {
                    v[*k] -= jt * inv_mass[*k] * *bk * dof[*k].project(t);
                }
            }
        }
    }
}

/// Bishop frame update at the new positions: time-parallel transport of u⁰
/// (or the clamp's direction), space-parallel transport along the rod, and
/// the clamp angle at the far end.
#[derive(Debug, Default)]
pub struct UpdateFrames;

impl Stage for UpdateFrames {
    fn name(&self) -> &'static str {
        "frames"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        frames::transport_u0(&mut w.rod)?;
        w.geo.update(&w.rod)?;
        twist::update_end_holonomy(&mut w.rod, &w.geo);
        Ok(())
    }
}

/// Quasistatic twist solve ∂E/∂θⁱ = 0 (paper eq. quasistaticdiscrete).
#[derive(Debug, Default)]
pub struct TwistSolve;

impl Stage for TwistSolve {
    fn name(&self) -> &'static str {
        "twist_solve"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let p = &w.params;
        w.twist = w.twist_solver.solve(&mut w.rod, p.beta, p.twist_tol, p.twist_max_iter)?;
        w.counters.twist_iterations += u64::from(w.twist.iterations);
        Ok(())
    }
}

/// Divergence guard: every position and velocity must be finite.
#[derive(Debug, Default)]
pub struct FiniteGuard;

impl Stage for FiniteGuard {
    fn name(&self) -> &'static str {
        "finite_guard"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        // One fused pass: the sum is finite iff every term is.
        let s: f64 = w.rod.x.iter().chain(&w.rod.v).map(|p| p.x + p.y + p.z).sum();
        if s.is_finite() {
            return Ok(());
        }
        let (node, quantity) = w.rod.first_non_finite().unwrap_or((0, "position or velocity (overflow)"));
        Err(RodError::NonFinite { quantity, node, stage: "step" })
    }
}
