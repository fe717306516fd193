//! Stockbridge dampers as unknowns of the modal, harmonic and transient systems, checked
//! against references computed here: the clamped arm's own 2-DOF eigenproblem and the poles
//! of the impedance, the exact dynamic-stiffness solution (count and frequencies), modal
//! superposition against the direct harmonic solve, and the time response's steady state
//! against a frequency-domain solve with the same equivalent viscous damping.

#![allow(clippy::needless_range_loop)]

mod common;

use common::model;
use spanfe::banded::C64;
use spanfe::exact;
use spanfe::fe;
use spanfe::harmonic::Harmonic;
use spanfe::mesh::Mesh;
use spanfe::modal::{Request, Settings};
use spanfe::modal_table;
use spanfe::sparse::{Pattern, SymCsc};
use spanfe::transient::{Scheme, Transient};
use std::f64::consts::PI;

/// The "Z5" damper of `models/drake-300m-aeolian.toml` (pallas-dohl's example values) at
/// `x` m, with messenger loss factor `eta`.
fn z5(x: f64, eta: f64) -> String {
    format!(
        "[[attachments]]\nname = \"z5\"\nposition = {x}\n\
         stockbridge = {{ clamp_mass = 0.3532, arms = [\n\
         {{ length = 0.157, messenger_flexural_rigidity = 4.903, loss_factor = {eta}, messenger_mass_per_length = 0.7683, mass = 0.8633, rotary_inertia = 1.815e-3, cg_offset = 0.02 }},\n\
         {{ length = 0.113, messenger_flexural_rigidity = 4.903, loss_factor = {eta}, messenger_mass_per_length = 0.7683, mass = 0.7652, rotary_inertia = 9.614e-4, cg_offset = 0.01 }},\n\
         ] }}\n"
    )
}

/// Drake conductor data (as in `models/drake-300m.toml`) on a span of `length` m, clamped.
fn drake(length: f64, extra: &str) -> String {
    format!(
        "[conductor]\nlength = {length}\nmass_per_length = 1.628\ntension = 28000.0\n\
         diameter = 0.02814\nflexural_rigidity = 1773.0\n\
         [supports]\nleft = \"clamped\"\nright = \"clamped\"\n{extra}"
    )
}

/// The clamped arm's eigenvalues ω² (rad²/s²) from its 2×2 tip problem, written out here:
/// cantilever tip stiffness EI/l³ [12, −6l; −6l, 4l²], tip block of the messenger's consistent
/// mass μl/420 [156, −22l; −22l, 4l²] plus the counterweight (c.g. at w − eθ).
fn arm_eigenvalues(l: f64, ei: f64, mu: f64, m: f64, j: f64, e: f64) -> [f64; 2] {
    let k = [
        [12.0 * ei / l.powi(3), -6.0 * ei / (l * l)],
        [-6.0 * ei / (l * l), 4.0 * ei / l],
    ];
    let f = mu * l / 420.0;
    let mm = [
        [156.0 * f + m, -22.0 * l * f - m * e],
        [-22.0 * l * f - m * e, 4.0 * l * l * f + m * e * e + j],
    ];
    let a = mm[0][0] * mm[1][1] - mm[0][1] * mm[0][1];
    let b = -(k[0][0] * mm[1][1] + k[1][1] * mm[0][0] - 2.0 * k[0][1] * mm[0][1]);
    let c = k[0][0] * k[1][1] - k[0][1] * k[0][1];
    let d = (b * b - 4.0 * a * c).sqrt();
    [(-b - d) / (2.0 * a), (-b + d) / (2.0 * a)]
}

/// The sub-matrix of `a` on the unknowns `keep`, as a new sparse matrix.
fn restrict(a: &SymCsc, keep: &[usize]) -> SymCsc {
    let n = keep.len();
    let d = a.to_dense();
    let pairs: Vec<(usize, usize)> = (0..n).flat_map(|i| (0..n).map(move |j| (i, j))).collect();
    let mut out = SymCsc::zeros(std::sync::Arc::new(Pattern::from_pairs(n, pairs)));
    for i in 0..n {
        for j in 0..=i {
            out.add_sym(i, j, d[keep[i]][keep[j]]);
        }
    }
    out
}

