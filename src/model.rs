//! The model file: a TOML description of one conductor span and what it carries, read and
//! checked into a [`Model`] whose every number is known to be physically meaningful.
//!
//! Reading is strict: unknown keys are errors, every value is range-checked, and each error
//! names the file, the dotted key and the reason in one line (syntax errors give
//! `line:column`). Integers are accepted wherever a real number is expected.
//!
//! ```
//! let text = r#"
//! name = "demo"
//! [conductor]
//! length = 10.0
//! mass_per_length = 1.0
//! tension = 1000.0
//! flexural_rigidity = 10.0
//! [supports]
//! left = "pinned"
//! right = "clamped"
//! [[attachments]]
//! position = 2.5
//! mass = 0.2
//! "#;
//! let model = spanfe::model::Model::from_toml_str(text, "demo.toml").unwrap();
//! assert_eq!(model.attachments.len(), 1);
//! assert_eq!(model.conductor.flexural_rigidity_nm2, 10.0);
//! ```

use crate::error::InputError;
use std::path::Path;

/// How an end of the span is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Support {
    /// Displacement held, rotation free (simply supported).
    Pinned,
    /// Displacement and rotation held.
    Clamped,
}

impl Support {
    /// The spelling used in model files.
    pub fn as_str(self) -> &'static str {
        match self {
            Support::Pinned => "pinned",
            Support::Clamped => "clamped",
        }
    }
}

/// The conductor's properties, resolved to the rigidities the element uses.
#[derive(Debug, Clone, PartialEq)]
pub struct Conductor {
    /// Span length, support to support (m).
    pub length_m: f64,
    /// Mass per unit length (kg/m).
    pub mass_per_length_kg_m: f64,
    /// Tension (N); the horizontal component at the supports when gravity prestress is on.
    pub tension_n: f64,
    /// Outer diameter (m), when given.
    pub diameter_m: Option<f64>,
    /// Young's modulus (Pa), when given.
    pub youngs_modulus_pa: Option<f64>,
    /// Bending stiffness EI (N m²): `flexural_rigidity`, or E·π·D⁴/64 of a solid circle.
    pub flexural_rigidity_nm2: f64,
    /// Axial stiffness EA (N): `axial_rigidity`, or E·π·D²/4, or the layup's; `None` when
    /// none of them is given.
    pub axial_rigidity_n: Option<f64>,
    /// The stranding, when the file gives `[[conductor.layers]]` (see [`crate::layup`]).
    pub layup: Option<crate::layup::Layup>,
}

/// Mesh controls. Without them the engine picks the mesh from the modes asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshSettings {
    /// Fixed number of elements, overriding the automatic choice.
    pub elements: Option<usize>,
    /// Target relative frequency error of the highest mode of interest (default
    /// [`MeshSettings::DEFAULT_TOLERANCE`]).
    pub tolerance: f64,
    /// Put a mesh node at every attachment and force position (default true). When false the
    /// devices couple through the element shape functions wherever they fall.
    pub align_to_devices: bool,
    /// The element as asked for (`element = "auto" | "cubic" | "quintic"`): `None` is
    /// `"auto"`, the default, which takes the quintic wherever its error estimate is derived
    /// and the cubic elsewhere ([`crate::mesh::element_of`] says which one a model gets); on a
    /// sagged (`[gravity]`) span it is the frame element's transverse field.
    pub element: Option<crate::element::Kind>,
}

impl MeshSettings {
    /// Default target relative frequency error of the automatic mesh.
    pub const DEFAULT_TOLERANCE: f64 = 1e-7;
    /// Most elements a mesh may have, fixed or automatic: beyond it the Hermite stiffness's
    /// conditioning (∝ h⁻⁴) costs more digits than the finer mesh gains.
    pub const MAX_ELEMENTS: usize = 200_000;
}

impl MeshSettings {
    /// A fixed element count as the `[mesh]` key `elements` (or `--elements`) accepts it:
    /// 1 to [`MeshSettings::MAX_ELEMENTS`]; otherwise the reason it is refused.
    pub fn check_elements(n: i64) -> Result<usize, String> {
        if (1..=Self::MAX_ELEMENTS as i64).contains(&n) {
            Ok(n as usize)
        } else {
            Err(format!(
                "must be between 1 and {} (got {n}): beyond that round-off outgrows the gain",
                Self::MAX_ELEMENTS
            ))
        }
    }

    /// A target relative frequency error as the `[mesh]` key `tolerance` (or `--tolerance`)
    /// accepts it: in (0, 0.1); otherwise the reason it is refused.
    pub fn check_tolerance(tol: f64) -> Result<f64, String> {
        if tol > 0.0 && tol < 0.1 {
            Ok(tol)
        } else {
            Err(format!(
                "must be in (0, 0.1): a relative frequency error (got {tol})"
            ))
        }
    }
}

impl Default for MeshSettings {
    fn default() -> Self {
        Self {
            elements: None,
            tolerance: Self::DEFAULT_TOLERANCE,
            align_to_devices: true,
            element: None,
        }
    }
}

/// A suspended spring–mass–damper hanging from the conductor.
#[derive(Debug, Clone, PartialEq)]
pub struct Absorber {
    /// Suspended mass (kg).
    pub mass_kg: f64,
    /// Spring stiffness between conductor and mass (N/m).
    pub stiffness_n_m: f64,
    /// Viscous dashpot in parallel with the spring (N s/m).
    pub damping_n_s_m: f64,
}

