//! The sagged quintic frame element: the kinematics, energy and strain measure of
//! [`crate::frame`] on richer fields, a quintic w and a quartic u, for the sagging span at
//! a fraction of the cubic element's count.
//!
//! ## Fields
//!
//! An element of reference length h (m) has eleven local unknowns, in the order
//!
//! ```text
//! z = (u₁, w₁, θ₁, u₂, w₂, θ₂, α₁, α₂, α₃, β₁, β₂)
//! ```
//!
//! the first six at its nodes as in [`crate::frame`], the last five its own (*interior*).
//! With ξ ∈ [0, 1] along the element and x = 2ξ − 1:
//!
//! - w is the taut quintic of [`crate::element::quintic`]: the Hermite cubic of
//!   (w₁, θ₁, w₂, θ₂) plus β₁ξ²(1 − ξ)² + β₂ξ²(1 − ξ)²(2ξ − 1), β in metres.
//! - u is the linear interpolant of (u₁, u₂) plus Σₖ αₖ φₖ(ξ), k = 1, 2, 3, with
//!   φₖ(ξ) = ∫₀^ξ Pₖ(2t − 1) dt (Pₖ the Legendre polynomials). Each φₖ vanishes at both
//!   nodes, so u stays continuous and the α belong to the element. Then
//!   u' = (u₂ − u₁)/h + Σₖ αₖ Pₖ(x)/h: αₖ (m) is h times the amplitude of the k-th Legendre
//!   component of the strain u'. Together with the chord, u' spans every cubic.
//!
//! ## Strain and energy
//!
//! With a = 1 + u', b = w' the stretch is s = √(a² + b²), the turning rate χ = b'/a
//! ([`crate::frame::turning_rate`], and [`crate::frame`] for why that form). The membrane
//! strain is the L² projection of the stretch onto the cubics of the element, written in
//! Legendre components,
//!
//! ```text
//! ε̄(ξ) = Σₖ εₖ Pₖ(x),  k = 0..3,   sₖ = (2k + 1) ∫ s Pₖ dξ,   ε₀ = s₀/ρ − 1,  εₖ = sₖ/ρ (k ≥ 1)
//! ```
//!
//! (ρ the stretch ratio of [`Section`]; ε₀ formed from s₀ − 1 and
//! [`Section::strain`] so that it keeps its digits when EA ≫ N). The axial force is
//! N = EA ε̄ (N), a cubic in ξ, and the strain energy
//!
//! ```text
//! U = ½ EA ρ h Σₖ εₖ²/(2k + 1)  +  ½ (EI₀/ρ) h ∫ χ² dξ
//! ```
//!
//! since the Legendre polynomials are orthogonal with ∫Pₖ² dξ = 1/(2k + 1). Its gradient
//! and Hessian in z are exact, formed as in [`crate::frame`]: the membrane part on the
//! gradients ∇sₖ, the tension on the normal slope, bending on the gradient and Hessian of χ.
//!
//! ## Why a cubic strain
//!
//! The projection imposes four conditions per element, one per Legendre component, and the
//! chord of u and the three αₖ can meet any four: a bending of the sagged curve never has
//! to stretch the conductor, so there is no membrane locking however large EA/N. Fewer
//! conditions would also be free of locking but would give a cruder N: the axial force of a
//! sagging conductor varies as H/cos φ along the span, which a cubic N per element follows to
//! O(h⁴) (the linear N of [`crate::frame`] to O(h²)). Why the element keeps u'' out of χ is
//! explained in [`crate::frame`]; u here is C⁰ as there.
//!
//! ## Quadrature
//!
//! Six-point Gauss–Legendre ([`gauss6`]), exact for polynomials of degree ≤ 11. On a
//! straight chord of uniform stretch every integrand is a polynomial: the consistent mass of
//! the quintic w has degree 10 (the highest), that of the quartic u degree 8, the tension term
//! w'² degree 8, the membrane moments u'Pₖ degree 6, the bending term w''² degree 6. Six points
//! is the fewest that integrate all of them exactly, so on the straight chord the element
//! *is* the taut quintic plus a quartic bar (checked in the tests). About a sagged state
//! the integrands are these polynomials times smooth functions of the slope, which turns
//! by only χh across an element, so the rule's error is far below the discretisation error.
//!
//! ## The interior, condensed for the static solve
//!
//! A uniform vertical load q per reference length loads the β (the consistent load
//! q h ∫B₁ dξ = q h/30 on β₁, nothing on β₂ or the α), so at equilibrium ∂U/∂z_I = l_I for
//! the interior z_I = (α₁, α₂, α₃, β₁, β₂) and its load l_I ([`interior_load`]). [`evaluate`]
//! solves these five equations by Newton for the given nodal values and returns the element
//! condensed onto them: the potential Ũ(q) = U(q, z_I*) − l_I·z_I* has gradient ∂U/∂q (the
//! internal nodal force; the nodal load is [`uniform_load`]) and Hessian the Schur complement
//! K_qq − K_qI K_II⁻¹ K_Iq. The numbering and the band of a static solve stay those of the
//! six nodal unknowns.
//!
//! The β are held by the tension and by bending alone (the membrane holds the α): with
//! EI = 0 an element in compression has no interior equilibrium, and with EI > 0 only up to
//! a compression of order 40 EI₀/h² (β₁'s bending stiffness 0.8 EI₀/h³ against the
//! tension's 0.019 N/h). Beyond it [`evaluate`] returns NaN, so a static solve must keep its
//! iterates in tension (the parabola with u = 0, for one, is shorter than the cable near
//! midspan).
//!
//! ## Dynamics
//!
//! About a converged state, [`Linearisation`] gives the uncondensed 11 × 11 tangent and the
//! consistent mass ([`mass`]), for a dynamic system that keeps the interior unknowns (a
//! static condensation would leave them at rest in longitudinal and bubble motion, and the
//! quartic u and quintic w would lose their accuracy).
//!
//! ## Accuracy
//!
//! Measured in this module's tests on a 100 m span with 5 % sag, EI = 0, EA/H = 5000:
//!
//! - the midspan sag against the elastic catenary is off by 5.8·10⁻⁸, 9.3·10⁻¹⁰,
//!   1.8·10⁻¹¹ and 3.0·10⁻¹³ (relative) on 2, 4, 8 and 16 elements, order 6 (the cubic
//!   frame element: 7.1·10⁻⁴ to 2.0·10⁻⁷ on the same meshes, order 4). In both elements the
//!   order is two above that of the strain projection (h⁴ onto cubics, h² onto lines).
//! - the lowest four in-plane frequencies about that sag converge at orders 6.6 to 9.2,
//!   within 7·10⁻¹¹ on 16 elements, and agree with the cubic element on 128 elements to
//!   within that element's own error (≈ 10⁻¹⁰).
//!
//! One [`evaluate`] with its tangent costs about 9 µs from the predictor and 6 µs from the
//! element's previous interior (the cubic frame element's: 1.5 µs); a [`Linearisation`]
//! 2.7 µs.

use super::{stretch_minus_one, turning_rate, Matrix6, Section, Vector6};
use crate::element::quintic as taut;

/// Number of local unknowns of the element.
pub const LOCAL: usize = 11;
/// Number of interior unknowns (α₁, α₂, α₃, β₁, β₂).
pub const INTERIOR: usize = 5;
/// Position of the first interior unknown α₁ in a [`Vector11`]; the interior occupies
/// positions `FIRST_INTERIOR..LOCAL`.
pub const FIRST_INTERIOR: usize = 6;
/// A vector over the element's unknowns (u₁, w₁, θ₁, u₂, w₂, θ₂, α₁, α₂, α₃, β₁, β₂)
/// (m, m, rad, m, m, rad, then m).
pub type Vector11 = [f64; LOCAL];
/// An 11 × 11 element matrix in the local order of [`Vector11`].
pub type Matrix11 = [[f64; LOCAL]; LOCAL];
/// The interior unknowns (α₁, α₂, α₃, β₁, β₂) (m).
pub type Interior = [f64; INTERIOR];
/// Local positions of w's unknowns in a [`Vector11`], in the order of
/// [`crate::element::quintic::shape`] (w₁, θ₁, w₂, θ₂, β₁, β₂).
pub const TRANSVERSE: [usize; 6] = [1, 2, 4, 5, 9, 10];
/// Local positions of u's unknowns in a [`Vector11`]: (u₁, u₂, α₁, α₂, α₃).
pub const AXIAL: [usize; 5] = [0, 3, 6, 7, 8];

/// Gauss points of the element's rule.
const POINTS: usize = 6;

/// Six-point Gauss–Legendre rule on [0, 1]: (ξ, weight), ascending ξ, weights summing to 1;
/// exact for polynomials of degree ≤ 11.
pub fn gauss6() -> [(f64, f64); POINTS] {
    // the three nodes below ½ and their weights (the rule is symmetric about ½)
    const XI: [f64; 3] = [
        0.03376524289842399,
        0.16939530676686773,
        0.38069040695840156,
    ];
    const W: [f64; 3] = [0.08566224618958518, 0.1803807865240693, 0.23395696728634552];
    [
        (XI[0], W[0]),
        (XI[1], W[1]),
        (XI[2], W[2]),
        (1.0 - XI[2], W[2]),
        (1.0 - XI[1], W[1]),
        (1.0 - XI[0], W[0]),
    ]
}

