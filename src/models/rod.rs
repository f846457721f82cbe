//! Rod scenes: a free rod (validation cases), a rod in a tube (helices,
//! Fig. 4) or in a corner channel (Figs. 6–7). One pipeline, assembled
//! from the scene's effects; the geometry decides the metrics and layout.

use super::{BuildError, BuildMode, draw, flow_field, helix};
use crate::flow::CornerChannel;
use crate::flow::VelocityField;
use crate::math::DVec3;
use crate::preset::{Effect, SceneSpec, ViewParams};
use crate::rod::contact::penalty::SelfContactPenalty;
use crate::rod::contact::projection::SelfContactProjector;
use crate::rod::contact::{self, ContactTreatment};
use crate::rod::forces::{CoxDrag, Damping, EndLoad, Gravity};
use crate::rod::growth::Growth;
use crate::rod::{Contact, RodEffects, RodError, RodPipeline, StageError, reaction};
use crate::sim::{Model, SimError};
use crate::viz::{Item, Layout, Panel3D};
use crate::walls::{
    BoxUnionWall, RootFillet, Treatment, TubeProfile, TubeWall, WallGeometry, WallPenalty, WallProjector,
};
use rand::SeedableRng;
use serde_json::{Map, Value, json};
use std::sync::Arc;

/// What surrounds the rod.
#[derive(Clone, Copy)]
enum Surround {
    Free,
    Tube { radius: f64, length: f64 },
    Channel(CornerChannel),
}

/// A node within this fraction of the filament radius beyond its contact
/// distance counts as touching the wall.
pub const CONTACT_TOLERANCE: f64 = 0.01;

/// Helix metrics ignore this many tube radii at each clamped end.
pub const HELIX_MARGIN_RADII: f64 = 3.0;

/// A runnable rod scene.
pub struct RodModel {
    /// The pipeline (public for tests and studies).
    pub pipe: RodPipeline,
    view: ViewParams,
    surround: Surround,
    wall: Option<Arc<dyn WallGeometry>>,
    flow: Option<Arc<dyn VelocityField>>,
    /// How the flow was obtained (for `check` and the log).
    pub flow_note: Option<String>,
    color_scale: f64,
    tip0: DVec3,
    max_residual: f64,
    /// The corner opposite the attachment (corner channels only).
    target_corner: Option<DVec3>,
    /// A node touches the opposite corner edge within this planar distance
    /// of it: its contact distance plus `corner.reach_tolerance`.
    corner_reach: f64,
    /// First time a free node touched the opposite corner edge.
    corner: Option<f64>,
    min_corner_distance: f64,
    /// The preset's η and the η the drag uses (`eta · eta_scale`).
    eta: Option<(f64, f64)>,
    /// Whether the `walls` effect acts (the wall may exist only for drawing).
    walls_on: bool,
    /// The stable-step estimate of the scene, for the divergence hint.
    stable: Option<(f64, &'static str)>,
    /// Largest [`RodModel::wall_penetration`] after any step so far.
    max_penetration: f64,
    /// The clearance fillet of a start clamp attached on the wall.
    root: Option<RootFillet>,
    /// Self-contact, when the scene has it: the filament radius and the
    /// arc below which pairs are skipped.
    self_contact: Option<(f64, f64)>,
    /// Largest overlap of two edges, `2r − d`, after any step so far.
    max_self_overlap: f64,
}

/// Corner-flow metrics of a thread (paper §2.3, Fig. 7).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CornerMetrics {
    /// End-to-end distance from the attachment to the free end.
    pub end_to_end: f64,
    /// Angle of the end-to-end vector, in the mid-plane, to the outlet
    /// axis +y \[deg\], in (−180, 180]: 0 aligned with the stream, +90 across
    /// it towards the outer wall, −90 towards the inner wall (upstream along
    /// the inlet arm); from the inner wall the outer corner is near +135,
    /// from the outer wall the inner corner near −45.
    pub angle_deg: f64,
    /// Distance from the free end to the corner opposite the attachment
    /// ([`CornerChannel::opposite_corner`]) on the mid-plane.
    pub distance_to_corner: f64,
    /// Mean angle between the thread's edges and the local flow [deg, 0–90],
    /// over edges where the fluid moves.
    pub angle_to_flow_deg: f64,
}

