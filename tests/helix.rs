//! The helix-in-a-tube scene (paper §2.1, Fig. 4) against what the paper
//! describes: onset of the helical instability, coarsening up to the wall,
//! then pitch narrowing at constant radius, the ideal-helix relation, and
//! walls that confine without injecting energy.
//!
//! All runs use the bundled `helix_tube` preset (n = 150, L₀ = 20 = L_t,
//! r_t = 1, r_f = 0.05, clamped ends turned by 4π, growth 0.05 per unit
//! time, damping 0.5), with overrides stated per test.

use biofilm::models::helix::HelixMetrics;
use biofilm::models::{BuildMode, rod::RodModel};
use biofilm::preset;
use biofilm::sim::Model;

const R_TUBE: f64 = 1.0;
const R_EFF: f64 = 0.95; // r_t − r_filament
const PERTURBATION: f64 = 0.005;

fn scene(sets: &[&str]) -> RodModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = preset::load("helix_tube", &sets).expect("helix_tube preset");
    RodModel::build(&s, BuildMode::Run).expect("building the scene")
}

/// Runs `steps` steps, calling `sample` every `every` steps (and at 0).
fn run(m: &mut RodModel, steps: usize, every: usize, mut sample: impl FnMut(&RodModel)) {
    for k in 0..=steps {
        if k % every == 0 {
            sample(m);
        }
        if k < steps {
            m.step().unwrap_or_else(|e| panic!("step {k}: {e}"));
        }
    }
}

fn max_radius(m: &RodModel) -> f64 {
    m.pipe.world.rod.x.iter().map(|p| p.x.hypot(p.y)).fold(0.0, f64::max)
}

#[test]
fn the_helix_forms_reaches_the_wall_and_then_narrows_its_pitch() {
    let mut m = scene(&[]);
    let mut samples: Vec<(f64, HelixMetrics)> = Vec::new();
    let mut worst_outside = 0.0_f64;
    // 140 000 steps: L_f grows from 20.15 to 27.15.
    run(&mut m, 140_000, 2_000, |m| {
        samples.push((m.pipe.world.rod.arc_length(), m.helix().unwrap()));
        worst_outside = worst_outside.max(max_radius(m) - R_EFF);
    });
    let first = samples[0].1;
    assert!(first.radius < PERTURBATION, "starts on the axis: {}", first.radius);

    // Onset: the radius grows by two orders of magnitude above the noise.
    let onset = samples.iter().position(|(_, h)| h.radius > 100.0 * PERTURBATION).expect("no helical instability");
    // Reaching the wall: ≥ 80% of the off-axis nodes within 5% of r_eff.
    let wall = samples.iter().position(|(_, h)| h.at_wall_fraction >= 0.8).expect("the helix never reached the wall");
    assert!(onset <= wall, "onset at sample {onset}, wall at {wall}");
    let (l_wall, at_wall) = samples[wall];
    let (l_end, end) = *samples.last().unwrap();
    assert!(l_wall < 22.5, "the helix should reach the wall early in growth: L_f = {l_wall}");

    // After the wall: radius stays at the wall, turns keep increasing, the
    // pitch narrows (here by at least a factor 1.5).
    for (l, h) in &samples[wall..] {
        assert!(h.radius > 0.95 * R_EFF, "radius left the wall at L_f = {l}: {}", h.radius);
        assert!(h.at_wall_fraction >= 0.8, "unwrapped at L_f = {l}: {}", h.at_wall_fraction);
    }
    for w in samples[wall..].windows(5).step_by(5) {
        assert!(w[4].1.turns > w[0].1.turns, "turns did not increase from L_f {} to {}", w[0].0, w[4].0);
    }
    assert!(end.turns > at_wall.turns + 1.0, "turns {} -> {}", at_wall.turns, end.turns);
    assert!(end.pitch < at_wall.pitch / 1.5, "pitch {} -> {}", at_wall.pitch, end.pitch);

    // The ideal-helix relation L_f² = L_t² + 4π²r²k² on the section three
    // tube radii from each clamp (the clamps' transition regions excluded).
    assert!(end.relation_residual < 0.03, "relation residual {} at L_f = {l_end}", end.relation_residual);

    // Projection walls: every node inside r_t − r_f (to round-off).
    assert!(worst_outside < 1e-9, "a node left the effective radius by {worst_outside}");
    println!(
        "onset L_f = {:.2}, wall at L_f = {l_wall:.2} (k = {:.2}, pitch {:.2}), end L_f = {l_end:.2}: k = {:.2}, \
         pitch {:.2}, relation residual {:.4}",
        samples[onset].0, at_wall.turns, at_wall.pitch, end.turns, end.pitch, end.relation_residual
    );
}

