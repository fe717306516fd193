//! The modal engine against closed forms, against itself (dense vs sparse, aligned vs
//! shape-function coupling) and against the inertia count.

mod common;

use common::{bench, model, rel, span};
use spanfe::analytic;
use spanfe::fe;
use spanfe::mesh::Mesh;
use spanfe::modal::{self, Method, Request, Settings};
use spanfe::modal_table::{self, ModalTable};
use spanfe::model::Model;

fn lowest(m: &Model, n: usize) -> ModalTable {
    modal_table::analyse(m, Request::Lowest(n), &Settings::default()).unwrap()
}

fn freqs(t: &ModalTable) -> Vec<f64> {
    t.rows.iter().map(|r| r.frequency_hz).collect()
}

/// The `[mesh]` line of a model on the cubic element.
const CUBIC: &str = "[mesh]\nelement = \"cubic\"\n";

/// Frequencies on a fixed uniform mesh of `elements`, without the automatic choice.
fn on_mesh(m: &Model, elements: usize, count: usize) -> Vec<f64> {
    let sys = fe::discretise(m, Mesh::uniform(m.conductor.length_m, elements)).unwrap();
    let s = Settings {
        method: Method::Dense,
        ..Settings::default()
    };
    modal::solve(&sys, Request::Lowest(count), &s)
        .unwrap()
        .modes
        .iter()
        .map(|m| m.frequency_hz())
        .collect()
}

#[test]
fn pinned_span_matches_the_tensioned_beam_formula_for_twenty_modes() {
    let m = bench("");
    let t = lowest(&m, 20);
    let c = &m.conductor;
    assert_eq!(t.rows.len(), 20);
    for (i, r) in t.rows.iter().enumerate() {
        let exact = analytic::pinned_beam_frequency_hz(
            i + 1,
            c.length_m,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        );
        assert_eq!(r.n, i + 1);
        assert!(
            rel(r.frequency_hz, exact) < 1e-6,
            "mode {}: {} vs {exact}",
            i + 1,
            r.frequency_hz
        );
        // the stated accuracy is honest: the error is within twice the estimate
        assert!(rel(r.frequency_hz, exact) <= 2.0 * r.estimated_error + 1e-9);
        assert_eq!(r.beam_hz, Some(exact));
    }
}

#[test]
fn frequency_error_converges_at_fourth_order() {
    // the cubic element; bending-dominated case (T small): the h⁴ term rules
    let m = span(1.0, 1.0, 1.0, 1.0, "pinned", "pinned", CUBIC);
    let exact = analytic::pinned_beam_frequency_hz(3, 1.0, 1.0, 1.0, 1.0);
    let errs: Vec<f64> = [4, 8, 16, 32]
        .iter()
        .map(|&n| rel(on_mesh(&m, n, 3)[2], exact))
        .collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!((order - 4.0).abs() < 0.25, "order {order} from {errs:?}");
    }
    // tension-dominated case: the h⁶ string term is faster still, never slower than h⁴
    let m = span(1.0, 1.0, 1e4, 1e-2, "pinned", "pinned", CUBIC);
    let exact = analytic::pinned_beam_frequency_hz(3, 1.0, 1e4, 1e-2, 1.0);
    let e: Vec<f64> = [4, 8]
        .iter()
        .map(|&n| rel(on_mesh(&m, n, 3)[2], exact))
        .collect();
    assert!((e[0] / e[1]).log2() > 3.8, "{e:?}");
}

