//! The sagging-conductor element: axial and transverse motion of a tensioned, slightly
//! stiff cable in its vertical plane, geometrically exact in stretch and in bending.
//!
//! ## Kinematics
//!
//! The reference configuration is the straight chord between the supports, X ∈ [0, L]
//! (m). A material point X moves to r(X) = (X + u(X), w(X)): u is the horizontal
//! displacement (m), w the vertical one (m, positive downwards in the sagged state). Each
//! node carries (u, w, θ = dw/dX). In an element of reference length h, w is the Hermite
//! cubic of [`crate::element`] and u is quadratic: the linear interpolant of the nodal u plus
//! an internal *bubble* 4ξ(1 − ξ)·α with amplitude α (m), which belongs to the element
//! alone and is condensed out (below), so the element still connects through six unknowns.
//! With a = 1 + u', b = w' (′ = d/dX):
//!
//! ```text
//! stretch        s = |r'| = √(a² + b²)                (current length per reference length)
//! turning rate   χ = dφ/dX = (a b' − b a')/s² = b'/a − b s'/(a s)
//! ```
//!
//! with φ the slope angle of the deformed curve; the second form follows from
//! s s' = a a' + b b'. The element takes χ = b'/a: the last term is the stretch gradient
//! times the slope, of relative size (N/EA)·b² (≤ 10⁻⁷ at 5 % sag on a conductor at 20 %
//! of its strength), and leaving it out keeps u'' out of the bending energy. That matters:
//! u is only continuous across nodes, its u'' misses the jumps of u' there, and an element
//! bending energy in u'' drives the bubble with a force of order EI b χ/h that does not
//! vanish with h (the frequencies then diverge as h⁻²). What b'/a keeps is the part a
//! small-rotation w'' (or a w''/s³, the curvature with u'' dropped) gets wrong by a factor
//! 1 + b²/a²: at 5 % sag that made the bending share of the sag wrong by ≈ 0.5 %, whatever
//! the mesh.
//!
//! ## Energy
//!
//! The conductor's unstretched length per reference length is ρ (the *stretch ratio*,
//! uniform along the span). The membrane strain is the stretch projected (in L²) onto the
//! linear functions of the element, ε̄(ξ) = (s₀ + s₁P₁(ξ))/ρ − 1 with P₁ = 2ξ − 1 and
//! s₀ = ∫s dξ, s₁ = 3∫s P₁ dξ; the axial force is N = EA ε̄ (N), linear in each element.
//! The bending moment is EI₀ dφ/dS with S the unstretched arc length (dS = ρ dX). The strain
//! energy of the element is
//!
//! ```text
//! U_e = ½ EA ρ h (ε₀² + ε₁²/3)  +  ½ (EI₀/ρ) h ∫ χ² dξ,     ε₀ = s₀/ρ − 1, ε₁ = s₁/ρ
//! ```
//!
//! integrated by four-point Gauss–Legendre quadrature. Its gradient f and Hessian K in the
//! seven unknowns z = (u₁, w₁, θ₁, u₂, w₂, θ₂, α) are exact (checked by Taylor tests):
//!
//! ```text
//! f = EA h (ε₀∇s₀ + ε₁∇s₁/3) + (EI₀/ρ) h Σ_g w_g χ ∇χ
//! K = (EA h/ρ)(∇s₀∇s₀ᵀ + ∇s₁∇s₁ᵀ/3) + h Σ_g w_g N(ξ_g) Bᵀn nᵀB/s + (EI₀/ρ) h Σ_g w_g Jᵀ(∇χ∇χᵀ + χ∇²χ)J
//! ```
//!
//! with n = (−b, a)/s the unit normal, B = ∂(a, b)/∂z and J = ∂(a, b, a', b')/∂z (constant
//! matrices of the element).
//!
//! ## The bubble, condensed
//!
//! No load acts on α, so at equilibrium ∂U/∂α = 0: [`evaluate`] solves that scalar
//! equation by Newton for the given nodal values and returns the condensed element
//! Ũ(q) = U(q, α*(q)), whose gradient is f_q and whose Hessian is the Schur complement
//! K_qq − K_qα K_αq/K_αα. Ũ is a function of the nodal values alone, so the global Newton
//! solve and its tangent stay exact, and the numbering and band are those of six unknowns.
//!
//! ## Why this strain measure
//!
//! *Exact stretch rather than von Kármán.* ε = u' + ½w'² is accurate to O(w'²) relative,
//! and a 5 % sag has slopes up to 0.2 at the supports; the exact stretch makes the cable
//! part reproduce the elastic catenary itself (tests/statics.rs).
//!
//! *A linear membrane strain.* With quadratic u and cubic w, the pointwise stretch varies
//! inside an element in a way no nodal u can cancel; with EA/T ≈ 10⁴ to 10⁷ that spurious
//! stretching would stiffen every bending of the sagged curve (membrane locking). The
//! projection onto linear functions imposes two conditions per element, which the chord's
//! stretch and the bubble can always meet: no locking. A constant strain per element (one
//! condition) would also be free of locking, but the axial force of a sagging conductor
//! varies as H/cos φ, and a piecewise-constant N follows it only to O(h), which makes
//! frequencies converge as h²; the linear N is O(h²) and they converge as h⁴.
//!
//! ## Quadrature
//!
//! Four Gauss points integrate polynomials of degree ≤ 7 exactly. On a straight chord
//! every integrand is a polynomial of degree ≤ 4, so the element reduces exactly to the
//! taut Hermite element with tension N plus a linear bar (the bubble decouples); about a
//! sagged state they are polynomials times smooth functions of the slope, which changes by
//! only χh (≲ 10⁻³) across an element, so the rule is exact to far below the
//! discretisation error.
//!
//! ## Mass
//!
//! Mass per reference length μ (kg/m): the consistent mass of the element's own fields,
//! Hermite w and quadratic u with the bubble ([`Linearisation::mass_with_bubble`]). The
//! dynamic system keeps the bubble as an unknown of each element (see
//! [`crate::fe::dofs::number`]) with the uncondensed tangent [`Linearisation::tangent`]:
//! condensed statically (Guyan, [`Linearisation::mass`]), the bubble stays at rest in
//! longitudinal waves, which then see the linear bar's consistent mass and a frequency error
//! (kh)²/24 for the axial wavenumber k = ω√(μ/EA): 4·10⁻⁷ on the lowest longitudinal mode of
//! a 300 m Drake span on 1000 elements, against 3·10⁻¹¹ with the bubble as an unknown. A
//! lumped–consistent average of the bar mass, the classical cure on straight bars, puts an
//! O((h/L)²(8d/L)²) error on every stretching transverse mode instead (measured: 1.6·10⁻⁷ on
//! the same span's 7.68 Hz in-plane mode).
//! [`mass`] is the straight-chord case.
//!
//! [`quintic`] is the same element on a quintic w and a quartic u, with a cubic membrane
//! strain.
//!
//! Local order of the element's unknowns: (u₁, w₁, θ₁, u₂, w₂, θ₂).

