//! `spanfe harmonic` (the steady state at one frequency) and `spanfe sweep` (the frequency
//! response over a grid): argument checks, the job, and its table, CSV and JSON.

use super::{emit, usage_error, Args};
use crate::banded::C64;
use crate::error::Error;
use crate::fe::System;
use crate::harmonic::{self, ConductorDamping, Harmonic, Response, Sweep};
use crate::mesh::MeshChoice;
use crate::model::Model;
use crate::plot::{Chart, Panel, Series};
use crate::report::Format;
use serde_json::{json, Map, Value};
use std::f64::consts::SQRT_2;
use std::fmt::Write as _;

/// Largest `--stations` accepted.
const MAX_STATIONS: usize = 1_000_000;

const CONVENTION: &str = "forces act as amplitude · sin(2π f t); the response is \
     w(t) = amplitude_m · sin(2π f t + phase_rad): peak amplitudes (m), phases relative to the forces (rad)";

/// A frequency option (Hz): finite and > 0.
fn frequency_option(args: &Args, name: &str) -> Result<Option<f64>, Error> {
    match args.get(name) {
        None => Ok(None),
        Some(s) => match s.trim().parse::<f64>() {
            Ok(f) if f.is_finite() && f > 0.0 => Ok(Some(f)),
            _ => Err(usage_error(
                &format!("--{name}"),
                format!("expected a frequency > 0 in Hz (got '{s}')"),
            )),
        },
    }
}

fn required_frequency(args: &Args, name: &str) -> Result<f64, Error> {
    frequency_option(args, name)?
        .ok_or_else(|| usage_error(&format!("--{name}"), "missing (a frequency in Hz)"))
}

/// [`harmonic::discretise`] for a job of `frequencies` solves, refused here when it is past
/// the [`crate::budget`] limits, before the system is built.
fn discretise(
    model: &Model,
    f_max_hz: f64,
    frequencies: usize,
) -> Result<(MeshChoice, System), Error> {
    let choice = harmonic::mesh_for(model, f_max_hz);
    choice.require_resolved(model)?;
    let key = if frequencies > 1 {
        "--step"
    } else {
        "--frequency"
    };
    crate::budget::harmonic(model, &choice, frequencies).check(
        key,
        "use a larger step or a lower frequency, or set a coarser [mesh] tolerance",
    )?;
    harmonic::discretise(model, f_max_hz)
}

fn damping_json(d: &ConductorDamping) -> Value {
    json!({
        "description": d.describe(),
        "given": d.given,
        "modal_ratio": d.modal_ratio,
        "modal_ratio_method": "equivalent viscous C = ζ(K_c/ω + ωM_c): exact at each resonance, within ζ of viscous modal damping elsewhere",
        "rayleigh_alpha_per_s": d.rayleigh_alpha_per_s,
        "rayleigh_beta_s": d.rayleigh_beta_s,
        "loss_factor": d.loss_factor,
        "loss_factor_on": "bending stiffness",
        "absorber_dashpots": true,
    })
}

fn mesh_json(choice: &MeshChoice, sys: &System) -> Value {
    json!({
        "elements": choice.mesh.elements(),
        "dofs": sys.len(),
        "max_element_length_m": choice.mesh.max_element_length(),
        "design_frequency_hz": choice.design_frequency_hz,
        "automatic": !choice.fixed_by_model,
    })
}

fn forces_json(model: &Model) -> Value {
    Value::Array(
        model
            .forces
            .iter()
            .map(|f| json!({"position_m": f.position_m, "amplitude_n": f.amplitude_n}))
            .collect(),
    )
}

fn notes(model: &Model) -> Vec<String> {
    let mut n = Vec::new();
    if model.gravity.is_some() {
        n.push("[gravity]: the response is the in-plane motion about the sagged static state (tangent stiffness)".into());
    }
    n
}

fn pretty(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(v).expect("JSON of plain data");
    s.push('\n');
    s
}

fn csv_name(s: &str) -> String {
    s.replace([',', '"', '\n'], "_")
}

