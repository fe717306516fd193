//! Certifying every computed eigenvalue: by its own residual where that suffices, by
//! inertia counts where it does not.
//!
//! *The residual bound.* For (K, M) symmetric with M positive definite, any x ≠ 0 and any
//! μ, some eigenvalue λ satisfies |λ − μ| ≤ η = ‖Kx − μMx‖_{M⁻¹} / ‖x‖_M. Proof: with
//! M = CCᵀ, A = C⁻¹KC⁻ᵀ is symmetric with the eigenvalues of the pencil, y = Cᵀx gives
//! ‖Ay − μy‖₂ = ‖Kx − μMx‖_{M⁻¹} and ‖y‖₂ = ‖x‖_M, and for a symmetric A the distance from μ
//! to the spectrum is at most ‖Ay − μy‖₂ / ‖y‖₂ (expand y in A's orthonormal eigenvectors).
//! [`ValueBounds::bound`] evaluates η with a banded LDLᵀ of M factored once per system, and
//! adds a rigorous bound on the rounding of the residual vector itself.
//!
//! *From values to ranks.* Inside an interval [p, q) that the inertia counts say holds
//! exactly c_q − c_p eigenvalues, as many computed values whose intervals [μ − η, μ + η] are
//! pairwise disjoint and inside [p, q) each hold exactly one eigenvalue (each holds at least
//! one, and there are no more to go round), of rank c_p + 1, c_p + 2, … in order. So each
//! such value is certified to η/μ and its rank is proved with no factorisation beyond the
//! band's own counts ([`certify_values`]).
//!
//! *Fallback.* Where the argument does not hold (intervals that overlap, as in a cluster of
//! nearly repeated modes; an interval reaching past the counted band's edge; a bound looser
//! than the tightest of [`VALUE_BRACKETS`]) the run of modes concerned is bracketed by two
//! inertia counts per group, as [`bracket_values`](super::bracket_values) does for a whole
//! solve, and the counted brackets become the edges of the intervals the residual-certified
//! modes on either side are counted in.

use super::{count_below, Certificate, Mode, VALUE_BRACKETS};
use crate::banded::{BandLdl, BandMatrix};
use crate::error::SolveError;
use crate::fe::System;
use rayon::prelude::*;
use std::collections::HashMap;

/// The unit round-off of f64, 2⁻⁵³.
const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// Margin on the parts of η that are computed in floating point without an explicit error
/// term: the M-solve behind ‖r‖_{M⁻¹} (its relative error is of order w²·u/τ, below 10⁻¹²
/// here, as the LDLᵀ of a positive definite M is backward stable and τ bounds the
/// conditioning of diag(M)^{-1/2} M diag(M)^{-1/2} from below) and the sums of
/// non-negative terms (relative error at most n·u). Both are second order: a relative
/// change of order 10⁻¹² to an η that is already small.
const SAFETY: f64 = 1.0 + 1e-6;

/// γ_k = k·u / (1 − k·u): the classic bound on the relative rounding of a k-term dot product.
fn gamma(k: usize) -> f64 {
    let ku = k as f64 * UNIT_ROUNDOFF;
    ku / (1.0 - ku)
}

/// What the residual bound of one system needs, built once per solve: K and M in band form
/// (the products behind every finished mode), |K| and |M| for the rounding bound, an LDLᵀ of
/// M, and a lower bound τ on the smallest eigenvalue of D^{-1/2} M D^{-1/2}, D = diag(M).
pub struct ValueBounds {
    /// K in band form.
    pub(super) k: BandMatrix<f64>,
    /// M in band form.
    pub(super) m: BandMatrix<f64>,
    abs_k: BandMatrix<f64>,
    abs_m: BandMatrix<f64>,
    m_ldl: BandLdl<f64>,
    inv_diag_m: Vec<f64>,
    tau: f64,
    /// γ_{w+2}, w = 2b + 1 the most entries of a row of K or M.
    gamma_row: f64,
}

