//! The cubic Hermite beam element under tension.
//!
//! One element spans `h` metres between two nodes, each carrying the transverse
//! displacement w (m) and the rotation θ = dw/dx (rad). The displacement inside the element
//! is w(ξ) = N₁ w₁ + N₂ θ₁ + N₃ w₂ + N₄ θ₂ with ξ = (x − x₁)/h ∈ [0, 1] and the Hermite
//! cubics below, so w and θ are continuous across elements (C¹).
//!
//! From the energies
//!
//! ```text
//! kinetic   ½ ∫ m ẇ² dx                     → consistent mass  M = m h/420 [156 22h 54 −13h; …]
//! bending   ½ ∫ EI (w'')² dx                → bending K_b      = EI/h³ [12 6h −12 6h; …]
//! tension   ½ ∫ T (w')² dx                  → geometric K_g    = T/(30h) [36 3h −36 3h; …]
//! ```
//!
//! all integrated exactly. The consistent geometric stiffness (not the string-only T/h
//! "P-delta" form) keeps the element's frequency error of order h⁴ for every mix of
//! tension and bending.
//!
//! The taut span uses the [`quintic`] element by default ([`Kind`], the `[mesh] element`
//! key, `"auto"` unless it says `"cubic"`; see [`crate::mesh::element_of`]): the same nodal
//! (w, θ) plus two interior bubble amplitudes per element. Whatever
//! reads a field along the span goes through [`Kind`]'s functions, which give both elements
//! in the quintic's local order (w₁, θ₁, w₂, θ₂, b₁, b₂), the cubic's bubble entries zero.

pub mod quintic;

/// A 4×4 element matrix in the local order (w₁, θ₁, w₂, θ₂).
pub type Matrix4 = [[f64; 4]; 4];

/// Most local unknowns of a taut element (the quintic's).
pub const LOCAL: usize = 6;

/// A 6×6 element matrix in the local order (w₁, θ₁, w₂, θ₂, b₁, b₂).
pub type Matrix6 = [[f64; LOCAL]; LOCAL];

/// The element of the taut span.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kind {
    /// Cubic Hermite: (w, θ) at the nodes (the sagged span's, and where `[mesh] element =
    /// "auto"` finds the quintic's estimate not derived; `Kind::default()`).
    #[default]
    Cubic,
    /// C¹ quintic: (w, θ) at the nodes and two interior bubbles per element ([`quintic`]).
    Quintic,
}

/// Serialised as its [`Kind::name`] (`"cubic"`, `"quintic"`), as the key spells it.
impl serde::Serialize for Kind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl Kind {
    /// The name the `[mesh] element` key spells.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Cubic => "cubic",
            Kind::Quintic => "quintic",
        }
    }

    /// How tables name the element: "Hermite" (the cubic, as tables have always said) or
    /// "quintic Hermite".
    pub fn label(self) -> &'static str {
        match self {
            Kind::Cubic => "Hermite",
            Kind::Quintic => "quintic Hermite",
        }
    }

    /// The choice a `[mesh] element` key (or `--element`) spells: `Some(None)` for `"auto"`
    /// (the engine chooses, [`crate::mesh::element_of`]), `Some(Some(kind))` for `"cubic"` or
    /// `"quintic"`, `None` for anything else.
    pub fn from_choice(name: &str) -> Option<Option<Kind>> {
        if name == "auto" {
            Some(None)
        } else {
            Kind::from_name(name).map(Some)
        }
    }

    /// The element named `name` (`"cubic"` or `"quintic"`), if any.
    pub fn from_name(name: &str) -> Option<Kind> {
        match name {
            "cubic" => Some(Kind::Cubic),
            "quintic" => Some(Kind::Quintic),
            _ => None,
        }
    }

    /// Interior unknowns per element: 0 (cubic) or 2 (quintic).
    pub fn interior(self) -> usize {
        match self {
            Kind::Cubic => 0,
            Kind::Quintic => 2,
        }
    }

    /// Shape functions at ξ for an element of length `h` (m), local order
    /// (w₁, θ₁, w₂, θ₂, b₁, b₂) (the cubic's bubble entries 0).
    pub fn shape(self, xi: f64, h: f64) -> [f64; LOCAL] {
        match self {
            Kind::Cubic => pad(shape(xi, h)),
            Kind::Quintic => quintic::shape(xi, h),
        }
    }

    /// First derivatives d/dx of [`Kind::shape`].
    pub fn shape_dx(self, xi: f64, h: f64) -> [f64; LOCAL] {
        match self {
            Kind::Cubic => pad(shape_dx(xi, h)),
            Kind::Quintic => quintic::shape_dx(xi, h),
        }
    }

    /// Second derivatives d²/dx² of [`Kind::shape`].
    pub fn shape_dxx(self, xi: f64, h: f64) -> [f64; LOCAL] {
        match self {
            Kind::Cubic => pad(shape_dxx(xi, h)),
            Kind::Quintic => quintic::shape_dxx(xi, h),
        }
    }

    /// Consistent mass (kg …) of an element of length `h` (m), mass per length `m` (kg/m).
    pub fn mass(self, h: f64, m: f64) -> Matrix6 {
        match self {
            Kind::Cubic => pad_matrix(mass(h, m)),
            Kind::Quintic => quintic::mass(h, m),
        }
    }

    /// Bending stiffness of an element of length `h` (m) and rigidity `ei` (N m²).
    pub fn bending_stiffness(self, h: f64, ei: f64) -> Matrix6 {
        match self {
            Kind::Cubic => pad_matrix(bending_stiffness(h, ei)),
            Kind::Quintic => quintic::bending_stiffness(h, ei),
        }
    }

    /// Bending plus tension stiffness, `ei` (N m²), `t` (N), of an element of length `h` (m).
    pub fn stiffness(self, h: f64, ei: f64, t: f64) -> Matrix6 {
        match self {
            Kind::Cubic => pad_matrix(stiffness(h, ei, t)),
            Kind::Quintic => quintic::stiffness(h, ei, t),
        }
    }
}

