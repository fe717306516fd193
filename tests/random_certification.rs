//! Random configurations certified against the exact dynamic-stiffness solution: the band's
//! count against the Wittrick–Williams count, every frequency against the exact roots, and
//! repeated eigenvalues returned with M-orthogonal vectors.
//!
//! The generator is seeded and covers what users bring: spans of 1–1000 m, strings to stiff
//! beams (EI/(T L²) from 10⁻⁹ to 1), pinned and clamped ends in every mix, 0–4 point masses
//! and 0–3 absorbers (some carried by a mass: robots), identical devices placed symmetrically,
//! absorbers tuned exactly to a conductor mode and hung at one of its nodes (an exactly
//! repeated eigenvalue), and devices a hair apart or a hair from a support; and 0–2 Stockbridge
//! dampers (drawn from their own stream, so the other devices of a seed stay as they were),
//! their arms tuned between 0.5 and 10 times the string's fundamental. Every configuration
//! the quintic element accepts (no Stockbridge damper) is certified again with
//! `element = "quintic"`, to the same checks, and its figures are printed apart. Every run
//! prints its figures; `cargo test --release --test random_certification -- --ignored` runs
//! 10 000.

use spanfe::exact;
use spanfe::modal::{Request, Settings};
use spanfe::modal_table::{self, ModalTable};
use spanfe::model::Model;

mod common;

use common::Rng;

/// Relative tolerance the configurations are meshed for (and checked against).
const TOLERANCE: f64 = 1e-6;

