//! The overdamped (Stokes-regime) mode, `rod.inertia = "overdamped"`,
//! against slender-body closed forms: a rigid thread's velocity under a
//! force is F/Γ⊥ across and F/Γ∥ along itself, and a clamped thread in a
//! uniform cross-flow bends to the cantilever's qL⁴/(8α) under q = Γ⊥U/L.
//! Uses the bundled `streamer_overdamped` preset (L = 1, α = 1, κ = 0.01,
//! η = 0.04, U = 1 along x, thread along z, n = 50).

use biofilm::models::{BuildMode, rod::RodModel};
use biofilm::preset;
use biofilm::rod::forces::CoxCoefficients;
use biofilm::sim::Model;
use glam::DVec3;
use std::f64::consts::TAU;

fn build(sets: &[&str]) -> RodModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = preset::load("streamer_overdamped", &sets).expect("streamer_overdamped preset");
    RodModel::build(&s, BuildMode::Run).expect("building the scene")
}

fn steps(m: &mut RodModel, k: usize) {
    for i in 0..k {
        m.step().unwrap_or_else(|e| panic!("step {i}: {e}"));
    }
}

/// Mean velocity of the free nodes over the last step.
fn mean_velocity(m: &RodModel) -> DVec3 {
    let r = &m.pipe.world.rod;
    r.v.iter().sum::<DVec3>() / r.v.len() as f64
}

#[test]
fn a_free_rigid_thread_moves_at_f_over_gamma_across_and_along_itself() {
    // Gravity g on ρ = 1 per unit length, the flow along x: v − U = ρ g L/Γ
    // with Γ = η 2π f per thread length (drag weights in units of L).
    let coef = CoxCoefficients::new(0.01);
    let (eta, g) = (0.04, 0.5);
    for (gvec, f, name) in [("[0.0,0.5,0.0]", coef.perp, "across"), ("[0.0,0.0,0.5]", coef.par, "along")] {
        let mut m =
            build(&["rod.start.kind=\"free\"", "effects=[\"fluid_drag\",\"gravity\"]", &format!("gravity.g={gvec}")]);
        steps(&mut m, 3);
        let v = mean_velocity(&m) - DVec3::X;
        let expected = g / (eta * TAU * f);
        let along = if name == "across" { v.y } else { v.z };
        assert!((along / expected - 1.0).abs() < 1e-9, "{name}: {along} against {expected}");
        // A rigid translation: every node at the same velocity.
        let spread = m.pipe.world.rod.v.iter().map(|w| (*w - DVec3::X - v).length()).fold(0.0, f64::max);
        assert!(spread < 1e-9 * expected, "{name}: nodes differ by {spread:e}");
    }
    // With the leading-order coefficients the two speeds differ by exactly 2.
    let speed = |gvec: &str| {
        let mut m = build(&[
            "rod.start.kind=\"free\"",
            "effects=[\"fluid_drag\",\"gravity\"]",
            &format!("gravity.g={gvec}"),
            "flow.cox=\"leading\"",
        ]);
        steps(&mut m, 3);
        (mean_velocity(&m) - DVec3::X).length()
    };
    let ratio = speed("[0.0,0.0,0.5]") / speed("[0.0,0.5,0.0]");
    assert!((ratio - 2.0).abs() < 1e-9, "v∥/v⊥ = {ratio}");
}

/// Tip deflection along the flow, from the clamp point's line.
fn tip_deflection(m: &RodModel) -> f64 {
    m.pipe.world.rod.x.last().unwrap().x
}

#[test]
fn a_clamped_thread_in_a_cross_flow_bends_to_q_l4_over_8_alpha() {
    let q = 0.04 * TAU * CoxCoefficients::new(0.01).perp;
    let expected = q / 8.0;
    for dt in ["dt=1e-3", "dt=1e-2"] {
        let mut m = build(&[dt]);
        // 30 and 300 relaxation times of the first mode (0.0066).
        steps(&mut m, if dt == "dt=1e-3" { 200 } else { 2000 });
        let d = tip_deflection(&m);
        assert!((d / expected - 1.0).abs() < 0.01, "{dt}: tip deflection {d} against q L⁴/(8α) = {expected}");
        // At rest the clamp takes the whole drag: q L on the thread past the
        // clamp point and q Δ/2 on the anchor node's half edge behind it.
        let r = biofilm::rod::reaction::end_reaction(&m.pipe.world, true).expect("a reaction at the clamp");
        let total = q * (1.0 + 0.5 * m.pipe.world.rod.rest[0]);
        assert!((-r.force.x / total - 1.0).abs() < 1e-3, "{dt}: clamp force {:?} against {total}", r.force);
        // The root moment is the load's, q L²/2, about y.
        assert!((r.moment.y.abs() / (0.5 * q) - 1.0).abs() < 0.02, "{dt}: clamp moment {:?}", r.moment);
    }
}

#[test]
fn relaxation_follows_the_first_bending_mode() {
    // Early on the deflection approaches its rest value as 1 − e^{−t/τ₁}
    // dominated by the first mode, τ₁ = ζ L⁴ / (λ₁⁴ α), ζ = q/U.
    let q = 0.04 * TAU * CoxCoefficients::new(0.01).perp;
    let tau = q / 1.875_104_068_711_961_f64.powi(4);
    let mut m = build(&["dt=1e-4"]);
    let rest = q / 8.0;
    // After 3τ₁ and 4τ₁ the remaining gap shrinks by e^{−1} per τ₁ (higher
    // modes have died by 3τ₁: the second relaxes 39× faster).
    let gap = |m: &mut RodModel, t: f64| {
        let k = ((t - m.time()) / 1e-4).round() as usize;
        steps(m, k);
        rest - tip_deflection(m)
    };
    let (g3, g4) = (gap(&mut m, 3.0 * tau), gap(&mut m, 4.0 * tau));
    let rate = (g3 / g4).ln();
    assert!((rate - 1.0).abs() < 0.05, "gap ratio over one τ₁: e^{rate} (gaps {g3:e}, {g4:e})");
}

#[test]
fn overdamped_needs_a_drag_and_fixed_or_free_ends() {
    let err = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        preset::load("streamer_overdamped", &sets).expect_err("must be refused").to_string()
    };
    let e = err(&["effects=[\"gravity\"]"]);
    assert!(e.contains("rod.inertia"), "{e}");
    let e = err(&["rod.start.kind=\"sliding_clamp\""]);
    assert!(e.contains("rod.start.kind"), "{e}");
}
