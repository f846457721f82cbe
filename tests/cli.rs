//! The command-line contract (docs/cli.md): exit codes, recordings that
//! decode back, summaries, and every bundled preset checked and run.

use biofilm::viz::decode::read_rrd;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn biofilm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_biofilm"))
        .args(args)
        .env("PATH", "/nonexistent") // never spawn a viewer from a test
        .env("XDG_CACHE_HOME", std::env::temp_dir().join("biofilm-test-cache"))
        .output()
        .expect("running biofilm")
}

fn code(o: &Output) -> i32 {
    o.status.code().unwrap_or(-1)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn headless_run_saves_a_recording_with_the_expected_entities_and_timelines() {
    let d = tmp();
    let rrd = d.path().join("run.rrd");
    let summary = d.path().join("s.json");
    let o = biofilm(&[
        "run",
        "cantilever",
        "--headless",
        "--steps",
        "500",
        "--log-every",
        "50",
        "--save",
        rrd.to_str().unwrap(),
        "--summary",
        summary.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let c = read_rrd(&rrd).expect("decoding the recording");
    for path in ["rod/centerline", "rod/frame/m1", "rod/frame/m2", "metrics/energy_bend", "metrics/constraint_residual"]
    {
        assert!(c.entity(path).is_some(), "missing entity {path}; have {:?}", c.entities.keys().collect::<Vec<_>>());
    }
    assert!(c.timelines.contains("step") && c.timelines.contains("sim_time"), "{:?}", c.timelines);
    // Frames at steps 0, 50, …, 500.
    let steps = &c.entity("rod/centerline").unwrap().steps;
    assert_eq!(steps.len(), 11, "{steps:?}");
    assert_eq!(steps.iter().next_back(), Some(&500));
    let energy = &c.entity("metrics/energy_bend").unwrap().scalars;
    assert_eq!(energy.len(), 11);
    assert!(!c.blueprint_entities.is_empty(), "no blueprint in the file");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    assert_eq!(s["steps"], 500);
    assert_eq!(s["diverged"], false);
    assert_eq!(s["frames_logged"], 11);
    assert_eq!(s["frames_dropped"], 0);
    for key in ["sim_time", "wall_s", "steps_per_s", "effects"] {
        assert!(s.get(key).is_some(), "summary lacks {key}");
    }
}

#[test]
fn bad_input_exits_with_code_2_and_names_the_key() {
    let d = tmp();
    let good = biofilm::preset::bundled("cantilever").unwrap();
    let cases: [(&str, String, &str); 6] = [
        ("unknown key", good.replace("alpha = 1.0", "alpah = 1.0"), "alpah"),
        ("wrong type", good.replace("n = 100", "n = \"many\""), "line"),
        ("negative stiffness", good.replace("alpha = 1.0", "alpha = -1.0"), "rod.alpha"),
        ("zero time step", good.replace("dt = 2e-5", "dt = 0"), "`dt`"),
        ("effect without its table", good.replace("[\"end_load\", \"damping\"]", "[\"walls\"]"), "effects"),
        ("malformed", good.replace("[rod.start]", "[rod.start"), "line"),
    ];
    for (what, text, needle) in cases {
        let p = write(d.path(), "bad.toml", &text);
        for cmd in ["check", "run"] {
            let mut args = vec![cmd, p.to_str().unwrap()];
            if cmd == "run" {
                args.push("--headless");
            }
            let o = biofilm(&args);
            assert_eq!(code(&o), 2, "{what} ({cmd}): {}", stderr(&o));
            assert!(stderr(&o).contains(needle), "{what}: message lacks {needle:?}: {}", stderr(&o));
            assert!(!stderr(&o).contains("panicked"), "{what}: {}", stderr(&o));
        }
    }
}

#[test]
fn bad_flags_and_outputs_exit_with_code_2() {
    let d = tmp();
    let existing = write(d.path(), "old.rrd", "keep me");
    let cases: Vec<Vec<String>> = vec![
        vec!["run".into(), "no_such_preset".into(), "--headless".into()],
        vec!["run".into(), "cantilever".into(), "--headless".into(), "--set".into(), "rod.nn=3".into()],
        vec!["run".into(), "cantilever".into(), "--headless".into(), "--set".into(), "rod.n=-3".into()],
        vec!["run".into(), "cantilever".into(), "--headless".into(), "--save".into(), "/no/such/dir/x.rrd".into()],
        vec!["run".into(), "cantilever".into(), "--headless".into(), "--save".into(), existing.display().to_string()],
        vec!["run".into(), "cantilever".into(), "--spawn".into(), "--steps".into(), "1".into()],
        vec!["run".into(), "cantilever".into(), "--bogus-flag".into()],
    ];
    for args in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = biofilm(&a);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
    assert_eq!(std::fs::read_to_string(&existing).unwrap(), "keep me", "an existing file was clobbered");
}

/// Values each within its range that together no solver can take: an
/// input error naming the key, from `check` (no solve runs) and from `run`.
#[test]
fn inputs_no_solver_can_take_are_input_errors_naming_the_key() {
    // A rod that already overlaps itself: edges two apart on a straight rod
    // of spacing 0.01 with radius 0.02, once the pair rule lets them touch.
    let overlap: &[&str] = &[r#"effects=["gravity","self_contact"]"#, "rod.radius=0.02", "self_contact.skip_arc=0.005"];
    let cases: [(&str, &[&str], &str); 5] = [
        ("corner_flow", &["channel.inlet_length=4294967297"], "channel.inlet_length"),
        ("corner_flow", &["channel.width=1e-8"], "channel.width"),
        ("corner_flow", &["flow.solver.cells_across_width=1000"], "flow.solver.cells_across_width"),
        ("cells_disc", &["cells.k_w=1e308"], "cells.k_w"),
        ("sagging_rod", overlap, "rod.initial"),
    ];
    for (preset, sets, key) in cases {
        let set = sets.join(" ");
        for cmd in ["check", "run"] {
            let mut args = vec![cmd, preset];
            for s in sets {
                args.extend(["--set", s]);
            }
            if cmd == "run" {
                args.extend(["--headless", "--steps", "1"]);
            }
            let o = biofilm(&args);
            assert_eq!(code(&o), 2, "{cmd} {preset} --set {set}: {}", stderr(&o));
            assert!(stderr(&o).contains(key), "{cmd} --set {set}: the message does not name {key}: {}", stderr(&o));
        }
    }
}

#[test]
fn every_bundled_preset_checks_and_runs_a_few_steps() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("presets");
    let mut files = Vec::new();
    let mut stack = vec![dir];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                files.push(p);
            }
        }
    }
    assert!(files.len() >= 4, "found only {files:?}");
    let d = tmp();
    for f in files {
        let path = f.to_str().unwrap();
        let o = biofilm(&["check", path]);
        assert_eq!(code(&o), 0, "check {path}: {}", stderr(&o));
        let summary = d.path().join("s.json");
        let o =
            biofilm(&["run", path, "--headless", "--steps", "5", "--summary", summary.to_str().unwrap(), "--force"]);
        assert_eq!(code(&o), 0, "run {path}: {}", stderr(&o));
        let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
        assert_eq!(s["steps"], 5, "{path}");
        assert_eq!(s["diverged"], false, "{path}");
    }
}

