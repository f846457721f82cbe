//! `biofilm check`: parses and validates presets and prints, per scene,
//! the stage list, the time step against its stability limit, the
//! dimensionless groups and the time scales, without running a step.

use super::{build_model, input, load_spec};
use crate::models::{self, BuildMode};
use crate::preset::{Preset, SceneSpec};
use anyhow::Result;

/// Checks every preset; fails (exit 2) if any is invalid, after reporting all.
pub(super) fn check(presets: &[String], sets: &[String]) -> Result<()> {
    let mut failed = Vec::new();
    for spec in presets {
        if let Err(e) = check_one(spec, sets) {
            eprintln!("error: {e:#}\n");
            failed.push(spec.clone());
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(input(format!("{} preset(s) failed: {}", failed.len(), failed.join(", "))))
    }
}

fn check_one(name: &str, sets: &[String]) -> Result<()> {
    let spec = load_spec(name, sets)?;
    let model = build_model(&spec, BuildMode::Plan)?;
    let p = &spec.preset;
    println!("{} ({}): valid", spec.name, spec.source);
    if !p.description.is_empty() {
        println!("  {}", p.description);
    }
    let effects: Vec<String> = p.effects.iter().map(|e| e.to_string()).collect();
    println!("  model: {}   effects: {}", p.model, if effects.is_empty() { "none".into() } else { effects.join(", ") });
    println!("  stages: {}", model.stages().join(" → "));
    println!(
        "  steps: {} × dt {:e} = {:e} time units; a frame every {}",
        p.steps,
        p.dt,
        p.steps as f64 * p.dt,
        cadence(p)
    );
    print_stable_step(&spec);
    print_rod_groups(&spec);
    print_drag_groups(&spec);
    print_corner_reach(&spec);
    print_plate_groups(p);
    for w in &spec.warnings {
        println!("  warning: {w}");
    }
    println!("  --- validated scene ---");
    for line in spec.to_toml().lines() {
        println!("  {line}");
    }
    println!();
    Ok(())
}

fn cadence(p: &Preset) -> String {
    if p.log_interval > 0.0 { format!("{:e} time units", p.log_interval) } else { format!("{} steps", p.log_every) }
}

/// The rod's estimated stable step and what limits it, with a warning
/// when `dt` exceeds it.
fn print_stable_step(spec: &SceneSpec) {
    let Some((h, what)) = models::rod::stable_step(spec) else { return };
    let dt = spec.preset.dt;
    let verdict = if dt > h { "WARNING: dt exceeds it" } else { "ok" };
    println!("  stable step ≈ {h:.3e}, limited by {what}: {verdict} (dt/limit = {:.3})", dt / h);
    if dt > h {
        eprintln!("warning: {}: dt = {dt:e} exceeds the estimated stable step {h:.3e} ({what})", spec.name);
    }
}

/// The rod's physical values and dimensionless groups (paper §2.2.6).
fn print_rod_groups(spec: &SceneSpec) {
    let p = &spec.preset;
    let Some(rod) = &p.rod else { return };
    if let Some(g) = &spec.groups {
        println!(
            "  physical: I = {:.4e} m⁴, α = E_Y I = {:.4e} N m², β = G J = {:.4e} N m², node mass m = {:.4e} kg, T_elast = {:.4e} s",
            g.second_moment, g.alpha, g.beta, g.node_mass, g.t_elast
        );
        println!(
            "  dimensionless (λ = {:e} m, T = T_elast): α' = {:.4}, β' = {:.4}, δ' = {:.4e}, η = {:.4e}, κ = {:.4e}, L/λ = {:.4}",
            p.physical.map_or(0.0, |x| x.length_scale),
            g.alpha_prime,
            g.beta_prime,
            g.delta_prime,
            g.eta,
            g.kappa,
            g.length
        );
        return;
    }
    // Units as given (λ = 1 length unit): T_elast = √(m λ³/α), and with
    // T = T_elast the paper's groups are α' = 1, β' = β/α.
    let mut line = format!(
        "  groups (λ = 1 length unit, T = T_elast = √(mλ³/α) = {:.4e} time units): α' = 1, β' = β/α = {:.4}",
        (rod.line_density() * rod.edge_length() / rod.alpha).sqrt(),
        rod.beta / rod.alpha,
    );
    if let Some(f) = &p.flow {
        line += &format!(", η = {:e}, κ = {:e}", f.eta, f.kappa);
        if f.eta_scale != 1.0 {
            line += &format!(" (drag uses η · eta_scale = {:e} · {:e} = {:e})", f.eta, f.eta_scale, f.eta_effective());
        }
    }
    println!("{line}");
}

/// Cox drag at the thread's scale: Sp and the relaxation times.
fn print_drag_groups(spec: &SceneSpec) {
    let Some(g) = models::rod::drag_groups(spec) else { return };
    let overdamped = spec.preset.rod.as_ref().is_some_and(|r| r.inertia == crate::rod::Inertia::Overdamped);
    let regime = if overdamped {
        match g.elastoviscous {
            sp if sp > 10.0 => "≫ 1, overdamped: the flow carries the thread like a string",
            sp if sp < 0.1 => "≪ 1, overdamped: the thread keeps its shape, deflection ≈ Sp L",
            _ => "≈ 1, overdamped: flow and elasticity both shape the thread",
        }
    } else if g.node_relaxation > g.advection {
        "but the node velocities relax more slowly than the flow passes the thread (L/U): \
         inertia and the initial velocity set the early motion"
    } else if g.elastoviscous > 10.0 {
        "≫ 1: the flow carries the thread like a string and η only rescales its response time"
    } else if g.elastoviscous < 0.1 {
        "≪ 1: the thread keeps its shape"
    } else {
        "≈ 1: flow and elasticity both shape the thread"
    };
    println!(
        "  drag at the thread's scale: Γ⊥ = η 2π f⊥ Σw = {:.4e}; Sp = Γ⊥ U L²/(8α) = {:.3e} ({regime}); \
         node velocities relax to the flow in {:.3e}, the first bending mode in {:.3e}; L/U = {:.3e} (time units)",
        g.gamma_perp, g.elastoviscous, g.node_relaxation, g.bending_relaxation, g.advection
    );
}

/// Whether a corner-flow thread is long enough to touch the opposite corner.
fn print_corner_reach(spec: &SceneSpec) {
    let Some(r) = models::rod::corner_reach(spec) else { return };
    let which = if r.inner { "inner" } else { "outer" };
    let verdict = if r.possible() {
        format!("it can touch it (a straight thread needs {:.4})", r.needed())
    } else {
        format!(
            "it is geometrically unable to reach it: touching needs {:.4} (the reach radius is {:.4})",
            r.needed(),
            r.reach
        )
    };
    println!(
        "  opposite corner: the {which} corner is {:.4} from the attachment; the thread is {:.4} long; {verdict}",
        r.distance, r.longest
    );
}

/// The film's groups (onset wavenumber and load) and time scales.
fn print_plate_groups(p: &Preset) {
    let Some(pl) = &p.plate else { return };
    let mut pl = pl.clone();
    pl.dt = p.dt;
    // The load behind the printed growth rates: the prescribed strain's
    // in-plane stress when there is one, else none.
    let g = pl.groups(0.0);
    println!(
        "  plate: C = {:.4}, Ē = {:.4}, D = {:.4e}, K = {:.4e}; k_c = (K/D)^¼ = {:.4} (λ_c = {:.2} dx), \
         N_c = 2√(DK) = {:.4e} (critical strain {:.4} uniaxial, {:.4} equibiaxial)",
        g.c, g.e_bar, g.d, g.k, g.k_c, g.lambda_c_dx, g.n_c, g.strain_c_uniaxial, g.strain_c_equibiaxial
    );
    println!(
        "  plate step: dt = {:e} is {:.0}× the explicit biharmonic limit {:.3e} (semi-implicit: no limit); \
         substrate relaxation time {:.3e}",
        p.dt, g.dt_ratio, g.dt_explicit_biharmonic, g.t_relax
    );
    crate::plate::poro::check_lines(p).iter().for_each(|l| println!("{l}"));
}
