//! The passes over every unknown that each time step makes, written so that the compiler
//! turns them into vector instructions: M and C stored by diagonals, the right-hand side
//! M P + C Q in one product over both, and the update of (u, v, a) in one pass that also
//! leaves the next step's predictors P and Q.
//!
//! The band layout of [`BandMatrix`] (row by row) suits the factorisation, but its product
//! carries partial sums from row to row, so it runs one row at a time. Stored by diagonals,
//! entry i of a product is a sum over the 2b + 1 diagonals with no dependence between rows,
//! and consecutive rows go through the vector lanes together. The vectors multiplied are
//! padded with b zeros at each end, so the first and last rows need no special case (the
//! diagonals are zero where they leave the matrix, and adding the zero products changes
//! nothing).

use super::scheme::Coefficients;
use crate::banded::BandMatrix;

/// A symmetric band matrix stored by its b + 1 lower diagonals: diagonal k holds
/// A(i, i − k) at index i (zero for i < k and, as padding, for the b indices past n).
#[derive(Debug, Clone)]
pub(super) struct Diagonals {
    n: usize,
    b: usize,
    /// Diagonal k at `data[k (n + b) ..][..n + b]`.
    data: Vec<f64>,
}

impl Diagonals {
    /// The diagonals of the band `a`, stored for half-bandwidth `b` (at least `a`'s; the
    /// diagonals past `a`'s are zero), so that matrices of different bands pair up.
    pub(super) fn new(a: &BandMatrix<f64>, b: usize) -> Self {
        assert!(b >= a.half_bandwidth());
        let n = a.dim();
        let s = n + b;
        let mut data = vec![0.0; (b + 1) * s];
        for k in 0..=b {
            for i in k.min(n)..n {
                data[k * s + i] = a.get(i, i - k);
            }
        }
        Self { n, b, data }
    }

    /// The half-bandwidth b the diagonals are stored for.
    pub(super) fn half_bandwidth(&self) -> usize {
        self.b
    }

    /// Diagonal k where it meets rows 0..n (entry i is A(i, i − k)) and where it meets
    /// columns 0..n (entry i is A(i + k, i)).
    #[inline(always)]
    fn diagonal(&self, k: usize) -> (&[f64], &[f64]) {
        let d = &self.data[k * (self.n + self.b)..(k + 1) * (self.n + self.b)];
        (&d[..self.n], &d[k..k + self.n])
    }
}

/// A vector of n values with b zeros before and after, for products with [`Diagonals`].
#[derive(Debug, Clone)]
pub(super) struct Padded {
    n: usize,
    b: usize,
    data: Vec<f64>,
}

impl Padded {
    /// n zeros, padded for half-bandwidth b.
    pub(super) fn zeros(n: usize, b: usize) -> Self {
        Self {
            n,
            b,
            data: vec![0.0; n + 2 * b],
        }
    }

    /// The n values.
    pub(super) fn values(&self) -> &[f64] {
        &self.data[self.b..self.b + self.n]
    }

    /// The n values, to write (the padding stays zero).
    pub(super) fn values_mut(&mut self) -> &mut [f64] {
        &mut self.data[self.b..self.b + self.n]
    }

    /// The values shifted by −k and by +k (entry i is x[i − k] and x[i + k], zero outside).
    #[inline(always)]
    fn shifted(&self, k: usize) -> (&[f64], &[f64]) {
        let (b, n) = (self.b, self.n);
        (&self.data[b - k..b - k + n], &self.data[b + k..b + k + n])
    }
}

/// out = M p + C q for two matrices of one band (the right-hand side of a step).
pub(super) fn product_pair(m: &Diagonals, p: &Padded, c: &Diagonals, q: &Padded, out: &mut [f64]) {
    let n = m.n;
    assert!(c.n == n && c.b == m.b && p.n == n && q.n == n && p.b == m.b && q.b == m.b);
    let out = &mut out[..n];
    // the common bands get their own loop, with every diagonal in one pass (each entry of
    // `out` summed in registers, the inputs read once); others a pass per diagonal
    match m.b {
        3 => pair_fixed::<3>(m, p, c, q, out),
        4 => pair_fixed::<4>(m, p, c, q, out),
        5 => pair_fixed::<5>(m, p, c, q, out),
        6 => pair_fixed::<6>(m, p, c, q, out),
        _ => {
            let (m0, c0, p0, q0) = (m.diagonal(0).0, c.diagonal(0).0, p.values(), q.values());
            for i in 0..n {
                out[i] = m0[i] * p0[i] + c0[i] * q0[i];
            }
            for k in 1..=m.b {
                let ((ml, mh), (cl, ch)) = (m.diagonal(k), c.diagonal(k));
                let ((pl, ph), (ql, qh)) = (p.shifted(k), q.shifted(k));
                for i in 0..n {
                    out[i] += (ml[i] * pl[i] + mh[i] * ph[i]) + (cl[i] * ql[i] + ch[i] * qh[i]);
                }
            }
        }
    }
}

