//! `spanfe modes`: the modal table as one document ([`ModesDoc`]), written as a table, a
//! CSV or JSON (the contract's `modes` document).
//!
//! CSV layout: one row per mode. The first seven columns are fixed (`n, frequency_hz,
//! string_hz, beam_hz, modal_mass_kg, estimated_relative_error, residual`), then one column
//! per attachment (`NAME_relative_amplitude`, and `NAME_absorber_relative_amplitude` for
//! one with an absorber), then the list-valued quantities one column per item, as many as
//! the mode with the most has: `node_1_m … node_K_m`, `antinode_1_m …`, `loop_1_m …`
//! (a mode with fewer leaves the rest of its cells empty).

use super::{csv_name, fmt_full, fmt_sig, truncate, Document};
use crate::modal::Request;
use crate::modal_table::ModalTable;
use crate::model::Model;
use serde::Serialize;
use std::fmt::Write as _;

/// The modal table of one model: what `spanfe modes` reports in every format.
#[derive(Debug, Clone, Serialize)]
pub struct ModesDoc {
    /// The model's name.
    pub model: String,
    /// The model file.
    pub source: String,
    /// Unknowns of the system solved.
    pub dofs: usize,
    /// The mesh and its error estimate.
    pub mesh: MeshDoc,
    /// How the eigenproblem was solved.
    pub solver: SolverDoc,
    /// The inertia certificate of the modes returned.
    pub certificate: CertificateDoc,
    /// One entry per mode, ascending in frequency.
    pub modes: Vec<ModeDoc>,
    /// What the table's header needs beside the data (not in the JSON).
    #[serde(skip)]
    pub context: ModesContext,
}

/// The mesh of a modal table.
#[derive(Debug, Clone, Serialize)]
pub struct MeshDoc {
    /// The element of the taut span, as `[mesh] element` names it (`cubic`, `quintic`).
    pub element: crate::element::Kind,
    /// Number of elements.
    pub elements: usize,
    /// Longest element (m).
    pub max_element_length_m: f64,
    /// Whether the mesh was chosen by the error model (false: `[mesh] elements`).
    pub automatic: bool,
    /// Frequency the automatic mesh was designed for (Hz).
    pub design_frequency_hz: f64,
    /// Target relative frequency error of the automatic mesh.
    pub tolerance: f64,
    /// Largest estimated relative frequency error over the modes returned.
    pub estimated_max_relative_error: f64,
    /// Whether every mode's estimate is within the tolerance (false: the frequencies are
    /// certified present, not to that accuracy).
    pub within_tolerance: bool,
    /// Why the estimate does not cover the model, when it does not
    /// ([`crate::model::estimate_gap`]); absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate_gap: Option<&'static str>,
}

/// The eigensolver used.
#[derive(Debug, Clone, Serialize)]
pub struct SolverDoc {
    /// `dense` or `lanczos`.
    pub method: &'static str,
    /// Lanczos slices (0 on the dense path).
    pub slices: usize,
}

/// The Sylvester-inertia certificate that no mode is missing.
#[derive(Debug, Clone, Serialize)]
pub struct CertificateDoc {
    /// Always `sylvester-inertia`.
    pub method: &'static str,
    /// Whether the modes returned are exactly the modes counted.
    pub certified: bool,
    /// The band asked for, `[lo, hi]` in Hz; null for "the lowest N".
    pub band_hz: Option<[f64; 2]>,
    /// Eigenvalues counted below the band's lower end.
    pub modes_below_band: usize,
    /// Eigenvalues counted below the upper end.
    pub modes_below_top: usize,
    /// Relative half-width of each frequency's bracket (an upper bound over the modes, from
    /// their residual bounds or from further counts); null if unchecked.
    pub frequency_bracket_relative: Option<f64>,
    /// How the frequencies were bracketed; null if unchecked.
    pub frequency_brackets: Option<BracketsDoc>,
    /// Modes counted in the range.
    pub expected: usize,
    /// Modes returned.
    pub returned: usize,
}

