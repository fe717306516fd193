//! Time integration against the harmonic solve, moving devices against stationary ones,
//! the seed's Figure 2.20 finding, and `spanfe transient` as a user meets it.

// every test is under `transient::` so that `cargo test transient` selects them
mod transient {
    use serde_json::Value;
    use spanfe::banded::C64;
    use spanfe::fe::{self, System};
    use spanfe::harmonic::Harmonic;
    use spanfe::mesh::Mesh;
    use spanfe::model::Model;
    use spanfe::transient::{RobotUpdate, Settings, Transient};
    use std::f64::consts::PI;
    use std::process::Command;

    fn model(text: &str) -> Model {
        Model::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
    }

    const SPAN: &str = "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
        diameter = 0.0144\nyoungs_modulus = 71e9\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n";

    const ROBOT: &str = "[[attachments]]\nname = \"robot\"\nposition = 1.3725\nmass = 0.404\n\
        absorber = { mass = 0.281, stiffness = 1000.0, damping = 5.0 }\n";

    fn force(f: f64) -> String {
        format!("[[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = {f}\n")
    }

    /// Worst relative difference (to the largest amplitude) and worst phase difference (rad,
    /// where the amplitude exceeds 1 % of the largest) between two complex profiles.
    fn compare(got: &[C64], want: &[C64]) -> (f64, f64) {
        let big = want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
        let mut amp: f64 = 0.0;
        let mut phase: f64 = 0.0;
        for (g, w) in got.iter().zip(want) {
            amp = amp.max((g.abs() - w.abs()).abs() / big);
            if w.abs() > 0.01 * big {
                let d = (*g / *w).arg();
                phase = phase.max(d.abs());
            }
        }
        (amp, phase)
    }

    fn harmonic_profile(m: &Model, sys: &System, f: f64, x: &[f64]) -> Vec<C64> {
        let u = Harmonic::new(m, sys).unwrap().solve(f).unwrap();
        x.iter().map(|&x| sys.displacement_at(&u, x)).collect()
    }

    #[test]
    fn newmark_steady_state_equals_the_harmonic_solve() {
        // Rayleigh damping: the same C in both; long enough for the free vibration to die out
        let f = 12.0;
        let m = model(&format!(
            "{SPAN}{ROBOT}[damping]\nrayleigh_alpha = 2.0\nrayleigh_beta = 2e-4\n{}",
            force(f)
        ));
        let mut s = Settings::new(20.0);
        s.stations = 61;
        let tr = Transient::new(&m, &s).unwrap();
        assert!(tr.warnings().is_empty(), "{:?}", tr.warnings());
        let run = tr.run().unwrap();
        let sys = fe::discretise(&m, tr.system().mesh.clone()).unwrap();
        let x = &run.profile.x_m;
        let (amp, phase) = compare(
            &run.profile.fundamental_m,
            &harmonic_profile(&m, &sys, f, x),
        );
        eprintln!("Newmark vs harmonic at {f} Hz: amplitude {amp:.2e}, phase {phase:.2e} rad");
        assert!(amp < 5e-3 && phase < 5e-3, "{amp:.2e}, {phase:.2e}");
        // sharper: the trapezoidal rule's steady state is the exact response at the warped
        // frequency Ω = (2/Δt) tan(ωΔt/2)
        let dt = run.dt_s;
        let warped = (2.0 / dt) * (PI * f * dt).tan() / (2.0 * PI);
        let (amp, phase) = compare(
            &run.profile.fundamental_m,
            &harmonic_profile(&m, &sys, warped, x),
        );
        eprintln!(
            "  at the warped frequency {warped:.6} Hz: amplitude {amp:.2e}, phase {phase:.2e} rad"
        );
        assert!(amp < 1e-7 && phase < 1e-6, "{amp:.2e}, {phase:.2e}");
        // and the input power balances the dissipation over the window
        let e = &run.energy;
        let k = e.input_work_j.len() - 1;
        let stored = e.kinetic_j[k] + e.strain_j[k];
        let res = e.input_work_j[k] - e.dissipated_j[k] - stored;
        assert!(res.abs() < 1e-10 * e.input_work_j[k]);
    }