#[test]
fn without_walls_the_same_filament_is_not_confined() {
    let mut m = scene(&[r#"effects=["twist","growth","damping"]"#]);
    let mut widest = 0.0_f64;
    run(&mut m, 30_000, 1_000, |m| widest = widest.max(m.helix().unwrap().radius));
    assert!(widest > 1.5 * R_TUBE, "without walls the helix radius should exceed r_t: {widest}");
}

/// Grows to L_f = 22 (wrapped against the wall), then holds the length:
/// with the sources of energy (growth, the imposed twist) switched off, the
/// total energy (elastic + kinetic + wall potential) must not increase.
fn walls_confine_without_injecting_energy(treatment: &str, overlap: f64, wiggle: f64) {
    let mut m = scene(&[&format!("walls.treatment=\"{treatment}\""), "growth.stop_length=22.0"]);
    let (worst, energies) = grow_and_hold(&mut m, 60_000, 1_000);
    assert!(worst < overlap, "{treatment}: a node left r_eff by {worst}");
    let stopped = stop_index(&energies);
    for w in energies[stopped..].windows(2) {
        assert!(
            w[1].1 <= w[0].1 * (1.0 + wiggle),
            "{treatment}: energy rose from {} to {} with no source",
            w[0].1,
            w[1].1
        );
    }
    let (e_stop, e_end) = (energies[stopped].1, energies.last().unwrap().1);
    assert!(e_end <= e_stop, "{treatment}: {e_stop} -> {e_end}");
    assert!(m.helix().unwrap().at_wall_fraction >= 0.8, "{treatment}: not against the wall at the end");
}

/// Runs `steps` steps; returns the largest excursion of a node beyond
/// r_eff and, every `every` steps, (rest length, total energy).
fn grow_and_hold(m: &mut RodModel, steps: usize, every: usize) -> (f64, Vec<(f64, f64)>) {
    let (mut worst, mut energies) = (0.0_f64, Vec::new());
    run(m, steps, every, |m| {
        worst = worst.max(max_radius(m) - R_EFF);
        energies.push((m.pipe.world.rod.rest_length(), m.pipe.energies().total()));
    });
    (worst, energies)
}

fn stop_index(energies: &[(f64, f64)]) -> usize {
    let stopped = energies.iter().position(|(l, _)| *l >= 22.0 - 1e-9).expect("growth never reached stop_length");
    assert!(energies.len() - stopped > 20, "too few samples after growth stopped");
    stopped
}

#[test]
fn projection_walls_confine_without_injecting_energy() {
    // Projection removes the normal velocity: dissipative, so the energy
    // may only fall (to round-off and the O(Δt²) wiggle of Verlet).
    walls_confine_without_injecting_energy("projection", 1e-9, 1e-6);
}

#[test]
fn penalty_walls_confine_within_a_small_overlap_without_injecting_energy() {
    // Stiffness 10⁴ (the default): the overlap is ~ force/k ≈ 10⁻⁴ r_t. The
    // contact spring has ω·Δt = √(k/m)·Δt = 1, where Verlet conserves a
    // shadow energy that differs from E by O((ωΔt)²) of the contact energy:
    // samples may wiggle by 10⁻⁵ relative, the trend must still fall.
    walls_confine_without_injecting_energy("penalty", 1e-3, 1e-5);
}

/// With no damping at all (a loss would hide any injection smaller than
/// it), wall and self-contacts by projection inject no energy: after growth
/// stops the total energy ends below where it started, and its largest
/// rise between samples is the O(Δt²) wiggle of Verlet, not work done by
/// the contacts: halving Δt divides it by more than 2.5 (an injection per
/// contact event would not shrink with Δt).
#[test]
fn contacts_inject_no_energy_without_damping() {
    let rise = |dt: f64| {
        let steps = (60.0 / dt).round() as usize;
        let every = (1.0 / dt).round() as usize;
        let mut m = scene(&[
            "growth.stop_length=22.0",
            r#"effects=["twist","walls","self_contact","growth"]"#,
            &format!("dt={dt}"),
        ]);
        let (worst, energies) = grow_and_hold(&mut m, steps, every);
        assert!(worst < 1e-9, "dt = {dt}: a node left r_eff by {worst}");
        let stopped = stop_index(&energies);
        let (e_stop, e_end) = (energies[stopped].1, energies.last().unwrap().1);
        assert!(e_end <= e_stop, "dt = {dt}: the energy rose from {e_stop} to {e_end} after growth stopped");
        energies[stopped..].windows(2).map(|w| (w[1].1 - w[0].1) / w[0].1).fold(0.0, f64::max)
    };
    let (coarse, fine) = (rise(1e-3), rise(5e-4));
    assert!(coarse < 1e-3, "largest rise {coarse:e} between samples");
    // Both are 0 when the inelastic wall contacts dissipate more than the
    // wiggle: then the energy fell at every sample.
    assert!(fine <= coarse / 2.5, "the largest rise does not shrink with Δt: {coarse:e} → {fine:e}");
}

/// `helix_tube_3x` through the end of the wrapped helix (L_f ≈ 29.6, where
/// it turns into a plectoneme whose strands touch) to L_f = 32: at every
/// frame no two edges overlap by more than 10⁻³ r_f and every node is
/// inside the tube; the run is the same bit for bit when repeated.
#[test]
fn helix_tube_3x_never_overlaps_itself_or_the_wall_and_repeats_exactly() {
    let load = || {
        let s = preset::load("helix_tube_3x", &[]).expect("helix_tube_3x preset");
        RodModel::build(&s, BuildMode::Run).expect("building the scene")
    };
    const R_F: f64 = 0.05;
    let trace = |m: &mut RodModel| {
        let (mut worst_gap, mut worst_wall, mut contacts, mut xs) = (f64::INFINITY, 0.0_f64, 0.0_f64, Vec::new());
        run(m, 120_000, 1_000, |m| {
            let metric = |k: &str| m.metrics().iter().find(|(n, _)| *n == k).map(|(_, v)| *v).expect(k);
            worst_gap = worst_gap.min(metric("min_self_distance"));
            contacts = contacts.max(metric("self_contacts"));
            worst_wall = worst_wall.max(max_radius(m) - R_EFF);
            xs.extend(m.pipe.world.rod.x.iter().map(|p| p.to_array()));
        });
        (worst_gap, worst_wall, contacts, m.pipe.world.rod.rest_length(), xs)
    };
    let mut m = load();
    let start = m.pipe.world.rod.rest_length();
    let (gap, wall, contacts, length, xs) = trace(&mut m);
    assert!((length - start - 12.0).abs() < 1e-9, "grew from {start} to {length}, not by 0.1 × 120");
    assert!(contacts >= 2.0, "the plectoneme's strands should touch: at most {contacts} pairs in contact");
    assert!(gap >= -1e-3 * R_F, "two edges overlapped by {:e} r_f", -gap / R_F);
    assert!(wall <= 1e-9, "a node left the tube by {wall:e}");
    let (.., again) = trace(&mut load());
    assert!(xs == again, "a second run from the same seed differs");
}
