//! Tests of the plate model against the linear theory and pattern checks.

use std::f64::consts::PI;

use super::*;

fn base(n: usize) -> PlateParams {
    PlateParams { n, noise: 0.0, parallel: Some(false), ..PlateParams::default() }
}

/// `A cos(2π (mx i + my j)/n)`.
fn mode(n: usize, mx: usize, my: usize, amp: f64) -> Field2 {
    Field2::from_fn(n, n, 1.0, |i, j| amp * (2.0 * PI * (mx * i + my * j) as f64 / n as f64).cos())
}

/// Amplitude of Fourier mode `(mx, my)` of the scene's deflection.
fn mode_amp(s: &PlatePipeline, mx: usize, my: usize) -> f64 {
    s.state().xi_hat[mx * s.params().n + my].norm()
}

/// Measured growth rate of a seeded mode vs. the Huang–Hong–Suo linear rate
/// and vs. the scheme's own discrete amplification.
fn growth_check(p: &PlateParams, sigma0: f64, mx: usize, my: usize, steps: usize) -> (f64, f64, f64) {
    let n = p.n;
    let res = ResidualStrain::uniaxial_stress(n, p.dx, sigma0, p.young, p.poisson);
    let mut s = PlatePipeline::new(p, res, 0).unwrap();
    s.set_deflection(&mode(n, mx, my, 1e-7)).unwrap();
    let a0 = mode_amp(&s, mx, my);
    s.run(steps).unwrap();
    let a1 = mode_amp(&s, mx, my);
    let t = steps as f64 * p.dt;
    let measured = (a1 / a0).ln() / t;
    let tau = 2.0 * PI / (n as f64 * p.dx);
    let (kx, ky) = (tau * mx as f64, tau * my as f64);
    let k2 = kx * kx + ky * ky;
    let load = sigma0 * p.thickness;
    let theory = p.mobility_xi() * (load * kx * kx - p.d_of(p.young) * k2 * k2) - p.relax_rate();
    // Discrete amplification of the IMEX step with reference rigidity D_ref.
    // The stress stabiliser S = stress_stab·σ₀ (largest principal |σ|).
    let (c, dt, d) = (p.mobility_xi(), p.dt, p.d_of(p.young));
    let d_ref = p.d_of(p.young * p.ref_factor);
    let hs = p.thickness * p.stress_stab * sigma0;
    let g = (1.0 + dt * c * (load * kx * kx + hs * k2 + (d_ref - d) * k2 * k2))
        / (1.0 + dt * (c * (d_ref * k2 * k2 + hs * k2) + p.relax_rate()));
    (measured, theory, g.ln() / dt)
}

#[test]
fn linear_growth_rate_matches_theory() {
    let p = PlateParams { dt: 0.05, ..base(64) };
    let g = p.groups(0.0);
    let sigma0 = 2.0 * g.n_c / p.thickness; // N = 2 N_c: k_m = √2 k_c
    // Modes (mx, my) on a 64-cell: k = 0.39, 0.59, 0.79 (growing), a diagonal
    // one, and k = 1.18 (strongly decaying).
    for &(mx, my) in &[(4, 0), (6, 0), (8, 0), (4, 4), (12, 0)] {
        let (meas, theory, discrete) = growth_check(&p, sigma0, mx, my, 200);
        let rel = ((meas - theory) / theory).abs();
        assert!(rel < 0.02, "mode ({mx},{my}): measured {meas:.6e}, theory {theory:.6e}, rel {rel:.3e}");
        let rel_d = ((meas - discrete) / discrete).abs();
        assert!(rel_d < 1e-6, "mode ({mx},{my}): measured {meas:.9e}, discrete {discrete:.9e}");
    }
    // The decaying and growing cases are both present.
    assert!(growth_check(&p, sigma0, 12, 0, 10).1 < -0.05);
    assert!(growth_check(&p, sigma0, 6, 0, 10).1 > 0.004);
}

#[test]
fn stabilised_split_has_predicted_amplification() {
    // E_ref = 3 E switches on the explicit bending remainder: the discrete
    // amplification (1 + dt c (N k² + (D_ref−D) k⁴)) / (1 + dt (c D_ref k⁴ + m))
    // must be reproduced exactly, and stays < 1 in modulus at large dt.
    let p = PlateParams { dt: 50.0, ref_factor: 3.0, ..base(64) };
    let sigma0 = 1.5 * p.groups(0.0).n_c;
    let s = PlatePipeline::new(&p, ResidualStrainSpec::None, 0).unwrap();
    assert!(s.stages().contains(&Stage::BendingRemainder));
    for &(mx, my) in &[(5, 0), (3, 7), (20, 0)] {
        let (meas, _, discrete) = growth_check(&p, sigma0, mx, my, 20);
        assert!(((meas - discrete) / discrete).abs() < 1e-6, "({mx},{my}) {meas} vs {discrete}");
    }
}

#[test]
fn in_plane_equilibrium_matches_analytic() {
    // ε⁰_xx = ε cos(kx), ξ = 0: the steady state of eq. plategrowth2bis has
    // σ_xx = Ē ε m/(a Ē k² + m) cos(kx) (a = h_v h/η_v, m = μ_v/η_v).
    let p = PlateParams { dt: 1e3, ..base(32) };
    let n = p.n;
    let eps = 1e-3;
    let mx = 3;
    let exx = mode(n, mx, 0, eps);
    let res = ResidualStrain { xx: exx, yy: Field2::zeros(n, n, 1.0), xy: Field2::zeros(n, n, 1.0) };
    let mut s = PlatePipeline::new(&p, res, 0).unwrap();
    s.run(60).unwrap();
    let k = 2.0 * PI * mx as f64 / n as f64;
    let eb = p.e_bar_of(p.young);
    let (a, m) = (p.mobility_u(), p.relax_rate());
    let want = eb * eps * m / (a * eb * k * k + m);
    let sxx = s.fields().into_iter().find(|f| f.0 == "stress_xx").unwrap().1.clone();
    let got = sxx.get(0, 5); // cos = 1 at i = 0
    assert!(((got - want) / want).abs() < 1e-6, "σ_xx {got:.6e} vs {want:.6e}");
    // σ_yy = ν Ē ε⁰-part: Ē(ε_yy + ν ε_xx) with ε_yy = 0 (no y-dependence).
    let syy = s.fields().into_iter().find(|f| f.0 == "stress_yy").unwrap().1.get(0, 5);
    let want_yy = p.poisson * want;
    assert!(((syy - want_yy) / want_yy).abs() < 1e-6, "σ_yy {syy:.6e} vs {want_yy:.6e}");
}

fn run_to(s: &mut PlatePipeline, t: f64) {
    while s.time() < t - 1e-9 {
        s.step().unwrap();
    }
}