/// `spanfe harmonic MODEL --frequency F [--stations K]`.
pub(super) fn cmd_harmonic(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
    }
    let given = frequency_option(args, "frequency")?;
    let stations = args
        .positive_integer("stations")?
        .unwrap_or(harmonic::DEFAULT_STATIONS);
    if !(2..=MAX_STATIONS).contains(&stations) {
        return Err(usage_error(
            "--stations",
            format!(
                "expected 2 to {MAX_STATIONS} stations, both supports included (got {stations})"
            ),
        ));
    }
    let model = args.load_model(&path)?;
    crate::warnings::report(&model);
    harmonic::require_forces(&model)?;
    let f = match given {
        Some(f) => f,
        None => {
            let f0 = model.forces[0].frequency_hz;
            if model.forces.iter().any(|x| x.frequency_hz != f0) {
                return Err(usage_error(
                    "--frequency",
                    "missing: the model's forces have different frequencies; give the one to solve at",
                ));
            }
            f0
        }
    };
    let (choice, sys) = discretise(&model, f, 1)?;
    let h = Harmonic::new(&model, &sys)?;
    let r = h.response(f, stations)?;
    if let Some(p) = args.get("plot") {
        harmonic_chart(&model, &r).write(std::path::Path::new(p))?;
    }
    let text = match format {
        Format::Json => pretty(&harmonic_json(&model, &choice, &sys, &h, &r)),
        Format::Csv => harmonic_csv(&r),
        Format::Table => harmonic_table(&model, &choice, &sys, &h, &r),
    };
    emit(args, text)
}

/// RMS displacement along the span, devices and forces marked.
fn harmonic_chart(model: &Model, r: &Response) -> Chart {
    let mut panel = Panel::new("RMS displacement [mm]");
    let pts = r
        .stations_m
        .iter()
        .zip(r.rms_displacement_m())
        .map(|(&x, w)| (x, 1e3 * w))
        .collect();
    panel.series.push(Series::line(
        format!("RMS |w| at {} Hz", r.frequency_hz),
        pts,
    ));
    for a in &r.attachments {
        panel.marker(a.position_m, &a.name);
    }
    for f in &model.forces {
        panel.marker(f.position_m, format!("force {} N", f.amplitude_n));
    }
    let title = format!("{}: steady state at {} Hz", model.name, r.frequency_hz);
    Chart::new(title, "position along the span x [m]").panel(panel)
}

/// FRF magnitude (log) and phase at each probe against frequency.
fn sweep_chart(model: &Model, s: &Sweep) -> Chart {
    let mut mag = Panel::new("amplitude |w| [m]");
    mag.log_y = true;
    let mut phase = Panel::new("phase [°]");
    for (i, x) in s.probes_m.iter().enumerate() {
        let column = |f: &dyn Fn(C64) -> f64| -> Vec<(f64, f64)> {
            s.points
                .iter()
                .map(|p| (p.frequency_hz, f(p.probes[i])))
                .collect()
        };
        mag.series.push(Series::line(
            format!("probe at {x} m"),
            column(&|w| w.abs()),
        ));
        phase.series.push(Series::line(
            format!("probe at {x} m"),
            column(&|w| w.arg().to_degrees()),
        ));
    }
    let title = format!("{}: frequency response", model.name);
    Chart::new(title, "frequency f [Hz]")
        .panel(mag)
        .panel(phase)
}

