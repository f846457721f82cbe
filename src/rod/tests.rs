//! Validation of the rod engine against exact derivatives and analytic
//! mechanics. Dynamic checks use small rods so that the suite stays fast.

use super::bending;
use super::build::build_rod;
use super::forces::{Damping, EndLoad};
use super::geometry::Geometry;
use super::params::{EndKind, EndParams, RodParams};
use super::pipeline::{RodEffects, RodPipeline};
use super::state::{Clamp, Rod};
use super::twist::{self, TwistSolver};
use crate::math::{DVec3, any_perpendicular};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn rng() -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(7)
}

/// Elastic energy E(x) = E_bend + min_θ E_twist of a rod, recomputed from
/// scratch (frames, holonomy, twist solve) exactly as the pipeline does.
fn elastic_energy(rod: &Rod, p: &RodParams, twist_on: bool) -> f64 {
    let mut r = rod.clone();
    let mut geo = Geometry::default();
    geo.update(&r).unwrap();
    twist::update_end_holonomy(&mut r, &geo);
    let mut e = bending::energy(&geo, &r.rest, p.alpha);
    if twist_on {
        TwistSolver::default().solve(&mut r, p.beta, 1e-14, 20).unwrap();
        e += twist::energy(&r.theta, &r.rest, p.beta);
    }
    e
}

/// Analytic gradient dE/dx = −(bending + holonomy forces).
fn elastic_gradient(rod: &Rod, p: &RodParams, twist_on: bool) -> Vec<DVec3> {
    let mut r = rod.clone();
    let mut geo = Geometry::default();
    geo.update(&r).unwrap();
    twist::update_end_holonomy(&mut r, &geo);
    let mut f = vec![DVec3::ZERO; r.nodes()];
    bending::add_forces(&geo, &r.rest, p.alpha, &mut f);
    if twist_on {
        TwistSolver::default().solve(&mut r, p.beta, 1e-14, 20).unwrap();
        twist::add_holonomy_forces(&r, &geo, p.beta, &mut f);
    }
    f.iter().map(|v| -*v).collect()
}

/// A random bent, stretched configuration: reference lengths uniform,
/// positions displaced by up to 30% of an edge.
fn random_rod(p: &RodParams, clamp_both: bool, rng: &mut ChaCha8Rng) -> Rod {
    let mut rod = build_rod(p, rng);
    let dx = p.edge_length();
    for x in rod.x.iter_mut() {
        *x += 0.3 * dx * DVec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
    }
    super::frames::transport_u0(&mut rod).unwrap();
    if clamp_both {
        let n = rod.nodes();
        let t0 = (rod.x[1] - rod.x[0]).normalize();
        let tn = (rod.x[n - 1] - rod.x[n - 2]).normalize();
        rod.u0 = any_perpendicular(t0);
        rod.t0 = t0;
        rod.clamp_start = Some(Clamp::fixed(rod.u0, 0.3));
        rod.clamp_end = Some(Clamp::fixed(any_perpendicular(tn), 1.7));
    }
    rod
}

fn check_gradient(rod: &Rod, p: &RodParams, twist_on: bool, movable: std::ops::Range<usize>) {
    let g = elastic_gradient(rod, p, twist_on);
    let h = 1e-6 * p.edge_length();
    let (mut err2, mut norm2) = (0.0, 0.0);
    for j in movable {
        for (d, gd) in g[j].to_array().into_iter().enumerate() {
            let mut plus = rod.clone();
            let mut minus = rod.clone();
            plus.x[j][d] += h;
            minus.x[j][d] -= h;
            let fd = (elastic_energy(&plus, p, twist_on) - elastic_energy(&minus, p, twist_on)) / (2.0 * h);
            err2 += (fd - gd).powi(2);
            norm2 += fd * fd;
        }
    }
    let rel = (err2 / norm2).sqrt();
    assert!(norm2 > 1e-6, "degenerate test: gradient vanishes");
    assert!(rel < 1e-6, "relative gradient error {rel:e}");
}

#[test]
fn bending_gradient_matches_finite_differences_free_ends() {
    let p = RodParams { n: 9, alpha: 1.3, start: EndParams::default(), ..RodParams::default() };
    let mut r = rng();
    for _ in 0..3 {
        let rod = random_rod(&p, false, &mut r);
        check_gradient(&rod, &p, false, 0..rod.nodes());
    }
}

