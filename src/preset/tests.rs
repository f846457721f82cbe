use super::*;

const GOOD: &str = r#"
description = "a test rod"
model = "rod"
effects = ["twist", "damping"]
dt = 1e-3
steps = 10

[rod]
n = 20
alpha = 1.0
beta = 0.5

[rod.end]
kind = "clamped"
twist_angle = 1.0

[damping]
rate = 2.0
"#;

fn err(text: &str) -> PresetError {
    from_text("t", "t.toml", text, vec![]).expect_err("should be rejected")
}

fn line(e: &PresetError) -> Option<usize> {
    match e.origin {
        Origin::Line { line, .. } => Some(line),
        _ => None,
    }
}

#[test]
fn valid_preset_round_trips_through_its_printed_form() {
    let s = from_text("t", "t.toml", GOOD, vec![]).unwrap();
    assert_eq!(s.preset.rod.unwrap().n, 20);
    assert!(s.has(Effect::Twist) && s.has(Effect::Damping) && !s.has(Effect::Walls));
    let printed = s.to_toml();
    let again = from_text("t", "t.toml", &printed, vec![]).unwrap();
    assert_eq!(again.preset, s.preset);
}

#[test]
fn unknown_key_names_the_key_and_line() {
    let e = err(&GOOD.replace("alpha = 1.0", "alpah = 1.0"));
    assert_eq!(line(&e), Some(10), "{e}");
    assert!(e.to_string().contains("alpah"), "{e}");
}

#[test]
fn wrong_type_names_the_line() {
    let e = err(&GOOD.replace("n = 20", "n = \"twenty\""));
    assert_eq!(line(&e), Some(9), "{e}");
    assert!(e.message.contains("invalid type") || e.message.contains("expected"), "{e}");
}

#[test]
fn negative_stiffness_names_key_line_and_expectation() {
    let e = err(&GOOD.replace("alpha = 1.0", "alpha = -1.0"));
    assert_eq!(e.key.as_deref(), Some("rod.alpha"));
    assert_eq!(line(&e), Some(10));
    assert!(e.message.contains("> 0"), "{e}");
}

#[test]
fn zero_or_negative_time_step_is_rejected() {
    for dt in ["0.0", "-1e-3"] {
        let e = err(&GOOD.replace("dt = 1e-3", &format!("dt = {dt}")));
        assert_eq!(e.key.as_deref(), Some("dt"), "{e}");
        assert_eq!(line(&e), Some(5));
    }
}

#[test]
fn effect_without_its_table_is_rejected() {
    let e = err(&GOOD.replace("[\"twist\", \"damping\"]", "[\"walls\"]"));
    assert_eq!(e.key.as_deref(), Some("effects"), "{e}");
    assert!(e.message.contains("[tube]"), "{e}");
    let e = err(&GOOD.replace("[\"twist\", \"damping\"]", "[\"fluid_drag\"]"));
    assert!(e.message.contains("[flow]"), "{e}");
}

#[test]
fn model_without_rod_table_is_rejected() {
    let e = err("model = \"rod\"\ndt = 1e-3\nsteps = 3\n");
    assert_eq!(e.key.as_deref(), Some("rod"));
}

#[test]
fn unknown_effect_and_model_are_named() {
    let e = err(&GOOD.replace("\"damping\"]", "\"dampnig\"]"));
    assert!(e.message.contains("dampnig"), "{e}");
    assert_eq!(line(&e), Some(4));
    let e = err(&GOOD.replace("model = \"rod\"", "model = \"plank\""));
    assert!(e.message.contains("plank"), "{e}");
}

#[test]
fn malformed_toml_gives_a_line() {
    let e = err(&GOOD.replace("[damping]", "[damping"));
    assert!(line(&e).is_some(), "{e}");
}

