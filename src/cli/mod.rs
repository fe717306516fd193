//! The command line: parse arguments, read files, run a job, format, write, and map every
//! error to its exit code (2 bad input, 1 failed computation).

use crate::error::{Error, InputError};
use crate::modal::{Method, Request, Settings};
use crate::modal_table;
use crate::model::Model;
use crate::report::{self, Format};
use std::path::{Path, PathBuf};

mod aeolian;
mod fit;
mod harmonic;
mod slurm;
mod statics;
mod study;
mod track;
mod transient;

const USAGE: &str = "usage: spanfe <command> MODEL [options]

commands:
  modes MODEL [--count N | --band F_LO:F_HI] [--solver auto|dense|lanczos]
              [--export-matrices DIR] [--plot FILE.svg|FILE.png [--modes N,N,...] [--x-range A:B]]
      natural frequencies, nodes, antinodes and loop lengths (default: the lowest 12 modes);
      --plot draws the first six mode shapes (or those --modes names) with nodes, antinodes
      and devices marked, over the whole span or A ≤ x ≤ B m

  harmonic MODEL --frequency F [--stations K] [--plot FILE.svg]
      steady-state response to the model's [[forces]] at F Hz (their own frequency replaced):
      amplitude and phase at K stations (default 101), at every attachment, absorber power;
      --plot draws the RMS displacement along the span
  sweep MODEL --from F0 --to F1 --step DF [--probe X]... [--plot FILE.svg]
      frequency response at each probe position X in m (default: each force position),
      every attachment and absorber, F0, F0 + DF, ... <= F1 Hz; --plot draws |w| (log) and
      phase at each probe

  static MODEL [--stations K]
      the conductor's sag under gravity (needs [gravity]): sag profile at K stations (default
      101), midspan and largest sag, sag, slope and tension at every device, tension along the
      span, support reactions; with [gravity], `modes` gives the in-plane modes about this state

  fit MODEL --measured FILE [--fit tension,flexural_rigidity[,axial_rigidity]] [--write FILE]
      effective tension and EI (and EA, with [gravity]) from measured frequencies
      (TOML [[mode]] n, frequency): bounded least squares on the FE model, 1σ from the
      residuals; --write saves the updated model (comments kept)

  track MODEL [--strategy hill|scan|parabolic|all] [--start X] [--frequency F] [--robot NAME]
        [--step S] [--margin M] [--region A:B] [--noise SIGMA] [--seed N] [--max-steps N]
        [--plot FILE.svg]
      the robot's simulated antinode search; with --study RUNS [--modes A:B], many random runs;
      --plot draws each path over the robot's response G_RMS(x) (not with --study)
  transient MODEL --duration S [--dt DT] [--probe X]... [--scheme newmark|generalized-alpha]
            [--rho-inf R] [--beta B --gamma G] [--rms-periods N] [--stations K] [--every K]
            [--zeta-fit F1:F2] [--robot-update woodbury|refactor] [--plot FILE.svg]
      time integration from rest under the model's [[forces]] (devices with `motion` move):
      histories at each probe (default: each force position), absorber strokes, energy
      balance, RMS profile over the last N periods (default 10); csv: the histories;
      --plot draws w(t) at the probes and under each device, with absorber strokes

  aeolian MODEL [--plot FILE.svg]
      Aeolian severity from the model's [aeolian] table: at each wind speed the locked-in
      mode, the energy balance on it, clamp strain and stress, and the fatigue life, per
      device configuration (bare, Stockbridge dampers, robot, robot at the antinode);
      `spanfe help aeolian` lists the keys
  damper MODEL --name NAME [--from F0 --to F1 --step DF]
      a Stockbridge damper's impedance Z(f) = F/v at its clamp, and its four resonances

  study STUDY [--shard K/N] [--resume] [--threads N] [--checkpoint S] [--format csv|json]
        [--output FILE]
      a parameter study (TOML: model, device, [[axis]], [output]); the CSV's first line is a
      `# spanfe-study` provenance comment (engine version, study and model SHA-256, shard);
      --threads: worker threads (default: all cores; the rows do not depend on it);
      --resume keeps the rows of --output that are this study's, saved every S s (default 30)
  study merge FILE... [--output FILE]
      joins shard CSVs; refuses shards of other studies or engines, missing or duplicated rows
  study STUDY --slurm DIR (--shards N | --task-time T) [--max-running K] [--cpus-per-task C]
        [--partition P] [--account A] [--time LIMIT] [--checkpoint S] [--engine PATH]
        [--output MERGED] [--submit]
      writes DIR/array.sh (a Slurm job array, one resumable shard per task, C threads each)
      and DIR/merge.sh (the merge, to run after the array: --dependency=afterok); --task-time
      chooses N from the first configuration timed on one thread; --submit runs sbatch and
      prints the job ids; the tasks run this executable unless --engine names another
  validate [CASE...] [--dir DIR] [--report OUT]
      run the validation catalogue (default DIR: validation); exit 1 if an asserted case fails;
      --report writes OUT/report.md with one SVG plot per case; --side-by-side yes pivots
      the cases into one table (a column per case and per reference)

