//! `spanfe transient`: the time response from rest as one document ([`TransientDoc`]),
//! written as a table, a CSV or JSON.
//!
//! CSV layout: one row per recorded step; `t_s`, then per probe `w_X_m, v_X_m_s, a_X_m_s2`,
//! per device `NAME_x_m` (a moving one), `NAME_w_m` and `NAME_stroke_m` (with an absorber),
//! then `kinetic_j, strain_j, input_work_j, dissipated_j, residual_j`.

use super::{csv_name, fmt_full, fmt_sig, Document};
use crate::model::Model;
use crate::transient::{RobotUpdate, Run, Scheme, Transient};
use serde::Serialize;
use std::fmt::Write as _;

const CONVENTION: &str = "forces act as amplitude · sin(2π f t) from t = 0, the span at rest; \
     amplitude_m and phase_rad are the fundamental over the RMS window, w ≈ amplitude_m · sin(2π f t + phase_rad); \
     absorber_stroke_m = y − w (absorber mass minus the conductor under it)";

/// The time-stepping scheme and its parameters.
#[derive(Debug, Clone, Serialize)]
pub struct SchemeDoc {
    /// `newmark` or `generalized-alpha`.
    pub name: &'static str,
    /// Spectral radius at infinite frequency (generalized-α only; key absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rho_inf: Option<f64>,
    /// α_m (–).
    pub alpha_m: f64,
    /// α_f (–).
    pub alpha_f: f64,
    /// β (–).
    pub beta: f64,
    /// γ (–).
    pub gamma: f64,
}

/// The history and steady state at one probe.
#[derive(Debug, Clone, Serialize)]
pub struct TransientProbeDoc<'a> {
    /// Position (m).
    pub position_m: f64,
    /// w at each recorded step (m).
    pub displacement_m: &'a [f64],
    /// ẇ (m/s).
    pub velocity_m_s: &'a [f64],
    /// ẅ (m/s²).
    pub acceleration_m_s2: &'a [f64],
    /// RMS over the window (m).
    pub rms_displacement_m: f64,
    /// Amplitude of the fundamental over the window (m).
    pub amplitude_m: f64,
    /// Its phase (rad).
    pub phase_rad: f64,
}

/// A device's position: a history for a moving one, one number for a fixed one (m).
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum DevicePosition<'a> {
    /// At each recorded step.
    Moving(&'a [f64]),
    /// Fixed.
    Fixed(f64),
}

/// A device's history.
#[derive(Debug, Clone, Serialize)]
pub struct TransientDeviceDoc<'a> {
    /// Attachment label.
    pub name: &'a str,
    /// Whether it moves.
    pub moving: bool,
    /// Where it is (m).
    pub position_m: DevicePosition<'a>,
    /// Conductor displacement under it (m).
    pub conductor_m: &'a [f64],
    /// Absorber stroke y − w (m); key absent without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub absorber_stroke_m: Option<&'a [f64]>,
    /// RMS stroke over the window (m); key absent without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rms_stroke_m: Option<Option<f64>>,
    /// Peak stroke over the window (m); key absent without an absorber.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_stroke_m: Option<Option<f64>>,
}

/// The energy balance at the last recorded step.
#[derive(Debug, Clone, Serialize)]
pub struct FinalEnergyDoc {
    /// Work of the forces (J).
    pub input_work_j: f64,
    /// Energy dissipated (J).
    pub dissipated_j: f64,
    /// Kinetic plus strain energy (J).
    pub stored_j: f64,
    /// Input − dissipated − stored (J).
    pub residual_j: f64,
}

/// The energy balance over the run.
#[derive(Debug, Clone, Serialize)]
pub struct EnergyDoc<'a> {
    /// Kinetic energy at each recorded step (J).
    pub kinetic_j: &'a [f64],
    /// Strain energy (J).
    pub strain_j: &'a [f64],
    /// Work of the forces (J).
    pub input_work_j: &'a [f64],
    /// Energy dissipated (J).
    pub dissipated_j: &'a [f64],
    /// Input − dissipated − stored (J).
    pub residual_j: Vec<f64>,
    /// At the last step.
    #[serde(rename = "final")]
    pub last: FinalEnergyDoc,
}

