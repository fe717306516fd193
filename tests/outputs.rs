//! Every command's three formats come from one document: the CSV reads back cell by cell
//! (one value per cell, no `;` lists) to the JSON's numbers bit for bit, tables print
//! plain decimals, and (fit, transient, validate) a table's figures are the JSON's numbers
//! rounded.

mod common;
use common::spanfe;
use serde_json::Value;

/// Splits one CSV line into cells, honouring double-quoted cells (`""` inside is a quote).
fn cells(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    out.push(cell);
    out
}

/// A parsed CSV: the header and the rows, each as long as the header, no cell a `;` list.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Csv {
    fn parse(text: &str) -> Csv {
        let mut lines = text.lines();
        let header = cells(lines.next().expect("a header"));
        let rows: Vec<Vec<String>> = lines.map(cells).collect();
        assert!(!rows.is_empty(), "no rows in\n{text}");
        for r in &rows {
            assert_eq!(r.len(), header.len(), "row {r:?} against header {header:?}");
            for c in r {
                assert!(!c.contains(';'), "a list in a cell: {c}");
            }
        }
        Csv { header, rows }
    }

    fn column(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }

    /// The numbers of column `name` in the rows `keep` selects (empty cells skipped).
    fn numbers(&self, name: &str, keep: impl Fn(&[String]) -> bool) -> Vec<f64> {
        let i = self.column(name);
        self.rows
            .iter()
            .filter(|r| keep(r))
            .filter(|r| !r[i].is_empty())
            .map(|r| {
                r[i].parse::<f64>()
                    .unwrap_or_else(|_| panic!("{name}: not a number: {}", r[i]))
            })
            .collect()
    }
}

fn run(args: &[&str], format: &str) -> String {
    let mut a = args.to_vec();
    a.extend(["--format", format]);
    let (code, out, err) = spanfe(&a);
    assert_eq!(code, 0, "{args:?} --format {format}: {err}");
    out
}

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&run(args, "json")).expect("JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|x| x.as_f64().expect("a number"))
        .collect()
}

/// Every number of a table outside the scientific range prints as a plain decimal.
fn assert_plain_decimals(table: &str) {
    for token in table.split(|c: char| c.is_whitespace() || "(),;=±–".contains(c)) {
        let t = token.trim_start_matches('+');
        if let Ok(x) = t.parse::<f64>() {
            if t.contains(['e', 'E']) {
                assert!(
                    x.abs() < 1e-4 || x.abs() >= 1e7,
                    "{token} should be plain decimal in:\n{table}"
                );
            }
        }
    }
    assert!(!table.contains("0e0"), "a scientific zero in:\n{table}");
}

#[test]
fn modes_csv_spreads_lists_over_columns_equal_to_the_json() {
    let args = ["modes", "models/bench-final-robot.toml", "--count", "6"];
    let csv = Csv::parse(&run(&args, "csv"));
    let doc = json(&args);
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(csv.rows.len(), modes.len());
    assert_eq!(&csv.header[..2], ["n", "frequency_hz"]);
    let f = csv.numbers("frequency_hz", |_| true);
    for (i, m) in modes.iter().enumerate() {
        assert_eq!(f[i], m["frequency_hz"].as_f64().unwrap());
        // nodes, antinodes and loops: one column per item, the rest of the row empty
        for (key, col) in [
            ("nodes_m", "node"),
            ("antinodes_m", "antinode"),
            ("loop_lengths_m", "loop"),
        ] {
            let want = floats(&m[key]);
            for (k, w) in want.iter().enumerate() {
                let c = csv.column(&format!("{col}_{}_m", k + 1));
                assert_eq!(csv.rows[i][c].parse::<f64>().unwrap(), *w, "{key}[{k}]");
            }
            let next = format!("{col}_{}_m", want.len() + 1);
            if let Some(c) = csv.header.iter().position(|h| *h == next) {
                assert_eq!(csv.rows[i][c], "", "{next} of mode {}", i + 1);
            }
        }
        let amp = m["attachments"][0]["relative_amplitude"].as_f64().unwrap();
        let c = csv.column("robot_relative_amplitude");
        assert_eq!(csv.rows[i][c].parse::<f64>().unwrap(), amp);
    }
    let widest = modes
        .iter()
        .map(|m| m["loop_lengths_m"].as_array().unwrap().len())
        .max()
        .unwrap();
    assert!(csv.header.contains(&format!("loop_{widest}_m")));
    assert!(!csv.header.contains(&format!("loop_{}_m", widest + 1)));
    assert_plain_decimals(&run(&args, "table"));
}

