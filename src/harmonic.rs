//! Steady-state harmonic response and frequency sweeps.
//!
//! Every force of the model acts at one circular frequency ω = 2πf (its own frequency in
//! the model file is replaced by the frequency asked for), F(t) = A sin ωt. The complex
//! amplitudes u of all unknowns solve
//!
//! ```text
//! [ K + iη K_b + iω C(ω) − ω² M ] u = f,        f = Σ A N(x_F)
//! ```
//!
//! with one complex-symmetric banded LDLᵀ per frequency ([`crate::banded`]), on the same
//! sparse pattern as K and M. The matrix is kept, entry by entry of that pattern, as a
//! polynomial in ω, A(ω) = K − ω²M + i(D₀ + ωD₁ + ω²D₂), so filling the band for a new
//! frequency is a few multiply-adds per entry. The response in time is w(x, t) = |w(x)| sin(ωt + arg w(x)):
//! amplitudes are peak values (m) and phases are relative to the forces (rad).
//!
//! ## Damping
//!
//! Each source of damping is stated where it enters; they add.
//!
//! * **Absorber dashpots** `c` (N s/m) of the suspended absorbers: [`System::c_devices`],
//!   viscous, always present (`damping = 0` when the file gives none).
//! * **Rayleigh** `rayleigh_alpha` α (1/s), `rayleigh_beta` β (s): C = α M_c + β K_c of the
//!   conductor alone ([`System::m_conductor`], [`System::k_conductor`]), viscous.
//! * **Loss factor** `loss_factor` η: hysteretic, iη K_b on the conductor's *bending*
//!   stiffness only (as the model file defines it: the inter-strand friction that causes it
//!   acts in bending; the tension stiffness is elastic). Harmonic analysis only.
//! * **Modal ratio** `modal_ratio` ζ: a viscous ratio for every mode of the conductor. The
//!   exact modal damping matrix M Φ diag(2ζω_j) Φᵀ M is dense, so the direct solve uses the
//!   frequency-dependent equivalent
//!
//!   ```text
//!   C_ζ(ω) = ζ ( K_c / ω + ω M_c ),    i.e.  iω C_ζ = iζ (K_c + ω² M_c).
//!   ```
//!
//!   In mode j of the bare conductor (K_c φ = ω_j² M_c φ) it adds iζ(ω_j² + ω²) to the
//!   modal equation, where exact viscous damping adds 2iζω_jω. The two agree at resonance
//!   (ω = ω_j) *and* in slope there; they differ by iζ(ω − ω_j)², which relative to
//!   |ω_j² − ω²| is ζ|ω − ω_j|/(ω + ω_j) < ζ. So every modal contribution is within a
//!   relative ζ of the viscous one at every frequency, and much closer near resonance, where
//!   damping matters. (A constant loss factor 2ζ, C = 2ζK_c/ω, is also exact at resonance
//!   but errs to first order in ω − ω_j.) The power it dissipates is computed from the
//!   same C_ζ(ω), so the energy balance below holds exactly.
//!
//! Without a `[damping]` table the conductor is undamped and only the absorber dashpots
//! dissipate; nothing is assumed silently ([`ConductorDamping::describe`] says so). An
//! undamped system driven exactly at one of its natural frequencies is singular and
//! reported as a [`SolveError`].
//!
//! ## Power
//!
//! The mean power a force puts in is ½ Re(conj(F) · iω u) = ½ ω Im(uᴴ f) (W), and a
//! dashpot c across a relative motion Δ dissipates ½ c ω² |Δ|². Since
//! Im(uᴴ A u) = ω uᴴ C u + η uᴴ K_b u for the real symmetric K, M, C, K_b,
//!
//! ```text
//! P_in = ½ ω Im(uᴴ f) = Σ_absorbers ½ c ω² |y − w(x_a)|² + ½ ω uᴴ (ω C_c(ω) + η K_b) u,
//! ```
//!
//! the second sum being the conductor's own damping; the tests check this balance.
//!
//! **Stockbridge dampers** (`[[attachments]]` with `stockbridge`) enter exactly in the
//! frequency domain: their arms' tips are unknowns of the system ([`crate::fe::coupling`]),
//! and each messenger's hysteretic loss is iη K_a on its bending stiffness (EI_m(1 + iη)),
//! so eliminating the tips would give the clamp's 2×2 dynamic stiffness
//! [`crate::aeolian::impedance::Stockbridge::dynamic_stiffness`] exactly. They dissipate
//! ½ ω uᴴ (Σ η_a K_a) u, which joins the balance above.
//!
//! ## Example: a damped absorber filters the conductor's motion as a base-excited oscillator
//!
//! ```
//! use spanfe::{fe, harmonic::{self, Harmonic}, model::Model};
//! let model = Model::from_toml_str(r#"
//!     [conductor]
//!     length = 7.32
//!     mass_per_length = 0.3493
//!     tension = 872.0
//!     flexural_rigidity = 149.9
//!     [supports]
//!     left = "pinned"
//!     right = "pinned"
//!     [[attachments]]
//!     position = 2.0
//!     absorber = { mass = 0.281, stiffness = 1000.0, damping = 5.0 }
//!     [damping]
//!     modal_ratio = 0.001
//!     [[forces]]
//!     position = 3.66
//!     amplitude = 1.0
//!     frequency = 9.5
//! "#, "example.toml").unwrap();
//! let sys = fe::discretise(&model, harmonic::mesh_for(&model, 9.5).mesh).unwrap();
//! let h = Harmonic::new(&model, &sys).unwrap();
//! let r = h.response(9.5, 11).unwrap();
//! let a = &r.attachments[0];
//! let w = 2.0 * std::f64::consts::PI * 9.5;
//! let (k, c, m) = (1000.0, 5.0, 0.281);
//! let t = ((k * k + (w * c).powi(2)) / ((k - m * w * w).powi(2) + (w * c).powi(2))).sqrt();
//! assert!((a.absorber.unwrap().abs() / a.conductor.abs() / t - 1.0).abs() < 1e-9);
//! assert!((r.input_power_w / r.dissipated_power_w() - 1.0).abs() < 1e-9);
//! ```

use crate::analytic;
use crate::banded::{BandLdl, BandMatrix, Scalar, C64};
use crate::error::{InputError, SolveError};
use crate::fe::{AscendingLocator, PointCoupling, System};
use crate::mesh::{self, MeshChoice};
use crate::model::Model;
use crate::sparse::SymCsc;
use rayon::prelude::*;
use std::f64::consts::PI;

