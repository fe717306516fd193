//! `spanfe harmonic` and `spanfe sweep`: the steady state at one frequency
//! ([`HarmonicDoc`]) and the frequency response over a grid ([`SweepDoc`]), each written as
//! a table, a CSV or JSON from its one document.
//!
//! CSV layouts: `harmonic` has one row per station and then one per attachment, told apart
//! by the `kind` column (`station` | `attachment`), columns `kind, name, x_m, amplitude_m,
//! phase_rad, rms_displacement_m, rms_acceleration_m_s2, absorber_amplitude_m,
//! absorber_phase_rad, absorber_power_w` (the absorber cells empty where there is none).
//! `sweep` has one row per frequency: `frequency_hz`, then per probe
//! `probe_X_amplitude_m, probe_X_phase_rad`, per attachment `NAME_amplitude_m` (and
//! `NAME_absorber_amplitude_m, NAME_absorber_power_w` with an absorber), then
//! `input_power_w`.

use super::{csv_name, fmt_full, fmt_sig, truncate, Document};
use crate::fe::System;
use crate::harmonic::{ConductorDamping, Harmonic, Response, Sweep};
use crate::mesh::MeshChoice;
use crate::model::Model;
use serde::Serialize;
use std::f64::consts::SQRT_2;
use std::fmt::Write as _;

const CONVENTION: &str = "forces act as amplitude · sin(2π f t); the response is \
     w(t) = amplitude_m · sin(2π f t + phase_rad): peak amplitudes (m), phases relative to the forces (rad)";

/// The conductor's damping as applied by the harmonic solver.
#[derive(Debug, Clone, Serialize)]
pub struct DampingDoc {
    /// One line saying what damping acts.
    pub description: String,
    /// Whether the model has a `[damping]` table.
    pub given: bool,
    /// Viscous modal ratio ζ (–).
    pub modal_ratio: f64,
    /// How the modal ratio enters the dynamic matrix.
    pub modal_ratio_method: &'static str,
    /// Rayleigh mass coefficient α (1/s).
    pub rayleigh_alpha_per_s: f64,
    /// Rayleigh stiffness coefficient β (s).
    pub rayleigh_beta_s: f64,
    /// Hysteretic loss factor η (–).
    pub loss_factor: f64,
    /// What the loss factor multiplies.
    pub loss_factor_on: &'static str,
    /// Absorber dashpots always act.
    pub absorber_dashpots: bool,
}

impl DampingDoc {
    fn new(d: &ConductorDamping) -> DampingDoc {
        DampingDoc {
            description: d.describe(),
            given: d.given,
            modal_ratio: d.modal_ratio,
            modal_ratio_method: "equivalent viscous C = ζ(K_c/ω + ωM_c): exact at each resonance, within ζ of viscous modal damping elsewhere",
            rayleigh_alpha_per_s: d.rayleigh_alpha_per_s,
            rayleigh_beta_s: d.rayleigh_beta_s,
            loss_factor: d.loss_factor,
            loss_factor_on: "bending stiffness",
            absorber_dashpots: true,
        }
    }
}

/// The mesh of a harmonic job.
#[derive(Debug, Clone, Serialize)]
pub struct MeshDoc {
    /// The element of the taut span, as `[mesh] element` names it (`cubic`, `quintic`).
    pub element: crate::element::Kind,
    /// Number of elements.
    pub elements: usize,
    /// Unknowns of the system.
    pub dofs: usize,
    /// Longest element (m).
    pub max_element_length_m: f64,
    /// Frequency the mesh was designed for (Hz).
    pub design_frequency_hz: f64,
    /// Whether the mesh was chosen by the error model.
    pub automatic: bool,
}

impl MeshDoc {
    fn new(choice: &MeshChoice, sys: &System) -> MeshDoc {
        MeshDoc {
            element: sys.dofs.element,
            elements: choice.mesh.elements(),
            dofs: sys.len(),
            max_element_length_m: choice.mesh.max_element_length(),
            design_frequency_hz: choice.design_frequency_hz,
            automatic: !choice.fixed_by_model,
        }
    }
}

/// A harmonic force of the model.
#[derive(Debug, Clone, Serialize)]
pub struct ForceDoc {
    /// Position (m).
    pub position_m: f64,
    /// Peak amplitude (N).
    pub amplitude_n: f64,
}

