//! `spanfe transient`: time integration of the model's forces from rest, with moving
//! devices; argument checks, the run, and its table, CSV and JSON.

use super::{emit, usage_error, Args};
use crate::error::Error;
use crate::model::Model;
use crate::report::Format;
use crate::transient::{self, RobotUpdate, Run, Scheme, Settings, Transient};
use serde_json::{json, Map, Value};
use std::fmt::Write as _;

const CONVENTION: &str = "forces act as amplitude · sin(2π f t) from t = 0, the span at rest; \
     amplitude_m and phase_rad are the fundamental over the RMS window, w ≈ amplitude_m · sin(2π f t + phase_rad); \
     absorber_stroke_m = y − w (absorber mass minus the conductor under it)";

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
    let text = match format {
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&run_json(&model, &job, &run, &warnings))
                .expect("JSON of plain data");
            s.push('\n');
            s
        }
        Format::Csv => run_csv(&run),
        Format::Table => run_table(&model, &job, &run, &warnings),
    };
    emit(args, text)
}

fn scheme_json(job: &Transient) -> Value {
    let s = job.scheme();
    let p = s.parameters();
    let mut o = Map::new();
    o.insert("name".into(), json!(s.name()));
    if let Scheme::GeneralizedAlpha { rho_inf } = s {
        o.insert("rho_inf".into(), json!(rho_inf));
    }
    o.insert("alpha_m".into(), json!(p.alpha_m));
    o.insert("alpha_f".into(), json!(p.alpha_f));
    o.insert("beta".into(), json!(p.beta));
    o.insert("gamma".into(), json!(p.gamma));
    Value::Object(o)
}

/// Relative period error and numerical damping ratio of the scheme at `f_hz`.
fn accuracy_at(job: &Transient, f_hz: f64) -> (Option<f64>, Option<f64>) {
    let sp = job
        .scheme()
        .spectral(2.0 * std::f64::consts::PI * f_hz * job.plan().dt_s);
    (sp.period_ratio.map(|r| r - 1.0), sp.damping_ratio)
}