/// The mesh of a harmonic job resolves the travelling waves up to this multiple of its
/// highest excitation frequency (the modes just above it still shape the response).
pub const MESH_FREQUENCY_FACTOR: f64 = 1.5;

/// The near field of a point load, the evanescent wave e^(−κ|x − x_F|) with
/// κ² = k² + T/EI, is resolved to this multiple of the model's mesh tolerance.
pub const NEAR_FIELD_TOLERANCE_FACTOR: f64 = 10.0;

/// Most frequencies one sweep may have.
pub const MAX_SWEEP_POINTS: usize = 1_000_000;

/// Stations along the span when none are asked for (every 1 % of the span).
pub const DEFAULT_STATIONS: usize = 101;

/// The mesh for a harmonic job whose highest excitation frequency is `f_max_hz` (Hz).
///
/// The finer of two [`mesh::choose`] meshes: one for the travelling waves up to
/// [`MESH_FREQUENCY_FACTOR`] · `f_max_hz`, and one for the evanescent near field that every
/// point load (force, mass, absorber spring) raises over a length 1/κ, κ² = k² + T/EI,
/// at [`NEAR_FIELD_TOLERANCE_FACTOR`] times the model's tolerance. The modal mesh alone
/// resolves the frequencies but not this near field: on the 7.32 m bench at 5 Hz it leaves
/// a relative error of 7·10⁻⁵ under the force, converging as h⁴. `[mesh] elements` in the
/// model overrides both.
pub fn mesh_for(model: &Model, f_max_hz: f64) -> MeshChoice {
    let far = mesh::choose(model, MESH_FREQUENCY_FACTOR * f_max_hz);
    let c = &model.conductor;
    let (t, ei, m) = (c.tension_n, c.flexural_rigidity_nm2, c.mass_per_length_kg_m);
    if model.mesh.elements.is_some() || ei <= 0.0 || t <= 0.0 {
        return far;
    }
    let k = analytic::wavenumber(f_max_hz, t, ei, m);
    let kappa2 = k * k + t / ei;
    // the frequency whose travelling wave is as short as the near field
    let f_near = ((ei * kappa2 * kappa2 + t * kappa2) / m).sqrt() / (2.0 * PI);
    let mut loose = model.clone();
    loose.mesh.tolerance = model.mesh.tolerance * NEAR_FIELD_TOLERANCE_FACTOR;
    let near = mesh::choose(&loose, f_near);
    if near.mesh.elements() > far.mesh.elements() {
        near
    } else {
        far
    }
}

/// The mesh and the assembled system of a harmonic job whose highest frequency is
/// `f_max_hz` (Hz): the mesh of [`mesh_for`], and with `[gravity]` the tangent system about
/// the sagged static state. `spanfe harmonic`, `spanfe sweep` and the Python bindings all
/// discretise through here, so they solve the same system.
pub fn discretise(
    model: &Model,
    f_max_hz: f64,
) -> Result<(MeshChoice, System), crate::error::Error> {
    let choice = mesh_for(model, f_max_hz);
    choice.require_resolved(model)?;
    let sys = crate::fe::discretise(model, choice.mesh.clone())?;
    Ok((choice, sys))
}

/// The frequencies f₀, f₀ + Δf, … ≤ f₁ (Hz) of a sweep, or why they are not a sweep.
pub fn frequency_grid(from_hz: f64, to_hz: f64, step_hz: f64) -> Result<Vec<f64>, String> {
    if !(from_hz.is_finite() && from_hz > 0.0) {
        return Err(format!("start frequency must be > 0 Hz (got {from_hz})"));
    }
    if !(to_hz.is_finite() && to_hz > from_hz) {
        return Err(format!(
            "end frequency must exceed the start, {from_hz} Hz (got {to_hz})"
        ));
    }
    if !(step_hz.is_finite() && step_hz > 0.0) {
        return Err(format!("step must be > 0 Hz (got {step_hz})"));
    }
    let steps = ((to_hz - from_hz) / step_hz * (1.0 + 1e-12)).floor();
    if steps + 1.0 > MAX_SWEEP_POINTS as f64 {
        return Err(format!(
            "{} frequencies exceed the limit of {MAX_SWEEP_POINTS}: use a larger step",
            steps + 1.0
        ));
    }
    Ok((0..=steps as usize)
        .map(|i| from_hz + i as f64 * step_hz)
        .collect())
}

/// Checks that `model` has something to drive it: an [`InputError`] on the key `forces`
/// when it has no `[[forces]]`.
pub fn require_forces(model: &Model) -> Result<(), InputError> {
    if model.forces.is_empty() {
        return Err(InputError::new(
            &model.source,
            "forces",
            "missing: a harmonic response needs at least one [[forces]] entry (position, amplitude, frequency)",
        ));
    }
    Ok(())
}

/// The conductor's own damping, resolved from the model's `[damping]` table (missing
/// entries are zero). See the module docs for how each enters.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConductorDamping {
    /// Viscous ratio ζ of the conductor's modes (dimensionless).
    pub modal_ratio: f64,
    /// Rayleigh mass coefficient α (1/s).
    pub rayleigh_alpha_per_s: f64,
    /// Rayleigh stiffness coefficient β (s).
    pub rayleigh_beta_s: f64,
    /// Hysteretic loss factor η on the bending stiffness (dimensionless).
    pub loss_factor: f64,
    /// True when the model has a `[damping]` table.
    pub given: bool,
}

impl ConductorDamping {
    /// The damping of `model`: zero, and `given = false`, without a `[damping]` table.
    pub fn from_model(model: &Model) -> Self {
        match &model.damping {
            None => Self::default(),
            Some(d) => Self {
                modal_ratio: d.modal_ratio.unwrap_or(0.0),
                rayleigh_alpha_per_s: d.rayleigh_alpha.unwrap_or(0.0),
                rayleigh_beta_s: d.rayleigh_beta.unwrap_or(0.0),
                loss_factor: d.loss_factor.unwrap_or(0.0),
                given: true,
            },
        }
    }

    /// True when the conductor itself dissipates nothing.
    pub fn is_zero(&self) -> bool {
        self.modal_ratio == 0.0
            && self.rayleigh_alpha_per_s == 0.0
            && self.rayleigh_beta_s == 0.0
            && self.loss_factor == 0.0
    }