/// The largest stable time step of the explicit parts of a rod scene and
/// what limits it: bending `2/√(16α/(mΔ³))` (the top of the discrete
/// biharmonic spectrum), bending under an imposed twist (below), and
/// penalty walls `2√(m/k)`. Drag and damping are implicit and do not limit it.
///
/// Twist: with the `twist` effect and clamps turned by a total angle Φ
/// (the largest over the run: `twist_angle`, `twist_rate` and the ramped
/// `twist_turns`; twist density τ = Φ/L, twisting moment βτ), the explicit holonomy force
/// stiffens the grid-scale modes. The bending limit is divided by
/// `1 + 2.5 βτΔ/α` ([`TWIST_STIFFENING`]), a bound fitted to the measured
/// divergence thresholds of the twisted shaft (`presets/hard/twist_far.toml`,
/// n = 60, α = β = 1): βτΔ/α = 0.17, 0.375, 0.75, 1.5 diverge below dt/h_bend
/// = ≥0.94, 0.65, 0.40, 0.27, where this bound gives 0.70, 0.52, 0.35, 0.21.
/// Without it `check` called dt = 0.73 h_bend "ok" at βτΔ/α = 0.75 and the
/// run diverged within 700 steps.
pub fn stable_step(scene: &SceneSpec) -> Option<(f64, &'static str)> {
    let p = &scene.preset;
    let rod = p.rod.as_ref()?;
    // Growth splits edges at split_factor × Δ into halves: the shortest edge.
    let d = rod.edge_length()
        * p.growth.as_ref().filter(|_| scene.has(Effect::Growth)).map_or(1.0, |g| (0.5 * g.split_factor).min(1.0));
    if rod.inertia == crate::rod::Inertia::Overdamped {
        return overdamped_step(scene, d);
    }
    let h_bend = rod.bending_step_limit_for(d);
    let mut best = (h_bend, "bending (2/√(16α/(mΔ³)))");
    if scene.has(Effect::Twist) {
        // The largest imposed twist over the run (clamps turned at a rate
        // or along a ramp wind on).
        let t_end = p.steps as f64 * p.dt;
        let angle = |e: &crate::rod::EndParams| {
            e.twist_angle + e.twist_rate * t_end + std::f64::consts::TAU * e.twist_turns * e.ramp().value(t_end)
        };
        // Twist is stored only between two clamps; a free end lets it out.
        let phi = if rod.clamped_ends() == 2 { (angle(&rod.end) - angle(&rod.start)).abs() } else { 0.0 };
        let g = rod.beta * phi / rod.length * d / rod.alpha;
        if g > 0.0 {
            best = (
                h_bend / (1.0 + TWIST_STIFFENING * g),
                "bending under the imposed twist (2/√(16α/(mΔ³)) / (1 + 2.5 βτΔ/α))",
            );
        }
    }
    // Node mass of the shortest edges, m = ρₗΔ.
    let m = rod.line_density() * d;
    if scene.has(Effect::Walls) && p.walls.unwrap_or_default().treatment == Treatment::Penalty {
        let k = p.walls.unwrap_or_default().stiffness;
        let h = 2.0 * (m / k).sqrt();
        if h < best.0 {
            best = (h, "penalty walls (2√(m/k), m = ρₗΔ)");
        }
    }
    let contact = p.self_contact.unwrap_or_default();
    if scene.has(Effect::SelfContact) && contact.treatment == ContactTreatment::Penalty {
        // Two nodes pressed together: the reduced mass m/2 on the spring k.
        let h = 2.0 * (0.5 * m / contact.stiffness).sqrt();
        if h < best.0 {
            best = (h, "penalty self-contact (2√(m/(2k)), m = ρₗΔ)");
        }
    }
    Some(best)
}

/// The step limit of the overdamped mode ([`crate::rod::overdamped`]):
/// bending is implicit, so what limits it is the flow, resolved when a node
/// moves at most a tenth of an edge per step (`0.1 Δ / U`, `U` the flow's
/// `max_speed`), and the explicit stiff terms, whose rate is `k/c` with the
/// node drag c in place of the mass: penalty walls `2c/k`, penalty
/// self-contact `c/k`. Without fluid drag the damping rate gives c = γm.
fn overdamped_step(scene: &SceneSpec, d: f64) -> Option<(f64, &'static str)> {
    let p = &scene.preset;
    let rod = p.rod.as_ref()?;
    let mut c = 0.0;
    let mut best = (f64::INFINITY, "nothing explicit (overdamped, bending implicit)");
    if scene.has(Effect::FluidDrag)
        && let Some(f) = &p.flow
    {
        let coef = f.cox.coefficients(f.kappa);
        let unit = match f.drag_weights {
            crate::rod::forces::DragWeights::Thread => rod.length,
            crate::rod::forces::DragWeights::Lambda => 1.0,
        };
        c += f.eta_effective() * std::f64::consts::TAU * coef.par * d / unit;
        best = (0.1 * d / f.max_speed, "the flow (0.1 Δ/U: a tenth of an edge per step)");
    }
    if scene.has(Effect::Damping) {
        c += p.damping.unwrap_or_default().rate * rod.line_density() * d;
    }
    if scene.has(Effect::Walls) && p.walls.unwrap_or_default().treatment == Treatment::Penalty {
        let h = 2.0 * c / p.walls.unwrap_or_default().stiffness;
        if h < best.0 {
            best = (h, "penalty walls (2c/k, c the node drag)");
        }
    }
    let contact = p.self_contact.unwrap_or_default();
    if scene.has(Effect::SelfContact) && contact.treatment == ContactTreatment::Penalty {
        let h = c / contact.stiffness;
        if h < best.0 {
            best = (h, "penalty self-contact (c/k, c the node drag)");
        }
    }
    Some(best)
}

/// Thread-scale numbers of Cox's drag in a rod scene (printed by
/// `biofilm check`): whether the flow or the thread's elasticity shapes it,
/// and on what time scales. `U` is the flow's `max_speed` (the Poiseuille
/// centreline or the corner flow's inlet maximum).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DragGroups {
    /// Perpendicular drag coefficient of the whole thread, force per unit
    /// relative speed: `Γ⊥ = η 2π f⊥ Σᵢwᵢ` (Σwᵢ = 1 for `thread` weights, L
    /// for `lambda`; eq. `force`, f⊥ from κ).
    pub gamma_perp: f64,
    /// Elastoviscous number `Sp = Γ⊥ U L² / (8α)`: the tip deflection over
    /// the length of a clamped straight thread held across a uniform stream
    /// `U` (cantilever under the uniform load `q = Γ⊥U/L`, `δ = qL⁴/(8α)`),
    /// valid as a deflection for Sp ≪ 1. Sp ≫ 1: the thread is carried like
    /// a string; Sp ≪ 1: it keeps its shape.
    pub elastoviscous: f64,
    /// Time for a node's velocity to relax to the flow, `m / (Γ⊥ wᵢ)`.
    pub node_relaxation: f64,
    /// Overdamped relaxation time of the first bending mode in the fluid,
    /// `ζ L⁴ / (λ₁⁴ α)` with `ζ = Γ⊥/L` and `λ₁ = 1.8751` (clamped–free).
    pub bending_relaxation: f64,
    /// Advection time over one thread length, `L / U`.
    pub advection: f64,
}

