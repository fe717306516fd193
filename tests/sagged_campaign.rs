//! Random sagged (`[gravity]`) configurations: the modal table at the default tolerance on
//! both frame elements against a reference solved far tighter, for the count of a band or a
//! request (no mode missed, none extra, the ranks), every frequency (within the tolerance,
//! and within twice its printed estimate, the static state's round-off floor aside) and the
//! table's word on its own accuracy (`within_tolerance`).
//!
//! The generator is seeded: spans of 5–600 m, 0.3–3 kg/m, sag/span d/L = mgL/8H from 0.1 %
//! to 5 % (H follows from it), EA/H from 300 to 10⁵ (so a longitudinal mode sometimes falls
//! among the lowest twelve), EI zero, tiny (√(EI/H) from 10⁻⁵ L to 10⁻³ L) or in the range
//! of real conductors (√(EI/H) from 10⁻³ L to 0.05 L), pinned and clamped ends in all four
//! combinations, zero to two point masses and sometimes an absorber (alone or carried by a
//! mass), all on the nodes (`align_to_devices` default). Each asks for its lowest N modes
//! (N from 1 to 12) or for a band between two of its lowest thirteen.
//!
//! The reference is the quintic frame element at tolerance 10⁻¹¹ with its mesh halved
//! ([`reference`]; the error falls as h⁶ or faster, tests/sagged_quintic.rs), a
//! discretisation independent of the cubic's run; on every [`CROSS_EVERY`]-th configuration
//! the cubic at 10⁻¹⁰ is solved as well, on its own automatic mesh, and must agree with it,
//! a check of the reference itself. Every run prints its figures for each bending class.
//!
//! What the campaign found (1000 configurations, `cargo test --release --test
//! sagged_campaign -- --ignored a_thousand`), on both elements: no mode missed or extra, every
//! rank right, no solve failure of a table at the default tolerance, every table's
//! `within_tolerance` its printed estimate's word. Its accuracy findings, and what changed:
//! - EI > 0 beside a pinned end: errors up to 2.1·10⁻⁶ in tables that said they were within
//!   10⁻⁷ (the static curvature falls to zero across a √(EI/H) layer at a pin, which neither
//!   the mesh nor the estimate saw). A pinned end of a sagged span with bending is now graded
//!   into and read like a clamp's layer (`mesh::end_layer`): worst errors 6.6·10⁻⁸ (quintic)
//!   and 1.3·10⁻⁷ (cubic), no quintic table beyond the tolerance, two cubic ones just beyond
//!   it (1.0·10⁻⁷ and 1.3·10⁻⁷, within 1.6 times their estimates).
//! - EI > 0 beside a clamp: 15 quintic modes of four short spans at 4–5 % sag (seeds 314,
//!   696, 980 among them) up to 4.5 times their estimates, at 4·10⁻⁹ to 1.7·10⁻⁸, below the
//!   reference (the static state turns through the support slope within √(EI/H) of a clamp,
//!   and the element's static state errs there on its own, which the frequency feels at first
//!   order). The clamp layer's estimate now carries that share
//!   (`mesh::ClampLayer::static_layer_factor`): the quintic's worst error is 1.11 times its
//!   estimate above the 10⁻⁹ floor, and 12 modes are above twice it by less than the floor.
//! - Seed 375 on the cubic at 5.4 times its estimate (9.5·10⁻⁹, clamped–pinned, a device)
//!   was the solver's, not the mesh's: the one Lanczos run's factorisation met a small pivot,
//!   and mode 1 came out with a backward error of 10⁻⁸. Such a mode is now refined by
//!   inverse iteration (`modal::REFINE_RESIDUAL`, the test below). On three spans with two
//!   devices each (seeds 260, 460, 650) the cubic at 10⁻¹⁰ was 1.2·10⁻⁹ to 2.8·10⁻⁹ from the
//!   quintic reference: on its halved mesh (5 000 elements of a few millimetres) the lowest
//!   mode's value had reached its round-off; unhalved it agrees to 5·10⁻¹¹.
//! - On clamped–clamped spans the cubic's antisymmetric modes reached 1.4–2.1 times their
//!   estimates (seeds 417, 467, 482; the same spans taut are at 0.76): the clamp term read
//!   the mode's dynamic axial force from the cubic's raw u′ at the clamp, which is no
//!   estimate of it. It reads the element's projected stretch now (the test below): the
//!   cubic's worst with bending is 1.69 times its estimate, none above twice it.
//! - What remains, on the cubic only (not the sagged default): three tables just beyond the
//!   tolerance (1.01·10⁻⁷, 1.05·10⁻⁷ and 1.31·10⁻⁷; seeds 482, 680, 417, clamped–clamped,
//!   within 1.1–1.4 times their estimates).
//! - EI = 0 with a point mass, an absorber or a clamp: errors up to 1.4·10⁻² where the
//!   estimate printed 10⁻¹⁰ or less, and the two elements' references up to 10⁻³ apart. At a
//!   clamp the elements held a slope that a conductor without bending cannot hold (no
//!   moment): a clamp of a string is now a pin, and the quintic's static solve at 10⁻¹¹ that
//!   failed on such spans (seeds 8, 16) no longer does. At a device the modes and the static
//!   state kink, which C¹ elements cannot follow at a node: a device's node is now a slope
//!   hinge with a slope on each side (`fe::dofs::hinged`, in the static numbering too). Now
//!   all 150 such configurations meet the tolerance, at most 0.60 (quintic) and 0.79 (cubic)
//!   times their estimates, and the references agree to 1.6·10⁻¹².
//!
//! So the fast test asserts what the tables do (solve, count, rank, word consistent with
//! the estimate) and prints the accuracy figures; the ignored ones assert everything and
//! fail on what remains. `SAGGED_SEEDS=314,696 cargo test --release --test
//! sagged_campaign listed -- --ignored --nocapture` reproduces a seed.

