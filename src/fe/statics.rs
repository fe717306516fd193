//! Gravity prestress: the static sag of the conductor under its own weight and the weight
//! of every device, which [`crate::fe`] linearises the dynamics about.
//!
//! ## What the model's numbers mean here
//!
//! - `conductor.tension` is the horizontal tension H (N) at the supports in the sagged
//!   state; it is what the solver holds fixed.
//! - `conductor.mass_per_length` m (kg/m) is the mass per unit length of the conductor
//!   stretched to H (as on a taut line). The mass per unstretched length is then
//!   m₀ = m (1 + H/EA), and a span with vanishing sag has exactly the taut model's mass.
//! - Device positions are material points: the place on the conductor (m from the left
//!   support, measured along the straight reference chord) where the device is clamped.
//!   Under sag the point also moves horizontally by u; reports give both.
//! - The supports are level and hold u and w (and θ when clamped). Sag is measured
//!   vertically, positive downwards, from the chord between them.
//!
//! ## The static problem
//!
//! The unknowns are the nodal (u, w, θ) of the frame elements ([`crate::frame`], or
//! [`crate::frame::quintic`], each element's interior condensed in every evaluation) and
//! the stretch ratio ρ = L₀/L (unstretched length over span), which plays the part of the support
//! pull. To hold H exactly, the solver frees u at the right support and pulls that end
//! with H; ρ must then bring the end back onto its support, u_R = 0:
//!
//! ```text
//! R(q, ρ) = f_int(q, ρ) − λ f_ext(ρ) − H e_R = 0,   f_ext: m₀ρ g per reference length + device weights
//! u_R(q) = 0
//! ```
//!
//! Newton–Raphson solves the bordered system
//!
//! ```text
//! [K_T   ∂R/∂ρ] [Δq]   [ −R ]
//! [e_Rᵀ    0  ] [Δρ] = [−u_R]
//! ```
//!
//! by block elimination, with two solves on the banded factor of K_T. The border is well
//! conditioned for any EA/H: lengthening the conductor at a fixed pull slides its free end
//! out by about LΔρ. (Holding both ends and bordering with the left reaction instead makes
//! the Schur complement the small difference of two EA-sized numbers.)
//!
//! Three devices make it converge in a few iterations even for EA/H = 10⁷:
//!
//! - *Predictor.* The first guess is the taut span's linear deflection under the weight
//!   with u and ρ set so that every element carries H (on the straight chord the tangent
//!   cannot see that sag lengthens the conductor).
//! - *Stretch-consistent update.* After each step u is rebuilt from the left support so
//!   that every element's mean stretch is the step's linear prediction; the second-order
//!   lengthening ½δw'² of a transverse step, times EA, would otherwise confine Newton to
//!   tiny steps.
//! - *Line search and load steps.* Each step is damped by a backtracking line search on
//!   ½‖(R/F, u_R/(LH/EA))‖² (F the largest nodal load); the weight is applied in one load
//!   step, halved from the last converged state whenever Newton fails, up to
//!   [`StaticSettings::max_step_cuts`] times.
//!
//! On the quintic the cubic frame element's equilibrium on the same mesh is solved first,
//! and the quintic's Newton starts from it at full weight: the cubic's state is within its
//! discretisation error of the quintic's, so a few iterations converge quadratically,
//! where load-stepping the quintic from the straight chord met elements whose interior has
//! no equilibrium (partly compressed early iterates) and crawled.
//!
//! Convergence is a relative residual below [`StaticSettings::tolerance`], or a stall at
//! the round-off floor (see [`StaticSettings`]). Failure is a [`SolveError`] that lists
//! what was tried and the residuals of the last step.
//!
//! ## What the static state reports
//!
//! Two quantities that are easily confused are kept apart. The *axial force* N(X) along
//! the span ([`StaticState::axial_force_n`]) is recovered from equilibrium: nothing pulls
//! horizontally, so the part left of a section transmits the left support's H and V less
//! the weight between, and N is that force on the sagged conductor's tangent; it converges
//! with the slope (h³) and equals H at a level clamp. The *support reactions*
//! ([`Reaction`]) are the nodal residual f_int − f_ext at the support's unknowns, the
//! variationally consistent reactions: horizontal H, vertical, and the moment of a clamp.
//!
//! ## The mesh of a sagged span
//!
//! [`sagged_mesh`] sizes the mesh with [`estimated_relative_error`], the taut element's
//! error model plus the term the sag adds, calibrated against converged references
//! (tests/statics.rs, tests/sagged_quintic.rs); [`static_mesh`] uses it for the `static` job.
//!
//! ## The prestressed system
//!
//! [`crate::fe::discretise()`] linearises about the converged state (the element tangents,
//! the conductor's and the devices' mass in u and w, the absorbers as on the taut span),
//! numbered by [`crate::fe::dofs`]: node by node, (u, w, θ) then any absorber.

use crate::banded::{BandLdl, BandMatrix};
use crate::element;
use crate::error::SolveError;
use crate::fe::dofs::{self, DofMap};
use crate::fe::{scatter, PARALLEL_ELEMENTS};
use crate::frame::{self, Section, Vector6, TRANSVERSE};
use crate::mesh::{self, Mesh, MeshChoice};
pub use crate::model::{requirements, Prestressing};
use crate::model::{Model, Support};
use crate::sparse::{Pattern, SymCsc};
use rayon::prelude::*;
use std::sync::Arc;

/// A node's static unknowns as the solve carries them: (u, w, θ⁻, θ⁺), the slope on the
/// node's left and on its right, which differ at a slope hinge only
/// ([`crate::fe::dofs::hinged`]).
type Nodal = [f64; 4];

/// The [`Nodal`] slot of an element's local unknown `i` of (u₁, w₁, θ₁, u₂, w₂, θ₂): the
/// element's slope is θ⁺ of its left node and θ⁻ of its right one.
fn slot(i: usize) -> usize {
    match i {
        2 => 3,
        5 => 2,
        i => i % 3,
    }
}

/// The global unknowns of node `i`'s [`Nodal`] slots: θ⁻ and θ⁺ are the same one but at a
/// hinge, so a step moves both and both slots' loads act on it.
fn node_dofs(d: &DofMap, i: usize) -> [Option<usize>; 4] {
    [d.u[i], d.w[i], d.theta[i], d.theta_after[i]]
}

/// Elements the `static` job uses when the model does not fix the mesh (at least).
pub const DEFAULT_STATIC_ELEMENTS: usize = 400;

/// Newton–Raphson controls of the static solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticSettings {
    /// Relative residual at convergence: ‖R‖∞ over the largest nodal load, and |g| over H
    /// (default 1e-10). Where Newton stalls below the round-off floor
    /// 64 ε (max N + EA·max|w'|·max|w|/h + EI·max|w|/h³) (N) the state is accepted too: w
    /// is stored to ε·|w|, and slopes and curvatures are its differences over h.
    pub tolerance: f64,
    /// Newton iterations allowed per load step (default 30).
    pub max_iterations: usize,
    /// Times a failed load step may be halved (default 12).
    pub max_step_cuts: usize,
    /// Newton iterations allowed over all load steps (default 2000): bounds the work of a
    /// solve whose steps keep failing and being halved.
    pub max_total_iterations: usize,
}

impl Default for StaticSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-10,
            max_iterations: 30,
            max_step_cuts: 12,
            max_total_iterations: 2000,
        }
    }
}

