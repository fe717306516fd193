//! `--plot FILE.svg` as a user meets it: a standalone, well-formed SVG holding the series
//! and the axis labels with units; a bad target is a one-line error with exit code 2.

mod common;
use common::spanfe;

use spanfe::plot::{check_well_formed, nice_ticks, Chart, Panel, Series};
use std::path::PathBuf;

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("spanfe-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    let _ = std::fs::remove_file(&p);
    p
}

/// Runs `args` with `--plot` into a fresh file; returns the SVG after checking it parses.
fn plot(name: &str, args: &[&str]) -> String {
    let p = temp(name);
    let mut a: Vec<&str> = args.to_vec();
    let ps = p.to_str().unwrap().to_string();
    a.extend(["--plot", &ps]);
    let (code, _, err) = spanfe(&a);
    assert_eq!(code, 0, "{err}");
    let svg = std::fs::read_to_string(&p).unwrap();
    check_well_formed(&svg).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(svg.starts_with("<?xml"));
    assert!(svg.contains("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""));
    assert!(svg.contains("viewBox=\"0 0 "));
    assert!(svg.trim_end().ends_with("</svg>"));
    svg
}

/// Point counts of every `<polyline>`.
fn polylines(svg: &str) -> Vec<usize> {
    svg.split("<polyline")
        .skip(1)
        .map(|s| {
            let pts = s.split("points=\"").nth(1).unwrap();
            let pts = &pts[..pts.find('"').unwrap()];
            pts.split_whitespace().count()
        })
        .collect()
}

/// The text of every `<text>` inside the `<g class="CLASS">` groups.
fn texts_in(svg: &str, class: &str) -> Vec<String> {
    let mut out = Vec::new();
    for g in svg.split(&format!("<g class=\"{class}\"")).skip(1) {
        let g = &g[..g.find("</g>").unwrap()];
        for t in g.split("<text").skip(1) {
            let t = &t[t.find('>').unwrap() + 1..];
            out.push(t[..t.find("</text>").unwrap()].to_string());
        }
    }
    out
}

#[test]
fn modes_plot_holds_six_shapes_nodes_antinodes_and_the_robot() {
    let svg = plot(
        "modes.svg",
        &["modes", "models/bench-final-robot.toml", "--count", "8"],
    );
    // six shapes (not eight), each 401 samples
    assert_eq!(polylines(&svg), vec![401; 6]);
    for n in 1..=6 {
        assert!(
            svg.contains(&format!(">mode {n} (")),
            "mode {n} in the legend"
        );
    }
    assert!(!svg.contains(">mode 7 ("));
    assert!(svg.contains("position along the span x [m]"));
    assert!(svg.contains("normalised displacement"));
    assert!(svg.contains(">nodes<") && svg.contains(">antinodes<"));
    assert!(svg.contains("class=\"marker-label\"") && svg.contains(">robot<"));
    // one circle per antinode, one diamond per node, as the JSON reports them
    let (code, out, _) = spanfe(&[
        "modes",
        "models/bench-final-robot.toml",
        "--count",
        "6",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let count = |key: &str| -> usize {
        v["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m[key].as_array().unwrap().len())
            .sum()
    };
    assert_eq!(
        svg.matches("<circle class=\"point\"").count(),
        count("antinodes_m")
    );
    assert_eq!(
        svg.matches("<polygon class=\"point\"").count(),
        count("nodes_m")
    );
    // the x ticks cover the 7.32 m span
    let xt: Vec<f64> = texts_in(&svg, "x-ticks")
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
    assert!(xt[0] <= 0.0 && *xt.last().unwrap() >= 7.32, "{xt:?}");
}

#[test]
fn harmonic_plot_is_the_rms_profile_with_devices() {
    let svg = plot(
        "harmonic.svg",
        &[
            "harmonic",
            "models/bench-final-robot.toml",
            "--stations",
            "51",
        ],
    );
    assert_eq!(polylines(&svg), vec![51]);
    assert!(svg.contains("RMS displacement [mm]"));
    assert!(svg.contains("position along the span x [m]"));
    assert!(svg.contains(">robot<") && svg.contains(">force 17 N<"));
}

#[test]
fn sweep_plot_has_log_magnitude_and_phase_per_probe() {
    let svg = plot(
        "sweep.svg",
        &[
            "sweep",
            "models/bench-final-robot.toml",
            "--from",
            "1",
            "--to",
            "40",
            "--step",
            "0.5",
            "--probe",
            "1.0",
            "--probe",
            "2.5",
        ],
    );
    // two probes × (magnitude, phase), 79 frequencies each
    assert_eq!(polylines(&svg), vec![79; 4]);
    assert_eq!(svg.matches("<g class=\"panel\"").count(), 2);
    assert!(svg.contains("amplitude |w| [m]") && svg.contains("phase [°]"));
    assert!(svg.contains("frequency f [Hz]"));
    assert!(svg.contains(">probe at 1 m<") && svg.contains(">probe at 2.5 m<"));
    // the log axis is labelled in decades
    let yt = texts_in(&svg, "y-ticks");
    assert!(yt.iter().any(|t| t.contains("e-")), "{yt:?}");
}

#[test]
fn track_plot_draws_the_path_over_the_response() {
    let svg = plot(
        "track.svg",
        &[
            "track",
            "models/bench-final-robot.toml",
            "--strategy",
            "parabolic",
        ],
    );
    let lines = polylines(&svg);
    assert_eq!(lines.len(), 2, "{lines:?}");
    assert!(lines[0] > 1000, "the tabulated curve: {lines:?}");
    assert!(svg.contains("robot RMS acceleration G_RMS [m/s²]"));
    assert!(svg.contains("robot position x [m]"));
    assert!(svg.contains(">parabolic path ("));
    assert!(svg.contains(">start<"));
    let stops = svg.matches("<circle class=\"point\"").count();
    assert_eq!(stops, lines[1], "every stop marked");
}

#[test]
fn transient_plot_has_probe_and_device_histories() {
    let svg = plot(
        "transient.svg",
        &[
            "transient",
            "models/bench-final-robot.toml",
            "--duration",
            "1",
        ],
    );
    assert_eq!(svg.matches("<g class=\"panel\"").count(), 2);
    // w at the shaker; w under the robot and its absorber stroke
    let lines = polylines(&svg);
    assert_eq!(lines.len(), 3, "{lines:?}");
    assert!(lines.iter().all(|&n| n > 100 && n <= 4001), "{lines:?}");
    assert!(svg.contains("time t [s]"));
    assert!(svg.contains("displacement w at the probes [mm]"));
    assert!(svg.contains(">w at 3.66 m<") && svg.contains(">stroke of robot<"));
}

#[test]
fn bad_plot_targets_are_one_line_errors_with_exit_2() {
    let missing = temp("x").join("no-such-dir").join("p.svg");
    let m = missing.to_str().unwrap();
    for args in [
        vec!["modes", "models/bench-final.toml", "--plot", m],
        vec!["harmonic", "models/bench-final-robot.toml", "--plot", m],
        vec![
            "sweep",
            "models/bench-final-robot.toml",
            "--from",
            "1",
            "--to",
            "2",
            "--step",
            "1",
            "--plot",
            m,
        ],
        vec!["track", "models/bench-final-robot.toml", "--plot", m],
        vec![
            "transient",
            "models/bench-final-robot.toml",
            "--duration",
            "1",
            "--plot",
            m,
        ],
        vec!["modes", "models/bench-final.toml", "--plot", "modes.pdf"],
        vec![
            "track",
            "models/bench-final-robot.toml",
            "--study",
            "2",
            "--plot",
            "t.svg",
        ],
    ] {
        let (code, out, err) = spanfe(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("--plot"), "{err}");
        assert!(out.is_empty(), "nothing computed or printed: {out}");
    }
    assert!(!missing.exists());
}

#[test]
fn a_hand_built_chart_parses_and_its_ticks_cover_the_data() {
    let pts: Vec<(f64, f64)> = (0..=100)
        .map(|i| (0.0732 * i as f64, -0.37 + 1e-3 * (i * i) as f64))
        .collect();
    let mut p = Panel::new("y <units> & more [m]");
    p.series.push(Series::line("a", pts.clone()));
    let svg = Chart::new("t", "x [m]").panel(p).to_svg();
    check_well_formed(&svg).unwrap();
    assert!(svg.contains("y &lt;units&gt; &amp; more [m]"));
    let yt: Vec<f64> = texts_in(&svg, "y-ticks")
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
    let (lo, hi) = (-0.37, -0.37 + 10.0);
    assert!(yt[0] <= lo && *yt.last().unwrap() >= hi, "{yt:?}");
    assert_eq!(yt, nice_ticks(lo, hi, 6));
}
