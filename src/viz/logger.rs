//! The logger thread: it owns the Rerun `RecordingStream` and turns plain
//! [`Frame`]s into archetypes on the `step` and `sim_time` timelines.
//!
//! The simulation thread hands frames over a bounded crossbeam channel.
//! With [`Backpressure::Drop`] it never waits: a frame that does not fit
//! is dropped and counted. With [`Backpressure::Block`] it waits for room,
//! so a file gets every frame. (The Rerun SDK itself queues data per sink,
//! so a slow viewer never slows the logger thread down.)

use super::blueprint::blueprint;
use super::frame::{Colormap, Fill, Frame, Item};
use super::layout::Layout;
use crossbeam::channel::{Receiver, Sender, TrySendError, bounded};
use rerun::RecordingStream;
use std::path::{Path, PathBuf};
use std::thread::JoinHandle;

/// Where the recording goes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sinks {
    /// Save to this `.rrd` file.
    pub save: Option<PathBuf>,
    /// Spawn a viewer (the `rerun` binary on PATH).
    pub spawn: bool,
    /// Connect to a running viewer at this gRPC URL.
    pub connect: Option<String>,
    /// Memory limit passed to a spawned viewer (e.g. `"2GiB"`).
    pub memory_limit: Option<String>,
}

impl Sinks {
    /// True when no sink is requested (nothing will be recorded).
    pub fn is_empty(&self) -> bool {
        self.save.is_none() && !self.spawn && self.connect.is_none()
    }
}

/// What to do when the logger falls behind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backpressure {
    /// Wait for room: every frame is logged.
    #[default]
    Block,
    /// Drop the frame and count it: the simulation never waits.
    Drop,
}

