//! Modal engine benchmarks. Speed goals are ratios measured in the same run:
//!
//! - `drake_band_3_150`: every mode in 3–150 Hz of the 300 m Drake span at 1e-4 accuracy
//!   (445 modes, the README's reference job), against `drake_single_factorisation`, one
//!   banded LDLᵀ of the same K − σM (the unit of work the job is made of);
//! - `drake_gravity_static_and_band`: the same band with `[gravity]`, the static sag solve
//!   and the prestressed tangent system included, against `drake_band_3_150`; and
//!   `drake_gravity_static_and_band_with_table` against `drake_band_3_150_with_table`;
//! - `bench_lowest_10`: the lowest 10 modes of the final bench, with the dense path on the
//!   same system as its baseline.
//!
//! Run with `cargo bench --bench modal`; `benches/compare_scipy.py` times scipy on the
//! engine's own exported matrices.

use criterion::{criterion_group, criterion_main, Criterion};
use spanfe::banded::{BandLdl, BandMatrix};
use spanfe::fe;
use spanfe::modal::{self, Method, Request, Settings};
use spanfe::model::Model;
use std::hint::black_box;
use std::path::Path;

fn drake() -> Model {
    let mut m = Model::from_file(Path::new("models/drake-300m.toml")).unwrap();
    m.mesh.tolerance = 1e-4;
    m
}

fn bench_drake(c: &mut Criterion) {
    let model = drake();
    let choice = spanfe::mesh::choose(&model, 150.0);
    let sys = fe::discretise(&model, choice.mesh).unwrap();
    let band = Request::Band {
        lo_hz: 3.0,
        hi_hz: 150.0,
    };
    let settings = Settings::default();
    assert_eq!(
        modal::solve(&sys, band, &settings).unwrap().modes.len(),
        445
    );
    let mut g = c.benchmark_group("drake");
    g.sample_size(20);
    g.bench_function("drake_band_3_150", |b| {
        b.iter(|| black_box(modal::solve(&sys, band, &settings).unwrap()))
    });
    g.bench_function("drake_band_3_150_with_table", |b| {
        b.iter(|| black_box(spanfe::modal_table::analyse(&model, band, &settings).unwrap()))
    });
    // the same job about the sagged state: the static solve, the tangent system, the band
    let mut sagged = model.clone();
    sagged.gravity = Some(spanfe::model::Gravity { g_m_s2: 9.81 });
    let sagged_mesh = spanfe::mesh::choose(&sagged, 150.0).mesh;
    g.bench_function("drake_gravity_static_and_band", |b| {
        b.iter(|| {
            let (sys, _) = fe::discretise_with_state(&sagged, sagged_mesh.clone()).unwrap();
            black_box(modal::solve(&sys, band, &settings).unwrap())
        })
    });
    g.bench_function("drake_gravity_static_and_band_with_table", |b| {
        b.iter(|| black_box(spanfe::modal_table::analyse(&sagged, band, &settings).unwrap()))
    });
    let sigma = modal::lambda_of_hz(75.0);
    g.bench_function("drake_single_factorisation", |b| {
        b.iter(|| {
            let a = BandMatrix::from_terms(sys.k.pattern(), &[(&sys.k, 1.0), (&sys.m, -sigma)]);
            black_box(BandLdl::factor(a).unwrap())
        })
    });
    g.finish();
}

fn bench_final(c: &mut Criterion) {
    let model = Model::from_file(Path::new("models/bench-final.toml")).unwrap();
    let settings = Settings::default();
    let mut g = c.benchmark_group("bench_final");
    g.bench_function("bench_lowest_10", |b| {
        b.iter(|| {
            black_box(spanfe::modal_table::analyse(&model, Request::Lowest(10), &settings).unwrap())
        })
    });
    let choice = spanfe::mesh::choose(&model, 80.0);
    let sys = fe::discretise(&model, choice.mesh).unwrap();
    let dense = Settings {
        method: Method::Dense,
        ..Settings::default()
    };
    g.bench_function("bench_lowest_10_dense_baseline", |b| {
        b.iter(|| black_box(modal::solve(&sys, Request::Lowest(10), &dense).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench_drake, bench_final);
criterion_main!(benches);
