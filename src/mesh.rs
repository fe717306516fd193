//! Node positions along the span, and the choice of how many elements a job needs.
//!
//! ## The error model
//!
//! For a wave of wavenumber k on cubic Hermite elements of length h the relative frequency
//! error is
//!
//! ```text
//! ε_bulk(k, h) ≈ ½ · (EI k⁴ · C_B (kh)⁴ + T k² · C_S (kh)⁶) / (EI k⁴ + T k²)
//! ```
//!
//! (bending converges as h⁴, tension as h⁶; C_B = 1/720 and C_S = 1/30240 are the limits
//! measured as kh → 0, and the estimate is conservative for larger kh).
//!
//! A clamped end of a taut conductor has a bending boundary layer of width ℓ_b = √(EI/T),
//! much shorter than a wavelength on a real line: the curvature there decays as e^{−d/ℓ_b}
//! with the distance d from the clamp, and the layer holds a share ℓ_b/L of the mode's
//! strain energy whatever the mode. Its own discretisation error is the bending term with
//! "wavenumber" 1/ℓ_b, weighted by the local energy density:
//!
//! ```text
//! ε_layer ≈ ½ C_B · w · Σ_e (h_e/ℓ_b)⁴ · (ℓ_b/L) · (e^{−2d₁/ℓ_b} − e^{−2d₂/ℓ_b}) · T/(T + EI k²)
//! ```
//!
//! summed over the elements [d₁, d₂] on the layer's side(s), w = 1 for a clamp (a layer is
//! the bending term of the bulk model with "wavenumber" 1/ℓ_b, weighted by its share of the
//! energy; it does not fall with the mode number, which is why a bulk-only estimate misses
//! the error of the low modes of a clamped span). A device
//! (point mass m_d, or an absorber's mass) bends the conductor in the same way on either side,
//! with the slope jump m_d ω² w_d/T smoothed over ℓ_b: w = (m_d ω²/(2 T k))² per side, with
//! the device's amplitude w_d taken as the mode's largest (an upper bound). The estimate a job
//! prints is [`ESTIMATE_SAFETY`] × (ε_bulk at the longest element + every layer's ε_layer on
//! the actual mesh), and the automatic mesh keeps that within the tolerance.
//!
//! ## The quintic element
//!
//! On quintic elements ([`crate::element::quintic`], `[mesh] element = "quintic"`) the same
//! model holds with the element's own orders and constants ([`Rates`]): bulk
//! ½ (C_B (kh)⁸ · bending + C_S (kh)¹⁰ · tension), C_B = 1/25 401 600 (a cubic's best fit to a
//! smooth curvature) and C_S = 2.1·10⁻¹⁰, both bounding the element's Bloch dispersion up to
//! kh = 2.5 (tests; the automatic mesh stops at [`QUINTIC_MAX_KH`]); each layer term with
//! (h_e/ℓ_b)⁸ and the sixth derivative of the layer, times two corrections the cubic's
//! calibration did without: the layer's own decay e^{−a d} at the mode's frequency instead of
//! the static e^{−d/ℓ_b} (`layer_decay_factor`), and the share of the h → 0 limit that an
//! element longer than ℓ_b keeps (`long_element_share`); and devices whose layers overlap
//! (a hair apart, or within a few ℓ_b) add their terms with the correlation of their
//! curvatures rather than as strangers (`overlapping_layers`). The grading follows
//! h_b e^{d/(4ℓ_b)}, which keeps (h/ℓ_b)⁸ e^{−2d/ℓ_b} level as e^{d/(2ℓ_b)} does for the
//! cubic. Against exact solutions (tests/quintic.rs) the printed estimate is 1.3–1.9 times
//! the actual error.
//!
//! ## The mesh
//!
//! Node spacing follows a size field h(x) = min(h, h_b · e^{d/(2ℓ_b)}), d the distance to the
//! nearest layer source (clamp or device): this grading equidistributes the layer's error
//! density, so no single element in the layer dominates. h is chosen so that ε_bulk ≤
//! (1 − [`LAYER_SHARE`]) · tolerance at the design frequency and h_b so that the layers' sum is
//! within the rest. Between consecutive *required* nodes (supports, devices, forces) the
//! nodes are spaced at equal steps of ∫ dx/h(x), so element lengths change smoothly.
//!
//! ## Devices close together or close to a support
//!
//! Two devices a hair apart must not make an element micrometres long beside elements
//! centimetres long: its stiffness (≈ 12 EI/h³ + 1.2 T/h) would dwarf its neighbours' by
//! many orders of magnitude and round-off would lose the frequencies. A device, force or probe
//! position closer to an existing node than the length whose element stiffness is
//! [`MAX_STIFFNESS_RATIO`] times the bulk element's gets no node of its own: it couples
//! through the shape functions of the element it falls in (exactly what a device between
//! nodes always does), so the result is continuous in the device's position, and two devices
//! at x and x + δ become one device at x as δ → 0. A device that near a support couples to the
//! support's element at ξ ≈ 0, where the support holds it. What such a device costs is stated
//! (the placement part of the estimate): a force's jump in the field δ from the node
//! ([`device_layer_error`], [`off_node_length`]: with bending only w‴ jumps, and the cost
//! falls as δ³/ℓ_b²), and a Stockbridge clamp's moment, whose curvature jump an
//! element's linear w'' cannot follow inside it ([`off_node_moment_error`]), which is first
//! order in δ and dominates beside a damper.
//!
//! The automatic mesh does not let an attachment share a neighbour's node when that would
//! cost more than [`OFF_NODE_SHARE`] of the tolerance (bounded before the modes are known,
//! from the device's mass and the design frequency): it shortens the bulk until the gap is
//! an element the stiffness ratio allows (`separating_elements`). On the quintic's long
//! elements this is what keeps a mass 5 mm or 1 cm from the bench's shaker within the
//! tolerance (28 → 69 or 35 elements), and the cubic's a mass 1 mm from it (234 → 341); a
//! merge that costs nothing (0.2 mm there) leaves the mesh as it was. An attachment beside a
//! support keeps sharing the support's node.

use crate::analytic;
use crate::element::Kind;
use crate::model::{Model, Support};

/// Constant of the bending part of the error model (calibrated, see the tests).
pub const ERROR_CONSTANT_BENDING: f64 = 1.0 / 720.0;
/// Constant of the tension part of the error model (calibrated, see the tests).
pub const ERROR_CONSTANT_TENSION: f64 = 1.0 / 30240.0;
/// Share of the tolerance the automatic mesh leaves to the boundary layers (clamps and
/// devices); the bulk element length takes the rest.
pub const LAYER_SHARE: f64 = 0.2;
/// Largest ratio of an element's stiffness scale (12 EI/h³ + 1.2 T/h) to that of the bulk
/// element: positions that would need a shorter element are not made nodes, and graded
/// layers stop there (see the module docs). At 10⁴ a factorisation keeps about 12 digits where
/// the merged-away cases of the tests lost all of them (ratios of 10⁹ and more).
pub const MAX_STIFFNESS_RATIO: f64 = 1e4;
/// Factor on the error model in the printed estimate, so that it bounds the actual error:
/// against the exact clamped roots the unscaled model is 0.86–1.3 times the actual error
/// (tests/placement.rs), so the printed estimate is 1.07–1.63 times it.
pub const ESTIMATE_SAFETY: f64 = 1.25;
/// Share of the tolerance an attachment that shares a neighbour's node (a hair from another
/// device or force, see the module docs) may cost in the automatic mesh, bounded before the
/// modes are known; beyond it the bulk is refined until the attachment has a node of its own
/// (`separating_elements`). The a-priori bound lets the highest mode move the device with
/// all its energy, many times the term read off the modes, so what is printed stays well
/// within the tolerance.
pub const OFF_NODE_SHARE: f64 = 0.05;
/// The a-priori off-node term below which no device is separated whatever the tolerance
/// asks (a hundredth of the default tolerance; the term read off the modes is smaller
/// still). A finer bulk costs round-off over the whole span (the Hermite stiffness grows as
/// h⁻³), and a tolerance tightened far below the model's (the automatic mesh does that
/// beside Stockbridge dampers, to 10⁻¹⁵ and below) would otherwise ask for it: over the
/// 10 000 random configurations of tests/random_certification.rs, a floor of 10⁻¹¹ let
/// devices a hair apart beside dampers reach 10⁵ elements and errors of 10⁻⁸ against
/// estimates of 10⁻¹²; at 10⁻⁹ (with [`MAX_SEPARATION_FACTOR`]) every configuration
/// certifies.
pub const OFF_NODE_FLOOR: f64 = 1e-9;
/// Most a separation multiplies the bulk element count by (`separating_elements`); a pair
/// that would need more keeps sharing its node, and its estimate says what that costs. The
/// gaps that need more are those many times narrower than the bulk's shortest element,
/// whose merge costs little ([`off_node_length`] falls as δ³). Over the 10 000 random
/// configurations, 16 leaves 2 quintic tables of 4460 beyond their tolerance (and saying
/// so; 64 without separation), 4 left 11.
pub const MAX_SEPARATION_FACTOR: usize = 16;
/// Largest ratio of consecutive element lengths in a graded zone.
pub const GRADING_RATIO: f64 = 1.5;
/// Fewest elements the automatic choice uses.
pub const MIN_ELEMENTS: usize = 8;
/// Most elements the automatic choice uses (beyond this round-off outgrows the gain); a job
/// that would need more fails with [`MeshChoice::require_resolved`]'s message.
pub const MAX_ELEMENTS: usize = crate::model::MeshSettings::MAX_ELEMENTS;

/// Constant of the bending part of the quintic element's error model: the leading term of
/// the best fit of a cubic to a smooth curvature over an element, ‖κ − P₃κ‖² ≈ C h⁸ ∫ (κ⁗)²
/// with C = (4!)²/((8!)² · 9) = 1/25 401 600 (the cubic's 1/720 is the same fit by a line);
/// the Bloch analysis of the element (tests) measures ½ C (kh)⁸ as kh → 0 and less beyond.
pub const QUINTIC_ERROR_CONSTANT_BENDING: f64 = 1.0 / 25_401_600.0;
/// Constant of the tension part of the quintic element's error model: the Bloch analysis
/// (tests) measures ½ C (kh)¹⁰ with C → 2.08·10⁻¹⁰ as kh → 0, less beyond.
pub const QUINTIC_ERROR_CONSTANT_TENSION: f64 = 2.1e-10;
/// Largest kh the automatic mesh gives the quintic at its design frequency: up to it (and
/// beyond, to 2.5) the Bloch analysis shows the error model bounding the element's
/// dispersion; the Brillouin zone ends at π. Meshes sized by the tolerance (a band to 150 Hz
/// at the default: kh ≈ 1.2 at its top) do not reach it; a few low modes of a long
/// tension-dominated span do, and there the printed estimate is about twice the actual
/// error (the model's tension term is 1/0.56 of the dispersion at kh = 2). A lower limit
/// (1.5 or 1.75) brings that within 1.8× but takes the slack that covers the quintic's
/// devices a hair apart (the random campaign's seed 2648 then reaches 1.02–1.03 of its
/// estimate), so the limit stays at 2.
pub const QUINTIC_MAX_KH: f64 = 2.0;
/// Coefficient of the quintic's long-element share of a layer term, 1/(1 + c (h/ℓ_b)²) (see
/// `long_element_share`).
pub const QUINTIC_LONG_ELEMENT_FIT: f64 = 0.13;

