//! The severity job behind `spanfe aeolian`: for each device configuration, one band solve
//! of the modes, then at every wind speed the lock-in, the energy balance on the mode, the
//! clamp strain and stress, and over the site's wind the damage and life.

use super::balance::{DeviceTerm, Loop, ModeTerms};
use super::impedance::attachment_impedance;
use super::{ConfigurationKind, Settings};
use crate::error::{Error, InputError, SolveError};
use crate::modal::{Request, Settings as ModalSettings};
use crate::modal_table::{self, ModalTable};
use crate::model::{Model, Support};
use rayon::prelude::*;
use std::f64::consts::PI;

/// IEEE guidance: allowable bending strain, peak to peak (µε).
pub const STRAIN_LIMIT_PP_MICROSTRAIN: f64 = 150.0;

/// Cycles at which the safe border line is read for its margin (the Orange Book's
/// reference 5·10⁸).
pub const SAFE_BORDER_CYCLES: f64 = 5e8;

/// One device's share at one wind speed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DevicePower {
    /// Label.
    pub name: String,
    /// Position (m).
    pub position_m: f64,
    /// Dissipated power (W).
    pub power_w: f64,
}

/// The state at one wind speed.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    /// Wind speed V (m/s).
    pub wind_speed_m_s: f64,
    /// Strouhal frequency S·V/D (Hz).
    pub strouhal_hz: f64,
    /// Locked-in natural frequency (Hz).
    pub frequency_hz: f64,
    /// Its rank in the spectrum.
    pub n: usize,
    /// Largest antinode amplitude (m, zero to peak).
    pub y_max_m: f64,
    /// y_max/D.
    pub y_max_over_d: f64,
    /// Wind input over the span (W).
    pub wind_power_w: f64,
    /// Conductor self-damping over the span (W).
    pub self_damping_power_w: f64,
    /// All devices' dissipation (W).
    pub device_power_w: f64,
    /// Each device's share.
    pub devices: Vec<DevicePower>,
    /// Displacement amplitude Y_b (m, zero to peak) at x_b from the worse clamp.
    pub y_b_m: f64,
    /// Outer-wire bending strain amplitude (µε, zero to peak) from the FE curvature at the
    /// worse clamp.
    pub clamp_strain_microstrain: f64,
    /// E_wire × that strain (MPa).
    pub clamp_stress_mpa: f64,
    /// Poffenberger–Swart stress amplitude from the FE Y_b (MPa): the fatigue stress.
    pub poffenberger_swart_mpa: f64,
    /// Peak-to-peak strain over the 150 µε guidance.
    #[serde(rename = "strain_pp_over_150")]
    pub strain_ratio: f64,
    /// Poffenberger–Swart stress over the endurance limit.
    #[serde(rename = "stress_over_endurance_limit")]
    pub endurance_ratio: f64,
    /// Poffenberger–Swart stress over the safe border line at 5·10⁸ cycles.
    #[serde(rename = "stress_over_safe_border_5e8")]
    pub safe_border_ratio: f64,
    /// False when the balance lies outside the wind curve's data.
    #[serde(rename = "wind_curve_in_range")]
    pub wind_in_range: bool,
    /// The robot's position for this wind speed (m), in the robot configurations.
    pub robot_position_m: Option<f64>,
}

/// One configuration's severity curve and life.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Configuration {
    /// `bare`, `dampers`, `robot`, `robot-at-antinode`.
    pub name: String,
    /// What is on the span.
    pub description: String,
    /// One row per wind speed.
    pub rows: Vec<Row>,
    /// Miner's damage per year, with a site wind distribution.
    pub damage_per_year: Option<f64>,
    /// 1/damage (years); `None` without a wind distribution or without damage.
    pub life_years: Option<f64>,
}

