//! Roundness of growing colonies (issue #21): the `colony_anisotropy`
//! metric on known shapes, and disc inocula grown by the push rules alone.

use super::automaton::{Automaton, Rules, StepCounts, TileField, for_neighbours};
use super::colony::{CellState, Colony};
use super::euclid::NONE;
use super::params::{CellsParams, PushPaths};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// A one-layer colony whose footprint is `inside(x, y)` (offsets from the grid centre, tiles).
fn footprint(n: usize, inside: impl Fn(f64, f64) -> bool) -> Colony {
    let mut c = Colony::empty(n, n, 1, 1.0);
    let h = (n as f64 - 1.0) / 2.0;
    for j in 0..n {
        for i in 0..n {
            if inside(i as f64 - h, j as f64 - h) {
                c.place(c.idx(i, j, 0), CellState::Alive);
            }
        }
    }
    c
}

#[test]
fn anisotropy_is_small_for_digital_discs_and_large_for_polygons() {
    // Digital discs of radius 20 and 100: only the pixelisation of the rim.
    for r in [20.0, 100.0] {
        let c = footprint(256, |x, y| x * x + y * y <= r * r);
        let a = c.anisotropy();
        assert!(a < 0.2 / r, "disc of radius {r}: {a}");
        let radii = c.footprint_radii().expect("footprint");
        let mean = radii.iter().sum::<f64>() / radii.len() as f64;
        assert!((mean - r).abs() < 0.5, "disc of radius {r}: mean radius {mean}");
    }
    // A square of half-side 60, and a regular octagon of inradius 80 (its
    // vertices on the axes and diagonals, as chamfer growth makes them).
    let square = footprint(256, |x, y| x.abs() <= 60.0 && y.abs() <= 60.0).anisotropy();
    assert!((square - 0.1).abs() < 0.02, "square: {square}");
    let octagon = footprint(256, |x, y| {
        (0..8).all(|q| {
            let t = std::f64::consts::TAU * (q as f64 + 0.5) / 8.0;
            x * t.cos() + y * t.sin() <= 80.0
        })
    })
    .anisotropy();
    assert!(octagon > 0.015 && octagon < 0.03, "octagon: {octagon}");
}

/// Grows a one-layer disc of radius `r0` on an `n × n` grid by division
/// alone (nutrient everywhere, `P_d = ½`, no death) until its mean radius
/// reaches `r1` tiles; returns the colony's anisotropy and the steps taken.
pub(super) fn grow_flat_disc(n: usize, r0: f64, r1: f64, paths: PushPaths, seed: u64) -> (f64, usize) {
    let mut p = CellsParams { nx: n, ny: n, nz: 1, push_paths: paths, ..CellsParams::default() };
    p.inoculum.radius = r0;
    p.inoculum.thickness = 1.0;
    let mut c = Colony::inoculate(p.nx, p.ny, p.nz, p.a, &p.inoculum);
    let mut aut = Automaton::new(&c, paths);
    let ones = vec![1.0; n * n * 2];
    let c_n = TileField { data: &ones, nz_agar: 1, nz: 1 };
    let rules = Rules { a_n: 1.0, a_w: 1.0, m: 3, max_push: 64, paths };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut steps = 0;
    while (c.pos.len() as f64 / std::f64::consts::PI).sqrt() < r1 {
        let mut counts = StepCounts::default();
        aut.division(&mut c, c_n, &rules, &mut rng, &mut counts);
        steps += 1;
        assert!(counts.divisions > 0, "step {steps}: nothing divided");
    }
    c.check_invariants().expect("colony invariants");
    (c.anisotropy(), steps)
}

