//! Exact solution of the span with its devices, by dynamic stiffness: the independent
//! cross-check of the finite-element engine.
//!
//! Nothing here is shared with the finite-element path ([`crate::element`],
//! [`crate::fe`], [`crate::modal`]): only the [`Model`] it reads and, for first
//! guesses, the closed forms of [`crate::analytic`].
//!
//! ## Segments
//!
//! The devices and supports cut the conductor into uniform segments. On a segment at
//! circular frequency ω the amplitude w(x) of EI w'''' − T w'' − m ω² w = 0 is exactly a
//! combination of {cosh αx, sinh αx, cos βx, sin βx} with
//!
//! ```text
//! α² − β² = T/EI,   α² β² = m ω²/EI,   β² = 2q / (R + √(R² + 4q)),  R = T/EI, q = mω²/EI.
//! ```
//!
//! The dynamic stiffness D(ω) of a segment maps its end displacements and rotations
//! u = (w₁, θ₁, w₂, θ₂) to the end forces conjugate to them in the energy
//! ∫(EI w''² + T w'² − mω² w²) dx = uᵀD u, namely
//! (EI w''' − T w', −EI w'') at the left end and (T w' − EI w''', EI w'') at the right. As
//! ω → 0, D tends to the static stiffness, and dD/dω² to minus the mass matrix of the static
//! shapes: D plays the role of K − ω²M, with the same signs (checked in the tests).
//!
//! *Even and odd halves.* With ξ measured from the segment's middle and h = ℓ/2, the even
//! part of w is P cosh αξ + Q cos βξ and the odd part P sinh αξ + Q sin βξ. Each gives a 2 × 2
//! relation between (w, w') and the force pair at ξ = h. Writing a = αh, b = βh,
//! τ = tanh a, s = sin b, c = cos b,
//!
//! ```text
//! Δ = β s + α τ c                 (zero at the segment's even clamped–clamped frequencies)
//! G = α s − β τ c                 (zero at its odd ones)
//! even:  S₁₁ = −EI αβ(α²+β²) τ s/Δ,  S₁₂ = EI αβ G/Δ,    S₂₂ = EI (α²+β²) c/Δ
//! odd:   S₁₁ =  EI αβ(α²+β²) c/G,    S₁₂ = −EI αβ Δ/G,   S₂₂ = EI (α²+β²) τ s/G
//! ```
//!
//! and D is assembled from the two halves (w₁ ± w₂, θ₂ ∓ θ₁ split u into them).
//!
//! *No overflow.* Only tanh a appears, never cosh a or sinh a alone: a real line has
//! αℓ ≈ 1300, where cosh overflows, and here tanh a is 1 and every entry stays finite. Every
//! entry is homogeneous of degree zero in (s, c), so with a complex β (loss factor) s and c
//! are scaled by e^{−|Im b|} without changing D. Interior shapes use cosh αξ / cosh αh and
//! sinh αξ / cosh αh written with e^{−α(h ∓ ξ)} factors, bounded for |ξ| ≤ h.
//!
//! *No cancellation.* For short segments at low frequency G ≈ αβh³(α²+β²)/3 is the
//! difference of two nearly equal terms; it is evaluated as
//! G = αβh [(sin b/b − cos b) + (1 − tanh a/a) cos b], each bracket by its series when its
//! argument is small, so the static limit is reached to full precision.
//!
//! *String.* With EI = 0 only w is a nodal unknown (the clamps do not act) and a segment
//! has even and odd stiffnesses −Tk tan kh and Tk cot kh with k = ω √(m/T).
//!
//! ## Devices
//!
//! A point mass m_i adds −m_i ω² to its node's w–w entry. A suspended absorber (mass m_d,
//! spring k, dashpot c) has the 2 × 2 dynamic stiffness [k*, −k*; −k*, k* − m_dω²] on
//! (w, y), k* = k + iωc; condensing y leaves the point stiffness
//!
//! ```text
//! k_eff(ω) = −k* m_d ω² / (k* − m_d ω²)          (force = k_eff · w)
//! ```
//!
//! on w. For eigenvalues c is ignored (the engine's modes are those of K and M too).
//!
//! A **Stockbridge damper** (clamp mass m_c, two arms) acts on its node's (w, θ). Each arm
//! is the damper's model ([`crate::aeolian::impedance`]): a messenger cantilever of length l
//! and rigidity EI_m(1 + iη) (its static stiffness, exact for a massless messenger; its
//! consistent mass when it has one), a counterweight (m, J, c.g. offset e towards the clamp)
//! on its tip; its matrices are written out here again, independently of the engine's.
//! With A = K_a − ω² M_a on (base w, base θ, tip w, tip θ), condensing the tip leaves
//!
//! ```text
//! S_arm = A_bb − A_bt A_tt⁻¹ A_tb,      θ_base = ±θ (+ for the arm towards +x)
//! ```
//!
//! and the damper adds −m_c ω² on w plus both arms' S_arm, signs applied, at its node.
//! J₀ gains, per arm, the number of negative eigenvalues of the 2 × 2 A_tt (the clamped
//! arm's own frequencies below ω, by Sylvester as for the absorber).
//!
//! ## Devices a hair apart
//!
//! Between two devices δ apart the segment's entries are ~EI/δ³ (and T/δ), while what the
//! modes feel of it is its energy in the motion carried over from one end, ~Tδ and mω²δ.
//! In nodal unknowns an LDLᵀ finds that only as the difference of the large entries and
//! loses it for small δ. So a *short* segment (|α|δ, |β|δ ≤ 1; |k|δ ≤ 1 for the string)
//! is taken in relative coordinates. With the state y = (u, f), u = (w, θ),
//! f = (F, M) = (T w' − EI w''', EI w''), and its transfer matrix Φ over the signed length
//! s from the near end to the far end, y_far = Φ y_near, the far end's unknowns become
//!
//! ```text
//! r = u_far − Φ_uu u_near,    f_near = Φ_uf⁻¹ r,
//! D̃ = σ [ Φ_uuᵀΦ_fu   Φ_fuᵀ        ]     on (u_near, r),  σ = sign s
//!       [ Φ_fu        Φ_ff Φ_uf⁻¹  ]
//! ```
//!
//! (the end forces are −f at the left end and f at the right, as above). Only the r–r block
//! is large; the others are products of transfer entries, with no difference of large
//! numbers: the u–u block is the energy of the carried motion, ≈ diag(−mω²δ, Tδ). Φ is
//! the exponential of the segment's first-order system, summed as a series in variables
//! scaled by δ where every entry is at most 1 (string: cos and sin of kδ).
//!
//! *The count stays exact.* The old unknowns are u = P v with P unit block triangular: each
//! node's own unknowns, plus Φ_uu times the near end's (w, θ) for the far end of a short
//! segment. P is invertible, so the matrix assembled in v, PᵀD(ω)P, is congruent to D(ω)
//! and has the same number of negative pivots (Sylvester). J₀ is unchanged: holding every
//! nodal unknown is u = 0, i.e. v = 0, the same clamped structure, and a short segment
//! contributes 0 to it (its clamped frequencies have βδ > π).
//!
//! A run of short segments hangs from one node with its own coordinates: a support when it
//! touches one (its held unknowns are zero, so the far ends stay free); a run from support
//! to support keeps its longest segment in nodal form. Within a run a node's (w, θ) is a
//! combination of the run's unknowns, so the band widens to the run. The harmonic solve uses
//! the same coordinates (load vector Pᵀf), and the shape on a short segment is carried by
//! Φ from the near end.
//!
//! ## Counting modes: Wittrick–Williams
//!
//! For real ω the number of natural frequencies below ω is
//!
//! ```text
//! J(ω) = J₀(ω) + s{D(ω)}
//! ```
//!
//! where s{D} is the number of negative pivots of an LDLᵀ of the global D(ω) (supports
//! applied, nodes in order along the span, short segments in the relative coordinates
//! above, which keep its inertia) and J₀ counts the frequencies below ω of the
//! structure with every nodal unknown held: the segments clamped at both ends, and each
//! absorber on a fixed base. The latter contributes 1 once ω > √(k/m_d): the condensed
//! pivot k − m_dω² of y has turned negative (Sylvester: the inertia of the full (w, y)
//! matrix is that of k − m_dω² plus that of its Schur complement, the k_eff above).
//!
//! A segment's clamped count is itself obtained from the theorem, one family at a time:
//! held in w but free in θ the segment is pinned–pinned, whose frequencies are exactly
//! β = nπ/ℓ (n odd: even shapes, n even: odd ones), so
//!
//! ```text
//! J_cc,even = #{n ≥ 1: (n − ½)π < βh} − [S₂₂,even < 0]
//! J_cc,odd  = #{n ≥ 1: nπ < βh}       − [S₂₂,odd < 0]
//! ```
//!
//! and for the string #{n ≥ 1: nπ < kℓ}. The counts use the very Δ and G whose zeros are
//! D's poles, so J₀ and s{D} jump together there and J is exact arbitrarily close to a pole.
//!
//! Roots are isolated by bisection on J and then bisected to a relative width of
//! [`ROOT_TOLERANCE`]; a root of multiplicity r is returned r times.
//!
//! ## Harmonic response
//!
//! [`harmonic_displacement`] solves D(ω) u = F in complex arithmetic with a hysteretic loss
//! factor η on the bending stiffness (EI → EI(1 + iη), tension undamped) and the absorbers'
//! own dashpots, and reads the displacement anywhere from the segment's exact shape.
//!
//! The model's uniform tension is used throughout; gravity prestress (sag) is not modelled.

use crate::analytic;
use crate::banded::C64;
use crate::error::SolveError;
use crate::model::{Model, Support};
use std::f64::consts::PI;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Relative width of the bracket to which each natural frequency is bisected.
pub const ROOT_TOLERANCE: f64 = 1e-14;

/// Device points closer than this fraction of the span are merged into one node: points
/// that coincide to the rounding of a position (a few units in the last place of L). Any
/// larger gap is a segment of its own, solved exactly (module docs, *Devices a hair apart*).
pub const MERGE_TOLERANCE: f64 = 1e-15;

// ---------------------------------------------------------------------------------------
// scalars
// ---------------------------------------------------------------------------------------

/// The arithmetic of the segment formulas: real for eigenvalues, complex for damped
/// harmonic response.
trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + PartialEq
    + std::fmt::Debug
{
    fn of(x: f64) -> Self;
    /// Principal square root (real part ≥ 0).
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    /// (sin z, cos z) · e^{−shift}; `shift` ≥ |Im z| keeps both bounded.
    fn sin_cos_scaled(self, shift: f64) -> (Self, Self);
    fn im_abs(self) -> f64;
    fn norm(self) -> f64;
    fn finite(self) -> bool;
}