#[test]
fn the_damper_on_a_fixed_clamp_has_its_arms_own_frequencies_the_poles_of_its_impedance() {
    let m = model(&drake(20.0, &z5(7.0, 0.0)));
    let sys = fe::discretise(&m, Mesh::uniform(20.0, 20)).unwrap();
    // holding the conductor leaves the tips: the damper on a fixed clamp
    let tips: Vec<usize> = sys.dofs.stockbridge[0].iter().flatten().copied().collect();
    assert_eq!(tips.len(), 4);
    let pairs =
        spanfe::modal::dense::all_eigenpairs(&restrict(&sys.k, &tips), &restrict(&sys.m, &tips))
            .unwrap();
    let mut want: Vec<f64> = arm_eigenvalues(0.157, 4.903, 0.7683, 0.8633, 1.815e-3, 0.02)
        .into_iter()
        .chain(arm_eigenvalues(
            0.113, 4.903, 0.7683, 0.7652, 9.614e-4, 0.01,
        ))
        .collect();
    want.sort_by(f64::total_cmp);
    let damper = m.stockbridges[0].damper;
    for ((lam, _), w) in pairs.iter().zip(&want) {
        let f = lam.sqrt() / (2.0 * PI);
        eprintln!(
            "clamped arm mode {f:.6} Hz (2-DOF reference {:.6} Hz)",
            w.sqrt() / (2.0 * PI)
        );
        assert!((lam / w - 1.0).abs() < 1e-12, "{lam} vs {w}");
        // a pole of the impedance: |Z| grows without bound as ω → ω_i
        let omega = lam.sqrt();
        let z = |eps: f64| damper.impedance(omega * (1.0 + eps)).abs();
        assert!(
            z(1e-7) > 1e4 * z(1e-2) && z(-1e-7) > 1e4 * z(-1e-2),
            "{f} Hz"
        );
    }
}

#[test]
fn a_span_with_dampers_has_the_exact_solvers_modes_count_and_frequencies() {
    // 40 m of Drake, one Z5 damper 1 m from each clamp; the band holds all four arm
    // resonances (11.3–66.2 Hz)
    let text = drake(
        40.0,
        &format!(
            "{}{}",
            z5(1.0, 0.1334),
            z5(39.0, 0.1334).replace("z5", "z5b")
        ),
    );
    let m = model(&text);
    let (lo, hi) = (3.0, 200.0);
    let table = modal_table::analyse(
        &m,
        Request::Band {
            lo_hz: lo,
            hi_hz: hi,
        },
        &Settings::default(),
    )
    .unwrap();
    let (_, want) = exact::natural_frequencies_between_hz(&m, lo, hi);
    assert_eq!(table.rows.len(), want.len(), "band count");
    let mut bare = m.clone();
    bare.stockbridges.clear();
    let (_, without) = exact::natural_frequencies_between_hz(&bare, lo, hi);
    // each damper's four arm modes are in the band, as the exact count says
    assert_eq!(
        want.len(),
        without.len() + 8,
        "{} vs {}",
        want.len(),
        without.len()
    );
    let mut worst: f64 = 0.0;
    let mut worst_ratio: f64 = 0.0;
    for (r, e) in table.rows.iter().zip(&want) {
        let err = (r.frequency_hz / e - 1.0).abs();
        worst = worst.max(err);
        worst_ratio = worst_ratio.max(err / r.estimated_error);
        assert!(
            err <= 2.5 * r.estimated_error + 1e-10 && err < 1e-6,
            "mode {} at {} Hz, exact {e}: error {err:.2e}, estimate {:.2e}",
            r.n,
            r.frequency_hz,
            r.estimated_error
        );
        assert_eq!(r.devices.len(), 2);
    }
    eprintln!(
        "{} modes in {lo}–{hi} Hz: worst relative error {worst:.2e}, worst actual/estimate {worst_ratio:.2}",
        want.len()
    );
    // the arm modes are device modes: the counterweight moves far more than the conductor
    let tip = |r: &spanfe::modal_table::ModeRow| {
        r.devices
            .iter()
            .filter_map(|d| d.absorber_relative_amplitude)
            .fold(0.0f64, |a, v| a.max(v.abs()))
    };
    let mut by_tip: Vec<(f64, f64)> = table
        .rows
        .iter()
        .map(|r| (tip(r), r.frequency_hz))
        .collect();
    by_tip.sort_by(|a, b| b.0.total_cmp(&a.0));
    eprintln!(
        "largest tip/conductor amplitudes (ratio, Hz): {:?}",
        &by_tip[..10]
    );
    let arm_modes = by_tip.iter().filter(|(t, _)| *t > 1.0).count();
    assert!(arm_modes >= 4, "{arm_modes}");
}

