//! The modal table of a model: the job behind `spanfe modes`.
//!
//! Chooses the mesh for the modes asked for, assembles, solves with the inertia
//! certificate, and reads every mode's shape: nodes, antinodes, loop lengths, modal mass,
//! amplitude at each device, and, for a bare span, the string and beam formulas beside it.
//! If the highest mode found lies above the frequency the automatic mesh was designed for,
//! the mesh is refined and the job repeated, so the accuracy the table states is the
//! accuracy it has.

use crate::analytic;
use crate::error::SolveError;
use crate::fe::{self, System};
use crate::mesh::{self, MeshChoice};
use crate::modal::{self, Certificate, Method, Request, Settings};
use crate::model::{Model, Support};
use crate::shape;

/// A device's share of one mode.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceAmplitude {
    /// Attachment label.
    pub name: String,
    /// Position (m).
    pub position_m: f64,
    /// Conductor displacement at the device over the largest along the span (signed).
    pub relative_amplitude: f64,
    /// Absorber mass displacement over the largest conductor displacement, when present;
    /// for a Stockbridge damper, that of the arm tip that moves most.
    pub absorber_relative_amplitude: Option<f64>,
}

/// One row of the modal table.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeRow {
    /// Rank in the whole spectrum (1 = lowest).
    pub n: usize,
    /// Natural frequency (Hz).
    pub frequency_hz: f64,
    /// String formula n/(2L)·√(T/m) (Hz), for a bare span.
    pub string_hz: Option<f64>,
    /// Tensioned-beam formula (Hz): pinned–pinned closed form or the exact clamped–clamped
    /// root, for a bare span with equal ends.
    pub beam_hz: Option<f64>,
    /// Interior zero crossings of the conductor (m).
    pub nodes_m: Vec<f64>,
    /// Largest |w| of each loop (m).
    pub antinodes_m: Vec<f64>,
    /// Loop lengths (m).
    pub loop_lengths_m: Vec<f64>,
    /// Each loop's largest |w| over the largest along the span (in 0…1), in loop order.
    pub loop_amplitudes: Vec<f64>,
    /// The largest conductor displacement |w| of the M-normalised vector (m per √kg of
    /// modal mass): what the relative amplitudes are relative to.
    pub peak_displacement: f64,
    /// Modal mass for the shape scaled to a largest conductor displacement of 1 (kg).
    pub modal_mass_kg: f64,
    /// Estimated relative discretisation error of the frequency.
    pub estimated_error: f64,
    /// The part of `estimated_error` from devices that share a neighbour's node instead of
    /// having their own (a hair apart, or a hair from a support): a finer mesh does not
    /// remove it ([`mesh::device_layer_error`]).
    pub placement_error: f64,
    /// Normwise backward error of the computed pair (see [`modal::Mode::residual`]).
    pub residual: f64,
    /// Amplitude at each device, in model order.
    pub devices: Vec<DeviceAmplitude>,
    /// Share of the mode's kinetic energy in axial motion (sagged span only; `None` on
    /// the taut span): near 1 for the conductor's longitudinal modes.
    pub axial_energy_fraction: Option<f64>,
}

/// A finished modal analysis.
#[derive(Debug, Clone)]
pub struct ModalTable {
    /// The mesh used and why.
    pub mesh: MeshChoice,
    /// Number of unknowns of the system.
    pub dofs: usize,
    /// Solver used.
    pub method: Method,
    /// Lanczos slices (0 on the dense path).
    pub slices: usize,
    /// Inertia certificate of the modes returned.
    pub certificate: Certificate,
    /// What was asked.
    pub request: Request,
    /// Rows in ascending frequency.
    pub rows: Vec<ModeRow>,
    /// The discretised system (for shapes, plots and exports).
    pub system: System,
    /// Why the error estimate does not cover the model, if it does not
    /// ([`crate::model::estimate_gap`]).
    pub estimate_gap: Option<&'static str>,
    /// The modes' vectors, in row order; empty when the job ran with
    /// [`Settings::keep_vectors`] off (the rows were read slice by slice and the vectors
    /// dropped).
    pub vectors: Vec<Vec<f64>>,
}

