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

/// The gaps 10^−from, …, 10^−to m.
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
/// f(δ)/f₀ − 1 = c δ + c₂δ² + O(δ³), c and c₂ extrapolated from small δ.
fn pair_tends_to_the_merged_mass(ei: f64, left: &str, right: &str, x0: f64) {
    pair_tends_to_the_merged(ei, left, right, x0, "mass = 0.2", "mass = 0.2", 1.0);
}

/// Attachments `first` at x₀ and `second` at x₀ + δ (TOML bodies) against both at x₀; the
/// O(δ³) term is bounded by 5|c|δ³/`scale`² (m: the shortest length the modes vary over
/// there, such as the distance to a clamp).
fn pair_tends_to_the_merged(
    ei: f64,
    left: &str,
    right: &str,
    x0: f64,
    first: &str,
    second: &str,
    scale: f64,
) {
    let label = format!("EI = {ei}, {left}–{right}, {first} at {x0} m, {second} δ beyond");
    let at = |x: f64, body: &str| format!("[[attachments]]\nposition = {x:e}\n{body}\n");
    let merged = conductor(ei, left, right, &(at(x0, first) + &at(x0, second)));
    let f0 = exact::natural_frequencies_hz(&merged, MODES);
    let pair = |d: f64| {
        let md = conductor(ei, left, right, &(at(x0, first) + &at(x0 + d, second)));
        let f = exact::natural_frequencies_hz(&md, MODES);
        (md, f)
    };
    // g(δ) = (f/f₀ − 1)/δ = c + c₂δ + c₃δ² + …: c and c₂ from g at h, 2h, 4h
    // (h = 1e-4 scale) by Richardson; g's rounding is ~4e-14 / h
    let g = |d: f64| -> Vec<f64> {
        pair(d)
            .1
            .iter()
            .zip(&f0)
            .map(|(f, g)| (f / g - 1.0) / d)
            .collect()
    };
    let h = 1e-4 * scale;
    let (g1, g2, g4) = (g(h), g(2.0 * h), g(4.0 * h));
    let mut c = vec![0.0; MODES];
    let mut c2 = [0.0; MODES];
    for i in 0..MODES {
        let (a, b) = (2.0 * g1[i] - g2[i], 2.0 * g2[i] - g4[i]); // c − 2c₃h², c − 8c₃h²
        c[i] = (4.0 * a - b) / 3.0;
        let c3 = (a - b) / (6.0 * h * h);
        c2[i] = (g2[i] - g1[i]) / h - 3.0 * c3 * h;
    }
    // gaps from a tenth of the scale down to 1e-12 m
    let largest = (-(scale / 10.0).log10() - 1e-9).ceil() as i32;
    for d in gaps(largest, 12) {
        let (md, f) = pair(d);
        assert_eq!(f.len(), MODES);
        for i in 0..MODES {
            let dev = f[i] / f0[i] - 1.0 - c[i] * d - c2[i] * d * d;
            // the O(δ³) term (up to 1.8|c|δ³/scale² in the data), the rounding of c
            // (~10 · 4e-14 / h) and c₂ (~30 · 4e-14 / h²), and the bisection's relative
            // width on both roots
            let bound = 5.0 * c[i].abs() * (d / scale).powi(2) * d
                + 4e-13 / h * d
                + 1.2e-12 / (h * h) * d * d
                + 4e-14;
            eprintln!(
                "{label} δ={d:e} mode {}: dev {dev:e} bound {bound:e}",
                i + 1
            );
            assert!(
                dev.abs() <= bound,
                "{label}: δ = {d:e}: mode {}: f/f₀ − 1 = {:e}, c δ + c₂δ² = {:e}, bound {bound:e}",
                i + 1,
                f[i] / f0[i] - 1.0,
                c[i] * d + c2[i] * d * d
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
fn two_masses_a_hair_apart_near_a_clamped_end() {
    let mass = "mass = 0.2";
    pair_tends_to_the_merged(bench_ei(), "clamped", "pinned", 0.05, mass, mass, 0.05);
    let x0 = LENGTH - 0.05;
    pair_tends_to_the_merged(bench_ei(), "pinned", "clamped", x0, mass, mass, 0.05);
}

#[test]
fn an_absorber_a_hair_from_a_mass_tends_to_the_robot_at_one_point() {
    let absorber = "absorber = { mass = 0.5, stiffness = 1200.0 }";
    let mass = "mass = 0.3";
    pair_tends_to_the_merged(bench_ei(), "pinned", "pinned", 3.0, mass, absorber, 0.2);
    pair_tends_to_the_merged(0.0, "pinned", "clamped", 5.0, absorber, mass, 0.2);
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

/// A string (EI = 0) shot from x = 0 with the state (w, T w') through closed-form
/// transfers, point masses (T w' jumps by −m ω² w) and a point force (by −F); `points` get
/// w recorded. An independent exact solution for strings with devices anywhere.
fn shoot_string(
    omega: f64,
    masses: &[(f64, f64)],
    force: Option<(f64, f64)>,
    start: (f64, f64),
    points: &[f64],
) -> (f64, Vec<f64>) {
    let (m, t) = (0.3493f64, 872.0f64);
    let k = omega * (m / t).sqrt();
    // events: (x, mass, force, point index)
    let mut events: Vec<(f64, f64, f64, Option<usize>)> =
        masses.iter().map(|&(x, mp)| (x, mp, 0.0, None)).collect();
    if let Some((x, f)) = force {
        events.push((x, 0.0, f, None));
    }
    events.extend(
        points
            .iter()
            .enumerate()
            .map(|(i, &x)| (x, 0.0, 0.0, Some(i))),
    );
    events.push((LENGTH, 0.0, 0.0, None));
    events.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut x, mut w, mut f) = (0.0, start.0, start.1);
    let mut out = vec![0.0; points.len()];
    for (xe, mp, fe, pi) in events {
        let (s, c) = (k * (xe - x)).sin_cos();
        (w, f) = (c * w + s / (t * k) * f, -t * k * s * w + c * f);
        x = xe;
        if let Some(i) = pi {
            out[i] = w;
        }
        f -= mp * omega * omega * w + fe;
    }
    (w, out)
}

#[test]
fn string_with_masses_a_hair_apart_equals_its_shooting_solution() {
    let c = (872.0f64 / 0.3493).sqrt();
    for d in gaps(1, 12) {
        let masses = [(3.0, 0.2), (3.0 + d, 0.2), (LENGTH - d, 0.3)];
        let devices: String = masses.iter().map(|(x, m)| mass_at(*x, *m)).collect();
        let md = conductor(0.0, "pinned", "pinned", &devices);
        let f = exact::natural_frequencies_hz(&md, MODES);
        assert_eq!(f.len(), MODES);
        // the shooting residual w(L) changes sign at each root: bracket it from a scan of
        // the string's spectrum and bisect
        let g = |hz: f64| {
            shoot_string(
                2.0 * std::f64::consts::PI * hz,
                &masses,
                None,
                (0.0, 1.0),
                &[],
            )
            .0
        };
        let mut want = Vec::new();
        let (top, steps) = (c / (2.0 * LENGTH) * (MODES as f64 + 0.7), 4000);
        let mut prev = (1e-3, g(1e-3));
        for i in 1..=steps {
            let hz = top * i as f64 / steps as f64;
            let gi = g(hz);
            if (gi < 0.0) != (prev.1 < 0.0) {
                let (mut lo, mut hi) = (prev.0, hz);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if (g(mid) < 0.0) == (prev.1 < 0.0) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                want.push(0.5 * (lo + hi));
            }
            prev = (hz, gi);
        }
        assert_eq!(want.len(), MODES, "δ = {d:e}");
        for (i, (a, b)) in f.iter().zip(&want).enumerate() {
            assert!(
                (a - b).abs() < 1e-13 * b,
                "δ = {d:e}: mode {}: exact {a} vs shooting {b}",
                i + 1
            );
        }
    }
}

#[test]
fn string_harmonic_response_with_masses_and_force_a_hair_apart_equals_shooting() {
    for d in gaps(1, 12) {
        let masses = [(3.0, 0.2), (3.0 + d, 0.2)];
        let devices: String = masses.iter().map(|(x, m)| mass_at(*x, *m)).collect();
        let md = conductor(0.0, "pinned", "pinned", &devices);
        // the force a hair beyond the second mass; points inside both short segments
        let xf = 3.0 + 1.5 * d;
        let points = [
            1.0,
            3.0,
            3.0 + 0.25 * d,
            3.0 + d,
            3.0 + 1.25 * d,
            xf,
            6.0,
            LENGTH,
        ];
        for hz in [2.0, 9.5] {
            let omega = 2.0 * std::f64::consts::PI * hz;
            let got = exact::harmonic_displacement(&md, hz, xf, 1.0, &points, 0.0).unwrap();
            // w = s·w_free + w_forced with s from w(L) = 0
            let (a, wa) = shoot_string(omega, &masses, None, (0.0, 1.0), &points);
            let (b, wb) = shoot_string(omega, &masses, Some((xf, 1.0)), (0.0, 0.0), &points);
            let s = -b / a;
            let want: Vec<f64> = wa.iter().zip(&wb).map(|(p, q)| s * p + q).collect();
            let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (i, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!(
                    (g.re - w).abs() < 1e-12 * scale && g.im == 0.0,
                    "δ = {d:e}, {hz} Hz, x = {}: exact {g:?} vs shooting {w}",
                    points[i]
                );
            }
        }
    }
}

#[test]
fn beam_harmonic_response_with_devices_a_hair_apart_tends_to_the_merged_one() {
    // two 0.2 kg masses and the force within δ of x₀ against one 0.4 kg mass with the force
    // at x₀: every displacement differs by O(δ), the constant read at δ = 1e-4 m
    let ei = bench_ei();
    let x0 = 3.0;
    let merged = conductor(ei, "pinned", "pinned", &mass_at(x0, 0.4));
    let f0 = exact::natural_frequencies_hz(&merged, 2);
    let response = |d: f64, hz: f64, eta: f64| {
        let points = [1.0, x0, x0 + 0.25 * d, x0 + 0.5 * d, x0 + d, 6.0];
        if d == 0.0 {
            exact::harmonic_displacement(&merged, hz, x0, 1.0, &points, eta).unwrap()
        } else {
            let md = conductor(
                ei,
                "pinned",
                "pinned",
                &(mass_at(x0, 0.2) + &mass_at(x0 + d, 0.2)),
            );
            exact::harmonic_displacement(&md, hz, x0 + 0.5 * d, 1.0, &points, eta).unwrap()
        }
    };
    for (hz, eta) in [
        (0.5 * (f0[0] + f0[1]), 0.0),
        (0.5 * (f0[0] + f0[1]), 0.03),
        (1.0, 0.0),
    ] {
        let diff = |d: f64| {
            let (a, b) = (response(d, hz, eta), response(0.0, hz, eta));
            a.iter()
                .zip(&b)
                .map(|(p, q)| (*p - *q).abs())
                .fold(0.0f64, f64::max)
        };
        let scale = response(0.0, hz, eta)
            .iter()
            .map(|z| z.abs())
            .fold(0.0f64, f64::max);
        let c = diff(1e-4) / 1e-4;
        assert!(c > 0.0 && c < 10.0 * scale, "{hz} Hz: c = {c}");
        for d in gaps(3, 12) {
            let e = diff(d);
            assert!(
                e <= 1.5 * c * d + 1e-12 * scale,
                "{hz} Hz, η = {eta}, δ = {d:e}: max |Δw| = {e:e}, linear bound {:e}",
                1.5 * c * d
            );
        }
        // reciprocity with the pair 1e-9 m apart: force inside the pair, response at 6 m
        let md = conductor(
            ei,
            "pinned",
            "pinned",
            &(mass_at(x0, 0.2) + &mass_at(x0 + 1e-9, 0.2)),
        );
        let xa = x0 + 0.5e-9;
        let ab = exact::harmonic_displacement(&md, hz, xa, 1.0, &[6.0], eta).unwrap()[0];
        let ba = exact::harmonic_displacement(&md, hz, 6.0, 1.0, &[xa], eta).unwrap()[0];
        assert!(
            (ab - ba).abs() < 1e-10 * ab.abs(),
            "{hz} Hz: {ab:?} vs {ba:?}"
        );
    }
}