#[test]
fn euclidean_pushes_grow_a_round_disc_chamfer_an_octagon_faces_a_diamond() {
    // A one-layer disc of radius 10 grown to radius 100 by pushes alone, on
    // two grids (the centre on a tile corner at 256², on a tile centre at
    // 301²: different digital discs). Measured: Euclidean 0.0040 and
    // 0.0045, chamfer 0.024 (the regular octagon's value: its 5–7 lengths
    // favour the axes and diagonals), faces 0.10 (a diamond, the square's value).
    for n in [256, 301] {
        let (euclid, steps) = grow_flat_disc(n, 10.0, 100.0, PushPaths::Euclidean, 1);
        assert!(euclid < 0.01, "Euclidean on {n}²: anisotropy {euclid} after {steps} steps");
        let (chamfer, _) = grow_flat_disc(n, 10.0, 100.0, PushPaths::Isotropic, 1);
        assert!(chamfer > 0.018 && chamfer > 3.0 * euclid, "chamfer on {n}²: {chamfer} (Euclidean {euclid})");
        let (faces, _) = grow_flat_disc(n, 10.0, 100.0, PushPaths::Faces, 1);
        assert!(faces > 0.07, "faces on {n}²: {faces}");
        eprintln!("anisotropy on {n}²: Euclidean {euclid:.4} ({steps} steps), chamfer {chamfer:.4}, faces {faces:.4}");
    }
}

/// Checks the Euclidean field of `aut` on `c`: every value names a current
/// interface tile at the stored squared distance, within the horizon, and
/// every tile off the interface has a parent (a neighbour with the same
/// interface tile, nearer). Returns the first violation.
fn check_euclid_field(c: &Colony, aut: &Automaton, horizon: usize) -> Result<(), String> {
    let e = aut.euclidean_field().ok_or("no Euclidean field")?;
    let src: Vec<u32> = (0..c.state.len()).map(|b| e.nearest(c, b)).collect();
    let d2: Vec<u32> = (0..c.state.len()).map(|b| e.squared_distance(b)).collect();
    let xyz = |b: usize| {
        let (i, j, k) = c.coords(b);
        (i as i64, j as i64, k as i64)
    };
    let supported = |b: usize| !c.state[b].occupied() && (b.is_multiple_of(c.nz) || c.state[b - 1].occupied());
    for b in 0..c.state.len() {
        if supported(b) {
            if src[b] != b as u32 || d2[b] != 0 {
                return Err(format!("interface tile {b} has ({}, {})", src[b], d2[b]));
            }
            continue;
        }
        if src[b] == NONE {
            continue;
        }
        let s = src[b] as usize;
        if !c.state[b].occupied() || !supported(s) {
            return Err(format!("tile {b} (occupied {}) names {s}, not an interface tile", c.state[b].occupied()));
        }
        let ((bi, bj, bk), (si, sj, sk)) = (xyz(b), xyz(s));
        let e2 = (bi - si).pow(2) + (bj - sj).pow(2) + (bk - sk).pow(2);
        if e2 != i64::from(d2[b]) || e2 > (horizon * horizon) as i64 {
            return Err(format!("tile {b}: stored d² {} against {e2}", d2[b]));
        }
        let mut parent = false;
        for_neighbours(c, b, true, |z, _| parent |= src[z] == src[b] && d2[z] < d2[b]);
        if !parent {
            return Err(format!("tile {b} has no parent"));
        }
    }
    Ok(())
}

/// Squared distance from tile `b` to the nearest interface tile, by brute force.
fn nearest_interface_d2(c: &Colony, b: usize) -> i64 {
    let (bi, bj, bk) = c.coords(b);
    let mut best = i64::MAX;
    for z in 0..c.state.len() {
        if !c.state[z].occupied() && (z.is_multiple_of(c.nz) || c.state[z - 1].occupied()) {
            let (i, j, k) = c.coords(z);
            let d = (i as i64 - bi as i64).pow(2) + (j as i64 - bj as i64).pow(2) + (k as i64 - bk as i64).pow(2);
            best = best.min(d);
        }
    }
    best
}