use crate::element;

pub mod quintic;

/// A vector over the element's unknowns (u₁, w₁, θ₁, u₂, w₂, θ₂).
pub type Vector6 = [f64; 6];
/// A 6×6 element matrix in the local order (u₁, w₁, θ₁, u₂, w₂, θ₂).
pub type Matrix6 = [[f64; 6]; 6];
/// The element's unknowns with the bubble: (u₁, w₁, θ₁, u₂, w₂, θ₂, α).
pub type Vector7 = [f64; 7];
/// A 7×7 element matrix in the local order (u₁, w₁, θ₁, u₂, w₂, θ₂, α).
pub type Matrix7 = [[f64; 7]; 7];
/// Position of the bubble amplitude α in a [`Vector7`].
pub const BUBBLE: usize = 6;

/// Local positions of the transverse unknowns (w₁, θ₁, w₂, θ₂) in the element vector, in
/// the order of [`element::shape`].
pub const TRANSVERSE: [usize; 4] = [1, 2, 4, 5];
/// Local positions of the axial unknowns (u₁, u₂).
pub const AXIAL: [usize; 2] = [0, 3];

/// Four-point Gauss–Legendre rule on [0, 1]: (ξ, weight), weights summing to 1.
pub fn gauss4() -> [(f64, f64); 4] {
    let r = (6.0f64 / 5.0).sqrt();
    let a = ((3.0 - 2.0 * r) / 7.0).sqrt();
    let b = ((3.0 + 2.0 * r) / 7.0).sqrt();
    let wa = (18.0 + 30f64.sqrt()) / 36.0;
    let wb = (18.0 - 30f64.sqrt()) / 36.0;
    let map = |x: f64, w: f64| (0.5 * (1.0 + x), 0.5 * w);
    [map(-b, wb), map(-a, wa), map(a, wa), map(b, wb)]
}

/// Section and reference data of the conductor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Axial rigidity EA (N).
    pub axial_rigidity_n: f64,
    /// Flexural rigidity EI₀ (N m²) referred to the unstretched conductor: the bending
    /// moment is EI₀ dφ/dS with S the unstretched arc length. A conductor whose EI is
    /// measured at tension T has EI₀ = EI/(1 + T/EA), which makes the straight element
    /// at tension T bend exactly as the taut element with EI.
    pub flexural_rigidity_nm2: f64,
    /// ρ − 1, with ρ the stretch ratio (unstretched length per unit reference length):
    /// negative for a stretched straight chord, positive once sag makes the conductor
    /// longer than its span. Held apart from 1 so that the strain (s̄ − ρ)/ρ keeps its
    /// digits when EA is many thousand times the tension.
    pub unstretched_excess: f64,
}

impl Section {
    /// The stretch ratio ρ = 1 + [`Section::unstretched_excess`].
    pub fn stretch_ratio(&self) -> f64 {
        1.0 + self.unstretched_excess
    }

    /// Membrane strain (s̄ − ρ)/ρ for a mean stretch given as s̄ − 1.
    pub fn strain(&self, mean_stretch_minus_one: f64) -> f64 {
        (mean_stretch_minus_one - self.unstretched_excess) / self.stretch_ratio()
    }
}

/// s − 1 = (2u' + u'² + b²)/(s + 1) for a = 1 + u', without the cancellation of s − 1.
pub(crate) fn stretch_minus_one(up: f64, b: f64, s: f64) -> f64 {
    (up * (2.0 + up) + b * b) / (s + 1.0)
}

/// Everything the element gives at one state (the bubble condensed).
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Mean stretch s̄ = s₀: current length over reference length.
    pub mean_stretch: f64,
    /// Mean axial force EA (s₀/ρ − 1) (N), tension positive.
    pub axial_force_n: f64,
    /// Axial force of the element's linear strain field at its two ends, ξ = 0 and 1 (N).
    pub axial_force_ends_n: [f64; 2],
    /// Mean cosine of the slope angle over the element, Σ w_g t_x (the horizontal share of N).
    pub mean_cosine: f64,
    /// The bubble amplitude α (m) that makes the element's energy stationary.
    pub bubble_m: f64,
    /// Strain energy U_e (J).
    pub energy_j: f64,
    /// Internal force ∂Ũ/∂q (N, N m for θ).
    pub force: Vector6,
    /// ∂f/∂ρ: how the internal force changes with the stretch ratio (N).
    pub force_rho: Vector6,
    /// Tangent stiffness ∂²Ũ/∂q², when asked for.
    pub tangent: Option<Matrix6>,
}

/// Rows of ∂(a, b, a', b')/∂z at ξ for an element of length `h`.
fn point_rows(xi: f64, h: f64) -> [Vector7; 4] {
    let d1 = element::shape_dx(xi, h);
    let d2 = element::shape_dxx(xi, h);
    let mut r = [[0.0; 7]; 4];
    r[0][0] = -1.0 / h;
    r[0][3] = 1.0 / h;
    r[0][BUBBLE] = 4.0 * (1.0 - 2.0 * xi) / h;
    r[2][BUBBLE] = -8.0 / (h * h);
    for (k, &p) in TRANSVERSE.iter().enumerate() {
        r[1][p] = d1[k];
        r[3][p] = d2[k];
    }
    r
}

fn dot7(a: &Vector7, b: &Vector7) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
fn dot(a: &Vector6, b: &Vector6) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The turning rate χ = b'/a of a curve of uniform stretch, its gradient and Hessian in
/// y = (a, b, a', b') (a' does not enter; see the module docs).
pub fn turning_rate(a: f64, b: f64, ap: f64, bp: f64) -> (f64, [f64; 4], [[f64; 4]; 4]) {
    let _ = (b, ap);
    let ia = 1.0 / a;
    let chi = bp * ia;
    let g = [-bp * ia * ia, 0.0, 0.0, ia];
    let mut h = [[0.0; 4]; 4];
    h[0][0] = 2.0 * bp * ia * ia * ia;
    h[0][3] = -ia * ia;
    h[3][0] = -ia * ia;
    (chi, g, h)
}

