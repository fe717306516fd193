//! Parameter studies: one device on a model, varied over a Cartesian grid of axes, and for
//! every configuration the frequencies of chosen modes, the nodes and loops of one mode
//! beside the device, and optionally the harmonic response at one frequency, each compared
//! with the bare span. The job behind `spanfe study`.
//!
//! ## The study file
//!
//! ```toml
//! model = "../models/bench-original.toml"   # relative to the study file
//! device = "robot"            # an attachment of the model to vary, or instead:
//! # [device]                  # a device to add (its values are the axes' defaults)
//! # name = "mass"
//! # position = 0.61           # m
//! # mass = 0.0                # kg
//! # absorber = { mass = 0.3, stiffness = 1000.0, damping = 0.1 }
//!
//! [[axis]]
//! key = "mass"                # kg; or "mass_percent" (% of the span's mass)
//! values = [0.0346, 0.0667, 0.1016]
//!
//! [[axis]]
//! key = "position"            # m from the left support
//! from = 0.305
//! to = 1.22
//! step = 0.305                # or values = [...], or antinodes_of_mode = 3
//!
//! [output]
//! modes = [1, 2, 3, 4]        # modes whose frequencies are reported (bare-span numbering)
//! mode = 3                    # the mode whose nodes and loops are reported
//! frequency = 18.9            # Hz, harmonic response (needs [[forces]] in the model)
//! section = [0.0, 1.22]       # m, optional: where the RMS is taken (default: whole span)
//! ```
//!
//! Axis keys: `mass`, `mass_percent`, `position`, `absorber_mass` (kg),
//! `absorber_stiffness` (N/m), `absorber_damping` (N s/m), `tension` (N). The grid is the
//! Cartesian product of the axes, the last axis varying fastest; configuration `index`
//! counts from 0 in that order.
//!
//! ## The bare span and mode tracking
//!
//! The reference of every comparison is the *bare span*: the model without the studied
//! device, at the configuration's tension. Modes are identified by shape, not by sorted
//! index: each requested mode n of the bare span is matched to the configuration's mode of
//! largest MAC (modal assurance criterion) of the conductor displacement, both sampled at
//! [`MAC_SAMPLES`] evenly spaced interior points (the meshes of two configurations differ,
//! so their nodal vectors cannot be compared directly). An absorber adds a mode of its own
//! (its mass swinging on its spring: the mode with the largest share of kinetic energy in
//! that absorber's mass, [`absorber_modes`]), a Stockbridge damper one per arm resonance (its
//! counterweight swinging on the messenger), and each moves every conductor mode above it one
//! place up the sorted spectrum; that is no crossing. So a match is flagged `order_change` when its rank among
//! the *conductor* modes (the absorbers' own taken out; near tuning, where an absorber
//! shares its motion between two modes, either may be its own) cannot be the bare mode's
//! while its MAC is at least [`MAC_THRESHOLD`] (a true crossing: same shape, another
//! place), `absorber_mode` when the best match is itself an absorber's own mode
//! (the conductor mode has handed most of its energy to the absorber), and `low_mac` when
//! its MAC is below [`MAC_THRESHOLD`] (a veering: the mode has mixed with another), and
//! `beyond_tolerance` when the matched mode's estimated frequency error exceeds the
//! tolerance its mesh was chosen for (a device sharing a neighbour's node, as the modal
//! table's "not within the tolerance" line says; the frequency is then certified present,
//! not to that accuracy). The
//! `rank{n}` column keeps the rank in the whole sorted spectrum. Because every
//! configuration is matched against the same reference, each row depends only on its own
//! configuration, so shards, resumed runs and thread counts all give the same rows.
//!
//! ## Columns
//!
//! `index`, `configurations` (the grid size), one column per axis (`mass_kg`,
//! `mass_percent`, `position_m`, `absorber_mass_kg`, `absorber_stiffness_n_m`,
//! `absorber_damping_n_s_m`, `tension_n`); per reported mode n: `f{n}_hz`, `shift{n}_hz`
//! (minus the bare span's), `mac{n}`, `rank{n}`, `flag{n}`; for the tracked mode:
//! `nodes_m`, `node_shifts_m` (minus the bare nodes, `;`-separated), `device_loop` (1-based),
//! `loop_left_m`, `loop_device_m`, `loop_right_m` and `shortening_left_m`,
//! `shortening_device_m`, `shortening_right_m` (bare loop minus loop, m); with a frequency:
//! `rms_device_m`, `rms_max_m`, `bare_rms_max_m` (largest RMS displacement over the
//! section, with and without the device), `rms_mean_m`, `bare_rms_mean_m` (its mean over
//! the section), `reduction` (1 − rms_max/bare_rms_max)
//! and `absorber_power_w` (all absorbers' dashpots, W). A cell is empty where a quantity does not exist (no loop to the
//! left of the first one, a node count different from the bare span's).
//!
//! The model's own `[mesh]` settings apply (its `tolerance` sets the mesh of every
//! configuration; `studies/bench-final-shaker.toml` loosens it to 1e-6 for speed).
//!
//! ## Provenance, resume and shards
//!
//! Every study CSV opens with a comment line, its [`Provenance`]: the engine version, the
//! SHA-256 of the study file and of its model file, the shard and the grid size. CSV readers
//! skip it as a comment (pandas `comment="#"`). `--resume` keeps the rows of `--output`
//! only when that line is this run's (another study, model, engine or shard is refused,
//! exit 2), drops a last row cut short and computes it again. The output is saved
//! (atomically) every `--checkpoint` seconds, so an interrupted run loses at most that.
//!
//! `--shard K/N` runs the configurations with `index % N == K − 1`; `spanfe study merge`
//! joins the shards' CSV files into the file one run would have written, provenance line
//! included, and refuses shards of other studies or engine versions, a shard given twice
//! and missing or duplicated configurations. `spanfe study STUDY --slurm DIR` writes the
//! Slurm job array and its dependent merge job (see [`crate::slurm`]).

use crate::error::{Error, InputError, SolveError};
use crate::fe::{self, System};
use crate::harmonic::{self, Harmonic};
use crate::modal::{Request, Settings};
use crate::modal_table::{self, FrequencyTable, ModalTable};
use crate::model::{Absorber, Attachment, Model};
use crate::shape;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Modal solver settings of a study asking for `count` modes: one Lanczos slice for them
/// all (on the 7.32 m bench with 12 modes, 12 % less work than the default ten per slice;
/// the configurations already keep every core busy).
fn settings(count: usize) -> Settings {
    let d = Settings::default();
    Settings {
        modes_per_slice: d.modes_per_slice.max(count),
        ..d
    }
}

/// Conductor sample points used for the MAC of two shapes.
pub const MAC_SAMPLES: usize = 101;

/// MAC below which a match is flagged `low_mac`.
pub const MAC_THRESHOLD: f64 = 0.9;

/// Stations along the span at which the harmonic response's largest RMS is read.
pub const RESPONSE_STATIONS: usize = 401;

/// Largest grid a study may define.
pub const MAX_CONFIGURATIONS: usize = 10_000_000;

/// What an axis varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AxisKey {
    /// Device mass carried by the conductor (kg).
    Mass,
    /// Device mass as a percentage of the span's mass (%).
    MassPercent,
    /// Device position from the left support (m).
    Position,
    /// Suspended absorber mass (kg).
    AbsorberMass,
    /// Absorber spring stiffness (N/m).
    AbsorberStiffness,
    /// Absorber dashpot (N s/m).
    AbsorberDamping,
    /// Conductor tension (N).
    Tension,
}

impl AxisKey {
    const ALL: [(&'static str, AxisKey, &'static str); 7] = [
        ("mass", AxisKey::Mass, "mass_kg"),
        ("mass_percent", AxisKey::MassPercent, "mass_percent"),
        ("position", AxisKey::Position, "position_m"),
        ("absorber_mass", AxisKey::AbsorberMass, "absorber_mass_kg"),
        (
            "absorber_stiffness",
            AxisKey::AbsorberStiffness,
            "absorber_stiffness_n_m",
        ),
        (
            "absorber_damping",
            AxisKey::AbsorberDamping,
            "absorber_damping_n_s_m",
        ),
        ("tension", AxisKey::Tension, "tension_n"),
    ];