/// How many frequencies were bracketed which way.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct BracketsDoc {
    /// Modes bracketed by their own residual bound (their ranks by the count of the interval
    /// they lie in).
    pub by_residual: usize,
    /// Modes bracketed by further inertia counts (clusters, band edges, loose bounds).
    pub by_count: usize,
    /// Runs of consecutive modes so counted.
    pub count_runs: usize,
}

/// One mode of the table.
#[derive(Debug, Clone, Serialize)]
pub struct ModeDoc {
    /// Rank in the whole spectrum (1 = lowest).
    pub n: usize,
    /// Natural frequency (Hz).
    pub frequency_hz: f64,
    /// Angular frequency 2πf (rad/s).
    pub omega_rad_s: f64,
    /// String formula (Hz), for a bare span; null otherwise.
    pub string_hz: Option<f64>,
    /// Tensioned-beam formula (Hz), for a bare span with equal ends; null otherwise.
    pub beam_hz: Option<f64>,
    /// Interior nodes (m from the left support).
    pub nodes_m: Vec<f64>,
    /// Antinodes, the largest |w| of each loop (m).
    pub antinodes_m: Vec<f64>,
    /// Loop lengths (m).
    pub loop_lengths_m: Vec<f64>,
    /// Modal mass for the shape scaled to a largest conductor displacement of 1 (kg).
    pub modal_mass_kg: f64,
    /// Estimated relative discretisation error of the frequency.
    pub estimated_relative_error: f64,
    /// Normwise backward error of the computed pair.
    pub residual: f64,
    /// Share of kinetic energy in axial motion (sagged span only; key absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub axial_energy_fraction: Option<f64>,
    /// Each attachment's share of the mode, in model order.
    pub attachments: Vec<ModeDeviceDoc>,
}

/// An attachment's displacement in one mode.
#[derive(Debug, Clone, Serialize)]
pub struct ModeDeviceDoc {
    /// Attachment label.
    pub name: String,
    /// Position (m).
    pub position_m: f64,
    /// Conductor displacement at the device over the largest along the span (signed, –).
    pub relative_amplitude: f64,
    /// Absorber mass displacement over the largest conductor displacement (–); key absent
    /// for a device without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub absorber_relative_amplitude: Option<f64>,
}

/// What the table's header lines say beside the numbers of [`ModesDoc`].
#[derive(Debug, Clone)]
pub struct ModesContext {
    /// The two summary lines of the model ([`super::model_summary`]).
    pub summary: String,
    /// What was asked for.
    pub request: Request,
    /// Upper shift of the certificate (rad²/s²), for "counted below F Hz".
    pub sigma_hi: f64,
    /// `g` (m/s²) of a `[gravity]` model.
    pub gravity_m_s2: Option<f64>,
    /// Bare taut span: the string and beam formulas are shown.
    pub bare: bool,
    /// Attachment names, and whether each has an absorber (CSV columns), in model order.
    pub attachments: Vec<(String, bool)>,
}