/// What the error model knows of an element: its bending and tension constants and the
/// order of its bending error, relative frequency error ½ (C_B (kh)^p · bending share +
/// C_S (kh)^(p+2) · tension share).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    /// Bending constant C_B.
    pub bending: f64,
    /// Tension constant C_S.
    pub tension: f64,
    /// Order p of the bending error in h (4 cubic, 8 quintic); the tension's is p + 2.
    pub order: i32,
}

impl Rates {
    /// The rates of the taut span's element `kind`.
    pub fn of(kind: Kind) -> Rates {
        match kind {
            Kind::Cubic => Rates {
                bending: ERROR_CONSTANT_BENDING,
                tension: ERROR_CONSTANT_TENSION,
                order: 4,
            },
            Kind::Quintic => Rates {
                bending: QUINTIC_ERROR_CONSTANT_BENDING,
                tension: QUINTIC_ERROR_CONSTANT_TENSION,
                order: 8,
            },
        }
    }

    /// The rates of `model`'s element ([`element_of`]).
    pub fn of_model(model: &Model) -> Rates {
        Rates::of(element_of(model))
    }
}

/// The element `model`'s transverse field is discretised with: its `[mesh] element`, and
/// for `"auto"` (the default) the quintic wherever its error estimate is derived
/// ([`crate::model::quintic_refusal`] gives none), the cubic elsewhere. On a `[gravity]`
/// span the choice is that of the frame element, [`crate::frame`] (Hermite cubic w) or
/// [`crate::frame::quintic`] (quintic w, quartic u).
pub fn element_of(model: &Model) -> Kind {
    match model.mesh.element {
        Some(kind) => kind,
        None if crate::model::quintic_refusal(model).is_none() => Kind::Quintic,
        None => Kind::Cubic,
    }
}

/// Estimated relative frequency error of a wave of wavenumber `k` (rad/m) on uniform
/// cubic elements of length `h` (m), tension `t` (N), bending rigidity `ei` (N m²): the bulk
/// term of the error model.
pub fn estimated_relative_error(k: f64, h: f64, t: f64, ei: f64) -> f64 {
    estimated_relative_error_of(Kind::Cubic, k, h, t, ei)
}

/// [`estimated_relative_error`] on elements of kind `kind`.
pub fn estimated_relative_error_of(kind: Kind, k: f64, h: f64, t: f64, ei: f64) -> f64 {
    let r = Rates::of(kind);
    let kh = k * h;
    let bend = ei * k.powi(4);
    let tens = t * k * k;
    let total = bend + tens;
    if total <= 0.0 {
        return 0.0;
    }
    0.5 * (bend * r.bending * kh.powi(r.order) + tens * r.tension * kh.powi(r.order + 2)) / total
}

/// Constant of the sag part of the sagged cubic frame element's error model (calibrated,
/// see [`bulk_error`] and tests/statics.rs).
pub const ERROR_CONSTANT_SAG: f64 = 6.0e-3;

/// Constant of the sag part of the sagged quintic frame element's error model (calibrated,
/// see [`bulk_error`] and tests/sagged_quintic.rs).
pub const QUINTIC_ERROR_CONSTANT_SAG: f64 = 3.0e-5;

/// Estimated relative error of an in-plane frequency of the sagged span `model` (which
/// may have `[gravity]`) for a wave of wavenumber `k` (rad/m) on elements of length `h` (m).
///
/// ```text
/// ε = ε_taut(k, h; H, EI) + C_sag (8d/L)² (kh)² (h/L)²,     d = m g L²/8H
/// ```
///
/// ε_taut is the taut Hermite element's model ([`estimated_relative_error`]) at the
/// horizontal tension. The second term is what the sag adds: the axial force of a sagging
/// conductor varies along the span as H/cos φ, over the span's length, with a second
/// derivative of order H (8d/L)²/L² ((8d/L) is the parabola's slope at the supports), and
/// the element's linear N follows it to O(h²); that error meets the mode's own
/// interpolation error, O((kh)²). C_sag = 6·10⁻³ bounds the constant measured against
/// converged references from 0.1 % to 5 % sag, with EI = 0 (where the taut part falls as
/// h⁶ and this term decides; measured 2.8·10⁻³ to 3.8·10⁻³ for modes 1 to 12) and with
/// bending (up to 5.9·10⁻³ on mode 1 at 5 % sag).
///
/// On the quintic frame element ([`crate::frame::quintic`]) the axial force is cubic in each
/// element and follows H/cos φ to O(h⁴), and the term is C_sag,5 (8d/L)² (kh)² (h/L)⁴ with
/// C_sag,5 = 3·10⁻⁵: twice the largest constant measured against converged references
/// (the quintic on 192 elements) from 0.1 % to 5 % sag with EI = 0, 2.7·10⁻⁶ to 1.5·10⁻⁵
/// on the low modes where the term decides (tests/sagged_quintic.rs).
pub fn bulk_error(model: &Model, k: f64, h: f64) -> f64 {
    let c = &model.conductor;
    let taut = estimated_relative_error_of(
        element_of(model),
        k,
        h,
        c.tension_n,
        c.flexural_rigidity_nm2,
    );
    match &model.gravity {
        None => taut,
        Some(g) => {
            // slope of the parabola at the supports, 8d/L with d = m g L²/8H
            let slope = c.mass_per_length_kg_m * g.g_m_s2 * c.length_m / c.tension_n;
            let sag = match element_of(model) {
                Kind::Cubic => ERROR_CONSTANT_SAG * (h / c.length_m).powi(2),
                Kind::Quintic => QUINTIC_ERROR_CONSTANT_SAG * (h / c.length_m).powi(4),
            };
            taut + sag * slope * slope * (k * h).powi(2)
        }
    }
}

/// Node positions of a 1-D mesh of the span.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Node positions (m), strictly increasing, from 0 to L.
    pub x: Vec<f64>,
}

impl Mesh {
    /// `elements` equal elements on [0, length].
    pub fn uniform(length: f64, elements: usize) -> Mesh {
        Self::with_breakpoints(length, &[], elements)
    }

    /// About `elements` elements on [0, length] with a node at every breakpoint; each piece
    /// between breakpoints is divided uniformly and gets at least one element. Breakpoints
    /// closer than 10⁻⁹ L are one node; no other merging is done (for a model, use
    /// [`fixed`] or [`choose`], which keep elements from becoming orders of magnitude
    /// shorter than their neighbours).
    pub fn with_breakpoints(length: f64, breakpoints: &[f64], elements: usize) -> Mesh {
        let tol = 1e-9 * length;
        let mut cuts: Vec<f64> = vec![0.0, length];
        cuts.extend(
            breakpoints
                .iter()
                .copied()
                .filter(|&b| b > tol && b < length - tol),
        );
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|a, b| (*a - *b).abs() <= tol);
        let h = length / elements.max(1) as f64;
        Self::between(&cuts, |_| h)
    }

    /// Nodes at every required position in `cuts` (sorted, from 0 to L) and, between each
    /// two, at equal steps of ∫ dx/size(x) (a piece gets at least one element).
    fn between(cuts: &[f64], size: impl Fn(f64) -> f64) -> Mesh {
        let mut x = vec![cuts[0]];
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            place_nodes(a, b, &size, &mut x);
            x.push(b);
        }
        Mesh { x }
    }

    /// Number of elements.
    pub fn elements(&self) -> usize {
        self.x.len() - 1
    }

    /// Length of element `e` (m).
    pub fn element_length(&self, e: usize) -> f64 {
        self.x[e + 1] - self.x[e]
    }

    /// Longest element (m).
    pub fn max_element_length(&self) -> f64 {
        (0..self.elements())
            .map(|e| self.element_length(e))
            .fold(0.0, f64::max)
    }

    /// Shortest element (m).
    pub fn min_element_length(&self) -> f64 {
        (0..self.elements())
            .map(|e| self.element_length(e))
            .fold(f64::INFINITY, f64::min)
    }

    /// Span length (m).
    pub fn length(&self) -> f64 {
        *self.x.last().expect("a mesh has nodes")
    }

    /// The element holding `x` and the local coordinate ξ ∈ [0, 1] there. A point on a node
    /// belongs to the element on its right (the last element for x = L).
    pub fn locate(&self, x: f64) -> (usize, f64) {
        let n = self.elements();
        let e = match self.x.binary_search_by(|p| p.total_cmp(&x)) {
            Ok(i) => i.min(n - 1),
            Err(i) => i.saturating_sub(1).min(n - 1),
        };
        let xi = ((x - self.x[e]) / self.element_length(e)).clamp(0.0, 1.0);
        (e, xi)
    }
}

/// Adds the interior nodes of the piece (a, b) to `x`: `round(∫ₐᵇ dx/size)` elements (at
/// least one), at equal steps of that integral. A constant size gives equal elements.
fn place_nodes(a: f64, b: f64, size: &impl Fn(f64) -> f64, x: &mut Vec<f64>) {
    let (sa, sb) = (size(a), size(b));
    if sa == sb && size(0.5 * (a + b)) == sa {
        // constant size: equal pieces, written as before so that uniform meshes stay exact
        let pieces = ((b - a) / sa).round().max(1.0) as usize;
        for p in 1..pieces {
            x.push(a + (b - a) * p as f64 / pieces as f64);
        }
        return;
    }
    // march with a fraction of the local size, tabulating s(x) = ∫ dx/size (trapezoid)
    let mut table = vec![(a, 0.0)];
    let (mut xc, mut s, mut hc) = (a, 0.0, sa);
    while xc < b {
        let step = (0.125 * hc).min(b - xc);
        let xn = if b - xc - step < 1e-3 * step {
            b
        } else {
            xc + step
        };
        let hn = size(xn);
        s += 0.5 * (xn - xc) * (1.0 / hc + 1.0 / hn);
        table.push((xn, s));
        (xc, hc) = (xn, hn);
    }
    let pieces = s.round().max(1.0) as usize;
    let mut j = 1;
    for p in 1..pieces {
        let target = s * p as f64 / pieces as f64;
        while table[j].1 < target {
            j += 1;
        }
        let ((x0, s0), (x1, s1)) = (table[j - 1], table[j]);
        x.push(x0 + (x1 - x0) * (target - s0) / (s1 - s0));
    }
}

