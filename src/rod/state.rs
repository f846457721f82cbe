//! The rod's state as plain data: node positions and velocities, twist
//! angles, reference lengths, the Bishop frame at edge 0, and the clamps.
//!
//! Indexing follows the paper (§2.2.1): nodes `x⁰ … xⁿ⁺¹`, edges
//! `eⁱ = xⁱ⁺¹ − xⁱ` for `i = 0 … n`, one twist angle `θⁱ` per edge and
//! interior vertices `i = 1 … n` where bending and twist are measured.

use super::dof::Dof;
use super::ends::{EndDrive, Ramp};
use crate::math::DVec3;

/// A clamped end: the material frame at the end edge is held fixed in
/// space, up to an imposed rotation about the (fixed) end tangent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clamp {
    /// The material direction m₁ at the end edge when the imposed angle is
    /// zero (unit, perpendicular to the end tangent).
    pub d1: DVec3,
    /// Imposed rotation angle at time zero \[rad\].
    pub angle0: f64,
    /// Imposed rotation rate [rad per time unit].
    pub rate: f64,
    /// Rotation added along `ramp` \[rad\].
    pub turn: f64,
    /// The ramp of `turn` (the end's ramp).
    pub ramp: Ramp,
}

impl Clamp {
    /// A clamp held at `angle0`, not turning.
    pub fn fixed(d1: DVec3, angle0: f64) -> Self {
        Self { d1, angle0, rate: 0.0, turn: 0.0, ramp: Ramp::default() }
    }

    /// The imposed rotation angle Φ(t) = Φ₀ + ω t + Φ_ramp r(t) \[rad\].
    #[inline]
    pub fn angle(&self, t: f64) -> f64 {
        self.angle0 + self.rate * t + self.turn * self.ramp.value(t)
    }
}

/// The state of one discrete elastic rod.
#[derive(Clone, Debug, PartialEq)]
pub struct Rod {
    /// Node positions `x⁰ … xⁿ⁺¹`.
    pub x: Vec<DVec3>,
    /// Node velocities.
    pub v: Vec<DVec3>,
    /// Twist angle θⁱ of each edge's material frame relative to its Bishop
    /// frame \[rad\] (paper eq. materialdiscrete).
    pub theta: Vec<f64>,
    /// Reference (undeformed) edge lengths `|ēⁱ|`.
    pub rest: Vec<f64>,
    /// Movement filter per node (boundary conditions).
    pub dof: Vec<Dof>,
    /// Bishop vector u⁰ at edge 0 (unit, perpendicular to `t⁰`).
    pub u0: DVec3,
    /// Tangent of edge 0 at which `u0` was last transported in time.
    pub t0: DVec3,
    /// Clamp at edge 0, if that end is clamped.
    pub clamp_start: Option<Clamp>,
    /// Clamp at edge n, if that end is clamped.
    pub clamp_end: Option<Clamp>,
    /// Prescribed translation of the start's held nodes, if any.
    pub drive_start: Option<EndDrive>,
    /// Prescribed translation of the far end's held nodes, if any.
    pub drive_end: Option<EndDrive>,
    /// Continuous (unwrapped) angle from the Bishop vector uⁿ to the clamp's
    /// `d1` at edge n, tracked across steps so that many turns of imposed
    /// twist are counted correctly \[rad\].
    pub end_holonomy: f64,
    /// Mass per unit length ρₗ: node masses follow the rest lengths.
    pub line_density: f64,
    /// Node masses `mₖ = ρₗ (|ēᵏ⁻¹| + |ēᵏ|)/2`, half an edge's at the ends
    /// (the Voronoi lengths), so that refining the rod or growing it keeps
    /// the mass per unit length ([`Rod::update_masses`]).
    pub mass: Vec<f64>,
    /// Simulated time.
    pub time: f64,
}

impl Rod {
    /// Number of nodes (n + 2).
    #[inline]
    pub fn nodes(&self) -> usize {
        self.x.len()
    }

    /// Number of edges (n + 1).
    #[inline]
    pub fn edges(&self) -> usize {
        self.x.len().saturating_sub(1)
    }

    /// Total reference length Σ |ēⁱ|.
    pub fn rest_length(&self) -> f64 {
        self.rest.iter().sum()
    }

    /// Current arc length Σ |eⁱ|.
    pub fn arc_length(&self) -> f64 {
        self.x.windows(2).map(|w| (w[1] - w[0]).length()).sum()
    }

    /// Kinetic energy ½ Σ mᵢ |vⁱ|².
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.mass.iter().zip(&self.v).map(|(m, v)| m * v.length_squared()).sum::<f64>()
    }

    /// Total mass Σ mᵢ = ρₗ Σ |ēⁱ|.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Sets the node masses from the rest lengths: `mₖ = ρₗ (|ēᵏ⁻¹| + |ēᵏ|)/2`.
    pub fn update_masses(&mut self) {
        let n = self.x.len();
        self.mass.resize(n, 0.0);
        let rho = self.line_density;
        for k in 0..n {
            let left = if k > 0 { self.rest[k - 1] } else { 0.0 };
            let right = if k + 1 < n { self.rest[k] } else { 0.0 };
            self.mass[k] = 0.5 * rho * (left + right);
        }
    }

    /// Reserves room for `nodes` nodes so that growth never reallocates
    /// inside the step loop.
    pub fn reserve(&mut self, nodes: usize) {
        let extra = nodes.saturating_sub(self.nodes());
        self.x.reserve(extra);
        self.v.reserve(extra);
        self.dof.reserve(extra);
        self.theta.reserve(extra);
        self.rest.reserve(extra);
        self.mass.reserve(extra);
    }

    /// Index and description of the first non-finite entry, if any.
    pub fn first_non_finite(&self) -> Option<(usize, &'static str)> {
        if let Some(i) = self.x.iter().position(|p| !p.is_finite()) {
            return Some((i, "position"));
        }
        if let Some(i) = self.v.iter().position(|p| !p.is_finite()) {
            return Some((i, "velocity"));
        }
        self.theta.iter().position(|t| !t.is_finite()).map(|i| (i, "twist angle"))
    }
}