impl Absorber {
    /// Natural frequency of the absorber on a fixed base (Hz): √(k/m)/2π.
    pub fn natural_frequency_hz(&self) -> f64 {
        (self.stiffness_n_m / self.mass_kg).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

/// A device on the conductor: a point mass, a suspended absorber, or both (a robot).
#[derive(Debug, Clone, PartialEq)]
pub struct Attachment {
    /// Label used in reports (`attachment N` when the file gives none).
    pub name: String,
    /// Position from the left support (m), strictly inside the span.
    pub position_m: f64,
    /// Mass carried rigidly by the conductor (kg), 0 when absent.
    pub mass_kg: f64,
    /// Suspended absorber, when present.
    pub absorber: Option<Absorber>,
    /// How the device travels during a transient (`motion = { … }`); `None` for a device
    /// that stays at `position_m`. Every other analysis uses `position_m`.
    pub motion: Option<Motion>,
}

/// The path of a moving device in a transient (`[[attachments]] motion = { … }`).
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// `motion = { speed, to, from, start }`: at `from_m` until `start_s`, then towards
    /// `to_m` at `speed_m_s`, and at `to_m` from its arrival on.
    Travel {
        /// Speed (m/s), > 0 (the rig's mapping run: 0.5 m/min = 0.00833 m/s).
        speed_m_s: f64,
        /// Start position (m); the attachment's `position` when the file gives no `from`.
        from_m: f64,
        /// End position (m).
        to_m: f64,
        /// Time the move begins (s), ≥ 0 (default 0).
        start_s: f64,
    },
    /// `motion = { steps = [[t₀, x₀], [t₁, x₁], …] }`: at `position` until t₀, then at xᵢ
    /// for tᵢ ≤ t < tᵢ₊₁ (s, m); times strictly increasing from ≥ 0.
    Steps(Vec<(f64, f64)>),
}

impl Motion {
    /// Position (m) at time `t_s` (s) of a device whose `position` is `rest_m` (m).
    pub fn position_at(&self, t_s: f64, rest_m: f64) -> f64 {
        match self {
            Motion::Travel {
                speed_m_s,
                from_m,
                to_m,
                start_s,
            } => {
                let run = speed_m_s * (t_s - start_s).max(0.0);
                let gap = to_m - from_m;
                if run >= gap.abs() {
                    *to_m
                } else {
                    from_m + run.copysign(gap)
                }
            }
            Motion::Steps(steps) => steps
                .iter()
                .take_while(|(t, _)| *t <= t_s)
                .last()
                .map_or(rest_m, |(_, x)| *x),
        }
    }
}

/// The conductor's own damping.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Damping {
    /// Viscous ratio applied to every mode of the conductor (dimensionless).
    pub modal_ratio: Option<f64>,
    /// Rayleigh mass coefficient α of C = αM + βK (1/s).
    pub rayleigh_alpha: Option<f64>,
    /// Rayleigh stiffness coefficient β of C = αM + βK (s).
    pub rayleigh_beta: Option<f64>,
    /// Hysteretic loss factor η on the bending stiffness (harmonic analysis only).
    pub loss_factor: Option<f64>,
}

/// Gravity prestress settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Gravity {
    /// Gravitational acceleration (m/s²).
    pub g_m_s2: f64,
}

/// A harmonic point force F = amplitude · sin(2π f t).
#[derive(Debug, Clone, PartialEq)]
pub struct Force {
    /// Position from the left support (m), strictly inside the span.
    pub position_m: f64,
    /// Amplitude (N).
    pub amplitude_n: f64,
    /// Frequency (Hz).
    pub frequency_hz: f64,
}

/// A validated model: every quantity is finite and in its physical range.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Title of the model.
    pub name: String,
    /// The file the model was read from (for messages), or a label.
    pub source: String,
    /// The conductor.
    pub conductor: Conductor,
    /// Left end (x = 0).
    pub left: Support,
    /// Right end (x = L).
    pub right: Support,
    /// Mesh controls.
    pub mesh: MeshSettings,
    /// Devices on the conductor, in file order.
    pub attachments: Vec<Attachment>,
    /// Conductor damping, when given.
    pub damping: Option<Damping>,
    /// Gravity prestress, when given.
    pub gravity: Option<Gravity>,
    /// Harmonic point forces.
    pub forces: Vec<Force>,
    /// Stockbridge dampers (`[[attachments]]` with `stockbridge = { … }`), in file order.
    /// Their arm tips are unknowns of every system ([`crate::fe::coupling`]); the Aeolian
    /// energy balance and `spanfe damper` use their impedance.
    pub stockbridges: Vec<crate::aeolian::StockbridgeDevice>,
    /// The `[aeolian]` table, when given.
    pub aeolian: Option<crate::aeolian::Settings>,
}

impl Model {
    /// Reads and checks a model file.
    pub fn from_file(path: &Path) -> Result<Model, InputError> {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| InputError::new(&label, "", format!("cannot read the file: {e}")))?;
        Self::from_toml_str(&text, &label)
    }

    /// Parses and checks model text; `source` names the file in error messages.
    pub fn from_toml_str(text: &str, source: &str) -> Result<Model, InputError> {
        let root: toml::Table = text
            .parse::<toml::Table>()
            .map_err(|e| syntax_error(source, text, &e))?;
        let mut top = Fields::new(
            source,
            "",
            &root,
            &[
                "name",
                "conductor",
                "supports",
                "mesh",
                "attachments",
                "damping",
                "gravity",
                "forces",
                "aeolian",
            ],
        )?;
        let name = top.string("name")?.unwrap_or_else(|| file_stem(source));
        let conductor = read_conductor(&mut top.required_table(
            "conductor",
            &[
                "length",
                "mass_per_length",
                "tension",
                "diameter",
                "youngs_modulus",
                "flexural_rigidity",
                "axial_rigidity",
                "layers",
            ],
        )?)?;
        let (left, right) = {
            let mut s = top.required_table("supports", &["left", "right"])?;
            let left = read_support(&mut s, "left")?;
            let right = read_support(&mut s, "right")?;
            (left, right)
        };
        let mesh = match top.table(
            "mesh",
            &["elements", "tolerance", "align_to_devices", "element"],
        )? {
            Some(mut t) => read_mesh(&mut t)?,
            None => MeshSettings::default(),
        };
        let mut attachments = Vec::new();
        let mut stockbridges = Vec::new();
        for (i, mut t) in top
            .array_of_tables(
                "attachments",
                &[
                    "name",
                    "position",
                    "mass",
                    "absorber",
                    "motion",
                    "stockbridge",
                ],
            )?
            .into_iter()
            .enumerate()
        {
            if t.get("stockbridge").is_some() {
                stockbridges.push(read_stockbridge(&mut t, i, conductor.length_m)?);
            } else {
                let a = read_attachment(&mut t, i, conductor.length_m)?;
                // reports, tracking and `--robot NAME` pick a device by name: two alike are
                // ambiguous
                if let Some(j) = attachments
                    .iter()
                    .position(|b: &Attachment| b.name == a.name)
                {
                    return Err(t.error(
                        "name",
                        &format!(
                            "\"{}\" is also the name of attachments[{}]: every attachment needs its own name",
                            a.name,
                            j + 1
                        ),
                    ));
                }
                attachments.push(a);
            }
        }
        let damping = match top.table(
            "damping",
            &[
                "modal_ratio",
                "rayleigh_alpha",
                "rayleigh_beta",
                "loss_factor",
            ],
        )? {
            Some(mut t) => Some(read_damping(&mut t)?),
            None => None,
        };
        let gravity = match top.table("gravity", &["g"])? {
            Some(mut t) => {
                let g = t.required_f64("g")?;
                t.check(g > 0.0, "g", g, "must be > 0 (m/s²)")?;
                Some(Gravity { g_m_s2: g })
            }
            None => None,
        };
        let mut forces = Vec::new();
        for mut t in top.array_of_tables("forces", &["position", "amplitude", "frequency"])? {
            let position = t.required_f64("position")?;
            t.check_inside("position", position, conductor.length_m)?;
            let amplitude = t.required_f64("amplitude")?;
            let frequency = t.required_f64("frequency")?;
            t.check(frequency > 0.0, "frequency", frequency, "must be > 0 (Hz)")?;
            forces.push(Force {
                position_m: position,
                amplitude_n: amplitude,
                frequency_hz: frequency,
            });
        }
        let aeolian = match top.table("aeolian", AEOLIAN_KEYS)? {
            Some(mut t) => Some(read_aeolian(
                &mut t,
                &conductor,
                &attachments,
                !stockbridges.is_empty(),
            )?),
            None => None,
        };
        let model = Model {
            name,
            source: source.to_string(),
            conductor,
            left,
            right,
            mesh,
            attachments,
            damping,
            gravity,
            forces,
            stockbridges,
            aeolian,
        };
        if model.gravity.is_some() {
            // gravity prestress needs EA and a horizontal tension
            requirements(&model)?;
        }
        quintic_requirements(&model)?;
        Ok(model)
    }

    /// Total mass of the conductor between the supports (kg).
    pub fn span_mass_kg(&self) -> f64 {
        self.conductor.mass_per_length_kg_m * self.conductor.length_m
    }

    /// Number of suspended absorbers (each adds one degree of freedom).
    pub fn absorber_count(&self) -> usize {
        self.attachments
            .iter()
            .filter(|a| a.absorber.is_some())
            .count()
    }

    /// Number of device unknowns: one per absorber, and per Stockbridge damper its arm
    /// tips' (w, and θ where the tip has rotary inertia): each adds a mode to the spectrum.
    pub fn device_unknown_count(&self) -> usize {
        self.absorber_count()
            + self
                .stockbridges
                .iter()
                .flat_map(|s| s.damper.arms)
                .map(|a| if a.matrices().rotation { 2 } else { 1 })
                .sum::<usize>()
    }

    /// True for a span with no devices.
    pub fn is_bare(&self) -> bool {
        self.attachments.is_empty()
    }
}

