//! `biofilm run`: the run path in named steps, from the command line to
//! the summary (`docs/architecture.md`, "How a run flows").

use super::files::{check_output, on_path, timestamp};
use super::sinks::{Display, SinkFlags, SinkPlan, plan_sinks};
use super::{DivergedError, Interrupted, build_model, input, install_signal_handler, load_spec};
use crate::cli::{BackpressureArg, OpenAt, RunArgs};
use crate::models::BuildMode;
use crate::preset::SceneSpec;
use crate::sim::{self, Control, Model, ProgressMode, RunConfig, RunOutcome};
use crate::viz::logger::{self, Backpressure, CsvSink, Logger, LoggerError, Sinks};
use anyhow::{Context, Result};
use serde_json::{Value, json};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Runs a preset: load and validate, check the outputs, choose the sinks,
/// build the model, start the logger, step, report.
pub(super) fn run(args: RunArgs) -> Result<()> {
    let spec = load_spec(&args.preset, &overrides(&args))?;
    for w in &spec.warnings {
        eprintln!("warning: {w}");
    }
    check_outputs(&args)?;
    let plan = choose_sinks(&args, &spec)?;
    let model = build_model(&spec, BuildMode::Run)?;
    let (logger, viewer_port) = start_logger(&args, &spec, &plan.sinks, model.as_ref())?;
    let (mut model, outcome) = step(&args, &spec, model, logger);
    report(&args, &spec, model.as_mut(), &outcome, &plan.sinks, viewer_port)
}

/// The flags that set preset keys, as `--set` overrides.
fn overrides(args: &RunArgs) -> Vec<String> {
    let mut sets = args.set.clone();
    sets.extend(args.steps.map(|n| format!("steps={n}")));
    sets.extend(args.seed.map(|s| format!("seed={s}")));
    sets.extend(args.log_every.map(|n| format!("log_every={n}")));
    sets.extend(args.record_every.map(|t| format!("log_interval={t}")));
    sets
}

/// Every output file can be written, before anything runs.
fn check_outputs(args: &RunArgs) -> Result<()> {
    if let Some(p) = &args.summary {
        check_output(p, args.force, "--summary")?;
    }
    if let Some(p) = &args.csv {
        check_output(p, args.force, "--csv")?;
    }
    if let Some(p) = &args.save {
        if p.extension().and_then(|e| e.to_str()) != Some("rrd") {
            return Err(input(format!("--save {}: the file name must end in .rrd", p.display())));
        }
        check_output(p, args.force, "--save")?;
    }
    if args.paused && (args.headless || !std::io::stdin().is_terminal()) {
        return Err(input(
            "--paused needs the terminal controls to resume (space), which need a terminal on standard input and no --headless",
        ));
    }
    Ok(())
}

/// The sinks ([`plan_sinks`]), with a default file under `recordings/`.
fn choose_sinks(args: &RunArgs, spec: &SceneSpec) -> Result<SinkPlan> {
    let flags = SinkFlags {
        save: args.save.clone(),
        spawn: args.spawn,
        connect: args.connect.clone(),
        headless: args.headless,
        no_save: args.no_save,
    };
    let default_file =
        || PathBuf::from("recordings").join(format!("{}-{}.rrd", spec.name.replace('/', "-"), timestamp()));
    let mut plan = plan_sinks(&flags, on_path("rerun"), &Display::detect(), default_file).map_err(input)?;
    plan.sinks.memory_limit = Some(args.memory_limit.clone());
    if plan.default_file
        && let Some(p) = &plan.sinks.save
    {
        std::fs::create_dir_all("recordings").context("creating recordings/")?;
        check_output(p, false, "the recording")?;
    }
    for n in &plan.notes {
        eprintln!("note: {n}");
    }
    if plan.default_file
        && let Some(p) = &plan.sinks.save
    {
        eprintln!("note: saving the run to {} (open it with `rerun {}`)", p.display(), p.display());
    }
    Ok(plan)
}

/// Opens the recording and the CSV file and starts the logger thread;
/// no logger when nothing is recorded. Returns the spawned viewer's port.
fn start_logger(
    args: &RunArgs,
    spec: &SceneSpec,
    sinks: &Sinks,
    model: &dyn Model,
) -> Result<(Option<Logger>, Option<u16>)> {
    let csv = match &args.csv {
        Some(p) => {
            Some(CsvSink::create(p).map_err(|e| input(format!("--csv {}: cannot create it: {e}", p.display())))?)
        }
        None => None,
    };
    if sinks.is_empty() && csv.is_none() {
        return Ok((None, None));
    }
    let (rec, port) = if sinks.is_empty() {
        (None, None)
    } else {
        let follow = sinks.spawn || sinks.connect.is_some() || args.open_at == OpenAt::End;
        let (rec, port) = logger::open_recording(&spec.name, sinks, &model.layout(), follow).map_err(|e| match e {
            LoggerError::File(_) | LoggerError::Url { .. } | LoggerError::Spawn(_) => input(e.to_string()),
            other => anyhow::anyhow!(other),
        })?;
        (Some(rec), port)
    };
    let policy = match args.backpressure {
        Some(BackpressureArg::Block) => Backpressure::Block,
        Some(BackpressureArg::Drop) => Backpressure::Drop,
        None if sinks.save.is_some() => Backpressure::Block,
        None => Backpressure::Drop,
    };
    Ok((Some(Logger::start(rec, sinks.save.clone(), csv, 64, policy)), port))
}

