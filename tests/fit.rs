//! Model updating (`spanfe fit`): the fit recovers parameters from frequencies the engine
//! itself computed, respects bounds, reports sensible uncertainties, writes a model that
//! reads back, and rejects bad measured files with one-line errors.

mod common;
use common::spanfe;

use common::{model, rel};
use spanfe::fit::{self, Measured, Options, Parameter};
use spanfe::modal::{Request, Settings};
use spanfe::modal_table;
use spanfe::model::Model;

/// A bench-sized span (7.32 m, 0.3493 kg/m) with the given ends, T, EI and extra lines.
fn bench_like(left: &str, right: &str, t: f64, ei: f64, extra: &str) -> Model {
    model(&format!(
        "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = {t}\nflexural_rigidity = {ei}\n\
         [supports]\nleft = \"{left}\"\nright = \"{right}\"\n{extra}"
    ))
}

/// The lowest `count` frequencies of `m` (Hz), from the engine.
fn engine_frequencies(m: &Model, count: usize) -> Vec<f64> {
    modal_table::analyse(m, Request::Lowest(count), &Settings::default())
        .unwrap()
        .rows
        .iter()
        .map(|r| r.frequency_hz)
        .collect()
}

/// Measured-file text for `freqs` as modes 1, 2, …, with full precision.
fn measured_text(freqs: &[f64], extra: &str) -> String {
    let mut s = String::new();
    for (i, f) in freqs.iter().enumerate() {
        s.push_str(&format!("[[mode]]\nn = {}\nfrequency = {f:?}\n", i + 1));
    }
    s.push_str(extra);
    s
}

fn measured(text: &str, m: &Model) -> Measured {
    Measured::from_toml_str(text, "measured.toml", m).unwrap_or_else(|e| panic!("{e}"))
}

/// Synthesises frequencies at (t, ei), fits from the model's (872, 149.9), checks recovery.
fn recovers(left: &str, right: &str, devices: &str, modes: usize) {
    let (t, ei) = (950.0, 40.0);
    let truth = bench_like(left, right, t, ei, devices);
    let f = engine_frequencies(&truth, modes);
    let start = bench_like(left, right, 872.0, 149.9, devices);
    let data = measured(&measured_text(&f, ""), &start);
    let fit = fit::fit(&start, &data, &Options::default()).unwrap();
    let (tf, eif) = (
        fit.value(Parameter::Tension),
        fit.value(Parameter::FlexuralRigidity),
    );
    assert!(fit.converged, "{left}-{right} {devices}: not converged");
    assert!(
        rel(tf, t) < 1e-7 && rel(eif, ei) < 1e-6,
        "{left}-{right} {devices}: T = {tf}, EI = {eif}"
    );
    assert!(fit.rms_fitted() < 1e-9, "rms {}", fit.rms_fitted());
    assert!(fit.rms_initial() > 1e-2);
    // exact data: the residual-based 1σ is at the level of the FE round-off
    for p in fit.parameters.iter().filter(|p| p.fitted) {
        let s = p.sigma.expect("both free and inside their bounds");
        assert!(s < 1e-6 * p.value, "{:?}: σ = {s}", p.parameter);
    }
}

#[test]
fn recovers_t_and_ei_of_a_bare_pinned_span() {
    recovers("pinned", "pinned", "", 5);
}

#[test]
fn recovers_t_and_ei_of_a_bare_clamped_span() {
    recovers("clamped", "clamped", "", 5);
}

#[test]
fn recovers_t_and_ei_of_a_pinned_span_with_a_point_mass() {
    recovers(
        "pinned",
        "pinned",
        "[[attachments]]\nposition = 2.0\nmass = 0.383\n",
        6,
    );
}

#[test]
fn recovers_t_and_ei_of_a_clamped_span_with_a_point_mass() {
    recovers(
        "clamped",
        "clamped",
        "[[attachments]]\nposition = 2.0\nmass = 0.383\n",
        6,
    );
}

#[test]
fn recovers_t_and_ei_of_a_mixed_span_with_a_robot() {
    // the absorber adds a mode of its own to the spectrum: ranks count it, as in `modes`
    recovers(
        "pinned",
        "clamped",
        "[[attachments]]\nposition = 1.3725\nmass = 0.404\nabsorber = { mass = 0.281, stiffness = 1000.0 }\n",
        7,
    );
}