    fn parse(s: &str) -> Option<AxisKey> {
        Self::ALL.iter().find(|e| e.0 == s).map(|e| e.1)
    }

    /// The key as written in a study file.
    pub fn name(self) -> &'static str {
        Self::ALL.iter().find(|e| e.1 == self).map_or("", |e| e.0)
    }

    /// The output column of the axis.
    pub fn column(self) -> &'static str {
        Self::ALL.iter().find(|e| e.1 == self).map_or("", |e| e.2)
    }
}

/// One axis of the grid: a key and its values (in the key's unit).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// What varies.
    pub key: AxisKey,
    /// The values, in the order given.
    pub values: Vec<f64>,
}

/// What to report.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputSpec {
    /// Modes (bare-span numbering, from 1) whose frequencies are reported.
    pub modes: Vec<usize>,
    /// The mode whose nodes and loops are reported.
    pub mode: usize,
    /// Harmonic response frequency (Hz), when asked.
    pub frequency_hz: Option<f64>,
    /// Stretch of the span `[from, to]` (m) over which the RMS columns are taken (a
    /// measurement section); the whole span when absent.
    pub section_m: Option<(f64, f64)>,
}

/// A parsed study.
#[derive(Debug, Clone)]
pub struct Study {
    /// The study file (for messages).
    pub source: String,
    /// The model, with the studied device in it (at index [`Study::device`]).
    pub model: Model,
    /// Index of the studied device among the model's attachments.
    pub device: usize,
    /// The axes, slowest first.
    pub axes: Vec<Axis>,
    /// What to report.
    pub output: OutputSpec,
    /// SHA-256 of the study file's bytes (hex), for the provenance of its outputs.
    pub study_sha256: String,
    /// SHA-256 of the model file's bytes (hex).
    pub model_sha256: String,
}

/// Where a study CSV's rows came from: the first line of every study CSV, a comment
///
/// ```text
/// # spanfe-study engine=0.1.0 study_sha256=… model_sha256=… shard=2/4 configurations=14
/// ```
///
/// (`shard=1/1` for a whole study, merged or not). CSV readers skip it as a comment
/// (pandas `read_csv(path, comment="#")`, R `read.csv(path, comment.char = "#")`, NumPy
/// `genfromtxt`'s default). `--resume` and `study merge` refuse rows whose provenance is not
/// the study's own.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Provenance {
    /// The engine's version (`CARGO_PKG_VERSION`).
    pub engine: String,
    /// SHA-256 of the study file (hex).
    pub study_sha256: String,
    /// SHA-256 of the model file (hex).
    pub model_sha256: String,
    /// The shard `(K, N)`: configurations with `index % N == K − 1`.
    pub shard: (usize, usize),
    /// The study's number of configurations.
    pub configurations: usize,
}

/// The word that opens a provenance line, after `# `.
const PROVENANCE_TAG: &str = "spanfe-study";

impl Provenance {
    /// The provenance line (without its newline).
    pub fn line(&self) -> String {
        format!(
            "# {PROVENANCE_TAG} engine={} study_sha256={} model_sha256={} shard={}/{} configurations={}",
            self.engine,
            self.study_sha256,
            self.model_sha256,
            self.shard.0,
            self.shard.1,
            self.configurations
        )
    }

    /// Reads a provenance line; `None` if `line` is not one.
    pub fn parse(line: &str) -> Option<Provenance> {
        let mut words = line.strip_prefix("# ")?.split(' ');
        if words.next()? != PROVENANCE_TAG {
            return None;
        }
        let mut field = |key: &str| -> Option<String> {
            Some(
                words
                    .next()?
                    .strip_prefix(key)?
                    .strip_prefix('=')?
                    .to_string(),
            )
        };
        let engine = field("engine")?;
        let study_sha256 = field("study_sha256")?;
        let model_sha256 = field("model_sha256")?;
        let shard = field("shard")?;
        let configurations = field("configurations")?.parse().ok()?;
        if words.next().is_some() {
            return None;
        }
        let (k, n) = shard.split_once('/')?;
        let shard = (k.parse().ok()?, n.parse().ok()?);
        Some(Provenance {
            engine,
            study_sha256,
            model_sha256,
            shard,
            configurations,
        })
    }

    /// Why rows of provenance `self` are not rows of `expected`, or `None` if they are.
    /// Compares everything but the shard.
    pub fn mismatch(&self, expected: &Provenance) -> Option<String> {
        let short = |h: &str| h.chars().take(12).collect::<String>();
        if self.engine != expected.engine {
            Some(format!(
                "written by spanfe {}, and this is spanfe {}",
                self.engine, expected.engine
            ))
        } else if self.study_sha256 != expected.study_sha256 {
            Some(format!(
                "rows of a different study file (study_sha256 {}…, this study's {}…)",
                short(&self.study_sha256),
                short(&expected.study_sha256)
            ))
        } else if self.model_sha256 != expected.model_sha256 {
            Some(format!(
                "rows of a different model file (model_sha256 {}…, this study's {}…)",
                short(&self.model_sha256),
                short(&expected.model_sha256)
            ))
        } else if self.configurations != expected.configurations {
            Some(format!(
                "{} configurations, this study has {}",
                self.configurations, expected.configurations
            ))
        } else {
            None
        }
    }
}

/// One cell of a result row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A count or index.
    Int(usize),
    /// A number.
    Num(f64),
    /// A list of numbers.
    List(Vec<f64>),
    /// A word.
    Text(String),
    /// Nothing (the quantity does not exist for this configuration).
    Empty,
}

impl Cell {
    /// Appends the cell as CSV to `out`; `scratch` is room for [`round_in`].
    fn write_csv(&self, out: &mut String, scratch: &mut String) {
        use std::fmt::Write;
        match self {
            // writing to a String cannot fail
            Cell::Int(i) => write!(out, "{i}").expect("a String takes any text"),
            Cell::Num(x) => write_num(out, scratch, *x),
            Cell::List(v) => {
                for (k, x) in v.iter().enumerate() {
                    if k > 0 {
                        out.push(';');
                    }
                    write_num(out, scratch, *x);
                }
            }
            Cell::Text(s) => out.push_str(s),
            Cell::Empty => {}
        }
    }
}

/// In JSON: a count, a number (to 10 significant digits, see `round`), a list of them, a
/// word, or null.
impl serde::Serialize for Cell {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Cell::Int(i) => s.serialize_u64(*i as u64),
            Cell::Num(x) => s.serialize_f64(round(*x)),
            Cell::List(v) => s.collect_seq(v.iter().map(|x| round(*x))),
            Cell::Text(t) => s.serialize_str(t),
            Cell::Empty => s.serialize_unit(),
        }
    }
}

/// Rounds to 10 significant digits, so the last bits of the solvers do not reach the output.
fn round(x: f64) -> f64 {
    round_in(x, &mut String::new())
}

/// [`round`], its decimal digits written in `scratch` (a study's rows reuse one).
fn round_in(x: f64, scratch: &mut String) -> f64 {
    use std::fmt::Write;
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    scratch.clear();
    write!(scratch, "{x:.9e}").expect("a String takes any text");
    scratch.parse().unwrap_or(x)
}

/// Appends `x` rounded by [`round`] to `out`, "0" for zero.
fn write_num(out: &mut String, scratch: &mut String, x: f64) {
    use std::fmt::Write;
    if (SHORT_FROM..SHORT_TO).contains(&x.abs()) {
        // the shortest text of the rounded double is its ten digits themselves, trailing
        // zeros dropped: there a double's spacing is a millionth of the digits' (no shorter
        // decimal reads back as it, and no tie can fall between two doubles), so the parse
        // and the second formatting can be left out; `Display` writes it without exponent
        scratch.clear();
        write!(scratch, "{x:.9e}").expect("a String takes any text");
        write_positional(out, scratch);
        return;
    }
    let r = round_in(x, scratch);
    if r == 0.0 {
        out.push('0');
    } else {
        write!(out, "{r}").expect("a String takes any text");
    }
}