/// Steps the model on the simulation thread with progress and terminal controls.
fn step(
    args: &RunArgs,
    spec: &SceneSpec,
    model: Box<dyn Model>,
    logger: Option<Logger>,
) -> (Box<dyn Model>, RunOutcome) {
    let stop = Arc::new(AtomicBool::new(false));
    install_signal_handler(stop.clone());
    let interactive = !args.headless && std::io::stderr().is_terminal();
    let progress = if interactive { ProgressMode::Bar } else { ProgressMode::Lines };
    let p = &spec.preset;
    let cfg = RunConfig {
        steps: p.steps,
        log_every: p.log_every,
        log_interval: p.log_interval,
        items_every: p.items_every,
        stop,
        progress,
        start_paused: args.paused,
        snapshot_prefix: Some(PathBuf::from("snapshots").join(spec.name.replace('/', "-"))),
    };
    let (ctl_tx, ctl_rx) = crossbeam::channel::unbounded::<Control>();
    let keys = if args.headless { None } else { crate::keys::KeyReader::start(ctl_tx) };
    if keys.is_some() {
        eprintln!("{}", crate::keys::HELP);
    }
    let mut display = crate::progress::Display::new(progress, p.steps, p.dt);
    let result = sim::run(model, logger, cfg, ctl_rx, |p| display.update(p));
    drop(keys);
    display.finish();
    result
}

/// Writes the summary, says where the recording is (and whether the viewer
/// is still there), and turns the outcome into the exit status.
fn report(
    args: &RunArgs,
    spec: &SceneSpec,
    model: &mut dyn Model,
    outcome: &RunOutcome,
    sinks: &Sinks,
    viewer_port: Option<u16>,
) -> Result<()> {
    let summary = summary(spec, model, outcome, sinks);
    if let Some(p) = &args.summary {
        let text = serde_json::to_string_pretty(&summary).context("encoding the summary")?;
        std::fs::write(p, text + "\n").with_context(|| format!("writing {}", p.display()))?;
    }
    if let Some(port) = viewer_port
        && !logger::viewer_listening(port)
    {
        let saved = sinks
            .save
            .as_ref()
            .map_or("nothing else recorded the run".into(), |s| format!("the run is saved in {}", s.display()));
        eprintln!("note: the viewer (port {port}) is gone or could not be reached; {saved}");
    }
    if let Some(s) = &sinks.save {
        eprintln!(
            "saved {} ({} frames); open it with `rerun {}`",
            s.display(),
            outcome.logger.frames_logged,
            s.display()
        );
    }
    if outcome.logger.frames_dropped > 0 {
        eprintln!(
            "note: {} of {} frames were dropped because the logger fell behind",
            outcome.logger.frames_dropped, outcome.logger.frames_sent
        );
    }
    if let Some(d) = &outcome.diverged {
        return Err(DivergedError(d.to_string()).into());
    }
    if outcome.interrupted {
        let saved = sinks.save.as_ref().map(|p| p.display().to_string());
        return Err(Interrupted { step: outcome.steps, saved }.into());
    }
    Ok(())
}

/// The `--summary` document: the common keys (`docs/cli.md`) plus the model's.
pub fn summary(spec: &SceneSpec, model: &mut dyn Model, o: &RunOutcome, sinks: &Sinks) -> Value {
    let mut m = model.summary();
    let wall = o.wall.as_secs_f64();
    m.insert("preset".into(), json!(spec.name));
    m.insert("steps".into(), json!(o.steps));
    m.insert("sim_time".into(), json!(o.time));
    m.insert("wall_s".into(), json!(wall));
    m.insert("steps_per_s".into(), json!(if wall > 0.0 { o.steps as f64 / wall } else { 0.0 }));
    m.insert("effects".into(), json!(spec.preset.effects.iter().map(|e| e.to_string()).collect::<Vec<_>>()));
    m.insert("stages".into(), json!(model.stages()));
    m.insert("diverged".into(), json!(o.diverged.is_some()));
    if let Some(d) = &o.diverged {
        m.insert("divergence".into(), json!(d.to_string()));
    }
    m.insert("interrupted".into(), json!(o.interrupted));
    m.insert("seed".into(), json!(spec.preset.seed));
    m.insert("frames_logged".into(), json!(o.logger.frames_logged));
    m.insert("frames_dropped".into(), json!(o.logger.frames_dropped));
    if let Some(s) = &sinks.save {
        m.insert("recording".into(), json!(s.display().to_string()));
    }
    Value::Object(m)
}
