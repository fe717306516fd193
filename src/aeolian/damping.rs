//! Conductor self-damping: the power a standing wave loses in the conductor itself, per
//! unit length (W/m), in terms of the loop's antinode amplitude y (m, zero to peak) and the
//! frequency f (Hz). Like the wind curves, these laws are loop averages.
//!
//! * **Power law** (EPRI / CIGRE form), P = k yˡ fᵐ / T_kNⁿ with T in kN, y in m, and
//!   Lilien's k = D_mm/√(m · RTS_kN) unless `self_damping_k` is given. The named exponent
//!   sets are those tabulated in RTE's pallas-dohl `damping_power_data.yaml`; where the
//!   source gives a range, the midpoint is used (as pallas-dohl does): `tompkins` (Tompkins
//!   et al. 1956, l 2.3–2.6 → 2.45, m 5–6 → 5.5, n 1.9), `claren` (Claren & Diana 1969,
//!   2 / 4 / n ∈ {1.5, 2.5, 3} → 7/3), `seppa` (Seppa 1971, 2.5 / 5.75 / 2.8), `kraus`
//!   (Kraus & Hagedorn 1991, 2.47 / 5.38 / 2.80), `noiseux1991` (2.44 / 5.63 / 2.76),
//!   `mocks` (Möcks & Schmidt 1989, 2.45 / 5.38 / 2.4), `pdm` (Politecnico di Milano 2000,
//!   2.43 / 5.5 / 2). k is laboratory-specific: the choice dominates the answer.
//! * **Noiseux 1992**: P = D⁴ f^0.11 y^2.44 / λ^5.52, λ = √(T/m)/f, in SI units as the
//!   reference sheet and pallas-dohl (`ebp.damping_power_noiseux1992`) write it. So written
//!   it dissipates far less than the other laws (about 1e-17 W/m for Aster 570 at y = D,
//!   6.4 Hz), so a balance with it sits where the wind curve itself falls to zero; its
//!   coefficient is not verified against Noiseux's paper.
//! * **Foti & Martinelli 2018** (micro-slip + gross-slip), eqs 23–30 as coded in
//!   pallas-dohl (`ebp.damping_power_foti`): P_ms = 128π⁵ m³ EI_max y³ f⁷/(x₀ T³),
//!   P_gs = 4π³ m² EI_max y² f⁵/T², k_n = asin(min(1, λ² x₀/(4π² y)))/(2π),
//!   P = G₁(k_n) P_ms + G₂(k_n) P_gs with G₁ = 1/3 − 0.375 cos 2πk_n + cos(6πk_n)/24 and
//!   G₂ = π − 4πk_n + sin 4πk_n; x₀ = α T/RTS is the limit curvature (1/m).

use std::f64::consts::PI;

/// A named power-law exponent set (l on y, m on f, n on 1/T_kN).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponents {
    /// Name used in model files.
    pub name: &'static str,
    /// Who measured it.
    pub label: &'static str,
    /// Exponent of y.
    pub l: f64,
    /// Exponent of f.
    pub m: f64,
    /// Exponent of 1/T_kN.
    pub n: f64,
}

/// The power-law exponent sets.
pub const POWER_LAWS: [Exponents; 7] = [
    Exponents {
        name: "tompkins",
        label: "Tompkins et al. (1956)",
        l: 2.45,
        m: 5.5,
        n: 1.9,
    },
    Exponents {
        name: "claren",
        label: "Claren & Diana (1969)",
        l: 2.0,
        m: 4.0,
        n: 7.0 / 3.0,
    },
    Exponents {
        name: "seppa",
        label: "Seppa (1971)",
        l: 2.5,
        m: 5.75,
        n: 2.8,
    },
    Exponents {
        name: "kraus",
        label: "Kraus & Hagedorn (1991)",
        l: 2.47,
        m: 5.38,
        n: 2.80,
    },
    Exponents {
        name: "noiseux1991",
        label: "Noiseux (1991)",
        l: 2.44,
        m: 5.63,
        n: 2.76,
    },
    Exponents {
        name: "mocks",
        label: "Möcks & Schmidt (1989)",
        l: 2.45,
        m: 5.38,
        n: 2.4,
    },
    Exponents {
        name: "pdm",
        label: "Politecnico di Milano (2000)",
        l: 2.43,
        m: 5.5,
        n: 2.0,
    },
];

/// Names accepted by `[aeolian] self_damping`.
pub const NAMES: [&str; 9] = [
    "foti",
    "noiseux1992",
    "tompkins",
    "claren",
    "seppa",
    "kraus",
    "noiseux1991",
    "mocks",
    "pdm",
];

/// Lilien's power-law coefficient k = D_mm/√(m · RTS_kN) for diameter `d_m` (m), mass
/// `m_kg_m` (kg/m) and rated tensile strength `rts_n` (N).
pub fn lilien_k(d_m: f64, m_kg_m: f64, rts_n: f64) -> f64 {
    d_m * 1000.0 / (m_kg_m * rts_n / 1000.0).sqrt()
}

/// A self-damping law with the conductor data it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SelfDamping {
    /// P = k yˡ fᵐ / T_kNⁿ.
    PowerLaw {
        /// The exponents.
        exponents: Exponents,
        /// k (W/m per m^l Hz^m kN^−n).
        k: f64,
        /// Tension (N).
        tension_n: f64,
    },
    /// Noiseux (1992).
    Noiseux1992 {
        /// Diameter (m).
        diameter_m: f64,
        /// Mass per length (kg/m).
        mass_kg_m: f64,
        /// Tension (N).
        tension_n: f64,
    },
    /// Foti & Martinelli (2018).
    Foti {
        /// Mass per length (kg/m).
        mass_kg_m: f64,
        /// Tension (N).
        tension_n: f64,
        /// Largest (stuck-strand) bending stiffness EI_max (N m²).
        ei_max_nm2: f64,
        /// Limit curvature x₀ (1/m).
        limit_curvature_per_m: f64,
    },
}

