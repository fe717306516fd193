//! Warnings for model inputs that pass the strict checks but are physically implausible
//! for an overhead-line conductor, the way a unit slip makes them: a diameter typed in
//! millimetres, a tension in kilonewtons, a modulus in gigapascals. They go to stderr as
//! one line each, `FILE: KEY: warning: REASON (the number)`; they never change the exit
//! code or the results, since an unusual test rig may be meant.
//!
//! ```
//! use spanfe::model::Model;
//! let text = "[conductor]\nlength = 300.0\nmass_per_length = 1.628\ntension = 25.0\n\
//!             flexural_rigidity = 1500.0\n[supports]\nleft = \"clamped\"\nright = \"clamped\"\n";
//! let m = Model::from_toml_str(text, "drake.toml").unwrap();
//! let w = spanfe::warnings::unit_slips(&m);
//! assert!(w.iter().any(|w| w.key == "conductor.tension"));
//! ```

use crate::model::Model;
use std::fmt;

/// Standard gravity (m/s²), for the conductor's weight.
const G: f64 = 9.81;
/// Largest plausible conductor diameter (m): the thickest bundled or expanded conductors
/// are under 0.1 m, so 0.2 m leaves a factor of two.
pub const MAX_DIAMETER_M: f64 = 0.2;
/// A tension below the weight of this length of conductor (m) could not hold a span up.
pub const MIN_TENSION_WEIGHT_LENGTH_M: f64 = 10.0;
/// Largest plausible breaking length T/(m g) (m): steel strand breaks near 20 km, ACSR
/// near 10 km, carbon-fibre cores near 40 km; no conductor holds its weight over 50 km.
pub const MAX_BREAKING_LENGTH_M: f64 = 50e3;
/// Largest plausible tensile stress on the conductor's circle πD²/4 (Pa): high-strength
/// steel wire breaks near 1.8 GPa on its metal, about 1.4 GPa on the stranded circle.
pub const MAX_STRESS_PA: f64 = 1.5e9;
/// Sag-to-span ratio beyond which a taut-string model is no longer a power line's
/// (lines are strung at 2–5 %).
pub const MAX_SAG_RATIO: f64 = 0.1;
/// Plausible range of the mass per length over the circle's area (kg/m³): stranded
/// aluminium is about 2 000, steel strand about 6 000, copper 8 900.
pub const DENSITY_RANGE_KG_M3: (f64, f64) = (500.0, 12_000.0);
/// Plausible range of Young's modulus (Pa): polymers above 1 GPa, steel 200 GPa.
pub const MODULUS_RANGE_PA: (f64, f64) = (1e9, 5e11);

/// One implausible input.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The model file it is in.
    pub file: String,
    /// The dotted key (`conductor.diameter`).
    pub key: String,
    /// Why it is implausible, with the number and the likely slip.
    pub reason: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}: warning: {}", self.file, self.key, self.reason)
    }
}