/// Fraction of spectral power in modes with |ky| < |kx|/3 (stripes normal to x).
fn x_stripe_fraction(s: &PlatePipeline) -> f64 {
    let n = s.params().n;
    let (mut a, mut tot) = (0.0, 0.0);
    for i in 0..=n / 2 {
        for j in 0..n {
            let jj = if j < n / 2 { j as f64 } else { j as f64 - n as f64 };
            let pw = s.state().xi_hat[i * n + j].norm_sqr();
            tot += pw;
            if jj.abs() < i as f64 / 3.0 {
                a += pw;
            }
        }
    }
    a / tot
}

#[test]
fn below_threshold_noise_decays_at_least_stable_rate() {
    // N = 0.7 N_c: every mode decays; late-time RMS decays at the rate of
    // the least stable grid mode (discrete rate of the scheme).
    for equi in [false, true] {
        let p = PlateParams { noise: 1e-3, ..base(64) };
        let g = p.groups(0.0);
        let sigma0 = 0.7 * g.n_c / p.thickness;
        let spec =
            if equi { ResidualStrainSpec::Equibiaxial { sigma0 } } else { ResidualStrainSpec::Uniaxial { sigma0 } };
        let mut s = PlatePipeline::new(&p, spec, 11).unwrap();
        let r0 = s.state().xi.rms();
        run_to(&mut s, 2000.0);
        let r1 = s.state().xi.rms();
        run_to(&mut s, 4000.0);
        let r2 = s.state().xi.rms();
        assert!(r2 < r1 && r1 < 0.2 * r0, "equi {equi}: {r0:e} {r1:e} {r2:e}");
        let slope = (r2 / r1).ln() / 2000.0;
        let tau = 2.0 * PI / 64.0;
        let (c, dt, d, hs) = (p.mobility_xi(), p.dt, p.d_of(p.young), p.thickness * p.stress_stab * sigma0);
        let mut best = f64::NEG_INFINITY;
        for mx in 0..=32 {
            for my in 0..=32 {
                let (kx, ky) = (tau * mx as f64, tau * my as f64);
                let k2 = kx * kx + ky * ky;
                let drive = if equi { k2 } else { kx * kx };
                let gg = (1.0 + dt * c * (sigma0 * drive + hs * k2))
                    / (1.0 + dt * (c * (d * k2 * k2 + hs * k2) + p.relax_rate()));
                best = best.max(gg.ln() / dt);
            }
        }
        assert!(best < 0.0);
        // Every mode decays at least as fast as the least stable one; the RMS
        // slope approaches that rate from below as the other modes die out.
        assert!(
            slope <= 0.99 * best && slope > 1.2 * best,
            "equi {equi}: slope {slope:.4e} vs least-stable {best:.4e}"
        );
    }
}

#[test]
fn above_threshold_wrinkles_select_k_m_then_coarsen_toward_k_c() {
    // N = 4 N_c: λ_m = 2π/k_m ≈ 7.98, λ_c = 2π/k_c ≈ 15.96 (k_m = 2 k_c).
    for equi in [false, true] {
        let p = PlateParams { noise: 1e-3, dt: 2.0, ..base(128) };
        let g = p.groups(4.0 * p.groups(0.0).n_c);
        let sigma0 = g.load / p.thickness;
        let spec =
            if equi { ResidualStrainSpec::Equibiaxial { sigma0 } } else { ResidualStrainSpec::Uniaxial { sigma0 } };
        let mut s = PlatePipeline::new(&p, spec, 7).unwrap();
        run_to(&mut s, 150.0);
        let early = s.dominant_wavelength().unwrap();
        assert!(
            ((early - g.lambda_m_dx) / g.lambda_m_dx).abs() < 0.03,
            "equi {equi}: early λ {early} vs λ_m {}",
            g.lambda_m_dx
        );
        let frac = x_stripe_fraction(&s);
        if equi {
            assert!(frac < 0.5, "equibiaxial should be isotropic (labyrinth), stripe fraction {frac}");
        } else {
            assert!(frac > 0.85, "uniaxial should give stripes normal to x, fraction {frac}");
        }
        run_to(&mut s, 10000.0);
        let late = s.dominant_wavelength().unwrap();
        // Coarsening stalls inside the Eckhaus band on a periodic cell (the
        // uniaxial run settles at 128/9 = 14.2 next to 128/8 = 16): assert
        // within 12 % of λ_c and far from λ_m.
        assert!(
            ((late - g.lambda_c_dx) / g.lambda_c_dx).abs() < 0.12,
            "equi {equi}: late λ {late} vs λ_c {}",
            g.lambda_c_dx
        );
        assert!(late > 1.6 * g.lambda_m_dx);
        assert!(s.state().xi.rms() > 0.3, "wrinkles saturate at O(h) amplitude");
    }
}

#[test]
fn equilibrium_stripe_energy_is_lowest_at_k_c() {
    // Relax single-mode stripes m = 6..10 on a 128 cell (λ = 128/m) under
    // N = 4 N_c: the equilibrium energy is lowest for m = 8 (λ = 16 ≈ λ_c).
    let p = PlateParams { dt: 20.0, ..base(128) };
    let sigma0 = 4.0 * p.groups(0.0).n_c;
    let mut energies = Vec::new();
    for m in 6..=10 {
        let mut s = PlatePipeline::new(&p, ResidualStrainSpec::Uniaxial { sigma0 }, 0).unwrap();
        s.set_deflection(&mode(128, m, 0, 1.0)).unwrap();
        s.run(300).unwrap();
        energies.push((m, s.energy().total()));
    }
    let best = energies.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert_eq!(best.0, 8, "energies {energies:?}");
}

#[test]
fn dominant_wavelength_robust_to_dt_and_stable_far_beyond_explicit_limit() {
    let p = PlateParams { noise: 1e-3, dt: 2.0, ..base(64) };
    let sigma0 = 4.0 * p.groups(0.0).n_c;
    let spec = ResidualStrainSpec::Uniaxial { sigma0 };
    let mut a = PlatePipeline::new(&p, spec.clone(), 5).unwrap();
    let mut b = PlatePipeline::new(&PlateParams { dt: 0.5, ..p.clone() }, spec.clone(), 5).unwrap();
    run_to(&mut a, 3000.0);
    run_to(&mut b, 3000.0);
    let (la, lb) = (a.dominant_wavelength().unwrap(), b.dominant_wavelength().unwrap());
    assert!(((la - lb) / lb).abs() < 0.05, "λ(dt) {la} vs λ(dt/4) {lb}");
    assert!(a.groups().dt_ratio > 30.0, "dt = 2 is {}× the explicit limit", a.groups().dt_ratio);
    // dt = 200 (≈ 3200× the explicit biharmonic limit): stays finite and
    // bounded through the nonlinear regime.
    let pb = PlateParams { dt: 200.0, ..p.clone() };
    let mut c = PlatePipeline::new(&pb, spec, 5).unwrap();
    assert!(c.groups().dt_ratio > 3000.0);
    c.run(100).unwrap();
    let (lo, hi) = c.state().xi.min_max();
    assert!(hi - lo > 0.5 && hi - lo < 10.0, "range {}", hi - lo);
}