impl ModalTable {
    /// Largest estimated relative frequency error over the rows.
    pub fn estimated_error(&self) -> f64 {
        self.rows
            .iter()
            .map(|r| r.estimated_error)
            .fold(0.0, f64::max)
    }

    /// True when every row's estimate is within the tolerance the mesh was chosen for and
    /// the estimate covers the model ([`crate::model::estimate_gap`]): otherwise the
    /// frequencies are not certified to it (a fixed mesh too coarse, the element cap
    /// reached, a device off the nodes, a string's kinks), and reports say so.
    pub fn within_tolerance(&self) -> bool {
        self.estimated_error() <= self.mesh.tolerance && self.estimate_gap.is_none()
    }
}

/// A frequency (Hz) at or above mode `count` of the model, for designing the mesh.
fn design_frequency_for_lowest(model: &Model, count: usize) -> f64 {
    let c = &model.conductor;
    let n = count + model.device_unknown_count() + 1;
    let pinned = analytic::pinned_beam_frequency_hz(
        n,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    );
    let clamped = analytic::clamped_beam_frequency_hz(
        n,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    );
    pinned.max(clamped)
}

/// The highest frequency (Hz) the first mesh of a modal job for `request` is chosen for:
/// the top of the band, or the beam formula's frequency a few modes above the count.
pub fn design_frequency(model: &Model, request: Request) -> f64 {
    match request {
        Request::Lowest(n) => design_frequency_for_lowest(model, n),
        Request::Band { hi_hz, .. } => hi_hz,
    }
}

/// Round-off the inertia count of K − σM carries, relative to λ, near the eigenvalue `lambda`
/// (rad²/s²) on elements of length `h` (m): ε (12 EI/h³ + 1.2 T/h)/(λ m h), the element's
/// stiffness against its mass at λ (ε the round-off unit). Measured on the Drake span, a value
/// bracket of 10 times this is the tightest that holds.
pub fn count_resolution(model: &Model, lambda: f64, h: f64) -> f64 {
    let c = &model.conductor;
    let stiffness = 12.0 * c.flexural_rigidity_nm2 / h.powi(3) + 1.2 * c.tension_n / h;
    f64::EPSILON * stiffness / (lambda * c.mass_per_length_kg_m * h)
}

/// A fixed mesh of `elements` whose count cannot bracket the lowest requested mode within the
/// widest of [`modal::VALUE_BRACKETS`] is refused before any work, with the finest mesh that
/// can (a Hermite stiffness grows as h⁻³, so very fine meshes lose the low modes to round-off).
fn certifiable(model: &Model, request: Request, elements: usize) -> Result<(), SolveError> {
    let c = &model.conductor;
    let f1 = analytic::pinned_beam_frequency_hz(
        1,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    );
    let f_lo = match request {
        Request::Band { lo_hz, .. } if lo_hz > f1 => lo_hz,
        _ => f1,
    };
    let lambda = modal::lambda_of_hz(f_lo);
    let widest = *modal::VALUE_BRACKETS.last().expect("brackets");
    let need = |n: usize| 10.0 * count_resolution(model, lambda, c.length_m / n as f64);
    if need(elements) <= widest {
        return Ok(());
    }
    let mut most = elements;
    while most > 1 && need(most) > 0.5 * widest {
        most = (most as f64 * 0.8) as usize;
    }
    Err(SolveError::new(format!(
        "[mesh] elements = {elements} is too fine for the modes from {f_lo:.4} Hz to be certified: \
         round-off in the inertia count would be about {:.1e} of λ there (the values are checked to \
         at most {widest:.0e}); use at most about {most} elements, or the automatic mesh",
        need(elements) / 10.0
    )))
}

/// Most meshes [`analyse`] tries before it keeps the last one (whose rows then state an
/// estimate above the tolerance, and the report says so).
pub const REFINEMENTS: usize = 12;