impl ValueBounds {
    /// Factors M (it must be positive definite) and finds τ: the largest 2⁻ʲ (j ≥ 1) for
    /// which M − 2⁻ʲ·D factors with no negative pivot, halved again as a margin for that
    /// factorisation's own rounding (relative u·growth, growth near 1 for a definite band).
    pub fn new(sys: &System) -> Result<Self, SolveError> {
        let k = BandMatrix::from_terms(sys.k.pattern(), &[(&sys.k, 1.0)]);
        let m = BandMatrix::from_terms(sys.m.pattern(), &[(&sys.m, 1.0)]);
        let n = m.dim();
        let not_definite = || {
            SolveError::new(
                "the mass matrix is not positive definite: an unknown carries no mass".to_string(),
            )
        };
        let m_ldl = BandLdl::factor(m.clone()).map_err(|_| not_definite())?;
        if m_ldl.negative_pivots() > 0 || (0..n).any(|i| m.get(i, i) <= 0.0) {
            return Err(not_definite());
        }
        let inv_diag_m: Vec<f64> = (0..n).map(|i| 1.0 / m.get(i, i)).collect();
        let mut tau = None;
        let mut shifted = m.clone();
        for j in 1..=40 {
            let t = 0.5f64.powi(j);
            for i in 0..n {
                shifted.set(i, i, m.get(i, i) * (1.0 - t));
            }
            if matches!(BandLdl::factor(shifted.clone()), Ok(f) if f.negative_pivots() == 0) {
                tau = Some(0.5 * t);
                break;
            }
        }
        let tau = tau.ok_or_else(not_definite)?;
        Ok(Self {
            abs_k: k.abs(),
            abs_m: m.abs(),
            gamma_row: gamma(2 * m.half_bandwidth().max(k.half_bandwidth()) + 3),
            k,
            m,
            m_ldl,
            inv_diag_m,
            tau,
        })
    }

    /// The residual bound of the pair (μ, x); infinite when x has no mass to round-off.
    pub fn bound(&self, mu: f64, x: &[f64]) -> ResidualBound {
        let n = x.len();
        let (mut kx, mut mx) = (vec![0.0; n], vec![0.0; n]);
        self.k.mul_vec(x, &mut kx);
        self.m.mul_vec(x, &mut mx);
        self.bound_from_products(mu, x, &kx, &mx)
    }

