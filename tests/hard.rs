//! The hard cases of `presets/hard/` , each run short through
//! the binary (`--headless --steps N --summary --csv`), asserting that the
//! run stays healthy — exit code 0, no divergence, constraint residual
//! within tolerance, energy bounded — and that the physically expected
//! outcome stated at the top of each preset file is what comes out.
//! Then the signal tests: a running simulation interrupted with SIGINT or
//! SIGTERM keeps a decodable recording and writes its summary.
//!
//! The full-length runs are in `benches/hard.rs`.

use biofilm::viz::decode::read_rrd;
use serde_json::Value;
use std::collections::HashMap;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Command, Stdio};

/// Projection tolerance of the bundled rods (`rod.projection_tol` = 1e-10 on
/// max |C_i|/|e_i|), with a factor 10 of slack for the final iterate.
const RESIDUAL_TOL: f64 = 1e-9;

fn biofilm() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_biofilm"));
    c.env("PATH", "/nonexistent") // never spawn a viewer from a test
        .env("XDG_CACHE_HOME", std::env::temp_dir().join("biofilm-test-cache"));
    c
}

/// A finished run: its summary and the metrics of every logged frame.
struct Run {
    s: Value,
    frames: Vec<HashMap<String, f64>>,
}

impl Run {
    fn num(&self, key: &str) -> f64 {
        self.s[key].as_f64().unwrap_or_else(|| panic!("summary key {key} is not a number: {}", self.s[key]))
    }

    /// The column `key` of the per-frame metrics.
    fn series(&self, key: &str) -> Vec<f64> {
        self.frames.iter().map(|f| *f.get(key).unwrap_or_else(|| panic!("no column {key}"))).collect()
    }
}

fn read_csv(path: &Path) -> Vec<HashMap<String, f64>> {
    let text = std::fs::read_to_string(path).expect("reading the csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("csv header").split(',').collect();
    lines
        .map(|l| header.iter().zip(l.split(',')).map(|(k, v)| (k.to_string(), v.parse().unwrap_or(f64::NAN))).collect())
        .collect()
}

/// Runs `hard/<preset>` headless for `steps` steps (the preset's own count
/// when `None`) with a frame every `log_every` steps, and checks the common
/// health conditions: exit code 0, no divergence, no interruption, no panic.
fn run(preset: &str, steps: Option<u64>, log_every: u64, sets: &[&str]) -> Run {
    let d = tempfile::tempdir().unwrap();
    let (summary, csv) = (d.path().join("s.json"), d.path().join("m.csv"));
    let mut c = biofilm();
    c.args(["run", &format!("hard/{preset}"), "--headless", "--backpressure", "block"]);
    c.arg("--summary").arg(&summary).arg("--csv").arg(&csv).args(["--log-every", &log_every.to_string()]);
    if let Some(n) = steps {
        c.args(["--steps", &n.to_string()]);
    }
    for s in sets {
        c.args(["--set", s]);
    }
    let o = c.output().expect("running biofilm");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "hard/{preset}: {err}");
    assert!(!err.contains("panicked"), "hard/{preset}: {err}");
    let s: Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["diverged"], false, "hard/{preset}: {}", s["divergence"]);
    assert_eq!(s["interrupted"], false, "hard/{preset}");
    if let Some(n) = steps {
        assert_eq!(s["steps"], n, "hard/{preset}");
    }
    let r = Run { s, frames: read_csv(&csv) };
    assert!(r.frames.len() >= 2, "hard/{preset}: {} frames", r.frames.len());
    r
}

/// Rod health: the inextensibility residual stayed within tolerance at
/// every step, and no metric of any frame is NaN or infinite (except the
/// helix pitch, infinite while the filament has no turns).
fn rod_healthy(r: &Run, preset: &str) {
    let res = r.num("max_constraint_residual");
    assert!(res <= RESIDUAL_TOL, "hard/{preset}: max constraint residual {res:e}");
    for (k, f) in r.frames.iter().enumerate() {
        for (name, v) in f {
            let straight = name == "pitch" && *v == f64::INFINITY;
            assert!(v.is_finite() || straight, "hard/{preset}: frame {k}: {name} = {v}");
        }
    }
}