fn file_stem(source: &str) -> String {
    Path::new(source)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| source.to_string())
}

/// Turns a TOML syntax error into `file:line:col: message`.
fn syntax_error(source: &str, text: &str, e: &toml::de::Error) -> InputError {
    let key = match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!("{line}:{col}")
        }
        None => String::new(),
    };
    let reason = format!("TOML syntax error: {}", e.message().trim());
    // `file:line:col: reason`, the form editors jump to
    let file = if key.is_empty() {
        source.to_string()
    } else {
        format!("{source}:{key}")
    };
    InputError {
        file,
        key: String::new(),
        reason,
    }
}

/// What `conductor.flexural_rigidity` asks for.
enum GivenEi {
    Value(f64),
    LayupMin,
    LayupMax,
}

/// The inputs gravity prestress needs, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prestressing {
    /// Gravitational acceleration (m/s²).
    pub g_m_s2: f64,
    /// Axial rigidity EA (N).
    pub axial_rigidity_n: f64,
    /// Horizontal tension H at the supports (N).
    pub horizontal_tension_n: f64,
}

/// Checks that `model` may use the element its `[mesh] element` names: an explicit
/// `"quintic"` is refused (a `mesh.element` input error) where [`quintic_refusal`] gives a
/// reason; `"auto"` takes the cubic there instead.
pub fn quintic_requirements(model: &Model) -> Result<(), InputError> {
    if model.mesh.element != Some(crate::element::Kind::Quintic) {
        return Ok(());
    }
    match quintic_refusal(model) {
        Some(why) => Err(InputError::new(&model.source, "mesh.element", why)),
        None => Ok(()),
    }
}

/// Why the error estimate does not cover `model`, or `None` where it does. A conductor
/// without bending (EI = 0) has no boundary layer to grade into: a point mass, an absorber
/// or a Stockbridge damper puts a kink (a jump in slope) in its modes (and, sagged, in its
/// static state), which the C¹ Hermite elements cannot follow at a node. A point mass or an
/// absorber on a node is a slope hinge ([`crate::fe::dofs::hinged`]: the two sides have their
/// own slopes) and the estimate holds; what remains uncovered is a Stockbridge damper and a
/// device off the nodes (`align_to_devices = false`). (A clamp holds no slope without
/// bending: it is a pin, [`crate::fe::dofs`].) Tables then say the frequencies are not
/// within the tolerance.
pub fn estimate_gap(model: &Model) -> Option<&'static str> {
    if model.conductor.flexural_rigidity_nm2 > 0.0 {
        return None;
    }
    let devices = model
        .attachments
        .iter()
        .any(|a| a.mass_kg > 0.0 || a.absorber.is_some());
    if !model.stockbridges.is_empty() {
        return Some(
            "without bending (EI = 0) a Stockbridge damper's kink in the mode is not in the \
             error estimate",
        );
    }
    if devices && !model.mesh.align_to_devices {
        return Some(
            "without bending (EI = 0) the kink of a device inside an element is not in the \
             error estimate (keep align_to_devices = true)",
        );
    }
    None
}

/// Why `model` cannot use the quintic element, or `None` where it can: its error estimate
/// (taut, and sagged with [`crate::frame::quintic`]) covers clamps and devices on the nodes,
/// not (yet) Stockbridge clamps or devices off the nodes.
pub fn quintic_refusal(model: &Model) -> Option<&'static str> {
    if !model.stockbridges.is_empty() {
        return Some(
            "\"quintic\" has no error estimate yet for a Stockbridge damper's clamp (its moment \
             bends the conductor inside an element differently): use \"cubic\" or \"auto\"",
        );
    }
    if !model.mesh.align_to_devices && !model.attachments.is_empty() {
        return Some(
            "\"quintic\" has no error estimate yet for devices off the nodes: keep \
             align_to_devices = true, or use \"cubic\" or \"auto\"",
        );
    }
    None
}

/// Checks that `model` can be prestressed by gravity: a `[gravity]` table, an axial
/// rigidity and a positive tension. Each failure names the key to fix.
pub fn requirements(model: &Model) -> Result<Prestressing, InputError> {
    let g = model.gravity.as_ref().ok_or_else(|| {
        InputError::new(
            &model.source,
            "gravity",
            "missing table [gravity]: the static sag needs g (m/s²), e.g. `[gravity]` with `g = 9.81`",
        )
    })?;
    let c = &model.conductor;
    let ea = c.axial_rigidity_n.ok_or_else(|| {
        InputError::new(
            &model.source,
            "conductor.axial_rigidity",
            "missing: gravity prestress needs the axial rigidity EA (N); give axial_rigidity, or both diameter and youngs_modulus",
        )
    })?;
    if c.tension_n <= 0.0 {
        return Err(InputError::new(
            &model.source,
            "conductor.tension",
            format!(
                "must be > 0 with [gravity]: it is the horizontal tension at the supports (got {})",
                c.tension_n
            ),
        ));
    }
    Ok(Prestressing {
        g_m_s2: g.g_m_s2,
        axial_rigidity_n: ea,
        horizontal_tension_n: c.tension_n,
    })
}