#[test]
fn twisted_clamped_gradient_includes_the_holonomy_term() {
    let p = RodParams {
        n: 9,
        alpha: 1.3,
        beta: 0.7,
        start: EndParams { kind: EndKind::Clamped, ..Default::default() },
        end: EndParams { kind: EndKind::Clamped, ..Default::default() },
        ..RodParams::default()
    };
    let mut r = rng();
    for _ in 0..3 {
        let rod = random_rod(&p, true, &mut r);
        // Clamped nodes 0, 1, n, n+1 do not move.
        check_gradient(&rod, &p, true, 2..rod.nodes() - 2);
        // Without the holonomy term the gradient is wrong by far more than
        // the tolerance: the test can tell.
        let g_full = elastic_gradient(&rod, &p, true);
        let g_bend = elastic_gradient(&rod, &p, false);
        let diff: f64 = g_full.iter().zip(&g_bend).map(|(a, b)| (*a - *b).length_squared()).sum::<f64>().sqrt();
        let norm: f64 = g_full.iter().map(|a| a.length_squared()).sum::<f64>().sqrt();
        assert!(diff / norm > 1e-3, "holonomy term negligible in this configuration: {diff:e}");
    }
}

#[test]
fn material_curvature_energy_equals_the_reduced_form() {
    let p = RodParams { n: 9, start: EndParams::default(), ..RodParams::default() };
    let mut r = rng();
    let mut rod = random_rod(&p, false, &mut r);
    for (i, th) in rod.theta.iter_mut().enumerate() {
        *th = 0.4 * i as f64 - 1.0;
    }
    let mut geo = Geometry::default();
    geo.update(&rod).unwrap();
    let a = bending::energy(&geo, &rod.rest, p.alpha);
    let b = bending::energy_material(&geo, &rod.rest, &rod.theta, p.alpha);
    assert!((a - b).abs() < 1e-12 * a, "{a} vs {b}");
}

#[test]
fn quasistatic_twist_of_a_straight_clamped_rod() {
    // Clamped–clamped straight rod, far end rotated by Φ: θ is linear in
    // arc length and E_t = β Φ² / (2 L), with L between the clamp points.
    let (phi, beta, length) = (2.5, 0.358, 3.0);
    let p = RodParams {
        n: 20,
        length,
        beta,
        start: EndParams { kind: EndKind::Clamped, ..Default::default() },
        end: EndParams { kind: EndKind::Clamped, twist_angle: phi, ..Default::default() },
        ..RodParams::default()
    };
    let mut rod = build_rod(&p, &mut rng());
    let mut geo = Geometry::default();
    geo.update(&rod).unwrap();
    twist::update_end_holonomy(&mut rod, &geo);
    let rep = TwistSolver::default().solve(&mut rod, beta, 1e-12, 20).unwrap();
    assert!(rep.iterations <= 1, "linear system: Newton needs one iteration, took {}", rep.iterations);
    let ne = rod.edges();
    for i in 0..ne {
        let expected = phi * i as f64 / (ne - 1) as f64;
        assert!((rod.theta[i] - expected).abs() < 1e-12, "θ[{i}] = {} vs {expected}", rod.theta[i]);
    }
    let e = twist::energy(&rod.theta, &rod.rest, beta);
    let exact = beta * phi * phi / (2.0 * length);
    assert!((e - exact).abs() < 1e-12 * exact, "E_t = {e} vs βΦ²/2L = {exact}");
}

/// Lateral displacement of the tip from the axis.
fn tip_offset(p: &RodPipeline) -> f64 {
    let x = p.world.rod.x.last().copied().unwrap();
    (x.x * x.x + x.y * x.y).sqrt()
}

fn effects(forces: Vec<Box<dyn super::stages::Stage>>, damping: Option<f64>, twist: bool) -> RodEffects {
    RodEffects {
        twist,
        forces,
        implicit: damping.map(|rate| Box::new(Damping { rate }) as Box<dyn super::stages::Stage>).into_iter().collect(),
        ..Default::default()
    }
}

