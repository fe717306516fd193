//! `spanfe transient`: time integration of the model's forces from rest, with moving
//! devices; argument checks and the run; [`crate::report::transient`] writes its table,
//! CSV and JSON.

use super::{emit, usage_error, Args};
use crate::error::Error;
use crate::model::Model;
use crate::report::Document;
use crate::transient::{self, RobotUpdate, Run, Scheme, Settings, Transient};

fn number(args: &Args, name: &str, what: &str) -> Result<Option<f64>, Error> {
    match args.get(name) {
        None => Ok(None),
        Some(s) => match s.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(usage_error(
                &format!("--{name}"),
                format!("expected {what} (got '{s}')"),
            )),
        },
    }
}

fn positive(args: &Args, name: &str, what: &str) -> Result<Option<f64>, Error> {
    match number(args, name, what)? {
        Some(x) if x > 0.0 => Ok(Some(x)),
        Some(_) => Err(usage_error(
            &format!("--{name}"),
            format!("expected {what} (got '{}')", args.get(name).unwrap_or("")),
        )),
        None => Ok(None),
    }
}

fn scheme(args: &Args) -> Result<Scheme, Error> {
    let name = args.get("scheme").unwrap_or("newmark");
    let rho = number(args, "rho-inf", "a spectral radius in [0, 1]")?;
    let beta = number(args, "beta", "a number β")?;
    let gamma = number(args, "gamma", "a number γ")?;
    let s = match name {
        "newmark" => {
            if rho.is_some() {
                return Err(usage_error(
                    "--rho-inf",
                    "belongs to --scheme generalized-alpha",
                ));
            }
            Scheme::Newmark {
                beta: beta.unwrap_or(0.25),
                gamma: gamma.unwrap_or(0.5),
            }
        }
        "generalized-alpha" => {
            if beta.is_some() || gamma.is_some() {
                let k = if beta.is_some() { "--beta" } else { "--gamma" };
                return Err(usage_error(
                    k,
                    "belongs to --scheme newmark (generalized-α takes --rho-inf)",
                ));
            }
            Scheme::GeneralizedAlpha {
                rho_inf: rho.unwrap_or(transient::DEFAULT_RHO_INF),
            }
        }
        other => {
            return Err(usage_error(
                "--scheme",
                format!("expected newmark or generalized-alpha (got '{other}')"),
            ))
        }
    };
    let key = match s {
        Scheme::Newmark { .. } => {
            if args.get("gamma").is_some() && args.get("beta").is_none() {
                "--gamma"
            } else {
                "--beta"
            }
        }
        Scheme::GeneralizedAlpha { .. } => "--rho-inf",
    };
    s.check().map_err(|r| usage_error(key, r))?;
    Ok(s)
}

fn fit_option(args: &Args) -> Result<Option<(f64, f64)>, Error> {
    let Some(s) = args.get("zeta-fit") else {
        return Ok(None);
    };
    let bad = || {
        usage_error(
            "--zeta-fit",
            format!("expected F1:F2 in Hz with 0 < F1 ≤ F2 (got '{s}')"),
        )
    };
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let f1: f64 = a.trim().parse().map_err(|_| bad())?;
    let f2: f64 = b.trim().parse().map_err(|_| bad())?;
    if !(f1.is_finite() && f2.is_finite() && f1 > 0.0 && f2 >= f1) {
        return Err(bad());
    }
    Ok(Some((f1, f2)))
}

/// `spanfe transient MODEL --duration S [options]`.
pub(super) fn cmd_transient(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
    }
    let duration = positive(args, "duration", "a duration > 0 in s")?
        .ok_or_else(|| usage_error("--duration", "missing (the length of the run in s)"))?;
    let dt = positive(args, "dt", "a time step > 0 in s")?;
    let scheme = scheme(args)?;
    let mut probes = Vec::new();
    for s in args.get_all("probe") {
        match s.trim().parse::<f64>() {
            Ok(x) if x.is_finite() => probes.push(x),
            _ => {
                return Err(usage_error(
                    "--probe",
                    format!("expected a position in m (got '{s}')"),
                ))
            }
        }
    }
    let robot_update = match args.get("robot-update") {
        None | Some("woodbury") => RobotUpdate::Woodbury,
        Some("refactor") => RobotUpdate::Refactor,
        Some(other) => {
            return Err(usage_error(
                "--robot-update",
                format!("expected woodbury or refactor (got '{other}')"),
            ))
        }
    };
    let mut settings = Settings::new(duration);
    settings.scheme = scheme;
    settings.dt_s = dt;
    settings.rms_periods = args
        .positive_integer("rms-periods")?
        .unwrap_or(transient::DEFAULT_RMS_PERIODS);
    settings.stations = args
        .positive_integer("stations")?
        .unwrap_or(transient::DEFAULT_STATIONS);
    settings.every = args.positive_integer("every")?;
    settings.zeta_fit_hz = fit_option(args)?;
    settings.robot_update = robot_update;
    let model = args.load_model(&path)?;
    crate::warnings::report(&model);
    if probes.is_empty() {
        for f in &model.forces {
            if !probes.contains(&f.position_m) {
                probes.push(f.position_m);
            }
        }
    }
    settings.probes_m = probes;
    // the time grid and the mesh are fixed before the run: its size is known up front
    let plan = transient::plan(&model, &settings)?;
    let choice = transient::mesh_for(&model, &plan);
    choice.require_resolved(&model)?;
    crate::budget::transient(&model, &choice, plan.steps).check(
        if settings.dt_s.is_some() {
            "--dt"
        } else {
            "--duration"
        },
        "use a shorter run or a larger --dt, or set a coarser [mesh] tolerance",
    )?;
    let job = Transient::new(&model, &settings)?;
    let run = job.run()?;
    let warnings = job.warnings();
    if let Some(p) = args.get("plot") {
        transient_chart(&model, &run).write(std::path::Path::new(p))?;
    }
    for w in &warnings {
        eprintln!("spanfe: warning: {w}");
    }
    emit(
        args,
        crate::report::transient::TransientDoc::new(&model, &job, &run, &warnings).render(format),
    )
}

/// Time histories: w(t) at each probe, and the conductor under (and the absorber stroke of)
/// each device; long runs are thinned for drawing with their peaks kept.
fn transient_chart(model: &Model, run: &Run) -> crate::plot::Chart {
    use crate::plot::{decimate, Chart, Panel, Series};
    const MAX_POINTS: usize = 4000;
    let history = |v: &[f64]| -> Vec<(f64, f64)> {
        let pts: Vec<(f64, f64)> = run
            .time_s
            .iter()
            .zip(v)
            .map(|(&t, &w)| (t, 1e3 * w))
            .collect();
        decimate(&pts, MAX_POINTS)
    };
    let mut probes = Panel::new("displacement w at the probes [mm]");
    for p in &run.probes {
        probes.series.push(Series::line(
            format!("w at {} m", p.position_m),
            history(&p.displacement_m),
        ));
    }
    let mut chart =
        Chart::new(format!("{}: transient from rest", model.name), "time t [s]").panel(probes);
    if !run.devices.is_empty() {
        let mut devices = Panel::new("devices: conductor w and stroke y − w [mm]");
        for d in &run.devices {
            devices.series.push(Series::line(
                format!("w under {}", d.name),
                history(&d.conductor_m),
            ));
            if let Some(stroke) = &d.stroke_m {
                devices.series.push(Series::line(
                    format!("stroke of {}", d.name),
                    history(stroke),
                ));
            }
        }
        chart = chart.panel(devices);
    }
    chart
}