fn run_json(model: &Model, job: &Transient, run: &Run, warnings: &[String]) -> Value {
    let plan = job.plan();
    let f = plan.rms_frequency_hz;
    let (period_error, numerical_damping) = accuracy_at(job, f);
    let probes: Vec<Value> = run
        .probes
        .iter()
        .map(|p| {
            json!({
                "position_m": p.position_m,
                "displacement_m": p.displacement_m,
                "velocity_m_s": p.velocity_m_s,
                "acceleration_m_s2": p.acceleration_m_s2,
                "rms_displacement_m": p.rms_m,
                "amplitude_m": p.fundamental_m.abs(),
                "phase_rad": p.fundamental_m.arg(),
            })
        })
        .collect();
    let attachments: Vec<Value> = run
        .devices
        .iter()
        .map(|d| {
            let mut o = Map::new();
            o.insert("name".into(), json!(d.name));
            o.insert("moving".into(), json!(d.moving));
            if d.moving {
                o.insert("position_m".into(), json!(d.position_m));
            } else {
                o.insert(
                    "position_m".into(),
                    json!(d.position_m.first().copied().unwrap_or(0.0)),
                );
            }
            o.insert("conductor_m".into(), json!(d.conductor_m));
            if let Some(s) = &d.stroke_m {
                o.insert("absorber_stroke_m".into(), json!(s));
                o.insert("rms_stroke_m".into(), json!(d.rms_stroke_m));
                o.insert("peak_stroke_m".into(), json!(d.peak_stroke_m));
            }
            Value::Object(o)
        })
        .collect();
    let e = &run.energy;
    let residual = e.residual_j();
    let last = e.kinetic_j.len() - 1;
    let d = job.damping();
    let sys = job.system();
    json!({
        "model": model.name,
        "source": model.source,
        "scheme": scheme_json(job),
        "dt_s": run.dt_s,
        "steps": run.steps,
        "duration_s": run.steps as f64 * run.dt_s,
        "every": plan.every,
        "design_frequency_hz": plan.design_frequency_hz,
        "steps_per_forcing_period": plan.steps_per_period(f),
        "period_error_at_forcing": period_error,
        "numerical_damping_at_forcing": numerical_damping,
        "time_s": run.time_s,
        "probes": probes,
        "attachments": attachments,
        "energy": {
            "kinetic_j": e.kinetic_j,
            "strain_j": e.strain_j,
            "input_work_j": e.input_work_j,
            "dissipated_j": e.dissipated_j,
            "residual_j": residual,
            "final": {
                "input_work_j": e.input_work_j[last],
                "dissipated_j": e.dissipated_j[last],
                "stored_j": e.kinetic_j[last] + e.strain_j[last],
                "residual_j": residual[last],
            },
        },
        "rms_profile": {
            "x_m": run.profile.x_m,
            "rms_m": run.profile.rms_m,
            "amplitude_m": run.profile.fundamental_m.iter().map(|w| w.abs()).collect::<Vec<_>>(),
            "phase_rad": run.profile.fundamental_m.iter().map(|w| w.arg()).collect::<Vec<_>>(),
            "frequency_hz": f,
            "periods": (plan.window_steps as f64 * plan.dt_s * f).round(),
            "window_s": [run.profile.window_s.0, run.profile.window_s.1],
        },
        "damping": {
            "description": d.describe(),
            "modal_ratio": d.conductor.modal_ratio,
            "fit_hz": d.fit_hz.map(|(a, b)| vec![a, b]),
            "rayleigh_alpha_per_s": d.alpha_per_s,
            "rayleigh_beta_s": d.beta_s,
            "loss_coefficient_s": d.loss_coefficient_s,
            "ratio_at_forcing": d.ratio_at(f),
        },
        "mesh": {
            "elements": sys.mesh.elements(),
            "dofs": sys.len(),
            "max_element_length_m": sys.mesh.max_element_length(),
            "tolerance": job.mesh_tolerance(),
            "design_frequency_hz": plan.design_frequency_hz,
        },
        "robot_update": match job.robot_update() {
            RobotUpdate::Woodbury => "woodbury",
            RobotUpdate::Refactor => "refactor",
        },
        "element_changes": run.element_changes,
        "warnings": warnings,
        "convention": CONVENTION,
    })
}

fn csv_name(s: &str) -> String {
    s.replace([',', '"', '\n', ' '], "_")
}

fn run_csv(run: &Run) -> String {
    let mut out = String::from("t_s");
    for p in &run.probes {
        let x = p.position_m;
        write!(out, ",w_{x}_m,v_{x}_m_s,a_{x}_m_s2").unwrap();
    }
    for d in &run.devices {
        let n = csv_name(&d.name);
        if d.moving {
            write!(out, ",{n}_x_m").unwrap();
        }
        write!(out, ",{n}_w_m").unwrap();
        if d.stroke_m.is_some() {
            write!(out, ",{n}_stroke_m").unwrap();
        }
    }
    out.push_str(",kinetic_j,strain_j,input_work_j,dissipated_j,residual_j\n");
    let residual = run.energy.residual_j();
    for (k, t) in run.time_s.iter().enumerate() {
        write!(out, "{t:.9}").unwrap();
        for p in &run.probes {
            write!(
                out,
                ",{:.9e},{:.9e},{:.9e}",
                p.displacement_m[k], p.velocity_m_s[k], p.acceleration_m_s2[k]
            )
            .unwrap();
        }
        for d in &run.devices {
            if d.moving {
                write!(out, ",{:.9}", d.position_m[k]).unwrap();
            }
            write!(out, ",{:.9e}", d.conductor_m[k]).unwrap();
            if let Some(s) = &d.stroke_m {
                write!(out, ",{:.9e}", s[k]).unwrap();
            }
        }
        let e = &run.energy;
        writeln!(
            out,
            ",{:.9e},{:.9e},{:.9e},{:.9e},{:.3e}",
            e.kinetic_j[k], e.strain_j[k], e.input_work_j[k], e.dissipated_j[k], residual[k]
        )
        .unwrap();
    }
    out
}

