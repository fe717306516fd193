//! `spanfe study`: parameter studies over a grid of device configurations, with shards,
//! resume, merge and Slurm job arrays (see [`crate::study`] and [`crate::slurm`]).

use super::{usage_error, Args};
use crate::error::{Error, InputError};
use crate::report::{self, Format};
use crate::study::{self, Provenance, Study};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

/// Default seconds between two saves of the finished rows to `--output` (`--checkpoint`).
const CHECKPOINT_S: f64 = 30.0;

/// Configurations per parallel batch, per worker thread: enough to keep the threads
/// balanced, few enough that a due checkpoint follows soon.
const BATCH_PER_THREAD: usize = 4;

fn input(file: &str, key: impl Into<String>, reason: impl Into<String>) -> Error {
    Error::Input(InputError::new(file, key, reason))
}

fn io_error(path: &str, what: &str, e: std::io::Error) -> Error {
    input(path, "", format!("cannot {what}: {e}"))
}

pub(crate) fn parse_shard(s: &str) -> Result<(usize, usize), Error> {
    let bad = || {
        usage_error(
            "--shard",
            format!("expected K/N with 1 ≤ K ≤ N (got '{s}')"),
        )
    };
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// A study CSV read back.
struct StudyCsv {
    provenance: Provenance,
    /// The column names line.
    header: String,
    /// Whole rows, in file order, with their configuration index.
    rows: Vec<(usize, String)>,
    /// Whether a last row that was not whole was dropped.
    dropped_tail: bool,
}

/// Reads a study CSV: the provenance line, the header, then rows of exactly the header's
/// number of fields, each ending in a newline. With `tolerate_tail`, a last row that is not
/// whole (cut short by an interrupted copy or write) is dropped and reported in
/// [`StudyCsv::dropped_tail`]; anywhere else, and without `tolerate_tail`, it is an error.
fn parse_csv(path: &str, text: &str, tolerate_tail: bool) -> Result<StudyCsv, Error> {
    let complete = text.ends_with('\n');
    let mut lines: Vec<&str> = text.split('\n').collect();
    if complete {
        lines.pop();
    }
    let provenance = lines
        .first()
        .and_then(|l| Provenance::parse(l))
        .ok_or_else(|| {
            input(
                path,
                "line 1",
                "no provenance line (# spanfe-study engine=… study_sha256=…): not a study CSV \
                 written by this engine",
            )
        })?;
    let header = match lines.get(1) {
        Some(h) if lines.len() > 2 || complete => h.to_string(),
        _ => return Err(input(path, "line 2", "no whole CSV header")),
    };
    let columns = header.split(',').count();
    let last = lines.len() - 1;
    let mut rows = Vec::new();
    let mut dropped_tail = false;
    for (k, line) in lines.iter().enumerate().skip(2) {
        let fields = line.split(',').count();
        if fields != columns || (k == last && !complete) {
            if k == last && tolerate_tail {
                dropped_tail = true;
                continue;
            }
            let why = if k == last && !complete {
                "the last row has no newline: the file was cut short".to_string()
            } else {
                format!("{fields} fields where the header has {columns}: a row cut short")
            };
            return Err(input(path, format!("line {}", k + 1), why));
        }
        let field = line.split(',').next().unwrap_or("");
        let index: usize = field.parse().map_err(|_| {
            input(
                path,
                format!("line {}", k + 1),
                format!("expected a configuration index in the first column (got '{field}')"),
            )
        })?;
        rows.push((index, line.to_string()));
    }
    Ok(StudyCsv {
        provenance,
        header,
        rows,
        dropped_tail,
    })
}

fn first_difference(a: &str, b: &str) -> String {
    let (x, y): (Vec<&str>, Vec<&str>) = (a.split(',').collect(), b.split(',').collect());
    for i in 0..x.len().max(y.len()) {
        let (p, q) = (
            x.get(i).copied().unwrap_or("∅"),
            y.get(i).copied().unwrap_or("∅"),
        );
        if p != q {
            return format!("column {}: '{p}' where '{q}' was expected", i + 1);
        }
    }
    "same columns".into()
}

fn render_csv(provenance: &Provenance, header: &str, rows: &BTreeMap<usize, String>) -> String {
    let mut s = String::with_capacity(200 + header.len() + rows.len() * 200);
    s.push_str(&provenance.line());
    s.push('\n');
    s.push_str(header);
    s.push('\n');
    for line in rows.values() {
        s.push_str(line);
        s.push('\n');
    }
    s
}

fn write(path: &str, text: &str) -> Result<(), Error> {
    report::write_atomic(Path::new(path), text.as_bytes())
        .map_err(|e| io_error(path, "write the output", e))
}

fn emit_text(output: Option<&str>, text: &str) -> Result<(), Error> {
    match output {
        Some(p) => write(p, text),
        None => super::to_stdout(text.as_bytes()),
    }
}

/// The finished rows of shard `k`/`n` of `study` in the `--resume` file `out`, after
/// checking they are this study's: the same provenance (engine, study and model hashes,
/// shard, grid size) and columns, each index of the shard once. A last row that is not whole
/// is dropped (and computed again).
fn resumed_rows(
    out: &str,
    study: &Study,
    (k, n): (usize, usize),
    header: &str,
) -> Result<BTreeMap<usize, String>, Error> {
    let text = match std::fs::read(out) {
        Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeMap::new()),
        Err(e) => return Err(io_error(out, "read the output to resume", e)),
    };
    if text.is_empty() {
        return Ok(BTreeMap::new());
    }
    let csv = parse_csv(out, &text, true)?;
    let expected = study.provenance(k, n);
    if let Some(why) = csv.provenance.mismatch(&expected) {
        return Err(input(
            out,
            "provenance",
            format!("{why}: these are not this study's rows (remove the file or choose another --output)"),
        ));
    }
    if csv.provenance.shard != (k, n) {
        return Err(input(
            out,
            "provenance",
            format!(
                "rows of shard {}/{}, and this run is shard {k}/{n}",
                csv.provenance.shard.0, csv.provenance.shard.1
            ),
        ));
    }
    if csv.header != header {
        return Err(input(
            out,
            "header",
            format!(
                "the columns differ from this study's ({})",
                first_difference(&csv.header, header)
            ),
        ));
    }
    let mut done = BTreeMap::new();
    for (i, line) in csv.rows {
        if i % n != k - 1 || i >= study.len() {
            return Err(input(
                out,
                "index",
                format!("configuration {i} does not belong to shard {k}/{n} of this study"),
            ));
        }
        if done.insert(i, line).is_some() {
            return Err(input(
                out,
                "index",
                format!("configuration {i} appears twice"),
            ));
        }
    }
    let mine = (study.len() + n - k) / n;
    super::note(&format!(
        "study: resuming {out}: {} of the {mine} configurations of shard {k}/{n} done{}",
        done.len(),
        if csv.dropped_tail {
            "; a last row cut short dropped, to be computed again"
        } else {
            ""
        }
    ));
    Ok(done)
}

