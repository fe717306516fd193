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
//! * **Absorber dashpots** ([`System::c_devices`]) and **Rayleigh** α M_c + β K_c from the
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
//! [`System`] and carried separately. Its coupling follows the Hermite shape functions
//! N(x(t)) of its element at its current position (never snapped to a node). It is treated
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
//!   O(n b²), no allocation ([`BandLdl::refactor`]).
//!
//! Both are exact to round-off (tested against each other); Woodbury measured faster.
//!
//! ## Energy
//!
//! With Δu = u_{n+1} − u_n, the input work and the dissipation are summed per step as
//! ΔW = Δuᵀ(f_n + f_{n+1})/2 and ΔD = Δuᵀ C (v_n + v_{n+1})/2 (dashpots of moving devices
//! alike), and the stored energy is E = ½vᵀMv + ½uᵀKu (strain energy in curvature form,
//! [`System::stiffness_energy`]). For the average-acceleration rule in a fixed configuration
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

use crate::banded::{BandLdl, BandMatrix, Scalar, C64};
use crate::error::{Error, InputError, SolveError};
use crate::fe::{self, PointCoupling, System};
use crate::harmonic::ConductorDamping;
use crate::mesh::{self, Mesh, MeshChoice};
use crate::model::{Absorber, Model, Motion};
use crate::sparse::SymCsc;
use std::f64::consts::PI;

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

/// A time-stepping scheme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scheme {
    /// The Newmark family (α_m = α_f = 0).
    Newmark {
        /// β (dimensionless); ¼ for average acceleration.
        beta: f64,
        /// γ (dimensionless); ½ for no numerical damping.
        gamma: f64,
    },
    /// Chung–Hulbert generalized-α.
    GeneralizedAlpha {
        /// Spectral radius at ωΔt → ∞, in [0, 1] (1: no numerical damping).
        rho_inf: f64,
    },
}

impl Default for Scheme {
    fn default() -> Self {
        Self::AVERAGE_ACCELERATION
    }
}

/// The four parameters of the generalized-α family (Newmark: α_m = α_f = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameters {
    /// Blending α_m of the inertia term.
    pub alpha_m: f64,
    /// Blending α_f of the damping, stiffness and force terms.
    pub alpha_f: f64,
    /// Newmark β.
    pub beta: f64,
    /// Newmark γ.
    pub gamma: f64,
}

/// How one scheme treats an undamped oscillator ü + ω²u = 0 at a given ωΔt: the
/// eigenvalues of its amplification matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectral {
    /// Largest eigenvalue modulus (1: no numerical damping; < 1: damped).
    pub spectral_radius: f64,
    /// Numerical over exact period, T̄/T, when the principal eigenvalues are complex.
    pub period_ratio: Option<f64>,
    /// Numerical (algorithmic) damping ratio ξ̄, when the principal eigenvalues are complex.
    pub damping_ratio: Option<f64>,
}

impl Scheme {
    /// Newmark's average-acceleration (trapezoidal) rule, β = ¼, γ = ½.
    pub const AVERAGE_ACCELERATION: Scheme = Scheme::Newmark {
        beta: 0.25,
        gamma: 0.5,
    };

    /// Generalized-α with spectral radius `rho_inf` at ωΔt → ∞.
    pub fn generalized_alpha(rho_inf: f64) -> Scheme {
        Scheme::GeneralizedAlpha { rho_inf }
    }

    /// α_m, α_f, β, γ.
    pub fn parameters(&self) -> Parameters {
        match *self {
            Scheme::Newmark { beta, gamma } => Parameters {
                alpha_m: 0.0,
                alpha_f: 0.0,
                beta,
                gamma,
            },
            Scheme::GeneralizedAlpha { rho_inf: r } => {
                let alpha_m = (2.0 * r - 1.0) / (r + 1.0);
                let alpha_f = r / (r + 1.0);
                let gamma = 0.5 - alpha_m + alpha_f;
                Parameters {
                    alpha_m,
                    alpha_f,
                    beta: 0.25 * (1.0 - alpha_m + alpha_f).powi(2),
                    gamma,
                }
            }
        }
    }

    /// `newmark` or `generalized-alpha`.
    pub fn name(&self) -> &'static str {
        match self {
            Scheme::Newmark { .. } => "newmark",
            Scheme::GeneralizedAlpha { .. } => "generalized-alpha",
        }
    }

    /// Why the scheme is not usable, if it is not: the parameters must be finite and the
    /// scheme unconditionally stable (Newmark 2β ≥ γ ≥ ½; 0 ≤ ρ∞ ≤ 1).
    pub fn check(&self) -> Result<(), String> {
        match *self {
            Scheme::Newmark { beta, gamma } => {
                if !(beta.is_finite() && gamma.is_finite()) {
                    return Err("β and γ must be finite numbers".into());
                }
                if gamma < 0.5 {
                    return Err(format!(
                        "γ = {gamma} < ½ amplifies every mode; use γ ≥ ½ (½: no numerical damping)"
                    ));
                }
                if 2.0 * beta < gamma {
                    return Err(format!(
                        "β = {beta} with γ = {gamma} is only conditionally stable (needs 2β ≥ γ); \
                         a finite-element mesh has modes far above 1/Δt, so it would diverge"
                    ));
                }
                Ok(())
            }
            Scheme::GeneralizedAlpha { rho_inf } => {
                if (0.0..=1.0).contains(&rho_inf) {
                    Ok(())
                } else {
                    Err(format!("ρ∞ must be in [0, 1] (got {rho_inf})"))
                }
            }
        }
    }

    /// The scheme's eigenvalues for ü + ω²u = 0 at `omega_dt` = ωΔt: spectral radius,
    /// period ratio and numerical damping ratio.
    pub fn spectral(&self, omega_dt: f64) -> Spectral {
        let c = Coefficients::new(self.parameters(), 1.0);
        let k = omega_dt * omega_dt;
        // one step of the scheme from each unit state (u, v, a): the amplification matrix
        let step = |u: f64, v: f64, a: f64| -> [f64; 3] {
            let keff = c.mass + c.stiffness * k;
            let rhs = c.p0 * u + c.p2 * v + c.p3 * a - c.alpha_f * k * u;
            let u1 = rhs / keff;
            let d = u1 - u;
            [
                u1,
                c.c1 * d + c.c4 * v + c.c5 * a,
                c.c0 * d - c.c2 * v - c.c3 * a,
            ]
        };
        let cols = [
            step(1.0, 0.0, 0.0),
            step(0.0, 1.0, 0.0),
            step(0.0, 0.0, 1.0),
        ];
        let m = |i: usize, j: usize| cols[j][i];
        let tr = m(0, 0) + m(1, 1) + m(2, 2);
        let minors = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0) + m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0)
            + m(1, 1) * m(2, 2)
            - m(1, 2) * m(2, 1);
        let det = m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1))
            - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0))
            + m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
        // λ³ − tr λ² + minors λ − det: one real root by bisection, then the quadratic
        let p = |x: f64| ((x - tr) * x + minors) * x - det;
        let bound = 1.0 + tr.abs().max(minors.abs()).max(det.abs());
        let (mut lo, mut hi) = (-bound, bound);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if p(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let r = 0.5 * (lo + hi);
        // λ² + bq λ + cq = (λ³ − tr λ² + minors λ − det)/(λ − r)
        let bq = r - tr;
        let cq = minors + r * bq;
        let disc = bq * bq - 4.0 * cq;
        if disc < 0.0 {
            let re = -0.5 * bq;
            let im = 0.5 * (-disc).sqrt();
            let modulus = re.hypot(im);
            let arg = im.atan2(re);
            let ln = modulus.ln();
            let big = (ln * ln + arg * arg).sqrt();
            // |λ| = 1 to round-off is no damping (average acceleration)
            let xi = if ln.abs() < 1e-13 { 0.0 } else { -ln / big };
            Spectral {
                spectral_radius: modulus.max(r.abs()),
                period_ratio: Some(omega_dt / arg),
                damping_ratio: Some(xi),
            }
        } else {
            let s = disc.sqrt();
            let radius = (0.5 * (-bq + s))
                .abs()
                .max((0.5 * (-bq - s)).abs())
                .max(r.abs());
            Spectral {
                spectral_radius: radius,
                period_ratio: None,
                damping_ratio: None,
            }
        }
    }
}

/// The integration constants of one scheme at one Δt.
#[derive(Debug, Clone, Copy)]
struct Coefficients {
    alpha_f: f64,
    c0: f64,
    c1: f64,
    c2: f64,
    c3: f64,
    c4: f64,
    c5: f64,
    /// K* = mass·M + damping·C + stiffness·K
    mass: f64,
    damping: f64,
    stiffness: f64,
    /// P = p0 u + p2 v + p3 a multiplies M on the right-hand side
    p0: f64,
    p2: f64,
    p3: f64,
    /// Q = q1 u + q4 v + q5 a multiplies C
    q1: f64,
    q4: f64,
    q5: f64,
}