#[test]
fn error_model_predicts_the_actual_error() {
    // the automatic mesh is only as good as this estimate: within a factor 2 both ways (the
    // cubic's bulk model; the quintic's is checked in tests/quintic.rs)
    for (t, ei) in [(1e-6, 1.0), (1.0, 1e-9), (100.0, 1.0)] {
        let m = span(1.0, 1.0, t, ei, "pinned", "pinned", CUBIC);
        for elements in [20, 40] {
            let f = on_mesh(&m, elements, 6);
            for (j, fj) in f.iter().enumerate().skip(2) {
                let exact = analytic::pinned_beam_frequency_hz(j + 1, 1.0, t, ei, 1.0);
                let k = analytic::wavenumber(exact, t, ei, 1.0);
                let est = spanfe::mesh::estimated_relative_error(k, 1.0 / elements as f64, t, ei);
                let actual = rel(*fj, exact);
                assert!(
                    actual > 0.5 * est && actual < 2.0 * est,
                    "T={t} EI={ei} n={} N={elements}: {actual:e} vs {est:e}",
                    j + 1
                );
            }
        }
    }
}

#[test]
fn zero_tension_is_the_pure_beam_and_zero_bending_the_string() {
    let beam = span(5.0, 2.0, 0.0, 300.0, "pinned", "pinned", "");
    for (i, f) in freqs(&lowest(&beam, 8)).iter().enumerate() {
        let exact = analytic::pinned_beam_frequency_hz(i + 1, 5.0, 0.0, 300.0, 2.0);
        assert!(rel(*f, exact) < 1e-6, "beam mode {}", i + 1);
    }
    let string = span(5.0, 2.0, 800.0, 0.0, "pinned", "pinned", "");
    for (i, f) in freqs(&lowest(&string, 8)).iter().enumerate() {
        let exact = analytic::string_frequency_hz(i + 1, 5.0, 800.0, 2.0);
        assert!(rel(*f, exact) < 1e-6, "string mode {}", i + 1);
    }
    // clamped pure beam: cos βL cosh βL = 1
    let clamped = span(2.0, 1.0, 0.0, 1.0, "clamped", "clamped", "");
    let roots = analytic::clamped_pure_beam_roots(6);
    for (f, bl) in freqs(&lowest(&clamped, 6)).iter().zip(roots) {
        let exact = (bl / 2.0).powi(2) / (2.0 * std::f64::consts::PI);
        assert!(rel(*f, exact) < 1e-6);
    }
}

#[test]
fn clamped_tensioned_beam_matches_its_exact_roots() {
    // from bending-dominated to string-like: λ = L√(T/EI) = 0.3 … 300
    for (t, ei) in [(0.09, 1.0), (10.0, 1.0), (1e3, 1.0), (9e4, 1.0)] {
        let m = span(1.0, 1.0, t, ei, "clamped", "clamped", "");
        let table = lowest(&m, 12);
        for r in &table.rows {
            let exact = analytic::clamped_beam_frequency_hz(r.n, 1.0, t, ei, 1.0);
            assert!(
                rel(r.frequency_hz, exact) < 1e-6,
                "T={t}: mode {} {} vs {exact}",
                r.n,
                r.frequency_hz
            );
            assert_eq!(r.beam_hz, Some(exact));
        }
    }
}

#[test]
fn a_point_mass_at_a_node_leaves_that_mode_and_lowers_the_others() {
    let bare = freqs(&lowest(&bench(""), 7));
    // L/3 is a node of modes 3 and 6 only
    let loaded = freqs(&lowest(
        &bench("[[attachments]]\nposition = 2.44\nmass = 0.383\n"),
        7,
    ));
    for (i, (b, l)) in bare.iter().zip(&loaded).enumerate() {
        let n = i + 1;
        if n % 3 == 0 {
            assert!(rel(*l, *b) < 1e-9, "mode {n} moved: {l} vs {b}");
        } else {
            assert!(*l < b * (1.0 - 1e-4), "mode {n} not lowered: {l} vs {b}");
        }
    }
}

