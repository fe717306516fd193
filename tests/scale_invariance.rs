//! Scale invariance: the same physics in other units gives the same dimensionless answer.
//!
//! A model is rewritten in units where a mass is `mu` times and a length `ell` times its SI
//! value, seconds kept (so frequencies are unchanged and a force is `mu · ell` times):
//! kg/m by mu/ell, N by mu·ell, N m² by mu·ell³, N/m by mu, N s/m by mu, m/s² by ell. The
//! modal table must then have the same frequencies to round-off (≤ 1e-12 relative), the same
//! counts, certificate and mesh, nodes at `ell` times the positions and modal masses `mu`
//! times; the harmonic and static responses must scale as their units say.

mod common;

use common::rel;
use spanfe::harmonic::{self, Harmonic};
use spanfe::modal::{Request, Settings};
use spanfe::modal_table::{self, ModalTable};
use spanfe::model::Model;

/// `model` in units of `mu` kg, `ell` m and `tau` s.
fn rescaled(model: &Model, (mu, ell, tau): Scale) -> Model {
    let force = mu * ell / (tau * tau);
    let mut m = model.clone();
    let c = &mut m.conductor;
    c.length_m *= ell;
    c.mass_per_length_kg_m *= mu / ell;
    c.tension_n *= force;
    c.flexural_rigidity_nm2 *= force * ell * ell;
    c.diameter_m = c.diameter_m.map(|d| d * ell);
    c.youngs_modulus_pa = c.youngs_modulus_pa.map(|e| e * force / (ell * ell));
    c.axial_rigidity_n = c.axial_rigidity_n.map(|ea| ea * force);
    for a in &mut m.attachments {
        a.position_m *= ell;
        a.mass_kg *= mu;
        if let Some(b) = &mut a.absorber {
            b.mass_kg *= mu;
            b.stiffness_n_m *= force / ell;
            b.damping_n_s_m *= force * tau / ell;
        }
        assert!(a.motion.is_none(), "moving devices are not rescaled here");
    }
    for f in &mut m.forces {
        f.position_m *= ell;
        f.amplitude_n *= force;
        f.frequency_hz /= tau;
    }
    if let Some(d) = &mut m.damping {
        d.rayleigh_alpha = d.rayleigh_alpha.map(|a| a / tau);
        d.rayleigh_beta = d.rayleigh_beta.map(|b| b * tau);
    }
    if let Some(g) = &mut m.gravity {
        g.g_m_s2 *= ell / (tau * tau);
    }
    assert!(
        m.stockbridges.is_empty(),
        "Stockbridge dampers are not rescaled here"
    );
    m
}

/// A change of units: (kg, m, s) → (`mu` kg, `ell` m, `tau` s).
type Scale = (f64, f64, f64);

/// The unit changes tried: masses and forces by 10^±30 (seconds and metres kept); lengths
/// by 10^±6 with forces kept; masses alone by 10^30, which keeps forces and makes every
/// frequency 10^-15 times (the case of a 1e30 kg/m conductor).
const SCALES: [Scale; 5] = [
    (1e30, 1.0, 1.0),
    (1e-30, 1.0, 1.0),
    (1e-6, 1e6, 1.0),
    (1e6, 1e-6, 1.0),
    (1e30, 1.0, 1e15),
];

/// `request` in units of `tau` s.
fn rescaled_request(request: Request, tau: f64) -> Request {
    match request {
        Request::Lowest(n) => Request::Lowest(n),
        Request::Band { lo_hz, hi_hz } => Request::Band {
            lo_hz: lo_hz / tau,
            hi_hz: hi_hz / tau,
        },
    }
}

fn shipped(name: &str) -> Model {
    let path = format!("{}/models/{name}", env!("CARGO_MANIFEST_DIR"));
    let mut m = Model::from_file(std::path::Path::new(&path)).unwrap();
    // the Aeolian section's dampers are not unknowns of the modal system
    m.stockbridges.clear();
    m
}