#[test]
fn a_helix_recording_holds_centerline_frames_contacts_and_helix_metrics() {
    let d = tmp();
    let rrd = d.path().join("helix.rrd");
    let summary = d.path().join("s.json");
    // 12 000 steps: the helix has formed and touches the wall (contacts).
    let args = ["run", "helix_tube", "--headless", "--steps", "12000", "--log-every", "3000", "--save"];
    let o = biofilm(&[&args[..], &[rrd.to_str().unwrap(), "--summary", summary.to_str().unwrap()]].concat());
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let c = read_rrd(&rrd).expect("decoding the recording");
    for path in ["rod/centerline", "rod/frame/m1", "rod/frame/m2", "rod/contacts", "walls/axis"] {
        assert!(c.entity(path).is_some(), "missing {path}; have {:?}", c.entities.keys().collect::<Vec<_>>());
    }
    assert_eq!(c.entity("rod/centerline").unwrap().steps.len(), 5, "frames at 0, 3000, …, 12000");
    for m in ["helix_radius", "turns", "pitch", "helix_relation_residual", "wall_contact_fraction", "energy_bend"] {
        let s = &c.entity(&format!("metrics/{m}")).unwrap_or_else(|| panic!("no metrics/{m}")).scalars;
        assert_eq!(s.len(), 5, "{m}: {s:?}");
    }
    let radius = &c.entity("metrics/helix_radius").unwrap().scalars;
    assert!(radius[0].1 < 0.01 && radius[4].1 > 0.5, "the recorded radius shows the instability: {radius:?}");
    // The blueprint: a 3D view of the rod and tube, and the helix plots.
    for view in ["rod", "helix radius", "turns", "energy", "wall contacts"] {
        assert!(c.blueprint_strings.contains(view), "no view {view:?} in the blueprint: {:?}", c.blueprint_strings);
    }
    let contacts = &c.entity("metrics/wall_contact_fraction").unwrap().scalars;
    assert!(contacts[4].1 > 0.0, "no wall contact recorded: {contacts:?}");
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    for key in [
        "helix_radius",
        "turns",
        "pitch",
        "filament_length",
        "tube_length",
        "tube_radius",
        "wall_contact_fraction",
        "helix_relation_residual",
        "max_constraint_residual",
    ] {
        assert!(s[key].is_number(), "summary key {key}: {}", s[key]);
    }
    assert_eq!(s["tube_radius"], 1.0);
}

