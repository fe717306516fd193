//! Wind power input per unit length of a conductor in Aeolian vibration.
//!
//! Every curve gives the mean power the wind feeds into a standing wave, per metre of
//! conductor, as P_w = f³ D⁴ p(y/D) (W/m) with f the frequency (Hz), D the conductor
//! diameter (m) and y the *antinode* amplitude (m, zero to peak). The curves were measured
//! on standing waves, so p is a loop average in terms of the loop's antinode amplitude
//! (see [`super::balance`] for how it is applied to a finite-element mode).
//!
//! Sources, each checked against the text it comes from:
//!
//! * `cigre` (also `foti`): Foti & Martinelli (2018), eqs 4–5, the CIGRE curve reduced by
//!   turbulence, p(x) = B_w (−99.73x³ + 101.62x² + 0.1627x + 0.2256),
//!   B_w = 1/√(1 + (I_v/0.09)²); the same coefficients as RTE's pallas-dohl
//!   (`ebp.wind_power_adim_foti`). With I_v = 0 it is the plain CIGRE curve.
//! * `olla`: the OLLA research programme's rational fit
//!   p(x) = (0.669x + 12.843x² − 13.223x³)/(0.168 − 0.097x + 0.119x² − 0.057x³), as coded
//!   in pallas-dohl (`ebp.wind_power_adim_olla`).
//! * `rawlins83` (Rawlins 1983), `diana` (Diana & Falco 1971), `brika` (Brika & Laneville
//!   1995): the EPRI Orange Book curves as the points tabulated in pallas-dohl's
//!   `wind_power_data.yaml` (`ampl`, `power`), interpolated linearly in log–log. The
//!   7-term polynomials stored beside those points do not reproduce them (Rawlins 1983 gives
//!   2.7 at x = 0.1 where its table says 1.6), so the points, not the polynomials, are used.
//!   Outside the tabulated range the end segments are extended as power laws; a balance that
//!   lands there is flagged ([`WindPower::in_range`]).
//!
//! The other EPRI curves in that file (Bate, Carroll, Farquharson, Pon, Rawlins 1958) are
//! not offered: their ranges stop at y/D ≤ 0.3, below the amplitudes a balance reaches.

/// A tabulated wind-power curve: reduced power p (W/(m⁵ Hz³)) against y/D.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tabulated {
    /// Name used in model files.
    pub name: &'static str,
    /// Who measured it.
    pub label: &'static str,
    /// y/D of each point, ascending.
    pub x: &'static [f64],
    /// p at each point (W/(m⁵ Hz³)).
    pub p: &'static [f64],
}

/// Rawlins (1983), EPRI Orange Book, points as tabulated in pallas-dohl.
pub const RAWLINS_1983: Tabulated = Tabulated {
    name: "rawlins83",
    label: "Rawlins (1983)",
    x: &[0.03, 0.06, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70],
    p: &[0.18, 0.60, 1.60, 4.00, 6.50, 9.00, 10.10, 10.70, 10.80],
};

/// Diana & Falco (1971), EPRI Orange Book, points as tabulated in pallas-dohl.
pub const DIANA_FALCO_1971: Tabulated = Tabulated {
    name: "diana",
    label: "Diana & Falco (1971)",
    x: &[0.03, 0.06, 0.10, 0.20, 0.30, 0.40, 0.50, 0.60, 0.70, 0.80],
    p: &[
        0.23, 0.70, 1.80, 5.00, 9.00, 14.00, 18.00, 20.00, 21.00, 20.00,
    ],
};

/// Brika & Laneville (1995), EPRI Orange Book, points as tabulated in pallas-dohl.
pub const BRIKA_LANEVILLE_1995: Tabulated = Tabulated {
    name: "brika",
    label: "Brika & Laneville (1995)",
    x: &[0.01, 0.03, 0.06, 0.10, 0.20, 0.30, 0.40],
    p: &[0.03, 0.17, 0.49, 1.10, 3.20, 5.50, 6.00],
};

impl Tabulated {
    /// p(x) by log–log interpolation; power-law extension of the end segments outside.
    pub fn reduced(&self, x: f64) -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let n = self.x.len();
        // the segment holding x, or the end segment nearest it
        let i = match self.x.iter().position(|&xi| xi >= x) {
            Some(0) => 0,
            Some(i) => i - 1,
            None => n - 2,
        };
        let (x0, x1) = (self.x[i].ln(), self.x[i + 1].ln());
        let (p0, p1) = (self.p[i].ln(), self.p[i + 1].ln());
        let s = (x.ln() - x0) / (x1 - x0);
        (p0 + s * (p1 - p0)).exp()
    }
}

/// Names accepted by `[aeolian] wind_power`.
pub const NAMES: [&str; 5] = ["cigre", "foti", "olla", "rawlins83", "diana"];

/// A wind-power curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindPower {
    /// CIGRE / Foti–Martinelli polynomial with turbulence intensity I_v (dimensionless).
    Cigre {
        /// Turbulence intensity I_v (0 for the plain CIGRE curve).
        turbulence_intensity: f64,
    },
    /// OLLA rational fit.
    Olla,
    /// Tabulated EPRI curve.
    Tabulated(Tabulated),
}

