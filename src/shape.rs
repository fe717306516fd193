//! Reading a deflected shape: w(x) between nodes from the element's shape functions, its
//! zero crossings (the *nodes* of a mode), the extremum of each loop between them (the
//! *antinodes*), and the loop lengths.
//!
//! Zero crossings and extrema are found inside each element from the element's own
//! polynomial (the cubic, or the quintic with its bubbles), not from nodal values, so they
//! are as accurate as the displacement field itself.

use crate::element::{self, Kind};
use crate::fe::System;

/// An element's w(ξ) as coefficients of ascending powers of ξ, degree ≤ 5 (a cubic's top
/// two zero).
type Poly = [f64; 6];

/// Where a shape crosses zero and peaks.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeFeatures {
    /// Interior zero crossings of w (m from the left support), ascending.
    pub nodes_m: Vec<f64>,
    /// Position of the largest |w| in each loop (m), one per loop.
    pub antinodes_m: Vec<f64>,
    /// Signed w at each antinode (same units as the shape).
    pub antinode_values: Vec<f64>,
    /// Loop lengths (m): distances between consecutive supports/nodes.
    pub loop_lengths_m: Vec<f64>,
    /// Largest |w| along the span.
    pub max_abs: f64,
}

/// The cubic w(ξ) = c0 + c1 ξ + c2 ξ² + c3 ξ³ of one element from its nodal values.
fn cubic(v: [f64; 4], h: f64) -> [f64; 4] {
    let [w1, t1, w2, t2] = v;
    [
        w1,
        h * t1,
        -3.0 * w1 - 2.0 * h * t1 + 3.0 * w2 - h * t2,
        2.0 * w1 + h * t1 - 2.0 * w2 + h * t2,
    ]
}

/// The polynomial of element `e` of `sys` for the DOF vector `u`.
fn element_poly(sys: &System, u: &[f64], e: usize) -> Poly {
    let h = sys.mesh.element_length(e);
    match sys.dofs.element {
        Kind::Cubic => {
            let c = cubic(sys.element_values(u, e), h);
            [c[0], c[1], c[2], c[3], 0.0, 0.0]
        }
        Kind::Quintic => element::quintic::polynomial(&sys.local_values(u, e), h),
    }
}

fn eval(c: &Poly, xi: f64) -> f64 {
    // with c₄ = c₅ = 0 every step is exact, so a cubic evaluates as its own Horner scheme
    ((((c[5] * xi + c[4]) * xi + c[3]) * xi + c[2]) * xi + c[1]) * xi + c[0]
}