#[test]
fn denoise_command_filters_a_file_and_rejects_bad_shapes() {
    use biofilm::field::Field2;
    use biofilm::field_io::{read_npy, write_npy};
    use rand::{Rng, SeedableRng};
    let d = tmp();
    // A square on a flat background plus uniform noise of RMS 0.2/√3.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let clean = Field2::from_fn(64, 64, 1.0, |i, j| f64::from((16..48).contains(&i) && (16..48).contains(&j)));
    let noisy = Field2 { data: clean.data.iter().map(|v| v + rng.random_range(-0.2..0.2)).collect(), ..clean.clone() };
    let input = d.path().join("noisy.npy");
    let output = d.path().join("out.npy");
    write_npy(&input, &noisy).unwrap();
    let o = biofilm(&["denoise", input.to_str().unwrap(), output.to_str().unwrap(), "--mu", "10", "--tol", "1e-6"]);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = read_npy(&output).unwrap();
    let (before, after) = (noisy.rms_diff(&clean), out.rms_diff(&clean));
    assert!(after < before / 3.0, "RMS error {before} -> {after}");
    // The same as the library call.
    let p = biofilm::denoise::TvParams { mu: 10.0, tol: 1e-6, ..Default::default() };
    let (lib, _) = biofilm::denoise::denoise(&noisy, &p).unwrap();
    assert!(out.rms_diff(&lib) < 1e-12);
    // Chambolle–Pock to a certified accuracy, the same as the library call.
    let cp = ["--solver", "chambolle_pock", "--tol", "0", "--target-error", "1e-3", "--force"];
    let o = biofilm(&[&["denoise", input.to_str().unwrap(), output.to_str().unwrap()][..], &cp].concat());
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out_text = String::from_utf8_lossy(&o.stdout);
    assert!(out_text.contains("Chambolle–Pock (converged)"), "{out_text}");
    let p = biofilm::denoise::TvParams {
        solver: biofilm::denoise::TvSolver::ChambollePock,
        tol: 0.0,
        target_error: Some(1e-3),
        ..Default::default()
    };
    let (lib, r) = biofilm::denoise::denoise(&noisy, &p).unwrap();
    assert!(r.error_bound.unwrap() <= 1e-3);
    assert!(read_npy(&output).unwrap().rms_diff(&lib) < 1e-12);
    // Raw input with a wrong shape, a missing shape, an existing output.
    let raw = d.path().join("noisy.raw");
    biofilm::field_io::write_raw_f64(&raw, &noisy).unwrap();
    let out_raw = d.path().join("out.raw");
    for args in [
        vec!["denoise", raw.to_str().unwrap(), out_raw.to_str().unwrap(), "--shape", "60x64"],
        vec!["denoise", raw.to_str().unwrap(), out_raw.to_str().unwrap()],
        vec!["denoise", input.to_str().unwrap(), output.to_str().unwrap()],
        vec!["denoise", input.to_str().unwrap(), out_raw.to_str().unwrap(), "--method", "bogus"],
        vec!["denoise", input.to_str().unwrap(), out_raw.to_str().unwrap(), "--solver", "bogus"],
        vec!["denoise", input.to_str().unwrap(), out_raw.to_str().unwrap(), "--target-error", "0"],
        vec![
            "denoise",
            input.to_str().unwrap(),
            out_raw.to_str().unwrap(),
            "--solver",
            "chambolle_pock",
            "--method",
            "paper_1d",
        ],
    ] {
        let o = biofilm(&args);
        assert_eq!(code(&o), 2, "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn a_wrinkle_recording_holds_the_surface_mesh_images_and_wrinkle_metrics() {
    let d = tmp();
    let rrd = d.path().join("plate.rrd");
    let summary = d.path().join("s.json");
    let args = ["run", "wrinkles_uniform", "--headless", "--steps", "40", "--log-every", "20", "--save"];
    let o = biofilm(&[&args[..], &[rrd.to_str().unwrap(), "--summary", summary.to_str().unwrap()]].concat());
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let c = read_rrd(&rrd).expect("decoding the recording");
    let in_plane =
        ["strain_xx", "strain_yy", "strain_xy", "stress_xx", "stress_yy", "stress_xy"].map(|f| format!("plate/{f}"));
    let fixed = ["plate/surface", "plate/height", "metrics/max_abs_xi", "metrics/wrinkles_r50"];
    let entity = |path: &str| {
        c.entity(path).unwrap_or_else(|| panic!("missing {path}: {:?}", c.entities.keys().collect::<Vec<_>>()))
    };
    for path in fixed.iter().copied().chain(in_plane.iter().map(String::as_str)) {
        assert_eq!(entity(path).steps.len(), 3, "{path}: frames at 0, 20, 40");
    }
    // The grid's triangles once, as static data; the frames move the vertices.
    assert_eq!(entity("plate/surface").static_rows, 1, "static triangles");
    // The film alone never changes its residual strain: one image, at step 0.
    let residual = entity("plate/residual_xx");
    assert_eq!(residual.steps.iter().copied().collect::<Vec<_>>(), vec![0], "residual strain logged once");
    for view in ["film", "height ξ", "max |ξ|", "radial wrinkles", "strain ε_xx", "stress σ_xy"] {
        assert!(c.blueprint_strings.contains(view), "no view {view:?}: {:?}", c.blueprint_strings);
    }
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&summary).unwrap()).unwrap();
    for key in ["max_height", "height_range", "dominant_wavelength", "colony_radius", "radial_wrinkles_by_radius"] {
        assert!(!s[key].is_null(), "summary key {key}");
    }
    assert_eq!(s["colony_radius"], 50.0);
}
