//! The finite-element engine against the exact dynamic-stiffness solution
//! ([`spanfe::exact`]): natural frequencies, the mode count, and harmonic response, for
//! spans carrying point masses and absorbers at positions that are not special.

mod common;

use spanfe::banded::{BandLdl, BandMatrix, C64};
use spanfe::exact;
use spanfe::fe;
use spanfe::modal::{Request, Settings};
use spanfe::model::Model;
use spanfe::{mesh, modal_table};

/// (label, model text): pinned, clamped and mixed ends; masses, absorbers and robots (mass
/// and absorber together) off any symmetry point.
const CASES: [(&str, &str); 5] = [
    (
        "lab span, pinned–pinned",
        r#"
        [conductor]
        length = 7.32
        mass_per_length = 0.3493
        tension = 872.0
        diameter = 0.0144
        youngs_modulus = 71e9
        [supports]
        left = "pinned"
        right = "pinned"
        [[attachments]]
        position = 2.17
        mass = 0.383
        [[attachments]]
        position = 5.03
        absorber = { mass = 0.5, stiffness = 1200.0 }
        [[attachments]]
        position = 6.1
        mass = 1.1
        absorber = { mass = 0.25, stiffness = 5000.0, damping = 3.0 }
        "#,
    ),
    (
        "taut 30 m span, clamped–clamped",
        r#"
        [conductor]
        length = 30.0
        mass_per_length = 1.5
        tension = 20000.0
        flexural_rigidity = 400.0
        [supports]
        left = "clamped"
        right = "clamped"
        [[attachments]]
        position = 4.444
        mass = 2.5
        [[attachments]]
        position = 9.87
        absorber = { mass = 3.0, stiffness = 50000.0 }
        [[attachments]]
        position = 17.3
        mass = 7.0
        "#,
    ),
    (
        "stiff 12 m span, pinned–clamped",
        r#"
        [conductor]
        length = 12.0
        mass_per_length = 2.0
        tension = 3000.0
        flexural_rigidity = 2000.0
        [supports]
        left = "pinned"
        right = "clamped"
        [[attachments]]
        position = 1.9
        mass = 3.0
        absorber = { mass = 1.0, stiffness = 2000.0 }
        [[attachments]]
        position = 7.77
        absorber = { mass = 2.0, stiffness = 90000.0 }
        "#,
    ),
    (
        "untensioned beam, clamped–pinned",
        r#"
        [conductor]
        length = 5.0
        mass_per_length = 4.0
        tension = 0.0
        flexural_rigidity = 8000.0
        [supports]
        left = "clamped"
        right = "pinned"
        [[attachments]]
        position = 1.234
        mass = 2.0
        [[attachments]]
        position = 3.21
        mass = 1.0
        absorber = { mass = 1.5, stiffness = 30000.0 }
        "#,
    ),
    (
        "Drake-like 300 m span, clamped–clamped, damper and robot",
        r#"
        [conductor]
        length = 300.0
        mass_per_length = 1.628
        tension = 28000.0
        flexural_rigidity = 1500.0
        [supports]
        left = "clamped"
        right = "clamped"
        [[attachments]]
        name = "Stockbridge"
        position = 1.7
        mass = 1.5
        absorber = { mass = 2.0, stiffness = 800.0 }
        [[attachments]]
        name = "robot"
        position = 123.4
        mass = 30.0
        absorber = { mass = 5.0, stiffness = 300.0 }
        "#,
    ),
];

fn model(text: &str, label: &str) -> Model {
    Model::from_toml_str(text, label).unwrap()
}

fn fe_frequencies(model: &Model, n: usize) -> Vec<f64> {
    modal_table::analyse(model, Request::Lowest(n), &Settings::default())
        .unwrap()
        .rows
        .iter()
        .map(|r| r.frequency_hz)
        .collect()
}

/// A fixed element count for the cases whose automatic mesh does not reach 1e-6 (see
/// [`automatic_mesh_frequencies_agree_with_the_exact_solution_to_1e6`]), None otherwise.
const FINE_MESH: [Option<usize>; 5] = [None, Some(1000), None, None, Some(2000)];

