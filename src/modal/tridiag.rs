//! Eigenvalues of a symmetric tridiagonal matrix by the implicit QL method with Wilkinson
//! shifts, accumulating only the rows of the eigenvector matrix the caller asks for, and
//! eigenvectors for chosen eigenvalues by inverse iteration.
//!
//! Lanczos needs, every few steps, the eigenvalues of its tridiagonal T_j and the *last*
//! component of each eigenvector (the residual estimate β_j |s_j,i|); accumulating only
//! that row costs O(j²) instead of O(j³). At the end it needs whole eigenvectors, but only
//! of the few converged Ritz values: [`vectors`] computes those by inverse iteration in
//! O(j) each, where accumulating every row of the QL rotations would cost O(j³).

/// Eigen-decomposition of a symmetric tridiagonal matrix.
#[derive(Debug, Clone)]
pub struct TridiagEigen {
    /// Eigenvalues, ascending.
    pub values: Vec<f64>,
    /// `rows[r][i]`: component `row_index[r]` of eigenvector i (eigenvectors orthonormal).
    pub rows: Vec<Vec<f64>>,
}

/// Diagonalises the tridiagonal matrix with `diag` (length n) and `off` (length n − 1),
/// returning the requested rows of the eigenvector matrix (`rows` are row indices).
/// `None` if QL fails to converge (not seen in practice; 60 sweeps per eigenvalue).
pub fn eigen(diag: &[f64], off: &[f64], rows: &[usize]) -> Option<TridiagEigen> {
    let n = diag.len();
    assert_eq!(off.len() + 1, n.max(1));
    let mut d = diag.to_vec();
    let mut e = off.to_vec();
    e.push(0.0);
    // z[i * k + r]: entry (rows[r], i) of the accumulated rotation product, starting from the
    // identity; stored column by column so that a rotation of columns i and i + 1 runs over
    // two contiguous runs of k values
    let k = rows.len();
    let mut z = vec![0.0; n * k];
    for (r, &row) in rows.iter().enumerate() {
        if row < n {
            z[row * k + r] = 1.0;
        }
    }
    for l in 0..n {
        let mut sweeps = 0;
        loop {
            let mut m = l;
            while m + 1 < n {
                let dd = d[m].abs() + d[m + 1].abs();
                if e[m].abs() <= f64::EPSILON * dd {
                    break;
                }
                m += 1;
            }
            if m == l {
                break;
            }
            sweeps += 1;
            if sweeps > 60 {
                return None;
            }
            // Wilkinson-type shift from the leading 2×2 block
            let mut g = (d[l + 1] - d[l]) / (2.0 * e[l]);
            let mut r = hypot(g, 1.0);
            g = d[m] - d[l] + e[l] / (g + r.copysign(g));
            let (mut s, mut c, mut p) = (1.0, 1.0, 0.0);
            let mut i = m;
            let mut early = false;
            while i > l {
                i -= 1;
                let f = s * e[i];
                let b = c * e[i];
                r = hypot(f, g);
                e[i + 1] = r;
                if r == 0.0 {
                    d[i + 1] -= p;
                    e[m] = 0.0;
                    early = true;
                    break;
                }
                s = f / r;
                c = g / r;
                g = d[i + 1] - p;
                r = (d[i] - g) * s + 2.0 * c * b;
                p = s * r;
                d[i + 1] = g + p;
                g = c * r - b;
                let (zi, zj) = z[i * k..(i + 2) * k].split_at_mut(k);
                for (a, b) in zi.iter_mut().zip(zj.iter_mut()) {
                    let t = *b;
                    *b = s * *a + c * t;
                    *a = c * *a - s * t;
                }
            }
            if early {
                continue;
            }
            d[l] -= p;
            e[l] = g;
            e[m] = 0.0;
        }
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| d[a].total_cmp(&d[b]));
    Some(TridiagEigen {
        values: order.iter().map(|&i| d[i]).collect(),
        rows: (0..k)
            .map(|r| order.iter().map(|&i| z[i * k + r]).collect())
            .collect(),
    })
}

