//! `spanfe aeolian` ([`AeolianDoc`]: the severity of Aeolian vibration per device
//! configuration) and `spanfe damper` ([`DamperDoc`]: a Stockbridge damper's impedance),
//! each written as a table, a CSV or JSON from its one document.
//!
//! CSV layouts: `aeolian` has one row per configuration and wind speed (the first column
//! names the configuration); the per-device powers are in the JSON only. `damper` has one
//! row per frequency.

use super::{fmt_full, fmt_sig, Document, Format};
use crate::aeolian::severity::{Configuration, Severity};
use crate::banded::C64;
use crate::model::Model;
use serde::Serialize;
use std::fmt::Write as _;

/// The Aeolian severity of one model: what `spanfe aeolian` reports.
#[derive(Debug, Clone, Serialize)]
pub struct AeolianDoc<'a> {
    /// The model's name.
    pub model: &'a str,
    /// Wind power, self-damping and fatigue laws, notes and one entry per configuration
    /// (their keys sit beside `model`).
    #[serde(flatten)]
    pub severity: &'a Severity,
    /// The model's two summary lines, for the table (not in the JSON).
    #[serde(skip)]
    pub summary: String,
}

const CSV_HEADER: &str =
    "configuration,wind_speed_m_s,strouhal_hz,frequency_hz,n,y_max_m,y_max_over_d,\
wind_power_w,self_damping_power_w,device_power_w,y_b_m,clamp_strain_microstrain,clamp_stress_mpa,\
poffenberger_swart_mpa,strain_pp_over_150,stress_over_endurance_limit,stress_over_safe_border_5e8,\
wind_curve_in_range,robot_position_m\n";

fn life_text(c: &Configuration) -> String {
    match (c.life_years, c.damage_per_year) {
        (Some(l), Some(d)) => format!(
            "damage {} per year, life {} years",
            fmt_sig(d, 4),
            fmt_sig(l, 4)
        ),
        (None, Some(_)) => "no fatigue damage".into(),
        _ => "no life (no site wind distribution)".into(),
    }
}

impl<'a> AeolianDoc<'a> {
    /// The document of severity `s` of `model`.
    pub fn new(model: &'a Model, s: &'a Severity) -> Self {
        AeolianDoc {
            model: &model.name,
            severity: s,
            summary: super::model_summary(model),
        }
    }
}

impl<'a> Document for AeolianDoc<'a> {
    /// The CSV (layout in the module docs).
    fn csv(&self) -> String {
        let mut o = String::from(CSV_HEADER);
        for c in &self.severity.configurations {
            for r in &c.rows {
                let cells = [
                    r.wind_speed_m_s,
                    r.strouhal_hz,
                    r.frequency_hz,
                    r.n as f64,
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
                ];
                o.push_str(&super::csv_text(&c.name));
                for x in cells {
                    o.push(',');
                    o.push_str(&fmt_full(x));
                }
                let _ = writeln!(
                    o,
                    ",{},{}",
                    r.wind_in_range,
                    r.robot_position_m.map_or(String::new(), fmt_full)
                );
            }
        }
        o
    }

    /// The table for reading.
    fn table(&self) -> String {
        let s = self.severity;
        let mut o = String::new();
        let _ = writeln!(o, "{}", self.summary);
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
                    "{:7.2} {:8.3} {:5} {:6.4} {:9.3} {:>10} {:>10} {:>9} {:7.4} {:7.2} {:8.3} {:9.3} {:9.3}{}  {}",
                    r.wind_speed_m_s,
                    r.frequency_hz,
                    r.n,
                    r.y_max_over_d,
                    r.y_max_m * 1e3,
                    fmt_sig(r.wind_power_w, 4),
                    fmt_sig(r.self_damping_power_w, 4),
                    fmt_sig(r.device_power_w, 4),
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
                c.life_years.map_or("–".to_string(), |l| fmt_sig(l, 4))
            );
        }
        o
    }
}

/// The impedance at the clamp at one frequency.
#[derive(Debug, Clone, Serialize)]
pub struct ImpedanceRow {
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// |Z| (N s/m).
    pub z_abs_n_s_m: f64,
    /// arg Z (°).
    pub z_phase_deg: f64,
    /// Re Z (N s/m).
    pub z_re_n_s_m: f64,
    /// Im Z (N s/m).
    pub z_im_n_s_m: f64,
    /// ½ Re Z: mean power per squared velocity amplitude (W s²/m²).
    pub power_per_velocity2_w_s2_m2: f64,
}

/// A Stockbridge damper's impedance: what `spanfe damper` reports.
#[derive(Debug, Clone, Serialize)]
pub struct DamperDoc {
    /// The damper's name.
    pub name: String,
    /// Its position (m).
    pub position_m: f64,
    /// Resonances of the arms on a fixed clamp (Hz).
    pub resonances_hz: [f64; 4],
    /// Z(f) on the grid.
    pub rows: Vec<ImpedanceRow>,
}

impl DamperDoc {
    /// The document of impedances `rows` (frequency in Hz, Z = F/v in N s/m).
    pub fn new(name: &str, position_m: f64, resonances_hz: [f64; 4], rows: &[(f64, C64)]) -> Self {
        DamperDoc {
            name: name.to_string(),
            position_m,
            resonances_hz,
            rows: rows
                .iter()
                .map(|&(f, z)| ImpedanceRow {
                    frequency_hz: f,
                    z_abs_n_s_m: z.abs(),
                    z_phase_deg: z.arg().to_degrees(),
                    z_re_n_s_m: z.re,
                    z_im_n_s_m: z.im,
                    power_per_velocity2_w_s2_m2: 0.5 * z.re,
                })
                .collect(),
        }
    }

    /// The document in `format`.
    pub fn render(&self, format: Format) -> String {
        match format {
            Format::Json => super::json_text(self),
            Format::Csv => {
                let mut o = String::from(
                    "frequency_hz,z_abs_n_s_m,z_phase_deg,z_re_n_s_m,z_im_n_s_m,power_per_velocity2_w_s2_m2\n",
                );
                for r in &self.rows {
                    let cells = [
                        r.frequency_hz,
                        r.z_abs_n_s_m,
                        r.z_phase_deg,
                        r.z_re_n_s_m,
                        r.z_im_n_s_m,
                        r.power_per_velocity2_w_s2_m2,
                    ];
                    let cells: Vec<String> = cells.iter().map(|&x| fmt_full(x)).collect();
                    let _ = writeln!(o, "{}", cells.join(","));
                }
                o
            }
            Format::Table => {
                let mut o = format!(
                    "Stockbridge damper {} at {} m: Z = F/v at the clamp (rotation held)\nresonances of the arms on a fixed clamp: {} Hz\n\n    f[Hz]    |Z|[N s/m]  phase[°]   Re Z[N s/m]  Im Z[N s/m]  ½Re Z[W/(m/s)²]\n",
                    self.name,
                    fmt_sig(self.position_m, 6),
                    self.resonances_hz
                        .iter()
                        .map(|f| format!("{f:.3}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                for r in &self.rows {
                    let _ = writeln!(
                        o,
                        "{:9.3} {:12.4} {:9.2} {:12.4} {:12.4} {:14.4}",
                        r.frequency_hz,
                        r.z_abs_n_s_m,
                        r.z_phase_deg,
                        r.z_re_n_s_m,
                        r.z_im_n_s_m,
                        r.power_per_velocity2_w_s2_m2
                    );
                }
                o
            }
        }
    }
}
