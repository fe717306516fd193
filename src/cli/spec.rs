//! The grammar of the command line, declared with clap: every command, its options and
//! their help (`spanfe CMD --help`, `spanfe help CMD`), value lists, flags, and the file
//! formats shown in the long help. Parsing here only splits and types the words; the
//! checks clap cannot express (ranges, `A:B` syntax, options that exclude each other, files)
//! stay with each command, which reads the values as they were typed.
//!
//! The doc comments of the items below are the help text the user reads, so `[mesh]` in
//! them is a TOML table of the model file, not a link.
#![allow(rustdoc::broken_intra_doc_links)]

use clap::{Args as ClapArgs, Parser, Subcommand, ValueEnum};

/// The example of a study file in `spanfe study --help`.
const STUDY_FILE: &str = "A study file (TOML; paths relative to it):

  model = \"../models/bench-original.toml\"
  device = \"robot\"            # an attachment of the model to vary, or instead:
  # [device]                  # a device to add (its values are the axes' defaults)
  # name = \"mass\"
  # position = 0.61           # m
  # mass = 0.0                # kg
  # absorber = { mass = 0.3, stiffness = 1000.0, damping = 0.1 }

  [[axis]]
  key = \"mass\"                # kg; or mass_percent, position (m), absorber_mass (kg),
                              # absorber_stiffness (N/m), absorber_damping (N s/m), tension (N)
  values = [0.0346, 0.0667, 0.1016]

  [[axis]]
  key = \"position\"
  from = 0.305                # m
  to = 1.22
  step = 0.305                # or values = [...], or antinodes_of_mode = 3

  [output]
  modes = [1, 2, 3, 4]        # modes whose frequencies are reported (bare-span numbering)
  mode = 3                    # the mode whose nodes and loops are reported
  frequency = 18.9            # Hz, optional harmonic response (needs [[forces]] in the model)
  section = [0.0, 1.22]       # m, optional: where the RMS is taken (default: whole span)

The grid is the Cartesian product of the axes, the last varying fastest. Output: CSV (the
default; its first line a `# spanfe-study` provenance comment) or JSON. A study has no
table format: `--format table` (or an --output ending in .txt) is refused. The mesh is the
model file's [mesh]: a study takes no --tolerance or --elements, so that the provenance
hashes of the study and model files say everything that shaped its rows.

Examples:
  spanfe study studies/table-2.3.toml
  spanfe study studies/bench-final-speed.toml --shard 1/4 --output part-1.csv --resume
  spanfe study merge part-*.csv --output all.csv
  spanfe study studies/bench-final-speed.toml --slurm jobs --shards 8 --submit";

/// The example of a measured-frequency file in `spanfe fit --help`.
const MEASURED_FILE: &str = "The measured-frequency file (TOML):

  source = \"thesis Table 2.5, impact hammer\"   # optional: where the values come from

  [[mode]]
  n = 1                  # the mode's rank in the spectrum (1 = lowest)
  frequency = 3.88       # Hz
  # nodes_m = [3.66]     # optional: measured node positions (m)

  [[mode]]
  n = 2
  frequency = 7.38

Example:
  spanfe fit models/bench-final.toml --measured validation/table-2.5-fitted/measured.toml";

/// The example of a validation case in `spanfe validate --help`.
const CASE_DIR: &str = "A case is a directory under DIR holding case.toml (and usually its model):

  title = \"Bare final bench, thesis Table 2.5\"
  model = \"../../models/bench-final.toml\"   # relative to case.toml
  modes = 5                                 # the lowest 5; or a list: [3, 6]

  [[reference]]
  label = \"beam formula\"
  formula = \"beam\"          # string | beam | bare-beam
  source = \"f_n = n/(2L)·√(T/m + (nπ/L)² EI/m)\"
  tolerance = 1e-6          # an asserted comparison: it must pass
  reason = \"the automatic mesh targets 1e-7 relative\"

  [[reference]]
  label = \"measured\"
  values = [3.88, 7.38, 11.50, 15.47, 19.94]
  source = \"thesis Table 2.5, impact hammer\"
  reported = true           # information, not a verdict

A study case names `study = \"../../studies/table-2.3.toml\"` and `column = \"...\"` instead of
model and modes; an Aeolian case names `aeolian = \"y_max_over_d\"` and `configuration`.

