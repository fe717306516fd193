//! Gravity prestress: the sagged static state against the catenary, the parabola and the
//! tensioned beam; the in-plane modes about it against Irvine's theory; and the checks that
//! keep the linearisation honest (tangent = derivative, no rigid-body mode, taut limit).

mod common;

use common::{rel, spanfe};
use spanfe::frame;
use spanfe::mesh::Mesh;
use spanfe::modal::{self, Method, Request, Settings};
use spanfe::modal_table;
use spanfe::model::Model;
use spanfe::statics::{self, closed_form, StaticSettings};
use std::f64::consts::PI;

/// A sagging span: `[gravity]` with `g`, EA `ea` (N), EI `ei` (N m²), equal ends.
#[allow(clippy::too_many_arguments)]
fn cable(l: f64, m: f64, h: f64, ea: f64, ei: f64, g: f64, ends: &str, extra: &str) -> Model {
    common::model(&format!(
        "[conductor]\nlength = {l}\nmass_per_length = {m}\ntension = {h}\nflexural_rigidity = {ei}\n\
         axial_rigidity = {ea}\n[supports]\nleft = \"{ends}\"\nright = \"{ends}\"\n\
         [gravity]\ng = {g}\n{extra}"
    ))
}

/// The `[mesh]` line of a test that measures the cubic frame element itself (its orders and
/// constants; the quintic's are in tests/sagged_quintic.rs).
const CUBIC: &str = "[mesh]\nelement = \"cubic\"\n";

