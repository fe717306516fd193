//! The prestressed generalized eigenproblem K φ = ω² M φ: the lowest N modes, or every mode
//! in a frequency band, none missed.
//!
//! *Counting.* For any shift σ, the number of negative pivots of an LDLᵀ of K − σM is the
//! number of eigenvalues below σ (Sylvester's law of inertia), so the count of modes in a
//! band [f_lo, f_hi) is known exactly before any eigenvector is computed, and so is each
//! mode's rank n in the whole spectrum. Every solve is checked against that count; a solver
//! that returns fewer fails loudly.
//!
//! *Values.* Every returned value is then certified, not only counted ([`certify`]): its
//! residual ‖Kφ − λMφ‖ in the M⁻¹ norm, with a rigorous bound on its own rounding, puts an
//! eigenvalue within η of λ; the N values of the counted band whose intervals are disjoint
//! hold one eigenvalue each, of the rank they were given, and the Kato–Temple argument then
//! tightens each to second order in η. Values the argument does not settle (clusters, values
//! at the band's edges, bounds looser than 10⁻⁷) are bracketed by two more inertia counts per
//! group ([`bracket_values`]); [`Certificate::value_bracket`] is the widest result.
//!
//! *Slicing.* A band is cut into slices of about [`Settings::modes_per_slice`] modes
//! (counted at every cut), and each slice is solved by shift-invert Lanczos about its own
//! centre ([`lanczos`]), in parallel with rayon. Small slices keep the cost of full
//! reorthogonalisation, which grows with the square of the basis size, low.
//!
//! *Streaming.* [`solve_with`] hands every finished mode to the caller's reduction inside the
//! slice that found it; with [`Settings::keep_vectors`] off the vector is dropped there, so a
//! band of thousands of modes holds one slice's Lanczos basis per thread, not every
//! eigenvector (each mode's residual bound is taken in its slice, so the value certificate
//! needs only the eigenvalues and bounds afterwards).
//!
//! *Units.* Every tolerance of the solve is relative (to λ, to a row of the factor, to the
//! Ritz value) and the Lanczos start vectors are weighted by 1/√Mᵢᵢ, so a change of the
//! units of mass, length or time changes the answer by rounding alone.
//!
//! *Dense path.* Systems of at most [`Settings::dense_limit`] unknowns are solved whole by
//! a dense symmetric eigensolver ([`dense`]), which is also the cross-check of the sparse
//! path in the tests, when the request holds at least a quarter of them (or the system has
//! at most [`DENSE_ALWAYS`] unknowns): for a few modes of a hundred unknowns (a short span
//! on the quintic element) the sliced Lanczos solve is several times cheaper than the dense
//! n³ decomposition.

pub mod certify;
pub mod dense;
pub mod lanczos;
pub mod tridiag;

use crate::banded::{BandLdl, BandMatrix};
use crate::error::SolveError;
use crate::fe::System;
pub use certify::{certify_values, ResidualBound, ValueBounds, ValueCheck};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Which modes to compute.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Request {
    /// The lowest `count` modes.
    Lowest(usize),
    /// Every mode with frequency in [lo, hi] (Hz).
    Band {
        /// Lower edge (Hz).
        lo_hz: f64,
        /// Upper edge (Hz).
        hi_hz: f64,
    },
}

/// Which eigensolver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dense up to [`Settings::dense_limit`] unknowns when the request holds at least a
    /// quarter of them (always up to [`DENSE_ALWAYS`]), sliced Lanczos otherwise.
    Auto,
    /// Dense generalized eigen-decomposition of the whole system.
    Dense,
    /// Shift-invert Lanczos on the banded factorisation, slice by slice.
    Lanczos,
}

impl Method {
    /// Name used in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::Dense => "dense",
            Method::Lanczos => "lanczos",
        }
    }
}

/// Systems of at most this many unknowns are solved densely under [`Method::Auto`]
/// whatever the request.
pub const DENSE_ALWAYS: usize = 40;