    /// One line saying what damps the conductor.
    pub fn describe(&self) -> String {
        if !self.given {
            return "no [damping] table: the conductor is undamped; only absorber dashpots dissipate"
                .into();
        }
        let mut parts = Vec::new();
        if self.modal_ratio > 0.0 {
            parts.push(format!(
                "modal ratio ζ = {} (equivalent viscous C = ζ(K_c/ω + ωM_c), exact at resonance)",
                self.modal_ratio
            ));
        }
        if self.rayleigh_alpha_per_s > 0.0 || self.rayleigh_beta_s > 0.0 {
            parts.push(format!(
                "Rayleigh C = {}·M_c + {}·K_c",
                self.rayleigh_alpha_per_s, self.rayleigh_beta_s
            ));
        }
        if self.loss_factor > 0.0 {
            parts.push(format!(
                "loss factor η = {} on the bending stiffness",
                self.loss_factor
            ));
        }
        if parts.is_empty() {
            "[damping] gives zero: the conductor is undamped; only absorber dashpots dissipate"
                .into()
        } else {
            format!("{}; plus absorber dashpots", parts.join("; "))
        }
    }
}

/// A harmonic point force on the conductor.
#[derive(Debug, Clone, PartialEq)]
pub struct PointLoad {
    /// Where it acts.
    pub coupling: PointCoupling,
    /// Complex amplitude (N): a real A is the force A sin ωt.
    pub amplitude_n: C64,
}

/// The lower-triangle entries of the dynamic matrix's polynomial coefficients.
fn dynamic_entries(sys: &System, d: &ConductorDamping, kb: Option<&SymCsc>) -> Vec<Entry> {
    let p = sys.k.pattern();
    let (cp, ri) = (p.col_ptr(), p.row_idx());
    let v = |a: &SymCsc, k: usize| a.values()[k];
    let mut out = Vec::with_capacity(p.nnz().div_ceil(2) + p.dim());
    for j in 0..p.dim() {
        for k in cp[j]..cp[j + 1] {
            let i = ri[k];
            if i < j {
                continue;
            }
            let (kc, mc) = (v(&sys.k_conductor, k), v(&sys.m_conductor, k));
            let kb = kb.map_or(0.0, |kb| v(kb, k));
            let messenger = sys
                .messenger_loss
                .as_ref()
                .map_or(0.0, |l| v(&l.hysteretic, k));
            out.push(Entry {
                i,
                j,
                k: v(&sys.k, k),
                m: v(&sys.m, k),
                d0: d.modal_ratio * kc + d.loss_factor * kb + messenger,
                d1: v(&sys.c_devices, k) + d.rayleigh_beta_s * kc + d.rayleigh_alpha_per_s * mc,
                d2: d.modal_ratio * mc,
            });
        }
    }
    out
}

/// uᴴ A u for a real symmetric A: reᵀ A re + imᵀ A im.
fn hermitian_form(a: &SymCsc, u: &[C64]) -> f64 {
    let p = a.pattern();
    let (cp, ri, v) = (p.col_ptr(), p.row_idx(), a.values());
    let mut s = 0.0;
    for j in 0..p.dim() {
        let (mut re, mut im) = (0.0, 0.0);
        for k in cp[j]..cp[j + 1] {
            re += v[k] * u[ri[k]].re;
            im += v[k] * u[ri[k]].im;
        }
        s += re * u[j].re + im * u[j].im;
    }
    s
}

/// One stored entry (i ≥ j) of the dynamic matrix, written as a polynomial in ω:
/// A(ω) = K − ω²M + i(D₀ + ωD₁ + ω²D₂) with D₀ = ζK_c + ηK_b + Σ η_a K_a (the
/// Stockbridge messengers), D₁ = C_devices + βK_c + αM_c,
/// D₂ = ζM_c.
#[derive(Debug, Clone, Copy)]
struct Entry {
    i: usize,
    j: usize,
    k: f64,
    m: f64,
    d0: f64,
    d1: f64,
    d2: f64,
}

#[derive(Debug, Clone, Copy)]
struct AbsorberLink {
    dof: usize,
    damping_n_s_m: f64,
}

/// The harmonic problem of one discretised model: matrices, damping and loads, ready to be
/// solved at any frequency. Cheap to share between threads.
#[derive(Debug, Clone)]
pub struct Harmonic<'a> {
    sys: &'a System,
    damping: ConductorDamping,
    k_bending: Option<SymCsc>,
    entries: Vec<Entry>,
    bandwidth: usize,
    names: Vec<String>,
    absorbers: Vec<Option<AbsorberLink>>,
    loads: Vec<PointLoad>,
    load: Vec<C64>,
}

/// The response of every attachment.
#[derive(Debug, Clone, PartialEq)]
pub struct AttachmentResponse {
    /// Attachment label.
    pub name: String,
    /// Position (m).
    pub position_m: f64,
    /// Complex amplitude of the conductor under the attachment (m).
    pub conductor: C64,
    /// Complex amplitude of the suspended absorber mass (m), when there is one.
    pub absorber: Option<C64>,
    /// Mean power dissipated by the absorber's dashpot, ½ c ω² |y − w|² (W).
    pub absorber_power_w: Option<f64>,
}

/// The steady state at one frequency.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Excitation frequency (Hz).
    pub frequency_hz: f64,
    /// Complex amplitudes of all unknowns (m, rad).
    pub u: Vec<C64>,
    /// Stations along the span (m), evenly spaced, both supports included.
    pub stations_m: Vec<f64>,
    /// Complex conductor amplitude at each station (m).
    pub stations: Vec<C64>,
    /// Each attachment, in model order.
    pub attachments: Vec<AttachmentResponse>,
    /// Mean power the forces put in (W).
    pub input_power_w: f64,
    /// Mean power dissipated by the conductor's own damping (W).
    pub conductor_power_w: f64,
    /// Mean power dissipated by the Stockbridge dampers (W).
    pub stockbridge_power_w: f64,
}