    /// [`bound`](Self::bound) with the products kx = fl(Kx) and mx = fl(Mx) already at hand.
    pub fn bound_from_products(&self, mu: f64, x: &[f64], kx: &[f64], mx: &[f64]) -> ResidualBound {
        let n = x.len();
        let g = self.gamma_row;
        let ax: Vec<f64> = x.iter().map(|v| v.abs()).collect();
        let (mut kabs, mut mabs) = (vec![0.0; n], vec![0.0; n]);
        self.abs_k.mul_vec(&ax, &mut kabs);
        self.abs_m.mul_vec(&ax, &mut mabs);
        // the residual as computed, r̂ = fl(fl(Kx) − μ fl(Mx))
        let r: Vec<f64> = kx.iter().zip(mx).map(|(a, b)| a - mu * b).collect();
        let mut y = r.clone();
        self.m_ldl.solve_in_place(&mut y);
        // r̂ᵀM⁻¹r̂ with the rounding of its own n-term dot product added explicitly (it
        // need not be small against the sum, as M⁻¹ has entries of both signs)
        let dot = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .fold((0.0, 0.0), |(s, t), (p, q)| (s + p * q, t + (p * q).abs()))
        };
        let (rmr, rmr_abs) = dot(&r, &y);
        let r_norm = (rmr + gamma(n) * rmr_abs).max(0.0).sqrt();
        // |r̂ − r| ≤ γ_{w+2} (|K||x| + |μ||M||x|) componentwise, and for any δ so bounded
        // δᵀM⁻¹δ ≤ δᵀD⁻¹δ / τ (M ⪰ τD): the D⁻¹ norm, not M⁻¹ against the bound vector,
        // because M⁻¹ has entries of both signs and |δ| ≤ v does not give δᵀM⁻¹δ ≤ vᵀM⁻¹v.
        // The computed |K||x| + |μ||M||x| (non-negative sums) is below the exact one by at
        // most a factor 1 − γ_{w+2}, hence the 1 + 2γ.
        let up = 1.0 + 2.0 * g;
        let rounding_vec: Vec<f64> = kabs
            .iter()
            .zip(&mabs)
            .map(|(a, b)| g * (a + mu.abs() * b) * up)
            .collect();
        let rounding_sq: f64 = rounding_vec
            .iter()
            .zip(&self.inv_diag_m)
            .map(|(v, d)| v * v * d)
            .sum();
        let rounding = (rounding_sq / self.tau).sqrt();
        // ‖x‖_M² from below: the n-term dot product xᵀ fl(Mx) errs by at most
        // γ_{n+w} |x|ᵀ|M||x|
        let xmx: f64 = x.iter().zip(mx).map(|(a, b)| a * b).sum();
        let xmx_abs: f64 = ax.iter().zip(&mabs).map(|(a, b)| a * b).sum::<f64>() * up;
        let xmx_low = xmx - gamma(n + 2 * self.m.half_bandwidth() + 1) * xmx_abs;
        if xmx_low.is_nan() || xmx_low <= 0.0 {
            return ResidualBound {
                eta: f64::INFINITY,
                offset: f64::INFINITY,
            };
        }
        let eta = SAFETY * (r_norm + rounding) / (xmx_low / SAFETY).sqrt();
        // ρ − μ = xᵀr / xᵀMx: the computed xᵀr̂ with its own rounding and r − r̂ bounded
        let (xr, xr_abs) = dot(x, &r);
        let xg: f64 = ax.iter().zip(&rounding_vec).map(|(a, v)| a * v).sum();
        let offset = SAFETY * (xr.abs() + gamma(n) * xr_abs + xg * up) / (xmx_low / SAFETY);
        let finite = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
        ResidualBound {
            eta: finite(eta),
            offset: finite(offset),
        }
    }
}

/// The residual bound of one computed pair (μ, x), in rad²/s².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResidualBound {
    /// η ≥ ‖Kx − μMx‖_{M⁻¹} / ‖x‖_M: some eigenvalue lies within η of μ.
    pub eta: f64,
    /// An upper bound on |ρ − μ|, ρ = xᵀKx / xᵀMx the exact Rayleigh quotient of x (μ is
    /// that quotient as computed).
    pub offset: f64,
}

impl ResidualBound {
    /// The bound on |λ − μ| once λ is known to be the only eigenvalue in (a, b),
    /// a < μ < b: min(η, ε) with ε from the Kato–Temple argument, quadratic in η.
    ///
    /// With y = Cᵀx/‖x‖_M (M = CCᵀ, A = C⁻¹KC⁻ᵀ), every eigenvalue λⱼ ≠ λ lies outside
    /// (α, β) ⊆ (a, b), so yᵀ(A − α)(A − β)y ≥ (λ − α)(λ − β) when λ ∈ (α, β), and the
    /// left side is ≥ 0 otherwise. Expanding about μ, yᵀ(A − α)(A − β)y =
    /// η² + (μ − α)(μ − β) + (2μ − α − β)(ρ − μ). With (α, β) = (a, μ + ε) this is negative,
    /// so λ < μ + ε, once ε > (η² + (μ − a)d)/(μ − a − d), d ≥ |ρ − μ|; and with
    /// (α, β) = (μ − ε, b), λ > μ − ε once ε > (η² + (b − μ)d)/(b − μ − d).
    pub fn isolated(&self, mu: f64, a: f64, b: f64) -> f64 {
        let (eta, d) = (self.eta, self.offset);
        let (below, above) = (mu - a, b - mu);
        if !(below > d && above > d) {
            return eta;
        }
        // (the exact denominators are μ − a + d and b − μ + d: these are the safe side)
        let up = (eta * eta + below * d) / (below - d);
        let down = (eta * eta + above * d) / (above - d);
        let eps = SAFETY * up.max(down);
        // the argument needs μ ± ε inside (a, b), so that only λ can lie in (α, β)
        if eps.is_nan() || eps >= below.min(above) {
            eta
        } else {
            eta.min(eps)
        }
    }
}