#[test]
fn energy_decreases_along_the_flow() {
    // U is the Lyapunov functional of eqs. plategrowth1bis/2bis; with a small
    // step the discrete trajectory must dissipate it monotonically.
    let p = PlateParams { noise: 1e-2, dt: 0.5, ..base(64) };
    let sigma0 = 3.0 * p.groups(0.0).n_c;
    let mut s = PlatePipeline::new(&p, ResidualStrainSpec::Equibiaxial { sigma0 }, 2).unwrap();
    let mut e = s.energy().total();
    let e0 = e;
    for k in 0..2000 {
        s.step().unwrap();
        let e1 = s.energy().total();
        assert!(e1 <= e + 1e-9 * e.abs(), "step {k}: energy rose {e} -> {e1}");
        e = e1;
    }
    assert!(e < 0.9 * e0, "wrinkling releases energy: {e0} -> {e}");
}

#[test]
fn disc_gives_more_radial_wrinkles_at_larger_radius() {
    let n = 128;
    let p = PlateParams { noise: 1e-3, dt: 2.0, layout: FilmLayout::Disc { radius: 50.0, edge: 3.0 }, ..base(n) };
    let mut s = PlatePipeline::new(&p, ResidualStrain::disc(n, 1.0, 50.0, 3.0, 0.25), 3).unwrap();
    s.run(1000).unwrap();
    let c = s.radial_wrinkle_counts(&[10.0, 20.0, 30.0, 40.0]);
    assert!(c.windows(2).all(|w| w[1] > w[0]), "counts {c:?}");
    assert!(c[3] >= 3.0 * c[0], "counts {c:?}");
}

#[test]
fn soft_corona_wrinkles_hard_core_stays_flat() {
    // Swollen soft corona (E/10, compressive strain 0.25, ring 24..45) around
    // a hard core (E, no residual strain, r < 20).
    let n = 128;
    let res = ResidualStrain::ring(n, 1.0, 24.0, 45.0, 3.0, 0.25);
    let layout = FilmLayout::Corona { core_radius: 20.0, radius: 45.0, edge: 3.0, corona_ratio: 0.1 };
    let p = PlateParams { noise: 1e-3, dt: 2.0, layout, ..base(n) };
    let mut s = PlatePipeline::new(&p, res, 3).unwrap();
    assert!(s.stages().contains(&Stage::BendingRemainder));
    s.run(1500).unwrap();
    let (core, corona) = s.core_corona_rms();
    assert!(corona > 0.05, "corona wrinkles: {corona} (core {core})");
    assert!(core < 0.1 * corona, "core {core} vs corona {corona}");
    let c = s.radial_wrinkle_counts(&[32.0, 40.0]);
    assert!(c[0] >= 10.0, "radial wrinkles in the corona: {c:?}");
}

#[test]
fn growth_moment_steady_state() {
    // C_M = c0 cos(kx), no residual strain: steady state of eq.
    // plategrowth1bis, ξ̂ = −D k² Ĉ_M / (D k⁴ + K).
    let p = PlateParams { dt: 50.0, ..base(32) };
    let mut s = PlatePipeline::new(&p, ResidualStrainSpec::None, 0).unwrap();
    let c0 = 1e-4;
    s.set_growth_moment(Some(mode(32, 2, 0, c0))).unwrap();
    assert!(s.stages().contains(&Stage::GrowthMoment));
    s.run(400).unwrap();
    let k = 2.0 * PI * 2.0 / 32.0;
    let d = p.d_of(p.young);
    let want = -d * k * k * c0 / (d * k.powi(4) + p.k_foundation());
    let got = s.state().xi.get(0, 3);
    assert!(((got - want) / want).abs() < 1e-4, "{got:e} vs {want:e}");
    // A uniform-through-thickness residual strain has no moment.
    let z = Field2::from_fn(4, 4, 1.0, |_, _| -0.05);
    assert!(residual::growth_moment_linear(&z, &z, 0.3, 1.0).data.iter().all(|&v| v == 0.0));
}

#[test]
fn errors_name_the_key_and_cell() {
    let bad = PlateParams { sub_poisson: 0.5, ..base(16) };
    match PlatePipeline::new(&bad, ResidualStrainSpec::None, 0) {
        Err(PlateError::Invalid(e)) => assert_eq!(e.key, "sub_poisson"),
        other => panic!("{other:?}"),
    }
    let odd = PlateParams { n: 15, ..base(16) };
    assert!(
        matches!(PlatePipeline::new(&odd, ResidualStrainSpec::None, 0), Err(PlateError::Invalid(e)) if e.key == "n")
    );
    let mut s = PlatePipeline::new(&base(16), ResidualStrainSpec::None, 0).unwrap();
    assert!(matches!(s.set_residual_strain(ResidualStrain::zeros(8, 1.0)), Err(PlateError::Shape { n: 16, .. })));
    let mut r = ResidualStrain::zeros(16, 1.0);
    r.xy.set(3, 4, f64::NAN);
    assert!(matches!(s.set_residual_strain(r), Err(PlateError::NonFiniteInput { i: 3, j: 4, .. })));
    // Divergence is reported with step, quantity and cell: disable both
    // stabilisers and take an absurd step in tension.
    let p = PlateParams { dt: 1e6, stress_stab: 0.0, ..base(16) };
    let mut s = PlatePipeline::new(&p, ResidualStrainSpec::Equibiaxial { sigma0: -0.5 }, 0).unwrap();
    s.set_deflection(&mode(16, 3, 1, 1e-3)).unwrap();
    // `run` stores only on its last step: the lean steps must still catch
    // the divergence and locate a non-finite cell.
    let err = s.run(200).unwrap_err();
    assert!(matches!(err, PlateError::NonFinite { step, .. } if step > 0 && step <= 200), "{err}");
    let PlateError::NonFinite { quantity, i, j, .. } = err else { unreachable!() };
    let d = &s.solver.derived;
    let field = match quantity {
        "xi" => &s.state.xi,
        "stress_xx" => &d.sxx,
        "stress_yy" => &d.syy,
        _ => &d.sxy,
    };
    assert!(!field.get(i, j).is_finite(), "{quantity} at ({i}, {j}) is {}", field.get(i, j));
}