impl Num for f64 {
    fn of(x: f64) -> Self {
        x
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn sin_cos_scaled(self, shift: f64) -> (Self, Self) {
        let (s, c) = self.sin_cos();
        let e = (-shift).exp();
        (s * e, c * e)
    }
    fn im_abs(self) -> f64 {
        0.0
    }
    fn norm(self) -> f64 {
        self.abs()
    }
    fn finite(self) -> bool {
        self.is_finite()
    }
}

impl Num for C64 {
    fn of(x: f64) -> Self {
        C64::new(x, 0.0)
    }
    fn sqrt(self) -> Self {
        let r = self.abs();
        if r == 0.0 {
            return C64::new(0.0, 0.0);
        }
        if self.re >= 0.0 {
            let t = (0.5 * (r + self.re)).sqrt();
            C64::new(t, self.im / (2.0 * t))
        } else {
            let t = (0.5 * (r - self.re)).sqrt();
            C64::new(self.im.abs() / (2.0 * t), t.copysign(self.im))
        }
    }
    fn exp(self) -> Self {
        let e = self.re.exp();
        let (s, c) = self.im.sin_cos();
        C64::new(e * c, e * s)
    }
    fn sin_cos_scaled(self, shift: f64) -> (Self, Self) {
        // sin(x+iy) = sin x cosh y + i cos x sinh y, cos(x+iy) = cos x cosh y − i sin x sinh y
        let (sx, cx) = self.re.sin_cos();
        let ep = (self.im - shift).exp();
        let em = (-self.im - shift).exp();
        let ch = 0.5 * (ep + em);
        let sh = 0.5 * (ep - em);
        (C64::new(sx * ch, cx * sh), C64::new(cx * ch, -sx * sh))
    }
    fn im_abs(self) -> f64 {
        self.im.abs()
    }
    fn norm(self) -> f64 {
        self.abs()
    }
    fn finite(self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }
}

/// Taylor coefficients of tanh x / x − 1 in powers of x² (x², x⁴, …, x⁴⁴), from the
/// recurrence of tanh' = 1 − tanh².
const TANH_SERIES: [f64; 22] = [
    -0.3333333333333333,
    0.13333333333333333,
    -0.05396825396825397,
    0.021869488536155203,
    -0.008863235529902197,
    0.003592128036572481,
    -0.0014558343870513183,
    0.000590027440945586,
    -0.00023912911424355248,
    9.691537956929451e-05,
    -3.927832388331683e-05,
    1.5918905069328964e-05,
    -6.451689215655431e-06,
    2.6147711512907546e-06,
    -1.0597268320104654e-06,
    4.294911078273806e-07,
    -1.7406618963571648e-07,
    7.054636946400968e-08,
    -2.859136662305254e-08,
    1.1587644432798853e-08,
    -4.6962953982309016e-09,
    1.903336833931276e-09,
];

/// (tanh a, 1 − tanh a / a) for Re a ≥ 0, the second without cancellation for small a.
fn tanh_parts<S: Num>(a: S) -> (S, S) {
    if a.norm() < 0.5 {
        let a2 = a * a;
        let mut p = S::of(0.0);
        for c in TANH_SERIES.iter().rev() {
            p = (p + S::of(*c)) * a2;
        }
        // p = tanh a / a − 1
        (a * (S::of(1.0) + p), -p)
    } else {
        let e = (-(a + a)).exp();
        let tau = (S::of(1.0) - e) / (S::of(1.0) + e);
        (tau, S::of(1.0) - tau / a)
    }
}

/// (sin b / b − cos b) · e^{−shift}, without cancellation for small b; `s`, `c` are the
/// scaled sine and cosine of b.
fn sinc_minus_cos<S: Num>(b: S, s: S, c: S, shift: f64) -> S {
    if b.norm() < 1.0 {
        // Σ_{k≥1} (−1)^{k+1} 2k b^{2k} / (2k+1)!
        let b2 = b * b;
        let mut u = b2 / S::of(6.0);
        let mut sum = S::of(0.0);
        for k in 1..=14 {
            sum = sum + u * S::of(2.0 * k as f64);
            let kk = k as f64;
            u = -(u * b2) / S::of((2.0 * kk + 2.0) * (2.0 * kk + 3.0));
        }
        sum * S::of((-shift).exp())
    } else {
        s / b - c
    }
}

// ---------------------------------------------------------------------------------------
// waves and segments
// ---------------------------------------------------------------------------------------

/// The conductor's wave numbers at one frequency.
#[derive(Debug, Clone, Copy)]
enum Waves<S> {
    /// Tensioned beam: bending rigidity (possibly complex), α, β (1/m), and the
    /// coefficients R = T/EI (1/m²) and q = mω²/EI (1/m⁴) of the equation itself.
    Beam {
        ei: S,
        alpha: S,
        beta: S,
        r: S,
        q: S,
    },
    /// String (EI = 0): tension and wave number k (1/m).
    String { t: f64, k: S },
}

impl<S: Num> Waves<S> {
    fn new(omega: f64, ei: S, t: f64, m: f64) -> Self {
        if ei == S::of(0.0) {
            return Waves::String {
                t,
                k: S::of(omega * (m / t).sqrt()),
            };
        }
        let r = S::of(t) / ei;
        let q = S::of(m * omega * omega) / ei;
        let disc = (r * r + S::of(4.0) * q).sqrt();
        let beta2 = S::of(2.0) * q / (r + disc);
        let alpha2 = beta2 + r;
        Waves::Beam {
            ei,
            alpha: alpha2.sqrt(),
            beta: beta2.sqrt(),
            r,
            q,
        }
    }
}

/// One uniform segment at one frequency: its 4 × 4 (beam) or 2 × 2 (string) dynamic
/// stiffness and what its interior shape and clamped count need.
#[derive(Debug, Clone, Copy)]
enum Seg<S> {
    Beam {
        h: f64,
        alpha: S,
        beta: S,
        tau: S,
        s: S,
        c: S,
        shift: f64,
        delta: S,
        g: S,
        even22: S,
        odd22: S,
        d: [[S; 4]; 4],
    },
    String {
        h: f64,
        k: S,
        s: S,
        c: S,
        shift: f64,
        d: [[S; 2]; 2],
    },
}

fn segment<S: Num>(waves: &Waves<S>, length: f64) -> Seg<S> {
    let h = 0.5 * length;
    let half = S::of(0.5);
    match *waves {
        Waves::Beam {
            ei, alpha, beta, ..
        } => {
            let (a, b) = (alpha * S::of(h), beta * S::of(h));
            let shift = b.im_abs();
            let (s, c) = b.sin_cos_scaled(shift);
            let (tau, one_minus_th) = tanh_parts(a);
            let delta = beta * s + alpha * tau * c;
            let g = alpha * beta * S::of(h) * (sinc_minus_cos(b, s, c, shift) + one_minus_th * c);
            let ab = alpha * beta;
            let p = alpha * alpha + beta * beta;
            let e11 = -(ei * ab * p * tau * s) / delta;
            let e12 = ei * ab * g / delta;
            let e22 = ei * p * c / delta;
            let o11 = ei * ab * p * c / g;
            let o12 = -(ei * ab * delta) / g;
            let o22 = ei * p * tau * s / g;
            let d11 = (e11 + o11) * half;
            let d13 = (e11 - o11) * half;
            let d12 = -(e12 + o12) * half;
            let d14 = (e12 - o12) * half;
            let d22 = (e22 + o22) * half;
            let d23 = (o12 - e12) * half;
            let d24 = (o22 - e22) * half;
            let d34 = (e12 + o12) * half;
            Seg::Beam {
                h,
                alpha,
                beta,
                tau,
                s,
                c,
                shift,
                delta,
                g,
                even22: e22,
                odd22: o22,
                d: [
                    [d11, d12, d13, d14],
                    [d12, d22, d23, d24],
                    [d13, d23, d11, d34],
                    [d14, d24, d34, d22],
                ],
            }
        }
        Waves::String { t, k } => {
            let kh = k * S::of(h);
            let shift = kh.im_abs();
            let (s, c) = kh.sin_cos_scaled(shift);
            let even = -(S::of(t) * k * s) / c;
            let odd = S::of(t) * k * c / s;
            let d11 = (even + odd) * half;
            let d12 = (even - odd) * half;
            Seg::String {
                h,
                k,
                s,
                c,
                shift,
                d: [[d11, d12], [d12, d11]],
            }
        }
    }
}

impl<S: Num> Seg<S> {
    /// True when the frequency sits so near one of the segment's clamped–clamped
    /// frequencies that D's entries lose their digits.
    fn near_pole(&self) -> bool {
        const REL: f64 = 1e-7;
        match *self {
            Seg::Beam {
                h,
                alpha,
                beta,
                tau,
                s,
                c,
                delta,
                g,
                ..
            } => {
                let b = (beta * S::of(h)).norm();
                let de = (beta * s).norm() + (alpha * tau * c).norm();
                let ge = (alpha * s).norm() + (beta * tau * c).norm();
                // Δ has no zero below b = π/2 and G none below b = π
                (b > 1.0 && delta.norm() < REL * de) || (b > 3.0 && g.norm() < REL * ge)
            }
            Seg::String { h, k, s, c, .. } => {
                (k * S::of(h)).norm() > 1.0 && (s.norm() < REL || c.norm() < REL)
            }
        }
    }

