//! The command line: parse arguments ([`spec`], with clap), read files, run a job, format,
//! write, and map every error to its exit code (2 bad input, 1 failed computation).
//!
//! Every error, clap's own included, is one line `spanfe: file: key: reason`; help and
//! version go to stdout like any other output (a write error there is exit 1).

use crate::error::{Error, InputError};
use crate::modal::{Method, Request, Settings};
use crate::modal_table;
use crate::model::{MeshSettings, Model};
use crate::report::Document;
use crate::report::{self, Format};
use clap::parser::ValueSource;
use clap::{ArgAction, ArgMatches, CommandFactory};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

mod aeolian;
mod fit;
mod harmonic;
mod slurm;
pub mod spec;
mod statics;
mod study;
mod track;
mod transient;
mod validate;

/// The values of one command's arguments as the user spelled them, read from clap's
/// matches: options by their long name, flags, and positional words in order. Each command
/// checks and converts its own values, so its messages name the option and the reason.
pub(crate) struct Args {
    /// The command's name as typed (`modes`, `study merge`).
    command: String,
    positional: Vec<String>,
    options: Vec<(String, String)>,
    flags: Vec<String>,
}

const CLI: &str = "command line";

/// Whether `--quiet` was given: notes on stderr are left out.
static QUIET: AtomicBool = AtomicBool::new(false);

pub(crate) fn usage_error(key: &str, reason: impl Into<String>) -> Error {
    Error::Input(InputError::new(CLI, key, reason))
}

/// Writes a note (information, not a warning) to stderr unless `--quiet` was given.
pub(crate) fn note(text: &str) {
    if !QUIET.load(Ordering::Relaxed) {
        eprintln!("{text}");
    }
}

impl Args {
    /// The values of `m`, the matches of `cmd` (the command named `name`).
    fn from_matches(name: String, cmd: &clap::Command, m: &ArgMatches) -> Args {
        let mut args = Args {
            command: name,
            positional: Vec::new(),
            options: Vec::new(),
            flags: Vec::new(),
        };
        for arg in cmd.get_arguments() {
            let id = arg.get_id().as_str();
            if matches!(arg.get_action(), ArgAction::Help | ArgAction::Version)
                || m.value_source(id) != Some(ValueSource::CommandLine)
            {
                continue;
            }
            let long = arg.get_long().unwrap_or(id).to_string();
            if matches!(arg.get_action(), ArgAction::SetTrue) {
                args.flags.push(long);
                continue;
            }
            let values = m
                .get_raw(id)
                .into_iter()
                .flatten()
                .map(|v| v.to_string_lossy().into_owned());
            if arg.is_positional() {
                args.positional.extend(values);
            } else {
                args.options.extend(values.map(|v| (long.clone(), v)));
            }
        }
        args
    }

    pub(crate) fn get(&self, name: &str) -> Option<&str> {
        self.options
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
    }

    /// Every value of a repeatable option, in command-line order.
    pub(crate) fn get_all(&self, name: &str) -> Vec<&str> {
        self.options
            .iter()
            .filter(|(n, _)| n == name)
            .map(|(_, v)| v.as_str())
            .collect()
    }

    /// Whether the flag `--name` was given.
    pub(crate) fn flag(&self, name: &str) -> bool {
        self.flags.iter().any(|f| f == name)
    }

    pub(crate) fn model_path(&self) -> Result<PathBuf, Error> {
        match self.positional.as_slice() {
            [one] => Ok(PathBuf::from(one)),
            [] => Err(usage_error(
                "MODEL",
                format!("`{}` needs a model file", self.command),
            )),
            more => Err(usage_error(
                "MODEL",
                format!("expected one model file, got {}", more.len()),
            )),
        }
    }

    /// The model file, with `--tolerance` and `--elements` in place of its `[mesh]` ones:
    /// `--tolerance` alone asks for the automatic mesh at that tolerance (a fixed `elements`
    /// of the file is dropped), `--elements` alone fixes the count, both set both, as the
    /// `[mesh]` keys do.
    pub(crate) fn load_model(&self, path: &Path) -> Result<Model, Error> {
        let mut model = Model::from_file(path)?;
        self.override_mesh(&mut model.mesh)?;
        if self.get("element").is_some() {
            crate::model::quintic_requirements(&model)
                .map_err(|e| usage_error("--element", e.reason))?;
        }
        Ok(model)
    }