/// The finished comparison.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Severity {
    /// The wind curve used.
    #[serde(rename = "wind_power")]
    pub wind: String,
    /// The self-damping law used.
    #[serde(rename = "self_damping")]
    pub damping: String,
    /// Safe border line class.
    pub fatigue_class: String,
    /// Configurations, in the order asked for.
    pub configurations: Vec<Configuration>,
    /// Statements about how the numbers were made.
    pub notes: Vec<String>,
}

/// Share of a sagged mode's kinetic energy in axial motion above which it is a longitudinal
/// mode of the conductor, which the wind does not lock into.
pub const LONGITUDINAL_SHARE: f64 = 0.5;

/// What the balance needs of one mode, for a unit largest displacement.
struct ModeInfo {
    n: usize,
    frequency_hz: f64,
    loops: Vec<Loop>,
    /// (name, position, relative amplitude, device index: FE attachment or Stockbridge)
    devices: Vec<(String, f64, f64, Device)>,
    /// per clamped end: (|w''| at the support, |w(x_b)|), for a unit largest displacement
    clamps: Vec<(f64, f64)>,
    antinodes_m: Vec<f64>,
}

#[derive(Clone, Copy)]
enum Device {
    Attachment(usize),
    Stockbridge(usize),
}

/// The `[aeolian]` settings of `model`, or an error naming the missing table.
pub fn settings(model: &Model) -> Result<&Settings, InputError> {
    model.aeolian.as_ref().ok_or_else(|| {
        InputError::new(
            &model.source,
            "aeolian",
            "missing table [aeolian] (at least rated_tensile_strength, and for the default \
             foti damping limit_curvature_coefficient)",
        )
    })
}

/// Reads one mode of `table`.
fn mode_info(
    full: &Model,
    fe: &Model,
    stockbridges: bool,
    table: &ModalTable,
    i: usize,
    xb: f64,
) -> ModeInfo {
    let sys = &table.system;
    let u = &table.vectors[i];
    // the shape's features as the table read them
    let r = &table.rows[i];
    let wmax = r.peak_displacement;
    let loops = r
        .loop_lengths_m
        .iter()
        .zip(&r.loop_amplitudes)
        .map(|(&l, &a)| Loop {
            length_m: l,
            relative_amplitude: a,
        })
        .collect();
    let mut devices: Vec<(String, f64, f64, Device)> = fe
        .attachments
        .iter()
        .zip(&sys.attachments)
        .enumerate()
        .map(|(k, (a, pc))| {
            (
                a.name.clone(),
                a.position_m,
                pc.displacement(u) / wmax,
                Device::Attachment(k),
            )
        })
        .collect();
    if stockbridges {
        for (k, s) in full.stockbridges.iter().enumerate() {
            devices.push((
                s.name.clone(),
                s.position_m,
                sys.displacement_at(u, s.position_m) / wmax,
                Device::Stockbridge(k),
            ));
        }
    }
    let length = fe.conductor.length_m;
    let mut clamps = Vec::new();
    for (support, left) in [(fe.left, true), (fe.right, false)] {
        if support == Support::Clamped {
            let x = if left { xb } else { length - xb };
            let c = &fe.conductor;
            let omega2 = (2.0 * PI * table.rows[i].frequency_hz).powi(2);
            let curvature = super::clamp::support_curvature(
                sys,
                u,
                left,
                c.tension_n,
                c.flexural_rigidity_nm2,
                c.mass_per_length_kg_m,
                omega2,
            )
            .abs()
                / wmax;
            let yb = sys.displacement_at(u, x).abs() / wmax;
            clamps.push((curvature, yb));
        }
    }
    ModeInfo {
        n: table.rows[i].n,
        frequency_hz: table.rows[i].frequency_hz,
        loops,
        devices,
        clamps,
        antinodes_m: r.antinodes_m.clone(),
    }
}

/// The nearest mode to `f_hz` in `modes` (non-empty).
fn nearest(modes: &[ModeInfo], f_hz: f64) -> &ModeInfo {
    modes
        .iter()
        .min_by(|a, b| {
            (a.frequency_hz - f_hz)
                .abs()
                .total_cmp(&(b.frequency_hz - f_hz).abs())
        })
        .expect("a non-empty band")
}