    /// Displacement at ξ from the middle (|ξ| ≤ h) for end values (w₁, θ₁, w₂, θ₂).
    fn displacement(&self, xi: f64, u: [S; 4]) -> S {
        let half = S::of(0.5);
        match *self {
            Seg::Beam {
                h,
                alpha,
                beta,
                tau,
                s,
                c,
                shift,
                delta,
                g,
                ..
            } => {
                let [w1, t1, w2, t2] = u;
                let (ae, te) = ((w1 + w2) * half, (t2 - t1) * half);
                let (ao, to) = ((w2 - w1) * half, (t1 + t2) * half);
                let e1 = (alpha * S::of(xi - h)).exp();
                let e2 = (-(alpha * S::of(xi + h))).exp();
                let den = S::of(1.0) + (-(alpha * S::of(2.0 * h))).exp();
                let ch = (e1 + e2) / den;
                let sh = (e1 - e2) / den;
                let (sx, cx) = (beta * S::of(xi)).sin_cos_scaled(shift);
                let even =
                    (beta * s * ae + c * te) / delta * ch + (alpha * tau * ae - te) / delta * cx;
                let odd = (s * to - beta * c * ao) / g * sh + (alpha * ao - tau * to) / g * sx;
                even + odd
            }
            Seg::String { k, s, c, shift, .. } => {
                let [w1, _, w2, _] = u;
                let (ae, ao) = ((w1 + w2) * half, (w2 - w1) * half);
                let (sx, cx) = (k * S::of(xi)).sin_cos_scaled(shift);
                ae * cx / c + ao * sx / s
            }
        }
    }
}

impl Seg<f64> {
    /// Natural frequencies below ω of the segment clamped at both ends (held in w only,
    /// for the string): the Wittrick–Williams J₀ of this segment.
    fn clamped_count(&self) -> usize {
        match *self {
            Seg::Beam {
                h,
                beta,
                even22,
                odd22,
                ..
            } => {
                let b = beta * h;
                let pinned_even = count_multiples_below(b / PI + 0.5);
                let pinned_odd = count_multiples_below(b / PI);
                let even = pinned_even.saturating_sub(usize::from(even22 < 0.0));
                let odd = pinned_odd.saturating_sub(usize::from(odd22 < 0.0));
                even + odd
            }
            Seg::String { h, k, .. } => count_multiples_below(2.0 * k * h / PI),
        }
    }
}

/// #{n ≥ 1 : n < x}.
fn count_multiples_below(x: f64) -> usize {
    if x <= 1.0 {
        0
    } else {
        x.ceil() as usize - 1
    }
}

// ---------------------------------------------------------------------------------------
// short segments: transfer matrices and relative coordinates
// ---------------------------------------------------------------------------------------

/// A segment is short when |α|ℓ and |β|ℓ (|k|ℓ for the string) are at most this: its
/// transfer matrix is then a fast-converging series and one end's unknowns are taken
/// relative to the other end (module docs, *Devices a hair apart*).
const SHORT: f64 = 1.0;

fn is_short<S: Num>(waves: &Waves<S>, length: f64) -> bool {
    match *waves {
        Waves::Beam { alpha, beta, .. } => alpha.norm().max(beta.norm()) * length <= SHORT,
        Waves::String { k, .. } => k.norm() * length <= SHORT,
    }
}

/// Transfer matrix Φ(s) of the state y = (w, θ, F, M), F = T w' − EI w''', M = EI w'', over
/// the signed length s ≠ 0 (m): y(x + s) = Φ(s) y(x). Meant for |α s|, |β s| ≤ [`SHORT`].
///
/// y' = A y with w' = θ, θ' = M/EI, F' = −mω² w, M' = Tθ − F. In the scaled state
/// z = (w, sθ, s³F/EI, s²M/EI) the matrix s·A becomes B with the entries 1, 1, −qs⁴, Rs², −1,
/// none larger than 1 for a short segment, so exp(B) is summed by its Taylor series
/// term by term with every small entry built from small terms (no cancellation), and
/// Φ = S exp(B) S⁻¹ with S = diag(1, 1/s, EI/s³, EI/s²).
fn beam_transfer<S: Num>(ei: S, r: S, q: S, s: f64) -> [[S; 4]; 4] {
    let zero = S::of(0.0);
    let s2 = S::of(s * s);
    let mut b = [[zero; 4]; 4];
    b[0][1] = S::of(1.0);
    b[1][3] = S::of(1.0);
    b[2][0] = -(q * s2 * s2);
    b[3][1] = r * s2;
    b[3][2] = S::of(-1.0);
    let mut e = [[zero; 4]; 4];
    let mut term = [[zero; 4]; 4];
    for i in 0..4 {
        e[i][i] = S::of(1.0);
        term[i][i] = S::of(1.0);
    }
    // ‖B‖∞ ≤ 2: after 40 terms the remainder is below 2⁴⁰/40! ≈ 1e-36
    for k in 1..=40 {
        let mut next = [[zero; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                let mut v = zero;
                for l in 0..4 {
                    v = v + term[i][l] * b[l][j];
                }
                next[i][j] = v / S::of(k as f64);
            }
        }
        term = next;
        let mut largest = 0.0f64;
        for i in 0..4 {
            for j in 0..4 {
                e[i][j] = e[i][j] + term[i][j];
                largest = largest.max(term[i][j].norm());
            }
        }
        if largest == 0.0 {
            break;
        }
    }
    let scale = [
        S::of(1.0),
        S::of(1.0 / s),
        ei / S::of(s * s * s),
        ei / S::of(s * s),
    ];
    let mut phi = [[zero; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            phi[i][j] = scale[i] * e[i][j] / scale[j];
        }
    }
    phi
}

/// String transfer over the signed length s of (w, F), F = T w': cos, sin / (Tk), −Tk sin,
/// cos of ks.
fn string_transfer<S: Num>(t: f64, k: S, s: f64) -> [[S; 2]; 2] {
    let (sn, cs) = (k * S::of(s)).sin_cos_scaled(0.0);
    let tk = S::of(t) * k;
    [[cs, sn / tk], [-(tk * sn), cs]]
}

fn inverse2<S: Num>(a: [[S; 2]; 2]) -> [[S; 2]; 2] {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ]
}

/// A short segment in relative coordinates: the far end's unknowns are
/// r = u_far − Φ_uu u_near (u = (w, θ)), its near end keeps the node's own coordinates.
#[derive(Debug, Clone, Copy)]
struct Relative<S> {
    /// Signed length from the near end to the far end (m): > 0 when the far end is right.
    s: f64,
    /// Φ_uu: the far end's (w, θ) carried rigidly-and-dynamically from the near end's.
    uu: [[S; 2]; 2],
    /// Φ_uf⁻¹: the near end's (F, M) from r.
    kf: [[S; 2]; 2],
    /// The segment's dynamic stiffness on (w_near, θ_near, r_w, r_θ) (string: slots 0, 2).
    q: [[S; 4]; 4],
}

/// The relative form of the segment of signed length s (module docs):
/// D̃ = σ [Φ_uuᵀΦ_fu, Φ_fuᵀ; Φ_fu, Φ_ff Φ_uf⁻¹], σ = sign s.
fn relative<S: Num>(waves: &Waves<S>, s: f64) -> Relative<S> {
    let zero = S::of(0.0);
    let sigma = S::of(s.signum());
    match *waves {
        Waves::Beam { ei, r, q, .. } => {
            let phi = beam_transfer(ei, r, q, s);
            let block = |i0: usize, j0: usize| {
                [
                    [phi[i0][j0], phi[i0][j0 + 1]],
                    [phi[i0 + 1][j0], phi[i0 + 1][j0 + 1]],
                ]
            };
            let (uu, uf, fu, ff) = (block(0, 0), block(0, 2), block(2, 0), block(2, 2));
            let kf = inverse2(uf);
            let mut aa = [[zero; 2]; 2];
            let mut rr = [[zero; 2]; 2];
            for i in 0..2 {
                for j in 0..2 {
                    aa[i][j] = uu[0][i] * fu[0][j] + uu[1][i] * fu[1][j];
                    rr[i][j] = ff[i][0] * kf[0][j] + ff[i][1] * kf[1][j];
                }
            }
            // both are symmetric in exact arithmetic (D̃ is congruent to the symmetric D)
            let half = S::of(0.5);
            let (aa01, rr01) = ((aa[0][1] + aa[1][0]) * half, (rr[0][1] + rr[1][0]) * half);
            let mut qm = [[zero; 4]; 4];
            for i in 0..2 {
                for j in 0..2 {
                    qm[i][j] = sigma * if i == j { aa[i][i] } else { aa01 };
                    qm[i][j + 2] = sigma * fu[j][i];
                    qm[i + 2][j] = sigma * fu[i][j];
                    qm[i + 2][j + 2] = sigma * if i == j { rr[i][i] } else { rr01 };
                }
            }
            Relative { s, uu, kf, q: qm }
        }
        Waves::String { t, k } => {
            let phi = string_transfer(t, k, s);
            let mut qm = [[zero; 4]; 4];
            qm[0][0] = sigma * phi[0][0] * phi[1][0];
            qm[0][2] = sigma * phi[1][0];
            qm[2][0] = sigma * phi[1][0];
            qm[2][2] = sigma * phi[1][1] / phi[0][1];
            Relative {
                s,
                uu: [[phi[0][0], zero], [zero, zero]],
                kf: [[S::of(1.0) / phi[0][1], zero], [zero, zero]],
                q: qm,
            }
        }
    }
}

