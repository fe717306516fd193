//! The exact dynamic-stiffness solution ([`spanfe::exact`]) with devices a hair apart and a
//! hair from a support, where a segment's stiffness is ~EI/δ³ beside its neighbours'.
//!
//! The references are limits the solution must approach at a known rate: two masses δ
//! apart tend to one mass of their sum linearly in δ; masses d from a pinned end tend to the
//! bare span as d² (the mode's displacement there is ∝ d), from a clamped end as d⁴ (∝ d²).
//! The constant of each rate is read at a well-resolved gap and must then hold over ten
//! orders of magnitude, so an error that grows as the gap shrinks (the cancellation of the
//! nodal form) cannot pass.

mod common;
use common::span;
use spanfe::exact;
use spanfe::model::Model;

const MODES: usize = 4;

/// The final test bench's conductor (L = 7.32 m, m = 0.3493 kg/m, T = 872 N).
const LENGTH: f64 = 7.32;

/// The final test bench's EI (N m²): 71 GPa on a 14.4 mm solid section.
fn bench_ei() -> f64 {
    71e9 * std::f64::consts::PI * 0.0144f64.powi(4) / 64.0
}

fn conductor(ei: f64, left: &str, right: &str, devices: &str) -> Model {
    span(LENGTH, 0.3493, 872.0, ei, left, right, devices)
}

fn mass_at(x: f64, kg: f64) -> String {
    format!("[[attachments]]\nposition = {x:e}\nmass = {kg:e}\n")
}

/// Every gap 1e-1, 1e-2, …, 1e-12 m.
fn gaps(from: i32, to: i32) -> Vec<f64> {
    (from..=to).map(|k| 10f64.powi(-k)).collect()
}

/// The count just below and above each root, and between consecutive roots.
fn assert_count_brackets(md: &Model, f: &[f64], label: &str) {
    for (i, fi) in f.iter().enumerate() {
        assert_eq!(
            exact::count_below_hz(md, fi * (1.0 - 1e-12)),
            i,
            "{label}: below mode {}",
            i + 1
        );
        assert_eq!(
            exact::count_below_hz(md, fi * (1.0 + 1e-12)),
            i + 1,
            "{label}: above mode {}",
            i + 1
        );
        if i + 1 < f.len() {
            let mid = 0.5 * (fi + f[i + 1]);
            assert_eq!(
                exact::count_below_hz(md, mid),
                i + 1,
                "{label}: at {mid} Hz"
            );
        }
    }
}

/// Two 0.2 kg masses at x₀ and x₀ + δ against one 0.4 kg mass at x₀, δ = 1e-1 … 1e-12 m:
/// f(δ)/f₀ − 1 = c δ + O(δ²), c extrapolated from δ = 1e-4 and 2e-4 m.
fn pair_tends_to_the_merged_mass(ei: f64, left: &str, right: &str, x0: f64) {
    let label = format!("EI = {ei}, {left}–{right}, pair at {x0} m");
    let merged = conductor(ei, left, right, &mass_at(x0, 0.4));
    let f0 = exact::natural_frequencies_hz(&merged, MODES);
    let pair = |d: f64| {
        let md = conductor(ei, left, right, &(mass_at(x0, 0.2) + &mass_at(x0 + d, 0.2)));
        let f = exact::natural_frequencies_hz(&md, MODES);
        (md, f)
    };
    // g(δ) = (f/f₀ − 1)/δ = c + c₂δ + O(δ²): c by Richardson from δ = 1e-4 and 2e-4 m,
    // its rounding ~3 · 4e-14 / 1e-4 ≈ 1.2e-9 per m
    let g = |d: f64| -> Vec<f64> {
        pair(d)
            .1
            .iter()
            .zip(&f0)
            .map(|(f, g)| (f / g - 1.0) / d)
            .collect()
    };
    let (g1, g2) = (g(1e-4), g(2e-4));
    let c: Vec<f64> = g1.iter().zip(&g2).map(|(a, b)| 2.0 * a - b).collect();
    for d in gaps(1, 12) {
        let (md, f) = pair(d);
        assert_eq!(f.len(), MODES);
        for i in 0..MODES {
            let dev = f[i] / f0[i] - 1.0 - c[i] * d;
            // the O(δ²) term with a length scale of 1 m (the data show 0.1–1.2 δ/m), the
            // rounding of c, and the bisection's relative width on both roots
            let bound = 2.0 * c[i].abs() * d * d + 2e-9 * d + 4e-14;
            assert!(
                dev.abs() <= bound,
                "{label}: δ = {d:e}: mode {}: f/f₀ − 1 = {:e}, c δ = {:e}, bound {bound:e}",
                i + 1,
                f[i] / f0[i] - 1.0,
                c[i] * d
            );
        }
        assert_count_brackets(&md, &f, &format!("{label}, δ = {d:e}"));
    }
    eprintln!("{label}: c = {c:.4?} per m");
}

#[test]
fn two_masses_a_hair_apart_tend_linearly_to_their_merged_mass() {
    pair_tends_to_the_merged_mass(bench_ei(), "pinned", "pinned", 3.0);
}