/// One random configuration as model text, and what makes it special.
fn configuration(seed: u64) -> (String, &'static str) {
    let mut r = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let length = r.log_uniform(1.0, 1000.0);
    let mass = r.log_uniform(0.1, 3.0);
    let tension = r.log_uniform(100.0, 1e5);
    let stiffness_ratio = r.log_uniform(1e-9, 1.0);
    let ei = stiffness_ratio * tension * length * length;
    let ends = ["pinned", "clamped"];
    let (left, right) = (ends[r.below(2)], ends[r.below(2)]);
    let span_mass = mass * length;
    // the bare string's fundamental sets the absorber tunings
    let f1 = (tension / mass).sqrt() / (2.0 * length);
    let mut devices: Vec<String> = Vec::new();
    let kind = r.below(6);
    let what;
    let absorber = |r: &mut Rng, f_hz: f64| {
        let ma = r.log_uniform(0.005, 0.2) * span_mass;
        let k = ma * (2.0 * std::f64::consts::PI * f_hz).powi(2);
        format!("absorber = {{ mass = {ma}, stiffness = {k} }}")
    };
    match kind {
        0 => {
            what = "general";
            for _ in 0..r.below(5) {
                let x = r.uniform(0.02, 0.98) * length;
                devices.push(format!(
                    "position = {x}\nmass = {}",
                    r.log_uniform(0.01, 0.5) * span_mass
                ));
            }
            for _ in 0..r.below(4) {
                let x = r.uniform(0.02, 0.98) * length;
                let f = f1 * r.uniform(0.5, 8.0);
                let carried = if r.next() < 0.5 {
                    format!("mass = {}\n", r.log_uniform(0.01, 0.2) * span_mass)
                } else {
                    String::new()
                };
                devices.push(format!("position = {x}\n{carried}{}", absorber(&mut r, f)));
            }
        }
        1 => {
            what = "identical devices placed symmetrically";
            let x = r.uniform(0.05, 0.45) * length;
            let md = r.log_uniform(0.01, 0.5) * span_mass;
            for p in [x, length - x] {
                devices.push(format!("position = {p}\nmass = {md}"));
            }
            if r.next() < 0.5 {
                let f = f1 * r.uniform(0.5, 6.0);
                let a = absorber(&mut r, f);
                for p in [0.5 * x, length - 0.5 * x] {
                    devices.push(format!("position = {p}\n{a}"));
                }
            }
        }
        2 => {
            what = "absorbers tuned to a mode at its nodes (repeated eigenvalues)";
            // pinned–pinned: mode n of the bare tensioned beam is sin(nπx/L) whatever EI, its
            // nodes at jL/n; absorbers there leave it alone and, tuned to it, repeat it
            let n = 2 + r.below(4);
            let fn_hz = spanfe::analytic::pinned_beam_frequency_hz(n, length, tension, ei, mass);
            let count = (1 + r.below(2)).min(n - 1);
            for j in 1..=count {
                let a = absorber(&mut r, fn_hz);
                devices.push(format!("position = {}\n{a}", j as f64 * length / n as f64));
            }
            return (
                model_text(length, mass, tension, ei, "pinned", "pinned", &devices),
                what,
            );
        }
        3 => {
            what = "devices a hair apart";
            let x = r.uniform(0.1, 0.9) * length;
            let gap = length * 10f64.powf(-r.uniform(3.0, 12.0));
            for p in [x, x + gap] {
                devices.push(format!(
                    "position = {p}\nmass = {}",
                    r.log_uniform(0.01, 0.3) * span_mass
                ));
            }
        }
        4 => {
            what = "a device a hair from a support";
            let gap = length * 10f64.powf(-r.uniform(3.0, 12.0));
            let p = if r.next() < 0.5 { gap } else { length - gap };
            devices.push(format!(
                "position = {p}\nmass = {}",
                r.log_uniform(0.01, 0.5) * span_mass
            ));
            let x = r.uniform(0.1, 0.9) * length;
            devices.push(format!(
                "position = {x}\nmass = {}",
                r.log_uniform(0.01, 0.3) * span_mass
            ));
        }
        _ => {
            what = "an absorber tuned exactly to a bare mode";
            let n = 1 + r.below(5);
            let fn_hz = if left == "pinned" && right == "pinned" {
                spanfe::analytic::pinned_beam_frequency_hz(n, length, tension, ei, mass)
            } else {
                f1 * n as f64
            };
            let x = r.uniform(0.05, 0.95) * length;
            devices.push(format!("position = {x}\n{}", absorber(&mut r, fn_hz)));
        }
    }
    // Stockbridge dampers from a stream of their own
    let mut q = Rng(seed.wrapping_mul(0xd1b5_4a32_d192_ed03) | 1);
    for _ in 0..q.below(3) {
        let x = q.uniform(0.02, 0.98) * length;
        let arm = |q: &mut Rng| {
            let m = q.log_uniform(0.001, 0.05) * span_mass;
            let l = q.log_uniform(0.05, 0.3);
            let f = q.log_uniform(0.5, 10.0) * f1;
            let ei = m * (2.0 * std::f64::consts::PI * f).powi(2) * l.powi(3) / 3.0;
            let j = m * (q.uniform(0.1, 0.5) * l).powi(2);
            let e = q.uniform(0.0, 0.3) * l;
            let mu = if q.below(2) == 0 {
                0.0
            } else {
                q.log_uniform(0.01, 0.1) * m / l
            };
            format!(
                "{{ length = {l}, messenger_flexural_rigidity = {ei}, loss_factor = 0.1, \
                 messenger_mass_per_length = {mu}, mass = {m}, rotary_inertia = {j}, cg_offset = {e} }}"
            )
        };
        let clamp = q.log_uniform(0.001, 0.02) * span_mass;
        let (a, b) = (arm(&mut q), arm(&mut q));
        devices.push(format!(
            "position = {x}\nstockbridge = {{ clamp_mass = {clamp}, arms = [{a}, {b}] }}"
        ));
    }
    (
        model_text(length, mass, tension, ei, left, right, &devices),
        what,
    )
}

fn model_text(
    length: f64,
    mass: f64,
    tension: f64,
    ei: f64,
    left: &str,
    right: &str,
    devices: &[String],
) -> String {
    let mut s = format!(
        "[conductor]\nlength = {length}\nmass_per_length = {mass}\ntension = {tension}\n\
         flexural_rigidity = {ei}\n[supports]\nleft = \"{left}\"\nright = \"{right}\"\n\
         [mesh]\ntolerance = {TOLERANCE}\n"
    );
    for d in devices {
        s.push_str("[[attachments]]\n");
        s.push_str(d);
        s.push('\n');
    }
    s
}

/// The element a configuration is certified with (`[mesh] element`).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Element {
    Cubic,
    Quintic,
}

