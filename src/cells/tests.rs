//! Tests of the cells module against analytic results and invariants.

use super::automaton::{Automaton, FAR, StepCounts, TileField, UNIT, for_neighbours, moves};
use super::colony::{CellState, Colony};
use super::diffusion::{Monod, Stop, solve_linear, solve_monod};
use super::ensemble::ensemble_strain;
use super::growth::{EdgeGradient, GrowthFields, growth_tensor, normalise_w, residual_strain};
use super::multigrid::Multigrid;
use super::params::{CellsParams, InoculumShape, PushPaths};
use super::pipeline::CellsPipeline;
use crate::field::Field2;
use crate::math::log_log_slope;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Fills `mg`'s fine level with a full box of uniform `D` per layer
/// (`d(k)`), spacing `h`, and returns nothing; faces use harmonic means.
fn full_box(mg: &mut Multigrid, h: f64, d: impl Fn(usize) -> f64) {
    let l = mg.fine();
    let (nx, ny, nz) = (l.nx, l.ny, l.nz);
    for j in 0..ny {
        for i in 0..nx {
            for k in 0..nz {
                let p = l.idx(i, j, k);
                let dk = d(k);
                l.mask[p] = true;
                l.cx[p] = if i + 1 < nx { dk * h } else { 0.0 };
                l.cy[p] = if j + 1 < ny { dk * h } else { 0.0 };
                l.cz[p] = if k + 1 < nz { 2.0 * dk * d(k + 1) / (dk + d(k + 1)) * h } else { 0.0 };
                l.bxy[p] = 0.0;
                l.bz[p] = 0.0;
                l.sigma[p] = 0.0;
                l.u[p] = 0.0;
                l.f[p] = 0.0;
            }
        }
    }
}

/// 1D: agar [0, Ha] (D_a) under biofilm [Ha, L] (D_b) with zeroth-order
/// uptake k, c(0) = c0, no flux at z = L. Exact:
/// c = c0 − kH z/D_a in the agar, c(Ha) − (k/D_b)(H s − s²/2), s = z − Ha, above.
fn parabolic_error(nz: usize) -> f64 {
    let (ha, hb, da, db, k, c0) = (0.5, 0.5, 1.0, 0.25, 1.0, 1.0);
    let h = (ha + hb) / nz as f64;
    let nza = nz / 2;
    let mut mg = Multigrid::new(4, 4, nz, 2, 2);
    full_box(&mut mg, h, |kk| if kk < nza { da } else { db });
    let n = mg.fine().len();
    let (mut g, mut q) = (vec![0.0; n], vec![0.0; n]);
    {
        let l = mg.fine();
        for p in 0..n {
            let kk = p % nz;
            if kk == 0 {
                l.bz[p] = 2.0 * da * h;
                g[p] = l.bz[p] * c0;
            }
            q[p] = if kk >= nza { h * h * h } else { 0.0 };
            l.u[p] = c0;
        }
    }
    mg.build_coarse();
    // K = 0: the Monod rate is exactly k wherever c > 0 (zeroth order).
    let rep = solve_monod(
        &mut mg,
        &g,
        &q,
        Monod { k, half_saturation: 0.0 },
        Stop { volume: h * h * h, tol_abs: 1e-9, max_cycles: 200 },
    );
    assert!(rep.converged, "{rep:?}");
    let exact = |z: f64| {
        let ci = c0 - k * hb * ha / da;
        if z <= ha { c0 - k * hb * z / da } else { ci - k / db * (hb * (z - ha) - 0.5 * (z - ha) * (z - ha)) }
    };
    let l = &mg.levels[0];
    (0..nz).map(|kk| (l.u[l.idx(1, 2, kk)] - exact((kk as f64 + 0.5) * h)).abs()).fold(0.0, f64::max)
}

#[test]
fn diffusion_matches_1d_parabolic_profile_at_second_order() {
    let ns = [8usize, 16, 32];
    let e: Vec<f64> = ns.iter().map(|&n| parabolic_error(n)).collect();
    // The error is O(h²) (the source jump at the agar surface costs k h²/(8 D_b));
    // it must be small and fall at second order.
    // Sharper: the nodal error is exactly the jump term k h²/(8 D_b) (k = 1, D_b = 1/4).
    for (&n, &err) in ns.iter().zip(&e) {
        let h = 1.0 / n as f64;
        assert!((err - h * h / 2.0).abs() < 1e-6 * h * h, "nz {n}: {err} vs {}", h * h / 2.0);
    }
    let hs: Vec<f64> = ns.iter().map(|&n| 1.0 / n as f64).collect();
    let order = log_log_slope(&hs, &e).unwrap();
    eprintln!("1D parabolic: errors {e:?}, order {order:.3}");
    assert!((order - 2.0).abs() < 0.15, "order {order}, errors {e:?}");
}