/// Eigen-solve settings with documented defaults.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// Solver choice (default [`Method::Auto`]).
    pub method: Method,
    /// Largest system solved densely under [`Method::Auto`] (default 120 unknowns).
    pub dense_limit: usize,
    /// Target number of modes per Lanczos slice (default 10).
    pub modes_per_slice: usize,
    /// Lanczos convergence and restarts.
    pub lanczos: lanczos::LanczosSettings,
    /// Keep every mode's eigenvector to the end (default `true`). With `false` each slice
    /// reduces its modes ([`solve_with`]) and drops the vectors, so memory stays
    /// O(unknowns × modes per slice × threads) however many modes the band holds, and
    /// [`Mode::vector`] comes back empty.
    pub keep_vectors: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            method: Method::Auto,
            dense_limit: 120,
            modes_per_slice: 10,
            lanczos: lanczos::LanczosSettings::default(),
            keep_vectors: true,
        }
    }
}

/// One computed mode.
#[derive(Debug, Clone)]
pub struct Mode {
    /// Rank in the whole spectrum (1 = lowest).
    pub n: usize,
    /// λ = ω² (rad²/s²).
    pub lambda: f64,
    /// Eigenvector over the system's unknowns, φᵀMφ = 1, first loop positive; empty when
    /// the solve ran with [`Settings::keep_vectors`] off.
    pub vector: Vec<f64>,
    /// Normwise backward error ‖Kφ − λMφ‖∞ / ((‖K‖∞ + |λ|‖M‖∞)‖φ‖∞): round-off level
    /// for a converged pair.
    pub residual: f64,
    /// Share of the mode's kinetic energy in axial motion on a sagged system
    /// ([`System::axial_energy_fraction`]); `None` on a taut one.
    pub axial_energy_fraction: Option<f64>,
}

impl Mode {
    /// Circular frequency ω (rad/s).
    pub fn omega(&self) -> f64 {
        self.lambda.max(0.0).sqrt()
    }
    /// Frequency f = ω/2π (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.omega() / (2.0 * PI)
    }
}

/// The inertia count behind a result: how many eigenvalues lie below each end, and how
/// tightly every returned value is bracketed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Certificate {
    /// Relative half-width e (in λ) of the value brackets, an upper bound over the returned
    /// modes: the eigenvalue of rank n lies within e·λ of the value λ returned as mode n.
    /// For most modes this is proved by the mode's own residual bound and the count of the
    /// interval it lies in ([`certify_values`]); for the rest by counts: the inertia of
    /// K − σM counts exactly n − 1 eigenvalues below λ(1 − e) and n below λ(1 + e) (a group
    /// of values closer than that is bracketed together). `None` before the check has run.
    pub value_bracket: Option<f64>,
    /// How many modes were bracketed which way; `None` before the check has run.
    pub value_check: Option<ValueCheck>,
    /// Shift actually used at the lower end (rad²/s²), after any nudge off an eigenvalue.
    pub sigma_lo: f64,
    /// Shift actually used at the upper end (rad²/s²).
    pub sigma_hi: f64,
    /// Eigenvalues below `sigma_lo`.
    pub below_lo: usize,
    /// Eigenvalues below `sigma_hi`.
    pub below_hi: usize,
}

impl Certificate {
    /// Number of modes the count says lie in [sigma_lo, sigma_hi).
    pub fn expected(&self) -> usize {
        self.below_hi - self.below_lo
    }
}

/// The result of an eigen-solve.
#[derive(Debug, Clone)]
pub struct Spectrum {
    /// Modes, ascending in frequency.
    pub modes: Vec<Mode>,
    /// The solver that ran.
    pub method: Method,
    /// Number of Lanczos slices (0 on the dense path).
    pub slices: usize,
    /// The count the modes were checked against.
    pub certificate: Certificate,
}

/// Shift a frequency (Hz) to λ = ω².
pub fn lambda_of_hz(f_hz: f64) -> f64 {
    (2.0 * PI * f_hz).powi(2)
}

