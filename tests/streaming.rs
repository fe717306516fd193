//! The modal table read slice by slice: without its vectors it has the same rows, its JSON
//! streamed to the output is the same bytes, and its memory estimate does not grow as
//! modes × unknowns.

mod common;

use spanfe::budget;
use spanfe::modal::{Method, Request, Settings};
use spanfe::modal_table::{self, ModalTable};
use spanfe::model::Model;

fn shipped(name: &str) -> Model {
    let path = format!("{}/models/{name}", env!("CARGO_MANIFEST_DIR"));
    Model::from_file(std::path::Path::new(&path)).unwrap()
}

fn analyse(m: &Model, request: Request, keep_vectors: bool) -> ModalTable {
    let settings = Settings {
        keep_vectors,
        ..Settings::default()
    };
    modal_table::analyse(m, request, &settings).unwrap()
}

/// Every row, bit for bit, whether the vectors are kept or dropped slice by slice; the
/// certificate and the solve's shape too.
#[test]
fn dropping_the_vectors_changes_no_row() {
    let cases = [
        (
            shipped("bench-final-robot.toml"),
            Request::Band {
                lo_hz: 3.0,
                hi_hz: 150.0,
            },
        ),
        (
            shipped("drake-300m.toml"),
            Request::Band {
                lo_hz: 3.0,
                hi_hz: 40.0,
            },
        ),
        (
            shipped("bench-final-gravity.toml"),
            // (to 300 Hz: more than one slice's worth of modes)
            Request::Band {
                lo_hz: 3.0,
                hi_hz: 300.0,
            },
        ),
    ];
    for (model, request) in &cases {
        let kept = analyse(model, *request, true);
        let dropped = analyse(model, *request, false);
        assert!(kept.slices > 1, "{}: one slice only", model.source);
        assert_eq!(kept.vectors.len(), kept.rows.len(), "{}", model.source);
        assert!(dropped.vectors.is_empty(), "{}", model.source);
        assert_eq!(kept.rows, dropped.rows, "{}", model.source);
        assert_eq!(kept.certificate, dropped.certificate, "{}", model.source);
        assert_eq!(kept.slices, dropped.slices, "{}", model.source);
        assert_eq!(kept.mesh.mesh, dropped.mesh.mesh, "{}", model.source);
    }
}

/// The streamed JSON is byte for byte the document [`spanfe::report::modes_json`] prints,
/// with rows and devices, and with no rows at all.
#[test]
fn the_streamed_json_is_the_document() {
    let robot = shipped("bench-final-robot.toml");
    let cases = [
        analyse(&robot, Request::Lowest(12), false),
        analyse(
            &robot,
            Request::Band {
                lo_hz: 1000.0,
                hi_hz: 1000.5,
            },
            false,
        ),
    ];
    assert!(cases[1].rows.is_empty(), "the second band should be empty");
    for t in &cases {
        let mut want = serde_json::to_string_pretty(&spanfe::report::modes_json(&robot, t))
            .expect("JSON of plain data");
        want.push('\n');
        let mut got = Vec::new();
        spanfe::report::write_modes_json(&mut got, &robot, t).unwrap();
        assert_eq!(String::from_utf8(got).unwrap(), want);
    }
}

/// Condor on 1200 m, 3–150 Hz (1 769 modes on about 10⁵ unknowns): with every vector kept
/// the job is past the memory limit; read slice by slice it is well inside, and its
/// estimate grows with the span as unknowns (and the rows' lists), not as modes × unknowns.
#[test]
fn the_estimate_of_a_table_without_vectors_is_flat_in_the_modes() {
    // on the cubic (10⁵ unknowns at 1200 m): the quintic's 1.8·10⁴ keep every vector
    // within the limit
    let condor = |length: f64| {
        common::span(
            length,
            1.522,
            25000.0,
            1500.0,
            "clamped",
            "clamped",
            "[mesh]\nelement = \"cubic\"\n",
        )
    };
    let band = Request::Band {
        lo_hz: 3.0,
        hi_hz: 150.0,
    };
    let long = condor(1200.0);
    let kept = budget::modes_with(&long, band, Method::Auto, true).unwrap();
    let streamed = budget::modes_with(&long, band, Method::Auto, false).unwrap();
    assert!(kept.memory_bytes > budget::MAX_MEMORY_BYTES, "{kept:?}");
    assert!(
        streamed.memory_bytes < budget::MAX_MEMORY_BYTES / 3.0,
        "{streamed:?}"
    );
    // four times the span: four times the unknowns and modes; kept vectors grow 16-fold
    let short = condor(300.0);
    let (k1, s1) = (
        budget::modes_with(&short, band, Method::Auto, true).unwrap(),
        budget::modes_with(&short, band, Method::Auto, false).unwrap(),
    );
    assert!(
        kept.memory_bytes / k1.memory_bytes > 12.0,
        "{k1:?} {kept:?}"
    );
    assert!(
        streamed.memory_bytes / s1.memory_bytes < 8.0,
        "{s1:?} {streamed:?}"
    );
}