/// 3D point sink of rate Q at the centre of the cube [−1, 1]³, exact
/// Dirichlet values c = 1 − Q/(4πD r) on the faces. Returns the max error
/// over tile centres with 0.4 ≤ r ≤ 0.8.
fn point_sink_error(n: usize) -> f64 {
    let (d, qr) = (1.0, 1.0);
    let h = 2.0 / n as f64;
    let exact = |x: f64, y: f64, z: f64| 1.0 - qr / (4.0 * std::f64::consts::PI * d * (x * x + y * y + z * z).sqrt());
    let mut mg = Multigrid::new(n, n, n, 2, 2);
    full_box(&mut mg, h, |_| d);
    let c = |i: usize| -1.0 + (i as f64 + 0.5) * h;
    {
        let l = mg.fine();
        for j in 0..n {
            for i in 0..n {
                for k in 0..n {
                    let p = l.idx(i, j, k);
                    let (x, y, z) = (c(i), c(j), c(k));
                    let b = 2.0 * d * h; // D · h² / (h/2)
                    let add_xy = |xf: f64, yf: f64, zf: f64, l: &mut super::multigrid::Level| {
                        l.bxy[p] += b;
                        l.f[p] += b * exact(xf, yf, zf);
                    };
                    if i == 0 {
                        add_xy(-1.0, y, z, l);
                    }
                    if i + 1 == n {
                        add_xy(1.0, y, z, l);
                    }
                    if j == 0 {
                        add_xy(x, -1.0, z, l);
                    }
                    if j + 1 == n {
                        add_xy(x, 1.0, z, l);
                    }
                    for (cond, zf) in [(k == 0, -1.0), (k + 1 == n, 1.0)] {
                        if cond {
                            l.bz[p] += b;
                            l.f[p] += b * exact(x, y, zf);
                        }
                    }
                    if i == n / 2 && j == n / 2 && k == n / 2 {
                        l.f[p] -= qr;
                    }
                    l.u[p] = 1.0;
                }
            }
        }
    }
    mg.build_coarse();
    let rep = solve_linear(&mut mg, Stop { volume: h * h * h, tol_abs: 1e-9, max_cycles: 100 });
    assert!(rep.converged, "{rep:?}");
    let l = &mg.levels[0];
    let mut err = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            for k in 0..n {
                let (x, y, z) = (c(i), c(j), c(k));
                let r = (x * x + y * y + z * z).sqrt();
                if (0.4..=0.8).contains(&r) {
                    err = err.max((l.u[l.idx(i, j, k)] - exact(x, y, z)).abs());
                }
            }
        }
    }
    err
}

#[test]
fn diffusion_matches_3d_point_sink_at_second_order() {
    let ns = [17usize, 33];
    let e: Vec<f64> = ns.iter().map(|&n| point_sink_error(n)).collect();
    let hs: Vec<f64> = ns.iter().map(|&n| 2.0 / n as f64).collect();
    let order = log_log_slope(&hs, &e).unwrap();
    eprintln!("3D point sink: errors {e:?}, order {order:.3}");
    // Exact field ranges over ~0.1–0.2 in this shell; the discrete Green's
    // function deviates by O(h²/r³).
    assert!(e[1] < 2e-3, "errors {e:?}");
    assert!((order - 2.0).abs() < 0.3, "order {order}, errors {e:?}");
}

/// Residual per V-cycle (waste problem, zero start) on the colony geometry.
fn vcycle_rates(n: usize) -> Vec<f64> {
    let p = CellsParams { nx: n, ny: n, nz: 8, nz_agar: 6, ..CellsParams::default() };
    let s = CellsPipeline::new(&p, 1).unwrap();
    let mut ch = s.chemistry().clone();
    let q = ch.q.clone();
    let mg = ch.waste_solver();
    {
        let l = mg.fine();
        for (i, qi) in q.iter().enumerate() {
            l.f[i] = qi * p.k_w;
            l.u[i] = 0.0;
            l.sigma[i] = 0.0;
        }
    }
    mg.update_coarse_sigma();
    let mut r = vec![mg.residual_rms(1.0)];
    for _ in 0..6 {
        mg.vcycle();
        r.push(mg.residual_rms(1.0));
    }
    r.windows(2).map(|w| w[1] / w[0]).collect()
}

#[test]
fn multigrid_reduces_residual_5x_per_cycle_independent_of_size() {
    let (a, b) = (vcycle_rates(32), vcycle_rates(96));
    eprintln!("V-cycle rates 32²: {a:?}\n               96²: {b:?}");
    let worst = |r: &[f64]| r.iter().cloned().fold(0.0, f64::max);
    assert!(worst(&a) < 0.2 && worst(&b) < 0.2, "rates 32²: {a:?}, 96²: {b:?}");
    let mean = |r: &[f64]| (r.iter().map(|v| v.ln()).sum::<f64>() / r.len() as f64).exp();
    // Size independence: the mean rate changes by less than a factor 2 for 9× the columns.
    assert!(mean(&b) / mean(&a) < 2.0, "rates 32²: {a:?}, 96²: {b:?}");
}

#[test]
fn nutrient_newton_multigrid_converges_and_conserves_mass() {
    let p = CellsParams { nx: 48, ny: 48, nz: 10, nz_agar: 6, k_n: 0.05, tol: 1e-10, ..CellsParams::default() };
    let s = CellsPipeline::new(&p, 2).unwrap();
    let rep = s.chemistry().report_n;
    // Cold start from c = c_reservoir with strong uptake (c drops to ~0.1).
    assert!(rep.converged && rep.cycles <= 14, "{rep:?}");
    let bal = s.nutrient_balance();
    eprintln!("nutrient cold start {rep:?}, balance {bal:?}");
    assert!(bal.consumption > 0.0 && bal.relative_error().abs() < 1e-6, "{bal:?}");
    let wb = s.chemistry().waste_balance(&p);
    assert!(wb.relative_error().abs() < 1e-6, "{wb:?}");
    // Monotone: the top of the colony centre sees less nutrient than the agar far away.
    let f = s.fields();
    let cn = f.iter().find(|x| x.0 == "c_n_top").unwrap().1;
    assert!(cn.get(24, 24) < cn.get(1, 1) && cn.get(24, 24) > 0.0);
}