    /// Applies `--tolerance`, `--elements` and `--element` to `mesh` (see
    /// [`Args::load_model`], which checks the element against the model).
    pub(crate) fn override_mesh(&self, mesh: &mut MeshSettings) -> Result<(), Error> {
        let tolerance = match self.get("tolerance") {
            None => None,
            Some(s) => {
                let t: f64 = s.trim().parse().map_err(|_| {
                    usage_error("--tolerance", format!("expected a number (got '{s}')"))
                })?;
                Some(
                    MeshSettings::check_tolerance(t)
                        .map_err(|why| usage_error("--tolerance", why))?,
                )
            }
        };
        let elements = match self.get("elements") {
            None => None,
            Some(s) => {
                let n: i64 = s.trim().parse().map_err(|_| {
                    usage_error("--elements", format!("expected an integer (got '{s}')"))
                })?;
                Some(
                    MeshSettings::check_elements(n)
                        .map_err(|why| usage_error("--elements", why))?,
                )
            }
        };
        if let Some(s) = self.get("element") {
            mesh.element = crate::element::Kind::from_choice(s.trim()).ok_or_else(|| {
                usage_error(
                    "--element",
                    format!("expected auto, cubic or quintic (got '{s}')"),
                )
            })?;
        }
        if let Some(t) = tolerance {
            mesh.tolerance = t;
            mesh.elements = None;
        }
        if let Some(n) = elements {
            mesh.elements = Some(n);
        }
        Ok(())
    }

    /// `--format`, or else the one the `--output` file's extension names (.json, .csv,
    /// .txt for the table), or else the table.
    pub(crate) fn format(&self) -> Result<Format, Error> {
        match self.get("format") {
            Some(s) => Format::parse(s).ok_or_else(|| {
                usage_error(
                    "--format",
                    format!("expected table, csv or json (got '{s}')"),
                )
            }),
            None => Ok(self
                .get("output")
                .and_then(format_of_extension)
                .unwrap_or(Format::Table)),
        }
    }

    pub(crate) fn positive_integer(&self, name: &str) -> Result<Option<usize>, Error> {
        match self.get(name) {
            None => Ok(None),
            Some(s) => match s.parse::<usize>() {
                Ok(n) if n > 0 => Ok(Some(n)),
                _ => Err(usage_error(
                    &format!("--{name}"),
                    format!("expected a positive integer (got '{s}')"),
                )),
            },
        }
    }
}

/// The format an output file's extension names: `.json`, `.csv`, and `.txt` for the table
/// (in any letter case); `None` for any other.
pub(crate) fn format_of_extension(path: &str) -> Option<Format> {
    let ext = Path::new(path).extension()?.to_str()?.to_ascii_lowercase();
    match ext.as_str() {
        "json" => Some(Format::Json),
        "csv" => Some(Format::Csv),
        "txt" => Some(Format::Table),
        _ => None,
    }
}

fn parse_band(s: &str) -> Result<Request, Error> {
    let bad = || {
        usage_error(
            "--band",
            format!("expected F_LO:F_HI in Hz with 0 ≤ F_LO < F_HI (got '{s}')"),
        )
    };
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let lo: f64 = a.trim().parse().map_err(|_| bad())?;
    let hi: f64 = b.trim().parse().map_err(|_| bad())?;
    if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
        return Err(bad());
    }
    Ok(Request::Band {
        lo_hz: lo,
        hi_hz: hi,
    })
}

/// Writes the rendered output to `--output` or stdout.
pub(crate) fn emit(args: &Args, text: String) -> Result<(), Error> {
    match args.get("output") {
        Some(path) => report::write_atomic(Path::new(path), text.as_bytes()).map_err(|e| {
            Error::Input(InputError::new(
                path,
                "",
                format!("cannot write the output: {e}"),
            ))
        }),
        None => to_stdout(text.as_bytes()),
    }
}

/// [`emit`] with the text produced by `write` as it is formatted (still whole or not at all
/// in a file).
pub(crate) fn emit_with(
    args: &Args,
    write: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
) -> Result<(), Error> {
    match args.get("output") {
        Some(path) => crate::output::write_whole_with(Path::new(path), write).map_err(|e| {
            Error::Input(InputError::new(
                path,
                "",
                format!("cannot write the output: {e}"),
            ))
        }),
        None => crate::output::write_stdout_with(write)
            .map_err(|e| Error::Output(format!("cannot write to standard output: {e}"))),
    }
}