/// [`DragGroups`] of a scene with the `fluid_drag` effect.
pub fn drag_groups(scene: &SceneSpec) -> Option<DragGroups> {
    let p = &scene.preset;
    if !scene.has(Effect::FluidDrag) {
        return None;
    }
    let (rod, f) = (p.rod.as_ref()?, p.flow.as_ref()?);
    let coef = f.cox.coefficients(f.kappa);
    let l = rod.length;
    let weights = match f.drag_weights {
        crate::rod::forces::DragWeights::Thread => 1.0,
        crate::rod::forces::DragWeights::Lambda => l,
    };
    let gamma_perp = f.eta_effective() * std::f64::consts::TAU * coef.perp * weights;
    let node_weight = rod.edge_length() / l;
    let u = f.max_speed;
    const LAMBDA1: f64 = 1.875_104_068_711_961;
    Some(DragGroups {
        gamma_perp,
        elastoviscous: gamma_perp * u * l * l / (8.0 * rod.alpha),
        node_relaxation: rod.line_density() * rod.edge_length() / (gamma_perp * node_weight),
        bending_relaxation: (gamma_perp / l) * l.powi(4) / (LAMBDA1.powi(4) * rod.alpha),
        advection: l / u,
    })
}

/// Whether a corner-flow thread can touch the corner opposite its
/// attachment at all (printed by `biofilm check`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerReach {
    /// Planar distance from the attachment to the opposite corner edge.
    pub distance: f64,
    /// The reach radius: the contact distance plus `corner.reach_tolerance`.
    pub reach: f64,
    /// The longest the thread gets: `rod.length`, or `growth.stop_length`
    /// with the `growth` effect.
    pub longest: f64,
    /// Whether the opposite corner is the inner (re-entrant) one.
    pub inner: bool,
}

impl CornerReach {
    /// Length a straight thread needs to touch the corner, `distance − reach`.
    pub fn needed(&self) -> f64 {
        self.distance - self.reach
    }

    /// Whether the thread is long enough to touch the corner at all.
    pub fn possible(&self) -> bool {
        self.longest >= self.needed()
    }
}

/// [`CornerReach`] of a scene in a corner channel.
pub fn corner_reach(scene: &SceneSpec) -> Option<CornerReach> {
    let p = &scene.preset;
    let (rod, c) = (p.rod.as_ref()?, p.channel.as_ref()?);
    let a = DVec3::from_array(rod.initial.origin);
    let oc = c.opposite_corner(a);
    let longest = match &p.growth {
        Some(g) if scene.has(Effect::Growth) && g.stop_length > 0.0 => g.stop_length.max(rod.length),
        _ => rod.length,
    };
    Some(CornerReach {
        distance: (a.x - oc.x).hypot(a.y - oc.y),
        reach: c.corner_contact_distance(oc, rod.radius) + p.corner.unwrap_or_default().reach_tolerance,
        longest,
        inner: oc == c.inner_corner(),
    })
}

/// The tube or channel around the rod, and its wall geometry.
fn surroundings(scene: &SceneSpec) -> (Surround, Option<Arc<dyn WallGeometry>>) {
    let p = &scene.preset;
    if let Some(t) = p.tube {
        let w = TubeWall::new(TubeProfile::new(t.radius, t.length, t.stenosis), t.length);
        (Surround::Tube { radius: t.radius, length: t.length }, Some(Arc::new(w)))
    } else if let Some(c) = p.channel {
        (Surround::Channel(c), Some(Arc::new(BoxUnionWall::new(&c.fluid_boxes(), "corner channel"))))
    } else {
        (Surround::Free, None)
    }
}

/// The closest pair of edges of `rod` closer than `2 radius + margin`
/// (`skip` the pair rule's arc), if any.
fn closest_pair(rod: &crate::rod::Rod, radius: f64, skip: f64, margin: f64) -> Option<contact::Pair> {
    let mut prefix = Vec::new();
    contact::rest_prefix(&rod.rest, &mut prefix);
    let mut pairs = Vec::new();
    let (mut hash, mut scratch) = (Default::default(), Default::default());
    contact::pairs_within(&rod.x, &prefix, skip, 2.0 * radius + margin, &mut hash, &mut scratch, &mut pairs);
    pairs.into_iter().min_by(|a, b| a.distance.total_cmp(&b.distance))
}

/// A flow field and how it was obtained (for `check` and the log).
type FlowAndNote = (Arc<dyn VelocityField>, String);

