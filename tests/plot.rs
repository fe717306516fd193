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

/// Occurrences of `pat` in the data groups (not the legend).
fn in_data(svg: &str, pat: &str) -> usize {
    svg.split("<g class=\"data\">")
        .skip(1)
        .map(|g| g[..g.find("</g>").unwrap()].matches(pat).count())
        .sum()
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
    assert_eq!(in_data(&svg, "<circle "), count("antinodes_m"));
    assert_eq!(in_data(&svg, "<polygon "), count("nodes_m"));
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
    let stops = in_data(&svg, "<circle ");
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

/// The `stroke` colour of every `<polyline>`, in document order.
fn strokes(svg: &str) -> Vec<String> {
    svg.split("<polyline")
        .skip(1)
        .map(|s| {
            let c = s.split("stroke=\"").nth(1).unwrap();
            c[..c.find('"').unwrap()].to_string()
        })
        .collect()
}

/// (left, top, right, bottom) of the first `<rect class="frame">`.
fn frame(svg: &str) -> (f64, f64, f64, f64) {
    let r = svg.split("<rect class=\"frame\"").nth(1).unwrap();
    let r = &r[..r.find("/>").unwrap()];
    let attr = |name: &str| -> f64 {
        let v = r.split(&format!(" {name}=\"")).nth(1).unwrap();
        v[..v.find('"').unwrap()].parse().unwrap()
    };
    let (x, y) = (attr("x"), attr("y"));
    (x, y, x + attr("width"), y + attr("height"))
}

#[test]
fn plots_use_nothing_common_renderers_drop_and_keep_the_legend_off_the_data() {
    let svgs = [
        plot("r-modes.svg", &["modes", "models/bench-final-robot.toml"]),
        plot(
            "r-harmonic.svg",
            &["harmonic", "models/bench-final-robot.toml"],
        ),
        plot(
            "r-track.svg",
            &[
                "track",
                "models/bench-final-robot.toml",
                "--strategy",
                "all",
            ],
        ),
    ];
    for svg in &svgs {
        for bad in [
            "clip-path",
            "clipPath",
            "mask",
            "filter",
            "fill-opacity",
            "class=\"point\"",
        ] {
            assert!(!svg.contains(bad), "{bad}");
        }
        // every rotation is a plain rotate(a) after a translate, never rotate(a cx cy)
        for t in svg.split("rotate(").skip(1) {
            let args = &t[..t.find(')').unwrap()];
            assert!(args.parse::<f64>().is_ok(), "rotate({args})");
        }
        let (_, _, right, _) = frame(svg);
        let legend = svg
            .split("<g class=\"legend\">\n<rect x=\"")
            .nth(1)
            .unwrap();
        let lx: f64 = legend[..legend.find('"').unwrap()].parse().unwrap();
        assert!(lx > right, "legend at {lx}, plot area ends at {right}");
    }
    // the hill climb's path is drawn last, over the others, in its legend colour
    let track = &svgs[2];
    let at = track.find(">hill path (").unwrap();
    let entry = &track[..at];
    let entry = &entry[entry.rfind("<line").unwrap()..];
    let c = entry.split("stroke=\"").nth(1).unwrap();
    let hill = &c[..c.find('"').unwrap()];
    assert_eq!(strokes(track).last().map(String::as_str), Some(hill));
}

#[test]
fn a_probe_keeps_its_colour_in_both_sweep_panels() {
    let svg = plot(
        "colours.svg",
        &[
            "sweep",
            "models/bench-final-robot.toml",
            "--from",
            "5",
            "--to",
            "20",
            "--step",
            "1",
            "--probe",
            "1.0",
            "--probe",
            "2.5",
        ],
    );
    let s = strokes(&svg);
    assert_eq!(s.len(), 4);
    assert_eq!(s[0], s[2]);
    assert_eq!(s[1], s[3]);
    assert_ne!(s[0], s[1]);
    // one legend for both panels
    assert_eq!(svg.matches(">probe at 1 m<").count(), 1);
}

#[test]
fn modes_plot_draws_the_modes_asked_for_over_the_range_asked_for() {
    let svg = plot(
        "zoom.svg",
        &[
            "modes",
            "models/drake-300m.toml",
            "--count",
            "12",
            "--modes",
            "1,6,12",
            "--x-range",
            "0:60",
        ],
    );
    for n in [1, 6, 12] {
        assert!(svg.contains(&format!(">mode {n} (")), "mode {n}");
    }
    assert!(!svg.contains(">mode 2 ("));
    let lines = polylines(&svg);
    assert_eq!(lines.len(), 3, "{lines:?}");
    // a fifth of the span keeps 401 samples or so
    assert!(lines.iter().all(|&n| n >= 390), "{lines:?}");
    let (left, top, right, bottom) = frame(&svg);
    for run in svg.split("<polyline").skip(1) {
        let pts = run.split("points=\"").nth(1).unwrap();
        for p in pts[..pts.find('"').unwrap()].split_whitespace() {
            let (x, y) = p.split_once(',').unwrap();
            let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
            assert!(
                x >= left - 0.01 && x <= right + 0.01,
                "x {x} outside [{left}, {right}]"
            );
            assert!(y >= top - 0.01 && y <= bottom + 0.01, "y {y}");
        }
    }
    let xt: Vec<f64> = texts_in(&svg, "x-ticks")
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(xt.first(), Some(&0.0));
    assert_eq!(xt.last(), Some(&60.0));
    // a mode not computed, or the options without a plot, are input errors
    for args in [
        vec![
            "modes",
            "models/bench-final.toml",
            "--count",
            "4",
            "--modes",
            "5",
            "--plot",
            "m.svg",
        ],
        vec![
            "modes",
            "models/bench-final.toml",
            "--modes",
            "0",
            "--plot",
            "m.svg",
        ],
        vec![
            "modes",
            "models/bench-final.toml",
            "--x-range",
            "3:1",
            "--plot",
            "m.svg",
        ],
        vec!["modes", "models/bench-final.toml", "--modes", "2"],
    ] {
        let (code, out, err) = spanfe(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("--modes") || err.contains("--x-range"),
            "{err}"
        );
        assert!(out.is_empty());
    }
    assert!(!std::path::Path::new("m.svg").exists());
    // --modes alone asks for as many modes as it names
    let svg = plot(
        "m20.svg",
        &["modes", "models/bench-final.toml", "--modes", "20"],
    );
    assert!(svg.contains(">mode 20 ("));
}

#[test]
fn png_output_holds_the_data_pixels_and_the_text() {
    use spanfe::plot::render_png;
    let svg = plot(
        "for-png.svg",
        &["modes", "models/bench-final-robot.toml", "--count", "6"],
    );
    let p = temp("modes.png");
    let (code, _, err) = spanfe(&[
        "modes",
        "models/bench-final-robot.toml",
        "--count",
        "6",
        "--plot",
        p.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&p).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let img = resvg::tiny_skia::Pixmap::decode_png(&bytes).unwrap();
    let attr = |name: &str| -> u32 {
        let v = svg
            .split(&format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" {name}=\""
            ))
            .nth(1);
        let v = v.unwrap_or_else(|| svg.split(&format!(" {name}=\"")).nth(1).unwrap());
        v[..v.find('"').unwrap()].parse::<f64>().unwrap().round() as u32
    };
    assert_eq!((img.width(), img.height()), (attr("width"), attr("height")));
    // pixels of mode 1's colour (#1f77b4) inside the plot area, with and without the data
    let (l, t, r, b) = frame(&svg);
    let count = |img: &resvg::tiny_skia::Pixmap, rgb: (u8, u8, u8), area: (f64, f64, f64, f64)| {
        let mut n = 0;
        for y in area.1 as u32 + 2..area.3 as u32 - 1 {
            for x in area.0 as u32 + 2..area.2 as u32 - 1 {
                let c = img.pixel(x, y).unwrap().demultiply();
                let close = |a: u8, b: u8| (a as i32 - b as i32).abs() <= 24;
                if close(c.red(), rgb.0) && close(c.green(), rgb.1) && close(c.blue(), rgb.2) {
                    n += 1;
                }
            }
        }
        n
    };
    let blue = (0x1f, 0x77, 0xb4);
    let with = count(&img, blue, (l, t, r, b));
    let start = svg.find("<g class=\"data\">").unwrap();
    let end = start + svg[start..].find("</g>\n").unwrap() + 5;
    let axes = format!("{}{}", &svg[..start], &svg[end..]);
    let bare = resvg::tiny_skia::Pixmap::decode_png(&render_png(&axes).unwrap()).unwrap();
    let without = count(&bare, blue, (l, t, r, b));
    // mode 1's half sine is ~700 px long and 1.5 px wide; antialiased edges and the other
    // modes crossing it leave about two thirds of a pixel per column in its pure colour
    assert!(
        with > 300 && without == 0,
        "{with} with, {without} without the data"
    );
    // the title's text is drawn with the shipped font: dark pixels above the plot area
    let dark = count(&img, (0, 0, 0), (0.0, 0.0, img.width() as f64, t - 4.0));
    assert!(dark > 200, "{dark} dark pixels in the title");
}
