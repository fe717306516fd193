//! `spanfe track`: the robot's antinode search, one run or a study of many.

use super::{emit, usage_error, Args};
use crate::error::Error;
use crate::model::Model;
use crate::report::track::{TrackDoc, TrackRunDoc, TrackStudyContext, TrackStudyDoc};
use crate::report::Format;
use crate::tracking::{self, Curve, Drive, Rig, Sensor, STRATEGIES};

fn number(
    args: &Args,
    name: &str,
    default: f64,
    ok: impl Fn(f64) -> bool,
    rule: &str,
) -> Result<f64, Error> {
    match args.get(name) {
        None => Ok(default),
        Some(s) => match s.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && ok(v) => Ok(v),
            _ => Err(usage_error(
                &format!("--{name}"),
                format!("expected {rule} (got '{s}')"),
            )),
        },
    }
}

fn range(args: &Args, name: &str) -> Result<Option<(f64, f64)>, Error> {
    range_with(args, name, false)
}

/// `A:B` with A < B, or A ≤ B when `closed`.
fn range_with(args: &Args, name: &str, closed: bool) -> Result<Option<(f64, f64)>, Error> {
    let Some(s) = args.get(name) else {
        return Ok(None);
    };
    let rule = if closed { "A ≤ B" } else { "A < B" };
    let bad = || {
        usage_error(
            &format!("--{name}"),
            format!("expected A:B with {rule} (got '{s}')"),
        )
    };
    let (a, b) = s.split_once(':').ok_or_else(bad)?;
    let (a, b): (f64, f64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if !(a.is_finite() && b.is_finite() && (a < b || (closed && a == b))) {
        return Err(bad());
    }
    Ok(Some((a, b)))
}

fn robot_index(args: &Args, model: &Model) -> Result<usize, Error> {
    tracking::robot_attachment(model, args.get("robot")).map_err(|e| match e {
        tracking::NoRobot::Named(name) => usage_error(
            "--robot",
            format!("no attachment named '{name}' in the model"),
        ),
        tracking::NoRobot::NoAttachments => tracking::no_robot_error(model),
    })
}

/// Grid of the tabulated response a study reads from (m); tests hold its interpolation
/// error below 1e-3 relative.
const CURVE_STEP_M: f64 = 0.005;
/// Harmonic solves one stop of a strategy may take, for the [`crate::budget`] estimate.
const SOLVES_PER_STOP: usize = 10;

/// Default stop limit of one run in a study (a shuttling hill-climb never ends by itself).
const STUDY_MAX_STEPS: usize = 60;

/// `spanfe track MODEL ...`
pub(crate) fn cmd_track(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
        if args.get("study").is_some() {
            return Err(usage_error("--plot", "draws single runs: not with --study"));
        }
    }
    let model = args.load_model(&path)?;
    crate::warnings::report(&model);
    let robot = robot_index(args, &model)?;
    let step = number(args, "step", 0.0875, |v| v > 0.0, "a step > 0 in m")?;
    let margin = number(args, "margin", 0.2, |v| v >= 0.0, "a margin ≥ 0 in m/s²")?;
    let seed = number(
        args,
        "seed",
        1.0,
        |v| v >= 0.0 && v.fract() == 0.0,
        "a non-negative integer",
    )? as u64;
    let max_steps = args.positive_integer("max-steps")?.unwrap_or(400);
    let sensor = Sensor {
        noise_m_s2: number(
            args,
            "noise",
            0.0,
            |v| v >= 0.0,
            "a noise level ≥ 0 in m/s²",
        )?,
        ..Sensor::default()
    };
    let drive = Drive::default();
    let names: Vec<&str> = match args.get("strategy") {
        None | Some("all") => STRATEGIES.to_vec(),
        Some(s) if STRATEGIES.contains(&s) => vec![s],
        Some(s) => {
            return Err(usage_error(
                "--strategy",
                format!("expected hill, scan, parabolic or all (got '{s}')"),
            ))
        }
    };
    if let Some(runs) = args.positive_integer("study")? {
        let max_steps = args
            .positive_integer("max-steps")?
            .unwrap_or(STUDY_MAX_STEPS);
        return study(
            args, &model, robot, &names, step, margin, &sensor, &drive, runs, seed, max_steps,
            format,
        );
    }
    let f = match args.get("frequency") {
        Some(_) => number(args, "frequency", 0.0, |v| v > 0.0, "a frequency > 0 in Hz")?,
        None => model
            .forces
            .first()
            .map(|f| f.frequency_hz)
            .ok_or_else(|| {
                Error::Input(crate::error::InputError::new(
                    &model.source,
                    "forces",
                    "missing: the robot needs a shaker ([[forces]])",
                ))
            })?,
    };
    let rig = Rig::new(&model, robot, f, &drive)?;
    // each of up to three strategies stops at most max_steps times, each stop a few solves
    // (measured: about ten on the robot bench); a plot tabulates the whole curve
    let curve_points = if args.get("plot").is_some() {
        model.conductor.length_m / CURVE_STEP_M
    } else {
        0.0
    };
    let solves = (3 * max_steps * SOLVES_PER_STOP) as f64 + curve_points;
    track_estimate(&rig.model_at(rig.bounds_m.0), f, solves)?
        .check("--max-steps", "use fewer --max-steps")?;
    let start = match args.get("start") {
        Some(_) => number(
            args,
            "start",
            0.0,
            |v| v > rig.bounds_m.0 && v < rig.bounds_m.1,
            "a start inside the span's reachable part",
        )?,
        None => model.attachments[robot].position_m,
    };
    // default scan region: one wavelength centred on the start, so it holds an antinode
    let loop_half = tracking::loop_half_m(&model, f);
    let region = range(args, "region")?.unwrap_or((
        (start - loop_half).max(rig.bounds_m.0),
        (start + loop_half).min(rig.bounds_m.1),
    ));
    let mut docs = Vec::new();
    let mut paths = Vec::new();
    for name in names {
        let req = tracking::RunRequest {
            step_m: step,
            margin_m_s2: margin,
            region_m: region,
            start_m: start,
            sensor: &sensor,
            drive: &drive,
            seed,
            max_steps,
        };
        let judged = tracking::judged_run(&rig, name, &req).expect("checked above")?;
        let (r, local, quiet) = (
            judged.run,
            judged.local_maximum_m,
            judged.quietest_position_m,
        );
        paths.push((
            name,
            r.path
                .iter()
                .map(|p| (p.position_m, p.g_rms_m_s2))
                .collect::<Vec<_>>(),
        ));
        docs.push(TrackRunDoc {
            strategy: name.to_string(),
            frequency_hz: f,
            start_m: start,
            final_m: r.final_m,
            converged: r.converged,
            distance_m: r.distance_m,
            time_s: r.time_s,
            local_maximum_m: local,
            error_to_local_maximum_m: r.final_m - local,
            quietest_position_m: quiet,
            path: r.path,
        });
    }
    if let Some(p) = args.get("plot") {
        track_chart(&model, &rig, start, &paths)?.write(std::path::Path::new(p))?;
    }
    let doc = TrackDoc {
        model: model.name.clone(),
        runs: docs,
    };
    emit(args, doc.render(format))
}

