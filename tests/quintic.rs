//! The quintic element (`[mesh] element = "quintic"`): its convergence order against the
//! pinned beam's closed form, its frequencies against the exact solutions at the default
//! tolerance with the printed estimate bounding the actual error within 2×, and the key's
//! input errors.

mod common;

use common::{model, rel, span, spanfe};
use spanfe::analytic;
use spanfe::banded::{BandLdl, BandMatrix};
use spanfe::exact;
use spanfe::fe;
use spanfe::mesh::Mesh;
use spanfe::modal::{Request, Settings};
use spanfe::modal_table::{self, ModalTable};
use spanfe::model::Model;

const QUINTIC: &str = "[mesh]\nelement = \"quintic\"\n";

fn table(m: &Model, request: Request) -> ModalTable {
    modal_table::analyse(m, request, &Settings::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// Checks every mode of `t` against `exact` (Hz, by rank): the actual error is below the
/// mode's estimate, and the table's printed estimate is within 2× of the worst actual error.
/// Returns (worst actual, printed).
fn check_bound(t: &ModalTable, exact: impl Fn(usize) -> f64, what: &str) -> (f64, f64) {
    let (worst, printed) = common::estimates_bound(t, exact, what, 2.0);
    // at the default tolerance
    assert!(worst <= 1e-7, "{what}: worst actual {worst:e}");
    (worst, printed)
}

/// The exact clamped–clamped frequencies (Hz) of `m`'s conductor, by mode number.
fn clamped_exact(m: &Model) -> impl Fn(usize) -> f64 + '_ {
    let c = &m.conductor;
    move |n| {
        analytic::clamped_beam_frequency_hz(
            n,
            c.length_m,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        )
    }
}

#[test]
fn clamped_rig_estimates_bound_the_actual_error_within_two() {
    let rig = span(12.0, 1.0, 3000.0, 60.0, "clamped", "clamped", QUINTIC);
    let exact = clamped_exact(&rig);
    for n in 1..=12 {
        check_bound(
            &table(&rig, Request::Lowest(n)),
            &exact,
            &format!("rig --count {n}"),
        );
    }
}

#[test]
fn drake_band_estimate_bounds_the_actual_error_within_two() {
    let drake = span(300.0, 1.628, 28000.0, 1500.0, "clamped", "clamped", QUINTIC);
    let exact = clamped_exact(&drake);
    let t = table(
        &drake,
        Request::Band {
            lo_hz: 3.0,
            hi_hz: 150.0,
        },
    );
    check_bound(&t, exact, "Drake --band 3:150");
}

/// The bench with the robot (`models/bench-final-robot.toml`: an in-span mass carrying an
/// absorber), pinned as shipped and clamped: against the exact dynamic-stiffness solution of
/// the same model.
#[test]
fn bench_with_robot_estimate_bounds_the_actual_error_within_two() {
    let mut m = Model::from_file(std::path::Path::new("models/bench-final-robot.toml")).unwrap();
    m.mesh.element = Some(spanfe::element::Kind::Quintic);
    for clamped in [false, true] {
        if clamped {
            m.left = spanfe::model::Support::Clamped;
            m.right = spanfe::model::Support::Clamped;
        }
        let t = table(&m, Request::Lowest(12));
        let ex = exact::natural_frequencies_hz(&m, 12);
        check_bound(
            &t,
            |n| ex[n - 1],
            &format!("bench + robot, clamped {clamped}"),
        );
    }
}

/// The relative error of mode `n` of a pinned span (bending-dominated: T small against
/// EI (nπ/L)²) on `elements` quintic elements, against the closed form.
fn pinned_error(elements: usize, n: usize) -> f64 {
    let m = span(
        12.0,
        1.0,
        10.0,
        60.0,
        "pinned",
        "pinned",
        &format!("{QUINTIC}elements = {elements}\n"),
    );
    let t = table(&m, Request::Lowest(n));
    let exact = analytic::pinned_beam_frequency_hz(n, 12.0, 10.0, 60.0, 1.0);
    rel(t.rows[n - 1].frequency_hz, exact)
}

/// The frequency error falls as h⁸: measured order in [7.5, 8.5] on halving h, for a mode
/// whose strain energy is 79 % bending (EI k² = 60 (3π/12)² = 37 N against T = 10 N).
#[test]
fn bending_mode_converges_at_order_eight() {
    let errs: Vec<f64> = [4, 8, 16].iter().map(|&e| pinned_error(e, 3)).collect();
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(
            (7.5..=8.5).contains(&order),
            "errors {errs:?}: order {order}"
        );
    }
    assert!(errs[2] < 1e-9, "{errs:?}");
}