/// Magnitudes from which [`write_num`] writes the ten digits directly: far above the
/// subnormals (whose spacing is coarser than ten digits)…
const SHORT_FROM: f64 = 1e-300;
/// …and below which no ten-digit decimal is a midpoint of two doubles (that takes 54
/// significant bits, which ten decimal digits times 10ᵏ reach only from about 10¹⁶ on).
const SHORT_TO: f64 = 1e15;

/// Appends the number written as `d.ddddddddde±k` (`{:e}` with nine decimals) in the
/// positional form `Display` gives a double, trailing zeros of its digits dropped.
fn write_positional(out: &mut String, scientific: &str) {
    let (mantissa, exponent) = scientific
        .split_once('e')
        .expect("the exponential form has an exponent");
    let exponent: i32 = exponent.parse().expect("the exponent is an integer");
    let (negative, mantissa) = match mantissa.strip_prefix('-') {
        Some(m) => (true, m),
        None => (false, mantissa),
    };
    // the digits without the point: the first one stands for 10^exponent
    let mut digits = [b'0'; 16];
    let mut len = 0;
    for b in mantissa.bytes().filter(|b| b.is_ascii_digit()) {
        digits[len] = b;
        len += 1;
    }
    while len > 1 && digits[len - 1] == b'0' {
        len -= 1;
    }
    let digits = std::str::from_utf8(&digits[..len]).expect("ASCII digits");
    if negative {
        out.push('-');
    }
    if exponent >= 0 {
        let whole = exponent as usize + 1;
        if len <= whole {
            out.push_str(digits);
            out.extend(std::iter::repeat_n('0', whole - len));
        } else {
            out.push_str(&digits[..whole]);
            out.push('.');
            out.push_str(&digits[whole..]);
        }
    } else {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-exponent - 1) as usize));
        out.push_str(digits);
    }
}

fn err(file: &str, key: &str, reason: impl Into<String>) -> Error {
    Error::Input(InputError::new(file, key, reason))
}

