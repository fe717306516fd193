//! One discretisation for every command: on a `[gravity]` model a study row, a track
//! reading of the robot and `harmonic` answer with the same sagged response.
//!
//! The final bench with `[gravity] g = 9.81`, modal damping 0.001 and 1 N at midspan,
//! driven at 3.6 Hz (below the sagged first mode, 4.67 Hz, and above the taut one,
//! 3.47 Hz, so a taut answer is far off), with 0.1 kg at 1.83 m.

use serde_json::Value;
use spanfe::model::Model;
use spanfe::study::{self, Study};
use spanfe::tracking::{Drive, Rig};
use std::path::{Path, PathBuf};
use std::process::Command;

const F_HZ: f64 = 3.6;
const DEVICE_M: f64 = 1.83;
const DEVICE_KG: f64 = 0.1;

fn bench(extra: &str) -> String {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("models/bench-final.toml"),
    )
    .unwrap();
    format!(
        "{base}\n[gravity]\ng = 9.81\n[damping]\nmodal_ratio = 0.001\n\
         [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = {F_HZ}\n{extra}"
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("spanfe-gravity-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn harmonic_json(path: &Path) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args([
            "harmonic",
            path.to_str().unwrap(),
            "--frequency",
            &F_HZ.to_string(),
        ])
        .args(["--stations", &study::RESPONSE_STATIONS.to_string()])
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Largest RMS displacement along the span (m) of a harmonic answer.
fn max_rms(h: &Value) -> f64 {
    h["amplitude_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_f64().unwrap() / std::f64::consts::SQRT_2)
        .fold(0.0, f64::max)
}

struct Answers {
    /// Study row with the device: (rms_device_m, rms_max_m, bare_rms_max_m).
    study: (f64, f64, f64),
    /// RMS displacement under the robot from its accelerometer's true reading (m).
    track: f64,
    /// `harmonic` with the device: (RMS under it, largest RMS along the span) (m).
    harmonic: (f64, f64),
    /// `harmonic` on the bare span: largest RMS along it (m).
    harmonic_bare: f64,
}

fn answers(name: &str, mesh: &str) -> Answers {
    let dir = scratch(name);
    let bare = dir.join("bare.toml");
    std::fs::write(&bare, bench(mesh)).unwrap();
    let device = format!(
        "{mesh}\n[[attachments]]\nname = \"robot\"\nposition = {DEVICE_M}\nmass = {DEVICE_KG}\n"
    );
    let with = dir.join("with.toml");
    std::fs::write(&with, bench(&device)).unwrap();

    let text = format!(
        "model = \"bare.toml\"\n[device]\nname = \"robot\"\nposition = {DEVICE_M}\nmass = 0.0\n\
         [[axis]]\nkey = \"mass\"\nvalues = [0.0, {DEVICE_KG}]\n\
         [output]\nmodes = [1]\nfrequency = {F_HZ}\n"
    );
    let s = Study::from_toml_str(&text, "study.toml", &dir).unwrap();
    let refs = study::references(&s, &[1]).unwrap();
    let rows = study::run(&s, &refs, &[1]).unwrap();
    // the study's JSON carries 10 significant digits: 5e-10 relative at most
    let doc = study::json(&s, &rows);
    let row = &doc["rows"][0];
    let cell = |k: &str| row[k].as_f64().unwrap_or_else(|| panic!("{k}: {row}"));
    assert_eq!(row["mass_kg"].as_f64(), Some(DEVICE_KG));

    let model = Model::from_file(&with).unwrap();
    let rig = Rig::new(&model, 0, F_HZ, &Drive::default()).unwrap();
    let omega = 2.0 * std::f64::consts::PI * F_HZ;
    let track = rig.robot_rms_acceleration(DEVICE_M).unwrap() / (omega * omega);

    let h = harmonic_json(&with);
    let under = h["attachments"][0]["amplitude_m"].as_f64().unwrap() / std::f64::consts::SQRT_2;
    let harmonic_bare = max_rms(&harmonic_json(&bare));
    let _ = std::fs::remove_dir_all(&dir);
    Answers {
        study: (
            cell("rms_device_m"),
            cell("rms_max_m"),
            cell("bare_rms_max_m"),
        ),
        track,
        harmonic: (under, max_rms(&h)),
        harmonic_bare,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

#[test]
fn study_track_and_harmonic_agree_on_a_gravity_model_on_the_same_mesh() {
    let a = answers("fixed", "[mesh]\nelements = 240\n");
    let (dev, max, bare) = a.study;
    assert!(rel(dev, a.harmonic.0) < 1e-9, "{dev} vs {}", a.harmonic.0);
    assert!(
        rel(a.track, a.harmonic.0) < 1e-9,
        "{} vs {}",
        a.track,
        a.harmonic.0
    );
    assert!(rel(max, a.harmonic.1) < 1e-9, "{max} vs {}", a.harmonic.1);
    assert!(
        rel(bare, a.harmonic_bare) < 1e-9,
        "{bare} vs {}",
        a.harmonic_bare
    );
    // the sagged answer, not the taut one (0.0147 m at midspan for the bare span)
    assert!((bare - 0.001806).abs() < 5e-6, "{bare}");
}

#[test]
fn study_and_track_agree_with_harmonic_to_the_mesh_tolerance_on_automatic_meshes() {
    let a = answers("auto", "");
    let (dev, max, bare) = a.study;
    // study and harmonic choose the same automatic mesh for the same model
    assert!(rel(dev, a.harmonic.0) < 1e-9, "{dev} vs {}", a.harmonic.0);
    assert!(rel(max, a.harmonic.1) < 1e-9, "{max} vs {}", a.harmonic.1);
    assert!(
        rel(bare, a.harmonic_bare) < 1e-9,
        "{bare} vs {}",
        a.harmonic_bare
    );
    // the rig keeps the element count for every robot position, without the grading
    // near the device: the difference is discretisation error
    assert!(
        rel(a.track, a.harmonic.0) < 1e-5,
        "{} vs {}",
        a.track,
        a.harmonic.0
    );
}