/// Every implausible conductor input of `model`, in key order.
pub fn unit_slips(model: &Model) -> Vec<Warning> {
    let c = &model.conductor;
    let mut out = Vec::new();
    let mut warn = |key: &str, reason: String| {
        out.push(Warning {
            file: model.source.clone(),
            key: format!("conductor.{key}"),
            reason,
        })
    };
    let (l, m, t, ei) = (
        c.length_m,
        c.mass_per_length_kg_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
    );
    // the given values as written: plain, or in exponent form when very large or small
    let (l_, m_, t_) = (given(l), given(m), given(t));
    if let Some(d) = c.diameter_m {
        let d_ = given(d);
        if d > MAX_DIAMETER_M {
            warn(
                "diameter",
                format!(
                    "{d_} m is thicker than any conductor (> {MAX_DIAMETER_M} m): millimetres meant? ({d_} mm = {} m)",
                    d * 1e-3
                ),
            );
        }
        let area = std::f64::consts::PI * d * d / 4.0;
        let density = m / area;
        let (lo, hi) = DENSITY_RANGE_KG_M3;
        if !(lo..=hi).contains(&density) {
            warn(
                "mass_per_length",
                format!(
                    "{m_} kg/m over a {d_} m circle is {} kg/m³, outside the {lo}–{hi} kg/m³ of conductor metals: check the units of mass_per_length and diameter",
                    sig(density)
                ),
            );
        }
        let stress = t / area;
        if stress > MAX_STRESS_PA {
            warn(
                "tension",
                format!(
                    "{t_} N on a {d_} m circle is a stress of {} MPa, above the {} MPa any conductor breaks at",
                    sig(stress * 1e-6),
                    MAX_STRESS_PA * 1e-6
                ),
            );
        }
    }
    let weight = m * G;
    if t < MIN_TENSION_WEIGHT_LENGTH_M * weight {
        warn(
            "tension",
            format!(
                "{t_} N is less than the weight of {MIN_TENSION_WEIGHT_LENGTH_M} m of this conductor ({} N): kilonewtons meant? ({t_} kN = {} N)",
                sig(MIN_TENSION_WEIGHT_LENGTH_M * weight),
                t * 1e3
            ),
        );
    } else {
        let sag_ratio = weight * l / (8.0 * t);
        if sag_ratio > MAX_SAG_RATIO {
            warn(
                "tension",
                format!(
                    "{t_} N would sag this span by {} % of its length (m g L / 8T), more than the {} % of a strung line: kilonewtons meant?",
                    sig(100.0 * sag_ratio),
                    100.0 * MAX_SAG_RATIO
                ),
            );
        }
    }
    if t > MAX_BREAKING_LENGTH_M * weight {
        warn(
            "tension",
            format!(
                "{t_} N is the weight of {} km of this conductor, more than the {} km any conductor holds before it breaks",
                sig(t / weight * 1e-3),
                MAX_BREAKING_LENGTH_M * 1e-3
            ),
        );
    }
    if let Some(e) = c.youngs_modulus_pa {
        let (lo, hi) = MODULUS_RANGE_PA;
        if !(lo..=hi).contains(&e) {
            warn(
                "youngs_modulus",
                format!(
                    "{} Pa is outside the {lo:e}–{hi:e} Pa of conductor materials: pascals, not gigapascals (70 GPa = 7e10 Pa)?",
                    given(e)
                ),
            );
        }
    }
    let layer = (ei / t).sqrt();
    if t > 0.0 && layer > l {
        warn(
            "flexural_rigidity",
            format!(
                "EI = {} N m² gives a bending length √(EI/T) = {} m, longer than the {l_} m span: the conductor would act as a beam, not a cable (check diameter, modulus and EI)",
                sig(ei),
                sig(layer)
            ),
        );
    }
    out
}

/// Writes every warning of `model` to stderr, one line each.
pub fn report(model: &Model) {
    for w in unit_slips(model)
        .into_iter()
        .chain(clamps_without_bending(model))
    {
        eprintln!("{w}");
    }
}

/// Each clamped end of a conductor without bending (`flexural_rigidity = 0`): such a
/// conductor carries no moment, so a clamp holds no slope on it and the engine solves the end
/// as pinned (see [`crate::fe::dofs`]); the frequencies are the string's either way.
///
/// ```
/// use spanfe::model::Model;
/// let text = "[conductor]\nlength = 20.0\nmass_per_length = 1.4\ntension = 2000.0\n\
///             flexural_rigidity = 0.0\n[supports]\nleft = \"clamped\"\nright = \"pinned\"\n";
/// let m = Model::from_toml_str(text, "string.toml").unwrap();
/// let w = spanfe::warnings::clamps_without_bending(&m);
/// assert_eq!(w.len(), 1);
/// assert_eq!(w[0].key, "supports.left");
/// ```
pub fn clamps_without_bending(model: &Model) -> Vec<Warning> {
    if model.conductor.flexural_rigidity_nm2 > 0.0 {
        return Vec::new();
    }
    [("left", model.left), ("right", model.right)]
        .into_iter()
        .filter(|(_, s)| *s == crate::model::Support::Clamped)
        .map(|(side, _)| Warning {
            file: model.source.clone(),
            key: format!("supports.{side}"),
            reason: "a conductor without bending (flexural_rigidity = 0) carries no moment, so \
                     a clamp holds no slope on it: the end is solved as pinned"
                .to_string(),
        })
        .collect()
}

/// A value as the user gave it: plain decimal in 10⁻³ … 10⁷, exponent form outside.
fn given(v: f64) -> String {
    if v != 0.0 && v.is_finite() && !(1e-3..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Four significant digits, plain for ordinary magnitudes.
fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    if !(1e-3..1e7).contains(&v.abs()) {
        return format!("{v:.3e}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}
