//! Steps a model on a simulation thread, hands frames to the logger at the
//! requested cadence, reports progress, and stops cleanly on Ctrl-C, on a
//! divergence, or when asked to.
//!
//! The simulation thread owns the model and the logger handle; the calling
//! thread only shows progress and forwards controls, so a slow terminal or
//! viewer never slows the physics.

use super::{Diverged, Model};
use crate::viz::{Frame, Item, Logger, LoggerStats};
use crossbeam::channel::{Receiver, Sender, TryRecvError, bounded};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A command for a running simulation (from the terminal or a test).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Stop stepping until resumed.
    Pause,
    /// Resume stepping.
    Resume,
    /// Toggle pause.
    TogglePause,
    /// While paused, take one step.
    Step,
    /// Log twice as often.
    Faster,
    /// Log half as often.
    Slower,
    /// Save the current state to its own `.rrd` (see [`RunConfig::snapshot_prefix`]).
    Snapshot,
    /// Stop, flushing everything.
    Quit,
}

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProgressMode {
    /// Nothing.
    Quiet,
    /// A plain line on stderr every few seconds (no terminal).
    Lines,
    /// An updating progress bar (a terminal).
    Bar,
}

/// Settings of one run.
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// Steps to take.
    pub steps: u64,
    /// Steps between logged frames.
    pub log_every: u64,
    /// Simulated time between logged frames (0: use `log_every`).
    pub log_interval: f64,
    /// Set from outside (Ctrl-C) to stop.
    pub stop: Arc<AtomicBool>,
    /// Progress display.
    pub progress: ProgressMode,
    /// Start paused (controls decide when to go).
    pub start_paused: bool,
    /// Snapshots go to `<prefix>-step<N>.rrd`; `None` turns them off.
    pub snapshot_prefix: Option<std::path::PathBuf>,
}

