//! Unit-slip warnings: implausible inputs warn on stderr (exit code unchanged); duplicate
//! attachment names are an input error (exit 2).

mod common;
use common::spanfe;

use spanfe::model::Model;
use spanfe::warnings::unit_slips;

fn drake_with(key: &str, value: &str) -> String {
    let text = std::fs::read_to_string("models/drake-300m.toml").unwrap();
    let mut done = false;
    let out: Vec<String> = text
        .lines()
        .map(|l| {
            let t = l.trim_start();
            if !done && t.starts_with(key) && t[key.len()..].trim_start().starts_with('=') {
                done = true;
                format!("{key} = {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(done, "no {key} in the Drake model");
    out.join("\n") + "\n"
}

fn write(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("spanfe-warn-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

fn keys(text: &str) -> Vec<String> {
    let m = Model::from_toml_str(text, "m.toml").unwrap();
    unit_slips(&m).into_iter().map(|w| w.key).collect()
}

#[test]
fn the_shipped_models_do_not_warn() {
    for e in std::fs::read_dir("models").unwrap() {
        let p = e.unwrap().path();
        let m = Model::from_file(&p).unwrap();
        assert_eq!(unit_slips(&m), vec![], "{}", p.display());
    }
}

#[test]
fn a_diameter_in_millimetres_warns_and_still_runs() {
    let p = write("drake-mm.toml", &drake_with("diameter", "27.76"));
    let (code, out, err) = spanfe(&["modes", &p, "--count", "2"]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.is_empty());
    let lines: Vec<&str> = err.lines().collect();
    let d = lines
        .iter()
        .find(|l| l.contains(": conductor.diameter: warning: "))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        d.starts_with(&p) && d.contains("27.76 m") && d.contains("millimetres"),
        "{d}"
    );
    // the mass per length over that circle is no metal's density either
    assert!(err.contains("conductor.mass_per_length: warning"), "{err}");
}

#[test]
fn a_tension_in_kilonewtons_warns_and_still_runs() {
    let p = write("drake-kn.toml", &drake_with("tension", "25"));
    let (code, _, err) = spanfe(&["modes", &p, "--count", "2"]);
    assert_eq!(code, 0, "{err}");
    let t = err
        .lines()
        .find(|l| l.contains(": conductor.tension: warning: "))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(t.contains("25 N") && t.contains("kilonewtons"), "{t}");
    // the weight quoted is that of 10 m of Drake: 1.628 kg/m × 9.81 m/s² × 10 m
    assert!(t.contains("159.7 N"), "{t}");
}

#[test]
fn each_check_fires_on_its_own_slip_and_only_there() {
    let base = |c: &str| {
        format!(
            "[conductor]\nlength = 300.0\nmass_per_length = 1.628\n{c}\n\
             [supports]\nleft = \"clamped\"\nright = \"clamped\"\n"
        )
    };
    let ok = base("tension = 28000.0\ndiameter = 0.02814\nflexural_rigidity = 1500.0");
    assert_eq!(keys(&ok), Vec::<String>::new());
    // sag m g L / 8T = 1.628 × 9.81 × 300 / (8 × 400) = 1.50 > 0.1; above 10 m of weight
    let sag = base("tension = 400.0\nflexural_rigidity = 1500.0");
    assert_eq!(keys(&sag), vec!["conductor.tension"]);
    // 1.628 × 9.81 × 50 km = 799 kN: 1e6 N is the weight of 62.6 km
    let strong = base("tension = 1e6\nflexural_rigidity = 1500.0");
    assert_eq!(keys(&strong), vec!["conductor.tension"]);
    // 28 kN on a 2.8 mm circle: 4.5 GPa (the density is off too)
    let thin = base("tension = 28000.0\ndiameter = 0.002814\nflexural_rigidity = 1500.0");
    assert_eq!(
        keys(&thin),
        vec!["conductor.mass_per_length", "conductor.tension"]
    );
    // E in GPa: EI = 71 π D⁴/64 is tiny but the modulus is the slip
    let gpa = base("tension = 28000.0\ndiameter = 0.02814\nyoungs_modulus = 71.0");
    assert_eq!(keys(&gpa), vec!["conductor.youngs_modulus"]);
    // √(EI/T) = √(3e9 / 28e3) = 327 m > 300 m
    let stiff = base("tension = 28000.0\nflexural_rigidity = 3e9");
    assert_eq!(keys(&stiff), vec!["conductor.flexural_rigidity"]);
    // and just inside: √(2.5e9 / 28e3) = 299 m
    let near = base("tension = 28000.0\nflexural_rigidity = 2.5e9");
    assert_eq!(keys(&near), Vec::<String>::new());
}

#[test]
fn duplicate_attachment_names_are_an_input_error() {
    let text = std::fs::read_to_string("models/bench-final-robot.toml").unwrap()
        + "\n[[attachments]]\nname = \"robot\"\nposition = 5.0\nmass = 0.1\n";
    let p = write("two-robots.toml", &text);
    let (code, out, err) = spanfe(&["modes", &p]);
    assert_eq!(code, 2, "{err}");
    assert!(out.is_empty());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("attachments[2].name")
            && err.contains("attachments[1]")
            && err.contains("\"robot\""),
        "{err}"
    );
    // unnamed devices get distinct default names and are fine
    let text = std::fs::read_to_string("models/bench-final.toml").unwrap()
        + "\n[[attachments]]\nposition = 2.0\nmass = 0.1\n[[attachments]]\nposition = 5.0\nmass = 0.1\n";
    let p = write("two-masses.toml", &text);
    let (code, _, err) = spanfe(&["modes", &p, "--count", "2"]);
    assert_eq!(code, 0, "{err}");
}