/// Largest element growth of an LDLᵀ of K − σM accepted as it is: the factorisation's
/// backward error is then below about 1e-8 relative, far inside any eigenvalue gap the
/// count must resolve. (On the shipped models the worst seen over 20 000 shifts is 3e4.)
pub const GROWTH_LIMIT: f64 = 1e7;

/// Factors K − σM, moving σ when it sits on an eigenvalue to working precision (a pivot
/// breakdown: by parts in 10¹⁰) or when the factorisation met a small pivot that let its
/// elements grow past [`GROWTH_LIMIT`] (by parts in 10⁷). Returns the factor and the σ used.
pub fn factor_shifted(sys: &System, sigma: f64) -> Result<(BandLdl<f64>, f64), SolveError> {
    let pattern = sys.k.pattern();
    let mut s = sigma;
    let mut last_breakdown = None;
    for attempt in 0..8 {
        // formed afresh at each σ tried (the factor takes the band's storage over)
        let band = BandMatrix::from_terms(pattern, &[(&sys.k, 1.0), (&sys.m, -s)]);
        let relative = match BandLdl::factor(band) {
            Ok(f) if f.growth() <= GROWTH_LIMIT => return Ok((f, s)),
            Ok(_) => 1e-7,
            Err(b) => {
                last_breakdown = Some(b);
                1e-10
            }
        };
        let step = relative * (attempt as f64 + 1.0) * sigma.abs().max(1e-300);
        s = if attempt % 2 == 0 {
            sigma + step
        } else {
            sigma - step
        };
    }
    let reason = format!(
        "K − σM is singular or unstably factored at σ = {sigma:.6e} rad²/s² and at every nudge tried: the stiffness is degenerate"
    );
    Err(match last_breakdown {
        Some(b) => SolveError::breakdown(b, reason),
        None => SolveError::new(reason),
    })
}

/// Number of eigenvalues of (K, M) below σ (Sylvester's law of inertia), and the σ used.
pub fn count_below(sys: &System, sigma: f64) -> Result<(usize, f64), SolveError> {
    if sigma <= 0.0 {
        // K is positive definite: nothing lies below a non-positive shift
        return Ok((0, sigma));
    }
    let (f, s) = factor_shifted(sys, sigma)?;
    Ok((f.negative_pivots(), s))
}

/// Solves for the requested modes.
pub fn solve(sys: &System, request: Request, settings: &Settings) -> Result<Spectrum, SolveError> {
    solve_with(sys, request, settings, |_| ()).map(|(spectrum, _)| spectrum)
}