/// Each strategy's stops, joined in order, over the robot's response curve G_RMS(x).
fn track_chart(
    model: &Model,
    rig: &Rig,
    start: f64,
    paths: &[(&str, Vec<(f64, f64)>)],
) -> Result<crate::plot::Chart, Error> {
    use crate::plot::{Chart, Panel, Series, Shape, Style};
    let curve = Curve::tabulate(rig, CURVE_STEP_M)?;
    let mut panel = Panel::new("robot RMS acceleration G_RMS [m/s²]");
    panel
        .series
        .push(Series::line("response G_RMS(x)", curve.points().collect()).with_color("#888888"));
    let shapes = [Shape::Circle, Shape::Square, Shape::Diamond];
    // the hill climb's path is drawn last, on top: it is the one a robot runs
    let mut order: Vec<usize> = (0..paths.len()).collect();
    order.sort_by_key(|&i| paths[i].0 == "hill");
    for (i, (name, pts)) in order.iter().map(|&i| (i, &paths[i])) {
        panel.series.push(
            Series::line(format!("{name} path ({} stops)", pts.len()), pts.clone())
                .with_style(Style::LinePoints(shapes[i % shapes.len()])),
        );
    }
    panel.marker(start, "start");
    for f in &model.forces {
        panel.marker(f.position_m, "shaker");
    }
    let title = format!(
        "{}: antinode search at {} Hz",
        model.name,
        rig.frequency_hz()
    );
    Ok(Chart::new(title, "robot position x [m]").panel(panel))
}

