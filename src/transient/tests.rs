//! Tests of the time integration against closed forms, the harmonic solve and each other.

use super::movers::add_outer;
use super::*;
use crate::banded::{BandLdl, Scalar, C64};
use crate::mesh::Mesh;
use crate::modal::{self, Request};
use crate::model::Model;
use std::f64::consts::PI;

fn model(text: &str) -> Model {
    Model::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

const BENCH: &str = "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
    diameter = 0.0144\nyoungs_modulus = 71e9\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n";

/// A bench with `extra` lines and an idle force (zero amplitude) at 1 Hz, so that runs
/// are free vibrations.
fn free(extra: &str) -> Model {
    model(&format!(
        "{BENCH}{extra}\n[[forces]]\nposition = 3.66\namplitude = 0.0\nfrequency = 1.0\n"
    ))
}

fn settings(duration: f64, dt: f64, scheme: Scheme) -> Settings {
    let mut s = Settings::new(duration);
    s.dt_s = Some(dt);
    s.scheme = scheme;
    s.rms_periods = 1;
    s.stations = 3;
    s
}

fn modes(t: &Transient) -> Vec<modal::Mode> {
    let n = t.system().len();
    modal::solve(t.system(), Request::Lowest(n), &modal::Settings::default())
        .unwrap()
        .modes
}

/// Stored energy at sample `i` (J).
fn stored(run: &Run, i: usize) -> f64 {
    run.energy.kinetic_j[i] + run.energy.strain_j[i]
}

#[test]
fn spectral_analysis_reproduces_the_known_limits() {
    // average acceleration: |λ| = 1 and T̄/T = (ωΔt/2)/atan(ωΔt/2) exactly
    for wdt in [0.01, 0.2, 1.0, 5.0] {
        let s = Scheme::AVERAGE_ACCELERATION.spectral(wdt);
        assert!((s.spectral_radius - 1.0).abs() < 1e-12, "{wdt}: {s:?}");
        let want = 0.5 * wdt / (0.5 * wdt).atan();
        assert!((s.period_ratio.unwrap() / want - 1.0).abs() < 1e-10);
        assert!(s.damping_ratio.unwrap().abs() < 1e-12);
    }
    // generalized-α: spectral radius ρ∞ at ωΔt → ∞, and ≈ 1 for resolved modes
    for rho in [0.0, 0.5, 0.8, 1.0] {
        let g = Scheme::generalized_alpha(rho);
        let far = g.spectral(1e6).spectral_radius;
        assert!((far - rho).abs() < 1e-3, "ρ∞ = {rho}: {far}");
        let near = g.spectral(0.05);
        assert!(near.spectral_radius > 1.0 - 1e-5, "{near:?}");
    }
    // Newmark with γ > ½ damps to first order in ωΔt: ξ̄ ≈ (γ − ½) ωΔt / 2
    let s = Scheme::Newmark {
        beta: 0.3025,
        gamma: 0.6,
    }
    .spectral(0.01);
    assert!((s.damping_ratio.unwrap() / (0.1 * 0.01 / 2.0) - 1.0).abs() < 0.01);
    // rejected schemes
    assert!(Scheme::Newmark {
        beta: 0.0,
        gamma: 0.5
    }
    .check()
    .is_err());
    assert!(Scheme::Newmark {
        beta: 0.25,
        gamma: 0.4
    }
    .check()
    .is_err());
    assert!(Scheme::generalized_alpha(1.2).check().is_err());
    assert!(Scheme::generalized_alpha(0.0).check().is_ok());
}

#[test]
fn single_degree_of_freedom_limit_matches_the_closed_form_steady_state() {
    // a 1 kg mass at midspan of a nearly massless tensioned beam: k is the static
    // stiffness of the pinned beam-column under a central load, c = βk from Rayleigh β
    let (l, t, ei, m0): (f64, f64, f64, f64) = (2.0, 1000.0, 1.0, 1.0);
    let kappa = (t / ei).sqrt();
    let x = 0.5 * kappa * l;
    let k = 2.0 * t * kappa / (x - x.tanh());
    let wn = (k / m0).sqrt();
    let zeta = 0.05;
    let beta = 2.0 * zeta / wn;
    let f = 0.8 * wn / (2.0 * PI);
    let m = model(&format!(
        "[conductor]\nlength = {l}\nmass_per_length = 1e-7\ntension = {t}\nflexural_rigidity = {ei}\n\
         [supports]\nleft = \"pinned\"\nright = \"pinned\"\n\
         [[attachments]]\nposition = 1.0\nmass = {m0}\n\
         [damping]\nrayleigh_beta = {beta}\n\
         [[forces]]\nposition = 1.0\namplitude = 2.0\nfrequency = {f}\n"
    ));
    let dt = 1.0 / (400.0 * f);
    let mut s = settings(16.0 / (zeta * wn), dt, Scheme::AVERAGE_ACCELERATION);
    s.rms_periods = 10;
    s.probes_m = vec![1.0];
    let tr = Transient::with_mesh(&m, &s, Mesh::uniform(l, 200)).unwrap();
    let run = tr.run().unwrap();
    let w = 2.0 * PI * f;
    let want = C64::from_real(2.0) / C64::new(k - m0 * w * w, w * beta * k);
    let got = run.probes[0].fundamental_m;
    let (ea, ep) = (got.abs() / want.abs() - 1.0, got.arg() - want.arg());
    eprintln!("SDOF: amplitude error {ea:.2e}, phase error {ep:.2e} rad");
    assert!(ea.abs() < 2e-4 && ep.abs() < 2e-4, "{got:?} vs {want:?}");
    // the steady state is a pure sinusoid: RMS = amplitude/√2
    assert!((run.probes[0].rms_m * 2f64.sqrt() / got.abs() - 1.0).abs() < 1e-6);
}

#[test]
fn average_acceleration_conserves_energy_to_round_off_over_1e5_steps() {
    let m = free("[mesh]\nelements = 4");
    let s = settings(100.0, 1e-3, Scheme::AVERAGE_ACCELERATION);
    let tr = Transient::new(&m, &s).unwrap();
    let n = tr.system().len();
    assert!(n <= 20);
    let u0: Vec<f64> = (0..n).map(|i| 1e-3 * (1.0 + i as f64).sin()).collect();
    let v0: Vec<f64> = (0..n).map(|i| 0.1 * (2.0 * i as f64).cos()).collect();
    let run = tr.run_from(&u0, &v0).unwrap();
    assert_eq!(run.steps, 100_000);
    let e0 = stored(&run, 0);
    let drift = (0..run.time_s.len())
        .map(|i| (stored(&run, i) / e0 - 1.0).abs())
        .fold(0.0, f64::max);
    eprintln!("energy drift over 1e5 steps: {drift:.1e}");
    assert!(drift < 1e-11, "{drift:.1e}");
    // the same scheme with γ > ½ loses energy: the check can tell
    let lossy = Scheme::Newmark {
        beta: 0.3025,
        gamma: 0.6,
    };
    let run = Transient::new(&m, &settings(1.0, 1e-3, lossy))
        .unwrap()
        .run_from(&u0, &v0)
        .unwrap();
    assert!(stored(&run, run.time_s.len() - 1) < 0.99 * e0);
}

/// Zero crossings of a sampled signal (linearly interpolated).
fn crossings(t: &[f64], w: &[f64]) -> Vec<f64> {
    (1..w.len())
        .filter(|&i| w[i - 1] > 0.0 && w[i] <= 0.0 || w[i - 1] < 0.0 && w[i] >= 0.0)
        .map(|i| t[i - 1] + (t[i] - t[i - 1]) * w[i - 1] / (w[i - 1] - w[i]))
        .collect()
}

fn measured_period(m: &Model, scheme: Scheme, wdt: f64, periods: f64) -> (f64, f64) {
    let probe = Transient::new(m, &settings(1.0, 1e-3, scheme)).unwrap();
    let mode = &modes(&probe)[0];
    let omega = mode.omega();
    let dt = wdt / omega;
    let mut s = settings(periods * 2.0 * PI / omega, dt, scheme);
    s.probes_m = vec![3.66];
    s.every = Some(1);
    let tr = Transient::new(m, &s).unwrap();
    let run = tr
        .run_from(&mode.vector, &vec![0.0; mode.vector.len()])
        .unwrap();
    let z = crossings(&run.time_s, &run.probes[0].displacement_m);
    let half_periods = (z.len() - 1) as f64;
    let t_bar = 2.0 * (z[z.len() - 1] - z[0]) / half_periods;
    (t_bar * omega / (2.0 * PI), omega)
}

#[test]
fn period_elongation_of_average_acceleration_is_omega_dt_squared_over_12() {
    let m = free("[mesh]\nelements = 6");
    let mut prev = None;
    for wdt in [0.3, 0.15] {
        let (ratio, _) = measured_period(&m, Scheme::AVERAGE_ACCELERATION, wdt, 300.0);
        let formula = wdt * wdt / 12.0;
        let exact = 0.5 * wdt / (0.5 * wdt).atan() - 1.0;
        eprintln!(
            "ωΔt = {wdt}: ΔT/T measured {:.6e}, (ωΔt)²/12 = {formula:.6e}, exact {exact:.6e}",
            ratio - 1.0
        );
        assert!(((ratio - 1.0) / formula - 1.0).abs() < 0.01);
        assert!(((ratio - 1.0) / exact - 1.0).abs() < 1e-3);
        if let Some(p) = prev {
            // halving Δt divides the elongation by four
            let r: f64 = p / (ratio - 1.0);
            assert!((r - 4.0).abs() < 0.05, "{r}");
        }
        prev = Some(ratio - 1.0);
    }
    // generalized-α: the measured period is the amplification matrix's
    let g = Scheme::generalized_alpha(0.5);
    let (ratio, _) = measured_period(&m, g, 0.3, 200.0);
    let want = g.spectral(0.3).period_ratio.unwrap();
    assert!((ratio / want - 1.0).abs() < 1e-4, "{ratio} vs {want}");
}

#[test]
fn generalized_alpha_damps_the_highest_mode_and_stays_second_order() {
    let m = free("[mesh]\nelements = 4");
    let probe = Transient::new(&m, &settings(1.0, 1e-3, Scheme::default())).unwrap();
    let all = modes(&probe);
    let top = all.last().unwrap();
    let zero = vec![0.0; top.vector.len()];
    // the top mode at ωΔt ≫ 1: gen-α (ρ∞ = 0.5) wipes it out in 100 steps, Newmark keeps it
    let dt = 0.05;
    assert!(top.omega() * dt > 10.0, "ωΔt = {}", top.omega() * dt);
    let energy_left = |scheme: Scheme| {
        let tr = Transient::new(&m, &settings(6.0, dt, scheme)).unwrap();
        let run = tr.run_from(&top.vector, &zero).unwrap();
        let i100 = run
            .time_s
            .iter()
            .position(|&t| (t / dt).round() as usize >= 100)
            .unwrap();
        stored(&run, i100) / stored(&run, 0)
    };
    let ga = energy_left(Scheme::generalized_alpha(0.5));
    let nm = energy_left(Scheme::AVERAGE_ACCELERATION);
    eprintln!("top mode after 100 steps: energy ratio gen-α {ga:.1e}, Newmark {nm:.6}");
    assert!(ga < 1e-20, "{ga:.1e}");
    assert!((nm - 1.0).abs() < 1e-10, "{nm}");
    // and the lowest mode converges at second order
    let low = &all[0];
    let omega = low.omega();
    let tf = 2.0;
    let error = |scheme: Scheme, steps: usize| {
        let mut s = settings(tf, tf / steps as f64, scheme);
        s.probes_m = vec![3.66];
        let run = Transient::new(&m, &s)
            .unwrap()
            .run_from(&low.vector, &zero)
            .unwrap();
        let amp = probe.system().displacement_at(&low.vector, 3.66);
        let got = *run.probes[0].displacement_m.last().unwrap();
        (got - amp * (omega * tf).cos()).abs() / amp.abs()
    };
    for (scheme, order) in [
        (Scheme::generalized_alpha(0.5), 2.0),
        (Scheme::generalized_alpha(0.0), 2.0),
        (
            Scheme::Newmark {
                beta: 0.3025,
                gamma: 0.6,
            },
            1.0,
        ),
    ] {
        let (e1, e2) = (error(scheme, 1600), error(scheme, 3200));
        let p = (e1 / e2).log2();
        eprintln!("{scheme:?}: errors {e1:.2e}, {e2:.2e}, observed order {p:.3}");
        assert!((p - order).abs() < 0.1, "{scheme:?}: order {p}");
    }
}

const ROBOT: &str = "[[attachments]]\nname = \"robot\"\nposition = 1.3725\nmass = 0.404\n\
    absorber = { mass = 0.281, stiffness = 1000.0, damping = 5.0 }\n";

#[test]
fn forced_damped_energy_balance_holds_to_round_off() {
    let m = model(&format!(
        "{BENCH}{ROBOT}[damping]\nrayleigh_alpha = 0.5\nrayleigh_beta = 1e-4\n\
         [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 12.0\n"
    ));
    let mut s = Settings::new(3.0);
    s.rms_periods = 5;
    let tr = Transient::new(&m, &s).unwrap();
    let run = tr.run().unwrap();
    let win = *run.energy.input_work_j.last().unwrap();
    assert!(win > 0.0 && *run.energy.dissipated_j.last().unwrap() > 0.0);
    let worst = run
        .energy
        .residual_j()
        .iter()
        .fold(0.0f64, |a, r| a.max(r.abs()));
    eprintln!(
        "forced energy balance: worst residual {:.1e} of {win:.3e} J",
        worst
    );
    assert!(worst < 1e-11 * win, "{worst:.1e}");
    // generalized-α dissipates numerically: a positive residual, small at this Δt
    s.scheme = Scheme::generalized_alpha(0.5);
    let run = Transient::new(&m, &s).unwrap().run().unwrap();
    let r = *run.energy.residual_j().last().unwrap();
    assert!(r > 0.0 && r < 1e-2 * win, "{r:.2e} of {win:.2e}");
}

fn moving(motion: &str) -> Model {
    model(&format!(
        "{BENCH}[[attachments]]\nname = \"robot\"\nposition = 1.0\nmass = 0.404\n\
         absorber = {{ mass = 0.281, stiffness = 1000.0, damping = 0.5 }}\nmotion = {motion}\n\
         [[attachments]]\nname = \"weight\"\nposition = 5.0\nmass = 0.2\nmotion = {{ steps = [[0.5, 5.5], [1.2, 4.8]] }}\n\
         [[attachments]]\nname = \"fixed\"\nposition = 6.0\nabsorber = {{ mass = 0.1, stiffness = 800.0, damping = 0.2 }}\n\
         [damping]\nmodal_ratio = 0.01\n\
         [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 16.0\n"
    ))
}

#[test]
fn woodbury_and_refactoring_agree_for_moving_devices() {
    let m = moving("{ speed = 0.5, to = 2.5 }");
    let mut s = Settings::new(2.0);
    s.probes_m = vec![1.7, 3.66];
    s.every = Some(1);
    let a = Transient::new(&m, &s).unwrap().run().unwrap();
    s.robot_update = RobotUpdate::Refactor;
    let b = Transient::new(&m, &s).unwrap().run().unwrap();
    assert!(a.element_changes >= 5, "{}", a.element_changes);
    assert_eq!(a.element_changes, b.element_changes);
    let scale = a.u.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let diff =
        a.u.iter()
            .zip(&b.u)
            .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    assert!(diff < 1e-9 * scale, "{diff:.1e} of {scale:.1e}");
    for (p, q) in a.probes.iter().zip(&b.probes) {
        for (x, y) in p.acceleration_m_s2.iter().zip(&q.acceleration_m_s2) {
            assert!((x - y).abs() < 1e-8 * (1.0 + x.abs()));
        }
    }
    let (sa, sb) = (
        a.devices[0].stroke_m.as_ref().unwrap(),
        b.devices[0].stroke_m.as_ref().unwrap(),
    );
    assert!(sa.iter().zip(sb).all(|(x, y)| (x - y).abs() < 1e-12));
    // the paths: the robot at 0.5 m/s from 1.0 to 2.0 in 2 s; the weight jumps
    let robot = &a.devices[0].position_m;
    assert!((robot.last().unwrap() - 2.0).abs() < 1e-9);
    for (t, x) in a.time_s.iter().zip(&a.devices[1].position_m) {
        let want = if *t < 0.5 - 1e-12 {
            5.0
        } else if *t < 1.2 - 1e-12 {
            5.5
        } else {
            4.8
        };
        assert_eq!(*x, want, "t = {t}");
    }
    assert!(!a.devices[2].moving && a.devices[2].stroke_m.is_some());
}

#[test]
fn refactor_in_place_equals_a_fresh_factor() {
    let m = moving("{ speed = 0.5, to = 2.5 }");
    let tr = Transient::new(&m, &Settings::new(1.0)).unwrap();
    let mut work = tr.k_eff.clone();
    let pc = tr.system().coupling_at(2.345);
    add_outer(&mut work, &pc, 1e7);
    let fresh = BandLdl::factor(work.clone()).unwrap();
    let mut again = tr.ldl.clone();
    again.refactor(&work).unwrap();
    let n = tr.system().len();
    let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
    let (mut x, mut y) = (rhs.clone(), rhs.clone());
    fresh.solve_in_place(&mut x);
    again.solve_in_place(&mut y);
    assert_eq!(x, y);
}

#[test]
fn the_blocked_solve_is_as_accurate_as_the_plain_one_on_a_stiff_effective_matrix() {
    // 2000 elements of 3.7 mm: K* = K + M/(βΔt²) + … is dominated by the bending stiffness
    // and ill-conditioned, which is where a regrouped substitution could lose accuracy
    let m = model(&format!(
        "{BENCH}{ROBOT}[damping]\nrayleigh_alpha = 0.1\nrayleigh_beta = 1e-5\n\
         [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 32.0\n[mesh]\nelements = 2000\n"
    ));
    let tr = Transient::new(&m, &Settings::new(0.5)).unwrap();
    let n = tr.system().len();
    let want: Vec<f64> = (0..n).map(|i| (0.37 * i as f64).sin() + 0.5).collect();
    let mut rhs = vec![0.0; n];
    tr.k_eff.mul_vec(&want, &mut rhs);
    let inf = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let errors = |x: &[f64]| {
        let mut r = vec![0.0; n];
        tr.k_eff.mul_vec(x, &mut r);
        let res: Vec<f64> = r.iter().zip(&rhs).map(|(a, b)| a - b).collect();
        let fwd: Vec<f64> = x.iter().zip(&want).map(|(a, b)| a - b).collect();
        (inf(&res) / inf(&rhs), inf(&fwd) / inf(&want))
    };
    let (mut x, mut y) = (rhs.clone(), rhs.clone());
    tr.ldl.solve_in_place(&mut x);
    tr.blocked.solve_in_place(&mut y);
    let (plain, blocked) = (errors(&x), errors(&y));
    eprintln!(
        "residual, forward error: plain {:.1e}, {:.1e}; blocked {:.1e}, {:.1e}",
        plain.0, plain.1, blocked.0, blocked.1
    );
    // both backward stable (residual at round-off), and the blocked forward error no worse
    // than the plain one's (both are round-off times the condition of K*)
    assert!(
        plain.0 < 1e-14 && blocked.0 < 1e-14,
        "{plain:?} {blocked:?}"
    );
    assert!(blocked.1 < 4.0 * plain.1, "{plain:?} {blocked:?}");
}

/// Average-acceleration Newmark from rest written out plainly with the band matrices' own
/// products and the plain solve (the loop as it was before its passes were fused), every
/// right-hand side scaled by `1 + perturbation`: the final (u, v, a) and the work of the
/// dashpots.
fn plain_newmark(tr: &Transient, steps: usize, perturbation: f64) -> [Vec<f64>; 3] {
    let n = tr.system().len();
    let c = tr.coef;
    let (mut u, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut p, mut q, mut rhs, mut cq) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut mean, mut delta) = (vec![0.0; n], vec![0.0; n]);
    let mut dissipated = 0.0;
    for step in 1..=steps {
        let t1 = step as f64 * tr.plan.dt_s;
        for i in 0..n {
            p[i] = c.p0 * u[i] + c.p2 * v[i] + c.p3 * a[i];
            q[i] = c.q1 * u[i] + c.q4 * v[i] + c.q5 * a[i];
        }
        tr.m.mul_vec(&p, &mut rhs);
        tr.c.mul_vec(&q, &mut cq);
        for i in 0..n {
            rhs[i] += cq[i];
        }
        for l in &tr.loads {
            l.coupling.add_force(&mut rhs, l.at(t1));
        }
        rhs.iter_mut().for_each(|x| *x *= 1.0 + perturbation);
        tr.ldl.solve_in_place(&mut rhs);
        for i in 0..n {
            delta[i] = rhs[i] - u[i];
            let vn = c.c1 * delta[i] + c.c4 * v[i] + c.c5 * a[i];
            a[i] = c.c0 * delta[i] - c.c2 * v[i] - c.c3 * a[i];
            mean[i] = 0.5 * (v[i] + vn);
            v[i] = vn;
            u[i] = rhs[i];
        }
        tr.c.mul_vec(&mean, &mut cq);
        dissipated += delta.iter().zip(&cq).map(|(x, y)| x * y).sum::<f64>();
    }
    [u, v, [a, vec![dissipated]].concat()]
}

