//! `spanfe fit`: the identified parameters and the measured against the fitted
//! frequencies as one document ([`FitDoc`]), written as a table, a CSV or JSON.
//!
//! CSV layout: one row per parameter (`item` = its key: `tension`, `flexural_rigidity`,
//! `axial_rigidity`) with `model`, `fitted` and `sigma`, then one row per measured mode
//! (`item` = `mode`) with `n`, `measured`, `model`, `model_difference`, `fitted`,
//! `fitted_difference`; frequencies in Hz, differences f_model / f_measured − 1.

use super::{fmt_full, fmt_sig, Document};
use crate::fit::{self, Fit, Measured, Parameter};
use crate::model::Model;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// One parameter of the fit.
#[derive(Debug, Clone, Serialize)]
pub struct ParameterDoc {
    /// `tension`, `flexural_rigidity` or `axial_rigidity`.
    pub name: &'static str,
    /// Its unit (`N`, `N m²`).
    pub unit: &'static str,
    /// Whether it was fitted (false: held at the model's value).
    pub fitted: bool,
    /// The model's value.
    pub model: f64,
    /// The linear (pinned-formula) estimate.
    pub linear_estimate: f64,
    /// The fitted (or held) value.
    pub value: f64,
    /// 1σ from the residuals; null when not estimable.
    pub sigma: Option<f64>,
    /// Lower bound of the search.
    pub lower_bound: f64,
    /// Upper bound; null for none.
    pub upper_bound: Option<f64>,
    /// `lower` or `upper` when the value sits at a bound; null otherwise.
    pub at_bound: Option<&'static str>,
}

/// One measured mode beside the model's and the fitted model's.
#[derive(Debug, Clone, Serialize)]
pub struct FitModeDoc {
    /// Mode number.
    pub n: usize,
    /// Measured (Hz).
    pub measured_hz: f64,
    /// The model's (Hz).
    pub model_hz: f64,
    /// model / measured − 1.
    pub model_difference: f64,
    /// The fitted model's (Hz).
    pub fitted_hz: f64,
    /// fitted / measured − 1.
    pub fitted_difference: f64,
    /// Measured nodes (m); null when none were given.
    pub measured_nodes_m: Option<Vec<f64>>,
    /// The fitted model's nodes (m).
    pub fitted_nodes_m: Vec<f64>,
}

/// The linear start by clarabel.
#[derive(Debug, Clone, Serialize)]
pub struct LinearStartDoc {
    /// Always `clarabel`.
    pub solver: &'static str,
    /// Its status.
    pub status: String,
    /// Its iterations.
    pub iterations: u32,
    /// Whether the exact active-set solution replaced it.
    pub fallback_active_set: bool,
}

/// The stranded conductor's EI bounds.
#[derive(Debug, Clone, Serialize)]
pub struct LayupDoc {
    /// Number of wires.
    pub wires: usize,
    /// EI with the wires slipping (N m²).
    pub flexural_rigidity_min_nm2: f64,
    /// EI with the wires stuck (N m²).
    pub flexural_rigidity_max_nm2: f64,
}

/// How the Jacobian of the frequencies in the parameters was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Jacobian {
    /// By finite differences of FE solves (with `[gravity]`).
    #[serde(rename = "finite differences")]
    FiniteDifferences,
    /// From the mass-normalised mode shapes, ∂λ/∂p = φᵀ (∂K/∂p) φ (Hellmann–Feynman).
    #[serde(rename = "exact (Hellmann–Feynman)")]
    Exact,
}

/// The fit: what `spanfe fit` reports in every format.
#[derive(Debug, Clone, Serialize)]
pub struct FitDoc {
    /// The model file.
    pub model: String,
    /// The model's name.
    pub name: String,
    /// The measured-frequency file.
    pub measured: String,
    /// Where the measurements come from; null if not said.
    pub source: Option<String>,
    /// The parameters shown (EA only when fitted or with gravity).
    pub parameters: Vec<ParameterDoc>,
    /// Correlation of the T and EI estimates; null when not both fitted.
    pub correlation: Option<f64>,
    /// Each measured mode.
    pub modes: Vec<FitModeDoc>,
    /// RMS relative difference of the model from the measurements.
    pub rms_relative_difference_model: f64,
    /// RMS relative difference of the fitted model.
    pub rms_relative_difference_fitted: f64,
    /// What the residual and sigma are.
    pub residual: &'static str,
    /// The linear start.
    pub linear_start: LinearStartDoc,
    /// What Levenberg–Marquardt started from.
    pub started_from: &'static str,
    /// Its iterations.
    pub iterations: usize,
    /// FE solves in all.
    pub fe_solves: usize,
    /// How the Jacobian was computed.
    pub jacobian: Jacobian,
    /// Whether the fit converged.
    pub converged: bool,
    /// EI bounds of a stranded conductor; null without `[[conductor.layers]]`.
    pub layup: Option<LayupDoc>,
    /// Notes on the fit.
    pub notes: Vec<String>,
}