fn forces(model: &Model) -> Vec<ForceDoc> {
    model
        .forces
        .iter()
        .map(|f| ForceDoc {
            position_m: f.position_m,
            amplitude_n: f.amplitude_n,
        })
        .collect()
}

fn notes(model: &Model) -> Vec<String> {
    let mut n = Vec::new();
    if model.gravity.is_some() {
        n.push("[gravity]: the response is the in-plane motion about the sagged static state (tangent stiffness)".into());
    }
    n
}

/// What the table's header says beside the numbers (not in the JSON).
#[derive(Debug, Clone)]
pub struct HeaderContext {
    /// The model's two summary lines.
    pub summary: String,
    /// Number of Stockbridge dampers (their power is shown when there are any).
    pub stockbridges: usize,
}

fn header(
    out: &mut String,
    cx: &HeaderContext,
    mesh: &MeshDoc,
    damping: &DampingDoc,
    forces: &[ForceDoc],
    notes: &[String],
) {
    out.push_str(&cx.summary);
    writeln!(
        out,
        "mesh: {} {} elements ({}), {} unknowns, designed for {} Hz",
        mesh.elements,
        mesh.element.label(),
        if mesh.automatic {
            "automatic"
        } else {
            "fixed by [mesh]"
        },
        mesh.dofs,
        fmt_sig(mesh.design_frequency_hz, 7)
    )
    .unwrap();
    writeln!(out, "damping: {}", damping.description).unwrap();
    let forces: Vec<String> = forces
        .iter()
        .map(|f| {
            format!(
                "{} N at {} m",
                fmt_sig(f.amplitude_n, 6),
                fmt_sig(f.position_m, 6)
            )
        })
        .collect();
    writeln!(out, "forces: {}", forces.join(", ")).unwrap();
    for n in notes {
        writeln!(out, "note: {n}").unwrap();
    }
}

/// The response of an attachment at one frequency.
#[derive(Debug, Clone, Serialize)]
pub struct HarmonicAttachmentDoc {
    /// Attachment label.
    pub name: String,
    /// Position (m).
    pub position_m: f64,
    /// Conductor peak amplitude under the device (m).
    pub amplitude_m: f64,
    /// Its phase relative to the forces (rad).
    pub phase_rad: f64,
    /// RMS displacement (m).
    pub rms_displacement_m: f64,
    /// RMS acceleration (m/s²).
    pub rms_acceleration_m_s2: f64,
    /// Absorber mass peak amplitude (m); key absent without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub absorber_amplitude_m: Option<f64>,
    /// Absorber mass phase (rad); key absent without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub absorber_phase_rad: Option<f64>,
    /// Mean power into the absorber's dashpot (W; 0 without one).
    pub absorber_power_w: f64,
}

/// The steady state at one frequency: what `spanfe harmonic` reports.
#[derive(Debug, Clone, Serialize)]
pub struct HarmonicDoc {
    /// The model's name.
    pub model: String,
    /// The model file.
    pub source: String,
    /// Forcing frequency (Hz).
    pub frequency_hz: f64,
    /// Angular frequency (rad/s).
    pub omega_rad_s: f64,
    /// Stations along the span (m).
    pub x_m: Vec<f64>,
    /// Peak amplitude at each station (m).
    pub amplitude_m: Vec<f64>,
    /// Phase at each station (rad).
    pub phase_rad: Vec<f64>,
    /// RMS displacement at each station (m).
    pub rms_displacement_m: Vec<f64>,
    /// RMS acceleration at each station (m/s²).
    pub rms_acceleration_m_s2: Vec<f64>,
    /// Each attachment's response, in model order.
    pub attachments: Vec<HarmonicAttachmentDoc>,
    /// The model's forces.
    pub forces: Vec<ForceDoc>,
    /// Mean power put in by the forces (W).
    pub input_power_w: f64,
    /// Mean power dissipated in the conductor (W).
    pub conductor_power_w: f64,
    /// Mean power into all absorbers (W).
    pub absorber_power_total_w: f64,
    /// Mean power into the Stockbridge dampers (W).
    pub stockbridge_power_w: f64,
    /// All dissipated power (W).
    pub dissipated_power_w: f64,
    /// The damping applied.
    pub damping: DampingDoc,
    /// The mesh.
    pub mesh: MeshDoc,
    /// Sign and phase convention.
    pub convention: &'static str,
    /// Notes on how the response was computed.
    pub notes: Vec<String>,
    /// The table's header context (not in the JSON).
    #[serde(skip)]
    pub context: HeaderContext,
}

