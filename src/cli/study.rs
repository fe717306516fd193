//! `spanfe study`: parameter studies over a grid of device configurations, with shards,
//! resume and merge (see [`crate::study`]).

use super::{usage_error, Args};
use crate::error::{Error, InputError};
use crate::report::{self, Format};
use crate::study::{self, Study};
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::Path;

/// Configurations computed between two writes of the output file.
const CHUNK: usize = 256;

fn io_error(path: &str, what: &str, e: std::io::Error) -> Error {
    Error::Input(InputError::new(path, "", format!("cannot {what}: {e}")))
}

fn parse_shard(s: &str) -> Result<(usize, usize), Error> {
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

/// Rows of a study CSV keyed by index, after checking its header is `header`.
fn read_rows(
    path: &str,
    text: &str,
    header: Option<&str>,
) -> Result<(String, Vec<(usize, String)>), Error> {
    let mut lines = text.lines();
    let head = lines
        .next()
        .ok_or_else(|| Error::Input(InputError::new(path, "", "empty file: no CSV header")))?;
    if let Some(h) = header {
        if head != h {
            return Err(Error::Input(InputError::new(
                path,
                "header",
                format!(
                    "the columns differ from this study's ({})",
                    first_difference(head, h)
                ),
            )));
        }
    }
    let mut rows = Vec::new();
    for (k, line) in lines.enumerate() {
        if line.is_empty() {
            continue;
        }
        let field = line.split(',').next().unwrap_or("");
        let index: usize = field.parse().map_err(|_| {
            Error::Input(InputError::new(
                path,
                format!("line {}", k + 2),
                format!("expected a configuration index in the first column (got '{field}')"),
            ))
        })?;
        rows.push((index, line.to_string()));
    }
    Ok((head.to_string(), rows))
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

fn render_csv(header: &str, rows: &BTreeMap<usize, String>) -> String {
    let mut s = String::with_capacity(header.len() + rows.len() * 200);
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
        None => {
            use std::io::Write;
            let _ = std::io::stdout().lock().write_all(text.as_bytes());
            Ok(())
        }
    }
}

/// `spanfe study STUDY.toml ...` and `spanfe study merge FILE...`.
pub(crate) fn cmd_study(argv: &[String]) -> Result<(), Error> {
    if argv.get(1).map(String::as_str) == Some("merge") {
        return cmd_merge(&argv[1..]);
    }
    // --resume is a flag without a value
    let resume = argv.iter().any(|a| a == "--resume");
    let rest: Vec<String> = argv.iter().filter(|a| *a != "--resume").cloned().collect();
    let args = Args::parse(&rest, &["shard", "format", "output", "plot", "plot-column"])?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
        if args.get("shard").is_some() {
            return Err(usage_error(
                "--plot",
                "plot a whole study, not a shard (merge the shards first)",
            ));
        }
    }
    let path = args.model_path().map_err(|_| {
        usage_error(
            "STUDY",
            "`study` needs one study file: spanfe study STUDY.toml",
        )
    })?;
    let format = match args.get("format") {
        None | Some("csv") => Format::Csv,
        Some("json") => Format::Json,
        Some(s) => {
            return Err(usage_error(
                "--format",
                format!("expected csv or json for a study (got '{s}')"),
            ))
        }
    };
    let (k, n) = match args.get("shard") {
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
    let study = Study::from_file(&path)?;
    crate::warnings::report(&study.model);
    let header = study.columns().join(",");
    let mine: Vec<usize> = (0..study.len()).filter(|i| i % n == k - 1).collect();
    let mut done: BTreeMap<usize, String> = BTreeMap::new();
    if resume {
        let out = output.expect("checked");
        match std::fs::read_to_string(out) {
            Ok(text) => {
                for (i, line) in read_rows(out, &text, Some(&header))?.1 {
                    if i % n == k - 1 && i < study.len() {
                        done.insert(i, line);
                    } else {
                        return Err(Error::Input(InputError::new(
                            out,
                            "index",
                            format!(
                                "configuration {i} does not belong to shard {k}/{n} of this study"
                            ),
                        )));
                    }
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(io_error(out, "read the output to resume", e)),
        }
    }
    let todo: Vec<usize> = mine
        .iter()
        .copied()
        .filter(|i| !done.contains_key(i))
        .collect();
    let refs = study::references(&study, &mine)?;
    let progress = std::io::stderr().is_terminal();
    let mut rows: Vec<study::Row> = Vec::new();
    let chunk_writes = format == Format::Csv && output.is_some();
    let mut finished = mine.len() - todo.len();
    for chunk in todo.chunks(CHUNK) {
        let got = study::run(&study, &refs, chunk)?;
        if format == Format::Csv {
            for r in got {
                let mut line = r.csv();
                line.pop();
                done.insert(r.index, line);
            }
            if chunk_writes {
                write(output.expect("checked"), &render_csv(&header, &done))?;
            }
        } else {
            rows.extend(got);
        }
        finished += chunk.len();
        if progress {
            eprint!("\rstudy: {finished}/{} configurations", mine.len());
        }
    }
    if progress {
        eprintln!();
    }
    if let Some(p) = args.get("plot") {
        if format != Format::Csv {
            return Err(usage_error(
                "--plot",
                "plots are drawn from the CSV rows: use --format csv",
            ));
        }
        let svg = plot_study(&study, &header, &done, args.get("plot-column"))?;
        crate::plot::write_plot(std::path::Path::new(p), &svg)?;
    }
    match format {
        Format::Json => {
            rows.sort_by_key(|r| r.index);
            let mut s = serde_json::to_string_pretty(&study::json(&study, &rows))
                .expect("JSON of plain data");
            s.push('\n');
            emit_text(output, &s)
        }
        _ => emit_text(output, &render_csv(&header, &done)),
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

/// `spanfe study merge FILE... [--output FILE]`: joins shard CSVs.
fn cmd_merge(argv: &[String]) -> Result<(), Error> {
    let args = Args::parse(argv, &["output"])?;
    if args.positional.is_empty() {
        return Err(usage_error(
            "FILE",
            "`study merge` needs the shard CSV files",
        ));
    }
    let mut header: Option<String> = None;
    let mut rows: BTreeMap<usize, (String, String)> = BTreeMap::new();
    let mut total: Option<(usize, String)> = None;
    for file in &args.positional {
        let text =
            std::fs::read_to_string(file).map_err(|e| io_error(file, "read the shard", e))?;
        let (head, lines) = read_rows(file, &text, header.as_deref())?;
        if header.is_none() {
            if head.split(',').nth(1) != Some("configurations") {
                return Err(Error::Input(InputError::new(
                    file,
                    "header",
                    "not a study CSV (expected index,configurations,...)",
                )));
            }
            header = Some(head);
        }
        for (i, line) in lines {
            let t: usize = line
                .split(',')
                .nth(1)
                .and_then(|s| s.parse().ok())
                .ok_or_else(|| {
                    Error::Input(InputError::new(
                        file,
                        format!("index {i}"),
                        "no configuration count in the second column",
                    ))
                })?;
            match &total {
                None => total = Some((t, file.clone())),
                Some((t0, f0)) if *t0 != t => {
                    return Err(Error::Input(InputError::new(
                        file,
                        "configurations",
                        format!(
                            "{t} configurations, but {f0} has {t0}: shards of different studies"
                        ),
                    )))
                }
                _ => {}
            }
            if let Some((other, _)) = rows.get(&i) {
                return Err(Error::Input(InputError::new(
                    file,
                    format!("index {i}"),
                    format!("duplicated: configuration {i} is also in {other}"),
                )));
            }
            rows.insert(i, (file.clone(), line));
        }
    }
    let header = header.expect("at least one file");
    let Some((total, _)) = total else {
        return Err(usage_error("FILE", "the shards hold no configurations"));
    };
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
    if let Some(i) = rows.keys().find(|i| **i >= total) {
        return Err(usage_error(
            "FILE",
            format!("configuration {i} is beyond the study's {total}"),
        ));
    }
    let lines: BTreeMap<usize, String> = rows.into_iter().map(|(i, (_, l))| (i, l)).collect();
    emit_text(args.get("output"), &render_csv(&header, &lines))
}
