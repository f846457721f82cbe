//! Rod parameters: material, discretisation, solver tolerances, ends and
//! initial shape. These structs are the `[rod]`, `[rod.start]`,
//! `[rod.end]` and `[rod.initial]` tables of a preset.
//!
//! Units: the rod equations are solved as written,
//! `m ẍ = −∂E/∂x + F`, in whatever consistent units the preset uses. The
//! paper's dimensionless form (§2.2.6, eq. newtondiscretedimensionless2)
//! is the special case `mass = 1`, `alpha = α' = 1`, `beta = β' = β/α`,
//! lengths in units of λ and time in units of T_elast; the preset layer
//! converts physical inputs to it and prints both.

use super::ends::{Ramp, RampShape};
use super::projection::ProjectionMethod;
use crate::check::{self, Invalid};
use serde::{Deserialize, Serialize};

/// Material and discretisation of a rod (`[rod]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RodParams {
    /// Number of interior nodes n: the rod has n + 2 nodes and n + 1 edges
    /// (paper §2.2). Default 100.
    pub n: usize,
    /// Length L between the rod's end points \[length\]; a clamped end's end
    /// point is the midpoint of its end edge (see [`EndKind::Clamped`]). Default 1.
    pub length: f64,
    /// Bending stiffness α = E_Y I [force · length²] (α' when dimensionless). Default 1.
    pub alpha: f64,
    /// Twisting stiffness β = G J [force · length²] (β' when dimensionless). Default 0.358, the paper's Fig. 7 value.
    pub beta: f64,
    /// Mass per node m of the initial discretisation \[mass\] (1 in the
    /// dimensionless form): the rod's mass per unit length is `m/Δ`, Δ the
    /// initial edge length, unless `mass_per_length` is given. Node masses
    /// then follow the Voronoi lengths (half at the free ends), so refining
    /// `n` at a fixed `mass_per_length` keeps the rod's mass. Default 1.
    pub mass: f64,
    /// Mass per unit length ρₗ \[mass/length\]; 0 takes `mass/Δ`. Default 0.
    pub mass_per_length: f64,
    /// Filament radius r \[length\]: wall clearance and drawing. Default 0.01.
    pub radius: f64,
    /// Node dynamics: `inertial` (Newton's law, Verlet; the paper's eq.
    /// newtondiscrete, default) or `overdamped` (no inertia: the drag
    /// balances the forces at every instant, the Stokes regime of a
    /// streamer; needs `fluid_drag` or `damping`; the projection then always
    /// uses the `fast` directions). See [`crate::rod::overdamped`].
    pub inertia: Inertia,
    /// Constraint directions of the projection: `symplectic` (SHAKE, no
    /// energy drift; default) or `fast` (the paper's fast projection,
    /// first-order dissipative). See [`crate::rod::projection`].
    pub projection: ProjectionMethod,
    /// Projection tolerance on `maxᵢ |Cᵢ|/|ēⁱ|` (≈ 2 × the largest edge strain). Default 1e-10.
    pub projection_tol: f64,
    /// Iteration cap of the projection. Default 50.
    pub projection_max_iter: u32,
    /// Tolerance of the quasistatic twist solve \[rad\]. Default 1e-10.
    pub twist_tol: f64,
    /// Newton iteration cap of the twist solve. Default 20.
    pub twist_max_iter: u32,
    /// Start end (node 0 / edge 0).
    pub start: EndParams,
    /// Far end (node n+1 / edge n).
    pub end: EndParams,
    /// Initial shape.
    pub initial: InitialShape,
}

/// How the nodes move (`rod.inertia`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Inertia {
    /// Newton's law with node masses, symplectic Verlet (paper §2.2.7).
    #[default]
    Inertial,
    /// No inertia: `Γ(v − U) = F + G`, linearly implicit in bending.
    Overdamped,
}

impl Default for RodParams {
    fn default() -> Self {
        Self {
            n: 100,
            length: 1.0,
            alpha: 1.0,
            beta: 0.358,
            mass: 1.0,
            mass_per_length: 0.0,
            inertia: Inertia::Inertial,
            radius: 0.01,
            projection: ProjectionMethod::Symplectic,
            projection_tol: 1e-10,
            projection_max_iter: 50,
            twist_tol: 1e-10,
            twist_max_iter: 20,
            start: EndParams { kind: EndKind::Clamped, ..EndParams::default() },
            end: EndParams::default(),
            initial: InitialShape::default(),
        }
    }
}

