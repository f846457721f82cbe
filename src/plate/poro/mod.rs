//! Water migration through the agar/biofilm system: the film as a
//! poroelastic biphasic mixture (the `poroelastic` effect; equations,
//! sources and every choice in `docs/poroelastic.md`).
//!
//! What is modelled: a liquid fraction `φ` in the film, moved through the
//! network by Darcy's law driven by the gradient of the water potential
//! `ψ = p − Π` (pore pressure minus the matrix's osmotic pressure; Carpio,
//! Cebrián & Vidal 2019; Seminara et al. 2012); intake from the agar through
//! the bottom face, `J = L_a (ψ_a − ψ)`; the mixture's slow lateral creep by
//! lubrication, so that the biofilm/air surface `h` obeys a thin-film
//! equation; the swelling strain `−β (φ − φ₀) I` added to the film's
//! residual strain `ε⁰`, and its modulus softening as `E ((1−φ)/(1−φ₀))^m`.
//! The through-thickness problem is solved by [`column`](mod@column) (Terzaghi's
//! consolidation, swelling through the agar), the depth-averaged in-plane
//! problem on the plate's grid by [`film`]; [`stage`] plugs the latter into
//! the plate step.
//!
//! What is not: chemical species and nutrients (the papers' reaction–
//! diffusion part), a thickness-dependent bending stiffness (the FvK film
//! keeps its reference thickness `h`; the swelling enters through `ε⁰` and
//! `E`), the coupling of the creep flux to the plate's in-plane
//! displacement (the creep is the slow, viscous response; `u` the fast,
//! elastic one), surface tension and disjoining pressure at the rim.

pub mod column;
pub mod film;
pub mod law;
pub mod metrics;
pub mod params;
pub mod stage;

#[cfg(test)]
mod tests;

pub use film::PoroFilm;
pub use law::Law;
pub use params::{MatrixProfile, PermeabilityLaw, PoroGroups, PoroParams};
pub use stage::{PoroStage, PoroStep};

/// Errors of the poroelastic stage.
#[derive(Debug, thiserror::Error)]
pub enum PoroError {
    /// A parameter is out of range.
    #[error("poroelastic parameter {0}")]
    Invalid(#[from] crate::check::Invalid),
    /// A cell left the admissible states (the liquid fraction left [0, 1),
    /// a content became negative or non-finite) or a step exceeded the
    /// explicit limit.
    #[error(
        "poroelastic film diverged at step {step}: {quantity} = {value:.6e} at cell ({i}, {j}) \
         (explicit number 4 dt c/dx² = {explicit:.3})"
    )]
    Diverged {
        /// Plate step.
        step: u64,
        /// What went wrong.
        quantity: &'static str,
        /// Column.
        i: usize,
        /// Row.
        j: usize,
        /// The value found.
        value: f64,
        /// Largest `4 dt c/dx²` of the step.
        explicit: f64,
    },
}

/// The preset's part for the effect: a `[poro]` table with the effect,
/// its ranges and the explicit limit at the preset's `dt`; a warning for a
/// table without the effect. Keys as in the preset (`poro.…`).
pub fn validate_scene(p: &crate::preset::Preset, warnings: &mut Vec<String>) -> Result<(), crate::check::Invalid> {
    use crate::check::Invalid;
    use crate::preset::Effect;
    let on = p.effects.contains(&Effect::Poroelastic);
    match (&p.poro, &p.plate) {
        (Some(po), Some(pl)) if on => {
            po.validate_with(pl, p.dt)?;
        }
        (None, _) if on => {
            return Err(Invalid::new("effects", "\"poroelastic\"", "a [poro] table for the `poroelastic` effect"));
        }
        (Some(_), _) if !on => {
            warnings.push("[poro] is given but `poroelastic` is not in `effects`: it is ignored".into());
        }
        _ => {}
    }
    Ok(())
}

/// The lines `biofilm check` prints for a scene with the effect: the
/// poroelastic time scales beside the plate's, and the explicit limit.
pub fn check_lines(p: &crate::preset::Preset) -> Vec<String> {
    let (Some(po), Some(pl)) = (&p.poro, &p.plate) else { return Vec::new() };
    if !p.effects.contains(&crate::preset::Effect::Poroelastic) {
        return Vec::new();
    }
    let g = po.groups(pl, p.dt);
    vec![
        format!(
            "  poro: M = {:.4}, M_s = M + aΠ₀ = {:.4}; consolidation c = k₀M_s/μ = {:.4e}: water crosses the film \
             (h²/c) in {:.4e}, the colony (R²/c) in {:.4e}; intake time h/(L_a M_s) = {:.4e} (Bi = L_a μ h/k₀ = {:.3e})",
            g.m_oed, g.m_swell, g.consolidation, g.t_cross_film, g.t_cross_colony, g.t_intake, g.biot
        ),
        format!(
            "  poro equilibrium with the agar: φ = {:.4} (from φ₀ = {}), thickness {:+.2}%, in-plane ε⁰ = {:.4}, \
             E × {:.3}",
            g.phi_eq,
            po.phi0,
            100.0 * g.swelling_thickness,
            g.swelling_in_plane,
            g.modulus_factor
        ),
        format!(
            "  poro step: dt/substeps = {:.4e} is {:.2}× the explicit limit dx²/(4(c_max + D_lub)) = {:.4e} \
             (c_max = {:.4e}, D_lub = {:.4e}){}",
            g.dt_poro,
            g.dt_poro / g.dt_limit,
            g.dt_limit,
            g.c_max,
            g.d_lub_max,
            if g.dt_poro <= g.dt_limit { ": ok" } else { ": EXCEEDS it" }
        ),
    ]
}
