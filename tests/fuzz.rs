//! A fuzz harness over every command: seeded structured mutations of the shipped models,
//! studies, validation cases and measured files, and of the command arguments, each run
//! through the `spanfe` binary under a time bound.
//!
//! Every case must end with exit code 0, 1 (a solve that failed) or 2 (bad input), never a
//! panic, an abort or a signal; a failure says so on one line (warnings aside); no output
//! (table, CSV or JSON) holds NaN or infinity; and the run ends within [`BOUND`]. The binary,
//! not the library entry, runs each case: only a separate process can be stopped at the bound
//! and can report an abort (an allocation failure) instead of taking the harness with it.
//!
//! `cargo test --release --test fuzz` runs [`CI_CASES`] seeded cases and the regression
//! corpus (`tests/fuzz-corpus/`, one file per case found by the harness or reported against
//! the engine); `-- --ignored` runs [`LONG_CASES`] more with another seed. A failing case
//! prints its seed, command line and mutated file, ready to be added to the corpus.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Longest a case may run (s): the shipped inputs take at most 0.3 s each; a mutation that
/// runs longer has escaped the up-front estimate of its work.
const BOUND: Duration = Duration::from_secs(30);
/// The engine's time limit for each case (`SPANFE_MAX_SECONDS`, s): a sixth of [`BOUND`], so
/// a job the estimate accepts and the bound stops is an estimate five times too low.
const ESTIMATE_LIMIT_S: &str = "5";
/// Cases of the CI run.
const CI_CASES: usize = 2000;
/// Cases of the `--ignored` run.
const LONG_CASES: usize = 10_000;

/// splitmix64: a small, fully specified generator, so a seed names the same cases anywhere.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
}

/// Values that break assumptions: zero, signs, the ends of the f64 range, subnormals,
/// non-finite spellings, wrong types.
const HOSTILE: [&str; 24] = [
    "0",
    "-0.0",
    "-1",
    "1e-300",
    "-1e-300",
    "1e300",
    "-1e300",
    "1e308",
    "5e-324",
    "1e-12",
    "1e12",
    "nan",
    "inf",
    "-inf",
    "\"nan\"",
    "\"inf\"",
    "\"x\"",
    "[]",
    "[1e300, -1e300]",
    "{}",
    "true",
    "2",
    "0.5",
    "1000000",
];

/// Argument values for the command-line mutations.
const HOSTILE_ARGS: [&str; 16] = [
    "0",
    "-1",
    "1e-300",
    "1e300",
    "nan",
    "inf",
    "x",
    "",
    "3000",
    "1000000000",
    "0:1e9",
    "5:4",
    "1e-9",
    "0.5",
    "2/1",
    "1:1",
];

/// What a seed runs: the command, the file it reads (mutated), other files (mutated as
/// well, sometimes) and the arguments after the file.
struct Seed {
    command: &'static str,
    file: &'static str,
    also: &'static [&'static str],
    args: &'static [&'static str],
}

const fn seed(
    command: &'static str,
    file: &'static str,
    also: &'static [&'static str],
    args: &'static [&'static str],
) -> Seed {
    Seed {
        command,
        file,
        also,
        args,
    }
}

const MEASURED: &str = "validation/table-2.5-fitted/measured.toml";