/// Solves for the requested modes and reduces each finished mode (sign fixed, Rayleigh
/// quotient and backward error computed) with `reduce` inside the slice that found it,
/// so that with [`Settings::keep_vectors`] off no eigenvector outlives its slice. Returns
/// the spectrum and one reduction per mode, in the same order.
pub fn solve_with<R, F>(
    sys: &System,
    request: Request,
    settings: &Settings,
    reduce: F,
) -> Result<(Spectrum, Vec<R>), SolveError>
where
    R: Send,
    F: Fn(&Mode) -> R + Sync,
{
    let n = sys.len();
    let (sigma_lo, sigma_hi) = match request {
        Request::Band { lo_hz, hi_hz } => (lambda_of_hz(lo_hz), lambda_of_hz(hi_hz)),
        Request::Lowest(count) => (0.0, shift_above_lowest(sys, count)?),
    };
    let (below_lo, s_lo) = count_below(sys, sigma_lo)?;
    let (below_hi, s_hi) = count_below(sys, sigma_hi)?;
    let wanted = below_hi.saturating_sub(below_lo);
    let method = match settings.method {
        Method::Auto if n <= DENSE_ALWAYS => Method::Dense,
        Method::Auto if n <= settings.dense_limit && 4 * wanted >= n => Method::Dense,
        Method::Auto => Method::Lanczos,
        m => m,
    };
    let mut certificate = Certificate {
        value_bracket: None,
        value_check: None,
        sigma_lo: s_lo,
        sigma_hi: s_hi,
        below_lo,
        below_hi,
    };
    // K and M in band form once (the Lanczos steps and the residuals multiply by them),
    // and M factored once for every mode's residual bound
    let finisher = Finisher {
        sys,
        bounds: ValueBounds::new(sys)?,
        norms: (sys.k.norm_inf(), sys.m.norm_inf()),
        keep_vectors: settings.keep_vectors,
        reduce: &reduce,
    };
    let (results, slices) = match method {
        Method::Dense => {
            let modes = dense_modes(sys, &certificate)?;
            (modes.into_par_iter().map(|m| finisher.run(m)).collect(), 0)
        }
        _ => sliced_modes(sys, &finisher, &certificate, settings)?,
    };
    let results: Vec<Finished<R>> = results;
    if results.len() != certificate.expected() {
        return Err(SolveError::count_mismatch(
            certificate.expected(),
            results.len(),
            format!(
                "{} returned {} modes where the inertia count says {}",
                method.as_str(),
                results.len(),
                certificate.expected()
            ),
        ));
    }
    let mut modes = Vec::with_capacity(results.len());
    let mut bounds = Vec::with_capacity(results.len());
    let mut reduced = Vec::with_capacity(results.len());
    for (m, eta, r) in results {
        modes.push(m);
        bounds.push(eta);
        reduced.push(r);
    }
    // every counted mode takes part in the certificate (the pigeonhole needs them all), the
    // lowest `count` of them are returned
    let keep = match request {
        Request::Lowest(count) => count.min(modes.len()),
        Request::Band { .. } => modes.len(),
    };
    let (bracket, check) = certify_values(sys, &modes, &bounds, &certificate, keep)?;
    modes.truncate(keep);
    reduced.truncate(keep);
    certificate.value_bracket = Some(bracket);
    certificate.value_check = Some(check);
    Ok((
        Spectrum {
            modes,
            method,
            slices,
            certificate,
        },
        reduced,
    ))
}

/// Relative half-widths (in λ = ω²) tried for the value brackets by counts
/// ([`bracket_values`], and the fallback of [`certify_values`], which takes a residual bound
/// only if it is at least as tight as the first), tightest first. The count itself resolves λ only to about ε‖K‖/(λ‖M‖) relative, ε the
/// round-off unit (2.5e-8 for mode 1 of the final bench on its default mesh, as the Hermite
/// stiffness grows as h⁻³), so 10⁻⁷ is the tightest worth trying; a count also moves its
/// shift by parts in 10⁷ off a near-singular pivot ([`factor_shifted`]), and a bracket that
/// such a move crosses is retried wider.
/// On long spans with fine meshes the lowest modes (λ tiny beside ‖K‖ ∝ EI/h³) resolve only
/// to 10⁻⁴ or 10⁻³: the bracket printed says so, and catches every value wrong by more.
pub const VALUE_BRACKETS: [f64; 5] = [1e-7, 1e-6, 1e-5, 1e-4, 1e-3];

/// Brackets every value of `modes` (ascending, with consecutive ranks) by inertia counts alone
/// (two factorisations per group and width tried; a solve uses [`certify_values`], which
/// needs them only where a residual bound does not settle the value) and returns
/// the tightest relative half-width of [`VALUE_BRACKETS`] at which all of them hold: exactly
/// n − 1 eigenvalues below λ(1 − e) and n below λ(1 + e), values within each other's
/// brackets taken as one group. This checks the values themselves, not only how many there
/// are: a value that round-off has moved off its eigenvalue, or a mode returned in place of
/// another, fails it, and the solve fails rather than print it as certified.
pub fn bracket_values(sys: &System, modes: &[Mode]) -> Result<f64, SolveError> {
    certify::bracket_all(sys, modes)
}

