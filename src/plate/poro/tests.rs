//! Closed-form tests of the poroelastic film: Terzaghi's consolidation and
//! swelling through the agar (the column), free swelling, Darcy and creep
//! modes and the content budgets (the in-plane film), and the hand-over to
//! the FvK film.

use std::f64::consts::PI;

use super::column::{Column, End, reservoir_root, terzaghi_degree, terzaghi_pressure};
use super::law::Law;
use super::params::{PermeabilityLaw, PoroParams};
use super::*;
use crate::field::Field2;
use crate::plate::{FilmLayout, PlateParams, PlatePipeline, ResidualStrainSpec};

/// Least-squares slope of `log e` against `log h`.
fn order(h: &[f64], e: &[f64]) -> f64 {
    let n = h.len() as f64;
    let (x, y): (Vec<f64>, Vec<f64>) = (h.iter().map(|v| v.ln()).collect(), e.iter().map(|v| v.ln()).collect());
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// Terzaghi: a layer of height H = 1 (c = 1), drained at the top, sealed at
/// the bottom, under a step load p₀ = 1 at t = 0 (undrained: ζ = 0, p = p₀).
/// Errors of the pore pressure (max over cells, in p₀) and of the degree of
/// consolidation U = S/S_∞ at T = 0.05, 0.2, 0.5 against the series.
fn terzaghi_errors(nz: usize) -> (f64, f64) {
    let (mut ep, mut eu) = (0.0f64, 0.0f64);
    let mut col = Column::new(nz, 1.0, 1.0, 1.0, 1.0, End::Sealed, End::Drained { potential: 0.0 });
    for tf in [0.05, 0.2, 0.5] {
        col.run_to(tf, 0.8 * col.stable_dt());
        for i in 0..nz {
            let d = 1.0 - col.z(i);
            ep = ep.max((col.potential(i) - terzaghi_pressure(d, tf)).abs());
        }
        // Settlement S = −∫ζ dz, S_∞ = p₀ H/M = 1.
        let u = -col.total();
        eu = eu.max((u - terzaghi_degree(tf)).abs() / terzaghi_degree(tf));
    }
    (ep, eu)
}

#[test]
fn terzaghi_pore_pressure_and_settlement_match_the_series() {
    let nzs = [10, 20, 40, 80];
    let (mut hs, mut eps, mut eus) = (Vec::new(), Vec::new(), Vec::new());
    for &nz in &nzs {
        let (ep, eu) = terzaghi_errors(nz);
        println!("nz = {nz:3}: max |p − p_series| = {ep:.3e} p₀, max |U − U_series|/U = {eu:.3e}");
        hs.push(1.0 / nz as f64);
        eps.push(ep);
        eus.push(eu);
    }
    let (op, ou) = (order(&hs[1..], &eps[1..]), order(&hs[1..], &eus[1..]));
    println!("observed order (nz = 20…80, c dt/dz² = 0.4): pore pressure {op:.3}, settlement {ou:.3}");
    // Within 1% from nz = 20 on.
    assert!(eps[1] < 0.01 && eus[1] < 0.01, "nz = 20: {} {}", eps[1], eus[1]);
    // Second order in dz (forward Euler at a fixed c dt/dz² is O(dz²) too).
    assert!((op - 2.0).abs() < 0.2 && (ou - 2.0).abs() < 0.2, "orders {op} {ou}");
    // The series itself: U(T) ≈ 2√(T/π) for small T, U → 1.
    assert!((terzaghi_degree(0.01) - 2.0 * (0.01f64 / PI).sqrt()).abs() < 1e-6);
    assert!((terzaghi_degree(3.0) - 1.0).abs() < 1e-3);
}

/// A layer sealed at the top (the air) takes up water through the agar at
/// its bottom (`q = L_a (ψ_a − ψ)`); its slowest mode decays at `c β₁²/H²`
/// with `β tan β = Bi = L_a μ H/k`, and as `Bi → 0` the time constant
/// becomes the lumped `H/(L_a M)` of the in-plane film.
#[test]
fn swelling_through_the_agar_decays_at_the_reservoir_root() {
    let (h, k_mu, m, psi0) = (1.0, 1.0, 1.0, -0.1);
    for biot in [0.01, 0.1, 1.0, 10.0] {
        let l_a = biot * k_mu / h;
        let res = End::Reservoir { potential: 0.0, conductance: l_a };
        let mut col = Column::new(80, h, k_mu, m, psi0, res, End::Sealed);
        let beta = reservoir_root(biot);
        let rate = k_mu * m * beta * beta / (h * h);
        let full = -psi0 / m * h;
        let deficit = |c: &Column| full - c.total();
        let dt = 0.8 * col.stable_dt();
        col.run_to(1.0 / rate, dt);
        let (t1, d1) = (col.time, deficit(&col));
        col.run_to(3.0 / rate, dt);
        let measured = (d1 / deficit(&col)).ln() / (col.time - t1);
        let rel = (measured - rate) / rate;
        println!("Bi = {biot:5}: decay rate {measured:.6e}, c β₁²/H² = {rate:.6e} (rel {rel:.2e})");
        assert!(rel.abs() < 0.01, "Bi = {biot}: {measured} vs {rate}");
        // The inflow is the content's change.
        assert!((col.inflow - col.total()).abs() < 1e-12 * full);
        if biot <= 0.01 {
            let lumped = l_a * m / h;
            assert!((rate - lumped).abs() < 0.01 * lumped, "Bi → 0: {rate} vs lumped {lumped}");
        }
    }
}

/// A uniform film of the given parameters on an n² grid (every cell is
/// as-prepared colony material of thickness 1).
fn uniform_film(n: usize, p: &PoroParams) -> PoroFilm {
    let plate = PlateParams { n, ..PlateParams::default() };
    let law = Law::new(p, &plate);
    let s = vec![1.0 - p.phi0; n * n];
    PoroFilm::new(n, 1.0, law, s.clone(), vec![p.phi0; n * n], s)
}

/// Free swelling of a uniform layer through the agar. Linear poroelasticity
/// of the column (eqs. P1–P5, lumped: no gradient through the thickness,
/// `Bi ≪ 1`): `dw/dt = L_a (ψ_a − ψ)`, `∂ψ/∂w = M_s/h`, so
/// `Δh/h₀ = ε_∞ (1 − e^{−t/τ})` with `ε_∞ = (ψ_a − ψ₀)/M_s = Π₀/(M + aΠ₀)`
/// and `τ = h₀/(L_a M_s)`. At a large Π₀ the layer still ends where
/// `ψ(φ_eq) = ψ_a` exactly.
#[test]
fn free_swelling_matches_linear_poroelasticity() {
    let p = PoroParams { osmotic_pressure: 1e-3, agar_conductance: 1e-3, ..PoroParams::default() };
    let mut f = uniform_film(8, &p);
    let law = f.law;
    let m_s = law.m_oed + law.a * p.osmotic_pressure;
    let eps_inf = p.osmotic_pressure / m_s;
    let tau = 1.0 / (p.agar_conductance * m_s);
    let dt = tau / 400.0;
    let steps = 800; // t = 2τ
    for _ in 0..steps {
        f.step(dt).unwrap();
    }
    let strain = f.height(0) - 1.0;
    // ε(t) = ε_∞(1 − e^{−t/τ}): τ from the remaining deficit at t = 2τ.
    let t = steps as f64 * dt;
    for _ in 0..(40 * 400) {
        f.step(dt).unwrap();
    }
    let eps_end = f.height(0) - 1.0;
    let tau_meas = t / (eps_end / (eps_end - strain)).ln();
    println!("ε_∞ = {eps_end:.6e} (linear {eps_inf:.6e}), τ = {tau_meas:.4} (linear {tau:.4})");
    assert!((eps_end - eps_inf).abs() < 0.01 * eps_inf, "final swelling strain");
    assert!((tau_meas - tau).abs() < 0.01 * tau, "time constant");
    // Backward Euler on the intake: τ_discrete = dt/ln(1 + dt/τ) (0.12% off at dt = τ/400).
    // Large Π₀: the exact equilibrium of the nonlinear laws.
    let p = PoroParams { osmotic_pressure: 0.5, agar_conductance: 1e-2, ..PoroParams::default() };
    let mut f = uniform_film(8, &p);
    for _ in 0..4000 {
        f.step(2.0).unwrap();
    }
    let want = f.law.equilibrium_phi(1.0);
    assert!((f.phi(0) - want).abs() < 1e-9, "φ = {} vs φ_eq = {want}", f.phi(0));
    assert!(f.potential(0).abs() < 1e-9, "ψ = {} at equilibrium with ψ_a = 0", f.potential(0));
}

/// Swelling-disc contents on a 32² grid: a colony of radius 8 with a
/// matrix-rich ring (gradients of ψ and p, so that both fluxes run).
fn disc_pipeline(n: usize, po: &PoroParams) -> PlatePipeline {
    let layout = FilmLayout::Disc { radius: 0.25 * n as f64, edge: 2.0 };
    let p = PlateParams { n, noise: 1e-3, layout, ..PlateParams::default() };
    // Parameters a preset could hold (the explicit limit included).
    po.validate_with(&p, p.dt).unwrap();
    let mut s = PlatePipeline::new(&p, ResidualStrainSpec::None, 1).unwrap();
    s.enable_poro(po).unwrap();
    s
}

fn ring(n: usize) -> MatrixProfile {
    MatrixProfile::Ring { r_in: 0.1 * n as f64, r_out: 0.2 * n as f64, edge: 1.5, inside: 0.2 }
}

#[test]
fn contents_are_conserved_without_intake() {
    let po = PoroParams { agar_conductance: 0.0, osmotic_pressure: 0.3, matrix: ring(32), ..PoroParams::default() };
    let mut s = disc_pipeline(32, &po);
    // Swell the ring by hand (no intake): liquid where the matrix is.
    {
        let f = &mut s.poro_mut().unwrap().film;
        for k in 0..f.w.len() {
            f.w[k] *= 1.0 + 0.2 * f.b[k] / f.s[k];
        }
    }
    let f0 = s.poro().unwrap().film.clone();
    let (s0, w0, b0) = f0.totals();
    s.run(300).unwrap();
    let f = &s.poro().unwrap().film;
    let (s1, w1, b1) = f.totals();
    let moved = f.w.iter().zip(&f0.w).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    println!(
        "relative change: solid {:.2e}, liquid {:.2e}, matrix {:.2e}; max |Δw| = {moved:.3e}",
        (s1 - s0) / s0,
        (w1 - w0) / w0,
        (b1 - b0) / b0
    );
    assert!(moved > 1e-2, "nothing moved: max |Δw| = {moved}");
    for (a, b) in [(s0, s1), (w0, w1), (b0, b1)] {
        assert!((b - a).abs() <= 1e-10 * a, "{a} → {b}");
    }
    assert_eq!(f.intake_volume, 0.0);
}

#[test]
fn with_intake_the_liquid_gained_is_the_integral_of_the_intake() {
    let po = PoroParams { osmotic_pressure: 0.3, agar_conductance: 5e-3, matrix: ring(32), ..PoroParams::default() };
    let mut s = disc_pipeline(32, &po);
    let (s0, w0, _) = s.poro().unwrap().film.totals();
    s.run(300).unwrap();
    let f = &s.poro().unwrap().film;
    let (s1, w1, _) = f.totals();
    let gain = w1 - w0;
    println!("liquid gained {gain:.6e}, time integral of the intake {:.6e}", f.intake_volume);
    assert!(gain > 0.05 * w0, "the film took up little water: {gain}");
    assert!((gain - f.intake_volume).abs() <= 1e-10 * gain, "{gain} vs {}", f.intake_volume);
    assert!((s1 - s0).abs() <= 1e-10 * s0);
}

/// A small mode of the liquid content at fixed solid and matrix, with no
/// creep and no intake, diffuses with `c = k(φ₀) M_s/μ`: the finite-volume
/// amplitude factor per step is `1 − dt c (4/dx²) sin²(πm/n)`, and the rate
/// is within 0.3% of `c k²`.
#[test]
fn a_liquid_mode_diffuses_with_the_consolidation_coefficient() {
    let n = 32;
    let po = PoroParams { agar_conductance: 0.0, film_viscosity: 1e300, ..PoroParams::default() };
    let mut f = uniform_film(n, &po);
    let (amp, mx) = (1e-6, 2usize);
    let shape = |i: usize| (2.0 * PI * (mx * i) as f64 / n as f64).sin();
    for k in 0..n * n {
        f.w[k] += amp * shape(k % n);
    }
    let law = f.law;
    let c = law.consolidation(po.phi0, 1.0);
    let lam = 4.0 * (PI * mx as f64 / n as f64).sin().powi(2);
    let (dt, steps) = (1.0, 400);
    for _ in 0..steps {
        f.step(dt).unwrap();
    }
    let a1 = (0..n).map(|i| (f.w[i] - po.phi0) * shape(i)).sum::<f64>() * 2.0 / n as f64;
    let discrete = amp * (1.0 - dt * c * lam).powi(steps);
    let k = 2.0 * PI * mx as f64 / n as f64;
    let rate = -(a1 / amp).ln() / (dt * steps as f64);
    println!("amplitude {a1:.9e} (discrete {discrete:.9e}); rate {rate:.6e}, c k² = {:.6e}", c * k * k);
    assert!((a1 - discrete).abs() < 1e-4 * discrete);
    assert!((rate - c * k * k).abs() < 0.01 * c * k * k);
}

/// With no Darcy flux and no intake, a small mode of the liquid fraction
/// drives the mixture's creep at fixed composition: `δφ` and so `δp =
/// p'(φ₀) δφ` stay put, and the thickness mode grows linearly,
/// `δh(t) = −t (h³/3η_b) (4/dx²) sin²(πm/n) δp`.
#[test]
fn creep_moves_the_mixture_at_fixed_composition() {
    let n = 32;
    let po = PoroParams { agar_conductance: 0.0, permeability: 0.0, ..PoroParams::default() };
    let mut f = uniform_film(n, &po);
    let (amp, mx) = (1e-6, 1usize);
    let shape = |i: usize| (2.0 * PI * (mx * i) as f64 / n as f64).cos();
    for k in 0..n * n {
        f.w[k] += amp * shape(k % n);
    }
    let law = f.law;
    // δφ = (1−φ₀) δw/h₀ at h₀ = 1; p'(φ₀) = M/(1−φ₀).
    let dp = law.m_oed * amp;
    let lam = 4.0 * (PI * mx as f64 / n as f64).sin().powi(2);
    let mob = law.lub;
    let (dt, steps) = (2.0, 200);
    let phi_before: Vec<f64> = (0..n).map(|i| f.phi(i)).collect();
    for _ in 0..steps {
        f.step(dt).unwrap();
    }
    let dh = (0..n).map(|i| (f.height(i) - 1.0) * shape(i)).sum::<f64>() * 2.0 / n as f64;
    let want = amp - steps as f64 * dt * mob * lam * dp;
    println!("δh = {dh:.9e}, closed form {want:.9e}");
    assert!((dh - want).abs() < 1e-3 * (want - amp).abs());
    let dphi = (0..n).map(|i| (f.phi(i) - phi_before[i]).abs()).fold(0.0, f64::max);
    // Upwinded compositions move it at second order in the amplitude only.
    assert!(dphi < 1e-3 * amp, "composition moved by {dphi}");
}

/// The hand-over to the FvK film (eqs. P11–P12): a uniform film taking up
/// water uniformly stays flat with `u = 0`, so its stress is exactly
/// `Ē E(φ)/E (1+ν) ε⁰` with `ε⁰ = −β (φ − φ₀)`, and its modulus `E(φ)`.
#[test]
fn swelling_strain_and_softening_reach_the_film() {
    let p = PlateParams { n: 16, noise: 0.0, ..PlateParams::default() };
    let mut s = PlatePipeline::new(&p, ResidualStrainSpec::None, 0).unwrap();
    let po = PoroParams { osmotic_pressure: 0.3, agar_conductance: 1e-2, ..PoroParams::default() };
    po.validate_with(&p, p.dt).unwrap();
    s.enable_poro(&po).unwrap();
    s.run(50).unwrap();
    let phi = s.poro().unwrap().film.phi(0);
    assert!(phi > po.phi0 + 0.01, "φ = {phi}: the film did not swell");
    let law = s.poro().unwrap().film.law;
    let eps0 = -law.beta * (phi - po.phi0);
    let e = p.young * law.modulus_factor(phi);
    let want = p.e_bar_of(e) * (1.0 + p.poisson) * eps0;
    let d = &s.solver.derived;
    for f in [&d.sxx, &d.syy] {
        let err = f.data.iter().map(|v| (v - want).abs()).fold(0.0, f64::max);
        assert!(err <= 1e-12 * want.abs(), "stress {} vs {want}: {err:e}", f.data[0]);
    }
    assert!(d.sxy.data.iter().all(|v| *v == 0.0) && s.state().xi.data.iter().all(|v| *v == 0.0));
    assert!(s.material().young.data.iter().all(|v| (v - e).abs() <= 1e-15 * e));
    assert!(s.stages().contains(&crate::plate::Stage::BendingRemainder));
}

/// Colony growth (the automaton's footprint spreading): as-prepared
/// material is laid where the mask grows, and its volume is counted.
#[test]
fn a_growing_footprint_lays_down_colony_material() {
    let po = PoroParams { agar_conductance: 0.0, ..PoroParams::default() };
    let mut s = disc_pipeline(32, &po);
    let (s0, w0, _) = s.poro().unwrap().film.totals();
    let mask = Field2::from_fn(32, 32, 1.0, |_, _| 1.0);
    s.set_mask(&mask).unwrap();
    let f = &s.poro().unwrap().film;
    let (s1, w1, _) = f.totals();
    assert!((s1 + w1 - s0 - w0 - f.grown_volume).abs() < 1e-12 * (s1 + w1));
    let hmin = (0..32 * 32).map(|k| f.height(k)).fold(f64::INFINITY, f64::min);
    assert!((hmin - 1.0).abs() < 1e-12, "the footprint covers the grid with colony material: {hmin}");
    assert!(s.poro().unwrap().footprint().iter().all(|m| *m == 1.0));
}

#[test]
fn a_non_finite_or_emptied_cell_stops_the_step_with_its_place() {
    // A non-finite liquid content, and (with a sealed bottom, which cannot
    // refill it) a negative one.
    for (value, sealed, quantity) in [(f64::NAN, false, "thickness"), (-0.05, true, "liquid fraction")] {
        let po = PoroParams { agar_conductance: if sealed { 0.0 } else { 1.1e-3 }, ..PoroParams::default() };
        let mut s = disc_pipeline(16, &po);
        s.run(3).unwrap();
        s.poro_mut().unwrap().film.w[5 * 16 + 7] = value;
        let e = s.step().unwrap_err();
        let msg = e.to_string();
        println!("{msg}");
        let PlateError::Poro(PoroError::Diverged { step: 4, i, j, .. }) = e else { panic!("{msg}") };
        // The cell, or (a NaN reaches its neighbours in the same step) the
        // first of them in row order.
        assert!(i.abs_diff(7) + j.abs_diff(5) <= 1, "{msg}");
        assert!(msg.contains(quantity) && msg.contains("step 4") && msg.contains("cell ("), "{msg}");
    }
}

use crate::plate::PlateError;

#[test]
fn bad_parameters_name_their_key() {
    let plate = PlateParams::default();
    let cases: [(PoroParams, f64, &str); 6] = [
        (PoroParams { permeability: -1.0, ..PoroParams::default() }, 2.0, "poro.permeability"),
        (PoroParams { phi0: 1.2, ..PoroParams::default() }, 2.0, "poro.phi0"),
        (PoroParams { phi0: 0.0, ..PoroParams::default() }, 2.0, "poro.phi0"),
        (PoroParams { agar_conductance: -1e-3, ..PoroParams::default() }, 2.0, "poro.agar_conductance"),
        (PoroParams { agar_potential: -5.0, ..PoroParams::default() }, 2.0, "poro.agar_potential"),
        (PoroParams { permeability: 2.0, ..PoroParams::default() }, 2.0, "poro.substeps"),
    ];
    for (p, dt, key) in cases {
        let e = p.validate_with(&plate, dt).unwrap_err();
        assert_eq!(e.key, key, "{e}");
    }
    // The limit itself: dx²/(4(c_max + D_lub)), and enough sub-steps pass.
    let p = PoroParams { permeability: 2.0, ..PoroParams::default() };
    let g = p.groups(&plate, 2.0);
    assert!(g.dt_limit < 2.0 && g.dt_limit > 0.0);
    let need = (2.0 / g.dt_limit).ceil() as u32;
    assert!(PoroParams { substeps: need, ..p.clone() }.validate_with(&plate, 2.0).is_ok());
    assert!(PoroParams { substeps: need - 1, ..p }.validate_with(&plate, 2.0).is_err());
    let _ = PermeabilityLaw::Constant;
}