#[test]
fn band_returns_exactly_the_counted_modes() {
    let m = span(
        300.0,
        1.628,
        28000.0,
        1500.0,
        "clamped",
        "clamped",
        "[mesh]\ntolerance = 1e-4\n",
    );
    let t = modal_table::analyse(
        &m,
        Request::Band {
            lo_hz: 3.0,
            hi_hz: 40.0,
        },
        &Settings::default(),
    )
    .unwrap();
    assert_eq!(t.rows.len(), t.certificate.expected());
    assert_eq!(t.rows.first().unwrap().n, t.certificate.below_lo + 1);
    assert!(t
        .rows
        .windows(2)
        .all(|w| w[1].n == w[0].n + 1 && w[1].frequency_hz >= w[0].frequency_hz));
    assert!(t
        .rows
        .iter()
        .all(|r| r.frequency_hz >= 3.0 && r.frequency_hz <= 40.0));
    // the closed form agrees on which modes lie in the band: 14 … 118 for this span
    let c = &m.conductor;
    let f = |n| {
        analytic::clamped_beam_frequency_hz(
            n,
            c.length_m,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        )
    };
    let first = (1..).find(|&n| f(n) >= 3.0).unwrap();
    let last = (1..).find(|&n| f(n + 1) > 40.0).unwrap();
    assert_eq!((t.rows[0].n, t.rows.last().unwrap().n), (first, last));
}

#[test]
fn band_edges_within_a_billionth_of_an_eigenvalue_still_count_right() {
    // one fixed mesh for every solve, so the edges sit 1e-9 from the very same eigenvalues
    let m = bench("[mesh]\nelements = 150\n[[attachments]]\nposition = 2.0\nmass = 0.404\nabsorber = { mass = 0.281, stiffness = 1000.0, damping = 5.0 }\n");
    let base = lowest(&m, 12);
    let f5 = base.rows[4].frequency_hz;
    let f9 = base.rows[8].frequency_hz;
    for (lo, hi) in [
        (f5 * (1.0 - 1e-9), f9 * (1.0 + 1e-9)),
        (f5 * (1.0 + 1e-9), f9 * (1.0 - 1e-9)),
        (f5 * (1.0 - 1e-9), f9 * (1.0 - 1e-9)),
    ] {
        for method in [Method::Dense, Method::Lanczos] {
            let s = Settings {
                method,
                ..Settings::default()
            };
            let t = modal_table::analyse(
                &m,
                Request::Band {
                    lo_hz: lo,
                    hi_hz: hi,
                },
                &s,
            )
            .unwrap();
            let want: Vec<usize> = base
                .rows
                .iter()
                .filter(|r| r.frequency_hz >= lo && r.frequency_hz < hi)
                .map(|r| r.n)
                .collect();
            let got: Vec<usize> = t.rows.iter().map(|r| r.n).collect();
            assert_eq!(got, want, "{method:?} band [{lo}, {hi})");
            assert_eq!(t.rows.len(), t.certificate.expected());
        }
    }
}

const ROBOT_AND_MASSES: &str = "
[[attachments]]
name = \"robot\"
position = 2.1
mass = 0.404
absorber = { mass = 0.281, stiffness = 1000.0, damping = 5.0 }
[[attachments]]
position = 5.3
mass = 0.132
[[attachments]]
position = 6.0
absorber = { mass = 0.1, stiffness = 3000.0 }
";