/// Unit eigenvectors of the tridiagonal matrix (`diag`, `off`) for the eigenvalues
/// `values[i]`, i in `wanted` (distinct indices), where `values` is its whole spectrum, ascending, as [`eigen`]
/// returns it. Column r of the result belongs to `wanted[r]`.
///
/// Inverse iteration on T − θI, factored by Gaussian elimination with partial pivoting.
/// Wanted eigenvalues closer than 10⁻³‖T‖ to a wanted neighbour form a cluster whose vectors
/// are computed together, each kept orthogonal to the ones before it (the eigenvector of one
/// of two close eigenvalues is ill-determined alone, the pair's invariant subspace is not),
/// so the result is orthonormal to round-off however close the values. Outside a cluster
/// the gap is at least 10⁻³‖T‖, and a vector's error along any other eigenvector, of order
/// ε‖T‖/gap, is below 10⁻¹².
pub fn vectors(diag: &[f64], off: &[f64], values: &[f64], wanted: &[usize]) -> Vec<Vec<f64>> {
    let n = diag.len();
    assert_eq!(off.len() + 1, n.max(1));
    assert_eq!(values.len(), n);
    let norm = (0..n)
        .map(|i| {
            diag[i].abs()
                + if i > 0 { off[i - 1].abs() } else { 0.0 }
                + off.get(i).map_or(0.0, |x| x.abs())
        })
        .fold(0.0, f64::max);
    let cluster_gap = 1e-3 * norm;
    // two eigenvalues equal in floating point would give the same vector twice: nudge the
    // later one apart by a few ulps of ‖T‖, far below the accuracy of the values themselves
    let separation = 10.0 * f64::EPSILON * norm;
    let mut order: Vec<usize> = (0..wanted.len()).collect();
    order.sort_by(|&p, &q| values[wanted[p]].total_cmp(&values[wanted[q]]));
    let mut out: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
    let mut work = InverseIteration::new(n, norm);
    // the cluster so far: the previous wanted value and the indices (into `out`) of its
    // vectors
    let mut block: Vec<usize> = Vec::new();
    let mut previous = f64::NEG_INFINITY;
    for &r in &order {
        let value = values[wanted[r]];
        if value - previous > cluster_gap {
            block.clear();
        }
        let theta = if block.is_empty() {
            value
        } else {
            value.max(previous + separation)
        };
        previous = theta;
        let earlier: Vec<&[f64]> = block.iter().map(|&b| out[b].as_slice()).collect();
        out[r] = work.vector(diag, off, theta, &earlier);
        block.push(r);
    }
    out
}

/// Workspace of [`vectors`]: the pivoted LU factors of T − θI.
struct InverseIteration {
    /// ‖T‖∞, the scale of the pivot floor.
    norm: f64,
    /// U's reciprocal diagonal and first and second superdiagonals.
    inv_u0: Vec<f64>,
    u1: Vec<f64>,
    u2: Vec<f64>,
    /// L's multipliers and whether rows i, i + 1 were swapped at step i.
    l: Vec<f64>,
    swapped: Vec<bool>,
}

impl InverseIteration {
    fn new(n: usize, norm: f64) -> Self {
        Self {
            norm,
            inv_u0: vec![0.0; n],
            u1: vec![0.0; n],
            u2: vec![0.0; n],
            l: vec![0.0; n],
            swapped: vec![false; n],
        }
    }

    /// Factors T − θI = P L U with partial pivoting; a pivot below ε‖T‖ is raised to it, as
    /// θ is an eigenvalue and T − θI is singular to working precision by design.
    fn factor(&mut self, diag: &[f64], off: &[f64], theta: f64) {
        let n = diag.len();
        let floor = f64::EPSILON * self.norm.max(f64::MIN_POSITIVE);
        let (mut a, mut c) = (diag[0] - theta, off.first().copied().unwrap_or(0.0));
        for i in 0..n - 1 {
            let sub = off[i];
            let below_diag = diag[i + 1] - theta;
            let below_super = off.get(i + 1).copied().unwrap_or(0.0);
            if a.abs() >= sub.abs() {
                let p = if a.abs() < floor {
                    floor.copysign(a)
                } else {
                    a
                };
                self.swapped[i] = false;
                self.l[i] = sub / p;
                (self.inv_u0[i], self.u1[i], self.u2[i]) = (1.0 / p, c, 0.0);
                a = below_diag - self.l[i] * c;
                c = below_super;
            } else {
                self.swapped[i] = true;
                self.l[i] = a / sub;
                (self.inv_u0[i], self.u1[i], self.u2[i]) = (1.0 / sub, below_diag, below_super);
                a = c - self.l[i] * below_diag;
                c = -self.l[i] * below_super;
            }
        }
        self.inv_u0[n - 1] = 1.0
            / if a.abs() < floor {
                floor.copysign(a)
            } else {
                a
            };
    }