#[test]
fn recovers_t_ei_and_ea_of_a_sagged_span_with_gravity() {
    // about the sagged state EA sets how much the sag stiffens the symmetric modes
    let sagged = |t: f64, ei: f64, ea: f64| {
        model(&format!(
            "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = {t}\n\
             flexural_rigidity = {ei}\naxial_rigidity = {ea}\n\
             [supports]\nleft = \"pinned\"\nright = \"pinned\"\n[gravity]\ng = 9.81\n"
        ))
    };
    let f = engine_frequencies(&sagged(1000.0, 40.0, 3.0e6), 5);
    let start = sagged(872.0, 149.9, 1.156e7);
    let data = measured(&measured_text(&f, ""), &start);
    let opts = Options {
        parameters: Parameter::ALL.to_vec(),
        ..Options::default()
    };
    let fit = fit::fit(&start, &data, &opts).unwrap();
    assert!(fit.finite_difference_jacobian);
    assert!(fit.converged);
    let got = [
        fit.value(Parameter::Tension),
        fit.value(Parameter::FlexuralRigidity),
        fit.value(Parameter::AxialRigidity),
    ];
    assert!(
        rel(got[0], 1000.0) < 1e-6 && rel(got[1], 40.0) < 1e-5 && rel(got[2], 3.0e6) < 1e-5,
        "{got:?}"
    );
    // EA alone is not identifiable from the taut span's modes
    let taut = bench_like("pinned", "pinned", 872.0, 149.9, "");
    let err = fit::fit(&taut, &measured(&measured_text(&f, ""), &taut), &opts).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    assert!(err.to_string().contains("--fit"), "{err}");
}

#[test]
fn the_linear_start_is_exact_for_the_pinned_formula_and_clarabel_agrees_with_the_active_set() {
    // frequencies from the closed form: the bounded linear least squares is then exact
    let (t, ei) = (1000.0, 30.0);
    let f: Vec<f64> = (1..=5)
        .map(|n| spanfe::analytic::pinned_beam_frequency_hz(n, 7.32, t, ei, 0.3493))
        .collect();
    let start = bench_like("pinned", "pinned", 872.0, 149.9, "");
    let fit = fit::fit(
        &start,
        &measured(&measured_text(&f, ""), &start),
        &Options::default(),
    )
    .unwrap();
    assert!(
        !fit.linear.fallback,
        "clarabel status {}",
        fit.linear.status
    );
    let lin_t = fit.parameters[0].linear_estimate;
    let lin_ei = fit.parameters[1].linear_estimate;
    assert!(
        rel(lin_t, t) < 1e-6 && rel(lin_ei, ei) < 1e-5,
        "{lin_t} {lin_ei}"
    );
    // with an active bound, clarabel's answer equals the exact active-set solution
    let fit = fit::fit(
        &start,
        &measured(
            &measured_text(&f, "[bounds]\nflexural_rigidity = [50.0, 80.0]\n"),
            &start,
        ),
        &Options::default(),
    )
    .unwrap();
    assert!(!fit.linear.fallback);
    assert!(rel(fit.parameters[1].linear_estimate, 50.0) < 1e-6);
    // the same problem by the exact solver: rows 1/(2y)·[1, k²], right side ½, EI fixed at 50
    let rows: Vec<Vec<f64>> = f
        .iter()
        .enumerate()
        .map(|(i, fi)| {
            let n = (i + 1) as f64;
            let y = (fi * 2.0 * 7.32 / n).powi(2) * 0.3493;
            vec![
                1.0 / (2.0 * y),
                (n * std::f64::consts::PI / 7.32).powi(2) / (2.0 * y),
            ]
        })
        .collect();
    let b = vec![0.5; f.len()];
    let exact = fit::box_least_squares(&rows, &b, &[0.0, 50.0], &[f64::INFINITY, 80.0]);
    assert!(rel(fit.parameters[0].linear_estimate, exact[0]) < 1e-6);
    assert_eq!(exact[1], 50.0);
}

