//! Banded LDLᵀ: the factorisation behind every shift, count and harmonic solve.
//!
//! A conductor is a chain, so with the natural node-by-node numbering its matrices are
//! banded with a half-bandwidth of three (four or five with a suspended absorber inside an
//! element). The band *is* the symbolic factorisation: it is derived once from the
//! [`Pattern`] and reused for every shift σ, every frequency ω and
//! every Newton step. Factoring costs O(n b²) and storage O(n b), with no fill outside the band.
//!
//! The factorisation is unpivoted, so it is exactly what Sylvester's law of inertia needs:
//! for real symmetric A = L D Lᵀ the number of negative entries of D equals the number of
//! negative eigenvalues of A, and for A = K − σM that is the number of eigenvalues of
//! (K, M) below σ. A pivot that is tiny against its row (σ sitting on an eigenvalue to
//! round-off) is reported as [`Breakdown`] so the caller can move σ, rather than trusted.
//!
//! ```
//! use spanfe::banded::{BandMatrix, BandLdl};
//! // tridiag(−1, 2, −1) of order 4 shifted by σ = 0.9: eigenvalues 2 − 2cos(jπ/5) − 0.9
//! let mut a = BandMatrix::<f64>::zeros(4, 1);
//! for i in 0..4 {
//!     a.set(i, i, 1.1);
//!     if i > 0 { a.set(i, i - 1, -1.0); }
//! }
//! let f = BandLdl::factor(a.clone()).unwrap();
//! assert_eq!(f.negative_pivots(), 1); // only 2 − 2cos(π/5) = 0.38 lies below 0.9
//! let mut x = vec![1.0, 0.0, 0.0, 1.0];
//! f.solve_in_place(&mut x);
//! let ax0 = a.get(0, 0) * x[0] + a.get(0, 1) * x[1];
//! assert!((ax0 - 1.0).abs() < 1e-12);
//! ```

use crate::sparse::{Pattern, SymCsc};
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// The arithmetic the banded factorisation needs: real `f64` and complex [`C64`].
pub trait Scalar:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + Send
    + Sync
    + std::fmt::Debug
    + 'static
{
    /// Additive identity.
    fn zero() -> Self;
    /// Embeds a real number.
    fn from_real(x: f64) -> Self;
    /// Absolute value |x|.
    fn modulus(self) -> f64;
}

impl Scalar for f64 {
    fn zero() -> Self {
        0.0
    }
    fn from_real(x: f64) -> Self {
        x
    }
    fn modulus(self) -> f64 {
        self.abs()
    }
}

/// A complex number (re + i·im) for the harmonic solves.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct C64 {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl C64 {
    /// re + i·im.
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    /// |z|.
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    /// arg z in (−π, π] (rad).
    pub fn arg(self) -> f64 {
        self.im.atan2(self.re)
    }
    /// Complex conjugate.
    pub fn conj(self) -> Self {
        Self::new(self.re, -self.im)
    }
    /// z · s for real s.
    pub fn scale(self, s: f64) -> Self {
        Self::new(self.re * s, self.im * s)
    }
}

impl Add for C64 {
    type Output = C64;
    fn add(self, o: C64) -> C64 {
        C64::new(self.re + o.re, self.im + o.im)
    }
}
impl Sub for C64 {
    type Output = C64;
    fn sub(self, o: C64) -> C64 {
        C64::new(self.re - o.re, self.im - o.im)
    }
}
impl Mul for C64 {
    type Output = C64;
    fn mul(self, o: C64) -> C64 {
        C64::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}
impl Div for C64 {
    type Output = C64;
    fn div(self, o: C64) -> C64 {
        // Smith's algorithm: no overflow for large |o|
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let d = o.re + o.im * r;
            C64::new((self.re + self.im * r) / d, (self.im - self.re * r) / d)
        } else {
            let r = o.re / o.im;
            let d = o.re * r + o.im;
            C64::new((self.re * r + self.im) / d, (self.im * r - self.re) / d)
        }
    }
}
impl Neg for C64 {
    type Output = C64;
    fn neg(self) -> C64 {
        C64::new(-self.re, -self.im)
    }
}
impl AddAssign for C64 {
    fn add_assign(&mut self, o: C64) {
        *self = *self + o;
    }
}
impl SubAssign for C64 {
    fn sub_assign(&mut self, o: C64) {
        *self = *self - o;
    }
}

impl Scalar for C64 {
    fn zero() -> Self {
        C64::new(0.0, 0.0)
    }
    fn from_real(x: f64) -> Self {
        C64::new(x, 0.0)
    }
    fn modulus(self) -> f64 {
        self.abs()
    }
}

/// A symmetric band matrix, lower triangle stored row by row: row i holds columns
/// i − b ..= i in `b + 1` slots (the first slots of the first rows are unused zeros).
#[derive(Debug, Clone)]
pub struct BandMatrix<S> {
    n: usize,
    b: usize,
    data: Vec<S>,
}

impl<S: Scalar> BandMatrix<S> {
    /// Zero n×n band matrix of half-bandwidth `b`.
    pub fn zeros(n: usize, b: usize) -> Self {
        Self {
            n,
            b,
            data: vec![S::zero(); n * (b + 1)],
        }
    }

    /// Σ cᵢ Aᵢ for sparse symmetric Aᵢ sharing one pattern, stored in the pattern's band.
    pub fn from_terms(pattern: &Pattern, terms: &[(&SymCsc, S)]) -> Self {
        let n = pattern.dim();
        let b = pattern.half_bandwidth();
        let mut band = Self::zeros(n, b);
        // already zero: only the pattern's entries are written
        band.write_terms(pattern, terms);
        band
    }