impl HarmonicDoc {
    /// The document of response `r` of `model`, solved by `h` on `sys`.
    pub fn new(
        model: &Model,
        choice: &MeshChoice,
        sys: &System,
        h: &Harmonic<'_>,
        r: &Response,
    ) -> HarmonicDoc {
        let w2 = r.omega().powi(2);
        let attachments = r
            .attachments
            .iter()
            .map(|a| HarmonicAttachmentDoc {
                name: a.name.clone(),
                position_m: a.position_m,
                amplitude_m: a.conductor.abs(),
                phase_rad: a.conductor.arg(),
                rms_displacement_m: a.conductor.abs() / SQRT_2,
                rms_acceleration_m_s2: w2 * a.conductor.abs() / SQRT_2,
                absorber_amplitude_m: a.absorber.map(|y| y.abs()),
                absorber_phase_rad: a.absorber.map(|y| y.arg()),
                absorber_power_w: a.absorber_power_w.unwrap_or(0.0),
            })
            .collect();
        HarmonicDoc {
            model: model.name.clone(),
            source: model.source.clone(),
            frequency_hz: r.frequency_hz,
            omega_rad_s: r.omega(),
            x_m: r.stations_m.clone(),
            amplitude_m: r.amplitude_m(),
            phase_rad: r.phase_rad(),
            rms_displacement_m: r.rms_displacement_m(),
            rms_acceleration_m_s2: r.rms_acceleration_m_s2(),
            attachments,
            forces: forces(model),
            input_power_w: r.input_power_w,
            conductor_power_w: r.conductor_power_w,
            absorber_power_total_w: r.absorber_power_w(),
            stockbridge_power_w: r.stockbridge_power_w,
            dissipated_power_w: r.dissipated_power_w(),
            damping: DampingDoc::new(h.damping()),
            mesh: MeshDoc::new(choice, sys),
            convention: CONVENTION,
            notes: notes(model),
            context: HeaderContext {
                summary: super::model_summary(model),
                stockbridges: model.stockbridges.len(),
            },
        }
    }
}

impl Document for HarmonicDoc {
    /// The CSV (layout in the module docs).
    fn csv(&self) -> String {
        let mut out = String::from(
            "kind,name,x_m,amplitude_m,phase_rad,rms_displacement_m,rms_acceleration_m_s2,absorber_amplitude_m,absorber_phase_rad,absorber_power_w\n",
        );
        for i in 0..self.x_m.len() {
            writeln!(
                out,
                "station,,{},{},{},{},{},,,",
                fmt_full(self.x_m[i]),
                fmt_full(self.amplitude_m[i]),
                fmt_full(self.phase_rad[i]),
                fmt_full(self.rms_displacement_m[i]),
                fmt_full(self.rms_acceleration_m_s2[i])
            )
            .unwrap();
        }
        for a in &self.attachments {
            write!(
                out,
                "attachment,{},{},{},{},{},{}",
                csv_name(&a.name),
                fmt_full(a.position_m),
                fmt_full(a.amplitude_m),
                fmt_full(a.phase_rad),
                fmt_full(a.rms_displacement_m),
                fmt_full(a.rms_acceleration_m_s2)
            )
            .unwrap();
            match (a.absorber_amplitude_m, a.absorber_phase_rad) {
                (Some(y), Some(p)) => writeln!(
                    out,
                    ",{},{},{}",
                    fmt_full(y),
                    fmt_full(p),
                    fmt_full(a.absorber_power_w)
                ),
                _ => writeln!(out, ",,,"),
            }
            .unwrap();
        }
        out
    }