/// Nodes, antinodes and loops read from the quintic's own polynomial, zero crossings and
/// extrema inside elements: a pinned span's mode n has its nodes at jL/n.
#[test]
fn shape_features_are_read_inside_quintic_elements() {
    let m = span(
        12.0,
        1.0,
        3000.0,
        60.0,
        "pinned",
        "pinned",
        &format!("{QUINTIC}elements = 7\n"),
    );
    let t = table(&m, Request::Lowest(5));
    for r in &t.rows {
        assert_eq!(r.nodes_m.len(), r.n - 1, "mode {}", r.n);
        for (j, x) in r.nodes_m.iter().enumerate() {
            let want = 12.0 * (j + 1) as f64 / r.n as f64;
            assert!((x - want).abs() < 1e-3, "mode {}: node {x} vs {want}", r.n);
        }
        for (j, x) in r.antinodes_m.iter().enumerate() {
            let want = 12.0 * (j as f64 + 0.5) / r.n as f64;
            assert!(
                (x - want).abs() < 2e-3,
                "mode {}: antinode {x} vs {want}",
                r.n
            );
        }
    }
}

/// A point mass and a force inside an element (off the nodes) couple through the quintic's
/// functions, bubbles included; the energy in curvature form equals uᵀKu.
#[test]
fn devices_couple_and_energies_read_through_the_quintic() {
    let m = model(&format!(
        "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
         flexural_rigidity = 150.0\n[supports]\nleft = \"pinned\"\nright = \"clamped\"\n\
         {QUINTIC}[[attachments]]\nposition = 1.3\nmass = 0.404\n\
         absorber = {{ mass = 0.281, stiffness = 1000.0, damping = 0.1 }}\n"
    ));
    let sys = fe::discretise(&m, Mesh::uniform(7.32, 10)).unwrap();
    // (w, θ) at 11 nodes, less w at both ends and θ at the clamp, 2 bubbles × 10, 1 absorber
    assert_eq!(sys.len(), 22 - 3 + 20 + 1);
    let v: Vec<f64> = (0..sys.len()).map(|i| ((i * 7 + 3) as f64).sin()).collect();
    let (e, xi) = sys.mesh.locate(1.3);
    assert!(xi > 0.1 && xi < 0.9, "off the nodes: {xi}");
    let (w, _, _) = sys.field_at(&v, e, xi);
    assert!((sys.displacement_at(&v, 1.3) - w).abs() < 1e-14);
    let y = v[sys.dofs.absorber[0].unwrap()];
    let dm = sys.m.bilinear(&v, &v) - sys.m_conductor.bilinear(&v, &v);
    let kinetic = 0.404 * w * w + 0.281 * y * y;
    assert!(rel(dm, kinetic) < 1e-12, "{dm} vs {kinetic}");
    let dk = sys.k.bilinear(&v, &v) - sys.k_conductor.bilinear(&v, &v);
    assert!(rel(dk, 1000.0 * (y - w).powi(2)) < 1e-9, "{dk}");
    let energy = sys.stiffness_energy(&v);
    assert!(rel(energy, sys.k.bilinear(&v, &v)) < 1e-10, "{energy}");
    // the field is the element's quintic: w(ξ) from the shape functions at a second point
    let (w2, s2, c2) = sys.field_at(&v, 4, 0.37);
    let d = 1e-5;
    let (wp, _, _) = sys.field_at(&v, 4, 0.37 + d);
    let (wm, _, _) = sys.field_at(&v, 4, 0.37 - d);
    let h = sys.mesh.element_length(4);
    assert!(((wp - wm) / (2.0 * d * h) - s2).abs() < 1e-7 * s2.abs().max(1.0));
    assert!(((wp - 2.0 * w2 + wm) / (d * d * h * h) - c2).abs() < 1e-3 * c2.abs().max(1.0));
}

/// Against the exact harmonic response: a force on a node, read at stations inside elements
/// (one in the clamp's layer), converging as the mesh is refined.
#[test]
fn harmonic_response_between_nodes_matches_the_exact_solution() {
    let xs = [0.05, 0.61, 1.234, 2.9, 4.4, 6.1, 7.3];
    let worst = |elements: usize| -> f64 {
        let m = model(&format!(
            "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
             flexural_rigidity = 150.0\n[supports]\nleft = \"clamped\"\nright = \"pinned\"\n\
             {QUINTIC}elements = {elements}\n\
             [[forces]]\nposition = 3.0\namplitude = 1.0\nfrequency = 17.0\n"
        ));
        let choice = spanfe::mesh::choose(&m, 17.0);
        let sys = fe::discretise(&m, choice.mesh).unwrap();
        let omega2 = (2.0 * std::f64::consts::PI * 17.0f64).powi(2);
        let band =
            BandMatrix::<f64>::from_terms(sys.k.pattern(), &[(&sys.k, 1.0), (&sys.m, -omega2)]);
        let ldl = BandLdl::factor(band).unwrap();
        let mut u = vec![0.0; sys.len()];
        sys.forces[0].add_force(&mut u, 1.0);
        ldl.solve_in_place(&mut u);
        let ex = exact::harmonic_displacement(&m, 17.0, 3.0, 1.0, &xs, 0.0).unwrap();
        let peak = ex.iter().map(|z| z.abs()).fold(0.0, f64::max);
        xs.iter()
            .zip(&ex)
            .map(|(x, z)| (sys.displacement_at(&u, *x) - z.re).abs() / peak)
            .fold(0.0, f64::max)
    };
    let (coarse, fine) = (worst(20), worst(40));
    assert!(fine < 1e-6, "40 elements: {fine:e}");
    // pointwise w converges at least as h⁶
    assert!(
        coarse / fine > 40.0,
        "20 → 40 elements: {coarse:e} → {fine:e}"
    );
}