/// Runs the modal job for `model`: on an automatic mesh, refined until every mode's
/// estimate ([`ModeRow::estimated_error`], less the part no refinement removes) is within
/// the model's tolerance, at most [`REFINEMENTS`] meshes or up to the element cap.
pub fn analyse(
    model: &Model,
    request: Request,
    settings: &Settings,
) -> Result<ModalTable, SolveError> {
    let s = solve_refined(model, request, settings, row, |r: &ModeRow| {
        (r.estimated_error, r.placement_error)
    })?;
    Ok(ModalTable {
        mesh: s.mesh,
        dofs: s.dofs,
        method: s.method,
        slices: s.slices,
        certificate: s.certificate,
        request,
        rows: s.rows,
        system: s.system,
        estimate_gap: crate::model::estimate_gap(model),
        vectors: s.vectors,
    })
}

/// One mode of a [`FrequencyTable`]: what [`ModeRow`] holds apart from the shape.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrequencyRow {
    /// Rank in the whole spectrum (1 = lowest).
    pub n: usize,
    /// Natural frequency (Hz).
    pub frequency_hz: f64,
    /// Estimated relative discretisation error of the frequency, as
    /// [`ModeRow::estimated_error`].
    pub estimated_error: f64,
    /// The part of `estimated_error` no finer mesh removes, as [`ModeRow::placement_error`].
    pub placement_error: f64,
    /// Normwise backward error of the computed pair (see [`modal::Mode::residual`]).
    pub residual: f64,
}

/// A modal analysis whose rows hold the frequencies and their error estimates but not the
/// shapes' features (nodes, antinodes, loops, amplitudes): for a caller that reads the
/// shapes it needs from [`FrequencyTable::vectors`] itself, as a parameter study does for
/// its one tracked mode. The mesh, the system, the vectors and every number the rows hold
/// are those [`analyse`] gives.
#[derive(Debug, Clone)]
pub struct FrequencyTable {
    /// The mesh used and why.
    pub mesh: MeshChoice,
    /// Number of unknowns of the system.
    pub dofs: usize,
    /// Inertia certificate of the modes returned.
    pub certificate: Certificate,
    /// Rows in ascending frequency.
    pub rows: Vec<FrequencyRow>,
    /// The discretised system.
    pub system: System,
    /// The modes' vectors, in row order (empty with [`Settings::keep_vectors`] off).
    pub vectors: Vec<Vec<f64>>,
}

/// [`analyse`] without reading the shapes: the same meshes, solves and estimates.
pub fn analyse_frequencies(
    model: &Model,
    request: Request,
    settings: &Settings,
) -> Result<FrequencyTable, SolveError> {
    let s = solve_refined(
        model,
        request,
        settings,
        |model, sys, choice, sums, mode| {
            let (estimated_error, placement_error) = estimate(model, sys, choice, sums, mode);
            FrequencyRow {
                n: mode.n,
                frequency_hz: mode.frequency_hz(),
                estimated_error,
                placement_error,
                residual: mode.residual,
            }
        },
        |r: &FrequencyRow| (r.estimated_error, r.placement_error),
    )?;
    Ok(FrequencyTable {
        mesh: s.mesh,
        dofs: s.dofs,
        certificate: s.certificate,
        rows: s.rows,
        system: s.system,
        vectors: s.vectors,
    })
}

/// What [`solve_refined`] ends with: the last mesh's solve, its rows read by the caller's
/// reduction.
struct Refined<R> {
    mesh: MeshChoice,
    dofs: usize,
    method: Method,
    slices: usize,
    certificate: Certificate,
    rows: Vec<R>,
    system: System,
    vectors: Vec<Vec<f64>>,
}