    /// The table for reading.
    fn table(&self) -> String {
        let mut out = String::new();
        header(
            &mut out,
            &self.context,
            &self.mesh,
            &self.damping,
            &self.forces,
            &self.notes,
        );
        write!(
            out,
            "steady state at {} Hz: input {} W = conductor {} W + absorbers {} W",
            fmt_sig(self.frequency_hz, 7),
            fmt_sig(self.input_power_w, 7),
            fmt_sig(self.conductor_power_w, 7),
            fmt_sig(self.absorber_power_total_w, 7)
        )
        .unwrap();
        if self.context.stockbridges > 0 {
            write!(
                out,
                " + Stockbridge dampers {} W",
                fmt_sig(self.stockbridge_power_w, 7)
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
        for i in 0..self.x_m.len() {
            writeln!(
                out,
                "{:>10.4} {:>14} {:>10.2} {:>14} {:>14}",
                self.x_m[i],
                fmt_sig(self.amplitude_m[i], 7),
                self.phase_rad[i].to_degrees(),
                fmt_sig(self.rms_displacement_m[i], 7),
                fmt_sig(self.rms_acceleration_m_s2[i], 7)
            )
            .unwrap();
        }
        if !self.attachments.is_empty() {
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
            for a in &self.attachments {
                let (ya, yp, p) = match (a.absorber_amplitude_m, a.absorber_phase_rad) {
                    (Some(y), Some(p)) => (
                        fmt_sig(y, 7),
                        format!("{:.2}", p.to_degrees()),
                        fmt_sig(a.absorber_power_w, 7),
                    ),
                    _ => ("–".into(), "–".into(), "–".into()),
                };
                writeln!(
                    out,
                    "{:<16} {:>10.4} {:>14} {:>10.2} {:>16} {:>10} {:>14}",
                    truncate(&a.name, 16),
                    a.position_m,
                    fmt_sig(a.amplitude_m, 7),
                    a.phase_rad.to_degrees(),
                    ya,
                    yp,
                    p
                )
                .unwrap();
            }
        }
        out
    }
}

/// The response at one probe over the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct ProbeDoc {
    /// Probe position (m).
    pub position_m: f64,
    /// Peak amplitude at each frequency (m).
    pub amplitude_m: Vec<f64>,
    /// Phase at each frequency (rad).
    pub phase_rad: Vec<f64>,
}

/// An attachment's response over the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct SweepAttachmentDoc {
    /// Attachment label.
    pub name: String,
    /// Position (m).
    pub position_m: f64,
    /// Conductor peak amplitude under the device at each frequency (m).
    pub amplitude_m: Vec<f64>,
    /// Its phase (rad).
    pub phase_rad: Vec<f64>,
    /// Absorber mass peak amplitude (m); key absent without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub absorber_amplitude_m: Option<Vec<f64>>,
    /// Absorber mass phase (rad); key absent without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub absorber_phase_rad: Option<Vec<f64>>,
    /// Mean power into the absorber's dashpot at each frequency (W; 0 without one).
    pub absorber_power_w: Vec<f64>,
}

/// The frequency response over a grid: what `spanfe sweep` reports.
#[derive(Debug, Clone, Serialize)]
pub struct SweepDoc {
    /// The model's name.
    pub model: String,
    /// The model file.
    pub source: String,
    /// The frequency grid (Hz).
    pub frequencies_hz: Vec<f64>,
    /// Each probe's response.
    pub probes: Vec<ProbeDoc>,
    /// Each attachment's response, in model order.
    pub attachments: Vec<SweepAttachmentDoc>,
    /// Mean power put in by the forces at each frequency (W).
    pub input_power_w: Vec<f64>,
    /// The model's forces.
    pub forces: Vec<ForceDoc>,
    /// The damping applied.
    pub damping: DampingDoc,
    /// The mesh.
    pub mesh: MeshDoc,
    /// Sign and phase convention.
    pub convention: &'static str,
    /// Notes on how the response was computed.
    pub notes: Vec<String>,
    /// The table's header context (not in the JSON).
    #[serde(skip)]
    pub context: HeaderContext,
}