mod common;

use spanfe::element::Kind;
use spanfe::mesh::Mesh;
use spanfe::modal::{Request, Settings};
use spanfe::modal_table::{self, FrequencyRow, ModalTable};
use spanfe::model::Model;

use common::Rng;

/// Gravity (m/s²).
const G: f64 = 9.81;
/// The tolerance of the runs under test: the default of `[mesh] tolerance`.
const TOLERANCE: f64 = 1e-7;
/// The reference's tolerance (quintic frame element).
const REFERENCE_TOLERANCE: f64 = 1e-11;
/// The cross-check's tolerance (cubic frame element: its error falls as h⁴ only, so it is
/// asked for less).
const CROSS_TOLERANCE: f64 = 1e-10;
/// Every how many configurations the reference is checked against the cubic.
const CROSS_EVERY: u64 = 5;
/// The static state's round-off: frequencies of one model on two fine meshes differ by up
/// to about 2·10⁻¹⁰ on long spans whatever the mesh, so no error below this is the mesh's.
const FLOOR: f64 = 1e-9;
/// How far the actual error may exceed a mode's printed estimate (above [`FLOOR`]).
const ESTIMATE_FACTOR: f64 = 2.0;
/// Reference modes solved per configuration: requests and bands lie within the lowest 12,
/// the 13th bounds a band's top edge.
const REFERENCE_MODES: usize = 13;
/// Relative gap two neighbouring reference modes must have for a band edge between them:
/// far above the tolerance, so the edge cannot fall on the wrong side of either mode.
const EDGE_GAP: f64 = 1e-5;

/// How a configuration bends: the figures are kept apart for each.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Bending {
    /// EI = 0: a cable, whose static shape and modes kink at a point mass (and at a clamp).
    Cable,
    /// √(EI/H) from 10⁻⁵ L to 10⁻³ L: a bending layer far thinner than a conductor's.
    Tiny,
    /// √(EI/H) from 10⁻³ L to 0.05 L: the range of real conductors.
    Real,
}

impl Bending {
    const ALL: [Bending; 3] = [Bending::Cable, Bending::Tiny, Bending::Real];

    fn name(self) -> &'static str {
        match self {
            Bending::Cable => "EI = 0",
            Bending::Tiny => "tiny EI",
            Bending::Real => "real EI",
        }
    }
}

/// One random configuration: the model (cubic or quintic set by the caller), how it bends
/// and a summary.
fn configuration(seed: u64) -> (Model, Bending, String) {
    let mut r = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let length = r.log_uniform(5.0, 600.0);
    let mass = r.log_uniform(0.3, 3.0);
    let sag = r.log_uniform(1e-3, 0.05);
    let tension = mass * G * length / (8.0 * sag);
    let ea = r.log_uniform(300.0, 1e5) * tension;
    // a cable (EI = 0), a tiny bending layer, or the range of real conductors
    let bend = r.next();
    let (ei, bending) = if bend < 0.15 {
        (0.0, Bending::Cable)
    } else if bend < 0.3 {
        let ei = tension * (r.log_uniform(1e-5, 1e-3) * length).powi(2);
        (ei, Bending::Tiny)
    } else {
        let ei = tension * (r.log_uniform(1e-3, 0.05) * length).powi(2);
        (ei, Bending::Real)
    };
    let ends = ["pinned", "clamped"];
    let (left, right) = (ends[r.below(2)], ends[r.below(2)]);
    let span_mass = mass * length;
    let f1 = (tension / mass).sqrt() / (2.0 * length);
    let mut devices: Vec<String> = Vec::new();
    for _ in 0..r.below(3) {
        let x = r.uniform(0.05, 0.95) * length;
        let md = r.log_uniform(0.01, 0.3) * span_mass;
        devices.push(format!("position = {x}\nmass = {md}"));
    }
    if r.next() < 0.3 {
        let x = r.uniform(0.05, 0.95) * length;
        let ma = r.log_uniform(0.005, 0.1) * span_mass;
        let k = ma * (2.0 * std::f64::consts::PI * f1 * r.uniform(0.5, 6.0)).powi(2);
        let carried = if r.next() < 0.5 {
            format!("mass = {}\n", r.log_uniform(0.01, 0.2) * span_mass)
        } else {
            String::new()
        };
        devices.push(format!(
            "position = {x}\n{carried}absorber = {{ mass = {ma}, stiffness = {k} }}"
        ));
    }
    let mut text = format!(
        "[conductor]\nlength = {length}\nmass_per_length = {mass}\ntension = {tension}\n\
         flexural_rigidity = {ei}\naxial_rigidity = {ea}\n\
         [supports]\nleft = \"{left}\"\nright = \"{right}\"\n[gravity]\ng = {G}\n"
    );
    for d in &devices {
        text.push_str("[[attachments]]\n");
        text.push_str(d);
        text.push('\n');
    }
    let model = Model::from_toml_str(&text, &format!("seed {seed}"))
        .unwrap_or_else(|e| panic!("seed {seed}: the generator's model is refused: {e}"));
    let summary = format!(
        "L {length:.1} m, m {mass:.2} kg/m, d/L {:.2} %, EA/H {:.0}, √(EI/H)/L {:.1e}, {left}–{right}, {} device(s)",
        100.0 * sag,
        ea / tension,
        (ei / tension).sqrt() / length,
        devices.len()
    );
    (model, bending, summary)
}