impl Response {
    /// Circular frequency ω (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.frequency_hz
    }

    /// Peak displacement amplitude at each station (m).
    pub fn amplitude_m(&self) -> Vec<f64> {
        self.stations.iter().map(|w| w.abs()).collect()
    }

    /// Phase at each station relative to the forces (rad): w = |w| sin(ωt + phase).
    pub fn phase_rad(&self) -> Vec<f64> {
        self.stations.iter().map(|w| w.arg()).collect()
    }

    /// RMS displacement at each station, amplitude/√2 (m).
    pub fn rms_displacement_m(&self) -> Vec<f64> {
        self.stations
            .iter()
            .map(|w| w.abs() / std::f64::consts::SQRT_2)
            .collect()
    }

    /// RMS acceleration at each station, ω² · amplitude/√2 (m/s²).
    pub fn rms_acceleration_m_s2(&self) -> Vec<f64> {
        let w2 = self.omega().powi(2);
        self.stations
            .iter()
            .map(|w| w2 * w.abs() / std::f64::consts::SQRT_2)
            .collect()
    }

    /// Total power dissipated by the absorbers' dashpots (W).
    pub fn absorber_power_w(&self) -> f64 {
        self.attachments
            .iter()
            .filter_map(|a| a.absorber_power_w)
            .sum()
    }

    /// Total dissipated power, absorbers, Stockbridge dampers and conductor (W); equals
    /// [`Response::input_power_w`] in steady state.
    pub fn dissipated_power_w(&self) -> f64 {
        self.absorber_power_w() + self.stockbridge_power_w + self.conductor_power_w
    }
}

/// One frequency of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Complex conductor amplitude at each probe (m).
    pub probes: Vec<C64>,
    /// Complex conductor amplitude under each attachment (m).
    pub attachments: Vec<C64>,
    /// Complex amplitude of each absorber mass (m), `None` without an absorber.
    pub absorbers: Vec<Option<C64>>,
    /// Power dissipated by each absorber's dashpot (W), `None` without an absorber.
    pub absorber_power_w: Vec<Option<f64>>,
    /// Mean power the forces put in (W).
    pub input_power_w: f64,
}

/// A frequency response function: the steady state at each frequency of a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Probe positions (m).
    pub probes_m: Vec<f64>,
    /// One entry per frequency, in the order asked for.
    pub points: Vec<SweepPoint>,
}

impl<'a> Harmonic<'a> {
    /// The harmonic problem of `model` discretised as `sys` (assembled from `model`), loaded
    /// by the model's `[[forces]]`, damped by its `[damping]` and its absorbers.
    ///
    /// # Errors
    /// An [`InputError`] on the key `forces` when the model has none.
    pub fn new(model: &Model, sys: &'a System) -> Result<Self, InputError> {
        require_forces(model)?;
        let loads = model
            .forces
            .iter()
            .zip(&sys.forces)
            .map(|(f, c)| PointLoad {
                coupling: c.clone(),
                amplitude_n: C64::from_real(f.amplitude_n),
            })
            .collect();
        let damping = ConductorDamping::from_model(model);
        let k_bending = (damping.loss_factor > 0.0).then(|| sys.bending_stiffness());
        let absorbers = model
            .attachments
            .iter()
            .zip(&sys.dofs.absorber)
            .map(|(a, d)| match (&a.absorber, d) {
                (Some(abs), Some(dof)) => Some(AbsorberLink {
                    dof: *dof,
                    damping_n_s_m: abs.damping_n_s_m,
                }),
                _ => None,
            })
            .collect();
        let entries = dynamic_entries(sys, &damping, k_bending.as_ref());
        let mut h = Self {
            sys,
            damping,
            k_bending,
            entries,
            bandwidth: sys.k.pattern().half_bandwidth(),
            names: model.attachments.iter().map(|a| a.name.clone()).collect(),
            absorbers,
            loads: Vec::new(),
            load: Vec::new(),
        };
        h.set_loads(loads);
        Ok(h)
    }

    /// Replaces the loads (complex amplitudes in N at points of the conductor).
    pub fn set_loads(&mut self, loads: Vec<PointLoad>) {
        let mut f = vec![C64::zero(); self.sys.len()];
        for l in &loads {
            l.coupling.add_force(&mut f, l.amplitude_n);
        }
        self.loads = loads;
        self.load = f;
    }

    /// The loads.
    pub fn loads(&self) -> &[PointLoad] {
        &self.loads
    }

    /// The conductor damping in use.
    pub fn damping(&self) -> &ConductorDamping {
        &self.damping
    }

    /// The discretised system.
    pub fn system(&self) -> &System {
        self.sys
    }

    /// Solves for the complex amplitudes at `f_hz` (Hz) into `u` (length = unknowns).
    ///
    /// # Errors
    /// A [`SolveError`] when the dynamic matrix is singular to working precision: an
    /// undamped system driven at one of its natural frequencies.
    pub fn solve_into(&self, f_hz: f64, u: &mut [C64]) -> Result<(), SolveError> {
        let omega = 2.0 * PI * f_hz;
        let w2 = omega * omega;
        let mut band = BandMatrix::zeros(self.sys.len(), self.bandwidth);
        // the largest entry of the dynamic matrix bounds the energies of the response
        let mut scale = 0.0f64;
        for e in &self.entries {
            scale = scale.max(
                e.k.abs() + w2 * e.m.abs() + e.d0.abs() + omega * e.d1.abs() + w2 * e.d2.abs(),
            );
            band.set(
                e.i,
                e.j,
                C64::new(e.k - w2 * e.m, e.d0 + omega * e.d1 + w2 * e.d2),
            );
        }
        let ldl = BandLdl::factor(band).map_err(|b| {
            SolveError::breakdown(b, format!(
                "the dynamic matrix is singular at {f_hz} Hz (relative pivot {:.1e} at unknown {}): \
                 an undamped resonance; add [damping] or move the frequency",
                b.relative_pivot, b.row
            ))
        })?;
        u.copy_from_slice(&self.load);
        ldl.solve_in_place(u);
        // values at the edge of double precision (masses or stiffnesses of 1e300, β = 1e300)
        // overflow the factor or the solve: say so rather than print NaN or infinity
        if let Some(row) = u
            .iter()
            .position(|v| !(v.re.is_finite() && v.im.is_finite()))
        {
            return Err(SolveError::new(format!(
                "the harmonic solve at {f_hz} Hz overflowed (a non-finite amplitude at unknown {row}): \
                 the model's values span more than double precision can hold"
            )));
        }
        // a finite amplitude can still overflow what is made of it: accelerations ω²|u|,
        // powers ω|F||u|, energies |u|²‖K − ω²M‖ (forces of 1e300 N)
        let peak = u.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let push = self.load.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let derived = [
            peak * w2.max(1.0),
            peak * push * omega.max(1.0),
            peak * peak * scale * self.sys.len() as f64,
        ];
        if derived.iter().any(|d| d.is_nan() || *d >= 1e300) {
            return Err(SolveError::new(format!(
                "the harmonic response at {f_hz} Hz overflows double precision (amplitude {peak:.1e} m \
                 under forces of {push:.1e} N): the model's values span more than it can hold"
            )));
        }
        Ok(())
    }

