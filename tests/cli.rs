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
    // a 30 km span up to 150 Hz at the default 1e-7 needs far more than MAX_ELEMENTS cubic
    // elements (the quintic's fewer are refused by the job's budget instead, exit 2)
    let long = GOOD.replace("length = 7.32", "length = 30000.0")
        + "[[forces]]\nposition = 100.0\namplitude = 1.0\nfrequency = 140.0\n";
    let p = temp_model("long.toml", &long);
    let p = p.to_str().unwrap();
    for args in [
        vec!["modes", p, "--band", "100:150", "--element", "cubic"],
        vec!["harmonic", p, "--element", "cubic"],
    ] {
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

fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("spanfe-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn bin() -> std::process::Command {
    std::process::Command::new(env!("CARGO_BIN_EXE_spanfe"))
}

/// Names in `dir` of spanfe's temporary files.
fn temporaries(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".spanfe-tmp-"))
        .collect()
}

#[test]
fn stdout_write_errors_are_exit_1_not_a_silent_loss() {
    let full = || {
        std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap()
    };
    for args in [
        vec!["modes", "models/bench-final.toml"],
        vec!["--help"],
        vec!["study", "studies/table-2.3.toml"],
    ] {
        let out = bin().args(&args).stdout(full()).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("standard output"), "{err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    // past a file-size limit (1 KiB; the JSON is larger): an error, not a cut file and exit 0
    let dir = scratch("fsize");
    let file = dir.join("modes.json");
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -f 1; exec '{}' modes models/bench-final.toml --format json > '{}'",
            env!("CARGO_BIN_EXE_spanfe"),
            file.display()
        ))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("standard output"), "{err}");
    // and through --output, the destination is not created at all
    let dest = dir.join("out.json");
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -f 1; exec '{}' modes models/bench-final.toml --format json --output '{}'",
            env!("CARGO_BIN_EXE_spanfe"),
            dest.display()
        ))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!dest.exists());
    assert!(temporaries(&dir).is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn output_onto_a_symlink_writes_its_target_and_onto_a_fifo_writes_through() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("links");
    let (_, expected, _) = spanfe(&["modes", "models/bench-final.toml", "--count", "3"]);
    let target = dir.join("target.txt");
    std::fs::write(&target, "old").unwrap();
    let link = dir.join("link.txt");
    std::os::unix::fs::symlink("target.txt", &link).unwrap();
    let args = |o: &std::path::Path| {
        vec![
            "modes".to_string(),
            "models/bench-final.toml".into(),
            "--count".into(),
            "3".into(),
            "--output".into(),
            o.display().to_string(),
        ]
    };
    let st = bin().args(args(&link)).status().unwrap();
    assert!(st.success());
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), expected);
    // a dangling link: its target is created
    let dangling = dir.join("dangling.txt");
    std::os::unix::fs::symlink("made.txt", &dangling).unwrap();
    assert!(bin().args(args(&dangling)).status().unwrap().success());
    assert_eq!(
        std::fs::read_to_string(dir.join("made.txt")).unwrap(),
        expected
    );
    // a FIFO is written through and stays a FIFO
    let fifo = dir.join("pipe");
    assert!(std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let mut child = bin().args(args(&fifo)).spawn().unwrap();
    let got = std::fs::read_to_string(&fifo).unwrap();
    assert!(child.wait().unwrap().success());
    assert_eq!(got, expected);
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
    assert!(temporaries(&dir).is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .unwrap()
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Waits until a temporary file of the destination appears in `dir`.
fn wait_for_temporary(dir: &std::path::Path, child: &mut std::process::Child) {
    let t0 = std::time::Instant::now();
    while temporaries(dir).is_empty() {
        assert!(child.try_wait().unwrap().is_none(), "finished too early");
        assert!(t0.elapsed().as_secs() < 60, "no temporary file appeared");
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

#[test]
fn a_killed_output_write_leaves_no_partial_file_and_its_temporary_is_cleaned() {
    use std::os::unix::process::ExitStatusExt;
    let dir = scratch("killed-write");
    let dest = dir.join("modes.json");
    std::fs::write(&dest, "old\n").unwrap();
    let run = |pause: &str| {
        bin()
            .args(["modes", "models/bench-final.toml", "--format", "json"])
            .arg("--output")
            .arg(&dest)
            .env("SPANFE_FAULT_PAUSE_MS", pause)
            .spawn()
            .unwrap()
    };
    // SIGKILL between writing the temporary file and the rename: the destination keeps
    // its old whole content; the temporary file cannot be removed by the killed process
    let mut child = run("20000");
    wait_for_temporary(&dir, &mut child);
    child.kill().unwrap();
    assert_eq!(child.wait().unwrap().signal(), Some(9));
    assert_eq!(std::fs::read_to_string(&dest).unwrap(), "old\n");
    let stale = temporaries(&dir);
    assert_eq!(stale.len(), 1);
    assert!(stale[0].starts_with(&format!(".modes.json.spanfe-tmp-{}-", host())));
    // SIGTERM at the same point: this run first removed the killed run's file (its
    // process is gone), and its handler removes its own
    let mut child = run("20000");
    let own = format!("-{}", child.id());
    while !temporaries(&dir).iter().any(|t| t.ends_with(&own)) {
        assert!(child.try_wait().unwrap().is_none());
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    assert!(!temporaries(&dir).contains(&stale[0]), "stale file removed");
    let st = std::process::Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(st.success());
    assert_eq!(child.wait().unwrap().signal(), Some(15));
    assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    assert_eq!(std::fs::read_to_string(&dest).unwrap(), "old\n");
    // a temporary file of a live process (this test) is not touched by the next run; one
    // of a process that does not exist is
    let tmp = |pid: u32| dir.join(format!(".modes.json.spanfe-tmp-{}-{pid}", host()));
    let live = tmp(std::process::id());
    std::fs::write(&live, "in progress").unwrap();
    std::fs::write(tmp(999_999_999), "left by a killed run").unwrap();
    // the next write removes the dead process's file and writes the whole output
    let (code, _, err) = spanfe(&[
        "modes",
        "models/bench-final.toml",
        "--format",
        "json",
        "--output",
        dest.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&dest).unwrap()).unwrap();
    assert_eq!(v["modes"].as_array().unwrap().len(), 12);
    assert_eq!(
        temporaries(&dir),
        vec![live.file_name().unwrap().to_string_lossy().into_owned()]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn concurrent_jobs_writing_one_output_leave_one_whole_file() {
    let dir = scratch("concurrent");
    let dest = dir.join("modes.json");
    let counts = ["3", "5", "8", "12"];
    let expected: Vec<String> = counts
        .iter()
        .map(|c| {
            spanfe(&[
                "modes",
                "models/bench-final.toml",
                "--format",
                "json",
                "--count",
                c,
            ])
            .1
        })
        .collect();
    for round in 0..3 {
        // the pause makes the four writes overlap: all four temporary files exist at once
        let children: Vec<_> = counts
            .iter()
            .map(|c| {
                bin()
                    .args(["modes", "models/bench-final.toml", "--format", "json"])
                    .args(["--count", c, "--output"])
                    .arg(&dest)
                    .env("SPANFE_FAULT_PAUSE_MS", "300")
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success(), "round {round}");
        }
        let got = std::fs::read_to_string(&dest).unwrap();
        assert!(
            expected.contains(&got),
            "round {round}: the file is not one whole output"
        );
        assert!(temporaries(&dir).is_empty());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