/// Compares the lowest `MODES` FE and exact frequencies; returns the failures.
fn compare_frequencies(label: &str, md: &Model, tol: f64) -> Vec<String> {
    const MODES: usize = 15;
    let fe = fe_frequencies(md, MODES);
    let ex = exact::natural_frequencies_hz(md, MODES);
    assert_eq!(fe.len(), MODES, "{label}");
    assert_eq!(ex.len(), MODES, "{label}");
    let mut failures = Vec::new();
    let mut worst = 0.0f64;
    for (i, (a, b)) in fe.iter().zip(&ex).enumerate() {
        let rel = (a - b).abs() / b;
        worst = worst.max(rel);
        if rel > tol {
            failures.push(format!(
                "{label}: mode {}: FE {a:.12} Hz, exact {b:.12} Hz, rel {rel:.2e}",
                i + 1
            ));
        }
        // conforming elements with consistent mass: the FE frequencies are upper bounds
        if *a < b * (1.0 - 1e-9) {
            failures.push(format!("{label}: mode {}: FE {a} below exact {b}", i + 1));
        }
    }
    eprintln!("{label}: worst relative difference over {MODES} modes {worst:.2e}");
    failures
}

#[test]
fn fe_frequencies_converge_to_the_exact_solution_to_1e6() {
    let mut failures = Vec::new();
    for ((label, text), elements) in CASES.iter().zip(FINE_MESH) {
        let mut md = model(text, label);
        md.mesh.elements = elements;
        failures.extend(compare_frequencies(label, &md, 1e-6));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The engine's own mesh choice, as `spanfe modes` runs it, against the exact solution.
///
/// This test found that a mesh sized by wavelength alone misses the bending boundary
/// layers of width √(EI/T) at devices and clamps (errors up to 3e-4 on the Drake-like
/// span); the automatic mesh now grades into them (src/mesh.rs).
#[test]
fn automatic_mesh_frequencies_agree_with_the_exact_solution_to_1e6() {
    let mut failures = Vec::new();
    for (label, text) in CASES {
        failures.extend(compare_frequencies(label, &model(text, label), 1e-6));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn exact_count_matches_the_fe_spectrum_and_steps_at_each_root() {
    for (label, text) in CASES {
        let md = model(text, label);
        let fe = fe_frequencies(&md, 16);
        let ex = exact::natural_frequencies_hz(&md, 16);
        for i in 0..15 {
            // midway between FE modes i+1 and i+2 lie exactly i+1 exact modes
            let mid = 0.5 * (fe[i] + fe[i + 1]);
            assert_eq!(
                exact::count_below_hz(&md, mid),
                i + 1,
                "{label}: at {mid} Hz"
            );
            // and the count steps by exactly one across each exact root
            let f = ex[i];
            assert_eq!(exact::count_below_hz(&md, f * (1.0 - 1e-11)), i, "{label}");
            assert_eq!(
                exact::count_below_hz(&md, f * (1.0 + 1e-11)),
                i + 1,
                "{label}"
            );
        }
    }
}

/// FE harmonic response by a direct solve of [K + iη K_b + iωC − ω²M] u = f on the
/// engine's matrices, read at the attachments and at the force.
fn fe_harmonic(md: &Model, f_hz: f64, x_force: f64, loss_factor: f64) -> Vec<C64> {
    let mut with_force = md.clone();
    with_force.forces = vec![spanfe::model::Force {
        position_m: x_force,
        amplitude_n: 1.0,
        frequency_hz: f_hz,
    }];
    let choice = mesh::choose(&with_force, f_hz);
    let sys = fe::discretise(&with_force, choice.mesh.clone()).unwrap();
    // the bending stiffness on the same mesh and numbering, K_b = K_c(2 EI) − K_c(EI) (K_c
    // is linear in EI; a string, EI = 0, would be numbered with slope hinges at its devices)
    let mut stiffer = with_force.clone();
    stiffer.conductor.flexural_rigidity_nm2 *= 2.0;
    let sys_2 = fe::discretise(&stiffer, choice.mesh).unwrap();
    let omega = 2.0 * std::f64::consts::PI * f_hz;
    let band = BandMatrix::<C64>::from_terms(
        sys.k.pattern(),
        &[
            (&sys.k, C64::new(1.0, 0.0)),
            (&sys.m, C64::new(-omega * omega, 0.0)),
            (&sys.c_devices, C64::new(0.0, omega)),
            (&sys_2.k_conductor, C64::new(0.0, loss_factor)),
            (&sys.k_conductor, C64::new(0.0, -loss_factor)),
        ],
    );
    let ldl = BandLdl::factor(band).expect("FE harmonic factorisation");
    let mut u = vec![C64::new(0.0, 0.0); sys.len()];
    sys.forces[0].add_force(&mut u, C64::new(1.0, 0.0));
    ldl.solve_in_place(&mut u);
    sys.attachments
        .iter()
        .chain(&sys.forces)
        .map(|pc| pc.displacement(&u))
        .collect()
}

/// Element counts at which the FE harmonic response has converged to ~1e-7 (coarser
/// meshes miss the boundary layers at the devices and the force, finer ones lose digits to
/// the EI/h³ stiffness entries).
const HARMONIC_MESH: [usize; 5] = [500, 2000, 300, 200, 4000];

#[test]
fn fe_harmonic_response_converges_to_the_exact_solution() {
    let mut failures = Vec::new();
    for ((label, text), elements) in CASES.iter().zip(HARMONIC_MESH) {
        let mut md = model(text, label);
        md.mesh.elements = Some(elements);
        let length = md.conductor.length_m;
        let x_force = 0.5813 * length;
        let f = exact::natural_frequencies_hz(&md, 6);
        let mut points: Vec<f64> = md.attachments.iter().map(|a| a.position_m).collect();
        points.push(x_force);
        // between modes 4 and 5 without and with a loss factor, between modes 1 and 2 with
        // it, and quasi-static below mode 1
        let between45 = 0.5 * (f[3] + f[4]);
        for (f_hz, eta) in [
            (between45, 0.0),
            (between45, 0.05),
            (0.5 * (f[0] + f[1]), 0.05),
            (0.3 * f[0], 0.0),
        ] {
            let fe = fe_harmonic(&md, f_hz, x_force, eta);
            let ex = exact::harmonic_displacement(&md, f_hz, x_force, 1.0, &points, eta).unwrap();
            let scale = ex.iter().map(|z| z.abs()).fold(0.0, f64::max);
            let mut worst = 0.0f64;
            for (i, (a, b)) in fe.iter().zip(&ex).enumerate() {
                let d = (*a - *b).abs() / scale;
                worst = worst.max(d);
                if d > 1e-6 {
                    failures.push(format!(
                        "{label}, {f_hz} Hz, η = {eta}: point {i}: FE {a:?} vs exact {b:?}"
                    ));
                }
            }
            eprintln!("{label}: {f_hz:.4} Hz, η = {eta}: worst |Δw|/max|w| {worst:.2e}");
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Strings without bending (EI = 0) carrying one to three point masses and sometimes an
/// absorber, pinned or clamped at either end, at random: the lowest eight modes of the
/// default table against the exact dynamic stiffness. A device's node is a slope hinge
/// (`fe::dofs::hinged`), so each side is a smooth string solution, and a clamp holds no
/// slope on a string (it is a pin, as in the exact solution); every frequency is within the
/// tolerance and twice its printed estimate (before: up to 1e-2 off, with estimates of 1e-10
/// and less).
#[test]
fn strings_with_devices_meet_their_estimates_against_the_exact_roots() {
    let mut worst: f64 = 0.0;
    for seed in 0..40u64 {
        let mut r = common::Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
        let length = r.log_uniform(1.0, 500.0);
        let mass = r.log_uniform(0.1, 3.0);
        let tension = r.log_uniform(100.0, 1e5);
        let span_mass = mass * length;
        let f1 = (tension / mass).sqrt() / (2.0 * length);
        let mut devices = String::new();
        for _ in 0..1 + r.below(3) {
            let x = r.uniform(0.03, 0.97) * length;
            let m = r.log_uniform(0.01, 0.5) * span_mass;
            devices.push_str(&format!("[[attachments]]\nposition = {x}\nmass = {m}\n"));
        }
        if r.next() < 0.5 {
            let x = r.uniform(0.03, 0.97) * length;
            let ma = r.log_uniform(0.005, 0.1) * span_mass;
            let k = ma * (2.0 * std::f64::consts::PI * f1 * r.uniform(0.5, 6.0)).powi(2);
            devices.push_str(&format!(
                "[[attachments]]\nposition = {x}\nabsorber = {{ mass = {ma}, stiffness = {k} }}\n"
            ));
        }
        let ends = ["pinned", "clamped"];
        let (left, right) = (ends[r.below(2)], ends[r.below(2)]);
        let model = common::span(length, mass, tension, 0.0, left, right, &devices);
        let exact = exact::natural_frequencies_hz(&model, 8);
        let table = modal_table::analyse(&model, Request::Lowest(8), &Settings::default())
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert!(table.within_tolerance(), "seed {seed}");
        for (row, f) in table.rows.iter().zip(&exact) {
            let err = (row.frequency_hz / f - 1.0).abs();
            worst = worst.max(err / row.estimated_error.max(1e-13));
            assert!(
                err <= 1e-7 && err <= 2.0 * row.estimated_error + 1e-13,
                "seed {seed} mode {}: {} Hz, exact {f} Hz: error {err:.2e}, estimate {:.2e}",
                row.n,
                row.frequency_hz,
                row.estimated_error
            );
        }
    }
    eprintln!("worst error / estimate {worst:.2}");
}

/// Devices a hair apart on a string (EI = 0), and a mass a hair from a support: two masses,
/// or a mass and an absorber, 10⁻⁹ to 10⁻² m apart on a 20 m string, and a mass 10⁻⁹ to
/// 10⁻² m from the left pin, against the exact dynamic stiffness. Where the two share a
/// node (the mesh does not make an element micrometres long), only one of them has a slope
/// hinge there and the other's force sits off the node: the off-node term of the estimate
/// ([`mesh::off_node_length`]) must still bound what that costs.
#[test]
fn a_string_with_devices_a_hair_apart_meets_its_estimates() {
    let mut worst: f64 = 0.0;
    for gap in [1e-9, 1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2] {
        let cases = [
            format!(
                "[[attachments]]\nposition = 7.3\nmass = 2.0\n\
                 [[attachments]]\nposition = {}\nmass = 1.5\n",
                7.3 + gap
            ),
            format!("[[attachments]]\nposition = {gap}\nmass = 2.0\n"),
            format!(
                "[[attachments]]\nposition = 7.3\nmass = 2.0\n\
                 [[attachments]]\nposition = {}\nabsorber = {{ mass = 0.5, stiffness = 3000.0 }}\n",
                7.3 + gap
            ),
        ];
        for (case, devices) in cases.iter().enumerate() {
            let model = common::span(20.0, 1.0, 3000.0, 0.0, "pinned", "clamped", devices);
            let exact = exact::natural_frequencies_hz(&model, 8);
            let table = modal_table::analyse(&model, Request::Lowest(8), &Settings::default())
                .unwrap_or_else(|e| panic!("case {case}, gap {gap:e}: {e}"));
            assert!(table.within_tolerance(), "case {case}, gap {gap:e}");
            for (row, f) in table.rows.iter().zip(&exact) {
                let err = (row.frequency_hz / f - 1.0).abs();
                worst = worst.max(err / row.estimated_error.max(1e-11));
                assert!(
                    err <= 1e-7 && err <= 2.0 * row.estimated_error + 1e-11,
                    "case {case}, gap {gap:e}, mode {}: {} Hz, exact {f} Hz: error {err:.2e}, \
                     estimate {:.2e}",
                    row.n,
                    row.frequency_hz,
                    row.estimated_error
                );
            }
        }
    }
    eprintln!("worst error / estimate {worst:.2}");
}
