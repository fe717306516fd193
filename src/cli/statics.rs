//! `spanfe static MODEL`: the sagged conductor under gravity, as a table, CSV or JSON.

use super::{emit, usage_error, Args};
use crate::error::Error;
use crate::mesh::MeshChoice;
use crate::model::Model;
use crate::report::Format;
use crate::statics::{self, closed_form, StaticPoint, StaticState};
use serde_json::{json, Map, Value};
use std::fmt::Write as _;

/// Stations of the sag profile when `--stations` is not given.
const DEFAULT_STATIONS: usize = 101;
/// Largest `--stations` accepted.
const MAX_STATIONS: usize = 1_000_000;

const CONVENTION: &str =
    "x_m: horizontal distance from the left support; sag_m: vertical distance \
     below the chord between the (level) supports, positive downwards; slope: d(sag)/dx; \
     tension_n: axial tension of the conductor; device positions are material points of the \
     conductor (the model's `position`), which sag moves horizontally to horizontal_position_m";

/// `spanfe static MODEL [--stations K]`.
pub(super) fn cmd_static(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    let stations = args
        .positive_integer("stations")?
        .unwrap_or(DEFAULT_STATIONS);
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
    statics::requirements(&model)?;
    let choice = statics::static_mesh(&model);
    choice.require_resolved(&model)?;
    let state = crate::fe::static_state(&model, choice.mesh.clone())?;
    let profile: Vec<StaticPoint> = (0..stations)
        .map(|i| state.at_horizontal(model.conductor.length_m * i as f64 / (stations - 1) as f64))
        .collect();
    let text = match format {
        Format::Json => {
            let mut s =
                serde_json::to_string_pretty(&static_json(&model, &choice, &state, &profile))
                    .expect("JSON of plain data");
            s.push('\n');
            s
        }
        Format::Csv => static_csv(&model, &state, &profile),
        Format::Table => static_table(&model, &choice, &state, &profile),
    };
    emit(args, text)
}

/// Closed forms of the bare conductor at the model's H, for comparison.
struct References {
    parabolic_m: f64,
    catenary_m: f64,
    lambda2: f64,
}

fn references(model: &Model, state: &StaticState) -> References {
    let c = &model.conductor;
    let (m, l, h) = (c.mass_per_length_kg_m, c.length_m, c.tension_n);
    let g = state.g_m_s2;
    References {
        parabolic_m: closed_form::parabolic_sag_m(m, g, l, h),
        catenary_m: closed_form::catenary_sag_m(m, g, l, h),
        lambda2: closed_form::irvine_lambda_squared(m, g, l, h, state.section.axial_rigidity_n),
    }
}

fn absorber_extension(model: &Model, i: usize, g: f64) -> Option<f64> {
    model.attachments[i]
        .absorber
        .as_ref()
        .map(|a| a.mass_kg * g / a.stiffness_n_m)
}

fn reaction_json(r: &statics::Reaction) -> Value {
    json!({"horizontal_n": r.horizontal_n, "vertical_n": r.vertical_n, "moment_nm": r.moment_nm})
}

fn static_json(
    model: &Model,
    choice: &MeshChoice,
    state: &StaticState,
    profile: &[StaticPoint],
) -> Value {
    let max = state.max_sag();
    let refs = references(model, state);
    let attachments: Vec<Value> = model
        .attachments
        .iter()
        .enumerate()
        .map(|(i, a)| {
            let p = state.attachment(i);
            let mut o = Map::new();
            o.insert("name".into(), json!(a.name));
            o.insert("position_m".into(), json!(a.position_m));
            o.insert("horizontal_position_m".into(), json!(p.x_m));
            o.insert("sag_m".into(), json!(p.sag_m));
            o.insert("slope".into(), json!(p.slope));
            o.insert("slope_rad".into(), json!(p.slope.atan()));
            o.insert("tension_n".into(), json!(p.tension_n));
            o.insert("weight_n".into(), json!(state.devices[i].weight_n));
            if let Some(e) = absorber_extension(model, i, state.g_m_s2) {
                o.insert("absorber_static_extension_m".into(), json!(e));
            }
            Value::Object(o)
        })
        .collect();
    let history: Vec<Value> = state
        .history
        .iter()
        .map(|r| {
            json!({"load_factor": r.load_factor, "iteration": r.iteration,
                   "residual": r.residual, "step_length": r.step_length})
        })
        .collect();
    json!({
        "model": model.name,
        "source": model.source,
        "x_m": profile.iter().map(|p| p.x_m).collect::<Vec<_>>(),
        "sag_m": profile.iter().map(|p| p.sag_m).collect::<Vec<_>>(),
        "slope": profile.iter().map(|p| p.slope).collect::<Vec<_>>(),
        "tension_n": profile.iter().map(|p| p.tension_n).collect::<Vec<_>>(),
        "midspan_sag_m": state.midspan_sag_m(),
        "max_sag_m": max.sag_m,
        "max_sag_position_m": max.x_m,
        "sag_to_span": max.sag_m / model.conductor.length_m,
        "attachments": attachments,
        "horizontal_tension_n": state.horizontal_tension_n,
        "max_tension_n": state.max_tension().tension_n,
        "reactions": {"left": reaction_json(&state.reactions[0]), "right": reaction_json(&state.reactions[1])},
        "weight_n": state.total_weight_n,
        "unstretched_length_m": state.unstretched_length_m(),
        "arc_length_m": state.arc_length_m(),
        "axial_rigidity_n": state.section.axial_rigidity_n,
        "g_m_s2": state.g_m_s2,
        "irvine_lambda_squared": refs.lambda2,
        "bare_conductor": {
            "parabolic_midspan_sag_m": refs.parabolic_m,
            "catenary_midspan_sag_m": refs.catenary_m,
        },
        "solver": {
            "method": "Newton-Raphson on (u, w, theta, unstretched length) with the horizontal tension held, backtracking line search, load stepping",
            "load_steps": state.load_steps,
            "iterations": state.iterations,
            "residual": state.final_residual(),
            "history": history,
        },
        "mesh": {
            "elements": choice.mesh.elements(),
            "max_element_length_m": choice.mesh.max_element_length(),
            "automatic": !choice.fixed_by_model,
        },
        "convention": CONVENTION,
    })
}