/// A shift σ with at least `count` eigenvalues below it (and not many more).
fn shift_above_lowest(sys: &System, count: usize) -> Result<f64, SolveError> {
    if count == 0 {
        return Ok(0.0);
    }
    if count > sys.len() {
        return Err(SolveError::count_mismatch(
            count,
            sys.len(),
            format!(
                "asked for {count} modes but the discretised system has only {} unknowns",
                sys.len()
            ),
        ));
    }
    // bracket: count_below(lo) < count ≤ count_below(hi), searching outwards from the
    // guess with ratios that square at each step (16, 256, 65 536, …), so that a guess off
    // by hundreds of orders of magnitude costs only a handful of factorisations
    let mut hi = rayleigh_guess(sys, count);
    let mut below = count_below(sys, hi)?.0;
    let mut lo = 0.0;
    let mut ratio = 16.0f64;
    let mut tries = 0;
    if below < count {
        while below < count {
            lo = hi;
            hi = (hi * ratio).min(f64::MAX / 4.0);
            ratio = (ratio * ratio).min(1e100);
            below = count_below(sys, hi)?.0;
            tries += 1;
            if tries > 60 {
                return Err(SolveError::no_convergence(
                    "could not bracket the requested modes",
                ));
            }
        }
    } else {
        loop {
            let down = (hi / ratio).max(f64::MIN_POSITIVE);
            if down >= hi {
                break;
            }
            let c = count_below(sys, down)?.0;
            if c < count {
                lo = down;
                break;
            }
            hi = down;
            below = c;
            ratio = (ratio * ratio).min(1e100);
            tries += 1;
            if tries > 60 {
                break;
            }
        }
    }
    // trim: bisect (geometrically while the bracket spans more than a factor 4) while the
    // count stays ≥ count, until it holds at most a few more than asked
    let slack = (count / 5).max(2);
    for _ in 0..60 {
        if below <= count + slack {
            break;
        }
        let mid = if lo > 0.0 && hi > 4.0 * lo {
            (lo * hi).sqrt()
        } else {
            0.5 * (lo + hi)
        };
        let c = count_below(sys, mid)?.0;
        if c >= count {
            hi = mid;
            below = c;
        } else {
            lo = mid;
        }
    }
    if below > 4 * count + 100 {
        return Err(SolveError::no_convergence(format!(
            "could not isolate the lowest {count} modes: {below} eigenvalues lie below {hi:.3e} rad²/s², \
             the lowest shift the search reached (the model's scales are beyond what the solver handles)"
        )));
    }
    Ok(hi)
}

/// A first guess of λ just above mode `count`: the bare span's string/beam estimate from the
/// system's own stiffness-to-mass ratio along the conductor.
fn rayleigh_guess(sys: &System, count: usize) -> f64 {
    // mean diagonal ratio is a crude but scale-correct estimate of the top of the
    // spectrum; the lowest modes sit near (count/dofs)² of it for a chain
    let n = sys.len() as f64;
    let ratio: f64 = (0..sys.len())
        .map(|i| sys.k.get(i, i) / sys.m.get(i, i).max(f64::MIN_POSITIVE))
        .sum::<f64>()
        / n;
    let frac = ((count as f64 + 1.0) / n).min(1.0);
    (ratio * frac * frac * 0.5).max(f64::MIN_POSITIVE)
}

fn dense_modes(sys: &System, cert: &Certificate) -> Result<Vec<Mode>, SolveError> {
    let pairs = dense::all_eigenpairs(&sys.k, &sys.m)?;
    // the ranks come from the inertia count; the dense spectrum must agree with it
    let below = |s: f64| pairs.iter().filter(|p| p.0 < s).count();
    if below(cert.sigma_lo) != cert.below_lo || below(cert.sigma_hi) != cert.below_hi {
        return Err(SolveError::count_mismatch(cert.below_hi - cert.below_lo, below(cert.sigma_hi) - below(cert.sigma_lo), format!(
            "dense spectrum disagrees with the inertia count: {} / {} below the band edges, count says {} / {}",
            below(cert.sigma_lo),
            below(cert.sigma_hi),
            cert.below_lo,
            cert.below_hi
        )));
    }
    Ok(pairs
        .into_iter()
        .enumerate()
        .skip(cert.below_lo)
        .take(cert.expected())
        .map(|(i, (lambda, vector))| Mode {
            n: i + 1,
            lambda,
            vector,
            residual: 0.0,
            axial_energy_fraction: None,
        })
        .collect())
}