/// Cheap runs of every command on the shipped inputs (each well under a second).
const SEEDS: &[Seed] = &[
    seed("modes", "models/bench-final.toml", &[], &["--count", "3"]),
    seed(
        "modes",
        "models/bench-final-robot.toml",
        &[],
        &["--count", "3", "--format", "json"],
    ),
    seed(
        "modes",
        "models/bench-original.toml",
        &[],
        &["--band", "0:20", "--format", "csv"],
    ),
    seed("modes", "models/drake-300m.toml", &[], &["--count", "3"]),
    seed(
        "modes",
        "models/arbutus-350m.toml",
        &[],
        &["--count", "3", "--format", "json"],
    ),
    seed(
        "modes",
        "models/bench-final-gravity.toml",
        &[],
        &["--count", "3"],
    ),
    seed(
        "harmonic",
        "models/bench-final-robot.toml",
        &[],
        &["--stations", "11"],
    ),
    seed(
        "harmonic",
        "models/bench-original.toml",
        &[],
        &["--stations", "11", "--format", "csv"],
    ),
    seed(
        "harmonic",
        "studies/bench-final-shaker.toml",
        &[],
        &["--stations", "11", "--format", "json"],
    ),
    seed(
        "sweep",
        "models/bench-final-robot.toml",
        &[],
        &["--from", "30", "--to", "31", "--step", "0.5"],
    ),
    seed(
        "sweep",
        "models/bench-original.toml",
        &[],
        &[
            "--from", "5", "--to", "6", "--step", "0.5", "--format", "csv",
        ],
    ),
    seed(
        "sweep",
        "models/bench-final-robot.toml",
        &[],
        &[
            "--from", "30", "--to", "31", "--step", "0.5", "--format", "json",
        ],
    ),
    seed(
        "transient",
        "models/bench-final-robot.toml",
        &[],
        &["--duration", "0.05"],
    ),
    seed(
        "transient",
        "models/bench-original.toml",
        &[],
        &["--duration", "0.05", "--format", "json"],
    ),
    seed(
        "transient",
        "models/bench-final-robot.toml",
        &[],
        &[
            "--duration",
            "0.05",
            "--format",
            "csv",
            "--scheme",
            "generalized-alpha",
        ],
    ),
    seed(
        "static",
        "models/bench-final-gravity.toml",
        &[],
        &["--stations", "11"],
    ),
    seed(
        "static",
        "models/bench-final-gravity.toml",
        &[],
        &["--stations", "11", "--format", "json"],
    ),
    seed(
        "track",
        "models/bench-final-robot.toml",
        &[],
        &["--strategy", "hill", "--max-steps", "5"],
    ),
    seed(
        "track",
        "models/bench-final-robot.toml",
        &[],
        &[
            "--strategy",
            "parabolic",
            "--max-steps",
            "5",
            "--format",
            "json",
        ],
    ),
    seed(
        "fit",
        "models/bench-final.toml",
        &[MEASURED],
        &["--measured", MEASURED],
    ),
    seed("fit", MEASURED, &[], &["--format", "json"]),
    seed(
        "study",
        "studies/bench-final-masses.toml",
        &["studies/bench-final-shaker.toml"],
        &[],
    ),
    seed(
        "study",
        "studies/table-2.3.toml",
        &[],
        &["--format", "json"],
    ),
    seed(
        "study",
        "studies/figure-2.20.toml",
        &["studies/bench-final-shaker.toml"],
        &[],
    ),
    seed(
        "validate",
        "validation/table-2.5-fitted/case.toml",
        &["validation/table-2.5-fitted/model.toml"],
        &[],
    ),
    seed(
        "validate",
        "validation/point-mass-at-node/case.toml",
        &[],
        &["--format", "csv"],
    ),
    seed(
        "validate",
        "validation/irvine-sagged-cable/case.toml",
        &[],
        &["--format", "json"],
    ),
    seed(
        "validate",
        "validation/pure-string-limit/case.toml",
        &[],
        &[],
    ),
];

/// One mutation of a TOML text.
fn mutate_text(rng: &mut Rng, text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let values: Vec<usize> = (0..lines.len())
        .filter(|&i| {
            let t = lines[i].trim_start();
            !t.starts_with('#') && !t.starts_with('[') && t.contains('=')
        })
        .collect();
    let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
    let key_of = |l: &str| l.split('=').next().unwrap_or("").trim().to_string();
    match rng.below(10) {
        // a value replaced (most mutations: they reach deepest)
        0..=3 if !values.is_empty() => {
            let i = *rng.pick(&values);
            let v = rng.pick(&HOSTILE);
            out[i] = format!("{} = {v}", key_of(lines[i]));
        }
        // a value inside an inline table or an array replaced
        4 if !values.is_empty() => {
            let i = *rng.pick(&values);
            let l = &lines[i];
            let nums: Vec<(usize, usize)> = number_spans(l);
            if let Some(&(a, b)) = nums.get(rng.below(nums.len().max(1))) {
                out[i] = format!("{}{}{}", &l[..a], rng.pick(&HOSTILE), &l[b..]);
            }
        }
        // a value's sign swapped or scaled by a large factor
        5 if !values.is_empty() => {
            let i = *rng.pick(&values);
            let l = &lines[i];
            if let Some(&(a, b)) = number_spans(l).first() {
                let x: f64 = l[a..b].parse().unwrap_or(1.0);
                let y = *rng.pick(&[-x, x * 1e6, x * 1e-6, x * 1e30, x * 1e-30, x + 1e-12]);
                out[i] = format!("{}{y:e}{}", &l[..a], &l[b..]);
            }
        }
        // a key removed or duplicated, an unknown key added
        6 if !values.is_empty() => {
            let i = *rng.pick(&values);
            match rng.below(3) {
                0 => out[i].clear(),
                1 => {
                    let l = out[i].clone();
                    out.insert(i, l);
                }
                _ => out.insert(i + 1, "unknown_key = 1.0".into()),
            }
        }
        // a table header removed or duplicated
        7 => {
            let heads: Vec<usize> = (0..lines.len())
                .filter(|&i| lines[i].trim_start().starts_with('['))
                .collect();
            if let Some(&i) = heads.get(rng.below(heads.len().max(1))) {
                if rng.below(2) == 0 {
                    out[i].clear();
                } else {
                    let l = out[i].clone();
                    out.insert(i, l);
                }
            }
        }
        // truncation
        8 => {
            let cut = rng.below(text.len().max(1));
            let mut cut = cut;
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            return text[..cut].to_string();
        }
        // random bytes
        _ => {
            let mut bytes = text.as_bytes().to_vec();
            for _ in 0..1 + rng.below(4) {
                if !bytes.is_empty() {
                    let i = rng.below(bytes.len());
                    bytes[i] = (rng.next() & 0xff) as u8;
                }
            }
            return String::from_utf8_lossy(&bytes).into_owned();
        }
    }
    out.join("\n")
}

