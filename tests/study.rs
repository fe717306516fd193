//! `spanfe study`: shards merged equal one run, thread-count independence, resume, input
//! errors, and MAC tracking through a crossing.

use spanfe::study::{self, Study};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn spanfe(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args(args)
        .output()
        .expect("run spanfe")
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "spanfe failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("spanfe-study-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn repo(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(rel)
        .display()
        .to_string()
        .replace('\\', "/")
}

/// Writes a study of the final bench with a midspan shaker; `axes` is TOML text.
fn write_study(dir: &Path, axes: &str, output: &str) -> PathBuf {
    let text = format!(
        "model = \"{}\"\n[device]\nname = \"mass\"\nposition = 1.0\nmass = 0.1\n{axes}\n[output]\n{output}\n",
        repo("studies/bench-final-shaker.toml")
    );
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    p
}

const GRID: &str = "[[axis]]\nkey = \"mass\"\nvalues = [0.132, 0.383]\n\
                    [[axis]]\nkey = \"position\"\nfrom = 0.5\nto = 3.5\nstep = 0.5\n";
const OUT: &str = "modes = [1, 2, 3, 4, 5]\nmode = 4\nfrequency = 16.0\n";

#[test]
fn shards_merged_equal_one_run() {
    let dir = scratch("shards");
    let s = write_study(&dir, GRID, OUT);
    let s = s.to_str().unwrap();
    let full = dir.join("full.csv");
    ok(&spanfe(&["study", s, "--output", full.to_str().unwrap()]));
    let mut parts = Vec::new();
    for k in 1..=3 {
        let p = dir.join(format!("part-{k}.csv"));
        ok(&spanfe(&[
            "study",
            s,
            "--shard",
            &format!("{k}/3"),
            "--output",
            p.to_str().unwrap(),
        ]));
        parts.push(p.to_str().unwrap().to_string());
    }
    let merged = dir.join("merged.csv");
    let mut args = vec!["study", "merge"];
    args.extend(parts.iter().map(String::as_str));
    args.extend(["--output", merged.to_str().unwrap()]);
    ok(&spanfe(&args));
    let a = std::fs::read(&full).unwrap();
    // the provenance line, the header and one row per configuration
    assert_eq!(String::from_utf8_lossy(&a).lines().count(), 2 + 14);
    assert_eq!(a, std::fs::read(&merged).unwrap(), "merged shards differ");

    // a missing shard and a duplicated one are errors naming the problem
    let out = spanfe(&["study", "merge", &parts[0], &parts[1]]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing"));
    let out = spanfe(&["study", "merge", &parts[0], &parts[1], &parts[2], &parts[1]]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("duplicated"));
}

fn csv_with_threads(study: &Study, threads: usize) -> String {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let all: Vec<usize> = (0..study.len()).collect();
        let refs = study::references(study, &all).unwrap();
        // a reversed order of work, to show the rows do not depend on it
        let mut order = all.clone();
        order.reverse();
        let mut rows = study::run(study, &refs, &order).unwrap();
        rows.sort_by_key(|r| r.index);
        let mut s = study.csv_header();
        for r in rows {
            s.push_str(&r.csv());
        }
        s
    })
}

#[test]
fn deterministic_across_thread_counts() {
    let dir = scratch("threads");
    let s = write_study(&dir, GRID, OUT);
    let study = Study::from_file(&s).unwrap();
    let one = csv_with_threads(&study, 1);
    let two = csv_with_threads(&study, 2);
    assert_eq!(one, two);
    // and the command line writes the same bytes
    let cli = spanfe(&["study", s.to_str().unwrap()]);
    ok(&cli);
    let stdout = String::from_utf8_lossy(&cli.stdout);
    let (provenance, csv) = stdout.split_once('\n').unwrap();
    assert_eq!(csv, one);
    assert_eq!(
        provenance,
        study.provenance(1, 1).line(),
        "the first line records the study"
    );
}