/// What configuration `seed` asks for, given its reference modes (ascending, Hz): the
/// lowest N, or a band whose edges lie between two well-separated reference modes. Returns
/// the request and the index range of the reference modes it holds.
fn request(seed: u64, reference: &[f64]) -> (Request, std::ops::Range<usize>) {
    let mut r = Rng(seed.wrapping_mul(0xd1b5_4a32_d192_ed03) | 1);
    let top = REFERENCE_MODES - 1;
    if r.next() < 0.5 {
        let n = 1 + r.below(top);
        return (Request::Lowest(n), 0..n);
    }
    // modes i..j (0-based, j exclusive), edges moved outwards past close pairs
    let mut i = r.below(top);
    let mut j = i + 1 + r.below(top - i);
    let gap = |k: usize| reference[k] / reference[k - 1] - 1.0;
    while i > 0 && gap(i) < EDGE_GAP {
        i -= 1;
    }
    while j < reference.len() - 1 && gap(j) < EDGE_GAP {
        j += 1;
    }
    let lo_hz = if i == 0 {
        0.0
    } else {
        (reference[i - 1] * reference[i]).sqrt()
    };
    let hi_hz = (reference[j - 1] * reference[j]).sqrt();
    (Request::Band { lo_hz, hi_hz }, i..j)
}

/// The lowest [`REFERENCE_MODES`] of `model` on `element`: the automatic mesh at
/// `tolerance`, with every element halved if `halve` (that mesh's estimate has fallen short
/// of its error beside pinned ends, seed 46: halving takes the quintic reference from 2·10⁻⁸
/// to 6·10⁻¹⁰ of the converged value there). Returns the rows (ranks and estimates of the
/// automatic mesh, frequencies of the halved one) and the largest relative change the
/// halving made, or why they cannot serve as a reference.
fn reference(
    model: &Model,
    element: Kind,
    tolerance: f64,
    halve: bool,
) -> Result<(Vec<FrequencyRow>, f64), String> {
    let mut m = model.clone();
    m.mesh.element = Some(element);
    m.mesh.tolerance = tolerance;
    let request = Request::Lowest(REFERENCE_MODES);
    let t = modal_table::analyse_frequencies(&m, request, &Settings::default())
        .map_err(|e| format!("the {element:?} reference failed: {e}"))?;
    if !halve {
        return Ok((t.rows, 0.0));
    }
    let x = &t.mesh.mesh.x;
    let mut halved = vec![x[0]];
    for w in x.windows(2) {
        halved.extend([0.5 * (w[0] + w[1]), w[1]]);
    }
    let sys = spanfe::fe::discretise(&m, Mesh { x: halved })
        .map_err(|e| format!("the {element:?} reference's halved mesh failed: {e}"))?;
    let spectrum = spanfe::modal::solve(&sys, request, &Settings::default())
        .map_err(|e| format!("the {element:?} reference's halved mesh failed: {e}"))?;
    let mut rows = t.rows;
    let mut change: f64 = 0.0;
    for (row, mode) in rows.iter_mut().zip(&spectrum.modes) {
        change = change.max(rel(row.frequency_hz, mode.frequency_hz()));
        row.frequency_hz = mode.frequency_hz();
    }
    Ok((rows, change))
}