fn float(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn check_keys(file: &str, prefix: &str, t: &toml::Table, known: &[&str]) -> Result<(), Error> {
    for k in t.keys() {
        if !known.contains(&k.as_str()) {
            return Err(err(
                file,
                &format!("{prefix}{k}"),
                format!("unknown key (expected one of: {})", known.join(", ")),
            ));
        }
    }
    Ok(())
}

fn get_float(file: &str, key: &str, t: &toml::Table, name: &str) -> Result<Option<f64>, Error> {
    match t.get(name) {
        None => Ok(None),
        Some(v) => match float(v) {
            Some(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(err(file, key, "expected a number")),
        },
    }
}

fn parse_device(file: &str, t: &toml::Table, model: &Model) -> Result<Attachment, Error> {
    check_keys(
        file,
        "device.",
        t,
        &["name", "position", "mass", "absorber"],
    )?;
    let name = match t.get("name") {
        None => "device".to_string(),
        Some(toml::Value::String(s)) => s.clone(),
        Some(_) => return Err(err(file, "device.name", "expected a string")),
    };
    let length = model.conductor.length_m;
    let position = get_float(file, "device.position", t, "position")?.unwrap_or(length / 2.0);
    if !(position > 0.0 && position < length) {
        return Err(err(
            file,
            "device.position",
            format!("must lie strictly inside the span 0 < x < {length} m (got {position})"),
        ));
    }
    let mass = get_float(file, "device.mass", t, "mass")?.unwrap_or(0.0);
    if mass < 0.0 {
        return Err(err(file, "device.mass", "must be ≥ 0 kg"));
    }
    let absorber = match t.get("absorber") {
        None => None,
        Some(toml::Value::Table(a)) => {
            check_keys(
                file,
                "device.absorber.",
                a,
                &["mass", "stiffness", "damping"],
            )?;
            let need = |k: &str| -> Result<f64, Error> {
                get_float(file, &format!("device.absorber.{k}"), a, k)?
                    .ok_or_else(|| err(file, &format!("device.absorber.{k}"), "missing"))
            };
            let ab = Absorber {
                mass_kg: need("mass")?,
                stiffness_n_m: need("stiffness")?,
                damping_n_s_m: get_float(file, "device.absorber.damping", a, "damping")?
                    .unwrap_or(0.0),
            };
            if ab.mass_kg <= 0.0 || ab.stiffness_n_m <= 0.0 || ab.damping_n_s_m < 0.0 {
                return Err(err(
                    file,
                    "device.absorber",
                    "needs mass > 0 kg, stiffness > 0 N/m and damping ≥ 0 N s/m",
                ));
            }
            Some(ab)
        }
        Some(_) => return Err(err(file, "device.absorber", "expected a table")),
    };
    Ok(Attachment {
        name,
        position_m: position,
        mass_kg: mass,
        absorber,
        motion: None,
    })
}

fn parse_positive_usize(file: &str, key: &str, v: &toml::Value) -> Result<usize, Error> {
    match v {
        toml::Value::Integer(i) if *i >= 1 => Ok(*i as usize),
        _ => Err(err(file, key, "expected a mode number ≥ 1")),
    }
}

/// The antinodes of bare mode `n` of `model` without its attachment `device` (m).
fn bare_antinodes(model: &Model, device: Option<usize>, n: usize) -> Result<Vec<f64>, Error> {
    let bare = without(model, device);
    let t = modal_table::analyse(&bare, Request::Lowest(n), &Settings::default())?;
    Ok(t.rows[n - 1].antinodes_m.clone())
}

fn without(model: &Model, device: Option<usize>) -> Model {
    let mut m = model.clone();
    if let Some(d) = device {
        m.attachments.remove(d);
    }
    m
}

fn parse_axis(
    file: &str,
    i: usize,
    t: &toml::Table,
    model: &Model,
    device: usize,
) -> Result<Axis, Error> {
    let at = |k: &str| format!("axis[{}].{k}", i + 1);
    check_keys(
        file,
        &format!("axis[{}].", i + 1),
        t,
        &["key", "values", "from", "to", "step", "antinodes_of_mode"],
    )?;
    let key = match t.get("key") {
        Some(toml::Value::String(s)) => AxisKey::parse(s).ok_or_else(|| {
            err(
                file,
                &at("key"),
                format!(
                    "unknown axis '{s}' (expected one of: {})",
                    AxisKey::ALL.map(|e| e.0).join(", ")
                ),
            )
        })?,
        Some(_) => return Err(err(file, &at("key"), "expected a string")),
        None => return Err(err(file, &at("key"), "missing")),
    };
    let kname = key.name();
    let given: Vec<&str> = ["values", "from", "antinodes_of_mode"]
        .into_iter()
        .filter(|k| t.contains_key(*k))
        .collect();
    if given.len() != 1 {
        return Err(err(
            file,
            &at(kname),
            "give exactly one of values = [...], from/to/step, or antinodes_of_mode",
        ));
    }
    let values: Vec<f64> = match given[0] {
        "values" => match t.get("values") {
            Some(toml::Value::Array(a)) => {
                let mut out = Vec::with_capacity(a.len());
                for v in a {
                    match float(v) {
                        Some(x) if x.is_finite() => out.push(x),
                        _ => return Err(err(file, &at("values"), "expected numbers")),
                    }
                }
                out
            }
            _ => return Err(err(file, &at("values"), "expected an array of numbers")),
        },
        "from" => {
            let need = |k: &str| -> Result<f64, Error> {
                get_float(file, &at(k), t, k)?
                    .ok_or_else(|| err(file, &at(k), "missing (a range needs from, to and step)"))
            };
            let (from, to, step) = (need("from")?, need("to")?, need("step")?);
            if step <= 0.0 {
                return Err(err(file, &at("step"), format!("must be > 0 (got {step})")));
            }
            if to < from {
                return Err(err(
                    file,
                    &at("to"),
                    format!("empty range: to = {to} is below from = {from}"),
                ));
            }
            let steps = ((to - from) / step * (1.0 + 1e-12) + 1e-9).floor();
            if steps + 1.0 > MAX_CONFIGURATIONS as f64 {
                return Err(err(file, &at("step"), "too many values: use a larger step"));
            }
            (0..=steps as usize)
                .map(|k| from + k as f64 * step)
                .collect()
        }
        _ => {
            if key != AxisKey::Position {
                return Err(err(
                    file,
                    &at("antinodes_of_mode"),
                    "only a position axis can take the antinodes of a mode",
                ));
            }
            let n = parse_positive_usize(
                file,
                &at("antinodes_of_mode"),
                t.get("antinodes_of_mode").expect("checked"),
            )?;
            bare_antinodes(model, Some(device), n)?
        }
    };
    if values.is_empty() {
        return Err(err(file, &at(kname), "empty: the axis has no values"));
    }
    let length = model.conductor.length_m;
    let has_absorber = model.attachments[device].absorber.is_some();
    for &v in &values {
        let bad = |rule: &str| Err(err(file, &at(kname), format!("{rule} (got {v})")));
        match key {
            AxisKey::Position if !(v > 0.0 && v < length) => {
                return bad(&format!(
                    "positions must lie strictly inside the span 0 < x < {length} m"
                ))
            }
            AxisKey::Mass | AxisKey::MassPercent if v < 0.0 => return bad("masses must be ≥ 0"),
            AxisKey::Tension if v <= 0.0 => return bad("tensions must be > 0 N"),
            AxisKey::AbsorberMass | AxisKey::AbsorberStiffness if v <= 0.0 => {
                return bad("must be > 0")
            }
            AxisKey::AbsorberDamping if v < 0.0 => return bad("must be ≥ 0 N s/m"),
            _ => {}
        }
    }
    if matches!(
        key,
        AxisKey::AbsorberMass | AxisKey::AbsorberStiffness | AxisKey::AbsorberDamping
    ) && !has_absorber
    {
        return Err(err(
            file,
            &at(kname),
            "the device has no absorber: give [device] absorber = { mass, stiffness, damping }",
        ));
    }
    Ok(Axis { key, values })
}

impl Study {
    /// Reads a study file.
    pub fn from_file(path: &Path) -> Result<Study, Error> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path)
            .map_err(|e| err(&file, "", format!("cannot read the file: {e}")))?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::from_toml_str(&text, &file, base)
    }

    /// Parses study text; `source` names the file in messages, `base` is the directory the
    /// model path is relative to.
    pub fn from_toml_str(text: &str, source: &str, base: &Path) -> Result<Study, Error> {
        let file = source;
        let root: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            err(file, "", format!("not valid TOML: {}", e.message()))
        })?;
        check_keys(file, "", &root, &["model", "device", "axis", "output"])?;
        let model_path: PathBuf = match root.get("model") {
            Some(toml::Value::String(s)) => base.join(s),
            Some(_) => return Err(err(file, "model", "expected a path string")),
            None => return Err(err(file, "model", "missing: the model file to study")),
        };
        let model_label = model_path.display().to_string();
        let model_text = std::fs::read_to_string(&model_path).map_err(|e| {
            err(
                &model_label,
                "",
                format!("cannot read the file (the study's model): {e}"),
            )
        })?;
        let mut model = Model::from_toml_str(&model_text, &model_label)?;
        let device = match root.get("device") {
            Some(toml::Value::String(name)) => model
                .attachments
                .iter()
                .position(|a| a.name == *name)
                .ok_or_else(|| {
                    err(
                        file,
                        "device",
                        format!("no attachment named '{name}' in {}", model.source),
                    )
                })?,
            Some(toml::Value::Table(t)) => {
                let a = parse_device(file, t, &model)?;
                model.attachments.push(a);
                model.attachments.len() - 1
            }
            Some(_) => {
                return Err(err(
                    file,
                    "device",
                    "expected an attachment name or a [device] table",
                ))
            }
            None => {
                return Err(err(
                    file,
                    "device",
                    "missing: name the attachment to vary, or define one in [device]",
                ))
            }
        };
        let axes_v = match root.get("axis") {
            Some(toml::Value::Array(a)) => a.clone(),
            Some(_) => return Err(err(file, "axis", "expected [[axis]] tables")),
            None => {
                return Err(err(
                    file,
                    "axis",
                    "missing: a study needs at least one [[axis]]",
                ))
            }
        };
        let mut axes = Vec::new();
        for (i, v) in axes_v.iter().enumerate() {
            let toml::Value::Table(t) = v else {
                return Err(err(file, &format!("axis[{}]", i + 1), "expected a table"));
            };
            let ax = parse_axis(file, i, t, &model, device)?;
            if axes.iter().any(|a: &Axis| {
                a.key == ax.key
                    || matches!(
                        (a.key, ax.key),
                        (AxisKey::Mass, AxisKey::MassPercent)
                            | (AxisKey::MassPercent, AxisKey::Mass)
                    )
            }) {
                return Err(err(
                    file,
                    &format!("axis[{}].{}", i + 1, ax.key.name()),
                    "the same quantity is varied by two axes",
                ));
            }
            axes.push(ax);
        }
        if axes.is_empty() {
            return Err(err(
                file,
                "axis",
                "empty: a study needs at least one [[axis]]",
            ));
        }
        let total = axes
            .iter()
            .try_fold(1usize, |acc, a| acc.checked_mul(a.values.len()))
            .filter(|n| *n <= MAX_CONFIGURATIONS);
        if total.is_none() {
            return Err(err(
                file,
                "axis",
                format!("the grid exceeds {MAX_CONFIGURATIONS} configurations"),
            ));
        }
        let output = match root.get("output") {
            None => None,
            Some(toml::Value::Table(t)) => Some(t.clone()),
            Some(_) => return Err(err(file, "output", "expected a table")),
        }
        .unwrap_or_default();
        check_keys(
            file,
            "output.",
            &output,
            &["modes", "mode", "frequency", "section"],
        )?;
        let mode = match output.get("mode") {
            None => 1,
            Some(v) => parse_positive_usize(file, "output.mode", v)?,
        };
        let modes = match output.get("modes") {
            None => vec![mode],
            Some(toml::Value::Array(a)) => {
                let mut out = Vec::new();
                for v in a {
                    let n = parse_positive_usize(file, "output.modes", v)?;
                    if out.contains(&n) {
                        return Err(err(file, "output.modes", format!("mode {n} given twice")));
                    }
                    out.push(n);
                }
                if out.is_empty() {
                    return Err(err(file, "output.modes", "empty: list at least one mode"));
                }
                out
            }
            Some(_) => return Err(err(file, "output.modes", "expected a list of mode numbers")),
        };
        let frequency_hz = get_float(file, "output.frequency", &output, "frequency")?;
        if let Some(f) = frequency_hz {
            if f <= 0.0 {
                return Err(err(
                    file,
                    "output.frequency",
                    format!("must be > 0 Hz (got {f})"),
                ));
            }
            if model.forces.is_empty() {
                return Err(err(
                    file,
                    "output.frequency",
                    format!(
                        "a harmonic response needs [[forces]] in the model, and {} has none",
                        model.source
                    ),
                ));
            }
        }
        let section_m = match output.get("section") {
            None => None,
            Some(toml::Value::Array(a)) => {
                let ends: Option<Vec<f64>> = a.iter().map(float).collect();
                let length = model.conductor.length_m;
                match ends.as_deref() {
                    Some(&[from, to]) if 0.0 <= from && from < to && to <= length => {
                        let spacing = length / (RESPONSE_STATIONS - 1) as f64;
                        if to - from < spacing {
                            return Err(err(
                                file,
                                "output.section",
                                format!("shorter than the response stations' spacing, {spacing} m"),
                            ));
                        }
                        Some((from, to))
                    }
                    _ => {
                        return Err(err(
                            file,
                            "output.section",
                            format!(
                                "expected [from, to] in metres with 0 <= from < to <= {length}"
                            ),
                        ))
                    }
                }
            }
            Some(_) => return Err(err(file, "output.section", "expected [from, to] in metres")),
        };
        if section_m.is_some() && frequency_hz.is_none() {
            return Err(err(
                file,
                "output.section",
                "a section needs output.frequency (it bounds the harmonic RMS)",
            ));
        }
        Ok(Study {
            source: source.to_string(),
            model,
            device,
            axes,
            output: OutputSpec {
                modes,
                mode,
                frequency_hz,
                section_m,
            },
            study_sha256: crate::hash::sha256_hex(text.as_bytes()),
            model_sha256: crate::hash::sha256_hex(model_text.as_bytes()),
        })
    }

    /// The provenance of shard `k` of `n` of this study (`(1, 1)`: the whole study).
    pub fn provenance(&self, k: usize, n: usize) -> Provenance {
        Provenance {
            engine: env!("CARGO_PKG_VERSION").to_string(),
            study_sha256: self.study_sha256.clone(),
            model_sha256: self.model_sha256.clone(),
            shard: (k, n),
            configurations: self.len(),
        }
    }

    /// Number of configurations of the grid.
    pub fn len(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// True for a grid without configurations (never, for a parsed study).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Axis values of configuration `index` (last axis fastest), in axis order.
    pub fn values(&self, index: usize) -> Vec<f64> {
        let mut rest = index;
        let mut out = vec![0.0; self.axes.len()];
        for (k, a) in self.axes.iter().enumerate().rev() {
            out[k] = a.values[rest % a.values.len()];
            rest /= a.values.len();
        }
        out
    }

    /// The model of configuration `index`.
    pub fn configure(&self, index: usize) -> Model {
        let mut m = self.model.clone();
        let span_mass = m.span_mass_kg();
        for (a, v) in self.axes.iter().zip(self.values(index)) {
            let d = &mut m.attachments[self.device];
            match a.key {
                AxisKey::Mass => d.mass_kg = v,
                AxisKey::MassPercent => d.mass_kg = v / 100.0 * span_mass,
                AxisKey::Position => d.position_m = v,
                AxisKey::AbsorberMass => d.absorber.as_mut().expect("checked").mass_kg = v,
                AxisKey::AbsorberStiffness => {
                    d.absorber.as_mut().expect("checked").stiffness_n_m = v
                }
                AxisKey::AbsorberDamping => d.absorber.as_mut().expect("checked").damping_n_s_m = v,
                AxisKey::Tension => m.conductor.tension_n = v,
            }
        }
        m
    }

    /// The bare span of configuration `index`: its model without the studied device.
    pub fn bare(&self, index: usize) -> Model {
        without(&self.configure(index), Some(self.device))
    }

    /// Output column names, in order.
    pub fn columns(&self) -> Vec<String> {
        let mut c: Vec<String> = vec!["index".into(), "configurations".into()];
        c.extend(self.axes.iter().map(|a| a.key.column().to_string()));
        for n in &self.output.modes {
            for p in ["f{}_hz", "shift{}_hz", "mac{}", "rank{}", "flag{}"] {
                c.push(p.replace("{}", &n.to_string()));
            }
        }
        for s in [
            "nodes_m",
            "node_shifts_m",
            "device_loop",
            "loop_left_m",
            "loop_device_m",
            "loop_right_m",
            "shortening_left_m",
            "shortening_device_m",
            "shortening_right_m",
        ] {
            c.push(s.into());
        }
        if self.output.frequency_hz.is_some() {
            for s in [
                "rms_device_m",
                "rms_max_m",
                "bare_rms_max_m",
                "rms_mean_m",
                "bare_rms_mean_m",
                "reduction",
                "absorber_power_w",
            ] {
                c.push(s.into());
            }
        }
        c
    }

    /// The CSV header line (with its newline).
    pub fn csv_header(&self) -> String {
        let mut s = self.columns().join(",");
        s.push('\n');
        s
    }

    /// How many of the lowest modes each configuration of `model` is solved for: the
    /// highest output mode, one per absorber and one more.
    pub fn modes_to_solve(&self, model: &Model) -> usize {
        let top = self
            .output
            .modes
            .iter()
            .copied()
            .chain([self.output.mode])
            .max()
            .unwrap_or(1);
        top + model.device_unknown_count() + 1
    }
}