/// Writes `bytes` to standard output; a failure other than a closed pipe is an error
/// (exit 1), never a silent loss.
pub(crate) fn to_stdout(bytes: &[u8]) -> Result<(), Error> {
    crate::output::write_stdout(bytes)
        .map_err(|e| Error::Output(format!("cannot write to standard output: {e}")))
}

fn cmd_modes(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
    }
    let view = ModesView::parse(args)?;
    let count = args.positive_integer("count")?;
    let request = match (count, args.get("band")) {
        (Some(_), Some(_)) => {
            return Err(usage_error("--band", "give --count or --band, not both"))
        }
        (Some(n), None) => Request::Lowest(n),
        (None, Some(b)) => parse_band(b)?,
        // enough modes for every one the plot names
        (None, None) => Request::Lowest(view.highest().max(12)),
    };
    let mut settings = Settings {
        // only the plot draws shapes: without it the table is read slice by slice and no
        // eigenvector is kept, so memory does not grow with the number of modes
        keep_vectors: args.get("plot").is_some(),
        ..Settings::default()
    };
    if let Some(s) = args.get("solver") {
        settings.method = match s {
            "auto" => Method::Auto,
            "dense" => Method::Dense,
            "lanczos" => Method::Lanczos,
            _ => {
                return Err(usage_error(
                    "--solver",
                    format!("expected auto, dense or lanczos (got '{s}')"),
                ))
            }
        };
    }
    let model = args.load_model(&path)?;
    crate::warnings::report(&model);
    let key = if count.is_some() { "--count" } else { "--band" };
    crate::budget::modes_with(&model, request, settings.method, settings.keep_vectors)?.check(
        key,
        "ask for fewer modes or a narrower band, or set a coarser [mesh] tolerance",
    )?;
    let table = modal_table::analyse(&model, request, &settings)?;
    if let Some(dir) = args.get("export-matrices") {
        export_matrices(Path::new(dir), &table.system)?;
    }
    if let Some(p) = args.get("plot") {
        modes_chart(&model, &table, &view)?.write(Path::new(p))?;
    }
    match format {
        // a long span's JSON runs to hundreds of MB: formatted straight into the output
        Format::Json => emit_with(args, |w| report::write_modes_json(w, &model, &table)),
        _ => emit(
            args,
            report::modes::ModesDoc::new(&model, &table).render(format),
        ),
    }
}

/// What `modes --plot` shows: which modes (by number n) and which stretch of the span.
struct ModesView {
    /// Mode numbers asked for with `--modes`; `None`: the first six computed.
    modes: Option<Vec<usize>>,
    /// `--x-range A:B` in m.
    x_range: Option<(f64, f64)>,
}

impl ModesView {
    fn parse(args: &Args) -> Result<ModesView, Error> {
        let plot = args.get("plot").is_some();
        for key in ["modes", "x-range"] {
            if args.get(key).is_some() && !plot {
                return Err(usage_error(
                    &format!("--{key}"),
                    "chooses what --plot draws: give --plot FILE too",
                ));
            }
        }
        let modes = match args.get("modes") {
            None => None,
            Some(s) => {
                let bad = || {
                    usage_error(
                        "--modes",
                        format!("expected mode numbers N,N,... each ≥ 1 (got '{s}')"),
                    )
                };
                let mut v = Vec::new();
                for part in s.split(',') {
                    let n: usize = part.trim().parse().map_err(|_| bad())?;
                    if n == 0 {
                        return Err(bad());
                    }
                    if !v.contains(&n) {
                        v.push(n);
                    }
                }
                Some(v)
            }
        };
        let x_range = match args.get("x-range") {
            None => None,
            Some(s) => {
                let bad = || {
                    usage_error(
                        "--x-range",
                        format!("expected A:B in m with A < B (got '{s}')"),
                    )
                };
                let (a, b) = s.split_once(':').ok_or_else(bad)?;
                let a: f64 = a.trim().parse().map_err(|_| bad())?;
                let b: f64 = b.trim().parse().map_err(|_| bad())?;
                if !(a.is_finite() && b.is_finite() && a < b) {
                    return Err(bad());
                }
                Some((a, b))
            }
        };
        Ok(ModesView { modes, x_range })
    }