/// The refinement loop of [`analyse`], each mode reduced to a row by `read` inside its
/// slice; `errors` gives a row's (estimated error, placement error).
fn solve_refined<R, F, E>(
    model: &Model,
    request: Request,
    settings: &Settings,
    read: F,
    errors: E,
) -> Result<Refined<R>, SolveError>
where
    R: Send,
    F: Fn(&Model, &System, &MeshChoice, &mesh::LayerSums, &modal::Mode) -> R + Sync,
    E: Fn(&R) -> (f64, f64),
{
    if let Some(n) = model.mesh.elements {
        certifiable(model, request, n)?;
    }
    let mut design = design_frequency(model, request);
    // the tolerance the mesh is chosen for: the model's, tightened when the computed modes'
    // own estimates (which see how hard each device pushes) exceed it
    let mut working = model.clone();
    let mut best: Option<Refined<R>> = None;
    // the previous attempt's (working tolerance, worst estimate), to see how fast the
    // estimate falls with the working tolerance
    let mut previous: Option<(f64, f64)> = None;
    for _attempt in 0..REFINEMENTS {
        let mut choice = mesh::choose(&working, design);
        choice.tolerance = model.mesh.tolerance;
        if choice.capped && best.is_some() {
            // tightening reached the element cap: keep the last table, its estimate honest
            break;
        }
        choice.require_resolved(model)?;
        let system = fe::discretise(model, choice.mesh.clone())?;
        // each slice reads its modes' rows while it still holds their vectors; what the
        // estimate needs of the mesh alone is summed once
        let sums = mesh::LayerSums::new(model, &system.mesh);
        let (spectrum, rows) = modal::solve_with(&system, request, settings, |m| {
            read(model, &system, &choice, &sums, m)
        })?;
        let f_top = spectrum.modes.last().map_or(0.0, |m| m.frequency_hz());
        if !choice.fixed_by_model && f_top > design * 1.0001 {
            design = f_top * 1.05;
            continue;
        }
        let vectors = match settings.keep_vectors {
            true => spectrum.modes.into_iter().map(|m| m.vector).collect(),
            false => Vec::new(),
        };
        let table = Refined {
            dofs: system.len(),
            mesh: choice,
            method: spectrum.method,
            slices: spectrum.slices,
            certificate: spectrum.certificate,
            rows,
            system,
            vectors,
        };
        // only what a finer mesh can reduce
        let worst = table
            .rows
            .iter()
            .map(|r| {
                let (estimated, placement) = errors(r);
                estimated - placement
            })
            .fold(0.0, f64::max);
        if table.mesh.fixed_by_model || worst <= model.mesh.tolerance {
            return Ok(table);
        }
        // the estimate falls as the working tolerance to a power q: 1 while the grading at
        // the devices and clamps can follow, far less once a layer's elements are held at the
        // shortest the bulk allows ([`mesh::shortest_element`]), where only a finer bulk
        // helps (a Stockbridge damper near an arm resonance pushes far harder than its mass
        // foresees: about 1/4 was measured there); q is read off the last two attempts
        let q = match previous {
            Some((t0, w0)) if w0 > worst && t0 > working.mesh.tolerance => {
                ((w0 / worst).ln() / (t0 / working.mesh.tolerance).ln()).clamp(0.1, 1.0)
            }
            _ => 1.0,
        };
        previous = Some((working.mesh.tolerance, worst));
        // (at most a factor 1000 a step: a q read low must not make one mesh of 10⁵
        // elements, where round-off outweighs the discretisation)
        working.mesh.tolerance *= (0.8 * model.mesh.tolerance / worst).powf(1.0 / q).max(1e-3);
        best = Some(table);
    }
    best.ok_or_else(|| {
        SolveError::no_convergence(format!(
            "the automatic mesh did not settle after {REFINEMENTS} refinements"
        ))
    })
}

/// The string and beam formula frequencies of mode `n` for a bare span.
pub fn formula_frequencies(model: &Model, n: usize) -> (Option<f64>, Option<f64>) {
    if !model.is_bare() {
        return (None, None);
    }
    let c = &model.conductor;
    let (l, t, ei, m) = (
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    );
    let string = (t > 0.0).then(|| analytic::string_frequency_hz(n, l, t, m));
    let beam = match (model.left, model.right) {
        (Support::Pinned, Support::Pinned) => {
            Some(analytic::pinned_beam_frequency_hz(n, l, t, ei, m))
        }
        (Support::Clamped, Support::Clamped) => {
            Some(analytic::clamped_beam_frequency_hz(n, l, t, ei, m))
        }
        _ => None,
    };
    (string, beam)
}

