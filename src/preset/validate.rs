//! Range checks of every table and the consistency of effects and tables,
//! one function per model. The first problem found is returned with its
//! key; warnings (tables given but unused) go into the spec.

use super::SceneSpec;
use super::effects::{Effect, ModelKind};
use super::tables::{FlowKind, Preset};
use crate::check::{self, Invalid};

/// Validates the top-level keys, the effects list, then the model's tables.
pub(super) fn validate(spec: &mut SceneSpec) -> Result<(), Invalid> {
    let mut warnings = Vec::new();
    let p = &mut spec.preset;
    common(p)?;
    effects(p, &mut warnings)?;
    if let Some(d) = &p.denoise {
        d.validate().map_err(|e| e.within("denoise"))?;
        if !p.effects.contains(&Effect::Denoise) {
            warnings.push("[denoise] is given but `denoise` is not in `effects`: it is ignored".into());
        }
    }
    match p.model {
        ModelKind::Plate => plate(p, &mut warnings)?,
        ModelKind::Cells => cells(p, &mut warnings)?,
        ModelKind::Rod => rod(p, &mut warnings)?,
    }
    spec.warnings.extend(warnings);
    Ok(())
}

/// `dt`, `steps`, `log_every`, `items_every`, `log_interval`.
fn common(p: &Preset) -> Result<(), Invalid> {
    check::positive("dt", p.dt)?;
    if p.steps == 0 {
        return Err(Invalid::new("steps", 0, "an integer >= 1"));
    }
    if p.log_every == 0 {
        return Err(Invalid::new("log_every", 0, "an integer >= 1"));
    }
    if p.items_every == 0 {
        return Err(Invalid::new("items_every", 0, "an integer >= 1"));
    }
    check::non_negative("log_interval", p.log_interval)
}

/// Every effect applies to the model; duplicates are dropped with a
/// warning; the list is sorted (the order stages are built in does not
/// depend on it).
fn effects(p: &mut Preset, warnings: &mut Vec<String>) -> Result<(), Invalid> {
    let mut seen = Vec::new();
    for e in &p.effects {
        if seen.contains(e) {
            warnings.push(format!("effect `{e}` is listed twice"));
        } else {
            seen.push(*e);
        }
        if !e.applies_to(p.model) {
            return Err(Invalid::new("effects", e, format!("effects of the {} model", p.model)));
        }
    }
    seen.sort();
    p.effects = seen;
    Ok(())
}

/// The film: `[plate]`, its residual strain or the automaton driving it.
fn plate(p: &Preset, warnings: &mut Vec<String>) -> Result<(), Invalid> {
    let Some(pl) = &p.plate else {
        return Err(Invalid::new("plate", "no [plate] table", "a [plate] table (model = \"plate\")"));
    };
    pl.validate().map_err(|e| e.within("plate"))?;
    if let Some(r) = &p.residual {
        r.validate().map_err(|e| e.within("residual"))?;
    }
    if let Some(c) = &p.coupling {
        c.validate().map_err(|e| e.within("coupling"))?;
    }
    crate::plate::poro::validate_scene(p, warnings)?;
    if !p.effects.contains(&Effect::Cells) {
        if p.residual.is_none() && !p.effects.contains(&Effect::Poroelastic) {
            warnings.push("no [residual] and no `cells` effect: the film has no residual strain".into());
        }
        return Ok(());
    }
    let Some(c) = &p.cells else {
        return Err(Invalid::new("effects", "\"cells\"", "a [cells] table for the `cells` effect"));
    };
    c.validate().map_err(|e| e.within("cells"))?;
    if c.nx != pl.n || c.ny != pl.n || (c.a - pl.dx).abs() > 1e-12 * pl.dx {
        return Err(Invalid::new(
            "cells.nx",
            format!("{}×{} tiles of {}", c.nx, c.ny, c.a),
            format!("the plate grid: {n}×{n} points of dx = {}", pl.dx, n = pl.n),
        ));
    }
    Ok(())
}

/// The automaton alone.
fn cells(p: &Preset, warnings: &mut Vec<String>) -> Result<(), Invalid> {
    let Some(c) = &p.cells else {
        return Err(Invalid::new("cells", "no [cells] table", "a [cells] table (model = \"cells\")"));
    };
    c.validate().map_err(|e| e.within("cells"))?;
    if p.rod.is_some() {
        warnings.push("[rod] is ignored by the cells model".into());
    }
    Ok(())
}

/// The rod, its surroundings, its forces, and which tables its effects need.
fn rod(p: &Preset, warnings: &mut Vec<String>) -> Result<(), Invalid> {
    let Some(rod) = &p.rod else {
        return Err(Invalid::new("rod", "no [rod] table", format!("a [rod] table (model = \"{}\")", p.model)));
    };
    rod.validate().map_err(|e| e.within("rod"))?;
    if p.effects.contains(&Effect::Twist) && !(rod.beta > 0.0) {
        return Err(Invalid::new("rod.beta", rod.beta, "a twisting stiffness > 0 with the `twist` effect"));
    }
    rod_surroundings(p)?;
    rod_forces(p, rod.n)?;
    if let Some(v) = &p.view {
        v.validate().map_err(|e| e.within("view"))?;
    }
    if let Some(ph) = &p.physical {
        ph.validate().map_err(|e| e.within("physical"))?;
    }
    rod_effect_tables(p, warnings)
}

