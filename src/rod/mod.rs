//! Discrete elastic rods (paper §2.2, after Bergou, Wardetzky, Robinson,
//! Audoly & Grinspun 2008, "Discrete Elastic Rods", and Goldenthal et al.
//! 2007, "Efficient Simulation of Inextensible Cloth").
//!
//! What is modelled: an inextensible, unshearable, isotropic rod with a
//! straight undeformed shape; bending and twisting elasticity (paper eq.
//! energydiscrete) with the twist angles in quasistatic equilibrium; node
//! dynamics by a symplectic Verlet step followed by a fast manifold
//! projection onto the inextensibility constraints; clamped, sliding,
//! pinned and free ends, with end rotation and translation prescribed as
//! ramps in time and the reaction force and moment at each held end; and external effects
//! (gravity, point loads, damping, Cox slender-body drag, walls, growth)
//! added as stages.
//!
//! What is not: natural curvature or anisotropic cross sections, rod
//! inertia of rotation about the centreline (the twist is quasistatic, as
//! in the paper), contact between different rods, closed rods.
//!
//! Where each equation lives:
//! - frames and curvature binormal: [`geometry`] (eqs. materialdiscrete,
//!   bishopdiscrete, mcurvaturediscrete), [`frames`] (time-parallel transport);
//! - bending energy and force: [`bending`] (eq. energydiscrete);
//! - twist energy, quasistatic solve and holonomy force: [`twist`] (eqs.
//!   energydiscrete, quasistaticdiscrete);
//! - Verlet prediction and velocity update: [`stages`] (eqs. newtondiscrete, verlet);
//!   the overdamped (Stokes-regime) step instead: [`overdamped`], with the
//!   banded solve of [`banded`];
//! - inextensibility projection: [`projection`] (eqs. multipliers, multipliers2);
//! - prescribed end motion: [`ends`]; reactions at the held ends: [`reaction`];
//! - external forces: [`forces`]; growth: [`growth`]; self-contact: [`contact`].

pub mod banded;
pub mod bending;
pub mod build;
pub mod contact;
pub mod dof;
pub mod ends;
pub mod error;
pub mod forces;
pub mod frames;
pub mod geometry;
pub mod growth;
pub mod overdamped;
pub mod params;
pub mod pipeline;
pub mod projection;
pub mod reaction;
pub mod stages;
pub mod state;
pub mod twist;
pub mod world;

#[cfg(test)]
mod tests;

pub use dof::Dof;
pub use ends::{Ramp, RampShape};
pub use error::RodError;
pub use params::{EndKind, EndParams, Inertia, InitialShape, RodParams};
pub use pipeline::{RodEffects, RodPipeline, StageError};
pub use state::{Clamp, Rod};
pub use world::{Contact, Counters, Energies, RodWorld};
