use super::broad_phase::SpatialHash;
use super::*;

/// A helix of `turns` turns of radius `r` and pitch `pitch`, `n` edges.
fn helix(n: usize, turns: f64, radius: f64, pitch: f64) -> Vec<DVec3> {
    (0..=n)
        .map(|k| {
            let a = std::f64::consts::TAU * turns * k as f64 / n as f64;
            DVec3::new(radius * a.cos(), radius * a.sin(), pitch * turns * k as f64 / n as f64)
        })
        .collect()
}

fn brute_pairs(x: &[DVec3], prefix: &[f64], skip: f64, reach: f64) -> Vec<(usize, usize, f64)> {
    let mut out = Vec::new();
    for i in 0..x.len() - 1 {
        for j in i + 1..x.len() - 1 {
            if skipped(prefix, i, j, skip) {
                continue;
            }
            let d = segment::closest_points(x[i], x[i + 1], x[j], x[j + 1]).distance();
            if d < reach {
                out.push((i, j, d));
            }
        }
    }
    out
}

#[test]
fn the_pair_rule_skips_neighbours_closer_than_the_arc_along_the_rod() {
    let rest = vec![0.1; 20];
    let mut prefix = Vec::new();
    rest_prefix(&rest, &mut prefix);
    let skip = std::f64::consts::PI * 0.05; // 0.157: one edge between is not enough, two are
    assert!(skipped(&prefix, 3, 4, skip), "adjacent edges share a node");
    assert!(skipped(&prefix, 3, 5, skip), "one edge (0.1) between");
    assert!(!skipped(&prefix, 3, 6, skip), "two edges (0.2) between");
    assert!(!skipped(&prefix, 0, 19, skip));
}

#[test]
fn the_broad_and_narrow_phase_find_exactly_the_pairs_within_reach() {
    // A helix whose turns are 0.09 apart: every edge is within 0.1 of the
    // turn above and below, and of nothing else.
    let x = helix(400, 5.0, 1.0, 0.09);
    let rest: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    let mut prefix = Vec::new();
    rest_prefix(&rest, &mut prefix);
    let (skip, reach) = (std::f64::consts::PI * 0.05, 0.1);
    let mut got = Vec::new();
    pairs_within(&x, &prefix, skip, reach, &mut SpatialHash::default(), &mut Scratch::default(), &mut got);
    let want = brute_pairs(&x, &prefix, skip, reach);
    assert!(want.len() > 300, "the turns touch: {} pairs", want.len());
    let mut g: Vec<(usize, usize)> = got.iter().map(|p| (p.i, p.j)).collect();
    g.sort_unstable();
    let w: Vec<(usize, usize)> = want.iter().map(|p| (p.0, p.1)).collect();
    assert_eq!(g, w, "the grid must find exactly the pairs the O(n²) loop finds");
    for p in &got {
        // The normal points from edge j to edge i, and the distance is exact.
        let c = segment::closest_points(x[p.i], x[p.i + 1], x[p.j], x[p.j + 1]);
        assert!((p.distance - c.distance()).abs() < 1e-15 && (p.normal - c.delta / c.distance()).length() < 1e-12);
    }
}

#[test]
fn the_contact_normal_of_touching_segments_is_their_common_perpendicular() {
    let n = contact_normal(DVec3::ZERO, DVec3::X, DVec3::Y);
    assert!((n.abs() - DVec3::Z).length() < 1e-15, "{n:?}");
    let n = contact_normal(DVec3::ZERO, DVec3::X, DVec3::X);
    assert!(n.dot(DVec3::X).abs() < 1e-15 && (n.length() - 1.0).abs() < 1e-15, "{n:?}");
}

// ---- The contact constraint inside the rod step ----------------------------

use crate::math::any_perpendicular;
use crate::rod::dof::Dof;
use crate::rod::forces::Gravity;
use crate::rod::params::{EndKind, EndParams, RodParams};
use crate::rod::pipeline::{RodEffects, RodPipeline};
use crate::rod::state::Rod;
use rand::SeedableRng;

/// A free rod through the points `path` (polyline), sampled at spacing
/// about `dx`, with unit mass per length and filament radius `r`.
fn rod_along(path: &[DVec3], dx: f64, r: f64) -> (Rod, RodParams) {
    let mut x = vec![path[0]];
    for w in path.windows(2) {
        let k = ((w[1] - w[0]).length() / dx).ceil().max(1.0) as usize;
        x.extend((1..=k).map(|q| w[0] + (w[1] - w[0]) * (q as f64 / k as f64)));
    }
    let n = x.len() - 2;
    let p = RodParams {
        n,
        length: 1.0,
        mass: dx,
        mass_per_length: 1.0,
        radius: r,
        start: EndParams { kind: EndKind::Free, ..Default::default() },
        end: EndParams { kind: EndKind::Free, ..Default::default() },
        ..Default::default()
    };
    let mut rod = crate::rod::build::build_rod(&p, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0));
    rod.rest = x.windows(2).map(|w| (w[1] - w[0]).length()).collect();
    rod.x = x;
    rod.v = vec![DVec3::ZERO; rod.x.len()];
    rod.dof = vec![Dof::Free; rod.x.len()];
    rod.t0 = (rod.x[1] - rod.x[0]).normalize();
    rod.u0 = any_perpendicular(rod.t0);
    rod.update_masses();
    (rod, p)
}

