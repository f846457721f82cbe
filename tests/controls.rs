//! The live-session command layer (issue: interactive sessions), driven
//! directly: the same `Control` messages the terminal keys send. Every
//! message is queued before the run starts, so the outcome is deterministic
//! (no timing): the runner polls controls every step while paused and every
//! 64 steps while running.

use biofilm::models::{BuildMode, build};
use biofilm::preset;
use biofilm::sim::runner::{Control, ProgressMode, RunConfig, run};
use biofilm::viz::decode::read_rrd;
use biofilm::viz::{Backpressure, Logger, Sinks, logger::open_recording};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

fn run_with(controls: &[Control], start_paused: bool, save: &std::path::Path) -> biofilm::sim::runner::RunOutcome {
    run_cfg(controls, start_paused, save, |_| {})
}

/// [`run_with`] with the run's settings changed by `edit`.
fn run_cfg(
    controls: &[Control],
    start_paused: bool,
    save: &std::path::Path,
    edit: impl FnOnce(&mut RunConfig),
) -> biofilm::sim::runner::RunOutcome {
    let snapshots = save.with_extension("").with_file_name("snap");
    let scene = preset::load("cantilever", &[]).unwrap();
    let model = build(&scene, BuildMode::Run).unwrap();
    let sinks = Sinks { save: Some(save.to_path_buf()), ..Default::default() };
    let (rec, _) = open_recording("controls", &sinks, &model.layout(), false).unwrap();
    let logger = Logger::start(Some(rec), sinks.save.clone(), None, 64, Backpressure::Block);
    let (tx, rx) = crossbeam::channel::unbounded();
    for c in controls {
        tx.send(*c).unwrap();
    }
    let cfg = RunConfig {
        steps: 1000,
        log_every: 16,
        log_interval: 0.0,
        items_every: 1,
        stop: Arc::new(AtomicBool::new(false)),
        progress: ProgressMode::Quiet,
        start_paused,
        snapshot_prefix: Some(snapshots.to_path_buf()),
    };
    let mut cfg = cfg;
    edit(&mut cfg);
    let (_, outcome) = run(model, Some(logger), cfg, rx, |_| {});
    drop(tx);
    outcome
}

#[test]
fn paused_runs_take_exactly_the_single_steps_asked_for_and_quit_flushes_the_file() {
    let d = tempfile::tempdir().unwrap();
    let rrd = d.path().join("paused.rrd");
    let out = run_with(&[Control::Step, Control::Step, Control::Step, Control::Quit], true, &rrd);
    assert_eq!(out.steps, 3, "paused: only the three single steps run");
    assert!(out.interrupted, "quit is reported as an interruption");
    let c = read_rrd(&rrd).expect("the file is valid after quit");
    let steps = &c.entity("rod/centerline").expect("centerline").steps;
    // While paused every step is logged: frames 0, 1, 2, 3.
    assert_eq!(steps.iter().copied().collect::<Vec<_>>(), vec![0, 1, 2, 3]);
    assert_eq!(out.logger.frames_dropped, 0);
}

#[test]
fn pause_stops_resume_continues_and_quit_ends_at_the_next_poll() {
    let d = tempfile::tempdir().unwrap();
    let rrd = d.path().join("resume.rrd");
    // Polled at step 0: pause; one single step; resume; the quit is then
    // seen at the next poll, step 64.
    let out = run_with(&[Control::Pause, Control::Step, Control::Resume, Control::Quit], false, &rrd);
    assert_eq!(out.steps, 64);
    assert!(out.interrupted);
    let c = read_rrd(&rrd).expect("valid file");
    let steps = &c.entity("rod/centerline").unwrap().steps;
    assert_eq!(steps.iter().next_back(), Some(&64), "the final state is flushed: {steps:?}");
    assert!(steps.contains(&1) && steps.contains(&16) && steps.contains(&48), "{steps:?}");
}

#[test]
fn faster_logging_halves_the_cadence() {
    let d = tempfile::tempdir().unwrap();
    let rrd = d.path().join("faster.rrd");
    // Faster at step 0: a frame every 8 steps instead of 16, to the end.
    let out = run_with(&[Control::Faster], false, &rrd);
    assert_eq!(out.steps, 1000);
    let c = read_rrd(&rrd).unwrap();
    let steps: Vec<i64> = c.entity("rod/centerline").unwrap().steps.iter().copied().collect();
    assert_eq!(steps.len(), 1000 / 8 + 1, "frames every 8 steps: {:?}", &steps[..5.min(steps.len())]);
    assert_eq!(steps[1], 8);
}

#[test]
fn a_snapshot_saves_the_current_state_with_its_blueprint() {
    let d = tempfile::tempdir().unwrap();
    let rrd = d.path().join("run.rrd");
    let out = run_with(&[Control::Step, Control::Step, Control::Step, Control::Snapshot, Control::Quit], true, &rrd);
    assert_eq!(out.steps, 3);
    let snap = read_rrd(&d.path().join("snap-step3.rrd")).expect("the snapshot decodes");
    let steps = &snap.entity("rod/centerline").expect("centerline in the snapshot").steps;
    assert_eq!(steps.iter().copied().collect::<Vec<_>>(), vec![3], "one frame, the state at the key press");
    assert!(!snap.blueprint_entities.is_empty(), "the snapshot opens on the scene's layout");
    // The same state as the run's own frame at step 3.
    let run = read_rrd(&rrd).unwrap();
    assert_eq!(
        snap.entity("metrics/energy_bend").unwrap().scalars.last(),
        run.entity("metrics/energy_bend").unwrap().scalars.last()
    );
}

#[test]
fn items_every_thins_the_drawn_items_not_the_metrics_and_the_last_state_is_drawn() {
    let d = tempfile::tempdir().unwrap();
    // 1000 steps: frames every 16 steps and at the end (1000), items on
    // every fourth frame (0, 64, …, 960) and on the last.
    let rrd = d.path().join("items.rrd");
    run_cfg(&[], false, &rrd, |c| c.items_every = 4);
    let c = read_rrd(&rrd).unwrap();
    let drawn: Vec<i64> = c.entity("rod/centerline").unwrap().steps.iter().copied().collect();
    let mut want: Vec<i64> = (0..=960).step_by(64).collect();
    want.push(1000);
    assert_eq!(drawn, want);
    let plotted = c.entity("metrics/energy_bend").unwrap().steps.len();
    assert_eq!(plotted, 1000 / 16 + 2, "metrics on every frame");
    // 992 steps: the last frame (step 992, the 63rd after the first) has
    // no items of its own, so they follow alone.
    let rrd = d.path().join("items992.rrd");
    run_cfg(&[], false, &rrd, |c| {
        c.items_every = 4;
        c.steps = 992;
    });
    let c = read_rrd(&rrd).unwrap();
    let drawn: Vec<i64> = c.entity("rod/centerline").unwrap().steps.iter().copied().collect();
    assert_eq!(drawn.last(), Some(&992));
    assert_eq!(drawn[drawn.len() - 2], 960);
    assert_eq!(c.entity("metrics/energy_bend").unwrap().steps.len(), 992 / 16 + 1, "no metrics row twice");
}
