//! The simulated antinode search on the final bench with the robot.

use spanfe::model::Model;
use spanfe::tracking::{self, Curve, Drive, Rig, Sensor, Truth};
use std::path::Path;

fn rig(f: f64) -> Rig {
    let m = Model::from_file(Path::new("models/bench-final-robot.toml")).unwrap();
    Rig::new(&m, 0, f, &Drive::default()).unwrap()
}

#[test]
fn noise_free_hill_climb_ends_near_the_local_maximum_from_every_start_in_loops_2_and_3() {
    // The seed's rule updates the reference reading at every stop, so where both neighbours
    // of the peak read more than the margin below it the robot shuttles across the peak
    // forever (the thesis's "unnecessary oscillation"). Such a run is stopped by the step
    // limit; it must then be shuttling about a stop within half a step of the maximum. A
    // run that declares an antinode stops where two successive readings differ by less than
    // the margin: the maximum then lies between its last two stops, so within one step of
    // where it stands, and not always within half (here the worst is 4.7 cm, from 1.67 m);
    // the median error over all starts must still be within half a step.
    let rig = rig(32.0);
    let (sensor, drive) = (Sensor::default(), Drive::default());
    let step = 0.0875;
    let mut report = Vec::new();
    let (mut declared, mut shuttling) = (0, 0);
    let mut errors: Vec<f64> = Vec::new();
    for i in 0..=30 {
        let start = 0.95 + 0.06 * i as f64;
        let mut s = tracking::HillClimb::new(step, 0.2);
        let r = tracking::run(&rig, &mut s, start, &sensor, &drive, 7, 200).unwrap();
        let local = tracking::local_maximum(&rig, r.final_m, step / 4.0).unwrap();
        let err = (r.final_m - local).abs();
        report.push(format!(
            "{start:.3} → {:.4} (max {local:.4}, err {err:.4}, {})",
            r.final_m,
            if r.converged { "declared" } else { "shuttling" }
        ));
        if r.converged {
            declared += 1;
            let before = r.path[r.path.len() - 2].position_m;
            let (a, b) = (before.min(r.final_m), before.max(r.final_m));
            assert!(
                err <= step && local >= a - 1e-3 && local <= b + 1e-3,
                "{}",
                report.join("\n")
            );
            errors.push(err);
        } else {
            shuttling += 1;
            // it shuttles x → x ± step → x: the stop it keeps returning to is the centre
            let tail = &r.path[r.path.len() - 4..];
            let centre = tail
                .iter()
                .find(|p| {
                    tail.iter()
                        .filter(|q| (q.position_m - p.position_m).abs() < 1e-9)
                        .count()
                        >= 2
                })
                .expect("a shuttle revisits its centre")
                .position_m;
            let local = tracking::local_maximum(&rig, centre, step / 4.0).unwrap();
            assert!(
                (centre - local).abs() <= 0.5 * step,
                "{}",
                report.join("\n")
            );
            errors.push((centre - local).abs());
        }
    }
    println!(
        "{declared} declared, {shuttling} shuttling\n{}",
        report.join("\n")
    );
    assert!(declared > 0);
    errors.sort_by(f64::total_cmp);
    assert!(
        errors[errors.len() / 2] <= 0.5 * step,
        "median error {}",
        errors[errors.len() / 2]
    );
}

#[test]
fn scan_finds_the_global_maximum_of_its_region() {
    let rig = rig(32.0);
    let region = (0.9, 2.8);
    let mut s = tracking::Scan::new(0.0875, region);
    let r = tracking::run(
        &rig,
        &mut s,
        1.5,
        &Sensor::default(),
        &Drive::default(),
        3,
        500,
    )
    .unwrap();
    assert!(r.converged);
    // the best stop of the scan is the highest reading of its grid, and no grid stop of
    // the region reads higher than where it ended
    let best = r.path.iter().map(|p| p.g_rms_m_s2).fold(0.0, f64::max);
    let end = r.path.last().unwrap();
    assert!((end.g_rms_m_s2 - best).abs() < 1e-3 * best);
    let curve = Curve::tabulate(&rig, 0.005).unwrap();
    let global = curve
        .points()
        .filter(|(x, _)| *x >= region.0 && *x <= region.1)
        .fold((0.0, 0.0), |b, p| if p.1 > b.1 { p } else { b });
    assert!(
        (end.position_m - global.0).abs() <= 0.0875 / 2.0 + 0.005,
        "{} vs {}",
        end.position_m,
        global.0
    );
}

#[test]
fn no_strategy_leaves_the_span_even_when_started_next_to_a_tower() {
    let rig = rig(32.0);
    let (lo, hi) = rig.bounds_m;
    for name in tracking::STRATEGIES {
        for start in [lo, lo + 0.01, hi - 0.01, hi] {
            let mut s = tracking::strategy(name, 0.0875, 0.2, (lo, hi)).unwrap();
            let sensor = Sensor {
                noise_m_s2: 0.5,
                ..Sensor::default()
            };
            let r = tracking::run(&rig, s.as_mut(), start, &sensor, &Drive::default(), 11, 300)
                .unwrap();
            assert!(
                r.path
                    .iter()
                    .all(|p| p.position_m >= lo && p.position_m <= hi),
                "{name} from {start}"
            );
        }
    }
}

#[test]
fn runs_are_reproducible_for_a_seed_and_differ_between_seeds() {
    let rig = rig(32.0);
    let sensor = Sensor {
        noise_m_s2: 1.0,
        ..Sensor::default()
    };
    let go = |seed| {
        let mut s = tracking::HillClimb::new(0.0875, 0.2);
        tracking::run(&rig, &mut s, 1.2, &sensor, &Drive::default(), seed, 200).unwrap()
    };
    assert_eq!(go(5), go(5));
    assert_ne!(go(5).path, go(6).path);
}

#[test]
fn tabulated_curve_matches_exact_solves() {
    let rig = rig(32.0);
    let curve = Curve::tabulate(&rig, 0.005).unwrap();
    for x in [0.31, 1.234, 2.0001, 3.3, 5.55] {
        let exact = rig.rms(x).unwrap();
        assert!(
            (curve.at(x) - exact).abs() < 1e-3 * exact.max(1.0),
            "{x}: {} vs {exact}",
            curve.at(x)
        );
    }
}

#[test]
fn a_noise_free_reading_is_the_true_rms() {
    // 200 samples at 800 Hz span exactly 8 periods of 32 Hz; 14-bit quantisation of ±8 g
    let mut rng = tracking::Rng::new(1);
    let g = tracking::read(10.0, 32.0, &Sensor::default(), &mut rng);
    assert!((g - 10.0).abs() < 0.01, "{g}");
    // clipping caps a reading at the range
    let g = tracking::read(1000.0, 32.0, &Sensor::default(), &mut rng);
    assert!(g <= 8.0 * 9.80665 + 1e-9);
}
