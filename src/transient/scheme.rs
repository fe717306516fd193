//! The time-stepping schemes (Newmark, generalized-α), their spectral properties, and
//! the integration constants of one scheme at one Δt.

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
pub(super) struct Coefficients {
    pub(super) alpha_f: f64,
    pub(super) c0: f64,
    pub(super) c1: f64,
    pub(super) c2: f64,
    pub(super) c3: f64,
    pub(super) c4: f64,
    pub(super) c5: f64,
    /// K* = mass·M + damping·C + stiffness·K
    pub(super) mass: f64,
    pub(super) damping: f64,
    pub(super) stiffness: f64,
    /// P = p0 u + p2 v + p3 a multiplies M on the right-hand side
    pub(super) p0: f64,
    pub(super) p2: f64,
    pub(super) p3: f64,
    /// Q = q1 u + q4 v + q5 a multiplies C
    pub(super) q1: f64,
    pub(super) q4: f64,
    pub(super) q5: f64,
}

impl Coefficients {
    pub(super) fn new(p: Parameters, dt: f64) -> Self {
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
    pub(super) fn inertia(&self, m: f64, x: f64, xd: f64, xdd: f64) -> f64 {
        m * (self.p0 * x + self.p2 * xd + self.p3 * xdd)
    }

    /// The right-hand-side term of a dashpot c and spring k on a relative coordinate.
    pub(super) fn link(&self, c: f64, k: f64, x: f64, xd: f64, xdd: f64) -> f64 {
        c * (self.q1 * x + self.q4 * xd + self.q5 * xdd) - self.alpha_f * k * x
    }

    /// (u_{n+1} − u_n) → (v_{n+1}, a_{n+1}).
    #[inline]
    pub(super) fn advance(&self, d: f64, v: f64, a: f64) -> (f64, f64) {
        (
            self.c1 * d + self.c4 * v + self.c5 * a,
            self.c0 * d - self.c2 * v - self.c3 * a,
        )
    }
}