/// How the values of a solve were bracketed (over the modes returned).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ValueCheck {
    /// Modes certified by their own residual bound, their ranks by the count of the interval
    /// they lie in.
    pub by_residual: usize,
    /// Modes bracketed by inertia counts instead (clusters, band edges, loose bounds).
    pub by_count: usize,
    /// Runs of consecutive modes so counted (two factorisations per run and group for each
    /// bracket width tried).
    pub count_runs: usize,
}

/// The counting brackets of one run of modes: the width that held and the outer shifts.
#[derive(Debug, Clone, Copy)]
struct RunBrackets {
    /// Relative half-width e of [`VALUE_BRACKETS`] at which every group of the run held.
    e: f64,
    /// Shift below the run's first value: exactly (its rank − 1) eigenvalues lie below it.
    lo: f64,
    /// Shift above the run's last value: exactly its rank eigenvalues lie below it.
    hi: f64,
}

/// Brackets the values of `modes` (consecutive ranks, values ascending up to round-off) by inertia counts at the
/// tightest width of [`VALUE_BRACKETS`] that holds for all of them; `Ok(Err(message))` when
/// none does.
fn count_brackets(sys: &System, modes: &[Mode]) -> Result<Result<RunBrackets, String>, SolveError> {
    let mut last_failure = String::new();
    for e in VALUE_BRACKETS {
        // groups of consecutive modes whose brackets overlap: (first, last) indices
        let mut groups: Vec<(usize, usize)> = Vec::new();
        for i in 0..modes.len() {
            match groups.last_mut() {
                Some(g) if modes[i].lambda * (1.0 - e) <= modes[g.1].lambda * (1.0 + e) => g.1 = i,
                _ => groups.push((i, i)),
            }
        }
        type Check = Result<(Option<String>, f64, f64), SolveError>;
        let checks: Vec<Check> = groups
            .par_iter()
            .map(|&(a, b)| {
                // the group's extreme values (round-off may leave a cluster out of order)
                let values = modes[a..=b].iter().map(|m| m.lambda);
                let least = values.clone().fold(f64::INFINITY, f64::min);
                let most = values.fold(f64::NEG_INFINITY, f64::max);
                let (lo, hi) = (least * (1.0 - e), most * (1.0 + e));
                let (below_lo, s_lo) = count_below(sys, lo)?;
                let (below_hi, s_hi) = count_below(sys, hi)?;
                let inside = s_lo < least && s_hi > most;
                let (na, nb) = (modes[a].n, modes[b].n);
                let failure = (!inside || below_lo != na - 1 || below_hi != nb).then(|| {
                    format!(
                        "mode {na} at {:.9e} Hz: {below_lo} eigenvalues counted below {:.3e} of it and {below_hi} below {:.3e} above it, where {} and {nb} were expected",
                        modes[a].frequency_hz(),
                        e,
                        e,
                        na - 1
                    )
                });
                Ok((failure, s_lo, s_hi))
            })
            .collect();
        let mut outer = (f64::NAN, f64::NAN);
        let mut failure = None;
        for (i, c) in checks.into_iter().enumerate() {
            let (f, s_lo, s_hi) = c?;
            if failure.is_none() {
                failure = f;
            }
            if i == 0 {
                outer.0 = s_lo;
            }
            outer.1 = s_hi;
        }
        match failure {
            None => {
                return Ok(Ok(RunBrackets {
                    e,
                    lo: outer.0,
                    hi: outer.1,
                }))
            }
            Some(msg) => {
                if std::env::var("SPANFE_DEBUG_BRACKET").is_ok() {
                    eprintln!("bracket {e:e}: {msg}");
                }
                last_failure = msg
            }
        }
    }
    Ok(Err(last_failure))
}

