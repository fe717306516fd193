//! Model updating: the effective tension T and bending stiffness EI (and, with gravity, the
//! axial stiffness EA) that make the model's natural frequencies match measured ones. The
//! job behind `spanfe fit`.
//!
//! ## The problem
//!
//! Given measured frequencies f̂ᵢ of modes of rank nᵢ (1 = lowest), find the parameters
//! p = (T, EI) within bounds lo ≤ p ≤ hi that minimise the sum of squared *relative*
//! differences
//!
//! ```text
//! S(p) = Σᵢ rᵢ(p)²,   rᵢ(p) = fᵢ(p) / f̂ᵢ − 1,
//! ```
//!
//! where fᵢ(p) is the finite-element frequency of the whole model (ends, devices and all).
//! Either parameter may be held at the model's value instead (`--fit tension`).
//!
//! ## How
//!
//! 1. *Linear start.* For a bare pinned span f_n²(2L/n)² m = T + (nπ/L)² EI is linear in
//!    (T, EI). Divided by 2yᵢ, yᵢ = f̂ᵢ²(2L/nᵢ)² m, its residual is rᵢ to first order, so
//!    the bounded linear least-squares problem is a small convex QP — solved with clarabel
//!    (P = ÃᵀÃ, q = −Ãᵀb̃ on unit-norm scaled columns, bounds as a nonnegative cone). For a
//!    bare pinned span this is already the answer, up to the discretisation error.
//! 2. *Gauss–Newton on the FE model.* From the better (by S) of the model's own values and
//!    the linear estimate, a Levenberg–Marquardt loop re-solves the FE eigenproblem at each
//!    trial p. The Jacobian is exact for the discretised model: K is linear in T and EI, so
//!    (Hellmann–Feynman) ∂λ/∂T = ∫w'² dx and ∂λ/∂EI = ∫w''² dx for the mass-normalised mode
//!    φ, integrated element by element from the Hermite cubics; ∂f/∂p = ∂λ/∂p / (8π² f).
//!    Each step solves the damped, box-constrained least-squares problem of the 1–3 free
//!    parameters exactly (every active set is tried), so bounds hold at every iterate; a
//!    parabolic line search along the step stops the zig-zag of Gauss–Newton on strongly
//!    curved, large-residual problems (a sagged span's mode 1).
//! 3. *Uncertainty.* With the m residuals at the optimum and the Jacobian J of the k
//!    parameters not held at a bound, the covariance is s²(JᵀJ)⁻¹ with s² = S/(m − k). This
//!    1σ reflects how well the model shape fits the data (model error included), not the
//!    measurement noise alone; it is not given when m = k.
//!
//! ## With gravity
//!
//! For a model with `[gravity]` the modes are those about the sagged static state (see
//! [`crate::statics`]): `tension` is then the horizontal tension H, and the axial rigidity EA
//! — which sets how much the sag stiffens the symmetric in-plane modes — can be fitted too
//! (`--fit tension,flexural_rigidity,axial_rigidity`). The Hellmann–Feynman derivatives
//! above are those of the taut span; with gravity the Jacobian is taken by finite
//! differences of the FE frequencies instead (central where the bounds allow, step 10⁻⁵ of
//! each parameter's scale). Without gravity EA does not enter the modes and cannot be
//! fitted.

use crate::error::{Error, InputError, SolveError};
use crate::modal::{Request, Settings};
use crate::modal_table::{self, ModalTable};
use crate::model::Model;
use std::f64::consts::PI;
use std::path::Path;

/// Largest mode rank accepted in a measured file.
pub const MAX_RANK: usize = 2000;

/// A fitted quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    /// Conductor tension T (N).
    Tension,
    /// Conductor bending stiffness EI (N m²).
    FlexuralRigidity,
    /// Conductor axial stiffness EA (N); enters the modes only with `[gravity]`.
    AxialRigidity,
}

/// Number of parameters in the parameter vector (T, EI, EA).
const NP: usize = 3;

/// A point in parameter space: (T in N, EI in N m², EA in N).
type Point = [f64; NP];

impl Parameter {
    /// Every parameter, in the order of the parameter vector (T, EI, EA).
    pub const ALL: [Parameter; NP] = [
        Parameter::Tension,
        Parameter::FlexuralRigidity,
        Parameter::AxialRigidity,
    ];

    /// The model-file key under `[conductor]` (also the key in measured files' `[bounds]`).
    pub fn key(self) -> &'static str {
        match self {
            Parameter::Tension => "tension",
            Parameter::FlexuralRigidity => "flexural_rigidity",
            Parameter::AxialRigidity => "axial_rigidity",
        }
    }

    /// Unit of the parameter.
    pub fn unit(self) -> &'static str {
        match self {
            Parameter::Tension => "N",
            Parameter::FlexuralRigidity => "N m²",
            Parameter::AxialRigidity => "N",
        }
    }

    /// Index in the parameter vector (T, EI, EA).
    pub fn index(self) -> usize {
        match self {
            Parameter::Tension => 0,
            Parameter::FlexuralRigidity => 1,
            Parameter::AxialRigidity => 2,
        }
    }

    /// The model's value (N, N m², N); EA is 0 when the model has none.
    pub fn of(self, model: &Model) -> f64 {
        let c = &model.conductor;
        match self {
            Parameter::Tension => c.tension_n,
            Parameter::FlexuralRigidity => c.flexural_rigidity_nm2,
            Parameter::AxialRigidity => c.axial_rigidity_n.unwrap_or(0.0),
        }
    }

    /// Parses `tension`, `flexural_rigidity` or `axial_rigidity`.
    pub fn parse(s: &str) -> Option<Parameter> {
        Parameter::ALL.into_iter().find(|p| p.key() == s)
    }
}

/// One measured mode.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredMode {
    /// Rank in the model's spectrum (1 = lowest), as in `spanfe modes`.
    pub n: usize,
    /// Measured natural frequency (Hz).
    pub frequency_hz: f64,
    /// Measured interior node positions (m from the left support), when given.
    pub nodes_m: Option<Vec<f64>>,
}

/// A measured-data file: the modes and the bounds of the parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The file the data came from (for messages and reports).
    pub file: String,
    /// Where the measurements come from (`source = "..."`), when given.
    pub source: Option<String>,
    /// The modes, in file order.
    pub modes: Vec<MeasuredMode>,
    /// Bounds [lo, hi] of (T in N, EI in N m², EA in N); hi may be +∞. Defaults: [0, ∞) for
    /// T and EI, [EA/1000, ∞) for EA (the model's EA; a zero EA has no static state).
    pub bounds: [[f64; 2]; NP],
}