/// The [`crate::budget`] estimate of one configuration of `study` (its first): the modal
/// solve and, with an output frequency, the harmonic solve.
pub(crate) fn study_estimate(study: &Study) -> Result<crate::budget::Estimate, Error> {
    let model = study.configure(0);
    let count = study.modes_to_solve(&model);
    let mut e = crate::budget::modes(
        &model,
        crate::modal::Request::Lowest(count),
        crate::modal::Method::Auto,
    )?;
    if let Some(f) = study.output.frequency_hz {
        let choice = crate::harmonic::mesh_for(&model, f);
        choice.require_resolved(&model)?;
        e.seconds += crate::budget::harmonic(&model, &choice, 1).seconds;
    }
    Ok(e)
}

/// `spanfe study STUDY.toml ...`, `spanfe study merge FILE...`, and with `--slurm DIR` the
/// job-array scripts of a study.
/// `--checkpoint S`: seconds between saves of a study's finished rows (`default` without it).
pub(crate) fn checkpoint_seconds(args: &Args, default: f64) -> Result<f64, Error> {
    Ok(match args.get("checkpoint") {
        None => default,
        Some(s) => match s.parse::<f64>() {
            Ok(x) if x.is_finite() && x >= 0.0 => x,
            _ => {
                return Err(usage_error(
                    "--checkpoint",
                    format!("expected seconds ≥ 0 (got '{s}')"),
                ))
            }
        },
    })
}