impl FitDoc {
    /// The document of fit `f` of `model` (read from `model_path`) to `measured`.
    pub fn new(model: &Model, model_path: &Path, measured: &Measured, f: &Fit) -> FitDoc {
        FitDoc {
            model: model_path.display().to_string(),
            name: model.name.clone(),
            measured: measured.file.clone(),
            source: measured.source.clone(),
            parameters: shown(model, f)
                .map(|p| ParameterDoc {
                    name: p.parameter.key(),
                    unit: p.parameter.unit(),
                    fitted: p.fitted,
                    model: p.initial,
                    linear_estimate: p.linear_estimate,
                    value: p.value,
                    sigma: p.sigma,
                    lower_bound: p.bounds[0],
                    upper_bound: p.bounds[1].is_finite().then_some(p.bounds[1]),
                    at_bound: p.at_bound,
                })
                .collect(),
            correlation: f.correlation,
            modes: f
                .modes
                .iter()
                .map(|m| FitModeDoc {
                    n: m.n,
                    measured_hz: m.measured_hz,
                    model_hz: m.initial_hz,
                    model_difference: m.initial_difference(),
                    fitted_hz: m.fitted_hz,
                    fitted_difference: m.fitted_difference(),
                    measured_nodes_m: m.measured_nodes_m.clone(),
                    fitted_nodes_m: m.fitted_nodes_m.clone(),
                })
                .collect(),
            rms_relative_difference_model: f.rms_initial(),
            rms_relative_difference_fitted: f.rms_fitted(),
            residual: "f_model / f_measured − 1 per mode; sigma = sqrt(diag(s² (JᵀJ)⁻¹)), s² = Σr²/(modes − free parameters)",
            linear_start: LinearStartDoc {
                solver: "clarabel",
                status: f.linear.status.clone(),
                iterations: f.linear.iterations,
                fallback_active_set: f.linear.fallback,
            },
            started_from: f.started_from,
            iterations: f.iterations,
            fe_solves: f.evaluations,
            jacobian: if f.finite_difference_jacobian {
                Jacobian::FiniteDifferences
            } else {
                Jacobian::Exact
            },
            converged: f.converged,
            layup: model.conductor.layup.as_ref().map(|l| LayupDoc {
                wires: l.wire_count(),
                flexural_rigidity_min_nm2: l.flexural_rigidity_min_nm2(),
                flexural_rigidity_max_nm2: l.flexural_rigidity_max_nm2(),
            }),
            notes: f.notes.clone(),
        }
    }
}