/// Byte spans of the numbers in `line` (outside its comment).
fn number_spans(line: &str) -> Vec<(usize, usize)> {
    let end = line.find('#').unwrap_or(line.len());
    let b = line.as_bytes();
    let mut spans = Vec::new();
    let mut i = line.find('=').map_or(0, |e| e + 1);
    while i < end {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < end && b[i + 1].is_ascii_digit());
        if starts && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_')) {
            let a = i;
            i += 1;
            while i < end && (b[i].is_ascii_alphanumeric() || b"+-._".contains(&b[i])) {
                i += 1;
            }
            spans.push((a, i));
        } else {
            i += 1;
        }
    }
    spans
}

/// One mutation of the arguments after the file.
fn mutate_args(rng: &mut Rng, args: &[String]) -> Vec<String> {
    let mut a = args.to_vec();
    let values: Vec<usize> = (0..a.len()).filter(|&i| !a[i].starts_with("--")).collect();
    match rng.below(5) {
        0 | 1 if !values.is_empty() => {
            let i = *rng.pick(&values);
            a[i] = rng.pick(&HOSTILE_ARGS).to_string();
        }
        2 if !a.is_empty() => {
            a.remove(rng.below(a.len()));
        }
        3 => {
            let extra: &[&[&str]] = &[
                &["--count", "3000"],
                &["--band", "0:1e9"],
                &["--solver", "dense"],
                &["--count", "1000000", "--solver", "dense"],
                &["--frequency", "1e-300"],
                &["--stations", "1000000000"],
                &["--dt", "1e-12"],
                &["--every", "0"],
                &["--shard", "0/0"],
                &["--max-steps", "1000000000"],
                &["--format", "yaml"],
                &["--unknown", "1"],
            ];
            a.extend(rng.pick(extra).iter().map(|s| s.to_string()));
        }
        _ => {
            let i = rng.below(a.len() + 1);
            a.insert(i, rng.pick(&HOSTILE_ARGS).to_string());
        }
    }
    a
}

/// A case: files to overwrite (path relative to the work tree, text), and the command line.
struct Case {
    label: String,
    files: Vec<(String, String)>,
    argv: Vec<String>,
    /// Exit codes allowed (all of 0, 1, 2 unless the corpus says otherwise).
    allowed: Vec<i32>,
    /// True when an input or an argument differs from the shipped seed.
    changed: bool,
}