/// Where a boundary layer sits and how strongly a mode bends it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    /// Position of the clamp or device (m).
    pub x_m: f64,
    /// Weight of each side relative to a clamp's, at the design frequency (see the module docs).
    pub weight: f64,
    /// Device mass m_d the weight comes from (kg); `None` for a clamp, whose weight is 1.
    pub device_mass_kg: Option<f64>,
}

/// The local element length the mesh follows: the bulk length h, graded down to h_b at every
/// boundary layer (clamps, and devices when they sit on nodes).
#[derive(Debug, Clone, PartialEq)]
pub struct SizeField {
    /// Bulk element length h (m).
    pub h_m: f64,
    /// Element length at a layer's source (m); ≥ h when no grading is needed.
    pub h_layer_m: f64,
    /// Boundary-layer width ℓ_b = √(EI/T) (m); 0 without a layer.
    pub layer_width_m: f64,
    /// Order p of the element's bending error (4 cubic, 8 quintic): the layer's grading
    /// h_b e^{2d/(p ℓ_b)} keeps (h/ℓ_b)^p e^{−2d/ℓ_b} level (module docs).
    pub order: i32,
    /// Sources of grading, sorted by position.
    pub layers: Vec<Layer>,
}

impl SizeField {
    /// A uniform field of length `h_m` (m).
    pub fn uniform(h_m: f64) -> SizeField {
        SizeField {
            h_m,
            h_layer_m: h_m,
            layer_width_m: 0.0,
            order: 4,
            layers: Vec::new(),
        }
    }

    /// Target element length at `x` (m).
    pub fn size_at(&self, x: f64) -> f64 {
        self.sizer()(x)
    }

    /// [`SizeField::size_at`] as a function, its constants (two logarithms) computed once:
    /// a mesh evaluates the field about eight times per element.
    pub fn sizer(&self) -> impl Fn(f64) -> f64 + '_ {
        let graded = self.h_layer_m < self.h_m && !self.layers.is_empty();
        // exponential inside the layer while that grows no faster than the geometric ratio r
        // per element (a size growing by ln r per unit length, spaced at equal ∫ dx/h, gives
        // ratio r; e^{d/g}, g = pℓ_b/2, does so while h ≤ g ln r), linear at slope ln r beyond
        let lb2 = 0.5 * f64::from(self.order) * self.layer_width_m;
        let slope = GRADING_RATIO.ln();
        let h_switch = (lb2 * slope).max(self.h_layer_m);
        let d_switch = lb2 * (h_switch / self.h_layer_m).ln();
        move |x: f64| {
            if !graded {
                return self.h_m;
            }
            let i = self.layers.partition_point(|l| l.x_m < x);
            let mut d = f64::INFINITY;
            if i < self.layers.len() {
                d = d.min(self.layers[i].x_m - x);
            }
            if i > 0 {
                d = d.min(x - self.layers[i - 1].x_m);
            }
            let h = if d <= d_switch {
                self.h_layer_m * (d / lb2).exp()
            } else {
                h_switch + slope * (d - d_switch)
            };
            h.min(self.h_m)
        }
    }
}

/// The shortest element allowed at a place whose field asks for `h_local` (m): the length
/// whose stiffness scale 12 EI/h³ + 1.2 T/h is [`MAX_STIFFNESS_RATIO`] times that of h_local.
pub fn shortest_element(h_local: f64, t: f64, ei: f64) -> f64 {
    remembered(
        Remembered::ShortestElement,
        [h_local, t, ei, 0.0, 0.0],
        || shortest_element_bisected(h_local, t, ei),
    )
}

/// [`shortest_element`] computed.
fn shortest_element_bisected(h_local: f64, t: f64, ei: f64) -> f64 {
    let scale = |h: f64| 12.0 * ei / (h * h * h) + 1.2 * t / h;
    let target = MAX_STIFFNESS_RATIO * scale(h_local);
    if !(target.is_finite() && target > 0.0) {
        return h_local / MAX_STIFFNESS_RATIO;
    }
    // scale is decreasing in h: the shortest h at which it is within the target
    bisect_log(h_local / MAX_STIFFNESS_RATIO, h_local, |h| {
        scale(h) <= target
    })
    .1
}

/// The bisections [`remembered`] keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Remembered {
    ShortestElement,
    /// Keyed on the element's order too: the error it bisects depends on it.
    LayerElementLength(i32),
}

/// Results kept per thread by [`remembered`].
const REMEMBERED: usize = 16;

thread_local! {
    static MEMORY: std::cell::RefCell<Vec<(Remembered, [u64; 5], f64)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// `compute()`, a pure function of `args`, or its value when this thread computed it for the
/// same bits of `args` among its last [`REMEMBERED`] calls. A study builds three meshes per
/// configuration whose bisections (60 exponentials each) see the same few arguments.
fn remembered(what: Remembered, args: [f64; 5], compute: impl FnOnce() -> f64) -> f64 {
    let key = args.map(f64::to_bits);
    if let Some(v) =
        MEMORY.with_borrow(|m| m.iter().find(|e| e.0 == what && e.1 == key).map(|e| e.2))
    {
        return v;
    }
    let v = compute();
    MEMORY.with_borrow_mut(|m| {
        if m.len() == REMEMBERED {
            m.remove(0);
        }
        m.push((what, key, v));
    });
    v
}

/// Bisects in log h on [lo, hi] (m) for the point where `ok` turns from false (at lo) to true
/// (at hi): returns the final (false side, true side) pair, 60 halvings of the log interval.
fn bisect_log(lo: f64, hi: f64, ok: impl Fn(f64) -> bool) -> (f64, f64) {
    let (mut lo, mut hi) = (lo.ln(), hi.ln());
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if ok(mid.exp()) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (lo.exp(), hi.exp())
}

/// The required nodes of a mesh of `model` with the size field `field`: the supports and
/// each breakpoint that is not too close to another required node (see the module docs).
pub fn required_nodes(model: &Model, field: &SizeField) -> Vec<f64> {
    let c = &model.conductor;
    let length = c.length_m;
    let mut bps: Vec<f64> = breakpoints(model)
        .into_iter()
        .filter(|b| *b > 0.0 && *b < length)
        .collect();
    bps.sort_by(f64::total_cmp);
    // the stiffness scale of every element stays within MAX_STIFFNESS_RATIO of the bulk
    // element's: round-off in a factorisation grows with that spread, not only with the
    // ratio of neighbours (two masses 1 µm apart inside a graded layer still lost 5 digits)
    let shortest = shortest_element(field.h_m.min(length), c.tension_n, c.flexural_rigidity_nm2);
    let near = |a: f64, b: f64| (b - a).abs() < shortest;
    let mut cuts = vec![0.0];
    for b in bps {
        let last = *cuts.last().expect("starts with the support");
        if !near(last, b) && !near(b, length) {
            cuts.push(b);
        }
    }
    cuts.push(length);
    cuts
}

/// How the mesh of a job was chosen, and the accuracy it promises.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshChoice {
    /// The mesh.
    pub mesh: Mesh,
    /// Highest frequency the choice was made for (Hz).
    pub design_frequency_hz: f64,
    /// True when `[mesh] elements` fixed the count.
    pub fixed_by_model: bool,
    /// Target relative frequency error used for the automatic choice.
    pub tolerance: f64,
    /// True when the automatic choice stopped at [`MAX_ELEMENTS`] short of the tolerance.
    pub capped: bool,
    /// The boundary layers the estimate accounts for.
    pub layers: Vec<Layer>,
}

impl MeshChoice {
    /// An error when the automatic mesh could not reach its tolerance within
    /// [`MAX_ELEMENTS`] (a span far longer, or frequencies far higher, than the engine is
    /// sized for): the caller fails instead of quietly solving on a mesh too coarse.
    pub fn require_resolved(&self, model: &Model) -> Result<(), crate::error::SolveError> {
        if !self.capped {
            return Ok(());
        }
        let f = self.design_frequency_hz;
        let k = wavenumber(model, f);
        Err(crate::error::SolveError::of(
            crate::error::SolveErrorKind::Unresolved,
            format!(
            "the automatic mesh would need more than {MAX_ELEMENTS} elements to resolve {f:.4e} Hz \
             to the tolerance {:.1e} (the conductor's wavelength there is {:.3e} m): ask for \
             lower frequencies, or set [mesh] tolerance or elements",
            self.tolerance,
            2.0 * std::f64::consts::PI / k
        ),
        ))
    }

    /// Estimated relative error of a computed mode at `f_hz` (Hz) whose devices push on the
    /// conductor with the forces `device_forces` (N, at their positions) and whose clamped
    /// ends show `clamps` (read off the mode's M-normalised vector): the bulk term of
    /// [`MeshChoice::estimated_error_at`], each clamp's term the larger of the a-priori one
    /// and the one read off the mode ([`ClampLayer::error`]), each device's term read off the
    /// mode ([`device_layer_error`]), times [`ESTIMATE_SAFETY`].
    ///
    /// Returns (the estimate, its part from devices off the nodes).
    pub fn estimated_error_of_mode(
        &self,
        model: &Model,
        f_hz: f64,
        device_forces: &[(f64, f64)],
        device_moments: &[(f64, f64)],
        clamps: &[ClampLayer],
        sums: &LayerSums,
    ) -> (f64, f64) {
        let k = wavenumber(model, f_hz);
        let bulk = bulk_error(model, k, self.mesh.max_element_length());
        let lambda = (2.0 * std::f64::consts::PI * f_hz).powi(2);
        let lb = layer_width(model).unwrap_or(0.0);
        let clamp_layers: f64 = self
            .layers
            .iter()
            .filter(|l| l.device_mass_kg.is_none())
            .map(|l| {
                let prior =
                    layer_term(model, f_hz, l.weight, sums.layer_sum(&self.mesh, l.x_m, lb));
                let read = clamps.iter().find(|c| c.x_m == l.x_m).map_or(0.0, |c| {
                    c.error(model, &sums.moments_at(&self.mesh, l.x_m, lb), lambda)
                });
                prior.max(read)
            })
            .sum();
        let terms: Vec<(f64, f64, f64)> = device_forces
            .iter()
            .map(|&(x, f)| {
                let sum = sums.layer_sum(&self.mesh, x, lb);
                let (layer, off) = device_layer_error(model, &self.mesh, x, f, lambda, sum);
                (x, layer, off)
            })
            .collect();
        let layers = overlapping_layers(model, &terms);
        let off_node: f64 = terms.iter().map(|t| t.2).sum();
        let off_node = off_node
            + device_moments
                .iter()
                .map(|&(x, c)| off_node_moment_error(model, &self.mesh, x, c, lambda))
                .sum::<f64>();
        (
            ESTIMATE_SAFETY * (bulk + clamp_layers + layers + off_node),
            ESTIMATE_SAFETY * off_node,
        )
    }