/// One Newton iteration, for the record.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct NewtonRecord {
    /// Gravity load factor of the step (1 = full weight).
    pub load_factor: f64,
    /// Iteration number within the step (0 = the state the step started from).
    pub iteration: usize,
    /// Relative residual max(‖R‖∞/F, |g|/H) before the update.
    pub residual: f64,
    /// Line-search step length taken after this evaluation (0 when converged).
    pub step_length: f64,
}

/// Force (and moment) a support exerts on the conductor: the nodal residual
/// f_int − f_ext at the support's unknowns of the converged state.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Reaction {
    /// Horizontal pull, outwards from the span (N).
    pub horizontal_n: f64,
    /// Vertical support force, upwards (N).
    pub vertical_n: f64,
    /// Moment about the horizontal axis (N m); zero at a pinned end. Positive when it
    /// turns the conductor's end towards increasing θ (sagging slope).
    pub moment_nm: f64,
}

/// Where a device sits on the mesh and what it weighs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeviceLoad {
    /// Host element.
    pub element: usize,
    /// Local coordinate in the host element.
    pub xi: f64,
    /// Weight carried at the clamp (N): in-span mass and absorber mass (or a Stockbridge
    /// damper's whole mass) times g.
    pub weight_n: f64,
}

/// A point of the sagged conductor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticPoint {
    /// Reference (material) position X (m).
    pub reference_position_m: f64,
    /// Horizontal position X + u (m) from the left support.
    pub x_m: f64,
    /// Sag below the chord (m).
    pub sag_m: f64,
    /// Slope d(sag)/dx of the sag profile (positive where the sag grows to the right).
    pub slope: f64,
    /// Axial force N (N, tension positive): the force the span transmits across the
    /// section, (H, V(X)) by the equilibrium of the part left of it, projected on the
    /// tangent of the sagged conductor (see [`StaticState::axial_force_n`]).
    pub tension_n: f64,
}

/// The converged static state.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticState {
    /// The mesh (reference positions).
    pub mesh: Mesh,
    /// (u, w, θ) at every node: horizontal displacement (m), sag (m, downwards), dw/dX (on
    /// the node's left at a slope hinge, [`crate::fe::dofs::hinged`]).
    pub nodes: Vec<[f64; 3]>,
    /// dw/dX on the right of every node: θ of [`nodes`](Self::nodes) except at a slope
    /// hinge.
    pub theta_after: Vec<f64>,
    /// Section data, with the stretch ratio ρ = L₀/L found.
    pub section: Section,
    /// Mass per reference length m₀ρ (kg/m).
    pub mass_per_reference_length_kg_m: f64,
    /// Gravitational acceleration (m/s²).
    pub g_m_s2: f64,
    /// Horizontal tension achieved at the left support (N).
    pub horizontal_tension_n: f64,
    /// Mean axial force EA(s̄/ρ − 1) of each element's strain field (N). It converges
    /// to the element's mean of N(X) as h²; for N at a point use
    /// [`StaticState::axial_force_n`].
    pub element_tension_n: Vec<f64>,
    /// Mean stretch s̄ of each element (current over reference length).
    pub element_stretch: Vec<f64>,
    /// The element the state was solved on ([`crate::frame`] or [`crate::frame::quintic`]).
    pub element: element::Kind,
    /// Each element's interior unknowns at equilibrium (m), in the quintic frame element's
    /// order (α₁, α₂, α₃, β₁, β₂): the axial bubbles of u ([`frame::axial_field`]) and, on
    /// the quintic, the two bubbles of w ([`element::quintic`]). The cubic frame element
    /// has one axial bubble 4ξ(1 − ξ)α₁ and no others (zeros).
    pub element_interior: Vec<[f64; 5]>,
    /// Reactions of the left and right supports.
    pub reactions: [Reaction; 2],
    /// Each attachment's place and weight, in model order.
    pub devices: Vec<DeviceLoad>,
    /// Total weight carried (N): conductor and devices.
    pub total_weight_n: f64,
    /// Load steps that converged.
    pub load_steps: usize,
    /// Newton iterations in all (evaluations that were followed by an update); on the
    /// quintic, the cubic equilibrium's it starts from included.
    pub iterations: usize,
    /// Every evaluation, in order.
    pub history: Vec<NewtonRecord>,
}

/// The closed forms the static state is checked against.
pub mod closed_form {
    /// Midspan sag of a parabolic cable, m g L²/(8H) (m), for mass `m` (kg/m), `g` (m/s²),
    /// span `l` (m), horizontal tension `h` (N).
    pub fn parabolic_sag_m(m: f64, g: f64, l: f64, h: f64) -> f64 {
        m * g * l * l / (8.0 * h)
    }

    /// Midspan sag of the inextensible catenary, H/(mg)·(cosh(mgL/2H) − 1) (m).
    pub fn catenary_sag_m(m: f64, g: f64, l: f64, h: f64) -> f64 {
        let a = m * g * l / (2.0 * h);
        // cosh a − 1 = 2 sinh²(a/2), without cancellation
        h / (m * g) * 2.0 * (0.5 * a).sinh().powi(2)
    }

    /// The elastic catenary between level supports: (midspan sag (m), unstretched
    /// length (m)) for weight `w0` per unstretched length (N/m), span `l` (m), horizontal
    /// tension `h` (N) and axial rigidity `ea` (N).
    pub fn elastic_catenary(w0: f64, l: f64, h: f64, ea: f64) -> (f64, f64) {
        // span condition L = H L₀/EA + (2H/w₀) asinh(w₀L₀/2H), increasing in L₀
        let span = |l0: f64| h * l0 / ea + 2.0 * h / w0 * (w0 * l0 / (2.0 * h)).asinh();
        let mut l0 = l;
        for _ in 0..100 {
            let v = 0.5 * w0 * l0;
            let d = h / ea + 1.0 / (1.0 + (v / h).powi(2)).sqrt();
            let step = (span(l0) - l) / d;
            l0 -= step;
            if step.abs() <= 1e-15 * l {
                break;
            }
        }
        let v = 0.5 * w0 * l0;
        let sag = v * v / (w0 * ((h * h + v * v).sqrt() + h)) + w0 * l0 * l0 / (8.0 * ea);
        (sag, l0)
    }

    /// Irvine's parameter λ² = (mgL/H)² L/(H L_e/EA), L_e ≈ L(1 + 8(d/L)²) with the
    /// parabolic sag d, for mass `m` (kg/m), `g`, span `l` (m), tension `h` (N), `ea` (N).
    pub fn irvine_lambda_squared(m: f64, g: f64, l: f64, h: f64, ea: f64) -> f64 {
        let d = parabolic_sag_m(m, g, l, h);
        let le = l * (1.0 + 8.0 * (d / l).powi(2));
        (m * g * l / h).powi(2) * l / (h * le / ea)
    }