/// Solves the balance on `mode` at wind speed `v`.
fn row(
    full: &Model,
    fe: &Model,
    s: &Settings,
    mode: &ModeInfo,
    v: f64,
    robot_position_m: Option<f64>,
) -> Result<Row, SolveError> {
    let c = &fe.conductor;
    let d = c.diameter_m.unwrap_or(0.0);
    let omega = 2.0 * PI * mode.frequency_hz;
    let terms = ModeTerms {
        frequency_hz: mode.frequency_hz,
        loops: mode.loops.clone(),
        devices: mode
            .devices
            .iter()
            .map(|(name, _, rel, dev)| {
                let z = match *dev {
                    Device::Attachment(k) => {
                        let a = &fe.attachments[k];
                        attachment_impedance(a.mass_kg, a.absorber.as_ref(), omega)
                    }
                    Device::Stockbridge(k) => full.stockbridges[k].damper.impedance(omega),
                };
                DeviceTerm {
                    name: name.clone(),
                    relative_amplitude: *rel,
                    resistance_n_s_m: z.re,
                }
            })
            .collect(),
    };
    let b = terms
        .solve(&s.wind, &s.damping, d)
        .map_err(|e| SolveError::new(format!("wind {v} m/s, mode {}: {e}", mode.n)))?;
    let y = b.y_max_m;
    let (curv, yb) = mode
        .clamps
        .iter()
        .fold((0.0f64, 0.0f64), |(k, w), &(k2, w2)| (k.max(k2), w.max(w2)));
    let strain = 0.5 * s.outer_wire_diameter_m * curv * y;
    let ei = c.flexural_rigidity_nm2;
    let ps_mpa = if mode.clamps.is_empty() || ei <= 0.0 {
        0.0
    } else {
        1e-6 * super::clamp::poffenberger_swart_pa(
            2.0 * yb * y,
            s.clamp_distance_m,
            c.tension_n,
            ei,
            s.outer_wire_diameter_m,
            s.outer_wire_modulus_pa,
        )
    };
    let class = s.fatigue_class;
    Ok(Row {
        wind_speed_m_s: v,
        strouhal_hz: s.strouhal * v / d,
        frequency_hz: mode.frequency_hz,
        n: mode.n,
        y_max_m: y,
        y_max_over_d: y / d,
        wind_power_w: b.wind_power_w,
        self_damping_power_w: b.self_damping_power_w,
        device_power_w: b.device_power_w.iter().sum::<f64>() + 0.0,
        devices: mode
            .devices
            .iter()
            .zip(&b.device_power_w)
            .map(|((name, x, _, _), &p)| DevicePower {
                name: name.clone(),
                position_m: *x,
                power_w: p,
            })
            .collect(),
        y_b_m: yb * y,
        clamp_strain_microstrain: strain * 1e6,
        clamp_stress_mpa: strain * s.outer_wire_modulus_pa * 1e-6,
        poffenberger_swart_mpa: ps_mpa,
        strain_ratio: 2.0 * strain * 1e6 / STRAIN_LIMIT_PP_MICROSTRAIN,
        endurance_ratio: ps_mpa / class.endurance_limit_mpa(),
        safe_border_ratio: ps_mpa / class.safe_border_mpa(SAFE_BORDER_CYCLES),
        wind_in_range: b.wind_in_range,
        robot_position_m,
    })
}