#[test]
fn harmonic_and_sweep_csv_equal_their_json() {
    let args = [
        "harmonic",
        "models/bench-final-robot.toml",
        "--frequency",
        "32",
        "--stations",
        "11",
    ];
    let csv = Csv::parse(&run(&args, "csv"));
    let doc = json(&args);
    let station = |r: &[String]| r[0] == "station";
    for key in ["x_m", "amplitude_m", "phase_rad", "rms_acceleration_m_s2"] {
        assert_eq!(csv.numbers(key, station), floats(&doc[key]), "{key}");
    }
    let attachment = |r: &[String]| r[0] == "attachment";
    assert_eq!(
        csv.numbers("absorber_power_w", attachment)[0],
        doc["attachments"][0]["absorber_power_w"].as_f64().unwrap()
    );
    assert_plain_decimals(&run(&args, "table"));

    let args = [
        "sweep",
        "models/bench-final-robot.toml",
        "--from",
        "10",
        "--to",
        "12",
        "--step",
        "0.5",
        "--probe",
        "1.83",
    ];
    let csv = Csv::parse(&run(&args, "csv"));
    let doc = json(&args);
    assert_eq!(
        csv.numbers("frequency_hz", |_| true),
        floats(&doc["frequencies_hz"])
    );
    assert_eq!(
        csv.numbers("input_power_w", |_| true),
        floats(&doc["input_power_w"])
    );
    assert_eq!(
        csv.numbers("probe_1.83_amplitude_m", |_| true),
        floats(&doc["probes"][0]["amplitude_m"])
    );
    assert_eq!(
        csv.numbers("robot_absorber_power_w", |_| true),
        floats(&doc["attachments"][0]["absorber_power_w"])
    );
    assert_plain_decimals(&run(&args, "table"));
}

/// Half a second of the robot bench, two probes, every 50th step recorded.
const TRANSIENT: [&str; 10] = [
    "transient",
    "models/bench-final-robot.toml",
    "--duration",
    "0.5",
    "--probe",
    "1.83",
    "--probe",
    "3.66",
    "--every",
    "50",
];

#[test]
fn static_and_transient_csv_equal_their_json() {
    let args = [
        "static",
        "models/bench-final-gravity.toml",
        "--stations",
        "11",
    ];
    let csv = Csv::parse(&run(&args, "csv"));
    let doc = json(&args);
    let station = |r: &[String]| r[0] == "station";
    for key in ["x_m", "sag_m", "slope", "tension_n"] {
        assert_eq!(csv.numbers(key, station), floats(&doc[key]), "{key}");
    }
    assert_plain_decimals(&run(&args, "table"));

    let args = TRANSIENT;
    let csv = Csv::parse(&run(&args, "csv"));
    let doc = json(&args);
    assert_eq!(csv.numbers("t_s", |_| true), floats(&doc["time_s"]));
    assert_eq!(
        csv.numbers("w_1.83_m", |_| true),
        floats(&doc["probes"][0]["displacement_m"])
    );
    assert_eq!(
        csv.numbers("kinetic_j", |_| true),
        floats(&doc["energy"]["kinetic_j"])
    );
    assert_eq!(
        csv.numbers("robot_stroke_m", |_| true),
        floats(&doc["attachments"][0]["absorber_stroke_m"])
    );
    assert_plain_decimals(&run(&args, "table"));
}