/// Amplitudes at positions along the span: (m, N or N m).
type AtPositions = Vec<(f64, f64)>;

/// The force each attachment exerts on the conductor in `mode` (position m, amplitude N):
/// its in-span mass's inertia m ω² w and its absorber spring's k (y − w); then each
/// Stockbridge damper's, its clamp mass's inertia and the shear of its messengers at the
/// clamp, the base-w row of (K_a − ω² M_a) q per arm, and the moment C of the base-θ rows as
/// the couple of forces C/ℓ_b one boundary-layer width ℓ_b = √(EI/T) apart that bends the
/// conductor the same way.
///
/// Returns (the forces, the dampers' moments C at their clamps (position m, N m)).
fn device_forces(model: &Model, sys: &System, mode: &modal::Mode) -> (AtPositions, AtPositions) {
    let c = &model.conductor;
    let layer = (c.flexural_rigidity_nm2 / c.tension_n).sqrt();
    let dampers = model
        .stockbridges
        .iter()
        .zip(&sys.stockbridges)
        .zip(&sys.dofs.stockbridge)
        .map(|((sb, cc), tips)| {
            let mut f = sb.damper.clamp_mass_kg * mode.lambda * cc.point.displacement(&mode.vector);
            let mut moment = 0.0;
            for (side, arm) in sb.damper.arms.iter().enumerate() {
                let q = cc.arm_motion(tips, side, &mode.vector);
                let am = arm.matrices();
                let dir = if side == 0 { -1.0 } else { 1.0 };
                for b in 0..4 {
                    f -= (am.stiffness[0][b] - mode.lambda * am.mass[0][b]) * q[b];
                    moment -= dir * (am.stiffness[1][b] - mode.lambda * am.mass[1][b]) * q[b];
                }
            }
            let couple = if layer > 0.0 { moment / layer } else { 0.0 };
            (
                [(sb.position_m, f.abs()), (sb.position_m, couple.abs())],
                (sb.position_m, moment.abs()),
            )
        })
        .collect::<Vec<_>>();
    let mut out: Vec<(f64, f64)> = model
        .attachments
        .iter()
        .zip(&sys.attachments)
        .enumerate()
        .map(|(i, (a, pc))| {
            let w = pc.displacement(&mode.vector);
            let spring = match (&a.absorber, sys.dofs.absorber[i]) {
                (Some(b), Some(y)) => b.stiffness_n_m * (mode.vector[y] - w),
                _ => 0.0,
            };
            (a.position_m, (a.mass_kg * mode.lambda * w + spring).abs())
        })
        .collect();
    out.extend(dampers.iter().flat_map(|d| d.0));
    (out, dampers.iter().map(|d| d.1).collect())
}

