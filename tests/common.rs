//! Shared builders for the integration tests.
#![allow(dead_code)]

use spanfe::model::Model;

/// A model from TOML text (panics with the error on a bad text: test inputs are ours).
pub fn model(text: &str) -> Model {
    Model::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

/// A bare span with the given ends, tension (N), EI (N m²), and optional `[mesh]` lines.
pub fn span(
    length: f64,
    mass: f64,
    tension: f64,
    ei: f64,
    left: &str,
    right: &str,
    extra: &str,
) -> Model {
    model(&format!(
        "[conductor]\nlength = {length}\nmass_per_length = {mass}\ntension = {tension}\nflexural_rigidity = {ei}\n\
         [supports]\nleft = \"{left}\"\nright = \"{right}\"\n{extra}"
    ))
}

/// The final test bench of the seed thesis (Table 2.4), pinned–pinned.
pub fn bench(extra: &str) -> Model {
    let ei = 71e9 * std::f64::consts::PI * 0.0144f64.powi(4) / 64.0;
    span(7.32, 0.3493, 872.0, ei, "pinned", "pinned", extra)
}

/// Relative difference a/b − 1.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Runs the `spanfe` binary with `args`: (exit code, stdout, stderr).
pub fn spanfe(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_spanfe"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Checks every row of `t` against `exact` (Hz, by mode number): each mode's actual error is
/// within its printed estimate (round-off aside), and the table's printed estimate is at
/// least the worst actual error and at most `factor` times it. Returns (worst actual,
/// printed).
pub fn estimates_bound(
    t: &spanfe::modal_table::ModalTable,
    exact: impl Fn(usize) -> f64,
    what: &str,
    factor: f64,
) -> (f64, f64) {
    let mut worst: f64 = 0.0;
    for r in &t.rows {
        let actual = rel(r.frequency_hz, exact(r.n));
        worst = worst.max(actual);
        assert!(
            actual <= r.estimated_error + 1e-11,
            "{what}: mode {} actual {actual:e} > estimate {:e}",
            r.n,
            r.estimated_error
        );
    }
    let printed = t.estimated_error();
    assert!(
        printed >= worst && printed <= factor * worst,
        "{what}: printed {printed:e}, worst actual {worst:e}"
    );
    (worst, printed)
}

/// The lowest `count` frequencies (Hz) of `model` on `elements` uniform elements (Lanczos),
/// without the automatic mesh.
pub fn uniform_frequencies(model: &Model, elements: usize, count: usize) -> Vec<f64> {
    use spanfe::modal::{self, Request, Settings};
    let mesh = spanfe::mesh::Mesh::uniform(model.conductor.length_m, elements);
    let sys = spanfe::fe::discretise(model, mesh).unwrap();
    modal::solve(&sys, Request::Lowest(count), &Settings::default())
        .unwrap()
        .modes
        .iter()
        .map(|m| m.frequency_hz())
        .collect()
}

/// A small deterministic generator (xorshift64*) for the random campaigns, so every failure
/// is reproducible by its seed.
pub struct Rng(pub u64);

impl Rng {
    /// A uniform number in [0, 1) (not an iterator: the stream never ends).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A uniform number in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    /// A number whose logarithm is uniform in [ln lo, ln hi).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.next()).exp()
    }
    /// A uniform integer in 0..n.
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next() * n as f64) as usize).min(n - 1)
    }
}
