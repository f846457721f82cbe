//! The command line: a contract that tests and scripts rely on
//! (`docs/cli.md`).

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// Simulate and watch biofilm mechanics: elastic rods in flows, wrinkling films on agar.
#[derive(Debug, Parser)]
#[command(name = "biofilm", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a scene: live in the Rerun viewer, saved to an .rrd file, or headless.
    Run(RunArgs),
    /// Parse and validate presets; print the scene, its groups and its stages.
    Check {
        /// Preset files or bundled preset names.
        #[arg(required = true)]
        presets: Vec<String>,
        /// Apply `KEY=VALUE` overrides before checking.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// List the bundled presets, or (`--keys`) every preset key with its
    /// unit, default and meaning.
    Presets(PresetsArgs),
    /// Accuracy against cost: sweep each knob of a model on a fixed case and
    /// write CSV, Markdown, PNG plots and a Rerun recording of the curves.
    Study(StudyArgs),
    /// Run a preset for every combination of a few keys' values (threads
    /// here, or a Slurm job array with `--backend slurm` and `sweep collect`)
    /// and write the table of final metrics, the metric curves (CSV, PNG)
    /// and one Rerun recording of all of them.
    Sweep(SweepArgs),
    /// Split-Bregman ROF TV denoising of a 2D field stored in a file
    /// (`.npy`, or raw little-endian f64 with `--shape NXxNY`).
    Denoise(DenoiseArgs),
}

/// `biofilm presets`.
#[derive(Debug, Args)]
pub struct PresetsArgs {
    /// Print the reference of every preset key (Markdown), generated from
    /// the parameter structs' documentation (`docs/presets.md`).
    #[arg(long)]
    pub keys: bool,
}

/// `biofilm study`.
#[derive(Debug, Args)]
pub struct StudyArgs {
    /// Which study.
    #[arg(value_enum)]
    pub what: crate::study::Which,
    /// Output folder (created if missing).
    #[arg(long, default_value = "study")]
    pub out: PathBuf,
    /// Fewer, cheaper settings (all studies in a few minutes; CI).
    #[arg(long)]
    pub quick: bool,
    /// Timed repeats per setting (default 1 with --quick, 3 otherwise).
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Overwrite existing result files in the output folder.
    #[arg(long)]
    pub force: bool,
}

/// `biofilm sweep`.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `collect` (or the internal `task`) instead of starting a sweep.
    #[command(subcommand)]
    pub action: Option<SweepAction>,
    /// Preset file or bundled preset name.
    #[arg(required = true)]
    pub preset: Option<String>,
    /// A swept key and its values, `KEY=V1,V2,...` (TOML values, as for
    /// `--set`; repeat for a grid): `--vary flow.eta=3000,30000`.
    #[arg(long = "vary", value_name = "KEY=V1,V2,...")]
    pub vary: Vec<String>,
    /// Independent members per combination: runs with seeds 0..N-1 (the
    /// axis `seed`), reduced to mean and std in ensemble.csv/.md.
    #[arg(long, value_name = "N")]
    pub ensemble: Option<usize>,
    /// Override a preset value in every run (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Steps per run (overrides the preset's `steps`).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Steps between recorded samples (default: the preset's `log_every`).
    #[arg(long)]
    pub every: Option<u64>,
    /// Runs at a time (local backend; default: the number of cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Keep only these metrics as curves (comma-separated; default all).
    #[arg(long, value_delimiter = ',')]
    pub metrics: Vec<String>,
    /// Summary keys shown in the printed table (comma-separated; default
    /// all; `runs.csv` always has all).
    #[arg(long, value_delimiter = ',')]
    pub table: Vec<String>,
    /// Output folder (default `sweep-<preset>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite existing result files in the output folder.
    #[arg(long)]
    pub force: bool,
    /// Where the runs happen: threads here, or a Slurm job array.
    #[arg(long, value_enum, default_value_t = SweepBackend::Local)]
    pub backend: SweepBackend,
    /// Slurm: the options of the job-array script.
    #[command(flatten)]
    pub slurm: SlurmArgs,
}

/// Where `biofilm sweep` runs the combinations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SweepBackend {
    /// Threads of this process (`--jobs`).
    Local,
    /// One Slurm array task per combination (writes the script; `--submit`).
    Slurm,
}

/// Options of `--backend slurm`.
#[derive(Debug, Args)]
pub struct SlurmArgs {
    /// Slurm partition (`#SBATCH --partition`).
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task, Slurm's format (`HH:MM:SS`, `D-HH:MM`, ...).
    #[arg(long, value_name = "HH:MM:SS")]
    pub time: Option<String>,
    /// Memory per task (`4G`, `500M`).
    #[arg(long, value_name = "M")]
    pub mem: Option<String>,
    /// CPUs per task (also the task's thread count). Default 1.
    #[arg(long, value_name = "C")]
    pub cpus_per_task: Option<u32>,
    /// Most tasks one array may have (default 1001, Slurm's default
    /// MaxArraySize); raise it to your cluster's MaxArraySize.
    #[arg(long, value_name = "K")]
    pub array_max: Option<usize>,
    /// At most this many tasks running at once (`--array=0-N%K`).
    #[arg(long, value_name = "K")]
    pub throttle: Option<usize>,
    /// Submit the script with sbatch (otherwise print the command).
    #[arg(long)]
    pub submit: bool,
}

