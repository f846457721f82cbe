//! The effects a scene can switch on. An effect that is not listed builds
//! no stage and costs nothing per step.

use serde::{Deserialize, Serialize};
use std::fmt;

/// What a scene simulates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModelKind {
    /// A discrete elastic rod (paper §2): free, in a tube, or in a channel.
    Rod,
    /// The cellular automaton of a biofilm on agar (paper §3.2–3.3).
    Cells,
    /// A Föppl–von Kármán film on a viscoelastic substrate (paper §3.1, §3.3).
    Plate,
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ModelKind::Rod => "rod",
            ModelKind::Cells => "cells",
            ModelKind::Plate => "plate",
        })
    }
}

/// An optional physical effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Effect {
    /// Twist: quasistatic twist angles, twist energy and the holonomy force
    /// (without it the rod is torsionally free, β = 0).
    Twist,
    /// Tube or channel walls (`[walls]`, with `[tube]` or `[channel]`).
    Walls,
    /// The rod's edges, as capsules of the filament radius, never overlap
    /// (`[self_contact]`).
    SelfContact,
    /// Cox slender-body drag in the unperturbed flow (`[flow]`).
    FluidDrag,
    /// Length growth and node insertion (`[growth]`).
    Growth,
    /// Viscous damping (`[damping]`).
    Damping,
    /// Uniform gravity (`[gravity]`).
    Gravity,
    /// A dead point load (`[load]`).
    EndLoad,
    /// Split-Bregman TV denoising of the residual strains (`[denoise]`).
    Denoise,
    /// Residual strains of the film from the cellular automaton (`[cells]`, `[coupling]`).
    Cells,
    /// Water migration in the film: Darcy flux, intake from the agar,
    /// swelling strain and softening, thin-film creep (`[poro]`).
    Poroelastic,
}

impl Effect {
    /// Every effect, in the order `biofilm check` lists them.
    pub const ALL: [Effect; 11] = [
        Effect::Twist,
        Effect::Walls,
        Effect::SelfContact,
        Effect::FluidDrag,
        Effect::Growth,
        Effect::Damping,
        Effect::Gravity,
        Effect::EndLoad,
        Effect::Denoise,
        Effect::Cells,
        Effect::Poroelastic,
    ];

    /// The preset key.
    pub fn key(self) -> &'static str {
        match self {
            Effect::Twist => "twist",
            Effect::Walls => "walls",
            Effect::SelfContact => "self_contact",
            Effect::FluidDrag => "fluid_drag",
            Effect::Growth => "growth",
            Effect::Damping => "damping",
            Effect::Gravity => "gravity",
            Effect::EndLoad => "end_load",
            Effect::Denoise => "denoise",
            Effect::Cells => "cells",
            Effect::Poroelastic => "poroelastic",
        }
    }

    /// Models the effect applies to.
    pub fn applies_to(self, m: ModelKind) -> bool {
        match m {
            ModelKind::Rod => !matches!(self, Effect::Denoise | Effect::Cells | Effect::Poroelastic),
            ModelKind::Cells => matches!(self, Effect::Denoise),
            ModelKind::Plate => matches!(self, Effect::Denoise | Effect::Cells | Effect::Poroelastic),
        }
    }
}

impl fmt::Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}