/// The stages of the scene's effects, and the flow field with the note
/// of how it was obtained when the thread feels a flow.
fn effects(
    scene: &SceneSpec,
    rod: &crate::rod::RodParams,
    wall: Option<&Arc<dyn WallGeometry>>,
    root: Option<RootFillet>,
    mode: BuildMode,
) -> Result<(RodEffects, Option<FlowAndNote>), BuildError> {
    let p = &scene.preset;
    let mut fx = RodEffects { twist: scene.has(Effect::Twist), ..Default::default() };
    if scene.has(Effect::Gravity) {
        fx.forces.push(Box::new(Gravity { g: DVec3::from_array(p.gravity.unwrap_or_default().g) }));
    }
    if scene.has(Effect::EndLoad) {
        let l = p.load.unwrap_or_default();
        fx.forces.push(Box::new(EndLoad { force: DVec3::from_array(l.force), node: l.node }));
    }
    if scene.has(Effect::Walls) {
        let w = wall.cloned().ok_or_else(|| BuildError::Setup("walls need a [tube] or [channel]".into()))?;
        let wp = p.walls.unwrap_or_default();
        match wp.treatment {
            Treatment::Penalty => {
                fx.forces.push(Box::new(WallPenalty { wall: w, clearance: rod.radius, stiffness: wp.stiffness }))
            }
            Treatment::Projection => {
                let projector = WallProjector::new(w, rod.radius);
                fx.wall_projection = Some(Box::new(match root {
                    Some(r) => projector.with_root(r),
                    None => projector,
                }))
            }
        }
    }
    if scene.has(Effect::SelfContact) {
        let sc = p.self_contact.unwrap_or_default();
        match sc.treatment {
            ContactTreatment::Projection => {
                fx.self_contact = Some(Box::new(SelfContactProjector::new(&sc, rod.radius)))
            }
            ContactTreatment::Penalty => fx.forces.push(Box::new(SelfContactPenalty::new(&sc, rod.radius))),
        }
    }
    let mut flow = None;
    if scene.has(Effect::FluidDrag) {
        let f = p.flow.clone().unwrap_or_default();
        let (field, note) = flow_field::build(p, mode)?;
        fx.implicit.push(Box::new(CoxDrag {
            field: field.clone(),
            coef: f.cox.coefficients(f.kappa),
            eta: f.eta_effective(),
            weights: f.drag_weights,
            initial_length: rod.length,
        }));
        flow = Some((field, note));
    }
    if scene.has(Effect::Damping) {
        fx.implicit.push(Box::new(Damping { rate: p.damping.unwrap_or_default().rate }));
    }
    if scene.has(Effect::Growth) {
        let mut growth = Growth::new(p.growth.clone().unwrap_or_default(), rod.edge_length());
        if let Some(w) = wall.filter(|_| scene.has(Effect::Walls)) {
            growth = growth.with_walls(w.clone(), rod.radius);
        }
        fx.post.push(Box::new(growth));
    }
    Ok((fx, flow))
}

/// The clearance fillet of a start clamp attached on the wall (its clamp
/// point `rod.initial.origin` within `rod.radius` of it), or `None`; an
/// attachment behind the wall, or a clamp pointing into or along it, is
/// an input error.
fn root_fillet(rod: &crate::rod::RodParams, wall: &dyn WallGeometry) -> Result<Option<RootFillet>, BuildError> {
    if rod.start.kind != crate::rod::EndKind::Clamped {
        return Ok(None);
    }
    let a = DVec3::from_array(rod.initial.origin);
    let q = wall.query(a);
    // Round-off of an attachment written on the wall.
    let on_wall = 1e-9 * rod.length;
    if q.distance < -on_wall {
        return Err(BuildError::Input(format!(
            "rod.initial.origin: the attachment ({:.3}, {:.3}, {:.3}) lies {:.3} inside the wall of the {}; \
             put it on the wall or in the fluid",
            a.x,
            a.y,
            a.z,
            -q.distance,
            wall.name()
        )));
    }
    if q.distance >= rod.radius {
        return Ok(None);
    }
    // The normal is not defined on the wall itself: take it just inside,
    // along the thread.
    let t = DVec3::from_array(rod.initial.direction).normalize();
    let probe = wall.query(a + 1e-6 * rod.length * t);
    let sin_angle = if probe.distance > 0.0 { t.dot(probe.normal) } else { -1.0 };
    if sin_angle <= 1e-3 {
        return Err(BuildError::Input(format!(
            "rod.initial.direction: the thread attached on the wall of the {} at ({:.3}, {:.3}, {:.3}) points into \
             or along the wall (its component along the inward normal is {sin_angle:.3}); point it into the fluid",
            wall.name(),
            a.x,
            a.y,
            a.z
        )));
    }
    Ok(Some(RootFillet { sin_angle }))
}

/// Checks that no free node of the initial rod lies outside the walls and,
/// with projection walls, moves the rod onto their clearance (positions
/// only) so that the first step does not turn the push into velocity.
fn place_against_walls(
    pipe: &mut RodPipeline,
    wall: &dyn WallGeometry,
    treatment: Treatment,
) -> Result<(), BuildError> {
    let r = &pipe.world.rod;
    for (i, x) in r.x.iter().enumerate() {
        if !r.dof[i].is_fixed() && wall.query(*x).distance < 0.0 {
            return Err(BuildError::Input(format!(
                "rod.initial: node {i} of the initial rod, at ({:.3}, {:.3}, {:.3}), lies outside the {}; \
                 shorten rod.length or change rod.initial.origin/direction",
                x.x,
                x.y,
                x.z,
                wall.name()
            )));
        }
    }
    if treatment == Treatment::Projection {
        let radius = pipe.world.params.radius;
        pipe.settle_on_walls().map_err(|e| {
            BuildError::Input(format!(
                "rod.initial: the initial rod cannot be moved to rod.radius = {radius} from the walls ({e}); \
                 move rod.initial.origin/direction away from the walls, or reduce rod.radius"
            ))
        })?;
    }
    Ok(())
}

/// Reaction metrics of a held start: |force|, axial force (tension > 0),
/// |moment| about the clamp point, axial moment; see [`reaction::EndReaction`].
pub const START_REACTION: [&str; 4] = ["start_force", "start_force_axial", "start_moment", "start_moment_axial"];

/// The same at the far end (`[rod.end]`).
pub const END_REACTION: [&str; 4] = ["end_force", "end_force_axial", "end_moment", "end_moment_axial"];

/// Factor of the twist term in [`stable_step`] (measured, see there).
pub const TWIST_STIFFENING: f64 = 2.5;