fn run_table(model: &Model, job: &Transient, run: &Run, warnings: &[String]) -> String {
    let mut out = String::new();
    let plan = job.plan();
    let sys = job.system();
    let f = plan.rms_frequency_hz;
    out.push_str(&crate::report::model_summary(model));
    writeln!(
        out,
        "mesh: {} Hermite elements, {} unknowns (moving devices apart), designed for {:.4} Hz{}",
        sys.mesh.elements(),
        sys.len(),
        plan.design_frequency_hz,
        job.mesh_tolerance()
            .map_or(String::new(), |t| format!(", tolerance {t:.1e}"))
    )
    .unwrap();
    let p = job.scheme().parameters();
    let (pe, nd) = accuracy_at(job, f);
    writeln!(
        out,
        "scheme: {} (α_m = {:.4}, α_f = {:.4}, β = {:.4}, γ = {:.4}); dt = {:.6e} s, {} steps, {:.1} steps per {} Hz period (period error {}, numerical damping {})",
        job.scheme().name(),
        p.alpha_m,
        p.alpha_f,
        p.beta,
        p.gamma,
        run.dt_s,
        run.steps,
        plan.steps_per_period(f),
        f,
        pe.map_or("–".into(), |e| format!("{e:.2e}")),
        nd.map_or("–".into(), |e| format!("{e:.2e}")),
    )
    .unwrap();
    writeln!(out, "damping: {}", job.damping().describe()).unwrap();
    for w in warnings {
        writeln!(out, "warning: {w}").unwrap();
    }
    let (t0, t1) = run.profile.window_s;
    writeln!(
        out,
        "\nsteady state over the last {:.0} periods of {f} Hz ({t0:.4}–{t1:.4} s); w ≈ amplitude · sin(2π f t + phase)\n",
        (plan.window_steps as f64 * plan.dt_s * f).round()
    )
    .unwrap();
    writeln!(
        out,
        "{:>10} {:>14} {:>14} {:>10}",
        "probe [m]", "rms [m]", "amplitude [m]", "phase [°]"
    )
    .unwrap();
    for pr in &run.probes {
        writeln!(
            out,
            "{:>10.4} {:>14.6e} {:>14.6e} {:>10.2}",
            pr.position_m,
            pr.rms_m,
            pr.fundamental_m.abs(),
            pr.fundamental_m.arg().to_degrees()
        )
        .unwrap();
    }
    if !run.devices.is_empty() {
        writeln!(
            out,
            "\n{:<16} {:>8} {:>12} {:>12} {:>16} {:>16}",
            "attachment", "moving", "x0 [m]", "x end [m]", "rms stroke [m]", "peak stroke [m]"
        )
        .unwrap();
        for d in &run.devices {
            let s = |v: Option<f64>| v.map_or("–".to_string(), |v| format!("{v:.6e}"));
            writeln!(
                out,
                "{:<16} {:>8} {:>12.4} {:>12.4} {:>16} {:>16}",
                d.name.chars().take(16).collect::<String>(),
                if d.moving { "yes" } else { "no" },
                d.position_m.first().copied().unwrap_or(0.0),
                d.position_m.last().copied().unwrap_or(0.0),
                s(d.rms_stroke_m),
                s(d.peak_stroke_m)
            )
            .unwrap();
        }
    }
    let e = &run.energy;
    let k = e.kinetic_j.len() - 1;
    writeln!(
        out,
        "\nenergy at {:.4} s: input {:.6e} J = dissipated {:.6e} J + stored {:.6e} J + residual {:.3e} J",
        run.time_s[k],
        e.input_work_j[k],
        e.dissipated_j[k],
        e.kinetic_j[k] + e.strain_j[k],
        e.residual_j()[k]
    )
    .unwrap();
    writeln!(
        out,
        "\n{:>10} {:>14} {:>14} {:>10}",
        "x [m]", "rms [m]", "amplitude [m]", "phase [°]"
    )
    .unwrap();
    for (i, x) in run.profile.x_m.iter().enumerate() {
        let w = run.profile.fundamental_m[i];
        writeln!(
            out,
            "{x:>10.4} {:>14.6e} {:>14.6e} {:>10.2}",
            run.profile.rms_m[i],
            w.abs(),
            w.arg().to_degrees()
        )
        .unwrap();
    }
    writeln!(out, "\n(time histories: --format csv or json)").unwrap();
    out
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
