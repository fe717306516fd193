//! The command line as a user meets it: exit codes, one-line errors, outputs.

mod common;
use common::spanfe;

fn temp_model(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("spanfe-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const GOOD: &str = "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\nflexural_rigidity = 150.0\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n";

#[test]
fn modes_prints_the_table_and_json_follows_the_contract() {
    let (code, out, _) = spanfe(&["modes", "models/bench-final.toml"]);
    assert_eq!(code, 0);
    assert!(out.contains("f [Hz]") && out.contains("3.46645"));
    let (code, out, _) = spanfe(&[
        "modes",
        "models/bench-final.toml",
        "--band",
        "3:25",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 5);
    assert_eq!(modes[0]["n"], 1);
    assert!(modes[3]["nodes_m"].as_array().unwrap().len() == 3);
    assert!(modes[3]["loop_lengths_m"].as_array().unwrap().len() == 4);
    assert!(modes[3]["antinodes_m"].as_array().unwrap().len() == 4);
    assert!(v["dofs"].as_u64().unwrap() > 0);
    assert_eq!(v["certificate"]["certified"], true);
    assert_eq!(v["certificate"]["expected"], 5);
}

#[test]
fn csv_has_one_row_per_mode() {
    let (code, out, _) = spanfe(&[
        "modes",
        "models/bench-final-robot.toml",
        "--count",
        "4",
        "--format",
        "csv",
    ]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 5);
    assert!(
        lines[0].starts_with("n,frequency_hz,") && lines[0].contains("robot_relative_amplitude")
    );
}

#[test]
fn bad_model_files_get_one_line_naming_file_and_key_with_exit_2() {
    let cases = [
        (GOOD.replace("tension = 872.0", "tension = -1.0"), "conductor.tension"),
        (GOOD.replace("length = 7.32", "length = 0"), "conductor.length"),
        (GOOD.replace("tension = 872.0", "tension = 872.0\ncolour = \"red\""), "conductor.colour"),
        (format!("{GOOD}[[attachments]]\nposition = 9.0\nmass = 0.1\n"), "attachments[1].position"),
        (format!("{GOOD}[[attachments]]\nposition = 1.0\nabsorber = {{ mass = 0.1, stiffness = -5 }}\n"), "attachments[1].absorber.stiffness"),
        (format!("{GOOD}[[attachments]]\nposition = 1.0\nabsorber = {{ mass = 0.1, stiffness = 5, damping = -1 }}\n"), "attachments[1].absorber.damping"),
        (format!("{GOOD}[[attachments]]\nposition = 1.0\n"), "attachments[1].mass"),
        (GOOD.replace("right = \"pinned\"", "right = \"welded\""), "supports.right"),
        (GOOD.replace("[supports]\nleft = \"pinned\"\nright = \"pinned\"\n", ""), "supports"),
        (GOOD.replace("flexural_rigidity = 150.0", "flexural_rigidity = 0.0").replace("tension = 872.0", "tension = 0.0"), "conductor.tension"),
        (GOOD.replace("tension = 872.0", "tension = \"high\""), "conductor.tension"),
        (format!("{GOOD}[mesh]\nelements = 0\n"), "mesh.elements"),
    ];
    for (text, key) in cases {
        let p = temp_model("bad.toml", &text);
        let (code, out, err) = spanfe(&["modes", p.to_str().unwrap()]);
        assert_eq!(code, 2, "{key}: {err}");
        assert!(out.is_empty());
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(
            err.contains("bad.toml") && err.contains(key),
            "want {key}: {err}"
        );
    }
}

#[test]
fn syntax_errors_give_line_and_column() {
    let p = temp_model(
        "syntax.toml",
        "[conductor]\nlength = 7.32\nmass_per_length = = 3\n",
    );
    let (code, _, err) = spanfe(&["modes", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("syntax.toml:3:"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1);
}

#[test]
fn bad_arguments_exit_2() {
    for args in [
        vec!["modes"],
        vec!["modes", "models/bench-final.toml", "--band", "20:3"],
        vec!["modes", "models/bench-final.toml", "--count", "0"],
        vec![
            "modes",
            "models/bench-final.toml",
            "--count",
            "3",
            "--band",
            "1:2",
        ],
        vec!["modes", "models/bench-final.toml", "--wibble", "1"],
        vec!["modes", "models/bench-final.toml", "--format", "xml"],
        vec!["modes", "no/such/file.toml"],
        vec!["frobnicate"],
    ] {
        let (code, _, err) = spanfe(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}

#[test]
fn output_files_are_written_whole() {
    let dir = std::env::temp_dir().join(format!("spanfe-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("modes.json");
    let (code, stdout, _) = spanfe(&[
        "modes",
        "models/bench-final.toml",
        "--format",
        "json",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0);
    assert!(stdout.is_empty());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["modes"].as_array().unwrap().len(), 12);
    // no temporary file is left beside it
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
    // an unwritable destination is an error, and nothing is written
    let (code, _, err) = spanfe(&[
        "modes",
        "models/bench-final.toml",
        "--output",
        "/nonexistent-dir/x.json",
    ]);
    assert_eq!(code, 2, "{err}");
}

#[test]
fn asking_for_more_modes_than_unknowns_is_a_failed_solve() {
    let p = temp_model("tiny.toml", &format!("{GOOD}[mesh]\nelements = 2\n"));
    let (code, _, err) = spanfe(&["modes", p.to_str().unwrap(), "--count", "50"]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("solve failed"));
}

#[test]
fn a_mesh_the_engine_cannot_afford_is_a_failed_solve_not_a_coarse_answer() {
    // a 30 km span up to 150 Hz at the default 1e-7 needs far more than MAX_ELEMENTS
    let long = GOOD.replace("length = 7.32", "length = 30000.0")
        + "[[forces]]\nposition = 100.0\namplitude = 1.0\nfrequency = 140.0\n";
    let p = temp_model("long.toml", &long);
    let p = p.to_str().unwrap();
    for args in [vec!["modes", p, "--band", "100:150"], vec!["harmonic", p]] {
        let (code, _, err) = spanfe(&args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains("more than 200000 elements"), "{err}");
        // one error line (the model's 1200 m span may add unit-slip warnings before it)
        let errors = err.lines().filter(|l| !l.contains(": warning: ")).count();
        assert_eq!(errors, 1, "{err}");
    }
    // loosening the tolerance makes it affordable
    let loose = temp_model("loose.toml", &format!("{long}[mesh]\ntolerance = 1e-2\n"));
    let (code, _, err) = spanfe(&["harmonic", loose.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}