Examples:
  spanfe validate
  spanfe validate table-2.5 table-2.3 --side-by-side
  spanfe validate --report validation-report";

/// What the format flag says when it is left out.
const FORMAT_HELP: &str =
    "Output format [default: from the --output extension (.json, .csv, .txt), else table]";

/// `spanfe`: finite-element vibration of tensioned conductors and the devices on them.
#[derive(Parser, Debug)]
#[command(
    name = "spanfe",
    version,
    about = "Finite-element vibration of tensioned power-line conductors and the devices that ride on them",
    long_about = None,
    after_help = "Bad input: one line `file: key: reason`, exit code 2; a failed solve: exit code 1.\n`spanfe help CMD` or `spanfe CMD --help` shows a command's options and file formats.",
    subcommand_required = true
)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Every command.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Natural frequencies, nodes, antinodes and loop lengths (default: the lowest 12 modes)
    #[command(
        long_about = "Natural frequencies, nodes, antinodes and loop lengths of the model's span\n\
(default: the lowest 12 modes), every mode of a band certified present by Sylvester inertia\n\
counts. --plot draws the first six mode shapes (or those --modes names) with nodes, antinodes\n\
and devices marked, over the whole span or A ≤ x ≤ B m.",
        after_long_help = "Examples:\n  spanfe modes models/bench-final.toml\n  spanfe modes models/drake-300m.toml --band 3:150 --output modes.json\n  spanfe modes models/drake-300m.toml --modes 1,6,12 --x-range 0:60 --plot zoom.png"
    )]
    Modes(Modes),
    /// Steady-state response to the model's [[forces]] at one frequency
    #[command(
        long_about = "Steady-state response to the model's [[forces]] at F Hz (their own\n\
frequency replaced): amplitude and phase at K stations (default 101), at every attachment,\n\
absorber power. --plot draws the RMS displacement along the span.",
        after_long_help = "Example:\n  spanfe harmonic models/bench-final-robot.toml --frequency 32"
    )]
    Harmonic(Harmonic),
    /// Frequency response over F0, F0 + DF, ... ≤ F1 Hz at probes, attachments and absorbers
    #[command(
        long_about = "Frequency response at each probe position X in m (default: each force\n\
position), every attachment and absorber, at F0, F0 + DF, ... ≤ F1 Hz. --plot draws |w| (log)\n\
and phase at each probe.",
        after_long_help = "Example:\n  spanfe sweep models/bench-final-robot.toml --from 10 --to 25 --step 0.01 --probe 1.83"
    )]
    Sweep(Sweep),
    /// The conductor's sag under gravity (needs [gravity])
    #[command(
        name = "static",
        long_about = "The conductor's sag under gravity (needs [gravity]): sag profile at K\n\
stations (default 101), midspan and largest sag, sag, slope and tension at every device,\n\
tension along the span, support reactions. With [gravity], `modes` gives the in-plane modes\n\
about this state."
    )]
    Static(Static),
    /// Effective tension and EI (and EA, with [gravity]) from measured frequencies
    #[command(
        long_about = "Effective tension and EI (and EA, with [gravity]) from measured\n\
frequencies: bounded least squares on the FE model, 1σ from the residuals. --write saves the\n\
updated model (comments kept).",
        after_long_help = MEASURED_FILE
    )]
    Fit(Fit),
    /// The robot's simulated antinode search, or with --study many random runs
    #[command(
        long_about = "The robot's simulated antinode search (hill-climb, scan, parabolic); with\n\
--study RUNS [--modes A:B], many random runs per mode. --plot draws each path over the\n\
robot's response G_RMS(x) (not with --study).",
        after_long_help = "Example:\n  spanfe track models/bench-final-robot.toml --strategy all --start 1.0"
    )]
    Track(Track),
    /// Time integration from rest under the model's [[forces]] (devices with `motion` move)
    #[command(
        long_about = "Time integration from rest under the model's [[forces]] (devices with\n\
`motion` move): histories at each probe (default: each force position), absorber strokes,\n\
energy balance, RMS profile over the last N periods (default 10); csv: the histories.\n\
--plot draws w(t) at the probes and under each device, with absorber strokes.",
        after_long_help = "Example:\n  spanfe transient models/bench-final-robot.toml --duration 30 --probe 1.83"
    )]
    Transient(Transient),
    /// Aeolian severity and fatigue life from the model's [aeolian] table
    #[command(
        long_about = "Aeolian severity from the model's [aeolian] table: at each wind speed the\n\
locked-in mode, the energy balance on it, clamp strain and stress, and the fatigue life, per\n\
device configuration (bare, Stockbridge dampers, robot, robot at the antinode).",
        after_long_help = super::aeolian::HELP
    )]
    Aeolian(Aeolian),
    /// A Stockbridge damper's impedance Z(f) = F/v at its clamp, and its four resonances
    #[command(
        long_about = "A Stockbridge damper's impedance Z(f) = F/v at its clamp (default 1 to\n\
100 Hz by 0.5), and the four resonances of its arms (see `spanfe help aeolian` for the\n\
stockbridge table).",
        after_long_help = "Example:\n  spanfe damper models/drake-300m-aeolian.toml --name z5-left"
    )]
    Damper(Damper),
    /// A parameter study over a grid of device configurations (or `study merge`)
    #[command(
        long_about = "A parameter study (TOML: model, device, [[axis]], [output]): one row per\n\
configuration. --shard K/N computes every N-th configuration; --resume keeps the rows of\n\
--output that are this study's, saved every S s (default 30); with --slurm DIR, writes\n\
DIR/array.sh (a Slurm job array, one resumable shard per task, C threads each) and\n\
DIR/merge.sh (to run after the array: --dependency=afterok); --task-time chooses N from the\n\
first configuration timed on one thread; --submit runs sbatch and prints the job ids.",
        after_long_help = STUDY_FILE,
        args_conflicts_with_subcommands = true,
        subcommand_negates_reqs = true
    )]
    Study(Study),
    /// Run the validation catalogue; exit 1 if an asserted case fails
    #[command(
        long_about = "Run the validation catalogue (default DIR: validation); exit 1 if an\n\
asserted comparison fails. --report writes OUT/report.md with one SVG plot per case;\n\
--side-by-side pivots the cases into one table (a column per case and per reference).",
        after_long_help = CASE_DIR
    )]
    Validate(Validate),
    /// Print a shell completion script (bash, zsh or fish) on stdout
    #[command(
        after_long_help = "Examples:\n  spanfe completions bash > ~/.local/share/bash-completion/completions/spanfe\n  spanfe completions zsh > ~/.zfunc/_spanfe\n  spanfe completions fish > ~/.config/fish/completions/spanfe.fish"
    )]
    Completions(Completions),
}