    #[test]
    fn modal_ratio_fitted_at_the_forcing_frequency_equals_the_harmonic_law_there() {
        let f = 12.0;
        let m = model(&format!(
            "{SPAN}{ROBOT}[damping]\nmodal_ratio = 0.02\n{}",
            force(f)
        ));
        let mut s = Settings::new(30.0);
        s.stations = 61;
        let tr = Transient::new(&m, &s).unwrap();
        let d = tr.damping();
        assert_eq!(d.fit_hz, Some((f, f)));
        assert!((d.ratio_at(f) / 0.02 - 1.0).abs() < 1e-12);
        assert!(d.ratio_at(f / 1.5) > 0.02 && d.ratio_at(1.5 * f) > 0.02);
        assert!(d.describe().contains("exact and stationary at 12 Hz"));
        let run = tr.run().unwrap();
        let sys = fe::discretise(&m, tr.system().mesh.clone()).unwrap();
        let (amp, phase) = compare(
            &run.profile.fundamental_m,
            &harmonic_profile(&m, &sys, f, &run.profile.x_m),
        );
        eprintln!("modal ratio, Newmark vs harmonic: amplitude {amp:.2e}, phase {phase:.2e} rad");
        assert!(amp < 5e-3 && phase < 5e-3, "{amp:.2e}, {phase:.2e}");
        // a two-frequency fit is exact at both ends and below ζ between them
        let mut s2 = s.clone();
        s2.zeta_fit_hz = Some((f / 1.5, 1.5 * f));
        let d = Transient::new(&m, &s2).unwrap().damping().clone();
        assert!((d.ratio_at(f / 1.5) / 0.02 - 1.0).abs() < 1e-12);
        assert!((d.ratio_at(1.5 * f) / 0.02 - 1.0).abs() < 1e-12);
        assert!((d.ratio_at(f) / 0.02 - 12.0 / 13.0).abs() < 1e-12);
    }

    #[test]
    fn an_infinitely_slow_robot_reproduces_the_stationary_one() {
        let f = 12.0;
        let text = |motion: &str| {
            format!(
                "{SPAN}[[attachments]]\nname = \"robot\"\nposition = 1.3725\nmass = 0.404\n\
                 absorber = {{ mass = 0.281, stiffness = 1000.0, damping = 5.0 }}\n{motion}\n\
                 [damping]\nrayleigh_alpha = 2.0\nrayleigh_beta = 2e-4\n{}",
                force(f)
            )
        };
        // the robot mid-element (h = 0.183 m): coupled through the shape functions
        let mesh = Mesh::uniform(7.32, 40);
        let mut s = Settings::new(5.0);
        s.probes_m = vec![1.0, 3.66];
        s.every = Some(1);
        let a = Transient::with_mesh(&model(&text("")), &s, mesh.clone())
            .unwrap()
            .run()
            .unwrap();
        assert!(!a.devices[0].moving);
        // worst difference of the displacement and stroke histories, relative to their peaks
        let differ = |motion: &str, update: RobotUpdate| -> f64 {
            let mut s = s.clone();
            s.robot_update = update;
            let b = Transient::with_mesh(&model(&text(motion)), &s, mesh.clone())
                .unwrap()
                .run()
                .unwrap();
            assert!(b.devices[0].moving);
            let mut worst: f64 = 0.0;
            let mut pairs: Vec<(&Vec<f64>, &Vec<f64>)> = a
                .probes
                .iter()
                .zip(&b.probes)
                .map(|(p, q)| (&p.displacement_m, &q.displacement_m))
                .collect();
            pairs.push((
                a.devices[0].stroke_m.as_ref().unwrap(),
                b.devices[0].stroke_m.as_ref().unwrap(),
            ));
            for (p, q) in pairs {
                let big = p.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for (x, y) in p.iter().zip(q) {
                    worst = worst.max((x - y).abs() / big);
                }
            }
            worst
        };
        for update in [RobotUpdate::Woodbury, RobotUpdate::Refactor] {
            // a "moving" robot that stays put: the condensed, rank-one path is the assembled one
            let still = differ("motion = { steps = [[0.0, 1.3725]] }", update);
            // creeping: the difference vanishes in proportion to the speed
            let d9 = differ("motion = { speed = 1e-9, to = 2.0 }", update);
            let d8 = differ("motion = { speed = 1e-8, to = 2.0 }", update);
            eprintln!("{update:?}: moving vs stationary robot: at rest {still:.1e}, 1e-9 m/s {d9:.1e}, 1e-8 m/s {d8:.1e}");
            assert!(still < 3e-10, "{still:.1e}");
            assert!(d9 < 1e-8, "{d9:.1e}");
            assert!((d8 / d9 - 10.0).abs() < 1.0, "{d8:.1e} / {d9:.1e}");
        }
    }