impl ModesDoc {
    /// The document of modal table `t` of `model`.
    pub fn new(model: &Model, t: &ModalTable) -> ModesDoc {
        let c = &t.certificate;
        let modes = t
            .rows
            .iter()
            .map(|r| ModeDoc {
                n: r.n,
                frequency_hz: r.frequency_hz,
                omega_rad_s: 2.0 * std::f64::consts::PI * r.frequency_hz,
                string_hz: r.string_hz,
                beam_hz: r.beam_hz,
                nodes_m: r.nodes_m.clone(),
                antinodes_m: r.antinodes_m.clone(),
                loop_lengths_m: r.loop_lengths_m.clone(),
                modal_mass_kg: r.modal_mass_kg,
                estimated_relative_error: r.estimated_error,
                residual: r.residual,
                axial_energy_fraction: r.axial_energy_fraction,
                attachments: r
                    .devices
                    .iter()
                    .map(|d| ModeDeviceDoc {
                        name: d.name.clone(),
                        position_m: d.position_m,
                        relative_amplitude: d.relative_amplitude,
                        absorber_relative_amplitude: d.absorber_relative_amplitude,
                    })
                    .collect(),
            })
            .collect();
        ModesDoc {
            model: model.name.clone(),
            source: model.source.clone(),
            dofs: t.dofs,
            mesh: MeshDoc {
                element: crate::mesh::element_of(model),
                elements: t.mesh.mesh.elements(),
                max_element_length_m: t.mesh.mesh.max_element_length(),
                automatic: !t.mesh.fixed_by_model,
                design_frequency_hz: t.mesh.design_frequency_hz,
                tolerance: t.mesh.tolerance,
                estimated_max_relative_error: t.estimated_error(),
                within_tolerance: t.within_tolerance(),
                estimate_gap: t.estimate_gap,
            },
            solver: SolverDoc {
                method: t.method.as_str(),
                slices: t.slices,
            },
            certificate: CertificateDoc {
                method: "sylvester-inertia",
                certified: t.rows.len() == c.expected()
                    || matches!(t.request, Request::Lowest(n) if t.rows.len() == n),
                band_hz: match t.request {
                    Request::Band { lo_hz, hi_hz } => Some([lo_hz, hi_hz]),
                    Request::Lowest(_) => None,
                },
                modes_below_band: c.below_lo,
                modes_below_top: c.below_hi,
                // λ within a factor 1 ± e puts f within 1 − √(1 − e) ≥ √(1 + e) − 1 of it,
                // formed without cancellation as e / (1 + √(1 − e)), a hair above e/2
                frequency_bracket_relative: c.value_bracket.map(|e| e / (1.0 + (1.0 - e).sqrt())),
                frequency_brackets: c.value_check.map(|v| BracketsDoc {
                    by_residual: v.by_residual,
                    by_count: v.by_count,
                    count_runs: v.count_runs,
                }),
                expected: c.expected(),
                returned: t.rows.len(),
            },
            modes,
            context: ModesContext {
                summary: super::model_summary(model),
                request: t.request,
                sigma_hi: c.sigma_hi,
                gravity_m_s2: model.gravity.as_ref().map(|g| g.g_m_s2),
                bare: model.is_bare() && model.gravity.is_none(),
                attachments: model
                    .attachments
                    .iter()
                    .map(|a| (a.name.clone(), a.absorber.is_some()))
                    .collect(),
            },
        }
    }
}

impl Document for ModesDoc {
    /// The CSV (layout in the module docs).
    fn csv(&self) -> String {
        let mut out = String::from(
            "n,frequency_hz,string_hz,beam_hz,modal_mass_kg,estimated_relative_error,residual",
        );
        for (name, absorber) in &self.context.attachments {
            let name = csv_name(name);
            write!(out, ",{name}_relative_amplitude").unwrap();
            if *absorber {
                write!(out, ",{name}_absorber_relative_amplitude").unwrap();
            }
        }
        let widest = |f: fn(&ModeDoc) -> usize| self.modes.iter().map(f).max().unwrap_or(0);
        let lists: [(&str, usize); 3] = [
            ("node", widest(|m| m.nodes_m.len())),
            ("antinode", widest(|m| m.antinodes_m.len())),
            ("loop", widest(|m| m.loop_lengths_m.len())),
        ];
        for (what, k) in lists {
            for i in 1..=k {
                write!(out, ",{what}_{i}_m").unwrap();
            }
        }
        out.push('\n');
        let o = |v: Option<f64>| v.map_or(String::new(), fmt_full);
        for m in &self.modes {
            write!(
                out,
                "{},{},{},{},{},{},{}",
                m.n,
                fmt_full(m.frequency_hz),
                o(m.string_hz),
                o(m.beam_hz),
                fmt_full(m.modal_mass_kg),
                fmt_full(m.estimated_relative_error),
                fmt_full(m.residual),
            )
            .unwrap();
            for (d, (_, absorber)) in m.attachments.iter().zip(&self.context.attachments) {
                write!(out, ",{}", fmt_full(d.relative_amplitude)).unwrap();
                if *absorber {
                    write!(out, ",{}", o(d.absorber_relative_amplitude)).unwrap();
                }
            }
            for (v, (_, k)) in [&m.nodes_m, &m.antinodes_m, &m.loop_lengths_m]
                .into_iter()
                .zip(lists)
            {
                for i in 0..k {
                    out.push(',');
                    out.push_str(&v.get(i).map_or(String::new(), |&x| fmt_full(x)));
                }
            }
            out.push('\n');
        }
        out
    }