/// Runs a clamped–free column under an axial dead load `load × P_c` and
/// returns the largest tip offset seen over `t_end`.
fn column(load: f64, t_end: f64) -> f64 {
    let (n, length, alpha) = (30, 1.0, 1.0);
    let p = RodParams {
        n,
        length,
        alpha,
        mass: 1.0 / (n as f64 + 2.0),
        initial: super::params::InitialShape { bow: 1e-4, ..Default::default() },
        ..RodParams::default()
    };
    let pc = PI * PI * alpha / (4.0 * length * length);
    let f = EndLoad { force: DVec3::new(0.0, 0.0, -load * pc), node: -1 };
    let mut pipe = RodPipeline::new(p, 2e-4, effects(vec![Box::new(f)], None, false), &mut rng()).unwrap();
    let mut max_off: f64 = 0.0;
    let steps = (t_end / 2e-4) as usize;
    for _ in 0..steps {
        pipe.step().unwrap();
        max_off = max_off.max(tip_offset(&pipe));
        if max_off > 0.2 {
            break;
        }
    }
    max_off
}

#[test]
fn euler_column_stable_below_and_buckles_above_the_critical_load() {
    // Clamped–free column, P_c = π²α/(4L²). Initial bow 1e-4: below P_c the
    // imperfection is amplified at most ~1/(1 − P/P_c) = 10× (×2 for the
    // oscillation); above it grows exponentially.
    let below = column(0.9, 8.0);
    let above = column(1.1, 8.0);
    assert!(below < 50.0 * 1e-4, "0.9 P_c: tip offset grew to {below:e}");
    assert!(above > 0.1, "1.1 P_c: tip offset only reached {above:e}");
}

/// Static cantilever deflection (the rod study's case); panics if it does not come to rest.
fn cantilever_deflection(n: usize, load: f64) -> f64 {
    crate::study::rod::cantilever_deflection(n, load)
        .unwrap()
        .unwrap_or_else(|| panic!("cantilever n = {n} did not come to rest"))
}

#[test]
fn cantilever_tip_deflection_converges_at_second_order() {
    // δ = P L³ / (3α), L measured from the clamp point (the midpoint of the
    // clamped edge). Small load: δ/L = 1e-4, geometric nonlinearity ~1e-8.
    let load = 3e-4;
    let exact = load / 3.0;
    let ns = [12usize, 25, 50];
    let errs: Vec<f64> = ns.iter().map(|&n| (cantilever_deflection(n, load) - exact).abs() / exact).collect();
    let order = -crate::math::log_log_slope(&ns.map(|n| n as f64), &errs).unwrap();
    println!("cantilever relative errors {errs:?}, observed order {order:.2}");
    assert!((order - 2.0).abs() < 0.3, "observed order {order}, expected 2");
    let e100 = (cantilever_deflection(100, load) - exact).abs() / exact;
    assert!(e100 < 0.01, "n = 100: relative error {e100:e}");
    assert!(e100 < errs[2], "the error must keep falling with n");
}

/// Largest lateral offset of the nodes of a clamped–sliding-clamped rod
/// twisted by `factor ×` Greenhill's critical twist.
fn twisted_shaft(factor: f64) -> f64 {
    // Clamped ends, axial force zero (the far clamp slides): buckling when
    // the twisting moment M = βΦ/L reaches M_c = 2ϑ α/L with tan ϑ = ϑ
    // (ϑ = 4.4934, so M_c L/α = 8.9868; Greenhill 1883, Timoshenko & Gere,
    // Theory of Elastic Stability §2.19 "built-in ends").
    let theta_c = 2.0 * 4.493_409_457_909_064;
    let (alpha, beta) = (1.0, 1.0);
    let phi = factor * theta_c * alpha / beta;
    let n = 40;
    let p = RodParams {
        n,
        alpha,
        beta,
        mass: 1.0 / (n as f64 + 2.0),
        start: EndParams { kind: EndKind::Clamped, ..Default::default() },
        end: EndParams { kind: EndKind::SlidingClamp, twist_angle: phi, ..Default::default() },
        initial: super::params::InitialShape { bow: 1e-5, ..Default::default() },
        ..RodParams::default()
    };
    let h = 0.4 * p.bending_step_limit();
    let mut pipe = RodPipeline::new(p, h, effects(vec![], None, true), &mut rng()).unwrap();
    let mut max_off: f64 = 0.0;
    for _ in 0..(3.0 / h) as usize {
        pipe.step().unwrap();
        let off = pipe.world.rod.x.iter().map(|x| (x.x * x.x + x.y * x.y).sqrt()).fold(0.0, f64::max);
        max_off = max_off.max(off);
        if max_off > 0.05 {
            break;
        }
    }
    max_off
}