fn read(root: &Path, rel: &str) -> String {
    std::fs::read_to_string(root.join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

fn generate(repo: &Path, seed: u64, index: usize) -> Case {
    let mut rng = Rng(seed ^ (index as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93));
    let s = rng.pick(SEEDS);
    let mut files = Vec::new();
    let mut args: Vec<String> = s.args.iter().map(|a| a.to_string()).collect();
    // most cases mutate the main file; some another input or the arguments alone
    match rng.below(8) {
        0 | 1 => args = mutate_args(&mut rng, &args),
        2 if !s.also.is_empty() => {
            let f = rng.pick(s.also);
            files.push((f.to_string(), mutate_text(&mut rng, &read(repo, f))));
        }
        _ => {
            let text = mutate_text(&mut rng, &read(repo, s.file));
            files.push((s.file.to_string(), text));
            if rng.below(4) == 0 {
                args = mutate_args(&mut rng, &args);
            }
        }
    }
    let mut argv = vec![s.command.to_string()];
    match s.command {
        "validate" => {
            let case = s.file.split('/').nth(1).expect("validation/CASE/file");
            argv.extend(["--dir".into(), "validation".into(), case.into()]);
        }
        "fit" if s.file == MEASURED => {
            argv.extend([
                "models/bench-final.toml".into(),
                "--measured".into(),
                MEASURED.into(),
            ]);
        }
        _ => argv.push(s.file.to_string()),
    }
    let changed = args != s.args || files.iter().any(|(f, t)| read(repo, f) != *t);
    argv.extend(args);
    Case {
        label: format!("seed {seed:#x} case {index}"),
        files,
        argv,
        allowed: vec![0, 1, 2],
        changed,
    }
}

/// The regression corpus: `tests/fuzz-corpus/*.case`, each a header of `args:` (the command
/// line, words split on spaces, `{file}` the case's own file), `expect:` (exit codes) and
/// `file:` (where its text goes in the work tree), then `---` and the file's text.
fn corpus(repo: &Path) -> Vec<Case> {
    let dir = repo.join("tests/fuzz-corpus");
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("tests/fuzz-corpus")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "case"))
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            let (head, body) = text.split_once("\n---\n").unwrap_or((&text, ""));
            let field = |k: &str| {
                head.lines()
                    .find_map(|l| l.strip_prefix(k).map(|v| v.trim().to_string()))
            };
            let file = field("file:");
            let args = field("args:").unwrap_or_else(|| panic!("{}: no args:", p.display()));
            let f = file.clone().unwrap_or_default();
            let argv = args.split(' ').map(|w| w.replace("{file}", &f)).collect();
            let allowed = field("expect:")
                .unwrap_or_else(|| panic!("{}: no expect:", p.display()))
                .split(',')
                .map(|c| c.trim().parse().unwrap())
                .collect();
            Case {
                label: p.file_name().unwrap().to_string_lossy().into_owned(),
                files: file
                    .map(|f| vec![(f, body.to_string())])
                    .unwrap_or_default(),
                argv,
                allowed,
                changed: true,
            }
        })
        .collect()
}

/// A private copy of the inputs (models, studies, validation) for one worker.
fn work_tree(repo: &Path) -> PathBuf {
    // tests run in parallel in one process: every worker its own tree
    static TREES: AtomicUsize = AtomicUsize::new(0);
    let k = TREES.fetch_add(1, Ordering::Relaxed);
    let root = std::env::temp_dir().join(format!("spanfe-fuzz-{}-{k}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    for top in ["models", "studies", "validation"] {
        copy_dir(&repo.join(top), &root.join(top));
    }
    root
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let p = e.path();
        if p.is_dir() {
            copy_dir(&p, &to.join(e.file_name()));
        } else {
            std::fs::copy(&p, to.join(e.file_name())).unwrap();
        }
    }
}

/// Whole words of `text` that spell a non-finite number, e.g. `NaN`, `inf`, `-inf`.
fn non_finite_words(text: &str) -> Vec<String> {
    text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-' || c == '+' || c == '.'))
        .map(|w| w.trim_start_matches(['-', '+']).to_ascii_lowercase())
        .filter(|w| matches!(w.as_str(), "nan" | "inf" | "infinity" | "-nan"))
        .collect()
}

/// Runs one case in `root`; `Err` says what broke.
fn run(root: &Path, case: &Case) -> Result<Duration, String> {
    let originals: Vec<(PathBuf, Option<String>)> = case
        .files
        .iter()
        .map(|(f, _)| (root.join(f), std::fs::read_to_string(root.join(f)).ok()))
        .collect();
    for (f, text) in &case.files {
        std::fs::write(root.join(f), text).unwrap();
    }
    let (out_path, err_path) = (root.join("stdout"), root.join("stderr"));
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args(&case.argv)
        .env("SPANFE_MAX_SECONDS", ESTIMATE_LIMIT_S)
        .current_dir(root)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap())
        .spawn()
        .unwrap();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > BOUND {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    let took = start.elapsed();
    for (p, text) in originals {
        match text {
            Some(t) => std::fs::write(p, t).unwrap(),
            None => {
                let _ = std::fs::remove_file(p);
            }
        }
    }
    let out = String::from_utf8_lossy(&std::fs::read(&out_path).unwrap()).into_owned();
    let err = String::from_utf8_lossy(&std::fs::read(&err_path).unwrap()).into_owned();
    let Some(status) = status else {
        return Err(format!("ran past the bound of {BOUND:?}"));
    };
    let Some(code) = status.code() else {
        return Err(format!("killed by a signal ({status}): {err}"));
    };
    if err.contains("panicked") {
        return Err(format!("panic (exit {code}): {err}"));
    }
    if !case.allowed.contains(&code) {
        return Err(format!(
            "exit {code}, expected one of {:?}: {err}",
            case.allowed
        ));
    }
    let failure_lines = err
        .lines()
        .filter(|l| {
            !l.starts_with("spanfe: warning:")
                && !l.contains(": warning: ")
                && !l.starts_with("study:")
        })
        .count();
    if code != 0 && failure_lines != 1 {
        return Err(format!(
            "exit {code} with {failure_lines} error lines: {err}"
        ));
    }
    // a non-finite word the input itself spells (a name = "nan") may be echoed back
    let given: String = case.files.iter().map(|(_, t)| t.as_str()).collect();
    let given = non_finite_words(&given);
    let bad: Vec<String> = non_finite_words(&out)
        .into_iter()
        .filter(|w| !given.contains(w))
        .collect();
    if !bad.is_empty() {
        let line = out
            .lines()
            .find(|l| !non_finite_words(l).is_empty())
            .unwrap_or("");
        return Err(format!("exit {code}, {} in the output: {line}", bad[0]));
    }
    Ok(took)
}