#[test]
fn same_seed_same_run() {
    let p = PlateParams { noise: 1e-3, ..base(32) };
    let spec = ResidualStrainSpec::Equibiaxial { sigma0: 0.1 };
    let mut a = PlatePipeline::new(&p, spec.clone(), 9).unwrap();
    let mut b = PlatePipeline::new(&p, spec.clone(), 9).unwrap();
    let mut c = PlatePipeline::new(&p, spec, 10).unwrap();
    a.run(20).unwrap();
    b.run(20).unwrap();
    c.run(20).unwrap();
    assert_eq!(a.state().xi, b.state().xi);
    assert_ne!(a.state().xi, c.state().xi);
    let m = a.metrics();
    assert!(m.iter().all(|(_, v)| v.is_finite()), "{m:?}");
}

#[test]
fn parallel_matches_serial() {
    let p = PlateParams { noise: 1e-3, ..base(64) };
    let spec = ResidualStrainSpec::Equibiaxial { sigma0: 0.1 };
    let mut a = PlatePipeline::new(&p, spec.clone(), 1).unwrap();
    let mut b = PlatePipeline::new(&PlateParams { parallel: Some(true), ..p.clone() }, spec, 1).unwrap();
    a.run(50).unwrap();
    b.run(50).unwrap();
    assert!(a.state().xi.rms_diff(&b.state().xi) < 1e-12 * (1.0 + a.state().xi.rms()));
}

#[test]
#[ignore]
fn timing_report() {
    for t in bench::timing_table(20, 5).unwrap() {
        println!("{t:?}");
    }
}

/// Fastest of `reps` batches of `iters` calls, ms per call (the minimum is
/// the least disturbed by other processes on a shared machine).
fn best_ms(reps: usize, iters: usize, mut f: impl FnMut()) -> f64 {
    (0..reps)
        .map(|_| {
            let t0 = std::time::Instant::now();
            for _ in 0..iters {
                f();
            }
            t0.elapsed().as_secs_f64() * 1e3 / iters as f64
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
#[ignore]
fn fft_timing() {
    for n in [256, 512] {
        let mut f = fft2::Fft2::new(n, false);
        let x: Vec<f64> = (0..n * n).map(|k| (k as f64 * 0.37).sin()).collect();
        let mut s = f.make_spec();
        let mut y = vec![0.0; n * n];
        let t0 = std::time::Instant::now();
        for _ in 0..50 {
            f.forward(&x, &mut s);
            f.inverse(&s, &mut y);
        }
        println!("n {n}: {:.3} ms per fwd+inv", t0.elapsed().as_secs_f64() * 1e3 / 50.0);
    }
}

/// Steps only, for `perf record` (grid from `PLATE_N`, default 256).
#[test]
#[ignore]
fn step_loop() {
    let n = std::env::var("PLATE_N").ok().and_then(|v| v.parse().ok()).unwrap_or(256);
    let p = PlateParams { n, parallel: Some(false), ..PlateParams::default() };
    let spec = ResidualStrainSpec::Disc { radius: 0.35 * n as f64, edge: 3.0, strain: 0.06 };
    let mut s = PlatePipeline::new(&p, spec, 1).unwrap();
    // CPU time of this thread (schedstat, ns): insensitive to being
    // descheduled by other builds sharing the cores.
    let cpu_ns = || -> f64 {
        let t = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
        t.split_whitespace().next().and_then(|v| v.parse().ok()).unwrap_or(f64::NAN)
    };
    for round in 0..3 {
        let c0 = cpu_ns();
        let ms = best_ms(5, 20, || s.step().unwrap());
        let cpu = (cpu_ns() - c0) * 1e-6 / 100.0;
        println!("n {n} round {round}: step {ms:.3} ms wall (best batch), {cpu:.3} ms cpu (mean)");
    }
}

/// Steps that store the real-space fields against steps that do not, in
/// one process, interleaved batch by batch (grid from `PLATE_N`).
#[test]
#[ignore]
fn store_ab_timing() {
    let n = std::env::var("PLATE_N").ok().and_then(|v| v.parse().ok()).unwrap_or(256);
    let parallel = std::env::var("PLATE_PARALLEL").is_ok();
    let p = PlateParams { n, parallel: Some(parallel), ..PlateParams::default() };
    let spec = ResidualStrainSpec::Disc { radius: 0.35 * n as f64, edge: 3.0, strain: 0.06 };
    let mut s = PlatePipeline::new(&p, spec, 1).unwrap();
    s.run(5).unwrap();
    let mut t = [Vec::new(), Vec::new()];
    for _ in 0..30 {
        t[0].push(best_ms(1, 10, || s.step().unwrap()));
        t[1].push(best_ms(1, 1, || s.run(10).unwrap()) / 10.0);
    }
    for times in &mut t {
        times.sort_by(f64::total_cmp);
    }
    let (full, lean) = (&t[0], &t[1]);
    println!(
        "n {n}: storing min {:.3} median {:.3} ms; lean min {:.3} median {:.3} ms; ratio of medians {:.3}",
        full[0],
        full[15],
        lean[0],
        lean[15],
        full[15] / lean[15]
    );
}

/// Largest `|a − b|` over `max |b|` (0 for two zero fields).
fn rel_diff(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let d = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale == 0.0 { d } else { d / scale }
}

/// As [`rel_diff`] for spectra.
fn rel_diff_c(a: &[rustfft::num_complex::Complex64], b: &[rustfft::num_complex::Complex64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, v| m.max(v.norm()));
    let d = a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).norm()));
    if scale == 0.0 { d } else { d / scale }
}

/// A nonlinear scene exercising every term: soft corona (variable modulus,
/// so the bending remainder), random residual strain on top of a
/// compressive disc, a random growth moment, a random O(1) deflection,
/// advanced a few steps so that `u` is nonzero. `n` is not a multiple of
/// the pass block, so the last block is ragged.
fn every_term_scene(n: usize, parallel: bool) -> PlatePipeline {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
    let r = 0.35 * n as f64;
    let layout = FilmLayout::Corona { core_radius: 0.5 * r, radius: r, edge: 3.0, corona_ratio: 0.2 };
    let p = PlateParams { layout, parallel: Some(parallel), ..base(n) };
    let mut res = ResidualStrain::disc(n, 1.0, r, 3.0, 0.1);
    for f in [&mut res.xx, &mut res.yy, &mut res.xy] {
        f.data.iter_mut().for_each(|v| *v += rng.random_range(-0.02..0.02));
    }
    let mut s = PlatePipeline::new(&p, res, 0).unwrap();
    let cm = Field2::from_fn(n, n, 1.0, |_, _| rng.random_range(-1e-2..1e-2));
    s.set_growth_moment(Some(cm)).unwrap();
    let xi = Field2::from_fn(n, n, 1.0, |_, _| rng.random_range(-0.5..0.5));
    s.set_deflection(&xi).unwrap();
    s.run(3).unwrap();
    s
}

