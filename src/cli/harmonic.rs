//! `spanfe harmonic` (the steady state at one frequency) and `spanfe sweep` (the frequency
//! response over a grid): argument checks and the job; [`crate::report::harmonic`] writes
//! its table, CSV and JSON.

use super::{emit, usage_error, Args};
use crate::banded::C64;
use crate::error::Error;
use crate::fe::System;
use crate::harmonic::{self, Harmonic, Response, Sweep};
use crate::mesh::MeshChoice;
use crate::model::Model;
use crate::plot::{Chart, Panel, Series};
use crate::report::harmonic::{HarmonicDoc, SweepDoc};
use crate::report::Document;

/// Largest `--stations` accepted.
const MAX_STATIONS: usize = 1_000_000;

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
    emit(
        args,
        HarmonicDoc::new(&model, &choice, &sys, &h, &r).render(format),
    )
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
    emit(
        args,
        SweepDoc::new(&model, &choice, &sys, &h, &s).render(format),
    )
}
