//! Node positions along the span, and the choice of how many elements a job needs.
//!
//! The span [0, L] is cut at the *breakpoints* (attachment and force positions, unless
//! `align_to_devices = false`), and each piece is divided uniformly so that no element is
//! longer than the target length h. Devices on nodes keep the slope jump they cause
//! between elements, where the C¹ Hermite basis can follow it.
//!
//! The target h comes from an a-priori error model of the Hermite element, calibrated
//! against exact solutions in the tests: for a wave of wavenumber k on elements of length h
//! the relative frequency error is
//!
//! ```text
//! ε(k, h) ≈ ½ · (EI k⁴ · C_B (kh)⁴ + T k² · C_S (kh)⁶) / (EI k⁴ + T k²)
//! ```
//!
//! (bending converges as h⁴, tension as h⁶; C_B = 1/720 and C_S = 1/30240 are the limits
//! measured as kh → 0, and the estimate is conservative for larger kh). The mesh is refined
//! until ε at the highest frequency of interest is below the model's tolerance.
//!
//! A clamped end of a taut conductor has a bending boundary layer of width ℓ_b = √(EI/T),
//! much shorter than a wavelength on a real line, and so has each side of a device (the
//! slope jumps under a point mass or absorber spring). It holds a share ℓ_b/L of the strain
//! energy, so elements of length h_b there add ≈ ½ C_B (h_b/ℓ_b)⁴ ℓ_b/L to ε. The automatic
//! mesh grades geometrically (ratio [`GRADING_RATIO`]) from h_b at the clamp up to h, with h_b
//! chosen to keep that term below the tolerance too.

use crate::analytic;
use crate::model::Model;

/// Constant of the bending part of the error model (calibrated, see the tests).
pub const ERROR_CONSTANT_BENDING: f64 = 1.0 / 720.0;
/// Constant of the tension part of the error model (calibrated, see the tests).
pub const ERROR_CONSTANT_TENSION: f64 = 1.0 / 30240.0;
/// Growth ratio of consecutive element lengths in a graded boundary-layer zone.
pub const GRADING_RATIO: f64 = 1.5;
/// Factor on the boundary-layer element length from the energy-share estimate, calibrated
/// on clamped spans with L√(T/EI) up to 300 against the exact roots (tests/modal.rs).
pub const BOUNDARY_LAYER_SAFETY: f64 = 0.5;
/// Fewest elements the automatic choice uses.
pub const MIN_ELEMENTS: usize = 8;
/// Most elements the automatic choice uses (beyond this round-off outgrows the gain); a job
/// that would need more fails with [`MeshChoice::require_resolved`]'s message.
pub const MAX_ELEMENTS: usize = 200_000;

/// Estimated relative frequency error of a wave of wavenumber `k` (rad/m) on elements of
/// length `h` (m), tension `t` (N), bending rigidity `ei` (N m²).
pub fn estimated_relative_error(k: f64, h: f64, t: f64, ei: f64) -> f64 {
    let kh = k * h;
    let bend = ei * k.powi(4);
    let tens = t * k * k;
    let total = bend + tens;
    if total <= 0.0 {
        return 0.0;
    }
    0.5 * (bend * ERROR_CONSTANT_BENDING * kh.powi(4) + tens * ERROR_CONSTANT_TENSION * kh.powi(6))
        / total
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
    /// between breakpoints is divided uniformly and gets at least one element.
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
        let mut x = vec![0.0];
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let pieces = ((b - a) / h).round().max(1.0) as usize;
            for p in 1..pieces {
                x.push(a + (b - a) * p as f64 / pieces as f64);
            }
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
}