/// Conductor displacement of `u` at the [`MAC_SAMPLES`] interior sample points.
pub fn sample_shape(sys: &System, u: &[f64]) -> Vec<f64> {
    sample_points(sys)
        .iter()
        .map(|p| p.displacement(u))
        .collect()
}

/// [`sample_shape`] of each of `vectors`, the sample points located in the mesh once for all.
pub fn sample_shapes(sys: &System, vectors: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let points = sample_points(sys);
    vectors
        .iter()
        .map(|u| points.iter().map(|p| p.displacement(u)).collect())
        .collect()
}

/// The [`MAC_SAMPLES`] interior sample points, evenly spaced, as points of the conductor.
fn sample_points(sys: &System) -> Vec<fe::PointCoupling> {
    let l = sys.mesh.length();
    // the points ascend
    let mut walk = fe::AscendingLocator::default();
    (1..=MAC_SAMPLES)
        .map(|j| {
            let x = l * j as f64 / (MAC_SAMPLES + 1) as f64;
            fe::PointCoupling::located(&sys.mesh, &sys.dofs, x, walk.locate(&sys.mesh, x))
        })
        .collect()
}

/// Modal assurance criterion of two sampled shapes, (a·b)²/((a·a)(b·b)), in [0, 1].
pub fn mac(a: &[f64], b: &[f64]) -> f64 {
    mac_of(dot(a, b), dot(a, a), dot(b, b))
}

/// x·y, summed in order.
fn dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>()
}

/// [`mac`] from the products a·b, a·a and b·b.
fn mac_of(ab: f64, aa: f64, bb: f64) -> f64 {
    if aa <= 0.0 || bb <= 0.0 {
        return 0.0;
    }
    (ab * ab / (aa * bb)).clamp(0.0, 1.0)
}

/// Share of the kinetic energy of mode `u` carried by the absorber masses,
/// Σ m_a y_a² / uᵀMu, in [0, 1] (0 without absorbers). Kinetic, not strain, energy: at a
/// natural frequency both are equal in total, and the mass terms are local to the absorber
/// unknowns.
pub fn absorber_energy_share(sys: &System, model: &Model, u: &[f64]) -> f64 {
    (0..model.attachments.len())
        .filter_map(|a| one_absorber_share(sys, model, u, a))
        .sum::<f64>()
        .clamp(0.0, 1.0)
}

/// Share of the kinetic energy of mode `u` in the mass of attachment `a`'s absorber.
fn one_absorber_share(sys: &System, model: &Model, u: &[f64], a: usize) -> Option<f64> {
    let mass = model.attachments[a].absorber.as_ref()?.mass_kg;
    let y = u[sys.dofs.absorber[a]?];
    let total = sys.m.bilinear(u, u);
    (total > 0.0).then(|| (mass * y * y / total).clamp(0.0, 1.0))
}