/// The shipped Drake span with two point masses and an absorber on it.
fn drake_with_devices() -> Model {
    let text = std::fs::read_to_string(format!(
        "{}/models/drake-300m.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let extra = "\n[[attachments]]\nname = \"spacer\"\nposition = 41.3\nmass = 3.2\n\
                 [[attachments]]\nname = \"robot\"\nposition = 150.0\nmass = 12.5\n\
                 absorber = { mass = 4.0, stiffness = 2.0e4, damping = 15.0 }\n";
    Model::from_toml_str(&(text + extra), "drake-devices.toml").unwrap()
}

/// A stiff clamped beam: EI/(T L²) ≈ 0.3, far from a string.
fn clamped_beam() -> Model {
    common::span(2.0, 4.0, 300.0, 1200.0, "clamped", "clamped", "")
}

fn table(m: &Model, request: Request) -> ModalTable {
    modal_table::analyse(m, request, &Settings::default()).unwrap_or_else(|e| {
        panic!(
            "{} (m = {:e} kg/m, L = {:e} m): {e}",
            m.source, m.conductor.mass_per_length_kg_m, m.conductor.length_m
        )
    })
}

/// What the eigenvectors (and so modal masses, nodes and device amplitudes) agree to: the
/// Lanczos residual test (relative 1e-10) leaves each vector accurate to about 1e-10 over
/// the relative gap to its neighbours, 1e-8 on these spans, and a different rounding of the
/// inputs moves it by that much. A unit-dependent threshold moves it by far more.
const VECTOR_TOLERANCE: f64 = 1e-7;

/// Asserts that `b`, computed in units (mu, ell), is `a` in those units.
fn same_table(a: &ModalTable, b: &ModalTable, (mu, ell, tau): Scale, what: &str) {
    let tag = format!("{what} in units of {mu:e} kg, {ell:e} m, {tau:e} s");
    assert_eq!(a.rows.len(), b.rows.len(), "{tag}: mode count");
    assert_eq!(a.dofs, b.dofs, "{tag}: unknowns");
    assert_eq!(
        a.mesh.mesh.elements(),
        b.mesh.mesh.elements(),
        "{tag}: mesh"
    );
    assert_eq!(a.method, b.method, "{tag}: solver");
    assert_eq!(a.slices, b.slices, "{tag}: slices");
    let (ca, cb) = (&a.certificate, &b.certificate);
    assert_eq!(
        (ca.below_lo, ca.below_hi),
        (cb.below_lo, cb.below_hi),
        "{tag}: certificate {ca:?} vs {cb:?}"
    );
    // the tightest value bracket that holds is decided by round-off in the count at the
    // 1e-7 level (see `modal::VALUE_BRACKETS`): another rounding of the inputs may move it
    // by one step of the ladder, never more
    let (ea, eb) = (ca.value_bracket.unwrap(), cb.value_bracket.unwrap());
    assert!(
        eb <= 10.0 * ea * (1.0 + 1e-9) && ea <= 10.0 * eb * (1.0 + 1e-9),
        "{tag}: value bracket {ea:e} vs {eb:e}"
    );
    let length = a.mesh.mesh.length();
    for (i, x) in a.mesh.mesh.x.iter().enumerate() {
        let y = b.mesh.mesh.x[i] / ell;
        assert!((x - y).abs() <= 1e-12 * length, "{tag}: mesh node {i}");
    }
    for (ra, rb) in a.rows.iter().zip(&b.rows) {
        let n = ra.n;
        assert_eq!(n, rb.n, "{tag}: rank");
        let e = rel(rb.frequency_hz * tau, ra.frequency_hz);
        assert!(e <= 1e-12, "{tag}: mode {n} frequency moved by {e:.2e}");
        assert!(
            rel(rb.modal_mass_kg / mu, ra.modal_mass_kg) <= VECTOR_TOLERANCE,
            "{tag}: mode {n} modal mass {} vs {}",
            rb.modal_mass_kg / mu,
            ra.modal_mass_kg
        );
        assert!(
            rel(rb.estimated_error, ra.estimated_error) <= 1e-6,
            "{tag}: mode {n} error estimate {} vs {}",
            rb.estimated_error,
            ra.estimated_error
        );
        assert_eq!(ra.nodes_m.len(), rb.nodes_m.len(), "{tag}: mode {n} nodes");
        for (x, y) in ra.nodes_m.iter().zip(&rb.nodes_m) {
            assert!(
                (x - y / ell).abs() <= VECTOR_TOLERANCE * length,
                "{tag}: mode {n} node {x} vs {}",
                y / ell
            );
        }
        for (da, db) in ra.devices.iter().zip(&rb.devices) {
            assert!(
                (da.relative_amplitude - db.relative_amplitude).abs() <= VECTOR_TOLERANCE,
                "{tag}: mode {n} device {}",
                da.name
            );
        }
    }
}

fn check_modes(model: &Model, request: Request, what: &str) {
    let base = table(model, request);
    assert!(!base.rows.is_empty(), "{what}: no modes");
    for scale in SCALES {
        let other = table(&rescaled(model, scale), rescaled_request(request, scale.2));
        same_table(&base, &other, scale, what);
    }
}

#[test]
fn the_bench_is_the_same_in_any_units() {
    check_modes(&shipped("bench-final.toml"), Request::Lowest(12), "bench");
    check_modes(
        &shipped("bench-final.toml"),
        Request::Band {
            lo_hz: 3.0,
            hi_hz: 150.0,
        },
        "bench 3–150 Hz",
    );
}

#[test]
fn drake_with_devices_is_the_same_in_any_units() {
    check_modes(
        &drake_with_devices(),
        Request::Band {
            lo_hz: 3.0,
            hi_hz: 25.0,
        },
        "Drake with devices 3–25 Hz",
    );
}

#[test]
fn a_clamped_beam_is_the_same_in_any_units() {
    check_modes(&clamped_beam(), Request::Lowest(10), "clamped beam");
}

#[test]
fn the_robot_with_its_absorber_is_the_same_in_any_units() {
    let mut m = shipped("bench-final-robot.toml");
    m.forces.clear();
    check_modes(&m, Request::Lowest(12), "bench with robot");
}

#[test]
fn the_sagged_span_is_the_same_in_any_units() {
    check_modes(
        &shipped("bench-final-gravity.toml"),
        Request::Lowest(8),
        "bench with gravity",
    );
}

/// The harmonic response (m) scales as a length and its powers (W) as force × velocity.
#[test]
fn the_harmonic_response_scales_as_its_units() {
    let model = shipped("bench-final-robot.toml");
    let respond = |m: &Model| {
        let f_hz = m.forces[0].frequency_hz;
        let (_, sys) = harmonic::discretise(m, f_hz).unwrap();
        let h = Harmonic::new(m, &sys).unwrap();
        h.response(f_hz, 41).unwrap()
    };
    let base = respond(&model);
    let peak = base.amplitude_m().iter().fold(0.0f64, |a, &b| a.max(b));
    assert!(peak > 0.0);
    for scale in SCALES {
        let (mu, ell, tau) = scale;
        let r = respond(&rescaled(&model, scale));
        let tag = format!("units of {mu:e} kg, {ell:e} m, {tau:e} s");
        // a different rounding of the inputs moves the solution by ε times the condition
        // of the dynamic stiffness (≈ 1e8 here, near a lightly damped resonance)
        for (i, (wa, wb)) in base.stations.iter().zip(&r.stations).enumerate() {
            let d = ((wb.re / ell - wa.re).powi(2) + (wb.im / ell - wa.im).powi(2)).sqrt();
            assert!(d <= 1e-8 * peak, "{tag}: station {i}: {d:e} of {peak:e}");
        }
        let power = mu * ell * ell / tau.powi(3);
        assert!(
            rel(r.input_power_w / power, base.input_power_w) <= 1e-8,
            "{tag}: input power"
        );
        assert!(
            rel(r.dissipated_power_w() / power, base.dissipated_power_w()) <= 1e-8,
            "{tag}: dissipated power"
        );
    }
}

/// The static sag scales as a length, the tension as a force.
#[test]
fn the_static_sag_scales_as_its_units() {
    let model = shipped("bench-final-gravity.toml");
    let solve = |m: &Model| {
        let choice = spanfe::statics::static_mesh(m);
        spanfe::fe::static_state(m, choice.mesh.clone())
            .unwrap_or_else(|e| panic!("m = {:e} kg/m: {e}", m.conductor.mass_per_length_kg_m))
    };
    let base = solve(&model);
    let l = model.conductor.length_m;
    let sag = base.at_horizontal(0.5 * l).sag_m;
    assert!(sag > 0.0);
    // Newton stops at a relative residual of 1e-10; the sag is that accurate over the
    // condition of the tangent stiffness
    for scale in SCALES {
        let (mu, ell, tau) = scale;
        let s = solve(&rescaled(&model, scale));
        let tag = format!("units of {mu:e} kg, {ell:e} m, {tau:e} s");
        assert_eq!(base.mesh.elements(), s.mesh.elements(), "{tag}: mesh");
        for i in 0..=10 {
            let x = l * i as f64 / 10.0;
            let (pa, pb) = (base.at_horizontal(x), s.at_horizontal(x * ell));
            assert!(
                (pb.sag_m / ell - pa.sag_m).abs() <= 1e-8 * sag,
                "{tag}: sag at {x} m: {} vs {}",
                pb.sag_m / ell,
                pa.sag_m
            );
            assert!(
                rel(pb.tension_n * tau * tau / (mu * ell), pa.tension_n) <= 1e-8,
                "{tag}: tension at {x} m"
            );
        }
    }
}

/// Units that differ by powers of two leave the frequencies within 1e-13 (measured: 13 units
/// of the last place at worst): every product and quotient of the rescaled inputs is then
/// exact, so only the SIMD kernels' summation order (which follows the alignment of each
/// run's buffers) can differ, and any threshold that is not relative would show far above.
#[test]
fn power_of_two_units_agree_to_the_last_bits() {
    let scales: [Scale; 4] = [
        (1.0, 1.0, 1.0),
        (2f64.powi(100), 2f64.powi(20), 1.0),
        (2f64.powi(-90), 2f64.powi(-16), 1.0),
        (2f64.powi(60), 1.0, 2f64.powi(30)),
    ];
    let models = [
        (shipped("bench-final.toml"), Request::Lowest(12)),
        (clamped_beam(), Request::Lowest(10)),
        (
            drake_with_devices(),
            Request::Band {
                lo_hz: 3.0,
                hi_hz: 12.0,
            },
        ),
        (shipped("bench-final-gravity.toml"), Request::Lowest(8)),
    ];
    for (model, request) in &models {
        let base = table(model, *request);
        for scale in scales {
            let (mu, ell, tau) = scale;
            let t = table(&rescaled(model, scale), rescaled_request(*request, tau));
            let what = format!(
                "{} in units of {mu:e} kg, {ell:e} m, {tau:e} s",
                model.source
            );
            assert_eq!(
                base.certificate.value_bracket, t.certificate.value_bracket,
                "{what}"
            );
            assert_eq!(base.mesh.mesh.elements(), t.mesh.mesh.elements(), "{what}");
            for (a, b) in base.rows.iter().zip(&t.rows) {
                let e = rel(b.frequency_hz * tau, a.frequency_hz);
                assert!(e <= 1e-13, "{what}: mode {}: frequency {e:e}", a.n);
                // a last-bit difference moves the vectors (and what is read from them:
                // modal masses, nodes, the devices' forces in the error estimate) by up to
                // the Lanczos accuracy
                let e = rel(b.estimated_error, a.estimated_error);
                assert!(
                    e <= VECTOR_TOLERANCE,
                    "{what}: mode {}: error estimate {e:e}",
                    a.n
                );
                let e = rel(b.modal_mass_kg / mu, a.modal_mass_kg);
                assert!(
                    e <= VECTOR_TOLERANCE,
                    "{what}: mode {}: modal mass {e:e}",
                    a.n
                );
                assert_eq!(a.nodes_m.len(), b.nodes_m.len(), "{what}: mode {}", a.n);
                for (x, y) in a.nodes_m.iter().zip(&b.nodes_m) {
                    let d = (x - y / ell).abs() / model.conductor.length_m;
                    assert!(
                        d <= VECTOR_TOLERANCE,
                        "{what}: mode {}: node {x} moved {d:e}",
                        a.n
                    );
                }
            }
        }
    }
}
