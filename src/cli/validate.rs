//! `spanfe validate`: run the validation catalogue (or the cases named) against its
//! references, optionally writing the Markdown report with plots;
//! [`crate::report::validate`] writes the comparisons as a table, CSV or JSON.

use super::{emit, study, usage_error, Args};
use crate::error::{Error, InputError};
use crate::modal::{Method, Request};
use crate::report::{self, Document, Format};
use crate::validation;
use std::path::{Path, PathBuf};

/// `spanfe validate [CASE ...] [--dir DIR] [--report DIR] [--side-by-side]`.
pub(super) fn cmd_validate(args: &Args) -> Result<(), Error> {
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
    let doc = report::validate::ValidationDoc::new(&cases, &rows);
    let text = match format {
        Format::Table if args.flag("side-by-side") => doc.side_by_side(),
        _ => doc.render(format),
    };
    emit(args, text)?;
    let failed = doc.failed;
    if failed > 0 {
        return Err(Error::Solve(crate::error::SolveError::new(format!(
            "{failed} asserted validation comparison(s) failed"
        ))));
    }
    Ok(())
}
