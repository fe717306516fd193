//! The C¹ quintic Hermite element of the taut span: the cubic Hermite functions of the
//! nodal (w, θ) plus two interior bubbles, which together span every quintic in ξ.
//!
//! The local unknowns are (w₁, θ₁, w₂, θ₂, b₁, b₂): the cubic element's four, then the
//! amplitudes (m) of the bubbles
//!
//! ```text
//! B₁(ξ) = ξ²(1 − ξ)²            (even about the middle)
//! B₂(ξ) = ξ²(1 − ξ)²(2ξ − 1)    (odd about the middle)
//! ```
//!
//! which vanish with their slope at both nodes, so w and θ stay continuous across elements
//! and the bubbles belong to their element alone. With w'' cubic instead of linear, a
//! wave's relative frequency error falls as (kh)⁸ in bending and (kh)¹⁰ in tension instead
//! of the cubic's (kh)⁴ and (kh)⁶ (see [`crate::mesh`]).
//!
//! The matrices are the exact integrals of the products of these polynomials (rational
//! numbers, below over one denominator each, for h = 1); the nodal rotations' rows and
//! columns carry one factor h each, as in the cubic element.

use super::{Matrix6, LOCAL};

/// ∫₀¹ NₐN_b dξ · 27720 for h = 1, local order (w₁, θ₁, w₂, θ₂, b₁, b₂).
const MASS: [[f64; 6]; 6] = [
    [10296.0, 1452.0, 3564.0, -858.0, 462.0, -88.0],
    [1452.0, 264.0, 858.0, -198.0, 99.0, -11.0],
    [3564.0, 858.0, 10296.0, -1452.0, 462.0, 88.0],
    [-858.0, -198.0, -1452.0, 264.0, -99.0, -11.0],
    [462.0, 99.0, 462.0, -99.0, 44.0, 0.0],
    [-88.0, -11.0, 88.0, -11.0, 0.0, 4.0],
];
const MASS_DENOMINATOR: f64 = 27720.0;

/// ∫₀¹ N′ₐN′_b dξ · 630 for h = 1.
const TENSION: [[f64; 6]; 6] = [
    [756.0, 63.0, -756.0, 63.0, 0.0, -18.0],
    [63.0, 84.0, -63.0, -21.0, 21.0, -9.0],
    [-756.0, -63.0, 756.0, -63.0, 0.0, 18.0],
    [63.0, -21.0, -63.0, 84.0, -21.0, -9.0],
    [0.0, 21.0, 0.0, -21.0, 12.0, 0.0],
    [-18.0, -9.0, 18.0, -9.0, 0.0, 4.0],
];
const TENSION_DENOMINATOR: f64 = 630.0;

/// ∫₀¹ N″ₐN″_b dξ · 35 for h = 1: the bubbles' curvatures are orthogonal to the cubic's
/// (linear) ones and to each other, so bending does not couple them.
const BENDING: [[f64; 6]; 6] = [
    [420.0, 210.0, -420.0, 210.0, 0.0, 0.0],
    [210.0, 140.0, -210.0, 70.0, 0.0, 0.0],
    [-420.0, -210.0, 420.0, -210.0, 0.0, 0.0],
    [210.0, 70.0, -210.0, 140.0, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 28.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.0, 20.0],
];
const BENDING_DENOMINATOR: f64 = 35.0;

/// Powers of h each local unknown's function carries (θ's functions are h times a
/// polynomial in ξ).
const H_POWER: [i32; LOCAL] = [0, 1, 0, 1, 0, 0];

/// `table`·`c`/`denominator` with row a and column b scaled by h^(H_POWER[a] + H_POWER[b]).
fn scaled(table: &[[f64; 6]; 6], denominator: f64, c: f64, h: f64) -> Matrix6 {
    let mut out = [[0.0; LOCAL]; LOCAL];
    for a in 0..LOCAL {
        for b in 0..LOCAL {
            out[a][b] = table[a][b] * c / denominator * h.powi(H_POWER[a] + H_POWER[b]);
        }
    }
    out
}

/// Shape functions at ξ ∈ [0, 1] for an element of length `h` (m), multiplying
/// (w₁, θ₁, w₂, θ₂, b₁, b₂).
pub fn shape(xi: f64, h: f64) -> [f64; LOCAL] {
    let c = super::shape(xi, h);
    let s = xi * (1.0 - xi);
    let b1 = s * s;
    [c[0], c[1], c[2], c[3], b1, b1 * (2.0 * xi - 1.0)]
}

