//! Stranded-conductor section properties (`spanfe::layup`) and the model-file support for
//! `[[conductor.layers]]` and `flexural_rigidity = "min" | "max"`.

mod common;

use common::rel;
use spanfe::layup::{density, Lay, Layer, Layup};
use spanfe::model::Model;
use std::f64::consts::PI;

fn shipped(name: &str) -> Model {
    Model::from_file(std::path::Path::new(&format!("models/{name}.toml")))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// A straight concentric layup of equal wires with `rings` layers around one centre wire.
fn concentric(rings: usize, d: f64, e: f64) -> Layup {
    let mut layers = vec![Layer::new(1, d, e, density::ALUMINIUM_KG_M3, Lay::Straight)];
    for k in 1..=rings {
        layers.push(Layer::new(
            6 * k,
            d,
            e,
            density::ALUMINIUM_KG_M3,
            Lay::Straight,
        ));
    }
    Layup::new(layers).unwrap()
}

#[test]
fn a_single_wire_has_both_bounds_equal_to_its_own_bending_stiffness() {
    let (d, e): (f64, f64) = (0.0048, 71e9);
    let want = e * PI * d.powi(4) / 64.0;
    let one = concentric(0, d, e);
    assert!(rel(one.flexural_rigidity_min_nm2(), want) < 1e-14);
    assert!(rel(one.flexural_rigidity_max_nm2(), want) < 1e-14);
    assert!(rel(one.area_m2(), PI * d * d / 4.0) < 1e-14);
    assert!(rel(one.axial_rigidity_n(), e * PI * d * d / 4.0) < 1e-14);
    assert!(rel(one.outer_diameter_m(), d) < 1e-14);
    assert!(rel(one.mass_per_length_kg_m(), 2703.0 * PI * d * d / 4.0) < 1e-14);
}

#[test]
fn stuck_bound_stays_below_the_solid_circle_and_approaches_the_fill_fraction() {
    let (d, e): (f64, f64) = (0.003, 69e9);
    let mut last_ratio = 0.0;
    let mut last_gap = 1.0;
    for rings in 1..=5 {
        let l = concentric(rings, d, e);
        let big_d = l.outer_diameter_m();
        assert!(rel(big_d, (2 * rings + 1) as f64 * d) < 1e-14);
        let solid = e * PI * big_d.powi(4) / 64.0;
        let ratio = l.flexural_rigidity_max_nm2() / solid;
        let fill = l.area_m2() / (PI * big_d * big_d / 4.0);
        assert!(ratio < 1.0, "{rings} rings: EI_max/solid = {ratio}");
        assert!(ratio > last_ratio, "the ratio grows with the layer count");
        // the stuck section is the solid one with the gaps taken out: its EI tends to the
        // solid's times the fraction of the circle filled with metal (13 % below it for 7
        // wires, 1 % for 91)
        let gap = 1.0 - ratio / fill;
        assert!(
            gap > 0.0 && gap < last_gap,
            "{rings}: {ratio} vs fill {fill}"
        );
        // slipping wires keep a small part of it: 13 % for 7 wires, less for more
        assert!(l.flexural_rigidity_min_nm2() < 0.13 * l.flexural_rigidity_max_nm2());
        last_ratio = ratio;
        last_gap = gap;
    }
    assert!(last_gap < 0.012, "{last_gap}");
    // concentric rings of equal wires fill 3/4 of their annuli: the limit of both ratios
    assert!(last_ratio > 0.72 && last_ratio < 0.75, "{last_ratio}");
}

#[test]
fn steiner_term_is_half_n_r_squared_for_a_ring() {
    // six wires around one, straight: Σ y² over the ring = 6 d²/2
    let (d, e): (f64, f64) = (0.004, 70e9);
    let l = concentric(1, d, e);
    let a = PI * d * d / 4.0;
    let want = 7.0 * e * PI * d.powi(4) / 64.0 + e * a * 3.0 * d * d;
    assert!(rel(l.flexural_rigidity_max_nm2(), want) < 1e-14);
}

#[test]
fn lay_ratio_gives_the_lay_angle_of_the_helix() {
    let d = 0.00444;
    let l = Layup::new(vec![
        Layer::new(1, d, 69e9, 2703.0, Lay::Straight),
        Layer::new(6, d, 69e9, 2703.0, Lay::Ratio(12.0)),
    ])
    .unwrap();
    // r = d, layer diameter 3d, lay length 36d: tan α = 2π d / 36 d
    assert!(rel(l.lay_angle_rad[1].tan(), 2.0 * PI / 36.0) < 1e-14);
    let a = l.lay_angle_rad[1];
    let w = PI * d * d / 4.0;
    assert!(rel(l.mass_per_length_kg_m(), 2703.0 * w * (1.0 + 6.0 / a.cos())) < 1e-14);
    assert!(
        rel(
            l.axial_rigidity_n(),
            69e9 * w * (1.0 + 6.0 * a.cos().powi(3))
        ) < 1e-14
    );
    let by_angle = Layup::new(vec![
        Layer::new(1, d, 69e9, 2703.0, Lay::Straight),
        Layer::new(6, d, 69e9, 2703.0, Lay::Angle(a)),
    ])
    .unwrap();
    assert!(
        rel(
            by_angle.flexural_rigidity_max_nm2(),
            l.flexural_rigidity_max_nm2()
        ) < 1e-14
    );
}

#[test]
fn impossible_layups_are_rejected() {
    let w = |n, lay| Layer::new(n, 0.004, 69e9, 2703.0, lay);
    // seven wires cannot sit around one of the same size
    let e = Layup::new(vec![w(1, Lay::Straight), w(7, Lay::Straight)]).unwrap_err();
    assert!(e.starts_with("layer 2:"), "{e}");
    // a single wire outside the centre, a centre wire with a lay, no layers
    assert!(Layup::new(vec![w(6, Lay::Straight), w(1, Lay::Straight)]).is_err());
    assert!(Layup::new(vec![w(1, Lay::Ratio(12.0))]).is_err());
    assert!(Layup::new(vec![]).is_err());
}

/// Catalogue values of the shipped conductors (ASTM B231/B232 nominal values as published in
/// manufacturers' catalogues; Sneezewort: thesis Table 2.4): within 1 % for geometry, 1.5 %
/// for the mass, which depends on the lay ratios assumed.
#[test]
fn shipped_layups_match_catalogue_area_diameter_and_mass() {
    let cases = [
        ("drake-300m", 468.6e-6, 0.02814, 1.628),
        ("arbutus-350m", 402.8e-6, 0.02607, 1.108),
        ("bench-final", 126.7e-6, 0.0144, 0.3493),
    ];
    for (name, area, d, mass) in cases {
        let m = shipped(name);
        let l = m.conductor.layup.as_ref().expect("a layup");
        assert!(
            rel(l.area_m2(), area) < 0.01,
            "{name}: area {}",
            l.area_m2()
        );
        assert!(
            rel(l.outer_diameter_m(), d) < 0.01,
            "{name}: D {}",
            l.outer_diameter_m()
        );
        assert!(
            rel(l.mass_per_length_kg_m(), mass) < 0.015,
            "{name}: mass {}",
            l.mass_per_length_kg_m()
        );
    }
    // Drake's aluminium area is its 795 kcmil
    let drake = shipped("drake-300m");
    let al = drake
        .conductor
        .layup
        .as_ref()
        .unwrap()
        .area_of_density_m2(density::ALUMINIUM_KG_M3);
    assert!(rel(al, 795.0 * 0.506_707e-6) < 0.01, "{al}");
}

#[test]
fn shipped_models_keep_their_numbers_and_their_ei_lies_between_the_bounds() {
    // the layups are data: the models' rigidities are the explicit (or solid-circle) ones
    let drake = shipped("drake-300m");
    assert_eq!(drake.conductor.flexural_rigidity_nm2, 1500.0);
    assert_eq!(drake.conductor.axial_rigidity_n, Some(3.5e7));
    assert_eq!(drake.conductor.mass_per_length_kg_m, 1.628);
    assert_eq!(drake.conductor.diameter_m, Some(0.02814));
    let arbutus = shipped("arbutus-350m");
    assert_eq!(arbutus.conductor.flexural_rigidity_nm2, 750.0);
    let bench = shipped("bench-final");
    let solid = 71e9 * PI * 0.0144f64.powi(4) / 64.0;
    assert!(rel(bench.conductor.flexural_rigidity_nm2, solid) < 1e-15);
    let solid_ea = 71e9 * PI * 0.0144f64.powi(2) / 4.0;
    assert!(rel(bench.conductor.axial_rigidity_n.unwrap(), solid_ea) < 1e-15);
    // the comments' claims: Arbutus's 750 N m² lies between the bounds; Drake's 1500 N m²
    // sits at the stuck end (within 1 % of EI_max with the lay, below it with straight wires)
    let bounds = |m: &Model| {
        let l = m.conductor.layup.as_ref().unwrap();
        (l.flexural_rigidity_min_nm2(), l.flexural_rigidity_max_nm2())
    };
    let (lo, hi) = bounds(&arbutus);
    assert!(lo < 750.0 && 750.0 < hi, "{lo} {hi}");
    let (lo, hi) = bounds(&drake);
    assert!(lo < 1500.0 && rel(1500.0, hi) < 0.01, "{lo} {hi}");
    let straight = Layup::new(
        drake
            .conductor
            .layup
            .as_ref()
            .unwrap()
            .layers
            .iter()
            .map(|l| Layer {
                lay: Lay::Straight,
                ..l.clone()
            })
            .collect(),
    )
    .unwrap();
    assert!(1500.0 < straight.flexural_rigidity_max_nm2());
    // the solid circle of the bench lies above even the stuck bound of its seven wires
    let l = bench.conductor.layup.as_ref().unwrap();
    assert!(l.flexural_rigidity_max_nm2() < solid);
}

const LAYERED: &str = r#"
[conductor]
length = 10.0
tension = 1000.0
flexural_rigidity = FLEX
[[conductor.layers]]
wires = 1
wire_diameter = 0.004
material = "aluminium"
youngs_modulus = 69e9
[[conductor.layers]]
wires = 6
wire_diameter = 0.004
material = "aluminium"
youngs_modulus = 69e9
lay_ratio = 12
[supports]
left = "pinned"
right = "pinned"
"#;

fn layered(flex: &str) -> Result<Model, spanfe::error::InputError> {
    Model::from_toml_str(&LAYERED.replace("FLEX", flex), "layered.toml")
}

#[test]
fn flexural_rigidity_min_max_and_a_number_with_a_layup() {
    let min = layered("\"min\"").unwrap();
    let max = layered("\"max\"").unwrap();
    let num = layered("42.0").unwrap();
    let l = min.conductor.layup.clone().unwrap();
    assert_eq!(
        min.conductor.flexural_rigidity_nm2,
        l.flexural_rigidity_min_nm2()
    );
    assert_eq!(
        max.conductor.flexural_rigidity_nm2,
        l.flexural_rigidity_max_nm2()
    );
    assert_eq!(num.conductor.flexural_rigidity_nm2, 42.0);
    // what the file leaves out comes from the layup: mass, diameter, EA
    assert_eq!(min.conductor.mass_per_length_kg_m, l.mass_per_length_kg_m());
    assert_eq!(min.conductor.diameter_m, Some(l.outer_diameter_m()));
    assert_eq!(min.conductor.axial_rigidity_n, Some(l.axial_rigidity_n()));
}

#[test]
fn layup_errors_are_one_line_and_name_the_key() {
    let err = layered("\"stiff\"").unwrap_err();
    assert_eq!(err.key, "conductor.flexural_rigidity");
    // "min" without a layup
    let text = "[conductor]\nlength = 10.0\nmass_per_length = 1.0\ntension = 1000.0\nflexural_rigidity = \"min\"\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n";
    let err = Model::from_toml_str(text, "plain.toml").unwrap_err();
    assert_eq!(err.key, "conductor.flexural_rigidity");
    let shown = err.to_string();
    assert!(
        shown.starts_with("plain.toml: conductor.flexural_rigidity: "),
        "{shown}"
    );
    assert!(!shown.contains('\n'));
    // bad layer keys name the layer
    let bad = LAYERED.replace("FLEX", "\"max\"").replace(
        "material = \"aluminium\"\nyoungs_modulus = 69e9\nlay_ratio",
        "material = \"copper\"\nyoungs_modulus = 69e9\nlay_ratio",
    );
    let err = Model::from_toml_str(&bad, "l.toml").unwrap_err();
    assert_eq!(err.key, "conductor.layers[2].material");
    let bad = LAYERED
        .replace("FLEX", "\"max\"")
        .replace("wires = 6", "wires = 7");
    let err = Model::from_toml_str(&bad, "l.toml").unwrap_err();
    assert_eq!(err.key, "conductor.layers");
    assert!(err.reason.starts_with("layer 2:"), "{}", err.reason);
    let bad = LAYERED
        .replace("FLEX", "\"max\"")
        .replace("lay_ratio = 12", "lay_ratio = 12\nlay_angle = 10");
    let err = Model::from_toml_str(&bad, "l.toml").unwrap_err();
    assert_eq!(err.key, "conductor.layers[2].lay_angle");
    let bad = LAYERED
        .replace("FLEX", "\"max\"")
        .replace("wires = 1\n", "wires = 1\nstrands = 2\n");
    let err = Model::from_toml_str(&bad, "l.toml").unwrap_err();
    assert_eq!(err.key, "conductor.layers[1].strands");
}

#[test]
fn print_shipped_layups() {
    // not an assertion: the numbers quoted in the models' comments, shown with --nocapture
    for name in ["drake-300m", "arbutus-350m", "bench-final"] {
        let m = shipped(name);
        let l = m.conductor.layup.as_ref().unwrap();
        println!(
            "{name}: area {:.1} mm², D {:.2} mm, {:.4} kg/m, EA {:.3e} N, EI_min {:.2} N m², EI_max {:.1} N m², angles {:?}°",
            l.area_m2() * 1e6,
            l.outer_diameter_m() * 1e3,
            l.mass_per_length_kg_m(),
            l.axial_rigidity_n(),
            l.flexural_rigidity_min_nm2(),
            l.flexural_rigidity_max_nm2(),
            l.lay_angle_rad
                .iter()
                .map(|a| (a.to_degrees() * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
    }
}
