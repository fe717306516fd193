//! Time integration: the response of the span, from rest, to the model's forces
//! F(t) = A sin(2π f t), with devices that may move along it.
//!
//! ```text
//! M ü + C u̇ + K u = f(t)
//! ```
//!
//! is stepped with the Newmark family or the generalized-α method of Chung and Hulbert
//! (1993). With the equation enforced at the blended times t_{n+1−α},
//!
//! ```text
//! M a_{n+1−α_m} + C v_{n+1−α_f} + K u_{n+1−α_f} = f(t_{n+1−α_f}),   x_{n+1−α} = (1−α) x_{n+1} + α x_n
//! u_{n+1} = u_n + Δt v_n + Δt² ((½ − β) a_n + β a_{n+1})
//! v_{n+1} = v_n + Δt ((1 − γ) a_n + γ a_{n+1})
//! ```
//!
//! Newmark is α_m = α_f = 0 (default β = ¼, γ = ½, the average-acceleration rule: no
//! numerical damping, energy conserved exactly in free vibration, relative period error
//! ΔT/T ≈ (ωΔt)²/12). Generalized-α takes its four parameters from the spectral radius
//! ρ∞ ∈ [0, 1] at ωΔt → ∞: α_m = (2ρ∞ − 1)/(ρ∞ + 1), α_f = ρ∞/(ρ∞ + 1),
//! γ = ½ − α_m + α_f, β = ¼(1 − α_m + α_f)², so that it stays second-order accurate while
//! damping the mesh's unresolved high modes. Both are unconditionally stable (Newmark needs
//! 2β ≥ γ ≥ ½; other choices are rejected, since a mesh always has modes far above 1/Δt).
//!
//! Each step solves for u_{n+1} with the effective matrix
//! K* = (1−α_m)/(βΔt²) M + (1−α_f)γ/(βΔt) C + (1−α_f) K, factored **once** (banded LDLᵀ,
//! [`crate::banded`]) for the fixed part of the system. The hot loop allocates nothing: two
//! fused banded products form the right-hand side, one banded solve gives u_{n+1}, one
//! pass updates v, a and the energy sums.
//!
//! ## Damping in the time domain
//!
//! * **Absorber dashpots** ([`System::c_devices`](crate::fe::System::c_devices)) and **Rayleigh** α M_c + β K_c from the
//!   model enter C as they are: the same C as the harmonic solve's ([`crate::harmonic`]).
//! * **Modal ratio ζ.** The harmonic solve's C_ζ(ω) = ζ(K_c/ω + ωM_c) depends on the
//!   frequency, which has no meaning in the time domain. Here ζ becomes Rayleigh damping of
//!   the conductor, α_ζ M_c + β_ζ K_c, with the ratio ζ(ω) = α_ζ/(2ω) + β_ζ ω/2 exactly ζ at
//!   two frequencies f₁ ≤ f₂: α_ζ = 2ζω₁ω₂/(ω₁ + ω₂), β_ζ = 2ζ/(ω₁ + ω₂). By default f₁ and
//!   f₂ are the lowest and highest forcing frequencies; for one forcing frequency f they
//!   coincide and α_ζ = ζω, β_ζ = ζ/ω: ζ(ω) = ζ/2 (ω/ω_f + ω_f/ω) ≥ ζ, exact *and
//!   stationary* at the forcing frequency (+8 % at f/1.5 and 1.5 f, more beyond: the
//!   unresolved high modes are damped more, which helps). This C is exactly C_ζ(ω_f) of
//!   the harmonic solve, so the steady state at the forcing frequency is the same in both.
//!   [`Settings::zeta_fit_hz`] (CLI `--zeta-fit F1:F2`) sets the two frequencies instead,
//!   e.g. to bracket the forcing (ζ(ω) ≤ ζ between them: 0.92 ζ at the centre of a
//!   f/1.5 … 1.5 f bracket). The fit is stated in [`TimeDamping::describe`].
//! * **Loss factor η** (hysteretic, iηK_b) has no causal time-domain form; it becomes the
//!   viscous (η/ω_e) K_b, exact in steady state at ω_e = 2π√(f₁f₂) (the forcing
//!   frequency), and is stated as such.
//!
//! ## Moving devices
//!
//! An attachment with `motion` (see [`crate::model::Motion`]) is left out of the assembled
//! [`System`](crate::fe::System) and carried separately. Its coupling follows the Hermite
//! shape functions N(x(t)) of its element at its current position (never snapped to a node). It is treated
//! as quasi-stationary: the convective terms of a moving mass (2ẋ ẇ', ẋ² w'') are
//! neglected; relative to ẅ they are of order ẋ/c, c the wave speed (0.5 m/min against
//! ≈ 60 m/s on the bench: 3·10⁻⁴). Within a step the coupling is frozen at t_{n+1}.
//!
//! Its suspended mass y is condensed exactly out of each step: with
//! s = (1−α_f)(k + γc/(βΔt)) and d = (1−α_m)m_d/(βΔt²) + s, the step's y-equation gives
//! y_{n+1} = (r_y + s Nᵀu_{n+1})/d, and the device adds to the conductor's effective matrix
//! the rank-one term g N Nᵀ with g = (1−α_m)m_i/(βΔt²) + s m_d(1−α_m)/(βΔt² d) > 0. So the
//! moving part never widens the band, and two ways to solve with K* + Σ gᵢ NᵢNᵢᵀ are
//! offered ([`RobotUpdate`]):
//!
//! * **Woodbury** (default): keep the factor of the fixed K*; for each device keep
//!   zₐ = K*⁻¹ eₐ for the four DOFs a of its host element (recomputed only when it enters a
//!   new element), so K*⁻¹Nᵢ = Σ Nᵢₐ zₐ, and correct the fixed solve with a k×k capacitance
//!   system (k devices): 8n flops per device per step.
//! * **Refactor**: add gᵢNᵢNᵢᵀ into a copy of the fixed band and re-factor it every step,
//!   O(n b²), no allocation ([`BandLdl::refactor`](crate::banded::BandLdl::refactor)).
//!
//! Both are exact to round-off (tested against each other); Woodbury measured faster.
//!
//! The fixed solve of every step uses the factor regrouped in blocks of b rows
//! ([`BlockedLdl`](crate::banded::BlockedLdl)), whose substitutions wait on one short chain per
//! block rather than one per row; the right-hand side M P + C Q and the update of (u, v, a)
//! are single passes over the unknowns that the compiler vectorises.
//!
//! ## Energy
//!
//! With Δu = u_{n+1} − u_n, the input work and the dissipation are summed per step as
//! ΔW = Δuᵀ(f_n + f_{n+1})/2 and ΔD = Δuᵀ C (v_n + v_{n+1})/2 (dashpots of moving devices
//! alike), and the stored energy is E = ½vᵀMv + ½uᵀKu (strain energy in curvature form,
//! [`System::stiffness_energy`](crate::fe::System::stiffness_energy)). For the average-acceleration rule in a fixed configuration
//! W − D − (E − E₀) vanishes to round-off; otherwise the residual is the scheme's numerical
//! dissipation plus the work of the drive moving a device.
//!
//! ## Step and mesh
//!
//! The default Δt gives at least [`MIN_STEPS_PER_PERIOD`] steps per period of the design
//! frequency f_d = max(1.5 f_force,max, 150 Hz) — the upper end of the aeolian band (thesis
//! §1.1; the robot's accelerometer sampled 200–800 Hz), and above the forcing so that the
//! modes just over it are followed — rounded so that the lowest forcing period is a whole
//! number of steps (the RMS window then holds whole periods exactly). At 20 steps per
//! period the period error there is 0.8 %; at a 32 Hz forcing it is 4·10⁻⁴. A Δt giving
//! fewer than 20 steps per forcing period is warned about. The mesh ([`mesh_for`]) is
//! chosen for f_d with a frequency tolerance of a tenth of the time-stepping period error
//! at f_d (never tighter than needed, never looser than the model's own tolerance would
//! make it if that is looser): there is no point in a spatial error far below the temporal
//! one.
//!
//! ## Where things are
//!
//! | file | holds |
//! |---|---|
//! | `scheme.rs` | [`Scheme`] (Newmark, generalized-α), its [`Spectral`] analysis, the step constants |
//! | `damping.rs` | [`TimeDamping`]: ζ as Rayleigh damping fitted at two frequencies, η as viscous |
//! | `plan.rs` | [`Settings`], the time grid [`Plan`] and the mesh ([`mesh_for`]) fixed before a run |
//! | `problem.rs` | [`Transient`]: the fixed system from [`crate::fe`], K* factored once, loads, probes |
//! | `movers.rs` | moving devices: their couplings, the rank-one terms, the Woodbury correction ([`RobotUpdate`]) |
//! | `stepping.rs` | the time loop, [`Transient::run`] |
//! | `sweeps.rs` | the step's passes over all unknowns: M and C by diagonals, the right-hand side, the update |
//! | `records.rs` | what a run returns: [`Run`], histories, [`Energy`], the RMS [`Profile`] |
//!
//! ## Example: the robot crawling along the bench at 0.5 m/min
//!
//! ```
//! use spanfe::{model::Model, transient::{Settings, Transient}};
//! let model = Model::from_toml_str(r#"
//!     [conductor]
//!     length = 7.32
//!     mass_per_length = 0.3493
//!     tension = 872.0
//!     flexural_rigidity = 149.9
//!     [supports]
//!     left = "pinned"
//!     right = "pinned"
//!     [[attachments]]
//!     name = "robot"
//!     position = 1.3725
//!     mass = 0.404
//!     absorber = { mass = 0.281, stiffness = 1000.0, damping = 0.1 }
//!     motion = { speed = 0.00833, to = 2.5 }   # m/s, towards 2.5 m
//!     [damping]
//!     modal_ratio = 0.001
//!     [[forces]]
//!     position = 3.66
//!     amplitude = 1.0
//!     frequency = 32.0
//! "#, "example.toml").unwrap();
//! let mut settings = Settings::new(1.0); // 1 s from rest
//! settings.probes_m = vec![3.66];
//! let job = Transient::new(&model, &settings).unwrap();
//! assert_eq!(job.plan().steps_per_period(32.0).round(), 94.0); // 20 per period at 150 Hz
//! let run = job.run().unwrap();
//! let robot = &run.devices[0];
//! assert!((robot.position_m.last().unwrap() - (1.3725 + 0.00833)).abs() < 1e-12);
//! // the forces' work is dissipated or stored, up to the drive's work on the moving robot
//! let e = &run.energy;
//! let k = e.input_work_j.len() - 1;
//! assert!(e.residual_j()[k].abs() < 1e-2 * e.input_work_j[k]);
//! ```