/// A finished mode with its residual bound and the caller's reduction.
type Finished<R> = (Mode, ResidualBound, R);

/// A slice [a, b) of λ with the count of eigenvalues below each edge.
#[derive(Debug, Clone, Copy)]
struct Slice {
    a: f64,
    b: f64,
    below_a: usize,
    below_b: usize,
}

fn sliced_modes<R: Send, F: Fn(&Mode) -> R + Sync>(
    sys: &System,
    finisher: &Finisher<'_, F>,
    cert: &Certificate,
    settings: &Settings,
) -> Result<(Vec<Finished<R>>, usize), SolveError> {
    let total = cert.expected();
    if total == 0 {
        return Ok((Vec::new(), 0));
    }
    let per = settings.modes_per_slice.max(1);
    // cut uniformly in frequency (a taut span's modes are nearly evenly spaced there) into
    // slices of at most `per` modes, except that a request of up to 1.5 slices' worth (the
    // lowest 12 with their two spares) is one Lanczos run rather than a full slice and a
    // nearly empty one that repeats the factorisation and the first steps (its modes far
    // from the one shift have looser first-order residual bounds: ±5e-10 instead of ±3e-11
    // on the final bench's lowest 12, the second-order brackets the values are held to)
    let pieces = if 2 * total <= 3 * per {
        1
    } else {
        total.div_ceil(per)
    };
    let (f_lo, f_hi) = (cert.sigma_lo.max(0.0).sqrt(), cert.sigma_hi.sqrt());
    let interior: Vec<f64> = (1..pieces)
        .map(|i| (f_lo + (f_hi - f_lo) * i as f64 / pieces as f64).powi(2))
        .collect();
    let counts: Vec<(usize, f64)> = interior
        .par_iter()
        .map(|&s| count_below(sys, s))
        .collect::<Result<_, _>>()?;
    let mut edges: Vec<(f64, usize)> = vec![(cert.sigma_lo, cert.below_lo)];
    edges.extend(counts.iter().map(|&(c, s)| (s, c)));
    edges.push((cert.sigma_hi, cert.below_hi));
    // split any slice that came out much fuller than planned
    let mut slices: Vec<Slice> = Vec::new();
    let mut stack: Vec<Slice> = edges
        .windows(2)
        .rev()
        .map(|w| Slice {
            a: w[0].0,
            b: w[1].0,
            below_a: w[0].1,
            below_b: w[1].1,
        })
        .collect();
    while let Some(s) = stack.pop() {
        let count = s.below_b - s.below_a;
        if count == 0 {
            continue;
        }
        if count > 2 * per && s.b - s.a > 1e-9 * s.b {
            let mid = 0.25 * (s.a.sqrt() + s.b.sqrt()).powi(2);
            let (c, m) = count_below(sys, mid)?;
            stack.push(Slice {
                a: m,
                b: s.b,
                below_a: c,
                below_b: s.below_b,
            });
            stack.push(Slice {
                a: s.a,
                b: m,
                below_a: s.below_a,
                below_b: c,
            });
        } else {
            slices.push(s);
        }
    }
    // each slice finishes and reduces its own modes, so (with keep_vectors off) its
    // vectors are dropped before the next slice on the thread starts
    let bar = crate::progress::start("band solve", "slices", slices.len());
    let results: Vec<Vec<Finished<R>>> = slices
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            let modes = solve_slice(sys, &finisher.bounds.m, s, settings, i as u64)
                .map(|modes| modes.into_iter().map(|m| finisher.run(m)).collect());
            bar.inc(1);
            modes
        })
        .collect::<Result<_, _>>()?;
    Ok((results.into_iter().flatten().collect(), slices.len()))
}

