//! Steps a model on a simulation thread, hands frames to the logger at the
//! requested cadence, reports progress, and stops cleanly on Ctrl-C, on a
//! divergence, or when asked to.
//!
//! The simulation thread owns the model and the logger handle; the calling
//! thread only shows progress and forwards controls, so a slow terminal or
//! viewer never slows the physics. The loop is: poll the controls
//! (`Controls::poll`), step, log a frame when one is due
//! (`Controls::frame_due`), report progress a few times a second.

use super::{Diverged, Model};
use crate::viz::{Frame, Item, Logger, LoggerStats};
use crossbeam::channel::{Receiver, RecvTimeoutError, Sender, bounded};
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
    /// Logged frames per frame that carries the drawn items (images,
    /// meshes, centrelines); the frames between carry the metrics only.
    /// The first and the last frame always carry them. 1: every frame.
    pub items_every: u64,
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
    /// The model's status numbers ([`Model::status`]).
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

/// The current state as a frame; the drawn items only when `items`.
pub fn capture(model: &mut dyn Model, step: u64, items: bool) -> Frame {
    let drawn = if items { model.frame() } else { Vec::new() };
    Frame { step, time: model.time(), items: drawn, metrics: model.metrics() }
}

fn log_frame(logger: &mut Option<Logger>, model: &mut dyn Model, step: u64, with_items: bool) {
    if let Some(l) = logger.as_mut() {
        let items = with_items && l.wants_items();
        l.send(capture(model, step, items));
    }
}

/// The drawn items alone (no metrics: the CSV skips the frame), for a
/// last frame whose metrics were already logged without them.
fn log_items(logger: &mut Option<Logger>, model: &mut dyn Model, step: u64) {
    if let Some(l) = logger.as_mut().filter(|l| l.wants_items()) {
        l.send(Frame { step, time: model.time(), items: model.frame(), metrics: Vec::new() });
    }
}

/// Writes the model's current state to `<prefix>-step<step>.rrd`, reporting on stderr.
fn snapshot(model: &mut dyn Model, step: u64, prefix: Option<&std::path::Path>) {
    let Some(prefix) = prefix else {
        eprintln!("note: snapshots are off for this run");
        return;
    };
    let path = std::path::PathBuf::from(format!("{}-step{step}.rrd", prefix.display()));
    let frame = capture(model, step, true);
    match crate::viz::logger::write_snapshot(&path, &model.layout(), &model.static_items(), &frame) {
        Ok(()) => eprintln!("snapshot of step {step} saved to {}", path.display()),
        Err(e) => eprintln!("warning: no snapshot: {e}"),
    }
}

/// What the loop must do after the controls were polled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Poll {
    /// Take the next step.
    Step,
    /// Stop (a signal or a Quit control).
    Quit,
    /// Save a snapshot, then poll again.
    Snapshot,
}

/// The run's live controls: pause, single steps while paused, and the
/// logging cadence (in steps, or in simulated time when `log_interval > 0`).
struct Controls {
    paused: bool,
    pending_steps: u64,
    log_every: u64,
    log_interval: f64,
    next_log_time: f64,
    items_every: u64,
    /// Frames logged since the start (the first carries the items).
    frames: u64,
}

impl Controls {
    fn new(cfg: &RunConfig, t0: f64) -> Self {
        Self {
            paused: cfg.start_paused,
            pending_steps: 0,
            log_every: cfg.log_every.max(1),
            log_interval: cfg.log_interval,
            next_log_time: t0 + cfg.log_interval,
            items_every: cfg.items_every.max(1),
            frames: 1,
        }
    }

    /// Applies the waiting control messages. While paused with no single
    /// step pending it waits for one, calling `idle` every 100 ms (to keep
    /// the progress display alive and to notice `stop`). A snapshot request
    /// returns at once; the caller saves it and polls again.
    fn poll(&mut self, rx: &Receiver<Control>, stop: &AtomicBool, mut idle: impl FnMut(bool)) -> Poll {
        loop {
            let msg = if self.paused && self.pending_steps == 0 {
                match rx.recv_timeout(Duration::from_millis(100)) {
                    Ok(m) => Some(m),
                    Err(RecvTimeoutError::Timeout) => {
                        if stop.load(Ordering::Relaxed) {
                            return Poll::Quit;
                        }
                        idle(self.paused);
                        continue;
                    }
                    Err(RecvTimeoutError::Disconnected) => {
                        // Nobody can resume us: carry on.
                        self.paused = false;
                        None
                    }
                }
            } else {
                rx.try_recv().ok()
            };
            match msg {
                None => break,
                Some(Control::Quit) => return Poll::Quit,
                Some(Control::Snapshot) => return Poll::Snapshot,
                Some(m) => self.apply(m),
            }
            if self.paused && self.pending_steps == 0 {
                idle(self.paused);
            } else {
                break;
            }
        }
        if self.paused {
            self.pending_steps = self.pending_steps.saturating_sub(1);
        }
        Poll::Step
    }