#[test]
fn damper_and_aeolian_csv_equal_their_json() {
    let args = [
        "damper",
        "models/drake-300m-aeolian.toml",
        "--name",
        "z5-left",
        "--from",
        "5",
        "--to",
        "50",
        "--step",
        "15",
    ];
    let csv = Csv::parse(&run(&args, "csv"));
    let doc = json(&args);
    let rows = doc["rows"].as_array().unwrap();
    for key in ["frequency_hz", "z_re_n_s_m", "z_im_n_s_m"] {
        let want: Vec<f64> = rows.iter().map(|r| r[key].as_f64().unwrap()).collect();
        assert_eq!(csv.numbers(key, |_| true), want, "{key}");
    }

    let args = ["aeolian", "models/drake-300m-aeolian.toml"];
    let csv = Csv::parse(&run(&args, "csv"));
    let doc = json(&args);
    let bare = &doc["configurations"][0];
    let name = bare["name"].as_str().unwrap().to_string();
    let of_bare = |r: &[String]| r[0] == name;
    for key in [
        "wind_speed_m_s",
        "y_max_m",
        "wind_power_w",
        "stress_over_safe_border_5e8",
    ] {
        let want: Vec<f64> = bare["rows"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r[key].as_f64().unwrap())
            .collect();
        assert_eq!(csv.numbers(key, of_bare), want, "{key}");
    }
    assert_plain_decimals(&run(&args, "table"));
}

#[test]
fn csv_cells_with_commas_are_quoted_and_read_back() {
    assert_eq!(
        cells(r#"a,"b, c","say ""hi""",,"#),
        ["a", "b, c", "say \"hi\"", "", ""]
    );
}

/// `x` as a table prints it at `digits` significant digits.
fn sig(x: f64, digits: usize) -> String {
    spanfe::report::fmt_sig(x, digits)
}

/// The number at `key` of a JSON object (panics with the key when it is not one).
fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key}: not a number in {v}"))
}

/// The CSV, the table and the JSON of one command.
fn three_formats(args: &[&str]) -> (Csv, String, Value) {
    (
        Csv::parse(&run(args, "csv")),
        run(args, "table"),
        json(args),
    )
}

/// The line of `table` that starts (after blanks) with `start`.
fn line_starting<'a>(table: &'a str, start: &str) -> &'a str {
    table
        .lines()
        .find(|l| l.trim_start().starts_with(start))
        .unwrap_or_else(|| panic!("no line starting with {start:?} in:\n{table}"))
}

#[test]
fn fit_table_csv_and_json_carry_the_same_numbers() {
    let args = [
        "fit",
        "models/bench-final.toml",
        "--measured",
        "validation/table-2.5-fitted/measured.toml",
    ];
    let (csv, table, doc) = three_formats(&args);
    let parameters = doc["parameters"].as_array().unwrap();
    let modes = doc["modes"].as_array().unwrap();
    assert_eq!(csv.rows.len(), parameters.len() + modes.len());
    // CSV: one row per parameter, then one per mode, every cell the JSON's number
    let cell = |row: &[String], col: &str| -> Option<f64> {
        let c = &row[csv.column(col)];
        (!c.is_empty()).then(|| c.parse().unwrap_or_else(|_| panic!("{col}: {c}")))
    };
    for (row, p) in csv.rows.iter().zip(parameters) {
        assert_eq!(row[0], p["name"].as_str().unwrap());
        assert_eq!(cell(row, "model"), Some(num(p, "model")));
        assert_eq!(cell(row, "fitted"), Some(num(p, "value")));
        assert_eq!(cell(row, "sigma"), p["sigma"].as_f64());
    }
    for (row, m) in csv.rows[parameters.len()..].iter().zip(modes) {
        assert_eq!(row[0], "mode");
        assert_eq!(cell(row, "n"), Some(num(m, "n")));
        for (col, key) in [
            ("measured", "measured_hz"),
            ("model", "model_hz"),
            ("model_difference", "model_difference"),
            ("fitted", "fitted_hz"),
            ("fitted_difference", "fitted_difference"),
        ] {
            assert_eq!(cell(row, col), Some(num(m, key)), "mode {}: {col}", m["n"]);
        }
    }
    // table: each parameter's model, linear estimate, fitted value and 1σ, rounded
    for p in parameters {
        let label = format!(
            "{} [{}]",
            p["name"].as_str().unwrap(),
            p["unit"].as_str().unwrap()
        );
        let line = line_starting(&table, &label);
        let words: Vec<&str> = line[label.len()..].split_whitespace().collect();
        assert_eq!(words[0], sig(num(p, "model"), 7), "{line}");
        assert_eq!(words[1], sig(num(p, "linear_estimate"), 7), "{line}");
        assert_eq!(words[2], sig(num(p, "value"), 7), "{line}");
        assert_eq!(words[3], sig(num(p, "sigma"), 3), "{line}");
    }
    let r = num(&doc, "correlation");
    assert!(table.contains(&format!("correlation of the T and EI estimates: {r:+.3}\n")));
    let ei = parameters
        .iter()
        .find(|p| p["name"] == "flexural_rigidity")
        .unwrap();
    assert!(
        table.contains(&format!("fitted EI = {}\n", sig(num(ei, "value"), 4))),
        "{table}"
    );
    // table: each mode's frequencies and differences (in %), rounded
    for m in modes {
        let n = m["n"].as_u64().unwrap().to_string();
        let line = table
            .lines()
            .find(|l| l.split_whitespace().next() == Some(n.as_str()) && l.ends_with('%'))
            .unwrap_or_else(|| panic!("no row for mode {n} in:\n{table}"));
        let pct = |x: f64| format!("{:+.2}%", 100.0 * x);
        let want = [
            n.clone(),
            format!("{:.4}", num(m, "measured_hz")),
            format!("{:.5}", num(m, "model_hz")),
            pct(num(m, "model_difference")),
            format!("{:.5}", num(m, "fitted_hz")),
            pct(num(m, "fitted_difference")),
        ];
        assert_eq!(line.split_whitespace().collect::<Vec<_>>(), want);
    }
    assert!(table.contains(&format!(
        "model {:.2} %, fitted {:.2} %",
        100.0 * num(&doc, "rms_relative_difference_model"),
        100.0 * num(&doc, "rms_relative_difference_fitted")
    )));
    assert!(table.contains(&format!(
        "{} iteration(s), {} FE solve(s)",
        doc["iterations"], doc["fe_solves"]
    )));
}