impl SelfDamping {
    /// Short description with its source, for reports.
    pub fn describe(&self) -> String {
        match self {
            SelfDamping::PowerLaw { exponents, k, .. } => format!(
                "power law {} (l {}, m {}, n {:.3}), k = {k:.4}",
                exponents.label, exponents.l, exponents.m, exponents.n
            ),
            SelfDamping::Noiseux1992 { .. } => "Noiseux (1992)".into(),
            SelfDamping::Foti {
                ei_max_nm2,
                limit_curvature_per_m,
                ..
            } => format!(
                "Foti & Martinelli (2018), EI_max = {} N m², x₀ = {limit_curvature_per_m:.5} 1/m",
                crate::report::fmt_sig(*ei_max_nm2, 7)
            ),
        }
    }

    /// Dissipated power per unit length (W/m) of a loop with antinode amplitude `y_m` (m)
    /// at `f_hz` (Hz).
    pub fn per_length_w_m(&self, y_m: f64, f_hz: f64) -> f64 {
        if y_m <= 0.0 {
            return 0.0;
        }
        match *self {
            SelfDamping::PowerLaw {
                exponents,
                k,
                tension_n,
            } => {
                k * y_m.powf(exponents.l) * f_hz.powf(exponents.m)
                    / (tension_n / 1000.0).powf(exponents.n)
            }
            SelfDamping::Noiseux1992 {
                diameter_m,
                mass_kg_m,
                tension_n,
            } => {
                let lambda = (tension_n / mass_kg_m).sqrt() / f_hz;
                diameter_m.powi(4) * f_hz.powf(0.11) * y_m.powf(2.44) / lambda.powf(5.52)
            }
            SelfDamping::Foti {
                mass_kg_m: m,
                tension_n: t,
                ei_max_nm2: ei,
                limit_curvature_per_m: x0,
            } => {
                let p_ms = 128.0 * PI.powi(5) * m.powi(3) * ei * y_m.powi(3) * f_hz.powi(7)
                    / (x0 * t.powi(3));
                let p_gs = 4.0 * PI.powi(3) * m * m * ei * y_m * y_m * f_hz.powi(5) / (t * t);
                let lambda = (t / m).sqrt() / f_hz;
                let ratio = (lambda * lambda * x0 / (4.0 * PI * PI * y_m)).clamp(0.0, 1.0);
                let kn = ratio.asin() / (2.0 * PI);
                let g1 = 1.0 / 3.0 - 0.375 * (2.0 * PI * kn).cos() + (6.0 * PI * kn).cos() / 24.0;
                let g2 = PI - 4.0 * PI * kn + (4.0 * PI * kn).sin();
                g1 * p_ms + g2 * p_gs
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn foti_below_the_slip_threshold_is_one_third_of_micro_slip() {
        // Aster 570 at 15 % RTS (reference sheet data), 6.44 Hz, y = 28 mm: the curvature
        // 4π²y/λ² stays below x₀, so k_n = 1/4, G₁ = 1/3, G₂ = 0
        let (m, t, ei, x0): (f64, f64, f64, f64) =
            (1.571, 0.15 * 185.3e3, 2155.0, 0.140652249164 * 0.15);
        let law = SelfDamping::Foti {
            mass_kg_m: m,
            tension_n: t,
            ei_max_nm2: ei,
            limit_curvature_per_m: x0,
        };
        let (y, f): (f64, f64) = (0.028, 6.44);
        let p_ms = 128.0 * PI.powi(5) * m.powi(3) * ei * y.powi(3) * f.powi(7) / (x0 * t.powi(3));
        let got = law.per_length_w_m(y, f);
        assert!((got / (p_ms / 3.0) - 1.0).abs() < 1e-12, "{got}");
        // far above the threshold (large y, high f), gross slip dominates: k_n → 0, G₂ → π
        let big = law.per_length_w_m(1.0, 60.0);
        let p_gs = 4.0 * PI.powi(3) * m * m * ei * 1.0 * 60f64.powi(5) / (t * t);
        assert!(big > 0.9 * PI * p_gs, "{big} vs {}", PI * p_gs);
    }

    #[test]
    fn power_law_and_noiseux_by_hand() {
        let k = lilien_k(0.03, 1.5, 150e3);
        assert!((k - 30.0 / 150f64.sqrt() / 1.5f64.sqrt()).abs() < 1e-12);
        let law = SelfDamping::PowerLaw {
            exponents: POWER_LAWS[2],
            k: 2.0,
            tension_n: 20e3,
        };
        let want = 2.0 * 0.01f64.powf(2.5) * 20f64.powf(5.75) / 20f64.powf(2.8);
        assert!((law.per_length_w_m(0.01, 20.0) / want - 1.0).abs() < 1e-13);
        let n = SelfDamping::Noiseux1992 {
            diameter_m: 0.03,
            mass_kg_m: 1.5,
            tension_n: 20e3,
        };
        let lambda = (20e3f64 / 1.5).sqrt() / 20.0;
        let want = 0.03f64.powi(4) * 20f64.powf(0.11) * 0.01f64.powf(2.44) / lambda.powf(5.52);
        assert!((n.per_length_w_m(0.01, 20.0) / want - 1.0).abs() < 1e-13);
    }
}