#[test]
fn fused_step_equals_unfused_reference() {
    for (n, parallel) in [(40, false), (40, true), (70, true), (64, false)] {
        let mut s = every_term_scene(n, parallel);
        assert!(s.stages().contains(&Stage::BendingRemainder) && s.stages().contains(&Stage::GrowthMoment));
        let (p, m) = (s.params().clone(), s.material().clone());
        let mut state = s.state().clone();
        let mut r = reference::ReferenceSolver::new(&p, &m);
        r.refresh(&p, &state, &m);
        for k in 0..5 {
            s.step().unwrap();
            r.step(&p, &mut state, &m).unwrap();
            let (a, b) = (&s.solver.derived, &r.derived);
            let errs = [
                ("xi", rel_diff(&s.state().xi.data, &state.xi.data)),
                ("xi_hat", rel_diff_c(&s.state().xi_hat, &state.xi_hat)),
                ("ux_hat", rel_diff_c(&s.state().ux_hat, &state.ux_hat)),
                ("uy_hat", rel_diff_c(&s.state().uy_hat, &state.uy_hat)),
                ("exx", rel_diff(&a.exx.data, &b.exx.data)),
                ("eyy", rel_diff(&a.eyy.data, &b.eyy.data)),
                ("exy", rel_diff(&a.exy.data, &b.exy.data)),
                ("sxx", rel_diff(&a.sxx.data, &b.sxx.data)),
                ("syy", rel_diff(&a.syy.data, &b.syy.data)),
                ("sxy", rel_diff(&a.sxy.data, &b.sxy.data)),
                ("lap", rel_diff(&a.lap.data, &b.lap.data)),
            ];
            for (what, e) in errs {
                assert!(e < 1e-12, "n {n} parallel {parallel} step {k}: {what} differs by {e:e} (relative)");
            }
        }
        assert!(s.state().xi.rms() > 0.1 && s.solver.derived.sxx.rms() > 1e-3, "the test state is nonlinear");
    }
}

/// The row kernel at worked points (eqs. `strain`, `stress`): the unfused
/// reference shares it, so it is checked here against the equations, with
/// σ₁ from the eigenvalues of σ rather than its closed form.
#[test]
fn stress_kernel_matches_the_equations_at_worked_points() {
    use super::spectral_step::{max_and_sum, stress_rows};
    let (nu, ebf) = (0.25, 2.0);
    // Per point: ∂_xξ, ∂_yξ, sym ∇u (xx, yy, xy), ε⁰ (xx, yy, xy), E.
    let pts = [
        [0.2, 0.1, 0.01, -0.02, 0.005, -0.03, -0.01, 0.002, 1.5],
        [-0.3, 0.05, 0.0, 0.01, -0.02, 0.02, -0.04, 0.0, 0.5],
        [0.0, 0.0, 0.0, 0.0, 0.0, -0.06, -0.06, 0.0, 1.0],
    ];
    let col = |c: usize| pts.iter().map(|p| p[c]).collect::<Vec<f64>>();
    let (gx, gy, young) = (col(0), col(1), col(8));
    let (rxx, ryy, rxy) = (col(5), col(6), col(7));
    for store in [true, false] {
        let (mut exx, mut eyy, mut exy) = (col(2), col(3), col(4));
        let (mut sxx, mut syy, mut sxy) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]);
        let (mut qx, mut qy, mut s1) = (vec![0.0; 3], vec![0.0; 3], vec![0.0; 3]);
        let (e, r, s, q) = (
            [&mut exx[..], &mut eyy[..], &mut exy[..]],
            [&rxx[..], &ryy[..], &rxy[..]],
            [&mut sxx[..], &mut syy[..], &mut sxy[..]],
            [&mut qx[..], &mut qy[..]],
        );
        if store {
            stress_rows::<true>(nu, ebf, [&gx, &gy], e, r, &young, s, q, &mut s1);
        } else {
            stress_rows::<false>(nu, ebf, [&gx, &gy], e, r, &young, s, q, &mut s1);
        }
        for (k, p) in pts.iter().enumerate() {
            let ex = p[2] + 0.5 * p[0] * p[0] + p[5];
            let ey = p[3] + 0.5 * p[1] * p[1] + p[6];
            let exy_ = p[4] + 0.5 * p[0] * p[1] + p[7];
            let eb = ebf * p[8];
            let sig = nalgebra::Matrix2::new(
                eb * ((1.0 - nu) * ex + nu * (ex + ey)),
                eb * (1.0 - nu) * exy_,
                eb * (1.0 - nu) * exy_,
                eb * ((1.0 - nu) * ey + nu * (ex + ey)),
            );
            let flux = sig * nalgebra::Vector2::new(p[0], p[1]);
            let lam = sig.symmetric_eigenvalues();
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-15 * (1.0 + b.abs());
            assert!(close(sxx[k], sig[(0, 0)]) && close(syy[k], sig[(1, 1)]) && close(sxy[k], sig[(0, 1)]), "{k}");
            assert!(close(qx[k], flux[0]) && close(qy[k], flux[1]), "flux at {k}");
            assert!(close(s1[k], lam[0].abs().max(lam[1].abs())), "σ₁ at {k}: {} vs {lam:?}", s1[k]);
            let strain = (exx[k], eyy[k], exy[k]);
            if store {
                assert!(close(strain.0, ex) && close(strain.1, ey) && close(strain.2, exy_), "strain at {k}");
            } else {
                assert_eq!(strain, (p[2], p[3], p[4]), "a lean kernel leaves sym ∇u in place");
            }
        }
        let (m, sum) = max_and_sum(&s1);
        let exact: f64 = s1.iter().sum();
        assert!(m == s1.iter().fold(0.0, |a: f64, &v| a.max(v)) && (sum - exact).abs() <= 1e-14 * exact);
    }
    // The finite check's sum catches a NaN that the maximum skips.
    let (m, sum) = max_and_sum(&[1.0, f64::NAN, 3.0, 0.5, 0.0, 2.0, 0.1, 0.2, 0.3]);
    assert!(m == 3.0 && sum.is_nan());
}