fn harmonic_json(
    model: &Model,
    choice: &MeshChoice,
    sys: &System,
    h: &Harmonic<'_>,
    r: &Response,
) -> Value {
    let w2 = r.omega().powi(2);
    let attachments: Vec<Value> = r
        .attachments
        .iter()
        .map(|a| {
            let mut o = Map::new();
            o.insert("name".into(), json!(a.name));
            o.insert("position_m".into(), json!(a.position_m));
            o.insert("amplitude_m".into(), json!(a.conductor.abs()));
            o.insert("phase_rad".into(), json!(a.conductor.arg()));
            o.insert(
                "rms_displacement_m".into(),
                json!(a.conductor.abs() / SQRT_2),
            );
            o.insert(
                "rms_acceleration_m_s2".into(),
                json!(w2 * a.conductor.abs() / SQRT_2),
            );
            if let Some(y) = a.absorber {
                o.insert("absorber_amplitude_m".into(), json!(y.abs()));
                o.insert("absorber_phase_rad".into(), json!(y.arg()));
            }
            o.insert(
                "absorber_power_w".into(),
                json!(a.absorber_power_w.unwrap_or(0.0)),
            );
            Value::Object(o)
        })
        .collect();
    json!({
        "model": model.name,
        "source": model.source,
        "frequency_hz": r.frequency_hz,
        "omega_rad_s": r.omega(),
        "x_m": r.stations_m,
        "amplitude_m": r.amplitude_m(),
        "phase_rad": r.phase_rad(),
        "rms_displacement_m": r.rms_displacement_m(),
        "rms_acceleration_m_s2": r.rms_acceleration_m_s2(),
        "attachments": attachments,
        "forces": forces_json(model),
        "input_power_w": r.input_power_w,
        "conductor_power_w": r.conductor_power_w,
        "absorber_power_total_w": r.absorber_power_w(),
        "stockbridge_power_w": r.stockbridge_power_w,
        "dissipated_power_w": r.dissipated_power_w(),
        "damping": damping_json(h.damping()),
        "mesh": mesh_json(choice, sys),
        "convention": CONVENTION,
        "notes": notes(model),
    })
}

fn harmonic_csv(r: &Response) -> String {
    let mut out = String::from(
        "kind,name,x_m,amplitude_m,phase_rad,rms_displacement_m,rms_acceleration_m_s2,absorber_amplitude_m,absorber_phase_rad,absorber_power_w\n",
    );
    let w2 = r.omega().powi(2);
    let row = |out: &mut String, kind: &str, name: &str, x: f64, w: C64| {
        write!(
            out,
            "{kind},{},{x:.9},{:.9e},{:.9},{:.9e},{:.9e}",
            csv_name(name),
            w.abs(),
            w.arg(),
            w.abs() / SQRT_2,
            w2 * w.abs() / SQRT_2
        )
        .unwrap();
    };
    for (&x, &w) in r.stations_m.iter().zip(&r.stations) {
        row(&mut out, "station", "", x, w);
        out.push_str(",,,\n");
    }
    for a in &r.attachments {
        row(&mut out, "attachment", &a.name, a.position_m, a.conductor);
        match (a.absorber, a.absorber_power_w) {
            (Some(y), Some(p)) => writeln!(out, ",{:.9e},{:.9},{:.9e}", y.abs(), y.arg(), p),
            _ => writeln!(out, ",,,"),
        }
        .unwrap();
    }
    out
}

fn header(out: &mut String, model: &Model, choice: &MeshChoice, sys: &System, h: &Harmonic<'_>) {
    out.push_str(&crate::report::model_summary(model));
    writeln!(
        out,
        "mesh: {} Hermite elements ({}), {} unknowns, designed for {:.4} Hz",
        choice.mesh.elements(),
        if choice.fixed_by_model {
            "fixed by [mesh]"
        } else {
            "automatic"
        },
        sys.len(),
        choice.design_frequency_hz
    )
    .unwrap();
    writeln!(out, "damping: {}", h.damping().describe()).unwrap();
    let forces: Vec<String> = model
        .forces
        .iter()
        .map(|f| format!("{} N at {} m", f.amplitude_n, f.position_m))
        .collect();
    writeln!(out, "forces: {}", forces.join(", ")).unwrap();
    for n in notes(model) {
        writeln!(out, "note: {n}").unwrap();
    }
}

