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
    let args = Args::parse(&rest, &["shard", "format", "output"])?;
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