#[test]
fn push_goes_up_the_shortest_path_and_records_w() {
    // A slab three tiles thick covering the whole grid: the only free tiles
    // are on top, so a bottom cell pushes straight up through two cells.
    let (nx, ny, nz) = (6, 6, 5);
    let mut c = Colony::empty(nx, ny, nz, 1.0);
    for j in 0..ny {
        for i in 0..nx {
            for k in 0..3 {
                c.place(c.idx(i, j, k), CellState::Alive);
            }
        }
    }
    let mut aut = Automaton::new(&c, PushPaths::Isotropic);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut counts = StepCounts::default();
    let b0 = c.idx(2, 3, 0);
    let moved = c.id[c.idx(2, 3, 1)];
    assert!(aut.push(&mut c, b0, 10, &mut rng, &mut counts));
    assert_eq!(counts.shifts, 3);
    assert_eq!(c.column_height(2, 3), 4);
    // The cell above the mother moved up by one; the newborn took its place.
    assert_eq!(c.pos[moved as usize] as usize, c.idx(2, 3, 2));
    for k in 0..3 {
        assert_eq!(c.w[c.idx(2, 3, k)], [0, 0, 1]);
    }
    assert_eq!(c.w.iter().filter(|w| **w != [0; 3]).count(), 3);
    c.check_invariants().unwrap();
    // Limited search: no free tile within 2 steps of a bottom cell -> blocked.
    let before = c.clone();
    let b = c.idx(4, 4, 0);
    assert!(!aut.push(&mut c, b, 2, &mut rng, &mut counts));
    assert_eq!(c, before);
}

#[test]
fn random_pushes_keep_one_cell_per_tile_and_w_sums_to_displacements() {
    let mut p = CellsParams { nx: 24, ny: 24, nz: 8, ..CellsParams::default() };
    p.inoculum.shape = InoculumShape::Mounds;
    p.inoculum.radius = 8.0;
    p.inoculum.thickness = 2.0;
    for m in &mut p.inoculum.mounds {
        m.x *= 0.5;
        m.y *= 0.5;
        m.radius = 3.0;
        m.height = 6.0;
    }
    let mut c = Colony::inoculate(p.nx, p.ny, p.nz, p.a, &p.inoculum);
    let start: Vec<(usize, usize, usize)> = c.pos.iter().map(|&b| c.coords(b as usize)).collect();
    let mut aut = Automaton::new(&c, PushPaths::Isotropic);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut counts = StepCounts::default();
    let mut disp = [0i64; 3];
    let mut births = 0;
    for t in 0..400 {
        let ids: Vec<usize> = (0..c.pos.len()).collect();
        let b0 = c.pos[ids[(t * 7919) % ids.len()]] as usize;
        let occ: Vec<bool> = c.state.iter().map(|s| s.occupied()).collect();
        let n0 = c.pos.len();
        let mother_w = c.cell_w[c.id[b0] as usize];
        if aut.push(&mut c, b0, 64, &mut rng, &mut counts) {
            assert_eq!(c.pos.len(), n0 + 1);
            // The newborn (the last id) starts from its mother's vector plus
            // the unit step from her tile to its own.
            let (nb, (i0, j0, k0)) = (c.pos[n0] as usize, c.coords(b0));
            let (ni, nj, nk) = c.coords(nb);
            let step = [ni as i32 - i0 as i32, nj as i32 - j0 as i32, nk as i32 - k0 as i32];
            // A face or in-plane diagonal neighbour of its mother.
            let (l1, dz) = (step.iter().map(|s| s.abs()).sum::<i32>(), step[2].abs());
            assert!(step.iter().all(|s| s.abs() <= 1) && (l1 == 1 || (l1 == 2 && dz == 0)), "push {t}: {step:?}");
            let expect = [mother_w[0] + step[0], mother_w[1] + step[1], mother_w[2] + step[2]];
            assert_eq!(c.cell_w[n0], expect, "push {t}: newborn's growth vector");
            births += 1;
            // Exactly one new tile, previously empty, on the agar or on a cell.
            let new: Vec<usize> = (0..occ.len()).filter(|&b| !occ[b] && c.state[b].occupied()).collect();
            assert_eq!(new.len(), 1, "push {t}");
            let (ti, tj, tk) = c.coords(new[0]);
            assert!(tk == 0 || occ[new[0] - 1], "push {t} ends in the air");
            let (i0, j0, k0) = c.coords(b0);
            disp[0] += ti as i64 - i0 as i64;
            disp[1] += tj as i64 - j0 as i64;
            disp[2] += tk as i64 - k0 as i64;
        }
        c.check_invariants().unwrap_or_else(|e| panic!("push {t}: {e}"));
    }
    assert!(counts.divisions == 0 && counts.shifts > 400);
    let mut sum = [0i64; 3];
    for w in &c.w {
        for d in 0..3 {
            sum[d] += w[d] as i64;
        }
    }
    // Shifts telescope: Σ_tiles w = Σ_pushes (target − mother).
    assert_eq!(sum, disp);
    // Per cell (`growth_vector = per_cell`): an inoculum cell's vector is its
    // displacement since the start, exactly.
    for (id, &(i, j, k)) in start.iter().enumerate() {
        let (ni, nj, nk) = c.coords(c.pos[id] as usize);
        let moved = [ni as i32 - i as i32, nj as i32 - j as i32, nk as i32 - k as i32];
        assert_eq!(c.cell_w[id], moved, "inoculum cell {id}");
    }
    assert!(start.iter().enumerate().any(|(id, _)| c.cell_w[id] != [0; 3]), "no inoculum cell moved");
    assert!(births > 0);
}

