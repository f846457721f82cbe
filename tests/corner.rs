//! The corner-flow scene (paper §2.3, Figs. 6–7): a thread attached just
//! past the outer corner, moved by Cox's drag in the embedded Stokes flow,
//! and the regimes the paper reports in η. Uses the bundled `corner_flow`
//! preset (Fig. 7 parameters with the calibration eta_scale = 1/2000;
//! channel width 10, thread 15 long at −70° from the outlet axis; the
//! opposite corner, the inner one, is 13.79 away at −46.5°, so a straight
//! thread touches it from 13.64 on).
//!
//! "Reached" means touched: a free node within rod.radius + 0.05 of the
//! corner edge. Every regime is checked on both sides of its threshold and
//! at two resolutions, with thresholds no straight thread settles by
//! geometry alone.

use biofilm::models::{BuildMode, rod::RodModel};
use biofilm::preset;
use biofilm::sim::Model;

fn run(sets: &[&str], steps: usize) -> RodModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = preset::load("corner_flow", &sets).expect("corner_flow preset");
    let mut m = RodModel::build(&s, BuildMode::Run).expect("building the scene");
    let c = s.preset.channel.expect("a channel");
    let l0 = m.pipe.world.rod.arc_length();
    for k in 0..steps {
        m.step().unwrap_or_else(|e| panic!("step {k}: {e}"));
        let w = &m.pipe.world;
        assert!(w.projection.residual <= 1e-9, "step {k}: constraint residual {}", w.projection.residual);
        if k % 500 == 0 {
            // Node 0 is the clamp's anchor, behind the wall (the clamp point is
            // the midpoint of edge 0, on the wall).
            for (i, p) in w.rod.x.iter().enumerate().skip(1) {
                assert!(c.inside(*p), "step {k}: node {i} left the channel at {p:?}");
            }
        }
    }
    // Inextensible: the arc length is kept.
    let l = m.pipe.world.rod.arc_length();
    assert!((l - l0).abs() < 1e-6 * l0, "arc length {l} against {l0} at the start");
    assert!(m.max_wall_penetration() < 1e-9, "wall penetration {}", m.max_wall_penetration());
    m
}

fn reaches(m: &RodModel) -> bool {
    m.time_to_corner().is_some()
}

/// θ = −30° from the outlet axis: shallower than the line from the
/// attachment to the inner corner (−46.5°).
const SHALLOW: &str = "rod.initial.direction=[-0.5,0.866025,0.0]";

#[test]
fn the_reach_radius_is_the_contact_distance_plus_the_tolerance() {
    let s = preset::load("corner_flow", &[]).unwrap();
    let m = RodModel::build(&s, BuildMode::Run).unwrap();
    // The inner corner is re-entrant: a thread wrapping it touches at r_f.
    assert!((m.corner_reach() - (0.1 + 0.05)).abs() < 1e-15, "{}", m.corner_reach());
    let r = biofilm::models::rod::corner_reach(&s).unwrap();
    let d = (40.0_f64 - 30.0).hypot(0.5 - 10.0);
    assert!(r.inner && (r.distance - d).abs() < 1e-12 && r.possible(), "{r:?}");
    let short = preset::load("corner_flow", &["rod.length=13.5".to_string()]).unwrap();
    let r = biofilm::models::rod::corner_reach(&short).unwrap();
    assert!(!r.possible() && (r.needed() - (d - 0.15)).abs() < 1e-12, "{r:?}");
}

#[test]
fn at_eta_3000_the_thread_touches_the_opposite_corner_at_two_resolutions() {
    for n in ["rod.n=100", "rod.n=50"] {
        let m = run(&[n], 15_000);
        let t = m.time_to_corner().unwrap_or_else(|| panic!("{n}: closest approach {}", m.min_corner_distance()));
        // The free end starts 6.4 from the corner and gets there in about
        // thirteen time units, before the stream turns the thread.
        assert!(t > 10.0 && t < 15.0, "{n}: time to corner {t}");
    }
}

