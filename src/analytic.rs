//! Closed-form frequencies of the uniform span, for checks and for the modal table.
//!
//! The conductor obeys EI w'''' − T w'' + m ẅ = 0. For a pinned–pinned span the modes are
//! sin(nπx/L) and
//!
//! ```text
//! f_n = n/(2L) · √( T/m + (nπ/L)² EI/m )     (tensioned beam)
//! f_n = n/(2L) · √( T/m )                     (string, EI = 0)
//! ```
//!
//! For a clamped–clamped span the modes mix cosh, sinh, cos and sin; with
//! α² − β² = T/EI and α²β² = mω²/EI the frequency equation is
//!
//! ```text
//! 2αβ (1 − cosh αL · cos βL) + (α² − β²) sinh αL · sin βL = 0,
//! ```
//!
//! divided here by cosh αL so that it stays finite for the large αL of a real line, and
//! solved for β with one root in each interval (nπ/L, (n+1)π/L).

use std::f64::consts::PI;

/// String frequency of mode `n` (Hz): n/(2L)·√(T/m). Independent of the end conditions.
pub fn string_frequency_hz(n: usize, length_m: f64, tension_n: f64, mass_per_length: f64) -> f64 {
    n as f64 / (2.0 * length_m) * (tension_n / mass_per_length).sqrt()
}

/// Pinned–pinned tensioned-beam frequency of mode `n` (Hz).
pub fn pinned_beam_frequency_hz(
    n: usize,
    length_m: f64,
    tension_n: f64,
    ei_nm2: f64,
    mass_per_length: f64,
) -> f64 {
    let k = n as f64 * PI / length_m;
    n as f64 / (2.0 * length_m) * ((tension_n + k * k * ei_nm2) / mass_per_length).sqrt()
}

/// Wavenumber k (rad/m) of free waves at frequency `f_hz` on the tensioned beam:
/// the positive root of EI k⁴ + T k² = m ω².
pub fn wavenumber(f_hz: f64, tension_n: f64, ei_nm2: f64, mass_per_length: f64) -> f64 {
    let w2m = (2.0 * PI * f_hz).powi(2) * mass_per_length;
    if ei_nm2 <= 0.0 {
        return (w2m / tension_n).sqrt();
    }
    // k² = (−T + √(T² + 4 EI m ω²)) / (2 EI), written without cancellation
    let disc = (tension_n * tension_n + 4.0 * ei_nm2 * w2m).sqrt();
    (2.0 * w2m / (tension_n + disc)).sqrt()
}

/// Clamped–clamped frequency equation g(β) (scaled by 1/cosh αL), for the root finder.
fn clamped_equation(beta: f64, length_m: f64, t_over_ei: f64) -> f64 {
    let alpha = (beta * beta + t_over_ei).sqrt();
    let al = alpha * length_m;
    let bl = beta * length_m;
    let sech = if al > 700.0 { 0.0 } else { 1.0 / al.cosh() };
    2.0 * alpha * beta * (sech - bl.cos()) + t_over_ei * al.tanh() * bl.sin()
}

/// Clamped–clamped tensioned-beam frequency of mode `n` ≥ 1 (Hz), from the exact frequency
/// equation. With EI = 0 the clamps do not act and the string frequency is returned.
pub fn clamped_beam_frequency_hz(
    n: usize,
    length_m: f64,
    tension_n: f64,
    ei_nm2: f64,
    mass_per_length: f64,
) -> f64 {
    assert!(n >= 1, "mode numbers start at 1");
    if ei_nm2 <= 0.0 {
        return string_frequency_hz(n, length_m, tension_n, mass_per_length);
    }
    let key = (
        n,
        [length_m, tension_n, ei_nm2, mass_per_length].map(f64::to_bits),
    );
    if let Some(f) = CLAMPED.with_borrow(|m| m.iter().find(|e| e.0 == key).map(|e| e.1)) {
        return f;
    }
    let f = clamped_root_hz(n, length_m, tension_n, ei_nm2, mass_per_length);
    CLAMPED.with_borrow_mut(|m| {
        if m.len() == CLAMPED_KEPT {
            m.remove(0);
        }
        m.push((key, f));
    });
    f
}

/// Clamped–clamped frequencies kept per thread by [`clamped_beam_frequency_hz`].
const CLAMPED_KEPT: usize = 8;

/// A mode number and the bits of (L, T, EI, m).
type ClampedKey = (usize, [u64; 4]);