    /// The complex amplitudes of all unknowns at `f_hz` (Hz); see [`Harmonic::solve_into`].
    pub fn solve(&self, f_hz: f64) -> Result<Vec<C64>, SolveError> {
        let mut u = vec![C64::zero(); self.sys.len()];
        self.solve_into(f_hz, &mut u)?;
        Ok(u)
    }

    /// Mean input power ½ ω Im(uᴴ f) of the loads for the solution `u` at `f_hz` (W).
    pub fn input_power_w(&self, u: &[C64], f_hz: f64) -> f64 {
        let omega = 2.0 * PI * f_hz;
        let im: f64 = u
            .iter()
            .zip(&self.load)
            .map(|(u, f)| (u.conj() * *f).im)
            .sum();
        0.5 * omega * im
    }

    /// Mean power dissipated by the conductor's own damping for `u` at `f_hz` (W):
    /// ½ ω uᴴ(ω C_c(ω) + η K_b)u.
    pub fn conductor_power_w(&self, u: &[C64], f_hz: f64) -> f64 {
        let omega = 2.0 * PI * f_hz;
        let d = &self.damping;
        let s = self.sys;
        let mut p = 0.0;
        let kc = d.modal_ratio + d.rayleigh_beta_s * omega;
        if kc != 0.0 {
            p += kc * hermitian_form(&s.k_conductor, u);
        }
        let mc = d.modal_ratio * omega * omega + d.rayleigh_alpha_per_s * omega;
        if mc != 0.0 {
            p += mc * hermitian_form(&s.m_conductor, u);
        }
        if let Some(kb) = &self.k_bending {
            p += d.loss_factor * hermitian_form(kb, u);
        }
        0.5 * omega * p
    }

    /// Mean power dissipated by the Stockbridge dampers for `u` at `f_hz` (W):
    /// ½ ω uᴴ (Σ η_a K_a) u over the messengers' hysteretic loss.
    pub fn stockbridge_power_w(&self, u: &[C64], f_hz: f64) -> f64 {
        let omega = 2.0 * PI * f_hz;
        self.sys
            .messenger_loss
            .as_ref()
            .map_or(0.0, |l| 0.5 * omega * hermitian_form(&l.hysteretic, u))
    }

    /// Complex amplitude of attachment `i`'s absorber mass in `u` (m), if it has one.
    pub fn absorber_amplitude(&self, u: &[C64], i: usize) -> Option<C64> {
        self.absorbers[i].map(|a| u[a.dof])
    }

    /// Power dissipated by attachment `i`'s dashpot, ½ c ω² |y − w|², for `u` at `f_hz` (W).
    pub fn absorber_power_w(&self, u: &[C64], f_hz: f64, i: usize) -> Option<f64> {
        self.absorbers[i].map(|a| {
            let omega = 2.0 * PI * f_hz;
            let rel = u[a.dof] - self.sys.attachments[i].displacement(u);
            0.5 * a.damping_n_s_m * omega * omega * rel.abs().powi(2)
        })
    }

    /// The steady state at `f_hz` (Hz), read at `stations` ≥ 2 evenly spaced points (both
    /// supports included) and at every attachment.
    pub fn response(&self, f_hz: f64, stations: usize) -> Result<Response, SolveError> {
        let u = self.solve(f_hz)?;
        let length = self.sys.mesh.length();
        let k = stations.max(2);
        let stations_m: Vec<f64> = (0..k)
            .map(|i| {
                if i + 1 == k {
                    length
                } else {
                    length * i as f64 / (k - 1) as f64
                }
            })
            .collect();
        // the stations ascend
        let (mesh, dofs) = (&self.sys.mesh, &self.sys.dofs);
        let mut walk = AscendingLocator::default();
        let station_values = stations_m
            .iter()
            .map(|&x| PointCoupling::located(mesh, dofs, x, walk.locate(mesh, x)).displacement(&u))
            .collect();
        let attachments = self
            .sys
            .attachments
            .iter()
            .enumerate()
            .map(|(i, pc)| AttachmentResponse {
                name: self.names[i].clone(),
                position_m: pc.x_m,
                conductor: pc.displacement(&u),
                absorber: self.absorber_amplitude(&u, i),
                absorber_power_w: self.absorber_power_w(&u, f_hz, i),
            })
            .collect();
        Ok(Response {
            frequency_hz: f_hz,
            input_power_w: self.input_power_w(&u, f_hz),
            conductor_power_w: self.conductor_power_w(&u, f_hz),
            stockbridge_power_w: self.stockbridge_power_w(&u, f_hz),
            stations_m,
            stations: station_values,
            attachments,
            u,
        })
    }