impl Coefficients {
    fn new(p: Parameters, dt: f64) -> Self {
        let Parameters {
            alpha_m: am,
            alpha_f: af,
            beta,
            gamma,
        } = p;
        let c0 = 1.0 / (beta * dt * dt);
        let c1 = gamma / (beta * dt);
        let c2 = 1.0 / (beta * dt);
        let c3 = 0.5 / beta - 1.0;
        let c4 = 1.0 - gamma / beta;
        let c5 = dt * (1.0 - 0.5 * gamma / beta);
        Self {
            alpha_f: af,
            c0,
            c1,
            c2,
            c3,
            c4,
            c5,
            mass: (1.0 - am) * c0,
            damping: (1.0 - af) * c1,
            stiffness: 1.0 - af,
            p0: (1.0 - am) * c0,
            p2: (1.0 - am) * c2,
            p3: (1.0 - am) * c3 - am,
            q1: (1.0 - af) * c1,
            q4: -(1.0 - af) * c4 - af,
            q5: -(1.0 - af) * c5,
        }
    }

    /// The right-hand-side term of an inertia m on a coordinate (x, ẋ, ẍ) at step start.
    fn inertia(&self, m: f64, x: f64, xd: f64, xdd: f64) -> f64 {
        m * (self.p0 * x + self.p2 * xd + self.p3 * xdd)
    }

    /// The right-hand-side term of a dashpot c and spring k on a relative coordinate.
    fn link(&self, c: f64, k: f64, x: f64, xd: f64, xdd: f64) -> f64 {
        c * (self.q1 * x + self.q4 * xd + self.q5 * xdd) - self.alpha_f * k * x
    }

    /// (u_{n+1} − u_n) → (v_{n+1}, a_{n+1}).
    #[inline]
    fn advance(&self, d: f64, v: f64, a: f64) -> (f64, f64) {
        (
            self.c1 * d + self.c4 * v + self.c5 * a,
            self.c0 * d - self.c2 * v - self.c3 * a,
        )
    }
}

/// How the effective matrix follows a moving device (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RobotUpdate {
    /// Rank-k Woodbury correction of the fixed factor.
    #[default]
    Woodbury,
    /// Re-factor the band every step.
    Refactor,
}

/// The conductor's damping as the time integration applies it (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeDamping {
    /// The model's `[damping]`, as read.
    pub conductor: ConductorDamping,
    /// The two frequencies the modal ratio is made exact at (Hz), when ζ > 0.
    pub fit_hz: Option<(f64, f64)>,
    /// Total Rayleigh mass coefficient on M_c (1/s): the model's α plus the ζ fit's.
    pub alpha_per_s: f64,
    /// Total Rayleigh stiffness coefficient on K_c (s): the model's β plus the ζ fit's.
    pub beta_s: f64,
    /// Frequency at which the loss factor's viscous equivalent η/ω_e is exact (Hz), when η > 0.
    pub loss_frequency_hz: Option<f64>,
    /// Coefficient η/ω_e on the bending stiffness K_b (s).
    pub loss_coefficient_s: f64,
}

impl TimeDamping {
    /// The damping of `model` for a run whose ζ fit frequencies are `fit_hz` (Hz); by
    /// default the lowest and highest forcing frequencies.
    ///
    /// # Errors
    /// An [`InputError`] when the model has a modal ratio or loss factor but no forces and
    /// no `fit_hz`, or when `fit_hz` is not 0 < f₁ ≤ f₂.
    pub fn resolve(model: &Model, fit_hz: Option<(f64, f64)>) -> Result<Self, InputError> {
        let d = ConductorDamping::from_model(model);
        let fit = match fit_hz {
            Some((a, b)) => {
                if !(a.is_finite() && b.is_finite() && a > 0.0 && b >= a) {
                    return Err(InputError::new(
                        "command line",
                        "--zeta-fit",
                        format!("expected 0 < F1 ≤ F2 in Hz (got {a}:{b})"),
                    ));
                }
                Some((a, b))
            }
            None => {
                let lo = model
                    .forces
                    .iter()
                    .map(|f| f.frequency_hz)
                    .fold(f64::INFINITY, f64::min);
                let hi = model
                    .forces
                    .iter()
                    .map(|f| f.frequency_hz)
                    .fold(0.0, f64::max);
                (hi > 0.0).then_some((lo, hi))
            }
        };
        let needs_fit = d.modal_ratio > 0.0 || d.loss_factor > 0.0;
        let fit = match (needs_fit, fit) {
            (true, None) => {
                return Err(InputError::new(
                    &model.source,
                    "damping.modal_ratio",
                    "a transient needs frequencies to fit the modal ratio (or loss factor) at: add [[forces]] or give --zeta-fit F1:F2",
                ))
            }
            (true, f) => f,
            (false, _) => None,
        };
        let (mut alpha, mut beta) = (d.rayleigh_alpha_per_s, d.rayleigh_beta_s);
        let mut loss_frequency_hz = None;
        let mut loss_coefficient_s = 0.0;
        if let Some((f1, f2)) = fit {
            let (w1, w2) = (2.0 * PI * f1, 2.0 * PI * f2);
            alpha += 2.0 * d.modal_ratio * w1 * w2 / (w1 + w2);
            beta += 2.0 * d.modal_ratio / (w1 + w2);
            if d.loss_factor > 0.0 {
                let fe = (f1 * f2).sqrt();
                loss_frequency_hz = Some(fe);
                loss_coefficient_s = d.loss_factor / (2.0 * PI * fe);
            }
        }
        Ok(Self {
            fit_hz: (d.modal_ratio > 0.0).then_some(fit).flatten(),
            conductor: d,
            alpha_per_s: alpha,
            beta_s: beta,
            loss_frequency_hz,
            loss_coefficient_s,
        })
    }

    /// Viscous ratio of a bare-conductor mode at `f_hz` (Hz) from the Rayleigh terms,
    /// α/(2ω) + βω/2 (the loss factor's bending-only part is left out).
    pub fn ratio_at(&self, f_hz: f64) -> f64 {
        let w = 2.0 * PI * f_hz;
        self.alpha_per_s / (2.0 * w) + 0.5 * self.beta_s * w
    }

    /// Decay rate of a bare-conductor mode at `f_hz` (1/s): ζ(ω)·ω = (α + βω²)/2.
    pub fn decay_rate_per_s(&self, f_hz: f64) -> f64 {
        self.ratio_at(f_hz) * 2.0 * PI * f_hz
    }

    /// One line saying what damps the conductor in the time domain.
    pub fn describe(&self) -> String {
        let d = &self.conductor;
        if !d.given || d.is_zero() {
            return "the conductor is undamped (no [damping] or all zero); only absorber dashpots dissipate".into();
        }
        let mut parts = Vec::new();
        if let Some((f1, f2)) = self.fit_hz {
            let at = if f1 == f2 {
                format!("exact and stationary at {f1} Hz")
            } else {
                format!("exact at {f1} and {f2} Hz")
            };
            parts.push(format!(
                "modal ratio ζ = {} as Rayleigh damping of the conductor, {at}",
                d.modal_ratio
            ));
        }
        if d.rayleigh_alpha_per_s > 0.0 || d.rayleigh_beta_s > 0.0 {
            parts.push(format!(
                "model Rayleigh {}·M_c + {}·K_c",
                d.rayleigh_alpha_per_s, d.rayleigh_beta_s
            ));
        }
        if let Some(fe) = self.loss_frequency_hz {
            parts.push(format!(
                "loss factor η = {} as viscous (η/ω_e)·K_b, exact at {fe:.6} Hz",
                d.loss_factor
            ));
        }
        format!(
            "{}: C_c = {:.6e}·M_c + {:.6e}·K_c{}; plus absorber dashpots",
            parts.join("; "),
            self.alpha_per_s,
            self.beta_s,
            if self.loss_coefficient_s > 0.0 {
                format!(" + {:.6e}·K_b", self.loss_coefficient_s)
            } else {
                String::new()
            }
        )
    }
}

/// What to run and what to record.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The time-stepping scheme (default: average acceleration).
    pub scheme: Scheme,
    /// Length of the run (s).
    pub duration_s: f64,
    /// Time step (s); `None` for the default (see the module docs).
    pub dt_s: Option<f64>,
    /// Positions (m) whose displacement, velocity and acceleration are recorded.
    pub probes_m: Vec<f64>,
    /// Stations of the RMS profile, evenly spaced, both supports included (≥ 2).
    pub stations: usize,
    /// Forcing periods (of the lowest forcing frequency) at the end of the run over which
    /// RMS values and the fundamental are taken.
    pub rms_periods: usize,
    /// Store every `every`-th step; `None` keeps at most [`MAX_SAMPLES`] samples.
    pub every: Option<usize>,
    /// Frequencies (Hz) the modal ratio is made exact at; `None` for the forcing range.
    pub zeta_fit_hz: Option<(f64, f64)>,
    /// How moving devices update the effective matrix.
    pub robot_update: RobotUpdate,
}

impl Settings {
    /// Defaults for a run of `duration_s` seconds.
    pub fn new(duration_s: f64) -> Self {
        Self {
            scheme: Scheme::default(),
            duration_s,
            dt_s: None,
            probes_m: Vec::new(),
            stations: DEFAULT_STATIONS,
            rms_periods: DEFAULT_RMS_PERIODS,
            every: None,
            zeta_fit_hz: None,
            robot_update: RobotUpdate::default(),
        }
    }
}