/// First derivatives d/dx of the shape functions.
pub fn shape_dx(xi: f64, h: f64) -> [f64; LOCAL] {
    let c = super::shape_dx(xi, h);
    // B₁ = s², s = ξ(1 − ξ): B₁′ = 2 s s′; B₂ = B₁ (2ξ − 1): B₂′ = B₁′(2ξ − 1) + 2 B₁
    let (s, ds) = (xi * (1.0 - xi), 1.0 - 2.0 * xi);
    let b1 = 2.0 * s * ds;
    let b2 = b1 * (2.0 * xi - 1.0) + 2.0 * s * s;
    [c[0], c[1], c[2], c[3], b1 / h, b2 / h]
}

/// Second derivatives d²/dx² of the shape functions.
pub fn shape_dxx(xi: f64, h: f64) -> [f64; LOCAL] {
    let c = super::shape_dxx(xi, h);
    // with s″ = −2: B₁″ = 2(s′² + s s″); B₂″ = B₁″(2ξ − 1) + 4 B₁′
    let (s, ds) = (xi * (1.0 - xi), 1.0 - 2.0 * xi);
    let d1 = 2.0 * s * ds;
    let dd1 = 2.0 * (ds * ds - 2.0 * s);
    let dd2 = dd1 * (2.0 * xi - 1.0) + 4.0 * d1;
    let h2 = h * h;
    [c[0], c[1], c[2], c[3], dd1 / h2, dd2 / h2]
}

/// The element's w on [0, 1] as polynomial coefficients in ξ (ascending powers, degree ≤ 5)
/// for the local values `v` on an element of length `h` (m).
pub fn polynomial(v: &[f64; LOCAL], h: f64) -> [f64; LOCAL] {
    // each function's coefficients, θ's per unit h
    const COEF: [[f64; 6]; 6] = [
        [1.0, 0.0, -3.0, 2.0, 0.0, 0.0],
        [0.0, 1.0, -2.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 3.0, -2.0, 0.0, 0.0],
        [0.0, 0.0, -1.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, -2.0, 1.0, 0.0],
        [0.0, 0.0, -1.0, 4.0, -5.0, 2.0],
    ];
    let mut p = [0.0; LOCAL];
    for (a, row) in COEF.iter().enumerate() {
        let amp = v[a] * h.powi(H_POWER[a]);
        for (pk, c) in p.iter_mut().zip(row) {
            *pk += amp * c;
        }
    }
    p
}

/// Consistent mass matrix of an element of length `h` (m) and mass per length `m` (kg/m).
pub fn mass(h: f64, m: f64) -> Matrix6 {
    scaled(&MASS, MASS_DENOMINATOR, m * h, h)
}

/// Bending stiffness of an element of length `h` (m) and rigidity `ei` (N m²).
pub fn bending_stiffness(h: f64, ei: f64) -> Matrix6 {
    scaled(&BENDING, BENDING_DENOMINATOR, ei / (h * h * h), h)
}

/// Consistent geometric stiffness of the tension `t` (N) for an element of length `h` (m).
pub fn geometric_stiffness(h: f64, t: f64) -> Matrix6 {
    scaled(&TENSION, TENSION_DENOMINATOR, t / h, h)
}