impl RodModel {
    /// Builds the rod, its surroundings and the stages of its effects:
    /// the walls, the effects' stages, the initial rod, its placement
    /// against the walls and its initial velocity.
    pub fn build(scene: &SceneSpec, mode: BuildMode) -> Result<Self, BuildError> {
        let p = &scene.preset;
        let rod_params = p.rod.ok_or_else(|| BuildError::Setup("no [rod] table".into()))?;
        let (surround, wall) = surroundings(scene);
        let root = match wall.as_ref().filter(|_| scene.has(Effect::Walls)) {
            Some(w) => root_fillet(&rod_params, w.as_ref())?,
            None => None,
        };
        let (fx, flow) = effects(scene, &rod_params, wall.as_ref(), root, mode)?;
        let growth = scene.has(Effect::Growth).then(|| p.growth.clone().unwrap_or_default());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(p.seed);
        // The initial frames and twist depend only on the preset's rod values:
        // a failure here is bad input (exit code 2) and names what to change.
        let mut pipe = RodPipeline::new(rod_params, p.dt, fx, &mut rng).map_err(|e| {
            BuildError::Input(format!(
                "the initial rod cannot be set up ({e}); check rod.length, rod.n, rod.beta, rod.initial \
                 and the clamp angles rod.start.twist_angle / rod.end.twist_angle"
            ))
        })?;
        if let Some(g) = &growth {
            pipe.world.reserve(g.max_nodes);
        }
        if let Some(w) = wall.as_ref().filter(|_| scene.has(Effect::Walls)) {
            place_against_walls(&mut pipe, w.as_ref(), p.walls.unwrap_or_default().treatment)?;
        }
        let self_contact = scene.has(Effect::SelfContact).then(|| {
            let sc = p.self_contact.unwrap_or_default();
            (rod_params.radius, sc.skip_arc_for(rod_params.radius))
        });
        if let Some((radius, skip)) = self_contact
            && let Some(pair) = closest_pair(&pipe.world.rod, radius, skip, 0.0)
        {
            return Err(BuildError::Input(format!(
                "rod.initial: edges {} and {} of the initial rod overlap (their distance {:.4e} is below 2 rod.radius = {:.4e}); \
                 change rod.initial or reduce rod.radius",
                pair.i,
                pair.j,
                pair.distance,
                2.0 * radius
            )));
        }
        if let Some((f, _)) = &flow
            && p.flow.as_ref().is_some_and(|fp| fp.initial_velocity == crate::preset::InitialVelocity::Fluid)
        {
            let r = &mut pipe.world.rod;
            for ((v, x), d) in r.v.iter_mut().zip(&r.x).zip(&r.dof) {
                if !d.is_fixed() {
                    *v = f.velocity(*x);
                }
            }
        }
        let color_scale = match surround {
            Surround::Tube { radius, .. } => 1.0 / radius,
            Surround::Channel(c) => 2.0 / c.width,
            Surround::Free => std::f64::consts::TAU / rod_params.length,
        };
        let tip0 = pipe.world.rod.x.last().copied().unwrap_or_default();
        let target_corner = match (surround, pipe.world.rod.x.first()) {
            (Surround::Channel(c), Some(&a)) => Some(c.opposite_corner(a)),
            _ => None,
        };
        let corner_reach = match (surround, target_corner) {
            (Surround::Channel(c), Some(oc)) => {
                c.corner_contact_distance(oc, rod_params.radius) + p.corner.unwrap_or_default().reach_tolerance
            }
            _ => 0.0,
        };
        let (flow, flow_note) = flow.map_or((None, None), |(f, n)| (Some(f), Some(n)));
        Ok(Self {
            pipe,
            view: p.view.unwrap_or_default(),
            surround,
            wall,
            flow,
            flow_note,
            color_scale,
            tip0,
            target_corner,
            corner_reach,
            max_residual: 0.0,
            corner: None,
            min_corner_distance: f64::INFINITY,
            eta: scene
                .has(Effect::FluidDrag)
                .then(|| p.flow.as_ref().map_or((0.0, 0.0), |f| (f.eta, f.eta_effective()))),
            walls_on: scene.has(Effect::Walls),
            stable: stable_step(scene),
            max_penetration: 0.0,
            root,
            self_contact,
            max_self_overlap: 0.0,
        })
    }

    fn drawn_radius(&self) -> f32 {
        (self.pipe.world.params.radius * self.view.radius_scale) as f32
    }

    /// Helix metrics when the rod is in a tube: the section three tube
    /// radii away from each end ([`HELIX_MARGIN_RADII`]), nodes farther than
    /// a tenth of the effective radius from the axis counting for the winding.
    pub fn helix(&self) -> Option<helix::HelixMetrics> {
        let Surround::Tube { radius, length } = self.surround else { return None };
        let r_eff = radius - self.pipe.world.params.radius;
        Some(helix::measure(&self.pipe.world.rod.x, length, HELIX_MARGIN_RADII * radius, 0.1 * r_eff, r_eff))
    }

    /// Corner-flow metrics when the rod is in a corner channel.
    pub fn corner(&self) -> Option<CornerMetrics> {
        let Surround::Channel(c) = self.surround else { return None };
        let x = &self.pipe.world.rod.x;
        let (a, tip) = (*x.first()?, *x.last()?);
        let d = tip - a;
        // Angle from +y, counted towards +x (the outer wall).
        let angle_deg = d.x.atan2(d.y).to_degrees();
        let distance_to_corner = self.tip_to_corner(&c, tip);
        let mut angle_to_flow_deg = 0.0;
        if let Some(f) = &self.flow {
            let (mut sum, mut count) = (0.0, 0usize);
            for w in x.windows(2) {
                let u = f.velocity(0.5 * (w[0] + w[1]));
                let t = w[1] - w[0];
                let (nu, nt) = (u.length(), t.length());
                if nu > 1e-6 && nt > 0.0 {
                    let cos = (u.dot(t) / (nu * nt)).abs().min(1.0);
                    sum += cos.acos().to_degrees();
                    count += 1;
                }
            }
            if count > 0 {
                angle_to_flow_deg = sum / count as f64;
            }
        }
        Some(CornerMetrics { end_to_end: d.length(), angle_deg, distance_to_corner, angle_to_flow_deg })
    }