    /// Overwrites the values with Σ cᵢ Aᵢ (same pattern, same band): no allocation.
    pub fn fill_from_terms(&mut self, pattern: &Pattern, terms: &[(&SymCsc, S)]) {
        self.data.iter_mut().for_each(|v| *v = S::zero());
        self.write_terms(pattern, terms);
    }

    /// Writes Σ cᵢ Aᵢ at the pattern's entries of the lower band (the others are left as
    /// they are).
    fn write_terms(&mut self, pattern: &Pattern, terms: &[(&SymCsc, S)]) {
        let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
        let (n, b) = (self.n, self.b);
        // each column's rows are sorted: its lower part (i ≥ j) is a suffix
        let lower = |j: usize| cp[j] + ri[cp[j]..cp[j + 1]].partition_point(|&i| i < j)..cp[j + 1];
        match terms {
            // K − σM, the shifted factorisations' case: the values read directly, summed in
            // the same order as the general loop
            [(a, ca), (m, cm)] => {
                let (av, mv) = (&a.values()[..ri.len()], &m.values()[..ri.len()]);
                let data = &mut self.data[..n * (b + 1)];
                for j in 0..n {
                    let range = lower(j);
                    let (rows, av, mv) = (&ri[range.clone()], &av[range.clone()], &mv[range]);
                    for ((&i, &x), &y) in rows.iter().zip(av).zip(mv) {
                        debug_assert!(i >= j && i - j <= b);
                        let mut v = S::zero();
                        v += *ca * S::from_real(x);
                        v += *cm * S::from_real(y);
                        // entry (i, j) of row i: i (b + 1) + b − (i − j)
                        data[(i + 1) * b + j] = v;
                    }
                }
            }
            _ => {
                for j in 0..n {
                    for k in lower(j) {
                        let i = ri[k];
                        let mut v = S::zero();
                        for (a, c) in terms {
                            v += *c * S::from_real(a.values()[k]);
                        }
                        let o = self.offset(i, j);
                        self.data[o] = v;
                    }
                }
            }
        }
    }

    #[inline]
    fn offset(&self, i: usize, j: usize) -> usize {
        debug_assert!(j <= i && i - j <= self.b);
        i * (self.b + 1) + self.b - (i - j)
    }

    /// Sets entry (i, j) with j ≤ i ≤ j + b (and so its mirror).
    pub fn set(&mut self, i: usize, j: usize, v: S) {
        let o = self.offset(i, j);
        self.data[o] = v;
    }

    /// Entry (i, j) of the symmetric matrix (zero outside the band).
    pub fn get(&self, i: usize, j: usize) -> S {
        let (i, j) = if i >= j { (i, j) } else { (j, i) };
        if i - j > self.b {
            S::zero()
        } else {
            self.data[self.offset(i, j)]
        }
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Half-bandwidth.
    pub fn half_bandwidth(&self) -> usize {
        self.b
    }

    /// y = A x for the symmetric matrix (both triangles implied by the stored lower one).
    pub fn mul_vec(&self, x: &[S], y: &mut [S]) {
        assert!(x.len() == self.n && y.len() == self.n);
        match self.b {
            3 if self.n > 3 => mul3(&self.data, x, y),
            4 if self.n > 4 => mul4(&self.data, x, y),
            5 if self.n > 5 => mul5(&self.data, x, y),
            6 if self.n > 6 => mul6(&self.data, x, y),
            7 if self.n > 7 => mul7(&self.data, x, y),
            8 if self.n > 8 => mul_fixed::<S, 8>(&self.data, x, y),
            9 if self.n > 9 => mul_fixed::<S, 9>(&self.data, x, y),
            10 if self.n > 10 => mul_fixed::<S, 10>(&self.data, x, y),
            11 if self.n > 11 => mul_fixed::<S, 11>(&self.data, x, y),
            12 if self.n > 12 => mul_fixed::<S, 12>(&self.data, x, y),
            b => mul_any(b, &self.data, x, y),
        }
    }

    /// Adds `v` to entry (i, j) with j ≤ i ≤ j + b (and so to its mirror).
    pub fn add(&mut self, i: usize, j: usize, v: S) {
        let o = self.offset(i, j);
        self.data[o] += v;
    }

    /// Overwrites the values with those of `other` (same dimension and band): no allocation.
    ///
    /// # Panics
    /// If the shapes differ.
    pub fn copy_from(&mut self, other: &BandMatrix<S>) {
        assert!(self.n == other.n && self.b == other.b, "band shapes differ");
        self.data.copy_from_slice(&other.data);
    }
}

impl BandMatrix<f64> {
    /// The entrywise absolute value |A|, same band: for the componentwise rounding bounds
    /// of products A x (|fl(Ax) − Ax| ≤ γ_w |A||x|, w the row width).
    pub fn abs(&self) -> Self {
        Self {
            n: self.n,
            b: self.b,
            data: self.data.iter().map(|v| v.abs()).collect(),
        }
    }
}

/// A pivot too small to trust: the matrix is singular to working precision at this shift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Breakdown {
    /// Row of the tiny pivot.
    pub row: usize,
    /// |d| / (size of the row's contributions).
    pub relative_pivot: f64,
}

/// Relative pivot size below which [`BandLdl::factor`] reports a [`Breakdown`].
pub const PIVOT_TOLERANCE: f64 = 1e-13;

/// The factors L (unit lower, banded) and D (diagonal) of A = L D Lᵀ.
#[derive(Debug, Clone)]
pub struct BandLdl<S> {
    n: usize,
    b: usize,
    growth: f64,
    /// 1/dᵢ, so that solves multiply instead of divide.
    inv_d: Vec<S>,
    /// Row-major like [`BandMatrix`]; the diagonal slot of row i holds dᵢ.
    data: Vec<S>,
}

