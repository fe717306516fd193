//! The value certificate: each eigenvalue bounded by its own residual (and its rank by the
//! pigeonhole on the counted band), with the counting brackets as the fallback for what the
//! residual argument cannot settle.

mod common;

use common::{bench, rel, spanfe};
use spanfe::fe::{self, System};
use spanfe::mesh::Mesh;
use spanfe::modal::{
    self, certify_values, dense, Method, Request, ResidualBound, Settings, Spectrum, ValueBounds,
};

/// The final bench with a robot, two masses and an absorber, on a fixed coarse mesh (a
/// system small enough for the dense solver to be the reference).
fn small_system() -> System {
    system_of("auto")
}

/// The final bench with two masses and an absorber on 40 uniform elements of `element`.
fn system_of(element: &str) -> System {
    let m = bench(&format!(
        "[[attachments]]\nposition = 1.5\nmass = 0.383\n\
         [[attachments]]\nposition = 4.1\nmass = 0.132\n\
         [[attachments]]\nposition = 6.0\nabsorber = {{ mass = 0.1, stiffness = 3000.0 }}\n\
         [mesh]\nelement = \"{element}\"\n",
    ));
    fe::discretise(&m, Mesh::uniform(m.conductor.length_m, 40)).unwrap()
}

fn lanczos(sys: &System, request: Request) -> Spectrum {
    let s = Settings {
        method: Method::Lanczos,
        modes_per_slice: 5,
        ..Settings::default()
    };
    modal::solve(sys, request, &s).unwrap()
}

fn bounds_of(sys: &System, sp: &Spectrum) -> Vec<ResidualBound> {
    let vb = ValueBounds::new(sys).unwrap();
    sp.modes
        .iter()
        .map(|m| vb.bound(m.lambda, &m.vector))
        .collect()
}

#[test]
fn every_residual_bound_contains_the_dense_eigenvalue_and_is_tight() {
    // the first-order bound η is looser on the quintic (its interior unknowns' small masses
    // weigh the residual's M⁻¹ norm up); the second-order one is as tight on both
    // (η²/gap: 3.7e-9 of mode 1's λ on the quintic, still 30 times inside the default
    // tolerance)
    for (element, eta_max, tight_max) in [("cubic", 1e-6, 1e-9), ("quintic", 1e-4, 1e-8)] {
        residual_bounds_hold(&system_of(element), eta_max, tight_max);
    }
}

fn residual_bounds_hold(sys: &System, eta_max: f64, tight_max: f64) {
    let exact: Vec<f64> = dense::all_eigenpairs(&sys.k, &sys.m)
        .unwrap()
        .into_iter()
        .map(|p| p.0)
        .collect();
    let sp = lanczos(sys, Request::Lowest(20));
    let vb = ValueBounds::new(sys).unwrap();
    for m in &sp.modes {
        let lam = exact[m.n - 1];
        let b = vb.bound(m.lambda, &m.vector);
        // the dense reference is itself good to about 1e-14 relative on these low modes
        let slack = 1e-13 * lam;
        let nearest = exact
            .iter()
            .map(|l| (l - m.lambda).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest <= b.eta + slack, "mode {}: η {:e}", m.n, b.eta);
        // the second-order bound, between the neighbours' exact values
        let a = if m.n >= 2 { exact[m.n - 2] } else { 0.0 };
        let c = exact[m.n];
        let tight = b.isolated(m.lambda, 0.5 * (a + lam), 0.5 * (lam + c));
        assert!((m.lambda - lam).abs() <= tight + slack, "mode {}", m.n);
        assert!(
            b.eta <= eta_max * lam,
            "mode {}: η/λ = {:e}",
            m.n,
            b.eta / lam
        );
        assert!(
            tight <= tight_max * lam,
            "mode {}: tight {:e}",
            m.n,
            tight / lam
        );
        // and for a value moved off the eigenvalue the bound moves with it: it holds for any μ
        for moved in [1e-6, 1e-3, 0.3] {
            let mu = m.lambda * (1.0 + moved);
            let b = vb.bound(mu, &m.vector);
            let nearest = exact
                .iter()
                .map(|l| (l - mu).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest <= b.eta + slack, "mode {} moved {moved:e}", m.n);
            assert!(b.eta <= 1.01 * moved * m.lambda + eta_max * lam);
        }
    }
    let check = sp.certificate.value_check.unwrap();
    assert_eq!(check.by_residual + check.by_count, 20);
    println!(
        "{check:?}, bracket {:e}",
        sp.certificate.value_bracket.unwrap()
    );
}