#[test]
fn at_eta_4000_the_same_thread_misses_the_corner_at_two_resolutions() {
    // The threshold in η lies between 3000 and 4000 (measured closest
    // approaches at 4000: 0.201, 0.199, 0.198 for n = 50, 100, 200).
    for n in ["rod.n=100", "rod.n=200"] {
        let m = run(&[n, "flow.eta=4000"], 15_000);
        assert!(!reaches(&m), "{n}: reached at {:?}", m.time_to_corner());
        let d = m.min_corner_distance();
        assert!(d > m.corner_reach() + 0.02 && d < 0.3, "{n}: closest approach {d}");
    }
}

#[test]
fn a_thread_a_little_shorter_or_shallower_misses_it() {
    // 14 is long enough to touch the corner straight (13.64), and misses it
    // by the stream's turning; 15 (the preset) touches it.
    let m = run(&["rod.length=14.0"], 15_000);
    assert!(!reaches(&m), "L = 14: reached at {:?}", m.time_to_corner());
    assert!(m.min_corner_distance() > 0.3, "L = 14: closest approach {}", m.min_corner_distance());
    let m = run(&[SHALLOW], 15_000);
    assert!(!reaches(&m), "θ = −30°: reached at {:?}", m.time_to_corner());
    assert!(m.min_corner_distance() > 3.0, "θ = −30°: closest approach {}", m.min_corner_distance());
    // Steeper than the preset's −70°... and at −60° it still touches.
    let m = run(&["rod.initial.direction=[-0.866025,0.5,0.0]"], 15_000);
    assert!(reaches(&m), "θ = −60°: closest approach {}", m.min_corner_distance());
}

#[test]
fn at_eta_10000_and_30000_the_stream_drags_the_same_thread_past_the_corner() {
    let m = run(&["flow.eta=10000"], 15_000);
    assert!(!reaches(&m), "η = 10000: reached at {:?}", m.time_to_corner());
    assert!(m.min_corner_distance() > 0.9, "η = 10000: closest approach {}", m.min_corner_distance());
    let m = run(&["flow.eta=30000"], 40_000);
    assert!(!reaches(&m), "η = 30000: reached at {:?}", m.time_to_corner());
    assert!(m.min_corner_distance() > 1.5, "η = 30000: closest approach {}", m.min_corner_distance());
    let c = m.corner().unwrap();
    assert!(c.angle_to_flow_deg < 10.0, "mean angle to the local flow {} deg", c.angle_to_flow_deg);
    assert!(c.angle_deg.abs() < 15.0, "end-to-end vector {} deg from the outlet axis", c.angle_deg);
}

#[test]
fn started_at_rest_the_thread_needs_a_much_lower_eta_to_cross() {
    // Seed §2.3: with zero initial velocity "very low values of η would be
    // required to cross the streamlines".
    let rest = "flow.initial_velocity=\"zero\"";
    let m = run(&[rest], 40_000);
    assert!(!reaches(&m), "η = 3000 from rest: reached at {:?}", m.time_to_corner());
    assert!(m.min_corner_distance() > 1.0, "η = 3000 from rest: closest approach {}", m.min_corner_distance());
    let m = run(&[rest, "flow.eta=1000"], 60_000);
    assert!(reaches(&m), "η = 1000 from rest: closest approach {}", m.min_corner_distance());
}

#[test]
fn the_regimes_hold_on_a_finer_flow_grid() {
    // 30 cells across the width instead of 20 (a 44 s solve, cached).
    // Measured closest approaches at η = 3000 / 4000: 0.100 / 0.199 (20
    // cells), 0.102 / 0.241 (30), 0.111 / 0.262 (40).
    let grid = "flow.solver.cells_across_width=30";
    let m = run(&[grid], 15_000);
    assert!(reaches(&m), "η = 3000: closest approach {}", m.min_corner_distance());
    let m = run(&[grid, "flow.eta=4000"], 15_000);
    assert!(!reaches(&m), "η = 4000: reached at {:?}", m.time_to_corner());
}