#[test]
fn stiff_rod_settles_to_the_linear_beam_deflection() {
    // α = 1000, L = 10, P = 0.3: δ = P L³/(3α) = 0.1. Damped at rate 1
    // (≈ 2ω₁): after 25 time units the transient has decayed by e^-12.
    // The discrete clamp is second-order accurate (Δ = 0.2): 1% is ample.
    let r = run("stiff_rod", Some(25_000), 1000, &[]);
    rod_healthy(&r, "stiff_rod");
    let (p, l, alpha) = (0.3, 10.0, 1000.0);
    let delta = p * l * l * l / (3.0 * alpha);
    let tip = r.num("tip_displacement");
    assert!((tip - delta).abs() < 0.01 * delta, "tip deflection {tip} vs P L^3/(3 alpha) = {delta}");
    // At rest under a dead load: bending energy P δ/2, load potential −P δ.
    let e = r.num("energy_total");
    assert!((e + 0.5 * p * delta).abs() < 0.03 * 0.5 * p * delta, "total energy {e} vs -P delta/2");
    assert!(r.num("energy_kinetic") < 1e-6 * p * delta, "still moving: {}", r.num("energy_kinetic"));
    // Energy bounded: never above its initial value 0 (damping, dead load).
    let emax = r.series("energy_total").into_iter().fold(f64::NEG_INFINITY, f64::max);
    assert!(emax <= 1e-12, "energy rose to {emax}");
}

/// A thread in the strong corner flow: it must not reach the opposite
/// corner, stay in the channel and align with the local flow.
fn aligns_with_the_flow(preset: &str, max_angle: f64) -> Run {
    // The full 40 time units (about 1 s): the thread turns from 120° to the
    // outlet axis over ~20 time units (four transits of its length).
    let r = run(preset, None, 1000, &[]);
    rod_healthy(&r, preset);
    assert_eq!(r.s["reached_opposite_corner"], false, "hard/{preset}");
    let angle = r.num("mean_angle_to_flow_deg");
    assert!(angle < max_angle, "hard/{preset}: mean angle to the local flow {angle} deg");
    let end = r.num("final_angle_deg");
    assert!(end.abs() < max_angle, "hard/{preset}: end-to-end vector {end} deg from the outlet axis");
    // Inextensible: the arc length is the rest length (10 from the clamp
    // point plus the half clamped edge behind it).
    let arc = r.num("arc_length");
    assert!((arc - 10.05).abs() < 0.01, "hard/{preset}: arc length {arc}");
    // Confined: no overlap with the walls beyond parry's f32 geometry error.
    let pen = r.num("max_wall_penetration");
    assert!(pen < 1e-4, "hard/{preset}: penetration {pen}");
    r
}

#[test]
fn strong_flow_eta_3e4_aligns_the_thread_with_the_streamlines() {
    aligns_with_the_flow("strong_flow_3e4", 10.0);
}

#[test]
fn strong_flow_eta_1e5_aligns_the_thread_with_the_streamlines() {
    aligns_with_the_flow("strong_flow_1e5", 10.0);
}

#[test]
fn a_very_thin_thread_in_strong_flow_aligns_with_the_streamlines() {
    let r = aligns_with_the_flow("thin_rod", 10.0);
    assert!(r.num("max_wall_penetration") < 1e-3 * 0.01, "thin thread through the wall");
}

#[test]
fn a_2000_node_thread_falls_freely_at_its_tip_and_conserves_energy() {
    let r = run("n2000", Some(4000), 500, &[]);
    rod_healthy(&r, "n2000");
    assert_eq!(r.num("nodes"), 2002.0);
    // t = 40: the tip falls g t²/2 (Störmer–Verlet with its half-kick start
    // is exact for a constant force).
    let (g, t) = (1e-4, 40.0);
    let drop = g * t * t / 2.0;
    let tip = r.num("tip_displacement");
    assert!((tip - drop).abs() < 1e-3 * drop, "tip moved {tip}, free fall {drop}");
    // Energy: 0 at the start; the kinetic energy gained is ~M g² t²/2.
    let (e, ke) = (r.num("energy_total"), r.num("energy_kinetic"));
    assert!(ke > 0.0 && e.abs() < 1e-3 * ke, "total energy {e:e} with kinetic {ke:e}");
    // Bending only near the clamp: a small fraction of the kinetic energy.
    assert!(r.num("energy_bend") < 0.1 * ke, "bending energy {}", r.num("energy_bend"));
}