/// All modes of `fe` in [lo, hi] Hz, read for the balance.
fn band(
    full: &Model,
    fe: &Model,
    stockbridges: bool,
    lo: f64,
    hi: f64,
    xb: f64,
) -> Result<Vec<ModeInfo>, SolveError> {
    let table = modal_table::analyse(
        fe,
        Request::Band {
            lo_hz: lo.max(0.0),
            hi_hz: hi,
        },
        &ModalSettings::default(),
    )?;
    if table.rows.is_empty() {
        return Err(SolveError::new(format!(
            "no natural frequency in {lo:.4}–{hi:.4} Hz to lock in to"
        )));
    }
    // the wind lifts the conductor: a sagged span's longitudinal modes (most of their
    // kinetic energy axial) are no lock-in candidates
    let modes: Vec<ModeInfo> = (0..table.rows.len())
        .into_par_iter()
        .filter(|&i| {
            table.rows[i]
                .axial_energy_fraction
                .is_none_or(|a| a < LONGITUDINAL_SHARE)
        })
        .map(|i| mode_info(full, fe, stockbridges, &table, i, xb))
        .collect();
    if modes.is_empty() {
        return Err(SolveError::new(format!(
            "no transverse mode in {lo:.4}–{hi:.4} Hz to lock in to"
        )));
    }
    Ok(modes)
}

/// The model with only the attachments `keep` (by index), and no Stockbridges.
fn with_attachments(model: &Model, keep: &[usize]) -> Model {
    let mut m = model.clone();
    m.attachments = keep.iter().map(|&i| model.attachments[i].clone()).collect();
    m.stockbridges.clear();
    m
}

