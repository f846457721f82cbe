//! The coupled Fig. 9 scene (paper §3.3): the automaton's residual strain
//! (growth vector carried by the cells, see the preset) compresses the
//! film and wrinkles it radially, with more wrinkles on larger circles.
//! Uses the bundled `wrinkles_growth` preset at its own length (4000 plate
//! steps, 40 automaton steps, ~14 s).

use biofilm::models::plate::PlateModel;
use biofilm::preset;
use biofilm::sim::Model;
use serde_json::Value;

fn run(sets: &[&str]) -> PlateModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = preset::load("wrinkles_growth", &sets).expect("wrinkles_growth preset");
    let mut m = PlateModel::build(&s).expect("building the coupled scene");
    for k in 0..s.preset.steps {
        m.step().unwrap_or_else(|e| panic!("step {k}: {e}"));
    }
    m
}

fn num(m: &serde_json::Map<String, Value>, key: &str) -> f64 {
    m.get(key).and_then(Value::as_f64).unwrap_or_else(|| panic!("summary key {key}: {:?}", m.get(key)))
}

#[test]
fn the_colony_compresses_and_wrinkles_the_film_radially_and_the_wrinkles_branch() {
    let mut m = run(&[]);
    let s = m.summary();
    // Per-cell growth vector, differenced within the colony: ε⁰_xx < 0
    // everywhere on the footprint (per tile it reaches +0.74 at the front).
    let eps = s["cells_eps0_xx_range"].as_array().expect("[min, max]");
    let (lo, hi) = (eps[0].as_f64().unwrap(), eps[1].as_f64().unwrap());
    println!("ε⁰_xx in [{lo:.4}, {hi:.4}]");
    assert!(lo < -0.01 && hi < 0.0, "ε⁰_xx in [{lo}, {hi}]: not compressive everywhere");
    let lambda_c = m.plate.groups().lambda_c_dx;
    let (range, wavelength) = (num(&s, "height_range"), num(&s, "dominant_wavelength"));
    println!(
        "height range {range:.3} dx, λ {wavelength:.2} dx (λ_c {lambda_c:.2}), radius {:.1} dx",
        num(&s, "colony_radius")
    );
    // From white noise of RMS 1e-3 to wrinkles of order 1 dx.
    assert!(range > 1.0, "height range {range} dx: the film did not wrinkle");
    // The film's own wavelength, not the tile or grid scale.
    assert!((wavelength / lambda_c - 1.0).abs() < 0.2, "λ = {wavelength} dx against λ_c = {lambda_c} dx");
    // Counted on circles r = R/8 … R; the outer two cut the ragged edge.
    let counts: Vec<f64> = s["radial_wrinkles_by_radius"]
        .as_array()
        .expect("a list of [radius, count]")
        .iter()
        .map(|p| p[1].as_f64().expect("a count"))
        .collect();
    println!("radial wrinkle counts {counts:?}");
    assert_eq!(counts.len(), 8);
    assert!(counts[5] >= 2.0 * counts[1] && counts[4] > counts[1], "no branching: {counts:?}");
}

#[test]
fn without_the_automatons_strain_the_film_stays_flat() {
    // The control: the same colony, footprint and film with ε⁰ scaled to 0.
    let mut m = run(&["coupling.strain_scale=0.0"]);
    let range = num(&m.summary(), "height_range");
    assert!(range < 0.05, "height range {range} dx with no residual strain");
}

/// Fig. 9 at the paper's scale (`wrinkles_growth_fig9`, 512², ~4.5 min on
/// two cores, so not in the suite: `cargo test --release --test wrinkles --
/// --ignored`; the numbers are in docs/results.md). A round colony of
/// radius ≥ 150 dx whose outer half wrinkles radially, with the wrinkles
/// counted on circles approaching 2πr/λ from the centre outwards.
#[test]
#[ignore]
fn at_the_papers_scale_a_round_colony_wrinkles_radially_and_branches() {
    let s = preset::load("wrinkles_growth_fig9", &[]).expect("wrinkles_growth_fig9 preset");
    let mut m = PlateModel::build(&s).expect("building the Fig. 9 scene");
    for k in 0..s.preset.steps {
        m.step().unwrap_or_else(|e| panic!("step {k}: {e}"));
    }
    let s = m.summary();
    let (radius, aniso) = (num(&s, "colony_radius"), num(&s, "cells_colony_anisotropy"));
    println!("radius {radius:.1} dx, anisotropy {aniso:.4}");
    assert!(radius >= 150.0, "colony radius {radius} dx");
    assert!(aniso <= 0.03, "colony_anisotropy {aniso}: not round");
    let (outer, inner) = (num(&s, "radial_order_outer"), num(&s, "radial_order_inner"));
    println!("R outer {outer:.3}, inner {inner:.3}");
    assert!(outer >= 0.5, "R over R/2 … R = {outer}: not radial");
    // Crossings over 2πr/λ on circles R/8 … 7R/8 rise towards 1.
    let lambda = num(&s, "dominant_wavelength");
    let fill: Vec<f64> = s["radial_wrinkles_by_radius"]
        .as_array()
        .expect("a list of [radius, count]")
        .iter()
        .take(7)
        .map(|p| p[1].as_f64().unwrap() / (std::f64::consts::TAU * p[0].as_f64().unwrap() / lambda))
        .collect();
    println!("count / (2πr/λ) {fill:?}");
    assert!(fill[0] < 0.7 && fill[3] > 0.85 && fill[6] > 0.85, "{fill:?}");
    assert!(fill.windows(2).take(3).all(|w| w[1] > w[0]), "no rise from the centre: {fill:?}");
}