impl SweepDoc {
    /// The document of sweep `s` of `model`, solved by `h` on `sys`.
    pub fn new(
        model: &Model,
        choice: &MeshChoice,
        sys: &System,
        h: &Harmonic<'_>,
        s: &Sweep,
    ) -> SweepDoc {
        let column = |f: &dyn Fn(&crate::harmonic::SweepPoint) -> f64| -> Vec<f64> {
            s.points.iter().map(f).collect()
        };
        let probes = s
            .probes_m
            .iter()
            .enumerate()
            .map(|(i, &x)| ProbeDoc {
                position_m: x,
                amplitude_m: column(&|p| p.probes[i].abs()),
                phase_rad: column(&|p| p.probes[i].arg()),
            })
            .collect();
        let attachments = model
            .attachments
            .iter()
            .enumerate()
            .map(|(i, a)| {
                let absorber = a.absorber.is_some();
                SweepAttachmentDoc {
                    name: a.name.clone(),
                    position_m: a.position_m,
                    amplitude_m: column(&|p| p.attachments[i].abs()),
                    phase_rad: column(&|p| p.attachments[i].arg()),
                    absorber_amplitude_m: absorber
                        .then(|| column(&|p| p.absorbers[i].map_or(0.0, |y| y.abs()))),
                    absorber_phase_rad: absorber
                        .then(|| column(&|p| p.absorbers[i].map_or(0.0, |y| y.arg()))),
                    absorber_power_w: column(&|p| p.absorber_power_w[i].unwrap_or(0.0)),
                }
            })
            .collect();
        SweepDoc {
            model: model.name.clone(),
            source: model.source.clone(),
            frequencies_hz: column(&|p| p.frequency_hz),
            probes,
            attachments,
            input_power_w: column(&|p| p.input_power_w),
            forces: forces(model),
            damping: DampingDoc::new(h.damping()),
            mesh: MeshDoc::new(choice, sys),
            convention: CONVENTION,
            notes: notes(model),
            context: HeaderContext {
                summary: super::model_summary(model),
                stockbridges: model.stockbridges.len(),
            },
        }
    }
}

impl Document for SweepDoc {
    /// The CSV (layout in the module docs).
    fn csv(&self) -> String {
        let mut out = String::from("frequency_hz");
        for p in &self.probes {
            let x = p.position_m;
            write!(out, ",probe_{x}_amplitude_m,probe_{x}_phase_rad").unwrap();
        }
        for a in &self.attachments {
            let n = csv_name(&a.name);
            write!(out, ",{n}_amplitude_m").unwrap();
            if a.absorber_amplitude_m.is_some() {
                write!(out, ",{n}_absorber_amplitude_m,{n}_absorber_power_w").unwrap();
            }
        }
        out.push_str(",input_power_w\n");
        for (k, f) in self.frequencies_hz.iter().enumerate() {
            out.push_str(&fmt_full(*f));
            for p in &self.probes {
                write!(
                    out,
                    ",{},{}",
                    fmt_full(p.amplitude_m[k]),
                    fmt_full(p.phase_rad[k])
                )
                .unwrap();
            }
            for a in &self.attachments {
                write!(out, ",{}", fmt_full(a.amplitude_m[k])).unwrap();
                if let Some(y) = &a.absorber_amplitude_m {
                    write!(
                        out,
                        ",{},{}",
                        fmt_full(y[k]),
                        fmt_full(a.absorber_power_w[k])
                    )
                    .unwrap();
                }
            }
            writeln!(out, ",{}", fmt_full(self.input_power_w[k])).unwrap();
        }
        out
    }

    /// The table for reading.
    fn table(&self) -> String {
        let mut out = String::new();
        header(
            &mut out,
            &self.context,
            &self.mesh,
            &self.damping,
            &self.forces,
            &self.notes,
        );
        writeln!(
            out,
            "frequency response, {} frequencies: peak conductor amplitude at each probe, power into the span\n",
            self.frequencies_hz.len()
        )
        .unwrap();
        let mut head = format!("{:>12}", "f [Hz]");
        for p in &self.probes {
            write!(head, " {:>14}", format!("|w|@{} m", p.position_m)).unwrap();
        }
        let absorbers: Vec<&SweepAttachmentDoc> = self
            .attachments
            .iter()
            .filter(|a| a.absorber_amplitude_m.is_some())
            .collect();
        for a in &absorbers {
            write!(head, " {:>14}", format!("P {} [W]", truncate(&a.name, 9))).unwrap();
        }
        write!(head, " {:>14}", "P in [W]").unwrap();
        writeln!(out, "{head}").unwrap();
        for (k, f) in self.frequencies_hz.iter().enumerate() {
            let mut line = format!("{f:>12.4}");
            for p in &self.probes {
                write!(line, " {:>14}", fmt_sig(p.amplitude_m[k], 7)).unwrap();
            }
            for a in &absorbers {
                write!(line, " {:>14}", fmt_sig(a.absorber_power_w[k], 7)).unwrap();
            }
            write!(line, " {:>14}", fmt_sig(self.input_power_w[k], 7)).unwrap();
            writeln!(out, "{line}").unwrap();
        }
        out
    }
}