/// The time grid of a run, fixed before meshing.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Time step (s).
    pub dt_s: f64,
    /// Number of steps.
    pub steps: usize,
    /// Highest frequency the step and mesh are designed for (Hz).
    pub design_frequency_hz: f64,
    /// Stride of the stored samples (steps).
    pub every: usize,
    /// Frequency whose periods the RMS window counts (Hz): the lowest forcing frequency.
    pub rms_frequency_hz: f64,
    /// Steps in the RMS window (the last ones of the run).
    pub window_steps: usize,
    /// Things the user should know about the grid.
    pub warnings: Vec<String>,
}

impl Plan {
    /// Steps per period of `f_hz` (Hz).
    pub fn steps_per_period(&self, f_hz: f64) -> f64 {
        1.0 / (f_hz * self.dt_s)
    }
}

fn cli_error(key: &str, reason: impl Into<String>) -> InputError {
    InputError::new("command line", key, reason)
}

/// The design frequency of a transient of `model` (Hz): max(1.5 f_force,max, 150 Hz).
pub fn design_frequency_hz(model: &Model) -> f64 {
    model
        .forces
        .iter()
        .map(|f| DESIGN_FORCE_FACTOR * f.frequency_hz)
        .fold(AEOLIAN_UPPER_HZ, f64::max)
}

/// The default time step (s): at least [`MIN_STEPS_PER_PERIOD`] steps per period of the
/// design frequency, and a whole number of steps per period of the lowest forcing frequency.
pub fn default_dt_s(model: &Model) -> f64 {
    let fd = design_frequency_hz(model);
    match model.forces.iter().map(|f| f.frequency_hz).reduce(f64::min) {
        Some(f) => {
            let k = (MIN_STEPS_PER_PERIOD as f64 * fd / f - 1e-9).ceil();
            1.0 / (f * k)
        }
        None => 1.0 / (MIN_STEPS_PER_PERIOD as f64 * fd),
    }
}

/// Checks `settings` against `model` and fixes the time grid.
///
/// # Errors
/// An [`InputError`] (on the command-line option concerned, or the model's `forces`) for a
/// model without forces, a bad scheme, duration, step, stride, window or probe.
pub fn plan(model: &Model, settings: &Settings) -> Result<Plan, InputError> {
    if model.forces.is_empty() {
        return Err(InputError::new(
            &model.source,
            "forces",
            "missing: a transient needs at least one [[forces]] entry (position, amplitude, frequency)",
        ));
    }
    settings
        .scheme
        .check()
        .map_err(|r| cli_error("--scheme", r))?;
    let duration = settings.duration_s;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(cli_error(
            "--duration",
            format!("expected a duration > 0 in s (got {duration})"),
        ));
    }
    let dt = match settings.dt_s {
        Some(dt) if dt.is_finite() && dt > 0.0 && dt <= duration => dt,
        Some(dt) => {
            return Err(cli_error(
                "--dt",
                format!("expected a step 0 < DT ≤ the duration {duration} s (got {dt})"),
            ))
        }
        None => default_dt_s(model),
    };
    let steps_f = (duration / dt * (1.0 + 1e-12)).floor();
    if steps_f > MAX_STEPS as f64 {
        return Err(cli_error(
            "--dt",
            format!("{steps_f} steps exceed the limit of {MAX_STEPS}: use a larger step or a shorter run"),
        ));
    }
    let steps = (steps_f as usize).max(1);
    let length = model.conductor.length_m;
    for &x in &settings.probes_m {
        if !(x.is_finite() && (0.0..=length).contains(&x)) {
            return Err(cli_error(
                "--probe",
                format!("expected a position in m within the span, 0 ≤ X ≤ {length} (got {x})"),
            ));
        }
    }
    if settings.stations < 2 {
        return Err(cli_error(
            "--stations",
            format!("expected at least 2 stations (got {})", settings.stations),
        ));
    }
    let every = match settings.every {
        Some(0) => return Err(cli_error("--every", "expected a positive integer")),
        Some(k) => k,
        None => steps.div_ceil(MAX_SAMPLES).max(1),
    };
    let f_low = model
        .forces
        .iter()
        .map(|f| f.frequency_hz)
        .fold(f64::INFINITY, f64::min);
    let f_high = model
        .forces
        .iter()
        .map(|f| f.frequency_hz)
        .fold(0.0, f64::max);
    let mut warnings = Vec::new();
    let per_high = 1.0 / (f_high * dt);
    if per_high < MIN_STEPS_PER_PERIOD as f64 {
        let e = settings
            .scheme
            .spectral(2.0 * PI * f_high * dt)
            .period_ratio
            .map_or("undefined".to_string(), |r| format!("{:.2e}", r - 1.0));
        warnings.push(format!(
            "dt = {dt} s under-resolves the {f_high} Hz forcing: {per_high:.1} steps per period (< {MIN_STEPS_PER_PERIOD}); \
             relative period error there {e}; use dt ≤ {:.3e} s",
            1.0 / (MIN_STEPS_PER_PERIOD as f64 * f_high)
        ));
    }
    let periods = settings.rms_periods;
    if periods == 0 {
        return Err(cli_error("--rms-periods", "expected a positive integer"));
    }
    let window_s = periods as f64 / f_low;
    if window_s > duration * (1.0 + 1e-9) {
        return Err(cli_error(
            "--rms-periods",
            format!(
                "{periods} periods of {f_low} Hz ({window_s:.6} s) exceed the duration {duration} s"
            ),
        ));
    }
    let window_exact = window_s / dt;
    let window_steps = (window_exact.round() as usize).clamp(1, steps);
    if (window_exact - window_exact.round()).abs() > 1e-6 * window_exact {
        warnings.push(format!(
            "the RMS window of {periods} periods of {f_low} Hz is not a whole number of steps of {dt} s \
             ({window_exact:.3}); it is rounded to {window_steps} steps, which biases RMS values by up to ~1/{window_steps}"
        ));
    }
    Ok(Plan {
        dt_s: dt,
        steps,
        design_frequency_hz: design_frequency_hz(model),
        every,
        rms_frequency_hz: f_low,
        window_steps,
        warnings,
    })
}

/// `model` without its moving attachments: the part assembled into the fixed [`System`].
pub fn fixed_part(model: &Model) -> Model {
    let mut m = model.clone();
    m.attachments.retain(|a| a.motion.is_none());
    m
}

/// The mesh of a transient of `model` on the time grid `plan`: [`mesh::choose`] at the
/// design frequency with a relative frequency tolerance of [`MESH_TO_TIME_ERROR`] times the
/// average-acceleration period error (2π f_d Δt)²/12 there, or the model's tolerance if
/// that is looser. Moving devices put no nodes; `[mesh] elements` overrides.
pub fn mesh_for(model: &Model, plan: &Plan) -> MeshChoice {
    let mut fixed = fixed_part(model);
    let wdt = 2.0 * PI * plan.design_frequency_hz * plan.dt_s;
    let time_error = wdt * wdt / 12.0;
    fixed.mesh.tolerance = model
        .mesh
        .tolerance
        .max(MESH_TO_TIME_ERROR * time_error)
        .min(0.01);
    mesh::choose(&fixed, plan.design_frequency_hz)
}

/// A moving attachment's fixed data.
#[derive(Debug, Clone)]
struct Mover {
    index: usize,
    rest_m: f64,
    mass_kg: f64,
    absorber: Option<Absorber>,
    motion: Motion,
}

/// A fixed absorber of the assembled system.
#[derive(Debug, Clone)]
struct FixedAbsorber {
    index: usize,
    dof: usize,
    coupling: PointCoupling,
}

/// A harmonic point force.
#[derive(Debug, Clone)]
struct Load {
    coupling: PointCoupling,
    amplitude_n: f64,
    omega: f64,
}

impl Load {
    fn at(&self, t: f64) -> f64 {
        self.amplitude_n * (self.omega * t).sin()
    }
}

/// A transient problem: the fixed system, its effective matrix factored once, the loads,
/// the moving devices and what to record. Run it with [`Transient::run`].
#[derive(Debug, Clone)]
pub struct Transient {
    name: String,
    sys: System,
    plan: Plan,
    scheme: Scheme,
    coef: Coefficients,
    damping: TimeDamping,
    m: BandMatrix<f64>,
    c: BandMatrix<f64>,
    k: BandMatrix<f64>,
    c_total: SymCsc,
    k_eff: BandMatrix<f64>,
    ldl: BandLdl<f64>,
    loads: Vec<Load>,
    movers: Vec<Mover>,
    absorbers: Vec<FixedAbsorber>,
    fixed_index: Vec<usize>,
    names: Vec<String>,
    probes: Vec<PointCoupling>,
    stations: Vec<PointCoupling>,
    robot_update: RobotUpdate,
    mesh_tolerance: Option<f64>,
    mass_per_length_kg_m: f64,
    warnings: Vec<String>,
}

/// The time history at one probe.
#[derive(Debug, Clone, PartialEq)]
pub struct ProbeHistory {
    /// Position (m).
    pub position_m: f64,
    /// Displacement w (m) at each sample.
    pub displacement_m: Vec<f64>,
    /// Velocity ẇ (m/s) at each sample.
    pub velocity_m_s: Vec<f64>,
    /// Acceleration ẅ (m/s²) at each sample.
    pub acceleration_m_s2: Vec<f64>,
    /// RMS displacement over the window (m).
    pub rms_m: f64,
    /// Complex amplitude of the fundamental over the window (m): w ≈ |W| sin(ωt + arg W).
    pub fundamental_m: C64,
}