/// The key's input errors: one line naming `mesh.element`, exit code 2.
#[test]
fn element_key_input_errors() {
    let dir = std::env::temp_dir().join(format!("spanfe-quintic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
                flexural_rigidity = 150.0\naxial_rigidity = 1e7\n\
                [supports]\nleft = \"pinned\"\nright = \"pinned\"\n";
    let cases = [
        ("[mesh]\nelement = \"quartic\"\n", "unknown element \"quartic\""),
        ("[mesh]\nelement = 5\n", ""),
        (
            "[mesh]\nelement = \"quintic\"\nalign_to_devices = false\n\
             [[attachments]]\nposition = 2.0\nmass = 0.4\n",
            "off the nodes",
        ),
        (
            "[mesh]\nelement = \"quintic\"\n[[attachments]]\nposition = 1.0\n\
             stockbridge = { clamp_mass = 0.3532, arms = [\n\
             { length = 0.157, messenger_flexural_rigidity = 4.903, loss_factor = 0.1, messenger_mass_per_length = 0.7683, mass = 0.8633 },\n\
             { length = 0.113, messenger_flexural_rigidity = 4.903, loss_factor = 0.1, messenger_mass_per_length = 0.7683, mass = 0.7652 },\n\
             ] }\n",
            "Stockbridge",
        ),
    ];
    for (k, (extra, why)) in cases.iter().enumerate() {
        let path = dir.join(format!("case{k}.toml"));
        std::fs::write(&path, format!("{base}{extra}")).unwrap();
        let p = path.to_str().unwrap();
        let (code, _, err) = spanfe(&["modes", p, "--count", "3"]);
        assert_eq!(code, 2, "case {k}: {err}");
        let line = err.trim();
        assert_eq!(line.lines().count(), 1, "case {k}: {err}");
        assert!(line.contains("mesh.element"), "case {k}: {line}");
        assert!(line.contains(why), "case {k}: {line}");
    }
    // the two spellings accepted
    for name in ["cubic", "quintic"] {
        let path = dir.join(format!("{name}.toml"));
        std::fs::write(&path, format!("{base}[mesh]\nelement = \"{name}\"\n")).unwrap();
        let (code, out, err) = spanfe(&["modes", path.to_str().unwrap(), "--count", "3"]);
        assert_eq!(code, 0, "{name}: {err}");
        // the table and the JSON say which element ran
        let label = if name == "cubic" {
            " Hermite elements"
        } else {
            " quintic Hermite elements"
        };
        let mesh_line = out.lines().find(|l| l.starts_with("mesh: ")).unwrap();
        assert!(mesh_line.contains(label), "{name}: {mesh_line}");
        let json = dir.join(format!("{name}.json"));
        let (code, _, err) = spanfe(&[
            "modes",
            path.to_str().unwrap(),
            "--count",
            "3",
            "--output",
            json.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{name}: {err}");
        let text = std::fs::read_to_string(&json).unwrap();
        assert!(
            text.contains(&format!("\"element\": \"{name}\"")),
            "{name}: {text}"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_element_option_overrides_the_file_and_is_checked_against_the_model() {
    // --element quintic on a shipped cubic model: the same mesh as the key in the file
    let (code, out, err) = spanfe(&[
        "modes",
        "models/bench-final.toml",
        "--count",
        "5",
        "--element",
        "quintic",
    ]);
    assert_eq!(code, 0, "{err}");
    let mesh_line = out.lines().find(|l| l.starts_with("mesh: ")).unwrap();
    assert!(
        mesh_line.contains("quintic Hermite elements"),
        "{mesh_line}"
    );
    // the quintic on a sagged model is its frame element (tests/sagged_quintic.rs)
    let (code, out, err) = spanfe(&[
        "modes",
        "models/bench-final-gravity.toml",
        "--count",
        "5",
        "--element",
        "quintic",
    ]);
    assert_eq!(code, 0, "{err}");
    let mesh_line = out.lines().find(|l| l.starts_with("mesh: ")).unwrap();
    assert!(mesh_line.contains("quintic"), "{mesh_line}");
    // a name that is no element: one line, exit 2
    let (code, _, err) = spanfe(&["modes", "models/bench-final.toml", "--element", "quartic"]);
    assert_eq!(code, 2, "{err}");
    let line = err.trim();
    assert_eq!(line.lines().count(), 1, "{line}");
    assert!(
        line.contains("--element") && line.contains("expected auto, cubic or quintic"),
        "{line}"
    );
}