    /// Estimated relative frequency error of a mode at `f_hz` on this mesh, before it is
    /// computed: the bulk term at the longest element plus every boundary layer's term on the
    /// actual elements (a device's with the a-priori weight of the module docs).
    pub fn estimated_error_at(&self, model: &Model, f_hz: f64) -> f64 {
        let k = wavenumber(model, f_hz);
        let bulk = bulk_error(model, k, self.mesh.max_element_length());
        ESTIMATE_SAFETY * (bulk + layer_error_on_mesh(model, &self.mesh, &self.layers, f_hz))
    }
}

/// Positions the mesh puts nodes at: every attachment, Stockbridge damper and force (when
/// aligning).
pub fn breakpoints(model: &Model) -> Vec<f64> {
    if !model.mesh.align_to_devices {
        return Vec::new();
    }
    model
        .attachments
        .iter()
        .map(|a| a.position_m)
        .chain(model.stockbridges.iter().map(|s| s.position_m))
        .chain(model.forces.iter().map(|f| f.position_m))
        .collect()
}

/// The conductor's wavenumber at `f_hz` (rad/m), [`analytic::wavenumber`] of its T, EI, m.
fn wavenumber(model: &Model, f_hz: f64) -> f64 {
    let c = &model.conductor;
    analytic::wavenumber(
        f_hz,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    )
}

/// The quintic's correction of a layer term for the layer's own decay at ω² = `lambda`
/// (rad²/s²); 1 for the cubic, whose constant was calibrated with ℓ_b.
///
/// A layer term is written with the static width ℓ_b = √(EI/T), but at ω the evanescent
/// part of a clamped or forced tensioned beam decays as e^{−a d} with
/// a² = q + √(q² + mω²/EI), q = T/2EI, beside the travelling wavenumber b (a² − b² = 1/ℓ_b²),
/// and carries 1/(1 + β²), β = b/a, of the curvature the term reads (at a clamp the
/// travelling part has the rest; at a device its static value). Its error
/// ∝ h^p ∫ (κ^(p/2))² then grows by (a ℓ_b)^(p−1)/(1 + β²)². Against the exact clamped roots
/// (the bench, 30 to 120 quintic elements) this predicts the measured growth of the
/// non-bulk error from mode 1 to 7 (1× to 11×) and bounds it, at most 30 % above. The
/// cubic's model, calibrated with ℓ_b against the same roots, is left as it was: its layer
/// term decides only the low modes, where β is small.
fn layer_decay_factor(model: &Model, lambda: f64) -> f64 {
    if element_of(model) == Kind::Cubic {
        return 1.0;
    }
    let c = &model.conductor;
    let (t, ei, m) = (c.tension_n, c.flexural_rigidity_nm2, c.mass_per_length_kg_m);
    if !(t > 0.0 && ei > 0.0 && lambda > 0.0) {
        return 1.0;
    }
    let q = t / (2.0 * ei);
    let s = (q * q + m * lambda / ei).sqrt();
    let (a2, b2) = (s + q, m * lambda / ei / (s + q));
    let beta2 = b2 / a2;
    let order = Rates::of_model(model).order;
    let v = (a2 * ei / t).powf(0.5 * f64::from(order - 1)) / (1.0 + beta2).powi(2);
    if v.is_finite() {
        v.max(1.0)
    } else {
        1.0
    }
}

/// ω² (rad²/s²) at `f_hz`.
fn omega2(f_hz: f64) -> f64 {
    (2.0 * std::f64::consts::PI * f_hz).powi(2)
}

/// T/(T + EI k²): the share of a mode's strain energy that a thin layer's reference takes.
fn thin_share(model: &Model, k: f64) -> f64 {
    let c = &model.conductor;
    c.tension_n / (c.tension_n + c.flexural_rigidity_nm2 * k * k)
}

/// Whether `model`'s end (`left`, else right) has a bending layer: a clamp, or on a sagged
/// span with bending a pinned end too. There the moment vanishes, so the static curvature
/// of the sagged conductor (m g/H away from the end) falls to zero across a layer
/// √(EI/H) wide, and a mode's dynamic tension bends the conductor through that layer (see
/// [`ClampLayer`]).
pub fn end_layer(model: &Model, left: bool) -> bool {
    let end = if left { model.left } else { model.right };
    end == Support::Clamped || model.gravity.is_some()
}

/// ℓ_b = √(EI/T) when the conductor has a bending boundary layer (EI > 0 and T > 0).
fn layer_width(model: &Model) -> Option<f64> {
    let c = &model.conductor;
    (c.flexural_rigidity_nm2 > 0.0 && c.tension_n > 0.0)
        .then(|| (c.flexural_rigidity_nm2 / c.tension_n).sqrt())
}

/// A clamped end's bending layer as a computed mode shows it. Near a clamp the mode's
/// curvature is a layer v = (A d + B) e^{−d/ℓ_b} at distance d, ℓ_b = √(EI/T): B is the
/// curvature at the clamp (a transverse wave whose slope the clamp stops has v = B e^{−d/ℓ_b});
/// on a sagged span the mode's dynamic axial force ΔN also bends the layer through the
/// static curvature y''₀ e^{−d/ℓ_b} it acts on: EI v'' − T v = ΔN y'', whose resonant part is
/// A d e^{−d/ℓ_b} with A = −ΔN y''₀ ℓ_b/(2EI). That part carries 13 times the interpolation
/// error per unit of energy of the plain exponential, and in a longitudinal mode it is most
/// of the layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClampLayer {
    /// Position of the clamp (m).
    pub x_m: f64,
    /// The mode's curvature w'' at the clamp (1/m per unit of the M-normalised vector).
    pub curvature: f64,
    /// The mode's dynamic axial force at the clamp (N per unit of the vector); 0 taut.
    pub axial_force_n: f64,
    /// The static state's curvature at the clamp (1/m); 0 taut.
    pub static_curvature: f64,
    /// Length of the element at the clamp (m).
    pub end_element_m: f64,
}

/// Constant of the static layer's share of a sagged clamp's layer error (see
/// [`ClampLayer::static_layer_factor`]), calibrated against converged references.
pub const STATIC_LAYER_CONSTANT: f64 = 200.0;

impl ClampLayer {
    /// The layer's relative frequency error on `mesh` for a mode of eigenvalue `lambda`
    /// (rad²/s², the vector M-normalised so that its strain energy is λ/2): the element's
    /// interpolation error of the layer's bending energy, ½ C_B EI Σ_e h_e^p ∫_e (v⁽ᵖᐟ²⁾)² / λ
    /// (the cubic: p = 4, v″; the quintic: p = 8, v⁗), the element's bending constant
    /// C_B ([`Rates`]) on each element's own length, over the elements within 20 ℓ_b of the
    /// clamp. With A = 0 it is the a-priori clamp term with the mode's
    /// own weight.
    /// `moments` are the mesh's at this clamp ([`LayerSums::moments_at`]).
    pub fn error(&self, model: &Model, moments: &[f64; 3], lambda: f64) -> f64 {
        let Some(lb) = layer_width(model) else {
            return 0.0;
        };
        if lambda.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return 0.0;
        }
        let ei = model.conductor.flexural_rigidity_nm2;
        let a = -self.axial_force_n * self.static_curvature * lb / (2.0 * ei);
        let b = self.curvature;
        // the n-th derivative of v, n = p/2 (v″ for the cubic, v⁗ for the quintic), is
        // ±(p′ d + q) e^{−d/ℓ} with p′ = A/ℓⁿ, q = B/ℓⁿ − nA/ℓⁿ⁻¹
        let rates = Rates::of_model(model);
        let n = rates.order / 2;
        let (p, q) = (
            a / lb.powi(n),
            b / lb.powi(n) - f64::from(n) * a / lb.powi(n - 1),
        );
        let sum = p * p * moments[2] + 2.0 * p * q * moments[1] + q * q * moments[0];
        // the static layer's part goes with the mode's own curvature layer B alone (the
        // resonant part A, which can cancel B's leading term, does not carry it)
        let plain = b * b / lb.powi(2 * n) * moments[0];
        let sum = sum + (self.static_layer_factor(lb, rates.order) - 1.0) * plain;
        let err = 0.5 * rates.bending * ei * sum / lambda * layer_decay_factor(model, lambda);
        if err.is_finite() {
            err.max(0.0)
        } else {
            0.0
        }
    }
}

impl ClampLayer {
    /// What the static state's own layer adds to the mode's layer error at a clamp of a
    /// sagged span: 1 + C φ_s² (ℓ_b/h)^1.5, φ_s = |y''₀| ℓ_b the static slope the layer
    /// turns through (y''₀ the static curvature at the clamp), h the clamp's element; 1 taut.
    ///
    /// A clamp holds the sagged conductor level while the span around it hangs at its
    /// support slope, so the static state turns through φ_s across the layer, and its axial
    /// force, H/cos φ, changes by about H φ_s²/2 there. The element's static state follows
    /// that with an interpolation error of its own, which the mode's frequency feels at first
    /// order (the frequency is stationary in the mode's shape, not in the prestress): a
    /// shift below the exact value, in the modes whose slope rises through the layer,
    /// measured (on the quintic, clamped spans of 31 m at 1.3–7 % sag, √(EI/H) from 0.6 to
    /// 1.9 m, h/ℓ_b from 0.5 to 2) at 2.3, 17 and 40 times the layer's own term for φ_s ≈
    /// 0.08, 0.19 and 0.29 with h = ℓ_b/2, and halving as h doubles: C = 200 covers every
    /// measured point. Taut spans and pinned ends (φ_s = m g ℓ_b/H there, far below 0.01)
    /// keep factors of 1 to within 10⁻². On the cubic frame element (`order` 4) the
    /// factor is 1: its own layer error, O(h⁴), stays above the static layer's (the sagged
    /// campaign finds no cubic mode beyond twice its estimate at a clamp).
    pub fn static_layer_factor(&self, lb: f64, order: i32) -> f64 {
        let phi = self.static_curvature.abs() * lb;
        if order == 4 || phi == 0.0 || self.end_element_m <= 0.0 {
            return 1.0;
        }
        1.0 + STATIC_LAYER_CONSTANT * phi * phi * (lb / self.end_element_m).powf(1.5)
    }
}