impl<S: Num> Relative<S> {
    /// Displacement at the signed distance `d` from the near end (|d| ≤ |s|), from the near
    /// end's (w, θ) and the far end's r: the near end's force pair is Φ_uf⁻¹ r and the
    /// state is carried by Φ(d).
    fn displacement(&self, waves: &Waves<S>, d: f64, near: [S; 2], rel: [S; 2]) -> S {
        if d == 0.0 {
            return near[0];
        }
        let f = [
            self.kf[0][0] * rel[0] + self.kf[0][1] * rel[1],
            self.kf[1][0] * rel[0] + self.kf[1][1] * rel[1],
        ];
        match *waves {
            Waves::Beam { ei, r, q, .. } => {
                let phi = beam_transfer(ei, r, q, d);
                phi[0][0] * near[0] + phi[0][1] * near[1] + phi[0][2] * f[0] + phi[0][3] * f[1]
            }
            Waves::String { t, k } => {
                let phi = string_transfer(t, k, d);
                phi[0][0] * near[0] + phi[0][1] * f[0]
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// layout: nodes, devices and unknowns
// ---------------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy)]
struct Suspended {
    mass: f64,
    stiffness: f64,
    damping: f64,
}

/// The nodes (supports, devices, extra points) and the nodal unknowns.
#[derive(Debug, Clone)]
struct Layout {
    x: Vec<f64>,
    mass: Vec<f64>,
    absorbers: Vec<Vec<Suspended>>,
    dampers: Vec<Vec<crate::aeolian::impedance::Stockbridge>>,
    w: Vec<Option<usize>>,
    theta: Vec<Option<usize>>,
    unknowns: usize,
    ei: f64,
    t: f64,
    m: f64,
}

/// The unknowns at one frequency: every node keeps its own (w, θ) unknowns except the far
/// ends of short segments, whose unknowns are relative to the near end.
struct Coordinates<S> {
    /// Per segment: its relative form when it is short and taken relatively.
    rel: Vec<Option<Relative<S>>>,
    /// Per node: its (w, θ) as Σ c_k v_k over the unknowns v_k, as (k, c_k).
    maps: Vec<Vec<(usize, [S; 2])>>,
}

impl Layout {
    fn new(model: &Model, extra: &[f64]) -> Layout {
        let c = &model.conductor;
        let length = c.length_m;
        let mut points: Vec<f64> = vec![0.0, length];
        points.extend(model.attachments.iter().map(|a| a.position_m));
        points.extend(model.stockbridges.iter().map(|s| s.position_m));
        points.extend(extra.iter().copied());
        points.sort_by(f64::total_cmp);
        let tol = MERGE_TOLERANCE * length;
        let mut x: Vec<f64> = Vec::with_capacity(points.len());
        for p in points {
            match x.last() {
                Some(&last) if p - last <= tol => {}
                _ => x.push(p),
            }
        }
        // the supports stay exactly at 0 and L (a point within the tolerance of L led its
        // cluster: the node is the support)
        let last = x.len() - 1;
        x[last] = length;
        let nodes = x.len();
        let mut mass = vec![0.0; nodes];
        let mut absorbers = vec![Vec::new(); nodes];
        for a in &model.attachments {
            let i = nearest(&x, a.position_m);
            mass[i] += a.mass_kg;
            if let Some(ab) = &a.absorber {
                absorbers[i].push(Suspended {
                    mass: ab.mass_kg,
                    stiffness: ab.stiffness_n_m,
                    damping: ab.damping_n_s_m,
                });
            }
        }
        let mut dampers = vec![Vec::new(); nodes];
        for s in &model.stockbridges {
            dampers[nearest(&x, s.position_m)].push(s.damper);
        }
        let bending = c.flexural_rigidity_nm2 > 0.0;
        let mut next = 0;
        let mut w = vec![None; nodes];
        let mut theta = vec![None; nodes];
        for i in 0..nodes {
            let end = if i == 0 {
                Some(model.left)
            } else if i == nodes - 1 {
                Some(model.right)
            } else {
                None
            };
            if end.is_none() {
                w[i] = Some(next);
                next += 1;
            }
            if bending && end != Some(Support::Clamped) {
                theta[i] = Some(next);
                next += 1;
            }
        }
        Layout {
            x,
            mass,
            absorbers,
            dampers,
            w,
            theta,
            unknowns: next,
            ei: c.flexural_rigidity_nm2,
            t: c.tension_n,
            m: c.mass_per_length_kg_m,
        }
    }

    fn segments<S: Num>(&self, waves: &Waves<S>) -> Vec<Seg<S>> {
        self.x
            .windows(2)
            .map(|p| segment(waves, p[1] - p[0]))
            .collect()
    }

    /// The node's own unknowns as a map: (unknown, (∂w/∂v, ∂θ/∂v)).
    fn own<S: Num>(&self, i: usize) -> Vec<(usize, [S; 2])> {
        let (one, zero) = (S::of(1.0), S::of(0.0));
        let mut out = Vec::with_capacity(2);
        if let Some(k) = self.w[i] {
            out.push((k, [one, zero]));
        }
        if let Some(k) = self.theta[i] {
            out.push((k, [zero, one]));
        }
        out
    }

    /// The coordinates at one frequency: which short segments are taken in relative
    /// coordinates and in which direction, and each node's (w, θ) in the unknowns.
    fn coordinates<S: Num>(&self, waves: &Waves<S>) -> Coordinates<S> {
        let nseg = self.x.len() - 1;
        let len = |e: usize| self.x[e + 1] - self.x[e];
        // +1: the far end is the right one (u_{e+1} relative to u_e), −1: the left one
        let mut dir = vec![0i8; nseg];
        let mut e = 0;
        while e < nseg {
            if !is_short(waves, len(e)) {
                e += 1;
                continue;
            }
            let first = e;
            while e < nseg && is_short(waves, len(e)) {
                e += 1;
            }
            let last = e - 1;
            // A run of short segments hangs from a node with its own coordinates: a support
            // when it touches one (the far ends must be free). A run from support to support
            // keeps its longest segment in nodal form and hangs from both supports.
            match (first == 0, last == nseg - 1) {
                (true, true) => {
                    let longest = (first..=last)
                        .max_by(|&a, &b| len(a).total_cmp(&len(b)))
                        .unwrap_or(first);
                    dir[first..longest].fill(1);
                    dir[longest + 1..=last].fill(-1);
                }
                (false, true) => dir[first..=last].fill(-1),
                _ => dir[first..=last].fill(1),
            }
        }
        let rel: Vec<Option<Relative<S>>> = (0..nseg)
            .map(|e| match dir[e] {
                1 => Some(relative(waves, len(e))),
                -1 => Some(relative(waves, -len(e))),
                _ => None,
            })
            .collect();
        // u_far = Φ_uu u_near + r_far: left to right for the runs hanging from their left
        // end, then right to left for the others
        let carry = |uu: &[[S; 2]; 2], near: &[(usize, [S; 2])], own: Vec<(usize, [S; 2])>| {
            let mut out: Vec<(usize, [S; 2])> = near
                .iter()
                .map(|(k, c)| {
                    (
                        *k,
                        [
                            uu[0][0] * c[0] + uu[0][1] * c[1],
                            uu[1][0] * c[0] + uu[1][1] * c[1],
                        ],
                    )
                })
                .collect();
            out.extend(own);
            out
        };
        let mut maps: Vec<Vec<(usize, [S; 2])>> = (0..=nseg).map(|i| self.own(i)).collect();
        for e in 0..nseg {
            if let (1, Some(r)) = (dir[e], &rel[e]) {
                maps[e + 1] = carry(&r.uu, &maps[e], self.own(e + 1));
            }
        }
        for e in (0..nseg).rev() {
            if let (-1, Some(r)) = (dir[e], &rel[e]) {
                maps[e] = carry(&r.uu, &maps[e + 1], self.own(e));
            }
        }
        Coordinates { rel, maps }
    }

    /// Calls `add(i, j, v)` for every entry of the global D (both triangles) in the
    /// coordinates `co`, given the segments and each node's point stiffness on (w, θ).
    fn assemble<S: Num>(
        &self,
        segs: &[Seg<S>],
        co: &Coordinates<S>,
        point: &[[[S; 2]; 2]],
        mut add: impl FnMut(usize, usize, S),
    ) {
        let zero = S::of(0.0);
        for (e, seg) in segs.iter().enumerate() {
            // the segment's form q on its local 4-vector, and that vector in the unknowns
            let (q, first, second) = match &co.rel[e] {
                Some(r) => {
                    let (near, far) = if r.s > 0.0 { (e, e + 1) } else { (e + 1, e) };
                    (r.q, co.maps[near].clone(), self.own(far))
                }
                None => {
                    let q = match seg {
                        Seg::Beam { d, .. } => *d,
                        Seg::String { d, .. } => {
                            let mut q = [[zero; 4]; 4];
                            q[0][0] = d[0][0];
                            q[0][2] = d[0][1];
                            q[2][0] = d[1][0];
                            q[2][2] = d[1][1];
                            q
                        }
                    };
                    (q, co.maps[e].clone(), co.maps[e + 1].clone())
                }
            };
            let mut cols: Vec<(usize, [S; 4])> = Vec::with_capacity(first.len() + second.len());
            for (slot, part) in [(0, first), (2, second)] {
                for (k, c) in part {
                    let at = match cols.iter().position(|(j, _)| *j == k) {
                        Some(at) => at,
                        None => {
                            cols.push((k, [zero; 4]));
                            cols.len() - 1
                        }
                    };
                    cols[at].1[slot] = cols[at].1[slot] + c[0];
                    cols[at].1[slot + 1] = cols[at].1[slot + 1] + c[1];
                }
            }
            for (i, li) in &cols {
                for (j, lj) in &cols {
                    let mut v = zero;
                    for a in 0..4 {
                        if li[a] == zero {
                            continue;
                        }
                        let mut qa = zero;
                        for b in 0..4 {
                            if lj[b] != zero {
                                qa = qa + q[a][b] * lj[b];
                            }
                        }
                        v = v + li[a] * qa;
                    }
                    add(*i, *j, v);
                }
            }
        }
        for (map, p) in co.maps.iter().zip(point) {
            for (i, ci) in map {
                for (j, cj) in map {
                    let mut v = zero;
                    for a in 0..2 {
                        for b in 0..2 {
                            if ci[a] != zero && cj[b] != zero && p[a][b] != zero {
                                v = v + ci[a] * p[a][b] * cj[b];
                            }
                        }
                    }
                    if v != zero {
                        add(*i, *j, v);
                    }
                }
            }
        }
    }

    /// J(ω): natural frequencies of the model strictly below ω (rad/s).
    fn count_below(&self, omega: f64) -> usize {
        if omega <= 0.0 || omega.is_nan() {
            return 0;
        }
        let waves = Waves::new(omega, self.ei, self.t, self.m);
        let segs = self.segments(&waves);
        let w2 = omega * omega;
        let mut j0: usize = segs.iter().map(Seg::clamped_count).sum();
        let point: Vec<[[f64; 2]; 2]> = self
            .mass
            .iter()
            .zip(&self.absorbers)
            .zip(&self.dampers)
            .map(|((m, abs), dampers)| {
                let mut p = [[-m * w2, 0.0], [0.0, 0.0]];
                for a in abs {
                    if a.mass * w2 > a.stiffness {
                        j0 += 1;
                    }
                    p[0][0] += -a.stiffness * a.mass * w2 / (a.stiffness - a.mass * w2);
                }
                for d in dampers {
                    let (s, below) = damper_stiffness(d, omega, false);
                    j0 += below;
                    for a in 0..2 {
                        for b in 0..2 {
                            p[a][b] += s[a][b].re;
                        }
                    }
                }
                p
            })
            .collect();
        let co = self.coordinates(&waves);
        let mut entries = Vec::new();
        self.assemble(&segs, &co, &point, |i, j, v| {
            if j <= i {
                entries.push((i, j, v));
            }
        });
        let bw = entries.iter().map(|(i, j, _)| i - j).max().unwrap_or(0);
        let mut band = Band::new(self.unknowns, bw);
        for (i, j, v) in entries {
            band.add(i, j, v);
        }
        j0 + band.negative_pivots()
    }

    /// Every root of J in (lo, hi], ascending, with jlo = J(lo), jhi = J(hi); stops once
    /// `out` holds `limit` roots.
    fn isolate(&self, lo: (f64, usize), hi: (f64, usize), limit: usize, out: &mut Vec<f64>) {
        let (mut a, ja) = lo;
        let (mut b, jb) = hi;
        if jb <= ja || out.len() >= limit {
            return;
        }
        if jb - ja == 1 {
            // one root: bisect it
            loop {
                let mid = 0.5 * (a + b);
                if b - a <= ROOT_TOLERANCE * b || mid <= a || mid >= b {
                    break;
                }
                if self.count_below(mid) > ja {
                    b = mid;
                } else {
                    a = mid;
                }
            }
            out.push(0.5 * (a + b));
            return;
        }
        let mid = 0.5 * (a + b);
        if b - a <= ROOT_TOLERANCE * b || mid <= a || mid >= b {
            // a multiple root (to working precision)
            for _ in ja..jb {
                if out.len() < limit {
                    out.push(mid);
                }
            }
            return;
        }
        let jm = self.count_below(mid).clamp(ja, jb);
        self.isolate((a, ja), (mid, jm), limit, out);
        self.isolate((mid, jm), (b, jb), limit, out);
    }
}

/// Index of the node of the ascending `x` closest to `p`.
/// A Stockbridge damper's dynamic stiffness on its clamp's (w, θ) at ω (rad/s), the arms'
/// messengers with EI(1 + iη) when `loss` (else undamped), and the number of the clamped
/// arms' own frequencies below ω (module docs, *Devices*). The arm matrices are written out
/// here, not taken from the engine.
fn damper_stiffness(
    d: &crate::aeolian::impedance::Stockbridge,
    omega: f64,
    loss: bool,
) -> ([[C64; 2]; 2], usize) {
    let w2 = omega * omega;
    let zero = C64::new(0.0, 0.0);
    let mut s = [[C64::new(-w2 * d.clamp_mass_kg, 0.0), zero], [zero, zero]];
    let mut below = 0;
    for (arm, dir) in d.arms.iter().zip([-1.0, 1.0]) {
        let l = arm.length_m;
        let ei = C64::new(
            arm.messenger_ei_nm2,
            if loss {
                arm.messenger_ei_nm2 * arm.loss_factor
            } else {
                0.0
            },
        );
        // cantilever stiffness EI/l³ and consistent mass m l/420 on (w_b, θ_b, w_t, θ_t)
        let ks = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ];
        let ms = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ];
        let (kf, mf) = (1.0 / (l * l * l), arm.messenger_mass_kg_m * l / 420.0);
        let mut a = [[zero; 4]; 4];
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] = ei * C64::new(ks[i][j] * kf, 0.0) - C64::new(w2 * mf * ms[i][j], 0.0);
            }
        }
        // the counterweight's c.g. at w_t − e θ_t
        let (m, e, j) = (arm.mass_kg, arm.cg_offset_m, arm.rotary_inertia_kg_m2);
        a[2][2] -= C64::new(w2 * m, 0.0);
        a[2][3] += C64::new(w2 * m * e, 0.0);
        a[3][2] += C64::new(w2 * m * e, 0.0);
        a[3][3] -= C64::new(w2 * (m * e * e + j), 0.0);
        // negative eigenvalues of the real tip block (undamped)
        let (p, q, r) = (a[2][2].re, a[2][3].re, a[3][3].re);
        let det = p * r - q * q;
        below += if det < 0.0 {
            1
        } else if p + r < 0.0 {
            2
        } else {
            0
        };
        // S = A_bb − A_bt A_tt⁻¹ A_tb
        let dt = a[2][2] * a[3][3] - a[2][3] * a[3][2];
        let inv = [[a[3][3] / dt, -a[2][3] / dt], [-a[3][2] / dt, a[2][2] / dt]];
        let sign = [1.0, dir];
        for i in 0..2 {
            for k in 0..2 {
                let mut v = a[i][k];
                for p in 0..2 {
                    for q in 0..2 {
                        v -= a[i][2 + p] * inv[p][q] * a[2 + q][k];
                    }
                }
                s[i][k] += v * C64::new(sign[i] * sign[k], 0.0);
            }
        }
    }
    (s, below)
}

