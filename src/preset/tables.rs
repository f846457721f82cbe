//! The preset file format: one struct per TOML table, every key documented
//! with its unit and default. Unknown keys are errors (`deny_unknown_fields`).
//!
//! Top-level keys every preset understands (so that `--set` works the same
//! on every scene): `dt`, `steps`, `seed`, `log_every`, plus
//! `log_interval` (simulated time between logged frames; 0 uses
//! `log_every`).

use super::effects::{Effect, ModelKind};
use crate::check::{self, Invalid};
use crate::flow::{CornerChannel, StokesParams};
use crate::rod::RodParams;
use crate::rod::forces::DragWeights;
use crate::rod::growth::GrowthParams;
use crate::walls::Treatment;
use crate::walls::tube::Stenosis;
use serde::{Deserialize, Serialize};

fn default_log_every() -> u64 {
    100
}

fn default_items_every() -> u64 {
    1
}

/// A whole preset file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    /// One-line description, shown by `biofilm presets`.
    #[serde(default)]
    pub description: String,
    /// What is simulated.
    pub model: ModelKind,
    /// Effects switched on.
    #[serde(default)]
    pub effects: Vec<Effect>,
    /// Time step, in the scene's time unit.
    pub dt: f64,
    /// Number of steps (`--steps` overrides).
    pub steps: u64,
    /// Seed of every random choice (`--seed` overrides). Default 0.
    #[serde(default)]
    pub seed: u64,
    /// Steps between logged frames. Default 100.
    #[serde(default = "default_log_every")]
    pub log_every: u64,
    /// Simulated time between logged frames; when > 0 it replaces `log_every`. Default 0.
    #[serde(default)]
    pub log_interval: f64,
    /// Logged frames per frame that carries the drawn items (images,
    /// meshes, centrelines); the frames between carry only the metrics, so
    /// plots stay fine-grained while the heavy items come less often. The
    /// first and last frames always carry them. Default 1 (every frame).
    #[serde(default = "default_items_every")]
    pub items_every: u64,
    /// The rod.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rod: Option<RodParams>,
    /// The cellular automaton (`model = "cells"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cells: Option<crate::cells::CellsParams>,
    /// The film (`model = "plate"`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plate: Option<crate::plate::PlateParams>,
    /// A prescribed residual strain of the film (`kind = "disc" | "ring" | …`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residual: Option<crate::plate::residual::ResidualStrainSpec>,
    /// How the automaton drives the film (`cells` effect).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coupling: Option<crate::plate::CouplingParams>,
    /// The film's water: poroelastic transport, intake and swelling
    /// (`poroelastic` effect).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub poro: Option<crate::plate::poro::PoroParams>,
    /// TV denoising of the residual strains (`denoise` effect).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub denoise: Option<crate::denoise::TvParams>,
    /// Physical units, from which the dimensionless rod groups are derived.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physical: Option<PhysicalParams>,
    /// A tube around the rod (helix scenes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tube: Option<TubeParams>,
    /// A channel with a 90° bend (corner-flow scenes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub channel: Option<CornerChannel>,
    /// What counts as reaching the opposite corner (corner-flow scenes).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner: Option<CornerParams>,
    /// The unperturbed flow and the drag it exerts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flow: Option<FlowParams>,
    /// How walls act.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub walls: Option<WallParams>,
    /// Rod self-contact (`self_contact` effect).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub self_contact: Option<crate::rod::contact::SelfContactParams>,
    /// Length growth.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub growth: Option<GrowthParams>,
    /// Viscous damping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<DampingParams>,
    /// Gravity.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<GravityParams>,
    /// A dead point load.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load: Option<LoadParams>,
    /// What is drawn.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub view: Option<ViewParams>,
}

/// `[tube]`: a tube along +z from z = 0 to z = `length`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TubeParams {
    /// Tube radius r_t \[length\]. Default 1.
    pub radius: f64,
    /// Tube length L_t \[length\]. Default 10.
    pub length: f64,
    /// An optional narrowed section (`[tube.stenosis]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stenosis: Option<Stenosis>,
}

impl Default for TubeParams {
    fn default() -> Self {
        Self { radius: 1.0, length: 10.0, stenosis: None }
    }
}

impl TubeParams {
    /// Range checks.
    pub fn validate(&self) -> Result<(), Invalid> {
        check::positive("radius", self.radius)?;
        check::positive("length", self.length)?;
        if let Some(s) = &self.stenosis {
            check::in_range("stenosis.center", s.center, 0.0, self.length)?;
            check::positive("stenosis.half_length", s.half_length)?;
            check::in_open_range("stenosis.depth", s.depth, 0.0, 1.0)?;
        }
        Ok(())
    }
}