/// Total element stiffness: bending plus tension.
pub fn stiffness(h: f64, ei: f64, t: f64) -> Matrix6 {
    let kb = bending_stiffness(h, ei);
    let kg = geometric_stiffness(h, t);
    let mut k = [[0.0; LOCAL]; LOCAL];
    for a in 0..LOCAL {
        for b in 0..LOCAL {
            k[a][b] = kb[a][b] + kg[a][b];
        }
    }
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::tests::assert_close;

    /// n-point Gauss–Legendre on [0, 1] (Newton on Pₙ from Chebyshev guesses): exact for
    /// polynomials of degree ≤ 2n − 1.
    fn gauss(n: usize) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
                let mut dp = 1.0;
                for _ in 0..100 {
                    // P_n(x) and P_n'(x) by the three-term recurrence
                    let (mut p0, mut p1) = (1.0, x);
                    for k in 2..=n {
                        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                        (p0, p1) = (p1, p2);
                    }
                    dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                    let dx = p1 / dp;
                    x -= dx;
                    if dx.abs() < 1e-16 {
                        break;
                    }
                }
                let w = 2.0 / ((1.0 - x * x) * dp * dp);
                (0.5 * (x + 1.0), 0.5 * w)
            })
            .collect()
    }

    fn integrate(h: f64, f: impl Fn(f64) -> [f64; LOCAL], scale: f64) -> Matrix6 {
        let mut out = [[0.0; LOCAL]; LOCAL];
        for (xi, w) in gauss(6) {
            let v = f(xi);
            for a in 0..LOCAL {
                for b in 0..LOCAL {
                    out[a][b] += w * h * scale * v[a] * v[b];
                }
            }
        }
        out
    }

    #[test]
    fn gauss_rule_integrates_degree_eleven_exactly() {
        let s: f64 = gauss(6).iter().map(|(x, w)| w * x.powi(11)).sum();
        assert!((s - 1.0 / 12.0).abs() < 1e-15, "{s}");
    }

    #[test]
    fn closed_form_matrices_equal_quadrature_of_the_energies() {
        let (h, m, ei, t) = (0.37, 1.7, 23.0, 910.0);
        assert_close(mass(h, m), integrate(h, |xi| shape(xi, h), m));
        assert_close(
            bending_stiffness(h, ei),
            integrate(h, |xi| shape_dxx(xi, h), ei),
        );
        assert_close(
            geometric_stiffness(h, t),
            integrate(h, |xi| shape_dx(xi, h), t),
        );
    }

    #[test]
    fn derivatives_match_finite_differences_and_the_polynomial() {
        let h = 0.8;
        let v = [0.3, -1.1, 0.7, 2.0, -0.4, 0.9];
        let p = polynomial(&v, h);
        for &xi in &[0.0, 0.1, 0.45, 0.9, 1.0] {
            let d = 1e-6;
            let (a, b) = (shape(xi + d, h), shape(xi - d, h));
            let (da, db) = (shape_dx(xi + d, h), shape_dx(xi - d, h));
            let (n, n1, n2) = (shape(xi, h), shape_dx(xi, h), shape_dxx(xi, h));
            for k in 0..LOCAL {
                assert!(((a[k] - b[k]) / (2.0 * d * h) - n1[k]).abs() < 1e-8);
                assert!(((da[k] - db[k]) / (2.0 * d * h) - n2[k]).abs() < 1e-6);
            }
            let w: f64 = n.iter().zip(v).map(|(a, b)| a * b).sum();
            let wp: f64 = p.iter().rev().fold(0.0, |s, c| s * xi + c);
            assert!((w - wp).abs() < 1e-14, "{xi}: {w} vs {wp}");
        }
    }

    #[test]
    fn bubbles_vanish_with_their_slope_at_the_nodes_and_span_the_quintics() {
        let h = 1.3;
        for xi in [0.0, 1.0] {
            let (n, d) = (shape(xi, h), shape_dx(xi, h));
            assert_eq!([n[4], n[5], d[4], d[5]], [0.0; 4]);
        }
        // ξ⁵ (any quintic): nodal values and slopes from it, bubbles from two interior
        // points; then the element reproduces it everywhere
        let f = |xi: f64| xi.powi(5);
        let df = |xi: f64| 5.0 * xi.powi(4) / h;
        let cubic = |xi: f64| -> f64 {
            let n = shape(xi, h);
            n[0] * f(0.0) + n[1] * df(0.0) + n[2] * f(1.0) + n[3] * df(1.0)
        };
        // at ξ = 1/4 and 3/4: B₁ = 9/256 each, B₂ = ∓9/512
        let (r1, r2) = (f(0.25) - cubic(0.25), f(0.75) - cubic(0.75));
        let b1 = (r1 + r2) / (2.0 * 9.0 / 256.0);
        let b2 = (r2 - r1) / (2.0 * 9.0 / 512.0);
        let v = [f(0.0), df(0.0), f(1.0), df(1.0), b1, b2];
        for xi in [0.1, 0.37, 0.5, 0.93] {
            let w: f64 = shape(xi, h).iter().zip(v).map(|(a, b)| a * b).sum();
            assert!((w - f(xi)).abs() < 1e-14, "{xi}: {w}");
        }
    }

    #[test]
    fn rigid_motion_has_no_strain_energy_and_full_mass() {
        let (h, m) = (0.5, 2.0);
        let u = [1.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let quad = |a: &Matrix6| -> f64 {
            (0..LOCAL)
                .map(|i| (0..LOCAL).map(|j| u[i] * a[i][j] * u[j]).sum::<f64>())
                .sum()
        };
        assert!(quad(&stiffness(h, 3.0, 7.0)).abs() < 1e-12);
        assert!((quad(&mass(h, m)) - m * h).abs() < 1e-14);
    }
}