/// A short bench-like span with a damper, undamped except the messengers (loss `eta`).
fn bench_with_damper(eta: f64, extra: &str) -> spanfe::model::Model {
    model(&format!(
        "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
         flexural_rigidity = 149.9\n[supports]\nleft = \"pinned\"\nright = \"clamped\"\n\
         {}{extra}[[forces]]\nposition = 3.1\namplitude = 1.0\nfrequency = 20.0\n",
        z5(2.2, eta)
    ))
}

#[test]
fn the_undamped_harmonic_solve_is_modal_superposition_and_the_lossy_one_is_exact() {
    let m = bench_with_damper(0.0, "");
    let sys = fe::discretise(&m, Mesh::uniform(7.32, 30)).unwrap();
    let pairs = spanfe::modal::dense::all_eigenpairs(&sys.k, &sys.m).unwrap();
    let mut f = vec![0.0; sys.len()];
    sys.forces[0].add_force(&mut f, 1.0);
    let h = Harmonic::new(&m, &sys).unwrap();
    let mut worst: f64 = 0.0;
    for f_hz in [5.3, 21.7, 47.0, 96.5] {
        let w2 = (2.0 * PI * f_hz).powi(2);
        let mut modal = vec![0.0; sys.len()];
        for (lam, phi) in &pairs {
            let q = phi.iter().zip(&f).map(|(a, b)| a * b).sum::<f64>() / (lam - w2);
            for (u, p) in modal.iter_mut().zip(phi) {
                *u += q * p;
            }
        }
        let u = h.solve(f_hz).unwrap();
        let scale = modal.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let diff = u
            .iter()
            .zip(&modal)
            .map(|(a, b)| (*a - C64::new(*b, 0.0)).abs())
            .fold(0.0f64, f64::max);
        worst = worst.max(diff / scale);
    }
    eprintln!("harmonic vs modal superposition (η = 0): {worst:.2e}");
    assert!(worst < 1e-8, "{worst:.2e}");

    // with loss, the arms' unknowns reproduce the exact solver's condensed damper (its own
    // arm matrices, EI_m(1 + iη)) to the mesh's accuracy, converging with the mesh
    let lossy = bench_with_damper(0.1334, "");
    let points = [1.0, 2.2, 3.1, 5.5];
    let mut errors = Vec::new();
    for n in [60, 120] {
        let sys = fe::discretise(&lossy, Mesh::with_breakpoints(7.32, &[2.2, 3.1], n)).unwrap();
        let h = Harmonic::new(&lossy, &sys).unwrap();
        let mut worst: f64 = 0.0;
        for f_hz in [12.0, 31.0, 58.0] {
            let u = h.solve(f_hz).unwrap();
            let want = exact::harmonic_displacement(&lossy, f_hz, 3.1, 1.0, &points, 0.0).unwrap();
            let scale = want.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for (x, w) in points.iter().zip(&want) {
                worst = worst.max((sys.displacement_at(&u, *x) - *w).abs() / scale);
            }
        }
        errors.push(worst);
    }
    eprintln!(
        "lossy harmonic vs exact: {:.2e} (60 elements), {:.2e} (120)",
        errors[0], errors[1]
    );
    assert!(errors[1] < 2e-4, "{errors:?}");
    // cubic elements: the displacement error falls by about 2⁴ when h halves (a wrong
    // damper coupling would converge to another limit and stall)
    assert!(errors[0] / errors[1] > 12.0, "{errors:?}");
}