/// The time history of one attachment.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceHistory {
    /// Attachment label.
    pub name: String,
    /// True for a device with a motion.
    pub moving: bool,
    /// Position (m) at each sample.
    pub position_m: Vec<f64>,
    /// Conductor displacement under the device (m) at each sample.
    pub conductor_m: Vec<f64>,
    /// Absorber stroke y − w (m) at each sample, for a device with an absorber.
    pub stroke_m: Option<Vec<f64>>,
    /// RMS stroke over the window (m).
    pub rms_stroke_m: Option<f64>,
    /// Largest |stroke| over the window (m).
    pub peak_stroke_m: Option<f64>,
}

/// Energy bookkeeping at each sample (J), from the start of the run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Energy {
    /// Kinetic energy ½vᵀMv (J).
    pub kinetic_j: Vec<f64>,
    /// Strain energy ½uᵀKu, absorber springs included (J).
    pub strain_j: Vec<f64>,
    /// Work of the forces so far, ∫ F·v dt (J).
    pub input_work_j: Vec<f64>,
    /// Energy dissipated so far, ∫ u̇ᵀC u̇ dt (J).
    pub dissipated_j: Vec<f64>,
}

impl Energy {
    /// Input work − dissipation − change of stored energy at each sample (J): zero for an
    /// energy-conserving scheme; numerical dissipation and the drive's work otherwise.
    pub fn residual_j(&self) -> Vec<f64> {
        let e0 = self.kinetic_j.first().copied().unwrap_or(0.0)
            + self.strain_j.first().copied().unwrap_or(0.0);
        (0..self.kinetic_j.len())
            .map(|i| {
                self.input_work_j[i]
                    - self.dissipated_j[i]
                    - (self.kinetic_j[i] + self.strain_j[i] - e0)
            })
            .collect()
    }
}

/// The steady-state profile along the span over the window.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Stations (m).
    pub x_m: Vec<f64>,
    /// RMS displacement at each station (m).
    pub rms_m: Vec<f64>,
    /// Complex amplitude of the fundamental at each station (m), as in the harmonic solve.
    pub fundamental_m: Vec<C64>,
    /// Frequency of the fundamental (Hz).
    pub frequency_hz: f64,
    /// Start and end of the window (s).
    pub window_s: (f64, f64),
}

/// The result of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Time step (s).
    pub dt_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// Sample times (s).
    pub time_s: Vec<f64>,
    /// Each probe.
    pub probes: Vec<ProbeHistory>,
    /// Each attachment, in model order.
    pub devices: Vec<DeviceHistory>,
    /// Energy bookkeeping.
    pub energy: Energy,
    /// The RMS profile.
    pub profile: Profile,
    /// Displacements at the end (m, rad), fixed-system unknowns.
    pub u: Vec<f64>,
    /// Velocities at the end.
    pub v: Vec<f64>,
    /// Accelerations at the end.
    pub a: Vec<f64>,
    /// Number of times a moving device entered a new element.
    pub element_changes: usize,
}

/// The per-run state of a moving device.
#[derive(Debug, Clone)]
struct MoverState {
    pc: PointCoupling,
    y: f64,
    yd: f64,
    ydd: f64,
    /// K*⁻¹ e_d for the host element's DOFs (Woodbury only)
    z: [Vec<f64>; 4],
    zdofs: [Option<usize>; 4],
    g: f64,
    s: f64,
    d: f64,
    ry: f64,
}

impl Transient {
    /// The transient of `model` under `settings`, on the automatic mesh ([`mesh_for`]).
    ///
    /// # Errors
    /// As [`plan`] (input errors), and for ζ without frequencies to fit it at; with
    /// `[gravity]`, a static solve that fails is a [`SolveError`] inside the [`Error`].
    pub fn new(model: &Model, settings: &Settings) -> Result<Self, Error> {
        let p = plan(model, settings)?;
        let choice = mesh_for(model, &p);
        choice.require_resolved(model)?;
        let tol = choice.tolerance;
        let mut t = Self::build(model, settings, p, choice.mesh)?;
        if !choice.fixed_by_model {
            t.mesh_tolerance = Some(tol);
        }
        Ok(t)
    }

    /// The transient of `model` under `settings` on a given `mesh` of the span.
    ///
    /// # Errors
    /// As [`Transient::new`].
    pub fn with_mesh(model: &Model, settings: &Settings, mesh: Mesh) -> Result<Self, Error> {
        let p = plan(model, settings)?;
        Self::build(model, settings, p, mesh)
    }

    fn build(model: &Model, settings: &Settings, plan: Plan, mesh: Mesh) -> Result<Self, Error> {
        let damping = TimeDamping::resolve(model, settings.zeta_fit_hz)?;
        let fixed = fixed_part(model);
        let mut warnings = plan.warnings.clone();
        // with [gravity], the linear dynamics about the sagged static state of the fixed
        // devices (a moving device's weight is not in that state)
        if model.gravity.is_some() && fixed.attachments.len() != model.attachments.len() {
            warnings.push(
                "[gravity]: the static sag includes the fixed devices only, not the moving ones"
                    .into(),
            );
        }
        let sys = fe::discretise(&fixed, mesh)?;
        let coef = Coefficients::new(settings.scheme.parameters(), plan.dt_s);
        let mut c_total = sys
            .c_devices
            .combine(1.0, &sys.m_conductor, damping.alpha_per_s);
        c_total = c_total.combine(1.0, &sys.k_conductor, damping.beta_s);
        if damping.loss_coefficient_s > 0.0 {
            c_total = c_total.combine(1.0, &sys.bending_stiffness(), damping.loss_coefficient_s);
        }
        let pattern = sys.k.pattern().clone();
        let k_eff = BandMatrix::from_terms(
            &pattern,
            &[
                (&sys.m, coef.mass),
                (&c_total, coef.damping),
                (&sys.k, coef.stiffness),
            ],
        );
        let ldl = BandLdl::factor(k_eff.clone()).map_err(|e| {
            SolveError::breakdown(
                e,
                format!(
                    "the effective matrix is singular (relative pivot {:.1e} at unknown {})",
                    e.relative_pivot, e.row
                ),
            )
        })?;
        let loads = model
            .forces
            .iter()
            .zip(&sys.forces)
            .map(|(f, c)| Load {
                coupling: c.clone(),
                amplitude_n: f.amplitude_n,
                omega: 2.0 * PI * f.frequency_hz,
            })
            .collect();
        let fixed_index: Vec<usize> = model
            .attachments
            .iter()
            .enumerate()
            .filter(|(_, a)| a.motion.is_none())
            .map(|(i, _)| i)
            .collect();
        let movers = model
            .attachments
            .iter()
            .enumerate()
            .filter_map(|(i, a)| {
                a.motion.as_ref().map(|m| Mover {
                    index: i,
                    rest_m: a.position_m,
                    mass_kg: a.mass_kg,
                    absorber: a.absorber.clone(),
                    motion: m.clone(),
                })
            })
            .collect();
        let absorbers = fixed_index
            .iter()
            .enumerate()
            .filter_map(|(k, &i)| {
                sys.dofs.absorber[k].map(|dof| FixedAbsorber {
                    index: i,
                    dof,
                    coupling: sys.attachments[k].clone(),
                })
            })
            .collect();
        let length = sys.mesh.length();
        let n_st = settings.stations;
        let stations = (0..n_st)
            .map(|i| {
                let x = if i + 1 == n_st {
                    length
                } else {
                    length * i as f64 / (n_st - 1) as f64
                };
                sys.coupling_at(x)
            })
            .collect();
        let probes = settings
            .probes_m
            .iter()
            .map(|&x| sys.coupling_at(x))
            .collect();
        Ok(Self {
            name: model.name.clone(),
            m: BandMatrix::from_terms(sys.m.pattern(), &[(&sys.m, 1.0)]),
            c: BandMatrix::from_terms(c_total.pattern(), &[(&c_total, 1.0)]),
            k: BandMatrix::from_terms(sys.k.pattern(), &[(&sys.k, 1.0)]),
            sys,
            plan,
            scheme: settings.scheme,
            coef,
            damping,
            c_total,
            k_eff,
            ldl,
            loads,
            movers,
            absorbers,
            fixed_index,
            names: model.attachments.iter().map(|a| a.name.clone()).collect(),
            probes,
            stations,
            robot_update: settings.robot_update,
            mesh_tolerance: None,
            mass_per_length_kg_m: model.conductor.mass_per_length_kg_m,
            warnings,
        })
    }

    /// The fixed system (moving devices left out).
    pub fn system(&self) -> &System {
        &self.sys
    }

    /// The time grid.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The scheme.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// The damping as applied.
    pub fn damping(&self) -> &TimeDamping {
        &self.damping
    }

    /// The combined damping matrix C of the fixed system (N s/m …).
    pub fn damping_matrix(&self) -> &SymCsc {
        &self.c_total
    }

    /// How moving devices update the effective matrix.
    pub fn robot_update(&self) -> RobotUpdate {
        self.robot_update
    }

    /// The relative frequency tolerance the automatic mesh was chosen with, if it was.
    pub fn mesh_tolerance(&self) -> Option<f64> {
        self.mesh_tolerance
    }