/// The per-division search the distance field replaced, kept as the
/// reference: a Dijkstra from `b0` through occupied tiles (moves of
/// `paths`) to the nearest supported empty tile. Returns the shortest push
/// length in chamfer units, `None` when it exceeds `max_push` tile lengths.
fn reference_push_length(c: &Colony, b0: usize, max_push: usize, paths: PushPaths) -> Option<u64> {
    use std::cmp::Reverse;
    let mut best = vec![u64::MAX; c.state.len()];
    let mut heap = std::collections::BinaryHeap::from([Reverse((0u64, b0))]);
    best[b0] = 0;
    let limit = (max_push as u64) * u64::from(UNIT);
    while let Some(Reverse((d, b))) = heap.pop() {
        if d > best[b] {
            continue;
        }
        if d > limit {
            return None;
        }
        if b != b0 && !c.state[b].occupied() {
            // Only supported empty tiles are queued: this is the interface.
            return Some(d);
        }
        let (i, j, k) = c.coords(b);
        for &(di, dj, dk, w) in moves(paths) {
            let (ni, nj, nk) = (i as i64 + di as i64, j as i64 + dj as i64, k as i64 + dk as i64);
            if ni < 0 || nj < 0 || nk < 0 || ni >= c.nx as i64 || nj >= c.ny as i64 || nk >= c.nz as i64 {
                continue;
            }
            let nb = c.idx(ni as usize, nj as usize, nk as usize);
            let supported_empty = !c.state[nb].occupied() && (nk == 0 || c.state[nb - 1].occupied());
            if (c.state[nb].occupied() || supported_empty) && d + u64::from(w) < best[nb] {
                best[nb] = d + u64::from(w);
                heap.push(Reverse((d + u64::from(w), nb)));
            }
        }
    }
    None
}

/// Footprint extent of a colony from the centre `(c, c)`, averaged over the
/// four axis rays and over the four diagonal rays (tile lengths).
fn axis_and_diagonal_extent(colony: &Colony, c: usize) -> (f64, f64) {
    let ray = |di: i64, dj: i64| {
        let mut r = 0;
        while {
            let (i, j) = (c as i64 + di * (r + 1), c as i64 + dj * (r + 1));
            i >= 0
                && j >= 0
                && (i as usize) < colony.nx
                && (j as usize) < colony.ny
                && colony.column_height(i as usize, j as usize) > 0
        } {
            r += 1;
        }
        r as f64 * ((di * di + dj * dj) as f64).sqrt()
    };
    let axis = (ray(1, 0) + ray(-1, 0) + ray(0, 1) + ray(0, -1)) / 4.0;
    let diagonal = (ray(1, 1) + ray(-1, 1) + ray(1, -1) + ray(-1, -1)) / 4.0;
    (axis, diagonal)
}

#[test]
fn isotropic_pushes_keep_a_disc_round_face_moves_grow_a_diamond() {
    // Seed §3.2: newborns push "the shortest distance to the biofilm–air
    // interface". With face moves that distance is L1 and the colony spreads
    // fastest along the axes (a diamond: diagonal extent ≈ 1/√2 of the axis
    // extent); with the in-plane diagonals it stays a disc.
    let grow = |paths: PushPaths| {
        let mut p =
            CellsParams { nx: 64, ny: 64, nz: 6, nz_agar: 4, push_paths: paths, k_w: 0.0, ..CellsParams::default() };
        p.inoculum.radius = 6.0;
        p.inoculum.thickness = 2.0;
        let mut s = CellsPipeline::new(&p, 11).expect("cells scene");
        while axis_and_diagonal_extent(s.colony(), 32).0 < 22.0 {
            s.step().expect("automaton step");
        }
        axis_and_diagonal_extent(s.colony(), 32)
    };
    let (axis, diagonal) = grow(PushPaths::Isotropic);
    assert!((diagonal / axis - 1.0).abs() < 0.1, "isotropic: diagonal {diagonal:.1} against axis {axis:.1}");
    let (axis, diagonal) = grow(PushPaths::Faces);
    assert!(diagonal / axis < 0.85, "faces: diagonal {diagonal:.1} against axis {axis:.1}");
}

/// A colony of random column heights (0..=nz, a third of the columns
/// capped) with random states, so the interior has long and tied paths.
pub(super) fn random_colony(nx: usize, ny: usize, nz: usize, rng: &mut ChaCha8Rng) -> Colony {
    use rand::Rng;
    let mut c = Colony::empty(nx, ny, nz, 1.0);
    for j in 0..ny {
        for i in 0..nx {
            let h = if rng.random::<f64>() < 0.35 { nz } else { rng.random_range(0..=nz) };
            for k in 0..h {
                let s = [CellState::Alive, CellState::Dead, CellState::Necrotic][rng.random_range(0..3usize)];
                c.place(c.idx(i, j, k), s);
            }
        }
    }
    c
}