    /// Mid-plane distance from `tip` to the corner opposite the attachment.
    fn tip_to_corner(&self, c: &CornerChannel, tip: DVec3) -> f64 {
        let oc = self.target_corner.unwrap_or_else(|| c.outer_corner());
        DVec3::new(tip.x - oc.x, tip.y - oc.y, 0.0).length()
    }

    /// Time at which a free node first touched the opposite corner edge:
    /// came within [`Self::corner_reach`] of it.
    pub fn time_to_corner(&self) -> Option<f64> {
        self.corner
    }

    /// Closest approach of any free node's centreline to the opposite
    /// corner edge (planar distance to the vertical edge) over the steps so
    /// far (infinite before the first step).
    pub fn min_corner_distance(&self) -> f64 {
        self.min_corner_distance
    }

    /// Planar distance from the opposite corner edge within which a node
    /// touches it: [`CornerChannel::corner_contact_distance`] plus
    /// `corner.reach_tolerance` (0 outside corner channels).
    pub fn corner_reach(&self) -> f64 {
        self.corner_reach
    }

    /// Planar distance from the opposite corner edge of the free node
    /// closest to it.
    fn closest_to_corner(&self) -> f64 {
        let Some(oc) = self.target_corner else { return f64::INFINITY };
        let r = &self.pipe.world.rod;
        r.x.iter()
            .zip(&r.dof)
            .filter(|(_, d)| !d.is_fixed())
            .map(|(p, _)| (p.x - oc.x).hypot(p.y - oc.y))
            .fold(f64::INFINITY, f64::min)
    }

    /// Largest overlap of the filament with the wall over the free nodes,
    /// `c − d` (d the node's distance to the wall, positive inside; c its
    /// clearance, `r_f` or less next to a clamp attached on the wall, see
    /// [`RootFillet`]), or 0 when no node is closer than its clearance; 0
    /// without the `walls` effect. Held (clamped) nodes are skipped: a clamp
    /// may anchor behind a wall.
    pub fn wall_penetration(&self) -> f64 {
        let Some(wall) = self.wall.as_ref().filter(|_| self.walls_on) else { return 0.0 };
        let w = &self.pipe.world;
        let r = w.params.radius;
        let mut worst = 0.0_f64;
        // Arc of node i past the clamp point (node 0 half an edge behind it).
        let mut s = -0.5 * w.rod.rest.first().copied().unwrap_or(0.0);
        for (i, (p, d)) in w.rod.x.iter().zip(&w.rod.dof).enumerate() {
            let c = self.root.map_or(r, |f| f.clearance(r, s));
            s += w.rod.rest.get(i).copied().unwrap_or(0.0);
            if d.is_fixed() || wall.surely_clear(*p, c) {
                continue;
            }
            worst = worst.max(c - wall.query(*p).distance);
        }
        worst
    }

    /// The smallest distance between two edges that may touch, minus `2r`
    /// (negative: they overlap), reported exactly up to the longest edge's
    /// length and capped there; +∞ without the `self_contact` effect.
    pub fn min_self_distance(&self) -> f64 {
        let Some((radius, skip)) = self.self_contact else { return f64::INFINITY };
        let x = &self.pipe.world.rod.x;
        let cap = x.windows(2).map(|w| (w[1] - w[0]).length()).fold(0.0, f64::max);
        closest_pair(&self.pipe.world.rod, radius, skip, cap).map_or(cap, |p| p.distance - 2.0 * radius)
    }

    /// The largest overlap `2r − d` of two edges after any step so far (0
    /// when they never overlapped).
    pub fn max_self_overlap(&self) -> f64 {
        self.max_self_overlap
    }

    /// The largest [`Self::wall_penetration`] after any step so far.
    pub fn max_wall_penetration(&self) -> f64 {
        self.max_penetration
    }

    /// Nodes touching a wall: those the wall stages acted on this step, plus
    /// those resting on the effective wall (within [`CONTACT_TOLERANCE`] of
    /// the filament radius) that needed no correction this step.
    pub fn wall_contacts(&self) -> Vec<Contact> {
        let w = &self.pipe.world;
        let Some(wall) = &self.wall else { return Vec::new() };
        let reach = w.params.radius * (1.0 + CONTACT_TOLERANCE);
        let mut out = w.contacts.clone();
        let mut acted = vec![false; w.rod.nodes()];
        for c in &out {
            acted[c.node] = true;
        }
        for (i, p) in w.rod.x.iter().enumerate() {
            if acted[i] || wall.surely_clear(*p, reach) {
                continue;
            }
            let q = wall.query(*p);
            if q.distance <= reach {
                let depth = (w.params.radius - q.distance).max(0.0);
                out.push(Contact { node: i, point: q.point, normal: q.normal, depth, force: DVec3::ZERO });
            }
        }
        out
    }