impl Element {
    /// How far the actual error may exceed a mode's printed estimate: the cubic's estimate
    /// has fallen short beside devices by up to 2.02× (below); the quintic's claims to bound
    /// the error, and is held to it.
    fn estimate_factor(self) -> f64 {
        match self {
            Element::Cubic => 2.5,
            Element::Quintic => 1.0,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Element::Cubic => "cubic",
            Element::Quintic => "quintic",
        }
    }
}

/// Figures of a run with one element.
#[derive(Debug, Default)]
struct Figures {
    configurations: usize,
    modes: usize,
    misses: usize,
    extras: usize,
    worst_error: f64,
    /// Largest ratio of an actual error to its printed estimate.
    worst_ratio: f64,
    /// Configurations with Stockbridge dampers, and their worst relative error.
    with_dampers: usize,
    damper_worst_error: f64,
    /// Tables whose estimate exceeds the tolerance (devices off the nodes), and say so.
    not_within: usize,
    failures: Vec<String>,
}

/// Solves every mode of configuration `seed` below a cut between its exact 8th and 9th
/// frequencies and compares with the exact solution, the span meshed with `element`.
fn certify(seed: u64, element: Element, figures: &mut Figures) {
    let (text, what) = configuration(seed);
    let text = text.replace(
        "[mesh]\n",
        &format!("[mesh]\nelement = \"{}\"\n", element.name()),
    );
    let model = Model::from_toml_str(&text, &format!("seed {seed}")).unwrap();
    let dampers = !model.stockbridges.is_empty();
    figures.with_dampers += usize::from(dampers);
    let exact8 = exact::natural_frequencies_hz(&model, 9);
    let hi = (exact8[7] * exact8[8]).sqrt();
    let mut fail = |msg: String| {
        figures.failures.push(format!(
            "{} seed {seed} ({what}{}): {msg}",
            element.name(),
            if dampers { ", Stockbridge dampers" } else { "" }
        ))
    };
    let table: ModalTable = match modal_table::analyse(
        &model,
        Request::Band {
            lo_hz: 0.0,
            hi_hz: hi,
        },
        &Settings::default(),
    ) {
        Ok(t) => t,
        Err(e) => {
            fail(format!("the engine failed: {e}"));
            return;
        }
    };
    figures.configurations += 1;
    let (first, want) = exact::natural_frequencies_between_hz(&model, 0.0, hi);
    assert_eq!(first, 1);
    figures.modes += want.len();
    if table.rows.len() < want.len() {
        figures.misses += want.len() - table.rows.len();
    }
    if table.rows.len() > want.len() {
        figures.extras += table.rows.len() - want.len();
    }
    if table.rows.len() != want.len() {
        fail(format!(
            "{} modes, the exact count is {}",
            table.rows.len(),
            want.len()
        ));
        return;
    }
    for (r, e) in table.rows.iter().zip(&want) {
        let err = (r.frequency_hz / e - 1.0).abs();
        figures.worst_error = figures.worst_error.max(err);
        // within the tolerance, and within the element's factor times the printed estimate
        // (the cubic's 2.5: on clamped spans it is an upper bound, tests/placement.rs; beside
        // devices it has fallen short by up to 2.02× over 10 000 configurations; the
        // quintic's 1: an upper bound everywhere), round-off of the count aside; with Stockbridge
        // dampers too (the mesh is refined until the estimate read off each mode, which
        // sees an arm's resonant push, is within the tolerance)
        figures.worst_ratio = figures.worst_ratio.max(err / (r.estimated_error + 1e-10));
        if dampers {
            figures.damper_worst_error = figures.damper_worst_error.max(err);
        }
        // a table that says it is not within the tolerance (a device sharing a neighbour's
        // node, which no refinement removes) is held to its estimate only
        let tolerance = if table.within_tolerance() {
            TOLERANCE
        } else {
            f64::INFINITY
        };
        if err > tolerance || err > element.estimate_factor() * r.estimated_error + 1e-10 {
            fail(format!(
                "mode {} at {} Hz, exact {e} Hz: error {err:.2e} (estimate {:.2e}, ratio {:.2}, mesh {} elements)",
                r.n,
                r.frequency_hz,
                r.estimated_error,
                err / r.estimated_error,
                table.mesh.mesh.elements()
            ));
        }
    }
    // the automatic mesh brings every estimate within the tolerance, less the part of a
    // device off the nodes that no refinement removes (such a table is not within_tolerance,
    // and says so)
    let refinable = table
        .rows
        .iter()
        .map(|r| r.estimated_error - r.placement_error)
        .fold(0.0, f64::max);
    let placement = table
        .rows
        .iter()
        .map(|r| r.placement_error)
        .fold(0.0, f64::max);
    figures.not_within += usize::from(!table.within_tolerance());
    if refinable > TOLERANCE || table.within_tolerance() != (table.estimated_error() <= TOLERANCE) {
        fail(format!(
            "estimate {:.2e} ({refinable:.2e} less placement {placement:.2e}) above the tolerance \
             {TOLERANCE:.0e} on {} elements",
            table.estimated_error(),
            table.mesh.mesh.elements()
        ));
    }
    // modes closer than the tolerance are a cluster: their vectors must be M-orthogonal
    let m = &table.system.m;
    for i in 0..table.rows.len() {
        for j in i + 1..table.rows.len() {
            let (fi, fj) = (table.rows[i].frequency_hz, table.rows[j].frequency_hz);
            if (fj / fi - 1.0).abs() > 1e-4 {
                break;
            }
            let dot = m.bilinear(&table.vectors[i], &table.vectors[j]);
            if dot.abs() > 1e-8 {
                fail(format!(
                    "modes {} and {} (a cluster at {fi} Hz): φᵢᵀMφⱼ = {dot:.2e}",
                    i + 1,
                    j + 1
                ));
            }
        }
    }
}