impl WindPower {
    /// The curve called `name` (see [`NAMES`] and `brika`), with turbulence intensity
    /// `iv` for `cigre`/`foti`; `Err` names what is accepted.
    pub fn parse(name: &str, iv: f64) -> Result<WindPower, String> {
        match name {
            "cigre" | "foti" => Ok(WindPower::Cigre {
                turbulence_intensity: iv,
            }),
            "olla" => Ok(WindPower::Olla),
            "rawlins83" => Ok(WindPower::Tabulated(RAWLINS_1983)),
            "diana" => Ok(WindPower::Tabulated(DIANA_FALCO_1971)),
            "brika" => Ok(WindPower::Tabulated(BRIKA_LANEVILLE_1995)),
            other => Err(format!(
                "unknown wind-power curve \"{other}\" (cigre | foti | olla | rawlins83 | diana | brika)"
            )),
        }
    }

    /// Short description with its source, for reports.
    pub fn describe(&self) -> String {
        match self {
            WindPower::Cigre {
                turbulence_intensity,
            } => format!(
                "CIGRE / Foti–Martinelli 2018 eqs 4–5, turbulence intensity {turbulence_intensity}"
            ),
            WindPower::Olla => "OLLA programme rational fit".into(),
            WindPower::Tabulated(t) => format!("{} (EPRI Orange Book points)", t.label),
        }
    }

    /// Reduced power p(x) (W/(m⁵ Hz³)) at x = y/D.
    pub fn reduced(&self, x: f64) -> f64 {
        match self {
            WindPower::Cigre {
                turbulence_intensity,
            } => {
                let bw = 1.0 / (1.0 + (turbulence_intensity / 0.09).powi(2)).sqrt();
                bw * (((-99.73 * x + 101.62) * x + 0.1627) * x + 0.2256)
            }
            WindPower::Olla => {
                let num = ((-13.223 * x + 12.843) * x + 0.669) * x;
                let den = ((-0.057 * x + 0.119) * x - 0.097) * x + 0.168;
                num / den
            }
            WindPower::Tabulated(t) => t.reduced(x),
        }
    }

    /// Power per unit length P_w = f³ D⁴ p(y/D) (W/m) at antinode amplitude `y_m` (m),
    /// frequency `f_hz` (Hz), diameter `d_m` (m).
    pub fn per_length_w_m(&self, y_m: f64, f_hz: f64, d_m: f64) -> f64 {
        f_hz.powi(3) * d_m.powi(4) * self.reduced(y_m / d_m)
    }

    /// True when x = y/D lies where the curve is defined by data (tabulated curves); the
    /// closed forms are taken as valid for 0 ≤ x ≤ 1.
    pub fn in_range(&self, x: f64) -> bool {
        match self {
            WindPower::Tabulated(t) => x >= t.x[0] && x <= t.x[t.x.len() - 1],
            _ => (0.0..=1.0).contains(&x),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cigre_curve_by_hand() {
        let c = WindPower::parse("cigre", 0.0).unwrap();
        // −12.46625 + 25.405 + 0.08135 + 0.2256 = 13.2457
        assert!((c.reduced(0.5) - 13.2457).abs() < 1e-12);
        // turbulence I_v = 0.09 divides by √2
        let t = WindPower::parse("foti", 0.09).unwrap();
        assert!((t.reduced(0.5) * 2f64.sqrt() - 13.2457).abs() < 1e-12);
        // P = f³D⁴p: 10 Hz, 0.03 m
        let p = c.per_length_w_m(0.015, 10.0, 0.03);
        assert!((p - 1000.0 * 0.03f64.powi(4) * 13.2457).abs() < 1e-15);
    }

    #[test]
    fn olla_curve_by_hand() {
        let o = WindPower::Olla;
        // x = 0.5: (0.3345 + 3.21075 − 1.652875)/(0.168 − 0.0485 + 0.02975 − 0.007125)
        let want = (0.3345 + 3.21075 - 1.652875) / (0.168 - 0.0485 + 0.02975 - 0.007125);
        assert!((o.reduced(0.5) - want).abs() < 1e-12);
    }

    #[test]
    fn tabulated_curves_pass_through_their_points_and_the_sheet_samples() {
        for t in [RAWLINS_1983, DIANA_FALCO_1971, BRIKA_LANEVILLE_1995] {
            for (x, p) in t.x.iter().zip(t.p) {
                assert!((t.reduced(*x) / p - 1.0).abs() < 1e-12, "{} at {x}", t.name);
            }
        }
        // the reference sheet's sample points
        let r = WindPower::parse("rawlins83", 0.0).unwrap();
        assert!((r.reduced(0.1) - 1.6).abs() < 1e-12 && (r.reduced(0.7) - 10.8).abs() < 1e-12);
        let d = WindPower::parse("diana", 0.0).unwrap();
        assert!((d.reduced(0.5) - 18.0).abs() < 1e-12);
        // log–log midpoint of (0.1, 1.6)–(0.2, 4.0) at √0.02: the geometric mean
        assert!((r.reduced(0.02f64.sqrt()) - (1.6f64 * 4.0).sqrt()).abs() < 1e-12);
        assert!(r.in_range(0.5) && !r.in_range(0.8));
        assert!(WindPower::parse("bate", 0.0).is_err());
    }
}