/// Lean steps advance the spectra exactly as storing steps do and leave
/// the real-space fields alone; the last step of `run`, and `sync_fields`
/// after lean steps, leave every field as storing steps would.
#[test]
fn lean_steps_advance_exactly_as_storing_steps() {
    let uniform = || {
        let p = PlateParams { noise: 1e-3, ..base(48) };
        PlatePipeline::new(&p, ResidualStrainSpec::Equibiaxial { sigma0: 0.1 }, 3).unwrap()
    };
    let scenes: [fn() -> PlatePipeline; 2] = [|| every_term_scene(40, false), uniform];
    for make in scenes {
        // Three copies of one state: storing steps, `run`, lean steps + sync.
        let (mut a, mut b, mut c) = (make(), make(), make());
        let (before, sxx) = (b.state.xi.clone(), b.solver.derived.sxx.clone());
        b.step_spectra().unwrap();
        // (Plain asserts: a failing field comparison would print the grid.)
        assert!(!b.fields_current(), "a lean step leaves the fields behind");
        assert!(b.state.xi == before, "a lean step leaves xi alone");
        assert!(b.solver.derived.sxx == sxx, "a lean step leaves the stress alone");
        assert!(b.state.xi_hat != a.state.xi_hat, "but advances the spectra");
        b.run(5).unwrap();
        assert!(b.fields_current(), "run stores on its last step");
        for _ in 0..6 {
            a.step().unwrap();
            c.step_spectra().unwrap();
        }
        c.sync_fields();
        for (how, o) in [("run", &b), ("sync", &c)] {
            let (sa, so) = (&a.state, &o.state);
            assert!(sa.xi_hat == so.xi_hat && sa.ux_hat == so.ux_hat && sa.uy_hat == so.uy_hat, "{how}: spectra");
            assert!(sa.xi == so.xi, "{how}: deflection");
            let (da, d) = (&a.solver.derived, &o.solver.derived);
            let pairs = [("exx", &da.exx, &d.exx), ("eyy", &da.eyy, &d.eyy), ("exy", &da.exy, &d.exy)];
            let more = [("sxx", &da.sxx, &d.sxx), ("syy", &da.syy, &d.syy), ("sxy", &da.sxy, &d.sxy)];
            for (what, x, y) in pairs.into_iter().chain(more) {
                assert!(x == y, "{how}: {what} differs");
            }
            assert!(!a.solver.needs_lap() || da.lap == d.lap, "{how}: lap differs");
        }
        let (rms, spectral) = (a.state.xi.rms(), a.rms_deflection());
        assert!((rms - spectral).abs() <= 1e-12 * rms && rms > 1e-4, "RMS by Parseval {spectral} ≠ {rms}");
    }
}

#[test]
fn fused_step_equals_reference_for_uniform_film_and_moment_alone() {
    // The two other pass configurations: no optional term, and the growth
    // moment without the bending remainder (Δξ synthesised directly).
    for moment in [false, true] {
        let p = PlateParams { noise: 0.3, ..base(48) };
        let mut s = PlatePipeline::new(&p, ResidualStrainSpec::Equibiaxial { sigma0: 0.1 }, 4).unwrap();
        if moment {
            s.set_growth_moment(Some(mode(48, 2, 3, 1e-2))).unwrap();
        }
        s.run(2).unwrap();
        let m = s.material().clone();
        let mut state = s.state().clone();
        let mut r = reference::ReferenceSolver::new(&p, &m);
        r.refresh(&p, &state, &m);
        for _ in 0..4 {
            s.step().unwrap();
            r.step(&p, &mut state, &m).unwrap();
        }
        let e = rel_diff_c(&s.state().xi_hat, &state.xi_hat)
            .max(rel_diff(&s.solver.derived.sxy.data, &r.derived.sxy.data))
            .max(rel_diff(&s.solver.derived.exy.data, &r.derived.exy.data));
        assert!(e < 1e-12, "moment {moment}: {e:e}");
        if moment {
            assert!(rel_diff(&s.solver.derived.lap.data, &r.derived.lap.data) < 1e-12);
        }
    }
}

/// Fused step against the unfused reference, interleaved in one process
/// (best of 7 batches of 10 steps each): `PLATE_N` (default 256 and 512),
/// the benchmark's compressed disc, uniform film, serial.
#[test]
#[ignore]
fn fused_vs_reference_timing() {
    let sizes: Vec<usize> =
        std::env::var("PLATE_N").ok().and_then(|v| v.parse().ok()).map_or(vec![256, 512], |n| vec![n]);
    for n in sizes {
        let p = PlateParams { n, parallel: Some(false), ..PlateParams::default() };
        let spec = ResidualStrainSpec::Disc { radius: 0.35 * n as f64, edge: 3.0, strain: 0.06 };
        let mut s = PlatePipeline::new(&p, spec, 1).unwrap();
        s.run(5).unwrap();
        let m = s.material().clone();
        let mut state = s.state().clone();
        let mut r = reference::ReferenceSolver::new(&p, &m);
        r.refresh(&p, &state, &m);
        let (mut tf, mut tr) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..7 {
            tf = tf.min(best_ms(1, 10, || s.step().unwrap()));
            tr = tr.min(best_ms(1, 10, || r.step(&p, &mut state, &m).unwrap()));
        }
        println!("n {n}: fused {tf:.3} ms, reference {tr:.3} ms per step (best batch), ratio {:.2}", tr / tf);
    }
}

/// Power `Σ |ξ̂|²` of the modes outside the 2/3-rule box `|k_x|, |k_y| ≤
/// (n−1)/3`, over the total.
fn high_band_fraction(s: &PlatePipeline) -> f64 {
    let n = s.params().n;
    let cut = (n - 1) / 3;
    let (mut hi, mut tot) = (0.0, 0.0);
    for i in 0..=n / 2 {
        for j in 0..n {
            let jj = if j <= n / 2 { j } else { n - j };
            let pw = s.state().xi_hat[i * n + j].norm_sqr();
            tot += pw;
            if i > cut || jj > cut {
                hi += pw;
            }
        }
    }
    hi / tot
}

