//! `spanfe aeolian MODEL`: the Aeolian severity of the span per device configuration, and
//! `spanfe damper MODEL --name NAME`: a Stockbridge damper's impedance over a band.

use super::{emit, usage_error, Args};
use crate::aeolian::severity::{self, Configuration, Row, Severity, STRAIN_LIMIT_PP_MICROSTRAIN};
use crate::error::Error;
use crate::model::Model;
use crate::report::Format;
use serde_json::{json, Value};
use std::fmt::Write as _;

/// The help text of `spanfe help aeolian`.
pub(super) const HELP: &str = "spanfe aeolian MODEL [--format table|csv|json] [--output FILE] [--plot FILE.svg]

The energy balance of Aeolian vibration on the engine's own modes. At each wind speed V the
vortices lock on to the natural frequency nearest S·V/D; on that mode the wind input and the
conductor's self-damping, applied loop by loop at each loop's antinode amplitude, and each
device's dissipation ½ Re Z ω² |w(x_d)|², balance at the largest antinode amplitude y_max.
From the mode: the bending strain (d/2)|w''| at the worse clamp, the amplitude Y_b at x_b and
the Poffenberger–Swart stress from it (the fatigue stress), margins against 150 µε peak to
peak, the endurance limit and the safe border line at 5e8 cycles; with a site Weibull wind,
Miner's damage per year and the life. One result per device configuration.