/// What the mode `phi` shows of each clamped end's bending layer (see
/// [`mesh::ClampLayer`]): the curvature of the end element's polynomial there and, on a sagged
/// span, the dynamic axial force there with the static curvature it acts on.
fn clamp_layers(model: &Model, sys: &System, phi: &[f64]) -> Vec<mesh::ClampLayer> {
    let last = sys.mesh.elements() - 1;
    let mut out = Vec::new();
    for (e, left) in [(0, true), (last, false)] {
        if !mesh::end_layer(model, left) {
            continue;
        }
        let clamped = if left { model.left } else { model.right } == Support::Clamped;
        let h = sys.mesh.element_length(e);
        let curvature = if sys.dofs.element == crate::element::Kind::Cubic {
            let [w1, t1, w2, t2] = sys.element_values(phi, e);
            let chord = 6.0 * (w2 - w1) / h;
            if left {
                (chord - 4.0 * t1 - 2.0 * t2) / h
            } else {
                (-chord + 2.0 * t1 + 4.0 * t2) / h
            }
        } else {
            // the quintic's own w'' at the end node, bubbles included
            sys.field_at(phi, e, if left { 0.0 } else { 1.0 }).2
        };
        // the dynamic axial force at the end, u the element's axial field with its
        // bubbles: EA u' at a level clamp (the slope is zero there); at a pinned end of a
        // sagged span EA (t_x u' + t_y w'), the stretch along the static tangent t there.
        // And the static curvature the layer carries: at a clamp the static state's own; at
        // a pinned end, where it vanishes, the m g/H it falls from
        let (axial_force_n, static_curvature) = match (&sys.prestress, sys.dofs.u.is_empty()) {
            (Some(p), false) => {
                let at = |d: Option<usize>| d.map_or(0.0, |d| phi[d]);
                let force = if sys.dofs.element == crate::element::Kind::Cubic {
                    // the cubic frame element's own axial force: its stretch along the
                    // static tangent projected onto a linear strain, at the end. Its raw u'
                    // there (of a quadratic u, where the stretch u' + y'w' is nearly
                    // constant but y'w' rises through the layer) is no estimate of it: on a
                    // clamped span at 3.6 % sag it read +400 N, +139 N and −146 N on three
                    // meshes for mode 2, where the projected end value is −1130 N on all
                    // three and the quintic's −1128 N
                    let z = sys.dofs.frame_dofs_with_bubble(e).map(at);
                    let lin = &p.elements[e];
                    let dq = [z[0], z[1], z[2], z[3], z[4], z[5]];
                    let (mean, slope) = lin.stretch_field(&dq, z[6]);
                    lin.axial_stiffness_n * if left { mean - slope } else { mean + slope }
                } else {
                    // the quintic's EA u' at a level clamp, EA (t_x u' + t_y w') at a
                    // pinned end, u its quartic axial field with its bubbles
                    let xi = if left { 0.0 } else { 1.0 };
                    let slope = crate::frame::axial_field(sys.dofs.element, xi, h).1;
                    let du: f64 = sys
                        .dofs
                        .axial_element_dofs(e)
                        .iter()
                        .zip(slope)
                        .map(|(d, n)| at(*d) * n)
                        .sum();
                    if clamped {
                        p.axial_stiffness_n(e) * du
                    } else {
                        let dw = sys.field_at(phi, e, xi).1;
                        let (tx, ty) = p.end_tangent(e, left);
                        p.axial_stiffness_n(e) * (tx * du + ty * dw)
                    }
                };
                let static_curvature = if clamped {
                    p.end_turning_rate(e, left)
                } else {
                    let c = &model.conductor;
                    let g = model.gravity.as_ref().map_or(0.0, |g| g.g_m_s2);
                    c.mass_per_length_kg_m * g / c.tension_n
                };
                (force, static_curvature)
            }
            _ => (0.0, 0.0),
        };
        out.push(mesh::ClampLayer {
            x_m: if left { 0.0 } else { model.conductor.length_m },
            curvature,
            axial_force_n,
            static_curvature,
            end_element_m: h,
        });
    }
    out
}

/// The (estimated, placement) relative error of `mode`'s frequency on the mesh `choice`
/// ([`MeshChoice::estimated_error_of_mode`]), from the forces its devices exert and its
/// curvature at the clamps.
fn estimate(
    model: &Model,
    sys: &System,
    choice: &MeshChoice,
    sums: &mesh::LayerSums,
    mode: &modal::Mode,
) -> (f64, f64) {
    let (forces, moments) = device_forces(model, sys, mode);
    choice.estimated_error_of_mode(
        model,
        mode.frequency_hz(),
        &forces,
        &moments,
        &clamp_layers(model, sys, &mode.vector),
        sums,
    )
}