/// P₀..P₃ at x = 2ξ − 1, and their derivatives dPₖ/dx.
fn legendre(xi: f64) -> ([f64; 4], [f64; 4]) {
    let x = 2.0 * xi - 1.0;
    let x2 = x * x;
    (
        [1.0, x, 0.5 * (3.0 * x2 - 1.0), 0.5 * x * (5.0 * x2 - 3.0)],
        [0.0, 1.0, 3.0 * x, 0.5 * (15.0 * x2 - 3.0)],
    )
}

/// The axial shape functions at ξ, multiplying (u₁, u₂, α₁, α₂, α₃):
/// 1 − ξ, ξ and φₖ = ∫₀^ξ Pₖ(2t − 1) dt = (Pₖ₊₁ − Pₖ₋₁)(x)/(2(2k + 1)).
pub fn axial_shape(xi: f64) -> [f64; 5] {
    let x = 2.0 * xi - 1.0;
    let x2 = x * x;
    let p = [
        1.0,
        x,
        0.5 * (3.0 * x2 - 1.0),
        0.5 * x * (5.0 * x2 - 3.0),
        0.125 * ((35.0 * x2 - 30.0) * x2 + 3.0),
    ];
    [
        1.0 - xi,
        xi,
        (p[2] - p[0]) / 6.0,
        (p[3] - p[1]) / 10.0,
        (p[4] - p[2]) / 14.0,
    ]
}

fn dot(a: &Vector11, b: &Vector11) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn with_interior(q: &Vector6, zi: &Interior) -> Vector11 {
    std::array::from_fn(|i| {
        if i < FIRST_INTERIOR {
            q[i]
        } else {
            zi[i - FIRST_INTERIOR]
        }
    })
}

/// Rows of ∂(a, b, a', b')/∂z at ξ for an element of length `h` (constant in z).
fn point_rows(xi: f64, h: f64) -> [Vector11; 4] {
    let (p, dp) = legendre(xi);
    let d1 = taut::shape_dx(xi, h);
    let d2 = taut::shape_dxx(xi, h);
    let mut r = [[0.0; LOCAL]; 4];
    r[0][0] = -1.0 / h;
    r[0][3] = 1.0 / h;
    for k in 1..4 {
        r[0][FIRST_INTERIOR + k - 1] = p[k] / h;
        r[2][FIRST_INTERIOR + k - 1] = 2.0 * dp[k] / (h * h);
    }
    for (j, &c) in TRANSVERSE.iter().enumerate() {
        r[1][c] = d1[j];
        r[3][c] = d2[j];
    }
    r
}

/// The uncondensed element at z.
struct Full {
    /// s₀ − 1, s₁, s₂, s₃: the Legendre moments of the stretch (s₀ less one).
    moments: [f64; 4],
    /// ε₀..ε₃: the Legendre components of the membrane strain.
    eps: [f64; 4],
    cos_bar: f64,
    energy: f64,
    grad: Vector11,
    grad_rho: Vector11,
    hess: Option<Matrix11>,
}

/// Per Gauss point, what the geometric term of the Hessian needs: the normal row nᵀB,
/// P₀..P₃ and 1/s.
type NormalRow = (Vector11, [f64; 4], f64);

fn full(h: f64, z: &Vector11, sec: &Section, hessian: bool) -> Full {
    let ea = sec.axial_rigidity_n;
    let rho = sec.stretch_ratio();
    let eib = sec.flexural_rigidity_nm2 / rho;
    let chord = (z[3] - z[0]) / h;
    let mut moments = [0.0; 4];
    let mut grad_s = [[0.0; LOCAL]; 4];
    let mut cos_bar = 0.0;
    let mut bend = 0.0;
    let mut f_bend = [0.0; LOCAL];
    let mut k_bend = [[0.0; LOCAL]; LOCAL];
    let mut normal: [NormalRow; POINTS] = [([0.0; LOCAL], [0.0; 4], 0.0); POINTS];
    for (g, (xi, wg)) in gauss6().into_iter().enumerate() {
        let r = point_rows(xi, h);
        let (p, _) = legendre(xi);
        // u' from the chord and the α directly, so that a − 1 keeps its digits
        let up = chord + (z[6] * p[1] + z[7] * p[2] + z[8] * p[3]) / h;
        let a = 1.0 + up;
        let b = dot(&r[1], z);
        let ap = dot(&r[2], z);
        let bp = dot(&r[3], z);
        let s = (a * a + b * b).sqrt();
        let (tx, ty) = (a / s, b / s);
        // ∫Pₖ dξ = 0 for k ≥ 1 (and the rule integrates it exactly), so sₖ = (2k + 1)∫(s − 1)Pₖ
        let sm1 = stretch_minus_one(up, b, s);
        let bt: Vector11 = std::array::from_fn(|i| tx * r[0][i] + ty * r[1][i]);
        for k in 0..4 {
            let c = (2 * k + 1) as f64 * wg * p[k];
            moments[k] += c * sm1;
            for i in 0..LOCAL {
                grad_s[k][i] += c * bt[i];
            }
        }
        cos_bar += wg * tx;
        let bn: Vector11 = std::array::from_fn(|i| -ty * r[0][i] + tx * r[1][i]);
        normal[g] = (bn, p.map(|pk| wg * pk), 1.0 / s);
        let (chi, gc, hc) = turning_rate(a, b, ap, bp);
        bend += wg * chi * chi;
        let jg: Vector11 = std::array::from_fn(|i| (0..4).map(|m| gc[m] * r[m][i]).sum());
        for i in 0..LOCAL {
            f_bend[i] += wg * chi * jg[i];
        }
        if hessian {
            // H J (4 × 11), then Jᵀ(H J)
            let hj: [Vector11; 4] = std::array::from_fn(|m| {
                std::array::from_fn(|i| (0..4).map(|n| hc[m][n] * r[n][i]).sum())
            });
            for i in 0..LOCAL {
                for j in 0..=i {
                    let quad: f64 = (0..4).map(|m| r[m][i] * hj[m][j]).sum();
                    k_bend[i][j] += wg * (jg[i] * jg[j] + chi * quad);
                }
            }
        }
    }
    let mut eps = [0.0; 4];
    eps[0] = sec.strain(moments[0]);
    for k in 1..4 {
        eps[k] = moments[k] / rho;
    }
    let inv = [1.0, 1.0 / 3.0, 1.0 / 5.0, 1.0 / 7.0];
    let membrane_energy: f64 = (0..4).map(|k| eps[k] * eps[k] * inv[k]).sum();
    let energy = 0.5 * ea * rho * h * membrane_energy + 0.5 * eib * h * bend;
    let grad: Vector11 = std::array::from_fn(|i| {
        let m: f64 = (0..4).map(|k| eps[k] * inv[k] * grad_s[k][i]).sum();
        ea * h * m + eib * h * f_bend[i]
    });
    // ∂εₖ/∂ρ = −sₖ/ρ² (with s₀ the whole mean stretch), ∂(EI₀/ρ)/∂ρ = −EI₀/ρ²
    let s_full = [1.0 + moments[0], moments[1], moments[2], moments[3]];
    let grad_rho: Vector11 = std::array::from_fn(|i| {
        let m: f64 = (0..4).map(|k| s_full[k] * inv[k] * grad_s[k][i]).sum();
        -ea * h / (rho * rho) * m - eib / rho * h * f_bend[i]
    });
    let hess = hessian.then(|| {
        // the axial force at each point, N = EA Σ εₖPₖ, times the weight
        let wn: [f64; POINTS] =
            std::array::from_fn(|g| ea * (0..4).map(|k| eps[k] * normal[g].1[k]).sum::<f64>());
        let mut k = [[0.0; LOCAL]; LOCAL];
        for i in 0..LOCAL {
            for j in 0..=i {
                let membrane: f64 = (0..4)
                    .map(|m| grad_s[m][i] * grad_s[m][j] * inv[m])
                    .sum::<f64>()
                    * ea
                    / rho;
                let geometric: f64 = normal
                    .iter()
                    .zip(&wn)
                    .map(|((bn, _, inv_s), n)| n * bn[i] * bn[j] * inv_s)
                    .sum();
                let v = h * (membrane + geometric + eib * k_bend[i][j]);
                k[i][j] = v;
                k[j][i] = v;
            }
        }
        k
    });
    Full {
        moments,
        eps,
        cos_bar,
        energy,
        grad,
        grad_rho,
        hess,
    }
}

/// Cholesky factor of a symmetric positive definite 5 × 5 matrix (the interior block).
struct Cholesky5([[f64; INTERIOR]; INTERIOR]);