/// Runs every configuration of the model's `[aeolian]` table.
pub fn analyse(model: &Model) -> Result<Severity, Error> {
    let s = settings(model)?;
    let c = &model.conductor;
    let d = c.diameter_m.ok_or_else(|| {
        InputError::new(
            &model.source,
            "conductor.diameter",
            "missing: the Strouhal frequency needs D",
        )
    })?;
    let speeds = s.wind_speeds();
    let f_lo = s.strouhal * speeds[0] / d;
    let f_hi = s.strouhal * speeds[speeds.len() - 1] / d;
    // the band holds the modes nearest both ends: a margin of a few string-mode spacings
    let spacing = if c.tension_n > 0.0 {
        (c.tension_n / c.mass_per_length_kg_m).sqrt() / (2.0 * c.length_m)
    } else {
        0.05 * f_lo
    };
    let (lo, hi) = (f_lo - 3.0 * spacing, f_hi + 3.0 * spacing);
    let xb = s.clamp_distance_m;
    let all: Vec<usize> = (0..model.attachments.len()).collect();
    let mut configurations = Vec::new();
    let mut notes = vec![
        format!(
            "lock-in: the natural frequency nearest S·V/D, S = {}; balance loop by loop on the FE mode",
            s.strouhal
        ),
        "fatigue stress: Poffenberger–Swart from the FE Y_b at x_b (peak-to-peak 2·Y_b), EI of the model; strain: (d/2)|w''| at the clamp".into(),
    ];
    if let Some(g) = &model.gravity {
        notes.push(format!(
            "sagged span (g = {} m/s²): in-plane modes about the static state, w vertical; longitudinal modes (over {} of their kinetic energy axial) are no lock-in candidates; T in the Poffenberger–Swart formula is the model's",
            g.g_m_s2, LONGITUDINAL_SHARE
        ));
    }
    if !model.stockbridges.is_empty() {
        notes.push(
            "Stockbridge dampers: exact frequency-domain impedance at the mode's amplitude under them; their mass is not in the mode shape".into(),
        );
    }
    let bare_model = with_attachments(model, &[]);
    let mut bare_modes: Option<Vec<ModeInfo>> = None;
    let bar = crate::progress::start(
        "aeolian",
        "wind speeds",
        s.configurations.len() * speeds.len(),
    );
    for kind in &s.configurations {
        let (description, rows) = match kind {
            ConfigurationKind::Bare | ConfigurationKind::Dampers => {
                let dampers = *kind == ConfigurationKind::Dampers;
                if bare_modes.is_none() {
                    bare_modes = Some(band(model, &bare_model, true, lo, hi, xb)?);
                }
                let modes = bare_modes.as_ref().expect("just solved");
                let rows = speeds
                    .par_iter()
                    .map(|&v| {
                        let mode = nearest(modes, s.strouhal * v / d);
                        let mut m = mode_view(mode, dampers);
                        m.n = mode.n;
                        let done = row(model, &bare_model, s, &m, v, None);
                        bar.inc(1);
                        done
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                let what = if dampers {
                    let names: Vec<String> = model
                        .stockbridges
                        .iter()
                        .map(|b| format!("{} at {} m", b.name, b.position_m))
                        .collect();
                    format!("Stockbridge dampers: {}", names.join(", "))
                } else {
                    "bare span".to_string()
                };
                (what, rows)
            }
            ConfigurationKind::Robot => {
                let fe = with_attachments(model, &all);
                let modes = band(model, &fe, false, lo, hi, xb)?;
                let rows = speeds
                    .par_iter()
                    .map(|&v| {
                        let mode = nearest(&modes, s.strouhal * v / d);
                        let x = s.robot.map(|r| model.attachments[r].position_m);
                        let done = row(model, &fe, s, mode, v, x);
                        bar.inc(1);
                        done
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                (
                    format!(
                        "attachments as in the file ({}), no dampers",
                        describe_attachments(model)
                    ),
                    rows,
                )
            }
            ConfigurationKind::RobotAtAntinode => {
                let r = s.robot.expect("checked when the model was read");
                let parked = with_attachments(model, &all);
                let modes = band(model, &parked, false, lo, hi, xb)?;
                let home = model.attachments[r].position_m;
                let rows = speeds
                    .par_iter()
                    .map(|&v| {
                        let fs = s.strouhal * v / d;
                        let mode = nearest(&modes, fs);
                        // the antinode of the locked-in mode nearest the parked position
                        let target = mode
                            .antinodes_m
                            .iter()
                            .copied()
                            .min_by(|a, b| (a - home).abs().total_cmp(&(b - home).abs()))
                            .unwrap_or(home);
                        let mut moved = parked.clone();
                        moved.attachments[r].position_m = target;
                        let near = band(
                            model,
                            &moved,
                            false,
                            fs - 2.0 * spacing,
                            fs + 2.0 * spacing,
                            xb,
                        )?;
                        let done = row(model, &moved, s, nearest(&near, fs), v, Some(target));
                        bar.inc(1);
                        done
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                (
                    format!(
                        "{} moved to the antinode of each locked-in mode nearest {home} m",
                        model.attachments[r].name
                    ),
                    rows,
                )
            }
        };
        let damage = s.weibull.map(|w| {
            let samples: Vec<(f64, f64, f64)> = rows
                .iter()
                .map(|r| (r.wind_speed_m_s, r.frequency_hz, r.poffenberger_swart_mpa))
                .collect();
            super::fatigue::damage_per_year(&samples, s.fatigue_class, &w)
        });
        configurations.push(Configuration {
            name: kind.as_str().to_string(),
            description,
            rows,
            damage_per_year: damage,
            life_years: damage.filter(|&x| x > 0.0).map(|x| 1.0 / x),
        });
    }
    if s.weibull.is_none() {
        notes.push("no site wind distribution (weibull_shape, weibull_scale): no life".into());
    }
    Ok(Severity {
        wind: s.wind.describe(),
        damping: s.damping.describe(),
        fatigue_class: s.fatigue_class.as_str().to_string(),
        configurations,
        notes,
    })
}

/// A copy of `mode` keeping the Stockbridge devices only when `dampers`.
fn mode_view(mode: &ModeInfo, dampers: bool) -> ModeInfo {
    ModeInfo {
        n: mode.n,
        frequency_hz: mode.frequency_hz,
        loops: mode.loops.clone(),
        devices: mode
            .devices
            .iter()
            .filter(|d| dampers && matches!(d.3, Device::Stockbridge(_)))
            .cloned()
            .collect(),
        clamps: mode.clamps.clone(),
        antinodes_m: Vec::new(),
    }
}

fn describe_attachments(model: &Model) -> String {
    model
        .attachments
        .iter()
        .map(|a| format!("{} at {} m", a.name, a.position_m))
        .collect::<Vec<_>>()
        .join(", ")
}
