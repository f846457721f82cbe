//! Saving and viewing at once (issue 11): the file gets every frame when
//! the viewer is absent or has stalled, and a stalled viewer does not hold
//! the run's exit for longer than the flush timeout.

use biofilm::viz::decode::read_rrd;
use std::net::TcpListener;
use std::process::Command;
use std::time::{Duration, Instant};

/// Runs 500 cantilever steps, a frame every 50, saved and streamed to `url`.
fn run_with_viewer(url: &str) -> (std::process::Output, tempfile::TempDir, Duration) {
    let d = tempfile::tempdir().unwrap();
    let t0 = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_biofilm"))
        .args(["run", "cantilever", "--steps", "500", "--log-every", "50", "--save"])
        .arg(d.path().join("run.rrd"))
        .args(["--connect", url])
        .env("PATH", "/nonexistent")
        .output()
        .expect("running biofilm");
    (o, d, t0.elapsed())
}

fn assert_every_frame(d: &tempfile::TempDir, o: &std::process::Output) {
    let c = read_rrd(&d.path().join("run.rrd")).unwrap_or_else(|e| {
        panic!("the file does not decode: {e}\n{}", String::from_utf8_lossy(&o.stderr));
    });
    let steps: Vec<i64> = c.entity("rod/centerline").expect("centerline").steps.iter().copied().collect();
    assert_eq!(steps, (0..=10).map(|k| 50 * k).collect::<Vec<i64>>(), "every frame, 0 to 500");
}

#[test]
fn an_absent_viewer_leaves_the_file_complete() {
    // A port that was just free: nothing listens there.
    let port = TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let (o, d, _) = run_with_viewer(&format!("rerun+http://127.0.0.1:{port}/proxy"));
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_every_frame(&d, &o);
}

#[test]
fn a_stalled_viewer_leaves_the_file_complete_and_does_not_hold_the_exit() {
    // Accepts connections and never reads or answers.
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    std::thread::spawn(move || {
        let mut held = Vec::new();
        for c in listener.incoming().flatten() {
            held.push(c);
        }
    });
    let (o, d, took) = run_with_viewer(&format!("rerun+http://127.0.0.1:{port}/proxy"));
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_every_frame(&d, &o);
    let limit = biofilm::viz::logger::FLUSH_TIMEOUT + Duration::from_secs(20);
    assert!(
        took < limit,
        "the run took {took:?} with a stalled viewer (flush timeout {:?})",
        biofilm::viz::logger::FLUSH_TIMEOUT
    );
}