/// The unpivoted LDLᵀ of the n×n band `data` (half-bandwidth `b`, [`BandMatrix`] layout),
/// in place; allocates nothing for b ≤ 16.
fn factor_rows<S: Scalar>(n: usize, b: usize, data: &mut [S]) -> Result<f64, Breakdown> {
    // the common half-bandwidths with b a constant, so that the short inner loops unroll:
    // the same operations in the same order, so the same bits
    match b {
        3 => factor_rows_with(n, 3, data, &mut [S::zero(); 3]),
        4 => factor_rows_with(n, 4, data, &mut [S::zero(); 4]),
        5 => factor_rows_with(n, 5, data, &mut [S::zero(); 5]),
        6 => factor_rows_with(n, 6, data, &mut [S::zero(); 6]),
        7 => factor_rows_with(n, 7, data, &mut [S::zero(); 7]),
        8 => factor_rows_with(n, 8, data, &mut [S::zero(); 8]),
        9 => factor_rows_with(n, 9, data, &mut [S::zero(); 9]),
        10 => factor_rows_with(n, 10, data, &mut [S::zero(); 10]),
        11 => factor_rows_with(n, 11, data, &mut [S::zero(); 11]),
        12 => factor_rows_with(n, 12, data, &mut [S::zero(); 12]),
        b if b <= 16 => factor_rows_with(n, b, data, &mut [S::zero(); 16][..b]),
        b => factor_rows_with(n, b, data, &mut vec![S::zero(); b]),
    }
}

/// [`factor_rows`] with `t` (length b) as room for one row's partial sums.
#[inline(always)]
fn factor_rows_with<S: Scalar>(
    n: usize,
    b: usize,
    data: &mut [S],
    t: &mut [S],
) -> Result<f64, Breakdown> {
    let w = b + 1;
    let (mut amax, mut smax) = (0.0f64, 0.0f64);
    for i in 0..n {
        let lo = i.saturating_sub(b);
        let row = i * w + b - i; // data[row + j] is entry (i, j)
        let mut scale = data[row + i].modulus();
        amax = amax.max(scale);
        let mut d = data[row + i];
        for j in lo..i {
            let rj = j * w + b - j;
            let mut s = data[row + j];
            amax = amax.max(s.modulus());
            for k in lo..j {
                s -= t[k - lo] * data[rj + k];
            }
            t[j - lo] = s;
            let l = s / data[rj + j];
            data[row + j] = l;
            let c = s * l;
            scale += c.modulus();
            d -= c;
        }
        if d.modulus() <= PIVOT_TOLERANCE * scale || d.modulus() == 0.0 {
            return Err(Breakdown {
                row: i,
                relative_pivot: if scale > 0.0 {
                    d.modulus() / scale
                } else {
                    0.0
                },
            });
        }
        data[row + i] = d;
        smax = smax.max(scale);
    }
    Ok(if amax > 0.0 { smax / amax } else { 1.0 })
}

impl<S: Scalar> BandLdl<S> {
    /// Factors `a` in place (its storage becomes the factor).
    pub fn factor(a: BandMatrix<S>) -> Result<Self, Breakdown> {
        let BandMatrix { n, b, mut data } = a;
        let growth = factor_rows(n, b, &mut data)?;
        let inv_d = (0..n)
            .map(|i| S::from_real(1.0) / data[i * (b + 1) + b])
            .collect();
        Ok(Self {
            n,
            b,
            growth,
            inv_d,
            data,
        })
    }

    /// Factors `a` (same dimension and band as this factor) into this factor's storage,
    /// without allocating for half-bandwidths up to 16: for a matrix that changes every
    /// time step. On a [`Breakdown`] the factor's contents are unusable.
    ///
    /// # Panics
    /// If the shapes differ.
    pub fn refactor(&mut self, a: &BandMatrix<S>) -> Result<(), Breakdown> {
        assert!(self.n == a.n && self.b == a.b, "band shapes differ");
        self.data.copy_from_slice(&a.data);
        self.growth = factor_rows(self.n, self.b, &mut self.data)?;
        let w = self.b + 1;
        for i in 0..self.n {
            self.inv_d[i] = S::from_real(1.0) / self.data[i * w + self.b];
        }
        Ok(())
    }

    /// Element growth max |L||D||Lᵀ| / max |A| (bounded by the largest diagonal of
    /// |L||D||Lᵀ|): the backward error of the factorisation is at most about
    /// n·ε·growth relative to A. Near 1 for definite matrices; large when an indefinite
    /// K − σM met a small but not negligible pivot.
    pub fn growth(&self) -> f64 {
        self.growth
    }

