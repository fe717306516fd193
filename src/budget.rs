//! Bounded work: every command estimates the size of its job from the model and the request
//! before it solves anything, and refuses a job past the limits below (exit code 2, one line
//! with the estimate and the way out) rather than run for hours or exhaust the memory.
//!
//! An [`Estimate`] counts the unknowns of the automatic mesh (as [`mesh::choose`] would pick
//! it), the modes to be found (for a band, the bare span's beam formula counted up to the top
//! of the band, plus one per absorber), and how often the job repeats a solve (frequencies of
//! a sweep, time steps, configurations of a study). From these it predicts the memory and the
//! time on one core with the per-unit costs below, measured on the shipped models (release
//! build): 600 modes of `drake-300m.toml` on 35 024 unknowns take 26 s and 0.36 GB; a sweep of
//! 1 500 frequencies on 405 unknowns 0.33 s; 90 240 Newmark steps on 101 unknowns 0.47 s. The
//! constants round these up, so the estimate errs on the slow side.
//!
//! | limit | value | way out |
//! |---|---|---|
//! | estimated time | [`MAX_SECONDS`] = 300 s | fewer modes, a narrower band, fewer frequencies or steps, a smaller grid, a coarser `[mesh] tolerance` |
//! | estimated memory | [`MAX_MEMORY_BYTES`] = 2 GB | the same |
//! | dense solver | [`dense::MAX_UNKNOWNS`] unknowns | the Lanczos solver (the default) |
//!
//! The environment variable `SPANFE_MAX_SECONDS` (a number of seconds > 0) lowers or raises
//! the time limit, e.g. for a batch machine or a test harness that runs thousands of jobs.
//!
//! A study multiplies its configurations by the estimate of one configuration (its first,
//! with the study's output modes and frequency) and is refused before the first runs.

use crate::error::{Error, InputError};
use crate::mesh::{self, MeshChoice};
use crate::modal::{dense, Method, Request};
use crate::model::Model;

/// Longest job accepted, in estimated seconds on one core.
pub const MAX_SECONDS: f64 = 300.0;
/// The environment variable that replaces [`MAX_SECONDS`].
pub const MAX_SECONDS_VAR: &str = "SPANFE_MAX_SECONDS";

/// The time limit in force (s): [`MAX_SECONDS_VAR`] when set, else [`MAX_SECONDS`].
///
/// # Errors
/// An input error when the variable is set to anything but a finite number > 0.
pub fn max_seconds() -> Result<f64, Error> {
    match std::env::var(MAX_SECONDS_VAR) {
        Err(std::env::VarError::NotPresent) => Ok(MAX_SECONDS),
        Ok(v)
            if v.trim()
                .parse::<f64>()
                .is_ok_and(|x| x > 0.0 && x.is_finite()) =>
        {
            Ok(v.trim().parse().expect("checked"))
        }
        Ok(v) => Err(Error::Input(InputError::new(
            "environment",
            MAX_SECONDS_VAR,
            format!("expected a number of seconds > 0 (got '{v}')"),
        ))),
        Err(_) => Err(Error::Input(InputError::new(
            "environment",
            MAX_SECONDS_VAR,
            "expected a number of seconds > 0 (not valid Unicode)",
        ))),
    }
}

/// Largest memory a job may be estimated to need (bytes).
pub const MAX_MEMORY_BYTES: f64 = 2e9;