/// Reads `[[conductor.layers]]`, centre outwards, into a checked layup.
fn read_layup(t: &mut Fields<'_>) -> Result<Option<crate::layup::Layup>, InputError> {
    use crate::layup::{density, Lay, Layer, Layup};
    let tables = t.array_of_tables(
        "layers",
        &[
            "wires",
            "wire_diameter",
            "youngs_modulus",
            "material",
            "density",
            "lay_ratio",
            "lay_angle",
        ],
    )?;
    if tables.is_empty() {
        return Ok(None);
    }
    let mut layers = Vec::new();
    for mut l in tables {
        let wires = match l.integer("wires")? {
            Some(n) if (1..=1000).contains(&n) => n as usize,
            Some(n) => return Err(l.error("wires", &format!("must be 1 to 1000 (got {n})"))),
            None => return Err(l.error("wires", "missing (an integer is required)")),
        };
        let d = l.required_f64("wire_diameter")?;
        l.check(d > 0.0, "wire_diameter", d, "must be > 0 (m)")?;
        let e = l.required_f64("youngs_modulus")?;
        l.check(e > 0.0, "youngs_modulus", e, "must be > 0 (Pa)")?;
        let rho = match (l.string("material")?, l.f64("density")?) {
            (_, Some(rho)) => {
                l.check(rho > 0.0, "density", rho, "must be > 0 (kg/m³)")?;
                rho
            }
            (Some(name), None) => density::of_material(&name).ok_or_else(|| {
                l.error(
                    "material",
                    &format!(
                        "unknown material \"{name}\": \"aluminium\" or \"steel\", or give density"
                    ),
                )
            })?,
            (None, None) => {
                return Err(l.error(
                    "density",
                    "missing: give material (\"aluminium\" | \"steel\") or density (kg/m³)",
                ))
            }
        };
        let lay = match (l.f64("lay_ratio")?, l.f64("lay_angle")?) {
            (Some(_), Some(_)) => {
                return Err(l.error("lay_angle", "give lay_ratio or lay_angle, not both"))
            }
            (Some(k), None) => Lay::Ratio(k),
            (None, Some(deg)) => Lay::Angle(deg.to_radians()),
            (None, None) => Lay::Straight,
        };
        layers.push(Layer::new(wires, d, e, rho, lay));
    }
    Layup::new(layers)
        .map(Some)
        .map_err(|reason| t.error("layers", &reason))
}

fn read_conductor(t: &mut Fields<'_>) -> Result<Conductor, InputError> {
    let layup = read_layup(t)?;
    let length = t.required_f64("length")?;
    let mass = match (t.f64("mass_per_length")?, &layup) {
        (Some(m), _) => m,
        (None, Some(l)) => l.mass_per_length_kg_m(),
        (None, None) => t.required_f64("mass_per_length")?,
    };
    let tension = t.required_f64("tension")?;
    let diameter = t.f64("diameter")?;
    let modulus = t.f64("youngs_modulus")?;
    let given_ei = match t.get("flexural_rigidity") {
        Some(toml::Value::String(s)) => match (s.as_str(), &layup) {
            ("min", Some(_)) => Some(GivenEi::LayupMin),
            ("max", Some(_)) => Some(GivenEi::LayupMax),
            ("min" | "max", None) => {
                return Err(t.error(
                    "flexural_rigidity",
                    &format!("\"{s}\" needs the stranding: add [[conductor.layers]]"),
                ))
            }
            _ => {
                return Err(t.error(
                    "flexural_rigidity",
                    &format!("expected a number (N m²), \"min\" or \"max\" (got \"{s}\")"),
                ))
            }
        },
        _ => t.f64("flexural_rigidity")?.map(GivenEi::Value),
    };
    let given_ea = t.f64("axial_rigidity")?;
    // a subnormal value (below 2.2e-308) has lost its precision and overflows every
    // quantity divided by it: refuse it rather than size a mesh or a matrix from it
    for (key, v) in [
        ("length", Some(length)),
        ("mass_per_length", Some(mass)),
        ("tension", Some(tension)),
        ("diameter", diameter),
        ("youngs_modulus", modulus),
        ("axial_rigidity", given_ea),
        (
            "flexural_rigidity",
            match &given_ei {
                Some(GivenEi::Value(v)) => Some(*v),
                _ => None,
            },
        ),
    ] {
        if let Some(v) = v {
            t.check(
                v == 0.0 || v.is_normal(),
                key,
                v,
                "must be 0 or of magnitude at least 2.2e-308 (a subnormal number has no precision left)",
            )?;
        }
    }
    t.check(length > 0.0, "length", length, "must be > 0 (m)")?;
    t.check(mass > 0.0, "mass_per_length", mass, "must be > 0 (kg/m)")?;
    t.check(tension >= 0.0, "tension", tension, "must be ≥ 0 (N)")?;
    if let Some(d) = diameter {
        t.check(d > 0.0, "diameter", d, "must be > 0 (m)")?;
    }
    if let Some(e) = modulus {
        t.check(e > 0.0, "youngs_modulus", e, "must be > 0 (Pa)")?;
    }
    // the layup supplies only what the file leaves out: a homogeneous E with a diameter
    // still means the solid circle, as without a layup
    let diameter = diameter.or(layup.as_ref().map(|l| l.outer_diameter_m()));
    let solid = |power: i32, divisor: f64| match (diameter, modulus) {
        (Some(d), Some(e)) => Some(e * std::f64::consts::PI * d.powi(power) / divisor),
        _ => None,
    };
    let ei = match (given_ei, &layup) {
        (Some(GivenEi::Value(ei)), _) => {
            t.check(ei >= 0.0, "flexural_rigidity", ei, "must be ≥ 0 (N m²)")?;
            ei
        }
        (Some(GivenEi::LayupMin), Some(l)) => l.flexural_rigidity_min_nm2(),
        (Some(GivenEi::LayupMax), Some(l)) => l.flexural_rigidity_max_nm2(),
        _ => solid(4, 64.0).ok_or_else(|| {
            t.error(
                "flexural_rigidity",
                "missing: give flexural_rigidity (N m², or \"min\"/\"max\" with [[conductor.layers]]), or both diameter and youngs_modulus",
            )
        })?,
    };
    let ea = match given_ea {
        Some(ea) => {
            t.check(ea > 0.0, "axial_rigidity", ea, "must be > 0 (N)")?;
            Some(ea)
        }
        None => solid(2, 4.0).or(layup.as_ref().map(|l| l.axial_rigidity_n())),
    };
    // E·π·D⁴/64 of finite E and D can still overflow (E = 1e308)
    if !ei.is_finite() || ea.is_some_and(|ea| !ea.is_finite()) {
        return Err(t.error(
            "youngs_modulus",
            "the rigidities E·π·D⁴/64 and E·π·D²/4 overflow double precision: check youngs_modulus and diameter",
        ));
    }
    if tension <= 0.0 && ei <= 0.0 {
        return Err(t.error(
            "tension",
            "tension and flexural rigidity are both zero: the span has no stiffness",
        ));
    }
    Ok(Conductor {
        length_m: length,
        mass_per_length_kg_m: mass,
        tension_n: tension,
        diameter_m: diameter,
        youngs_modulus_pa: modulus,
        flexural_rigidity_nm2: ei,
        axial_rigidity_n: ea,
        layup,
    })
}