#[test]
fn transient_table_csv_and_json_carry_the_same_numbers() {
    let (csv, table, doc) = three_formats(&TRANSIENT);
    // CSV: every column is one JSON history, cell for cell
    let mut want: Vec<(String, Vec<f64>)> = vec![("t_s".into(), floats(&doc["time_s"]))];
    for p in doc["probes"].as_array().unwrap() {
        let x = num(p, "position_m");
        for (col, key) in [
            (format!("w_{x}_m"), "displacement_m"),
            (format!("v_{x}_m_s"), "velocity_m_s"),
            (format!("a_{x}_m_s2"), "acceleration_m_s2"),
        ] {
            want.push((col, floats(&p[key])));
        }
    }
    for d in doc["attachments"].as_array().unwrap() {
        let name = d["name"].as_str().unwrap();
        assert_eq!(d["moving"], false);
        want.push((format!("{name}_w_m"), floats(&d["conductor_m"])));
        want.push((format!("{name}_stroke_m"), floats(&d["absorber_stroke_m"])));
    }
    for key in [
        "kinetic_j",
        "strain_j",
        "input_work_j",
        "dissipated_j",
        "residual_j",
    ] {
        want.push((key.into(), floats(&doc["energy"][key])));
    }
    let columns: Vec<&str> = want.iter().map(|(c, _)| c.as_str()).collect();
    assert_eq!(csv.header, columns);
    for (col, values) in &want {
        assert_eq!(&csv.numbers(col, |_| true), values, "{col}");
    }
    // table: the header lines' step and energy balance
    assert!(table.contains(&format!(
        "dt = {} s, {} steps,",
        sig(num(&doc, "dt_s"), 7),
        doc["steps"]
    )));
    let e = &doc["energy"]["final"];
    let t = floats(&doc["time_s"]);
    assert!(
        table.contains(&format!(
            "energy at {:.4} s: input {} J = dissipated {} J + stored {} J + residual {} J",
            t[t.len() - 1],
            sig(num(e, "input_work_j"), 7),
            sig(num(e, "dissipated_j"), 7),
            sig(num(e, "stored_j"), 7),
            sig(num(e, "residual_j"), 4)
        )),
        "{table}"
    );
    // table: probes and the profile, rms and fundamental rounded, phase in degrees
    let row = |x: f64, rms: f64, amplitude: f64, phase: f64| {
        vec![
            format!("{x:.4}"),
            sig(rms, 7),
            sig(amplitude, 7),
            format!("{:.2}", phase.to_degrees()),
        ]
    };
    let mut rows = Vec::new();
    for p in doc["probes"].as_array().unwrap() {
        rows.push(row(
            num(p, "position_m"),
            num(p, "rms_displacement_m"),
            num(p, "amplitude_m"),
            num(p, "phase_rad"),
        ));
    }
    let pr = &doc["rms_profile"];
    let (x, rms) = (floats(&pr["x_m"]), floats(&pr["rms_m"]));
    let (amplitude, phase) = (floats(&pr["amplitude_m"]), floats(&pr["phase_rad"]));
    for i in 0..x.len() {
        rows.push(row(x[i], rms[i], amplitude[i], phase[i]));
    }
    let printed: Vec<Vec<String>> = table
        .lines()
        .map(|l| l.split_whitespace().map(String::from).collect::<Vec<_>>())
        .filter(|w| w.len() == 4 && w.iter().all(|s| s.parse::<f64>().is_ok()))
        .collect();
    assert_eq!(printed, rows);
    // table: the device's place and stroke
    let d = &doc["attachments"][0];
    let line = line_starting(&table, d["name"].as_str().unwrap());
    let x0 = num(d, "position_m");
    let want = [
        "robot".to_string(),
        "no".to_string(),
        format!("{x0:.4}"),
        format!("{x0:.4}"),
        sig(num(d, "rms_stroke_m"), 7),
        sig(num(d, "peak_stroke_m"), 7),
    ];
    assert_eq!(line.split_whitespace().collect::<Vec<_>>(), want);
}

