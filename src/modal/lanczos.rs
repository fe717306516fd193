//! Shift-invert Lanczos for the eigenpairs of (K, M) inside one slice [a, b) of λ = ω².
//!
//! With the shift σ inside the slice and A = (K − σM)⁻¹ M, which is self-adjoint in the M
//! inner product, the eigenvalues λ near σ become the extreme θ = 1/(λ − σ) of A, which
//! Lanczos finds first. The basis is kept M-orthogonal by full reorthogonalisation
//! (classical Gram–Schmidt as two matrix–vector products, repeated where the first pass
//! removed most of the vector), so there are no ghost copies, and converged
//! vectors of earlier runs are *locked*: a restart from a fresh random vector, kept
//! M-orthogonal to them, finds the remaining copies of a repeated eigenvalue. The slice's
//! exact eigenvalue count (from Sylvester's inertia at a and b) says when to stop.

use super::tridiag;
use crate::banded::{BandLdl, BandMatrix};
use crate::error::SolveError;
use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// A converged eigenpair: λ = ω² (rad²/s²) and the M-normalised vector.
#[derive(Debug, Clone)]
pub struct Pair {
    /// Eigenvalue λ = σ + 1/θ = ω² (rad²/s²) from the converged Ritz value θ (the caller
    /// refines it with a cancellation-free Rayleigh quotient).
    pub lambda: f64,
    /// Eigenvector, φᵀMφ = 1.
    pub vector: Vec<f64>,
}

/// Tuning of one slice solve.
#[derive(Debug, Clone, Copy)]
pub struct LanczosSettings {
    /// A Ritz pair is converged when its residual bound β|s| ≤ `tol`·|θ|.
    pub tol: f64,
    /// Fresh-start restarts allowed after the first run.
    pub restarts: usize,
    /// Seed of the deterministic start vectors.
    pub seed: u64,
}

impl Default for LanczosSettings {
    fn default() -> Self {
        Self {
            tol: 1e-10,
            restarts: 4,
            seed: 0x5eed_5a7e_u64,
        }
    }
}

/// Deterministic xorshift generator for start vectors.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

/// Dot product with eight independent partial sums, so the compiler can vectorise it.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    acc.iter().sum::<f64>() + tail
}

fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    y.iter_mut().zip(x).for_each(|(yi, xi)| *yi += alpha * xi);
}

/// The M-orthonormal vectors a new Lanczos vector must be orthogonal to: the run's own
/// basis `q` (with `mq` = M q) and the locked eigenvectors.
struct Basis {
    n: usize,
    q: Vec<f64>,
    mq: Vec<f64>,
}

impl Basis {
    fn with_capacity(n: usize, cols: usize) -> Self {
        Self {
            n,
            q: Vec::with_capacity(n * cols),
            mq: Vec::with_capacity(n * cols),
        }
    }
    fn len(&self) -> usize {
        self.q.len() / self.n
    }
    fn col(&self, j: usize) -> &[f64] {
        &self.q[j * self.n..(j + 1) * self.n]
    }
    fn mcol(&self, j: usize) -> &[f64] {
        &self.mq[j * self.n..(j + 1) * self.n]
    }
    fn push(&mut self, v: &[f64], mv: &[f64]) {
        self.q.extend_from_slice(v);
        self.mq.extend_from_slice(mv);
    }
    fn push_scaled(&mut self, v: &[f64], mv: &[f64], scale: f64) {
        self.q.extend(v.iter().map(|x| x * scale));
        self.mq.extend(mv.iter().map(|x| x * scale));
    }
    /// One classical Gram–Schmidt pass r ← r − Σ qⱼ (Mqⱼ)ᵀ r; returns Σ hⱼ², the squared
    /// M-norm of what was removed.
    fn orthogonalise_once(&self, r: &mut [f64], h: &mut Vec<f64>) -> f64 {
        let k = self.len();
        h.clear();
        h.resize(k, 0.0);
        if k == 0 {
            return 0.0;
        }
        // h = (MQ)ᵀ r, r ← r − Q h: two matrix–vector products (faer's SIMD kernels)
        let q = MatRef::from_column_major_slice(&self.q, self.n, k);
        let mq = MatRef::from_column_major_slice(&self.mq, self.n, k);
        matmul(
            MatMut::from_column_major_slice_mut(&mut h[..], k, 1),
            Accum::Replace,
            mq.transpose(),
            MatRef::from_column_major_slice(&r[..], self.n, 1),
            1.0,
            Par::Seq,
        );
        matmul(
            MatMut::from_column_major_slice_mut(r, self.n, 1),
            Accum::Add,
            q,
            MatRef::from_column_major_slice(&h[..], k, 1),
            -1.0,
            Par::Seq,
        );
        h.iter().map(|x| x * x).sum()
    }