fn bad(file: &str, key: impl Into<String>, reason: impl Into<String>) -> InputError {
    InputError::new(file, key, reason)
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl Measured {
    /// Reads a measured-data file for `model` (whose layup resolves `"min"`/`"max"` bounds).
    pub fn from_file(path: &Path, model: &Model) -> Result<Measured, InputError> {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| bad(&label, "", format!("cannot read the file: {e}")))?;
        Self::from_toml_str(&text, &label, model)
    }

    /// Parses measured-data text; `file` names it in error messages.
    ///
    /// ```toml
    /// source = "impact hammer, thesis Table 2.5"   # optional
    /// [[mode]]
    /// n = 1               # optional: rank in the model's spectrum; default its position
    /// frequency = 3.88    # Hz
    /// nodes_m = [3.66]    # optional: measured node positions (m), reported beside the fit
    /// [bounds]            # optional; defaults [0, inf] for both
    /// tension = [500.0, 2000.0]           # N
    /// flexural_rigidity = ["min", "max"]  # N m², or the bounds of the model's layup
    /// axial_rigidity = [1e6, 5e7]         # N, fitted only with [gravity]
    /// ```
    pub fn from_toml_str(text: &str, file: &str, model: &Model) -> Result<Measured, InputError> {
        let root: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            let at = e
                .span()
                .map(|s| {
                    let before = &text[..s.start.min(text.len())];
                    let line = before.matches('\n').count() + 1;
                    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
                    format!("{line}:{col}")
                })
                .unwrap_or_default();
            bad(
                &if at.is_empty() {
                    file.to_string()
                } else {
                    format!("{file}:{at}")
                },
                "",
                format!("TOML syntax error: {}", e.message().trim()),
            )
        })?;
        for key in root.keys() {
            if !["source", "mode", "bounds"].contains(&key.as_str()) {
                return Err(bad(
                    file,
                    key.as_str(),
                    "unknown key (known here: source, mode, bounds)",
                ));
            }
        }
        let source = match root.get("source") {
            None => None,
            Some(toml::Value::String(s)) => Some(s.clone()),
            Some(other) => {
                return Err(bad(
                    file,
                    "source",
                    format!("expected a string, found {}", other.type_str()),
                ))
            }
        };
        let items = match root.get("mode") {
            Some(toml::Value::Array(a)) if !a.is_empty() => a,
            Some(toml::Value::Array(_)) | None => {
                return Err(bad(
                    file,
                    "mode",
                    "missing: give the measured modes as [[mode]] tables with a frequency (Hz)",
                ))
            }
            Some(other) => {
                return Err(bad(
                    file,
                    "mode",
                    format!(
                        "expected an array of tables ([[mode]]), found {}",
                        other.type_str()
                    ),
                ))
            }
        };
        let mut modes: Vec<MeasuredMode> = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let key = |k: &str| {
                if k.is_empty() {
                    format!("mode[{}]", i + 1)
                } else {
                    format!("mode[{}].{k}", i + 1)
                }
            };
            let t = item
                .as_table()
                .ok_or_else(|| bad(file, key(""), "expected a table"))?;
            for k in t.keys() {
                if !["n", "frequency", "nodes_m"].contains(&k.as_str()) {
                    return Err(bad(
                        file,
                        key(k),
                        "unknown key (known here: n, frequency, nodes_m)",
                    ));
                }
            }
            let n = match t.get("n") {
                None => i + 1,
                Some(toml::Value::Integer(n)) if (1..=MAX_RANK as i64).contains(n) => *n as usize,
                Some(v) => {
                    return Err(bad(
                        file,
                        key("n"),
                        format!("expected a mode rank 1 to {MAX_RANK} (got {v})"),
                    ))
                }
            };
            if let Some(j) = modes.iter().position(|m| m.n == n) {
                return Err(bad(
                    file,
                    key("n"),
                    format!("mode {n} is already given by mode[{}]", j + 1),
                ));
            }
            let f = match t.get("frequency") {
                None => return Err(bad(file, key("frequency"), "missing (a frequency in Hz)")),
                Some(v) => number(v).ok_or_else(|| {
                    bad(
                        file,
                        key("frequency"),
                        format!("expected a number (Hz), found {}", v.type_str()),
                    )
                })?,
            };
            if !(f.is_finite() && f > 0.0) {
                return Err(bad(
                    file,
                    key("frequency"),
                    format!("must be a finite frequency > 0 (Hz) (got {f})"),
                ));
            }
            let nodes_m = match t.get("nodes_m") {
                None => None,
                Some(toml::Value::Array(a)) => {
                    let xs = a
                        .iter()
                        .map(number)
                        .collect::<Option<Vec<f64>>>()
                        .ok_or_else(|| bad(file, key("nodes_m"), "expected numbers (m)"))?;
                    let l = model.conductor.length_m;
                    if let Some(x) = xs.iter().find(|x| !(**x > 0.0 && **x < l)) {
                        return Err(bad(
                            file,
                            key("nodes_m"),
                            format!("node {x} m lies outside the span 0 < x < {l} m"),
                        ));
                    }
                    Some(xs)
                }
                Some(other) => {
                    return Err(bad(
                        file,
                        key("nodes_m"),
                        format!(
                            "expected an array of positions (m), found {}",
                            other.type_str()
                        ),
                    ))
                }
            };
            modes.push(MeasuredMode {
                n,
                frequency_hz: f,
                nodes_m,
            });
        }
        check_plausible(file, model, &modes)?;
        let mut bounds = [[0.0, f64::INFINITY]; NP];
        bounds[Parameter::AxialRigidity.index()][0] = 1e-3 * Parameter::AxialRigidity.of(model);
        match root.get("bounds") {
            None => {}
            Some(toml::Value::Table(t)) => {
                for k in t.keys() {
                    if Parameter::parse(k).is_none() {
                        return Err(bad(
                            file,
                            format!("bounds.{k}"),
                            "unknown key (known here: tension, flexural_rigidity, axial_rigidity)",
                        ));
                    }
                }
                for p in Parameter::ALL {
                    if let Some(v) = t.get(p.key()) {
                        bounds[p.index()] = read_bound(file, p, v, model)?;
                    }
                }
            }
            Some(other) => {
                return Err(bad(
                    file,
                    "bounds",
                    format!("expected a table, found {}", other.type_str()),
                ))
            }
        }
        Ok(Measured {
            file: file.to_string(),
            source,
            modes,
            bounds,
        })
    }
}

fn read_bound(
    file: &str,
    p: Parameter,
    v: &toml::Value,
    model: &Model,
) -> Result<[f64; 2], InputError> {
    let key = format!("bounds.{}", p.key());
    let unit = p.unit();
    let pair = match v.as_array() {
        Some(a) if a.len() == 2 => a,
        _ => {
            return Err(bad(
                file,
                &key,
                format!("expected [lo, hi] in {unit} (hi may be inf)"),
            ))
        }
    };
    let mut out = [0.0; 2];
    for (slot, item) in out.iter_mut().zip(pair) {
        *slot = match (item, p) {
            (toml::Value::String(s), Parameter::FlexuralRigidity) if s == "min" || s == "max" => {
                let layup = model.conductor.layup.as_ref().ok_or_else(|| {
                    bad(
                        file,
                        &key,
                        format!("\"{s}\" needs the model's stranding ([[conductor.layers]])"),
                    )
                })?;
                if s == "min" {
                    layup.flexural_rigidity_min_nm2()
                } else {
                    layup.flexural_rigidity_max_nm2()
                }
            }
            _ => number(item).ok_or_else(|| {
                bad(
                    file,
                    &key,
                    format!(
                        "expected numbers in {unit}{} (got {item})",
                        if p == Parameter::FlexuralRigidity {
                            ", \"min\" or \"max\""
                        } else {
                            ""
                        }
                    ),
                )
            })?,
        };
    }
    let [lo, hi] = out;
    if !(lo.is_finite() && lo >= 0.0) {
        return Err(bad(
            file,
            &key,
            format!("lower bound must be finite and ≥ 0 {unit} (got {lo})"),
        ));
    }
    if hi.is_nan() || hi < lo {
        return Err(bad(
            file,
            &key,
            format!("upper bound must be ≥ the lower (got [{lo}, {hi}])"),
        ));
    }
    Ok(out)
}