#[test]
fn the_transient_steady_state_is_the_harmonic_solve_with_the_equivalent_viscous_damping() {
    // Rayleigh damping on the conductor so the start-up transient dies; the messengers' loss
    // as the equivalent viscous damping the time integration states
    let m = bench_with_damper(
        0.1334,
        "[damping]\nrayleigh_alpha = 5.0\nrayleigh_beta = 2e-5\n",
    );
    let f_hz = 20.0;
    let run_at = |dt: f64| {
        let mut s = spanfe::transient::Settings::new(10.0);
        s.dt_s = Some(dt);
        s.scheme = Scheme::AVERAGE_ACCELERATION;
        s.rms_periods = 20;
        s.stations = 3;
        s.probes_m = vec![3.1, 5.5];
        let tr =
            Transient::with_mesh(&m, &s, Mesh::with_breakpoints(7.32, &[2.2, 3.1], 30)).unwrap();
        let run = tr.run().unwrap();
        (tr, run)
    };
    let dts = [1.0 / (100.0 * f_hz), 1.0 / (200.0 * f_hz)];
    let (tr, run) = run_at(dts[0]);
    let (_, fine) = run_at(dts[1]);
    assert!(tr.damping().describe().contains("Stockbridge"));
    // the same matrices in the frequency domain: (K + iωC − ω²M) u = f, dense complex solve
    let sys = tr.system();
    let c = tr.damping_matrix();
    let n = sys.len();
    let (kd, md, cd) = (sys.k.to_dense(), sys.m.to_dense(), c.to_dense());
    let w = 2.0 * PI * f_hz;
    let mut a: Vec<Vec<C64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| C64::new(kd[i][j] - w * w * md[i][j], w * cd[i][j]))
                .collect()
        })
        .collect();
    let mut b = vec![C64::new(0.0, 0.0); n];
    sys.forces[0].add_force(&mut b, C64::new(1.0, 0.0));
    // Gaussian elimination with partial pivoting
    for col in 0..n {
        let p = (col..n)
            .max_by(|&x, &y| a[x][col].abs().total_cmp(&a[y][col].abs()))
            .unwrap();
        a.swap(col, p);
        b.swap(col, p);
        for r in col + 1..n {
            let fct = a[r][col] / a[col][col];
            for k in col..n {
                let v = a[col][k];
                a[r][k] -= fct * v;
            }
            let v = b[col];
            b[r] -= fct * v;
        }
    }
    let mut u = vec![C64::new(0.0, 0.0); n];
    for r in (0..n).rev() {
        let mut s = b[r];
        for k in r + 1..n {
            s -= a[r][k] * u[k];
        }
        u[r] = s / a[r][r];
    }
    // F sin ωt: the phasor's response is u (amplitude, phase relative to the force)
    for (k, x) in [3.1, 5.5].into_iter().enumerate() {
        let want = sys.displacement_at(&u, x);
        let e: Vec<f64> = [&run, &fine]
            .iter()
            .map(|r| (r.probes[k].fundamental_m - want).abs() / want.abs())
            .collect();
        eprintln!(
            "transient vs harmonic at {x} m: relative {:.2e} (ωΔt = {:.3}), {:.2e} (ωΔt = {:.3})",
            e[0],
            w * dts[0],
            e[1],
            w * dts[1]
        );
        // the integrator's error, O(Δt²): it falls by about 4 when Δt halves, and the
        // Richardson extrapolation of the two runs lands on the harmonic solve
        let (c, f) = (run.probes[k].fundamental_m, fine.probes[k].fundamental_m);
        let extrapolated = (f.scale(4.0) - c).scale(1.0 / 3.0);
        let er = (extrapolated - want).abs() / want.abs();
        eprintln!("  Richardson extrapolation: {er:.2e}");
        assert!(
            e[1] < 3e-3 && e[0] / e[1] > 3.5 && er < 0.1 * e[1],
            "{e:?} {er:.2e}"
        );
    }
}