#[test]
fn greenhill_twist_instability_of_a_clamped_shaft() {
    let below = twisted_shaft(0.9);
    let above = twisted_shaft(1.1);
    println!("twisted shaft: max offset {below:e} at 0.9 Φc, {above:e} at 1.1 Φc");
    assert!(below < 1e-3, "0.9 Φc: offset grew to {below:e}");
    assert!(above > 0.05, "1.1 Φc: offset only {above:e}");
}

/// A free–free rod released from a bent shape, no damping, no forces,
/// stepped at `factor ×` the bending stability limit.
fn free_rod(steps: usize, method: super::projection::ProjectionMethod, factor: f64) -> (f64, f64, f64, f64) {
    let n = 20;
    let p = RodParams {
        n,
        mass: 1.0 / (n as f64 + 2.0),
        projection: method,
        start: EndParams::default(),
        initial: super::params::InitialShape { bow: 0.1, ..Default::default() },
        ..RodParams::default()
    };
    let h = factor * p.bending_step_limit();
    let mut pipe = RodPipeline::new(p, h, effects(vec![], None, false), &mut rng()).unwrap();
    let e0 = pipe.energies().total();
    let l0 = pipe.world.rod.rest_length();
    let (mut max_res, mut max_drift, mut max_dl): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for k in 0..steps {
        pipe.step().unwrap();
        max_res = max_res.max(pipe.world.projection.residual);
        max_dl = max_dl.max((pipe.world.rod.arc_length() - l0).abs() / l0);
        if k % 100 == 0 {
            max_drift = max_drift.max((pipe.energies().total() - e0).abs() / e0);
        }
    }
    let final_change = (pipe.energies().total() - e0) / e0;
    (max_res, max_dl, max_drift.max(final_change.abs()), final_change)
}

#[test]
fn inextensibility_and_energy_are_conserved_over_1e5_steps() {
    use super::projection::ProjectionMethod;
    let tol = RodParams::default().projection_tol;
    let (res, dl, drift, _) = free_rod(100_000, ProjectionMethod::Symplectic, 0.2);
    println!("max residual {res:e}, max length change {dl:e}, max energy drift {drift:e}");
    assert!(res <= tol, "constraint residual {res:e} above tolerance {tol:e}");
    // |C|/ē ≤ tol means each edge's strain is at most tol/2.
    assert!(dl <= tol, "total length changed by {dl:e}");
    assert!(drift < 0.01, "energy drifted by {drift:e}");
}

#[test]
fn fast_projection_dissipates_energy_at_first_order() {
    // The paper's fast projection is not symplectic: over a fixed
    // simulated time it loses energy in proportion to h. Halving h must
    // halve the loss (ratio 2 ± 15%), and the loss must be a loss.
    use super::projection::ProjectionMethod;
    let (_, _, _, coarse) = free_rod(45_000, ProjectionMethod::Fast, 0.4);
    let (_, _, _, fine) = free_rod(90_000, ProjectionMethod::Fast, 0.2);
    println!("fast projection energy change: {coarse:e} at h, {fine:e} at h/2");
    assert!(coarse < 0.0 && fine < 0.0, "fast projection should dissipate: {coarse:e}, {fine:e}");
    let ratio = coarse / fine;
    assert!((ratio - 2.0).abs() < 0.3, "loss ratio {ratio}, expected 2 (first order)");
}

/// A clamped–clamped rod whose ends approach and turn along ramps.
fn driven_rod_params() -> RodParams {
    use super::ends::RampShape;
    let n = 20;
    RodParams {
        n,
        alpha: 1.0,
        beta: 0.7,
        mass: 1.0 / (n as f64 + 2.0),
        start: EndParams {
            kind: EndKind::Clamped,
            displacement: [0.0, 0.02, 0.08],
            twist_turns: -0.25,
            ramp_time: Some(0.3),
            ..Default::default()
        },
        end: EndParams {
            kind: EndKind::Clamped,
            displacement: [0.03, 0.0, -0.12],
            twist_turns: 0.5,
            twist_angle: 0.2,
            ramp_time: Some(0.5),
            ramp: RampShape::Linear,
            ..Default::default()
        },
        initial: super::params::InitialShape { bow: 1e-3, ..Default::default() },
        ..RodParams::default()
    }
}