/// Output format of a command's result.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormatName {
    /// An aligned text table
    Table,
    /// Comma-separated values
    Csv,
    /// JSON
    Json,
}

/// Output format of a study's rows: CSV or JSON. `table` is accepted by the parser only so
/// that the study can refuse it with its own message.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum StudyFormat {
    /// Comma-separated values, with a provenance comment first
    Csv,
    /// JSON
    Json,
    /// (refused: a study has no table)
    #[value(hide = true)]
    Table,
}

/// Options every command takes: output control and threads.
#[derive(ClapArgs, Debug)]
pub struct Control {
    /// No progress bar and no notes on stderr (warnings and errors still print)
    #[arg(long, short = 'q')]
    pub quiet: bool,
    /// Worker threads [default: all cores]; results do not depend on it
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub threads: Option<String>,
}

/// The output of a command: where, and in which format.
#[derive(ClapArgs, Debug)]
pub struct Output {
    #[arg(long, value_name = "FORMAT", help = FORMAT_HELP)]
    /// Output format.
    pub format: Option<FormatName>,
    /// Write the result to FILE (whole or not at all) instead of stdout
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub output: Option<String>,
}

/// Mesh controls overriding the model file's [mesh].
#[derive(ClapArgs, Debug)]
pub struct MeshControl {
    /// Target relative frequency error of the automatic mesh, in (0, 0.1); replaces [mesh]
    /// (an `elements` of the file too)
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub tolerance: Option<String>,
    /// Fixed element count, 1 to 200000; replaces [mesh] elements (with --tolerance: both, as
    /// in [mesh])
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub elements: Option<String>,
    /// The span's element, auto, cubic or quintic; replaces [mesh] element (auto, the
    /// default: the quintic, error ∝ h⁸ and far fewer unknowns, taut or sagged, except with
    /// Stockbridge dampers or devices off the nodes, which take the cubic)
    #[arg(long, value_name = "KIND", allow_hyphen_values = true)]
    pub element: Option<String>,
}