fn harmonic_table(
    model: &Model,
    choice: &MeshChoice,
    sys: &System,
    h: &Harmonic<'_>,
    r: &Response,
) -> String {
    let mut out = String::new();
    header(&mut out, model, choice, sys, h);
    write!(
        out,
        "steady state at {} Hz: input {:.6e} W = conductor {:.6e} W + absorbers {:.6e} W",
        r.frequency_hz,
        r.input_power_w,
        r.conductor_power_w,
        r.absorber_power_w()
    )
    .unwrap();
    if !model.stockbridges.is_empty() {
        write!(
            out,
            " + Stockbridge dampers {:.6e} W",
            r.stockbridge_power_w
        )
        .unwrap();
    }
    writeln!(out).unwrap();

    writeln!(
        out,
        "w(t) = amplitude · sin(2π f t + phase), phase relative to the forces\n"
    )
    .unwrap();
    writeln!(
        out,
        "{:>10} {:>14} {:>10} {:>14} {:>14}",
        "x [m]", "amplitude [m]", "phase [°]", "rms [m]", "rms acc [m/s²]"
    )
    .unwrap();
    let w2 = r.omega().powi(2);
    for (&x, &w) in r.stations_m.iter().zip(&r.stations) {
        writeln!(
            out,
            "{x:>10.4} {:>14.6e} {:>10.2} {:>14.6e} {:>14.6e}",
            w.abs(),
            w.arg().to_degrees(),
            w.abs() / SQRT_2,
            w2 * w.abs() / SQRT_2
        )
        .unwrap();
    }
    if !r.attachments.is_empty() {
        writeln!(
            out,
            "\n{:<16} {:>10} {:>14} {:>10} {:>16} {:>10} {:>14}",
            "attachment",
            "x [m]",
            "conductor [m]",
            "phase [°]",
            "absorber [m]",
            "phase [°]",
            "power [W]"
        )
        .unwrap();
        for a in &r.attachments {
            let (ya, yp, p) = match (a.absorber, a.absorber_power_w) {
                (Some(y), Some(p)) => (
                    format!("{:.6e}", y.abs()),
                    format!("{:.2}", y.arg().to_degrees()),
                    format!("{p:.6e}"),
                ),
                _ => ("–".into(), "–".into(), "–".into()),
            };
            writeln!(
                out,
                "{:<16} {:>10.4} {:>14.6e} {:>10.2} {:>16} {:>10} {:>14}",
                a.name.chars().take(16).collect::<String>(),
                a.position_m,
                a.conductor.abs(),
                a.conductor.arg().to_degrees(),
                ya,
                yp,
                p
            )
            .unwrap();
        }
    }
    out
}

/// `spanfe sweep MODEL --from F0 --to F1 --step DF [--probe X]...`.
pub(super) fn cmd_sweep(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
    }
    let from = required_frequency(args, "from")?;
    let to = required_frequency(args, "to")?;
    let step = required_frequency(args, "step")?;
    let freqs = harmonic::frequency_grid(from, to, step)
        .map_err(|reason| usage_error(if to <= from { "--to" } else { "--step" }, reason))?;
    let model = args.load_model(&path)?;
    crate::warnings::report(&model);
    harmonic::require_forces(&model)?;
    let length = model.conductor.length_m;
    let mut probes = Vec::new();
    for s in args.get_all("probe") {
        match s.trim().parse::<f64>() {
            Ok(x) if (0.0..=length).contains(&x) => probes.push(x),
            _ => {
                return Err(usage_error(
                    "--probe",
                    format!(
                        "expected a position in m within the span, 0 ≤ X ≤ {length} (got '{s}')"
                    ),
                ))
            }
        }
    }
    if probes.is_empty() {
        for f in &model.forces {
            if !probes.contains(&f.position_m) {
                probes.push(f.position_m);
            }
        }
    }
    let f_max = *freqs.last().expect("a grid has a point");
    let (choice, sys) = discretise(&model, f_max, freqs.len())?;
    let h = Harmonic::new(&model, &sys)?;
    let s = h.sweep(&freqs, &probes)?;
    if let Some(p) = args.get("plot") {
        sweep_chart(&model, &s).write(std::path::Path::new(p))?;
    }
    let text = match format {
        Format::Json => pretty(&sweep_json(&model, &choice, &sys, &h, &s)),
        Format::Csv => sweep_csv(&model, &s),
        Format::Table => sweep_table(&model, &choice, &sys, &h, &s),
    };
    emit(args, text)
}

