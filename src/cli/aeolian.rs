//! `spanfe aeolian MODEL`: the Aeolian severity of the span per device configuration, and
//! `spanfe damper MODEL --name NAME`: a Stockbridge damper's impedance over a band.

use super::{emit, usage_error, Args};
use crate::aeolian::severity::{self, Row, Severity, STRAIN_LIMIT_PP_MICROSTRAIN};
use crate::error::Error;
use crate::model::Model;
use crate::report::Document;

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
pub(super) fn cmd_aeolian(args: &Args) -> Result<(), Error> {
    let path = args.model_path()?;
    let format = args.format()?;
    if let Some(p) = args.get("plot") {
        crate::plot::check_target(p)?;
    }
    let model = args.load_model(&path)?;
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
    emit(
        args,
        crate::report::aeolian::AeolianDoc::new(&model, &result).render(format),
    )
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
pub(super) fn cmd_damper(args: &Args) -> Result<(), Error> {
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
    let doc = crate::report::aeolian::DamperDoc::new(&device.name, device.position_m, res, &rows);
    let text = doc.render(format);
    emit(args, text)
}