/// `spanfe modes`.
#[derive(ClapArgs, Debug)]
pub struct Modes {
    /// The model file (TOML)
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// The lowest N modes (default 12)
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub count: Option<String>,
    /// Every mode with F_LO ≤ f ≤ F_HI Hz, certified (not with --count)
    #[arg(long, value_name = "F_LO:F_HI", allow_hyphen_values = true)]
    pub band: Option<String>,
    /// Eigen-solver [default: auto]
    #[arg(long, value_name = "SOLVER")]
    pub solver: Option<Solver>,
    /// Write the stiffness and mass matrices to DIR/K.mtx and DIR/M.mtx (MatrixMarket)
    #[arg(long, value_name = "DIR", allow_hyphen_values = true)]
    pub export_matrices: Option<String>,
    /// Draw the mode shapes to FILE.svg or FILE.png
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub plot: Option<String>,
    /// The mode numbers --plot draws, N,N,...
    #[arg(long, value_name = "N,N,...", allow_hyphen_values = true)]
    pub modes: Option<String>,
    /// The stretch A:B (m) --plot draws
    #[arg(long, value_name = "A:B", allow_hyphen_values = true)]
    pub x_range: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Mesh.
    pub mesh: MeshControl,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// The eigen-solver of `modes`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Solver {
    /// Dense for small systems, sliced Lanczos otherwise
    Auto,
    /// Dense symmetric eigen-decomposition
    Dense,
    /// Sliced shift-invert Lanczos
    Lanczos,
}