    /// r ← r − Σ qⱼ (Mqⱼ)ᵀ r, twice (CGS2).
    fn orthogonalise(&self, r: &mut [f64], h: &mut Vec<f64>) {
        for _ in 0..2 {
            self.orthogonalise_once(r, h);
        }
    }
}

/// When to look for converged Ritz pairs next.
///
/// A check costs a QL sweep of the tridiagonal, O(steps²), which for a system of a hundred
/// unknowns is the cost of a Lanczos step or two. The residual ratio β|s|/(tol·|θ|) of the
/// slowest pair the slice still needs falls nearly geometrically with the steps (by 0.6–1
/// decades a step on the bench and the Drake span), so two checks give its rate and the
/// step where it reaches 1, and the next check goes there instead of every two or three
/// steps.
struct Schedule {
    /// The step of the next check.
    next: usize,
    /// The step and log₁₀ of the worst needed ratio at the last check.
    last: Option<(usize, f64)>,
}

impl Schedule {
    fn new(first: usize) -> Self {
        Self {
            next: first,
            last: None,
        }
    }

    /// Plans the next check after an unsuccessful one at `steps`; `worst` is log₁₀ of the
    /// largest residual ratio among the pairs needed (`None` while fewer Ritz values than
    /// needed lie in the slice). Without a rate to go by, it looks again after an eighth of
    /// the steps so far (at least 2); with one, at the predicted step, at most half the
    /// steps so far ahead (a rate from two checks is no promise for many steps).
    fn plan(&mut self, steps: usize, worst: Option<f64>) {
        let fallback = (steps / 8).max(2);
        let ahead = match (self.last, worst) {
            (Some((s0, w0)), Some(w)) if w0 > w && w.is_finite() && steps > s0 => {
                let rate = (w0 - w) / (steps - s0) as f64;
                let predicted = (w.max(0.0) / rate).ceil();
                if predicted.is_finite() {
                    (predicted as usize).clamp(1, (steps / 2).max(2))
                } else {
                    fallback
                }
            }
            _ => fallback,
        };
        self.last = worst.map(|w| (steps, w));
        self.next = steps + ahead;
    }
}

/// log₁₀ of the `needed`-th smallest of the residual `ratios`, or `None` if there are fewer.
fn worst_needed(ratios: impl Iterator<Item = f64>, needed: usize) -> Option<f64> {
    let mut r: Vec<f64> = ratios.collect();
    if needed == 0 || r.len() < needed {
        return None;
    }
    r.sort_by(f64::total_cmp);
    Some(r[needed - 1].log10())
}

/// Relative distance from a slice edge within which a computed eigenvalue may belong to
/// either side (the inertia count decides).
const EDGE_FUZZ: f64 = 1e-10;