/// Runs `cases` on two workers; returns the failures and the slowest case.
fn run_all(repo: &Path, cases: &[Case]) -> (Vec<String>, (Duration, String)) {
    let next = AtomicUsize::new(0);
    let failures = Mutex::new(Vec::new());
    let slowest = Mutex::new((Duration::ZERO, String::new()));
    std::thread::scope(|s| {
        for _ in 0..2 {
            let (next, failures, slowest) = (&next, &failures, &slowest);
            s.spawn(move || {
                let root = work_tree(repo);
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(case) = cases.get(i) else { break };
                    match run(&root, case) {
                        Ok(t) => {
                            let mut m = slowest.lock().unwrap();
                            if t > m.0 {
                                *m = (t, format!("{}: spanfe {}", case.label, case.argv.join(" ")));
                            }
                        }
                        Err(why) => {
                            let files: String = case
                                .files
                                .iter()
                                .map(|(f, t)| format!("\n--- {f}\n{t}"))
                                .collect();
                            failures.lock().unwrap().push(format!(
                                "{}: spanfe {}: {why}{files}",
                                case.label,
                                case.argv.join(" ")
                            ));
                        }
                    }
                }
                let _ = std::fs::remove_dir_all(&root);
            });
        }
    });
    (
        failures.into_inner().unwrap(),
        slowest.into_inner().unwrap(),
    )
}

fn fuzz(seed: u64, count: usize) {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases: Vec<Case> = (0..count).map(|i| generate(repo, seed, i)).collect();
    let start = Instant::now();
    let (failures, slowest) = run_all(repo, &cases);
    let mut so = std::io::stdout().lock();
    let _ = writeln!(
        so,
        "fuzz: {count} cases in {:.1} s (slowest {:.2} s, {}), {} failure(s)",
        start.elapsed().as_secs_f64(),
        slowest.0.as_secs_f64(),
        slowest.1,
        failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn the_regression_corpus_ends_as_each_case_expects() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases = corpus(repo);
    assert!(cases.len() >= 10, "{} corpus cases", cases.len());
    let (failures, _) = run_all(repo, &cases);
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn seeded_mutations_of_every_command_never_panic_overrun_or_print_non_finite_numbers() {
    fuzz(0x5EED_F022, CI_CASES);
}

#[test]
#[ignore = "the long run: cargo test --release --test fuzz -- --ignored"]
fn a_long_fuzz_run_finds_nothing() {
    fuzz(0x10C5_F022, LONG_CASES);
}

#[test]
fn the_mutations_reach_every_command_and_change_their_inputs() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cases: Vec<Case> = (0..CI_CASES)
        .map(|i| generate(repo, 0x5EED_F022, i))
        .collect();
    for cmd in [
        "modes",
        "harmonic",
        "sweep",
        "transient",
        "static",
        "track",
        "fit",
        "study",
        "validate",
    ] {
        let n = cases.iter().filter(|c| c.argv[0] == cmd).count();
        assert!(n >= 40, "{cmd}: {n} cases");
    }
    let changed = cases.iter().filter(|c| c.changed).count();
    assert!(
        changed * 10 >= CI_CASES * 9,
        "{changed} of {CI_CASES} cases differ from their seed"
    );
    assert_eq!(
        non_finite_words("a NaN, -inf; 1e300 info 3.0"),
        ["nan", "inf"]
    );
}