/// Seconds per (mode × unknown) of a Lanczos modal solve, counts and brackets included
/// (measured 1.24e-6 for 600 modes on 35 024 unknowns; it grows slowly with the size).
pub const SECONDS_PER_MODE_UNKNOWN: f64 = 1.5e-6;
/// Bytes per (mode × unknown) of a modal solve: the vectors, the Lanczos bases and the
/// table's copies (measured 17).
pub const BYTES_PER_MODE_UNKNOWN: f64 = 24.0;
/// Bytes per unknown one thread holds while it solves a Lanczos slice without keeping the
/// vectors: the basis and its M-products (about 3 columns of each per mode of the slice, and
/// 40 more), the locked and the Ritz vectors. Measured about 1 000 from the peak memory of
/// Condor (1.522 kg/m, 25 kN, EI 1 500 N m², clamped) in 3–150 Hz on 600 m and 1 200 m (51 020
/// and 102 040 unknowns, 212 and 366 MB on 2 threads).
pub const BYTES_PER_SLICE_UNKNOWN: f64 = 1500.0;
/// Bytes per node, antinode or loop length of a table that does not keep its vectors: the
/// row's number (8) and, for a table or CSV, its text (about 11).
pub const BYTES_PER_TABLE_ENTRY: f64 = 32.0;
/// Seconds per (frequency × unknown) of a harmonic solve, complex factorisation included
/// (measured 5.4e-7).
pub const SECONDS_PER_FREQUENCY_UNKNOWN: f64 = 1e-6;
/// Seconds per (time step × unknown) of a transient (measured 5.2e-8).
pub const SECONDS_PER_STEP_UNKNOWN: f64 = 1e-7;
/// Bytes per unknown of one banded factorisation and its work vectors (complex, with room
/// for the band of the device couplings).
pub const BYTES_PER_UNKNOWN: f64 = 400.0;

/// The predicted size of one job.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Unknowns of the discretised system.
    pub unknowns: usize,
    /// What is counted, for the message (e.g. "3000 modes", "1e9 time steps").
    pub what: String,
    /// Predicted memory (bytes).
    pub memory_bytes: f64,
    /// Predicted time on one core (s).
    pub seconds: f64,
}

impl Estimate {
    /// `self` repeated `times` times (a study's configurations): time adds up, memory does not.
    pub fn repeated(&self, times: f64, what: &str) -> Estimate {
        Estimate {
            unknowns: self.unknowns,
            what: format!("{} {what} of {}", fmt_count(times), self.what),
            memory_bytes: self.memory_bytes,
            seconds: self.seconds * times,
        }
    }

    /// Ok within [`max_seconds`] and [`MAX_MEMORY_BYTES`]; otherwise an input error on `key`
    /// that states the estimate and `way_out`.
    pub fn check(&self, key: &str, way_out: &str) -> Result<(), Error> {
        let max_s = max_seconds()?;
        // a NaN estimate (from non-finite model values) is refused too
        let within = self.seconds <= max_s && self.memory_bytes <= MAX_MEMORY_BYTES;
        if within {
            return Ok(());
        }
        Err(Error::Input(InputError::new(
            "command line",
            key,
            format!(
                "the job is too large: {} on {} unknowns, estimated {:.1e} s and {:.2} GB, past the limits of {max_s} s and {:.0} GB: {way_out}",
                self.what,
                self.unknowns,
                self.seconds,
                self.memory_bytes / 1e9,
                MAX_MEMORY_BYTES / 1e9
            ),
        )))
    }
}

/// A count for a message: integers as such, huge ones in scientific notation.
fn fmt_count(x: f64) -> String {
    if x < 1e7 {
        format!("{x:.0}")
    } else {
        format!("{x:.1e}")
    }
}

/// Unknowns of `model` on the mesh of `choice`: (w, θ) at every node, (u, w, θ) with
/// `[gravity]`, the quintic's two interior unknowns per element, one per absorber (supports
/// ignored: an estimate, on the high side).
pub fn unknowns(model: &Model, choice: &MeshChoice) -> usize {
    let per_node = if model.gravity.is_some() { 3 } else { 2 };
    let elements = choice.mesh.elements();
    per_node * (elements + 1)
        + mesh::element_of(model).interior() * elements
        + model.device_unknown_count()
}