mod damping;
mod movers;
mod plan;
mod problem;
mod records;
mod scheme;
mod stepping;
mod sweeps;
#[cfg(test)]
mod tests;

pub use damping::TimeDamping;
pub use movers::RobotUpdate;
pub use plan::{default_dt_s, design_frequency_hz, fixed_part, mesh_for, plan, Plan, Settings};
pub use problem::Transient;
pub use records::{DeviceHistory, Energy, ProbeHistory, Profile, Run};
pub use scheme::{Parameters, Scheme, Spectral};

/// Fewest steps per period of the design frequency in the default Δt, and the resolution
/// of the forcing below which a warning is given.
pub const MIN_STEPS_PER_PERIOD: usize = 20;
/// Upper end of the aeolian vibration band (Hz), thesis §1.1: the lowest design frequency.
pub const AEOLIAN_UPPER_HZ: f64 = 150.0;
/// The design frequency is at least this multiple of the highest forcing frequency.
pub const DESIGN_FORCE_FACTOR: f64 = 1.5;
/// Ratio of the mesh's frequency tolerance to the time-stepping period error at the design
/// frequency.
pub const MESH_TO_TIME_ERROR: f64 = 0.1;
/// Forcing periods in the RMS window when none is asked for.
pub const DEFAULT_RMS_PERIODS: usize = 10;
/// Stations of the RMS profile when none are asked for (every 1 % of the span).
pub const DEFAULT_STATIONS: usize = 101;
/// Most samples stored per time history when no stride is asked for.
pub const MAX_SAMPLES: usize = 10_000;
/// Most time steps one run may take.
pub const MAX_STEPS: usize = 200_000_000;
/// Default spectral radius ρ∞ of the generalized-α method.
pub const DEFAULT_RHO_INF: f64 = 0.9;