    fn apply(&mut self, m: Control) {
        match m {
            Control::Pause => self.paused = true,
            Control::Resume => self.paused = false,
            Control::TogglePause => self.paused = !self.paused,
            Control::Step => self.pending_steps += 1,
            Control::Faster => {
                self.log_every = (self.log_every / 2).max(1);
                self.log_interval *= 0.5;
            }
            Control::Slower => {
                self.log_every = self.log_every.saturating_mul(2);
                self.log_interval *= 2.0;
            }
            Control::Snapshot | Control::Quit => {}
        }
    }

    /// True when a frame is due after `step` steps at simulated time `t`
    /// (every step while paused, so single steps show).
    fn frame_due(&mut self, step: u64, t: f64) -> bool {
        if self.paused {
            return true;
        }
        if self.log_interval <= 0.0 {
            return step.is_multiple_of(self.log_every);
        }
        let due = t >= self.next_log_time - 1e-9 * self.log_interval;
        if due {
            self.next_log_time = ((t / self.log_interval).round() + 1.0) * self.log_interval;
        }
        due
    }

    /// Whether the frame being logged carries the drawn items (always
    /// while paused, so single steps show); counts the frame.
    fn items_due(&mut self) -> bool {
        let due = self.paused || self.frames.is_multiple_of(self.items_every);
        self.frames += 1;
        due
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
        // The loop runs on a rayon worker, so the models' parallel passes
        // split work from inside the pool instead of injecting every pass
        // into it and sleeping until it is done (docs/performance.md,
        // "Logging overhead": 11–26% faster runs of the pooled scenes).
        .spawn(move || rayon::scope(|_| simulate(model, logger, cfg, controls, ptx)))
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
    if let Some(l) = logger.as_mut().filter(|l| l.wants_items()) {
        l.log_static(model.static_items());
    }
    log_frame(&mut logger, model.as_mut(), 0, true);
    let start = Instant::now();
    let report = |model: &dyn Model, step: u64, paused: bool| {
        let wall = start.elapsed().as_secs_f64().max(1e-9);
        let status = model.status();
        let _ =
            progress.try_send(Progress { step, time: model.time(), steps_per_s: step as f64 / wall, status, paused });
    };
    let mut last_report = Instant::now();
    let (mut step, mut diverged, mut interrupted) = (0u64, None, false);
    // Steps of the last frame logged and of the last one with items.
    let (mut last_logged, mut last_items) = (0u64, 0u64);
    let mut ctl = Controls::new(&cfg, model.time());
    while step < cfg.steps {
        if cfg.stop.load(Ordering::Relaxed) {
            interrupted = true;
            break;
        }
        // Controls: every step while paused, every 64 steps otherwise.
        if ctl.paused || step.is_multiple_of(64) {
            let quit = loop {
                match ctl.poll(&controls, &cfg.stop, |paused| report(model.as_ref(), step, paused)) {
                    Poll::Step => break false,
                    Poll::Quit => break true,
                    Poll::Snapshot => snapshot(model.as_mut(), step, cfg.snapshot_prefix.as_deref()),
                }
            };
            if quit {
                interrupted = true;
                break;
            }
        }
        let t0 = model.time();
        if let Err(error) = model.step() {
            diverged = Some(Diverged { step: step + 1, time: t0, error });
            break;
        }
        step += 1;
        if ctl.frame_due(step, model.time()) {
            let items = ctl.items_due();
            log_frame(&mut logger, model.as_mut(), step, items);
            last_logged = step;
            if items {
                last_items = step;
            }
        }
        if step.is_multiple_of(16) && last_report.elapsed() >= Duration::from_millis(200) {
            last_report = Instant::now();
            report(model.as_ref(), step, ctl.paused);
        }
    }
    let wall = start.elapsed();
    if diverged.is_none() {
        if last_logged != step {
            log_frame(&mut logger, model.as_mut(), step, true);
        } else if last_items != step {
            log_items(&mut logger, model.as_mut(), step);
        }
    }
    if let (Some(l), Some(d)) = (logger.as_mut(), &diverged) {
        let text = Item::Text { path: "log".into(), text: d.to_string(), warning: true };
        l.send(Frame { step: d.step, time: d.time, items: vec![text], metrics: Vec::new() });
    }
    report(model.as_ref(), step, false);
    drop(progress);
    let logger = logger.map(Logger::finish).unwrap_or_default();
    let time = model.time();
    (model, RunOutcome { steps: step, time, wall, diverged, interrupted, logger })
}