    /// The highest mode number asked for (0 for none).
    fn highest(&self) -> usize {
        self.modes
            .as_ref()
            .and_then(|m| m.iter().max().copied())
            .unwrap_or(0)
    }
}

/// Mode shapes of the first (up to) six modes or of those asked for, each scaled so its
/// largest excursion is +1, with nodes, antinodes and device positions marked. A mode
/// asked for but not computed is an input error naming `--modes`.
fn modes_chart(
    model: &Model,
    table: &modal_table::ModalTable,
    view: &ModesView,
) -> Result<crate::plot::Chart, Error> {
    use crate::plot::{Chart, Panel, Series, Shape};
    let chosen: Vec<usize> = match &view.modes {
        None => (0..table.rows.len().min(6)).collect(),
        Some(ns) => {
            let mut idx = Vec::new();
            for &n in ns {
                let i = table.rows.iter().position(|r| r.n == n).ok_or_else(|| {
                    let have = match (table.rows.first(), table.rows.last()) {
                        (Some(a), Some(b)) => format!("modes {}–{}", a.n, b.n),
                        _ => "no modes".to_string(),
                    };
                    usage_error(
                        "--modes",
                        format!("mode {n} was not computed (this run has {have}): widen --count or --band"),
                    )
                })?;
                idx.push(i);
            }
            idx
        }
    };
    let mut panel = Panel::new("normalised displacement w / max|w| [–]");
    let (mut nodes, mut antinodes) = (Vec::new(), Vec::new());
    for (row, u) in chosen.iter().map(|&i| (&table.rows[i], &table.vectors[i])) {
        // 401 samples over the part shown, so a zoom keeps the curve smooth
        let shown = view.x_range.map_or(1.0, |(a, b)| {
            ((b.min(model.conductor.length_m) - a.max(0.0)) / model.conductor.length_m)
                .clamp(0.02, 1.0)
        });
        let pts = crate::shape::sample(&table.system, u, (401.0 / shown).round() as usize);
        let f = crate::shape::features(&table.system, u);
        // the exact antinode extrema, not the samples, set the scale: peaks are ±1
        let peak = f
            .antinode_values
            .iter()
            .chain(pts.iter().map(|p| &p.1))
            .fold(0.0f64, |a, &w| if w.abs() > a.abs() { w } else { a });
        let scale = if peak == 0.0 { 1.0 } else { 1.0 / peak };
        panel.series.push(Series::line(
            format!("mode {} ({:.3} Hz)", row.n, row.frequency_hz),
            pts.iter().map(|&(x, w)| (x, w * scale)).collect(),
        ));
        nodes.extend(f.nodes_m.iter().map(|&x| (x, 0.0)));
        antinodes.extend(
            f.antinodes_m
                .iter()
                .zip(&f.antinode_values)
                .map(|(&x, &w)| (x, w * scale)),
        );
    }
    panel
        .series
        .push(Series::points("nodes", nodes, Shape::Diamond).with_color("black"));
    panel
        .series
        .push(Series::points("antinodes", antinodes, Shape::Circle).with_color("black"));
    for a in &model.attachments {
        panel.marker(a.position_m, &a.name);
    }
    let title = format!("{}: mode shapes", model.name);
    let chart = Chart::new(title, "position along the span x [m]").panel(panel);
    Ok(match view.x_range {
        Some((a, b)) => chart.with_x_range(a, b),
        None => chart,
    })
}

fn export_matrices(dir: &Path, sys: &crate::fe::System) -> Result<(), Error> {
    let io = |e: std::io::Error| {
        Error::Input(InputError::new(
            dir.display().to_string(),
            "",
            format!("cannot write matrices: {e}"),
        ))
    };
    std::fs::create_dir_all(dir).map_err(io)?;
    for (name, m) in [("K.mtx", &sys.k), ("M.mtx", &sys.m)] {
        let mut buf = Vec::new();
        m.write_matrix_market(&mut buf).map_err(io)?;
        report::write_atomic(&dir.join(name), &buf).map_err(io)?;
    }
    Ok(())
}

