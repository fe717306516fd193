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
        assert!(svg.contains("frequency [Hz]"));
    }
    std::fs::remove_dir_all(&out).unwrap();
}