/// Figures of a run with one element.
#[derive(Debug, Default)]
struct Figures {
    configurations: usize,
    modes: usize,
    misses: usize,
    extras: usize,
    worst_error: f64,
    /// Largest ratio of an actual error above [`FLOOR`] to its printed estimate.
    worst_ratio: f64,
    /// Modes whose actual error exceeds twice the estimate, and those where it does by
    /// more than [`FLOOR`].
    over_twice: usize,
    over_twice_beyond_floor: usize,
    /// Tables whose estimate exceeds the tolerance (and say so).
    not_within: usize,
    /// Modes whose actual error exceeds the tolerance (by more than [`FLOOR`]) in a table
    /// that says it is within it, and those tables.
    beyond_tolerance: usize,
    false_claims: usize,
    /// Largest element count of an automatic mesh.
    most_elements: usize,
    /// What the table does: solves, the count, the ranks, its word consistent with its
    /// printed estimate.
    failures: Vec<String>,
    /// How accurate it is: within the tolerance when it says so, within twice the estimate.
    accuracy: Vec<String>,
}

/// Figures of the reference and its cross-check.
#[derive(Debug, Default)]
struct ReferenceFigures {
    /// Largest printed estimate of a reference mode, and the largest change halving its
    /// mesh made.
    worst_estimate: f64,
    worst_halving: f64,
    /// Cross-checked configurations and the worst relative difference there.
    crossed: usize,
    worst_cross: f64,
    failures: Vec<String>,
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Checks configuration `seed` on `element` against the reference rows `want`.
fn check(
    seed: u64,
    model: &Model,
    element: Kind,
    req: Request,
    want: &[FrequencyRow],
    figures: &mut Figures,
) {
    let mut m = model.clone();
    m.mesh.element = Some(element);
    let name = |msg: String| format!("{element:?} seed {seed}: {msg}");
    let table: ModalTable = match modal_table::analyse(&m, req, &Settings::default()) {
        Ok(t) => t,
        Err(e) => {
            figures
                .failures
                .push(name(format!("the engine failed ({req:?}): {e}")));
            return;
        }
    };
    figures.configurations += 1;
    figures.modes += want.len();
    figures.most_elements = figures.most_elements.max(table.mesh.mesh.elements());
    let got = table.rows.len();
    figures.misses += want.len().saturating_sub(got);
    figures.extras += got.saturating_sub(want.len());
    if got != want.len() {
        figures.failures.push(name(format!(
            "{got} modes for {req:?}, the reference has {}: {:?} Hz against {:?} Hz",
            want.len(),
            table
                .rows
                .iter()
                .map(|r| r.frequency_hz)
                .collect::<Vec<_>>(),
            want.iter().map(|r| r.frequency_hz).collect::<Vec<_>>()
        )));
        return;
    }
    let within = table.within_tolerance();
    // a model the estimate says it does not cover (a string's kinks): not within the
    // tolerance, and saying so; its estimates are then no bound to check
    let covered = table.estimate_gap.is_none();
    figures.not_within += usize::from(!within);
    let mut worst: f64 = 0.0;
    for (row, w) in table.rows.iter().zip(want) {
        let err = rel(row.frequency_hz, w.frequency_hz);
        worst = worst.max(err);
        figures.worst_error = figures.worst_error.max(err);
        if err > FLOOR {
            figures.worst_ratio = figures.worst_ratio.max(err / row.estimated_error);
        }
        let over = covered && err > ESTIMATE_FACTOR * row.estimated_error;
        figures.over_twice += usize::from(over);
        let beyond = covered && err > ESTIMATE_FACTOR * row.estimated_error + FLOOR;
        figures.over_twice_beyond_floor += usize::from(beyond);
        let tolerance = if within { TOLERANCE } else { f64::INFINITY };
        figures.beyond_tolerance += usize::from(err > tolerance + FLOOR);
        if row.n != w.n {
            figures.failures.push(name(format!(
                "mode {} at {} Hz is the reference's mode {} at {} Hz",
                row.n, row.frequency_hz, w.n, w.frequency_hz
            )));
        }
        if err > tolerance + FLOOR || beyond {
            figures.accuracy.push(name(format!(
                "mode {} (reference rank {}) at {} Hz, reference {} Hz: error {err:.2e} \
                 (estimate {:.2e}, ratio {:.2}, {} elements, axial share {:.3})",
                row.n,
                w.n,
                row.frequency_hz,
                w.frequency_hz,
                row.estimated_error,
                err / row.estimated_error,
                table.mesh.mesh.elements(),
                row.axial_energy_fraction.unwrap_or(f64::NAN)
            )));
        }
    }
    // the table's word on itself: within the tolerance exactly when its printed estimate
    // is, and then the frequencies are; the automatic mesh is refined until it is, so a
    // table that is not is a finding (the mesh capped, or the refinements run out)
    if within != (table.estimated_error() <= TOLERANCE && covered) {
        figures.failures.push(name(format!(
            "within_tolerance {within}, printed estimate {:.2e}",
            table.estimated_error()
        )));
    }
    if within && worst > TOLERANCE + FLOOR {
        figures.false_claims += 1;
        figures.accuracy.push(name(format!(
            "says it is within the tolerance {TOLERANCE:.0e}: printed estimate {:.2e}, worst actual {worst:.2e}",
            table.estimated_error()
        )));
    }
    if !within && covered {
        figures.failures.push(name(format!(
            "not within the tolerance: printed estimate {:.2e} on {} elements (capped {})",
            table.estimated_error(),
            table.mesh.mesh.elements(),
            table.mesh.capped
        )));
    }
}

/// The figures of one [`Bending`] class.
#[derive(Debug, Default)]
struct Class {
    cubic: Figures,
    quintic: Figures,
    reference: ReferenceFigures,
}

impl Class {
    /// The failures of what the tables do (both elements), the first `most` of them.
    fn failures(&self, most: usize) -> Vec<&String> {
        let all = self.cubic.failures.iter().chain(&self.quintic.failures);
        all.take(most).collect()
    }