options for every command:
  --format table|csv|json   output format (default table)
  --output FILE             write the result to FILE (whole or not at all) instead of stdout
a --plot FILE ending in .png is rendered to a PNG image (with the font the build ships),
any other --plot FILE.svg is written as SVG";

/// Parsed `--key value` options and positional arguments of one command.
pub(crate) struct Args {
    command: String,
    positional: Vec<String>,
    options: Vec<(String, String)>,
}

const CLI: &str = "command line";

pub(crate) fn usage_error(key: &str, reason: impl Into<String>) -> Error {
    Error::Input(InputError::new(CLI, key, reason))
}

impl Args {
    pub(crate) fn parse(argv: &[String], known: &[&str]) -> Result<Args, Error> {
        Self::parse_repeatable(argv, known, &[])
    }

    /// Like [`Args::parse`], but the options in `repeatable` may be given more than once
    /// (read them with [`Args::get_all`]).
    pub(crate) fn parse_repeatable(
        argv: &[String],
        known: &[&str],
        repeatable: &[&str],
    ) -> Result<Args, Error> {
        let mut it = argv.iter();
        let command = it.next().cloned().unwrap_or_default();
        let mut positional = Vec::new();
        let mut options = Vec::new();
        while let Some(a) = it.next() {
            if let Some(name) = a.strip_prefix("--") {
                let (name, inline) = match name.split_once('=') {
                    Some((n, v)) => (n.to_string(), Some(v.to_string())),
                    None => (name.to_string(), None),
                };
                if !known.contains(&name.as_str()) {
                    return Err(usage_error(
                        &format!("--{name}"),
                        format!("unknown option for `{command}` (try --help)"),
                    ));
                }
                let value = match inline {
                    Some(v) => v,
                    None => it
                        .next()
                        .cloned()
                        .ok_or_else(|| usage_error(&format!("--{name}"), "needs a value"))?,
                };
                if !repeatable.contains(&name.as_str()) && options.iter().any(|(n, _)| *n == name) {
                    return Err(usage_error(&format!("--{name}"), "given twice"));
                }
                options.push((name, value));
            } else {
                positional.push(a.clone());
            }
        }
        Ok(Args {
            command,
            positional,
            options,
        })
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

    pub(crate) fn format(&self) -> Result<Format, Error> {
        match self.get("format") {
            None => Ok(Format::Table),
            Some(s) => Format::parse(s).ok_or_else(|| {
                usage_error(
                    "--format",
                    format!("expected table, csv or json (got '{s}')"),
                )
            }),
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

/// Says on stderr that the model's Stockbridge dampers are left out of `command`'s system
/// (they are not yet unknowns of the modal and transient systems).
pub(crate) fn note_stockbridges(model: &Model, command: &str) {
    if !model.stockbridges.is_empty() {
        eprintln!(
            "spanfe: note: `{command}` leaves out the {} Stockbridge damper(s) (not yet unknowns of this system; `harmonic`, `sweep` and `aeolian` include them)",
            model.stockbridges.len()
        );
    }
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

/// Writes `bytes` to standard output; a failure other than a closed pipe is an error
/// (exit 1), never a silent loss.
pub(crate) fn to_stdout(bytes: &[u8]) -> Result<(), Error> {
    crate::output::write_stdout(bytes)
        .map_err(|e| Error::Output(format!("cannot write to standard output: {e}")))
}

fn cmd_modes(argv: &[String]) -> Result<(), Error> {
    let args = Args::parse(
        argv,
        &[
            "count",
            "band",
            "format",
            "output",
            "solver",
            "export-matrices",
            "plot",
            "modes",
            "x-range",
        ],
    )?;
    let path = args.model_path()?;
    let format = args.format()?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
    }
    let view = ModesView::parse(&args)?;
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
    let mut settings = Settings::default();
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
    let model = Model::from_file(&path)?;
    crate::warnings::report(&model);
    note_stockbridges(&model, "modes");
    let key = if count.is_some() { "--count" } else { "--band" };
    crate::budget::modes(&model, request, settings.method)?.check(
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
    emit(
        &args,
        report::modes::ModesDoc::new(&model, &table).render(format),
    )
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

fn cmd_validate(argv: &[String]) -> Result<(), Error> {
    use crate::validation;
    let args = Args::parse(argv, &["dir", "format", "output", "report", "side-by-side"])?;
    let root = PathBuf::from(args.get("dir").unwrap_or("validation"));
    let format = args.format()?;
    let mut dirs = validation::catalogue(&root)?;
    if !args.positional.is_empty() {
        for name in &args.positional {
            if !dirs
                .iter()
                .any(|d| d.file_name().is_some_and(|f| f == name.as_str()))
            {
                return Err(usage_error(
                    "CASE",
                    format!("no case `{name}` in {}", root.display()),
                ));
            }
        }
        dirs.retain(|d| {
            args.positional
                .iter()
                .any(|n| d.file_name().is_some_and(|f| f == n.as_str()))
        });
    }
    // every case is loaded and its size checked before the first runs
    let mut cases = Vec::new();
    for dir in &dirs {
        let case = validation::load_case(dir)?;
        // one modal job or one study column
        let estimate = match &case.study {
            Some(sc) => {
                let e = study::study_estimate(&sc.study)?;
                e.repeated(sc.study.len() as f64, "configurations")
            }
            None => {
                let top = *case.modes.iter().max().unwrap_or(&1);
                crate::budget::modes(&case.model, Request::Lowest(top), Method::Auto)?
            }
        };
        estimate.check(
            "CASE",
            &format!(
                "case `{}` asks for too much: fewer modes or a smaller study",
                case.name
            ),
        )?;
        cases.push(case);
    }
    let mut rows = Vec::new();
    for case in &cases {
        rows.extend(validation::run_case(case)?);
    }
    if let Some(dir) = args.get("report") {
        let dir = Path::new(dir);
        let io = |e: std::io::Error| {
            Error::Input(InputError::new(
                dir.display().to_string(),
                "--report",
                format!("cannot write the report: {e}"),
            ))
        };
        std::fs::create_dir_all(dir).map_err(io)?;
        let (md, svgs) = validation::markdown_report(&cases, &rows);
        for (name, svg) in svgs {
            report::write_atomic(&dir.join(name), svg.as_bytes()).map_err(io)?;
        }
        report::write_atomic(&dir.join("report.md"), md.as_bytes()).map_err(io)?;
    }
    let failed = rows
        .iter()
        .filter(|r| r.verdict == validation::Verdict::Fail)
        .count();
    let side = match args.get("side-by-side") {
        None => false,
        Some("yes") => true,
        Some(v) => {
            return Err(usage_error(
                "--side-by-side",
                format!("expected yes (got '{v}')"),
            ))
        }
    };
    let text = match format {
        Format::Table if side => validation::side_by_side(&cases, &rows),
        Format::Table => {
            let mut t = validation::table(&rows);
            let asserted = rows
                .iter()
                .filter(|r| r.verdict != validation::Verdict::Reported)
                .count();
            t.push_str(&format!(
                "\n{} case(s), {asserted} asserted comparison(s), {failed} failed\n",
                dirs.len()
            ));
            t
        }
        Format::Csv => report::validate::csv(&rows),
        Format::Json => report::validate::json(&rows, failed),
    };
    emit(&args, text)?;
    if failed > 0 {
        return Err(Error::Solve(crate::error::SolveError::new(format!(
            "{failed} asserted validation comparison(s) failed"
        ))));
    }
    Ok(())
}

/// Runs the command line `argv` (without the program name); returns the exit code.
pub fn run(argv: &[String]) -> i32 {
    crate::output::install();
    let result = match argv.first().map(String::as_str) {
        Some("help") if argv.get(1).map(String::as_str) == Some("aeolian") => {
            println!("{}", aeolian::HELP);
            Ok(())
        }
        None | Some("--help") | Some("-h") | Some("help") => {
            to_stdout(format!("{USAGE}\n").as_bytes())
        }
        Some("--version") | Some("-V") => {
            to_stdout(format!("spanfe {}\n", env!("CARGO_PKG_VERSION")).as_bytes())
        }
        Some("modes") => cmd_modes(argv),
        Some("harmonic") => harmonic::cmd_harmonic(argv),
        Some("sweep") => harmonic::cmd_sweep(argv),
        Some("static") => statics::cmd_static(argv),
        Some("fit") => fit::cmd_fit(argv),
        Some("validate") => cmd_validate(argv),
        Some("track") => track::cmd_track(argv),
        Some("study") => study::cmd_study(argv),
        Some("aeolian") => aeolian::cmd_aeolian(argv),
        Some("damper") => aeolian::cmd_damper(argv),
        Some("transient") => transient::cmd_transient(argv),
        Some(other) => Err(usage_error(
            "",
            format!("unknown command `{other}` (try --help)"),
        )),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("spanfe: {e}");
            e.exit_code()
        }
    }
}