/// What the second derivatives are wanted for.
#[derive(Clone, Copy, PartialEq)]
enum Second {
    /// None.
    No,
    /// Only the bubble's column ∂²U/∂z∂α (the local Newton on the bubble, and ∂f/∂ρ of
    /// the condensed element).
    Column,
    /// The whole 7×7 Hessian.
    Full,
}

/// The uncondensed element at z.
struct Full {
    s0m1: f64,
    s1: f64,
    eps0: f64,
    eps1: f64,
    cos_bar: f64,
    energy: f64,
    grad: Vector7,
    grad_rho: Vector7,
    /// The Hessian's bubble column ∂²U/∂z∂α (with [`Second::Column`] or [`Second::Full`]).
    k_col: Vector7,
    hess: Option<Matrix7>,
}

fn full(h: f64, z: &Vector7, sec: &Section, second: Second) -> Full {
    let ea = sec.axial_rigidity_n;
    let rho = sec.stretch_ratio();
    let eib = sec.flexural_rigidity_nm2 / rho;
    let chord = (z[3] - z[0]) / h;
    let mut s0m1 = 0.0;
    let mut s1 = 0.0;
    let mut cos_bar = 0.0;
    let mut grad_s0 = [0.0; 7];
    let mut grad_s1 = [0.0; 7];
    let mut bend = 0.0;
    let mut f_bend = [0.0; 7];
    let mut k_bend = [[0.0; 7]; 7];
    let mut k_bend_col = [0.0; 7];
    // per point: weight, P₁, (−t_y, t_x)·B row (only what the geometric term needs), 1/s
    let mut normal = [([0.0; 7], 0.0, 0.0, 0.0); 4];
    for (g, (xi, wg)) in gauss4().into_iter().enumerate() {
        let r = point_rows(xi, h);
        let p1 = 2.0 * xi - 1.0;
        let up = chord + r[0][BUBBLE] * z[BUBBLE];
        let a = 1.0 + up;
        let b = dot7(&r[1], z);
        let ap = r[2][BUBBLE] * z[BUBBLE];
        let bp = dot7(&r[3], z);
        let s = (a * a + b * b).sqrt();
        let (tx, ty) = (a / s, b / s);
        let sm1 = stretch_minus_one(up, b, s);
        s0m1 += wg * sm1;
        s1 += 3.0 * wg * p1 * sm1;
        cos_bar += wg * tx;
        let bt: Vector7 = std::array::from_fn(|i| tx * r[0][i] + ty * r[1][i]);
        for i in 0..7 {
            grad_s0[i] += wg * bt[i];
            grad_s1[i] += 3.0 * wg * p1 * bt[i];
        }
        let bn: Vector7 = std::array::from_fn(|i| -ty * r[0][i] + tx * r[1][i]);
        normal[g] = (bn, wg, p1, 1.0 / s);
        let (chi, gc, hc) = turning_rate(a, b, ap, bp);
        bend += wg * chi * chi;
        let jg: Vector7 = std::array::from_fn(|i| (0..4).map(|p| gc[p] * r[p][i]).sum());
        for i in 0..7 {
            f_bend[i] += wg * chi * jg[i];
        }
        match second {
            Second::No => {}
            Second::Column => {
                let hjb: [f64; 4] =
                    std::array::from_fn(|p| (0..4).map(|q| hc[p][q] * r[q][BUBBLE]).sum());
                for i in 0..7 {
                    let quad: f64 = (0..4).map(|p| r[p][i] * hjb[p]).sum();
                    k_bend_col[i] += wg * (jg[i] * jg[BUBBLE] + chi * quad);
                }
            }
            Second::Full => {
                // H J (4×7), then Jᵀ(H J)
                let hj: [Vector7; 4] = std::array::from_fn(|p| {
                    std::array::from_fn(|i| (0..4).map(|q| hc[p][q] * r[q][i]).sum())
                });
                for i in 0..7 {
                    for j in 0..=i {
                        let quad: f64 = (0..4).map(|p| r[p][i] * hj[p][j]).sum();
                        k_bend[i][j] += wg * (jg[i] * jg[j] + chi * quad);
                    }
                }
            }
        }
    }
    let eps0 = sec.strain(s0m1);
    let eps1 = s1 / rho;
    let energy = 0.5 * ea * rho * h * (eps0 * eps0 + eps1 * eps1 / 3.0) + 0.5 * eib * h * bend;
    let s0 = 1.0 + s0m1;
    let grad: Vector7 = std::array::from_fn(|i| {
        ea * h * (eps0 * grad_s0[i] + eps1 / 3.0 * grad_s1[i]) + eib * h * f_bend[i]
    });
    let grad_rho: Vector7 = std::array::from_fn(|i| {
        -ea * h / (rho * rho) * (s0 * grad_s0[i] + s1 / 3.0 * grad_s1[i])
            - eib / rho * h * f_bend[i]
    });
    let geometric = |i: usize, j: usize| -> f64 {
        normal
            .iter()
            .map(|(bn, wg, p1, inv_s)| wg * ea * (eps0 + eps1 * p1) * bn[i] * bn[j] * inv_s)
            .sum()
    };
    let membrane =
        |i: usize, j: usize| ea / rho * (grad_s0[i] * grad_s0[j] + grad_s1[i] * grad_s1[j] / 3.0);
    let mut k_col: Vector7 = std::array::from_fn(|i| {
        h * (membrane(i, BUBBLE) + geometric(i, BUBBLE) + eib * k_bend_col[i])
    });
    let hess = (second == Second::Full).then(|| {
        let mut k = [[0.0; 7]; 7];
        for i in 0..7 {
            for j in 0..=i {
                let v = h * (membrane(i, j) + geometric(i, j) + eib * k_bend[i][j]);
                k[i][j] = v;
                k[j][i] = v;
            }
        }
        k
    });
    if let Some(k) = &hess {
        k_col = std::array::from_fn(|i| k[i][BUBBLE]);
    }
    Full {
        s0m1,
        s1,
        eps0,
        eps1,
        cos_bar,
        energy,
        grad,
        grad_rho,
        k_col,
        hess,
    }
}

fn with_bubble(q: &Vector6, alpha: f64) -> Vector7 {
    [q[0], q[1], q[2], q[3], q[4], q[5], alpha]
}

/// The bubble amplitude α* (m) at which ∂U/∂α = 0 for nodal values `q`.
pub fn bubble(h: f64, q: &Vector6, sec: &Section) -> f64 {
    at_bubble_equilibrium(h, q, sec, Second::No).0
}

