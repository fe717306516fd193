//! Every command's three formats come from one document: the CSV reads back cell by cell
//! (one value per cell, no `;` lists) to the JSON's numbers bit for bit, and tables print
//! plain decimals.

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

    let args = [
        "transient",
        "models/bench-final-robot.toml",
        "--duration",
        "0.5",
        "--probe",
        "1.83",
        "--every",
        "50",
    ];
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