/// Which unperturbed flow.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum FlowKind {
    /// Hagen–Poiseuille in the `[tube]`.
    #[default]
    Poiseuille,
    /// Stokes flow in the `[channel]`, solved at start-up (and cached).
    Corner,
    /// A regular-grid field read from `file`.
    Import,
    /// `max_speed` along `direction`, everywhere.
    Uniform,
}

/// `[flow]`: the unperturbed flow and Cox's drag in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct FlowParams {
    /// Which flow. Default `poiseuille`.
    pub kind: FlowKind,
    /// η = μ_f U₀ λ / (E_Y I / λ²), viscous over elastic forces (paper eq.
    /// newtondiscretedimensionless2). Default 3000 (Fig. 7).
    pub eta: f64,
    /// Factor on η in the drag: the equation is integrated with
    /// `η_eff = eta · eta_scale`. Default 1 (the paper's equation as
    /// printed). The corner presets keep the paper's η and set 1/2000, a
    /// calibration fitted so that the paper's thresholds in η (reach below
    /// 4000, dragged above 8000) fall at the paper's values; see docs/paper-notes.md.
    pub eta_scale: f64,
    /// κ = r/L, the thread's aspect ratio in Cox's formula. Default 0.05 (Fig. 7).
    pub kappa: f64,
    /// Form of Cox's coefficients: `two_term` (the paper's eq. force, κ ≤
    /// 0.1), `leading` (the 1/ln κ term) or `resummed` (`2/(ln(2/κ) + ½)`,
    /// `1/(ln(2/κ) − ½)`, equal to two_term to O(ε²), κ ≤ 0.4). Default `two_term`.
    pub cox: crate::rod::forces::CoxForm,
    /// What the drag quadrature weights are measured in. Default `thread`.
    pub drag_weights: DragWeights,
    /// Maximum speed of the unperturbed flow, in the scene's velocity unit
    /// (λ/T_elast in the dimensionless form): the Poiseuille centreline speed,
    /// or the corner flow's maximum on the inlet section. Default 1.
    pub max_speed: f64,
    /// Direction of the `uniform` flow (normalised). Default +x.
    pub direction: [f64; 3],
    /// Corner-channel solver settings (`[flow.solver]`).
    pub solver: StokesParams,
    /// Imported field file (`kind = "import"`): `x y z u v w` text.
    pub file: String,
    /// Factor converting the imported file's lengths to scene lengths. Default 1.
    pub length_scale: f64,
    /// Factor converting the imported file's velocities to scene velocities. Default 1.
    pub velocity_scale: f64,
    /// Directory of the corner-flow cache ("" = the platform cache directory). Default "".
    pub cache_dir: String,
    /// Initial node velocities: `fluid` (the fluid velocity at each node,
    /// as in the paper's Fig. 7) or `zero`. Default `fluid`.
    pub initial_velocity: InitialVelocity,
}

/// Initial velocity of a rod in a flow (`flow.initial_velocity`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum InitialVelocity {
    /// Equal to the unperturbed fluid velocity at the nodes.
    #[default]
    Fluid,
    /// At rest.
    Zero,
}

impl Default for FlowParams {
    fn default() -> Self {
        Self {
            kind: FlowKind::Poiseuille,
            eta: 3000.0,
            eta_scale: 1.0,
            kappa: 0.05,
            cox: crate::rod::forces::CoxForm::TwoTerm,
            drag_weights: DragWeights::Thread,
            max_speed: 1.0,
            direction: [1.0, 0.0, 0.0],
            solver: StokesParams::default(),
            file: String::new(),
            length_scale: 1.0,
            velocity_scale: 1.0,
            cache_dir: String::new(),
            initial_velocity: InitialVelocity::Fluid,
        }
    }
}

impl FlowParams {
    /// The η the drag uses, `eta · eta_scale`.
    pub fn eta_effective(&self) -> f64 {
        self.eta * self.eta_scale
    }

