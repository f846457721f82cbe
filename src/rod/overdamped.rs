//! The overdamped (Stokes-regime) step, `rod.inertia = "overdamped"`: no
//! inertia, the drag balances the other forces at every instant,
//!
//! `Γᵢ (ẋᵢ − U(xᵢ)) = Fᵢ + Gᵢ`,  `Γᵢ = c⊥ᵢ (I − tᵢtᵢᵀ) + c∥ᵢ tᵢtᵢᵀ`,
//!
//! with Cox's coefficients (or the damping rate) as the drag per node
//! ([`super::world::DragField`]), F the elastic and external forces and G
//! the inextensibility and wall constraint forces (the resistive-force form
//! of slender-body theory used by Autrusson, Guglielmini, Lecuyer, Rusconi &
//! Stone 2011 for streamers, in discrete form).
//!
//! Bending is stiff: explicitly the step would be limited to
//! `h < c Δ³/(16α)` per node (8e-10 for `streamer_overdamped`, 5e-7 for
//! `corner_flow_overdamped`). The step is
//! linearly implicit in a stabiliser S, the Hessian of the linearised
//! bending energy `Σᵢ α |dᵢ|²/ℓ̄ᵢ`, `dᵢ = (xᵢ₊₁ − xᵢ)/lᵢ − (xᵢ − xᵢ₋₁)/lᵢ₋₁`
//! (the turning angle at node i to first order):
//!
//! `(Γ/h + S) δ = Γ U + F(xₖ)`,  `x̃ = xₖ + δ`,
//!
//! a block-pentadiagonal SPD system solved by banded Cholesky in O(n)
//! ([`super::banded`]). For a mode of bending stiffness λ ≤ 2 s (s its
//! stabiliser eigenvalue, S being the exact Hessian at the straight state)
//! the amplification `1 − λ/(Γ/h + s)` stays in (−1, 1] at any h, so the
//! step is set by the physics (the flow and the relaxation being resolved),
//! not by the grid. The prediction is then projected onto the constraints
//! with the drag as the metric (`1/c⊥ᵢ` in place of `1/mᵢ`), which makes G
//! the smallest drag-weighted correction, and always with the fast
//! projection's directions ∇C(yⱼ) at the iterate: with SHAKE's ∇C(xₖ) the
//! transverse stiffness of the tension (a string's T/Δ per node) stays
//! explicit and the step falls as Δ² (the corner thread diverged at
//! Δt = 2e-3 with n = 100 and at 5e-4 with n = 200; with the fast directions
//! n = 50, 100 and 200 all run at 4e-3).
//!
//! What it does not do: held nodes other than fixed ones (sliding clamps and
//! rollers are refused by validation), and inertia of any kind (velocities
//! are reported as `(xₖ₊₁ − xₖ)/h` but are not state).

use super::banded::BandedSpd;
use super::dof::Dof;
use super::error::RodError;
use super::stages::Stage;
use super::world::RodWorld;

/// Half-bandwidth of the system: node i couples to i ± 2, three components each.
const BAND: usize = 8;

/// The overdamped prediction stage.
#[derive(Debug, Default)]
pub struct OverdampedPredict {
    system: BandedSpd,
    rhs: Vec<f64>,
}

impl OverdampedPredict {
    /// Adds `k g gᵀ ⊗ I₃` for the stencil `g` on nodes `first..first + 3`.
    fn add_stencil(&mut self, first: usize, g: [f64; 3], k: f64, dof: &[Dof]) {
        for a in 0..3 {
            for b in 0..=a {
                let (na, nb) = (first + a, first + b);
                if dof[na].is_fixed() || dof[nb].is_fixed() {
                    continue;
                }
                let v = k * g[a] * g[b];
                for c in 0..3 {
                    self.system.add(3 * na + c, 3 * nb + c, v);
                }
            }
        }
    }
}

impl Stage for OverdampedPredict {
    fn name(&self) -> &'static str {
        "overdamped_predict"
    }

    fn run(&mut self, w: &mut RodWorld) -> Result<(), RodError> {
        let h = w.dt;
        let n = w.rod.nodes();
        w.x_prev.copy_from_slice(&w.rod.x);
        let Some(d) = &w.drag else { return Ok(()) };
        self.system.reset(3 * n, BAND);
        self.rhs.clear();
        self.rhs.resize(3 * n, 0.0);
        let dof = &w.rod.dof;
        for (i, held) in dof.iter().enumerate() {
            if held.is_fixed() {
                continue;
            }
            let (t, cp, cl) = (d.t[i], d.c_perp[i], d.c_par[i]);
            let tt = [t.x, t.y, t.z];
            for a in 0..3 {
                for b in 0..=a {
                    let id = if a == b { 1.0 } else { 0.0 };
                    let g = cp * (id - tt[a] * tt[b]) + cl * tt[a] * tt[b];
                    self.system.add(3 * i + a, 3 * i + b, g / h);
                }
            }
            let f = d.f0[i] + w.force[i];
            self.rhs[3 * i..3 * i + 3].copy_from_slice(&[f.x, f.y, f.z]);
        }
        let (rest, alpha) = (&w.rod.rest, w.params.alpha);
        for i in 1..n - 1 {
            let (l0, l1) = (rest[i - 1], rest[i]);
            let g = [1.0 / l0, -(1.0 / l0 + 1.0 / l1), 1.0 / l1];
            let k = 2.0 * alpha / (0.5 * (l0 + l1));
            self.add_stencil(i - 1, g, k, dof);
        }
        for (i, d) in dof.iter().enumerate() {
            if d.is_fixed() {
                for c in 0..3 {
                    self.system.pin(3 * i + c);
                }
            }
        }
        self.system.factor()?;
        self.system.solve(&mut self.rhs);
        let inv_h = 1.0 / h;
        let rod = &mut w.rod;
        for (((x, v), d), r) in rod.x.iter_mut().zip(&mut rod.v).zip(&rod.dof).zip(self.rhs.chunks_exact(3)) {
            if d.is_fixed() {
                *v = crate::math::DVec3::ZERO;
                continue;
            }
            let delta = crate::math::DVec3::new(r[0], r[1], r[2]);
            *x += delta;
            *v = delta * inv_h;
        }
        Ok(())
    }
}
