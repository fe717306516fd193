//! No input makes spanfe panic: every value of the shipped models replaced in turn by
//! each of a set of hostile values (zero, negative, huge, tiny, non-finite, wrong type) or
//! deleted, run through a command. Each run ends with exit 0, 1 (a solve that failed) or 2
//! (bad input), never a panic, and a failure says so on exactly one line.

mod common;

use common::spanfe;

const HOSTILE: [&str; 9] = [
    "0", "-1", "1e300", "1e-300", "nan", "inf", "\"x\"", "[]", "",
];

/// The lines of `text` that set a value (`key = value`), by index.
fn value_lines(text: &str) -> Vec<usize> {
    text.lines()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            !t.starts_with('#') && !t.starts_with('[') && t.contains('=')
        })
        .map(|(i, _)| i)
        .collect()
}

fn check_every_mutation(model: &str, args: &[&str]) -> usize {
    let text = std::fs::read_to_string(model).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let dir = std::env::temp_dir().join(format!(
        "spanfe-robust-{}-{}",
        std::process::id(),
        model.replace('/', "_")
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("m.toml");
    let path_str = path.to_str().unwrap().to_string();
    let mut runs = 0;
    for i in value_lines(&text) {
        let key = lines[i].split('=').next().unwrap().trim_end();
        for value in HOSTILE {
            let mut mutated: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            mutated[i] = if value.is_empty() {
                String::new()
            } else {
                format!("{key} = {value}")
            };
            std::fs::write(&path, mutated.join("\n")).unwrap();
            let mut full = vec![args[0], path_str.as_str()];
            full.extend(&args[1..]);
            let (code, _, err) = spanfe(&full);
            let what = format!("{model}: `{key} = {value}` with {args:?}");
            assert!([0, 1, 2].contains(&code), "{what}: exit {code}\n{err}");
            assert!(!err.contains("panicked"), "{what}: {err}");
            if code != 0 {
                // one error line, after any unit-slip warnings the hostile value raises
                let errors = err.lines().filter(|l| !l.contains(": warning: ")).count();
                assert_eq!(errors, 1, "{what}: {err}");
            }
            runs += 1;
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    runs
}

#[test]
fn hostile_values_in_a_robot_model_never_panic_the_modal_job() {
    let runs = check_every_mutation("models/bench-final-robot.toml", &["modes", "--count", "3"]);
    assert!(runs > 100, "{runs} runs");
}

#[test]
fn hostile_values_in_a_shaker_model_never_panic_the_harmonic_job() {
    let runs = check_every_mutation("studies/bench-final-shaker.toml", &["harmonic"]);
    assert!(runs > 50, "{runs} runs");
}

#[test]
fn hostile_values_in_a_sagged_model_never_panic_the_static_job() {
    let runs = check_every_mutation("models/bench-final-gravity.toml", &["static"]);
    assert!(runs > 50, "{runs} runs");
}