    /// The `k`-th (k ≥ 1) symmetric in-plane root ω̄ = ωL/√(H/m) of Irvine's equation
    /// tan(ω̄/2) = ω̄/2 − (4/λ²)(ω̄/2)³ for `lambda2` = λ² > 0.
    ///
    /// tan x − x + (4/λ²)x³ increases strictly on each branch ((2k−1)π/2, (2k+1)π/2) of
    /// tan, so each branch holds exactly one root, found by bisection.
    pub fn irvine_symmetric_root(lambda2: f64, k: usize) -> f64 {
        use std::f64::consts::PI;
        let f = |x: f64| x.tan() - x + 4.0 / lambda2 * x.powi(3);
        let (mut lo, mut hi) = (
            (2.0 * k as f64 - 1.0) * PI / 2.0,
            (2.0 * k as f64 + 1.0) * PI / 2.0,
        );
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo + hi
    }
}

/// Global unknowns of element `e`'s (u₁, w₁, θ₁, u₂, w₂, θ₂), `None` where held.
pub fn frame_dofs(d: &DofMap, e: usize) -> [Option<usize>; 6] {
    d.frame_dofs(e)
}

/// Constant of the sag part of the sagged error model: [`mesh::ERROR_CONSTANT_SAG`].
pub const ERROR_CONSTANT_SAG: f64 = mesh::ERROR_CONSTANT_SAG;

/// Estimated relative error of an in-plane frequency of the sagged span `model` for a wave of
/// wavenumber `k` (rad/m) on elements of length `h` (m): [`mesh::bulk_error`].
pub fn estimated_relative_error(model: &Model, k: f64, h: f64) -> f64 {
    mesh::bulk_error(model, k, h)
}

/// The automatic mesh of a sagged span for frequencies up to `f_max_hz`: [`mesh::choose`],
/// which sizes a `[gravity]` model's elements with the sagged element's error model.
pub fn sagged_mesh(model: &Model, f_max_hz: f64) -> MeshChoice {
    mesh::choose(model, f_max_hz)
}

/// The mesh of the `static` job: the model's `[mesh] elements` if given, else at least
/// [`DEFAULT_STATIC_ELEMENTS`] elements and what [`sagged_mesh`] chooses for the lowest 12
/// modes; nodes at every device, graded into clamped ends.
pub fn static_mesh(model: &Model) -> MeshChoice {
    let c = &model.conductor;
    let f12 = crate::analytic::pinned_beam_frequency_hz(
        12,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    )
    .max(crate::analytic::clamped_beam_frequency_hz(
        12,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    ));
    let mut choice = sagged_mesh(model, f12);
    if !choice.fixed_by_model && choice.mesh.elements() < DEFAULT_STATIC_ELEMENTS {
        choice.mesh = mesh::graded(model, DEFAULT_STATIC_ELEMENTS, f12);
    }
    choice
}

/// The static problem on one mesh.
#[derive(Clone)]
struct Problem<'a> {
    mesh: &'a Mesh,
    dofs: DofMap,
    /// The frame element: the cubic's α, or the quintic's five interior unknowns,
    /// condensed element by element.
    kind: element::Kind,
    pattern: Arc<Pattern>,
    ea: f64,
    ei: f64,
    /// Mass per unstretched length (kg/m).
    m0: f64,
    g: f64,
    h_target: f64,
    devices: Vec<DeviceLoad>,
    /// The free u of the right end, pulled by H.
    right_u: usize,
    /// Weight of each residual row in its norms: 1 on the force rows (u, w), 1/h̄ on the
    /// moment rows (θ), h̄ the mean element length, so that a norm is a force in any units
    /// (a plain norm would weigh moments against forces by the unit of length).
    row_weight: Vec<f64>,
}

/// What the static solve reads of one element, its interior condensed.
struct ElementState {
    /// Internal nodal force ∂Ũ/∂q (N, N m).
    force: Vector6,
    /// ∂force/∂ρ at fixed nodal values (N), the interior following.
    force_rho: Vector6,
    /// The condensed tangent, when asked for.
    tangent: Option<frame::Matrix6>,
    /// Mean axial force (N).
    axial_force_n: f64,
    /// Mean stretch s̄.
    mean_stretch: f64,
    /// The interior at equilibrium, in the order of [`StaticState::element_interior`].
    interior: [f64; 5],
}

/// Residual, its derivatives and scales at one state. The constraint is the right end's
/// horizontal displacement u_R (m), which must vanish; ρ moves it, linearly through
/// `residual_rho`.
struct Evaluation {
    residual: Vec<f64>,
    residual_rho: Vec<f64>,
    tangent: Option<SymCsc>,
    constraint: f64,
    max_axial_force: f64,
    /// Each quintic element's interior at equilibrium (empty on the cubic).
    interiors: Vec<[f64; 5]>,
}

impl Problem<'_> {
    /// Element `e`'s (u₁, w₁, θ₁, u₂, w₂, θ₂): the slope on its side of each node.
    fn local(&self, nodal: &[Nodal], e: usize) -> Vector6 {
        let (a, b) = (nodal[e], nodal[e + 1]);
        [a[0], a[1], a[3], b[0], b[1], b[2]]
    }

    /// The section at unstretched excess `delta` = ρ − 1. The model's EI is the
    /// conductor's at tension H, as on a taut line; the element takes it per unstretched
    /// length, EI₀ = EI/(1 + H/EA), so that a vanishing sag gives the taut span exactly.
    fn section(&self, delta: f64) -> Section {
        Section {
            axial_rigidity_n: self.ea,
            flexural_rigidity_nm2: self.ei / (1.0 + self.h_target / self.ea),
            unstretched_excess: delta,
        }
    }

    /// External load at full weight on every node (N, N m), in the slots of [`Nodal`]: an
    /// element's moment on its left node goes to that node's θ⁺, on its right node to θ⁻.
    fn external(&self, delta: f64, lambda: f64) -> Vec<Nodal> {
        let mut f = vec![[0.0; 4]; self.mesh.x.len()];
        let q = lambda * self.m0 * (1.0 + delta) * self.g;
        for e in 0..self.mesh.elements() {
            let l = frame::uniform_load(self.mesh.element_length(e), q);
            for i in 0..6 {
                f[e + i / 3][slot(i)] += l[i];
            }
        }
        for dv in &self.devices {
            let n = element::shape(dv.xi, self.mesh.element_length(dv.element));
            for (k, &p) in TRANSVERSE.iter().enumerate() {
                f[dv.element + p / 3][slot(p)] += lambda * dv.weight_n * n[k];
            }
        }
        f
    }

    /// Element `e` at nodal state `nodal`, excess `delta`, load factor `lambda`, its interior
    /// condensed: at equilibrium alone for the cubic's α (no load acts on it), under the
    /// weight on the quintic's w bubbles.
    fn element(
        &self,
        nodal: &[Nodal],
        e: usize,
        delta: f64,
        lambda: f64,
        tangent: bool,
        start: Option<&[f64; 5]>,
    ) -> ElementState {
        let h = self.mesh.element_length(e);
        let q = self.local(nodal, e);
        let sec = self.section(delta);
        match self.kind {
            element::Kind::Cubic => {
                let r = frame::evaluate(h, &q, &sec, tangent);
                ElementState {
                    force: r.force,
                    force_rho: r.force_rho,
                    tangent: r.tangent,
                    axial_force_n: r.axial_force_n,
                    mean_stretch: r.mean_stretch,
                    interior: [r.bubble_m, 0.0, 0.0, 0.0, 0.0],
                }
            }
            element::Kind::Quintic => {
                let load_rho = lambda * self.m0 * self.g;
                let load = load_rho * (1.0 + delta);
                let r = frame::quintic::evaluate(h, &q, &sec, load, load_rho, tangent, start);
                ElementState {
                    force: r.force,
                    force_rho: r.force_rho,
                    tangent: r.tangent,
                    axial_force_n: r.axial_force_n,
                    mean_stretch: r.mean_stretch,
                    interior: r.interior,
                }
            }
        }
    }

    /// Residual and derivatives at nodal state `nodal`, excess `delta`, load factor `lambda`.
    fn evaluate(
        &self,
        nodal: &[Nodal],
        starts: Option<&[[f64; 5]]>,
        delta: f64,
        lambda: f64,
        tangent: bool,
    ) -> Evaluation {
        let quintic = self.kind == element::Kind::Quintic;
        let mut interiors = Vec::with_capacity(if quintic { self.mesh.elements() } else { 0 });
        let n = self.dofs.len;
        let ext = self.external(delta, lambda);
        let mut r = vec![0.0; n];
        let mut b = vec![0.0; n];
        let mut k = tangent.then(|| SymCsc::zeros(self.pattern.clone()));
        let q_rho = lambda * self.m0 * self.g;
        let mut max_axial = 0.0f64;
        // the elements are independent (each condenses its own interior): evaluated in
        // parallel, then scattered in element order, so the sums are the same bits
        let responses: Vec<ElementState> = (0..self.mesh.elements())
            .into_par_iter()
            .with_min_len(PARALLEL_ELEMENTS)
            .map(|e| self.element(nodal, e, delta, lambda, tangent, starts.map(|s| &s[e])))
            .collect();
        for (e, resp) in responses.into_iter().enumerate() {
            let h = self.mesh.element_length(e);
            max_axial = max_axial.max(resp.axial_force_n.abs());
            if quintic {
                interiors.push(resp.interior);
            }
            let load_rho = frame::uniform_load(h, q_rho);
            let d = frame_dofs(&self.dofs, e);
            for i in 0..6 {
                if let Some(p) = d[i] {
                    r[p] += resp.force[i];
                    b[p] += resp.force_rho[i] - load_rho[i];
                }
            }
            if let (Some(km), Some(kt)) = (k.as_mut(), resp.tangent.as_ref()) {
                scatter::add_block(km, &d, kt);
            }
        }
        // the support's pull H on the free right end
        r[self.right_u] -= self.h_target;
        for (i, f) in ext.iter().enumerate() {
            for (c, dof) in node_dofs(&self.dofs, i).into_iter().enumerate() {
                if let Some(p) = dof {
                    r[p] -= f[c];
                }
            }
        }
        Evaluation {
            residual: r,
            residual_rho: b,
            tangent: k,
            constraint: nodal[self.mesh.x.len() - 1][0],
            max_axial_force: max_axial,
            interiors,
        }
    }
}

