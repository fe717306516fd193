//! Aeolian severity benchmarks, the README's speed criteria on the 300 m Drake span
//! (`models/drake-300m-aeolian.toml`, CIGRE wind, Foti damping), 0.5–7 m/s by 0.05 m/s
//! (131 wind speeds, locked-in modes 3.5–50 Hz):
//!
//! - `drake_band_baseline`: the band solve of the modal table alone (2.85–50.4 Hz, the
//!   locked-in modes with their margin), the baseline the severity curve adds to;
//! - `drake_severity_bare`: one band solve of all the locked-in modes, then the balance,
//!   clamp stress and life at every wind speed (goal ≤ 0.5 s);
//! - `drake_severity_bare_and_dampers`: the same plus the Stockbridge configuration
//!   (same modes, the dampers' impedance);
//! - `drake_severity_robot_at_antinode`: the robot moved to the antinode of each locked-in
//!   mode and the modes re-solved with it there, per wind speed (goal ≤ 5 s).
//!
//! Run with `cargo bench --bench aeolian`.

use criterion::{criterion_group, criterion_main, Criterion};
use spanfe::aeolian::{severity, ConfigurationKind};
use spanfe::model::Model;
use std::hint::black_box;
use std::path::Path;

fn with(configurations: &[ConfigurationKind]) -> Model {
    let mut m = Model::from_file(Path::new("models/drake-300m-aeolian.toml")).unwrap();
    m.aeolian.as_mut().unwrap().configurations = configurations.to_vec();
    m
}

fn bench_severity(c: &mut Criterion) {
    let mut g = c.benchmark_group("aeolian");
    g.sample_size(10);
    let bare = with(&[ConfigurationKind::Bare]);
    assert_eq!(
        severity::analyse(&bare).unwrap().configurations[0]
            .rows
            .len(),
        131
    );
    let band = spanfe::modal::Request::Band {
        lo_hz: 2.85,
        hi_hz: 50.4,
    };
    let settings = spanfe::modal::Settings::default();
    // the span the bare curve solves: no attachments, no dampers
    let mut span = bare.clone();
    span.attachments.clear();
    span.stockbridges.clear();
    g.bench_function("drake_band_baseline", |b| {
        b.iter(|| black_box(spanfe::modal_table::analyse(&span, band, &settings).unwrap()))
    });
    g.bench_function("drake_severity_bare", |b| {
        b.iter(|| black_box(severity::analyse(&bare).unwrap()))
    });
    let both = with(&[ConfigurationKind::Bare, ConfigurationKind::Dampers]);
    g.bench_function("drake_severity_bare_and_dampers", |b| {
        b.iter(|| black_box(severity::analyse(&both).unwrap()))
    });
    let robot = with(&[ConfigurationKind::RobotAtAntinode]);
    g.bench_function("drake_severity_robot_at_antinode", |b| {
        b.iter(|| black_box(severity::analyse(&robot).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, bench_severity);
criterion_main!(benches);