/// The error of values that no bracket of [`VALUE_BRACKETS`] holds.
fn value_check_failed(last_failure: &str) -> SolveError {
    SolveError::new(format!(
        "the computed frequencies fail the inertia check of their values ({last_failure}): \
         the discretised system is too ill-conditioned for this solve to be trusted"
    ))
}

/// [`bracket_values`](super::bracket_values): every value by counts.
pub(super) fn bracket_all(sys: &System, modes: &[Mode]) -> Result<f64, SolveError> {
    if modes.is_empty() {
        return Ok(VALUE_BRACKETS[0]);
    }
    count_brackets(sys, modes)?
        .map(|r| r.e)
        .map_err(|msg| value_check_failed(&msg))
}

/// Rounds a relative bound up to the next figure 1, 2 or 5 × 10ᵏ: still an upper bound, and
/// one that a change of units (which moves η by rounding alone) leaves where it is.
fn round_up_125(x: f64) -> f64 {
    if x.is_nan() || x <= 0.0 || x.is_infinite() {
        return x;
    }
    // the figures parsed from their decimal form, so that they print as written
    let k0 = x.log10().floor() as i32 - 1;
    (k0..k0 + 3)
        .flat_map(|k| [1, 2, 5].map(|m| format!("{m}e{k}").parse::<f64>().unwrap_or(f64::NAN)))
        .find(|&v| v >= x)
        .unwrap_or(x)
}