impl Problem<'_> {
    /// ‖r‖∞ of a residual with its moment rows weighted ([`Problem::row_weight`]) (N).
    fn norm_inf(&self, r: &[f64]) -> f64 {
        r.iter()
            .zip(&self.row_weight)
            .fold(0.0f64, |m, (x, w)| m.max((x * w).abs()))
    }

    /// ‖r‖₂² of a residual with its moment rows weighted (N²).
    fn norm2_sq(&self, r: &[f64]) -> f64 {
        r.iter()
            .zip(&self.row_weight)
            .map(|(x, w)| (x * w).powi(2))
            .sum()
    }
}

/// Solves the static equilibrium of `model` (which must pass [`requirements`]) on `mesh`.
pub fn solve(
    model: &Model,
    mesh: Mesh,
    settings: &StaticSettings,
) -> Result<StaticState, SolveError> {
    let req = requirements(model).map_err(|e| SolveError::new(e.to_string()))?;
    let c = &model.conductor;
    let (ea, h_target, g) = (req.axial_rigidity_n, req.horizontal_tension_n, req.g_m_s2);
    let devices: Vec<DeviceLoad> = model
        .attachments
        .iter()
        .map(|a| {
            let (element, xi) = mesh.locate(a.position_m);
            let md = a.absorber.as_ref().map_or(0.0, |b| b.mass_kg);
            DeviceLoad {
                element,
                xi,
                weight_n: (a.mass_kg + md) * g,
            }
        })
        .chain(model.stockbridges.iter().map(|s| {
            // a damper hangs from its clamp: its whole weight acts there
            let (element, xi) = mesh.locate(s.position_m);
            DeviceLoad {
                element,
                xi,
                weight_n: s.damper.mass_kg() * g,
            }
        }))
        .collect();
    let dofs = dofs::number_static(model, &mesh);
    let pattern = scatter::pattern(&dofs, &mesh, &[], &[]);
    let problem = Problem {
        mesh: &mesh,
        kind: dofs.element,
        dofs,
        pattern,
        ea,
        ei: c.flexural_rigidity_nm2,
        m0: c.mass_per_length_kg_m * (1.0 + h_target / ea),
        g,
        h_target,
        devices,
        right_u: 0,
        row_weight: Vec::new(),
    };
    let nodes = mesh.x.len();
    let mut row_weight = vec![1.0; problem.dofs.len];
    let arm = mesh.length() / mesh.elements() as f64;
    for d in problem
        .dofs
        .theta
        .iter()
        .chain(&problem.dofs.theta_after)
        .flatten()
    {
        row_weight[*d] = 1.0 / arm;
    }
    let problem = Problem {
        right_u: problem.dofs.u[nodes - 1].expect("the static numbering frees the right u"),
        row_weight,
        ..problem
    };
    // the straight chord at tension H: ρ = 1/(1 + H/EA)
    let delta0 = -(h_target / ea) / (1.0 + h_target / ea);
    // scales: the largest nodal load at full weight
    let load_scale = problem
        .external(delta0, 1.0)
        .iter()
        .flat_map(|f| [f[1].abs()])
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);

    let mut nodal = vec![[0.0; 4]; nodes];
    let mut delta = delta0;
    let mut history = Vec::new();
    let mut iterations = 0usize;
    let steps = match problem.kind {
        element::Kind::Cubic => load_steps(
            &problem,
            &mut nodal,
            &mut delta,
            load_scale,
            settings,
            &mut history,
            &mut iterations,
        )?,
        element::Kind::Quintic => {
            // the cubic frame element's equilibrium on the same mesh first (its Newton is
            // robust from the straight chord, and its state is within its discretisation
            // error of the quintic's), then the quintic's Newton from there at full weight
            let cubic = Problem {
                kind: element::Kind::Cubic,
                ..problem.clone()
            };
            let steps = load_steps(
                &cubic,
                &mut nodal,
                &mut delta,
                load_scale,
                settings,
                &mut history,
                &mut iterations,
            )?;
            newton(
                &problem,
                &mut nodal,
                &mut delta,
                1.0,
                load_scale,
                settings,
                &mut history,
                &mut iterations,
            )
            .map_err(|why| {
                SolveError::no_convergence(format!(
                    "static equilibrium under gravity did not converge on the quintic frame elements \
                     from the cubic's equilibrium on the same mesh: {why}"
                ))
            })?;
            steps
        }
    };
    // the final state's bookkeeping
    let sec = problem.section(delta);
    let ext = problem.external(delta, 1.0);
    let mut tension = Vec::with_capacity(mesh.elements());
    let mut stretch = Vec::with_capacity(mesh.elements());
    let mut interiors = Vec::with_capacity(mesh.elements());
    let mut ends = [[0.0; 3]; 2];
    let responses: Vec<ElementState> = (0..mesh.elements())
        .into_par_iter()
        .with_min_len(PARALLEL_ELEMENTS)
        .map(|e| problem.element(&nodal, e, delta, 1.0, false, None))
        .collect();
    for (e, resp) in responses.into_iter().enumerate() {
        if resp.interior.iter().any(|v| !v.is_finite()) {
            return Err(SolveError::no_convergence(format!(
                "static equilibrium under gravity: the interior of element {e} has no equilibrium at the converged nodal state"
            )));
        }
        tension.push(resp.axial_force_n);
        stretch.push(resp.mean_stretch);
        interiors.push(resp.interior);
        if e == 0 {
            ends[0] = [resp.force[0], resp.force[1], resp.force[2]];
        }
        if e + 1 == mesh.elements() {
            ends[1] = [resp.force[3], resp.force[4], resp.force[5]];
        }
    }
    let react = |f: [f64; 3], x: Nodal, left: bool, end: Support| {
        // R = f_int − f_ext is the force of the support on the conductor; the end
        // element's moment on it is in θ⁺ at the left support, θ⁻ at the right
        let r = [f[0] - x[0], f[1] - x[1], f[2] - x[if left { 3 } else { 2 }]];
        Reaction {
            horizontal_n: if left { -r[0] } else { r[0] },
            vertical_n: -r[1],
            // a pinned end carries no moment (what is left is the residual of θ there)
            moment_nm: if end == Support::Clamped { r[2] } else { 0.0 },
        }
    };
    let reactions = [
        react(ends[0], ext[0], true, model.left),
        react(ends[1], ext[nodes - 1], false, model.right),
    ];
    let total_weight_n = ext.iter().map(|f| f[1]).sum();
    Ok(StaticState {
        mass_per_reference_length_kg_m: problem.m0 * (1.0 + delta),
        g_m_s2: g,
        horizontal_tension_n: reactions[0].horizontal_n,
        element_tension_n: tension,
        element_stretch: stretch,
        element: problem.kind,
        element_interior: interiors,
        reactions,
        devices: problem.devices.clone(),
        total_weight_n,
        load_steps: steps,
        iterations,
        history,
        section: sec,
        nodes: nodal.iter().map(|n| [n[0], n[1], n[2]]).collect(),
        theta_after: nodal.iter().map(|n| n[3]).collect(),
        mesh,
    })
}