#[test]
fn a_thread_pressed_into_the_wall_slides_freely_along_it() {
    let r = run("wall_slide", Some(4000), 250, &[]);
    rod_healthy(&r, "wall_slide");
    // Frictionless straight wall: rigid sliding z = g_z t²/2 (8 at t = 4);
    // Störmer–Verlet with its half-kick start is exact for a constant force.
    let t = 4.0;
    let z = t * t / 2.0;
    let tip = r.num("tip_displacement");
    assert!((tip - z).abs() < 1e-4 * z, "tip slid {tip}, expected {z}");
    assert!((r.num("end_to_end") - 10.0).abs() < 1e-6, "the thread bent: end-to-end {}", r.num("end_to_end"));
    // Every node stays pressed on the wall, none goes through it.
    for (k, f) in r.series("wall_contact_fraction").iter().enumerate() {
        assert!(*f > 0.99, "frame {k}: contact fraction {f}");
    }
    let pen = r.num("max_wall_penetration");
    assert!(pen < 1e-5, "penetration {pen} (filament radius 0.05)");
    // The wall does no work: kinetic + gravity energy is conserved, up to the
    // symplectic step's −M g_z² t dt/2 (0.12 of a kinetic energy of 496).
    let e = r.series("energy_total");
    let (de, ke) = (e.last().unwrap() - e[0], r.num("energy_kinetic"));
    assert!(ke > 0.0 && de.abs() < 1e-3 * ke, "energy changed by {de:e} with kinetic {ke:e}");
}

#[test]
fn a_thread_clamped_on_a_wall_at_a_grazing_angle_starts_unstressed_and_stays_at_rest() {
    let r = run("grazing_clamp", Some(5000), 250, &[]);
    rod_healthy(&r, "grazing_clamp");
    let e = r.series("energy_total");
    // Next to the attachment the clearance is filleted (min(r_f, s sin φ),
    // `walls::RootFillet`), so the straight thread is a consistent start:
    // no kink, no energy, and nothing to ring. Before the fillet its first
    // free node was pushed to r_f, the settled kink held 3.65 of bending
    // energy and the thread rang against the wall.
    assert!(e.iter().all(|x| x.abs() < 1e-12), "energy {e:?}");
    let ke = r.series("energy_kinetic");
    assert!(ke.iter().all(|k| *k < 1e-12), "kinetic energy {ke:?}");
    let pen = r.num("max_wall_penetration");
    assert!(pen < 1e-9, "penetration {pen:e}");
    // Inextensible (the arc includes the clamp's half edge behind the wall).
    let arc = r.series("arc_length");
    assert!(arc.iter().all(|a| (a - arc[0]).abs() < 1e-6), "arc length {arc:?}");
}

#[test]
fn fast_tip_growth_inserts_nodes_on_schedule_and_grows_straight() {
    let r = run("fast_growth", None, 100, &[]);
    rod_healthy(&r, "fast_growth");
    let (l0, v, dt, steps, n) = (2.0, 20.0, 1e-3, 2000, 20.0);
    let d = l0 / (n + 1.0 - 0.5);
    // Growth runs after the projection, which realises it the next step:
    // arc length = L₀ + half the clamped edge + v (t − dt).
    let t = steps as f64 * dt;
    let arc = r.num("arc_length");
    assert!((arc - (l0 + 0.5 * d + v * (t - dt))).abs() < 1e-6, "arc length {arc}");
    assert!((r.num("tip_displacement") - v * (t - dt)).abs() < 1e-6, "tip moved {}", r.num("tip_displacement"));
    // The split rule (src/rod/growth.rs): the tip edge gains v dt per step and
    // is halved once longer than 1.5 D.
    let (mut tip_edge, mut expected) = (d, 0.0);
    for _ in 0..steps {
        tip_edge += v * dt;
        if tip_edge > 1.5 * d {
            tip_edge *= 0.5;
            expected += 1.0;
        }
    }
    let inserted = r.num("nodes_inserted");
    assert_eq!(inserted, expected, "insertions");
    assert_eq!(r.num("nodes"), n + 2.0 + inserted);
    // Straight: the end-to-end distance is the arc length less the half clamped edge.
    let e2e = r.num("end_to_end");
    assert!((e2e - arc).abs() < 1e-6, "end-to-end {e2e} vs arc {arc}");
    // Only the tip moves at speed v: kinetic energy below m v²; no bending.
    for (k, (ke, eb)) in r.series("energy_kinetic").iter().zip(r.series("energy_bend")).enumerate() {
        assert!(*ke <= v * v, "frame {k}: kinetic energy {ke}");
        assert!(eb < 1e-9, "frame {k}: bending energy {eb}");
    }
}