#[test]
fn distance_field_pushes_are_shortest_and_field_stays_exact() {
    use rand::Rng;
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let (mut pushes, mut blocked, mut longest) = (0usize, 0usize, 0u64);
    for trial in 0..12 {
        let (nx, ny, nz) = [(12, 10, 4), (16, 16, 6), (9, 14, 3), (20, 8, 5), (14, 14, 8), (10, 10, 1)][trial % 6];
        let paths = if trial < 6 { PushPaths::Isotropic } else { PushPaths::Faces };
        let mut c = random_colony(nx, ny, nz, &mut rng);
        let mut aut = Automaton::new(&c, paths);
        let mut fresh = Automaton::new(&c, paths);
        let mut counts = StepCounts::default();
        for t in 0..300 {
            let b0 = c.pos[rng.random_range(0..c.pos.len())] as usize;
            let max_push = if t % 5 == 0 { 3 } else { 1000 };
            let expect = reference_push_length(&c, b0, max_push, paths);
            let (length, cells) = (counts.path_length, c.pos.len());
            let done = aut.push(&mut c, b0, max_push, &mut rng, &mut counts);
            // The path the push took has the length of the Dijkstra shortest path.
            assert_eq!(done.then_some(counts.path_length - length), expect, "trial {trial} ({paths:?}) push {t}");
            assert_eq!(c.pos.len(), cells + done as usize);
            if let Some(l) = expect {
                pushes += 1;
                longest = longest.max(l);
            } else {
                blocked += 1;
            }
            c.check_invariants().unwrap_or_else(|e| panic!("trial {trial} push {t}: {e}"));
            // The incrementally repaired field equals a rebuild from scratch.
            fresh.rebuild_field(&c, aut.horizon());
            if aut.interface_distance() != fresh.interface_distance() {
                let b = (0..c.state.len()).find(|&b| aut.interface_distance()[b] != fresh.interface_distance()[b]);
                panic!("trial {trial} push {t}: field differs first at tile {b:?}");
            }
        }
    }
    eprintln!("distance-field pushes: {pushes} checked, {blocked} blocked, longest {longest}");
    // The random colonies exercise long paths and blocking.
    assert!(pushes > 2000 && blocked > 100 && longest > 8 * u64::from(UNIT), "{pushes} {blocked} {longest}");
}

#[test]
fn neighbour_visits_follow_the_move_lists_in_order() {
    // The push draws among its candidates in visiting order, so the order is
    // part of the model: that of `moves`, cut at the box.
    let c = Colony::empty(5, 4, 3, 1.0);
    for paths in [PushPaths::Isotropic, PushPaths::Faces] {
        for b in 0..c.state.len() {
            let (i, j, k) = c.coords(b);
            let expect: Vec<(usize, u32)> = moves(paths)
                .iter()
                .filter_map(|&(di, dj, dk, w)| {
                    let (ni, nj, nk) = (i as i32 + di, j as i32 + dj, k as i32 + dk);
                    let inside = (0..5).contains(&ni) && (0..4).contains(&nj) && (0..3).contains(&nk);
                    inside.then(|| (c.idx(ni as usize, nj as usize, nk as usize), w))
                })
                .collect();
            let mut got = Vec::new();
            for_neighbours(&c, b, paths == PushPaths::Isotropic, |z, w| got.push((z, w)));
            assert_eq!(got, expect, "{paths:?}, tile {b}");
        }
    }
}

#[test]
fn field_within_a_horizon_is_the_full_field_cut_there() {
    // A full-height disc: the interior lies up to 14 tile lengths from the rim.
    let mut p = CellsParams { nx: 40, ny: 40, nz: 4, ..CellsParams::default() };
    p.inoculum.radius = 14.0;
    p.inoculum.thickness = 4.0;
    let c = Colony::inoculate(p.nx, p.ny, p.nz, p.a, &p.inoculum);
    for paths in [PushPaths::Isotropic, PushPaths::Faces] {
        let mut full = Automaton::new(&c, paths);
        full.rebuild_field(&c, 10_000);
        let mut cut = Automaton::new(&c, paths);
        cut.rebuild_field(&c, 6);
        let limit = 6 * UNIT;
        let (mut kept, mut dropped) = (0, 0);
        for (b, (&d, &e)) in full.interface_distance().iter().zip(cut.interface_distance()).enumerate() {
            if u32::from(d) <= limit {
                assert_eq!(e, d, "{paths:?}: tile {b} within the horizon");
                kept += 1;
            } else {
                assert_eq!(e, FAR, "{paths:?}: tile {b} beyond the horizon at {d}");
                dropped += u32::from(d != FAR);
            }
        }
        assert!(kept > 1000 && dropped > 100, "{paths:?}: {kept} kept, {dropped} dropped");
    }
}

#[test]
fn division_on_a_capped_colony_matches_the_reference_lengths() {
    // A full-height disc (every column at the cap): all divisions push to the
    // rim, the case the distance field exists for. Every division's length
    // is checked against the reference BFS on the colony at that moment.
    let mut p = CellsParams { nx: 24, ny: 24, nz: 4, ..CellsParams::default() };
    p.inoculum.radius = 7.0;
    p.inoculum.thickness = 4.0;
    let mut c = Colony::inoculate(p.nx, p.ny, p.nz, p.a, &p.inoculum);
    let mut aut = Automaton::new(&c, PushPaths::Isotropic);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut counts = StepCounts::default();
    aut.rebuild_field(&c, 64);
    let ids: Vec<u32> = (0..c.pos.len() as u32).collect();
    let mut total = 0;
    for (q, &id) in ids.iter().enumerate() {
        let b0 = c.pos[id as usize] as usize;
        let expect = reference_push_length(&c, b0, 64, PushPaths::Isotropic);
        let (s0, l0) = (counts.shifts, counts.path_length);
        let done = aut.push(&mut c, b0, 64, &mut rng, &mut counts);
        assert_eq!(done.then_some(counts.path_length - l0), expect, "division {q}");
        total += counts.shifts - s0;
    }
    c.check_invariants().unwrap();
    let mut fresh = Automaton::new(&c, PushPaths::Isotropic);
    fresh.rebuild_field(&c, aut.horizon());
    assert_eq!(aut.interface_distance(), fresh.interface_distance());
    eprintln!("capped disc: {} divisions, mean push {:.2}", ids.len(), total as f64 / ids.len() as f64);
    assert!(total as f64 / ids.len() as f64 > 2.0);
}