fn pad(v: [f64; 4]) -> [f64; LOCAL] {
    [v[0], v[1], v[2], v[3], 0.0, 0.0]
}

fn pad_matrix(m: Matrix4) -> Matrix6 {
    let mut out = [[0.0; LOCAL]; LOCAL];
    for a in 0..4 {
        out[a][..4].copy_from_slice(&m[a]);
    }
    out
}

/// Hermite shape functions at ξ ∈ [0, 1] for an element of length `h` (m):
/// `[N₁, N₂, N₃, N₄]`, multiplying (w₁, θ₁, w₂, θ₂).
pub fn shape(xi: f64, h: f64) -> [f64; 4] {
    let x2 = xi * xi;
    let x3 = x2 * xi;
    [
        1.0 - 3.0 * x2 + 2.0 * x3,
        h * (xi - 2.0 * x2 + x3),
        3.0 * x2 - 2.0 * x3,
        h * (x3 - x2),
    ]
}

/// First derivatives d/dx of the shape functions (1/m for N₁, N₃; dimensionless for N₂, N₄).
pub fn shape_dx(xi: f64, h: f64) -> [f64; 4] {
    let x2 = xi * xi;
    [
        (-6.0 * xi + 6.0 * x2) / h,
        1.0 - 4.0 * xi + 3.0 * x2,
        (6.0 * xi - 6.0 * x2) / h,
        3.0 * x2 - 2.0 * xi,
    ]
}

/// Second derivatives d²/dx² of the shape functions.
pub fn shape_dxx(xi: f64, h: f64) -> [f64; 4] {
    [
        (-6.0 + 12.0 * xi) / (h * h),
        (-4.0 + 6.0 * xi) / h,
        (6.0 - 12.0 * xi) / (h * h),
        (6.0 * xi - 2.0) / h,
    ]
}

/// Consistent mass matrix (kg, kg m, kg m²) of an element of length `h` (m) and mass per
/// length `m` (kg/m).
pub fn mass(h: f64, m: f64) -> Matrix4 {
    let c = m * h / 420.0;
    let h2 = h * h;
    [
        [156.0 * c, 22.0 * h * c, 54.0 * c, -13.0 * h * c],
        [22.0 * h * c, 4.0 * h2 * c, 13.0 * h * c, -3.0 * h2 * c],
        [54.0 * c, 13.0 * h * c, 156.0 * c, -22.0 * h * c],
        [-13.0 * h * c, -3.0 * h2 * c, -22.0 * h * c, 4.0 * h2 * c],
    ]
}

/// Bending stiffness of an element of length `h` (m) and rigidity `ei` (N m²).
pub fn bending_stiffness(h: f64, ei: f64) -> Matrix4 {
    let c = ei / (h * h * h);
    let h2 = h * h;
    [
        [12.0 * c, 6.0 * h * c, -12.0 * c, 6.0 * h * c],
        [6.0 * h * c, 4.0 * h2 * c, -6.0 * h * c, 2.0 * h2 * c],
        [-12.0 * c, -6.0 * h * c, 12.0 * c, -6.0 * h * c],
        [6.0 * h * c, 2.0 * h2 * c, -6.0 * h * c, 4.0 * h2 * c],
    ]
}

/// Consistent geometric stiffness of the tension `t` (N) for an element of length `h` (m).
pub fn geometric_stiffness(h: f64, t: f64) -> Matrix4 {
    let c = t / (30.0 * h);
    let h2 = h * h;
    [
        [36.0 * c, 3.0 * h * c, -36.0 * c, 3.0 * h * c],
        [3.0 * h * c, 4.0 * h2 * c, -3.0 * h * c, -h2 * c],
        [-36.0 * c, -3.0 * h * c, 36.0 * c, -3.0 * h * c],
        [3.0 * h * c, -h2 * c, -3.0 * h * c, 4.0 * h2 * c],
    ]
}