impl Document for FitDoc {
    /// The table for reading.
    fn table(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Fit of {} ({}) to {}",
            self.name, self.model, self.measured
        );
        if let Some(src) = &self.source {
            let _ = writeln!(s, "measurements: {src}");
        }
        let fitted: Vec<&str> = self
            .parameters
            .iter()
            .filter(|p| p.fitted)
            .map(|p| p.name)
            .collect();
        let linear = &self.linear_start;
        let _ = writeln!(
            s,
            "{} measured mode(s); fitted: {}; linear start (pinned formula) by clarabel: {} in {} iteration(s){}",
            self.modes.len(),
            fitted.join(", "),
            linear.status,
            linear.iterations,
            if linear.fallback_active_set {
                ", replaced by the exact active-set solution"
            } else {
                ""
            }
        );
        let _ = writeln!(
            s,
            "Levenberg–Marquardt on the FE model ({} Jacobian) from the {}: {} iteration(s), {} FE solve(s), {}",
            match self.jacobian {
                Jacobian::FiniteDifferences => "finite-difference",
                Jacobian::Exact => "exact",
            },
            self.started_from,
            self.iterations,
            self.fe_solves,
            if self.converged {
                "converged"
            } else {
                "NOT converged"
            }
        );
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:<26} {:>12} {:>12} {:>12} {:>10}  bounds",
            "parameter", "model", "linear est.", "fitted", "1σ"
        );
        for p in &self.parameters {
            let label = format!("{} [{}]", p.name, p.unit);
            if !p.fitted {
                let _ = writeln!(
                    s,
                    "{label:<26} {:>12} {:>12} {:>12} {:>10}  held",
                    fmt_sig(p.model, 7),
                    "–",
                    fmt_sig(p.value, 7),
                    "–"
                );
                continue;
            }
            let sigma = match (p.sigma, p.at_bound) {
                (_, Some(side)) => format!("at {side}"),
                (Some(x), None) => fmt_sig(x, 3),
                (None, None) => "–".to_string(),
            };
            let _ = writeln!(
                s,
                "{label:<26} {:>12} {:>12} {:>12} {:>10}  {}",
                fmt_sig(p.model, 7),
                fmt_sig(p.linear_estimate, 7),
                fmt_sig(p.value, 7),
                sigma,
                bound_text(p.lower_bound, p.upper_bound)
            );
        }
        if let Some(r) = self.correlation {
            let _ = writeln!(s, "correlation of the T and EI estimates: {r:+.3}");
        }
        if let Some(l) = &self.layup {
            let ei = self
                .parameters
                .iter()
                .find(|p| p.name == Parameter::FlexuralRigidity.key())
                .map_or(String::new(), |p| {
                    format!("; fitted EI = {}", fmt_sig(p.value, 4))
                });
            let _ = writeln!(
                s,
                "stranding ({} wires): EI between {} N m² (wires slipping) and {} N m² (stuck){ei}",
                l.wires,
                fmt_sig(l.flexural_rigidity_min_nm2, 4),
                fmt_sig(l.flexural_rigidity_max_nm2, 4),
            );
        }
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{:>5} {:>14} {:>12} {:>10} {:>12} {:>10}",
            "n", "measured [Hz]", "model [Hz]", "diff", "fitted [Hz]", "diff"
        );
        for m in &self.modes {
            let _ = writeln!(
                s,
                "{:>5} {:>14.4} {:>12.5} {:>+9.2}% {:>12.5} {:>+9.2}%",
                m.n,
                m.measured_hz,
                m.model_hz,
                100.0 * m.model_difference,
                m.fitted_hz,
                100.0 * m.fitted_difference
            );
        }
        let _ = writeln!(
            s,
            "RMS relative difference from the measurements: model {:.2} %, fitted {:.2} %",
            100.0 * self.rms_relative_difference_model,
            100.0 * self.rms_relative_difference_fitted
        );
        let nodes: Vec<_> = self
            .modes
            .iter()
            .filter_map(|m| m.measured_nodes_m.as_ref().map(|x| (m, x)))
            .collect();
        if !nodes.is_empty() {
            let _ = writeln!(
                s,
                "\nnodes [m] (not fitted: shown beside the fitted model's):"
            );
            let fmt = |v: &[f64]| {
                v.iter()
                    .map(|x| format!("{x:.3}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            };
            for (m, x) in nodes {
                let _ = writeln!(
                    s,
                    "  mode {}: measured {}; fitted {}",
                    m.n,
                    fmt(x),
                    fmt(&m.fitted_nodes_m)
                );
            }
        }
        for n in &self.notes {
            let _ = writeln!(s, "note: {n}");
        }
        s
    }

    /// The CSV (layout in the module docs).
    fn csv(&self) -> String {
        let mut s =
            String::from("item,n,measured,model,model_difference,fitted,fitted_difference,sigma\n");
        for p in &self.parameters {
            let _ = writeln!(
                s,
                "{},,,{},,{},,{}",
                p.name,
                fmt_full(p.model),
                fmt_full(p.value),
                p.sigma.map_or(String::new(), fmt_full)
            );
        }
        for m in &self.modes {
            let _ = writeln!(
                s,
                "mode,{},{},{},{},{},{},",
                m.n,
                fmt_full(m.measured_hz),
                fmt_full(m.model_hz),
                fmt_full(m.model_difference),
                fmt_full(m.fitted_hz),
                fmt_full(m.fitted_difference)
            );
        }
        s
    }
}

/// A bound as `[lo, hi]`, or `≥ lo` when it has no upper end (no output spells infinity).
fn bound_text(lo: f64, hi: Option<f64>) -> String {
    match hi {
        Some(hi) => format!("[{}, {}]", fmt_sig(lo, 6), fmt_sig(hi, 6)),
        None => format!("≥ {}", fmt_sig(lo, 6)),
    }
}

/// The parameters worth showing: EA only when fitted or when gravity makes it matter.
fn shown<'a>(model: &Model, f: &'a Fit) -> impl Iterator<Item = &'a fit::FittedParameter> {
    let gravity = model.gravity.is_some();
    f.parameters
        .iter()
        .filter(move |p| p.fitted || gravity || p.parameter != Parameter::AxialRigidity)
}