    /// Generic rod metrics, `(name, value)`.
    pub fn metrics(&self) -> Vec<(&'static str, f64)> {
        let w = &self.pipe.world;
        let e = self.pipe.energies();
        let x = &w.rod.x;
        let tip = x.last().copied().unwrap_or_default();
        let mut m = vec![
            ("energy_bend", e.bend),
            ("energy_twist", e.twist),
            ("energy_kinetic", e.kinetic),
            ("energy_total", e.total()),
            ("constraint_residual", w.projection.residual),
            ("projection_iterations", f64::from(w.projection.iterations)),
            ("twist_iterations", f64::from(w.twist.iterations)),
            ("arc_length", w.rod.arc_length()),
            ("end_to_end", (tip - x[0]).length()),
            ("tip_displacement", (tip - self.tip0).length()),
            ("nodes", x.len() as f64),
        ];
        for (names, start) in [(START_REACTION, true), (END_REACTION, false)] {
            if let Some(r) = reaction::end_reaction(w, start) {
                m.extend(names.into_iter().zip([
                    r.force.length(),
                    r.axial_force(),
                    r.moment.length(),
                    r.axial_moment(),
                ]));
            }
        }
        if self.wall.is_some() {
            m.push(("wall_contact_fraction", self.wall_contacts().len() as f64 / x.len() as f64));
            m.push(("wall_penetration", self.wall_penetration()));
        }
        if self.self_contact.is_some() {
            m.push(("self_contacts", w.self_contacts.len() as f64));
            m.push(("min_self_distance", self.min_self_distance()));
        }
        if let Some(c) = self.corner() {
            m.extend([
                ("thread_angle_deg", c.angle_deg),
                ("distance_to_corner", c.distance_to_corner),
                ("mean_angle_to_flow_deg", c.angle_to_flow_deg),
                ("reached_opposite_corner", f64::from(u8::from(self.corner.is_some()))),
            ]);
        }
        if let Some(h) = self.helix() {
            m.extend([
                ("helix_radius", h.radius),
                ("turns", h.turns),
                ("pitch", h.pitch),
                ("helix_relation_residual", h.relation_residual),
                ("at_wall_fraction", h.at_wall_fraction),
            ]);
        }
        m
    }
}

/// Maps a rod failure to the divergence report, with a hint.
fn sim_error(e: StageError, scene: &RodModel) -> SimError {
    let w = &scene.pipe.world;
    let step_hint = match scene.stable {
        Some((h, what)) => {
            format!("try a smaller time step: dt = {:.3e} now, the estimated stable step is {h:.3e} ({what})", w.dt)
        }
        None => format!("try a smaller time step: dt = {:.3e} now", w.dt),
    };
    let dt_hint = Some(step_hint.clone());
    let (place, hint) = match &e.error {
        RodError::NonFinite { node, .. } => (format!("node {node}, stage `{}`", e.stage), dt_hint),
        RodError::Projection(crate::rod::projection::ProjectionError::NotConverged { edge, .. }) => {
            (format!("edge {edge}"), dt_hint)
        }
        RodError::Projection(crate::rod::projection::ProjectionError::Singular { edge }) => {
            (format!("edge {edge}"), dt_hint)
        }
        RodError::Projection(crate::rod::projection::ProjectionError::ContactUnresolved { edges, .. }) => (
            format!("stage `{}`, edges {} and {}", e.stage, edges.0, edges.1),
            Some(format!("{step_hint}; or raise rod.projection_max_iter")),
        ),
        RodError::Geometry(crate::rod::geometry::GeometryError::Folded { vertex }) => {
            (format!("vertex {vertex}"), dt_hint)
        }
        RodError::Geometry(crate::rod::geometry::GeometryError::CollapsedEdge { edge, .. }) => {
            (format!("edge {edge}"), dt_hint)
        }
        RodError::Twist(_) => ("twist solve".into(), Some("raise rod.twist_max_iter or loosen rod.twist_tol".into())),
        RodError::TooManyNodes { .. } => ("growth".into(), Some("raise growth.max_nodes or lower growth.speed".into())),
        RodError::Overdamped(p) => (
            format!("unknown {} (node {})", p.row, p.row / 3),
            Some("give every free node a drag: fluid_drag with flow.eta > 0, or damping".into()),
        ),
    };
    SimError { message: e.error.to_string(), place, hint }
}

impl Model for RodModel {
    fn step(&mut self) -> Result<(), SimError> {
        self.pipe.step().map_err(|e| sim_error(e, self))?;
        self.max_residual = self.max_residual.max(self.pipe.world.projection.residual);
        if self.walls_on {
            self.max_penetration = self.max_penetration.max(self.wall_penetration());
        }
        if self.self_contact.is_some() {
            let gap = self.pipe.world.self_gap;
            self.max_self_overlap = self.max_self_overlap.max(-gap);
        }
        // Only the nodes' distances, every step: the full corner metrics
        // sample the flow along the whole thread and are computed per frame.
        if let Surround::Channel(_) = self.surround {
            let d = self.closest_to_corner();
            self.min_corner_distance = self.min_corner_distance.min(d);
            if self.corner.is_none() && d <= self.corner_reach {
                self.corner = Some(self.pipe.world.rod.time);
            }
        }
        Ok(())
    }

    fn time(&self) -> f64 {
        self.pipe.world.rod.time
    }

    fn stages(&self) -> Vec<String> {
        self.pipe.stage_names().into_iter().map(String::from).collect()
    }

    fn frame(&mut self) -> Vec<Item> {
        let w = &self.pipe.world;
        let r = self.drawn_radius();
        let mut items = vec![draw::centerline(w, self.view.color_by, self.color_scale, r)];
        items.extend(draw::material_frames(w, self.view.frames_every, self.view.frame_scale * f64::from(r)));
        if self.wall.is_some() {
            items.push(draw::contacts(&self.wall_contacts(), 1.1 * r));
        }
        if self.self_contact.is_some() {
            items.push(draw::self_contacts(w, 1.15 * r));
        }
        items
    }

    fn metrics(&mut self) -> Vec<(&'static str, f64)> {
        RodModel::metrics(self)
    }