    /// Solves A x = rhs, overwriting `x` (which holds rhs on entry).
    pub fn solve_in_place(&self, x: &mut [S]) {
        assert_eq!(x.len(), self.n);
        match self.b {
            3 if self.n > 3 => solve_fixed::<S, 3>(&self.data, &self.inv_d, x),
            4 if self.n > 4 => solve_fixed::<S, 4>(&self.data, &self.inv_d, x),
            5 if self.n > 5 => solve_fixed::<S, 5>(&self.data, &self.inv_d, x),
            6 if self.n > 6 => solve_fixed::<S, 6>(&self.data, &self.inv_d, x),
            7 if self.n > 7 => solve_fixed::<S, 7>(&self.data, &self.inv_d, x),
            8 if self.n > 8 => solve_fixed::<S, 8>(&self.data, &self.inv_d, x),
            9 if self.n > 9 => solve_fixed::<S, 9>(&self.data, &self.inv_d, x),
            10 if self.n > 10 => solve_fixed::<S, 10>(&self.data, &self.inv_d, x),
            11 if self.n > 11 => solve_fixed::<S, 11>(&self.data, &self.inv_d, x),
            12 if self.n > 12 => solve_fixed::<S, 12>(&self.data, &self.inv_d, x),
            b => solve_any(b, &self.data, &self.inv_d, x),
        }
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Pivot dᵢ.
    pub fn pivot(&self, i: usize) -> S {
        self.data[i * (self.b + 1) + self.b]
    }
}

impl BandLdl<f64> {
    /// Number of negative pivots: by Sylvester's law of inertia, the number of negative
    /// eigenvalues of A.
    pub fn negative_pivots(&self) -> usize {
        (0..self.n).filter(|&i| self.pivot(i) < 0.0).count()
    }
}

/// A real [`BandLdl`] regrouped for repeated solves with one factor (the time loop's fixed
/// effective matrix): the rows in blocks of b, each block's substitution into the block
/// before it precomputed, so that a solve waits on one short dependency per block instead
/// of one multiply-and-subtract per row.
///
/// With the rows split into blocks of b (the half-bandwidth), block j of L reaches back only
/// into block j − 1: L_jj x_j = r_j − L_j,j−1 x_j−1. Solving with the unit triangle L_jj
/// first and keeping G_j = L_jj⁻¹ L_j,j−1 gives x_j = L_jj⁻¹ r_j − G_j x_j−1, where the
/// first term does not depend on earlier blocks; likewise backwards with Lᵀ and D⁻¹. The
/// work per row is about the same as [`BandLdl::solve_in_place`], but the chain of
/// dependent operations is one product and a short sum per block of b rows, which is what
/// bounds the plain substitution. Results agree with the plain solve to round-off (the
/// operations are regrouped, so not bit for bit). Half-bandwidths other than 3 to 6 solve
/// with the plain kernels.
#[derive(Debug, Clone)]
pub struct BlockedLdl {
    ldl: BandLdl<f64>,
    /// Per block of b rows: the strict lower triangle of L_jj (row by row), G_j (b × b,
    /// column k multiplying x at b·j − 1 − k), D_j⁻¹ (b) and H_j = L_jjᵀ⁻¹ L_j+1,jᵀ
    /// (b × b, column k multiplying x at b·(j + 1) + k).
    blocks: Vec<f64>,
}

/// Doubles stored per block of `b` rows in [`BlockedLdl`].
const fn block_stride(b: usize) -> usize {
    b * (b - 1) / 2 + 2 * b * b + b
}

impl BlockedLdl {
    /// Regroups the factor `ldl` (O(n b²) once).
    pub fn new(ldl: BandLdl<f64>) -> Self {
        let (n, b) = (ldl.n, ldl.b);
        let mut blocks = Vec::new();
        if (3..=6).contains(&b) {
            let w = b + 1;
            // entry (r, c) of L for c < r (zero outside the band and the matrix)
            let l = |r: usize, c: isize| -> f64 {
                if c < 0 || r >= n || r as isize - c > b as isize {
                    0.0
                } else {
                    ldl.data[r * w + b - (r - c as usize)]
                }
            };
            for j in 0..n / b {
                let i = j * b;
                for t in 0..b {
                    for s in 0..t {
                        blocks.push(l(i + t, (i + s) as isize));
                    }
                }
                // G = L_jj⁻¹ L_j,j−1, column by column by forward substitution
                let mut g = vec![0.0; b * b];
                for k in 0..b {
                    let mut col: Vec<f64> = (0..b)
                        .map(|t| l(i + t, i as isize - 1 - k as isize))
                        .collect();
                    for t in 0..b {
                        for s in 0..t {
                            col[t] -= l(i + t, (i + s) as isize) * col[s];
                        }
                        g[t * b + k] = col[t];
                    }
                }
                blocks.extend_from_slice(&g);
                blocks.extend_from_slice(&ldl.inv_d[i..i + b]);
                // H = L_jjᵀ⁻¹ (column k: entries l(i + b + k, i + t)), by back substitution
                let mut h = vec![0.0; b * b];
                for k in 0..b {
                    let mut col: Vec<f64> =
                        (0..b).map(|t| l(i + b + k, (i + t) as isize)).collect();
                    for t in (0..b).rev() {
                        for s in t + 1..b {
                            col[t] -= l(i + s, (i + t) as isize) * col[s];
                        }
                        h[t * b + k] = col[t];
                    }
                }
                blocks.extend_from_slice(&h);
            }
        }
        Self { ldl, blocks }
    }

    /// The factor it was made from.
    pub fn factor(&self) -> &BandLdl<f64> {
        &self.ldl
    }

    /// Solves A x = rhs, overwriting `x` (which holds rhs on entry).
    pub fn solve_in_place(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.ldl.n);
        let (d, inv_d) = (&self.ldl.data[..], &self.ldl.inv_d[..]);
        match self.ldl.b {
            3 => blocked_solve::<3>(d, inv_d, &self.blocks, x),
            4 => blocked_solve::<4>(d, inv_d, &self.blocks, x),
            5 => blocked_solve::<5>(d, inv_d, &self.blocks, x),
            6 => blocked_solve::<6>(d, inv_d, &self.blocks, x),
            _ => self.ldl.solve_in_place(x),
        }
    }
}

/// Σ p: pairwise, so that the sum of b products waits on about log₂ b additions.
#[inline(always)]
fn pairwise<const B: usize>(p: [f64; B]) -> f64 {
    let p: &[f64] = &p;
    match B {
        3 => (p[0] + p[1]) + p[2],
        4 => (p[0] + p[1]) + (p[2] + p[3]),
        5 => ((p[0] + p[1]) + (p[2] + p[3])) + p[4],
        6 => ((p[0] + p[1]) + (p[2] + p[3])) + (p[4] + p[5]),
        _ => p.iter().sum(),
    }
}