thread_local! {
    /// The last [`CLAMPED_KEPT`] frequencies this thread found: each is a pure function of its
    /// key, and a study asks the same one for the mesh of every configuration (each root
    /// costs some 60 bisection steps of four hyperbolic and circular functions).
    static CLAMPED: std::cell::RefCell<Vec<(ClampedKey, f64)>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// [`clamped_beam_frequency_hz`] for EI > 0, by bisection of the frequency equation.
fn clamped_root_hz(
    n: usize,
    length_m: f64,
    tension_n: f64,
    ei_nm2: f64,
    mass_per_length: f64,
) -> f64 {
    let r = tension_n / ei_nm2;
    // g alternates sign at β = jπ/L, so each (nπ/L, (n+1)π/L) brackets a root.
    let mut lo = n as f64 * PI / length_m;
    let mut hi = (n + 1) as f64 * PI / length_m;
    let mut g_lo = clamped_equation(lo, length_m, r);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let g_mid = clamped_equation(mid, length_m, r);
        if (g_mid < 0.0) == (g_lo < 0.0) {
            lo = mid;
            g_lo = g_mid;
        } else {
            hi = mid;
        }
    }
    let beta = 0.5 * (lo + hi);
    let alpha2 = beta * beta + r;
    let omega = (ei_nm2 * alpha2 * beta * beta / mass_per_length).sqrt();
    omega / (2.0 * PI)
}

/// Pure-beam (T = 0) clamped–clamped roots βL of cos βL · cosh βL = 1, for checks:
/// 4.730040745, 7.853204624, 10.99560784, … (β_nL → (n + ½)π).
pub fn clamped_pure_beam_roots(count: usize) -> Vec<f64> {
    (1..=count)
        .map(|n| clamped_beam_frequency_hz(n, 1.0, 0.0, 1.0, 1.0) * 2.0 * PI)
        .map(|omega| omega.sqrt())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remembered_clamped_frequencies_are_the_bisected_ones() {
        // more keys than are kept, asked twice in turn: every answer is its own root
        let keys: Vec<(usize, f64)> = (1..=12).map(|n| (n, 800.0 + 10.0 * n as f64)).collect();
        for _ in 0..2 {
            for &(n, t) in &keys {
                for nn in [n, n + 1] {
                    let got = clamped_beam_frequency_hz(nn, 7.32, t, 149.9, 0.3493);
                    let want = clamped_root_hz(nn, 7.32, t, 149.9, 0.3493);
                    assert_eq!(got.to_bits(), want.to_bits(), "n = {nn}, T = {t}");
                }
            }
        }
    }

    #[test]
    fn pure_beam_clamped_roots_match_the_tabulated_values() {
        // classical values of βL for cos βL cosh βL = 1
        let want = [
            4.730_040_744_862_704,
            7.853_204_624_095_838,
            10.995_607_838_001_671,
            14.137_165_491_257_464,
        ];
        for (got, want) in clamped_pure_beam_roots(4).iter().zip(want) {
            assert!((got - want).abs() < 1e-9, "{got} vs {want}");
        }
    }

    #[test]
    fn high_tension_clamped_span_tends_to_the_string() {
        // Drake-like: αL ≈ 1300, far beyond cosh's range; f must still approach the string
        let (l, t, ei, m) = (300.0, 28_000.0, 1500.0, 1.628);
        for n in [1, 10, 100] {
            let fc = clamped_beam_frequency_hz(n, l, t, ei, m);
            let fs = string_frequency_hz(n, l, t, m);
            let fp = pinned_beam_frequency_hz(n, l, t, ei, m);
            assert!(fc > fp && fc > fs, "clamping stiffens: {fc} {fp} {fs}");
            // clamps add about 2/(L√(T/EI)) relative for a taut span
            let rel = fc / fp - 1.0;
            let estimate = 2.0 / (l * (t / ei).sqrt());
            assert!(
                (rel / estimate - 1.0).abs() < 0.05,
                "n={n}: {rel} vs {estimate}"
            );
        }
    }

    #[test]
    fn wavenumber_inverts_the_dispersion_relation() {
        let (t, ei, m) = (872.0, 149.9, 0.3493);
        for f in [1.0, 30.0, 500.0] {
            let k = wavenumber(f, t, ei, m);
            let w2 = (ei * k.powi(4) + t * k * k) / m;
            assert!((w2.sqrt() / (2.0 * PI * f) - 1.0).abs() < 1e-13);
        }
    }
}
