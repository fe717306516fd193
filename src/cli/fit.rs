//! `spanfe fit`: identify the effective tension and bending stiffness from measured
//! frequencies (see [`crate::fit`]), report the fit, and optionally write the updated model.

use super::{emit, usage_error, Args};
use crate::error::{Error, InputError, SolveError};
use crate::fit::{self, Fit, Measured, Options, Parameter};
use crate::model::Model;
use crate::report::{self, Format};
use serde_json::{json, Value};
use std::fmt::Write as _;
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

/// A bound as `[lo, hi]`, or `≥ lo` when it has no upper end (no output spells infinity).
fn bound_text(b: [f64; 2]) -> String {
    if b[1].is_finite() {
        format!("[{}, {}]", sig(b[0], 6), sig(b[1], 6))
    } else {
        format!("≥ {}", sig(b[0], 6))
    }
}

/// `v` to `digits` significant digits, without trailing noise.
fn sig(v: f64, digits: usize) -> String {
    let r: f64 = format!("{v:.*e}", digits.saturating_sub(1))
        .parse()
        .unwrap_or(v);
    format!("{r}")
}

fn table(model: &Model, model_path: &Path, measured: &Measured, f: &Fit) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Fit of {} ({}) to {}",
        model.name,
        model_path.display(),
        measured.file
    );
    if let Some(src) = &measured.source {
        let _ = writeln!(s, "measurements: {src}");
    }
    let fitted: Vec<&str> = f
        .parameters
        .iter()
        .filter(|p| p.fitted)
        .map(|p| p.parameter.key())
        .collect();
    let _ = writeln!(
        s,
        "{} measured mode(s); fitted: {}; linear start (pinned formula) by clarabel: {} in {} iteration(s){}",
        f.modes.len(),
        fitted.join(", "),
        f.linear.status,
        f.linear.iterations,
        if f.linear.fallback {
            ", replaced by the exact active-set solution"
        } else {
            ""
        }
    );
    let _ = writeln!(
        s,
        "Levenberg–Marquardt on the FE model ({} Jacobian) from the {}: {} iteration(s), {} FE solve(s), {}",
        if f.finite_difference_jacobian {
            "finite-difference"
        } else {
            "exact"
        },
        f.started_from,
        f.iterations,
        f.evaluations,
        if f.converged {
            "converged"
        } else {
            "NOT converged"
        }
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:<26} {:>12} {:>12} {:>12} {:>10}  bounds",
        "parameter", "model", "linear est.", "fitted", "1σ"
    );
    for p in shown(model, f) {
        let label = format!("{} [{}]", p.parameter.key(), p.parameter.unit());
        if !p.fitted {
            let _ = writeln!(
                s,
                "{label:<26} {:>12} {:>12} {:>12} {:>10}  held",
                sig(p.initial, 7),
                "–",
                sig(p.value, 7),
                "–"
            );
            continue;
        }
        let sigma = match (p.sigma, p.at_bound) {
            (_, Some(side)) => format!("at {side}"),
            (Some(x), None) => sig(x, 3),
            (None, None) => "–".to_string(),
        };
        let _ = writeln!(
            s,
            "{label:<26} {:>12} {:>12} {:>12} {:>10}  {}",
            sig(p.initial, 7),
            sig(p.linear_estimate, 7),
            sig(p.value, 7),
            sigma,
            bound_text(p.bounds)
        );
    }
    if let Some(r) = f.correlation {
        let _ = writeln!(s, "correlation of the T and EI estimates: {r:+.3}");
    }
    if let Some(l) = &model.conductor.layup {
        let _ = writeln!(
            s,
            "stranding ({} wires): EI between {} N m² (wires slipping) and {} N m² (stuck); fitted EI = {}",
            l.wire_count(),
            sig(l.flexural_rigidity_min_nm2(), 4),
            sig(l.flexural_rigidity_max_nm2(), 4),
            sig(f.value(Parameter::FlexuralRigidity), 4)
        );
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "{:>5} {:>14} {:>12} {:>10} {:>12} {:>10}",
        "n", "measured [Hz]", "model [Hz]", "diff", "fitted [Hz]", "diff"
    );
    for m in &f.modes {
        let _ = writeln!(
            s,
            "{:>5} {:>14.4} {:>12.5} {:>+9.2}% {:>12.5} {:>+9.2}%",
            m.n,
            m.measured_hz,
            m.initial_hz,
            100.0 * m.initial_difference(),
            m.fitted_hz,
            100.0 * m.fitted_difference()
        );
    }
    let _ = writeln!(
        s,
        "RMS relative difference from the measurements: model {:.2} %, fitted {:.2} %",
        100.0 * f.rms_initial(),
        100.0 * f.rms_fitted()
    );
    let nodes: Vec<_> = f
        .modes
        .iter()
        .filter_map(|m| m.measured_nodes_m.as_ref().map(|x| (m, x)))
        .collect();
    if !nodes.is_empty() {
        let _ = writeln!(
            s,
            "\nnodes [m] (not fitted: shown beside the fitted model's):"
        );
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        for (m, x) in nodes {
            let _ = writeln!(
                s,
                "  mode {}: measured {}; fitted {}",
                m.n,
                fmt(x),
                fmt(&m.fitted_nodes_m)
            );
        }
    }
    for n in &f.notes {
        let _ = writeln!(s, "note: {n}");
    }
    s
}