/// `spanfe harmonic`.
#[derive(ClapArgs, Debug)]
pub struct Harmonic {
    /// The model file (TOML)
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// Frequency F in Hz
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub frequency: Option<String>,
    /// Stations along the span, both supports included [default: 101]
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub stations: Option<String>,
    /// Draw the RMS displacement along the span to FILE.svg or FILE.png
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub plot: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Mesh.
    pub mesh: MeshControl,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe sweep`.
#[derive(ClapArgs, Debug)]
pub struct Sweep {
    /// The model file (TOML)
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// First frequency F0 in Hz
    #[arg(long, value_name = "F0", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Last frequency F1 in Hz
    #[arg(long, value_name = "F1", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Frequency step DF in Hz
    #[arg(long, value_name = "DF", allow_hyphen_values = true)]
    pub step: Option<String>,
    /// A probe position X in m (repeatable) [default: each force position]
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub probe: Vec<String>,
    /// Draw |w| and phase at each probe to FILE.svg or FILE.png
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub plot: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Mesh.
    pub mesh: MeshControl,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe static`.
#[derive(ClapArgs, Debug)]
pub struct Static {
    /// The model file (TOML, with [gravity])
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// Stations along the span, both supports included [default: 101]
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub stations: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Mesh.
    pub mesh: MeshControl,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe fit`.
#[derive(ClapArgs, Debug)]
pub struct Fit {
    /// The model file (TOML)
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// The measured-frequency file (TOML; see below)
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub measured: Option<String>,
    /// Parameters to fit: tension,flexural_rigidity[,axial_rigidity]
    #[arg(long, value_name = "LIST", allow_hyphen_values = true)]
    pub fit: Option<String>,
    /// Save the updated model to FILE (comments kept)
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub write: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Mesh.
    pub mesh: MeshControl,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// The search strategy of `track`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// The thesis's hill-climb
    Hill,
    /// A scan of the region, then the best point
    Scan,
    /// Parabolic steps on three samples
    Parabolic,
    /// All three, side by side
    All,
}

/// `spanfe track`.
#[derive(ClapArgs, Debug)]
pub struct Track {
    /// The model file (TOML, with a robot)
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// Search strategy [default: all]
    #[arg(long, value_name = "STRATEGY")]
    pub strategy: Option<Strategy>,
    /// Start position X in m
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Excitation frequency F in Hz
    #[arg(long, value_name = "F", allow_hyphen_values = true)]
    pub frequency: Option<String>,
    /// The robot's attachment name
    #[arg(long, value_name = "NAME", allow_hyphen_values = true)]
    pub robot: Option<String>,
    /// Step length S in m [default: 0.0875]
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub step: Option<String>,
    /// Margin M in m/s² a move must gain
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    pub margin: Option<String>,
    /// The region A:B (m) the robot may use
    #[arg(long, value_name = "A:B", allow_hyphen_values = true)]
    pub region: Option<String>,
    /// Sensor noise σ (m/s²)
    #[arg(long, value_name = "SIGMA", allow_hyphen_values = true)]
    pub noise: Option<String>,
    /// Random seed of the noise and of --study's starts
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub seed: Option<String>,
    /// Most steps of one run
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub max_steps: Option<String>,
    /// RUNS random runs per mode instead of one run
    #[arg(long, value_name = "RUNS", allow_hyphen_values = true)]
    pub study: Option<String>,
    /// The modes A:B of --study
    #[arg(long, value_name = "A:B", allow_hyphen_values = true)]
    pub modes: Option<String>,
    /// Draw each path over G_RMS(x) to FILE.svg or FILE.png (not with --study)
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub plot: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Mesh.
    pub mesh: MeshControl,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// The time-stepping scheme of `transient`.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scheme {
    /// Newmark (average acceleration by default: --beta 0.25 --gamma 0.5)
    Newmark,
    /// Generalized-α with high-frequency damping --rho-inf
    GeneralizedAlpha,
}

/// How `transient` follows a moving robot.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum RobotUpdate {
    /// A low-rank update of the factor
    Woodbury,
    /// A new factor at every move
    Refactor,
}

/// `spanfe transient`.
#[derive(ClapArgs, Debug)]
pub struct Transient {
    /// The model file (TOML)
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// Duration S in s
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<String>,
    /// Time step DT in s [default: resolving the highest force frequency and the modes]
    #[arg(long, value_name = "DT", allow_hyphen_values = true)]
    pub dt: Option<String>,
    /// A probe position X in m (repeatable) [default: each force position]
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub probe: Vec<String>,
    /// Time-stepping scheme [default: newmark]
    #[arg(long, value_name = "SCHEME")]
    pub scheme: Option<Scheme>,
    /// Spectral radius at infinity R in [0, 1] (generalized-alpha)
    #[arg(long, value_name = "R", allow_hyphen_values = true)]
    pub rho_inf: Option<String>,
    /// Newmark β
    #[arg(long, value_name = "B", allow_hyphen_values = true)]
    pub beta: Option<String>,
    /// Newmark γ
    #[arg(long, value_name = "G", allow_hyphen_values = true)]
    pub gamma: Option<String>,
    /// Periods N of the RMS window at the end [default: 10]
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub rms_periods: Option<String>,
    /// Stations K of the RMS profile
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub stations: Option<String>,
    /// Record every K-th step
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub every: Option<String>,
    /// Fit the damping ratio over F1:F2 Hz
    #[arg(long, value_name = "F1:F2", allow_hyphen_values = true)]
    pub zeta_fit: Option<String>,
    /// How a moving robot updates the factor [default: woodbury]
    #[arg(long, value_name = "METHOD")]
    pub robot_update: Option<RobotUpdate>,
    /// Draw w(t) and absorber strokes to FILE.svg or FILE.png
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub plot: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Mesh.
    pub mesh: MeshControl,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe aeolian`.
#[derive(ClapArgs, Debug)]
pub struct Aeolian {
    /// The model file (TOML, with an [aeolian] table)
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// Draw the severity curves to FILE.svg or FILE.png
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub plot: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Mesh.
    pub mesh: MeshControl,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe damper`.
#[derive(ClapArgs, Debug)]
pub struct Damper {
    /// The model file (TOML)
    #[arg(value_name = "MODEL")]
    pub model: String,
    /// The Stockbridge attachment's name
    #[arg(long, value_name = "NAME", allow_hyphen_values = true)]
    pub name: Option<String>,
    /// First frequency F0 in Hz [default: 1]
    #[arg(long, value_name = "F0", allow_hyphen_values = true)]
    pub from: Option<String>,
    /// Last frequency F1 in Hz [default: 100]
    #[arg(long, value_name = "F1", allow_hyphen_values = true)]
    pub to: Option<String>,
    /// Frequency step DF in Hz [default: 0.5]
    #[arg(long, value_name = "DF", allow_hyphen_values = true)]
    pub step: Option<String>,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe study`.
#[derive(ClapArgs, Debug)]
pub struct Study {
    /// `study merge`.
    #[command(subcommand)]
    pub merge: Option<StudyMerge>,
    /// The study file (TOML; see below)
    #[arg(value_name = "STUDY")]
    pub study: Option<String>,
    /// Compute shard K of N (every N-th configuration from the K-th)
    #[arg(long, value_name = "K/N", allow_hyphen_values = true)]
    pub shard: Option<String>,
    /// Keep the rows of --output that are this study's and compute the rest
    #[arg(long)]
    pub resume: bool,
    /// Seconds S between saves of the finished rows [default: 30; 60 in Slurm tasks]
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub checkpoint: Option<String>,
    /// Output format: csv or json (a study has no table) [default: from the --output
    /// extension (.json, .csv), else csv]
    #[arg(long, value_name = "FORMAT")]
    pub format: Option<StudyFormat>,
    /// Write the rows to FILE (whole or not at all) instead of stdout
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub output: Option<String>,
    /// Draw the study to FILE.svg or FILE.png
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub plot: Option<String>,
    /// The column --plot draws
    #[arg(long, value_name = "COLUMN", allow_hyphen_values = true)]
    pub plot_column: Option<String>,
    /// Write a Slurm job array and its merge to DIR instead of running
    #[arg(long, value_name = "DIR", allow_hyphen_values = true)]
    pub slurm: Option<String>,
    /// Slurm: the number of shards N
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub shards: Option<String>,
    /// Slurm: choose N so each task takes about T (e.g. 30m, 2h)
    #[arg(long, value_name = "T", allow_hyphen_values = true)]
    pub task_time: Option<String>,
    /// Slurm: most tasks running at once
    #[arg(long, value_name = "K", allow_hyphen_values = true)]
    pub max_running: Option<String>,
    /// Slurm: threads per task [default: 1]
    #[arg(long, value_name = "C", allow_hyphen_values = true)]
    pub cpus_per_task: Option<String>,
    /// Slurm: partition
    #[arg(long, value_name = "P", allow_hyphen_values = true)]
    pub partition: Option<String>,
    /// Slurm: account
    #[arg(long, value_name = "A", allow_hyphen_values = true)]
    pub account: Option<String>,
    /// Slurm: time limit per task
    #[arg(long, value_name = "LIMIT", allow_hyphen_values = true)]
    pub time: Option<String>,
    /// Slurm: the engine the tasks run [default: this executable]
    #[arg(long, value_name = "PATH", allow_hyphen_values = true)]
    pub engine: Option<String>,
    /// Slurm: run sbatch and print the job ids
    #[arg(long)]
    pub submit: bool,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe study merge`.
#[derive(Subcommand, Debug)]
pub enum StudyMerge {
    /// Join shard CSVs; refuses shards of other studies or engines, missing or duplicated rows
    #[command(
        after_long_help = "Example:\n  spanfe study merge part-1.csv part-2.csv part-3.csv --output all.csv"
    )]
    Merge(Merge),
}

/// `spanfe study merge`.
#[derive(ClapArgs, Debug)]
pub struct Merge {
    /// The shard CSV files
    #[arg(value_name = "FILE", required = true)]
    pub files: Vec<String>,
    /// Write the merged CSV to FILE (whole or not at all) instead of stdout
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub output: Option<String>,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe validate`.
#[derive(ClapArgs, Debug)]
pub struct Validate {
    /// Cases to run (directory names under DIR) [default: all]
    #[arg(value_name = "CASE")]
    pub cases: Vec<String>,
    /// The catalogue directory [default: validation]
    #[arg(long, value_name = "DIR", allow_hyphen_values = true)]
    pub dir: Option<String>,
    /// Write OUT/report.md with one SVG plot per case
    #[arg(long, value_name = "OUT", allow_hyphen_values = true)]
    pub report: Option<String>,
    /// Pivot the cases into one table (also accepted: --side-by-side yes)
    #[arg(long)]
    pub side_by_side: bool,
    #[command(flatten)]
    /// Output.
    pub output: Output,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// `spanfe completions`.
#[derive(ClapArgs, Debug)]
pub struct Completions {
    /// The shell
    #[arg(value_name = "SHELL")]
    pub shell: Shell,
    #[command(flatten)]
    /// Control.
    pub control: Control,
}

/// A shell `spanfe completions` writes for.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shell {
    /// GNU Bash
    Bash,
    /// Z shell
    Zsh,
    /// fish
    Fish,
}