/// [`BlockedLdl::solve_in_place`] for half-bandwidth B: `data`, `inv_d` the plain factor
/// (for the last n mod B rows), `blocks` the regrouped one.
fn blocked_solve<const B: usize>(data: &[f64], inv_d: &[f64], blocks: &[f64], x: &mut [f64]) {
    let (n, w) = (x.len(), B + 1);
    let nb = n / B;
    let stride = block_stride(B);
    let (tri, g_at, d_at, h_at) = (0, B * (B - 1) / 2, B * (B - 1) / 2 + B * B, stride - B * B);
    let l = |r: usize, c: usize| data[r * w + B - (r - c)];
    // forward: x_j ← L_jj⁻¹ r_j − G_j x_j−1, with prev[k] = x at the block start − 1 − k
    let mut prev = [0.0f64; B];
    for (blk, xb) in blocks.chunks_exact(stride).zip(x.chunks_exact_mut(B)) {
        let mut y = [0.0f64; B];
        let mut o = tri;
        for t in 0..B {
            let mut v = xb[t];
            for ys in &y[..t] {
                v -= blk[o] * ys;
                o += 1;
            }
            y[t] = v;
        }
        subtract_block_product(&mut y, &blk[g_at..g_at + B * B], &prev);
        xb.copy_from_slice(&y);
        for k in 0..B {
            prev[k] = y[B - 1 - k];
        }
    }
    for r in nb * B..n {
        let mut s = x[r];
        for c in r.saturating_sub(B)..r {
            s -= l(r, c) * x[c];
        }
        x[r] = s;
    }
    // backward: the last n mod B rows plainly, then x_j ← L_jjᵀ⁻¹ D_j⁻¹ z_j − H_j x_j+1
    for r in (nb * B..n).rev() {
        let mut s = x[r] * inv_d[r];
        for c in r + 1..n.min(r + B + 1) {
            s -= l(c, r) * x[c];
        }
        x[r] = s;
    }
    let mut next = [0.0f64; B];
    for (k, v) in next.iter_mut().enumerate() {
        if nb * B + k < n {
            *v = x[nb * B + k];
        }
    }
    for (blk, xb) in blocks.chunks_exact(stride).zip(x.chunks_exact_mut(B)).rev() {
        let mut y = [0.0f64; B];
        for t in 0..B {
            y[t] = xb[t] * blk[d_at + t];
        }
        // back substitution with L_jjᵀ: entry (t, s > t) is L_jj (s, t), stored in row s
        for t in (0..B).rev() {
            let mut v = y[t];
            for s in t + 1..B {
                v -= blk[tri + s * (s - 1) / 2 + t] * y[s];
            }
            y[t] = v;
        }
        subtract_block_product(&mut y, &blk[h_at..h_at + B * B], &next);
        xb.copy_from_slice(&y);
        next = y;
    }
}

/// y ← y − G v for the B×B block `g` (row-major) of a [`blocked_solve`] sweep, each row's
/// products summed pairwise (the order both sweeps' tests hold bit for bit).
#[inline(always)]
fn subtract_block_product<const B: usize>(y: &mut [f64; B], g: &[f64], v: &[f64; B]) {
    for t in 0..B {
        let mut p = [0.0f64; B];
        for k in 0..B {
            p[k] = g[t * B + k] * v[k];
        }
        y[t] -= pairwise(p);
    }
}

// Band kernels. Row i of the band layout holds entries (i, i−b … i) at data[i·(b+1) ..
// i·(b+1) + b + 1], the diagonal last. The `_any` versions take any b. The `_fixed` versions,
// for b = 3 to 12 (the bare conductor up to the sagged quintic with devices), know b at
// compile time and do exactly the same operations in the same order, so their results are
// bit-identical (a test holds them to it). The order of the loops is what makes the solves
// fast: see `solve_fixed`. The products for b = 3 to 7 (the taut spans, with devices) are
// written out by hand, the last b partial sums in named locals: a generic `[S; B]` window
// is kept on the stack there, and the taut Drake band measured 5–8 % slower with it.

/// y = A x for the symmetric band A of half-bandwidth `b`.
fn mul_any<S: Scalar>(b: usize, data: &[S], x: &[S], y: &mut [S]) {
    let w = b + 1;
    for i in 0..x.len() {
        let lo = i.saturating_sub(b);
        let row = i * w + b - i;
        let xi = x[i];
        let mut s = data[row + i] * xi;
        for j in lo..i {
            let a = data[row + j];
            s += a * x[j];
            y[j] += a * xi;
        }
        y[i] = s;
    }
}

/// Solves L D Lᵀ x = rhs in place (`x` holds rhs), factor of half-bandwidth `b`.
fn solve_any<S: Scalar>(b: usize, data: &[S], inv_d: &[S], x: &mut [S]) {
    let (n, w) = (x.len(), b + 1);
    for i in 0..n {
        let lo = i.saturating_sub(b);
        let row = i * w + b - i;
        let mut s = x[i];
        for j in lo..i {
            s -= data[row + j] * x[j];
        }
        x[i] = s;
    }
    for (xi, r) in x.iter_mut().zip(inv_d) {
        *xi = *xi * *r;
    }
    for i in (0..n).rev() {
        let xi = x[i];
        let lo = i.saturating_sub(b);
        let row = i * w + b - i;
        for j in lo..i {
            x[j] -= data[row + j] * xi;
        }
    }
}

/// `mul_any` for b = 3 (a bare conductor's Hermite band), n > 3.
fn mul3<S: Scalar>(data: &[S], x: &[S], y: &mut [S]) {
    let n = x.len();
    mul_any(3, &data[..12], &x[..3], &mut y[..3]);
    // y[i−3], y[i−2], y[i−1] still being accumulated, kept in locals
    let (mut y3, mut y2, mut y1) = (y[0], y[1], y[2]);
    for (i, r) in data.chunks_exact(4).enumerate().skip(3) {
        let (x3, x2, x1, xi) = (x[i - 3], x[i - 2], x[i - 1], x[i]);
        let s = r[3] * xi + r[0] * x3 + r[1] * x2 + r[2] * x1;
        y[i - 3] = y3 + r[0] * xi;
        y3 = y2 + r[1] * xi;
        y2 = y1 + r[2] * xi;
        y1 = s;
    }
    y[n - 3] = y3;
    y[n - 2] = y2;
    y[n - 1] = y1;
}

