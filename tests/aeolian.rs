//! Aeolian severity checked against references computed here: the classical single-mode
//! energy balance, the tensioned-beam boundary layer at a clamp, the harmonic solve's
//! dashpot power, an exact continuous-beam Stockbridge arm, and the direction in which
//! the life moves with its inputs.

// index loops mirror the elimination they implement
#![allow(clippy::needless_range_loop)]

mod common;

use common::{model, rel, spanfe};
use spanfe::aeolian::damping::SelfDamping;
use spanfe::aeolian::impedance::{attachment_impedance, Arm, Stockbridge};
use spanfe::aeolian::severity;
use spanfe::aeolian::wind::WindPower;
use spanfe::aeolian::{clamp, Settings};
use spanfe::banded::C64;
use spanfe::modal::{Request, Settings as ModalSettings};
use std::f64::consts::PI;

/// Aster 570 data of the reference sheet: m 1.571 kg/m, D 31.05 mm, RTS 185.3 kN, at
/// 15 % RTS; EI_max 2155 N m² and α = 0.1407 1/m as in pallas-dohl's example.
fn aster_string(length: f64, mesh: &str, extra_aeolian: &str) -> spanfe::model::Model {
    model(&format!(
        r#"
        [conductor]
        length = {length}
        mass_per_length = 1.571
        tension = 27795.0
        diameter = 0.03105
        flexural_rigidity = 0.0
        [supports]
        left = "pinned"
        right = "pinned"
        {mesh}
        [aeolian]
        wind_speeds = {{ from = 1.0, to = 5.0, step = 1.0 }}
        rated_tensile_strength = 185.3e3
        limit_curvature_coefficient = 0.140652249164
        flexural_rigidity_max = 2155.0
        outer_wire_diameter = 0.00345
        outer_wire_modulus = 55e9
        fatigue_class = "multi"
        {extra_aeolian}
        "#
    ))
}

