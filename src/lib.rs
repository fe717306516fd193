//! # spanfe — vibration of tensioned conductors and the devices that ride on them
//!
//! A finite-element engine for the transverse vibration of an overhead-line conductor
//! between two supports, carrying point masses, suspended spring–mass–damper absorbers and
//! mobile damping robots.
//!
//! ## The model
//!
//! The conductor is an Euler–Bernoulli beam under tension T (N), with bending rigidity EI
//! (N m²) and mass m (kg/m), on a span of length L (m), pinned or clamped at each end:
//!
//! ```text
//! m ẅ + EI w'''' − T w'' = f(x, t)                          (conductor, 0 < x < L)
//! m_i ẅ(x_r)                                                 (in-span robot mass at x_r)
//! m_d ÿ + c (ẏ − ẇ(x_r)) + k (y − w(x_r)) = 0                (suspended absorber)
//! ```
//!
//! With EI > 0 the slope w' is continuous everywhere: a device bends the conductor through a
//! layer √(EI/T) wide, and a clamp holds w' = 0. A string (EI = 0) carries no moment, so its
//! slope jumps at a device by the device's force over T, and a clamp holds no slope on it
//! (it is a pin); the elements follow that jump with a slope on each side of the device's
//! node ([`fe::dofs::hinged`]).
//!
//! ## Layers
//!
//! Data flows one way, from a model file to a report:
//!
//! ```text
//! model ─▶ mesh ─▶ fe::discretise ─▶ System ─▶ modal | harmonic | transient ─▶ tables ─▶ cli
//!                   └─ [gravity]: statics (the sag), then the tangent about it
//! ```
//!
//! - [`model`]: the checked model file (every error names the key); no analysis imports.
//! - [`mesh`]: node positions, sized by the a-priori error model of the elements.
//! - [`fe`]: the only door from a model and a mesh to a [`fe::System`] (sparse K, M and C on
//!   one pattern, with the couplings of every device and force). [`fe::discretise()`] alone
//!   reads `[gravity]`: Hermite elements in (w, θ) for the taut span ([`element`]: by default
//!   the quintic, with two interior bubbles per element, where its error estimate is derived,
//!   else the cubic; `[mesh] element` chooses), or
//!   the static sag found by [`statics`] (elements with axial and transverse motion and exact
//!   stretch, [`frame`]) and the tangent about it. Below it, one numbering ([`fe::dofs`]), one
//!   pattern and block scatter ([`fe::scatter`]) and one coupling through the shape functions
//!   ([`fe::coupling`]) serve both.
//! - [`sparse`], [`banded`]: the shared pattern; a banded LDLᵀ that also counts eigenvalues
//!   by Sylvester's law of inertia.
//! - Analyses of a system: [`modal`] finds every mode in a band and proves none is missing;
//!   [`harmonic`] the steady state; [`transient`] the time response, with moving devices.
//! - What the commands make of them: [`modal_table`] (nodes, antinodes and loops, via
//!   [`shape`]), [`study`], [`tracking`], [`fit`], [`validation`], [`report`], [`plot`];
//!   [`analytic`] and [`exact`] hold the closed forms and exact solutions they are checked
//!   against; [`cli`] reads files and writes formats.
//! - [`budget`]: the size of every job estimated before it runs, and refused past the limits.
//! - [`progress`]: the progress bar of long jobs, drawn on stderr only when the command line
//!   switches it on (a terminal, no `--quiet`).
//! - [`error`]: bad input (exit code 2) or a failed solve that keeps its kind (exit code 1).
//!
//! With `[gravity]` the modes are the in-plane modes of the sagging span, with Irvine's
//! stiffening of the symmetric ones.
//!
//! [`aeolian`] runs the energy balance of Aeolian vibration on these modes: amplitude,
//! clamp strain and fatigue life per wind speed, bare, with Stockbridge dampers and with
//! the robot.
//!
//! ## Example: the lowest modes of a pinned span with a point mass
//!
//! ```
//! use spanfe::{model::Model, modal::{Request, Settings}, modal_table};
//! let model = Model::from_toml_str(r#"
//!     [conductor]
//!     length = 7.32
//!     mass_per_length = 0.3493
//!     tension = 872.0
//!     diameter = 0.0144
//!     youngs_modulus = 71e9
//!     [supports]
//!     left = "pinned"
//!     right = "pinned"
//!     [[attachments]]
//!     position = 3.66      # midspan: a node of every even mode
//!     mass = 0.383
//! "#, "example.toml").unwrap();
//! let table = modal_table::analyse(&model, Request::Lowest(4), &Settings::default()).unwrap();
//! let f: Vec<f64> = table.rows.iter().map(|r| r.frequency_hz).collect();
//! // mode 2 has a node under the mass: its frequency is the bare span's 7.2450 Hz
//! assert!((f[1] - 7.2450).abs() < 1e-3);
//! // mode 1 has its antinode there: the mass lowers it below the bare 3.4665 Hz
//! assert!(f[0] < 3.40);
//! assert_eq!(table.rows[1].nodes_m.len(), 1);
//! ```
//!
//! Units are SI throughout (m, kg, N, Pa, s, Hz); positions are metres from the left support.

#![warn(missing_docs)]
// Index loops mirror the matrix algebra they implement; iterator rewrites obscure it.
#![allow(clippy::needless_range_loop)]

pub mod aeolian;
pub mod analytic;
pub mod banded;
pub mod budget;
pub mod cli;
#[cfg(test)]
mod dense_test;
pub mod element;
pub mod error;
pub mod exact;
pub mod fe;
pub mod fit;
pub mod frame;
pub mod harmonic;
pub mod hash;
pub mod layup;
pub mod mesh;
pub mod modal;
pub mod modal_table;
pub mod model;
pub mod output;
pub mod plot;
pub mod progress;
pub mod report;
pub mod shape;
pub mod slurm;
pub mod sparse;
pub use fe::statics;
pub mod study;
pub mod tracking;
pub mod transient;
pub mod validation;
pub mod warnings;