fn solve(model: &Model, elements: usize) -> statics::StaticState {
    let mesh = Mesh::with_breakpoints(
        model.conductor.length_m,
        &spanfe::mesh::breakpoints(model),
        elements,
    );
    statics::solve(model, mesh, &StaticSettings::default()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn midspan_sag_is_the_elastic_catenary_from_0_1_to_5_percent_sag() {
    // a pure cable (EI = 0): the exact reference is the elastic catenary
    let (l, m, g, ea) = (100.0, 1.5, 9.81, 2.0e9);
    println!("sag/span   FE sag [m]      vs elastic cat.  vs catenary  vs parabola");
    for r in [0.001, 0.002, 0.005, 0.01, 0.02, 0.05] {
        let h = m * g * l / (8.0 * r);
        let state = solve(&cable(l, m, h, ea, 0.0, g, "pinned", CUBIC), 400);
        let fe = state.midspan_sag_m();
        let w0 = m * (1.0 + h / ea) * g; // weight per unstretched length
        let (elastic, l0) = closed_form::elastic_catenary(w0, l, h, ea);
        let cat = closed_form::catenary_sag_m(m, g, l, h);
        let par = closed_form::parabolic_sag_m(m, g, l, h);
        println!(
            "{:6.3} %  {fe:.10}  {:+.2e}        {:+.2e}    {:+.2e}",
            100.0 * r,
            fe / elastic - 1.0,
            fe / cat - 1.0,
            fe / par - 1.0
        );
        // 400 elements; the error falls as h⁴ (checked below) and grows as (d/L)²
        assert!(rel(fe, elastic) < 1e-11, "r = {r}: {fe} vs {elastic}");
        assert!(
            rel(state.unstretched_length_m(), l0) < 1e-8,
            "unstretched length {} vs {l0}",
            state.unstretched_length_m()
        );
        assert!(rel(state.horizontal_tension_n, h) < 1e-10);
        // the tension grows towards the supports as H/cos θ
        let t_end = state.element_tension_n[0];
        let t_mid = state.at_horizontal(0.5 * l).tension_n;
        assert!(t_end > t_mid && rel(t_mid, h) < 1e-3 && t_end < h * 1.02);
    }
    // fourth-order convergence to the exact curve (a linear axial force per element; the
    // quintic frame element's, h⁶, is in tests/sagged_quintic.rs)
    let h = m * g * l / (8.0 * 0.05);
    let model = cable(l, m, h, ea, 0.0, g, "pinned", CUBIC);
    let (elastic, _) = closed_form::elastic_catenary(m * (1.0 + h / ea) * g, l, h, ea);
    let errors: Vec<f64> = [25, 50, 100]
        .iter()
        .map(|&n| rel(solve(&model, n).midspan_sag_m(), elastic))
        .collect();
    println!("5 % sag, 25/50/100 elements: errors {errors:?}");
    for w in errors.windows(2) {
        assert!((w[0] / w[1]).log2() > 3.5, "{errors:?}");
    }
}

#[test]
fn with_the_tension_held_the_sag_is_the_catenary_for_any_ea_not_the_parabola() {
    // equilibrium alone fixes a cable's shape for a given H and weight per current length;
    // EA only sets how much unstretched conductor it takes
    let (l, m, g) = (100.0, 1.5, 9.81);
    for r in [0.01, 0.02, 0.05] {
        let h = m * g * l / (8.0 * r);
        let cat = closed_form::catenary_sag_m(m, g, l, h);
        let par = closed_form::parabolic_sag_m(m, g, l, h);
        let mut lengths = Vec::new();
        for ratio in [1e3, 1e5, 1e7] {
            let ea = ratio * h;
            let state = solve(&cable(l, m, h, ea, 0.0, g, "pinned", ""), 400);
            let fe = state.midspan_sag_m();
            let (elastic, _) = closed_form::elastic_catenary(m * (1.0 + h / ea) * g, l, h, ea);
            println!(
                "sag/span {:.0} %, EA/H = {ratio:.0e}: FE vs catenary {:+.2e}, parabola vs catenary {:+.2e}",
                100.0 * r,
                fe / cat - 1.0,
                par / cat - 1.0
            );
            assert!(rel(fe, elastic) < 1e-9);
            // stretch makes the weight per current length vary by (T − H)/EA ≈ (H/EA)θ²/2
            assert!(rel(fe, cat) < 2.5e-7 + 0.25 * (4.0 * r).powi(2) / ratio);
            assert!(rel(fe, cat) < 2e-3 * rel(par, cat));
            lengths.push(state.unstretched_length_m());
        }
        // a stiffer conductor needs more unstretched length for the same sag
        assert!(lengths[0] < lengths[1] && lengths[1] < lengths[2]);
    }
}

#[test]
fn a_tensioned_beam_sags_less_than_the_cable_as_the_beam_formula_says() {
    // pinned tensioned beam under uniform q: w(L/2) = qL²/8H − (qEI/H²)(1 − sech(kL/2))
    let (l, m, h, ei, g) = (7.32, 0.3493, 872.0, 149.86, 9.81);
    let state = solve(&cable(l, m, h, 1.1563e7, ei, g, "pinned", ""), 400);
    let q = m * g;
    let k = (h / ei).sqrt();
    let beam = q * l * l / (8.0 * h) - q * ei / (h * h) * (1.0 - 1.0 / (0.5 * k * l).cosh());
    let fe = state.midspan_sag_m();
    println!(
        "bench: FE {fe:.8} m, tensioned beam {beam:.8} m, parabola {:.8} m",
        q * l * l / (8.0 * h)
    );
    // sag/span 0.35 %: geometric effects of order (4d/L)²/12 ≈ 2e-5 remain
    assert!(rel(fe, beam) < 1e-4, "{fe} vs {beam}");
    assert!(fe < 0.98 * q * l * l / (8.0 * h));
}

#[test]
fn a_point_weight_follows_shallow_cable_theory_and_the_reactions_balance() {
    let (l, m, h, g) = (60.0, 1.0, 30000.0, 9.81);
    let (a, p_mass) = (15.0, 20.0);
    let model = cable(
        l,
        m,
        h,
        3e9,
        0.0,
        g,
        "pinned",
        &format!("[[attachments]]\nname = \"ball\"\nposition = {a}\nmass = {p_mass}\n"),
    );
    let state = solve(&model, 480);
    let p = p_mass * g;
    // shallow cable: w(a) = q a(L − a)/2H + P a(L − a)/(H L)
    let shallow = m * g * a * (l - a) / (2.0 * h) + p * a * (l - a) / (h * l);
    let at = state.attachment(0);
    println!(
        "sag at the weight {:.6} m, shallow theory {shallow:.6} m",
        at.sag_m
    );
    assert!(rel(at.sag_m, shallow) < 2e-3);
    let [left, right] = state.reactions;
    assert!(rel(left.horizontal_n, h) < 1e-10 && rel(right.horizontal_n, h) < 1e-9);
    assert!(rel(left.vertical_n + right.vertical_n, state.total_weight_n) < 1e-10);
    // moments about the right support: V_left L = weight lever arms
    let conductor = state.total_weight_n - p;
    let v_left = (conductor * 0.5 * l + p * (l - a)) / l;
    assert!(
        rel(left.vertical_n, v_left) < 2e-3,
        "{} vs {v_left}",
        left.vertical_n
    );
    // the slope jumps at a point weight of a cable by P/H; the C¹ element sees its mean
    assert!(at.slope.abs() < 0.5 * p / h + (m * g * l / h));
    assert!(state.max_sag().sag_m >= at.sag_m);
}

/// Frequencies and symmetry (true: symmetric about midspan) of the lowest `n` modes.
fn in_plane_modes(model: &Model, n: usize) -> Vec<(f64, bool)> {
    let table = modal_table::analyse(model, Request::Lowest(n), &Settings::default())
        .unwrap_or_else(|e| panic!("{e}"));
    let sys = &table.system;
    let nodes = sys.mesh.x.len();
    table
        .rows
        .iter()
        .zip(&table.vectors)
        .map(|(r, v)| {
            let w = |i: usize| sys.dofs.w[i].map_or(0.0, |d| v[d]);
            let (mut even, mut odd) = (0.0, 0.0);
            for i in 0..nodes {
                even += (w(i) + w(nodes - 1 - i)).powi(2);
                odd += (w(i) - w(nodes - 1 - i)).powi(2);
            }
            (r.frequency_hz, even > odd)
        })
        .collect()
}

#[test]
fn first_symmetric_in_plane_mode_follows_irvine_from_lambda2_0_1_to_100() {
    // pure cable, EA/H = 1e5, sag set through g; ω̄ = ωL/√(H/m)
    let (l, m, h, ea): (f64, f64, f64, f64) = (100.0, 1.0, 1.0e4, 1.0e9);
    let scale = 2.0 * PI * l / (h / m).sqrt();
    println!("    λ²      FE ω̄1       Irvine      diff");
    let mut worst = 0.0f64;
    for target in [
        0.1,
        0.5,
        1.0,
        4.0,
        10.0,
        20.0,
        30.0,
        4.0 * PI * PI,
        50.0,
        70.0,
        100.0,
    ] {
        let g = h / (m * l) * (target * h / ea).sqrt();
        let lambda2 = closed_form::irvine_lambda_squared(m, g, l, h, ea);
        let model = cable(l, m, h, ea, 0.0, g, "pinned", "[mesh]\nelements = 200\n");
        let modes = in_plane_modes(&model, 3);
        let irvine = closed_form::irvine_symmetric_root(lambda2, 1);
        let fe = if (target - 4.0 * PI * PI).abs() < 1e-9 {
            // the crossover: the symmetric and antisymmetric modes coincide at ω̄ = 2π
            assert!((irvine - 2.0 * PI).abs() < 2e-3 * 2.0 * PI);
            for (f, _) in &modes[..2] {
                assert!(rel(f * scale, 2.0 * PI) < 5e-3, "crossover: {}", f * scale);
            }
            modes[..2]
                .iter()
                .map(|(f, _)| f * scale)
                .min_by(|a, b| (a - irvine).abs().total_cmp(&(b - irvine).abs()))
                .unwrap()
        } else {
            modes
                .iter()
                .find(|(_, sym)| *sym)
                .expect("a symmetric mode")
                .0
                * scale
        };
        let d = fe / irvine - 1.0;
        println!("{lambda2:8.3}  {fe:10.6}  {irvine:10.6}  {d:+.2e}");
        worst = worst.max(d.abs());
        assert!(d.abs() < 5e-3, "λ² = {lambda2}: FE {fe} vs Irvine {irvine}");
    }
    println!("largest difference {worst:.2e}");
}

#[test]
fn antisymmetric_modes_are_unchanged_by_sag_and_symmetric_ones_are_raised() {
    // λ² = 100 (d/L ≈ 0.4 %): Irvine's antisymmetric in-plane modes are the taut string's
    let (l, m, h, ea): (f64, f64, f64, f64) = (100.0, 1.0, 1.0e4, 1.0e9);
    let g = h / (m * l) * (100.0 * h / ea).sqrt();
    let sagged = cable(l, m, h, ea, 0.0, g, "pinned", "[mesh]\nelements = 200\n");
    let modes = in_plane_modes(&sagged, 6);
    let taut = spanfe::analytic::string_frequency_hz(1, l, h, m);
    let anti: Vec<f64> = modes.iter().filter(|(_, s)| !*s).map(|(f, _)| *f).collect();
    let sym: Vec<f64> = modes.iter().filter(|(_, s)| *s).map(|(f, _)| *f).collect();
    assert!(anti.len() >= 2 && !sym.is_empty());
    for (k, f) in anti.iter().enumerate() {
        let want = 2.0 * (k + 1) as f64 * taut;
        println!(
            "antisymmetric {}: {f:.8} Hz vs taut {want:.8} Hz ({:+.1e})",
            k + 1,
            f / want - 1.0
        );
        // what remains is of order (d/L)²: the sagged arc's extra mass per chord length
        // and the axial motion that keeps the elements unstretched
        let d_over_l = closed_form::parabolic_sag_m(m, g, l, h) / l;
        assert!(rel(*f, want) < 8.0 * d_over_l * d_over_l);
    }
    assert!(
        sym[0] > 1.3 * taut,
        "Irvine's effect raises the first symmetric mode"
    );
}

#[test]
fn vanishing_sag_recovers_the_taut_frequencies_and_a_stiff_conductor_the_inextensible_limit() {
    // g → 0: λ² → 0 and every in-plane mode is the taut span's (with its bending)
    let (l, m, h, ei) = (7.32, 0.3493, 872.0, 149.86);
    let extra = "[mesh]\nelements = 120\n";
    let sagged = cable(l, m, h, 1.1563e7, ei, 1e-6, "pinned", extra);
    let mut taut = sagged.clone();
    taut.gravity = None;
    // the sagged span's transverse field is its frame element's: compare like with like
    taut.mesh.element = Some(spanfe::mesh::element_of(&sagged));
    let fs: Vec<f64> = in_plane_modes(&sagged, 6).iter().map(|p| p.0).collect();
    let ft: Vec<f64> = in_plane_modes(&taut, 6).iter().map(|p| p.0).collect();
    for (a, b) in fs.iter().zip(&ft) {
        assert!(rel(*a, *b) < 1e-8, "{a} vs {b}");
    }
    // EA → ∞ at a fixed sag: λ² → ∞ and the symmetric mode tends to tan(ω̄/2) = ω̄/2,
    // ω̄ = 8.9868 (Irvine's inextensible cable), the antisymmetric stays at 2π
    let (l, m, h) = (100.0, 1.0, 1.0e4);
    let g = 8.0 * 0.01 * h / (m * l); // d/L = 1 %
    let scale = 2.0 * PI * l / (h / m).sqrt();
    let mut previous = 0.0;
    for ea in [1e8, 1e9, 1e10, 1e11] {
        let model = cable(l, m, h, ea, 0.0, g, "pinned", "[mesh]\nelements = 200\n");
        let lambda2 = closed_form::irvine_lambda_squared(m, g, l, h, ea);
        let modes = in_plane_modes(&model, 3);
        let sym = modes.iter().find(|p| p.1).unwrap().0 * scale;
        let anti = modes.iter().find(|p| !p.1).unwrap().0 * scale;
        let irvine = closed_form::irvine_symmetric_root(lambda2, 1);
        println!(
            "EA/H = {:.0e}: λ² = {lambda2:.1}, ω̄ sym {sym:.5} (Irvine {irvine:.5}), anti {anti:.5}",
            ea / h
        );
        assert!(rel(sym, irvine) < 5e-3);
        // unchanged to within the (d/L)² effects Irvine's theory leaves out
        assert!(rel(anti, 2.0 * PI) < 8.0 * 0.01f64.powi(2));
        assert!(sym > previous);
        previous = sym;
    }
    assert!(rel(previous, 2.0 * 4.493_409_457_909_064) < 2e-3);
}

#[test]
fn the_tangent_is_the_derivative_of_the_internal_force_at_a_sagged_state() {
    let model = cable(300.0, 1.628, 28000.0, 3.5e7, 1500.0, 9.81, "clamped", "");
    let state = solve(&model, 300);
    let sec = state.section;
    // the element with the steepest slope, and one at midspan
    for e in [1usize, 150] {
        let h = state.mesh.element_length(e);
        let (a, b) = (state.nodes[e], state.nodes[e + 1]);
        let q = [a[0], a[1], a[2], b[0], b[1], b[2]];
        let d = [1e-3, -2e-2, 3e-3, 2e-3, 1.5e-2, -1e-3];
        let k = frame::evaluate(h, &q, &sec, true).tangent.unwrap();
        let f0 = frame::evaluate(h, &q, &sec, false).force;
        let steps = [1.0, 0.5, 0.25, 0.125];
        let rem: Vec<f64> = steps
            .iter()
            .map(|&s| {
                let qs: frame::Vector6 = std::array::from_fn(|i| q[i] + s * d[i]);
                let f = frame::evaluate(h, &qs, &sec, false).force;
                (0..6)
                    .map(|i| {
                        let kd: f64 = (0..6).map(|j| k[i][j] * d[j]).sum();
                        (f[i] - f0[i] - s * kd).powi(2)
                    })
                    .sum::<f64>()
                    .sqrt()
            })
            .collect();
        let order = (rem[2] / rem[3]).log2();
        println!("element {e}: Taylor remainders {rem:?}, order {order:.3}");
        assert!((order - 2.0).abs() < 0.05, "element {e}: {rem:?}");
        // and the quadratic form of the linearisation is dᵀKd
        let quad: f64 = (0..6)
            .map(|i| d[i] * (0..6).map(|j| k[i][j] * d[j]).sum::<f64>())
            .sum();
        assert!(rel(frame::tangent_energy(h, &q, &sec, &d), quad) < 1e-9);
    }
}

#[test]
fn the_sagged_system_has_no_rigid_body_mode_and_both_solvers_agree() {
    for ends in ["pinned", "clamped"] {
        let model = cable(
            50.0,
            1.2,
            9000.0,
            2.0e7,
            20.0,
            9.81,
            ends,
            "[mesh]\nelements = 30\n[[attachments]]\nposition = 20.0\nmass = 2.0\nabsorber = { mass = 1.0, stiffness = 400.0 }\n",
        );
        let mesh = Mesh::with_breakpoints(50.0, &[20.0], 30);
        let (sys, _) = spanfe::fe::discretise_with_state(&model, mesh).unwrap();
        assert!(!sys.dofs.u.is_empty());
        // the band the numbering promises: (u, w, θ) per node and the element's interior
        // (the cubic's axial bubble; the quintic's three axial and two transverse
        // bubbles), plus the absorber
        let band = match sys.dofs.element {
            spanfe::element::Kind::Cubic => 7,
            spanfe::element::Kind::Quintic => 11,
        };
        assert!(sys.k.pattern().half_bandwidth() <= band);
        let dense = modal::solve(
            &sys,
            Request::Lowest(8),
            &Settings {
                method: Method::Dense,
                ..Settings::default()
            },
        )
        .unwrap();
        let lanczos = modal::solve(
            &sys,
            Request::Lowest(8),
            &Settings {
                method: Method::Lanczos,
                ..Settings::default()
            },
        )
        .unwrap();
        let f1 = dense.modes[0].frequency_hz();
        // nothing near zero: the lowest is a physical mode, not a free motion
        let string = spanfe::analytic::string_frequency_hz(1, 50.0, 9000.0, 1.2);
        assert!(f1 > 0.5 * string, "{ends}: lowest {f1} Hz");
        assert_eq!(
            modal::count_below(&sys, modal::lambda_of_hz(0.1 * f1))
                .unwrap()
                .0,
            0
        );
        for (a, b) in dense.modes.iter().zip(&lanczos.modes) {
            assert!(rel(a.frequency_hz(), b.frequency_hz()) < 1e-9);
            assert!(a.residual < 1e-10 && b.residual < 1e-10);
        }
        // the Rayleigh quotient's energy form is vᵀKv
        let v: Vec<f64> = (0..sys.len())
            .map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0)
            .collect();
        assert!(rel(sys.stiffness_energy(&v), sys.k.bilinear(&v, &v)) < 1e-10);
    }
}

#[test]
fn bench_with_gravity_has_irvine_lambda2_near_11_and_a_raised_first_mode() {
    let model = Model::from_file(std::path::Path::new("models/bench-final-gravity.toml")).unwrap();
    let c = &model.conductor;
    let lambda2 = closed_form::irvine_lambda_squared(
        c.mass_per_length_kg_m,
        9.81,
        c.length_m,
        c.tension_n,
        c.axial_rigidity_n.unwrap(),
    );
    assert!((10.5..11.5).contains(&lambda2), "λ² = {lambda2}");
    let modes = in_plane_modes(&model, 5);
    let taut = spanfe::analytic::pinned_beam_frequency_hz(
        1,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    );
    println!("bench, in-plane about the sag: {modes:?}; taut f1 {taut}");
    assert!(modes[0].1 && modes[0].0 > 1.2 * taut);
    // mode 2 is antisymmetric: the taut beam's to within (d/L)² effects
    let f2 = spanfe::analytic::pinned_beam_frequency_hz(
        2,
        c.length_m,
        c.tension_n,
        c.flexural_rigidity_nm2,
        c.mass_per_length_kg_m,
    );
    assert!(!modes[1].1 && rel(modes[1].0, f2) < 2e-4);
}

#[test]
fn drake_static_state_converges_in_few_iterations() {
    let model = cable(300.0, 1.628, 28000.0, 3.5e7, 1500.0, 9.81, "clamped", "");
    let choice = spanfe::mesh::choose(&model, 150.0);
    let state = statics::solve(&model, choice.mesh, &StaticSettings::default()).unwrap();
    println!(
        "Drake: {} elements, {} iterations, residuals {:?}",
        state.mesh.elements(),
        state.iterations,
        state.history.iter().map(|r| r.residual).collect::<Vec<_>>()
    );
    assert!(state.iterations <= 6);
    assert_eq!(state.load_steps, 1);
    // clamped ends: the sag is a little below the cable's, the clamps carry a moment
    let cat = closed_form::catenary_sag_m(1.628, 9.81, 300.0, 28000.0);
    let sag = state.midspan_sag_m();
    assert!(sag < cat && sag > 0.99 * cat, "{sag} vs {cat}");
    assert!(state.reactions[0].moment_nm.abs() > 0.0);
    assert!(rel(state.reactions[0].moment_nm, -state.reactions[1].moment_nm) < 1e-6);
}

#[test]
fn a_solver_that_cannot_converge_says_what_it_tried() {
    let model = cable(100.0, 1.5, 2000.0, 1e9, 0.0, 9.81, "pinned", "");
    let settings = StaticSettings {
        max_iterations: 1,
        max_step_cuts: 2,
        ..StaticSettings::default()
    };
    let err = statics::solve(&model, Mesh::uniform(100.0, 100), &settings).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("Newton") && msg.contains("load steps") && msg.contains("line search"),
        "{msg}"
    );
}