impl MeshChoice {
    /// An error when the automatic mesh could not reach its tolerance within
    /// [`MAX_ELEMENTS`] (a span far longer, or frequencies far higher, than the engine is
    /// sized for): the caller fails instead of quietly solving on a mesh too coarse.
    pub fn require_resolved(&self, model: &Model) -> Result<(), crate::error::SolveError> {
        if !self.capped {
            return Ok(());
        }
        let c = &model.conductor;
        let f = self.design_frequency_hz;
        let k = analytic::wavenumber(
            f,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        );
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

    /// Estimated relative frequency error of a mode at `f_hz` on this mesh.
    pub fn estimated_error_at(&self, model: &Model, f_hz: f64) -> f64 {
        let c = &model.conductor;
        let k = analytic::wavenumber(
            f_hz,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        );
        estimated_relative_error(
            k,
            self.mesh.max_element_length(),
            c.tension_n,
            c.flexural_rigidity_nm2,
        )
    }
}

/// Positions the mesh puts nodes at: every attachment and force (when aligning).
pub fn breakpoints(model: &Model) -> Vec<f64> {
    if !model.mesh.align_to_devices {
        return Vec::new();
    }
    model
        .attachments
        .iter()
        .map(|a| a.position_m)
        .chain(model.forces.iter().map(|f| f.position_m))
        .collect()
}

/// Extra node positions grading the mesh into the boundary layer at each clamped end and
/// on both sides of every device (when devices sit on nodes),
/// for a uniform element length `h` (m) and relative frequency tolerance `tol`.
pub fn boundary_layer_points(model: &Model, h: f64, tol: f64) -> Vec<f64> {
    let c = &model.conductor;
    if c.flexural_rigidity_nm2 <= 0.0 || c.tension_n <= 0.0 {
        return Vec::new();
    }
    let lb = (c.flexural_rigidity_nm2 / c.tension_n).sqrt();
    let length = c.length_m;
    let hb = BOUNDARY_LAYER_SAFETY
        * lb
        * (2.0 * tol * length / (lb * ERROR_CONSTANT_BENDING))
            .powf(0.25)
            .min(1.0);
    if hb >= h {
        return Vec::new();
    }
    let mut offsets = Vec::new();
    let (mut x, mut s) = (0.0, hb);
    while s < h && x + s < 0.5 * length {
        x += s;
        offsets.push(x);
        s *= GRADING_RATIO;
    }
    let mut points = Vec::new();
    if model.left == crate::model::Support::Clamped {
        points.extend(offsets.iter().copied());
    }
    if model.right == crate::model::Support::Clamped {
        points.extend(offsets.iter().map(|d| length - d));
    }
    // a device bends the conductor sharply over the same length on either side of it
    if model.mesh.align_to_devices {
        for a in &model.attachments {
            for d in &offsets {
                points.extend(
                    [a.position_m - d, a.position_m + d]
                        .into_iter()
                        .filter(|x| *x > 0.0 && *x < length),
                );
            }
        }
    }
    points
}

/// Chooses the mesh for a job whose highest frequency of interest is `f_max_hz`.
pub fn choose(model: &Model, f_max_hz: f64) -> MeshChoice {
    let c = &model.conductor;
    let length = c.length_m;
    let mut capped = false;
    let elements = match model.mesh.elements {
        Some(n) => n,
        None => {
            let k = analytic::wavenumber(
                f_max_hz.max(1e-9),
                c.tension_n,
                c.flexural_rigidity_nm2,
                c.mass_per_length_kg_m,
            );
            // ε grows monotonically with h: bisect on the element count
            let err = |n: usize| {
                estimated_relative_error(k, length / n as f64, c.tension_n, c.flexural_rigidity_nm2)
            };
            // (an error that is not ≤ the tolerance, NaN included, asks for more elements)
            let coarse = |n: usize| {
                let e = err(n);
                e.is_nan() || e > model.mesh.tolerance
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
    let mut cuts = breakpoints(model);
    if model.mesh.elements.is_none() {
        cuts.extend(boundary_layer_points(
            model,
            length / elements as f64,
            model.mesh.tolerance,
        ));
    }
    MeshChoice {
        mesh: Mesh::with_breakpoints(length, &cuts, elements),
        design_frequency_hz: f_max_hz,
        fixed_by_model: model.mesh.elements.is_some(),
        tolerance: model.mesh.tolerance,
        capped,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