#[test]
fn overrides_are_validated_like_the_file_and_named() {
    let ok = from_text("t", "t.toml", GOOD, vec![overrides::parse("rod.n=50").unwrap()]).unwrap();
    assert_eq!(ok.preset.rod.unwrap().n, 50);
    let e = from_text("t", "t.toml", GOOD, vec![overrides::parse("rod.alpha=-2").unwrap()]).unwrap_err();
    assert_eq!(e.origin, Origin::CommandLine("rod.alpha=-2".into()));
    let e = from_text("t", "t.toml", GOOD, vec![overrides::parse("rod.nn=5").unwrap()]).unwrap_err();
    assert!(e.message.contains("nn"), "{e}");
    assert_eq!(e.origin, Origin::CommandLine("rod.nn=5".into()));
}

#[test]
fn table_without_its_effect_warns() {
    let s = from_text("t", "t.toml", &GOOD.replace("[\"twist\", \"damping\"]", "[\"twist\"]"), vec![]).unwrap();
    assert!(s.warnings.iter().any(|w| w.contains("[damping]")), "{:?}", s.warnings);
}

#[test]
fn physical_units_give_the_papers_groups() {
    // α' = 1 with T = T_elast; β'/α' = 1/(2(1+ν)) with J = I (the paper's
    // convention), so ν = 0.3966 reproduces its β' = 0.358.
    let text = format!(
        "{GOOD}\n[physical]\nyoung_modulus = 1e3\npoisson = 0.3966\nradius = 1e-6\nlength = 1e-4\ntorsion = \"paper\"\n"
    )
    .replace("alpha = 1.0\nbeta = 0.5\n", "");
    let s = from_text("t", "t.toml", &text, vec![]).unwrap();
    let g = s.groups.unwrap();
    assert!((g.alpha_prime - 1.0).abs() < 1e-12);
    assert!((g.beta_prime - 0.358).abs() < 1e-4, "β' = {}", g.beta_prime);
    assert!((g.kappa - 0.01).abs() < 1e-15);
    let rod = s.preset.rod.unwrap();
    assert!((rod.length - 100.0).abs() < 1e-9 && (rod.beta - g.beta_prime).abs() < 1e-15);
    // A derived key given explicitly is an error naming it.
    let e = err(&text.replace("n = 20", "n = 20\nalpha = 2.0"));
    assert_eq!(e.key.as_deref(), Some("rod.alpha"));
}