fn read_support(t: &mut Fields<'_>, key: &str) -> Result<Support, InputError> {
    match t.required_string(key)?.as_str() {
        "pinned" => Ok(Support::Pinned),
        "clamped" => Ok(Support::Clamped),
        other => Err(t.error(
            key,
            &format!("unknown support \"{other}\": expected \"pinned\" or \"clamped\""),
        )),
    }
}

fn read_mesh(t: &mut Fields<'_>) -> Result<MeshSettings, InputError> {
    let elements = match t.integer("elements")? {
        Some(n) => Some(MeshSettings::check_elements(n).map_err(|why| t.error("elements", &why))?),
        None => None,
    };
    let tolerance = match t.f64("tolerance")? {
        Some(tol) => {
            MeshSettings::check_tolerance(tol).map_err(|why| t.error("tolerance", &why))?
        }
        None => MeshSettings::DEFAULT_TOLERANCE,
    };
    let align = t.boolean("align_to_devices")?.unwrap_or(true);
    let element = match t.string("element")? {
        Some(name) => crate::element::Kind::from_choice(&name).ok_or_else(|| {
            t.error(
                "element",
                &format!("unknown element \"{name}\": expected \"auto\", \"cubic\" or \"quintic\""),
            )
        })?,
        None => None,
    };
    Ok(MeshSettings {
        elements,
        tolerance,
        align_to_devices: align,
        element,
    })
}

fn read_attachment(
    t: &mut Fields<'_>,
    index: usize,
    length: f64,
) -> Result<Attachment, InputError> {
    let name = t
        .string("name")?
        .unwrap_or_else(|| format!("attachment {}", index + 1));
    let position = t.required_f64("position")?;
    t.check_inside("position", position, length)?;
    let mass = match t.f64("mass")? {
        Some(m) => {
            t.check(m > 0.0, "mass", m, "must be > 0 (kg)")?;
            m
        }
        None => 0.0,
    };
    let absorber = match t.table("absorber", &["mass", "stiffness", "damping"])? {
        Some(mut a) => {
            let m = a.required_f64("mass")?;
            a.check(m > 0.0, "mass", m, "must be > 0 (kg)")?;
            let k = a.required_f64("stiffness")?;
            a.check(k > 0.0, "stiffness", k, "must be > 0 (N/m)")?;
            let c = a.f64("damping")?.unwrap_or(0.0);
            a.check(c >= 0.0, "damping", c, "must be ≥ 0 (N s/m)")?;
            Some(Absorber {
                mass_kg: m,
                stiffness_n_m: k,
                damping_n_s_m: c,
            })
        }
        None => None,
    };
    if mass == 0.0 && absorber.is_none() {
        return Err(t.error("mass", "an attachment needs a mass, an absorber, or both"));
    }
    let motion = match t.table("motion", &["speed", "from", "to", "start", "steps"])? {
        Some(mut m) => Some(read_motion(&mut m, position, length)?),
        None => None,
    };
    Ok(Attachment {
        name,
        position_m: position,
        mass_kg: mass,
        absorber,
        motion,
    })
}

/// Keys of `[aeolian]`.
const AEOLIAN_KEYS: &[&str] = &[
    "wind_speeds",
    "strouhal",
    "wind_power",
    "turbulence_intensity",
    "self_damping",
    "self_damping_k",
    "rated_tensile_strength",
    "limit_curvature_coefficient",
    "flexural_rigidity_max",
    "fatigue_class",
    "outer_wire_diameter",
    "outer_wire_modulus",
    "clamp_distance",
    "weibull_shape",
    "weibull_scale",
    "configurations",
    "robot",
];

/// Reads `[[attachments]]` with `stockbridge = { clamp_mass, arms = [{…}, {…}] }`.
fn read_stockbridge(
    t: &mut Fields<'_>,
    index: usize,
    length: f64,
) -> Result<crate::aeolian::StockbridgeDevice, InputError> {
    use crate::aeolian::impedance::{Arm, Stockbridge};
    for k in ["mass", "absorber", "motion"] {
        if t.get(k).is_some() {
            return Err(t.error(
                k,
                "a Stockbridge attachment takes name, position and stockbridge only",
            ));
        }
    }
    let name = t
        .string("name")?
        .unwrap_or_else(|| format!("attachment {}", index + 1));
    let position = t.required_f64("position")?;
    t.check_inside("position", position, length)?;
    let mut s = t
        .table("stockbridge", &["clamp_mass", "arms"])?
        .ok_or_else(|| t.error("stockbridge", "expected a table"))?;
    let clamp = s.required_f64("clamp_mass")?;
    s.check(clamp >= 0.0, "clamp_mass", clamp, "must be ≥ 0 (kg)")?;
    let arm_keys = [
        "length",
        "messenger_flexural_rigidity",
        "loss_factor",
        "messenger_mass_per_length",
        "mass",
        "rotary_inertia",
        "cg_offset",
    ];
    let tables = s.array_of_tables("arms", &arm_keys)?;
    if tables.len() != 2 {
        return Err(s.error(
            "arms",
            &format!(
                "expected two arms (towards the left support, then the right), got {}",
                tables.len()
            ),
        ));
    }
    let mut arms = Vec::new();
    for mut a in tables {
        let l = a.required_f64("length")?;
        a.check(l > 0.0, "length", l, "must be > 0 (m)")?;
        let ei = a.required_f64("messenger_flexural_rigidity")?;
        a.check(
            ei > 0.0,
            "messenger_flexural_rigidity",
            ei,
            "must be > 0 (N m²)",
        )?;
        let eta = a.f64("loss_factor")?.unwrap_or(0.0);
        a.check(
            (0.0..1.0).contains(&eta),
            "loss_factor",
            eta,
            "must be in [0, 1)",
        )?;
        let mm = a.f64("messenger_mass_per_length")?.unwrap_or(0.0);
        a.check(
            mm >= 0.0,
            "messenger_mass_per_length",
            mm,
            "must be ≥ 0 (kg/m)",
        )?;
        let m = a.required_f64("mass")?;
        a.check(m > 0.0, "mass", m, "must be > 0 (kg)")?;
        let j = a.f64("rotary_inertia")?.unwrap_or(0.0);
        a.check(j >= 0.0, "rotary_inertia", j, "must be ≥ 0 (kg m²)")?;
        let e = a.f64("cg_offset")?.unwrap_or(0.0);
        a.check(
            e.abs() < l,
            "cg_offset",
            e,
            "must be shorter than the arm (m)",
        )?;
        arms.push(Arm {
            length_m: l,
            messenger_ei_nm2: ei,
            loss_factor: eta,
            messenger_mass_kg_m: mm,
            mass_kg: m,
            rotary_inertia_kg_m2: j,
            cg_offset_m: e,
        });
    }
    Ok(crate::aeolian::StockbridgeDevice {
        name,
        position_m: position,
        damper: Stockbridge {
            clamp_mass_kg: clamp,
            arms: [arms[0], arms[1]],
        },
    })
}