/// α* and the element evaluated there with the second derivatives `second`.
///
/// The membrane part dominates ∂²U/∂α² (≈ 16 EA/3h), so the equation is nearly linear:
/// the start s₁ = 0 (the linear part of the stretch removed) is within O(N/EA) of the
/// root, and once a Newton step is below 10⁻⁸ |α| the next residual is at round-off
/// (quadratic convergence), so that evaluation is the one returned.
fn at_bubble_equilibrium(h: f64, q: &Vector6, sec: &Section, second: Second) -> (f64, Full) {
    let f0 = full(h, &with_bubble(q, 0.0), sec, Second::No);
    // ∂s₁/∂α ≈ −4 t̄_x/h
    let mut alpha = f0.s1 * h / (4.0 * f0.cos_bar);
    for _ in 0..12 {
        let f = full(h, &with_bubble(q, alpha), sec, Second::Column);
        let kbb = f.k_col[BUBBLE];
        if !(kbb > 0.0 && f.grad[BUBBLE].is_finite()) {
            alpha = f64::NAN;
            break;
        }
        let step = f.grad[BUBBLE] / kbb;
        alpha -= step;
        if step.abs() <= 1e-8 * alpha.abs() || step.abs() <= 1e-300 {
            break;
        }
    }
    let f = full(h, &with_bubble(q, alpha), sec, second);
    (alpha, f)
}

/// Evaluates the element of reference length `h` (m) at local displacements `q`, with its
/// bubble at equilibrium (condensed).
pub fn evaluate(h: f64, q: &Vector6, sec: &Section, tangent: bool) -> Response {
    let second = if tangent {
        Second::Full
    } else {
        Second::Column
    };
    let (alpha, f) = at_bubble_equilibrium(h, q, sec, second);
    let kc = &f.k_col;
    let kbb = kc[BUBBLE];
    // condensation: α moves with q as dα = −K_αq dq / K_αα
    let force: Vector6 = std::array::from_fn(|i| f.grad[i]);
    let force_rho: Vector6 =
        std::array::from_fn(|i| f.grad_rho[i] - kc[i] * f.grad_rho[BUBBLE] / kbb);
    let tangent = f.hess.as_ref().map(|k| {
        let mut t = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                t[i][j] = k[i][j] - kc[i] * kc[j] / kbb;
            }
        }
        t
    });
    let ea = sec.axial_rigidity_n;
    Response {
        mean_stretch: 1.0 + f.s0m1,
        axial_force_n: ea * f.eps0,
        axial_force_ends_n: [ea * (f.eps0 - f.eps1), ea * (f.eps0 + f.eps1)],
        mean_cosine: f.cos_bar,
        bubble_m: alpha,
        energy_j: f.energy,
        force,
        force_rho,
        tangent,
    }
}

/// The element's mean stretch minus one, s̄ − 1, and its gradient ∇s̄ at `q`, of the
/// nodal field (bubble at rest). The static solve uses it to rebuild u after a step; the
/// bubble changes s̄ only at second order.
pub fn mean_stretch(h: f64, q: &Vector6) -> (f64, Vector6) {
    let z = with_bubble(q, 0.0);
    let up = (q[3] - q[0]) / h;
    let a = 1.0 + up;
    let mut s_bar_m1 = 0.0;
    let mut grad = [0.0; 6];
    for (xi, wg) in gauss4() {
        let r = point_rows(xi, h);
        let b = dot7(&r[1], &z);
        let s = (a * a + b * b).sqrt();
        s_bar_m1 += wg * stretch_minus_one(up, b, s);
        for i in 0..6 {
            grad[i] += wg * (a * r[0][i] + b * r[1][i]) / s;
        }
    }
    (s_bar_m1, grad)
}

/// The axial strain u' (chord of u) that gives the element the mean stretch 1 + `target`
/// with the transverse values (w, θ) of `q`, bubble at rest (Newton on the monotone s̄(u')).
pub fn axial_strain_for_stretch(h: f64, q: &Vector6, target: f64) -> f64 {
    let z = with_bubble(q, 0.0);
    let slopes: [f64; 4] = std::array::from_fn(|g| dot7(&point_rows(gauss4()[g].0, h)[1], &z));
    let mean_b2: f64 = gauss4()
        .iter()
        .zip(&slopes)
        .map(|((_, w), b)| w * b * b)
        .sum();
    // start from s̄ ≈ a + ⟨b²⟩/2a, i.e. a² ≈ (1 + target)² − ⟨b²⟩
    let mut up = ((1.0 + target).powi(2) - mean_b2).max(0.25).sqrt() - 1.0;
    for _ in 0..30 {
        let a = 1.0 + up;
        let (mut f, mut df) = (-target, 0.0);
        for ((_, w), b) in gauss4().iter().zip(&slopes) {
            let s = (a * a + b * b).sqrt();
            f += w * stretch_minus_one(up, *b, s);
            df += w * a / s;
        }
        let step = f / df;
        up -= step;
        if step.abs() <= 1e-17 {
            break;
        }
    }
    up
}

/// One Gauss point of a [`Linearisation`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct PointData {
    /// Unit tangent (t_x, t_y) and 1/s.
    tx: f64,
    ty: f64,
    inv_s: f64,
    /// Axial force N(ξ_g) of the linear strain field (N).
    n: f64,
    /// The turning rate, its gradient and Hessian in (a, b, a', b').
    chi: f64,
    g: [f64; 4],
    hess: [[f64; 4]; 4],
}

/// What the tangent of one element at a fixed state needs, kept to evaluate the tangent
/// quadratic form of many perturbations (one per mode) cheaply, and the condensed mass.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearisation {
    /// Reference length h (m).
    pub h: f64,
    /// Mean axial force N (N).
    pub axial_force_n: f64,
    /// EA/ρ (N).
    pub axial_stiffness_n: f64,
    /// EI₀/ρ (N m²): the bending rigidity per reference length.
    pub flexural_rigidity_nm2: f64,
    /// The static condensation of the bubble: dα = G·dq (G in m per unit of each unknown).
    pub condensation: Vector6,
    /// The tangent stiffness with the bubble as an unknown (N/m …), in the local order of
    /// [`Vector7`]: what the dynamic system assembles (see the module docs).
    pub tangent: Matrix7,
    points: [PointData; 4],
}