/// Finds the `expected` eigenpairs with λ in [a, b) using the factorisation `f` of K − σM.
///
/// Returns them sorted by λ, or an error message naming how many were found.
#[allow(clippy::too_many_arguments)]
pub fn slice(
    m: &BandMatrix<f64>,
    f: &BandLdl<f64>,
    sigma: f64,
    (a, b): (f64, f64),
    expected: usize,
    settings: &LanczosSettings,
) -> Result<Vec<Pair>, SolveError> {
    let n = m.dim();
    let mut locked = Basis::with_capacity(n, expected);
    let mut found: Vec<Pair> = Vec::with_capacity(expected);
    let mut rng = Rng(settings.seed | 1);
    let mut h = Vec::new();
    let mut r = vec![0.0; n];
    let mut mr = vec![0.0; n];
    let in_slice = |lambda: f64| lambda >= a && lambda < b;
    let fuzz = EDGE_FUZZ * b.abs().max(a.abs());
    let in_window = |lambda: f64| lambda >= a - fuzz && lambda < b + fuzz;
    let edge_distance = |lambda: f64| (lambda - a).abs().min((lambda - b).abs());
    // start vectors weighted by 1/√Mᵢᵢ: the same physical vector whatever the units of each
    // unknown (m, rad, or a mass's own displacement), so that a change of units changes the
    // iteration by rounding alone
    let weight: Vec<f64> = (0..n)
        .map(|i| {
            let d = m.get(i, i);
            if d > 0.0 {
                1.0 / d.sqrt()
            } else {
                1.0
            }
        })
        .collect();
    for _run in 0..=settings.restarts {
        let remaining = expected - found.len();
        let room = n - locked.len();
        if remaining == 0 || room == 0 {
            break;
        }
        let max_steps = room.min(3 * remaining + 40 + 2 * locked.len());
        let mut basis = Basis::with_capacity(n, max_steps + 1);
        // start vector: random, M-orthogonal to the locked vectors, M-normalised
        r.iter_mut()
            .zip(&weight)
            .for_each(|(v, w)| *v = rng.next() * w);
        locked.orthogonalise(&mut r, &mut h);
        m.mul_vec(&r, &mut mr);
        let nrm = dot(&r, &mr).sqrt();
        if nrm == 0.0 {
            break;
        }
        r.iter_mut().for_each(|v| *v /= nrm);
        mr.iter_mut().for_each(|v| *v /= nrm);
        basis.push(&r, &mr);
        let mut alpha: Vec<f64> = Vec::new();
        let mut beta: Vec<f64> = Vec::new();
        // a slice's pairs take about 3 steps each to converge: look from 2 per pair on
        let mut schedule = Schedule::new((2 * remaining + 4).min(max_steps).max(1));
        let accepted: Option<(tridiag::TridiagEigen, Vec<usize>)>;
        loop {
            let j = basis.len() - 1;
            // r = (K − σM)⁻¹ M q_j
            r.copy_from_slice(basis.mcol(j));
            f.solve_in_place(&mut r);
            let aj = dot(basis.mcol(j), &r);
            alpha.push(aj);
            axpy(-aj, basis.col(j), &mut r);
            if j > 0 {
                axpy(-beta[j - 1], basis.col(j - 1), &mut r);
            }
            // full reorthogonalisation; a second pass only where the first removed much of
            // r (‖r‖ fell below 1/√2 of its size before: "twice is enough", Kahan–Parlett)
            let removed = basis.orthogonalise_once(&mut r, &mut h)
                + locked.orthogonalise_once(&mut r, &mut h);
            m.mul_vec(&r, &mut mr);
            let mut rr = dot(&r, &mr).max(0.0);
            if rr < removed {
                basis.orthogonalise_once(&mut r, &mut h);
                locked.orthogonalise_once(&mut r, &mut h);
                m.mul_vec(&r, &mut mr);
                rr = dot(&r, &mr).max(0.0);
            }
            let bj = rr.sqrt();
            let steps = j + 1;
            let exhausted = steps >= max_steps
                || bj <= 1e-13 * aj.abs().max(beta.last().copied().unwrap_or(0.0));
            if steps >= schedule.next || exhausted {
                let te = tridiag::eigen(&alpha, &beta, &[j])
                    .ok_or_else(|| SolveError::no_convergence("tridiagonal QL failed"))?;
                let converged = |i: &usize| {
                    let theta = te.values[*i];
                    theta != 0.0 && (bj * te.rows[0][*i]).abs() <= settings.tol * theta.abs()
                };
                let lambda_of = |i: usize| sigma + 1.0 / te.values[i];
                let mut good: Vec<usize> = (0..te.values.len())
                    .filter(converged)
                    .filter(|&i| in_slice(lambda_of(i)))
                    .collect();
                if exhausted && good.len() < remaining {
                    // an eigenvalue within round-off of an edge may compute just outside
                    // the slice the inertia count put it in: take the nearest such
                    let mut edge: Vec<usize> = (0..te.values.len())
                        .filter(converged)
                        .filter(|&i| !in_slice(lambda_of(i)) && in_window(lambda_of(i)))
                        .collect();
                    edge.sort_by(|&p, &q| {
                        edge_distance(lambda_of(p)).total_cmp(&edge_distance(lambda_of(q)))
                    });
                    good.extend(edge.into_iter().take(remaining - good.len()));
                }
                if good.len() >= remaining || exhausted {
                    accepted = Some((te, good));
                    break;
                }
                let ratios = (0..te.values.len())
                    .filter(|&i| in_slice(lambda_of(i)))
                    .map(|i| (bj * te.rows[0][i]).abs() / (settings.tol * te.values[i].abs()));
                schedule.plan(steps, worst_needed(ratios, remaining));
            }
            beta.push(bj);
            basis.push_scaled(&r, &mr, 1.0 / bj);
        }
        let (te, good) = accepted.expect("the loop only ends by accepting");
        if good.is_empty() {
            continue;
        }
        // Ritz vectors X = Q S for the converged in-slice θ, one matrix product; the columns
        // of S by inverse iteration on T (O(steps) each, where the QL rotations accumulated
        // over every row would cost O(steps³))
        let steps = alpha.len();
        let s_cols: Vec<f64> = tridiag::vectors(&alpha, &beta, &te.values, &good).concat();
        let mut x_all = vec![0.0; n * good.len()];
        matmul(
            MatMut::from_column_major_slice_mut(&mut x_all, n, good.len()),
            Accum::Replace,
            MatRef::from_column_major_slice(&basis.q, n, steps),
            MatRef::from_column_major_slice(&s_cols, steps, good.len()),
            1.0,
            Par::Seq,
        );
        for (column, &i) in x_all.chunks_exact(n).zip(&good) {
            let mut x = column.to_vec();
            m.mul_vec(&x, &mut mr);
            let inv = 1.0 / dot(&x, &mr).sqrt();
            x.iter_mut().for_each(|v| *v *= inv);
            mr.iter_mut().for_each(|v| *v *= inv);
            let lambda = sigma + 1.0 / te.values[i];
            locked.push(&x, &mr);
            found.push(Pair { lambda, vector: x });
        }
        if found.len() >= expected {
            break;
        }
    }
    if found.len() > expected {
        return Err(SolveError::count_mismatch(
            expected,
            found.len(),
            format!(
            "Lanczos converged to {} eigenvalues in [{:.6e}, {:.6e}) rad²/s² where the inertia count \
             says {}: the count and the solves disagree, so the discretised system is too \
             ill-conditioned to trust (use fewer elements or a looser tolerance)",
                found.len(),
                a,
                b,
                expected
            ),
        ));
    }
    if found.len() != expected {
        return Err(SolveError::count_mismatch(
            expected,
            found.len(),
            format!(
            "Lanczos found {} of the {} eigenvalues in [{:.6e}, {:.6e}) rad²/s² after {} restarts",
            found.len(),
            expected,
            a,
            b,
            settings.restarts
        ),
        ));
    }
    found.sort_by(|p, q| p.lambda.total_cmp(&q.lambda));
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Two identical uncoupled chains tridiag(−1, 2, −1) of `len` nodes, interleaved (so
    /// the band is 2 wide), with M = `mass`·I: every eigenvalue 2 − 2cos(jπ/(len + 1)),
    /// over `mass`, twice.
    fn twin_chains(len: usize, mass: f64) -> (BandMatrix<f64>, BandMatrix<f64>) {
        let n = 2 * len;
        let mut k = BandMatrix::zeros(n, 2);
        let mut m = BandMatrix::zeros(n, 2);
        for i in 0..n {
            k.set(i, i, 2.0);
            m.set(i, i, mass);
            if i + 2 < n {
                k.set(i + 2, i, -1.0);
            }
        }
        (k, m)
    }

    fn shifted(k: &BandMatrix<f64>, m: &BandMatrix<f64>, sigma: f64) -> BandLdl<f64> {
        let n = k.dim();
        let mut a = BandMatrix::zeros(n, 2);
        for i in 0..n {
            for j in i.saturating_sub(2)..=i {
                a.set(i, j, k.get(i, j) - sigma * m.get(i, j));
            }
        }
        BandLdl::factor(a).unwrap()
    }

    #[test]
    fn a_slice_of_double_eigenvalues_is_exact_and_m_orthogonal() {
        let (len, mass) = (1500, 3.0);
        let (k, m) = twin_chains(len, mass);
        let n = k.dim();
        let exact = |j: usize| (2.0 - 2.0 * (j as f64 * PI / (len + 1) as f64).cos()) / mass;
        // a slice between eigenvalues 40 and 41 and between 46 and 47: 6 pairs, 12 values
        let (a, b) = (0.5 * (exact(40) + exact(41)), 0.5 * (exact(46) + exact(47)));
        let below = |s: f64| shifted(&k, &m, s).negative_pivots();
        let expected = below(b) - below(a);
        assert_eq!(expected, 12, "the inertia count");
        let sigma = 0.5 * (a + b);
        let f = shifted(&k, &m, sigma);
        let pairs = slice(&m, &f, sigma, (a, b), expected, &LanczosSettings::default()).unwrap();
        assert_eq!(pairs.len(), expected);
        let mut worst_orth = 0.0f64;
        let mut kv = vec![0.0; n];
        let mut mv = vec![0.0; n];
        for (i, p) in pairs.iter().enumerate() {
            let want = exact(41 + i / 2);
            assert!(
                (p.lambda - want).abs() <= 1e-12 * want,
                "{i}: {} vs {want}",
                p.lambda
            );
            // residual ‖Kφ − λMφ‖∞ relative to ‖K‖∞‖φ‖∞
            k.mul_vec(&p.vector, &mut kv);
            m.mul_vec(&p.vector, &mut mv);
            let res = kv
                .iter()
                .zip(&mv)
                .map(|(x, y)| (x - p.lambda * y).abs())
                .fold(0.0, f64::max);
            let size = p.vector.iter().fold(0.0f64, |s, x| s.max(x.abs()));
            assert!(res <= 1e-9 * 4.0 * size, "{i}: residual {res:e}");
            for q in &pairs {
                let d = dot(&q.vector, &mv);
                let delta = if std::ptr::eq(p, q) { 1.0 } else { 0.0 };
                worst_orth = worst_orth.max((d - delta).abs());
            }
        }
        assert!(worst_orth <= 1e-12, "M-orthonormality {worst_orth:e}");
    }

    #[test]
    fn the_schedule_goes_to_the_step_a_steady_rate_predicts() {
        let mut s = Schedule::new(10);
        assert_eq!(s.next, 10);
        // no rate yet: two steps on
        s.plan(10, Some(6.0));
        assert_eq!(s.next, 12);
        // 6 → 4 decades over 2 steps: 1 a step, 4 to go
        s.plan(12, Some(4.0));
        assert_eq!(s.next, 16);
        // a prediction beyond half the steps so far is cut there
        s.plan(16, Some(3.9));
        assert_eq!(s.next, 24);
        // no progress, or too few Ritz values in the slice: back to the fallback
        s.plan(24, Some(5.0));
        assert_eq!(s.next, 27);
        s.plan(27, None);
        assert_eq!(s.next, 30);
    }

    #[test]
    fn the_worst_needed_ratio_is_the_needed_th_smallest() {
        let r = [1e-3, 1e2, 1e-8, 1e5];
        assert_eq!(worst_needed(r.into_iter(), 3), Some(2.0));
        assert_eq!(worst_needed(r.into_iter(), 1), Some(-8.0));
        assert_eq!(worst_needed(r.into_iter(), 5), None);
    }
}