/// Reads `[aeolian]` against the conductor (its diameter, layup and tension) and the
/// devices (the robot's name, whether there are dampers).
fn read_aeolian(
    t: &mut Fields<'_>,
    conductor: &Conductor,
    attachments: &[Attachment],
    has_dampers: bool,
) -> Result<crate::aeolian::Settings, InputError> {
    use crate::aeolian::damping::{self, SelfDamping};
    use crate::aeolian::fatigue::{FatigueClass, Weibull};
    use crate::aeolian::wind::WindPower;
    use crate::aeolian::ConfigurationKind;
    let diameter = conductor.diameter_m.ok_or_else(|| {
        t.error(
            "wind_power",
            "the energy balance needs conductor.diameter (or [[conductor.layers]])",
        )
    })?;
    let (from, to, step) = match t.table("wind_speeds", &["from", "to", "step"])? {
        Some(mut w) => {
            let from = w.required_f64("from")?;
            w.check(from > 0.0, "from", from, "must be > 0 (m/s)")?;
            let to = w.required_f64("to")?;
            w.check(
                to >= from,
                "to",
                to,
                &format!("must be ≥ from = {from} (m/s)"),
            )?;
            let step = w.required_f64("step")?;
            w.check(step > 0.0, "step", step, "must be > 0 (m/s)")?;
            w.check(
                (to - from) / step <= 100_000.0,
                "step",
                step,
                "gives more than 100000 wind speeds",
            )?;
            (from, to, step)
        }
        None => (0.5, 7.0, 0.05),
    };
    let strouhal = t.f64("strouhal")?.unwrap_or(0.2);
    t.check(
        strouhal > 0.0 && strouhal < 1.0,
        "strouhal",
        strouhal,
        "must be in (0, 1)",
    )?;
    let iv = t.f64("turbulence_intensity")?.unwrap_or(0.0);
    t.check(
        (0.0..1.0).contains(&iv),
        "turbulence_intensity",
        iv,
        "must be in [0, 1)",
    )?;
    let wind_name = t.string("wind_power")?.unwrap_or_else(|| "cigre".into());
    let wind = WindPower::parse(&wind_name, iv).map_err(|r| t.error("wind_power", &r))?;
    if iv > 0.0 && !matches!(wind, WindPower::Cigre { .. }) {
        return Err(t.error(
            "turbulence_intensity",
            "only the cigre / foti curve takes a turbulence intensity",
        ));
    }
    let rts = t.f64("rated_tensile_strength")?;
    if let Some(r) = rts {
        t.check(r > 0.0, "rated_tensile_strength", r, "must be > 0 (N)")?;
    }
    let (m, tension) = (conductor.mass_per_length_kg_m, conductor.tension_n);
    if tension <= 0.0 {
        return Err(t.error(
            "self_damping",
            "the self-damping laws need a tensioned conductor (conductor.tension > 0)",
        ));
    }
    let law = t.string("self_damping")?.unwrap_or_else(|| "foti".into());
    let given_k = t.f64("self_damping_k")?;
    let alpha = t.f64("limit_curvature_coefficient")?;
    let given_ei_max = t.f64("flexural_rigidity_max")?;
    let damping = match law.as_str() {
        "foti" => {
            let alpha = alpha.ok_or_else(|| {
                t.error(
                    "limit_curvature_coefficient",
                    "missing: the foti law needs α (1/m) of x₀ = α·T/RTS",
                )
            })?;
            t.check(
                alpha > 0.0,
                "limit_curvature_coefficient",
                alpha,
                "must be > 0 (1/m)",
            )?;
            let rts = rts.ok_or_else(|| {
                t.error(
                    "rated_tensile_strength",
                    "missing: the foti law needs RTS (N)",
                )
            })?;
            let ei_max = match (given_ei_max, &conductor.layup) {
                (Some(e), _) => {
                    t.check(e > 0.0, "flexural_rigidity_max", e, "must be > 0 (N m²)")?;
                    e
                }
                (None, Some(l)) => l.flexural_rigidity_max_nm2(),
                (None, None) => {
                    return Err(t.error(
                        "flexural_rigidity_max",
                        "missing: the foti law needs EI_max (N m²), or [[conductor.layers]]",
                    ))
                }
            };
            SelfDamping::Foti {
                mass_kg_m: m,
                tension_n: tension,
                ei_max_nm2: ei_max,
                limit_curvature_per_m: alpha * tension / rts,
            }
        }
        "noiseux1992" => SelfDamping::Noiseux1992 {
            diameter_m: diameter,
            mass_kg_m: m,
            tension_n: tension,
        },
        name => {
            let exponents = damping::POWER_LAWS
                .iter()
                .find(|e| e.name == name)
                .copied()
                .ok_or_else(|| {
                    t.error(
                        "self_damping",
                        &format!(
                            "unknown self-damping law \"{name}\" ({})",
                            damping::NAMES.join(" | ")
                        ),
                    )
                })?;
            let k = match (given_k, rts) {
                (Some(k), _) => {
                    t.check(k > 0.0, "self_damping_k", k, "must be > 0")?;
                    k
                }
                (None, Some(r)) => damping::lilien_k(diameter, m, r),
                (None, None) => {
                    return Err(t.error(
                        "rated_tensile_strength",
                        "missing: a power law needs self_damping_k or RTS for Lilien's k",
                    ))
                }
            };
            SelfDamping::PowerLaw {
                exponents,
                k,
                tension_n: tension,
            }
        }
    };
    if given_k.is_some() && !matches!(damping, SelfDamping::PowerLaw { .. }) {
        return Err(t.error("self_damping_k", "only a power-law self_damping takes k"));
    }
    let outer = conductor.layup.as_ref().and_then(|l| l.layers.last());
    let wire_d = match (t.f64("outer_wire_diameter")?, outer) {
        (Some(d), _) => {
            t.check(
                d > 0.0 && d < diameter,
                "outer_wire_diameter",
                d,
                "must be in (0, D) (m)",
            )?;
            d
        }
        (None, Some(l)) => l.wire_diameter_m,
        (None, None) => {
            return Err(t.error(
                "outer_wire_diameter",
                "missing: give it (m) or [[conductor.layers]]",
            ))
        }
    };
    let wire_e = match (t.f64("outer_wire_modulus")?, outer) {
        (Some(e), _) => {
            t.check(e > 0.0, "outer_wire_modulus", e, "must be > 0 (Pa)")?;
            e
        }
        (None, Some(l)) => l.youngs_modulus_pa,
        (None, None) => match conductor.youngs_modulus_pa {
            Some(e) => e,
            None => {
                return Err(t.error(
                    "outer_wire_modulus",
                    "missing: give it (Pa), [[conductor.layers]] or conductor.youngs_modulus",
                ))
            }
        },
    };
    let fatigue_class = match (t.string("fatigue_class")?, &conductor.layup) {
        (Some(s), _) => match s.as_str() {
            "single" => FatigueClass::SingleLayer,
            "multi" => FatigueClass::MultiLayer,
            other => {
                return Err(t.error(
                    "fatigue_class",
                    &format!("expected \"single\" or \"multi\" (got \"{other}\")"),
                ))
            }
        },
        // a centre plus one layer is single-layer; more layers, multi-layer
        (None, Some(l)) if l.layers.len() <= 2 => FatigueClass::SingleLayer,
        (None, Some(_)) => FatigueClass::MultiLayer,
        (None, None) => {
            return Err(t.error(
                "fatigue_class",
                "missing: \"single\" or \"multi\" (or give [[conductor.layers]])",
            ))
        }
    };
    let xb = t.f64("clamp_distance")?.unwrap_or(0.089);
    t.check(
        xb > 0.0 && xb < conductor.length_m / 2.0,
        "clamp_distance",
        xb,
        "must be in (0, L/2) (m)",
    )?;
    let weibull = match (t.f64("weibull_shape")?, t.f64("weibull_scale")?) {
        (Some(k), Some(c)) => {
            t.check(k > 0.0, "weibull_shape", k, "must be > 0")?;
            t.check(c > 0.0, "weibull_scale", c, "must be > 0 (m/s)")?;
            Some(Weibull {
                shape: k,
                scale_m_s: c,
            })
        }
        (None, None) => None,
        (Some(_), None) => {
            return Err(t.error("weibull_scale", "missing: give it with weibull_shape"))
        }
        (None, Some(_)) => {
            return Err(t.error("weibull_shape", "missing: give it with weibull_scale"))
        }
    };
    let robot =
        match t.string("robot")? {
            Some(name) => Some(attachments.iter().position(|a| a.name == name).ok_or_else(
                || {
                    t.error(
                        "robot",
                        &format!("no attachment (other than a Stockbridge) is named \"{name}\""),
                    )
                },
            )?),
            None if attachments.len() == 1 => Some(0),
            None => None,
        };
    let configurations = match t.get("configurations") {
        None => {
            let mut c = vec![ConfigurationKind::Bare];
            if has_dampers {
                c.push(ConfigurationKind::Dampers);
            }
            if !attachments.is_empty() {
                c.push(ConfigurationKind::Robot);
            }
            if robot.is_some() {
                c.push(ConfigurationKind::RobotAtAntinode);
            }
            c
        }
        Some(toml::Value::Array(items)) if !items.is_empty() => {
            let mut out = Vec::new();
            for v in items {
                let kind = v.as_str().and_then(ConfigurationKind::parse).ok_or_else(|| {
                    t.error(
                        "configurations",
                        &format!(
                            "expected names among \"bare\", \"dampers\", \"robot\", \"robot-at-antinode\" (got {v})"
                        ),
                    )
                })?;
                let missing = match kind {
                    ConfigurationKind::Dampers if !has_dampers => {
                        Some("\"dampers\" needs a Stockbridge attachment")
                    }
                    ConfigurationKind::Robot if attachments.is_empty() => {
                        Some("\"robot\" needs an attachment")
                    }
                    ConfigurationKind::RobotAtAntinode if robot.is_none() => {
                        Some("\"robot-at-antinode\" needs one attachment, or robot = \"NAME\"")
                    }
                    _ => None,
                };
                if let Some(why) = missing {
                    return Err(t.error("configurations", why));
                }
                if out.contains(&kind) {
                    return Err(t.error(
                        "configurations",
                        &format!("\"{}\" given twice", kind.as_str()),
                    ));
                }
                out.push(kind);
            }
            out
        }
        Some(_) => {
            return Err(t.error(
                "configurations",
                "expected a non-empty array of configuration names",
            ))
        }
    };
    Ok(crate::aeolian::Settings {
        wind_from_m_s: from,
        wind_to_m_s: to,
        wind_step_m_s: step,
        strouhal,
        wind,
        damping,
        fatigue_class,
        outer_wire_diameter_m: wire_d,
        outer_wire_modulus_pa: wire_e,
        clamp_distance_m: xb,
        weibull,
        configurations,
        robot,
    })
}

