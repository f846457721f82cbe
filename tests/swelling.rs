//! The `poroelastic` presets (docs/poroelastic.md): a disc that takes up
//! water from the agar swells to the equilibrium of its laws and wrinkles,
//! and does neither without intake; a matrix-rich ring swells, softens and
//! wrinkles radially around a flat core. 2000 plate steps each (the
//! swelling is over by t ≈ 1000), ~4 s a run.

use biofilm::models::plate::PlateModel;
use biofilm::preset;
use biofilm::sim::Model;
use serde_json::Value;

fn run(name: &str, sets: &[&str], steps: u64) -> PlateModel {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = preset::load(name, &sets).expect("bundled preset");
    let mut m = PlateModel::build(&s).expect("building the scene");
    for k in 0..steps {
        m.step().unwrap_or_else(|e| panic!("step {k}: {e}"));
    }
    m
}

fn num(m: &serde_json::Map<String, Value>, key: &str) -> f64 {
    m.get(key).and_then(Value::as_f64).unwrap_or_else(|| panic!("summary key {key}: {:?}", m.get(key)))
}

#[test]
fn a_disc_swells_to_its_equilibrium_and_wrinkles_only_with_intake() {
    let mut wet = run("swelling_disc", &[], 2000);
    let g = wet.plate.poro().unwrap().params.groups(wet.plate.params(), 2.0);
    let s = wet.summary();
    let (hc, phi) = (num(&s, "poro_height_center"), num(&s, "poro_center_liquid_fraction"));
    println!(
        "with intake: h_c = {hc:.4} (equilibrium {:.4}), φ_c = {phi:.5} (φ_eq {:.5}), height range {:.3} dx, \
         spread radius {:.3} dx, intake {:.1}",
        1.0 + g.swelling_thickness,
        g.phi_eq,
        num(&s, "height_range"),
        num(&s, "poro_spread_radius"),
        num(&s, "poro_intake_volume")
    );
    // 18 intake times: at the equilibrium ψ(φ) = ψ_a of the laws.
    assert!((phi - g.phi_eq).abs() < 1e-4, "φ = {phi} vs {}", g.phi_eq);
    assert!((hc - 1.0 - g.swelling_thickness).abs() < 1e-3, "h = {hc}");
    // The swelling strain (−0.10) wrinkles the film: from noise of 1e-3 to
    // wrinkles of order 1 dx.
    assert!(num(&s, "height_range") > 1.0, "height range {} dx", num(&s, "height_range"));
    let f = &wet.plate.poro().unwrap().film;
    let gain = f.totals().1 - f.law.phi0 / (1.0 - f.law.phi0) * f.totals().0;
    assert!((gain - f.intake_volume).abs() < 1e-9 * f.intake_volume, "budget: {gain} vs {}", f.intake_volume);

    let mut dry = run("swelling_disc", &["poro.agar_conductance=0"], 2000);
    let s = dry.summary();
    println!(
        "without: h_c = {:.4}, height range {:.3e} dx, spread radius {:.3} dx",
        num(&s, "poro_height_center"),
        num(&s, "height_range"),
        num(&s, "poro_spread_radius")
    );
    assert!((num(&s, "poro_height_center") - 1.0).abs() < 0.01);
    assert!(num(&s, "height_range") < 0.05, "wrinkles without intake: {}", num(&s, "height_range"));
    assert_eq!(num(&s, "poro_intake_volume"), 0.0);
    let f = &dry.plate.poro().unwrap().film;
    let v0 = f.law.phi0 / (1.0 - f.law.phi0) * f.totals().0;
    assert!((f.totals().1 - v0).abs() < 1e-10 * v0, "liquid volume {} vs {v0}", f.totals().1);
}

#[test]
fn a_matrix_rich_ring_swells_softens_and_wrinkles_radially_around_a_flat_core() {
    let mut m = run("swelling_corona", &[], 2000);
    let s = m.summary();
    let (core, ring) = (num(&s, "poro_core_rms_height"), num(&s, "poro_ring_rms_height"));
    let counts: Vec<[f64; 2]> = s["radial_wrinkles_by_radius"]
        .as_array()
        .expect("a list of [radius, count]")
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect();
    let p = m.plate.poro().unwrap();
    let n = m.plate.params().n;
    let at = |r: usize| (n / 2) * n + n / 2 + r;
    let (phi_core, phi_ring) = (p.film.phi(at(5)), p.film.phi(at(35)));
    let e_ring = m.plate.material().young.data[at(35)];
    println!(
        "RMS height core {core:.4} dx, ring {ring:.4} dx; φ core {phi_core:.4}, ring {phi_ring:.4}; \
         E ring {e_ring:.3}; radial wrinkles {counts:?}"
    );
    assert!(core < 0.1 * ring && ring > 0.3, "core {core}, ring {ring}");
    let g = p.params.groups(m.plate.params(), 2.0);
    assert!((phi_ring - g.phi_eq).abs() < 1e-3 && (phi_core - p.params.phi0).abs() < 5e-3);
    assert!((e_ring - g.modulus_factor).abs() < 0.02, "ring modulus {e_ring} vs {}", g.modulus_factor);
    // Radial wrinkles in the ring (r = 28…45): many crossings on each circle.
    for [r, c] in counts.iter().filter(|[r, _]| *r > 27.0) {
        assert!(*c >= 10.0, "{c} wrinkles on r = {r}: {counts:?}");
    }
}

/// The coupled scene (`swelling_colony`: automaton + film + water): the
/// colony's footprint lays down material that takes up water, and the water
/// budget closes: the change of liquid + solid volume equals the intake
/// plus the material laid down, to 1e-10 of the total.
#[test]
fn a_growing_colony_takes_up_water_and_its_budget_closes() {
    let mut m = run("swelling_colony", &[], 0);
    let s0 = m.summary();
    for k in 0..400 {
        m.step().unwrap_or_else(|e| panic!("step {k}: {e}"));
    }
    let s1 = m.summary();
    let total = |s: &serde_json::Map<String, Value>| num(s, "poro_liquid_volume") + num(s, "poro_solid_volume");
    let grown = num(&s1, "poro_grown_volume") - num(&s0, "poro_grown_volume");
    let intake = num(&s1, "poro_intake_volume") - num(&s0, "poro_intake_volume");
    let gap = total(&s1) - total(&s0) - grown - intake;
    println!("volume {:.3} → {:.3}, intake {intake:.3}, laid down {grown:.3}", total(&s0), total(&s1));
    assert!(grown > 1.0, "the colony grew: {grown}");
    assert!(intake > 10.0, "the colony took up water: {intake}");
    assert!(gap.abs() < 1e-10 * total(&s1), "budget off by {gap:e}");
    assert!(num(&s1, "colony_radius") > num(&s0, "colony_radius"), "the colony spread");
}

/// Free when off: `swelling_disc` with its `[poro]` table but the effect
/// not listed builds the film's stages only and reports no water. (That
/// the film scenes' numbers are unchanged by the effect's code was checked
/// once, bit for bit, against the code before it: docs/poroelastic.md.)
#[test]
fn without_the_effect_the_poro_table_builds_nothing() {
    let mut m = run("swelling_disc", &["effects=[]"], 20);
    let stages = m.stages();
    assert!(stages.iter().all(|s| !s.contains("poro")), "{stages:?}");
    let s = m.summary();
    assert!(s.keys().all(|k| !k.starts_with("poro_")), "{:?}", s.keys().collect::<Vec<_>>());
    assert!(m.plate.poro().is_none());
}