    /// The response at each of `frequencies_hz` (Hz) at the probe positions `probes_m` (m)
    /// and at every attachment, solved in parallel (rayon) over the frequencies, each worker
    /// with its own solution buffer; the sparse pattern and band are shared.
    pub fn sweep(&self, frequencies_hz: &[f64], probes_m: &[f64]) -> Result<Sweep, SolveError> {
        let probes: Vec<PointCoupling> =
            probes_m.iter().map(|&x| self.sys.coupling_at(x)).collect();
        let n = self.sys.len();
        let bar = crate::progress::start("sweep", "frequencies", frequencies_hz.len());
        let points = frequencies_hz
            .par_iter()
            .with_min_len(4)
            .map_init(
                || vec![C64::zero(); n],
                |u, &f| -> Result<SweepPoint, SolveError> {
                    self.solve_into(f, u)?;
                    bar.inc(1);
                    let m = self.sys.attachments.len();
                    Ok(SweepPoint {
                        frequency_hz: f,
                        probes: probes.iter().map(|p| p.displacement(u)).collect(),
                        attachments: self
                            .sys
                            .attachments
                            .iter()
                            .map(|p| p.displacement(u))
                            .collect(),
                        absorbers: (0..m).map(|i| self.absorber_amplitude(u, i)).collect(),
                        absorber_power_w: (0..m).map(|i| self.absorber_power_w(u, f, i)).collect(),
                        input_power_w: self.input_power_w(u, f),
                    })
                },
            )
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Sweep {
            probes_m: probes_m.to_vec(),
            points,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fe::discretise;

    fn model(text: &str) -> Model {
        Model::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
    }

    const BENCH: &str = r#"
        [conductor]
        length = 7.32
        mass_per_length = 0.3493
        tension = 872.0
        diameter = 0.0144
        youngs_modulus = 71e9
        [supports]
        left = "pinned"
        right = "pinned"
    "#;

    #[test]
    fn a_response_whose_powers_overflow_is_a_failed_solve_and_one_just_below_scales_exactly() {
        // amplitudes of about 1e-5 m per newton: 1e300 N leaves |u| finite (1e295 m) but
        // its power ω|F||u| and energy |u|²‖K‖ overflow; 1e100 N is linear scaling of 1 N
        let at = |amplitude: f64| {
            let m = model(&format!(
                "{BENCH}\n[damping]\nmodal_ratio = 0.001\n[[forces]]\nposition = 3.66\n\
                 amplitude = {amplitude:e}\nfrequency = 32.0\n"
            ));
            let sys = discretise(&m, mesh_for(&m, 32.0).mesh).unwrap();
            Harmonic::new(&m, &sys).unwrap().solve(32.0)
        };
        let e = at(1e300).unwrap_err().to_string();
        assert!(e.contains("overflows double precision"), "{e}");
        let (one, big) = (at(1.0).unwrap(), at(1e100).unwrap());
        let peak = one.iter().fold(0.0f64, |p, a| p.max(a.abs()));
        assert!(peak > 1e-9 && peak < 1e-2, "{peak}");
        for (a, b) in one.iter().zip(&big) {
            let d = C64::new(b.re - 1e100 * a.re, b.im - 1e100 * a.im).abs();
            assert!(d <= 1e-9 * 1e100 * peak, "{d:e}");
        }
    }

    fn bench_ei() -> f64 {
        71e9 * PI * 0.0144f64.powi(4) / 64.0
    }

    fn rel(a: C64, b: C64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// Exact modal series of the pinned bench span under a unit point force at `xf`:
    /// Σ φ_j(x) φ_j(x_f) / (mL/2 · (ω_j² − ω² + d(ω_j, ω))), φ_j = sin(jπx/L).
    fn pinned_series(x: f64, xf: f64, omega: f64, d: impl Fn(f64, f64) -> C64) -> C64 {
        let (l, m, t, ei) = (7.32, 0.3493, 872.0, bench_ei());
        let mut s = C64::zero();
        // smallest terms first; they decay as 1/j⁴, so 20 000 modes leave < 1e-13
        for j in (1..=20_000).rev() {
            let wj = 2.0 * PI * analytic::pinned_beam_frequency_hz(j, l, t, ei, m);
            let k = j as f64 * PI / l;
            let num = (k * x).sin() * (k * xf).sin() / (0.5 * m * l);
            s += C64::from_real(num) / (C64::from_real(wj * wj - omega * omega) + d(wj, omega));
        }
        s
    }

    fn bare(damping: &str, f: f64) -> Model {
        model(&format!(
            "{BENCH}\n[damping]\n{damping}\n[[forces]]\nposition = 2.1\namplitude = 1.0\nfrequency = {f}\n"
        ))
    }

    /// Worst relative error of the FE response against the series at a few stations (the
    /// force point 2.1 m is a node; the others fall inside elements).
    fn worst_against_series(
        zeta_law: impl Fn(f64, f64) -> C64 + Copy,
        damping: &str,
        f: f64,
    ) -> f64 {
        let m = bare(damping, f);
        let sys = discretise(&m, mesh_for(&m, f).mesh).unwrap();
        let u = Harmonic::new(&m, &sys).unwrap().solve(f).unwrap();
        let omega = 2.0 * PI * f;
        [0.7, 2.1, 3.3, 5.55]
            .iter()
            .map(|&x| {
                rel(
                    sys.displacement_at(&u, x),
                    pinned_series(x, 2.1, omega, zeta_law),
                )
            })
            .fold(0.0, f64::max)
    }

    fn f1() -> f64 {
        analytic::pinned_beam_frequency_hz(1, 7.32, 872.0, bench_ei(), 0.3493)
    }

    #[test]
    fn pinned_span_matches_the_modal_series_with_the_same_damping_law() {
        // the FE with C_ζ(ω) is the series with iζ(ω_j² + ω²): only discretisation differs
        let zeta = 1e-3;
        let law = move |wj: f64, w: f64| C64::new(0.0, zeta * (wj * wj + w * w));
        for f in [0.4, 5.0, 0.995 * f1(), f1(), 23.0, 41.0] {
            let e = worst_against_series(law, &format!("modal_ratio = {zeta}"), f);
            assert!(e < 1e-5, "f = {f} Hz: relative error {e:.2e}");
        }
    }

    #[test]
    fn equivalent_modal_damping_is_within_zeta_of_exact_viscous_damping() {
        // against true viscous modal damping 2iζω_jω: each modal term is within a relative ζ,
        // so the sum is within ζ·Σ|term| (more than ζ|Σ| where the modes cancel); and at
        // resonance the two laws coincide
        let zeta = 1e-3;
        let d = format!("modal_ratio = {zeta}");
        let viscous = move |wj: f64, w: f64| C64::new(0.0, 2.0 * zeta * wj * w);
        let at_resonance = worst_against_series(viscous, &d, f1());
        assert!(at_resonance < 1e-5, "at resonance: {at_resonance:.2e}");
        let (l, mass, t, ei) = (7.32, 0.3493, 872.0, bench_ei());
        let mut seen: f64 = 0.0;
        for f in [5.0, 0.98 * f1(), 23.0, 41.0] {
            let m = bare(&d, f);
            let sys = discretise(&m, mesh_for(&m, f).mesh).unwrap();
            let u = Harmonic::new(&m, &sys).unwrap().solve(f).unwrap();
            let omega = 2.0 * PI * f;
            for x in [0.7, 2.1, 3.3, 5.55] {
                let exact = pinned_series(x, 2.1, omega, viscous);
                let magnitudes: f64 = (1..=20_000)
                    .rev()
                    .map(|j| {
                        let wj = 2.0 * PI * analytic::pinned_beam_frequency_hz(j, l, t, ei, mass);
                        let k = j as f64 * PI / l;
                        let num = (k * x).sin() * (k * 2.1).sin() / (0.5 * mass * l);
                        num.abs()
                            / (C64::from_real(wj * wj - omega * omega) + viscous(wj, omega)).abs()
                    })
                    .sum();
                let err = (sys.displacement_at(&u, x) - exact).abs();
                assert!(
                    err < zeta * magnitudes,
                    "f = {f} Hz, x = {x}: {err:.2e} vs bound {:.2e}",
                    zeta * magnitudes
                );
                seen = seen.max(err / (zeta * magnitudes));
            }
        }
        // the laws differ by a visible part of the bound somewhere: the test can tell them
        // apart (at some stations the modal terms' differences cancel)
        assert!(
            seen > 1e-2,
            "the laws differ: the test can tell ({seen:.2e})"
        );
        // a constant loss factor 2ζ, exact at resonance too, is worse off resonance
        let eq = worst_against_series(viscous, &d, 23.0);
        let lf = worst_against_series(viscous, &format!("loss_factor = {}", 2.0 * zeta), 23.0);
        assert!(lf > 2.0 * eq, "loss factor {lf:.2e} vs equivalent {eq:.2e}");
    }

    const ROBOTS: &str = r#"
        [[attachments]]
        name = "robot"
        position = 2.0
        mass = 0.404
        absorber = { mass = 0.281, stiffness = 1000.0, damping = 5.0 }
        [[attachments]]
        name = "absorber"
        position = 5.3
        absorber = { mass = 0.15, stiffness = 2500.0, damping = 1.5 }
        [[attachments]]
        name = "mass"
        position = 6.1
        mass = 0.2
    "#;

    fn loaded(damping: &str) -> Model {
        model(&format!(
            "{BENCH}\n{ROBOTS}\n{damping}\n[[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 30.0\n\
             [[forces]]\nposition = 0.9\namplitude = -0.4\nfrequency = 30.0\n"
        ))
    }

    #[test]
    fn absorber_moves_as_a_base_excited_oscillator() {
        // m_d ÿ + c(ẏ − ẇ) + k(y − w) = 0 for any conductor motion w:
        // y/w = (k + iωc)/(k − m_d ω² + iωc)
        let m = loaded("[damping]\nmodal_ratio = 0.001");
        let sys = discretise(&m, mesh_for(&m, 60.0).mesh).unwrap();
        let h = Harmonic::new(&m, &sys).unwrap();
        for f in [3.0, 9.49, 20.6, 60.0] {
            let r = h.response(f, 5).unwrap();
            let w = 2.0 * PI * f;
            for (a, att) in r.attachments.iter().zip(&m.attachments) {
                let Some(abs) = &att.absorber else {
                    assert!(a.absorber.is_none() && a.absorber_power_w.is_none());
                    continue;
                };
                let (k, c, md) = (abs.stiffness_n_m, abs.damping_n_s_m, abs.mass_kg);
                let want = C64::new(k, w * c) / C64::new(k - md * w * w, w * c);
                let got = a.absorber.unwrap() / a.conductor;
                assert!(
                    rel(got, want) < 1e-12,
                    "{} at {f} Hz: {got:?} vs {want:?}",
                    a.name
                );
                let p = 0.5 * c * w * w * (a.absorber.unwrap() - a.conductor).abs().powi(2);
                assert!((a.absorber_power_w.unwrap() / p - 1.0).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn input_power_equals_dissipated_power() {
        // on the mesh the job would choose for each frequency, the balance holds to ~1e-12;
        // it holds only to round-off, ε·Σ|Im A||u|²/Im(uᴴAu), which grows as (kh)⁻⁴ for a
        // smooth response on a mesh much finer than its wavelength (next test)
        let all = "[damping]\nmodal_ratio = 0.002\nrayleigh_alpha = 0.05\nrayleigh_beta = 1e-5\nloss_factor = 0.01";
        let mut worst: f64 = 0.0;
        for d in ["", "[damping]\nmodal_ratio = 0.001", all] {
            let m = loaded(d);
            for f in [0.5, 1.7, 3.0, 5.0, 9.49, 22.0, 61.3, 150.0] {
                let sys = discretise(&m, mesh_for(&m, f).mesh).unwrap();
                let r = Harmonic::new(&m, &sys).unwrap().response(f, 3).unwrap();
                let (pin, pout) = (r.input_power_w, r.dissipated_power_w());
                assert!(pin > 0.0, "{d} {f} Hz: input {pin}");
                let e = (pin / pout - 1.0).abs();
                assert!(e < 1e-9, "{d} {f} Hz: {pin} in, {pout} out");
                worst = worst.max(e);
                if d.is_empty() {
                    assert_eq!(r.conductor_power_w, 0.0);
                } else {
                    assert!(r.conductor_power_w > 0.0);
                }
            }
        }
        eprintln!("energy balance: worst relative imbalance {worst:.1e}");
    }

    #[test]
    fn energy_balance_on_a_shared_sweep_mesh_holds_to_round_off() {
        let m = loaded("[damping]\nmodal_ratio = 0.001\nloss_factor = 0.005");
        let sys = discretise(&m, mesh_for(&m, 60.0).mesh).unwrap();
        let h = Harmonic::new(&m, &sys).unwrap();
        let freqs = frequency_grid(0.5, 60.0, 0.5).unwrap();
        let s = h.sweep(&freqs, &[]).unwrap();
        let mut worst: f64 = 0.0;
        for (p, &f) in s.points.iter().zip(&freqs) {
            let u = h.solve(f).unwrap();
            let out = h.conductor_power_w(&u, f) + p.absorber_power_w.iter().flatten().sum::<f64>();
            worst = worst.max((p.input_power_w / out - 1.0).abs());
        }
        eprintln!("energy balance over a 0.5–60 Hz sweep on one mesh: worst {worst:.1e}");
        assert!(worst < 1e-7, "{worst:.1e}");
    }

    #[test]
    fn sweep_equals_single_solves() {
        let m = loaded("[damping]\nmodal_ratio = 0.001\nloss_factor = 0.002");
        let sys = discretise(&m, mesh_for(&m, 40.0).mesh).unwrap();
        let h = Harmonic::new(&m, &sys).unwrap();
        let freqs = frequency_grid(2.0, 40.0, 0.25).unwrap();
        assert_eq!(freqs.len(), 153);
        let probes = [0.0, 1.234, 3.66, 7.32];
        let s = h.sweep(&freqs, &probes).unwrap();
        assert_eq!(s.points.len(), freqs.len());
        for (p, &f) in s.points.iter().zip(&freqs).step_by(7) {
            assert_eq!(p.frequency_hz, f);
            let r = h.response(f, 2).unwrap();
            for (&x, got) in probes.iter().zip(&p.probes) {
                let want = sys.displacement_at(&r.u, x);
                assert!((*got - want).abs() <= 1e-14 * want.abs(), "{f} Hz, x = {x}");
            }
            assert_eq!(p.input_power_w, r.input_power_w);
            for (i, a) in r.attachments.iter().enumerate() {
                assert_eq!(p.attachments[i], a.conductor);
                assert_eq!(p.absorbers[i], a.absorber);
                assert_eq!(p.absorber_power_w[i], a.absorber_power_w);
            }
        }
        // supports do not move
        assert!(s
            .points
            .iter()
            .all(|p| p.probes[0].abs() == 0.0 && p.probes[3].abs() == 0.0));
    }

    #[test]
    fn heavy_mass_on_a_light_conductor_is_a_single_degree_of_freedom() {
        // a 1 kg mass at midspan of a nearly massless tensioned beam: the static stiffness
        // of the pinned beam-column under a central load, k = 2Tκ/(κL/2 − tanh κL/2) with
        // κ = √(T/EI), and Rayleigh β K gives c = βk on that shape
        let (l, t, ei, m0, beta): (f64, f64, f64, f64, f64) = (2.0, 1000.0, 1.0, 1.0, 2e-3);
        let m = model(&format!(
            "[conductor]\nlength = {l}\nmass_per_length = 1e-7\ntension = {t}\nflexural_rigidity = {ei}\n\
             [supports]\nleft = \"pinned\"\nright = \"pinned\"\n\
             [[attachments]]\nposition = 1.0\nmass = {m0}\n\
             [damping]\nrayleigh_beta = {beta}\n\
             [[forces]]\nposition = 1.0\namplitude = 2.0\nfrequency = 5.0\n"
        ));
        let kappa = (t / ei).sqrt();
        let x = 0.5 * kappa * l;
        let k = 2.0 * t * kappa / (x - x.tanh());
        let fn_hz = (k / m0).sqrt() / (2.0 * PI);
        let sys = discretise(&m, mesh_for(&m, 3.0 * fn_hz).mesh).unwrap();
        let h = Harmonic::new(&m, &sys).unwrap();
        for f in [0.3 * fn_hz, 0.97 * fn_hz, fn_hz, 1.1 * fn_hz, 3.0 * fn_hz] {
            let w = 2.0 * PI * f;
            let want = C64::from_real(2.0) / C64::new(k - m0 * w * w, w * beta * k);
            let r = h.response(f, 3).unwrap();
            let got = r.attachments[0].conductor;
            assert!(rel(got, want) < 1e-6, "{f} Hz: {got:?} vs {want:?}");
            // SDOF power ½ c ω² |u|² with c = βk
            let p = 0.5 * beta * k * w * w * want.abs().powi(2);
            assert!((r.input_power_w / p - 1.0).abs() < 1e-6);
        }
    }

    #[test]
    fn loss_factor_acts_on_bending_only() {
        let text = |ei: f64| {
            format!(
                "[conductor]\nlength = 10.0\nmass_per_length = 1.0\ntension = 1000.0\nflexural_rigidity = {ei}\n\
                 [supports]\nleft = \"pinned\"\nright = \"clamped\"\n[damping]\nloss_factor = 0.05\n\
                 [[forces]]\nposition = 3.0\namplitude = 1.0\nfrequency = 4.0\n"
            )
        };
        let string = model(&text(0.0));
        let sys = discretise(&string, mesh_for(&string, 4.0).mesh).unwrap();
        let r = Harmonic::new(&string, &sys)
            .unwrap()
            .response(4.0, 3)
            .unwrap();
        assert_eq!(r.conductor_power_w, 0.0);
        let beam = model(&text(50.0));
        let sys = discretise(&beam, mesh_for(&beam, 4.0).mesh).unwrap();
        let r = Harmonic::new(&beam, &sys)
            .unwrap()
            .response(4.0, 3)
            .unwrap();
        assert!(r.conductor_power_w > 0.0);
        assert!((r.input_power_w / r.dissipated_power_w() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn undamped_conductor_is_stated_not_assumed() {
        let m = model(&format!(
            "{BENCH}\n[[forces]]\nposition = 1.0\namplitude = 1.0\nfrequency = 5.0\n"
        ));
        let d = ConductorDamping::from_model(&m);
        assert!(!d.given && d.is_zero());
        assert!(d.describe().contains("undamped"));
        let with = ConductorDamping::from_model(&bare("modal_ratio = 0.001", 5.0));
        assert!(with.given && with.describe().contains("0.001"));
        let none = model(BENCH);
        let sys = discretise(&none, mesh_for(&none, 5.0).mesh).unwrap();
        let e = Harmonic::new(&none, &sys).unwrap_err();
        assert_eq!(e.key, "forces");
    }

    #[test]
    fn frequency_grids_include_both_ends_and_reject_nonsense() {
        let g = frequency_grid(1.0, 2.0, 0.1).unwrap();
        assert_eq!(g.len(), 11);
        assert!((g[10] - 2.0).abs() < 1e-12);
        assert_eq!(frequency_grid(1.0, 2.05, 0.1).unwrap().len(), 11);
        assert!(frequency_grid(0.0, 2.0, 0.1).is_err());
        assert!(frequency_grid(2.0, 2.0, 0.1).is_err());
        assert!(frequency_grid(1.0, 2.0, 0.0).is_err());
        assert!(frequency_grid(1.0, 2.0, -0.1).is_err());
        assert!(frequency_grid(1.0, 1e7, 1.0).is_err());
        assert!(frequency_grid(1.0, f64::NAN, 1.0).is_err());
    }
}