#[test]
fn euclidean_pushes_follow_a_consistent_field_to_the_nearest_interface() {
    use rand::Rng;
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let (mut pushes, mut exact, mut worst) = (0usize, 0usize, 0.0f64);
    let (mut tiles, mut off_repaired, mut off_rebuilt) = (0usize, 0usize, 0usize);
    let mut orphan_rounds = 0;
    for trial in 0..6 {
        let (nx, ny, nz) = [(12, 10, 4), (16, 16, 6), (9, 14, 3), (20, 8, 5), (14, 14, 8), (10, 10, 1)][trial];
        let mut c = super::tests::random_colony(nx, ny, nz, &mut rng);
        let mut aut = Automaton::new(&c, PushPaths::Euclidean);
        let mut fresh = Automaton::new(&c, PushPaths::Euclidean);
        let mut counts = StepCounts::default();
        aut.rebuild_field(&c, 1000);
        for t in 0..300 {
            let b0 = c.pos[rng.random_range(0..c.pos.len())] as usize;
            let max_push = if t % 5 == 0 { 3 } else { 1000 };
            let (d2, cells) = (aut.euclidean_field().unwrap().squared_distance(b0), c.pos.len());
            let nearest = nearest_interface_d2(&c, b0);
            let occupied: Vec<bool> = c.state.iter().map(|s| s.occupied()).collect();
            let done = aut.push(&mut c, b0, max_push, &mut rng, &mut counts);
            c.check_invariants().unwrap_or_else(|e| panic!("trial {trial} push {t}: {e}"));
            // Blocked exactly when the field's distance exceeds max_push.
            let within = d2 != u32::MAX && u64::from(d2) <= (max_push * max_push) as u64;
            assert_eq!(done, within, "trial {trial} push {t}: d² {d2}, max_push {max_push}");
            assert_eq!(c.pos.len(), cells + done as usize);
            if done {
                // The new tile is the mother's nearest interface tile per the
                // field: at squared distance d² from her.
                let new = (0..occupied.len()).find(|&b| !occupied[b] && c.state[b].occupied()).unwrap();
                let ((i, j, k), (i0, j0, k0)) = (c.coords(new), c.coords(b0));
                let e2 = (i as i64 - i0 as i64).pow(2) + (j as i64 - j0 as i64).pow(2) + (k as i64 - k0 as i64).pow(2);
                assert_eq!(e2, i64::from(d2), "trial {trial} push {t}: target");
                // Against the brute-force nearest interface tile.
                pushes += 1;
                exact += usize::from(e2 == nearest);
                worst = worst.max((e2 as f64).sqrt() - (nearest as f64).sqrt());
            }
            check_euclid_field(&c, &aut, 1000).unwrap_or_else(|e| panic!("trial {trial} push {t}: {e}"));
            // Every tenth push, tile by tile against the brute-force nearest
            // interface tile: the repaired field and one rebuilt from scratch.
            if t % 10 == 0 {
                fresh.rebuild_field(&c, 1000);
                let (a, f) = (aut.euclidean_field().unwrap(), fresh.euclidean_field().unwrap());
                for b in 0..c.state.len() {
                    if a.nearest(&c, b) != NONE || f.nearest(&c, b) != NONE {
                        let n = nearest_interface_d2(&c, b);
                        tiles += 1;
                        off_repaired += usize::from(i64::from(a.squared_distance(b)) != n);
                        off_rebuilt += usize::from(i64::from(f.squared_distance(b)) != n);
                    }
                }
            }
        }
        orphan_rounds += aut.euclidean_field().unwrap().orphan_rounds;
    }
    eprintln!(
        "Euclidean pushes: {pushes}, {exact} to a brute-force nearest tile, worst excess {worst:.3} tiles; \
         tiles off the brute-force distance: {off_repaired} repaired, {off_rebuilt} rebuilt of {tiles}; {orphan_rounds} orphan rounds"
    );
    assert!(pushes > 1000);
    assert!(exact as f64 >= 0.97 * pushes as f64 && worst < 1.0, "{exact} of {pushes}, worst {worst}");
    assert!((off_repaired as f64) < 0.01 * tiles as f64, "{off_repaired} of {tiles}");
}