fn read_motion(t: &mut Fields<'_>, position: f64, length: f64) -> Result<Motion, InputError> {
    let Some(steps) = t.get("steps") else {
        let speed = t.f64("speed")?.ok_or_else(|| {
            t.error(
                "speed",
                "missing: give speed (m/s) and to (m), or steps = [[t, x], ...]",
            )
        })?;
        t.check(speed > 0.0, "speed", speed, "must be > 0 (m/s)")?;
        let to = t.required_f64("to")?;
        t.check_inside("to", to, length)?;
        let from = t.f64("from")?.unwrap_or(position);
        t.check_inside("from", from, length)?;
        let start = t.f64("start")?.unwrap_or(0.0);
        t.check(start >= 0.0, "start", start, "must be ≥ 0 (s)")?;
        return Ok(Motion::Travel {
            speed_m_s: speed,
            from_m: from,
            to_m: to,
            start_s: start,
        });
    };
    if let Some(k) = ["speed", "from", "to", "start"]
        .into_iter()
        .find(|k| t.get(k).is_some())
    {
        return Err(t.error(k, "give steps or speed/to/from/start, not both"));
    }
    let bad = |i: usize, why: &str| {
        InputError::new(t.file, format!("{}[{}]", t.key_path("steps"), i + 1), why)
    };
    let number = |v: &toml::Value| match v {
        toml::Value::Float(x) if x.is_finite() => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    };
    let items = match steps {
        toml::Value::Array(a) if !a.is_empty() => a,
        _ => {
            return Err(t.error(
                "steps",
                "expected a non-empty array of [time s, position m] pairs",
            ))
        }
    };
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let pair = match item {
            toml::Value::Array(p) if p.len() == 2 => (number(&p[0]), number(&p[1])),
            _ => return Err(bad(i, "expected [time s, position m]")),
        };
        let (Some(time), Some(x)) = pair else {
            return Err(bad(i, "expected two finite numbers [time s, position m]"));
        };
        let earlier = out.last().map_or(-f64::INFINITY, |p| p.0);
        if time < 0.0 || time <= earlier {
            return Err(bad(
                i,
                &format!("times must be ≥ 0 and strictly increasing (got {time} s)"),
            ));
        }
        if !(x > 0.0 && x < length) {
            return Err(bad(
                i,
                &format!(
                    "position must lie strictly inside the span, 0 < x < {length} m (got {x})"
                ),
            ));
        }
        out.push((time, x));
    }
    Ok(Motion::Steps(out))
}