fn sweep_json(
    model: &Model,
    choice: &MeshChoice,
    sys: &System,
    h: &Harmonic<'_>,
    s: &Sweep,
) -> Value {
    let column =
        |f: &dyn Fn(&harmonic::SweepPoint) -> f64| -> Vec<f64> { s.points.iter().map(f).collect() };
    let probes: Vec<Value> = s
        .probes_m
        .iter()
        .enumerate()
        .map(|(i, x)| {
            json!({
                "position_m": x,
                "amplitude_m": column(&|p| p.probes[i].abs()),
                "phase_rad": column(&|p| p.probes[i].arg()),
            })
        })
        .collect();
    let attachments: Vec<Value> = model
        .attachments
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let mut o = Map::new();
            o.insert("name".into(), json!(a.name));
            o.insert("position_m".into(), json!(a.position_m));
            o.insert(
                "amplitude_m".into(),
                json!(column(&|p| p.attachments[i].abs())),
            );
            o.insert(
                "phase_rad".into(),
                json!(column(&|p| p.attachments[i].arg())),
            );
            if a.absorber.is_some() {
                o.insert(
                    "absorber_amplitude_m".into(),
                    json!(column(&|p| p.absorbers[i].map_or(0.0, |y| y.abs()))),
                );
                o.insert(
                    "absorber_phase_rad".into(),
                    json!(column(&|p| p.absorbers[i].map_or(0.0, |y| y.arg()))),
                );
            }
            o.insert(
                "absorber_power_w".into(),
                json!(column(&|p| p.absorber_power_w[i].unwrap_or(0.0))),
            );
            Value::Object(o)
        })
        .collect();
    json!({
        "model": model.name,
        "source": model.source,
        "frequencies_hz": column(&|p| p.frequency_hz),
        "probes": probes,
        "attachments": attachments,
        "input_power_w": column(&|p| p.input_power_w),
        "forces": forces_json(model),
        "damping": damping_json(h.damping()),
        "mesh": mesh_json(choice, sys),
        "convention": CONVENTION,
        "notes": notes(model),
    })
}

fn sweep_csv(model: &Model, s: &Sweep) -> String {
    let mut out = String::from("frequency_hz");
    for x in &s.probes_m {
        write!(out, ",probe_{x}_amplitude_m,probe_{x}_phase_rad").unwrap();
    }
    for a in &model.attachments {
        let n = csv_name(&a.name);
        write!(out, ",{n}_amplitude_m").unwrap();
        if a.absorber.is_some() {
            write!(out, ",{n}_absorber_amplitude_m,{n}_absorber_power_w").unwrap();
        }
    }
    out.push_str(",input_power_w\n");
    for p in &s.points {
        write!(out, "{}", p.frequency_hz).unwrap();
        for w in &p.probes {
            write!(out, ",{:.9e},{:.9}", w.abs(), w.arg()).unwrap();
        }
        for (i, w) in p.attachments.iter().enumerate() {
            write!(out, ",{:.9e}", w.abs()).unwrap();
            if let (Some(y), Some(pw)) = (p.absorbers[i], p.absorber_power_w[i]) {
                write!(out, ",{:.9e},{:.9e}", y.abs(), pw).unwrap();
            }
        }
        writeln!(out, ",{:.9e}", p.input_power_w).unwrap();
    }
    out
}

fn sweep_table(
    model: &Model,
    choice: &MeshChoice,
    sys: &System,
    h: &Harmonic<'_>,
    s: &Sweep,
) -> String {
    let mut out = String::new();
    header(&mut out, model, choice, sys, h);
    writeln!(
        out,
        "frequency response, {} frequencies: peak conductor amplitude at each probe, power into the span\n",
        s.points.len()
    )
    .unwrap();
    let mut head = format!("{:>12}", "f [Hz]");
    for x in &s.probes_m {
        write!(head, " {:>14}", format!("|w|@{x} m")).unwrap();
    }
    for a in model.attachments.iter().filter(|a| a.absorber.is_some()) {
        let name: String = a.name.chars().take(9).collect();
        write!(head, " {:>14}", format!("P {name} [W]")).unwrap();
    }
    write!(head, " {:>14}", "P in [W]").unwrap();
    writeln!(out, "{head}").unwrap();
    for p in &s.points {
        let mut line = format!("{:>12.4}", p.frequency_hz);
        for w in &p.probes {
            write!(line, " {:>14.6e}", w.abs()).unwrap();
        }
        for pw in p.absorber_power_w.iter().flatten() {
            write!(line, " {pw:>14.6e}").unwrap();
        }
        write!(line, " {:>14.6e}", p.input_power_w).unwrap();
        writeln!(out, "{line}").unwrap();
    }
    out
}