#[test]
fn any_n_the_geometry_allows_starts_and_a_finer_thread_keeps_the_regime() {
    // n = 200 puts the first free node 0.47 Δ + Δ sin 70° = 0.096 < r_f from
    // the wall: the clearance next to the attachment is filleted.
    let s = preset::load("corner_flow", &["rod.n=200".to_string()]).unwrap();
    let m = RodModel::build(&s, BuildMode::Run).expect("n = 200 must start");
    // The mass per unit length is the preset's: the thread past the clamp
    // point weighs ρ L at any n (the Voronoi masses also count the half
    // edge ρΔ/2 behind the clamp point, where node 0 anchors the clamp).
    for m in [&m, &RodModel::build(&preset::load("corner_flow", &[]).unwrap(), BuildMode::Run).unwrap()] {
        let rod = &m.pipe.world.rod;
        let (rho, delta) = (7.4444, rod.rest[0]);
        let past_clamp = rod.mass.iter().sum::<f64>() - 0.5 * rho * delta;
        assert!((past_clamp / (rho * 15.0) - 1.0).abs() < 1e-12, "n = {}: {past_clamp}", rod.x.len() - 2);
    }
    let m = run(&["rod.n=200"], 15_000);
    assert!(reaches(&m), "n = 200: closest approach {}", m.min_corner_distance());
}

#[test]
fn bad_attachments_are_input_errors_naming_the_key() {
    let err = |set: &str| {
        let s = preset::load("corner_flow", &[set.to_string()]).unwrap();
        RodModel::build(&s, BuildMode::Run).err().expect("must be refused").to_string()
    };
    let e = err("rod.initial.origin=[41.0,0.5,2.5]");
    assert!(e.contains("rod.initial.origin") && e.contains("inside the wall"), "{e}");
    let e = err("rod.initial.direction=[1.0,0.0,0.0]");
    assert!(e.contains("rod.initial.direction") && e.contains("into"), "{e}");
}

#[test]
fn eta_scale_multiplies_eta_in_the_drag() {
    let scene = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        preset::load("corner_flow", &sets).expect("corner_flow preset")
    };
    let g = |sets: &[&str]| biofilm::models::rod::drag_groups(&scene(sets)).expect("drag groups").gamma_perp;
    let (base, doubled, unscaled) = (g(&[]), g(&["flow.eta_scale=1e-3"]), g(&["flow.eta_scale=1.0"]));
    assert!(
        (doubled / base - 2.0).abs() < 1e-12 && (unscaled / base - 2000.0).abs() < 1e-9,
        "{base} {doubled} {unscaled}"
    );
    let e = preset::load("corner_flow", &["flow.eta_scale=0.0".to_string()]).expect_err("eta_scale = 0 is refused");
    assert!(e.to_string().contains("eta_scale"), "{e}");
}

#[test]
fn the_thread_starts_with_the_fluid_velocity_or_at_rest() {
    let s = preset::load("corner_flow", &[]).unwrap();
    let m = RodModel::build(&s, BuildMode::Run).unwrap();
    let v: f64 = m.pipe.world.rod.v.iter().map(|v| v.length()).fold(0.0, f64::max);
    // The flow is normalised to speed 1 at the centre of the developed inlet
    // arm; the thread spans the corner square, where it is of that order.
    assert!(v > 0.5 && v < 1.5, "fluid velocity at the nodes: {v}");
    let s = preset::load("corner_flow", &["flow.initial_velocity=\"zero\"".to_string()]).unwrap();
    let m = RodModel::build(&s, BuildMode::Run).unwrap();
    assert!(m.pipe.world.rod.v.iter().all(|v| v.length() == 0.0));
}

#[test]
fn an_initial_thread_outside_the_channel_is_a_clear_input_error() {
    let s = preset::load("corner_flow", &["rod.length=45.0".to_string()]).unwrap();
    let e = RodModel::build(&s, BuildMode::Run).err().expect("a thread through the inlet must be refused");
    assert!(e.to_string().contains("rod.initial") && e.to_string().contains("outside"), "{e}");
}

#[test]
fn max_speed_scales_the_corner_flow() {
    use biofilm::models::flow_field;
    let field = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let s = preset::load("corner_flow", &sets).expect("corner_flow preset");
        flow_field::build(&s.preset, BuildMode::Run).expect("the corner flow").0
    };
    let (unit, slow) = (field(&[]), field(&["flow.max_speed=0.01"]));
    for p in [glam::DVec3::new(10.0, 5.0, 2.5), glam::DVec3::new(35.0, 5.0, 2.0), glam::DVec3::new(35.0, 20.0, 1.0)] {
        let (a, b) = (unit.velocity(p), slow.velocity(p));
        assert!(a.length() > 0.05, "{p:?}: the fluid moves here");
        assert!((b - 0.01 * a).length() <= 1e-15 * a.length(), "{p:?}: {b:?} against 0.01 × {a:?}");
    }
}