    /// The table for reading.
    fn table(&self) -> String {
        let cx = &self.context;
        let mut out = cx.summary.clone();
        writeln!(
            out,
            "mesh: {} {} elements ({}), h ≤ {} m, {} unknowns; estimated frequency error ≤ {}",
            self.mesh.elements,
            self.mesh.element.label(),
            if self.mesh.automatic {
                "automatic"
            } else {
                "fixed by [mesh]"
            },
            fmt_sig(self.mesh.max_element_length_m, 4),
            self.dofs,
            fmt_sig(self.mesh.estimated_max_relative_error, 2)
        )
        .unwrap();
        if !self.mesh.within_tolerance {
            writeln!(
                out,
                "NOT within the tolerance {:.1e}: the frequencies are certified present, not to that accuracy{}",
                self.mesh.tolerance,
                self.mesh
                    .estimate_gap
                    .map_or(String::new(), |why| format!(" ({why})"))
            )
            .unwrap();
        }
        let cert = &self.certificate;
        let f_of = |s: f64| s.max(0.0).sqrt() / (2.0 * std::f64::consts::PI);
        let what = match cx.request {
            Request::Band { lo_hz, hi_hz } => format!(
                "every mode in {}–{} Hz: {} found = {} counted (modes {}–{})",
                fmt_sig(lo_hz, 6),
                fmt_sig(hi_hz, 6),
                cert.returned,
                cert.expected,
                cert.modes_below_band + 1,
                cert.modes_below_top
            ),
            Request::Lowest(n) => format!(
                "the lowest {n} modes: {} counted below {} Hz, all found",
                cert.modes_below_top,
                fmt_sig(f_of(cx.sigma_hi), 6)
            ),
        };
        writeln!(
            out,
            "solver: {} ({} slice(s)); {what}; certified by Sylvester inertia of K − σM{}",
            self.solver.method,
            self.solver.slices,
            cert.frequency_bracket_relative
                .map_or(String::new(), |e| format!(
                    ", each frequency bracketed to ±{} {}",
                    fmt_sig(e, 1),
                    match cert.frequency_brackets {
                        Some(BracketsDoc { by_count: 0, .. }) =>
                            "by its residual bound".to_string(),
                        Some(BracketsDoc { by_residual: 0, .. }) | None =>
                            "by further counts".to_string(),
                        Some(b) => format!(
                            "({} by residual bounds, {} by further counts)",
                            b.by_residual, b.by_count
                        ),
                    }
                )),
        )
        .unwrap();
        if let Some(g) = cx.gravity_m_s2 {
            writeln!(
                out,
                "gravity: in-plane modes about the sagged static state (g = {} m/s², T = horizontal \
                 tension); `axial` = share of kinetic energy in axial motion",
                fmt_sig(g, 6)
            )
            .unwrap();
        }
        out.push('\n');
        let mut header = format!("{:>5} {:>12}", "n", "f [Hz]");
        if cx.bare {
            write!(
                header,
                " {:>12} {:>12} {:>9}",
                "string [Hz]", "beam [Hz]", "vs beam"
            )
            .unwrap();
        }
        write!(header, " {:>11} {:>6}", "m* [kg]", "loops").unwrap();
        if cx.gravity_m_s2.is_some() {
            write!(header, " {:>7}", "axial").unwrap();
        }
        for (name, _) in &cx.attachments {
            write!(header, " {:>10}", truncate(name, 10)).unwrap();
        }
        write!(header, "  nodes [m]").unwrap();
        writeln!(out, "{header}").unwrap();
        for m in &self.modes {
            // frequencies to a fixed 5 decimals keep the column aligned (f < 1e7 Hz always)
            let mut line = format!("{:>5} {:>12.5}", m.n, m.frequency_hz);
            if cx.bare {
                let f = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.5}"));
                // below 1e-11 the difference is round-off, not discretisation: say so
                let d = m
                    .beam_hz
                    .map_or("–".to_string(), |b| match m.frequency_hz / b - 1.0 {
                        x if x.abs() < 1e-11 => "<1e-11".to_string(),
                        x if x > 0.0 => format!("+{}", fmt_sig(x, 3)),
                        x => fmt_sig(x, 3),
                    });
                write!(
                    line,
                    " {:>12} {:>12} {:>9}",
                    f(m.string_hz),
                    f(m.beam_hz),
                    d
                )
                .unwrap();
            }
            write!(
                line,
                " {:>11} {:>6}",
                fmt_sig(m.modal_mass_kg, 6),
                m.loop_lengths_m.len()
            )
            .unwrap();
            if let Some(a) = m.axial_energy_fraction {
                write!(line, " {:>7}", fmt_sig(a, 4)).unwrap();
            }
            for d in &m.attachments {
                write!(line, " {:>10}", fmt_sig(d.relative_amplitude, 4)).unwrap();
            }
            write!(line, "  {}", short_list(&m.nodes_m, 6)).unwrap();
            writeln!(out, "{}", line.trim_end()).unwrap();
        }
        if !cx.attachments.is_empty() {
            writeln!(
                out,
                "\ndevice columns: conductor displacement at the device / largest along the span"
            )
            .unwrap();
        }
        out
    }
}