#[test]
fn scene_counts_change_only_by_the_rules() {
    let mut p = CellsParams { nx: 40, ny: 40, nz: 8, nz_agar: 6, k_w: 0.02, a_w: 0.5, ..CellsParams::default() };
    p.inoculum.radius = 10.0;
    let mut s = CellsPipeline::new(&p, 9).unwrap();
    let mut tot = StepCounts::default();
    for _ in 0..5 {
        let [_, a0, d0, n0] = s.colony().counts();
        s.step().unwrap();
        let l = s.last_counts();
        let [_, a1, d1, n1] = s.colony().counts();
        assert_eq!(l.reabsorbed + l.necrotized, d0, "every dead cell is resolved");
        assert_eq!(d1, l.deaths);
        assert_eq!(n1, n0 + l.necrotized);
        assert_eq!(a1 + l.deaths, a0 + l.divisions + l.reabsorbed);
        assert_eq!(a1 + d1 + n1, a0 + d0 + n0 + l.divisions);
        s.colony().check_invariants().unwrap();
        tot.deaths += l.deaths;
        tot.reabsorbed += l.reabsorbed;
        tot.necrotized += l.necrotized;
        tot.divisions += l.divisions;
    }
    assert!(tot.deaths > 0 && tot.reabsorbed > 0 && tot.necrotized > 0 && tot.divisions > 0, "{tot:?}");
}

/// A disc of one layer with a unit radial growth vector (a colony pushed
/// outwards): the mean of `tr ε⁰` over the disc, and `G_xx` of a linear
/// field at the rim, under both interface rules.
fn disc_with(w_of: impl Fn(f64, f64) -> [f64; 3]) -> (Colony, Vec<[f64; 3]>, Vec<bool>) {
    let (n, r0) = (41usize, 15.0);
    let mut c = Colony::empty(n, n, 1, 1.0);
    let mut inside = vec![false; n * n];
    let mut w = vec![[0.0; 3]; n * n];
    for j in 0..n {
        for i in 0..n {
            let (x, y) = (i as f64 - 20.0, j as f64 - 20.0);
            if x.hypot(y) <= r0 {
                let b = c.idx(i, j, 0);
                c.place(b, CellState::Alive);
                w[b] = w_of(x, y);
                inside[j * n + i] = true;
            }
        }
    }
    (c, w, inside)
}

#[test]
fn interface_rule_decides_the_sign_of_the_mean_strain() {
    let radial = |x: f64, y: f64| {
        let r = x.hypot(y);
        if r > 0.0 { [x / r, y / r, 0.0] } else { [0.0; 3] }
    };
    let (c, w, inside) = disc_with(radial);
    let mean_trace = |edge| {
        let mut g = GrowthFields::zeros(c.nx, c.ny, 1.0);
        growth_tensor(&c, &w, edge, &mut g);
        let (mut sum, mut count) = (0.0, 0);
        for q in (0..inside.len()).filter(|&q| inside[q]) {
            sum += g.eps_xx.data[q] + g.eps_yy.data[q];
            count += 1;
        }
        sum / count as f64
    };
    let (zero, within) = (mean_trace(EdgeGradient::ZeroOutside), mean_trace(EdgeGradient::WithinColony));
    // tr ε⁰ = −∇·w = −1/r for a unit radial field; its mean over a disc of
    // radius R is −2/R (R = 15: −0.133). With w = 0 outside, the jump to 0
    // across the edge is a tensile rim: half of it lands on the rim tiles
    // (the other half on empty tiles, which carry no strain) and cancels
    // half of the interior's compression, leaving about −1/R.
    println!("mean tr ε⁰: zero_outside {zero:.4}, within_colony {within:.4}, −2/R = {:.4}", -2.0 / 15.0);
    assert!((within + 2.0 / 15.0).abs() < 0.01, "within_colony: {within}");
    assert!((zero + 1.0 / 15.0).abs() < 0.01, "zero_outside: {zero}");
}

#[test]
fn within_colony_differences_are_exact_for_linear_fields_up_to_the_rim() {
    let lam = 0.03;
    let (c, w, inside) = disc_with(|x, y| [lam * x, lam * y, 0.0]);
    for (edge, exact) in [(EdgeGradient::WithinColony, true), (EdgeGradient::ZeroOutside, false)] {
        let mut g = GrowthFields::zeros(c.nx, c.ny, 1.0);
        growth_tensor(&c, &w, edge, &mut g);
        // Tiles with no occupied x-neighbour have no x-difference (G_xx = 0).
        let n = c.nx;
        let has_x_neighbour = |q: usize| (!q.is_multiple_of(n) && inside[q - 1]) || (q % n + 1 < n && inside[q + 1]);
        let worst = (0..inside.len())
            .filter(|&q| inside[q] && has_x_neighbour(q))
            .map(|q| (g.gxx.data[q] - lam).abs())
            .fold(0.0, f64::max);
        if exact {
            assert!(worst < 1e-12, "{edge:?}: G_xx off by {worst}");
        } else {
            // The jump to w = 0 outside: |G_xx − λ| ≈ λR/2 at the rim.
            assert!(worst > 0.1, "{edge:?}: G_xx off by only {worst}");
        }
    }
}