#[test]
fn dense_and_sparse_paths_agree() {
    let m = bench(ROBOT_AND_MASSES);
    let choice = spanfe::mesh::choose(&m, 150.0);
    let sys = fe::discretise(&m, choice.mesh).unwrap();
    let dense = modal::solve(
        &sys,
        Request::Lowest(25),
        &Settings {
            method: Method::Dense,
            ..Settings::default()
        },
    )
    .unwrap();
    let sparse = modal::solve(
        &sys,
        Request::Lowest(25),
        &Settings {
            method: Method::Lanczos,
            modes_per_slice: 6,
            ..Settings::default()
        },
    )
    .unwrap();
    assert_eq!(dense.modes.len(), 25);
    assert_eq!(sparse.modes.len(), 25);
    assert!(sparse.slices > 1);
    for (d, s) in dense.modes.iter().zip(&sparse.modes) {
        assert_eq!(d.n, s.n);
        assert!(
            rel(s.lambda, d.lambda) < 1e-10,
            "mode {}: {} vs {}",
            d.n,
            s.lambda,
            d.lambda
        );
        // same sign convention, same M-normalised vector
        let diff = d
            .vector
            .iter()
            .zip(&s.vector)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let size = d.vector.iter().map(|a| a.abs()).fold(0.0, f64::max);
        assert!(
            diff < 1e-6 * size,
            "mode {} vectors differ by {diff:e}",
            d.n
        );
        // within the Lanczos tolerance (1e-10)
        assert!(s.residual < 1e-10, "mode {} residual {}", s.n, s.residual);
    }
}

#[test]
fn modes_are_mass_normalised_and_mass_orthogonal() {
    let m = bench(ROBOT_AND_MASSES);
    let t = lowest(&m, 15);
    let sys = &t.system;
    for (i, a) in t.vectors.iter().enumerate() {
        for (j, b) in t.vectors.iter().enumerate() {
            let want = if i == j { 1.0 } else { 0.0 };
            assert!((sys.m.bilinear(a, b) - want).abs() < 1e-9, "φ{i}ᵀMφ{j}");
        }
        // first loop from the left bulges upward
        let x = t.rows[i].antinodes_m[0];
        assert!(sys.displacement_at(a, x) > 0.0, "mode {} sign", i + 1);
    }
}

#[test]
fn repeated_eigenvalues_are_all_found_with_orthogonal_vectors() {
    // three identical absorbers on one point: their relative motions form a double
    // eigenvalue at √(k/m) exactly, with the conductor at rest
    let abs = "absorber = { mass = 0.2, stiffness = 2000.0 }";
    let m = bench(&format!(
        "[[attachments]]\nposition = 3.0\n{abs}\n[[attachments]]\nposition = 3.0\n{abs}\n[[attachments]]\nposition = 3.0\n{abs}\n"
    ));
    let f0 = (2000.0f64 / 0.2).sqrt() / (2.0 * std::f64::consts::PI);
    for method in [Method::Dense, Method::Lanczos] {
        let s = Settings {
            method,
            ..Settings::default()
        };
        let t = modal_table::analyse(
            &m,
            Request::Band {
                lo_hz: f0 * 0.999,
                hi_hz: f0 * 1.001,
            },
            &s,
        )
        .unwrap();
        let at: Vec<usize> = (0..t.rows.len())
            .filter(|&i| rel(t.rows[i].frequency_hz, f0) < 1e-9)
            .collect();
        assert_eq!(at.len(), 2, "{method:?}: {:?}", freqs(&t));
        let (a, b) = (&t.vectors[at[0]], &t.vectors[at[1]]);
        assert!(t.system.m.bilinear(a, b).abs() < 1e-9);
    }
}

#[test]
fn device_on_a_node_or_inside_an_element_gives_the_same_modes() {
    let devices = "[[attachments]]\nposition = 2.1234\nmass = 0.404\nabsorber = { mass = 0.281, stiffness = 1000.0 }\n";
    let mut diffs = Vec::new();
    for elements in [40, 80, 160] {
        let aligned = bench(&format!("[mesh]\nelements = {elements}\n{devices}"));
        let inside = bench(&format!(
            "[mesh]\nelements = {elements}\nalign_to_devices = false\n{devices}"
        ));
        let (fa, fi) = (freqs(&lowest(&aligned, 10)), freqs(&lowest(&inside, 10)));
        let d = fa
            .iter()
            .zip(&fi)
            .map(|(a, b)| rel(*b, *a))
            .fold(0.0, f64::max);
        diffs.push(d);
    }
    // the difference is discretisation error: small, and shrinking with the mesh
    assert!(diffs[0] < 1e-3 && diffs[2] < 1e-5, "{diffs:?}");
    assert!(diffs[2] < diffs[0] / 8.0, "{diffs:?}");
}