    /// Every failure of the class: what the tables do, their accuracy and the reference's,
    /// the first `most` of them.
    fn all_failures(&self, most: usize) -> Vec<&String> {
        let all = self.reference.failures.iter();
        let all = all
            .chain(&self.cubic.failures)
            .chain(&self.quintic.failures);
        let all = all
            .chain(&self.cubic.accuracy)
            .chain(&self.quintic.accuracy);
        all.take(most).collect()
    }
}

/// Solves and checks configuration `seed` with both elements (`cross`: check its
/// reference against the cubic whatever the seed).
fn certify(seed: u64, cross: bool, classes: &mut [Class; 3]) {
    let (model, bending, summary) = configuration(seed);
    let class = &mut classes[Bending::ALL.iter().position(|b| *b == bending).unwrap()];
    let rows = match reference(&model, Kind::Quintic, REFERENCE_TOLERANCE, true) {
        Ok((rows, change)) => {
            let r = &mut class.reference;
            r.worst_halving = r.worst_halving.max(change);
            if change > REFERENCE_TOLERANCE + FLOOR {
                r.failures.push(format!(
                    "seed {seed} ({summary}): halving the reference's mesh moved a frequency \
                     by {change:.2e}, its estimate at most {:.2e}",
                    rows.iter().map(|r| r.estimated_error).fold(0.0, f64::max)
                ));
            }
            rows
        }
        Err(e) => {
            class
                .reference
                .failures
                .push(format!("seed {seed} ({summary}): {e}"));
            // nothing to compare with, but whether the runs under test solve is a finding
            for (element, figures) in [
                (Kind::Cubic, &mut class.cubic),
                (Kind::Quintic, &mut class.quintic),
            ] {
                let mut m = model.clone();
                m.mesh.element = Some(element);
                if let Err(e) = modal_table::analyse(&m, Request::Lowest(1), &Settings::default()) {
                    figures.failures.push(format!(
                        "{element:?} seed {seed}: the engine failed: {e} [{summary}]"
                    ));
                }
            }
            return;
        }
    };
    let reference_figures = &mut class.reference;
    let estimate = rows.iter().map(|r| r.estimated_error).fold(0.0, f64::max);
    reference_figures.worst_estimate = reference_figures.worst_estimate.max(estimate);
    if cross || seed % CROSS_EVERY == 0 {
        // on its own automatic mesh: halved, the cubic's mesh at 10⁻¹⁰ is some 5 000
        // elements of a few millimetres, where the round-off of the lowest mode's value
        // (K ∝ EI/h³) reaches 10⁻⁹ (seeds 260, 460 and 650: 1.2–2.8e-9 off the quintic
        // reference, 2·10⁻¹³ to 5·10⁻¹¹ unhalved)
        match reference(&model, Kind::Cubic, CROSS_TOLERANCE, false) {
            Ok((other, _)) => {
                reference_figures.crossed += 1;
                for (a, b) in rows.iter().zip(&other) {
                    let d = rel(b.frequency_hz, a.frequency_hz);
                    reference_figures.worst_cross = reference_figures.worst_cross.max(d);
                    if d > CROSS_TOLERANCE + REFERENCE_TOLERANCE + FLOOR {
                        reference_figures.failures.push(format!(
                            "seed {seed} ({summary}): mode {} quintic reference {} Hz, cubic {} Hz: {d:.2e}",
                            a.n, a.frequency_hz, b.frequency_hz
                        ));
                    }
                }
            }
            Err(e) => reference_figures
                .failures
                .push(format!("seed {seed} ({summary}): {e}")),
        }
    }
    let frequencies: Vec<f64> = rows.iter().map(|r| r.frequency_hz).collect();
    let (req, held) = request(seed, &frequencies);
    let want = &rows[held];
    for (element, figures) in [
        (Kind::Cubic, &mut class.cubic),
        (Kind::Quintic, &mut class.quintic),
    ] {
        let (before, accuracy_before) = (figures.failures.len(), figures.accuracy.len());
        check(seed, &model, element, req, want, figures);
        for f in figures.failures[before..]
            .iter_mut()
            .chain(&mut figures.accuracy[accuracy_before..])
        {
            f.push_str(&format!(" [{summary}]"));
        }
    }
}

fn report(name: &str, f: &Figures) {
    eprintln!(
        "  {name}: {} configurations, {} modes: {} missed, {} extra, worst relative error {:.2e}, \
         worst actual/estimate {:.2} (above {FLOOR:.0e}), actual > 2 × estimate on {} mode(s) \
         ({} beyond 2 × estimate + {FLOOR:.0e}), {} beyond the tolerance in {} table(s) saying \
         they are within it, {} not within the tolerance, most elements {}, {} failure(s) of \
         what the table does, {} of its accuracy",
        f.configurations,
        f.modes,
        f.misses,
        f.extras,
        f.worst_error,
        f.worst_ratio,
        f.over_twice,
        f.over_twice_beyond_floor,
        f.beyond_tolerance,
        f.false_claims,
        f.not_within,
        f.most_elements,
        f.failures.len(),
        f.accuracy.len()
    );
}

/// Runs the campaign on `seeds` (`cross`: check every reference against the cubic): the
/// figures of each [`Bending`] class, printed.
fn run(seeds: impl Iterator<Item = u64>, cross: bool) -> [Class; 3] {
    let mut classes: [Class; 3] = Default::default();
    let start = std::time::Instant::now();
    for seed in seeds {
        certify(seed, cross, &mut classes);
    }
    for (bending, class) in Bending::ALL.iter().zip(&classes) {
        let r = &class.reference;
        eprintln!("{}:", bending.name());
        report("cubic", &class.cubic);
        report("quintic", &class.quintic);
        eprintln!(
            "  reference (quintic at {REFERENCE_TOLERANCE:.0e}, halved): worst printed estimate \
             {:.2e}, worst change on halving {:.2e}; \
             against the cubic at {CROSS_TOLERANCE:.0e} on {} configurations: worst difference \
             {:.2e}; {} failure(s)",
            r.worst_estimate,
            r.worst_halving,
            r.crossed,
            r.worst_cross,
            r.failures.len(),
        );
    }
    eprintln!("{:.1} s", start.elapsed().as_secs_f64());
    classes
}

/// The failures of `classes` (every one with `all`, else those of what the tables do), the
/// first `most` of each class, one a line.
fn failures(classes: &[Class], all: bool, most: usize) -> String {
    let lines: Vec<&str> = classes
        .iter()
        .flat_map(|c| {
            if all {
                c.all_failures(most)
            } else {
                c.failures(most)
            }
        })
        .map(|s| s.as_str())
        .collect();
    lines.join("\n")
}

/// What the tables do, asserted; their accuracy printed (module docs: it fails).
#[test]
fn forty_random_sagged_configurations_solve_count_and_say_so() {
    let classes = run(0..40, false);
    assert!(classes.iter().all(|c| c.cubic.configurations > 0));
    let all = failures(&classes, false, usize::MAX);
    assert!(all.is_empty(), "{all}");
}

/// Everything asserted, the accuracy too: fails on the defects of the module docs.
#[test]
#[ignore = "1000 sagged configurations: about three minutes; fails (module docs)"]
fn a_thousand_random_sagged_configurations_certify() {
    let classes = run(0..1000, false);
    let all = failures(&classes, true, 150);
    assert!(all.is_empty(), "{all}");
}

#[test]
#[ignore = "the seeds listed in SAGGED_SEEDS (comma-separated), each cross-checked"]
fn listed_seeds_certify() {
    let seeds: Vec<u64> = std::env::var("SAGGED_SEEDS")
        .unwrap_or_default()
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect();
    let classes = run(seeds.into_iter(), true);
    let all = failures(&classes, true, usize::MAX);
    assert!(all.is_empty(), "{all}");
}

/// The smallest reproduction of the pinned-end defect: a bare sagged span (180 m, 0.77 %
/// sag, EI = 7·10⁴ N m², √(EI/H) = 0.94 m) pinned at both ends. The same span with EI = 0,
/// or clamped, meets the tolerance; with bending and pinned ends, the static curvature falls
/// from the cable's to zero within about √(EI/H) of each pin. The mesh and the estimate
/// did not see that layer (mode 2 was 2.2e-6 off, estimated 5e-11); now a pinned end of a
/// sagged span with bending is graded into and read like a clamp's layer
/// (`mesh::end_layer`).
#[test]
fn a_sagged_span_pinned_with_bending_meets_the_tolerance() {
    let text = "[conductor]\nlength = 180.0\nmass_per_length = 2.8\ntension = 80000.0\n\
                flexural_rigidity = 70000.0\naxial_rigidity = 1.0e9\n\
                [supports]\nleft = \"pinned\"\nright = \"pinned\"\n[gravity]\ng = 9.81\n";
    let mut model = common::model(text);
    // the reference: 400 uniform quintic elements (h = 0.45 m, inside the layer), checked
    // against 4000 cubic ones
    model.mesh.element = Some(Kind::Quintic);
    let reference = common::uniform_frequencies(&model, 400, 3);
    model.mesh.element = Some(Kind::Cubic);
    let cubic = common::uniform_frequencies(&model, 4000, 3);
    for (a, b) in reference.iter().zip(&cubic) {
        assert!(rel(*a, *b) < 1e-11, "{a} vs {b}");
    }
    for element in [Kind::Quintic, Kind::Cubic] {
        model.mesh.element = Some(element);
        let table = modal_table::analyse(&model, Request::Lowest(3), &Settings::default())
            .unwrap_or_else(|e| panic!("{e}"));
        for (row, f) in table.rows.iter().zip(&reference) {
            let err = rel(row.frequency_hz, *f);
            eprintln!(
                "{element:?} mode {}: error {err:.2e}, estimate {:.2e}, {} elements",
                row.n,
                row.estimated_error,
                table.mesh.mesh.elements()
            );
            assert!(
                err <= TOLERANCE && err <= ESTIMATE_FACTOR * row.estimated_error + FLOOR,
                "{element:?} mode {}: error {err:.2e}, estimate {:.2e}",
                row.n,
                row.estimated_error
            );
        }
    }
}

/// Seed 980's smallest reproduction: a short span (31.5 m) clamped at both ends, 4.7 % sag,
/// √(EI/H) = 0.59 m, EA/H = 2186. A clamp holds the conductor level where the span hangs at
/// 0.19 rad, so the static state turns through that slope within about √(EI/H) of the
/// clamp, and the element's static state there errs on its own; the modes whose slope rises
/// through the layer fell below the reference by up to 19 times their estimates (h = ℓ_b/2:
/// 7.8e-11 against 4e-12). The estimate now carries the static layer's share
/// (`mesh::ClampLayer::static_layer_factor`); on uniform meshes with h = ℓ_b/2 and ℓ_b and on
/// the automatic one, every mode's error is within twice its estimate.
#[test]
fn a_short_clamped_sagged_span_with_bending_bounds_its_static_layer() {
    let text = "[conductor]\nlength = 31.4636\nmass_per_length = 0.393375\n\
                tension = 342.992\nflexural_rigidity = 118.969\naxial_rigidity = 749649.0\n\
                [supports]\nleft = \"clamped\"\nright = \"clamped\"\n[gravity]\ng = 9.81\n";
    let mut model = common::model(text);
    let modes = 10;
    // the reference: 400 uniform quintic elements (h = ℓ_b/7.5), checked against 800 and
    // against 4000 cubic ones (whose error falls as h⁴ only)
    model.mesh.element = Some(Kind::Quintic);
    let reference = common::uniform_frequencies(&model, 400, modes);
    let halved = common::uniform_frequencies(&model, 800, modes);
    model.mesh.element = Some(Kind::Cubic);
    let cubic = common::uniform_frequencies(&model, 4000, modes);
    for ((a, b), c) in reference.iter().zip(&halved).zip(&cubic) {
        eprintln!(
            "reference {a}: halved {:.1e}, cubic {:.1e}",
            rel(*a, *b),
            rel(*a, *c)
        );
        assert!(
            rel(*a, *b) < 1e-12 && rel(*a, *c) < 1e-10,
            "{a} vs {b} and {c}"
        );
    }
    model.mesh.element = Some(Kind::Quintic);
    let mut worst: f64 = 0.0;
    for elements in [Some(107), Some(53), None] {
        model.mesh.elements = elements;
        let table = modal_table::analyse(&model, Request::Lowest(modes), &Settings::default())
            .unwrap_or_else(|e| panic!("{e}"));
        for (row, f) in table.rows.iter().zip(&reference) {
            let err = rel(row.frequency_hz, *f);
            worst = worst.max(err / row.estimated_error);
            assert!(
                err <= ESTIMATE_FACTOR * row.estimated_error + 1e-13,
                "{} elements, mode {}: error {err:.2e}, estimate {:.2e}",
                table.mesh.mesh.elements(),
                row.n,
                row.estimated_error
            );
        }
    }
    eprintln!("worst error / estimate {worst:.2}");
}

/// The cable's defect on the taut string, where the answer is exact: a 3 kg mass at 7 m on
/// a 20 m string (EI = 0), alone and carrying an absorber. The mode's slope jumps at the
/// mass; C¹ elements cannot jump at a node, and the first mode was 1.8e-4 off the exact root
/// where the estimate printed 7e-15. The device's node is now a slope hinge
/// (`fe::dofs::hinged`), and every mode of the lowest six is within the tolerance and twice
/// its estimate against the exact roots of
/// T k (cot ka + cot k(L − a)) = M ω² + k_s m_s ω²/(k_s − m_s ω²),  k = ω √(m/T).
#[test]
fn a_device_on_a_string_without_bending_is_a_slope_hinge() {
    let (l, a, t, m, mass) = (20.0, 7.0, 2018.0, 1.4, 3.0);
    let (ms, ks) = (0.8, 120.0);
    for absorber in [false, true] {
        let device = if absorber {
            format!(
                "[[attachments]]\nposition = {a}\nmass = {mass}\n\
                 absorber = {{ mass = {ms}, stiffness = {ks} }}\n"
            )
        } else {
            format!("[[attachments]]\nposition = {a}\nmass = {mass}\n")
        };
        let model = common::span(l, m, t, 0.0, "pinned", "pinned", &device);
        let table = modal_table::analyse(&model, Request::Lowest(6), &Settings::default())
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(table.within_tolerance() && table.estimate_gap.is_none());
        // the exact characteristic function, its root bracketed within 1e-3 of each mode
        // (the modes are far further apart) and found by bisection
        let residual = |f: f64| {
            let w = 2.0 * std::f64::consts::PI * f;
            let k = w * (m / t).sqrt();
            let device = mass * w * w
                + if absorber {
                    ks * ms * w * w / (ks - ms * w * w)
                } else {
                    0.0
                };
            t * k * (1.0 / (k * a).tan() + 1.0 / (k * (l - a)).tan()) - device
        };
        for row in &table.rows {
            let (mut lo, mut hi) = (
                row.frequency_hz * (1.0 - 1e-3),
                row.frequency_hz * (1.0 + 1e-3),
            );
            assert!(
                residual(lo) * residual(hi) < 0.0,
                "mode {}: no root within 1e-3 of {} Hz",
                row.n,
                row.frequency_hz
            );
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if residual(lo) * residual(mid) <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            let err = rel(row.frequency_hz, lo);
            eprintln!(
                "absorber {absorber}, mode {}: {} Hz, exact {lo} Hz: error {err:.2e}, estimate {:.2e}",
                row.n, row.frequency_hz, row.estimated_error
            );
            assert!(
                err <= TOLERANCE && err <= ESTIMATE_FACTOR * row.estimated_error + 1e-14,
                "absorber {absorber}, mode {}: error {err:.2e}, estimate {:.2e}",
                row.n,
                row.estimated_error
            );
        }
    }
}

/// Seed 375's lowest six on the cubic frame element (a 55 m clamped–pinned span, 0.42 %
/// sag, EA/H = 796, a 32 kg device): the one Lanczos run's factorisation of K − σM met a
/// small pivot, and its element growth (far below `modal::GROWTH_LIMIT`) perturbed the
/// operator enough that mode 1 came out with a backward error of 1.05e-8 and 9.5e-9 off the
/// value its mesh gives, 5.4 times its estimate. A mode whose residual is far above round-off
/// is now refined by inverse iteration at its own Rayleigh quotient
/// (`modal::REFINE_RESIDUAL`): every mode must agree with the dense solve of the same system.
#[test]
fn a_mode_from_a_slice_with_element_growth_is_refined() {
    let (mut model, _, summary) = configuration(375);
    model.mesh.element = Some(Kind::Cubic);
    let table = modal_table::analyse(&model, Request::Lowest(6), &Settings::default())
        .unwrap_or_else(|e| panic!("{summary}: {e}"));
    let dense = Settings {
        method: spanfe::modal::Method::Dense,
        ..Settings::default()
    };
    let exact = spanfe::modal::solve(&table.system, Request::Lowest(6), &dense).unwrap();
    for (row, d) in table.rows.iter().zip(&exact.modes) {
        let diff = rel(row.frequency_hz, d.frequency_hz());
        eprintln!(
            "mode {}: residual {:.1e}, against the dense solve {diff:.1e}",
            row.n, row.residual
        );
        assert!(
            row.residual < 1e-11 && diff < 1e-11,
            "{summary}, {} elements, mode {}: residual {:.2e}, {diff:.2e} from the dense solve",
            table.mesh.mesh.elements(),
            row.n,
            row.residual
        );
    }
}

/// Seed 467 (13.4 m clamped at both ends, 3.6 % sag, √(EI/H) = 2 cm, EA/H = 15 461) on both
/// elements, as the campaign checks it. The cubic's antisymmetric modes were up to 2.14
/// times their estimates: the clamp layer's term reads the mode's dynamic axial force at
/// the clamp, and the cubic's raw u′ there (of a quadratic u, where the stretch u′ + y′w′ is
/// nearly constant but y′w′ rises through the layer) gave +400 N, +139 N and −146 N for mode 2
/// on three meshes where the quintic gives −1128 N. It is now the end value of the
/// element's own stretch projected onto its linear strain field, −1130 N on all three
/// (`frame::Linearisation::stretch_field`).
#[test]
fn the_cubic_reads_a_clamps_dynamic_axial_force_off_its_projected_stretch() {
    let classes = run([467u64].into_iter(), true);
    let all = failures(&classes, true, usize::MAX);
    assert!(all.is_empty(), "{all}");
}