    /// x ← (T − θI)⁻¹ x with the current factors. The row carried from one elimination
    /// step to the next stays in a register: through memory, each step would wait on the
    /// store of the one before.
    fn solve(&self, x: &mut [f64]) {
        let n = x.len();
        let mut carry = x[0];
        for i in 0..n - 1 {
            let next = x[i + 1];
            let (pivot, other) = if self.swapped[i] {
                (next, carry)
            } else {
                (carry, next)
            };
            x[i] = pivot;
            carry = other - self.l[i] * pivot;
        }
        let (mut x1, mut x2) = (carry * self.inv_u0[n - 1], 0.0);
        x[n - 1] = x1;
        for i in (0..n - 1).rev() {
            let xi = (x[i] - self.u1[i] * x1 - self.u2[i] * x2) * self.inv_u0[i];
            x[i] = xi;
            (x1, x2) = (xi, x1);
        }
    }

    /// The unit eigenvector for θ, orthogonal to the (orthonormal) `block`: two iterations
    /// from a fixed start. With θ accurate to round-off the first solve already grows the
    /// wanted direction by ~1/ε against 1/gap for the others; the second covers a start
    /// vector poor in the wanted direction and what the orthogonalisation against the
    /// block reintroduces.
    fn vector(&mut self, diag: &[f64], off: &[f64], theta: f64, block: &[&[f64]]) -> Vec<f64> {
        let n = diag.len();
        if n == 1 {
            return vec![1.0];
        }
        self.factor(diag, off, theta);
        // a fixed, irregular start vector, so no eigenvector is orthogonal to it by symmetry
        let mut x: Vec<f64> = (0..n)
            .map(|i| 1.0 + 0.5 * ((i as f64 + 1.0) * 0.618_033_988_749_895).fract())
            .collect();
        for _ in 0..2 {
            scale_to_unit(&mut x);
            self.solve(&mut x);
            for b in block {
                let h: f64 = b.iter().zip(&x).map(|(p, q)| p * q).sum();
                x.iter_mut().zip(b.iter()).for_each(|(q, p)| *q -= h * p);
            }
        }
        scale_to_unit(&mut x);
        x
    }
}

/// Scales x to unit 2-norm (by its largest entry first, so no square overflows).
fn scale_to_unit(x: &mut [f64]) {
    let big = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if big == 0.0 || !big.is_finite() {
        return;
    }
    x.iter_mut().for_each(|v| *v /= big);
    let inv = 1.0 / x.iter().map(|v| v * v).sum::<f64>().sqrt();
    x.iter_mut().for_each(|v| *v *= inv);
}