#[test]
fn a_wrong_value_or_vector_falls_back_to_counts_or_fails() {
    let sys = small_system();
    let sp = lanczos(
        &sys,
        Request::Band {
            lo_hz: 2.0,
            hi_hz: 60.0,
        },
    );
    let cert = sp.certificate;
    let n = sp.modes.len();
    assert!(n >= 10, "{n} modes");
    let bounds = bounds_of(&sys, &sp);
    let (e0, check) = certify_values(&sys, &sp.modes, &bounds, &cert, n).unwrap();
    assert_eq!(check.by_residual, n, "{check:?}");
    assert!(e0 <= 1e-8, "{e0:e}");
    let vb = ValueBounds::new(&sys).unwrap();
    // a value moved by 1e-5 (still between its neighbours) with its own vector: its bound
    // grows with the move, the counts take over, and the bracket they give covers the move
    let mut moved = sp.modes.clone();
    moved[4].lambda *= 1.0 + 1e-5;
    let mut b = bounds.clone();
    b[4] = vb.bound(moved[4].lambda, &moved[4].vector);
    assert!(b[4].eta >= 0.99e-5 * sp.modes[4].lambda);
    let (e, check) = certify_values(&sys, &moved, &b, &cert, n).unwrap();
    assert!(e >= 1e-5, "bracket {e:e} misses a value moved by 1e-5");
    assert!(check.by_count >= 1 && check.count_runs >= 1, "{check:?}");
    // the same vector, the right value, but another mode's vector: counted, and it passes
    let mut swapped = sp.modes.clone();
    swapped[4].vector = sp.modes[5].vector.clone();
    let mut b = bounds.clone();
    b[4] = vb.bound(swapped[4].lambda, &swapped[4].vector);
    let (e, check) = certify_values(&sys, &swapped, &b, &cert, n).unwrap();
    assert!(check.by_count >= 1, "{check:?}");
    assert!(e <= 1e-6, "{e:e}");
    // mode 6 returned in place of mode 5 (its value and vector): the pair overlaps, the
    // counts find one eigenvalue where two were claimed, and the certificate is refused
    let mut doubled = sp.modes.clone();
    doubled[4].lambda = sp.modes[5].lambda;
    doubled[4].vector = sp.modes[5].vector.clone();
    let mut b = bounds.clone();
    b[4] = bounds[5];
    let err = certify_values(&sys, &doubled, &b, &cert, n).unwrap_err();
    assert!(err.to_string().contains("inertia check"), "{err}");
    // and one moved past its neighbour is out of order
    let mut crossed = sp.modes.clone();
    crossed[4].lambda = sp.modes[5].lambda * 1.001;
    assert!(certify_values(&sys, &crossed, &bounds, &cert, n).is_err());
}

#[test]
fn a_repeated_eigenvalue_is_counted_and_certified() {
    // two identical absorbers at midspan, a node of mode 2, tuned to that mode of the same
    // mesh: the span's mode 2 leaves them at rest, and their antiphase motion leaves the span
    // at rest, so λ₂ is repeated to round-off
    let m0 = bench("");
    let bare = fe::discretise(&m0, Mesh::uniform(m0.conductor.length_m, 60)).unwrap();
    let dense_settings = Settings {
        method: Method::Dense,
        ..Settings::default()
    };
    let lambda2 = modal::solve(&bare, Request::Lowest(2), &dense_settings)
        .unwrap()
        .modes[1]
        .lambda;
    let ma = 0.05;
    let k = ma * lambda2;
    let absorber = format!(
        "[[attachments]]\nposition = 3.66\nabsorber = {{ mass = {ma}, stiffness = {k} }}\n"
    );
    let m = bench(&format!("{absorber}{absorber}"));
    let sys = fe::discretise(&m, Mesh::uniform(m.conductor.length_m, 60)).unwrap();
    let sp = lanczos(&sys, Request::Lowest(8));
    let check = sp.certificate.value_check.unwrap();
    let e = sp.certificate.value_bracket.unwrap();
    println!("{check:?} {e:e}");
    assert!(check.by_count >= 2 && check.count_runs >= 1, "{check:?}");
    assert_eq!(check.by_count + check.by_residual, 8);
    let exact = dense::all_eigenpairs(&sys.k, &sys.m).unwrap();
    let gap = rel(exact[2].0, exact[1].0);
    assert!(gap < 1e-6, "the pair is split by {gap:e}");
    for md in &sp.modes {
        let lam = exact[md.n - 1].0;
        assert!(
            (md.lambda - lam).abs() <= e * lam + 1e-13 * lam,
            "mode {}",
            md.n
        );
    }
}

/// The certificate of a CLI job: (by_residual, by_count, count_runs, bracket).
fn cli_certificate(args: &[&str]) -> (u64, u64, u64, f64) {
    let (code, out, err) = spanfe(args);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c = &v["certificate"];
    assert_eq!(c["certified"], true);
    let b = &c["frequency_brackets"];
    let get = |k: &str| b[k].as_u64().unwrap();
    (
        get("by_residual"),
        get("by_count"),
        get("count_runs"),
        c["frequency_bracket_relative"].as_f64().unwrap(),
    )
}

#[test]
fn the_drake_band_and_the_robot_bench_certify_mostly_by_residuals() {
    let (r, c, runs, e) = cli_certificate(&[
        "modes",
        "models/drake-300m.toml",
        "--band",
        "3:150",
        "--format",
        "json",
    ]);
    assert_eq!(r + c, 445);
    assert!(
        r >= 400 && runs <= 10,
        "{r} by residual, {c} counted in {runs} runs"
    );
    assert!(e <= 5.1e-8, "{e:e}");
    let (r, c, _, e) =
        cli_certificate(&["modes", "models/bench-final-robot.toml", "--format", "json"]);
    assert!(r >= 1 && r + c >= 1, "{r} / {c}");
    assert!(e <= 5.1e-8, "{e:e}");
}