/// Per Gauss point, the perturbation (δa, δb, δa', δb') of a nodal perturbation `dq`,
/// formed from first differences (the Hermite slope and curvature in terms of the chord
/// (w₂ − w₁)/h, θ₁ and θ₂), so that a smooth `dq` loses no digits.
fn perturbation(h: f64, dq: &Vector6, dalpha: f64) -> [[f64; 4]; 4] {
    let da = (dq[3] - dq[0]) / h;
    let chord = (dq[4] - dq[1]) / h;
    let (t1, t2) = (dq[2], dq[5]);
    let gp = gauss4();
    std::array::from_fn(|g| {
        let xi = gp[g].0;
        let x2 = xi * xi;
        let db =
            6.0 * (xi - x2) * chord + (1.0 - 4.0 * xi + 3.0 * x2) * t1 + (3.0 * x2 - 2.0 * xi) * t2;
        let dbp = ((6.0 - 12.0 * xi) * chord - (4.0 - 6.0 * xi) * t1 - (2.0 - 6.0 * xi) * t2) / h;
        [
            da + 4.0 * (1.0 - 2.0 * xi) / h * dalpha,
            db,
            -8.0 / (h * h) * dalpha,
            dbp,
        ]
    })
}

impl Linearisation {
    /// The linearisation of the element of reference length `h` (m) at state `q`.
    pub fn new(h: f64, q: &Vector6, sec: &Section) -> Linearisation {
        let (alpha, f) = at_bubble_equilibrium(h, q, sec, Second::Full);
        let z = with_bubble(q, alpha);
        let k = f.hess.as_ref().expect("full Hessian");
        let kbb = k[BUBBLE][BUBBLE];
        let condensation: Vector6 = std::array::from_fn(|i| -k[BUBBLE][i] / kbb);
        let ea = sec.axial_rigidity_n;
        let chord = (q[3] - q[0]) / h;
        let points = std::array::from_fn(|g| {
            let (xi, _) = gauss4()[g];
            let r = point_rows(xi, h);
            let up = chord + r[0][BUBBLE] * alpha;
            let a = 1.0 + up;
            let b = dot7(&r[1], &z);
            let ap = r[2][BUBBLE] * alpha;
            let bp = dot7(&r[3], &z);
            let s = (a * a + b * b).sqrt();
            let (chi, gc, hc) = turning_rate(a, b, ap, bp);
            PointData {
                tx: a / s,
                ty: b / s,
                inv_s: 1.0 / s,
                n: ea * (f.eps0 + f.eps1 * (2.0 * xi - 1.0)),
                chi,
                g: gc,
                hess: hc,
            }
        });
        Linearisation {
            h,
            axial_force_n: ea * f.eps0,
            axial_stiffness_n: ea / sec.stretch_ratio(),
            flexural_rigidity_nm2: sec.flexural_rigidity_nm2 / sec.stretch_ratio(),
            condensation,
            tangent: *k,
            points,
        }
    }

    /// The tangent bilinear form of two perturbations given per Gauss point as
    /// (δa, δb, δa', δb').
    fn bilinear(&self, x: &[[f64; 4]; 4], y: &[[f64; 4]; 4]) -> f64 {
        let (mut x0, mut x1, mut y0, mut y1) = (0.0, 0.0, 0.0, 0.0);
        let mut geometric = 0.0;
        let mut bending = 0.0;
        for (g, ((xi, wg), p)) in gauss4().into_iter().zip(&self.points).enumerate() {
            let p1 = 2.0 * xi - 1.0;
            let (xv, yv) = (x[g], y[g]);
            let sx = p.tx * xv[0] + p.ty * xv[1];
            let sy = p.tx * yv[0] + p.ty * yv[1];
            x0 += wg * sx;
            y0 += wg * sy;
            x1 += 3.0 * wg * p1 * sx;
            y1 += 3.0 * wg * p1 * sy;
            let nx = -p.ty * xv[0] + p.tx * xv[1];
            let ny = -p.ty * yv[0] + p.tx * yv[1];
            geometric += wg * p.n * nx * ny * p.inv_s;
            let lx: f64 = (0..4).map(|i| p.g[i] * xv[i]).sum();
            let ly: f64 = (0..4).map(|i| p.g[i] * yv[i]).sum();
            let quad: f64 = (0..4)
                .map(|i| xv[i] * (0..4).map(|j| p.hess[i][j] * yv[j]).sum::<f64>())
                .sum();
            bending += wg * (lx * ly + p.chi * quad);
        }
        self.h
            * (self.axial_stiffness_n * (x0 * y0 + x1 * y1 / 3.0)
                + geometric
                + self.flexural_rigidity_nm2 * bending)
    }

    /// The tangent quadratic form of one perturbation, [`Linearisation::bilinear`] with
    /// x = y, using the structure of [`turning_rate`]: its gradient has only the a and b'
    /// components and its Hessian only the (a, a) and (a, b') entries. This is the form
    /// every mode's Rayleigh quotient is summed from, element by element.
    fn quadratic(&self, x: &[[f64; 4]; 4]) -> f64 {
        let (mut x0, mut x1) = (0.0, 0.0);
        let mut geometric = 0.0;
        let mut bending = 0.0;
        for (g, ((xi, wg), p)) in gauss4().into_iter().zip(&self.points).enumerate() {
            let p1 = 2.0 * xi - 1.0;
            let [da, db, _, dbp] = x[g];
            let sx = p.tx * da + p.ty * db;
            x0 += wg * sx;
            x1 += 3.0 * wg * p1 * sx;
            let nx = -p.ty * da + p.tx * db;
            geometric += wg * p.n * nx * nx * p.inv_s;
            let lx = p.g[0] * da + p.g[3] * dbp;
            let quad = da * (p.hess[0][0] * da + 2.0 * p.hess[0][3] * dbp);
            bending += wg * (lx * lx + p.chi * quad);
        }
        self.h
            * (self.axial_stiffness_n * (x0 * x0 + x1 * x1 / 3.0)
                + geometric
                + self.flexural_rigidity_nm2 * bending)
    }

    /// dqᵀ K_T dq of the condensed tangent, evaluated from the slopes and curvatures of
    /// `dq` rather than from K_T's entries (which cancel for a smooth dq): the axial
    /// stiffness on the linear stretch, the tension on the normal slope, bending on the
    /// linearised turning rate; the bubble's part is min over δα, −B(dq, α)²/B(α, α).
    pub fn energy(&self, dq: &Vector6) -> f64 {
        let x = perturbation(self.h, dq, 0.0);
        let e = perturbation(self.h, &[0.0; 6], 1.0);
        let (bxx, bxe, bee) = (
            self.quadratic(&x),
            self.bilinear(&x, &e),
            self.quadratic(&e),
        );
        bxx - bxe * bxe / bee
    }

