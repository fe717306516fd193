//! Dense linear algebra for unit tests: small systems solved and ranked by elimination, as
//! independent checks of the element and dispersion code.

/// Solves the dense system `a x = b` by elimination with partial pivoting.
pub fn solve(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))
            .unwrap();
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let f = a[r][c] / a[c][c];
            for k in c..n {
                a[r][k] -= f * a[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| a[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    x
}

/// The numerical rank of `a`: Gaussian elimination with full pivoting, pivots below 10⁻¹⁰
/// of the largest entry counted as zero.
pub fn rank(mut a: Vec<Vec<f64>>) -> usize {
    let n = a.len();
    let scale = a.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let (mut used_r, mut used_c) = (vec![false; n], vec![false; n]);
    let mut rank = 0;
    for _ in 0..n {
        let mut best = (0.0, 0, 0);
        for i in (0..n).filter(|&i| !used_r[i]) {
            for j in (0..n).filter(|&j| !used_c[j]) {
                if a[i][j].abs() > best.0 {
                    best = (a[i][j].abs(), i, j);
                }
            }
        }
        if best.0 <= 1e-10 * scale {
            break;
        }
        let (_, p, c) = best;
        used_r[p] = true;
        used_c[c] = true;
        rank += 1;
        for i in 0..n {
            if i != p {
                let f = a[i][c] / a[p][c];
                for j in 0..n {
                    a[i][j] -= f * a[p][j];
                }
            }
        }
    }
    rank
}
