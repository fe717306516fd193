//! Dynamics, study and tracking benchmarks on the final bench, each beside a baseline
//! measured in the same run:
//!
//! - `harmonic_one_frequency` (complex banded solve, fill included) against
//!   `real_factorisation_same_band` (one real LDLᵀ of the same pattern);
//! - `sweep_1501` (10–25 Hz in 0.01 Hz steps, rayon) against 1501 × `harmonic_one_frequency`;
//! - `transient_30s_robot` (the robot model, dt resolving 150 Hz) against `transient_1s_robot`;
//! - `transient_1s_moving_robot_woodbury` (the robot driving, rank-one update of the fixed
//!   factor) against `transient_1s_moving_robot_refactor` (re-factoring every step);
//! - `track_hill_20_stops` against 20 × `harmonic_one_frequency` of the tracking rig;
//! - `study_speed_file` (`studies/bench-final-speed.toml`) against one configuration;
//! - `newmark_4000_dofs_0p5s` (Newmark on `benches/newmark-4000.toml`) against a 64 MiB copy
//!   (the memory bandwidth); `benches/newmark_scipy.py` steps scipy on the same matrices.

use criterion::{criterion_group, criterion_main, Criterion};
use spanfe::banded::{BandLdl, BandMatrix};
use spanfe::fe;
use spanfe::harmonic::{self, Harmonic};
use spanfe::model::Model;
use spanfe::tracking::{self, Drive, Rig, Sensor};
use spanfe::transient::{RobotUpdate, Settings, Transient};
use std::hint::black_box;
use std::path::Path;

fn robot() -> Model {
    Model::from_file(Path::new("models/bench-final-robot.toml")).unwrap()
}

fn bench_harmonic(c: &mut Criterion) {
    let model = robot();
    let sys = fe::discretise(&model, harmonic::mesh_for(&model, 32.0).mesh).unwrap();
    let h = Harmonic::new(&model, &sys).unwrap();
    let mut g = c.benchmark_group("harmonic");
    g.bench_function("harmonic_one_frequency", |b| {
        b.iter(|| black_box(h.solve(32.0).unwrap()))
    });
    g.bench_function("real_factorisation_same_band", |b| {
        b.iter(|| {
            black_box(
                BandLdl::factor(BandMatrix::from_terms(
                    sys.k.pattern(),
                    &[(&sys.k, 1.0), (&sys.m, -1e4)],
                ))
                .unwrap(),
            )
        })
    });
    let freqs = harmonic::frequency_grid(10.0, 25.0, 0.01).unwrap();
    assert_eq!(freqs.len(), 1501);
    g.sample_size(20);
    g.bench_function("sweep_1501", |b| {
        b.iter(|| black_box(h.sweep(&freqs, &[1.83]).unwrap()))
    });
    g.finish();
}

fn bench_transient(c: &mut Criterion) {
    let model = robot();
    let mut g = c.benchmark_group("transient");
    g.sample_size(10);
    for (name, s) in [("transient_1s_robot", 1.0), ("transient_30s_robot", 30.0)] {
        let t = Transient::new(&model, &Settings::new(s)).unwrap();
        g.bench_function(name, |b| b.iter(|| black_box(t.run().unwrap())));
    }
    // the robot driving at 0.5 m/min: the rank-one Woodbury update of the fixed factor
    // against re-factoring the effective matrix at every step
    let text = std::fs::read_to_string("models/bench-final-robot.toml").unwrap();
    let moving = Model::from_toml_str(
        &text.replace(
            "absorber = { mass = 0.281, stiffness = 1000.0, damping = 0.1 }",
            "absorber = { mass = 0.281, stiffness = 1000.0, damping = 0.1 }\nmotion = { speed = 0.00833, to = 2.5 }",
        ),
        "moving.toml",
    )
    .unwrap();
    for (name, update) in [
        ("transient_1s_moving_robot_woodbury", RobotUpdate::Woodbury),
        ("transient_1s_moving_robot_refactor", RobotUpdate::Refactor),
    ] {
        let mut settings = Settings::new(1.0);
        settings.robot_update = update;
        let t = Transient::new(&moving, &settings).unwrap();
        g.bench_function(name, |b| b.iter(|| black_box(t.run().unwrap())));
    }
    g.finish();
}

fn bench_tracking(c: &mut Criterion) {
    let model = robot();
    let drive = Drive::default();
    let rig = Rig::new(&model, 0, 32.0, &drive).unwrap();
    let mut g = c.benchmark_group("tracking");
    g.bench_function("track_hill_20_stops", |b| {
        b.iter(|| {
            let mut s = tracking::HillClimb::new(0.0875, 0.2);
            black_box(tracking::run(&rig, &mut s, 1.0, &Sensor::default(), &drive, 1, 19).unwrap())
        })
    });
    g.bench_function("rig_one_solve", |b| {
        b.iter(|| black_box(rig.robot_rms_acceleration(1.0).unwrap()))
    });
    g.finish();
}

fn bench_study(c: &mut Criterion) {
    let study =
        spanfe::study::Study::from_file(Path::new("studies/bench-final-speed.toml")).unwrap();
    let all: Vec<usize> = (0..study.len()).collect();
    let refs = spanfe::study::references(&study, &all).unwrap();
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    g.bench_function("study_speed_file", |b| {
        b.iter(|| black_box(spanfe::study::run(&study, &refs, &all).unwrap()))
    });
    g.bench_function("study_one_configuration", |b| {
        b.iter(|| black_box(spanfe::study::run_one(&study, &refs, 7).unwrap()))
    });
    g.finish();
}

/// Newmark steps at about 4000 unknowns (`benches/newmark-4000.toml`), against a plain
/// 64 MiB copy that measures the memory bandwidth the step's traffic is divided by.
fn bench_newmark_4000(c: &mut Criterion) {
    let model = Model::from_file(Path::new("benches/newmark-4000.toml")).unwrap();
    let mut g = c.benchmark_group("newmark");
    g.sample_size(10);
    // recording every step (energies, probes, RMS stations) against every 1000th: the
    // difference is the bookkeeping, the latter is the stepping itself
    for (name, every) in [
        ("newmark_4000_dofs_0p5s_recording_all", 1),
        ("newmark_4000_dofs_0p5s", 1000),
    ] {
        let mut settings = Settings::new(0.5);
        settings.rms_periods = 1;
        settings.every = Some(every);
        let t = Transient::new(&model, &settings).unwrap();
        let steps = t.run().unwrap().steps;
        eprintln!("{name}: {steps} steps per run");
        g.bench_function(name, |b| b.iter(|| black_box(t.run().unwrap())));
    }
    let src = vec![1.0f64; 8 << 20];
    let mut dst = vec![0.0f64; 8 << 20];
    g.bench_function("copy_64mib", |b| {
        b.iter(|| {
            dst.copy_from_slice(black_box(&src));
            black_box(&dst);
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    bench_harmonic,
    bench_transient,
    bench_tracking,
    bench_study,
    bench_newmark_4000
);
criterion_main!(benches);