    /// Range checks.
    pub fn validate(&self) -> Result<(), Invalid> {
        check::non_negative("eta", self.eta)?;
        check::positive("eta_scale", self.eta_scale)?;
        check::positive("kappa", self.kappa)?;
        let max_kappa = self.cox.max_kappa();
        if self.kappa > max_kappa {
            let hint = match self.cox {
                crate::rod::forces::CoxForm::TwoTerm => {
                    " (the two-term f⊥ falls below f∥ above κ = 0.112; flow.cox = \"resummed\" holds to 0.4)"
                }
                _ => " (slender-body theory needs κ ≪ 1)",
            };
            return Err(Invalid::new("kappa", self.kappa, format!("a value in (0, {max_kappa}]{hint}")));
        }
        check::positive("max_speed", self.max_speed)?;
        let d = self.direction;
        let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(Invalid::new("direction", format!("{d:?}"), "a non-zero finite vector"));
        }
        check::positive("length_scale", self.length_scale)?;
        check::positive("velocity_scale", self.velocity_scale)?;
        self.solver.validate().map_err(|e| e.within("solver"))?;
        if self.kind == FlowKind::Import && self.file.is_empty() {
            return Err(Invalid::new("file", "\"\"", "the path of the field to import (kind = \"import\")"));
        }
        Ok(())
    }
}

/// `[corner]`: the corner-flow scene's observable, reaching the corner
/// opposite the attachment (seed §2.3, Fig. 7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CornerParams {
    /// A node touches the opposite corner edge when its centreline is
    /// within its contact distance (`rod.radius` from the re-entrant inner
    /// edge, `√2 rod.radius` from the outer one, where the thread touches
    /// both walls) plus this tolerance \[length\]. Default 0.05.
    pub reach_tolerance: f64,
}

impl Default for CornerParams {
    fn default() -> Self {
        Self { reach_tolerance: 0.05 }
    }
}

/// `[walls]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct WallParams {
    /// `projection` (default) or `penalty`.
    pub treatment: Treatment,
    /// Penalty spring constant k [force / length]. Default 1e4.
    pub stiffness: f64,
}

impl Default for WallParams {
    fn default() -> Self {
        Self { treatment: Treatment::Projection, stiffness: 1e4 }
    }
}

impl WallParams {
    /// Range checks.
    pub fn validate(&self) -> Result<(), Invalid> {
        check::positive("stiffness", self.stiffness)
    }
}

/// `[damping]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DampingParams {
    /// Damping rate γ [1/time]: force −γ m v per node. Default 1.
    pub rate: f64,
}

impl Default for DampingParams {
    fn default() -> Self {
        Self { rate: 1.0 }
    }
}

/// `[gravity]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct GravityParams {
    /// Acceleration [length/time²]. Default (0, −1, 0).
    pub g: [f64; 3],
}

impl Default for GravityParams {
    fn default() -> Self {
        Self { g: [0.0, -1.0, 0.0] }
    }
}

/// `[load]`: a dead point load.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LoadParams {
    /// Force \[force\]. Default (0, −1e-3, 0).
    pub force: [f64; 3],
    /// Node index; negative counts from the end (−1 = last node). Default −1.
    pub node: i64,
}

impl Default for LoadParams {
    fn default() -> Self {
        Self { force: [0.0, -1e-3, 0.0], node: -1 }
    }
}

/// What quantity colours the centreline.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ColorBy {
    /// Curvature |κb|/ℓ̄ at the vertices.
    #[default]
    Curvature,
    /// Twist density (θⁱ − θⁱ⁻¹)/ℓ̄.
    Twist,
}

/// `[view]`: what the recording shows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ViewParams {
    /// Draw the material frame of every k-th edge (0: none). Default 5.
    pub frames_every: usize,
    /// Length of the material-frame arrows, as a multiple of the filament radius. Default 4.
    pub frame_scale: f64,
    /// Colour of the centreline. Default `curvature`.
    pub color_by: ColorBy,
    /// Drawn filament radius as a multiple of the physical one (thin rods are
    /// hard to see). Default 1.
    pub radius_scale: f64,
}

impl Default for ViewParams {
    fn default() -> Self {
        Self { frames_every: 5, frame_scale: 4.0, color_by: ColorBy::Curvature, radius_scale: 1.0 }
    }
}

impl ViewParams {
    /// Range checks.
    pub fn validate(&self) -> Result<(), Invalid> {
        check::positive("frame_scale", self.frame_scale)?;
        check::positive("radius_scale", self.radius_scale)
    }
}

/// How the torsion constant J of the cross section is taken.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Torsion {
    /// J = πr⁴/2 = 2I, a solid circular section (Saint-Venant).
    #[default]
    SolidCylinder,
    /// J = I, as the paper states (§2.2.2); this is what its β' = 0.358 implies for ν ≈ 0.4.
    Paper,
}

