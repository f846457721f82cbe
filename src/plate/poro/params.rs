//! The `[poro]` table: the poroelastic film's material, the agar it sits on,
//! and the derived time scales and explicit step limit `biofilm check`
//! prints (see `docs/poroelastic.md`).
//!
//! Units are the plate's: lengths in grid spacings, stresses in units of the
//! film's Young's modulus, times in `η_v/E`.

use serde::{Deserialize, Serialize};

use super::law::Law;
use crate::check::{Invalid, in_open_range, non_negative, positive};
use crate::plate::PlateParams;

/// How the permeability depends on the liquid fraction.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PermeabilityLaw {
    /// `k = k₀ φ/φ₀`: vanishes with the liquid, so a drying cell stops
    /// conducting before it empties. The default.
    #[default]
    Linear,
    /// Kozeny–Carman, `k = k₀ (φ/φ₀)³ ((1−φ₀)/(1−φ))²`.
    KozenyCarman,
    /// `k = k₀` (the linear-poroelasticity tests; a cell can be drained dry).
    Constant,
}

/// Where the osmotically active matrix (EPS) of the colony is, as a factor
/// `π̂(x) ∈ [0, 1]` on the as-prepared matrix content.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MatrixProfile {
    /// The same matrix everywhere in the colony.
    #[default]
    Uniform,
    /// More matrix in a ring `r_in < r < r_out` (length units, centred on
    /// the grid, `tanh` edges of width `edge`), the factor `inside` elsewhere
    /// in the colony (the matrix-rich periphery of Seminara et al. 2012).
    Ring {
        /// Inner radius of the ring.
        r_in: f64,
        /// Outer radius of the ring.
        r_out: f64,
        /// Width of the `tanh` edges.
        edge: f64,
        /// Matrix factor off the ring, in [0, 1].
        inside: f64,
    },
}

/// Parameters of the poroelastic film (`[poro]` preset table, the
/// `poroelastic` effect).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PoroParams {
    /// Liquid volume fraction `φ₀` of the as-prepared colony, in (0, 1); the
    /// network is stress-free at `φ₀`. Default 0.9.
    pub phi0: f64,
    /// Osmotic pressure `Π₀` of the as-prepared matrix (stress units, ≥ 0).
    /// Default 1.2.
    pub osmotic_pressure: f64,
    /// Exponent `a` of `Π = Π₀ (c/c₀)^a` in the matrix concentration `c`
    /// (2: second virial coefficient; 9/4: de Gennes' semi-dilute scaling),
    /// ≥ 1. Integers take a fast path. Default 2.
    pub osmotic_exponent: f64,
    /// Where the matrix is. Default `uniform`.
    pub matrix: MatrixProfile,
    /// Intrinsic permeability `k₀` at `φ₀` (length², ≥ 0). Default 0.025.
    pub permeability: f64,
    /// How `k` depends on `φ`. Default `linear`.
    pub permeability_law: PermeabilityLaw,
    /// Viscosity `μ` of the interstitial liquid (stress × time, > 0). Default 1.
    pub liquid_viscosity: f64,
    /// Viscosity `η_b` of the biofilm's slow lateral creep (the lubrication
    /// flux `−h³/(3η_b) ∇p`; stress × time, > 0). Default 20.
    pub film_viscosity: f64,
    /// Hydraulic conductance `L_a` of the agar/biofilm interface (intake
    /// `J = L_a (ψ_a − ψ)`; length/(stress × time), ≥ 0; 0 seals the bottom).
    /// Default 2.5e-3.
    pub agar_conductance: f64,
    /// Water potential `ψ_a` of the agar (stress units; 0 is pure water, an
    /// agar with osmolytes is negative). Default 0.
    pub agar_potential: f64,
    /// In-plane swelling strain per unit change of `φ`, `β` in
    /// `ε⁰ += −β (φ − φ₀) I`. Default (absent): `1/(3(1−φ₀))`, the linear
    /// strain of isotropic free swelling with incompressible constituents.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub swelling_coefficient: Option<f64>,
    /// Exponent `m` of the film's softening `E(φ) = E ((1−φ)/(1−φ₀))^m`
    /// (≥ 0; 0 keeps the modulus). Integers take a fast path. Default 2.
    pub modulus_exponent: f64,
    /// Precursor film thickness outside the colony, as a fraction of the
    /// film thickness, in [1e-6, 0.5]. Default 1e-3.
    pub precursor: f64,
    /// Explicit poroelastic sub-steps per plate step (≥ 1): the transport
    /// step is `dt / substeps`, which must stay below the explicit limit.
    /// Default 1.
    pub substeps: u32,
}