    /// Warnings about the grid, the window's steadiness and what is left out.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = self.warnings.clone();
        let t0 = (self.plan.steps - self.plan.window_steps) as f64 * self.plan.dt_s;
        // the Rayleigh decay rate (α + βω²)/2 is least for the lowest mode
        let f1 = self.lowest_mode_estimate_hz();
        let sigma = self.damping.decay_rate_per_s(f1);
        if sigma == 0.0 {
            w.push(format!(
                "the conductor is undamped: the free vibration started at t = 0 does not decay \
                 (only absorber dashpots dissipate), and the RMS window from {t0:.4} s holds it"
            ));
        } else if (-sigma * t0).exp() > 1e-2 {
            w.push(format!(
                "the free vibration of the lowest conductor mode (≈ {f1:.4} Hz) decays as exp(−{sigma:.4} t) \
                 or faster: up to {:.1} % of it remains when the RMS window starts at {t0:.4} s; \
                 run longer for a steady state",
                100.0 * (-sigma * t0).exp()
            ));
        }
        w
    }

    /// The bare span's fundamental as a pinned–pinned beam (Hz): the lowest mode the
    /// conductor damping acts on, to within the devices' and the ends' effect.
    fn lowest_mode_estimate_hz(&self) -> f64 {
        crate::analytic::pinned_beam_frequency_hz(
            1,
            self.sys.mesh.length(),
            self.sys.tension_n,
            self.sys.ei_nm2,
            self.mass_per_length_kg_m,
        )
    }

    /// Model name.
    pub fn model_name(&self) -> &str {
        &self.name
    }

    /// Runs from rest (u = v = 0 and every absorber at rest).
    ///
    /// # Errors
    /// A [`SolveError`] if a re-factored effective matrix breaks down.
    pub fn run(&self) -> Result<Run, SolveError> {
        let n = self.sys.len();
        self.run_from(&vec![0.0; n], &vec![0.0; n])
    }

    /// Runs from the displacements `u0` and velocities `v0` of the fixed system's unknowns;
    /// moving absorbers start with the conductor under them (zero stroke, zero relative
    /// velocity), and the initial accelerations satisfy the equation of motion.
    ///
    /// # Errors
    /// As [`Transient::run`].
    pub fn run_from(&self, u0: &[f64], v0: &[f64]) -> Result<Run, SolveError> {
        let n = self.sys.len();
        assert_eq!(u0.len(), n);
        assert_eq!(v0.len(), n);
        let coef = self.coef;
        let dt = self.plan.dt_s;
        let steps = self.plan.steps;
        let every = self.plan.every;
        let mut u = u0.to_vec();
        let mut v = v0.to_vec();
        let mut p = vec![0.0; n];
        let mut q = vec![0.0; n];
        let mut tmp = vec![0.0; n];
        let mut rhs = vec![0.0; n];
        let mut delta = vec![0.0; n];
        let position = |m: &Mover, t: f64| m.motion.position_at(t, m.rest_m);
        let mut movers: Vec<MoverState> = self
            .movers
            .iter()
            .map(|m| {
                let pc = self.sys.coupling_at(position(m, 0.0));
                MoverState {
                    y: pc.displacement(&u),
                    yd: pc.displacement(&v),
                    ydd: 0.0,
                    pc,
                    z: Default::default(),
                    zdofs: [None; 4],
                    g: 0.0,
                    s: 0.0,
                    d: 0.0,
                    ry: 0.0,
                }
            })
            .collect();
        // initial accelerations: (M + Σ m_i N Nᵀ) a = f(0) − C v − K u
        let mut a = {
            let pattern = self.sys.k.pattern().clone();
            let mut mm = BandMatrix::from_terms(&pattern, &[(&self.sys.m, 1.0)]);
            for (m, s) in self.movers.iter().zip(&movers) {
                add_outer(&mut mm, &s.pc, m.mass_kg);
            }
            let mut f0 = vec![0.0; n];
            self.k.mul_vec(&u, &mut p);
            self.c.mul_vec(&v, &mut q);
            for i in 0..n {
                f0[i] = -p[i] - q[i];
            }
            for l in &self.loads {
                l.coupling.add_force(&mut f0, l.at(0.0));
            }
            let any = f0.iter().any(|x| *x != 0.0);
            if any {
                let f = BandLdl::factor(mm)
                    .map_err(|b| SolveError::breakdown(b, "the mass matrix is singular"))?;
                f.solve_in_place(&mut f0);
            }
            f0
        };
        let mut work = self.k_eff.clone();
        let mut work_ldl = self.ldl.clone();
        let k_dev = movers.len();
        let mut cap = vec![0.0; k_dev * k_dev];
        let mut hv = vec![0.0; k_dev];
        let mut element_changes = 0usize;
        if self.robot_update == RobotUpdate::Woodbury {
            for s in &mut movers {
                self.refresh_z(s);
            }
        }

        // recording
        let samples = steps / every + 1;
        let mut time_s = Vec::with_capacity(samples);
        let mut probes: Vec<ProbeHistory> = self
            .probes
            .iter()
            .map(|pc| ProbeHistory {
                position_m: pc.x_m,
                displacement_m: Vec::with_capacity(samples),
                velocity_m_s: Vec::with_capacity(samples),
                acceleration_m_s2: Vec::with_capacity(samples),
                rms_m: 0.0,
                fundamental_m: C64::zero(),
            })
            .collect();
        let mut devices: Vec<DeviceHistory> = self
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let moving = self.movers.iter().any(|m| m.index == i);
                let has_absorber = self.absorbers.iter().any(|f| f.index == i)
                    || self
                        .movers
                        .iter()
                        .any(|m| m.index == i && m.absorber.is_some());
                DeviceHistory {
                    name: name.clone(),
                    moving,
                    position_m: Vec::with_capacity(samples),
                    conductor_m: Vec::with_capacity(samples),
                    stroke_m: has_absorber.then(|| Vec::with_capacity(samples)),
                    rms_stroke_m: has_absorber.then_some(0.0),
                    peak_stroke_m: has_absorber.then_some(0.0),
                }
            })
            .collect();
        let mut energy = Energy {
            kinetic_j: Vec::with_capacity(samples),
            strain_j: Vec::with_capacity(samples),
            input_work_j: Vec::with_capacity(samples),
            dissipated_j: Vec::with_capacity(samples),
        };
        let (mut work_in, mut dissipated) = (0.0, 0.0);
        let window_start = steps - self.plan.window_steps;
        let omega_rms = 2.0 * PI * self.plan.rms_frequency_hz;
        let mut st_sq = vec![0.0; self.stations.len()];
        let mut st_f = vec![C64::zero(); self.stations.len()];
        let mut pr_sq = vec![0.0; self.probes.len()];
        let mut pr_f = vec![C64::zero(); self.probes.len()];
        let mut stroke_sq = vec![0.0; self.names.len()];
        let mut stroke_peak = vec![0.0f64; self.names.len()];

        let mut record = |t: f64,
                          u: &[f64],
                          v: &[f64],
                          a: &[f64],
                          movers: &[MoverState],
                          work_in: f64,
                          dissipated: f64,
                          scratch: &mut [f64]| {
            time_s.push(t);
            for (h, pc) in probes.iter_mut().zip(&self.probes) {
                h.displacement_m.push(pc.displacement(u));
                h.velocity_m_s.push(pc.displacement(v));
                h.acceleration_m_s2.push(pc.displacement(a));
            }
            for (k, &i) in self.fixed_index.iter().enumerate() {
                let pc = &self.sys.attachments[k];
                let wv = pc.displacement(u);
                devices[i].position_m.push(pc.x_m);
                devices[i].conductor_m.push(wv);
                if let (Some(s), Some(dof)) = (&mut devices[i].stroke_m, self.sys.dofs.absorber[k])
                {
                    s.push(u[dof] - wv);
                }
            }
            let mut kin = 0.0;
            let mut strain = 0.0;
            for (m, s) in self.movers.iter().zip(movers) {
                let d = &mut devices[m.index];
                let wv = s.pc.displacement(u);
                let wd = s.pc.displacement(v);
                d.position_m.push(s.pc.x_m);
                d.conductor_m.push(wv);
                kin += 0.5 * m.mass_kg * wd * wd;
                if let (Some(st), Some(ab)) = (&mut d.stroke_m, &m.absorber) {
                    st.push(s.y - wv);
                    kin += 0.5 * ab.mass_kg * s.yd * s.yd;
                    strain += 0.5 * ab.stiffness_n_m * (s.y - wv).powi(2);
                }
            }
            self.m.mul_vec(v, scratch);
            kin += 0.5
                * v.iter()
                    .zip(scratch.iter())
                    .map(|(x, y)| x * y)
                    .sum::<f64>();
            strain += 0.5 * self.sys.stiffness_energy(u);
            energy.kinetic_j.push(kin);
            energy.strain_j.push(strain);
            energy.input_work_j.push(work_in);
            energy.dissipated_j.push(dissipated);
        };
        record(0.0, &u, &v, &a, &movers, 0.0, 0.0, &mut p);
        // each force at the start and the end of the step (N)
        let mut forces: Vec<(f64, f64)> = self.loads.iter().map(|l| (0.0, l.at(0.0))).collect();

        for step in 1..=steps {
            let t1 = step as f64 * dt;
            // the fixed right-hand side: M P + C Q − α_f K u
            for (((pi, qi), (&ui, &vi)), &ai) in
                p.iter_mut().zip(q.iter_mut()).zip(u.iter().zip(&v)).zip(&a)
            {
                *pi = coef.p0 * ui + coef.p2 * vi + coef.p3 * ai;
                *qi = coef.q1 * ui + coef.q4 * vi + coef.q5 * ai;
            }
            self.m.mul_vec(&p, &mut rhs);
            self.c.mul_vec(&q, &mut tmp);
            rhs.iter_mut().zip(&tmp).for_each(|(x, y)| *x += y);
            let af = coef.alpha_f;
            if af != 0.0 {
                self.k.mul_vec(&u, &mut tmp);
                rhs.iter_mut().zip(&tmp).for_each(|(x, y)| *x -= af * y);
            }
            for (l, (f0, f1)) in self.loads.iter().zip(forces.iter_mut()) {
                *f0 = *f1;
                *f1 = l.at(t1);
                l.coupling.add_force(&mut rhs, (1.0 - af) * *f1 + af * *f0);
            }
            // moving devices: coupling at t_{n+1}, condensed contributions
            for (m, s) in self.movers.iter().zip(movers.iter_mut()) {
                let x = position(m, t1);
                if x != s.pc.x_m {
                    let pc = self.sys.coupling_at(x);
                    let changed = pc.element != s.pc.element;
                    s.pc = pc;
                    if changed {
                        element_changes += 1;
                        if self.robot_update == RobotUpdate::Woodbury {
                            self.refresh_z(s);
                        }
                    }
                }
                let wv = s.pc.displacement(&u);
                let wd = s.pc.displacement(&v);
                let wa = s.pc.displacement(&a);
                let mut rho = coef.inertia(m.mass_kg, wv, wd, wa);
                let mut g = m.mass_kg * coef.mass;
                if let Some(ab) = &m.absorber {
                    let (k, c, md) = (ab.stiffness_n_m, ab.damping_n_s_m, ab.mass_kg);
                    let link = coef.link(c, k, wv - s.y, wd - s.yd, wa - s.ydd);
                    rho += link;
                    let sl = coef.stiffness * k + coef.damping * c;
                    let d = md * coef.mass + sl;
                    let ry = coef.inertia(md, s.y, s.yd, s.ydd) - link;
                    rho += sl * ry / d;
                    g += sl * md * coef.mass / d;
                    s.s = sl;
                    s.d = d;
                    s.ry = ry;
                }
                s.g = g;
                s.pc.add_force(&mut rhs, rho);
            }
            // solve (K* + Σ g N Nᵀ) u_{n+1} = rhs
            if movers.is_empty() {
                self.ldl.solve_in_place(&mut rhs);
            } else {
                match self.robot_update {
                    RobotUpdate::Refactor => {
                        work.copy_from(&self.k_eff);
                        for s in &movers {
                            add_outer(&mut work, &s.pc, s.g);
                        }
                        work_ldl.refactor(&work).map_err(|e| {
                            SolveError::breakdown(e, format!(
                                "the effective matrix broke down at t = {t1} s (relative pivot {:.1e})",
                                e.relative_pivot
                            ))
                        })?;
                        work_ldl.solve_in_place(&mut rhs);
                    }
                    RobotUpdate::Woodbury => {
                        self.ldl.solve_in_place(&mut rhs);
                        woodbury(&movers, &mut rhs, &mut cap, &mut hv);
                    }
                }
            }
            // update, and the energy sums
            let mut dw = 0.0;
            for ((((ui, vi), ai), (qi, di)), &next) in u
                .iter_mut()
                .zip(v.iter_mut())
                .zip(a.iter_mut())
                .zip(q.iter_mut().zip(delta.iter_mut()))
                .zip(&rhs)
            {
                let d = next - *ui;
                let (vn, an) = coef.advance(d, *vi, *ai);
                *qi = 0.5 * (*vi + vn);
                *di = d;
                *ui = next;
                *vi = vn;
                *ai = an;
            }
            for (l, (f0, f1)) in self.loads.iter().zip(&forces) {
                dw += 0.5 * (f0 + f1) * l.coupling.displacement(&delta);
            }
            self.c.mul_vec(&q, &mut tmp);
            let mut dd: f64 = delta.iter().zip(&tmp).map(|(x, y)| x * y).sum();
            for (m, s) in self.movers.iter().zip(movers.iter_mut()) {
                if let Some(ab) = &m.absorber {
                    let wv = s.pc.displacement(&u);
                    let y1 = (s.ry + s.s * wv) / s.d;
                    let dy = y1 - s.y;
                    let (yd1, ydd1) = coef.advance(dy, s.yd, s.ydd);
                    let dz = dy - s.pc.displacement(&delta);
                    let zd = 0.5 * (s.yd + yd1) - s.pc.displacement(&q);
                    dd += ab.damping_n_s_m * dz * zd;
                    s.y = y1;
                    s.yd = yd1;
                    s.ydd = ydd1;
                }
            }
            work_in += dw;
            dissipated += dd;
            // the window
            if step > window_start {
                let (sn, cs) = (omega_rms * t1).sin_cos();
                let ph = C64::new(sn, cs);
                for (k, pc) in self.stations.iter().enumerate() {
                    let wv = pc.displacement(&u);
                    st_sq[k] += wv * wv;
                    st_f[k] += ph.scale(wv);
                }
                for (k, pc) in self.probes.iter().enumerate() {
                    let wv = pc.displacement(&u);
                    pr_sq[k] += wv * wv;
                    pr_f[k] += ph.scale(wv);
                }
                for fa in &self.absorbers {
                    let z = u[fa.dof] - fa.coupling.displacement(&u);
                    stroke_sq[fa.index] += z * z;
                    stroke_peak[fa.index] = stroke_peak[fa.index].max(z.abs());
                }
                for (m, s) in self.movers.iter().zip(&movers) {
                    if m.absorber.is_some() {
                        let z = s.y - s.pc.displacement(&u);
                        stroke_sq[m.index] += z * z;
                        stroke_peak[m.index] = stroke_peak[m.index].max(z.abs());
                    }
                }
            }
            if step % every == 0 {
                record(t1, &u, &v, &a, &movers, work_in, dissipated, &mut p);
            }
        }
        let nw = self.plan.window_steps as f64;
        for (k, h) in probes.iter_mut().enumerate() {
            h.rms_m = (pr_sq[k] / nw).sqrt();
            h.fundamental_m = pr_f[k].scale(2.0 / nw);
        }
        for (i, d) in devices.iter_mut().enumerate() {
            if d.stroke_m.is_some() {
                d.rms_stroke_m = Some((stroke_sq[i] / nw).sqrt());
                d.peak_stroke_m = Some(stroke_peak[i]);
            }
        }
        let profile = Profile {
            x_m: self.stations.iter().map(|pc| pc.x_m).collect(),
            rms_m: st_sq.iter().map(|s| (s / nw).sqrt()).collect(),
            fundamental_m: st_f.iter().map(|f| f.scale(2.0 / nw)).collect(),
            frequency_hz: self.plan.rms_frequency_hz,
            window_s: (window_start as f64 * dt, steps as f64 * dt),
        };
        Ok(Run {
            dt_s: dt,
            steps,
            time_s,
            probes,
            devices,
            energy,
            profile,
            u,
            v,
            a,
            element_changes,
        })
    }

    /// Recomputes z_d = K*⁻¹ e_d for the DOFs of a moving device's host element, reusing
    /// the ones it already has.
    fn refresh_z(&self, s: &mut MoverState) {
        let n = self.sys.len();
        let mut old: Vec<(Option<usize>, Vec<f64>)> = s
            .zdofs
            .iter()
            .zip(s.z.iter_mut())
            .map(|(d, z)| (*d, std::mem::take(z)))
            .collect();
        for a in 0..4 {
            let d = s.pc.dofs[a];
            s.zdofs[a] = d;
            let Some(d) = d else {
                s.z[a] = Vec::new();
                continue;
            };
            if let Some(slot) = old
                .iter_mut()
                .find(|(od, z)| *od == Some(d) && !z.is_empty())
            {
                s.z[a] = std::mem::take(&mut slot.1);
            } else {
                let mut z = vec![0.0; n];
                z[d] = 1.0;
                self.ldl.solve_in_place(&mut z);
                s.z[a] = z;
            }
        }
    }
}