pub(crate) fn cmd_study(args: &Args) -> Result<(), Error> {
    let resume = args.flag("resume");
    let submit = args.flag("submit");
    let path = args.model_path().map_err(|_| {
        usage_error(
            "STUDY",
            "`study` needs one study file: spanfe study STUDY.toml",
        )
    })?;
    if let Some(dir) = args.get("slurm") {
        for flag in ["shard", "plot", "plot-column", "format"] {
            if args.get(flag).is_some() {
                return Err(usage_error(
                    &format!("--{flag}"),
                    "not with --slurm (the job scripts choose the shards and write CSV)",
                ));
            }
        }
        if resume {
            return Err(usage_error(
                "--resume",
                "not with --slurm (every task of the job array resumes its shard)",
            ));
        }
        return super::slurm::cmd_slurm(&path, dir, args, submit);
    }
    if submit {
        return Err(usage_error("--submit", "needs --slurm DIR"));
    }
    for o in super::slurm::OPTIONS {
        if args.get(o).is_some() {
            return Err(usage_error(&format!("--{o}"), "needs --slurm DIR"));
        }
    }
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
        if args.get("shard").is_some() {
            return Err(usage_error(
                "--plot",
                "plot a whole study, not a shard (merge the shards first)",
            ));
        }
    }
    let format = match args.get("format") {
        Some("csv") => Format::Csv,
        Some("json") => Format::Json,
        Some(s) => {
            return Err(usage_error(
                "--format",
                format!("a study writes its rows as csv or json, not as a table (got '{s}')"),
            ))
        }
        None => match args.get("output").map(|o| (o, super::format_of_extension(o))) {
            Some((_, Some(Format::Json))) => Format::Json,
            Some((o, Some(Format::Table))) => {
                return Err(usage_error(
                    "--output",
                    format!("a study writes its rows as csv or json, not as a table ('{o}'): name a .csv or .json file, or give --format"),
                ))
            }
            _ => Format::Csv,
        },
    };
    let shard = match args.get("shard") {
        Some(s) => parse_shard(s)?,
        None => (1, 1),
    };
    let output = args.get("output");
    if resume && (output.is_none() || format != Format::Csv) {
        return Err(usage_error(
            "--resume",
            "needs --output FILE in CSV format (the file whose finished rows are kept)",
        ));
    }
    let checkpoint = checkpoint_seconds(args, CHECKPOINT_S)?;
    let study = Study::from_file(&path)?;
    crate::warnings::report(&study.model);
    let mine_count = study.len().div_ceil(shard.1);
    study_estimate(&study)?
        .repeated(mine_count as f64, "configurations")
        .check(
            "STUDY",
            "use fewer axis values or shard the study (--shard K/N)",
        )?;
    let job = Job {
        study: &study,
        shard,
        format,
        output,
        resume,
        checkpoint: Duration::from_secs_f64(checkpoint),
        plot: args.get("plot"),
        plot_column: args.get("plot-column"),
    };
    job.run()
}

/// One run of a study (or of one shard), as the command line asked for it.
struct Job<'a> {
    study: &'a Study,
    shard: (usize, usize),
    format: Format,
    output: Option<&'a str>,
    resume: bool,
    /// Least time between two saves of the finished rows to the output.
    checkpoint: Duration,
    plot: Option<&'a str>,
    plot_column: Option<&'a str>,
}

impl Job<'_> {
    /// Computes the shard's configurations (in the current rayon pool) and writes them.
    fn run(&self) -> Result<(), Error> {
        let study = self.study;
        let (k, n) = self.shard;
        let provenance = study.provenance(k, n);
        let header = study.columns().join(",");
        let mine: Vec<usize> = (0..study.len()).filter(|i| i % n == k - 1).collect();
        let mut done = match (self.resume, self.output) {
            (true, Some(out)) => resumed_rows(out, study, self.shard, &header)?,
            _ => BTreeMap::new(),
        };
        let todo: Vec<usize> = mine
            .iter()
            .copied()
            .filter(|i| !done.contains_key(i))
            .collect();
        let started = Instant::now();
        let refs = study::references(study, &mine)?;
        let mut rows: Vec<study::Row> = Vec::new();
        let checkpoints = self.format == Format::Csv && self.output.is_some();
        // without checkpoints one parallel batch is best; with them, batches short enough
        // that a due save is not long delayed: the first of BATCH_PER_THREAD per thread,
        // each next one sized at the last one's pace to a tenth of the checkpoint interval
        // (the threads wait for each other, and a save runs on one, only between batches)
        let least = (BATCH_PER_THREAD * rayon::current_num_threads()).max(1);
        let mut batch = if checkpoints {
            least
        } else {
            todo.len().max(1)
        };
        let mut finished = mine.len() - todo.len();
        let mut saved = Instant::now();
        let bar = crate::progress::start("study", "configurations", mine.len());
        bar.inc(finished);
        let mut next = 0;
        while next < todo.len() {
            let chunk = &todo[next..(next + batch).min(todo.len())];
            next += chunk.len();
            let batch_started = Instant::now();
            let got = study::run_counted(study, &refs, chunk, &bar)?;
            if checkpoints {
                let per = batch_started.elapsed().as_secs_f64() / chunk.len() as f64;
                let fits = 0.1 * self.checkpoint.as_secs_f64() / per.max(1e-9);
                batch = (fits.min(todo.len() as f64) as usize).max(least);
            }
            if self.format == Format::Csv {
                use rayon::prelude::*;
                let lines: Vec<(usize, String)> = got
                    .into_par_iter()
                    .map(|r| {
                        let mut line = r.csv();
                        line.pop();
                        (r.index, line)
                    })
                    .collect();
                done.extend(lines);
            } else {
                rows.extend(got);
            }
            finished += chunk.len();
            if checkpoints && finished < mine.len() && saved.elapsed() >= self.checkpoint {
                write(
                    self.output.expect("checked"),
                    &render_csv(&provenance, &header, &done),
                )?;
                saved = Instant::now();
            }
        }
        drop(bar);
        if let Some(p) = self.plot {
            if self.format != Format::Csv {
                return Err(usage_error(
                    "--plot",
                    "plots are drawn from the CSV rows: use --format csv",
                ));
            }
            let svg = plot_study(study, &header, &done, self.plot_column)?;
            crate::plot::write_plot(std::path::Path::new(p), &svg)?;
        }
        match self.format {
            Format::Json => {
                rows.sort_by_key(|r| r.index);
                let mut s =
                    serde_json::to_string_pretty(&study::json_of_shard(study, &rows, self.shard))
                        .expect("JSON of plain data");
                s.push('\n');
                emit_text(self.output, &s)
            }
            _ => emit_text(self.output, &render_csv(&provenance, &header, &done)),
        }?;
        if let Some(out) = self.output {
            // for batch logs: what this run did
            super::note(&format!(
                "study: shard {k}/{n}: {} configurations ({} computed) in {:.2} s, written to {out}",
                mine.len(),
                todo.len(),
                started.elapsed().as_secs_f64()
            ));
        }
        Ok(())
    }
}