#[test]
fn euclidean_colony_with_diffusion_stays_round() {
    // End to end (nutrient solves, 6 layers over 4 of agar, no death): a
    // disc of radius 6 grown to radius 24 on 64².
    let grow = |paths: PushPaths| {
        let mut p =
            CellsParams { nx: 64, ny: 64, nz: 6, nz_agar: 4, push_paths: paths, k_w: 0.0, ..CellsParams::default() };
        p.inoculum.radius = 6.0;
        p.inoculum.thickness = 2.0;
        let mut s = super::pipeline::CellsPipeline::new(&p, 11).expect("cells scene");
        let radius =
            |s: &super::pipeline::CellsPipeline| s.metrics().iter().find(|m| m.0 == "radius").map_or(0.0, |m| m.1);
        while radius(&s) < 24.0 {
            s.step().expect("automaton step");
        }
        let a = s.metrics().iter().find(|m| m.0 == "colony_anisotropy").map(|m| m.1);
        assert_eq!(a, Some(s.colony().anisotropy()));
        (s.colony().anisotropy(), s.steps())
    };
    // Measured: Euclidean 0.014, chamfer 0.021, faces 0.096 (at this
    // radius the rim's randomness is of the chamfer octagon's size).
    let (euclid, steps) = grow(PushPaths::Euclidean);
    assert!(euclid < 0.02, "Euclidean: anisotropy {euclid} after {steps} steps");
    eprintln!("anisotropy with diffusion: Euclidean {euclid:.4} after {steps} steps");
    let (faces, steps) = grow(PushPaths::Faces);
    assert!(faces > 0.06, "faces: anisotropy {faces} after {steps} steps");
}

/// Wall time of the Euclidean pushes against the chamfer ones on the bench
/// colony ([`super::bench::bench_params`]`(n, 8)`, 5 warm-up steps, then 3
/// steps from the same state; medians), for `docs/performance.md`. Prints
/// only. `EUCLID_BENCH_SIZES` (comma-separated, default `128`).
#[test]
#[ignore = "timing: cargo test --release --lib euclidean_division_timing -- --ignored --nocapture"]
fn euclidean_division_timing() {
    use super::pipeline::{CellsPipeline, Stage};
    let sizes: Vec<usize> = std::env::var("EUCLID_BENCH_SIZES")
        .unwrap_or_else(|_| "128".into())
        .split(',')
        .filter_map(|x| x.trim().parse().ok())
        .collect();
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    for n in sizes {
        for paths in [PushPaths::Isotropic, PushPaths::Euclidean] {
            let mut p = super::bench::bench_params(n, 8);
            p.push_paths = paths;
            let mut s = CellsPipeline::new(&p, 1).expect("bench colony");
            for _ in 0..5 {
                s.step().expect("warm-up step");
            }
            let q = s.stages().iter().position(|&st| st == Stage::Division).expect("division stage");
            let (mut step, mut div, mut print) = (Vec::new(), Vec::new(), 0u64);
            let mut k = StepCounts::default();
            for _ in 0..3 {
                let mut t = s.clone();
                let before = t.stage_seconds()[q];
                let t0 = std::time::Instant::now();
                t.step().expect("step");
                step.push(t0.elapsed().as_secs_f64());
                div.push(t.stage_seconds()[q] - before);
                // FNV-1a of the cell positions: the same colony draw for draw.
                k = t.last_counts();
                print = t
                    .colony()
                    .pos
                    .iter()
                    .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
            }
            eprintln!(
                "{n}² {paths:?}: step {:.3} s, division {:.3} s (median of 3), {} cells, print {print:016x} {k:?}",
                median(step),
                median(div),
                s.colony().pos.len()
            );
        }
    }
}