fn row(
    model: &Model,
    sys: &System,
    choice: &MeshChoice,
    sums: &mesh::LayerSums,
    mode: &modal::Mode,
) -> ModeRow {
    let f = shape::features(sys, &mode.vector);
    let wmax = f.max_abs.max(f64::MIN_POSITIVE);
    let devices = model
        .attachments
        .iter()
        .zip(&sys.attachments)
        .enumerate()
        .map(|(i, (a, pc))| DeviceAmplitude {
            name: a.name.clone(),
            position_m: a.position_m,
            relative_amplitude: pc.displacement(&mode.vector) / wmax,
            absorber_relative_amplitude: sys.dofs.absorber[i].map(|d| mode.vector[d] / wmax),
        })
        .chain(
            model
                .stockbridges
                .iter()
                .zip(&sys.stockbridges)
                .zip(&sys.dofs.stockbridge)
                .map(|((sb, cc), tips)| DeviceAmplitude {
                    name: sb.name.clone(),
                    position_m: sb.position_m,
                    relative_amplitude: cc.point.displacement(&mode.vector) / wmax,
                    // the counterweight that moves most (tip translation)
                    absorber_relative_amplitude: [tips[0], tips[2]]
                        .iter()
                        .flatten()
                        .map(|d| mode.vector[*d] / wmax)
                        .max_by(|a, b| a.abs().total_cmp(&b.abs())),
                }),
        )
        .collect();
    let (estimated_error, placement_error) = estimate(model, sys, choice, sums, mode);
    // the taut formulas do not describe a sagged span's in-plane spectrum
    let (string_hz, beam_hz) = match model.gravity {
        Some(_) => (None, None),
        None => formula_frequencies(model, mode.n),
    };
    ModeRow {
        n: mode.n,
        frequency_hz: mode.frequency_hz(),
        string_hz,
        beam_hz,
        nodes_m: f.nodes_m,
        antinodes_m: f.antinodes_m,
        loop_lengths_m: f.loop_lengths_m,
        loop_amplitudes: f.antinode_values.iter().map(|a| a.abs() / wmax).collect(),
        peak_displacement: wmax,
        modal_mass_kg: 1.0 / (wmax * wmax),
        estimated_error,
        placement_error,
        residual: mode.residual,
        devices,
        axial_energy_fraction: mode.axial_energy_fraction,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequency_tables_are_the_modal_tables_without_the_shapes() {
        // a device on the cubic and the quintic, and an absorber near a mode (the meshes
        // refine there): every number the lean rows hold is the full rows' own
        for (element, device) in [
            ("cubic", "mass = 0.4"),
            ("quintic", "mass = 0.4"),
            (
                "quintic",
                "absorber = { mass = 0.3, stiffness = 1500.0, damping = 0.2 }",
            ),
        ] {
            let model = Model::from_toml_str(
                &format!(
                    "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
                     diameter = 0.0144\nyoungs_modulus = 71e9\n\
                     [supports]\nleft = \"pinned\"\nright = \"clamped\"\n\
                     [mesh]\nelement = \"{element}\"\n\
                     [[attachments]]\nposition = 1.7\n{device}\n"
                ),
                "t.toml",
            )
            .unwrap();
            let (request, settings) = (Request::Lowest(8), Settings::default());
            let full = analyse(&model, request, &settings).unwrap();
            let lean = analyse_frequencies(&model, request, &settings).unwrap();
            assert_eq!(lean.mesh.mesh.x, full.mesh.mesh.x, "{element} {device}");
            assert_eq!((lean.dofs, lean.certificate), (full.dofs, full.certificate));
            assert_eq!(lean.vectors, full.vectors);
            assert_eq!(lean.rows.len(), full.rows.len());
            for (a, b) in lean.rows.iter().zip(&full.rows) {
                let bits = |x: f64| x.to_bits();
                assert_eq!(a.n, b.n);
                assert_eq!(bits(a.frequency_hz), bits(b.frequency_hz));
                assert_eq!(bits(a.estimated_error), bits(b.estimated_error));
                assert_eq!(bits(a.placement_error), bits(b.placement_error));
                assert_eq!(bits(a.residual), bits(b.residual));
            }
            // and the shape the full table read is the one a caller reads from the vectors
            for (j, row) in full.rows.iter().enumerate() {
                let f = shape::features(&lean.system, &lean.vectors[j]);
                assert_eq!(
                    (&f.nodes_m, &f.loop_lengths_m),
                    (&row.nodes_m, &row.loop_lengths_m)
                );
            }
        }
    }
}