#[test]
fn validate_table_csv_and_json_carry_the_same_numbers() {
    let args = ["validate", "table-2.5"];
    let (csv, table, doc) = three_formats(&args);
    let comparisons = doc["comparisons"].as_array().unwrap();
    assert!(!comparisons.is_empty());
    assert_eq!(csv.rows.len(), comparisons.len());
    // the table's rows: case, quantity and reference (which hold spaces) left-aligned,
    // then engine, reference value, difference, tolerance and verdict
    let printed: Vec<&str> = table
        .lines()
        .filter(|l| l.starts_with("table-2.5 "))
        .collect();
    assert_eq!(printed.len(), comparisons.len());
    for ((row, c), line) in csv.rows.iter().zip(comparisons).zip(printed) {
        let text = |k: &str| c[k].as_str().unwrap().to_string();
        let tolerance = c["tolerance"].as_f64();
        // CSV: the same text and the same numbers to the bit
        assert_eq!(
            row[..3],
            [text("case"), text("quantity"), text("reference")]
        );
        let cell = |i: usize| row[i].parse::<f64>().unwrap();
        assert_eq!(
            [cell(3), cell(4), cell(5)],
            [
                num(c, "engine"),
                num(c, "reference_value"),
                num(c, "difference")
            ]
        );
        assert_eq!((!row[6].is_empty()).then(|| cell(6)), tolerance);
        assert_eq!(row[7], text("verdict"));
        // table: the same rounded
        let difference = num(c, "difference");
        let want = [
            format!("{:.6}", num(c, "engine")),
            format!("{:.6}", num(c, "reference_value")),
            format!(
                "{}{}",
                if difference > 0.0 { "+" } else { "" },
                sig(difference, 3)
            ),
            tolerance.map_or("–".to_string(), |t| sig(t, 1)),
            text("verdict"),
        ];
        let words: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(words[words.len() - 5..], want, "{line}");
        let head = format!(
            "{} {} {}",
            text("case"),
            text("quantity"),
            text("reference")
        );
        assert_eq!(words[..words.len() - 5].join(" "), head);
    }
    let asserted = comparisons
        .iter()
        .filter(|c| c["verdict"] != "reported")
        .count();
    assert!(table.ends_with(&format!(
        "\n1 case(s), {asserted} asserted comparison(s), {} failed\n",
        doc["failed"]
    )));
    // side by side: the engine's column holds each quantity's engine value, rounded
    let (code, side, err) = spanfe(&["validate", "table-2.5", "--side-by-side"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<Vec<&str>> = side
        .lines()
        .map(|l| l.trim_matches('|').split('|').map(str::trim).collect())
        .collect();
    let column = lines[0]
        .iter()
        .position(|h| *h == "engine: table-2.5")
        .unwrap();
    for l in &lines[2..] {
        let c = comparisons.iter().find(|c| c["quantity"] == l[0]).unwrap();
        assert_eq!(l[column], format!("{:.4}", num(c, "engine")), "{}", l[0]);
    }
    assert_eq!(lines.len() - 2, 5, "five quantities f1…f5:\n{side}");
}