/// The share of its h → 0 limit that the quintic's (p = 8) layer error keeps on an element
/// `t` layer widths long: the best cubic fit to e^{−d} over [0, t] misses
/// (0.987, 0.966, 0.873, 0.610, 0.218, 0.025) of the limit C t⁸ ∫ e^{−2d} at
/// t = (0.3, 0.5, 1, 2, 4, 8) (computed by Gauss–Legendre projection), which
/// 1/(1 + 0.13 t²) bounds from above at every t; 1 for the cubic, whose model was calibrated
/// without it.
fn long_element_share(t: f64, order: i32) -> f64 {
    if order == 4 {
        1.0
    } else {
        1.0 / (1.0 + QUINTIC_LONG_ELEMENT_FIT * t * t)
    }
}

/// Σ_e h_e^p ∫_e d^k e^{−2d/ℓ_b} dd, k = 0, 1, 2, over the elements within 20 ℓ_b of the
/// clamp at `x0` (d the distance from it; four-point Gauss per element; p the element's
/// [`Rates::order`]): what every mode's [`ClampLayer::error`] needs of the mesh.
fn clamp_moments(mesh: &Mesh, x0: f64, lb: f64, order: i32) -> [f64; 3] {
    let reach = 20.0 * lb;
    let mut m = [0.0; 3];
    for e in 0..mesh.elements() {
        let (x1, x2) = (mesh.x[e], mesh.x[e + 1]);
        let (d1, d2) = {
            let (p, q) = ((x1 - x0).abs(), (x2 - x0).abs());
            (p.min(q), p.max(q))
        };
        if d1 > reach {
            continue;
        }
        let h4 = (x2 - x1).powi(order) * (d2 - d1) * long_element_share((x2 - x1) / lb, order);
        for (xi, wg) in crate::frame::gauss4() {
            let d = d1 + xi * (d2 - d1);
            let w = h4 * wg * (-2.0 * d / lb).exp();
            m[0] += w;
            m[1] += w * d;
            m[2] += w * d * d;
        }
    }
    m
}

/// What the per-mode estimate needs of the mesh and not of the mode, computed once for all
/// the modes of a table: the layer sum Σ_e (h_e/ℓ_b)⁴ (e^{−2d₁/ℓ_b} − e^{−2d₂/ℓ_b}) at each device position and each clamp, and each
/// clamp's moments for [`ClampLayer::error`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LayerSums {
    /// The element's [`Rates::order`] the sums were formed for (0 in an empty table).
    order: i32,
    sums: Vec<(f64, f64)>,
    moments: Vec<(f64, [f64; 3])>,
}

impl LayerSums {
    /// The sums of `model`'s devices and clamps on `mesh`.
    pub fn new(model: &Model, mesh: &Mesh) -> LayerSums {
        let Some(lb) = layer_width(model) else {
            return LayerSums::default();
        };
        let mut xs: Vec<f64> = model
            .attachments
            .iter()
            .map(|a| a.position_m)
            .chain(model.stockbridges.iter().map(|s| s.position_m))
            .collect();
        let mut clamps = Vec::new();
        if end_layer(model, true) {
            clamps.push(0.0);
        }
        if end_layer(model, false) {
            clamps.push(model.conductor.length_m);
        }
        xs.extend(&clamps);
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        let p = Rates::of_model(model).order;
        LayerSums {
            order: p,
            sums: xs.iter().map(|&x| (x, layer_sum(mesh, x, lb, p))).collect(),
            moments: clamps
                .iter()
                .map(|&x| (x, clamp_moments(mesh, x, lb, p)))
                .collect(),
        }
    }

    /// The moments of the clamp at `x` (m) for [`ClampLayer::error`], from the table or
    /// computed.
    pub fn moments_at(&self, mesh: &Mesh, x: f64, lb: f64) -> [f64; 3] {
        self.moments
            .iter()
            .find(|m| m.0 == x)
            .map_or_else(|| clamp_moments(mesh, x, lb, self.order.max(4)), |m| m.1)
    }

    /// [`layer_sum`] at `x` (m), from the table or computed.
    fn layer_sum(&self, mesh: &Mesh, x: f64, lb: f64) -> f64 {
        self.sums
            .iter()
            .find(|s| s.0 == x)
            .map_or_else(|| layer_sum(mesh, x, lb, self.order.max(4)), |s| s.1)
    }
}

/// Weight of a device's layer relative to a clamp's at `f_hz`: (m_d ω²/(2 T k))².
fn device_weight(model: &Model, mass_kg: f64, f_hz: f64) -> f64 {
    let c = &model.conductor;
    let k = wavenumber(model, f_hz);
    let omega2 = (2.0 * std::f64::consts::PI * f_hz).powi(2);
    let w = mass_kg * omega2 / (2.0 * c.tension_n * k);
    // a layer cannot hold more than the whole strain energy: weight · ℓ_b/L ≤ 1
    let cap = layer_width(model).map_or(0.0, |lb| c.length_m / lb);
    if w.is_finite() {
        (w * w).min(cap)
    } else {
        cap
    }
}

/// The boundary layers of `model` with their weights at `f_hz`: each clamped end, and every
/// device carrying mass when devices sit on nodes.
pub fn layers(model: &Model, f_hz: f64) -> Vec<Layer> {
    if layer_width(model).is_none() {
        return Vec::new();
    }
    let length = model.conductor.length_m;
    let mut out = Vec::new();
    if end_layer(model, true) {
        out.push(Layer {
            x_m: 0.0,
            weight: 1.0,
            device_mass_kg: None,
        });
    }
    if end_layer(model, false) {
        out.push(Layer {
            x_m: length,
            weight: 1.0,
            device_mass_kg: None,
        });
    }
    if model.mesh.align_to_devices {
        // a Stockbridge damper's whole mass, a priori: near its arms' resonances it pushes
        // harder, which the estimate read off each computed mode counts
        let devices = model
            .attachments
            .iter()
            .map(|a| {
                (
                    a.position_m,
                    a.mass_kg + a.absorber.as_ref().map_or(0.0, |b| b.mass_kg),
                )
            })
            .chain(
                model
                    .stockbridges
                    .iter()
                    .map(|s| (s.position_m, s.damper.mass_kg())),
            );
        for (x, md) in devices {
            if md > 0.0 && x > 0.0 && x < length {
                out.push(Layer {
                    x_m: x,
                    weight: device_weight(model, md, f_hz),
                    device_mass_kg: Some(md),
                });
            }
        }
    }
    out.sort_by(|a, b| a.x_m.total_cmp(&b.x_m));
    out
}

/// The layers' error term on the elements of `mesh` for a mode at `f_hz` (module docs).
pub fn layer_error_on_mesh(model: &Model, mesh: &Mesh, layers: &[Layer], f_hz: f64) -> f64 {
    let Some(lb) = layer_width(model) else {
        return 0.0;
    };
    layers
        .iter()
        .map(|l| {
            let weight = match l.device_mass_kg {
                None => l.weight,
                Some(md) => device_weight(model, md, f_hz),
            };
            let p = Rates::of_model(model).order;
            layer_term(model, f_hz, weight, layer_sum(mesh, l.x_m, lb, p))
        })
        .sum()
}

/// One layer's term at `f_hz` with weight `weight` and [`layer_sum`] `sum`:
/// ½ C_B (ℓ_b/L) T/(T + EI k²) · weight · sum, C_B the element's ([`Rates`]).
fn layer_term(model: &Model, f_hz: f64, weight: f64, sum: f64) -> f64 {
    let Some(lb) = layer_width(model) else {
        return 0.0;
    };
    let thin = thin_share(model, wavenumber(model, f_hz));
    0.5 * Rates::of_model(model).bending
        * (lb / model.conductor.length_m)
        * thin
        * weight
        * sum
        * layer_decay_factor(model, omega2(f_hz))
}

/// Σ_e (h_e/ℓ_b)^p (e^{−2d₁/ℓ_b} − e^{−2d₂/ℓ_b}) over the elements within 20 ℓ_b of `x0`
/// (beyond, the energy density has decayed by e⁻⁴⁰), both sides; p the element's
/// [`Rates::order`].
fn layer_sum(mesh: &Mesh, x0: f64, lb: f64, order: i32) -> f64 {
    let reach = 20.0 * lb;
    let lo = mesh
        .x
        .partition_point(|&p| p < x0 - reach)
        .saturating_sub(1);
    let hi = mesh
        .x
        .partition_point(|&p| p <= x0 + reach)
        .min(mesh.elements());
    // e^{−2d/ℓ_b} once per node (d = |x − x0|, exactly x0 − x or x − x0 on either side, and
    // e⁰ = 1 exactly at x0), each element taking the difference of its two nodes' values
    let decay = |x: f64| (-2.0 * (x0 - x).abs() / lb).exp();
    let mut left = decay(mesh.x[lo]);
    (lo..hi)
        .map(|e| {
            let (a, b) = (mesh.x[e], mesh.x[e + 1]);
            let right = decay(b);
            let w = if b <= x0 {
                right - left
            } else if a >= x0 {
                left - right
            } else {
                (1.0 - left) + (1.0 - right)
            };
            left = right;
            ((b - a) / lb).powi(order) * w * long_element_share((b - a) / lb, order)
        })
        .sum()
}