fn nearest(x: &[f64], p: f64) -> usize {
    let i = x.partition_point(|&xi| xi < p);
    match i {
        0 => 0,
        i if i == x.len() => x.len() - 1,
        i if (x[i] - p).abs() < (p - x[i - 1]).abs() => i,
        i => i - 1,
    }
}

/// A symmetric band matrix (lower triangle) with an LDLᵀ that counts negative pivots.
struct Band {
    n: usize,
    bw: usize,
    a: Vec<f64>,
}

impl Band {
    fn new(n: usize, bw: usize) -> Band {
        Band {
            n,
            bw,
            a: vec![0.0; n * (bw + 1)],
        }
    }
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(j <= i && i - j <= self.bw);
        i * (self.bw + 1) + (i - j)
    }
    fn add(&mut self, i: usize, j: usize, v: f64) {
        if j <= i {
            let k = self.idx(i, j);
            self.a[k] += v;
        }
    }
    /// Negative pivots of an LDLᵀ without pivoting, in node order (Sylvester's inertia).
    fn negative_pivots(mut self) -> usize {
        let mut negative = 0;
        for k in 0..self.n {
            let mut d = self.a[self.idx(k, k)];
            if d < 0.0 {
                negative += 1;
            }
            if d == 0.0 {
                d = f64::MIN_POSITIVE;
            }
            let end = self.n.min(k + self.bw + 1);
            for i in k + 1..end {
                let lik = self.a[self.idx(i, k)] / d;
                if lik == 0.0 {
                    continue;
                }
                for j in k + 1..=i {
                    let ajk = self.a[self.idx(j, k)];
                    let ij = self.idx(i, j);
                    self.a[ij] -= lik * ajk;
                }
            }
        }
        negative
    }
}

// ---------------------------------------------------------------------------------------
// public API
// ---------------------------------------------------------------------------------------

/// Number of natural frequencies of `model` strictly below `f_hz` (Hz), by the
/// Wittrick–Williams count, exactly (to rounding in D's pivots).
pub fn count_below_hz(model: &Model, f_hz: f64) -> usize {
    Layout::new(model, &[]).count_below(2.0 * PI * f_hz)
}

/// The lowest `count` natural frequencies of `model` (Hz), ascending, each bisected on the
/// Wittrick–Williams count to a relative width of [`ROOT_TOLERANCE`]. Absorber-dominated
/// modes are included (each absorber adds one mode to the spectrum).
pub fn natural_frequencies_hz(model: &Model, count: usize) -> Vec<f64> {
    if count == 0 {
        return Vec::new();
    }
    let layout = Layout::new(model, &[]);
    let c = &model.conductor;
    let n = count + model.device_unknown_count() + 1;
    let mut hi = 2.0
        * PI
        * analytic::pinned_beam_frequency_hz(
            n,
            c.length_m,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        );
    let mut j_hi = layout.count_below(hi);
    let mut guard = 0;
    while j_hi < count && guard < 2000 {
        hi *= 2.0;
        j_hi = layout.count_below(hi);
        guard += 1;
    }
    let mut out = Vec::with_capacity(count);
    layout.isolate((0.0, 0), (hi, j_hi), count, &mut out);
    out.into_iter().map(|w| w / (2.0 * PI)).collect()
}

/// Every natural frequency of `model` in [lo_hz, hi_hz) (Hz), ascending, with the rank of
/// the first (1 = lowest mode of the spectrum).
pub fn natural_frequencies_between_hz(model: &Model, lo_hz: f64, hi_hz: f64) -> (usize, Vec<f64>) {
    let layout = Layout::new(model, &[]);
    let (lo, hi) = (2.0 * PI * lo_hz.max(0.0), 2.0 * PI * hi_hz);
    let (j_lo, j_hi) = (layout.count_below(lo), layout.count_below(hi));
    let mut out = Vec::new();
    if hi > lo {
        layout.isolate((lo, j_lo), (hi, j_hi), usize::MAX, &mut out);
    }
    (j_lo + 1, out.into_iter().map(|w| w / (2.0 * PI)).collect())
}

/// Exact steady-state conductor displacement (m, complex amplitude) at `x_points_m` (m from
/// the left support, 0 ≤ x ≤ L) under the point force `amplitude_n` · e^{iωt} (N) at
/// `force_position_m` (0 < x < L), ω = 2π `f_hz`.
///
/// The response to F sin ωt is the imaginary part of the same phasor times e^{iωt}. Damping:
/// the hysteretic `loss_factor` η ≥ 0 on the bending stiffness (EI → EI(1 + iη); 0 for none)
/// and the absorbers' dashpots from the model; the model's `[damping]` table is not read.
/// Undamped, the result is real and infinite at the model's natural frequencies (an error).
/// Near a clamped–clamped frequency of a segment between nodes, where D has a pole, the
/// segment is split and the solve repeated. The nodal system (two unknowns per device, force
/// and support) is solved densely with partial pivoting: meant for tens of devices, not
/// thousands.
pub fn harmonic_displacement(
    model: &Model,
    f_hz: f64,
    force_position_m: f64,
    amplitude_n: f64,
    x_points_m: &[f64],
    loss_factor: f64,
) -> Result<Vec<C64>, SolveError> {
    let length = model.conductor.length_m;
    if !(f_hz.is_finite() && f_hz > 0.0) {
        return Err(SolveError::new(format!(
            "harmonic frequency must be finite and > 0 Hz (got {f_hz})"
        )));
    }
    if !(force_position_m > 0.0 && force_position_m < length) {
        return Err(SolveError::new(format!(
            "force position must lie strictly inside the span, 0 < x < {length} m (got {force_position_m})"
        )));
    }
    if let Some(x) = x_points_m.iter().find(|x| !(**x >= 0.0 && **x <= length)) {
        return Err(SolveError::new(format!(
            "response point must lie on the span, 0 ≤ x ≤ {length} m (got {x})"
        )));
    }
    if !(loss_factor.is_finite() && loss_factor >= 0.0) {
        return Err(SolveError::new(format!(
            "loss factor must be finite and ≥ 0 (got {loss_factor})"
        )));
    }
    let omega = 2.0 * PI * f_hz;
    let c = &model.conductor;
    let ei = C64::new(
        c.flexural_rigidity_nm2,
        c.flexural_rigidity_nm2 * loss_factor,
    );
    let waves = Waves::new(omega, ei, c.tension_n, c.mass_per_length_kg_m);
    let mut extra = vec![force_position_m];
    for _attempt in 0..24 {
        let layout = Layout::new(model, &extra);
        let segs = layout.segments(&waves);
        let splits: Vec<f64> = segs
            .iter()
            .enumerate()
            .filter(|(_, s)| s.near_pole())
            .map(|(e, _)| layout.x[e] + 0.381_966 * (layout.x[e + 1] - layout.x[e]))
            .collect();
        if !splits.is_empty() {
            extra.extend(splits);
            continue;
        }
        return solve_harmonic(
            &layout,
            &waves,
            &segs,
            omega,
            force_position_m,
            amplitude_n,
            x_points_m,
        );
    }
    Err(SolveError::new(
        "harmonic response: could not move the nodes off the segments' poles",
    ))
}