/// Share of the kinetic energy of mode `u` in the clamped-base mode `r` of arm `side` of
/// Stockbridge damper `d`: the arm tip's motion (w_t, θ_t) projected on that mode's tip
/// shape φ_r (M_tt-orthonormal, [`crate::aeolian::impedance::Arm::clamped_modes`]), squared,
/// over uᵀMu. Summed over the arm's modes it is the tip's kinetic energy q_tᵀ M_tt q_t, so
/// each arm resonance is told apart from the other as an absorber's mode is.
fn arm_mode_share(sys: &System, u: &[f64], d: usize, side: usize, phi: [f64; 2]) -> Option<f64> {
    let tips = sys.dofs.stockbridge.get(d)?;
    let (w, t) = (tips[2 * side], tips[2 * side + 1]);
    let q = [u[w?], t.map_or(0.0, |t| u[t])];
    let am = sys.stockbridge_arms[d][side].matrices();
    let mtt = [
        [am.mass[2][2], am.mass[2][3]],
        [am.mass[3][2], am.mass[3][3]],
    ];
    let proj: f64 = (0..2)
        .map(|a| (0..2).map(|b| phi[a] * mtt[a][b] * q[b]).sum::<f64>())
        .sum();
    let total = sys.m.bilinear(u, u);
    (total > 0.0).then(|| (proj * proj / total).clamp(0.0, 1.0))
}

/// The modes of `table` (row indices, largest share first) with at least half the largest
/// of the shares `share` gives them: the candidates for one device's own mode.
fn candidates_by_share(modes: &Solved, share: impl Fn(&[f64]) -> Option<f64>) -> Vec<usize> {
    let mut shares: Vec<(usize, f64)> = modes
        .vectors
        .iter()
        .enumerate()
        .filter_map(|(j, u)| Some((j, share(u)?)))
        .collect();
    shares.sort_by(|p, q| q.1.total_cmp(&p.1));
    let best = shares.first().map_or(0.0, |p| p.1);
    shares
        .into_iter()
        .filter(|p| best > 0.0 && p.1 >= 0.5 * best)
        .map(|p| p.0)
        .collect()
}

/// For each device resonance within the computed modes, the modes of `table` (row indices,
/// largest share first) that may be its own. Each absorber whose fixed-base frequency
/// √(k/m)/2π lies within them adds one mode to the spectrum, its mass swinging on its
/// spring; each Stockbridge damper adds one per clamped-base arm mode (two per arm, one when
/// the tip rotation is massless: four resonances) below the top of the table, its
/// counterweight swinging on the messenger. Near tuning a device shares that motion with a
/// conductor mode. The candidates are the modes with at least half the largest share of
/// kinetic energy in that absorber's mass, or in that arm mode's coordinate
/// (`arm_mode_share`). Absorbers come first in model order, then the dampers'.
pub fn absorber_candidates(model: &Model, table: &ModalTable) -> Vec<Vec<usize>> {
    candidates_in(model, &Solved::of_table(table))
}

/// The computed modes of a modal solve, as the device-mode tests read them: the system,
/// the vectors in ascending frequency, and the highest frequency (Hz).
struct Solved<'a> {
    system: &'a System,
    vectors: &'a [Vec<f64>],
    top_hz: f64,
}

impl<'a> Solved<'a> {
    fn of_table(table: &'a ModalTable) -> Self {
        Solved {
            system: &table.system,
            vectors: &table.vectors,
            top_hz: table.rows.last().map_or(0.0, |r| r.frequency_hz),
        }
    }

    fn of_frequencies(table: &'a FrequencyTable) -> Self {
        Solved {
            system: &table.system,
            vectors: &table.vectors,
            top_hz: table.rows.last().map_or(0.0, |r| r.frequency_hz),
        }
    }
}

/// [`absorber_candidates`] of the modes `table`.
fn candidates_in(model: &Model, table: &Solved) -> Vec<Vec<usize>> {
    let top = table.top_hz;
    let lambda_top = (2.0 * std::f64::consts::PI * top).powi(2);
    let mut out = Vec::new();
    for (a, att) in model.attachments.iter().enumerate() {
        let Some(ab) = &att.absorber else { continue };
        if ab.natural_frequency_hz() > top {
            continue;
        }
        out.push(candidates_by_share(table, |u| {
            one_absorber_share(table.system, model, u, a)
        }));
    }
    for (d, sb) in model.stockbridges.iter().enumerate() {
        for (side, arm) in sb.damper.arms.iter().enumerate() {
            for (lambda, phi) in arm.clamped_modes() {
                if lambda > lambda_top {
                    continue;
                }
                out.push(candidates_by_share(table, |u| {
                    arm_mode_share(table.system, u, d, side, phi)
                }));
            }
        }
    }
    out
}

/// The devices' own modes among the modes of `table` (row indices): for each absorber and
/// each Stockbridge arm resonance of [`absorber_candidates`], the mode with the largest
/// share of kinetic energy in it (a mode already taken by another passes to the next
/// candidate).
pub fn absorber_modes(model: &Model, table: &ModalTable) -> Vec<usize> {
    own_modes(&absorber_candidates(model, table))
}

/// [`absorber_modes`] from the candidates of [`absorber_candidates`].
fn own_modes(candidates: &[Vec<usize>]) -> Vec<usize> {
    let mut own = Vec::new();
    for c in candidates {
        if let Some(&j) = c.iter().find(|j| !own.contains(*j)) {
            own.push(j);
        }
    }
    own
}

/// The ranks (1-based) mode `j` of `table` may have among the conductor modes, lowest
/// first: its rank in the sorted spectrum less the absorbers' own modes below it, counted
/// with every choice of [`absorber_candidates`] (those whose candidates all lie below `j`
/// surely are; those with any candidate below `j` may be).
fn conductor_rank_range(candidates: &[Vec<usize>], j: usize) -> (usize, usize) {
    let surely = candidates
        .iter()
        .filter(|c| !c.is_empty() && c.iter().all(|&k| k < j))
        .count();
    let maybe = candidates
        .iter()
        .filter(|c| c.iter().any(|&k| k < j))
        .count();
    (j + 1 - maybe, j + 1 - surely)
}

/// The rank (1-based) of each mode of `table` among the conductor modes, the modes left
/// when the absorbers' own ([`absorber_modes`]) are taken out; `None` for those.
pub fn conductor_ranks(model: &Model, table: &ModalTable) -> Vec<Option<usize>> {
    let own = absorber_modes(model, table);
    let mut next = 0;
    (0..table.rows.len())
        .map(|j| {
            if own.contains(&j) {
                None
            } else {
                next += 1;
                Some(next)
            }
        })
        .collect()
}

/// The reference of one bare span.
#[derive(Debug, Clone)]
pub struct Reference {
    /// Bare modes (all solved).
    pub table: ModalTable,
    /// Sampled conductor shapes of the bare modes.
    pub shapes: Vec<Vec<f64>>,
    /// RMS displacement along the bare span at the study frequency (m), over the section.
    pub rms: Option<SectionRms>,
}

/// RMS displacement of the conductor over the study's section at the study frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionRms {
    /// Largest RMS displacement (m).
    pub max_m: f64,
    /// Mean of the RMS displacement over the section (m): the average of evenly spaced
    /// stations, the way a row of sensors along it would see it.
    pub mean_m: f64,
}

/// Result of one configuration: its cells, in [`Study::columns`] order.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Configuration index.
    pub index: usize,
    /// The cells.
    pub cells: Vec<Cell>,
}

impl Row {
    /// The row as one CSV line (with its newline).
    pub fn csv(&self) -> String {
        // one line and one scratch buffer per row, not a string per cell and per number
        let mut s = String::with_capacity(24 * self.cells.len());
        let mut scratch = String::with_capacity(32);
        for (k, c) in self.cells.iter().enumerate() {
            if k > 0 {
                s.push(',');
            }
            c.write_csv(&mut s, &mut scratch);
        }
        s.push('\n');
        s
    }
}