impl Cholesky5 {
    /// `None` unless every pivot is positive and finite.
    fn new(a: &[[f64; INTERIOR]; INTERIOR]) -> Option<Cholesky5> {
        let mut l = [[0.0; INTERIOR]; INTERIOR];
        for j in 0..INTERIOR {
            let d = a[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
            if !(d > 0.0 && d.is_finite()) {
                return None;
            }
            let d = d.sqrt();
            l[j][j] = d;
            for i in j + 1..INTERIOR {
                l[i][j] = (a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / d;
            }
        }
        Some(Cholesky5(l))
    }

    fn solve(&self, b: &Interior) -> Interior {
        let l = &self.0;
        let mut y = *b;
        for i in 0..INTERIOR {
            y[i] = (y[i] - (0..i).map(|k| l[i][k] * y[k]).sum::<f64>()) / l[i][i];
        }
        for i in (0..INTERIOR).rev() {
            y[i] = (y[i] - (i + 1..INTERIOR).map(|k| l[k][i] * y[k]).sum::<f64>()) / l[i][i];
        }
        y
    }
}

/// The interior block K_II of an 11 × 11 Hessian.
fn interior_block(k: &Matrix11) -> [[f64; INTERIOR]; INTERIOR] {
    std::array::from_fn(|i| std::array::from_fn(|j| k[FIRST_INTERIOR + i][FIRST_INTERIOR + j]))
}

/// The condensation G = −K_II⁻¹ K_Iq (dz_I = G dq) of the Hessian `k`, with `chol` the
/// factor of its interior block.
fn condensation_of(k: &Matrix11, chol: &Cholesky5) -> [Vector6; INTERIOR] {
    let mut g = [[0.0; 6]; INTERIOR];
    for j in 0..6 {
        let col: Interior = std::array::from_fn(|i| -k[FIRST_INTERIOR + i][j]);
        let x = chol.solve(&col);
        for i in 0..INTERIOR {
            g[i][j] = x[i];
        }
    }
    g
}

/// Nodal part of the consistent load (N, N m) of a uniform load `q` (N/m per reference
/// length, in the +w direction, downwards) on an element of length `h` (m): the quintic's
/// nodal functions are the Hermite cubics, so this is [`crate::frame::uniform_load`].
pub fn uniform_load(h: f64, q: f64) -> Vector6 {
    super::uniform_load(h, q)
}

/// Interior part of the consistent load (N) of a uniform load `q` (N/m per reference
/// length, +w) on an element of length `h` (m), in the order of [`Interior`]: q h ∫B₁ dξ =
/// q h/30 on β₁; nothing on β₂ (odd about the middle) or on the axial α.
pub fn interior_load(h: f64, q: f64) -> Interior {
    [0.0, 0.0, 0.0, q * h / 30.0, 0.0]
}

/// Everything the element gives at one state, its interior at equilibrium (condensed).
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Mean stretch s₀ = ∫s dξ: current length over reference length.
    pub mean_stretch: f64,
    /// Mean axial force EA ε₀ (N), tension positive.
    pub axial_force_n: f64,
    /// Axial force of the element's cubic strain field at its two ends, ξ = 0 and 1 (N):
    /// EA Σₖ εₖ Pₖ(∓1).
    pub axial_force_ends_n: [f64; 2],
    /// Mean cosine of the slope angle over the element, ∫ a/s dξ.
    pub mean_cosine: f64,
    /// The interior unknowns (α₁, α₂, α₃, β₁, β₂) (m) at which ∂U/∂z_I = l_I.
    pub interior: Interior,
    /// Strain energy U at that interior (J). The condensed potential, whose gradient is
    /// `force`, is U − l_I·z_I with l_I from [`interior_load`].
    pub energy_j: f64,
    /// Internal nodal force ∂U/∂q at the interior equilibrium (N, N m for θ), the nodal
    /// load not included.
    pub force: Vector6,
    /// d(force)/dρ at fixed nodal values, the interior following its equilibrium with the
    /// load changing at `load_rho_n_m` (N per unit of ρ; N m for θ).
    pub force_rho: Vector6,
    /// The condensed tangent K_qq − K_qI K_II⁻¹ K_Iq (N/m, N, N m), when asked for.
    pub tangent: Option<Matrix6>,
}

/// Largest number of interior Newton iterations before the element reports failure (NaN).
const MAX_NEWTON: usize = 30;

/// A start for the interior Newton: β = 0, and the α that cancel the stretch's Legendre
/// moments s₁..s₃ of the nodal field, since ∂sₖ/∂αⱼ ≈ δₖⱼ t̄ₓ/h.
fn predictor(h: f64, q: &Vector6, sec: &Section) -> Interior {
    let f = full(h, &with_interior(q, &[0.0; INTERIOR]), sec, false);
    let c = h / f.cos_bar;
    [
        -f.moments[1] * c,
        -f.moments[2] * c,
        -f.moments[3] * c,
        0.0,
        0.0,
    ]
}

/// The interior at equilibrium ∂U/∂z_I = `load`, and the element evaluated there with its
/// Hessian.
///
/// The membrane dominates K_II (≈ EA/h on the α), so the equations are nearly linear and
/// Newton converges quadratically from the predictor. Once a step's energy, δzᵀK_II δz, is
/// below 10⁻¹⁶ of the element's energy scale (zᵀK_II z + U), the step is 10⁻⁸ of the
/// interior and the residual after it at round-off, so that evaluation is the one returned;
/// an absolute floor, the energy of a 10⁻¹⁵ strain, ends it on a stress-free element.
/// A K_II that is not positive definite (a compressed element), a non-finite residual or no
/// convergence gives a NaN interior, and with it NaN results that the caller detects.
fn at_interior_equilibrium(
    h: f64,
    q: &Vector6,
    sec: &Section,
    load: &Interior,
    start: Option<&Interior>,
) -> (Interior, Full) {
    let mut zi = match start {
        Some(s) => *s,
        None => predictor(h, q, sec),
    };
    // the energy of a strain and a turning of 10⁻¹⁵ (1/m for χ h): below it, a step is
    // round-off (a stress-free element has no energy scale of its own)
    let floor =
        1e-30 * (sec.axial_rigidity_n * h + sec.flexural_rigidity_nm2 / (sec.stretch_ratio() * h));
    // Π(z_I) = U − l_I·z_I, which the interior minimises where the element is in tension
    let potential = |z: &Interior| -> f64 {
        let f = full(h, &with_interior(q, z), sec, false);
        f.energy - z.iter().zip(load).map(|(a, b)| a * b).sum::<f64>()
    };
    let mut converged = false;
    let mut pi = potential(&zi);
    for _ in 0..MAX_NEWTON {
        let f = full(h, &with_interior(q, &zi), sec, true);
        let k = f.hess.as_ref().expect("Hessian asked for");
        let mut kii = interior_block(k);
        let g: Interior = std::array::from_fn(|i| f.grad[FIRST_INTERIOR + i] - load[i]);
        if !g.iter().all(|x| x.is_finite()) || !pi.is_finite() {
            break;
        }
        // far from the equilibrium a part of the element can be in compression and K_II
        // indefinite: the step is then taken on K_II + μ·diag(K_II) (Levenberg–Marquardt),
        // μ raised until that is definite
        let scale: [f64; INTERIOR] = std::array::from_fn(|i| kii[i][i].abs());
        let mut mu = 0.0;
        let chol = loop {
            if let Some(c) = Cholesky5::new(&kii) {
                break Some(c);
            }
            let next = if mu == 0.0 { 1e-8 } else { 10.0 * mu };
            if next > 1e8 {
                break None;
            }
            for i in 0..INTERIOR {
                kii[i][i] += (next - mu) * scale[i].max(f64::MIN_POSITIVE);
            }
            mu = next;
        };
        let Some(chol) = chol else {
            break;
        };
        let step = chol.solve(&g);
        let decrement: f64 = step.iter().zip(&g).map(|(s, r)| s * r).sum();
        let kz: f64 = (0..INTERIOR)
            .map(|i| zi[i] * (0..INTERIOR).map(|j| kii[i][j] * zi[j]).sum::<f64>())
            .sum();
        if mu == 0.0 && decrement <= 1e-16 * (kz + f.energy) + floor {
            // a full step this small is the last: the residual after it is round-off
            for i in 0..INTERIOR {
                zi[i] -= step[i];
            }
            converged = true;
            break;
        }
        if mu == 0.0 && decrement <= 1e-8 * (kz + f.energy) {
            // in Newton's quadratic range, where Π changes by less than its round-off
            for i in 0..INTERIOR {
                zi[i] -= step[i];
            }
            pi = potential(&zi);
            continue;
        }
        // backtrack until Π decreases (a full Newton step near the equilibrium)
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            let trial: Interior = std::array::from_fn(|i| zi[i] - t * step[i]);
            let p = potential(&trial);
            if p.is_finite() && p <= pi {
                zi = trial;
                pi = p;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            // no decrease along a descent direction: Π is at its round-off floor
            converged = mu == 0.0;
            break;
        }
    }
    if !converged {
        zi = [f64::NAN; INTERIOR];
    }
    let f = full(h, &with_interior(q, &zi), sec, true);
    (zi, f)
}

/// Evaluates the element of reference length `h` (m) at nodal values `q` (m, rad) under a
/// uniform load `load_n_m` (N/m per reference length, +w) whose derivative with respect to
/// the stretch ratio is `load_rho_n_m` (N/m; the weight per reference length of a conductor
/// of weight w₀ per unstretched length is w₀ρ, so this is w₀), with its interior at
/// equilibrium (condensed; see the module docs).
///
/// The interior Newton starts from `start` (an earlier interior of this element, m) or, with
/// `None`, from a predictor. A compressed element (K_II not positive definite) or a
/// non-finite state gives NaN in every result.
pub fn evaluate(
    h: f64,
    q: &Vector6,
    sec: &Section,
    load_n_m: f64,
    load_rho_n_m: f64,
    tangent: bool,
    start: Option<&[f64; 5]>,
) -> Response {
    let load = interior_load(h, load_n_m);
    let (zi, f) = at_interior_equilibrium(h, q, sec, &load, start);
    let k = f.hess.as_ref().expect("Hessian asked for");
    let force: Vector6 = std::array::from_fn(|i| f.grad[i]);
    // dz_I/dρ = K_II⁻¹(dl_I/dρ − ∂g_I/∂ρ), then dF/dρ = ∂F/∂ρ + K_qI dz_I/dρ
    let (force_rho, tangent) = match Cholesky5::new(&interior_block(k)) {
        Some(chol) => {
            let load_rho = interior_load(h, load_rho_n_m);
            let rhs: Interior =
                std::array::from_fn(|i| load_rho[i] - f.grad_rho[FIRST_INTERIOR + i]);
            let dzi = chol.solve(&rhs);
            let force_rho: Vector6 = std::array::from_fn(|i| {
                f.grad_rho[i]
                    + (0..INTERIOR)
                        .map(|m| k[i][FIRST_INTERIOR + m] * dzi[m])
                        .sum::<f64>()
            });
            let tangent = tangent.then(|| {
                let g = condensation_of(k, &chol);
                std::array::from_fn(|i| {
                    std::array::from_fn(|j| {
                        k[i][j]
                            + (0..INTERIOR)
                                .map(|m| k[i][FIRST_INTERIOR + m] * g[m][j])
                                .sum::<f64>()
                    })
                })
            });
            (force_rho, tangent)
        }
        None => ([f64::NAN; 6], tangent.then_some([[f64::NAN; 6]; 6])),
    };
    let ea = sec.axial_rigidity_n;
    let e = &f.eps;
    Response {
        mean_stretch: 1.0 + f.moments[0],
        axial_force_n: ea * e[0],
        axial_force_ends_n: [
            ea * (e[0] - e[1] + e[2] - e[3]),
            ea * (e[0] + e[1] + e[2] + e[3]),
        ],
        mean_cosine: f.cos_bar,
        interior: zi,
        energy_j: f.energy,
        force,
        force_rho,
        tangent,
    }
}

/// The element's consistent mass (kg, kg m, kg m²) for mass `mu` (kg/m) per reference
/// length, in the local order of [`Vector11`]: ∫ μ NᵢNⱼ dX of the quintic w (the taut
/// quintic's mass on [`TRANSVERSE`]) and of the quartic u ([`axial_shape`] on [`AXIAL`]),
/// no u–w coupling. It does not depend on the state (the unknowns are displacements of
/// material points). Integrated by [`gauss6`], exact for these degree ≤ 10 products.
pub fn mass(h: f64, mu: f64) -> Matrix11 {
    let mut m = [[0.0; LOCAL]; LOCAL];
    for (xi, wg) in gauss6() {
        let (nw, nu) = (taut::shape(xi, h), axial_shape(xi));
        let c = mu * h * wg;
        for (i, &p) in TRANSVERSE.iter().enumerate() {
            for (j, &r) in TRANSVERSE.iter().enumerate() {
                m[p][r] += c * nw[i] * nw[j];
            }
        }
        for (i, &p) in AXIAL.iter().enumerate() {
            for (j, &r) in AXIAL.iter().enumerate() {
                m[p][r] += c * nu[i] * nu[j];
            }
        }
    }
    m
}

/// One Gauss point of a [`Linearisation`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct PointData {
    /// Unit tangent (t_x, t_y) and 1/s.
    tx: f64,
    ty: f64,
    inv_s: f64,
    /// Axial force N(ξ_g) of the cubic strain field (N).
    n: f64,
    /// P₀..P₃ at the point.
    p: [f64; 4],
    /// The turning rate, its gradient and Hessian in (a, b, a', b').
    chi: f64,
    g: [f64; 4],
    hess: [[f64; 4]; 4],
}

