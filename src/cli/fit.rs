//! `spanfe fit`: identify the effective tension and bending stiffness from measured
//! frequencies (see [`crate::fit`]) and optionally write the updated model;
//! [`crate::report::fit`] writes the fit as a table, CSV or JSON.

use super::{emit, usage_error, Args};
use crate::error::{Error, InputError, SolveError};
use crate::fit::{self, Measured, Options, Parameter};
use crate::model::Model;
use crate::report::{self, Document};
use std::path::Path;

fn parse_parameters(s: &str) -> Result<Vec<Parameter>, Error> {
    let mut out = Vec::new();
    for word in s.split(',').map(str::trim) {
        let p = match word {
            "T" | "tension" => Parameter::Tension,
            "EI" | "flexural_rigidity" => Parameter::FlexuralRigidity,
            "EA" | "axial_rigidity" => Parameter::AxialRigidity,
            _ => {
                return Err(usage_error(
                    "--fit",
                    format!(
                        "expected tension, flexural_rigidity and/or axial_rigidity, comma-separated (got '{s}')"
                    ),
                ))
            }
        };
        if out.contains(&p) {
            return Err(usage_error("--fit", format!("{} given twice", p.key())));
        }
        out.push(p);
    }
    Ok(out)
}

pub(crate) fn cmd_fit(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    let measured_path = args
        .get("measured")
        .ok_or_else(|| usage_error("--measured", "missing: the measured-frequency file (TOML)"))?;
    let mut options = Options::default();
    if let Some(s) = args.get("fit") {
        options.parameters = parse_parameters(s)?;
    }
    let model = args.load_model(&path)?;
    crate::warnings::report(&model);
    let measured = Measured::from_file(Path::new(measured_path), &model)?;
    // each Levenberg–Marquardt iteration solves the model once per free parameter and once
    // more; the mesh of the highest measured mode bounds every one of those solves
    let top = measured.modes.iter().map(|m| m.n).max().unwrap_or(1);
    let solves = options.max_iterations * (options.parameters.len() + 1);
    let request = crate::modal::Request::Lowest(top);
    crate::budget::modes(&model, request, crate::modal::Method::Auto)?
        .repeated(solves as f64, "model solves")
        .check(
            "--measured",
            "fit to fewer or lower modes, or set a coarser [mesh] tolerance",
        )?;
    let result = fit::fit(&model, &measured, &options)?;
    if let Some(out) = args.get("write") {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| InputError::new(&label, "", format!("cannot read the file: {e}")))?;
        let updated = fit::updated_model_text(&text, &result, measured_path).map_err(|r| {
            InputError::new(&label, "conductor", format!("cannot update the model: {r}"))
        })?;
        // the written model must read back with the fitted values
        let back = Model::from_toml_str(&updated, out)
            .map_err(|e| SolveError::new(format!("the updated model does not read back: {e}")))?;
        for p in result.parameters.iter().filter(|p| p.fitted) {
            let want: f64 = fit::model_number(p.value).parse().unwrap_or(f64::NAN);
            let got = p.parameter.of(&back);
            if got != want {
                return Err(Error::Solve(SolveError::new(format!(
                    "the updated model reads {} = {got}, not the fitted {want}",
                    p.parameter.key()
                ))));
            }
        }
        report::write_atomic(Path::new(out), updated.as_bytes()).map_err(|e| {
            Error::Input(InputError::new(
                out,
                "",
                format!("cannot write the model: {e}"),
            ))
        })?;
    }
    emit(
        args,
        report::fit::FitDoc::new(&model, &path, &measured, &result).render(format),
    )
}