#[test]
fn nodes_and_loops_of_the_bare_span_are_the_sine_nodes() {
    let t = lowest(&bench(""), 9);
    for r in &t.rows {
        let loop_len = 7.32 / r.n as f64;
        assert_eq!(r.nodes_m.len(), r.n - 1);
        for (j, x) in r.nodes_m.iter().enumerate() {
            assert!(
                (x - loop_len * (j + 1) as f64).abs() < 1e-6,
                "mode {} node {j}: {x}",
                r.n
            );
        }
        for (j, x) in r.antinodes_m.iter().enumerate() {
            assert!(
                (x - loop_len * (j as f64 + 0.5)).abs() < 1e-4,
                "mode {} antinode {j}: {x}",
                r.n
            );
        }
        assert!(r.loop_lengths_m.iter().all(|l| (l - loop_len).abs() < 2e-6));
        // modal mass of sin(nπx/L) scaled to unit peak: mL/2 (the peak converges as h⁶ on
        // the quintic, whose mesh is sized for the frequencies' h⁸: 8e-6 at mode 11)
        let mm = rel(r.modal_mass_kg, 0.3493 * 7.32 / 2.0);
        assert!(mm < 1e-5, "mode {}: modal mass {mm:.1e}", r.n);
    }
}

#[test]
fn modal_table_of_the_final_bench() {
    let m = Model::from_file(std::path::Path::new("models/bench-final.toml")).unwrap();
    let t = lowest(&m, 12);
    insta::assert_snapshot!(spanfe::report::modes_table(&m, &t));
}

#[test]
fn robot_model_lists_device_amplitudes() {
    let m = model(&format!(
        "{}\n{}",
        std::fs::read_to_string("models/bench-final.toml").unwrap(),
        ROBOT_AND_MASSES
    ));
    let t = lowest(&m, 6);
    for r in &t.rows {
        assert_eq!(r.devices.len(), 3);
        assert!(r
            .devices
            .iter()
            .all(|d| d.relative_amplitude.abs() <= 1.0 + 1e-9));
        assert!(r.devices[0].absorber_relative_amplitude.is_some());
        assert!(r.devices[1].absorber_relative_amplitude.is_none());
        assert!(r.string_hz.is_none() && r.beam_hz.is_none());
    }
}

#[test]
fn a_table_whose_estimate_exceeds_the_tolerance_says_it_is_not_certified_to_it() {
    // 12 fixed elements for 10 modes of the bench: far coarser than 1e-6 needs
    let coarse = bench("[mesh]\nelements = 12\ntolerance = 1e-6\n");
    let t = lowest(&coarse, 10);
    assert!(t.estimated_error() > 1e-6, "{}", t.estimated_error());
    // the estimate is honest here: the 10th mode's actual error exceeds the tolerance too
    let c = &coarse.conductor;
    let exact = analytic::pinned_beam_frequency_hz(
        10,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    );
    assert!(rel(t.rows[9].frequency_hz, exact) > 1e-6);
    assert!(!t.within_tolerance());
    let json = spanfe::report::modes_json(&coarse, &t);
    assert_eq!(json["mesh"]["within_tolerance"], false);
    assert!(spanfe::report::modes_table(&coarse, &t).contains("NOT within the tolerance 1.0e-6"));
    // the automatic mesh meets it, and says so
    let fine = bench("");
    let t = lowest(&fine, 10);
    assert!(t.within_tolerance(), "{}", t.estimated_error());
    let json = spanfe::report::modes_json(&fine, &t);
    assert_eq!(json["mesh"]["within_tolerance"], true);
    assert!(!spanfe::report::modes_table(&fine, &t).contains("NOT within"));
}