/// The RMS and fundamental profile along the span over the window.
#[derive(Debug, Clone, Serialize)]
pub struct RmsProfileDoc<'a> {
    /// Stations (m).
    pub x_m: &'a [f64],
    /// RMS displacement (m).
    pub rms_m: &'a [f64],
    /// Fundamental amplitude (m).
    pub amplitude_m: Vec<f64>,
    /// Fundamental phase (rad).
    pub phase_rad: Vec<f64>,
    /// The frequency of the fundamental (Hz).
    pub frequency_hz: f64,
    /// Periods in the window.
    pub periods: f64,
    /// The window [start, end] (s).
    pub window_s: [f64; 2],
}

/// The damping of the time response.
#[derive(Debug, Clone, Serialize)]
pub struct TransientDampingDoc {
    /// One line saying what damping acts.
    pub description: String,
    /// Viscous modal ratio ζ (–).
    pub modal_ratio: f64,
    /// The band the Rayleigh pair is fitted over (Hz); null when fitted at one frequency.
    pub fit_hz: Option<[f64; 2]>,
    /// Rayleigh α (1/s).
    pub rayleigh_alpha_per_s: f64,
    /// Rayleigh β (s).
    pub rayleigh_beta_s: f64,
    /// Hysteresis as a stiffness-proportional coefficient (s).
    pub loss_coefficient_s: f64,
    /// The damping ratio at the forcing frequency (–).
    pub ratio_at_forcing: f64,
}

/// The mesh of the time response.
#[derive(Debug, Clone, Serialize)]
pub struct TransientMeshDoc {
    /// The element of the taut span, as `[mesh] element` names it (`cubic`, `quintic`).
    pub element: crate::element::Kind,
    /// Elements.
    pub elements: usize,
    /// Unknowns.
    pub dofs: usize,
    /// Longest element (m).
    pub max_element_length_m: f64,
    /// Target relative error of the automatic mesh; null when fixed.
    pub tolerance: Option<f64>,
    /// Frequency the mesh was designed for (Hz).
    pub design_frequency_hz: f64,
}

/// The time response: what `spanfe transient` reports in every format.
#[derive(Debug, Clone, Serialize)]
pub struct TransientDoc<'a> {
    /// The model's name.
    pub model: &'a str,
    /// The model file.
    pub source: &'a str,
    /// The scheme.
    pub scheme: SchemeDoc,
    /// Time step (s).
    pub dt_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// steps · dt (s).
    pub duration_s: f64,
    /// Every how many steps a record is kept.
    pub every: usize,
    /// Frequency the step and mesh were designed for (Hz).
    pub design_frequency_hz: f64,
    /// Steps per period of the forcing.
    pub steps_per_forcing_period: f64,
    /// Relative period error of the scheme at the forcing frequency (–).
    pub period_error_at_forcing: Option<f64>,
    /// Numerical damping ratio of the scheme there (–).
    pub numerical_damping_at_forcing: Option<f64>,
    /// Recorded times (s).
    pub time_s: &'a [f64],
    /// Each probe.
    pub probes: Vec<TransientProbeDoc<'a>>,
    /// Each device.
    pub attachments: Vec<TransientDeviceDoc<'a>>,
    /// The energy balance.
    pub energy: EnergyDoc<'a>,
    /// The profile along the span.
    pub rms_profile: RmsProfileDoc<'a>,
    /// The damping.
    pub damping: TransientDampingDoc,
    /// The mesh.
    pub mesh: TransientMeshDoc,
    /// `woodbury` or `refactor`.
    pub robot_update: &'static str,
    /// Element changes of moving devices.
    pub element_changes: usize,
    /// Warnings raised by the run.
    pub warnings: &'a [String],
    /// Sign and phase convention.
    pub convention: &'static str,
    /// The two summary lines of the model for the table ([`super::model_summary`]; not in
    /// the JSON).
    #[serde(skip)]
    pub summary: String,
}