/// `biofilm sweep collect|task`.
#[derive(Debug, Subcommand)]
pub enum SweepAction {
    /// Build runs.csv, runs.md, curves.csv, the PNGs and sweep.rrd (and the
    /// ensemble tables) from the tasks of a Slurm sweep, finished or not.
    Collect {
        /// The sweep directory (with spec.json).
        dir: PathBuf,
        /// Submit again the tasks that failed, were lost or never ran.
        #[arg(long)]
        resume: bool,
    },
    /// Run one combination of a sweep directory (what each array task runs).
    #[command(hide = true)]
    Task {
        /// The sweep directory (with spec.json).
        dir: PathBuf,
        /// Combination index (`$SLURM_ARRAY_TASK_ID`).
        index: usize,
    },
}

/// `biofilm denoise`.
#[derive(Debug, Args)]
pub struct DenoiseArgs {
    /// Input field: `.npy` (2D, float or int) or raw little-endian f64.
    pub input: PathBuf,
    /// Output file: `.npy`, or raw little-endian f64 for any other extension.
    pub output: PathBuf,
    /// Shape of a raw input, `NXxNY` (columns x rows, row-major, x fastest).
    #[arg(long, value_name = "NXxNY")]
    pub shape: Option<String>,
    /// `isotropic`, `anisotropic` or `paper_1d`.
    #[arg(long, default_value = "isotropic")]
    pub method: String,
    /// Fidelity weight μ (scikit-image's `weight`). Default 5.
    #[arg(long, default_value_t = 5.0)]
    pub mu: f64,
    /// Split penalty λ (convergence speed only). Default 10.
    #[arg(long, default_value_t = 10.0)]
    pub lambda: f64,
    /// Stop when the RMS change between iterations falls below this.
    #[arg(long, default_value_t = 1e-4)]
    pub tol: f64,
    /// Iteration cap.
    #[arg(long, default_value_t = 1000)]
    pub max_iter: usize,
    /// `auto` (Chambolle–Pock with `--target-error`, split Bregman
    /// otherwise), `split_bregman` or `chambolle_pock` (isotropic/anisotropic only).
    #[arg(long, default_value = "auto")]
    pub solver: String,
    /// Also stop once the certified RMS distance to the ROF minimiser is
    /// at most this (checked every ~10% of the iterations; pass `--tol 0`
    /// to stop on this alone).
    #[arg(long)]
    pub target_error: Option<f64>,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
}

/// When the logger falls behind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackpressureArg {
    /// Wait: every frame is logged (default when saving to a file).
    Block,
    /// Drop frames and count them: the simulation never waits (default for a viewer only).
    Drop,
}

/// `biofilm run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Preset file or bundled preset name (see `biofilm presets`).
    pub preset: String,
    /// Save the recording to this .rrd file (a run that streams to a viewer
    /// is saved under `recordings/` unless this or `--no-save` is given).
    #[arg(long, value_name = "FILE.rrd")]
    pub save: Option<PathBuf>,
    /// Do not save a viewer run to `recordings/` (it is then lost if the
    /// viewer goes away).
    #[arg(long)]
    pub no_save: bool,
    /// Spawn a Rerun viewer (the `rerun` binary: `pip install rerun-sdk==0.36.3`).
    #[arg(long)]
    pub spawn: bool,
    /// Stream to a running viewer (default URL rerun+http://127.0.0.1:9876/proxy).
    #[arg(long, value_name = "URL", num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    pub connect: Option<String>,
    /// No viewer and no terminal UI: a progress line on stderr (records only with --save).
    #[arg(long)]
    pub headless: bool,
    /// Number of steps (overrides the preset's `steps`).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Override a preset value, e.g. `--set rod.n=200` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Random seed (overrides the preset's `seed`).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Write the final metrics as JSON to this file.
    #[arg(long, value_name = "FILE.json")]
    pub summary: Option<PathBuf>,
    /// Write the metrics of every logged frame as CSV to this file.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<PathBuf>,
    /// Overwrite an existing --save, --summary or --csv file.
    #[arg(long)]
    pub force: bool,
    /// Steps between logged frames (overrides the preset's `log_every`).
    #[arg(long)]
    pub log_every: Option<u64>,
    /// Simulated time between logged frames (overrides `log_interval`).
    #[arg(long, value_name = "TIME")]
    pub record_every: Option<f64>,
    /// What to do when the logger falls behind.
    #[arg(long, value_enum)]
    pub backpressure: Option<BackpressureArg>,
    /// Memory limit for a spawned viewer (it drops the oldest data past it).
    #[arg(long, default_value = "2GiB")]
    pub memory_limit: String,
    /// Start paused (terminal controls: space to resume).
    #[arg(long)]
    pub paused: bool,
    /// Where a saved recording opens in the viewer: replaying from the
    /// `start`, or on the last frame (`end`, used for screenshots).
    #[arg(long, value_enum, default_value_t = OpenAt::Start)]
    pub open_at: OpenAt,
}

/// Where the viewer's time cursor starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum OpenAt {
    /// Replay from the first frame.
    Start,
    /// Follow the newest frame (live runs always do).
    End,
}