#[test]
fn active_bounds_are_respected_and_flagged() {
    let truth = bench_like("pinned", "pinned", 950.0, 40.0, "");
    let f = engine_frequencies(&truth, 5);
    let start = bench_like("pinned", "pinned", 872.0, 149.9, "");
    let data = measured(
        &measured_text(
            &f,
            "[bounds]\ntension = [0, 900.0]\nflexural_rigidity = [60.0, 200.0]\n",
        ),
        &start,
    );
    let fit = fit::fit(&start, &data, &Options::default()).unwrap();
    let (t, ei) = (&fit.parameters[0], &fit.parameters[1]);
    // EI held above its true 40 N m² pulls T below 950 N, to 914 N: below 900 N only at the bound
    assert!(
        t.value <= 900.0 && ei.value >= 60.0,
        "{} {}",
        t.value,
        ei.value
    );
    assert_eq!(ei.value, 60.0);
    assert_eq!(ei.at_bound, Some("lower"));
    assert_eq!(t.value, 900.0);
    assert_eq!(t.at_bound, Some("upper"));
    assert_eq!((t.sigma, ei.sigma), (None, None));
    // one bound active, the other parameter free: it takes the best value given the bound
    let data = measured(
        &measured_text(&f, "[bounds]\nflexural_rigidity = [60.0, 200.0]\n"),
        &start,
    );
    let fit = fit::fit(&start, &data, &Options::default()).unwrap();
    assert_eq!(fit.parameters[1].value, 60.0);
    let t = fit.parameters[0].value;
    assert!(
        t > 0.0 && t < 950.0,
        "stiffer EI is traded for lower T: {t}"
    );
    assert!(fit.parameters[0].sigma.is_some());
    // and that T is a minimum of S along T: nudging it either way does worse
    let cost = |t: f64| {
        let mut m = start.clone();
        m.conductor.tension_n = t;
        m.conductor.flexural_rigidity_nm2 = 60.0;
        engine_frequencies(&m, 5)
            .iter()
            .zip(&f)
            .map(|(a, b)| (a / b - 1.0).powi(2))
            .sum::<f64>()
    };
    assert!(cost(t) < cost(t * 1.001) && cost(t) < cost(t * 0.999));
}

#[test]
fn holding_one_parameter_fits_the_other() {
    let truth = bench_like("pinned", "pinned", 950.0, 40.0, "");
    let f = engine_frequencies(&truth, 4);
    let start = bench_like("pinned", "pinned", 872.0, 40.0, "");
    let opts = Options {
        parameters: vec![Parameter::Tension],
        ..Options::default()
    };
    let fit = fit::fit(&start, &measured(&measured_text(&f, ""), &start), &opts).unwrap();
    assert!(rel(fit.value(Parameter::Tension), 950.0) < 1e-7);
    assert_eq!(fit.value(Parameter::FlexuralRigidity), 40.0);
    assert!(!fit.parameters[1].fitted);
}

#[test]
fn uncertainty_of_the_bench_fit_matches_weighted_linear_regression() {
    // for the bare pinned span the FE problem is the pinned formula, nearly linear in (T, EI)
    // after the 1/(2y) weighting: its textbook standard errors are the fit's 1σ to a few %
    let start = bench_like("pinned", "pinned", 872.0, 149.9, "");
    let f = [3.88, 7.38, 11.50, 15.47, 19.94];
    let fit = fit::fit(
        &start,
        &measured(&measured_text(&f, ""), &start),
        &Options::default(),
    )
    .unwrap();
    let (l, m) = (7.32, 0.3493);
    let mut rows = Vec::new();
    let mut rhs = Vec::new();
    for (i, fi) in f.iter().enumerate() {
        let n = (i + 1) as f64;
        let y = (fi * 2.0 * l / n).powi(2) * m;
        let k2 = (n * std::f64::consts::PI / l).powi(2);
        rows.push([1.0 / (2.0 * y), k2 / (2.0 * y)]);
        rhs.push(0.5);
    }
    let (mut a, mut b, mut c, mut r0, mut r1) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (row, y) in rows.iter().zip(&rhs) {
        a += row[0] * row[0];
        b += row[0] * row[1];
        c += row[1] * row[1];
        r0 += row[0] * y;
        r1 += row[1] * y;
    }
    let det = a * c - b * b;
    let (t, ei) = ((c * r0 - b * r1) / det, (a * r1 - b * r0) / det);
    let s2: f64 = rows
        .iter()
        .zip(&rhs)
        .map(|(row, y)| (row[0] * t + row[1] * ei - y).powi(2))
        .sum::<f64>()
        / 3.0;
    let (st, sei) = ((s2 * c / det).sqrt(), (s2 * a / det).sqrt());
    let p = &fit.parameters;
    assert!(rel(p[0].value, t) < 0.01, "T {} vs {t}", p[0].value);
    assert!(
        rel(p[0].sigma.unwrap(), st) < 0.1,
        "σT {:?} vs {st}",
        p[0].sigma
    );
    assert!(
        rel(p[1].sigma.unwrap(), sei) < 0.1,
        "σEI {:?} vs {sei}",
        p[1].sigma
    );
    assert!(fit.rms_fitted() < 0.25 * fit.rms_initial());
}

#[test]
fn too_few_modes_for_the_parameters_is_an_input_error() {
    let start = bench_like("pinned", "pinned", 872.0, 149.9, "");
    let data = measured("[[mode]]\nfrequency = 3.88\n", &start);
    let err = fit::fit(&start, &data, &Options::default()).unwrap_err();
    assert_eq!(err.exit_code(), 2);
    assert!(
        err.to_string().starts_with("measured.toml: mode: "),
        "{err}"
    );
}

