//! `spanfe harmonic` and `spanfe sweep` as a user meets them: the contract's JSON keys,
//! the frequency override, sweeps against single solves, and every bad input exiting 2.

mod common;
use common::spanfe;

use serde_json::Value;

fn temp_model(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("spanfe-harmonic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

const SPAN: &str = "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
    diameter = 0.0144\nyoungs_modulus = 71e9\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n";

const DEVICES: &str = "[[attachments]]\nname = \"robot\"\nposition = 1.3725\nmass = 0.404\n\
    absorber = { mass = 0.281, stiffness = 1000.0, damping = 0.5 }\n\
    [[attachments]]\nname = \"weight\"\nposition = 5.0\nmass = 0.2\n\
    [damping]\nmodal_ratio = 0.001\n";

fn loaded(frequency: f64) -> String {
    format!(
        "{SPAN}{DEVICES}[[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = {frequency}\n"
    )
}

fn json(args: &[&str]) -> Value {
    let (code, out, err) = spanfe(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn harmonic_json_follows_the_contract() {
    let m = temp_model("contract.toml", &loaded(32.0));
    let v = json(&[
        "harmonic",
        &m,
        "--frequency",
        "32",
        "--stations",
        "9",
        "--format",
        "json",
    ]);
    assert_eq!(v["frequency_hz"], 32.0);
    let x = floats(&v["x_m"]);
    let amp = floats(&v["amplitude_m"]);
    let phase = floats(&v["phase_rad"]);
    assert_eq!((x.len(), amp.len(), phase.len()), (9, 9, 9));
    assert_eq!((x[0], x[8]), (0.0, 7.32));
    assert!((x[4] - 3.66).abs() < 1e-12);
    assert_eq!((amp[0], amp[8]), (0.0, 0.0), "the supports hold");
    assert!(amp[1..8].iter().all(|a| *a > 0.0));
    let att = v["attachments"].as_array().unwrap();
    assert_eq!(att.len(), 2);
    assert_eq!(att[0]["name"], "robot");
    assert_eq!(att[0]["position_m"], 1.3725);
    for key in ["amplitude_m", "absorber_amplitude_m", "absorber_power_w"] {
        assert!(att[0][key].as_f64().unwrap() > 0.0, "{key}");
    }
    assert!(
        att[1].get("absorber_amplitude_m").is_none(),
        "no absorber, no key"
    );
    assert_eq!(att[1]["absorber_power_w"], 0.0);
    // RMS values and the energy balance
    let rms = floats(&v["rms_displacement_m"]);
    let acc = floats(&v["rms_acceleration_m_s2"]);
    let w = 2.0 * std::f64::consts::PI * 32.0;
    assert!((rms[3] * 2f64.sqrt() / amp[3] - 1.0).abs() < 1e-12);
    assert!((acc[3] / (w * w * rms[3]) - 1.0).abs() < 1e-12);
    let pin = v["input_power_w"].as_f64().unwrap();
    let pout =
        v["conductor_power_w"].as_f64().unwrap() + att[0]["absorber_power_w"].as_f64().unwrap();
    assert!((pin / pout - 1.0).abs() < 1e-9, "{pin} in, {pout} out");
    assert!(v["damping"]["description"]
        .as_str()
        .unwrap()
        .contains("0.001"));
    assert!(v["mesh"]["dofs"].as_u64().unwrap() > 0);
}

#[test]
fn the_frequency_option_replaces_the_forces_own_frequency() {
    let at_20 = temp_model("f20.toml", &loaded(20.0));
    let at_32 = temp_model("f32.toml", &loaded(32.0));
    let a = json(&["harmonic", &at_20, "--frequency", "32", "--format", "json"]);
    let b = json(&["harmonic", &at_32, "--format", "json"]);
    assert_eq!(a["frequency_hz"], 32.0);
    assert_eq!(a["amplitude_m"], b["amplitude_m"]);
    assert_eq!(a["attachments"], b["attachments"]);
    let c = json(&["harmonic", &at_20, "--format", "json"]);
    assert_eq!(c["frequency_hz"], 20.0);
    assert_ne!(c["amplitude_m"], b["amplitude_m"]);
}

#[test]
fn undamped_conductor_is_said_so() {
    let m = temp_model(
        "undamped.toml",
        &format!("{SPAN}[[forces]]\nposition = 2.0\namplitude = 1.0\nfrequency = 5.0\n"),
    );
    let v = json(&["harmonic", &m, "--format", "json"]);
    assert_eq!(v["damping"]["given"], false);
    assert!(v["damping"]["description"]
        .as_str()
        .unwrap()
        .contains("undamped"));
    assert_eq!(v["input_power_w"], 0.0);
    let (code, out, _) = spanfe(&["harmonic", &m]);
    assert_eq!(code, 0);
    assert!(out.contains("undamped"));
}

#[test]
fn sweep_matches_single_harmonic_solves_at_several_probes() {
    let m = temp_model("sweep.toml", &loaded(32.0));
    let v = json(&[
        "sweep",
        &m,
        "--from",
        "20",
        "--to",
        "40",
        "--step",
        "0.5",
        "--probe",
        "1.0",
        "--probe=3.66",
        "--format",
        "json",
    ]);
    let f = floats(&v["frequencies_hz"]);
    assert_eq!(f.len(), 41);
    assert_eq!((f[0], f[40]), (20.0, 40.0));
    let probes = v["probes"].as_array().unwrap();
    assert_eq!(probes.len(), 2);
    assert_eq!(probes[1]["position_m"], 3.66);
    let sweep_amp = floats(&probes[1]["amplitude_m"]);
    let robot = &v["attachments"].as_array().unwrap()[0];
    let robot_power = floats(&robot["absorber_power_w"]);
    // a single solve at 32 Hz on its own (coarser) mesh agrees to the mesh accuracy
    let h = json(&[
        "harmonic",
        &m,
        "--frequency",
        "32",
        "--stations",
        "3",
        "--format",
        "json",
    ]);
    let single = floats(&h["amplitude_m"])[1];
    let rel = (sweep_amp[24] / single - 1.0).abs();
    assert!(rel < 1e-5, "{} vs {single}: {rel:.1e}", sweep_amp[24]);
    let p = h["attachments"][0]["absorber_power_w"].as_f64().unwrap();
    assert!((robot_power[24] / p - 1.0).abs() < 1e-4);
    // CSV: a header and one row per frequency; default probe is the force position
    let (code, out, _) = spanfe(&[
        "sweep", &m, "--from", "20", "--to", "40", "--step", "0.5", "--format", "csv",
    ]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 42);
    assert!(lines[0].starts_with("frequency_hz,probe_3.66_amplitude_m,probe_3.66_phase_rad"));
    assert!(lines[0].contains("robot_absorber_power_w") && lines[0].ends_with("input_power_w"));
}

#[test]
fn harmonic_csv_and_table() {
    let m = temp_model("csv.toml", &loaded(32.0));
    let (code, out, _) = spanfe(&["harmonic", &m, "--stations", "11", "--format", "csv"]);
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 1 + 11 + 2);
    assert!(lines[12].starts_with("attachment,robot,1.3725"));
    assert_eq!(lines[12].split(',').count(), lines[0].split(',').count());
    let (code, out, _) = spanfe(&["harmonic", &m]);
    assert_eq!(code, 0);
    assert!(out.contains("steady state at 32 Hz") && out.contains("robot"));
}

#[test]
fn bad_inputs_exit_2_with_one_line_naming_the_key() {
    let bare = temp_model("noforces.toml", SPAN);
    let m = temp_model("bad.toml", &loaded(32.0));
    let cases: &[(&[&str], &str)] = &[
        (&["harmonic", &bare, "--frequency", "30"], "forces"),
        (
            &["sweep", &bare, "--from", "1", "--to", "2", "--step", "1"],
            "forces",
        ),
        (&["harmonic", &m, "--frequency", "0"], "--frequency"),
        (&["harmonic", &m, "--frequency", "-3"], "--frequency"),
        (&["harmonic", &m, "--frequency", "abc"], "--frequency"),
        (
            &["harmonic", &m, "--frequency", "30", "--frequency", "31"],
            "--frequency",
        ),
        (&["harmonic", &m, "--stations", "1"], "--stations"),
        (
            &["sweep", &m, "--from", "10", "--to", "5", "--step", "1"],
            "--to",
        ),
        (
            &["sweep", &m, "--from", "10", "--to", "10", "--step", "1"],
            "--to",
        ),
        (
            &["sweep", &m, "--from", "1", "--to", "10", "--step", "0"],
            "--step",
        ),
        (
            &["sweep", &m, "--from", "1", "--to", "2e6", "--step", "1"],
            "--step",
        ),
        (&["sweep", &m, "--from", "1", "--to", "10"], "--step"),
        (
            &[
                "sweep", &m, "--from", "1", "--to", "10", "--step", "1", "--probe", "8",
            ],
            "--probe",
        ),
        (
            &[
                "sweep", &m, "--from", "1", "--to", "10", "--step", "1", "--step", "2",
            ],
            "--step",
        ),
    ];
    for (args, key) in cases {
        let (code, out, err) = spanfe(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty());
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(key), "{args:?}: {err}");
    }
}

#[test]
fn with_gravity_the_response_is_about_the_sagged_state() {
    // the sagged bench's first in-plane mode (Irvine: raised to ≈ 4.67 Hz) is where a
    // force now resonates, not at the taut 3.47 Hz; and power still balances
    let dir = std::env::temp_dir().join(format!("spanfe-grav-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("grav.toml");
    let text = std::fs::read_to_string("models/bench-final-gravity.toml").unwrap()
        + "\n[damping]\nmodal_ratio = 0.01\n[[forces]]\nposition = 3.0\namplitude = 1.0\nfrequency = 4.0\n";
    std::fs::write(&model, text).unwrap();
    let m = model.to_str().unwrap();
    let (code, out, err) = spanfe(&["modes", m, "--count", "1", "--format", "json"]);
    assert_eq!(code, 0, "{err}");
    let f1 = serde_json::from_str::<Value>(&out).unwrap()["modes"][0]["frequency_hz"]
        .as_f64()
        .unwrap();
    assert!(f1 > 4.5 && f1 < 4.8, "{f1}");
    let (code, out, _) = spanfe(&[
        "harmonic",
        m,
        "--frequency",
        &format!("{f1}"),
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    let h: Value = serde_json::from_str(&out).unwrap();
    let (pin, pout) = (
        h["input_power_w"].as_f64().unwrap(),
        h["dissipated_power_w"].as_f64().unwrap(),
    );
    assert!((pin / pout - 1.0).abs() < 1e-8, "{pin} vs {pout}");
    // at resonance the response is far above its level 0.5 Hz away
    let (_, off, _) = spanfe(&[
        "harmonic",
        m,
        "--frequency",
        &format!("{}", f1 - 0.5),
        "--format",
        "json",
    ]);
    let peak = |v: &Value| {
        v["amplitude_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .fold(0.0, f64::max)
    };
    let off: Value = serde_json::from_str(&off).unwrap();
    assert!(
        peak(&h) > 5.0 * peak(&off),
        "{} vs {}",
        peak(&h),
        peak(&off)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn with_gravity_transient_steady_state_equals_the_harmonic_solve() {
    let dir = std::env::temp_dir().join(format!("spanfe-gravt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let model = dir.join("gravt.toml");
    let text = std::fs::read_to_string("models/bench-final-gravity.toml").unwrap()
        + "\n[damping]\nmodal_ratio = 0.02\n[[forces]]\nposition = 3.0\namplitude = 1.0\nfrequency = 4.6704\n";
    std::fs::write(&model, text).unwrap();
    let m = model.to_str().unwrap();
    let (code, out, err) = spanfe(&[
        "transient",
        m,
        "--duration",
        "40",
        "--probe",
        "3.0",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let t: Value = serde_json::from_str(&out).unwrap();
    let at = t["probes"][0]["amplitude_m"].as_f64().unwrap();
    assert!(t["energy"]["final"]["residual_j"].as_f64().unwrap().abs() < 1e-9);
    let (code, out, _) = spanfe(&[
        "harmonic",
        m,
        "--frequency",
        "4.6704",
        "--stations",
        "2441",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    let h: Value = serde_json::from_str(&out).unwrap();
    let xs = h["x_m"].as_array().unwrap();
    let i = xs
        .iter()
        .position(|x| (x.as_f64().unwrap() - 3.0).abs() < 1e-9)
        .unwrap();
    let ah = h["amplitude_m"][i].as_f64().unwrap();
    assert!(
        (at / ah - 1.0).abs() < 5e-3,
        "transient {at} vs harmonic {ah}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The clamped shaker of `studies/bench-final-clamped-shaker.toml` (a 10 t mass driven by
/// m_s ω² a) imposes the amplitude a = 0.1 mm on midspan at 16 Hz, with or without the
/// Figure 2.20 mass at an antinode or a node.
#[test]
fn the_large_mass_shaker_imposes_its_amplitude() {
    let text = std::fs::read_to_string("studies/bench-final-clamped-shaker.toml").unwrap();
    for extra in [
        "",
        "[[attachments]]\nname = \"m\"\nposition = 0.915\nmass = 0.383\n",
        "[[attachments]]\nname = \"m\"\nposition = 1.83\nmass = 0.383\n",
    ] {
        let path = temp_model("clamped.toml", &format!("{text}\n{extra}"));
        let out = json(&["harmonic", &path, "--format", "json"]);
        let x = floats(&out["x_m"]);
        let a = floats(&out["amplitude_m"]);
        let mid = x.iter().position(|&x| (x - 3.66).abs() < 1e-9).unwrap();
        assert!((a[mid] / 1e-4 - 1.0).abs() < 1e-3, "{extra}: {}", a[mid]);
    }
}
