//! Devices a hair apart on the automatic mesh: a mass beside the shaker force of the final
//! bench, on the cubic and on the quintic (whose longer elements used to give the mass the
//! force's node), against the exact dynamic-stiffness solution; the bound of what a force
//! off the nodes costs ([`mesh::off_node_length`]) against its own integral; and the
//! speed study on the quintic, whose rows beside the shaker used to be flagged beyond the tolerance.

mod common;
use common::{bench, rel, spanfe};
use spanfe::exact;
use spanfe::mesh;
use spanfe::modal::{Request, Settings};
use spanfe::modal_table::{self, ModalTable};
use spanfe::model::Model;

/// The tolerance of the speed study's model.
const TOLERANCE: f64 = 1e-6;

/// The bench with the shaker force at 3.66 m and a mass `kg` at 3.66 m + `gap`, on
/// `element` (`extra`: more `[mesh]` lines).
fn pair(element: &str, kg: f64, gap: f64, extra: &str) -> Model {
    bench(&format!(
        "[mesh]\nelement = \"{element}\"\ntolerance = {TOLERANCE:e}\n{extra}\
         [[attachments]]\nposition = {}\nmass = {kg}\n\
         [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 16.0\n",
        3.66 + gap
    ))
}

/// The lowest 12 modes of `m` and their worst actual relative error against the exact
/// solution, each mode's actual error checked against its own estimate (round-off of
/// 10⁻¹¹ aside: a split pair's estimates fall to 10⁻¹⁶, below what a solve resolves).
fn checked(m: &Model, what: &str) -> (ModalTable, f64) {
    let t = modal_table::analyse(m, Request::Lowest(12), &Settings::default())
        .unwrap_or_else(|e| panic!("{what}: {e}"));
    let exact = exact::natural_frequencies_hz(m, 12);
    let mut worst: f64 = 0.0;
    for r in &t.rows {
        let actual = rel(r.frequency_hz, exact[r.n - 1]);
        worst = worst.max(actual);
        assert!(
            actual <= r.estimated_error + 1e-11,
            "{what}: mode {} actual {actual:.2e} > its estimate {:.2e}",
            r.n,
            r.estimated_error
        );
    }
    (t, worst)
}

/// Gaps from 0.2 mm (a merge that costs nothing) to 2 cm (apart on every mesh): the actual
/// error is within the printed estimate, which is within the tolerance, on both elements.
/// Before the automatic mesh separated such pairs, the quintic printed 2·10⁻⁴ at 5 mm and
/// was 3.4·10⁻⁶ (actual) off at 1 cm with 0.649 kg.
#[test]
fn a_mass_beside_the_force_is_within_the_estimate_and_the_tolerance() {
    for element in ["quintic", "cubic"] {
        for kg in [0.132, 0.649] {
            for gap in [2e-4, 1e-3, 5e-3, 1e-2, 2e-2] {
                let what = format!("{element}, {kg} kg {gap} m from the force");
                let (t, worst) = checked(&pair(element, kg, gap, ""), &what);
                let printed = t.estimated_error();
                assert!(
                    worst <= printed + 1e-11 && printed <= TOLERANCE && t.within_tolerance(),
                    "{what}: actual {worst:.2e}, printed {printed:.2e} on {} elements",
                    t.mesh.mesh.elements()
                );
            }
        }
    }
}

/// On a fixed mesh ([mesh] elements = 28, the quintic's automatic count) the mass 5 mm and
/// 1 cm from the force keeps sharing the force's node, and the estimate states what that
/// costs: above the actual error, and within 4× of it (the kink bound alone, δ²/(δ + ℓ_b),
/// printed 250× the actual error at 1 cm).
#[test]
fn the_off_node_estimate_bounds_a_merged_mass_closely() {
    for gap in [5e-3, 1e-2] {
        let m = pair("quintic", 0.649, gap, "elements = 28\n");
        let what = format!("0.649 kg {gap} m from the force, 28 elements");
        let (t, worst) = checked(&m, &what);
        let (e, xi) = t.mesh.mesh.locate(3.66 + gap);
        assert!(xi > 0.0 && xi < 1.0, "{what}: on a node (element {e})");
        let placement = t.rows.iter().map(|r| r.placement_error).fold(0.0, f64::max);
        let printed = t.estimated_error();
        assert!(placement > 0.0, "{what}: no off-node term");
        assert!(
            printed >= worst && printed <= 4.0 * worst,
            "{what}: printed {printed:.2e} against the actual {worst:.2e}"
        );
    }
}

/// [`mesh::off_node_length`]: the shear-jump bound is (1 + 3δ/h + δh/ℓ_b²) times
/// ℓ_b² ∫₀^δ (g″² + g′²/ℓ_b²) ds/(F/T)², g = (F/T)(s − ℓ_b sinh(s/ℓ_b)), computed here by
/// Simpson's rule; δ³/3ℓ_b² as δ → 0; and the kink bound δ²/(δ + ℓ_b) where it is the smaller
/// (a string's δ).
#[test]
fn the_off_node_length_is_the_energy_of_the_missed_jump() {
    let (lb, h) = (0.415, 0.26);
    for v in [1e-6, 1e-3, 0.05, 0.0999, 0.1001, 0.3, 0.8, 1.0] {
        let delta = v * lb;
        let n = 2000;
        let f = |s: f64| {
            let (g2, g1) = (-(s / lb).sinh() / lb, 1.0 - (s / lb).cosh());
            lb * lb * g2 * g2 + g1 * g1
        };
        let ds = delta / n as f64;
        let integral: f64 = (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * f(i as f64 * ds)
            })
            .sum::<f64>()
            * ds
            / 3.0;
        let jump = integral * (1.0 + 3.0 * delta / h + delta * h / (lb * lb));
        let kink = delta * delta / (delta + lb);
        let want = jump.min(kink);
        let got = mesh::off_node_length(delta, lb, h);
        assert!(
            (got / want - 1.0).abs() < 1e-9,
            "v = {v}: {got:e} vs {want:e}"
        );
        if v <= 1e-3 {
            assert!((got / (delta.powi(3) / (3.0 * lb * lb)) - 1.0).abs() < 1e-2);
        }
    }
    // beyond about δ = ℓ_b the kink bound is the smaller; a string has only it
    assert_eq!(mesh::off_node_length(2.0 * lb, lb, 10.0), 4.0 * lb / 3.0);
    assert_eq!(mesh::off_node_length(0.01, 0.0, h), 0.01);
}

/// The speed study (`studies/bench-final-speed.toml`, on the default element, the quintic
/// here: 4335 configurations, the mass every 5 mm along the span beside the shaker at
/// 3.66 m): no mode of any row is beyond the tolerance.
#[test]
fn the_quintic_speed_study_has_no_row_beyond_the_tolerance() {
    let (code, out, err) = spanfe(&["study", "studies/bench-final-speed.toml", "--format", "csv"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<&str> = out.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(rows.len(), 1 + 4335);
    assert!(rows[0].contains("flag11"), "{}", rows[0]);
    let beyond: Vec<&str> = rows
        .iter()
        .filter(|l| l.contains("beyond_tolerance"))
        .map(|l| &l[..l.len().min(40)])
        .collect();
    assert!(beyond.is_empty(), "{beyond:?}");
}