fn read_damping(t: &mut Fields<'_>) -> Result<Damping, InputError> {
    let mut d = Damping::default();
    if let Some(z) = t.f64("modal_ratio")? {
        t.check(
            (0.0..1.0).contains(&z),
            "modal_ratio",
            z,
            "must be in [0, 1)",
        )?;
        d.modal_ratio = Some(z);
    }
    if let Some(a) = t.f64("rayleigh_alpha")? {
        t.check(a >= 0.0, "rayleigh_alpha", a, "must be ≥ 0 (1/s)")?;
        d.rayleigh_alpha = Some(a);
    }
    if let Some(b) = t.f64("rayleigh_beta")? {
        t.check(b >= 0.0, "rayleigh_beta", b, "must be ≥ 0 (s)")?;
        d.rayleigh_beta = Some(b);
    }
    if let Some(eta) = t.f64("loss_factor")? {
        t.check(
            (0.0..1.0).contains(&eta),
            "loss_factor",
            eta,
            "must be in [0, 1)",
        )?;
        d.loss_factor = Some(eta);
    }
    Ok(d)
}

/// A view of one TOML table that rejects unknown keys when it is made and names every
/// key by its full dotted path.
struct Fields<'a> {
    file: &'a str,
    path: String,
    table: &'a toml::Table,
}

impl<'a> Fields<'a> {
    /// Wraps `table`, rejecting at once any key not in `known`.
    fn new(
        file: &'a str,
        path: impl Into<String>,
        table: &'a toml::Table,
        known: &[&str],
    ) -> Result<Self, InputError> {
        let fields = Self {
            file,
            path: path.into(),
            table,
        };
        if let Some(key) = table.keys().find(|k| !known.contains(&k.as_str())) {
            return Err(fields.error(
                key,
                &format!("unknown key (known here: {})", known.join(", ")),
            ));
        }
        Ok(fields)
    }

    fn key_path(&self, key: &str) -> String {
        if self.path.is_empty() {
            key.to_string()
        } else {
            format!("{}.{}", self.path, key)
        }
    }

    fn error(&self, key: &str, reason: &str) -> InputError {
        InputError::new(self.file, self.key_path(key), reason)
    }

    fn get(&self, key: &str) -> Option<&'a toml::Value> {
        self.table.get(key)
    }

    fn f64(&mut self, key: &str) -> Result<Option<f64>, InputError> {
        let v = match self.get(key) {
            None => return Ok(None),
            Some(toml::Value::Float(x)) => *x,
            Some(toml::Value::Integer(i)) => *i as f64,
            Some(other) => {
                return Err(self.error(
                    key,
                    &format!("expected a number, found {}", other.type_str()),
                ))
            }
        };
        if !v.is_finite() {
            return Err(self.error(key, &format!("must be a finite number (got {v})")));
        }
        Ok(Some(v))
    }

    fn required_f64(&mut self, key: &str) -> Result<f64, InputError> {
        self.f64(key)?
            .ok_or_else(|| self.error(key, "missing (a number is required)"))
    }

    fn integer(&mut self, key: &str) -> Result<Option<i64>, InputError> {
        match self.get(key) {
            None => Ok(None),
            Some(toml::Value::Integer(i)) => Ok(Some(*i)),
            Some(other) => Err(self.error(
                key,
                &format!("expected an integer, found {}", other.type_str()),
            )),
        }
    }

    fn boolean(&mut self, key: &str) -> Result<Option<bool>, InputError> {
        match self.get(key) {
            None => Ok(None),
            Some(toml::Value::Boolean(b)) => Ok(Some(*b)),
            Some(other) => Err(self.error(
                key,
                &format!("expected true or false, found {}", other.type_str()),
            )),
        }
    }

    fn string(&mut self, key: &str) -> Result<Option<String>, InputError> {
        match self.get(key) {
            None => Ok(None),
            Some(toml::Value::String(s)) => Ok(Some(s.clone())),
            Some(other) => Err(self.error(
                key,
                &format!("expected a string, found {}", other.type_str()),
            )),
        }
    }

    fn required_string(&mut self, key: &str) -> Result<String, InputError> {
        self.string(key)?
            .ok_or_else(|| self.error(key, "missing (a string is required)"))
    }

    fn table(&mut self, key: &str, known: &[&str]) -> Result<Option<Fields<'a>>, InputError> {
        match self.get(key) {
            None => Ok(None),
            Some(toml::Value::Table(t)) => {
                Fields::new(self.file, self.key_path(key), t, known).map(Some)
            }
            Some(other) => Err(self.error(
                key,
                &format!("expected a table, found {}", other.type_str()),
            )),
        }
    }

    fn required_table(&mut self, key: &str, known: &[&str]) -> Result<Fields<'a>, InputError> {
        self.table(key, known)?
            .ok_or_else(|| self.error(key, &format!("missing table [{}]", self.key_path(key))))
    }

    fn array_of_tables(
        &mut self,
        key: &str,
        known: &[&str],
    ) -> Result<Vec<Fields<'a>>, InputError> {
        match self.get(key) {
            None => Ok(Vec::new()),
            Some(toml::Value::Array(items)) => {
                let mut out = Vec::with_capacity(items.len());
                for (i, item) in items.iter().enumerate() {
                    let path = format!("{}[{}]", self.key_path(key), i + 1);
                    match item {
                        toml::Value::Table(t) => out.push(Fields::new(self.file, path, t, known)?),
                        other => {
                            return Err(InputError::new(
                                self.file,
                                path,
                                format!("expected a table, found {}", other.type_str()),
                            ))
                        }
                    }
                }
                Ok(out)
            }
            Some(other) => Err(self.error(
                key,
                &format!(
                    "expected an array of tables ([[{key}]]), found {}",
                    other.type_str()
                ),
            )),
        }
    }

    fn check(&self, ok: bool, key: &str, value: f64, rule: &str) -> Result<(), InputError> {
        if ok {
            Ok(())
        } else {
            Err(self.error(key, &format!("{rule} (got {value})")))
        }
    }

    fn check_inside(&self, key: &str, x: f64, length: f64) -> Result<(), InputError> {
        self.check(
            x > 0.0 && x < length,
            key,
            x,
            &format!("must lie strictly inside the span, 0 < x < {length} m"),
        )
    }
}
