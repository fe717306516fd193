//! A failed solve keeps its kind up to the caller, and the command line still says it in
//! one line with exit code 1 (bad input: exit code 2).

use spanfe::error::SolveErrorKind;
use spanfe::fe;
use spanfe::harmonic::Harmonic;
use spanfe::mesh::Mesh;
use spanfe::modal::{self, Request, Settings};
use spanfe::model::Model;
use spanfe::statics::{self, StaticSettings};
use std::process::Command;

/// An undamped pinned string of 1 m (T = 1 N, m = 1 kg/m) with a force, on 8 elements.
const STRING: &str = "[conductor]\nlength = 1.0\nmass_per_length = 1.0\ntension = 1.0\n\
                      flexural_rigidity = 0.0\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n\
                      [mesh]\nelements = 8\n[[forces]]\nposition = 0.3\namplitude = 1.0\nfrequency = 1.0\n";

fn string() -> Model {
    Model::from_toml_str(STRING, "string.toml").unwrap()
}

#[test]
fn more_modes_than_unknowns_is_a_count_mismatch() {
    let m = string();
    let sys = fe::discretise(&m, Mesh::uniform(1.0, 8)).unwrap();
    let err = modal::solve(&sys, Request::Lowest(100), &Settings::default()).unwrap_err();
    assert_eq!(
        err.kind,
        SolveErrorKind::CountMismatch {
            expected: 100,
            found: sys.len()
        },
        "{err}"
    );
}

#[test]
fn an_undamped_resonance_is_a_breakdown_with_its_row_up_to_the_command_line() {
    let m = string();
    // the command's mesh: 8 elements with a node at the force (the count is fixed, so the
    // frequency does not choose it)
    let sys = fe::discretise(&m, spanfe::harmonic::mesh_for(&m, 1.0).mesh).unwrap();
    let modes = modal::solve(&sys, Request::Lowest(1), &Settings::default()).unwrap();
    // K − ω²M at the discrete first eigenvalue, ω² to round-off
    let f = modes.modes[0].frequency_hz();
    let h = Harmonic::new(&m, &sys).unwrap();
    let err = h.solve(f).unwrap_err();
    let SolveErrorKind::Breakdown(b) = err.kind else {
        panic!("not a breakdown: {err:?}");
    };
    assert!(b.row < sys.len() && b.relative_pivot < 1e-13, "{b:?}");
    // the command line: one line, exit code 1, the same message
    let dir = std::env::temp_dir().join(format!("spanfe-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("string.toml");
    std::fs::write(&path, STRING).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args([
            "harmonic",
            path.to_str().unwrap(),
            "--frequency",
            &f.to_string(),
        ])
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    // one error line; the 1 N string also warns that its tension looks like a unit slip
    let errors = stderr
        .lines()
        .filter(|l| !l.contains(": warning: "))
        .count();
    assert_eq!(errors, 1, "{stderr}");
    assert!(stderr.contains(&err.reason), "{stderr}");
}

#[test]
fn a_static_solve_that_cannot_converge_says_so_by_kind() {
    let model = Model::from_toml_str(
        "[conductor]\nlength = 100.0\nmass_per_length = 1.5\ntension = 2000.0\n\
         axial_rigidity = 1e9\nflexural_rigidity = 0.0\n\
         [supports]\nleft = \"pinned\"\nright = \"pinned\"\n[gravity]\ng = 9.81\n",
        "cable.toml",
    )
    .unwrap();
    let settings = StaticSettings {
        max_iterations: 1,
        max_step_cuts: 2,
        ..StaticSettings::default()
    };
    let err = statics::solve(&model, Mesh::uniform(100.0, 100), &settings).unwrap_err();
    assert_eq!(err.kind, SolveErrorKind::NoConvergence, "{err}");
    // and through the door every command uses, with the default controls it converges
    assert!(fe::discretise(&model, Mesh::uniform(100.0, 100)).is_ok());
}

#[test]
fn a_mesh_beyond_the_cap_is_unresolved() {
    // a very long, very stiff span asked for a very high frequency
    let m = Model::from_toml_str(
        "[conductor]\nlength = 1000.0\nmass_per_length = 1.0\ntension = 1.0\n\
         flexural_rigidity = 1.0\n[supports]\nleft = \"clamped\"\nright = \"clamped\"\n\
         [mesh]\ntolerance = 1e-12\n",
        "long.toml",
    )
    .unwrap();
    let choice = spanfe::mesh::choose(&m, 1e4);
    let err = choice.require_resolved(&m).unwrap_err();
    assert_eq!(err.kind, SolveErrorKind::Unresolved, "{err}");
}