fn solve_slice(
    sys: &System,
    mass: &BandMatrix<f64>,
    s: &Slice,
    settings: &Settings,
    index: u64,
) -> Result<Vec<Mode>, SolveError> {
    let expected = s.below_b - s.below_a;
    let center = 0.5 * (s.a + s.b);
    let (f, sigma) = factor_shifted(sys, center)?;
    let mut ls = settings.lanczos;
    ls.seed = ls
        .seed
        .wrapping_add(index.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let pairs = lanczos::slice(mass, &f, sigma, (s.a, s.b), expected, &ls)?;
    Ok(pairs
        .into_iter()
        .enumerate()
        .map(|(i, p)| Mode {
            n: s.below_a + i + 1,
            lambda: p.lambda,
            vector: p.vector,
            residual: 0.0,
            axial_energy_fraction: None,
        })
        .collect())
}

/// What turns a raw eigenpair into a finished mode, its residual bound and its reduction:
/// K and M in band form with what the bound needs ([`ValueBounds`]), their norms
/// (‖K‖∞, ‖M‖∞) and the caller's `reduce`.
struct Finisher<'a, F> {
    sys: &'a System,
    bounds: ValueBounds,
    norms: (f64, f64),
    keep_vectors: bool,
    reduce: &'a F,
}

impl<F> Finisher<'_, F> {
    /// Finishes `mode` ([`finish_mode`]), reduces it, and drops its vector unless kept;
    /// returns it with its residual bound.
    fn run<R>(&self, mut mode: Mode) -> Finished<R>
    where
        F: Fn(&Mode) -> R,
    {
        let mut eta = finish_mode(self.sys, &self.bounds, self.norms, &mut mode);
        if mode.residual > REFINE_RESIDUAL {
            if let Some(mut better) = refined(self.sys, &self.bounds.m, &mode) {
                let better_eta = finish_mode(self.sys, &self.bounds, self.norms, &mut better);
                if better.residual < mode.residual {
                    (mode, eta) = (better, better_eta);
                }
            }
        }
        let reduced = (self.reduce)(&mode);
        if !self.keep_vectors {
            mode.vector = Vec::new();
        }
        (mode, eta, reduced)
    }
}

/// Backward error ([`Mode::residual`]) above which a finished mode is refined by inverse
/// iteration at its own Rayleigh quotient, from a factorisation of its own. Converged pairs
/// sit at 10⁻¹⁶ to 6·10⁻¹¹ on the shipped models (the Drake bands' worst 4·10⁻¹², the final
/// bench with the robot's 5.5·10⁻¹¹). A pair far above that came out of a slice whose
/// factorisation of K − σM met a small pivot: even an element growth of a few hundred, far
/// below [`GROWTH_LIMIT`], perturbs the operator by a few hundred ε‖K‖, and where ‖K‖ is
/// 10⁷ times λ‖M‖ (the lowest modes of a fine mesh on an axially stiff span) the Ritz values
/// feel that at parts in 10⁶ and the Rayleigh quotients at parts in 10⁸. Seen on a sagged
/// 55 m span on the cubic frame element: growth 220, mode 1's Ritz value 1.7e-6 off, its
/// value 9.5e-9 off where its discretisation error is 5.6e-10, residual 1.05e-8.
pub const REFINE_RESIDUAL: f64 = 1e-10;