/// Applies the weight in load steps from the unloaded span (`nodal` zero, `delta` the
/// straight chord's): each step by Newton from the last converged state, halved on
/// failure. Returns the number of load steps that converged.
#[allow(clippy::too_many_arguments)]
fn load_steps(
    problem: &Problem<'_>,
    nodal: &mut [Nodal],
    delta: &mut f64,
    load_scale: f64,
    settings: &StaticSettings,
    history: &mut Vec<NewtonRecord>,
    iterations: &mut usize,
) -> Result<usize, SolveError> {
    let (mut done, mut increment) = (0.0f64, 1.0f64);
    let (mut steps, mut cuts) = (0usize, 0usize);
    while done < 1.0 {
        let target = (done + increment).min(1.0);
        let (saved_nodal, saved_delta) = (nodal.to_vec(), *delta);
        if done == 0.0 {
            predict(problem, nodal, delta, target)?;
        }
        match newton(
            problem, nodal, delta, target, load_scale, settings, history, iterations,
        ) {
            Ok(()) if *iterations >= settings.max_total_iterations && target < 1.0 => {
                return Err(SolveError::no_convergence(format!(
                    "static equilibrium under gravity did not converge within {} Newton iterations in all: \
                     stopped at {target:.4} of the weight after {} load steps",
                    settings.max_total_iterations,
                    steps + 1
                )));
            }
            Ok(()) => {
                done = target;
                steps += 1;
            }
            Err(why) if *iterations >= settings.max_total_iterations => {
                return Err(SolveError::no_convergence(format!(
                    "static equilibrium under gravity did not converge within {} Newton iterations in all: \
                     stopped at {done:.4} of the weight after {steps} load steps; last failure: {why}",
                    settings.max_total_iterations
                )));
            }
            Err(why) => {
                nodal.copy_from_slice(&saved_nodal);
                *delta = saved_delta;
                cuts += 1;
                if cuts > settings.max_step_cuts {
                    return Err(SolveError::no_convergence(format!(
                        "static equilibrium under gravity did not converge: Newton–Raphson with a backtracking line search, \
                         gravity applied in load steps halved {} times down to an increment of {:.3e} of the full weight, \
                         stopped at {:.4} of the weight after {} iterations; last failure: {}; residuals of the last step: {}",
                        settings.max_step_cuts,
                        increment,
                        done,
                        *iterations,
                        why,
                        history
                            .iter()
                            .rev()
                            .take_while(|r| r.load_factor == target)
                            .collect::<Vec<_>>()
                            .iter()
                            .rev()
                            .map(|r| format!("{:.2e}", r.residual))
                            .collect::<Vec<_>>()
                            .join(" ")
                    )));
                }
                increment *= 0.5;
            }
        }
    }
    Ok(steps)
}

/// The first guess from the straight chord at load factor `lambda`.
///
/// On the straight chord the tangent cannot see that sagging lengthens the conductor
/// (every slope is zero), so a plain Newton step would stretch it by the whole extra arc
/// length, a tension error of EA·(8/3)(d/L)², many times H on real conductors. The
/// predictor takes the sag shape of that step (the taut span's linear deflection under
/// the weight), then sets u so that every element has the same mean stretch σ with u = 0
/// at both supports, and ρ = σ/(1 + H/EA), so that every element carries H.
fn predict(
    p: &Problem<'_>,
    nodal: &mut [Nodal],
    delta: &mut f64,
    lambda: f64,
) -> Result<(), SolveError> {
    let ev = p.evaluate(nodal, None, *delta, lambda, true);
    let k = ev.tangent.as_ref().expect("tangent requested");
    let f = BandLdl::factor(BandMatrix::from_terms(&p.pattern, &[(k, 1.0)])).map_err(|b| {
        SolveError::breakdown(b, format!(
            "the stiffness of the straight span is singular (pivot {} of {}): is the span held at both ends?",
            b.row, p.dofs.len
        ))
    })?;
    let mut dq: Vec<f64> = ev.residual.iter().map(|v| -v).collect();
    f.solve_in_place(&mut dq);
    let mut trial = updated(p, nodal, &dq, 1.0, false);
    // slopes of the predicted sag at each element's Gauss points
    let gp = frame::gauss4();
    let slopes: Vec<[f64; 4]> = (0..p.mesh.elements())
        .map(|e| {
            let h = p.mesh.element_length(e);
            let (a, b) = (trial[e], trial[e + 1]);
            std::array::from_fn(|g| {
                let d = element::shape_dx(gp[g].0, h);
                d[0] * a[1] + d[1] * a[2] + d[2] * b[1] + d[3] * b[2]
            })
        })
        .collect();
    // a_e(σ): the horizontal stretch 1 + u' giving element e the mean stretch σ
    let a_of = |sigma: f64, b: &[f64; 4]| -> (f64, f64) {
        let mean_b2: f64 = gp.iter().zip(b).map(|((_, w), b)| w * b * b).sum();
        let mut a = (sigma * sigma - mean_b2).max(0.25 * sigma * sigma).sqrt();
        let mut slope = 1.0;
        for _ in 0..8 {
            let (mut fs, mut ds) = (-sigma, 0.0);
            for ((_, w), b) in gp.iter().zip(b) {
                let s = (a * a + b * b).sqrt();
                fs += w * s;
                ds += w * a / s;
            }
            slope = ds;
            a -= fs / ds;
        }
        (a, slope)
    };
    let mut sigma = 1.0;
    for _ in 0..30 {
        let (mut gap, mut dgap) = (0.0, 0.0);
        for (e, b) in slopes.iter().enumerate() {
            let h = p.mesh.element_length(e);
            let (a, slope) = a_of(sigma, b);
            gap += h * (a - 1.0);
            dgap += h / slope;
        }
        let step = gap / dgap;
        sigma -= step;
        // σ is a ratio of lengths: stop at round-off of 1
        if step.abs() <= 1e-15 {
            break;
        }
    }
    if !(sigma.is_finite() && sigma > 0.0) {
        return Err(SolveError::new(
            "the predicted sag of the straight span is not a valid conductor shape",
        ));
    }
    let mut u = 0.0;
    for (e, b) in slopes.iter().enumerate() {
        if p.dofs.u[e].is_some() {
            trial[e][0] = u;
        }
        u += p.mesh.element_length(e) * (a_of(sigma, b).0 - 1.0);
    }
    // σ was chosen so that the right end is back on its support
    let last = trial.len() - 1;
    trial[last][0] = 0.0;
    nodal.copy_from_slice(&trial);
    // ρ = σ/(1 + H/EA), as ρ − 1
    *delta = (sigma - 1.0 - p.h_target / p.ea) / (1.0 + p.h_target / p.ea);
    Ok(())
}