    /// The stretch of the perturbation (`dq`, `dalpha`) along the static tangent, projected
    /// onto the element's linear strain field as its Legendre coefficients (mean, slope):
    /// the element's own dynamic axial force is [`Linearisation::axial_stiffness_n`] times
    /// mean + slope·(2ξ − 1).
    pub fn stretch_field(&self, dq: &Vector6, dalpha: f64) -> (f64, f64) {
        let x = perturbation(self.h, dq, dalpha);
        let (mut x0, mut x1) = (0.0, 0.0);
        for (g, ((xi, wg), p)) in gauss4().into_iter().zip(&self.points).enumerate() {
            let sx = p.tx * x[g][0] + p.ty * x[g][1];
            x0 += wg * sx;
            x1 += 3.0 * wg * (2.0 * xi - 1.0) * sx;
        }
        (x0, x1)
    }

    /// The static state's turning rate (1/m, the curvature of the deformed axis per unit of
    /// its arc length) at the element's Gauss point nearest its left (`left`) or right end.
    pub fn end_turning_rate(&self, left: bool) -> f64 {
        if left {
            self.points[0].chi
        } else {
            self.points[3].chi
        }
    }

    /// The static state's unit tangent (t_x, t_y) at the element's Gauss point nearest its
    /// left (`left`) or right end.
    pub fn end_tangent(&self, left: bool) -> (f64, f64) {
        let p = &self.points[if left { 0 } else { 3 }];
        (p.tx, p.ty)
    }

    /// dzᵀ K_T dz of the tangent with the bubble as an unknown, z = (dq, dα) (dα in m), in
    /// the cancellation-free form of [`Linearisation::energy`].
    pub fn energy_with_bubble(&self, dq: &Vector6, dalpha: f64) -> f64 {
        let x = perturbation(self.h, dq, dalpha);
        self.quadratic(&x)
    }

    /// The element's mass (kg, kg m, kg m²) for mass `mu` (kg/m) per reference length:
    /// the consistent mass of Hermite w and quadratic u, the bubble condensed with
    /// [`Linearisation::condensation`] (see the module docs).
    pub fn mass(&self, mu: f64) -> Matrix6 {
        let m = self.mass_with_bubble(mu);
        let g = &self.condensation;
        let mut out = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                out[i][j] = m[i][j]
                    + m[i][BUBBLE] * g[j]
                    + g[i] * m[BUBBLE][j]
                    + g[i] * g[j] * m[BUBBLE][BUBBLE];
            }
        }
        out
    }

    /// The element's consistent mass (kg, kg m, kg m²) for mass `mu` (kg/m) per reference
    /// length with the bubble as an unknown, in the local order of [`Vector7`]: Hermite w,
    /// quadratic u = (1 − ξ)u₁ + ξu₂ + 4ξ(1 − ξ)α.
    pub fn mass_with_bubble(&self, mu: f64) -> Matrix7 {
        let h = self.h;
        let mut m = [[0.0; 7]; 7];
        let mw = element::mass(h, mu);
        for (i, &p) in TRANSVERSE.iter().enumerate() {
            for (j, &r) in TRANSVERSE.iter().enumerate() {
                m[p][r] = mw[i][j];
            }
        }
        // u = (1 − ξ)u₁ + ξu₂ + 4ξ(1 − ξ)α: ∫NᵢNⱼ dξ
        let c = mu * h;
        let axial = [0usize, 3, BUBBLE];
        let mu_u = [
            [1.0 / 3.0, 1.0 / 6.0, 1.0 / 3.0],
            [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0],
            [1.0 / 3.0, 1.0 / 3.0, 8.0 / 15.0],
        ];
        for (i, &p) in axial.iter().enumerate() {
            for (j, &r) in axial.iter().enumerate() {
                m[p][r] = c * mu_u[i][j];
            }
        }
        m
    }
}

/// The tangent quadratic form dqᵀ K_T dq of the element at `q` (see
/// [`Linearisation::energy`]).
pub fn tangent_energy(h: f64, q: &Vector6, sec: &Section, dq: &Vector6) -> f64 {
    Linearisation::new(h, q, sec).energy(dq)
}

/// Element mass (kg, kg m, kg m²) for mass `mu` (kg/m) per reference length on the
/// straight chord: consistent Hermite mass on w, consistent bar mass μh/6·[2 1; 1 2] on u,
/// no u–w coupling (the bubble decouples there). About a sagged state use
/// [`Linearisation::mass`], of which this is the limit.
pub fn mass(h: f64, mu: f64) -> Matrix6 {
    let mw = element::mass(h, mu);
    let mut m = [[0.0; 6]; 6];
    for (i, &p) in TRANSVERSE.iter().enumerate() {
        for (j, &r) in TRANSVERSE.iter().enumerate() {
            m[p][r] = mw[i][j];
        }
    }
    let c = mu * h / 6.0;
    m[0][0] = 2.0 * c;
    m[3][3] = 2.0 * c;
    m[0][3] = c;
    m[3][0] = c;
    m
}

/// The axial field u of a sagged element of kind `kind` at ξ ∈ [0, 1] on an element of
/// reference length `h` (m): the values and the X-derivatives (1/m) of its functions,
/// multiplying (u₁, u₂, α₁, α₂, α₃). The cubic frame element's u is quadratic,
/// (1 − ξ)u₁ + ξu₂ + 4ξ(1 − ξ)α (its α₂ and α₃ do not exist and weigh 0); the quintic's is
/// quartic, [`quintic::axial_shape`], with u' = (u₂ − u₁)/h + Σₖ αₖPₖ(2ξ − 1)/h.
pub fn axial_field(kind: element::Kind, xi: f64, h: f64) -> ([f64; 5], [f64; 5]) {
    match kind {
        element::Kind::Cubic => (
            [1.0 - xi, xi, 4.0 * xi * (1.0 - xi), 0.0, 0.0],
            [-1.0 / h, 1.0 / h, 4.0 * (1.0 - 2.0 * xi) / h, 0.0, 0.0],
        ),
        element::Kind::Quintic => {
            let x = 2.0 * xi - 1.0;
            (
                quintic::axial_shape(xi),
                [
                    -1.0 / h,
                    1.0 / h,
                    x / h,
                    0.5 * (3.0 * x * x - 1.0) / h,
                    0.5 * x * (5.0 * x * x - 3.0) / h,
                ],
            )
        }
    }
}