/// RMS displacement over `section` (the whole span when `None`) and, when the model carries
/// attachments, the last one's RMS displacement (m) and the absorbers' power (W).
fn section_rms(
    model: &Model,
    f_hz: f64,
    section: Option<(f64, f64)>,
) -> Result<(SectionRms, Option<(f64, f64)>), Error> {
    let choice = harmonic::mesh_for(model, f_hz);
    choice.require_resolved(model)?;
    let sys = fe::discretise(model, choice.mesh)?;
    let h = Harmonic::new(model, &sys)?;
    let r = h.response(f_hz, RESPONSE_STATIONS)?;
    let (from, to) = section.unwrap_or((0.0, model.conductor.length_m));
    let inside: Vec<f64> = r
        .rms_displacement_m()
        .into_iter()
        .zip(&r.stations_m)
        .filter(|(_, &x)| from <= x && x <= to)
        .map(|(w, _)| w)
        .collect();
    if inside.is_empty() {
        // the study file's check (a section at least one station spacing long) prevents this
        return Err(SolveError::new(format!(
            "internal: no response station lies in the section [{from}, {to}] m"
        ))
        .into());
    }
    let rms = SectionRms {
        max_m: inside.iter().fold(0.0_f64, |a, &w| a.max(w)),
        mean_m: inside.iter().sum::<f64>() / inside.len() as f64,
    };
    let device = r.attachments.last().map(|a| {
        (
            a.conductor.abs() / std::f64::consts::SQRT_2,
            r.absorber_power_w(),
        )
    });
    Ok((rms, device))
}

/// Solves the bare reference of a model (already without the device).
pub fn reference(study: &Study, bare: &Model) -> Result<Reference, Error> {
    let count = study.modes_to_solve(bare);
    let table = modal_table::analyse(bare, Request::Lowest(count), &settings(count))?;
    let shapes = sample_shapes(&table.system, &table.vectors);
    let rms = match study.output.frequency_hz {
        Some(f) => Some(section_rms(bare, f, study.output.section_m)?.0),
        None => None,
    };
    Ok(Reference { table, shapes, rms })
}

/// Bare references keyed by the configuration's tension (bits of the f64).
pub type References = BTreeMap<u64, Reference>;

/// Solves the bare references every configuration in `indices` needs.
pub fn references(study: &Study, indices: &[usize]) -> Result<References, Error> {
    use rayon::prelude::*;
    let mut keys: BTreeMap<u64, usize> = BTreeMap::new();
    for &i in indices {
        keys.entry(study.configure(i).conductor.tension_n.to_bits())
            .or_insert(i);
    }
    let refs: Result<Vec<(u64, Reference)>, Error> = keys
        .into_par_iter()
        .map(|(k, i)| Ok((k, reference(study, &study.bare(i))?)))
        .collect();
    Ok(refs?.into_iter().collect())
}

fn list_or_empty(v: Option<Vec<f64>>) -> Cell {
    v.map_or(Cell::Empty, Cell::List)
}

fn opt(v: Option<f64>) -> Cell {
    v.map_or(Cell::Empty, Cell::Num)
}

/// Runs configuration `index` against its bare reference.
pub fn run_one(study: &Study, refs: &References, index: usize) -> Result<Row, Error> {
    let model = study.configure(index);
    let reference = refs
        .get(&model.conductor.tension_n.to_bits())
        .ok_or_else(|| SolveError::new("internal: no bare reference for this tension"))?;
    let count = study.modes_to_solve(&model);
    // the rows' frequencies and estimates only: the one shape read is the tracked mode's
    let table = modal_table::analyse_frequencies(&model, Request::Lowest(count), &settings(count))?;
    let shapes = sample_shapes(&table.system, &table.vectors);
    // each shape's squared norm once, for the MACs against every bare mode
    let norms: Vec<f64> = shapes.iter().map(|s| dot(s, s)).collect();
    // match bare mode n to the configuration's mode of largest MAC
    let track = |n: usize| -> (usize, f64) {
        let reference_shape = &reference.shapes[n - 1];
        let aa = dot(reference_shape, reference_shape);
        shapes
            .iter()
            .zip(&norms)
            .enumerate()
            .map(|(j, (s, &bb))| (j, mac_of(dot(reference_shape, s), aa, bb)))
            .fold((0, -1.0), |best, c| if c.1 > best.1 { c } else { best })
    };
    let candidates = candidates_in(&model, &Solved::of_frequencies(&table));
    let own = own_modes(&candidates);
    let bare_ranks = conductor_ranks(&study.bare(index), &reference.table);
    let mut cells = vec![Cell::Int(index), Cell::Int(study.len())];
    cells.extend(study.values(index).into_iter().map(Cell::Num));
    // the tracked mode's match, when it is also a reported one
    let mut tracked = None;
    for &n in &study.output.modes {
        let (j, m) = track(n);
        if n == study.output.mode {
            tracked = Some((j, m));
        }
        let f = table.rows[j].frequency_hz;
        let f0 = reference.table.rows[n - 1].frequency_hz;
        let mut flags = Vec::new();
        let (lo, hi) = conductor_rank_range(&candidates, j);
        // a crossing keeps the shape (high MAC) and changes rank; a low-MAC match has mixed
        // with its neighbours, and its rank says nothing more than `low_mac` does
        let kept = m >= MAC_THRESHOLD;
        match bare_ranks[n - 1] {
            _ if own.contains(&j) => flags.push("absorber_mode"),
            Some(r0) if kept && !(lo..=hi).contains(&r0) => flags.push("order_change"),
            // a bare mode that is itself another absorber's: compare whole-spectrum ranks
            None if kept && j + 1 != n => flags.push("order_change"),
            _ => {}
        }
        if m < MAC_THRESHOLD {
            flags.push("low_mac");
        }
        // the same check as the modal table's "not within the tolerance" line, per mode
        if table.rows[j].estimated_error > table.mesh.tolerance {
            flags.push("beyond_tolerance");
        }
        cells.push(Cell::Num(f));
        cells.push(Cell::Num(f - f0));
        cells.push(Cell::Num(m));
        cells.push(Cell::Int(j + 1));
        cells.push(Cell::Text(if flags.is_empty() {
            "ok".into()
        } else {
            flags.join("+")
        }));
    }
    // nodes and loops of the tracked mode
    let n = study.output.mode;
    let (j, _) = tracked.unwrap_or_else(|| track(n));
    let row = shape::features(&table.system, &table.vectors[j]);
    let bare_row = &reference.table.rows[n - 1];
    let same = row.nodes_m.len() == bare_row.nodes_m.len();
    let x = model.attachments[study.device].position_m;
    // loop k spans [edge_k, edge_{k+1}] with edges 0, nodes..., L
    let k = row.nodes_m.iter().filter(|&&node| node < x).count();
    let loop_at = |i: Option<usize>| i.and_then(|i| row.loop_lengths_m.get(i).copied());
    let short_at = |i: Option<usize>| {
        i.filter(|_| same)
            .and_then(|i| Some(bare_row.loop_lengths_m.get(i)? - row.loop_lengths_m.get(i)?))
    };
    let left = k.checked_sub(1);
    let right = Some(k + 1).filter(|r| *r < row.loop_lengths_m.len());
    cells.push(Cell::List(row.nodes_m.clone()));
    cells.push(list_or_empty(same.then(|| {
        row.nodes_m
            .iter()
            .zip(&bare_row.nodes_m)
            .map(|(a, b)| a - b)
            .collect()
    })));
    cells.push(Cell::Int(k + 1));
    cells.push(opt(loop_at(left)));
    cells.push(opt(loop_at(Some(k))));
    cells.push(opt(loop_at(right)));
    cells.push(opt(short_at(left)));
    cells.push(opt(short_at(Some(k))));
    cells.push(opt(short_at(right)));
    if let Some(f) = study.output.frequency_hz {
        // the studied device is moved last so the response's last attachment is it
        let mut m = model.clone();
        let d = m.attachments.remove(study.device);
        m.attachments.push(d);
        let (rms, device) = section_rms(&m, f, study.output.section_m)?;
        let (rms_device, power) = device.expect("the device is in the model");
        let nan = SectionRms {
            max_m: f64::NAN,
            mean_m: f64::NAN,
        };
        let bare = reference.rms.unwrap_or(nan);
        cells.push(Cell::Num(rms_device));
        cells.push(Cell::Num(rms.max_m));
        cells.push(Cell::Num(bare.max_m));
        cells.push(Cell::Num(rms.mean_m));
        cells.push(Cell::Num(bare.mean_m));
        cells.push(Cell::Num(1.0 - rms.max_m / bare.max_m));
        cells.push(Cell::Num(power));
    }
    Ok(Row { index, cells })
}