/// Newton–Raphson at load factor `lambda` from the given state; on success the state is
/// the converged one. The error says why a step failed.
#[allow(clippy::too_many_arguments)]
fn newton(
    p: &Problem<'_>,
    nodal: &mut [Nodal],
    delta: &mut f64,
    lambda: f64,
    load_scale: f64,
    settings: &StaticSettings,
    history: &mut Vec<NewtonRecord>,
    iterations: &mut usize,
) -> Result<(), String> {
    // u_R is measured against L·H/EA, the end movement that would change the tension of
    // a straight conductor by H
    let length = p.mesh.length();
    let u_scale = length * p.h_target / p.ea;
    let scaled = |ev: &Evaluation| {
        (
            p.norm_inf(&ev.residual) / load_scale,
            ev.constraint.abs() / u_scale,
        )
    };
    let merit = |ev: &Evaluation| {
        p.norm2_sq(&ev.residual) / load_scale.powi(2) + (ev.constraint / u_scale).powi(2)
    };
    let mut previous: Option<f64> = None;
    // the interior of the state, predicted along the last step: the next evaluation's start
    let mut starts: Option<Vec<[f64; 5]>> = None;
    for it in 0..=settings.max_iterations {
        let ev = p.evaluate(nodal, starts.as_deref(), *delta, lambda, true);
        let (rr, rg) = scaled(&ev);
        let floor = round_off_floor(p, nodal, ev.max_axial_force);
        // converged: below the tolerance, or at the round-off floor where Newton has
        // stopped making (quadratic) progress
        let strict = p.norm_inf(&ev.residual) <= settings.tolerance * load_scale
            && ev.constraint.abs() <= settings.tolerance * u_scale;
        let at_floor = p.norm_inf(&ev.residual) <= floor
            && ev.constraint.abs()
                <= (settings.tolerance * u_scale).max(64.0 * f64::EPSILON * length);
        let stagnant = previous.is_some_and(|p| rr.max(rg) > 0.1 * p);
        let converged = strict || (at_floor && stagnant);
        previous = Some(rr.max(rg));
        let record = NewtonRecord {
            load_factor: lambda,
            iteration: it,
            residual: rr.max(rg),
            step_length: 0.0,
        };
        if !rr.is_finite() || !rg.is_finite() {
            history.push(record);
            return Err(format!("the residual is not finite at iteration {it}"));
        }
        if converged {
            history.push(record);
            return Ok(());
        }
        if it == settings.max_iterations {
            history.push(record);
            return Err(format!(
                "no convergence in {} iterations at load factor {lambda:.4} (relative residual {:.3e})",
                settings.max_iterations,
                rr.max(rg)
            ));
        }
        let k = ev.tangent.as_ref().expect("tangent requested");
        let band = BandMatrix::from_terms(&p.pattern, &[(k, 1.0)]);
        let f = BandLdl::factor(band).map_err(|b| {
            format!(
                "the tangent stiffness is singular at iteration {it} (pivot {} of {}, relative size {:.1e}): the span has lost its stiffness",
                b.row,
                p.dofs.len,
                b.relative_pivot
            )
        })?;
        if f.negative_pivots() > 0 {
            history.push(record);
            return Err(format!(
                "the tangent stiffness has {} negative pivot(s) at iteration {it}: an unstable state (slack or compressed elements)",
                f.negative_pivots()
            ));
        }
        let mut x1: Vec<f64> = ev.residual.iter().map(|v| -v).collect();
        f.solve_in_place(&mut x1);
        let mut x2 = ev.residual_rho.clone();
        f.solve_in_place(&mut x2);
        // the border: Δu_R = x1_R − x2_R Δρ must bring u_R to zero; x2_R ≈ −L, since
        // lengthening the conductor at a fixed pull slides its free end outwards
        let r = p.right_u;
        if x2[r] == 0.0 || !x2[r].is_finite() {
            history.push(record);
            return Err(format!(
                "the end position is insensitive to the unstretched length at iteration {it}"
            ));
        }
        let drho = (ev.constraint + x1[r]) / x2[r];
        let dq: Vec<f64> = x1.iter().zip(&x2).map(|(a, b)| a - b * drho).collect();
        // backtracking line search on ½‖(R/F, u_R/(L H/EA))‖²
        let phi0 = merit(&ev);
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..12 {
            let trial_nodal = updated(p, nodal, &dq, alpha, true);
            let trial_delta = *delta + alpha * drho;
            if trial_delta > -1.0 {
                // the interior of the state the step starts from is the trial's start
                let start = (!ev.interiors.is_empty()).then_some(&ev.interiors[..]);
                let tv = p.evaluate(&trial_nodal, start, trial_delta, lambda, false);
                let phi = merit(&tv);
                if phi.is_finite() && phi <= (1.0 - 1e-4 * alpha) * phi0 {
                    accepted = Some((trial_nodal, trial_delta, tv.interiors));
                    break;
                }
            }
            alpha *= 0.5;
        }
        history.push(NewtonRecord {
            step_length: if accepted.is_some() { alpha } else { 0.0 },
            ..record
        });
        *iterations += 1;
        match accepted {
            Some((n, r, z)) => {
                nodal.copy_from_slice(&n);
                *delta = r;
                starts = (!z.is_empty()).then_some(z);
            }
            // no decrease possible at the round-off floor: that is convergence
            None if at_floor => return Ok(()),
            None => {
                return Err(format!(
                    "the line search found no decrease of the residual at iteration {it} (relative residual {:.3e})",
                    rr.max(rg)
                ))
            }
        }
    }
    unreachable!("the loop returns at its last iteration")
}