/// What to fit and how hard to try.
#[derive(Debug, Clone)]
pub struct Options {
    /// The parameters fitted; the others keep the model's values (default T and EI).
    pub parameters: Vec<Parameter>,
    /// Largest number of Levenberg–Marquardt iterations (default 60).
    pub max_iterations: usize,
    /// Eigen-solve settings of every FE evaluation.
    pub settings: Settings,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            parameters: vec![Parameter::Tension, Parameter::FlexuralRigidity],
            max_iterations: 60,
            settings: Settings::default(),
        }
    }
}

/// A parameter's fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FittedParameter {
    /// Which parameter.
    pub parameter: Parameter,
    /// True when fitted, false when held at the model's value.
    pub fitted: bool,
    /// The model's value (N, N m² or N, see [`Parameter::unit`]).
    pub initial: f64,
    /// The bounded linear least-squares estimate from the pinned formula (same unit; EA is
    /// not in the formula and keeps the model's value).
    pub linear_estimate: f64,
    /// The final value (same unit).
    pub value: f64,
    /// 1σ from the residuals (same unit); `None` when held, at a bound, or when there are
    /// no more modes than free parameters.
    pub sigma: Option<f64>,
    /// Bounds [lo, hi] (same unit).
    pub bounds: [f64; 2],
    /// `Some("lower")` or `Some("upper")` when the final value sits on that bound.
    pub at_bound: Option<&'static str>,
}

/// A measured mode beside the model before and after the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeFit {
    /// Rank (1 = lowest).
    pub n: usize,
    /// Measured frequency (Hz).
    pub measured_hz: f64,
    /// The model's frequency before the fit (Hz).
    pub initial_hz: f64,
    /// The fitted model's frequency (Hz).
    pub fitted_hz: f64,
    /// Measured node positions (m), when given.
    pub measured_nodes_m: Option<Vec<f64>>,
    /// The fitted model's node positions (m).
    pub fitted_nodes_m: Vec<f64>,
}

impl ModeFit {
    /// Relative difference of the model before the fit, initial/measured − 1.
    pub fn initial_difference(&self) -> f64 {
        self.initial_hz / self.measured_hz - 1.0
    }
    /// Relative difference of the fitted model, fitted/measured − 1.
    pub fn fitted_difference(&self) -> f64 {
        self.fitted_hz / self.measured_hz - 1.0
    }
}

/// Outcome of the linear start's QP.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearStart {
    /// clarabel's status, e.g. `Solved`.
    pub status: String,
    /// clarabel's interior-point iterations.
    pub iterations: u32,
    /// True when clarabel's answer was unusable and the exact active-set solution was taken.
    pub fallback: bool,
}

/// A finished fit.
#[derive(Debug, Clone)]
pub struct Fit {
    /// The fitted model: the input with the fitted tension and EI.
    pub model: Model,
    /// Tension, flexural rigidity, axial rigidity (in [`Parameter::ALL`] order).
    pub parameters: Vec<FittedParameter>,
    /// The measured modes, in file order.
    pub modes: Vec<ModeFit>,
    /// The linear start.
    pub linear: LinearStart,
    /// Where the Levenberg–Marquardt loop started: `"model"` or `"linear estimate"`.
    pub started_from: &'static str,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
    /// FE eigen-solves made.
    pub evaluations: usize,
    /// True when the last Gauss–Newton step was below 1e-9 of the parameters' scale.
    pub converged: bool,
    /// Correlation of the T and EI estimates, when both are free and inside their bounds.
    pub correlation: Option<f64>,
    /// True when the Jacobian came from finite differences (models with `[gravity]`).
    pub finite_difference_jacobian: bool,
    /// Notes on what the fit does not cover.
    pub notes: Vec<String>,
}

impl Fit {
    /// RMS of the relative frequency differences before the fit.
    pub fn rms_initial(&self) -> f64 {
        rms(self.modes.iter().map(ModeFit::initial_difference))
    }
    /// RMS of the relative frequency differences after the fit.
    pub fn rms_fitted(&self) -> f64 {
        rms(self.modes.iter().map(ModeFit::fitted_difference))
    }
    /// The fitted value of `p` (unit of [`Parameter::unit`]).
    pub fn value(&self, p: Parameter) -> f64 {
        self.parameters[p.index()].value
    }
}

fn rms(it: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), d| (s + d * d, n + 1));
    if n == 0 {
        0.0
    } else {
        (s / n as f64).sqrt()
    }
}

/// The FE model at one parameter point: frequencies, relative residuals, and their
/// derivatives for the discretised model.
struct Evaluation {
    frequencies_hz: Vec<f64>,
    residuals: Vec<f64>,
    /// ∂rᵢ/∂(T, EI, EA) (1/N, 1/(N m²), 1/N); zero for parameters not differentiated.
    jacobian: Vec<Point>,
    table: ModalTable,
}

impl Evaluation {
    fn cost(&self) -> f64 {
        self.residuals.iter().map(|r| r * r).sum()
    }
}

fn with_parameters(model: &Model, p: Point) -> Model {
    let mut m = model.clone();
    m.conductor.tension_n = p[0];
    m.conductor.flexural_rigidity_nm2 = p[1];
    if m.conductor.axial_rigidity_n.is_some() || p[2] > 0.0 {
        m.conductor.axial_rigidity_n = Some(p[2]);
    }
    m
}

/// ∫ w'² dx and ∫ w''² dx of the DOF vector `u` over the span, element by element: the
/// slope squared by three-point Gauss (exact for the quartic), the linear curvature
/// κ₁ + (κ₂ − κ₁)ξ in closed form, h/3 (κ₁² + κ₁κ₂ + κ₂²); on quintic elements both by
/// five-point Gauss.
fn slope_and_curvature_integrals(sys: &crate::fe::System, u: &[f64]) -> (f64, f64) {
    let g = [
        (0.5 - 0.5 * 0.6f64.sqrt(), 5.0 / 18.0),
        (0.5, 8.0 / 18.0),
        (0.5 + 0.5 * 0.6f64.sqrt(), 5.0 / 18.0),
    ];
    let (mut slope2, mut curv2) = (0.0, 0.0);
    if sys.dofs.element != crate::element::Kind::Cubic {
        // the quintic's quartic slope and cubic curvature squared: five-point Gauss is exact
        for e in 0..sys.mesh.elements() {
            let h = sys.mesh.element_length(e);
            for (xi, wt) in crate::element::gauss5() {
                let (_, s, c) = sys.field_at(u, e, xi);
                slope2 += wt * h * s * s;
                curv2 += wt * h * c * c;
            }
        }
        return (slope2, curv2);
    }
    for e in 0..sys.mesh.elements() {
        let h = sys.mesh.element_length(e);
        let v = sys.element_values(u, e);
        for (xi, wt) in g {
            let d = crate::element::shape_dx(xi, h);
            let s: f64 = d.iter().zip(&v).map(|(a, b)| a * b).sum();
            slope2 += wt * h * s * s;
        }
        let c = |xi: f64| -> f64 {
            crate::element::shape_dxx(xi, h)
                .iter()
                .zip(&v)
                .map(|(a, b)| a * b)
                .sum()
        };
        let (k1, k2) = (c(0.0), c(1.0));
        curv2 += h / 3.0 * (k1 * k1 + k1 * k2 + k2 * k2);
    }
    (slope2, curv2)
}