impl Default for PoroParams {
    fn default() -> Self {
        Self {
            phi0: 0.9,
            osmotic_pressure: 1.2,
            osmotic_exponent: 2.0,
            matrix: MatrixProfile::Uniform,
            permeability: 0.025,
            permeability_law: PermeabilityLaw::Linear,
            liquid_viscosity: 1.0,
            film_viscosity: 20.0,
            agar_conductance: 2.5e-3,
            agar_potential: 0.0,
            swelling_coefficient: None,
            modulus_exponent: 2.0,
            precursor: 1e-3,
            substeps: 1,
        }
    }
}

/// Time scales and the explicit limit of a poroelastic film (printed by
/// `biofilm check`). Moduli in stress units, times in time units.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoroGroups {
    /// Oedometric (laterally confined) modulus of the network,
    /// `M = E(1−ν)/((1+ν)(1−2ν))`.
    pub m_oed: f64,
    /// Swelling modulus `M_s = M + a Π₀` of the as-prepared colony at `φ₀`.
    pub m_swell: f64,
    /// Consolidation coefficient `c = k₀ M_s/μ` (length²/time).
    pub consolidation: f64,
    /// Time for water to cross the film, `h²/c`.
    pub t_cross_film: f64,
    /// Time for water to cross the colony, `R²/c` (R: the layout's radius,
    /// else half the domain).
    pub t_cross_colony: f64,
    /// Intake time constant `h/(L_a M_s)` (∞ with a sealed bottom).
    pub t_intake: f64,
    /// Biot number of the interface, `L_a μ h/k₀`: the in-plane (lumped)
    /// model needs it ≪ 1.
    pub biot: f64,
    /// Equilibrium liquid fraction of full-matrix colony material with the agar.
    pub phi_eq: f64,
    /// Its thickness swelling strain `(1−φ₀)/(1−φ_eq) − 1`.
    pub swelling_thickness: f64,
    /// Its in-plane residual strain `−β (φ_eq − φ₀)` (negative: compressive).
    pub swelling_in_plane: f64,
    /// Its modulus factor `E(φ_eq)/E`.
    pub modulus_factor: f64,
    /// Largest `c(φ)` over the admissible range of `φ`.
    pub c_max: f64,
    /// Largest lubrication diffusivity `h² p/(3 η_b)` (thickness and pore
    /// pressure of swollen colony material).
    pub d_lub_max: f64,
    /// Explicit limit `dx²/(4(c_max + d_lub_max))` of one transport step.
    pub dt_limit: f64,
    /// The transport step `dt / substeps`.
    pub dt_poro: f64,
}

impl PoroParams {
    /// Range checks of the table alone; keys relative to `[poro]`.
    pub fn validate(&self) -> Result<(), Invalid> {
        in_open_range("phi0", self.phi0, 0.0, 1.0)?;
        non_negative("osmotic_pressure", self.osmotic_pressure)?;
        if !(self.osmotic_exponent.is_finite() && self.osmotic_exponent >= 1.0 && self.osmotic_exponent <= 10.0) {
            return Err(Invalid::new("osmotic_exponent", self.osmotic_exponent, "a number in [1, 10]"));
        }
        if let MatrixProfile::Ring { r_in, r_out, edge, inside } = &self.matrix {
            non_negative("matrix.r_in", *r_in)?;
            if !(r_out.is_finite() && *r_out > *r_in) {
                return Err(Invalid::new("matrix.r_out", r_out, format!("a number > matrix.r_in = {r_in}")));
            }
            positive("matrix.edge", *edge)?;
            crate::check::in_range("matrix.inside", *inside, 0.0, 1.0)?;
        }
        non_negative("permeability", self.permeability)?;
        positive("liquid_viscosity", self.liquid_viscosity)?;
        positive("film_viscosity", self.film_viscosity)?;
        non_negative("agar_conductance", self.agar_conductance)?;
        crate::check::finite("agar_potential", self.agar_potential)?;
        if let Some(b) = self.swelling_coefficient {
            crate::check::finite("swelling_coefficient", b)?;
        }
        if !(self.modulus_exponent.is_finite() && (0.0..=10.0).contains(&self.modulus_exponent)) {
            return Err(Invalid::new("modulus_exponent", self.modulus_exponent, "a number in [0, 10]"));
        }
        crate::check::in_range("precursor", self.precursor, 1e-6, 0.5)?;
        if self.substeps == 0 || self.substeps > 10_000 {
            return Err(Invalid::new("substeps", self.substeps, "an integer in [1, 10000]"));
        }
        Ok(())
    }

