//! `biofilm study --quick` : each quick study's observed
//! convergence orders agree with the scheme's theoretical orders, its
//! recommended setting is within the stated tolerance, and the command
//! writes CSV, Markdown, PNG and a recording that decode back.

use biofilm::study::{self, StudyOptions, StudyReport, Which};
use std::process::Command;

fn quick(which: Which) -> StudyReport {
    let mut r = study::run(which, &StudyOptions::new(true)).unwrap_or_else(|e| panic!("study {which:?}: {e}"));
    assert_eq!(r.len(), 1);
    r.remove(0)
}

/// Observed order within `slack` of the theory, and a recommended run
/// whose error is below its sweep's tolerance, for every sweep.
fn check(r: &StudyReport, slack: f64) {
    for sw in &r.sweeps {
        if sw.theory_order == 0.0 {
            // A method exact for the study's case: every error at round-off, whatever the setting.
            let worst = sw.samples.iter().map(|s| s.error).fold(0.0, f64::max);
            assert!(worst <= sw.floor, "{} {}: exact in theory, worst error {worst:e}", r.name, sw.knob);
            continue;
        }
        let p = sw.observed_order().unwrap_or_else(|| panic!("{}: no order", sw.knob));
        let errors: Vec<f64> = sw.samples.iter().map(|s| s.error).collect();
        assert!(
            sw.order_agrees(slack),
            "{} {}: observed order {p:.3}, theory {}{} (errors {errors:?})",
            r.name,
            sw.knob,
            if sw.order_is_lower_bound { "≥ " } else { "" },
            sw.theory_order
        );
        let best = sw
            .cheapest_within(sw.tolerance)
            .unwrap_or_else(|| panic!("{} {}: no run within {:e} (errors {errors:?})", r.name, sw.knob, sw.tolerance));
        assert!(best.error <= sw.tolerance);
        // The error falls along the sweep (finer = better) until it reaches
        // the reference's accuracy; a solver stopped by a tolerance may meet
        // two tolerances with the same number of cycles (equal errors).
        for w in sw.samples.windows(2).filter(|w| w[1].error > sw.floor) {
            let falls = if sw.order_is_lower_bound { w[1].error <= w[0].error } else { w[1].error < w[0].error };
            assert!(falls, "{} {}: error rose from {:e} to {:e}", r.name, sw.knob, w[0].error, w[1].error);
        }
    }
}

#[test]
fn rod_orders_match_theory() {
    // Cantilever O(1/n²), SHAKE O(Δt²), fast projection O(Δt), tolerance O(tol).
    check(&quick(Which::Rod), 0.2);
}

#[test]
fn plate_time_step_is_first_order_and_the_exponential_stepper_exact() {
    check(&quick(Which::Plate), 0.15);
}

#[test]
fn poro_column_is_second_order_and_intake_first_order() {
    check(&quick(Which::Poro), 0.15);
}

#[test]
fn flow_grid_is_second_order() {
    check(&quick(Which::Flow), 0.15);
}

#[test]
fn cells_tolerance_and_ensemble_orders() {
    // Monte Carlo noise makes the ensemble slope the loosest: 0.5 ± 0.15.
    check(&quick(Which::Cells), 0.3);
}

#[test]
fn tv_tolerance_order_is_one_half() {
    check(&quick(Which::Tv), 0.2);
}

#[test]
fn helix_time_step_order_is_at_least_one() {
    check(&quick(Which::Helix), 0.3);
}

#[test]
fn localized_buckling_converges_at_second_order_in_n() {
    // φ_max and the envelope against the closed form O(1/n²); the
    // relaxation tolerance at least O(tol).
    let r = quick(Which::Localized);
    check(&r, 0.2);
    assert_eq!(r.figures.len(), 2, "the envelope and end-load figures");
}

#[test]
fn corner_thread_time_step_is_first_order() {
    check(&quick(Which::Corner), 0.2);
}

#[test]
fn the_command_writes_csv_markdown_png_and_a_recording() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("res");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_biofilm"))
            .args(["study", "tv", "--quick", "--out", out.to_str().unwrap()])
            .args(extra)
            .env("PATH", "/nonexistent")
            .output()
            .unwrap()
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("tv.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("study,knob,setting,h,error,time_median_s"), "{}", lines[0]);
    assert_eq!(lines.len(), 1 + 4, "header + one line per quick tolerance:\n{csv}");
    assert!(lines.iter().skip(1).any(|l| l.ends_with(",true")), "one run is recommended:\n{csv}");
    let md = std::fs::read_to_string(out.join("tv.md")).unwrap();
    assert!(md.contains("| denoise.tol |") && md.contains("observed order"), "{md}");
    let png = std::fs::read(out.join("tv.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(png.len() > 10_000, "the plot is nearly empty ({} bytes)", png.len());
    let c = biofilm::viz::decode::read_rrd(&out.join("study.rrd")).unwrap();
    for e in ["study/tv/denoise_tol/curve", "study/tv/denoise_tol/runs", "study/tv/table"] {
        assert!(c.entity(e).is_some(), "missing {e}: {:?}", c.entities.keys().collect::<Vec<_>>());
    }
    // A second run refuses to overwrite without --force.
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(run(&["--force"]).status.code(), Some(0));
}
