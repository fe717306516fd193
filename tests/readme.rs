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

/// Every README block introduced by "Produced by `spanfe ARGS`" is what `spanfe ARGS`
/// prints now.
#[test]
fn readme_produced_by_blocks_are_current() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let marker = "Produced by `spanfe ";
    let mut seen = 0;
    for (at, _) in readme.match_indices(marker) {
        let rest = &readme[at + marker.len()..];
        let args: Vec<&str> = rest[..rest.find('`').unwrap()].split_whitespace().collect();
        let shown = block_after(&readme[at..], marker);
        assert_eq!(
            shown,
            run(&args),
            "README block of `spanfe {}`",
            args.join(" ")
        );
        seen += 1;
    }
    assert!(seen >= 3, "only {seen} produced-by blocks");
}

#[test]
fn readme_names_the_two_commands() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    assert!(readme.contains("cargo run --release -- modes models/bench-final.toml"));
    assert!(readme.contains("cargo test --release"));
    let ci = std::fs::read_to_string(".ci/run").unwrap();
    assert!(ci.contains("cargo test --release"));
}