#[test]
fn dealiasing_removes_the_wrapped_cubic_harmonic() {
    // A stripe m = 13 on a 64 cell (λ = 4.92 dx) under N = 10 N_c (λ_m =
    // 5.05 dx: it grows), at O(h) amplitude. σ·∇ξ holds the third harmonic
    // 3m = 39 > n/2, which the grid wraps to 39 − 64 = −25: without
    // dealiasing mode 25 appears (and, through it, 25 − 13 = 12); with the
    // 2/3 rule (K = 21) it is discarded and every mode but 13 stays empty.
    let n = 64;
    let m = 13;
    let run = |dealias: bool, amp: f64, steps: usize| {
        let p = PlateParams { dealias, dt: 0.5, ..base(n) };
        let sigma0 = 10.0 * p.groups(0.0).n_c / p.thickness;
        let res = ResidualStrain::uniaxial_stress(n, p.dx, sigma0, p.young, p.poisson);
        let mut s = PlatePipeline::new(&p, res, 0).unwrap();
        s.set_deflection(&mode(n, m, 0, amp)).unwrap();
        s.run(steps).unwrap();
        s
    };
    let (off, on) = (run(false, 0.5, 40), run(true, 0.5, 40));
    let a = mode_amp(&off, m, 0);
    assert!(a > 1e3 && off.state().xi.rms() > 0.3, "nonlinear: mode amplitude {a}, rms {}", off.state().xi.rms());
    let (w_off, w_on) = (mode_amp(&off, 25, 0) / a, mode_amp(&on, 25, 0) / mode_amp(&on, m, 0));
    eprintln!("wrapped harmonic 25: {w_off:.3e} off, {w_on:.3e} on");
    eprintln!("band above 2/3 k_max: {:.3e} off, {:.3e} on", high_band_fraction(&off), high_band_fraction(&on));
    assert!(w_off > 1e-6, "the aliased harmonic is there without dealiasing: {w_off:e}");
    assert!(w_on < 1e-14, "and absent with it: {w_on:e}");
    assert!(high_band_fraction(&off) > 1e-11 && high_band_fraction(&on) == 0.0);
    // Every mode of the dealiased run other than m is at round-off.
    let tot: f64 = on.state().xi_hat.iter().map(|c| c.norm_sqr()).sum();
    let km = on.state().xi_hat[m * n].norm_sqr();
    assert!((tot - km) / tot < 1e-24, "other modes: {:e}", (tot - km) / tot);
    // At low amplitude the dealiased run is the same run (retained modes).
    let (lo_off, lo_on) = (run(false, 1e-7, 40), run(true, 1e-7, 40));
    let (x, y) = (mode_amp(&lo_off, m, 0), mode_amp(&lo_on, m, 0));
    assert!(((x - y) / x).abs() < 1e-10, "low amplitude: {x:e} vs {y:e}");
}

#[test]
fn dealiasing_keeps_linear_growth_and_noise_runs_in_the_linear_phase() {
    // The seeded-mode growth rates of `linear_growth_rate_matches_theory`,
    // with the 2/3 rule: identical to round-off (retained modes).
    let p = PlateParams { dt: 0.05, ..base(64) };
    let pd = PlateParams { dealias: true, ..p.clone() };
    let sigma0 = 2.0 * p.groups(0.0).n_c / p.thickness;
    for &(mx, my) in &[(4, 0), (8, 0), (4, 4), (12, 0)] {
        let (a, _, _) = growth_check(&p, sigma0, mx, my, 200);
        let (b, _, _) = growth_check(&pd, sigma0, mx, my, 200);
        assert!(((a - b) / a).abs() < 1e-10, "({mx},{my}): {a:e} vs {b:e}");
    }
    // Noise at 1e-6 through the linear phase: the retained modes agree with
    // the undealiased run, and the removed ones are zero.
    let q = PlateParams { noise: 1e-6, dt: 2.0, ..base(64) };
    let spec = ResidualStrainSpec::Uniaxial { sigma0: 4.0 * q.groups(0.0).n_c };
    let mut a = PlatePipeline::new(&q, spec.clone(), 3).unwrap();
    let mut b = PlatePipeline::new(&PlateParams { dealias: true, ..q.clone() }, spec, 3).unwrap();
    a.run(50).unwrap();
    b.run(50).unwrap();
    let (la, lb) = (a.dominant_wavelength().unwrap(), b.dominant_wavelength().unwrap());
    assert!(((la - lb) / la).abs() < 1e-9, "{la} vs {lb}");
    let n = 64;
    let cut = (n - 1) / 3;
    let mut worst = 0.0f64;
    for i in 0..=cut {
        for j in (0..=cut).chain(n - cut..n) {
            let (x, y) = (a.state().xi_hat[i * n + j], b.state().xi_hat[i * n + j]);
            worst = worst.max((x - y).norm());
        }
    }
    let peak = b.state().xi_hat.iter().fold(0.0f64, |m, c| m.max(c.norm()));
    assert!(worst < 1e-9 * peak, "retained modes differ by {worst:e} (peak {peak:e})");
    assert_eq!(high_band_fraction(&b), 0.0);
}

/// Total energy along `steps` steps of `s`: the largest relative rise of
/// the reported total and of the total without its Gaussian-curvature
/// term, and the final over the initial total.
fn energy_rises(s: &mut PlatePipeline, steps: usize) -> (f64, f64, f64) {
    let e0 = s.energy();
    let (mut e, mut old) = (e0.total(), e0.total() - e0.bend_gauss);
    let (mut rise, mut rise_old) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for _ in 0..steps {
        s.step().unwrap();
        let en = s.energy();
        let (e1, o1) = (en.total(), en.total() - en.bend_gauss);
        rise = rise.max((e1 - e) / e.abs());
        rise_old = rise_old.max((o1 - old) / old.abs());
        (e, old) = (e1, o1);
    }
    (rise, rise_old, e / e0.total())
}

#[test]
fn energy_with_the_gaussian_term_decreases_for_a_variable_modulus() {
    // Variable D: soft corona around a hard core, and a disc whose film is
    // outside_ratio softer outside (the coupled scene's footprint). The
    // reported energy (Kirchhoff bending with its Gaussian-curvature term,
    // the functional whose variation the scheme's operator −∂_αβ M is)
    // must fall at every step of a small dt. (Without the term it falls
    // too in these scenes, the term's rate being small against the
    // dissipation; the gradient test below tells the two apart.)
    let n = 64;
    let corona = FilmLayout::Corona { core_radius: 10.0, radius: 24.0, edge: 3.0, corona_ratio: 0.1 };
    let disc = FilmLayout::Disc { radius: 24.0, edge: 3.0 };
    for (name, layout, res) in [
        ("corona", corona, ResidualStrain::ring(n, 1.0, 12.0, 24.0, 3.0, 0.1)),
        ("disc", disc, ResidualStrain::disc(n, 1.0, 24.0, 3.0, 0.1)),
    ] {
        let p = PlateParams { noise: 1e-2, dt: 0.25, layout, ..base(n) };
        let mut s = PlatePipeline::new(&p, res, 4).unwrap();
        assert!(s.stages().contains(&Stage::BendingRemainder));
        let (rise, rise_old, ratio) = energy_rises(&mut s, 400);
        eprintln!("{name}: largest relative rise {rise:.3e} (without the Gaussian term {rise_old:.3e}), E/E0 {ratio}");
        assert!(rise <= 1e-12, "{name}: the energy rose by {rise:e} (relative)");
        assert!(ratio < 0.99, "{name}: wrinkling releases energy, E/E0 = {ratio}");
    }
}

