//! Orientation order and thresholded wrinkle counts on synthetic patterns
//! (`metrics::radial_order`, `metrics::wrinkle_count_above`,
//! `metrics::normalised_wrinkles`).

use super::metrics::{count_threshold, normalised_wrinkles, radial_order, wrinkle_count, wrinkle_count_above};
use super::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

const N: usize = 256;
const C: f64 = 128.0;

/// `f(r, θ)` on an N² grid of spacing 1 around (C, C).
fn polar(f: impl Fn(f64, f64) -> f64) -> Field2 {
    Field2::from_fn(N, N, 1.0, |i, j| {
        let (x, y) = (i as f64 - C, j as f64 - C);
        f((x * x + y * y).sqrt(), y.atan2(x))
    })
}

/// A smooth step from 0 at `a` to 1 at `b`.
fn smoothstep(a: f64, b: f64, r: f64) -> f64 {
    let t = ((r - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// `cos(mθ)` with an envelope rising over 10–25 (where the arc wavelength
/// reaches a few grid spacings) and falling over 95–115.
fn radial(m: f64) -> Field2 {
    polar(|r, t| (m * t).cos() * smoothstep(10.0, 25.0, r) * (1.0 - smoothstep(95.0, 115.0, r)))
}

/// An isotropic random field: `waves` plane waves of wavenumber `k0`,
/// random directions and phases, unit RMS.
fn isotropic(k0: f64, waves: usize, seed: u64) -> Field2 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let w: Vec<(f64, f64, f64)> = (0..waves)
        .map(|_| {
            let phi = rng.random::<f64>() * TAU;
            (k0 * phi.cos(), k0 * phi.sin(), rng.random::<f64>() * TAU)
        })
        .collect();
    let a = (2.0 / waves as f64).sqrt();
    Field2::from_fn(N, N, 1.0, |i, j| {
        let (x, y) = (i as f64 - C, j as f64 - C);
        w.iter().map(|(kx, ky, p)| a * (kx * x + ky * y + p).cos()).sum()
    })
}

#[test]
fn orientation_order_is_plus_one_for_radial_wrinkles_minus_one_for_rings_zero_for_a_labyrinth() {
    for m in [24.0, 60.0] {
        let xi = radial(m);
        for (a, b) in [(0.0, 50.0), (50.0, 100.0)] {
            let r = radial_order(&xi, (C, C), a, b);
            assert!(r > 0.9, "radial m = {m}, annulus {a}–{b}: R = {r}");
        }
    }
    for lambda in [8.0, 20.0] {
        let k = TAU / lambda;
        let xi = polar(|r, _| (k * r).cos());
        for (a, b) in [(0.0, 50.0), (50.0, 100.0)] {
            let r = radial_order(&xi, (C, C), a, b);
            assert!(r < -0.9, "rings λ = {lambda}, annulus {a}–{b}: R = {r}");
        }
    }
    for seed in [1, 2, 3] {
        let xi = isotropic(TAU / 8.0, 400, seed);
        for (a, b) in [(0.0, 50.0), (50.0, 100.0)] {
            let r = radial_order(&xi, (C, C), a, b);
            assert!(r.abs() < 0.1, "isotropic, seed {seed}, annulus {a}–{b}: R = {r}");
        }
    }
    // A flat field has no orientation.
    assert_eq!(radial_order(&Field2::zeros(N, N, 1.0), (C, C), 0.0, 50.0), 0.0);
}

#[test]
fn thresholded_counts_find_the_wrinkles_and_ignore_small_noise() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    // Radial wrinkles cos⁵(20θ) (flat where they cross zero) with noise of
    // amplitude 0.05: the raw count sees the noise's crossings around each
    // flat zero, the thresholded count only the 20 wrinkles.
    let mut xi =
        polar(|r, t| (20.0 * t).cos().powi(5) * smoothstep(10.0, 25.0, r) * (1.0 - smoothstep(95.0, 115.0, r)));
    xi.data.iter_mut().for_each(|v| *v += 0.05 * (2.0 * rng.random::<f64>() - 1.0));
    let a = count_threshold(&xi, 1.0);
    for r in [40.0, 60.0, 80.0] {
        assert_eq!(wrinkle_count_above(&xi, (C, C), r, a), 20.0, "radius {r}");
        assert!(wrinkle_count(&xi, (C, C), r) > 25.0, "raw count at {r}: {}", wrinkle_count(&xi, (C, C), r));
    }
    // White noise below the absolute floor (0.01 h, h = 1): no wrinkles,
    // where the raw count finds hundreds.
    let noise = Field2::from_fn(N, N, 1.0, |_, _| 0.004 * (2.0 * rng.random::<f64>() - 1.0));
    let a = count_threshold(&noise, 1.0);
    assert_eq!(a, 0.01);
    for r in [20.0, 50.0, 90.0] {
        assert_eq!(wrinkle_count_above(&noise, (C, C), r, a), 0.0, "noise at radius {r}");
        assert!(wrinkle_count(&noise, (C, C), r) > 20.0);
    }
    assert_eq!(normalised_wrinkles(&noise, (C, C), 50.0, 100.0, 0.5, a), 0.0);
}

#[test]
fn normalised_counts_are_one_for_radial_wrinkles_zero_for_rings_and_near_one_over_root_two_for_a_labyrinth() {
    // Radial wrinkles: on the circle where the arc wavelength 2πr/m is the
    // wavelength 2π/k, exactly one wrinkle per wavelength.
    let (m, k) = (40.0, TAU / 12.0);
    let xi = radial(m);
    let a = count_threshold(&xi, 1.0);
    let r = m / k;
    assert_eq!(wrinkle_count_above(&xi, (C, C), r, a) / (r * k), 1.0);
    // Rings: no sign change around any circle.
    let rings = polar(|r, _| (k * r).cos());
    let a = count_threshold(&rings, 1.0);
    assert_eq!(normalised_wrinkles(&rings, (C, C), 50.0, 100.0, k, a), 0.0);
    assert_eq!(normalised_wrinkles(&rings, (C, C), 0.0, 50.0, k, a), 0.0);
    // An isotropic field: Rice's rate 1/√2, less the crossings whose lobes
    // stay below the threshold.
    let mut v = Vec::new();
    for seed in [1, 2, 3] {
        let xi = isotropic(k, 200, seed);
        let a = count_threshold(&xi, 1.0);
        v.push(normalised_wrinkles(&xi, (C, C), 50.0, 100.0, k, a));
    }
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    eprintln!("isotropic normalised counts {v:?}");
    assert!(mean > 0.55 && mean < 1.0 / 2f64.sqrt() + 0.05, "isotropic: {v:?} (1/√2 = {})", 1.0 / 2f64.sqrt());
}

#[test]
fn plate_metrics_report_the_orientation_order_of_a_seeded_pattern() {
    // A disc film of radius 100 with radial wrinkles set as its deflection.
    let p =
        PlateParams { n: N, dx: 1.0, layout: FilmLayout::Disc { radius: 100.0, edge: 3.0 }, ..PlateParams::default() };
    let mut s = PlatePipeline::new(&p, ResidualStrain::disc(N, 1.0, 100.0, 3.0, 0.1), 1).unwrap();
    s.set_deflection(&radial(40.0)).unwrap();
    let m = s.metrics();
    let get = |k: &str| m.iter().find(|x| x.0 == k).map(|x| x.1).unwrap_or(f64::NAN);
    assert!(get("radial_order_inner") > 0.9 && get("radial_order_outer") > 0.9, "{m:?}");
    let (wi, wo) = (get("wrinkles_norm_inner"), get("wrinkles_norm_outer"));
    assert!(wi > 0.0 && wo > 0.0 && wi.is_finite() && wo.is_finite(), "{wi} {wo}");
    // Rings instead.
    s.set_deflection(&polar(|r, _| (TAU * r / 12.0).cos())).unwrap();
    let m = s.metrics();
    let get = |k: &str| m.iter().find(|x| x.0 == k).map(|x| x.1).unwrap_or(f64::NAN);
    assert!(get("radial_order_inner") < -0.9 && get("radial_order_outer") < -0.9, "{m:?}");
    assert_eq!(get("wrinkles_norm_outer"), 0.0);
}

#[test]
fn orientation_profile_finds_where_rings_give_way_to_radial_wrinkles() {
    // Rings inside r = 50, radial wrinkles from r = 56, on a film whose
    // layout disc (radius 60) is not the pattern radius set after (100).
    let p =
        PlateParams { n: N, dx: 1.0, layout: FilmLayout::Disc { radius: 60.0, edge: 3.0 }, ..PlateParams::default() };
    let mut s = PlatePipeline::new(&p, ResidualStrain::disc(N, 1.0, 60.0, 3.0, 0.1), 1).unwrap();
    let blend = |r: f64| smoothstep(50.0, 56.0, r);
    s.set_deflection(&polar(|r, t| {
        let w = blend(r);
        (1.0 - w) * (TAU * r / 12.0).cos() + w * (52.0 * t).cos() * (1.0 - smoothstep(105.0, 115.0, r))
    }))
    .unwrap();
    s.set_pattern_radius(100.0);
    assert_eq!(s.pattern_radius(), 100.0);
    s.set_pattern_radius(f64::NAN);
    assert_eq!(s.pattern_radius(), 100.0, "a non-finite radius is ignored");
    let prof = s.orientation_profile(4);
    eprintln!("profile {prof:?}");
    let mids: Vec<f64> = prof.iter().map(|a| a[0]).collect();
    assert_eq!(mids, [12.5, 37.5, 62.5, 87.5]);
    // Rings, rings, radial (the blend band inside), radial.
    assert!(prof[0][1] < -0.9 && prof[1][1] < -0.9, "{prof:?}");
    assert!(prof[2][1] > 0.5 && prof[3][1] > 0.9, "{prof:?}");
    // Counted wrinkles: none on rings, 52 per circle (normalised ≈ 1 at
    // the dominant k) on the radial ones.
    assert_eq!(prof[1][2], 0.0, "{prof:?}");
    assert!(prof[3][2] > 0.9 && prof[3][2] < 1.3, "{prof:?}");
}