/// How many modes of the bare span lie below `f_hz` (Hz), from the pinned beam formula
/// ω² m = T k² + EI k⁴ with k = nπ/L (the pinned spectrum is the denser one), plus one per
/// absorber and, with `[gravity]`, as many again for the axial modes' share.
pub fn modes_below(model: &Model, f_hz: f64) -> f64 {
    let c = &model.conductor;
    let (l, t, ei, m) = (
        c.length_m,
        c.tension_n.max(0.0),
        c.flexural_rigidity_nm2.max(0.0),
        c.mass_per_length_kg_m,
    );
    if f_hz.is_nan() || f_hz <= 0.0 {
        return model.device_unknown_count() as f64;
    }
    let w2m = (2.0 * std::f64::consts::PI * f_hz).powi(2) * m;
    // the root of EI k⁴ + T k² − mω² = 0 in a form without cancellation
    let k2 = 2.0 * w2m / (t + (t * t + 4.0 * ei * w2m).sqrt());
    let n = k2.sqrt() * l / std::f64::consts::PI;
    let n = if n.is_finite() { n.floor() } else { f64::MAX };
    let n = if model.gravity.is_some() { 2.0 * n } else { n };
    n + model.device_unknown_count() as f64
}

/// The estimate of a modal job (`modes`, and each configuration of a study) that keeps every
/// eigenvector ([`modes_with`] with `keep_vectors`).
pub fn modes(model: &Model, request: Request, method: Method) -> Result<Estimate, Error> {
    modes_with(model, request, method, true)
}

/// The estimate of a modal job: the mesh the job would choose first, and the modes asked for
/// or counted in the band. With `keep_vectors` the memory grows as modes × unknowns; without
/// ([`crate::modal::Settings::keep_vectors`] off) each thread holds one slice's Lanczos basis
/// and the table holds only the rows, whose nodes, antinodes and loops grow as the square of
/// the highest mode number. The dense solver is refused past [`dense::MAX_UNKNOWNS`] here,
/// before the mesh is built.
pub fn modes_with(
    model: &Model,
    request: Request,
    method: Method,
    keep_vectors: bool,
) -> Result<Estimate, Error> {
    let design = crate::modal_table::design_frequency(model, request);
    let choice = mesh::choose(model, design);
    choice.require_resolved(model)?;
    let n = unknowns(model, &choice);
    if method == Method::Dense && n > dense::MAX_UNKNOWNS {
        return Err(Error::Input(InputError::new(
            "command line",
            "--solver",
            format!(
                "the dense solver takes at most {} unknowns and this job needs about {n} (about {:.1} GB of dense matrices): use the Lanczos solver (the default)",
                dense::MAX_UNKNOWNS,
                6.0 * (n as f64).powi(2) * 8.0 / 1e9
            ),
        )));
    }
    // the modes counted, and the highest mode number below the lowest and the highest
    let (count, ranks) = match request {
        Request::Lowest(k) => (k as f64, (0.0, k as f64)),
        Request::Band { lo_hz, hi_hz } => {
            let (a, b) = (modes_below(model, lo_hz), modes_below(model, hi_hz));
            ((b - a).max(0.0) + 1.0, (a, b + 1.0))
        }
    };
    // a modal solve never holds more modes than unknowns
    let nf = n as f64;
    let count = count.min(nf);
    let held = if keep_vectors {
        BYTES_PER_MODE_UNKNOWN * count * nf
    } else {
        // mode r has about r nodes, r antinodes and r loops: Σ 3r over the modes
        let (a, b) = (ranks.0.min(nf), ranks.1.min(nf));
        let entries = 1.5 * (b * b - a * a).max(0.0);
        BYTES_PER_SLICE_UNKNOWN * nf * rayon::current_num_threads() as f64
            + BYTES_PER_TABLE_ENTRY * entries
    };
    Ok(Estimate {
        unknowns: n,
        what: format!("{} modes", fmt_count(count)),
        memory_bytes: held + BYTES_PER_UNKNOWN * nf,
        seconds: SECONDS_PER_MODE_UNKNOWN * count.max(1.0) * nf,
    })
}

/// The estimate of a harmonic job of `frequencies` solves on the mesh `choice`.
pub fn harmonic(model: &Model, choice: &MeshChoice, frequencies: usize) -> Estimate {
    let n = unknowns(model, choice);
    let (nf, k) = (n as f64, frequencies as f64);
    Estimate {
        unknowns: n,
        what: if frequencies == 1 {
            "1 frequency".into()
        } else {
            format!("{} frequencies", fmt_count(k))
        },
        memory_bytes: BYTES_PER_UNKNOWN * nf * rayon::current_num_threads() as f64
            + 16.0 * k * (model.attachments.len() as f64 + 4.0),
        seconds: SECONDS_PER_FREQUENCY_UNKNOWN * k * nf,
    }
}