#[test]
fn every_bundled_preset_parses() {
    assert!(!BUNDLED.is_empty());
    for (name, text) in BUNDLED {
        from_text(name, &format!("bundled:{name}"), text, vec![]).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn a_subnormal_rod_length_is_rejected_with_its_key() {
    // Found by tests/fuzz_presets.rs: 1e-320 passed `positive`, and the
    // scene failed at start-up with "edge 0 has collapsed" and no key.
    let e = err(&GOOD.replace("n = 20", "n = 20\nlength = 1e-320"));
    assert_eq!(e.key.as_deref(), Some("rod.length"), "{e}");
    assert!(line(&e).is_some(), "{e}");
}

#[test]
fn a_bad_residual_strain_is_an_input_error_with_its_line() {
    // Found by tests/fuzz_presets.rs: `[residual]` was validated only when the
    // film was built, so `sigma0 = -inf` exited with code 1 and no line.
    let text =
        "model = \"plate\"\ndt = 0.1\nsteps = 1\n\n[plate]\nn = 16\n\n[residual]\nkind = \"uniaxial\"\nsigma0 = -inf\n";
    let e = err(text);
    assert_eq!(e.key.as_deref(), Some("residual.sigma0"), "{e}");
    assert_eq!(line(&e), Some(10), "{e}");
    assert!(from_text("t", "t.toml", &text.replace("-inf", "0.1"), vec![]).is_ok());
}

/// `GOOD` with both ends clamped and the far end's table replaced by `end`.
fn with_end(end: &str) -> String {
    GOOD.replace(
        "[rod.end]\nkind = \"clamped\"\ntwist_angle = 1.0\n",
        &format!("[rod.start]\nkind = \"clamped\"\n\n[rod.end]\n{end}\n"),
    )
}

#[test]
fn end_motion_reads_naturally_and_keeps_the_old_twist_keys() {
    let s = from_text(
        "t",
        "t.toml",
        &with_end(
            "kind = \"clamped\"\ntwist_angle = 0.5\ndisplacement = [0.0, 0.0, -0.1]\ntwist_turns = 2.0\nramp_time = 5.0\nramp = \"linear\"",
        ),
        vec![],
    )
    .unwrap();
    let e = s.preset.rod.unwrap().end;
    assert_eq!((e.displacement, e.twist_turns, e.ramp_time, e.twist_angle), ([0.0, 0.0, -0.1], 2.0, Some(5.0), 0.5));
    assert_eq!(e.ramp, crate::rod::RampShape::Linear);
    let again = from_text("t", "t.toml", &s.to_toml(), vec![]).unwrap();
    assert_eq!(again.preset, s.preset);
}

#[test]
fn bad_end_motion_is_an_input_error_naming_the_key() {
    let cases = [
        // A ramp of zero or negative duration, or none for a ramped motion.
        ("kind = \"clamped\"\ndisplacement = [0.0, 0.0, -0.1]\nramp_time = 0.0", "rod.end.ramp_time", Some(19)),
        ("kind = \"clamped\"\ntwist_turns = 1.0\nramp_time = -2.0", "rod.end.ramp_time", Some(19)),
        ("kind = \"clamped\"\ntwist_turns = 1.0", "rod.end.ramp_time", None),
        // End motion of a free end; twist of a pinned one.
        ("kind = \"free\"\ndisplacement = [0.0, 0.1, 0.0]\nramp_time = 1.0", "rod.end.displacement", Some(18)),
        ("kind = \"pinned\"\ntwist_turns = 1.0\nramp_time = 1.0", "rod.end.twist_turns", Some(18)),
        // Pulling the ends apart, or sideways: the inextensible rod would stretch.
        ("kind = \"clamped\"\ndisplacement = [0.0, 0.0, 0.01]\nramp_time = 1.0", "rod.end.displacement", Some(18)),
        ("kind = \"clamped\"\ndisplacement = [0.05, 0.0, 0.0]\nramp_time = 1.0", "rod.end.displacement", Some(18)),
    ];
    for (end, key, line_no) in cases {
        let e = err(&with_end(end));
        assert_eq!(e.key.as_deref(), Some(key), "{end}: {e}");
        assert_eq!(line(&e), line_no, "{end}: {e}");
    }
    // Compressing, or compressing and shifting within the slack, is fine.
    for end in [
        "kind = \"clamped\"\ndisplacement = [0.0, 0.0, -0.1]\nramp_time = 1.0",
        "kind = \"clamped\"\ndisplacement = [0.2, 0.0, -0.1]\nramp_time = 1.0",
        "kind = \"pinned\"\ndisplacement = [0.0, 0.3, -0.2]\nramp_time = 1.0",
    ] {
        from_text("t", "t.toml", &with_end(end), vec![]).unwrap_or_else(|e| panic!("{end}: {e}"));
    }
}

#[test]
fn ends_ramped_at_different_speeds_are_checked_along_the_way() {
    // Both ends shift sideways by the same vector: no stretch at the end of
    // the ramps, but the fast start is 0.06 ahead of the slow end half-way.
    let text = GOOD.replace(
        "[rod.end]\nkind = \"clamped\"\ntwist_angle = 1.0\n",
        "[rod.start]\nkind = \"clamped\"\ndisplacement = [0.1, 0.0, 0.0]\nramp_time = 1.0\n\n\
         [rod.end]\nkind = \"clamped\"\ndisplacement = [0.1, 0.0, 0.0]\nramp_time = 4.0\n",
    );
    let e = err(&text);
    assert_eq!(e.key.as_deref(), Some("rod.end.displacement"), "{e}");
    assert!(e.message.contains("cannot stretch"), "{e}");
}
