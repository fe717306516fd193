//! Longitudinal modes of a sagged span: the axial field is quadratic in the mass as in the
//! stiffness (the element's bubble is an unknown), and the error estimate holds for them at
//! clamps, where the dynamic tension bends the boundary layer through its static curvature.
//!
//! The reference is the same model on a far finer uniform mesh (errors fall as h⁴, so
//! 16 000 elements are ≈ 10⁻⁹ from the limit where the tested meshes are 10⁻⁸ … 10⁻⁵).

use spanfe::modal::{Request, Settings};
use spanfe::modal_table::{self, ModeRow};
use spanfe::model::Model;

/// ACSR Drake on 300 m at 28 kN, with gravity: its lowest longitudinal mode sits at
/// 7.72 Hz beside the transverse in-plane mode at 7.68 Hz.
fn drake(supports: &str, mesh: &str) -> Model {
    Model::from_toml_str(
        &format!(
            "[conductor]\nlength = 300.0\nmass_per_length = 1.628\ntension = 28000.0\n\
             flexural_rigidity = 1500.0\naxial_rigidity = 3.5e7\n\
             [supports]\nleft = \"{supports}\"\nright = \"{supports}\"\n\
             [gravity]\ng = 9.81\n{mesh}"
        ),
        "drake-gravity.toml",
    )
    .unwrap()
}

fn band(model: &Model, lo: f64, hi: f64) -> Vec<ModeRow> {
    let req = Request::Band {
        lo_hz: lo,
        hi_hz: hi,
    };
    modal_table::analyse(model, req, &Settings::default())
        .unwrap()
        .rows
}

/// (the longitudinal row, the transverse one) of the 7.6–7.8 Hz band.
fn pair(rows: &[ModeRow]) -> (&ModeRow, &ModeRow) {
    assert_eq!(rows.len(), 2, "two modes in 7.6–7.8 Hz");
    let axial = |r: &ModeRow| r.axial_energy_fraction.unwrap();
    let (a, t) = if axial(&rows[0]) > axial(&rows[1]) {
        (&rows[0], &rows[1])
    } else {
        (&rows[1], &rows[0])
    };
    assert!(
        axial(a) > 0.95 && axial(t) < 0.01,
        "{} {}",
        axial(a),
        axial(t)
    );
    (a, t)
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn a_pinned_longitudinal_mode_converges_like_the_transverse_ones() {
    // with the bubble condensed the axial field was linear in the mass, and this mode was
    // (kh)²/24 = 4.1e-7 off on 1000 elements; quadratic, it is 3e-11 off
    let reference = band(&drake("pinned", "[mesh]\nelements = 8000\n"), 7.6, 7.8);
    let coarse = band(&drake("pinned", "[mesh]\nelements = 1000\n"), 7.6, 7.8);
    let ((ra, rt), (ca, ct)) = (pair(&reference), pair(&coarse));
    let (ea, et) = (
        rel(ca.frequency_hz, ra.frequency_hz),
        rel(ct.frequency_hz, rt.frequency_hz),
    );
    println!("pinned, 1000 elements: longitudinal {ea:.2e}, transverse {et:.2e}");
    assert!(ea < 1e-9, "longitudinal {ea:.2e}");
    assert!(et < 1e-8, "transverse {et:.2e}");
    assert!(ea <= ca.estimated_error && et <= ct.estimated_error);
}

#[test]
fn at_clamps_the_estimate_bounds_the_longitudinal_mode() {
    // uniform meshes from h = 0.3 m (longer than ℓ_b = 0.23 m) to 0.075 m: the estimate
    // was 7–13 times below the actual error of the longitudinal mode; it must bound it,
    // and not by more than the factor it allows the transverse modes (2.5)
    let reference = band(&drake("clamped", "[mesh]\nelements = 16000\n"), 7.6, 7.8);
    let (ra, rt) = pair(&reference);
    for n in [1000, 2000, 4000] {
        let rows = band(
            &drake("clamped", &format!("[mesh]\nelements = {n}\n")),
            7.6,
            7.8,
        );
        let (a, t) = pair(&rows);
        for (name, row, r) in [("longitudinal", a, ra), ("transverse", t, rt)] {
            let actual = rel(row.frequency_hz, r.frequency_hz);
            let ratio = row.estimated_error / actual;
            println!("{n} elements, {name}: actual {actual:.2e}, estimate/actual {ratio:.2}");
            assert!(
                (1.0..=2.5).contains(&ratio),
                "{n} elements, {name}: actual {actual:.2e}, estimate {:.2e}",
                row.estimated_error
            );
        }
    }
}

#[test]
fn the_automatic_mesh_meets_the_tolerance_on_longitudinal_modes() {
    // the default tolerance 1e-7 on a band with a longitudinal mode of a clamped sagged
    // span: it was certified 3.1e-7 off
    let model = drake("clamped", "");
    let rows = band(&model, 6.0, 9.0);
    let reference = band(&drake("clamped", "[mesh]\nelements = 16000\n"), 6.0, 9.0);
    assert_eq!(rows.len(), reference.len());
    for (row, r) in rows.iter().zip(&reference) {
        let actual = rel(row.frequency_hz, r.frequency_hz);
        assert!(
            actual <= row.estimated_error && actual <= model.mesh.tolerance,
            "mode {} at {:.4} Hz (axial share {:.3}): actual {actual:.2e}, estimate {:.2e}",
            row.n,
            row.frequency_hz,
            row.axial_energy_fraction.unwrap(),
            row.estimated_error
        );
    }
}