#[test]
fn twist_far_past_the_instability_writhes_and_loses_energy() {
    let r = run("twist_far", Some(40_000), 2000, &[]);
    rod_healthy(&r, "twist_far");
    let e = r.series("energy_total");
    let (e0, e1) = (e[0], *e.last().unwrap());
    // The straight twisted shaft: β Φ²/(2L) = 1009.6 (up to the discrete ends).
    assert!((e0 - 1009.6).abs() < 0.01 * 1009.6, "initial energy {e0}");
    // No source after t = 0 (the clamps are still, the sliding clamp is
    // frictionless) and damping: the energy only falls, here by far.
    for (k, w) in e.windows(2).enumerate() {
        assert!(w[1] <= w[0] * (1.0 + 1e-9), "frame {k}: energy rose {} -> {}", w[0], w[1]);
    }
    assert!(e1 < 0.5 * e0, "energy {e0} -> {e1}: no buckling");
    // Twist converted to writhe: bending energy appears, and by the first
    // frame (t = 0.05) the sliding end is drawn in to a quarter of L (0.238–
    // 0.246 for initial bows from 0.9e-4 to 1.1e-4).
    assert!(r.num("energy_bend") > 0.05 * e0, "bending energy {}", r.num("energy_bend"));
    let d = r.series("end_to_end");
    assert!(d[1] < 0.3, "frame 1: end-to-end {}: no buckling", d[1]);
    // After that the writhing is chaotic: a 0.1% change of the bow, or the
    // rounding of a different (equally exact) tridiagonal elimination, moves
    // single frames by O(L) (end-to-end medians 0.13–0.84 and maxima
    // 0.60–0.97 over 14 such runs). What every run shares: the end stays
    // drawn in (below 0.9 L) most of the time, and the shaft never
    // straightens (below L) — asserted instead of any one frame's value.
    let drawn_in = d[1..].iter().filter(|&&v| v < 0.9).count();
    assert!(2 * drawn_in >= d.len() - 1, "end-to-end below 0.9 in {drawn_in} of {} frames: {d:?}", d.len() - 1);
    for (k, v) in d.iter().enumerate().skip(1) {
        assert!(*v < 1.0, "frame {k}: end-to-end {v}: the shaft straightened");
    }
}

#[test]
fn the_stable_step_accounts_for_the_imposed_twist() {
    // dt = 1e-4 is 0.73 of the bending-only limit 1.38e-4 but diverges at
    // this twist density (measured threshold ~6e-5): `check` must warn and
    // the run must stop with exit code 3 and a hint with the twist limit.
    let o = biofilm().args(["check", "hard/twist_far", "--set", "dt=1e-4"]).output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("WARNING: dt exceeds it") && out.contains("imposed twist"), "{out}");
    let o = biofilm()
        .args(["run", "hard/twist_far", "--headless", "--set", "dt=1e-4", "--steps", "5000"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("numerical divergence") && err.contains("estimated stable step is 4.797e-5"), "{err}");
}