/// The sign change of the polynomial `c` in [p, q], where it leaves the sign `s_lo`, by the
/// Illinois variant of regula falsi (superlinear, never leaves the bracket), to ~1e-15 of
/// the element.
fn root_in(c: &Poly, p: f64, q: f64, s_lo: f64) -> f64 {
    let (mut a, mut b) = (p, q);
    // signed so that fa > 0 ≥ fb on the bracket
    let (mut fa, mut fb) = (s_lo * eval(c, a), s_lo * eval(c, b));
    if fa <= 0.0 {
        return a;
    }
    let mut side = 0i8;
    for _ in 0..100 {
        if b - a <= 1e-15 || fa == fb {
            break;
        }
        let x = (a * fb - b * fa) / (fb - fa);
        let fx = s_lo * eval(c, x);
        if fx > 0.0 {
            a = x;
            fa = fx;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            b = x;
            fb = fx;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
        if fx == 0.0 {
            return x;
        }
    }
    0.5 * (a + b)
}

/// The stationary points of the polynomial `c` strictly inside (0, 1), ascending:
/// `(points, count)`; a cubic's from its derivative's closed form, a quintic's by
/// [`roots_inside`] of its quartic derivative.
fn stationary_points(c: &Poly) -> ([f64; 4], usize) {
    if c[4] != 0.0 || c[5] != 0.0 {
        return roots_inside(&derivative(c));
    }
    quadratic_roots(3.0 * c[3], 2.0 * c[2], c[1])
}

/// The coefficients of dc/dξ.
fn derivative(c: &Poly) -> Poly {
    [c[1], 2.0 * c[2], 3.0 * c[3], 4.0 * c[4], 5.0 * c[5], 0.0]
}

/// The simple roots of the polynomial `c` (degree ≤ 4) strictly inside (0, 1), ascending:
/// the roots of its derivative cut (0, 1) into pieces on which it is monotone, and a piece
/// whose ends differ in sign holds one root, found by [`root_in`]. (A double root, where the
/// polynomial touches zero without changing sign, is no stationary point of the shape.)
fn roots_inside(c: &Poly) -> ([f64; 4], usize) {
    let scale: f64 = c.iter().map(|v| v.abs()).sum();
    let top = (0..6).rev().find(|&k| c[k].abs() > 1e-14 * scale);
    let cuts = match top {
        None | Some(0) => return ([0.0; 4], 0),
        Some(1 | 2) => {
            let (r, n) = quadratic_roots(c[2], c[1], c[0]);
            return ([r[0], r[1], 0.0, 0.0], n);
        }
        Some(n) if one_signed(c, n) => return ([0.0; 4], 0),
        Some(_) => roots_inside(&derivative(c)),
    };
    let mut ends = [0.0; 6];
    ends[1..=cuts.1].copy_from_slice(&cuts.0[..cuts.1]);
    ends[cuts.1 + 1] = 1.0;
    let mut roots = [0.0; 4];
    let mut found = 0;
    for w in ends[..cuts.1 + 2].windows(2) {
        let (fa, fb) = (eval(c, w[0]), eval(c, w[1]));
        if fa != 0.0 && fa.signum() != fb.signum() && found < 4 {
            let x = root_in(c, w[0], w[1], fa.signum());
            if x > 0.0 && x < 1.0 {
                roots[found] = x;
                found += 1;
            }
        }
    }
    (roots, found)
}

/// True when the polynomial `c` of degree `n` (≤ 5) has Bernstein coefficients on [0, 1] of
/// one strict sign: it then has no root there (it lies in their convex hull), which settles
/// most elements of a smooth mode without the recursion of [`roots_inside`].
fn one_signed(c: &Poly, n: usize) -> bool {
    // b_i = Σ_{j ≤ i} C(i, j)/C(n, j) c_j, the weights tabulated once ([`BERNSTEIN`])
    let w = &BERNSTEIN[n];
    let mut sign = 0.0f64;
    for (i, row) in w.iter().enumerate().take(n + 1) {
        let b: f64 = row[..=i].iter().zip(c).map(|(a, cj)| a * cj).sum();
        if b == 0.0 || (sign != 0.0 && b.signum() != sign) {
            return false;
        }
        sign = b.signum();
    }
    true
}

/// `BERNSTEIN[n][i][j]` = C(i, j)/C(n, j) for j ≤ i ≤ n ≤ 5 (0 elsewhere): the weights of
/// the power coefficients in the Bernstein coefficients of a degree-n polynomial on [0, 1].
const BERNSTEIN: [[[f64; 6]; 6]; 6] = {
    const fn binom(a: usize, b: usize) -> f64 {
        let mut acc = 1.0;
        let mut k = 0;
        while k < b {
            acc = acc * (a - k) as f64 / (k + 1) as f64;
            k += 1;
        }
        acc
    }
    let mut t = [[[0.0; 6]; 6]; 6];
    let mut n = 0;
    while n < 6 {
        let mut i = 0;
        while i <= n {
            let mut j = 0;
            while j <= i {
                t[n][i][j] = binom(i, j) / binom(n, j);
                j += 1;
            }
            i += 1;
        }
        n += 1;
    }
    t
};

/// The roots of a ξ² + b ξ + cc strictly inside (0, 1), ascending: `(points, count)`.
fn quadratic_roots(a: f64, b: f64, cc: f64) -> ([f64; 4], usize) {
    let mut roots = [0.0; 4];
    let mut found = 0;
    let scale = a.abs() + b.abs() + cc.abs();
    if scale == 0.0 {
        return (roots, 0);
    }
    let mut keep = |x: f64| {
        if x > 0.0 && x < 1.0 {
            roots[found] = x;
            found += 1;
        }
    };
    if a.abs() <= 1e-14 * scale {
        if b != 0.0 {
            keep(-cc / b);
        }
    } else {
        let disc = b * b - 4.0 * a * cc;
        if disc >= 0.0 {
            let q = -0.5 * (b + disc.sqrt().copysign(b));
            keep(q / a);
            if q != 0.0 {
                keep(cc / q);
            }
        }
    }
    if found == 2 && roots[1] < roots[0] {
        roots.swap(0, 1);
    }
    (roots, found)
}

/// Finds nodes, antinodes and loops of the conductor part of the DOF vector `u`.
///
/// A crossing counts when w changes sign between points where |w| exceeds
/// `1e-9 · max|w|`; crossings within 10⁻⁹ L of a support are the support itself.
pub fn features(sys: &System, u: &[f64]) -> ShapeFeatures {
    let mesh = &sys.mesh;
    let length = mesh.length();
    // candidates: element polynomials, extrema inside elements and at nodes
    // (x, w) in ascending x: each element's left node, then its stationary points
    let mut extrema: Vec<(f64, f64)> = Vec::with_capacity(3 * mesh.elements() + 1);
    // per element: its polynomial and the cuts 0 < … < 1 at its stationary points, between
    // which it is monotone (`cuts[..count]`)
    let mut cubics: Vec<(Poly, [f64; 6], usize)> = Vec::with_capacity(mesh.elements());
    for e in 0..mesh.elements() {
        let h = mesh.element_length(e);
        let c = element_poly(sys, u, e);
        extrema.push((mesh.x[e], c[0]));
        let (inside, k) = stationary_points(&c);
        let mut cuts = [0.0; 6];
        for (j, &xi) in inside[..k].iter().enumerate() {
            extrema.push((mesh.x[e] + xi * h, eval(&c, xi)));
            cuts[j + 1] = xi;
        }
        cuts[k + 1] = 1.0;
        cubics.push((c, cuts, k + 2));
    }
    let last = cubics.last().map(|(c, _, _)| eval(c, 1.0)).unwrap_or(0.0);
    extrema.push((length, last));
    let max_abs = extrema.iter().fold(0.0f64, |m, &(_, w)| m.max(w.abs()));
    let floor = 1e-9 * max_abs;

    // zero crossings: scan element by element, subdividing each polynomial at its stationary
    // points so that each piece is monotone and holds at most one root
    let mut nodes = Vec::new();
    let mut prev_sign = 0i8;
    for (e, (c, cuts, count)) in cubics.iter().enumerate() {
        let h = mesh.element_length(e);
        for w in cuts[..*count].windows(2) {
            let (p, q) = (w[0], w[1]);
            let (wp, wq) = (eval(c, p), eval(c, q));

            let sign_of = |v: f64| {
                if v > floor {
                    1i8
                } else if v < -floor {
                    -1
                } else {
                    0
                }
            };
            if prev_sign == 0 {
                prev_sign = sign_of(wp);
            }
            let sq = sign_of(wq);
            if sq != 0 && prev_sign != 0 && sq != prev_sign {
                // the sign left `prev_sign` by q; bisect for the last point still carrying it
                // (w(p) may itself be a round-off-sized value of either sign)
                let x = mesh.x[e] + root_in(c, p, q, f64::from(prev_sign)) * h;
                if x > 1e-9 * length && x < length * (1.0 - 1e-9) {
                    nodes.push(x);
                }
            }
            if sq != 0 {
                prev_sign = sq;
            }
        }
    }
    // loops between supports and nodes; antinode = largest |w| inside each loop
    let mut bounds = vec![0.0];
    bounds.extend(&nodes);
    bounds.push(length);
    // one sweep over the extrema, in order of position, assigns each to its loop
    let loops = bounds.len() - 1;
    let mut antinodes: Vec<f64> = bounds.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let mut values = vec![0.0f64; loops];
    let mut l = 0;
    for &(x, v) in &extrema {
        while l + 1 < loops && x > bounds[l + 1] {
            l += 1;
        }
        if v.abs() > values[l].abs() {
            values[l] = v;
            antinodes[l] = x;
        }
    }
    ShapeFeatures {
        loop_lengths_m: bounds.windows(2).map(|w| w[1] - w[0]).collect(),
        nodes_m: nodes,
        antinodes_m: antinodes,
        antinode_values: values,
        max_abs,
    }
}

/// w at `count` evenly spaced stations including both supports: (x, w) pairs.
pub fn sample(sys: &System, u: &[f64], count: usize) -> Vec<(f64, f64)> {
    let length = sys.mesh.length();
    let count = count.max(2);
    (0..count)
        .map(|i| {
            let x = length * i as f64 / (count - 1) as f64;
            (x, sys.displacement_at(u, x))
        })
        .collect()
}

/// Slope dw/dx at `x` for the DOF vector `u`, through the element's shape functions.
pub fn slope_at(sys: &System, u: &[f64], x: f64) -> f64 {
    let (e, xi) = sys.mesh.locate(x);
    sys.field_at(u, e, xi).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roots_of_a_cubic_are_found_to_round_off() {
        // (ξ − 0.3)(ξ + 2)(ξ − 5) = ξ³ − 3.3ξ² − 9.1ξ + 3: one root, 0.3, in [0, 1]
        let cubic = [3.0, -9.1, -3.3, 1.0, 0.0, 0.0];
        assert!(eval(&cubic, 0.3).abs() < 1e-12);
        let x = root_in(&cubic, 0.0, 1.0, 1.0);
        assert!((x - 0.3).abs() < 1e-14, "{x}");
        // from the other sign too
        let neg = cubic.map(|v| -v);
        assert!((root_in(&neg, 0.0, 1.0, -1.0) - 0.3).abs() < 1e-14);
    }

    #[test]
    fn cubic_reproduces_the_shape_functions() {
        let h = 0.7;
        let v = [0.3, -1.2, 0.8, 2.0];
        let c = cubic(v, h);
        let c = [c[0], c[1], c[2], c[3], 0.0, 0.0];
        for &xi in &[0.0, 0.3, 0.77, 1.0] {
            let n = element::shape(xi, h);
            let w: f64 = n.iter().zip(v).map(|(a, b)| a * b).sum();
            assert!((eval(&c, xi) - w).abs() < 1e-14);
        }
    }

    #[test]
    fn a_quintic_s_stationary_points_and_roots_are_found() {
        // w = (ξ − 0.1)(ξ − 0.35)(ξ − 0.6)(ξ − 0.8)(ξ − 0.95): five roots in (0, 1), and
        // four stationary points, one between each two
        let r = [0.1, 0.35, 0.6, 0.8, 0.95];
        let mut c: Poly = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        for x in r {
            let mut n = [0.0; 6];
            for k in 0..6 {
                n[k] = -x * c[k] + if k > 0 { c[k - 1] } else { 0.0 };
            }
            c = n;
        }
        let (roots, n) = roots_inside(&derivative(&c));
        assert_eq!(n, 4);
        let d = derivative(&c);
        for (k, &s) in roots[..n].iter().enumerate() {
            assert!(s > r[k] && s < r[k + 1], "{k}: {s}");
            assert!(eval(&d, s).abs() < 1e-14, "{s}");
        }
        let (sp, m) = stationary_points(&c);
        assert_eq!((sp, m), (roots, n));
        for k in 0..5 {
            let (a, b) = (
                if k == 0 { 0.0 } else { roots[k - 1] },
                if k == 4 { 1.0 } else { roots[k] },
            );
            let x = root_in(&c, a, b, eval(&c, a).signum());
            assert!((x - r[k]).abs() < 1e-12, "{k}: {x}");
        }
    }

    #[test]
    fn one_signed_bernstein_coefficients_mean_no_root() {
        // (ξ − 1.5)(ξ + 0.5)(ξ − 2)²: no root in [0, 1], one-signed Bernstein form
        let mut c: Poly = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        for x in [1.5, -0.5, 2.0, 2.0] {
            let mut n = [0.0; 6];
            for k in 0..6 {
                n[k] = -x * c[k] + if k > 0 { c[k - 1] } else { 0.0 };
            }
            c = n;
        }
        assert!(one_signed(&c, 4));
        assert_eq!(roots_inside(&c).1, 0);
        // a root inside is never one-signed
        let d = [-0.3, 1.0, 0.0, 0.0, 0.0, 0.0];
        assert!(!one_signed(&d, 1));
    }
}