/// The residual (N) below which round-off, not the solver, decides. w is stored to ε·|w|,
/// so a slope b = w' carries an error ε|w|/h and a curvature ε|w|/h²; through the strain
/// (which holds b²) and the bending moment these give force errors of order
/// ε·EA·|b|·|w|/h and ε·EI·|w|/h³. With the round-off of N itself the floor is 64 ε times
/// their sum.
fn round_off_floor(p: &Problem<'_>, nodal: &[Nodal], max_axial: f64) -> f64 {
    let h_min = (0..p.mesh.elements())
        .map(|e| p.mesh.element_length(e))
        .fold(f64::INFINITY, f64::min);
    let w_max = nodal.iter().fold(h_min, |m, n| m.max(n[1].abs()));
    let b_max = nodal
        .iter()
        .fold(0.0f64, |m, n| m.max(n[2].abs()).max(n[3].abs()));
    64.0 * f64::EPSILON * (max_axial + p.ea * b_max * w_max / h_min + p.ei * w_max / h_min.powi(3))
}

/// The state after a step α·dq. With `consistent`, u is not moved linearly but rebuilt
/// from the left support so that every element's mean stretch is the step's linear
/// prediction s̄ + α ∇s̄·dq exactly. The stretch is that of the nodal Hermite field with
/// the interior at rest, on either element: what the step must not do is stretch every
/// element by ½δw'² times EA, and the interior (condensed in each evaluation) moves the
/// mean stretch only at the next order.
///
/// A transverse step δw lengthens an element to second order, by ½δw'²; with EA/H ≈ 10⁴
/// to 10⁷ that alone changes the tension by EA·½δw'², many times H for the shape
/// corrections of a sagging span, and a plain update would confine Newton to tiny steps.
/// Rebuilding u removes that second-order stretch and leaves the first-order step (and
/// so the quadratic convergence) unchanged.
fn updated(
    p: &Problem<'_>,
    nodal: &[Nodal],
    dq: &[f64],
    alpha: f64,
    consistent: bool,
) -> Vec<Nodal> {
    let mut out = nodal.to_vec();
    for (i, n) in out.iter_mut().enumerate() {
        for (c, dof) in node_dofs(&p.dofs, i).into_iter().enumerate() {
            if let Some(d) = dof {
                n[c] += alpha * dq[d];
            }
        }
    }
    if consistent {
        let mut u = out[0][0];
        for e in 0..p.mesh.elements() {
            let h = p.mesh.element_length(e);
            let (s0, grad) = frame::mean_stretch(h, &p.local(nodal, e));
            let d = frame_dofs(&p.dofs, e);
            let ds: f64 = (0..6)
                .map(|i| d[i].map_or(0.0, |k| grad[i] * alpha * dq[k]))
                .sum();
            let up = frame::axial_strain_for_stretch(h, &p.local(&out, e), s0 + ds);
            u += h * up;
            out[e + 1][0] = u;
        }
    }
    out
}

/// w(ξ) = c₀ + c₁ξ + c₂ξ² + c₃ξ³ of element `e` from its nodal (w, θ).
fn cubic(w1: f64, t1: f64, w2: f64, t2: f64, h: f64) -> [f64; 4] {
    [
        w1,
        h * t1,
        -3.0 * w1 - 2.0 * h * t1 + 3.0 * w2 - h * t2,
        2.0 * w1 + h * t1 - 2.0 * w2 + h * t2,
    ]
}

impl StaticState {
    /// Unstretched length of the conductor between the supports, ρL (m).
    pub fn unstretched_length_m(&self) -> f64 {
        self.section.stretch_ratio() * self.mesh.length()
    }

    /// Current (stretched, sagged) length of the conductor between the supports (m).
    pub fn arc_length_m(&self) -> f64 {
        (0..self.mesh.elements())
            .map(|e| self.element_stretch[e] * self.mesh.element_length(e))
            .sum()
    }

    /// Horizontal position X + u of every node (m).
    pub fn node_positions_m(&self) -> Vec<f64> {
        self.mesh
            .x
            .iter()
            .zip(&self.nodes)
            .map(|(x, n)| x + n[0])
            .collect()
    }

    /// (u, 1 + u', w, w') at local coordinate `xi` of element `e`: the element's own fields,
    /// interior included (m, 1, m, 1).
    fn fields(&self, e: usize, xi: f64) -> (f64, f64, f64, f64) {
        let h = self.mesh.element_length(e);
        let (a, b) = (self.nodes[e], self.nodes[e + 1]);
        let z = self.element_interior[e];
        let v = [a[1], self.theta_after[e], b[1], b[2], z[3], z[4]];
        let dot = |n: [f64; element::LOCAL]| -> f64 { n.iter().zip(v).map(|(n, v)| n * v).sum() };
        let (n, d) = frame::axial_field(self.element, xi, h);
        let uv = [a[0], b[0], z[0], z[1], z[2]];
        let at = |n: [f64; 5]| -> f64 { n.iter().zip(uv).map(|(n, v)| n * v).sum() };
        (
            at(n),
            1.0 + at(d),
            dot(self.element.shape(xi, h)),
            dot(self.element.shape_dx(xi, h)),
        )
    }

    /// The point at local coordinate `xi` of element `e`.
    pub fn point(&self, e: usize, xi: f64) -> StaticPoint {
        let h = self.mesh.element_length(e);
        let (u, ux, sag, dw) = self.fields(e, xi);
        StaticPoint {
            reference_position_m: self.mesh.x[e] + xi * h,
            x_m: self.mesh.x[e] + xi * h + u,
            sag_m: sag,
            slope: dw / ux,
            tension_n: self.force_along_tangent(e, xi, ux, dw),
        }
    }

    /// The axial force N (N) at local coordinate `xi` of element `e`, from equilibrium.
    ///
    /// No load acts horizontally, so the part of the span left of the section pulls on
    /// the rest with the horizontal force H of the left support and the vertical force
    /// V(X) = V_left − W(X), W the weight carried between the support and the section;
    /// the axial force is that force on the unit tangent of the sagged conductor,
    /// N = (H·(1 + u') + V·w')/s. The only discretised quantity in it is the slope, which
    /// converges as h³; the constitutive N = EA ε̄ of the element converges only as h²
    /// and, inside a clamp's bending layer, with a constant that grows as the layer
    /// sharpens. At a level clamp the slope is zero and N = H exactly.
    pub fn axial_force_n(&self, e: usize, xi: f64) -> f64 {
        self.point(e, xi).tension_n
    }

    fn force_along_tangent(&self, e: usize, xi: f64, ux: f64, dw: f64) -> f64 {
        let x = self.mesh.x[e] + xi * self.mesh.element_length(e);
        let mut carried = self.mass_per_reference_length_kg_m * self.g_m_s2 * x;
        for d in &self.devices {
            let at = self.mesh.x[d.element] + d.xi * self.mesh.element_length(d.element);
            if at < x {
                carried += d.weight_n;
            }
        }
        let v = self.reactions[0].vertical_n - carried;
        (self.horizontal_tension_n * ux + v * dw) / (ux * ux + dw * dw).sqrt()
    }