/// Runs the configurations `indices` in parallel (rayon); rows in the order of `indices`.
pub fn run(study: &Study, refs: &References, indices: &[usize]) -> Result<Vec<Row>, Error> {
    run_counted(study, refs, indices, &crate::progress::Bar::inert())
}

/// [`run`], counting each configuration done on `bar`.
pub fn run_counted(
    study: &Study,
    refs: &References,
    indices: &[usize],
    bar: &crate::progress::Bar,
) -> Result<Vec<Row>, Error> {
    use rayon::prelude::*;
    indices
        .par_iter()
        .map(|&i| {
            let row = run_one(study, refs, i);
            bar.inc(1);
            row
        })
        .collect()
}

/// The rows of a whole study as a JSON document: [`json_of_shard`] of shard 1/1.
pub fn json(study: &Study, rows: &[Row]) -> serde_json::Value {
    json_of_shard(study, rows, (1, 1))
}

/// The rows of shard `shard` = (K, N) as a JSON document `{ "study", "model", "provenance",
/// "configurations", "columns", "rows" }`, each row an object keyed by column; `provenance`
/// holds `engine`, `study_sha256`, `model_sha256` and `shard` (`"K/N"`), as [`Provenance`].
pub fn json_of_shard(study: &Study, rows: &[Row], shard: (usize, usize)) -> serde_json::Value {
    let columns = study.columns();
    let rows = rows
        .iter()
        .map(|r| columns.iter().cloned().zip(&r.cells).collect())
        .collect();
    let p = study.provenance(shard.0, shard.1);
    let doc = StudyDoc {
        study: &study.source,
        model: &study.model.source,
        provenance: ProvenanceDoc {
            engine: &p.engine,
            study_sha256: &p.study_sha256,
            model_sha256: &p.model_sha256,
            shard: format!("{}/{}", shard.0, shard.1),
        },
        configurations: study.len(),
        columns: &columns,
        rows,
    };
    serde_json::to_value(doc).expect("result documents hold plain data")
}

/// The rows of a study (or of one shard) as written in JSON.
#[derive(Debug, Clone, serde::Serialize)]
pub struct StudyDoc<'a> {
    /// The study file.
    pub study: &'a str,
    /// The model file.
    pub model: &'a str,
    /// Which engine, inputs and shard produced the rows.
    pub provenance: ProvenanceDoc<'a>,
    /// Configurations in the whole study.
    pub configurations: usize,
    /// The column names, in CSV order.
    pub columns: &'a [String],
    /// Each row, keyed by column.
    pub rows: Vec<std::collections::BTreeMap<String, &'a Cell>>,
}

/// The provenance of a study's rows in JSON (the CSV's `# spanfe-study` line).
#[derive(Debug, Clone, serde::Serialize)]
pub struct ProvenanceDoc<'a> {
    /// Engine version.
    pub engine: &'a str,
    /// SHA-256 of the study file.
    pub study_sha256: &'a str,
    /// SHA-256 of the model file.
    pub model_sha256: &'a str,
    /// `K/N`.
    pub shard: String,
}

#[cfg(test)]
mod tests {
    use super::{Cell, Provenance, Row};

    #[test]
    fn a_row_is_written_as_its_cells_joined_each_number_to_ten_digits() {
        let row = Row {
            index: 7,
            cells: vec![
                Cell::Int(7),
                Cell::Num(0.0),
                Cell::Num(-0.0),
                Cell::Num(1.234_567_890_123_45),
                Cell::Num(-9.876_543_210_987e-7),
                Cell::Num(1e-320),
                Cell::Num(3.0),
                Cell::List(vec![0.5, 2.000_000_000_04, -1e21]),
                Cell::List(Vec::new()),
                Cell::Text("low_mac+order_change".into()),
                Cell::Empty,
            ],
        };
        // each number by the rule itself: to ten significant digits through its decimal
        // form, then the shortest text that reads back as that
        let ten = |x: f64| -> String {
            let r: f64 = format!("{x:.9e}").parse().unwrap();
            if r == 0.0 {
                "0".into()
            } else {
                format!("{r}")
            }
        };
        let want = format!(
            "7,0,0,{},{},{},3,{};{};{},,low_mac+order_change,\n",
            ten(1.234_567_890_123_45),
            ten(-9.876_543_210_987e-7),
            ten(1e-320),
            ten(0.5),
            ten(2.000_000_000_04),
            ten(-1e21),
        );
        assert_eq!(row.csv(), want);
        assert!(
            want.starts_with("7,0,0,1.23456789,-0.0000009876543211,"),
            "{want}"
        );
    }

    #[test]
    fn numbers_written_directly_are_the_rule_s_text_at_every_magnitude() {
        // the rule: ten significant digits through the decimal form, then the shortest
        // text of that double; against it, numbers of every magnitude, digits that round
        // up into the next decade, and the edges of the direct path
        let rule = |x: f64| -> String {
            let r: f64 = format!("{x:.9e}").parse().unwrap();
            if r == 0.0 {
                "0".into()
            } else {
                format!("{r}")
            }
        };
        let mut xs = vec![
            super::SHORT_FROM,
            super::SHORT_TO,
            1e-301,
            2e15,
            9.999_999_999_6,
            9.999_999_999_4e-5,
            0.1,
            1.0,
            123_456_789_012.0,
            f64::MIN_POSITIVE,
            f64::MAX,
            f64::INFINITY,
            f64::NAN,
        ];
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..200_000 {
            // xorshift: a mantissa in [1, 10) and an exponent over the whole direct range
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let mantissa = 1.0 + 9.0 * (state >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = (state % 330) as i32 - 310;
            let sign = if state & 1 == 0 { 1.0 } else { -1.0 };
            xs.push(sign * mantissa * 10f64.powi(exponent));
        }
        let (mut out, mut scratch) = (String::new(), String::new());
        for x in xs {
            out.clear();
            super::write_num(&mut out, &mut scratch, x);
            assert_eq!(out, rule(x), "{x:e}");
        }
    }

    fn sample() -> Provenance {
        Provenance {
            engine: "0.1.0".into(),
            study_sha256: "ab".repeat(32),
            model_sha256: "cd".repeat(32),
            shard: (3, 8),
            configurations: 120,
        }
    }

    #[test]
    fn provenance_line_reads_back_and_malformed_lines_are_not_provenance() {
        let p = sample();
        let line = p.line();
        assert!(line.starts_with("# spanfe-study engine=0.1.0 study_sha256=abab"));
        assert_eq!(Provenance::parse(&line), Some(p.clone()));
        for bad in [
            line.replace("# ", "#"),
            line.replace("spanfe-study", "spanfe"),
            line.replace("shard=3/8", "shard=3"),
            line.replace("configurations=120", "configurations=many"),
            format!("{line} extra=1"),
            "index,configurations".to_string(),
            String::new(),
        ] {
            assert_eq!(Provenance::parse(&bad), None, "{bad}");
        }
    }

    #[test]
    fn mismatch_names_what_differs_and_ignores_the_shard() {
        let p = sample();
        let other_shard = Provenance {
            shard: (1, 8),
            ..p.clone()
        };
        assert_eq!(p.mismatch(&other_shard), None);
        let cases = [
            (
                Provenance {
                    engine: "0.2.0".into(),
                    ..p.clone()
                },
                "written by spanfe 0.2.0",
            ),
            (
                Provenance {
                    study_sha256: "ef".repeat(32),
                    ..p.clone()
                },
                "different study file",
            ),
            (
                Provenance {
                    model_sha256: "ef".repeat(32),
                    ..p.clone()
                },
                "different model file",
            ),
            (
                Provenance {
                    configurations: 7,
                    ..p.clone()
                },
                "7 configurations",
            ),
        ];
        for (q, why) in cases {
            let m = q.mismatch(&p).expect("a difference");
            assert!(m.contains(why), "{m}");
        }
    }
}