#[test]
fn exponential_stepper_is_exact_for_the_linearised_problem() {
    // Seeded modes under a uniform uniaxial load N = 2 N_c at dt = 2 (the
    // IMEX step's rate is off by 6% there, see docs/accuracy.md): ETD1
    // about σ̄ reproduces the Huang–Hong–Suo rate to round-off.
    let p = PlateParams { dt: 2.0, stepper: Stepper::Exponential, ..base(64) };
    let sigma0 = 2.0 * p.groups(0.0).n_c / p.thickness;
    for &(mx, my) in &[(4, 0), (6, 0), (8, 0), (4, 4), (12, 0)] {
        let (meas, theory, _) = growth_check(&p, sigma0, mx, my, 20);
        let (imex, _, _) = growth_check(&PlateParams { stepper: Stepper::Imex, ..p.clone() }, sigma0, mx, my, 20);
        let rel = ((meas - theory) / theory).abs();
        eprintln!("({mx},{my}): exponential {meas:.6e}, IMEX {imex:.6e}, theory {theory:.6e}");
        assert!(rel < 1e-7, "mode ({mx},{my}): measured {meas:.9e}, theory {theory:.9e}, rel {rel:.3e}");
    }
}

#[test]
fn exponential_stepper_selects_lambda_m_at_dt_2() {
    // Equibiaxial N = 10 N_c (λ_m = 5.05 dx), white noise 1e-6, dt = 2,
    // through the linear phase (RMS still ≪ h): the dominant wavelength of
    // the spectrum is λ_m within 3% with the exponential stepper, while
    // the IMEX step's amplification peaks at 6.2 dx.
    let mut got = Vec::new();
    for stepper in [Stepper::Imex, Stepper::Exponential] {
        let p = PlateParams { noise: 1e-6, dt: 2.0, stepper, ..base(128) };
        let g = p.groups(10.0 * p.groups(0.0).n_c);
        let mut s =
            PlatePipeline::new(&p, ResidualStrainSpec::Equibiaxial { sigma0: g.load / p.thickness }, 5).unwrap();
        run_to(&mut s, 50.0);
        let rms = s.state().xi.rms();
        assert!(rms > 1e-5 && rms < 2e-2, "{stepper:?}: grown 10× and still linear, rms {rms:e}");
        let l = s.dominant_wavelength().unwrap();
        eprintln!("{stepper:?}: onset λ {l:.3} dx vs λ_m {:.3} dx (rms {rms:.2e})", g.lambda_m_dx);
        got.push(((l - g.lambda_m_dx) / g.lambda_m_dx).abs());
    }
    assert!(got[1] < 0.03, "exponential: onset λ off by {:.1}%", 100.0 * got[1]);
    assert!(got[0] > 0.1, "IMEX: the bias this stepper removes, {:.1}%", 100.0 * got[0]);
}

#[test]
fn exponential_stepper_stays_bounded_through_saturation() {
    // Uniaxial and equibiaxial 4 N_c at dt = 2 into the nonlinear regime
    // (t = 3000): finite, O(h) amplitude, stripes at λ within 5% of the
    // IMEX run's.
    for equi in [false, true] {
        let p = PlateParams { noise: 1e-3, dt: 2.0, stepper: Stepper::Exponential, ..base(64) };
        let sigma0 = 4.0 * p.groups(0.0).n_c;
        let spec =
            if equi { ResidualStrainSpec::Equibiaxial { sigma0 } } else { ResidualStrainSpec::Uniaxial { sigma0 } };
        let mut a = PlatePipeline::new(&p, spec.clone(), 5).unwrap();
        let mut b = PlatePipeline::new(&PlateParams { stepper: Stepper::Imex, ..p.clone() }, spec, 5).unwrap();
        run_to(&mut a, 3000.0);
        run_to(&mut b, 3000.0);
        let (lo, hi) = a.state().xi.min_max();
        let (la, lb) = (a.dominant_wavelength().unwrap(), b.dominant_wavelength().unwrap());
        eprintln!("equi {equi}: range {:.3}, λ {la:.2} (IMEX {lb:.2})", hi - lo);
        assert!(hi - lo > 0.5 && hi - lo < 10.0, "equi {equi}: range {}", hi - lo);
        assert!(((la - lb) / lb).abs() < 0.05, "equi {equi}: λ {la} vs IMEX {lb}");
    }
}

#[test]
fn reported_energy_is_the_functional_whose_gradient_the_step_follows() {
    // The step is the gradient flow ξ_t = −c δU/δξ: one step of a tiny dt
    // from an O(h) random deflection of a soft corona (variable D) gives δU/δξ = −(ξ' − ξ)/(c dt) to
    // O(dt). The reported energy's derivative along random directions η,
    // (U(ξ + εη) − U(ξ − εη))/2ε, must equal Σ δU/δξ η dx²: with the
    // Gaussian-curvature term it does to 1e-4; without it (the energy
    // reported before) it misses by percents.
    use rand::{Rng, SeedableRng};
    let n = 64;
    let corona = FilmLayout::Corona { core_radius: 10.0, radius: 24.0, edge: 3.0, corona_ratio: 0.1 };
    let res = ResidualStrain::ring(n, 1.0, 12.0, 24.0, 3.0, 0.25);
    let p = PlateParams { noise: 1e-2, dt: 1.0, layout: corona, ..base(n) };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(8);
    // An O(h) random deflection: the stress coupling is nonlinear.
    let xi = Field2::from_fn(n, n, 1.0, |_, _| rng.random_range(-0.5..0.5));
    let q = PlateParams { dt: 1e-7, ..p.clone() };
    let fresh = |x: &Field2| {
        let mut s = PlatePipeline::new(&q, res.clone(), 0).unwrap();
        s.set_deflection(x).unwrap();
        s
    };
    let mut b = fresh(&xi);
    b.step().unwrap();
    let grad: Vec<f64> =
        b.state().xi.data.iter().zip(&xi.data).map(|(x1, x0)| -(x1 - x0) / (q.dt * q.mobility_xi())).collect();
    let eps = 1e-5;
    let (mut worst, mut worst_old) = (0.0f64, 0.0f64);
    for _ in 0..4 {
        let eta: Vec<f64> = (0..n * n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let shifted = |sign: f64| Field2 {
            data: xi.data.iter().zip(&eta).map(|(x, e)| x + sign * eps * e).collect(),
            ..xi.clone()
        };
        let (ep, em) = (fresh(&shifted(1.0)).energy(), fresh(&shifted(-1.0)).energy());
        let want: f64 = grad.iter().zip(&eta).map(|(g, e)| g * e).sum::<f64>() * p.dx * p.dx;
        let d = (ep.total() - em.total()) / (2.0 * eps);
        let d_old = (ep.total() - ep.bend_gauss - em.total() + em.bend_gauss) / (2.0 * eps);
        eprintln!("directional derivative {d:.6e}, without the Gaussian term {d_old:.6e}, from the step {want:.6e}");
        worst = worst.max(((d - want) / want).abs());
        worst_old = worst_old.max(((d_old - want) / want).abs());
    }
    assert!(worst < 1e-4, "the reported energy's gradient is not the step's: {worst:e}");
    assert!(worst_old > 1e-2, "the Gaussian term matters here: {worst_old:e}");
}