#[test]
fn prescribed_end_motion_is_exact_at_every_step() {
    // The held nodes sit at X(0) + r(t) d and the clamped edges' material
    // frames are d₁ turned by Φ(t) about the (kept) tangent, to rounding, at
    // every step through both ramps and after them; r written out here
    // independently of the engine's ramp.
    let p = driven_rod_params();
    p.validate().unwrap();
    let h = 0.3 * p.bending_step_limit();
    let mut pipe = RodPipeline::new(p, h, effects(vec![], Some(5.0), true), &mut rng()).unwrap();
    assert!(pipe.stage_names().contains(&"end_motion"), "{:?}", pipe.stage_names());
    let rod0 = pipe.world.rod.clone();
    let n = rod0.nodes();
    let smooth = |t: f64, tr: f64| {
        let u = (t / tr).clamp(0.0, 1.0);
        3.0 * u * u - 2.0 * u * u * u
    };
    let linear = |t: f64, tr: f64| (t / tr).clamp(0.0, 1.0);
    let (ds, de) = (DVec3::new(0.0, 0.02, 0.08), DVec3::new(0.03, 0.0, -0.12));
    let (cs, ce) = (rod0.clamp_start.unwrap(), rod0.clamp_end.unwrap());
    let (t0, tn) = ((rod0.x[1] - rod0.x[0]).normalize(), (rod0.x[n - 1] - rod0.x[n - 2]).normalize());
    let (mut worst_x, mut worst_frame): (f64, f64) = (0.0, 0.0);
    let steps = (0.8 / h) as usize;
    for _ in 0..steps {
        pipe.step().unwrap();
        let w = &pipe.world;
        let t = w.rod.time;
        let (rs, re) = (smooth(t, 0.3), linear(t, 0.5));
        for k in [0, 1] {
            worst_x = worst_x.max((w.rod.x[k] - (rod0.x[k] + rs * ds)).length());
            worst_x = worst_x.max((w.rod.x[n - 1 - k] - (rod0.x[n - 1 - k] + re * de)).length());
        }
        let phi_s = -0.25 * std::f64::consts::TAU * rs;
        let phi_e = 0.2 + 0.5 * std::f64::consts::TAU * re;
        let turned = |d1: DVec3, t: DVec3, phi: f64| phi.cos() * d1 + phi.sin() * t.cross(d1);
        let (m1s, _) = w.geo.material_frame(0, w.rod.theta[0]);
        let (m1e, _) = w.geo.material_frame(n - 2, w.rod.theta[n - 2]);
        worst_frame = worst_frame.max((m1s - turned(cs.d1, t0, phi_s)).length());
        worst_frame = worst_frame.max((m1e - turned(ce.d1, tn, phi_e)).length());
        assert!((w.geo.t[0] - t0).length() < 1e-14 && (w.geo.t[n - 2] - tn).length() < 1e-14, "tangents kept");
    }
    println!("end motion: worst position error {worst_x:e}, worst frame error {worst_frame:e} over {steps} steps");
    assert!(worst_x < 1e-15, "held nodes off their prescription by {worst_x:e}");
    assert!(worst_frame < 1e-12, "clamped frames off by {worst_frame:e}");
    // The ends really moved, and the free part stayed inextensible.
    assert!((pipe.world.rod.x[0] - rod0.x[0] - ds).length() < 1e-15);
    let res = pipe.world.projection.residual;
    assert!(res <= RodParams::default().projection_tol, "{res:e}");
}