/// Per Gauss point, the perturbation (δa, δb, δa', δb') of a perturbation `dz`, formed from
/// first differences (the chord of u, the chord (w₂ − w₁)/h, θ₁ and θ₂), so that a smooth
/// `dz` loses no digits to the cancellation of entries of size EA/h and N/h.
fn perturbation(h: f64, dz: &Vector11) -> [[f64; 4]; POINTS] {
    let du = (dz[3] - dz[0]) / h;
    let chord = (dz[4] - dz[1]) / h;
    let (t1, t2) = (dz[2], dz[5]);
    let (b1, b2) = (dz[9], dz[10]);
    std::array::from_fn(|g| {
        let xi = gauss6()[g].0;
        let (p, dp) = legendre(xi);
        let (d1, d2) = (taut::shape_dx(xi, h), taut::shape_dxx(xi, h));
        let x2 = xi * xi;
        let db = 6.0 * (xi - x2) * chord
            + (1.0 - 4.0 * xi + 3.0 * x2) * t1
            + (3.0 * x2 - 2.0 * xi) * t2
            + d1[4] * b1
            + d1[5] * b2;
        let dbp = ((6.0 - 12.0 * xi) * chord - (4.0 - 6.0 * xi) * t1 - (2.0 - 6.0 * xi) * t2) / h
            + d2[4] * b1
            + d2[5] * b2;
        [
            du + (dz[6] * p[1] + dz[7] * p[2] + dz[8] * p[3]) / h,
            db,
            2.0 * (dz[6] * dp[1] + dz[7] * dp[2] + dz[8] * dp[3]) / (h * h),
            dbp,
        ]
    })
}

/// What the dynamics needs of one element about a converged static state: the uncondensed
/// tangent, the mass, and the data to evaluate the tangent quadratic form of many
/// perturbations cheaply and without cancellation.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearisation {
    /// Reference length h (m).
    pub h: f64,
    /// Mean axial force EA ε₀ (N).
    pub axial_force_n: f64,
    /// Axial force of the static strain field at ξ = 0 and 1 (N).
    pub axial_force_ends_n: [f64; 2],
    /// EA/ρ (N): the axial stiffness per unit of reference strain.
    pub axial_stiffness_n: f64,
    /// EI₀/ρ (N m²): the bending rigidity per reference length.
    pub flexural_rigidity_nm2: f64,
    /// The tangent stiffness with the interior as unknowns (N/m, N, N m), in the local
    /// order of [`Vector11`]: what a dynamic system that keeps them assembles.
    pub tangent: Matrix11,
    /// The static condensation of the interior, dz_I = G dq (m per unit of each nodal
    /// unknown), G = −K_II⁻¹K_Iq; NaN where K_II is not positive definite.
    pub condensation: [Vector6; INTERIOR],
    /// The static axial force's Legendre components EA ε₀..EA ε₃ (N).
    force_components_n: [f64; 4],
    /// The static turning rate at ξ = 0 and 1 (1/m).
    end_chi: [f64; 2],
    points: [PointData; POINTS],
}

impl Linearisation {
    /// The linearisation of the element of reference length `h` (m) at nodal values `q`
    /// and interior `interior` (m), as [`evaluate`] returned them at a converged static
    /// state, for the section `sec`.
    pub fn new(h: f64, q: &Vector6, interior: &Interior, sec: &Section) -> Linearisation {
        let z = with_interior(q, interior);
        let f = full(h, &z, sec, true);
        let tangent = f.hess.expect("Hessian asked for");
        let condensation = Cholesky5::new(&interior_block(&tangent))
            .map_or([[f64::NAN; 6]; INTERIOR], |chol| {
                condensation_of(&tangent, &chol)
            });
        let ea = sec.axial_rigidity_n;
        let e = f.eps;
        let chord = (z[3] - z[0]) / h;
        // a, b, a', b' of the static state at ξ
        let state = |xi: f64| {
            let r = point_rows(xi, h);
            let (p, _) = legendre(xi);
            let up = chord + (z[6] * p[1] + z[7] * p[2] + z[8] * p[3]) / h;
            (1.0 + up, dot(&r[1], &z), dot(&r[2], &z), dot(&r[3], &z), p)
        };
        let points = std::array::from_fn(|g| {
            let (xi, _) = gauss6()[g];
            let (a, b, ap, bp, p) = state(xi);
            let s = (a * a + b * b).sqrt();
            let (chi, gc, hc) = turning_rate(a, b, ap, bp);
            PointData {
                tx: a / s,
                ty: b / s,
                inv_s: 1.0 / s,
                n: ea * (0..4).map(|k| e[k] * p[k]).sum::<f64>(),
                p,
                chi,
                g: gc,
                hess: hc,
            }
        });
        let end_chi = [0.0, 1.0].map(|xi| {
            let (a, b, ap, bp, _) = state(xi);
            turning_rate(a, b, ap, bp).0
        });
        let rho = sec.stretch_ratio();
        Linearisation {
            h,
            axial_force_n: ea * e[0],
            axial_force_ends_n: [
                ea * (e[0] - e[1] + e[2] - e[3]),
                ea * (e[0] + e[1] + e[2] + e[3]),
            ],
            axial_stiffness_n: ea / rho,
            flexural_rigidity_nm2: sec.flexural_rigidity_nm2 / rho,
            tangent,
            condensation,
            force_components_n: e.map(|ek| ea * ek),
            end_chi,
            points,
        }
    }

