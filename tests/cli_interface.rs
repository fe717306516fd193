//! The command line as a user meets it: help for every command (with the file formats it
//! reads), version, completions, one-line errors for every kind of bad argument, progress
//! kept off a stderr that is not a terminal, `--quiet`, `--threads`, the mesh flags, and the
//! output format taken from the `--output` extension.

use std::path::PathBuf;
use std::process::{Command, Output};

fn spanfe(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn ok(o: &Output) -> String {
    assert_eq!(o.status.code(), Some(0), "{}", stderr(o));
    stdout(o)
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("spanfe-iface-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every command, as `help` names it, with a phrase its long help must show: an option, and
/// for the commands that read a file format, a line of the example file.
const COMMANDS: &[(&[&str], &[&str])] = &[
    (
        &["modes"],
        &[
            "--band <F_LO:F_HI>",
            "--solver",
            "lanczos",
            "--tolerance",
            "--threads",
        ],
    ),
    (
        &["harmonic"],
        &["--frequency <F>", "--stations", "--elements"],
    ),
    (&["sweep"], &["--probe <X>", "--step <DF>"]),
    (&["static"], &["--stations", "[gravity]"]),
    (
        &["fit"],
        &["--measured <FILE>", "[[mode]]", "frequency = 3.88"],
    ),
    (&["track"], &["--strategy", "parabolic", "--study <RUNS>"]),
    (
        &["transient"],
        &["--duration <S>", "generalized-alpha", "woodbury"],
    ),
    (
        &["aeolian"],
        &[
            "--plot",
            "wind_power = \"cigre\"",
            "self_damping",
            "weibull_shape",
        ],
    ),
    (&["damper"], &["--name <NAME>"]),
    (
        &["study"],
        &[
            "--resume",
            "--submit",
            "--slurm <DIR>",
            "[[axis]]",
            "[output]",
            "model = ",
        ],
    ),
    (&["study", "merge"], &["<FILE>", "--output"]),
    (
        &["validate"],
        &[
            "--side-by-side",
            "case.toml",
            "[[reference]]",
            "tolerance = 1e-6",
        ],
    ),
    (&["completions"], &["bash", "zsh", "fish"]),
];

#[test]
fn every_command_has_help_three_ways_with_its_options_and_file_format() {
    for (cmd, phrases) in COMMANDS {
        let mut long = cmd.to_vec();
        long.push("--help");
        let mut help = vec!["help"];
        help.extend_from_slice(cmd);
        let mut short = cmd.to_vec();
        short.push("-h");
        let by_flag = ok(&spanfe(&long));
        let by_help = ok(&spanfe(&help));
        assert_eq!(by_flag, by_help, "{cmd:?}: --help and help CMD differ");
        for p in *phrases {
            assert!(
                by_flag.contains(p),
                "{cmd:?} --help lacks {p:?}:\n{by_flag}"
            );
        }
        // -h: the short form, still listing the options
        let brief = ok(&spanfe(&short));
        assert!(brief.contains("Usage: spanfe"), "{cmd:?} -h:\n{brief}");
        assert!(brief.contains("--quiet"), "{cmd:?} -h:\n{brief}");
    }
    // the overview names every command
    let top = ok(&spanfe(&["--help"]));
    for (cmd, _) in COMMANDS {
        assert!(top.contains(cmd[0]), "--help lacks {}", cmd[0]);
    }
}

#[test]
fn version_and_bare_invocation() {
    for flag in ["--version", "-V"] {
        let v = ok(&spanfe(&[flag]));
        assert_eq!(v, format!("spanfe {}\n", env!("CARGO_PKG_VERSION")));
    }
    let bare = spanfe(&[]);
    assert_eq!(bare.status.code(), Some(2));
    assert!(bare.stdout.is_empty());
    assert!(stderr(&bare).contains("Usage: spanfe <COMMAND>"));
}

#[test]
fn completions_for_the_three_shells() {
    for (shell, mark) in [
        ("bash", "complete -F"),
        ("zsh", "#compdef spanfe"),
        ("fish", "complete -c spanfe"),
    ] {
        let script = ok(&spanfe(&["completions", shell]));
        assert!(script.contains(mark), "{shell}: {script}");
        // commands, options (fish spells them `-l band`) and value lists are in it
        for word in ["modes", "band", "generalized-alpha", "merge"] {
            assert!(script.contains(word), "{shell} completion lacks {word}");
        }
    }
}

/// Exit code 2 and exactly `line` (after "spanfe: ") as the whole of stderr.
fn refused(args: &[&str], line: &str) {
    let o = spanfe(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "{args:?}");
    assert_eq!(err, format!("spanfe: {line}\n"), "{args:?}");
}

#[test]
fn every_kind_of_bad_argument_is_one_line_with_exit_2() {
    let m = "models/bench-final.toml";
    // unknown option, with clap's suggestion
    refused(
        &["modes", m, "--coutn", "3"],
        "command line: --coutn: unknown option for `modes` (did you mean --count? try spanfe modes --help)",
    );
    refused(
        &["modes", m, "--wibble", "1"],
        "command line: --wibble: unknown option for `modes` (try spanfe modes --help)",
    );
    // missing value
    refused(
        &["modes", m, "--count"],
        "command line: --count: needs a value",
    );
    // invalid value, with the possible values and the nearest
    refused(
        &["modes", m, "--solver", "lanczso"],
        "command line: --solver: expected auto, dense or lanczos (got 'lanczso'); did you mean 'lanczos'?",
    );
    refused(
        &["transient", m, "--duration", "1", "--scheme", "alpha"],
        "command line: --scheme: expected newmark or generalized-alpha (got 'alpha')",
    );
    // missing required argument
    refused(
        &["modes"],
        "command line: MODEL: `modes` needs a model file",
    );
    refused(
        &["study", "merge"],
        "command line: FILE: `study merge` needs the shard CSV files",
    );
    // conflicting: an option given twice, a flag given a value
    refused(
        &["modes", m, "--count", "3", "--count", "4"],
        "command line: --count: given twice",
    );
    refused(
        &["study", "studies/table-2.3.toml", "--resume=yes"],
        "command line: --resume: takes no value (got 'yes')",
    );
    // unknown command, and a stray word
    refused(
        &["modse", m],
        "command line: unknown command `modse` (did you mean `modes`? try spanfe --help)",
    );
    refused(
        &["modes", m, "extra.toml"],
        "command line: extra.toml: unexpected argument for `modes` (try spanfe modes --help)",
    );
    // checks clap cannot express keep their own words
    refused(
        &["modes", m, "--count", "3", "--band", "1:2"],
        "command line: --band: give --count or --band, not both",
    );
    refused(
        &["modes", m, "--band", "20:3"],
        "command line: --band: expected F_LO:F_HI in Hz with 0 ≤ F_LO < F_HI (got '20:3')",
    );
    refused(
        &["modes", m, "--threads", "0"],
        "command line: --threads: expected a positive integer (got '0')",
    );
    // a study has no table: refused by --format and by a .txt output alike
    refused(
        &["study", "studies/table-2.3.toml", "--format", "table"],
        "command line: --format: a study writes its rows as csv or json, not as a table (got 'table')",
    );
    let o = spanfe(&["study", "studies/table-2.3.toml", "--output", "rows.txt"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o)
        .starts_with("spanfe: command line: --output: a study writes its rows as csv or json"));
    assert_eq!(stderr(&o).lines().count(), 1);
    assert!(!std::path::Path::new("rows.txt").exists());
}

#[test]
fn no_progress_on_a_stderr_that_is_not_a_terminal_and_quiet_silences_notes() {
    // a band solve of 45 slices and a sweep, long enough to draw if stderr were a terminal
    let band = spanfe(&[
        "modes",
        "models/drake-300m.toml",
        "--band",
        "3:150",
        "--tolerance",
        "1e-4",
        "--format",
        "csv",
    ]);
    ok(&band);
    assert!(band.stderr.is_empty(), "{}", stderr(&band));
    assert!(!stdout(&band).contains('\r'));
    // a study's notes (its summary line) are notes: --quiet leaves them out
    let dir = scratch("quiet");
    let out = dir.join("rows.csv");
    let loud = spanfe(&[
        "study",
        "studies/table-2.3.toml",
        "--output",
        out.to_str().unwrap(),
    ]);
    ok(&loud);
    assert!(
        stderr(&loud).starts_with("study: shard 1/1: 5 configurations"),
        "{}",
        stderr(&loud)
    );
    assert!(!stderr(&loud).contains('\r'));
    let quiet = spanfe(&[
        "study",
        "studies/table-2.3.toml",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    ok(&quiet);
    assert!(quiet.stderr.is_empty(), "{}", stderr(&quiet));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn one_thread_and_two_give_the_same_bytes() {
    let band = |t: &str| {
        ok(&spanfe(&[
            "modes",
            "models/drake-300m.toml",
            "--band",
            "3:40",
            "--tolerance",
            "1e-4",
            "--format",
            "json",
            "--threads",
            t,
        ]))
    };
    let (one, two) = (band("1"), band("2"));
    // many slices, so two threads did share them
    assert!(one.matches("\"frequency_hz\"").count() > 50);
    assert_eq!(one, two);
    let study = |t: &str| {
        ok(&spanfe(&[
            "study",
            "studies/table-2.3.toml",
            "--threads",
            t,
        ]))
    };
    let (one, two) = (study("1"), study("2"));
    assert_eq!(one.lines().count(), 2 + 5);
    assert_eq!(one, two);
}

/// A bench model with `extra` appended, in its own directory (so that two of them share a
/// file name and the outputs can be compared byte for byte).
fn bench_with(dir: &str, extra: &str) -> PathBuf {
    let d = scratch(dir);
    let text = std::fs::read_to_string("models/bench-final.toml").unwrap() + extra;
    let p = d.join("bench.toml");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn tolerance_and_elements_override_the_mesh_of_the_file() {
    let plain = bench_with("plain", "");
    let fixed = bench_with("fixed", "\n[mesh]\nelements = 40\n");
    let loose = bench_with("loose", "\n[mesh]\ntolerance = 1e-4\n");
    let both = bench_with("both", "\n[mesh]\nelements = 40\ntolerance = 1e-4\n");
    let run = |p: &PathBuf, extra: &[&str]| {
        let mut a = vec!["modes", p.to_str().unwrap(), "--count", "4"];
        a.extend_from_slice(extra);
        ok(&spanfe(&a))
    };
    let by_file = run(&fixed, &[]);
    assert!(by_file.contains("40 quintic Hermite elements"), "{by_file}");
    assert_eq!(run(&plain, &["--elements", "40"]), by_file);
    let by_file = run(&loose, &[]);
    assert_eq!(run(&plain, &["--tolerance", "1e-4"]), by_file);
    // --tolerance asks for the automatic mesh: a fixed count of the file is dropped
    assert_eq!(run(&fixed, &["--tolerance", "1e-4"]), by_file);
    // both flags together do what both keys do
    assert_eq!(
        run(&plain, &["--tolerance", "1e-4", "--elements", "40"]),
        run(&both, &[])
    );
    // the same rules and words as the [mesh] keys
    let bad_key = bench_with("badkey", "\n[mesh]\ntolerance = 0.5\n");
    let key = stderr(&spanfe(&["modes", bad_key.to_str().unwrap()]));
    let flag = stderr(&spanfe(&[
        "modes",
        plain.to_str().unwrap(),
        "--tolerance",
        "0.5",
    ]));
    let reason = |s: &str| s.rsplit(": ").next().unwrap().to_string();
    assert!(
        flag.starts_with("spanfe: command line: --tolerance: "),
        "{flag}"
    );
    assert_eq!(reason(&flag), reason(&key));
    let bad_key = bench_with("badcount", "\n[mesh]\nelements = 0\n");
    let key = stderr(&spanfe(&["modes", bad_key.to_str().unwrap()]));
    let flag = stderr(&spanfe(&[
        "modes",
        plain.to_str().unwrap(),
        "--elements",
        "0",
    ]));
    assert!(
        flag.starts_with("spanfe: command line: --elements: "),
        "{flag}"
    );
    assert_eq!(reason(&flag), reason(&key));
    // the other meshing commands take them too
    let h = ok(&spanfe(&[
        "harmonic",
        "models/bench-final-robot.toml",
        "--frequency",
        "32",
        "--elements",
        "60",
        "--format",
        "json",
    ]));
    let v: serde_json::Value = serde_json::from_str(&h).unwrap();
    assert!(v.is_object());
    for d in ["plain", "fixed", "loose", "both", "badkey", "badcount"] {
        let _ = std::fs::remove_dir_all(scratch(d));
    }
}

#[test]
fn the_output_extension_chooses_the_format_unless_format_is_given() {
    let dir = scratch("ext");
    let m = "models/bench-final.toml";
    let to = |name: &str, extra: &[&str]| {
        let p = dir.join(name);
        let mut a = vec!["modes", m, "--count", "3", "--output", p.to_str().unwrap()];
        a.extend_from_slice(extra);
        ok(&spanfe(&a));
        std::fs::read_to_string(p).unwrap()
    };
    let json = ok(&spanfe(&["modes", m, "--count", "3", "--format", "json"]));
    let csv = ok(&spanfe(&["modes", m, "--count", "3", "--format", "csv"]));
    let table = ok(&spanfe(&["modes", m, "--count", "3"]));
    assert_eq!(to("a.json", &[]), json);
    assert_eq!(to("a.CSV", &[]), csv);
    assert_eq!(to("a.txt", &[]), table);
    assert_eq!(to("a.out", &[]), table);
    assert_eq!(to("b.json", &["--format", "csv"]), csv);
    // a study: .json gives JSON, anything else its CSV
    let p = dir.join("rows.json");
    ok(&spanfe(&[
        "study",
        "studies/table-2.3.toml",
        "--output",
        p.to_str().unwrap(),
    ]));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    assert_eq!(v["rows"].as_array().unwrap().len(), 5);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn side_by_side_is_a_flag_that_still_accepts_yes() {
    let flag = ok(&spanfe(&["validate", "table-2.5", "--side-by-side"]));
    assert_eq!(
        ok(&spanfe(&["validate", "table-2.5", "--side-by-side", "yes"])),
        flag
    );
    assert_eq!(
        ok(&spanfe(&["validate", "--side-by-side=yes", "table-2.5"])),
        flag
    );
    assert_ne!(ok(&spanfe(&["validate", "table-2.5"])), flag);
}