fn json_of(model: &Model, model_path: &Path, measured: &Measured, f: &Fit) -> Value {
    let finite = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    let params: Vec<Value> = shown(model, f)
        .map(|p| {
            json!({
                "name": p.parameter.key(),
                "unit": p.parameter.unit(),
                "fitted": p.fitted,
                "model": p.initial,
                "linear_estimate": p.linear_estimate,
                "value": p.value,
                "sigma": p.sigma,
                "lower_bound": p.bounds[0],
                "upper_bound": finite(p.bounds[1]),
                "at_bound": p.at_bound,
            })
        })
        .collect();
    let modes: Vec<Value> = f
        .modes
        .iter()
        .map(|m| {
            json!({
                "n": m.n,
                "measured_hz": m.measured_hz,
                "model_hz": m.initial_hz,
                "model_difference": m.initial_difference(),
                "fitted_hz": m.fitted_hz,
                "fitted_difference": m.fitted_difference(),
                "measured_nodes_m": m.measured_nodes_m,
                "fitted_nodes_m": m.fitted_nodes_m,
            })
        })
        .collect();
    let layup = model.conductor.layup.as_ref().map(|l| {
        json!({
            "wires": l.wire_count(),
            "flexural_rigidity_min_nm2": l.flexural_rigidity_min_nm2(),
            "flexural_rigidity_max_nm2": l.flexural_rigidity_max_nm2(),
        })
    });
    json!({
        "model": model_path.display().to_string(),
        "name": model.name,
        "measured": measured.file,
        "source": measured.source,
        "parameters": params,
        "correlation": f.correlation,
        "modes": modes,
        "rms_relative_difference_model": f.rms_initial(),
        "rms_relative_difference_fitted": f.rms_fitted(),
        "residual": "f_model / f_measured − 1 per mode; sigma = sqrt(diag(s² (JᵀJ)⁻¹)), s² = Σr²/(modes − free parameters)",
        "linear_start": {
            "solver": "clarabel",
            "status": f.linear.status,
            "iterations": f.linear.iterations,
            "fallback_active_set": f.linear.fallback,
        },
        "started_from": f.started_from,
        "iterations": f.iterations,
        "fe_solves": f.evaluations,
        "jacobian": if f.finite_difference_jacobian { "finite differences" } else { "exact (Hellmann–Feynman)" },
        "converged": f.converged,
        "layup": layup,
        "notes": f.notes,
    })
}

/// The parameters worth showing: EA only when fitted or when gravity makes it matter.
fn shown<'a>(model: &Model, f: &'a Fit) -> impl Iterator<Item = &'a fit::FittedParameter> {
    let gravity = model.gravity.is_some();
    f.parameters
        .iter()
        .filter(move |p| p.fitted || gravity || p.parameter != Parameter::AxialRigidity)
}

fn csv(model: &Model, f: &Fit) -> String {
    let mut s =
        String::from("item,n,measured,model,model_difference,fitted,fitted_difference,sigma\n");
    for p in shown(model, f) {
        let _ = writeln!(
            s,
            "{},,,{},,{},,{}",
            p.parameter.key(),
            p.initial,
            p.value,
            p.sigma.map_or(String::new(), |x| x.to_string())
        );
    }
    for m in &f.modes {
        let _ = writeln!(
            s,
            "mode,{},{},{},{},{},{},",
            m.n,
            m.measured_hz,
            m.initial_hz,
            m.initial_difference(),
            m.fitted_hz,
            m.fitted_difference()
        );
    }
    s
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
    let text = match format {
        Format::Table => table(&model, &path, &measured, &result),
        Format::Csv => csv(&model, &result),
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&json_of(&model, &path, &measured, &result))
                .expect("JSON of plain data");
            s.push('\n');
            s
        }
    };
    emit(args, text)
}