/// Whether configuration `seed` is one the quintic accepts: no Stockbridge damper (the
/// generator has no `[gravity]` and keeps devices on the nodes).
fn quintic_accepts(seed: u64) -> bool {
    let (text, _) = configuration(seed);
    let model = Model::from_toml_str(&text, &format!("seed {seed}")).unwrap();
    model.stockbridges.is_empty()
}

fn report(element: Element, figures: &Figures) {
    eprintln!(
        "{}: {} configurations ({} with Stockbridge dampers, worst relative error there {:.2e}; {} not within the tolerance, and saying so), {} modes: {} missed, {} extra, worst relative error {:.2e}, worst actual/estimate {:.2}, {} failure(s)",
        element.name(),
        figures.configurations,
        figures.with_dampers,
        figures.damper_worst_error,
        figures.not_within,
        figures.modes,
        figures.misses,
        figures.extras,
        figures.worst_error,
        figures.worst_ratio,
        figures.failures.len()
    );
}

/// Certifies every seed with the cubic, and those of them the quintic accepts with the
/// quintic too, on every `quintic_every`-th seed (1: all).
fn run(seeds: std::ops::Range<u64>, quintic_every: u64) -> (Figures, Figures) {
    let mut cubic = Figures::default();
    let mut quintic = Figures::default();
    for seed in seeds {
        certify(seed, Element::Cubic, &mut cubic);
        if seed % quintic_every == 0 && quintic_accepts(seed) {
            certify(seed, Element::Quintic, &mut quintic);
        }
    }
    report(Element::Cubic, &cubic);
    report(Element::Quintic, &quintic);
    (cubic, quintic)
}

/// Both elements' failures, the first `most` of them.
fn failures(cubic: &Figures, quintic: &Figures, most: usize) -> String {
    let all: Vec<&String> = cubic.failures.iter().chain(&quintic.failures).collect();
    all[..all.len().min(most)]
        .iter()
        .map(|s| s.as_str())
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn three_hundred_random_configurations_certify() {
    let (c, q) = run(0..300, 1);
    assert!(q.configurations > 0);
    assert!(
        c.failures.is_empty() && q.failures.is_empty(),
        "{}",
        failures(&c, &q, usize::MAX)
    );
}

#[test]
#[ignore = "10 000 configurations: a few minutes; the README reports its figures"]
fn ten_thousand_random_configurations_certify() {
    let (c, q) = run(0..10_000, 1);
    assert!(
        c.failures.is_empty() && q.failures.is_empty(),
        "{}",
        failures(&c, &q, 400)
    );
}