impl<'a> TransientDoc<'a> {
    /// The document of `run` of `job` on `model`.
    pub fn new(model: &'a Model, job: &Transient, run: &'a Run, warnings: &'a [String]) -> Self {
        let plan = job.plan();
        let f = plan.rms_frequency_hz;
        let (period_error, numerical_damping) = accuracy_at(job, f);
        let s = job.scheme();
        let p = s.parameters();
        let scheme = SchemeDoc {
            name: s.name(),
            rho_inf: match s {
                Scheme::GeneralizedAlpha { rho_inf } => Some(rho_inf),
                _ => None,
            },
            alpha_m: p.alpha_m,
            alpha_f: p.alpha_f,
            beta: p.beta,
            gamma: p.gamma,
        };
        let probes = run
            .probes
            .iter()
            .map(|p| TransientProbeDoc {
                position_m: p.position_m,
                displacement_m: &p.displacement_m,
                velocity_m_s: &p.velocity_m_s,
                acceleration_m_s2: &p.acceleration_m_s2,
                rms_displacement_m: p.rms_m,
                amplitude_m: p.fundamental_m.abs(),
                phase_rad: p.fundamental_m.arg(),
            })
            .collect();
        let attachments = run
            .devices
            .iter()
            .map(|d| {
                let stroke = d.stroke_m.is_some();
                TransientDeviceDoc {
                    name: &d.name,
                    moving: d.moving,
                    position_m: if d.moving {
                        DevicePosition::Moving(&d.position_m)
                    } else {
                        DevicePosition::Fixed(d.position_m.first().copied().unwrap_or(0.0))
                    },
                    conductor_m: &d.conductor_m,
                    absorber_stroke_m: d.stroke_m.as_deref(),
                    rms_stroke_m: stroke.then_some(d.rms_stroke_m),
                    peak_stroke_m: stroke.then_some(d.peak_stroke_m),
                }
            })
            .collect();
        let e = &run.energy;
        let residual = e.residual_j();
        let last = e.kinetic_j.len() - 1;
        let d = job.damping();
        let sys = job.system();
        TransientDoc {
            model: &model.name,
            source: &model.source,
            scheme,
            dt_s: run.dt_s,
            steps: run.steps,
            duration_s: run.steps as f64 * run.dt_s,
            every: plan.every,
            design_frequency_hz: plan.design_frequency_hz,
            steps_per_forcing_period: plan.steps_per_period(f),
            period_error_at_forcing: period_error,
            numerical_damping_at_forcing: numerical_damping,
            time_s: &run.time_s,
            probes,
            attachments,
            energy: EnergyDoc {
                kinetic_j: &e.kinetic_j,
                strain_j: &e.strain_j,
                input_work_j: &e.input_work_j,
                dissipated_j: &e.dissipated_j,
                last: FinalEnergyDoc {
                    input_work_j: e.input_work_j[last],
                    dissipated_j: e.dissipated_j[last],
                    stored_j: e.kinetic_j[last] + e.strain_j[last],
                    residual_j: residual[last],
                },
                residual_j: residual,
            },
            rms_profile: RmsProfileDoc {
                x_m: &run.profile.x_m,
                rms_m: &run.profile.rms_m,
                amplitude_m: run.profile.fundamental_m.iter().map(|w| w.abs()).collect(),
                phase_rad: run.profile.fundamental_m.iter().map(|w| w.arg()).collect(),
                frequency_hz: f,
                periods: (plan.window_steps as f64 * plan.dt_s * f).round(),
                window_s: [run.profile.window_s.0, run.profile.window_s.1],
            },
            damping: TransientDampingDoc {
                description: d.describe(),
                modal_ratio: d.conductor.modal_ratio,
                fit_hz: d.fit_hz.map(|(a, b)| [a, b]),
                rayleigh_alpha_per_s: d.alpha_per_s,
                rayleigh_beta_s: d.beta_s,
                loss_coefficient_s: d.loss_coefficient_s,
                ratio_at_forcing: d.ratio_at(f),
            },
            mesh: TransientMeshDoc {
                element: sys.dofs.element,
                elements: sys.mesh.elements(),
                dofs: sys.len(),
                max_element_length_m: sys.mesh.max_element_length(),
                tolerance: job.mesh_tolerance(),
                design_frequency_hz: plan.design_frequency_hz,
            },
            robot_update: match job.robot_update() {
                RobotUpdate::Woodbury => "woodbury",
                RobotUpdate::Refactor => "refactor",
            },
            element_changes: run.element_changes,
            warnings,
            convention: CONVENTION,
            summary: super::model_summary(model),
        }
    }
}