fn solve_harmonic(
    layout: &Layout,
    waves: &Waves<C64>,
    segs: &[Seg<C64>],
    omega: f64,
    force_position_m: f64,
    amplitude_n: f64,
    x_points_m: &[f64],
) -> Result<Vec<C64>, SolveError> {
    let w2 = omega * omega;
    let zero = C64::new(0.0, 0.0);
    let point: Vec<[[C64; 2]; 2]> = layout
        .mass
        .iter()
        .zip(&layout.absorbers)
        .zip(&layout.dampers)
        .map(|((m, abs), dampers)| {
            let mut p = [[C64::new(-m * w2, 0.0), zero], [zero, zero]];
            for a in abs {
                let ks = C64::new(a.stiffness, omega * a.damping);
                p[0][0] -= ks * C64::new(a.mass * w2, 0.0) / (ks - C64::new(a.mass * w2, 0.0));
            }
            for d in dampers {
                let (s, _) = damper_stiffness(d, omega, true);
                for a in 0..2 {
                    for b in 0..2 {
                        p[a][b] += s[a][b];
                    }
                }
            }
            p
        })
        .collect();
    let n = layout.unknowns;
    let co = layout.coordinates(waves);
    let mut d = vec![C64::new(0.0, 0.0); n * n];
    layout.assemble(segs, &co, &point, |i, j, v| d[i * n + j] += v);
    let mut rhs = vec![C64::new(0.0, 0.0); n];
    let fnode = nearest(&layout.x, force_position_m);
    if layout.w[fnode].is_none() {
        return Err(SolveError::new("force at a held point"));
    }
    // the load vector in the unknowns: the work F·w(x_F) = Σ_k F c_k v_k
    for (k, c) in &co.maps[fnode] {
        rhs[*k] += c[0] * C64::new(amplitude_n, 0.0);
    }
    let v = dense_solve(d, rhs, n)?;
    let nodal = |map: &[(usize, [C64; 2])]| {
        map.iter().fold([zero, zero], |acc, (k, c)| {
            [acc[0] + c[0] * v[*k], acc[1] + c[1] * v[*k]]
        })
    };
    let u: Vec<[C64; 2]> = co.maps.iter().map(|m| nodal(m)).collect();
    let nseg = segs.len();
    Ok(x_points_m
        .iter()
        .map(|&x| {
            let e = layout.x.partition_point(|&xn| xn <= x).clamp(1, nseg) - 1;
            match &co.rel[e] {
                Some(r) => {
                    let (near, far) = if r.s > 0.0 { (e, e + 1) } else { (e + 1, e) };
                    let rel = nodal(&layout.own(far));
                    r.displacement(waves, x - layout.x[near], u[near], rel)
                }
                None => {
                    let ends = [u[e][0], u[e][1], u[e + 1][0], u[e + 1][1]];
                    let mid = 0.5 * (layout.x[e] + layout.x[e + 1]);
                    segs[e].displacement(x - mid, ends)
                }
            }
        })
        .collect())
}

/// Gaussian elimination with partial pivoting on a dense complex n × n system.
fn dense_solve(mut a: Vec<C64>, mut b: Vec<C64>, n: usize) -> Result<Vec<C64>, SolveError> {
    // each column's own scale: the stiff relative unknowns of short segments have entries
    // ~EI/δ³ that must not make the others' pivots look singular
    let scale: Vec<f64> = (0..n)
        .map(|k| (0..n).map(|i| a[i * n + k].abs()).fold(0.0, f64::max))
        .collect();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
            .unwrap_or(k);
        let piv = a[p * n + k];
        // relative to the column only: an absolute floor would depend on the units
        if !(piv.abs() > 0.0 && piv.abs() > scale[k] * 1e-15 && Num::finite(piv)) {
            return Err(SolveError::new(
                "harmonic response: the dynamic stiffness is singular (the frequency is a natural frequency of the undamped model)",
            ));
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
        }
        for i in k + 1..n {
            let l = a[i * n + k] / piv;
            if l == C64::new(0.0, 0.0) {
                continue;
            }
            for j in k..n {
                let akj = a[k * n + j];
                a[i * n + j] -= l * akj;
            }
            let bk = b[k];
            b[i] -= l * bk;
        }
    }
    let mut x = vec![C64::new(0.0, 0.0); n];
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in k + 1..n {
            s -= a[k * n + j] * x[j];
        }
        x[k] = s / a[k * n + k];
    }
    Ok(x)
}