#[test]
fn growth_tensor_of_linear_fields_is_exact() {
    let (nx, ny, nz) = (7, 6, 3);
    let mut c = Colony::empty(nx, ny, nz, 0.5);
    for b in 0..c.state.len() {
        c.place(b, CellState::Alive);
    }
    let (lam, gam, shear, beta) = (0.03, 0.02, 0.05, 0.4);
    // w = (λx + s y, λy + γ x, β x + λ z): G_xx = G_yy = λ, G_xy = s, G_yx = γ, G_zx = β.
    let mut w = vec![[0.0; 3]; c.state.len()];
    for (b, wb) in w.iter_mut().enumerate() {
        let (i, j, k) = c.coords(b);
        let (x, y, z) = (i as f64 * 0.5, j as f64 * 0.5, k as f64 * 0.5);
        *wb = [lam * x + shear * y, lam * y + gam * x, beta * x + lam * z];
    }
    let mut g = GrowthFields::zeros(nx, ny, 0.5);
    growth_tensor(&c, &w, EdgeGradient::ZeroOutside, &mut g);
    for q in 0..nx * ny {
        let near = |a: f64, b: f64| (a - b).abs() < 1e-12;
        assert!(near(g.gxx.data[q], lam) && near(g.gyy.data[q], lam));
        assert!(near(g.gxy.data[q], shear) && near(g.gyx.data[q], gam));
        assert!(near(g.gzx.data[q], beta) && near(g.gzy.data[q], 0.0));
        assert!(near(g.eps_xx.data[q], -lam - 0.5 * beta * beta));
        assert!(near(g.eps_xy.data[q], -0.5 * (shear + gam)));
        assert!(near(g.eps_yy.data[q], -lam));
    }
    // Uniform isotropic expansion: ε⁰ = −λ I; pure shear: ε⁰_xy = −γ only.
    assert_eq!(residual_strain([[0.1, 0.0], [0.0, 0.1]], [0.0, 0.0]), (-0.1, 0.0, -0.1));
    assert_eq!(residual_strain([[0.0, 0.2], [0.2, 0.0]], [0.0, 0.0]), (0.0, -0.2, 0.0));
    // Normalisation to norm a.
    let mut out = [[0.0; 3]; 2];
    normalise_w(&[[3, -4, 0], [0, 0, 0]], 2.0, &mut out);
    assert_eq!(out, [[1.2, -1.6, 0.0], [0.0; 3]]);
}

#[test]
fn same_seed_same_colony_different_seed_differs() {
    for paths in [PushPaths::Isotropic, PushPaths::Euclidean] {
        let mut p = CellsParams {
            nx: 32,
            ny: 32,
            nz: 8,
            nz_agar: 6,
            k_w: 0.01,
            ensemble: 6,
            push_paths: paths,
            ..CellsParams::default()
        };
        p.inoculum.radius = 8.0;
        let run = |seed: u64| {
            let mut s = CellsPipeline::new(&p, seed).unwrap();
            for _ in 0..3 {
                s.step().unwrap();
            }
            s
        };
        let (a, b, c) = (run(4), run(4), run(5));
        assert_eq!(a.colony(), b.colony(), "{paths:?}");
        let bits = |s: &CellsPipeline| -> Vec<u64> {
            s.fields().iter().flat_map(|(_, f)| f.data.iter().map(|v| v.to_bits()).collect::<Vec<_>>()).collect()
        };
        assert_eq!(bits(&a), bits(&b), "{paths:?}");
        assert_ne!(a.colony().state, c.colony().state, "{paths:?}");
        // Thread count does not matter for the ensemble.
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap().install(|| run(4));
        assert_eq!(bits(&one), bits(&a), "{paths:?}");
    }
}

#[test]
fn colony_fields_and_residuals_do_not_depend_on_the_thread_count() {
    // 96² × 14 tiles: the fine multigrid level and the geometry run on the
    // pool in blocks of rows (3 threads: blocks of unequal size).
    let mut p = CellsParams { nx: 96, ny: 96, nz: 8, nz_agar: 6, k_w: 0.01, ..CellsParams::default() };
    p.inoculum.radius = 24.0;
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut s = CellsPipeline::new(&p, 7).unwrap();
            for _ in 0..3 {
                s.step().unwrap();
            }
            s
        })
    };
    let bits = |s: &CellsPipeline| -> Vec<u64> {
        let fields = s.fields().into_iter().flat_map(|(_, f)| f.data.clone());
        let chem = s.chemistry().c_n.iter().chain(&s.chemistry().c_w).copied();
        let metrics = s.metrics().into_iter().map(|(_, v)| v);
        fields.chain(chem).chain(metrics).map(f64::to_bits).collect()
    };
    let one = run(1);
    assert!(one.chemistry().report_n.cycles > 0 && one.last_counts().divisions > 0);
    for threads in [2, 3] {
        let other = run(threads);
        assert_eq!(other.colony(), one.colony(), "{threads} threads");
        assert!(bits(&other) == bits(&one), "{threads} threads: fields or metrics differ");
    }
}