/// How an end of the rod is held.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum EndKind {
    /// No constraint: stress free (paper §2.2.2, "no boundary condition").
    #[default]
    Free,
    /// The end node is fixed; the end edge may turn and twist freely.
    Pinned,
    /// The end node slides along the rod's initial axis (a roller); the end
    /// edge may turn.
    Roller,
    /// The end edge is held: both its nodes are fixed and its material
    /// frame is fixed up to the imposed rotation. The continuum clamp sits
    /// at the edge's midpoint, which is where the rod's length is measured
    /// from (this makes the discrete cantilever second-order accurate).
    Clamped,
    /// As `Clamped`, but both nodes of the end edge slide together along the
    /// initial axis, so the end carries no axial force (Greenhill's twisted
    /// shaft with free end shortening).
    SlidingClamp,
}

impl EndKind {
    /// True when the end holds its material frame.
    pub fn is_clamp(self) -> bool {
        matches!(self, EndKind::Clamped | EndKind::SlidingClamp)
    }
}

/// One end of the rod (`[rod.start]`, `[rod.end]`).
///
/// The end's rotation about its tangent (the rod's direction there, from
/// start to end) at time t is
/// `twist_angle + twist_rate · t + 2π · twist_turns · r(t / ramp_time)`
/// and its held nodes are translated by `displacement · r(t / ramp_time)`,
/// with the ramp `r` of [`crate::rod::ends`] (`ramp`: `smooth` or `linear`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct EndParams {
    /// How the end is held. Default `free`.
    pub kind: EndKind,
    /// Imposed rotation of a clamped end's material frame about its tangent
    /// at t = 0 \[rad\]. Default 0.
    pub twist_angle: f64,
    /// Imposed rotation rate of a clamped end [rad per time unit]. Default 0.
    pub twist_rate: f64,
    /// Rotation of a clamped end about its tangent added over the ramp
    /// [turns, 1 = 2π rad]. Default 0.
    pub twist_turns: f64,
    /// Translation of a clamped or pinned end reached at the end of the
    /// ramp \[length\]; both nodes of a clamped end edge move together, so
    /// the end tangent is kept. Default [0, 0, 0].
    pub displacement: [f64; 3],
    /// Duration of the ramp of `twist_turns` and `displacement` \[time\];
    /// required (> 0) with either.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ramp_time: Option<f64>,
    /// Shape of the ramp: `smooth` (3u² − 2u³, starts and stops at rest;
    /// default) or `linear`.
    pub ramp: RampShape,
}

impl EndParams {
    /// True when the end is translated.
    pub fn is_displaced(&self) -> bool {
        self.displacement.iter().any(|c| *c != 0.0)
    }

    /// True when the end has something to ramp.
    pub fn has_ramp_motion(&self) -> bool {
        self.is_displaced() || self.twist_turns != 0.0
    }

    /// The end's ramp (a unit ramp when none was given: nothing moves along it).
    pub fn ramp(&self) -> Ramp {
        Ramp { time: self.ramp_time.unwrap_or(1.0), shape: self.ramp }
    }

    /// Number of nodes the end holds fixed in space (2 clamped, 1 pinned, 0 otherwise).
    pub fn fixed_nodes(&self) -> usize {
        match self.kind {
            EndKind::Clamped => 2,
            EndKind::Pinned => 1,
            _ => 0,
        }
    }

    fn validate(&self) -> Result<(), Invalid> {
        check::finite("twist_angle", self.twist_angle)?;
        check::finite("twist_rate", self.twist_rate)?;
        check::finite("twist_turns", self.twist_turns)?;
        for (k, c) in self.displacement.iter().enumerate() {
            check::finite(&format!("displacement[{k}]"), *c)?;
        }
        if !self.kind.is_clamp() && (self.twist_angle != 0.0 || self.twist_rate != 0.0 || self.twist_turns != 0.0) {
            let key = if self.twist_turns != 0.0 { "twist_turns" } else { "twist_rate" };
            return Err(Invalid::new(
                key,
                format!("{:?} end with imposed twist", self.kind),
                "imposed twist only on a `clamped` or `sliding_clamp` end",
            ));
        }
        if self.is_displaced() && self.fixed_nodes() == 0 {
            return Err(Invalid::new(
                "displacement",
                format!("{:?} on a {:?} end", self.displacement, self.kind),
                "a displacement only of a `clamped` or `pinned` end (a free, roller or sliding end has nothing \
                 held to move)",
            ));
        }
        match self.ramp_time {
            Some(t) if !(t.is_finite() && t > 0.0) => {
                Err(Invalid::new("ramp_time", t, "a finite ramp duration > 0 (an end cannot jump)"))
            }
            None if self.has_ramp_motion() => {
                Err(Invalid::new("ramp_time", "no value", "a ramp duration > 0 for `displacement` / `twist_turns`"))
            }
            _ => Ok(()),
        }
    }
}