/// √(a² + b²), by the direct formula where it neither overflows nor underflows (libm's
/// careful hypot is several times slower, and the QL sweep calls it O(n²) times).
fn hypot(a: f64, b: f64) -> f64 {
    let r = (a * a + b * b).sqrt();
    if r > 1e-150 && r < 1e150 {
        r
    } else {
        a.hypot(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// max over the columns of ‖T s − θ s‖∞ and max |sᵢᵀsⱼ − δᵢⱼ|.
    fn residual_and_orthogonality(
        diag: &[f64],
        off: &[f64],
        thetas: &[f64],
        vs: &[Vec<f64>],
    ) -> (f64, f64) {
        let n = diag.len();
        let mut res = 0.0f64;
        for (v, &t) in vs.iter().zip(thetas) {
            for r in 0..n {
                let mut ts = diag[r] * v[r];
                if r > 0 {
                    ts += off[r - 1] * v[r - 1];
                }
                if r + 1 < n {
                    ts += off[r] * v[r + 1];
                }
                res = res.max((ts - t * v[r]).abs());
            }
        }
        let mut orth = 0.0f64;
        for (i, a) in vs.iter().enumerate() {
            for (j, b) in vs.iter().enumerate() {
                let d: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
                orth = orth.max((d - if i == j { 1.0 } else { 0.0 }).abs());
            }
        }
        (res, orth)
    }

    #[test]
    fn inverse_iteration_gives_the_laplacians_sine_vectors() {
        // tridiag(−1, 2, −1): eigenvector j is sin(ijπ/(n+1)), known exactly
        let n = 30;
        let diag = vec![2.0; n];
        let off = vec![-1.0; n - 1];
        let te = eigen(&diag, &off, &[]).unwrap();
        let wanted = [29, 0, 14, 3];
        let vs = vectors(&diag, &off, &te.values, &wanted);
        for (v, &j) in vs.iter().zip(&wanted) {
            let exact: Vec<f64> = (0..n)
                .map(|i| ((i + 1) as f64 * (j + 1) as f64 * PI / (n + 1) as f64).sin())
                .collect();
            let norm = exact.iter().map(|x| x * x).sum::<f64>().sqrt();
            let sign = if v[0] * exact[0] < 0.0 { -1.0 } else { 1.0 };
            for (a, b) in v.iter().zip(&exact) {
                assert!(
                    (sign * a - b / norm).abs() < 1e-13,
                    "{j}: {a} vs {}",
                    b / norm
                );
            }
        }
    }

    #[test]
    fn inverse_iteration_matches_the_accumulated_ql_vectors() {
        let n = 40;
        let diag: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).sin() * 3.0).collect();
        let off: Vec<f64> = (0..n - 1).map(|i| 0.5 + (i as f64 * 1.3).cos()).collect();
        let all: Vec<usize> = (0..n).collect();
        let full = eigen(&diag, &off, &all).unwrap();
        let wanted = [0, 1, 7, 20, 38, 39];
        let vs = vectors(&diag, &off, &full.values, &wanted);
        for (v, &i) in vs.iter().zip(&wanted) {
            let d: f64 = (0..n).map(|r| v[r] * full.rows[r][i]).sum();
            assert!((d.abs() - 1.0).abs() < 1e-12, "{i}: |sᵀs_QL| = {}", d.abs());
        }
        let thetas: Vec<f64> = wanted.iter().map(|&i| full.values[i]).collect();
        let (res, orth) = residual_and_orthogonality(&diag, &off, &thetas, &vs);
        assert!(res < 1e-13 && orth < 1e-13, "{res:e} {orth:e}");
    }

    #[test]
    fn inverse_iteration_keeps_close_pairs_orthogonal() {
        // Wilkinson's W21+: its largest eigenvalues come in pairs equal to ~1e-13 and
        // beyond, where inverse iteration alone would return one vector twice
        let n = 21;
        let diag: Vec<f64> = (0..n).map(|i| (10.0 - i as f64).abs()).collect();
        let off = vec![1.0; n - 1];
        let te = eigen(&diag, &off, &[]).unwrap();
        assert!(
            te.values[20] - te.values[19] < 1e-12,
            "the top pair is close"
        );
        let all: Vec<usize> = (0..n).collect();
        let vs = vectors(&diag, &off, &te.values, &all);
        let (res, orth) = residual_and_orthogonality(&diag, &off, &te.values, &vs);
        assert!(res < 1e-13, "residual {res:e}");
        assert!(orth < 1e-13, "orthogonality {orth:e}");
        // the top pair alone, asked in reverse order, is the same orthonormal pair
        let pair = vectors(&diag, &off, &te.values, &[20, 19]);
        let (res, orth) =
            residual_and_orthogonality(&diag, &off, &[te.values[20], te.values[19]], &pair);
        assert!(res < 1e-13 && orth < 1e-13, "{res:e} {orth:e}");
    }

    #[test]
    fn laplacian_spectrum_and_vectors_are_exact() {
        let n = 40;
        let diag = vec![2.0; n];
        let off = vec![-1.0; n - 1];
        let all: Vec<usize> = (0..n).collect();
        let te = eigen(&diag, &off, &all).unwrap();
        for (j, v) in te.values.iter().enumerate() {
            let want = 2.0 - 2.0 * ((j + 1) as f64 * std::f64::consts::PI / (n + 1) as f64).cos();
            assert!((v - want).abs() < 1e-13, "{j}: {v} vs {want}");
        }
        // T s_i = θ_i s_i for every i
        for i in 0..n {
            for r in 0..n {
                let mut ts = diag[r] * te.rows[r][i];
                if r > 0 {
                    ts += off[r - 1] * te.rows[r - 1][i];
                }
                if r + 1 < n {
                    ts += off[r] * te.rows[r + 1][i];
                }
                assert!((ts - te.values[i] * te.rows[r][i]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn last_row_alone_matches_the_full_computation() {
        let diag: Vec<f64> = (0..25).map(|i| (i as f64 * 0.7).sin() * 3.0).collect();
        let off: Vec<f64> = (0..24).map(|i| 0.5 + (i as f64 * 1.3).cos()).collect();
        let all: Vec<usize> = (0..25).collect();
        let full = eigen(&diag, &off, &all).unwrap();
        let last = eigen(&diag, &off, &[24]).unwrap();
        for i in 0..25 {
            assert!((full.values[i] - last.values[i]).abs() < 1e-14);
            assert!((full.rows[24][i].abs() - last.rows[0][i].abs()).abs() < 1e-12);
        }
    }

    #[test]
    fn one_by_one() {
        let te = eigen(&[3.0], &[], &[0]).unwrap();
        assert_eq!(te.values, vec![3.0]);
        assert_eq!(te.rows, vec![vec![1.0]]);
    }
}
