//! `spanfe track`: the robot's simulated antinode search, one run per strategy
//! ([`TrackDoc`]) or a tracking study of many runs ([`TrackStudyDoc`]), each written as a
//! table, a CSV or JSON from its one document.
//!
//! CSV layouts: a search has one row per stop, `strategy, stop, position_m, g_rms_m_s2,
//! decision` (a decision holding a comma is a quoted cell); a study has one row per
//! strategy and excitation.

use super::{csv_text, fmt_full, fmt_sig, Format};
use crate::tracking::{Stop, StudyRow};
use serde::Serialize;
use std::fmt::Write as _;

/// One strategy's search.
#[derive(Debug, Clone, Serialize)]
pub struct TrackRunDoc {
    /// Strategy name.
    pub strategy: String,
    /// Excitation frequency (Hz).
    pub frequency_hz: f64,
    /// Start (m).
    pub start_m: f64,
    /// Where it ended (m).
    pub final_m: f64,
    /// Whether it declared an antinode (false: step limit).
    pub converged: bool,
    /// Distance travelled (m).
    pub distance_m: f64,
    /// Time taken (s).
    pub time_s: f64,
    /// The local maximum of the robot's response it climbed to (m).
    pub local_maximum_m: f64,
    /// final − local maximum (m).
    pub error_to_local_maximum_m: f64,
    /// The quietest position within half a wavelength of that maximum (m).
    pub quietest_position_m: f64,
    /// Every stop.
    pub path: Vec<Stop>,
}

/// What `spanfe track` reports.
#[derive(Debug, Clone, Serialize)]
pub struct TrackDoc {
    /// The model's name.
    pub model: String,
    /// One search per strategy.
    pub runs: Vec<TrackRunDoc>,
}

impl TrackDoc {
    /// The document in `format`.
    pub fn render(&self, format: Format) -> String {
        let mut out = String::new();
        match format {
            Format::Json => return super::json_text(self),
            Format::Csv => {
                out.push_str("strategy,stop,position_m,g_rms_m_s2,decision\n");
                for r in &self.runs {
                    for (i, p) in r.path.iter().enumerate() {
                        writeln!(
                            out,
                            "{},{i},{},{},{}",
                            csv_text(&r.strategy),
                            fmt_full(p.position_m),
                            fmt_full(p.g_rms_m_s2),
                            csv_text(&p.decision)
                        )
                        .unwrap();
                    }
                }
            }
            Format::Table => {
                for r in &self.runs {
                    writeln!(
                        out,
                        "strategy {}: {} stops, final {:.4} m, distance {:.3} m, time {:.1} s, {}",
                        r.strategy,
                        r.path.len(),
                        r.final_m,
                        r.distance_m,
                        r.time_s,
                        if r.converged {
                            "converged"
                        } else {
                            "step limit"
                        }
                    )
                    .unwrap();
                    writeln!(
                        out,
                        "  local maximum of the robot's response: {:.4} m (error {:+.4} m)",
                        r.local_maximum_m, r.error_to_local_maximum_m
                    )
                    .unwrap();
                    writeln!(
                        out,
                        "  quietest span for the robot within half a wavelength of it: at {:.4} m ({:+.4} m)",
                        r.quietest_position_m,
                        r.quietest_position_m - r.local_maximum_m
                    )
                    .unwrap();
                    writeln!(
                        out,
                        "  {:>5} {:>10} {:>12}  decision",
                        "stop", "x [m]", "G_RMS [m/s²]"
                    )
                    .unwrap();
                    for (i, p) in r.path.iter().enumerate() {
                        writeln!(
                            out,
                            "  {:>5} {:>10.4} {:>12.4}  {}",
                            i, p.position_m, p.g_rms_m_s2, p.decision
                        )
                        .unwrap();
                    }
                    out.push('\n');
                }
            }
        }
        out
    }
}

/// What the study table's header says (not in the JSON).
#[derive(Debug, Clone)]
pub struct TrackStudyContext {
    /// Runs per row.
    pub runs: usize,
    /// Sensor noise (m/s²).
    pub noise_m_s2: f64,
    /// Most stops per run.
    pub max_steps: usize,
    /// Success tolerance: half a step (m).
    pub tolerance_m: f64,
}

/// What `spanfe track --study` reports.
#[derive(Debug, Clone, Serialize)]
pub struct TrackStudyDoc {
    /// The model's name.
    pub model: String,
    /// One row per strategy and excitation.
    pub rows: Vec<StudyRow>,
    /// The table's header context (not in the JSON).
    #[serde(skip)]
    pub context: TrackStudyContext,
}

impl TrackStudyDoc {
    /// The document in `format`.
    pub fn render(&self, format: Format) -> String {
        let mut out = String::new();
        match format {
            Format::Json => return super::json_text(self),
            Format::Csv => {
                out.push_str("strategy,excitation,frequency_hz,noise_m_s2,runs,success_rate,stall_rate,median_stops,median_distance_m,median_time_s,median_error_m\n");
                for r in &self.rows {
                    writeln!(
                        out,
                        "{},{},{},{},{},{},{},{},{},{},{}",
                        csv_text(&r.strategy),
                        csv_text(&r.excitation),
                        fmt_full(r.frequency_hz),
                        fmt_full(r.noise_m_s2),
                        r.runs,
                        fmt_full(r.success_rate),
                        fmt_full(r.stall_rate),
                        fmt_full(r.median_stops),
                        fmt_full(r.median_distance_m),
                        fmt_full(r.median_time_s),
                        fmt_full(r.median_error_m)
                    )
                    .unwrap();
                }
            }
            Format::Table => {
                let cx = &self.context;
                writeln!(out, "{} runs per row, random starts and noise seeds (noise {} m/s²), at most {} stops; success = ending within half a step ({:.4} m) of the local maximum; stall = an antinode declared farther than that; scans cover one wavelength about the start", cx.runs, fmt_sig(cx.noise_m_s2, 6), cx.max_steps, cx.tolerance_m).unwrap();
                writeln!(
                    out,
                    "{:<10} {:>8} {:>10} {:>8} {:>8} {:>7} {:>10} {:>8} {:>10}",
                    "strategy",
                    "mode",
                    "f [Hz]",
                    "success",
                    "stalls",
                    "stops",
                    "dist [m]",
                    "time [s]",
                    "error [m]"
                )
                .unwrap();
                for r in &self.rows {
                    writeln!(
                        out,
                        "{:<10} {:>8} {:>10.3} {:>7.1}% {:>7.1}% {:>7.1} {:>10.3} {:>8.1} {:>10.4}",
                        r.strategy,
                        r.excitation,
                        r.frequency_hz,
                        100.0 * r.success_rate,
                        100.0 * r.stall_rate,
                        r.median_stops,
                        r.median_distance_m,
                        r.median_time_s,
                        r.median_error_m
                    )
                    .unwrap();
                }
            }
        }
        out
    }
}