#[test]
fn a_growing_thread_feels_the_same_drag_per_unit_length() {
    // `corner_flow_growing`: L from 4 at dL/dt = 1. With the current length
    // as the unit of the drag weights, the total drag stayed constant and
    // the drag per unit length fell as 1/L.
    let s = preset::load("corner_flow_growing", &[]).expect("corner_flow_growing preset");
    let mut m = RodModel::build(&s, BuildMode::Run).expect("building the scene");
    let per_length = |m: &RodModel| {
        let w = &m.pipe.world;
        let c: f64 = w.drag.as_ref().expect("drag coefficients").c_perp.iter().sum();
        c / w.rod.arc_length()
    };
    m.step().unwrap();
    let (l0, g0) = (m.pipe.world.rod.arc_length(), per_length(&m));
    for _ in 0..5000 {
        m.step().unwrap();
    }
    let (l1, g1) = (m.pipe.world.rod.arc_length(), per_length(&m));
    assert!(l1 > 2.0 * l0, "the thread grew from {l0} to {l1}");
    // One step's growth (1e-3 of ~4–9) separates the drag's lengths from
    // the arc length measured after the step.
    assert!((g1 / g0 - 1.0).abs() < 1e-3, "drag per unit length {g0} at L = {l0}, {g1} at L = {l1}");
}

/// The overdamped scene (`corner_flow_overdamped`: no inertia, η as printed).
fn run_overdamped(sets: &[&str], steps: usize) -> RodModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = preset::load("corner_flow_overdamped", &sets).expect("corner_flow_overdamped preset");
    let mut m = RodModel::build(&s, BuildMode::Run).expect("building the scene");
    for k in 0..steps {
        m.step().unwrap_or_else(|e| panic!("{sets:?}, step {k}: {e}"));
        assert!(m.pipe.world.projection.residual <= 1e-9, "step {k}: residual {}", m.pipe.world.projection.residual);
    }
    assert!(m.max_wall_penetration() < 1e-9, "wall penetration {}", m.max_wall_penetration());
    m
}

#[test]
fn without_inertia_a_window_of_sp_touches_the_corner_at_two_resolutions() {
    // Sp = Γ⊥UL²/(8α) = 71 η. η = 0.1 (Sp = 7) touches at t ≈ 11.8; η = 1
    // (Sp = 71) is carried past by 0.41–0.48; η = 0.03 (Sp = 2) is too
    // stiff to bend round (0.86).
    for n in ["rod.n=100", "rod.n=200"] {
        let m = run_overdamped(&[n], 13_000);
        let t = m.time_to_corner().unwrap_or_else(|| panic!("{n}: closest approach {}", m.min_corner_distance()));
        assert!(t > 10.0 && t < 13.0, "{n}: time to corner {t}");
    }
    for n in ["rod.n=50", "rod.n=100"] {
        for (eta, at_least) in [("flow.eta=1.0", 0.3), ("flow.eta=0.03", 0.6)] {
            let m = run_overdamped(&[n, eta], 20_000);
            assert!(!reaches(&m), "{n} {eta}: reached at {:?}", m.time_to_corner());
            assert!(m.min_corner_distance() > at_least, "{n} {eta}: closest approach {}", m.min_corner_distance());
        }
    }
}

#[test]
fn the_overdamped_trajectory_converges_in_the_time_step() {
    // The free end's distance to the corner at t = 10 (measured 0.9592,
    // 0.9642, 0.9781 at Δt = 1e-3, 5e-4, 2.5e-4; first order).
    let tip = |dt: f64| {
        let m = run_overdamped(&[&format!("dt={dt:e}")], (10.0 / dt).round() as usize);
        m.corner().expect("corner metrics").distance_to_corner
    };
    let (coarse, fine) = (tip(1e-3), tip(5e-4));
    assert!((coarse - fine).abs() < 0.02 && coarse > 0.5 && coarse < 1.5, "tip distances {coarse} and {fine}");
}