/// Relative period error and numerical damping ratio of the scheme at `f_hz`.
fn accuracy_at(job: &Transient, f_hz: f64) -> (Option<f64>, Option<f64>) {
    let sp = job
        .scheme()
        .spectral(2.0 * std::f64::consts::PI * f_hz * job.plan().dt_s);
    (sp.period_ratio.map(|r| r - 1.0), sp.damping_ratio)
}

impl Document for TransientDoc<'_> {
    /// The CSV (layout in the module docs).
    fn csv(&self) -> String {
        let mut out = String::from("t_s");
        for p in &self.probes {
            let x = p.position_m;
            write!(out, ",w_{x}_m,v_{x}_m_s,a_{x}_m_s2").unwrap();
        }
        for d in &self.attachments {
            let n = csv_name(d.name);
            if d.moving {
                write!(out, ",{n}_x_m").unwrap();
            }
            write!(out, ",{n}_w_m").unwrap();
            if d.absorber_stroke_m.is_some() {
                write!(out, ",{n}_stroke_m").unwrap();
            }
        }
        out.push_str(",kinetic_j,strain_j,input_work_j,dissipated_j,residual_j\n");
        let e = &self.energy;
        for (k, t) in self.time_s.iter().enumerate() {
            out.push_str(&fmt_full(*t));
            for p in &self.probes {
                for v in [
                    p.displacement_m[k],
                    p.velocity_m_s[k],
                    p.acceleration_m_s2[k],
                ] {
                    write!(out, ",{}", fmt_full(v)).unwrap();
                }
            }
            for d in &self.attachments {
                if let DevicePosition::Moving(x) = d.position_m {
                    write!(out, ",{}", fmt_full(x[k])).unwrap();
                }
                write!(out, ",{}", fmt_full(d.conductor_m[k])).unwrap();
                if let Some(s) = d.absorber_stroke_m {
                    write!(out, ",{}", fmt_full(s[k])).unwrap();
                }
            }
            for v in [
                e.kinetic_j[k],
                e.strain_j[k],
                e.input_work_j[k],
                e.dissipated_j[k],
                e.residual_j[k],
            ] {
                write!(out, ",{}", fmt_full(v)).unwrap();
            }
            out.push('\n');
        }
        out
    }

    /// The table for reading.
    fn table(&self) -> String {
        let mut out = self.summary.clone();
        let f = self.rms_profile.frequency_hz;
        writeln!(
            out,
            "mesh: {} {} elements, {} unknowns (moving devices apart), designed for {} Hz{}",
            self.mesh.elements,
            self.mesh.element.label(),
            self.mesh.dofs,
            fmt_sig(self.mesh.design_frequency_hz, 7),
            self.mesh
                .tolerance
                .map_or(String::new(), |t| format!(", tolerance {}", fmt_sig(t, 2)))
        )
        .unwrap();
        let p = &self.scheme;
        writeln!(
            out,
            "scheme: {} (α_m = {}, α_f = {}, β = {}, γ = {}); dt = {} s, {} steps, {} steps per {} Hz period (period error {}, numerical damping {})",
            p.name,
            fmt_sig(p.alpha_m, 4),
            fmt_sig(p.alpha_f, 4),
            fmt_sig(p.beta, 4),
            fmt_sig(p.gamma, 4),
            fmt_sig(self.dt_s, 7),
            self.steps,
            fmt_sig(self.steps_per_forcing_period, 4),
            fmt_sig(f, 7),
            self.period_error_at_forcing
                .map_or("–".into(), |e| fmt_sig(e, 3)),
            self.numerical_damping_at_forcing
                .map_or("–".into(), |e| fmt_sig(e, 3)),
        )
        .unwrap();
        writeln!(out, "damping: {}", self.damping.description).unwrap();
        for w in self.warnings {
            writeln!(out, "warning: {w}").unwrap();
        }
        let [t0, t1] = self.rms_profile.window_s;
        writeln!(
            out,
            "\nsteady state over the last {:.0} periods of {} Hz ({t0:.4}–{t1:.4} s); w ≈ amplitude · sin(2π f t + phase)\n",
            self.rms_profile.periods,
            fmt_sig(f, 7)
        )
        .unwrap();
        writeln!(
            out,
            "{:>10} {:>14} {:>14} {:>10}",
            "probe [m]", "rms [m]", "amplitude [m]", "phase [°]"
        )
        .unwrap();
        for pr in &self.probes {
            writeln!(
                out,
                "{:>10.4} {:>14} {:>14} {:>10.2}",
                pr.position_m,
                fmt_sig(pr.rms_displacement_m, 7),
                fmt_sig(pr.amplitude_m, 7),
                pr.phase_rad.to_degrees()
            )
            .unwrap();
        }
        if !self.attachments.is_empty() {
            writeln!(
                out,
                "\n{:<16} {:>8} {:>12} {:>12} {:>16} {:>16}",
                "attachment", "moving", "x0 [m]", "x end [m]", "rms stroke [m]", "peak stroke [m]"
            )
            .unwrap();
            for d in &self.attachments {
                let s = |v: Option<Option<f64>>| {
                    v.flatten().map_or("–".to_string(), |v| fmt_sig(v, 7))
                };
                let (x0, x1) = match d.position_m {
                    DevicePosition::Moving(x) => (
                        x.first().copied().unwrap_or(0.0),
                        x.last().copied().unwrap_or(0.0),
                    ),
                    DevicePosition::Fixed(x) => (x, x),
                };
                writeln!(
                    out,
                    "{:<16} {:>8} {:>12.4} {:>12.4} {:>16} {:>16}",
                    d.name.chars().take(16).collect::<String>(),
                    if d.moving { "yes" } else { "no" },
                    x0,
                    x1,
                    s(d.rms_stroke_m),
                    s(d.peak_stroke_m)
                )
                .unwrap();
            }
        }
        let last = &self.energy.last;
        writeln!(
            out,
            "\nenergy at {:.4} s: input {} J = dissipated {} J + stored {} J + residual {} J",
            self.time_s[self.energy.kinetic_j.len() - 1],
            fmt_sig(last.input_work_j, 7),
            fmt_sig(last.dissipated_j, 7),
            fmt_sig(last.stored_j, 7),
            fmt_sig(last.residual_j, 4)
        )
        .unwrap();
        writeln!(
            out,
            "\n{:>10} {:>14} {:>14} {:>10}",
            "x [m]", "rms [m]", "amplitude [m]", "phase [°]"
        )
        .unwrap();
        let pr = &self.rms_profile;
        for (i, x) in pr.x_m.iter().enumerate() {
            writeln!(
                out,
                "{x:>10.4} {:>14} {:>14} {:>10.2}",
                fmt_sig(pr.rms_m[i], 7),
                fmt_sig(pr.amplitude_m[i], 7),
                pr.phase_rad[i].to_degrees()
            )
            .unwrap();
        }
        writeln!(out, "\n(time histories: --format csv or json)").unwrap();
        out
    }
}