/// A cantilever (clamped at the origin, along +x) under the tip load `load`
/// (−y), damped until its end reactions change by less than 1e-13 relative
/// over 0.2 time units. Returns the pipeline at rest.
fn cantilever_at_rest(n: usize, load: f64) -> RodPipeline {
    let p = RodParams {
        n,
        mass: 1.0 / (n as f64 + 2.0),
        initial: super::params::InitialShape { direction: [1.0, 0.0, 0.0], ..Default::default() },
        ..RodParams::default()
    };
    let h = 0.4 * p.bending_step_limit();
    let f = EndLoad { force: DVec3::new(0.0, -load, 0.0), node: -1 };
    let mut pipe = RodPipeline::new(p, h, effects(vec![Box::new(f)], Some(2.0 * 3.516), false), &mut rng()).unwrap();
    let window = (0.2 / h) as usize;
    let mut last = DVec3::ZERO;
    for _ in 0..2000 {
        for _ in 0..window {
            pipe.step().unwrap();
        }
        let r = super::reaction::end_reaction(&pipe.world, true).unwrap();
        if (r.moment - last).length() < 1e-13 * r.moment.length() {
            return pipe;
        }
        last = r.moment;
    }
    panic!("cantilever n = {n}, load {load} did not come to rest");
}

#[test]
fn clamp_reaction_balances_a_static_tip_load() {
    // Force −P; moment about the clamp point (x_tip − c) × (−P): for a
    // small load the lever arm is L (foreshortening (3/5)δ²/L = 7e-8 L at
    // P = 1e-3), for a large one the deflected tip's horizontal distance.
    // Relative 1e-6 (the bar). The constraint part of the reaction
    // is read from position corrections of order h²F/m, so it carries an
    // absolute rounding noise ~ε|x|m/h² (7e-11 here): far below these loads.
    // The second load also checks the drag correction of the multipliers
    // (without it the force is off by γh = 1.5e-3 of the edge tension there).
    for load in [1e-3, 2.0] {
        let pipe = cantilever_at_rest(30, load);
        let w = &pipe.world;
        let r = super::reaction::end_reaction(w, true).unwrap();
        let p = DVec3::new(0.0, -load, 0.0);
        let tip = *w.rod.x.last().unwrap();
        let moment = -(tip - r.point).cross(p);
        let (ef, em) = ((r.force + p).length() / load, (r.moment - moment).length() / moment.length());
        println!("load {load}: reaction {:?}, moment {:?}, errors {ef:e} {em:e}", r.force, r.moment);
        assert!(ef < 1e-6, "force error {ef:e}");
        assert!(em < 1e-6, "moment error {em:e}");
        assert!(r.point.length() < 1e-15, "the clamp point is the origin: {}", r.point);
        assert!(super::reaction::end_reaction(w, false).is_none(), "a free end has no reaction");
        if load < 0.01 {
            let pl = (r.moment.z - load * 1.0).abs() / load;
            println!("small load: |M − P L|/(P L) = {pl:e}");
            assert!(pl < 1e-6, "small load: moment P·L off by {pl:e}");
        } else {
            assert!(tip.x < 0.9, "the large load bends the rod far: tip at {tip}");
        }
        // The axial force is the component along the outward tangent −x: zero here.
        assert!(r.axial_force().abs() < 1e-6 * load, "{}", r.axial_force());
    }
}

#[test]
fn clamps_of_a_straight_twisted_rod_apply_the_twisting_moment() {
    // Φ below Greenhill's threshold: the rod stays straight, the twist is
    // uniform, and each clamp applies βΦ/L about its outward tangent
    // (the same sign at both ends) and no force.
    let (phi, beta) = (3.0, 0.8);
    let p = RodParams {
        n: 24,
        beta,
        start: EndParams { kind: EndKind::Clamped, ..Default::default() },
        end: EndParams { kind: EndKind::Clamped, twist_angle: phi, ..Default::default() },
        ..RodParams::default()
    };
    let h = 0.3 * p.bending_step_limit();
    let mut pipe = RodPipeline::new(p, h, effects(vec![], None, true), &mut rng()).unwrap();
    for _ in 0..3 {
        pipe.step().unwrap();
    }
    let m = beta * phi / 1.0;
    for start in [true, false] {
        let r = super::reaction::end_reaction(&pipe.world, start).unwrap();
        assert!((r.axial_moment() - m).abs() < 1e-12 * m, "start {start}: {} vs βΦ/L = {m}", r.axial_moment());
        assert!((r.moment.length() - m).abs() < 1e-12 * m && r.force.length() < 1e-12, "{r:?}");
    }
}