fn with_contact(params: &SelfContactParams, r: f64, gravity: Option<DVec3>) -> RodEffects {
    let mut fx = RodEffects::default();
    if let Some(g) = gravity {
        fx.forces.push(Box::new(Gravity { g }));
    }
    match params.treatment {
        ContactTreatment::Projection => {
            fx.self_contact = Some(Box::new(projection::SelfContactProjector::new(params, r)))
        }
        ContactTreatment::Penalty => fx.forces.push(Box::new(penalty::SelfContactPenalty::new(params, r))),
    }
    fx
}

/// The smallest `d − 2r` over every pair the rule allows, by the O(n²) loop.
fn min_gap(x: &[DVec3], rest: &[f64], r: f64) -> f64 {
    let mut prefix = Vec::new();
    rest_prefix(rest, &mut prefix);
    brute_pairs(x, &prefix, std::f64::consts::PI * r, f64::INFINITY)
        .iter()
        .map(|p| p.2 - 2.0 * r)
        .fold(f64::INFINITY, f64::min)
}

/// A helix of `turns` turns (radius `radius`, pitch `pitch`, axis +z) as a
/// free rod with edges of about `dx`.
fn coil(turns: f64, radius: f64, pitch: f64, dx: f64, r: f64) -> (Rod, RodParams) {
    let arc = turns * (std::f64::consts::TAU * radius).hypot(pitch);
    let n = (arc / dx).ceil() as usize;
    rod_along(&helix(n, turns, radius, pitch), 10.0 * arc, r)
}

/// The upper turn of a coil falls under gravity onto its lower turn, which
/// is held: with projection contacts the turns never interpenetrate, at any
/// step; without, the upper turn falls through. With no damping the total
/// energy never rises above its start (the contact is inelastic and does
/// no work).
#[test]
fn a_rod_falling_onto_itself_never_interpenetrates_and_gains_no_energy() {
    let r = 0.02;
    let g = DVec3::new(0.0, 0.0, -10.0);
    let run = |contact: bool| {
        let (mut rod, mut p) = coil(2.0, 0.3, 0.12, 0.04, r);
        // A soft filament: the coil's stored bending energy stays small
        // against the fall, and so do the integrator's O(h²) oscillations.
        p.alpha = 1e-3;
        let held = rod.nodes() / 2;
        rod.dof[..held].iter_mut().for_each(|d| *d = Dof::Fixed);
        let fx = if contact {
            with_contact(&SelfContactParams::default(), r, Some(g))
        } else {
            let mut fx = RodEffects::default();
            fx.forces.push(Box::new(Gravity { g }));
            fx
        };
        let mut pipe = RodPipeline::from_rod(rod, p, 2e-4, fx).unwrap();
        let e0 = pipe.energies().total();
        let (mut worst_gap, mut rise, mut seen) = (f64::INFINITY, f64::NEG_INFINITY, 0usize);
        for _ in 0..2500 {
            pipe.step().unwrap();
            let w = &pipe.world;
            worst_gap = worst_gap.min(min_gap(&w.rod.x, &w.rod.rest, r));
            rise = rise.max(pipe.energies().total() - e0);
            seen = seen.max(w.self_contacts.len());
        }
        (worst_gap, rise, e0, seen, pipe.energies().total())
    };
    let (gap, rise, e0, seen, e_end) = run(true);
    assert!(seen > 0, "the turns never touched");
    assert!(gap >= -1e-6 * r, "the turns interpenetrated: min d − 2r = {gap:e}");
    assert!(rise <= 1e-6 * e0.abs().max(1.0), "the energy rose by {rise:e} (start {e0:e})");
    assert!(e_end < e0, "an inelastic impact dissipates: {e_end} vs {e0}");
    let (gap_free, ..) = run(false);
    // Passing through, the turns come within a quarter radius of each other.
    assert!(gap_free < -1.75 * r, "without contact the upper turn should fall through: {gap_free:e}");
}

