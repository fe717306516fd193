//! Devices a hair apart or a hair from a support, and the printed error estimate at clamps:
//! against the exact dynamic-stiffness solution and the closed forms, each computed here.

mod common;

use common::{bench, model, rel, span};
use spanfe::analytic;
use spanfe::exact;
use spanfe::modal::{Request, Settings};
use spanfe::modal_table::{self, ModalTable};
use spanfe::model::Model;

fn lowest(m: &Model, n: usize) -> ModalTable {
    modal_table::analyse(m, Request::Lowest(n), &Settings::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn freqs(t: &ModalTable) -> Vec<f64> {
    t.rows.iter().map(|r| r.frequency_hz).collect()
}

fn with_masses(masses: &[(f64, f64)]) -> Model {
    let extra: String = masses
        .iter()
        .map(|(x, m)| format!("[[attachments]]\nposition = {x}\nmass = {m}\n"))
        .collect();
    bench(&extra)
}

/// Two 0.2 kg masses at 3 m and 3 m + δ converge to one 0.4 kg mass as δ → 0, with no jump:
/// every δ from 1 m down to 1e-12 m agrees with the exact solution of its own configuration,
/// and the small ones with the merged mass.
#[test]
fn two_masses_a_hair_apart_converge_to_the_merged_mass() {
    let merged = exact::natural_frequencies_hz(&with_masses(&[(3.0, 0.4)]), 3);
    let mut d = 1.0;
    while d > 1e-12 {
        let m = with_masses(&[(3.0, 0.2), (3.0 + d, 0.2)]);
        let t = lowest(&m, 3);
        let want = exact::natural_frequencies_hz(&m, 3);
        for (i, (f, e)) in freqs(&t).iter().zip(&want).enumerate() {
            assert!(
                rel(*f, *e) < 1e-7,
                "δ = {d:e}, mode {}: {f} vs exact {e}",
                i + 1
            );
            if d < 1e-6 {
                assert!(
                    rel(*f, merged[i]) < 1e-6,
                    "δ = {d:e}: {f} vs merged {}",
                    merged[i]
                );
            }
        }
        // the request does not change the answer beyond the mesh tolerance
        let t12 = lowest(&m, 12);
        for (a, b) in freqs(&t).iter().zip(freqs(&t12)) {
            assert!(
                rel(*a, b) < 1e-7,
                "δ = {d:e}: {a} with 3 modes vs {b} with 12"
            );
        }
        d /= 10.0;
    }
}

/// A mass a hair from a pinned support barely touches the span: the bare span's modes, all
/// of them, down to a position of 1e-12 m.
#[test]
fn a_mass_next_to_a_support_leaves_the_bare_modes() {
    let bare = freqs(&lowest(&bench(""), 3));
    for x in [1e-3, 1e-5, 1.5e-8, 1e-12] {
        for pos in [x, 7.32 - x] {
            let m = with_masses(&[(pos, 0.404)]);
            let f = freqs(&lowest(&m, 3));
            let want = exact::natural_frequencies_hz(&m, 3);
            for i in 0..3 {
                assert!(
                    rel(f[i], want[i]) < 1e-7,
                    "x = {pos}: mode {} {} vs {}",
                    i + 1,
                    f[i],
                    want[i]
                );
                assert!(
                    rel(f[i], bare[i]) < 1e-2 * x.max(1e-6),
                    "x = {pos}: {} vs bare {}",
                    f[i],
                    bare[i]
                );
            }
        }
    }
}

fn short_clamped(length: f64, ei: f64, gap: f64) -> Model {
    model(&format!(
        "[conductor]\nlength = {length}\nmass_per_length = 0.7913409529574684\n\
         tension = 338.56271804687947\ndiameter = 0.02\nflexural_rigidity = {ei}\n\
         [supports]\nleft = \"clamped\"\nright = \"clamped\"\n\
         [[attachments]]\nname = \"a\"\nposition = {a}\nmass = 0.01416454035330386\n\
         [[attachments]]\nname = \"b\"\nposition = {b}\nmass = 0.6001370394725666\n",
        a = 0.665 * length,
        b = 0.665 * length + gap,
    ))
}

/// The clamped span every solver once refused (two masses 7 cm apart whose graded meshes
/// interleaved into micrometre elements), and its neighbours: closer masses, shorter,
/// stiffer and softer spans. Count and frequencies against the exact solution.
#[test]
fn short_clamped_spans_with_close_masses_solve_and_certify() {
    let original = model(
        "[conductor]\nlength = 3.402705841866033\nmass_per_length = 0.7913409529574684\n\
         tension = 338.56271804687947\ndiameter = 0.02\nflexural_rigidity = 0.11953559689260687\n\
         [supports]\nleft = \"clamped\"\nright = \"clamped\"\n\
         [[attachments]]\nname = \"a\"\nposition = 2.2639494080701454\nmass = 0.01416454035330386\n\
         [[attachments]]\nname = \"b\"\nposition = 2.335621851431777\nmass = 0.6001370394725666\n",
    );
    let mut cases = vec![original];
    for length in [0.5, 3.402705841866033, 12.0] {
        for ei in [1e-4, 0.11953559689260687, 30.0] {
            for gap in [0.07, 1e-3, 1e-6, 1e-10] {
                cases.push(short_clamped(length, ei, gap));
            }
        }
    }
    for m in &cases {
        let hi = 1.2 * exact::natural_frequencies_hz(m, 6)[5];
        let t = modal_table::analyse(
            m,
            Request::Band {
                lo_hz: 0.0,
                hi_hz: hi,
            },
            &Settings::default(),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", describe(m)));
        let (first, want) = exact::natural_frequencies_between_hz(m, 0.0, hi);
        assert_eq!(
            (t.rows.len(), t.rows[0].n),
            (want.len(), first),
            "{}: count",
            describe(m)
        );
        for (r, e) in t.rows.iter().zip(&want) {
            assert!(
                rel(r.frequency_hz, *e) < 2.0 * m.mesh.tolerance.max(r.estimated_error),
                "{}: mode {} {} vs exact {e}",
                describe(m),
                r.n,
                r.frequency_hz
            );
        }
    }
}

fn describe(m: &Model) -> String {
    let c = &m.conductor;
    let p: Vec<f64> = m.attachments.iter().map(|a| a.position_m).collect();
    format!(
        "L = {} EI = {} devices at {p:?}",
        c.length_m, c.flexural_rigidity_nm2
    )
}

/// The printed estimate bounds the actual error within a factor of 2 on clamped spans: the
/// lowest 1…12 modes, a short band, and the real conductor's full band, on both elements;
/// with one exception, Drake's lowest 12 modes on the quintic (2.09×: its mesh stops at
/// `QUINTIC_MAX_KH`, where the model's tension term is 1/0.56 of the dispersion, see
/// `mesh::QUINTIC_MAX_KH`), held to 2.2×.
#[test]
fn clamped_estimates_bound_the_actual_error_within_two() {
    for element in ["cubic", "quintic"] {
        clamped_estimates_on(element);
    }
}

fn clamped_estimates_on(element: &str) {
    let mesh = format!("[mesh]\nelement = \"{element}\"\n");
    let check = |m: &Model, t: &ModalTable, what: &str, factor: f64| {
        let c = &m.conductor;
        let exact = |n| {
            analytic::clamped_beam_frequency_hz(
                n,
                c.length_m,
                c.tension_n,
                c.flexural_rigidity_nm2,
                c.mass_per_length_kg_m,
            )
        };
        common::estimates_bound(t, exact, &format!("{element}: {what}"), factor);
    };
    let rig = span(12.0, 1.0, 3000.0, 60.0, "clamped", "clamped", &mesh);
    for n in [1, 2, 3, 6, 12] {
        check(
            &rig,
            &lowest(&rig, n),
            &format!("12 m rig, --count {n}"),
            2.0,
        );
    }
    let band = |m: &Model, lo: f64, hi: f64| {
        modal_table::analyse(
            m,
            Request::Band {
                lo_hz: lo,
                hi_hz: hi,
            },
            &Settings::default(),
        )
        .unwrap()
    };
    check(&rig, &band(&rig, 3.0, 30.0), "12 m rig, --band 3:30", 2.0);
    let drake = span(300.0, 1.628, 28000.0, 1500.0, "clamped", "clamped", &mesh);
    let low = if element == "quintic" { 2.2 } else { 2.0 };
    check(&drake, &lowest(&drake, 12), "Drake, --count 12", low);
    check(
        &drake,
        &band(&drake, 3.0, 150.0),
        "Drake, --band 3:150",
        2.0,
    );
}