/// The FE frequencies of the measured modes at `p`, with the modal table behind them.
fn frequencies(
    model: &Model,
    p: Point,
    measured: &Measured,
    settings: &Settings,
) -> Result<(Vec<f64>, ModalTable), SolveError> {
    if p[0] <= 0.0 && p[1] <= 0.0 {
        return Err(SolveError::new(
            "the fit reached T = 0 and EI = 0: a span without stiffness (raise a lower bound)",
        ));
    }
    let top = measured.modes.iter().map(|m| m.n).max().unwrap_or(1);
    let trial = with_parameters(model, p);
    let table = modal_table::analyse(&trial, Request::Lowest(top), settings)?;
    if table.rows.len() < top {
        return Err(SolveError::count_mismatch(
            top,
            table.rows.len(),
            format!(
                "the model has {} modes, the measured file asks for mode {top}",
                table.rows.len()
            ),
        ));
    }
    let f = measured
        .modes
        .iter()
        .map(|m| table.rows[m.n - 1].frequency_hz)
        .collect();
    Ok((f, table))
}

/// What an evaluation needs besides the point: the model, the data, and for the
/// finite-difference Jacobian the free parameters, their scales and bounds.
struct Problem<'a> {
    model: &'a Model,
    measured: &'a Measured,
    settings: &'a Settings,
    free: &'a [Parameter],
    scale: &'a [f64],
    bounds: &'a [[f64; 2]; NP],
}

impl Problem<'_> {
    /// The frequencies and residuals at `p` (one FE solve); the Jacobian is left empty.
    fn evaluate(&self, p: Point, solves: &mut usize) -> Result<Evaluation, SolveError> {
        let (frequencies_hz, table) = frequencies(self.model, p, self.measured, self.settings)?;
        *solves += 1;
        let residuals: Vec<f64> = frequencies_hz
            .iter()
            .zip(&self.measured.modes)
            .map(|(f, m)| f / m.frequency_hz - 1.0)
            .collect();
        Ok(Evaluation {
            frequencies_hz,
            residuals,
            jacobian: Vec::new(),
            table,
        })
    }

    /// Fills in the Jacobian of `e`, evaluated at `p`. Without gravity it is exact
    /// (Hellmann–Feynman, no further solve); with gravity a finite difference in each free
    /// parameter, of step 10⁻⁵ of its scale, central unless a bound is closer than that.
    fn add_jacobian(
        &self,
        p: Point,
        e: &mut Evaluation,
        solves: &mut usize,
    ) -> Result<(), SolveError> {
        let modes = &self.measured.modes;
        let mut jacobian = vec![[0.0; NP]; modes.len()];
        if self.model.gravity.is_none() {
            for (i, m) in modes.iter().enumerate() {
                let f = e.frequencies_hz[i];
                let phi = &e.table.vectors[m.n - 1];
                let mass = e.table.system.m.bilinear(phi, phi);
                let (slope2, curv2) = slope_and_curvature_integrals(&e.table.system, phi);
                // dλ/dp over φᵀMφ, then df = dλ/(8π² f), then relative to the measurement
                let s = 1.0 / (mass * 8.0 * PI * PI * f.max(f64::MIN_POSITIVE) * m.frequency_hz);
                jacobian[i] = [slope2 * s, curv2 * s, 0.0];
            }
        } else {
            let at = |q: Point, solves: &mut usize| {
                *solves += 1;
                frequencies(self.model, q, self.measured, self.settings).map(|r| r.0)
            };
            for (q, sc) in self.free.iter().zip(self.scale) {
                let j = q.index();
                let h = 1e-5 * sc;
                let [lo, hi] = self.bounds[j];
                let (mut a, mut b) = (p, p);
                let (fa, fb, span) = if p[j] - h >= lo && p[j] + h <= hi {
                    a[j] += h;
                    b[j] -= h;
                    (at(a, solves)?, at(b, solves)?, 2.0 * h)
                } else {
                    let step = if p[j] + h <= hi { h } else { -h };
                    a[j] += step;
                    (at(a, solves)?, e.frequencies_hz.clone(), step)
                };
                for (i, m) in modes.iter().enumerate() {
                    jacobian[i][j] = (fa[i] - fb[i]) / span / m.frequency_hz;
                }
            }
        }
        e.jacobian = jacobian;
        Ok(())
    }
}

/// Minimises ½‖A x − b‖² over lo ≤ x ≤ hi for a few variables, exactly: the unconstrained
/// minimiser of every choice of active bounds is tried and the best feasible one kept (the
/// problem is convex, so that is the minimiser). `a` is row-major, m × k, k ≤ 4.
pub fn box_least_squares(a: &[Vec<f64>], b: &[f64], lo: &[f64], hi: &[f64]) -> Vec<f64> {
    let k = lo.len();
    assert!(k <= 4, "box_least_squares is for a handful of variables");
    let cost = |x: &[f64]| -> f64 {
        a.iter()
            .zip(b)
            .map(|(row, bi)| {
                let r: f64 = row.iter().zip(x).map(|(p, q)| p * q).sum::<f64>() - bi;
                r * r
            })
            .sum()
    };
    let mut best: Option<(f64, Vec<f64>)> = None;
    // each variable: 0 free, 1 at lo, 2 at hi
    for code in 0..3usize.pow(k as u32) {
        let mut state = vec![0usize; k];
        let mut c = code;
        for s in state.iter_mut() {
            *s = c % 3;
            c /= 3;
        }
        if state
            .iter()
            .enumerate()
            .any(|(j, s)| *s == 2 && !hi[j].is_finite())
        {
            continue;
        }
        let mut x: Vec<f64> = (0..k)
            .map(|j| match state[j] {
                1 => lo[j],
                2 => hi[j],
                _ => 0.0,
            })
            .collect();
        let free: Vec<usize> = (0..k).filter(|j| state[*j] == 0).collect();
        if !free.is_empty() {
            // normal equations of the free variables, right side with the fixed ones moved over
            let nf = free.len();
            let mut n = vec![vec![0.0; nf]; nf];
            let mut r = vec![0.0; nf];
            for (row, bi) in a.iter().zip(b) {
                let fixed: f64 = (0..k)
                    .filter(|j| state[*j] != 0)
                    .map(|j| row[j] * x[j])
                    .sum();
                for (p, &jp) in free.iter().enumerate() {
                    r[p] += row[jp] * (bi - fixed);
                    for (q, &jq) in free.iter().enumerate() {
                        n[p][q] += row[jp] * row[jq];
                    }
                }
            }
            match solve_small(n, r) {
                Some(sol) => {
                    for (p, &j) in free.iter().enumerate() {
                        x[j] = sol[p];
                    }
                }
                None => continue,
            }
            let tol = |j: usize| 1e-12 * (1.0 + lo[j].abs().max(hi[j].abs().min(1e300)));
            if free
                .iter()
                .any(|&j| x[j] < lo[j] - tol(j) || x[j] > hi[j] + tol(j))
            {
                continue;
            }
            for &j in &free {
                x[j] = x[j].clamp(lo[j], hi[j]);
            }
        }
        let c = cost(&x);
        let better = match &best {
            None => true,
            Some((bc, _)) => c < *bc,
        };
        if better {
            best = Some((c, x));
        }
    }
    best.map(|(_, x)| x).unwrap_or_else(|| lo.to_vec())
}