/// A coil whose turns start overlapping by a hundredth of r: the
/// projection pushes the middle turn out of the turns above and below it
/// (two contacts per node, several corrections each), and no push is kept
/// as velocity: the velocities after the step differ from those of the
/// same step without contact (the coil's own elastic forces) by far less
/// than the pushes over the step, δ/h. What is left is the
/// inextensibility's response to the pushes, second order in δ.
#[test]
fn pushes_out_of_a_starting_overlap_leave_no_velocity() {
    let (r, h) = (0.05, 1e-3);
    let overlap = 0.01 * r;
    let step = |fx: RodEffects| {
        let (rod, p) = coil(3.0, 0.5, 2.0 * r - overlap, 0.1, r);
        let mut pipe = RodPipeline::from_rod(rod, p, h, fx).unwrap();
        pipe.step().unwrap();
        pipe
    };
    let free = step(RodEffects::default());
    let pipe = step(with_contact(&SelfContactParams::default(), r, None));
    let w = &pipe.world;
    assert!(w.self_contacts.len() > 20, "the turns touch along their length: {}", w.self_contacts.len());
    assert!(min_gap(&w.rod.x, &w.rod.rest, r) >= -1e-6 * r, "the overlap is resolved");
    let twice = (0..w.rod.nodes())
        .filter(|&k| w.self_contacts.iter().filter(|c| [c.i, c.i + 1, c.j, c.j + 1].contains(&k)).count() >= 2)
        .count();
    assert!(twice > 10, "middle-turn nodes are pushed by two contacts: {twice}");
    let pushed = w.push.iter().map(|p| p.length()).fold(0.0, f64::max);
    assert!(pushed > 0.2 * overlap, "nodes were pushed by {pushed:e}");
    let dv = w.rod.v.iter().zip(&free.world.rod.v).map(|(a, b)| (*a - *b).length()).fold(0.0, f64::max);
    assert!(dv < 0.01 * pushed / h, "the push was kept as velocity: |Δv|max = {dv:e}, push/h = {:e}", pushed / h);
}

/// The penalty treatment is the gradient of its potential ½ k (2r − d)².
#[test]
fn the_penalty_force_is_minus_the_gradient_of_its_potential() {
    let r = 0.05;
    let path = [
        DVec3::new(-0.5, 0.0, 0.0),
        DVec3::new(0.5, 0.0, 0.0),
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::new(0.03, 0.5, 0.0),
        DVec3::new(0.03, -0.5, 0.07),
    ];
    let (rod, p) = rod_along(&path, 0.1, r);
    let params = SelfContactParams { treatment: ContactTreatment::Penalty, stiffness: 100.0, ..Default::default() };
    let mut stage = penalty::SelfContactPenalty::new(&params, r);
    let mut pipe = RodPipeline::from_rod(rod, p, 1e-4, RodEffects::default()).unwrap();
    let w = &mut pipe.world;
    w.force.iter_mut().for_each(|f| *f = DVec3::ZERO);
    crate::rod::stages::Stage::run(&mut stage, w).unwrap();
    assert!(!stage.pairs.is_empty(), "the crossing arms overlap");
    let f = w.force.clone();
    let u = |w: &crate::rod::world::RodWorld| crate::rod::stages::Stage::potential(&stage, w);
    let eps = 1e-7;
    let mut checked = 0;
    for (k, fk) in f.iter().enumerate() {
        for c in 0..3 {
            let mut plus = w.clone();
            plus.rod.x[k][c] += eps;
            let mut minus = w.clone();
            minus.rod.x[k][c] -= eps;
            let g = (u(&plus) - u(&minus)) / (2.0 * eps);
            assert!((fk[c] + g).abs() < 1e-5 * (1.0 + g.abs()), "node {k} axis {c}: force {} vs −∂U {}", fk[c], -g);
            checked += usize::from(g.abs() > 1e-3);
        }
    }
    assert!(checked >= 6, "the contact moved only {checked} coordinates");
}

/// Off means free: without the effect no contact query runs.
#[test]
fn without_the_effect_no_contact_query_runs() {
    let (rod, p) =
        rod_along(&[DVec3::ZERO, DVec3::X, DVec3::new(1.0, 0.01, 0.0), DVec3::new(0.0, 0.01, 0.0)], 0.05, 0.05);
    let mut pipe = RodPipeline::from_rod(rod, p, 1e-4, RodEffects::default()).unwrap();
    for _ in 0..10 {
        pipe.step().unwrap();
    }
    assert_eq!(pipe.world.counters.self_contact_queries, 0);
    assert!(!pipe.stage_names().iter().any(|s| s.contains("contact")), "{:?}", pipe.stage_names());
    let (rod, p) =
        rod_along(&[DVec3::ZERO, DVec3::X, DVec3::new(1.0, 0.2, 0.0), DVec3::new(0.0, 0.2, 0.0)], 0.05, 0.05);
    let mut pipe =
        RodPipeline::from_rod(rod, p, 1e-4, with_contact(&SelfContactParams::default(), 0.05, None)).unwrap();
    pipe.step().unwrap();
    assert!(pipe.world.counters.self_contact_queries > 0);
}