#[test]
fn studies_flag_each_arm_resonance_as_the_dampers_own_mode() {
    // 30 m of Drake with one Z5 damper: the band 3–80 Hz holds all four arm resonances
    // (11.3, 18.3, 38.1, 66.2 Hz on a fixed clamp)
    let m = model(&drake(30.0, &z5(4.0, 0.1334)));
    let (lo, hi) = (3.0, 80.0);
    let table = modal_table::analyse(
        &m,
        Request::Band {
            lo_hz: lo,
            hi_hz: hi,
        },
        &Settings::default(),
    )
    .unwrap();
    let mut bare = m.clone();
    bare.stockbridges.clear();
    let (_, with) = exact::natural_frequencies_between_hz(&m, lo, hi);
    let (_, without) = exact::natural_frequencies_between_hz(&bare, lo, hi);
    assert_eq!(table.rows.len(), with.len());
    // the exact count says how many modes the damper adds to the band: that many are its own
    let own = spanfe::study::absorber_modes(&m, &table);
    assert_eq!(own.len(), with.len() - without.len(), "own modes {own:?}");
    let mut sorted = own.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), own.len(), "{own:?}");
    // each is a device mode (most of its kinetic energy in the arm tips, from the tips'
    // unknowns and the arms' mass blocks), one near each arm resonance
    let sys = &table.system;
    let tips = sys.dofs.stockbridge[0];
    let tip_share = |j: usize| {
        let u = &table.vectors[j];
        let mut e = 0.0;
        for (side, arm) in m.stockbridges[0].damper.arms.iter().enumerate() {
            let mm = arm.matrices().mass;
            let q = [tips[2 * side], tips[2 * side + 1]].map(|d| d.map_or(0.0, |d| u[d]));
            for a in 0..2 {
                for b in 0..2 {
                    e += q[a] * mm[2 + a][2 + b] * q[b];
                }
            }
        }
        e / sys.m.bilinear(u, u)
    };
    let mut resonances: Vec<f64> = m.stockbridges[0].damper.resonances_hz().to_vec();
    for &j in &own {
        eprintln!(
            "own mode {} at {} Hz: arm tips' share of the kinetic energy {:.3}",
            table.rows[j].n,
            table.rows[j].frequency_hz,
            tip_share(j)
        );
        // (the messengers carry the rest, and near tuning a conductor mode shares it)
        assert!(tip_share(j) > 0.25, "mode {j}: {}", tip_share(j));
        // and no conductor mode nearby moves the tips as much
        let f = table.rows[j].frequency_hz;
        for k in 0..table.rows.len() {
            let fk = table.rows[k].frequency_hz;
            if !own.contains(&k) && (fk / f - 1.0).abs() < 0.2 {
                assert!(
                    tip_share(k) < tip_share(j),
                    "mode {k} at {fk} Hz beside {j}"
                );
            }
        }
        let f = table.rows[j].frequency_hz;
        let (k, r) = resonances
            .iter()
            .copied()
            .enumerate()
            .min_by(|a, b| (a.1 / f - 1.0).abs().total_cmp(&(b.1 / f - 1.0).abs()))
            .unwrap();
        assert!(
            (r / f - 1.0).abs() < 0.1,
            "mode at {f} Hz, arm resonance {r} Hz"
        );
        resonances.remove(k);
    }
    // the rest are the conductor's, ranked 1, 2, … like the bare span's
    let ranks = spanfe::study::conductor_ranks(&m, &table);
    let conductor: Vec<usize> = ranks.iter().flatten().copied().collect();
    assert_eq!(conductor, (1..=without.len()).collect::<Vec<_>>());
    for (j, r) in ranks.iter().enumerate() {
        assert_eq!(r.is_none(), own.contains(&j));
    }
}