#[test]
fn helix_grown_to_three_tube_lengths_stays_confined_and_follows_the_growth_law() {
    // 20 000 steps of 1e-3: L_f from 20.15 to 30.15, past the point (≈ 28)
    // where the bundled helix_tube stops; the full run to L_f = 60 is
    // `biofilm run hard/helix_3x` (docs/results.md).
    let r = run("helix_3x", Some(20_000), 1000, &[]);
    rod_healthy(&r, "helix_3x");
    let (v, dt, r_eff) = (0.5, 1e-3, 0.95);
    for (k, g) in r.series("min_self_distance").iter().enumerate() {
        assert!(*g >= -1e-3 * 0.05, "frame {k}: edges overlap by {g}");
    }
    let arc = r.series("arc_length");
    // Growth law: the projection realises each step's growth the next step.
    for (k, (a, f)) in arc.iter().zip(&r.frames).enumerate() {
        let t = f["sim_time"];
        let grown = a - arc[0];
        assert!((grown - v * t).abs() <= v * dt + 1e-6, "frame {k}: grown {grown} at t = {t}");
    }
    assert!(r.num("nodes_inserted") > 100.0, "{} insertions", r.num("nodes_inserted"));
    // Confined: projected onto the wall in f64, inserted nodes kept inside.
    assert!(r.num("max_wall_penetration") < 1e-9, "penetration {}", r.num("max_wall_penetration"));
    // Wrapped on the wall: radius r_t − r_f, nearly all of the section at the
    // wall, the ideal-helix relation L_f² = L_t² + 4π²r²k² holding, and the
    // excess length stored as turns (pitch narrowing) since L_f = 25.
    let last = r.frames.last().unwrap();
    assert!((last["helix_radius"] - r_eff).abs() < 0.02, "helix radius {}", last["helix_radius"]);
    assert!(last["at_wall_fraction"] > 0.95, "at the wall: {}", last["at_wall_fraction"]);
    assert!(last["helix_relation_residual"] < 0.05, "relation residual {}", last["helix_relation_residual"]);
    let turns = r.series("turns");
    for w in turns[10..].windows(2) {
        assert!(w[1] >= w[0] - 0.02, "turns fell: {turns:?}");
    }
    assert!(turns[turns.len() - 1] > turns[10] + 0.8, "turns {turns:?}");
    // Energy bounded: at most the twist stored at the start plus a filament
    // bent everywhere to the wall's curvature, α L_f/(2 r_eff²).
    let tw0 = r.frames[0]["energy_twist"];
    for (k, (e, a)) in r.series("energy_total").iter().zip(&arc).enumerate() {
        assert!(*e <= tw0 + a / (2.0 * r_eff * r_eff), "frame {k}: energy {e} at L_f = {a}");
    }
}

#[test]
fn plate_at_ten_times_critical_compression_wrinkles_at_the_fastest_wavelength() {
    // t = 60: still linear (max |ξ| ≈ 0.02 h) with the fastest modes grown
    // by e^11 over the noise.
    let r = run("plate_10x", Some(600), 50, &[]);
    let (d, sigma0): (f64, f64) = (1.0 / (1.0 - 0.09) / 12.0, 0.28387687575088);
    let lambda_m = 2.0 * std::f64::consts::PI / (sigma0 / (2.0 * d)).sqrt();
    assert!((lambda_m - 5.0468).abs() < 1e-3);
    // The radial spectrum's shells are 2π/128 apart (4% of k_m) and the growth
    // peak is flat (s varies by 3% over ±2 shells), so one noise realisation
    // picks the dominant shell to within ±2 shells: 10%. The onset wavelength
    // 2π/k_c = 16 and the dt = 2 scheme's peak 6.2 are well outside.
    let lambda = r.num("dominant_wavelength");
    assert!((lambda - lambda_m).abs() < 0.1 * lambda_m, "dominant wavelength {lambda} vs 2π/k_m = {lambda_m}");
    let h = r.num("max_height");
    assert!(h > 1e-3 && h < 0.1, "max |ξ| = {h}: not in the linear regime");
    // Gradient flow: the energy never rises.
    let e = r.series("energy");
    for (k, w) in e.windows(2).enumerate() {
        assert!(w[1] <= w[0] * (1.0 + 1e-9), "frame {k}: energy rose {} -> {}", w[0], w[1]);
    }
    for key in ["max_abs_xi", "rms_xi", "energy", "mean_stress"] {
        assert!(r.series(key).iter().all(|v| v.is_finite()), "{key} not finite");
    }
}

#[test]
fn a_colony_that_fills_its_domain_stops_growing_at_the_boundary() {
    let r = run("colony_fill", None, 1, &[]);
    let tiles = 24.0 * 24.0 * 4.0;
    assert_eq!(r.num("cells"), tiles, "every tile occupied");
    // Growth until full, then no more cells: the count never exceeds the domain.
    let cells = r.series("cells");
    assert!(cells.windows(2).all(|w| w[1] >= w[0]) && cells.iter().all(|c| *c <= tiles), "{cells:?}");
    let full = cells.iter().position(|c| *c == tiles).unwrap();
    assert!(full <= 8, "filled only at step {full}: {cells:?}");
    for f in &r.frames[full + 1..] {
        assert_eq!(f["divisions"], 0.0);
    }
    let last = r.frames.last().unwrap();
    assert_eq!(last["divisions"], 0.0);
    assert!(last["blocked"] > 0.0, "divisions are attempted and blocked");
    assert!((r.num("colony_radius") - (576.0 / std::f64::consts::PI).sqrt()).abs() < 1e-9);
}