/// `mul_any` for b = 4, n > 4.
fn mul4<S: Scalar>(data: &[S], x: &[S], y: &mut [S]) {
    let n = x.len();
    mul_any(4, &data[..20], &x[..4], &mut y[..4]);
    let (mut y4, mut y3, mut y2, mut y1) = (y[0], y[1], y[2], y[3]);
    for (i, r) in data.chunks_exact(5).enumerate().skip(4) {
        let (x4, x3, x2, x1, xi) = (x[i - 4], x[i - 3], x[i - 2], x[i - 1], x[i]);
        let s = r[4] * xi + r[0] * x4 + r[1] * x3 + r[2] * x2 + r[3] * x1;
        y[i - 4] = y4 + r[0] * xi;
        y4 = y3 + r[1] * xi;
        y3 = y2 + r[2] * xi;
        y2 = y1 + r[3] * xi;
        y1 = s;
    }
    (y[n - 4], y[n - 3], y[n - 2], y[n - 1]) = (y4, y3, y2, y1);
}

/// `mul_any` for b = 5 (the sagged conductor's (u, w, θ) band), n > 5.
fn mul5<S: Scalar>(data: &[S], x: &[S], y: &mut [S]) {
    let n = x.len();
    mul_any(5, &data[..30], &x[..5], &mut y[..5]);
    let (mut y5, mut y4, mut y3, mut y2, mut y1) = (y[0], y[1], y[2], y[3], y[4]);
    for (i, r) in data.chunks_exact(6).enumerate().skip(5) {
        let (x5, x4, x3, x2, x1) = (x[i - 5], x[i - 4], x[i - 3], x[i - 2], x[i - 1]);
        let xi = x[i];
        let s = r[5] * xi + r[0] * x5 + r[1] * x4 + r[2] * x3 + r[3] * x2 + r[4] * x1;
        y[i - 5] = y5 + r[0] * xi;
        y5 = y4 + r[1] * xi;
        y4 = y3 + r[2] * xi;
        y3 = y2 + r[3] * xi;
        y2 = y1 + r[4] * xi;
        y1 = s;
    }
    (y[n - 5], y[n - 4], y[n - 3], y[n - 2], y[n - 1]) = (y5, y4, y3, y2, y1);
}

/// `mul_any` for b = 6 (the sagged conductor with its axial bubbles; the quintic with a device), n > 6.
fn mul6<S: Scalar>(data: &[S], x: &[S], y: &mut [S]) {
    let n = x.len();
    mul_any(6, &data[..42], &x[..6], &mut y[..6]);
    let (mut y6, mut y5, mut y4, mut y3, mut y2, mut y1) = (y[0], y[1], y[2], y[3], y[4], y[5]);
    for (i, r) in data.chunks_exact(7).enumerate().skip(6) {
        let (x6, x5, x4, x3, x2, x1) = (x[i - 6], x[i - 5], x[i - 4], x[i - 3], x[i - 2], x[i - 1]);
        let xi = x[i];
        let s = r[6] * xi + r[0] * x6 + r[1] * x5 + r[2] * x4 + r[3] * x3 + r[4] * x2 + r[5] * x1;
        y[i - 6] = y6 + r[0] * xi;
        y6 = y5 + r[1] * xi;
        y5 = y4 + r[2] * xi;
        y4 = y3 + r[3] * xi;
        y3 = y2 + r[4] * xi;
        y2 = y1 + r[5] * xi;
        y1 = s;
    }
    (y[n - 6], y[n - 5], y[n - 4], y[n - 3], y[n - 2], y[n - 1]) = (y6, y5, y4, y3, y2, y1);
}

/// `mul_any` for b = 7 (the sagged conductor with a device), n > 7.
fn mul7<S: Scalar>(data: &[S], x: &[S], y: &mut [S]) {
    let n = x.len();
    mul_any(7, &data[..56], &x[..7], &mut y[..7]);
    let (mut y7, mut y6, mut y5, mut y4, mut y3, mut y2, mut y1) =
        (y[0], y[1], y[2], y[3], y[4], y[5], y[6]);
    for (i, r) in data.chunks_exact(8).enumerate().skip(7) {
        let (x7, x6, x5, x4, x3, x2, x1) = (
            x[i - 7],
            x[i - 6],
            x[i - 5],
            x[i - 4],
            x[i - 3],
            x[i - 2],
            x[i - 1],
        );
        let xi = x[i];
        let s = r[7] * xi
            + r[0] * x7
            + r[1] * x6
            + r[2] * x5
            + r[3] * x4
            + r[4] * x3
            + r[5] * x2
            + r[6] * x1;
        y[i - 7] = y7 + r[0] * xi;
        y7 = y6 + r[1] * xi;
        y6 = y5 + r[2] * xi;
        y5 = y4 + r[3] * xi;
        y4 = y3 + r[4] * xi;
        y3 = y2 + r[5] * xi;
        y2 = y1 + r[6] * xi;
        y1 = s;
    }
    (
        y[n - 7],
        y[n - 6],
        y[n - 5],
        y[n - 4],
        y[n - 3],
        y[n - 2],
        y[n - 1],
    ) = (y7, y6, y5, y4, y3, y2, y1);
}

