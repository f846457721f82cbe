//! Logging overhead (`docs/performance.md`: recording at each scene's default
//! cadence costs at most 5% of the headless wall time).
//!
//! Runs the `biofilm` binary on the same scene headless without a sink and
//! with `--save` to a file at the preset's cadence, alternating, and
//! compares the simulation wall time each run reports in its summary
//! (`wall_s`, which excludes process start-up and the final file close).
//! Prints the medians, min/max and the ratio. Not criterion: each sample is
//! a whole process.

use std::process::Command;

fn wall_s(preset: &str, steps: u64, save: Option<&std::path::Path>, dir: &std::path::Path, k: usize) -> f64 {
    let summary = dir.join(format!("s{k}.json"));
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_biofilm"));
    cmd.args(["run", preset, "--headless", "--force", "--steps", &steps.to_string()])
        .arg("--summary")
        .arg(&summary)
        .env("PATH", "/nonexistent");
    if let Some(p) = save {
        cmd.arg("--save").arg(p);
    }
    let o = cmd.output().expect("running biofilm");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary).expect("summary")).expect("summary JSON");
    s["wall_s"].as_f64().expect("wall_s")
}

fn median(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

fn main() {
    let dir = tempfile::tempdir().expect("temp dir");
    let rrd = dir.path().join("run.rrd");
    println!("| scene | steps | headless wall s (median, min–max) | --save wall s | overhead |");
    println!("|---|---|---|---|---|");
    let scenes = [
        ("helix_tube", 60_000u64),
        ("corner_flow", 40_000),
        ("wrinkles_uniform", 1_000),
        ("wrinkles_corona", 1_500),
        ("wrinkles_growth", 1_000),
        ("cells_disc", 14),
        ("swelling_disc", 3_000),
    ];
    for (preset, steps) in scenes {
        let (mut plain, mut saved) = (Vec::new(), Vec::new());
        for k in 0..5 {
            plain.push(wall_s(preset, steps, None, dir.path(), 2 * k));
            saved.push(wall_s(preset, steps, Some(&rrd), dir.path(), 2 * k + 1));
        }
        let (p, p0, p1) = median(plain);
        let (s, s0, s1) = median(saved);
        println!(
            "| {preset} | {steps} | {p:.3} ({p0:.3}–{p1:.3}) | {s:.3} ({s0:.3}–{s1:.3}) | {:+.1}% |",
            100.0 * (s / p - 1.0)
        );
    }
}