#[test]
fn deaths_in_one_step_follow_their_probabilities() {
    let mut p = CellsParams { nx: 32, ny: 32, nz: 8, nz_agar: 6, k_w: 0.01, ..CellsParams::default() };
    p.inoculum.radius = 10.0;
    let s0 = CellsPipeline::new(&p, 0).unwrap();
    let cw = TileField { data: &s0.chemistry().c_w, nz_agar: p.nz_agar, nz: p.nz };
    let (mut mu, mut var) = (0.0, 0.0);
    for (b, st) in s0.colony().state.iter().enumerate() {
        if *st == CellState::Alive {
            let c = cw.at(b);
            let pw = c / (c + p.a_w);
            mu += pw;
            var += pw * (1.0 - pw);
        }
    }
    let seeds = 24;
    let mut deaths = Vec::new();
    for seed in 0..seeds {
        let mut s = CellsPipeline::new(&p, seed).unwrap();
        s.step().unwrap();
        deaths.push(s.last_counts().deaths as f64);
    }
    let mean = deaths.iter().sum::<f64>() / seeds as f64;
    let sd = (deaths.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
    eprintln!("deaths: mean {mean:.2} sd {sd:.2}, expected {mu:.2} sd {:.2}", var.sqrt());
    assert!(mu > 50.0, "too few expected deaths ({mu}) for a test");
    assert!((mean - mu).abs() < 4.0 * var.sqrt() / (seeds as f64).sqrt(), "mean {mean} vs {mu}");
    // Spread of a Poisson-binomial count: sd within 40 % of its expected value.
    assert!((sd / var.sqrt() - 1.0).abs() < 0.4, "sd {sd} vs {}", var.sqrt());
}

fn small_mounds() -> CellsParams {
    let mut p = CellsParams { nx: 32, ny: 32, nz: 10, nz_agar: 6, ..CellsParams::default() };
    p.inoculum.shape = InoculumShape::Mounds;
    p.inoculum.radius = 12.0;
    p.inoculum.thickness = 2.0;
    for m in &mut p.inoculum.mounds {
        m.x *= 0.5;
        m.y *= 0.5;
        m.radius = 3.5;
        m.height = 6.0;
    }
    p
}

#[test]
fn ensemble_error_falls_like_inverse_sqrt_n() {
    let p = small_mounds();
    let s = CellsPipeline::new(&p, 1).unwrap();
    let start = s.ensemble_start();
    let reference = ensemble_strain(&start, 1024, 99, 0);
    let ns = [4usize, 8, 16, 32, 64];
    let err: Vec<f64> =
        ns.iter().map(|&n| ensemble_strain(&start, n, 7, n as u64).eps_xx.rms_diff(&reference.eps_xx)).collect();
    let x: Vec<f64> = ns.iter().map(|&n| n as f64).collect();
    let slope = log_log_slope(&x, &err).unwrap();
    eprintln!("ensemble RMS errors {err:?}, slope {slope:.3}");
    assert!((slope + 0.5).abs() < 0.15, "slope {slope}, errors {err:?}");
}

/// Mean of `f` over the mound footprints, over the base layer away from
/// mounds and rim, and over the outer ring (the outer 4 tiles of the disc).
pub(super) fn fig8_regions(p: &CellsParams, f: &Field2) -> (f64, f64, f64) {
    let ino = &p.inoculum;
    let (cx, cy) = ((p.nx as f64 - 1.0) / 2.0, (p.ny as f64 - 1.0) / 2.0);
    let mut acc = [(0.0, 0usize); 3];
    for j in 0..p.ny {
        for i in 0..p.nx {
            let (x, y) = ((i as f64 - cx) * p.a, (j as f64 - cy) * p.a);
            let r = (x * x + y * y).sqrt();
            let dm = ino
                .mounds
                .iter()
                .map(|m| ((x - m.x).powi(2) + (y - m.y).powi(2)).sqrt() - m.radius)
                .fold(f64::MAX, f64::min);
            let region = if dm <= 0.0 {
                0
            } else if dm > 3.0 && r < ino.radius - 4.0 {
                1
            } else if r >= ino.radius - 4.0 && r <= ino.radius + 1.0 && dm > 3.0 {
                2
            } else {
                continue;
            };
            acc[region].0 += f.get(i, j);
            acc[region].1 += 1;
        }
    }
    let m = |q: usize| acc[q].0 / acc[q].1.max(1) as f64;
    (m(0), m(1), m(2))
}

#[test]
fn fig8_mounds_give_depressions_but_from_push_geometry() {
    // Fig. 8: ensemble ε⁰_xx of one step from a mounds inoculum. Result (see
    // the report): mounds are more negative than the base and the outer ring
    // is the least negative, as in the figure, but a control without uptake
    // and waste shows the same (stronger) pattern, and with strong uptake the
    // starving mounds become *less* negative than the base: the depressions
    // come from the push geometry, not from death by lack of resources.
    let p = small_mounds();
    let regions = |p: &CellsParams| {
        let s = CellsPipeline::new(p, 1).unwrap();
        fig8_regions(p, &ensemble_strain(&s.ensemble_start(), 128, 3, 0).eps_xx)
    };
    let full = regions(&p);
    let control = regions(&CellsParams { k_n: 0.0, k_w: 0.0, ..p.clone() });
    let strong = regions(&CellsParams { k_n: 0.1, k_w: 0.02, ..p.clone() });
    eprintln!("fig8 (mound, base, ring) full {full:?} control {control:?} strong {strong:?}");
    // Fig. 8 ordering with the default parameters: mound < base < ring.
    assert!(full.0 < full.1 && full.1 < full.2, "full {full:?}");
    // The same ordering without any chemistry, with a deeper depression.
    assert!(control.0 < control.1 && control.1 < control.2, "control {control:?}");
    assert!(control.0 - control.1 < full.0 - full.1, "control {control:?} full {full:?}");
    // Starving mounds grow less: the depression reverses.
    assert!(strong.0 > strong.1, "strong {strong:?}");
}