/// Consistent load of a uniform downward weight `q` (N/m) per reference length (N, N m).
pub fn uniform_load(h: f64, q: f64) -> Vector6 {
    [
        0.0,
        q * h / 2.0,
        q * h * h / 12.0,
        0.0,
        q * h / 2.0,
        -q * h * h / 12.0,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_state() -> (f64, Vector6, Section) {
        // a sloped, stretched, bent element: slopes ≈ 0.2, strain ≈ 1e-3
        let h = 0.6;
        let q = [0.013, 0.31, 0.21, -0.004, 0.42, 0.16];
        let sec = Section {
            axial_rigidity_n: 2.0e5,
            flexural_rigidity_nm2: 35.0,
            unstretched_excess: 0.02,
        };
        (h, q, sec)
    }

    fn direction() -> Vector6 {
        [0.3, -0.7, 0.45, -0.2, 0.9, -0.35]
    }

    #[test]
    fn gauss_rule_is_exact_to_degree_seven() {
        for p in 0..=7 {
            let s: f64 = gauss4().iter().map(|(x, w)| w * x.powi(p)).sum();
            assert!((s - 1.0 / (p as f64 + 1.0)).abs() < 1e-15, "degree {p}");
        }
    }

    #[test]
    fn turning_rate_derivatives_match_finite_differences() {
        let y = [1.01, 0.0, 0.0, 0.43];
        let (_, g, hmat) = turning_rate(y[0], y[1], y[2], y[3]);
        let d = 1e-6;
        for p in 0..4 {
            let mut yp = y;
            let mut ym = y;
            yp[p] += d;
            ym[p] -= d;
            let (kp, gp, _) = turning_rate(yp[0], yp[1], yp[2], yp[3]);
            let (km, gm, _) = turning_rate(ym[0], ym[1], ym[2], ym[3]);
            assert!(((kp - km) / (2.0 * d) - g[p]).abs() < 1e-8);
            for r in 0..4 {
                assert!(((gp[r] - gm[r]) / (2.0 * d) - hmat[r][p]).abs() < 1e-7);
            }
        }
        // a circle of radius R traced at unit speed: χ = 1/R
        let (r0, phi) = (2.5f64, 0.4f64);
        let (chi, _, _) = turning_rate(phi.cos(), phi.sin(), -phi.sin() / r0, phi.cos() / r0);
        assert!((chi - 1.0 / r0).abs() < 1e-15);
    }

    /// Taylor test: the remainder of a first-order expansion falls as h² when the
    /// derivative is right (and only as h when it is wrong).
    fn taylor_remainders(f: impl Fn(f64) -> f64, slope: f64) -> Vec<f64> {
        [1e-3, 5e-4, 2.5e-4, 1.25e-4]
            .iter()
            .map(|&e| (f(e) - f(0.0) - e * slope).abs())
            .collect()
    }

    fn assert_second_order(r: &[f64]) {
        // observed order log₂(r_k / r_{k+1}) of the last pair: 2 for a right derivative
        let n = r.len();
        let order = (r[n - 2] / r[n - 1]).log2();
        assert!(
            (order - 2.0).abs() < 0.1,
            "remainders {r:?}: observed order {order} is not the 2 of an h² remainder"
        );
    }

    #[test]
    fn internal_force_is_the_gradient_of_the_energy() {
        let (h, q, sec) = sample_state();
        let d = direction();
        let base = evaluate(h, &q, &sec, false);
        let at = |e: f64| {
            let qe: Vector6 = std::array::from_fn(|i| q[i] + e * d[i]);
            evaluate(h, &qe, &sec, false).energy_j
        };
        assert_second_order(&taylor_remainders(at, dot(&base.force, &d)));
    }

    #[test]
    fn tangent_is_the_derivative_of_the_internal_force() {
        let (h, q, sec) = sample_state();
        let d = direction();
        let base = evaluate(h, &q, &sec, true);
        let k = base.tangent.unwrap();
        let kd: Vector6 = std::array::from_fn(|i| dot(&k[i], &d));
        for i in 0..6 {
            let at = |e: f64| {
                let qe: Vector6 = std::array::from_fn(|j| q[j] + e * d[j]);
                evaluate(h, &qe, &sec, false).force[i]
            };
            assert_second_order(&taylor_remainders(at, kd[i]));
        }
        // and ∂f/∂ρ
        let at = |e: f64| {
            let s = Section {
                unstretched_excess: sec.unstretched_excess + e * 0.01,
                ..sec
            };
            evaluate(h, &q, &s, false).force[4]
        };
        assert_second_order(&taylor_remainders(at, 0.01 * base.force_rho[4]));
    }

    #[test]
    fn tangent_energy_equals_the_quadratic_form_of_the_tangent() {
        let (h, q, sec) = sample_state();
        let d = direction();
        let k = evaluate(h, &q, &sec, true).tangent.unwrap();
        let quad: f64 = (0..6).map(|i| d[i] * dot(&k[i], &d)).sum();
        let e = tangent_energy(h, &q, &sec, &d);
        assert!((quad - e).abs() < 1e-12 * quad.abs(), "{quad} vs {e}");
    }

    #[test]
    fn quadratic_form_is_the_bilinear_form_on_the_diagonal() {
        // `quadratic` relies on the zeros of the turning rate's gradient and Hessian
        let (_, g, hmat) = turning_rate(1.02, 0.17, -0.3, 0.41);
        assert_eq!((g[1], g[2]), (0.0, 0.0));
        for (i, row) in hmat.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                if !matches!((i, j), (0, 0) | (0, 3) | (3, 0)) {
                    assert_eq!(*v, 0.0, "({i}, {j})");
                }
            }
        }
        let (h, q, sec) = sample_state();
        let lin = Linearisation::new(h, &q, &sec);
        for seed in 0..5 {
            let dq: Vector6 = std::array::from_fn(|i| ((i * 5 + seed * 3 + 1) as f64).sin());
            let x = perturbation(h, &dq, 0.3 * (seed as f64 - 2.0) * 1e-3);
            let (a, b) = (lin.quadratic(&x), lin.bilinear(&x, &x));
            assert!((a - b).abs() <= 1e-13 * b.abs(), "{a} vs {b}");
        }
    }

    #[test]
    fn straight_element_is_the_taut_hermite_element_plus_a_bar() {
        let (h, ea, ei, t) = (0.37, 3.0e6, 23.0, 910.0);
        // EI measured at tension T is EI₀ = EI/(1 + T/EA) on the unstretched conductor
        let sec = Section {
            axial_rigidity_n: ea,
            flexural_rigidity_nm2: ei / (1.0 + t / ea),
            unstretched_excess: 1.0 / (1.0 + t / ea) - 1.0,
        };
        let r = evaluate(h, &[0.0; 6], &sec, true);
        assert!((r.axial_force_n - t).abs() < 1e-9 * t);
        let k = r.tangent.unwrap();
        let kw = element::stiffness(h, ei, t);
        for (i, &p) in TRANSVERSE.iter().enumerate() {
            for (j, &s) in TRANSVERSE.iter().enumerate() {
                assert!((k[p][s] - kw[i][j]).abs() < 1e-9 * kw[0][0], "{p},{s}");
            }
            for &s in &AXIAL {
                assert!(k[p][s].abs() < 1e-9 * kw[0][0]);
            }
        }
        let bar = ea / sec.stretch_ratio() / h;
        assert!((k[0][0] - bar).abs() < 1e-12 * bar && (k[0][3] + bar).abs() < 1e-12 * bar);
        // and the condensed mass is the straight-chord mass
        let lin = Linearisation::new(h, &[0.0; 6], &sec);
        let (m, m0) = (lin.mass(1.7), mass(h, 1.7));
        for i in 0..6 {
            for j in 0..6 {
                assert!((m[i][j] - m0[i][j]).abs() < 1e-14, "{i},{j}");
            }
        }
    }

    /// On a straight element, sloped at s and stretched by e, a perturbation that stretches
    /// it by ε, lifts its right end by δ and moves its bubble by δα has the stretch
    /// t_x (ε − (4/h) δα P₁(ξ)) + t_y w′(ξ) along the tangent t, w′ = 6(ξ − ξ²) δ/h: the mean
    /// t_x ε + t_y δ/h and the P₁ coefficient −4 t_x δα/h.
    #[test]
    fn the_stretch_field_is_the_projected_stretch_along_the_tangent() {
        let (h, s, e) = (0.5, 0.2, 3e-3);
        let sec = Section {
            axial_rigidity_n: 2.0e5,
            flexural_rigidity_nm2: 35.0,
            unstretched_excess: 0.0,
        };
        let lin = Linearisation::new(h, &[0.0, 0.0, s, e * h, s * h, s], &sec);
        let (tx, ty) = lin.end_tangent(true);
        assert!(
            (ty / tx - s / (1.0 + e)).abs() < 1e-12,
            "a straight element's tangent"
        );
        let (eps, delta, dalpha) = (2e-4, 1e-3, 3e-5);
        let (mean, slope) = lin.stretch_field(&[0.0, 0.0, 0.0, eps * h, delta, 0.0], dalpha);
        let want = (tx * eps + ty * delta / h, -4.0 * tx * dalpha / h);
        assert!((mean - want.0).abs() < 1e-15 && (slope - want.1).abs() < 1e-15);
    }

    #[test]
    fn the_bubble_makes_the_energy_stationary_and_the_condensation_is_the_schur_complement() {
        let (h, q, sec) = sample_state();
        let r = evaluate(h, &q, &sec, true);
        let alpha = r.bubble_m;
        let energy = |a: f64| full(h, &with_bubble(&q, a), &sec, Second::No).energy;
        // stationary: the energy grows on either side of α*, quadratically
        let d = 1e-3 * h;
        let (e0, ep, em) = (energy(alpha), energy(alpha + d), energy(alpha - d));
        assert!(ep > e0 && em > e0);
        assert!(((ep - e0) / (em - e0) - 1.0).abs() < 1e-3);
        assert!((r.energy_j - e0).abs() < 1e-14 * e0.abs());
        // the tangent's quadratic form is the minimum over δα of the full one
        let lin = Linearisation::new(h, &q, &sec);
        let k = full(h, &with_bubble(&q, alpha), &sec, Second::Full)
            .hess
            .unwrap();
        let dq = direction();
        let dz = with_bubble(&dq, dot(&lin.condensation, &dq));
        let quad7: f64 = (0..7).map(|i| dz[i] * dot7(&k[i], &dz)).sum();
        let kt = r.tangent.unwrap();
        let quad6: f64 = (0..6).map(|i| dq[i] * dot(&kt[i], &dq)).sum();
        assert!(
            (quad7 - quad6).abs() < 1e-10 * quad6.abs(),
            "{quad7} vs {quad6}"
        );
        for t in [-0.1, 0.1] {
            let dz_off = with_bubble(&dq, dz[BUBBLE] + t * dz[BUBBLE].abs().max(1e-6));
            let off: f64 = (0..7).map(|i| dz_off[i] * dot7(&k[i], &dz_off)).sum();
            assert!(off > quad7);
        }
    }

    #[test]
    fn rigid_motions_have_no_energy_and_the_free_element_exactly_three() {
        let (h, _, sec) = sample_state();
        let sec = Section {
            unstretched_excess: 0.0,
            ..sec
        };
        // a finite rigid rotation by φ about node 1, plus a translation
        let phi: f64 = 0.3;
        let (cx, cy) = (0.2, -0.1);
        // u = X(cos φ − 1) + cx, w = X sin φ + cy, so θ = dw/dX = sin φ
        let q = [
            cx,
            cy,
            phi.sin(),
            h * (phi.cos() - 1.0) + cx,
            h * phi.sin() + cy,
            phi.sin(),
        ];
        let r = evaluate(h, &q, &sec, false);
        assert!(r.energy_j.abs() < 1e-20, "{}", r.energy_j);
        assert!(r.force.iter().all(|f| f.abs() < 1e-9));
        // stress-free straight element: the tangent has exactly three zero eigenvalues
        let k = evaluate(h, &[0.0; 6], &sec, true).tangent.unwrap();
        let rank = crate::dense_test::rank(k.iter().map(|r| r.to_vec()).collect());
        assert_eq!(rank, 3);
    }

    #[test]
    fn mass_and_load_carry_the_element_weight() {
        let (h, mu) = (0.5, 2.0);
        let m = mass(h, mu);
        let ones_w = [0.0, 1.0, 0.0, 0.0, 1.0, 0.0];
        let ones_u = [1.0, 0.0, 0.0, 1.0, 0.0, 0.0];
        let quad = |v: &Vector6| -> f64 { (0..6).map(|i| v[i] * dot(&m[i], v)).sum() };
        assert!((quad(&ones_w) - mu * h).abs() < 1e-14);
        assert!((quad(&ones_u) - mu * h).abs() < 1e-14);
        let f = uniform_load(h, 9.0);
        assert!((f[1] + f[4] - 9.0 * h).abs() < 1e-14);
    }
}