/// The first `keep` positions of `v` to the millimetre, then how many there are in all.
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

/// The modal table as JSON (the contract's `modes` document).
pub fn modes_json(model: &Model, t: &ModalTable) -> serde_json::Value {
    serde_json::to_value(ModesDoc::new(model, t)).expect("result documents hold plain data")
}

/// Writes [`modes_json`] pretty-printed, with a final newline, row by row: the same bytes as
/// `serde_json::to_string_pretty` of it, without holding the text (for a long span's
/// thousands of modes, hundreds of MB) in memory.
pub fn write_modes_json(
    w: &mut dyn std::io::Write,
    model: &Model,
    t: &ModalTable,
) -> std::io::Result<()> {
    use serde::ser::{SerializeMap, Serializer};
    // each row through a Value, as the whole document would be: keys in the same order
    struct Rows<'a>(&'a [ModeDoc]);
    impl Serialize for Rows<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            s.collect_seq(
                self.0
                    .iter()
                    .map(|m| serde_json::to_value(m).expect("result documents hold plain data")),
            )
        }
    }
    struct Doc<'a>(&'a serde_json::Map<String, serde_json::Value>, Rows<'a>);
    impl Serialize for Doc<'_> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            let mut map = s.serialize_map(Some(self.0.len()))?;
            for (k, v) in self.0 {
                if k == "modes" {
                    map.serialize_entry(k, &self.1)?;
                } else {
                    map.serialize_entry(k, v)?;
                }
            }
            map.end()
        }
    }
    let mut doc = ModesDoc::new(model, t);
    let rows = std::mem::take(&mut doc.modes);
    let head = serde_json::to_value(&doc).expect("result documents hold plain data");
    let head = head.as_object().expect("the document is an object");
    serde_json::to_writer_pretty(&mut *w, &Doc(head, Rows(&rows)))?;
    w.write_all(b"\n")
}

/// The modal table as CSV (layout in the module docs).
pub fn modes_csv(model: &Model, t: &ModalTable) -> String {
    ModesDoc::new(model, t).csv()
}

/// The modal table for reading.
pub fn modes_table(model: &Model, t: &ModalTable) -> String {
    ModesDoc::new(model, t).table()
}