fn csv_name(s: &str) -> String {
    s.replace([',', '"', '\n'], "_")
}

fn static_csv(model: &Model, state: &StaticState, profile: &[StaticPoint]) -> String {
    let mut out = String::from("kind,name,x_m,sag_m,slope,tension_n,position_m,weight_n\n");
    for p in profile {
        writeln!(
            out,
            "station,,{:.9},{:.9e},{:.9e},{:.6},,",
            p.x_m, p.sag_m, p.slope, p.tension_n
        )
        .unwrap();
    }
    for (i, a) in model.attachments.iter().enumerate() {
        let p = state.attachment(i);
        writeln!(
            out,
            "attachment,{},{:.9},{:.9e},{:.9e},{:.6},{},{:.6}",
            csv_name(&a.name),
            p.x_m,
            p.sag_m,
            p.slope,
            p.tension_n,
            a.position_m,
            state.devices[i].weight_n
        )
        .unwrap();
    }
    out
}

fn static_table(
    model: &Model,
    choice: &MeshChoice,
    state: &StaticState,
    profile: &[StaticPoint],
) -> String {
    let c = &model.conductor;
    let refs = references(model, state);
    let max = state.max_sag();
    let mut out = String::new();
    writeln!(out, "{}", model.name).unwrap();
    writeln!(
        out,
        "span {} m, H = {} N (horizontal, held), m = {} kg/m, EI = {:.4} N m², EA = {:.4e} N, g = {} m/s², ends {}–{}, {} attachment(s)",
        c.length_m,
        c.tension_n,
        c.mass_per_length_kg_m,
        c.flexural_rigidity_nm2,
        state.section.axial_rigidity_n,
        state.g_m_s2,
        model.left.as_str(),
        model.right.as_str(),
        model.attachments.len()
    )
    .unwrap();
    writeln!(
        out,
        "mesh: {} elements (u, w, θ per node; {}), h ≤ {:.4} m",
        choice.mesh.elements(),
        if choice.fixed_by_model {
            "fixed by [mesh]"
        } else {
            "automatic"
        },
        choice.mesh.max_element_length()
    )
    .unwrap();
    writeln!(
        out,
        "solver: Newton–Raphson with H held, {} load step(s), {} iteration(s), final relative residual {:.1e}",
        state.load_steps,
        state.iterations,
        state.final_residual()
    )
    .unwrap();
    writeln!(out).unwrap();
    writeln!(
        out,
        "midspan sag {:.6} m; max sag {:.6} m at x = {:.4} m (sag/span {:.4} %)",
        state.midspan_sag_m(),
        max.sag_m,
        max.x_m,
        100.0 * max.sag_m / c.length_m
    )
    .unwrap();
    writeln!(
        out,
        "bare conductor at this H: parabola m g L²/8H = {:.6} m, catenary = {:.6} m; Irvine λ² = {:.4}",
        refs.parabolic_m, refs.catenary_m, refs.lambda2
    )
    .unwrap();
    writeln!(
        out,
        "weight {:.4} N; unstretched length {:.6} m, arc length {:.6} m; tension {:.3}–{:.3} N",
        state.total_weight_n,
        state.unstretched_length_m(),
        state.arc_length_m(),
        state.min_tension_n(),
        state.max_tension().tension_n
    )
    .unwrap();
    for (side, r) in ["left", "right"].iter().zip(&state.reactions) {
        writeln!(
            out,
            "{side:>5} support: horizontal {:.4} N, vertical {:.4} N, moment {:.4} N m",
            r.horizontal_n, r.vertical_n, r.moment_nm
        )
        .unwrap();
    }
    if !model.attachments.is_empty() {
        writeln!(
            out,
            "\n{:<16} {:>10} {:>12} {:>12} {:>11} {:>12} {:>10}",
            "attachment", "position", "x [m]", "sag [m]", "slope [°]", "tension [N]", "weight [N]"
        )
        .unwrap();
        for (i, a) in model.attachments.iter().enumerate() {
            let p = state.attachment(i);
            writeln!(
                out,
                "{:<16} {:>10.4} {:>12.6} {:>12.6} {:>11.4} {:>12.3} {:>10.4}",
                a.name,
                a.position_m,
                p.x_m,
                p.sag_m,
                p.slope.atan().to_degrees(),
                p.tension_n,
                state.devices[i].weight_n
            )
            .unwrap();
        }
    }
    writeln!(
        out,
        "\n{:>10} {:>12} {:>11} {:>12}",
        "x [m]", "sag [m]", "slope [°]", "tension [N]"
    )
    .unwrap();
    for p in profile {
        writeln!(
            out,
            "{:>10.4} {:>12.6} {:>11.4} {:>12.3}",
            p.x_m,
            p.sag_m,
            p.slope.atan().to_degrees(),
            p.tension_n
        )
        .unwrap();
    }
    out
}