/// Adds `g N Nᵀ` of the point `pc` into the band `a`.
fn add_outer(a: &mut BandMatrix<f64>, pc: &PointCoupling, g: f64) {
    for (i, j, v) in pc.outer(g) {
        a.add(i, j, v);
    }
}

/// Corrects x = K*⁻¹ rhs to (K* + U G Uᵀ)⁻¹ rhs, U = [N₁ … N_k], G = diag(gᵢ):
/// x ← x − W (G⁻¹ + UᵀW)⁻¹ Uᵀx with W = K*⁻¹U = Σₐ Nᵢₐ zₐ.
fn woodbury(movers: &[MoverState], x: &mut [f64], cap: &mut [f64], h: &mut [f64]) {
    let k = movers.len();
    // K*⁻¹ N_j evaluated at DOF d: Σ_b N_jb z_jb[d]
    let wj_at = |j: usize, d: usize| -> f64 {
        let s = &movers[j];
        (0..4)
            .filter(|&b| s.zdofs[b].is_some())
            .map(|b| s.pc.weights[b] * s.z[b][d])
            .sum()
    };
    for i in 0..k {
        h[i] = movers[i].pc.displacement(x);
        for j in 0..k {
            let si = &movers[i];
            let mut v = 0.0;
            for a in 0..4 {
                if let Some(d) = si.pc.dofs[a] {
                    v += si.pc.weights[a] * wj_at(j, d);
                }
            }
            cap[i * k + j] = v + if i == j { 1.0 / si.g } else { 0.0 };
        }
    }
    // the capacitance is symmetric positive definite: elimination without pivoting
    for c in 0..k {
        let piv = cap[c * k + c];
        for rr in c + 1..k {
            let f = cap[rr * k + c] / piv;
            for cc in c..k {
                cap[rr * k + cc] -= f * cap[c * k + cc];
            }
            h[rr] -= f * h[c];
        }
    }
    for c in (0..k).rev() {
        let mut s = h[c];
        for cc in c + 1..k {
            s -= cap[c * k + cc] * h[cc];
        }
        h[c] = s / cap[c * k + c];
    }
    for (j, s) in movers.iter().enumerate() {
        for b in 0..4 {
            if s.zdofs[b].is_some() {
                let f = h[j] * s.pc.weights[b];
                for (xi, zi) in x.iter_mut().zip(&s.z[b]) {
                    *xi -= f * zi;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::{self, Request};

    fn model(text: &str) -> Model {
        Model::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
    }

    const BENCH: &str = "[conductor]\nlength = 7.32\nmass_per_length = 0.3493\ntension = 872.0\n\
        diameter = 0.0144\nyoungs_modulus = 71e9\n[supports]\nleft = \"pinned\"\nright = \"pinned\"\n";

    /// A bench with `extra` lines and an idle force (zero amplitude) at 1 Hz, so that runs
    /// are free vibrations.
    fn free(extra: &str) -> Model {
        model(&format!(
            "{BENCH}{extra}\n[[forces]]\nposition = 3.66\namplitude = 0.0\nfrequency = 1.0\n"
        ))
    }

    fn settings(duration: f64, dt: f64, scheme: Scheme) -> Settings {
        let mut s = Settings::new(duration);
        s.dt_s = Some(dt);
        s.scheme = scheme;
        s.rms_periods = 1;
        s.stations = 3;
        s
    }

    fn modes(t: &Transient) -> Vec<modal::Mode> {
        let n = t.system().len();
        modal::solve(t.system(), Request::Lowest(n), &modal::Settings::default())
            .unwrap()
            .modes
    }

    /// Stored energy at sample `i` (J).
    fn stored(run: &Run, i: usize) -> f64 {
        run.energy.kinetic_j[i] + run.energy.strain_j[i]
    }

    #[test]
    fn spectral_analysis_reproduces_the_known_limits() {
        // average acceleration: |λ| = 1 and T̄/T = (ωΔt/2)/atan(ωΔt/2) exactly
        for wdt in [0.01, 0.2, 1.0, 5.0] {
            let s = Scheme::AVERAGE_ACCELERATION.spectral(wdt);
            assert!((s.spectral_radius - 1.0).abs() < 1e-12, "{wdt}: {s:?}");
            let want = 0.5 * wdt / (0.5 * wdt).atan();
            assert!((s.period_ratio.unwrap() / want - 1.0).abs() < 1e-10);
            assert!(s.damping_ratio.unwrap().abs() < 1e-12);
        }
        // generalized-α: spectral radius ρ∞ at ωΔt → ∞, and ≈ 1 for resolved modes
        for rho in [0.0, 0.5, 0.8, 1.0] {
            let g = Scheme::generalized_alpha(rho);
            let far = g.spectral(1e6).spectral_radius;
            assert!((far - rho).abs() < 1e-3, "ρ∞ = {rho}: {far}");
            let near = g.spectral(0.05);
            assert!(near.spectral_radius > 1.0 - 1e-5, "{near:?}");
        }
        // Newmark with γ > ½ damps to first order in ωΔt: ξ̄ ≈ (γ − ½) ωΔt / 2
        let s = Scheme::Newmark {
            beta: 0.3025,
            gamma: 0.6,
        }
        .spectral(0.01);
        assert!((s.damping_ratio.unwrap() / (0.1 * 0.01 / 2.0) - 1.0).abs() < 0.01);
        // rejected schemes
        assert!(Scheme::Newmark {
            beta: 0.0,
            gamma: 0.5
        }
        .check()
        .is_err());
        assert!(Scheme::Newmark {
            beta: 0.25,
            gamma: 0.4
        }
        .check()
        .is_err());
        assert!(Scheme::generalized_alpha(1.2).check().is_err());
        assert!(Scheme::generalized_alpha(0.0).check().is_ok());
    }

    #[test]
    fn single_degree_of_freedom_limit_matches_the_closed_form_steady_state() {
        // a 1 kg mass at midspan of a nearly massless tensioned beam: k is the static
        // stiffness of the pinned beam-column under a central load, c = βk from Rayleigh β
        let (l, t, ei, m0): (f64, f64, f64, f64) = (2.0, 1000.0, 1.0, 1.0);
        let kappa = (t / ei).sqrt();
        let x = 0.5 * kappa * l;
        let k = 2.0 * t * kappa / (x - x.tanh());
        let wn = (k / m0).sqrt();
        let zeta = 0.05;
        let beta = 2.0 * zeta / wn;
        let f = 0.8 * wn / (2.0 * PI);
        let m = model(&format!(
            "[conductor]\nlength = {l}\nmass_per_length = 1e-7\ntension = {t}\nflexural_rigidity = {ei}\n\
             [supports]\nleft = \"pinned\"\nright = \"pinned\"\n\
             [[attachments]]\nposition = 1.0\nmass = {m0}\n\
             [damping]\nrayleigh_beta = {beta}\n\
             [[forces]]\nposition = 1.0\namplitude = 2.0\nfrequency = {f}\n"
        ));
        let dt = 1.0 / (400.0 * f);
        let mut s = settings(16.0 / (zeta * wn), dt, Scheme::AVERAGE_ACCELERATION);
        s.rms_periods = 10;
        s.probes_m = vec![1.0];
        let tr = Transient::with_mesh(&m, &s, Mesh::uniform(l, 200)).unwrap();
        let run = tr.run().unwrap();
        let w = 2.0 * PI * f;
        let want = C64::from_real(2.0) / C64::new(k - m0 * w * w, w * beta * k);
        let got = run.probes[0].fundamental_m;
        let (ea, ep) = (got.abs() / want.abs() - 1.0, got.arg() - want.arg());
        eprintln!("SDOF: amplitude error {ea:.2e}, phase error {ep:.2e} rad");
        assert!(ea.abs() < 2e-4 && ep.abs() < 2e-4, "{got:?} vs {want:?}");
        // the steady state is a pure sinusoid: RMS = amplitude/√2
        assert!((run.probes[0].rms_m * 2f64.sqrt() / got.abs() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn average_acceleration_conserves_energy_to_round_off_over_1e5_steps() {
        let m = free("[mesh]\nelements = 4");
        let s = settings(100.0, 1e-3, Scheme::AVERAGE_ACCELERATION);
        let tr = Transient::new(&m, &s).unwrap();
        let n = tr.system().len();
        assert!(n <= 10);
        let u0: Vec<f64> = (0..n).map(|i| 1e-3 * (1.0 + i as f64).sin()).collect();
        let v0: Vec<f64> = (0..n).map(|i| 0.1 * (2.0 * i as f64).cos()).collect();
        let run = tr.run_from(&u0, &v0).unwrap();
        assert_eq!(run.steps, 100_000);
        let e0 = stored(&run, 0);
        let drift = (0..run.time_s.len())
            .map(|i| (stored(&run, i) / e0 - 1.0).abs())
            .fold(0.0, f64::max);
        eprintln!("energy drift over 1e5 steps: {drift:.1e}");
        assert!(drift < 1e-11, "{drift:.1e}");
        // the same scheme with γ > ½ loses energy: the check can tell
        let lossy = Scheme::Newmark {
            beta: 0.3025,
            gamma: 0.6,
        };
        let run = Transient::new(&m, &settings(1.0, 1e-3, lossy))
            .unwrap()
            .run_from(&u0, &v0)
            .unwrap();
        assert!(stored(&run, run.time_s.len() - 1) < 0.99 * e0);
    }

    /// Zero crossings of a sampled signal (linearly interpolated).
    fn crossings(t: &[f64], w: &[f64]) -> Vec<f64> {
        (1..w.len())
            .filter(|&i| w[i - 1] > 0.0 && w[i] <= 0.0 || w[i - 1] < 0.0 && w[i] >= 0.0)
            .map(|i| t[i - 1] + (t[i] - t[i - 1]) * w[i - 1] / (w[i - 1] - w[i]))
            .collect()
    }

    fn measured_period(m: &Model, scheme: Scheme, wdt: f64, periods: f64) -> (f64, f64) {
        let probe = Transient::new(m, &settings(1.0, 1e-3, scheme)).unwrap();
        let mode = &modes(&probe)[0];
        let omega = mode.omega();
        let dt = wdt / omega;
        let mut s = settings(periods * 2.0 * PI / omega, dt, scheme);
        s.probes_m = vec![3.66];
        s.every = Some(1);
        let tr = Transient::new(m, &s).unwrap();
        let run = tr
            .run_from(&mode.vector, &vec![0.0; mode.vector.len()])
            .unwrap();
        let z = crossings(&run.time_s, &run.probes[0].displacement_m);
        let half_periods = (z.len() - 1) as f64;
        let t_bar = 2.0 * (z[z.len() - 1] - z[0]) / half_periods;
        (t_bar * omega / (2.0 * PI), omega)
    }

    #[test]
    fn period_elongation_of_average_acceleration_is_omega_dt_squared_over_12() {
        let m = free("[mesh]\nelements = 6");
        let mut prev = None;
        for wdt in [0.3, 0.15] {
            let (ratio, _) = measured_period(&m, Scheme::AVERAGE_ACCELERATION, wdt, 300.0);
            let formula = wdt * wdt / 12.0;
            let exact = 0.5 * wdt / (0.5 * wdt).atan() - 1.0;
            eprintln!(
                "ωΔt = {wdt}: ΔT/T measured {:.6e}, (ωΔt)²/12 = {formula:.6e}, exact {exact:.6e}",
                ratio - 1.0
            );
            assert!(((ratio - 1.0) / formula - 1.0).abs() < 0.01);
            assert!(((ratio - 1.0) / exact - 1.0).abs() < 1e-3);
            if let Some(p) = prev {
                // halving Δt divides the elongation by four
                let r: f64 = p / (ratio - 1.0);
                assert!((r - 4.0).abs() < 0.05, "{r}");
            }
            prev = Some(ratio - 1.0);
        }
        // generalized-α: the measured period is the amplification matrix's
        let g = Scheme::generalized_alpha(0.5);
        let (ratio, _) = measured_period(&m, g, 0.3, 200.0);
        let want = g.spectral(0.3).period_ratio.unwrap();
        assert!((ratio / want - 1.0).abs() < 1e-4, "{ratio} vs {want}");
    }

    #[test]
    fn generalized_alpha_damps_the_highest_mode_and_stays_second_order() {
        let m = free("[mesh]\nelements = 4");
        let probe = Transient::new(&m, &settings(1.0, 1e-3, Scheme::default())).unwrap();
        let all = modes(&probe);
        let top = all.last().unwrap();
        let zero = vec![0.0; top.vector.len()];
        // the top mode at ωΔt ≫ 1: gen-α (ρ∞ = 0.5) wipes it out in 100 steps, Newmark keeps it
        let dt = 0.05;
        assert!(top.omega() * dt > 10.0, "ωΔt = {}", top.omega() * dt);
        let energy_left = |scheme: Scheme| {
            let tr = Transient::new(&m, &settings(6.0, dt, scheme)).unwrap();
            let run = tr.run_from(&top.vector, &zero).unwrap();
            let i100 = run
                .time_s
                .iter()
                .position(|&t| (t / dt).round() as usize >= 100)
                .unwrap();
            stored(&run, i100) / stored(&run, 0)
        };
        let ga = energy_left(Scheme::generalized_alpha(0.5));
        let nm = energy_left(Scheme::AVERAGE_ACCELERATION);
        eprintln!("top mode after 100 steps: energy ratio gen-α {ga:.1e}, Newmark {nm:.6}");
        assert!(ga < 1e-20, "{ga:.1e}");
        assert!((nm - 1.0).abs() < 1e-10, "{nm}");
        // and the lowest mode converges at second order
        let low = &all[0];
        let omega = low.omega();
        let tf = 2.0;
        let error = |scheme: Scheme, steps: usize| {
            let mut s = settings(tf, tf / steps as f64, scheme);
            s.probes_m = vec![3.66];
            let run = Transient::new(&m, &s)
                .unwrap()
                .run_from(&low.vector, &zero)
                .unwrap();
            let amp = probe.system().displacement_at(&low.vector, 3.66);
            let got = *run.probes[0].displacement_m.last().unwrap();
            (got - amp * (omega * tf).cos()).abs() / amp.abs()
        };
        for (scheme, order) in [
            (Scheme::generalized_alpha(0.5), 2.0),
            (Scheme::generalized_alpha(0.0), 2.0),
            (
                Scheme::Newmark {
                    beta: 0.3025,
                    gamma: 0.6,
                },
                1.0,
            ),
        ] {
            let (e1, e2) = (error(scheme, 1600), error(scheme, 3200));
            let p = (e1 / e2).log2();
            eprintln!("{scheme:?}: errors {e1:.2e}, {e2:.2e}, observed order {p:.3}");
            assert!((p - order).abs() < 0.1, "{scheme:?}: order {p}");
        }
    }

    const ROBOT: &str = "[[attachments]]\nname = \"robot\"\nposition = 1.3725\nmass = 0.404\n\
        absorber = { mass = 0.281, stiffness = 1000.0, damping = 5.0 }\n";

    #[test]
    fn forced_damped_energy_balance_holds_to_round_off() {
        let m = model(&format!(
            "{BENCH}{ROBOT}[damping]\nrayleigh_alpha = 0.5\nrayleigh_beta = 1e-4\n\
             [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 12.0\n"
        ));
        let mut s = Settings::new(3.0);
        s.rms_periods = 5;
        let tr = Transient::new(&m, &s).unwrap();
        let run = tr.run().unwrap();
        let win = *run.energy.input_work_j.last().unwrap();
        assert!(win > 0.0 && *run.energy.dissipated_j.last().unwrap() > 0.0);
        let worst = run
            .energy
            .residual_j()
            .iter()
            .fold(0.0f64, |a, r| a.max(r.abs()));
        eprintln!(
            "forced energy balance: worst residual {:.1e} of {win:.3e} J",
            worst
        );
        assert!(worst < 1e-11 * win, "{worst:.1e}");
        // generalized-α dissipates numerically: a positive residual, small at this Δt
        s.scheme = Scheme::generalized_alpha(0.5);
        let run = Transient::new(&m, &s).unwrap().run().unwrap();
        let r = *run.energy.residual_j().last().unwrap();
        assert!(r > 0.0 && r < 1e-2 * win, "{r:.2e} of {win:.2e}");
    }

    fn moving(motion: &str) -> Model {
        model(&format!(
            "{BENCH}[[attachments]]\nname = \"robot\"\nposition = 1.0\nmass = 0.404\n\
             absorber = {{ mass = 0.281, stiffness = 1000.0, damping = 0.5 }}\nmotion = {motion}\n\
             [[attachments]]\nname = \"weight\"\nposition = 5.0\nmass = 0.2\nmotion = {{ steps = [[0.5, 5.5], [1.2, 4.8]] }}\n\
             [[attachments]]\nname = \"fixed\"\nposition = 6.0\nabsorber = {{ mass = 0.1, stiffness = 800.0, damping = 0.2 }}\n\
             [damping]\nmodal_ratio = 0.01\n\
             [[forces]]\nposition = 3.66\namplitude = 1.0\nfrequency = 16.0\n"
        ))
    }

    #[test]
    fn woodbury_and_refactoring_agree_for_moving_devices() {
        let m = moving("{ speed = 0.5, to = 2.5 }");
        let mut s = Settings::new(2.0);
        s.probes_m = vec![1.7, 3.66];
        s.every = Some(1);
        let a = Transient::new(&m, &s).unwrap().run().unwrap();
        s.robot_update = RobotUpdate::Refactor;
        let b = Transient::new(&m, &s).unwrap().run().unwrap();
        assert!(a.element_changes >= 5, "{}", a.element_changes);
        assert_eq!(a.element_changes, b.element_changes);
        let scale = a.u.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        let diff =
            a.u.iter()
                .zip(&b.u)
                .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
        assert!(diff < 1e-9 * scale, "{diff:.1e} of {scale:.1e}");
        for (p, q) in a.probes.iter().zip(&b.probes) {
            for (x, y) in p.acceleration_m_s2.iter().zip(&q.acceleration_m_s2) {
                assert!((x - y).abs() < 1e-8 * (1.0 + x.abs()));
            }
        }
        let (sa, sb) = (
            a.devices[0].stroke_m.as_ref().unwrap(),
            b.devices[0].stroke_m.as_ref().unwrap(),
        );
        assert!(sa.iter().zip(sb).all(|(x, y)| (x - y).abs() < 1e-12));
        // the paths: the robot at 0.5 m/s from 1.0 to 2.0 in 2 s; the weight jumps
        let robot = &a.devices[0].position_m;
        assert!((robot.last().unwrap() - 2.0).abs() < 1e-9);
        for (t, x) in a.time_s.iter().zip(&a.devices[1].position_m) {
            let want = if *t < 0.5 - 1e-12 {
                5.0
            } else if *t < 1.2 - 1e-12 {
                5.5
            } else {
                4.8
            };
            assert_eq!(*x, want, "t = {t}");
        }
        assert!(!a.devices[2].moving && a.devices[2].stroke_m.is_some());
    }

    #[test]
    fn refactor_in_place_equals_a_fresh_factor() {
        let m = moving("{ speed = 0.5, to = 2.5 }");
        let tr = Transient::new(&m, &Settings::new(1.0)).unwrap();
        let mut work = tr.k_eff.clone();
        let pc = tr.system().coupling_at(2.345);
        add_outer(&mut work, &pc, 1e7);
        let fresh = BandLdl::factor(work.clone()).unwrap();
        let mut again = tr.ldl.clone();
        again.refactor(&work).unwrap();
        let n = tr.system().len();
        let rhs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let (mut x, mut y) = (rhs.clone(), rhs.clone());
        fresh.solve_in_place(&mut x);
        again.solve_in_place(&mut y);
        assert_eq!(x, y);
    }
}