fn temp_model(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("spanfe-statics-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn static_command_follows_the_contract() {
    let robot = std::fs::read_to_string("models/bench-final-robot.toml").unwrap();
    let path = temp_model(
        "robot-gravity.toml",
        &format!("{robot}\n[gravity]\ng = 9.81\n"),
    );
    let (code, out, err) = spanfe(&[
        "static",
        path.to_str().unwrap(),
        "--format",
        "json",
        "--stations",
        "11",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let x = v["x_m"].as_array().unwrap();
    let sag = v["sag_m"].as_array().unwrap();
    assert_eq!(x.len(), 11);
    assert_eq!(sag.len(), 11);
    assert_eq!(x[0].as_f64().unwrap(), 0.0);
    assert!(sag[0].as_f64().unwrap().abs() < 1e-12 && sag[10].as_f64().unwrap().abs() < 1e-12);
    let mid = v["midspan_sag_m"].as_f64().unwrap();
    let max = v["max_sag_m"].as_f64().unwrap();
    assert!(mid > 0.02 && max >= mid);
    let att = v["attachments"].as_array().unwrap();
    assert!(!att.is_empty());
    for a in att {
        assert!(
            a["name"].is_string() && a["position_m"].is_f64() && a["sag_m"].as_f64().unwrap() > 0.0
        );
        assert!(a["slope"].is_f64() && a["tension_n"].is_f64());
    }
    let r = &v["reactions"];
    let up = r["left"]["vertical_n"].as_f64().unwrap() + r["right"]["vertical_n"].as_f64().unwrap();
    assert!(rel(up, v["weight_n"].as_f64().unwrap()) < 1e-9);
    assert!(rel(v["horizontal_tension_n"].as_f64().unwrap(), 872.0) < 1e-9);
    // table and CSV
    let (code, out, _) = spanfe(&["static", "models/bench-final-gravity.toml"]);
    assert_eq!(code, 0);
    assert!(out.contains("midspan sag") && out.contains("λ²"));
    let (code, out, _) = spanfe(&["static", path.to_str().unwrap(), "--format", "csv"]);
    assert_eq!(code, 0);
    assert!(out.starts_with("kind,name,x_m,sag_m") && out.contains("\nattachment,"));
}

#[test]
fn static_without_gravity_or_axial_rigidity_is_an_input_error() {
    let (code, _, err) = spanfe(&["static", "models/bench-final.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("gravity") && err.lines().count() == 1, "{err}");
    let path = temp_model(
        "no-ea.toml",
        "[conductor]\nlength = 10.0\nmass_per_length = 1.0\ntension = 1000.0\nflexural_rigidity = 10.0\n\
         [supports]\nleft = \"pinned\"\nright = \"pinned\"\n[gravity]\ng = 9.81\n",
    );
    for cmd in ["static", "modes"] {
        let (code, _, err) = spanfe(&[cmd, path.to_str().unwrap()]);
        assert_eq!(code, 2, "{cmd}: {err}");
        assert!(err.contains("conductor.axial_rigidity"), "{err}");
    }
}

#[test]
fn modes_with_gravity_are_in_plane_modes_about_the_sag() {
    let (code, out, err) = spanfe(&[
        "modes",
        "models/bench-final-gravity.toml",
        "--count",
        "3",
        "--format",
        "json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let modes = v["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    assert!(modes[0]["frequency_hz"].as_f64().unwrap() > 4.5);
    assert!(modes[0]["axial_energy_fraction"].as_f64().unwrap() < 1e-3);
    assert!(modes[0]["beam_hz"].is_null());
    let (code, out, _) = spanfe(&["modes", "models/bench-final-gravity.toml", "--count", "3"]);
    assert_eq!(code, 0);
    assert!(out.contains("sagged static state") && out.contains("axial"));
}

/// The exact extensible elastica of a uniform conductor between level supports, by
/// shooting: the midspan sag (m) of a conductor of span `l` (m), weight `w0` per
/// unstretched length (N/m), horizontal tension `h` (N), axial rigidity `ea` (N) and
/// bending rigidity `ei0` per unstretched length (N m²), pinned or clamped.
///
/// Along the unstretched arc length S, with φ the slope angle (sag downwards) and the
/// pull (H, V) of the part right of S on the part left of it, V = V₀ − w₀S:
///
/// ```text
/// x' = (1 + ε) cos φ,  y' = (1 + ε) sin φ,  φ' = M/EI₀,  M' = (1 + ε)(H sin φ − V cos φ)
/// ε = (H cos φ + V sin φ)/EA
/// ```
///
/// By symmetry V₀ = w₀L₀/2 and the shot runs over the left half, S ∈ [0, L₀/2], from
/// y = 0 and M = 0 (pinned; φ₀ unknown) or φ = 0 (clamped; M₀ unknown), to φ = 0 and
/// x = L/2 at midspan; Newton on (φ₀ or M₀, L₀) with a difference Jacobian, RK4 with
/// `steps` steps.
fn elastica_midspan_sag(l: f64, w0: f64, h: f64, ea: f64, ei0: f64, clamped: bool) -> f64 {
    let shoot = |start: f64, l0: f64, steps: usize| -> [f64; 3] {
        let v0 = 0.5 * w0 * l0;
        let rhs = |s: f64, y: [f64; 4]| -> [f64; 4] {
            let [_, _, phi, m] = y;
            let v = v0 - w0 * s;
            let (c, sn) = (phi.cos(), phi.sin());
            let e = 1.0 + (h * c + v * sn) / ea;
            [e * c, e * sn, m / ei0, e * (h * sn - v * c)]
        };
        let mut y = if clamped {
            [0.0, 0.0, 0.0, start]
        } else {
            [0.0, 0.0, start, 0.0]
        };
        let ds = 0.5 * l0 / steps as f64;
        for i in 0..steps {
            let s = i as f64 * ds;
            let k1 = rhs(s, y);
            let k2 = rhs(
                s + 0.5 * ds,
                std::array::from_fn(|j| y[j] + 0.5 * ds * k1[j]),
            );
            let k3 = rhs(
                s + 0.5 * ds,
                std::array::from_fn(|j| y[j] + 0.5 * ds * k2[j]),
            );
            let k4 = rhs(s + ds, std::array::from_fn(|j| y[j] + ds * k3[j]));
            for j in 0..4 {
                y[j] += ds / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
            }
        }
        // residuals: x = L/2 and φ = 0 at midspan; and the sag there
        [y[0] - 0.5 * l, y[2], y[1]]
    };
    let solve = |steps: usize| -> f64 {
        // start from the parabolic cable: end slope w₀L/2H, length L(1 + 8(d/L)²/3)
        let d = w0 * l * l / (8.0 * h);
        let mut p = [
            if clamped {
                0.0
            } else {
                (w0 * l / (2.0 * h)).atan()
            },
            l * (1.0 + 8.0 / 3.0 * (d / l).powi(2)) / (1.0 + h / ea),
        ];
        for _ in 0..50 {
            let r = shoot(p[0], p[1], steps);
            let scale = [if clamped { 1e-6 * h * l } else { 1e-7 }, 1e-7 * l];
            let mut jac = [[0.0; 2]; 2];
            for k in 0..2 {
                let mut q = p;
                q[k] += scale[k];
                let rq = shoot(q[0], q[1], steps);
                for i in 0..2 {
                    jac[i][k] = (rq[i] - r[i]) / scale[k];
                }
            }
            let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
            let dp = [
                (r[0] * jac[1][1] - r[1] * jac[0][1]) / det,
                (jac[0][0] * r[1] - jac[1][0] * r[0]) / det,
            ];
            p = [p[0] - dp[0], p[1] - dp[1]];
            if r[0].abs() < 1e-14 * l && r[1].abs() < 1e-14 {
                break;
            }
        }
        shoot(p[0], p[1], steps)[2]
    };
    // RK4 at two step counts: the difference shows the reference's own error
    let (coarse, fine) = (solve(4000), solve(8000));
    assert!(
        rel(coarse, fine) < 1e-10,
        "elastica not converged: {coarse} vs {fine}"
    );
    fine
}

#[test]
fn sag_with_bending_is_the_exact_elastica_at_1_3_and_5_percent_sag() {
    // the final bench's conductor; tensions giving mgL/8H = 1, 3 and 5 %
    let (l, m, ei, ea, g) = (7.32, 0.3493, 149.857, 1.1563e7, 9.81);
    println!("ends     sag/span  H [N]     static [m]      elastica [m]    rel. diff");
    for ends in ["pinned", "clamped"] {
        for r in [0.01, 0.03, 0.05] {
            let h = m * g * l / (8.0 * r);
            let model = cable(l, m, h, ea, ei, g, ends, "");
            let choice = statics::static_mesh(&model);
            let state = statics::solve(&model, choice.mesh, &StaticSettings::default()).unwrap();
            let fe = state.midspan_sag_m();
            let exact = elastica_midspan_sag(
                l,
                m * (1.0 + h / ea) * g,
                h,
                ea,
                ei / (1.0 + h / ea),
                ends == "clamped",
            );
            println!(
                "{ends:8} {:5.1} %  {h:8.3}  {fe:.10}  {exact:.10}  {:+.2e}",
                100.0 * r,
                fe / exact - 1.0
            );
            assert!(rel(fe, exact) < 1e-5, "{ends}, {r}: {fe} vs {exact}");
        }
    }
}

/// The lowest `count` in-plane frequencies (Hz) of `model` on `elements` uniform elements.
fn sagged_frequencies(model: &Model, elements: usize, count: usize) -> Vec<f64> {
    common::uniform_frequencies(model, elements, count)
}

/// The final bench's conductor at sag/span `r` (mgL/8H), with bending rigidity `ei`.
fn bench_at_sag(r: f64, ei: f64, extra: &str) -> Model {
    let (l, m) = (7.32, 0.3493);
    cable(
        l,
        m,
        m * 9.81 * l / (8.0 * r),
        1.1563e7,
        ei,
        9.81,
        "pinned",
        extra,
    )
}

#[test]
fn sagged_in_plane_frequencies_converge_at_fourth_order() {
    // the cubic frame element (the quintic's orders: tests/sagged_quintic.rs)
    // observed order log₂(e_h/e_{h/2}) of the lowest 12 modes on 80 and 160 elements
    // against 1280; errors below 1e-11 are left out (the reference's own error is
    // ≈ 1e-14, the eigensolver's ≈ 1e-12)
    println!("EI [N m²]  sag     orders (modes 1–12)");
    for ei in [0.0, 149.857] {
        for r in [0.01, 0.05] {
            let model = bench_at_sag(r, ei, CUBIC);
            let reference = sagged_frequencies(&model, 1280, 12);
            let coarse = sagged_frequencies(&model, 80, 12);
            let fine = sagged_frequencies(&model, 160, 12);
            let mut orders = Vec::new();
            let (mut worst1, mut worst2) = (0.0f64, 0.0f64);
            for k in 0..12 {
                let (e1, e2) = (rel(coarse[k], reference[k]), rel(fine[k], reference[k]));
                worst1 = worst1.max(e1);
                worst2 = worst2.max(e2);
                if e2 > 1e-11 {
                    orders.push((e1 / e2).log2());
                }
            }
            let worst_order = (worst1 / worst2).log2();
            println!(
                "{ei:9}  {:3.0} %  worst error {worst1:.2e} → {worst2:.2e}: order {worst_order:.2}; per mode {:?}",
                100.0 * r,
                orders.iter().map(|o| format!("{o:.2}")).collect::<Vec<_>>()
            );
            assert!(
                orders.len() >= 4,
                "too few modes above round-off: {orders:?}"
            );
            // the table's error (the worst mode) at order ≥ 3.5
            assert!(worst_order >= 3.5, "EI {ei}, sag {r}: {worst_order}");
            // a single mode's order dips where error terms of opposite signs cross; every
            // mode's error still falls below the table's as h^3.5 does
            for k in 0..12 {
                let e2 = rel(fine[k], reference[k]);
                assert!(
                    e2 <= worst1 / 2f64.powf(3.5) + 1e-11,
                    "EI {ei}, sag {r}, mode {}: {e2:.2e} vs {worst1:.2e}",
                    k + 1
                );
            }
        }
    }
}

#[test]
fn sagged_error_estimate_bounds_the_actual_error_on_automatic_meshes() {
    // automatic mesh for the lowest 12 in-plane modes at the default tolerance 1e-7;
    // reference: 1280 uniform elements (errors ≲ 1e-11, from the order test's rates)
    // the quintic's reference is its own on 320 elements (errors ≲ 1e-13); an error below
    // 1e-12 is the eigensolver's and the reference's round-off, not the mesh's
    println!(
        "element  EI [N m²]  sag      elements  printed est.  worst actual  worst actual/est."
    );
    for (element, reference_elements) in [("cubic", 1280), ("quintic", 320)] {
        for ei in [0.0, 149.857] {
            for r in [0.001, 0.01, 0.03, 0.05] {
                let model = bench_at_sag(r, ei, &format!("[mesh]\nelement = \"{element}\"\n"));
                let table = modal_table::analyse(&model, Request::Lowest(12), &Settings::default())
                    .unwrap_or_else(|e| panic!("{e}"));
                let reference = sagged_frequencies(&model, reference_elements, 12);
                let mut worst: f64 = 0.0;
                let mut worst_ratio: f64 = 0.0;
                for (row, f) in table.rows.iter().zip(&reference) {
                    let actual = rel(row.frequency_hz, *f);
                    worst = worst.max(actual);
                    if actual > 1e-12 {
                        worst_ratio = worst_ratio.max(actual / row.estimated_error);
                    }
                    assert!(
                    actual <= 2.0 * row.estimated_error + 1e-12,
                    "{element}, EI {ei}, sag {r}, mode {}: actual {actual:.2e} vs estimate {:.2e}",
                    row.n,
                    row.estimated_error
                );
                }
                let printed = table.estimated_error();
                println!(
                "{element:8} {ei:9}  {:5.1} %  {:8}  {printed:.2e}      {worst:.2e}      {worst_ratio:.2}",
                100.0 * r,
                table.mesh.mesh.elements()
            );
                assert!(printed <= 1e-7 && worst <= 1e-7, "EI {ei}, sag {r}");
                // and the estimate is not vacuous: within 10× of the worst actual error
                assert!(
                    printed <= 10.0 * worst,
                    "{element}, EI {ei}, sag {r}: {printed:.2e} vs {worst:.2e}"
                );
            }
        }
    }
}

#[test]
fn axial_force_and_reactions_at_a_clamp_converge() {
    // Condor, 400 m, H = 25 kN, clamped, with gravity (EA of its 455 mm² at 65 GPa)
    let model = cable(400.0, 1.522, 25000.0, 2.96e7, 1500.0, 9.81, "clamped", "");
    // uniform meshes graded into the clamps' bending layer (√(EI/H) = 0.24 m), as the
    // automatic mesh is
    let states: Vec<_> = [2000usize, 8000]
        .iter()
        .map(|&n| {
            let mesh = spanfe::mesh::graded(&model, n, 1.0);
            statics::solve(&model, mesh, &StaticSettings::default()).unwrap()
        })
        .collect();
    let at_clamp: Vec<f64> = states.iter().map(|s| s.axial_force_n(0, 0.0)).collect();
    let largest: Vec<f64> = states.iter().map(|s| s.max_tension().tension_n).collect();
    println!("axial force at the clamp {at_clamp:?} N, largest {largest:?} N");
    for s in &states {
        let [l, r] = s.reactions;
        println!(
            "{} elements: left reaction H {:.6} V {:.6} M {:.6}; right H {:.6} V {:.6} M {:.6}",
            s.mesh.elements(),
            l.horizontal_n,
            l.vertical_n,
            l.moment_nm,
            r.horizontal_n,
            r.vertical_n,
            r.moment_nm
        );
    }
    // a level clamp holds the slope at zero: the axial force there is H
    for n in &at_clamp {
        assert!(rel(*n, 25000.0) < 1e-9, "{n}");
    }
    assert!(rel(at_clamp[0], at_clamp[1]) < 1e-6);
    // the largest tension converges too (it sits where the bending layer has turned the
    // conductor to the cable's slope)
    assert!(rel(largest[0], largest[1]) < 1e-6, "{largest:?}");
    // and the reactions, a separate quantity: vertical = half the weight, the moment
    let (a, b) = (states[0].reactions[0], states[1].reactions[0]);
    assert!(rel(a.vertical_n, 0.5 * states[0].total_weight_n) < 1e-9);
    assert!(rel(a.vertical_n, b.vertical_n) < 1e-6);
    // the clamp moment lives in the bending layer and converges more slowly (6.5e-5 here)
    assert!(
        rel(a.moment_nm, b.moment_nm) < 2e-4,
        "{} vs {}",
        a.moment_nm,
        b.moment_nm
    );
    // a pinned cable: at the support the tension is the catenary's √(H² + (W/2)²)
    let cable_model = cable(400.0, 1.522, 25000.0, 2.96e7, 0.0, 9.81, "pinned", "");
    let state = solve(&cable_model, 2000);
    let end = state.axial_force_n(0, 0.0);
    let exact = (25000.0f64.powi(2) + (0.5 * state.total_weight_n).powi(2)).sqrt();
    println!("pinned cable: support tension {end} N, catenary {exact} N");
    assert!(rel(end, exact) < 1e-9);
}