// ---------------------------------------------------------------------------------------
// tests
// ---------------------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::{
        clamped_beam_frequency_hz, clamped_pure_beam_roots, pinned_beam_frequency_hz,
        string_frequency_hz,
    };

    fn model(l: f64, t: f64, ei: f64, m: f64, left: &str, right: &str, devices: &str) -> Model {
        let text = format!(
            "[conductor]\nlength = {l:e}\nmass_per_length = {m:e}\ntension = {t:e}\n\
             flexural_rigidity = {ei:e}\n[supports]\nleft = \"{left}\"\nright = \"{right}\"\n{devices}"
        );
        Model::from_toml_str(&text, "test").unwrap()
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn series_pieces_match_direct_evaluation_where_both_are_accurate() {
        for a in [0.02, 0.05, 0.3, 0.4999] {
            let (tau, omt) = tanh_parts(a);
            assert!(rel(tau, f64::tanh(a)) < 1e-15);
            let direct = (a - a.tanh()) / a;
            // the direct form loses about ε / (1 − tanh a / a) to cancellation
            let tol = 1e-14 + 4.0 * f64::EPSILON / direct;
            assert!(rel(omt, direct) < tol, "{a}: {omt} vs {direct}");
        }
        // the two branches meet: series just below the switch, exponentials just above,
        // against the (accurate there) direct form at each point
        for a in [0.5 - 1e-9, 0.5 + 1e-9] {
            let (_, omt) = tanh_parts(a);
            let direct = (a - a.tanh()) / a;
            // the direct form loses about ε / (1 − tanh a / a) to cancellation
            let tol = 1e-14 + 4.0 * f64::EPSILON / direct;
            assert!(rel(omt, direct) < tol, "{a}: {omt} vs {direct}");
        }
        // the coefficients obey tanh' = 1 − tanh²: with tanh x = Σ t_n x^n (odd n),
        // (n+1) t_{n+1} = −Σ_{i+j=n} t_i t_j for n ≥ 1
        let mut t = vec![0.0; 46];
        t[1] = 1.0;
        for (k, c) in TANH_SERIES.iter().enumerate() {
            t[2 * k + 3] = *c;
        }
        for n in (2..45).step_by(2) {
            let conv: f64 = (0..=n).map(|i| t[i] * t[n - i]).sum();
            assert!(rel(-conv / (n + 1) as f64, t[n + 1]) < 1e-13, "x^{}", n + 1);
        }
        for b in [0.3f64, 0.7, 0.999] {
            let (s, c) = b.sin_cos();
            let series = sinc_minus_cos(b, s, c, 0.0);
            assert!(rel(series, s / b - c) < 1e-13);
        }
        // complex series against the complex direct form, with a shift
        let b = C64::new(0.8, 0.05);
        let shift = b.im_abs();
        let (s, c) = b.sin_cos_scaled(shift);
        let series = sinc_minus_cos(b, s, c, shift);
        let direct = s / b - c;
        assert!((series - direct).abs() < 1e-14 * direct.abs());
    }

    /// Hermite-cubic stiffness and consistent mass of a pure beam (T = 0), for the limit.
    fn hermite(l: f64, ei: f64, m: f64) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
        let k = [
            [12.0, 6.0 * l, -12.0, 6.0 * l],
            [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
            [-12.0, -6.0 * l, 12.0, -6.0 * l],
            [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|v| v * ei / l.powi(3)));
        let mm = [
            [156.0, 22.0 * l, 54.0, -13.0 * l],
            [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
            [54.0, 13.0 * l, 156.0, -22.0 * l],
            [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
        ]
        .map(|r| r.map(|v| v * m * l / 420.0));
        (k, mm)
    }

    fn beam_d(seg: &Seg<f64>) -> [[f64; 4]; 4] {
        match seg {
            Seg::Beam { d, .. } => *d,
            _ => panic!("beam expected"),
        }
    }

    #[test]
    fn pure_beam_dynamic_stiffness_tends_to_k_minus_omega2_m() {
        // T = 0: the static shapes are Hermite cubics, so D = K − ω²M + O(ω⁴)
        let (l, ei, m) = (2.5, 40.0, 1.3);
        let (k, mm) = hermite(l, ei, m);
        let scale = ei / l.powi(3);
        for omega in [1e-3, 1e-2] {
            let d = beam_d(&segment(&Waves::new(omega, ei, 0.0, m), l));
            for a in 0..4 {
                for b in 0..4 {
                    let want = k[a][b] - omega * omega * mm[a][b];
                    let norm = scale * [1.0, l, l * l][(a % 2) + (b % 2)];
                    assert!(
                        (d[a][b] - want).abs() < 1e-9 * norm,
                        "ω={omega} D[{a}][{b}] = {} vs {want}",
                        d[a][b]
                    );
                }
            }
        }
    }

    /// D = B A⁻¹ solved numerically from the basis {e^{−αx}, e^{α(x−ℓ)}, cos βx, sin βx}
    /// (bounded on the segment, so the 4 × 4 solve is well conditioned).
    fn raw_dynamic_stiffness(omega: f64, l: f64, t: f64, ei: f64, m: f64) -> [[f64; 4]; 4] {
        let (alpha, beta) = match Waves::new(omega, ei, t, m) {
            Waves::Beam { alpha, beta, .. } => (alpha, beta),
            _ => unreachable!(),
        };
        // derivatives 0..3 of each basis function at x
        let basis = |x: f64| -> [[f64; 4]; 4] {
            let (em, ep) = ((-alpha * x).exp(), (alpha * (x - l)).exp());
            let (c, s) = ((beta * x).cos(), (beta * x).sin());
            let (a, b) = (alpha, beta);
            [
                [em, -a * em, a * a * em, -a.powi(3) * em],
                [ep, a * ep, a * a * ep, a.powi(3) * ep],
                [c, -b * s, -b * b * c, b.powi(3) * s],
                [s, b * c, -b * b * s, -b.powi(3) * c],
            ]
        };
        let (p0, p1) = (basis(0.0), basis(l));
        let mut amat = [[0.0; 4]; 4];
        let mut bmat = [[0.0; 4]; 4];
        for j in 0..4 {
            amat[0][j] = p0[j][0];
            amat[1][j] = p0[j][1];
            amat[2][j] = p1[j][0];
            amat[3][j] = p1[j][1];
            bmat[0][j] = ei * p0[j][3] - t * p0[j][1];
            bmat[1][j] = -ei * p0[j][2];
            bmat[2][j] = -ei * p1[j][3] + t * p1[j][1];
            bmat[3][j] = ei * p1[j][2];
        }
        // D Aᵀ... solve Aᵀ Dᵀ = Bᵀ column by column: D = B A⁻¹ ⇔ Aᵀ Dᵀ = Bᵀ
        let mut out = [[0.0; 4]; 4];
        for r in 0..4 {
            // row r of D: x with Aᵀ x = (row r of B)
            let mut mtx = [[0.0; 5]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    mtx[i][j] = amat[j][i];
                }
                mtx[i][4] = bmat[r][i];
            }
            for k in 0..4 {
                let p = (k..4)
                    .max_by(|&i, &j| mtx[i][k].abs().total_cmp(&mtx[j][k].abs()))
                    .unwrap();
                mtx.swap(k, p);
                for i in k + 1..4 {
                    let f = mtx[i][k] / mtx[k][k];
                    for j in k..5 {
                        mtx[i][j] -= f * mtx[k][j];
                    }
                }
            }
            let mut x = [0.0; 4];
            for k in (0..4).rev() {
                let mut s = mtx[k][4];
                for j in k + 1..4 {
                    s -= mtx[k][j] * x[j];
                }
                x[k] = s / mtx[k][k];
            }
            out[r] = x;
        }
        out
    }

    /// PᵀQP for the segment's nodal form `d` (slots as in [`Relative::q`]) with P taking
    /// (u_near, r) to the nodal (u₁, u₂), and the scale of its terms.
    fn congruence(d: &[[f64; 4]; 4], rel: &Relative<f64>) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
        let mut p = [[0.0; 4]; 4];
        let (near, far) = if rel.s > 0.0 { (0, 2) } else { (2, 0) };
        for i in 0..2 {
            p[near + i][i] = 1.0;
            p[far + i][2 + i] = 1.0;
            for j in 0..2 {
                p[far + i][j] = rel.uu[i][j];
            }
        }
        let mut out = [[0.0; 4]; 4];
        let mut scale = [[0.0; 4]; 4];
        for a in 0..4 {
            for b in 0..4 {
                for i in 0..4 {
                    for j in 0..4 {
                        out[a][b] += p[i][a] * d[i][j] * p[j][b];
                        scale[a][b] += (p[i][a] * d[i][j] * p[j][b]).abs();
                    }
                }
            }
        }
        (out, scale)
    }

    #[test]
    fn relative_form_is_the_congruence_of_the_nodal_form() {
        // at |α|δ = 0.9 both forms are accurate: D̃ = PᵀDP entry by entry, to the rounding of
        // the sum PᵀDP; both directions, beam (with and without tension) and string
        for (t, ei, m) in [
            (872.0, 149.9, 0.3493),
            (0.0, 40.0, 1.3),
            (3000.0, 2000.0, 2.0),
            (500.0, 0.0, 0.9),
        ] {
            for omega in [3.0, 60.0, 400.0] {
                let waves = Waves::new(omega, ei, t, m);
                let len = match waves {
                    Waves::Beam { alpha, beta, .. } => 0.9 / alpha.max(beta),
                    Waves::String { k, .. } => 0.9 / k,
                };
                assert!(is_short(&waves, len) && !is_short(&waves, 1.2 * len));
                let d = match segment(&waves, len) {
                    Seg::Beam { d, .. } => d,
                    Seg::String { d, .. } => {
                        let mut q = [[0.0; 4]; 4];
                        q[0][0] = d[0][0];
                        q[0][2] = d[0][1];
                        q[2][0] = d[1][0];
                        q[2][2] = d[1][1];
                        q
                    }
                };
                for s in [len, -len] {
                    let rel = relative(&waves, s);
                    let (want, scale) = congruence(&d, &rel);
                    for a in 0..4 {
                        for b in 0..4 {
                            assert!(
                                (rel.q[a][b] - want[a][b]).abs() <= 1e-13 * scale[a][b],
                                "T={t} EI={ei} ω={omega} s={s}: [{a}][{b}] {} vs {}",
                                rel.q[a][b],
                                want[a][b]
                            );
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn transfer_over_a_short_segment_is_inverted_by_the_way_back_and_is_rigid_in_the_limit() {
        let (t, ei, m, omega) = (872.0, 149.9, 0.3493, 40.0);
        let waves = Waves::new(omega, ei, t, m);
        let (r, q) = match waves {
            Waves::Beam { r, q, .. } => (r, q),
            _ => unreachable!(),
        };
        for s in [0.3, 1e-3, 1e-9] {
            let (a, b) = (beam_transfer(ei, r, q, s), beam_transfer(ei, r, q, -s));
            for i in 0..4 {
                for j in 0..4 {
                    let v: f64 = (0..4).map(|k| a[i][k] * b[k][j]).sum();
                    let size: f64 = (0..4).map(|k| (a[i][k] * b[k][j]).abs()).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!(
                        (v - want).abs() <= 1e-14 * size.max(1.0),
                        "s={s} [{i}][{j}] {v}"
                    );
                }
            }
        }
        // the carried motion of a hair segment: w + sθ, θ, and its energy −mω²s, Ts
        let s = 1e-9;
        let rel = relative(&waves, s);
        assert!(rel_eq(rel.uu[0][1], s) && rel_eq(rel.uu[0][0], 1.0) && rel_eq(rel.uu[1][1], 1.0));
        assert!(rel_eq(rel.q[0][0], -m * omega * omega * s));
        assert!(rel_eq(rel.q[1][1], t * s));
        // and the stiff block is the Hermite one, 12EI/s³, −6EI/s², 4EI/s
        assert!(rel_eq(rel.q[2][2], 12.0 * ei / s.powi(3)));
        assert!(rel_eq(rel.q[2][3], -6.0 * ei / (s * s)));
        assert!(rel_eq(rel.q[3][3], 4.0 * ei / s));
    }

    fn rel_eq(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-6 * b.abs()
    }

    #[test]
    fn closed_form_segment_agrees_with_a_direct_solve_of_the_end_conditions() {
        for (l, t, ei, m) in [
            (3.0, 900.0, 120.0, 0.8),
            (40.0, 28_000.0, 1500.0, 1.6),
            (0.7, 0.0, 50.0, 2.0),
        ] {
            for omega in [5.0, 80.0, 700.0, 4000.0] {
                let d = beam_d(&segment(&Waves::new(omega, ei, t, m), l));
                let raw = raw_dynamic_stiffness(omega, l, t, ei, m);
                let norm = d.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
                for a in 0..4 {
                    for b in 0..4 {
                        assert!(
                            (d[a][b] - raw[a][b]).abs() < 1e-9 * norm,
                            "ω={omega} [{a}][{b}]: {} vs {}",
                            d[a][b],
                            raw[a][b]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn bare_pinned_count_equals_the_formula_with_and_without_interior_nodes() {
        for (l, t, ei, m) in [
            (7.32, 872.0, 149.9, 0.3493),
            (300.0, 28_000.0, 1500.0, 1.628),
        ] {
            let md = model(l, t, ei, m, "pinned", "pinned", "");
            let f_top = pinned_beam_frequency_hz(60, l, t, ei, m);
            for extra in [
                vec![],
                vec![0.37 * l],
                vec![0.1 * l, 0.5 * l, 0.77 * l, 0.9 * l],
            ] {
                let layout = Layout::new(&md, &extra);
                for i in 1..=997 {
                    let f = f_top * (i as f64 - 0.5) / 997.0;
                    let want = (1..200)
                        .take_while(|&n| pinned_beam_frequency_hz(n, l, t, ei, m) < f)
                        .count();
                    assert_eq!(
                        layout.count_below(2.0 * PI * f),
                        want,
                        "L={l} f={f} extra={extra:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn bare_pinned_frequencies_equal_the_closed_form() {
        for (l, t, ei, m) in [
            (7.32, 872.0, 149.9, 0.3493),
            (300.0, 28_000.0, 1500.0, 1.628),
            (2.0, 0.0, 50.0, 1.0),
        ] {
            let md = model(l, t, ei, m, "pinned", "pinned", "");
            let f = natural_frequencies_hz(&md, 40);
            assert_eq!(f.len(), 40);
            let mut worst = 0.0f64;
            for (i, fi) in f.iter().enumerate() {
                let want = pinned_beam_frequency_hz(i + 1, l, t, ei, m);
                worst = worst.max(rel(*fi, want));
                assert!(rel(*fi, want) < 1e-10, "L={l} n={} {fi} vs {want}", i + 1);
            }
            eprintln!("pinned L={l}: worst relative difference {worst:.1e}");
        }
    }

    #[test]
    fn bare_clamped_frequencies_equal_the_exact_root_including_a_drake_span() {
        for (l, t, ei, m, modes) in [
            (7.32, 872.0, 149.9, 0.3493, 30),
            (300.0, 28_000.0, 1500.0, 1.628, 50),
        ] {
            let md = model(l, t, ei, m, "clamped", "clamped", "");
            let f = natural_frequencies_hz(&md, modes);
            assert_eq!(f.len(), modes);
            let mut worst = 0.0f64;
            for (i, fi) in f.iter().enumerate() {
                let want = clamped_beam_frequency_hz(i + 1, l, t, ei, m);
                worst = worst.max(rel(*fi, want));
                assert!(rel(*fi, want) < 1e-10, "L={l} n={} {fi} vs {want}", i + 1);
            }
            eprintln!("clamped L={l}, {modes} modes: worst relative difference {worst:.1e}");
            // the same with interior nodes: overflow-safe assembly of long segments
            let layout = Layout::new(&md, &[0.213 * l, 0.5 * l, 0.61 * l]);
            for (i, fi) in f.iter().enumerate() {
                let w = 2.0 * PI * fi;
                assert_eq!(layout.count_below(w * (1.0 - 1e-9)), i);
                assert_eq!(layout.count_below(w * (1.0 + 1e-9)), i + 1);
            }
        }
    }

    #[test]
    fn string_limit_and_pure_beam_limit() {
        // EI = 0: the string, whatever the supports
        let (l, t, m) = (12.0, 500.0, 0.9);
        for (left, right) in [
            ("pinned", "pinned"),
            ("clamped", "clamped"),
            ("pinned", "clamped"),
        ] {
            let f = natural_frequencies_hz(&model(l, t, 0.0, m, left, right, ""), 20);
            for (i, fi) in f.iter().enumerate() {
                assert!(rel(*fi, string_frequency_hz(i + 1, l, t, m)) < 1e-12);
            }
        }
        // EI → 0: clamped frequencies tend to the string's, and agree with the exact root
        for ei in [1e-2, 1e-5, 1e-8] {
            let f = natural_frequencies_hz(&model(l, t, ei, m, "clamped", "clamped", ""), 10);
            for (i, fi) in f.iter().enumerate() {
                let fs = string_frequency_hz(i + 1, l, t, m);
                let fc = clamped_beam_frequency_hz(i + 1, l, t, ei, m);
                assert!(rel(*fi, fc) < 1e-10, "EI={ei} n={}", i + 1);
                assert!(*fi > fs && rel(*fi, fs) < 3.0 * (ei / t).sqrt() / l + 1e-12);
            }
        }
        // T = 0: the pure beam, clamped–clamped and pinned–clamped
        let (l, ei, m) = (1.7, 33.0, 0.45);
        let to_hz = |bl: f64| bl * bl / (l * l) * (ei / m).sqrt() / (2.0 * PI);
        let f = natural_frequencies_hz(&model(l, 0.0, ei, m, "clamped", "clamped", ""), 6);
        for (fi, bl) in f.iter().zip(clamped_pure_beam_roots(6)) {
            assert!(rel(*fi, to_hz(bl)) < 1e-10);
        }
        // tan βL = tanh βL
        let want = [
            3.926_602_312_047_919,
            7.068_582_745_628_732,
            10.210_176_122_813_031,
        ];
        let f = natural_frequencies_hz(&model(l, 0.0, ei, m, "pinned", "clamped", ""), 3);
        for (fi, bl) in f.iter().zip(want) {
            assert!(rel(*fi, to_hz(bl)) < 1e-10, "{fi} vs {}", to_hz(bl));
        }
    }

    #[test]
    fn string_with_a_central_mass_or_absorber_has_its_whole_spectrum() {
        // Midspan device of point stiffness k_eff(ω) on a pinned string: antisymmetric modes
        // are the string's even ones; symmetric ones solve k_eff sin kh + 2Tk cos kh = 0,
        // found here independently by a sign scan of the equation times (k_a − m_a ω²).
        let (l, t, m) = (10.0, 400.0, 0.5);
        let h = 0.5 * l;
        let c = (t / m).sqrt();
        let (big, ma, ka) = (1.3, 0.8, 2.0e3);
        type Equation = Box<dyn Fn(f64) -> f64>;
        let cases: [(String, Equation); 2] = [
            (
                format!("[[attachments]]\nposition = {h}\nmass = {big}\n"),
                Box::new(move |w: f64| {
                    let k = w / c;
                    -big * w * w * (k * h).sin() + 2.0 * t * k * (k * h).cos()
                }),
            ),
            (
                format!(
                    "[[attachments]]\nposition = {h}\nabsorber = {{ mass = {ma}, stiffness = {ka} }}\n"
                ),
                Box::new(move |w: f64| {
                    let k = w / c;
                    -ka * ma * w * w * (k * h).sin()
                        + 2.0 * t * k * (k * h).cos() * (ka - ma * w * w)
                }),
            ),
        ];
        const MODES: usize = 14;
        for (devices, equation) in &cases {
            let md = model(l, t, 0.0, m, "pinned", "pinned", devices);
            let got = natural_frequencies_hz(&md, MODES);
            let w_max = 2.0 * PI * string_frequency_hz(MODES + 2, l, t, m);
            let mut want: Vec<f64> = (1..=MODES + 2)
                .filter(|n| n % 2 == 0)
                .map(|n| string_frequency_hz(n, l, t, m))
                .collect();
            let steps = 100_000;
            let mut prev = (1e-9 * w_max, equation(1e-9 * w_max));
            for i in 1..=steps {
                let w = w_max * i as f64 / steps as f64;
                let g = equation(w);
                if (g < 0.0) != (prev.1 < 0.0) {
                    let (mut lo, mut hi) = (prev.0, w);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if (equation(mid) < 0.0) == (prev.1 < 0.0) {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    want.push(0.25 * (lo + hi) / PI);
                }
                prev = (w, g);
            }
            want.sort_by(f64::total_cmp);
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(rel(*g, *w) < 1e-10, "{devices}: mode {}: {g} vs {w}", i + 1);
            }
        }
    }

    #[test]
    fn the_count_steps_by_one_at_every_root_found() {
        let md = model(
            23.0,
            9000.0,
            260.0,
            1.1,
            "pinned",
            "clamped",
            "[[attachments]]\nposition = 3.1\nmass = 4.0\n\
             [[attachments]]\nposition = 11.71\nabsorber = { mass = 2.0, stiffness = 9000.0 }\n\
             [[attachments]]\nposition = 17.05\nmass = 1.5\nabsorber = { mass = 0.7, stiffness = 30000.0 }\n",
        );
        let f = natural_frequencies_hz(&md, 40);
        assert_eq!(f.len(), 40);
        for (i, fi) in f.iter().enumerate() {
            assert_eq!(
                count_below_hz(&md, fi * (1.0 - 1e-10)),
                i,
                "below mode {}",
                i + 1
            );
            assert_eq!(
                count_below_hz(&md, fi * (1.0 + 1e-10)),
                i + 1,
                "above mode {}",
                i + 1
            );
        }
        let (first, band) =
            natural_frequencies_between_hz(&md, f[9] * 0.999_999, f[19] * 1.000_001);
        assert_eq!(first, 10);
        assert_eq!(band.len(), 11);
        for (a, b) in band.iter().zip(&f[9..20]) {
            assert!(rel(*a, *b) < 1e-13);
        }
    }

    #[test]
    fn harmonic_response_of_a_string_equals_its_greens_function() {
        let (l, t, m) = (8.0, 300.0, 0.6);
        let md = model(l, t, 0.0, m, "pinned", "pinned", "");
        let (x0, f, amp) = (2.9, 7.3, 1.7);
        let k = 2.0 * PI * f * (m / t).sqrt();
        let xs: Vec<f64> = (0..=40).map(|i| l * i as f64 / 40.0).collect();
        let w = harmonic_displacement(&md, f, x0, amp, &xs, 0.0).unwrap();
        for (x, wi) in xs.iter().zip(&w) {
            let (a, b) = if *x <= x0 { (*x, x0) } else { (x0, *x) };
            let want = amp * (k * a).sin() * (k * (l - b)).sin() / (t * k * (k * l).sin());
            assert!((wi.re - want).abs() < 1e-12 * want.abs().max(1e-3) && wi.im == 0.0);
        }
    }

    #[test]
    fn harmonic_response_of_a_pinned_beam_equals_its_modal_series() {
        // T = 0 so the series converges as n⁻⁴; with tension as well
        for t in [0.0, 150.0] {
            let (l, ei, m) = (3.0, 80.0, 0.7);
            let md = model(l, t, ei, m, "pinned", "pinned", "");
            let (x0, f, amp) = (1.13, 23.0, 2.0);
            let omega = 2.0 * PI * f;
            let xs = [0.4, 1.13, 2.2, 2.95];
            let w = harmonic_displacement(&md, f, x0, amp, &xs, 0.0).unwrap();
            for (x, wi) in xs.iter().zip(&w) {
                let mut sum = 0.0;
                for n in 1..200_000 {
                    let kn = n as f64 * PI / l;
                    let wn2 = (ei * kn.powi(4) + t * kn * kn) / m;
                    sum += 2.0 / (m * l) * (kn * x0).sin() * (kn * x).sin() / (wn2 - omega * omega);
                }
                let want = amp * sum;
                assert!(
                    (wi.re - want).abs() < 1e-9 * want.abs(),
                    "T={t} x={x}: {} vs {want}",
                    wi.re
                );
            }
        }
    }

    #[test]
    fn damped_response_is_reciprocal_and_finite_at_resonance() {
        let md = model(
            40.0,
            15_000.0,
            400.0,
            1.3,
            "clamped",
            "pinned",
            "[[attachments]]\nposition = 6.6\nmass = 3.0\nabsorber = { mass = 1.2, stiffness = 4000.0, damping = 9.0 }\n",
        );
        let f1 = natural_frequencies_hz(&md, 3)[2];
        let (x1, x2) = (13.37, 29.0);
        for f in [f1, 0.77 * f1, 11.0] {
            let a = harmonic_displacement(&md, f, x1, 1.0, &[x2], 0.01).unwrap()[0];
            let b = harmonic_displacement(&md, f, x2, 1.0, &[x1], 0.01).unwrap()[0];
            assert!((a - b).abs() < 1e-10 * a.abs(), "{a:?} vs {b:?}");
            assert!(a.abs().is_finite() && a.abs() > 0.0);
        }
        // undamped at a natural frequency of the model the response grows without bound
        let md0 = model(40.0, 15_000.0, 400.0, 1.3, "clamped", "pinned", "");
        let f0 = natural_frequencies_hz(&md0, 2)[1];
        let at = harmonic_displacement(&md0, f0, x1, 1.0, &[x2], 0.0);
        let off = harmonic_displacement(&md0, 0.9 * f0, x1, 1.0, &[x2], 0.0).unwrap()[0];
        assert!(at.map_or(true, |w| w[0].abs() > 1e8 * off.abs()));
    }

    #[test]
    fn harmonic_solve_steps_around_a_segment_pole() {
        // f equal to the clamped frequency of the segment between two devices: D has a pole
        let (l, t, ei, m) = (20.0, 5000.0, 200.0, 1.0);
        let (xa, xb) = (4.0, 11.0);
        let fc = clamped_beam_frequency_hz(3, xb - xa, t, ei, m);
        let devices = format!(
            "[[attachments]]\nposition = {xa}\nmass = 2.0\n[[attachments]]\nposition = {xb}\nmass = 2.0\n"
        );
        let md = model(l, t, ei, m, "pinned", "pinned", &devices);
        let xs = [2.0, 6.0, 15.0];
        let at = harmonic_displacement(&md, fc, 15.5, 1.0, &xs, 0.0).unwrap();
        let delta = 1e-6;
        let up = harmonic_displacement(&md, fc * (1.0 + delta), 15.5, 1.0, &xs, 0.0).unwrap();
        let down = harmonic_displacement(&md, fc * (1.0 - delta), 15.5, 1.0, &xs, 0.0).unwrap();
        for ((a, u), d) in at.iter().zip(&up).zip(&down) {
            let mean = 0.5 * (u.re + d.re);
            assert!((a.re - mean).abs() < 1e-7 * mean.abs(), "{a:?} vs {mean}");
        }
    }
}
