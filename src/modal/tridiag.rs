//! Eigenvalues of a symmetric tridiagonal matrix by the implicit QL method with Wilkinson
//! shifts, accumulating only the rows of the eigenvector matrix the caller asks for.
//!
//! Lanczos needs, every few steps, the eigenvalues of its tridiagonal T_j and the *last*
//! component of each eigenvector (the residual estimate β_j |s_j,i|); accumulating only
//! that row costs O(j²) instead of O(j³).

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
            let mut r = g.hypot(1.0);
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
