//! The sagged quintic frame element in the static solve and the prestressed modes: against
//! the elastic catenary, the elastica and the cubic frame element.

mod common;

use common::rel;
use spanfe::element::Kind;
use spanfe::mesh::Mesh;
use spanfe::model::Model;
use spanfe::statics::{self, closed_form, StaticSettings};

#[allow(clippy::too_many_arguments)]
fn cable(l: f64, m: f64, h: f64, ea: f64, ei: f64, ends: &str, kind: Kind) -> Model {
    let mut model = common::model(&format!(
        "[conductor]\nlength = {l}\nmass_per_length = {m}\ntension = {h}\nflexural_rigidity = {ei}\n\
         axial_rigidity = {ea}\n[supports]\nleft = \"{ends}\"\nright = \"{ends}\"\n\
         [gravity]\ng = 9.81\n"
    ));
    model.mesh.element = Some(kind);
    model
}

fn solve(model: &Model, elements: usize) -> statics::StaticState {
    let mesh = Mesh::uniform(model.conductor.length_m, elements);
    statics::solve(model, mesh, &StaticSettings::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn frequencies(model: &Model, elements: usize, count: usize) -> Vec<f64> {
    common::uniform_frequencies(model, elements, count)
}

#[test]
fn the_sag_is_the_elastic_catenary_at_sixth_order_where_the_cubic_is_at_fourth() {
    // a pure cable (EI = 0): the exact reference is the elastic catenary
    let (l, m, ea) = (100.0, 1.5, 2.0e9);
    println!("sag    elements  quintic error  cubic error  quintic iterations");
    for r in [0.01, 0.05] {
        let h = m * 9.81 * l / (8.0 * r);
        let w0 = m * (1.0 + h / ea) * 9.81;
        let (elastic, _) = closed_form::elastic_catenary(w0, l, h, ea);
        let mut errors = Vec::new();
        for n in [4, 8, 16] {
            let q = solve(&cable(l, m, h, ea, 0.0, "pinned", Kind::Quintic), n);
            let c = solve(&cable(l, m, h, ea, 0.0, "pinned", Kind::Cubic), n);
            let (eq, ec) = (
                rel(q.midspan_sag_m(), elastic),
                rel(c.midspan_sag_m(), elastic),
            );
            println!(
                "{:3.0} %  {n:8}  {eq:.2e}       {ec:.2e}     {}",
                100.0 * r,
                q.iterations
            );
            assert!(rel(q.horizontal_tension_n, h) < 1e-10);
            // the quintic on n elements is far closer than the cubic
            assert!(
                eq < 1e-3 * ec,
                "r {r}, {n} elements: {eq:.2e} vs cubic {ec:.2e}"
            );
            errors.push(eq);
        }
        // sixth order while the error is above round-off (1e-14)
        assert!((errors[0] / errors[1]).log2() > 5.5, "{errors:?}");
        assert!(errors[2] < 1e-11, "{errors:?}");
    }
}

#[test]
fn in_plane_frequencies_converge_at_sixth_order_or_better_and_agree_with_the_cubic() {
    // the final bench's conductor at 1 % and 5 % sag, pinned and clamped, with its EI
    let (l, m, ei, ea) = (7.32, 0.3493, 149.857, 1.1563e7);
    for r in [0.01, 0.05] {
        let h = m * 9.81 * l / (8.0 * r);
        for ends in ["pinned", "clamped"] {
            let quintic = cable(l, m, h, ea, ei, ends, Kind::Quintic);
            let reference = frequencies(&quintic, 160, 12);
            // an independent discretisation: the cubic frame element on 1280 elements
            // (its own error ≲ 1e-9 here)
            let cubic = frequencies(&cable(l, m, h, ea, ei, ends, Kind::Cubic), 1280, 12);
            let agree = reference
                .iter()
                .zip(&cubic)
                .map(|(a, b)| rel(*a, *b))
                .fold(0.0, f64::max);
            let (e10, e20): (Vec<f64>, Vec<f64>) = [10, 20]
                .map(|n| frequencies(&quintic, n, 12))
                .map(|f| f.iter().zip(&reference).map(|(a, b)| rel(*a, *b)).collect())
                .into();
            let worst = |e: &[f64]| e.iter().copied().fold(0.0, f64::max);
            let order = (worst(&e10) / worst(&e20)).log2();
            println!(
                "{:2.0} % {ends:8}: cubic on 1280 vs quintic on 160: {agree:.1e}; worst error on 10 / 20 elements {:.1e} / {:.1e}: order {order:.2}",
                100.0 * r,
                worst(&e10),
                worst(&e20)
            );
            assert!(agree < 2e-9, "{r} {ends}: {agree:.2e}");
            assert!(order > 6.0, "{r} {ends}: order {order:.2}");
        }
    }
}

#[test]
fn the_static_solve_starts_from_the_cubic_equilibrium_and_converges_in_a_few_steps() {
    // 5 % sag on four 25 m elements: load-stepping the quintic from the straight chord
    // stalled here; from the cubic's equilibrium on the same mesh Newton converges
    let (l, m, ea) = (100.0, 1.5, 2.0e9);
    let h = m * 9.81 * l / (8.0 * 0.05);
    let model = cable(l, m, h, ea, 0.0, "pinned", Kind::Quintic);
    let state = solve(&model, 4);
    let cubic = solve(&cable(l, m, h, ea, 0.0, "pinned", Kind::Cubic), 4);
    let quintic_iterations = state.iterations - cubic.iterations;
    println!(
        "iterations: cubic {}, then quintic {quintic_iterations}",
        cubic.iterations
    );
    assert!(quintic_iterations <= 8, "{quintic_iterations}");
    assert!(state.final_residual() < 1e-10);
    assert_eq!(state.element, Kind::Quintic);
    // the interior is the element's own: the w bubbles carry part of the sag
    assert!(state.element_interior.iter().any(|z| z[3].abs() > 1e-6));
}
