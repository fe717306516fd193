//! Fatigue of the conductor at the clamp: the CIGRE safe border line, endurance limits,
//! and Miner's damage over a Weibull distribution of wind speed.
//!
//! * Safe border line (σ_a in MPa zero to peak, Poffenberger–Swart stress, N cycles), EPRI
//!   Orange Book "Safe Border Line Method" as coded by pallas-dohl (`damage._slc`,
//!   `damage._mlc`): single-layer ACSR σ = 730 N^−0.2 for N ≤ 2·10⁷, 430 N^−0.17 above;
//!   multi-layer ACSR 450 N^−0.2 for N ≤ 1.56·10⁷, 263 N^−0.17 above. The two branches do
//!   not quite meet at the knee; a stress between them fails at the knee N.
//! * Endurance limits: 22.5 MPa single-layer, 8.5 MPa multi-layer (EPRI values as given by
//!   the project's reference sheet, which marks them to be verified; no primary text was
//!   found to check them, so they are reported as a margin only and not used in the damage).
//! * Miner: damage per year D = ∫ pdf(V) · f(V) · 365.25·86 400 s / N(σ(V)) dV over the
//!   wind speeds solved (trapezoidal rule), pdf the Weibull density
//!   (k/c)(V/c)^{k−1} e^{−(V/c)^k}; wind outside the solved range adds nothing (at higher
//!   speeds turbulence breaks the lock-in, the usual assumption); life = 1/D years.

/// Seconds in a (Julian) year.
pub const SECONDS_PER_YEAR: f64 = 365.25 * 86_400.0;

/// Which safe border line applies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FatigueClass {
    /// One aluminium layer over the core.
    SingleLayer,
    /// Two or more aluminium layers.
    MultiLayer,
}

impl FatigueClass {
    /// Spelling in model files.
    pub fn as_str(self) -> &'static str {
        match self {
            FatigueClass::SingleLayer => "single",
            FatigueClass::MultiLayer => "multi",
        }
    }

    /// (knee N, a₁, b₁, a₂, b₂) of σ = a N^b below and above the knee.
    fn coefficients(self) -> (f64, f64, f64, f64, f64) {
        match self {
            FatigueClass::SingleLayer => (2.0e7, 730.0, -0.20, 430.0, -0.17),
            FatigueClass::MultiLayer => (1.56e7, 450.0, -0.20, 263.0, -0.17),
        }
    }

    /// Endurance limit (MPa).
    pub fn endurance_limit_mpa(self) -> f64 {
        match self {
            FatigueClass::SingleLayer => 22.5,
            FatigueClass::MultiLayer => 8.5,
        }
    }

    /// Safe-border-line stress (MPa) at `n` cycles.
    pub fn safe_border_mpa(self, n: f64) -> f64 {
        let (knee, a1, b1, a2, b2) = self.coefficients();
        if n <= knee {
            a1 * n.powf(b1)
        } else {
            a2 * n.powf(b2)
        }
    }

    /// Cycles to failure at stress amplitude `sigma_mpa` (MPa); infinite at zero stress.
    pub fn cycles_to_failure(self, sigma_mpa: f64) -> f64 {
        if sigma_mpa <= 0.0 {
            return f64::INFINITY;
        }
        let (knee, a1, b1, a2, b2) = self.coefficients();
        let above_knee = a1 * knee.powf(b1); // σ on the upper branch at the knee
        let below_knee = a2 * knee.powf(b2);
        if sigma_mpa > above_knee {
            (sigma_mpa / a1).powf(1.0 / b1)
        } else if sigma_mpa < below_knee {
            (sigma_mpa / a2).powf(1.0 / b2)
        } else {
            knee
        }
    }
}

/// A site's wind-speed distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weibull {
    /// Shape k (dimensionless), > 0.
    pub shape: f64,
    /// Scale c (m/s), > 0.
    pub scale_m_s: f64,
}

impl Weibull {
    /// Probability density (s/m) at wind speed `v` (m/s).
    pub fn pdf(&self, v: f64) -> f64 {
        if v <= 0.0 {
            return 0.0;
        }
        let (k, c) = (self.shape, self.scale_m_s);
        let z = v / c;
        k / c * z.powf(k - 1.0) * (-z.powf(k)).exp()
    }
}

/// Miner's damage per year from (wind speed m/s, frequency Hz, stress MPa) samples in
/// ascending wind speed, by the trapezoidal rule over the samples.
pub fn damage_per_year(samples: &[(f64, f64, f64)], class: FatigueClass, wind: &Weibull) -> f64 {
    let rate = |&(v, f, s): &(f64, f64, f64)| {
        let n = class.cycles_to_failure(s);
        if n.is_infinite() {
            0.0
        } else {
            wind.pdf(v) * f * SECONDS_PER_YEAR / n
        }
    };
    samples
        .windows(2)
        .map(|w| 0.5 * (rate(&w[0]) + rate(&w[1])) * (w[1].0 - w[0].0))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safe_border_line_by_hand() {
        let s = FatigueClass::SingleLayer;
        let m = FatigueClass::MultiLayer;
        // the reference sheet: 14.3 and 8.7 MPa at 5·10⁸ cycles
        assert!((s.safe_border_mpa(5e8) - 14.3).abs() < 0.05);
        assert!((m.safe_border_mpa(5e8) - 8.7).abs() < 0.05);
        // 450·(10⁶)^−0.2 = 450/10^1.2 = 28.39 MPa
        assert!((m.safe_border_mpa(1e6) - 450.0 / 10f64.powf(1.2)).abs() < 1e-12);
        // the inverse returns the cycles on both branches
        for n in [1e5, 1e6, 1e7, 1e8, 1e9] {
            for c in [s, m] {
                let back = c.cycles_to_failure(c.safe_border_mpa(n));
                assert!((back / n - 1.0).abs() < 1e-10, "{n}");
            }
        }
        assert!(m.cycles_to_failure(0.0).is_infinite());
    }

    #[test]
    fn miner_damage_by_hand() {
        // constant 10 Hz and 20 MPa (multi-layer) over 1–3 m/s, uniform-ish weighting:
        // D = ∫pdf dV · 10 · yr / N(20)
        let w = Weibull {
            shape: 1.0,
            scale_m_s: 2.0,
        };
        let c = FatigueClass::MultiLayer;
        let n = c.cycles_to_failure(20.0);
        let samples: Vec<(f64, f64, f64)> = (0..=2000)
            .map(|i| (1.0 + i as f64 * 1e-3, 10.0, 20.0))
            .collect();
        let d = damage_per_year(&samples, c, &w);
        // ∫₁³ e^{−V/2}/2 dV = e^{−1/2} − e^{−3/2}
        let want = ((-0.5f64).exp() - (-1.5f64).exp()) * 10.0 * SECONDS_PER_YEAR / n;
        assert!((d / want - 1.0).abs() < 1e-6, "{d} {want}");
        // more stress, more damage; a multi-layer line is the more severe
        let hot: Vec<_> = samples.iter().map(|&(v, f, s)| (v, f, s * 1.1)).collect();
        assert!(damage_per_year(&hot, c, &w) > d);
        assert!(damage_per_year(&samples, FatigueClass::SingleLayer, &w) < d);
    }
}
