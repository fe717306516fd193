//! Formatting results as a human table, CSV or JSON, and writing files whole or not at all.
//!
//! The core computes; this module only formats. JSON carries full precision; the table
//! rounds for reading.

use crate::modal::Request;
use crate::modal_table::ModalTable;
use crate::model::Model;
use serde_json::{json, Map, Value};
use std::fmt::Write as _;
use std::path::Path;

/// Output format of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Aligned text for reading.
    Table,
    /// Comma-separated values, one row per item, lists joined by `;`.
    Csv,
    /// JSON with full precision.
    Json,
}

impl Format {
    /// Parses `table`, `csv` or `json`.
    pub fn parse(s: &str) -> Option<Format> {
        match s {
            "table" => Some(Format::Table),
            "csv" => Some(Format::Csv),
            "json" => Some(Format::Json),
            _ => None,
        }
    }
}

/// Writes `contents` to `path` whole or not at all: see [`crate::output::write_whole`]
/// (a temporary file and a rename; symbolic links followed; FIFOs and devices written
/// through).
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    crate::output::write_whole(path, contents)
}

fn list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.6}"))
        .collect::<Vec<_>>()
        .join(";")
}

fn opt(v: Option<f64>) -> Value {
    v.map_or(Value::Null, |x| json!(x))
}

/// The modal table as JSON (the contract's `modes` document).
pub fn modes_json(model: &Model, t: &ModalTable) -> Value {
    let modes: Vec<Value> = t
        .rows
        .iter()
        .map(|r| {
            let mut m = Map::new();
            m.insert("n".into(), json!(r.n));
            m.insert("frequency_hz".into(), json!(r.frequency_hz));
            m.insert(
                "omega_rad_s".into(),
                json!(2.0 * std::f64::consts::PI * r.frequency_hz),
            );
            m.insert("string_hz".into(), opt(r.string_hz));
            m.insert("beam_hz".into(), opt(r.beam_hz));
            m.insert("nodes_m".into(), json!(r.nodes_m));
            m.insert("antinodes_m".into(), json!(r.antinodes_m));
            m.insert("loop_lengths_m".into(), json!(r.loop_lengths_m));
            m.insert("modal_mass_kg".into(), json!(r.modal_mass_kg));
            m.insert("estimated_relative_error".into(), json!(r.estimated_error));
            m.insert("residual".into(), json!(r.residual));
            if let Some(a) = r.axial_energy_fraction {
                m.insert("axial_energy_fraction".into(), json!(a));
            }
            let devices: Vec<Value> = r
                .devices
                .iter()
                .map(|d| {
                    let mut o = Map::new();
                    o.insert("name".into(), json!(d.name));
                    o.insert("position_m".into(), json!(d.position_m));
                    o.insert("relative_amplitude".into(), json!(d.relative_amplitude));
                    if let Some(a) = d.absorber_relative_amplitude {
                        o.insert("absorber_relative_amplitude".into(), json!(a));
                    }
                    Value::Object(o)
                })
                .collect();
            m.insert("attachments".into(), Value::Array(devices));
            Value::Object(m)
        })
        .collect();
    let c = &t.certificate;
    let band = match t.request {
        Request::Band { lo_hz, hi_hz } => json!([lo_hz, hi_hz]),
        Request::Lowest(_) => Value::Null,
    };
    json!({
        "model": model.name,
        "source": model.source,
        "dofs": t.dofs,
        "mesh": {
            "elements": t.mesh.mesh.elements(),
            "max_element_length_m": t.mesh.mesh.max_element_length(),
            "automatic": !t.mesh.fixed_by_model,
            "design_frequency_hz": t.mesh.design_frequency_hz,
            "tolerance": t.mesh.tolerance,
            "estimated_max_relative_error": t.estimated_error(),
            "within_tolerance": t.within_tolerance(),
        },
        "solver": { "method": t.method.as_str(), "slices": t.slices },
        "certificate": {
            "method": "sylvester-inertia",
            "certified": t.rows.len() == c.expected() || matches!(t.request, Request::Lowest(n) if t.rows.len() == n),
            "band_hz": band,
            "modes_below_band": c.below_lo,
            "modes_below_top": c.below_hi,
            "frequency_bracket_relative": c.value_bracket.map(|e| 0.5 * e),
            "expected": c.expected(),
            "returned": t.rows.len(),
        },
        "modes": modes,
    })
}

/// The modal table as CSV: one row per mode.
pub fn modes_csv(model: &Model, t: &ModalTable) -> String {
    let mut out = String::from(
        "n,frequency_hz,string_hz,beam_hz,modal_mass_kg,estimated_relative_error,residual,nodes_m,antinodes_m,loop_lengths_m",
    );
    for a in &model.attachments {
        let name = a.name.replace([',', '"'], "_");
        write!(out, ",{name}_relative_amplitude").unwrap();
        if a.absorber.is_some() {
            write!(out, ",{name}_absorber_relative_amplitude").unwrap();
        }
    }
    out.push('\n');
    let o = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.9}"));
    for r in &t.rows {
        write!(
            out,
            "{},{:.9},{},{},{:.9},{:.3e},{:.3e},{},{},{}",
            r.n,
            r.frequency_hz,
            o(r.string_hz),
            o(r.beam_hz),
            r.modal_mass_kg,
            r.estimated_error,
            r.residual,
            list(&r.nodes_m),
            list(&r.antinodes_m),
            list(&r.loop_lengths_m)
        )
        .unwrap();
        for d in &r.devices {
            write!(out, ",{:.6}", d.relative_amplitude).unwrap();
            if let Some(a) = d.absorber_relative_amplitude {
                write!(out, ",{a:.6}").unwrap();
            }
        }
        out.push('\n');
    }
    out
}