/// The layer term of a device that pushes on the conductor with a force of amplitude
/// `force_n` (N) at `x_m` in a mode of eigenvalue `lambda` (rad²/s²) whose vector is
/// M-normalised (φᵀMφ = 1, so φᵀKφ = λ): the slope jump F/T, smoothed over ℓ_b, puts the
/// curvature F/(2Tℓ_b) e^{−d/ℓ_b} on either side, and its discretisation error relative to
/// the mode's strain energy is ½ C_B (F² ℓ_b/8T) Σ_e (h_e/ℓ_b)⁴ (e^{−2d₁/ℓ_b} − e^{−2d₂/ℓ_b})/λ.
/// Read off the computed mode, it holds where the a-priori weight cannot: an absorber at its
/// own resonance pushes far harder than its mass times the conductor's motion. `sum` is
/// that Σ for the mesh at `x_m` ([`LayerSums`] holds it for a table).
///
/// Returns (layer term, off-node term): the second is what a device costs when it shares its
/// neighbour's node (module docs), which no refinement of the mesh removes.
pub fn device_layer_error(
    model: &Model,
    mesh: &Mesh,
    x_m: f64,
    force_n: f64,
    lambda: f64,
    sum: f64,
) -> (f64, f64) {
    let t = model.conductor.tension_n;
    if !(lambda > 0.0 && t > 0.0) {
        return (0.0, 0.0);
    }
    let lb = layer_width(model).unwrap_or(0.0);
    // a device off the nodes (merged with a neighbour, or not aligned): its force sits δ
    // from the nearest node, and the element cannot follow the jump it makes in the field
    // there ([`off_node_length`])
    let (e, xi) = mesh.locate(x_m);
    let h = mesh.element_length(e);
    let delta = (xi.min(1.0 - xi) * h).max(0.0);
    let off_node = if delta > 0.0 {
        0.5 * force_n * force_n / t * off_node_length(delta, lb, h) / lambda
    } else {
        0.0
    };
    let layer = if lb > 0.0 && model.mesh.align_to_devices {
        0.5 * Rates::of_model(model).bending * force_n * force_n * lb / (8.0 * t) * sum / lambda
            * layer_decay_factor(model, lambda)
    } else {
        0.0
    };
    let finite = |v: f64| if v.is_finite() { v } else { 0.0 };
    (finite(layer), finite(off_node))
}

/// The length ℓ (m) for which F²ℓ/T bounds the energy error of a force F on a conductor of
/// tension T applied `delta` (m) from the nearest node, inside an element `h` (m) long, with
/// the layer width `lb` = √(EI/T) (m): the smaller of two bounds.
///
/// - The kink: a string's slope jumps by F/T at the force, and elements whose slope is
///   continuous at nodes miss T (F/T)² δ of energy; with bending the jump is smoothed over
///   ℓ_b, leaving δ²/(δ + ℓ_b) (the bound that holds for δ ≳ ℓ_b).
/// - The shear jump: with bending, w, w′ and w″ are continuous at the force and only w‴
///   jumps, by F/EI; the exact field beyond the force is the smooth one plus
///   g(s) = (F/T)(s − ℓ_b sinh(s/ℓ_b)), s the distance past the force, and the element can
///   carry g's continuation across the δ to the node, where it misses EI∫g″² + T∫g′² =
///   (F²/T) ℓ_b (v + ½ sinh 2v − 2 sinh v), v = δ/ℓ_b (→ δ³/3ℓ_b² as δ → 0); the mismatch
///   the continuation leaves at the node (slope Fδ²/2EI) costs at most a further 3δ/h + δh/ℓ_b²
///   of that on the neighbouring element.
///
/// Against the exact solution (tests/close_pairs.rs), 0.649 kg sharing the bench shaker's
/// node 5 mm and 1 cm away on the quintic's 28 elements prints 1.8 and 2.4 times the actual
/// error, where the kink bound alone printed 370 and 250 times.
pub fn off_node_length(delta: f64, lb: f64, h: f64) -> f64 {
    let kink = delta * delta / (delta + lb);
    if !(lb > 0.0 && delta > 0.0) {
        return kink;
    }
    let v = delta / lb;
    // the series below v = 0.1 (v³/3 + 7v⁵/60 + 31v⁷/2520 + 127v⁹/181440, next term
    // 2.6·10⁻⁵ v¹¹), where the closed form loses digits to cancellation
    let g = if v < 0.1 {
        let v2 = v * v;
        v * v2 * (1.0 / 3.0 + v2 * (7.0 / 60.0 + v2 * (31.0 / 2520.0 + v2 * 127.0 / 181_440.0)))
    } else {
        v + 0.5 * (2.0 * v).sinh() - 2.0 * v.sinh()
    };
    let jump = lb * g * (1.0 + 3.0 * delta / h + delta * h / (lb * lb));
    if jump.is_finite() {
        kink.min(jump)
    } else {
        kink
    }
}

/// The devices' layer terms `terms` ((position m, layer term, off-node term) each) added up
/// with their overlap: two devices within a few ℓ_b of each other bend the same elements,
/// and the error of the sum of their curvatures is not the sum of their errors (at one
/// point, equal forces make four times one device's error, not two). With the curvatures
/// e^{−|x − xᵢ|/ℓ_b}, the correlation of two layers d apart is ρ = (1 + d/ℓ_b) e^{−d/ℓ_b},
/// and Σᵢ εᵢ + Σ_{i≠j} ρᵢⱼ √(εᵢ εⱼ) bounds the combined term whatever the forces' signs
/// (the static ℓ_b decays slower than a mode's own layer, so ρ is if anything too large).
/// The quintic's; the cubic's calibration (2.5× the estimate, tests/random_certification.rs)
/// took its layers apart, as they were, and keeps the plain sum.
fn overlapping_layers(model: &Model, terms: &[(f64, f64, f64)]) -> f64 {
    let plain: f64 = terms.iter().map(|t| t.1).sum();
    let Some(lb) = layer_width(model) else {
        return plain;
    };
    if Rates::of_model(model).order == 4 {
        return plain;
    }
    let mut cross = 0.0;
    for (i, a) in terms.iter().enumerate() {
        for b in &terms[i + 1..] {
            let d = (a.0 - b.0).abs() / lb;
            cross += 2.0 * (1.0 + d) * (-d).exp() * (a.1 * b.1).sqrt();
        }
    }
    if cross.is_finite() {
        plain + cross
    } else {
        plain
    }
}

/// The error of a moment of amplitude `moment_nm` (N m) applied at `x_m` inside an element
/// (a Stockbridge damper's clamp off the nodes) in a mode of eigenvalue `lambda` (rad²/s²),
/// M-normalised: the moment makes the curvature jump by C/EI there, which an element's
/// linear w'' cannot follow inside it (at a node it can). The best linear fit to a unit step
/// at the fraction a of an element of length h leaves h·a(1 − a)(1 − 3a(1 − a)) of squared
/// misfit; bounding that by h·a(1 − a), the energy error EI (C/EI)² h a(1 − a) over 2λ is
/// the relative frequency error. Zero on a node and for EI = 0; no refinement removes it
/// while the damper shares a neighbour's node (module docs).
pub fn off_node_moment_error(
    model: &Model,
    mesh: &Mesh,
    x_m: f64,
    moment_nm: f64,
    lambda: f64,
) -> f64 {
    let ei = model.conductor.flexural_rigidity_nm2;
    if !(lambda > 0.0 && ei > 0.0) {
        return 0.0;
    }
    let (e, xi) = mesh.locate(x_m);
    let a = xi.clamp(0.0, 1.0);
    let v = 0.5 * moment_nm * moment_nm / ei * mesh.element_length(e) * a * (1.0 - a) / lambda;
    if v.is_finite() {
        v
    } else {
        0.0
    }
}

/// Continuous estimate of one side's layer term for exponential grading from h_b up to h:
/// (h_b/ℓ_b)^p (p ln(h/h_b) + 1), p the element's [`Rates::order`], times the prefactor of
/// [`layer_error_on_mesh`].
fn graded_side_error(hb: f64, h: f64, lb: f64, order: i32) -> f64 {
    let hb = hb.min(h);
    (hb / lb).powi(order) * (f64::from(order) * (h / hb).ln() + 1.0)
}

/// The element length h_b at the layers' sources that keeps their sum within
/// [`LAYER_SHARE`] of the tolerance at `f_hz`, for bulk length `h`.
fn layer_element_length(model: &Model, layers: &[Layer], h: f64, tol: f64, f_hz: f64) -> f64 {
    let Some(lb) = layer_width(model) else {
        return h;
    };
    let c = &model.conductor;
    let k = wavenumber(model, f_hz);
    let thin = thin_share(model, k);
    let sides: f64 = layers
        .iter()
        .map(|l| match l.device_mass_kg {
            None => l.weight,
            Some(_) => 2.0 * l.weight,
        })
        .sum();
    if sides <= 0.0 {
        return h;
    }
    let rates = Rates::of_model(model);
    let pre = 0.5
        * rates.bending
        * (lb / c.length_m)
        * thin
        * sides
        * layer_decay_factor(model, omega2(f_hz));
    let budget = LAYER_SHARE * tol / ESTIMATE_SAFETY;
    let err = |hb: f64| pre * graded_side_error(hb, h, lb, rates.order);
    if err(h) <= budget {
        return h;
    }
    // never shorter than ℓ_b/100, which already resolves a layer to (1/100)⁴/720 of its
    // energy share, nor so short that its stiffness scale exceeds the bulk element's by more
    // than [`MAX_STIFFNESS_RATIO`] (see [`shortest_element`])
    let floor = (0.01 * lb).max(shortest_element(h, c.tension_n, c.flexural_rigidity_nm2));
    if err(floor) > budget {
        return floor.min(h);
    }
    // err grows with h_b: the longest h_b within the budget (err depends on pre, h and ℓ_b)
    remembered(
        Remembered::LayerElementLength(rates.order),
        [pre, h, lb, budget, floor],
        || bisect_log(floor, h, |hb| err(hb) > budget).0,
    )
}

/// The mesh of `model` with `elements` elements' bulk length, graded into the boundary layers
/// for the tolerance `tol` at `f_hz` (`grade` false: no grading), with every breakpoint that
/// is not too close to another node on a node.
fn build(model: &Model, elements: usize, tol: f64, f_hz: f64, grade: bool) -> (Mesh, Vec<Layer>) {
    let length = model.conductor.length_m;
    let h = length / elements.max(1) as f64;
    let layers = if grade {
        layers(model, f_hz)
    } else {
        Vec::new()
    };
    let field = match layer_width(model) {
        Some(lb) if !layers.is_empty() => SizeField {
            h_m: h,
            h_layer_m: layer_element_length(model, &layers, h, tol, f_hz),
            layer_width_m: lb,
            order: Rates::of_model(model).order,
            layers: layers.clone(),
        },
        _ => SizeField::uniform(h),
    };
    let cuts = required_nodes(model, &field);
    (Mesh::between(&cuts, field.sizer()), layers)
}