/// The column a study plot shows when `--plot-column` is not given: the shortening of the
/// device's loop when a mode is tracked, else the first reported mode's frequency shift.
fn default_plot_column(header: &[&str]) -> Option<String> {
    ["shortening_device_m", "shift1_hz", "f1_hz"]
        .iter()
        .find(|c| header.contains(c))
        .map(|c| c.to_string())
}

/// A plot of one column over the study's axes: a line per value of the first axis against
/// the second, or against the only axis; a heat map for two axes of more than six values
/// each. Studies with more than two varying axes are refused.
fn plot_study(
    study: &Study,
    header: &str,
    rows: &BTreeMap<usize, String>,
    column: Option<&str>,
) -> Result<String, Error> {
    use crate::plot::{Chart, Panel, Series};
    let names: Vec<&str> = header.split(',').collect();
    let col = match column {
        Some(c) => c.to_string(),
        None => default_plot_column(&names).ok_or_else(|| {
            usage_error(
                "--plot-column",
                "this study has no column to plot by default: name one",
            )
        })?,
    };
    let ci = names.iter().position(|n| *n == col).ok_or_else(|| {
        usage_error(
            "--plot-column",
            format!(
                "no column '{col}' in this study (columns: {})",
                names.join(", ")
            ),
        )
    })?;
    // axis columns follow `index` and `configurations`
    let varying: Vec<usize> = (0..study.axes.len())
        .filter(|&a| study.axes[a].values.len() > 1)
        .collect();
    if varying.is_empty() || varying.len() > 2 {
        return Err(usage_error(
            "--plot",
            format!(
                "a plot needs one or two axes with several values (this study varies {})",
                varying.len()
            ),
        ));
    }
    let value = |line: &str, j: usize| -> f64 {
        line.split(',')
            .nth(j)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    // grid position of each configuration (the last axis varies fastest), and its axis
    // coordinates as the CSV shows them
    let strides: Vec<usize> = (0..study.axes.len())
        .map(|a| study.axes[a + 1..].iter().map(|x| x.values.len()).product())
        .collect();
    let cell = |index: usize, a: usize| (index / strides[a]) % study.axes[a].values.len();
    let label = |a: usize| names[2 + a].to_string();
    let title = format!("{}: {col}", study.model.name);
    let coordinate = |a: usize, k: usize| {
        rows.iter()
            .find(|(i, _)| cell(**i, a) == k)
            .map_or(f64::NAN, |(_, l)| value(l, 2 + a))
    };
    if varying.len() == 1 {
        let a = varying[0];
        let mut pts: Vec<(f64, f64)> = rows
            .values()
            .map(|l| (value(l, 2 + a), value(l, ci)))
            .collect();
        pts.sort_by(|p, q| p.0.total_cmp(&q.0));
        let mut panel = Panel::new(col.clone());
        panel.series.push(Series::line(col.clone(), pts));
        return Ok(Chart::new(title, label(a)).panel(panel).to_svg());
    }
    let (a, b) = (varying[0], varying[1]);
    let (na, nb) = (study.axes[a].values.len(), study.axes[b].values.len());
    if na <= 6 {
        // a line per value of the first axis, against the second
        let mut panel = Panel::new(col.clone());
        for k in 0..na {
            let mut pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|(i, _)| cell(**i, a) == k)
                .map(|(_, l)| (value(l, 2 + b), value(l, ci)))
                .collect();
            pts.sort_by(|p, q| p.0.total_cmp(&q.0));
            panel.series.push(Series::line(
                format!("{} = {}", label(a), coordinate(a, k)),
                pts,
            ));
        }
        return Ok(Chart::new(title, label(b)).panel(panel).to_svg());
    }
    let mut z = vec![vec![f64::NAN; nb]; na];
    for (i, l) in rows {
        z[cell(*i, a)][cell(*i, b)] = value(l, ci);
    }
    let xs: Vec<f64> = (0..nb).map(|k| coordinate(b, k)).collect();
    let ys: Vec<f64> = (0..na).map(|k| coordinate(a, k)).collect();
    Ok(crate::plot::heatmap_svg(
        &title,
        &label(b),
        &label(a),
        &col,
        &xs,
        &ys,
        &z,
    ))
}