    /// `β`: the given coefficient or `1/(3(1−φ₀))`.
    pub fn beta(&self) -> f64 {
        self.swelling_coefficient.unwrap_or(1.0 / (3.0 * (1.0 - self.phi0)))
    }

    /// Checks the table against the film and the time step: validated
    /// ranges, an agar that does not dry the colony out, and the explicit
    /// limit. Keys relative to the preset (`poro.…`).
    pub fn validate_with(&self, plate: &PlateParams, dt: f64) -> Result<PoroGroups, Invalid> {
        self.validate().map_err(|e| e.within("poro"))?;
        let law = Law::new(self, plate);
        // Matrix-free material dries towards p = ψ_a; it must keep liquid.
        if law.equilibrium_phi(0.0) <= 1e-3 {
            return Err(Invalid::new(
                "poro.agar_potential",
                self.agar_potential,
                format!("a potential > −{:.4} (below it the agar drains the film dry)", law.m_oed * self.phi0),
            ));
        }
        let g = self.groups(plate, dt);
        if g.dt_poro > g.dt_limit {
            let need = (dt / g.dt_limit).ceil();
            return Err(Invalid::new(
                "poro.substeps",
                self.substeps,
                format!(
                    "at least {need}: dt/substeps = {:.4e} exceeds the explicit poroelastic limit \
                     dx²/(4(c_max + D_lub)) = {:.4e} (or lower dt)",
                    g.dt_poro, g.dt_limit
                ),
            ));
        }
        Ok(g)
    }

    /// The derived time scales and limit for `plate` and the step `dt`.
    pub fn groups(&self, plate: &PlateParams, dt: f64) -> PoroGroups {
        let law = Law::new(self, plate);
        let h = plate.thickness;
        let phi0 = self.phi0;
        let m_swell = law.swelling_modulus(phi0, 1.0);
        let c = law.k_mu * m_swell;
        let radius = match plate.layout {
            crate::plate::FilmLayout::Disc { radius, .. } | crate::plate::FilmLayout::Corona { radius, .. } => radius,
            crate::plate::FilmLayout::Uniform => 0.5 * plate.n as f64 * plate.dx,
        };
        let phi_eq = law.equilibrium_phi(1.0);
        let phi_dry = law.equilibrium_phi(0.0);
        // φ stays between the as-prepared value and the equilibria of full-
        // and no-matrix material (intake drives every cell to its
        // equilibrium; transport mixes them).
        let (lo, hi) = (phi0.min(phi_eq).min(phi_dry), phi0.max(phi_eq).max(phi_dry));
        let c_max = (0..=64)
            .map(|k| lo + (hi - lo) * k as f64 / 64.0)
            .flat_map(|phi| [law.consolidation(phi, 0.0), law.consolidation(phi, 1.0)])
            .fold(0.0f64, f64::max);
        let h_max = h * (1.0 - phi0) / (1.0 - hi);
        let p_max = law.pore_pressure(hi).abs().max(law.pore_pressure(lo).abs());
        let d_lub_max = law.lub * h_max * h_max * p_max;
        let dt_limit = plate.dx * plate.dx / (4.0 * (c_max + d_lub_max));
        PoroGroups {
            m_oed: law.m_oed,
            m_swell,
            consolidation: c,
            t_cross_film: h * h / c,
            t_cross_colony: radius * radius / c,
            t_intake: if self.agar_conductance > 0.0 { h / (self.agar_conductance * m_swell) } else { f64::INFINITY },
            biot: self.agar_conductance * self.liquid_viscosity * h / self.permeability,
            phi_eq,
            swelling_thickness: (1.0 - phi0) / (1.0 - phi_eq) - 1.0,
            swelling_in_plane: -law.beta * (phi_eq - phi0),
            modulus_factor: law.modulus_factor(phi_eq),
            c_max,
            d_lub_max,
            dt_limit,
            dt_poro: dt / self.substeps as f64,
        }
    }
}