/// Two steps of inverse iteration on `mode` at a shift one part in 10⁹ above its Rayleigh
/// quotient, from a factorisation of its own (the slice's shift may be far from it); the
/// vector M-normalised, λ and the residual left for [`finish_mode`]. `None` when that
/// factorisation fails, or when the result is not the same mode (its M-cosine with the
/// vector it started from below [`REFINED_COSINE`]: inside a cluster of modes closer than
/// the shift's offset the iteration could turn it towards another one). The mode then
/// stays as it was, its bound as rigorous as ever.
fn refined(sys: &System, m: &BandMatrix<f64>, mode: &Mode) -> Option<Mode> {
    let (f, _) = factor_shifted(sys, mode.lambda * (1.0 + 1e-9)).ok()?;
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
    let n = mode.vector.len();
    let mut x = mode.vector.clone();
    let mut mx = vec![0.0; n];
    m.mul_vec(&x, &mut mx);
    let m_start = mx.clone();
    for _ in 0..2 {
        // x ← (K − μM)⁻¹ M x, M-normalised, with mx = M x kept alongside
        f.solve_in_place(&mut mx);
        std::mem::swap(&mut x, &mut mx);
        m.mul_vec(&x, &mut mx);
        let norm = dot(&x, &mx).sqrt();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        x.iter_mut().for_each(|v| *v /= norm);
        mx.iter_mut().for_each(|v| *v /= norm);
    }
    let cosine = dot(&x, &m_start) / dot(&mode.vector, &m_start).sqrt();
    // (a NaN cosine is no match either)
    (cosine.abs() >= REFINED_COSINE).then_some(Mode { vector: x, ..*mode })
}

/// Least M-cosine between a refined mode and the vector it was refined from for the
/// refinement to count as the same mode (see [`REFINE_RESIDUAL`]): removing the pollution a
/// poor factorisation left turns a vector by far less (on the case that found it, 1 − cosine
/// was 10⁻¹⁴ to 10⁻¹³), turning it towards a neighbour in a cluster by far more.
pub const REFINED_COSINE: f64 = 0.999;

/// Applies the sign convention (first loop from the left positive), replaces λ by the
/// Rayleigh quotient in cancellation-free form ([`System::stiffness_energy`] over φᵀMφ),
/// which is accurate to round-off even where K's entries dwarf the mode's energy, and
/// computes the backward error; `norms` = (‖K‖∞, ‖M‖∞). Returns the residual bound of the
/// finished pair ([`ValueBounds::bound`]).
fn finish_mode(
    sys: &System,
    bounds: &ValueBounds,
    norms: (f64, f64),
    mode: &mut Mode,
) -> ResidualBound {
    let (k, m) = (&bounds.k, &bounds.m);
    let v = &mut mode.vector;
    let wmax = sys
        .dofs
        .w
        .iter()
        .flatten()
        .map(|&d| v[d].abs())
        .fold(0.0, f64::max);
    let first = sys
        .dofs
        .w
        .iter()
        .flatten()
        .map(|&d| v[d])
        .find(|x| x.abs() > 1e-3 * wmax)
        .or_else(|| v.iter().copied().find(|x| *x != 0.0))
        .unwrap_or(1.0);
    if first < 0.0 {
        v.iter_mut().for_each(|x| *x = -*x);
    }
    let n = v.len();
    let mut kv = vec![0.0; n];
    let mut mv = vec![0.0; n];
    k.mul_vec(v, &mut kv);
    m.mul_vec(v, &mut mv);
    let vmv: f64 = v.iter().zip(&mv).map(|(a, b)| a * b).sum();
    mode.lambda = sys.stiffness_energy(v) / vmv;
    let inf = |x: &[f64]| x.iter().fold(0.0f64, |m, a| m.max(a.abs()));
    let rnorm = inf(&kv
        .iter()
        .zip(&mv)
        .map(|(k, m)| k - mode.lambda * m)
        .collect::<Vec<_>>());
    let scale = (norms.0 + mode.lambda.abs() * norms.1) * inf(v);
    mode.residual = if scale > 0.0 { rnorm / scale } else { 0.0 };
    mode.axial_energy_fraction = sys.axial_energy_fraction_from(v, &mv);
    bounds.bound_from_products(mode.lambda, v, &kv, &mv)
}