/// Initial shape (`[rod.initial]`): a straight rod along `direction` from
/// `origin`, optionally perturbed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct InitialShape {
    /// Start end point \[length\]. Default the origin.
    pub origin: [f64; 3],
    /// Direction of the rod (normalised on use). Default +z.
    pub direction: [f64; 3],
    /// Amplitude of a random transverse displacement of the free nodes
    /// \[length\]; the reference lengths are then those of the perturbed rod,
    /// which therefore has a slight excess length (paper §2.2.7). Default 0.
    pub perturbation: f64,
    /// Amplitude of a deterministic transverse sine perturbation
    /// `a sin(π s / L)` along `bend_direction` \[length\]. Default 0.
    pub bow: f64,
    /// Direction of the sine perturbation (made perpendicular to `direction`). Default +x.
    pub bow_direction: [f64; 3],
}

impl Default for InitialShape {
    fn default() -> Self {
        Self {
            origin: [0.0; 3],
            direction: [0.0, 0.0, 1.0],
            perturbation: 0.0,
            bow: 0.0,
            bow_direction: [1.0, 0.0, 0.0],
        }
    }
}

fn unit_vector(key: &str, v: [f64; 3]) -> Result<(), Invalid> {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if v.iter().all(|c| c.is_finite()) && n > 1e-12 {
        Ok(())
    } else {
        Err(Invalid::new(key, format!("{v:?}"), "a finite, non-zero 3-vector"))
    }
}

impl RodParams {
    /// Mass per unit length ρₗ: `mass_per_length`, or `mass/Δ`.
    pub fn line_density(&self) -> f64 {
        if self.mass_per_length > 0.0 { self.mass_per_length } else { self.mass / self.edge_length() }
    }

    /// Largest stable Verlet step for bending with edges of length `edge`:
    /// `2/ω_max`, `ω_max = √(16α/(mΔ³))` (the top of the discrete biharmonic
    /// spectrum) with the node mass of such edges, `m = ρₗΔ`.
    pub fn bending_step_limit_for(&self, edge: f64) -> f64 {
        let m = self.line_density() * edge;
        2.0 / (16.0 * self.alpha / (m * edge * edge * edge)).sqrt()
    }

    /// [`Self::bending_step_limit_for`] at the rest edge length.
    pub fn bending_step_limit(&self) -> f64 {
        self.bending_step_limit_for(self.edge_length())
    }