/// Solves the small symmetric system n x = r by Gaussian elimination with partial pivoting;
/// `None` when it is singular to working precision.
fn solve_small(mut n: Vec<Vec<f64>>, mut r: Vec<f64>) -> Option<Vec<f64>> {
    let k = r.len();
    let scale = n
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(f64::MIN_POSITIVE);
    for c in 0..k {
        let p = (c..k).max_by(|&i, &j| n[i][c].abs().total_cmp(&n[j][c].abs()))?;
        if n[p][c].abs() <= 1e-14 * scale {
            return None;
        }
        n.swap(c, p);
        r.swap(c, p);
        for i in c + 1..k {
            let f = n[i][c] / n[c][c];
            for j in c..k {
                n[i][j] -= f * n[c][j];
            }
            r[i] -= f * r[c];
        }
    }
    let mut x = vec![0.0; k];
    for c in (0..k).rev() {
        let s: f64 = (c + 1..k).map(|j| n[c][j] * x[j]).sum();
        x[c] = (r[c] - s) / n[c][c];
    }
    Some(x)
}

/// The bounded linear least-squares problem of the pinned formula, with rows divided by
/// 2yᵢ so that residuals are relative frequency differences to first order: returns the
/// scaled matrix (m × free), right side, and the column scales.
fn linear_problem(
    model: &Model,
    measured: &Measured,
    free: &[Parameter],
) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
    let c = &model.conductor;
    let (l, m) = (c.length_m, c.mass_per_length_kg_m);
    let fixed = [c.tension_n, c.flexural_rigidity_nm2, 0.0];
    let mut a = Vec::new();
    let mut b = Vec::new();
    for mode in &measured.modes {
        let n = mode.n as f64;
        let y = (mode.frequency_hz * 2.0 * l / n).powi(2) * m;
        let k2 = (n * PI / l).powi(2);
        // EA does not enter the pinned formula: its column is zero
        let full = [1.0 / (2.0 * y), k2 / (2.0 * y), 0.0];
        let mut rhs = 0.5;
        for p in Parameter::ALL {
            if !free.contains(&p) {
                rhs -= full[p.index()] * fixed[p.index()];
            }
        }
        a.push(free.iter().map(|p| full[p.index()]).collect::<Vec<f64>>());
        b.push(rhs);
    }
    let scales: Vec<f64> = (0..free.len())
        .map(|j| {
            a.iter()
                .map(|row: &Vec<f64>| row[j] * row[j])
                .sum::<f64>()
                .sqrt()
        })
        .collect();
    for row in &mut a {
        for (v, s) in row.iter_mut().zip(&scales) {
            *v /= s;
        }
    }
    (a, b, scales)
}

/// Solves min ½‖A u − b‖², lo ≤ u ≤ hi with clarabel: P = AᵀA (upper triangle),
/// q = −Aᵀb, and each finite bound a row of a nonnegative cone.
fn clarabel_box_lsq(
    a: &[Vec<f64>],
    b: &[f64],
    lo: &[f64],
    hi: &[f64],
) -> (Option<Vec<f64>>, String, u32) {
    use clarabel::algebra::CscMatrix;
    use clarabel::solver::{
        DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
    };
    let k = lo.len();
    let (mut pi, mut pj, mut pv) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..k {
        for j in i..k {
            pi.push(i);
            pj.push(j);
            pv.push(a.iter().map(|row| row[i] * row[j]).sum::<f64>());
        }
    }
    let p = CscMatrix::new_from_triplets(k, k, pi, pj, pv);
    let q: Vec<f64> = (0..k)
        .map(|j| -a.iter().zip(b).map(|(row, bi)| row[j] * bi).sum::<f64>())
        .collect();
    // A_c u + s = b_c, s ≥ 0:  −u ≤ −lo,  u ≤ hi
    let (mut ci, mut cj, mut cv, mut cb) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for j in 0..k {
        ci.push(cb.len());
        cj.push(j);
        cv.push(-1.0);
        cb.push(-lo[j]);
        if hi[j].is_finite() {
            ci.push(cb.len());
            cj.push(j);
            cv.push(1.0);
            cb.push(hi[j]);
        }
    }
    let rows = cb.len();
    let ac = CscMatrix::new_from_triplets(rows, k, ci, cj, cv);
    let cones = [NonnegativeConeT(rows)];
    let settings = DefaultSettings {
        verbose: false,
        ..DefaultSettings::default()
    };
    match DefaultSolver::new(&p, &q, &ac, &cb, &cones, settings) {
        Ok(mut solver) => {
            solver.solve();
            let s = &solver.solution;
            let ok = matches!(s.status, SolverStatus::Solved | SolverStatus::AlmostSolved)
                && s.x.iter().all(|v| v.is_finite());
            (
                ok.then(|| s.x.clone()),
                format!("{:?}", s.status),
                s.iterations,
            )
        }
        Err(e) => (None, format!("setup failed: {e}"), 0),
    }
}