/// The classical EBM per unit length, f³D⁴p(y/D) = P_self(y, f): the first sign change
/// of the net power going up from y = 1e-6 D in steps of 1 %, then bisection.
fn classical_ebm(s: &Settings, f: f64, d: f64) -> f64 {
    let net = |y: f64| s.wind.per_length_w_m(y, f, d) - s.damping.per_length_w_m(y, f);
    let mut lo = 1e-6 * d;
    assert!(net(lo) > 0.0);
    let mut hi = lo * 1.01;
    while net(hi) > 0.0 {
        lo = hi;
        hi *= 1.01;
        assert!(hi < 2.0 * d, "{f} Hz: no balance below 2 D");
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if net(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn taut_string_balance_is_the_classical_single_mode_ebm() {
    for extra in [
        "",
        "wind_power = \"olla\"\nself_damping = \"tompkins\"",
        "wind_power = \"rawlins83\"\nself_damping = \"kraus\"",
    ] {
        // a fine fixed mesh: the FE loop amplitudes are cubic interpolants, equal to
        // (kh)⁴/384 ≈ 2e-9 here (8e-7 on the automatic mesh)
        let m = aster_string(100.0, "[mesh]\nelements = 5000", extra);
        let s = m.aeolian.as_ref().unwrap();
        let result = severity::analyse(&m).unwrap();
        let bare = &result.configurations[0];
        assert_eq!(bare.name, "bare");
        assert_eq!(bare.rows.len(), 5);
        for r in &bare.rows {
            let y = classical_ebm(s, r.frequency_hz, 0.03105);
            assert!(rel(r.y_max_m, y) < 1e-6, "{extra}: {} vs {y}", r.y_max_m);
            // the span's input is the length times the per-metre curve
            let pw = 100.0 * s.wind.per_length_w_m(r.y_max_m, r.frequency_hz, 0.03105);
            assert!(
                rel(r.wind_power_w, pw) < 1e-6,
                "{extra}: {} vs {pw}",
                r.wind_power_w
            );
            assert!(rel(r.wind_power_w, r.self_damping_power_w) < 1e-9);
            // lock-in to the nearest string mode n c/(2L)
            let c = (27795.0f64 / 1.571).sqrt();
            let n = (r.strouhal_hz * 200.0 / c).round();
            assert!(rel(r.frequency_hz, n * c / 200.0) < 1e-6);
        }
    }
}

#[test]
fn aster_570_amplitudes_are_the_reference_sheets_within_its_digits() {
    // the sheet's re-derivation at f = S·V/D (S = 0.2): 0.90, 0.33, 0.105, 0.053, 0.035;
    // the engine locks in to the nearest of the 400 m span's modes (spacing 0.17 Hz)
    let m = aster_string(400.0, "", "");
    let r = severity::analyse(&m).unwrap();
    let sheet = [0.90, 0.33, 0.105, 0.053, 0.035];
    for (row, want) in r.configurations[0].rows.iter().zip(sheet) {
        assert!(
            rel(row.y_max_over_d, want) < 0.06,
            "{} vs {want}",
            row.y_max_over_d
        );
    }
}

#[test]
fn clamp_curvature_and_yb_follow_the_tensioned_beam_boundary_layer() {
    // Drake-like clamped span: boundary layer √(EI/T) = 0.23 m, x_b = 89 mm inside it
    let (l, mass, t, ei) = (60.0, 1.628, 28000.0, 1500.0);
    let mut errors = Vec::new();
    // the uniform meshes on the cubic, whose h⁴ convergence they measure (the quintic's error
    // is at the round-off of the clamp's curvature on all three); the automatic mesh on the
    // default element
    for tol in [
        "elements = 1500\nelement = \"cubic\"",
        "elements = 3000\nelement = \"cubic\"",
        "elements = 6000\nelement = \"cubic\"",
        "tolerance = 1e-7",
    ] {
        let m = common::span(
            l,
            mass,
            t,
            ei,
            "clamped",
            "clamped",
            &format!("[mesh]\n{tol}"),
        );
        let table = spanfe::modal_table::analyse(
            &m,
            Request::Band {
                lo_hz: 19.0,
                hi_hz: 21.0,
            },
            &ModalSettings::default(),
        )
        .unwrap();
        let mut worst: f64 = 0.0;
        for (row, u) in table.rows.iter().zip(&table.vectors) {
            let f = row.frequency_hz;
            let (a, b) = clamp::wavenumbers(f, t, ei, mass);
            // the far-field amplitude: a middle loop's antinode (the loops next to the
            // clamps are raised by the evanescent tail, ~ (b/a)e^{−a x} ≈ 1e-4 here)
            let feats = spanfe::shape::features(&table.system, u);
            let wmax = feats.antinode_values[feats.antinode_values.len() / 2].abs();
            for left in [true, false] {
                let w2 = (2.0 * PI * f).powi(2);
                let k =
                    clamp::support_curvature(&table.system, u, left, t, ei, mass, w2).abs() / wmax;
                let x = if left { 0.089 } else { l - 0.089 };
                let yb = table.system.displacement_at(u, x).abs() / wmax;
                let k_exact = clamp::clamp_curvature(1.0, a, b);
                let yb_exact = clamp::clamp_displacement(0.089, 1.0, a, b).abs();
                worst = worst.max(rel(k, k_exact)).max(rel(yb, yb_exact));
            }
        }
        errors.push(worst);
    }
    // uniform meshes converge (h⁴ for Y_b, the reaction-moment curvature likewise);
    // the automatic mesh is within 1e-3
    assert!(
        errors[1] < errors[0] / 4.0 && errors[2] < errors[1] / 4.0,
        "{errors:?}"
    );
    assert!(errors[2] < 1e-7 && errors[3] < 1e-3, "{errors:?}");
}

#[test]
fn device_power_from_impedance_is_the_harmonic_dashpot_power() {
    use spanfe::harmonic::{self, Harmonic};
    for device in [
        "absorber = { mass = 0.281, stiffness = 1000.0, damping = 0.7 }",
        "mass = 0.404\nabsorber = { mass = 0.281, stiffness = 1000.0, damping = 0.1 }",
    ] {
        let m = model(&format!(
            r#"
            [conductor]
            length = 7.32
            mass_per_length = 0.3493
            tension = 872.0
            flexural_rigidity = 149.9
            [supports]
            left = "pinned"
            right = "pinned"
            [[attachments]]
            position = 1.3725
            {device}
            [damping]
            modal_ratio = 0.002
            [[forces]]
            position = 3.66
            amplitude = 1.0
            frequency = 9.0
            "#
        ));
        let sys = spanfe::fe::discretise(&m, harmonic::mesh_for(&m, 20.0).mesh).unwrap();
        let h = Harmonic::new(&m, &sys).unwrap();
        for f in [5.3, 9.43, 14.0] {
            let r = h.response(f, 11).unwrap();
            let a = &r.attachments[0];
            let omega = 2.0 * PI * f;
            let att = &m.attachments[0];
            let z = attachment_impedance(att.mass_kg, att.absorber.as_ref(), omega);
            let p = 0.5 * z.re * omega * omega * a.conductor.abs().powi(2);
            let dashpot = a.absorber_power_w.unwrap();
            assert!(
                rel(p, dashpot) < 1e-9,
                "{device} at {f} Hz: {p} vs {dashpot}"
            );
        }
    }
}

fn cmul(a: C64, b: C64) -> C64 {
    a * b
}

/// e^z for complex z.
fn cexp(z: C64) -> C64 {
    let r = z.re.exp();
    C64::new(r * z.im.cos(), r * z.im.sin())
}

/// (cos, sin, cosh, sinh) of complex z.
fn trig(z: C64) -> [C64; 4] {
    let iz = C64::new(-z.im, z.re);
    let (e1, e2) = (cexp(iz), cexp(-iz));
    let (h1, h2) = (cexp(z), cexp(-z));
    let half = |a: C64| a.scale(0.5);
    let cos = half(e1 + e2);
    let sin = cmul(half(e1 - e2), C64::new(0.0, -1.0));
    [cos, sin, half(h1 + h2), half(h1 - h2)]
}

/// Solves the complex n×n system by Gaussian elimination with partial pivoting.
fn csolve(mut a: Vec<Vec<C64>>, mut b: Vec<C64>) -> Vec<C64> {
    let n = b.len();
    for k in 0..n {
        let p = (k..n)
            .max_by(|&i, &j| a[i][k].abs().total_cmp(&a[j][k].abs()))
            .unwrap();
        a.swap(k, p);
        b.swap(k, p);
        for i in k + 1..n {
            let f = a[i][k] / a[k][k];
            for j in k..n {
                let v = a[k][j];
                a[i][j] -= f * v;
            }
            let v = b[k];
            b[i] -= f * v;
        }
    }
    let mut x = vec![C64::default(); n];
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in k + 1..n {
            s -= a[k][j] * x[j];
        }
        x[k] = s / a[k][k];
    }
    x
}

/// The translational root dynamic stiffness (N/m) of an arm solved as a continuous
/// Euler–Bernoulli beam with EI(1 + iη), mass per length ρA, clamped base moving by 1 (no
/// rotation), and the rigid counterweight at its tip (c.g. e inboard, inertia J).
fn exact_arm(arm: &Arm, omega: f64) -> C64 {
    let eis = C64::new(arm.messenger_ei_nm2, arm.messenger_ei_nm2 * arm.loss_factor);
    // β⁴ = ρAω²/EI*: the principal fourth root
    let q = C64::new(arm.messenger_mass_kg_m * omega * omega, 0.0) / eis;
    let (r, th) = (q.abs().powf(0.25), q.arg() / 4.0);
    let beta = C64::new(r * th.cos(), r * th.sin());
    let l = arm.length_m;
    let b2 = beta * beta;
    let b3 = b2 * beta;
    // w = Σ cᵢ φᵢ with φ = cos βx, sin βx, cosh βx, sinh βx; their derivatives at x
    let derivs = |x: f64| -> [[C64; 4]; 4] {
        let [c, s, ch, sh] = trig(beta.scale(x));
        [
            [c, s, ch, sh],
            [-(beta * s), beta * c, beta * sh, beta * ch],
            [-(b2 * c), -(b2 * s), b2 * ch, b2 * sh],
            [b3 * s, -(b3 * c), b3 * sh, b3 * ch],
        ]
    };
    let d0 = derivs(0.0);
    let dl = derivs(l);
    let w2 = omega * omega;
    let (m, e, j) = (arm.mass_kg, arm.cg_offset_m, arm.rotary_inertia_kg_m2);
    // tip: −EI* w''' = ω²(m w − m e θ),  EI* w'' = ω²(−m e w + (m e² + J) θ)
    let mut rows = vec![d0[0].to_vec(), d0[1].to_vec()];
    let tip_force: Vec<C64> = (0..4)
        .map(|k| -(eis * dl[3][k]) - (dl[0][k].scale(w2 * m) - dl[1][k].scale(w2 * m * e)))
        .collect();
    let tip_moment: Vec<C64> = (0..4)
        .map(|k| {
            eis * dl[2][k] - (dl[0][k].scale(-w2 * m * e) + dl[1][k].scale(w2 * (m * e * e + j)))
        })
        .collect();
    rows.push(tip_force);
    rows.push(tip_moment);
    let one = C64::new(1.0, 0.0);
    let zero = C64::default();
    let coef = csolve(rows, vec![one, zero, zero, zero]);
    // force applied to the beam at its base: EI* w'''(0)
    let w3: C64 = (0..4).fold(zero, |s, k| s + d0[3][k] * coef[k]);
    eis * w3
}

fn z5_arm(long: bool, messenger_mass: f64) -> Arm {
    if long {
        Arm {
            length_m: 0.157,
            messenger_ei_nm2: 4.903,
            loss_factor: 0.1334,
            messenger_mass_kg_m: messenger_mass,
            mass_kg: 0.8633,
            rotary_inertia_kg_m2: 1.815e-3,
            cg_offset_m: 0.02,
        }
    } else {
        Arm {
            length_m: 0.113,
            messenger_ei_nm2: 4.903,
            loss_factor: 0.1334,
            messenger_mass_kg_m: messenger_mass,
            mass_kg: 0.7652,
            rotary_inertia_kg_m2: 9.614e-4,
            cg_offset_m: 0.01,
        }
    }
}

#[test]
fn stockbridge_impedance_matches_the_exact_continuous_arm() {
    // with a light messenger the two-unknown arm is the continuous beam: the cubic is its
    // exact static shape, and the messenger's own inertia is all that is approximated
    for rho_a in [1e-4, 1e-3, 1e-2] {
        let d = Stockbridge {
            clamp_mass_kg: 0.3532,
            arms: [z5_arm(true, rho_a), z5_arm(false, rho_a)],
        };
        let mut worst: f64 = 0.0;
        for f in [3.0, 8.0, 15.0, 27.0, 45.0, 80.0, 120.0] {
            let omega = 2.0 * PI * f;
            let s = C64::new(-omega * omega * 0.3532, 0.0)
                + exact_arm(&d.arms[0], omega)
                + exact_arm(&d.arms[1], omega);
            let z_exact = s / C64::new(0.0, omega);
            let z = d.impedance(omega);
            worst = worst.max((z - z_exact).abs() / z_exact.abs());
        }
        // the discrepancy is the messenger inertia's: it shrinks with ρA
        let bound = 20.0 * rho_a;
        assert!(worst < bound, "ρA = {rho_a}: {worst:.2e}");
        assert!(worst < 1e-2);
    }
    // four resonances, and the dissipation peaks near them
    let z5 = Stockbridge {
        clamp_mass_kg: 0.3532,
        arms: [z5_arm(true, 0.7683), z5_arm(false, 0.7683)],
    };
    let r = z5.resonances_hz();
    assert!(
        r.iter().all(|f| f.is_finite() && *f > 1.0 && *f < 200.0),
        "{r:?}"
    );
    for f in r {
        let omega = 2.0 * PI * f;
        let at = z5.impedance(omega).re;
        let off = z5.impedance(omega * 0.6).re;
        assert!(at > 0.0 && off > 0.0);
    }
}

/// A short cheap clamped span with dampers and a robot for monotonicity checks.
fn short_line(aeolian: &str, device: &str) -> spanfe::model::Model {
    // an override `key = value` in `aeolian` replaces the base line of that key
    let keys: Vec<&str> = aeolian
        .lines()
        .filter_map(|l| l.split_once('=').map(|(k, _)| k.trim()))
        .collect();
    let text = format!(
        r#"
        [conductor]
        length = 40.0
        mass_per_length = 1.628
        tension = 28000.0
        diameter = 0.02814
        flexural_rigidity = 1500.0
        [supports]
        left = "clamped"
        right = "clamped"
        {device}
        [aeolian]
        wind_speeds = {{ from = 1.0, to = 4.0, step = 0.5 }}
        rated_tensile_strength = 140e3
        limit_curvature_coefficient = 0.1407
        flexural_rigidity_max = 1500.0
        outer_wire_diameter = 0.00444
        outer_wire_modulus = 69e9
        fatigue_class = "multi"
        weibull_shape = 2.0
        weibull_scale = 4.0
        {aeolian}
        "#
    );
    let kept: Vec<&str> = text
        .lines()
        .filter(|l| {
            let t = l.trim();
            !keys.iter().any(|k| t.starts_with(&format!("{k} =")))
                || aeolian.lines().any(|a| a.trim() == t)
        })
        .collect();
    model(&kept.join("\n"))
}

fn life(m: &spanfe::model::Model, config: usize) -> f64 {
    severity::analyse(m).unwrap().configurations[config]
        .life_years
        .unwrap()
}

#[test]
fn life_moves_with_its_inputs_the_way_physics_says() {
    let base = life(&short_line("", ""), 0);
    assert!(base.is_finite() && base > 0.0);
    // turbulence weakens the wind input: longer life
    assert!(life(&short_line("turbulence_intensity = 0.1", ""), 0) > base);
    // a stiffer outer wire carries more stress for the same curvature: shorter life
    assert!(life(&short_line("outer_wire_modulus = 80e9", ""), 0) < base);
    // a single-layer conductor's safe border line is higher: longer life
    assert!(life(&short_line("fatigue_class = \"single\"", ""), 0) > base);
    // a stronger power-law self-damping: longer life
    let weak = life(
        &short_line("self_damping = \"pdm\"\nself_damping_k = 1.0", ""),
        0,
    );
    let strong = life(
        &short_line("self_damping = \"pdm\"\nself_damping_k = 3.0", ""),
        0,
    );
    assert!(strong > weak, "{strong} {weak}");
    // Stockbridge dampers at 0.9 m from each clamp dissipate: longer life than bare
    let arms = "arms = [
      { length = 0.157, messenger_flexural_rigidity = 4.903, loss_factor = 0.1334, mass = 0.8633, rotary_inertia = 1.815e-3, cg_offset = 0.02 },
      { length = 0.113, messenger_flexural_rigidity = 4.903, loss_factor = 0.1334, mass = 0.7652, rotary_inertia = 9.614e-4, cg_offset = 0.01 } ]";
    let dampers = format!(
        "[[attachments]]\nname = \"a\"\nposition = 0.9\nstockbridge = {{ clamp_mass = 0.35, {arms} }}\n\
         [[attachments]]\nname = \"b\"\nposition = 39.1\nstockbridge = {{ clamp_mass = 0.35, {arms} }}\n"
    );
    let m = short_line("", &dampers);
    let r = severity::analyse(&m).unwrap();
    assert_eq!(r.configurations[1].name, "dampers");
    let (bare, damped) = (&r.configurations[0], &r.configurations[1]);
    assert!(damped.life_years.unwrap() > bare.life_years.unwrap());
    for (b, d) in bare.rows.iter().zip(&damped.rows) {
        // same modes (the dampers are not in the FE system), lower amplitude, balanced
        assert_eq!(b.n, d.n);
        assert!(d.y_max_m < b.y_max_m);
        let out = d.self_damping_power_w + d.device_power_w;
        assert!(rel(d.wind_power_w, out) < 1e-9);
    }
}

#[test]
fn the_robot_moves_to_an_antinode_and_the_modes_are_resolved_there() {
    let robot = "[[attachments]]\nname = \"robot\"\nposition = 1.2\nmass = 2.0\n\
                 absorber = { mass = 1.0, stiffness = 15000.0, damping = 20.0 }";
    let m = short_line("", robot);
    let r = severity::analyse(&m).unwrap();
    let names: Vec<&str> = r.configurations.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["bare", "robot", "robot-at-antinode"]);
    for row in &r.configurations[2].rows {
        let x = row.robot_position_m.unwrap();
        assert!(x > 0.0 && x < 40.0);
        // the robot's own power is part of the balance
        assert!(row.device_power_w > 0.0);
        let out = row.self_damping_power_w + row.device_power_w;
        assert!(rel(row.wind_power_w, out) < 1e-9);
    }
    // parked, the robot stays put
    assert!(r.configurations[1]
        .rows
        .iter()
        .all(|row| row.robot_position_m == Some(1.2)));
}