/// The argument words of `argv` as clap should read them: `--side-by-side yes` and
/// `--side-by-side=yes`, the older spellings of the flag, become `--side-by-side`.
fn normalise(argv: &[String]) -> Vec<String> {
    let mut out = vec!["spanfe".to_string()];
    let mut it = argv.iter().peekable();
    while let Some(a) = it.next() {
        if a == "--side-by-side=yes" {
            out.push("--side-by-side".into());
            continue;
        }
        out.push(a.clone());
        if a == "--side-by-side" && it.peek().is_some_and(|n| *n == "yes") {
            it.next();
        }
    }
    out
}

/// Runs the command line `argv` (without the program name); returns the exit code.
pub fn run(argv: &[String]) -> i32 {
    crate::output::install();
    let mut cli = spec::Cli::command();
    if argv.is_empty() {
        eprint!("{}", cli.render_help());
        return 2;
    }
    let result = match cli.try_get_matches_from_mut(normalise(argv)) {
        Ok(m) => dispatch(&cli, &m),
        Err(e) => match e.kind() {
            clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion => {
                to_stdout(e.render().to_string().as_bytes())
            }
            _ => Err(clap_error(&e, argv)),
        },
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("spanfe: {e}");
            e.exit_code()
        }
    }
}

/// Runs the command `m` names, after the options every command shares: `--quiet` and
/// `--threads`.
fn dispatch(cli: &clap::Command, m: &ArgMatches) -> Result<(), Error> {
    let (name, sub) = m.subcommand().expect("clap requires a command");
    let cmd = cli.find_subcommand(name).expect("a known command");
    // `study merge` is a command of its own inside `study`
    let (label, cmd, sub) = match sub.subcommand() {
        Some((inner, inner_m)) => (
            format!("{name} {inner}"),
            cmd.find_subcommand(inner).expect("a known command"),
            inner_m,
        ),
        None => (name.to_string(), cmd, sub),
    };
    let args = Args::from_matches(label.clone(), cmd, sub);
    let quiet = args.flag("quiet");
    QUIET.store(quiet, Ordering::Relaxed);
    crate::progress::enable(!quiet && std::io::stderr().is_terminal());
    if let Some(t) = args.positive_integer("threads")? {
        // once per process, before any parallel work starts the default pool
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build_global()
            .map_err(|e| usage_error("--threads", format!("cannot start {t} threads: {e}")))?;
    }
    match label.as_str() {
        "modes" => cmd_modes(&args),
        "harmonic" => harmonic::cmd_harmonic(&args),
        "sweep" => harmonic::cmd_sweep(&args),
        "static" => statics::cmd_static(&args),
        "fit" => fit::cmd_fit(&args),
        "validate" => validate::cmd_validate(&args),
        "track" => track::cmd_track(&args),
        "study" => study::cmd_study(&args),
        "study merge" => study::cmd_merge(&args),
        "aeolian" => aeolian::cmd_aeolian(&args),
        "damper" => aeolian::cmd_damper(&args),
        "transient" => transient::cmd_transient(&args),
        "completions" => completions(&args),
        other => unreachable!("command `{other}` declared in spec but not dispatched"),
    }
}

/// `spanfe completions bash|zsh|fish`: the completion script on stdout.
fn completions(args: &Args) -> Result<(), Error> {
    use clap_complete::Shell;
    let shell = match args.positional.first().map(String::as_str) {
        Some("bash") => Shell::Bash,
        Some("zsh") => Shell::Zsh,
        Some("fish") => Shell::Fish,
        other => unreachable!("clap accepts only the listed shells, not {other:?}"),
    };
    let mut buf = Vec::new();
    clap_complete::generate(shell, &mut spec::Cli::command(), "spanfe", &mut buf);
    to_stdout(&buf)
}