/// Fits the free parameters of `model` to `measured`.
pub fn fit(model: &Model, measured: &Measured, options: &Options) -> Result<Fit, Error> {
    let free: Vec<Parameter> = Parameter::ALL
        .into_iter()
        .filter(|p| options.parameters.contains(p))
        .collect();
    if free.is_empty() {
        return Err(Error::Input(InputError::new(
            "command line",
            "--fit",
            "nothing to fit",
        )));
    }
    if measured.modes.len() < free.len() {
        return Err(Error::Input(InputError::new(
            &measured.file,
            "mode",
            format!(
                "{} measured mode(s) cannot determine {} parameters: give more modes or fit fewer (--fit)",
                measured.modes.len(),
                free.len()
            ),
        )));
    }
    if free.contains(&Parameter::AxialRigidity) && model.gravity.is_none() {
        return Err(Error::Input(InputError::new(
            "command line",
            "--fit",
            "axial_rigidity enters the modes only with [gravity] in the model (the sag's stiffening)",
        )));
    }
    let c = &model.conductor;
    let initial: Point = Parameter::ALL.map(|q| q.of(model));
    let bounds = measured.bounds;
    let mut notes = Vec::new();
    if model.gravity.is_some() {
        notes.push(
            "with [gravity]: modes about the sagged state, tension = horizontal tension H, Jacobian by finite differences"
                .to_string(),
        );
    }

    // 1. the linear start (clarabel) of the pinned formula's parameters, in scaled variables
    let lin_free: Vec<Parameter> = free
        .iter()
        .copied()
        .filter(|q| *q != Parameter::AxialRigidity)
        .collect();
    let mut linear = initial;
    let linear_start = if lin_free.is_empty() {
        LinearStart {
            status: "skipped (no parameter of the pinned formula is fitted)".into(),
            iterations: 0,
            fallback: false,
        }
    } else {
        let (a, b, scales) = linear_problem(model, measured, &lin_free);
        let lo: Vec<f64> = lin_free
            .iter()
            .zip(&scales)
            .map(|(p, s)| bounds[p.index()][0] * s)
            .collect();
        let hi: Vec<f64> = lin_free
            .iter()
            .zip(&scales)
            .map(|(p, s)| bounds[p.index()][1] * s)
            .collect();
        let (qp, status, qp_iterations) = clarabel_box_lsq(&a, &b, &lo, &hi);
        let fallback = qp.is_none();
        let u = qp.unwrap_or_else(|| box_least_squares(&a, &b, &lo, &hi));
        for ((p, s), v) in lin_free.iter().zip(&scales).zip(&u) {
            let [l, h] = bounds[p.index()];
            linear[p.index()] = (v / s).clamp(l, h);
        }
        LinearStart {
            status,
            iterations: qp_iterations,
            fallback,
        }
    };

    // 2. Levenberg–Marquardt on the FE model, from the better start; fixed variable scales
    // for the step, the finite differences and the stopping test
    let string_t = {
        let m0 = &measured.modes[0];
        (m0.frequency_hz * 2.0 * c.length_m / m0.n as f64).powi(2) * c.mass_per_length_kg_m
    };
    let top = measured.modes.iter().map(|m| m.n).max().unwrap_or(1) as f64;
    let natural = [
        string_t,
        string_t / (top * PI / c.length_m).powi(2),
        initial[2].max(string_t),
    ];
    let scale: Vec<f64> = free
        .iter()
        .map(|q| linear[q.index()].abs().max(1e-3 * natural[q.index()]))
        .collect();
    let mut evaluations = 0usize;
    let problem = Problem {
        model,
        measured,
        settings: &options.settings,
        free: &free,
        scale: &scale,
        bounds: &bounds,
    };
    let clamp_start = |mut p: Point| {
        for q in Parameter::ALL {
            let [l, h] = bounds[q.index()];
            if free.contains(&q) {
                p[q.index()] = p[q.index()].clamp(l, h);
            }
        }
        p
    };
    let initial_eval = problem.evaluate(initial, &mut evaluations)?;
    let initial_hz = initial_eval.frequencies_hz.clone();
    let model_start = clamp_start(initial);
    let linear_eval = problem.evaluate(linear, &mut evaluations)?;
    let (mut p, mut current, started_from) =
        if model_start == initial && initial_eval.cost() < linear_eval.cost() {
            (initial, initial_eval, "model")
        } else {
            (linear, linear_eval, "linear estimate")
        };
    problem.add_jacobian(p, &mut current, &mut evaluations)?;
    let mut mu: f64 = 1e-4;
    let mut iterations = 0;
    let mut converged = false;
    let mut last_step = f64::INFINITY;
    while iterations < options.max_iterations {
        iterations += 1;
        // scaled Jacobian and the damped, boxed step
        let js: Vec<Vec<f64>> = current
            .jacobian
            .iter()
            .map(|row| {
                free.iter()
                    .zip(&scale)
                    .map(|(q, s)| row[q.index()] * s)
                    .collect()
            })
            .collect();
        let diag: Vec<f64> = (0..free.len())
            .map(|j| {
                js.iter()
                    .map(|r| r[j] * r[j])
                    .sum::<f64>()
                    .sqrt()
                    .max(1e-30)
            })
            .collect();
        let step_lo: Vec<f64> = free
            .iter()
            .zip(&scale)
            .map(|(q, s)| (bounds[q.index()][0] - p[q.index()]) / s)
            .collect();
        let step_hi: Vec<f64> = free
            .iter()
            .zip(&scale)
            .map(|(q, s)| (bounds[q.index()][1] - p[q.index()]) / s)
            .collect();
        let mut accepted = false;
        while mu < 1e12 {
            let mut rows = js.clone();
            let mut rhs: Vec<f64> = current.residuals.iter().map(|r| -r).collect();
            for j in 0..free.len() {
                let mut row = vec![0.0; free.len()];
                row[j] = mu.sqrt() * diag[j];
                rows.push(row);
                rhs.push(0.0);
            }
            let du = box_least_squares(&rows, &rhs, &step_lo, &step_hi);
            last_step = du.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if last_step < 1e-12 {
                break;
            }
            let mut trial = p;
            for ((q, s), d) in free.iter().zip(&scale).zip(&du) {
                let [l, h] = bounds[q.index()];
                trial[q.index()] = (p[q.index()] + s * d).clamp(l, h);
            }
            let c0 = current.cost();
            let mut next = problem.evaluate(trial, &mut evaluations)?;
            // a parabola through S(0), S'(0) = 2 rᵀJδ and S(1) along the step: where S is
            // strongly curved (a large residual, as a sagged mode 1 gives) the Gauss–Newton
            // step overshoots and zig-zags; the parabola's minimum, when well inside the
            // step, is tried as well (the box is convex, so it stays feasible)
            let slope: f64 = 2.0
                * current
                    .residuals
                    .iter()
                    .zip(&current.jacobian)
                    .map(|(r, row)| {
                        r * Parameter::ALL
                            .iter()
                            .map(|q| row[q.index()] * (trial[q.index()] - p[q.index()]))
                            .sum::<f64>()
                    })
                    .sum::<f64>();
            let curvature = next.cost() - c0 - slope;
            if slope < 0.0 && curvature > 0.0 {
                let alpha = -slope / (2.0 * curvature);
                if (0.05..0.8).contains(&alpha) {
                    let mut mid = p;
                    for q in &free {
                        let j = q.index();
                        mid[j] = p[j] + alpha * (trial[j] - p[j]);
                    }
                    let there = problem.evaluate(mid, &mut evaluations)?;
                    if there.cost() < next.cost() {
                        trial = mid;
                        next = there;
                    }
                }
            }
            if next.cost() <= c0 {
                p = trial;
                current = next;
                problem.add_jacobian(p, &mut current, &mut evaluations)?;
                mu = (mu / 5.0).max(1e-12);
                accepted = true;
                break;
            }
            mu *= 4.0;
        }
        if last_step < 1e-9 && mu < 1.0 {
            converged = true;
            break;
        }
        if !accepted {
            // no step lowers S: a stationary point to the resolution of the FE frequencies
            converged = last_step < 1e-6 || mu >= 1e12;
            break;
        }
    }

    // 3. uncertainty from the residuals at the optimum
    let at_bound = |q: Parameter| -> Option<&'static str> {
        let j = free.iter().position(|f| *f == q)?;
        let [l, h] = bounds[q.index()];
        let tol = 1e-9 * scale[j];
        if (p[q.index()] - l).abs() <= tol {
            Some("lower")
        } else if h.is_finite() && (p[q.index()] - h).abs() <= tol {
            Some("upper")
        } else {
            None
        }
    };
    let inner: Vec<Parameter> = free
        .iter()
        .copied()
        .filter(|q| at_bound(*q).is_none())
        .collect();
    let m = measured.modes.len();
    let mut sigma = [None; NP];
    let mut correlation = None;
    if m > inner.len() && !inner.is_empty() {
        let s2 = current.cost() / (m - inner.len()) as f64;
        let k = inner.len();
        let mut n = vec![vec![0.0; k]; k];
        for row in &current.jacobian {
            for (a, qa) in inner.iter().enumerate() {
                for (b, qb) in inner.iter().enumerate() {
                    n[a][b] += row[qa.index()] * row[qb.index()];
                }
            }
        }
        // covariance = s² N⁻¹, column by column
        let mut cov = vec![vec![0.0; k]; k];
        let mut ok = true;
        for col in 0..k {
            let mut e = vec![0.0; k];
            e[col] = 1.0;
            match solve_small(n.clone(), e) {
                Some(x) => {
                    for r in 0..k {
                        cov[r][col] = s2 * x[r];
                    }
                }
                None => ok = false,
            }
        }
        if ok {
            for (a, q) in inner.iter().enumerate() {
                sigma[q.index()] = Some(cov[a][a].max(0.0).sqrt());
            }
            let at = |q: Parameter| inner.iter().position(|x| *x == q);
            if let (Some(a), Some(b)) = (at(Parameter::Tension), at(Parameter::FlexuralRigidity)) {
                let d = (cov[a][a] * cov[b][b]).sqrt();
                correlation = (d > 0.0).then(|| cov[a][b] / d);
            }
        }
    }
    if !converged {
        notes.push(format!(
            "the Levenberg–Marquardt loop stopped after {iterations} iteration(s) without meeting its step test"
        ));
    }

    let parameters = Parameter::ALL
        .into_iter()
        .map(|q| FittedParameter {
            parameter: q,
            fitted: free.contains(&q),
            initial: initial[q.index()],
            linear_estimate: linear[q.index()],
            value: p[q.index()],
            sigma: sigma[q.index()],
            bounds: bounds[q.index()],
            at_bound: at_bound(q),
        })
        .collect();
    let modes = measured
        .modes
        .iter()
        .enumerate()
        .map(|(i, mm)| ModeFit {
            n: mm.n,
            measured_hz: mm.frequency_hz,
            initial_hz: initial_hz[i],
            fitted_hz: current.frequencies_hz[i],
            measured_nodes_m: mm.nodes_m.clone(),
            fitted_nodes_m: current.table.rows[mm.n - 1].nodes_m.clone(),
        })
        .collect();
    Ok(Fit {
        model: with_parameters(model, p),
        parameters,
        modes,
        linear: linear_start,
        started_from,
        iterations,
        evaluations,
        converged,
        correlation,
        finite_difference_jacobian: model.gravity.is_some(),
        notes,
    })
}

