//! The README's sample outputs are the engine's current outputs, so they never rot.

use std::process::Command;

fn block_after(readme: &str, marker: &str) -> String {
    let start = readme
        .find(marker)
        .unwrap_or_else(|| panic!("README lacks {marker}"));
    let rest = &readme[start..];
    let open = rest.find("```\n").expect("a code block follows") + 4;
    let close = rest[open..].find("\n```").expect("the block closes");
    rest[open..open + close].to_string()
}

fn run(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args(args)
        .output()
        .unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout)
        .unwrap()
        .trim_end()
        .to_string()
}

#[test]
fn readme_modal_table_is_current() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let shown = block_after(
        &readme,
        "`cargo run --release -- modes models/bench-final.toml`:",
    );
    assert_eq!(shown, run(&["modes", "models/bench-final.toml"]));
}

#[test]
fn readme_table_2_5_is_current() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let shown = block_after(&readme, "Produced by `spanfe validate table-2.5`");
    assert_eq!(shown, run(&["validate", "table-2.5"]));
}

#[test]
fn readme_side_by_side_table_2_5_is_current() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let shown = block_after(&readme, "Produced by `spanfe validate table-2.5 table-2.5-gravity table-2.5-fitted --side-by-side yes`");
    assert_eq!(
        shown,
        run(&[
            "validate",
            "table-2.5",
            "table-2.5-gravity",
            "table-2.5-fitted",
            "--side-by-side",
            "yes"
        ])
    );
}

#[test]
fn readme_names_the_two_commands() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    assert!(readme.contains("cargo run --release -- modes models/bench-final.toml"));
    assert!(readme.contains("cargo test --release"));
    let ci = std::fs::read_to_string(".ci/run").unwrap();
    assert!(ci.contains("cargo test --release"));
}