/// `[tube]` or `[channel]` (not both), and a `[flow]` that fits the geometry.
fn rod_surroundings(p: &Preset) -> Result<(), Invalid> {
    if let Some(t) = &p.tube {
        t.validate().map_err(|e| e.within("tube"))?;
    }
    if let Some(c) = &p.channel {
        c.validate().map_err(|e| e.within("channel"))?;
    }
    if p.tube.is_some() && p.channel.is_some() {
        return Err(Invalid::new("channel", "both [tube] and [channel]", "one geometry: a [tube] or a [channel]"));
    }
    if let Some(f) = &p.flow {
        f.validate().map_err(|e| e.within("flow"))?;
        match f.kind {
            FlowKind::Poiseuille if p.tube.is_none() => {
                return Err(Invalid::new("flow.kind", "\"poiseuille\"", "a [tube] for Poiseuille flow"));
            }
            FlowKind::Corner => match &p.channel {
                None => return Err(Invalid::new("flow.kind", "\"corner\"", "a [channel] for the corner flow")),
                Some(c) if p.effects.contains(&Effect::FluidDrag) => f.solver.check_grid(c)?,
                Some(_) => {}
            },
            _ => {}
        }
    }
    if let Some(w) = &p.walls {
        w.validate().map_err(|e| e.within("walls"))?;
    }
    if let Some(c) = &p.corner {
        check::non_negative("corner.reach_tolerance", c.reach_tolerance)?;
    }
    if let Some(c) = &p.self_contact {
        c.validate().map_err(|e| e.within("self_contact"))?;
    }
    Ok(())
}

/// Growth, damping, gravity and the point load of a rod of `n` interior nodes.
fn rod_forces(p: &Preset, n: usize) -> Result<(), Invalid> {
    if let Some(g) = &p.growth {
        g.validate().map_err(|e| e.within("growth"))?;
    }
    if let Some(d) = &p.damping {
        check::non_negative("damping.rate", d.rate)?;
    }
    if let Some(g) = &p.gravity {
        for (k, c) in g.g.iter().enumerate() {
            check::finite(&format!("gravity.g[{k}]"), *c)?;
        }
    }
    if let Some(l) = &p.load {
        for (k, c) in l.force.iter().enumerate() {
            check::finite(&format!("load.force[{k}]"), *c)?;
        }
        let nodes = n as i64 + 2;
        if l.node >= nodes || l.node < -nodes {
            return Err(Invalid::new("load.node", l.node, format!("a node index in [{}, {}]", -nodes, nodes - 1)));
        }
    }
    Ok(())
}

/// An effect that needs a table must have it; a table whose effect is not
/// listed is ignored with a warning.
fn rod_effect_tables(p: &Preset, warnings: &mut Vec<String>) -> Result<(), Invalid> {
    let has = |e: Effect| p.effects.contains(&e);
    let overdamped = p.rod.as_ref().is_some_and(|r| r.inertia == crate::rod::Inertia::Overdamped);
    if overdamped && !has(Effect::FluidDrag) && !has(Effect::Damping) {
        return Err(Invalid::new(
            "rod.inertia",
            "\"overdamped\"",
            "the `fluid_drag` or `damping` effect: without inertia the drag is what moves the rod",
        ));
    }
    if has(Effect::Walls) && p.tube.is_none() && p.channel.is_none() {
        return Err(Invalid::new("effects", "\"walls\"", "a [tube] or [channel] table for the `walls` effect"));
    }
    if p.corner.is_some() && p.channel.is_none() {
        warnings.push("[corner] is given but there is no [channel]: it is ignored".into());
    }
    if has(Effect::FluidDrag) && p.flow.is_none() {
        return Err(Invalid::new("effects", "\"fluid_drag\"", "a [flow] table for the `fluid_drag` effect"));
    }
    for (present, effect, table) in [
        (p.flow.is_some(), Effect::FluidDrag, "flow"),
        (p.growth.is_some(), Effect::Growth, "growth"),
        (p.damping.is_some(), Effect::Damping, "damping"),
        (p.gravity.is_some(), Effect::Gravity, "gravity"),
        (p.load.is_some(), Effect::EndLoad, "load"),
        (p.walls.is_some(), Effect::Walls, "walls"),
        (p.self_contact.is_some(), Effect::SelfContact, "self_contact"),
    ] {
        if present && !has(effect) {
            warnings.push(format!("[{table}] is given but `{effect}` is not in `effects`: it is ignored"));
        }
    }
    Ok(())
}