/// A clap error as the one-line `command line: KEY: reason` of every other input error.
fn clap_error(e: &clap::Error, argv: &[String]) -> Error {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let text = |kind| match e.get(kind) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        Some(ContextValue::Strings(v)) => Some(v.join(", ")),
        Some(ContextValue::StyledStr(s)) => Some(s.to_string()),
        Some(ContextValue::StyledStrs(v)) => Some(
            v.iter()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .join(", "),
        ),
        Some(ContextValue::Number(n)) => Some(n.to_string()),
        _ => None,
    };
    let list = |kind| match e.get(kind) {
        Some(ContextValue::Strings(v)) => v.clone(),
        Some(ContextValue::String(s)) => vec![s.clone()],
        _ => Vec::new(),
    };
    // "--format <FORMAT>" is the option --format; "<MODEL>" the argument MODEL
    let key_of = |s: &str| {
        let first = s.split_whitespace().next().unwrap_or("");
        first
            .trim_matches(|c| c == '<' || c == '>' || c == '.')
            .to_string()
    };
    // the command as typed, for "try spanfe CMD --help"
    let command = {
        let words: Vec<&str> = argv
            .iter()
            .map(String::as_str)
            .take_while(|a| !a.starts_with('-'))
            .take(2)
            .collect();
        match words.as_slice() {
            ["study", "merge", ..] => "study merge".to_string(),
            [first, ..] => first.to_string(),
            [] => String::new(),
        }
    };
    let hint = if command.is_empty() {
        "try spanfe --help".to_string()
    } else {
        format!("try spanfe {command} --help")
    };
    let arg = text(ContextKind::InvalidArg).unwrap_or_default();
    let key = key_of(&arg);
    match e.kind() {
        ErrorKind::InvalidSubcommand => {
            let given = text(ContextKind::InvalidSubcommand).unwrap_or_default();
            let suggestion = list(ContextKind::SuggestedSubcommand)
                .first()
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            usage_error(
                "",
                format!("unknown command `{given}` ({suggestion}try spanfe --help)"),
            )
        }
        ErrorKind::UnknownArgument if arg.starts_with('-') => {
            let suggestion = list(ContextKind::SuggestedArg)
                .first()
                .map(|s| format!("did you mean {}? ", key_of(s)))
                .unwrap_or_default();
            usage_error(
                &key,
                format!("unknown option for `{command}` ({suggestion}{hint})"),
            )
        }
        ErrorKind::UnknownArgument => usage_error(
            &arg,
            format!("unexpected argument for `{command}` ({hint})"),
        ),
        ErrorKind::InvalidValue => {
            let given = text(ContextKind::InvalidValue).unwrap_or_default();
            let valid = list(ContextKind::ValidValue);
            let expected = match valid.as_slice() {
                [] => String::new(),
                [one] => one.clone(),
                [init @ .., last] => format!("{} or {last}", init.join(", ")),
            };
            if given.is_empty() {
                let what = if expected.is_empty() {
                    String::new()
                } else {
                    format!(": {expected}")
                };
                usage_error(&key, format!("needs a value{what}"))
            } else {
                let suggestion = list(ContextKind::SuggestedValue)
                    .first()
                    .map(|s| format!("; did you mean '{s}'?"))
                    .unwrap_or_default();
                usage_error(
                    &key,
                    format!("expected {expected} (got '{given}'){suggestion}"),
                )
            }
        }
        ErrorKind::MissingRequiredArgument => {
            let reason = match key.as_str() {
                "MODEL" => format!("`{command}` needs a model file"),
                "STUDY" => "`study` needs one study file: spanfe study STUDY.toml".to_string(),
                "FILE" => format!("`{command}` needs the shard CSV files"),
                "SHELL" => "needs a shell: bash, zsh or fish".to_string(),
                _ => format!("missing ({hint})"),
            };
            usage_error(&key, reason)
        }
        ErrorKind::MissingSubcommand => usage_error("", format!("needs a command ({hint})")),
        ErrorKind::ArgumentConflict => {
            let prior = text(ContextKind::PriorArg).unwrap_or_default();
            if key_of(&prior) == key || prior.is_empty() {
                usage_error(&key, "given twice")
            } else {
                usage_error(&key, format!("not with {}", key_of(&prior)))
            }
        }
        ErrorKind::TooManyValues | ErrorKind::NoEquals => {
            let given = text(ContextKind::InvalidValue).unwrap_or_default();
            usage_error(&key, format!("takes no value (got '{given}')"))
        }
        ErrorKind::InvalidUtf8 => usage_error(&key, "not valid UTF-8"),
        _ => {
            // any other kind: clap's first line, without its "error: " prefix
            let rendered = e.render().to_string();
            let first = rendered.lines().next().unwrap_or("").trim();
            usage_error(&key, first.trim_start_matches("error: ").to_string())
        }
    }
}