/// The bulk element count, more than `elements` (the count `mesh` was built with), at which
/// the automatic mesh gives its own node to enough of the attachments that share a
/// neighbour's node on `mesh` ([`required_nodes`]) for the off-node term of the rest to be
/// within [`OFF_NODE_SHARE`] of the tolerance `tol` at `f_hz` (Hz); `elements` when it
/// already is.
///
/// The term is bounded before any mode is known: an attachment's force on the conductor in
/// a mode of eigenvalue λ is λ (m_d w + m_a y) (its in-span mass m_d at the conductor's w, its
/// absorber m_a at y), and the mode's M-normalisation gives m_d w² + m_a y² ≤ 1, so
/// F²/λ ≤ (m_d + m_a) λ, largest at the design frequency. An attachment sharing a support's
/// node is left there: the mode hardly moves so near a support, which the bound cannot see.
/// Separating the devices costs elements only where a merge would cost accuracy: a bulk
/// length h whose [`shortest_element`] is the devices' gap, so every element keeps its
/// stiffness scale within [`MAX_STIFFNESS_RATIO`] of the bulk element's. Terms below
/// [`OFF_NODE_FLOOR`] are not worth it, nor is a count above [`MAX_SEPARATION_FACTOR`]
/// times `elements`.
fn separating_elements(model: &Model, mesh: &Mesh, elements: usize, tol: f64, f_hz: f64) -> usize {
    if !model.mesh.align_to_devices || elements >= MAX_ELEMENTS {
        return elements;
    }
    let c = &model.conductor;
    let lb = layer_width(model).unwrap_or(0.0);
    let lambda = omega2(f_hz);
    // (term, gap) of each attachment off the nodes
    let mut merged: Vec<(f64, f64)> = model
        .attachments
        .iter()
        .filter_map(|a| {
            let mass = a.mass_kg + a.absorber.as_ref().map_or(0.0, |b| b.mass_kg);
            let (e, xi) = mesh.locate(a.position_m);
            let h = mesh.element_length(e);
            let delta = xi.min(1.0 - xi) * h;
            let node = if xi < 0.5 { e } else { e + 1 };
            if delta.is_nan() || delta <= 0.0 || node == 0 || node == mesh.elements() {
                return None;
            }
            let term = 0.5 * mass * lambda / c.tension_n * off_node_length(delta, lb, h);
            term.is_finite().then_some((term, delta))
        })
        .collect();
    let budget = (OFF_NODE_SHARE * tol / ESTIMATE_SAFETY).max(OFF_NODE_FLOOR);
    let mut total: f64 = merged.iter().map(|m| m.0).sum();
    if total <= budget {
        return elements;
    }
    // the widest gaps cost the most and need the least refinement: separate them first
    merged.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut gap = f64::INFINITY;
    for (term, delta) in merged {
        if total <= budget {
            break;
        }
        total -= term;
        gap = delta;
    }
    // shortest_element(h) is close to proportional to h: step the count up to the gap
    let (length, t, ei) = (c.length_m, c.tension_n, c.flexural_rigidity_nm2);
    let shortest = |n: usize| shortest_element((length / n as f64).min(length), t, ei);
    let most = elements
        .saturating_mul(MAX_SEPARATION_FACTOR)
        .min(MAX_ELEMENTS);
    let mut n = elements;
    for _ in 0..64 {
        let s = shortest(n);
        if s <= gap {
            return n;
        }
        if n >= most {
            break;
        }
        let next = (n as f64 * s / gap).ceil();
        n = if next.is_finite() && next > n as f64 {
            (next as usize).min(most)
        } else {
            n + 1
        };
    }
    // too fine to be worth it: the merge stays, and the estimate says what it costs
    elements
}

/// A mesh of `model` of about `elements` equal elements, a node at every device and force
/// that is not too close to another (no grading): what `[mesh] elements` asks for.
pub fn fixed(model: &Model, elements: usize) -> Mesh {
    build(model, elements, model.mesh.tolerance, 0.0, false).0
}

/// A mesh of `model` with `elements` elements' bulk length, graded into the boundary layers
/// of clamps and devices for the model's tolerance at `f_hz` (Hz), as [`choose`] builds it.
pub fn graded(model: &Model, elements: usize, f_hz: f64) -> Mesh {
    build(
        model,
        elements,
        model.mesh.tolerance,
        f_hz.max(frequency_floor_hz(model)),
        true,
    )
    .0
}

/// The lowest design frequency (Hz) a mesh is chosen for: 10⁻⁹ of the bare span's
/// fundamental, so that a job asking for 0 Hz still sees a wavelength, in any units.
pub fn frequency_floor_hz(model: &Model) -> f64 {
    let c = &model.conductor;
    let f1 = crate::analytic::pinned_beam_frequency_hz(
        1,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    );
    (1e-9 * f1).max(f64::MIN_POSITIVE)
}