fn short_list(v: &[f64], keep: usize) -> String {
    let mut s: Vec<String> = v.iter().take(keep).map(|x| format!("{x:.3}")).collect();
    if v.len() > keep {
        s.push(format!("… ({} in all)", v.len()));
    }
    if s.is_empty() {
        "–".into()
    } else {
        s.join(" ")
    }
}

/// The first two lines of every table report: the model's name, then its span, tension,
/// mass, EI, ends and number of attachments.
pub fn model_summary(model: &Model) -> String {
    let c = &model.conductor;
    format!(
        "{}\nspan {} m, T = {} N, m = {} kg/m, EI = {:.4} N m², ends {}–{}, {} attachment(s)\n",
        model.name,
        c.length_m,
        c.tension_n,
        c.mass_per_length_kg_m,
        c.flexural_rigidity_nm2,
        model.left.as_str(),
        model.right.as_str(),
        model.attachments.len()
    )
}

/// The modal table for reading.
pub fn modes_table(model: &Model, t: &ModalTable) -> String {
    let mut out = String::new();
    out.push_str(&crate::report::model_summary(model));
    writeln!(
        out,
        "mesh: {} Hermite elements ({}), h ≤ {:.4} m, {} unknowns; estimated frequency error ≤ {:.1e}",
        t.mesh.mesh.elements(),
        if t.mesh.fixed_by_model { "fixed by [mesh]" } else { "automatic" },
        t.mesh.mesh.max_element_length(),
        t.dofs,
        t.estimated_error()
    )
    .unwrap();
    if !t.within_tolerance() {
        writeln!(
            out,
            "NOT within the tolerance {:.1e}: the frequencies are certified present, not to that accuracy",
            t.mesh.tolerance
        )
        .unwrap();
    }
    let cert = &t.certificate;
    let f_of = |s: f64| s.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
    let what = match t.request {
        Request::Band { lo_hz, hi_hz } => format!(
            "every mode in {lo_hz}–{hi_hz} Hz: {} found = {} counted (modes {}–{})",
            t.rows.len(),
            cert.expected(),
            cert.below_lo + 1,
            cert.below_hi
        ),
        Request::Lowest(n) => format!(
            "the lowest {n} modes: {} counted below {:.4} Hz, all found",
            cert.below_hi,
            f_of(cert.sigma_hi)
        ),
    };
    writeln!(
        out,
        "solver: {} ({} slice(s)); {what}; certified by Sylvester inertia of K − σM{}",
        t.method.as_str(),
        t.slices,
        cert.value_bracket.map_or(String::new(), |e| format!(
            ", each frequency bracketed to ±{:.0e} by further counts",
            0.5 * e
        )),
    )
    .unwrap();
    if let Some(g) = &model.gravity {
        writeln!(
            out,
            "gravity: in-plane modes about the sagged static state (g = {} m/s², T = horizontal \
             tension); `axial` = share of kinetic energy in axial motion",
            g.g_m_s2
        )
        .unwrap();
    }
    out.push('\n');
    let bare = model.is_bare() && model.gravity.is_none();
    let mut header = format!("{:>5} {:>12}", "n", "f [Hz]");
    if bare {
        write!(
            header,
            " {:>12} {:>12} {:>9}",
            "string [Hz]", "beam [Hz]", "vs beam"
        )
        .unwrap();
    }
    write!(header, " {:>11} {:>6}", "m* [kg]", "loops").unwrap();
    if model.gravity.is_some() {
        write!(header, " {:>7}", "axial").unwrap();
    }
    for a in &model.attachments {
        write!(header, " {:>10}", truncate(&a.name, 10)).unwrap();
    }
    write!(header, "  nodes [m]").unwrap();
    writeln!(out, "{header}").unwrap();
    for r in &t.rows {
        let mut line = format!("{:>5} {:>12.5}", r.n, r.frequency_hz);
        if bare {
            let f = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.5}"));
            // below 1e-11 the difference is round-off, not discretisation: say so
            let d = r
                .beam_hz
                .map_or("–".to_string(), |b| match r.frequency_hz / b - 1.0 {
                    x if x.abs() < 1e-11 => "<1e-11".to_string(),
                    x => format!("{x:+.2e}"),
                });
            write!(
                line,
                " {:>12} {:>12} {:>9}",
                f(r.string_hz),
                f(r.beam_hz),
                d
            )
            .unwrap();
        }
        write!(
            line,
            " {:>11.5} {:>6}",
            r.modal_mass_kg,
            r.loop_lengths_m.len()
        )
        .unwrap();
        if let Some(a) = r.axial_energy_fraction {
            write!(line, " {a:>7.4}").unwrap();
        }
        for d in &r.devices {
            write!(line, " {:>10.4}", d.relative_amplitude).unwrap();
        }
        write!(line, "  {}", short_list(&r.nodes_m, 6)).unwrap();
        writeln!(out, "{}", line.trim_end()).unwrap();
    }
    if !model.attachments.is_empty() {
        writeln!(
            out,
            "\ndevice columns: conductor displacement at the device / largest along the span"
        )
        .unwrap();
    }
    out
}

fn truncate(s: &str, n: usize) -> String {
    s.chars().take(n).collect()
}