    /// The final bench driven at midspan with the 383 g mass of Table 2.6 at `x` (or bare):
    /// the steady RMS displacement at the 11 points of the test section, 0.915 – 2.745 m.
    fn figure_2_20(mass_at: Option<f64>, f: f64) -> Vec<f64> {
        let mass = mass_at.map_or(String::new(), |x| {
            format!("[[attachments]]\nname = \"mass\"\nposition = {x}\nmass = 0.383\n")
        });
        // a rigidly clamped shaker imposes the motion of its point: a large mass driven by
        // F = m_s ω² a holds midspan to the amplitude a (large-mass method)
        let ms = 1e4;
        let drive = format!(
            "[[attachments]]\nname = \"shaker\"\nposition = 3.66\nmass = {ms}\n\
             [[forces]]\nposition = 3.66\namplitude = {}\nfrequency = {f}\n",
            ms * (2.0 * PI * f).powi(2) * 1e-4
        );
        let m = model(&format!(
            "{SPAN}{mass}[damping]\nmodal_ratio = 0.001\n{drive}"
        ));
        let sys = fe::discretise(&m, spanfe::harmonic::mesh_for(&m, f).mesh).unwrap();
        let u = Harmonic::new(&m, &sys).unwrap().solve(f).unwrap();
        (0..11)
            .map(|i| {
                let x = 0.915 + 0.183 * i as f64;
                sys.displacement_at(&u, x).abs() / 2f64.sqrt()
            })
            .collect()
    }

    fn mean(v: &[f64]) -> f64 {
        v.iter().sum::<f64>() / v.len() as f64
    }

    #[test]
    fn figure_2_20_mass_at_an_antinode_cuts_the_rms_a_mass_at_a_node_hardly_changes_it() {
        // 4th mode at 16 Hz, shaker at midspan (a node of mode 4, so it must impose motion to
        // drive it); the 383 g mass at the node 1.83 m or the antinode 0.915 m of mode 4
        let f = 16.0;
        let bare = mean(&figure_2_20(None, f));
        let node = mean(&figure_2_20(Some(1.83), f));
        let antinode = mean(&figure_2_20(Some(0.915), f));
        eprintln!(
            "Figure 2.20 (shaker, 16 Hz): mean RMS over the test section, relative to bare: node {:.3}, antinode {:.3}",
            node / bare,
            antinode / bare
        );
        // the catalogue's validation/figure-2.20 is the same job through `spanfe study`
        // (401 stations); this is the rig's own 11 points
        assert!(
            antinode < 0.8 * bare,
            "antinode {antinode:.3e} vs bare {bare:.3e}"
        );
        assert!(
            (node / bare - 1.0).abs() < 0.05,
            "node {node:.3e} vs bare {bare:.3e}"
        );
    }

    fn spanfe(args: &[&str]) -> (i32, String, String) {
        let out = Command::new(env!("CARGO_BIN_EXE_spanfe"))
            .args(args)
            .output()
            .unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }

    fn temp_model(name: &str, text: &str) -> String {
        let dir = std::env::temp_dir().join(format!("spanfe-transient-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    }

    fn moving_model() -> String {
        format!(
            "{SPAN}[[attachments]]\nname = \"robot\"\nposition = 1.3725\nmass = 0.404\n\
             absorber = {{ mass = 0.281, stiffness = 1000.0, damping = 0.1 }}\n\
             motion = {{ speed = 0.00833, to = 2.5 }}\n[damping]\nmodal_ratio = 0.001\n\
             [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 32.0\n"
        )
    }

    #[test]
    fn a_robot_moving_in_steps_is_told_its_jumps_inject_energy() {
        let steps = moving_model().replace(
            "motion = { speed = 0.00833, to = 2.5 }",
            "motion = { steps = [[0.0, 1.3725], [0.5, 1.6]] }",
        );
        assert_ne!(steps, moving_model());
        let p = temp_model("steps.toml", &steps);
        let (code, out, err) = spanfe(&["transient", &p, "--duration", "1", "--format", "json"]);
        assert_eq!(code, 0, "{err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        let said = v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("stored energy jumps"));
        assert!(said, "{}", v["warnings"]);
        // a robot moving at a speed is not warned so
        let p = temp_model("moving.toml", &moving_model());
        let (_, out, _) = spanfe(&["transient", &p, "--duration", "1", "--format", "json"]);
        let v: Value = serde_json::from_str(&out).unwrap();
        assert!(!v["warnings"].to_string().contains("stored energy jumps"));
    }

    #[test]
    fn json_follows_the_contract() {
        let p = temp_model("moving.toml", &moving_model());
        let (code, out, err) = spanfe(&[
            "transient",
            &p,
            "--duration",
            "2",
            "--probe",
            "1.0",
            "--probe",
            "3.66",
            "--format",
            "json",
        ]);
        assert_eq!(code, 0, "{err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["scheme"]["name"], "newmark");
        assert_eq!(v["scheme"]["beta"], 0.25);
        let dt = v["dt_s"].as_f64().unwrap();
        assert!((1.0 / (32.0 * dt) - 94.0).abs() < 1e-9, "{dt}");
        let n = v["time_s"].as_array().unwrap().len();
        assert!(n > 100);
        for p in v["probes"].as_array().unwrap() {
            for k in ["displacement_m", "velocity_m_s", "acceleration_m_s2"] {
                assert_eq!(p[k].as_array().unwrap().len(), n, "{k}");
            }
            assert!(p["rms_displacement_m"].as_f64().unwrap() > 0.0);
        }
        let robot = &v["attachments"][0];
        assert_eq!(robot["moving"], true);
        assert_eq!(robot["absorber_stroke_m"].as_array().unwrap().len(), n);
        let x = robot["position_m"].as_array().unwrap();
        assert!((x[n - 1].as_f64().unwrap() - (1.3725 + 2.0 * 0.00833)).abs() < 1e-9);
        for k in [
            "kinetic_j",
            "strain_j",
            "input_work_j",
            "dissipated_j",
            "residual_j",
        ] {
            assert_eq!(v["energy"][k].as_array().unwrap().len(), n, "{k}");
        }
        assert_eq!(v["rms_profile"]["x_m"].as_array().unwrap().len(), 101);
        assert_eq!(v["rms_profile"]["rms_m"].as_array().unwrap().len(), 101);
        assert!(v["warnings"].is_array());
        // 2 s with ζ = 0.001: the window is not steady, and the run says so
        assert!(v["warnings"][0].as_str().unwrap().contains("remains"));
        assert!(err.contains("warning"));
        assert!(v["damping"]["description"]
            .as_str()
            .unwrap()
            .contains("exact and stationary at 32 Hz"));
    }

    #[test]
    fn an_under_resolved_step_is_warned_about_and_csv_holds_the_histories() {
        let p = temp_model("moving-csv.toml", &moving_model());
        let (code, out, err) = spanfe(&[
            "transient",
            &p,
            "--duration",
            "1",
            "--dt",
            "0.002",
            "--rms-periods",
            "4",
            "--format",
            "csv",
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("under-resolves the 32 Hz forcing"), "{err}");
        let lines: Vec<&str> = out.lines().collect();
        assert!(lines[0].starts_with(
            "t_s,w_3.66_m,v_3.66_m_s,a_3.66_m_s2,robot_x_m,robot_w_m,robot_stroke_m,"
        ));
        assert!(lines[0].ends_with("kinetic_j,strain_j,input_work_j,dissipated_j,residual_j"));
        assert_eq!(lines.len(), 1 + 501);
        // generalized-α runs too, and the table names it
        let (code, out, err) = spanfe(&[
            "transient",
            &p,
            "--duration",
            "0.5",
            "--scheme",
            "generalized-alpha",
            "--rho-inf",
            "0.7",
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains("scheme: generalized-alpha"));
    }

    #[test]
    fn bad_input_exits_2_with_one_line() {
        let p = temp_model("good.toml", &moving_model());
        let no_forces = temp_model("quiet.toml", SPAN);
        let cases: Vec<(Vec<&str>, &str)> = vec![
            (vec!["transient", &p], "--duration"),
            (vec!["transient", &p, "--duration", "0"], "--duration"),
            (
                vec!["transient", &p, "--duration", "1", "--dt", "-1"],
                "--dt",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--dt", "2"],
                "--dt",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--scheme", "euler"],
                "--scheme",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--rho-inf", "0.5"],
                "--rho-inf",
            ),
            (
                vec![
                    "transient",
                    &p,
                    "--duration",
                    "1",
                    "--scheme",
                    "generalized-alpha",
                    "--rho-inf",
                    "1.5",
                ],
                "--rho-inf",
            ),
            (
                vec![
                    "transient",
                    &p,
                    "--duration",
                    "1",
                    "--scheme",
                    "generalized-alpha",
                    "--beta",
                    "0.3",
                ],
                "--beta",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--beta", "0.1"],
                "--beta",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--gamma", "0.3"],
                "--gamma",
            ),
            (
                vec!["transient", &p, "--duration", "0.1", "--rms-periods", "10"],
                "--rms-periods",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--probe", "9"],
                "--probe",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--zeta-fit", "5:2"],
                "--zeta-fit",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--robot-update", "lu"],
                "--robot-update",
            ),
            (
                vec!["transient", &p, "--duration", "1", "--every", "0"],
                "--every",
            ),
            (vec!["transient", &no_forces, "--duration", "1"], "forces"),
        ];
        for (args, key) in cases {
            let (code, out, err) = spanfe(&args);
            assert_eq!(code, 2, "{args:?}: {err}");
            assert!(out.is_empty(), "{args:?}");
            assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
            assert!(err.contains(key), "{args:?}: {err}");
        }
    }

    #[test]
    fn motion_is_checked_key_by_key() {
        let base = "[[attachments]]\nposition = 1.0\nmass = 0.4\n";
        let cases = [
            (
                "motion = { speed = 0.0, to = 2.0 }",
                "attachments[1].motion.speed",
            ),
            ("motion = { speed = 0.1 }", "attachments[1].motion.to"),
            (
                "motion = { speed = 0.1, to = 8.0 }",
                "attachments[1].motion.to",
            ),
            (
                "motion = { speed = 0.1, to = 2.0, from = -1.0 }",
                "attachments[1].motion.from",
            ),
            (
                "motion = { speed = 0.1, to = 2.0, start = -1.0 }",
                "attachments[1].motion.start",
            ),
            ("motion = { to = 2.0 }", "attachments[1].motion.speed"),
            (
                "motion = { steps = [[0.0, 1.0]], speed = 0.1 }",
                "attachments[1].motion.speed",
            ),
            ("motion = { steps = [] }", "attachments[1].motion.steps"),
            (
                "motion = { steps = [[1.0, 1.0], [1.0, 2.0]] }",
                "attachments[1].motion.steps[2]",
            ),
            (
                "motion = { steps = [[0.0, 1.0], [1.0, 7.32]] }",
                "attachments[1].motion.steps[2]",
            ),
            (
                "motion = { steps = [[0.0, 1.0, 2.0]] }",
                "attachments[1].motion.steps[1]",
            ),
            (
                "motion = { steps = [[\"a\", 1.0]] }",
                "attachments[1].motion.steps[1]",
            ),
            (
                "motion = { speed = 0.1, to = 2.0, via = 1.5 }",
                "attachments[1].motion.via",
            ),
            ("motion = 3", "attachments[1].motion"),
        ];
        for (line, key) in cases {
            let e = Model::from_toml_str(&format!("{SPAN}{base}{line}\n"), "m.toml").unwrap_err();
            assert_eq!(e.key, key, "{line}: {e}");
            assert!(!e.to_string().contains('\n'));
        }
        let ok = model(&format!(
            "{SPAN}{base}motion = {{ steps = [[0.5, 2.0], [1, 3]] }}\n"
        ));
        let m = ok.attachments[0].motion.as_ref().unwrap();
        assert_eq!(m.position_at(0.2, 1.0), 1.0);
        assert_eq!(m.position_at(0.5, 1.0), 2.0);
        assert_eq!(m.position_at(7.0, 1.0), 3.0);
        let ok = model(&format!(
            "{SPAN}{base}motion = {{ speed = 0.5, to = 0.5, start = 1.0 }}\n"
        ));
        let m = ok.attachments[0].motion.as_ref().unwrap();
        assert_eq!(m.position_at(0.5, 1.0), 1.0);
        assert!((m.position_at(1.5, 1.0) - 0.75).abs() < 1e-15);
        assert_eq!(m.position_at(9.0, 1.0), 0.5);
    }
}
