//! The validation catalogue under `validation/`: every asserted comparison passes, and the
//! whole report is a snapshot, so any change in a number is a reviewed diff.

use spanfe::validation::{self, Verdict};
use std::path::Path;

#[test]
fn catalogue_passes_and_matches_its_snapshot() {
    let dirs = validation::catalogue(Path::new("validation")).unwrap();
    assert!(dirs.len() >= 6, "catalogue has {} cases", dirs.len());
    let mut rows = Vec::new();
    for d in &dirs {
        let case = validation::load_case(d).unwrap_or_else(|e| panic!("{e}"));
        rows.extend(validation::run_case(&case).unwrap_or_else(|e| panic!("{e}")));
    }
    let failed: Vec<_> = rows.iter().filter(|r| r.verdict == Verdict::Fail).collect();
    assert!(failed.is_empty(), "{failed:#?}");
    // measured comparisons are reported, never silently dropped
    assert!(rows
        .iter()
        .any(|r| r.reference == "measured" && r.verdict == Verdict::Reported));
    // snapshot with differences rounded to 2 significant digits: round-off-level values
    // (< 1e-9) are shown as such, so the snapshot does not depend on the last bits
    let shown: Vec<String> = rows
        .iter()
        .map(|r| {
            let d = if r.difference.abs() < 1e-9 {
                "<1e-9".to_string()
            } else {
                format!("{:+.1e}", r.difference)
            };
            format!(
                "{} {} {}: engine {:.6} ref {:.6} diff {d} {}",
                r.case,
                r.quantity,
                r.reference,
                r.engine,
                r.expected,
                r.verdict.as_str()
            )
        })
        .collect();
    insta::assert_snapshot!(shown.join("\n"));
}

#[test]
fn a_case_without_a_reason_for_its_tolerance_is_rejected() {
    let dir = std::env::temp_dir().join(format!("spanfe-case-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("model.toml"),
        std::fs::read_to_string("validation/pure-string-limit/model.toml").unwrap(),
    )
    .unwrap();
    std::fs::write(
        dir.join("case.toml"),
        "title = \"t\"\nmodel = \"model.toml\"\nmodes = 2\n[[reference]]\nlabel = \"x\"\nformula = \"string\"\nsource = \"s\"\ntolerance = 1e-6\n",
    )
    .unwrap();
    let err = validation::load_case(&dir).unwrap_err();
    assert_eq!(err.key, "reference[1].reason");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_report_has_a_section_and_a_well_formed_plot_per_case() {
    let out = std::env::temp_dir().join(format!("spanfe-report-{}", std::process::id()));
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args(["validate", "--report", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(status.status.success());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for d in validation::catalogue(Path::new("validation")).unwrap() {
        let name = d.file_name().unwrap().to_string_lossy().into_owned();
        assert!(md.contains(&format!("## {name}\n")), "{name} missing");
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        spanfe::plot::check_well_formed(&svg).unwrap();
        let case = validation::load_case(&d).unwrap();
        let y = case
            .study
            .as_ref()
            .map_or("frequency [Hz]", |sc| sc.quantity.as_str());
        assert!(svg.contains(y), "{name}: no axis label {y}");
    }
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn a_study_case_takes_a_numeric_column_and_nothing_of_a_mode_case() {
    let dir = std::env::temp_dir().join(format!("spanfe-study-case-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let study = Path::new(env!("CARGO_MANIFEST_DIR")).join("studies/table-2.3.toml");
    let head = format!(
        "title = \"t\"\nstudy = {:?}\nquantity = \"q\"\n",
        study.display().to_string()
    );
    let reference =
        "[[reference]]\nlabel = \"m\"\nvalues = [1, 2, 3, 4, 5]\nsource = \"s\"\nreported = true\n";
    let cases = [
        (format!("{head}column = \"f9_hz\"\n{reference}"), "column", "no column 'f9_hz'"),
        (format!("{head}column = \"nodes_m\"\n{reference}"), "column", "not a single number"),
        (format!("{head}column = \"f1_hz\"\nrelative_to = \"flag1\"\n{reference}"), "relative_to", "not a single number"),
        (format!("{head}column = \"f1_hz\"\nmodes = 5\n{reference}"), "modes", "from the study"),
        (format!("{head}column = \"f1_hz\"\nscale = 0\n{reference}"), "scale", "nonzero"),
        (
            format!("{head}column = \"f1_hz\"\n[[reference]]\nlabel = \"m\"\nvalues = [1, 2]\nsource = \"s\"\nreported = true\n"),
            "reference[1].values",
            "2 values for 5 configurations",
        ),
        (
            format!("{head}column = \"f1_hz\"\n[[reference]]\nlabel = \"m\"\nformula = \"beam\"\nsource = \"s\"\nreported = true\n"),
            "reference[1].formula",
            "tabulated values only",
        ),
        (
            "title = \"t\"\nmodel = \"m.toml\"\nmodes = 2\ncolumn = \"f1_hz\"\n".to_string(),
            "column",
            "only a study case",
        ),
        (
            format!("title = \"t\"\nstudy = 3\n{reference}"),
            "study",
            "expected a string",
        ),
    ];
    for (text, key, why) in cases {
        std::fs::write(dir.join("case.toml"), &text).unwrap();
        let err = validation::load_case(&dir).unwrap_err();
        assert_eq!(err.key, key, "{text}");
        assert!(err.to_string().contains(why), "{err}");
    }
    // a good one: the engine values are the column, scaled, one per configuration
    std::fs::write(
        dir.join("case.toml"),
        format!("{head}column = \"loop_device_m\"\nscale = 100\n{reference}"),
    )
    .unwrap();
    let case = validation::load_case(&dir).unwrap();
    let rows = validation::run_case(&case).unwrap();
    assert_eq!(rows.len(), 5);
    // the bare 3rd mode's first loop is a third of the 3.66 m span; the mass shortens it
    for (r, shortening) in rows
        .iter()
        .zip([8.345036, 14.686945, 20.256715, 25.150001, 28.2557])
    {
        assert!((r.engine - (122.0 - shortening)).abs() < 1e-3, "{r:?}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