/// Chooses the mesh for a job whose highest frequency of interest is `f_max_hz`.
pub fn choose(model: &Model, f_max_hz: f64) -> MeshChoice {
    let c = &model.conductor;
    let length = c.length_m;
    let f_design = f_max_hz.max(frequency_floor_hz(model));
    let mut capped = false;
    let elements = match model.mesh.elements {
        Some(n) => n,
        None => {
            let k = wavenumber(model, f_design);
            let budget = (1.0 - LAYER_SHARE) * model.mesh.tolerance / ESTIMATE_SAFETY;
            // ε grows monotonically with h: bisect on the element count
            let err = |n: usize| bulk_error(model, k, length / n as f64);
            // the quintic's model is measured up to kh = QUINTIC_MAX_KH
            let kh_max = match element_of(model) {
                Kind::Cubic => f64::INFINITY,
                Kind::Quintic => QUINTIC_MAX_KH,
            };
            // (an error that is not ≤ the budget, NaN included, asks for more elements)
            let coarse = |n: usize| {
                let e = err(n);
                e.is_nan() || e > budget || k * length / n as f64 > kh_max
            };
            let (mut lo, mut hi) = (MIN_ELEMENTS, MIN_ELEMENTS);
            while coarse(hi) && hi < MAX_ELEMENTS {
                lo = hi;
                hi = (hi * 2).min(MAX_ELEMENTS);
            }
            while hi - lo > 1 {
                let mid = (lo + hi) / 2;
                if coarse(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            capped = coarse(hi);
            hi
        }
    };
    let automatic = model.mesh.elements.is_none();
    let tol = model.mesh.tolerance;
    let (mut mesh, mut layers) = build(model, elements, tol, f_design, automatic);
    if automatic {
        // a device sharing a neighbour's node whose cost would exceed its share: a finer
        // bulk lets it have its own (rarely more than one pass)
        let mut n = elements;
        for _ in 0..4 {
            let more = separating_elements(model, &mesh, n, tol, f_design);
            if more <= n {
                break;
            }
            n = more;
            (mesh, layers) = build(model, n, tol, f_design, true);
        }
    }
    // the estimate of a fixed mesh still counts the clamps' and devices' layers
    let layers = if automatic {
        layers
    } else {
        self::layers(model, f_design)
    };
    MeshChoice {
        mesh,
        design_frequency_hz: f_max_hz,
        fixed_by_model: !automatic,
        tolerance: model.mesh.tolerance,
        capped,
        layers,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two devices' layer terms add with the correlation of their curvatures: coherently at
    /// one point ((√ε₁ + √ε₂)²), apart far away, and in between as ∫ e^{−|x|} e^{−|x−d|} dx /
    /// ∫ e^{−2|x|} dx computed here by the midpoint rule; the cubic keeps the plain sum.
    #[test]
    fn overlapping_device_layers_add_with_their_correlation() {
        let text = |element: &str| {
            format!(
                "[conductor]\nlength = 10\nmass_per_length = 1\ntension = 100\n\
                 flexural_rigidity = 1\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n\
                 [mesh]\nelement = \"{element}\"\n"
            )
        };
        let quintic = Model::from_toml_str(&text("quintic"), "q").unwrap();
        let cubic = Model::from_toml_str(&text("cubic"), "c").unwrap();
        let lb = 0.1; // √(EI/T)
        let (e1, e2): (f64, f64) = (4.0e-9, 1.0e-9);
        let at = |d: f64| [(3.0, e1, 0.0), (3.0 + d, e2, 0.0)];
        let coherent = (e1.sqrt() + e2.sqrt()).powi(2);
        assert!((overlapping_layers(&quintic, &at(0.0)) / coherent - 1.0).abs() < 1e-14);
        assert!((overlapping_layers(&quintic, &at(60.0 * lb)) / (e1 + e2) - 1.0).abs() < 1e-14);
        assert_eq!(overlapping_layers(&cubic, &at(0.0)), e1 + e2);
        for d in [0.3, 1.0, 2.5] {
            let n = 400_000;
            let (lo, hi) = (-30.0, 30.0 + d);
            let dx = (hi - lo) / n as f64;
            let (mut cross, mut own) = (0.0, 0.0);
            for i in 0..n {
                let x = lo + (i as f64 + 0.5) * dx;
                cross += (-(x.abs()) - (x - d).abs()).exp() * dx;
                own += (-2.0 * x.abs()).exp() * dx;
            }
            let want = e1 + e2 + 2.0 * cross / own * (e1 * e2).sqrt();
            let got = overlapping_layers(&quintic, &at(d * lb));
            assert!(
                (got / want - 1.0).abs() < 1e-8,
                "d = {d} ℓ_b: {got:e}, {want:e}"
            );
        }
    }

    #[test]
    fn breakpoints_become_nodes_and_pieces_stay_uniform() {
        let m = Mesh::with_breakpoints(10.0, &[2.5, 2.5, 7.0], 20);
        assert!(m.x.contains(&2.5) && m.x.contains(&7.0));
        assert_eq!(m.x[0], 0.0);
        assert_eq!(m.length(), 10.0);
        assert!(m.x.windows(2).all(|w| w[1] > w[0]));
        assert_eq!(m.elements(), 20);
    }

    #[test]
    fn locate_finds_the_element_and_local_coordinate() {
        let m = Mesh::uniform(4.0, 4);
        assert_eq!(m.locate(0.0), (0, 0.0));
        assert_eq!(m.locate(1.0), (1, 0.0));
        let (e, xi) = m.locate(2.25);
        assert_eq!(e, 2);
        assert!((xi - 0.25).abs() < 1e-15);
        assert_eq!(m.locate(4.0), (3, 1.0));
    }

    #[test]
    fn a_graded_field_grows_smoothly_and_reaches_the_bulk_length() {
        let field = SizeField {
            h_m: 0.1,
            h_layer_m: 0.001,
            layer_width_m: 0.05,
            order: 4,
            layers: vec![Layer {
                x_m: 0.0,
                weight: 1.0,
                device_mass_kg: None,
            }],
        };
        let m = Mesh::between(&[0.0, 10.0], |x| field.size_at(x));
        let h: Vec<f64> = (0..m.elements()).map(|e| m.element_length(e)).collect();
        assert!((h[0] / 0.001 - 1.0).abs() < 0.25, "first element {}", h[0]);
        let ratios: Vec<f64> = h.windows(2).map(|w| w[1] / w[0]).collect();
        assert!(
            ratios
                .iter()
                .all(|r| *r < GRADING_RATIO * 1.05 && *r > 1.0 / 1.05),
            "{ratios:?}"
        );
        assert!((h.last().unwrap() / 0.1 - 1.0).abs() < 0.02);
    }

    #[test]
    fn remembered_bisections_are_the_computed_ones() {
        // more distinct arguments than are kept, asked twice in two orders: every answer is
        // the bisection's own, bit for bit
        let hs: Vec<f64> = (0..2 * REMEMBERED)
            .map(|i| 1e-3 * (1.0 + i as f64))
            .collect();
        for h in hs.iter().chain(hs.iter().rev()).chain(&hs) {
            let want = shortest_element_bisected(*h, 872.0, 149.857);
            assert_eq!(
                shortest_element(*h, 872.0, 149.857).to_bits(),
                want.to_bits()
            );
        }
        // the same arguments under another name are not the same result
        let a = remembered(Remembered::LayerElementLength(4), [1.0; 5], || 2.0);
        let b = remembered(Remembered::ShortestElement, [1.0; 5], || 3.0);
        assert_eq!((a, b), (2.0, 3.0));
        assert_eq!(
            remembered(Remembered::LayerElementLength(4), [1.0; 5], || 4.0),
            2.0
        );
    }

    #[test]
    fn the_shortest_element_has_the_stiffness_ratio_asked() {
        let (t, ei) = (872.0, 149.857);
        for h in [1e-3, 0.02, 0.4, 5.0] {
            let s = |h: f64| 12.0 * ei / h.powi(3) + 1.2 * t / h;
            let d = shortest_element(h, t, ei);
            assert!(((s(d) / s(h)) / MAX_STIFFNESS_RATIO - 1.0).abs() < 1e-9);
        }
        // a string's elements may be far shorter than a beam's
        assert!(shortest_element(0.02, 872.0, 0.0) < 1e-2 * shortest_element(0.02, 872.0, 150.0));
    }
}

#[cfg(test)]
mod bloch {
    //! The discrete dispersion of an element on an infinite periodic mesh: the exact
    //! relative frequency error of a wave, which the error model's bulk constants must bound.
    use crate::element::Kind;

    use crate::dense_test::solve;

    /// The relative frequency error ω_h/ω − 1 of the lowest branch at wavenumber `kh` (h = 1,
    /// m = 1) for bending rigidity `ei` and tension `t`: the cell's unknowns are the node's
    /// (w, θ) and the element's bubbles, the right node's (w, θ) the left's times e^{ikh};
    /// the Hermitian 4×4 (2×2 cubic) pencil is written as its real double and its lowest
    /// eigenvalue found by inverse iteration (the next branch is the folded one, far above
    /// for kh ≤ 3) with a Rayleigh quotient.
    pub fn relative_error(kind: Kind, kh: f64, ei: f64, t: f64) -> f64 {
        let (k6, m6) = (kind.stiffness(1.0, ei, t), kind.mass(1.0, 1.0));
        let cell = 2 + kind.interior();
        // local a = Σ_c T[a][c] z_c with complex T: local (w1, θ1, w2, θ2, b1, b2)
        let (c, s) = (kh.cos(), kh.sin());
        let tmap = |a: usize| -> (usize, f64, f64) {
            match a {
                0 => (0, 1.0, 0.0),
                1 => (1, 1.0, 0.0),
                2 => (0, c, s),
                3 => (1, c, s),
                _ => (a - 2, 1.0, 0.0),
            }
        };
        let locals: Vec<usize> = (0..4).chain(4..4 + kind.interior()).collect();
        // Tᴴ A T as (re, im), then its real double [[re, −im], [im, re]]
        let reduce = |a6: &crate::element::Matrix6| -> Vec<Vec<f64>> {
            let (mut re, mut im) = (vec![vec![0.0; cell]; cell], vec![vec![0.0; cell]; cell]);
            for &a in &locals {
                for &b in &locals {
                    let (i, ar, ai) = tmap(a);
                    let (j, br, bi) = tmap(b);
                    // conj(Tai) A_ab Tbj
                    let (pr, pi) = (ar * br + ai * bi, ar * bi - ai * br);
                    re[i][j] += a6[a][b] * pr;
                    im[i][j] += a6[a][b] * pi;
                }
            }
            let n = 2 * cell;
            let mut out = vec![vec![0.0; n]; n];
            for i in 0..cell {
                for j in 0..cell {
                    out[i][j] = re[i][j];
                    out[i + cell][j + cell] = re[i][j];
                    out[i][j + cell] = -im[i][j];
                    out[i + cell][j] = im[i][j];
                }
            }
            out
        };
        let (kr, mr) = (reduce(&k6), reduce(&m6));
        let n = 2 * cell;
        let mul = |a: &Vec<Vec<f64>>, x: &[f64]| -> Vec<f64> {
            a.iter()
                .map(|r| r.iter().zip(x).map(|(p, q)| p * q).sum())
                .collect()
        };
        let dot = |x: &[f64], y: &[f64]| -> f64 { x.iter().zip(y).map(|(p, q)| p * q).sum() };
        // start from the exact wave's nodal values, w = 1, θ = ik (cos part and sin part)
        let mut x = vec![0.0; n];
        x[0] = 1.0;
        x[cell + 1] = kh;
        for _ in 0..200 {
            let y = solve(kr.clone(), mul(&mr, &x));
            let norm = dot(&y, &mul(&mr, &y)).sqrt();
            x = y.iter().map(|v| v / norm).collect();
        }
        let lambda = dot(&x, &mul(&kr, &x)) / dot(&x, &mul(&mr, &x));
        let exact = ei * kh.powi(4) + t * kh * kh;
        (lambda / exact).sqrt() - 1.0
    }

    /// The cubic's constants are the Bloch limits (½·C_B → 6.94·10⁻⁴, ½·C_S → 1.65·10⁻⁵):
    /// the method reproduces what the cubic's model was calibrated on.
    #[test]
    fn the_bloch_analysis_reproduces_the_cubic_constants() {
        let kh = 0.3;
        let b = relative_error(Kind::Cubic, kh, 1.0, 0.0) / kh.powi(4);
        let t = relative_error(Kind::Cubic, kh, 0.0, 1.0) / kh.powi(6);
        assert!(
            (b / (0.5 * super::ERROR_CONSTANT_BENDING) - 1.0).abs() < 0.005,
            "{b}"
        );
        assert!(
            (t / (0.5 * super::ERROR_CONSTANT_TENSION) - 1.0).abs() < 0.04,
            "{t}"
        );
    }

    /// The quintic's model bounds its dispersion for every mix of bending and tension up to
    /// kh = 2.5 (the automatic mesh stops at [`super::QUINTIC_MAX_KH`] = 2), and is tight as
    /// kh → 0: within 2 % (bending) and 6 % (tension, still converging to its limit) at
    /// kh = 0.5. Near EI k²/T = 0.01 the two terms leave out a cross term: there the model
    /// is 0.93 % short at kh = 0.5 (and a bound again from kh = 1), which the printed
    /// estimate's [`super::ESTIMATE_SAFETY`] of 1.25 covers. In pure tension the dispersion
    /// falls to 0.62 of the model at kh = 1.75, which with the safety factor puts the
    /// printed estimate of a tension-dominated span meshed near the kh limit at about twice
    /// its error (2.09 on Drake's lowest 12 modes, tests/placement.rs).
    #[test]
    fn the_quintic_error_model_bounds_its_bloch_dispersion() {
        // EI k²/T from pure tension to pure bending (k = kh for h = 1)
        let mixes = [
            (0.0, 1.0),
            (0.01, 1.0),
            (0.03, 1.0),
            (0.1, 1.0),
            (0.3, 1.0),
            (1.0, 1.0),
            (10.0, 1.0),
            (1.0, 0.0),
        ];
        let mut kh = 0.5;
        while kh <= 2.5 + 1e-12 {
            for (ratio, t) in mixes {
                // EI k² = ratio · T (or EI = 1 for pure bending)
                let ei = if t == 0.0 { 1.0 } else { ratio * t / (kh * kh) };
                let actual = relative_error(Kind::Quintic, kh, ei, t);
                let model = super::estimated_relative_error_of(Kind::Quintic, kh, 1.0, t, ei);
                // the cross term near EI k²/T = 0.01 (doc above): at most 1 %
                let short = if ratio > 0.0 && ratio < 0.05 {
                    1.01
                } else {
                    1.0
                };
                assert!(
                    actual > 0.0 && actual <= short * model,
                    "kh {kh}, EI {ei}, T {t}: actual {actual:e} > model {model:e}"
                );
                if kh == 0.5 && (t == 0.0 || ratio == 0.0) {
                    let slack = if t == 0.0 { 1.02 } else { 1.06 };
                    assert!(
                        model <= slack * actual,
                        "kh 0.5, EI {ei}: {model:e} vs {actual:e}"
                    );
                }
            }
            kh += 0.125;
        }
    }

    /// The long-element share bounds the best cubic fit's error of e^{−d} over [0, t]
    /// relative to the limit C t⁸ ∫₀ᵗ e^{−2d} (C = 1/25 401 600), and tends to 1 as t → 0.
    #[test]
    fn the_long_element_share_bounds_the_exact_fit_of_an_exponential() {
        for t in [0.5, 0.75, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0] {
            // ∫ f² − Σ_k (2k+1)/t (∫ f P_k)² on [0, t], 32 pieces of five-point Gauss each
            let (mut ff, mut c) = (0.0, [0.0f64; 4]);
            for piece in 0..32 {
                for (x, w) in crate::element::gauss5() {
                    let d = t * (piece as f64 + x) / 32.0;
                    let (f, wt, y) = ((-d).exp(), w * t / 32.0, 2.0 * d / t - 1.0);
                    let p = [
                        1.0,
                        y,
                        0.5 * (3.0 * y * y - 1.0),
                        0.5 * (5.0 * y * y * y - 3.0 * y),
                    ];
                    ff += wt * f * f;
                    for k in 0..4 {
                        c[k] += wt * f * p[k];
                    }
                }
            }
            let fit: f64 = (0..4).map(|k| (2 * k + 1) as f64 / t * c[k] * c[k]).sum();
            let limit =
                super::QUINTIC_ERROR_CONSTANT_BENDING * t.powi(8) * 0.5 * (1.0 - (-2.0 * t).exp());
            let share = (ff - fit) / limit;
            let bound = super::long_element_share(t, 8);
            assert!(share <= bound && share > 0.0, "t {t}: {share} > {bound}");
            if t <= 1.0 {
                assert!(bound - share < 0.02, "t {t}: {share} vs {bound}");
            }
        }
    }
}