/// The logger could not start.
#[derive(Debug, thiserror::Error)]
pub enum LoggerError {
    /// The recording stream could not be created.
    #[error("cannot create the recording: {0}")]
    Recording(#[from] rerun::RecordingStreamError),
    /// The viewer could not be spawned.
    #[error("cannot start the Rerun viewer: {0}")]
    Spawn(#[from] rerun::SpawnError),
    /// A file sink could not be opened.
    #[error("cannot open the recording file: {0}")]
    File(#[from] rerun::sink::FileSinkError),
    /// A snapshot's folder could not be created, or its file not completed.
    #[error("snapshot {path}: {reason}")]
    Snapshot {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// A gRPC URL was malformed.
    #[error("bad viewer URL `{url}`: {reason}")]
    Url {
        /// The URL.
        url: String,
        /// Why.
        reason: String,
    },
}

/// Counts reported when the logger stops.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoggerStats {
    /// Frames handed to the logger.
    pub frames_sent: u64,
    /// Frames dropped because the channel was full.
    pub frames_dropped: u64,
    /// Frames written to the recording.
    pub frames_logged: u64,
}

enum Msg {
    Static(Vec<Item>),
    Frame(Frame),
}

/// Writes the `metrics/*` scalars of every frame as CSV rows (`step`,
/// `sim_time`, then one column per metric, in the order of the first frame).
pub struct CsvSink {
    out: std::io::BufWriter<std::fs::File>,
    columns: Option<Vec<String>>,
}

impl CsvSink {
    /// Creates (truncates) the file.
    pub fn create(path: &std::path::Path) -> std::io::Result<Self> {
        Ok(Self { out: std::io::BufWriter::new(std::fs::File::create(path)?), columns: None })
    }

    fn write(&mut self, f: &Frame) -> std::io::Result<()> {
        use std::io::Write as _;
        let metrics = &f.metrics;
        if metrics.is_empty() {
            return Ok(());
        }
        let cols = self.columns.get_or_insert_with(|| metrics.iter().map(|(n, _)| n.to_string()).collect());
        if f.step == 0 || self.out.get_ref().metadata().map(|m| m.len()).unwrap_or(0) == 0 {
            writeln!(self.out, "step,sim_time,{}", cols.join(","))?;
        }
        write!(self.out, "{},{:e}", f.step, f.time)?;
        for c in cols.iter() {
            match metrics.iter().find(|(n, _)| n == c) {
                Some((_, v)) => write!(self.out, ",{v:e}")?,
                None => write!(self.out, ",")?,
            }
        }
        writeln!(self.out)?;
        self.out.flush()
    }
}

/// Handle to a running logger thread.
pub struct Logger {
    tx: Option<Sender<Msg>>,
    recording: bool,
    handle: Option<JoinHandle<u64>>,
    policy: Backpressure,
    stats: LoggerStats,
}

/// How long the final flush waits for a viewer.
pub const FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(10);

/// Builds the recording stream for `sinks` with the layout's blueprint.
/// Returns the stream and, when a viewer was spawned, the local port it
/// listens on (to tell later whether it is still there).
pub fn open_recording(
    name: &str,
    sinks: &Sinks,
    layout: &Layout,
    follow: bool,
) -> Result<(RecordingStream, Option<u16>), LoggerError> {
    let builder =
        rerun::RecordingStreamBuilder::new("biofilm").recording_name(name).with_blueprint(blueprint(layout, follow));
    let mut list: Vec<Box<dyn rerun::sink::LogSink>> = Vec::new();
    if let Some(path) = &sinks.save {
        list.push(Box::new(rerun::sink::FileSink::new(path)?));
    }
    let mut spawned = None;
    if sinks.spawn {
        let mut opts = rerun::SpawnOptions::default();
        if let Some(m) = &sinks.memory_limit {
            opts.memory_limit = m.clone();
        }
        let port = rerun::spawn(&opts)?.port;
        list.push(Box::new(grpc_sink(&format!("rerun+http://127.0.0.1:{port}/proxy"))?));
        spawned = Some(port);
    }
    if let Some(url) = &sinks.connect {
        list.push(Box::new(grpc_sink(url)?));
    }
    Ok((builder.set_sinks(list)?, spawned))
}

/// True when something accepts connections on the local `port` (a viewer
/// that has died or never opened its window does not).
pub fn viewer_listening(port: u16) -> bool {
    let addr = std::net::SocketAddr::from(([127, 0, 0, 1], port));
    std::net::TcpStream::connect_timeout(&addr, std::time::Duration::from_millis(500)).is_ok()
}

fn grpc_sink(url: &str) -> Result<rerun::sink::GrpcSink, LoggerError> {
    let uri = url
        .parse()
        .map_err(|e: rerun::external::re_uri::Error| LoggerError::Url { url: url.into(), reason: e.to_string() })?;
    Ok(rerun::sink::GrpcSink::new(uri))
}

impl Logger {
    /// Starts the logger thread on an open recording and/or a CSV file.
    /// `file` is the recording's file sink, if it has one (named in the
    /// messages when a viewer cannot be flushed).
    pub fn start(
        rec: Option<RecordingStream>,
        file: Option<PathBuf>,
        csv: Option<CsvSink>,
        capacity: usize,
        policy: Backpressure,
    ) -> Self {
        let (tx, rx) = bounded(capacity.max(1));
        let recording = rec.is_some();
        let handle = std::thread::Builder::new()
            .name("biofilm-logger".into())
            .spawn(move || run(rec, file, csv, rx))
            .expect("spawning the logger thread");
        Self { tx: Some(tx), recording, handle: Some(handle), policy, stats: LoggerStats::default() }
    }

    /// True when frames are drawn into a recording; false when only the
    /// metrics are written (a CSV file), so drawing can be skipped.
    pub fn wants_items(&self) -> bool {
        self.recording
    }

    /// Logs items once, as static data (geometry that never changes).
    pub fn log_static(&mut self, items: Vec<Item>) {
        if let Some(tx) = &self.tx {
            // Static data is never dropped.
            let _ = tx.send(Msg::Static(items));
        }
    }

    /// Hands a frame to the logger according to the backpressure policy.
    pub fn send(&mut self, frame: Frame) {
        let Some(tx) = &self.tx else { return };
        self.stats.frames_sent += 1;
        match self.policy {
            Backpressure::Block => {
                if tx.send(Msg::Frame(frame)).is_err() {
                    self.stats.frames_dropped += 1;
                }
            }
            Backpressure::Drop => match tx.try_send(Msg::Frame(frame)) {
                Ok(()) => {}
                Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => self.stats.frames_dropped += 1,
            },
        }
    }

    /// Frames sent and dropped so far.
    pub fn stats(&self) -> LoggerStats {
        self.stats
    }

    /// Closes the channel, waits for the logger to write everything, flushes
    /// and finalises the recording.
    pub fn finish(mut self) -> LoggerStats {
        self.shutdown();
        self.stats
    }

    fn shutdown(&mut self) {
        self.tx = None;
        if let Some(h) = self.handle.take() {
            self.stats.frames_logged = h.join().unwrap_or(0);
        }
    }
}

impl Drop for Logger {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn run(rec: Option<RecordingStream>, file: Option<PathBuf>, mut csv: Option<CsvSink>, rx: Receiver<Msg>) -> u64 {
    let mut logged = 0;
    let mut images = LastImages::default();
    for msg in rx {
        match msg {
            Msg::Static(items) => {
                if let Some(rec) = &rec {
                    for it in &items {
                        log_item(rec, it, true);
                    }
                }
            }
            Msg::Frame(f) => {
                if let Some(rec) = &rec {
                    rec.set_time_sequence("step", f.step as i64);
                    rec.set_duration_secs("sim_time", f.time);
                    for it in &f.items {
                        if images.unchanged(it) {
                            continue;
                        }
                        log_item(rec, it, false);
                    }
                    log_metrics(rec, &f.metrics);
                }
                if let Some(c) = csv.as_mut()
                    && let Err(e) = c.write(&f)
                {
                    eprintln!("warning: writing the metrics CSV failed: {e}; no more rows will be written");
                    csv = None;
                }
                logged += 1;
            }
        }
    }
    // A viewer that has stalled (accepted the connection, reads nothing)
    // must not hold the run's exit. The file sink is first in the sink
    // list, so the flush writes the file out before a viewer gets
    // FLUSH_TIMEOUT to catch up. Dropping the stream closes the sinks in
    // the same order (the file's footer first) and then waits for the
    // viewer connection to finish, which a stalled viewer never does: the
    // drop runs on its own thread and is waited for up to FLUSH_TIMEOUT.
    let file_note = match &file {
        Some(p) => format!("the file {} is complete", p.display()),
        None => "nothing else was recording this run".to_string(),
    };
    if let Some(rec) = rec {
        if let Err(e) = rec.flush_with_timeout(FLUSH_TIMEOUT) {
            eprintln!("warning: flushing the recording to the viewer failed: {e}; {file_note}");
        }
        let (done_tx, done_rx) = crossbeam::channel::bounded::<()>(1);
        let dropper = std::thread::Builder::new().name("biofilm-close".into()).spawn(move || {
            drop(rec);
            let _ = done_tx.send(());
        });
        if dropper.is_ok() && done_rx.recv_timeout(FLUSH_TIMEOUT).is_err() {
            eprintln!(
                "warning: the viewer did not close its connection within {FLUSH_TIMEOUT:?}; not waiting for it ({file_note})"
            );
        }
    }
    logged
}

/// The image last logged at each path: an image equal to it (same field,
/// range and colour map) is not logged again, since the viewer shows the
/// latest one anyway (a film's residual strain, fixed for the run, is
/// logged once). Kept by the logger thread, so a frame dropped on the way
/// cannot leave an image out.
#[derive(Default)]
struct LastImages(std::collections::HashMap<String, Item>);

impl LastImages {
    /// True when `item` is an image equal to the last one at its path;
    /// otherwise remembers it (images only) and returns false.
    fn unchanged(&mut self, item: &Item) -> bool {
        let Item::Image { path, .. } = item else { return false };
        if self.0.get(path) == Some(item) {
            return true;
        }
        self.0.insert(path.clone(), item.clone());
        false
    }
}

/// Writes the current state as its own recording: the static geometry, one
/// frame and the scene's blueprint (the terminal's snapshot key).
pub fn write_snapshot(path: &Path, layout: &Layout, statics: &[Item], frame: &Frame) -> Result<(), LoggerError> {
    let fail = |reason: String| LoggerError::Snapshot { path: path.display().to_string(), reason };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    }
    let rec = rerun::RecordingStreamBuilder::new("biofilm")
        .recording_name(format!("snapshot at step {}", frame.step))
        .with_blueprint(blueprint(layout, true))
        .save(path)?;
    for it in statics {
        log_item(&rec, it, true);
    }
    rec.set_time_sequence("step", frame.step as i64);
    rec.set_duration_secs("sim_time", frame.time);
    for it in &frame.items {
        log_item(&rec, it, false);
    }
    log_metrics(&rec, &frame.metrics);
    rec.flush_blocking().map_err(|e| fail(e.to_string()))
}

/// Each metric as a scalar at `metrics/<name>`.
fn log_metrics(rec: &RecordingStream, metrics: &[(&'static str, f64)]) {
    for (name, v) in metrics {
        if let Err(e) = rec.log(format!("metrics/{name}"), &rerun::Scalars::single(*v)) {
            eprintln!("warning: logging `metrics/{name}` failed: {e}");
        }
    }
}

fn log_item(rec: &RecordingStream, item: &Item, is_static: bool) {
    let path = item.path().to_owned();
    let res = match item {
        Item::LineStrips { strips, radius, colors, .. } => {
            let a = rerun::LineStrips3D::new(strips.iter().map(|s| s.iter().copied()))
                .with_radii([*radius])
                .with_colors(colors.iter().map(|c| rerun::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])));
            emit(rec, path, &a, is_static)
        }
        Item::Points { points, radius, colors, .. } => {
            let a = rerun::Points3D::new(points.iter().copied())
                .with_radii([*radius])
                .with_colors(colors.iter().map(|c| rerun::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])));
            emit(rec, path, &a, is_static)
        }
        Item::Arrows { origins, vectors, color, .. } => {
            let a = rerun::Arrows3D::from_vectors(vectors.iter().copied())
                .with_origins(origins.iter().copied())
                .with_colors([rerun::Color::from_unmultiplied_rgba(color[0], color[1], color[2], color[3])]);
            emit(rec, path, &a, is_static)
        }
        Item::Scalar { value, .. } => emit(rec, path, &rerun::Scalars::single(*value), is_static),
        Item::Image { field, range, colormap, .. } => {
            let bytes: Vec<u8> = field.data.iter().flat_map(|v| (*v as f32).to_le_bytes()).collect();
            let format = rerun::ImageFormat::depth([field.nx as u32, field.ny as u32], rerun::ChannelDatatype::F32);
            let cm = match colormap {
                Colormap::Viridis => rerun::components::Colormap::Viridis,
                Colormap::Turbo => rerun::components::Colormap::Turbo,
            };
            let a = rerun::DepthImage::new(bytes, format).with_colormap(cm).with_depth_range([range[0], range[1]]);
            emit(rec, path, &a, is_static)
        }
        Item::Mesh { positions, triangles, colors, .. } => {
            // Only the parts given: the rest stays as logged before (static
            // triangles with per-frame vertices, for instance).
            let mut a = rerun::Mesh3D::update_fields();
            if !positions.is_empty() {
                a = a.with_vertex_positions(positions.iter().copied());
            }
            if !triangles.is_empty() {
                a = a.with_triangle_indices(triangles.iter().copied());
            }
            if !colors.is_empty() {
                a = a.with_vertex_colors(
                    colors.iter().map(|c| rerun::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])),
                );
            }
            emit(rec, path, &a, is_static)
        }
        Item::Boxes { centers, half_sizes, color, fill, .. } => {
            let mode = match fill {
                Fill::Wireframe => rerun::FillMode::MajorWireframe,
                Fill::Translucent => rerun::FillMode::TransparentFillMajorWireframe,
            };
            let a = rerun::Boxes3D::from_centers_and_half_sizes(centers.iter().copied(), half_sizes.iter().copied())
                .with_colors([rerun::Color::from_unmultiplied_rgba(color[0], color[1], color[2], color[3])])
                .with_fill_mode(mode);
            emit(rec, path, &a, is_static)
        }
        Item::Text { text, warning, .. } => {
            let level = if *warning { rerun::TextLogLevel::WARN } else { rerun::TextLogLevel::INFO };
            emit(rec, path, &rerun::TextLog::new(text.as_str()).with_level(level), is_static)
        }
        Item::Clear { .. } => emit(rec, path, &rerun::Clear::flat(), is_static),
    };
    if let Err(e) = res {
        eprintln!("warning: logging `{}` failed: {e}", item.path());
    }
}

fn emit(
    rec: &RecordingStream,
    path: String,
    a: &impl rerun::AsComponents,
    is_static: bool,
) -> rerun::RecordingStreamResult<()> {
    if is_static { rec.log_static(path, a) } else { rec.log(path, a) }
}