    /// The tangent bilinear form of two perturbations given per Gauss point as
    /// (δa, δb, δa', δb').
    fn bilinear(&self, x: &[[f64; 4]; POINTS], y: &[[f64; 4]; POINTS]) -> f64 {
        let mut xm = [0.0; 4];
        let mut ym = [0.0; 4];
        let mut geometric = 0.0;
        let mut bending = 0.0;
        for (g, ((_, wg), p)) in gauss6().into_iter().zip(&self.points).enumerate() {
            let (xv, yv) = (x[g], y[g]);
            let sx = p.tx * xv[0] + p.ty * xv[1];
            let sy = p.tx * yv[0] + p.ty * yv[1];
            for k in 0..4 {
                let c = (2 * k + 1) as f64 * wg * p.p[k];
                xm[k] += c * sx;
                ym[k] += c * sy;
            }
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
        let inv = [1.0, 1.0 / 3.0, 1.0 / 5.0, 1.0 / 7.0];
        let membrane: f64 = (0..4).map(|k| xm[k] * ym[k] * inv[k]).sum();
        self.h
            * (self.axial_stiffness_n * membrane + geometric + self.flexural_rigidity_nm2 * bending)
    }

    /// dzᵀ K_T dz of the uncondensed tangent (J, ×2) for a perturbation `dz` in the order of
    /// [`Vector11`], evaluated from its stretch, normal slope and turning rate at the Gauss
    /// points (formed from first differences) rather than from K_T's entries, which cancel
    /// for a smooth `dz`.
    pub fn energy(&self, dz: &Vector11) -> f64 {
        let x = perturbation(self.h, dz);
        self.bilinear(&x, &x)
    }

    /// The element's consistent mass for mass `mu` (kg/m) per reference length: [`mass`].
    pub fn mass(&self, mu: f64) -> Matrix11 {
        mass(self.h, mu)
    }

    /// The static state's turning rate (1/m) at the element's left (`left`) or right end
    /// node, χ = b'/a of the quintic w and quartic u there.
    pub fn end_turning_rate(&self, left: bool) -> f64 {
        self.end_chi[usize::from(!left)]
    }

    /// The static state's unit tangent (t_x, t_y) at the element's Gauss point nearest its
    /// left (`left`) or right end.
    pub fn end_tangent(&self, left: bool) -> (f64, f64) {
        let p = &self.points[if left { 0 } else { POINTS - 1 }];
        (p.tx, p.ty)
    }

    /// The static axial force (N) of the element's cubic strain field at ξ ∈ [0, 1].
    pub fn axial_force_at_n(&self, xi: f64) -> f64 {
        let (p, _) = legendre(xi);
        (0..4).map(|k| self.force_components_n[k] * p[k]).sum()
    }

    /// The axial strain u' (of the reference length) of a perturbation `dz` at the
    /// element's left (`left`) or right end: ((u₂ − u₁) + Σₖ αₖPₖ(∓1))/h.
    pub fn end_axial_strain(&self, dz: &Vector11, left: bool) -> f64 {
        let sign = if left { -1.0 } else { 1.0 };
        (dz[3] - dz[0] + sign * dz[6] + dz[7] + sign * dz[8]) / self.h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sloped, stretched, bent element in tension: slopes ≈ 0.2, strain ≈ 6·10⁻³.
    fn sample_state() -> (f64, Vector6, Section) {
        let h = 0.6;
        let q = [0.013, 0.31, 0.21, 0.019, 0.42, 0.16];
        let sec = Section {
            axial_rigidity_n: 2.0e5,
            flexural_rigidity_nm2: 35.0,
            unstretched_excess: 0.02,
        };
        (h, q, sec)
    }

    /// The sample's load (N/m) and its ρ-derivative (N/m).
    const LOAD: (f64, f64) = (30.0, 29.4);

    fn sample_interior() -> Interior {
        [2e-3, -1e-3, 5e-4, 0.01, -0.004]
    }

    fn direction() -> Vector6 {
        [0.3, -0.7, 0.45, -0.2, 0.9, -0.35]
    }

    fn direction11() -> Vector11 {
        [
            0.3, -0.7, 0.45, -0.2, 0.9, -0.35, 0.02, -0.015, 0.01, 0.25, -0.4,
        ]
    }

    fn dot6(a: &Vector6, b: &Vector6) -> f64 {
        a.iter().zip(b).map(|(x, y)| x * y).sum()
    }

    fn with_excess(sec: &Section, excess: f64) -> Section {
        Section {
            unstretched_excess: excess,
            ..*sec
        }
    }

    /// Taylor test: the remainder of a first-order expansion falls as ε² when the
    /// derivative is right (and only as ε when it is wrong).
    fn taylor_remainders(f: impl Fn(f64) -> f64, slope: f64) -> Vec<f64> {
        let f0 = f(0.0);
        [1e-3, 5e-4, 2.5e-4, 1.25e-4]
            .iter()
            .map(|&e| (f(e) - f0 - e * slope).abs())
            .collect()
    }

    fn assert_second_order(r: &[f64], what: &str) {
        let n = r.len();
        let order = (r[n - 2] / r[n - 1]).log2();
        assert!(
            (order - 2.0).abs() < 0.05,
            "{what}: remainders {r:?}, observed order {order} is not 2"
        );
    }

    fn to_vecs<const N: usize>(a: &[[f64; N]; N]) -> Vec<Vec<f64>> {
        a.iter().map(|r| r.to_vec()).collect()
    }

    fn max_abs<const N: usize>(a: &[[f64; N]; N]) -> f64 {
        a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()))
    }

    #[test]
    fn gauss_rule_is_exact_to_degree_eleven_and_not_twelve() {
        let g = gauss6();
        assert!((g.iter().map(|(_, w)| w).sum::<f64>() - 1.0).abs() < 1e-15);
        for p in 0..=11 {
            let s: f64 = g.iter().map(|(x, w)| w * x.powi(p)).sum();
            assert!((s - 1.0 / (p as f64 + 1.0)).abs() < 1e-15, "degree {p}");
        }
        // six points are the fewest for the degree-10 mass: the rule is no more than that
        let s: f64 = g.iter().map(|(x, w)| w * x.powi(12)).sum();
        assert!((s - 1.0 / 13.0).abs() > 1e-8);
    }