#[test]
fn resume_keeps_finished_rows_and_completes_the_rest() {
    let dir = scratch("resume");
    let s = write_study(&dir, GRID, OUT);
    let s = s.to_str().unwrap();
    let out = dir.join("out.csv");
    let o = out.to_str().unwrap();
    ok(&spanfe(&["study", s, "--output", o]));
    let full = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = full.lines().collect();
    // interrupted: the last four rows never written
    let mut cut = lines[..lines.len() - 4].join("\n");
    cut.push('\n');
    std::fs::write(&out, &cut).unwrap();
    ok(&spanfe(&["study", s, "--resume", "--output", o]));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), full);

    // a finished row is kept as it is, not recomputed
    let marked = full.replacen(",ok,", ",kept,", 1);
    assert_ne!(marked, full);
    std::fs::write(&out, &marked).unwrap();
    ok(&spanfe(&["study", s, "--resume", "--output", o]));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), marked);

    // a file without provenance is refused
    std::fs::write(&out, "index,configurations,tension_n\n0,1,800\n").unwrap();
    let r = spanfe(&["study", s, "--resume", "--output", o]);
    assert_eq!(r.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&r.stderr).contains("provenance"));
}

#[test]
fn bad_axes_are_exit_2_errors_naming_file_and_key() {
    let dir = scratch("errors");
    let cases: [(&str, &str); 7] = [
        (
            "[[axis]]\nkey = \"mass\"\nfrom = 0.1\nto = 0.5\nstep = 0.0\n",
            "axis[1].step",
        ),
        (
            "[[axis]]\nkey = \"mass\"\nfrom = 0.1\nto = 0.5\nstep = -0.1\n",
            "axis[1].step",
        ),
        (
            "[[axis]]\nkey = \"mass\"\nfrom = 0.5\nto = 0.1\nstep = 0.1\n",
            "axis[1].to",
        ),
        (
            "[[axis]]\nkey = \"position\"\nvalues = [1.0, 8.0]\n",
            "axis[1].position",
        ),
        ("[[axis]]\nkey = \"mass\"\nvalues = []\n", "axis[1].mass"),
        ("[[axis]]\nkey = \"colour\"\nvalues = [1]\n", "axis[1].key"),
        (
            "[[axis]]\nkey = \"mass\"\nvalues = [0.1]\nstpe = 2\n",
            "axis[1].stpe",
        ),
    ];
    for (axes, key) in cases {
        let s = write_study(&dir, axes, "mode = 2\n");
        let out = spanfe(&["study", s.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{axes}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("study.toml") && err.contains(key),
            "{key}: {err}"
        );
    }
    for (output, why) in [
        ("frequency = 16.0\nsection = [2.0, 1.0]\n", "0 <= from < to"),
        ("frequency = 16.0\nsection = [1.0, 9.0]\n", "0 <= from < to"),
        ("frequency = 16.0\nsection = 1.0\n", "[from, to]"),
        ("section = [1.0, 2.0]\n", "needs output.frequency"),
        ("frequency = 16.0\nsection = [3.0, 3.001]\n", "spacing"),
    ] {
        let s = write_study(&dir, GRID, output);
        let out = spanfe(&["study", s.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{output}: {err}");
        assert!(err.contains("output.section") && err.contains(why), "{err}");
    }
    let s = write_study(&dir, GRID, "mode = 2\nfrequncy = 3\n");
    let out = spanfe(&["study", s.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("output.frequncy"));
}

/// An absorber at midspan, a node of mode 2, tuned from below mode 2 to above it: the
/// absorber mode crosses mode 2 without coupling to it. Sorted by frequency, "mode 2"
/// jumps between the two; tracked by MAC it stays the bare span's 7.2450 Hz mode, and since
/// what moves past it is the absorber's own mode, not another conductor mode, no row flags
/// a crossing.
#[test]
fn mac_tracking_follows_a_mode_through_a_crossing() {
    let dir = scratch("crossing");
    let text = format!(
        "model = \"{}\"\n[device]\nname = \"absorber\"\nposition = 3.66\nmass = 0.0\n\
         absorber = {{ mass = 0.3, stiffness = 500.0, damping = 0.0 }}\n\
         [[axis]]\nkey = \"absorber_stiffness\"\nfrom = 200.0\nto = 1200.0\nstep = 100.0\n\
         [output]\nmodes = [1, 2, 3]\nmode = 2\n",
        repo("models/bench-final.toml")
    );
    let p = dir.join("crossing.toml");
    std::fs::write(&p, text).unwrap();
    let study = Study::from_file(&p).unwrap();
    let all: Vec<usize> = (0..study.len()).collect();
    let refs = study::references(&study, &all).unwrap();
    let rows = study::run(&study, &refs, &all).unwrap();
    let cols = study.columns();
    let at = |name: &str| cols.iter().position(|c| c == name).unwrap();
    let (f2, mac2, rank2, flag2) = (at("f2_hz"), at("mac2"), at("rank2"), at("flag2"));
    let mut ranks = Vec::new();
    for r in &rows {
        let study::Cell::Num(f) = r.cells[f2] else {
            panic!()
        };
        let study::Cell::Num(m) = r.cells[mac2] else {
            panic!()
        };
        let study::Cell::Int(k) = r.cells[rank2] else {
            panic!()
        };
        assert!((f - 7.2450).abs() < 1e-3, "tracked mode 2 at {f} Hz");
        assert!(m > 0.999, "MAC {m}");
        let study::Cell::Text(flag) = &r.cells[flag2] else {
            panic!()
        };
        assert_eq!(flag, "ok", "flag {flag} at rank {k}");
        ranks.push(k);
    }
    // below the crossing the absorber mode sits under mode 2, above it over it
    assert_eq!(ranks.first(), Some(&3));
    assert_eq!(ranks.last(), Some(&2));
}

#[test]
fn study_plots_are_lines_for_one_axis_and_a_heat_map_for_two() {
    let dir = std::env::temp_dir().join(format!("spanfe-study-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |study: &str, svg: &std::path::Path, extra: &[&str]| {
        let mut args = vec!["study", study, "--plot", svg.to_str().unwrap()];
        args.extend_from_slice(extra);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_spanfe"))
            .args(&args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        std::fs::read_to_string(svg).unwrap()
    };
    // one axis (mass): a line of the loop shortening against mass
    let svg = run("studies/table-2.3.toml", &dir.join("one.svg"), &[]);
    spanfe::plot::check_well_formed(&svg).unwrap();
    assert!(
        svg.contains("<polyline") && svg.contains("shortening_device_m") && svg.contains("mass_kg")
    );
    // two axes with many values each: a heat map, one cell per configuration
    let heat = dir.join("heat.toml");
    let model = std::fs::canonicalize("studies/bench-final-shaker.toml").unwrap();
    std::fs::write(
        &heat,
        format!(
            "model = {:?}\n[device]\nname = \"mass\"\nposition = 1.0\nmass = 0.1\n[[axis]]\nkey = \"mass\"\nvalues = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]\n[[axis]]\nkey = \"position\"\nfrom = 0.5\nto = 6.5\nstep = 1.0\n[output]\nmodes = [4]\nmode = 4\n",
            model.to_str().unwrap()
        ),
    )
    .unwrap();
    let svg = run(
        heat.to_str().unwrap(),
        &dir.join("heat.svg"),
        &["--plot-column", "shift4_hz"],
    );
    spanfe::plot::check_well_formed(&svg).unwrap();
    let cells = svg.matches("<rect").count();
    assert!(cells >= 7 * 7, "{cells} rects");
    // an unknown column is a one-line error naming the option
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args([
            "study",
            "studies/table-2.3.toml",
            "--plot",
            dir.join("x.svg").to_str().unwrap(),
            "--plot-column",
            "nope",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--plot-column"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `output.section` bounds the RMS maximum: over a stretch of the span it is at most the
/// whole span's, equal to it when the stretch holds the whole-span maximum, and the bare
/// reference is taken over the same stretch.
#[test]
fn a_section_bounds_the_rms_maximum_of_device_and_bare_span() {
    let dir = scratch("section");
    let axes = "[[axis]]\nkey = \"position\"\nvalues = [0.915, 2.745]\n";
    let run = |section: &str| -> Vec<Vec<f64>> {
        let s = write_study(
            &dir,
            axes,
            &format!("mode = 4\nfrequency = 16.0\n{section}"),
        );
        let study = Study::from_file(&s).unwrap();
        let all: Vec<usize> = (0..study.len()).collect();
        let refs = study::references(&study, &all).unwrap();
        let cols = study.columns();
        let at = |n: &str| cols.iter().position(|c| c == n).unwrap();
        study::run(&study, &refs, &all)
            .unwrap()
            .iter()
            .map(|r| {
                [
                    "rms_max_m",
                    "bare_rms_max_m",
                    "rms_mean_m",
                    "bare_rms_mean_m",
                ]
                .iter()
                .map(|n| match &r.cells[at(n)] {
                    study::Cell::Num(x) => *x,
                    other => panic!("{other:?}"),
                })
                .collect()
            })
            .collect()
    };
    let whole = run("");
    let all = run("section = [0.0, 7.32]\n");
    let part = run("section = [0.915, 2.745]\n");
    for i in 0..2 {
        for j in 0..2 {
            assert_eq!(
                whole[i][j], all[i][j],
                "an explicit whole span is the default"
            );
            assert!(part[i][j] <= whole[i][j] && part[i][j] > 0.0);
        }
    }
    // the bare span's section maximum is the same for both positions (it has no device)
    assert_eq!(part[0][1], part[1][1]);
    assert_eq!(part[0][3], part[1][3]);
    assert!(
        part[0][1] < whole[0][1],
        "the bare maximum lies outside the section"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Lines of a study CSV after its provenance line and header.
fn data_rows(text: &str) -> Vec<&str> {
    text.lines().skip(2).collect()
}

fn code_and_err(out: &Output) -> (Option<i32>, String) {
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A refusal: exit 2, one line, naming the file and containing `why`.
fn refused(out: &Output, file: &str, why: &str) {
    let (code, err) = code_and_err(out);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains(file) && err.contains(why),
        "want '{why}': {err}"
    );
}

#[test]
fn resume_refuses_rows_of_another_study_and_recomputes_a_row_cut_short() {
    let dir = scratch("resume-honest");
    let s = write_study(&dir, GRID, OUT);
    let s = s.to_str().unwrap();
    let out = dir.join("out.csv");
    let o = out.to_str().unwrap();
    ok(&spanfe(&["study", s, "--output", o]));
    let full = std::fs::read_to_string(&out).unwrap();
    let resume = || spanfe(&["study", s, "--resume", "--output", o]);

    // the last row cut mid-line (no newline): dropped and computed again
    let cut = &full[..full.len() - 40];
    std::fs::write(&out, cut).unwrap();
    let r = resume();
    ok(&r);
    assert!(String::from_utf8_lossy(&r.stderr).contains("cut short"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), full);
    // ... and cut to its first 12 fields, newline kept
    let last = *data_rows(&full).last().unwrap();
    let twelve: Vec<&str> = last.split(',').take(12).collect();
    let cut = full.replace(last, &twelve.join(","));
    std::fs::write(&out, &cut).unwrap();
    ok(&resume());
    assert_eq!(std::fs::read_to_string(&out).unwrap(), full);

    // a row cut short that is not the last is damage, not an interruption
    let second = data_rows(&full)[1];
    let damaged = full.replace(second, &second[..second.len() / 2]);
    std::fs::write(&out, &damaged).unwrap();
    refused(&resume(), "out.csv", "line 4");
    // a row given twice
    let first = data_rows(&full)[0];
    std::fs::write(&out, full.replace(first, &format!("{first}\n{first}"))).unwrap();
    refused(&resume(), "out.csv", "appears twice");

    // the rows of the same columns from other axis values: another study file
    let other = dir.join("other");
    std::fs::create_dir_all(&other).unwrap();
    let s2 = write_study(&other, &GRID.replace("0.132", "0.2"), OUT);
    std::fs::write(&out, &full).unwrap();
    let r = spanfe(&["study", s2.to_str().unwrap(), "--resume", "--output", o]);
    refused(&r, "out.csv", "different study file");
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        full,
        "file untouched"
    );

    // the same study text on another model file
    let model = std::fs::read_to_string(repo("studies/bench-final-shaker.toml")).unwrap();
    let same_dir = dir.join("same");
    std::fs::create_dir_all(&same_dir).unwrap();
    std::fs::write(same_dir.join("m.toml"), &model).unwrap();
    let twin = same_dir.join("study.toml");
    std::fs::write(
        &twin,
        format!("model = \"m.toml\"\n[device]\nname = \"mass\"\nposition = 1.0\nmass = 0.1\n{GRID}\n[output]\n{OUT}\n"),
    )
    .unwrap();
    let t = twin.to_str().unwrap();
    let o2 = same_dir.join("out.csv");
    let o2 = o2.to_str().unwrap();
    ok(&spanfe(&["study", t, "--shard", "1/3", "--output", o2]));
    std::fs::write(same_dir.join("m.toml"), model.replace("872.0", "880.0")).unwrap();
    let r = spanfe(&["study", t, "--shard", "1/3", "--resume", "--output", o2]);
    refused(&r, "out.csv", "different model file");

    // another shard of the same study
    std::fs::write(same_dir.join("m.toml"), &model).unwrap();
    let r = spanfe(&["study", t, "--shard", "2/3", "--resume", "--output", o2]);
    refused(&r, "out.csv", "shard 1/3");
    // another engine version
    let text = std::fs::read_to_string(o2).unwrap();
    std::fs::write(o2, text.replacen("engine=", "engine=0.0.0-", 1)).unwrap();
    let r = spanfe(&["study", t, "--shard", "1/3", "--resume", "--output", o2]);
    refused(&r, "out.csv", "written by spanfe 0.0.0-");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn merge_refuses_shards_of_other_studies_versions_or_cut_short() {
    let dir = scratch("merge-provenance");
    let a = write_study(&dir, GRID, OUT);
    let other = dir.join("b");
    std::fs::create_dir_all(&other).unwrap();
    let b = write_study(&other, &GRID.replace("0.383", "0.4"), OUT);
    let shard = |study: &Path, k: usize, name: &str| -> String {
        let p = dir.join(name);
        ok(&spanfe(&[
            "study",
            study.to_str().unwrap(),
            "--shard",
            &format!("{k}/2"),
            "--output",
            p.to_str().unwrap(),
        ]));
        p.to_str().unwrap().to_string()
    };
    let (a1, a2, b2) = (
        shard(&a, 1, "a1.csv"),
        shard(&a, 2, "a2.csv"),
        shard(&b, 2, "b2.csv"),
    );
    let merged = spanfe(&["study", "merge", &a1, &a2]);
    ok(&merged);
    let full = spanfe(&["study", a.to_str().unwrap()]);
    assert_eq!(
        merged.stdout, full.stdout,
        "merged equals one run, provenance too"
    );

    refused(
        &spanfe(&["study", "merge", &a1, &b2]),
        "b2.csv",
        "different study",
    );
    let text = std::fs::read_to_string(&a2).unwrap();
    let v = dir.join("v.csv");
    std::fs::write(&v, text.replacen("engine=", "engine=9.9.9-", 1)).unwrap();
    refused(
        &spanfe(&["study", "merge", &a1, v.to_str().unwrap()]),
        "v.csv",
        "written by spanfe",
    );
    let copy = dir.join("copy.csv");
    std::fs::copy(&a1, &copy).unwrap();
    refused(
        &spanfe(&["study", "merge", &a1, copy.to_str().unwrap(), &a2]),
        "copy.csv",
        "duplicated",
    );
    let cut = dir.join("cut.csv");
    std::fs::write(&cut, &text[..text.len() - 10]).unwrap();
    refused(
        &spanfe(&["study", "merge", &a1, cut.to_str().unwrap()]),
        "cut.csv",
        "cut short",
    );
    // a shard without provenance (a plain CSV) is not a shard
    let plain = dir.join("plain.csv");
    std::fs::write(&plain, text.split_once('\n').unwrap().1).unwrap();
    refused(
        &spanfe(&["study", "merge", &a1, plain.to_str().unwrap()]),
        "plain.csv",
        "provenance",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Kills a study mid-run with `signal`, then resumes it: the file left behind is a whole
/// checkpoint, nothing of the temporary file remains (SIGTERM) or it is cleaned by the
/// next run (SIGKILL), and the resumed file is byte for byte the uninterrupted run's.
fn kill_and_resume(signal: &str) {
    use std::os::unix::process::ExitStatusExt;
    let dir = scratch(&format!("kill-{signal}"));
    let s = write_study(&dir, GRID, OUT);
    let s = s.to_str().unwrap();
    let whole = dir.join("whole.csv");
    ok(&spanfe(&["study", s, "--output", whole.to_str().unwrap()]));
    let whole = std::fs::read_to_string(&whole).unwrap();
    let total = data_rows(&whole).len();
    let out = dir.join("out.csv");
    // one thread: batches of 4 configurations, a save after each (--checkpoint 0), each
    // save held 300 ms before its rename so the kill lands while rows remain to do
    let mut child = Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args(["study", s, "--threads", "1", "--checkpoint", "0"])
        .args(["--resume", "--output", out.to_str().unwrap()])
        .env("SPANFE_FAULT_PAUSE_MS", "300")
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    let saved = loop {
        if let Ok(t) = std::fs::read_to_string(&out) {
            let n = data_rows(&t).len();
            if n > 0 {
                break n;
            }
        }
        assert!(t0.elapsed().as_secs() < 120, "no checkpoint written");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before a kill"
        );
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    assert!(saved < total, "{saved} of {total} rows saved");
    let pid = child.id().to_string();
    let sig = if signal == "KILL" { 9 } else { 15 };
    assert!(Command::new("kill")
        .args([&format!("-{signal}"), &pid])
        .status()
        .unwrap()
        .success());
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(sig), "{status:?}");
    // what was left is a whole checkpoint: a prefix of the uninterrupted rows
    let left = std::fs::read_to_string(&out).unwrap();
    assert!(left.ends_with('\n'));
    assert!(
        whole.starts_with(&left),
        "the checkpoint is the run's first rows"
    );
    let temporaries = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| {
                let name = e.as_ref().unwrap().file_name();
                name.to_string_lossy().contains(".spanfe-tmp-")
            })
            .count()
    };
    if signal == "TERM" {
        assert_eq!(temporaries(), 0, "SIGTERM removes the temporary file");
    }
    let r = spanfe(&["study", s, "--resume", "--output", out.to_str().unwrap()]);
    ok(&r);
    let done = data_rows(&left).len();
    assert!(
        String::from_utf8_lossy(&r.stderr).contains(&format!("{done} of the {total}")),
        "resumed from the checkpoint: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), whole);
    assert_eq!(temporaries(), 0, "no temporary file left");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_study_killed_by_sigterm_resumes_to_the_uninterrupted_bytes() {
    kill_and_resume("TERM");
}

#[test]
fn a_study_killed_by_sigkill_resumes_to_the_uninterrupted_bytes() {
    kill_and_resume("KILL");
}

#[test]
fn threads_option_gives_the_same_bytes() {
    let dir = scratch("threads-cli");
    let s = write_study(&dir, GRID, OUT);
    let s = s.to_str().unwrap();
    let one = spanfe(&["study", s, "--threads", "1"]);
    ok(&one);
    let three = spanfe(&["study", s, "--threads", "3"]);
    ok(&three);
    assert_eq!(one.stdout, three.stdout);
    // the JSON output carries the same provenance
    let json = spanfe(&["study", s, "--format", "json", "--shard", "2/3"]);
    ok(&json);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let study = Study::from_file(Path::new(s)).unwrap();
    assert_eq!(v["provenance"]["study_sha256"], study.study_sha256.as_str());
    assert_eq!(v["provenance"]["model_sha256"], study.model_sha256.as_str());
    assert_eq!(v["provenance"]["shard"], "2/3");
    assert_eq!(v["provenance"]["engine"], env!("CARGO_PKG_VERSION"));
    assert_eq!(
        study.model_sha256,
        spanfe::hash::sha256_hex(&std::fs::read(repo("studies/bench-final-shaker.toml")).unwrap())
    );
    refused(
        &spanfe(&["study", s, "--threads", "0"]),
        "command line",
        "--threads",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn slurm_scripts_run_the_shards_and_their_merge() {
    let dir = scratch("slurm");
    let s = write_study(&dir, GRID, OUT);
    let s = s.to_str().unwrap();
    let jobs = dir.join("jobs");
    let out = spanfe(&[
        "study",
        s,
        "--slurm",
        jobs.to_str().unwrap(),
        "--shards",
        "3",
        "--max-running",
        "2",
        "--cpus-per-task",
        "2",
        "--partition",
        "short",
        "--time",
        "00:10:00",
    ]);
    ok(&out);
    let array = std::fs::read_to_string(jobs.join("array.sh")).unwrap();
    assert!(array.contains("#SBATCH --array=0-2%2"));
    assert!(array.contains(&format!("'{}'", env!("CARGO_BIN_EXE_spanfe"))));
    // without Slurm, run each task as Slurm would: SLURM_ARRAY_TASK_ID = 0, 1, 2, then merge
    for i in 0..3 {
        let st = Command::new("bash")
            .arg(jobs.join("array.sh"))
            .env("SLURM_ARRAY_TASK_ID", i.to_string())
            .status()
            .unwrap();
        assert!(st.success());
    }
    assert!(Command::new("bash")
        .arg(jobs.join("merge.sh"))
        .status()
        .unwrap()
        .success());
    let single = spanfe(&["study", s]);
    ok(&single);
    assert_eq!(
        std::fs::read(jobs.join("study.csv")).unwrap(),
        single.stdout
    );

    // the shard count from a target time per task: a tiny target gives one shard per
    // configuration, a generous one a single shard
    let n = |t: &str| -> String {
        let o = spanfe(&[
            "study",
            s,
            "--slurm",
            jobs.to_str().unwrap(),
            "--task-time",
            t,
        ]);
        ok(&o);
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .next()
            .unwrap()
            .to_string()
    };
    assert!(n("0.000001").starts_with("14 configurations in 14 shards"));
    assert!(n("10h").starts_with("14 configurations in 1 shards"));
    refused(
        &spanfe(&["study", s, "--slurm", jobs.to_str().unwrap()]),
        "command line",
        "--shards",
    );
    refused(
        &spanfe(&["study", s, "--shards", "2"]),
        "command line",
        "needs --slurm",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The robot's absorber (≈ 9.5 Hz on its spring) adds a mode of its own between bare
/// modes 2 and 3 and moves every conductor mode above it one place up the spectrum. Over a
/// grid of robot masses and positions, that shift must not be flagged as a crossing; the
/// rank column shows the shift is there (the old flag would have fired on it). A 1.1 kg
/// robot at 0.87 m distorts mode 2 so much that its best match has MAC 0.65: a veering,
/// flagged `low_mac` only.
#[test]
fn the_absorbers_own_mode_is_not_a_crossing() {
    let dir = scratch("absorber-rank");
    let text = format!(
        "model = \"{}\"\ndevice = \"robot\"\n\
         [[axis]]\nkey = \"mass\"\nvalues = [0.2, 0.404, 0.8, 1.1]\n\
         [[axis]]\nkey = \"position\"\nvalues = [0.6, 0.87, 1.3725, 2.2, 3.0]\n\
         [output]\nmodes = [1, 2, 3, 4, 5, 6]\nmode = 4\n",
        repo("models/bench-final-robot.toml")
    );
    let p = dir.join("robot.toml");
    std::fs::write(&p, text).unwrap();
    let study = Study::from_file(&p).unwrap();
    let all: Vec<usize> = (0..study.len()).collect();
    let refs = study::references(&study, &all).unwrap();
    let rows = study::run(&study, &refs, &all).unwrap();
    let cols = study.columns();
    let at = |name: &str| cols.iter().position(|c| c == name).unwrap();
    let mut shifted = 0;
    for row in &rows {
        let line = row.csv();
        let cells: Vec<&str> = line.trim_end().split(',').collect();
        for n in 1..=6 {
            let flag = cells[at(&format!("flag{n}"))];
            assert!(
                !flag.contains("order_change"),
                "row {}: mode {n} flagged {flag}: {line}",
                row.index
            );
            let rank: usize = cells[at(&format!("rank{n}"))].parse().unwrap();
            if rank == n + 1 {
                shifted += 1;
            }
        }
    }
    // modes 3..6 sit above the absorber's mode in every row
    assert!(shifted >= 4 * rows.len(), "{shifted} shifted ranks");
    // 1.1 kg at 0.87 m (mass 4 of 4, position 2 of 5): mode 2 veers, and says so
    let heavy = rows[3 * 5 + 1].csv();
    let cells: Vec<&str> = heavy.trim_end().split(',').collect();
    assert_eq!(cells[at("mass_kg")], "1.1");
    assert_eq!(cells[at("flag2")], "low_mac", "{heavy}");
    // the absorber's own mode is identified by its energy share
    let m = study.configure(0);
    let table = spanfe::modal_table::analyse(
        &m,
        spanfe::modal::Request::Lowest(7),
        &spanfe::modal::Settings::default(),
    )
    .unwrap();
    let ranks = study::conductor_ranks(&m, &table);
    assert_eq!(ranks.iter().filter(|r| r.is_none()).count(), 1, "{ranks:?}");
    let own = ranks.iter().position(|r| r.is_none()).unwrap();
    let shares: Vec<f64> = table
        .vectors
        .iter()
        .map(|u| study::absorber_energy_share(&table.system, &m, u))
        .collect();
    // the absorber's mode carries most of its energy in the absorber, the others little
    assert!(shares[own] > 0.5, "{shares:?}");
    for (j, s) in shares.iter().enumerate().filter(|(j, _)| *j != own) {
        assert!(*s < shares[own] / 2.0, "mode {}: {s} ({shares:?})", j + 1);
    }
    // its frequency lies near the absorber's own √(k/m)/2π
    let fa = m.attachments[0]
        .absorber
        .as_ref()
        .unwrap()
        .natural_frequency_hz();
    let f = table.rows[own].frequency_hz;
    assert!((f / fa - 1.0).abs() < 0.2, "{f} Hz vs {fa} Hz");
}

#[test]
fn a_mode_whose_estimate_exceeds_the_tolerance_is_flagged_beyond_tolerance() {
    // on the quintic's 28 elements fixed by the model (the automatic mesh would give the
    // mass a node of its own) a mass 1 cm from the midspan shaker shares the shaker's node:
    // the modal table is not within its tolerance there, and the study row must say so for
    // the modes concerned, while a mass well clear of the shaker is not flagged
    let dir = scratch("beyond");
    let model = std::fs::read_to_string(repo("studies/bench-final-shaker.toml"))
        .unwrap()
        .replace("[mesh]\n", "[mesh]\nelements = 28\n");
    assert!(model.contains("elements = 28"));
    std::fs::write(dir.join("model.toml"), model).unwrap();
    let text = "model = \"model.toml\"\n[device]\nname = \"mass\"\nposition = 1.0\nmass = 0.649\n\
         [[axis]]\nkey = \"position\"\nvalues = [1.0, 3.67]\n\
         [output]\nmodes = [1, 5, 11]\nmode = 5\n";
    let p = dir.join("study.toml");
    std::fs::write(&p, text).unwrap();
    let out = dir.join("rows.csv");
    ok(&spanfe(&[
        "study",
        p.to_str().unwrap(),
        "--output",
        out.to_str().unwrap(),
    ]));
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(rows.len(), 2);
    for n in [1, 5, 11] {
        assert!(
            !rows[0][col(&format!("flag{n}"))].contains("beyond_tolerance"),
            "mode {n} at 1.0 m: {:?}",
            rows[0]
        );
    }
    // the estimate of mode 11 at 3.67 m is above the tolerance 1e-6
    assert!(
        rows[1][col("flag11")].contains("beyond_tolerance"),
        "mode 11 at 3.67 m: {:?}",
        rows[1]
    );
    std::fs::remove_dir_all(&dir).ok();
}