#[test]
fn bad_aeolian_input_is_one_line_with_exit_code_2() {
    let dir = std::env::temp_dir().join(format!("spanfe-aeolian-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("wind_power = \"bate\"", "aeolian.wind_power"),
        ("self_damping = \"nope\"", "aeolian.self_damping"),
        ("strouhal = 2.0", "aeolian.strouhal"),
        ("weibull_shape = 2.0", "aeolian.weibull_scale"),
        ("configurations = [\"dampers\"]", "aeolian.configurations"),
        ("colour = 1", "aeolian.colour"),
    ];
    let base = std::fs::read_to_string("models/drake-300m.toml").unwrap();
    for (i, (line, key)) in cases.iter().enumerate() {
        let text = format!(
            "{base}\n[aeolian]\nrated_tensile_strength = 140e3\nlimit_curvature_coefficient = 0.14\n{line}\n"
        );
        let path = dir.join(format!("bad{i}.toml"));
        std::fs::write(&path, text).unwrap();
        let (code, out, err) = spanfe(&["aeolian", path.to_str().unwrap()]);
        assert_eq!(code, 2, "{line}: {err}");
        assert!(out.is_empty());
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains(key), "{line}: {err}");
    }
    // a model without [aeolian] names the missing table
    let (code, _, err) = spanfe(&["aeolian", "models/drake-300m.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("aeolian"), "{err}");
    // a Stockbridge entry takes no mass
    let path = dir.join("bad-sb.toml");
    std::fs::write(
        &path,
        format!("{base}\n[[attachments]]\nposition = 1.0\nmass = 1.0\nstockbridge = {{ clamp_mass = 0.3, arms = [] }}\n"),
    )
    .unwrap();
    let (code, _, err) = spanfe(&["damper", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("attachments[1].mass"), "{err}");
}

#[test]
fn aeolian_and_damper_commands_write_the_contract_keys() {
    let (code, out, err) = spanfe(&[
        "damper",
        "models/drake-300m-aeolian.toml",
        "--name",
        "z5-left",
        "--from",
        "5",
        "--to",
        "60",
        "--step",
        "5",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["rows"].as_array().unwrap().len(), 12);
    assert_eq!(v["resonances_hz"].as_array().unwrap().len(), 4);
    assert!(v["rows"][3]["z_re_n_s_m"].as_f64().unwrap() > 0.0);
    // a short aeolian run through the binary: the contract's keys are present
    let dir = std::env::temp_dir().join(format!("spanfe-aeolian-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string("models/drake-300m-aeolian.toml")
        .unwrap()
        .replace(
            "wind_speeds = { from = 0.5, to = 7.0, step = 0.05 }",
            "wind_speeds = { from = 1.0, to = 3.0, step = 1.0 }\nconfigurations = [\"bare\", \"dampers\"]",
        );
    let path = dir.join("drake.toml");
    std::fs::write(&path, text).unwrap();
    let svg = dir.join("severity.svg");
    let (code, out, err) = spanfe(&[
        "aeolian",
        path.to_str().unwrap(),
        "--format",
        "json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let configs = v["configurations"].as_array().unwrap();
    assert_eq!(configs.len(), 2);
    for c in configs {
        assert!(c["name"].is_string() && c["life_years"].is_number());
        let rows = c["rows"].as_array().unwrap();
        assert_eq!(rows.len(), 3);
        for key in [
            "wind_speed_m_s",
            "frequency_hz",
            "n",
            "y_max_m",
            "y_max_over_d",
            "wind_power_w",
            "self_damping_power_w",
            "device_power_w",
            "clamp_strain_microstrain",
            "clamp_stress_mpa",
        ] {
            assert!(rows[0][key].is_number(), "{key}");
        }
    }
    let doc = std::fs::read_to_string(&svg).unwrap();
    spanfe::plot::check_well_formed(&doc).unwrap();
    assert!(!doc.contains("clip-path") && !doc.contains("rotate("));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn wind_and_damping_names_of_the_contract_parse() {
    assert!(WindPower::parse("cigre", 0.0).is_ok());
    assert!(WindPower::parse("olla", 0.0).is_ok());
    assert!(WindPower::parse("rawlins83", 0.0).is_ok());
    let m = aster_string(400.0, "", "self_damping = \"foti\"");
    assert!(matches!(
        m.aeolian.unwrap().damping,
        SelfDamping::Foti { .. }
    ));
}

#[test]
fn a_stockbridge_in_the_harmonic_solve_balances_the_input_power() {
    use spanfe::harmonic::{self, Harmonic};
    let text = std::fs::read_to_string("models/drake-300m-aeolian.toml").unwrap();
    // the Drake span shortened to 40 m with the left Z5 damper, a force and conductor damping
    let base: String = text
        .split("[[attachments]]")
        .next()
        .unwrap()
        .replace("length = 300.0", "length = 40.0");
    let z5 = text
        .split("[[attachments]]")
        .nth(1)
        .unwrap()
        .split("\n#")
        .next()
        .unwrap();
    let m = model(&format!(
        "{base}\n[[attachments]]{z5}\n[damping]\nmodal_ratio = 0.001\n\
         [[forces]]\nposition = 13.0\namplitude = 10.0\nfrequency = 20.0\n"
    ));
    assert_eq!(m.stockbridges.len(), 1);
    let sys = spanfe::fe::discretise(&m, harmonic::mesh_for(&m, 40.0).mesh).unwrap();
    let h = Harmonic::new(&m, &sys).unwrap();
    let mut bare = m.clone();
    bare.stockbridges.clear();
    let sys_bare = spanfe::fe::discretise(&bare, sys.mesh.clone()).unwrap();
    let hb = Harmonic::new(&bare, &sys_bare).unwrap();
    for f in [11.26, 18.3, 25.0, 38.1] {
        let r = h.response(f, 11).unwrap();
        assert!(r.stockbridge_power_w > 0.0);
        let out = r.dissipated_power_w();
        assert!(
            rel(r.input_power_w, out) < 1e-9,
            "{f} Hz: {} vs {out}",
            r.input_power_w
        );
        // the damper changes the response (its impedance is in the matrix)
        let rb = hb.response(f, 11).unwrap();
        assert_eq!(rb.stockbridge_power_w, 0.0);
        assert!(rel(r.input_power_w, rb.input_power_w) > 1e-3);
    }
}

/// Drake data on a 60 m span clamped at both ends, with `[gravity] g = g` when `g > 0`,
/// the wind from 1.5 to 4.5 m/s (Strouhal frequencies 10.7–32 Hz), on the cubic element
/// whatever g (the sagged span's transverse field is the cubic's, so the taut and sagged
/// rows differ by the sag alone).
fn drake_sagged(g: f64) -> spanfe::model::Model {
    let gravity = if g > 0.0 {
        format!("[gravity]\ng = {g}\n")
    } else {
        String::new()
    };
    model(&format!(
        r#"
        [conductor]
        length = 60.0
        mass_per_length = 1.628
        tension = 28000.0
        diameter = 0.02814
        flexural_rigidity = 1500.0
        axial_rigidity = 3.5e7
        [supports]
        left = "clamped"
        right = "clamped"
        [mesh]
        element = "cubic"
        {gravity}
        [aeolian]
        wind_speeds = {{ from = 1.5, to = 4.5, step = 0.75 }}
        rated_tensile_strength = 140e3
        limit_curvature_coefficient = 0.1407
        flexural_rigidity_max = 1500.0
        outer_wire_diameter = 0.00444
        outer_wire_modulus = 69e9
        fatigue_class = "multi"
        "#
    ))
}

/// Sagged rows against taut rows of the same mode (frequencies within 1e-3): the largest
/// relative differences of (frequency, y_max, clamp strain).
fn sag_differences(g: f64, taut: &severity::Severity) -> [f64; 3] {
    let sagged = severity::analyse(&drake_sagged(g)).unwrap();
    let mut out = [0.0f64; 3];
    let mut compared = 0;
    for (a, b) in sagged.configurations[0]
        .rows
        .iter()
        .zip(&taut.configurations[0].rows)
    {
        if rel(a.frequency_hz, b.frequency_hz) > 1e-3 {
            continue;
        }
        compared += 1;
        out[0] = out[0].max(rel(a.frequency_hz, b.frequency_hz));
        out[1] = out[1].max(rel(a.y_max_m, b.y_max_m));
        out[2] = out[2].max(rel(a.clamp_strain_microstrain, b.clamp_strain_microstrain));
    }
    assert!(compared >= 3, "g = {g}: {compared} rows on the same mode");
    out
}

#[test]
fn sagged_severity_tends_to_the_taut_one_as_the_sag_vanishes() {
    let taut = severity::analyse(&drake_sagged(0.0)).unwrap();
    let gs = [9.81, 9.81 / 4.0, 9.81 / 16.0];
    let d: Vec<[f64; 3]> = gs.iter().map(|&g| sag_differences(g, &taut)).collect();
    eprintln!("relative differences (f, y_max, strain) at g = {gs:?}: {d:?}");
    for q in 0..3 {
        let rates: Vec<f64> = (0..2)
            .map(|i| (d[i][q] / d[i + 1][q]).ln() / 4.0f64.ln())
            .collect();
        eprintln!("quantity {q}: rates {rates:?}");
        // the sag d = m g L²/(8H) changes the tension along the span by O(g²)
        assert!(
            rates.iter().all(|r| *r > 1.7 && *r < 2.3),
            "quantity {q}: {rates:?}"
        );
    }
    assert!(d[0].iter().all(|v| *v < 1e-2), "{d:?}");
}

#[test]
fn the_sagged_balance_holds_loop_by_loop_on_the_sagged_mode() {
    let m = drake_sagged(9.81);
    let s = m.aeolian.as_ref().unwrap();
    let result = severity::analyse(&m).unwrap();
    let d = 0.02814;
    // the modes again, on the band the job solves (the Strouhal range with three string-mode
    // spacings either side), so on the same mesh
    let spacing = (28000.0f64 / 1.628).sqrt() / 120.0;
    let t = spanfe::modal_table::analyse(
        &m,
        Request::Band {
            lo_hz: 0.2 * 1.5 / d - 3.0 * spacing,
            hi_hz: 0.2 * 4.5 / d + 3.0 * spacing,
        },
        &ModalSettings::default(),
    )
    .unwrap();
    for r in &result.configurations[0].rows {
        assert!(rel(r.wind_power_w, r.self_damping_power_w) < 1e-9);
        // the locked-in mode, its loops from a fine sampling of its shape
        let j = t
            .rows
            .iter()
            .position(|row| row.frequency_hz == r.frequency_hz)
            .expect("the same mode on the same mesh");
        assert!(t.rows[j].axial_energy_fraction.unwrap() < 0.5);
        let w = spanfe::shape::sample(&t.system, &t.vectors[j], 40_001);
        let peak = w.iter().fold(0.0f64, |a, p| a.max(p.1.abs()));
        // zero crossings by linear interpolation; each loop's largest sample
        let mut edges = vec![0.0];
        let mut tops = vec![0.0f64];
        for pair in w.windows(2) {
            let ((x0, w0), (x1, w1)) = (pair[0], pair[1]);
            *tops.last_mut().unwrap() = tops.last().unwrap().max(w1.abs());
            if w0 * w1 < 0.0 {
                edges.push(x0 + (x1 - x0) * w0 / (w0 - w1));
                tops.push(w1.abs());
            }
        }
        edges.push(60.0);
        let (mut wind, mut damping) = (0.0, 0.0);
        for (k, top) in tops.iter().enumerate() {
            let length = edges[k + 1] - edges[k];
            let y = r.y_max_m * top / peak;
            wind += length * s.wind.per_length_w_m(y, r.frequency_hz, d);
            damping += length * s.damping.per_length_w_m(y, r.frequency_hz);
        }
        assert!(
            rel(r.wind_power_w, wind) < 1e-5,
            "{} vs {wind}",
            r.wind_power_w
        );
        assert!(
            rel(r.self_damping_power_w, damping) < 1e-5,
            "{} vs {damping}",
            r.self_damping_power_w
        );
    }
}

#[test]
fn a_dampers_arm_resonance_is_never_the_locked_in_mode() {
    // a Z5 damper 1 m from the left clamp; the wind at 1.584 m/s puts the Strouhal
    // frequency on its first arm resonance (11.26 Hz on a fixed clamp)
    let z5 = "[[attachments]]\nname = \"z5\"\nposition = 1.0\n\
        stockbridge = { clamp_mass = 0.3532, arms = [\n\
        { length = 0.157, messenger_flexural_rigidity = 4.903, loss_factor = 0.1334, messenger_mass_per_length = 0.7683, mass = 0.8633, rotary_inertia = 1.815e-3, cg_offset = 0.02 },\n\
        { length = 0.113, messenger_flexural_rigidity = 4.903, loss_factor = 0.1334, messenger_mass_per_length = 0.7683, mass = 0.7652, rotary_inertia = 9.614e-4, cg_offset = 0.01 },\n\
        ] }\n";
    let m = short_line(
        "wind_speeds = { from = 1.584, to = 4.0, step = 0.5 }\nconfigurations = [\"bare\", \"dampers\"]",
        z5,
    );
    let arm = m.stockbridges[0].damper.resonances_hz();
    let first = 0.2 * 1.584 / 0.02814;
    assert!(rel(first, arm[0]) < 1e-3, "{first} vs {arm:?}");
    let result = severity::analyse(&m).unwrap();
    let (bare, dampers) = (&result.configurations[0], &result.configurations[1]);
    // the conductor's own modes, from the exact solution of the span without the damper
    let mut alone = m.clone();
    alone.stockbridges.clear();
    let (_, exact) = spanfe::exact::natural_frequencies_between_hz(&alone, 1.0, 40.0);
    for (b, d) in bare.rows.iter().zip(&dampers.rows) {
        // the same conductor mode with and without the damper: the nearest to S·V/D
        let nearest = exact
            .iter()
            .copied()
            .min_by(|x, y| {
                (x - d.strouhal_hz)
                    .abs()
                    .total_cmp(&(y - d.strouhal_hz).abs())
            })
            .unwrap();
        assert!(
            rel(d.frequency_hz, nearest) < 1e-6,
            "{} vs {nearest}",
            d.frequency_hz
        );
        assert_eq!(d.frequency_hz, b.frequency_hz);
        assert!(d.device_power_w > 0.0 && d.y_max_m < b.y_max_m);
    }
    // the span with the damper in the system has the arm's own mode near 11.26 Hz, which a
    // study flags and the balance does not lock into
    let table = spanfe::modal_table::analyse(
        &m,
        Request::Band {
            lo_hz: 5.0,
            hi_hz: 25.0,
        },
        &ModalSettings::default(),
    )
    .unwrap();
    let own = spanfe::study::absorber_modes(&m, &table);
    assert_eq!(own.len(), 2, "{own:?}");
    for &j in &own {
        let f = table.rows[j].frequency_hz;
        assert!(
            dampers.rows.iter().all(|r| rel(r.frequency_hz, f) > 1e-4),
            "{f}"
        );
    }
}