    /// Ascending coefficients of (1 − ξ, ξ, φ₁, φ₂, φ₃), φₖ = ∫₀^ξ Pₖ(2t − 1) dt, written out
    /// by hand: the independent statement of the axial functions.
    const AXIAL_COEF: [[f64; 5]; 5] = [
        [1.0, -1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [0.0, -1.0, 1.0, 0.0, 0.0],
        [0.0, 1.0, -3.0, 2.0, 0.0],
        [0.0, -1.0, 6.0, -10.0, 5.0],
    ];

    fn poly_at(c: &[f64; 5], xi: f64) -> f64 {
        c.iter().rev().fold(0.0, |s, a| s * xi + a)
    }

    /// ∫₀¹ p q dξ of two polynomials given by ascending coefficients, exactly.
    fn poly_inner(p: &[f64], q: &[f64]) -> f64 {
        let mut s = 0.0;
        for (m, a) in p.iter().enumerate() {
            for (n, b) in q.iter().enumerate() {
                s += a * b / (m + n + 1) as f64;
            }
        }
        s
    }

    fn derivative(c: &[f64; 5]) -> [f64; 4] {
        std::array::from_fn(|m| (m + 1) as f64 * c[m + 1])
    }

    #[test]
    fn axial_functions_are_the_integrals_of_the_legendre_polynomials() {
        for xi in [0.0, 0.13, 0.5, 0.77, 1.0] {
            let n = axial_shape(xi);
            for k in 0..5 {
                assert!(
                    (n[k] - poly_at(&AXIAL_COEF[k], xi)).abs() < 1e-15,
                    "{k} at {xi}"
                );
            }
            // their derivatives in ξ are P₁, P₂, P₃ at 2ξ − 1
            let (p, _) = legendre(xi);
            for k in 1..4 {
                let d = poly_at(
                    &{
                        let d = derivative(&AXIAL_COEF[k + 1]);
                        [d[0], d[1], d[2], d[3], 0.0]
                    },
                    xi,
                );
                assert!((d - p[k]).abs() < 1e-14);
            }
        }
        // the bubbles vanish at both nodes
        for xi in [0.0, 1.0] {
            assert!(axial_shape(xi)[2..].iter().all(|v| v.abs() < 1e-15));
        }
    }

    #[test]
    fn full_element_gradient_hessian_and_rho_derivative_are_exact() {
        let (h, q, sec) = sample_state();
        let z = with_interior(&q, &sample_interior());
        let d = direction11();
        let base = full(h, &z, &sec, true);
        let at = |e: f64| {
            let ze: Vector11 = std::array::from_fn(|i| z[i] + e * d[i]);
            full(h, &ze, &sec, false)
        };
        assert_second_order(
            &taylor_remainders(|e| at(e).energy, dot(&base.grad, &d)),
            "energy",
        );
        let k = base.hess.unwrap();
        for i in 0..LOCAL {
            assert_second_order(
                &taylor_remainders(|e| at(e).grad[i], dot(&k[i], &d)),
                &format!("gradient {i}"),
            );
            let at_rho = |e: f64| {
                full(
                    h,
                    &z,
                    &with_excess(&sec, sec.unstretched_excess + 0.01 * e),
                    false,
                )
                .grad[i]
            };
            assert_second_order(
                &taylor_remainders(at_rho, 0.01 * base.grad_rho[i]),
                &format!("ρ-derivative {i}"),
            );
        }
    }

    #[test]
    fn condensed_element_force_tangent_and_rho_derivative_are_exact() {
        let (h, q, sec) = sample_state();
        let (load, load_rho) = LOAD;
        let d = direction();
        let base = evaluate(h, &q, &sec, load, load_rho, true, None);
        assert!(
            base.axial_force_n > 500.0,
            "in tension: {}",
            base.axial_force_n
        );
        let li = interior_load(h, load);
        let at = |e: f64| {
            let qe: Vector6 = std::array::from_fn(|i| q[i] + e * d[i]);
            evaluate(h, &qe, &sec, load, load_rho, false, None)
        };
        // the condensed potential U − l_I·z_I has the nodal force as its gradient
        let potential =
            |r: &Response| r.energy_j - r.interior.iter().zip(&li).map(|(z, l)| z * l).sum::<f64>();
        assert_second_order(
            &taylor_remainders(|e| potential(&at(e)), dot6(&base.force, &d)),
            "condensed potential",
        );
        let k = base.tangent.unwrap();
        for i in 0..6 {
            assert_second_order(
                &taylor_remainders(|e| at(e).force[i], dot6(&k[i], &d)),
                &format!("condensed force {i}"),
            );
            // ρ and the load together: the load per reference length is w₀ρ
            let at_rho = |e: f64| {
                let s = with_excess(&sec, sec.unstretched_excess + 0.01 * e);
                evaluate(h, &q, &s, load + 0.01 * e * load_rho, load_rho, false, None).force[i]
            };
            assert_second_order(
                &taylor_remainders(at_rho, 0.01 * base.force_rho[i]),
                &format!("condensed ρ-derivative {i}"),
            );
        }
    }

    #[test]
    fn the_interior_is_at_equilibrium_and_the_tangent_is_its_schur_complement() {
        let (h, q, sec) = sample_state();
        let (load, load_rho) = LOAD;
        let r = evaluate(h, &q, &sec, load, load_rho, true, None);
        let li = interior_load(h, load);
        let f = full(h, &with_interior(&q, &r.interior), &sec, true);
        let scale = r.force.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..INTERIOR {
            let g = f.grad[FIRST_INTERIOR + i] - li[i];
            assert!(
                g.abs() < 1e-12 * scale,
                "interior residual {i}: {g} (scale {scale})"
            );
        }
        // the Schur complement formed here by Gaussian elimination
        let k = f.hess.unwrap();
        let kii: Vec<Vec<f64>> = (0..INTERIOR)
            .map(|i| (0..INTERIOR).map(|j| k[6 + i][6 + j]).collect())
            .collect();
        let kt = r.tangent.unwrap();
        for j in 0..6 {
            let x =
                crate::dense_test::solve(kii.clone(), (0..INTERIOR).map(|i| k[6 + i][j]).collect());
            for i in 0..6 {
                let schur = k[i][j] - (0..INTERIOR).map(|m| k[i][6 + m] * x[m]).sum::<f64>();
                assert!(
                    (schur - kt[i][j]).abs() < 1e-11 * max_abs(&kt),
                    "{i},{j}: {schur} vs {}",
                    kt[i][j]
                );
            }
        }
        // the linearisation's condensation: the interior follows dq with no force on it,
        // and the tangent energy of that motion is the condensed one
        let lin = Linearisation::new(h, &q, &r.interior, &sec);
        let dq = direction();
        let dz: Vector11 = std::array::from_fn(|i| {
            if i < FIRST_INTERIOR {
                dq[i]
            } else {
                dot6(&lin.condensation[i - FIRST_INTERIOR], &dq)
            }
        });
        for i in FIRST_INTERIOR..LOCAL {
            let row = dot(&lin.tangent[i], &dz);
            assert!(row.abs() < 1e-10 * max_abs(&kt), "interior row {i}: {row}");
        }
        let condensed: f64 = (0..6).map(|i| dq[i] * dot6(&kt[i], &dq)).sum();
        assert!((lin.energy(&dz) - condensed).abs() < 1e-10 * condensed.abs());
        // the condensed potential is stationary, and a minimum, in the interior
        let potential = |zi: &Interior| {
            full(h, &with_interior(&q, zi), &sec, false).energy
                - zi.iter().zip(&li).map(|(z, l)| z * l).sum::<f64>()
        };
        let dir = [1e-5, -2e-5, 1e-5, 3e-4, 2e-4];
        let shifted = |t: f64| -> Interior { std::array::from_fn(|i| r.interior[i] + t * dir[i]) };
        let (p0, pp, pm) = (
            potential(&r.interior),
            potential(&shifted(1.0)),
            potential(&shifted(-1.0)),
        );
        assert!(pp > p0 && pm > p0, "{p0} {pp} {pm}");
        assert!(((pp - p0) / (pm - p0) - 1.0).abs() < 1e-3, "{p0} {pp} {pm}");
        // a start at the solution, or at zero, gives the same element
        for start in [r.interior, [0.0; INTERIOR]] {
            let again = evaluate(h, &q, &sec, load, load_rho, false, Some(&start));
            for i in 0..6 {
                assert!((again.force[i] - r.force[i]).abs() < 1e-12 * scale);
            }
        }
    }

    #[test]
    fn a_compressed_or_non_finite_element_reports_nan_and_does_not_panic() {
        let (h, _, sec) = sample_state();
        // a straight chord compressed by 1 %, no bending rigidity: K_II is indefinite
        let sec = Section {
            flexural_rigidity_nm2: 0.0,
            ..with_excess(&sec, 0.01)
        };
        let r = evaluate(
            h,
            &[0.0, 0.0, 0.01, 0.0, 0.0, -0.01],
            &sec,
            0.0,
            0.0,
            true,
            None,
        );
        assert!(r.force.iter().any(|f| f.is_nan()), "{:?}", r.force);
        let (h, q, sec) = sample_state();
        let mut bad = q;
        bad[4] = f64::NAN;
        let r = evaluate(h, &bad, &sec, LOAD.0, LOAD.1, true, None);
        assert!(r.force.iter().all(|f| f.is_nan()) && r.interior.iter().all(|z| z.is_nan()));
    }

    #[test]
    fn straight_chord_is_the_taut_quintic_plus_a_quartic_bar() {
        let (h, ea, ei, t, mu) = (0.37, 3.0e6, 23.0, 910.0, 1.7);
        // EI measured at tension T is EI₀ = EI/(1 + T/EA) on the unstretched conductor
        let sec = Section {
            axial_rigidity_n: ea,
            flexural_rigidity_nm2: ei / (1.0 + t / ea),
            unstretched_excess: -(t / ea) / (1.0 + t / ea),
        };
        let rho = sec.stretch_ratio();
        // the chord as reference (a = 1), then a further uniform stretch a = 1 + 10⁻³
        for stretch in [0.0, 1e-3] {
            let q = [0.02, 0.0, 0.0, 0.02 + stretch * h, 0.0, 0.0];
            let r = evaluate(h, &q, &sec, 0.0, 0.0, false, None);
            assert!(
                r.interior.iter().all(|z| z.abs() < 1e-15),
                "{:?}",
                r.interior
            );
            let a = 1.0 + stretch;
            let n = ea * ((a - 1.0) - sec.unstretched_excess) / rho;
            assert!((r.axial_force_n - n).abs() < 1e-9 * n);
            let lin = Linearisation::new(h, &q, &r.interior, &sec);
            let k = lin.tangent;
            // w: the taut quintic with tension N/a and rigidity EI₀/(ρa²) (EI at a = 1)
            let kw = taut::stiffness(h, sec.flexural_rigidity_nm2 / (rho * a * a), n / a);
            if stretch == 0.0 {
                let kw_ei = taut::stiffness(h, ei, t);
                assert!(
                    (0..6)
                        .all(|i| (0..6)
                            .all(|j| (kw[i][j] - kw_ei[i][j]).abs() < 1e-12 * max_abs(&kw)))
                );
            }
            for (i, &p) in TRANSVERSE.iter().enumerate() {
                for (j, &s) in TRANSVERSE.iter().enumerate() {
                    assert!((k[p][s] - kw[i][j]).abs() < 1e-9 * max_abs(&kw), "{p},{s}");
                }
                for &s in &AXIAL {
                    assert!(k[p][s].abs() < 1e-9 * max_abs(&kw), "w-u {p},{s}");
                }
            }
            // u: the quartic bar, ∫ (EA/ρ) Nᵢ'Nⱼ' dX, exactly
            let (mw, m) = (taut::mass(h, mu), lin.mass(mu));
            for (i, &p) in AXIAL.iter().enumerate() {
                for (j, &s) in AXIAL.iter().enumerate() {
                    let di = derivative(&AXIAL_COEF[i]);
                    let dj = derivative(&AXIAL_COEF[j]);
                    let bar = ea / rho / h * poly_inner(&di, &dj);
                    assert!((k[p][s] - bar).abs() < 1e-12 * ea / h, "{p},{s}");
                    let m_bar = mu * h * poly_inner(&AXIAL_COEF[i], &AXIAL_COEF[j]);
                    assert!((m[p][s] - m_bar).abs() < 1e-15 * mu * h, "mass {p},{s}");
                }
                for &s in &TRANSVERSE {
                    assert_eq!(m[p][s], 0.0);
                }
            }
            for (i, &p) in TRANSVERSE.iter().enumerate() {
                for (j, &s) in TRANSVERSE.iter().enumerate() {
                    assert!((m[p][s] - mw[i][j]).abs() < 1e-15 * mu * h, "mass {p},{s}");
                }
            }
        }
    }

    #[test]
    fn rigid_motions_carry_no_energy_and_the_free_element_has_the_right_zero_modes() {
        let (h, _, sec) = sample_state();
        let sec = with_excess(&sec, 0.0);
        // a finite rotation by φ about node 1 plus a translation
        let phi: f64 = 0.3;
        let (cx, cy) = (0.2, -0.1);
        let q = [
            cx,
            cy,
            phi.sin(),
            h * (phi.cos() - 1.0) + cx,
            h * phi.sin() + cy,
            phi.sin(),
        ];
        let r = evaluate(h, &q, &sec, 0.0, 0.0, false, None);
        assert!(r.energy_j.abs() < 1e-20, "{}", r.energy_j);
        assert!(r.force.iter().all(|f| f.abs() < 1e-9), "{:?}", r.force);
        // stress-free straight element: two translations and the rotation, no more
        let lin = Linearisation::new(h, &[0.0; 6], &[0.0; INTERIOR], &sec);
        assert_eq!(crate::dense_test::rank(to_vecs(&lin.tangent)), LOCAL - 3);
        // stretched: the tension resists the rotation of the tangent (δzᵀKδz = N h/a per
        // unit rotation, balanced in the exact energy by the force on the second-order
        // shortening), the translations alone stay free
        let sec = with_excess(&sec, -0.004);
        let lin = Linearisation::new(h, &[0.0; 6], &[0.0; INTERIOR], &sec);
        assert_eq!(crate::dense_test::rank(to_vecs(&lin.tangent)), LOCAL - 2);
        let rot = [0.0, 0.0, 1.0, 0.0, h, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let n = lin.axial_force_n;
        assert!(n > 0.0);
        assert!((lin.energy(&rot) - n * h).abs() < 1e-12 * n * h);
        for t in [[1.0, 0.0], [0.0, 1.0]] {
            let dz = [t[0], t[1], 0.0, t[0], t[1], 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
            let kz: f64 = (0..LOCAL).map(|i| dot(&lin.tangent[i], &dz).abs()).sum();
            assert!(kz < 1e-9 * max_abs(&lin.tangent));
            assert!(lin.energy(&dz).abs() < 1e-25);
        }
    }

    #[test]
    fn tangent_energy_is_the_quadratic_form_and_keeps_its_digits() {
        let (h, q, sec) = sample_state();
        let r = evaluate(h, &q, &sec, LOAD.0, LOAD.1, false, None);
        let lin = Linearisation::new(h, &q, &r.interior, &sec);
        let k = &lin.tangent;
        let quad = |dz: &Vector11| -> f64 { (0..LOCAL).map(|i| dz[i] * dot(&k[i], dz)).sum() };
        // random perturbations: the two forms agree to round-off
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..20 {
            let dz: Vector11 = std::array::from_fn(|_| next());
            let (a, b) = (quad(&dz), lin.energy(&dz));
            assert!((a - b).abs() < 1e-12 * a.abs(), "{a} vs {b}");
        }
        // a unit translation plus a 10⁻⁹ deformation: from K's entries (~EA/h) the
        // translation's energy cancels only to round-off, which swamps the deformation's
        let e: Vector11 = std::array::from_fn(|_| 1e-9 * next());
        let mut dz = e;
        for i in [0, 1, 3, 4] {
            dz[i] += 1.0;
        }
        // the deformation as stored in dz (dz − 1 is exact near 1)
        let mut e_stored = dz;
        for i in [0, 1, 3, 4] {
            e_stored[i] -= 1.0;
        }
        let reference = lin.energy(&e_stored);
        assert!((quad(&e_stored) - reference).abs() < 1e-12 * reference);
        let (from_slopes, from_entries) = (lin.energy(&dz), quad(&dz));
        let (good, bad) = (
            (from_slopes - reference).abs() / reference,
            (from_entries - reference).abs() / reference,
        );
        println!("relative error: slopes {good:.1e}, entries {bad:.1e}");
        assert!(good < 1e-12, "{good}");
        assert!(
            bad > 1e3 * good.max(1e-16),
            "entries {bad} vs slopes {good}"
        );
    }

    #[test]
    fn end_values_are_those_of_the_polynomial_fields() {
        let (h, q, sec) = sample_state();
        let r = evaluate(h, &q, &sec, LOAD.0, LOAD.1, false, None);
        let lin = Linearisation::new(h, &q, &r.interior, &sec);
        let z = with_interior(&q, &r.interior);
        // w and u as polynomials in ξ, from the taut quintic's and the hand-written
        // coefficients; their ξ-derivatives over h and h²
        let wv = TRANSVERSE.map(|p| z[p]);
        let w = taut::polynomial(&wv, h);
        let d = |c: &[f64], xi: f64, order: usize| -> f64 {
            (0..c.len())
                .filter(|&m| m >= order)
                .map(|m| {
                    let falling: f64 = (0..order).map(|j| (m - j) as f64).product();
                    c[m] * falling * xi.powi((m - order) as i32)
                })
                .sum()
        };
        let u_coef = |v: &Vector11| -> Vec<f64> {
            (0..5)
                .map(|m| (0..5).map(|k| v[AXIAL[k]] * AXIAL_COEF[k][m]).sum())
                .collect()
        };
        let u = u_coef(&z);
        for (xi, left) in [(0.0, true), (1.0, false)] {
            let a = 1.0 + d(&u, xi, 1) / h;
            let chi = d(&w, xi, 2) / (h * h) / a;
            let got = lin.end_turning_rate(left);
            assert!(
                (got - chi).abs() < 1e-12 * chi.abs(),
                "{left}: {got} vs {chi}"
            );
            let n_end = r.axial_force_ends_n[usize::from(!left)];
            assert!((lin.axial_force_at_n(xi) - n_end).abs() < 1e-12 * n_end.abs());
            let dz = direction11();
            let strain = d(&u_coef(&dz), xi, 1) / h;
            assert!((lin.end_axial_strain(&dz, left) - strain).abs() < 1e-14);
        }
        let mean: f64 = gauss6()
            .iter()
            .map(|(xi, wg)| wg * lin.axial_force_at_n(*xi))
            .sum();
        assert!((mean - r.axial_force_n).abs() < 1e-12 * r.axial_force_n);
        assert_eq!(lin.axial_force_n, r.axial_force_n);
    }

    #[test]
    fn consistent_loads_are_the_integrals_of_the_shape_functions() {
        let (h, q) = (0.7, 13.0);
        let (nodal, interior) = (uniform_load(h, q), interior_load(h, q));
        let mut exact = [0.0; 6];
        for (xi, wg) in gauss6() {
            let n = taut::shape(xi, h);
            for (k, v) in n.iter().enumerate() {
                exact[k] += q * h * wg * v;
            }
        }
        for (k, &p) in [1usize, 2, 4, 5].iter().enumerate() {
            assert!((nodal[p] - exact[k]).abs() < 1e-14 * q * h, "{p}");
        }
        assert!(nodal[0] == 0.0 && nodal[3] == 0.0);
        assert!((interior[3] - exact[4]).abs() < 1e-15 * q * h);
        assert!(exact[5].abs() < 1e-16 * q * h && interior[4] == 0.0);
        assert!(interior[..3].iter().all(|&v| v == 0.0));
    }
}

/// The element alone against the elastic catenary: a static Newton of its own, assembled
/// densely here, on a cable between level pinned supports.
#[cfg(test)]
mod catenary {
    use super::*;
    use crate::frame;
    use crate::statics::closed_form;

    /// A cable of weight `w0` (N/m of unstretched length), span `l` (m), horizontal tension
    /// `hor` (N), axial rigidity `ea` (N), no bending rigidity.
    struct Cable {
        l: f64,
        w0: f64,
        hor: f64,
        ea: f64,
    }

    impl Cable {
        /// The unstretched length L₀ (m) and the midspan sag (m) of the closed form.
        fn closed_form(&self) -> (f64, f64) {
            let (sag, l0) = closed_form::elastic_catenary(self.w0, self.l, self.hor, self.ea);
            (l0, sag)
        }

        /// The exact position (x, y) (m, y downwards) of the point at unstretched arc
        /// length `s` (m) from the left support, and dy/dS: the elastic catenary in
        /// parametric form, with the vertical force V − w₀S and the strain T/EA, y without
        /// cancellation.
        fn exact(&self, s: f64) -> (f64, f64, f64) {
            let (l0, _) = self.closed_form();
            let (h, w0) = (self.hor, self.w0);
            let v = 0.5 * w0 * l0;
            let x = h * s / self.ea + h / w0 * ((v / h).asinh() - ((v - w0 * s) / h).asinh());
            let roots = (h * h + v * v).sqrt() + (h * h + (v - w0 * s).powi(2)).sqrt();
            let y = s * (2.0 * v - w0 * s) * (0.5 / self.ea + 1.0 / roots);
            let vs = v - w0 * s;
            let slope = vs / self.ea + vs / (h * h + vs * vs).sqrt();
            (x, y, slope)
        }

        fn section(&self) -> Section {
            let (l0, _) = self.closed_form();
            Section {
                axial_rigidity_n: self.ea,
                flexural_rigidity_nm2: 0.0,
                unstretched_excess: (l0 - self.l) / self.l,
            }
        }
    }

    /// The equilibrium (u, w, θ) at the `n + 1` nodes of `n` equal elements for the given
    /// unstretched length, by Newton, with the quintic element (`quintic`, then also each
    /// element's interior) or the cubic one ([`crate::frame::evaluate`]).
    fn solve(cable: &Cable, n: usize, quintic: bool) -> (Vec<[f64; 3]>, Vec<Interior>) {
        let sec = cable.section();
        let rho = sec.stretch_ratio();
        let (h, q) = (cable.l / n as f64, cable.w0 * rho);
        let (_, sag) = cable.closed_form();
        let dim = 3 * (n + 1);
        // start from the exact curve at the nodes: with EI = 0 an element has an interior
        // equilibrium only in tension, and the parabola with u = 0 is shorter than the
        // cable near midspan. Newton then finds the discrete equilibrium, whose distance
        // from the exact curve is the discretisation error measured.
        let mut x = vec![0.0; dim];
        for i in 0..=n {
            let xr = cable.l * i as f64 / n as f64;
            let (px, py, slope) = cable.exact(rho * xr);
            x[3 * i] = px - xr;
            x[3 * i + 1] = py;
            x[3 * i + 2] = rho * slope;
        }
        // pinned: u and w held at both supports
        let free: Vec<usize> = (0..dim)
            .filter(|&d| ![0, 1, 3 * n, 3 * n + 1].contains(&d))
            .collect();
        let mut interiors: Vec<Option<Interior>> = vec![None; n];
        for it in 1..=40 {
            let mut r = vec![0.0; dim];
            let mut k = vec![vec![0.0; dim]; dim];
            for e in 0..n {
                let qe: Vector6 = std::array::from_fn(|i| x[3 * e + i]);
                let (force, tangent) = if quintic {
                    let resp = evaluate(h, &qe, &sec, q, cable.w0, true, interiors[e].as_ref());
                    interiors[e] = Some(resp.interior);
                    (resp.force, resp.tangent.unwrap())
                } else {
                    let resp = frame::evaluate(h, &qe, &sec, true);
                    (resp.force, resp.tangent.unwrap())
                };
                let load = uniform_load(h, q);
                for i in 0..6 {
                    r[3 * e + i] += force[i] - load[i];
                    for j in 0..6 {
                        k[3 * e + i][3 * e + j] += tangent[i][j];
                    }
                }
            }
            let kf: Vec<Vec<f64>> = free
                .iter()
                .map(|&i| free.iter().map(|&j| k[i][j]).collect())
                .collect();
            let step = tests_solve(kf, free.iter().map(|&i| -r[i]).collect());
            for (&d, s) in free.iter().zip(&step) {
                x[d] += s;
            }
            assert!(
                step.iter().all(|s| s.is_finite()),
                "no step at iteration {it}"
            );
            let big = step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
            if big <= 1e-13 * sag {
                let nodes = (0..=n).map(|i| [x[3 * i], x[3 * i + 1], x[3 * i + 2]]);
                return (nodes.collect(), interiors.into_iter().flatten().collect());
            }
        }
        panic!("no convergence in 40 Newton iterations");
    }

    fn tests_solve(a: Vec<Vec<f64>>, b: Vec<f64>) -> Vec<f64> {
        crate::dense_test::solve(a, b)
    }

    /// Gravitational acceleration of the dynamic check (m/s²).
    const G: f64 = 9.81;

    /// The lowest `count` in-plane frequencies (Hz) of the cable about its static state on
    /// `n` elements: the quintic's [`Linearisation::tangent`] and [`mass`] with the interior
    /// kept, or the cubic's tangent and mass with its bubble, assembled densely and solved
    /// by [`crate::modal::dense::all_eigenpairs`].
    fn frequencies(cable: &Cable, n: usize, quintic: bool, count: usize) -> Vec<f64> {
        use crate::sparse::{Pattern, SymCsc};
        let (nodes, interiors) = solve(cable, n, quintic);
        let sec = cable.section();
        let h = cable.l / n as f64;
        let mu = cable.w0 * sec.stretch_ratio() / G;
        let per_element = if quintic { INTERIOR } else { 1 };
        let dim = 3 * (n + 1) + per_element * n;
        let mut k = vec![vec![0.0; dim]; dim];
        let mut m = vec![vec![0.0; dim]; dim];
        for e in 0..n {
            let (a, b) = (nodes[e], nodes[e + 1]);
            let qe = [a[0], a[1], a[2], b[0], b[1], b[2]];
            let ids: Vec<usize> = (0..6 + per_element)
                .map(|i| {
                    if i < 6 {
                        3 * e + i
                    } else {
                        3 * (n + 1) + per_element * e + i - 6
                    }
                })
                .collect();
            let rows = |x: &[f64]| x.to_vec();
            let (ke, me): (Vec<Vec<f64>>, Vec<Vec<f64>>) = if quintic {
                let lin = Linearisation::new(h, &qe, &interiors[e], &sec);
                let mm = lin.mass(mu);
                (
                    lin.tangent.iter().map(|r| rows(r)).collect(),
                    mm.iter().map(|r| rows(r)).collect(),
                )
            } else {
                let lin = frame::Linearisation::new(h, &qe, &sec);
                let mm = lin.mass_with_bubble(mu);
                (
                    lin.tangent.iter().map(|r| rows(r)).collect(),
                    mm.iter().map(|r| rows(r)).collect(),
                )
            };
            for (a, &i) in ids.iter().enumerate() {
                for (b, &j) in ids.iter().enumerate() {
                    k[i][j] += ke[a][b];
                    m[i][j] += me[a][b];
                }
            }
        }
        let free: Vec<usize> = (0..dim)
            .filter(|&d| ![0, 1, 3 * n, 3 * n + 1].contains(&d))
            .collect();
        let nf = free.len();
        let pattern = std::sync::Arc::new(Pattern::from_pairs(
            nf,
            (0..nf).flat_map(|i| (0..=i).map(move |j| (i, j))),
        ));
        let (mut ks, mut ms) = (SymCsc::zeros(pattern.clone()), SymCsc::zeros(pattern));
        for i in 0..nf {
            for j in 0..=i {
                ks.add_sym(i, j, k[free[i]][free[j]]);
                ms.add_sym(i, j, m[free[i]][free[j]]);
            }
        }
        let pairs = crate::modal::dense::all_eigenpairs(&ks, &ms).expect("eigenpairs");
        pairs
            .iter()
            .take(count)
            .map(|(l, _)| l.sqrt() / (2.0 * std::f64::consts::PI))
            .collect()
    }

    #[test]
    fn in_plane_frequencies_about_the_sag_converge_fast_and_agree_with_the_cubic() {
        let cable = Cable {
            l: 100.0,
            w0: 15.0,
            hor: 3750.0,
            ea: 1.875e7,
        };
        let count = 4;
        let meshes = [2, 4, 8, 16, 32];
        let f: Vec<Vec<f64>> = meshes
            .iter()
            .map(|&n| frequencies(&cable, n, true, count))
            .collect();
        let reference = &f[meshes.len() - 1];
        let (c1, c2) = (
            frequencies(&cable, 64, false, count),
            frequencies(&cable, 128, false, count),
        );
        for mode in 0..count {
            let errors: Vec<f64> = f[..meshes.len() - 1]
                .iter()
                .map(|fi| (fi[mode] / reference[mode] - 1.0).abs())
                .collect();
            let errors_text: Vec<String> = errors.iter().map(|e| format!("{e:.2e}")).collect();
            // the cubic's h⁴ error on 128 elements, estimated from 64 and 128
            let cubic_err = (c1[mode] - c2[mode]).abs() / 15.0 / c2[mode];
            let diff = (reference[mode] / c2[mode] - 1.0).abs();
            println!(
                "mode {}: {:.10} Hz, quintic errors on {meshes:?}: {errors_text:?}; cubic (128) \
                 {:.10} Hz, its error ≈ {cubic_err:.1e}, difference {diff:.1e}",
                mode + 1,
                reference[mode],
                c2[mode]
            );
            // measured: orders 6.6 to 9.2 from 4 elements on (the cubic's is 4)
            for w in errors[1..].windows(2) {
                let order = (w[0] / w[1]).log2();
                assert!(order > 6.0, "mode {}: {errors:?}, order {order}", mode + 1);
            }
            assert!(errors[3] < 1e-10, "mode {}: {errors:?}", mode + 1);
            // the independent cubic element agrees to within its own error
            assert!(
                diff < 2.0 * cubic_err + 1e-12,
                "mode {}: quintic vs cubic {diff:.2e}, cubic error {cubic_err:.2e}",
                mode + 1
            );
        }
    }

    #[test]
    fn the_sag_converges_to_the_elastic_catenary_as_h6() {
        // 5 % sag on a 100 m span, EA/H = 5000
        let cable = Cable {
            l: 100.0,
            w0: 15.0,
            hor: 3750.0,
            ea: 1.875e7,
        };
        let (l0, sag) = cable.closed_form();
        // the parametric form agrees with the crate's closed form at midspan
        let (xm, ym, _) = cable.exact(0.5 * l0);
        assert!(
            (xm - 50.0).abs() < 1e-12 && (ym - sag).abs() < 1e-13 * sag,
            "{xm} {ym}"
        );
        let rho = l0 / cable.l;
        println!("elements  quintic sag error  max node error  order   cubic sag error");
        let mut errors = Vec::new();
        for n in [2, 4, 8, 16] {
            let (nodes, _) = solve(&cable, n, true);
            let err = (nodes[n / 2][1] - sag).abs() / sag;
            // every node against the exact curve, at its material point S = ρX
            let node_err = (0..=n)
                .map(|i| {
                    let xr = cable.l * i as f64 / n as f64;
                    let (x, y, _) = cable.exact(rho * xr);
                    ((xr + nodes[i][0] - x).abs()).max((nodes[i][1] - y).abs()) / sag
                })
                .fold(0.0f64, f64::max);
            let (cubic, _) = solve(&cable, n, false);
            let cubic_err = (cubic[n / 2][1] - sag).abs() / sag;
            let order = errors.last().map_or(f64::NAN, |&e: &f64| (e / err).log2());
            println!("{n:8}  {err:17.2e}  {node_err:14.2e}  {order:5.1}   {cubic_err:.2e}");
            // the cubic element on the same mesh is thousands of times further off
            assert!(
                1e3 * err < cubic_err,
                "{n}: quintic {err} vs cubic {cubic_err}"
            );
            assert!(
                node_err < 3.0 * err.max(1e-13),
                "{n}: nodes {node_err} vs {err}"
            );
            errors.push(err);
        }
        // measured: order 6 (the cubic's is 4), below 10⁻¹⁰ from 8 elements on
        for w in errors.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!(order > 5.0, "errors {errors:?}: order {order}");
        }
        assert!(errors[2] < 1e-10, "{errors:?}");
    }
}