/// Certifies the values and ranks of `modes`, the N modes counted in the band of
/// `interval` (ranks below_lo + 1 … below_hi in order), given a residual bound η per mode
/// (`bounds`, from [`ValueBounds::bound`] on the mode's own vector). Modes with disjoint
/// intervals [μ − η, μ + η] inside a counted interval are certified by the pigeonhole
/// argument of the module docs; every other run of modes is bracketed by counts. Returns the
/// largest relative half-width (in λ) over the first `keep` modes, rounded up to a figure
/// 1, 2 or 5 × 10ᵏ, and how the values were bracketed.
///
/// A value that is not within η of an eigenvalue cannot produce a small η with its own
/// vector; one passed with someone else's bound can, so `bounds` must come from the modes
/// themselves. A value that fails both arguments fails the solve.
pub fn certify_values(
    sys: &System,
    modes: &[Mode],
    bounds: &[ResidualBound],
    interval: &Certificate,
    keep: usize,
) -> Result<(f64, ValueCheck), SolveError> {
    let n = modes.len();
    let keep = keep.min(n);
    if n != interval.expected() || bounds.len() != n {
        return Err(SolveError::count_mismatch(
            interval.expected(),
            n,
            format!(
                "{n} values to certify where the inertia count says {}",
                interval.expected()
            ),
        ));
    }
    // ranks consecutive; the values may be out of order by round-off inside a cluster
    // (Rayleigh quotients of nearly repeated modes), and such a pair is counted below, as
    // two intervals out of order overlap
    if !modes
        .iter()
        .enumerate()
        .all(|(i, m)| m.n == interval.below_lo + i + 1)
    {
        return Err(SolveError::new(
            "the computed modes do not carry the consecutive ranks of the count".to_string(),
        ));
    }
    let lo_edge = |i: usize| modes[i].lambda - bounds[i].eta;
    let hi_edge = |i: usize| modes[i].lambda + bounds[i].eta;
    let tightest = VALUE_BRACKETS[0];
    let own: Vec<bool> = (0..n)
        .map(|i| {
            bounds[i].eta.is_finite()
                && lo_edge(i) > interval.sigma_lo
                && hi_edge(i) < interval.sigma_hi
        })
        .collect();
    // a residual interval that overlaps its neighbour's proves one eigenvalue for the two
    let mut good: Vec<bool> = (0..n)
        .map(|i| {
            own[i]
                && !(i > 0 && own[i - 1] && hi_edge(i - 1) >= lo_edge(i))
                && !(i + 1 < n && own[i + 1] && hi_edge(i) >= lo_edge(i + 1))
        })
        .collect();
    let mut counted: HashMap<(usize, usize), RunBrackets> = HashMap::new();
    loop {
        // maximal runs of modes that are not certified by their residual alone
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for i in (0..n).filter(|&i| !good[i]) {
            match runs.last_mut() {
                Some(r) if r.1 + 1 == i => r.1 = i,
                _ => runs.push((i, i)),
            }
        }
        let fresh: Vec<(usize, usize)> = runs
            .iter()
            .copied()
            .filter(|r| !counted.contains_key(r))
            .collect();
        let results: Vec<_> = fresh
            .par_iter()
            .map(|&(a, b)| count_brackets(sys, &modes[a..=b]))
            .collect();
        for (r, res) in fresh.iter().zip(results) {
            let brackets = res?.map_err(|msg| value_check_failed(&msg))?;
            counted.insert(*r, brackets);
        }
        // the counted brackets are the edges of the intervals the neighbouring
        // residual-certified modes are counted in: those must lie strictly inside them
        let mut demoted = false;
        for r in &runs {
            let c = counted[r];
            if r.0 > 0 && good[r.0 - 1] && hi_edge(r.0 - 1) >= c.lo {
                good[r.0 - 1] = false;
                demoted = true;
            }
            if r.1 + 1 < n && good[r.1 + 1] && c.hi >= lo_edge(r.1 + 1) {
                good[r.1 + 1] = false;
                demoted = true;
            }
        }
        if demoted {
            continue;
        }
        // every mode left is now the only eigenvalue between its neighbours' intervals (or
        // the counted edges): its value is bounded to second order in η, or it is counted
        let run_ending: HashMap<usize, RunBrackets> =
            runs.iter().map(|r| (r.1, counted[r])).collect();
        let run_starting: HashMap<usize, RunBrackets> =
            runs.iter().map(|r| (r.0, counted[r])).collect();
        let edge_below = |i: usize| match i.checked_sub(1) {
            None => interval.sigma_lo,
            Some(j) if good[j] => hi_edge(j),
            Some(j) => run_ending[&j].hi,
        };
        let edge_above = |i: usize| match i + 1 {
            j if j == n => interval.sigma_hi,
            j if good[j] => lo_edge(j),
            j => run_starting[&j].lo,
        };
        let tight: Vec<f64> = (0..n)
            .map(|i| {
                if good[i] {
                    bounds[i].isolated(modes[i].lambda, edge_below(i), edge_above(i))
                } else {
                    f64::NAN
                }
            })
            .collect();
        for i in 0..n {
            if good[i] && (tight[i].is_nan() || tight[i] > tightest * modes[i].lambda) {
                good[i] = false;
                demoted = true;
            }
        }
        if demoted {
            continue;
        }
        // nothing returned: the tightest bracket holds vacuously, as it always has
        let mut worst = if keep == 0 { VALUE_BRACKETS[0] } else { 0.0f64 };
        let mut check = ValueCheck::default();
        for i in (0..keep).filter(|&i| good[i]) {
            worst = worst.max(tight[i] / modes[i].lambda);
            check.by_residual += 1;
        }
        for r in runs.iter().filter(|r| r.0 < keep) {
            worst = worst.max(counted[r].e);
            check.by_count += r.1.min(keep - 1) + 1 - r.0;
            check.count_runs += 1;
        }
        return Ok((round_up_125(worst), check));
    }
}