/// The slices of one product: diagonal k below (row i) and above (column i) with x
/// shifted by −k and +k, all of length n.
type Terms<'a, const B: usize> = (
    [&'a [f64]; B],
    [&'a [f64]; B],
    [&'a [f64]; B],
    [&'a [f64]; B],
);

/// The slices of diagonals 1..=B of `a` and of `x` shifted by ∓1..=B.
#[inline(always)]
fn terms<'a, const B: usize>(a: &'a Diagonals, x: &'a Padded) -> Terms<'a, B> {
    let (mut al, mut ah, mut xl, mut xh) = ([&[][..]; B], [&[][..]; B], [&[][..]; B], [&[][..]; B]);
    for k in 0..B {
        (al[k], ah[k]) = a.diagonal(k + 1);
        (xl[k], xh[k]) = x.shifted(k + 1);
    }
    (al, ah, xl, xh)
}

/// Σ over the B off-diagonal pairs of one product at row i, the nearest diagonals first.
#[inline(always)]
fn row_sum<const B: usize>(t: &Terms<'_, B>, i: usize) -> f64 {
    let (al, ah, xl, xh) = t;
    let mut s = al[0][i] * xl[0][i] + ah[0][i] * xh[0][i];
    for k in 1..B {
        s += al[k][i] * xl[k][i] + ah[k][i] * xh[k][i];
    }
    s
}

/// [`product_pair`] for half-bandwidth B.
fn pair_fixed<const B: usize>(
    m: &Diagonals,
    p: &Padded,
    c: &Diagonals,
    q: &Padded,
    out: &mut [f64],
) {
    let n = out.len();
    let (m0, c0, p0, q0) = (m.diagonal(0).0, c.diagonal(0).0, p.values(), q.values());
    let (tm, tc) = (terms::<B>(m, p), terms::<B>(c, q));
    for i in 0..n {
        out[i] = (m0[i] * p0[i] + c0[i] * q0[i]) + (row_sum(&tm, i) + row_sum(&tc, i));
    }
}

/// xᵀ A y for the symmetric band A and the vectors x (plain) and y (padded); `scratch`
/// (n values) receives A y.
pub(super) fn quadratic(a: &Diagonals, x: &[f64], y: &Padded, scratch: &mut [f64]) -> f64 {
    let n = a.n;
    assert!(x.len() == n && y.n == n && y.b == a.b);
    let out = &mut scratch[..n];
    let (a0, y0) = (a.diagonal(0).0, y.values());
    match a.b {
        3 => single_fixed::<3>(a, y, out),
        4 => single_fixed::<4>(a, y, out),
        5 => single_fixed::<5>(a, y, out),
        6 => single_fixed::<6>(a, y, out),
        _ => {
            for i in 0..n {
                out[i] = a0[i] * y0[i];
            }
            for k in 1..=a.b {
                let ((al, ah), (yl, yh)) = (a.diagonal(k), y.shifted(k));
                for i in 0..n {
                    out[i] += al[i] * yl[i] + ah[i] * yh[i];
                }
            }
        }
    }
    dot(x, out)
}

/// out = A y for half-bandwidth B, in one pass.
fn single_fixed<const B: usize>(a: &Diagonals, y: &Padded, out: &mut [f64]) {
    let n = out.len();
    let (a0, y0) = (a.diagonal(0).0, y.values());
    let t = terms::<B>(a, y);
    for i in 0..n {
        out[i] = a0[i] * y0[i] + row_sum(&t, i);
    }
}

/// Σ xᵢ yᵢ in four interleaved partial sums (so that it vectorises; the order of the
/// additions is fixed, so the result is reproducible).
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(a, b)| a * b)
        .sum();
    for (a, b) in xc.zip(yc) {
        for l in 0..4 {
            acc[l] += a[l] * b[l];
        }
    }
    ((acc[0] + acc[1]) + (acc[2] + acc[3])) + tail
}

/// The state of the unknowns through a step: displacements, velocities, accelerations,
/// and what the step derives from them.
pub(super) struct State<'a> {
    /// u (m or rad), v, a at the start of the step; at the end on return.
    pub(super) u: &'a mut [f64],
    /// v.
    pub(super) v: &'a mut [f64],
    /// a.
    pub(super) a: &'a mut [f64],
    /// u_{n+1} − u_n, written.
    pub(super) delta: &'a mut [f64],
    /// (v_n + v_{n+1}) / 2, written (padded, for the dissipation product).
    pub(super) mean_v: &'a mut Padded,
    /// The next step's P = p0 u + p2 v + p3 a and Q = q1 u + q4 v + q5 a, written.
    pub(super) p: &'a mut Padded,
    /// Q.
    pub(super) q: &'a mut Padded,
}

/// P and Q of the state (u, v, a): the vectors M and C multiply on the right-hand side.
pub(super) fn predictors(
    coef: &Coefficients,
    u: &[f64],
    v: &[f64],
    a: &[f64],
    p: &mut Padded,
    q: &mut Padded,
) {
    let n = u.len();
    let (u, v, a) = (&u[..n], &v[..n], &a[..n]);
    let p = &mut p.values_mut()[..n];
    for i in 0..n {
        p[i] = coef.p0 * u[i] + coef.p2 * v[i] + coef.p3 * a[i];
    }
    let q = &mut q.values_mut()[..n];
    for i in 0..n {
        q[i] = coef.q1 * u[i] + coef.q4 * v[i] + coef.q5 * a[i];
    }
}

/// Advances the state to the solved displacements `next` in one pass: the step's
/// increment and mean velocity, the new (u, v, a), and the next step's P and Q.
pub(super) fn advance(coef: &Coefficients, next: &[f64], s: State<'_>) {
    let n = next.len();
    let (u, v, a, delta) = (
        &mut s.u[..n],
        &mut s.v[..n],
        &mut s.a[..n],
        &mut s.delta[..n],
    );
    let mean = &mut s.mean_v.values_mut()[..n];
    let p = &mut s.p.values_mut()[..n];
    let q = &mut s.q.values_mut()[..n];
    for i in 0..n {
        let x = next[i];
        let d = x - u[i];
        let (vn, an) = coef.advance(d, v[i], a[i]);
        mean[i] = 0.5 * (v[i] + vn);
        delta[i] = d;
        u[i] = x;
        v[i] = vn;
        a[i] = an;
        p[i] = coef.p0 * x + coef.p2 * vn + coef.p3 * an;
        q[i] = coef.q1 * x + coef.q4 * vn + coef.q5 * an;
    }
}