#[test]
fn exhausted_nutrient_stops_division() {
    let r = run("nutrient_exhausted", None, 1, &[]);
    let c0 = r.series("c_reservoir");
    let k = c0.iter().position(|c| *c == 0.0).expect("the reservoir never ran dry");
    assert!(k < 10, "dry only at step {k}: {c0:?}");
    assert!(c0.windows(2).all(|w| w[1] <= w[0]), "the reservoir refilled: {c0:?}");
    // Division before, none after: the step after the reservoir is empty the
    // nutrient field is 0 to the solver tolerance and P_d = c_n/(c_n + a_n) = 0.
    let div = r.series("divisions");
    assert!(div[1..=k].iter().sum::<f64>() > 0.0, "no division while fed: {div:?}");
    let cells = r.series("cells");
    for j in k + 1..r.frames.len() {
        assert_eq!(div[j], 0.0, "step {j}: {} divisions with c_reservoir = 0", div[j]);
        assert_eq!(cells[j], cells[k], "step {j}: occupied tiles changed");
    }
    // Waste keeps killing: deaths continue and live cells do not increase.
    let (deaths, alive) = (r.series("deaths"), r.series("alive"));
    assert!(deaths[k + 1..].iter().sum::<f64>() > 0.0, "no deaths after exhaustion");
    assert!(alive[r.frames.len() - 1] <= alive[k], "live cells grew without nutrient");
    assert!(r.frames.iter().all(|f| f["nutrient_residual"].is_finite() && f["alive"].is_finite()));
}

/// Starts a long run, waits until its stderr shows steps being taken,
/// sends `signal`, and checks the documented outcome (exit code 130, a
/// decodable recording with frames, a summary with `interrupted: true`).
fn interrupted_run_keeps_everything(signal: libc::c_int) {
    let d = tempfile::tempdir().unwrap();
    let (rrd, summary) = (d.path().join("run.rrd"), d.path().join("s.json"));
    let mut child = biofilm()
        .args(["run", "helix_tube_long", "--headless", "--log-every", "500", "--save"])
        .arg(&rrd)
        .arg("--summary")
        .arg(&summary)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("spawning biofilm");
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut seen = String::new();
    // Headless progress lines read "step N/TOTAL ..." every 2 s; wait for one with N > 0.
    let stepping = loop {
        let mut line = String::new();
        if err.read_line(&mut line).unwrap_or(0) == 0 {
            break None;
        }
        seen.push_str(&line);
        let n = line.strip_prefix("step ").and_then(|r| r.split('/').next()).and_then(|n| n.parse::<u64>().ok());
        if let Some(n) = n.filter(|n| *n > 0) {
            break Some(n);
        }
    };
    let stepping = stepping.unwrap_or_else(|| panic!("the run ended before reporting progress: {seen}"));
    // SAFETY: kill(2) on the pid of a child we spawned and have not reaped.
    let rc = unsafe { libc::kill(child.id() as libc::pid_t, signal) };
    assert_eq!(rc, 0, "kill failed");
    let mut rest = String::new();
    let _ = err.read_to_string(&mut rest);
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "exit status {status:?}; stderr: {seen}{rest}");
    assert!(rest.contains("interrupted"), "{rest}");
    let s: Value = serde_json::from_str(&std::fs::read_to_string(&summary).expect("summary written")).unwrap();
    assert_eq!(s["interrupted"], true);
    assert_eq!(s["diverged"], false);
    let steps = s["steps"].as_u64().unwrap();
    assert!(steps >= stepping && steps < 875_000, "stopped at step {steps} (progress showed {stepping})");
    // The recording is finalised: it decodes, with the first frame, the
    // periodic ones and the last state.
    let c = read_rrd(&rrd).expect("decoding the interrupted recording");
    let frames = &c.entity("rod/centerline").expect("rod/centerline").steps;
    assert!(frames.len() >= 2, "{frames:?}");
    assert_eq!(frames.iter().next().copied(), Some(0));
    assert_eq!(frames.iter().next_back().copied(), Some(steps as i64), "the last state is logged");
    assert_eq!(s["frames_logged"].as_u64().unwrap() as usize, frames.len());
}

#[test]
fn sigint_stops_cleanly_keeping_the_recording_and_summary() {
    interrupted_run_keeps_everything(libc::SIGINT);
}

#[test]
fn sigterm_stops_cleanly_keeping_the_recording_and_summary() {
    interrupted_run_keeps_everything(libc::SIGTERM);
}