/// `mul_any` for a constant half-bandwidth B, n > B: the same operations in the same order,
/// the partial sums of the B rows still open kept in an array the compiler holds in
/// registers.
fn mul_fixed<S: Scalar, const B: usize>(data: &[S], x: &[S], y: &mut [S]) {
    let n = x.len();
    let w = B + 1;
    mul_any(B, &data[..B * w], &x[..B], &mut y[..B]);
    // open[k]: the partial y[i − B + k]
    let mut open: [S; B] = std::array::from_fn(|k| y[k]);
    for (i, r) in data.chunks_exact(w).enumerate().skip(B) {
        let xi = x[i];
        let mut s = r[B] * xi;
        for k in 0..B {
            s += r[k] * x[i - B + k];
        }
        y[i - B] = open[0] + r[0] * xi;
        for k in 1..B {
            open[k - 1] = open[k] + r[k] * xi;
        }
        open[B - 1] = s;
    }
    y[n - B..].copy_from_slice(&open);
}

/// `solve_any` for a constant half-bandwidth B, n > B: the same operations on each value in
/// the same order, so the same bits, but both sweeps column by column.
///
/// The row-by-row forward sweep, x_i = r_i − Σ_j L_ij x_j, is one chain of B dependent
/// subtractions per row: the processor must keep several rows' chains in flight to overlap
/// them, and ran out of room (about 9 ns a row at any B from 5 to 12 on the Drake band).
/// Swept by columns instead, each solved x_i is at once subtracted from the B partial values
/// below it, which are independent of each other, so the only chain from one row to the next
/// is one multiply and one subtract (about 2 ns a row at B = 5, 3.5 ns at B = 10). The
/// partial values are kept in a B-array that the compiler holds in registers.
fn solve_fixed<S: Scalar, const B: usize>(data: &[S], inv_d: &[S], x: &mut [S]) {
    let n = x.len();
    let w = B + 1;
    // forward, L y = r: open[k] is the partial y[i + k], every column before i subtracted
    let mut open: [S; B] = std::array::from_fn(|k| x[k]);
    for i in 0..n - B {
        let yi = open[0];
        x[i] = yi;
        for k in 1..B {
            open[k - 1] = open[k] - data[(i + k) * w + B - k] * yi;
        }
        open[B - 1] = x[i + B] - data[(i + B) * w] * yi;
    }
    for i in n - B..n {
        let yi = open[0];
        x[i] = yi;
        for k in 1..n - i {
            open[k - 1] = open[k] - data[(i + k) * w + B - k] * yi;
        }
    }
    for (xi, r) in x.iter_mut().zip(inv_d) {
        *xi = *xi * *r;
    }
    // backward, Lᵀ x = D⁻¹ y: xi is solved; open[k] is the partial x[i − 1 − k], every row
    // after i subtracted
    let mut xi = x[n - 1];
    let mut open: [S; B] = std::array::from_fn(|k| x[n - 2 - k]);
    for i in (B + 1..n).rev() {
        x[i] = xi;
        let r = &data[w * i..w * i + B];
        let next = open[0] - r[B - 1] * xi;
        for k in 0..B - 1 {
            open[k] = open[k + 1] - r[B - 2 - k] * xi;
        }
        open[B - 1] = x[i - B - 1];
        xi = next;
    }
    // rows B … 1 reach back only within the first B + 1 values
    x[B] = xi;
    for k in 0..B {
        x[B - 1 - k] = open[k];
    }
    for i in (1..=B).rev() {
        let xi = x[i];
        let row = i * w + B - i;
        for j in 0..i {
            x[j] -= data[row + j] * xi;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_band(n: usize, b: usize, seed: u64, shift: f64) -> BandMatrix<f64> {
        let mut s = seed;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut a = BandMatrix::zeros(n, b);
        for i in 0..n {
            for j in i.saturating_sub(b)..=i {
                let v = if i == j { 4.0 + next() - shift } else { next() };
                a.set(i, j, v);
            }
        }
        a
    }

    fn band_mul(a: &BandMatrix<f64>, x: &[f64]) -> Vec<f64> {
        let n = a.dim();
        (0..n)
            .map(|i| (0..n).map(|j| a.get(i, j) * x[j]).sum())
            .collect()
    }

    #[test]
    fn solve_reproduces_the_right_hand_side() {
        for &(n, b, shift) in &[(1, 0, 0.0), (7, 2, 0.0), (40, 3, 3.5), (60, 5, 4.2)] {
            let a = random_band(n, b, 7 + n as u64, shift);
            let f = BandLdl::factor(a.clone()).unwrap();
            let rhs: Vec<f64> = (0..n).map(|i| (i as f64).sin() + 0.3).collect();
            let mut x = rhs.clone();
            f.solve_in_place(&mut x);
            // normwise backward error ‖Ax − b‖ / (‖A‖‖x‖ + ‖b‖): round-off level for a
            // stable solve, whatever the conditioning of the (indefinite) matrix
            let r = band_mul(&a, &x);
            let mut y = vec![0.0; n];
            a.mul_vec(&x, &mut y);
            assert!(
                y.iter()
                    .zip(&r)
                    .all(|(p, q)| (p - q).abs() <= 1e-12 * (1.0 + q.abs())),
                "band mul_vec"
            );
            let inf = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let a_norm = (0..n)
                .map(|i| (0..n).map(|j| a.get(i, j).abs()).sum::<f64>())
                .fold(0.0, f64::max);
            let res: Vec<f64> = r.iter().zip(&rhs).map(|(ri, bi)| ri - bi).collect();
            let backward = inf(&res) / (a_norm * inf(&x) + inf(&rhs));
            // the reported growth bounds it (an unpivoted indefinite LDLᵀ is stable
            // exactly as far as its growth is small)
            let bound = 4.0 * f64::EPSILON * (b + 1) as f64 * f.growth();
            assert!(
                backward <= bound,
                "n={n} b={b}: backward error {backward:e} > {bound:e}"
            );
            if shift == 0.0 {
                assert!(
                    f.growth() < 10.0 && backward < 1e-15,
                    "definite: growth {}",
                    f.growth()
                );
            }
        }
    }

    #[test]
    fn the_bandwidth_3_to_12_kernels_equal_the_general_ones_bit_for_bit() {
        // b = 3 to 12 take their own loops; they must do the same operations in the same
        // order as the general ones, at every size from just above b up
        for (b, n) in (3..=12)
            .flat_map(|b| [4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 25, 31].map(|n| (b, n)))
            .filter(|&(b, n)| n > b)
        {
            let a = random_band(n, b, 11 + n as u64, 2.9);
            let x: Vec<f64> = (0..n).map(|i| (1.3 * i as f64).cos() - 0.2).collect();
            let (mut y3, mut y) = (vec![0.0; n], vec![0.0; n]);
            a.mul_vec(&x, &mut y3);
            mul_any(b, &a.data, &x, &mut y);
            assert_eq!(y3, y, "mul b={b} n={n}");
            let za = BandMatrix {
                n,
                b,
                data: a.data.iter().map(|&v| C64::new(v, 0.1 * v)).collect(),
            };
            // the factorisation too, against its loop with b not known in advance
            let mut general = a.data.clone();
            let growth = factor_rows_with(n, b, &mut general, &mut vec![0.0; b]).unwrap();
            let f = BandLdl::factor(a).unwrap();
            assert_eq!(
                (&f.data, f.growth),
                (&general, growth),
                "factor b={b} n={n}"
            );
            let (mut s3, mut s) = (x.clone(), x.clone());
            f.solve_in_place(&mut s3);
            solve_any(b, &f.data, &f.inv_d, &mut s);
            assert_eq!(s3, s, "solve b={b} n={n}");
            // and complex, as the harmonic solves use them
            let z: Vec<C64> = x.iter().map(|&v| C64::new(v, 0.5 - v)).collect();
            let (mut z3, mut zg) = (z.clone(), z.clone());
            let mut general = za.data.clone();
            let growth = factor_rows_with(n, b, &mut general, &mut vec![C64::zero(); b]).unwrap();
            let fz = BandLdl::factor(za).unwrap();
            assert_eq!(
                (&fz.data, fz.growth),
                (&general, growth),
                "complex factor b={b} n={n}"
            );
            fz.solve_in_place(&mut z3);
            solve_any(b, &fz.data, &fz.inv_d, &mut zg);
            assert_eq!(z3, zg, "complex solve b={b} n={n}");
        }
    }

    #[test]
    fn the_blocked_solve_equals_the_plain_one_to_round_off() {
        // every half-bandwidth (the blocked ones 3 to 6 and the plain fallbacks), sizes
        // below, at and around multiples of the block, definite and indefinite
        for b in 1..=7 {
            for n in [1, 2, 3, 5, 6, 7, 11, 12, 13, 24, 25, 101] {
                if n <= b {
                    continue;
                }
                for shift in [0.0, 2.9] {
                    let a = random_band(n, b, 3 + (n * b) as u64, shift);
                    let f = BandLdl::factor(a.clone()).unwrap();
                    let blocked = BlockedLdl::new(f.clone());
                    let rhs: Vec<f64> = (0..n).map(|i| (0.7 * i as f64).sin() - 0.1).collect();
                    let (mut x, mut y) = (rhs.clone(), rhs.clone());
                    f.solve_in_place(&mut x);
                    blocked.solve_in_place(&mut y);
                    let norm = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let diff = x
                        .iter()
                        .zip(&y)
                        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
                    // the regrouping changes the rounding of each row by a few ulps of the
                    // terms, amplified at most by the growth of the factor
                    assert!(
                        diff <= 1e-13 * norm * f.growth(),
                        "b={b} n={n} shift={shift}: {diff:e} against {norm:e}"
                    );
                    if !(3..=6).contains(&b) {
                        assert_eq!(x, y, "plain fallback b={b} n={n}");
                    }
                }
            }
        }
    }

    #[test]
    fn inertia_equals_the_count_of_negative_eigenvalues() {
        // tridiag(−1, 2, −1): eigenvalues 2 − 2cos(jπ/(n+1)), known exactly
        let n = 50;
        for &sigma in &[0.01, 0.5, 1.0 + 1e-3, 2.7, 3.99] {
            let mut a = BandMatrix::zeros(n, 1);
            for i in 0..n {
                a.set(i, i, 2.0 - sigma);
                if i > 0 {
                    a.set(i, i - 1, -1.0);
                }
            }
            let want = (1..=n)
                .filter(|&j| {
                    2.0 - 2.0 * (j as f64 * std::f64::consts::PI / (n + 1) as f64).cos() < sigma
                })
                .count();
            assert_eq!(
                BandLdl::factor(a).unwrap().negative_pivots(),
                want,
                "σ = {sigma}"
            );
        }
    }

    #[test]
    fn singular_shift_is_reported_not_trusted() {
        let mut a = BandMatrix::zeros(2, 1);
        a.set(0, 0, 1.0);
        a.set(1, 0, 1.0);
        a.set(1, 1, 1.0);
        assert!(BandLdl::factor(a).is_err());
    }

    #[test]
    fn complex_symmetric_solve() {
        let n = 30;
        let mut a = BandMatrix::<C64>::zeros(n, 2);
        for i in 0..n {
            a.set(i, i, C64::new(3.0 - 0.1 * i as f64, 0.2));
            if i > 0 {
                a.set(i, i - 1, C64::new(-1.0, 0.05));
            }
            if i > 1 {
                a.set(i, i - 2, C64::new(0.3, 0.0));
            }
        }
        let f = BandLdl::factor(a.clone()).unwrap();
        let rhs: Vec<C64> = (0..n).map(|i| C64::new(1.0, i as f64 * 0.1)).collect();
        let mut x = rhs.clone();
        f.solve_in_place(&mut x);
        for i in 0..n {
            let mut s = C64::zero();
            for j in 0..n {
                s += a.get(i, j) * x[j];
            }
            assert!((s - rhs[i]).abs() < 1e-10);
        }
    }
}