#[test]
fn two_masses_a_hair_apart_between_clamped_ends() {
    pair_tends_to_the_merged_mass(bench_ei(), "clamped", "clamped", 3.0);
}

#[test]
fn two_masses_a_hair_apart_on_a_string() {
    pair_tends_to_the_merged_mass(0.0, "pinned", "pinned", 3.0);
}

/// Masses of 0.2 kg at d and 2d from one end (`from_right`: from x = L) against the bare
/// span: 1 − f/f_bare = c d^p + o(d^p), c from d = `d_ref`.
fn masses_near_an_end_vanish(ei: f64, end: &str, from_right: bool, p: i32, d_ref: f64) {
    let (left, right) = if from_right {
        ("pinned", end)
    } else {
        (end, "pinned")
    };
    let label = format!(
        "EI = {ei}, {end} {} end",
        if from_right { "right" } else { "left" }
    );
    let bare = conductor(ei, left, right, "");
    let fb = exact::natural_frequencies_hz(&bare, MODES);
    let near = |d: f64| {
        let (x1, x2) = if from_right {
            (LENGTH - 2.0 * d, LENGTH - d)
        } else {
            (d, 2.0 * d)
        };
        let md = conductor(ei, left, right, &(mass_at(x1, 0.2) + &mass_at(x2, 0.2)));
        let f = exact::natural_frequencies_hz(&md, MODES);
        (md, f)
    };
    let c: Vec<f64> = near(d_ref)
        .1
        .iter()
        .zip(&fb)
        .map(|(f, g)| (1.0 - f / g) / d_ref.powi(p))
        .collect();
    for (i, ci) in c.iter().enumerate() {
        // a mass lowers every mode it moves
        assert!(*ci > 0.0, "{label}: mode {}: c = {ci:e}", i + 1);
    }
    for d in gaps(3, 12) {
        let (md, f) = near(d);
        assert_eq!(f.len(), MODES);
        for i in 0..MODES {
            let drop = 1.0 - f[i] / fb[i];
            let want = c[i] * d.powi(p);
            let bound = 0.02 * want + 4e-14;
            assert!(
                (drop - want).abs() <= bound,
                "{label}: d = {d:e}: mode {}: 1 − f/f_bare = {drop:e}, want {want:e} ± {bound:e}",
                i + 1
            );
        }
        assert_count_brackets(&md, &f, &format!("{label}, d = {d:e}"));
    }
    eprintln!("{label}: c = {c:.4?} per m^{p}");
}

/// Near a pinned end of the pinned–pinned span the bare modes are sin(nπx/L), of modal mass
/// mL/2, so to first order in the added masses (Rayleigh) 1 − f/f_bare = ½ Σ m_p φ(x_p)² /
/// (mL/2) with φ(x) = nπx/L + O(x³): (nπ/L)² Σ m_p x_p² / (mL) = (nπ/L)² d² / (mL) for 0.2 kg
/// at d and 2d. The correction is relatively O(m_p ω² d / T) (≤ 4e-4 at d = 1e-4 m for the
/// string, less for the beam).
fn pinned_end_rate(ei: f64, from_right: bool) {
    let m = 0.3493;
    let bare = conductor(ei, "pinned", "pinned", "");
    let fb = exact::natural_frequencies_hz(&bare, MODES);
    for d in gaps(3, 12) {
        let (x1, x2) = if from_right {
            (LENGTH - 2.0 * d, LENGTH - d)
        } else {
            (d, 2.0 * d)
        };
        // the gaps as represented: positions near L carry its rounding
        let sum_x2 = if from_right {
            0.2 * ((LENGTH - x1).powi(2) + (LENGTH - x2).powi(2))
        } else {
            0.2 * (x1 * x1 + x2 * x2)
        };
        let md = conductor(
            ei,
            "pinned",
            "pinned",
            &(mass_at(x1, 0.2) + &mass_at(x2, 0.2)),
        );
        let f = exact::natural_frequencies_hz(&md, MODES);
        for i in 0..MODES {
            let k = (i + 1) as f64 * std::f64::consts::PI / LENGTH;
            let want = k * k * sum_x2 / (m * LENGTH);
            let drop = 1.0 - f[i] / fb[i];
            let bound = 10.0 * d * want + 4e-14;
            assert!(
                (drop - want).abs() <= bound,
                "EI = {ei}, d = {d:e} from the {} end: mode {}: 1 − f/f_bare = {drop:e}, want {want:e} ± {bound:e}",
                if from_right { "right" } else { "left" },
                i + 1
            );
        }
        assert_count_brackets(&md, &f, &format!("EI = {ei}, pinned end, d = {d:e}"));
    }
}

#[test]
fn masses_a_hair_from_a_pinned_end_lower_the_modes_as_rayleigh_says() {
    for ei in [bench_ei(), 0.0] {
        pinned_end_rate(ei, false);
        pinned_end_rate(ei, true);
    }
}

#[test]
fn masses_a_hair_from_a_clamped_end_leave_the_bare_span() {
    masses_near_an_end_vanish(bench_ei(), "clamped", false, 4, 1e-3);
    masses_near_an_end_vanish(bench_ei(), "clamped", true, 4, 1e-3);
}