#[test]
fn modes_without_n_are_matched_by_order() {
    let start = bench_like("pinned", "pinned", 872.0, 149.9, "");
    let data = measured(
        "[[mode]]\nfrequency = 3.88\nnodes_m = []\n[[mode]]\nfrequency = 7.38\nnodes_m = [3.7]\n",
        &start,
    );
    assert_eq!(data.modes.iter().map(|m| m.n).collect::<Vec<_>>(), [1, 2]);
    let fit = fit::fit(&start, &data, &Options::default()).unwrap();
    assert_eq!(fit.modes[1].measured_nodes_m.as_deref(), Some(&[3.7][..]));
    assert_eq!(fit.modes[1].fitted_nodes_m.len(), 1);
    assert!((fit.modes[1].fitted_nodes_m[0] - 3.66).abs() < 1e-6);
}

#[test]
fn layup_bounds_min_max_are_resolved_from_the_model() {
    let text = std::fs::read_to_string("models/bench-final.toml").unwrap();
    let bench = Model::from_toml_str(&text, "bench-final.toml").unwrap();
    let layup = bench
        .conductor
        .layup
        .clone()
        .expect("bench-final ships its stranding");
    let data = measured(
        "[[mode]]\nfrequency = 3.88\n[[mode]]\nfrequency = 7.38\n[bounds]\nflexural_rigidity = [\"min\", \"max\"]\n",
        &bench,
    );
    assert_eq!(
        data.bounds[1],
        [
            layup.flexural_rigidity_min_nm2(),
            layup.flexural_rigidity_max_nm2()
        ]
    );
    let plain = bench_like("pinned", "pinned", 872.0, 149.9, "");
    let err = Measured::from_toml_str(
        "[[mode]]\nfrequency = 3.88\n[bounds]\nflexural_rigidity = [\"min\", 100]\n",
        "m.toml",
        &plain,
    )
    .unwrap_err();
    assert_eq!(err.key, "bounds.flexural_rigidity");
}