/// A number for a model file: rounded to 7 significant digits, written shortest.
pub fn model_number(v: f64) -> String {
    let r: f64 = format!("{v:.6e}").parse().unwrap_or(v);
    let s = format!("{r}");
    if s.contains(['.', 'e', 'E', 'i', 'N']) {
        s
    } else {
        format!("{s}.0")
    }
}

/// The model file `text` with `conductor.tension` and `conductor.flexural_rigidity` set to
/// the fitted values (the parameters fitted only), everything else — comments included —
/// kept. A line is added for `flexural_rigidity` when the file derived EI from diameter and
/// modulus; a header comment says where the values come from. Errors when the file's
/// `[conductor]` is not a plain table with the keys on their own lines.
pub fn updated_model_text(text: &str, fit: &Fit, measured_label: &str) -> Result<String, String> {
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let header = |l: &str| -> Option<String> {
        let t = l.trim();
        let t = t.split('#').next().unwrap_or("").trim();
        (t.starts_with('[') && t.ends_with(']'))
            .then(|| t.trim_matches(|c| c == '[' || c == ']').trim().to_string())
    };
    let key_of = |l: &str| -> Option<String> {
        let t = l.trim_start();
        let (k, _) = t.split_once('=')?;
        let k = k.trim();
        (!k.is_empty() && !k.starts_with('#')).then(|| k.to_string())
    };
    let start = lines
        .iter()
        .position(|l| header(l).as_deref() == Some("conductor"))
        .ok_or("no [conductor] table header in the model file")?;
    let end = (start + 1..lines.len())
        .find(|&i| header(lines[i]).is_some())
        .unwrap_or(lines.len());
    let line_of = |key: &str| (start + 1..end).find(|&i| key_of(lines[i]).as_deref() == Some(key));
    let values: Vec<(Parameter, f64, Option<f64>, f64)> = fit
        .parameters
        .iter()
        .filter(|p| p.fitted)
        .map(|p| (p.parameter, p.value, p.sigma, p.initial))
        .collect();
    let annotate = |p: Parameter, sigma: Option<f64>, was: f64| -> String {
        let s = sigma.map_or(String::new(), |s| {
            format!(" ± {} {} (1σ)", model_number_short(s), p.unit())
        });
        format!("fitted{s}; was {}", model_number_short(was))
    };
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let mut inserted: Vec<String> = Vec::new();
    for (p, v, sigma, was) in &values {
        let note = annotate(*p, *sigma, *was);
        match line_of(p.key()) {
            Some(i) => {
                let l = lines[i];
                let indent: String = l.chars().take_while(|c| c.is_whitespace()).collect();
                let (_, rest) = l.split_once('=').expect("a key line has =");
                // keep the old comment (values here are numbers or "min"/"max": no '#')
                let comment = rest.split_once('#').map(|(_, c)| c.trim_end().trim());
                let eol = if l.ends_with("\r\n") {
                    "\r\n"
                } else if l.ends_with('\n') {
                    "\n"
                } else {
                    ""
                };
                let body = format!("{indent}{} = {}", p.key(), model_number(*v));
                let comment = match comment {
                    Some(c) if !c.is_empty() => format!("{c}; {note}"),
                    _ => note,
                };
                out[i] = format!("{}# {comment}{eol}", padded(&body));
            }
            None => {
                let body = format!("{} = {}", p.key(), model_number(*v));
                inserted.push(format!("{}# {note}\n", padded(&body)));
            }
        }
    }
    if !inserted.is_empty() {
        // after the tension line (or the header), in parameter order
        let i = line_of("tension").unwrap_or(start);
        if !out[i].ends_with('\n') {
            out[i].push('\n');
        }
        for (k, l) in inserted.into_iter().enumerate() {
            out.insert(i + 1 + k, l);
        }
    }
    let summary: Vec<String> = values
        .iter()
        .map(|(p, v, _, _)| format!("{} = {} {}", p.key(), model_number(*v), p.unit()))
        .collect();
    let head = format!(
        "# Updated by `spanfe fit` from the measured frequencies in {measured_label}:\n# {};\n# everything else, comments included, as in the original model (whose comments follow).\n",
        summary.join(", ")
    );
    Ok(head + &out.concat())
}

/// `body` padded to the comment column of the shipped models (26), with at least two spaces.
fn padded(body: &str) -> String {
    let width = (body.chars().count() + 2).max(26);
    format!("{body:<width$}")
}

fn model_number_short(v: f64) -> String {
    let r: f64 = format!("{v:.3e}").parse().unwrap_or(v);
    format!("{r}")
}