/// `[physical]`: a rod described in SI units; the program derives the
/// paper's dimensionless groups (§2.2.6) and solves in units of λ and
/// T_elast. The keys `rod.alpha`, `rod.beta`, `rod.mass`, `rod.length`,
/// `rod.radius`, `flow.eta` and `flow.kappa` are then derived and must not
/// be given; `dt` is in units of T_elast.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PhysicalParams {
    /// Young's modulus E_Y \[Pa\]. Default 1e3 (a soft biofilm).
    pub young_modulus: f64,
    /// Poisson ratio ν. Default 0.4.
    pub poisson: f64,
    /// Filament radius r \[m\]. Default 5e-6.
    pub radius: f64,
    /// Density ρ [kg/m³]. Default 1000.
    pub density: f64,
    /// Filament length L \[m\]. Default 1e-4.
    pub length: f64,
    /// Fluid viscosity μ_f [Pa s]. Default 1e-3 (water).
    pub viscosity: f64,
    /// Characteristic velocity U₀ [m/s]. Default 1e-3.
    pub velocity_scale: f64,
    /// Characteristic length λ \[m\]. Default 1e-6 (the paper's 1 μm).
    pub length_scale: f64,
    /// Torsion constant convention. Default `solid_cylinder`.
    pub torsion: Torsion,
}

impl Default for PhysicalParams {
    fn default() -> Self {
        Self {
            young_modulus: 1e3,
            poisson: 0.4,
            radius: 5e-6,
            density: 1e3,
            length: 1e-4,
            viscosity: 1e-3,
            velocity_scale: 1e-3,
            length_scale: 1e-6,
            torsion: Torsion::SolidCylinder,
        }
    }
}

/// The dimensionless groups of a physical rod (paper §2.2.6).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Groups {
    /// Second moment of area I = πr⁴/4 \[m⁴\].
    pub second_moment: f64,
    /// Bending stiffness α = E_Y I [N m²].
    pub alpha: f64,
    /// Twisting stiffness β = G J [N m²].
    pub beta: f64,
    /// Node mass m = ρπr²L/(n+1) \[kg\].
    pub node_mass: f64,
    /// Elastic time T_elast = √(m λ³ / (E_Y I)) \[s\].
    pub t_elast: f64,
    /// α' = α T²/(m λ³) (= 1 with T = T_elast).
    pub alpha_prime: f64,
    /// β' = β T²/(m λ³) = β/α.
    pub beta_prime: f64,
    /// δ' = μ_f U₀ T²/m.
    pub delta_prime: f64,
    /// η = μ_f U₀ λ / (E_Y I/λ²).
    pub eta: f64,
    /// κ = r/L.
    pub kappa: f64,
    /// L/λ.
    pub length: f64,
    /// r/λ.
    pub radius: f64,
}

impl PhysicalParams {
    /// Range checks.
    pub fn validate(&self) -> Result<(), Invalid> {
        check::positive("young_modulus", self.young_modulus)?;
        check::in_open_range("poisson", self.poisson, -1.0, 0.5)?;
        check::positive("radius", self.radius)?;
        check::positive("density", self.density)?;
        check::positive("length", self.length)?;
        check::positive("viscosity", self.viscosity)?;
        check::positive("velocity_scale", self.velocity_scale)?;
        check::positive("length_scale", self.length_scale)?;
        if self.radius >= 0.5 * self.length {
            return Err(Invalid::new("radius", self.radius, "much less than the length (a slender filament)"));
        }
        Ok(())
    }

    /// The groups for a rod of n interior nodes (paper §2.2.6; T = T_elast).
    pub fn groups(&self, n: usize) -> Groups {
        let r = self.radius;
        let i = std::f64::consts::PI * r.powi(4) / 4.0;
        let j = match self.torsion {
            Torsion::SolidCylinder => 2.0 * i,
            Torsion::Paper => i,
        };
        let alpha = self.young_modulus * i;
        let beta = self.young_modulus / (2.0 * (1.0 + self.poisson)) * j;
        let m = self.density * std::f64::consts::PI * r * r * self.length / (n as f64 + 1.0);
        let lam = self.length_scale;
        let t = (m * lam.powi(3) / alpha).sqrt();
        Groups {
            second_moment: i,
            alpha,
            beta,
            node_mass: m,
            t_elast: t,
            alpha_prime: alpha * t * t / (m * lam.powi(3)),
            beta_prime: beta * t * t / (m * lam.powi(3)),
            delta_prime: self.viscosity * self.velocity_scale * t * t / m,
            eta: self.viscosity * self.velocity_scale * lam.powi(3) / alpha,
            kappa: r / self.length,
            length: self.length / lam,
            radius: r / lam,
        }
    }
}