/// The estimate of a transient of `steps` time steps on the mesh `choice`.
pub fn transient(model: &Model, choice: &MeshChoice, steps: usize) -> Estimate {
    let n = unknowns(model, choice);
    let (nf, s) = (n as f64, steps as f64);
    Estimate {
        unknowns: n,
        what: format!("{} time steps", fmt_count(s)),
        memory_bytes: BYTES_PER_UNKNOWN * nf * 4.0,
        seconds: SECONDS_PER_STEP_UNKNOWN * s * nf,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic;

    fn pinned_frequency_hz(model: &Model, n: usize) -> f64 {
        let c = &model.conductor;
        analytic::pinned_beam_frequency_hz(
            n,
            c.length_m,
            c.tension_n,
            c.flexural_rigidity_nm2,
            c.mass_per_length_kg_m,
        )
    }

    fn bench() -> Model {
        Model::from_toml_str(
            "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
             flexural_rigidity = 149.86\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n",
            "t.toml",
        )
        .unwrap()
    }

    #[test]
    fn the_band_count_inverts_the_pinned_formula() {
        let m = bench();
        for n in [1, 7, 40, 300] {
            let f = pinned_frequency_hz(&m, n);
            // just above mode n: n modes below; just below: n − 1
            assert_eq!(modes_below(&m, f * (1.0 + 1e-9)), n as f64, "mode {n}");
            assert_eq!(
                modes_below(&m, f * (1.0 - 1e-9)),
                (n - 1) as f64,
                "mode {n}"
            );
        }
    }

    #[test]
    fn the_count_of_a_string_and_of_a_pure_beam_are_the_closed_forms() {
        // string (EI = 0): f_n = n/(2L) √(T/m); beam (T = 0): f_n = (nπ/L)² √(EI/m) / 2π
        let c = bench().conductor;
        let mut s = bench();
        s.conductor.flexural_rigidity_nm2 = 0.0;
        let f5 = 5.0 / (2.0 * c.length_m) * (c.tension_n / c.mass_per_length_kg_m).sqrt();
        assert_eq!(modes_below(&s, f5 * 1.000001), 5.0);
        let mut b = bench();
        b.conductor.tension_n = 0.0;
        let k = 9.0 * std::f64::consts::PI / c.length_m;
        let f9 = k * k * (c.flexural_rigidity_nm2 / c.mass_per_length_kg_m).sqrt()
            / (2.0 * std::f64::consts::PI);
        assert_eq!(modes_below(&b, f9 * 1.000001), 9.0);
        assert_eq!(modes_below(&b, f9 * 0.999999), 8.0);
    }

    #[test]
    fn a_small_job_passes_and_a_huge_one_names_the_estimate_and_the_way_out() {
        let m = bench();
        let small = modes(&m, Request::Lowest(12), Method::Auto).unwrap();
        assert!(small.check("--count", "ask for fewer").is_ok());
        assert!(small.unknowns > 100 && small.unknowns < 2000, "{small:?}");
        // on the cubic, whose 2000 modes need 10⁵ unknowns (the quintic's fewer pass)
        let mut cubic = m.clone();
        cubic.mesh.element = Some(crate::element::Kind::Cubic);
        let huge = modes(&cubic, Request::Lowest(2_000), Method::Auto).unwrap();
        let e = huge.check("--count", "ask for fewer modes").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let s = e.to_string();
        assert!(
            s.contains("2000 modes") && s.contains("ask for fewer modes"),
            "{s}"
        );
        let grid = small.repeated(1e9, "configurations");
        assert!(grid.check("STUDY", "a smaller grid").is_err());
        assert_eq!(grid.memory_bytes, small.memory_bytes);
    }
}