/// Largest factor between a measured frequency and the model's own estimate of that mode
/// (the pinned tensioned-beam formula) that a fit accepts: beyond it the tension or EI would
/// have to change by more than 10³, which is a unit slip or a wrong mode number, not a fit.
pub const PLAUSIBLE_FACTOR: f64 = 30.0;

/// A number as written by a person: plain decimal in 10⁻³ … 10⁷, exponent form outside.
fn plain(x: f64) -> String {
    if x != 0.0 && !(1e-3..1e7).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Measured frequencies must rise with the mode number and lie within [`PLAUSIBLE_FACTOR`]
/// of the model's estimate: each failure names the mode.
fn check_plausible(file: &str, model: &Model, modes: &[MeasuredMode]) -> Result<(), InputError> {
    let c = &model.conductor;
    let position = |n: usize| modes.iter().position(|m| m.n == n).map_or(0, |i| i + 1);
    let mut sorted: Vec<&MeasuredMode> = modes.iter().collect();
    sorted.sort_by_key(|m| m.n);
    for w in sorted.windows(2) {
        if w[1].frequency_hz <= w[0].frequency_hz {
            return Err(bad(
                file,
                format!("mode[{}].frequency", position(w[1].n)),
                format!(
                    "mode {} at {} Hz is not above mode {} at {} Hz: frequencies rise with the mode number",
                    w[1].n,
                    plain(w[1].frequency_hz),
                    w[0].n,
                    plain(w[0].frequency_hz)
                ),
            ));
        }
    }
    for m in modes {
        let estimate = crate::analytic::pinned_beam_frequency_hz(
            m.n,
            c.length_m,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        );
        let ratio = m.frequency_hz / estimate;
        if !(ratio.is_finite() && (1.0 / PLAUSIBLE_FACTOR..=PLAUSIBLE_FACTOR).contains(&ratio)) {
            return Err(bad(
                file,
                format!("mode[{}].frequency", position(m.n)),
                format!(
                    "{} Hz for mode {} is {ratio:.3e} times the model's {estimate:.4} Hz: more than a factor {PLAUSIBLE_FACTOR} away (a unit slip or a wrong mode number?)",
                    plain(m.frequency_hz),
                    m.n
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span(extra: &str) -> Model {
        Model::from_toml_str(
            &format!(
                "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 950.0\nflexural_rigidity = 40.0\n\
                 [supports]\nleft = \"pinned\"\nright = \"clamped\"\n{extra}"
            ),
            "t.toml",
        )
        .unwrap()
    }

    /// The taut-span evaluation at (T, EI), EA 0, with its Jacobian.
    fn ev(m: &Model, p: [f64; 2], d: &Measured) -> Evaluation {
        let mut solves = 0;
        let problem = Problem {
            model: m,
            measured: d,
            settings: &Settings::default(),
            free: &[Parameter::Tension, Parameter::FlexuralRigidity],
            scale: &[1.0, 1.0],
            bounds: &d.bounds,
        };
        let point = [p[0], p[1], 0.0];
        let mut e = problem.evaluate(point, &mut solves).unwrap();
        problem.add_jacobian(point, &mut e, &mut solves).unwrap();
        assert_eq!(solves, 1, "the exact Jacobian needs no further solve");
        e
    }

    fn data(count: usize, m: &Model) -> Measured {
        let text: String = (1..=count)
            .map(|n| format!("[[mode]]\nn = {n}\nfrequency = {}\n", 3.0 * n as f64))
            .collect();
        Measured::from_toml_str(&text, "m.toml", m).unwrap()
    }

    #[test]
    fn the_derivatives_of_a_bare_span_add_up_to_its_eigenvalue() {
        // K(T, EI) = T K_T + EI K_E is homogeneous of degree 1: T ∂λ/∂T + EI ∂λ/∂EI = λ
        let m = span("");
        let d = data(6, &m);
        let e = ev(&m, [950.0, 40.0], &d);
        for (i, mm) in d.modes.iter().enumerate() {
            let f = e.frequencies_hz[i];
            let lambda = (2.0 * PI * f).powi(2);
            // back from ∂r/∂p to ∂λ/∂p
            let to_lambda = 8.0 * PI * PI * f * mm.frequency_hz;
            let sum = (950.0 * e.jacobian[i][0] + 40.0 * e.jacobian[i][1]) * to_lambda;
            assert!(
                (sum / lambda - 1.0).abs() < 1e-9,
                "mode {}: {sum} vs {lambda}",
                mm.n
            );
        }
    }

    #[test]
    fn the_jacobian_matches_central_differences_with_devices() {
        // a fixed mesh makes the FE frequencies smooth in (T, EI)
        let m = span(
            "[mesh]\nelements = 60\n[[attachments]]\nposition = 2.0\nmass = 0.383\n\
             absorber = { mass = 0.2, stiffness = 800.0 }\n",
        );
        let d = data(5, &m);
        let p = [950.0, 40.0];
        let e = ev(&m, p, &d);
        for j in 0..2 {
            let h = 1e-4 * p[j];
            let (mut a, mut b) = (p, p);
            a[j] += h;
            b[j] -= h;
            let ra = ev(&m, a, &d).residuals;
            let rb = ev(&m, b, &d).residuals;
            for i in 0..d.modes.len() {
                let fd = (ra[i] - rb[i]) / (2.0 * h);
                let an = e.jacobian[i][j];
                assert!(
                    (fd - an).abs() <= 1e-6 * an.abs() + 1e-14,
                    "mode {} param {j}: {an} vs {fd}",
                    i + 1
                );
            }
        }
    }

    #[test]
    fn box_least_squares_finds_the_constrained_minimum() {
        // min (x−3)² + (y+1)² on [0, 2] × [0, 5]: (2, 0)
        let a = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        let x = box_least_squares(&a, &[3.0, -1.0], &[0.0, 0.0], &[2.0, 5.0]);
        assert_eq!(x, vec![2.0, 0.0]);
        // coupled columns: the unconstrained minimiser is (1, 1), feasible
        let a = vec![vec![1.0, 1.0], vec![1.0, -1.0], vec![2.0, 0.5]];
        let b = vec![2.0, 0.0, 2.5];
        let x = box_least_squares(&a, &b, &[0.0, 0.0], &[f64::INFINITY; 2]);
        assert!(
            (x[0] - 1.0).abs() < 1e-12 && (x[1] - 1.0).abs() < 1e-12,
            "{x:?}"
        );
        // and clarabel agrees on a case with an active bound
        let (u, status, _) = clarabel_box_lsq(&a, &b, &[1.2, 0.0], &[2.0, 3.0]);
        let exact = box_least_squares(&a, &b, &[1.2, 0.0], &[2.0, 3.0]);
        let u = u.unwrap_or_else(|| panic!("clarabel: {status}"));
        assert!((u[0] - exact[0]).abs() < 1e-6 && (u[1] - exact[1]).abs() < 1e-6);
        assert_eq!(exact[0], 1.2);
    }

    #[test]
    fn model_numbers_round_to_seven_digits_and_stay_floats() {
        assert_eq!(model_number(1060.11312345), "1060.113");
        assert_eq!(model_number(900.0), "900.0");
        assert_eq!(model_number(24.408641), "24.40864");
    }
}