/// Total element stiffness: bending plus tension.
pub fn stiffness(h: f64, ei: f64, t: f64) -> Matrix4 {
    let kb = bending_stiffness(h, ei);
    let kg = geometric_stiffness(h, t);
    let mut k = [[0.0; 4]; 4];
    for a in 0..4 {
        for b in 0..4 {
            k[a][b] = kb[a][b] + kg[a][b];
        }
    }
    k
}

/// Five-point Gauss–Legendre on [0, 1] as (ξ, weight): exact for polynomials of degree ≤ 9.
pub fn gauss5() -> [(f64, f64); 5] {
    let a = (245.0f64 - 14.0 * (70.0f64).sqrt()).sqrt() / 21.0;
    let b = (245.0f64 + 14.0 * (70.0f64).sqrt()).sqrt() / 21.0;
    let wa = (322.0 + 13.0 * 70f64.sqrt()) / 900.0;
    let wb = (322.0 - 13.0 * 70f64.sqrt()) / 900.0;
    let w0 = 128.0 / 225.0;
    let map = |x: f64, w: f64| (0.5 * (x + 1.0), 0.5 * w);
    [
        map(-b, wb),
        map(-a, wa),
        map(0.0, w0),
        map(a, wa),
        map(b, wb),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrate(h: f64, f: impl Fn(f64) -> Matrix4) -> Matrix4 {
        let mut out = [[0.0; 4]; 4];
        for (xi, w) in gauss5() {
            let v = f(xi);
            for a in 0..4 {
                for b in 0..4 {
                    out[a][b] += w * h * v[a][b];
                }
            }
        }
        out
    }

    fn outer(u: [f64; 4], v: [f64; 4]) -> Matrix4 {
        let mut o = [[0.0; 4]; 4];
        for a in 0..4 {
            for b in 0..4 {
                o[a][b] = u[a] * v[b];
            }
        }
        o
    }

    /// Entry by entry within 1e-13 of `a`'s largest entry (the element matrices' tests, here
    /// and in [`super::quintic`]).
    pub(crate) fn assert_close<const N: usize>(a: [[f64; N]; N], b: [[f64; N]; N]) {
        let scale = a.iter().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..N {
            for j in 0..N {
                assert!(
                    (a[i][j] - b[i][j]).abs() <= 1e-13 * scale,
                    "{i},{j}: {} vs {}",
                    a[i][j],
                    b[i][j]
                );
            }
        }
    }

    #[test]
    fn closed_form_matrices_equal_quadrature_of_the_energies() {
        let (h, m, ei, t) = (0.37, 1.7, 23.0, 910.0);
        assert_close(
            mass(h, m),
            integrate(h, |xi| {
                let n = shape(xi, h);
                outer(n, n).map(|r| r.map(|x| m * x))
            }),
        );
        assert_close(
            bending_stiffness(h, ei),
            integrate(h, |xi| {
                let n = shape_dxx(xi, h);
                outer(n, n).map(|r| r.map(|x| ei * x))
            }),
        );
        assert_close(
            geometric_stiffness(h, t),
            integrate(h, |xi| {
                let n = shape_dx(xi, h);
                outer(n, n).map(|r| r.map(|x| t * x))
            }),
        );
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 0.8;
        for &xi in &[0.1, 0.45, 0.9] {
            let d = 1e-6;
            let (p, q) = (shape(xi + d, h), shape(xi - d, h));
            let (dp, dq) = (shape_dx(xi + d, h), shape_dx(xi - d, h));
            let n1 = shape_dx(xi, h);
            let n2 = shape_dxx(xi, h);
            for a in 0..4 {
                assert!(((p[a] - q[a]) / (2.0 * d * h) - n1[a]).abs() < 1e-8);
                assert!(((dp[a] - dq[a]) / (2.0 * d * h) - n2[a]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn rigid_motion_has_no_strain_energy_and_full_mass() {
        // w = 1 everywhere: nodal (1, 0, 1, 0)
        let (h, m) = (0.5, 2.0);
        let u = [1.0, 0.0, 1.0, 0.0];
        let k = stiffness(h, 3.0, 7.0);
        let me = mass(h, m);
        let quad = |a: &Matrix4| -> f64 {
            (0..4)
                .map(|i| (0..4).map(|j| u[i] * a[i][j] * u[j]).sum::<f64>())
                .sum()
        };
        assert!(quad(&k).abs() < 1e-12);
        assert!((quad(&me) - m * h).abs() < 1e-14);
    }
}