    /// The largest axial force along the span (N) and the point where it is, over the
    /// nodes and element midpoints.
    pub fn max_tension(&self) -> StaticPoint {
        let mut best = self.point(0, 0.0);
        for e in 0..self.mesh.elements() {
            for xi in [0.5, 1.0] {
                let p = self.point(e, xi);
                if p.tension_n > best.tension_n {
                    best = p;
                }
            }
        }
        best
    }

    /// The smallest axial force along the span (N), over the nodes and element midpoints.
    pub fn min_tension_n(&self) -> f64 {
        (0..self.mesh.elements())
            .flat_map(|e| [0.0, 0.5, 1.0].map(|xi| self.point(e, xi).tension_n))
            .fold(f64::INFINITY, f64::min)
    }

    /// The point of the conductor at horizontal position `x` (m) from the left support
    /// (x(ξ) = X + u is a polynomial increasing in each element: Newton from the chord).
    pub fn at_horizontal(&self, x: f64) -> StaticPoint {
        let xs = self.node_positions_m();
        let ne = self.mesh.elements();
        let e = match xs.binary_search_by(|p| p.total_cmp(&x)) {
            Ok(i) => i.min(ne - 1),
            Err(i) => i.saturating_sub(1).min(ne - 1),
        };
        let (x0, x1) = (xs[e], xs[e + 1]);
        let (xe, h) = (self.mesh.x[e], self.mesh.element_length(e));
        let mut xi = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
        for _ in 0..8 {
            let (u, ux, _, _) = self.fields(e, xi);
            let f = xe + xi * h + u - x;
            let df = h * ux;
            let step = f / df;
            xi = (xi - step).clamp(0.0, 1.0);
            if step.abs() <= 1e-15 {
                break;
            }
        }
        self.point(e, xi)
    }

    /// Sag at the middle of the chord, x = L/2 (m).
    pub fn midspan_sag_m(&self) -> f64 {
        self.at_horizontal(0.5 * self.mesh.length()).sag_m
    }

    /// The lowest point: the largest sag along the span and where it is.
    pub fn max_sag(&self) -> StaticPoint {
        let mut best = self.point(0, 0.0);
        for e in 0..self.mesh.elements() {
            let mut cand = vec![0.0, 1.0];
            match self.element {
                element::Kind::Cubic => {
                    let h = self.mesh.element_length(e);
                    let (a, b) = (self.nodes[e], self.nodes[e + 1]);
                    let c = cubic(a[1], self.theta_after[e], b[1], b[2], h);
                    let (qa, qb, qc) = (3.0 * c[3], 2.0 * c[2], c[1]);
                    // a quadratic whose leading term is round-off beside the others is the line
                    if qa.abs() > 1e-14 * (qb.abs() + qc.abs()) {
                        let disc = qb * qb - 4.0 * qa * qc;
                        if disc >= 0.0 {
                            cand.push((-qb + disc.sqrt()) / (2.0 * qa));
                            cand.push((-qb - disc.sqrt()) / (2.0 * qa));
                        }
                    } else if qb != 0.0 {
                        cand.push(-qc / qb);
                    }
                }
                element::Kind::Quintic => cand.extend(self.slope_zeros(e)),
            }
            for xi in cand.into_iter().filter(|x| (0.0..=1.0).contains(x)) {
                let p = self.point(e, xi);
                if p.sag_m > best.sag_m {
                    best = p;
                }
            }
        }
        best
    }

    /// Where w' (a quartic on the quintic element) changes sign inside element `e`: its
    /// sign is read at 16 equal steps (w' has at most four zeros, and the static slope
    /// turns by only χh across an element) and each change is bisected to round-off.
    fn slope_zeros(&self, e: usize) -> Vec<f64> {
        let slope = |xi: f64| self.fields(e, xi).3;
        let steps = 16;
        let mut out = Vec::new();
        for i in 0..steps {
            let (mut lo, mut hi) = (i as f64 / steps as f64, (i + 1) as f64 / steps as f64);
            let (slo, shi) = (slope(lo), slope(hi));
            if slo == 0.0 {
                out.push(lo);
            }
            if slo * shi >= 0.0 {
                continue;
            }
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if slope(mid) * slo > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            out.push(0.5 * (lo + hi));
        }
        out
    }

    /// The static point under attachment `i` (model order).
    pub fn attachment(&self, i: usize) -> StaticPoint {
        let d = &self.devices[i];
        self.point(d.element, d.xi)
    }

    /// Largest relative residual of the last evaluation.
    pub fn final_residual(&self) -> f64 {
        self.history.last().map_or(0.0, |r| r.residual)
    }
}

#[cfg(test)]
mod tests {
    use super::closed_form::*;
    use super::*;

    fn span(extra: &str) -> Model {
        Model::from_toml_str(
            &format!(
                "[conductor]\nlength = 50.0\nmass_per_length = 1.2\ntension = 9000.0\n\
                 flexural_rigidity = 0.0\naxial_rigidity = 2.0e7\n\
                 [supports]\nleft = \"pinned\"\nright = \"pinned\"\n[gravity]\ng = 9.81\n{extra}"
            ),
            "t.toml",
        )
        .unwrap()
    }

    #[test]
    fn irvine_roots_have_the_known_limits() {
        use std::f64::consts::PI;
        // λ² → 0: the taut string's first symmetric mode, ω̄ = π
        assert!((irvine_symmetric_root(1e-8, 1) - PI).abs() < 1e-6);
        // λ² = 4π²: the crossover, ω̄ = 2π
        assert!((irvine_symmetric_root(4.0 * PI * PI, 1) - 2.0 * PI).abs() < 1e-9);
        // λ² → ∞: tan x = x, x = 4.4934094579
        assert!((irvine_symmetric_root(1e12, 1) - 2.0 * 4.493_409_457_909_064).abs() < 1e-6);
    }

    #[test]
    fn elastic_catenary_tends_to_the_catenary() {
        let (m, g, l, h) = (1.2, 9.81, 50.0, 900.0);
        let (sag, l0) = elastic_catenary(m * g, l, h, 1e15);
        let cat = catenary_sag_m(m, g, l, h);
        assert!((sag / cat - 1.0).abs() < 1e-10);
        let a = m * g * l / (2.0 * h);
        assert!((l0 - 2.0 * h / (m * g) * a.sinh()).abs() < 1e-9);
    }

    #[test]
    fn static_state_is_in_equilibrium_and_holds_the_tension() {
        let model = span("[[attachments]]\nposition = 20.0\nmass = 3.0\n");
        let state = solve(
            &model,
            Mesh::with_breakpoints(50.0, &[20.0], 100),
            &StaticSettings::default(),
        )
        .unwrap();
        assert!((state.horizontal_tension_n / 9000.0 - 1.0).abs() < 1e-9);
        assert!((state.reactions[1].horizontal_n / 9000.0 - 1.0).abs() < 1e-9);
        let up = state.reactions[0].vertical_n + state.reactions[1].vertical_n;
        assert!((up / state.total_weight_n - 1.0).abs() < 1e-9);
        // the weight of the conductor and the device
        let w = 1.2 * (1.0 + 9000.0 / 2.0e7) * state.unstretched_length_m() * 9.81 + 3.0 * 9.81;
        assert!((state.total_weight_n / w - 1.0).abs() < 1e-12);
        assert!(state.final_residual() < 1e-9, "{:?}", state.history);
        // the device end carries more: the left reaction is larger
        assert!(state.reactions[0].vertical_n > state.reactions[1].vertical_n);
    }
}