// ---- the command line ----

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("spanfe-fit-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn bad_measured_files_exit_2_with_one_line_naming_file_and_key() {
    let dir = temp_dir("bad");
    let cases: &[(&str, &str)] = &[
        ("[[mode]]\nfrequency = \"3.88\"\n", "mode[1].frequency"),
        (
            "[[mode]]\nfrequency = 3.88\n[[mode]]\nn = 2\n",
            "mode[2].frequency",
        ),
        ("[[mode]]\nfrequency = -1.0\n", "mode[1].frequency"),
        ("[[mode]]\nfrequency = 3.88\nfreq = 2\n", "mode[1].freq"),
        ("[[mode]]\nn = 0\nfrequency = 3.88\n", "mode[1].n"),
        (
            "[[mode]]\nfrequency = 3.88\n[[mode]]\nn = 1\nfrequency = 7.38\n",
            "mode[2].n",
        ),
        (
            "[[mode]]\nfrequency = 3.88\nnodes_m = [9.0]\n",
            "mode[1].nodes_m",
        ),
        ("frequencies = [3.88]\n", "frequencies"),
        ("source = \"x\"\n", "mode"),
        (
            "[[mode]]\nfrequency = 3.88\n[bounds]\ntension = [2000.0, 500.0]\n",
            "bounds.tension",
        ),
        (
            "[[mode]]\nfrequency = 3.88\n[bounds]\ntension = [-1, 500.0]\n",
            "bounds.tension",
        ),
        (
            "[[mode]]\nfrequency = 3.88\n[bounds]\ntension = 500.0\n",
            "bounds.tension",
        ),
        (
            "[[mode]]\nfrequency = 3.88\n[bounds]\nmass = [1, 2]\n",
            "bounds.mass",
        ),
        (
            "[[mode]]\nfrequency = 3.88\n[bounds]\nflexural_rigidity = [\"min\", 100]\n",
            "bounds.flexural_rigidity",
        ),
    ];
    for (i, (text, key)) in cases.iter().enumerate() {
        let p = dir.join(format!("m{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let file = p.display().to_string();
        let (code, out, err) = spanfe(&[
            "fit",
            "validation/pure-string-limit/model.toml",
            "--measured",
            &file,
        ]);
        assert_eq!(code, 2, "case {i}: {err}");
        assert!(out.is_empty());
        assert_eq!(err.trim_end().lines().count(), 1, "case {i}: {err}");
        assert!(
            err.starts_with(&format!("spanfe: {file}: {key}: ")),
            "case {i}: expected key {key}: {err}"
        );
    }
    // a syntax error names file:line:column
    let p = dir.join("syntax.toml");
    std::fs::write(&p, "[[mode]]\nfrequency = = 3\n").unwrap();
    let file = p.display().to_string();
    let (code, _, err) = spanfe(&["fit", "models/bench-final.toml", "--measured", &file]);
    assert_eq!(code, 2);
    assert!(err.starts_with(&format!("spanfe: {file}:2:")), "{err}");
    // a missing file and a missing --measured
    let (code, _, err) = spanfe(&[
        "fit",
        "models/bench-final.toml",
        "--measured",
        "no/such.toml",
    ]);
    assert_eq!(code, 2);
    assert!(
        err.starts_with("spanfe: no/such.toml: cannot read"),
        "{err}"
    );
    let (code, _, err) = spanfe(&["fit", "models/bench-final.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("--measured"), "{err}");
    let (code, _, err) = spanfe(&[
        "fit",
        "models/bench-final.toml",
        "--measured",
        "validation/table-2.5-fitted/measured.toml",
        "--fit",
        "mass",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("--fit"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn write_saves_a_model_that_reads_back_with_the_fitted_values_and_keeps_comments() {
    let dir = temp_dir("write");
    let out = dir.join("fitted.toml");
    let json_path = dir.join("fit.json");
    let (code, _, err) = spanfe(&[
        "fit",
        "models/bench-final.toml",
        "--measured",
        "validation/table-2.5-fitted/measured.toml",
        "--write",
        out.to_str().unwrap(),
        "--format",
        "json",
        "--output",
        json_path.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let t = v["parameters"][0]["value"].as_f64().unwrap();
    let ei = v["parameters"][1]["value"].as_f64().unwrap();
    assert_eq!(v["parameters"][0]["name"], "tension");
    assert!(v["parameters"][0]["sigma"].as_f64().unwrap() > 0.0);
    assert_eq!(v["modes"].as_array().unwrap().len(), 5);
    assert_eq!(v["converged"], true);
    let text = std::fs::read_to_string(&out).unwrap();
    let back = Model::from_toml_str(&text, "fitted.toml").unwrap();
    assert!(rel(back.conductor.tension_n, t) < 1e-6);
    assert!(rel(back.conductor.flexural_rigidity_nm2, ei) < 1e-6);
    // everything else as before, comments included
    let original = std::fs::read_to_string("models/bench-final.toml").unwrap();
    let before = Model::from_toml_str(&original, "bench-final.toml").unwrap();
    assert_eq!(
        back.conductor.mass_per_length_kg_m,
        before.conductor.mass_per_length_kg_m
    );
    assert_eq!(back.conductor.layup, before.conductor.layup);
    for line in original.lines().filter(|l| l.starts_with('#')) {
        assert!(text.contains(line), "lost comment: {line}");
    }
    assert!(text.contains("mass_per_length = 0.3493  # kg/m"));
    assert!(text.starts_with("# Updated by `spanfe fit`"));
    // fitting the written model again starts at its optimum (to the 7 digits written)
    let again = fit::fit(
        &back,
        &Measured::from_file(
            std::path::Path::new("validation/table-2.5-fitted/measured.toml"),
            &back,
        )
        .unwrap(),
        &Options::default(),
    )
    .unwrap();
    assert!(rel(again.value(Parameter::Tension), t) < 1e-5);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_shipped_fitted_bench_is_what_the_fit_produces_now() {
    let bench = Model::from_file(std::path::Path::new("models/bench-final.toml")).unwrap();
    let data = Measured::from_file(
        std::path::Path::new("validation/table-2.5-fitted/measured.toml"),
        &bench,
    )
    .unwrap();
    let fit = fit::fit(&bench, &data, &Options::default()).unwrap();
    let shipped = Model::from_file(std::path::Path::new(
        "validation/table-2.5-fitted/model.toml",
    ))
    .unwrap();
    for (got, want) in [
        (shipped.conductor.tension_n, fit.value(Parameter::Tension)),
        (
            shipped.conductor.flexural_rigidity_nm2,
            fit.value(Parameter::FlexuralRigidity),
        ),
    ] {
        assert!(
            rel(got, want) < 1e-6,
            "validation/table-2.5-fitted/model.toml has {got}, the fit gives {want}: regenerate it with `spanfe fit models/bench-final.toml --measured validation/table-2.5-fitted/measured.toml --write validation/table-2.5-fitted/model.toml`"
        );
    }
    // the fitted model reproduces the measurements better than the solid-circle beam
    assert!(fit.rms_fitted() < 0.25 * fit.rms_initial());
}