/// The [`crate::budget`] estimate of `solves` harmonic solves of the rig's model at `f_hz`.
fn track_estimate(model: &Model, f_hz: f64, solves: f64) -> Result<crate::budget::Estimate, Error> {
    let choice = crate::harmonic::mesh_for(model, f_hz);
    choice.require_resolved(model)?;
    Ok(crate::budget::harmonic(model, &choice, 1).repeated(solves, "robot positions"))
}

#[allow(clippy::too_many_arguments)]
fn study(
    args: &Args,
    model: &Model,
    robot: usize,
    names: &[&str],
    step: f64,
    margin: f64,
    sensor: &Sensor,
    drive: &Drive,
    runs: usize,
    seed: u64,
    max_steps: usize,
    format: Format,
) -> Result<(), Error> {
    let (m0, m1) = range_with(args, "modes", true)?.unwrap_or((4.0, 12.0));
    if m0 < 1.0 || m0.fract() != 0.0 || m1.fract() != 0.0 {
        return Err(usage_error(
            "--modes",
            "expected whole mode numbers A:B with 1 ≤ A < B",
        ));
    }
    // the wind locks onto the bare line's modes: excite at those frequencies
    let mut bare = model.clone();
    bare.attachments.clear();
    let request = crate::modal::Request::Lowest(m1 as usize);
    let way_out = "use fewer --modes";
    crate::budget::modes(&bare, request, crate::modal::Method::Auto)?.check("--modes", way_out)?;
    // every mode tabulates the robot's response along the span once
    let solves = (m1 - m0 + 1.0) * (model.conductor.length_m / CURVE_STEP_M);
    let f_top = crate::modal_table::design_frequency(&bare, request);
    track_estimate(model, f_top, solves)?.check("--modes", way_out)?;
    let table = crate::modal_table::analyse(
        &bare,
        crate::modal::Request::Lowest(m1 as usize),
        &crate::modal::Settings::default(),
    )?;
    let mut rows = Vec::new();
    let bar = crate::progress::start("tracking study", "modes", m1 as usize + 1 - m0 as usize);
    for n in m0 as usize..=m1 as usize {
        let f = table.rows[n - 1].frequency_hz;
        let rig = Rig::new(model, robot, f, drive)?;
        let curve = Curve::tabulate(&rig, CURVE_STEP_M)?;
        let c = &model.conductor;
        let loop_half = std::f64::consts::PI
            / crate::analytic::wavenumber(
                f,
                c.tension_n,
                c.flexural_rigidity_nm2,
                c.mass_per_length_kg_m,
            );
        for name in names {
            rows.push(tracking::study(
                &curve,
                &format!("mode {n}"),
                name,
                step,
                margin,
                sensor,
                drive,
                runs,
                seed,
                0.5 * step,
                max_steps,
                loop_half,
            )?);
        }
        bar.inc(1);
    }
    let doc = TrackStudyDoc {
        model: model.name.clone(),
        rows,
        context: TrackStudyContext {
            runs,
            noise_m_s2: sensor.noise_m_s2,
            max_steps,
            tolerance_m: 0.5 * step,
        },
    };
    emit(args, doc.render(format))
}