    fn static_items(&self) -> Vec<Item> {
        let mut items = Vec::new();
        if let Some(w) = &self.wall {
            items.extend(draw::walls(&w.outline()));
        }
        if let Surround::Tube { length, radius } = self.surround {
            let axis = [DVec3::ZERO, DVec3::new(0.0, 0.0, length)];
            items.push(draw::polyline("walls/axis", &axis, (0.01 * radius) as f32, [120, 120, 120, 255]));
        }
        if let (Surround::Channel(c), Some(f)) = (self.surround, &self.flow) {
            // Fig. 6a: |U| on the mid-plane, and streamlines from the inlet.
            let dx = c.width / 40.0;
            let speed = f.speed_on_z_plane(c.mid_plane_z(), dx);
            items.push(Item::Image {
                path: "flow/speed".into(),
                field: speed,
                range: [0.0, 1.0],
                colormap: crate::viz::Colormap::Viridis,
            });
            for k in 1..8 {
                let seed = DVec3::new(0.5 * dx, c.width * k as f64 / 8.0, c.mid_plane_z());
                let line = f.streamline(seed, 0.5 * dx, 4000);
                items.push(draw::polyline(
                    &format!("flow/streamlines/{k}"),
                    &line,
                    (0.05 * dx) as f32,
                    [90, 160, 255, 160],
                ));
            }
            let oc = self.target_corner.unwrap_or_else(|| c.outer_corner());
            items.push(Item::Points {
                path: "walls/opposite_corner".into(),
                points: vec![[oc.x as f32, oc.y as f32, oc.z as f32]],
                radius: self.corner_reach.max(0.02 * c.width) as f32,
                colors: vec![[255, 80, 80, 120]],
            });
        }
        items
    }

    fn layout(&self) -> Layout {
        let mut plots = vec![
            Layout::plot("energy", &["energy_bend", "energy_twist", "energy_kinetic"]),
            Layout::plot("constraint residual", &["constraint_residual"]),
        ];
        if self.helix().is_some() {
            plots.insert(0, Layout::plot("helix radius", &["helix_radius"]));
            plots.insert(1, Layout::plot("turns", &["turns"]));
            plots.push(Layout::plot("wall contacts", &["wall_contact_fraction"]));
        } else if self.corner().is_some() {
            plots = vec![
                Layout::plot("thread length L", &["end_to_end", "arc_length"]),
                Layout::plot("angle θ [deg]", &["thread_angle_deg"]),
                Layout::plot("distance to the opposite corner", &["distance_to_corner"]),
                Layout::plot("angle to the flow [deg]", &["mean_angle_to_flow_deg"]),
                Layout::plot("energy", &["energy_bend", "energy_twist", "energy_kinetic"]),
            ];
        } else if self.wall.is_some() {
            plots.push(Layout::plot("wall contacts", &["wall_contact_fraction"]));
        } else {
            plots.push(Layout::plot("tip", &["tip_displacement", "end_to_end"]));
        }
        Layout {
            views3d: vec![Panel3D {
                name: "rod".into(),
                contents: vec!["rod/**".into(), "walls/**".into(), "flow/streamlines/**".into()],
            }],
            plots,
            images: if self.corner().is_some() {
                vec![crate::viz::ImagePanel { name: "|U| on the mid-plane".into(), path: "flow/speed".into() }]
            } else {
                vec![]
            },
        }
    }

    fn summary(&mut self) -> Map<String, Value> {
        let mut m = Map::new();
        for (k, v) in RodModel::metrics(self) {
            m.insert(k.into(), json!(v));
        }
        let c = self.pipe.world.counters;
        m.insert("max_constraint_residual".into(), json!(self.max_residual));
        if self.walls_on {
            m.insert("max_wall_penetration".into(), json!(self.max_penetration));
        }
        if self.self_contact.is_some() {
            m.insert("max_self_overlap".into(), json!(self.max_self_overlap));
            m.insert("self_contact_queries".into(), json!(c.self_contact_queries));
        }
        for (key, start) in [("start", true), ("end", false)] {
            if let Some(r) = reaction::end_reaction(&self.pipe.world, start) {
                m.insert(format!("{key}_force_vector"), json!(r.force.to_array()));
                m.insert(format!("{key}_moment_vector"), json!(r.moment.to_array()));
            }
        }
        m.insert("velocity_evals".into(), json!(c.velocity_evals));
        m.insert("wall_queries".into(), json!(c.wall_queries));
        m.insert("projection_fallbacks".into(), json!(c.projection_fallbacks));
        m.insert("nodes_inserted".into(), json!(c.nodes_inserted));
        if let Some(f) = &self.flow {
            m.insert("flow".into(), json!(f.name()));
        }
        if let Some(c) = self.corner() {
            m.insert("reached_opposite_corner".into(), json!(self.corner.is_some()));
            m.insert("time_to_corner".into(), self.corner.map_or(Value::Null, |t| json!(t)));
            m.insert("final_length".into(), json!(c.end_to_end));
            m.insert("final_angle_deg".into(), json!(c.angle_deg));
            m.insert("mean_angle_to_flow_deg".into(), json!(c.angle_to_flow_deg));
            m.insert("min_distance_to_corner".into(), json!(self.min_corner_distance));
            if let Some((eta, eff)) = self.eta {
                m.insert("eta".into(), json!(eta));
                m.insert("eta_effective".into(), json!(eff));
            }
        }
        if let (Some(h), Surround::Tube { radius, length }) = (self.helix(), &self.surround) {
            m.insert("filament_length".into(), json!(self.pipe.world.rod.arc_length()));
            m.insert("tube_length".into(), json!(length));
            m.insert("tube_radius".into(), json!(radius));
            m.insert("helix_section_length".into(), json!(h.section_length));
        }
        m
    }

    fn status(&self) -> Vec<(&'static str, f64)> {
        let e = self.pipe.energies();
        vec![("E", e.total()), ("residual", self.pipe.world.projection.residual)]
    }
}
