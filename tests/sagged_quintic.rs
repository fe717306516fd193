//! The sagged quintic frame element in the static solve and the prestressed modes: against
//! the elastic catenary, the elastica and the cubic frame element.

mod common;

use common::{rel, spanfe};
use spanfe::element::Kind;
use spanfe::mesh::Mesh;
use spanfe::modal::{self, Request, Settings};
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
    let mesh = Mesh::uniform(model.conductor.length_m, elements);
    let sys = spanfe::fe::discretise(model, mesh).unwrap();
    modal::solve(&sys, Request::Lowest(count), &Settings::default())
        .unwrap()
        .modes
        .iter()
        .map(|m| m.frequency_hz())
        .collect()
}

#[test]
fn explore() {
    let (l, m, g, ea) = (100.0, 1.5, 9.81, 2.0e9);
    for r in [0.01, 0.05] {
        let h = m * g * l / (8.0 * r);
        let w0 = m * (1.0 + h / ea) * g;
        let (elastic, _) = closed_form::elastic_catenary(w0, l, h, ea);
        for n in [4, 8, 16, 32] {
            let model = cable(l, m, h, ea, 0.0, "pinned", Kind::Quintic);
            let mesh = Mesh::uniform(l, n);
            let q = match statics::solve(&model, mesh, &StaticSettings::default()) {
                Ok(q) => q,
                Err(e) => {
                    println!("r {r} n {n}: {e}");
                    continue;
                }
            };
            let c = solve(&cable(l, m, h, ea, 0.0, "pinned", Kind::Cubic), n);
            if n == 8 && r > 0.02 {
                for rec in q.history.iter().take(40) {
                    println!(
                        "  λ {:.4} it {} res {:.2e} step {}",
                        rec.load_factor, rec.iteration, rec.residual, rec.step_length
                    );
                }
            }
            println!(
                "r {r} n {n}: quintic {:.3e} cubic {:.3e}  iters {} {}",
                rel(q.midspan_sag_m(), elastic),
                rel(c.midspan_sag_m(), elastic),
                q.iterations,
                c.iterations
            );
        }
    }
    let (l, m, ei, ea) = (7.32, 0.3493, 149.857, 1.1563e7);
    for r in [0.01, 0.05] {
        let h = m * 9.81 * l / (8.0 * r);
        for ends in ["pinned", "clamped"] {
            let reference = frequencies(&cable(l, m, h, ea, ei, ends, Kind::Cubic), 1280, 12);
            let refq = frequencies(&cable(l, m, h, ea, ei, ends, Kind::Quintic), 160, 12);
            let d: f64 = reference
                .iter()
                .zip(&refq)
                .map(|(a, b)| rel(*a, *b))
                .fold(0.0, f64::max);
            println!("r {r} {ends}: cubic 1280 vs quintic 160: {d:.2e}");
            for n in [5, 10, 20, 40] {
                let f = frequencies(&cable(l, m, h, ea, ei, ends, Kind::Quintic), n, 12);
                let e: Vec<String> = f
                    .iter()
                    .zip(&refq)
                    .map(|(a, b)| format!("{:.1e}", rel(*a, *b)))
                    .collect();
                println!("  n {n}: {}", e.join(" "));
            }
        }
    }
}