#[test]
fn a_study_flags_the_bare_spans_arm_mode_as_a_device_mode() {
    // the 30 m line with its Z5 damper, a 0.5 kg mass studied at 11 m: the bare span (the
    // line without the mass) has the damper's first arm mode at rank 6 (near 11.3 Hz)
    let dir = std::env::temp_dir().join(format!("spanfe-sb-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let line = drake(30.0, &z5(4.0, 0.1334));
    std::fs::write(dir.join("line.toml"), &line).unwrap();
    let bare = model(&line);
    let table = modal_table::analyse(&bare, Request::Lowest(8), &Settings::default()).unwrap();
    let own = spanfe::study::absorber_modes(&bare, &table);
    assert_eq!(
        own,
        vec![5],
        "the bare span's own modes (row indices) {own:?}"
    );
    let text = "model = \"line.toml\"\n[device]\nname = \"mass\"\nposition = 11.0\nmass = 0.5\n\
                [[axis]]\nkey = \"mass\"\nvalues = [0.5]\n\
                [output]\nmodes = [1, 2, 3, 4, 5, 6, 7]\nmode = 3\n";
    let study = spanfe::study::Study::from_toml_str(text, "study.toml", &dir).unwrap();
    let refs = spanfe::study::references(&study, &[0]).unwrap();
    let rows = spanfe::study::run(&study, &refs, &[0]).unwrap();
    let header = study.columns();
    let line = rows[0].csv();
    let cells: Vec<&str> = line.trim_end().split(',').collect();
    assert_eq!(cells.len(), header.len(), "{line}");
    let cell = |name: &str| cells[header.iter().position(|h| h == name).unwrap()];
    for n in 1..=7 {
        let flag = cell(&format!("flag{n}"));
        // the arm mode is the damper's own; the conductor modes keep their order
        assert_eq!(flag.contains("absorber_mode"), n == 6, "flag{n} = {flag:?}");
        assert!(!flag.contains("order_change"), "flag{n} = {flag:?}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_damper_sharing_a_neighbours_node_states_what_its_moment_costs() {
    // two Z5 dampers 0.2 mm apart on 20 m of Drake: the second shares the first's node, and
    // its clamp moment acts inside an element, where the linear w'' cannot follow the
    // curvature jump it makes
    let text = drake(
        20.0,
        &format!("{}{}", z5(5.0, 0.0), z5(5.0002, 0.0).replace("z5", "z5b")),
    );
    let m = model(&text);
    let table = modal_table::analyse(&m, Request::Lowest(8), &Settings::default()).unwrap();
    let exact = exact::natural_frequencies_hz(&m, 8);
    let (e, xi) = table.system.mesh.locate(5.0002);
    assert!(xi > 0.0 && xi < 1.0, "element {e}, ξ = {xi}: off the nodes");
    let mut worst_ratio: f64 = 0.0;
    for (r, f) in table.rows.iter().zip(&exact) {
        let err = (r.frequency_hz / f - 1.0).abs();
        worst_ratio = worst_ratio.max(err / r.estimated_error);
        assert!(r.placement_error > 0.0);
        assert!(
            err <= 2.5 * r.estimated_error + 1e-10,
            "mode {}: error {err:.2e}, estimate {:.2e} (placement {:.2e})",
            r.n,
            r.estimated_error,
            r.placement_error
        );
    }
    eprintln!(
        "worst actual/estimate {worst_ratio:.2}; within tolerance: {}",
        table.within_tolerance()
    );
    // the moment's term is what a finer mesh cannot remove: with it the estimate is honest
    // whether or not the table meets the tolerance, and the report says which
    assert_eq!(
        table.within_tolerance(),
        table.estimated_error() <= m.mesh.tolerance
    );
}