/// A progress report from the simulation thread.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Steps done.
    pub step: u64,
    /// Simulated time.
    pub time: f64,
    /// Steps per second of wall time so far.
    pub steps_per_s: f64,
    /// Scene numbers.
    pub status: Vec<(&'static str, f64)>,
    /// True while paused.
    pub paused: bool,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub struct RunOutcome {
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached.
    pub time: f64,
    /// Wall time of the stepping loop.
    pub wall: Duration,
    /// Set when the model diverged.
    pub diverged: Option<Diverged>,
    /// True when stopped by a signal or a Quit control.
    pub interrupted: bool,
    /// Logger counts (zero without a logger).
    pub logger: LoggerStats,
}

fn log_frame(logger: &mut Option<Logger>, model: &mut dyn Model, step: u64) {
    if let Some(l) = logger.as_mut() {
        l.send(Frame { step, time: model.time(), items: model.frame() });
    }
}

/// Writes the model's current state to `<prefix>-step<step>.rrd`, reporting on stderr.
fn snapshot(model: &mut dyn Model, step: u64, prefix: Option<&std::path::Path>) {
    let Some(prefix) = prefix else {
        eprintln!("note: snapshots are off for this run");
        return;
    };
    let path = std::path::PathBuf::from(format!("{}-step{step}.rrd", prefix.display()));
    let frame = Frame { step, time: model.time(), items: model.frame() };
    match crate::viz::logger::write_snapshot(&path, &model.layout(), &model.static_items(), &frame) {
        Ok(()) => eprintln!("snapshot of step {step} saved to {}", path.display()),
        Err(e) => eprintln!("warning: no snapshot: {e}"),
    }
}

/// Runs `model` for `cfg.steps` steps on a new thread. `controls` (may be
/// never written to) pauses, steps or stops it; `on_progress` is called on
/// this thread with each progress report.
pub fn run(
    model: Box<dyn Model>,
    logger: Option<Logger>,
    cfg: RunConfig,
    controls: Receiver<Control>,
    mut on_progress: impl FnMut(&Progress),
) -> (Box<dyn Model>, RunOutcome) {
    let (ptx, prx) = bounded::<Progress>(1);
    let handle = std::thread::Builder::new()
        .name("biofilm-sim".into())
        .spawn(move || simulate(model, logger, cfg, controls, ptx))
        .expect("spawning the simulation thread");
    for p in prx {
        on_progress(&p);
    }
    match handle.join() {
        Ok(r) => r,
        Err(panic) => std::panic::resume_unwind(panic),
    }
}

fn simulate(
    mut model: Box<dyn Model>,
    mut logger: Option<Logger>,
    cfg: RunConfig,
    controls: Receiver<Control>,
    progress: Sender<Progress>,
) -> (Box<dyn Model>, RunOutcome) {
    if let Some(l) = logger.as_mut() {
        l.log_static(model.static_items());
    }
    log_frame(&mut logger, model.as_mut(), 0);
    let start = Instant::now();
    let mut last_report = Instant::now();
    let report_every = Duration::from_millis(200);
    let (mut step, mut diverged, mut interrupted) = (0u64, None, false);
    let mut paused = cfg.start_paused;
    let mut pending_steps = 0u64;
    let mut log_every = cfg.log_every.max(1);
    let mut log_interval = cfg.log_interval;
    let mut next_log_time = model.time() + log_interval;
    let mut last_logged = 0u64;
    let send_progress = |model: &dyn Model, step: u64, paused: bool| {
        let wall = start.elapsed().as_secs_f64().max(1e-9);
        let _ = progress.try_send(Progress {
            step,
            time: model.time(),
            steps_per_s: step as f64 / wall,
            status: model.status(),
            paused,
        });
    };
    'run: while step < cfg.steps {
        if cfg.stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        // Controls: checked every step while paused, every 64 steps otherwise.
        if paused || step % 64 == 0 {
            loop {
                let msg = if paused && pending_steps == 0 {
                    match controls.recv_timeout(Duration::from_millis(100)) {
                        Ok(m) => Some(m),
                        Err(crossbeam::channel::RecvTimeoutError::Timeout) => {
                            if cfg.stop.load(Ordering::Relaxed) {
                                interrupted = true;
                                break 'run;
                            }
                            send_progress(model.as_ref(), step, paused);
                            continue;
                        }
                        Err(crossbeam::channel::RecvTimeoutError::Disconnected) => {
                            // Nobody can resume us: carry on.
                            paused = false;
                            None
                        }
                    }
                } else {
                    match controls.try_recv() {
                        Ok(m) => Some(m),
                        Err(TryRecvError::Empty) | Err(TryRecvError::Disconnected) => None,
                    }
                };
                match msg {
                    None => break,
                    Some(Control::Pause) => paused = true,
                    Some(Control::Resume) => paused = false,
                    Some(Control::TogglePause) => paused = !paused,
                    Some(Control::Step) => pending_steps += 1,
                    Some(Control::Faster) => {
                        log_every = (log_every / 2).max(1);
                        log_interval *= 0.5;
                    }
                    Some(Control::Slower) => {
                        log_every = log_every.saturating_mul(2);
                        log_interval *= 2.0;
                    }
                    Some(Control::Snapshot) => snapshot(model.as_mut(), step, cfg.snapshot_prefix.as_deref()),
                    Some(Control::Quit) => {
                        interrupted = true;
                        break 'run;
                    }
                }
                if paused && pending_steps == 0 {
                    send_progress(model.as_ref(), step, paused);
                }
                if !paused || pending_steps > 0 {
                    break;
                }
            }
            if paused {
                pending_steps = pending_steps.saturating_sub(1);
            }
        }
        let t0 = model.time();
        if let Err(error) = model.step() {
            diverged = Some(Diverged { step: step + 1, time: t0, error });
            break;
        }
        step += 1;
        let due = if log_interval > 0.0 {
            let due = model.time() >= next_log_time - 1e-9 * log_interval;
            if due {
                next_log_time = ((model.time() / log_interval).round() + 1.0) * log_interval;
            }
            due
        } else {
            step % log_every == 0
        };
        if due || paused {
            log_frame(&mut logger, model.as_mut(), step);
            last_logged = step;
        }
        if step % 16 == 0 && last_report.elapsed() >= report_every {
            last_report = Instant::now();
            send_progress(model.as_ref(), step, paused);
        }
    }
    let wall = start.elapsed();
    if last_logged != step && diverged.is_none() {
        log_frame(&mut logger, model.as_mut(), step);
    }
    if let (Some(l), Some(d)) = (logger.as_mut(), &diverged) {
        l.send(Frame {
            step: d.step,
            time: d.time,
            items: vec![Item::Text { path: "log".into(), text: d.to_string(), warning: true }],
        });
    }
    send_progress(model.as_ref(), step, false);
    drop(progress);
    let logger = logger.map(Logger::finish).unwrap_or_default();
    let time = model.time();
    (model, RunOutcome { steps: step, time, wall, diverged, interrupted, logger })
}