    /// Range-checks every value.
    pub fn validate(&self) -> Result<(), Invalid> {
        check::count_in("n", self.n, 1, 1_000_000)?;
        check::positive("length", self.length)?;
        // A subnormal length (e.g. 1e-320) passes `positive` but its edges
        // underflow to zero and the frames cannot be built.
        if !(self.edge_length().is_normal() && self.length.is_normal()) {
            return Err(Invalid::new(
                "length",
                format!("{:e}", self.length),
                "a length whose edges L/(n+1) are normal numbers (> 1e-300)",
            ));
        }
        check::positive("alpha", self.alpha)?;
        check::non_negative("beta", self.beta)?;
        check::positive("mass", self.mass)?;
        check::non_negative("mass_per_length", self.mass_per_length)?;
        check::positive("radius", self.radius)?;
        check::in_range("projection_tol", self.projection_tol, 1e-15, 1e-2)?;
        if self.projection_max_iter == 0 {
            return Err(Invalid::new("projection_max_iter", 0, "an integer >= 1"));
        }
        check::in_range("twist_tol", self.twist_tol, 1e-15, 1e-2)?;
        if self.twist_max_iter == 0 {
            return Err(Invalid::new("twist_max_iter", 0, "an integer >= 1"));
        }
        for (name, e) in [("start", &self.start), ("end", &self.end)] {
            e.validate().map_err(|x| x.within(name))?;
            if self.inertia == Inertia::Overdamped && matches!(e.kind, EndKind::Roller | EndKind::SlidingClamp) {
                return Err(Invalid::new(
                    format!("{name}.kind"),
                    format!("{:?}", e.kind).to_lowercase(),
                    "free, pinned or clamped with rod.inertia = \"overdamped\" (its ends are fixed or free)",
                ));
            }
        }
        let i = &self.initial;
        unit_vector("initial.direction", i.direction)?;
        unit_vector("initial.bow_direction", i.bow_direction)?;
        for (k, c) in i.origin.iter().enumerate() {
            check::finite(&format!("initial.origin[{k}]"), *c)?;
        }
        check::non_negative("initial.perturbation", i.perturbation)?;
        check::finite("initial.bow", i.bow)?;
        self.check_reach()?;
        if i.perturbation > 0.25 * self.edge_length() {
            return Err(Invalid::new(
                "initial.perturbation",
                i.perturbation,
                format!(
                    "at most a quarter of the edge length ({:.3e}) so that the rod does not fold",
                    0.25 * self.edge_length()
                ),
            ));
        }
        Ok(())
    }

    /// Straight-rod position of node `i` before any perturbation (the held
    /// nodes stay there, see [`super::build::build_rod`]).
    pub fn straight_node(&self, i: usize) -> [f64; 3] {
        let (o, d) = (self.initial.origin, self.initial.direction);
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let dx = self.edge_length();
        let s = if self.start.kind.is_clamp() { -0.5 * dx } else { 0.0 } + i as f64 * dx;
        [o[0] + s * d[0] / n, o[1] + s * d[1] / n, o[2] + s * d[2] / n]
    }

    /// With both ends held in space, the innermost held nodes must stay
    /// within reach of each other along the whole ramp: an inextensible rod
    /// cannot span more than the reference length between them (that of the
    /// straight rod; a perturbed rod's slight excess length is not counted).
    /// The ends' distance is checked at 256 instants of the longer ramp
    /// (their ramps may differ).
    fn check_reach(&self) -> Result<(), Invalid> {
        let (ks, ke) = (self.start.fixed_nodes(), self.end.fixed_nodes());
        if ks == 0 || ke == 0 || !(self.start.is_displaced() || self.end.is_displaced()) {
            return Ok(());
        }
        let (a, b) = (ks - 1, self.n + 2 - ke);
        let (pa, pb) = (self.straight_node(a), self.straight_node(b));
        let span = (b - a) as f64 * self.edge_length();
        let (rs, re) = (self.start.ramp(), self.end.ramp());
        let t_max = rs.time.max(re.time);
        const SAMPLES: usize = 256;
        for j in 0..=SAMPLES {
            let t = t_max * j as f64 / SAMPLES as f64;
            let (us, ue) = (rs.value(t), re.value(t));
            let d: f64 = (0..3)
                .map(|c| {
                    let g = pb[c] + ue * self.end.displacement[c] - pa[c] - us * self.start.displacement[c];
                    g * g
                })
                .sum::<f64>()
                .sqrt();
            if d > span * (1.0 + 1e-9) {
                let key = if self.end.is_displaced() { "end.displacement" } else { "start.displacement" };
                return Err(Invalid::new(
                    key,
                    format!("{:?} (the held nodes {a} and {b} would be {d:.6} apart at t = {t:.4})", {
                        if self.end.is_displaced() { self.end.displacement } else { self.start.displacement }
                    }),
                    format!(
                        "a motion keeping them within the {span:.6} of inextensible rod between them \
                         (the rod cannot stretch)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Number of clamped ends (0, 1 or 2).
    pub fn clamped_ends(&self) -> usize {
        usize::from(self.start.kind.is_clamp()) + usize::from(self.end.kind.is_clamp())
    }

    /// Edge length Δ = L / (n + 1 − ½ · clamped ends): a clamped end edge
    /// reaches half an edge past the end point.
    pub fn edge_length(&self) -> f64 {
        self.length / (self.n as f64 + 1.0 - 0.5 * self.clamped_ends() as f64)
    }
}
