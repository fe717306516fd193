//! The conductor's damping as the time integration applies it: the modal ratio as Rayleigh
//! damping fitted at two frequencies, the loss factor as its viscous equivalent.
//!
//! A Stockbridge damper's messengers lose energy hysteretically (EI_m(1 + iη)), which has
//! no exact time-domain form. The time integration uses each arm's equivalent viscous
//! damping [`crate::aeolian::impedance::Arm::equivalent_damping`]: a modal dashpot η ω_i in
//! each of the arm's own modes on a fixed clamp, so that c = η k/ω holds exactly at each of
//! the arm's own resonances ω_i, where a damper dissipates most; below a resonance it damps
//! less than the hysteretic model, above it more (by ω/ω_i). The arm's rigid motion with
//! the clamp is undamped, as with the hysteretic model.

use crate::error::InputError;
use crate::harmonic::ConductorDamping;
use crate::model::Model;
use std::f64::consts::PI;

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
    /// Per Stockbridge damper, in model order: its name and the arms' own resonances (Hz)
    /// at which its equivalent viscous damping equals the hysteretic loss (module docs).
    pub stockbridges: Vec<(String, Vec<f64>)>,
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
            stockbridges: model
                .stockbridges
                .iter()
                .map(|s| {
                    let f: Vec<f64> = s
                        .damper
                        .arms
                        .iter()
                        .flat_map(|a| a.clamped_modes())
                        .map(|(lam, _)| lam.sqrt() / (2.0 * PI))
                        .collect();
                    (s.name.clone(), f)
                })
                .collect(),
        })
    }

    /// One line on the Stockbridge dampers' equivalent viscous damping, if any.
    fn describe_stockbridges(&self) -> String {
        if self.stockbridges.is_empty() {
            return String::new();
        }
        let each: Vec<String> = self
            .stockbridges
            .iter()
            .map(|(n, f)| {
                let f: Vec<String> = f.iter().map(|f| format!("{f:.4}")).collect();
                format!("{n} at {} Hz", f.join(", "))
            })
            .collect();
        format!(
            "; Stockbridge messengers' loss factor η as equivalent viscous damping, η·ω_i in each arm mode (c = η k/ω exact at the arms' own resonances: {})",
            each.join("; ")
        )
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
            return format!(
                "the conductor is undamped (no [damping] or all zero); only absorber dashpots{} dissipate{}",
                if self.stockbridges.is_empty() { "" } else { " and Stockbridge messengers" },
                self.describe_stockbridges()
            );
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
        // read in tables as well as JSON: plain decimals (the JSON has the exact values)
        let sig = |x: f64| crate::report::fmt_sig(x, 7);
        format!(
            "{}: C_c = {}·M_c + {}·K_c{}; plus absorber dashpots{}",
            parts.join("; "),
            sig(self.alpha_per_s),
            sig(self.beta_s),
            if self.loss_coefficient_s > 0.0 {
                format!(" + {}·K_b", sig(self.loss_coefficient_s))
            } else {
                String::new()
            },
            self.describe_stockbridges()
        )
    }
}