#[test]
fn the_step_equals_a_plain_newmark_step_on_a_damped_system_with_an_absorber() {
    // the time loop's step (products by diagonals, one update pass, blocked solve) against
    // the plain one. Any change of rounding moves the state by round-off times the
    // condition of K* (and a by the 4/Δt² of its update on top), so the measure of "equal
    // to round-off" is the gap that a one-ulp change of every right-hand side opens
    let m = model(&format!(
        "{BENCH}{ROBOT}[damping]\nrayleigh_alpha = 0.5\nrayleigh_beta = 1e-4\n\
         [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 12.0\n"
    ));
    let mut s = Settings::new(0.1);
    s.rms_periods = 1;
    let tr = Transient::new(&m, &s).unwrap();
    let run = tr.run().unwrap();
    assert!(run.steps >= 300, "{}", run.steps);
    let n = tr.system().len();
    let plain = plain_newmark(&tr, run.steps, 0.0);
    let ulp = plain_newmark(&tr, run.steps, f64::EPSILON);
    let inf = |x: &[f64]| x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let gap = |x: &[f64], y: &[f64]| {
        let d: Vec<f64> = x.iter().zip(y).map(|(p, q)| p - q).collect();
        inf(&d) / inf(y)
    };
    let dissipated = *run.energy.dissipated_j.last().unwrap();
    assert!(plain[2][n] > 0.0);
    let fused = [&run.u[..], &run.v[..], &run.a[..], &[dissipated][..]];
    let reference = [&plain[0][..], &plain[1][..], &plain[2][..n], &plain[2][n..]];
    let perturbed = [&ulp[0][..], &ulp[1][..], &ulp[2][..n], &ulp[2][n..]];
    for (name, ((f, r), e)) in ["u", "v", "a", "dissipated"]
        .iter()
        .zip(fused.iter().zip(&reference).zip(&perturbed))
    {
        let (g, g_ulp) = (gap(f, r), gap(e, r));
        eprintln!(
            "{} steps, {name}: relative gap {g:.1e} (one ulp: {g_ulp:.1e})",
            run.steps
        );
        assert!(
            g < 1e-12 || g < 2.0 * g_ulp,
            "{name}: {g:.1e} against {g_ulp:.1e}"
        );
        assert!(g < 1e-9, "{name}: {g:.1e}");
    }
}