/// `spanfe study merge FILE... [--output FILE]`: joins shard CSVs into the file one run of
/// the whole study writes, after checking they are shards of one study by one engine
/// version, each shard once, every configuration once.
pub(crate) fn cmd_merge(args: &Args) -> Result<(), Error> {
    if args.positional.is_empty() {
        return Err(usage_error(
            "FILE",
            "`study merge` needs the shard CSV files",
        ));
    }
    // the first file's provenance and header, which every other file must share
    let mut first: Option<(String, Provenance, String)> = None;
    let mut shards: BTreeMap<usize, String> = BTreeMap::new();
    let mut rows: BTreeMap<usize, (String, String)> = BTreeMap::new();
    for file in &args.positional {
        let bytes = std::fs::read(file).map_err(|e| io_error(file, "read the shard", e))?;
        let csv = parse_csv(file, &String::from_utf8_lossy(&bytes), false)?;
        let p = &csv.provenance;
        let (k, n) = p.shard;
        match &first {
            None => first = Some((file.clone(), p.clone(), csv.header.clone())),
            Some((f0, p0, h0)) => {
                if let Some(why) = p.mismatch(p0) {
                    return Err(input(
                        file,
                        "provenance",
                        format!("{why} (in {f0}): shards of different studies or engines"),
                    ));
                }
                if n != p0.shard.1 {
                    return Err(input(
                        file,
                        "provenance",
                        format!("shard {k}/{n}, but {f0} is one of {} shards", p0.shard.1),
                    ));
                }
                if csv.header != *h0 {
                    return Err(input(
                        file,
                        "header",
                        format!(
                            "the columns differ from {f0}'s ({})",
                            first_difference(&csv.header, h0)
                        ),
                    ));
                }
            }
        }
        if let Some(other) = shards.insert(k, file.clone()) {
            return Err(input(
                file,
                "provenance",
                format!("duplicated: shard {k}/{n} is also {other}"),
            ));
        }
        for (i, line) in csv.rows {
            if i % n != k - 1 || i >= p.configurations {
                return Err(input(
                    file,
                    format!("index {i}"),
                    format!("configuration {i} does not belong to shard {k}/{n}"),
                ));
            }
            if let Some((other, _)) = rows.get(&i) {
                return Err(input(
                    file,
                    format!("index {i}"),
                    format!("duplicated: configuration {i} is also in {other}"),
                ));
            }
            rows.insert(i, (file.clone(), line));
        }
    }
    let (_, p0, header) = first.expect("at least one file");
    let total = p0.configurations;
    let missing: Vec<usize> = (0..total).filter(|i| !rows.contains_key(i)).collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(usage_error(
            "FILE",
            format!(
                "{} of {total} configurations missing (indices {}{})",
                missing.len(),
                shown.join(", "),
                if missing.len() > 10 { ", ..." } else { "" }
            ),
        ));
    }
    let lines: BTreeMap<usize, String> = rows.into_iter().map(|(i, (_, l))| (i, l)).collect();
    let whole = Provenance {
        shard: (1, 1),
        ..p0
    };
    emit_text(args.get("output"), &render_csv(&whole, &header, &lines))
}