The model's [aeolian] table (every key optional unless said; defaults in brackets):
  wind_speeds = { from = 0.5, to = 7.0, step = 0.05 }   m/s
  strouhal = 0.2
  wind_power = \"cigre\"        cigre | foti (the same curve) | olla | rawlins83 | diana | brika
  turbulence_intensity = 0.0  I_v of the cigre / foti curve
  self_damping = \"foti\"       foti | noiseux1992 | tompkins | claren | seppa | kraus |
                              noiseux1991 | mocks | pdm (power laws)
  rated_tensile_strength      N; needed by foti and by the power laws (Lilien's k)
  limit_curvature_coefficient α (1/m) of x0 = α·T/RTS; needed by foti
  flexural_rigidity_max       N m²; foti's EI_max [the layup's EI_max]
  self_damping_k              a power law's k [Lilien's D_mm/√(m·RTS_kN)]
  fatigue_class               \"single\" | \"multi\" [from the layup: one layer over a centre is single]
  outer_wire_diameter         m [the layup's outer layer]
  outer_wire_modulus          Pa [the layup's outer layer, else conductor.youngs_modulus]
  clamp_distance = 0.089      x_b (m)
  weibull_shape, weibull_scale  site wind (k, c in m/s) for the life [none: no life]
  configurations              any of \"bare\", \"dampers\" (the Stockbridge attachments),
                              \"robot\" (the other attachments where the file puts them),
                              \"robot-at-antinode\" (the robot moved, at each wind speed, to the
                              antinode of the locked-in mode nearest its parked position, the
                              modes re-solved with it there) [all that apply]
  robot = \"NAME\"              which attachment is the robot [the only one]

Stockbridge dampers are [[attachments]] with a stockbridge table (see `spanfe damper`); they
enter the balance through their impedance, and their arm resonances are never the locked-in
mode. With [gravity] the balance runs on the in-plane modes about the sagged state (the
conductor's longitudinal modes are not locked into).

spanfe damper MODEL --name NAME [--from F0 --to F1 --step DF]   (default 1 to 100 Hz by 0.5)
  the impedance Z(f) = F/v of the Stockbridge attachment NAME at its clamp: |Z|, phase, Re Z,
  Im Z and the dissipated power per unit velocity squared ½ Re Z (W/(m/s)²), with the four
  resonances of its arms. [[attachments]] name, position and
  stockbridge = { clamp_mass (kg), arms = [ARM, ARM] }, the arm towards the left support
  first; ARM = { length (m), messenger_flexural_rigidity (N m²), loss_factor (hysteretic,
  on the messenger), messenger_mass_per_length (kg/m) [0], mass (kg), rotary_inertia (kg m²
  about the c.g.) [0], cg_offset (m from the messenger tip towards the clamp) [0] }.";

/// `spanfe aeolian MODEL`.
pub(super) fn cmd_aeolian(argv: &[String]) -> Result<(), Error> {
    let args = Args::parse(argv, &["format", "output", "plot"])?;
    let path = args.model_path()?;
    let format = args.format()?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
    }
    let model = Model::from_file(&path)?;
    let result = severity::analyse(&model)?;
    if let Some(p) = args.get("plot") {
        let doc = chart(&model, &result);
        crate::report::write_atomic(std::path::Path::new(p), doc.as_bytes()).map_err(|e| {
            Error::Input(crate::error::InputError::new(
                p,
                "--plot",
                format!("cannot write the plot: {e}"),
            ))
        })?;
    }
    let text = match format {
        Format::Json => {
            let mut s = serde_json::to_string_pretty(&to_json(&model, &result))
                .expect("JSON of plain data");
            s.push('\n');
            s
        }
        Format::Csv => to_csv(&result),
        Format::Table => to_table(&model, &result),
    };
    emit(&args, text)
}

fn row_json(r: &Row) -> Value {
    json!({
        "wind_speed_m_s": r.wind_speed_m_s,
        "strouhal_hz": r.strouhal_hz,
        "frequency_hz": r.frequency_hz,
        "n": r.n,
        "y_max_m": r.y_max_m,
        "y_max_over_d": r.y_max_over_d,
        "wind_power_w": r.wind_power_w,
        "self_damping_power_w": r.self_damping_power_w,
        "device_power_w": r.device_power_w,
        "devices": r.devices.iter().map(|d| json!({
            "name": d.name, "position_m": d.position_m, "power_w": d.power_w,
        })).collect::<Vec<_>>(),
        "y_b_m": r.y_b_m,
        "clamp_strain_microstrain": r.clamp_strain_microstrain,
        "clamp_stress_mpa": r.clamp_stress_mpa,
        "poffenberger_swart_mpa": r.poffenberger_swart_mpa,
        "strain_pp_over_150": r.strain_ratio,
        "stress_over_endurance_limit": r.endurance_ratio,
        "stress_over_safe_border_5e8": r.safe_border_ratio,
        "wind_curve_in_range": r.wind_in_range,
        "robot_position_m": r.robot_position_m,
    })
}

fn to_json(model: &Model, s: &Severity) -> Value {
    json!({
        "model": model.name,
        "wind_power": s.wind,
        "self_damping": s.damping,
        "fatigue_class": s.fatigue_class,
        "notes": s.notes,
        "configurations": s.configurations.iter().map(|c| json!({
            "name": c.name,
            "description": c.description,
            "damage_per_year": c.damage_per_year,
            "life_years": c.life_years,
            "rows": c.rows.iter().map(row_json).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

const CSV_HEADER: &str =
    "configuration,wind_speed_m_s,strouhal_hz,frequency_hz,n,y_max_m,y_max_over_d,\
wind_power_w,self_damping_power_w,device_power_w,y_b_m,clamp_strain_microstrain,clamp_stress_mpa,\
poffenberger_swart_mpa,strain_pp_over_150,stress_over_endurance_limit,stress_over_safe_border_5e8,\
wind_curve_in_range,robot_position_m\n";

fn to_csv(s: &Severity) -> String {
    let mut o = String::from(CSV_HEADER);
    for c in &s.configurations {
        for r in &c.rows {
            let _ = writeln!(
                o,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                c.name,
                r.wind_speed_m_s,
                r.strouhal_hz,
                r.frequency_hz,
                r.n,
                r.y_max_m,
                r.y_max_over_d,
                r.wind_power_w,
                r.self_damping_power_w,
                r.device_power_w,
                r.y_b_m,
                r.clamp_strain_microstrain,
                r.clamp_stress_mpa,
                r.poffenberger_swart_mpa,
                r.strain_ratio,
                r.endurance_ratio,
                r.safe_border_ratio,
                r.wind_in_range,
                r.robot_position_m.map_or(String::new(), |x| x.to_string()),
            );
        }
    }
    o
}

fn life_text(c: &Configuration) -> String {
    match (c.life_years, c.damage_per_year) {
        (Some(l), Some(d)) => format!("damage {d:.3e} per year, life {l:.3e} years"),
        (None, Some(_)) => "no fatigue damage".into(),
        _ => "no life (no site wind distribution)".into(),
    }
}

fn to_table(model: &Model, s: &Severity) -> String {
    let mut o = String::new();
    let _ = writeln!(o, "{}", crate::report::model_summary(model));
    let _ = writeln!(o, "wind power: {}", s.wind);
    let _ = writeln!(o, "self-damping: {}", s.damping);
    let _ = writeln!(o, "fatigue: {}-layer safe border line", s.fatigue_class);
    for n in &s.notes {
        let _ = writeln!(o, "note: {n}");
    }
    for c in &s.configurations {
        let _ = writeln!(o, "\n[{}] {}; {}", c.name, c.description, life_text(c));
        let _ = writeln!(
            o,
            "  V[m/s]   f[Hz]     n   y/D      y[mm]   P_wind[W]  P_self[W]  P_dev[W]  Yb[mm]   ε[µε]   σ[MPa]  σ_PS[MPa]  σ_PS/SBL  robot[m]"
        );
        for r in &c.rows {
            let _ = writeln!(
                o,
                "{:7.2} {:8.3} {:5} {:6.4} {:9.3} {:10.3e} {:10.3e} {:9.3e} {:7.4} {:7.2} {:8.3} {:9.3} {:9.3}{}  {}",
                r.wind_speed_m_s,
                r.frequency_hz,
                r.n,
                r.y_max_over_d,
                r.y_max_m * 1e3,
                r.wind_power_w,
                r.self_damping_power_w,
                r.device_power_w,
                r.y_b_m * 1e3,
                r.clamp_strain_microstrain,
                r.clamp_stress_mpa,
                r.poffenberger_swart_mpa,
                r.safe_border_ratio,
                if r.wind_in_range { " " } else { "*" },
                r.robot_position_m.map_or("–".to_string(), |x| format!("{x:.3}")),
            );
        }
    }
    let _ = writeln!(
        o,
        "\n* the balance lies outside the wind curve's data (power-law extension)"
    );
    let _ = writeln!(o, "\nconfiguration        life [years]");
    for c in &s.configurations {
        let _ = writeln!(
            o,
            "{:20} {}",
            c.name,
            c.life_years.map_or("–".to_string(), |l| format!("{l:.3e}"))
        );
    }
    o
}

fn chart(model: &Model, s: &Severity) -> String {
    use crate::aeolian::chart::{svg, Curve, Panel};
    let (mut v0, mut v1) = (f64::INFINITY, f64::NEG_INFINITY);
    for r in s.configurations.iter().flat_map(|c| &c.rows) {
        v0 = v0.min(r.wind_speed_m_s);
        v1 = v1.max(r.wind_speed_m_s);
    }
    let panel = |label: &str, f: &dyn Fn(&Row) -> f64| Panel {
        y_label: label.into(),
        curves: s
            .configurations
            .iter()
            .map(|c| Curve {
                label: c.name.clone(),
                points: c.rows.iter().map(|r| (r.wind_speed_m_s, f(r))).collect(),
                limit: false,
            })
            .collect(),
    };
    let limit = |label: String, y: f64| Curve {
        label,
        points: vec![(v0, y), (v1, y)],
        limit: true,
    };
    let amp = panel("antinode amplitude y_max / D [–]", &|r| r.y_max_over_d);
    let mut strain = panel("clamp bending strain, zero to peak [µε]", &|r| {
        r.clamp_strain_microstrain
    });
    strain.curves.push(limit(
        format!("{STRAIN_LIMIT_PP_MICROSTRAIN} µε p-p"),
        STRAIN_LIMIT_PP_MICROSTRAIN / 2.0,
    ));
    let mut stress = panel("Poffenberger–Swart stress σ_a [MPa]", &|r| {
        r.poffenberger_swart_mpa
    });
    if let Some(a) = &model.aeolian {
        let class = a.fatigue_class;
        stress.curves.push(limit(
            format!("endurance {} MPa", class.endurance_limit_mpa()),
            class.endurance_limit_mpa(),
        ));
        let sbl = class.safe_border_mpa(severity::SAFE_BORDER_CYCLES);
        stress
            .curves
            .push(limit(format!("SBL at 5e8: {sbl:.1} MPa"), sbl));
    }
    svg(
        &format!("{}: Aeolian severity", model.name),
        "wind speed V [m/s]",
        &[amp, strain, stress],
    )
}

/// `spanfe damper MODEL --name NAME [--from F0 --to F1 --step DF]`.
pub(super) fn cmd_damper(argv: &[String]) -> Result<(), Error> {
    let args = Args::parse(argv, &["name", "from", "to", "step", "format", "output"])?;
    let path = args.model_path()?;
    let format = args.format()?;
    let number = |key: &str, default: f64| -> Result<f64, Error> {
        match args.get(key) {
            None => Ok(default),
            Some(s) => s
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    usage_error(
                        &format!("--{key}"),
                        format!("expected a number (got '{s}')"),
                    )
                }),
        }
    };
    let (from, to, step) = (
        number("from", 1.0)?,
        number("to", 100.0)?,
        number("step", 0.5)?,
    );
    let grid =
        crate::harmonic::frequency_grid(from, to, step).map_err(|r| usage_error("--from", r))?;
    let model = Model::from_file(&path)?;
    let name = args.get("name");
    let device = match name {
        Some(n) => model.stockbridges.iter().find(|s| s.name == n),
        None if model.stockbridges.len() == 1 => model.stockbridges.first(),
        None => None,
    }
    .ok_or_else(|| {
        let have: Vec<&str> = model.stockbridges.iter().map(|s| s.name.as_str()).collect();
        usage_error(
            "--name",
            format!(
                "no Stockbridge attachment named '{}' in the model (it has: {})",
                name.unwrap_or(""),
                if have.is_empty() {
                    "none".to_string()
                } else {
                    have.join(", ")
                }
            ),
        )
    })?;
    let d = &device.damper;
    let rows: Vec<(f64, crate::banded::C64)> = grid
        .iter()
        .map(|&f| (f, d.impedance(2.0 * std::f64::consts::PI * f)))
        .collect();
    let res = d.resonances_hz();
    let text = match format {
        Format::Json => {
            let v = json!({
                "name": device.name,
                "position_m": device.position_m,
                "resonances_hz": res,
                "rows": rows.iter().map(|(f, z)| json!({
                    "frequency_hz": f, "z_abs_n_s_m": z.abs(), "z_phase_deg": z.arg().to_degrees(),
                    "z_re_n_s_m": z.re, "z_im_n_s_m": z.im, "power_per_velocity2_w_s2_m2": 0.5 * z.re,
                })).collect::<Vec<_>>(),
            });
            let mut s = serde_json::to_string_pretty(&v).expect("JSON of plain data");
            s.push('\n');
            s
        }
        Format::Csv => {
            let mut o = String::from(
                "frequency_hz,z_abs_n_s_m,z_phase_deg,z_re_n_s_m,z_im_n_s_m,power_per_velocity2_w_s2_m2\n",
            );
            for (f, z) in &rows {
                let _ = writeln!(
                    o,
                    "{f},{},{},{},{},{}",
                    z.abs(),
                    z.arg().to_degrees(),
                    z.re,
                    z.im,
                    0.5 * z.re
                );
            }
            o
        }
        Format::Table => {
            let mut o = format!(
                "Stockbridge damper {} at {} m: Z = F/v at the clamp (rotation held)\nresonances of the arms on a fixed clamp: {} Hz\n\n    f[Hz]    |Z|[N s/m]  phase[°]   Re Z[N s/m]  Im Z[N s/m]  ½Re Z[W/(m/s)²]\n",
                device.name,
                device.position_m,
                res.iter().map(|f| format!("{f:.3}")).collect::<Vec<_>>().join(", ")
            );
            for (f, z) in &rows {
                let _ = writeln!(
                    o,
                    "{f:9.3} {:12.4} {:9.2} {:12.4} {:12.4} {:14.4}",
                    z.abs(),
                    z.arg().to_degrees(),
                    z.re,
                    z.im,
                    0.5 * z.re
                );
            }
            o
        }
    };
    emit(&args, text)
}
